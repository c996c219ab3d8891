//! One suite for both job stores: each test runs on SQLite (a temporary folder) and on
//! PostgreSQL (a cluster of the test's own, `common::postgres`), and the PostgreSQL
//! store's versioned schema: an older one migrated, a newer one refused.

mod common;

use std::collections::HashSet;
use std::sync::Arc;

use ftc::benchmark::{BenchDesign, Report, Suite};
use ftc::campaign::{Aggregates, CampaignPlan, CampaignSpec};
use ftc_api::benchmarks::model::BenchmarkRequest;
use ftc_api::benchmarks::postgres::PgBenchmarks;
use ftc_api::benchmarks::sqlite::SqliteBenchmarks;
use ftc_api::benchmarks::store::BenchmarkStore;
use ftc_api::campaigns::postgres::PgCampaigns;
use ftc_api::campaigns::sqlite::SqliteStore;
use ftc_api::campaigns::store::CampaignStore;
use ftc_api::jobs::model::{Progress, Status, Summary};
use ftc_api::jobs::postgres::{Database, MIGRATIONS};
use ftc_api::jobs::registry::JobStore;
use ftc_api::jobs::store::StoreError;

use common::postgres::Cluster;

/// Where a test keeps its jobs; [`Backend::open`] opens it again as a restarted service would.
enum Backend {
    Sqlite(tempfile::TempDir),
    Postgres { url: String, _cluster: Cluster },
}

impl Backend {
    /// SQLite, and PostgreSQL unless its server is not installed (see `common::postgres`).
    fn all() -> Vec<Self> {
        let mut backends = vec![Self::Sqlite(tempfile::tempdir().unwrap())];
        if let Some(cluster) = Cluster::start() {
            backends.push(Self::Postgres { url: cluster.database("jobs"), _cluster: cluster });
        }
        backends
    }

    fn name(&self) -> &'static str {
        match self {
            Self::Sqlite(_) => "sqlite",
            Self::Postgres { .. } => "postgres",
        }
    }

    fn open(&self) -> (Arc<dyn CampaignStore>, Arc<dyn BenchmarkStore>) {
        match self {
            Self::Sqlite(dir) => (
                Arc::new(SqliteStore::open(dir.path()).unwrap()),
                Arc::new(SqliteBenchmarks::open(dir.path()).unwrap()),
            ),
            Self::Postgres { url, .. } => {
                let db = Arc::new(Database::connect(url).unwrap());
                (Arc::new(PgCampaigns::new(db.clone())), Arc::new(PgBenchmarks::new(db)))
            }
        }
    }
}

fn set(store: &dyn JobStore, id: &str, status: Status, done: usize) -> Result<(), StoreError> {
    store.set_status(&Summary { status, progress: Progress { done, total: 4 }, ..Summary::queued(id.to_owned(), 4) })
}

fn spec() -> CampaignSpec {
    serde_json::from_str(
        r#"{"scenario": {"duration": 1}, "variations": [{"path": "/gains/zeta", "values": [50, -1, 40, 60]}]}"#,
    )
    .unwrap()
}

#[test]
fn a_reopened_store_keeps_campaigns_and_cases() {
    let spec = spec();
    let plan = CampaignPlan::new(&spec).unwrap();
    let case = ftc::campaign::run_case(&plan, 1);
    for backend in Backend::all() {
        let name = backend.name();
        {
            let (store, _) = backend.open();
            store.insert("a", &spec, 4, 2).unwrap();
            store.insert("b", &spec, 4, 2).unwrap();
            assert!(matches!(store.insert("c", &spec, 4, 2), Err(StoreError::Full { max: 2, .. })), "{name}");
            set(store.as_ref(), "a", Status::Running, 0).unwrap();
            set(store.as_ref(), "b", Status::Completed, 0).unwrap();
            store.set_dispatched("a", true).unwrap();
            assert_eq!(store.add_cases("a", std::slice::from_ref(&case)).unwrap(), 1, "{name}");
            let missing = set(store.as_ref(), "z", Status::Running, 0);
            assert!(matches!(missing, Err(StoreError::NotFound { id, .. }) if id == "z"), "{name}");
        }
        let (store, _) = backend.open();
        let a = store.get("a").unwrap();
        assert_eq!((a.summary.status, a.dispatched), (Status::Running, true), "{name}");
        assert_eq!(a.summary.progress, Progress { done: 1, total: 4 }, "{name}");
        assert_eq!(a.spec, spec, "{name}");
        assert_eq!(store.cases("a", 0, 10).unwrap(), std::slice::from_ref(&case), "{name}: bit for bit");
        assert_eq!(store.finished("a").unwrap(), HashSet::from([1]), "{name}");
        assert_eq!(store.active().unwrap().iter().map(|r| r.summary.id.as_str()).collect::<Vec<_>>(), ["a"], "{name}");
        let (page, total) = store.list(1, 10).unwrap();
        assert_eq!((page.len(), page[0].id.as_str(), total), (1, "b", 2), "{name}");
        store.delete("a").unwrap();
        assert!(matches!(store.get("a"), Err(StoreError::NotFound { .. })), "{name}");
        assert!(store.cases("a", 0, 10).unwrap().is_empty(), "{name}: the cases go with their campaign");
    }
}

#[test]
fn ingest_is_idempotent_and_the_aggregates_match_the_core() {
    let spec = spec();
    let plan = CampaignPlan::new(&spec).unwrap();
    let cases = ftc::campaign::run(&plan, &[0, 1, 2, 3], Some(1), &Default::default(), |_| {});
    for backend in Backend::all() {
        let name = backend.name();
        let (store, _) = backend.open();
        store.insert("a", &spec, 4, 9).unwrap();
        assert_eq!(store.aggregates("a").unwrap(), Aggregates::of(&[]), "{name}");
        assert_eq!(store.add_cases("a", &[cases[3].clone(), cases[1].clone()]).unwrap(), 2, "{name}");
        assert_eq!(store.add_cases("a", &cases).unwrap(), 2, "{name}: cases 1 and 3 arrive twice, are stored once");
        assert_eq!(store.add_cases("a", &cases).unwrap(), 0, "{name}");
        assert_eq!(store.get("a").unwrap().summary.progress.done, 4, "{name}");
        assert_eq!(store.cases("a", 1, 2).unwrap(), &cases[1..3], "{name}");
        assert_eq!(store.aggregates("a").unwrap(), Aggregates::of(&cases), "{name}: bit for bit");
        assert!(matches!(store.add_cases("z", &cases), Err(StoreError::NotFound { .. })), "{name}");
    }
}

#[test]
fn a_reopened_store_keeps_benchmark_runs_and_reports() {
    let suite = Suite::published();
    let request =
        BenchmarkRequest { designs: vec![BenchDesign::Paper], reduced: true, cases: vec![suite.cases[0].name.clone()] };
    let cases = request.cases(&suite).unwrap();
    let report = Report::fly(&suite, &cases, &request.designs, true, Some(1), &|| (), &|| false).unwrap().unwrap();
    for backend in Backend::all() {
        let name = backend.name();
        {
            let (_, store) = backend.open();
            store.insert("r1", &request, 4, 2).unwrap();
            store.insert("r2", &request, 4, 2).unwrap();
            assert!(matches!(store.insert("r3", &request, 4, 2), Err(StoreError::Full { max: 2, .. })), "{name}");
            set(store.as_ref(), "r1", Status::Running, 3).unwrap();
            store.complete("r2", &report).unwrap();
            set(store.as_ref(), "r2", Status::Completed, 4).unwrap();
            assert!(matches!(store.complete("z", &report), Err(StoreError::NotFound { .. })), "{name}");
        }
        let (_, store) = backend.open();
        assert_eq!(store.active().unwrap(), ["r1"], "{name}");
        let r1 = store.get("r1").unwrap();
        assert_eq!(
            (r1.summary.0.status, r1.summary.0.progress.done, &r1.request),
            (Status::Running, 3, &request),
            "{name}"
        );
        assert!(r1.report.is_none(), "{name}");
        let r2 = store.get("r2").unwrap();
        assert_eq!(r2.report.as_ref(), Some(&report), "{name}: bit for bit");
        let (page, total) = store.list(0, 10).unwrap();
        assert_eq!(
            page.iter().map(|s| (s.id.as_str(), s.status)).collect::<Vec<_>>(),
            [("r1", Status::Running), ("r2", Status::Completed)],
            "{name}"
        );
        assert_eq!(total, 2, "{name}");
        store.delete("r2").unwrap();
        assert!(matches!(store.get("r2"), Err(StoreError::NotFound { .. })), "{name}");
    }
}

#[test]
fn an_older_schema_is_migrated_and_a_newer_one_refused() {
    let Some(cluster) = Cluster::start() else { return };
    // A database of schema version 1 (campaigns only), with a campaign in it.
    let url = cluster.database("old");
    cluster.sql("old", "CREATE TABLE ftc_schema (version BIGINT PRIMARY KEY, description TEXT NOT NULL, applied TIMESTAMPTZ NOT NULL DEFAULT now())");
    cluster.sql("old", MIGRATIONS[0].2);
    cluster.sql("old", "INSERT INTO ftc_schema (version, description) VALUES (1, 'campaigns and their cases')");
    cluster.sql("old", "INSERT INTO campaigns (id, spec, total, status) VALUES ('a', '\\xa0', 4, 'interrupted')");
    let db = Arc::new(Database::connect(&url).unwrap());
    assert_eq!(db.version().unwrap(), MIGRATIONS.len() as i64, "migrated to the newest schema");
    let campaigns = PgCampaigns::new(db.clone());
    assert_eq!(campaigns.list(0, 9).unwrap().1, 1, "the campaign is kept");
    let benchmarks = PgBenchmarks::new(db);
    assert_eq!(benchmarks.list(0, 9).unwrap().1, 0, "the table of schema 2 exists");

    // A database a newer ftc-api migrated.
    let url = cluster.database("new");
    drop(Database::connect(&url).unwrap());
    cluster.sql("new", "INSERT INTO ftc_schema (version, description) VALUES (99, 'from the future')");
    let refused = Database::connect(&url).unwrap_err().to_string();
    assert!(
        refused.contains("schema version 99") && refused.contains(&format!("(version {})", MIGRATIONS.len())),
        "{refused}"
    );
}

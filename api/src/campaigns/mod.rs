//! Fault campaigns as durable jobs: the store ([`store::CampaignStore`], SQLite by
//! default), the executors ([`executor::Executor`]: the service's own threads, or a worker
//! fleet over NATS JetStream), and [`Campaigns`], the operations the handlers call.
//!
//! Progress and the server-sent events come from the store and from the summary the
//! executor publishes. A restart loses no finished case: the local executor marks the
//! campaigns that were queued or running `interrupted` ([`Campaigns::resume`] runs their
//! missing cases); a fleet carries on with them. On a store that replicas share
//! ([`crate::jobs::replicas`]), the local executor's campaigns are held under a lease
//! instead, and a replica that stops or dies leaves them to the others, which run their
//! missing cases.

pub mod executor;
pub mod fleet;
mod local_executor;
pub mod model;
pub mod postgres;
pub mod registry;
pub mod sqlite;
pub mod store;

use std::sync::atomic::Ordering;
use std::sync::Arc;

use tokio::sync::watch;

use ftc::campaign::{CampaignPlan, CampaignSpec, CaseOutcome, PlanLimits};

use crate::budget;
use crate::config::Config;
use crate::error::ApiError;
use crate::jobs::model::{Status, Summary};
use crate::jobs::replicas::{self, Held, Keeper, Replicas, Replicated};
use executor::{Executor, ExecutorHealth, Job};
use model::{CampaignDetail, CampaignList, CampaignSummary};
use registry::{LiveCampaign, Registry};
use store::Record;

/// Most cases one campaign may have with a worker fleet (on one machine:
/// `ftc::campaign::MAX_CASES`); see docs/campaigns.md for what bounds it.
pub const FLEET_MAX_CASES: usize = 1_000_000;

/// Integration steps per case on average that a campaign's budget allows (the core's
/// `MAX_TOTAL_STEPS / MAX_CASES`): the steps budget grows with the case limit.
const STEPS_PER_CASE: f64 = ftc::campaign::MAX_TOTAL_STEPS / ftc::campaign::MAX_CASES as f64;

/// The service's limits on campaigns.
#[derive(Debug, Clone, Copy)]
struct Limits {
    cases: usize,
    campaigns: usize,
    work: u64,
    plan: PlanLimits,
}

/// The campaigns of the service; cheap to clone. Every method but [`Self::stop`] and
/// [`Self::join`] blocks on the store: call them through [`Self::call`].
#[derive(Debug, Clone)]
pub struct Campaigns {
    registry: Arc<Registry>,
    executor: Arc<dyn Executor>,
    limits: Limits,
    /// Renews the leases and takes over orphans, on a store that replicas share (with the local executor).
    keeper: Option<Arc<Keeper>>,
}

impl Campaigns {
    /// Starts the executor on `store`: the fleet behind `fleet` when given, else the
    /// service's own `config.workers` threads per campaign. Takes over the campaigns the
    /// store holds as queued or running.
    pub fn open(
        config: &Config,
        store: Arc<dyn store::CampaignStore>,
        fleet: Option<fleet::Fleet>,
    ) -> std::io::Result<Self> {
        let registry = Arc::new(Registry::new(store.clone()));
        let local = fleet.is_none();
        let (executor, default_cases): (Arc<dyn Executor>, usize) = match fleet {
            Some(fleet) => (
                Arc::new(fleet::FleetExecutor::new(registry.clone(), fleet, config.nats_batch as usize)),
                FLEET_MAX_CASES,
            ),
            None => (
                Arc::new(local_executor::LocalExecutor::spawn(registry.clone(), config.workers)?),
                ftc::campaign::MAX_CASES,
            ),
        };
        let cases = config.max_campaign_cases.unwrap_or(default_cases);
        let plan = PlanLimits {
            cases: cases.max(default_cases),
            total_steps: cases.max(default_cases) as f64 * STEPS_PER_CASE,
        };
        let limits = Limits { cases, campaigns: config.max_campaigns, work: config.max_work, plan };
        let mut campaigns = Self { registry, executor, limits, keeper: None };
        if let Some(replicas) = store.replicas().filter(|_| local) {
            replicas.lease_jobs();
            // The keeper takes over what no live replica holds, this one's earlier life's included.
            campaigns.keeper = Some(Arc::new(replicas::keep(Arc::new(campaigns.clone()), "campaigns")?));
        } else {
            let active = store.active().map_err(std::io::Error::other)?;
            campaigns.executor.adopt(active);
        }
        Ok(campaigns)
    }

    /// Runs `operation` on a blocking thread, off the async runtime.
    pub async fn call<T: Send + 'static>(
        &self,
        operation: impl FnOnce(&Self) -> Result<T, ApiError> + Send + 'static,
    ) -> Result<T, ApiError> {
        let campaigns = self.clone();
        tokio::task::spawn_blocking(move || operation(&campaigns))
            .await
            .map_err(|e| ApiError::Internal(format!("campaign operation failed: {e}")))?
    }

    fn plan(&self, spec: &CampaignSpec) -> Result<CampaignPlan, ApiError> {
        CampaignPlan::within(spec, self.limits.plan).map_err(ApiError::InvalidCampaign)
    }

    /// Checks a valid campaign against what its cases really run (no variation of `preset`,
    /// applied before the variations) and the service's limits (cases, the compute budget of
    /// the costliest case: [`budget::check_cases`]).
    fn check(&self, spec: &CampaignSpec, plan: &CampaignPlan) -> Result<(), ApiError> {
        if let Some(i) = spec
            .variations
            .iter()
            .position(|v| v.path.as_slice().iter().any(|p| p == "/preset" || p.starts_with("/preset/")))
        {
            return Err(ApiError::InvalidCampaign(ftc::ValidationError::new(
                &format!("/variations/{i}/path"),
                "`/preset` is applied before the variations, so varying it would change nothing; set `preset` in the scenario and run one campaign per preset",
            )));
        }
        let Limits { cases, work, .. } = self.limits;
        if plan.len() > cases {
            let field = if spec.samples.is_some() { "/samples" } else { "/variations" };
            let detail = format!("the campaign has {} cases, more than the limit of {cases} per campaign", plan.len());
            return Err(ApiError::Limit { field: Some(field.to_owned()), detail, limit: cases as u64 });
        }
        budget::check_cases(plan, work).map_err(|e| ApiError::Limit {
            field: Some(e.field.clone()),
            detail: e.to_string(),
            limit: e.limit,
        })?;
        Ok(())
    }

    /// Validates `spec` (the core's `CampaignPlan`), checks the limits, stores the campaign and queues it.
    pub fn create(&self, spec: CampaignSpec) -> Result<Summary, ApiError> {
        let plan = self.plan(&spec)?;
        self.check(&spec, &plan)?;
        let id = uuid::Uuid::new_v4().simple().to_string();
        self.registry.store.insert(&id, &spec, plan.len(), self.limits.campaigns)?;
        let summary = Summary::queued(id, plan.len());
        let indices = (0..plan.len()).collect();
        self.enqueue(plan, indices, summary)
    }

    /// Queues a stopped campaign again to run its missing cases.
    pub fn resume(&self, id: &str) -> Result<Summary, ApiError> {
        let Record { spec, summary, .. } = self.registry.store.get(id)?;
        if !summary.status.is_final() || self.registry.running(id).is_some() {
            return Err(ApiError::Conflict(format!(
                "campaign `{id}` is {}; only a stopped campaign can be resumed",
                summary.status.name()
            )));
        }
        if summary.progress.done == summary.progress.total {
            return Err(ApiError::Conflict(format!(
                "every case of campaign `{id}` has finished; there is nothing to resume"
            )));
        }
        if let Some(replicas) = self.registry.store.replicas() {
            if !replicas.hold(id)? {
                return Err(ApiError::Conflict(format!("campaign `{id}` is being resumed by another replica")));
            }
        }
        self.requeue(&spec, summary)
    }

    /// Queues the stopped or orphaned campaign of `spec` and `summary` to run its missing cases.
    fn requeue(&self, spec: &CampaignSpec, summary: Summary) -> Result<Summary, ApiError> {
        let plan = self.plan(spec)?;
        let finished = self.registry.store.finished(&summary.id)?;
        let missing = (0..plan.len()).filter(|i| !finished.contains(i)).collect();
        let summary = Summary { status: Status::Queued, message: None, ..summary };
        self.registry.store.set_status(&summary)?;
        self.enqueue(plan, missing, summary)
    }

    /// Publishes the campaign of `summary` as live and hands its `indices` to the executor.
    fn enqueue(&self, plan: CampaignPlan, indices: Vec<usize>, summary: Summary) -> Result<Summary, ApiError> {
        let id = summary.id.clone();
        let live = Arc::new(LiveCampaign::new(Arc::new(plan), summary.clone()));
        {
            let mut map = self.registry.live();
            if map.contains_key(&id) {
                return Err(ApiError::Conflict(format!("campaign `{id}` is queued or running already")));
            }
            map.insert(id.clone(), live.clone());
        }
        if let Err(job) = self.executor.submit(Job { id: id.clone(), indices, live }) {
            job.live.claim();
            if !self.registry.hand_over(&id, &job.live) {
                self.registry.end(&id, &job.live, Status::Interrupted, None);
            }
            return Ok(job.live.progress.borrow().clone());
        }
        Ok(summary)
    }

    /// The campaign `id` with its aggregates and the finished cases `offset..offset + limit`.
    pub fn detail(&self, id: &str, offset: usize, limit: usize) -> Result<CampaignDetail, ApiError> {
        let Record { spec, summary, .. } = self.registry.store.get(id)?;
        let aggregates = self.registry.store.aggregates(id)?;
        let cases = self.registry.store.cases(id, offset, limit)?;
        Ok(CampaignDetail { summary: CampaignSummary(summary), spec, aggregates, offset, limit, cases })
    }

    /// The campaign `id` and every finished case of it, by index (`progress.done` counts them).
    pub fn cases(&self, id: &str) -> Result<(Record, Vec<CaseOutcome>), ApiError> {
        let record = self.registry.store.get(id)?;
        let cases = self.registry.store.cases(id, 0, usize::MAX)?;
        Ok((record, cases))
    }

    /// The stored campaigns `offset..offset + limit`, oldest first.
    pub fn list(&self, offset: usize, limit: usize) -> Result<CampaignList, ApiError> {
        let (campaigns, total) = self.registry.store.list(offset, limit)?;
        let campaigns = campaigns.into_iter().map(CampaignSummary).collect();
        Ok(CampaignList { total, offset, limit, campaigns })
    }

    /// The summary of campaign `id` as it changes; its last value has a final status
    /// (one that another replica runs is followed through the store).
    pub fn watch(&self, id: &str) -> Result<watch::Receiver<Summary>, ApiError> {
        if let Some(live) = self.registry.running(id) {
            return Ok(live.progress.subscribe());
        }
        let summary = self.registry.store.get(id)?.summary;
        Ok(match self.registry.store.replicas() {
            Some(replicas) if !summary.status.is_final() => replicas.follow(summary),
            _ => watch::channel(summary).1,
        })
    }

    /// Cancels campaign `id` when it is queued or running (`Some`: its summary; the cases
    /// running finish, no new one starts; one that another replica runs is cancelled by it
    /// within a quarter lease, one that a fleet runs by this replica), or removes a stopped
    /// one with its cases (`None`).
    pub fn cancel(&self, id: &str) -> Result<Option<Summary>, ApiError> {
        let store = &self.registry.store;
        let live = match (self.registry.running(id), store.replicas()) {
            (Some(live), _) => live,
            // Held by the replica that runs it, which cancels it at its next renewal.
            (None, Some(replicas)) if self.keeper.is_some() && replicas.request_cancel(id)? => {
                return Ok(Some(store.get(id)?.summary));
            }
            // A fleet runs it: any replica cancels it, through a live copy here.
            (None, Some(_)) if self.keeper.is_none() => {
                let record = store.get(id)?;
                if record.summary.status.is_final() {
                    store.delete(id)?;
                    return Ok(None);
                }
                let adopted = self.registry.adopt(record, fleet::UNLIMITED);
                adopted.map_err(|failed| ApiError::Internal(failed.message.unwrap_or_default()))?
            }
            (None, _) => {
                store.delete(id)?;
                return Ok(None);
            }
        };
        live.cancel.store(true, Ordering::SeqCst);
        if live.claim() {
            self.registry.end(id, &live, Status::Cancelled, None);
        } else {
            self.executor.cancel(id, live.clone());
        }
        let summary = live.progress.borrow().clone();
        Ok(Some(summary))
    }

    /// Whether the executor can run campaigns now.
    pub fn health(&self) -> ExecutorHealth {
        self.executor.health()
    }

    /// Whether the store answers now (the benchmark runs' store is on the same database or disk).
    pub fn ping(&self) -> Result<(), crate::jobs::store::StoreError> {
        self.registry.store.ping()
    }

    /// The campaigns found damaged in the store.
    pub fn damaged(&self) -> Vec<String> {
        self.registry.store.damaged()
    }

    /// Starts the shutdown (see the executor's `stop`). Does not block.
    pub fn stop(&self) {
        if let Some(keeper) = &self.keeper {
            keeper.stop();
        }
        self.executor.stop();
    }

    /// Waits until the executor has stopped (after [`Self::stop`]) and every status is stored.
    pub async fn join(&self) {
        let (executor, keeper) = (self.executor.clone(), self.keeper.clone());
        let joined = tokio::task::spawn_blocking(move || {
            executor.join();
            if let Some(keeper) = keeper {
                keeper.join();
            }
        });
        if joined.await.is_err() {
            tracing::error!("the campaign executor panicked");
        }
    }
}

/// The local executor's campaigns among replicas.
impl Replicated for Campaigns {
    fn replicas(&self) -> &Replicas {
        self.registry.store.replicas().expect("kept only on a store that replicas share")
    }

    fn live(&self) -> Vec<String> {
        self.registry.live().keys().cloned().collect()
    }

    fn accepting(&self) -> bool {
        self.executor.accepting()
    }

    fn cancel_here(&self, id: &str) {
        tracing::info!(campaign = id, "cancelled through another replica");
        if let Err(e) = self.cancel(id) {
            tracing::error!(campaign = id, error = %e, "cancelling the campaign");
        }
    }

    fn lost(&self, id: &str) {
        self.registry.lose(id);
    }

    fn take_over(&self, Held { id, cancel_requested }: Held) {
        let store = &self.registry.store;
        let taken = store.get(&id).map_err(ApiError::from).and_then(|Record { spec, summary, .. }| {
            if cancel_requested {
                let summary = Summary { status: Status::Cancelled, message: None, ..summary };
                return Ok(store.set_status(&summary)?);
            }
            self.requeue(&spec, summary).map(drop)
        });
        match taken {
            Ok(()) => {}
            // Held still: taken over again when the database is back.
            Err(ApiError::StoreUnavailable(e)) => tracing::warn!(campaign = id, error = %e, "taking the campaign over"),
            Err(e) => {
                tracing::error!(campaign = id, error = %e, "taking the campaign over");
                if let Ok(Record { summary, .. }) = store.get(&id) {
                    let failed = Summary { status: Status::Failed, message: Some(e.to_string()), ..summary };
                    store.set_status(&failed).ok();
                }
            }
        }
    }
}

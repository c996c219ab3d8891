//! Fault campaigns as durable jobs: the job store (SQLite, campaigns and their cases by
//! index), the runner, and [`Campaigns`], the operations the handlers call.
//!
//! Progress and the server-sent events come from the store and from the summary the runner
//! publishes. A restart loses no finished case: campaigns that were queued or running are
//! `interrupted`, and [`Campaigns::resume`] runs their missing cases.

pub mod model;
mod runner;
pub mod store;

use std::sync::atomic::Ordering;
use std::sync::{mpsc, Arc, Mutex};
use std::thread::JoinHandle;

use tokio::sync::watch;

use ftc::campaign::{Aggregates, CampaignPlan, CampaignSpec, CaseOutcome};

use crate::budget;
use crate::config::Config;
use crate::error::ApiError;
use model::{CampaignDetail, CampaignList, CampaignStatus, CampaignSummary, Progress};
use runner::{Live, Message, Shared};
use store::{Record, Store};

/// The service's limits on campaigns.
#[derive(Debug, Clone, Copy)]
struct Limits {
    cases: usize,
    campaigns: usize,
    work: u64,
}

/// The campaigns of the service; cheap to clone. Every method but [`Self::stop`] and
/// [`Self::join`] blocks on the store: call them through [`Self::call`].
#[derive(Debug, Clone)]
pub struct Campaigns {
    shared: Arc<Shared>,
    /// The runner's queue; locked while queueing and while stopping, so nothing is queued after the stop.
    jobs: Arc<Mutex<mpsc::Sender<Message>>>,
    thread: Arc<Mutex<Option<JoinHandle<()>>>>,
    limits: Limits,
}

impl Campaigns {
    /// Opens the store in `config.data_dir` and starts the runner with `config.workers` threads per campaign.
    pub fn open(config: &Config) -> std::io::Result<Self> {
        let shared = Arc::new(Shared::new(Store::open(&config.data_dir)?, config.workers));
        let (jobs, thread) = runner::spawn(shared.clone())?;
        let limits = Limits { cases: config.max_campaign_cases, campaigns: config.max_campaigns, work: config.max_work };
        Ok(Self { shared, jobs: Arc::new(Mutex::new(jobs)), thread: Arc::new(Mutex::new(Some(thread))), limits })
    }

    /// Runs `operation` on a blocking thread, off the async runtime.
    pub async fn call<T: Send + 'static>(&self, operation: impl FnOnce(&Self) -> Result<T, ApiError> + Send + 'static) -> Result<T, ApiError> {
        let campaigns = self.clone();
        tokio::task::spawn_blocking(move || operation(&campaigns)).await.map_err(|e| ApiError::Internal(format!("campaign operation failed: {e}")))?
    }

    fn store(&self) -> &Store {
        &self.shared.store
    }

    fn record(&self, id: &str) -> Result<Record, ApiError> {
        self.store().get(id)?.ok_or_else(|| ApiError::NotFound(format!("no campaign `{id}`")))
    }

    /// Checks the service's limits on a valid campaign.
    fn check(&self, spec: &CampaignSpec, plan: &CampaignPlan) -> Result<(), ApiError> {
        let Limits { cases, work, .. } = self.limits;
        if plan.len() > cases {
            let field = if spec.samples.is_some() { "/samples" } else { "/variations" };
            let detail = format!("the campaign has {} cases, more than the limit of {cases} per campaign", plan.len());
            return Err(ApiError::Limit { field: Some(field.to_owned()), detail, limit: cases as u64 });
        }
        let per_case = budget::work(plan.base_scenario());
        if per_case > work {
            let detail = format!(
                "each case needs {per_case} state-steps (integration steps x {} states), more than the limit of {work} per run; shorten duration or enlarge step",
                budget::STATES
            );
            return Err(ApiError::Limit { field: Some("/scenario/duration".to_owned()), detail, limit: work });
        }
        Ok(())
    }

    /// Validates `spec` (the core's `CampaignPlan::new`), checks the limits, stores the campaign and queues it.
    pub fn create(&self, spec: CampaignSpec) -> Result<CampaignSummary, ApiError> {
        let plan = CampaignPlan::new(&spec).map_err(ApiError::InvalidCampaign)?;
        self.check(&spec, &plan)?;
        let id = uuid::Uuid::new_v4().simple().to_string();
        self.store().insert(&id, &spec, plan.len(), self.limits.campaigns)?;
        let summary = CampaignSummary { id, status: CampaignStatus::Queued, progress: Progress { done: 0, total: plan.len() }, message: None };
        let indices = (0..plan.len()).collect();
        self.enqueue(plan, indices, summary)
    }

    /// Queues a stopped campaign again to run its missing cases.
    pub fn resume(&self, id: &str) -> Result<CampaignSummary, ApiError> {
        let Record { spec, summary } = self.record(id)?;
        if !summary.status.is_final() || self.shared.live().contains_key(id) {
            return Err(ApiError::Conflict(format!("campaign `{id}` is {}; only a stopped campaign can be resumed", summary.status.name())));
        }
        if summary.progress.done == summary.progress.total {
            return Err(ApiError::Conflict(format!("every case of campaign `{id}` has finished; there is nothing to resume")));
        }
        let plan = CampaignPlan::new(&spec).map_err(ApiError::InvalidCampaign)?;
        let finished = self.store().finished(id)?;
        let missing = (0..plan.len()).filter(|i| !finished.contains(i)).collect();
        self.store().set_status(id, CampaignStatus::Queued, None)?;
        self.enqueue(plan, missing, CampaignSummary { status: CampaignStatus::Queued, message: None, ..summary })
    }

    /// Publishes the campaign of `summary` as live and hands its `indices` to the runner.
    fn enqueue(&self, plan: CampaignPlan, indices: Vec<usize>, summary: CampaignSummary) -> Result<CampaignSummary, ApiError> {
        let id = summary.id.clone();
        let live = Arc::new(Live::new(summary.clone()));
        {
            let mut map = self.shared.live();
            if map.contains_key(&id) {
                return Err(ApiError::Conflict(format!("campaign `{id}` is queued or running already")));
            }
            map.insert(id.clone(), live.clone());
        }
        let jobs = self.jobs.lock().unwrap_or_else(|p| p.into_inner());
        if self.shared.stopping.load(Ordering::SeqCst) || jobs.send(Message::Run { id: id.clone(), plan: Box::new(plan), indices, live: live.clone() }).is_err() {
            drop(jobs);
            live.claim();
            self.shared.finish(&id, &live, CampaignStatus::Interrupted, None);
            return Ok(live.progress.borrow().clone());
        }
        Ok(summary)
    }

    /// The campaign `id` with its aggregates and the finished cases `offset..offset + limit`.
    pub fn detail(&self, id: &str, offset: usize, limit: usize) -> Result<CampaignDetail, ApiError> {
        let (Record { spec, summary }, cases) = self.cases(id)?;
        let aggregates = Aggregates::of(&cases);
        let cases = cases.into_iter().skip(offset).take(limit).collect();
        Ok(CampaignDetail { summary, spec, aggregates, offset, limit, cases })
    }

    /// The campaign `id` and every finished case of it, by index (`progress.done` counts them).
    pub fn cases(&self, id: &str) -> Result<(Record, Vec<CaseOutcome>), ApiError> {
        let mut record = self.record(id)?;
        let cases = self.store().cases(id)?;
        record.summary.progress.done = cases.len();
        Ok((record, cases))
    }

    /// The stored campaigns `offset..offset + limit`, oldest first.
    pub fn list(&self, offset: usize, limit: usize) -> Result<CampaignList, ApiError> {
        let (records, total) = self.store().list(offset, limit)?;
        Ok(CampaignList { total, offset, limit, campaigns: records.into_iter().map(|r| r.summary).collect() })
    }

    /// The summary of campaign `id` as it changes; its last value has a final status.
    pub fn watch(&self, id: &str) -> Result<watch::Receiver<CampaignSummary>, ApiError> {
        if let Some(live) = self.shared.live().get(id) {
            return Ok(live.progress.subscribe());
        }
        Ok(watch::channel(self.record(id)?.summary).1)
    }

    /// Cancels campaign `id` when it is queued or running (`Some`: its summary; the cases
    /// running finish, no new one starts), or removes a stopped one with its cases (`None`).
    pub fn cancel(&self, id: &str) -> Result<Option<CampaignSummary>, ApiError> {
        let live = self.shared.live().get(id).cloned();
        let Some(live) = live else {
            self.record(id)?;
            self.store().delete(id)?;
            return Ok(None);
        };
        live.cancel.store(true, Ordering::SeqCst);
        if live.claim() {
            self.shared.finish(id, &live, CampaignStatus::Cancelled, None);
        }
        let summary = live.progress.borrow().clone();
        Ok(Some(summary))
    }

    /// Starts the shutdown: the running campaign stops after the cases in flight, the queued
    /// ones are interrupted, nothing new is queued. Does not block.
    pub fn stop(&self) {
        let jobs = self.jobs.lock().unwrap_or_else(|p| p.into_inner());
        self.shared.stopping.store(true, Ordering::SeqCst);
        for live in self.shared.live().values() {
            live.cancel.store(true, Ordering::SeqCst);
        }
        jobs.send(Message::Stop).ok();
    }

    /// Waits until the runner has stopped (after [`Self::stop`]) and every status is stored.
    pub async fn join(&self) {
        let thread = self.thread.lock().unwrap_or_else(|p| p.into_inner()).take();
        if let Some(thread) = thread {
            if !matches!(tokio::task::spawn_blocking(move || thread.join()).await, Ok(Ok(()))) {
                tracing::error!("the campaign runner panicked");
            }
        }
    }
}

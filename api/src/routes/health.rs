//! `GET /v1/health`.

use axum::extract::State;
use axum::Json;
use serde::Serialize;
use utoipa::ToSchema;

use crate::campaigns::executor::ExecutorHealth;
use crate::error::{ApiError, Problem};
use crate::state::AppState;

/// The service is up, and how much it computes at once.
#[derive(Debug, Serialize, ToSchema)]
pub struct Health {
    /// `ok`, or `degraded` while the campaigns' worker fleet is unreachable (campaigns
    /// wait and resume when it is back; single runs still work) or while the store holds
    /// damaged campaigns (`store`).
    #[schema(example = "ok")]
    pub status: &'static str,
    /// Version of the service (and of the core library it runs).
    #[schema(example = "0.1.0")]
    pub version: &'static str,
    /// Simulations that run at once.
    pub workers: usize,
    /// Simulations that may wait for a worker before requests are turned away with 503.
    pub queue: usize,
    /// Simulations running or waiting right now (not those paused while their client does not read).
    pub in_flight: usize,
    /// Bytes of response memory the responses in flight reserve now (at most `--response-memory`).
    pub response_memory: usize,
    /// What runs the campaigns, and whether it is reachable.
    pub campaigns: ExecutorHealth,
    /// The job store: checked when the service started (it does not start on a damaged
    /// file), and whether its database answers now.
    pub store: StoreHealth,
}

/// The state of the job store.
#[derive(Debug, Serialize, ToSchema)]
pub struct StoreHealth {
    /// `ok`; `unreachable` while its database does not answer (campaigns and benchmark runs
    /// are refused with 503 until it is back); `damaged` while some campaigns cannot be read
    /// back (delete them).
    #[schema(example = "ok")]
    pub status: &'static str,
    /// Why the database does not answer, while it does not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The campaigns found damaged since the start (each can be deleted with `DELETE /v1/campaigns/{id}`).
    pub damaged: Vec<String>,
}

/// The service takes work: its job store answers.
#[derive(Debug, Serialize, ToSchema)]
pub struct Readiness {
    #[schema(example = "ready")]
    pub status: &'static str,
}

/// Why the job store does not answer, if it does not.
async fn unreachable(state: &AppState) -> Option<String> {
    match state.campaigns.call(|campaigns| Ok(campaigns.ping())).await {
        Ok(Ok(())) => None,
        Ok(Err(e)) => Some(e.to_string()),
        Err(e) => Some(e.to_string()),
    }
}

/// Health and version of the service.
#[utoipa::path(get, path = "/health", operation_id = "getHealth", tag = "service", responses((status = 200, description = "The service is up", body = Health)))]
pub async fn health(State(state): State<AppState>) -> Json<Health> {
    let campaigns = state.campaigns.health();
    let damaged = state.campaigns.damaged();
    let error = unreachable(&state).await;
    let store_status = match (&error, damaged.is_empty()) {
        (Some(_), _) => "unreachable",
        (None, false) => "damaged",
        (None, true) => "ok",
    };
    let store = StoreHealth { status: store_status, error, damaged };
    let status = if campaigns.connected && store_status == "ok" { "ok" } else { "degraded" };
    Json(Health {
        status,
        version: env!("CARGO_PKG_VERSION"),
        workers: state.pool.workers(),
        queue: state.pool.queue(),
        in_flight: state.pool.in_flight(),
        response_memory: state.pool.reserved(),
        campaigns,
        store,
    })
}

/// Readiness for a load balancer: 200 while the job store answers, 503 (`store-unavailable`)
/// while it does not, so that requests go to the replicas that can take them.
#[utoipa::path(get, path = "/ready", operation_id = "getReadiness", tag = "service", responses(
    (status = 200, description = "The service takes work", body = Readiness),
    (status = 503, description = "The job store does not answer", body = Problem, content_type = "application/problem+json"),
))]
pub async fn ready(State(state): State<AppState>) -> Result<Json<Readiness>, ApiError> {
    match unreachable(&state).await {
        None => Ok(Json(Readiness { status: "ready" })),
        Some(e) => Err(ApiError::StoreUnavailable(e)),
    }
}

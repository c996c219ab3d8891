//! `GET /v1/health`.

use axum::extract::State;
use axum::Json;
use serde::Serialize;
use utoipa::ToSchema;

use crate::campaigns::executor::ExecutorHealth;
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
    /// The campaign store: checked when the service started (it does not start on a damaged file).
    pub store: StoreHealth,
}

/// The state of the campaign store.
#[derive(Debug, Serialize, ToSchema)]
pub struct StoreHealth {
    /// `ok`, or `damaged` while some campaigns cannot be read back (delete them).
    #[schema(example = "ok")]
    pub status: &'static str,
    /// The campaigns found damaged since the start (each can be deleted with `DELETE /v1/campaigns/{id}`).
    pub damaged: Vec<String>,
}

/// Health and version of the service.
#[utoipa::path(get, path = "/health", operation_id = "getHealth", tag = "service", responses((status = 200, description = "The service is up", body = Health)))]
pub async fn health(State(state): State<AppState>) -> Json<Health> {
    let campaigns = state.campaigns.health();
    let damaged = state.campaigns.damaged();
    let store = StoreHealth { status: if damaged.is_empty() { "ok" } else { "damaged" }, damaged };
    let status = if campaigns.connected && store.damaged.is_empty() { "ok" } else { "degraded" };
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

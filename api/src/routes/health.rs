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
    /// wait and resume when it is back; single runs still work).
    #[schema(example = "ok")]
    pub status: &'static str,
    /// Version of the service (and of the core library it runs).
    #[schema(example = "0.1.0")]
    pub version: &'static str,
    /// Simulations that run at once.
    pub workers: usize,
    /// Simulations that may wait for a worker before requests are turned away with 503.
    pub queue: usize,
    /// Simulations running or waiting right now.
    pub in_flight: usize,
    /// What runs the campaigns, and whether it is reachable.
    pub campaigns: ExecutorHealth,
}

/// Health and version of the service.
#[utoipa::path(get, path = "/health", operation_id = "getHealth", tag = "service", responses((status = 200, description = "The service is up", body = Health)))]
pub async fn health(State(state): State<AppState>) -> Json<Health> {
    let campaigns = state.campaigns.health();
    let status = if campaigns.connected { "ok" } else { "degraded" };
    Json(Health {
        status,
        version: env!("CARGO_PKG_VERSION"),
        workers: state.pool.workers(),
        queue: state.pool.queue(),
        in_flight: state.pool.in_flight(),
        campaigns,
    })
}

//! `GET /v1/channels`: the plant's channels as every document, result and FMU names them.

use axum::Json;
use serde::Serialize;
use utoipa::ToSchema;

use ftc::channels::{Actuator, Channel, State};

/// One channel of the plant.
#[derive(Debug, Serialize, ToSchema)]
pub struct ChannelInfo {
    /// Its name in scenario documents, results (JSON fields, CSV and Arrow columns) and the FMUs.
    #[schema(example = "gamma")]
    pub name: &'static str,
    /// Its SI unit (`1` when dimensionless; angles in rad).
    #[schema(example = "rad")]
    pub unit: &'static str,
    /// The paper's symbol.
    #[schema(example = "γ")]
    pub symbol: &'static str,
    /// What it is, in words.
    #[schema(example = "Flight-path angle")]
    pub description: &'static str,
}

/// The plant's states (eq. 25) and actuators (eq. 26), in the order of the paper's vectors.
#[derive(Debug, Serialize, ToSchema)]
pub struct Channels {
    /// V, gamma, chi.
    pub states: Vec<ChannelInfo>,
    /// T, n, mu.
    pub actuators: Vec<ChannelInfo>,
}

/// The plant's channels: the names every per-state and per-actuator object of the API uses.
#[utoipa::path(get, path = "/channels", operation_id = "listChannels", tag = "presets", responses((status = 200, description = "The states and the actuators", body = Channels)))]
pub async fn list() -> Json<Channels> {
    Json(Channels { states: infos::<State>(), actuators: infos::<Actuator>() })
}

fn infos<C: Channel>() -> Vec<ChannelInfo> {
    C::ALL
        .map(|c| ChannelInfo { name: c.name(), unit: c.unit(), symbol: c.symbol(), description: c.description() })
        .into()
}

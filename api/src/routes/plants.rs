//! `GET /v1/plants` and `GET /v1/plants/{name}`: the built-in plants a scenario's `plant`
//! names (`{"name": "quadrotor", ...}`; the UAV's parameters alone are the UAV).

use axum::extract::Path;
use axum::Json;
use serde::Serialize;
use utoipa::ToSchema;

use ftc::plants::BuiltIn;

use super::channels::ChannelInfo;
use crate::error::ApiError;
use crate::openapi::NotFoundProblem;

/// A built-in plant.
#[derive(Debug, Serialize, ToSchema)]
pub struct PlantInfo {
    /// Its name, as `plant.name` in a scenario document.
    #[schema(example = "quadrotor")]
    pub name: &'static str,
    /// What it is.
    pub description: &'static str,
}

/// A built-in plant described: its channels and its parameters with their defaults (the plant
/// written as equations is `ftc plants NAME --equations`).
#[derive(Debug, Serialize, ToSchema)]
pub struct PlantDescription {
    #[schema(example = "quadrotor")]
    pub name: &'static str,
    pub description: &'static str,
    /// Its states (tracked and measured), in order: the keys of `initial`, `reference`, `noise`, ...
    pub states: Vec<ChannelInfo>,
    /// Its actuators, in order: the keys of `faults` and `actuator_faults`.
    pub actuators: Vec<ChannelInfo>,
    /// Its parameters with their defaults: the rest of a scenario's `plant`.
    #[schema(value_type = Object)]
    pub parameters: serde_json::Value,
}

/// The plants a scenario can fly.
#[utoipa::path(get, path = "/plants", operation_id = "listPlants", tag = "presets", responses((status = 200, description = "Every built-in plant", body = Vec<PlantInfo>)))]
pub async fn list() -> Json<Vec<PlantInfo>> {
    Json(BuiltIn::DESCRIPTIONS.iter().map(|&(name, description)| PlantInfo { name, description }).collect())
}

/// One built-in plant: its channels and its parameters, to start a scenario from.
#[utoipa::path(
    get,
    path = "/plants/{name}",
    operation_id = "getPlant",
    tag = "presets",
    params(("name" = String, Path, description = "Plant name", example = "quadrotor")),
    responses((status = 200, description = "The plant as a document", body = PlantDescription), NotFoundProblem)
)]
pub async fn get(Path(name): Path<String>) -> Result<Json<PlantDescription>, ApiError> {
    let plant = BuiltIn::named(&name).ok_or_else(|| ApiError::NotFound(format!("no plant named `{name}`")))?;
    let channels = plant.channels();
    let infos = |list: &[ftc::channels::ChannelInfo]| -> Vec<ChannelInfo> {
        list.iter()
            .map(|c| ChannelInfo { name: c.name, unit: c.unit, symbol: c.symbol, description: c.description })
            .collect()
    };
    Ok(Json(PlantDescription {
        name: channels.plant,
        description: plant.description(),
        states: infos(&channels.states),
        actuators: infos(&channels.actuators),
        parameters: plant.parameters(),
    }))
}

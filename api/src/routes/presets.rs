//! `GET /v1/presets` and `GET /v1/presets/{name}`.

use axum::extract::Path;
use axum::Json;
use serde::Serialize;
use utoipa::ToSchema;

use ftc::{preset, Scenario};

use crate::error::ApiError;
use crate::openapi::NotFoundProblem;

/// A named scenario.
#[derive(Debug, Serialize, ToSchema)]
pub struct PresetInfo {
    /// Name to use as `preset` in a scenario document.
    #[schema(example = "paper")]
    pub name: &'static str,
    /// What the preset runs.
    pub description: &'static str,
}

/// The presets a scenario document can start from.
#[utoipa::path(get, path = "/presets", operation_id = "listPresets", tag = "presets", responses((status = 200, description = "Every preset", body = Vec<PresetInfo>)))]
pub async fn list() -> Json<Vec<PresetInfo>> {
    Json(preset::PRESETS.iter().map(|&(name, description)| PresetInfo { name, description }).collect())
}

/// The complete scenario of a preset, to edit and post back.
#[utoipa::path(
    get,
    path = "/presets/{name}",
    operation_id = "getPreset",
    tag = "presets",
    params(("name" = String, Path, description = "Preset name", example = "paper")),
    responses((status = 200, description = "The preset as a complete scenario", body = Scenario), NotFoundProblem)
)]
pub async fn get(Path(name): Path<String>) -> Result<Json<Scenario>, ApiError> {
    Scenario::preset(&name).map(Json).map_err(|e| ApiError::NotFound(e.message))
}

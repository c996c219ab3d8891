//! `GET /v1/fmus/{name}[?fmi_version=3]`: the packaged units, FMI 2.0 by default,
//! FMI 3.0 on request; each archive holds Model Exchange and Co-Simulation.

use axum::extract::{Path, State};
use axum::http::header;
use axum::response::IntoResponse;
use serde::Deserialize;
use utoipa::{IntoParams, ToSchema};

use crate::error::ApiError;
use crate::openapi::NotFoundProblem;
use crate::params::Params;
use crate::state::AppState;

/// The units `cargo run --release -p ftc-fmu` packages.
pub const FMUS: [&str; 2] = ["FtcController", "UavPlant"];

/// Which FMI version of an archive to answer.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, ToSchema)]
pub enum FmiVersion {
    /// FMI 2.0 (`target/fmu/<name>.fmu`).
    #[default]
    #[serde(rename = "2")]
    Fmi2,
    /// FMI 3.0 (`target/fmu/fmi3/<name>.fmu`).
    #[serde(rename = "3")]
    Fmi3,
}

/// The query of a download.
#[derive(Debug, Clone, Copy, Default, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct FmuQuery {
    /// `2` (default) or `3`: the FMI version of the archive.
    #[param(value_type = Option<FmiVersion>, example = "3")]
    pub fmi_version: Option<FmiVersion>,
}

/// Downloads an FMU (`FtcController` or `UavPlant`) when it has been built: FMI 2.0
/// by default, FMI 3.0 with `?fmi_version=3`. Both declare Model Exchange and
/// Co-Simulation.
#[utoipa::path(
    get,
    path = "/fmus/{name}",
    operation_id = "downloadFmu",
    tag = "fmus",
    params(("name" = String, Path, description = "Model name: `FtcController` or `UavPlant`", example = "FtcController"), FmuQuery),
    responses(
        (status = 200, description = "The FMU (a zip archive)", content_type = "application/octet-stream"),
        (status = 422, description = "`fmi_version` is neither `2` nor `3`", body = crate::error::Problem, content_type = "application/problem+json"),
        NotFoundProblem,
    )
)]
pub async fn download(State(state): State<AppState>, Path(name): Path<String>, Params(query): Params<FmuQuery>) -> Result<impl IntoResponse, ApiError> {
    if !FMUS.contains(&name.as_str()) {
        return Err(ApiError::NotFound(format!("unknown FMU `{name}`; known: {}", FMUS.join(", "))));
    }
    let (dir, version) = match query.fmi_version.unwrap_or_default() {
        FmiVersion::Fmi2 => (state.config.fmu_dir.clone(), "2.0"),
        FmiVersion::Fmi3 => (state.config.fmu_dir.join("fmi3"), "3.0"),
    };
    let path = dir.join(format!("{name}.fmu"));
    let bytes = tokio::fs::read(&path).await.map_err(|e| {
        ApiError::NotFound(format!("the FMI {version} {} is not available ({e}); build it with `cargo run --release -p ftc-fmu`", path.display()))
    })?;
    let disposition = format!("attachment; filename=\"{name}.fmu\"");
    Ok(([(header::CONTENT_TYPE, "application/octet-stream".to_owned()), (header::CONTENT_DISPOSITION, disposition)], bytes))
}

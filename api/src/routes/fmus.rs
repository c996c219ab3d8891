//! `GET /v1/fmus/{name}`: the packaged FMI 2.0 co-simulation units.

use axum::extract::{Path, State};
use axum::http::header;
use axum::response::IntoResponse;

use crate::error::ApiError;
use crate::openapi::NotFoundProblem;
use crate::state::AppState;

/// The units `cargo run --release -p ftc-fmu` packages.
pub const FMUS: [&str; 2] = ["FtcController", "UavPlant"];

/// Downloads an FMU (`FtcController` or `UavPlant`) when it has been built.
#[utoipa::path(
    get,
    path = "/fmus/{name}",
    operation_id = "downloadFmu",
    tag = "fmus",
    params(("name" = String, Path, description = "Model name: `FtcController` or `UavPlant`", example = "FtcController")),
    responses(
        (status = 200, description = "The FMU (a zip archive)", content_type = "application/octet-stream"),
        NotFoundProblem,
    )
)]
pub async fn download(State(state): State<AppState>, Path(name): Path<String>) -> Result<impl IntoResponse, ApiError> {
    if !FMUS.contains(&name.as_str()) {
        return Err(ApiError::NotFound(format!("unknown FMU `{name}`; known: {}", FMUS.join(", "))));
    }
    let path = state.config.fmu_dir.join(format!("{name}.fmu"));
    let bytes = tokio::fs::read(&path).await.map_err(|e| {
        ApiError::NotFound(format!("{} is not available ({e}); build it with `cargo run --release -p ftc-fmu`", path.display()))
    })?;
    let disposition = format!("attachment; filename=\"{name}.fmu\"");
    Ok(([(header::CONTENT_TYPE, "application/octet-stream".to_owned()), (header::CONTENT_DISPOSITION, disposition)], bytes))
}

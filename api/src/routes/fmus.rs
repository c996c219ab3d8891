//! `GET /v1/fmus/{name}`: the packaged FMI 2.0 co-simulation units and the closed
//! loop of both as one SSP archive.

use axum::extract::{Path, State};
use axum::http::header;
use axum::response::IntoResponse;

use crate::error::ApiError;
use crate::openapi::NotFoundProblem;
use crate::state::AppState;

/// What `cargo run --release -p ftc-fmu` packages: name, file in the FMU directory, media type.
pub const ARCHIVES: [(&str, &str, &str); 3] = [
    ("FtcController", "FtcController.fmu", "application/octet-stream"),
    ("UavPlant", "UavPlant.fmu", "application/octet-stream"),
    // SSP 1.0: SystemStructure.ssd, both FMUs, the .ssv parameter sets.
    ("ClosedLoop", "ClosedLoop.ssp", "application/x-ssp-package"),
];

/// Downloads an FMU (`FtcController`, `UavPlant`) or the closed loop as an SSP (`ClosedLoop`) when it has been built.
#[utoipa::path(
    get,
    path = "/fmus/{name}",
    operation_id = "downloadFmu",
    tag = "fmus",
    params(("name" = String, Path, description = "`FtcController` or `UavPlant` (an FMU), or `ClosedLoop` (both wired as an SSP 1.0 archive)", example = "FtcController")),
    responses(
        (status = 200, description = "The FMU, or for `ClosedLoop` the SSP archive (zip archives)", content(
            ("application/octet-stream"),
            ("application/x-ssp-package"),
        )),
        NotFoundProblem,
    )
)]
pub async fn download(State(state): State<AppState>, Path(name): Path<String>) -> Result<impl IntoResponse, ApiError> {
    let Some((_, file, media_type)) = ARCHIVES.iter().find(|(n, ..)| *n == name) else {
        let known: Vec<&str> = ARCHIVES.iter().map(|(n, ..)| *n).collect();
        return Err(ApiError::NotFound(format!("unknown FMU `{name}`; known: {}", known.join(", "))));
    };
    let path = state.config.fmu_dir.join(file);
    let bytes = tokio::fs::read(&path).await.map_err(|e| {
        ApiError::NotFound(format!("{} is not available ({e}); build it with `cargo run --release -p ftc-fmu`", path.display()))
    })?;
    let disposition = format!("attachment; filename=\"{file}\"");
    Ok(([(header::CONTENT_TYPE, (*media_type).to_owned()), (header::CONTENT_DISPOSITION, disposition)], bytes))
}

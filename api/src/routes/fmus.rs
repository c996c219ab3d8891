//! `GET /v1/fmus/{name}[?fmi_version=3]`: the packaged units, FMI 2.0 by default,
//! FMI 3.0 on request (each archive holds Model Exchange and Co-Simulation), and the
//! closed loop of both FMI 2.0 units as one SSP archive.

use axum::extract::{Path, State};
use axum::http::header;
use axum::response::IntoResponse;
use serde::Deserialize;
use utoipa::{IntoParams, OpenApi, ToSchema};
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::error::ApiError;
use crate::openapi::NotFoundProblem;
use crate::params::Params;
use crate::state::AppState;

/// What `cargo run --release -p ftc-fmu` packages: name, file in the FMU directory, media type.
pub const ARCHIVES: [(&str, &str, &str); 3] = [
    ("FtcController", "FtcController.fmu", "application/octet-stream"),
    ("UavPlant", "UavPlant.fmu", "application/octet-stream"),
    // SSP 1.0: SystemStructure.ssd, both FMI 2.0 FMUs, the .ssv parameter sets.
    ("ClosedLoop", "ClosedLoop.ssp", "application/x-ssp-package"),
];

/// The download operation, with the schema its query refers to.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::with_openapi(Schemas::openapi()).routes(routes!(download))
}

/// The schemas of this module's operation that no body or response brings in.
#[derive(OpenApi)]
#[openapi(components(schemas(FmiVersion)))]
struct Schemas;

/// The archive that has no FMI 3.0 variant.
const SSP: &str = "ClosedLoop";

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
    /// `2` (default) or `3`: the FMI version of the archive (FMUs only; the SSP holds the FMI 2.0 units).
    #[param(value_type = Option<FmiVersion>, example = "3")]
    pub fmi_version: Option<FmiVersion>,
}

/// Downloads an FMU (`FtcController` or `UavPlant`) when it has been built: FMI 2.0
/// by default, FMI 3.0 with `?fmi_version=3`, both declaring Model Exchange and
/// Co-Simulation; or the closed loop of both as an SSP 1.0 archive (`ClosedLoop`).
#[utoipa::path(
    get,
    path = "/fmus/{name}",
    operation_id = "downloadFmu",
    tag = "fmus",
    params(("name" = String, Path, description = "`FtcController` or `UavPlant` (an FMU), or `ClosedLoop` (both wired as an SSP 1.0 archive)", example = "FtcController"), FmuQuery),
    responses(
        (status = 200, description = "The FMU, or for `ClosedLoop` the SSP archive (zip archives)", content(
            ("application/octet-stream"),
            ("application/x-ssp-package"),
        )),
        (status = 422, description = "`fmi_version` is neither `2` nor `3`", body = crate::error::Problem, content_type = "application/problem+json"),
        NotFoundProblem,
    )
)]
pub async fn download(
    State(state): State<AppState>,
    Path(name): Path<String>,
    Params(query): Params<FmuQuery>,
) -> Result<impl IntoResponse, ApiError> {
    let Some((_, file, media_type)) = ARCHIVES.iter().find(|(n, ..)| *n == name) else {
        let known: Vec<&str> = ARCHIVES.iter().map(|(n, ..)| *n).collect();
        return Err(ApiError::NotFound(format!(
            "unknown FMU `{}`; known: {}",
            crate::error::echo(&name),
            known.join(", ")
        )));
    };
    let (dir, version) = match query.fmi_version.unwrap_or_default() {
        FmiVersion::Fmi2 => (state.config.fmu_dir.clone(), "2.0"),
        FmiVersion::Fmi3 if name == SSP => {
            return Err(ApiError::NotFound(format!(
                "`{SSP}` is an SSP of the FMI 2.0 units; it has no FMI 3.0 variant"
            )));
        }
        FmiVersion::Fmi3 => (state.config.fmu_dir.join("fmi3"), "3.0"),
    };
    let path = dir.join(file);
    let bytes = tokio::fs::read(&path).await.map_err(|e| {
        ApiError::NotFound(format!(
            "the FMI {version} {} is not available ({e}); build it with `cargo run --release -p ftc-fmu`",
            path.display()
        ))
    })?;
    let disposition = format!("attachment; filename=\"{file}\"");
    Ok(([(header::CONTENT_TYPE, (*media_type).to_owned()), (header::CONTENT_DISPOSITION, disposition)], bytes))
}

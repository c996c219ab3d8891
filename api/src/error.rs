//! The one error type of the service and its `application/problem+json` rendering (RFC 9457).

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use utoipa::ToSchema;

use ftc::ValidationError;

/// Media type of every error body.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// An RFC 9457 problem detail: what went wrong, and which field of the request caused it.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Problem {
    /// URI reference naming the kind of problem (`urn:ftc:problem:...`, or `about:blank` for plain HTTP errors).
    #[serde(rename = "type")]
    #[schema(example = "urn:ftc:problem:invalid-scenario")]
    pub kind: String,
    /// Short summary of the kind of problem.
    #[schema(example = "Invalid scenario")]
    pub title: String,
    /// The HTTP status code.
    #[schema(example = 422)]
    pub status: u16,
    /// What exactly was wrong with this request.
    #[schema(example = "must be a finite number > 0; got -0.001")]
    pub detail: String,
    /// JSON Pointer (RFC 6901) to the offending field of the request body; empty for the whole document.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = "/step")]
    pub field: Option<String>,
    /// The limit the request exceeded, where one applies (bytes, state-steps, ...).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit: Option<u64>,
}

/// Everything a request can fail with.
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// The body is not JSON (or breaks off); `field` is where the parser stopped.
    #[error("malformed JSON: {message}")]
    MalformedJson { field: String, message: String },
    /// A number in the body does not fit a finite double (e.g. `1e999`).
    #[error("number out of range")]
    NonFinite { field: String },
    /// The scenario was rejected by the core validation.
    #[error(transparent)]
    InvalidScenario(#[from] ValidationError),
    /// The campaign document was rejected by the core validation (`CampaignPlan::new`).
    #[error("invalid campaign: {0}")]
    InvalidCampaign(ValidationError),
    /// A query parameter is missing, malformed or out of range.
    #[error("invalid query parameter: {0}")]
    InvalidParameter(String),
    /// A limit of the service (cases per campaign, stored campaigns) would be exceeded.
    #[error("{detail}")]
    Limit { field: Option<String>, detail: String, limit: u64 },
    /// The figure cannot be drawn from these results.
    #[error("{0}")]
    Figure(String),
    /// The request does not fit the current state of the resource (resuming a completed campaign).
    #[error("{0}")]
    Conflict(String),
    /// The run would take more state-steps than one request may.
    #[error("compute budget exceeded")]
    BudgetExceeded { work: u64, limit: u64 },
    /// The body is larger than the limit.
    #[error("request body too large")]
    BodyTooLarge { limit: u64 },
    /// The request has no `Content-Type: application/json`.
    #[error("unsupported media type")]
    UnsupportedMediaType,
    /// No representation matches the `Accept` header.
    #[error("not acceptable")]
    NotAcceptable,
    /// The service has an API token and the request did not send it.
    #[error("{0}")]
    Unauthorized(String),
    /// A named thing (preset, FMU, route) does not exist.
    #[error("{0}")]
    NotFound(String),
    /// Every worker is busy and the queue is full.
    #[error("overloaded")]
    Overloaded { retry_after: u64 },
    /// The computation did not finish within the per-request timeout.
    #[error("timed out")]
    Timeout { seconds: f64 },
    /// A plain HTTP error raised by the framework or a middleware (405, 408, ...).
    #[error("{0}")]
    Http(StatusCode),
    /// A bug: a worker panicked or an encoder failed.
    #[error("internal error: {0}")]
    Internal(String),
}

impl From<crate::campaigns::store::StoreError> for ApiError {
    fn from(e: crate::campaigns::store::StoreError) -> Self {
        use crate::campaigns::store::StoreError;
        match e {
            StoreError::NotFound(_) => Self::NotFound(e.to_string()),
            StoreError::Full { max } => Self::Limit { field: None, detail: e.to_string(), limit: max as u64 },
            StoreError::Backend(_) => Self::Internal(e.to_string()),
        }
    }
}

impl ApiError {
    fn status(&self) -> StatusCode {
        match self {
            Self::MalformedJson { .. } => StatusCode::BAD_REQUEST,
            Self::NonFinite { .. }
            | Self::InvalidScenario(_)
            | Self::InvalidCampaign(_)
            | Self::InvalidParameter(_)
            | Self::Limit { .. }
            | Self::Figure(_)
            | Self::BudgetExceeded { .. } => StatusCode::UNPROCESSABLE_ENTITY,
            Self::Conflict(_) => StatusCode::CONFLICT,
            Self::Unauthorized(_) => StatusCode::UNAUTHORIZED,
            Self::BodyTooLarge { .. } => StatusCode::PAYLOAD_TOO_LARGE,
            Self::UnsupportedMediaType => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            Self::NotAcceptable => StatusCode::NOT_ACCEPTABLE,
            Self::NotFound(_) => StatusCode::NOT_FOUND,
            Self::Overloaded { .. } | Self::Timeout { .. } => StatusCode::SERVICE_UNAVAILABLE,
            Self::Http(status) => *status,
            Self::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    /// The problem document of this error.
    pub fn problem(&self) -> Problem {
        let status = self.status();
        let (slug, title, detail, field, limit) = match self {
            Self::MalformedJson { field, message } => ("malformed-json", "Malformed JSON", message.clone(), Some(field.clone()), None),
            Self::NonFinite { field } => (
                "non-finite-number",
                "Non-finite number",
                "a number does not fit a finite double-precision value".to_owned(),
                Some(field.clone()),
                None,
            ),
            Self::InvalidScenario(e) => ("invalid-scenario", "Invalid scenario", e.message.clone(), Some(e.field.clone()), None),
            Self::InvalidCampaign(e) => ("invalid-campaign", "Invalid campaign", e.message.clone(), Some(e.field.clone()), None),
            Self::InvalidParameter(detail) => ("invalid-parameter", "Invalid query parameter", detail.clone(), None, None),
            Self::Limit { field, detail, limit } => ("limit", "Limit exceeded", detail.clone(), field.clone(), Some(*limit)),
            Self::Figure(detail) => ("figure", "Figure unavailable", detail.clone(), None, None),
            Self::Conflict(detail) => ("conflict", "Conflict", detail.clone(), None, None),
            Self::Unauthorized(detail) => ("unauthorized", "Unauthorized", detail.clone(), None, None),
            Self::BudgetExceeded { work, limit } => (
                "compute-budget",
                "Compute budget exceeded",
                format!(
                    "the run needs {work} state-steps (integration steps x {} states), more than the limit of {limit} per request; shorten duration or enlarge step",
                    crate::budget::STATES
                ),
                Some("/duration".to_owned()),
                Some(*limit),
            ),
            Self::BodyTooLarge { limit } => {
                ("body-too-large", "Request body too large", format!("the body exceeds the limit of {limit} bytes"), None, Some(*limit))
            }
            Self::UnsupportedMediaType => (
                "unsupported-media-type",
                "Unsupported media type",
                "send the scenario with `Content-Type: application/json`".to_owned(),
                None,
                None,
            ),
            Self::NotAcceptable => (
                "not-acceptable",
                "Not acceptable",
                "results are available as `application/json` or `text/csv`".to_owned(),
                None,
                None,
            ),
            Self::NotFound(detail) => ("not-found", "Not found", detail.clone(), None, None),
            Self::Overloaded { retry_after } => (
                "overloaded",
                "Overloaded",
                format!("every worker is busy and the queue is full; retry in {retry_after} s"),
                None,
                None,
            ),
            Self::Timeout { seconds } => (
                "timeout",
                "Timed out",
                format!("the computation did not finish within {seconds} s; shorten the run or retry when the service is less busy"),
                None,
                None,
            ),
            Self::Http(status) => {
                let reason = status.canonical_reason().unwrap_or("HTTP error");
                return Problem {
                    kind: "about:blank".to_owned(),
                    title: reason.to_owned(),
                    status: status.as_u16(),
                    detail: reason.to_owned(),
                    field: None,
                    limit: None,
                };
            }
            Self::Internal(message) => ("internal", "Internal error", message.clone(), None, None),
        };
        Problem {
            kind: format!("urn:ftc:problem:{slug}"),
            title: title.to_owned(),
            status: status.as_u16(),
            detail,
            field,
            limit,
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        if let Self::Internal(message) = &self {
            tracing::error!(%message, "internal error");
        }
        let problem = self.problem();
        let body = serde_json::to_vec(&problem).expect("a problem serializes");
        let mut response =
            (self.status(), [(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON))], body).into_response();
        match self {
            Self::Overloaded { retry_after } => {
                response.headers_mut().insert(header::RETRY_AFTER, HeaderValue::from(retry_after));
            }
            Self::Unauthorized(_) => {
                response.headers_mut().insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
            }
            _ => {}
        }
        response
    }
}

/// Middleware: gives the bodiless error responses of the framework and of tower-http
/// (405, 408, 413, ...) a problem+json body, so every error has the same shape.
pub async fn problem_for_bare_errors(response: Response) -> Response {
    let status = response.status();
    if (status.is_client_error() || status.is_server_error()) && !response.headers().contains_key(header::CONTENT_TYPE)
    {
        let (parts, _) = response.into_parts();
        let mut problem = ApiError::Http(status).into_response();
        for (name, value) in &parts.headers {
            if name != header::CONTENT_LENGTH {
                problem.headers_mut().entry(name).or_insert_with(|| value.clone());
            }
        }
        return problem;
    }
    response
}

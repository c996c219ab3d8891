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

/// Seconds a client is asked to wait (`Retry-After`) while the job store is unreachable.
const STORE_RETRY: u64 = 5;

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
    /// The benchmark request names an unknown design or case.
    #[error("invalid benchmark: {0}")]
    InvalidBenchmark(ValidationError),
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
    BudgetExceeded(#[from] crate::budget::Exceeded),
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
    /// Every worker is busy and the queue is full, or the response memory is taken.
    #[error("overloaded")]
    Overloaded { retry_after: u64 },
    /// The client has its limit of computations in flight already.
    #[error("too many requests")]
    TooManyRequests { limit: u64, retry_after: u64 },
    /// The computation did not finish within the per-request timeout.
    #[error("timed out")]
    Timeout { seconds: f64 },
    /// A plain HTTP error raised by the framework or a middleware (405, 408, ...).
    #[error("{0}")]
    Http(StatusCode),
    /// A stored job cannot be read back (the store's file was damaged).
    #[error("{0}")]
    Damaged(String),
    /// The job store's database cannot be reached now (the service takes no work until it is back).
    #[error("{0}")]
    StoreUnavailable(String),
    /// A bug: a worker panicked or an encoder failed.
    #[error("internal error: {0}")]
    Internal(String),
}

impl ApiError {
    fn status(&self) -> StatusCode {
        match self {
            Self::MalformedJson { .. } => StatusCode::BAD_REQUEST,
            Self::NonFinite { .. }
            | Self::InvalidScenario(_)
            | Self::InvalidCampaign(_)
            | Self::InvalidBenchmark(_)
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
            Self::Overloaded { .. } | Self::Timeout { .. } | Self::StoreUnavailable(_) => {
                StatusCode::SERVICE_UNAVAILABLE
            }
            Self::TooManyRequests { .. } => StatusCode::TOO_MANY_REQUESTS,
            Self::Http(status) => *status,
            Self::Internal(_) | Self::Damaged(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    /// The problem document of this error.
    pub fn problem(&self) -> Problem {
        let status = self.status();
        let (slug, title, detail, field, limit) = match self {
            Self::MalformedJson { field, message } => ("malformed-json", "Malformed JSON", user_terms(message), Some(field.clone()), None),
            Self::NonFinite { field } => (
                "non-finite-number",
                "Non-finite number",
                "a number does not fit a finite double-precision value".to_owned(),
                Some(field.clone()),
                None,
            ),
            Self::InvalidScenario(e) => ("invalid-scenario", "Invalid scenario", user_terms(&e.message), Some(e.field.clone()), None),
            Self::InvalidCampaign(e) => ("invalid-campaign", "Invalid campaign", user_terms(&e.message), Some(e.field.clone()), None),
            Self::InvalidBenchmark(e) => ("invalid-benchmark", "Invalid benchmark", user_terms(&e.message), Some(e.field.clone()), None),
            Self::InvalidParameter(detail) => ("invalid-parameter", "Invalid query parameter", user_terms(detail), None, None),
            Self::Limit { field, detail, limit } => ("limit", "Limit exceeded", detail.clone(), field.clone(), Some(*limit)),
            Self::Figure(detail) => ("figure", "Figure unavailable", detail.clone(), None, None),
            Self::Conflict(detail) => ("conflict", "Conflict", detail.clone(), None, None),
            Self::Unauthorized(detail) => ("unauthorized", "Unauthorized", detail.clone(), None, None),
            Self::BudgetExceeded(e) => {
                ("compute-budget", "Compute budget exceeded", e.to_string(), Some(e.field.clone()), Some(e.limit))
            }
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
            Self::NotFound(detail) => ("not-found", "Not found", user_terms(detail), None, None),
            Self::Overloaded { retry_after } => (
                "overloaded",
                "Overloaded",
                format!("every worker is busy and the queue is full; retry in {retry_after} s"),
                None,
                None,
            ),
            Self::TooManyRequests { limit, retry_after } => (
                "too-many-requests",
                "Too many requests",
                format!("this client has {limit} computations in flight, the most it may have at once; retry in {retry_after} s, once one has finished"),
                None,
                Some(*limit),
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
            Self::Damaged(detail) => ("damaged-campaign", "Damaged campaign", detail.clone(), None, None),
            Self::StoreUnavailable(detail) => (
                "store-unavailable",
                "Job store unavailable",
                format!("{detail}; retry in {STORE_RETRY} s"),
                None,
                None,
            ),
            // The text of an internal error stays in the log (with the request id), out of the answer.
            Self::Internal(_) => (
                "internal",
                "Internal error",
                "the service failed to answer this request; the failure is logged under the `x-request-id` of this response".to_owned(),
                None,
                None,
            ),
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
        match &self {
            Self::Internal(cause) => tracing::error!(%cause, "internal error"),
            Self::Damaged(cause) => tracing::error!(%cause, "damaged campaign"),
            Self::StoreUnavailable(cause) => tracing::warn!(%cause, "job store unavailable"),
            _ => {}
        }
        let problem = self.problem();
        let body = serde_json::to_vec(&problem).expect("a problem serializes");
        let mut response =
            (self.status(), [(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON))], body).into_response();
        match self {
            Self::Overloaded { retry_after } | Self::TooManyRequests { retry_after, .. } => {
                response.headers_mut().insert(header::RETRY_AFTER, HeaderValue::from(retry_after));
            }
            Self::StoreUnavailable(_) => {
                response.headers_mut().insert(header::RETRY_AFTER, HeaderValue::from(STORE_RETRY));
            }
            Self::Unauthorized(_) => {
                response.headers_mut().insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
            }
            _ => {}
        }
        response
    }
}

/// Middleware: gives the error responses of the framework and of tower-http that are
/// bodiless or plain text (405, 408, 413, a malformed path, ...) a problem+json body, so
/// every error has the same shape.
pub async fn problem_for_bare_errors(response: Response) -> Response {
    let status = response.status();
    let problem = response.headers().get(header::CONTENT_TYPE).is_some_and(|v| v.as_bytes() == PROBLEM_JSON.as_bytes());
    if (status.is_client_error() || status.is_server_error()) && !problem {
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

/// Longest request target the service reads (bytes); longer: 414.
pub const MAX_URI: usize = 8 * 1024;
/// Most bytes of request headers the service reads (names and values); more: 431.
pub const MAX_HEADERS: usize = 16 * 1024;

/// Middleware: answers 414 and 431 problem+json to a request target or headers beyond the
/// service's limits, before any handler (the HTTP parser's own, larger limits answer bare).
pub async fn request_limits(request: axum::extract::Request, next: axum::middleware::Next) -> Response {
    let uri = request.uri().to_string().len();
    let headers: usize = request.headers().iter().map(|(name, value)| name.as_str().len() + value.len()).sum();
    let refuse = |status: StatusCode, detail: String, limit: usize| {
        let mut problem = ApiError::Http(status).problem();
        problem.detail = detail;
        problem.limit = Some(limit as u64);
        let body = serde_json::to_vec(&problem).expect("a problem serializes");
        (status, [(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON))], body).into_response()
    };
    if uri > MAX_URI {
        return refuse(
            StatusCode::URI_TOO_LONG,
            format!("the request target has {uri} bytes, more than the limit of {MAX_URI}"),
            MAX_URI,
        );
    }
    if headers > MAX_HEADERS {
        return refuse(
            StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
            format!("the request headers have {headers} bytes, more than the limit of {MAX_HEADERS}"),
            MAX_HEADERS,
        );
    }
    next.run(request).await
}

/// Longest piece of the client's input a message repeats.
pub const ECHO: usize = 64;

/// `text` for a message: at most [`ECHO`] characters, the cut marked.
pub fn echo(text: &str) -> String {
    match text.char_indices().nth(ECHO) {
        Some((end, _)) => format!("{}… ({} characters)", &text[..end], text.chars().count()),
        None => text.to_owned(),
    }
}

/// What the deserializers call the types of this API, in the client's terms.
const TYPE_NAMES: [(&str, &str); 14] = [
    ("usize", "a whole number >= 0"),
    ("u64", "a whole number >= 0"),
    ("u32", "a whole number >= 0"),
    ("u16", "a whole number >= 0"),
    ("u8", "a whole number >= 0"),
    ("isize", "a whole number"),
    ("i64", "a whole number"),
    ("i32", "a whole number"),
    ("i16", "a whole number"),
    ("i8", "a whole number"),
    ("f64", "a number"),
    ("f32", "a number"),
    ("bool", "true or false"),
    ("char", "a character"),
];

/// A message of a validator or deserializer in the client's terms: no Rust type names
/// (`expected usize`, `expected struct Gains`), no framework prefix, long numbers in
/// exponent form (`1e-300`, not 300 digits) and at most a few hundred characters.
pub fn user_terms(message: &str) -> String {
    const LONGEST: usize = 400;
    let message = message.strip_prefix("Failed to deserialize query string: ").unwrap_or(message);
    let mut words: Vec<String> = Vec::new();
    let mut tokens = message.split(' ').peekable();
    while let Some(token) = tokens.next() {
        let (core, tail) = token.split_at(token.trim_end_matches([',', ';', ':', ')', '`']).len());
        let previous = words.last().map(String::as_str);
        if previous == Some("expected") {
            if let Some((_, name)) = TYPE_NAMES.iter().find(|(rust, _)| *rust == core) {
                words.push(format!("{name}{tail}"));
                continue;
            }
            if matches!(core, "struct" | "enum") && tokens.peek().is_some() {
                let named = tokens.next().unwrap_or_default();
                let tail = &named[named.trim_end_matches([',', ';', ':', ')', '`']).len()..];
                words.push(format!(
                    "{}{tail}",
                    if core == "enum" { "one of the names listed in the API" } else { "an object" }
                ));
                continue;
            }
        }
        words.push(shorten_number(core) + tail);
    }
    let text = words.join(" ").replace("invalid digit found in string", "not a whole number >= 0");
    match text.char_indices().nth(LONGEST) {
        Some((end, _)) => format!("{}…", &text[..end]),
        None => text,
    }
}

/// A decimal longer than 24 characters (`0.000…1`) in exponent form; anything else unchanged.
fn shorten_number(token: &str) -> String {
    let digits = token.trim_start_matches('`');
    match digits.parse::<f64>() {
        Ok(value) if digits.len() > 24 && value.is_finite() => {
            format!("{}{value:e}", &token[..token.len() - digits.len()])
        }
        _ => token.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_in_the_clients_terms() {
        assert_eq!(
            user_terms("invalid type: floating point `1e30`, expected usize"),
            "invalid type: floating point `1e30`, expected a whole number >= 0"
        );
        assert_eq!(
            user_terms("invalid value: integer `-1`, expected u64"),
            "invalid value: integer `-1`, expected a whole number >= 0"
        );
        assert_eq!(
            user_terms("invalid type: string \"x\", expected struct Gains"),
            "invalid type: string \"x\", expected an object"
        );
        assert_eq!(
            user_terms("Failed to deserialize query string: offset: invalid digit found in string"),
            "offset: not a whole number >= 0"
        );
        let tiny = format!("must lie within [1e-13, 0.1]; got {}", 1e-300);
        assert_eq!(user_terms(&tiny), "must lie within [1e-13, 0.1]; got 1e-300");
        assert_eq!(user_terms(&"x".repeat(5000)).chars().count(), 401);
        assert_eq!(echo(&"n".repeat(10_000)), format!("{}… (10000 characters)", "n".repeat(ECHO)));
        assert_eq!(echo("UavPlant"), "UavPlant");
    }
}

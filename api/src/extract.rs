//! Typed extractors: the scenario body (validated by the core) and the result format (from `Accept`).

use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::http::request::Parts;
use axum::http::{header, HeaderMap, StatusCode};
use bytes::Bytes;
use serde_json::Value;

use ftc::Scenario;

use crate::error::ApiError;
use crate::state::AppState;

/// A scenario document from a JSON body, merged over its preset and validated by
/// [`Scenario::from_value`], the same code the CLI uses.
#[derive(Debug, Clone)]
pub struct ScenarioJson(pub Scenario);

impl FromRequest<AppState> for ScenarioJson {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &AppState) -> Result<Self, Self::Rejection> {
        Ok(Self(Scenario::from_value(json_body(req, state).await?)?))
    }
}

/// The JSON body of `req`: sent as JSON, within the body limit, parsed (errors name where it broke).
pub async fn json_body(req: Request, state: &AppState) -> Result<Value, ApiError> {
    if !is_json(req.headers()) {
        return Err(ApiError::UnsupportedMediaType);
    }
    let limit = state.config.body_limit as u64;
    // A body announced larger than the limit is refused before a byte of it is read.
    let announced = req.headers().get(header::CONTENT_LENGTH).and_then(|v| v.to_str().ok()?.parse::<u64>().ok());
    if announced.is_some_and(|length| length > limit) {
        return Err(ApiError::BodyTooLarge { limit });
    }
    let body = Bytes::from_request(req, state).await.map_err(|rejection| match rejection.status() {
        StatusCode::PAYLOAD_TOO_LARGE => ApiError::BodyTooLarge { limit },
        status => ApiError::Http(status),
    })?;
    parse(&body)
}

/// `application/json` or any `+json` media type, parameters allowed.
fn is_json(headers: &HeaderMap) -> bool {
    let Some(value) = headers.get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()) else {
        return false;
    };
    let essence = value.split(';').next().unwrap_or_default().trim().to_ascii_lowercase();
    essence == "application/json" || (essence.starts_with("application/") && essence.ends_with("+json"))
}

/// Parses JSON text, naming where it broke as a JSON Pointer.
fn parse(body: &[u8]) -> Result<Value, ApiError> {
    let mut deserializer = serde_json::Deserializer::from_slice(body);
    let value = serde_path_to_error::deserialize(&mut deserializer).map_err(|e| {
        let field = ftc::error::pointer(e.path());
        json_error(field, e.into_inner())
    })?;
    deserializer.end().map_err(|e| json_error(String::new(), e))?;
    Ok(value)
}

fn json_error(field: String, error: serde_json::Error) -> ApiError {
    let message = error.to_string();
    // serde_json reports numbers beyond the double range (1e999) as a syntax error.
    if message.starts_with("number out of range") {
        ApiError::NonFinite { field }
    } else {
        ApiError::MalformedJson { field, message }
    }
}

/// The representation of a result the client asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResultFormat {
    Json,
    Csv,
    /// An Arrow IPC stream (`application/vnd.apache.arrow.stream`).
    Arrow,
}

impl<S: Send + Sync> FromRequestParts<S> for ResultFormat {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, Self::Rejection> {
        let accept =
            parts.headers.get_all(header::ACCEPT).iter().filter_map(|v| v.to_str().ok()).collect::<Vec<_>>().join(",");
        negotiate(&accept).ok_or(ApiError::NotAcceptable)
    }
}

/// Picks JSON, CSV or Arrow from an `Accept` header: the highest quality wins, JSON on a tie or when absent.
fn negotiate(accept: &str) -> Option<ResultFormat> {
    if accept.trim().is_empty() {
        return Some(ResultFormat::Json);
    }
    let mut best: Option<(f32, ResultFormat)> = None;
    for range in accept.split(',') {
        let mut params = range.split(';');
        let media = params.next().unwrap_or_default().trim().to_ascii_lowercase();
        let quality = params
            .filter_map(|p| p.trim().strip_prefix("q=").and_then(|q| q.trim().parse::<f32>().ok()))
            .next()
            .unwrap_or(1.0);
        let format = match media.as_str() {
            "application/json" | "application/*" | "*/*" => ResultFormat::Json,
            "text/csv" | "text/*" => ResultFormat::Csv,
            ftc::arrow::MEDIA_TYPE => ResultFormat::Arrow,
            _ => continue,
        };
        if quality > 0.0
            && best.is_none_or(|(q, f)| quality > q || (quality == q && format == ResultFormat::Json && f != format))
        {
            best = Some((quality, format));
        }
    }
    best.map(|(_, format)| format)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accept_negotiation() {
        assert_eq!(negotiate(""), Some(ResultFormat::Json));
        assert_eq!(negotiate("text/csv"), Some(ResultFormat::Csv));
        assert_eq!(negotiate("text/csv;q=0.9, application/json"), Some(ResultFormat::Json));
        assert_eq!(negotiate("application/json;q=0.5, text/csv"), Some(ResultFormat::Csv));
        assert_eq!(negotiate("*/*"), Some(ResultFormat::Json));
        assert_eq!(negotiate("image/png"), None);
        assert_eq!(negotiate("text/csv;q=0"), None);
        assert_eq!(negotiate("application/vnd.apache.arrow.stream"), Some(ResultFormat::Arrow));
        assert_eq!(negotiate("application/vnd.apache.arrow.stream, application/json;q=0.5"), Some(ResultFormat::Arrow));
    }

    #[test]
    fn parse_errors_name_the_place() {
        assert!(matches!(parse(b"{\"step\": 1e999}"), Err(ApiError::NonFinite { field }) if field == "/step"));
        assert!(
            matches!(parse(b"{\"gains\": {\"P\": [1, 2,"), Err(ApiError::MalformedJson { field, .. }) if field == "/gains/P")
        );
        assert!(matches!(parse(b"{} x"), Err(ApiError::MalformedJson { field, .. }) if field.is_empty()));
        assert_eq!(parse(b" {\"duration\": 2} ").unwrap(), serde_json::json!({"duration": 2}));
    }
}

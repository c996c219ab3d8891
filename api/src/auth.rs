//! The optional API token (`--api-token` / `FTC_API_TOKEN`): the requests that create,
//! cancel or resume campaigns must send `Authorization: Bearer TOKEN`; reads stay open
//! unless `--api-token-reads` (then every `/v1` request but `GET /v1/health`).

use axum::extract::{Request, State};
use axum::http::{header, HeaderMap, Method};
use axum::middleware::Next;
use axum::response::Response;

use crate::error::ApiError;
use crate::state::AppState;

/// Whether a request of `method` on `path` needs the token.
fn needs_token(method: &Method, path: &str, reads: bool) -> bool {
    let read = matches!(*method, Method::GET | Method::HEAD | Method::OPTIONS);
    match path.strip_prefix("/v1/") {
        Some("health") => false,
        Some(rest) if rest == "campaigns" || rest.starts_with("campaigns/") => reads || !read,
        Some(_) => reads,
        None => false,
    }
}

/// Compares in time independent of where the texts differ.
fn same(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |diff, (x, y)| diff | (x ^ y)) == 0
}

/// Checks that `headers` carry `token` as a bearer token.
fn check(headers: &HeaderMap, token: &str) -> Result<(), ApiError> {
    let sent = headers.get(header::AUTHORIZATION).and_then(|v| v.to_str().ok());
    match sent.and_then(|v| v.strip_prefix("Bearer ")) {
        Some(sent) if same(sent.trim().as_bytes(), token.as_bytes()) => Ok(()),
        Some(_) => Err(ApiError::Unauthorized("the bearer token is wrong".to_owned())),
        None => Err(ApiError::Unauthorized(
            "this request needs the service's API token as `Authorization: Bearer TOKEN`".to_owned(),
        )),
    }
}

/// Middleware: answers 401 problem+json to a request that needs the token and lacks it.
pub async fn require_token(State(state): State<AppState>, request: Request, next: Next) -> Result<Response, ApiError> {
    if let Some(token) = &state.config.api_token {
        if needs_token(request.method(), request.uri().path(), state.config.api_token_reads) {
            check(request.headers(), &token.0)?;
        }
    }
    Ok(next.run(request).await)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn campaign_mutations_need_the_token_and_reads_only_when_asked() {
        assert!(needs_token(&Method::POST, "/v1/campaigns", false));
        assert!(needs_token(&Method::DELETE, "/v1/campaigns/abc", false));
        assert!(needs_token(&Method::POST, "/v1/campaigns/abc/resume", false));
        assert!(!needs_token(&Method::GET, "/v1/campaigns/abc", false));
        assert!(!needs_token(&Method::POST, "/v1/simulations", false));
        assert!(needs_token(&Method::GET, "/v1/campaigns/abc", true));
        assert!(needs_token(&Method::POST, "/v1/simulations", true));
        assert!(!needs_token(&Method::GET, "/v1/health", true));
        assert!(!needs_token(&Method::GET, "/docs", true));
        let mut headers = HeaderMap::new();
        assert!(matches!(check(&headers, "t0k"), Err(ApiError::Unauthorized(m)) if m.contains("Bearer")));
        headers.insert(header::AUTHORIZATION, "Bearer nope".parse().unwrap());
        assert!(check(&headers, "t0k").is_err());
        headers.insert(header::AUTHORIZATION, "Bearer t0k".parse().unwrap());
        assert!(check(&headers, "t0k").is_ok());
    }
}

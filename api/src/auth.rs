//! The optional API token (`--api-token` / `FTC_API_TOKEN`): the requests that create,
//! cancel or resume campaigns, or create or cancel benchmark runs, must send `Authorization: Bearer TOKEN`; reads stay open
//! unless `--api-token-reads` (then every `/v1` request but `GET /v1/health` and `/v1/ready`); the
//! computations (simulations, comparisons, plots) with `--api-token-compute`.
//! The scheme is case-insensitive (RFC 9110 section 11.1).

use axum::extract::{Request, State};
use axum::http::{header, HeaderMap, Method};
use axum::middleware::Next;
use axum::response::Response;

use std::sync::Arc;

use crate::config::Config;
use crate::error::ApiError;

/// Which requests need the token besides the campaign and benchmark mutations.
#[derive(Debug, Clone, Copy, Default)]
struct Scope {
    reads: bool,
    compute: bool,
}

/// The `/v1` routes that run computations on the pool (`POST` only).
pub const COMPUTE: [&str; 3] = ["simulations", "comparisons", "plots"];

/// Whether a request of `method` on `path` is a computation (see [`COMPUTE`]).
pub fn is_compute(method: &Method, path: &str) -> bool {
    *method == Method::POST && path.strip_prefix("/v1/").is_some_and(|rest| COMPUTE.contains(&rest))
}

/// Whether a request of `method` on `path` needs the token.
fn needs_token(method: &Method, path: &str, scope: Scope) -> bool {
    let read = matches!(*method, Method::GET | Method::HEAD | Method::OPTIONS);
    if scope.compute && is_compute(method, path) {
        return true;
    }
    match path.strip_prefix("/v1/") {
        Some("health" | "ready") => false,
        Some(rest) if matches!(rest.split('/').next(), Some("campaigns" | "benchmarks")) => scope.reads || !read,
        Some(_) => scope.reads,
        None => false,
    }
}

/// The credentials of an `Authorization: Bearer TOKEN` header, the scheme in any case.
fn bearer(headers: &HeaderMap) -> Option<&str> {
    let sent = headers.get(header::AUTHORIZATION)?.to_str().ok()?.trim_start();
    let (scheme, credentials) = sent.split_once(' ')?;
    scheme.eq_ignore_ascii_case("bearer").then(|| credentials.trim())
}

/// Whether `headers` carry the service's token (none configured: never).
pub fn holds_token(config: &Config, headers: &HeaderMap) -> bool {
    let token = config.api_token.as_ref();
    token.is_some_and(|token| bearer(headers).is_some_and(|sent| same(sent.as_bytes(), token.0.as_bytes())))
}

/// Compares in time independent of where the texts differ.
fn same(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |diff, (x, y)| diff | (x ^ y)) == 0
}

/// Checks that `headers` carry `token` as a bearer token.
fn check(headers: &HeaderMap, token: &str) -> Result<(), ApiError> {
    match bearer(headers) {
        Some(sent) if same(sent.as_bytes(), token.as_bytes()) => Ok(()),
        Some(_) => Err(ApiError::Unauthorized("the bearer token is wrong".to_owned())),
        None => Err(ApiError::Unauthorized(
            "this request needs the service's API token as `Authorization: Bearer TOKEN`".to_owned(),
        )),
    }
}

/// Middleware: answers 401 problem+json to a request that needs the token and lacks it.
pub async fn require_token(
    State(config): State<Arc<Config>>,
    request: Request,
    next: Next,
) -> Result<Response, ApiError> {
    if let Some(token) = &config.api_token {
        let scope = Scope { reads: config.api_token_reads, compute: config.api_token_compute };
        if needs_token(request.method(), request.uri().path(), scope) {
            check(request.headers(), &token.0)?;
        }
    }
    Ok(next.run(request).await)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn campaign_mutations_need_the_token_and_reads_and_compute_only_when_asked() {
        let none = Scope::default();
        let reads = Scope { reads: true, compute: false };
        let compute = Scope { reads: false, compute: true };
        assert!(needs_token(&Method::POST, "/v1/campaigns", none));
        assert!(needs_token(&Method::DELETE, "/v1/campaigns/abc", none));
        assert!(needs_token(&Method::DELETE, "/v1/benchmarks/abc", none));
        assert!(needs_token(&Method::POST, "/v1/campaigns/abc/resume", none));
        assert!(!needs_token(&Method::GET, "/v1/campaigns/abc", none));
        assert!(!needs_token(&Method::POST, "/v1/simulations", none));
        assert!(needs_token(&Method::GET, "/v1/campaigns/abc", reads));
        assert!(needs_token(&Method::POST, "/v1/simulations", reads));
        assert!(!needs_token(&Method::GET, "/v1/health", reads));
        assert!(!needs_token(&Method::GET, "/v1/ready", reads));
        assert!(!needs_token(&Method::GET, "/docs", reads));
        for route in ["/v1/simulations", "/v1/comparisons", "/v1/plots"] {
            assert!(needs_token(&Method::POST, route, compute), "{route}");
        }
        assert!(!needs_token(&Method::GET, "/v1/presets", compute));
        assert!(!needs_token(&Method::GET, "/v1/campaigns/abc", compute));
        let mut headers = HeaderMap::new();
        assert!(matches!(check(&headers, "t0k"), Err(ApiError::Unauthorized(m)) if m.contains("Bearer")));
        headers.insert(header::AUTHORIZATION, "Bearer nope".parse().unwrap());
        assert!(check(&headers, "t0k").is_err());
        headers.insert(header::AUTHORIZATION, "Bearer t0k".parse().unwrap());
        assert!(check(&headers, "t0k").is_ok());
        headers.insert(header::AUTHORIZATION, "bearer  t0k".parse().unwrap());
        assert!(check(&headers, "t0k").is_ok(), "the scheme is case-insensitive");
        headers.insert(header::AUTHORIZATION, "Basic t0k".parse().unwrap());
        assert!(check(&headers, "t0k").is_err());
    }
}

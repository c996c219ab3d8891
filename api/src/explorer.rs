//! The scenario explorer: a single page at `GET /` that drives the API from a browser.
//!
//! The page (`api/explorer/`: HTML, CSS and plain JavaScript, no build step) is embedded in
//! the binary and loads nothing from outside the service: its `Content-Security-Policy`
//! allows only its own origin, and `blob:` images for the figures it fetched. Each file is
//! answered with `Cache-Control: no-cache` and an `ETag` computed at compile time from its
//! content, so a browser revalidates it (304) and never keeps a page older than the binary.
//! These routes are not part of the OpenAPI document.

use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;

/// What the page may load: its own origin only (figures are `blob:` URLs of fetched SVG).
const CONTENT_SECURITY_POLICY: &str =
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob:; connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

/// One embedded file.
struct Asset {
    body: &'static str,
    content_type: &'static str,
    hash: u64,
}

/// FNV-1a, at compile time: the content hash behind the `ETag`.
const fn fnv1a(bytes: &[u8]) -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    let mut i = 0;
    while i < bytes.len() {
        hash = (hash ^ bytes[i] as u64).wrapping_mul(0x0100_0000_01b3);
        i += 1;
    }
    hash
}

impl Asset {
    const fn new(body: &'static str, content_type: &'static str) -> Self {
        Self { body, content_type, hash: fnv1a(body.as_bytes()) }
    }

    /// The file, or 304 when `If-None-Match` names its `ETag`.
    fn respond(&self, request: &HeaderMap) -> Response {
        let etag = format!("\"{:016x}\"", self.hash);
        let fresh = request
            .get(header::IF_NONE_MATCH)
            .and_then(|v| v.to_str().ok())
            .is_some_and(|tags| tags.split(',').any(|tag| tag.trim() == etag || tag.trim() == "*"));
        let mut response = if fresh {
            StatusCode::NOT_MODIFIED.into_response()
        } else {
            ([(header::CONTENT_TYPE, self.content_type), (header::X_CONTENT_TYPE_OPTIONS, "nosniff")], self.body)
                .into_response()
        };
        let headers = response.headers_mut();
        headers.insert(header::ETAG, HeaderValue::from_str(&etag).expect("a hex ETag is a valid header"));
        headers.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
        response
    }
}

static PAGE: Asset = Asset::new(include_str!("../explorer/index.html"), "text/html; charset=utf-8");
static SCRIPT: Asset = Asset::new(include_str!("../explorer/explorer.js"), "text/javascript; charset=utf-8");
static STYLE: Asset = Asset::new(include_str!("../explorer/explorer.css"), "text/css; charset=utf-8");
static ICON: Asset = Asset::new(include_str!("../explorer/favicon.svg"), "image/svg+xml");

async fn page(request: HeaderMap) -> Response {
    let mut response = PAGE.respond(&request);
    response.headers_mut().insert(header::CONTENT_SECURITY_POLICY, HeaderValue::from_static(CONTENT_SECURITY_POLICY));
    response
}

/// `GET /` (the page) and its files under `/explorer/`.
pub fn router<S: Clone + Send + Sync + 'static>() -> Router<S> {
    Router::new()
        .route("/", get(page))
        .route("/explorer/explorer.js", get(|request: HeaderMap| async move { SCRIPT.respond(&request) }))
        .route("/explorer/explorer.css", get(|request: HeaderMap| async move { STYLE.respond(&request) }))
        .route("/explorer/favicon.svg", get(|request: HeaderMap| async move { ICON.respond(&request) }))
}

#[cfg(test)]
mod tests {
    use axum::body::Body;
    use axum::http::Request;
    use tower::ServiceExt as _;

    use super::*;

    async fn get(path: &str, if_none_match: Option<&str>) -> Response {
        let mut request = Request::get(path);
        if let Some(tag) = if_none_match {
            request = request.header(header::IF_NONE_MATCH, tag);
        }
        router::<()>().oneshot(request.body(Body::empty()).unwrap()).await.unwrap()
    }

    #[tokio::test]
    async fn every_file_has_its_type_an_etag_and_no_cache() {
        for (path, content_type) in [
            ("/", "text/html; charset=utf-8"),
            ("/explorer/explorer.js", "text/javascript; charset=utf-8"),
            ("/explorer/explorer.css", "text/css; charset=utf-8"),
            ("/explorer/favicon.svg", "image/svg+xml"),
        ] {
            let response = get(path, None).await;
            assert_eq!(response.status(), StatusCode::OK, "{path}");
            assert_eq!(response.headers()[header::CONTENT_TYPE], content_type, "{path}");
            assert_eq!(response.headers()[header::CACHE_CONTROL], "no-cache", "{path}");
            assert!(response.headers().contains_key(header::ETAG), "{path}");
        }
        let page = get("/", None).await;
        assert!(page.headers()[header::CONTENT_SECURITY_POLICY].to_str().unwrap().contains("connect-src 'self'"));
    }

    #[tokio::test]
    async fn a_matching_etag_answers_not_modified() {
        let etag = get("/explorer/explorer.js", None).await.headers()[header::ETAG].to_str().unwrap().to_owned();
        let response = get("/explorer/explorer.js", Some(&format!("\"other\", {etag}"))).await;
        assert_eq!(response.status(), StatusCode::NOT_MODIFIED);
        assert_eq!(get("/explorer/explorer.js", Some("\"other\"")).await.status(), StatusCode::OK);
    }
}

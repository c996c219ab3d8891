//! The router: routes, OpenAPI document, Swagger UI, the explorer page and the protective middleware.

use std::future::Future;
use std::time::Duration;

use axum::extract::DefaultBodyLimit;
use axum::http::{HeaderName, Request, StatusCode};
use axum::middleware::map_response;
use axum::Router;
use tokio::net::TcpListener;
use tower::ServiceBuilder;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::{DefaultOnFailure, DefaultOnResponse, TraceLayer};
use tracing::Level;
use utoipa::OpenApi as _;
use utoipa_axum::router::OpenApiRouter;
use utoipa_swagger_ui::SwaggerUi;

use crate::config::Config;
use crate::connection::{Peer, TimedListener};
use crate::error::{problem_for_bare_errors, request_limits, ApiError};
use crate::explorer;
use crate::openapi::ApiDoc;
use crate::routes;
use crate::state::AppState;

/// Path of the OpenAPI document the service serves.
pub const OPENAPI_PATH: &str = "/openapi.json";

/// Header carrying the request id (set when the client sends none, echoed in the response).
pub const REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

/// Time on top of the compute timeout for reading the request and writing the response head.
const IO_GRACE: Duration = Duration::from_secs(5);

fn split() -> (Router<AppState>, utoipa::openapi::OpenApi) {
    let (router, api) = OpenApiRouter::with_openapi(ApiDoc::openapi()).nest("/v1", routes::router()).split_for_parts();
    (router, crate::openapi::plants::for_every_plant(api))
}

/// The OpenAPI document of the service (what `/openapi.json` serves and `openapi.yaml` holds).
pub fn openapi() -> utoipa::openapi::OpenApi {
    split().1
}

/// The complete application on `state`.
pub fn app(state: AppState) -> Router {
    let (api, doc) = split();
    let request_timeout = state.config.timeout() + IO_GRACE;
    let body_limit = state.config.body_limit;
    api.merge(SwaggerUi::new("/docs").url(OPENAPI_PATH, doc))
        .merge(explorer::router())
        .fallback(|| async { ApiError::NotFound("no such route; the API is described at /openapi.json and /docs".to_owned()) })
        .layer(DefaultBodyLimit::max(body_limit))
        .layer(axum::middleware::from_fn_with_state(
            (state.clients.clone(), state.config.clone()),
            crate::clients::limit,
        ))
        .layer(axum::middleware::from_fn_with_state(state.config.clone(), crate::auth::require_token))
        .with_state(state)
        .layer(
            ServiceBuilder::new()
                .layer(SetRequestIdLayer::new(REQUEST_ID, MakeRequestUuid))
                .layer(
                    TraceLayer::new_for_http()
                        .make_span_with(|request: &Request<_>| {
                            let id = request.headers().get(REQUEST_ID).and_then(|v| v.to_str().ok()).unwrap_or_default();
                            // At ERROR level so that no filter drops it: every warning and error
                            // of a request is logged with its request id, whatever `RUST_LOG` says.
                            tracing::error_span!("request", request_id = id, method = %request.method(), uri = %request.uri())
                        })
                        .on_response(DefaultOnResponse::new().level(Level::INFO))
                        // 503 is the service protecting itself, not a fault; a 500 logs its cause at ERROR.
                        .on_failure(DefaultOnFailure::new().level(Level::WARN)),
                )
                .layer(PropagateRequestIdLayer::new(REQUEST_ID))
                .layer(map_response(problem_for_bare_errors))
                .layer(axum::middleware::from_fn(request_limits))
                .layer(TimeoutLayer::with_status_code(StatusCode::REQUEST_TIMEOUT, request_timeout)),
        )
}

/// Serves `config` on `listener` until `shutdown` completes, then lets the requests in flight
/// finish and stops the campaigns (the running one after its cases in flight; both it and the
/// queued ones are then `interrupted`) before returning.
///
/// With `config.nats` the campaigns run on the worker fleet behind that server: it fails at
/// once when the server is unreachable or refuses the credentials.
pub async fn serve(
    listener: TcpListener,
    config: Config,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    serve_state(listener, ready(config).await?, shutdown).await
}

/// The state of a service ready to answer: the campaign store opened and checked, and the
/// worker fleet of `config.nats` connected and set up. Fails when either is not, so a
/// caller binds and announces its address only once this has returned.
pub async fn ready(config: Config) -> std::io::Result<AppState> {
    let fleet = match &config.nats {
        Some(url) => Some(crate::campaigns::fleet::connect(url, "ftc-api").await?.set_up(config.delivery()).await?),
        None => None,
    };
    tokio::task::spawn_blocking(move || AppState::new(config, fleet)).await.map_err(std::io::Error::other)?
}

/// [`serve`] with the state made ready already ([`ready`]).
pub async fn serve_state(
    listener: TcpListener,
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let campaigns = state.campaigns.clone();
    let stop = campaigns.clone();
    let benchmarks = state.benchmarks.clone();
    let stop_benchmarks = benchmarks.clone();
    let listener = TimedListener::new(listener, state.config.write_timeout(), state.config.idle_timeout());
    let served = axum::serve(listener, app(state).into_make_service_with_connect_info::<Peer>())
        .with_graceful_shutdown(async move {
            shutdown.await;
            stop.stop();
            stop_benchmarks.stop();
        })
        .await;
    campaigns.join().await;
    benchmarks.join().await;
    served
}

//! The `/v1` operations, one module per resource.

use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::state::AppState;

mod benchmarks;
mod campaigns;
mod channels;
mod comparisons;
mod fmus;
mod health;
mod jobs;
mod plants;
mod plots;
mod presets;
mod simulations;

/// Every operation of the API, to be nested under `/v1`.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(health::health))
        .routes(routes!(health::ready))
        .routes(routes!(presets::list))
        .routes(routes!(presets::get))
        .routes(routes!(channels::list))
        .routes(routes!(plants::list))
        .routes(routes!(plants::get))
        .routes(routes!(simulations::simulate))
        .routes(routes!(comparisons::compare))
        .merge(fmus::router())
        .routes(routes!(plots::plot))
        .routes(routes!(campaigns::create, campaigns::list))
        .routes(routes!(campaigns::get, campaigns::cancel))
        .routes(routes!(campaigns::events))
        .routes(routes!(campaigns::resume))
        .routes(routes!(campaigns::plot))
        .routes(routes!(benchmarks::create, benchmarks::list))
        .routes(routes!(benchmarks::get, benchmarks::cancel))
        .routes(routes!(benchmarks::events))
}

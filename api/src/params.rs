//! Query parameters, deserialized with the service's error type (422 `invalid-parameter`),
//! and the query types several routes share ([`Paging`]).

use axum::extract::{FromRequestParts, Query};
use axum::http::request::Parts;
use serde::de::DeserializeOwned;
use serde::Deserialize;
use utoipa::IntoParams;

use crate::error::ApiError;

/// The query string of a request as `T`.
#[derive(Debug, Clone, Copy)]
pub struct Params<T>(pub T);

impl<T: DeserializeOwned, S: Send + Sync> FromRequestParts<S> for Params<T> {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, Self::Rejection> {
        Query::<T>::try_from_uri(&parts.uri)
            .map(|Query(params)| Self(params))
            .map_err(|e| ApiError::InvalidParameter(e.body_text()))
    }
}

/// Cases or campaigns a page holds when `limit` is not given.
pub const DEFAULT_LIMIT: usize = 100;
/// Most cases or campaigns one page may hold.
pub const MAX_LIMIT: usize = 1000;

/// Which part of a list to answer: `limit` items from position `offset`.
#[derive(Debug, Clone, Copy, Default, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct Paging {
    /// Items to skip (default 0).
    #[param(minimum = 0)]
    pub offset: Option<usize>,
    /// Items to answer at most (default 100, at most 1000).
    #[param(minimum = 1, maximum = 1000)]
    pub limit: Option<usize>,
}

impl Paging {
    /// `(offset, limit)` with the defaults filled in, or why `limit` is out of range.
    pub fn resolve(self) -> Result<(usize, usize), ApiError> {
        let limit = self.limit.unwrap_or(DEFAULT_LIMIT);
        if !(1..=MAX_LIMIT).contains(&limit) {
            return Err(ApiError::InvalidParameter(format!("`limit` must be between 1 and {MAX_LIMIT}; got {limit}")));
        }
        Ok((self.offset.unwrap_or(0), limit))
    }
}

//! The per-client concurrency limit (`--client-limit`): one client, its token or else its
//! address, may have that many computations in flight (from the request to the last byte
//! of its response); beyond that 429 with `Retry-After`, so one client cannot take the pool.

use std::collections::HashMap;
use std::net::IpAddr;
use std::sync::{Arc, Mutex, MutexGuard};

use axum::body::Body;
use axum::extract::{ConnectInfo, Request, State};
use axum::middleware::Next;
use axum::response::Response;
use futures_util::StreamExt;

use crate::config::Config;
use crate::connection::Peer;
use crate::error::ApiError;
use crate::sync::lock;

/// Who a client is: the holders of the service's token together, anyone else by address.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Client {
    Token,
    Address(IpAddr),
}

/// Computations in flight per client; cheap to clone.
#[derive(Debug, Clone, Default)]
pub struct Clients(Arc<Mutex<HashMap<Client, usize>>>);

/// A computation counted for its client until dropped.
#[derive(Debug)]
pub struct Admitted {
    clients: Clients,
    client: Client,
}

impl Clients {
    fn counts(&self) -> MutexGuard<'_, HashMap<Client, usize>> {
        lock(&self.0)
    }

    /// Counts one more computation of `client`, unless it has `limit` in flight already.
    pub fn admit(&self, client: Client, limit: usize) -> Result<Admitted, ApiError> {
        let mut counts = self.counts();
        let count = counts.entry(client.clone()).or_default();
        if *count >= limit {
            return Err(ApiError::TooManyRequests {
                limit: limit as u64,
                retry_after: crate::pool::RETRY_AFTER_SECONDS,
            });
        }
        *count += 1;
        Ok(Admitted { clients: self.clone(), client })
    }
}

impl Drop for Admitted {
    fn drop(&mut self) {
        let mut counts = self.clients.counts();
        if let Some(count) = counts.get_mut(&self.client) {
            *count -= 1;
            if *count == 0 {
                counts.remove(&self.client);
            }
        }
    }
}

/// Middleware: counts the computations of each client, until the last byte of the response.
pub async fn limit(
    State((clients, config)): State<(Clients, Arc<Config>)>,
    request: Request,
    next: Next,
) -> Result<Response, ApiError> {
    let limit = config.client_limit;
    if limit == 0 || !crate::auth::is_compute(request.method(), request.uri().path()) {
        return Ok(next.run(request).await);
    }
    let client = if crate::auth::holds_token(&config, request.headers()) {
        Client::Token
    } else {
        let peer = request.extensions().get::<ConnectInfo<Peer>>().map(|ConnectInfo(Peer(ip))| *ip);
        Client::Address(peer.unwrap_or(IpAddr::from([0, 0, 0, 0])))
    };
    let admitted = clients.admit(client, limit)?;
    let response = next.run(request).await;
    Ok(response.map(|body| {
        Body::from_stream(body.into_data_stream().map(move |chunk| {
            let _counted_until_the_last_byte = &admitted;
            chunk
        }))
    }))
}

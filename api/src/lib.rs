//! `ftc-api`: the HTTP service of the project. It runs the closed-loop scenarios of the
//! core library ([`ftc`]) over REST and documents itself with OpenAPI 3.1.
//!
//! - [`app`](mod@app): the router with every route and middleware, and its OpenAPI document;
//! - [`routes`]: the `/v1` handlers;
//! - [`extract`], [`encode`]: typed request extractors and response bodies;
//! - [`error`]: the one error type, rendered as `application/problem+json`;
//! - [`budget`], [`pool`]: the compute budget and the worker pool behind the concurrency limit;
//! - [`campaigns`]: fault campaigns as durable jobs (store, local or NATS fleet executor, progress);
//! - [`benchmarks`]: runs of the benchmark suite as durable jobs (store, worker, progress);
//! - [`jobs`]: what both kinds of durable job share (status, summary, live registry, store error and helpers);
//! - [`auth`]: the optional API token of the mutating campaign requests (and of the computations);
//! - [`clients`], [`connection`]: the per-client limit, the write timeout of the connections;
//! - [`explorer`]: the scenario explorer page at `/`, embedded in the binary;
//! - [`params`]: query parameters;
//! - [`cbor`], [`sync`]: the one CBOR codec (store blobs, fleet messages) and the one lock helper;
//! - [`config`], [`state`], [`openapi`](mod@openapi), [`telemetry`].

pub mod app;
pub mod auth;
pub mod benchmarks;
pub mod budget;
pub mod campaigns;
pub mod cbor;
pub mod clients;
pub mod config;
pub mod connection;
pub mod encode;
pub mod error;
pub mod explorer;
pub mod extract;
pub mod jobs;
pub mod openapi;
pub mod params;
pub mod pool;
pub mod routes;
pub mod state;
pub mod sync;
pub mod telemetry;

pub use app::{app, openapi, serve};
pub use config::Config;

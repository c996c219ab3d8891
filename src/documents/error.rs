//! Errors that name what was wrong.

use serde::Serialize;

/// A rejected scenario: `field` is a JSON-Pointer-like path (`gains/P/1`), `message` says why.
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ValidationError {
    pub field: String,
    pub message: String,
}

impl ValidationError {
    pub fn new(field: &str, message: impl Into<String>) -> Self {
        Self { field: field.to_owned(), message: message.into() }
    }
}

/// Why a closed-loop run stopped before its end (status `diverged`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("diverged at t = {time} s: {reason}")]
pub struct Divergence {
    pub time: f64,
    pub reason: String,
}

impl Divergence {
    pub fn new(time: f64, reason: impl Into<String>) -> Self {
        Self { time, reason: reason.into() }
    }
}

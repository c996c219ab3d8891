//! Errors that name what was wrong.

use serde::Serialize;

/// A rejected scenario: `field` is a JSON-Pointer-like path (`gains/P/1`), `message` says why.
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ValidationError {
    /// Where: the path of the field rejected.
    pub field: String,
    /// Why, in words.
    pub message: String,
}

impl ValidationError {
    /// The field at `field` is rejected for `message`.
    pub fn new(field: &str, message: impl Into<String>) -> Self {
        Self { field: field.to_owned(), message: message.into() }
    }
}

/// Why a closed-loop run stopped before its end (status `diverged`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("diverged at t = {time} s: {reason}")]
pub struct Divergence {
    /// When the run stopped (s).
    pub time: f64,
    /// Why: the state or the law that could not be evaluated.
    pub reason: String,
}

impl Divergence {
    /// The run stopped at `time` (s) for `reason`.
    pub fn new(time: f64, reason: impl Into<String>) -> Self {
        Self { time, reason: reason.into() }
    }
}

/// A serde path as a JSON Pointer (RFC 6901).
pub fn pointer(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    path.iter()
        .filter_map(|seg| match seg {
            Segment::Seq { index } => Some(index.to_string()),
            Segment::Map { key } | Segment::Enum { variant: key } => Some(pointer_segment(key)),
            Segment::Unknown => None,
        })
        .fold(String::new(), |acc, s| acc + "/" + &s)
}

/// A key as one JSON Pointer segment (RFC 6901: `~` as `~0`, `/` as `~1`).
pub fn pointer_segment(key: &str) -> String {
    key.replace('~', "~0").replace('/', "~1")
}

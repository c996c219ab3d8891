//! Reading JSON documents named on the command line.

use std::io::{self, Read};
use std::path::Path;

use serde_json::{Map, Value};

/// The JSON object in file `path`, or on standard input when `path` is `-`.
pub fn read_object(path: &Path, what: &str) -> Result<Map<String, Value>, String> {
    let text = if path.as_os_str() == "-" {
        let mut s = String::new();
        io::stdin().read_to_string(&mut s).map_err(|e| format!("reading standard input: {e}"))?;
        s
    } else {
        std::fs::read_to_string(path).map_err(|e| format!("reading {}: {e}", path.display()))?
    };
    match serde_json::from_str(&text).map_err(|e| format!("{}: malformed JSON: {e}", path.display()))? {
        Value::Object(map) => Ok(map),
        _ => Err(format!("{}: {what} must be a JSON object", path.display())),
    }
}

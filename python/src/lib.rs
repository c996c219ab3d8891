//! The native module `ftc._ftc` of the Python package `ftc` (python/ftc/__init__.py is its
//! face): the core's presets, scenario documents, runs, campaigns and benchmark.
//!
//! Documents cross the boundary as JSON text (Python's `json` writes floats as their
//! shortest round-trip form, so no bit is lost either way); a run's columns cross as
//! numpy arrays that own the core's vectors (no copy), and on to Arrow through the C
//! Stream interface (no copy either). Core errors are `errors::ScenarioError`; a
//! panic would surface as PyO3's `PanicException`, never unwind into the interpreter.

mod benchmark;
mod campaign;
mod errors;
mod json;
mod result;
mod wait;

use pyo3::prelude::*;
use serde_json::Value;

use ftc::{preset, Scenario};

use errors::{document, scenario_error, ScenarioError};

/// The named scenarios: `(name, description)` pairs.
#[pyfunction]
fn presets() -> Vec<(&'static str, &'static str)> {
    preset::PRESETS.to_vec()
}

/// The built-in plants a scenario can fly: `(name, description)` pairs (the core's list,
/// `ftc::plants::BuiltIn`).
#[pyfunction]
fn plants() -> Vec<(&'static str, &'static str)> {
    ftc::plants::BuiltIn::DESCRIPTIONS.to_vec()
}

/// The complete scenario document (JSON text) that a scenario document stands for: its
/// preset with the document merged over it, as `ftc simulate --scenario` merges, validated.
#[pyfunction]
fn complete(text: &str) -> PyResult<String> {
    let complete = Scenario::complete(document(text)?).map_err(|e| scenario_error(&e))?;
    Scenario::from_complete(complete.clone()).map_err(|e| scenario_error(&e))?;
    Ok(Value::Object(complete).to_string())
}

/// Runs the scenario document (JSON text) with the interpreter released.
#[pyfunction]
fn simulate(py: Python<'_>, text: &str) -> PyResult<result::SimulationResult> {
    let scenario = Scenario::from_value(document(text)?).map_err(|e| scenario_error(&e))?;
    let run = py.detach(|| ftc::simulate(&scenario));
    result::SimulationResult::new(py, run)
}

#[pymodule]
fn _ftc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(plants, m)?)?;
    m.add_function(wrap_pyfunction!(complete, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::run, m)?)?;
    m.add_class::<result::SimulationResult>()?;
    m.add_class::<campaign::CampaignResult>()?;
    benchmark::register(m)?;
    Ok(())
}

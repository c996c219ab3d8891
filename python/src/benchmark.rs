//! The benchmark suite (the published `benchmarks/suite-v2.json`): the core's designs
//! flown and scored, or the files of an FMU harness (`ftc.score` flies them) written and
//! scored, as `ftc benchmark`, `--inputs` and `--flights` do.

use std::path::PathBuf;

use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;

use ftc::benchmark::{self, harness, BenchDesign, Report, Suite, SuiteCase};

use crate::wait::{wait, Progress};

fn error(message: String) -> PyErr {
    PyValueError::new_err(message)
}

fn selected<'a>(suite: &'a Suite, cases: &[String]) -> PyResult<Vec<&'a SuiteCase>> {
    suite.select(cases).map_err(error)
}

/// The report as JSON text, its files written to `output` when given.
fn finish(report: &Report, suite: &Suite, output: Option<PathBuf>) -> PyResult<String> {
    if let Some(dir) = output {
        report.write_files(suite, &dir).map_err(error)?;
    }
    serde_json::to_string(report).map_err(|e| error(e.to_string()))
}

/// Flies `designs` (names: paper, robust, baseline) on the suite's `cases` (all when
/// empty) on `threads` threads, `progress(done, total)` as flights finish; returns the
/// report (JSON text). Ctrl-C stops it (KeyboardInterrupt).
#[pyfunction]
#[pyo3(signature = (designs, reduced, cases, threads=None, output=None, progress=None))]
fn fly_designs(
    py: Python<'_>,
    designs: Vec<String>,
    reduced: bool,
    cases: Vec<String>,
    threads: Option<usize>,
    output: Option<PathBuf>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<String> {
    let suite = Suite::published();
    let cases = selected(&suite, &cases)?;
    let chosen = designs
        .iter()
        .map(|name| {
            BenchDesign::ALL.into_iter().find(|d| d.name() == name).ok_or_else(|| {
                let known: Vec<&str> = BenchDesign::ALL.iter().map(|d| d.name()).collect();
                error(format!("unknown design `{name}`; known: {}", known.join(", ")))
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let invalid = |e: ftc::ValidationError| error(format!("invalid suite: {e}"));
    let total = benchmark::count_flights(&suite, &cases, &chosen, reduced).map_err(invalid)?;
    let state = Progress::default();
    let report = wait(py, &state, total, progress.as_ref(), || {
        Report::fly(&suite, &cases, &chosen, reduced, threads, &|| state.tick(), &|| state.stopped())
    })?
    .map_err(invalid)?
    .ok_or_else(|| PyKeyboardInterrupt::new_err("the benchmark was interrupted"))?;
    finish(&report, &suite, output)
}

/// Writes what an FMU harness flies into `dir` (`flights.json`, `inputs/*.arrows`);
/// returns the manifest (JSON text).
#[pyfunction]
fn write_inputs(py: Python<'_>, reduced: bool, cases: Vec<String>, dir: PathBuf) -> PyResult<String> {
    let suite = Suite::published();
    let cases = selected(&suite, &cases)?;
    let manifest = py.detach(|| harness::write_inputs(&suite, &cases, reduced, &dir)).map_err(error)?;
    Ok(manifest.to_string())
}

/// Scores the flights a harness flew (`dir/CASE-INDEX.arrows`) as the controller `name`;
/// returns the report (JSON text), its files written to `output` when given.
#[pyfunction]
#[pyo3(signature = (dir, name, reduced, cases, output=None))]
fn score_flights(
    py: Python<'_>,
    dir: PathBuf,
    name: &str,
    reduced: bool,
    cases: Vec<String>,
    output: Option<PathBuf>,
) -> PyResult<String> {
    let suite = Suite::published();
    let cases = selected(&suite, &cases)?;
    let report = py.detach(|| harness::score_flights(&suite, &cases, reduced, &dir, name)).map_err(error)?;
    finish(&report, &suite, output)
}

/// Adds the benchmark's functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fly_designs, m)?)?;
    m.add_function(wrap_pyfunction!(write_inputs, m)?)?;
    m.add_function(wrap_pyfunction!(score_flights, m)?)?;
    Ok(())
}

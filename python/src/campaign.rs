//! `ftc.campaign`: the core's campaign runner on its own thread pool with the interpreter
//! released; the calling thread waits, reports progress and polls for Ctrl-C, which stops
//! new cases from starting (the cases in flight finish) and returns what was flown.

use pyo3::prelude::*;
use serde_json::{json, Value};

use ftc::campaign::{self, Aggregates, CampaignPlan, CampaignSpec, CaseOutcome, Column};
use ftc::ValidationError;

use crate::errors::{document, scenario_error};
use crate::json::to_python;
use crate::wait::{wait, Progress};

/// The cases of a campaign and their aggregates, as `ftc campaign` writes them.
#[pyclass(module = "ftc", name = "CampaignResult", frozen)]
pub struct CampaignResult {
    total: usize,
    cases: Vec<CaseOutcome>,
    cancelled: bool,
}

/// The validated plan of a campaign document (JSON text); errors name the field.
fn plan(text: &str) -> PyResult<CampaignPlan> {
    let spec: CampaignSpec = serde_path_to_error::deserialize(document(text)?).map_err(|e| {
        scenario_error(&ValidationError::new(&ftc::error::pointer(e.path()), e.into_inner().to_string()))
    })?;
    CampaignPlan::new(&spec).map_err(|e| scenario_error(&e))
}

/// Runs every case of the campaign document (JSON text) on `threads` workers (all cores
/// when None); `progress(done, total)` is called from the calling thread as cases finish.
#[pyfunction]
#[pyo3(name = "campaign", signature = (text, threads=None, progress=None))]
pub fn run(
    py: Python<'_>,
    text: &str,
    threads: Option<usize>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<CampaignResult> {
    let plan = plan(text)?;
    let indices: Vec<usize> = (0..plan.len()).collect();
    let state = Progress::default();
    let cases = wait(py, &state, indices.len(), progress.as_ref(), || {
        campaign::run(&plan, &indices, threads, &state.stop, |_| state.tick())
    })?;
    Ok(CampaignResult { total: plan.len(), cases, cancelled: state.stopped() })
}

impl CampaignResult {
    /// The document `ftc campaign` writes: total, aggregates and the cases.
    fn document(&self) -> Value {
        json!({"total": self.total, "aggregates": Aggregates::of(&self.cases), "cases": self.cases})
    }
}

#[pymethods]
impl CampaignResult {
    /// Cases in the campaign (all of them, flown or not).
    #[getter]
    fn total(&self) -> usize {
        self.total
    }

    /// Whether Ctrl-C stopped the campaign before every case had flown.
    #[getter]
    fn cancelled(&self) -> bool {
        self.cancelled
    }

    /// The aggregates over the flown cases, as a dict.
    #[getter]
    fn aggregates(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_python(py, &Aggregates::of(&self.cases))
    }

    /// The flown cases by index: parameters, status, success and metrics, as dicts.
    #[getter]
    fn cases(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_python(py, &self.cases)
    }

    /// The JSON document of `ftc campaign` as a dict: `total`, `aggregates`, `cases`.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_python(py, &self.document())
    }

    /// The per-case table of `ftc campaign --format csv`, as its CSV text.
    fn to_csv(&self) -> PyResult<String> {
        let mut out = Vec::new();
        campaign::write_csv(&self.cases, &mut out).map_err(|e| pyo3::exceptions::PyIOError::new_err(e.to_string()))?;
        String::from_utf8(out).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
    }

    /// The per-case table as columns: name to a list, one entry per case (None where a
    /// case has none); the columns of `to_csv`.
    fn table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let table = pyo3::types::PyDict::new(py);
        for (name, column) in campaign::case_table(&self.cases) {
            let values: Py<PyAny> = match column {
                Column::Index(v) => v.into_pyobject(py)?.into_any().unbind(),
                Column::Text(v) => v.into_pyobject(py)?.into_any().unbind(),
                Column::Flag(v) => v.into_pyobject(py)?.into_any().unbind(),
                Column::Number(v) => v.into_pyobject(py)?.into_any().unbind(),
                Column::Value(v) => to_python(py, &v)?,
            };
            table.set_item(name, values)?;
        }
        Ok(table)
    }

    /// The per-case table as a `pandas.DataFrame` (the columns of `table()`). Needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::result::optional(py, "pandas", "to_pandas")?.call_method1("DataFrame", (self.table(py)?,))
    }

    fn __len__(&self) -> usize {
        self.cases.len()
    }

    fn __repr__(&self) -> String {
        let succeeded = self.cases.iter().filter(|c| c.success).count();
        let cancelled = if self.cancelled { ", cancelled" } else { "" };
        format!(
            "<ftc.CampaignResult {} of {} cases flown, {succeeded} succeeded{cancelled}>",
            self.cases.len(),
            self.total
        )
    }
}

//! The result of one run: numpy arrays that own the core's columns, and the same columns
//! as an Arrow table through the Arrow PyCapsule interface (`__arrow_c_stream__`), both
//! without a copy.

use std::panic::RefUnwindSafe;
use std::ptr::NonNull;
use std::sync::Arc;

use arrow_array::ffi_stream::FFI_ArrowArrayStream;
use arrow_array::{ArrayRef, Float64Array, RecordBatch, RecordBatchIterator};
use arrow_buffer::{Buffer, ScalarBuffer};
use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyCapsule, PyDict};

use ftc::channels::{with_channels, PlantChannels};
use ftc::result::{signal_table, RunSummary, SignalInfo, SIGNALS};
use ftc::{SimResult, Status};

use crate::json::to_python;

/// The outcome of one closed-loop run, as `ftc simulate` writes it.
#[pyclass(module = "ftc", name = "Result", frozen)]
pub struct SimulationResult {
    summary: RunSummary,
    /// The channels of the plant flown: they name the signals and the metrics.
    plant: &'static PlantChannels,
    /// `time`, then the signals in the core's column order; each array owns its column.
    columns: Vec<Py<PyArray1<f64>>>,
    metrics: Py<PyAny>,
    solver_stats: Py<PyAny>,
}

impl SimulationResult {
    /// Hands the run's vectors to numpy (each array owns its vector; read-only, as a
    /// record is).
    pub fn new(py: Python<'_>, run: SimResult) -> PyResult<Self> {
        let summary = run.summary();
        let plant = run.plant;
        let mut columns = Vec::with_capacity(SIGNALS.len() + 1);
        for column in std::iter::once(run.time).chain(run.signals.into_columns()) {
            let array = column.into_pyarray(py);
            array.readwrite().make_nonwriteable();
            columns.push(array.unbind());
        }
        let metrics = with_channels(plant, || to_python(py, &summary.metrics))?;
        let solver_stats = to_python(py, &summary.solver_stats)?;
        Ok(Self { summary, plant, columns, metrics, solver_stats })
    }

    /// The signals of the plant flown, in the core's column order.
    fn signal_table(&self) -> Vec<SignalInfo> {
        signal_table(self.plant)
    }

    /// The columns as one Arrow record batch over the numpy arrays' memory: the schema
    /// of the core's Arrow stream (units in the field metadata), the run's summary in the
    /// schema's metadata.
    fn record_batch(&self, py: Python<'_>) -> PyResult<RecordBatch> {
        let mut schema = with_channels(self.plant, ftc::arrow::schema);
        schema.metadata.extend(ftc::arrow::summary_metadata(&self.summary));
        let arrays: Vec<ArrayRef> = self.columns.iter().map(|c| Arc::new(borrowed(py, c)) as ArrayRef).collect();
        RecordBatch::try_new(Arc::new(schema), arrays).map_err(|e| PyValueError::new_err(e.to_string()))
    }
}

/// The optional module `name` a method needs, or an ImportError saying so.
pub fn optional<'py>(py: Python<'py>, name: &str, method: &str) -> PyResult<Bound<'py, pyo3::types::PyModule>> {
    py.import(name).map_err(|e| {
        pyo3::exceptions::PyImportError::new_err(format!("{method}() needs {name} (pip install {name}): {e}"))
    })
}

/// Keeps a numpy array alive while Arrow reads its memory.
struct Owner(#[allow(dead_code)] Py<PyArray1<f64>>);

// The array is only kept, never touched through the owner.
impl RefUnwindSafe for Owner {}

/// A Float64 Arrow array over a numpy array's memory (no copy).
fn borrowed(py: Python<'_>, column: &Py<PyArray1<f64>>) -> Float64Array {
    let array = column.bind(py);
    let len = array.len();
    let data = NonNull::new(array.data().cast::<u8>()).unwrap_or(NonNull::dangling());
    // SAFETY: `data` points at `len` f64 of a contiguous, read-only array that `Owner` keeps alive.
    let buffer =
        unsafe { Buffer::from_custom_allocation(data, len * size_of::<f64>(), Arc::new(Owner(column.clone_ref(py)))) };
    Float64Array::new(ScalarBuffer::new(buffer, 0, len), None)
}

/// The exported stream, moved into its capsule (`#[repr(transparent)]`: the capsule's
/// pointer is the C struct's, as the interface requires).
#[repr(transparent)]
struct Stream(FFI_ArrowArrayStream);

// SAFETY: the stream owns its batches (their buffers' owners are `Send`); its consumer
// moves it out on whichever thread imports it.
unsafe impl Send for Stream {}

#[pymethods]
impl SimulationResult {
    /// "completed" or "diverged".
    #[getter]
    fn status(&self) -> &'static str {
        match self.summary.status {
            Status::Completed => "completed",
            Status::Diverged => "diverged",
        }
    }

    /// Time at which the run stopped when it diverged (s), else None.
    #[getter]
    fn diverged_at(&self) -> Option<f64> {
        self.summary.diverged_at
    }

    /// Why it diverged, else None.
    #[getter]
    fn message(&self) -> Option<&str> {
        self.summary.message.as_deref()
    }

    /// The sample times (s), a read-only float64 array.
    #[getter]
    fn time(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.columns[0].clone_ref(py)
    }

    /// Every signal by name, in the core's column order: read-only float64 arrays that
    /// own the computed columns (no copy).
    #[getter]
    fn signals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let signals = PyDict::new(py);
        for (signal, column) in self.signal_table().iter().zip(&self.columns[1..]) {
            signals.set_item(&*signal.name, column.bind(py))?;
        }
        Ok(signals)
    }

    /// The unit of `time` and of every signal.
    #[getter]
    fn units<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let units = PyDict::new(py);
        units.set_item("time", "s")?;
        for signal in self.signal_table() {
            units.set_item(&*signal.name, signal.unit)?;
        }
        Ok(units)
    }

    /// The metrics of the run (the JSON result's `metrics`), as a dict.
    #[getter]
    fn metrics(&self, py: Python<'_>) -> Py<PyAny> {
        self.metrics.clone_ref(py)
    }

    /// The integration's step counts (the JSON result's `solver_stats`), as a dict.
    #[getter]
    fn solver_stats(&self, py: Python<'_>) -> Py<PyAny> {
        self.solver_stats.clone_ref(py)
    }

    /// The Arrow PyCapsule interface: one record batch of `time` and every signal over
    /// the arrays' memory (the requested schema is not honoured: the columns are float64).
    #[pyo3(signature = (requested_schema=None))]
    fn __arrow_c_stream__<'py>(
        &self,
        py: Python<'py>,
        requested_schema: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyCapsule>> {
        let _ = requested_schema;
        let batch = self.record_batch(py)?;
        let schema = batch.schema();
        let reader = RecordBatchIterator::new([Ok(batch)], schema);
        let stream = Stream(FFI_ArrowArrayStream::new(Box::new(reader)));
        PyCapsule::new_with_value(py, stream, c"arrow_array_stream")
    }

    /// The columns as a `pyarrow.Table` (through `__arrow_c_stream__`: no copy); the
    /// schema's metadata carries the units and the run's summary. Needs pyarrow.
    fn to_arrow<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        optional(slf.py(), "pyarrow", "to_arrow")?.call_method1("table", (slf,))
    }

    /// `time` and every signal as a `pandas.DataFrame`, one row per sample; its `attrs`
    /// hold the units and the metrics. Needs pandas.
    fn to_pandas<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let this = slf.get();
        let columns = this.signals(py)?;
        let data = PyDict::new(py);
        data.set_item("time", this.columns[0].bind(py))?;
        data.update(columns.as_mapping())?;
        let frame = optional(py, "pandas", "to_pandas")?.call_method1("DataFrame", (data,))?;
        let attrs = frame.getattr("attrs")?;
        attrs.set_item("units", this.units(py)?)?;
        attrs.set_item("metrics", this.metrics(py))?;
        Ok(frame)
    }

    fn __repr__(&self) -> String {
        let samples = self.columns.first().map_or(0, |c| Python::attach(|py| c.bind(py).len()));
        match self.summary.diverged_at {
            None => format!("<ftc.Result {}: {samples} samples>", self.status()),
            Some(t) => format!("<ftc.Result diverged at t = {t} s: {samples} samples>"),
        }
    }
}

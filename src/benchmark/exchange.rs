//! What the core and an FMU harness (`ftc-score` of the Python package) exchange, as Arrow IPC
//! streams (`.arrows`, one record batch): the inputs of a flight ([`CaseInputs`], columns
//! [`INPUT_COLUMNS`](crate::benchmark::flight::INPUT_COLUMNS)) and the flight the harness recorded (`time`, the states, commands
//! and LOE factors named as a result's columns `V gamma chi T n mu sigma_*`, the optional
//! `sigma_hat_*` and `fault_*` (0 or 1), and `diverged_at` in the schema's metadata when a
//! step failed).

use std::collections::HashMap;
use std::io::{Read, Write};
use std::sync::Arc;

use arrow_array::{Array, ArrayRef, Float64Array, RecordBatch};
use arrow_ipc::reader::StreamReader;
use arrow_ipc::writer::StreamWriter;
use arrow_schema::{DataType, Field, Schema};
use nalgebra::Vector3;

use super::flight::{CaseInputs, Flight};
use crate::result::column;

/// The optional estimate columns of a recorded flight.
pub const ESTIMATE_COLUMNS: [&str; 3] = column::names(column::SIGMA_HAT);
/// The optional fault flag columns of a recorded flight (1 = raised, 0 = not).
pub const FLAG_COLUMNS: [&str; 3] = column::names(column::FAULT);

/// Writes the inputs of a flight as one record batch.
pub fn write_inputs(inputs: &CaseInputs, out: impl Write) -> Result<(), String> {
    let columns = inputs.columns();
    let schema = Arc::new(Schema::new(
        columns.iter().map(|(name, _)| Field::new(*name, DataType::Float64, false)).collect::<Vec<_>>(),
    ));
    let arrays: Vec<ArrayRef> =
        columns.into_iter().map(|(_, values)| Arc::new(Float64Array::from(values)) as ArrayRef).collect();
    let batch = RecordBatch::try_new(schema.clone(), arrays).map_err(|e| e.to_string())?;
    let mut writer = StreamWriter::try_new(out, &schema).map_err(|e| e.to_string())?;
    writer.write(&batch).and_then(|_| writer.finish()).map_err(|e| e.to_string())
}

/// Reads a flight a harness recorded.
pub fn read_flight(input: impl Read) -> Result<Flight, String> {
    let reader = StreamReader::try_new(input, None).map_err(|e| e.to_string())?;
    let schema = reader.schema();
    let diverged_at = match schema.metadata().get("diverged_at") {
        None => None,
        Some(text) => Some(text.parse::<f64>().map_err(|e| format!("diverged_at `{text}`: {e}"))?),
    };
    let mut columns: HashMap<String, Vec<f64>> = HashMap::new();
    for batch in reader {
        let batch = batch.map_err(|e| e.to_string())?;
        for (field, array) in batch.schema().fields().iter().zip(batch.columns()) {
            let values = array
                .as_any()
                .downcast_ref::<Float64Array>()
                .filter(|a| a.null_count() == 0)
                .ok_or_else(|| format!("column `{}` must be non-null Float64", field.name()))?;
            columns.entry(field.name().clone()).or_default().extend(values.values().iter());
        }
    }
    let time = take(&mut columns, "time")?;
    let x = triple(&mut columns, &column::names(column::X), time.len())?;
    let u = triple(&mut columns, &column::names(column::U), time.len())?;
    let sigma = triple(&mut columns, &column::names(column::SIGMA), time.len())?;
    let sigma_hat = match columns.contains_key(ESTIMATE_COLUMNS[0]) {
        true => Some(triple(&mut columns, &ESTIMATE_COLUMNS, time.len())?),
        false => None,
    };
    let flags = match columns.contains_key(FLAG_COLUMNS[0]) {
        true => Some(flags(triple(&mut columns, &FLAG_COLUMNS, time.len())?)?),
        false => None,
    };
    Ok(Flight { time, x, u, sigma, sigma_hat, flags, diverged_at })
}

/// Flag columns of 0 and 1 as flags.
fn flags(rows: Vec<Vector3<f64>>) -> Result<Vec<[bool; 3]>, String> {
    let flag = |v: f64| {
        if v == 0.0 || v == 1.0 {
            Ok(v == 1.0)
        } else {
            Err(format!("the columns {FLAG_COLUMNS:?} hold 0 or 1, not {v}"))
        }
    };
    rows.into_iter().map(|r| Ok([flag(r[0])?, flag(r[1])?, flag(r[2])?])).collect()
}

fn take(columns: &mut HashMap<String, Vec<f64>>, name: &str) -> Result<Vec<f64>, String> {
    columns.remove(name).ok_or_else(|| format!("no column `{name}`"))
}

/// Three columns as vectors, each of `rows` rows.
fn triple(columns: &mut HashMap<String, Vec<f64>>, names: &[&str], rows: usize) -> Result<Vec<Vector3<f64>>, String> {
    let [a, b, c] = [take(columns, names[0])?, take(columns, names[1])?, take(columns, names[2])?];
    if [&a, &b, &c].iter().any(|v| v.len() != rows) {
        return Err(format!("the columns {names:?} must have as many rows as `time`"));
    }
    Ok((0..rows).map(|i| Vector3::new(a[i], b[i], c[i])).collect())
}

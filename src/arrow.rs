//! Results as one Arrow IPC stream (`application/vnd.apache.arrow.stream`, `.arrows`):
//! `time` and every signal of [`SIGNALS`] as non-null Float64 columns, written batch by
//! batch while the run computes, so the first bytes leave before it ends.
//!
//! - the **schema** carries the units: each field's metadata has `unit` and
//!   `description`, the schema's metadata `units` (the JSON `units` map);
//! - the **last record batch** (possibly empty) carries the run's summary in its
//!   message's custom metadata: `status`, `diverged_at` and `message` (when diverged),
//!   `metrics` and `solver_stats` (JSON text, as in the JSON result). The metrics are
//!   known only when the run ends, after the schema has left; pyarrow reads them with
//!   `RecordBatchStreamReader.read_next_batch_with_custom_metadata()`.

use std::collections::HashMap;
use std::io::Write;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_ipc::writer::{
    write_message, DictionaryTracker, EncodedData, IpcDataGenerator, IpcWriteContext, IpcWriteOptions, StreamWriter,
};
use arrow_schema::{ArrowError, DataType, Field, Schema, SchemaRef};

use crate::channels::{in_force, with_channels, UAV};
use crate::result::{signal_table, Cancelled, RunSummary, SampleSink, SimResult, Units, SIGNALS};

/// Media type of an Arrow IPC stream.
pub const MEDIA_TYPE: &str = "application/vnd.apache.arrow.stream";

/// Rows per record batch: 8192 x 23 columns is 1.5 MB.
pub const BATCH_ROWS: usize = 8192;

/// Number of columns: `time` and the signals.
const COLUMNS: usize = SIGNALS.len() + 1;

/// The schema of a result stream, its signals named after the plant's channels in force
/// ([`crate::channels::with_channels`]).
pub fn schema() -> Schema {
    let field = |name: &str, unit: &str, description: &str| {
        Field::new(name, DataType::Float64, false).with_metadata(HashMap::from([
            ("unit".to_owned(), unit.to_owned()),
            ("description".to_owned(), description.to_owned()),
        ]))
    };
    let fields: Vec<Field> = std::iter::once(field("time", "s", "sample time"))
        .chain(signal_table(in_force()).iter().map(|s| field(&s.name, s.unit, &s.description)))
        .collect();
    let units = serde_json::to_string(&Units).expect("units serialize");
    let mut metadata = HashMap::from([("units".to_owned(), units)]);
    if in_force() != &UAV {
        metadata.insert("plant".to_owned(), in_force().plant.to_owned());
    }
    Schema::new(fields).with_metadata(metadata)
}

/// The custom metadata of the last batch: the run's summary.
pub fn summary_metadata(summary: &RunSummary) -> HashMap<String, String> {
    let mut metadata = HashMap::from([
        ("status".to_owned(), json(&summary.status).trim_matches('"').to_owned()),
        ("metrics".to_owned(), json(&summary.metrics)),
        ("solver_stats".to_owned(), json(&summary.solver_stats)),
    ]);
    if let Some(t) = summary.diverged_at {
        metadata.insert("diverged_at".to_owned(), t.to_string());
    }
    if let Some(m) = &summary.message {
        metadata.insert("message".to_owned(), m.clone());
    }
    metadata
}

fn json(value: &impl serde::Serialize) -> String {
    serde_json::to_string(value).expect("result parts serialize")
}

/// A [`SampleSink`] that writes an Arrow IPC stream to `out`: the schema at once
/// (flushed, so a client sees the first bytes immediately), then one record batch per
/// [`BATCH_ROWS`] samples, then [`ArrowSink::finish`] writes the last batch with the summary.
pub struct ArrowSink<W: Write> {
    writer: StreamWriter<W>,
    schema: SchemaRef,
    columns: [Vec<f64>; COLUMNS],
    /// Why writing stopped (the run then stops with [`Cancelled`]).
    error: Option<ArrowError>,
}

impl<W: Write> ArrowSink<W> {
    /// A sink that has written the schema to `out`; fails when `out` refuses it.
    pub fn new(out: W) -> Result<Self, ArrowError> {
        let schema = Arc::new(schema());
        let mut writer = StreamWriter::try_new(out, &schema)?;
        writer.flush()?;
        Ok(Self { writer, schema, columns: std::array::from_fn(|_| Vec::with_capacity(BATCH_ROWS)), error: None })
    }

    /// The batch of the samples not yet written (the columns are emptied).
    fn take_batch(&mut self) -> Result<RecordBatch, ArrowError> {
        let columns: Vec<ArrayRef> = self
            .columns
            .iter_mut()
            .map(|c| Arc::new(Float64Array::from(std::mem::replace(c, Vec::with_capacity(BATCH_ROWS)))) as ArrayRef)
            .collect();
        RecordBatch::try_new(self.schema.clone(), columns)
    }

    fn write_batch(&mut self) -> Result<(), ArrowError> {
        let batch = self.take_batch()?;
        self.writer.write(&batch)?;
        self.writer.flush()
    }

    /// Writes the remaining samples as the last batch, with the run's summary in its
    /// message's custom metadata, and the end-of-stream marker; returns the writer.
    pub fn finish(mut self, summary: &RunSummary) -> Result<W, ArrowError> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        let batch = self.take_batch()?;
        write_batch_with_metadata(self.writer.get_mut(), &batch, &summary_metadata(summary))?;
        self.writer.finish()?;
        self.writer.into_inner()
    }
}

impl<W: Write> SampleSink for ArrowSink<W> {
    fn sample(&mut self, t: f64, values: &[f64; SIGNALS.len()]) -> Result<(), Cancelled> {
        if self.error.is_some() {
            return Err(Cancelled);
        }
        self.columns[0].push(t);
        for (column, v) in self.columns[1..].iter_mut().zip(values) {
            column.push(*v);
        }
        if self.columns[0].len() == BATCH_ROWS {
            if let Err(e) = self.write_batch() {
                self.error = Some(e);
                return Err(Cancelled);
            }
        }
        Ok(())
    }
}

/// Writes a whole result as an Arrow IPC stream (the same bytes as a run streamed
/// through [`ArrowSink`]).
pub fn write_result<W: Write>(result: &SimResult, out: W) -> Result<W, ArrowError> {
    with_channels(result.plant, || {
        let mut sink = ArrowSink::new(out)?;
        for (i, t) in result.time.iter().enumerate() {
            let mut values = [0.0; SIGNALS.len()];
            for (j, v) in values.iter_mut().enumerate() {
                *v = result.signals.column(j)[i];
            }
            if sink.sample(*t, &values).is_err() {
                return Err(sink.error.take().expect("a sink refuses a sample only after a write error"));
            }
        }
        sink.finish(&result.summary())
    })
}

/// Writes `batch` as a record batch message whose custom metadata is `metadata`
/// (arrow-rs writes messages without custom metadata: the message that
/// [`IpcDataGenerator`] encodes is rebuilt with it, the body left as it is).
fn write_batch_with_metadata<W: Write>(
    out: &mut W,
    batch: &RecordBatch,
    metadata: &HashMap<String, String>,
) -> Result<(), ArrowError> {
    let options = IpcWriteOptions::default();
    let (_, encoded) = IpcDataGenerator::default().encode(
        batch,
        &mut DictionaryTracker::new(false),
        &options,
        &mut IpcWriteContext::default(),
    )?;
    let message = arrow_ipc::root_as_message(&encoded.ipc_message)
        .map_err(|e| ArrowError::IpcError(format!("re-reading a batch message: {e}")))?;
    let header =
        message.header_as_record_batch().ok_or_else(|| ArrowError::IpcError("not a record batch message".into()))?;

    let mut fbb = flatbuffers::FlatBufferBuilder::new();
    let nodes: Vec<arrow_ipc::FieldNode> = header.nodes().map(|v| v.iter().copied().collect()).unwrap_or_default();
    let buffers: Vec<arrow_ipc::Buffer> = header.buffers().map(|v| v.iter().copied().collect()).unwrap_or_default();
    let nodes = fbb.create_vector(&nodes);
    let buffers = fbb.create_vector(&buffers);
    let mut record_batch = arrow_ipc::RecordBatchBuilder::new(&mut fbb);
    record_batch.add_length(header.length());
    record_batch.add_nodes(nodes);
    record_batch.add_buffers(buffers);
    let record_batch = record_batch.finish();
    let mut entries: Vec<(&String, &String)> = metadata.iter().collect();
    entries.sort();
    let entries: Vec<_> = entries
        .into_iter()
        .map(|(k, v)| {
            let (key, value) = (fbb.create_string(k), fbb.create_string(v));
            let mut kv = arrow_ipc::KeyValueBuilder::new(&mut fbb);
            kv.add_key(key);
            kv.add_value(value);
            kv.finish()
        })
        .collect();
    let custom_metadata = fbb.create_vector(&entries);
    let mut builder = arrow_ipc::MessageBuilder::new(&mut fbb);
    builder.add_version(message.version());
    builder.add_header_type(arrow_ipc::MessageHeader::RecordBatch);
    builder.add_bodyLength(message.bodyLength());
    builder.add_header(record_batch.as_union_value());
    builder.add_custom_metadata(custom_metadata);
    let root = builder.finish();
    fbb.finish(root, None);
    write_message(
        out,
        EncodedData { ipc_message: fbb.finished_data().to_vec(), arrow_data: encoded.arrow_data },
        &options,
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::cast::AsArray;
    use arrow_array::types::Float64Type;
    use arrow_ipc::reader::StreamReader;

    use crate::{simulate, Scenario};

    #[test]
    fn stream_round_trips_bit_for_bit_with_units() {
        let r = simulate(&Scenario::from_json_str(r#"{"duration": 20, "output_interval": 0.001}"#).unwrap());
        let bytes = write_result(&r, Vec::new()).unwrap();
        // 8 bytes per value plus a few kB of framing.
        let values = 8 * r.time.len() * COLUMNS;
        assert!(
            bytes.len() >= values && bytes.len() < values + 16 * 1024,
            "{} bytes for {values} value bytes",
            bytes.len()
        );
        let reader = StreamReader::try_new(bytes.as_slice(), None).unwrap();
        let schema = reader.schema();
        assert_eq!(schema.field(0).name(), "time");
        assert_eq!(schema.field_with_name("gamma").unwrap().metadata()["unit"], "rad");
        assert!(schema.metadata()["units"].contains(r#""T":"N""#));
        let batches: Vec<RecordBatch> = reader.map(Result::unwrap).collect();
        assert_eq!(batches.len(), r.time.len().div_ceil(BATCH_ROWS));
        let column = |name: &str| -> Vec<f64> {
            batches
                .iter()
                .flat_map(|b| b.column_by_name(name).unwrap().as_primitive::<Float64Type>().values().to_vec())
                .collect()
        };
        assert_eq!(column("time"), r.time);
        for (name, ..) in SIGNALS {
            let expected: Vec<u64> = r.signals.get(name).unwrap().iter().map(|v| v.to_bits()).collect();
            assert_eq!(column(name).iter().map(|v| v.to_bits()).collect::<Vec<_>>(), expected, "{name}");
        }
    }

    #[test]
    fn last_message_carries_the_summary() {
        let r = simulate(&Scenario::from_json_str(r#"{"duration": 1, "output_interval": 0.5}"#).unwrap());
        let bytes = write_result(&r, Vec::new()).unwrap();
        // Walk the stream's messages: schema, one batch (3 rows, with the summary), end marker.
        let mut at = 0;
        let mut messages = Vec::new();
        loop {
            assert_eq!(bytes[at..at + 4], [0xff; 4], "continuation marker");
            let len = u32::from_le_bytes(bytes[at + 4..at + 8].try_into().unwrap()) as usize;
            if len == 0 {
                break;
            }
            let message = arrow_ipc::root_as_message(&bytes[at + 8..at + 8 + len]).unwrap();
            let metadata: HashMap<String, String> = message
                .custom_metadata()
                .map(|kvs| {
                    kvs.iter().map(|kv| (kv.key().unwrap().to_owned(), kv.value().unwrap().to_owned())).collect()
                })
                .unwrap_or_default();
            messages.push((message.header_type(), metadata));
            at += 8 + len + message.bodyLength() as usize;
        }
        assert_eq!(at + 8, bytes.len());
        assert_eq!(messages.len(), 2);
        assert_eq!(messages[0].0, arrow_ipc::MessageHeader::Schema);
        let (kind, summary) = &messages[1];
        assert_eq!(*kind, arrow_ipc::MessageHeader::RecordBatch);
        assert_eq!(summary["status"], "completed");
        assert_eq!(summary["metrics"], serde_json::to_string(&r.metrics).unwrap());
        assert_eq!(summary["solver_stats"], serde_json::to_string(&r.solver_stats).unwrap());
        assert!(!summary.contains_key("diverged_at"));
    }
}

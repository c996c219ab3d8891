//! Arrow IPC answers (`application/vnd.apache.arrow.stream`): a run streamed batch by
//! batch while it computes (the encoder is [`ftc::arrow`], the same as `ftc simulate
//! --format arrow`), and the case listing of a campaign.

use std::io;
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_ipc::writer::StreamWriter;
use arrow_schema::{ArrowError, Field, Schema};
use serde_json::Value;

use ftc::arrow::ArrowSink;
use ftc::campaign::{case_table, CaseOutcome, Column};
use ftc::channels::with_channels;
use ftc::Scenario;

use super::{client_gone, ChunkWriter, Client, UntilGone};

/// Runs `scenario` into an Arrow stream on `out`: the schema leaves at once, each batch
/// as soon as it is full, the summary with the last one. Stops when the client goes.
/// Its signals are named after the scenario's plant.
pub fn stream_run(scenario: &Scenario, client: &Client, out: &mut ChunkWriter) -> io::Result<()> {
    with_channels(scenario.plant.channels(), || {
        let mut sink = ArrowSink::new(out).map_err(into_io)?;
        let summary = ftc::engine::run(scenario, &mut UntilGone { sink: &mut sink, client }).map_err(client_gone)?;
        sink.finish(&summary).map_err(into_io)?;
        Ok(())
    })
}

fn into_io(e: ArrowError) -> io::Error {
    match e {
        ArrowError::IoError(_, e) => e,
        e => io::Error::other(e),
    }
}

/// The finished cases of a campaign as one Arrow record batch stream: the columns of
/// [`ftc::campaign::case_table`] (UInt64 index, Utf8 status, Boolean success, a Float64
/// column per numeric parameter and Utf8 for others, Float64 metrics, null where a case has none).
pub fn cases(cases: &[CaseOutcome]) -> Result<Vec<u8>, ArrowError> {
    let mut fields = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    for (name, column) in case_table(cases) {
        let (array, nullable): (ArrayRef, bool) = match column {
            Column::Index(v) => (Arc::new(UInt64Array::from(v)), false),
            Column::Text(v) => (Arc::new(StringArray::from(v)), false),
            Column::Flag(v) => (Arc::new(BooleanArray::from(v)), false),
            Column::Number(v) => (Arc::new(Float64Array::from(v)), true),
            Column::Value(v) if v.iter().all(|x| x.is_none_or(Value::is_number)) => {
                (Arc::new(Float64Array::from(v.iter().map(|x| x.and_then(Value::as_f64)).collect::<Vec<_>>())), true)
            }
            Column::Value(v) => {
                let text = |x: &Value| x.as_str().map_or_else(|| x.to_string(), str::to_owned);
                (Arc::new(StringArray::from(v.iter().map(|x| x.map(text)).collect::<Vec<_>>())), true)
            }
        };
        fields.push(Field::new(name, array.data_type().clone(), nullable));
        arrays.push(array);
    }
    let schema = Arc::new(Schema::new(fields));
    let batch = RecordBatch::try_new(schema.clone(), arrays)?;
    let mut writer = StreamWriter::try_new(Vec::new(), &schema)?;
    writer.write(&batch)?;
    writer.finish()?;
    writer.into_inner()
}

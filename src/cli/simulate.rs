//! `ftc simulate`: one closed-loop run.

use std::io::{self, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;

use ftc::channels::with_channels;
use ftc::result::RunSummary;
use ftc::Status;

use super::scenario_args::ScenarioArgs;

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Json,
    Csv,
    /// Arrow IPC stream (`.arrows`), written batch by batch as the run computes.
    Arrow,
}

#[derive(clap::Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Output format (arrow: an Arrow IPC stream, `.arrows`).
    #[arg(long, value_enum, default_value = "json")]
    format: Format,
    /// Write the result here instead of standard output.
    #[arg(long, short)]
    output: Option<PathBuf>,
}

/// Runs the scenario the arguments describe and writes its result.
pub fn run(args: &SimulateArgs) -> Result<ExitCode, String> {
    let scenario = args.scenario.scenario()?;
    let out: Box<dyn Write> = match &args.output {
        Some(path) => Box::new(std::fs::File::create(path).map_err(|e| format!("creating {}: {e}", path.display()))?),
        None => Box::new(io::stdout().lock()),
    };
    let mut out = io::BufWriter::new(out);
    let summary = match args.format {
        Format::Arrow => with_channels(scenario.plant.channels(), || {
            let mut sink = ftc::arrow::ArrowSink::new(&mut out).map_err(|e| e.to_string())?;
            let summary = ftc::engine::run(&scenario, &mut sink).map_err(|e| e.to_string())?;
            sink.finish(&summary).map_err(|e| e.to_string())?;
            Ok::<_, String>(summary)
        })?,
        Format::Json | Format::Csv => {
            let result = ftc::simulate(&scenario);
            if matches!(args.format, Format::Csv) {
                result.write_csv(&mut out).map_err(|e| e.to_string())?;
            } else {
                serde_json::to_writer(&mut out, &result).map_err(|e| e.to_string())?;
            }
            result.summary()
        }
    };
    out.flush().map_err(|e| e.to_string())?;
    with_channels(scenario.plant.channels(), || report(&summary));
    Ok(ExitCode::SUCCESS)
}

/// One line on standard error: the metrics of a completed run (in the display units of the
/// plant's channels in force), or where it diverged.
fn report(result: &RunSummary) {
    let rms = &result.metrics.rms_error;
    match result.status {
        Status::Completed => {
            let errors: Vec<String> = rms
                .iter()
                .map(|(state, e)| {
                    let (unit, scale) = state.info().display();
                    format!("e_{} {:.3e} {unit}", state.name(), e * scale)
                })
                .collect();
            eprintln!("completed: RMS {}", errors.join(", "))
        }
        Status::Diverged => eprintln!(
            "diverged at t = {} s: {}",
            result.diverged_at.unwrap_or_default(),
            result.message.as_deref().unwrap_or_default()
        ),
    }
}

//! `ftc campaign`: run a fault campaign with a progress bar.

use std::io::{self, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{json, Value};

use ftc::channels::with_channels;

use ftc::campaign::{self, Aggregates, CampaignPlan, CampaignSpec, Shard};
use ftc::figures::{self, CaseMetric};

use super::input::read_object;

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Json,
    Csv,
}

#[derive(clap::Args)]
pub struct CampaignArgs {
    /// Campaign document (JSON): {"scenario", "variations", "samples", "seed", "success"}; `-` reads standard input.
    #[arg(long, value_name = "FILE|-")]
    spec: PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// Run only shard K of N (the cases K, K+N, K+2N, ...; K from 0), so that machines
    /// can share a campaign; the aggregates then cover this shard.
    #[arg(long, value_name = "K/N")]
    shard: Option<Shard>,
    /// JSON (aggregates and cases) or CSV (one row per case).
    #[arg(long, value_enum, default_value = "json")]
    format: Format,
    /// Write the result here instead of standard output.
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Also write the campaign figure (a metric against a varied parameter) as SVG.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// The varied parameter on the figure's x axis (a variation's path; default the first).
    #[arg(long, value_name = "PATH")]
    plot_parameter: Option<String>,
    /// The metric on the figure's y axis: rms_error|max_abs_error|iae . V|gamma|chi.
    #[arg(long, default_value = "rms_error.chi")]
    plot_metric: CaseMetric,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Runs every case of the campaign and writes the cases and their aggregates.
/// The spec's `success` and the results are named after the channels of the plant the
/// spec's scenario flies.
pub fn run(args: &CampaignArgs) -> Result<ExitCode, String> {
    let document = read_object(&args.spec, "a campaign")?;
    let plant = campaign::plant_of(document.get("scenario").unwrap_or(&Value::Null));
    with_channels(plant, || run_spec(args, document))
}

fn run_spec(args: &CampaignArgs, document: serde_json::Map<String, Value>) -> Result<ExitCode, String> {
    let spec: CampaignSpec = serde_path_to_error::deserialize(Value::Object(document))
        .map_err(|e| format!("invalid campaign: {}: {}", e.path(), e.inner()))?;
    let plan = CampaignPlan::new(&spec).map_err(|e| format!("invalid campaign: {e}"))?;
    let shard = args.shard.unwrap_or(Shard::ALL);
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(shard.len(plan.len()) as u64) };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} cases, {per_sec}, eta {eta} {msg}")
            .expect("a valid template"),
    );
    let indices: Vec<usize> = shard.indices(plan.len()).collect();
    let cases = campaign::run(&plan, &indices, args.threads, &AtomicBool::new(false), |_| bar.inc(1));
    let aggregates = Aggregates::of(&cases);
    bar.finish_with_message(format!("{} of {} succeeded", aggregates.successes, cases.len()));

    if let Some(path) = &args.plot {
        let parameter = match (&args.plot_parameter, spec.variations.first()) {
            (Some(p), _) => p.clone(),
            (None, Some(v)) => v.path.name().to_owned(),
            (None, None) => return Err("--plot needs a campaign with variations".into()),
        };
        let svg = figures::campaign(&cases, &parameter, args.plot_metric).map_err(|e| e.to_string())?;
        std::fs::write(path, svg).map_err(|e| format!("writing {}: {e}", path.display()))?;
    }
    let out: Box<dyn Write> = match &args.output {
        Some(path) => Box::new(std::fs::File::create(path).map_err(|e| format!("creating {}: {e}", path.display()))?),
        None => Box::new(io::stdout().lock()),
    };
    let mut out = io::BufWriter::new(out);
    match args.format {
        Format::Json => {
            let doc = json!({"total": plan.len(), "aggregates": aggregates, "cases": cases});
            serde_json::to_writer(&mut out, &doc).map_err(|e| e.to_string())?;
        }
        Format::Csv => campaign::write_csv(&cases, &mut out).map_err(|e| e.to_string())?,
    }
    out.flush().map_err(|e| e.to_string())?;
    Ok(ExitCode::SUCCESS)
}

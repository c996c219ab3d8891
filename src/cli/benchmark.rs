//! `ftc benchmark`: fly the benchmark suite with our designs, or hand its inputs to an
//! FMU harness and score what it flew; writes `report.json`, `report.md`, `report.html`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};

use ftc::benchmark::{self, harness, BenchDesign, Report, Suite};

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Designs {
    Paper,
    Robust,
    Baseline,
    All,
}

#[derive(clap::Args)]
pub struct BenchmarkArgs {
    /// The design(s) to fly.
    #[arg(long, value_enum, default_value = "all")]
    design: Designs,
    /// The reduced suite: the first flights of each case only (seconds instead of minutes).
    #[arg(long)]
    reduced: bool,
    /// Only this case (repeatable; default every case of the suite).
    #[arg(long = "case", value_name = "NAME")]
    cases: Vec<String>,
    /// The suite document (default the published benchmarks/suite-v2.json, built in).
    #[arg(long, value_name = "FILE")]
    suite: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// Write the inputs of every flight for an FMU harness (DIR/flights.json and
    /// DIR/inputs/CASE-INDEX.arrows) instead of flying.
    #[arg(long, conflicts_with = "flights")]
    inputs: bool,
    /// Score the flights an FMU harness recorded (FLIGHTS/CASE-INDEX.arrows) instead of flying.
    #[arg(long, value_name = "DIR")]
    flights: Option<PathBuf>,
    /// With --flights: the name of the controller in the report.
    #[arg(long, default_value = "controller")]
    name: String,
    /// The directory to write to.
    #[arg(long, short, value_name = "DIR")]
    output: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

pub fn run(args: &BenchmarkArgs) -> Result<ExitCode, String> {
    let suite = match &args.suite {
        None => Suite::published(),
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| format!("reading {}: {e}", path.display()))?;
            Suite::from_json(&text).map_err(|e| format!("invalid suite {}: {e}", path.display()))?
        }
    };
    let cases = suite.select(&args.cases)?;
    std::fs::create_dir_all(&args.output).map_err(|e| format!("creating {}: {e}", args.output.display()))?;
    if args.inputs {
        let manifest = harness::write_inputs(&suite, &cases, args.reduced, &args.output)?;
        let flights = manifest["flights"].as_array().map_or(0, Vec::len);
        eprintln!("wrote the inputs of {flights} flights to {}", args.output.join("inputs").display());
        return Ok(ExitCode::SUCCESS);
    }
    let started = std::time::Instant::now();
    let report = match &args.flights {
        Some(dir) => harness::score_flights(&suite, &cases, args.reduced, dir, &args.name)?,
        None => {
            let chosen: Vec<BenchDesign> = match args.design {
                Designs::All => BenchDesign::ALL.to_vec(),
                Designs::Paper => vec![BenchDesign::Paper],
                Designs::Robust => vec![BenchDesign::Robust],
                Designs::Baseline => vec![BenchDesign::Baseline],
            };
            let total = benchmark::count_flights(&suite, &cases, &chosen, args.reduced)
                .map_err(|e| format!("invalid suite: {e}"))?;
            let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(total as u64) };
            bar.set_style(
                ProgressStyle::with_template("{bar:40} {pos}/{len} flights, {per_sec}, eta {eta}")
                    .expect("a valid template"),
            );
            let report = Report::fly(&suite, &cases, &chosen, args.reduced, args.threads, &|| bar.inc(1), &|| false)
                .map_err(|e| format!("invalid suite: {e}"))?
                .expect("never stopped");
            bar.finish_and_clear();
            report
        }
    };
    report.write_files(&suite, &args.output)?;
    for (name, design) in &report.designs {
        eprintln!(
            "{name}: {:.1} % of {} flights successful, {} of {} cases passed",
            100.0 * design.success_rate,
            design.flights,
            design.cases_passed,
            design.cases.len()
        );
    }
    eprintln!("wrote {}/report.{{json,md,html}} in {:.1} s", args.output.display(), started.elapsed().as_secs_f64());
    Ok(ExitCode::SUCCESS)
}

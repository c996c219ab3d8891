//! `ftc benchmark`: fly the benchmark suite with our designs, or hand its inputs to an
//! FMU harness and score what it flew; writes `report.json`, `report.md`, `report.html`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;

use ftc::benchmark::{self, exchange, BenchDesign, CaseInputs, Report, Suite};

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

fn write(path: &Path, contents: impl AsRef<[u8]>) -> Result<(), String> {
    std::fs::write(path, contents).map_err(|e| format!("writing {}: {e}", path.display()))
}

fn flight_file(case: &str, index: usize) -> String {
    format!("{case}-{index}.arrows")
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
        return write_inputs(&suite, &cases, args);
    }
    let started = std::time::Instant::now();
    let report = match &args.flights {
        Some(dir) => {
            let read = |case: &str, index: usize| {
                let path = dir.join(flight_file(case, index));
                let file = std::fs::File::open(&path).map_err(|e| format!("reading {}: {e}", path.display()))?;
                exchange::read_flight(std::io::BufReader::new(file)).map_err(|e| format!("{}: {e}", path.display()))
            };
            let scored = benchmark::score_design(&suite, &cases, args.reduced, read)?;
            Report::of(&suite, &cases, args.reduced, BTreeMap::from([(args.name.clone(), scored)]))
        }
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
    let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    write(&args.output.join("report.json"), json + "\n")?;
    write(&args.output.join("report.md"), report.markdown())?;
    write(&args.output.join("report.html"), report.html(&suite).map_err(|e| e.to_string())?)?;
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

/// Writes `flights.json` (what to fly: case, index, file, timing, plant settings, the
/// actuators' stuck times) and the inputs of every flight.
fn write_inputs(suite: &Suite, cases: &[&benchmark::SuiteCase], args: &BenchmarkArgs) -> Result<ExitCode, String> {
    let dir = args.output.join("inputs");
    std::fs::create_dir_all(&dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
    let flights = benchmark::flights_of(suite, cases, BenchDesign::Paper, args.reduced)
        .map_err(|e| format!("invalid suite: {e}"))?;
    let mut manifest = Vec::with_capacity(flights.len());
    for (case, index, scenario) in &flights {
        let file = flight_file(case, *index);
        let path = dir.join(&file);
        let out = std::fs::File::create(&path).map_err(|e| format!("creating {}: {e}", path.display()))?;
        exchange::write_inputs(&CaseInputs::of(scenario), std::io::BufWriter::new(out))?;
        let faults = &scenario.actuator_faults;
        manifest.push(json!({
            "case": case, "index": index, "inputs": format!("inputs/{file}"), "flight": file,
            "duration": scenario.duration, "comm_step": scenario.comm_step, "step": scenario.step,
            "initial": scenario.initial, "saturate": scenario.plant.saturates(),
            "stuck_at": {"T": faults.t.stuck_at, "n": faults.n.stuck_at, "mu": faults.mu.stuck_at},
        }));
    }
    let doc = json!({"suite": suite.suite, "reduced": args.reduced, "flights": manifest});
    write(&args.output.join("flights.json"), serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())? + "\n")?;
    eprintln!("wrote the inputs of {} flights to {}", flights.len(), dir.display());
    Ok(ExitCode::SUCCESS)
}

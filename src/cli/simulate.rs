//! `ftc simulate`: one closed-loop run.

use std::io::{self, Read, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;
use serde_json::{Map, Value};

use ftc::{Scenario, Status};

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Json,
    Csv,
}

#[derive(Clone, Copy, ValueEnum)]
enum ControllerArg {
    Ftc,
    Baseline,
}

#[derive(Clone, Copy, ValueEnum)]
enum ModeArg {
    Continuous,
    Sampled,
}

#[derive(clap::Args)]
pub struct SimulateArgs {
    /// Preset the scenario starts from (see `ftc presets`).
    #[arg(long)]
    preset: Option<String>,
    /// Scenario document (JSON, SPEC section 8); `-` reads standard input.
    #[arg(long, value_name = "FILE|-")]
    scenario: Option<PathBuf>,
    /// Control law: the FTC design or the baseline without fault information.
    #[arg(long, value_enum)]
    controller: Option<ControllerArg>,
    /// Closed-loop semantics: one ODE (continuous) or a Gauss-Seidel co-simulation (sampled).
    #[arg(long, value_enum)]
    mode: Option<ModeArg>,
    /// Simulated time (s).
    #[arg(long)]
    duration: Option<f64>,
    /// RK4 step (s); in sampled mode the largest internal sub-step.
    #[arg(long)]
    step: Option<f64>,
    /// Communication step of the sampled mode (s): at most the step, or a whole multiple of it.
    #[arg(long)]
    comm_step: Option<f64>,
    /// Spacing of the output samples (s).
    #[arg(long)]
    output_interval: Option<f64>,
    /// Bound on the adaptive sliding gain m (not in the paper); helps sampled loops.
    #[arg(long)]
    m_max: Option<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value = "json")]
    format: Format,
    /// Write the result here instead of standard output.
    #[arg(long, short)]
    output: Option<PathBuf>,
}

impl SimulateArgs {
    /// The scenario document: file (or stdin) overlaid with the command-line options.
    fn document(&self) -> Result<Value, String> {
        let mut doc = match &self.scenario {
            None => Map::new(),
            Some(path) => {
                let text = if path.as_os_str() == "-" {
                    let mut s = String::new();
                    io::stdin().read_to_string(&mut s).map_err(|e| format!("reading standard input: {e}"))?;
                    s
                } else {
                    std::fs::read_to_string(path).map_err(|e| format!("reading {}: {e}", path.display()))?
                };
                match serde_json::from_str(&text).map_err(|e| format!("{}: malformed JSON: {e}", path.display()))? {
                    Value::Object(map) => map,
                    _ => return Err(format!("{}: a scenario must be a JSON object", path.display())),
                }
            }
        };
        let mut set = |key: &str, value: Value| {
            doc.insert(key.to_owned(), value);
        };
        if let Some(p) = &self.preset {
            set("preset", p.as_str().into());
        }
        if let Some(c) = self.controller {
            set("controller", match c { ControllerArg::Ftc => "ftc", ControllerArg::Baseline => "baseline" }.into());
        }
        if let Some(m) = self.mode {
            set("mode", match m { ModeArg::Continuous => "continuous", ModeArg::Sampled => "sampled" }.into());
        }
        for (key, value) in [("duration", self.duration), ("step", self.step), ("comm_step", self.comm_step), ("output_interval", self.output_interval)] {
            if let Some(v) = value {
                set(key, v.into());
            }
        }
        if let Some(m_max) = self.m_max {
            let gains = doc.entry("gains").or_insert_with(|| Value::Object(Map::new()));
            match gains {
                Value::Object(g) => {
                    g.insert("m_max".into(), m_max.into());
                }
                _ => return Err("/gains: must be an object".into()),
            }
        }
        Ok(Value::Object(doc))
    }
}

/// Runs the scenario the arguments describe and writes its result.
pub fn run(args: &SimulateArgs) -> Result<ExitCode, String> {
    let scenario = Scenario::from_value(args.document()?).map_err(|e| format!("invalid scenario: {e}"))?;
    let result = ftc::simulate(&scenario);
    let out: Box<dyn Write> = match &args.output {
        Some(path) => Box::new(std::fs::File::create(path).map_err(|e| format!("creating {}: {e}", path.display()))?),
        None => Box::new(io::stdout().lock()),
    };
    let mut out = io::BufWriter::new(out);
    match args.format {
        Format::Json => serde_json::to_writer(&mut out, &result).map_err(|e| e.to_string())?,
        Format::Csv => result.write_csv(&mut out).map_err(|e| e.to_string())?,
    }
    out.flush().map_err(|e| e.to_string())?;
    let rms = &result.metrics.rms_error;
    match result.status {
        Status::Completed => eprintln!(
            "completed: RMS e_V {:.3e} m/s, e_gamma {:.3e} deg, e_chi {:.3e} deg",
            rms.v,
            rms.gamma.to_degrees(),
            rms.chi.to_degrees()
        ),
        Status::Diverged => eprintln!(
            "diverged at t = {} s: {}",
            result.diverged_at.unwrap_or_default(),
            result.message.as_deref().unwrap_or_default()
        ),
    }
    Ok(ExitCode::SUCCESS)
}


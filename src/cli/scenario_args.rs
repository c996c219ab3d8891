//! The options that describe one scenario, shared by the subcommands that run one.

use std::path::PathBuf;

use serde_json::{Map, Value};

use ftc::scenario::Solver;
use ftc::{ControllerKind, Mode, Scenario};

use super::input::read_object;

/// A scenario on the command line: the preset, overlaid by the scenario file,
/// overlaid by the options.
#[derive(clap::Args)]
pub struct ScenarioArgs {
    /// Preset the scenario starts from (see `ftc presets`).
    #[arg(long)]
    preset: Option<String>,
    /// The built-in plant to fly (see `ftc plants`) with its default parameters; without
    /// --preset the preset of the plant's name (`quadrotor`), if there is one.
    #[arg(long)]
    plant: Option<String>,
    /// Scenario document (JSON, `docs/reference.md`); `-` reads standard input.
    #[arg(long, value_name = "FILE|-")]
    scenario: Option<PathBuf>,
    /// Control law: the FTC design or the baseline without fault information.
    #[arg(long, value_enum)]
    controller: Option<ControllerKind>,
    /// Closed-loop semantics: one ODE (continuous) or a Gauss-Seidel co-simulation (sampled).
    #[arg(long, value_enum)]
    mode: Option<Mode>,
    /// Simulated time (s).
    #[arg(long)]
    duration: Option<f64>,
    /// RK4 step (s); in sampled mode the largest internal sub-step.
    #[arg(long)]
    step: Option<f64>,
    /// Integrator of the continuous mode: fixed-step RK4, or error-controlled: Dormand-Prince 5(4), DOP853, Rosenbrock ROS4 / RODAS3, exponential HochOst4.
    #[arg(long, value_enum)]
    solver: Option<Solver>,
    /// Relative error tolerance of the adaptive solvers (dopri5, dop853, ros4, rodas3, hochost4).
    #[arg(long)]
    rtol: Option<f64>,
    /// Absolute error tolerance of the adaptive solvers.
    #[arg(long)]
    atol: Option<f64>,
    /// Communication step of the sampled mode (s): at most the step, or a whole multiple of it.
    #[arg(long)]
    comm_step: Option<f64>,
    /// Spacing of the output samples (s).
    #[arg(long)]
    output_interval: Option<f64>,
    /// Bound on the adaptive sliding gain m (not in the paper); helps sampled loops.
    #[arg(long)]
    m_max: Option<f64>,
}

impl ScenarioArgs {
    /// The validated scenario the options describe.
    pub fn scenario(&self) -> Result<Scenario, String> {
        Scenario::from_value(self.document()?).map_err(|e| format!("invalid scenario: {e}"))
    }

    /// The scenario document: file (or stdin) overlaid with the command-line options.
    fn document(&self) -> Result<Value, String> {
        let mut doc = match &self.scenario {
            None => Map::new(),
            Some(path) => read_object(path, "a scenario")?,
        };
        if let Some(plant) = &self.plant {
            let has_preset = self.preset.is_some() || doc.contains_key("preset");
            if !has_preset && ftc::preset::names().contains(&plant.as_str()) {
                doc.insert("preset".into(), plant.as_str().into());
            } else {
                doc.insert("plant".into(), serde_json::json!({ "name": plant }));
            }
        }
        let mut set = |key: &str, value: Value| {
            doc.insert(key.to_owned(), value);
        };
        if let Some(p) = &self.preset {
            set("preset", p.as_str().into());
        }
        if let Some(c) = self.controller {
            set("controller", named(c));
        }
        if let Some(m) = self.mode {
            set("mode", named(m));
        }
        if let Some(s) = self.solver {
            set("solver", named(s));
        }
        let numbers = [
            ("duration", self.duration),
            ("step", self.step),
            ("rtol", self.rtol),
            ("atol", self.atol),
            ("comm_step", self.comm_step),
            ("output_interval", self.output_interval),
        ];
        for (key, value) in numbers {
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

/// A value of one of the core's enums as the scenario document spells it (its serde name,
/// which is also the name clap parses).
fn named(value: impl serde::Serialize) -> Value {
    serde_json::to_value(value).expect("an enum of unit variants serializes")
}

//! Scenarios: the JSON shape of SPEC section 8, presets, merging and validation.
//!
//! Every field of a scenario document is optional; missing fields come from the
//! preset it names (default `"paper"`). Sections (`plant`, `initial`, `gains`,
//! `reference`, `faults`, `disturbance`, `noise`) merge key by key; signals replace whole.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::controller::ControllerKind;
use crate::error::ValidationError;
use crate::gains::Gains;
use crate::noise::Noise;
use crate::preset;
use crate::signal::Signal;
use crate::uav::UavParams;

/// Most integration steps one run may take (`duration / step`).
pub const MAX_STEPS: u64 = 2_000_000;
/// Most output samples one result may hold (`duration / output_interval`).
pub const MAX_SAMPLES: u64 = 200_001;

/// The closed-loop semantics (SPEC section 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// One ODE of plant and controller, RK4 with the law at every stage (the paper's setting).
    #[default]
    Continuous,
    /// Two co-simulation units under a Gauss-Seidel master with step `comm_step`.
    Sampled,
}

/// The integrator of the continuous mode (SPEC section 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// Classic RK4 with the fixed `step` (the paper's setting).
    #[default]
    Rk4,
    /// Dormand-Prince 5(4) with error control by `rtol` and `atol`, dense output at the
    /// output samples and exact stops at the signals' breakpoints (continuous mode only).
    Dopri5,
    /// ROS4, a linearly implicit (Rosenbrock) method of order 4(3) with the closed loop's
    /// Jacobian: steps limited by accuracy, not by the stiff input filter; otherwise as dopri5.
    Ros4,
    /// RODAS3, a stiffly accurate Rosenbrock method of order 3(2); otherwise as ros4.
    Rodas3,
}

impl Solver {
    /// Whether the solver controls its error by `rtol`/`atol` with dense output.
    pub fn is_adaptive(self) -> bool {
        self != Self::Rk4
    }
}

/// Default relative tolerance of the adaptive solvers.
pub const DEFAULT_RTOL: f64 = 1e-6;
/// Default absolute tolerance of the adaptive solvers.
pub const DEFAULT_ATOL: f64 = 1e-8;

/// Initial plant state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// Airspeed V(0) (m/s).
    #[serde(rename = "V")]
    pub v: f64,
    /// Flight-path angle gamma(0) (rad).
    pub gamma: f64,
    /// Heading chi(0) (rad).
    pub chi: f64,
}

/// One signal per state channel (references in m/s and rad, disturbances in state units per s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct StateSignals {
    #[serde(rename = "V")]
    pub v: Signal,
    pub gamma: Signal,
    pub chi: Signal,
}

/// One LOE factor signal per actuator (eq. 2): thrust, load factor, bank angle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct FaultSignals {
    #[serde(rename = "T")]
    pub t: Signal,
    pub n: Signal,
    pub mu: Signal,
}

impl StateSignals {
    pub fn to_array(&self) -> [Signal; 3] {
        [self.v.clone(), self.gamma.clone(), self.chi.clone()]
    }
}

impl FaultSignals {
    pub fn to_array(&self) -> [Signal; 3] {
        [self.t.clone(), self.n.clone(), self.mu.clone()]
    }
}

/// A complete, validated closed-loop scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The preset the missing fields came from.
    pub preset: String,
    pub controller: ControllerKind,
    pub mode: Mode,
    /// Simulated time (s).
    pub duration: f64,
    /// RK4 step (s); in sampled mode the largest internal sub-step of each unit; unused by the adaptive solvers.
    pub step: f64,
    /// Integrator of the continuous mode.
    pub solver: Solver,
    /// Relative error tolerance of the adaptive solvers (per step, per state component).
    pub rtol: f64,
    /// Absolute error tolerance of the adaptive solvers (state units).
    pub atol: f64,
    /// Communication step of the sampled mode (s): at most `step` (one sub-step) or a whole multiple of it.
    pub comm_step: f64,
    /// Spacing of the output samples (s); metrics always use every step (time-weighted).
    pub output_interval: f64,
    pub plant: UavParams,
    pub initial: Initial,
    pub reference: StateSignals,
    pub faults: FaultSignals,
    pub disturbance: StateSignals,
    pub gains: Gains,
    /// Noise and bias on the measured state (none by default).
    #[serde(default)]
    pub noise: Noise,
}

/// Sections of a scenario that merge key by key over the preset.
const SECTIONS: [&str; 7] = ["plant", "initial", "gains", "reference", "faults", "disturbance", "noise"];

impl Scenario {
    /// A named preset (see [`preset::names`]).
    pub fn preset(name: &str) -> Result<Self, ValidationError> {
        preset::build(name).ok_or_else(|| {
            ValidationError::new("/preset", format!("unknown preset `{name}`; known: {}", preset::names().join(", ")))
        })
    }

    /// Parses a scenario document (JSON text), merges it over its preset and validates it.
    pub fn from_json_str(text: &str) -> Result<Self, ValidationError> {
        let value: Value =
            serde_json::from_str(text).map_err(|e| ValidationError::new("", format!("malformed JSON: {e}")))?;
        Self::from_value(value)
    }

    /// Merges a scenario document over its preset and validates the result.
    pub fn from_value(value: Value) -> Result<Self, ValidationError> {
        Self::from_complete(Self::complete(value)?)
    }

    /// The complete document a scenario document stands for: its preset with the
    /// document merged over it (not yet type-checked or validated).
    pub fn complete(value: Value) -> Result<Map<String, Value>, ValidationError> {
        let Value::Object(doc) = value else {
            return Err(ValidationError::new("", "a scenario must be a JSON object"));
        };
        let name = match doc.get("preset") {
            None => preset::DEFAULT,
            Some(Value::String(s)) => s.as_str(),
            Some(_) => return Err(ValidationError::new("/preset", "must be a string")),
        };
        let base = Self::preset(name)?;
        let Value::Object(mut merged) = serde_json::to_value(&base).expect("a scenario serializes") else {
            unreachable!("a scenario serializes to an object")
        };
        merge(&mut merged, doc)?;
        Ok(merged)
    }

    /// Type-checks and validates a complete document (see [`Scenario::complete`]).
    pub fn from_complete(document: Map<String, Value>) -> Result<Self, ValidationError> {
        let scenario: Scenario = serde_path_to_error::deserialize(Value::Object(document)).map_err(|e| {
            let field = pointer(e.path());
            ValidationError::new(&field, e.into_inner().to_string())
        })?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// The step of the grid the engine samples on: `step`, or `comm_step` when sampled.
    fn base_step(&self) -> f64 {
        match self.mode {
            Mode::Continuous => self.step,
            Mode::Sampled => self.comm_step,
        }
    }

    /// Whether the output samples lie on the fixed step grid (everything but the adaptive
    /// solvers, whose dense output samples at any `output_interval`).
    fn uses_fixed_grid(&self) -> bool {
        !self.solver.is_adaptive() || self.mode == Mode::Sampled
    }

    /// Number of base steps (the last may be shorter) and samples between outputs.
    pub fn grid(&self) -> (usize, usize) {
        let base = self.base_step();
        let steps = ((self.duration / base) - 1e-9).ceil().max(1.0) as usize;
        let every = ((self.output_interval / base).round() as usize).max(1);
        (steps, every)
    }

    /// How many output samples a run of the scenario holds at most.
    pub fn sample_capacity(&self) -> usize {
        if self.uses_fixed_grid() {
            let (steps, every) = self.grid();
            steps / every + 2
        } else {
            (self.duration / self.output_interval) as usize + 2
        }
    }

    /// Checks ranges and consistency; the error names the offending field.
    pub fn validate(&self) -> Result<(), ValidationError> {
        let positive = |field: &str, v: f64| check(field, v, v > 0.0, "must be a finite number > 0");
        let non_negative = |field: &str, v: f64| check(field, v, v >= 0.0, "must be a finite number >= 0");

        positive("/duration", self.duration)?;
        positive("/step", self.step)?;
        positive("/comm_step", self.comm_step)?;
        positive("/output_interval", self.output_interval)?;
        if self.solver.is_adaptive() {
            if self.mode == Mode::Sampled {
                return Err(ValidationError::new(
                    "/solver",
                    "the adaptive solvers integrate the continuous mode only; the sampled mode's units step with RK4",
                ));
            }
            check("/rtol", self.rtol, self.rtol >= 1e-13 && self.rtol <= 0.1, "must lie within [1e-13, 0.1]")?;
            check("/atol", self.atol, self.atol > 0.0, "must be a finite number > 0")?;
        }
        if self.mode == Mode::Sampled && self.comm_step > self.step {
            let ratio = self.comm_step / self.step;
            if (ratio - ratio.round()).abs() > 1e-6 * ratio {
                return Err(ValidationError::new(
                    "/comm_step",
                    format!("must be a whole multiple of step ({} s); got {} s", self.step, self.comm_step),
                ));
            }
        }
        let steps = self.duration / self.step;
        if steps > MAX_STEPS as f64 {
            return Err(ValidationError::new(
                "/duration",
                format!("duration / step = {steps:.0} steps exceeds the budget of {MAX_STEPS}; shorten the run or enlarge step"),
            ));
        }
        let base = self.base_step();
        if self.uses_fixed_grid() && self.output_interval > base {
            let ratio = self.output_interval / base;
            if (ratio - ratio.round()).abs() > 1e-6 * ratio {
                return Err(ValidationError::new(
                    "/output_interval",
                    format!(
                        "must be a whole multiple of the {} ({base} s)",
                        if self.mode == Mode::Sampled { "comm_step" } else { "step" }
                    ),
                ));
            }
        }
        let samples =
            self.duration / if self.uses_fixed_grid() { self.output_interval.max(base) } else { self.output_interval };
        if samples > MAX_SAMPLES as f64 {
            return Err(ValidationError::new(
                "/output_interval",
                format!("{samples:.0} output samples exceed the limit of {MAX_SAMPLES}; enlarge output_interval"),
            ));
        }

        let p = &self.plant;
        for (name, v) in [("rho", p.rho), ("W", p.w), ("S", p.s), ("g", p.g), ("T_max", p.t_max), ("n_max", p.n_max)] {
            positive(&format!("/plant/{name}"), v)?;
        }
        non_negative("/plant/CD0", p.cd0)?;
        non_negative("/plant/k", p.k)?;

        positive("/initial/V", self.initial.v)?;
        check(
            "/initial/gamma",
            self.initial.gamma,
            self.initial.gamma.abs() < std::f64::consts::FRAC_PI_2,
            "must lie strictly between -pi/2 and pi/2 rad",
        )?;
        check("/initial/chi", self.initial.chi, true, "")?;

        for (section, signals) in
            [("reference", self.reference.to_array()), ("disturbance", self.disturbance.to_array())]
        {
            for (name, s) in ["V", "gamma", "chi"].iter().zip(&signals) {
                s.validate(&format!("/{section}/{name}"))?;
            }
        }
        for (name, s) in ["T", "n", "mu"].iter().zip(&self.faults.to_array()) {
            s.validate(&format!("/faults/{name}"))?;
        }

        check("/plant/mu_max", p.mu_max, p.mu_max > 0.0, "must be a finite number > 0 (rad)")?;
        self.noise.validate()?;

        let g = &self.gains;
        positive("/gains/gamma1", g.gamma1)?;
        non_negative("/gains/G", g.g)?;
        positive("/gains/delta0", g.delta0)?;
        non_negative("/gains/delta1", g.delta1)?;
        positive("/gains/zeta", g.zeta)?;
        positive("/gains/a_V", g.a_v)?;
        positive("/gains/m0", g.m0)?;
        if let Some(m_max) = g.m_max {
            check("/gains/m_max", m_max, m_max >= g.m0, "must be a finite number >= m0 (or null for unbounded)")?;
        }
        for i in 0..3 {
            check(&format!("/gains/A/{i}"), g.a[i], g.a[i] < 0.0, "must be < 0 (A is diagonal and Hurwitz)")?;
            positive(&format!("/gains/K/{i}"), g.k[i])?;
            positive(&format!("/gains/P/{i}"), g.p[i])?;
            positive(&format!("/gains/sigma_min/{i}"), g.sigma_min[i])?;
            check(
                &format!("/gains/sigma_max/{i}"),
                g.sigma_max[i],
                g.sigma_max[i] > g.sigma_min[i],
                "must be a finite number > sigma_min",
            )?;
            check(
                &format!("/gains/sigma_hat0/{i}"),
                g.sigma_hat0[i],
                (g.sigma_min[i]..=g.sigma_max[i]).contains(&g.sigma_hat0[i]),
                "must lie within [sigma_min, sigma_max]",
            )?;
        }
        Ok(())
    }
}

fn check(field: &str, v: f64, ok: bool, message: &str) -> Result<(), ValidationError> {
    if !v.is_finite() {
        Err(ValidationError::new(field, "must be a finite number"))
    } else if !ok {
        Err(ValidationError::new(field, format!("{message}; got {v}")))
    } else {
        Ok(())
    }
}

/// Overlays `doc` on `base`: top-level keys replace, sections merge one level deeper.
fn merge(base: &mut Map<String, Value>, doc: Map<String, Value>) -> Result<(), ValidationError> {
    for (key, value) in doc {
        let Some(slot) = base.get_mut(&key) else {
            return Err(unknown_field(&format!("/{key}"), base));
        };
        match (SECTIONS.contains(&key.as_str()), slot, value) {
            (true, Value::Object(section), Value::Object(entries)) => {
                for (k, v) in entries {
                    let Some(entry) = section.get_mut(&k) else {
                        return Err(unknown_field(&format!("/{key}/{k}"), section));
                    };
                    *entry = v;
                }
            }
            (_, slot, value) => *slot = value,
        }
    }
    Ok(())
}

fn unknown_field(field: &str, known: &Map<String, Value>) -> ValidationError {
    let names: Vec<&str> = known.keys().map(String::as_str).collect();
    ValidationError::new(field, format!("unknown field; expected one of {}", names.join(", ")))
}

/// A serde path as a JSON Pointer (RFC 6901).
pub fn pointer(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    path.iter()
        .filter_map(|seg| match seg {
            Segment::Seq { index } => Some(index.to_string()),
            Segment::Map { key } | Segment::Enum { variant: key } => Some(key.replace('~', "~0").replace('/', "~1")),
            Segment::Unknown => None,
        })
        .fold(String::new(), |acc, s| acc + "/" + &s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(json: &str) -> ValidationError {
        Scenario::from_json_str(json).unwrap_err()
    }

    #[test]
    fn empty_document_is_the_paper() {
        let s = Scenario::from_json_str("{}").unwrap();
        assert_eq!(s, Scenario::preset("paper").unwrap());
        assert_eq!(s.duration, 60.0);
        assert_eq!(s.gains.p, [0.3, 1800.0, 2000.0]);
    }

    #[test]
    fn sections_merge_key_by_key() {
        let s = Scenario::from_json_str(r#"{"controller": "baseline", "plant": {"W": 142392.15}, "gains": {"m_max": 0.3}, "faults": {"n": {"constant": 0.5}}}"#).unwrap();
        assert_eq!(s.controller, ControllerKind::Baseline);
        assert_eq!(s.plant.w, 142392.15);
        assert_eq!(s.plant.rho, 1.2251, "other plant fields come from the preset");
        assert_eq!(s.gains.m_max, Some(0.3));
        assert_eq!(s.faults.n, Signal::Constant(0.5));
        assert_eq!(s.faults.t, Scenario::preset("paper").unwrap().faults.t);
    }

    #[test]
    fn errors_name_the_field() {
        assert_eq!(err(r#"{"step": -0.001}"#).field, "/step");
        assert_eq!(err(r#"{"step": 0}"#).field, "/step");
        assert_eq!(err(r#"{"mode": "sampled", "comm_step": 0.0015}"#).field, "/comm_step");
        assert!(
            Scenario::from_json_str(r#"{"mode": "sampled", "comm_step": 0.0005}"#).is_ok(),
            "one sub-step of comm_step"
        );
        assert!(Scenario::from_json_str(r#"{"mode": "sampled", "comm_step": 0.003}"#).is_ok());
        assert_eq!(err(r#"{"duration": 1e6}"#).field, "/duration");
        assert_eq!(err(r#"{"gains": {"sigma_min": [0.0, 0.2, 0.2]}}"#).field, "/gains/sigma_min/0");
        assert_eq!(err(r#"{"gains": {"sigma_max": [1.2, 0.1, 1.2]}}"#).field, "/gains/sigma_max/1");
        assert_eq!(err(r#"{"gains": {"P": [0.3, "a", 1]}}"#).field, "/gains/P/1");
        assert_eq!(err(r#"{"gains": {"P": [0.3, 1]}}"#).field, "/gains/P");
        assert_eq!(err(r#"{"warp": 9}"#).field, "/warp");
        assert_eq!(err(r#"{"plant": {"mass": 9}}"#).field, "/plant/mass");
        assert_eq!(err(r#"{"faults": {"T": {"ramp": 1}}}"#).field, "/faults/T");
        assert_eq!(err(r#"{"faults": {"T": {"points": [[0, 1], [2, 1], [1, 0]]}}}"#).field, "/faults/T/points/2");
        assert_eq!(err(r#"{"preset": "moon"}"#).field, "/preset");
        assert_eq!(err(r#"{"controller": "pid"}"#).field, "/controller");
        assert_eq!(err(r#"{"initial": {"gamma": 2}}"#).field, "/initial/gamma");
        assert_eq!(err(r#"{"output_interval": 0.0015}"#).field, "/output_interval");
        assert_eq!(err(r#"{"duration": 10, "step": 1e-5, "output_interval": 1e-5}"#).field, "/output_interval");
        assert!(err("[1]").message.contains("object"));
        assert!(err("{").message.contains("malformed"));
        assert!(err(r#"{"warp": 9}"#).message.contains("expected one of"));
    }

    #[test]
    fn non_finite_numbers_are_rejected() {
        let mut s = Scenario::preset("paper").unwrap();
        s.gains.zeta = f64::INFINITY;
        assert_eq!(s.validate().unwrap_err().field, "/gains/zeta");
        let mut s = Scenario::preset("paper").unwrap();
        s.initial.chi = f64::NAN;
        assert_eq!(s.validate().unwrap_err().field, "/initial/chi");
    }

    #[test]
    fn every_preset_is_valid_and_round_trips() {
        for name in preset::names() {
            let s = Scenario::preset(name).unwrap();
            s.validate().unwrap();
            let text = serde_json::to_string(&s).unwrap();
            assert_eq!(Scenario::from_json_str(&text).unwrap(), s, "preset {name}");
        }
    }
}

//! Scenarios: the types of the JSON shape of `docs/reference.md` and their validation.
//!
//! Every field of a scenario document is optional; missing fields come from the
//! preset it names (default `"paper"`): that document layer (presets, merging, JSON
//! Pointers) is [`crate::document`].

use serde::{Deserialize, Serialize};

use crate::channels::{with_channels, PerActuator, PerState, State};
use crate::controller::ControllerKind;
use crate::error::ValidationError;
use crate::faults::{ActuatorFaults, SensorFaults};
use crate::gains::Gains;
use crate::noise::Noise;
use crate::plant::Plant;
use crate::plants::Flight;
use crate::scenario_plant::ScenarioPlant;
use crate::signal::Signal;

/// Most integration steps one run may take (`duration / step`).
pub const MAX_STEPS: u64 = 2_000_000;
/// Most output samples one result may hold (`duration / output_interval`).
pub const MAX_SAMPLES: u64 = 200_001;

/// The closed-loop semantics (`docs/model.md` section 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// One ODE of plant and controller, RK4 with the law at every stage (the paper's setting).
    #[default]
    Continuous,
    /// Two co-simulation units under a Gauss-Seidel master with step `comm_step`.
    Sampled,
}

/// The integrator of the continuous mode (`docs/reference.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// Classic RK4 with the fixed `step` (the paper's setting).
    #[default]
    Rk4,
    /// Dormand-Prince 5(4) with error control by `rtol` and `atol`, dense output at the
    /// output samples and exact stops at the signals' breakpoints (continuous mode only).
    Dopri5,
    /// Hairer's DOP853, order 8 with a 5th/3rd-order error estimate and a dense output of
    /// order 7; otherwise as dopri5.
    Dop853,
    /// ROS4, a linearly implicit (Rosenbrock) method of order 4(3) with the closed loop's
    /// Jacobian: steps limited by accuracy, not by the stiff input filter; otherwise as dopri5.
    Ros4,
    /// RODAS3, a stiffly accurate Rosenbrock method of order 3(2); otherwise as ros4.
    Rodas3,
    /// Hochbruck & Ostermann's exponential Runge-Kutta method of stiff order 4: the input
    /// filter and the sliding term's linear parts exactly, the rest explicitly, without a
    /// Jacobian; otherwise as dopri5.
    Hochost4,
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

/// A complete, validated closed-loop scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct Scenario {
    /// The preset the missing fields came from.
    pub preset: String,
    /// Which control law closes the loop: the reconfigurable controller (eq. 21) or the
    /// baseline without FTC (Section 4.1).
    pub controller: ControllerKind,
    /// The closed-loop semantics, continuous or sampled (`docs/model.md` section 7).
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
    /// The plant (docs/plants.md): the UAV's parameters, a built-in plant by name, or a
    /// plant written as equations.
    pub plant: ScenarioPlant,
    /// Initial plant state x(0) (m/s, rad).
    pub initial: PerState<f64>,
    /// The commands `r` the reference models follow (Section 4: m/s and rad).
    pub reference: PerState<Signal>,
    /// One LOE factor signal per actuator (eq. 2): thrust, load factor, bank angle.
    pub faults: PerActuator<Signal>,
    /// The additive disturbance `w` of eq. (1), per state (state units per s).
    pub disturbance: PerState<Signal>,
    /// Every gain of eq. (8)-(11), (19)-(21) and Remark 1 (the paper's values by default) and
    /// the design's limits (`docs/model.md` sections 3-5); `A`, `K`, `P` by their diagonals.
    pub gains: Gains,
    /// Noise and bias on the measured state (none by default).
    #[serde(default)]
    pub noise: Noise,
    /// Stuck actuators and actuator biases (docs/designs.md; none by default).
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(value_type = PerActuator<crate::faults::ActuatorFault>))]
    pub actuator_faults: ActuatorFaults,
    /// Biases on what the controller measures (docs/designs.md; none by default).
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(value_type = PerState<crate::faults::SensorFault>))]
    pub sensor_faults: SensorFaults,
}

/// Its sections named after its plant's channels ([`with_channels`]).
impl Serialize for Scenario {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        with_channels(self.plant.channels(), || Scenario::serialize(self, serializer))
    }
}

/// Its sections read with the channel names in force: [`Scenario::from_complete`] puts
/// the document's plant's in force first.
impl<'de> Deserialize<'de> for Scenario {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        Scenario::deserialize(deserializer)
    }
}

impl Scenario {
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

    /// Checks ranges and consistency; the error names the offending field (with the
    /// plant's channel names).
    pub fn validate(&self) -> Result<(), ValidationError> {
        with_channels(self.plant.channels(), || self.checks())
    }

    fn checks(&self) -> Result<(), ValidationError> {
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

        if let ScenarioPlant::BuiltIn(plant) = &self.plant {
            if let Some((field, message)) = plant.invalid() {
                return Err(ValidationError::new(&format!("/plant/{field}"), message));
            }
        }
        if self.gains.governor && !self.plant.fly(HasGovernor) {
            return Err(ValidationError::new(
                "/gains/governor",
                format!("the plant `{}` has no reference governor", self.plant.channels().plant),
            ));
        }

        if let Some((state, message)) = self.plant.fly(CheckInitial(self.initial.into())) {
            return Err(ValidationError::new(&format!("/initial/{}", state.name()), message));
        }

        for (section, signals) in [("reference", &self.reference), ("disturbance", &self.disturbance)] {
            for (state, s) in signals.iter() {
                s.validate(&format!("/{section}/{}", state.name()))?;
            }
        }
        for (actuator, s) in self.faults.iter() {
            s.validate(&format!("/faults/{}", actuator.name()))?;
        }

        self.noise.validate()?;
        self.actuator_faults.validate()?;
        self.sensor_faults.validate()?;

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

/// Whether a plant has a reference governor.
struct HasGovernor;

impl Flight for HasGovernor {
    type Output = bool;
    fn fly<P: Plant>(self, _: P) -> bool {
        P::GOVERNOR
    }
}

/// The first component of an initial state out of the plant's domain, and why.
struct CheckInitial(nalgebra::Vector3<f64>);

impl Flight for CheckInitial {
    type Output = Option<(State, String)>;
    fn fly<P: Plant>(self, plant: P) -> Self::Output {
        plant.invalid_initial(&self.0).map(|(i, message)| (State::ALL[i], message))
    }
}

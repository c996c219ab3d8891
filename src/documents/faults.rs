//! Faults beyond the loss of effectiveness the design was derived for (eq. 2): an
//! actuator stuck at its command (lock-in-place), an additive actuator bias, and a bias
//! on what the controller measures of V, gamma, chi (not in the paper).
//!
//! The actuator delivers `(stuck ? u(t_s) : u) + b(t)` in place of the command `u`; the
//! plant then applies its loss of effectiveness and limits to what is delivered
//! (eq. 2: `sigma (u_delivered)`). The controller is not told: it keeps the command it
//! issued. A sensor bias adds to the measurement the controller takes, after the noise
//! of [`crate::noise`]; the true state (and every metric) is unbiased.

use std::cell::Cell;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::channels::{PerActuator, PerState};
use crate::error::ValidationError;
use crate::plant::{lift, LoopScalar};
use crate::signal::Signal;

/// One actuator's fault besides its LOE factor.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorFault {
    /// From this time (s) on, the delivered command stays at its value then (null: never).
    pub stuck_at: Option<f64>,
    /// Added to the delivered command, in the actuator's unit (N, 1, rad) (null: none).
    pub bias: Option<Signal>,
}

/// One measured channel's fault besides its noise.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct SensorFault {
    /// Added to what the controller measures, in the state's unit (m/s, rad); a
    /// `points` signal gives a drift (null: none).
    pub bias: Option<Signal>,
}

/// The scenario's `actuator_faults`: one entry per actuator.
pub type ActuatorFaults = PerActuator<ActuatorFault>;

/// The scenario's `sensor_faults`: one entry per measured state.
pub type SensorFaults = PerState<SensorFault>;

impl ActuatorFaults {
    /// Whether any actuator has a stuck time or a bias.
    pub fn is_active(&self) -> bool {
        self.iter().any(|(_, f)| f.stuck_at.is_some() || f.bias.is_some())
    }

    /// Checks the stuck times and the bias signals; the error names the field.
    pub fn validate(&self) -> Result<(), ValidationError> {
        for (actuator, f) in self.iter() {
            let name = actuator.name();
            if let Some(t) = f.stuck_at {
                if !(t.is_finite() && t >= 0.0) {
                    return Err(ValidationError::new(
                        &format!("/actuator_faults/{name}/stuck_at"),
                        format!("must be a finite time >= 0 (s) or null; got {t}"),
                    ));
                }
            }
            if let Some(b) = &f.bias {
                b.validate(&format!("/actuator_faults/{name}/bias"))?;
            }
        }
        Ok(())
    }
}

impl SensorFaults {
    /// Checks the bias signals; the error names the field.
    pub fn validate(&self) -> Result<(), ValidationError> {
        for (state, f) in self.iter() {
            let name = state.name();
            if let Some(b) = &f.bias {
                b.validate(&format!("/sensor_faults/{name}/bias"))?;
            }
        }
        Ok(())
    }
}

/// Optional signals per channel, evaluated together (absent ones are 0).
#[derive(Debug, Clone)]
struct Biases {
    signals: [Option<Signal>; 3],
    /// Whether any channel has one (checked once: the closed loop asks at every stage).
    any: bool,
}

impl Biases {
    fn new(signals: [Option<Signal>; 3]) -> Self {
        let any = signals.iter().any(Option::is_some);
        Self { signals, any }
    }

    #[inline]
    fn at(&self, t: f64) -> Vector3<f64> {
        if !self.any {
            return Vector3::zeros();
        }
        Vector3::from_fn(|i, _| self.signals[i].as_ref().map_or(0.0, |s| s.at(t)))
    }

    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        self.signals.iter().flatten().filter_map(|s| s.next_breakpoint(t)).reduce(f64::min)
    }
}

/// Lock-in-place (`stuck_at`): per actuator the time from which its delivered command
/// stays at its value then, and the commands frozen so far (each taken at the first
/// [`Stuck::observe`] at or after its time). One piece of code for the continuous loop,
/// the sampled one and the plant FMU ([`crate::cosim::PlantUnit`]).
#[derive(Debug, Clone, Default)]
pub struct Stuck {
    at: [Option<f64>; 3],
    frozen: Cell<[Option<f64>; 3]>,
    /// Whether any channel is frozen (checked at every stage of the closed loop).
    any_frozen: Cell<bool>,
}

impl Stuck {
    /// Per actuator, the time from which it is stuck (none: never), nothing frozen yet.
    pub fn new(at: [Option<f64>; 3]) -> Self {
        Self { at, ..Self::default() }
    }

    fn set_frozen(&self, frozen: [Option<f64>; 3]) {
        self.frozen.set(frozen);
        self.any_frozen.set(frozen.iter().any(Option::is_some));
    }

    /// The command `u` issued at time `t` (in time order): freezes the channels whose
    /// stuck time has come at `u`.
    #[inline]
    pub fn observe(&self, t: f64, u: &Vector3<f64>) {
        if self.at == [None; 3] {
            return;
        }
        let mut frozen = self.frozen.get();
        for i in 0..3 {
            if frozen[i].is_none() && self.at[i].is_some_and(|ts| t >= ts) {
                frozen[i] = Some(u[i]);
            }
        }
        self.set_frozen(frozen);
    }

    /// The command the actuators hold for `u` (over dual numbers, a frozen channel is a constant).
    #[inline]
    pub fn apply<D: LoopScalar>(&self, u: &Vector3<D>) -> Vector3<D> {
        if !self.any_frozen.get() {
            return *u;
        }
        let frozen = self.frozen.get();
        Vector3::from_fn(|i, _| frozen[i].map_or(u[i], D::from))
    }

    /// The first stuck time strictly after `t`.
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        self.at.iter().flatten().copied().filter(|ts| *ts > t).reduce(f64::min)
    }

    /// The frozen commands, as `[frozen?, value]` per channel (FMU state snapshots).
    pub fn to_array(&self) -> [f64; 6] {
        let f = self.frozen.get();
        let pair = |v: Option<f64>| v.map_or([0.0, 0.0], |v| [1.0, v]);
        let [a, b, c] = f.map(pair);
        [a[0], a[1], b[0], b[1], c[0], c[1]]
    }

    /// Restores what [`Stuck::to_array`] returned.
    pub fn restore(&self, a: &[f64]) {
        self.set_frozen(std::array::from_fn(|i| (a[2 * i] == 1.0).then_some(a[2 * i + 1])));
    }
}

/// The actuators between the controller and the plant: what they deliver for a command.
#[derive(Debug, Clone)]
pub struct Actuators {
    stuck: Stuck,
    bias: Biases,
}

impl Actuators {
    /// The actuators of the scenario's `actuator_faults`.
    pub fn new(faults: &ActuatorFaults) -> Self {
        let e = faults.as_ref().into_array();
        Self { stuck: Stuck::new(e.map(|f| f.stuck_at)), bias: Biases::new(e.map(|f| f.bias.clone())) }
    }

    /// The lock-in-place part alone (the sampled loop's plant unit holds it).
    pub fn stuck(&self) -> &Stuck {
        &self.stuck
    }

    /// The additive biases at time `t`.
    pub fn bias(&self, t: f64) -> Vector3<f64> {
        self.bias.at(t)
    }

    /// The command `u` issued at time `t` of the run's grid (in time order): freezes
    /// the channels whose stuck time has come at `u`.
    pub fn observe(&self, t: f64, u: &Vector3<f64>) {
        self.stuck.observe(t, u);
    }

    /// What the actuators deliver at time `t` for the command `u` (over dual numbers, a
    /// stuck channel is a constant).
    #[inline]
    pub fn deliver<D: LoopScalar>(&self, t: f64, u: &Vector3<D>) -> Vector3<D> {
        self.stuck.apply(u) + lift(&self.bias.at(t))
    }

    /// The first stuck time or bias breakpoint strictly after `t`.
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        self.stuck.next_breakpoint(t).into_iter().chain(self.bias.next_breakpoint(t)).reduce(f64::min)
    }
}

/// The sensors' biases on the controller's measurement.
#[derive(Debug, Clone)]
pub struct SensorBias(Biases);

impl SensorBias {
    /// The sensors of the scenario's `sensor_faults`.
    pub fn new(faults: &SensorFaults) -> Self {
        Self(Biases::new(faults.as_ref().into_array().map(|f| f.bias.clone())))
    }

    /// The bias added to the measurement at time `t`.
    #[inline]
    pub fn at(&self, t: f64) -> Vector3<f64> {
        self.0.at(t)
    }

    /// The first bias breakpoint strictly after `t`.
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        self.0.next_breakpoint(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stuck_actuator_keeps_its_command_and_a_bias_adds() {
        let faults = ActuatorFaults {
            n: ActuatorFault { stuck_at: Some(2.0), bias: None },
            mu: ActuatorFault { stuck_at: None, bias: Some(Signal::Constant(0.1)) },
            ..ActuatorFaults::default()
        };
        let a = Actuators::new(&faults);
        let u = |k: f64| Vector3::new(1000.0 * k, 1.0 + k, 0.5 * k);
        for k in 0..5 {
            let t = k as f64;
            a.observe(t, &u(t));
            let d = a.deliver(t, &u(t));
            assert_eq!(d[0], u(t)[0]);
            assert_eq!(d[1], if t >= 2.0 { 3.0 } else { u(t)[1] }, "at {t}");
            assert!((d[2] - (u(t)[2] + 0.1)).abs() < 1e-15);
        }
        assert_eq!(a.next_breakpoint(0.0), Some(2.0));
        assert_eq!(a.next_breakpoint(2.0), None);
    }

    #[test]
    fn invalid_fields_are_named() {
        let mut f = ActuatorFaults::default();
        f.mu.stuck_at = Some(-1.0);
        assert_eq!(f.validate().unwrap_err().field, "/actuator_faults/mu/stuck_at");
        let s = SensorFaults {
            chi: SensorFault { bias: Some(Signal::Points(vec![[1.0, 0.0], [0.5, 1.0]])) },
            ..SensorFaults::default()
        };
        assert_eq!(s.validate().unwrap_err().field, "/sensor_faults/chi/bias/points/1");
    }
}

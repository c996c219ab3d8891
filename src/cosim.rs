//! The two co-simulation units of the sampled semantics (SPEC section 7) with an
//! FMI-like life cycle (set inputs, read outputs, `do_step` over a communication
//! interval with the inputs held). `ftc-fmu` wraps exactly these; [`crate::engine`]
//! connects them with a Gauss-Seidel master.

use nalgebra::Vector3;

use crate::controller::{Controller, ControllerKind, ControllerState};
use crate::error::Divergence;
use crate::gains::Gains;
use crate::plant::NonAffinePlant;
use crate::rk4;
use crate::signal::Signal;
use crate::uav::{Uav, UavParams};

/// Three signals, one per channel, evaluated together.
pub type Signals3 = [Signal; 3];

pub fn eval3(signals: &Signals3, t: f64) -> Vector3<f64> {
    Vector3::new(signals[0].at(t), signals[1].at(t), signals[2].at(t))
}

/// Built-in exogenous profiles of the plant: the true LOE factors multiply the
/// `sigma` inputs (eq. 2), the disturbance adds to the `w` inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantProfiles {
    pub faults: Signals3,
    pub disturbance: Signals3,
}

/// The 3-DOF UAV (eq. 26) as a unit: inputs `u`, `sigma`, `w`, output `x`.
#[derive(Debug, Clone)]
pub struct PlantUnit {
    uav: Uav,
    profiles: Option<PlantProfiles>,
    step: f64,
    /// Time of the last communication point.
    pub time: f64,
    /// Plant state `[V, gamma, chi]`.
    pub x: Vector3<f64>,
    /// Commanded input `[T, n, mu]`.
    pub u: Vector3<f64>,
    /// LOE factor inputs (multiplied by the built-in fault profile, if any).
    pub sigma: Vector3<f64>,
    /// Disturbance inputs (added to the built-in disturbance profile, if any).
    pub w: Vector3<f64>,
}

impl PlantUnit {
    pub fn new(params: UavParams, x0: Vector3<f64>, step: f64, profiles: Option<PlantProfiles>) -> Self {
        let uav = Uav::new(params);
        Self { u: uav.trim(&x0), uav, profiles, step, time: 0.0, x: x0, sigma: Vector3::repeat(1.0), w: Vector3::zeros() }
    }

    pub fn uav(&self) -> &Uav {
        &self.uav
    }

    /// The LOE factors acting at time `t`: inputs times the built-in profile.
    pub fn true_sigma(&self, t: f64) -> Vector3<f64> {
        match &self.profiles {
            Some(p) => self.sigma.component_mul(&eval3(&p.faults, t)),
            None => self.sigma,
        }
    }

    /// The disturbance acting at time `t`: inputs plus the built-in profile.
    pub fn disturbance(&self, t: f64) -> Vector3<f64> {
        match &self.profiles {
            Some(p) => self.w + eval3(&p.disturbance, t),
            None => self.w,
        }
    }

    /// `x' = f(x, sigma(t) sat(u)) + w(t)` with the input `u` held.
    pub fn rates(&self, t: f64, x: &Vector3<f64>) -> Result<Vector3<f64>, &'static str> {
        self.uav.rates(x, &self.u, &self.true_sigma(t), &self.disturbance(t))
    }

    /// Integrates over `[time, time + h]` with RK4 sub-steps of at most `step`.
    /// On divergence the state and time stay at the last good sub-step.
    pub fn do_step(&mut self, h: f64) -> Result<(), Divergence> {
        check_inputs(&[&self.u, &self.sigma, &self.w], self.time)?;
        let (n, hs) = rk4::substeps(h, self.step);
        let t0 = self.time;
        for i in 0..n {
            let t = t0 + i as f64 * hs;
            let next = rk4::step(|t, x| self.rates(t, x), t, &self.x, hs).map_err(|r| Divergence::new(t, r))?;
            if let Some(reason) = self.uav.singular_state(&next) {
                return Err(Divergence::new(t + hs, reason));
            }
            self.x = next;
            self.time = t0 + (i + 1) as f64 * hs;
        }
        self.time = t0 + h;
        Ok(())
    }
}

fn check_inputs(inputs: &[&Vector3<f64>], t: f64) -> Result<(), Divergence> {
    if inputs.iter().all(|v| v.iter().all(|x| x.is_finite())) {
        Ok(())
    } else {
        Err(Divergence::new(t, "an input is not a finite number"))
    }
}

/// The FTC unit: auxiliary system, reconfigurable (or baseline) controller, input
/// filter and reference models. Inputs `x`, `r`; output `u` (direct feedthrough).
#[derive(Debug, Clone)]
pub struct ControllerUnit {
    controller: Controller<Uav>,
    references: Option<Signals3>,
    step: f64,
    /// Time of the last communication point.
    pub time: f64,
    /// Integrated controller state.
    pub state: ControllerState,
    /// Measured plant state `[V, gamma, chi]`.
    pub x: Vector3<f64>,
    /// Reference inputs `[r_V, r_gamma, r_chi]` (ignored when built-in references are set).
    pub r: Vector3<f64>,
}

impl ControllerUnit {
    /// `model` holds the plant constants the controller inverts; `references` are
    /// built-in reference signals evaluated at every stage (else `r` is held).
    pub fn new(model: UavParams, kind: ControllerKind, gains: &Gains, x0: Vector3<f64>, step: f64, references: Option<Signals3>) -> Self {
        let uav = Uav::new(model);
        let controller = Controller::new(uav, kind, gains);
        let state = controller.initial_state(&x0, &uav.trim(&x0), gains);
        let r = references.as_ref().map_or(Vector3::new(x0[0], 0.0, 0.0), |s| eval3(s, 0.0));
        Self { controller, references, step, time: 0.0, state, x: x0, r }
    }

    pub fn controller(&self) -> &Controller<Uav> {
        &self.controller
    }

    /// The reference acting at time `t`.
    pub fn reference(&self, t: f64) -> Vector3<f64> {
        match &self.references {
            Some(s) => eval3(s, t),
            None => self.r,
        }
    }

    /// The control `u(t)` for the current inputs and state (eq. 21).
    pub fn output(&self) -> Result<Vector3<f64>, Divergence> {
        check_inputs(&[&self.x, &self.r], self.time)?;
        self.controller
            .control(&self.x, &self.state, &self.reference(self.time))
            .map_err(|r| Divergence::new(self.time, r))
    }

    /// The estimate of the plant state (x^, or x for the baseline).
    pub fn estimate(&self) -> Vector3<f64> {
        self.controller.estimate(&self.x, &self.state)
    }

    /// Integrates over `[time, time + h]` with the measurement and the output held.
    pub fn do_step(&mut self, h: f64) -> Result<(), Divergence> {
        let u = self.output()?;
        let (n, hs) = rk4::substeps(h, self.step);
        let t0 = self.time;
        for i in 0..n {
            let t = t0 + i as f64 * hs;
            let y = self.state.to_vector();
            let next = rk4::step(
                |t, y| {
                    let s = ControllerState::from_vector(y);
                    Ok::<_, Divergence>(self.controller.rates(&self.x, &u, &s, &self.reference(t)).to_vector())
                },
                t,
                &y,
                hs,
            )?;
            if !next.iter().all(|v| v.is_finite()) {
                return Err(Divergence::new(t + hs, "controller state is not finite"));
            }
            let mut state = ControllerState::from_vector(&next);
            self.controller.project(&mut state);
            self.state = state;
            self.time = t0 + (i + 1) as f64 * hs;
        }
        self.time = t0 + h;
        Ok(())
    }
}

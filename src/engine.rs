//! The closed-loop engine: both semantics of SPEC section 7.
//!
//! - **continuous**: plant and controller as one ODE (17 states), classic RK4 with a
//!   fixed `step`, the control law evaluated at every stage;
//! - **sampled**: the two units of [`crate::cosim`] under a Gauss-Seidel master with
//!   communication step `comm_step`, exactly as an FMI master runs the two FMUs.

use std::ops::{Add, Mul};

use nalgebra::Vector3;

use crate::controller::{Controller, ControllerState};
use crate::cosim::{ControllerUnit, PlantProfiles, PlantUnit, SignalSet};
use crate::error::Divergence;
use crate::metrics::MetricsAccumulator;
use crate::noise::MeasurementNoise;
use crate::plant::NonAffinePlant;
use crate::reference::ReferenceModel;
use crate::result::{Sample, SimResult, Status, Trajectories};
use crate::rk4;
use crate::scenario::{Mode, Scenario};
use crate::uav::Uav;

/// Runs a validated scenario to its end or to divergence.
pub fn simulate(scenario: &Scenario) -> SimResult {
    let (steps, every) = scenario.grid();
    let mut run = Recorder::new(steps / every + 2);
    let outcome = match scenario.mode {
        Mode::Continuous => continuous(scenario, steps, every, &mut run),
        Mode::Sampled => sampled(scenario, steps, every, &mut run),
    };
    run.finish(outcome)
}

/// Collects output samples and metrics.
struct Recorder {
    time: Vec<f64>,
    signals: Trajectories,
    metrics: MetricsAccumulator,
}

impl Recorder {
    fn new(capacity: usize) -> Self {
        Self { time: Vec::with_capacity(capacity), signals: Trajectories::with_capacity(capacity), metrics: MetricsAccumulator::default() }
    }

    fn metrics(&mut self, t: f64, x: &Vector3<f64>, x_m: &Vector3<f64>, sigma: &Vector3<f64>, sigma_hat: &Vector3<f64>) {
        self.metrics.push(t, &(x - x_m), sigma, sigma_hat);
    }

    fn output(&mut self, sample: &Sample) {
        self.time.push(sample.t);
        self.signals.push(&sample.values());
    }

    fn finish(self, outcome: Result<(), Divergence>) -> SimResult {
        let (status, diverged_at, message) = match outcome {
            Ok(()) => (Status::Completed, None, None),
            Err(d) => (Status::Diverged, Some(d.time), Some(d.reason)),
        };
        SimResult { status, diverged_at, message, time: self.time, signals: self.signals, units: Default::default(), metrics: self.metrics.finish() }
    }
}

/// Time of base step `k` of `steps`, the last one ending exactly at `duration`.
fn grid_time(k: usize, steps: usize, base: f64, duration: f64) -> f64 {
    if k == steps { duration } else { k as f64 * base }
}

/// The continuous closed loop: plant state and controller state as one ODE.
#[derive(Debug, Clone, Copy)]
struct ClosedLoop {
    x: Vector3<f64>,
    c: ControllerState,
}

impl Add for ClosedLoop {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self { x: self.x + o.x, c: self.c + o.c }
    }
}

impl Mul<f64> for ClosedLoop {
    type Output = Self;
    #[inline]
    fn mul(self, k: f64) -> Self {
        Self { x: self.x * k, c: self.c * k }
    }
}

/// The paper's setting: one ODE, the law at every RK4 stage.
fn continuous(s: &Scenario, steps: usize, every: usize, run: &mut Recorder) -> Result<(), Divergence> {
    // The controller's model and the plant share the scenario's constants (and one
    // cache of the state terms of eq. 26).
    let controller = Controller::new(Uav::new(s.plant), s.controller, &s.gains);
    let uav = controller.plant();
    let references = SignalSet::new(s.reference.to_array());
    let faults = SignalSet::new(s.faults.to_array());
    let disturbance = SignalSet::new(s.disturbance.to_array());
    let noise = MeasurementNoise::new(s.noise);
    let x0 = Vector3::new(s.initial.v, s.initial.gamma, s.initial.chi);
    let mut y = ClosedLoop { x: x0, c: controller.initial_state(&x0, &uav.trim(&x0), &s.gains) };

    // One stage of the closed loop: the state derivative, the control and the reference at (t, y).
    let stage = |t: f64, y: &ClosedLoop| -> Result<(ClosedLoop, Vector3<f64>, Vector3<f64>), &'static str> {
        let r = references.at(t);
        let x_meas = noise.measure(t, &y.x);
        let u = controller.control(&x_meas, &y.c, &r)?;
        let x = uav.rates(&y.x, &u, &faults.at(t), &disturbance.at(t))?;
        Ok((ClosedLoop { x, c: controller.rates(&x_meas, &u, &y.c, &r) }, u, r))
    };
    let rhs = |t: f64, y: &ClosedLoop| stage(t, y).map(|(dy, ..)| dy);

    for k in 0..=steps {
        let t = grid_time(k, steps, s.step, s.duration);
        let sigma = faults.at(t);
        let x_m = ReferenceModel::output(&y.c.reference);
        run.metrics(t, &y.x, &x_m, &sigma, &y.c.sigma_hat);
        // The first RK4 stage is the law at the sample: its control is the output.
        let (k1, u, r) = stage(t, &y).map_err(|e| Divergence::new(t, e))?;
        run.metrics.push_limits(t, uav.at_limit(&u));
        if k % every == 0 || k == steps {
            let x_meas = noise.measure(t, &y.x);
            let x_hat = controller.estimate(&x_meas, &y.c);
            run.output(&Sample { t, x: y.x, x_m, r, u, sigma, sigma_hat: y.c.sigma_hat, x_hat, m: y.c.m, x_meas });
        }
        if k == steps {
            break;
        }
        let h = grid_time(k + 1, steps, s.step, s.duration) - t;
        let mut next = rk4::step_from(rhs, t, &y, &k1, h).map_err(|e| Divergence::new(t, e))?;
        if !(next.x.iter().all(|v| v.is_finite()) && next.c.is_finite()) {
            return Err(Divergence::new(t + h, "closed-loop state is not finite"));
        }
        if let Some(reason) = uav.singular_state(&next.x) {
            return Err(Divergence::new(t + h, reason));
        }
        controller.project(&mut next.c);
        y = next;
    }
    Ok(())
}

/// The two units of [`crate::cosim`] for a scenario, as the sampled mode wires them:
/// the scenario's faults and disturbance are the plant's built-in profiles, its
/// references the controller's.
pub fn units(s: &Scenario) -> (PlantUnit, ControllerUnit) {
    let x0 = Vector3::new(s.initial.v, s.initial.gamma, s.initial.chi);
    let profiles = PlantProfiles { faults: s.faults.to_array(), disturbance: s.disturbance.to_array() };
    let plant = PlantUnit::new(s.plant, x0, s.step, Some(profiles));
    let controller = ControllerUnit::new(s.plant, s.controller, &s.gains, x0, s.step, Some(s.reference.to_array()));
    (plant, controller)
}

/// Gauss-Seidel co-simulation: at each communication point the controller reads the
/// plant output, the plant reads the control, then both step with inputs held.
fn sampled(s: &Scenario, steps: usize, every: usize, run: &mut Recorder) -> Result<(), Divergence> {
    let (mut plant, mut ctrl) = units(s);
    let noise = MeasurementNoise::new(s.noise);
    for k in 0..=steps {
        let t = grid_time(k, steps, s.comm_step, s.duration);
        ctrl.x = noise.measure(t, &plant.x);
        let u = ctrl.output()?;
        plant.u = u;
        let sigma = plant.true_sigma(t);
        let x_m = ReferenceModel::output(&ctrl.state.reference);
        run.metrics(t, &plant.x, &x_m, &sigma, &ctrl.state.sigma_hat);
        run.metrics.push_limits(t, plant.uav().at_limit(&u));
        if k % every == 0 || k == steps {
            let cs = &ctrl.state;
            run.output(&Sample { t, x: plant.x, x_m, r: ctrl.reference(t), u, sigma, sigma_hat: cs.sigma_hat, x_hat: ctrl.estimate(), m: cs.m, x_meas: ctrl.x });
        }
        if k == steps {
            break;
        }
        let h = grid_time(k + 1, steps, s.comm_step, s.duration) - t;
        ctrl.do_step_applying(u, h)?;
        plant.do_step(h)?;
    }
    Ok(())
}

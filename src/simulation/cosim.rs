//! The two co-simulation units of the sampled semantics (`docs/model.md` section 7) with an
//! FMI-like life cycle (set inputs, read outputs, `do_step` over a communication
//! interval with the inputs held). `ftc-fmu` wraps exactly these; [`crate::engine`]
//! connects them with a Gauss-Seidel master.

use std::cell::Cell;

use nalgebra::{SMatrix, SVector, Vector3};
use num_dual::DualSVec64;

use crate::controller::{Controller, ControllerKind, ControllerState, CONTROLLER_STATES};
use crate::error::Divergence;
use crate::faults::Stuck;
use crate::fdi::FaultDetector;
use crate::gains::Gains;
use crate::plant::{lift, Plant};
use crate::rk4;
use crate::signal::{Cursor, Signal};
use crate::uav::{Uav, UavParams};

/// Three signals, one per channel.
pub type Signals3 = [Signal; 3];

/// Three signals evaluated together. The last evaluation is remembered: RK4 asks
/// for every stage time twice (the two midpoint stages; the last stage of a step
/// and the first of the next), so this halves the work on exogenous signals.
#[derive(Debug, Clone)]
pub struct SignalSet {
    signals: [Cursor; 3],
    last: Cell<(f64, Vector3<f64>)>,
}

impl SignalSet {
    /// The three signals, none evaluated yet.
    pub fn new(signals: Signals3) -> Self {
        Self { signals: signals.map(Cursor::new), last: Cell::new((f64::NAN, Vector3::zeros())) }
    }

    /// The three values at time `t`.
    #[inline]
    pub fn at(&self, t: f64) -> Vector3<f64> {
        let (last_t, last_v) = self.last.get();
        if last_t == t {
            return last_v;
        }
        let v = Vector3::new(self.signals[0].at(t), self.signals[1].at(t), self.signals[2].at(t));
        self.last.set((t, v));
        v
    }

    /// The first breakpoint of any of the three signals strictly after `t`
    /// ([`crate::signal::Signal::next_breakpoint`]).
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        self.signals.iter().filter_map(|s| s.signal().next_breakpoint(t)).reduce(f64::min)
    }
}

/// Built-in exogenous profiles of the plant: the true LOE factors multiply the
/// `sigma` inputs (eq. 2), the disturbance adds to the `w` inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantProfiles {
    /// The true LOE factors `sigma(t)` per actuator (eq. 2).
    pub faults: Signals3,
    /// The disturbance `d(t)` per state (eq. 1, eq. 26's `w`).
    pub disturbance: Signals3,
}

/// A plant (the 3-DOF UAV of eq. 26 by default) as a unit: inputs `u`, `sigma`, `w` and the actuator bias `b`,
/// output `x`. The actuators deliver `stuck(u) + b` (a channel locked in place keeps the
/// command it had at the first communication point at or after its stuck time,
/// [`crate::faults`]), and the plant applies `sigma` to what is delivered (eq. 2).
#[derive(Debug, Clone)]
pub struct PlantUnit<P = Uav> {
    plant: P,
    /// Built-in `(faults, disturbance)` profiles.
    profiles: Option<(SignalSet, SignalSet)>,
    step: f64,
    /// Time of the last communication point.
    pub time: f64,
    /// Plant state (the UAV's `[V, gamma, chi]`).
    pub x: Vector3<f64>,
    /// Commanded input (the UAV's `[T, n, mu]`).
    pub u: Vector3<f64>,
    /// LOE factor inputs (multiplied by the built-in fault profile, if any).
    pub sigma: Vector3<f64>,
    /// Disturbance inputs (added to the built-in disturbance profile, if any).
    pub w: Vector3<f64>,
    /// Additive actuator bias inputs `[b_T, b_n, b_mu]`, added to the delivered command.
    pub bias: Vector3<f64>,
    /// Lock-in-place of the actuators (none by default).
    pub stuck: Stuck,
}

impl PlantUnit {
    /// The UAV of `params` as a unit.
    pub fn new(params: UavParams, x0: Vector3<f64>, step: f64, profiles: Option<PlantProfiles>) -> Self {
        Self::of(Uav::new(params), x0, step, profiles)
    }
}

impl<P: Plant> PlantUnit<P> {
    /// `plant` as a unit, starting at `x0` with the command trimmed there.
    pub fn of(plant: P, x0: Vector3<f64>, step: f64, profiles: Option<PlantProfiles>) -> Self {
        let profiles = profiles.map(|p| (SignalSet::new(p.faults), SignalSet::new(p.disturbance)));
        Self {
            u: plant.trim(&x0),
            plant,
            profiles,
            step,
            time: 0.0,
            x: x0,
            sigma: Vector3::repeat(1.0),
            w: Vector3::zeros(),
            bias: Vector3::zeros(),
            stuck: Stuck::default(),
        }
    }

    /// The unit with the actuators locked in place as `stuck` says.
    pub fn with_stuck(self, stuck: Stuck) -> Self {
        Self { stuck, ..self }
    }

    /// What the actuators deliver for the held command: `stuck(u) + b`.
    pub fn delivered(&self) -> Vector3<f64> {
        self.stuck.apply(&self.u) + self.bias
    }

    /// The plant the unit integrates.
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// The LOE factors acting at time `t`: inputs times the built-in profile.
    pub fn true_sigma(&self, t: f64) -> Vector3<f64> {
        match &self.profiles {
            Some((faults, _)) => self.sigma.component_mul(&faults.at(t)),
            None => self.sigma,
        }
    }

    /// The disturbance acting at time `t`: inputs plus the built-in profile.
    pub fn disturbance(&self, t: f64) -> Vector3<f64> {
        match &self.profiles {
            Some((_, disturbance)) => self.w + disturbance.at(t),
            None => self.w,
        }
    }

    /// The first breakpoint of the built-in profiles strictly after `t` (a time
    /// event for Model Exchange), if there are profiles and they have one.
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        let (faults, disturbance) = self.profiles.as_ref()?;
        [faults.next_breakpoint(t), disturbance.next_breakpoint(t)].into_iter().flatten().reduce(f64::min)
    }

    /// `x' = f(x, sigma(t) sat(u_d)) + w(t)` with the input `u` held, `u_d` what the
    /// actuators deliver for it ([`Self::delivered`]).
    pub fn rates(&self, t: f64, x: &Vector3<f64>) -> Result<Vector3<f64>, &'static str> {
        self.plant.rates(x, &self.delivered(), &self.true_sigma(t), &self.disturbance(t))
    }

    /// The exact Jacobian of the unit's derivatives `x' = f(x, sigma(t) sat(u_d)) + w(t)` at
    /// `t` and its current inputs, with respect to `[x, u, sigma, w, b]` (columns in this
    /// order; its output is its state `x`): forward-mode dual numbers over [`Plant::rates`], the
    /// code the unit integrates. A saturated command (with `saturate`) has the one-sided
    /// derivative of the branch taken ([`crate::plant::limit`]): zero; so has a command
    /// locked in place.
    pub fn jacobian(&self, t: f64) -> Result<SMatrix<f64, 3, PLANT_KNOWNS>, &'static str> {
        let knowns = SVector::<f64, PLANT_KNOWNS>::from_iterator(
            self.x.iter().chain(&self.u).chain(&self.sigma).chain(&self.w).chain(&self.bias).copied(),
        );
        let (faults, disturbance) = match &self.profiles {
            Some((faults, disturbance)) => (faults.at(t), disturbance.at(t)),
            None => (Vector3::repeat(1.0), Vector3::zeros()),
        };
        let rates = |v: SVector<DualSVec64<PLANT_KNOWNS>, PLANT_KNOWNS>| {
            let part = |i: usize| -> Vector3<_> { v.fixed_rows::<3>(i).into() };
            let sigma = part(6).component_mul(&lift(&faults));
            let delivered = self.stuck.apply(&part(3)) + part(12);
            self.plant.rates(&part(0), &delivered, &sigma, &(part(9) + lift(&disturbance)))
        };
        num_dual::jacobian(rates, &knowns).map(|(_, jac)| jac)
    }

    /// Integrates over `[time, time + h]` with RK4 sub-steps of at most `step` that end
    /// exactly on every breakpoint of the built-in profiles ([`rk4::for_each_substep`]);
    /// returns the number of sub-steps. First the actuators whose stuck time has come
    /// freeze at the held command. On divergence the state and time stay at the last good
    /// sub-step.
    pub fn do_step(&mut self, h: f64) -> Result<usize, Divergence> {
        check_inputs(&[&self.u, &self.sigma, &self.w, &self.bias], self.time)?;
        self.stuck.observe(self.time, &self.u);
        let t0 = self.time;
        let max_step = self.step;
        let n = rk4::for_each_substep(self, t0, h, max_step, Self::next_breakpoint, |unit, t, t_first, hs, t_end| {
            let k1 = unit.rates(t_first, &unit.x).map_err(|r| Divergence::new(t, r))?;
            let next =
                rk4::step_from(|t, x| unit.rates(t, x), t, &unit.x, &k1, hs).map_err(|r| Divergence::new(t, r))?;
            if let Some(reason) = unit.plant.singular_state(&next) {
                return Err(Divergence::new(t_end, reason));
            }
            unit.x = next;
            unit.time = t_end;
            Ok(())
        })?;
        self.time = t0 + h;
        Ok(n)
    }
}

fn check_inputs(inputs: &[&Vector3<f64>], t: f64) -> Result<(), Divergence> {
    if inputs.iter().all(|v| v.iter().all(|x| x.is_finite())) {
        Ok(())
    } else {
        Err(Divergence::new(t, "an input is not a finite number"))
    }
}

/// The plant unit's knowns: its state and its inputs `u`, `sigma`, `w`, `b`.
pub const PLANT_KNOWNS: usize = 15;

/// The controller unit's knowns: its states and its inputs `x`, `r`.
pub const CONTROLLER_KNOWNS: usize = CONTROLLER_STATES + 6;

/// The controller unit's unknowns with a Jacobian: the control `u`, the state derivatives, then
/// the governed commands `r_gov`.
pub const CONTROLLER_UNKNOWNS: usize = 3 + CONTROLLER_STATES + 3;

/// The FTC unit: auxiliary system, reconfigurable (or baseline) controller, input
/// filter and reference models. Inputs `x`, `r`; output `u` (direct feedthrough).
#[derive(Debug, Clone)]
pub struct ControllerUnit<P = Uav> {
    controller: Controller<P>,
    references: Option<SignalSet>,
    step: f64,
    /// Time of the last communication point.
    pub time: f64,
    /// Integrated controller state.
    pub state: ControllerState,
    /// Measured plant state (the UAV's `[V, gamma, chi]`).
    pub x: Vector3<f64>,
    /// Reference inputs (the UAV's `[r_V, r_gamma, r_chi]`; ignored when built-in references are set).
    pub r: Vector3<f64>,
    /// With measurement prediction: the measurement the last step held and where the
    /// model extrapolated it to by the step's end. A master that reads the output before it
    /// sets the new measurement (Jacobi) gets the law at the extrapolated one.
    pub extrapolated: Option<(Vector3<f64>, Vector3<f64>)>,
    /// The fault flags, updated at every communication point from sigma^.
    pub detector: FaultDetector,
}

impl ControllerUnit {
    /// The controller of the UAV of `model` (the constants it inverts); `references` are
    /// built-in reference signals evaluated at every stage (else `r` is held).
    pub fn new(
        model: UavParams,
        kind: ControllerKind,
        gains: &Gains,
        x0: Vector3<f64>,
        step: f64,
        references: Option<Signals3>,
    ) -> Self {
        Self::of(Uav::new(model), kind, gains, x0, step, references)
    }
}

impl<P: Plant> ControllerUnit<P> {
    /// The controller of `model` (the plant it inverts), see [`ControllerUnit::new`].
    pub fn of(
        model: P,
        kind: ControllerKind,
        gains: &Gains,
        x0: Vector3<f64>,
        step: f64,
        references: Option<Signals3>,
    ) -> Self {
        let controller = Controller::new(model, kind, gains);
        let state = controller.initial_state(&x0, &controller.plant().trim(&x0), gains);
        let references = references.map(SignalSet::new);
        let r = references.as_ref().map_or(Vector3::new(x0[0], 0.0, 0.0), |s| s.at(0.0));
        let detector = FaultDetector::new(gains.fdi);
        Self { controller, references, step, time: 0.0, state, x: x0, r, extrapolated: None, detector }
    }

    /// The reconfigurable controller (or the baseline) the unit runs.
    pub fn controller(&self) -> &Controller<P> {
        &self.controller
    }

    /// The reference acting at time `t`.
    pub fn reference(&self, t: f64) -> Vector3<f64> {
        match &self.references {
            Some(s) => s.at(t),
            None => self.r,
        }
    }

    /// The commands the reference models follow at `t` ([`Controller::governed`]).
    pub fn governed(&self, t: f64) -> Vector3<f64> {
        self.controller.governed(&self.x, &self.state, &self.reference(t))
    }

    /// The first breakpoint of the built-in references strictly after `t` (a time
    /// event for Model Exchange), if there are built-in references and they have one.
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        self.references.as_ref()?.next_breakpoint(t)
    }

    /// The control `u(t)` for the current inputs and state (eq. 21).
    /// With measurement prediction, a measurement still equal to the one the last step
    /// held counts as not yet updated and the law takes its extrapolation instead.
    pub fn output(&self) -> Result<Vector3<f64>, Divergence> {
        check_inputs(&[&self.x, &self.r], self.time)?;
        let x = match self.extrapolated {
            Some((held, extrapolated)) if held == self.x => extrapolated,
            _ => self.x,
        };
        self.controller.control(&x, &self.state, &self.reference(self.time)).map_err(|r| Divergence::new(self.time, r))
    }

    /// The exact Jacobian of the control `u` (eq. 21, rows 0-2), of the state derivatives
    /// (rows 3-16, Model Exchange's: the law's `u` applied) and of the governed commands
    /// (rows 17-19, [`Controller::governed_over`]: the mission's passed through) at the unit's time, states and
    /// inputs, with respect to `[state, x, r]` (columns in this order; with built-in references
    /// the `r` columns are zero): forward-mode dual numbers over [`Controller::control`] and
    /// [`Controller::rates`], the code the unit runs, with `Fd` and `g1` by a nested
    /// differentiation of the plant model. The law is taken at the measurement itself, not at
    /// an extrapolation of the last step's ([`Self::output`] with measurement prediction: a
    /// measurement that moves is no longer the held one). The non-smooth points (the
    /// projection of eq. 9, the bound on `m`, command limits) take the one-sided derivative of
    /// the branch taken; the sliding term at `x~ = 0` its limit `-P m / delta0`.
    pub fn jacobian(&self) -> Result<SMatrix<f64, CONTROLLER_UNKNOWNS, CONTROLLER_KNOWNS>, &'static str> {
        type D = DualSVec64<CONTROLLER_KNOWNS>;
        let state = self.state.to_vector();
        let knowns = SVector::<f64, CONTROLLER_KNOWNS>::from_iterator(
            state.iter().chain(self.x.iter()).chain(self.r.iter()).copied(),
        );
        let built_in = self.references.as_ref().map(|s| s.at(self.time));
        let unknowns = |v: SVector<D, CONTROLLER_KNOWNS>| {
            let s = ControllerState::from_vector_over(&v.fixed_rows::<CONTROLLER_STATES>(0).into());
            let x: Vector3<D> = v.fixed_rows::<3>(CONTROLLER_STATES).into();
            let r = built_in.map_or_else(|| v.fixed_rows::<3>(CONTROLLER_STATES + 3).into(), |r| lift(&r));
            let u = self.controller.control(&x, &s, &r)?;
            let rates = self.controller.rates(&x, &u, &s, &r).to_vector_over();
            let governed = self.controller.governed_over(&x, &s, &r);
            Ok::<_, &'static str>(SVector::<D, CONTROLLER_UNKNOWNS>::from_iterator(
                u.iter().chain(rates.iter()).chain(governed.iter()).copied(),
            ))
        };
        num_dual::jacobian(unknowns, &knowns).map(|(_, jac)| jac)
    }

    /// The estimate of the plant state (x^, or x for the baseline).
    pub fn estimate(&self) -> Vector3<f64> {
        self.controller.estimate(&self.x, &self.state)
    }

    /// Integrates over `[time, time + h]` with the measurement and the output held, in RK4
    /// sub-steps of at most `step` that end exactly on every breakpoint of the built-in references.
    pub fn do_step(&mut self, h: f64) -> Result<(), Divergence> {
        let u = self.output()?;
        self.do_step_applying(u, h)
    }

    /// Like [`Self::do_step`], with `u` as the control held over the step: the one
    /// the plant receives, when a master handed it out before the last measurement
    /// arrived (a Jacobi-type master reads outputs before it sets the new inputs).
    pub fn do_step_applying(&mut self, u: Vector3<f64>, h: f64) -> Result<(), Divergence> {
        let t0 = self.time;
        let drift = self.controller.measurement_rate(&self.x, &u, &self.state);
        let max_step = self.step;
        rk4::for_each_substep(self, t0, h, max_step, Self::next_breakpoint, |unit, t, t_first, hs, t_end| {
            // x~ = x^ - (x_k + drift (t - t0)) with f at the held x_k: shifting x^ instead of
            // the measurement keeps the plant terms of x_k (cached) over the whole step.
            let rates = |t: f64, s: &ControllerState| {
                let shifted = ControllerState { x_hat: s.x_hat - drift * (t - t0), ..*s };
                Ok::<_, Divergence>(unit.controller.rates(&unit.x, &u, &shifted, &unit.reference(t)))
            };
            let k1 = rates(t_first, &unit.state)?;
            let mut state = rk4::step_from(rates, t, &unit.state, &k1, hs)?;
            if !state.is_finite() {
                return Err(Divergence::new(t_end, "controller state is not finite"));
            }
            unit.controller.project(&mut state);
            unit.state = state;
            unit.time = t_end;
            Ok(())
        })?;
        self.time = t0 + h;
        self.extrapolated = (drift != Vector3::zeros()).then(|| (self.x, self.x + drift * h));
        self.detector.update(self.time, &self.state.sigma_hat.into());
        Ok(())
    }
}

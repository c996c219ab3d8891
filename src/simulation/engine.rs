//! The closed-loop engine: both semantics of `docs/model.md` section 7.
//!
//! - **continuous**: plant and controller as one ODE (17 states), the control law
//!   evaluated at every stage; classic RK4 with a fixed `step`, or dopri5
//!   ([`crate::dopri5`]), a Rosenbrock method ([`crate::rosenbrock`]) or the exponential
//!   method of [`crate::exponential`] under the error
//!   control of [`crate::adaptive`], stopping at the signals' breakpoints;
//! - **sampled**: the two units of [`crate::cosim`] under a Gauss-Seidel master with
//!   communication step `comm_step`, exactly as an FMI master runs the two FMUs.

use std::cell::Cell;
use std::ops::{Add, Mul};

use nalgebra::{SMatrix, SVector, Vector3};
use num_dual::DualSVec64;

use crate::adaptive::{Components, Dense, Integrator, Method, Rhs, SolverStats, Tolerances};
use crate::channels::with_channels;
use crate::controller::{Controller, ControllerState, CONTROLLER_STATES};
use crate::cosim::{ControllerUnit, PlantProfiles, PlantUnit, SignalSet};
use crate::dop853::Dop853;
use crate::dopri5::Dopri5;
use crate::error::Divergence;
use crate::exponential::{HochOst4, Linear, LinearPart, ModalState};
use crate::faults::{Actuators, SensorBias};
use crate::fdi::FaultDetector;
use crate::metrics::MetricsAccumulator;
use crate::mission::MissionReference;
use crate::noise::MeasurementNoise;
use crate::plant::{lift, LoopScalar, Plant};
use crate::plants::Flight;
use crate::reference::ReferenceModel;
use crate::result::{Cancelled, Recording, RunSummary, Sample, SampleSink, SimResult, Status};
use crate::rk4;
use crate::rosenbrock::{self, Rosenbrock, StateVector};
use crate::scenario::{Mode, Scenario, Solver, MAX_STEPS};
use crate::uav::Uav;

/// Runs a validated scenario to its end or to divergence, keeping every sample.
pub fn simulate(scenario: &Scenario) -> SimResult {
    scenario.plant.fly(Simulate(scenario))
}

/// [`simulate`] with `plant` in place of the scenario's (any plant of the class: the
/// scenario's sections name its channels by position).
pub fn simulate_plant<P: Plant>(plant: P, scenario: &Scenario) -> SimResult {
    let mut recording = Recording::with_capacity(scenario.sample_capacity());
    let channels = plant.channels();
    let summary = run_plant(plant, scenario, &mut recording).expect("a recording takes every sample");
    summary.with_samples(recording, channels)
}

/// Runs a validated scenario, handing each output sample to `sink` as it is computed;
/// stops early with [`Cancelled`] when the sink refuses one.
pub fn run(scenario: &Scenario, sink: &mut dyn SampleSink) -> Result<RunSummary, Cancelled> {
    scenario.plant.fly(Run(scenario, sink))
}

/// [`simulate`] with the scenario's plant.
struct Simulate<'a>(&'a Scenario);

impl Flight for Simulate<'_> {
    type Output = SimResult;
    fn fly<P: Plant>(self, plant: P) -> SimResult {
        simulate_plant(plant, self.0)
    }
}

/// [`run`] with the scenario's plant.
struct Run<'a, 'b>(&'a Scenario, &'b mut dyn SampleSink);

impl Flight for Run<'_, '_> {
    type Output = Result<RunSummary, Cancelled>;
    fn fly<P: Plant>(self, plant: P) -> Self::Output {
        run_plant(plant, self.0, self.1)
    }
}

/// [`run`] with `plant` in place of the scenario's (see [`simulate_plant`]), its channels'
/// names in force ([`crate::channels::with_channels`]: the metrics name the actuators).
pub fn run_plant<P: Plant>(plant: P, scenario: &Scenario, sink: &mut dyn SampleSink) -> Result<RunSummary, Cancelled> {
    with_channels(plant.channels(), || fly(plant, scenario, sink))
}

fn fly<P: Plant>(plant: P, scenario: &Scenario, sink: &mut dyn SampleSink) -> Result<RunSummary, Cancelled> {
    let mut run = Recorder::new(sink, scenario);
    let outcome = match (scenario.mode, scenario.solver) {
        (Mode::Continuous, Solver::Rk4) => continuous_rk4(plant, scenario, &mut run),
        (Mode::Continuous, Solver::Dopri5) => continuous_adaptive(plant, scenario, &mut run, Dopri5),
        (Mode::Continuous, Solver::Dop853) => continuous_adaptive(plant, scenario, &mut run, Dop853),
        (Mode::Continuous, Solver::Ros4) => {
            continuous_adaptive(plant, scenario, &mut run, Rosenbrock::new(rosenbrock::ROS4))
        }
        (Mode::Continuous, Solver::Rodas3) => {
            continuous_adaptive(plant, scenario, &mut run, Rosenbrock::new(rosenbrock::RODAS3))
        }
        (Mode::Continuous, Solver::Hochost4) => continuous_adaptive(plant, scenario, &mut run, HochOst4::default()),
        (Mode::Sampled, _) => sampled(plant, scenario, &mut run),
    };
    run.finish(outcome)
}

/// Why a run stopped before its end.
enum Stop {
    Diverged(Divergence),
    Cancelled,
}

impl From<Divergence> for Stop {
    fn from(d: Divergence) -> Self {
        Self::Diverged(d)
    }
}

/// Hands output samples to the sink and accumulates metrics and step statistics.
struct Recorder<'a> {
    sink: &'a mut dyn SampleSink,
    metrics: MetricsAccumulator,
    stats: SolverStats,
    /// With the governor: the mission's reference response, for metrics `mission_error`.
    mission: Option<MissionReference>,
}

impl<'a> Recorder<'a> {
    fn new(sink: &'a mut dyn SampleSink, s: &Scenario) -> Self {
        let metrics = MetricsAccumulator::new(s.gains.fdi.threshold);
        let mission = s.gains.governor.then(|| MissionReference::new(s));
        Self { sink, metrics, stats: SolverStats::default(), mission }
    }

    /// The metrics at `t`: tracking errors of the true state `x`, the estimates, which
    /// of the commands `u` sit at a limit of `plant`, and the fault flags.
    #[allow(clippy::too_many_arguments)]
    fn metrics(
        &mut self,
        t: f64,
        x: &Vector3<f64>,
        x_m: &Vector3<f64>,
        sigma: &Vector3<f64>,
        sigma_hat: &Vector3<f64>,
        at_limit: [bool; 3],
        fault: [bool; 3],
    ) {
        self.metrics.push(t, &(x - x_m), sigma, sigma_hat);
        self.metrics.push_limits(t, at_limit);
        self.metrics.push_flags(t, sigma, fault);
        if let Some(mission) = &mut self.mission {
            self.metrics.push_mission(t, &(x - mission.at(t)));
        }
    }

    fn output(&mut self, sample: &Sample) -> Result<(), Stop> {
        self.sink.sample(sample.t, &sample.values()).map_err(|Cancelled| Stop::Cancelled)
    }

    /// One fixed step of size `h` that took `evaluations` right-hand sides.
    fn fixed_step(&mut self, h: f64, evaluations: u64) {
        self.stats.record_accepted(h);
        self.stats.rhs_evaluations += evaluations;
    }

    fn finish(self, outcome: Result<(), Stop>) -> Result<RunSummary, Cancelled> {
        let (status, diverged_at, message) = match outcome {
            Ok(()) => (Status::Completed, None, None),
            Err(Stop::Diverged(d)) => (Status::Diverged, Some(d.time), Some(d.reason)),
            Err(Stop::Cancelled) => return Err(Cancelled),
        };
        Ok(RunSummary { status, diverged_at, message, metrics: self.metrics.finish(), solver_stats: self.stats })
    }
}

/// Time of base step `k` of `steps`, the last one ending exactly at `duration`.
pub(crate) fn grid_time(k: usize, steps: usize, base: f64, duration: f64) -> f64 {
    if k == steps {
        duration
    } else {
        k as f64 * base
    }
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

/// Plant and controller states of the continuous loop.
const CLOSED_LOOP_STATES: usize = 3 + CONTROLLER_STATES;

impl Components for ClosedLoop {
    type Array = [f64; CLOSED_LOOP_STATES];
    #[inline]
    fn components(&self) -> Self::Array {
        let mut out = [0.0; CLOSED_LOOP_STATES];
        out[..3].copy_from_slice(self.x.as_slice());
        out[3..].copy_from_slice(self.c.to_vector().as_slice());
        out
    }
}

impl StateVector<CLOSED_LOOP_STATES> for ClosedLoop {
    #[inline]
    fn to_vector(&self) -> SVector<f64, CLOSED_LOOP_STATES> {
        SVector::from(self.components())
    }
    #[inline]
    fn from_vector(v: &SVector<f64, CLOSED_LOOP_STATES>) -> Self {
        Self {
            x: v.fixed_rows::<3>(0).into(),
            c: ControllerState::from_vector(&v.fixed_rows::<CONTROLLER_STATES>(3).into()),
        }
    }
}

/// The paper's setting (`docs/model.md` section 7): plant, controller and the exogenous signals
/// as one ODE, the control law evaluated at every stage on the measured state (the
/// true state plus the scenario's held noise samples).
struct Continuous<P> {
    controller: Controller<P>,
    references: SignalSet,
    faults: SignalSet,
    disturbance: SignalSet,
    noise: MeasurementNoise,
    sensor_bias: SensorBias,
    actuators: Actuators,
    /// The fault flags, updated at every step end and output sample (in time order).
    detector: Cell<FaultDetector>,
}

impl<P: Plant> Continuous<P> {
    /// The loop of `s` with `plant` and its initial state (`u_n(0)` at trim).
    fn new(plant: P, s: &Scenario) -> (Self, ClosedLoop) {
        // The controller's model and the plant share the scenario's constants (and, for the
        // UAV, one cache of the state terms of eq. 26).
        let controller = Controller::new(plant, s.controller, &s.gains);
        let x0 = Vector3::from(s.initial);
        let c0 = controller.initial_state(&x0, &controller.plant().trim(&x0), &s.gains);
        let references = SignalSet::new(s.reference.to_array());
        let faults = SignalSet::new(s.faults.to_array());
        let disturbance = SignalSet::new(s.disturbance.to_array());
        let noise = MeasurementNoise::new(s.noise);
        let sensor_bias = SensorBias::new(&s.sensor_faults);
        let actuators = Actuators::new(&s.actuator_faults);
        let detector = Cell::new(FaultDetector::new(s.gains.fdi));
        let lp = Self { controller, references, faults, disturbance, noise, sensor_bias, actuators, detector };
        (lp, ClosedLoop { x: x0, c: c0 })
    }

    /// What the controller measures of the true state `x` at `t`: with noise and sensor biases.
    #[inline]
    fn measured<D: LoopScalar>(&self, t: f64, x: &Vector3<D>) -> Vector3<D> {
        self.noise.measure(t, x) + lift(&self.sensor_bias.at(t))
    }

    /// One stage: the state derivatives `(x', c')`, the control and the reference at
    /// `(t, x, c)`, over `f64` or dual numbers ([`Self::jacobian`]).
    #[inline]
    #[allow(clippy::type_complexity)]
    fn stage_over<D: LoopScalar>(
        &self,
        t: f64,
        x: &Vector3<D>,
        c: &ControllerState<D>,
    ) -> Result<(Vector3<D>, ControllerState<D>, Vector3<D>, Vector3<f64>), &'static str> {
        let r = self.references.at(t);
        let x_meas = self.measured(t, x);
        let (u, dc) = self.controller.control_and_rates(&x_meas, c, &lift(&r))?;
        let delivered = self.actuators.deliver(t, &u);
        let sigma = lift(&self.faults.at(t));
        let dx = self.controller.plant().rates(x, &delivered, &sigma, &lift(&self.disturbance.at(t)))?;
        Ok((dx, dc, u, r))
    }

    /// One stage: the state derivative, the control and the reference at `(t, y)`.
    #[inline(always)]
    fn stage(&self, t: f64, y: &ClosedLoop) -> Result<(ClosedLoop, Vector3<f64>, Vector3<f64>), &'static str> {
        let (x, c, u, r) = self.stage_over(t, &y.x, &y.c)?;
        Ok((ClosedLoop { x, c }, u, r))
    }

    /// The exact Jacobian `df/dy` of the closed loop at `(t, y)`: forward-mode dual numbers
    /// over [`Self::stage_over`], the code the steppers integrate, so the plant's partials and
    /// the law's (eq. 21, through `Fd` of eq. 17 by a nested differentiation) are chained
    /// through the coupling `u`. Non-smooth points take the one-sided derivative of the
    /// branch taken ([`crate::cosim::ControllerUnit::jacobian`]).
    fn jacobian(
        &self,
        t: f64,
        y: &ClosedLoop,
    ) -> Result<SMatrix<f64, CLOSED_LOOP_STATES, CLOSED_LOOP_STATES>, &'static str> {
        let rhs = |v: SVector<DualSVec64<CLOSED_LOOP_STATES>, CLOSED_LOOP_STATES>| {
            let x: Vector3<_> = v.fixed_rows::<3>(0).into();
            let c = ControllerState::from_vector_over(&v.fixed_rows::<CONTROLLER_STATES>(3).into());
            let (dx, dc, ..) = self.stage_over(t, &x, &c)?;
            Ok::<_, &'static str>(SVector::from_iterator(dx.iter().chain(dc.to_vector_over().iter()).copied()))
        };
        num_dual::jacobian(rhs, &y.to_vector()).map(|(_, jac)| jac)
    }

    /// The control and the reference at `(t, y)`: the law alone, for samples and metrics.
    fn control(&self, t: f64, y: &ClosedLoop) -> Result<(Vector3<f64>, Vector3<f64>), Divergence> {
        let r = self.references.at(t);
        let u = self.controller.control(&self.measured(t, &y.x), &y.c, &r).map_err(|e| Divergence::new(t, e))?;
        Ok((u, r))
    }

    #[inline]
    fn rhs(&self, t: f64, y: &ClosedLoop) -> Result<ClosedLoop, &'static str> {
        self.stage(t, y).map(|(dy, ..)| dy)
    }

    /// The first time strictly after `t` at which an exogenous signal jumps or has a
    /// corner, or a new noise sample is drawn.
    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        [&self.references, &self.faults, &self.disturbance]
            .iter()
            .filter_map(|set| set.next_breakpoint(t))
            .chain(self.noise.next_draw(t))
            .chain(self.sensor_bias.next_breakpoint(t))
            .chain(self.actuators.next_breakpoint(t))
            .reduce(f64::min)
    }

    /// Freezes the stuck actuators whose time has come, updates the fault flags and adds
    /// the metrics at `(t, y)` with the control `u` there.
    fn measure(&self, run: &mut Recorder, t: f64, y: &ClosedLoop, u: &Vector3<f64>) {
        self.actuators.observe(t, u);
        let at_limit = self.controller.plant().at_limit(u);
        let mut detector = self.detector.get();
        let fault = detector.update(t, &y.c.sigma_hat.into());
        self.detector.set(detector);
        let x_m = ReferenceModel::output(&y.c.reference);
        run.metrics(t, &y.x, &x_m, &self.faults.at(t), &y.c.sigma_hat, at_limit, fault);
    }

    /// The output sample at `(t, y)` with the control `u` and reference `r` there (after
    /// [`Self::measure`] at `t`, which updated the flags).
    fn sample(&self, t: f64, y: &ClosedLoop, u: Vector3<f64>, r: Vector3<f64>) -> Sample {
        let x_m = ReferenceModel::output(&y.c.reference);
        let x_meas = self.measured(t, &y.x);
        let x_hat = self.controller.estimate(&x_meas, &y.c);
        let fault = self.detector.get().flags();
        Sample {
            t,
            x: y.x,
            x_m,
            r,
            u,
            sigma: self.faults.at(t),
            sigma_hat: y.c.sigma_hat,
            x_hat,
            m: y.c.m,
            x_meas,
            fault,
            r_gov: self.controller.governed(&x_meas, &y.c, &r),
        }
    }

    /// A state the run may continue from: finite and away from the plant's singularities.
    fn check(&self, t: f64, y: &ClosedLoop) -> Result<(), Divergence> {
        if !(y.x.iter().all(|v| v.is_finite()) && y.c.is_finite()) {
            return Err(Divergence::new(t, "closed-loop state is not finite"));
        }
        match self.controller.plant().singular_state(&y.x) {
            Some(reason) => Err(Divergence::new(t, reason)),
            None => Ok(()),
        }
    }
}

/// Continuous mode with RK4 at the fixed `step`.
fn continuous_rk4<P: Plant>(plant: P, s: &Scenario, run: &mut Recorder) -> Result<(), Stop> {
    let (lp, mut y) = Continuous::new(plant, s);
    let (steps, every) = s.grid();
    let rhs = |t: f64, y: &ClosedLoop| lp.rhs(t, y);
    for k in 0..=steps {
        let t = grid_time(k, steps, s.step, s.duration);
        // The first RK4 stage is the law at the sample: its control is the output.
        let (k1, u, r) = lp.stage(t, &y).map_err(|e| Divergence::new(t, e))?;
        lp.measure(run, t, &y, &u);
        if k % every == 0 || k == steps {
            run.output(&lp.sample(t, &y, u, r))?;
        }
        if k == steps {
            break;
        }
        let h = grid_time(k + 1, steps, s.step, s.duration) - t;
        let mut next = rk4::step_from(rhs, t, &y, &k1, h).map_err(|e| Divergence::new(t, e))?;
        run.fixed_step(h, 4);
        lp.check(t + h, &next)?;
        lp.controller.project(&mut next.c);
        y = next;
    }
    Ok(())
}

impl<P: Plant> Rhs<ClosedLoop> for Continuous<P> {
    #[inline]
    fn rates(&self, t: f64, y: &ClosedLoop) -> Result<ClosedLoop, &'static str> {
        self.rhs(t, y)
    }
}

/// The modal coordinates of the exponential method: the plant's state relative to the
/// auxiliary system's, `x - x^ = -x~`, in place of `x` (the law makes `x^` slow and `x~`
/// relax fast, [`Controller::linear_part`]).
impl ModalState<CLOSED_LOOP_STATES> for ClosedLoop {
    #[inline]
    fn to_modal(&self) -> SVector<f64, CLOSED_LOOP_STATES> {
        Self { x: self.x - self.c.x_hat, c: self.c }.to_vector()
    }
    #[inline]
    fn from_modal(z: &SVector<f64, CLOSED_LOOP_STATES>) -> Self {
        let y = Self::from_vector(z);
        Self { x: y.x + y.c.x_hat, c: y.c }
    }
}

impl<P: Plant> LinearPart<ClosedLoop, CLOSED_LOOP_STATES> for Continuous<P> {
    /// [`Controller::linear_part`] at the measured state, in the modal coordinates.
    fn linear_part(&self, t: f64, y: &ClosedLoop) -> Linear<CLOSED_LOOP_STATES> {
        let (x, c, thrust) = self.controller.linear_part(&self.measured(t, &y.x), &y.c);
        // (x - x^)_V is component 0, sigma^_T component 6 (after x and x^).
        Linear { diag: ClosedLoop { x, c }.to_vector(), block: thrust.map(|m| (0, 6, m)) }
    }
}

/// Continuous mode with an adaptive solver (dopri5, dop853, ros4, rodas3, hochost4): error-controlled steps
/// that end exactly at every breakpoint of the signals, output samples from the dense
/// output, metrics at every step end and every sample.
fn continuous_adaptive<P: Plant, M: Method<ClosedLoop, Continuous<P>>>(
    plant: P,
    s: &Scenario,
    run: &mut Recorder,
    method: M,
) -> Result<(), Stop> {
    let (lp, y0) = Continuous::new(plant, s);
    let tol = Tolerances { rtol: s.rtol, atol: s.atol };
    let mut solver = Integrator::new(method, &lp, 0.0, y0, tol, s.duration, MAX_STEPS)?;
    let outputs = ((s.duration / s.output_interval) - 1e-9).ceil().max(1.0) as usize;
    let output_time = |j: usize| if j == outputs { s.duration } else { j as f64 * s.output_interval };
    let output = |t: f64, y: &ClosedLoop, run: &mut Recorder| -> Result<(), Stop> {
        let (u, r) = lp.control(t, y)?;
        lp.measure(run, t, y, &u);
        run.output(&lp.sample(t, y, u, r))
    };
    let drive = |solver: &mut Integrator<ClosedLoop, M>, run: &mut Recorder| -> Result<(), Stop> {
        output(0.0, &y0, run)?;
        let mut j = 1;
        while solver.time() < s.duration {
            let t = solver.time();
            let stop = lp.next_breakpoint(t).map_or(s.duration, |b| b.min(s.duration));
            let mut step = solver.step(&lp, stop)?;
            let (t1, mut y1) = step.end();
            if j <= outputs && output_time(j) < t1 {
                solver.complete(&lp, &mut step)?;
            }
            lp.check(t1, &y1)?;
            let mut sampled_end = false;
            while j <= outputs && output_time(j) <= t1 {
                let t_out = output_time(j);
                let mut y = step.at(t_out);
                lp.controller.project(&mut y.c);
                output(t_out, &y, run)?;
                sampled_end = t_out == t1;
                j += 1;
            }
            if !sampled_end {
                let (u, _) = lp.control(t1, &y1)?;
                lp.measure(run, t1, &y1, &u);
            }
            let before = y1.c;
            lp.controller.project(&mut y1.c);
            let at_breakpoint = t1 == stop && stop < s.duration;
            if at_breakpoint || y1.c != before {
                // Restart from the projected state, with the signals' values just after a jump.
                let t_eval = if at_breakpoint { t1.next_up() } else { t1 };
                solver.restart(&lp, t1, t_eval, y1)?;
            }
        }
        Ok(())
    };
    let outcome = drive(&mut solver, run);
    run.stats = solver.stats;
    outcome
}

/// The continuous closed loop of `s` (17 states: the plant's, then the
/// controller's in the order of [`ControllerState::to_vector`]), as the adaptive solvers see
/// it: its initial state, and at `(t, y)` its right-hand side and exact Jacobian `df/dy`.
pub struct ClosedLoopSystem<P = Uav>(Continuous<P>);

/// The continuous loop's number of states.
pub const CLOSED_LOOP_DIM: usize = CLOSED_LOOP_STATES;

impl<P: Plant> ClosedLoopSystem<P> {
    /// The loop of `s` flown with `plant`.
    pub fn new(plant: P, s: &Scenario) -> (Self, SVector<f64, CLOSED_LOOP_STATES>) {
        let (lp, y0) = Continuous::new(plant, s);
        (Self(lp), y0.to_vector())
    }

    /// `f(t, y)`.
    pub fn rates(
        &self,
        t: f64,
        y: &SVector<f64, CLOSED_LOOP_STATES>,
    ) -> Result<SVector<f64, CLOSED_LOOP_STATES>, &'static str> {
        self.0.rhs(t, &ClosedLoop::from_vector(y)).map(|dy| dy.to_vector())
    }

    /// `df/dy` at `(t, y)`, exact (`Continuous::jacobian`).
    pub fn jacobian(
        &self,
        t: f64,
        y: &SVector<f64, CLOSED_LOOP_STATES>,
    ) -> Result<SMatrix<f64, CLOSED_LOOP_STATES, CLOSED_LOOP_STATES>, &'static str> {
        self.0.jacobian(t, &ClosedLoop::from_vector(y))
    }
}

/// The two units of [`crate::cosim`] for a scenario, as the sampled mode wires them:
/// the scenario's faults and disturbance are the plant's built-in profiles and its
/// actuators' stuck times the plant's lock-in-place, its references the controller's.
pub fn units<P: Plant>(plant: P, s: &Scenario) -> (PlantUnit<P>, ControllerUnit<P>) {
    let x0 = Vector3::from(s.initial);
    let profiles = PlantProfiles { faults: s.faults.to_array(), disturbance: s.disturbance.to_array() };
    let stuck = Actuators::new(&s.actuator_faults).stuck().clone();
    let references = Some(s.reference.to_array());
    let controller = ControllerUnit::of(plant.clone(), s.controller, &s.gains, x0, s.step, references);
    let plant = PlantUnit::of(plant, x0, s.step, Some(profiles)).with_stuck(stuck);
    (plant, controller)
}

/// Gauss-Seidel co-simulation: at each communication point the controller reads the
/// plant output (plus noise and sensor bias), the plant reads the control and the
/// actuator bias, then both step with inputs held.
fn sampled<P: Plant>(plant: P, s: &Scenario, run: &mut Recorder) -> Result<(), Stop> {
    let (mut plant, mut ctrl) = units(plant, s);
    let noise = MeasurementNoise::new(s.noise);
    let sensor_bias = SensorBias::new(&s.sensor_faults);
    let actuators = Actuators::new(&s.actuator_faults);
    let (steps, every) = s.grid();
    for k in 0..=steps {
        let t = grid_time(k, steps, s.comm_step, s.duration);
        ctrl.x = noise.measure(t, &plant.x) + sensor_bias.at(t);
        let u = ctrl.output()?;
        (plant.u, plant.bias) = (u, actuators.bias(t));
        let sigma = plant.true_sigma(t);
        let x_m = ReferenceModel::output(&ctrl.state.reference);
        let fault = ctrl.detector.flags();
        run.metrics(t, &plant.x, &x_m, &sigma, &ctrl.state.sigma_hat, plant.plant().at_limit(&u), fault);
        if k % every == 0 || k == steps {
            let cs = &ctrl.state;
            run.output(&Sample {
                t,
                x: plant.x,
                x_m,
                r: ctrl.reference(t),
                r_gov: ctrl.governed(t),
                u,
                sigma,
                sigma_hat: cs.sigma_hat,
                x_hat: ctrl.estimate(),
                m: cs.m,
                x_meas: ctrl.x,
                fault,
            })?;
        }
        if k == steps {
            break;
        }
        let h = grid_time(k + 1, steps, s.comm_step, s.duration) - t;
        ctrl.do_step_applying(u, h)?;
        let substeps = plant.do_step(h)?;
        run.fixed_step(h, 4 * substeps as u64);
    }
    Ok(())
}

//! The error-controlled step driver of the adaptive methods ([`crate::dopri5`],
//! [`crate::rosenbrock`]): step-size control, the step budget, exact stops at `t_stop`,
//! rejections and restarts, the statistics. A method is a small stepper: it proposes a
//! first step, takes a trial step of size `h` (the new state, `f` there, the scaled error
//! norm and the step's continuous extension) and names its controller.
//!
//! The engine drives one accepted step at a time and keeps the closed loop's policy: stops
//! at the signals' breakpoints, the projection after each step (eq. 9's `Proj`, the bound
//! on `m`) and the restart from the projected state or the right-hand limit of a jump. The
//! state is a `Copy` struct, so a step does not allocate.

use serde::{Deserialize, Serialize};

use crate::error::Divergence;
use crate::math::powf;
use crate::rk4::OdeState;

/// A state whose components the error norm can weigh one by one.
pub trait Components: OdeState {
    /// The components as a slice-like array.
    type Array: AsRef<[f64]>;
    /// The state's components, in a fixed order.
    fn components(&self) -> Self::Array;
}

/// Error tolerances: a step is accepted when the RMS over the components of
/// `err_i / (atol + rtol * max(|y0_i|, |y1_i|))` is at most 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance (the scenario's `rtol`).
    pub rtol: f64,
    /// Absolute tolerance, in each component's own unit (the scenario's `atol`).
    pub atol: f64,
}

impl Tolerances {
    /// The scaled RMS norm of the local error `error` of a step from `y0` to `y1`.
    pub fn error_norm<Y: Components>(&self, y0: &Y, y1: &Y, error: &Y) -> f64 {
        let (a, b, e) = (y0.components(), y1.components(), error.components());
        let (mut sum, n) = (0.0, e.as_ref().len());
        for i in 0..n {
            let scale = self.atol + self.rtol * a.as_ref()[i].abs().max(b.as_ref()[i].abs());
            sum += (e.as_ref()[i] / scale).powi(2);
        }
        (sum / n as f64).sqrt()
    }
}

/// Step statistics of a run (`solver_stats` in the result).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct SolverStats {
    /// Accepted steps (rk4: every step; sampled mode: communication steps).
    pub accepted: u64,
    /// Rejected steps (error estimate above tolerance, or a stage the closed loop could not evaluate).
    pub rejected: u64,
    /// Most rejections in a row before a step was accepted.
    pub max_consecutive_rejections: u64,
    /// Evaluations of the closed-loop right-hand side, the Rosenbrock methods' differences
    /// for `df/dy` and `df/dt` included (sampled mode: RK4 stages of the plant unit's own
    /// right-hand side, four per sub-step of at most `step`, sub-steps ending on the
    /// breakpoints of its profiles).
    pub rhs_evaluations: u64,
    /// Smallest accepted step (s); a step cut short to land on a breakpoint or on the end counts.
    pub min_step: f64,
    /// Largest accepted step (s).
    pub max_step: f64,
    /// Jacobians `df/dy` evaluated (Rosenbrock methods: by forward differences, one per
    /// accepted step; the others take none).
    #[serde(default)]
    pub jacobian_evaluations: u64,
    /// LU factorizations of the iteration matrix (Rosenbrock methods: one per step tried).
    #[serde(default)]
    pub factorizations: u64,
}

impl SolverStats {
    /// Counts an accepted step of size `h`.
    pub(crate) fn record_accepted(&mut self, h: f64) {
        if self.accepted == 0 {
            self.min_step = h;
            self.max_step = h;
        }
        self.accepted += 1;
        self.min_step = self.min_step.min(h);
        self.max_step = self.max_step.max(h);
    }
}

/// The right-hand side `f(t, y)` of an ODE; `Err` where it cannot be evaluated (a singular
/// control law), which the driver answers with a smaller step.
pub trait Rhs<Y> {
    /// `f(t, y)`, or why it cannot be evaluated there.
    fn rates(&self, t: f64, y: &Y) -> Result<Y, &'static str>;
}

impl<Y, F: Fn(f64, &Y) -> Result<Y, &'static str>> Rhs<Y> for F {
    fn rates(&self, t: f64, y: &Y) -> Result<Y, &'static str> {
        self(t, y)
    }
}

/// The state a step starts from: `f` there was evaluated at `t_eval` (the right-hand
/// limit `t.next_up()` just after a breakpoint, else `t`).
#[derive(Debug, Clone, Copy)]
pub struct Start<Y> {
    /// The step's start time (s).
    pub t: f64,
    /// The time at which `dy` was evaluated (s): `t`, or just after it past a breakpoint.
    pub t_eval: f64,
    /// The state at `t`.
    pub y: Y,
    /// `f(t_eval, y)`.
    pub dy: Y,
}

/// The continuous extension of an accepted step `[t0, t1]`.
pub trait Dense<Y> {
    /// The step's end and the state there.
    fn end(&self) -> (f64, Y);
    /// The state at `t` in `[t0, t1]` (exactly the end state at `t1`).
    fn at(&self, t: f64) -> Y;
}

/// Step-size controllers (`SAFETY` 0.9 in both).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Control {
    /// Hairer's PI controller of DOPRI5 / DOP853: the step is divided by
    /// `err^exponent / err_prev^beta / 0.9` in `[1 / max_growth, max_shrink]`; a rejection
    /// divides by `err^exponent / 0.9` (at most `max_shrink`), a second in a row by
    /// `max_shrink`, or with `observed_order` as [`Control::Elementary`] does.
    Pi {
        /// The exponent of the current error (DOPRI5 `0.2 - 0.75 beta`, DOP853 `1/8`).
        exponent: f64,
        /// The exponent of the previous accepted step's error (DOPRI5 0.04, DOP853 0).
        beta: f64,
        /// The largest factor a step may grow by.
        max_growth: f64,
        /// The largest factor a step may shrink by.
        max_shrink: f64,
        /// Whether a second rejection in a row shrinks by the order the errors show.
        observed_order: bool,
    },
    /// The elementary controller of Sandu et al.'s Rosenbrock codes: the step is multiplied
    /// by `0.9 err^(-1/order)` in `[1/5, 6]`; a second rejection in a row by
    /// `(0.9 / err)^(1/q)` with the order `q` the two trials' errors show (else a tenth).
    Elementary {
        /// The order of the embedded error estimate.
        order: f64,
    },
}

const SAFETY: f64 = 0.9;
/// The step after a trial that could not be evaluated (or a singular iteration matrix): a fifth.
const FAILED_SHRINK: f64 = 5.0;

impl Control {
    /// The next step after an accepted step of size `h` with error `err`; updates `previous_error`.
    fn accepted(&self, err: f64, h: f64, previous_error: &mut f64) -> f64 {
        match *self {
            Self::Pi { exponent, beta, max_growth, max_shrink, .. } => {
                let fac =
                    (powf(err, exponent) / powf(*previous_error, beta) / SAFETY).clamp(1.0 / max_growth, max_shrink);
                *previous_error = err.max(1e-4);
                h / fac
            }
            Self::Elementary { order } => h * Self::elementary(err, order),
        }
    }

    /// The next step after a rejected step of size `h` with error `err`, `repeated` when the
    /// step before was rejected too (`previous`: its size and error, if it had one).
    fn rejected(&self, err: f64, h: f64, repeated: bool, previous: Option<(f64, f64)>) -> f64 {
        match *self {
            // A second failure in a row means the error does not scale like a power of h
            // here (a kink the step straddles): shrink by the most at once, as CVODE does.
            Self::Pi { exponent, max_shrink, observed_order, .. } => match previous {
                Some(previous) if observed_order && repeated => {
                    Self::observed(err, h, previous, 1.0 / exponent, max_shrink)
                }
                _ => {
                    let shrink = if repeated { max_shrink } else { (powf(err, exponent) / SAFETY).min(max_shrink) };
                    h / shrink
                }
            },
            Self::Elementary { order } => match previous {
                Some(previous) if repeated => Self::observed(err, h, previous, order, 10.0),
                _ => h * Self::elementary(err, order),
            },
        }
    }

    /// A second rejection in a row: the error did not fall like `h^order`. Where it fell at
    /// all, its observed order between the two trials (1 where the step straddles a kink of
    /// the solution, as an estimate chattering on its projection's bound, eq. 9) sizes the
    /// next trial; else the step is divided by `shrink`.
    fn observed(err: f64, h: f64, (h0, e0): (f64, f64), order: f64, shrink: f64) -> f64 {
        if e0 > err && h0 > h {
            let observed = ((e0 / err).ln() / (h0 / h).ln()).clamp(1.0, order);
            h * powf(SAFETY / err, 1.0 / observed).clamp(1e-5, 0.5)
        } else {
            h / shrink
        }
    }

    fn elementary(err: f64, order: f64) -> f64 {
        (SAFETY / powf(err, 1.0 / order)).clamp(1.0 / 5.0, 6.0)
    }
}

/// Hairer's starting step for a method of order `order`: an explicit Euler step of size
/// `0.01 |y| / |y'|`, then the step at which the method would make an error of `tol` given
/// the change of `y'` (one evaluation of `f`).
pub fn initial_step<Y: Components, S: Rhs<Y> + ?Sized>(
    sys: &S,
    at: &Start<Y>,
    tol: &Tolerances,
    h_max: f64,
    order: f64,
    stats: &mut SolverStats,
) -> f64 {
    let scale: Vec<f64> = at.y.components().as_ref().iter().map(|v| tol.atol + tol.rtol * v.abs()).collect();
    let norm = |v: &Y| rms_scaled(v.components().as_ref(), &scale);
    let (d0, d1) = (norm(&at.y), norm(&at.dy));
    let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 }.min(h_max);
    stats.rhs_evaluations += 1;
    let d2 = match sys.rates(at.t + h0, &(at.y + at.dy * h0)) {
        Ok(dy1) => norm(&(dy1 + at.dy * -1.0)) / h0,
        Err(_) => return h0,
    };
    let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { powf(0.01 / d1.max(d2), 1.0 / order) };
    (100.0 * h0).min(h1).min(h_max)
}

fn rms_scaled(v: &[f64], scale: &[f64]) -> f64 {
    (v.iter().zip(scale).map(|(v, s)| (v / s).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
}

/// An adaptive method over the system `S`: what the driver asks of it.
pub trait Method<Y, S: ?Sized> {
    /// The continuous extension of an accepted step.
    type Step: Dense<Y>;
    /// The method's name, as the scenario's `"solver"` spells it.
    fn name(&self) -> &'static str;
    /// The method's step-size controller.
    fn control(&self) -> Control;
    /// The first step from `at`, at most `h_max` (may evaluate `f`, counted in `stats`).
    fn initial_step(&self, sys: &S, at: &Start<Y>, tol: &Tolerances, h_max: f64, stats: &mut SolverStats) -> f64;
    /// Work done once per state steps are tried from (the Rosenbrock methods' Jacobian),
    /// kept across the rejections that retry from the same state.
    fn prepare(&mut self, _sys: &S, _at: &Start<Y>, _stats: &mut SolverStats) -> Result<(), &'static str> {
        Ok(())
    }
    /// Completes the dense output of an accepted step before [`Dense::at`] is asked inside
    /// it (DOP853's three extra stages; nothing for the others).
    fn complete(&self, _sys: &S, _step: &mut Self::Step, _stats: &mut SolverStats) -> Result<(), &'static str> {
        Ok(())
    }
    /// A trial step from `at` of size `h` ending at `t1`: its continuous extension, `f` at
    /// `(t1, y1)` and the scaled error norm; `None` when a stage cannot be evaluated.
    fn trial(
        &mut self,
        sys: &S,
        at: &Start<Y>,
        h: f64,
        t1: f64,
        tol: &Tolerances,
        stats: &mut SolverStats,
    ) -> Option<(Self::Step, Y, f64)>;
}

/// The driver: the state at `t`, `f` there and the proposed next step of method `M`.
#[derive(Debug, Clone)]
pub struct Integrator<Y, M> {
    method: M,
    at: Start<Y>,
    h: f64,
    h_max: f64,
    tol: Tolerances,
    max_steps: u64,
    previous_error: f64,
    rejected_last: bool,
    consecutive_rejections: u64,
    /// The step and error of the last rejected trial.
    last_rejection: Option<(f64, f64)>,
    /// The steps taken so far (`solver_stats` of the result).
    pub stats: SolverStats,
}

impl<Y: Copy, M> Integrator<Y, M> {
    /// Starts at `(t, y)` with the method's first step, steps of at most `h_max`, and at
    /// most `max_steps` steps tried.
    pub fn new<S: Rhs<Y> + ?Sized>(
        method: M,
        sys: &S,
        t: f64,
        y: Y,
        tol: Tolerances,
        h_max: f64,
        max_steps: u64,
    ) -> Result<Self, Divergence>
    where
        M: Method<Y, S>,
    {
        let dy = sys.rates(t, &y).map_err(|e| Divergence::new(t, e))?;
        let mut stats = SolverStats { rhs_evaluations: 1, ..SolverStats::default() };
        let at = Start { t, t_eval: t, y, dy };
        let h = method.initial_step(sys, &at, &tol, h_max, &mut stats);
        Ok(Self {
            method,
            at,
            h,
            h_max,
            tol,
            max_steps,
            previous_error: 1e-4,
            rejected_last: false,
            consecutive_rejections: 0,
            last_rejection: None,
            stats,
        })
    }

    /// The current time (s).
    pub fn time(&self) -> f64 {
        self.at.t
    }

    /// The current state.
    pub fn state(&self) -> &Y {
        &self.at.y
    }

    /// Continues from `(t, y)` after the engine changed the state (a projection) or
    /// crossed a breakpoint: `f` is evaluated anew at `t_eval` (the right-hand limit just
    /// after a breakpoint) and the step controller forgets its history.
    pub fn restart<S: Rhs<Y> + ?Sized>(&mut self, sys: &S, t: f64, t_eval: f64, y: Y) -> Result<(), Divergence> {
        self.stats.rhs_evaluations += 1;
        let dy = sys.rates(t_eval, &y).map_err(|e| Divergence::new(t, e))?;
        self.at = Start { t, t_eval, y, dy };
        self.previous_error = 1e-4;
        self.rejected_last = false;
        Ok(())
    }

    /// Takes one accepted step that ends at `t_stop` at the latest (exactly there when it
    /// reaches it), rejecting and retrying smaller steps as the error estimate asks. A trial
    /// the method cannot evaluate counts as a rejection; the run fails when the step
    /// underflows or the step budget is spent.
    pub fn step<S: ?Sized>(&mut self, sys: &S, t_stop: f64) -> Result<M::Step, Divergence>
    where
        M: Method<Y, S>,
    {
        let t = self.at.t;
        let name = self.method.name();
        self.method.prepare(sys, &self.at, &mut self.stats).map_err(|e| Divergence::new(t, e))?;
        let control = self.method.control();
        loop {
            if self.stats.accepted + self.stats.rejected >= self.max_steps {
                return Err(Divergence::new(
                    t,
                    format!(
                        "{name} exceeded the budget of {} steps; loosen rtol/atol or check the scenario",
                        self.max_steps
                    ),
                ));
            }
            let proposed = self.h.min(self.h_max);
            // Land on t_stop instead of leaving a sliver before it.
            let reaches = t + 1.01 * proposed >= t_stop;
            let h = if reaches { t_stop - t } else { proposed };
            if h <= 1e-12 * t.abs().max(1.0) {
                return Err(Divergence::new(
                    t,
                    format!("{name} step size underflow: the closed loop is singular or too stiff here"),
                ));
            }
            let t1 = if reaches { t_stop } else { t + h };
            let (step, f1, err) = match self.method.trial(sys, &self.at, h, t1, &self.tol, &mut self.stats) {
                Some(out) if out.2.is_finite() => out,
                _ => {
                    self.reject(h / FAILED_SHRINK);
                    self.last_rejection = None;
                    continue;
                }
            };
            if err <= 1.0 {
                let mut h_new = control.accepted(err, h, &mut self.previous_error);
                if self.rejected_last {
                    h_new = h_new.min(h);
                }
                if reaches && h < proposed {
                    // A step cut short says little about the step the dynamics allow.
                    h_new = h_new.max(proposed);
                }
                self.rejected_last = false;
                self.consecutive_rejections = 0;
                self.stats.record_accepted(h);
                let (_, y1) = step.end();
                self.at = Start { t: t1, t_eval: t1, y: y1, dy: f1 };
                self.h = h_new;
                return Ok(step);
            }
            let previous = if self.consecutive_rejections > 0 { self.last_rejection } else { None };
            let h_new = control.rejected(err, h, self.consecutive_rejections > 0, previous);
            self.reject(h_new);
            self.last_rejection = Some((h, err));
        }
    }

    /// Completes `step`'s dense output ([`Method::complete`]).
    pub fn complete<S: ?Sized>(&mut self, sys: &S, step: &mut M::Step) -> Result<(), Divergence>
    where
        M: Method<Y, S>,
    {
        let t = self.at.t;
        self.method.complete(sys, step, &mut self.stats).map_err(|e| Divergence::new(t, e))
    }

    fn reject(&mut self, h_new: f64) {
        self.h = h_new;
        self.rejected_last = true;
        self.stats.rejected += 1;
        self.consecutive_rejections += 1;
        self.stats.max_consecutive_rejections = self.stats.max_consecutive_rejections.max(self.consecutive_rejections);
    }
}

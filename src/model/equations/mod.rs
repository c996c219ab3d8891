//! A plant of the paper's class written as equations (`docs/plants.md`, "A plant from
//! equations"): `x' = f(x, sigma u) + d(t)` (eq. 1-4) with `f` given as expressions in the
//! states, the delivered actuator values `sigma_i u_i` (eq. 2-3) and the parameters.
//!
//! The expressions are parsed once ([`parse`]) and compiled into one tape ([`tape`]) that
//! is evaluated over `f64` with [`crate::math`] (the functions of the native plants, so the
//! UAV written as equations flies the native UAV's run), over any `num-dual` number (the
//! core's exact Jacobians of the closed loop), and with forward-mode derivatives along the
//! actuators ([`number::Tangent`]) for `H = df/d(sigma u)` in one pass: `df/du = H diag(sigma)`
//! (`Fd` of eq. 17) and `df/dsigma = H diag(u)` (`g1` of eq. 6), exact, no differences.
//!
//! [`Equations`] is the compiled plant of any dimension; [`EquationPlant`] evaluates it at
//! the dimension `N` (states and actuators, `r = m`) and keeps the part of the tape that
//! depends on the state alone for the next call at the same state (one stage of the closed
//! loop evaluates `f` three times there). The document that describes a plant, its
//! validation and its errors are in [`crate::plant_document`].

pub mod number;
pub mod parse;
pub mod tape;

use std::cell::RefCell;
use std::sync::{Arc, OnceLock};

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use num_dual::DualNum;

use crate::channels::PlantChannels;
use crate::plant::{NonAffinePlant, Plant};
use number::{Ad, Tangent};
use tape::Tape;

/// What a channel (a state or an actuator) says of itself.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Channel {
    /// The name in the equations and on the wire.
    pub name: String,
    /// Its unit (`1` when dimensionless).
    pub unit: String,
    /// What it is, in words.
    pub description: String,
}

/// A state of a plant from equations.
#[derive(Debug, Clone, PartialEq)]
pub struct StateChannel {
    /// Its name, unit and description.
    pub channel: Channel,
    /// Its initial value.
    pub initial: f64,
    /// The open interval where `f` is defined (`-inf, inf` when the document gives none): a
    /// run whose state leaves it stops as diverged.
    pub domain: [f64; 2],
}

/// An actuator of a plant from equations.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorChannel {
    /// Its name, unit and description.
    pub channel: Channel,
    /// Command limits (`-inf, inf` when the document gives none).
    pub limits: [f64; 2],
    /// The command at the initial state, where the input filter (eq. 19) starts.
    pub trim: f64,
}

/// A compiled plant from equations, of any dimension.
#[derive(Debug, Clone)]
pub struct Equations {
    /// The plant's name.
    pub name: String,
    /// What the plant is, in words.
    pub description: String,
    /// The states `x`, in order.
    pub states: Vec<StateChannel>,
    /// The actuators `u`, in order (as many as the states).
    pub actuators: Vec<ActuatorChannel>,
    /// Whether the actuators clamp the command to their limits.
    pub saturate: bool,
    /// `f` in state order, over the states and the delivered actuator values.
    tape: Tape,
    /// Its channels as the wire names them, once asked for ([`Equations::channels`]).
    channels: OnceLock<Option<&'static PlantChannels>>,
}

/// Equal plants: the same channels, limits and rates (whether the channels were asked for
/// yet does not count).
impl PartialEq for Equations {
    fn eq(&self, other: &Self) -> bool {
        (&self.name, &self.description, &self.states, &self.actuators, self.saturate, &self.tape)
            == (&other.name, &other.description, &other.states, &other.actuators, other.saturate, &other.tape)
    }
}

impl Equations {
    /// A plant with the rates `tape` (one output per state, compiled over the states and the
    /// actuators in order).
    ///
    /// # Panics
    /// When the tape's dimensions are not those of the channels (a caller's mistake: the
    /// document layer compiles the tape from the same lists).
    pub fn new(
        name: String,
        description: String,
        states: Vec<StateChannel>,
        actuators: Vec<ActuatorChannel>,
        saturate: bool,
        tape: Tape,
    ) -> Self {
        assert_eq!(tape.dimensions(), (states.len(), actuators.len()), "tape compiled for other channels");
        assert_eq!(tape.outputs(), states.len(), "one rate per state");
        Self { name, description, states, actuators, saturate, tape, channels: OnceLock::new() }
    }

    /// Its channels as the engine and the wire name them ([`PlantChannels::intern`]): `None`
    /// unless the plant has the engine's three states, or when the process keeps as many
    /// plants' channels as it may.
    pub fn channels(&self) -> Option<&'static PlantChannels> {
        *self.channels.get_or_init(|| {
            let [s0, s1, s2] =
                <&[StateChannel; 3]>::try_from(self.states.as_slice()).ok()?.each_ref().map(|s| &s.channel);
            let [a0, a1, a2] =
                <&[ActuatorChannel; 3]>::try_from(self.actuators.as_slice()).ok()?.each_ref().map(|a| &a.channel);
            fn texts(c: &Channel) -> (&str, &str, &str) {
                (&c.name, &c.unit, &c.description)
            }
            PlantChannels::intern(&self.name, [s0, s1, s2].map(texts), [a0, a1, a2].map(texts))
        })
    }

    /// The compiled rates.
    pub fn tape(&self) -> &Tape {
        &self.tape
    }
}

/// The state-only part of the tape at the last state asked for, and room for a pass.
#[derive(Debug, Clone)]
struct Cache<const N: usize> {
    /// The bits of the state the values are for (none at first).
    state: Option<[u64; N]>,
    values: Vec<f64>,
    tangents: Vec<Tangent<N>>,
}

/// A plant from equations with `N` states and `N` actuators.
#[derive(Debug, Clone)]
pub struct EquationPlant<const N: usize> {
    equations: Arc<Equations>,
    cache: RefCell<Cache<N>>,
}

impl<const N: usize> EquationPlant<N> {
    /// The plant of `equations` at dimension `N`, if it has `N` states and `N` actuators.
    pub fn new(equations: Arc<Equations>) -> Option<Self> {
        if equations.states.len() != N || equations.actuators.len() != N {
            return None;
        }
        let tape = equations.tape();
        let cache = Cache {
            state: None,
            values: vec![0.0; tape.len()],
            tangents: vec![Tangent::constant_zero(); tape.len() - tape.split()],
        };
        Some(Self { equations, cache: RefCell::new(cache) })
    }

    /// The compiled plant it evaluates.
    pub fn equations(&self) -> &Equations {
        &self.equations
    }

    /// The states' initial values.
    pub fn initial(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.equations.states[i].initial)
    }

    /// The actuators' trim: where the input filter (eq. 19) starts.
    pub fn trim(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.equations.actuators[i].trim)
    }

    /// Evaluates the state-only part at `x` unless it holds `x` already.
    #[inline]
    fn at_state(&self, cache: &mut Cache<N>, x: &SVector<f64, N>) {
        let bits = std::array::from_fn(|i| x[i].to_bits());
        if cache.state != Some(bits) {
            let tape = self.equations.tape();
            tape.run(0..tape.split(), 0, &[], &mut cache.values, x.as_slice(), &[]);
            cache.state = Some(bits);
        }
    }

    /// `f(x, a)` at the delivered actuator values `a = sigma u`, in floating point.
    #[inline]
    pub fn rates_applied(&self, x: &SVector<f64, N>, a: &SVector<f64, N>) -> SVector<f64, N> {
        let cache = &mut *self.cache.borrow_mut();
        self.at_state(cache, x);
        let tape = self.equations.tape();
        tape.run(tape.split()..tape.len(), 0, &[], &mut cache.values, x.as_slice(), a.as_slice());
        SVector::from_fn(|k, _| tape.output(k, 0, &[], &cache.values))
    }

    /// `f(x, a)` and `H = df/da` at the delivered actuator values `a = sigma u` (eq. 3), by
    /// forward-mode differentiation of the actuator-dependent part of the tape.
    #[inline]
    pub fn rates_and_jacobian_applied(
        &self,
        x: &SVector<f64, N>,
        a: &SVector<f64, N>,
    ) -> (SVector<f64, N>, SMatrix<f64, N, N>) {
        let cache = &mut *self.cache.borrow_mut();
        self.at_state(cache, x);
        let tape = self.equations.tape();
        let split = tape.split();
        let inputs: [Tangent<N>; N] = std::array::from_fn(|i| Tangent::variable(a[i], i));
        let Cache { values, tangents, .. } = cache;
        tape.run(split..tape.len(), split, &values[..split], tangents, &[], &inputs);
        let mut f = SVector::zeros();
        let mut h = SMatrix::zeros();
        for k in 0..N {
            let out = tape.output(k, split, &values[..split], tangents);
            f[k] = out.v;
            for j in 0..N {
                h[(k, j)] = out.d[j];
            }
        }
        (f, h)
    }

    /// `f(x, a)` over any `num-dual` number, at the delivered actuator values `a`.
    pub fn rates_applied_over<D: DualNum<Primitive = f64> + Copy>(
        &self,
        x: &SVector<D, N>,
        a: &SVector<D, N>,
    ) -> SVector<D, N> {
        let tape = self.equations.tape();
        let x: [Ad<D>; N] = std::array::from_fn(|i| Ad(x[i]));
        let a: [Ad<D>; N] = std::array::from_fn(|i| Ad(a[i]));
        let mut values = vec![Ad(D::from(0.0)); tape.len()];
        tape.run(0..tape.len(), 0, &[], &mut values, &x, &a);
        SVector::from_fn(|k, _| tape.output(k, 0, &[], &values).0)
    }

    /// `u` clamped to the actuators' limits.
    pub fn limited(&self, u: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|i, _| {
            let [lo, hi] = self.equations.actuators[i].limits;
            u[i].clamp(lo, hi)
        })
    }

    /// Why `x` lies outside the domain of `f`, if it does.
    pub fn outside(&self, x: &SVector<f64, N>) -> Option<&'static str> {
        if !x.iter().all(|v| v.is_finite()) {
            return Some("plant state is not finite");
        }
        let outside = self.equations.states.iter().zip(x.iter()).any(|(s, &v)| v <= s.domain[0] || v >= s.domain[1]);
        outside.then_some("a state left the domain its plant document gives (the states' `min` and `max`)")
    }
}

impl<const N: usize> Tangent<N> {
    fn constant_zero() -> Self {
        Self { v: 0.0, d: [0.0; N] }
    }
}

/// `m diag(d)`.
#[inline]
fn scale_columns(m: Matrix3<f64>, d: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[(i, j)] * d[j])
}

/// The core's plant trait at three states and three actuators: `f` written in the delivered
/// values `sigma_i u_i` (eq. 2-3), so that the Jacobians are `H diag(sigma)` and `H diag(u)`.
impl NonAffinePlant for EquationPlant<3> {
    fn rhs<D: DualNum<Primitive = f64> + Copy>(
        &self,
        x: &Vector3<D>,
        u: &Vector3<D>,
        sigma: &Vector3<D>,
    ) -> Vector3<D> {
        self.rates_applied_over(x, &sigma.component_mul(u))
    }

    fn singular_state(&self, x: &Vector3<f64>) -> Option<&'static str> {
        self.outside(x)
    }

    fn limit(&self, u: &Vector3<f64>) -> Vector3<f64> {
        self.limited(u)
    }

    fn f(&self, x: &Vector3<f64>, u: &Vector3<f64>, sigma: &Vector3<f64>) -> Vector3<f64> {
        self.rates_applied(x, &sigma.component_mul(u))
    }

    fn f_and_jacobian_u(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        let (f, h) = self.rates_and_jacobian_applied(x, &sigma.component_mul(u));
        (f, scale_columns(h, sigma))
    }

    fn f_and_jacobian_sigma(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        let (f, h) = self.rates_and_jacobian_applied(x, &sigma.component_mul(u));
        (f, scale_columns(h, u))
    }

    fn f_and_applied_jacobian_times(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
        w: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        let (f, h) = self.rates_and_jacobian_applied(x, &sigma.component_mul(u));
        (f, scale_columns(h, w))
    }
}

/// The engine's plant at three states and three actuators. Its channels must have been
/// kept ([`Equations::channels`]; a scenario's plant document checks that when it is read).
impl Plant for EquationPlant<3> {
    fn channels(&self) -> &'static PlantChannels {
        self.equations.channels().expect("a flown plant document's channels are kept when it is read")
    }

    /// The input that holds `x` steady: the document's trim at its initial state, elsewhere
    /// Newton's iteration on `f(x, u, 1) = 0` from it with the exact `df/du` (the trim
    /// itself where the iteration does not converge).
    fn trim(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let trim = EquationPlant::trim(self);
        if *x == self.initial() {
            return trim;
        }
        let ones = Vector3::repeat(1.0);
        let mut u = trim;
        for _ in 0..50 {
            let (f, fd) = self.f_and_jacobian_u(x, &u, &ones);
            let Some(step) = fd.lu().solve(&f) else { break };
            u -= step;
            if !u.iter().all(|v| v.is_finite()) {
                break;
            }
            if step.iter().zip(u.iter()).all(|(d, v)| d.abs() <= 1e-12 * v.abs().max(1.0)) {
                return u;
            }
        }
        trim
    }

    fn saturates(&self) -> bool {
        self.equations.saturate
    }

    fn at_limit(&self, u: &Vector3<f64>) -> [bool; 3] {
        std::array::from_fn(|i| {
            let [lo, hi] = self.equations.actuators[i].limits;
            u[i] <= lo || u[i] >= hi
        })
    }

    /// Finite and inside the domain the document gives.
    fn invalid_initial(&self, x: &Vector3<f64>) -> Option<(usize, String)> {
        self.equations.states.iter().zip(x.iter()).enumerate().find_map(|(i, (s, &v))| {
            let [lo, hi] = s.domain;
            if !v.is_finite() {
                Some((i, "must be a finite number".to_owned()))
            } else if !(lo < v && v < hi) {
                Some((i, format!("must lie inside the domain ({lo}, {hi}) the plant document gives; got {v}")))
            } else {
                None
            }
        })
    }
}

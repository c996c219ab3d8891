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
use std::sync::Arc;

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use num_dual::DualNum;

use crate::plant::NonAffinePlant;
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
#[derive(Debug, Clone, PartialEq)]
pub struct Equations {
    /// The plant's name.
    pub name: String,
    /// What the plant is, in words.
    pub description: String,
    /// The states `x`, in order.
    pub states: Vec<StateChannel>,
    /// The actuators `u`, in order (as many as the states).
    pub actuators: Vec<ActuatorChannel>,
    /// `f` in state order, over the states and the delivered actuator values.
    tape: Tape,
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
        tape: Tape,
    ) -> Self {
        assert_eq!(tape.dimensions(), (states.len(), actuators.len()), "tape compiled for other channels");
        assert_eq!(tape.outputs(), states.len(), "one rate per state");
        Self { name, description, states, actuators, tape }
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

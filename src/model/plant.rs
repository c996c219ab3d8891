//! The non-affine plant abstraction of the paper, eq. (1)-(4):
//! `x' = f(x, u, sigma) + d(t)`, with the control entering non-affinely and the
//! actuator loss-of-effectiveness (LOE) factors `sigma` entering through `f`.
//!
//! The auxiliary system needs `g1 = df/dsigma` (eq. 6) and the reconfigurable
//! controller needs `Fd = dF/du` (eq. 17). Both are derived here for any plant of
//! the class by forward-mode automatic differentiation (`num-dual`): a plant only
//! writes its right-hand side once, generically over the number type.

use nalgebra::{Matrix3, Vector3, Vector4};
use num_dual::{DualNum, DualSVec64};

use crate::channels::PlantChannels;

/// The number type the closed loop is written over: `f64` for the runs (the plant's own,
/// possibly hand-derived `f` and Jacobians, so the runs keep their bits), forward-mode dual
/// numbers for the exact Jacobians of the units and of the loop ([`crate::cosim::PlantUnit::jacobian`], [`crate::cosim::ControllerUnit::jacobian`]),
/// where `f` is the plant's generic [`NonAffinePlant::rhs`] and `Fd`, `g1` its derivatives by
/// a second, nested differentiation.
pub trait LoopScalar: DualNum<Primitive = f64> + Copy {
    /// `f(x, u, sigma)` over this number type.
    fn f<P: NonAffinePlant + ?Sized>(
        plant: &P,
        x: &Vector3<Self>,
        u: &Vector3<Self>,
        sigma: &Vector3<Self>,
    ) -> Vector3<Self>;
    /// `(f, df/du)`: `F` and `Fd` of eq. (17).
    fn f_and_jacobian_u<P: NonAffinePlant + ?Sized>(
        plant: &P,
        x: &Vector3<Self>,
        u: &Vector3<Self>,
        sigma: &Vector3<Self>,
    ) -> (Vector3<Self>, Matrix3<Self>);
    /// `(f, df/dsigma)`: `f` and `g1` of eq. (6).
    fn f_and_jacobian_sigma<P: NonAffinePlant + ?Sized>(
        plant: &P,
        x: &Vector3<Self>,
        u: &Vector3<Self>,
        sigma: &Vector3<Self>,
    ) -> (Vector3<Self>, Matrix3<Self>);
    /// `(f, H diag(w))` ([`NonAffinePlant::f_and_applied_jacobian_times`]).
    fn f_and_applied_jacobian_times<P: NonAffinePlant + ?Sized>(
        plant: &P,
        x: &Vector3<Self>,
        u: &Vector3<Self>,
        sigma: &Vector3<Self>,
        w: &Vector3<Self>,
    ) -> (Vector3<Self>, Matrix3<Self>) {
        let (f, fd) = Self::f_and_jacobian_u(plant, x, u, sigma);
        let scale = w.component_div(sigma);
        (f, Matrix3::from_columns(&[fd.column(0) * scale[0], fd.column(1) * scale[1], fd.column(2) * scale[2]]))
    }
}

impl LoopScalar for f64 {
    fn f<P: NonAffinePlant + ?Sized>(
        plant: &P,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
    ) -> Vector3<f64> {
        plant.f(x, u, sigma)
    }
    fn f_and_jacobian_u<P: NonAffinePlant + ?Sized>(
        plant: &P,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        plant.f_and_jacobian_u(x, u, sigma)
    }
    fn f_and_jacobian_sigma<P: NonAffinePlant + ?Sized>(
        plant: &P,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        plant.f_and_jacobian_sigma(x, u, sigma)
    }
    fn f_and_applied_jacobian_times<P: NonAffinePlant + ?Sized>(
        plant: &P,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
        w: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        plant.f_and_applied_jacobian_times(x, u, sigma, w)
    }
}

impl<const N: usize> LoopScalar for DualSVec64<N> {
    fn f<P: NonAffinePlant + ?Sized>(
        plant: &P,
        x: &Vector3<Self>,
        u: &Vector3<Self>,
        sigma: &Vector3<Self>,
    ) -> Vector3<Self> {
        plant.rhs(x, u, sigma)
    }
    fn f_and_jacobian_u<P: NonAffinePlant + ?Sized>(
        plant: &P,
        x: &Vector3<Self>,
        u: &Vector3<Self>,
        sigma: &Vector3<Self>,
    ) -> (Vector3<Self>, Matrix3<Self>) {
        ad::f_and_jacobian(plant, x, u, sigma, ad::Wrt::Input)
    }
    fn f_and_jacobian_sigma<P: NonAffinePlant + ?Sized>(
        plant: &P,
        x: &Vector3<Self>,
        u: &Vector3<Self>,
        sigma: &Vector3<Self>,
    ) -> (Vector3<Self>, Matrix3<Self>) {
        ad::f_and_jacobian(plant, x, u, sigma, ad::Wrt::Loe)
    }
}

/// `u` clamped to the plant's command limits over any [`LoopScalar`]: a clamped channel is
/// the (constant) limit, any other keeps `u` with its derivatives. At a limit exactly, the
/// branch taken is the unclamped one (`f64::clamp` returns `u` there): the one-sided
/// derivative from inside.
pub fn limit<D: LoopScalar, P: NonAffinePlant + ?Sized>(plant: &P, u: &Vector3<D>) -> Vector3<D> {
    let limited = plant.limit(&u.map(|v| v.re()));
    u.zip_map(&limited, |v, l| if v.re() == l { v } else { D::from(l) })
}

/// The real parts of a vector over any [`LoopScalar`].
#[inline]
pub fn re<D: LoopScalar>(v: &Vector3<D>) -> Vector3<f64> {
    v.map(|d| d.re())
}

/// A vector of constants (no derivatives) over any [`LoopScalar`].
#[inline]
pub fn lift<D: LoopScalar>(v: &Vector3<f64>) -> Vector3<D> {
    v.map(D::from)
}

/// A three-state, three-input plant `x' = f(x, u, sigma)` of the paper's class (eq. 4).
///
/// `rhs` is written once over any [`DualNum`] so that the Jacobians below are exact.
pub trait NonAffinePlant {
    /// `f(x, u, sigma)` of eq. (4), evaluated over the number type `D`.
    fn rhs<D: DualNum<Primitive = f64> + Copy>(&self, x: &Vector3<D>, u: &Vector3<D>, sigma: &Vector3<D>)
        -> Vector3<D>;

    /// Why `x` lies outside the domain where `f` and its Jacobians are defined, if it does.
    fn singular_state(&self, x: &Vector3<f64>) -> Option<&'static str>;

    /// `u` clamped to the actuators' command limits (none unless a plant has them).
    fn limit(&self, u: &Vector3<f64>) -> Vector3<f64> {
        *u
    }

    /// With `gains.governor` ([`crate::governor`]): the commands the reference models follow
    /// for the mission's `r`, or `None` where the plant has no governor.
    /// `k` the tracking gain (eq. 21), `a_v` the first reference model's bandwidth, `s` the
    /// reference models' state (eq. 5).
    fn govern(
        &self,
        _k: &Vector3<f64>,
        _a_v: f64,
        _s: &Vector4<f64>,
        _x_hat: &Vector3<f64>,
        _sigma_hat: &Vector3<f64>,
        _r: &Vector3<f64>,
    ) -> Option<Vector3<f64>> {
        None
    }

    /// `f(x, u, sigma)` in plain floating point.
    fn f(&self, x: &Vector3<f64>, u: &Vector3<f64>, sigma: &Vector3<f64>) -> Vector3<f64> {
        self.rhs(x, u, sigma)
    }

    /// `(f, df/du)` at `(x, u, sigma)`: `F(x, u_n, sigma^)` and `Fd` of eq. (17).
    /// Automatic differentiation unless a plant supplies its own.
    fn f_and_jacobian_u(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        ad::f_and_jacobian(self, x, u, sigma, ad::Wrt::Input)
    }

    /// `(f, df/dsigma)` at `(x, u, sigma)`: `f(x, u, sigma^)` and `g1` of eq. (6).
    /// Automatic differentiation unless a plant supplies its own.
    fn f_and_jacobian_sigma(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        ad::f_and_jacobian(self, x, u, sigma, ad::Wrt::Loe)
    }

    /// `f(x, u, sigma)` and `H diag(w)`, `H = df/d(sigma u)` the Jacobian with respect to the
    /// applied input (eq. 3: `f(x, u, sigma) = f(x, sigma u)`): with `w = u` that is `g1`, with
    /// `w = u_n` the regressor of the robust design at the same cost.
    fn f_and_applied_jacobian_times(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
        w: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        let (f, fd) = self.f_and_jacobian_u(x, u, sigma);
        let scale = w.component_div(sigma);
        (f, Matrix3::from_columns(&[fd.column(0) * scale[0], fd.column(1) * scale[1], fd.column(2) * scale[2]]))
    }
}

/// A plant the engine flies: one of the class (eq. 1-4) with its channels, trim, command
/// limits and saturation. A native plant is one file implementing this (and
/// [`NonAffinePlant`], and [`BuiltInPlant`] for its parameters) plus its line in
/// [`crate::plants`]; `ARCHITECTURE.md` says how.
pub trait Plant: NonAffinePlant + Clone + std::fmt::Debug {
    /// Its states and actuators as the wire and the figures name them.
    fn channels(&self) -> &'static PlantChannels;

    /// The input that holds `x` steady with `sigma = 1`: the controller's `u_n(0)` (eq. 19).
    fn trim(&self, x: &Vector3<f64>) -> Vector3<f64>;

    /// Whether the actuators clamp the command to [`NonAffinePlant::limit`].
    fn saturates(&self) -> bool;

    /// Per channel, whether `u` sits at (or beyond) a command limit.
    fn at_limit(&self, u: &Vector3<f64>) -> [bool; 3];

    /// The commanded input as the actuators deliver it (before LOE), saturated when configured.
    fn actuate(&self, u: &Vector3<f64>) -> Vector3<f64> {
        if self.saturates() {
            self.limit(u)
        } else {
            *u
        }
    }

    /// `x' = f(x, sigma sat(u)) + w` (eq. 1), or why `x` is singular; over `f64` or dual
    /// numbers (a saturated channel: [`limit`]).
    #[inline(always)]
    fn rates<D: LoopScalar>(
        &self,
        x: &Vector3<D>,
        u: &Vector3<D>,
        sigma: &Vector3<D>,
        w: &Vector3<D>,
    ) -> Result<Vector3<D>, &'static str> {
        if let Some(reason) = self.singular_state(&re(x)) {
            return Err(reason);
        }
        let applied = if self.saturates() { limit(self, u) } else { *u };
        Ok(D::f(self, x, &applied, sigma) + w)
    }

    /// Whether [`NonAffinePlant::govern`] bounds anything (a scenario asks for the governor only then).
    const GOVERNOR: bool = false;

    /// The first component of an initial state `x(0)` outside the plant's domain, as its
    /// position and why.
    fn invalid_initial(&self, x: &Vector3<f64>) -> Option<(usize, String)> {
        x.iter().position(|v| !v.is_finite()).map(|i| (i, "must be a finite number".to_owned()))
    }
}

/// A built-in plant: a [`Plant`] made from the constants of a scenario's `plant` section,
/// with channels of its own.
pub trait BuiltInPlant: Plant {
    /// The constants of a scenario's `plant` section (with their defaults).
    type Params: Clone + Copy + std::fmt::Debug + PartialEq + Default + serde::Serialize + serde::de::DeserializeOwned;
    /// Its states and actuators as the wire and the figures name them.
    const CHANNELS: &'static PlantChannels;

    /// The plant for these constants.
    fn new(params: Self::Params) -> Self;

    /// The first of the parameters out of range, as its field (under `/plant`) and why.
    fn invalid(params: &Self::Params) -> Option<(&'static str, String)>;
}

/// For [`BuiltInPlant::invalid`]: the first of `positive` that is not a finite number > 0, else the
/// first of `non_negative` not a finite number >= 0, as its field and why.
pub fn first_out_of_range(
    positive: &[(&'static str, f64)],
    non_negative: &[(&'static str, f64)],
) -> Option<(&'static str, String)> {
    let bad = |list: &[(&'static str, f64)], ok: fn(f64) -> bool, message: &'static str| {
        list.iter().find(|(_, v)| !(v.is_finite() && ok(*v))).map(|&(field, v)| (field, v, message))
    };
    bad(positive, |v| v > 0.0, "must be a finite number > 0")
        .or_else(|| bad(non_negative, |v| v >= 0.0, "must be a finite number >= 0"))
        .map(|(field, v, message)| {
            (field, if v.is_finite() { format!("{message}; got {v}") } else { "must be a finite number".into() })
        })
}

/// The Jacobians of any [`NonAffinePlant`] by forward-mode automatic differentiation.
pub mod ad {
    use super::*;

    /// The argument a Jacobian is taken with respect to.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Wrt {
        /// The input `u`.
        Input,
        /// The LOE factors `sigma`.
        Loe,
    }

    /// `(f, df/du)` or `(f, df/dsigma)` at `(x, u, sigma)` by automatic differentiation,
    /// over any number type (itself dual, for the derivatives of the Jacobian).
    pub fn f_and_jacobian<D: DualNum<Primitive = f64> + Copy, P: NonAffinePlant + ?Sized>(
        plant: &P,
        x: &Vector3<D>,
        u: &Vector3<D>,
        sigma: &Vector3<D>,
        wrt: Wrt,
    ) -> (Vector3<D>, Matrix3<D>) {
        let lift = |v: &Vector3<D>| v.map(num_dual::DualVec::<D, nalgebra::U3>::from_re);
        let x = lift(x);
        match wrt {
            Wrt::Input => num_dual::jacobian(|u| plant.rhs(&x, &u, &lift(sigma)), u),
            Wrt::Loe => num_dual::jacobian(|s| plant.rhs(&x, &lift(u), &s), sigma),
        }
    }
}

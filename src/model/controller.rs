//! The reconfigurable controller of Section 3.2 (eq. 17-21, Remark 4) and the
//! baseline controller without FTC of Section 4.1.
//!
//! ```text
//! u_n' = -zeta u_n + zeta u                                              (19)
//! Fd   = dF/du (x, u_n, sigma^),  Fn = F(x, u_n, sigma^) - Fd u_n        (17)-(18)
//! u    = -Fd^+ [A x~ + Fn + nu + K e^ - x_m'],  e^ = x^ - x_m            (21)
//! ```
//! Substituting (21) into (20) gives `e^' = -K e^` (the paper prints `+K`, a sign slip).
//! The baseline uses the same filter with `u = -Fd^+ [Fn + K e - x_m']`, `e = x - x_m`,
//! `sigma^ = 1` and no auxiliary system.

use std::ops::{Add, Mul};

use nalgebra::{Matrix2, Matrix3, SVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::gains::Gains;
use crate::governor::GovernorGains;
use crate::observer::{norm_squared, AuxiliarySystem, AuxiliaryTerms};
use crate::plant::{limit, re, LoopScalar, NonAffinePlant};
use crate::reference::{ReferenceModel, ReferenceState};

/// Which control law closes the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// Auxiliary system plus reconfigurable controller (eq. 8-21).
    #[default]
    Ftc,
    /// The same dynamic inversion without fault information (Section 4.1).
    Baseline,
}

/// Number of scalar states the controller integrates.
pub const CONTROLLER_STATES: usize = 14;

/// The controller's integrated states: auxiliary system, input filter, reference models
/// (over `f64`, or dual numbers for the Jacobians of [`crate::cosim::ControllerUnit::jacobian`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerState<D = f64> {
    /// Auxiliary system output x^ (eq. 8).
    pub x_hat: Vector3<D>,
    /// LOE estimate sigma^ (eq. 9).
    pub sigma_hat: Vector3<D>,
    /// Adaptive sliding gain m (eq. 11).
    pub m: D,
    /// Filtered input u_n (eq. 19).
    pub u_n: Vector3<D>,
    /// Reference model state (eq. 5).
    pub reference: ReferenceState<D>,
}

impl Add for ControllerState {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self {
            x_hat: self.x_hat + o.x_hat,
            sigma_hat: self.sigma_hat + o.sigma_hat,
            m: self.m + o.m,
            u_n: self.u_n + o.u_n,
            reference: self.reference + o.reference,
        }
    }
}

impl Mul<f64> for ControllerState {
    type Output = Self;
    #[inline]
    fn mul(self, k: f64) -> Self {
        Self {
            x_hat: self.x_hat * k,
            sigma_hat: self.sigma_hat * k,
            m: self.m * k,
            u_n: self.u_n * k,
            reference: self.reference * k,
        }
    }
}

impl ControllerState {
    /// Whether every state is a finite number.
    pub fn is_finite(&self) -> bool {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        finite(self.x_hat.as_slice())
            && finite(self.sigma_hat.as_slice())
            && self.m.is_finite()
            && finite(self.u_n.as_slice())
            && finite(self.reference.as_slice())
    }

    /// The states in the order x_hat, sigma_hat, m, u_n, reference (for FMU state serialization).
    pub fn to_vector(&self) -> SVector<f64, CONTROLLER_STATES> {
        let mut v = SVector::<f64, CONTROLLER_STATES>::zeros();
        v.fixed_rows_mut::<3>(0).copy_from(&self.x_hat);
        v.fixed_rows_mut::<3>(3).copy_from(&self.sigma_hat);
        v[6] = self.m;
        v.fixed_rows_mut::<3>(7).copy_from(&self.u_n);
        v.fixed_rows_mut::<4>(10).copy_from(&self.reference);
        v
    }

    /// The states of a vector in the order of [`ControllerState::to_vector`].
    pub fn from_vector(v: &SVector<f64, CONTROLLER_STATES>) -> Self {
        ControllerState::from_vector_over(v)
    }
}

impl<D: LoopScalar> ControllerState<D> {
    /// [`ControllerState::to_vector`] over any [`LoopScalar`].
    pub fn to_vector_over(&self) -> SVector<D, CONTROLLER_STATES> {
        let mut v = SVector::<D, CONTROLLER_STATES>::from_element(D::from(0.0));
        v.fixed_rows_mut::<3>(0).copy_from(&self.x_hat);
        v.fixed_rows_mut::<3>(3).copy_from(&self.sigma_hat);
        v[6] = self.m;
        v.fixed_rows_mut::<3>(7).copy_from(&self.u_n);
        v.fixed_rows_mut::<4>(10).copy_from(&self.reference);
        v
    }

    /// [`ControllerState::from_vector`] over any [`LoopScalar`].
    pub fn from_vector_over(v: &SVector<D, CONTROLLER_STATES>) -> Self {
        Self {
            x_hat: v.fixed_rows::<3>(0).into(),
            sigma_hat: v.fixed_rows::<3>(3).into(),
            m: v[6],
            u_n: v.fixed_rows::<3>(7).into(),
            reference: v.fixed_rows::<4>(10).into(),
        }
    }

    /// The real parts.
    pub fn re(&self) -> ControllerState {
        ControllerState {
            x_hat: re(&self.x_hat),
            sigma_hat: re(&self.sigma_hat),
            m: self.m.re(),
            u_n: re(&self.u_n),
            reference: self.reference.map(|v| v.re()),
        }
    }
}

/// `Fd^+ rhs`: with as many inputs as states the generalized inverse of Remark 4 is
/// the inverse, which must exist; a numerically singular `Fd` is reported.
#[inline(always)]
fn inverse_solve<D: LoopScalar>(fd: &Matrix3<D>, rhs: &Vector3<D>) -> Result<Vector3<D>, &'static str> {
    // The rows of the inverse of [c0 c1 c2] are (c1 x c2, c2 x c0, c0 x c1) / det.
    let (c0, c1, c2) = (fd.column(0), fd.column(1), fd.column(2));
    let rows = [c1.cross(&c2), c2.cross(&c0), c0.cross(&c1)];
    let det = c0.dot(&rows[0]);
    // Hadamard ratio |det| / prod ||c_i||: scale-free, 0 for a singular matrix.
    let norm_sq = |c: nalgebra::MatrixView3x1<D>| norm_squared(&c.into_owned()).re();
    let scale_sq = norm_sq(c0) * norm_sq(c1) * norm_sq(c2);
    let det_re = det.re();
    if !det_re.is_finite() || det_re * det_re <= 1e-24 * scale_sq {
        return Err("dF/du is singular: the reconfigurable controller cannot invert the plant");
    }
    Ok(Vector3::new(rows[0].dot(rhs), rows[1].dot(rhs), rows[2].dot(rhs)) / det)
}

/// What the law (eq. 21) and the controller's rates share at one `(x, s, r)`.
struct Shared<D> {
    /// The reference models' rates for the governed reference.
    reference_rates: ReferenceState<D>,
    /// FTC: the auxiliary system's terms at `x~ = x^ - x` (none for the baseline).
    auxiliary: Option<AuxiliaryTerms<D>>,
}

/// Auxiliary system, reconfigurable (or baseline) law, input filter and reference models,
/// built on a model `P` of the plant.
#[derive(Debug, Clone)]
pub struct Controller<P> {
    plant: P,
    kind: ControllerKind,
    observer: AuxiliarySystem,
    reference: ReferenceModel,
    k: Vector3<f64>,
    zeta: f64,
    command_limits: bool,
    predict_measurement: bool,
    filtered_regressor: bool,
    /// With `gains.governor`, the gains the governor plans with.
    governor: Option<GovernorGains>,
}

impl<P: NonAffinePlant> Controller<P> {
    /// The controller of kind `kind` for `plant`, with the design's `gains`.
    pub fn new(plant: P, kind: ControllerKind, gains: &Gains) -> Self {
        Self {
            plant,
            kind,
            observer: AuxiliarySystem::new(gains),
            reference: ReferenceModel::new(gains.a_v),
            k: gains.k.into(),
            zeta: gains.zeta,
            command_limits: gains.command_limits,
            predict_measurement: gains.predict_measurement,
            filtered_regressor: gains.filtered_regressor,
            governor: gains.governor.then_some(GovernorGains { k: gains.k.into(), a_v: gains.a_v }),
        }
    }

    /// The reconfigurable controller (eq. 21) or the baseline.
    pub fn kind(&self) -> ControllerKind {
        self.kind
    }

    /// The plant model the law inverts (eq. 17).
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// The state at `x(0)`: `x^(0) = x(0)`, `x_m(0) = x(0)`, `u_n(0) = u_trim`.
    pub fn initial_state(&self, x0: &Vector3<f64>, u_trim: &Vector3<f64>, gains: &Gains) -> ControllerState {
        let sigma_hat = match self.kind {
            ControllerKind::Ftc => gains.sigma_hat0.into(),
            ControllerKind::Baseline => Vector3::repeat(1.0),
        };
        ControllerState { x_hat: *x0, sigma_hat, m: gains.m0, u_n: *u_trim, reference: ReferenceModel::initial(x0) }
    }

    /// The commands the reference models follow at `s` with the measurement `x` for the
    /// mission's `r`: `r` itself, or the governed `r_gov` with `gains.governor` ([`crate::governor`]).
    pub fn governed(&self, x: &Vector3<f64>, s: &ControllerState, r: &Vector3<f64>) -> Vector3<f64> {
        match &self.governor {
            Some(g) => {
                let governed = self.plant.govern(&g.k, g.a_v, &s.reference, &self.estimate(x, s), &s.sigma_hat, r);
                governed.unwrap_or(*r)
            }
            None => *r,
        }
    }

    /// [`Self::governed`] over any [`LoopScalar`]. The governor is differentiated as
    /// passing its commands through (exact wherever the mission is feasible, where it passes
    /// them bit for bit); where it bounds a command its envelope's partials are left out.
    pub fn governed_over<D: LoopScalar>(&self, x: &Vector3<D>, s: &ControllerState<D>, r: &Vector3<D>) -> Vector3<D> {
        match &self.governor {
            Some(_) => {
                let governed = self.governed(&re(x), &s.re(), &re(r));
                r.zip_map(&governed, |v, g| if v.re() == g { v } else { D::from(g) })
            }
            None => *r,
        }
    }

    /// The control `u` of eq. (21) (or of the baseline) at measured state `x` and the
    /// mission's reference `r`, over `f64` or dual numbers ([`crate::cosim::ControllerUnit::jacobian`]; with command
    /// limits, a limited channel has the one-sided derivative of [`crate::plant::limit`]).
    pub fn control<D: LoopScalar>(
        &self,
        x: &Vector3<D>,
        s: &ControllerState<D>,
        r: &Vector3<D>,
    ) -> Result<Vector3<D>, &'static str> {
        if let Some(reason) = self.plant.singular_state(&re(x)) {
            return Err(reason);
        }
        self.control_given(x, s, &self.shared(x, s, r))
    }

    /// [`Self::control`] and [`Self::rates`] with the command `u` it returns, at one
    /// `(x, s, r)`: what the two share (the governed reference and the reference models'
    /// rates, the auxiliary system's `A x~` and `nu`) computed once, the same bits.
    #[inline(always)]
    pub fn control_and_rates<D: LoopScalar>(
        &self,
        x: &Vector3<D>,
        s: &ControllerState<D>,
        r: &Vector3<D>,
    ) -> Result<(Vector3<D>, ControllerState<D>), &'static str> {
        if let Some(reason) = self.plant.singular_state(&re(x)) {
            return Err(reason);
        }
        let shared = self.shared(x, s, r);
        let u = self.control_given(x, s, &shared)?;
        Ok((u, self.rates_given(x, &u, s, &shared)))
    }

    /// The terms of [`Self::control`] and [`Self::rates`] at `(x, s, r)` that depend on neither `u`.
    #[inline(always)]
    fn shared<D: LoopScalar>(&self, x: &Vector3<D>, s: &ControllerState<D>, r: &Vector3<D>) -> Shared<D> {
        let r = self.governed_over(x, s, r);
        let reference_rates = self.reference.rates(&s.reference, &r);
        let auxiliary = match self.kind {
            ControllerKind::Ftc => Some(self.observer.shared(&(s.x_hat - x), s.m)),
            ControllerKind::Baseline => None,
        };
        Shared { reference_rates, auxiliary }
    }

    #[inline(always)]
    fn control_given<D: LoopScalar>(
        &self,
        x: &Vector3<D>,
        s: &ControllerState<D>,
        shared: &Shared<D>,
    ) -> Result<Vector3<D>, &'static str> {
        let (f_n, fd) = D::f_and_jacobian_u(&self.plant, x, &s.u_n, &s.sigma_hat);
        let fn_term = f_n - fd * s.u_n;
        let x_m = ReferenceModel::output(&s.reference);
        let x_m_rate = ReferenceModel::output_rate(&shared.reference_rates);
        let bracket = match &shared.auxiliary {
            Some(aux) => {
                let e_hat = s.x_hat - x_m;
                aux.a_x_tilde + fn_term + aux.nu + e_hat.zip_map(&self.k, |e, k| e * k) - x_m_rate
            }
            None => fn_term + (x - x_m).zip_map(&self.k, |e, k| e * k) - x_m_rate,
        };
        let u = -inverse_solve(&fd, &bracket)?;
        Ok(if self.command_limits { limit(&self.plant, &u) } else { u })
    }

    /// Time derivative of the controller state with measured `x`, applied command `u`, reference `r`.
    /// With command limits, `u` is taken as the actuators deliver it (limited), so that the
    /// input filter cannot wind up and the auxiliary system learns from what acted.
    pub fn rates<D: LoopScalar>(
        &self,
        x: &Vector3<D>,
        u: &Vector3<D>,
        s: &ControllerState<D>,
        r: &Vector3<D>,
    ) -> ControllerState<D> {
        self.rates_given(x, u, s, &self.shared(x, s, r))
    }

    #[inline(always)]
    fn rates_given<D: LoopScalar>(
        &self,
        x: &Vector3<D>,
        u: &Vector3<D>,
        s: &ControllerState<D>,
        shared: &Shared<D>,
    ) -> ControllerState<D> {
        let delivered;
        let u = if self.command_limits {
            delivered = limit(&self.plant, u);
            &delivered
        } else {
            u
        };
        let (x_hat, sigma_hat, m) = match &shared.auxiliary {
            Some(aux) => {
                let u_g1 = if self.filtered_regressor { &s.u_n } else { u };
                let o = self.observer.rates_given(&self.plant, x, u, u_g1, &s.x_hat, &s.sigma_hat, s.m, aux);
                (o.x_hat, o.sigma_hat, o.m)
            }
            None => {
                let zero = D::from(0.0);
                (Vector3::from_element(zero), Vector3::from_element(zero), zero)
            }
        };
        ControllerState {
            x_hat,
            sigma_hat,
            m,
            u_n: (u - s.u_n) * D::from(self.zeta),
            reference: shared.reference_rates,
        }
    }

    /// The rate at which a sampled loop extrapolates a measurement `x` held over a
    /// communication step with control `u`: the model's `f(x, u, sigma^)` when the gains ask
    /// for prediction (FTC only), else zero (the measurement is held).
    pub fn measurement_rate(&self, x: &Vector3<f64>, u: &Vector3<f64>, s: &ControllerState) -> Vector3<f64> {
        if self.predict_measurement && self.kind == ControllerKind::Ftc {
            let u = if self.command_limits { self.plant.limit(u) } else { *u };
            self.plant.f(x, &u, &s.sigma_hat)
        } else {
            Vector3::zeros()
        }
    }

    /// The loop's stiff linear part at measured state `x` and state `s`, for the exponential
    /// integrator ([`crate::exponential::LinearPart`]), as rates of `x - x^` (in place of
    /// `x`) and of the controller's state: the law (eq. 21) makes `x^'` follow
    /// `x_m' - K e^`, so `x - x^ = -x~` relaxes at the auxiliary system's rates
    /// ([`AuxiliarySystem::relaxation`], FTC only), and the input filter at `-zeta`
    /// (eq. 19); the other components have none but for the pair `((x - x^)_V, sigma^_T)`
    /// of [`AuxiliarySystem::thrust_adaptation`] (FTC only; `g1` at `u_n`).
    pub fn linear_part(
        &self,
        x: &Vector3<f64>,
        s: &ControllerState,
    ) -> (Vector3<f64>, ControllerState, Option<Matrix2<f64>>) {
        let zero = Vector3::zeros();
        let u_n = Vector3::repeat(-self.zeta);
        let c = ControllerState { x_hat: zero, sigma_hat: zero, m: 0.0, u_n, reference: ReferenceState::zeros() };
        match self.kind {
            ControllerKind::Ftc => {
                let relaxation = self.observer.relaxation(&(s.x_hat - x), s.m);
                let (_, g1) = f64::f_and_jacobian_sigma(&self.plant, x, &s.u_n, &s.sigma_hat);
                (relaxation, c, self.observer.thrust_adaptation(relaxation[0], g1[(0, 0)], s.sigma_hat[0]))
            }
            ControllerKind::Baseline => (zero, c, None),
        }
    }

    /// Applies the projection of eq. (9) (and the optional bound on m) after a step.
    pub fn project(&self, s: &mut ControllerState) {
        self.observer.project(&mut s.sigma_hat, &mut s.m);
    }

    /// What the auxiliary system estimates the plant state to be: `x^`, or `x` itself
    /// for the baseline, which has no auxiliary system.
    pub fn estimate(&self, x: &Vector3<f64>, s: &ControllerState) -> Vector3<f64> {
        match self.kind {
            ControllerKind::Ftc => s.x_hat,
            ControllerKind::Baseline => *x,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::Plant;
    use crate::uav::{Uav, UavParams};

    #[test]
    fn law_imposes_the_estimated_error_dynamics() {
        // With u_n = u the linearisation is exact, so x^' - x_m' = -K e^ (eq. 23 with the sign fixed).
        let uav = Uav::new(UavParams::default());
        let gains = Gains::default();
        let ctrl = Controller::new(uav.clone(), ControllerKind::Ftc, &gains);
        let x = Vector3::new(301.0, 0.01, 0.02);
        let mut s = ctrl.initial_state(&Vector3::new(300.0, 0.0, 0.0), &uav.trim(&x), &gains);
        s.x_hat = Vector3::new(300.5, 0.012, 0.019);
        s.reference = nalgebra::Vector4::new(300.0, 0.0, 0.0, 0.0);
        let r = Vector3::new(300.0, 0.05, 0.3);
        // Iterate u_n towards the fixed point u = u_n so that O(.) of eq. (18) vanishes.
        for _ in 0..50 {
            s.u_n = ctrl.control(&x, &s, &r).unwrap();
        }
        let u = ctrl.control(&x, &s, &r).unwrap();
        let rates = ctrl.rates(&x, &u, &s, &r);
        let e_hat = s.x_hat - ReferenceModel::output(&s.reference);
        let e_hat_rate = rates.x_hat - ReferenceModel::output_rate(&rates.reference);
        assert!((e_hat_rate + e_hat).norm() < 1e-8, "e^' = {e_hat_rate}, e^ = {e_hat}");
    }

    #[test]
    fn state_vector_round_trip() {
        let s = ControllerState {
            x_hat: Vector3::new(1.0, 2.0, 3.0),
            sigma_hat: Vector3::new(4.0, 5.0, 6.0),
            m: 7.0,
            u_n: Vector3::new(8.0, 9.0, 10.0),
            reference: nalgebra::Vector4::new(11.0, 12.0, 13.0, 14.0),
        };
        assert_eq!(ControllerState::from_vector(&s.to_vector()), s);
        assert_eq!(s.to_vector()[13], 14.0);
    }

    #[test]
    fn inverse_solve_inverts() {
        let a = Matrix3::new(2.0, -1.0, 0.5, 0.3, 4.0, -2.0, 1.0, 0.2, 3.0);
        let b = Vector3::new(1.0, -2.0, 0.7);
        let x = inverse_solve(&a, &b).unwrap();
        assert!((a * x - b).norm() < 1e-12);
        let singular = Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0);
        assert!(inverse_solve(&singular, &b).is_err());
    }

    #[test]
    fn singular_jacobian_is_reported() {
        let uav = Uav::new(UavParams::default());
        let gains = Gains::default();
        let ctrl = Controller::new(uav.clone(), ControllerKind::Ftc, &gains);
        let x = Vector3::new(300.0, 0.0, 0.0);
        let mut s = ctrl.initial_state(&x, &uav.trim(&x), &gains);
        s.u_n[1] = 0.0; // n = 0: the bank angle has no effect, dF/du loses rank
        let err = ctrl.control(&x, &s, &Vector3::new(300.0, 0.0, 0.0)).unwrap_err();
        assert!(err.contains("singular"));
    }
}

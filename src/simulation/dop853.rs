//! Hairer's DOP853: an explicit Runge-Kutta pair of order 8 with a combined 5th/3rd-order
//! error estimate and a dense output of order 7, for the continuous closed loop whose
//! steps, at the accuracy of `tests/dopri5.rs`, are limited by the local error (near 1e-8
//! relative on `V`) rather than by stability: the higher order takes longer steps at the
//! same tolerance (and its real stability interval, about 6 / |lambda|, is twice dopri5's).
//!
//! Twelve evaluations of `f` per step tried (the thirteenth, `f(t + h, y1)`, is the next
//! step's first); the dense output takes three more, only for a step an output sample
//! falls inside ([`Dop853::complete`]). The coefficients, the error norm (Hairer's
//! `err5^2 / sqrt(err5^2 + 0.01 err3^2)`) and the controller (`safe = 0.9`, step factor in
//! `[1/3, 6]`, `beta = 0`) follow Hairer, Norsett & Wanner, *Solving Ordinary Differential
//! Equations I*, section II.10 and the `DOP853` code. The crate `ode_solvers` (0.6) was
//! tried: its DOP853 integrates one interval to its end (no stop and restart with a state
//! the engine projected), allocates its stages on every step and evaluates stage 12 at
//! `t` instead of `t + h` (right only for autonomous systems); this stepper is written for
//! the driver of [`crate::adaptive`] instead.

use crate::adaptive::{initial_step, Components, Control, Dense, Method, Rhs, SolverStats, Start, Tolerances};
use crate::rk4::OdeState;

use tableau::{A, B, BHH, C, D, E5};

/// `a_ij` of the triangle (`i` in `2..=16`, `j` in `1..i`).
const fn a(i: usize, j: usize) -> f64 {
    A[(i - 2) * (i - 1) / 2 + j - 1]
}

/// `y + h sum_j coef_j k_j` over the stages with a nonzero coefficient.
#[inline]
fn combine<Y: OdeState>(y: &Y, h: f64, k: &[Y], coef: impl Fn(usize) -> f64) -> Y {
    let mut sum = *y;
    for (j, kj) in k.iter().enumerate() {
        let c = coef(j + 1);
        if c != 0.0 {
            sum = sum + *kj * (h * c);
        }
    }
    sum
}

/// One accepted step `[t0, t1]`: the twelve stages and the FSAL thirteenth, and the dense
/// output's coefficients once [`Dop853::complete`] has computed them.
#[derive(Debug, Clone, Copy)]
pub struct Step<Y> {
    /// The step's start (s).
    pub t0: f64,
    /// The step's end (s).
    pub t1: f64,
    /// The state at `t1`.
    pub y1: Y,
    h: f64,
    y0: Y,
    /// `k_1 .. k_13`.
    k: [Y; 13],
    /// `rcont_1 .. rcont_8` of the `DOP853` code.
    r: Option<[Y; 8]>,
}

impl<Y: OdeState> Dense<Y> for Step<Y> {
    fn end(&self) -> (f64, Y) {
        (self.t1, self.y1)
    }

    /// Seventh order, after [`Dop853::complete`]; the end state at `t1`.
    fn at(&self, t: f64) -> Y {
        if t >= self.t1 {
            return self.y1;
        }
        let r = self.r.expect("Dop853::complete before the dense output");
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        let conpar = r[4] + (r[5] + (r[6] + r[7] * s) * s1) * s;
        r[0] + (r[1] + (r[2] + (r[3] + conpar * s1) * s) * s1) * s
    }
}

/// Hairer's PI controller of DOP853 (`beta = 0`: an elementary controller of exponent 1/8); a
/// second rejection in a row sized by the error's observed order.
const CONTROL: Control =
    Control::Pi { exponent: 1.0 / 8.0, beta: 0.0, max_growth: 6.0, max_shrink: 1.0 / 0.333, observed_order: true };

/// The stepper (stateless: the driver keeps the state).
#[derive(Debug, Clone, Copy, Default)]
pub struct Dop853;

impl Dop853 {
    /// The dense output of `step`: three more evaluations of `f` (counted in `stats`).
    pub fn complete<Y: OdeState, S: Rhs<Y> + ?Sized>(
        sys: &S,
        step: &mut Step<Y>,
        stats: &mut SolverStats,
    ) -> Result<(), &'static str> {
        if step.r.is_some() {
            return Ok(());
        }
        let (y, h, t) = (step.y0, step.h, step.t0);
        let mut k = [y * 0.0; 16];
        k[..13].copy_from_slice(&step.k);
        for i in 14..=16 {
            let yi = combine(&y, h, &k[..i - 1], |j| a(i, j));
            k[i - 1] = sys.rates(t + C[i - 1] * h, &yi)?;
        }
        stats.rhs_evaluations += 3;
        let ydiff = step.y1 + y * -1.0;
        let bspl = k[0] * h + ydiff * -1.0;
        let mut r = [y, ydiff, bspl, ydiff + k[12] * -h + bspl * -1.0, y, y, y, y];
        for (ri, d) in r[4..].iter_mut().zip(&D) {
            *ri = combine(&(y * 0.0), h, &k, |j| d[j - 1]);
        }
        step.r = Some(r);
        Ok(())
    }
}

impl<Y: Components, S: Rhs<Y> + ?Sized> Method<Y, S> for Dop853 {
    type Step = Step<Y>;

    fn name(&self) -> &'static str {
        "dop853"
    }

    fn control(&self) -> Control {
        CONTROL
    }

    fn initial_step(&self, sys: &S, at: &Start<Y>, tol: &Tolerances, h_max: f64, stats: &mut SolverStats) -> f64 {
        initial_step(sys, at, tol, h_max, 8.0, stats)
    }

    fn complete(&self, sys: &S, step: &mut Step<Y>, stats: &mut SolverStats) -> Result<(), &'static str> {
        Dop853::complete(sys, step, stats)
    }

    /// The twelve stages of a step of size `h`, `f(t1, y1)` and Hairer's error norm.
    fn trial(
        &mut self,
        sys: &S,
        at: &Start<Y>,
        h: f64,
        t1: f64,
        tol: &Tolerances,
        stats: &mut SolverStats,
    ) -> Option<(Step<Y>, Y, f64)> {
        stats.rhs_evaluations += 12;
        let (t, y) = (at.t, at.y);
        let mut k = [at.dy; 13];
        for i in 2..=12 {
            let yi = combine(&y, h, &k[..i - 1], |j| a(i, j));
            k[i - 1] = sys.rates(t + C[i - 1] * h, &yi).ok()?;
        }
        let y1 = combine(&y, h, &k[..12], |j| B[j - 1]);
        k[12] = sys.rates(t1, &y1).ok()?;
        let zero = y * 0.0;
        let err5 = combine(&zero, 1.0, &k[..12], |j| E5[j - 1]);
        let weights = combine(&zero, 1.0, &k[..12], |j| B[j - 1]);
        let err3 = weights + (k[0] * BHH[0] + k[8] * BHH[1] + k[11] * BHH[2]) * -1.0;
        // Hairer's norm: h err5^2 / sqrt(n (err5^2 + 0.01 err3^2)), the sums scaled as dopri5's.
        let n = y.components().as_ref().len() as f64;
        let (e5, e3) = (tol.error_norm(&y, &y1, &err5).powi(2) * n, tol.error_norm(&y, &y1, &err3).powi(2) * n);
        let deno = if e5 + 0.01 * e3 > 0.0 { e5 + 0.01 * e3 } else { 1.0 };
        let err = h.abs() * e5 / (deno * n).sqrt();
        Some((Step { t0: t, t1, y1, h, y0: y, k, r: None }, k[12], err))
    }
}

// Coefficients of Hairer's DOP853 (Hairer, Norsett & Wanner, *Solving ODEs I*, section II.10),
// as published (to the nearest f64).
#[allow(clippy::excessive_precision)]
mod tableau {
    /// Nodes `c_1..c_16` (stage 12 and the FSAL stage 13 at `t + h`).
    pub const C: [f64; 16] = [
        0.0,
        0.05260015195876773,
        0.0789002279381516,
        0.1183503419072274,
        0.2816496580927726,
        0.3333333333333333,
        0.25,
        0.3076923076923077,
        0.6512820512820513,
        0.6,
        0.8571428571428571,
        1.0,
        1.0,
        0.1,
        0.2,
        0.7777777777777778,
    ];
    /// `a_ij`, row `i` (`2..=16`) of `i - 1` entries, as one triangle.
    pub const A: [f64; 120] = [
        0.05260015195876773,
        0.0197250569845379,
        0.0591751709536137,
        0.02958758547680685,
        0.0,
        0.08876275643042054,
        0.2413651341592667,
        0.0,
        -0.8845494793282861,
        0.924834003261792,
        0.037037037037037035,
        0.0,
        0.0,
        0.17082860872947386,
        0.12546768756682242,
        0.037109375,
        0.0,
        0.0,
        0.17025221101954405,
        0.06021653898045596,
        -0.017578125,
        0.03709200011850479,
        0.0,
        0.0,
        0.17038392571223998,
        0.10726203044637328,
        -0.015319437748624402,
        0.008273789163814023,
        0.6241109587160757,
        0.0,
        0.0,
        -3.3608926294469414,
        -0.868219346841726,
        27.59209969944671,
        20.154067550477894,
        -43.48988418106996,
        0.47766253643826434,
        0.0,
        0.0,
        -2.4881146199716677,
        -0.590290826836843,
        21.230051448181193,
        15.279233632882423,
        -33.28821096898486,
        -0.020331201708508627,
        -0.9371424300859873,
        0.0,
        0.0,
        5.186372428844064,
        1.0914373489967295,
        -8.149787010746927,
        -18.52006565999696,
        22.739487099350505,
        2.4936055526796523,
        -3.0467644718982196,
        2.273310147516538,
        0.0,
        0.0,
        -10.53449546673725,
        -2.0008720582248625,
        -17.9589318631188,
        27.94888452941996,
        -2.8589982771350235,
        -8.87285693353063,
        12.360567175794303,
        0.6433927460157636,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.056167502283047954,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.25350021021662483,
        -0.2462390374708025,
        -0.12419142326381637,
        0.15329179827876568,
        0.00820105229563469,
        0.007567897660545699,
        -0.008298,
        0.03183464816350214,
        0.0,
        0.0,
        0.0,
        0.0,
        0.028300909672366776,
        0.053541988307438566,
        -0.05492374857139099,
        0.0,
        0.0,
        -0.00010834732869724932,
        0.0003825710908356584,
        -0.00034046500868740456,
        0.1413124436746325,
        -0.42889630158379194,
        0.0,
        0.0,
        0.0,
        0.0,
        -4.697621415361164,
        7.683421196062599,
        4.06898981839711,
        0.3567271874552811,
        0.0,
        0.0,
        0.0,
        -0.0013990241651590145,
        2.9475147891527724,
        -9.15095847217987,
    ];
    /// Weights of the eighth-order solution over stages 1..=12.
    pub const B: [f64; 12] = [
        0.054293734116568765,
        0.0,
        0.0,
        0.0,
        0.0,
        4.450312892752409,
        1.8915178993145003,
        -5.801203960010585,
        0.3111643669578199,
        -0.1521609496625161,
        0.20136540080403034,
        0.04471061572777259,
    ];
    /// Fifth-order error estimate over stages 1..=12.
    pub const E5: [f64; 12] = [
        0.01312004499419488,
        0.0,
        0.0,
        0.0,
        0.0,
        -1.2251564463762044,
        -0.4957589496572502,
        1.6643771824549864,
        -0.35032884874997366,
        0.3341791187130175,
        0.08192320648511571,
        -0.022355307863886294,
    ];
    /// Third-order error estimate: `B - bhh_1 k1 - bhh_2 k9 - bhh_3 k12`.
    pub const BHH: [f64; 3] = [0.2440944881889764, 0.7338466882816118, 0.022058823529411766];
    /// Dense output of order 7 over stages 1..=16 (rows 4..=7 of the code).
    pub const D: [[f64; 16]; 4] = [
        [
            -8.428938276109013,
            0.0,
            0.0,
            0.0,
            0.0,
            0.5667149535193777,
            -3.0689499459498917,
            2.38466765651207,
            2.117034582445028,
            -0.871391583777973,
            2.2404374302607883,
            0.6315787787694688,
            -0.08899033645133331,
            18.148505520854727,
            -9.194632392478356,
            -4.436036387594894,
        ],
        [
            10.427508642579134,
            0.0,
            0.0,
            0.0,
            0.0,
            242.28349177525817,
            165.20045171727028,
            -374.5467547226902,
            -22.113666853125306,
            7.733432668472264,
            -30.674084731089398,
            -9.332130526430229,
            15.697238121770845,
            -31.139403219565178,
            -9.35292435884448,
            35.81684148639408,
        ],
        [
            19.985053242002433,
            0.0,
            0.0,
            0.0,
            0.0,
            -387.0373087493518,
            -189.17813819516758,
            527.8081592054236,
            -11.57390253995963,
            6.8812326946963,
            -1.0006050966910838,
            0.7777137798053443,
            -2.778205752353508,
            -60.19669523126412,
            84.32040550667716,
            11.99229113618279,
        ],
        [
            -25.69393346270375,
            0.0,
            0.0,
            0.0,
            0.0,
            -154.18974869023643,
            -231.5293791760455,
            357.6391179106141,
            93.40532418362432,
            -37.45832313645163,
            104.0996495089623,
            29.8402934266605,
            -43.53345659001114,
            96.32455395918828,
            -39.17726167561544,
            -149.72683625798564,
        ],
    ];
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adaptive::Integrator;
    use nalgebra::Vector2;

    /// The harmonic oscillator `y'' = -y` from (1, 0) to t = 10 at `rtol`: the final error,
    /// the largest dense-output error at the steps' midpoints, the stats.
    fn oscillator(rtol: f64) -> (f64, f64, SolverStats) {
        let f = |_t: f64, y: &Vector2<f64>| Ok(Vector2::new(y[1], -y[0]));
        let tol = Tolerances { rtol, atol: rtol };
        let mut s = Integrator::new(Dop853, &f, 0.0, Vector2::new(1.0, 0.0), tol, 10.0, 100_000).unwrap();
        let mut dense: f64 = 0.0;
        while s.time() < 10.0 {
            let mut step = s.step(&f, 10.0).unwrap();
            s.complete(&f, &mut step).unwrap();
            let mid = 0.5 * (step.t0 + step.t1);
            dense = dense.max((step.at(mid)[0] - mid.cos()).abs());
        }
        let y = s.state();
        (((y[0] - 10f64.cos()).powi(2) + (y[1] + 10f64.sin()).powi(2)).sqrt(), dense, s.stats)
    }

    #[test]
    fn error_follows_the_tolerance_with_eighth_order_steps() {
        let (e6, d6, s6) = oscillator(1e-6);
        let (e10, d10, s10) = oscillator(1e-10);
        assert!(e6 < 1e-4 && e10 < 1e-8 && e10 < e6 / 1000.0, "errors {e6} {e10}");
        // Steps grow like tol^(-1/8): 10^4 tighter is about 3.2x the steps (dopri5: 6.3x).
        let ratio = s10.accepted as f64 / s6.accepted as f64;
        assert!((2.0..4.5).contains(&ratio), "steps {} -> {}", s6.accepted, s10.accepted);
        assert!(d6 < 1e-4 && d10 < 1e-8, "dense output errors {d6} {d10}");
        // Twelve evaluations per step tried, three per dense output, two to start.
        assert_eq!(s6.rhs_evaluations, 2 + 12 * (s6.accepted + s6.rejected) + 3 * s6.accepted);
    }

    #[test]
    fn non_autonomous_stages_take_their_times() {
        // y' = cos t: a stage at the wrong time (stage 12 at t, not t + h) breaks the order.
        let f = |t: f64, _y: &Vector2<f64>| Ok(Vector2::new(t.cos(), 0.0));
        let tol = Tolerances { rtol: 1e-9, atol: 1e-9 };
        let mut s = Integrator::new(Dop853, &f, 0.0, Vector2::zeros(), tol, 10.0, 10_000).unwrap();
        while s.time() < 5.0 {
            s.step(&f, 5.0).unwrap();
        }
        assert!((s.state()[0] - 5f64.sin()).abs() < 1e-8, "{}", s.state()[0]);
        assert!(s.stats.accepted < 40, "{:?}", s.stats);
    }
}

//! The closed loop of eq. (8)-(21) and (26) written out by hand: the paper scenario as a
//! plain RK4 loop with hand-derived Jacobians, fixed-size arrays, no recording. The
//! yardstick of `ftc`'s engine: `hand_written/*` of `benches/scenario.rs` and, as a whole
//! process, `examples/bare_rk4.rs` (`benches/process_ratio.sh`).

type V3 = [f64; 3];
const C11: f64 = -0.5 * 1.2251 * 9.81 * 37.16 * 0.02 / 14515.0;
const C12: f64 = -2.0 * 0.1 * 9.81 * 14515.0 / (1.2251 * 37.16);
const G: f64 = 9.81;
const C14: f64 = G / 14515.0;
const P: V3 = [0.3, 1800.0, 2000.0];

/// f and the Jacobians df/du, df/dsigma of eq. (26).
fn f_jac(x: &V3, u: &V3, s: &V3) -> (V3, [V3; 3], [V3; 3]) {
    let (v, cg, sg) = (x[0], x[1].cos(), x[1].sin());
    let (sm, cm) = (s[2] * u[2]).sin_cos();
    let load = s[1] * u[1];
    let f = [
        C11 * v * v + C12 * load * load / (v * v) + -G * sg + C14 * s[0] * u[0],
        (-G * cg + G * load * cm) / v,
        G * load * sm / (v * cg),
    ];
    let du = [
        [C14 * s[0], 2.0 * C12 * s[1] * load / (v * v), 0.0],
        [0.0, G * s[1] * cm / v, -G * load * s[2] * sm / v],
        [0.0, G * s[1] * sm / (v * cg), G * load * s[2] * cm / (v * cg)],
    ];
    let ds = [
        [C14 * u[0], 2.0 * C12 * u[1] * load / (v * v), 0.0],
        [0.0, G * u[1] * cm / v, -G * load * u[2] * sm / v],
        [0.0, G * u[1] * sm / (v * cg), G * load * u[2] * cm / (v * cg)],
    ];
    (f, du, ds)
}

fn solve(a: &[V3; 3], b: &V3) -> V3 {
    let det = |m: &[V3; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    let mut out = [0.0; 3];
    for (j, o) in out.iter_mut().enumerate() {
        let mut m = *a;
        for i in 0..3 {
            m[i][j] = b[i];
        }
        *o = det(&m) / d;
    }
    out
}

fn profiles(t: f64) -> (V3, V3, V3) {
    let st = if t <= 10.0 {
        1.0
    } else if t <= 30.0 {
        1.5 * (2.6 / 3.0 - 0.02 * t)
    } else if t <= 50.0 {
        1.5 * (0.02 * t - 1.0 / 3.0)
    } else {
        1.0
    };
    let late = t > 20.0;
    let sigma = [st, if late { 0.6 } else { 1.0 }, if late { 0.8 } else { 1.0 }];
    let w = [0.2 * (2.0 * t).cos(), 0.0002 * t.sin(), 0.0002 * t.cos()];
    let rg = if t <= 15.0 {
        0.0
    } else if t <= 25.0 {
        0.5 * (t - 15.0)
    } else if t <= 35.0 {
        5.0
    } else if t <= 45.0 {
        0.5 * (45.0 - t)
    } else {
        0.0
    };
    let r = [300.0, rg.to_radians(), 30f64.to_radians() * (std::f64::consts::PI * t / 18.0).sin()];
    (sigma, w, r)
}

/// State: x(3) x^(3) sigma^(3) m u_n(3) V_m g_m gd_m chi_m.
fn rhs(t: f64, y: &[f64; 17]) -> [f64; 17] {
    let (sigma, w, r) = profiles(t);
    let x = [y[0], y[1], y[2]];
    let xh = [y[3], y[4], y[5]];
    let sh = [y[6], y[7], y[8]];
    let m = y[9];
    let un = [y[10], y[11], y[12]];
    let xt = [xh[0] - x[0], xh[1] - x[1], xh[2] - x[2]];
    let px = [P[0] * xt[0], P[1] * xt[1], P[2] * xt[2]];
    let pn = (px[0] * px[0] + px[1] * px[1] + px[2] * px[2]).sqrt();
    let nu = px.map(|p| -p * m / (pn + 5.0));
    let xm = [y[13], y[14], y[16]];
    let xmd = [-(y[13] - r[0]), y[15], -y[16] + r[2]];
    let gdd = -9.0 * y[14] - 6.0 * y[15] + 9.0 * r[1];
    let (fn_, fd, _) = f_jac(&x, &un, &sh);
    let mut bracket = [0.0; 3];
    for i in 0..3 {
        let fdun = fd[i][0] * un[0] + fd[i][1] * un[1] + fd[i][2] * un[2];
        bracket[i] = -2.0 * xt[i] + fn_[i] - fdun + nu[i] + (xh[i] - xm[i]) - xmd[i];
    }
    let u = solve(&fd, &bracket).map(|v| -v);
    let (fu, _, g1) = f_jac(&x, &u, &sh);
    let (fp, _, _) = f_jac(&x, &u, &sigma);
    let mut dy = [0.0; 17];
    for i in 0..3 {
        dy[i] = fp[i] + w[i];
        dy[3 + i] = -2.0 * xt[i] + fu[i] + nu[i];
        let grad = g1[0][i] * px[0] + g1[1][i] * px[1] + g1[2][i] * px[2];
        let rate = -4.0 * grad;
        dy[6 + i] = if (sh[i] <= 0.2 && rate < 0.0) || (sh[i] >= 1.2 && rate > 0.0) { 0.0 } else { rate };
        dy[10 + i] = 50.0 * (u[i] - un[i]);
    }
    dy[9] = 1000.0 * (xt[0] * xt[0] + xt[1] * xt[1] + xt[2] * xt[2]);
    dy[13] = xmd[0];
    dy[14] = y[15];
    dy[15] = gdd;
    dy[16] = xmd[2];
    dy
}

/// The paper scenario over 60 s at step `h`; returns the final state.
#[allow(dead_code)] // The criterion bench's alone.
pub fn run(h: f64) -> [f64; 17] {
    run_observed(h, |_, _| {})
}

/// The tracking metrics of `ftc`'s [`ftc::metrics::Metrics`] over e = x - x_m (x_m: the
/// reference models' output), pushed at every step as `ftc simulate` does.
#[derive(Debug, Clone, Copy, Default)]
pub struct TrackingMetrics {
    /// `sqrt(int e^2 dt / T)` (trapezoidal), per `[V, gamma, chi]`.
    pub rms: V3,
    pub max_abs: V3,
    /// Integral of |e| over time (trapezoidal).
    pub iae: V3,
}

/// [`run`] with the tracking metrics at every step (at `0, h, .., 60 s`, as `ftc`'s
/// closed-loop engine pushes them): the final state and the metrics.
pub fn run_with_metrics(h: f64) -> ([f64; 17], TrackingMetrics) {
    let mut m = TrackingMetrics::default();
    let (mut ise, mut last) = ([0.0; 3], None::<(f64, V3)>);
    let mut push = |t: f64, y: &[f64; 17]| {
        let abs = [(y[0] - y[13]).abs(), (y[1] - y[14]).abs(), (y[2] - y[16]).abs()];
        for (max, a) in m.max_abs.iter_mut().zip(abs) {
            *max = max.max(a);
        }
        if let Some((last_t, last_abs)) = last {
            let half_dt = 0.5 * (t - last_t);
            for i in 0..3 {
                m.iae[i] += (last_abs[i] + abs[i]) * half_dt;
                ise[i] += (last_abs[i] * last_abs[i] + abs[i] * abs[i]) * half_dt;
            }
        }
        last = Some((t, abs));
    };
    let y = run_observed(h, &mut push);
    m.rms = ise.map(|v| (v / 60.0).sqrt());
    (y, m)
}

/// The paper scenario over 60 s at step `h`, handing `observe` the state at every grid
/// time (the initial one, then after each step); returns the final state.
#[inline(always)]
fn run_observed(h: f64, mut observe: impl FnMut(f64, &[f64; 17])) -> [f64; 17] {
    let mut y = [0.0; 17];
    y[0] = 300.0;
    y[3] = 300.0;
    y[6..9].copy_from_slice(&[1.0; 3]);
    y[9] = 0.15;
    let trim = -(C11 * 300.0 * 300.0 + C12 / (300.0 * 300.0)) / C14;
    y[10..13].copy_from_slice(&[trim, 1.0, 0.0]);
    y[13] = 300.0;
    let steps = (60.0 / h).round() as usize;
    observe(0.0, &y);
    for k in 0..steps {
        let t = k as f64 * h;
        let axpy = |a: &[f64; 17], b: &[f64; 17], c: f64| std::array::from_fn::<f64, 17, _>(|i| a[i] + c * b[i]);
        let k1 = rhs(t, &y);
        let k2 = rhs(t + 0.5 * h, &axpy(&y, &k1, 0.5 * h));
        let k3 = rhs(t + 0.5 * h, &axpy(&y, &k2, 0.5 * h));
        let k4 = rhs(t + h, &axpy(&y, &k3, h));
        y = std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
        for s in &mut y[6..9] {
            *s = s.clamp(0.2, 1.2);
        }
        observe(if k + 1 == steps { 60.0 } else { (k + 1) as f64 * h }, &y);
    }
    y
}

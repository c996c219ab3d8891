//! Central differences for checking exact Jacobians (the core's units and loop, and the
//! FMUs' directional derivatives: `#[path]`-included by both test suites).

use nalgebra::{DMatrix, DVector};

/// Central differences of `f` at `at`, Richardson-extrapolated: for each entry, with the
/// increments `h_k = 10^-k max(|x_j|, 1)` (`k` = 1..8: below, the differences of the
/// rounded right-hand side plateau on values of their own), `R_k = (100 D(h_(k+1)) - D(h_k)) / 99` cancels the
/// `h^2` term of the central difference `D`; the `R_k` that agrees best with its successor
/// is taken (large increments against rounding, small against the curvature: the sliding term
/// of eq. 10 bends on the scale of `||P x~||`, which is small). With it, the differences' own
/// error estimate: how far it is from its successor.
pub fn central_differences(
    mut f: impl FnMut(&DVector<f64>) -> DVector<f64>,
    at: &DVector<f64>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let rows = f(at).len();
    let mut jac = DMatrix::zeros(rows, at.len());
    let mut spread = DMatrix::zeros(rows, at.len());
    for j in 0..at.len() {
        let central: Vec<DVector<f64>> = (1..=8)
            .map(|k| {
                let h = 10f64.powi(-k) * at[j].abs().max(1.0);
                let (mut plus, mut minus) = (at.clone(), at.clone());
                plus[j] += h;
                minus[j] -= h;
                (f(&plus) - f(&minus)) / (2.0 * h)
            })
            .collect();
        let extrapolated: Vec<DVector<f64>> = central.windows(2).map(|d| (&d[1] * 100.0 - &d[0]) / 99.0).collect();
        for i in 0..rows {
            let pairs = extrapolated.windows(2);
            let best = pairs.min_by(|a, b| (a[0][i] - a[1][i]).abs().total_cmp(&(b[0][i] - b[1][i]).abs())).unwrap();
            jac[(i, j)] = best[0][i];
            spread[(i, j)] = (best[0][i] - best[1][i]).abs();
        }
    }
    (jac, spread)
}

/// Every entry within `rel` relative of the differences' (beneath a floor of 1e-3 of the
/// row's largest entry, where the differences' rounding dominates), plus ten times the
/// differences' own error estimate. Returns the worst ratio.
pub fn assert_matches(
    exact: &DMatrix<f64>,
    (differences, spread): &(DMatrix<f64>, DMatrix<f64>),
    rel: f64,
    what: &str,
) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..exact.nrows() {
        let scale = differences.row(i).amax().max(exact.row(i).amax());
        for j in 0..exact.ncols() {
            let (a, b) = (exact[(i, j)], differences[(i, j)]);
            let tolerance = rel * b.abs().max(1e-3 * scale) + 10.0 * spread[(i, j)];
            let ratio = (a - b).abs() / tolerance.max(f64::MIN_POSITIVE);
            worst = worst.max(ratio);
            assert!(ratio <= 1.0, "{what}: entry ({i}, {j}) exact {a:e}, central differences {b:e}");
        }
    }
    worst
}

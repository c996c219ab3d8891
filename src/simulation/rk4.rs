//! The classic fourth-order Runge-Kutta step both closed-loop semantics use.

use std::ops::{Add, Mul};

/// A state RK4 can integrate: a vector space over `f64`.
pub trait OdeState: Copy + Add<Output = Self> + Mul<f64, Output = Self> {}

impl<T: Copy + Add<Output = T> + Mul<f64, Output = T>> OdeState for T {}

/// One RK4 step of `y' = f(t, y)` from `(t, y)` over `h`; an error from `f` ends the step.
#[inline]
pub fn step<Y: OdeState, E>(mut f: impl FnMut(f64, &Y) -> Result<Y, E>, t: f64, y: &Y, h: f64) -> Result<Y, E> {
    let k1 = f(t, y)?;
    step_from(f, t, y, &k1, h)
}

/// [`step`] with the first stage `k1 = f(t, y)` already evaluated by the caller.
#[inline]
pub fn step_from<Y: OdeState, E>(
    mut f: impl FnMut(f64, &Y) -> Result<Y, E>,
    t: f64,
    y: &Y,
    k1: &Y,
    h: f64,
) -> Result<Y, E> {
    let k2 = f(t + 0.5 * h, &(*y + *k1 * (0.5 * h)))?;
    let k3 = f(t + 0.5 * h, &(*y + k2 * (0.5 * h)))?;
    let k4 = f(t + h, &(*y + k3 * h))?;
    Ok(*y + (*k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0))
}

/// How an interval `h` is cut into equal sub-steps of at most `max_step`.
pub fn substeps(h: f64, max_step: f64) -> (usize, f64) {
    let n = ((h / max_step) - 1e-9).ceil().max(1.0) as usize;
    (n, h / n as f64)
}

/// Walks `[t0, t0 + h]` in RK4 sub-steps that end exactly on every breakpoint inside it:
/// between two breakpoints (or the ends) equal sub-steps of at most `max_step`
/// ([`substeps`]). `sub(t, t_first, hs, t_end)` takes one sub-step from `t` to `t_end`
/// (`t + hs`, the breakpoint or the end exactly); `t_first` is where its first stage reads
/// the exogenous signals: `t`, or just after `t` when a signal jumps at `t` (the value
/// after the jump, as a Model Exchange master sees it after the time event).
/// `next_breakpoint(unit, t)` is the first breakpoint strictly after `t`; both see the
/// unit being stepped. Returns the number of sub-steps.
pub fn for_each_substep<U, E>(
    unit: &mut U,
    t0: f64,
    h: f64,
    max_step: f64,
    next_breakpoint: impl Fn(&U, f64) -> Option<f64>,
    mut sub: impl FnMut(&mut U, f64, f64, f64, f64) -> Result<(), E>,
) -> Result<usize, E> {
    let end = t0 + h;
    let mut a = t0;
    let mut at_breakpoint = next_breakpoint(unit, t0.next_down()) == Some(t0);
    let mut count = 0;
    loop {
        let b = next_breakpoint(unit, a).filter(|&b| b < end).unwrap_or(end);
        let (n, hs) = substeps(b - a, max_step);
        for i in 0..n {
            let t = a + i as f64 * hs;
            let t_first = if i == 0 && at_breakpoint { t.next_up() } else { t };
            let t_end = if i + 1 == n { b } else { a + (i + 1) as f64 * hs };
            sub(unit, t, t_first, t_end - t, t_end)?;
        }
        count += n;
        if b >= end {
            return Ok(count);
        }
        a = b;
        at_breakpoint = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    #[test]
    fn fourth_order_on_exponential() {
        let f = |_t: f64, y: &SVector<f64, 1>| Ok::<_, ()>(-*y);
        let mut y = SVector::<f64, 1>::new(1.0);
        for k in 0..10 {
            y = step(f, k as f64 * 0.1, &y, 0.1).unwrap();
        }
        let err = (y[0] - (-1.0f64).exp()).abs();
        assert!(err < 1e-6 && err > 1e-9, "RK4 error {err}");
    }

    #[test]
    fn sub_steps_end_on_breakpoints() {
        let breakpoints = [0.5, 1.0, 1.25];
        let next = |_: &Vec<(f64, f64, f64, f64)>, t: f64| breakpoints.iter().copied().find(|&b| b > t);
        let mut steps = Vec::new();
        let n = for_each_substep(&mut steps, 0.0, 1.25, 0.2, next, |steps, t, t_first, hs, t_end| {
            steps.push((t, t_first, hs, t_end));
            Ok::<_, ()>(())
        })
        .unwrap();
        // [0, 0.5] in three, [0.5, 1] in three, [1, 1.25] in two.
        assert_eq!(n, 8);
        let ends: Vec<f64> = steps.iter().map(|s| s.3).collect();
        assert_eq!((ends[2], ends[5], ends[7]), (0.5, 1.0, 1.25));
        assert_eq!(steps[3].1, 0.5f64.next_up(), "the first stage after a breakpoint reads the right-hand limit");
        assert_eq!(steps[4].1, steps[4].0);
        assert_eq!(steps[0].1, 0.0);
        // Starting on a breakpoint reads the right-hand limit too.
        let mut after = Vec::new();
        for_each_substep(&mut after, 0.5, 0.1, 0.2, next, |steps, t, t_first, hs, t_end| {
            steps.push((t, t_first, hs, t_end));
            Ok::<_, ()>(())
        })
        .unwrap();
        assert_eq!(after[0].1, 0.5f64.next_up());
    }

    #[test]
    fn substeps_cover_the_interval() {
        assert_eq!(substeps(0.001, 0.001), (1, 0.001));
        assert_eq!(substeps(0.01, 0.001).0, 10);
        let (n, h) = substeps(0.0025, 0.001);
        assert_eq!(n, 3);
        assert!((h * 3.0 - 0.0025).abs() < 1e-18);
    }
}

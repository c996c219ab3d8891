//! Time signals for references, LOE faults (eq. 2) and disturbances.

use std::cell::Cell;

use serde::{Deserialize, Serialize};

use crate::error::ValidationError;

/// A scalar function of time, as it appears in scenario JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum Signal {
    /// The same value at every time.
    Constant(f64),
    /// Piecewise linear through `[t, value]` points, held flat outside them.
    /// A repeated `t` is a jump: exactly at `t` the first of its points holds.
    #[cfg_attr(feature = "openapi", schema(value_type = Vec<[f64; 2]>))]
    Points(Vec<[f64; 2]>),
    /// `offset + amplitude * sin(omega * t + phase)`.
    Sine(Sine),
    /// The sum of the listed signals.
    #[cfg_attr(feature = "openapi", schema(no_recursion))]
    Sum(Vec<Signal>),
}

/// Parameters of a sine signal (`{"sine": {...}}`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Sine {
    /// Amplitude, in the signal's unit.
    pub amplitude: f64,
    /// Angular frequency (rad/s).
    pub omega: f64,
    /// Phase (rad; 0 by default).
    #[serde(default)]
    pub phase: f64,
    /// Offset, in the signal's unit (0 by default).
    #[serde(default)]
    pub offset: f64,
}

impl Signal {
    /// The value at time `t`.
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Signal::Constant(v) => *v,
            Signal::Points(points) => piecewise_linear(points, t),
            Signal::Sine(s) => s.at(t),
            Signal::Sum(parts) => parts.iter().map(|p| p.at(t)).sum(),
        }
    }

    /// The first breakpoint strictly after `t`: the time of a point of a piecewise-linear
    /// signal (a jump where the time repeats, a corner otherwise), the earliest over the
    /// parts of a sum; `None` when the signal is smooth from `t` on. Integrators stop here
    /// (a step across a jump or a corner loses its order) and Model Exchange FMUs report
    /// it as their next time event.
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        match self {
            Signal::Constant(_) | Signal::Sine(_) => None,
            Signal::Points(points) => {
                let i = points.partition_point(|p| p[0] <= t);
                points.get(i).map(|p| p[0])
            }
            Signal::Sum(parts) => parts.iter().filter_map(|p| p.next_breakpoint(t)).reduce(f64::min),
        }
    }

    /// Checks that the signal is well formed; `field` names it in the error.
    pub fn validate(&self, field: &str) -> Result<(), ValidationError> {
        match self {
            Signal::Constant(v) => finite(field, *v),
            Signal::Points(points) => {
                if points.is_empty() {
                    return Err(ValidationError::new(field, "needs at least one [t, value] point"));
                }
                for (i, [t, v]) in points.iter().enumerate() {
                    finite(&format!("{field}/points/{i}"), *t)?;
                    finite(&format!("{field}/points/{i}"), *v)?;
                }
                if let Some(i) = points.windows(2).position(|w| w[1][0] < w[0][0]) {
                    return Err(ValidationError::new(
                        &format!("{field}/points/{}", i + 1),
                        "times must be non-decreasing",
                    ));
                }
                Ok(())
            }
            Signal::Sine(s) => {
                for (name, v) in
                    [("amplitude", s.amplitude), ("omega", s.omega), ("phase", s.phase), ("offset", s.offset)]
                {
                    finite(&format!("{field}/sine/{name}"), v)?;
                }
                Ok(())
            }
            Signal::Sum(parts) => {
                if parts.is_empty() {
                    return Err(ValidationError::new(field, "a sum needs at least one signal"));
                }
                parts.iter().enumerate().try_for_each(|(i, p)| p.validate(&format!("{field}/sum/{i}")))
            }
        }
    }
}

/// A signal evaluated at times that mostly move forward (a run's stages): the same values
/// as [`Signal::at`], bit for bit, with a piecewise-linear signal's segment remembered
/// from the last call, so that a look-up is two comparisons instead of a scan.
#[derive(Debug, Clone)]
pub struct Cursor {
    signal: Signal,
    /// For [`Signal::Points`]: [`first_at_or_after`] of the last time asked for.
    segment: Cell<usize>,
}

impl Cursor {
    /// A cursor at the start of `signal`.
    pub fn new(signal: Signal) -> Self {
        Self { signal, segment: Cell::new(0) }
    }

    /// The signal it reads.
    pub fn signal(&self) -> &Signal {
        &self.signal
    }

    /// [`Signal::at`].
    #[inline(always)]
    pub fn at(&self, t: f64) -> f64 {
        match &self.signal {
            Signal::Constant(v) => *v,
            Signal::Points(points) => {
                let i = self.segment.get();
                // Still the first point at or after t: the one before it is earlier than t
                // (the points are in time order, validated) and it is not.
                let holds = (i == 0 || points[i - 1][0] < t) && (i == points.len() || points[i][0] >= t);
                let i = if holds { i } else { first_at_or_after(points, t) };
                self.segment.set(i);
                interpolate(points, i, t)
            }
            Signal::Sine(s) => s.at(t),
            Signal::Sum(_) => self.signal.at(t),
        }
    }
}

impl Sine {
    /// `offset + amplitude * sin(omega * t + phase)`.
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        self.offset + self.amplitude * crate::math::sin(self.omega * t + self.phase)
    }
}

fn finite(field: &str, v: f64) -> Result<(), ValidationError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ValidationError::new(field, "must be a finite number"))
    }
}

#[inline]
fn piecewise_linear(points: &[[f64; 2]], t: f64) -> f64 {
    interpolate(points, first_at_or_after(points, t), t)
}

/// Index of the first point with time >= t: at a repeated time the first one holds.
#[inline]
fn first_at_or_after(points: &[[f64; 2]], t: f64) -> usize {
    // Signals have few points, where a forward scan beats bisection.
    if points.len() <= 16 {
        points.iter().position(|p| p[0] >= t).unwrap_or(points.len())
    } else {
        points.partition_point(|p| p[0] < t)
    }
}

/// The piecewise-linear value at `t` between points `i - 1` and `i`, `i` from [`first_at_or_after`].
#[inline]
fn interpolate(points: &[[f64; 2]], i: usize, t: f64) -> f64 {
    if i == 0 {
        return points[0][1];
    }
    if i == points.len() {
        return points[i - 1][1];
    }
    let ([t0, v0], [t1, v1]) = (points[i - 1], points[i]);
    if t1 == t {
        return v1;
    }
    v0 + (v1 - v0) * (t - t0) / (t1 - t0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_interpolate_hold_and_jump() {
        let s = Signal::Points(vec![[0.0, 1.0], [20.0, 1.0], [20.0, 0.6], [30.0, 0.8]]);
        assert_eq!(s.at(-5.0), 1.0);
        assert_eq!(s.at(10.0), 1.0);
        assert_eq!(s.at(20.0), 1.0, "at the jump the first point holds");
        assert!((s.at(20.0 + 1e-9) - 0.6).abs() < 1e-9);
        assert!((s.at(25.0) - 0.7).abs() < 1e-12);
        assert_eq!(s.at(100.0), 0.8);
    }

    #[test]
    fn next_breakpoint_is_strictly_later() {
        let s = Signal::Points(vec![[0.0, 1.0], [10.0, 1.0], [30.0, 0.4], [30.0, 0.5], [50.0, 1.0]]);
        assert_eq!(s.next_breakpoint(-1.0), Some(0.0));
        assert_eq!(s.next_breakpoint(0.0), Some(10.0));
        assert_eq!(s.next_breakpoint(10.0), Some(30.0));
        assert_eq!(s.next_breakpoint(30.0), Some(50.0), "a jump is one breakpoint");
        assert_eq!(s.next_breakpoint(50.0), None);
        let sum = Signal::Sum(vec![
            Signal::Points(vec![[0.0, 0.0], [20.0, 1.0]]),
            Signal::Sine(Sine { amplitude: 1.0, omega: 1.0, phase: 0.0, offset: 0.0 }),
            Signal::Points(vec![[5.0, 0.0], [25.0, 1.0]]),
        ]);
        assert_eq!(sum.next_breakpoint(1.0), Some(5.0));
        assert_eq!(sum.next_breakpoint(5.0), Some(20.0));
        assert_eq!(sum.next_breakpoint(25.0), None);
        assert_eq!(Signal::Constant(1.0).next_breakpoint(0.0), None);
    }

    #[test]
    fn sine_and_sum() {
        let s = Signal::Sum(vec![
            Signal::Constant(2.0),
            Signal::Sine(Sine { amplitude: 3.0, omega: 2.0, phase: std::f64::consts::FRAC_PI_2, offset: 1.0 }),
        ]);
        assert!((s.at(0.0) - 6.0).abs() < 1e-12);
        assert!((s.at(0.3) - (3.0 + 3.0 * (0.6f64).cos())).abs() < 1e-12);
    }

    #[test]
    fn validation_names_the_point() {
        let s = Signal::Points(vec![[0.0, 1.0], [5.0, 1.0], [4.0, 0.5]]);
        let err = s.validate("faults/T").unwrap_err();
        assert_eq!(err.field, "faults/T/points/2");
        assert!(Signal::Sum(vec![]).validate("x").is_err());
        assert!(Signal::Constant(f64::NAN).validate("x").is_err());
    }

    #[test]
    fn json_shape() {
        let s: Signal = serde_json::from_str(r#"{"sine": {"amplitude": 1, "omega": 2}}"#).unwrap();
        assert_eq!(s, Signal::Sine(Sine { amplitude: 1.0, omega: 2.0, phase: 0.0, offset: 0.0 }));
        let s: Signal = serde_json::from_str(r#"{"points": [[0, 1], [1, 2]]}"#).unwrap();
        assert_eq!(s.at(0.5), 1.5);
        assert!(serde_json::from_str::<Signal>(r#"{"ramp": 1}"#).is_err());
    }
}

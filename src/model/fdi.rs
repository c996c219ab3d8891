//! Fault detection and isolation from the auxiliary system's LOE estimates (not in the
//! paper): one flag per actuator, raised when the estimated loss of effectiveness
//! `1 - sigma^_i` (eq. 9) has stayed at or above a threshold for a persistence time,
//! and lowered when it has stayed below the threshold minus a hysteresis for as long.
//!
//! The flag of actuator `i` depends on `sigma^_i` alone: the isolation is the adaptive
//! law's (eq. 9 estimates each actuator's factor separately), the detector only turns
//! the estimate into a decision that noise on the measurement (and so on sigma^) does
//! not toggle. The rule is evaluated at the engine's steps (communication points in the
//! sampled mode and in the FMU), where it holds between them.

use serde::{Deserialize, Serialize};

/// The detection rule's parameters (`gains.fdi`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct FdiRule {
    /// Estimated loss of effectiveness `1 - sigma^` at or above which an actuator counts
    /// as faulty, once it has held for `persistence`.
    pub threshold: f64,
    /// How long (s) the estimate must stay beyond the threshold (or back within it, less
    /// the hysteresis) before the flag changes.
    pub persistence: f64,
    /// The flag is lowered only when `1 - sigma^` stays below `threshold - hysteresis`.
    pub hysteresis: f64,
}

impl Default for FdiRule {
    /// Chosen against the T5 noise model by the trade table of `studies/fdi_trade.rs`
    /// (`docs/designs.md`, "Fault detection and isolation").
    fn default() -> Self {
        Self { threshold: 0.2, persistence: 0.25, hysteresis: 0.08 }
    }
}

/// One actuator's flag and the time its pending change has been asked for since.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Channel {
    raised: bool,
    /// Since when the estimate has asked for the opposite of `raised` without a break.
    pending_since: Option<f64>,
}

/// The flags of the three actuators `[T, n, mu]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultDetector {
    rule: FdiRule,
    channels: [Channel; 3],
}

impl FaultDetector {
    /// A detector of the rule `rule`, every flag down.
    pub fn new(rule: FdiRule) -> Self {
        Self { rule, channels: [Channel::default(); 3] }
    }

    /// The flags now.
    pub fn flags(&self) -> [bool; 3] {
        self.channels.map(|c| c.raised)
    }

    /// Takes the estimate `sigma_hat` at time `t` (non-decreasing across calls) and
    /// returns the flags after it.
    pub fn update(&mut self, t: f64, sigma_hat: &[f64; 3]) -> [bool; 3] {
        let rule = self.rule;
        for (c, s) in self.channels.iter_mut().zip(sigma_hat) {
            let loss = 1.0 - s;
            let asks_change = if c.raised { loss < rule.threshold - rule.hysteresis } else { loss >= rule.threshold };
            if !asks_change {
                c.pending_since = None;
                continue;
            }
            let since = *c.pending_since.get_or_insert(t);
            if t - since >= rule.persistence {
                c.raised = !c.raised;
                c.pending_since = None;
            }
        }
        self.flags()
    }

    /// The detector's memory as numbers (for FMU state snapshots): per actuator the
    /// flag (0/1) and the pending time (NaN for none).
    pub fn to_array(&self) -> [f64; 6] {
        let mut out = [0.0; 6];
        for (i, c) in self.channels.iter().enumerate() {
            out[2 * i] = f64::from(u8::from(c.raised));
            out[2 * i + 1] = c.pending_since.unwrap_or(f64::NAN);
        }
        out
    }

    /// Restores the memory written by [`Self::to_array`].
    pub fn restore(&mut self, a: &[f64]) {
        for (i, c) in self.channels.iter_mut().enumerate() {
            c.raised = a[2 * i] != 0.0;
            c.pending_since = Some(a[2 * i + 1]).filter(|t| !t.is_nan());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn detector() -> FaultDetector {
        FaultDetector::new(FdiRule { threshold: 0.1, persistence: 0.5, hysteresis: 0.05 })
    }

    #[test]
    fn a_flag_needs_persistence_and_clears_with_hysteresis() {
        let mut d = detector();
        // A dip to 0.85 for 0.3 s: shorter than the persistence, no flag.
        for k in 0..=30 {
            assert_eq!(d.update(k as f64 * 0.01, &[0.85, 1.0, 1.0]), [false; 3]);
        }
        assert_eq!(d.update(0.31, &[1.0, 1.0, 1.0]), [false; 3]);
        // From 1 s held at 0.8 on n: raised at 1.5 s exactly.
        let mut raised_at = None;
        for k in 100..=200 {
            let t = k as f64 * 0.01;
            if d.update(t, &[1.0, 0.8, 1.0])[1] && raised_at.is_none() {
                raised_at = Some(t);
            }
        }
        assert!((raised_at.unwrap() - 1.5).abs() < 1e-9, "{raised_at:?}");
        // Back to 0.93 (loss 0.07: within the hysteresis band) for a long time: stays raised.
        for k in 201..=400 {
            assert_eq!(d.update(k as f64 * 0.01, &[1.0, 0.93, 1.0]), [false, true, false]);
        }
        // Back to 0.97 (loss 0.03 < 0.1 - 0.05): lowered after the persistence.
        for k in 401..=450 {
            assert!(d.update(k as f64 * 0.01, &[1.0, 0.97, 1.0])[1], "still raised at {k}");
        }
        assert!(!d.update(4.51, &[1.0, 0.97, 1.0])[1]);
    }

    #[test]
    fn memory_round_trips() {
        let mut d = detector();
        d.update(0.0, &[0.5, 1.0, 1.0]);
        d.update(1.0, &[0.5, 0.5, 1.0]);
        let mut e = detector();
        e.restore(&d.to_array());
        assert_eq!(e, d);
        assert_eq!(e.flags(), [true, false, false]);
    }
}

//! What the checks and copies of every call need, precomputed once per model from
//! its variable table: one small entry per value reference, so that a call checks its
//! value-reference array in one pass of table lookups (type, settability in the
//! current state, bounds and finiteness) and only a refused call goes through the
//! variable table for its message ([`super::values`]); the state derivatives' value
//! references; the outputs as runs of consecutive value references, checked for
//! finiteness a slice at a time.

use std::ops::Range;

use super::State;
use crate::variables::{derivatives, Causality, Type, Variable};

/// A get needs the outputs up to date.
pub const CALCULATED: u8 = 1;
/// A get needs the state derivatives up to date.
pub const DERIVATIVE: u8 = 2;
/// A get reads the independent variable (the time).
pub const INDEPENDENT: u8 = 4;

/// What the checks need to know of one variable.
#[derive(Debug, Clone, Copy)]
pub struct Access {
    pub ty: Type,
    /// [`CALCULATED`], [`DERIVATIVE`], [`INDEPENDENT`]: what a get of it needs.
    pub reads: u8,
    /// The states (a mask of [`State`] codes) in which it may be set; 0 if never.
    pub settable_in: u32,
    /// Setting it changes an output (an output depends on it, or the outputs are
    /// recomputed from it: every parameter).
    pub feeds_outputs: bool,
    /// Inclusive bounds of a set value (infinite when the variable has none).
    pub min: f64,
    pub max: f64,
}

impl Access {
    fn of(table: &[Variable], vr: usize) -> Self {
        let var = &table[vr];
        let reads = match var.causality {
            Causality::Independent => INDEPENDENT,
            _ if var.derivative_of.is_some() => DERIVATIVE,
            _ if var.is_calculated() => CALCULATED,
            _ => 0,
        };
        let settable_in = match var.causality {
            Causality::Input => u32::MAX,
            Causality::Parameter => State::Instantiated as u32 | State::InitializationMode as u32,
            _ => 0,
        };
        let feeds_outputs = var.causality == Causality::Parameter
            || table.iter().any(|v| v.is_calculated() && v.derivative_of.is_none() && v.depends_on.contains(&vr));
        Access {
            ty: var.ty,
            reads,
            settable_in,
            feeds_outputs,
            min: var.min.unwrap_or(f64::NEG_INFINITY),
            max: var.max.unwrap_or(f64::INFINITY),
        }
    }

    /// Whether `value` may be set in `state` as a `ty`: the fast form of
    /// [`super::Instance::check_settable`] and [`Variable::reject`] together.
    #[inline]
    pub fn takes(&self, ty: Type, state: State, value: f64) -> bool {
        self.ty == ty
            && self.settable_in & state as u32 != 0
            && value.is_finite()
            && value >= self.min
            && value <= self.max
    }
}

/// The precomputed tables of one model.
#[derive(Debug)]
pub struct Tables {
    /// Indexed by value reference.
    pub access: Vec<Access>,
    /// Value references of the state derivatives, in state order.
    pub derivative_vrs: Vec<usize>,
    /// The outputs and the states that are no output, as runs of consecutive value references.
    pub outputs: Vec<Range<usize>>,
}

impl Tables {
    pub fn new(variables: &[Variable]) -> Self {
        let mut outputs: Vec<Range<usize>> = Vec::new();
        for vr in
            (0..variables.len()).filter(|&vr| variables[vr].is_calculated() && variables[vr].derivative_of.is_none())
        {
            match outputs.last_mut() {
                Some(run) if run.end == vr => run.end += 1,
                _ => outputs.push(vr..vr + 1),
            }
        }
        Tables {
            access: (0..variables.len()).map(|vr| Access::of(variables, vr)).collect(),
            derivative_vrs: derivatives(variables).collect(),
            outputs,
        }
    }

    /// The first output in `values` that is not a finite number.
    pub fn non_finite_output(&self, values: &[f64]) -> Option<usize> {
        if self.outputs.iter().all(|run| all_finite(&values[run.clone()])) {
            return None;
        }
        self.outputs.iter().flat_map(Clone::clone).find(|&vr| !values[vr].is_finite())
    }
}

/// Whether every value is finite: `0 v` is 0 for a finite `v` and NaN for an
/// infinite or NaN one, summed in four lanes without a branch (the compiler
/// vectorizes it), so a check costs about an instruction per value.
#[inline]
pub fn all_finite(values: &[f64]) -> bool {
    let chunks = values.chunks_exact(4);
    let rest: f64 = chunks.remainder().iter().map(|v| v * 0.0).sum();
    let mut lanes = [0.0f64; 4];
    for chunk in chunks {
        for (lane, v) in lanes.iter_mut().zip(chunk) {
            *lane += v * 0.0;
        }
    }
    lanes.iter().sum::<f64>() + rest == 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;
    use crate::{controller, FtcController};

    #[test]
    fn all_finite_finds_any_infinity_or_nan_at_any_position() {
        for n in 0..11 {
            let mut values = vec![1e308; n];
            assert!(all_finite(&values));
            for i in 0..n {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    values[i] = bad;
                    assert!(!all_finite(&values), "{n} values, {bad} at {i}");
                }
                values[i] = -0.0;
            }
        }
    }

    #[test]
    fn the_controller_tables_agree_with_its_variables() {
        let tables = Tables::new(FtcController::VARIABLES);
        assert_eq!(
            tables.outputs,
            [
                controller::T..controller::CHI_M + 1,
                controller::X_HAT_V..controller::DER_X_HAT_V,
                controller::FAULT_T..controller::FAULT_MU + 1,
                controller::R_GOV_V..controller::R_GOV_CHI + 1
            ]
        );
        assert_eq!(tables.derivative_vrs.len(), 14);
        let t = tables.access[controller::T];
        assert_eq!((t.reads, t.settable_in, t.feeds_outputs), (CALCULATED, 0, false));
        let v = tables.access[controller::V];
        assert_eq!((v.reads, v.settable_in, v.feeds_outputs), (0, u32::MAX, true), "u depends on the measured V");
        assert!(
            v.takes(Type::Real, State::ContinuousTimeMode, 300.0) && !v.takes(Type::Real, State::EventMode, f64::NAN)
        );
        assert!(!v.takes(Type::Integer, State::EventMode, 300.0));
    }
}

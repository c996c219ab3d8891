//! The value store: reading and setting variables by value reference, and
//! bringing outputs and state derivatives up to date with the inputs.

use super::access::{all_finite, CALCULATED, DERIVATIVE, INDEPENDENT};
use super::{Failure, Instance, Outcome, State};
use crate::model::Model;
use crate::variables::{Causality, Type, Variable};

/// The most continuous states a model may have.
const MAX_STATES: usize = 32;

/// The instance's `model`, or before initialization ends one built from the current
/// `values` into `provisional`, for an evaluation that cannot wait for it.
pub(super) fn model_or_provisional<'a, M: Model>(
    model: &'a mut Option<M>,
    provisional: &'a mut Option<M>,
    values: &[f64],
    start_time: f64,
) -> Result<&'a mut M, String> {
    match model {
        Some(model) => Ok(model),
        None => Ok(provisional.insert(M::build(values, start_time)?)),
    }
}

fn variable(table: &[Variable], vr: u32) -> Outcome<&Variable> {
    table.get(vr as usize).ok_or_else(|| Failure::usage(format!("unknown value reference {vr}")))
}

impl<M: Model> Instance<M> {
    /// Brings the outputs and the states in the value store up to date with the
    /// inputs and the model state (before initialization ends, with a model built
    /// provisionally from the current values). An output that is not a finite
    /// number is a divergence, never a value.
    pub(super) fn refresh(&mut self) -> Result<(), String> {
        let mut provisional = None;
        let model = model_or_provisional(&mut self.model, &mut provisional, &self.values, self.start_time)?;
        model.outputs(&mut self.values).map_err(|d| d.to_string())?;
        let values = &self.values;
        match self.tables.non_finite_output(values) {
            Some(vr) => Err(format!("{} = {} is not a finite number", M::VARIABLES[vr].name, values[vr])),
            None => Ok(()),
        }
    }

    pub(super) fn update_outputs(&mut self) -> Outcome {
        if self.outputs_current || self.state == State::Error {
            return Ok(());
        }
        self.refresh().map_err(|message| self.evaluation_failure(message))?;
        self.outputs_current = true;
        Ok(())
    }

    /// The state derivatives into the value store.
    pub(super) fn update_derivatives(&mut self) -> Outcome {
        if self.derivatives_current || self.state == State::Error {
            return Ok(());
        }
        let mut buffer = [0.0; MAX_STATES];
        let n = self.tables.derivative_vrs.len();
        self.evaluate_derivatives(&mut buffer[..n])
    }

    /// Evaluates the state derivatives into `dx` (in state order) and the value store,
    /// the outputs brought up to date first; a derivative that is not finite is refused.
    pub(super) fn evaluate_derivatives(&mut self, dx: &mut [f64]) -> Outcome {
        self.update_outputs()?;
        // Before initialization ends (the derivatives are initial unknowns): a provisional model.
        let mut provisional = None;
        let model = model_or_provisional(&mut self.model, &mut provisional, &self.values, self.start_time)
            .map_err(Failure::model)?;
        let derivative_vrs = &self.tables.derivative_vrs;
        let evaluated =
            model.derivatives(&self.values, dx).map_err(|d| d.to_string()).and_then(|()| match all_finite(dx) {
                true => Ok(()),
                false => {
                    let i = dx.iter().position(|v| !v.is_finite()).expect("a derivative is not finite");
                    Err(format!("{} is not a finite number", M::VARIABLES[derivative_vrs[i]].name))
                }
            });
        evaluated.map_err(|message| self.evaluation_failure(message))?;
        for (&vr, &v) in self.tables.derivative_vrs.iter().zip(dx.iter()) {
            self.values[vr] = v;
        }
        self.derivatives_current = true;
        Ok(())
    }

    /// A model evaluation that is singular or not finite. In Continuous-Time Mode it
    /// is the importer's trial point (FMI 2.0.4 section 2.1.3, FMI 3.0 section 2.2.3):
    /// `Discard`, the instance unchanged and usable, so that a variable-step integrator
    /// retries a smaller step; elsewhere the model cannot go on: `Error`.
    fn evaluation_failure(&self, message: String) -> Failure {
        if self.state == State::ContinuousTimeMode {
            Failure::discard(format!("{message}; the evaluation was discarded, retry with a smaller step"))
        } else {
            Failure::model(message)
        }
    }

    pub(super) fn check_settable(&self, var: &Variable, ty: Type) -> Outcome {
        if var.ty != ty {
            return Err(Failure::usage(format!("{} is a {:?} variable, not {ty:?}", var.name, var.ty)));
        }
        match var.causality {
            Causality::Output => Err(Failure::usage(format!("{} is an output and cannot be set", var.name))),
            Causality::Local => {
                Err(Failure::usage(format!("{} is calculated by the model and cannot be set", var.name)))
            }
            Causality::Independent => Err(Failure::usage(format!(
                "{} is the independent variable: set it with the time of a step or setTime",
                var.name
            ))),
            Causality::Parameter if !matches!(self.state, State::Instantiated | State::InitializationMode) => {
                Err(Failure::usage(format!(
                    "{} is a fixed parameter and cannot be set after initialization (reset first)",
                    var.name
                )))
            }
            _ => Ok(()),
        }
    }

    /// Reads `vrs` into `out` (as long). The array is checked in one pass over the
    /// precomputed [`super::access::Access`] table; a refused one gets its message from the variable table.
    pub(super) fn get(&mut self, ty: Type, vrs: &[u32], out: &mut [f64]) -> Outcome {
        let mut reads = 0;
        for &vr in vrs {
            match self.tables.access.get(vr as usize) {
                Some(access) if access.ty == ty => reads |= access.reads,
                _ => return Err(Self::refused_get(ty, vrs)),
            }
        }
        if reads & DERIVATIVE != 0 {
            self.update_derivatives()?;
        } else if reads & CALCULATED != 0 {
            self.update_outputs()?;
        }
        for (out, &vr) in out.iter_mut().zip(vrs) {
            *out = self.values[vr as usize];
        }
        if reads & INDEPENDENT != 0 {
            let t = self.last_successful_time();
            for (out, &vr) in out.iter_mut().zip(vrs) {
                if self.tables.access[vr as usize].reads & INDEPENDENT != 0 {
                    *out = t;
                }
            }
        }
        Ok(())
    }

    /// Why a get of `vrs` as `ty` is refused: the first unknown or mistyped reference.
    #[cold]
    #[inline(never)]
    fn refused_get(ty: Type, vrs: &[u32]) -> Failure {
        for &vr in vrs {
            match variable(M::VARIABLES, vr) {
                Err(failure) => return failure,
                Ok(var) if var.ty != ty => {
                    return Failure::usage(format!("{} is a {:?} variable, not {ty:?}", var.name, var.ty))
                }
                Ok(_) => {}
            }
        }
        unreachable!("the access table refused a get the variable table takes")
    }

    /// Sets `vrs` to `values`, all or none. The checks (type, settability in this state,
    /// bounds, finiteness) are one pass over the precomputed [`super::access::Access`] table; a refused
    /// call gets its message from the variable table.
    pub(super) fn set(&mut self, ty: Type, vrs: &[u32], values: &[f64]) -> Outcome {
        let mut feeds_outputs = false;
        for (&vr, &value) in vrs.iter().zip(values) {
            match self.tables.access.get(vr as usize) {
                Some(access) if access.takes(ty, self.state, value) => feeds_outputs |= access.feeds_outputs,
                _ => return Err(self.refused_set(ty, vrs, values)),
            }
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.values[vr as usize] = value;
        }
        if feeds_outputs {
            self.invalidate();
        } else if !vrs.is_empty() {
            self.derivatives_current = false;
        }
        Ok(())
    }

    /// Why a set is refused: the first value reference that is unknown, of another type,
    /// not settable now (Error), or whose value is out of bounds or not finite (Discard).
    #[cold]
    #[inline(never)]
    fn refused_set(&self, ty: Type, vrs: &[u32], values: &[f64]) -> Failure {
        let first = || -> Outcome {
            for (&vr, &value) in vrs.iter().zip(values) {
                let var = variable(M::VARIABLES, vr)?;
                self.check_settable(var, ty)?;
                if let Some(reason) = var.reject(value) {
                    return Err(Failure::discard(format!("{reason}; the value was not taken")));
                }
            }
            Ok(())
        };
        first().expect_err("the access table refused a set the variable table takes")
    }
}

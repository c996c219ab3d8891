//! The value store: reading and setting variables by value reference, and
//! bringing outputs and state derivatives up to date with the inputs.

use super::{Failure, Instance, Outcome, State};
use crate::model::Model;
use crate::variables::{Causality, Type, Variable};

/// The most continuous states a model may have.
const MAX_STATES: usize = 32;

fn variable(table: &[Variable], vr: u32) -> Outcome<&Variable> {
    table.get(vr as usize).ok_or_else(|| Failure::usage(format!("unknown value reference {vr}")))
}

impl<M: Model> Instance<M> {
    /// Brings the outputs and the states in the value store up to date with the
    /// inputs and the model state (before initialization ends, with a model built
    /// provisionally from the current values). An output that is not a finite
    /// number is a divergence, never a value.
    pub(super) fn refresh(&mut self) -> Result<(), String> {
        let values = &mut self.values;
        let result = match &mut self.model {
            Some(model) => model.outputs(values),
            None => M::build(values, self.start_time)?.outputs(values),
        };
        result.map_err(|d| d.to_string())?;
        match self.output_vrs.iter().find(|&&vr| !values[vr].is_finite()) {
            Some(&vr) => Err(format!("{} = {} is not a finite number", M::VARIABLES[vr].name, values[vr])),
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
        self.update_outputs()?;
        // Before initialization ends (the derivatives are initial unknowns): a provisional model.
        let mut provisional;
        let model = match self.model.as_mut() {
            Some(model) => model,
            None => {
                provisional = M::build(&self.values, self.start_time).map_err(Failure::model)?;
                &mut provisional
            }
        };
        let mut buffer = [0.0; MAX_STATES];
        let dx = &mut buffer[..self.derivative_vrs.len()];
        let evaluated = model.derivatives(&self.values, dx).map_err(|d| d.to_string()).and_then(|()| {
            match dx.iter().position(|v| !v.is_finite()) {
                Some(i) => Err(format!("{} is not a finite number", M::VARIABLES[self.derivative_vrs[i]].name)),
                None => Ok(()),
            }
        });
        evaluated.map_err(|message| self.evaluation_failure(message))?;
        for (&vr, &v) in self.derivative_vrs.iter().zip(dx.iter()) {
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

    pub(super) fn get(&mut self, ty: Type, vrs: &[u32], out: &mut dyn FnMut(usize, f64)) -> Outcome {
        let (mut calculated, mut derivative) = (false, false);
        for &vr in vrs {
            let var = variable(M::VARIABLES, vr)?;
            if var.ty != ty {
                return Err(Failure::usage(format!("{} is a {:?} variable, not {ty:?}", var.name, var.ty)));
            }
            calculated |= var.is_calculated();
            derivative |= var.derivative_of.is_some();
        }
        if derivative {
            self.update_derivatives()?;
        } else if calculated {
            self.update_outputs()?;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let independent = M::VARIABLES[vr as usize].causality == Causality::Independent;
            out(i, if independent { self.last_successful_time() } else { self.values[vr as usize] });
        }
        Ok(())
    }

    pub(super) fn set(&mut self, ty: Type, vrs: &[u32], values: &[f64]) -> Outcome {
        for (&vr, &value) in vrs.iter().zip(values) {
            let var = variable(M::VARIABLES, vr)?;
            self.check_settable(var, ty)?;
            if let Some(reason) = var.reject(value) {
                return Err(Failure::discard(format!("{reason}; the value was not taken")));
            }
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.values[vr as usize] = value;
        }
        if !vrs.is_empty() {
            self.invalidate();
        }
        Ok(())
    }
}

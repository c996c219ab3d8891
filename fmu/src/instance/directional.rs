//! Directional derivatives (FMI 2.0 `fmi2GetDirectionalDerivative`, FMI 3.0
//! `fmi3GetDirectionalDerivative`): `sensitivity = J seed`, `J` the partial derivatives of
//! the unknowns (calculated outputs, state derivatives) with respect to the knowns
//! (continuous states, inputs), from the model's exact partials ([`Model::partials`]).

use super::values::model_or_provisional;
use super::{Failure, Instance, Outcome};
use crate::model::Model;
use crate::variables::{states, Causality, Type};

impl<M: Model> Instance<M> {
    pub(super) fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Outcome {
        if seed.len() != knowns.len() {
            return Err(Failure::usage(format!("{} knowns but {} seed values", knowns.len(), seed.len())));
        }
        if sensitivity.len() != unknowns.len() {
            return Err(Failure::usage(format!(
                "{} unknowns but room for {} sensitivities",
                unknowns.len(),
                sensitivity.len()
            )));
        }
        let table = M::VARIABLES;
        let state_vrs = states(table);
        for &vr in knowns {
            let var = self.real_variable(vr)?;
            if !(var.causality == Causality::Input || state_vrs.contains(&(vr as usize))) {
                return Err(Failure::usage(format!(
                    "{} is neither a continuous state nor an input: not a known of a directional derivative",
                    var.name
                )));
            }
        }
        for &vr in unknowns {
            let var = self.real_variable(vr)?;
            if !var.is_calculated() {
                return Err(Failure::usage(format!(
                    "{} is neither an output nor a state derivative: not an unknown of a directional derivative",
                    var.name
                )));
            }
        }
        if let Some(i) = seed.iter().position(|v| !v.is_finite()) {
            return Err(Failure::usage(format!("seed value {i} = {} is not a finite number", seed[i])));
        }
        self.update_outputs()?;
        // Before initialization ends: a provisional model, as for the derivatives.
        let mut provisional = None;
        let model = model_or_provisional(&mut self.model, &mut provisional, &self.values, self.start_time)
            .map_err(Failure::model)?;
        sensitivity.fill(0.0);
        // The identity of an unknown that is itself a known (an output that is a state).
        for (i, u) in unknowns.iter().enumerate() {
            for (k, s) in knowns.iter().zip(seed) {
                if u == k {
                    sensitivity[i] += s;
                }
            }
        }
        model
            .partials(&self.values, &mut |unknown, known, value| {
                for (i, _) in unknowns.iter().enumerate().filter(|(_, u)| **u as usize == unknown) {
                    for (_, s) in knowns.iter().zip(seed).filter(|(k, _)| **k as usize == known) {
                        sensitivity[i] += value * s;
                    }
                }
            })
            .map_err(|d| Failure::model(d.to_string()))?;
        match sensitivity.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(Failure::model(format!(
                "the directional derivative of {} is not a finite number",
                table[unknowns[i] as usize].name
            ))),
            None => Ok(()),
        }
    }

    fn real_variable(&self, vr: u32) -> Outcome<&'static crate::variables::Variable> {
        let var =
            M::VARIABLES.get(vr as usize).ok_or_else(|| Failure::usage(format!("unknown value reference {vr}")))?;
        if var.ty != Type::Real {
            return Err(Failure::usage(format!("{} is a {:?} variable, not Real", var.name, var.ty)));
        }
        Ok(var)
    }
}

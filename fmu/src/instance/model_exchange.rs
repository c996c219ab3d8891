//! Model Exchange: continuous states, derivatives, time and step events.

use super::access::all_finite;
use super::{require, Failure, Instance, Interface, Outcome, State};
use crate::model::Model;

/// What the event update of Model Exchange reports (`fmi2EventInfo`, the outputs
/// of `fmi3UpdateDiscreteStates`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventUpdate {
    /// The continuous states changed (a projection of eq. 9 clamped them): the
    /// importer must read them again.
    pub values_of_continuous_states_changed: bool,
    pub next_event_time: Option<f64>,
}

impl<M: Model> Instance<M> {
    pub(super) fn number_of_states(&self) -> usize {
        self.tables.derivative_vrs.len()
    }

    pub(super) fn enter_event_mode(&mut self) -> Outcome {
        require(self.interface, Interface::ModelExchange, "event mode")?;
        self.state = State::EventMode;
        Ok(())
    }

    /// Clamps the states to their projection bounds (the step event of eq. 9) and
    /// tells the next time event.
    pub(super) fn update_discrete_states(&mut self) -> Outcome<EventUpdate> {
        require(self.interface, Interface::ModelExchange, "an event update")?;
        let model = self.model.as_mut().ok_or_else(|| Failure::usage("the model exists after initialization only"))?;
        let changed = model.out_of_bounds();
        if changed {
            model.project();
        }
        if model.update_discrete(&self.values) {
            self.invalidate();
        }
        let model = self.model_mut()?;
        // A breakpoint within round-off of the current time is this event, not the next.
        let now = model.time();
        let mut next = model.next_time_event();
        if let Some(t) = next.filter(|t| *t <= now + 1e-9 * (1.0 + now.abs())) {
            let mut probe = model.clone();
            probe.set_time(t);
            next = probe.next_time_event();
        }
        if changed {
            self.invalidate();
        }
        Ok(EventUpdate { values_of_continuous_states_changed: changed, next_event_time: next })
    }

    pub(super) fn enter_continuous_time_mode(&mut self) -> Outcome {
        require(self.interface, Interface::ModelExchange, "continuous-time mode")?;
        self.state = State::ContinuousTimeMode;
        Ok(())
    }

    pub(super) fn completed_integrator_step(&mut self) -> Outcome<bool> {
        let model = self.model_mut()?;
        let due = model.discrete_change_due();
        Ok(model.out_of_bounds() || due)
    }

    pub(super) fn set_time(&mut self, t: f64) -> Outcome {
        if !t.is_finite() {
            return Err(Failure::usage(format!("time = {t} is not a finite number")));
        }
        self.model_mut()?.set_time(t);
        self.invalidate();
        Ok(())
    }

    pub(super) fn set_continuous_states(&mut self, x: &[f64]) -> Outcome {
        if x.len() != self.number_of_states() {
            return Err(Failure::usage(format!(
                "{} has {} continuous states, got {}",
                M::IDENTIFIER,
                self.number_of_states(),
                x.len()
            )));
        }
        if !all_finite(x) {
            let i = x.iter().position(|v| !v.is_finite()).expect("a value is not finite");
            return Err(Failure::usage(format!("continuous state {i} = {} is not a finite number", x[i])));
        }
        self.model_mut()?.set_continuous_states(x);
        self.invalidate();
        Ok(())
    }

    pub(super) fn continuous_states(&mut self, x: &mut [f64]) -> Outcome {
        if x.len() != self.number_of_states() {
            return Err(Failure::usage(format!(
                "{} has {} continuous states, got an array of {}",
                M::IDENTIFIER,
                self.number_of_states(),
                x.len()
            )));
        }
        match &self.model {
            Some(model) => model.continuous_states(x),
            None => M::build(&self.values, self.start_time).map_err(Failure::model)?.continuous_states(x),
        }
        Ok(())
    }

    pub(super) fn derivatives(&mut self, dx: &mut [f64]) -> Outcome {
        if dx.len() != self.number_of_states() {
            return Err(Failure::usage(format!(
                "{} has {} continuous states, got an array of {}",
                M::IDENTIFIER,
                self.number_of_states(),
                dx.len()
            )));
        }
        // Current (or, in the error state, the last the model gave): from the value store;
        // else evaluated straight into the importer's array.
        if self.derivatives_current || self.state == State::Error {
            for (out, &vr) in dx.iter_mut().zip(&self.tables.derivative_vrs) {
                *out = self.values[vr];
            }
            return Ok(());
        }
        self.evaluate_derivatives(dx)
    }

    pub(super) fn nominals(&self, nominals: &mut [f64]) -> Outcome {
        if nominals.len() != self.number_of_states() {
            return Err(Failure::usage(format!(
                "{} has {} continuous states, got an array of {}",
                M::IDENTIFIER,
                self.number_of_states(),
                nominals.len()
            )));
        }
        nominals.fill(1.0);
        Ok(())
    }
}

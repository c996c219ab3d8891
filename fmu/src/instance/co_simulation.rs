//! Co-Simulation: communication steps, and the discarded step of a divergence.

use ftc::Divergence;

use super::{require, Failure, Instance, Interface, Outcome, State, Status};
use crate::model::Model;

impl<M: Model> Instance<M> {
    /// Discards a step that diverged so that the last successful time and the outputs
    /// read afterwards describe the same instant: the last good sub-step, where the
    /// model stopped, with the outputs computed there; when they are not finite there,
    /// the step's start `t` with the outputs of `t` (if they were current when the step
    /// began; else a get of them fails). The instance can only be read, rolled back or ended.
    pub(super) fn discard(&mut self, divergence: Divergence, t: f64, h: f64) -> Failure {
        self.state = State::StepFailed;
        self.terminated = true;
        self.last_step = Status::Discard;
        let at_start = self.outputs_current.then(|| self.values.clone());
        self.invalidate();
        self.outputs_current = match (self.refresh(), at_start) {
            (Ok(()), _) => true,
            (Err(_), Some(values)) => {
                self.values = values;
                self.model.as_mut().expect("a model exists in Step Mode").set_time(t);
                true
            }
            (Err(_), None) => false,
        };
        Failure::discard(format!(
            "{divergence}; the step from {t} s over {h} s was discarded, the last successful time is {} s",
            self.last_successful_time()
        ))
    }

    pub(super) fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        require(self.interface, Interface::CoSimulation, "a step")?;
        if !(h > 0.0 && h.is_finite()) {
            return Err(Failure::usage(format!("communicationStepSize = {h} must be a finite number > 0")));
        }
        let model = self.model.as_mut().expect("a model exists in Step Mode");
        // The master's clock and the FMU's (a sum of step sizes) differ by round-off
        // only; a drift beyond 1e-9 relative, within 1e-3 of the step, is taken up.
        let now = model.time();
        let offset = (t - now).abs();
        let round_off = 1e-9 * (1.0 + now.abs());
        if offset.is_nan() || offset > round_off.max(1e-3 * h) {
            return Err(Failure::usage(format!("currentCommunicationPoint = {t} s is not the FMU's time {now} s")));
        }
        if offset > round_off {
            model.set_time(t);
        }
        match model.do_step(&self.values, h) {
            Ok(()) => {
                self.invalidate();
                self.last_step = Status::Ok;
                Ok(())
            }
            Err(divergence) => Err(self.discard(divergence, t, h)),
        }
    }

    pub(super) fn last_successful_time(&self) -> f64 {
        self.model.as_ref().map_or(self.start_time, M::time)
    }
}

//! The reference models (eq. 5) driven by the mission's commands, beside the governed ones
//! the controller follows ([`crate::governor`]): what the mission asked for, so that
//! metrics `mission_error` show what a fault cost.

use std::convert::Infallible;

use nalgebra::Vector3;

use crate::cosim::SignalSet;
use crate::reference::{ReferenceModel, ReferenceState};
use crate::rk4;
use crate::scenario::Scenario;

/// The mission's reference response, integrated with RK4 in sub-steps of at most the
/// scenario's `step` that end on the references' breakpoints.
#[derive(Debug, Clone)]
pub struct MissionReference {
    model: ReferenceModel,
    references: SignalSet,
    state: ReferenceState,
    time: f64,
    max_step: f64,
}

impl MissionReference {
    /// The mission's reference models of `s`, starting at `x(0)` as the controller's do.
    pub fn new(s: &Scenario) -> Self {
        let x0 = Vector3::from(s.initial);
        Self {
            model: ReferenceModel::new(s.gains.a_v),
            references: SignalSet::new(s.reference.to_array()),
            state: ReferenceModel::initial(&x0),
            time: 0.0,
            max_step: s.step,
        }
    }

    /// The output `x_m` at `t`, not before the last time asked for.
    pub fn at(&mut self, t: f64) -> Vector3<f64> {
        if t > self.time {
            let next_breakpoint = |m: &Self, t: f64| m.references.next_breakpoint(t);
            rk4::for_each_substep(self, self.time, t - self.time, self.max_step, next_breakpoint, {
                |m, t, t_first, hs, t_end| {
                    let rates = |t: f64, s: &ReferenceState| Ok::<_, Infallible>(m.model.rates(s, &m.references.at(t)));
                    let k1 = rates(t_first, &m.state)?;
                    m.state = rk4::step_from(rates, t, &m.state, &k1, hs)?;
                    m.time = t_end;
                    Ok(())
                }
            })
            .unwrap_or_else(|never: Infallible| match never {});
            self.time = t;
        }
        ReferenceModel::output(&self.state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn follows_the_heading_model_in_closed_form() {
        // chi_m' = -chi_m + r_chi with r_chi = 1 from 0: chi_m = 1 - exp(-t).
        let mut s = crate::preset::build("nominal").unwrap();
        s.reference.chi = crate::signal::Signal::Constant(1.0);
        let mut m = MissionReference::new(&s);
        for t in [0.0005, 0.5, 1.2345, 3.0, 10.0] {
            let x_m = m.at(t);
            assert!((x_m[2] - (1.0 - (-t).exp())).abs() < 1e-12, "chi_m({t}) = {}", x_m[2]);
            assert_eq!(x_m[0], 300.0);
        }
    }
}

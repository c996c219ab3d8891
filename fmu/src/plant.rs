//! `UavPlant`: the 3-DOF point-mass aircraft of eq. (25)-(26) with the actuator
//! faults of eq. (2)-(4), a thin wrapper around [`ftc::cosim::PlantUnit`].

use ftc::cosim::{PlantProfiles, PlantUnit};
use ftc::preset::{paper_disturbance, paper_faults};
use ftc::uav::UavParams;
use ftc::Divergence;
use nalgebra::Vector3;

use crate::model::{airframe_params, paper_scenario, set_vector3, vector3, Model, AIRFRAME, STEP};
use crate::variables::{Unit, Variable};

/// Inputs the derivative of V depends on (eq. 26): the state and every input of its row.
const DER_V: &[&str] = &["V", "gamma", "T", "n", "sigma_T", "sigma_n", "w_V"];
const DER_GAMMA: &[&str] = &["V", "gamma", "n", "mu", "sigma_n", "sigma_mu", "w_gamma"];
const DER_CHI: &[&str] = &["V", "gamma", "n", "mu", "sigma_n", "sigma_mu", "w_chi"];

/// The plant's snapshot ([`Model::save`]): time, then the state x, the held command u,
/// the LOE factors sigma and the disturbance w, three values each; where each part starts.
mod snapshot {
    pub const TIME: usize = 0;
    pub const X: usize = 1;
    pub const U: usize = X + 3;
    pub const SIGMA: usize = U + 3;
    pub const W: usize = SIGMA + 3;
    pub const LEN: usize = W + 3;
}

crate::variable_table! { VARIABLES;
    T = Variable::input("T", 40_982.5, Some(Unit::Newton), "Commanded thrust T (input u1 of eq. 26); start: trim at 300 m/s"),
    N = Variable::input("n", 1.0, None, "Commanded load factor n (input u2 of eq. 26)"),
    MU = Variable::input("mu", 0.0, Some(Unit::Radian), "Commanded bank angle mu (input u3 of eq. 26)"),
    SIGMA_T = Variable::input(
        "sigma_T",
        1.0,
        None,
        "Loss-of-effectiveness factor of the thrust, applied T = sigma_T T (eq. 2); scenario = 1 multiplies it by the paper's sigma_T(t)",
    ),
    SIGMA_N = Variable::input("sigma_n", 1.0, None, "Loss-of-effectiveness factor of the load factor (eq. 2); scenario = 1 multiplies it by the paper's sigma_n(t)"),
    SIGMA_MU = Variable::input("sigma_mu", 1.0, None, "Loss-of-effectiveness factor of the bank angle (eq. 2); scenario = 1 multiplies it by the paper's sigma_mu(t)"),
    W_V = Variable::input("w_V", 0.0, Some(Unit::MetrePerSecondSquared), "Additive disturbance on V' (eq. 1); scenario = 1 adds 0.2 cos(2t)"),
    W_GAMMA = Variable::input("w_gamma", 0.0, Some(Unit::RadianPerSecond), "Additive disturbance on gamma' (eq. 1); scenario = 1 adds 0.0002 sin(t)"),
    W_CHI = Variable::input("w_chi", 0.0, Some(Unit::RadianPerSecond), "Additive disturbance on chi' (eq. 1); scenario = 1 adds 0.0002 cos(t)"),
    V = Variable::output("V", Some(Unit::MetrePerSecond), &[], "Airspeed V (state x1 of eq. 25)"),
    GAMMA = Variable::output("gamma", Some(Unit::Radian), &[], "Flight-path angle gamma (state x2 of eq. 25)"),
    CHI = Variable::output("chi", Some(Unit::Radian), &[], "Heading angle chi (state x3 of eq. 25)"),
    RHO = AIRFRAME[0],
    W = AIRFRAME[1],
    S = AIRFRAME[2],
    CD0 = AIRFRAME[3],
    K = AIRFRAME[4],
    G = AIRFRAME[5],
    T_MAX = Variable::parameter("T_max", 113_868.0, Some(Unit::Newton), "Maximum thrust T_max (Table 1); used when saturate = true"),
    N_MAX = Variable::parameter("n_max", 7.0, None, "Maximum load factor n_max (Table 1); used when saturate = true"),
    SATURATE = Variable::boolean("saturate", false, "Clamp the commanded T to [0, T_max] and n to [-n_max, n_max] at the actuator (not in the paper)"),
    V0 = Variable::bounded("V0", 300.0, 1e-3, 1e4, Some(Unit::MetrePerSecond), "Initial airspeed V(0) (Section 4: 300 m/s)"),
    GAMMA0 = Variable::bounded("gamma0", 0.0, -1.5, 1.5, Some(Unit::Radian), "Initial flight-path angle gamma(0)"),
    CHI0 = Variable::bounded("chi0", 0.0, -1e3, 1e3, Some(Unit::Radian), "Initial heading chi(0)"),
    STEP_VR = STEP,
    SCENARIO = Variable::integer(
        "scenario",
        1,
        0,
        1,
        "1: the paper's Section 4 faults and disturbance are built in (the sigma inputs multiply sigma(t), the w inputs add to w(t)); 0: from the inputs only",
    ),
    DER_V_VR = Variable::derivative("der(V)", "V", Some(Unit::MetrePerSecondSquared), DER_V, "Airspeed rate V' (eq. 26)"),
    DER_GAMMA_VR = Variable::derivative("der(gamma)", "gamma", Some(Unit::RadianPerSecond), DER_GAMMA, "Flight-path angle rate gamma' (eq. 26)"),
    DER_CHI_VR = Variable::derivative("der(chi)", "chi", Some(Unit::RadianPerSecond), DER_CHI, "Heading rate chi' (eq. 26)"),
    TIME = Variable::time(),
}

/// The `UavPlant` FMU: inputs `u`, `sigma`, `w`; outputs `x = [V, gamma, chi]`; no
/// direct feedthrough (the outputs are integrated states).
#[derive(Debug, Clone)]
pub struct Plant {
    unit: PlantUnit,
}

impl Plant {
    fn take_inputs(&mut self, values: &[f64]) {
        self.unit.u = vector3(values, T);
        self.unit.sigma = vector3(values, SIGMA_T);
        self.unit.w = vector3(values, W_V);
    }
}

impl Model for Plant {
    const IDENTIFIER: &'static str = "UavPlant";
    const DESCRIPTION: &'static str =
        "3-DOF point-mass UAV of Zhou & Xu (2015), eq. (25)-(26), with loss-of-effectiveness actuator faults and additive disturbance";
    const DOCUMENTATION: &'static str = "<p>Integrates the point-mass aircraft of eq. (26) with classic RK4 sub-steps of at most \
        <code>step</code>, the inputs held over each communication step. The commanded input u = [T, n, mu] is applied as \
        sigma u (eq. 2). With <code>scenario</code> = 1 the paper's Section 4 fault profile (thrust ramp to 0.4 at 30 s and back \
        at 50 s, sigma_n = 0.6 and sigma_mu = 0.8 after 20 s) multiplies the sigma inputs and w = [0.2 cos 2t, 0.0002 sin t, \
        0.0002 cos t] adds to the w inputs.</p><p>A state with V &le; 0 or cos(gamma) = 0 is singular: <code>fmi2DoStep</code> \
        returns fmi2Discard, <code>fmi2GetBooleanStatus(fmi2Terminated)</code> is true and \
        <code>fmi2GetRealStatus(fmi2LastSuccessfulTime)</code> gives the last good sub-step.</p>";
    const VARIABLES: &'static [Variable] = &VARIABLES;
    const STATE_LEN: usize = snapshot::LEN;
    const LAYOUT_VERSION: u32 = 1;

    fn build(values: &[f64], start_time: f64) -> Result<Self, String> {
        let params = UavParams {
            t_max: values[T_MAX],
            n_max: values[N_MAX],
            saturate: values[SATURATE] != 0.0,
            ..airframe_params(values, RHO)
        };
        let profiles = paper_scenario(values, SCENARIO)
            .then(|| PlantProfiles { faults: paper_faults().to_array(), disturbance: paper_disturbance().to_array() });
        let mut unit = PlantUnit::new(params, vector3(values, V0), values[STEP_VR], profiles);
        unit.time = start_time;
        let mut plant = Plant { unit };
        plant.take_inputs(values);
        Ok(plant)
    }

    fn outputs(&mut self, values: &mut [f64]) -> Result<(), Divergence> {
        set_vector3(values, V, &self.unit.x);
        Ok(())
    }

    fn do_step(&mut self, values: &[f64], h: f64) -> Result<(), Divergence> {
        self.take_inputs(values);
        self.unit.do_step(h).map(drop)
    }

    fn time(&self) -> f64 {
        self.unit.time
    }

    fn set_time(&mut self, t: f64) {
        self.unit.time = t;
    }

    fn save(&self) -> Vec<f64> {
        let u = &self.unit;
        [&[u.time][..], u.x.as_slice(), u.u.as_slice(), u.sigma.as_slice(), u.w.as_slice()].concat()
    }

    fn restore(&mut self, s: &[f64]) {
        use snapshot::*;
        let v = |i: usize| Vector3::new(s[i], s[i + 1], s[i + 2]);
        let u = &mut self.unit;
        (u.time, u.x, u.u, u.sigma, u.w) = (s[TIME], v(X), v(U), v(SIGMA), v(W));
    }

    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(self.unit.x.as_slice());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.unit.x = Vector3::from_column_slice(x);
    }

    /// Eq. (26) at the model's time: `x' = f(x, sigma(t) u) + w(t)`.
    fn derivatives(&mut self, values: &[f64], dx: &mut [f64]) -> Result<(), Divergence> {
        self.take_inputs(values);
        let rates = self.unit.rates(self.unit.time, &self.unit.x).map_err(|r| Divergence::new(self.unit.time, r))?;
        dx.copy_from_slice(rates.as_slice());
        Ok(())
    }

    /// `PlantUnit::jacobian`: der(x) with respect to `x`, `u`, `sigma`, `w` (eq. 26).
    fn partials(&mut self, values: &[f64], out: &mut dyn FnMut(usize, usize, f64)) -> Result<(), Divergence> {
        self.take_inputs(values);
        let t = self.unit.time;
        let jac = self.unit.jacobian(t).map_err(|r| Divergence::new(t, r))?;
        let knowns = [V, GAMMA, CHI, T, N, MU, SIGMA_T, SIGMA_N, SIGMA_MU, W_V, W_GAMMA, W_CHI];
        for (i, unknown) in [DER_V_VR, DER_GAMMA_VR, DER_CHI_VR].into_iter().enumerate() {
            for (j, &known) in knowns.iter().enumerate() {
                out(unknown, known, jac[(i, j)]);
            }
        }
        Ok(())
    }

    fn next_time_event(&self) -> Option<f64> {
        self.unit.next_breakpoint(self.unit.time)
    }

    fn out_of_bounds(&self) -> bool {
        false
    }

    fn project(&mut self) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::{start_values, states, value_reference};

    #[test]
    fn value_references_name_their_variables() {
        let table = Plant::VARIABLES;
        for (vr, name) in [
            (T, "T"),
            (SIGMA_T, "sigma_T"),
            (W_V, "w_V"),
            (V, "V"),
            (RHO, "rho"),
            (G, "g"),
            (T_MAX, "T_max"),
            (N_MAX, "n_max"),
        ] {
            assert_eq!(value_reference(table, name), Some(vr as u32), "{name}");
        }
        for (vr, name) in
            [(SATURATE, "saturate"), (V0, "V0"), (STEP_VR, "step"), (SCENARIO, "scenario"), (DER_CHI_VR, "der(chi)")]
        {
            assert_eq!(value_reference(table, name), Some(vr as u32), "{name}");
        }
        assert_eq!(states(table), [V, GAMMA, CHI]);
    }

    #[test]
    fn start_values_are_the_core_defaults() {
        let values = start_values(Plant::VARIABLES);
        let d = UavParams::default();
        assert_eq!(UavParams { t_max: values[T_MAX], n_max: values[N_MAX], ..airframe_params(&values, RHO) }, d);
        let trim = ftc::uav::Uav::new(d).trim(&Vector3::new(300.0, 0.0, 0.0));
        assert!((values[T] - trim[0]).abs() < 0.5, "T start {} vs trim {}", values[T], trim[0]);
    }

    #[test]
    fn time_events_are_the_fault_breakpoints() {
        let mut plant = Plant::build(&start_values(Plant::VARIABLES), 0.0).unwrap();
        let mut events = vec![];
        while let Some(t) = plant.next_time_event() {
            events.push(t);
            plant.set_time(t);
        }
        assert_eq!(
            events,
            [10.0, 20.0, 30.0, 50.0],
            "sigma_T ramps at 10, 30, 50 s; sigma_n and sigma_mu jump at 20 s"
        );
    }
}

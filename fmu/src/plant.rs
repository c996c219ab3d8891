//! `UavPlant`: the 3-DOF point-mass aircraft of eq. (25)-(26) with the actuator
//! faults of eq. (2)-(4), a thin wrapper around [`ftc::cosim::PlantUnit`].

use ftc::cosim::{PlantProfiles, PlantUnit};
use ftc::preset::{paper_disturbance, paper_faults};
use ftc::uav::UavParams;
use ftc::Divergence;
use nalgebra::Vector3;

use crate::model::{airframe, airframe_params, concat, paper_scenario, set_vector3, vector3, Model, AIRFRAME_LEN, STEP};
use crate::variables::{Unit, Variable};

// Value references (indices into VARIABLES).
pub const T: usize = 0;
pub const SIGMA_T: usize = 3;
pub const W_V: usize = 6;
pub const V: usize = 9;
pub const RHO: usize = 12;
pub const T_MAX: usize = RHO + AIRFRAME_LEN;
pub const N_MAX: usize = T_MAX + 1;
pub const SATURATE: usize = T_MAX + 2;
pub const V0: usize = T_MAX + 3;
pub const STEP_VR: usize = V0 + 3;
pub const SCENARIO: usize = STEP_VR + 1;

const OWN: [Variable; 12] = [
    Variable::input("T", 40_982.5, Some(Unit::Newton), "Commanded thrust T (input u1 of eq. 26); start: trim at 300 m/s"),
    Variable::input("n", 1.0, None, "Commanded load factor n (input u2 of eq. 26)"),
    Variable::input("mu", 0.0, Some(Unit::Radian), "Commanded bank angle mu (input u3 of eq. 26)"),
    Variable::input(
        "sigma_T",
        1.0,
        None,
        "Loss-of-effectiveness factor of the thrust, applied T = sigma_T T (eq. 2); scenario = 1 multiplies it by the paper's sigma_T(t)",
    ),
    Variable::input("sigma_n", 1.0, None, "Loss-of-effectiveness factor of the load factor (eq. 2); scenario = 1 multiplies it by the paper's sigma_n(t)"),
    Variable::input("sigma_mu", 1.0, None, "Loss-of-effectiveness factor of the bank angle (eq. 2); scenario = 1 multiplies it by the paper's sigma_mu(t)"),
    Variable::input("w_V", 0.0, Some(Unit::MetrePerSecondSquared), "Additive disturbance on V' (eq. 1); scenario = 1 adds 0.2 cos(2t)"),
    Variable::input("w_gamma", 0.0, Some(Unit::RadianPerSecond), "Additive disturbance on gamma' (eq. 1); scenario = 1 adds 0.0002 sin(t)"),
    Variable::input("w_chi", 0.0, Some(Unit::RadianPerSecond), "Additive disturbance on chi' (eq. 1); scenario = 1 adds 0.0002 cos(t)"),
    Variable::output("V", Some(Unit::MetrePerSecond), &[], "Airspeed V (state x1 of eq. 25)"),
    Variable::output("gamma", Some(Unit::Radian), &[], "Flight-path angle gamma (state x2 of eq. 25)"),
    Variable::output("chi", Some(Unit::Radian), &[], "Heading angle chi (state x3 of eq. 25)"),
];

const LIMITS: [Variable; 7] = [
    Variable::parameter("T_max", 113_868.0, Some(Unit::Newton), "Maximum thrust T_max (Table 1); used when saturate = true"),
    Variable::parameter("n_max", 7.0, None, "Maximum load factor n_max (Table 1); used when saturate = true"),
    Variable::boolean("saturate", false, "Clamp the commanded T to [0, T_max] and n to [-n_max, n_max] at the actuator (not in the paper)"),
    Variable::bounded("V0", 300.0, 1e-3, 1e4, Some(Unit::MetrePerSecond), "Initial airspeed V(0) (Section 4: 300 m/s)"),
    Variable::bounded("gamma0", 0.0, -1.5, 1.5, Some(Unit::Radian), "Initial flight-path angle gamma(0)"),
    Variable::bounded("chi0", 0.0, -1e3, 1e3, Some(Unit::Radian), "Initial heading chi(0)"),
    STEP,
];

const SCENARIO_VARIABLE: Variable = Variable::integer(
    "scenario",
    1,
    0,
    1,
    "1: the paper's Section 4 faults and disturbance are built in (the sigma inputs multiply sigma(t), the w inputs add to w(t)); 0: from the inputs only",
);

const PARTS: [Variable; 12 + AIRFRAME_LEN] = concat(OWN, airframe());
static VARIABLES: [Variable; SCENARIO + 1] = concat(concat::<{ 12 + AIRFRAME_LEN }, 7, { SCENARIO }>(PARTS, LIMITS), [SCENARIO_VARIABLE]);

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
    /// time, x, u, sigma, w.
    const STATE_LEN: usize = 13;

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
        self.unit.do_step(h)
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
        let v = |i: usize| Vector3::new(s[i], s[i + 1], s[i + 2]);
        let u = &mut self.unit;
        (u.time, u.x, u.u, u.sigma, u.w) = (s[0], v(1), v(4), v(7), v(10));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::value_reference;

    #[test]
    fn value_references_name_their_variables() {
        let table = Plant::VARIABLES;
        for (vr, name) in [(T, "T"), (SIGMA_T, "sigma_T"), (W_V, "w_V"), (V, "V"), (RHO, "rho"), (T_MAX, "T_max"), (N_MAX, "n_max")] {
            assert_eq!(value_reference(table, name), Some(vr as u32), "{name}");
        }
        for (vr, name) in [(SATURATE, "saturate"), (V0, "V0"), (STEP_VR, "step"), (SCENARIO, "scenario")] {
            assert_eq!(value_reference(table, name), Some(vr as u32), "{name}");
        }
        assert_eq!(table.len(), SCENARIO + 1);
    }

    #[test]
    fn start_values_are_the_core_defaults() {
        let values = crate::variables::start_values(Plant::VARIABLES);
        let d = UavParams::default();
        assert_eq!(UavParams { t_max: values[T_MAX], n_max: values[N_MAX], ..airframe_params(&values, RHO) }, d);
        let trim = ftc::uav::Uav::new(d).trim(&Vector3::new(300.0, 0.0, 0.0));
        assert!((values[T] - trim[0]).abs() < 0.5, "T start {} vs trim {}", values[T], trim[0]);
    }
}

//! `UavPlant`: the 3-DOF point-mass aircraft of eq. (25)-(26) with the actuator
//! faults of eq. (2)-(4) and those beyond them ([`ftc::faults`]: an actuator locked in
//! place, an actuator bias, a sensor bias), a thin wrapper around [`ftc::cosim::PlantUnit`].

use ftc::cosim::{PlantProfiles, PlantUnit};
use ftc::faults::Stuck;
use ftc::preset::{paper_disturbance, paper_faults};
use ftc::uav::UavParams;
use ftc::Divergence;
use nalgebra::Vector3;

use crate::model::{airframe_params, paper_scenario, set_vector3, vector3, Model, AIRFRAME, STEP};
use crate::variables::{Unit, Variable};

/// Inputs the derivative of V depends on (eq. 26): the state and every input of its row
/// (an actuator's bias acts as its command does).
const DER_V: &[usize] = &[V, GAMMA, T, N, SIGMA_T, SIGMA_N, W_V, BIAS_T, BIAS_N];
const DER_GAMMA: &[usize] = &[V, GAMMA, N, MU, SIGMA_N, SIGMA_MU, W_GAMMA, BIAS_N, BIAS_MU];
const DER_CHI: &[usize] = &[V, GAMMA, N, MU, SIGMA_N, SIGMA_MU, W_CHI, BIAS_N, BIAS_MU];

/// A stuck time: a parameter in seconds, at least 0.
const fn stuck_at(name: &'static str, description: &'static str) -> Variable {
    Variable { min: Some(0.0), ..Variable::parameter(name, 0.0, Some(Unit::Second), description) }
}

/// The plant's snapshot ([`Model::save`]): time, then the state x, the held command u,
/// the LOE factors sigma, the disturbance w and the actuator bias b, three values each, then
/// the commands frozen by a lock-in-place ([`Stuck::to_array`]); where each part starts.
mod snapshot {
    pub const TIME: usize = 0;
    pub const X: usize = 1;
    pub const U: usize = X + 3;
    pub const SIGMA: usize = U + 3;
    pub const W: usize = SIGMA + 3;
    pub const BIAS: usize = W + 3;
    pub const STUCK: usize = BIAS + 3;
    pub const LEN: usize = STUCK + 6;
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
    DER_V_VR = Variable::derivative("der(V)", V, Some(Unit::MetrePerSecondSquared), DER_V, "Airspeed rate V' (eq. 26)"),
    DER_GAMMA_VR = Variable::derivative("der(gamma)", GAMMA, Some(Unit::RadianPerSecond), DER_GAMMA, "Flight-path angle rate gamma' (eq. 26)"),
    DER_CHI_VR = Variable::derivative("der(chi)", CHI, Some(Unit::RadianPerSecond), DER_CHI, "Heading rate chi' (eq. 26)"),
    TIME = Variable::time(),
    STUCK_T = Variable::boolean("stuck_T", false, "Lock-in-place of the thrust (scenario actuator_faults.T.stuck_at; not in the paper): from stuck_T_at on, the delivered thrust stays at the command held then"),
    STUCK_N = Variable::boolean("stuck_n", false, "Lock-in-place of the load factor (actuator_faults.n.stuck_at): from stuck_n_at on, the delivered n stays at the command held then"),
    STUCK_MU = Variable::boolean("stuck_mu", false, "Lock-in-place of the bank angle (actuator_faults.mu.stuck_at): from stuck_mu_at on, the delivered mu stays at the command held then"),
    STUCK_T_AT = stuck_at("stuck_T_at", "Time from which the thrust is stuck (with stuck_T = true): frozen at the first communication point at or after it (Model Exchange: at this time event)"),
    STUCK_N_AT = stuck_at("stuck_n_at", "Time from which the load factor is stuck (with stuck_n = true)"),
    STUCK_MU_AT = stuck_at("stuck_mu_at", "Time from which the bank angle is stuck (with stuck_mu = true)"),
    BIAS_T = Variable::input("bias_T", 0.0, Some(Unit::Newton), "Additive thrust bias (actuator_faults.T.bias): the delivered thrust is the (held or stuck) command plus it, before sigma_T acts (eq. 2)"),
    BIAS_N = Variable::input("bias_n", 0.0, None, "Additive load-factor bias (actuator_faults.n.bias), added to the delivered n"),
    BIAS_MU = Variable::input("bias_mu", 0.0, Some(Unit::Radian), "Additive bank-angle bias (actuator_faults.mu.bias), added to the delivered mu"),
    BIAS_V = Variable::input("bias_V", 0.0, Some(Unit::MetrePerSecond), "Airspeed sensor bias (sensor_faults.V.bias): V_meas = V + bias_V"),
    BIAS_GAMMA = Variable::input("bias_gamma", 0.0, Some(Unit::Radian), "Flight-path angle sensor bias (sensor_faults.gamma.bias): gamma_meas = gamma + bias_gamma"),
    BIAS_CHI = Variable::input("bias_chi", 0.0, Some(Unit::Radian), "Heading sensor bias (sensor_faults.chi.bias): chi_meas = chi + bias_chi"),
    V_MEAS = Variable::output("V_meas", Some(Unit::MetrePerSecond), &[V, BIAS_V], "Measured airspeed V + bias_V: what a controller under a sensor fault receives as V"),
    GAMMA_MEAS = Variable::output("gamma_meas", Some(Unit::Radian), &[GAMMA, BIAS_GAMMA], "Measured flight-path angle gamma + bias_gamma"),
    CHI_MEAS = Variable::output("chi_meas", Some(Unit::Radian), &[CHI, BIAS_CHI], "Measured heading chi + bias_chi"),
}

/// The `UavPlant` FMU: inputs `u`, `sigma`, `w`, the actuator bias `b` and the sensor
/// bias; outputs `x = [V, gamma, chi]` (integrated states, no direct feedthrough) and the
/// measurement `x + sensor bias` (direct feedthrough of the sensor bias).
#[derive(Debug, Clone)]
pub struct Plant {
    unit: PlantUnit,
}

impl Plant {
    fn take_inputs(&mut self, values: &[f64]) {
        self.unit.u = vector3(values, T);
        self.unit.sigma = vector3(values, SIGMA_T);
        self.unit.w = vector3(values, W_V);
        self.unit.bias = vector3(values, BIAS_T);
    }
}

impl Model for Plant {
    const IDENTIFIER: &'static str = "UavPlant";
    const DESCRIPTION: &'static str =
        "3-DOF point-mass UAV of Zhou & Xu (2015), eq. (25)-(26), with loss-of-effectiveness actuator faults and additive disturbance; \
        also stuck and biased actuators and biased sensors";
    const DOCUMENTATION: &'static str = "<p>Integrates the point-mass aircraft of eq. (26) with classic RK4 sub-steps of at most \
        <code>step</code>, the inputs held over each communication step. The commanded input u = [T, n, mu] is applied as \
        sigma u (eq. 2). With <code>scenario</code> = 1 the paper's Section 4 fault profile (thrust ramp to 0.4 at 30 s and back \
        at 50 s, sigma_n = 0.6 and sigma_mu = 0.8 after 20 s) multiplies the sigma inputs and w = [0.2 cos 2t, 0.0002 sin t, \
        0.0002 cos t] adds to the w inputs.</p><p>Faults beyond the paper's (the scenario's <code>actuator_faults</code> and \
        <code>sensor_faults</code>): with <code>stuck_T</code> (<code>stuck_n</code>, <code>stuck_mu</code>) true the delivered \
        command of that actuator stays, from <code>stuck_T_at</code> on, at the command it held then (Co-Simulation: at the first \
        communication point at or after that time; Model Exchange: at that time event); the inputs <code>bias_T</code>, \
        <code>bias_n</code>, <code>bias_mu</code> add to the delivered command, so the plant applies sigma (stuck(u) + bias). The \
        inputs <code>bias_V</code>, <code>bias_gamma</code>, <code>bias_chi</code> add to the outputs <code>V_meas</code>, \
        <code>gamma_meas</code>, <code>chi_meas</code>: a master that models a sensor fault connects those to the controller's \
        V, gamma, chi; the true state is unbiased. At their defaults none of this acts.</p><p>A state with V &le; 0 or cos(gamma) = 0 is singular: <code>fmi2DoStep</code> \
        returns fmi2Discard, <code>fmi2GetBooleanStatus(fmi2Terminated)</code> is true and \
        <code>fmi2GetRealStatus(fmi2LastSuccessfulTime)</code> gives the last good sub-step.</p>";
    const VARIABLES: &'static [Variable] = &VARIABLES;
    const STATE_LEN: usize = snapshot::LEN;
    const LAYOUT_VERSION: u32 = 2;

    fn build(values: &[f64], start_time: f64) -> Result<Self, String> {
        let params = UavParams {
            t_max: values[T_MAX],
            n_max: values[N_MAX],
            saturate: values[SATURATE] != 0.0,
            ..airframe_params(values, RHO)
        };
        let profiles = paper_scenario(values, SCENARIO)
            .then(|| PlantProfiles { faults: paper_faults().to_array(), disturbance: paper_disturbance().to_array() });
        let stuck = Stuck::new([STUCK_T, STUCK_N, STUCK_MU].map(|vr| (values[vr] != 0.0).then_some(values[vr + 3])));
        let mut unit = PlantUnit::new(params, vector3(values, V0), values[STEP_VR], profiles).with_stuck(stuck);
        unit.time = start_time;
        let mut plant = Plant { unit };
        plant.take_inputs(values);
        Ok(plant)
    }

    fn outputs(&mut self, values: &mut [f64]) -> Result<(), Divergence> {
        set_vector3(values, V, &self.unit.x);
        set_vector3(values, V_MEAS, &(self.unit.x + vector3(values, BIAS_V)));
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
        let stuck = u.stuck.to_array();
        [&[u.time][..], u.x.as_slice(), u.u.as_slice(), u.sigma.as_slice(), u.w.as_slice(), u.bias.as_slice(), &stuck]
            .concat()
    }

    fn restore(&mut self, s: &[f64]) {
        use snapshot::*;
        let v = |i: usize| Vector3::new(s[i], s[i + 1], s[i + 2]);
        let u = &mut self.unit;
        (u.time, u.x, u.u, u.sigma, u.w, u.bias) = (s[TIME], v(X), v(U), v(SIGMA), v(W), v(BIAS));
        u.stuck.restore(&s[STUCK..LEN]);
    }

    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(self.unit.x.as_slice());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.unit.x = Vector3::from_column_slice(x);
    }

    /// Eq. (26) at the model's time: `x' = f(x, sigma(t) (stuck(u) + b)) + w(t)`.
    fn derivatives(&mut self, values: &[f64], dx: &mut [f64]) -> Result<(), Divergence> {
        self.take_inputs(values);
        let rates = self.unit.rates(self.unit.time, &self.unit.x).map_err(|r| Divergence::new(self.unit.time, r))?;
        dx.copy_from_slice(rates.as_slice());
        Ok(())
    }

    /// `PlantUnit::jacobian`: der(x) with respect to `x`, `u`, `sigma`, `w`, `b` (eq. 26);
    /// the measurement outputs `x + sensor bias` have the identity in both.
    fn partials(&mut self, values: &[f64], out: &mut dyn FnMut(usize, usize, f64)) -> Result<(), Divergence> {
        self.take_inputs(values);
        let t = self.unit.time;
        let jac = self.unit.jacobian(t).map_err(|r| Divergence::new(t, r))?;
        let knowns =
            [V, GAMMA, CHI, T, N, MU, SIGMA_T, SIGMA_N, SIGMA_MU, W_V, W_GAMMA, W_CHI, BIAS_T, BIAS_N, BIAS_MU];
        for (i, unknown) in [DER_V_VR, DER_GAMMA_VR, DER_CHI_VR].into_iter().enumerate() {
            for (j, &known) in knowns.iter().enumerate() {
                out(unknown, known, jac[(i, j)]);
            }
        }
        for i in 0..3 {
            out(V_MEAS + i, V + i, 1.0);
            out(V_MEAS + i, BIAS_V + i, 1.0);
        }
        Ok(())
    }

    /// The built-in profiles' breakpoints and the stuck times.
    fn next_time_event(&self) -> Option<f64> {
        let t = self.unit.time;
        self.unit.next_breakpoint(t).into_iter().chain(self.unit.stuck.next_breakpoint(t)).reduce(f64::min)
    }

    fn out_of_bounds(&self) -> bool {
        false
    }

    fn project(&mut self) {}

    /// At a stuck time: the actuator freezes at the command input it holds then.
    fn update_discrete(&mut self, values: &[f64]) -> bool {
        let before = self.unit.stuck.to_array();
        self.unit.stuck.observe(self.unit.time, &vector3(values, T));
        before != self.unit.stuck.to_array()
    }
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
        for (vr, name) in [
            (STUCK_T, "stuck_T"),
            (STUCK_MU_AT, "stuck_mu_at"),
            (BIAS_T, "bias_T"),
            (BIAS_V, "bias_V"),
            (V_MEAS, "V_meas"),
            (CHI_MEAS, "chi_meas"),
        ] {
            assert_eq!(value_reference(table, name), Some(vr as u32), "{name}");
        }
        assert_eq!(states(table), [V, GAMMA, CHI]);
    }

    #[test]
    fn start_values_are_the_core_defaults() {
        let values = start_values(Plant::VARIABLES);
        let d = UavParams::default();
        assert_eq!(UavParams { t_max: values[T_MAX], n_max: values[N_MAX], ..airframe_params(&values, RHO) }, d);
        let trim = ftc::plant::Plant::trim(&ftc::uav::Uav::new(d), &Vector3::new(300.0, 0.0, 0.0));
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

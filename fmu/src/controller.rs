//! `FtcController`: the auxiliary system (eq. 8-11, Remark 1), the reconfigurable
//! controller (eq. 17-21) or the baseline (Section 4.1), the input filter (eq. 19)
//! and the reference models (Section 4), a thin wrapper around
//! [`ftc::cosim::ControllerUnit`].

use ftc::controller::{ControllerState, CONTROLLER_STATES};
use ftc::cosim::ControllerUnit;
use ftc::fdi::FdiRule;
use ftc::gains::Gains;
use ftc::plant::NonAffinePlant;
use ftc::preset::paper_reference;
use ftc::reference::ReferenceModel;
use ftc::{ControllerKind, Design, Divergence};
use nalgebra::{SVector, Vector3};

use crate::model::{airframe_params, paper_scenario, set_vector3, vector3, Model, AIRFRAME, STEP};
use crate::variables::{derivatives, states, Unit, Variable};

/// Inputs and states the control `u` depends on directly: all of them.
const ALL: &[usize] = &[
    V,
    GAMMA,
    CHI,
    R_V,
    R_GAMMA,
    R_CHI,
    X_HAT_V,
    X_HAT_GAMMA,
    X_HAT_CHI,
    SIGMA_HAT_T,
    SIGMA_HAT_N,
    SIGMA_HAT_MU,
    M,
    U_N_T,
    U_N_N,
    U_N_MU,
    V_M,
    GAMMA_M,
    GAMMA_M_DOT,
    CHI_M,
];

const fn gain(name: &'static str, start: f64, unit: Option<Unit>, description: &'static str) -> Variable {
    Variable::parameter(name, start, unit, description)
}

crate::variable_table! { VARIABLES;
    V = Variable::input("V", 300.0, Some(Unit::MetrePerSecond), "Measured airspeed V (plant output)"),
    GAMMA = Variable::input("gamma", 0.0, Some(Unit::Radian), "Measured flight-path angle gamma (plant output)"),
    CHI = Variable::input("chi", 0.0, Some(Unit::Radian), "Measured heading chi (plant output)"),
    R_V = Variable::input("r_V", 300.0, Some(Unit::MetrePerSecond), "Airspeed reference r_V (ignored when scenario = 1: 300 m/s)"),
    R_GAMMA = Variable::input("r_gamma", 0.0, Some(Unit::Radian), "Flight-path reference r_gamma (ignored when scenario = 1: the paper's 5 deg plateau)"),
    R_CHI = Variable::input("r_chi", 0.0, Some(Unit::Radian), "Heading reference r_chi (ignored when scenario = 1: 30 deg sin(pi t / 18))"),
    T = Variable::output("T", Some(Unit::Newton), ALL, "Commanded thrust T of the control law u (eq. 21)"),
    N = Variable::output("n", None, ALL, "Commanded load factor n of the control law u (eq. 21)"),
    MU = Variable::output("mu", Some(Unit::Radian), ALL, "Commanded bank angle mu of the control law u (eq. 21)"),
    SIGMA_HAT_T = Variable::output("sigma_hat_T", None, &[], "Estimated loss-of-effectiveness factor of the thrust sigma^_T (eq. 9)"),
    SIGMA_HAT_N = Variable::output("sigma_hat_n", None, &[], "Estimated loss-of-effectiveness factor of the load factor sigma^_n (eq. 9)"),
    SIGMA_HAT_MU = Variable::output("sigma_hat_mu", None, &[], "Estimated loss-of-effectiveness factor of the bank angle sigma^_mu (eq. 9)"),
    V_HAT = Variable::output("V_hat", Some(Unit::MetrePerSecond), &[V, X_HAT_V], "Auxiliary-system estimate of the airspeed (x^ of eq. 8; V for the baseline)"),
    GAMMA_HAT = Variable::output("gamma_hat", Some(Unit::Radian), &[GAMMA, X_HAT_GAMMA], "Auxiliary-system estimate of gamma (x^ of eq. 8; gamma for the baseline)"),
    CHI_HAT = Variable::output("chi_hat", Some(Unit::Radian), &[CHI, X_HAT_CHI], "Auxiliary-system estimate of chi (x^ of eq. 8; chi for the baseline)"),
    M = Variable::output("m", None, &[], "Adaptive sliding gain m (eq. 11)"),
    V_M = Variable::output("V_m", Some(Unit::MetrePerSecond), &[], "Airspeed reference model output V_m"),
    GAMMA_M = Variable::output("gamma_m", Some(Unit::Radian), &[], "Flight-path reference model output gamma_m"),
    CHI_M = Variable::output("chi_m", Some(Unit::Radian), &[], "Heading reference model output chi_m"),
    GAMMA1 = gain("gamma1", 2.0, None, "Adaptation gain gamma1 of the LOE estimate (eq. 9)"),
    G = gain("G", 1000.0, None, "Growth rate G of the sliding gain, m' = G x~^T x~ (eq. 11)"),
    DELTA0 = gain("delta0", 5.0, None, "delta0 of the smoothed sliding term (Remark 1)"),
    DELTA1 = gain("delta1", 0.0, None, "delta1 of the smoothed sliding term, delta = delta0 + delta1 ||x~|| (Remark 1)"),
    ZETA = gain("zeta", 50.0, Some(Unit::PerSecond), "Bandwidth zeta of the input filter u_n' = -zeta u_n + zeta u (eq. 19)"),
    A_V = gain("A_V", -2.0, Some(Unit::PerSecond), "Hurwitz matrix A of the auxiliary system (eq. 8), diagonal entry for V"),
    A_GAMMA = gain("A_gamma", -2.0, Some(Unit::PerSecond), "Hurwitz matrix A of the auxiliary system (eq. 8), diagonal entry for gamma"),
    A_CHI = gain("A_chi", -2.0, Some(Unit::PerSecond), "Hurwitz matrix A of the auxiliary system (eq. 8), diagonal entry for chi"),
    K_V = gain("K_V", 1.0, Some(Unit::PerSecond), "Tracking gain K (eq. 21, e^' = -K e^), diagonal entry for V"),
    K_GAMMA = gain("K_gamma", 1.0, Some(Unit::PerSecond), "Tracking gain K (eq. 21, e^' = -K e^), diagonal entry for gamma"),
    K_CHI = gain("K_chi", 1.0, Some(Unit::PerSecond), "Tracking gain K (eq. 21, e^' = -K e^), diagonal entry for chi"),
    P_V = gain("P_V", 0.3, None, "P = P^T > 0 of eq. (9)-(10), diagonal entry for V"),
    P_GAMMA = gain("P_gamma", 1800.0, None, "P = P^T > 0 of eq. (9)-(10), diagonal entry for gamma"),
    P_CHI = gain("P_chi", 2000.0, None, "P = P^T > 0 of eq. (9)-(10), diagonal entry for chi"),
    A_V_REF = gain("a_V", 1.0, Some(Unit::PerSecond), "Bandwidth a_V of the airspeed reference model V_m' = -a_V (V_m - r_V)"),
    M0 = gain("m0", 0.15, None, "Initial sliding gain m(0) > 0 (eq. 11)"),
    M_MAX = Variable::bounded(
        "m_max",
        0.0,
        0.0,
        1e12,
        None,
        "Upper bound on the sliding gain m (not in the paper); 0 = unbounded as in the paper. 0.3 makes sampled loops fly at larger steps",
    ),
    SIGMA_MIN_T = gain("sigma_min_T", 0.2, None, "Lower projection bound of sigma^_T (eq. 9)"),
    SIGMA_MIN_N = gain("sigma_min_n", 0.2, None, "Lower projection bound of sigma^_n (eq. 9)"),
    SIGMA_MIN_MU = gain("sigma_min_mu", 0.2, None, "Lower projection bound of sigma^_mu (eq. 9)"),
    SIGMA_MAX_T = gain("sigma_max_T", 1.2, None, "Upper projection bound of sigma^_T (eq. 9)"),
    SIGMA_MAX_N = gain("sigma_max_n", 1.2, None, "Upper projection bound of sigma^_n (eq. 9)"),
    SIGMA_MAX_MU = gain("sigma_max_mu", 1.2, None, "Upper projection bound of sigma^_mu (eq. 9)"),
    SIGMA_HAT0_T = gain("sigma_hat0_T", 1.0, None, "Initial LOE estimate sigma^_T(0)"),
    SIGMA_HAT0_N = gain("sigma_hat0_n", 1.0, None, "Initial LOE estimate sigma^_n(0)"),
    SIGMA_HAT0_MU = gain("sigma_hat0_mu", 1.0, None, "Initial LOE estimate sigma^_mu(0)"),
    RHO = AIRFRAME[0],
    W = AIRFRAME[1],
    S = AIRFRAME[2],
    CD0 = AIRFRAME[3],
    K = AIRFRAME[4],
    G_GRAVITY = AIRFRAME[5],
    FTC = Variable::boolean("ftc", true, "true: auxiliary system and reconfigurable controller (eq. 8-21); false: the baseline without FTC (Section 4.1)"),
    STEP_VR = STEP,
    SCENARIO = Variable::integer("scenario", 1, 0, 1, "1: the paper's Section 4 references are built in (the r inputs are ignored); 0: references from the r inputs"),
    DESIGN = Variable::integer(
        "design",
        0,
        0,
        1,
        "0: the paper's design with the gain parameters above; 1: the robust design (its own gains, the gain parameters are ignored): \
         bounded sliding gain m_max = 0.3, command limited to T in [0, 113868 N], |n| <= 7, |mu| <= 160 deg with anti-windup, LOE \
         estimation from the delivered command, measurement extrapolated over the communication step; flies communication steps up to 20 ms",
    ),
    X_HAT_V = Variable::state("x_hat_V", Some(Unit::MetrePerSecond), "Auxiliary-system state x^ for V (eq. 8; constant for the baseline)"),
    X_HAT_GAMMA = Variable::state("x_hat_gamma", Some(Unit::Radian), "Auxiliary-system state x^ for gamma (eq. 8; constant for the baseline)"),
    X_HAT_CHI = Variable::state("x_hat_chi", Some(Unit::Radian), "Auxiliary-system state x^ for chi (eq. 8; constant for the baseline)"),
    U_N_T = Variable::state("u_n_T", Some(Unit::Newton), "Filtered thrust u_n of the input filter (eq. 19)"),
    U_N_N = Variable::state("u_n_n", None, "Filtered load factor u_n of the input filter (eq. 19)"),
    U_N_MU = Variable::state("u_n_mu", Some(Unit::Radian), "Filtered bank angle u_n of the input filter (eq. 19)"),
    GAMMA_M_DOT = Variable::state("gamma_m_dot", Some(Unit::RadianPerSecond), "Rate gamma_m' of the second-order flight-path reference model"),
    DER_X_HAT_V = Variable::derivative("der(x_hat_V)", X_HAT_V, Some(Unit::MetrePerSecondSquared), ALL, "x^' for V (eq. 8)"),
    DER_X_HAT_GAMMA = Variable::derivative("der(x_hat_gamma)", X_HAT_GAMMA, Some(Unit::RadianPerSecond), ALL, "x^' for gamma (eq. 8)"),
    DER_X_HAT_CHI = Variable::derivative("der(x_hat_chi)", X_HAT_CHI, Some(Unit::RadianPerSecond), ALL, "x^' for chi (eq. 8)"),
    DER_SIGMA_HAT_T = Variable::derivative("der(sigma_hat_T)", SIGMA_HAT_T, Some(Unit::PerSecond), ALL, "Projected adaptive law sigma^_T' (eq. 9)"),
    DER_SIGMA_HAT_N = Variable::derivative("der(sigma_hat_n)", SIGMA_HAT_N, Some(Unit::PerSecond), ALL, "Projected adaptive law sigma^_n' (eq. 9)"),
    DER_SIGMA_HAT_MU = Variable::derivative("der(sigma_hat_mu)", SIGMA_HAT_MU, Some(Unit::PerSecond), ALL, "Projected adaptive law sigma^_mu' (eq. 9)"),
    DER_M = Variable::derivative("der(m)", M, Some(Unit::PerSecond), ALL, "Sliding-gain growth m' = G x~^T x~ (eq. 11)"),
    DER_U_N_T = Variable::derivative("der(u_n_T)", U_N_T, None, ALL, "Input filter u_n' = -zeta u_n + zeta u for T (eq. 19), N/s"),
    DER_U_N_N = Variable::derivative("der(u_n_n)", U_N_N, Some(Unit::PerSecond), ALL, "Input filter u_n' for n (eq. 19)"),
    DER_U_N_MU = Variable::derivative("der(u_n_mu)", U_N_MU, Some(Unit::RadianPerSecond), ALL, "Input filter u_n' for mu (eq. 19)"),
    DER_V_M = Variable::derivative("der(V_m)", V_M, Some(Unit::MetrePerSecondSquared), &[V_M, R_V], "V_m' = -a_V (V_m - r_V)"),
    DER_GAMMA_M = Variable::derivative("der(gamma_m)", GAMMA_M, Some(Unit::RadianPerSecond), &[GAMMA_M_DOT], "gamma_m' = gamma_m_dot"),
    DER_GAMMA_M_DOT = Variable::derivative("der(gamma_m_dot)", GAMMA_M_DOT,
        None,
        &[GAMMA_M, GAMMA_M_DOT, R_GAMMA],
        "gamma_m'' = -9 gamma_m - 6 gamma_m' + 9 r_gamma (rad/s2)",
    ),
    DER_CHI_M = Variable::derivative("der(chi_m)", CHI_M, Some(Unit::RadianPerSecond), &[CHI_M, R_CHI], "chi_m' = -chi_m + r_chi"),
    TIME = Variable::time(),
    FAULT_T = Variable::flag("fault_T", "Fault flag of the thrust: 1 - sigma^_T has stayed at or above fdi_threshold for fdi_persistence (cleared below fdi_threshold - fdi_hysteresis)"),
    FAULT_N = Variable::flag("fault_n", "Fault flag of the load factor (the rule of fault_T on sigma^_n)"),
    FAULT_MU = Variable::flag("fault_mu", "Fault flag of the bank angle (the rule of fault_T on sigma^_mu)"),
    FDI_THRESHOLD = Variable::bounded("fdi_threshold", 0.2, 0.0, 1.0, None, "Estimated loss of effectiveness 1 - sigma^ at or above which an actuator is flagged faulty (after fdi_persistence)"),
    FDI_PERSISTENCE = Variable::bounded("fdi_persistence", 0.25, 0.0, 1e6, Some(Unit::Second), "How long 1 - sigma^ must stay beyond the threshold (or back below it less the hysteresis) before a flag changes"),
    FDI_HYSTERESIS = Variable::bounded("fdi_hysteresis", 0.08, 0.0, 1.0, None, "A flag is lowered only once 1 - sigma^ stays below fdi_threshold - fdi_hysteresis"),
    GOVERNOR = Variable::boolean(
        "governor",
        false,
        "Reference governor (gains.governor; not in the paper; false in both designs): the reference models follow the mission's commands bounded to what the actuators deliver at the estimated effectiveness sigma^ and the limits (turn rate from sigma^_n n_max and sigma^_mu mu_max, climb and acceleration from the thrust margin over drag)",
    ),
    R_GOV_V = Variable::output("r_gov_V", Some(Unit::MetrePerSecond), ALL, "Governed airspeed command that V_m follows: r_V itself with governor = false or where the mission is feasible"),
    R_GOV_GAMMA = Variable::output("r_gov_gamma", Some(Unit::Radian), ALL, "Governed flight-path command that gamma_m follows (r_gamma where feasible)"),
    R_GOV_CHI = Variable::output("r_gov_chi", Some(Unit::Radian), ALL, "Governed heading command that chi_m follows (r_chi where feasible)"),
}

fn diagonal(values: &[f64], vr: usize) -> [f64; 3] {
    vector3(values, vr).into()
}

/// The gains (the scenario's `gains`, `docs/reference.md`) from their parameters; the detection rule's and the
/// governor's apply to either design.
fn gains(v: &[f64]) -> Gains {
    let gains = match Design::from_index(v[DESIGN] as i64) {
        Some(Design::Robust) => Design::Robust.gains(),
        _ => paper_gains(v),
    };
    Gains {
        fdi: FdiRule { threshold: v[FDI_THRESHOLD], persistence: v[FDI_PERSISTENCE], hysteresis: v[FDI_HYSTERESIS] },
        governor: v[GOVERNOR] != 0.0,
        ..gains
    }
}

/// The gains (the scenario's `gains`, `docs/reference.md`) from their parameters.
fn paper_gains(v: &[f64]) -> Gains {
    Gains {
        gamma1: v[GAMMA1],
        g: v[G],
        delta0: v[DELTA0],
        delta1: v[DELTA1],
        zeta: v[ZETA],
        a: diagonal(v, A_V),
        k: diagonal(v, K_V),
        p: diagonal(v, P_V),
        a_v: v[A_V_REF],
        m0: v[M0],
        m_max: (v[M_MAX] > 0.0).then_some(v[M_MAX]),
        sigma_min: diagonal(v, SIGMA_MIN_T),
        sigma_max: diagonal(v, SIGMA_MAX_T),
        sigma_hat0: diagonal(v, SIGMA_HAT0_T),
        ..Gains::default()
    }
}

/// The `FtcController` FMU: inputs the measurement `x` and the reference `r`; output
/// the control `u` (direct feedthrough) and the estimates.
#[derive(Debug, Clone)]
pub struct FtcController {
    unit: ControllerUnit,
    /// The control last handed out at this communication point. The step holds it,
    /// since it is what the plant receives: under a Gauss-Seidel master it is u of
    /// the current inputs anyway; a Jacobi-type master reads it before it sets the
    /// new measurement, and the auxiliary system (eq. 8) must see the applied u.
    handed_out: Option<Vector3<f64>>,
}

impl FtcController {
    fn take_inputs(&mut self, values: &[f64]) {
        self.unit.x = vector3(values, V);
        self.unit.r = vector3(values, R_V);
    }
}

impl Model for FtcController {
    const IDENTIFIER: &'static str = "FtcController";
    const DESCRIPTION: &'static str =
        "Robust fault-tolerant controller of Zhou & Xu (2015): adaptive sliding-mode auxiliary system \
        (eq. 8-11) and reconfigurable dynamic-inversion controller (eq. 17-21) for the non-affine UAV";
    const DOCUMENTATION: &'static str = "<p>Estimates the state x^ and the loss-of-effectiveness factors sigma^ with the auxiliary \
        system of eq. (8)-(11) and computes the control u of eq. (21) from the measured x and the reference models. u depends \
        directly on the inputs (direct feedthrough): set V, gamma, chi before reading T, n, mu. The controller is built at \
        <code>fmi2ExitInitializationMode</code> from the current inputs V, gamma, chi (x^(0) = x(0), x_m(0) = x(0), u_n(0) = \
        trim), so a master should propagate the plant's initial outputs to them during initialization. With <code>ftc</code> \
        = false it is the baseline dynamic inversion of Section 4.1.</p><p>With <code>governor</code> = true (not in the paper) \
        the reference models follow the governed commands <code>r_gov_V</code>, <code>r_gov_gamma</code>, <code>r_gov_chi</code>: \
        the mission's bounded to what the damaged aircraft can deliver at the estimated effectiveness; they equal the mission's \
        wherever it is feasible, and always with governor = false.</p>";
    const VARIABLES: &'static [Variable] = &VARIABLES;
    /// time, the 14 controller states, whether a control was handed out and which,
    /// whether the last step extrapolated its measurement, the held and the extrapolated
    /// one, then the fault detector's memory.
    const STATE_LEN: usize = 1 + CONTROLLER_STATES + 4 + 7 + 6;
    const LAYOUT_VERSION: u32 = 3;

    fn build(values: &[f64], start_time: f64) -> Result<Self, String> {
        let kind = if values[FTC] != 0.0 { ControllerKind::Ftc } else { ControllerKind::Baseline };
        let references = paper_scenario(values, SCENARIO).then(|| paper_reference().to_array());
        let x0 = vector3(values, V);
        if let Some(reason) = ftc::uav::Uav::new(airframe_params(values, RHO)).singular_state(&x0) {
            return Err(format!("the measured initial state V, gamma, chi = {x0:?} is singular: {reason}"));
        }
        let mut unit =
            ControllerUnit::new(airframe_params(values, RHO), kind, &gains(values), x0, values[STEP_VR], references);
        unit.time = start_time;
        let mut controller = FtcController { unit, handed_out: None };
        controller.take_inputs(values);
        Ok(controller)
    }

    /// The estimates and states first: they stay readable when the law itself fails.
    fn outputs(&mut self, values: &mut [f64]) -> Result<(), Divergence> {
        self.take_inputs(values);
        let s = &self.unit.state;
        set_vector3(values, SIGMA_HAT_T, &s.sigma_hat);
        set_vector3(values, V_HAT, &self.unit.estimate());
        values[M] = s.m;
        set_vector3(values, V_M, &ReferenceModel::output(&s.reference));
        set_vector3(values, X_HAT_V, &s.x_hat);
        set_vector3(values, U_N_T, &s.u_n);
        values[GAMMA_M_DOT] = s.reference[2];
        set_vector3(values, R_GOV_V, &self.unit.governed(self.unit.time));
        for (vr, flag) in [FAULT_T, FAULT_N, FAULT_MU].into_iter().zip(self.unit.detector.flags()) {
            values[vr] = f64::from(u8::from(flag));
        }
        let u = self.unit.output()?;
        self.handed_out = Some(u);
        set_vector3(values, T, &u);
        Ok(())
    }

    fn do_step(&mut self, values: &[f64], h: f64) -> Result<(), Divergence> {
        self.take_inputs(values);
        let u = match self.handed_out.take() {
            Some(u) => u,
            None => self.unit.output()?,
        };
        self.unit.do_step_applying(u, h)
    }

    fn time(&self) -> f64 {
        self.unit.time
    }

    fn set_time(&mut self, t: f64) {
        self.unit.time = t;
    }

    fn save(&self) -> Vec<f64> {
        let handed_out = self.handed_out.map_or([0.0; 4], |u| [1.0, u[0], u[1], u[2]]);
        let extrapolated = self.unit.extrapolated.map_or([0.0; 7], |(x, e)| [1.0, x[0], x[1], x[2], e[0], e[1], e[2]]);
        let detector = self.unit.detector.to_array();
        [&[self.unit.time][..], self.unit.state.to_vector().as_slice(), &handed_out, &extrapolated, &detector].concat()
    }

    fn restore(&mut self, s: &[f64]) {
        let h = 1 + CONTROLLER_STATES;
        self.unit.time = s[0];
        self.unit.state = ControllerState::from_vector(&SVector::from_column_slice(&s[1..h]));
        self.handed_out = (s[h] == 1.0).then(|| vector3(s, h + 1));
        let e = h + 4;
        self.unit.extrapolated = (s[e] == 1.0).then(|| (vector3(s, e + 1), vector3(s, e + 4)));
        self.unit.detector.restore(&s[e + 7..]);
    }

    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(self.unit.state.to_vector().as_slice());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.unit.state = ControllerState::from_vector(&SVector::from_column_slice(x));
    }

    /// Eq. (8), (9), (11), (19) and the reference models with the control `u` of
    /// eq. (21) just computed for the outputs.
    fn derivatives(&mut self, values: &[f64], dx: &mut [f64]) -> Result<(), Divergence> {
        self.take_inputs(values);
        let u = vector3(values, T);
        let t = self.unit.time;
        let rates = self.unit.controller().rates(&self.unit.x, &u, &self.unit.state, &self.unit.reference(t));
        dx.copy_from_slice(rates.to_vector().as_slice());
        Ok(())
    }

    /// `ControllerUnit::jacobian`: the control `u` (eq. 21), der(state) and the governed
    /// commands `r_gov` with respect to the states, the measurement and the references; the
    /// estimate `x^` outputs (a state, or the measurement for the baseline) have the identity.
    fn partials(&mut self, values: &[f64], out: &mut dyn FnMut(usize, usize, f64)) -> Result<(), Divergence> {
        self.take_inputs(values);
        let jac = self.unit.jacobian().map_err(|r| Divergence::new(self.unit.time, r))?;
        let states = states(&VARIABLES);
        let knowns = states.iter().copied().chain([V, GAMMA, CHI, R_V, R_GAMMA, R_CHI]);
        let unknowns = [T, N, MU].into_iter().chain(derivatives(&VARIABLES)).chain([R_GOV_V, R_GOV_GAMMA, R_GOV_CHI]);
        for (i, unknown) in unknowns.enumerate() {
            for (j, known) in knowns.clone().enumerate() {
                out(unknown, known, jac[(i, j)]);
            }
        }
        let estimated = match self.unit.controller().kind() {
            ControllerKind::Ftc => [X_HAT_V, X_HAT_GAMMA, X_HAT_CHI],
            ControllerKind::Baseline => [V, GAMMA, CHI],
        };
        for (output, known) in [V_HAT, GAMMA_HAT, CHI_HAT].into_iter().zip(estimated) {
            out(output, known, 1.0);
        }
        Ok(())
    }

    fn next_time_event(&self) -> Option<f64> {
        self.unit.next_breakpoint(self.unit.time)
    }

    fn out_of_bounds(&self) -> bool {
        let mut projected = self.unit.state;
        self.unit.controller().project(&mut projected);
        projected != self.unit.state
    }

    fn project(&mut self) {
        let mut state = self.unit.state;
        self.unit.controller().project(&mut state);
        self.unit.state = state;
    }

    /// The fault flags' timers advance at every accepted step; a flag that is due to
    /// change asks for an event, where [`Model::update_discrete`] changes it.
    fn discrete_change_due(&mut self) -> bool {
        let (t, sigma_hat) = (self.unit.time, self.unit.state.sigma_hat.into());
        let mut probe = self.unit.detector;
        if probe.update(t, &sigma_hat) != self.unit.detector.flags() {
            return true;
        }
        self.unit.detector = probe;
        false
    }

    fn update_discrete(&mut self, _values: &[f64]) -> bool {
        let before = self.unit.detector.flags();
        before != self.unit.detector.update(self.unit.time, &self.unit.state.sigma_hat.into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::{start_values, value_reference};

    #[test]
    fn value_references_name_their_variables() {
        let table = FtcController::VARIABLES;
        let named = [
            (V, "V"),
            (R_V, "r_V"),
            (T, "T"),
            (SIGMA_HAT_T, "sigma_hat_T"),
            (V_HAT, "V_hat"),
            (M, "m"),
            (V_M, "V_m"),
            (GAMMA1, "gamma1"),
            (G, "G"),
            (A_V, "A_V"),
            (K_V, "K_V"),
            (P_V, "P_V"),
            (A_V_REF, "a_V"),
            (M_MAX, "m_max"),
            (SIGMA_MIN_T, "sigma_min_T"),
            (SIGMA_MAX_T, "sigma_max_T"),
            (SIGMA_HAT0_T, "sigma_hat0_T"),
            (RHO, "rho"),
            (G_GRAVITY, "g"),
            (FTC, "ftc"),
            (STEP_VR, "step"),
            (SCENARIO, "scenario"),
            (DESIGN, "design"),
            (GAMMA_M_DOT, "gamma_m_dot"),
        ];
        for (vr, name) in named {
            assert_eq!(value_reference(table, name), Some(vr as u32), "{name}");
        }
    }

    #[test]
    fn states_follow_the_controller_state_vector() {
        let expected = [
            X_HAT_V,
            X_HAT_GAMMA,
            X_HAT_CHI,
            SIGMA_HAT_T,
            SIGMA_HAT_N,
            SIGMA_HAT_MU,
            M,
            U_N_T,
            U_N_N,
            U_N_MU,
            V_M,
            GAMMA_M,
            GAMMA_M_DOT,
            CHI_M,
        ];
        assert_eq!(states(FtcController::VARIABLES), expected);
        assert_eq!(expected.len(), CONTROLLER_STATES);
    }

    #[test]
    fn start_values_are_the_papers_gains() {
        let mut values = start_values(FtcController::VARIABLES);
        assert_eq!(gains(&values), Gains::default());
        values[DESIGN] = 1.0;
        assert_eq!(gains(&values), Design::Robust.gains());
        values[GOVERNOR] = 1.0;
        assert_eq!(gains(&values), Gains { governor: true, ..Design::Robust.gains() });
    }

    #[test]
    fn time_events_are_the_reference_corners() {
        let mut controller = FtcController::build(&start_values(FtcController::VARIABLES), 0.0).unwrap();
        let mut events = vec![];
        while let Some(t) = controller.next_time_event() {
            events.push(t);
            controller.set_time(t);
        }
        assert_eq!(events, [15.0, 25.0, 35.0, 45.0], "r_gamma ramps up from 15 to 25 s and back from 35 to 45 s");
    }
}

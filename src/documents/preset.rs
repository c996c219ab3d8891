//! Named scenarios. `paper` is Section 4 of the paper as fixed in `docs/model.md` section 5.

use std::f64::consts::{FRAC_PI_2, PI};

use crate::channels::{PerActuator, PerState};
use crate::controller::ControllerKind;
use crate::design::Design;
use crate::faults::{ActuatorFaults, SensorFaults};
use crate::gains::Gains;
use crate::noise::Noise;
use crate::plants::BuiltIn;
use crate::quadrotor::QuadrotorParams;
use crate::scenario::{Mode, Scenario, Solver, DEFAULT_ATOL, DEFAULT_RTOL};
use crate::signal::{Signal, Sine};
use crate::uav::UavParams;

/// The preset a scenario document without `preset` starts from.
pub const DEFAULT: &str = "paper";

/// Every preset with a one-line description.
pub const PRESETS: [(&str, &str); 8] = [
    ("paper", "Section 4 of the paper: faults on all three actuators, continuous mode, RK4 at 1 ms"),
    ("paper-sampled", "the paper's scenario as a Gauss-Seidel co-simulation of the two units at 1 ms"),
    ("paper-sampled-bounded", "co-simulation at 10 ms with the sliding gain bounded (m_max = 0.3)"),
    ("nominal", "the paper's references without faults or disturbance"),
    ("robust", "the paper's scenario flown by the robust design (bounded m, command limits with anti-windup, actuator saturation on)"),
    ("robust-governed", "past the aircraft's limits: severe faults of T2's range (σT, σn, σμ each to 0.4 at 10, 20 and 30 s) flown by the robust design with the reference governor on; the figures show the fault flags and the governed reference"),
    ("quadrotor", "the Crazyflie 2.0 quadrotor flies a survey pattern with climbs (velocity references) through a damaged propeller (σT to 0.75 at 10 s) and degraded roll and pitch (σφ 0.6 at 20 s, σθ 0.8 at 30 s)"),
    ("quadrotor-robust", "the quadrotor preset flown by the robust design (bounded m, command limits with anti-windup, actuator saturation on)"),
];

/// The presets' names, in the order of the list.
pub fn names() -> Vec<&'static str> {
    PRESETS.iter().map(|(n, _)| *n).collect()
}

fn deg(v: f64) -> f64 {
    v.to_radians()
}

fn sine(amplitude: f64, omega: f64, phase: f64) -> Signal {
    Signal::Sine(Sine { amplitude, omega, phase, offset: 0.0 })
}

/// `r_gamma`: 0 until 15 s, 0.5 deg/s up to 5 deg at 25 s, held to 35 s, back to 0 at 45 s.
pub fn paper_reference() -> PerState<Signal> {
    PerState {
        v: Signal::Constant(300.0),
        gamma: Signal::Points(vec![[0.0, 0.0], [15.0, 0.0], [25.0, deg(5.0)], [35.0, deg(5.0)], [45.0, 0.0]]),
        chi: sine(deg(30.0), PI / 18.0, 0.0),
    }
}

/// The LOE factors of Section 4: a thrust ramp to 0.4 at 30 s and back to 1 at 50 s,
/// `sigma_n` 0.6 and `sigma_mu` 0.8 after 20 s.
pub fn paper_faults() -> PerActuator<Signal> {
    PerActuator {
        t: Signal::Points(vec![[0.0, 1.0], [10.0, 1.0], [30.0, 0.4], [50.0, 1.0]]),
        n: Signal::Points(vec![[0.0, 1.0], [20.0, 1.0], [20.0, 0.6]]),
        mu: Signal::Points(vec![[0.0, 1.0], [20.0, 1.0], [20.0, 0.8]]),
    }
}

/// Severe faults within T2's range (`examples/campaigns/t2-severe-combined.json`, sigma
/// in [0.2, 0.5]): `sigma_T`, `sigma_n` and `sigma_mu` each step to 0.4, at 10, 20 and 30 s.
pub fn severe_faults() -> PerActuator<Signal> {
    let step = |at: f64| Signal::Points(vec![[0.0, 1.0], [at, 1.0], [at, 0.4]]);
    PerActuator { t: step(10.0), n: step(20.0), mu: step(30.0) }
}

/// `w = [0.2 cos(2t), 0.0002 sin(t), 0.0002 cos(t)]`.
pub fn paper_disturbance() -> PerState<Signal> {
    PerState { v: sine(0.2, 2.0, FRAC_PI_2), gamma: sine(0.0002, 1.0, 0.0), chi: sine(0.0002, 1.0, FRAC_PI_2) }
}

fn paper() -> Scenario {
    Scenario {
        preset: "paper".into(),
        controller: ControllerKind::Ftc,
        mode: Mode::Continuous,
        duration: 60.0,
        step: 0.001,
        solver: Solver::Rk4,
        rtol: DEFAULT_RTOL,
        atol: DEFAULT_ATOL,
        comm_step: 0.001,
        output_interval: 0.001,
        plant: BuiltIn::Uav(UavParams::default()).into(),
        initial: PerState { v: 300.0, gamma: 0.0, chi: 0.0 },
        reference: paper_reference(),
        faults: paper_faults(),
        disturbance: paper_disturbance(),
        gains: Gains::default(),
        noise: Noise::default(),
        actuator_faults: ActuatorFaults::default(),
        sensor_faults: SensorFaults::default(),
    }
}

/// `base` flown by the robust design with the actuators saturating.
fn robust(base: Scenario) -> Scenario {
    Scenario {
        plant: BuiltIn::Uav(UavParams { saturate: true, ..UavParams::default() }).into(),
        gains: Design::Robust.gains(),
        ..base
    }
}

/// The quadrotor's survey (`docs/plants.md`): legs along x at 2 m/s, out and back, a
/// side-step of 1 m along y between legs, a climb of 3 m before the first leg, one of 1.5 m
/// before the second and a descent of 4.5 m after the last, back at the start height
/// (velocity references, m/s).
pub fn survey_reference() -> PerState<Signal> {
    let points = |p: &[[f64; 2]]| Signal::Points(p.to_vec());
    PerState {
        v: points(&[
            [0.0, 0.0],
            [3.0, 0.0],
            [5.0, 2.0],
            [15.0, 2.0],
            [17.0, 0.0],
            [19.0, 0.0],
            [21.0, -2.0],
            [31.0, -2.0],
            [33.0, 0.0],
            [35.0, 0.0],
            [37.0, 2.0],
            [47.0, 2.0],
            [49.0, 0.0],
        ]),
        gamma: points(&[
            [0.0, 0.0],
            [16.0, 0.0],
            [17.0, 0.5],
            [18.0, 0.5],
            [19.0, 0.0],
            [32.0, 0.0],
            [33.0, 0.5],
            [34.0, 0.5],
            [35.0, 0.0],
        ]),
        chi: points(&[
            [0.0, 0.0],
            [0.5, 0.0],
            [1.5, 1.0],
            [3.5, 1.0],
            [4.5, 0.0],
            [18.0, 0.0],
            [19.0, 0.5],
            [21.0, 0.5],
            [22.0, 0.0],
            [50.0, 0.0],
            [51.0, -1.0],
            [54.5, -1.0],
            [55.5, 0.0],
        ]),
    }
}

/// The quadrotor's LOE factors: a damaged propeller (`sigma_T` 0.75 from 10 s), a degraded
/// roll loop (`sigma_phi` 0.6 from 20 s) and pitch loop (`sigma_theta` 0.8 from 30 s).
pub fn quadrotor_faults() -> PerActuator<Signal> {
    let step = |at: f64, to: f64| Signal::Points(vec![[0.0, 1.0], [at, 1.0], [at, to]]);
    PerActuator { t: step(10.0, 0.75), n: step(20.0, 0.6), mu: step(30.0, 0.8) }
}

/// The quadrotor's gains (`docs/plants.md`): the paper's structure on velocity errors of
/// centimetres per second.
pub fn quadrotor_gains() -> Gains {
    Gains { p: [20.0, 20.0, 20.0], delta0: 0.5, a_v: 2.0, ..Gains::default() }
}

fn quadrotor() -> Scenario {
    Scenario {
        plant: BuiltIn::Quadrotor(QuadrotorParams::default()).into(),
        initial: PerState { v: 0.0, gamma: 0.0, chi: 0.0 },
        reference: survey_reference(),
        faults: quadrotor_faults(),
        disturbance: PerState {
            v: sine(0.05, 0.5, FRAC_PI_2),
            gamma: sine(0.05, 0.7, 0.0),
            chi: sine(0.02, 1.0, FRAC_PI_2),
        },
        gains: quadrotor_gains(),
        ..paper()
    }
}

/// The quadrotor preset flown by the robust design.
fn quadrotor_robust() -> Scenario {
    let base = quadrotor();
    let robust = Design::Robust.gains();
    // The thrust's adaptation mode (`docs/model.md` section 4) at `sqrt(2 gamma1 P_z) g`:
    // 89 rad/s with the preset's P_z = 20, 14 with 0.5, damped by A = -10, so that a
    // communication step of 20 ms holds it (`docs/plants.md`).
    let gains = Gains {
        a: [-10.0; 3],
        p: [5.0, 5.0, 0.5],
        m_max: robust.m_max,
        command_limits: true,
        predict_measurement: true,
        filtered_regressor: true,
        ..base.gains
    };
    Scenario {
        plant: BuiltIn::Quadrotor(QuadrotorParams { saturate: true, ..QuadrotorParams::default() }).into(),
        gains,
        ..base
    }
}

/// The preset called `name`, if there is one.
pub fn build(name: &str) -> Option<Scenario> {
    let base = paper();
    let scenario = match name {
        "paper" => base,
        "paper-sampled" => Scenario { mode: Mode::Sampled, ..base },
        "paper-sampled-bounded" => Scenario {
            mode: Mode::Sampled,
            comm_step: 0.01,
            output_interval: 0.01,
            gains: Gains { m_max: Some(0.3), ..base.gains },
            ..base
        },
        "nominal" => Scenario {
            faults: PerActuator { t: Signal::Constant(1.0), n: Signal::Constant(1.0), mu: Signal::Constant(1.0) },
            disturbance: PerState {
                v: Signal::Constant(0.0),
                gamma: Signal::Constant(0.0),
                chi: Signal::Constant(0.0),
            },
            ..base
        },
        "robust" => robust(base),
        "quadrotor" => quadrotor(),
        "quadrotor-robust" => quadrotor_robust(),
        "robust-governed" => {
            let robust = robust(base);
            Scenario { faults: severe_faults(), gains: Gains { governor: true, ..robust.gains }, ..robust }
        }
        _ => return None,
    };
    Some(Scenario { preset: name.to_owned(), ..scenario })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_profiles_match_section_4() {
        let f = paper_faults();
        for t in [0.0, 5.0, 10.0, 12.5, 20.0, 29.0, 30.0, 41.0, 50.0, 55.0] {
            let expected = if t > 10.0 && t <= 30.0 {
                1.5 * (2.6 / 3.0 - 0.02 * t)
            } else if t > 30.0 && t <= 50.0 {
                1.5 * (0.02 * t - 1.0 / 3.0)
            } else {
                1.0
            };
            assert!((f.t.at(t) - expected).abs() < 1e-12, "sigma_T({t})");
        }
        assert_eq!(f.n.at(20.0), 1.0);
        assert_eq!(f.n.at(20.5), 0.6);
        assert_eq!(f.mu.at(40.0), 0.8);
        let r = paper_reference();
        assert_eq!(r.gamma.at(15.0), 0.0);
        assert!((r.gamma.at(20.0) - deg(2.5)).abs() < 1e-15, "0.5 deg/s ramp");
        assert!((r.gamma.at(30.0) - deg(5.0)).abs() < 1e-15);
        assert!((r.gamma.at(40.0) - deg(2.5)).abs() < 1e-15);
        assert_eq!(r.gamma.at(50.0), 0.0);
        assert!((r.chi.at(9.0) - deg(30.0)).abs() < 1e-15, "30 deg sin(pi t / 18) peaks at 9 s");
        let w = paper_disturbance();
        assert!((w.v.at(1.0) - 0.2 * 2f64.cos()).abs() < 1e-15);
        assert!((w.chi.at(1.0) - 0.0002 * 1f64.cos()).abs() < 1e-15);
    }
}

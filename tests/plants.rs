//! Plants other than the UAV: a toy plant of the class defined here, outside the engine,
//! flown through it in both semantics; the built-in quadrotor flying its mission through
//! its faults; the plant named on the wire (results, errors, `ftc plants`).

use nalgebra::Vector3;
use num_dual::DualNum;

use ftc::channels::{ChannelInfo, PerActuator, PerState, PlantChannels};
use ftc::engine::simulate_plant;
use ftc::plant::{NonAffinePlant, Plant};
use ftc::signal::Signal;
use ftc::{simulate, Mode, Scenario, Status};

/// Three tanks in a row, each filled through a valve whose flow saturates smoothly
/// (`tanh`: non-affine in the opening `u`), drained in proportion to its level and
/// leaking into the next: `h_i' = -a h_i + b tanh(sigma_i u_i) + c (h_{i+1} - h_i)`.
#[derive(Debug, Clone, PartialEq)]
struct Tanks;

const A: f64 = 0.5;
const B: f64 = 2.0;
const C: f64 = 0.1;

static TANKS: PlantChannels = PlantChannels::new(
    "tanks",
    [
        ChannelInfo::new("h1", "m", "h1", "Level of tank 1"),
        ChannelInfo::new("h2", "m", "h2", "Level of tank 2"),
        ChannelInfo::new("h3", "m", "h3", "Level of tank 3"),
    ],
    [
        ChannelInfo::new("q1", "1", "q1", "Valve 1"),
        ChannelInfo::new("q2", "1", "q2", "Valve 2"),
        ChannelInfo::new("q3", "1", "q3", "Valve 3"),
    ],
);

impl NonAffinePlant for Tanks {
    fn rhs<D: DualNum<Primitive = f64> + Copy>(
        &self,
        x: &Vector3<D>,
        u: &Vector3<D>,
        sigma: &Vector3<D>,
    ) -> Vector3<D> {
        Vector3::from_fn(|i, _| {
            let next = if i < 2 { x[i + 1] - x[i] } else { -x[i] };
            x[i] * -A + (sigma[i] * u[i]).tanh() * B + next * C
        })
    }

    fn singular_state(&self, x: &Vector3<f64>) -> Option<&'static str> {
        (!x.iter().all(|v| v.is_finite())).then_some("plant state is not finite")
    }
}

impl Plant for Tanks {
    fn channels(&self) -> &'static PlantChannels {
        &TANKS
    }

    fn trim(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let drift = self.f(x, &Vector3::zeros(), &Vector3::repeat(1.0));
        drift.map(|d| (-d / B).atanh())
    }

    fn saturates(&self) -> bool {
        false
    }

    fn at_limit(&self, _: &Vector3<f64>) -> [bool; 3] {
        [false; 3]
    }
}

/// The tanks' mission: levels stepped up and down, the valves losing effectiveness.
fn tank_scenario(mode: Mode) -> Scenario {
    let mut s = Scenario::preset("nominal").unwrap();
    s.mode = mode;
    s.duration = 40.0;
    s.output_interval = 0.1;
    s.initial = PerState { v: 1.0, gamma: 1.0, chi: 1.0 };
    let level = |p: &[[f64; 2]]| Signal::Points(p.to_vec());
    s.reference = PerState {
        v: level(&[[0.0, 1.0], [5.0, 1.0], [10.0, 1.5]]),
        gamma: level(&[[0.0, 1.0], [15.0, 1.0], [20.0, 0.8]]),
        chi: Signal::Constant(1.0),
    };
    let loss = |at: f64, to: f64| Signal::Points(vec![[0.0, 1.0], [at, 1.0], [at, to]]);
    s.faults = PerActuator { t: loss(8.0, 0.6), n: loss(12.0, 0.7), mu: loss(25.0, 0.5) };
    s.gains.p = [1.0, 1.0, 1.0];
    s.gains.delta0 = 0.5;
    s.validate().unwrap();
    s
}

#[test]
fn a_plant_defined_outside_the_engine_flies_in_both_semantics() {
    for mode in [Mode::Continuous, Mode::Sampled] {
        let r = simulate_plant(Tanks, &tank_scenario(mode));
        assert_eq!(r.status, Status::Completed, "{mode:?}: {:?}", r.message);
        // Named by the plant: signals, and the result says which plant it is.
        let json = serde_json::to_value(&r).unwrap();
        assert_eq!(json["plant"], "tanks");
        assert!(json["signals"]["sigma_hat_q3"].is_array() && json["metrics"]["rms_error"]["h2"].is_number());
        let rms = r.metrics.rms_error;
        assert!(rms.v < 0.01 && rms.gamma < 0.01 && rms.chi < 0.01, "{mode:?}: RMS {rms:?}");
        // The LOE factors learnt: 0.6, 0.7, 0.5 at the end, within 0.05.
        let last = |name: &str| *r.signal(name).unwrap().last().unwrap();
        for (valve, sigma) in [("q1", 0.6), ("q2", 0.7), ("q3", 0.5)] {
            let estimate = last(&format!("sigma_hat_{valve}"));
            assert!((estimate - sigma).abs() < 0.05, "{mode:?}: sigma^ {valve} {estimate}, true {sigma}");
        }
        assert!((last("h1") - 1.5).abs() < 0.01 && (last("h2") - 0.8).abs() < 0.01, "{mode:?}: levels");
    }
}

#[test]
fn the_quadrotor_flies_its_survey_through_its_faults() {
    let s = Scenario::preset("quadrotor").unwrap();
    let r = simulate(&s);
    assert_eq!(r.status, Status::Completed, "{:?}", r.message);
    let rms = r.metrics.rms_error;
    assert!(rms.v < 5e-3 && rms.gamma < 5e-3 && rms.chi < 5e-3, "RMS {rms:?} m/s");
    let max = r.metrics.max_abs_error;
    assert!(max.v < 0.02 && max.gamma < 0.02 && max.chi < 0.05, "max {max:?} m/s");
    // The damaged propeller is learnt: sigma^_T within 0.01 of 0.75.
    let sigma_t = *r.signal("sigma_hat_T").unwrap().last().unwrap();
    assert!((sigma_t - 0.75).abs() < 0.01, "sigma^_T {sigma_t}");
    // The climbs are flown: 3 m up before the first leg, 1.5 m before the second, 3 m down.
    let (t, v_z) = (&r.time, r.signal("v_z").unwrap());
    let height: f64 = t.windows(2).zip(v_z).map(|(w, v)| (w[1] - w[0]) * v).sum();
    assert!(height.abs() < 0.05, "back at the start height: {height} m");
    // Without fault information the thrust loss pulls it down.
    let baseline = simulate(&Scenario { controller: ftc::ControllerKind::Baseline, ..s });
    assert!(baseline.metrics.rms_error.chi > 0.5, "baseline RMS e_v_z {}", baseline.metrics.rms_error.chi);
}

#[test]
fn the_robust_quadrotor_flies_sampled_with_its_commands_limited() {
    for comm_step in [0.001, 0.01, 0.02] {
        let doc = serde_json::json!({"preset": "quadrotor-robust", "mode": "sampled", "comm_step": comm_step, "output_interval": 0.02});
        let r = simulate(&Scenario::from_value(doc).unwrap());
        assert_eq!(r.status, Status::Completed, "{comm_step}: {:?}", r.message);
        let rms = r.metrics.rms_error;
        assert!(rms.v < 0.05 && rms.gamma < 0.05 && rms.chi < 0.05, "{comm_step} s: RMS {rms:?}");
        let tilt = 30f64.to_radians();
        assert!(r.signal("phi").unwrap().iter().chain(r.signal("theta").unwrap()).all(|a| a.abs() <= tilt));
    }
}

#[test]
fn the_plant_is_named_on_the_wire() {
    let s = Scenario::preset("quadrotor").unwrap();
    let doc = serde_json::to_value(&s).unwrap();
    assert_eq!(doc["plant"]["name"], "quadrotor");
    assert!(doc["initial"]["v_x"].is_number() && doc["faults"]["phi"].is_object() && doc["noise"]["v_z"].is_object());
    assert_eq!(Scenario::from_value(doc).unwrap(), s, "a quadrotor scenario round-trips");
    // A UAV result says nothing of its plant; the quadrotor's does, with its channels.
    let uav = serde_json::to_value(simulate(&Scenario::from_json_str(r#"{"duration": 1}"#).unwrap())).unwrap();
    assert!(uav.get("plant").is_none() && uav["signals"]["gamma"].is_array());
    let short = Scenario::from_value(serde_json::json!({"preset": "quadrotor", "duration": 1})).unwrap();
    let mut csv = Vec::new();
    simulate(&short).write_csv(&mut csv).unwrap();
    let header = String::from_utf8(csv).unwrap().lines().next().unwrap().to_owned();
    assert!(
        header.starts_with(r#""time","v_x","v_y","v_z","v_x_m""#) && header.contains(r#""sigma_hat_theta""#),
        "{header}"
    );
}

#[test]
fn a_bad_plant_is_rejected_with_its_pointer() {
    let err = |doc: serde_json::Value| Scenario::from_value(doc).unwrap_err();
    let e = err(serde_json::json!({"preset": "quadrotor", "plant": {"mass": -1}}));
    assert_eq!((e.field.as_str(), e.message.contains("> 0")), ("/plant/mass", true), "{e}");
    assert_eq!(err(serde_json::json!({"plant": {"name": "zeppelin"}})).field, "/plant/name");
    assert_eq!(err(serde_json::json!({"preset": "quadrotor", "plant": {"T_max": 0.2}})).field, "/plant/T_max");
    assert_eq!(err(serde_json::json!({"preset": "quadrotor", "plant": {"drag": 1}})).field, "/plant/drag");
    assert_eq!(err(serde_json::json!({"preset": "quadrotor", "initial": {"V": 1}})).field, "/initial/V");
    assert_eq!(err(serde_json::json!({"preset": "quadrotor", "noise": {"v_x": {"sd": -1}}})).field, "/noise/v_x/sd");
    let e = err(serde_json::json!({"preset": "quadrotor", "gains": {"governor": true}}));
    assert_eq!(e.field, "/gains/governor", "{e}");
    // The UAV's documents keep their meaning: the UAV by its parameters, or by name.
    let named = Scenario::from_value(serde_json::json!({"plant": {"name": "uav", "W": 14515}})).unwrap();
    assert_eq!(named, Scenario::preset("paper").unwrap());
}

#[test]
fn every_built_in_plant_describes_itself() {
    let quad = ftc::plants::describe("quadrotor").unwrap();
    let names: Vec<&str> = quad["states"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["v_x", "v_y", "v_z"]);
    assert_eq!(quad["actuators"][1]["name"], "phi");
    assert_eq!(quad["parameters"]["mass"], 0.027);
    assert_eq!(ftc::plants::describe("uav").unwrap()["parameters"]["W"], 14515.0);
    assert!(ftc::plants::describe("zeppelin").is_none());
}

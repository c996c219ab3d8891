//! Fault detection and isolation (`gains.fdi`, metrics `fdi`, signals `fault_*`):
//! reduced versions of the targets of `docs/designs.md`, "Fault detection and isolation" (the full
//! figures come from `cargo run --release -p ftc --example fdi_trade`, `studies/fdi_trade.rs`).

use ftc::campaign::{CampaignPlan, CampaignSpec};
use ftc::metrics::Detection;
use ftc::signal::Signal;
use ftc::{simulate, Scenario, SimResult, Status};

fn robust_healthy() -> Scenario {
    let mut s = Scenario::preset("robust").unwrap();
    s.faults.t = Signal::Constant(1.0);
    s.faults.n = Signal::Constant(1.0);
    s.faults.mu = Signal::Constant(1.0);
    s.output_interval = 0.01;
    s
}

fn fly(s: &Scenario) -> SimResult {
    let r = simulate(s);
    assert_eq!(r.status, Status::Completed, "{:?}", r.message);
    r
}

/// The true sigma of the detection's actuator 0.5 s after its onset.
fn depth(s: &Scenario, d: &Detection) -> f64 {
    let signal = match d.actuator.as_str() {
        "T" => &s.faults.t,
        "n" => &s.faults.n,
        _ => &s.faults.mu,
    };
    signal.at(d.fault_at + 0.5)
}

#[test]
fn no_false_alarm_under_the_t5_noise() {
    for seed in 1..=10 {
        let mut s = robust_healthy();
        s.noise.v.sd = 0.2;
        s.noise.gamma.sd = 0.05f64.to_radians();
        s.noise.chi.sd = 0.05f64.to_radians();
        s.noise.rate = 100.0;
        s.noise.seed = seed;
        let r = fly(&s);
        let fdi = &r.metrics.fdi;
        assert_eq!(fdi.false_alarms.count, 0, "seed {seed}: {fdi:?}");
        assert!(fdi.detections.is_empty(), "seed {seed}: {fdi:?}");
        for name in ["fault_T", "fault_n", "fault_mu"] {
            assert!(r.signals.get(name).unwrap().iter().all(|v| *v == 0.0), "seed {seed}: {name} raised");
        }
    }
}

#[test]
fn t1_steps_are_detected_fast_and_isolated() {
    let spec: CampaignSpec =
        serde_json::from_str(include_str!("../examples/campaigns/t1-abrupt-combined.json")).unwrap();
    let plan = CampaignPlan::new(&spec).unwrap();
    let mut times = vec![];
    for i in 0..12 {
        let mut s = plan.case(i).scenario.unwrap();
        s.output_interval = 0.01;
        let r = fly(&s);
        let fdi = &r.metrics.fdi;
        assert_eq!(fdi.false_alarms.count, 0, "case {i}: {fdi:?}");
        // The default rule flags a loss of 0.2 (steps to sigma <= 0.8): the trade table of `docs/designs.md`.
        for d in fdi.detections.iter().filter(|d| depth(&s, d) <= 0.8) {
            let dt = d.detection_time.unwrap_or_else(|| panic!("case {i}: undetected {d:?}"));
            assert!(dt <= 6.0, "case {i}: {d:?}");
            assert!(d.isolated, "case {i}: {d:?}");
            // The flag's signal is up from the detection on.
            let flag = r.signals.get(&format!("fault_{}", d.actuator)).unwrap();
            let k = r.time.iter().position(|t| *t >= d.detected_at.unwrap() + 0.01).unwrap();
            assert_eq!(flag[k], 1.0, "case {i}: {d:?}");
            times.push(dt);
        }
    }
    assert!(times.len() >= 12, "{} onsets at sigma <= 0.8 in 12 cases", times.len());
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    assert!(median <= 0.5, "median detection time {median} s of {times:?}");
}

#[test]
fn drifts_are_detected_within_a_second_of_the_crossing() {
    for actuator in ["T", "n", "mu"] {
        let mut s = robust_healthy();
        // From 1 at 10 s to 0.4 at 40 s: the loss reaches the 0.2 threshold at 20 s.
        let ramp = Signal::Points(vec![[0.0, 1.0], [10.0, 1.0], [40.0, 0.4]]);
        match actuator {
            "T" => s.faults.t = ramp,
            "n" => s.faults.n = ramp,
            _ => s.faults.mu = ramp,
        }
        let fdi = fly(&s).metrics.fdi;
        assert_eq!(fdi.detections.len(), 1, "{actuator}: {fdi:?}");
        let d = &fdi.detections[0];
        assert_eq!(d.actuator, actuator);
        assert!((d.fault_at - 20.0).abs() < 0.002, "{d:?}");
        assert!(d.detection_time.unwrap() <= 1.0 && d.isolated, "{d:?}");
        assert_eq!(fdi.false_alarms.count, 0, "{actuator}: {fdi:?}");
    }
}

#[test]
fn the_papers_faults_are_flagged_in_both_semantics() {
    for preset in ["paper", "paper-sampled"] {
        let r = fly(&Scenario::preset(preset).unwrap());
        let d = &r.metrics.fdi.detections;
        let actuators: Vec<&str> = d.iter().map(|d| d.actuator.as_str()).collect();
        // The thrust ramp crosses a loss of 0.2 at 16.7 s; n steps to 0.6 at 20 s (mu's step
        // to 0.8 is a loss of 0.2, the threshold itself: no fault for the score).
        assert_eq!(actuators, ["T", "n"], "{preset}: {d:?}");
        assert!((d[0].fault_at - 50.0 / 3.0).abs() < 0.002, "{preset}: {d:?}");
        for d in d {
            assert!(d.detection_time.unwrap() < 1.0, "{preset}: {d:?}");
        }
        // The thrust recovers after 50 s: its flag is lowered by the end.
        assert_eq!(r.signals.get("fault_T").unwrap().last(), Some(&0.0), "{preset}");
        assert_eq!(r.signals.get("fault_n").unwrap().last(), Some(&1.0), "{preset}");
    }
}

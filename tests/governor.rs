//! The reference governor (`gains.governor`, signals `r_gov_*`, metrics `mission_error`):
//! reduced versions of the targets of `docs/designs.md`, "The reference governor" (the full figures come
//! from `cargo run --release -p ftc --example governor_t2`, `studies/governor_t2.rs`).

use ftc::campaign::{CampaignPlan, CampaignSpec};
use ftc::{simulate, Mode, Scenario, SimResult, Status};

fn column<'a>(r: &'a SimResult, name: &str) -> &'a [f64] {
    r.signals.get(name).unwrap()
}

#[test]
fn off_by_default_and_in_robust_the_governed_reference_is_the_missions() {
    for preset in ["paper", "robust"] {
        let s = Scenario::preset(preset).unwrap();
        assert!(!s.gains.governor, "{preset}");
        let r = simulate(&Scenario { output_interval: 0.1, ..s });
        assert!(r.metrics.mission_error.is_none(), "{preset}");
        for c in ["V", "gamma", "chi"] {
            assert_eq!(column(&r, &format!("r_gov_{c}")), column(&r, &format!("r_{c}")), "{preset} {c}");
        }
    }
}

#[test]
fn inactive_where_the_mission_is_feasible() {
    // The paper's references on the healthy aircraft, continuous and sampled: the governor
    // passes every command through, so the flight is the one without it, bit for bit.
    for mode in [Mode::Continuous, Mode::Sampled] {
        let base = Scenario { mode, ..Scenario::preset("nominal").unwrap() };
        let s = Scenario { gains: ftc::Design::Robust.gains(), output_interval: 0.05, ..base };
        let off = simulate(&s);
        let mut on_s = s.clone();
        on_s.gains.governor = true;
        let on = simulate(&on_s);
        assert_eq!(on.status, Status::Completed);
        assert_eq!(on.signals, off.signals, "{mode:?}");
        // The mission's reference response is then the governed one: no price.
        let m = on.metrics.mission_error.expect("with the governor");
        assert!((m.chi - off.metrics.rms_error.chi).abs() < 1e-9, "{m:?}");
        assert!(m.at_end.chi.abs() < 1e-4, "{m:?}");
    }
}

#[test]
fn t2_severe_faults_flown_within_the_targets_at_a_price() {
    let spec: CampaignSpec =
        serde_json::from_str(include_str!("../examples/campaigns/t2-severe-combined.json")).unwrap();
    let plan = CampaignPlan::new(&spec).unwrap();
    let mut low_airspeed = 0;
    for i in 0..10 {
        let mut s = plan.case(i).scenario.unwrap();
        s.output_interval = 0.01;
        let without = simulate(&s);
        s.gains.governor = true;
        let r = simulate(&s);
        assert_eq!(r.status, Status::Completed, "case {i}: {:?}", r.message);
        let (m, e) = (&r.metrics, &r.metrics.rms_error);
        assert!(
            e.v <= 1.0 && e.gamma.to_degrees() <= 0.1 && e.chi.to_degrees() <= 0.1,
            "case {i}: RMS error to the governed reference {e:?}"
        );
        let at_limit = m.saturation.t.max(m.saturation.n).max(m.saturation.mu);
        assert!(at_limit <= 0.1, "case {i}: a command at its limit {at_limit} of the run");
        let without_limit = without.metrics.saturation;
        assert!(without_limit.mu.max(without_limit.n) > 0.3, "case {i}: without the governor {without_limit:?}");
        let min_v = column(&r, "V").iter().copied().fold(f64::INFINITY, f64::min) / s.initial.v;
        assert!(min_v >= 0.75, "case {i}: airspeed down to {min_v} of trim");
        low_airspeed += usize::from(min_v < 0.8);
        // The price: the heading flown lags the mission's by degrees.
        let price = m.mission_error.expect("with the governor");
        assert!(price.chi.to_degrees() > 2.0 && price.at_end.chi.abs().to_degrees() > 2.0, "case {i}: {price:?}");
        let r_chi = column(&r, "r_chi");
        let governed = column(&r, "r_gov_chi");
        assert!(r_chi.iter().zip(governed).any(|(a, b)| (a - b).abs() > 0.01), "case {i}: never governed");
    }
    // Case 7 loses 75 % of its thrust at 39 s in a turn that takes all its load factor: 0.785.
    assert!(low_airspeed <= 1, "{low_airspeed} of 10 cases below 0.8 of the trim airspeed");
}

#[test]
fn the_robust_governed_preset_flies_its_severe_faults_at_a_price_and_flags_them() {
    // Preset `robust-governed`: sigma_T, sigma_n, sigma_mu each to 0.4 at 10, 20 and 30 s.
    let s = Scenario { output_interval: 0.01, ..Scenario::preset("robust-governed").unwrap() };
    assert!(s.gains.governor && s.plant.saturates());
    let r = simulate(&s);
    assert_eq!(r.status, Status::Completed);
    let (m, e) = (&r.metrics, &r.metrics.rms_error);
    assert!(e.v <= 1.0 && e.gamma.to_degrees() <= 0.1 && e.chi.to_degrees() <= 0.1, "{e:?}");
    assert!(m.saturation.t.max(m.saturation.n).max(m.saturation.mu) <= 0.1, "{:?}", m.saturation);
    let min_v = column(&r, "V").iter().copied().fold(f64::INFINITY, f64::min);
    assert!(min_v >= 0.8 * s.initial.v, "airspeed down to {min_v}");
    let price = m.mission_error.expect("with the governor");
    assert!(price.chi.to_degrees() > 2.0 && price.at_end.chi.abs().to_degrees() > 5.0, "{price:?}");
    // Each fault flagged on its own actuator within 2 s, and nothing else.
    assert_eq!(m.fdi.false_alarms.count, 0);
    let onsets: Vec<(&str, f64)> = m.fdi.detections.iter().map(|d| (d.actuator.as_str(), d.fault_at)).collect();
    assert_eq!(onsets, [("T", 10.0), ("n", 20.0), ("mu", 30.0)]);
    assert!(m.fdi.detections.iter().all(|d| d.isolated && d.detection_time.is_some_and(|t| t < 2.0)), "{:?}", m.fdi);
    // Without the governor the same faults keep the bank at its limit and lose the path.
    let mut off = s.clone();
    off.gains.governor = false;
    let without = simulate(&off).metrics;
    assert!(without.saturation.mu > 0.3 && without.rms_error.gamma.to_degrees() > 1.0, "{:?}", without.saturation);
}

//! The robust design against the targets of its issue, on reduced-size versions of the
//! campaign documents in `examples/campaigns/` (the full ones: `docs/designs.md`, "The robust
//! design"), and the paper's design breaking where the manual says it does.

use std::sync::atomic::AtomicBool;

use ftc::campaign::{self, Aggregates, CampaignPlan, CampaignSpec, CaseOutcome, CaseStatus};
use ftc::noise::MeasurementNoise;
use ftc::{simulate, Scenario, Status};
use serde_json::{json, Value};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// The campaign document `examples/campaigns/{name}.json` with `edit` applied.
fn document(name: &str, edit: impl FnOnce(&mut Value)) -> CampaignSpec {
    let path = format!("{}/examples/campaigns/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut doc);
    serde_json::from_value(doc).unwrap()
}

fn run(spec: &CampaignSpec) -> Vec<CaseOutcome> {
    let plan = CampaignPlan::new(spec).unwrap();
    let indices: Vec<usize> = (0..plan.len()).collect();
    campaign::run(&plan, &indices, None, &AtomicBool::new(false), |_| {})
}

fn describe(c: &CaseOutcome) -> String {
    let m = c.metrics.as_ref().map(|m| (m.rms_error.gamma / DEG, m.rms_error.chi / DEG, m.sigma_hat_final));
    format!("case {} {:?} {:?}: RMS (gamma, chi) deg, sigma^ = {m:?}", c.index, c.status, c.parameters)
}

/// Every case met the document's success criterion (completed, RMS and sigma^ bounds).
fn assert_all_succeed(cases: &[CaseOutcome]) {
    for c in cases {
        assert!(c.success, "{}", describe(c));
    }
}

/// Every case completed with finite metrics.
fn assert_none_diverged(cases: &[CaseOutcome]) {
    for c in cases {
        assert_eq!(c.status, CaseStatus::Completed, "{}", describe(c));
        let m = c.metrics.as_ref().unwrap();
        assert!(
            m.rms_error.v.is_finite() && m.rms_error.gamma.is_finite() && m.rms_error.chi.is_finite(),
            "{}",
            describe(c)
        );
    }
}

fn with_preset(preset: &'static str) -> impl FnOnce(&mut Value) {
    move |d| d["scenario"]["preset"] = json!(preset)
}

#[test]
fn t1_abrupt_combined_faults_continuous_and_sampled_at_10ms() {
    for name in ["t1-abrupt-combined", "t1-abrupt-combined-sampled-10ms"] {
        let cases = run(&document(name, |d| d["samples"] = json!(12)));
        assert_eq!(cases.len(), 12);
        assert_all_succeed(&cases);
    }
}

#[test]
fn t1_t2_single_actuator_steps_hold_to_the_capability_boundary() {
    for actuator in ["T", "n", "mu"] {
        let cases = run(&document(&format!("abrupt-single-{actuator}"), |d| {
            d["variations"][0]["values"] = json!([0.2, 0.5, 0.8]);
            d["samples"] = json!(2);
        }));
        // Never diverged, even at sigma = 0.2 (beyond what the aircraft can do in n and mu).
        assert_none_diverged(&cases);
        let level = |c: &CaseOutcome| c.parameters[&format!("/faults/{actuator}/points/2/1")].as_f64().unwrap();
        assert_all_succeed(&cases.iter().filter(|c| level(c) >= 0.5).cloned().collect::<Vec<_>>());
        for c in cases.iter().filter(|c| level(c) == 0.2) {
            let m = c.metrics.as_ref().unwrap();
            // Past the capability the command sits at its limit: reported, not hidden.
            let saturation = [m.saturation.t, m.saturation.n, m.saturation.mu];
            let channel = ["T", "n", "mu"].iter().position(|a| *a == actuator).unwrap();
            assert!(saturation[channel] > 0.3, "{}: saturation {saturation:?}", describe(c));
        }
    }
}

#[test]
fn t2_severe_combined_faults_never_diverge() {
    let cases = run(&document("t2-severe-combined", |d| d["samples"] = json!(12)));
    assert_none_diverged(&cases);
    let agg = Aggregates::of(&cases);
    assert_eq!((agg.diverged, agg.invalid), (0, 0));
}

#[test]
fn t3_sampled_paper_scenario_at_1_to_20ms() {
    let cases = run(&document("t3-sampled", |_| {}));
    assert_eq!(cases.len(), 5);
    assert_all_succeed(&cases);
    // The paper's design under the same master diverges from 2 ms on.
    let paper = run(&document("t3-sampled", |d| {
        d["scenario"]["preset"] = json!("paper");
        d["variations"][0]["values"] = json!([0.002, 0.01]);
    }));
    for c in &paper {
        assert_eq!(c.status, CaseStatus::Diverged, "{}", describe(c));
    }
}

#[test]
fn t5_noise_on_the_measurements() {
    let cases = run(&document("t5-noise", |d| d["variations"][0]["values"] = json!([1, 2, 3])));
    assert_all_succeed(&cases);
    let paper = run(&document("t5-noise", |d| {
        with_preset("paper")(d);
        d["variations"][0]["values"] = json!([1]);
    }));
    assert_eq!(paper[0].status, CaseStatus::Diverged, "{}", describe(&paper[0]));
}

#[test]
fn the_paper_design_diverges_on_an_abrupt_thrust_step() {
    // The first row: sigma_T steps to 0.5 at 10 s, other actuators healthy.
    let doc = json!({"faults": {"T": {"points": [[0, 1], [10, 1], [10, 0.5]]}, "n": {"constant": 1}, "mu": {"constant": 1}},
                     "output_interval": 60});
    let paper = simulate(&Scenario::from_value(doc.clone()).unwrap());
    assert_eq!(paper.status, Status::Diverged);
    assert!(paper.diverged_at.unwrap() < 11.0, "{:?}", paper.diverged_at);
    let mut robust_doc = doc;
    robust_doc["preset"] = json!("robust");
    let robust = simulate(&Scenario::from_value(robust_doc).unwrap());
    assert_eq!(robust.status, Status::Completed);
    assert!(robust.metrics.rms_error.chi < 0.01 * DEG, "{:?}", robust.metrics.rms_error);
    assert!((robust.metrics.sigma_hat_final.t - 0.5).abs() < 0.01);
    // The tracking recovered after the step, within the stated band.
    let recovery = &robust.metrics.recovery;
    assert_eq!(recovery.len(), 1);
    assert_eq!(recovery[0].fault_at, 10.0);
    assert!(recovery[0].time_to_recover.is_some_and(|t| t < 5.0), "{recovery:?}");
}

#[test]
fn noise_is_reproducible_and_the_same_draw_in_both_semantics() {
    let doc = |mode: &str| {
        json!({"preset": "robust", "mode": mode, "duration": 2, "output_interval": 0.01,
               "noise": {"V": {"sd": 0.2, "bias": 0.1}, "chi": {"sd": 0.001}, "seed": 5, "rate": 50}})
    };
    let scenario = |mode| Scenario::from_value(doc(mode)).unwrap();
    let continuous = simulate(&scenario("continuous"));
    assert_eq!(continuous, simulate(&scenario("continuous")), "bit for bit");
    let sampled = simulate(&scenario("sampled"));
    assert_eq!(sampled, simulate(&scenario("sampled")), "bit for bit");
    let noise = MeasurementNoise::new(scenario("continuous").noise);
    for result in [&continuous, &sampled] {
        let signal = |name| result.signals.get(name).unwrap();
        for (i, t) in result.time.iter().enumerate() {
            let drawn = noise.at(*t);
            assert!((signal("V_meas")[i] - signal("V")[i] - drawn[0]).abs() < 1e-9, "t = {t}");
            assert_eq!(signal("gamma_meas")[i], signal("gamma")[i], "no noise on gamma");
            assert!((signal("chi_meas")[i] - signal("chi")[i] - drawn[2]).abs() < 1e-12, "t = {t}");
        }
    }
    // The tracking metrics are on the true state: without noise they differ, with it the
    // measured state is what differs from the true one.
    let v_meas = continuous.signals.get("V_meas").unwrap();
    assert!(v_meas.iter().zip(continuous.signals.get("V").unwrap()).any(|(m, v)| (m - v).abs() > 0.1));
}

#[test]
fn the_robust_command_stays_within_the_limits() {
    // Thrust at 30 % and bank at 30 % from 5 s: beyond the aircraft; the command is limited.
    let doc = json!({"preset": "robust", "output_interval": 0.01,
                     "faults": {"T": {"points": [[0, 1], [5, 1], [5, 0.3]]}, "n": {"constant": 1}, "mu": {"points": [[0, 1], [5, 1], [5, 0.3]]}}});
    let s = Scenario::from_value(doc).unwrap();
    let r = simulate(&s);
    assert_eq!(r.status, Status::Completed);
    let column = |name| r.signals.get(name).unwrap();
    let uav = s.plant.uav().unwrap();
    assert!(column("T").iter().all(|t| (0.0..=uav.t_max).contains(t)));
    assert!(column("n").iter().all(|n| n.abs() <= uav.n_max));
    assert!(column("mu").iter().all(|mu| mu.abs() <= uav.mu_max));
    assert!(column("T").contains(&uav.t_max) && column("mu").iter().any(|mu| mu.abs() == uav.mu_max));
    assert!(r.metrics.saturation.t > 0.5 && r.metrics.saturation.mu > 0.1, "{:?}", r.metrics.saturation);
    // The estimates learn from the delivered command: unbiased while saturated.
    assert!(
        (r.metrics.sigma_hat_final.t - 0.3).abs() < 0.03 && (r.metrics.sigma_hat_final.mu - 0.3).abs() < 0.03,
        "{:?}",
        r.metrics.sigma_hat_final
    );
    // The paper's scenario under the robust design never touches a limit.
    let paper_faults = simulate(&Scenario::preset("robust").unwrap()).metrics.saturation;
    assert_eq!((paper_faults.t, paper_faults.n, paper_faults.mu), (0.0, 0.0, 0.0));
}

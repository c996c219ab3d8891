//! The paper's Section 4 scenario through the public API: `docs/model.md` section 6 figures.

use ftc::{simulate, Scenario, SimResult, Status};

fn run(doc: &str) -> SimResult {
    simulate(&Scenario::from_json_str(doc).expect("valid scenario"))
}

fn deg(rad: f64) -> f64 {
    rad.to_degrees()
}

/// No sample of any signal is NaN or infinite, and every column has one value per time.
fn assert_clean(r: &SimResult) {
    assert!(!r.time.is_empty());
    for (name, ..) in ftc::result::SIGNALS {
        let column = r.signals.get(name).unwrap();
        assert_eq!(column.len(), r.time.len(), "{name}");
        assert!(column.iter().all(|v| v.is_finite()), "{name} has a non-finite sample");
    }
    assert!(r.time.windows(2).all(|w| w[1] > w[0]));
}

fn assert_ftc_tracks(r: &SimResult) {
    assert_eq!(r.status, Status::Completed, "{:?}", r.message);
    let rms = &r.metrics.rms_error;
    assert!(rms.v < 0.002, "RMS e_V {} m/s", rms.v);
    assert!(deg(rms.gamma) < 0.001, "RMS e_gamma {} deg", deg(rms.gamma));
    assert!(deg(rms.chi) < 0.006, "RMS e_chi {} deg", deg(rms.chi));
    let s = &r.metrics.sigma_hat_final;
    for (estimate, truth) in [(s.t, 1.0), (s.n, 0.6), (s.mu, 0.8)] {
        assert!((estimate - truth).abs() < 0.02, "sigma^ {estimate} vs {truth}");
    }
}

#[test]
fn ftc_reproduces_section_4_at_1ms() {
    let r = run("{}");
    assert_ftc_tracks(&r);
    assert_clean(&r);
    assert_eq!(r.time.len(), 60_001);
    assert_eq!(*r.time.last().unwrap(), 60.0);
    // `docs/model.md` section 6: thrust 40.4-106.4 kN, n 1.0-5.2, |mu| up to about 94 deg.
    let thrust = r.signals.get("T").unwrap();
    let (t_min, t_max) = thrust.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    assert!(
        (40_000.0..41_000.0).contains(&t_min) && (106_000.0..107_000.0).contains(&t_max),
        "T in [{t_min}, {t_max}]"
    );
    let n_max = r.signals.get("n").unwrap().iter().cloned().fold(f64::MIN, f64::max);
    assert!((5.0..5.4).contains(&n_max), "n_max {n_max}");
    let mu_max = r.signals.get("mu").unwrap().iter().map(|v| deg(v.abs())).fold(0.0, f64::max);
    assert!((90.0..98.0).contains(&mu_max), "|mu| max {mu_max} deg");
    // The LOE estimates settle within a second of the step faults at 20 s.
    for events in [&r.metrics.sigma_convergence.n, &r.metrics.sigma_convergence.mu] {
        assert_eq!(events.len(), 1);
        assert_eq!(events[0].fault_at, 20.0);
        let settle = events[0].time_to_converge.expect("converges");
        assert!(settle > 0.1 && settle < 2.0, "settles in {settle} s");
    }
}

#[test]
fn ftc_reproduces_section_4_at_10ms() {
    let r = run(r#"{"step": 0.01, "output_interval": 0.01}"#);
    assert_ftc_tracks(&r);
    assert_eq!(r.time.len(), 6_001);
}

#[test]
fn baseline_without_ftc_loses_tracking() {
    let r = run(r#"{"controller": "baseline"}"#);
    assert_eq!(r.status, Status::Completed);
    assert_clean(&r);
    let rms = &r.metrics.rms_error;
    assert!(rms.v > 10.0, "RMS e_V {}", rms.v);
    assert!(deg(rms.chi) > 2.0, "RMS e_chi {} deg", deg(rms.chi));
    assert!(
        (rms.v - 12.89).abs() < 0.05 && (deg(rms.gamma) - 0.704).abs() < 0.005,
        "docs/model.md section 6: 12.89 m/s, 0.704 deg"
    );
    let s = &r.metrics.sigma_hat_final;
    assert_eq!((s.t, s.n, s.mu), (1.0, 1.0, 1.0));
    // Without an auxiliary system the estimate columns carry the measurement.
    assert_eq!(r.signals.get("V_hat"), r.signals.get("V"));
}

#[test]
fn ftc_beats_baseline_by_orders_of_magnitude() {
    let ftc = run("{}").metrics.rms_error;
    let base = run(r#"{"controller": "baseline"}"#).metrics.rms_error;
    assert!(base.v / ftc.v > 1e3 && base.gamma / ftc.gamma > 100.0 && base.chi / ftc.chi > 100.0);
}

#[test]
fn sampled_1ms_is_stable() {
    let r = run(r#"{"mode": "sampled", "comm_step": 0.001}"#);
    assert_eq!(r.status, Status::Completed, "{:?}", r.message);
    assert_clean(&r);
    let chi = deg(r.metrics.rms_error.chi);
    assert!(chi < 0.3, "RMS e_chi {chi} deg");
    assert!((chi - 0.13).abs() < 0.01, "`docs/model.md` section 6 measured 0.13 deg, got {chi}");
    let s = &r.metrics.sigma_hat_final;
    assert!((s.n - 0.6).abs() < 0.03 && (s.mu - 0.8).abs() < 0.03 && (s.t - 1.0).abs() < 0.03);
}

#[test]
fn sampled_10ms_with_unbounded_sliding_gain_diverges_cleanly() {
    let r = run(r#"{"mode": "sampled", "comm_step": 0.01, "output_interval": 0.01}"#);
    assert_eq!(r.status, Status::Diverged);
    let at = r.diverged_at.expect("divergence time");
    assert!(at > 0.0 && at < 60.0, "diverged at {at}");
    assert!(r.message.as_deref().is_some_and(|m| !m.is_empty()));
    assert_clean(&r);
    assert!(*r.time.last().unwrap() <= at, "samples stop at the divergence");
    // The projection of eq. (9) keeps every estimate in [sigma_min, sigma_max] = [0.2, 1.2],
    // and this run drives them onto the bounds before it diverges.
    let mut on_bound = false;
    for name in ["sigma_hat_T", "sigma_hat_n", "sigma_hat_mu"] {
        let column = r.signals.get(name).unwrap();
        assert!(column.iter().all(|s| (0.2..=1.2).contains(s)), "{name} left its bounds");
        on_bound |= column.iter().any(|&s| s == 0.2 || s == 1.2);
    }
    assert!(on_bound, "the run reaches a projection bound");
    // serde_json would write a NaN as null: every sample in the JSON must be a number.
    let json = serde_json::to_value(&r).unwrap();
    for (name, column) in json["signals"].as_object().unwrap() {
        assert!(column.as_array().unwrap().iter().all(|v| v.is_f64()), "{name}");
    }
    assert_eq!(json["diverged_at"].as_f64(), Some(at));
    let back: SimResult = serde_json::from_value(json).unwrap();
    assert_eq!(back.status, Status::Diverged);
}

#[test]
fn bounded_sliding_gain_flies_sampled_2ms_and_10ms() {
    for (comm_step, max_chi_deg) in [(0.002, 0.5), (0.01, 3.0)] {
        let r = run(&format!(
            r#"{{"mode": "sampled", "comm_step": {comm_step}, "output_interval": {comm_step}, "gains": {{"m_max": 0.3}}}}"#
        ));
        assert_eq!(r.status, Status::Completed, "comm_step {comm_step}: {:?}", r.message);
        assert_clean(&r);
        let chi = deg(r.metrics.rms_error.chi);
        assert!(chi < max_chi_deg, "comm_step {comm_step}: RMS e_chi {chi} deg");
        let m = r.signals.get("m").unwrap();
        assert!(m.iter().all(|&m| m <= 0.3 + 1e-12), "m stays below m_max");
    }
}

#[test]
fn weight_as_a_force_is_reported_cleanly() {
    // `docs/model.md` section 1: W = 14515 * 9.81 N breaks the paper's gains; whatever the outcome, no NaN.
    for controller in ["ftc", "baseline"] {
        let r =
            run(&format!(r#"{{"controller": "{controller}", "plant": {{"W": 142392.15}}, "output_interval": 0.01}}"#));
        assert_clean(&r);
        match r.status {
            Status::Completed => assert!(r.diverged_at.is_none()),
            Status::Diverged => assert!(r.diverged_at.is_some() && r.message.is_some()),
        }
        let m = &r.metrics.rms_error;
        assert!(m.v.is_finite() && m.gamma.is_finite() && m.chi.is_finite());
    }
    let ftc = run(r#"{"plant": {"W": 142392.15}, "output_interval": 0.01}"#);
    assert_eq!(ftc.status, Status::Diverged, "the FTC loop with W as a force diverges");
}

#[test]
fn output_interval_decimates_without_changing_metrics() {
    let full = run("{}");
    let coarse = run(r#"{"output_interval": 0.01}"#);
    assert_eq!(coarse.time.len(), 6_001);
    assert_eq!(coarse.metrics, full.metrics, "metrics use every step");
    let v_full = full.signals.get("V").unwrap();
    let v_coarse = coarse.signals.get("V").unwrap();
    for (i, v) in v_coarse.iter().enumerate() {
        assert_eq!(*v, v_full[10 * i]);
    }
}

#[test]
fn csv_has_one_header_and_a_row_per_sample() {
    let r = run(r#"{"duration": 2, "output_interval": 0.1}"#);
    let mut out = Vec::new();
    r.write_csv(&mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + r.time.len());
    assert_eq!(r.time.len(), 21);
    assert!(lines[0].starts_with("\"time\",\"V\",\"gamma\",\"chi\",\"V_m\""));
    assert_eq!(lines[0].split(',').count(), 1 + ftc::result::SIGNALS.len());
    let last: Vec<f64> = lines[21].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(last[0], 2.0);
    assert_eq!(last[1], *r.signals.get("V").unwrap().last().unwrap());
}

#[test]
fn duration_not_a_multiple_of_the_step_ends_exactly() {
    let r = run(r#"{"duration": 1.0005, "output_interval": 0.001}"#);
    assert_eq!(r.status, Status::Completed);
    assert_eq!(*r.time.last().unwrap(), 1.0005);
    assert_eq!(r.time.len(), 1002);
}

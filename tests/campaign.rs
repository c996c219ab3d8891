//! Fault campaigns through the public API: reproducibility, grid size, aggregates.

use std::sync::atomic::AtomicBool;

use ftc::campaign::{self, Aggregates, CampaignPlan, CampaignSpec, CaseStatus};

fn plan(json: &str) -> CampaignPlan {
    CampaignPlan::new(&serde_json::from_str::<CampaignSpec>(json).unwrap()).unwrap()
}

fn run_all(p: &CampaignPlan, threads: usize) -> Vec<campaign::CaseOutcome> {
    let indices: Vec<usize> = (0..p.len()).collect();
    campaign::run(p, &indices, Some(threads), &AtomicBool::new(false), |_| {})
}

const ONSET: &str = r#"{"scenario": {"duration": 30, "output_interval": 0.01},
  "variations": [{"path": ["/faults/n/points/1/0", "/faults/n/points/2/0"], "uniform": [10, 25]},
                 {"path": "/faults/n/points/2/1", "uniform": [0.3, 0.9]}],
  "samples": 6, "seed": SEED, "success": {"max_rms_error": {"chi": 0.0002}, "max_sigma_error": 0.03}}"#;

#[test]
fn same_seed_same_cases_and_numbers_other_seed_other_cases() {
    let a = run_all(&plan(&ONSET.replace("SEED", "7")), 2);
    let b = run_all(&plan(&ONSET.replace("SEED", "7")), 1);
    assert_eq!(a, b, "thread count and run do not change any case");
    let c = run_all(&plan(&ONSET.replace("SEED", "8")), 2);
    assert_ne!(a[0].parameters, c[0].parameters);
    assert_ne!(a[0].metrics, c[0].metrics);
    // The FTC design holds over these step faults: it estimates the drawn sigma_n.
    for case in &a {
        assert_eq!(case.status, CaseStatus::Completed);
        let drawn = case.parameters["/faults/n/points/2/1"].as_f64().unwrap();
        let estimated = case.metrics.as_ref().unwrap().sigma_hat_final.n;
        assert!((estimated - drawn).abs() < 0.03, "case {}: sigma^_n {estimated} vs {drawn}", case.index);
        assert!(case.success, "case {}: {:?}", case.index, case.metrics.as_ref().unwrap().rms_error);
    }
    let agg = Aggregates::of(&a);
    assert_eq!((agg.finished, agg.successes, agg.success_rate), (6, 6, 1.0));
}

#[test]
fn grid_campaign_separates_ftc_from_baseline() {
    let p = plan(
        r#"{"scenario": {"duration": 30, "output_interval": 0.01},
            "variations": [{"path": "/controller", "values": ["ftc", "baseline"]},
                           {"path": "/faults/mu/points/2/1", "values": [0.5, 0.8, 1.0]}],
            "success": {"max_rms_error": {"chi": 0.001}}}"#,
    );
    assert_eq!(p.len(), 6);
    let cases = run_all(&p, 2);
    let agg = Aggregates::of(&cases);
    assert_eq!(agg.finished, 6);
    // The baseline (with the paper's thrust and load-factor faults still on) misses the
    // heading bound whatever the bank-angle fault; FTC holds everywhere.
    let success: Vec<bool> = cases.iter().map(|c| c.success).collect();
    assert_eq!(success, [true, true, true, false, false, false]);
    assert_eq!(agg.successes, 3);
    assert_eq!(agg.worst_cases[0], 3, "the baseline with the worst bank-angle fault first");
    let mut failures = agg.worst_cases[..3].to_vec();
    failures.sort();
    assert_eq!(failures, [3, 4, 5]);
    let chi = |i: usize| cases[i].metrics.as_ref().unwrap().rms_error.chi;
    assert!(chi(3) > chi(4) && chi(4) > chi(5), "a stronger bank-angle fault, a larger heading error");
    let rms = agg.rms_error.unwrap();
    assert!(rms.chi.worst >= rms.chi.p95 && rms.chi.p95 >= rms.chi.mean);
    let worst_chi = cases.iter().filter_map(|c| c.metrics.as_ref()).map(|m| m.rms_error.chi).fold(0.0, f64::max);
    assert_eq!(rms.chi.worst, worst_chi);
}

#[test]
fn csv_has_a_row_per_case() {
    let p = plan(r#"{"scenario": {"duration": 2}, "variations": [{"path": "/gains/zeta", "values": [30, 50, -5]}]}"#);
    let cases = run_all(&p, 2);
    let mut out = Vec::new();
    campaign::write_csv(&cases, &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[0].starts_with("\"index\",\"status\",\"success\",\"/gains/zeta\",\"rms_error_V\""));
    assert!(lines[3].starts_with("2,invalid,false,-5,"));
    assert_eq!(lines[1].split(',').count(), lines[0].split(',').count());
}

#[test]
fn campaign_figure_shows_successes_and_failures_apart() {
    let p = plan(
        r#"{"scenario": {"duration": 30, "output_interval": 0.01},
            "variations": [{"path": "/faults/mu/points/2/1", "values": [0.5, 0.7, 0.9]}, {"path": "/controller", "values": ["ftc", "baseline"]}],
            "success": {"max_rms_error": {"chi": 0.001}}}"#,
    );
    let cases = run_all(&p, 2);
    let metric: ftc::figures::CaseMetric = "rms_error.chi".parse().unwrap();
    let svg = ftc::figures::campaign(&cases, "/faults/mu/points/2/1", metric).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let circles = |fill: &str| {
        doc.descendants().filter(|n| n.has_tag_name("circle") && n.attribute("fill") == Some(fill)).count()
    };
    // One legend dot per series plus one dot per case: FTC succeeds, the baseline fails.
    assert_eq!(circles("#2CA02C"), 1 + 3, "success dots");
    assert_eq!(circles("#D62728"), 1 + 3, "failure dots");
    let text: String = doc.descendants().filter_map(|n| n.text()).collect::<Vec<_>>().join("|");
    assert!(text.contains("Campaign: 3 of 6 cases succeed"), "{text}");
    assert!(text.contains("RMS e_chi (deg)") && text.contains("/faults/mu/points/2/1"));
    assert!(text.contains("0.50") && !text.contains("0.6000000"), "tick labels are rounded");
    assert!("rms_error.psi".parse::<ftc::figures::CaseMetric>().is_err());
    assert!(
        ftc::figures::campaign(&cases, "/controller", metric).is_err(),
        "a non-numeric parameter cannot be an axis"
    );
}

#[test]
fn dopri5_campaign_matches_rk4_case_by_case() {
    let rk4 = run_all(&plan(&ONSET.replace("SEED", "7")), 2);
    let dopri5 = run_all(
        &plan(&ONSET.replace("SEED", "7").replace(r#""duration": 30,"#, r#""duration": 30, "solver": "dopri5","#)),
        2,
    );
    for (a, b) in rk4.iter().zip(&dopri5) {
        assert_eq!(a.parameters, b.parameters, "the same draws");
        assert_eq!(b.status, CaseStatus::Completed);
        let (ma, mb) = (a.metrics.as_ref().unwrap(), b.metrics.as_ref().unwrap());
        for (x, y) in [
            (ma.rms_error.v, mb.rms_error.v),
            (ma.rms_error.gamma, mb.rms_error.gamma),
            (ma.rms_error.chi, mb.rms_error.chi),
        ] {
            assert!((x / y - 1.0).abs() < 0.01, "case {}: RMS {x} (rk4 1 ms) vs {y} (dopri5)", a.index);
        }
        assert!((ma.sigma_hat_final.n - mb.sigma_hat_final.n).abs() < 1e-3);
        assert_eq!(a.success, b.success, "case {}", a.index);
    }
}

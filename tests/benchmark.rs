//! The benchmark suite on its reduced size: the scorecard of our designs with real
//! numbers, reruns bit for bit, and `ftc benchmark` writing its three files.

use std::process::Command;

use ftc::benchmark::{flights_of, fly, fly_design, BenchDesign, CaseInputs, CaseScore, DesignReport, Suite};

const DEG: f64 = 180.0 / std::f64::consts::PI;

fn reduced(design: BenchDesign, cases: &[&str]) -> DesignReport {
    let suite = Suite::published();
    let names: Vec<String> = cases.iter().map(|c| c.to_string()).collect();
    fly_design(&suite, &suite.select(&names).unwrap(), design, true, Some(2), || ()).unwrap()
}

fn case<'a>(report: &'a DesignReport, name: &str) -> &'a CaseScore {
    &report.cases[name]
}

#[test]
fn the_robust_design_recovers_and_estimates_where_the_baseline_does_not() {
    let cases = ["paper", "abrupt-combined", "severe"];
    let robust = reduced(BenchDesign::Robust, &cases);
    let baseline = reduced(BenchDesign::Baseline, &cases);
    let paper = case(&robust, "paper");
    assert_eq!((paper.flights, paper.completed, paper.success_rate), (1, 1, 1.0));
    let rms = paper.rms_error.unwrap();
    assert!(rms.chi * DEG > 0.005 && rms.chi * DEG < 0.012, "RMS e_chi {} deg", rms.chi * DEG);
    let loe = paper.loe_convergence.as_ref().unwrap();
    assert_eq!((loe.t.settled, loe.n.settled, loe.mu.settled), (1, 1, 1), "{loe:?}");
    assert!(loe.n.worst.unwrap() < 2.0, "sigma^_n within 0.02 of 0.6 in {:?} s", loe.n.worst);
    assert!(paper.loe_final_error.as_ref().unwrap().n < 0.02);
    let min = paper.min_effectiveness.as_ref().unwrap();
    assert!((min.t - 0.4).abs() < 1e-3 && min.n == 0.6 && min.mu == 0.8, "{min:?}");
    // The fault flags find each of the three faults within half a second, on the right actuator.
    let fdi = paper.fdi.as_ref().unwrap();
    let [t, n, mu] = [&fdi.detection.t, &fdi.detection.n, &fdi.detection.mu];
    assert_eq!([(t.events, t.settled), (n.events, n.settled), (mu.events, mu.settled)], [(1, 1); 3], "{fdi:?}");
    for d in [t, n, mu] {
        assert!(
            d.worst.unwrap() > 0.25 && d.worst.unwrap() < 0.6,
            "flagged after {:?} s (persistence 0.25 s)",
            d.worst
        );
    }
    assert_eq!((fdi.isolated, fdi.wrong_actuator, fdi.false_alarms, fdi.false_alarm_time), (3, 0, 0, 0.0));
    // Without FTC the paper's faults cost 12.9 m/s RMS in V (`docs/model.md` section 6: 12.89 in continuous mode).
    let without = case(&baseline, "paper");
    assert_eq!(without.success_rate, 0.0);
    let v = without.rms_error.unwrap().v;
    assert!((12.8..13.0).contains(&v), "baseline RMS e_V {v}");
    assert_eq!(without.loe_convergence.as_ref().unwrap().n.settled, 0, "the baseline's sigma^ stays 1");
    let flags = without.fdi.as_ref().unwrap();
    assert_eq!((flags.detection.n.events, flags.detection.n.settled, flags.isolated), (1, 0, 0), "never raised");
    // Abrupt steps of all three actuators: the robust design recovers from each onset.
    let combined = case(&robust, "abrupt-combined");
    assert_eq!(combined.success_rate, 1.0);
    assert_eq!((combined.recovery.events, combined.recovery.settled), (3, 3), "{:?}", combined.recovery);
    assert!(case(&baseline, "abrupt-combined").rms_error.unwrap().chi > 10.0 * combined.rms_error.unwrap().chi);
    // Severe faults (sigma down to 0.2-0.5) push the commands to their limits.
    let severe = case(&robust, "severe");
    assert!(severe.saturation.as_ref().unwrap().mu > 0.2, "{:?}", severe.saturation);
    assert_eq!(robust.flights, 3);
    assert_eq!(robust.cases_passed, robust.cases.values().filter(|c| c.success_rate == 1.0).count());
}

#[test]
fn suite_v2_flies_stuck_actuators_and_biases() {
    let cases = ["stuck-T", "stuck-n", "stuck-mu", "actuator-bias", "sensor-bias"];
    let robust = reduced(BenchDesign::Robust, &cases);
    // The actuator biases are absorbed: the tracking holds, the estimate takes them for a loss.
    let bias = case(&robust, "actuator-bias");
    assert_eq!(bias.success_rate, 1.0);
    assert!(bias.rms_error.unwrap().chi * DEG < 0.05, "{:?}", bias.rms_error);
    assert!(bias.loe_final_error.unwrap().t > 0.1, "{:?}", bias.loe_final_error);
    // A stuck bank angle: the heading is lost, the command pinned at its limit.
    let mu = case(&robust, "stuck-mu");
    assert_eq!(mu.success_rate, 0.0);
    assert!(mu.rms_error.unwrap().chi * DEG > 30.0 && mu.saturation.unwrap().mu > 0.5, "{mu:?}");
    assert!(mu.fdi.as_ref().unwrap().false_alarms >= 1, "flags without a loss of effectiveness count as false");
    // A sensor bias: the loop tracks what it measures, so the true state is off by the bias
    // (a step at 20 s: RMS over 60 s = |b| sqrt(40 / 60)).
    let suite = Suite::published();
    let flown = flights_of(&suite, &suite.select(&["sensor-bias".into()]).unwrap(), BenchDesign::Robust, true).unwrap();
    let b = flown[0].2.sensor_faults.v.bias.as_ref().unwrap().at(60.0);
    let rms = case(&robust, "sensor-bias").rms_error.unwrap().v;
    assert!(b.abs() > 0.1 && (rms / (b.abs() * (40.0f64 / 60.0).sqrt()) - 1.0).abs() < 0.1, "RMS e_V {rms}, bias {b}");

    // A stuck thrust changes nothing before its time, bit for bit, and the flight after.
    let flown = flights_of(&suite, &suite.select(&["stuck-T".into()]).unwrap(), BenchDesign::Robust, true).unwrap();
    let stuck = &flown[0].2;
    let at = stuck.actuator_faults.t.stuck_at.unwrap();
    let mut healthy = stuck.clone();
    healthy.actuator_faults.t.stuck_at = None;
    let (a, b) = (fly(stuck, &CaseInputs::of(stuck)), fly(&healthy, &CaseInputs::of(&healthy)));
    let before = a.time.iter().filter(|&&t| t <= at).count();
    assert!((5.0..40.0).contains(&at) && before > 1000);
    assert_eq!(a.x[..before], b.x[..before]);
    assert!((a.x[a.x.len() - 1][0] - b.x[b.x.len() - 1][0]).abs() > 0.1, "V differs once the thrust is stuck");
}

#[test]
fn the_paper_design_diverges_at_a_10_ms_communication_step() {
    let paper = reduced(BenchDesign::Paper, &["sampled-10ms"]);
    let coarse = case(&paper, "sampled-10ms");
    assert_eq!((coarse.flights, coarse.completed, coarse.success_rate), (1, 0, 0.0));
    assert!(coarse.rms_error.is_none() && coarse.min_effectiveness.is_none());
}

#[test]
fn reruns_repeat_bit_for_bit() {
    let cases = ["noise", "drift", "stuck-n", "actuator-bias", "sensor-bias"];
    let a = serde_json::to_string(&reduced(BenchDesign::Robust, &cases)).unwrap();
    let b = serde_json::to_string(&reduced(BenchDesign::Robust, &cases)).unwrap();
    assert_eq!(a, b);
}

#[test]
fn the_command_writes_json_markdown_and_self_contained_html() {
    let dir = std::env::temp_dir().join(format!("ftc-benchmark-test-{}", std::process::id()));
    let run = |out: &std::path::Path| {
        let status = Command::new(env!("CARGO_BIN_EXE_ftc"))
            .args(["benchmark", "--design", "robust", "--reduced", "--case", "nominal", "--case", "early", "--quiet"])
            .arg("-o")
            .arg(out)
            .status()
            .unwrap();
        assert!(status.success());
        std::fs::read_to_string(out.join("report.json")).unwrap()
    };
    let json = run(&dir.join("a"));
    assert_eq!(json, run(&dir.join("b")), "the report holds no timing");
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(report["suite"], "ftc-benchmark/2");
    assert!(report["cores"].as_u64().unwrap() >= 1 && !report["commit"].as_str().unwrap().is_empty());
    let early = &report["designs"]["robust"]["cases"]["early"];
    assert_eq!(early["success_rate"], 1.0);
    assert_eq!(early["recovery"]["events"], 3);
    let md = std::fs::read_to_string(dir.join("a/report.md")).unwrap();
    assert!(md.contains("## robust") && md.contains("| early | 100 % of 1 |"), "{md}");
    let html = std::fs::read_to_string(dir.join("a/report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.contains("<svg") && html.contains("<td>early</td>"));
    assert!(!html.replace("http://www.w3.org/2000/svg", "").contains("http"), "no network resources");
    let unknown = Command::new(env!("CARGO_BIN_EXE_ftc"))
        .args(["benchmark", "--case", "nope", "-o"])
        .arg(dir.join("c"))
        .output()
        .unwrap();
    assert_eq!(unknown.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("unknown case `nope`"));
    std::fs::remove_dir_all(&dir).unwrap();
}

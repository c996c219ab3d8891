//! Faults beyond the loss of effectiveness (`actuator_faults`, `sensor_faults`) in both
//! semantics: what the controller sees and what the plant receives.

use ftc::{simulate, Scenario, SimResult, Status};

fn fly(doc: &str) -> SimResult {
    let r = simulate(&Scenario::from_json_str(doc).expect("valid scenario"));
    assert_eq!(r.status, Status::Completed, "{:?}", r.message);
    r
}

const HEALTHY: &str = r#""preset": "robust", "output_interval": 0.01,
    "faults": {"T": {"constant": 1}, "n": {"constant": 1}, "mu": {"constant": 1}}"#;

#[test]
fn a_sensor_bias_moves_the_true_heading_off_the_reference() {
    for mode in ["continuous", "sampled"] {
        let bias = 1f64.to_radians();
        let r = fly(&format!(
            r#"{{{HEALTHY}, "mode": "{mode}", "sensor_faults": {{"chi": {{"bias": {{"points": [[0, 0], [20, 0], [20, {bias}]]}}}}}}}}"#
        ));
        let (chi, chi_m, meas) =
            (r.signals.get("chi").unwrap(), r.signals.get("chi_m").unwrap(), r.signals.get("chi_meas").unwrap());
        let last = r.time.len() - 1;
        // The controller tracks what it measures: the true heading sits one bias below.
        assert!((meas[last] - chi[last] - bias).abs() < 1e-12, "{mode}");
        assert!(((chi[last] - chi_m[last]) + bias).abs() < 0.05f64.to_radians(), "{mode}: {}", chi[last] - chi_m[last]);
        let k = r.time.iter().position(|t| *t >= 10.0).unwrap();
        assert!((chi[k] - chi_m[k]).abs() < 0.01f64.to_radians(), "{mode}: before the fault");
    }
}

#[test]
fn a_stuck_load_factor_costs_the_tracking() {
    let healthy = fly(&format!("{{{HEALTHY}}}"));
    let stuck = fly(&format!(r#"{{{HEALTHY}, "actuator_faults": {{"n": {{"stuck_at": 30}}}}}}"#));
    let (h, s) = (healthy.metrics.rms_error.gamma, stuck.metrics.rms_error.gamma);
    assert!(s > 10.0 * h, "RMS e_gamma stuck {s} vs healthy {h}");
    let before = |r: &SimResult| {
        let k = r.time.iter().position(|t| *t >= 29.0).unwrap();
        r.signals.get("gamma").unwrap()[k]
    };
    assert_eq!(before(&healthy), before(&stuck), "nothing changes before the onset");
}

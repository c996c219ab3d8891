//! The adaptive solvers (dopri5, dop853; the Rosenbrock methods ros4 and rodas3) against RK4 at
//! 0.1 ms on the paper's closed loop: metrics, convergence with the tolerance, exact stops
//! at the signals' breakpoints, step statistics.

use ftc::{simulate, Scenario, SimResult, Status};

fn run(doc: &str) -> SimResult {
    simulate(&Scenario::from_json_str(doc).expect("valid scenario"))
}

/// The paper's faults made abrupt: the thrust ramp replaced by a step to 0.5 at 10 s.
const ABRUPT: &str = r#""faults": {"T": {"points": [[0, 1], [10, 1], [10, 0.5]]}}, "gains": {"m_max": 0.3}"#;

/// Largest difference of signal `name` between two results on the same sample times.
fn max_diff(a: &SimResult, b: &SimResult, name: &str) -> f64 {
    assert_eq!(a.time.len(), b.time.len());
    assert!(a.time.iter().zip(&b.time).all(|(s, t)| (s - t).abs() < 1e-9), "same sample times");
    let (a, b) = (a.signals.get(name).unwrap(), b.signals.get(name).unwrap());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// dopri5 at the default tolerance reproduces RK4 at 0.1 ms: RMS errors within 1 %,
/// final sigma^ within 1e-3, at a fraction of the steps.
fn agrees_with_rk4(scenario: &str) -> SimResult {
    let r = solver_agrees_with_rk4("dopri5", scenario);
    let stats = r.solver_stats;
    assert!(stats.accepted > 100 && stats.accepted < 6_000, "{stats:?}");
    assert!(stats.max_step < 0.2, "{stats:?}");
    r
}

/// `solver` at the default tolerance reproduces RK4 at 0.1 ms (as [`agrees_with_rk4`]).
fn solver_agrees_with_rk4(solver: &str, scenario: &str) -> SimResult {
    let sep = if scenario.is_empty() { "" } else { ", " };
    let reference = run(&format!(r#"{{{scenario}{sep}"step": 0.0001, "output_interval": 0.01}}"#));
    let r = run(&format!(r#"{{{scenario}{sep}"solver": "{solver}", "output_interval": 0.01}}"#));
    assert_eq!(r.status, Status::Completed, "{:?}", r.message);
    let (a, b) = (&r.metrics, &reference.metrics);
    for (name, x, y) in [
        ("V", a.rms_error.v, b.rms_error.v),
        ("gamma", a.rms_error.gamma, b.rms_error.gamma),
        ("chi", a.rms_error.chi, b.rms_error.chi),
    ] {
        assert!((x / y - 1.0).abs() < 0.01, "{solver} {scenario}: RMS e_{name} {x} vs RK4 {y}");
    }
    let (s, t) = (&a.sigma_hat_final, &b.sigma_hat_final);
    for (x, y) in [(s.t, t.t), (s.n, t.n), (s.mu, t.mu)] {
        assert!((x - y).abs() < 1e-3, "{solver} {scenario}: sigma^ {x} vs RK4 {y}");
    }
    let stats = r.solver_stats;
    assert!(stats.min_step > 0.0 && stats.min_step <= stats.max_step, "{stats:?}");
    assert!(stats.max_consecutive_rejections <= 3, "{solver} {scenario}: {stats:?}");
    r
}

/// Evaluations beyond the steps' own (two to start, six per step): one per restart
/// at a breakpoint or after a projection moved the state.
fn restarts(r: &SimResult) -> u64 {
    let s = r.solver_stats;
    s.rhs_evaluations - 2 - 6 * (s.accepted + s.rejected)
}

#[test]
fn paper_ftc_agrees_with_rk4() {
    let r = agrees_with_rk4("");
    // Breakpoints of the paper: faults at 10, 20 (two signals), 30, 50 s; r_gamma corners at 15, 25, 35, 45 s.
    assert!(restarts(&r) >= 8, "a restart at every breakpoint: {}", restarts(&r));
    assert_eq!(r.metrics.sigma_convergence.n[0].fault_at, 20.0);
}

#[test]
fn baseline_agrees_with_rk4() {
    let r = agrees_with_rk4(r#""controller": "baseline""#);
    assert!((r.metrics.rms_error.v - 12.89).abs() < 0.05, "`docs/model.md` section 6");
}

#[test]
fn abrupt_faults_agree_with_rk4() {
    agrees_with_rk4(ABRUPT);
}

/// The Rosenbrock methods: the same accuracy, one Jacobian per accepted step and one
/// factorization per step tried.
fn rosenbrock_agrees_with_rk4(solver: &str, scenario: &str) -> SimResult {
    let r = solver_agrees_with_rk4(solver, scenario);
    let s = r.solver_stats;
    assert_eq!(s.jacobian_evaluations, s.accepted, "{solver}: {s:?}");
    assert_eq!(s.factorizations, s.accepted + s.rejected, "{solver}: {s:?}");
    r
}

#[test]
fn ros4_paper_baseline_and_abrupt_faults_agree_with_rk4() {
    let r = rosenbrock_agrees_with_rk4("ros4", "");
    assert_eq!(r.metrics.sigma_convergence.n[0].fault_at, 20.0);
    rosenbrock_agrees_with_rk4("ros4", r#""controller": "baseline""#);
    rosenbrock_agrees_with_rk4("ros4", ABRUPT);
}

#[test]
fn dop853_paper_baseline_and_abrupt_faults_agree_with_rk4() {
    // Order 8: fewer, longer steps than dopri5's, held near its own stability limit for
    // the zeta = 50 input filter (about 6 / 50 s).
    let r = solver_agrees_with_rk4("dop853", "");
    assert!(r.solver_stats.accepted < 1_000 && r.solver_stats.max_step > 0.1, "{:?}", r.solver_stats);
    assert_eq!(r.metrics.sigma_convergence.n[0].fault_at, 20.0);
    solver_agrees_with_rk4("dop853", r#""controller": "baseline""#);
    solver_agrees_with_rk4("dop853", ABRUPT);
}

#[test]
fn hochost4_paper_baseline_and_abrupt_faults_agree_with_rk4() {
    // The input filter, the sliding term's relaxation and the thrust's adaptation mode
    // exactly: longer steps than dopri5's (whose largest sits at about 3.3 / 70 s).
    let r = solver_agrees_with_rk4("hochost4", "");
    let s = r.solver_stats;
    assert!(s.max_step > 0.1 && s.accepted < 2_000, "{s:?}");
    assert_eq!((s.jacobian_evaluations, s.factorizations), (0, 0));
    assert_eq!(r.metrics.sigma_convergence.n[0].fault_at, 20.0);
    solver_agrees_with_rk4("hochost4", r#""controller": "baseline""#);
    solver_agrees_with_rk4("hochost4", ABRUPT);
}

#[test]
fn hochost4_at_rtol_1e_5_agrees_with_rk4_in_steps_limited_by_accuracy() {
    // The tolerance the benchmarks run it at: a tenth of the default's, steps twice as long.
    let r = solver_agrees_with_rk4("hochost4", r#""rtol": 1e-5"#);
    assert!(r.solver_stats.max_step > 0.2 && r.solver_stats.accepted < 1_300, "{:?}", r.solver_stats);
    let r = solver_agrees_with_rk4("hochost4", r#""rtol": 1e-5, "controller": "baseline""#);
    assert!(r.solver_stats.max_step > 0.4 && r.solver_stats.accepted < 700, "{:?}", r.solver_stats);
    let r = solver_agrees_with_rk4("hochost4", &format!(r#""rtol": 1e-5, {ABRUPT}"#));
    assert!(r.solver_stats.accepted < 1_200, "{:?}", r.solver_stats);
}

#[test]
fn rodas3_paper_agrees_with_rk4() {
    rosenbrock_agrees_with_rk4("rodas3", "");
}

#[test]
fn stiff_steps_are_not_capped_by_the_input_filter() {
    // zeta = 1000: dopri5's steps are held near its stability limit (3.3 / zeta on the real
    // axis; the controller hovers about it, largest 4.0 ms); ros4's and hochost4's are not,
    // and they take a third of the steps at the same accuracy.
    let doc = |solver: &str| format!(r#"{{"gains": {{"zeta": 1000}}, "solver": "{solver}", "output_interval": 0.01}}"#);
    let (dopri5, ros4, exponential) = (run(&doc("dopri5")), run(&doc("ros4")), run(&doc("hochost4")));
    assert!(dopri5.solver_stats.max_step < 4.5 / 1000.0, "{:?}", dopri5.solver_stats);
    // hochost4 takes the filter exactly, so its steps are not capped either.
    for stiff in [&ros4, &exponential] {
        assert!(stiff.solver_stats.max_step > 0.02, "{:?}", stiff.solver_stats);
        assert!(3 * stiff.solver_stats.accepted < dopri5.solver_stats.accepted, "{:?}", stiff.solver_stats);
        let (a, b) = (&stiff.metrics.rms_error, &dopri5.metrics.rms_error);
        for (x, y) in [(a.v, b.v), (a.gamma, b.gamma), (a.chi, b.chi)] {
            assert!((x / y - 1.0).abs() < 0.01, "RMS {x} vs dopri5 {y}");
        }
    }
}

#[test]
fn halving_rtol_reduces_the_error() {
    let reference = run(r#"{"step": 0.0001, "output_interval": 0.01}"#);
    let errors: Vec<f64> = [1e-4, 5e-5, 2.5e-5, 1.25e-5]
        .iter()
        .map(|rtol| {
            max_diff(
                &run(&format!(r#"{{"solver": "dopri5", "rtol": {rtol}, "output_interval": 0.01}}"#)),
                &reference,
                "V",
            )
        })
        .collect();
    for w in errors.windows(2) {
        assert!(w[1] < 0.75 * w[0], "error in V against RK4 0.1 ms as rtol halves: {errors:?}");
    }
    // Roughly proportional to rtol (the global error of a tolerance-proportional method).
    assert!(errors[0] / errors[3] > 4.0, "{errors:?}");
}

#[test]
fn samples_land_on_breakpoints() {
    // Samples requested every 10 s: exactly at the faults of 10 s and 20 s.
    let r = run(r#"{"solver": "dopri5", "output_interval": 10}"#);
    assert_eq!(r.time, vec![0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]);
    let reference = run(r#"{"step": 0.0001, "output_interval": 10}"#);
    // At a jump the value before it holds (`docs/model.md` section 2: the first point of a repeated time).
    assert_eq!(r.signals.get("sigma_n").unwrap()[2], 1.0);
    assert_eq!(r.signals.get("sigma_n").unwrap()[3], 0.6);
    assert!(max_diff(&r, &reference, "V") < 1e-4 && max_diff(&r, &reference, "sigma_hat_n") < 1e-4);
    // Between samples the steps still stop at every breakpoint: the run after the jump
    // at 20 s starts from the state at 20 s with the new sigma_n, never across it.
    let fine = run(r#"{"solver": "dopri5", "output_interval": 0.5}"#);
    let at = |r: &SimResult, t: f64| r.time.iter().position(|&s| s == t).unwrap();
    assert_eq!(fine.signals.get("sigma_n").unwrap()[at(&fine, 20.0)], 1.0);
    assert_eq!(fine.signals.get("sigma_n").unwrap()[at(&fine, 20.5)], 0.6);
}

#[test]
fn output_interval_need_not_be_a_multiple_of_step() {
    let r = run(r#"{"solver": "dopri5", "duration": 1, "output_interval": 0.0015}"#);
    assert_eq!(r.time.len(), 668);
    assert_eq!(*r.time.last().unwrap(), 1.0);
    assert!((r.time[1] - 0.0015).abs() < 1e-15);
}

#[test]
fn solver_fields_are_validated() {
    let field = |doc: &str| Scenario::from_json_str(doc).unwrap_err().field;
    assert_eq!(field(r#"{"solver": "dopri5", "mode": "sampled"}"#), "/solver");
    assert_eq!(field(r#"{"solver": "dopri5", "rtol": 0}"#), "/rtol");
    assert_eq!(field(r#"{"solver": "dopri5", "rtol": 1}"#), "/rtol");
    assert_eq!(field(r#"{"solver": "dopri5", "atol": -1e-9}"#), "/atol");
    assert_eq!(field(r#"{"solver": "rk45"}"#), "/solver");
    assert_eq!(field(r#"{"solver": "ros4", "mode": "sampled"}"#), "/solver");
    assert_eq!(field(r#"{"solver": "rodas3", "rtol": 0}"#), "/rtol");
}

#[test]
fn rk4_statistics_count_every_step() {
    let r = run(r#"{"duration": 1, "output_interval": 0.01}"#);
    let s = r.solver_stats;
    assert_eq!((s.accepted, s.rejected, s.rhs_evaluations), (1000, 0, 4000));
    assert!((s.min_step - 0.001).abs() < 1e-12 && (s.max_step - 0.001).abs() < 1e-12);
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["solver_stats"]["accepted"], 1000);
}

#[test]
fn sampled_statistics_count_the_sub_steps_of_each_communication_step() {
    // 100 communication steps of 10 ms, each integrated in ten RK4 sub-steps of 1 ms.
    let s = run(r#"{"mode": "sampled", "comm_step": 0.01, "step": 0.001, "duration": 1, "output_interval": 0.01}"#)
        .solver_stats;
    assert_eq!((s.accepted, s.rejected, s.rhs_evaluations), (100, 0, 4000));
    // 200 communication steps of 5 ms, each in ten sub-steps of 0.5 ms.
    let s = run(r#"{"mode": "sampled", "comm_step": 0.005, "step": 0.0005, "duration": 1, "output_interval": 0.01}"#)
        .solver_stats;
    assert_eq!((s.accepted, s.rhs_evaluations), (200, 200 * 10 * 4));
    assert!((s.max_step - 0.005).abs() < 1e-12);
}

#[test]
fn a_diverging_run_stops_cleanly_under_dopri5() {
    // `docs/model.md` section 1: W as a force breaks the paper's gains; whatever happens, no NaN.
    let r = run(r#"{"solver": "dopri5", "controller": "ftc", "plant": {"W": 142392.15}, "output_interval": 0.01}"#);
    for (name, ..) in ftc::result::SIGNALS {
        assert!(r.signals.get(name).unwrap().iter().all(|v| v.is_finite()), "{name}");
    }
    match r.status {
        Status::Completed => assert!(r.diverged_at.is_none()),
        Status::Diverged => assert!(*r.time.last().unwrap() <= r.diverged_at.unwrap() && r.message.is_some()),
    }
}

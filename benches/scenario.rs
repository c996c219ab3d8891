//! Speed of the paper scenario (`cargo bench --bench scenario`).
//!
//! `library/*` runs [`ftc::simulate`] (`robust_*`: the robust design), recording all 25 output signals at every step
//! unless the name says otherwise (`output_10ms`: every 10th step, metrics still every step);
//! `dopri5/*` runs the error-controlled integrator at its default tolerance, `dop853/*` the
//! eighth-order pair and `ros4/*` the Rosenbrock method (`src/simulation/rosenbrock.rs`) likewise,
//! `hochost4/*` the exponential method (`src/simulation/exponential.rs`) at rtol 1e-5;
//! `hand_written/*` is the yardstick of the core issue: a plain RK4 loop over the
//! same closed loop with hand-derived Jacobians, fixed-size arrays, no recording
//! (`benches/hand_written`, also `examples/bare_rk4.rs`); `*_metrics` adds the tracking
//! metrics at every step.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use ftc::Scenario;

fn scenario(doc: &str) -> Scenario {
    Scenario::from_json_str(doc).expect("valid scenario")
}

/// The closed loop of eq. (8)-(21) and (26) written out by hand (also `examples/bare_rk4.rs`).
mod hand_written;

fn paper(c: &mut Criterion) {
    let mut group = c.benchmark_group("paper_60s");
    group.sample_size(20);
    for (name, doc) in [
        ("library/continuous_1ms", r#"{}"#),
        ("library/continuous_1ms_output_10ms", r#"{"output_interval": 0.01}"#),
        ("library/continuous_10ms", r#"{"step": 0.01, "output_interval": 0.01}"#),
        ("library/sampled_1ms", r#"{"mode": "sampled"}"#),
        // The robust design beside the paper's (issue: per-step cost within 1.2x).
        ("library/robust_continuous_1ms_output_10ms", r#"{"preset": "robust", "output_interval": 0.01}"#),
        ("library/robust_sampled_1ms", r#"{"preset": "robust", "mode": "sampled"}"#),
        // dopri5 at the default tolerance: samples every 10 ms from the dense output, or
        // only the metrics (samples at 0 and 60 s); the baseline; the faults made abrupt.
        ("dopri5/output_10ms", r#"{"solver": "dopri5", "output_interval": 0.01}"#),
        ("dopri5/metrics_only", r#"{"solver": "dopri5", "output_interval": 60}"#),
        ("dopri5/baseline_metrics_only", r#"{"solver": "dopri5", "controller": "baseline", "output_interval": 60}"#),
        (
            "dopri5/abrupt_metrics_only",
            r#"{"solver": "dopri5", "output_interval": 60, "gains": {"m_max": 0.3}, "faults": {"T": {"points": [[0, 1], [10, 1], [10, 0.5]]}}}"#,
        ),
        // dop853 (order 8) at the default tolerance, as dopri5 above.
        ("dop853/output_10ms", r#"{"solver": "dop853", "output_interval": 0.01}"#),
        ("dop853/metrics_only", r#"{"solver": "dop853", "output_interval": 60}"#),
        ("dop853/baseline_metrics_only", r#"{"solver": "dop853", "controller": "baseline", "output_interval": 60}"#),
        (
            "dop853/abrupt_metrics_only",
            r#"{"solver": "dop853", "output_interval": 60, "gains": {"m_max": 0.3}, "faults": {"T": {"points": [[0, 1], [10, 1], [10, 0.5]]}}}"#,
        ),
        // hochost4 (exponential: the stiff linear modes exactly) at rtol 1e-5, where it meets the
        // accuracy of dopri5 at the default (tests/dopri5.rs), and at the default tolerance.
        ("hochost4/output_10ms", r#"{"solver": "hochost4", "rtol": 1e-5, "output_interval": 0.01}"#),
        ("hochost4/metrics_only", r#"{"solver": "hochost4", "rtol": 1e-5, "output_interval": 60}"#),
        (
            "hochost4/baseline_metrics_only",
            r#"{"solver": "hochost4", "rtol": 1e-5, "controller": "baseline", "output_interval": 60}"#,
        ),
        (
            "hochost4/abrupt_metrics_only",
            r#"{"solver": "hochost4", "rtol": 1e-5, "output_interval": 60, "gains": {"m_max": 0.3}, "faults": {"T": {"points": [[0, 1], [10, 1], [10, 0.5]]}}}"#,
        ),
        ("hochost4/rtol_1e-6_metrics_only", r#"{"solver": "hochost4", "output_interval": 60}"#),
        // ros4 (Rosenbrock, J by differences) at the default tolerance, as dopri5 above.
        ("ros4/output_10ms", r#"{"solver": "ros4", "output_interval": 0.01}"#),
        ("ros4/metrics_only", r#"{"solver": "ros4", "output_interval": 60}"#),
        ("ros4/baseline_output_10ms", r#"{"solver": "ros4", "controller": "baseline", "output_interval": 0.01}"#),
        (
            "ros4/abrupt_output_10ms",
            r#"{"solver": "ros4", "output_interval": 0.01, "gains": {"m_max": 0.3}, "faults": {"T": {"points": [[0, 1], [10, 1], [10, 0.5]]}}}"#,
        ),
        ("library/baseline_1ms_output_10ms", r#"{"controller": "baseline", "output_interval": 0.01}"#),
        (
            "library/abrupt_1ms_output_10ms",
            r#"{"output_interval": 0.01, "gains": {"m_max": 0.3}, "faults": {"T": {"points": [[0, 1], [10, 1], [10, 0.5]]}}}"#,
        ),
    ] {
        let s = scenario(doc);
        group.bench_function(name, |b| b.iter(|| ftc::simulate(black_box(&s))));
    }
    for (name, h) in [("hand_written/continuous_1ms", 0.001), ("hand_written/continuous_10ms", 0.01)] {
        group.bench_function(name, |b| b.iter(|| hand_written::run(black_box(h))));
    }
    // With the tracking metrics (RMS, max |e|, IAE) at every step, as `examples/bare_rk4.rs`.
    group.bench_function("hand_written/continuous_1ms_metrics", |b| {
        b.iter(|| hand_written::run_with_metrics(black_box(0.001)))
    });
    group.finish();
}

criterion_group!(benches, paper);
criterion_main!(benches);

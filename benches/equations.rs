//! The UAV written as equations (`plants/uav.json`) against the native plant
//! (`cargo bench --bench equations`): `f`, `(f, df/du)` and `(f, df/dsigma)` at points of
//! the paper's run, each at a new state (the state-only part recomputed) and at the state of
//! the last call (one closed-loop stage evaluates `f` three times there), and the paper's
//! closed loop (60 s at 1 ms, RK4, the law at every stage) flown by the engine with each
//! plant (the scenario's plant the native UAV, or `plants/uav.json` as its plant document).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use ftc::plant::NonAffinePlant;
use ftc::uav::{Uav, UavParams};
use ftc::Scenario;
use nalgebra::Vector3;

#[path = "../tests/support/uav_equations.rs"]
mod uav_equations;
use uav_equations::{uav_equations, UAV};

/// Points along the paper's run: states, commands, LOE factors.
fn points() -> Vec<[Vector3<f64>; 3]> {
    (0..64)
        .map(|i| {
            let t = i as f64 * 0.9;
            [
                Vector3::new(300.0 + (0.1 * t).sin(), 0.08 * (0.2 * t).sin(), 0.5 * (0.17 * t).sin()),
                Vector3::new(
                    41_000.0 + 30_000.0 * (0.3 * t).sin().abs(),
                    1.0 + 2.0 * (0.1 * t).sin().abs(),
                    1.2 * (0.17 * t).cos(),
                ),
                Vector3::new(1.0 - 0.01 * t, if t > 20.0 { 0.6 } else { 1.0 }, if t > 20.0 { 0.8 } else { 1.0 }),
            ]
        })
        .collect()
}

fn per_point<P: NonAffinePlant>(c: &mut Criterion, group: &str, plant: &P) {
    let pts = points();
    let mut g = c.benchmark_group(group);
    g.bench_function("f", |b| b.iter(|| pts.iter().map(|[x, u, s]| plant.f(black_box(x), u, s)[0]).sum::<f64>()));
    g.bench_function("f_and_jacobian_u", |b| {
        b.iter(|| pts.iter().map(|[x, u, s]| plant.f_and_jacobian_u(black_box(x), u, s).1[0]).sum::<f64>())
    });
    g.bench_function("f_and_jacobian_sigma", |b| {
        b.iter(|| pts.iter().map(|[x, u, s]| plant.f_and_jacobian_sigma(black_box(x), u, s).1[0]).sum::<f64>())
    });
    // One stage's three calls at one state: the law's (f, df/du), the auxiliary system's
    // (f, df/dsigma), the plant's f.
    g.bench_function("stage_at_one_state", |b| {
        b.iter(|| {
            pts.iter()
                .map(|[x, u, s]| {
                    let x = black_box(x);
                    plant.f_and_jacobian_u(x, u, s).1[0]
                        + plant.f_and_jacobian_sigma(x, u, s).1[0]
                        + plant.f(x, u, &Vector3::repeat(1.0))[0]
                })
                .sum::<f64>()
        })
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    per_point(c, "native", &Uav::new(UavParams::default()));
    per_point(c, "equations", &uav_equations());
    let native = Scenario::preset("paper").unwrap();
    let plant: serde_json::Value = serde_json::from_str(UAV).unwrap();
    let equations = Scenario::from_value(serde_json::json!({"preset": "paper", "plant": plant})).unwrap();
    let mut g = c.benchmark_group("paper_60s_1ms");
    g.sample_size(10);
    for (name, s) in [("native", &native), ("equations", &equations)] {
        g.bench_function(name, |b| b.iter(|| ftc::simulate(black_box(s)).time.len()));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Model Exchange cost: 60 s of the paper's closed loop, both units as ME under the
//! RK4 test master (tests/common/master.rs) through the FMI 2.0 C API, against the
//! core's continuous engine in process (`ftc simulate --mode continuous`), both with
//! RK4 at 1 ms and no recording, and against the same master calling the two
//! models' [`Model`] functions directly in Rust (no C ABI, no instance checks): the
//! model's own evaluation. Each RK4 stage evaluates both units once: 240,000
//! evaluations per run, so (C API - direct) / 240,000 is the FMI overhead per
//! derivative evaluation and direct / 240,000 the model's own evaluation.
//!
//! `cargo bench -p ftc-fmu-runtime --bench model_exchange -- --warm-up-time 1 --measurement-time 3`

#[path = "../tests/common/master.rs"]
mod master;

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use ftc::{simulate, Scenario};
use ftc_fmu::variables::start_values;
use ftc_fmu::{controller, plant, FtcController, Model, Plant};
use master::{run, Fmi2, Fmi3};

/// The RK4 master of `master::run` on the models themselves: per stage, set time
/// and states, exchange x and u through the value stores, evaluate the derivatives.
fn direct(h: f64, duration: f64) -> f64 {
    let (mut pv, mut cv) = (start_values(Plant::VARIABLES), start_values(FtcController::VARIABLES));
    let mut p = Plant::build(&pv, 0.0).unwrap();
    let mut c = FtcController::build(&cv, 0.0).unwrap();
    let mut y = [0.0; 17];
    p.continuous_states(&mut y[..3]);
    c.continuous_states(&mut y[3..]);
    let mut rhs = |t: f64, y: &[f64; 17]| {
        p.set_time(t);
        c.set_time(t);
        p.set_continuous_states(&y[..3]);
        c.set_continuous_states(&y[3..]);
        p.outputs(&mut pv).unwrap();
        cv[controller::V..controller::V + 3].copy_from_slice(&pv[plant::V..plant::V + 3]);
        c.outputs(&mut cv).unwrap();
        pv[plant::T..plant::T + 3].copy_from_slice(&cv[controller::T..controller::T + 3]);
        let mut dy = [0.0; 17];
        p.derivatives(&pv, &mut dy[..3]).unwrap();
        c.derivatives(&cv, &mut dy[3..]).unwrap();
        dy
    };
    let axpy = |y: &[f64; 17], k: &[f64; 17], a: f64| -> [f64; 17] { std::array::from_fn(|i| y[i] + k[i] * a) };
    let steps = (duration / h).round() as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        let k1 = rhs(t, &y);
        let k2 = rhs(t + 0.5 * h, &axpy(&y, &k1, 0.5 * h));
        let k3 = rhs(t + 0.5 * h, &axpy(&y, &k2, 0.5 * h));
        let k4 = rhs(t + h, &axpy(&y, &k3, h));
        let slope: [f64; 17] = std::array::from_fn(|i| k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]);
        y = axpy(&y, &slope, h / 6.0);
    }
    y[2]
}

fn bench(c: &mut Criterion) {
    let mut scenario = Scenario::preset("paper").unwrap();
    scenario.output_interval = 60.0;
    let mut group = c.benchmark_group("60 s of the paper, RK4 at 1 ms");
    group.sample_size(10);
    group.bench_function("core continuous engine (in process)", |b| b.iter(|| black_box(simulate(&scenario))));
    group.bench_function("both models called directly (Rust, no C ABI)", |b| b.iter(|| black_box(direct(0.001, 60.0))));
    group.bench_function("both units as FMI 2.0 Model Exchange under the RK4 master", |b| {
        b.iter(|| black_box(run::<Fmi2>(0.001, 60.0, false)))
    });
    group.bench_function("both units as FMI 3.0 Model Exchange under the RK4 master", |b| {
        b.iter(|| black_box(run::<Fmi3>(0.001, 60.0, false)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

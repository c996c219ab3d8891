//! Campaign throughput (`cargo bench --bench campaign`): eight paper-sized cases
//! (60 s, RK4 at 1 ms, and `dopri5/`, `dop853/`, `hochost4/`: the error-controlled integrators) on one and on two
//! worker threads, against one case alone.

use std::hint::black_box;
use std::sync::atomic::AtomicBool;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ftc::campaign::{self, CampaignPlan, CampaignSpec};

fn throughput(c: &mut Criterion) {
    let mut group = c.benchmark_group("campaign");
    group.sample_size(10);
    // The same eight cases with RK4 at 1 ms (the names of the first bench), with dopri5, dop853 and
    // hochost4 (at rtol 1e-5, its accuracy-equivalent tolerance).
    for (prefix, scenario) in [
        ("", "{}"),
        ("dopri5/", r#"{"solver": "dopri5"}"#),
        ("dop853/", r#"{"solver": "dop853"}"#),
        ("hochost4/", r#"{"solver": "hochost4", "rtol": 1e-5}"#),
    ] {
        let spec: CampaignSpec = serde_json::from_str(&format!(
            r#"{{"scenario": {scenario}, "variations": [{{"path": "/gains/zeta", "values": [30, 35, 40, 45, 50, 55, 60, 65]}}]}}"#
        ))
        .expect("a campaign");
        let plan = CampaignPlan::new(&spec).expect("a valid campaign");
        let indices: Vec<usize> = (0..plan.len()).collect();
        group.throughput(Throughput::Elements(1));
        group.bench_function(format!("{prefix}single_case"), |b| b.iter(|| campaign::run_case(black_box(&plan), 0)));
        group.throughput(Throughput::Elements(plan.len() as u64));
        for threads in [1, 2] {
            group.bench_function(format!("{prefix}8_cases_{threads}_threads"), |b| {
                b.iter(|| campaign::run(black_box(&plan), &indices, Some(threads), &AtomicBool::new(false), |_| {}))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, throughput);
criterion_main!(benches);

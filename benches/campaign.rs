//! Campaign throughput (`cargo bench --bench campaign`): eight paper-sized cases
//! (60 s at 1 ms) on one and on two worker threads, against one case alone.

use std::hint::black_box;
use std::sync::atomic::AtomicBool;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ftc::campaign::{self, CampaignPlan, CampaignSpec};

fn throughput(c: &mut Criterion) {
    let spec: CampaignSpec = serde_json::from_str(
        r#"{"variations": [{"path": "/gains/zeta", "values": [30, 35, 40, 45, 50, 55, 60, 65]}]}"#,
    )
    .expect("a campaign");
    let plan = CampaignPlan::new(&spec).expect("a valid campaign");
    let indices: Vec<usize> = (0..plan.len()).collect();
    let mut group = c.benchmark_group("campaign");
    group.sample_size(10);
    group.throughput(Throughput::Elements(1));
    group.bench_function("single_case", |b| b.iter(|| campaign::run_case(black_box(&plan), 0)));
    group.throughput(Throughput::Elements(plan.len() as u64));
    for threads in [1, 2] {
        group.bench_function(format!("8_cases_{threads}_threads"), |b| {
            b.iter(|| campaign::run(black_box(&plan), &indices, Some(threads), &AtomicBool::new(false), |_| {}))
        });
    }
    group.finish();
}

criterion_group!(benches, throughput);
criterion_main!(benches);

//! The trade of the fault detection rule ([`ftc::fdi`]): threshold and persistence
//! against false alarms under the T5 noise and detection times of T1's abrupt faults
//! and of linear drifts, in the `robust` preset.
//!
//! `cargo run --release --example fdi_trade [-- --seeds 100 --cases 300]` prints a
//! Markdown table. The flags do not act on the loop, so each run is flown once and the
//! rules are replayed on its sigma^ trajectory (recorded at every 1 ms step, where the
//! engine updates the flags).

use ftc::campaign::{CampaignPlan, CampaignSpec};
use ftc::channels::Actuator;
use ftc::engine::run;
use ftc::fdi::{FaultDetector, FdiRule};
use ftc::metrics::{Fdi, MetricsAccumulator};
use ftc::result::{Cancelled, SampleSink, SIGNALS};
use ftc::signal::Signal;
use ftc::{Scenario, Status};
use nalgebra::Vector3;

/// Time, true sigma and sigma^ of every sample.
#[derive(Default)]
struct Estimates(Vec<(f64, Vector3<f64>, [f64; 3])>);

fn column(name: &str) -> usize {
    SIGNALS.iter().position(|(n, ..)| *n == name).expect("a signal")
}

impl SampleSink for Estimates {
    fn sample(&mut self, t: f64, v: &[f64; SIGNALS.len()]) -> Result<(), Cancelled> {
        let (s, h) = (column("sigma_T"), column("sigma_hat_T"));
        self.0.push((t, Vector3::new(v[s], v[s + 1], v[s + 2]), [v[h], v[h + 1], v[h + 2]]));
        Ok(())
    }
}

/// Flies `s` with an output sample at every step.
fn fly(mut s: Scenario) -> Estimates {
    s.output_interval = s.step;
    let mut e = Estimates::default();
    let summary = run(&s, &mut e).expect("a recording takes every sample");
    assert_eq!(summary.status, Status::Completed, "{:?}", summary.message);
    e
}

/// The score of `rule` on one run.
fn score(rule: FdiRule, e: &Estimates) -> Fdi {
    let mut detector = FaultDetector::new(rule);
    let mut acc = MetricsAccumulator::new(rule.threshold);
    for (t, sigma, hat) in &e.0 {
        acc.push_flags(*t, sigma, detector.update(*t, hat));
    }
    acc.finish().fdi
}

fn arg(name: &str, default: usize) -> usize {
    let args: Vec<String> = std::env::args().collect();
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).map_or(default, |v| v.parse().expect("a count"))
}

fn main() {
    let seeds = arg("--seeds", 100);
    let cases = arg("--cases", 300);
    let robust = Scenario::preset("robust").expect("preset");
    let healthy = Scenario {
        faults: ftc::channels::PerActuator {
            t: Signal::Constant(1.0),
            n: Signal::Constant(1.0),
            mu: Signal::Constant(1.0),
        },
        ..robust.clone()
    };
    eprintln!("{seeds} noise seeds, {cases} T1 cases, 6 drifts");
    let noisy: Vec<Estimates> = (1..=seeds as u64)
        .map(|seed| {
            let mut s = healthy.clone();
            s.noise.v.sd = 0.2;
            s.noise.gamma.sd = 0.05f64.to_radians();
            s.noise.chi.sd = 0.05f64.to_radians();
            s.noise.rate = 100.0;
            s.noise.seed = seed;
            fly(s)
        })
        .collect();
    let spec: CampaignSpec =
        serde_json::from_str(include_str!("campaigns/t1-abrupt-combined.json")).expect("a campaign document");
    let plan = CampaignPlan::new(&spec).expect("a valid campaign");
    let abrupt: Vec<Estimates> =
        (0..cases.min(plan.len())).map(|i| fly(plan.case(i).scenario.expect("a valid case"))).collect();
    // Linear drifts from 1 at 10 s to 0.4 and 0.7 at 40 s, one actuator at a time.
    let drifts: Vec<Estimates> = [(0, 0.4), (1, 0.4), (2, 0.4), (0, 0.7), (1, 0.7), (2, 0.7)]
        .into_iter()
        .map(|(i, end)| {
            let mut s = healthy.clone();
            let ramp = Signal::Points(vec![[0.0, 1.0], [10.0, 1.0], [40.0, end]]);
            match i {
                0 => s.faults.t = ramp,
                1 => s.faults.n = ramp,
                _ => s.faults.mu = ramp,
            }
            fly(s)
        })
        .collect();

    println!(
        "| threshold | persistence (s) | hysteresis | noise runs with a false alarm | false alarms (time, s) \
         | T1 onsets to sigma <= 0.9 | detected | isolated | median / worst detection (s) | onsets to <= 0.8 detected within 2 s \
         | T1 false alarms | drifts: worst detection (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for threshold in [0.05, 0.1, 0.15, 0.2, 0.25] {
        for persistence in [0.1, 0.25, 0.5, 1.0] {
            let rule = FdiRule { threshold, persistence, hysteresis: 0.4 * threshold };
            let (mut alarmed, mut alarms, mut alarm_time) = (0, 0, 0.0);
            for e in &noisy {
                let f = score(rule, e);
                alarmed += usize::from(f.false_alarms.count > 0);
                alarms += f.false_alarms.count;
                alarm_time += f.false_alarms.time;
            }
            let (mut onsets, mut detected, mut isolated, mut times, mut t1_alarms) = (0, 0, 0, vec![], 0);
            let (mut deep, mut deep_detected) = (0, 0);
            for e in &abrupt {
                let f = score(rule, e);
                t1_alarms += f.false_alarms.count;
                // T1's onsets that the targets name: steps to sigma <= 0.9.
                for (i, t, depth) in steps(e).into_iter().filter(|s| s.2 <= 0.9) {
                    onsets += 1;
                    let d = f
                        .detections
                        .iter()
                        .find(|d| d.actuator == Actuator::ALL[i].name() && (d.fault_at - t).abs() < 0.01);
                    let time = d.and_then(|d| d.detection_time);
                    if let Some(dt) = time {
                        detected += 1;
                        times.push(dt);
                    }
                    isolated += usize::from(d.is_some_and(|d| d.isolated));
                    if depth <= 0.8 {
                        deep += 1;
                        deep_detected += usize::from(time.is_some_and(|t| t <= 2.0));
                    }
                }
            }
            times.sort_by(f64::total_cmp);
            let median = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
            let worst = times.last().copied().unwrap_or(f64::NAN);
            let drift_worst = drifts
                .iter()
                .flat_map(|e| score(rule, e).detections)
                .map(|d| d.detection_time.unwrap_or(f64::INFINITY))
                .fold(0.0, f64::max);
            println!(
                "| {threshold} | {persistence} | {:.3} | {alarmed} / {} | {alarms} ({alarm_time:.2}) | {onsets} | {detected} \
                 | {isolated} | {median:.3} / {worst:.3} | {deep_detected} / {deep} | {t1_alarms} | {drift_worst:.3} |",
                rule.hysteresis,
                noisy.len()
            );
        }
    }
}

/// The steps of the true sigma in a run: actuator, last time at the old value, new value.
fn steps(e: &Estimates) -> Vec<(usize, f64, f64)> {
    let mut out = vec![];
    for w in e.0.windows(2) {
        for i in 0..3 {
            if w[1].1[i] < w[0].1[i] - 1e-9 {
                out.push((i, w[0].0, w[1].1[i]));
            }
        }
    }
    out
}

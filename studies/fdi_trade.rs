//! The trade of the fault detection rule ([`ftc::fdi`]): threshold and persistence
//! against false alarms under the T5 noise and detection times of T1's abrupt faults
//! and of linear drifts, in the `robust` preset.
//!
//! `cargo run --release -p ftc --example fdi_trade [-- --seeds 100 --cases 300]` prints a
//! Markdown table; `-- --analyse` instead lists, for the default rule on the T1 cases,
//! every flag raised on a healthy actuator and every detection slower than 2 s, with the
//! true sigma and sigma^ of the three actuators when it happened. The flags do not act on the loop, so each run is flown once and the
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
    score_with(rule.threshold, e, |t, hat| detector.update(t, hat))
}

/// The score of any detector `flags(t, sigma^)` on one run, a true loss of at least
/// `faulty` counting as a fault.
fn score_with(faulty: f64, e: &Estimates, mut flags: impl FnMut(f64, &[f64; 3]) -> [bool; 3]) -> Fdi {
    let mut acc = MetricsAccumulator::new(faulty);
    for (t, sigma, hat) in &e.0 {
        acc.push_flags(*t, sigma, flags(*t, hat));
    }
    acc.finish().fdi
}

/// A trial rule (not the crate's): a one-sided CUSUM of the estimated loss over an
/// allowance `k`, `g' = max(0, g + (1 - sigma^ - k) dt)`, the flag up while `g >= h`
/// (loss-seconds) and down once `g` is back at 0.
struct Cusum {
    k: f64,
    h: f64,
    g: [f64; 3],
    up: [bool; 3],
    last: Option<f64>,
}

impl Cusum {
    fn new(k: f64, h: f64) -> Self {
        Self { k, h, g: [0.0; 3], up: [false; 3], last: None }
    }

    fn update(&mut self, t: f64, hat: &[f64; 3]) -> [bool; 3] {
        let dt = t - self.last.unwrap_or(t);
        self.last = Some(t);
        for ((g, up), hat) in self.g.iter_mut().zip(&mut self.up).zip(hat) {
            *g = (*g + (1.0 - hat - self.k) * dt).max(0.0);
            *up = if *up { *g > 0.0 } else { *g >= self.h };
        }
        self.up
    }
}

/// The CUSUM trial's table: faults are true losses >= 0.1 (the steps to sigma <= 0.9).
fn cusum_table(noisy: &[Estimates], abrupt: &[Estimates], drifts: &[Estimates]) {
    println!("\nCUSUM trial (a fault is a true loss >= 0.1):\n");
    println!("| allowance k | h (loss s) | noise runs with a false alarm | false alarms | T1 onsets to sigma <= 0.9 | detected | isolated | median / worst detection (s) | T1 false alarms | drifts: worst detection (s) |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    // Each (k, h) alone, then (`or`) together with the default threshold rule: either raises.
    let grid = [0.06, 0.08, 0.1, 0.12].into_iter().flat_map(|k| [0.02, 0.05, 0.1, 0.2].map(|h| (k, h, false)));
    for (k, h, or) in grid.chain([(0.08, 0.2, true), (0.1, 0.2, true)]) {
        {
            let fdi = |e: &Estimates| {
                let mut c = Cusum::new(k, h);
                let mut d = FaultDetector::new(FdiRule::default());
                score_with(0.1, e, |t, hat| {
                    let (a, b) = (c.update(t, hat), d.update(t, hat));
                    std::array::from_fn(|i| a[i] || (or && b[i]))
                })
            };
            let noise: Vec<Fdi> = noisy.iter().map(fdi).collect();
            let alarmed = noise.iter().filter(|f| f.false_alarms.count > 0).count();
            let alarms: u32 = noise.iter().map(|f| f.false_alarms.count).sum();
            let t1 = T1Score::of(abrupt, fdi);
            let (median, worst) = t1.median_worst();
            println!(
                "| {k}{} | {h} | {alarmed} / {} | {alarms} | {} | {} | {} | {median:.3} / {worst:.3} | {} | {:.3} |",
                if or { " or the default rule" } else { "" },
                noisy.len(),
                t1.onsets,
                t1.times.len(),
                t1.isolated,
                t1.alarms,
                drift_worst(drifts, fdi),
            );
        }
    }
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
    let seeds = if std::env::args().any(|a| a == "--analyse") { 0 } else { seeds };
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
    let spec: CampaignSpec = serde_json::from_str(include_str!("../examples/campaigns/t1-abrupt-combined.json"))
        .expect("a campaign document");
    let plan = CampaignPlan::new(&spec).expect("a valid campaign");
    let abrupt: Vec<Estimates> =
        (0..cases.min(plan.len())).map(|i| fly(plan.case(i).scenario.expect("a valid case"))).collect();
    // Linear drifts from 1 at 10 s to 0.4 and 0.7 at 40 s, one actuator at a time.
    if std::env::args().any(|a| a == "--analyse") {
        analyse(FdiRule::default(), &abrupt);
        return;
    }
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

    if std::env::args().any(|a| a == "--cusum") {
        cusum_table(&noisy, &abrupt, &drifts);
        return;
    }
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
            let t1 = T1Score::of(&abrupt, |e| score(rule, e));
            let (median, worst) = t1.median_worst();
            let drift_worst = drift_worst(&drifts, |e| score(rule, e));
            println!(
                "| {threshold} | {persistence} | {:.3} | {alarmed} / {} | {alarms} ({alarm_time:.2}) | {} | {} \
                 | {} | {median:.3} / {worst:.3} | {} / {} | {} | {drift_worst:.3} |",
                rule.hysteresis,
                noisy.len(),
                t1.onsets,
                t1.times.len(),
                t1.isolated,
                t1.deep_within_2s,
                t1.deep,
                t1.alarms,
            );
        }
    }
}

/// A rule's score on T1's onsets that the targets name: steps to sigma <= 0.9.
struct T1Score {
    onsets: usize,
    /// Detection times of the onsets detected, sorted.
    times: Vec<f64>,
    isolated: usize,
    /// Steps to sigma <= 0.8, and those of them detected within 2 s.
    deep: usize,
    deep_within_2s: usize,
    /// Flags raised on an actuator scored healthy.
    alarms: u32,
}

impl T1Score {
    fn of(runs: &[Estimates], fdi: impl Fn(&Estimates) -> Fdi) -> Self {
        let mut s = T1Score { onsets: 0, times: vec![], isolated: 0, deep: 0, deep_within_2s: 0, alarms: 0 };
        for e in runs {
            let f = fdi(e);
            s.alarms += f.false_alarms.count;
            for (i, t, depth) in steps(e).into_iter().filter(|s| s.2 <= 0.9) {
                s.onsets += 1;
                let d = f
                    .detections
                    .iter()
                    .find(|d| d.actuator == Actuator::ALL[i].name() && (d.fault_at - t).abs() < 0.01);
                let time = d.and_then(|d| d.detection_time);
                s.times.extend(time);
                s.isolated += usize::from(d.is_some_and(|d| d.isolated));
                if depth <= 0.8 {
                    s.deep += 1;
                    s.deep_within_2s += usize::from(time.is_some_and(|t| t <= 2.0));
                }
            }
        }
        s.times.sort_by(f64::total_cmp);
        s
    }

    fn median_worst(&self) -> (f64, f64) {
        let median = self.times.get(self.times.len() / 2).copied().unwrap_or(f64::NAN);
        (median, self.times.last().copied().unwrap_or(f64::NAN))
    }
}

/// The slowest detection of the drifts (infinite for one never flagged).
fn drift_worst(drifts: &[Estimates], fdi: impl Fn(&Estimates) -> Fdi) -> f64 {
    drifts.iter().flat_map(|e| fdi(e).detections).map(|d| d.detection_time.unwrap_or(f64::INFINITY)).fold(0.0, f64::max)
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

/// The flags `rule` raises on a healthy actuator (true loss below its threshold) and its
/// detections slower than 2 s, case by case, with the three true sigma and sigma^ then.
fn analyse(rule: FdiRule, runs: &[Estimates]) {
    let names = Actuator::ALL.map(|a| a.name());
    let at = |e: &Estimates, t: f64| e.0.iter().find(|s| s.0 >= t - 1e-9).map_or(e.0[e.0.len() - 1], |s| *s);
    let show = |v: &[f64]| v.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(" ");
    println!("| case | kind | actuator | at (s) | until (s) | true sigma T n mu | sigma^ T n mu | onsets before (actuator at s to sigma) |");
    println!("|---|---|---|---|---|---|---|---|");
    for (case, e) in runs.iter().enumerate() {
        let onsets = steps(e);
        let before = |t: f64| {
            let list: Vec<String> =
                onsets.iter().filter(|o| o.1 <= t).map(|(i, t0, v)| format!("{} {t0:.2} {v:.2}", names[*i])).collect();
            list.join(", ")
        };
        // A flag raised on an actuator scored healthy, from `from` until `until`.
        let flagged = |i: usize, from: f64, until: String| {
            let (_, s, h) = at(e, from);
            println!(
                "| {case} | healthy flagged | {} | {from:.3} | {until} | {} | {} | {} |",
                names[i],
                show(s.as_slice()),
                show(&h),
                before(from)
            );
        };
        let mut detector = FaultDetector::new(rule);
        let mut raised: [Option<f64>; 3] = [None; 3];
        for (t, sigma, hat) in &e.0 {
            let flags = detector.update(*t, hat);
            for i in 0..3 {
                let healthy = 1.0 - sigma[i] < rule.threshold - 1e-12;
                match (raised[i], flags[i]) {
                    (None, true) if healthy => raised[i] = Some(*t),
                    (Some(from), false) => {
                        flagged(i, from, format!("{t:.3}"));
                        raised[i] = None;
                    }
                    _ => {}
                }
            }
        }
        for (i, from) in raised.iter().enumerate() {
            if let Some(from) = *from {
                flagged(i, from, "end".into());
            }
        }
        for d in score(rule, e).detections {
            if d.detection_time.is_none_or(|dt| dt > 2.0) {
                let t = d.detected_at.unwrap_or(d.fault_at + 2.0);
                let (_, s, h) = at(e, t);
                let kind = match d.detection_time {
                    Some(dt) => format!("slow detection {dt:.2} s"),
                    None => "not detected".into(),
                };
                println!(
                    "| {case} | {kind} | {} | {:.3} | {t:.3} | {} | {} | {} |",
                    d.actuator,
                    d.fault_at,
                    show(s.as_slice()),
                    show(&h),
                    before(t)
                );
            }
        }
    }
}

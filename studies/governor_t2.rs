//! The reference governor ([`ftc::governor`]) on T2's severe combined faults: every case of
//! `examples/campaigns/t2-severe-combined.json` flown without and with `gains.governor`.
//!
//! `cargo run --release -p ftc --example governor_t2 [-- --cases 200 --spec FILE --verbose]` prints a
//! Markdown table of the targets: completed runs, RMS error to the (governed)
//! reference, the fraction of the run a command sat at a limit, the lowest airspeed over
//! the trim airspeed, and what the governed reference cost against the mission's.

use ftc::campaign::{CampaignPlan, CampaignSpec};
use ftc::{simulate, Scenario, Status};

fn arg(name: &str) -> Option<String> {
    let args: Vec<String> = std::env::args().collect();
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned()
}

/// What one flight scores against the targets.
struct Score {
    completed: bool,
    /// RMS e_V (m/s), e_gamma, e_chi (deg) against the reference the controller follows.
    rms: [f64; 3],
    /// The largest fraction of the run any command sat at a limit.
    at_limit: f64,
    /// The lowest airspeed over the initial (trim) airspeed.
    min_airspeed: f64,
    /// RMS chi minus the mission's heading response and its final deficit (deg).
    mission_chi: Option<(f64, f64)>,
}

fn fly(s: &Scenario) -> Score {
    let r = simulate(s);
    let m = &r.metrics;
    let v = r.signals.get("V").expect("signal V");
    Score {
        completed: r.status == Status::Completed,
        rms: [m.rms_error.v, m.rms_error.gamma.to_degrees(), m.rms_error.chi.to_degrees()],
        at_limit: m.saturation.t.max(m.saturation.n).max(m.saturation.mu),
        min_airspeed: v.iter().copied().fold(f64::INFINITY, f64::min) / s.initial.v,
        mission_chi: m.mission_error.map(|e| (e.chi.to_degrees(), e.at_end.chi.to_degrees())),
    }
}

fn quantiles(mut v: Vec<f64>) -> String {
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    format!("{:.3} / {:.3} / {:.3}", at(0.5), at(0.9), at(1.0))
}

fn main() {
    let text = match arg("--spec") {
        Some(path) => std::fs::read_to_string(path).expect("a readable campaign document"),
        None => include_str!("../examples/campaigns/t2-severe-combined.json").to_owned(),
    };
    let spec: CampaignSpec = serde_json::from_str(&text).expect("a campaign document");
    let plan = CampaignPlan::new(&spec).expect("a valid campaign");
    let cases = arg("--cases").map_or(plan.len(), |c| c.parse::<usize>().expect("a count").min(plan.len()));
    let verbose = std::env::args().any(|a| a == "--verbose");
    println!(
        "| governor | completed | RMS e_V (m/s) median / p90 / worst | RMS e_gamma (deg) | RMS e_chi (deg) \
         | within 1 m/s, 0.1 deg, 0.1 deg | at a limit (fraction of the run) | cases at a limit <= 10 % \
         | min V / trim | cases >= 0.8 | mission RMS e_chi (deg) | final heading deficit (deg) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for governor in [false, true] {
        let scores: Vec<Score> = (0..cases)
            .map(|i| {
                let mut s = plan.case(i).scenario.expect("a valid case");
                s.gains.governor = governor;
                let score = fly(&s);
                if verbose {
                    eprintln!(
                        "governor {governor} case {i}: rms {:?} at_limit {:.3} min V {:.3} mission {:?}",
                        score.rms, score.at_limit, score.min_airspeed, score.mission_chi
                    );
                }
                score
            })
            .collect();
        let column = |f: &dyn Fn(&Score) -> f64| quantiles(scores.iter().map(f).collect());
        let count = |f: &dyn Fn(&Score) -> bool| scores.iter().filter(|s| f(s)).count();
        let mission = |f: &dyn Fn((f64, f64)) -> f64| match scores.iter().all(|s| s.mission_chi.is_some()) {
            true => column(&|s: &Score| f(s.mission_chi.expect("with the governor"))),
            false => "-".to_owned(),
        };
        println!(
            "| {} | {} / {cases} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            if governor { "on" } else { "off" },
            count(&|s| s.completed),
            column(&|s| s.rms[0]),
            column(&|s| s.rms[1]),
            column(&|s| s.rms[2]),
            count(&|s| s.rms[0] <= 1.0 && s.rms[1] <= 0.1 && s.rms[2] <= 0.1),
            column(&|s| s.at_limit),
            count(&|s| s.at_limit <= 0.1),
            column(&|s| s.min_airspeed),
            count(&|s| s.min_airspeed >= 0.8),
            mission(&|(rms, _)| rms),
            mission(&|(_, deficit)| deficit.abs()),
        );
    }
}

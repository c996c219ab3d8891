//! Which communication steps the sampled (co-simulation) loop flies at, with the
//! paper's unbounded sliding gain and with `m_max = 0.3` (`docs/model.md` sections 3 and 6).
//!
//! `cargo run --release -p ftc --example comm_step_sweep` prints a Markdown table.

use ftc::{simulate, Scenario, Status};

fn main() {
    let steps_ms: [f64; 11] = [0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0, 15.0, 20.0, 30.0, 50.0];
    println!("| comm_step (ms) | m_max | status | RMS e_chi (deg) | sigma^ at end (T, n, mu) |");
    println!("|---|---|---|---|---|");
    for m_max in [None, Some(0.3)] {
        for ms in steps_ms {
            let comm_step = ms * 1e-3;
            // RK4 sub-steps of at most 1 ms inside each unit.
            let step = comm_step / (comm_step / 1e-3).ceil();
            let mut scenario = Scenario::preset("paper-sampled").expect("preset");
            scenario.comm_step = comm_step;
            scenario.step = step;
            scenario.output_interval = comm_step;
            scenario.gains.m_max = m_max;
            scenario.validate().expect("valid scenario");
            let r = simulate(&scenario);
            let status = match r.status {
                Status::Completed => "completed".to_owned(),
                Status::Diverged => format!("diverged at {:.1} s", r.diverged_at.unwrap_or_default()),
            };
            let s = &r.metrics.sigma_hat_final;
            let bound = m_max.map_or("none".to_owned(), |m| m.to_string());
            println!(
                "| {ms} | {bound} | {status} | {:.3} | ({:.3}, {:.3}, {:.3}) |",
                r.metrics.rms_error.chi.to_degrees(),
                s.t,
                s.n,
                s.mu
            );
        }
    }
}

//! The core's in-process time of one run, the yardstick of `ftc.simulate`
//! (python/benches/measure.py): reads one scenario document per line on standard input
//! and answers each with the wall time (s) of `ftc::simulate` of it, the run the package
//! makes (parsed and validated first, outside the time), with the build profile of the wheel.
//!
//! `cargo build --release -p ftc-python --example core_time`

use std::io::{BufRead, Write};
use std::time::Instant;

fn main() {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    for line in std::io::stdin().lock().lines() {
        let line = line.expect("a line of standard input");
        let scenario = ftc::Scenario::from_json_str(&line).unwrap_or_else(|e| panic!("invalid scenario: {e}"));
        let started = Instant::now();
        let result = std::hint::black_box(ftc::simulate(&scenario));
        let seconds = started.elapsed().as_secs_f64();
        drop(result);
        writeln!(out, "{seconds}").and_then(|()| out.flush()).expect("standard output");
    }
}

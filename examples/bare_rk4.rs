//! The yardstick of `ftc simulate` as a whole process: the paper scenario at 1 ms RK4 as
//! the hand-written loop of `benches/hand_written` (the same code as the criterion bench's
//! `hand_written/*`), with the tracking metrics at every step, printed as `ftc simulate`
//! reports them on standard error.
//!
//! `cargo run --release --example bare_rk4 [STEP]`; `benches/process_ratio.sh` times it
//! against `ftc simulate --preset paper --output-interval 1`.

#[path = "../benches/hand_written/mod.rs"]
mod hand_written;

fn main() {
    let h = match std::env::args().nth(1) {
        Some(s) => s.parse().expect("STEP: a number of seconds"),
        None => 0.001,
    };
    let (y, m) = hand_written::run_with_metrics(std::hint::black_box(h));
    let [v, gamma, chi] = m.rms;
    eprintln!(
        "completed: RMS e_V {v:.3e} m/s, e_gamma {:.3e} deg, e_chi {:.3e} deg",
        gamma.to_degrees(),
        chi.to_degrees()
    );
    println!(
        "{{\"rms_error\": {{\"V\": {v:e}, \"gamma\": {gamma:e}, \"chi\": {chi:e}}}, \"max_abs_error\": {{\"V\": {:e}, \"gamma\": {:e}, \"chi\": {:e}}}, \"sigma_hat_final\": {{\"T\": {:e}, \"n\": {:e}, \"mu\": {:e}}}}}",
        m.max_abs[0], m.max_abs[1], m.max_abs[2], y[6], y[7], y[8]
    );
}

//! Model Exchange: both units integrated together by the RK4 master of
//! `common/master.rs` through the FMI 2.0 and the FMI 3.0 C API reproduce
//! `ftc simulate --mode continuous` (the paper's continuous semantics), and the
//! ME state machine answers misuse with exact statuses.

mod common;

use std::ffi::CString;
use std::ptr;

use common::master::{run, Fmi2, Fmi3, Recording};
use common::silent_callbacks;
use ftc::{simulate, Scenario, SimResult};
use ftc_fmu::fmi2::export::*;
use ftc_fmu::fmi2::{EventInfo, Status, CO_SIMULATION, MODEL_EXCHANGE};
use ftc_fmu::model::instantiation_token;
use ftc_fmu::{FtcController, Plant};

const H: f64 = 0.001;

fn core(duration: f64) -> SimResult {
    let mut s = Scenario::preset("paper").unwrap();
    s.duration = duration;
    s.step = H;
    s.output_interval = H;
    let result = simulate(&s);
    assert_eq!(result.status, ftc::result::Status::Completed);
    result
}

/// A signal of the recording by sample index.
type Column<'a> = (&'static str, Box<dyn Fn(usize) -> f64 + 'a>);

/// Every recorded signal equals the core's to `tol` relative to the signal's largest magnitude.
fn assert_matches(rec: &Recording, core: &SimResult, tol: f64) {
    assert_eq!(rec.time.len(), core.time.len());
    assert_eq!(rec.time, core.time, "the same grid");
    let columns: [Column; 13] = [
        ("V", Box::new(|k| rec.x[k][0])),
        ("gamma", Box::new(|k| rec.x[k][1])),
        ("chi", Box::new(|k| rec.x[k][2])),
        ("T", Box::new(|k| rec.u[k][0])),
        ("n", Box::new(|k| rec.u[k][1])),
        ("mu", Box::new(|k| rec.u[k][2])),
        ("sigma_hat_T", Box::new(|k| rec.estimates[k][0])),
        ("sigma_hat_n", Box::new(|k| rec.estimates[k][1])),
        ("sigma_hat_mu", Box::new(|k| rec.estimates[k][2])),
        ("m", Box::new(|k| rec.estimates[k][3])),
        ("V_m", Box::new(|k| rec.estimates[k][4])),
        ("gamma_m", Box::new(|k| rec.estimates[k][5])),
        ("chi_m", Box::new(|k| rec.estimates[k][6])),
    ];
    for (name, fmu) in columns {
        let reference = core.signals.get(name).unwrap();
        let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = (0..reference.len()).map(|k| (fmu(k) - reference[k]).abs()).fold(0.0, f64::max);
        assert!(worst <= tol * scale, "{name}: largest difference {worst:e} vs scale {scale:e}");
    }
}

/// RMS of e_chi = chi - chi_m as the core's metrics define it: the time-weighted
/// (trapezoidal) integral of e^2 over the run, divided by its length.
fn rms_heading_error_deg(rec: &Recording) -> f64 {
    let e2: Vec<f64> = rec.x.iter().zip(&rec.estimates).map(|(x, e)| (x[2] - e[6]).powi(2)).collect();
    let ise: f64 = rec.time.windows(2).zip(e2.windows(2)).map(|(t, e)| 0.5 * (e[0] + e[1]) * (t[1] - t[0])).sum();
    (ise / (rec.time[rec.time.len() - 1] - rec.time[0])).sqrt().to_degrees()
}

#[test]
fn fmi2_model_exchange_reproduces_the_continuous_closed_loop() {
    let rec = run::<Fmi2>(H, 60.0, true);
    let core = core(60.0);
    assert_matches(&rec, &core, 1e-9);
    // The paper's continuous result comes out of the FMUs.
    let rms = rms_heading_error_deg(&rec);
    assert!((rms - core.metrics.rms_error.chi.to_degrees()).abs() < 1e-9, "{rms}");
    assert!((rms - 0.0035).abs() < 0.0005, "RMS e_chi {rms} deg");
    // Time events: the fault ramps and jumps (10, 20, 30, 50 s) and the reference corners (15, 25, 35, 45 s).
    assert_eq!(rec.events.len(), 8, "{:?}", rec.events);
    for (t, expected) in rec.events.iter().zip([10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 45.0, 50.0]) {
        assert!((t - expected).abs() < 1e-9, "{:?}", rec.events);
    }
}

#[test]
fn fmi3_model_exchange_equals_fmi2_bit_for_bit() {
    let (a, b) = (run::<Fmi2>(H, 12.0, true), run::<Fmi3>(H, 12.0, true));
    assert_eq!(a.x, b.x);
    assert_eq!(a.u, b.u);
    assert_eq!(a.estimates, b.estimates);
    assert_eq!(a.events, b.events);
}

fn instantiate(kind: i32, token: &str) -> ftc_fmu::fmi2::Component {
    let callbacks = silent_callbacks();
    let token = CString::new(token).unwrap();
    unsafe { fmi2Instantiate(c"me".as_ptr(), kind, token.as_ptr(), ptr::null(), &callbacks, 0, 0) }
}

#[test]
fn the_model_exchange_state_machine_gives_exact_statuses() {
    let c = instantiate(MODEL_EXCHANGE, &instantiation_token::<FtcController>());
    let mut x = [0.0; 14];
    let mut info = EventInfo::default();
    unsafe {
        assert_eq!(fmi2SetTime(c, 0.0), Status::Error, "setTime before initialization");
        assert_eq!(fmi2GetDerivatives(c, x.as_mut_ptr(), 14), Status::Error);
        assert_eq!(fmi2DoStep(c, 0.0, 0.001, 1), Status::Error, "no doStep in Model Exchange");
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        // The initial states are known in initialization mode (x^(0) = x(0), u_n(0) = trim).
        assert_eq!(fmi2GetContinuousStates(c, x.as_mut_ptr(), 14), Status::Ok);
        assert_eq!(x[0], 300.0);
        assert_eq!(fmi2GetContinuousStates(c, x.as_mut_ptr(), 13), Status::Error, "nx must be 14");
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), 14), Status::Error, "not in event mode");
        assert_eq!(fmi2EnterContinuousTimeMode(c), Status::Ok);
        assert_eq!(fmi2NewDiscreteStates(c, &mut info), Status::Error, "only in event mode");
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), 14), Status::Ok);
        let mut dx = [f64::NAN; 14];
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), 14), Status::Ok);
        assert!(dx.iter().all(|v| v.is_finite()));
        x[3] = 1.5; // sigma^_T beyond its upper projection bound 1.2: a step event
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), 14), Status::Ok);
        let (mut enter, mut terminate) = (0, 0);
        assert_eq!(fmi2CompletedIntegratorStep(c, 1, &mut enter, &mut terminate), Status::Ok);
        assert_eq!((enter, terminate), (1, 0));
        assert_eq!(fmi2EnterEventMode(c), Status::Ok);
        assert_eq!(fmi2NewDiscreteStates(c, &mut info), Status::Ok);
        assert_eq!(info.values_of_continuous_states_changed, 1);
        assert_eq!((info.next_event_time_defined, info.next_event_time), (1, 15.0), "the first corner of r_gamma");
        assert_eq!(fmi2GetContinuousStates(c, x.as_mut_ptr(), 14), Status::Ok);
        assert_eq!(x[3], 1.2, "projected onto the bound");
        let nan = [f64::NAN; 14];
        assert_eq!(fmi2EnterContinuousTimeMode(c), Status::Ok);
        assert_eq!(fmi2SetContinuousStates(c, nan.as_ptr(), 14), Status::Error, "a NaN state is refused");
        assert_eq!(fmi2SetTime(c, f64::INFINITY), Status::Error);
        assert_eq!(fmi2Terminate(c), Status::Ok);
        fmi2FreeInstance(c);
    }
    // A Co-Simulation instance refuses the Model Exchange functions, and the other way round.
    let cs = instantiate(CO_SIMULATION, &instantiation_token::<Plant>());
    unsafe {
        assert_eq!(fmi2SetupExperiment(cs, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(cs), Status::Ok);
        // The derivatives are initial unknowns: readable in initialization mode. More thrust than trim accelerates.
        let (t, der_v) = ([ftc_fmu::plant::T as u32], [ftc_fmu::plant::DER_V_VR as u32]);
        assert_eq!(fmi2SetReal(cs, t.as_ptr(), 1, [60_000.0].as_ptr()), Status::Ok);
        let mut rate = [f64::NAN];
        assert_eq!(fmi2GetReal(cs, der_v.as_ptr(), 1, rate.as_mut_ptr()), Status::Ok);
        // c14 (T - T_trim) plus the paper's disturbance w_V(0) = 0.2 cos(0) (scenario = 1).
        let expected = 9.81 / 14515.0 * (60_000.0 - 40_982.5) + 0.2;
        assert!(rate[0] > 0.0 && (rate[0] - expected).abs() < 0.01, "V' = {} vs about {expected}", rate[0]);
        assert_eq!(fmi2ExitInitializationMode(cs), Status::Ok);
        assert_eq!(fmi2EnterEventMode(cs), Status::Error);
        assert_eq!(fmi2SetTime(cs, 0.0), Status::Error);
        assert_eq!(fmi2DoStep(cs, 0.0, 0.001, 1), Status::Ok);
        fmi2FreeInstance(cs);
    }
}

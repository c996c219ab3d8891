//! Failing gracefully for variable-step importers: in Model Exchange a singular or
//! non-finite evaluation in Continuous-Time Mode answers Discard with a logged reason
//! and leaves the instance usable, so that a master that halves its step on Discard
//! gets through; after a Co-Simulation Discard, the last successful time and the
//! outputs read afterwards describe the same instant.

mod common;

use std::cell::RefCell;
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr;

use common::silent_callbacks;
use ftc::cosim::PlantUnit;
use ftc::uav::UavParams;
use ftc_fmu::fmi2::export::*;
use ftc_fmu::fmi2::{Component, EventInfo, Status, CO_SIMULATION, LAST_SUCCESSFUL_TIME, MODEL_EXCHANGE};
use ftc_fmu::fmi3::export::*;
use ftc_fmu::model::instantiation_token;
use ftc_fmu::plant::{SCENARIO, T, V, V0};
use ftc_fmu::{FtcController, Model, Plant};
use nalgebra::Vector3;

fn instantiate2<M: Model>(kind: i32) -> Component {
    let callbacks = silent_callbacks();
    let token = CString::new(instantiation_token::<M>()).unwrap();
    let c = unsafe { fmi2Instantiate(c"unit".as_ptr(), kind, token.as_ptr(), ptr::null(), &callbacks, 0, 0) };
    assert!(!c.is_null());
    c
}

/// Thrust of the open-loop runs: half of trim at 300 m/s, so that V decays to about
/// 210 m/s, where the parasite drag equals it (gamma' = chi' = 0 with n = 1, mu = 0).
const THRUST: f64 = 20_000.0;

/// The plant as ME in continuous time, `scenario` = 0 (no built-in faults), thrust [`THRUST`].
fn open_loop_plant() -> Component {
    let c = instantiate2::<Plant>(MODEL_EXCHANGE);
    let mut info = EventInfo::default();
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2SetInteger(c, [SCENARIO as u32].as_ptr(), 1, [0].as_ptr()), Status::Ok);
        assert_eq!(fmi2SetReal(c, [T as u32].as_ptr(), 1, [THRUST].as_ptr()), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        assert_eq!(fmi2NewDiscreteStates(c, &mut info), Status::Ok);
        assert_eq!(info.next_event_time_defined, 0, "no built-in profiles, no time events");
        assert_eq!(fmi2EnterContinuousTimeMode(c), Status::Ok);
    }
    c
}

/// The core's open-loop plant from 300 m/s at thrust [`THRUST`], RK4 sub-steps of 1 ms.
fn core_plant() -> PlantUnit {
    let mut unit = PlantUnit::new(UavParams::default(), Vector3::new(300.0, 0.0, 0.0), 1e-3, None);
    unit.u = Vector3::new(THRUST, 1.0, 0.0);
    unit
}

/// Sets `x` at `t` and evaluates the derivatives.
fn evaluate(c: Component, t: f64, x: &[f64; 3], dx: &mut [f64; 3]) -> Status {
    unsafe {
        assert_eq!(fmi2SetTime(c, t), Status::Ok);
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), 3), Status::Ok);
        fmi2GetDerivatives(c, dx.as_mut_ptr(), 3)
    }
}

#[test]
fn a_singular_evaluation_in_continuous_time_is_discarded_and_the_instance_stays_usable() {
    let c = open_loop_plant();
    let mut dx = [f64::NAN; 3];
    let y = [V as u32];
    let mut v = [f64::NAN];
    unsafe {
        assert_eq!(evaluate(c, 1.0, &[-50.0, 0.0, 0.0], &mut dx), Status::Discard, "V < 0 is singular");
        assert_eq!(evaluate(c, 1.0, &[0.0, 0.0, 0.0], &mut dx), Status::Discard, "V = 0 is singular");
        assert_eq!(evaluate(c, 1.0, &[250.0, 0.0, 0.0], &mut dx), Status::Ok, "a later valid state evaluates");
        // The core's plant of eq. (26) at the same state and input.
        let expected = core_plant().rates(1.0, &Vector3::new(250.0, 0.0, 0.0)).unwrap();
        assert_eq!(dx, [expected[0], expected[1], expected[2]]);
        assert_eq!(fmi2GetReal(c, y.as_ptr(), 1, v.as_mut_ptr()), Status::Ok);
        assert_eq!(v[0], 250.0);
        // In event mode a singular state cannot be retried with a smaller step: Error.
        assert_eq!(fmi2SetContinuousStates(c, [0.0, 0.0, 0.0].as_ptr(), 3), Status::Ok);
        assert_eq!(fmi2EnterEventMode(c), Status::Ok);
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), 3), Status::Error);
        assert_eq!(
            fmi2NewDiscreteStates(c, &mut EventInfo::default()),
            Status::Error,
            "the instance is in the error state"
        );
        fmi2FreeInstance(c);
    }
}

/// What an explicit Euler master that halves its step on Discard did.
struct Halving {
    v: f64,
    discards: usize,
    steps: usize,
    smallest: f64,
}

/// Explicit Euler over `[0, duration]` from a step of `h0`, halved for good
/// whenever the evaluation at the trial point is discarded.
fn halving_euler(c: Component, h0: f64, duration: f64) -> Halving {
    let (mut t, mut x, mut h) = (0.0, [300.0, 0.0, 0.0], h0);
    let mut dx = [0.0; 3];
    assert_eq!(evaluate(c, t, &x, &mut dx), Status::Ok);
    let mut run = Halving { v: 0.0, discards: 0, steps: 0, smallest: h0 };
    while t < duration {
        let step = h.min(duration - t);
        let trial: [f64; 3] = std::array::from_fn(|i| x[i] + step * dx[i]);
        let mut next = [0.0; 3];
        match evaluate(c, t + step, &trial, &mut next) {
            Status::Ok => {
                (t, x, dx) = (t + step, trial, next);
                run.steps += 1;
                let (mut enter, mut terminate) = (0, 0);
                assert_eq!(unsafe { fmi2CompletedIntegratorStep(c, 1, &mut enter, &mut terminate) }, Status::Ok);
                assert_eq!((enter, terminate), (0, 0));
            }
            Status::Discard => {
                run.discards += 1;
                h *= 0.5;
                run.smallest = run.smallest.min(h);
                assert!(h > 1e-6, "the step collapsed at t = {t}");
            }
            other => panic!("status {other:?} at t = {}", t + step),
        }
    }
    run.v = x[0];
    run
}

#[test]
fn a_master_that_halves_its_step_on_discard_gets_through() {
    // A 24 s Euler step from 300 m/s lands at V < 0 (V' = -14 m/s^2): discarded.
    let c = open_loop_plant();
    let run = halving_euler(c, 24.0, 400.0);
    unsafe { fmi2FreeInstance(c) };
    assert!(run.discards >= 1, "the first trial step is singular");
    assert!(run.smallest <= 12.0, "{}", run.smallest);
    // The core's open-loop plant (RK4, 1 ms) at the same thrust: both settle where T = D.
    let mut unit = core_plant();
    unit.do_step(400.0).unwrap();
    assert!((run.v - unit.x[0]).abs() < 1e-3 * unit.x[0], "V = {} vs the core's {}", run.v, unit.x[0]);
    assert!((unit.x[0] - 210.0).abs() < 5.0, "{}", unit.x[0]);
}

thread_local! {
    static MESSAGES: RefCell<Vec<(i32, String, String)>> = const { RefCell::new(Vec::new()) };
}

unsafe extern "C" fn record(_env: *mut c_void, status: i32, category: *const c_char, message: *const c_char) {
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    MESSAGES.with(|m| m.borrow_mut().push((status, text(category), text(message))));
}

#[test]
fn fmi3_discards_a_non_finite_evaluation_with_a_logged_reason() {
    const DISCARD: i32 = 2;
    let token = CString::new(instantiation_token::<FtcController>()).unwrap();
    let c = unsafe {
        fmi3InstantiateModelExchange(
            c"ctrl".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            ptr::null_mut(),
            Some(record),
        )
    };
    assert!(!c.is_null());
    let (mut x, mut dx, mut u) = ([0.0; 14], [0.0; 14], [0.0; 3]);
    let (mut needed, mut terminate, mut nominals, mut changed, mut defined, mut next) =
        (false, false, false, false, false, 0.0);
    let outputs = ["T", "n", "mu"].map(|n| ftc_fmu::variables::value_reference(FtcController::VARIABLES, n).unwrap());
    let measured =
        ["V", "gamma", "chi"].map(|n| ftc_fmu::variables::value_reference(FtcController::VARIABLES, n).unwrap());
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), 0);
        assert_eq!(fmi3ExitInitializationMode(c), 0);
        assert_eq!(
            fmi3UpdateDiscreteStates(
                c,
                &mut needed,
                &mut terminate,
                &mut nominals,
                &mut changed,
                &mut defined,
                &mut next
            ),
            0
        );
        assert_eq!(fmi3EnterContinuousTimeMode(c), 0);
        assert_eq!(fmi3GetContinuousStates(c, x.as_mut_ptr(), 14), 0);
        // A measured airspeed of zero: the law of eq. (21) inverts dF/du, singular at V = 0.
        assert_eq!(fmi3SetFloat64(c, measured.as_ptr(), 3, [0.0, 0.0, 0.0].as_ptr(), 3), 0);
        assert_eq!(fmi3GetFloat64(c, outputs.as_ptr(), 3, u.as_mut_ptr(), 3), DISCARD);
        let (status, category, message) = MESSAGES.with(|m| m.borrow().last().cloned()).unwrap();
        assert_eq!((status, category.as_str()), (DISCARD, "logStatusDiscard"));
        assert!(
            message.starts_with("fmi3GetFloat64: ")
                && message.ends_with("; the evaluation was discarded, retry with a smaller step"),
            "{message}"
        );
        assert_eq!(
            fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), 14),
            DISCARD,
            "the derivatives need the control"
        );
        // Back at the trim measurement the instance evaluates again.
        assert_eq!(fmi3SetFloat64(c, measured.as_ptr(), 3, [300.0, 0.0, 0.0].as_ptr(), 3), 0);
        assert_eq!(fmi3SetContinuousStates(c, x.as_ptr(), 14), 0);
        assert_eq!(fmi3GetFloat64(c, outputs.as_ptr(), 3, u.as_mut_ptr(), 3), 0);
        assert!((u[0] - 40_982.5).abs() < 1.0 && (u[1] - 1.0).abs() < 1e-6 && u[2].abs() < 1e-9, "trim: {u:?}");
        assert_eq!(fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), 14), 0);
        assert!(dx.iter().all(|v| v.is_finite()));
        fmi3FreeInstance(c);
    }
}

#[test]
fn after_a_co_simulation_discard_the_outputs_are_those_of_the_last_successful_time() {
    // 2 m/s without thrust: the induced drag stops the aircraft within a few sub-steps.
    let start = |c: Component| unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2SetReal(c, [V0 as u32].as_ptr(), 1, [2.0].as_ptr()), Status::Ok);
        assert_eq!(fmi2SetInteger(c, [SCENARIO as u32].as_ptr(), 1, [0].as_ptr()), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        assert_eq!(fmi2SetReal(c, [T as u32].as_ptr(), 1, [0.0].as_ptr()), Status::Ok);
    };
    let c = instantiate2::<Plant>(CO_SIMULATION);
    start(c);
    let mut v = [f64::NAN];
    let mut last = f64::NAN;
    unsafe {
        // The outputs were read at the start of the step.
        assert_eq!(fmi2GetReal(c, [V as u32].as_ptr(), 1, v.as_mut_ptr()), Status::Ok);
        assert_eq!(v[0], 2.0);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), Status::Discard);
        assert_eq!(fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, &mut last), Status::Ok);
        assert_eq!(fmi2GetReal(c, [V as u32].as_ptr(), 1, v.as_mut_ptr()), Status::Ok);
    }
    assert!(last > 0.0 && last < 0.1, "some sub-steps succeeded: {last}");
    // A second instance stepped to exactly the last successful time reads the same V.
    let reference = instantiate2::<Plant>(CO_SIMULATION);
    start(reference);
    let mut expected = [f64::NAN];
    unsafe {
        assert_eq!(fmi2DoStep(reference, 0.0, last, 1), Status::Ok);
        assert_eq!(fmi2GetReal(reference, [V as u32].as_ptr(), 1, expected.as_mut_ptr()), Status::Ok);
        fmi2FreeInstance(reference);
        fmi2FreeInstance(c);
    }
    assert!(v[0] > 0.0 && v[0] < 2.0, "{}", v[0]);
    // The same instant (to round-off in the sum of the sub-steps), not the value read before the step.
    assert!((v[0] - expected[0]).abs() < 1e-9, "V = {} vs {} at the last successful time {last} s", v[0], expected[0]);
}

//! The memory-check driver: opens the shared library of each FMU archive with
//! `dlopen` (as any importer does) and drives its C API through the paper's closed
//! loop for 60 s, as Co-Simulation (Gauss-Seidel, 10 ms, `m_max` = 0.3) and as
//! Model Exchange (RK4 at 10 ms), then through misuse sequences: illegal calls,
//! bad arguments, NULL pointers, FMU states got, serialized, restored and freed,
//! resets, a discarded step. tests/fmu/test_memcheck.py runs it under valgrind.
//!
//! `cargo run --release -p ftc-fmu-runtime --example memcheck -- target/fmu`
//! `valgrind --leak-check=full target/release/examples/memcheck target/fmu`

use std::ffi::{c_char, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::ptr;

use ftc_fmu::fmi2::export as e2;
use ftc_fmu::fmi2::{CallbackFunctions, CallbackLogger, EventInfo, Status, CO_SIMULATION, MODEL_EXCHANGE};
use ftc_fmu::fmi3::export as e3;
use ftc_fmu::variables::value_reference;
use ftc_fmu::{FtcController, Model, Plant};
use libloading::Library;

/// A symbol of `lib` with the type of this crate's own export of the same name.
unsafe fn sym<F: Copy>(lib: &Library, name: &str, _like: F) -> F {
    *unsafe { lib.get::<F>(name.as_bytes()) }.unwrap_or_else(|e| panic!("{name}: {e}"))
}

macro_rules! f {
    ($lib:expr, $module:ident :: $name:ident ($($arg:tt),*)) => {
        {
            // A coercion (not a cast) so that the parameter types come from the export.
            let like: unsafe extern "C" fn($($arg),*) -> _ = $module::$name;
            unsafe { sym($lib, stringify!($name), like) }
        }
    };
}

/// Extracts `binaries/<platform>/<id>.so` of an archive into `dir` and opens it.
fn open(archive: &Path, dir: &Path) -> Library {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(archive).unwrap()).unwrap();
    let name = (0..zip.len())
        .map(|i| zip.by_index(i).unwrap().name().unwrap().to_string())
        .find(|n| n.ends_with(".so"))
        .expect("a binary");
    let target = dir.join(name.replace('/', "_"));
    std::io::copy(&mut zip.by_name(&name).unwrap(), &mut std::fs::File::create(&target).unwrap()).unwrap();
    unsafe { Library::new(&target) }.unwrap()
}

static mut MESSAGES: usize = 0;

unsafe extern "C" fn count2(
    _env: *mut c_void,
    _name: *const c_char,
    _status: Status,
    _category: *const c_char,
    _format: *const c_char,
    _message: *const c_char,
) {
    unsafe { MESSAGES += 1 };
}

unsafe extern "C" fn count3(_env: *mut c_void, _status: i32, category: *const c_char, message: *const c_char) {
    assert!(!unsafe { CStr::from_ptr(category) }.to_bytes().is_empty() && !message.is_null());
    unsafe { MESSAGES += 1 };
}

fn callbacks2() -> CallbackFunctions {
    // SAFETY: on the 64-bit Linux ABIs a call through the variadic type with these six
    // pointer-sized arguments reaches `count2` as declared.
    let logger: CallbackLogger = unsafe { std::mem::transmute(count2 as unsafe extern "C" fn(_, _, _, _, _, _)) };
    CallbackFunctions {
        logger: Some(logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: ptr::null_mut(),
    }
}

fn vr<M: Model>(names: [&str; 3]) -> [u32; 3] {
    names.map(|n| value_reference(M::VARIABLES, n).unwrap())
}

const X: [&str; 3] = ["V", "gamma", "chi"];
const U: [&str; 3] = ["T", "n", "mu"];
const H: f64 = 0.01;
const STEPS: usize = 6000;

/// The FMI functions of one library, each typed as this crate's own export.
#[allow(non_camel_case_types)]
struct Api2<
    instantiate,
    free,
    setup,
    enter,
    exit,
    get,
    set,
    set_int,
    do_step,
    terminate,
    reset,
    get_state,
    set_state,
    free_state,
    size_of,
    serialize,
    deserialize,
    set_time,
    set_x,
    get_x,
    get_dx,
    completed,
    event_mode,
    new_states,
    continuous,
    logging,
    directional,
> {
    instantiate: instantiate,
    free: free,
    setup: setup,
    enter: enter,
    exit: exit,
    get: get,
    set: set,
    set_int: set_int,
    do_step: do_step,
    terminate: terminate,
    reset: reset,
    get_state: get_state,
    set_state: set_state,
    free_state: free_state,
    size_of: size_of,
    serialize: serialize,
    deserialize: deserialize,
    set_time: set_time,
    set_x: set_x,
    get_x: get_x,
    get_dx: get_dx,
    completed: completed,
    event_mode: event_mode,
    new_states: new_states,
    continuous: continuous,
    logging: logging,
    directional: directional,
}

macro_rules! api2 {
    ($lib:expr) => {
        Api2 {
            instantiate: f!($lib, e2::fmi2Instantiate(_, _, _, _, _, _, _)),
            free: f!($lib, e2::fmi2FreeInstance(_)),
            setup: f!($lib, e2::fmi2SetupExperiment(_, _, _, _, _, _)),
            enter: f!($lib, e2::fmi2EnterInitializationMode(_)),
            exit: f!($lib, e2::fmi2ExitInitializationMode(_)),
            get: f!($lib, e2::fmi2GetReal(_, _, _, _)),
            set: f!($lib, e2::fmi2SetReal(_, _, _, _)),
            set_int: f!($lib, e2::fmi2SetInteger(_, _, _, _)),
            do_step: f!($lib, e2::fmi2DoStep(_, _, _, _)),
            terminate: f!($lib, e2::fmi2Terminate(_)),
            reset: f!($lib, e2::fmi2Reset(_)),
            get_state: f!($lib, e2::fmi2GetFMUstate(_, _)),
            set_state: f!($lib, e2::fmi2SetFMUstate(_, _)),
            free_state: f!($lib, e2::fmi2FreeFMUstate(_, _)),
            size_of: f!($lib, e2::fmi2SerializedFMUstateSize(_, _, _)),
            serialize: f!($lib, e2::fmi2SerializeFMUstate(_, _, _, _)),
            deserialize: f!($lib, e2::fmi2DeSerializeFMUstate(_, _, _, _)),
            set_time: f!($lib, e2::fmi2SetTime(_, _)),
            set_x: f!($lib, e2::fmi2SetContinuousStates(_, _, _)),
            get_x: f!($lib, e2::fmi2GetContinuousStates(_, _, _)),
            get_dx: f!($lib, e2::fmi2GetDerivatives(_, _, _)),
            completed: f!($lib, e2::fmi2CompletedIntegratorStep(_, _, _, _)),
            event_mode: f!($lib, e2::fmi2EnterEventMode(_)),
            new_states: f!($lib, e2::fmi2NewDiscreteStates(_, _)),
            continuous: f!($lib, e2::fmi2EnterContinuousTimeMode(_)),
            logging: f!($lib, e2::fmi2SetDebugLogging(_, _, _, _)),
            directional: f!($lib, e2::fmi2GetDirectionalDerivative(_, _, _, _, _, _, _)),
        }
    };
}

/// The FMI 2.0 archives: CS and ME closed loops and misuse.
fn fmi2(plant_lib: &Library, ctrl_lib: &Library) {
    let cb = callbacks2();
    let (tp, tc) = (
        CString::new(ftc_fmu::model::instantiation_token::<Plant>()).unwrap(),
        CString::new(ftc_fmu::model::instantiation_token::<FtcController>()).unwrap(),
    );
    let ok = |s: Status| assert_eq!(s, Status::Ok);
    let (px, pu, cx, cu) = (vr::<Plant>(X), vr::<Plant>(U), vr::<FtcController>(X), vr::<FtcController>(U));
    let m_max = [value_reference(FtcController::VARIABLES, "m_max").unwrap()];
    let pa = api2!(plant_lib);
    let ca = api2!(ctrl_lib);
    unsafe {
        // Co-Simulation, Gauss-Seidel.
        let p: *mut c_void = (pa.instantiate)(c"plant".as_ptr(), CO_SIMULATION, tp.as_ptr(), ptr::null(), &cb, 0, 0);
        let c: *mut c_void =
            (ca.instantiate)(c"controller".as_ptr(), CO_SIMULATION, tc.as_ptr(), ptr::null(), &cb, 0, 0);
        ok((ca.set)(c, m_max.as_ptr(), 1, [0.3].as_ptr()));
        for (u, a) in [(p, &pa), (c, &ca)] {
            ok((a.setup)(u, 0, 0.0, 0.0, 0, 0.0));
            ok((a.enter)(u));
            ok((a.exit)(u));
        }
        let (mut x, mut u) = ([0.0; 3], [0.0; 3]);
        for k in 0..STEPS {
            let t = k as f64 * H;
            ok((pa.get)(p, px.as_ptr(), 3, x.as_mut_ptr()));
            ok((ca.set)(c, cx.as_ptr(), 3, x.as_ptr()));
            ok((ca.get)(c, cu.as_ptr(), 3, u.as_mut_ptr()));
            ok((pa.set)(p, pu.as_ptr(), 3, u.as_ptr()));
            ok((ca.do_step)(c, t, H, 1));
            ok((pa.do_step)(p, t, H, 1));
        }
        println!("FMI 2.0 CS: 60 s, V = {:.3} m/s", x[0]);
        // FMU states: get, reuse, serialize, deserialize, restore, free.
        let mut state = ptr::null_mut();
        ok((ca.get_state)(c, &mut state));
        ok((ca.get_state)(c, &mut state));
        let mut size = 0;
        ok((ca.size_of)(c, state, &mut size));
        let mut bytes = vec![0 as c_char; size];
        ok((ca.serialize)(c, state, bytes.as_mut_ptr(), size));
        let mut copy = ptr::null_mut();
        ok((ca.deserialize)(c, bytes.as_ptr(), size, &mut copy));
        assert_eq!((ca.deserialize)(c, bytes.as_ptr(), size - 1, &mut copy), Status::Error);
        assert_eq!((pa.deserialize)(p, bytes.as_ptr(), size, &mut copy), Status::Error, "another model's state");
        ok((ca.set_state)(c, copy));
        ok((ca.free_state)(c, &mut state));
        ok((ca.free_state)(c, &mut copy));
        // Misuse: illegal calls, bad arguments, NULL pointers.
        assert_eq!((pa.enter)(p), Status::Error);
        assert_eq!((pa.get)(p, ptr::null(), 3, x.as_mut_ptr()), Status::Error);
        assert_eq!((pa.set)(p, [9999u32].as_ptr(), 1, [1.0].as_ptr()), Status::Error);
        assert_eq!((pa.set)(p, pu.as_ptr(), 1, [f64::NAN].as_ptr()), Status::Discard);
        assert_eq!(
            (pa.set_int)(p, [value_reference(Plant::VARIABLES, "scenario").unwrap()].as_ptr(), 1, [0].as_ptr()),
            Status::Error
        );
        assert_eq!((pa.logging)(p, 1, 1, [c"nope".as_ptr()].as_ptr()), Status::Error);
        ok((pa.logging)(p, 1, 0, ptr::null()));
        assert_eq!((pa.set_time)(p, 1.0), Status::Error, "ME function on a CS instance");
        ok((pa.terminate)(p));
        assert_eq!((pa.do_step)(p, 60.0, H, 1), Status::Error);
        ok((pa.reset)(p));
        ok((pa.setup)(p, 0, 0.0, 0.0, 0, 0.0));
        ok((pa.enter)(p));
        ok((pa.set)(p, [value_reference(Plant::VARIABLES, "V0").unwrap()].as_ptr(), 1, [1.0].as_ptr()));
        ok((pa.exit)(p));
        ok((pa.set)(p, pu.as_ptr(), 1, [0.0].as_ptr()));
        assert_eq!((pa.do_step)(p, 0.0, 0.01, 1), Status::Discard, "the aircraft stops");
        ok((pa.get)(p, px.as_ptr(), 3, x.as_mut_ptr()));
        (pa.free)(p);
        (ca.free)(c);
        let refused: *mut c_void =
            (pa.instantiate)(c"bad".as_ptr(), CO_SIMULATION, c"{nope}".as_ptr(), ptr::null(), &cb, 0, 0);
        assert!(refused.is_null());
        (pa.free)(ptr::null_mut());

        // Model Exchange, RK4.
        let p: *mut c_void = (pa.instantiate)(c"plant".as_ptr(), MODEL_EXCHANGE, tp.as_ptr(), ptr::null(), &cb, 0, 0);
        let c: *mut c_void =
            (ca.instantiate)(c"controller".as_ptr(), MODEL_EXCHANGE, tc.as_ptr(), ptr::null(), &cb, 0, 0);
        let mut info = EventInfo::default();
        for (u, a) in [(p, &pa), (c, &ca)] {
            ok((a.setup)(u, 0, 0.0, 0.0, 0, 0.0));
            ok((a.enter)(u));
            ok((a.exit)(u));
            ok((a.new_states)(u, &mut info));
            ok((a.continuous)(u));
        }
        let mut y = [0.0; 17];
        ok((pa.get_x)(p, y.as_mut_ptr(), 3));
        ok((ca.get_x)(c, y[3..].as_mut_ptr(), 14));
        let mut rhs = |t: f64, y: &[f64; 17]| {
            let mut dy = [0.0; 17];
            let (mut x, mut u) = ([0.0; 3], [0.0; 3]);
            ok((pa.set_time)(p, t));
            ok((ca.set_time)(c, t));
            ok((pa.set_x)(p, y.as_ptr(), 3));
            ok((ca.set_x)(c, y[3..].as_ptr(), 14));
            ok((pa.get)(p, px.as_ptr(), 3, x.as_mut_ptr()));
            ok((ca.set)(c, cx.as_ptr(), 3, x.as_ptr()));
            ok((ca.get)(c, cu.as_ptr(), 3, u.as_mut_ptr()));
            ok((pa.set)(p, pu.as_ptr(), 3, u.as_ptr()));
            ok((pa.get_dx)(p, dy.as_mut_ptr(), 3));
            ok((ca.get_dx)(c, dy[3..].as_mut_ptr(), 14));
            dy
        };
        y = rk4(&mut rhs, y, |t, y| {
            for (u, a) in [(p, &pa), (c, &ca)] {
                let (mut enter_event, mut stop) = (0, 0);
                ok((a.set_time)(u, t));
                ok((a.completed)(u, 1, &mut enter_event, &mut stop));
                if enter_event != 0 || t.fract().abs() < 1e-9 {
                    ok((a.event_mode)(u));
                    ok((a.new_states)(u, &mut info));
                    ok((a.continuous)(u));
                }
            }
            let _ = y;
        });
        println!("FMI 2.0 ME: 60 s, V = {:.3} m/s", y[0]);
        // Directional derivatives: du/dx of the law, the plant's Jacobian column of T, misuse.
        let mut dudx = [0.0; 3];
        ok((ca.directional)(c, cu.as_ptr(), 3, cx.as_ptr(), 1, [1.0].as_ptr(), dudx.as_mut_ptr()));
        let dx = [value_reference(Plant::VARIABLES, "der(V)").unwrap()];
        ok((pa.directional)(p, dx.as_ptr(), 1, pu.as_ptr(), 3, [1.0, 0.0, 0.0].as_ptr(), dudx.as_mut_ptr()));
        assert_eq!(
            (pa.directional)(p, dx.as_ptr(), 1, ptr::null(), 3, [1.0; 3].as_ptr(), dudx.as_mut_ptr()),
            Status::Error
        );
        assert_eq!(
            (pa.directional)(p, [9999u32].as_ptr(), 1, pu.as_ptr(), 1, [1.0].as_ptr(), dudx.as_mut_ptr()),
            Status::Error
        );
        assert_eq!((pa.do_step)(p, 60.0, H, 1), Status::Error, "no doStep in Model Exchange");
        (pa.free)(p);
        (ca.free)(c);
    }
}

/// Classic RK4 over 60 s at `H`; `after(t, y)` handles events after each step.
fn rk4(
    rhs: &mut impl FnMut(f64, &[f64; 17]) -> [f64; 17],
    mut y: [f64; 17],
    mut after: impl FnMut(f64, &[f64; 17]),
) -> [f64; 17] {
    let axpy = |y: &[f64; 17], k: &[f64; 17], a: f64| -> [f64; 17] { std::array::from_fn(|i| y[i] + k[i] * a) };
    for k in 0..STEPS {
        let t = k as f64 * H;
        let k1 = rhs(t, &y);
        let k2 = rhs(t + 0.5 * H, &axpy(&y, &k1, 0.5 * H));
        let k3 = rhs(t + 0.5 * H, &axpy(&y, &k2, 0.5 * H));
        let k4 = rhs(t + H, &axpy(&y, &k3, H));
        let slope: [f64; 17] = std::array::from_fn(|i| k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]);
        y = axpy(&y, &slope, H / 6.0);
        after((k + 1) as f64 * H, &y);
    }
    y
}

/// The FMI functions of one library, each typed as this crate's own export.
#[allow(non_camel_case_types)]
struct Api3<
    cs,
    me,
    scheduled,
    free,
    enter,
    exit,
    get,
    set,
    set_int,
    get_string,
    do_step,
    terminate,
    reset,
    get_state,
    set_state,
    free_state,
    size_of,
    serialize,
    deserialize,
    set_time,
    set_x,
    get_x,
    get_dx,
    completed,
    event_mode,
    update,
    continuous,
    logging,
    directional,
> {
    cs: cs,
    me: me,
    scheduled: scheduled,
    free: free,
    enter: enter,
    exit: exit,
    get: get,
    set: set,
    set_int: set_int,
    get_string: get_string,
    do_step: do_step,
    terminate: terminate,
    reset: reset,
    get_state: get_state,
    set_state: set_state,
    free_state: free_state,
    size_of: size_of,
    serialize: serialize,
    deserialize: deserialize,
    set_time: set_time,
    set_x: set_x,
    get_x: get_x,
    get_dx: get_dx,
    completed: completed,
    event_mode: event_mode,
    update: update,
    continuous: continuous,
    logging: logging,
    directional: directional,
}

macro_rules! api3 {
    ($lib:expr) => {
        Api3 {
            cs: f!($lib, e3::fmi3InstantiateCoSimulation(_, _, _, _, _, _, _, _, _, _, _, _)),
            me: f!($lib, e3::fmi3InstantiateModelExchange(_, _, _, _, _, _, _)),
            scheduled: f!($lib, e3::fmi3InstantiateScheduledExecution(_, _, _, _, _, _, _, _, _, _)),
            free: f!($lib, e3::fmi3FreeInstance(_)),
            enter: f!($lib, e3::fmi3EnterInitializationMode(_, _, _, _, _, _)),
            exit: f!($lib, e3::fmi3ExitInitializationMode(_)),
            get: f!($lib, e3::fmi3GetFloat64(_, _, _, _, _)),
            set: f!($lib, e3::fmi3SetFloat64(_, _, _, _, _)),
            set_int: f!($lib, e3::fmi3SetInt32(_, _, _, _, _)),
            get_string: f!($lib, e3::fmi3GetString(_, _, _, _, _)),
            do_step: f!($lib, e3::fmi3DoStep(_, _, _, _, _, _, _, _)),
            terminate: f!($lib, e3::fmi3Terminate(_)),
            reset: f!($lib, e3::fmi3Reset(_)),
            get_state: f!($lib, e3::fmi3GetFMUState(_, _)),
            set_state: f!($lib, e3::fmi3SetFMUState(_, _)),
            free_state: f!($lib, e3::fmi3FreeFMUState(_, _)),
            size_of: f!($lib, e3::fmi3SerializedFMUStateSize(_, _, _)),
            serialize: f!($lib, e3::fmi3SerializeFMUState(_, _, _, _)),
            deserialize: f!($lib, e3::fmi3DeserializeFMUState(_, _, _, _)),
            set_time: f!($lib, e3::fmi3SetTime(_, _)),
            set_x: f!($lib, e3::fmi3SetContinuousStates(_, _, _)),
            get_x: f!($lib, e3::fmi3GetContinuousStates(_, _, _)),
            get_dx: f!($lib, e3::fmi3GetContinuousStateDerivatives(_, _, _)),
            completed: f!($lib, e3::fmi3CompletedIntegratorStep(_, _, _, _)),
            event_mode: f!($lib, e3::fmi3EnterEventMode(_)),
            update: f!($lib, e3::fmi3UpdateDiscreteStates(_, _, _, _, _, _, _)),
            continuous: f!($lib, e3::fmi3EnterContinuousTimeMode(_)),
            logging: f!($lib, e3::fmi3SetDebugLogging(_, _, _, _)),
            directional: f!($lib, e3::fmi3GetDirectionalDerivative(_, _, _, _, _, _, _, _, _)),
        }
    };
}

/// The FMI 3.0 archives: CS and ME closed loops and misuse.
fn fmi3(plant_lib: &Library, ctrl_lib: &Library) {
    let (tp, tc) = (
        CString::new(ftc_fmu::model::instantiation_token::<Plant>()).unwrap(),
        CString::new(ftc_fmu::model::instantiation_token::<FtcController>()).unwrap(),
    );
    let ok = |s: i32| assert_eq!(s, 0);
    let (px, pu, cx, cu) = (vr::<Plant>(X), vr::<Plant>(U), vr::<FtcController>(X), vr::<FtcController>(U));
    let m_max = [value_reference(FtcController::VARIABLES, "m_max").unwrap()];
    let log = Some(count3 as ftc_fmu::fmi3::LogMessageCallback);
    let pa = api3!(plant_lib);
    let ca = api3!(ctrl_lib);
    unsafe {
        let p: *mut c_void = (pa.cs)(
            c"plant".as_ptr(),
            tp.as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            ptr::null_mut(),
            log,
            ptr::null(),
        );
        let c: *mut c_void = (ca.cs)(
            c"controller".as_ptr(),
            tc.as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            ptr::null_mut(),
            log,
            ptr::null(),
        );
        ok((ca.set)(c, m_max.as_ptr(), 1, [0.3].as_ptr(), 1));
        for (u, a) in [(p, &pa), (c, &ca)] {
            ok((a.enter)(u, false, 0.0, 0.0, false, 0.0));
            ok((a.exit)(u));
        }
        let (mut x, mut u) = ([0.0; 3], [0.0; 3]);
        let (mut event, mut stop, mut early, mut last) = (false, false, false, 0.0);
        for k in 0..STEPS {
            let t = k as f64 * H;
            ok((pa.get)(p, px.as_ptr(), 3, x.as_mut_ptr(), 3));
            ok((ca.set)(c, cx.as_ptr(), 3, x.as_ptr(), 3));
            ok((ca.get)(c, cu.as_ptr(), 3, u.as_mut_ptr(), 3));
            ok((pa.set)(p, pu.as_ptr(), 3, u.as_ptr(), 3));
            ok((ca.do_step)(c, t, H, true, &mut event, &mut stop, &mut early, &mut last));
            ok((pa.do_step)(p, t, H, true, &mut event, &mut stop, &mut early, &mut last));
        }
        println!("FMI 3.0 CS: 60 s, V = {:.3} m/s", x[0]);
        let mut state = ptr::null_mut();
        ok((ca.get_state)(c, &mut state));
        ok((ca.get_state)(c, &mut state));
        let mut size = 0;
        ok((ca.size_of)(c, state, &mut size));
        let mut bytes = vec![0u8; size];
        ok((ca.serialize)(c, state, bytes.as_mut_ptr(), size));
        let mut copy = ptr::null_mut();
        ok((ca.deserialize)(c, bytes.as_ptr(), size, &mut copy));
        assert_eq!((pa.deserialize)(p, bytes.as_ptr(), size, &mut copy), 3, "another model's state");
        ok((ca.set_state)(c, copy));
        ok((ca.free_state)(c, &mut state));
        ok((ca.free_state)(c, &mut copy));
        assert_eq!((pa.get)(p, px.as_ptr(), 3, x.as_mut_ptr(), 2), 3, "nValues");
        assert_eq!((pa.get)(p, ptr::null(), 3, x.as_mut_ptr(), 3), 3);
        assert_eq!((pa.set)(p, pu.as_ptr(), 1, [f64::NAN].as_ptr(), 1), 2);
        assert_eq!(
            (pa.set_int)(p, [value_reference(Plant::VARIABLES, "scenario").unwrap()].as_ptr(), 1, [0].as_ptr(), 1),
            3
        );
        let mut s: *const c_char = ptr::null();
        assert_eq!((pa.get_string)(p, [0u32].as_ptr(), 1, &mut s, 1), 3);
        assert_eq!((pa.logging)(p, true, 1, [c"nope".as_ptr()].as_ptr()), 3);
        assert_eq!((pa.set_time)(p, 1.0), 3, "ME function on a CS instance");
        assert_eq!((pa.event_mode)(p), 3);
        ok((pa.terminate)(p));
        assert_eq!((pa.do_step)(p, 60.0, H, true, &mut event, &mut stop, &mut early, &mut last), 3);
        ok((pa.reset)(p));
        ok((pa.enter)(p, false, 0.0, 0.0, false, 0.0));
        ok((pa.set)(p, [value_reference(Plant::VARIABLES, "V0").unwrap()].as_ptr(), 1, [1.0].as_ptr(), 1));
        ok((pa.exit)(p));
        ok((pa.set)(p, pu.as_ptr(), 1, [0.0].as_ptr(), 1));
        assert_eq!(
            (pa.do_step)(p, 0.0, 0.01, true, &mut event, &mut stop, &mut early, &mut last),
            2,
            "the aircraft stops"
        );
        assert!(stop);
        ok((pa.get)(p, px.as_ptr(), 3, x.as_mut_ptr(), 3));
        (pa.free)(p);
        (ca.free)(c);
        let refused: *mut c_void = (pa.cs)(
            c"bad".as_ptr(),
            c"{nope}".as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            ptr::null_mut(),
            log,
            ptr::null(),
        );
        assert!(refused.is_null());
        let refused: *mut c_void = (pa.scheduled)(
            c"s".as_ptr(),
            tp.as_ptr(),
            ptr::null(),
            false,
            false,
            ptr::null_mut(),
            log,
            ptr::null(),
            ptr::null(),
            ptr::null(),
        );
        assert!(refused.is_null());
        (pa.free)(ptr::null_mut());

        let p: *mut c_void = (pa.me)(c"plant".as_ptr(), tp.as_ptr(), ptr::null(), false, false, ptr::null_mut(), log);
        let c: *mut c_void =
            (ca.me)(c"controller".as_ptr(), tc.as_ptr(), ptr::null(), false, false, ptr::null_mut(), log);
        let (mut needed, mut stop, mut nominals, mut changed, mut defined, mut next) =
            (false, false, false, false, false, 0.0);
        for (u, a) in [(p, &pa), (c, &ca)] {
            ok((a.enter)(u, false, 0.0, 0.0, false, 0.0));
            ok((a.exit)(u));
            ok((a.update)(u, &mut needed, &mut stop, &mut nominals, &mut changed, &mut defined, &mut next));
            ok((a.continuous)(u));
        }
        let mut y = [0.0; 17];
        ok((pa.get_x)(p, y.as_mut_ptr(), 3));
        ok((ca.get_x)(c, y[3..].as_mut_ptr(), 14));
        let mut rhs = |t: f64, y: &[f64; 17]| {
            let mut dy = [0.0; 17];
            let (mut x, mut u) = ([0.0; 3], [0.0; 3]);
            ok((pa.set_time)(p, t));
            ok((ca.set_time)(c, t));
            ok((pa.set_x)(p, y.as_ptr(), 3));
            ok((ca.set_x)(c, y[3..].as_ptr(), 14));
            ok((pa.get)(p, px.as_ptr(), 3, x.as_mut_ptr(), 3));
            ok((ca.set)(c, cx.as_ptr(), 3, x.as_ptr(), 3));
            ok((ca.get)(c, cu.as_ptr(), 3, u.as_mut_ptr(), 3));
            ok((pa.set)(p, pu.as_ptr(), 3, u.as_ptr(), 3));
            ok((pa.get_dx)(p, dy.as_mut_ptr(), 3));
            ok((ca.get_dx)(c, dy[3..].as_mut_ptr(), 14));
            dy
        };
        y = rk4(&mut rhs, y, |t, _| {
            for (u, a) in [(p, &pa), (c, &ca)] {
                let (mut enter_event, mut stop) = (false, false);
                ok((a.set_time)(u, t));
                ok((a.completed)(u, true, &mut enter_event, &mut stop));
                if enter_event || t.fract().abs() < 1e-9 {
                    ok((a.event_mode)(u));
                    ok((a.update)(
                        u,
                        ptr::null_mut(),
                        ptr::null_mut(),
                        ptr::null_mut(),
                        &mut changed,
                        &mut defined,
                        &mut next,
                    ));
                    ok((a.continuous)(u));
                }
            }
        });
        println!("FMI 3.0 ME: 60 s, V = {:.3} m/s", y[0]);
        // Directional derivatives: du/dx of the law, misuse of the lengths and pointers.
        let mut dudx = [0.0; 3];
        ok((ca.directional)(c, cu.as_ptr(), 3, cx.as_ptr(), 1, [1.0].as_ptr(), 1, dudx.as_mut_ptr(), 3));
        assert_eq!((ca.directional)(c, cu.as_ptr(), 3, cx.as_ptr(), 1, [1.0].as_ptr(), 2, dudx.as_mut_ptr(), 3), 3);
        assert_eq!((ca.directional)(c, cu.as_ptr(), 3, cx.as_ptr(), 1, [1.0].as_ptr(), 1, ptr::null_mut(), 3), 3);
        (pa.free)(p);
        (ca.free)(c);
    }
}

fn run(dir: &Path) {
    let scratch = std::env::temp_dir().join(format!("ftc-memcheck-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    for (version, folder) in [(2, ""), (3, "fmi3")] {
        let libs: Vec<Library> = ["UavPlant", "FtcController"]
            .iter()
            .map(|name| {
                let sub = scratch.join(format!("{version}-{name}"));
                std::fs::create_dir_all(&sub).unwrap();
                open(&dir.join(folder).join(format!("{name}.fmu")), &sub)
            })
            .collect();
        if version == 2 {
            fmi2(&libs[0], &libs[1]);
        } else {
            fmi3(&libs[0], &libs[1]);
        }
    }
    std::fs::remove_dir_all(&scratch).unwrap();
    println!("{} messages logged", unsafe { MESSAGES });
}

fn main() -> ExitCode {
    let Some(dir) = std::env::args().nth(1).map(PathBuf::from) else {
        eprintln!("usage: memcheck FMU_DIR (target/fmu: its *.fmu and fmi3/*.fmu)");
        return ExitCode::FAILURE;
    };
    run(&dir);
    ExitCode::SUCCESS
}

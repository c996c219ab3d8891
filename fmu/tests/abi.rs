//! The exported C API called directly, as an importer would: null pointers,
//! zero-length arrays, unknown value references, the life cycle, FMU states, and
//! the numbers against the core library's units.

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr;

use ftc::cosim::{ControllerUnit, PlantProfiles, PlantUnit};
use ftc::gains::Gains;
use ftc::preset::{paper_disturbance, paper_faults, paper_reference};
use ftc::uav::UavParams;
use ftc::ControllerKind;
use ftc_fmu::fmi2::export::*;
use ftc_fmu::fmi2::{
    CallbackFunctions, CallbackLogger, Component, FmuState, Status, CO_SIMULATION, LAST_SUCCESSFUL_TIME, TERMINATED,
};
use ftc_fmu::model::instantiation_token as guid;
use ftc_fmu::variables::value_reference;
use ftc_fmu::{FtcController, Model, Plant};
use nalgebra::Vector3;

/// One logged message: instance name, status, category, format, message.
type Message = (String, Status, String, String, String);

/// Takes the `"%s"` format's single argument; the library never passes more.
unsafe extern "C" fn record(
    env: *mut c_void,
    name: *const c_char,
    status: Status,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let log = unsafe { &mut *env.cast::<Vec<Message>>() };
    log.push((text(name), status, text(category), text(format), text(message)));
}

/// An importer's side of one instance: its callbacks and what the logger received.
struct Importer {
    /// Boxed: the logger's environment pointer points at it and must not move.
    #[allow(clippy::box_collection)]
    log: Box<Vec<Message>>,
    callbacks: Box<CallbackFunctions>,
}

impl Importer {
    fn new() -> Self {
        let mut log = Box::new(Vec::new());
        // SAFETY: on the 64-bit Linux ABIs a call through the variadic type with these
        // six pointer-sized arguments reaches `record` exactly as declared.
        let logger: CallbackLogger = unsafe { std::mem::transmute(record as unsafe extern "C" fn(_, _, _, _, _, _)) };
        let environment: *mut Vec<Message> = &mut *log;
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: environment.cast(),
        });
        Importer { log, callbacks }
    }

    fn instantiate<M: Model>(&self, name: &str) -> Component {
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid::<M>()).unwrap();
        unsafe { fmi2Instantiate(name.as_ptr(), CO_SIMULATION, guid.as_ptr(), ptr::null(), &*self.callbacks, 0, 0) }
    }

    /// An instance through fmi2ExitInitializationMode with the start values.
    fn initialized<M: Model>(&self, name: &str) -> Component {
        let c = self.instantiate::<M>(name);
        initialize(c);
        c
    }

    fn last(&self) -> &Message {
        self.log.last().expect("a message was logged")
    }
}

fn vr<M: Model>(name: &str) -> u32 {
    value_reference(M::VARIABLES, name).unwrap_or_else(|| panic!("{name}"))
}

fn set<M: Model>(c: Component, values: &[(&str, f64)]) -> Status {
    let vrs: Vec<u32> = values.iter().map(|(n, _)| vr::<M>(n)).collect();
    let v: Vec<f64> = values.iter().map(|(_, v)| *v).collect();
    unsafe { fmi2SetReal(c, vrs.as_ptr(), vrs.len(), v.as_ptr()) }
}

fn get<M: Model>(c: Component, names: &[&str]) -> Vec<f64> {
    let vrs: Vec<u32> = names.iter().map(|n| vr::<M>(n)).collect();
    let mut out = vec![f64::NAN; names.len()];
    assert_eq!(unsafe { fmi2GetReal(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }, Status::Ok);
    out
}

fn initialize(c: Component) {
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
    }
}

#[test]
fn platform_and_version() {
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) }, c"default");
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetVersion()) }, c"2.0");
}

#[test]
fn null_component_is_an_error_everywhere() {
    let null: Component = ptr::null_mut();
    let vr = [0u32];
    let mut real = [0.0];
    let mut int = [0];
    let mut state: FmuState = ptr::null_mut();
    let mut size = 0usize;
    let mut status = Status::Ok;
    unsafe {
        fmi2FreeInstance(null);
        for s in [
            fmi2SetDebugLogging(null, 1, 0, ptr::null()),
            fmi2SetupExperiment(null, 0, 0.0, 0.0, 0, 0.0),
            fmi2EnterInitializationMode(null),
            fmi2ExitInitializationMode(null),
            fmi2Terminate(null),
            fmi2Reset(null),
            fmi2GetReal(null, vr.as_ptr(), 1, real.as_mut_ptr()),
            fmi2GetInteger(null, vr.as_ptr(), 1, int.as_mut_ptr()),
            fmi2GetBoolean(null, vr.as_ptr(), 1, int.as_mut_ptr()),
            fmi2GetString(null, vr.as_ptr(), 0, ptr::null_mut()),
            fmi2SetReal(null, vr.as_ptr(), 1, real.as_ptr()),
            fmi2SetInteger(null, vr.as_ptr(), 1, int.as_ptr()),
            fmi2SetBoolean(null, vr.as_ptr(), 1, int.as_ptr()),
            fmi2SetString(null, vr.as_ptr(), 0, ptr::null()),
            fmi2GetFMUstate(null, &mut state),
            fmi2SetFMUstate(null, state),
            fmi2FreeFMUstate(null, &mut state),
            fmi2SerializedFMUstateSize(null, state, &mut size),
            fmi2SerializeFMUstate(null, state, ptr::null_mut(), 0),
            fmi2DeSerializeFMUstate(null, ptr::null(), 0, &mut state),
            fmi2GetDirectionalDerivative(null, ptr::null(), 0, ptr::null(), 0, ptr::null(), ptr::null_mut()),
            fmi2SetRealInputDerivatives(null, ptr::null(), 0, ptr::null(), ptr::null()),
            fmi2GetRealOutputDerivatives(null, ptr::null(), 0, ptr::null(), ptr::null_mut()),
            fmi2DoStep(null, 0.0, 0.001, 1),
            fmi2CancelStep(null),
            fmi2GetStatus(null, 0, &mut status),
            fmi2GetRealStatus(null, LAST_SUCCESSFUL_TIME, real.as_mut_ptr()),
            fmi2GetIntegerStatus(null, 0, int.as_mut_ptr()),
            fmi2GetBooleanStatus(null, TERMINATED, int.as_mut_ptr()),
            fmi2GetStringStatus(null, 0, ptr::null_mut()),
        ] {
            assert_eq!(s, Status::Error);
        }
    }
}

#[test]
fn instantiation_checks_its_arguments_and_passes_name_and_environment_back() {
    let imp = Importer::new();
    let name = c"plant";
    let plant_guid = CString::new(guid::<Plant>()).unwrap();
    unsafe {
        assert!(fmi2Instantiate(name.as_ptr(), CO_SIMULATION, plant_guid.as_ptr(), ptr::null(), ptr::null(), 0, 0)
            .is_null());
        assert!(fmi2Instantiate(ptr::null(), CO_SIMULATION, plant_guid.as_ptr(), ptr::null(), &*imp.callbacks, 0, 0)
            .is_null());
        assert_eq!(imp.last().4, "fmi2Instantiate: instanceName must be a non-empty string");
        assert!(fmi2Instantiate(name.as_ptr(), 2, plant_guid.as_ptr(), ptr::null(), &*imp.callbacks, 0, 0).is_null());
        assert_eq!(
            imp.last().4,
            "fmi2Instantiate: plant: fmuType 2 is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
        );
        assert!(fmi2Instantiate(name.as_ptr(), CO_SIMULATION, c"{nope}".as_ptr(), ptr::null(), &*imp.callbacks, 0, 0)
            .is_null());
        let (n, status, category, format, message) = imp.last();
        assert_eq!(
            (n.as_str(), *status, category.as_str(), format.as_str()),
            ("plant", Status::Error, "logStatusError", "%s")
        );
        assert!(message.starts_with("fmi2Instantiate: plant: unknown instantiation token {nope}"), "{message}");
        assert!(
            fmi2Instantiate(name.as_ptr(), CO_SIMULATION, ptr::null(), ptr::null(), &*imp.callbacks, 0, 0).is_null()
        );
    }
    // fmuResourceLocation may be NULL; the GUID picks the model.
    let c = imp.instantiate::<FtcController>("controller %s");
    assert!(!c.is_null());
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.001, 1) }, Status::Error);
    let (n, status, _, format, message) = imp.last();
    assert_eq!(
        (n.as_str(), *status, format.as_str(), message.as_str()),
        ("controller %s", Status::Error, "%s", "fmi2DoStep: illegal call in state Instantiated")
    );
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn zero_length_arrays_null_pointers_and_unknown_value_references() {
    let imp = Importer::new();
    let c = imp.initialized::<Plant>("plant");
    let mut int = [7];
    unsafe {
        assert_eq!(fmi2GetReal(c, ptr::null(), 0, ptr::null_mut()), Status::Ok);
        assert_eq!(fmi2SetReal(c, ptr::null(), 0, ptr::null()), Status::Ok);
        assert_eq!(fmi2GetInteger(c, ptr::null(), 0, ptr::null_mut()), Status::Ok);
        assert_eq!(fmi2SetBoolean(c, ptr::null(), 0, ptr::null()), Status::Ok);
        assert_eq!(fmi2GetString(c, ptr::null(), 0, ptr::null_mut()), Status::Ok);
        assert_eq!(fmi2SetString(c, ptr::null(), 0, ptr::null()), Status::Ok);
        assert_eq!(fmi2GetReal(c, ptr::null(), 1, ptr::null_mut()), Status::Error);
        assert_eq!(imp.last().4, "fmi2GetReal: vr[] is NULL but its length is 1");
        let v = [vr::<Plant>("V")];
        assert_eq!(fmi2GetReal(c, v.as_ptr(), 1, ptr::null_mut()), Status::Error);
        assert_eq!(imp.last().4, "fmi2GetReal: value[] is NULL but its length is 1");
        let unknown = [Plant::VARIABLES.len() as u32];
        let mut real = [0.0];
        assert_eq!(fmi2GetReal(c, unknown.as_ptr(), 1, real.as_mut_ptr()), Status::Error);
        assert_eq!(imp.last().4, format!("fmi2GetReal: unknown value reference {}", unknown[0]));
        assert_eq!(fmi2GetInteger(c, v.as_ptr(), 1, int.as_mut_ptr()), Status::Error);
        assert_eq!(imp.last().4, "fmi2GetInteger: V is a Real variable, not Integer");
        assert_eq!(int, [7], "nothing is written on an error");
        let mut s: *const c_char = ptr::null();
        assert_eq!(fmi2GetString(c, v.as_ptr(), 1, &mut s), Status::Error);
        assert_eq!(imp.last().4, "fmi2GetString: unknown value reference 9: the model has no String variables");
        let scenario = [vr::<Plant>("scenario")];
        assert_eq!(fmi2GetInteger(c, scenario.as_ptr(), 1, int.as_mut_ptr()), Status::Ok);
        assert_eq!(int, [1]);
        // The instance is still in StepComplete and steps.
        assert_eq!(fmi2DoStep(c, 0.0, 0.001, 1), Status::Ok);
        fmi2FreeInstance(c);
    }
}

#[test]
fn unsupported_capabilities_are_errors_with_a_reason() {
    let imp = Importer::new();
    let c = imp.initialized::<FtcController>("controller");
    let mut value = [0.0];
    unsafe {
        assert_eq!(fmi2SetRealInputDerivatives(c, ptr::null(), 0, ptr::null(), ptr::null()), Status::Error);
        assert!(imp.last().4.contains("canInterpolateInputs is false"));
        assert_eq!(fmi2GetRealOutputDerivatives(c, ptr::null(), 0, ptr::null(), ptr::null_mut()), Status::Error);
        assert_eq!(fmi2CancelStep(c), Status::Error);
        assert_eq!(fmi2GetIntegerStatus(c, 0, ptr::null_mut()), Status::Discard);
        assert_eq!(fmi2GetRealStatus(c, TERMINATED, value.as_mut_ptr()), Status::Discard);
        assert_eq!(fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, value.as_mut_ptr()), Status::Ok);
        assert_eq!(value, [0.0]);
        fmi2FreeInstance(c);
    }
}

/// The FMUs are the core's units: the same calls give the same bits.
#[test]
fn closed_loop_through_the_abi_equals_the_core_units() {
    let imp = Importer::new();
    let (p, c) = (imp.instantiate::<Plant>("plant"), imp.instantiate::<FtcController>("controller"));
    initialize(p);
    initialize(c);
    let x0 = Vector3::new(300.0, 0.0, 0.0);
    let params = UavParams::default();
    let profiles = PlantProfiles { faults: paper_faults().to_array(), disturbance: paper_disturbance().to_array() };
    let mut plant = PlantUnit::new(params, x0, 0.001, Some(profiles));
    let mut ctrl = ControllerUnit::new(
        params,
        ControllerKind::Ftc,
        &Gains::default(),
        x0,
        0.001,
        Some(paper_reference().to_array()),
    );
    let h = 0.002; // two RK4 sub-steps per communication step
    for k in 0..2_000 {
        let t = k as f64 * h;
        let x = get::<Plant>(p, &["V", "gamma", "chi"]);
        assert_eq!(set::<FtcController>(c, &[("V", x[0]), ("gamma", x[1]), ("chi", x[2])]), Status::Ok);
        let u = get::<FtcController>(c, &["T", "n", "mu", "sigma_hat_n", "m"]);
        assert_eq!(set::<Plant>(p, &[("T", u[0]), ("n", u[1]), ("mu", u[2])]), Status::Ok);
        ctrl.x = plant.x;
        let u_core = ctrl.output().unwrap();
        plant.u = u_core;
        assert_eq!(x, plant.x.as_slice(), "x at t = {t}");
        assert_eq!(&u[..3], u_core.as_slice(), "u at t = {t}");
        assert_eq!(u[3..], [ctrl.state.sigma_hat[1], ctrl.state.m]);
        unsafe {
            assert_eq!(fmi2DoStep(c, t, h, 1), Status::Ok);
            assert_eq!(fmi2DoStep(p, t, h, 1), Status::Ok);
        }
        ctrl.do_step(h).unwrap();
        plant.do_step(h).unwrap();
    }
    unsafe {
        assert_eq!(fmi2Terminate(p), Status::Ok);
        assert_eq!(fmi2Terminate(c), Status::Ok);
        fmi2FreeInstance(p);
        fmi2FreeInstance(c);
    }
}

#[test]
fn fmu_states_are_reused_in_place_exactly_sized_and_checked() {
    let imp = Importer::new();
    let c = imp.initialized::<Plant>("plant");
    assert_eq!(set::<Plant>(c, &[("T", 60_000.0)]), Status::Ok);
    let mut state: FmuState = ptr::null_mut();
    unsafe {
        assert_eq!(fmi2GetFMUstate(c, &mut state), Status::Ok);
        let first = state;
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), Status::Ok);
        let after = get::<Plant>(c, &["V"]);
        // A non-NULL *FMUstate is overwritten in place.
        assert_eq!(fmi2GetFMUstate(c, &mut state), Status::Ok);
        assert_eq!(state, first);
        assert_eq!(fmi2DoStep(c, 0.1, 0.1, 1), Status::Ok);
        assert_eq!(fmi2SetFMUstate(c, state), Status::Ok);
        assert_eq!(get::<Plant>(c, &["V"]), after);
        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), Status::Ok);
        // magic, token, 7 words, start time; then every value and the model state.
        assert_eq!(size, 8 + 38 + 28 + 8 + 8 * (Plant::VARIABLES.len() + Plant::STATE_LEN));
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size - 1), Status::Error);
        assert_eq!(
            imp.last().4,
            format!("fmi2SerializeFMUstate: size = {}, but the serialized FMU state has {size} bytes", size - 1)
        );
        assert_eq!(fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size), Status::Ok);
        let mut copy: FmuState = ptr::null_mut();
        bytes[46] = 99; // format version
        assert_eq!(fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut copy), Status::Error);
        assert_eq!(imp.last().4, "fmi2DeSerializeFMUstate: serialized state format 99 is not the supported 2");
        assert!(copy.is_null());
        bytes[46] = 2;
        bytes[50] = 7; // the model's layout version
        assert_eq!(fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut copy), Status::Error);
        assert_eq!(imp.last().4, "fmi2DeSerializeFMUstate: serialized UavPlant state layout 7 is not the supported 2");
        bytes[50] = 2;
        // The state is bound to the model's instantiation token.
        let token = guid::<FtcController>();
        let mut foreign_bytes = bytes.clone();
        foreign_bytes[8..46].copy_from_slice(&token.as_bytes().iter().map(|&b| b as c_char).collect::<Vec<_>>());
        assert_eq!(fmi2DeSerializeFMUstate(c, foreign_bytes.as_ptr(), size, &mut copy), Status::Error);
        assert_eq!(
            imp.last().4,
            format!(
                "fmi2DeSerializeFMUstate: the serialized state belongs to instantiation token {token}, not UavPlant {}",
                guid::<Plant>()
            )
        );
        assert_eq!(fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut copy), Status::Ok);
        assert_eq!(fmi2DoStep(c, 0.1, 0.1, 1), Status::Ok);
        assert_eq!(fmi2SetFMUstate(c, copy), Status::Ok);
        assert_eq!(get::<Plant>(c, &["V"]), after);
        for s in [&mut state, &mut copy] {
            assert_eq!(fmi2FreeFMUstate(c, s), Status::Ok);
            assert!(s.is_null());
        }
        assert_eq!(fmi2FreeFMUstate(c, &mut state), Status::Ok, "freeing NULL is a no-op");
        assert_eq!(fmi2SetFMUstate(c, ptr::null_mut()), Status::Error);
        // A state of the other model is refused.
        let other = imp.instantiate::<FtcController>("controller");
        let mut foreign: FmuState = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(other, &mut foreign), Status::Ok);
        assert_eq!(fmi2SetFMUstate(c, foreign), Status::Error);
        assert_eq!(imp.last().4, "fmi2SetFMUstate: the FMU state was not taken from a UavPlant CoSimulation instance");
        assert_eq!(fmi2FreeFMUstate(other, &mut foreign), Status::Ok);
        fmi2FreeInstance(other);
        fmi2FreeInstance(c);
    }
}

#[test]
fn divergence_leaves_the_status_queries_answering() {
    let imp = Importer::new();
    let c = imp.instantiate::<Plant>("plant");
    let mut flag = 0;
    let mut time = f64::NAN;
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(set::<Plant>(c, &[("V0", 1.0), ("T", 0.0)]), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        assert_eq!(fmi2GetBooleanStatus(c, TERMINATED, &mut flag), Status::Ok);
        assert_eq!(flag, 0);
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 1), Status::Discard);
        assert_eq!(imp.last().1, Status::Discard);
        assert_eq!(fmi2GetBooleanStatus(c, TERMINATED, &mut flag), Status::Ok);
        assert_eq!(flag, 1);
        assert_eq!(fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, &mut time), Status::Ok);
        assert!(time < 0.01, "{time}");
        assert_eq!(fmi2DoStep(c, time, 0.001, 1), Status::Error);
        assert_eq!(fmi2Reset(c), Status::Ok);
        initialize(c);
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 1), Status::Ok, "reset brings back the start values");
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_singular_control_law_is_an_error_and_the_instance_stays_readable() {
    let imp = Importer::new();
    let c = imp.initialized::<FtcController>("controller");
    assert_eq!(set::<FtcController>(c, &[("V", 0.0)]), Status::Ok);
    let vrs = [vr::<FtcController>("T"), vr::<FtcController>("m")];
    let mut out = [f64::NAN; 2];
    unsafe {
        assert_eq!(fmi2GetReal(c, vrs.as_ptr(), 2, out.as_mut_ptr()), Status::Error);
        assert_eq!(imp.last().4, "fmi2GetReal: diverged at t = 0 s: airspeed V reached zero");
        assert_eq!(fmi2DoStep(c, 0.0, 0.001, 1), Status::Error);
        assert_eq!(imp.last().4, "fmi2DoStep: illegal call in state Error");
        assert_eq!(
            fmi2GetReal(c, vrs.as_ptr(), 2, out.as_mut_ptr()),
            Status::Ok,
            "values stay readable in the error state"
        );
        assert_eq!(out[1], 0.15);
        assert_eq!(fmi2Reset(c), Status::Ok);
        initialize(c);
        assert_eq!(fmi2GetReal(c, vrs.as_ptr(), 2, out.as_mut_ptr()), Status::Ok);
        fmi2FreeInstance(c);
    }
}

#[test]
fn the_communication_point_is_checked_and_round_off_drift_taken_up() {
    let imp = Importer::new();
    let c = imp.initialized::<Plant>("plant");
    let mut time = f64::NAN;
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 0.001, 1), Status::Ok);
        assert_eq!(fmi2DoStep(c, 0.001 + 2e-6, 0.001, 1), Status::Error, "beyond 1e-3 of the step");
        assert_eq!(imp.last().4, "fmi2DoStep: currentCommunicationPoint = 0.001002 s is not the FMU's time 0.001 s");
        assert_eq!(fmi2DoStep(c, 0.001 + 5e-7, 0.001, 1), Status::Ok, "a drifted master clock is followed");
        assert_eq!(fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, &mut time), Status::Ok);
        assert_eq!(time, 0.001 + 5e-7 + 0.001);
        assert_eq!(fmi2DoStep(c, f64::NAN, 0.001, 1), Status::Error);
        assert_eq!(fmi2DoStep(c, time, f64::INFINITY, 1), Status::Error);
        fmi2FreeInstance(c);
    }
}

#[path = "../../tests/support/differences.rs"]
mod differences;

/// Co-Simulation: the directional derivatives of both units with respect to their inputs
/// against central differences of the FMU (inputs set, outputs and derivatives read), after
/// 2 s of the Gauss-Seidel closed loop.
#[test]
fn co_simulation_directional_derivatives_match_central_differences() {
    use ftc_fmu::variables::{derivatives, Causality, Type};
    use nalgebra::{DMatrix, DVector};
    let imp = Importer::new();
    let (p, c) = (imp.initialized::<Plant>("plant"), imp.initialized::<FtcController>("controller"));
    let names = |m: &[&str], table: &[ftc_fmu::variables::Variable]| -> Vec<u32> {
        m.iter().map(|n| value_reference(table, n).unwrap()).collect()
    };
    let (px, pu) = (names(&["V", "gamma", "chi"], Plant::VARIABLES), names(&["T", "n", "mu"], Plant::VARIABLES));
    let (cx, cu) =
        (names(&["V", "gamma", "chi"], FtcController::VARIABLES), names(&["T", "n", "mu"], FtcController::VARIABLES));
    let (mut x, mut u) = ([0.0; 3], [0.0; 3]);
    unsafe {
        for k in 0..2000 {
            let t = k as f64 * 1e-3;
            assert_eq!(fmi2GetReal(p, px.as_ptr(), 3, x.as_mut_ptr()), Status::Ok);
            assert_eq!(fmi2SetReal(c, cx.as_ptr(), 3, x.as_ptr()), Status::Ok);
            assert_eq!(fmi2GetReal(c, cu.as_ptr(), 3, u.as_mut_ptr()), Status::Ok);
            assert_eq!(fmi2SetReal(p, pu.as_ptr(), 3, u.as_ptr()), Status::Ok);
            assert_eq!(fmi2DoStep(c, t, 1e-3, 1), Status::Ok);
            assert_eq!(fmi2DoStep(p, t, 1e-3, 1), Status::Ok);
        }
        for (unit, table) in [(p, Plant::VARIABLES), (c, FtcController::VARIABLES)] {
            let real = |causality| {
                (0..table.len() as u32).filter(move |&vr| {
                    let v = &table[vr as usize];
                    v.causality == causality && v.ty == Type::Real
                })
            };
            let knowns: Vec<u32> = real(Causality::Input).collect();
            let unknowns: Vec<u32> = derivatives(table).map(|vr| vr as u32).chain(real(Causality::Output)).collect();
            let read = |k: &DVector<f64>| {
                assert_eq!(fmi2SetReal(unit, knowns.as_ptr(), knowns.len(), k.as_ptr()), Status::Ok);
                let mut out = vec![0.0; unknowns.len()];
                assert_eq!(fmi2GetReal(unit, unknowns.as_ptr(), unknowns.len(), out.as_mut_ptr()), Status::Ok);
                DVector::from_vec(out)
            };
            let mut base = vec![0.0; knowns.len()];
            assert_eq!(fmi2GetReal(unit, knowns.as_ptr(), knowns.len(), base.as_mut_ptr()), Status::Ok);
            let base = DVector::from_vec(base);
            let mut exact = DMatrix::zeros(unknowns.len(), knowns.len());
            for j in 0..knowns.len() {
                let mut column = vec![0.0; unknowns.len()];
                let status = fmi2GetDirectionalDerivative(
                    unit,
                    unknowns.as_ptr(),
                    unknowns.len(),
                    knowns[j..].as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    column.as_mut_ptr(),
                );
                assert_eq!(status, Status::Ok, "{}", imp.last().4);
                exact.set_column(j, &DVector::from_vec(column));
            }
            let fd = differences::central_differences(read, &base);
            differences::assert_matches(&exact, &fd, 1e-6, "Co-Simulation");
        }
        fmi2FreeInstance(p);
        fmi2FreeInstance(c);
    }
}

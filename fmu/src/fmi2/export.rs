//! The exported FMI 2.0 C API, Model Exchange and Co-Simulation. Every function
//! null-checks its pointers, checks the state machine (the masks below, after
//! FMI 2.0.4 sections 3.2.3 and 4.2.4), runs under `catch_unwind` (a panic becomes
//! `fmi2Fatal` with a log line, never an unwind across the C ABI) and logs every
//! failure through the importer's logger ([`crate::glue`]).

#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::{c_char, c_int, CString};
use std::ptr;

use super::*;
use crate::glue::{self, array, array_mut, out, snapshot_ref, string, unsupported, Handle, Logger};
use crate::instance::{Failure, Interface, Outcome};
use crate::variables::Type;

/// Sets of states in which a function may be called (bit masks of [`crate::instance::State`]).
pub mod mask {
    use crate::instance::State::*;
    const INITIALIZED: u32 =
        InitializationMode as u32 | EventMode as u32 | ContinuousTimeMode as u32 | StepMode as u32 | StepFailed as u32;
    pub const SETUP: u32 = Instantiated as u32;
    pub const EXIT_INIT: u32 = InitializationMode as u32;
    pub const TERMINATE: u32 = EventMode as u32 | ContinuousTimeMode as u32 | StepMode as u32 | StepFailed as u32;
    pub const ANY_LIVE: u32 = Instantiated as u32 | INITIALIZED | Terminated as u32 | Error as u32;
    pub const GET: u32 = INITIALIZED | Terminated as u32 | Error as u32;
    pub const SET_REAL: u32 = Instantiated as u32
        | InitializationMode as u32
        | EventMode as u32
        | ContinuousTimeMode as u32
        | StepMode as u32;
    pub const SET_DISCRETE: u32 = Instantiated as u32 | InitializationMode as u32 | EventMode as u32 | StepMode as u32;
    pub const DO_STEP: u32 = StepMode as u32;
    pub const STATUS: u32 = StepMode as u32 | StepFailed as u32 | Terminated as u32;
    pub const EVENT_MODE: u32 = EventMode as u32;
    pub const CONTINUOUS_TIME: u32 = ContinuousTimeMode as u32;
    pub const ENTER_EVENT_MODE: u32 = EventMode as u32 | ContinuousTimeMode as u32;
    pub const STATES: u32 =
        InitializationMode as u32 | EventMode as u32 | ContinuousTimeMode as u32 | Terminated as u32 | Error as u32;
    pub const DERIVATIVES: u32 = EventMode as u32 | ContinuousTimeMode as u32 | Terminated as u32 | Error as u32;
    pub const NOMINALS: u32 = Instantiated as u32 | DERIVATIVES;
}

/// [`glue::call`] with the FMI 2.0 status.
fn call(c: Component, function: &'static str, allowed: u32, body: impl FnOnce(&mut Handle) -> Outcome) -> Status {
    glue::call(c, function, allowed, body).into()
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    TYPES_PLATFORM.as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    VERSION.as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: FmiString,
    fmu_type: c_int,
    fmu_guid: FmiString,
    _fmu_resource_location: FmiString,
    functions: *const CallbackFunctions,
    _visible: Boolean,
    logging_on: Boolean,
) -> Component {
    // SAFETY: the importer passes a valid callback struct or NULL.
    let Some(functions) = (unsafe { functions.as_ref() }) else { return ptr::null_mut() };
    // SAFETY: FMI strings are NUL-terminated or NULL.
    let name = unsafe { string(instance_name) }.unwrap_or_default();
    let logger = Logger::Fmi2 {
        logger: functions.logger,
        environment: functions.component_environment,
        name: CString::new(name.clone()).expect("came from a C string"),
    };
    if name.is_empty() {
        logger.log(
            crate::instance::Status::Error,
            "logStatusError",
            "fmi2Instantiate: instanceName must be a non-empty string",
        );
        return ptr::null_mut();
    }
    let interface = match fmu_type {
        MODEL_EXCHANGE => Interface::ModelExchange,
        CO_SIMULATION => Interface::CoSimulation,
        other => {
            let message = format!(
                "fmi2Instantiate: {name}: fmuType {other} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
            );
            logger.log(crate::instance::Status::Error, "logStatusError", &message);
            return ptr::null_mut();
        }
    };
    // SAFETY: as above.
    let guid = unsafe { string(fmu_guid) }.unwrap_or_default();
    glue::instantiate(interface, &guid, logger, logging_on != FALSE, &format!("fmi2Instantiate: {name}"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    unsafe { glue::free(c) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Component,
    logging_on: Boolean,
    n: usize,
    categories: *const FmiString,
) -> Status {
    call(c, "fmi2SetDebugLogging", mask::ANY_LIVE, |h| {
        h.set_debug_logging(logging_on != FALSE, unsafe { array(categories, n, "categories") }?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Component,
    _tolerance_defined: Boolean,
    _tolerance: Real,
    start_time: Real,
    _stop_time_defined: Boolean,
    _stop_time: Real,
) -> Status {
    call(c, "fmi2SetupExperiment", mask::SETUP, |h| h.fmu.setup_experiment(start_time))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
    call(c, "fmi2EnterInitializationMode", mask::SETUP, |h| h.fmu.enter_initialization_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
    call(c, "fmi2ExitInitializationMode", mask::EXIT_INIT, |h| h.fmu.exit_initialization_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
    call(c, "fmi2Terminate", mask::TERMINATE, |h| h.fmu.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
    call(c, "fmi2Reset", mask::ANY_LIVE, |h| {
        h.fmu.reset();
        Ok(())
    })
}

unsafe fn get<T>(
    c: Component,
    function: &'static str,
    ty: Type,
    vr: *const ValueReference,
    n: usize,
    value: *mut T,
    convert: fn(f64) -> T,
) -> Status {
    call(c, function, mask::GET, |h| {
        let vrs = unsafe { array(vr, n, "vr[]") }?;
        let out = unsafe { array_mut(value, n, "value[]") }?;
        h.fmu.get(ty, vrs, &mut |i, v| out[i] = convert(v))
    })
}

unsafe fn set<T: Copy>(
    c: Component,
    function: &'static str,
    allowed: u32,
    ty: Type,
    vr: *const ValueReference,
    n: usize,
    value: *const T,
    convert: fn(T) -> f64,
) -> Status {
    call(c, function, allowed, |h| {
        let vrs = unsafe { array(vr, n, "vr[]") }?;
        let given = unsafe { array(value, n, "value[]") }?;
        glue::converted(given, convert, |values| h.fmu.set(ty, vrs, values))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(c: Component, vr: *const ValueReference, n: usize, value: *mut Real) -> Status {
    unsafe { get(c, "fmi2GetReal", Type::Real, vr, n, value, |v| v) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *mut Integer,
) -> Status {
    unsafe { get(c, "fmi2GetInteger", Type::Integer, vr, n, value, |v| v as Integer) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *mut Boolean,
) -> Status {
    unsafe { get(c, "fmi2GetBoolean", Type::Boolean, vr, n, value, |v| Boolean::from(v != 0.0)) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    _value: *mut FmiString,
) -> Status {
    call(c, "fmi2GetString", mask::GET, |_| no_strings(unsafe { array(vr, n, "vr[]") }?))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(c: Component, vr: *const ValueReference, n: usize, value: *const Real) -> Status {
    unsafe { set(c, "fmi2SetReal", mask::SET_REAL, Type::Real, vr, n, value, |v| v) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *const Integer,
) -> Status {
    unsafe { set(c, "fmi2SetInteger", mask::SET_DISCRETE, Type::Integer, vr, n, value, f64::from) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *const Boolean,
) -> Status {
    unsafe {
        set(c, "fmi2SetBoolean", mask::SET_DISCRETE, Type::Boolean, vr, n, value, |v| f64::from(u8::from(v != FALSE)))
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    _value: *const FmiString,
) -> Status {
    call(c, "fmi2SetString", mask::SET_DISCRETE, |_| no_strings(unsafe { array(vr, n, "vr[]") }?))
}

/// Neither model has String variables: any value reference is unknown.
fn no_strings(vrs: &[ValueReference]) -> Outcome {
    match vrs.first() {
        None => Ok(()),
        Some(vr) => Err(Failure::usage(format!("unknown value reference {vr}: the model has no String variables"))),
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut FmuState) -> Status {
    call(c, "fmi2GetFMUstate", mask::ANY_LIVE, |h| unsafe { glue::store_snapshot(state, h.fmu.snapshot()) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: FmuState) -> Status {
    call(c, "fmi2SetFMUstate", mask::ANY_LIVE, |h| h.fmu.restore(unsafe { snapshot_ref(state) }?))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut FmuState) -> Status {
    call(c, "fmi2FreeFMUstate", mask::ANY_LIVE, |_| {
        unsafe { glue::free_snapshot(state) };
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: Component, state: FmuState, size: *mut usize) -> Status {
    call(c, "fmi2SerializedFMUstateSize", mask::ANY_LIVE, |h| {
        unsafe { snapshot_ref(state) }?;
        *unsafe { out(size, "size") }? = h.fmu.serialized_size();
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(c: Component, state: FmuState, bytes: *mut Byte, size: usize) -> Status {
    call(c, "fmi2SerializeFMUstate", mask::ANY_LIVE, |h| unsafe { glue::serialize_into(h, state, bytes.cast(), size) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Component,
    bytes: *const Byte,
    size: usize,
    state: *mut FmuState,
) -> Status {
    call(c, "fmi2DeSerializeFMUstate", mask::ANY_LIVE, |h| {
        let input = unsafe { array(bytes.cast::<u8>(), size, "serializedState[]") }?;
        if state.is_null() {
            return Err(Failure::usage("FMUstate is NULL"));
        }
        let snapshot = h.fmu.deserialize(input)?;
        unsafe { glue::store_snapshot(state, snapshot) }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Component,
    unknown: *const ValueReference,
    n_unknown: usize,
    known: *const ValueReference,
    n_known: usize,
    dv_known: *const Real,
    dv_unknown: *mut Real,
) -> Status {
    call(c, "fmi2GetDirectionalDerivative", mask::GET, |h| {
        let unknowns = unsafe { array(unknown, n_unknown, "vUnknown_ref[]") }?;
        let knowns = unsafe { array(known, n_known, "vKnown_ref[]") }?;
        let seed = unsafe { array(dv_known, n_known, "dvKnown[]") }?;
        let sensitivity = unsafe { array_mut(dv_unknown, n_unknown, "dvUnknown[]") }?;
        h.fmu.directional_derivative(unknowns, knowns, seed, sensitivity)
    })
}

// ---- Model Exchange ----

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: Component) -> Status {
    call(c, "fmi2EnterEventMode", mask::ENTER_EVENT_MODE, |h| h.fmu.enter_event_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: Component, info: *mut EventInfo) -> Status {
    call(c, "fmi2NewDiscreteStates", mask::EVENT_MODE, |h| {
        let info = unsafe { out(info, "fmi2EventInfo") }?;
        let update = h.fmu.update_discrete_states()?;
        *info = EventInfo {
            new_discrete_states_needed: FALSE,
            terminate_simulation: FALSE,
            nominals_of_continuous_states_changed: FALSE,
            values_of_continuous_states_changed: Boolean::from(update.values_of_continuous_states_changed),
            next_event_time_defined: Boolean::from(update.next_event_time.is_some()),
            next_event_time: update.next_event_time.unwrap_or(0.0),
        };
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Component) -> Status {
    call(c, "fmi2EnterContinuousTimeMode", mask::EVENT_MODE, |h| h.fmu.enter_continuous_time_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: Component,
    _no_set_fmu_state_prior: Boolean,
    enter_event_mode: *mut Boolean,
    terminate: *mut Boolean,
) -> Status {
    call(c, "fmi2CompletedIntegratorStep", mask::CONTINUOUS_TIME, |h| {
        let (enter, terminate) =
            (unsafe { out(enter_event_mode, "enterEventMode") }?, unsafe { out(terminate, "terminateSimulation") }?);
        *enter = Boolean::from(h.fmu.completed_integrator_step()?);
        *terminate = FALSE;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: Component, time: Real) -> Status {
    call(c, "fmi2SetTime", mask::ENTER_EVENT_MODE, |h| h.fmu.set_time(time))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: Component, x: *const Real, nx: usize) -> Status {
    call(c, "fmi2SetContinuousStates", mask::CONTINUOUS_TIME, |h| {
        h.fmu.set_continuous_states(unsafe { array(x, nx, "x[]") }?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(c: Component, dx: *mut Real, nx: usize) -> Status {
    call(c, "fmi2GetDerivatives", mask::DERIVATIVES, |h| {
        h.fmu.derivatives(unsafe { array_mut(dx, nx, "derivatives[]") }?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(c: Component, _indicators: *mut Real, ni: usize) -> Status {
    call(c, "fmi2GetEventIndicators", mask::STATES, |_| match ni {
        0 => Ok(()),
        n => Err(Failure::usage(format!("numberOfEventIndicators is 0, got ni = {n}"))),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: Component, x: *mut Real, nx: usize) -> Status {
    call(c, "fmi2GetContinuousStates", mask::STATES, |h| h.fmu.continuous_states(unsafe { array_mut(x, nx, "x[]") }?))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(c: Component, x_nominal: *mut Real, nx: usize) -> Status {
    call(c, "fmi2GetNominalsOfContinuousStates", mask::NOMINALS, |h| {
        h.fmu.nominals(unsafe { array_mut(x_nominal, nx, "x_nominal[]") }?)
    })
}

// ---- Co-Simulation ----

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Component,
    _vr: *const ValueReference,
    _n: usize,
    _order: *const Integer,
    _value: *const Real,
) -> Status {
    call(c, "fmi2SetRealInputDerivatives", mask::SET_DISCRETE, |_| unsupported("canInterpolateInputs is false"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Component,
    _vr: *const ValueReference,
    _n: usize,
    _order: *const Integer,
    _value: *mut Real,
) -> Status {
    call(c, "fmi2GetRealOutputDerivatives", mask::GET, |_| unsupported("maxOutputDerivativeOrder is 0"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(c: Component, t: Real, h: Real, _no_set_fmu_state_prior: Boolean) -> Status {
    call(c, "fmi2DoStep", mask::DO_STEP, |handle| handle.fmu.do_step(t, h))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> Status {
    call(c, "fmi2CancelStep", mask::STATUS, |_| unsupported("canRunAsynchronuously is false, no step is ever pending"))
}

/// A status kind the FMU has no value for: `fmi2Discard` as FMI 2.0 prescribes.
fn not_available(kind: c_int) -> Outcome {
    Err(Failure::discard(format!("status kind {kind} is not available for this function")))
}

/// A status getter that answers the one kind `answered`, read from the instance.
unsafe fn status_query<T>(
    c: Component,
    function: &'static str,
    kind: c_int,
    answered: c_int,
    value: *mut T,
    read: fn(&Handle) -> T,
) -> Status {
    call(c, function, mask::STATUS, |h| {
        if kind != answered {
            return not_available(kind);
        }
        *unsafe { out(value, "value") }? = read(h);
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: Component, kind: c_int, value: *mut Status) -> Status {
    unsafe { status_query(c, "fmi2GetStatus", kind, DO_STEP_STATUS, value, |h| h.fmu.last_step_status().into()) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut Real) -> Status {
    unsafe { status_query(c, "fmi2GetRealStatus", kind, LAST_SUCCESSFUL_TIME, value, |h| h.fmu.last_successful_time()) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: Component, kind: c_int, _value: *mut Integer) -> Status {
    call(c, "fmi2GetIntegerStatus", mask::STATUS, |_| not_available(kind))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut Boolean) -> Status {
    unsafe {
        status_query(
            c,
            "fmi2GetBooleanStatus",
            kind,
            TERMINATED,
            value,
            |h| if h.fmu.terminated() { TRUE } else { FALSE },
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(c: Component, kind: c_int, _value: *mut FmiString) -> Status {
    call(c, "fmi2GetStringStatus", mask::STATUS, |_| not_available(kind))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::instantiation_token;
    use crate::Plant;

    #[test]
    fn a_panic_becomes_fatal_and_the_instance_stays_fatal() {
        let guid = CString::new(instantiation_token::<Plant>()).unwrap();
        let callbacks = CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: ptr::null_mut(),
        };
        let c =
            unsafe { fmi2Instantiate(c"plant".as_ptr(), CO_SIMULATION, guid.as_ptr(), ptr::null(), &callbacks, 0, 0) };
        assert!(!c.is_null());
        let status = call(c, "fmi2Test", mask::ANY_LIVE, |_| panic!("boom"));
        assert_eq!(status, Status::Fatal);
        assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, Status::Fatal);
        assert_eq!(unsafe { fmi2Reset(c) }, Status::Fatal, "only fmi2FreeInstance is left");
        unsafe { fmi2FreeInstance(c) };
    }
}

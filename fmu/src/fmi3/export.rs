//! The exported FMI 3.0 C API, Model Exchange and Co-Simulation, on the same
//! instances as FMI 2.0 ([`crate::glue`], [`crate::instance`]): every function of
//! `fmi3Functions.h` is exported (importers bind them all), those of capabilities
//! the model description does not declare return `fmi3Error` with a logged reason.
//! The masks follow the FMI 3.0 state machine (section 3.2).

#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::{c_char, c_int, c_void};
use std::ptr;

use super::*;
use crate::glue::{self, array, array_mut, out, snapshot_ref, string, unsupported, Handle, Logger};
use crate::instance::{Failure, Interface, Outcome};
use crate::variables::Type;

/// Sets of states in which a function may be called (bit masks of [`crate::instance::State`]).
pub mod mask {
    use crate::instance::State::*;
    const RUNNING: u32 = EventMode as u32 | ContinuousTimeMode as u32 | StepMode as u32 | StepFailed as u32;
    pub const INSTANTIATED: u32 = Instantiated as u32;
    pub const EXIT_INIT: u32 = InitializationMode as u32;
    pub const ANY_LIVE: u32 =
        Instantiated as u32 | InitializationMode as u32 | RUNNING | Terminated as u32 | Error as u32;
    pub const TERMINATE: u32 = RUNNING;
    pub const GET: u32 = InitializationMode as u32 | RUNNING | Terminated as u32 | Error as u32;
    pub const SET_FLOAT: u32 = Instantiated as u32
        | InitializationMode as u32
        | EventMode as u32
        | ContinuousTimeMode as u32
        | StepMode as u32;
    pub const SET_DISCRETE: u32 = Instantiated as u32 | InitializationMode as u32 | EventMode as u32 | StepMode as u32;
    pub const ENTER_EVENT_MODE: u32 = ContinuousTimeMode as u32 | StepMode as u32;
    pub const EVENT_MODE: u32 = EventMode as u32;
    pub const CONTINUOUS_TIME: u32 = ContinuousTimeMode as u32;
    pub const SET_TIME: u32 = EventMode as u32 | ContinuousTimeMode as u32;
    pub const STATES: u32 =
        InitializationMode as u32 | EventMode as u32 | ContinuousTimeMode as u32 | Terminated as u32 | Error as u32;
    pub const DERIVATIVES: u32 = EventMode as u32 | ContinuousTimeMode as u32 | Terminated as u32 | Error as u32;
    pub const NOMINALS: u32 = Instantiated as u32 | DERIVATIVES;
    pub const DO_STEP: u32 = StepMode as u32;
    pub const ENTER_STEP_MODE: u32 = EventMode as u32;
    pub const OUTPUT_DERIVATIVES: u32 = StepMode as u32 | StepFailed as u32 | Terminated as u32;
}

/// [`glue::call`] with the FMI 3.0 status.
fn call(c: Instance, function: &'static str, allowed: u32, body: impl FnOnce(&mut Handle) -> Outcome) -> Status {
    glue::call(c, function, allowed, body) as Status
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    VERSION.as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: Instance,
    logging_on: Boolean,
    n: usize,
    categories: *const FmiString,
) -> Status {
    call(c, "fmi3SetDebugLogging", mask::ANY_LIVE, |h| {
        h.set_debug_logging(logging_on, unsafe { array(categories, n, "categories") }?)
    })
}

unsafe fn instantiate(
    interface: Interface,
    function: &str,
    name: FmiString,
    token: FmiString,
    logging_on: Boolean,
    env: InstanceEnvironment,
    log: Option<LogMessageCallback>,
) -> Instance {
    let logger = Logger::Fmi3 { logger: log, environment: env };
    // SAFETY: FMI strings are NUL-terminated or NULL.
    let Some(name) = (unsafe { string(name) }).filter(|n| !n.is_empty()) else {
        logger.log(
            crate::instance::Status::Error,
            "logStatusError",
            &format!("{function}: instanceName must be a non-empty string"),
        );
        return ptr::null_mut();
    };
    // SAFETY: as above.
    let token = unsafe { string(token) }.unwrap_or_default();
    glue::instantiate(interface, &token, logger, logging_on, &format!("{function}: {name}"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: FmiString,
    instantiation_token: FmiString,
    _resource_path: FmiString,
    _visible: Boolean,
    logging_on: Boolean,
    env: InstanceEnvironment,
    log: Option<LogMessageCallback>,
) -> Instance {
    unsafe {
        instantiate(
            Interface::ModelExchange,
            "fmi3InstantiateModelExchange",
            instance_name,
            instantiation_token,
            logging_on,
            env,
            log,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: FmiString,
    instantiation_token: FmiString,
    _resource_path: FmiString,
    _visible: Boolean,
    logging_on: Boolean,
    _event_mode_used: Boolean,
    _early_return_allowed: Boolean,
    _required_intermediate_variables: *const ValueReference,
    _n_required_intermediate_variables: usize,
    env: InstanceEnvironment,
    log: Option<LogMessageCallback>,
    _intermediate_update: IntermediateUpdateCallback,
) -> Instance {
    unsafe {
        instantiate(
            Interface::CoSimulation,
            "fmi3InstantiateCoSimulation",
            instance_name,
            instantiation_token,
            logging_on,
            env,
            log,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: FmiString,
    _instantiation_token: FmiString,
    _resource_path: FmiString,
    _visible: Boolean,
    _logging_on: Boolean,
    env: InstanceEnvironment,
    log: Option<LogMessageCallback>,
    _clock_update: *const c_void,
    _lock_preemption: *const c_void,
    _unlock_preemption: *const c_void,
) -> Instance {
    let message = "fmi3InstantiateScheduledExecution: not supported, the model description declares Model Exchange and Co-Simulation only";
    Logger::Fmi3 { logger: log, environment: env }.log(crate::instance::Status::Error, "logStatusError", message);
    ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: Instance) {
    unsafe { glue::free(c) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: Instance,
    _tolerance_defined: Boolean,
    _tolerance: Float64,
    start_time: Float64,
    _stop_time_defined: Boolean,
    _stop_time: Float64,
) -> Status {
    call(c, "fmi3EnterInitializationMode", mask::INSTANTIATED, |h| {
        h.fmu.setup_experiment(start_time)?;
        h.fmu.enter_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Instance) -> Status {
    call(c, "fmi3ExitInitializationMode", mask::EXIT_INIT, |h| h.fmu.exit_initialization_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(c: Instance) -> Status {
    call(c, "fmi3EnterEventMode", mask::ENTER_EVENT_MODE, |h| h.fmu.enter_event_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(c: Instance) -> Status {
    call(c, "fmi3Terminate", mask::TERMINATE, |h| h.fmu.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(c: Instance) -> Status {
    call(c, "fmi3Reset", mask::ANY_LIVE, |h| {
        h.fmu.reset();
        Ok(())
    })
}

/// `nValues` must be `nValueReferences`: every variable is a scalar.
fn scalars(n_vr: usize, n_values: usize) -> Outcome {
    if n_vr == n_values {
        Ok(())
    } else {
        Err(Failure::usage(format!(
            "nValues = {n_values}, but the {n_vr} variables are scalars (nValues must be {n_vr})"
        )))
    }
}

unsafe fn get<T>(
    c: Instance,
    function: &'static str,
    ty: Type,
    vr: *const ValueReference,
    n_vr: usize,
    value: *mut T,
    n_values: usize,
    convert: fn(f64) -> T,
) -> Status {
    call(c, function, mask::GET, |h| {
        scalars(n_vr, n_values)?;
        let vrs = unsafe { array(vr, n_vr, "valueReferences[]") }?;
        let out = unsafe { array_mut(value, n_values, "values[]") }?;
        h.fmu.get(ty, vrs, &mut |i, v| out[i] = convert(v))
    })
}

unsafe fn set<T: Copy>(
    c: Instance,
    function: &'static str,
    allowed: u32,
    ty: Type,
    vr: *const ValueReference,
    n_vr: usize,
    value: *const T,
    n_values: usize,
    convert: fn(T) -> f64,
) -> Status {
    call(c, function, allowed, |h| {
        scalars(n_vr, n_values)?;
        let vrs = unsafe { array(vr, n_vr, "valueReferences[]") }?;
        let given = unsafe { array(value, n_values, "values[]") }?;
        glue::converted(given, convert, |values| h.fmu.set(ty, vrs, values))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: Instance,
    vr: *const ValueReference,
    n_vr: usize,
    values: *mut Float64,
    n_values: usize,
) -> Status {
    unsafe { get(c, "fmi3GetFloat64", Type::Real, vr, n_vr, values, n_values, |v| v) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    c: Instance,
    vr: *const ValueReference,
    n_vr: usize,
    values: *mut Int32,
    n_values: usize,
) -> Status {
    unsafe { get(c, "fmi3GetInt32", Type::Integer, vr, n_vr, values, n_values, |v| v as Int32) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    c: Instance,
    vr: *const ValueReference,
    n_vr: usize,
    values: *mut Boolean,
    n_values: usize,
) -> Status {
    unsafe { get(c, "fmi3GetBoolean", Type::Boolean, vr, n_vr, values, n_values, |v| v != 0.0) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: Instance,
    vr: *const ValueReference,
    n_vr: usize,
    values: *const Float64,
    n_values: usize,
) -> Status {
    unsafe { set(c, "fmi3SetFloat64", mask::SET_FLOAT, Type::Real, vr, n_vr, values, n_values, |v| v) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    c: Instance,
    vr: *const ValueReference,
    n_vr: usize,
    values: *const Int32,
    n_values: usize,
) -> Status {
    unsafe { set(c, "fmi3SetInt32", mask::SET_DISCRETE, Type::Integer, vr, n_vr, values, n_values, f64::from) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: Instance,
    vr: *const ValueReference,
    n_vr: usize,
    values: *const Boolean,
    n_values: usize,
) -> Status {
    unsafe {
        set(c, "fmi3SetBoolean", mask::SET_DISCRETE, Type::Boolean, vr, n_vr, values, n_values, |v| {
            f64::from(u8::from(v))
        })
    }
}

/// The models have no variable of the type `ty`: any value reference is refused.
fn none_of_type(vr: *const ValueReference, n_vr: usize, ty: &str) -> Outcome {
    match unsafe { array(vr, n_vr, "valueReferences[]") }?.first() {
        None => Ok(()),
        Some(vr) => Err(Failure::usage(format!(
            "value reference {vr} is no {ty} variable: the model has Float64, Int32 and Boolean variables only"
        ))),
    }
}

/// Getters and setters of the types no variable has.
macro_rules! no_variables_of_type {
    ($($get:ident, $set:ident, $t:ty, $name:literal;)+) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $get(c: Instance, vr: *const ValueReference, n_vr: usize, _values: *mut $t, _n_values: usize) -> Status {
            call(c, stringify!($get), mask::GET, |_| none_of_type(vr, n_vr, $name))
        }

        #[no_mangle]
        pub unsafe extern "C" fn $set(c: Instance, vr: *const ValueReference, n_vr: usize, _values: *const $t, _n_values: usize) -> Status {
            call(c, stringify!($set), mask::SET_DISCRETE, |_| none_of_type(vr, n_vr, $name))
        }
    )+};
}

no_variables_of_type! {
    fmi3GetFloat32, fmi3SetFloat32, f32, "Float32";
    fmi3GetInt8, fmi3SetInt8, i8, "Int8";
    fmi3GetUInt8, fmi3SetUInt8, u8, "UInt8";
    fmi3GetInt16, fmi3SetInt16, i16, "Int16";
    fmi3GetUInt16, fmi3SetUInt16, u16, "UInt16";
    fmi3GetUInt32, fmi3SetUInt32, u32, "UInt32";
    fmi3GetInt64, fmi3SetInt64, i64, "Int64";
    fmi3GetUInt64, fmi3SetUInt64, u64, "UInt64";
    fmi3GetString, fmi3SetString, FmiString, "String";
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    c: Instance,
    vr: *const ValueReference,
    n_vr: usize,
    _sizes: *mut usize,
    _values: *mut *const Byte,
    _n_values: usize,
) -> Status {
    call(c, "fmi3GetBinary", mask::GET, |_| none_of_type(vr, n_vr, "Binary"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    c: Instance,
    vr: *const ValueReference,
    n_vr: usize,
    _sizes: *const usize,
    _values: *const *const Byte,
    _n_values: usize,
) -> Status {
    call(c, "fmi3SetBinary", mask::SET_DISCRETE, |_| none_of_type(vr, n_vr, "Binary"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    c: Instance,
    vr: *const ValueReference,
    n_vr: usize,
    _values: *mut Boolean,
) -> Status {
    call(c, "fmi3GetClock", mask::GET, |_| none_of_type(vr, n_vr, "Clock"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    c: Instance,
    vr: *const ValueReference,
    n_vr: usize,
    _values: *const Boolean,
) -> Status {
    call(c, "fmi3SetClock", mask::SET_DISCRETE, |_| none_of_type(vr, n_vr, "Clock"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    c: Instance,
    _vr: ValueReference,
    _n: *mut usize,
) -> Status {
    call(c, "fmi3GetNumberOfVariableDependencies", mask::ANY_LIVE, |_| {
        unsupported("the dependencies are in the ModelStructure of modelDescription.xml")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    c: Instance,
    _dependent: ValueReference,
    _element_indices_of_dependent: *mut usize,
    _independents: *mut ValueReference,
    _element_indices_of_independents: *mut usize,
    _kinds: *mut c_int,
    _n: usize,
) -> Status {
    call(c, "fmi3GetVariableDependencies", mask::ANY_LIVE, |_| {
        unsupported("the dependencies are in the ModelStructure of modelDescription.xml")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: Instance, state: *mut FmuState) -> Status {
    call(c, "fmi3GetFMUState", mask::ANY_LIVE, |h| unsafe { glue::store_snapshot(state, h.fmu.snapshot()) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: Instance, state: FmuState) -> Status {
    call(c, "fmi3SetFMUState", mask::ANY_LIVE, |h| h.fmu.restore(unsafe { snapshot_ref(state) }?))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Instance, state: *mut FmuState) -> Status {
    call(c, "fmi3FreeFMUState", mask::ANY_LIVE, |_| {
        unsafe { glue::free_snapshot(state) };
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: Instance, state: FmuState, size: *mut usize) -> Status {
    call(c, "fmi3SerializedFMUStateSize", mask::ANY_LIVE, |h| {
        unsafe { snapshot_ref(state) }?;
        *unsafe { out(size, "size") }? = h.fmu.serialized_size();
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(c: Instance, state: FmuState, bytes: *mut Byte, size: usize) -> Status {
    call(c, "fmi3SerializeFMUState", mask::ANY_LIVE, |h| unsafe { glue::serialize_into(h, state, bytes, size) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: Instance,
    bytes: *const Byte,
    size: usize,
    state: *mut FmuState,
) -> Status {
    call(c, "fmi3DeserializeFMUState", mask::ANY_LIVE, |h| {
        let input = unsafe { array(bytes, size, "serializedState[]") }?;
        if state.is_null() {
            return Err(Failure::usage("FMUState is NULL"));
        }
        let snapshot = h.fmu.deserialize(input)?;
        unsafe { glue::store_snapshot(state, snapshot) }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    c: Instance,
    unknowns: *const ValueReference,
    n_unknowns: usize,
    knowns: *const ValueReference,
    n_knowns: usize,
    seed: *const Float64,
    n_seed: usize,
    sensitivity: *mut Float64,
    n_sensitivity: usize,
) -> Status {
    call(c, "fmi3GetDirectionalDerivative", mask::GET, |h| {
        let unknowns = unsafe { array(unknowns, n_unknowns, "unknowns[]") }?;
        let knowns = unsafe { array(knowns, n_knowns, "knowns[]") }?;
        let seed = unsafe { array(seed, n_seed, "seed[]") }?;
        let sensitivity = unsafe { array_mut(sensitivity, n_sensitivity, "sensitivity[]") }?;
        h.fmu.directional_derivative(unknowns, knowns, seed, sensitivity)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    c: Instance,
    _unknowns: *const ValueReference,
    _n_unknowns: usize,
    _knowns: *const ValueReference,
    _n_knowns: usize,
    _seed: *const Float64,
    _n_seed: usize,
    _sensitivity: *mut Float64,
    _n_sensitivity: usize,
) -> Status {
    call(c, "fmi3GetAdjointDerivative", mask::GET, |_| unsupported("providesAdjointDerivatives is false"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: Instance) -> Status {
    call(c, "fmi3EnterConfigurationMode", mask::ANY_LIVE, |_| unsupported("the models have no structural parameters"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: Instance) -> Status {
    call(c, "fmi3ExitConfigurationMode", mask::ANY_LIVE, |_| unsupported("the models have no structural parameters"))
}

/// The clock functions: the models have no clocks.
macro_rules! no_clocks {
    ($($name:ident($($arg:ident: $t:ty),*);)+) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Instance, vr: *const ValueReference, n_vr: usize, $($arg: $t),*) -> Status {
            $(let _ = $arg;)*
            call(c, stringify!($name), mask::ANY_LIVE, |_| none_of_type(vr, n_vr, "Clock"))
        }
    )+};
}

no_clocks! {
    fmi3GetIntervalDecimal(intervals: *mut Float64, qualifiers: *mut c_int);
    fmi3GetIntervalFraction(counters: *mut u64, resolutions: *mut u64, qualifiers: *mut c_int);
    fmi3GetShiftDecimal(shifts: *mut Float64);
    fmi3GetShiftFraction(counters: *mut u64, resolutions: *mut u64);
    fmi3SetIntervalDecimal(intervals: *const Float64);
    fmi3SetIntervalFraction(counters: *const u64, resolutions: *const u64);
    fmi3SetShiftDecimal(shifts: *const Float64);
    fmi3SetShiftFraction(counters: *const u64, resolutions: *const u64);
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: Instance) -> Status {
    call(c, "fmi3EvaluateDiscreteStates", mask::EVENT_MODE, |_| Ok(()))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: Instance,
    discrete_states_need_update: *mut Boolean,
    terminate_simulation: *mut Boolean,
    nominals_changed: *mut Boolean,
    values_changed: *mut Boolean,
    next_event_time_defined: *mut Boolean,
    next_event_time: *mut Float64,
) -> Status {
    call(c, "fmi3UpdateDiscreteStates", mask::EVENT_MODE, |h| {
        let update = h.fmu.update_discrete_states()?;
        // NULL is allowed for every output argument the importer does not need.
        let write = |ptr: *mut Boolean, v: bool| {
            if let Some(p) = unsafe { ptr.as_mut() } {
                *p = v
            }
        };
        write(discrete_states_need_update, false);
        write(terminate_simulation, false);
        write(nominals_changed, false);
        write(values_changed, update.values_of_continuous_states_changed);
        write(next_event_time_defined, update.next_event_time.is_some());
        if let Some(p) = unsafe { next_event_time.as_mut() } {
            *p = update.next_event_time.unwrap_or(0.0);
        }
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: Instance) -> Status {
    call(c, "fmi3EnterContinuousTimeMode", mask::EVENT_MODE, |h| h.fmu.enter_continuous_time_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    c: Instance,
    _no_set_fmu_state_prior: Boolean,
    enter_event_mode: *mut Boolean,
    terminate: *mut Boolean,
) -> Status {
    call(c, "fmi3CompletedIntegratorStep", mask::CONTINUOUS_TIME, |h| {
        let (enter, terminate) =
            (unsafe { out(enter_event_mode, "enterEventMode") }?, unsafe { out(terminate, "terminateSimulation") }?);
        *enter = h.fmu.completed_integrator_step()?;
        *terminate = false;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(c: Instance, time: Float64) -> Status {
    call(c, "fmi3SetTime", mask::SET_TIME, |h| h.fmu.set_time(time))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(c: Instance, x: *const Float64, nx: usize) -> Status {
    call(c, "fmi3SetContinuousStates", mask::CONTINUOUS_TIME, |h| {
        h.fmu.set_continuous_states(unsafe { array(x, nx, "continuousStates[]") }?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: Instance, dx: *mut Float64, nx: usize) -> Status {
    call(c, "fmi3GetContinuousStateDerivatives", mask::DERIVATIVES, |h| {
        h.fmu.derivatives(unsafe { array_mut(dx, nx, "derivatives[]") }?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(c: Instance, _indicators: *mut Float64, ni: usize) -> Status {
    call(c, "fmi3GetEventIndicators", mask::STATES, |_| match ni {
        0 => Ok(()),
        n => Err(Failure::usage(format!("the model has no event indicators, got nEventIndicators = {n}"))),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(c: Instance, x: *mut Float64, nx: usize) -> Status {
    call(c, "fmi3GetContinuousStates", mask::STATES, |h| {
        h.fmu.continuous_states(unsafe { array_mut(x, nx, "continuousStates[]") }?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: Instance, nominals: *mut Float64, nx: usize) -> Status {
    call(c, "fmi3GetNominalsOfContinuousStates", mask::NOMINALS, |h| {
        h.fmu.nominals(unsafe { array_mut(nominals, nx, "nominals[]") }?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: Instance, n: *mut usize) -> Status {
    call(c, "fmi3GetNumberOfEventIndicators", mask::ANY_LIVE, |_| {
        *unsafe { out(n, "nEventIndicators") }? = 0;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: Instance, n: *mut usize) -> Status {
    call(c, "fmi3GetNumberOfContinuousStates", mask::ANY_LIVE, |h| {
        *unsafe { out(n, "nContinuousStates") }? = h.fmu.number_of_states();
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(c: Instance) -> Status {
    call(c, "fmi3EnterStepMode", mask::ENTER_STEP_MODE, |_| {
        unsupported("hasEventMode is false: Co-Simulation enters Step Mode at fmi3ExitInitializationMode")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    c: Instance,
    _vr: *const ValueReference,
    _n_vr: usize,
    _orders: *const Int32,
    _values: *mut Float64,
    _n_values: usize,
) -> Status {
    call(c, "fmi3GetOutputDerivatives", mask::OUTPUT_DERIVATIVES, |_| unsupported("maxOutputDerivativeOrder is 0"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: Instance,
    t: Float64,
    h: Float64,
    _no_set_fmu_state_prior: Boolean,
    event_handling_needed: *mut Boolean,
    terminate_simulation: *mut Boolean,
    early_return: *mut Boolean,
    last_successful_time: *mut Float64,
) -> Status {
    call(c, "fmi3DoStep", mask::DO_STEP, |handle| {
        let event = unsafe { out(event_handling_needed, "eventHandlingNeeded") }?;
        let terminate = unsafe { out(terminate_simulation, "terminateSimulation") }?;
        let early = unsafe { out(early_return, "earlyReturn") }?;
        let last = unsafe { out(last_successful_time, "lastSuccessfulTime") }?;
        let result = handle.fmu.do_step(t, h);
        (*event, *early) = (false, false);
        *terminate = handle.fmu.terminated();
        *last = handle.fmu.last_successful_time();
        result
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ActivateModelPartition(c: Instance, _clock: ValueReference, _time: Float64) -> Status {
    call(c, "fmi3ActivateModelPartition", mask::ANY_LIVE, |_| unsupported("Scheduled Execution"))
}

//! The exported FMI 2.0 Co-Simulation C API. Every function null-checks its
//! pointers, checks the state machine, runs under `catch_unwind` (a panic becomes
//! `fmi2Fatal` with a log line, never an unwind across the C ABI) and logs every
//! failure through the importer's logger with the message as the argument of a
//! `"%s"` format.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::{ptr, slice};

use crate::controller::FtcController;
use crate::description::guid;
use crate::fmi2::*;
use crate::instance::{mask, Failure, Instance, Outcome, Slave, State};
use crate::plant::Plant;
use crate::variables::Type;

/// The log categories of `modelDescription.xml`, in this order.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    ("logStatusDiscard", "Refused values and discarded steps (divergence of the plant or the controller)"),
    ("logStatusError", "Illegal calls, bad arguments and model errors"),
    ("logStatusFatal", "Internal errors (a caught panic)"),
    ("logCalls", "Every successful FMI call (debug logging)"),
];
const CALLS: usize = 3;

/// What an `fmi2Component` points to: the importer's callbacks and the instance.
pub struct Handle {
    logger: Option<CallbackLogger>,
    environment: ComponentEnvironment,
    name: CString,
    /// Enabled log categories, indexed like [`LOG_CATEGORIES`].
    logging: [bool; LOG_CATEGORIES.len()],
    slave: Box<dyn Slave>,
}

impl Handle {
    fn log(&self, status: Status, category: usize, message: &str) {
        if !self.logging[category] {
            return;
        }
        let Some(logger) = self.logger else { return };
        let category = CString::new(LOG_CATEGORIES[category].0).expect("category names have no NUL");
        let text = CString::new(message.replace('\0', "\\0")).expect("NUL bytes were replaced");
        // SAFETY: the logger was given by the importer for this instance; every
        // pointer is a valid NUL-terminated string for the duration of the call.
        unsafe { logger(self.environment, self.name.as_ptr(), status, category.as_ptr(), c"%s".as_ptr(), text.as_ptr()) };
    }

    fn fail(&mut self, function: &str, failure: Failure) -> Status {
        let category = match failure.status {
            Status::Discard => 0,
            Status::Fatal => 2,
            _ => 1,
        };
        self.log(failure.status, category, &format!("{function}: {}", failure.message));
        if failure.status == Status::Fatal {
            self.slave.set_state(State::Fatal);
        } else if failure.enters_error_state {
            self.slave.set_state(State::Error);
        }
        failure.status
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `body` on the instance behind `c` when its state is in `allowed`.
fn call(c: Component, function: &'static str, allowed: u32, body: impl FnOnce(&mut Handle) -> Outcome) -> Status {
    // SAFETY: a non-null `c` is a pointer returned by fmi2Instantiate and not yet freed.
    let Some(component) = (unsafe { c.cast::<Handle>().as_mut() }) else {
        return Status::Error;
    };
    let state = component.slave.state();
    if state == State::Fatal {
        return Status::Fatal;
    }
    if state as u32 & allowed == 0 {
        return component.fail(function, Failure::usage(format!("illegal call in state {state:?}")));
    }
    match catch_unwind(AssertUnwindSafe(|| body(component))) {
        Ok(Ok(())) => {
            component.log(Status::Ok, CALLS, function);
            Status::Ok
        }
        Ok(Err(failure)) => component.fail(function, failure),
        Err(payload) => {
            let failure = Failure { status: Status::Fatal, message: format!("internal error: {}", panic_message(&*payload)), enters_error_state: true };
            component.fail(function, failure)
        }
    }
}

/// `ptr[..n]`, or an error naming `what` when `ptr` is null and `n > 0`.
unsafe fn array<'a, T>(ptr: *const T, n: usize, what: &str) -> Outcome<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        Err(Failure::usage(format!("{what} is NULL but its length is {n}")))
    } else {
        // SAFETY: the importer passes `n` valid elements (FMI 2.0 calling convention).
        Ok(unsafe { slice::from_raw_parts(ptr, n) })
    }
}

unsafe fn array_mut<'a, T>(ptr: *mut T, n: usize, what: &str) -> Outcome<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        Err(Failure::usage(format!("{what} is NULL but its length is {n}")))
    } else {
        // SAFETY: as for `array`, and the importer owns the buffer exclusively.
        Ok(unsafe { slice::from_raw_parts_mut(ptr, n) })
    }
}

unsafe fn string(ptr: FmiString) -> Option<String> {
    // SAFETY: a non-null FMI string is NUL-terminated.
    (!ptr.is_null()).then(|| unsafe { CStr::from_ptr(ptr) }.to_string_lossy().into_owned())
}

fn new_slave(guid_given: &str) -> Option<Box<dyn Slave>> {
    if guid_given == guid::<Plant>() {
        Some(Box::<Instance<Plant>>::default())
    } else if guid_given == guid::<FtcController>() {
        Some(Box::<Instance<FtcController>>::default())
    } else {
        None
    }
}

/// Reports a failed instantiation through the logger, which is all there is yet.
unsafe fn instantiation_failed(functions: &CallbackFunctions, name: FmiString, message: &str) -> Component {
    if let Some(logger) = functions.logger {
        let text = CString::new(message.replace('\0', "\\0")).expect("NUL bytes were replaced");
        // SAFETY: as in Handle::log; `name` is the importer's own string (or NULL).
        unsafe { logger(functions.component_environment, name, Status::Error, c"logStatusError".as_ptr(), c"%s".as_ptr(), text.as_ptr()) };
    }
    ptr::null_mut()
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
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: FMI strings are NUL-terminated or NULL.
        let Some(name) = (unsafe { string(instance_name) }).filter(|n| !n.is_empty()) else {
            return Err("fmi2Instantiate: instanceName must be a non-empty string".to_string());
        };
        if fmu_type != CO_SIMULATION {
            return Err(format!("fmi2Instantiate: {name}: only fmi2CoSimulation (1) is supported, got fmuType {fmu_type}"));
        }
        // SAFETY: as above.
        let given = unsafe { string(fmu_guid) }.unwrap_or_default();
        let slave = new_slave(&given).ok_or_else(|| {
            format!(
                "fmi2Instantiate: {name}: unknown GUID {given}; this binary implements UavPlant {} and FtcController {}",
                guid::<Plant>(),
                guid::<FtcController>()
            )
        })?;
        let name = CString::new(name).expect("came from a C string");
        let mut logging = [true; LOG_CATEGORIES.len()];
        logging[CALLS] = logging_on != FALSE;
        Ok(Box::into_raw(Box::new(Handle { logger: functions.logger, environment: functions.component_environment, name, logging, slave })))
    }));
    match result {
        Ok(Ok(component)) => component.cast::<c_void>(),
        Ok(Err(message)) => unsafe { instantiation_failed(functions, instance_name, &message) },
        Err(payload) => unsafe { instantiation_failed(functions, instance_name, &format!("fmi2Instantiate: internal error: {}", panic_message(&*payload))) },
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    if !c.is_null() {
        // SAFETY: `c` came from Box::into_raw in fmi2Instantiate and is freed once;
        // dropping plain Rust data cannot unwind into the caller.
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(c.cast::<Handle>()) }));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(c: Component, logging_on: Boolean, n: usize, categories: *const FmiString) -> Status {
    call(c, "fmi2SetDebugLogging", mask::ANY_LIVE, |comp| {
        let names = unsafe { array(categories, n, "categories") }?;
        if names.is_empty() {
            comp.logging = [logging_on != FALSE; LOG_CATEGORIES.len()];
            return Ok(());
        }
        let mut indices = Vec::with_capacity(names.len());
        for &name in names {
            let name = unsafe { string(name) }.ok_or_else(|| Failure::usage("a category is NULL"))?;
            let index = LOG_CATEGORIES.iter().position(|(c, _)| *c == name);
            indices.push(index.ok_or_else(|| Failure::usage(format!("unknown log category \"{name}\"")))?);
        }
        for i in indices {
            comp.logging[i] = logging_on != FALSE;
        }
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(c: Component, _tolerance_defined: Boolean, _tolerance: Real, start_time: Real, _stop_time_defined: Boolean, _stop_time: Real) -> Status {
    call(c, "fmi2SetupExperiment", mask::SETUP, |comp| comp.slave.setup_experiment(start_time))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
    call(c, "fmi2EnterInitializationMode", mask::SETUP, |comp| comp.slave.enter_initialization_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
    call(c, "fmi2ExitInitializationMode", mask::EXIT_INIT, |comp| comp.slave.exit_initialization_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
    call(c, "fmi2Terminate", mask::TERMINATE, |comp| comp.slave.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
    call(c, "fmi2Reset", mask::ANY_LIVE, |comp| {
        comp.slave.reset();
        Ok(())
    })
}

unsafe fn get<T>(c: Component, function: &'static str, ty: Type, vr: *const ValueReference, n: usize, value: *mut T, convert: fn(f64) -> T) -> Status {
    call(c, function, mask::GET, |comp| {
        let vrs = unsafe { array(vr, n, "vr[]") }?;
        let out = unsafe { array_mut(value, n, "value[]") }?;
        comp.slave.get(ty, vrs, &mut |i, v| out[i] = convert(v))
    })
}

unsafe fn set<T: Copy>(c: Component, function: &'static str, ty: Type, vr: *const ValueReference, n: usize, value: *const T, convert: fn(T) -> f64) -> Status {
    call(c, function, mask::SET, |comp| {
        let vrs = unsafe { array(vr, n, "vr[]") }?;
        let values: Vec<f64> = unsafe { array(value, n, "value[]") }?.iter().map(|&v| convert(v)).collect();
        comp.slave.set(ty, vrs, &values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(c: Component, vr: *const ValueReference, n: usize, value: *mut Real) -> Status {
    unsafe { get(c, "fmi2GetReal", Type::Real, vr, n, value, |v| v) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(c: Component, vr: *const ValueReference, n: usize, value: *mut Integer) -> Status {
    unsafe { get(c, "fmi2GetInteger", Type::Integer, vr, n, value, |v| v as Integer) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(c: Component, vr: *const ValueReference, n: usize, value: *mut Boolean) -> Status {
    unsafe { get(c, "fmi2GetBoolean", Type::Boolean, vr, n, value, |v| Boolean::from(v != 0.0)) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(c: Component, vr: *const ValueReference, n: usize, _value: *mut FmiString) -> Status {
    call(c, "fmi2GetString", mask::GET, |_| no_strings(unsafe { array(vr, n, "vr[]") }?))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(c: Component, vr: *const ValueReference, n: usize, value: *const Real) -> Status {
    unsafe { set(c, "fmi2SetReal", Type::Real, vr, n, value, |v| v) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(c: Component, vr: *const ValueReference, n: usize, value: *const Integer) -> Status {
    unsafe { set(c, "fmi2SetInteger", Type::Integer, vr, n, value, f64::from) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(c: Component, vr: *const ValueReference, n: usize, value: *const Boolean) -> Status {
    unsafe { set(c, "fmi2SetBoolean", Type::Boolean, vr, n, value, |v| f64::from(u8::from(v != FALSE))) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(c: Component, vr: *const ValueReference, n: usize, _value: *const FmiString) -> Status {
    call(c, "fmi2SetString", mask::SET, |_| no_strings(unsafe { array(vr, n, "vr[]") }?))
}

/// Neither model has String variables: any value reference is unknown.
fn no_strings(vrs: &[ValueReference]) -> Outcome {
    match vrs.first() {
        None => Ok(()),
        Some(vr) => Err(Failure::usage(format!("unknown value reference {vr}: the model has no String variables"))),
    }
}

/// The snapshot behind an `fmi2FMUstate` pointer.
type Snapshot = Box<dyn std::any::Any>;

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut FmuState) -> Status {
    call(c, "fmi2GetFMUstate", mask::ANY_LIVE, |comp| {
        // SAFETY: the importer passes a valid pointer to its FMUstate variable.
        let slot = unsafe { state.as_mut() }.ok_or_else(|| Failure::usage("FMUstate is NULL"))?;
        let snapshot = comp.slave.snapshot();
        // SAFETY: a non-null *FMUstate is one this library returned and has not freed.
        match unsafe { slot.cast::<Snapshot>().as_mut() } {
            Some(existing) => *existing = snapshot,
            None => *slot = Box::into_raw(Box::new(snapshot)).cast(),
        }
        Ok(())
    })
}

unsafe fn snapshot_ref<'a>(state: FmuState) -> Outcome<&'a Snapshot> {
    // SAFETY: a non-null FMUstate is one this library returned and has not freed.
    unsafe { state.cast::<Snapshot>().as_ref() }.ok_or_else(|| Failure::usage("FMUstate is NULL"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: FmuState) -> Status {
    call(c, "fmi2SetFMUstate", mask::ANY_LIVE, |comp| comp.slave.restore(&**unsafe { snapshot_ref(state) }?))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut FmuState) -> Status {
    call(c, "fmi2FreeFMUstate", mask::ANY_LIVE, |_| {
        // SAFETY: as in fmi2GetFMUstate.
        if let Some(slot) = unsafe { state.as_mut() } {
            if !slot.is_null() {
                // SAFETY: *slot came from Box::into_raw in fmi2GetFMUstate/fmi2DeSerializeFMUstate.
                drop(unsafe { Box::from_raw(slot.cast::<Snapshot>()) });
                *slot = ptr::null_mut();
            }
        }
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: Component, state: FmuState, size: *mut usize) -> Status {
    call(c, "fmi2SerializedFMUstateSize", mask::ANY_LIVE, |comp| {
        unsafe { snapshot_ref(state) }?;
        // SAFETY: the importer passes a valid pointer for the result.
        *unsafe { size.as_mut() }.ok_or_else(|| Failure::usage("size is NULL"))? = comp.slave.serialized_size();
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(c: Component, state: FmuState, bytes: *mut Byte, size: usize) -> Status {
    call(c, "fmi2SerializeFMUstate", mask::ANY_LIVE, |comp| {
        let encoded = comp.slave.serialize(&**unsafe { snapshot_ref(state) }?)?;
        if size != encoded.len() {
            return Err(Failure::usage(format!("size = {size}, but the serialized FMU state has {} bytes", encoded.len())));
        }
        let out = unsafe { array_mut(bytes.cast::<u8>(), size, "serializedState[]") }?;
        out.copy_from_slice(&encoded);
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: Component, bytes: *const Byte, size: usize, state: *mut FmuState) -> Status {
    call(c, "fmi2DeSerializeFMUstate", mask::ANY_LIVE, |comp| {
        let input = unsafe { array(bytes.cast::<u8>(), size, "serializedState[]") }?;
        // SAFETY: as in fmi2GetFMUstate.
        let slot = unsafe { state.as_mut() }.ok_or_else(|| Failure::usage("FMUstate is NULL"))?;
        let snapshot = comp.slave.deserialize(input)?;
        match unsafe { slot.cast::<Snapshot>().as_mut() } {
            Some(existing) => *existing = snapshot,
            None => *slot = Box::into_raw(Box::new(snapshot)).cast(),
        }
        Ok(())
    })
}

/// A capability the modelDescription does not declare.
fn unsupported(what: &str) -> Outcome {
    Err(Failure::usage(format!("not supported: {what} (see the capability flags in modelDescription.xml)")))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Component,
    _unknown: *const ValueReference,
    _n_unknown: usize,
    _known: *const ValueReference,
    _n_known: usize,
    _dv_known: *const Real,
    _dv_unknown: *mut Real,
) -> Status {
    call(c, "fmi2GetDirectionalDerivative", mask::GET, |_| unsupported("providesDirectionalDerivative is false"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(c: Component, _vr: *const ValueReference, _n: usize, _order: *const Integer, _value: *const Real) -> Status {
    call(c, "fmi2SetRealInputDerivatives", mask::SET, |_| unsupported("canInterpolateInputs is false"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(c: Component, _vr: *const ValueReference, _n: usize, _order: *const Integer, _value: *mut Real) -> Status {
    call(c, "fmi2GetRealOutputDerivatives", mask::GET, |_| unsupported("maxOutputDerivativeOrder is 0"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(c: Component, t: Real, h: Real, _no_set_fmu_state_prior: Boolean) -> Status {
    call(c, "fmi2DoStep", mask::DO_STEP, |comp| comp.slave.do_step(t, h))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> Status {
    call(c, "fmi2CancelStep", mask::STATUS, |_| unsupported("canRunAsynchronuously is false, no step is ever pending"))
}

/// A status kind the FMU has no value for: `fmi2Discard` as FMI 2.0 prescribes.
fn not_available(kind: c_int) -> Outcome {
    Err(Failure::discard(format!("status kind {kind} is not available for this function")))
}

/// A status getter that answers the one kind `answered`, read from the slave.
unsafe fn status_query<T>(c: Component, function: &'static str, kind: c_int, answered: c_int, value: *mut T, read: fn(&dyn Slave) -> T) -> Status {
    call(c, function, mask::STATUS, |comp| {
        if kind != answered {
            return not_available(kind);
        }
        // SAFETY: the importer passes a valid pointer for the result.
        *unsafe { value.as_mut() }.ok_or_else(|| Failure::usage("value is NULL"))? = read(&*comp.slave);
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: Component, kind: c_int, value: *mut Status) -> Status {
    unsafe { status_query(c, "fmi2GetStatus", kind, DO_STEP_STATUS, value, |s| s.last_step_status()) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut Real) -> Status {
    unsafe { status_query(c, "fmi2GetRealStatus", kind, LAST_SUCCESSFUL_TIME, value, |s| s.last_successful_time()) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: Component, kind: c_int, _value: *mut Integer) -> Status {
    call(c, "fmi2GetIntegerStatus", mask::STATUS, |_| not_available(kind))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut Boolean) -> Status {
    unsafe { status_query(c, "fmi2GetBooleanStatus", kind, TERMINATED, value, |s| if s.terminated() { TRUE } else { FALSE }) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(c: Component, kind: c_int, _value: *mut FmiString) -> Status {
    call(c, "fmi2GetStringStatus", mask::STATUS, |_| not_available(kind))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_fatal_and_the_instance_stays_fatal() {
        let guid = CString::new(guid::<Plant>()).unwrap();
        let callbacks = CallbackFunctions { logger: None, allocate_memory: None, free_memory: None, step_finished: None, component_environment: ptr::null_mut() };
        let c = unsafe { fmi2Instantiate(c"plant".as_ptr(), CO_SIMULATION, guid.as_ptr(), ptr::null(), &callbacks, 0, 0) };
        assert!(!c.is_null());
        let status = call(c, "fmi2Test", mask::ANY_LIVE, |_| panic!("boom"));
        assert_eq!(status, Status::Fatal);
        assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, Status::Fatal);
        assert_eq!(unsafe { fmi2Reset(c) }, Status::Fatal, "only fmi2FreeInstance is left");
        unsafe { fmi2FreeInstance(c) };
    }
}

#![allow(clippy::missing_safety_doc)] // the contract of every unsafe function here is the FMI calling convention

//! What both C APIs share: the handle behind an instance pointer (the importer's
//! logger and the [`Fmu`]), the one call wrapper (state-machine check,
//! `catch_unwind`, logging of every failure), checked views of the importer's
//! arrays and strings, FMU state boxes, and the models this library implements.

use std::any::{Any, TypeId};
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::{ptr, slice};

use crate::controller::FtcController;
use crate::instance::{Failure, Fmu, Instance, Interface, Outcome, State, Status, CALLS, LOG_CATEGORIES};
use crate::model::{instantiation_token, Model};
use crate::plant::Plant;
use crate::{fmi2, fmi3};

/// The importer's logger, in the form of its FMI version.
pub enum Logger {
    /// `fmi2CallbackLogger(env, instanceName, status, category, message, ...)`.
    Fmi2 { logger: Option<fmi2::CallbackLogger>, environment: *mut c_void, name: CString },
    /// `fmi3LogMessageCallback(env, status, category, message)`.
    Fmi3 { logger: Option<fmi3::LogMessageCallback>, environment: *mut c_void },
}

impl Logger {
    /// Sends `message` under log category `category`.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        let category = CString::new(category).expect("category names have no NUL");
        let text = CString::new(message.replace('\0', "\\0")).expect("NUL bytes were replaced");
        match self {
            // SAFETY: the logger was given by the importer for this instance; every
            // pointer is a valid NUL-terminated string for the duration of the call;
            // the FMI 2.0 message is a printf format, hence "%s" and the text as argument.
            Logger::Fmi2 { logger: Some(logger), environment, name } => unsafe {
                logger(
                    *environment,
                    name.as_ptr(),
                    fmi2::Status::from(status),
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    text.as_ptr(),
                )
            },
            // SAFETY: as above; the FMI 3.0 message is plain text.
            Logger::Fmi3 { logger: Some(logger), environment } => unsafe {
                logger(*environment, status as fmi3::Status, category.as_ptr(), text.as_ptr())
            },
            _ => {}
        }
    }
}

/// What an instance pointer (`fmi2Component`, `fmi3Instance`) points to.
pub struct Handle {
    pub logger: Logger,
    /// Enabled log categories, indexed like [`LOG_CATEGORIES`].
    pub logging: [bool; LOG_CATEGORIES.len()],
    pub fmu: Box<dyn Fmu>,
}

impl Handle {
    pub fn new(logger: Logger, logging_on: bool, fmu: Box<dyn Fmu>) -> Self {
        let mut logging = [true; LOG_CATEGORIES.len()];
        logging[CALLS] = logging_on;
        Handle { logger, logging, fmu }
    }

    fn log(&self, status: Status, category: usize, message: &str) {
        if self.logging[category] {
            self.logger.log(status, LOG_CATEGORIES[category].0, message);
        }
    }

    fn fail(&mut self, function: &str, failure: Failure) -> Status {
        let category = match failure.status {
            Status::Discard => 0,
            Status::Fatal => 2,
            _ => 1,
        };
        self.log(failure.status, category, &format!("{function}: {}", failure.message));
        if failure.status == Status::Fatal {
            self.fmu.set_state(State::Fatal);
        } else if failure.enters_error_state {
            self.fmu.set_state(State::Error);
        }
        failure.status
    }

    /// `fmi2SetDebugLogging` / `fmi3SetDebugLogging`: all categories when `names` is empty.
    pub fn set_debug_logging(&mut self, on: bool, names: &[*const c_char]) -> Outcome {
        if names.is_empty() {
            self.logging = [on; LOG_CATEGORIES.len()];
            return Ok(());
        }
        let mut indices = Vec::with_capacity(names.len());
        for &name in names {
            let name = unsafe { string(name) }.ok_or_else(|| Failure::usage("a category is NULL"))?;
            let index = LOG_CATEGORIES.iter().position(|(c, _)| *c == name);
            indices.push(index.ok_or_else(|| Failure::usage(format!("unknown log category \"{name}\"")))?);
        }
        for i in indices {
            self.logging[i] = on;
        }
        Ok(())
    }
}

pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `body` on the instance behind `c` when its state is in the mask `allowed`.
/// A null `c` is an Error, a Fatal instance answers Fatal, a panic becomes Fatal.
pub fn call(c: *mut c_void, function: &'static str, allowed: u32, body: impl FnOnce(&mut Handle) -> Outcome) -> Status {
    // SAFETY: a non-null `c` is a pointer returned by an instantiate function and not yet freed.
    let Some(handle) = (unsafe { c.cast::<Handle>().as_mut() }) else {
        return Status::Error;
    };
    let state = handle.fmu.state();
    if state == State::Fatal {
        return Status::Fatal;
    }
    if state as u32 & allowed == 0 {
        return handle.fail(function, Failure::usage(format!("illegal call in state {state:?}")));
    }
    match catch_unwind(AssertUnwindSafe(|| body(handle))) {
        Ok(Ok(())) => {
            handle.log(Status::Ok, CALLS, function);
            Status::Ok
        }
        Ok(Err(failure)) => handle.fail(function, failure),
        Err(payload) => {
            let failure = Failure {
                status: Status::Fatal,
                message: format!("internal error: {}", panic_message(&*payload)),
                enters_error_state: true,
            };
            handle.fail(function, failure)
        }
    }
}

/// Creates the handle of a new instance, or logs why not: an unknown token, a
/// panic. `describe` names the instance for the messages.
pub fn instantiate(interface: Interface, token: &str, logger: Logger, logging_on: bool, function: &str) -> *mut c_void {
    let result = catch_unwind(AssertUnwindSafe(|| {
        new_instance(token, interface).ok_or_else(|| {
            format!(
                "{function}: unknown instantiation token {token}; this binary implements UavPlant {} and FtcController {}",
                instantiation_token::<Plant>(),
                instantiation_token::<FtcController>()
            )
        })
    }));
    let message = match result {
        Ok(Ok(fmu)) => return Box::into_raw(Box::new(Handle::new(logger, logging_on, fmu))).cast(),
        Ok(Err(message)) => message,
        Err(payload) => format!("{function}: internal error: {}", panic_message(&*payload)),
    };
    logger.log(Status::Error, LOG_CATEGORIES[1].0, &message);
    ptr::null_mut()
}

fn new_instance(token: &str, interface: Interface) -> Option<Box<dyn Fmu>> {
    fn of<M: Model>(interface: Interface) -> Box<dyn Fmu> {
        Box::new(Instance::<M>::new(interface))
    }
    if token == instantiation_token::<Plant>() {
        Some(of::<Plant>(interface))
    } else if token == instantiation_token::<FtcController>() {
        Some(of::<FtcController>(interface))
    } else {
        None
    }
}

/// Frees what an instantiate function returned (null is ignored).
pub unsafe fn free(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: `c` came from Box::into_raw in `instantiate` and is freed once;
        // dropping plain Rust data cannot unwind into the caller.
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(c.cast::<Handle>()) }));
    }
}

/// `ptr[..n]`, or an error naming `what` when `ptr` is null and `n > 0`.
pub unsafe fn array<'a, T>(ptr: *const T, n: usize, what: &str) -> Outcome<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        Err(Failure::usage(format!("{what} is NULL but its length is {n}")))
    } else {
        // SAFETY: the importer passes `n` valid elements (FMI calling convention).
        Ok(unsafe { slice::from_raw_parts(ptr, n) })
    }
}

pub unsafe fn array_mut<'a, T>(ptr: *mut T, n: usize, what: &str) -> Outcome<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        Err(Failure::usage(format!("{what} is NULL but its length is {n}")))
    } else {
        // SAFETY: as for `array`, and the importer owns the buffer exclusively.
        Ok(unsafe { slice::from_raw_parts_mut(ptr, n) })
    }
}

/// Runs `body` on `given` converted to `f64`: in place when `T` is `f64`, else on the
/// stack for up to 32 values (a set call runs at every stage of an integrator).
pub fn converted<T: Copy + 'static>(
    given: &[T],
    convert: fn(T) -> f64,
    body: impl FnOnce(&[f64]) -> Outcome,
) -> Outcome {
    if let Some(values) = as_f64(given) {
        return body(values);
    }
    with_buffer(given.len(), |values| {
        for (v, &g) in values.iter_mut().zip(given) {
            *v = convert(g);
        }
        body(values)
    })
}

/// Runs `body` on an `f64` array as long as `out` and converts what it wrote into `out`:
/// in place when `T` is `f64`, else through a buffer as in [`converted`].
pub fn gathered<T: 'static>(out: &mut [T], convert: fn(f64) -> T, body: impl FnOnce(&mut [f64]) -> Outcome) -> Outcome {
    if let Some(values) = as_f64_mut(out) {
        return body(values);
    }
    with_buffer(out.len(), |values| {
        body(values)?;
        for (o, &v) in out.iter_mut().zip(values.iter()) {
            *o = convert(v);
        }
        Ok(())
    })
}

/// `given` itself when its elements are `f64` (the Real and Float64 calls).
fn as_f64<T: 'static>(given: &[T]) -> Option<&[f64]> {
    // SAFETY: T is f64, so the slice is one of f64.
    (TypeId::of::<T>() == TypeId::of::<f64>())
        .then(|| unsafe { slice::from_raw_parts(given.as_ptr().cast::<f64>(), given.len()) })
}

fn as_f64_mut<T: 'static>(out: &mut [T]) -> Option<&mut [f64]> {
    // SAFETY: as in `as_f64`.
    (TypeId::of::<T>() == TypeId::of::<f64>())
        .then(|| unsafe { slice::from_raw_parts_mut(out.as_mut_ptr().cast::<f64>(), out.len()) })
}

/// Runs `body` on `n` zeros, on the stack for up to 32.
fn with_buffer(n: usize, body: impl FnOnce(&mut [f64]) -> Outcome) -> Outcome {
    let mut buffer = [0.0; 32];
    let mut heap = Vec::new();
    let values = if n <= buffer.len() {
        &mut buffer[..n]
    } else {
        heap.resize(n, 0.0);
        &mut heap[..]
    };
    body(values)
}

/// The value behind an output pointer, or an error naming it.
pub unsafe fn out<'a, T>(ptr: *mut T, what: &str) -> Outcome<&'a mut T> {
    // SAFETY: the importer passes a valid pointer for the result, or NULL.
    unsafe { ptr.as_mut() }.ok_or_else(|| Failure::usage(format!("{what} is NULL")))
}

pub unsafe fn string(ptr: *const c_char) -> Option<String> {
    // SAFETY: a non-null FMI string is NUL-terminated.
    (!ptr.is_null()).then(|| unsafe { CStr::from_ptr(ptr) }.to_string_lossy().into_owned())
}

/// The snapshot behind an FMU state pointer.
type Snapshot = Box<dyn Any>;

/// Stores `snapshot` in the importer's FMU state variable, reusing a state this
/// library returned earlier.
pub unsafe fn store_snapshot(slot: *mut *mut c_void, snapshot: Snapshot) -> Outcome {
    // SAFETY: the importer passes a valid pointer to its FMU state variable.
    let slot = unsafe { slot.as_mut() }.ok_or_else(|| Failure::usage("FMUstate is NULL"))?;
    // SAFETY: a non-null *FMUstate is one this library returned and has not freed.
    match unsafe { slot.cast::<Snapshot>().as_mut() } {
        Some(existing) => *existing = snapshot,
        None => *slot = Box::into_raw(Box::new(snapshot)).cast(),
    }
    Ok(())
}

pub unsafe fn snapshot_ref<'a>(state: *mut c_void) -> Outcome<&'a dyn Any> {
    // SAFETY: a non-null FMU state is one this library returned and has not freed.
    unsafe { state.cast::<Snapshot>().as_ref() }.map(|b| &**b).ok_or_else(|| Failure::usage("FMUstate is NULL"))
}

/// Frees the FMU state in the importer's variable and sets it to NULL.
pub unsafe fn free_snapshot(slot: *mut *mut c_void) {
    // SAFETY: as in `store_snapshot`.
    if let Some(slot) = unsafe { slot.as_mut() } {
        if !slot.is_null() {
            // SAFETY: *slot came from Box::into_raw in `store_snapshot`.
            drop(unsafe { Box::from_raw(slot.cast::<Snapshot>()) });
            *slot = ptr::null_mut();
        }
    }
}

/// Serializes the snapshot `state` into `bytes[..size]`.
pub unsafe fn serialize_into(handle: &Handle, state: *mut c_void, bytes: *mut u8, size: usize) -> Outcome {
    let encoded = handle.fmu.serialize(unsafe { snapshot_ref(state) }?)?;
    if size != encoded.len() {
        return Err(Failure::usage(format!("size = {size}, but the serialized FMU state has {} bytes", encoded.len())));
    }
    unsafe { array_mut(bytes, size, "serializedState[]") }?.copy_from_slice(&encoded);
    Ok(())
}

/// A capability the model description does not declare.
pub fn unsupported(what: &str) -> Outcome {
    Err(Failure::usage(format!("not supported: {what} (see the capability flags in modelDescription.xml)")))
}

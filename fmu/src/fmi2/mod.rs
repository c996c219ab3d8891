//! FMI 2.0: the C types of the headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`),
//! written by hand for the x86_64/aarch64 Linux ABI and checked at compile time, and
//! the exported C API ([`export`]) for Model Exchange and Co-Simulation.

pub mod export;

use std::ffi::{c_char, c_int, c_uint, c_void};
use std::mem::{align_of, offset_of, size_of};

pub type Component = *mut c_void;
pub type ComponentEnvironment = *mut c_void;
pub type FmuState = *mut c_void;
pub type ValueReference = c_uint;
pub type Real = f64;
pub type Integer = c_int;
pub type Boolean = c_int;
pub type FmiString = *const c_char;
pub type Byte = c_char;

pub const TRUE: Boolean = 1;
pub const FALSE: Boolean = 0;

/// `fmi2TypesPlatform` and `fmi2Version` as the importer compares them.
pub const TYPES_PLATFORM: &std::ffi::CStr = c"default";
pub const VERSION: &std::ffi::CStr = c"2.0";

/// `fmi2Status`. Only ever returned to the importer; values received from it
/// (`fmi2StatusKind`, `fmi2Type`) are taken as `c_int` and checked.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

impl From<crate::instance::Status> for Status {
    fn from(status: crate::instance::Status) -> Self {
        use crate::instance::Status as S;
        match status {
            S::Ok => Status::Ok,
            S::Warning => Status::Warning,
            S::Discard => Status::Discard,
            S::Error => Status::Error,
            S::Fatal => Status::Fatal,
        }
    }
}

/// `fmi2Type`: `fmi2ModelExchange` = 0, `fmi2CoSimulation` = 1.
pub const MODEL_EXCHANGE: c_int = 0;
pub const CO_SIMULATION: c_int = 1;

/// `fmi2EventInfo`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct EventInfo {
    pub new_discrete_states_needed: Boolean,
    pub terminate_simulation: Boolean,
    pub nominals_of_continuous_states_changed: Boolean,
    pub values_of_continuous_states_changed: Boolean,
    pub next_event_time_defined: Boolean,
    pub next_event_time: Real,
}

/// `fmi2StatusKind`.
pub const DO_STEP_STATUS: c_int = 0;
pub const PENDING_STATUS: c_int = 1;
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
pub const TERMINATED: c_int = 3;

/// `fmi2CallbackLogger`: `(env, instanceName, status, category, message, ...)`,
/// a C-variadic function; `message` is a printf format.
pub type CallbackLogger = unsafe extern "C" fn(ComponentEnvironment, FmiString, Status, FmiString, FmiString, ...);
pub type CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
pub type CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
pub type StepFinished = unsafe extern "C" fn(ComponentEnvironment, Status);

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: Option<CallbackLogger>,
    pub allocate_memory: Option<CallbackAllocateMemory>,
    pub free_memory: Option<CallbackFreeMemory>,
    pub step_finished: Option<StepFinished>,
    pub component_environment: ComponentEnvironment,
}

// The layout every FMI 2.0 importer compiles against on a 64-bit platform.
const _: () = {
    assert!(size_of::<Status>() == size_of::<c_int>());
    assert!(size_of::<Boolean>() == 4 && size_of::<Integer>() == 4 && size_of::<ValueReference>() == 4);
    assert!(size_of::<Option<CallbackLogger>>() == size_of::<*const c_void>());
    assert!(size_of::<CallbackFunctions>() == 5 * size_of::<*const c_void>());
    assert!(align_of::<CallbackFunctions>() == align_of::<*const c_void>());
    assert!(offset_of!(CallbackFunctions, logger) == 0);
    assert!(offset_of!(CallbackFunctions, allocate_memory) == 8);
    assert!(offset_of!(CallbackFunctions, free_memory) == 16);
    assert!(offset_of!(CallbackFunctions, step_finished) == 24);
    assert!(offset_of!(CallbackFunctions, component_environment) == 32);
    assert!(size_of::<EventInfo>() == 32 && offset_of!(EventInfo, next_event_time) == 24);
};

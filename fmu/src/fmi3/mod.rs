//! FMI 3.0: the C types of the headers (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`),
//! written by hand for the x86_64/aarch64 Linux ABI and checked at compile time, and
//! the exported C API ([`export`]) for Model Exchange and Co-Simulation.

pub mod export;

use std::ffi::{c_char, c_int, c_void};
use std::mem::size_of;

pub type Instance = *mut c_void;
pub type InstanceEnvironment = *mut c_void;
pub type FmuState = *mut c_void;
pub type ValueReference = u32;
pub type Float64 = f64;
pub type Int32 = i32;
/// `fmi3Boolean` is C `bool`.
pub type Boolean = bool;
pub type FmiString = *const c_char;
pub type Byte = u8;
/// `fmi3Status`: the codes of [`crate::instance::Status`].
pub type Status = c_int;

pub const OK: Status = 0;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;

/// `fmi3Version` as the importer compares it.
pub const VERSION: &std::ffi::CStr = c"3.0";

/// `fmi3LogMessageCallback(instanceEnvironment, status, category, message)`.
pub type LogMessageCallback = unsafe extern "C" fn(InstanceEnvironment, Status, FmiString, FmiString);
/// `fmi3IntermediateUpdateCallback`: never called (`providesIntermediateUpdate` is false).
pub type IntermediateUpdateCallback = *const c_void;

// The layout every FMI 3.0 importer compiles against on a 64-bit platform.
const _: () = {
    assert!(size_of::<Boolean>() == 1 && size_of::<Status>() == 4 && size_of::<ValueReference>() == 4);
    assert!(size_of::<Option<LogMessageCallback>>() == size_of::<*const c_void>());
};

//! FMUs of Zhou & Xu (2015) from one shared library, each as FMI 2.0 and FMI 3.0,
//! Model Exchange and Co-Simulation:
//!
//! - `UavPlant` ([`plant`]): the 3-DOF UAV of eq. (25)-(26) with LOE faults (eq. 2);
//! - `FtcController` ([`controller`]): auxiliary system (eq. 8-11) and
//!   reconfigurable controller (eq. 17-21), or the baseline.
//!
//! Both are thin wrappers around the units of [`ftc::cosim`], so an FMI master
//! computes the same numbers as `ftc simulate` (sampled for Co-Simulation,
//! continuous for Model Exchange). Layers, each importing only those below it:
//! [`variables`] (the tables), [`model`] (the version-neutral model interface),
//! [`instance`] (state machine, values, snapshots), [`glue`] (what both C APIs
//! share), [`fmi2::export`] and [`fmi3::export`] (one C API per FMI version).
//! This crate is the FMUs' binary and nothing else: the model descriptions, the
//! archives and the closed-loop files are written by the packager (`fmu/packager`,
//! package `ftc-fmu`) from the tables here.

pub mod controller;
pub mod fmi2;
pub mod fmi3;
pub mod glue;
pub mod instance;
pub mod model;
pub mod plant;
pub mod variables;

pub use controller::FtcController;
pub use model::Model;
pub use plant::Plant;

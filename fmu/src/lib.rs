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
//! share), [`fmi2::export`] and [`fmi3::export`] (one C API per FMI version),
//! [`description`] (both `modelDescription.xml` from the tables) and [`package`]
//! (the `.fmu` archives).
//! The closed loop as one file: [`system`] (components, connections, designs),
//! [`ssp`] (`ClosedLoop.ssp`), [`osp`] (`osp/OspSystemStructure.xml`); [`compat`]
//! writes the cross-check artifacts (`compat/`).

pub mod compat;
pub mod controller;
pub mod description;
pub mod fmi2;
pub mod fmi3;
pub mod glue;
pub mod instance;
pub mod model;
pub mod osp;
pub mod package;
pub mod plant;
pub mod ssp;
pub mod system;
pub mod variables;

pub use controller::FtcController;
pub use model::Model;
pub use plant::Plant;

//! FMI 2.0 Co-Simulation FMUs of Zhou & Xu (2015) from one shared library:
//!
//! - `UavPlant` ([`plant`]): the 3-DOF UAV of eq. (25)-(26) with LOE faults (eq. 2);
//! - `FtcController` ([`controller`]): auxiliary system (eq. 8-11) and
//!   reconfigurable controller (eq. 17-21), or the baseline.
//!
//! Both are thin wrappers around the sampled-mode units of [`ftc::cosim`], so an
//! FMI master computes the same numbers as `ftc simulate --mode sampled`.
//! [`export`] is the C API, [`instance`] the state machine and value store shared
//! by both models, [`description`] generates `modelDescription.xml` from the
//! variable tables ([`variables`]) and [`package`] writes the `.fmu` archives.
//! The closed loop as one file: [`system`] (components, connections, designs),
//! [`ssp`] (`ClosedLoop.ssp`), [`osp`] (`osp/OspSystemStructure.xml`); [`compat`]
//! writes the cross-check artifacts (`compat/`).

pub mod compat;
pub mod controller;
pub mod description;
pub mod export;
pub mod fmi2;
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

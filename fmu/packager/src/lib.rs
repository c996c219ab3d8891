//! The packager of the FMUs: [`description`] (both `modelDescription.xml` from the
//! runtime's variable tables) and [`package`] (the `.fmu` archives around the runtime's
//! shared library, one binary per platform). The closed loop as one file: [`system`]
//! (components, connections, designs), [`ssp`] (`ClosedLoop.ssp`), [`osp`]
//! (`osp/OspSystemStructure.xml`); [`cross_check`] writes the cross-check artifacts (`compat/`);
//! [`universal`] merges the two macOS builds for FMI 2.0's one `darwin64` folder.

pub mod cross_check;
pub mod description;
pub mod osp;
pub mod package;
pub mod ssp;
pub mod system;
pub mod universal;

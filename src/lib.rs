//! Robust fault-tolerant control for non-affine plants after Zhou & Xu (2015),
//! "Robust fault-tolerant control for a class of nonlinear nonaffine-in-control
//! systems", WSEAS Trans. Systems and Control 10.
//!
//! Three layers, each importing only those before it: [`model`] (the plant, the auxiliary
//! system, the controllers), [`documents`] (what a scenario says), [`simulation`] (running
//! it, and what a run returns); then, behind features, [`arrow`], [`campaign`],
//! [`benchmark`], [`figures`] and the CLI. The modules:
//!
//! - [`channels`]: the plant's channels named once (states V, gamma, chi; actuators T, n, mu);
//! - [`plant`]: the non-affine plant class (eq. 1-4) with Jacobians by automatic differentiation;
//! - [`uav`]: the 3-DOF point-mass aircraft of Section 4 (eq. 25-26);
//! - [`equations`], [`plant_document`]: a plant of the class written as equations, and its document;
//! - [`observer`]: the adaptive sliding-mode auxiliary system (eq. 8-11, Remark 1);
//! - [`controller`]: the reconfigurable controller (eq. 17-21) and the baseline;
//! - [`design`]: the paper's design and the robust one beside it (gains, limits);
//! - [`reference`](mod@reference): the reference models (eq. 5, Section 4); [`governor`]: the reference governor
//!   that bounds their commands to what the damaged aircraft delivers;
//! - [`signal`], [`scenario`]: scenario types and their validation; [`preset`], [`document`]:
//!   named scenarios and the document layer (a document merged over its preset);
//! - [`cosim`]: the plant and the controller as co-simulation units;
//! - [`engine`]: the closed loop in continuous and sampled semantics;
//! - [`math`]: the transcendental functions the model calls, the same bits on every target;
//! - [`rk4`], [`dopri5`], [`dop853`], [`rosenbrock`], [`exponential`]: its integrators (fixed
//!   step; error-controlled with dense output, of order 5 and 8; linearly implicit for the
//!   stiff loop; exponential, the stiff linear modes exactly), [`adaptive`]: the
//!   error-controlled driver of the last four;
//! - [`campaign`]: seeded fault campaigns over many variations of a scenario;
//! - [`benchmark`]: the benchmark suite, its scorecard and reports;
//! - [`noise`]: seeded measurement noise and bias;
//! - [`faults`]: stuck actuators, actuator and sensor biases (beyond eq. 2);
//! - [`fdi`]: fault detection and isolation flags from the LOE estimates;
//! - [`metrics`], [`result`]: what a run returns ([`mission`]: the mission's reference response); [`arrow`]: results as Arrow IPC streams.
//! - [`figures`]: SVG figures of results (tracking, estimates, controls, comparison).

#![warn(missing_docs)]

#[cfg(feature = "arrow")]
pub mod arrow;
#[cfg(feature = "figures")]
pub mod benchmark;
#[cfg(feature = "campaign")]
pub mod campaign;
pub mod documents;
#[cfg(feature = "figures")]
pub mod figures;
pub mod model;
pub mod simulation;

// Each module by its short path too (`ftc::plant`, `ftc::scenario`): the folders show the
// layers, the paths stay those other crates use.
pub use documents::{document, error, faults, noise, plant_document, plants, preset, scenario, scenario_plant, signal};
pub use model::{channels, controller, design, equations, fdi, gains, governor, math, observer};
pub use model::{plant, quadrotor, reference, uav};
pub use simulation::{adaptive, cosim, dop853, dopri5, engine, exponential, metrics, mission, result, rk4, rosenbrock};

pub use controller::ControllerKind;
pub use design::Design;
pub use engine::simulate;
pub use error::{Divergence, ValidationError};
pub use result::{SimResult, Status};
pub use scenario::{Mode, Scenario};

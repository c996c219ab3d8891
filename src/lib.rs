//! Robust fault-tolerant control for non-affine plants after Zhou & Xu (2015),
//! "Robust fault-tolerant control for a class of nonlinear nonaffine-in-control
//! systems", WSEAS Trans. Systems and Control 10.
//!
//! - [`channels`]: the plant's channels named once (states V, gamma, chi; actuators T, n, mu);
//! - [`plant`]: the non-affine plant class (eq. 1-4) with Jacobians by automatic differentiation;
//! - [`uav`]: the 3-DOF point-mass aircraft of Section 4 (eq. 25-26);
//! - [`observer`]: the adaptive sliding-mode auxiliary system (eq. 8-11, Remark 1);
//! - [`controller`]: the reconfigurable controller (eq. 17-21) and the baseline;
//! - [`design`]: the paper's design and the robust one beside it (gains, limits);
//! - [`reference`]: the reference models (eq. 5, Section 4); [`governor`]: the reference governor
//!   that bounds their commands to what the damaged aircraft delivers;
//! - [`signal`], [`scenario`]: scenario types and their validation; [`preset`], [`document`]:
//!   named scenarios and the document layer (a document merged over its preset);
//! - [`cosim`]: the plant and the controller as co-simulation units;
//! - [`engine`]: the closed loop in continuous and sampled semantics;
//! - [`math`]: the transcendental functions the model calls, the same bits on every target;
//! - [`rk4`], [`dopri5`], [`rosenbrock`]: its integrators (fixed step; error-controlled with
//!   dense output; linearly implicit for the stiff loop);
//! - [`campaign`]: seeded fault campaigns over many variations of a scenario;
//! - [`benchmark`]: the benchmark suite, its scorecard and reports;
//! - [`noise`]: seeded measurement noise and bias;
//! - [`faults`]: stuck actuators, actuator and sensor biases (beyond eq. 2);
//! - [`fdi`]: fault detection and isolation flags from the LOE estimates;
//! - [`metrics`], [`result`]: what a run returns ([`mission`]: the mission's reference response); [`arrow`]: results as Arrow IPC streams.
//! - [`figures`]: SVG figures of results (tracking, estimates, controls, comparison).

#[cfg(feature = "arrow")]
pub mod arrow;
#[cfg(feature = "figures")]
pub mod benchmark;
#[cfg(feature = "campaign")]
pub mod campaign;
pub mod channels;
pub mod controller;
pub mod cosim;
pub mod design;
pub mod document;
pub mod dopri5;
pub mod engine;
pub mod error;
pub mod faults;
pub mod fdi;
#[cfg(feature = "figures")]
pub mod figures;
pub mod gains;
pub mod governor;
pub mod math;
pub mod metrics;
pub mod mission;
pub mod noise;
pub mod observer;
pub mod plant;
pub mod preset;
pub mod reference;
pub mod result;
pub mod rk4;
pub mod rosenbrock;
pub mod scenario;
pub mod signal;
pub mod uav;

pub use controller::ControllerKind;
pub use design::Design;
pub use engine::simulate;
pub use error::{Divergence, ValidationError};
pub use result::{SimResult, Status};
pub use scenario::{Mode, Scenario};

//! Running a scenario: the co-simulation units, the closed loop in continuous and sampled
//! semantics, its integrators, the mission's reference response, and what a run returns
//! (metrics, result). Imports the model and the documents.

pub mod adaptive;
pub mod cosim;
pub mod dop853;
pub mod dopri5;
pub mod engine;
pub mod exponential;
pub mod metrics;
pub mod mission;
pub mod result;
pub mod rk4;
pub mod rosenbrock;

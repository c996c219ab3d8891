//! The benchmark suite: a fixed, versioned set of named fault cases, each a seeded
//! campaign ([`crate::campaign`]), that any controller is scored on.
//!
//! - [`suite`]: the suite document (`benchmarks/suite-v2.json`; version 1 kept as `suite-v1.json`) and the designs it scores;
//! - [`flight`]: one case flown as the FMI wiring flies it (every exogenous input sampled
//!   at the communication points and held), recorded on the communication grid;
//! - [`scorecard`]: the metrics of a flight and of a case (success rate, tracking, LOE
//!   estimation eq. 8-11, fault detection and isolation, recovery, saturation, smallest
//!   effectiveness flown);
//! - [`exchange`]: flight inputs and recorded flights as Arrow IPC streams, for FMU harnesses;
//!   [`harness`]: the files a harness and the core exchange in a directory, and the report's;
//! - [`report`]: the scorecard of each design per case (`report.json`); [`page`]: the same
//!   as `report.md` and a self-contained `report.html`.
//!
//! The core's flights and an FMU harness's flights (`ftc-score` of the Python package) go through the
//! same [`scorecard`], so the two reports of one controller agree to rounding.

pub mod exchange;
pub mod flight;
pub mod harness;
pub mod page;
pub mod report;
pub mod scorecard;
pub mod suite;

pub use flight::{fly, CaseInputs, Flight};
pub use report::{commit, count_flights, flights_of, fly_design, score_design, DesignReport, Report};
pub use scorecard::{score_flight, CaseScore, EventTimes, FdiScore, FlightScore, FAULT_THRESHOLD};
pub use suite::{BenchDesign, Suite, SuiteCase, SUITE};

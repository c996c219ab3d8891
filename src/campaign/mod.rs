//! Fault campaigns: one base scenario, many variations of it, run in parallel.
//!
//! A campaign answers "over which faults does the FTC design hold, and where does
//! it break": each variation points (RFC 6901 JSON Pointer) into the complete
//! scenario document and gives a grid of values or a distribution. Grid variations
//! combine as a Cartesian product; random ones are drawn `samples` times per grid
//! point from a stream seeded by `(seed, case index)`, so every case is
//! reproducible from the campaign and its index alone.

mod aggregate;
mod budget;
mod csv;
mod plan;
mod run;
mod shard;
mod spec;
mod table;

pub use aggregate::{
    badness, channel_name, channels, metric_channels, p95_rank, Aggregates, CompensatedSum, Statistic, Tally, CHANNELS,
    WORST_CASES,
};
pub use budget::{costliest_case, steps};
pub use csv::write_csv;
pub use plan::{CampaignPlan, Case, PlanLimits};
pub use run::{run, run_case, CaseOutcome, CaseStatus};
pub use shard::Shard;
pub use spec::{plant_of, CampaignSpec, Distribution, Normal, Paths, StateBounds, Success, Variation};
pub use table::{case_table, Column};

/// Most cases one campaign may have on one machine ([`PlanLimits::default`]).
pub const MAX_CASES: usize = 10_000;
/// Most integration steps, summed over the cases, one campaign may take on one machine.
pub const MAX_TOTAL_STEPS: f64 = 1e9;

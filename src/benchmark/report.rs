//! The benchmark report: the scorecard of each design per case, as `report.json` (its
//! Markdown table and HTML page are [`super::page`]).
//!
//! A report holds no timing, so flying the same suite twice writes the same bytes.

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::flight::{fly, CaseInputs, Flight};
use super::scorecard::{score_flight, CaseScore, FlightScore};
use super::suite::{BenchDesign, Suite, SuiteCase};
use crate::error::ValidationError;

/// The report of one suite run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Report {
    /// The suite's version (`ftc-benchmark/2`).
    pub suite: String,
    /// The commit of the code that flew it (`git describe --always --dirty` at run time).
    pub commit: String,
    /// The cores of the machine.
    pub cores: usize,
    /// Whether this is the reduced suite (the first flights of each case only).
    pub reduced: bool,
    /// The cases in suite order.
    pub case_names: Vec<String>,
    /// The scorecard of each design (or controller FMU), by name.
    pub designs: BTreeMap<String, DesignReport>,
}

/// The scorecard of one design: each case, and the headline over all of them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct DesignReport {
    /// Successful flights over all flights of the suite.
    pub success_rate: f64,
    /// Flights over all cases.
    pub flights: usize,
    /// Successful flights over all cases.
    pub successes: usize,
    /// Cases with every flight successful.
    pub cases_passed: usize,
    /// The score of each case, by name.
    pub cases: BTreeMap<String, CaseScore>,
}

impl DesignReport {
    /// The report of the scored cases `(name, score)`.
    pub fn of(cases: Vec<(String, CaseScore)>) -> Self {
        let flights = cases.iter().map(|(_, c)| c.flights).sum::<usize>();
        let successes = cases.iter().map(|(_, c)| c.successes).sum::<usize>();
        Self {
            success_rate: if flights == 0 { 0.0 } else { successes as f64 / flights as f64 },
            flights,
            successes,
            cases_passed: cases.iter().filter(|(_, c)| c.success_rate == 1.0).count(),
            cases: cases.into_iter().collect(),
        }
    }
}

/// One flight to fly or to score: case, campaign index and the flown scenario.
struct Job<'a> {
    case: &'a SuiteCase,
    index: usize,
    scenario: crate::Scenario,
}

fn jobs<'a>(
    suite: &Suite,
    cases: &[&'a SuiteCase],
    design: BenchDesign,
    reduced: bool,
) -> Result<Vec<Job<'a>>, ValidationError> {
    let mut jobs = Vec::new();
    for case in cases {
        let plan = suite.plan(case, design)?;
        for index in case.indices(&plan, reduced) {
            let scenario = plan
                .case(index)
                .scenario
                .map_err(|e| ValidationError::new(&format!("/{}/{index}{}", case.name, e.field), e.message))?;
            jobs.push(Job { case, index, scenario });
        }
    }
    Ok(jobs)
}

fn by_case(cases: &[&SuiteCase], jobs: &[Job], scores: Vec<FlightScore>) -> DesignReport {
    let mut scores = jobs.iter().zip(scores).peekable();
    let mut scored = Vec::new();
    for case in cases {
        let mut flights = Vec::new();
        while let Some((_, score)) = scores.next_if(|(job, _)| job.case.name == case.name) {
            flights.push(score);
        }
        scored.push((case.name.clone(), CaseScore::of(&flights)));
    }
    DesignReport::of(scored)
}

/// Every flight `(case name, campaign index, scenario)` of `cases` under `design`: what a
/// harness flies (the scenario's controller and gains are `design`'s, its inputs the case's).
pub fn flights_of(
    suite: &Suite,
    cases: &[&SuiteCase],
    design: BenchDesign,
    reduced: bool,
) -> Result<Vec<(String, usize, crate::Scenario)>, ValidationError> {
    Ok(jobs(suite, cases, design, reduced)?.into_iter().map(|j| (j.case.name.clone(), j.index, j.scenario)).collect())
}

/// Flies `cases` of the suite with `design` on `threads` threads (all cores when `None`),
/// calling `on_flight` after each flight.
pub fn fly_design(
    suite: &Suite,
    cases: &[&SuiteCase],
    design: BenchDesign,
    reduced: bool,
    threads: Option<usize>,
    on_flight: impl Fn() + Sync,
) -> Result<DesignReport, ValidationError> {
    let jobs = jobs(suite, cases, design, reduced)?;
    let scores = fly_jobs(&jobs, threads, &on_flight, &|| false).expect("never stopped");
    Ok(by_case(cases, &jobs, scores))
}

/// The scores of `jobs` flown on `threads` threads, or none when `stopped()` turned true
/// before every flight had started.
fn fly_jobs(
    jobs: &[Job],
    threads: Option<usize>,
    on_flight: &(dyn Fn() + Sync),
    stopped: &(dyn Fn() -> bool + Sync),
) -> Option<Vec<FlightScore>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .thread_name(|i| format!("ftc-benchmark-{i}"))
        .build()
        .expect("a thread pool");
    pool.install(|| {
        jobs.par_iter()
            .with_max_len(1)
            .map(|job| {
                if stopped() {
                    return None;
                }
                let flight = fly(&job.scenario, &CaseInputs::of(&job.scenario));
                let score = score_flight(&job.scenario, &flight, &job.case.campaign.success);
                on_flight();
                Some(score)
            })
            .collect()
    })
}

/// How many flights [`Report::fly`] flies.
pub fn count_flights(
    suite: &Suite,
    cases: &[&SuiteCase],
    designs: &[BenchDesign],
    reduced: bool,
) -> Result<usize, ValidationError> {
    designs.iter().map(|d| jobs(suite, cases, *d, reduced).map(|j| j.len())).sum()
}

/// The commit of the working directory's repository at run time
/// (`git describe --always --dirty --abbrev=12`; `unknown` outside one).
pub fn commit() -> String {
    std::process::Command::new("git")
        .args(["describe", "--always", "--dirty", "--abbrev=12"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_owned())
        .unwrap_or_else(|| "unknown".to_owned())
}

/// Scores flights a harness flew (`flight(case, index)` gives the recorded flight of
/// the case's flight `index`, or why there is none), on the inputs of [`flights_of`].
pub fn score_design(
    suite: &Suite,
    cases: &[&SuiteCase],
    reduced: bool,
    mut flight: impl FnMut(&str, usize) -> Result<Flight, String>,
) -> Result<DesignReport, String> {
    let jobs = jobs(suite, cases, BenchDesign::Paper, reduced).map_err(|e| e.to_string())?;
    let mut scores = Vec::with_capacity(jobs.len());
    for job in &jobs {
        let flown = flight(&job.case.name, job.index)?;
        scores.push(score_flight(&job.scenario, &flown, &job.case.campaign.success));
    }
    Ok(by_case(cases, &jobs, scores))
}

impl Report {
    /// Flies `designs` on `cases` of the suite (on `threads` threads, all cores when
    /// `None`; `on_flight` after each flight) and reports them, with the [`commit`] and
    /// the machine's cores; none when `stopped()` turned true before every flight had started.
    pub fn fly(
        suite: &Suite,
        cases: &[&SuiteCase],
        designs: &[BenchDesign],
        reduced: bool,
        threads: Option<usize>,
        on_flight: &(dyn Fn() + Sync),
        stopped: &(dyn Fn() -> bool + Sync),
    ) -> Result<Option<Self>, ValidationError> {
        let mut reports = BTreeMap::new();
        for &design in designs {
            let jobs = jobs(suite, cases, design, reduced)?;
            let Some(scores) = fly_jobs(&jobs, threads, on_flight, stopped) else {
                return Ok(None);
            };
            reports.insert(design.name().to_owned(), by_case(cases, &jobs, scores));
        }
        Ok(Some(Self::of(suite, cases, reduced, reports)))
    }

    /// The report of `designs` scored on `cases` of the suite.
    pub fn of(suite: &Suite, cases: &[&SuiteCase], reduced: bool, designs: BTreeMap<String, DesignReport>) -> Self {
        Self {
            suite: suite.suite.clone(),
            commit: commit(),
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            reduced,
            case_names: cases.iter().map(|c| c.name.clone()).collect(),
            designs,
        }
    }
}

//! The files an FMU harness and the core exchange in a directory (`ftc benchmark
//! --inputs` / `--flights`, and the Python package's `ftc.benchmark`): the flights to fly
//! (`flights.json`, `inputs/CASE-INDEX.arrows`), the flights flown (`CASE-INDEX.arrows`),
//! and the report (`report.json`, `report.md`, `report.html`).

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::{json, Value};

use super::exchange;
use super::flight::CaseInputs;
use super::report::{flights_of, score_design, Report};
use super::suite::{BenchDesign, Suite, SuiteCase};

/// The file of flight `index` of `case`, among the inputs and among the flights flown.
pub fn flight_file(case: &str, index: usize) -> String {
    format!("{case}-{index}.arrows")
}

fn write(path: &Path, contents: impl AsRef<[u8]>) -> Result<(), String> {
    std::fs::write(path, contents).map_err(|e| format!("writing {}: {e}", path.display()))
}

fn create_dir(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("creating {}: {e}", dir.display()))
}

/// Writes `dir/flights.json` (what to fly: case, index, files, timing, plant settings,
/// the actuators' stuck times) and the inputs of every flight in `dir/inputs`; returns
/// the manifest.
pub fn write_inputs(suite: &Suite, cases: &[&SuiteCase], reduced: bool, dir: &Path) -> Result<Value, String> {
    let inputs = dir.join("inputs");
    create_dir(&inputs)?;
    let flights = flights_of(suite, cases, BenchDesign::Paper, reduced).map_err(|e| format!("invalid suite: {e}"))?;
    let mut manifest = Vec::with_capacity(flights.len());
    for (case, index, scenario) in &flights {
        let file = flight_file(case, *index);
        let path = inputs.join(&file);
        let out = std::fs::File::create(&path).map_err(|e| format!("creating {}: {e}", path.display()))?;
        exchange::write_inputs(&CaseInputs::of(scenario), std::io::BufWriter::new(out))?;
        let faults = &scenario.actuator_faults;
        manifest.push(json!({
            "case": case, "index": index, "inputs": format!("inputs/{file}"), "flight": file,
            "duration": scenario.duration, "comm_step": scenario.comm_step, "step": scenario.step,
            "initial": scenario.initial, "saturate": scenario.plant.saturates(),
            "stuck_at": {"T": faults.t.stuck_at, "n": faults.n.stuck_at, "mu": faults.mu.stuck_at},
        }));
    }
    let doc = json!({"suite": suite.suite, "reduced": reduced, "flights": manifest});
    write(&dir.join("flights.json"), serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())? + "\n")?;
    Ok(doc)
}

/// The report of the flights a harness flew (`dir/CASE-INDEX.arrows`), scored as the
/// controller `name`.
pub fn score_flights(
    suite: &Suite,
    cases: &[&SuiteCase],
    reduced: bool,
    dir: &Path,
    name: &str,
) -> Result<Report, String> {
    let read = |case: &str, index: usize| {
        let path = dir.join(flight_file(case, index));
        let file = std::fs::File::open(&path).map_err(|e| format!("reading {}: {e}", path.display()))?;
        exchange::read_flight(std::io::BufReader::new(file)).map_err(|e| format!("{}: {e}", path.display()))
    };
    let scored = score_design(suite, cases, reduced, read)?;
    Ok(Report::of(suite, cases, reduced, BTreeMap::from([(name.to_owned(), scored)])))
}

impl Report {
    /// Writes `dir/report.json`, `dir/report.md` and `dir/report.html`.
    pub fn write_files(&self, suite: &Suite, dir: &Path) -> Result<(), String> {
        create_dir(dir)?;
        let json = serde_json::to_string_pretty(self).map_err(|e| e.to_string())?;
        write(&dir.join("report.json"), json + "\n")?;
        write(&dir.join("report.md"), self.markdown())?;
        write(&dir.join("report.html"), self.html(suite).map_err(|e| e.to_string())?)
    }
}

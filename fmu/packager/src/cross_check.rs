//! Compatibility artifacts of the FMI cross-check rules ("Compatibility
//! information" of the FMI standard's CONTRIBUTING; layout and file rules of
//! modelica/fmi-cross-check): for every FMU,
//! `compat/2.0/cs/linux64/ftc-fmu/<version>/<Model>/` holds the FMU, `<Model>_in.csv`
//! (its inputs), `<Model>_ref.csv` (its reference result), `<Model>_ref.opt`
//! (StartTime, StopTime, StepSize, RelTol) and `ReadMe.md`.
//!
//! The inputs are the paper's closed loop of the two FMUs' glue layers
//! ([`Instance`]) under a Jacobi master at 1 ms (libcosim's ordering, which is also
//! how a fixed-step importer replays one unit on a table): every input at every
//! communication point, for the first [`DURATION`] seconds (the rules' 1 MB per
//! file allows no more at 1 ms with the plant's 15 inputs; the thrust fault starts at 10 s). The inputs no
//! connection feeds stay at their start values (`scenario` = 1: the paper's
//! faults, disturbance and references built in). The reference is the unit replayed on its
//! table the way fmpy's `simulate_fmu` drives it: inputs interpolated linearly at
//! t_k and set, `fmi2DoStep` over [`system::STEP_SIZE`], outputs read at t_k+1;
//! this reproduces the closed loop exactly, so the reference is the closed loop's
//! trajectory. At most [`MAX_REFERENCE_VARIABLES`] outputs are recorded, the
//! first ones in value-reference order, every [`REFERENCE_INTERVAL`].

use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

use crate::package::Platform;
use crate::system::{self, Component};
use ftc_fmu::instance::{Failure, Fmu, Instance, Interface};
use ftc_fmu::model::Model;
use ftc_fmu::variables::{Causality, Type, Variable};
use ftc_fmu::{FtcController, Plant};

const VERSION: &str = env!("CARGO_PKG_VERSION");
/// The cross-check rules' limit on the variables of a reference result.
pub const MAX_REFERENCE_VARIABLES: usize = 10;
/// Length of the experiment (s): the input tables hold every 1 ms step.
pub const DURATION: f64 = 11.0;
/// Spacing of the rows of `_ref.csv` (s).
pub const REFERENCE_INTERVAL: f64 = 0.01;
/// Relative tolerance of the comparison, relative to each signal's largest
/// magnitude over the run (`_ref.opt`).
pub const REL_TOL: f64 = 1e-4;

/// The FMI 2.0 platform folder of this machine, where the results computed here belong.
fn host_folder() -> &'static str {
    Platform::host().and_then(|p| p.fmi2).unwrap_or("unsupported")
}

/// The folder of one FMU's artifacts below `compat/`.
pub fn model_dir(component: &Component) -> PathBuf {
    ["2.0", "cs", host_folder(), "ftc-fmu", VERSION, component.identifier].iter().collect()
}

/// The outputs recorded in `_ref.csv`.
pub fn reference_variables(table: &'static [Variable]) -> Vec<(u32, &'static Variable)> {
    table
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .take(MAX_REFERENCE_VARIABLES)
        .map(|(vr, v)| (vr as u32, v))
        .collect()
}

/// The variable `name` of `table` with its value reference.
fn find(table: &'static [Variable], name: &str, causality: Causality) -> u32 {
    table.iter().position(|v| v.name == name && v.causality == causality).expect("connections name variables") as u32
}

/// A table of inputs: time, then one column per input of a component.
#[derive(Debug, Clone, PartialEq)]
pub struct InputTable {
    pub names: Vec<&'static str>,
    pub vrs: Vec<u32>,
    pub time: Vec<f64>,
    /// `rows[i][j]`: input `j` at `time[i]`.
    pub rows: Vec<Vec<f64>>,
}

impl InputTable {
    fn new(component: &Component) -> Self {
        let inputs: Vec<(u32, &Variable)> = component
            .variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Input)
            .map(|(vr, v)| (vr as u32, v))
            .collect();
        InputTable {
            names: inputs.iter().map(|(_, v)| v.name).collect(),
            vrs: inputs.iter().map(|(vr, _)| *vr).collect(),
            time: Vec::new(),
            rows: Vec::new(),
        }
    }

    /// Appends the row at `t`: the connected inputs from `wired` (name, value), the others at their start values.
    fn push(&mut self, component: &Component, t: f64, wired: &[(&str, f64)]) {
        let row = self
            .names
            .iter()
            .zip(&self.vrs)
            .map(|(name, vr)| {
                wired.iter().find(|(n, _)| n == name).map_or(component.variables[*vr as usize].start, |(_, v)| *v)
            })
            .collect();
        self.time.push(t);
        self.rows.push(row);
    }

    /// The inputs at `t`, as fmpy's `Input` interpolates a table: linear between
    /// the rows around `t`, held before the first and after the last.
    pub fn at(&self, t: f64) -> Vec<f64> {
        let i0 = self.time.partition_point(|&ti| ti < t);
        if i0 == 0 {
            return self.rows[0].clone();
        }
        if i0 == self.time.len() {
            return self.rows[i0 - 1].clone();
        }
        let (t0, t1) = (self.time[i0 - 1], self.time[i0]);
        let w0 = (t1 - t) / (t1 - t0);
        let w1 = 1.0 - w0;
        self.rows[i0 - 1].iter().zip(&self.rows[i0]).map(|(v0, v1)| w0 * v0 + w1 * v1).collect()
    }

    pub fn csv(&self) -> String {
        csv(&self.names, &self.time, &self.rows)
    }
}

/// A CSV by the cross-check rules: a header of quoted names, `time` first, commas.
fn csv(names: &[&str], time: &[f64], rows: &[Vec<f64>]) -> String {
    let mut out = String::new();
    let header: Vec<String> =
        std::iter::once("time").chain(names.iter().copied()).map(|n| format!("\"{n}\"")).collect();
    writeln!(out, "{}", header.join(",")).unwrap();
    for (t, row) in time.iter().zip(rows) {
        let cells: Vec<String> = std::iter::once(t).chain(row).map(f64::to_string).collect();
        writeln!(out, "{}", cells.join(",")).unwrap();
    }
    out
}

fn fmi(what: &str, failure: Failure) -> String {
    format!("{what}: {:?} {}", failure.status, failure.message)
}

fn get(slave: &mut dyn Fmu, vrs: &[u32]) -> Result<Vec<f64>, String> {
    let mut out = vec![0.0; vrs.len()];
    slave.get(Type::Real, vrs, &mut out).map_err(|f| fmi("fmi2GetReal", f))?;
    Ok(out)
}

/// Communication point `k` of a run from `start` with step `h`, as fmpy computes it.
fn point(start: f64, k: usize, h: f64) -> f64 {
    start + k as f64 * h
}

/// The inputs of every component (in [`system::components`] order) at every
/// communication point of the closed loop under a Jacobi master: at t_k every
/// connected input takes the output read after the previous step, then all
/// units step. During initialization the outputs that depend on no input (the
/// plant's state) are propagated, so the controller starts from x(0).
pub fn jacobi_closed_loop(duration: f64, h: f64) -> Result<Vec<InputTable>, String> {
    let components = system::components();
    // In the order of `components`.
    let mut slaves: Vec<Box<dyn Fmu>> = vec![
        Box::new(Instance::<Plant>::new(Interface::CoSimulation)),
        Box::new(Instance::<FtcController>::new(Interface::CoSimulation)),
    ];
    debug_assert_eq!(
        [components[0].identifier, components[1].identifier],
        [Plant::IDENTIFIER, FtcController::IDENTIFIER]
    );
    let index = |c: &Component| components.iter().position(|x| x.name == c.name).expect("a component of the system");
    // (from, output vr, to, input vr, depends on no input)
    let wires: Vec<(usize, u32, usize, u32, bool)> = system::connections()
        .iter()
        .map(|c| {
            let from = find(c.from.variables, c.variable.name, Causality::Output);
            (
                index(&c.from),
                from,
                index(&c.to),
                find(c.to.variables, c.variable.name, Causality::Input),
                c.variable.depends_on.is_empty(),
            )
        })
        .collect();
    let wire_names: Vec<(usize, &str)> =
        system::connections().iter().map(|c| (index(&c.to), c.variable.name)).collect();
    let mut tables: Vec<InputTable> = components.iter().map(InputTable::new).collect();
    let transfer = |slaves: &mut Vec<Box<dyn Fmu>>, values: &[f64], only_states: bool| -> Result<(), String> {
        for ((_, _, to, input, state), v) in wires.iter().zip(values) {
            if *state || !only_states {
                slaves[*to].set(Type::Real, &[*input], &[*v]).map_err(|f| fmi("fmi2SetReal", f))?;
            }
        }
        Ok(())
    };
    let read = |slaves: &mut Vec<Box<dyn Fmu>>| -> Result<Vec<f64>, String> {
        wires.iter().map(|(from, output, ..)| Ok(get(slaves[*from].as_mut(), &[*output])?[0])).collect()
    };
    for slave in slaves.iter_mut() {
        slave.setup_experiment(system::START_TIME).map_err(|f| fmi("fmi2SetupExperiment", f))?;
        slave.enter_initialization_mode().map_err(|f| fmi("fmi2EnterInitializationMode", f))?;
    }
    let initial: Vec<f64> = wires
        .iter()
        .map(
            |(from, output, _, _, state)| {
                if *state {
                    get(slaves[*from].as_mut(), &[*output]).map(|v| v[0])
                } else {
                    Ok(0.0)
                }
            },
        )
        .collect::<Result<_, String>>()?;
    transfer(&mut slaves, &initial, true)?;
    for slave in slaves.iter_mut() {
        slave.exit_initialization_mode().map_err(|f| fmi("fmi2ExitInitializationMode", f))?;
    }
    let steps = (duration / h - 1e-9).ceil() as usize;
    let mut values = read(&mut slaves)?;
    for k in 0..=steps {
        let t = point(system::START_TIME, k, h);
        for (i, table) in tables.iter_mut().enumerate() {
            let wired: Vec<(&str, f64)> = wire_names
                .iter()
                .zip(&values)
                .filter(|((to, _), _)| *to == i)
                .map(|((_, name), v)| (*name, *v))
                .collect();
            table.push(&components[i], t, &wired);
        }
        if k == steps {
            break;
        }
        transfer(&mut slaves, &values, false)?;
        for slave in slaves.iter_mut() {
            slave.do_step(t, h).map_err(|f| fmi(&format!("fmi2DoStep at {t} s"), f))?;
        }
        values = read(&mut slaves)?;
    }
    Ok(tables)
}

/// The reference result: time and the [`reference_variables`] every [`REFERENCE_INTERVAL`].
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    pub names: Vec<&'static str>,
    pub time: Vec<f64>,
    pub rows: Vec<Vec<f64>>,
}

impl Reference {
    pub fn csv(&self) -> String {
        csv(&self.names, &self.time, &self.rows)
    }
}

/// Replays model `M` on `inputs` from `start` to `stop` with communication step
/// `h` through its FMI glue layer, in the order of fmpy's `simulate_fmu`.
pub fn reference<M: Model>(inputs: &InputTable, start: f64, stop: f64, h: f64) -> Result<Reference, String> {
    let recorded = reference_variables(M::VARIABLES);
    let vrs: Vec<u32> = recorded.iter().map(|(vr, _)| *vr).collect();
    let mut slave = Instance::<M>::new(Interface::CoSimulation);
    slave.setup_experiment(start).map_err(|f| fmi("fmi2SetupExperiment", f))?;
    slave.enter_initialization_mode().map_err(|f| fmi("fmi2EnterInitializationMode", f))?;
    slave.set(Type::Real, &inputs.vrs, &inputs.at(start)).map_err(|f| fmi("fmi2SetReal", f))?;
    slave.exit_initialization_mode().map_err(|f| fmi("fmi2ExitInitializationMode", f))?;
    let steps = ((stop - start) / h - 1e-9).ceil() as usize;
    let every = (REFERENCE_INTERVAL / h).round() as usize;
    let mut out =
        Reference { names: recorded.iter().map(|(_, v)| v.name).collect(), time: Vec::new(), rows: Vec::new() };
    for k in 0..=steps {
        // fmpy's recorder reads the outputs after every step (and at the start).
        let row = get(&mut slave, &vrs)?;
        if k % every == 0 {
            out.time.push(point(start, k, h));
            out.rows.push(row);
        }
        if k == steps {
            break;
        }
        let t = point(start, k, h);
        slave.set(Type::Real, &inputs.vrs, &inputs.at(t)).map_err(|f| fmi("fmi2SetReal", f))?;
        slave.do_step(t, h).map_err(|f| fmi(&format!("fmi2DoStep at {t} s"), f))?;
    }
    Ok(out)
}

/// `<Model>_ref.opt`.
pub fn options() -> String {
    format!(
        "StartTime,{:?}\nStopTime,{:?}\nStepSize,{:?}\nRelTol,{:?}\n",
        system::START_TIME,
        system::START_TIME + DURATION,
        system::STEP_SIZE,
        REL_TOL
    )
}

/// `ReadMe.md`: what the FMU is, how the files were made, how to reproduce them.
pub fn readme<M: Model>(inputs: &InputTable, reference: &Reference) -> String {
    let id = M::IDENTIFIER;
    format!(
        "# {id} (ftc-fmu {VERSION}, FMI 2.0 Co-Simulation, linux64)\n\n\
         {}.\n\n\
         Generated by `cargo run --release -p ftc-fmu` (fmu/packager/src/cross_check.rs); never edited by hand.\n\n\
         ## Files\n\n\
         - `{id}.fmu`: the FMU.\n\
         - `{id}_in.csv`: its inputs {inputs} at every communication point ({rows_in} rows): what the unit receives \
         in the paper's closed loop of the two FMUs (UavPlant and FtcController, every output wired to the input of \
         the same name) under a Jacobi master at {step} s, libcosim's ordering; the inputs no connection feeds stay \
         at their start values.\n\
         - `{id}_ref.csv`: the reference result {outputs}, one row every {REFERENCE_INTERVAL} s ({rows} rows).\n\
         - `{id}_ref.opt`: StartTime {start}, StopTime {stop}, StepSize {step} (the communication step), RelTol {REL_TOL}.\n\n\
         ## How the reference was computed\n\n\
         The FMU's own FMI layer, driven as a fixed-step importer does: default start values (`scenario` = 1: the \
         paper's Section 4 faults, disturbance and references built in), the inputs at StartTime set before \
         `fmi2ExitInitializationMode`, then at every communication point t_k = k StepSize: the inputs interpolated \
         linearly in `{id}_in.csv` at t_k set, `fmi2DoStep(t_k, StepSize)`, the outputs read at t_k+1. That is \
         fmpy's `simulate_fmu(filename, stop_time={stop}, output_interval={step}, input=read_csv(\"{id}_in.csv\"))`; \
         replayed this way the unit computes exactly its part of the closed loop. The experiment is the first \
         {stop} s of the paper's 60 s run (the thrust fault starts at 10 s): at 1 ms a longer table exceeds the \
         rules' 1 MB per file.\n\n\
         A result passes when at every reference row each signal is within RelTol times its largest magnitude \
         over the reference (tests/fmu/test_compat.py checks fmpy against it).\n\n\
         ## Contact\n\n\
         The ftc project (fault-tolerant flight control of Zhou & Xu 2015 in Rust); see its README and docs/fmus.md.\n",
        M::DESCRIPTION,
        inputs = inputs.names.join(" "),
        rows_in = inputs.time.len(),
        outputs = reference.names.join(" "),
        rows = reference.time.len(),
        start = system::START_TIME,
        stop = system::START_TIME + DURATION,
        step = system::STEP_SIZE,
    )
}

/// Writes one FMU's artifacts into `<compat>/<model_dir>` (the FMU copied from `fmu_dir`).
fn write_model<M: Model>(
    fmu_dir: &Path,
    compat: &Path,
    component: &Component,
    inputs: &InputTable,
) -> io::Result<PathBuf> {
    debug_assert_eq!(component.identifier, M::IDENTIFIER);
    let dir = compat.join(model_dir(component));
    std::fs::create_dir_all(&dir)?;
    let reference = reference::<M>(inputs, system::START_TIME, system::START_TIME + DURATION, system::STEP_SIZE)
        .map_err(io::Error::other)?;
    let id = M::IDENTIFIER;
    std::fs::copy(fmu_dir.join(component.fmu_file()), dir.join(component.fmu_file()))?;
    std::fs::write(dir.join(format!("{id}_in.csv")), inputs.csv())?;
    std::fs::write(dir.join(format!("{id}_ref.csv")), reference.csv())?;
    std::fs::write(dir.join(format!("{id}_ref.opt")), options())?;
    std::fs::write(dir.join("ReadMe.md"), readme::<M>(inputs, &reference))?;
    Ok(dir)
}

/// Writes `<fmu_dir>/compat/` for both FMUs; returns their folders.
pub fn write_cross_check(fmu_dir: &Path) -> io::Result<Vec<PathBuf>> {
    let compat = fmu_dir.join("compat");
    let tables = jacobi_closed_loop(DURATION, system::STEP_SIZE).map_err(io::Error::other)?;
    let [plant, controller] = system::components();
    Ok(vec![
        write_model::<Plant>(fmu_dir, &compat, &plant, &tables[0])?,
        write_model::<FtcController>(fmu_dir, &compat, &controller, &tables[1])?,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> InputTable {
        InputTable {
            names: vec!["a"],
            vrs: vec![0],
            time: vec![0.0, 1.0, 2.0],
            rows: vec![vec![0.0], vec![10.0], vec![30.0]],
        }
    }

    #[test]
    fn inputs_are_interpolated_as_fmpy_does() {
        let t = table();
        assert_eq!(t.at(-1.0), [0.0]);
        assert_eq!(t.at(0.5), [5.0]);
        assert_eq!(t.at(1.0), [10.0]);
        assert_eq!(t.at(1.25), [15.0]);
        assert_eq!(t.at(3.0), [30.0]);
    }

    #[test]
    fn csv_follows_the_cross_check_rules() {
        let text = table().csv();
        assert_eq!(text.lines().next(), Some("\"time\",\"a\""));
        assert_eq!(text.lines().nth(2), Some("1,10"));
    }

    #[test]
    fn at_most_ten_reference_variables() {
        let names: Vec<&str> = reference_variables(FtcController::VARIABLES).iter().map(|(_, v)| v.name).collect();
        assert_eq!(
            names,
            ["T", "n", "mu", "sigma_hat_T", "sigma_hat_n", "sigma_hat_mu", "V_hat", "gamma_hat", "chi_hat", "m"]
        );
        let names: Vec<&str> = reference_variables(Plant::VARIABLES).iter().map(|(_, v)| v.name).collect();
        assert_eq!(names, ["V", "gamma", "chi", "V_meas", "gamma_meas", "chi_meas"]);
        assert_eq!(options(), "StartTime,0.0\nStopTime,11.0\nStepSize,0.001\nRelTol,0.0001\n");
    }

    /// Replayed on its table, each unit computes its part of the closed loop exactly.
    #[test]
    fn replays_reproduce_the_closed_loop() {
        let tables = jacobi_closed_loop(2.0, 0.001).unwrap();
        let plant_inputs = ["T", "n", "mu", "sigma_T", "sigma_n", "sigma_mu", "w_V", "w_gamma", "w_chi"];
        let biases = ["bias_T", "bias_n", "bias_mu", "bias_V", "bias_gamma", "bias_chi"];
        assert_eq!(tables[0].names, [&plant_inputs[..], &biases].concat());
        assert_eq!(tables[1].names, ["V", "gamma", "chi", "r_V", "r_gamma", "r_chi"]);
        assert_eq!(tables[1].time.len(), 2001);
        assert_eq!(tables[1].rows[0], [300.0, 0.0, 0.0, 300.0, 0.0, 0.0]);
        assert!(
            tables[0].rows.iter().all(|r| r[3..] == [1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            "unconnected inputs at their start values"
        );
        let plant = reference::<Plant>(&tables[0], 0.0, 2.0, 0.001).unwrap();
        let controller = reference::<FtcController>(&tables[1], 0.0, 2.0, 0.001).unwrap();
        for (i, t) in plant.time.iter().enumerate() {
            let k = (t / 0.001).round() as usize;
            assert_eq!(
                plant.rows[i][..3],
                tables[1].rows[k][..3],
                "the plant's x at {t} s is what the controller measured"
            );
            assert_eq!(plant.rows[i][..3], plant.rows[i][3..], "no sensor bias: V_meas = V");
            assert_eq!(
                controller.rows[i][..3],
                tables[0].rows[k][..3],
                "the controller's u at {t} s is what the plant received"
            );
        }
        let sigma_hat_n = controller.rows.last().unwrap()[4];
        assert!((sigma_hat_n - 1.0).abs() < 1e-3, "no fault on n before 20 s: {sigma_hat_n}");
    }
}

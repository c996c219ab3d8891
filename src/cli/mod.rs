//! The command line of `ftc`: one module per subcommand.

mod benchmark;
mod campaign;
mod input;
mod plants;
mod plot;
mod presets;
mod scenario_args;
mod simulate;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "ftc",
    version,
    about = "Robust fault-tolerant control (Zhou & Xu 2015): simulate the paper's UAV scenario and variations"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one closed-loop scenario and print its result (JSON or CSV) to stdout.
    ///
    /// The scenario is the preset, overlaid by the scenario file, overlaid by the
    /// options given here. A diverged run is a result too (status "diverged"); a
    /// rejected scenario exits with status 2 and names the offending field.
    #[command(allow_negative_numbers = true)]
    Simulate(simulate::SimulateArgs),
    /// Run a fault campaign: many variations of a scenario, in parallel, with aggregates.
    Campaign(campaign::CampaignArgs),
    /// Fly the benchmark suite (benchmarks/suite-v2.json) and write its scorecard:
    /// DIR/report.json, DIR/report.md and DIR/report.html.
    ///
    /// With --inputs, write what an FMU harness needs to fly the suite instead; with
    /// --flights, score what it flew (`ftc-score` of the Python package does both).
    Benchmark(benchmark::BenchmarkArgs),
    /// Run a scenario and draw one figure of it as SVG.
    ///
    /// tracking: V, gamma, chi with their reference model outputs; estimates: sigma^
    /// against the true sigma; controls: T, n, mu with their limits; comparison: the
    /// scenario with FTC and with the baseline on the tracking panels.
    #[command(allow_negative_numbers = true)]
    Plot(plot::PlotArgs),
    /// List the presets, or print the full scenario of one.
    Presets {
        /// Print this preset as a complete scenario document.
        name: Option<String>,
    },
    /// List the built-in plants, or print one as a document: its states and actuators
    /// (names, units) and its parameters with their defaults.
    Plants {
        /// Print this plant.
        name: Option<String>,
        /// Print the plant written as equations instead: a plant document
        /// (docs/plants.md, A plant from equations) to start one's own plant from.
        #[arg(long)]
        equations: bool,
    },
}

impl Cli {
    /// Runs the subcommand; an error is printed and exits with status 2.
    pub fn run(&self) -> ExitCode {
        let outcome = match &self.command {
            Command::Simulate(args) => simulate::run(args),
            Command::Presets { name } => presets::run(name.as_deref()),
            Command::Plants { name, equations } => plants::run(name.as_deref(), *equations),
            Command::Campaign(args) => campaign::run(args),
            Command::Plot(args) => plot::run(args),
            Command::Benchmark(args) => benchmark::run(args),
        };
        outcome.unwrap_or_else(|message| {
            eprintln!("ftc: {message}");
            ExitCode::from(2)
        })
    }
}

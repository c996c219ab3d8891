//! `ftc plot`: one SVG figure of a scenario.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::builder::{PossibleValuesParser, TypedValueParser};

use ftc::figures::Figure;

use super::scenario_args::ScenarioArgs;

#[derive(clap::Args)]
pub struct PlotArgs {
    /// Which figure: tracking, estimates, controls or comparison.
    #[arg(long, value_parser = PossibleValuesParser::new(Figure::ALL.map(Figure::name)).map(|s| s.parse::<Figure>().expect("a listed name")))]
    figure: Figure,
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The SVG file to write.
    #[arg(long, short, value_name = "FILE.svg")]
    output: PathBuf,
}

/// Runs the scenario the arguments describe and writes the figure.
pub fn run(args: &PlotArgs) -> Result<ExitCode, String> {
    let scenario = args.scenario.scenario()?;
    let svg = args.figure.render(&scenario).map_err(|e| e.to_string())?;
    std::fs::write(&args.output, svg).map_err(|e| format!("writing {}: {e}", args.output.display()))?;
    eprintln!("wrote the {} figure to {}", args.figure, args.output.display());
    Ok(ExitCode::SUCCESS)
}

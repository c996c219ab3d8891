//! `ftc presets`: the named scenarios.

use std::process::ExitCode;

use ftc::{preset, Scenario};

/// Lists the presets, or prints one as a complete scenario document.
pub fn run(name: Option<&str>) -> Result<ExitCode, String> {
    match name {
        None => {
            for (name, description) in preset::PRESETS {
                println!("{name:24} {description}");
            }
        }
        Some(name) => {
            let scenario = Scenario::preset(name).map_err(|e| e.to_string())?;
            println!("{}", serde_json::to_string_pretty(&scenario).map_err(|e| e.to_string())?);
        }
    }
    Ok(ExitCode::SUCCESS)
}

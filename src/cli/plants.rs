//! `ftc plants`: the built-in plants.

use std::process::ExitCode;

use ftc::plants::{self, BuiltIn};

/// Lists the built-in plants, or prints one as a document (channels and parameters).
pub fn run(name: Option<&str>) -> Result<ExitCode, String> {
    match name {
        None => {
            for (name, description) in BuiltIn::DESCRIPTIONS {
                println!("{name:24} {description}");
            }
        }
        Some(name) => {
            let known = || BuiltIn::DESCRIPTIONS.map(|(n, _)| n).join(", ");
            let document =
                plants::describe(name).ok_or_else(|| format!("unknown plant `{name}`; built in: {}", known()))?;
            println!("{}", serde_json::to_string_pretty(&document).map_err(|e| e.to_string())?);
        }
    }
    Ok(ExitCode::SUCCESS)
}

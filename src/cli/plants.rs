//! `ftc plants`: the built-in plants.

use std::process::ExitCode;

use ftc::plants::{self, BuiltIn};

/// Lists the built-in plants, or prints one as a document (channels and parameters), or
/// with `equations` as a plant document from equations to start one's own from.
pub fn run(name: Option<&str>, equations: bool) -> Result<ExitCode, String> {
    let unknown =
        |name: &str| format!("unknown plant `{name}`; built in: {}", BuiltIn::DESCRIPTIONS.map(|(n, _)| n).join(", "));
    match name {
        None if equations => {
            return Err("--equations prints one plant: name it (`ftc plants uav --equations`)".to_owned())
        }
        None => {
            for (name, description) in BuiltIn::DESCRIPTIONS {
                println!("{name:24} {description}");
            }
        }
        Some(name) if equations => {
            let (_, document) = BuiltIn::EQUATIONS.iter().find(|(n, _)| *n == name).ok_or_else(|| unknown(name))?;
            print!("{document}");
        }
        Some(name) => {
            let document = plants::describe(name).ok_or_else(|| unknown(name))?;
            println!("{}", serde_json::to_string_pretty(&document).map_err(|e| e.to_string())?);
        }
    }
    Ok(ExitCode::SUCCESS)
}

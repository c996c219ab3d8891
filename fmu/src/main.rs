//! `cargo run --release -p ftc-fmu`: writes `target/fmu/UavPlant.fmu` and
//! `target/fmu/FtcController.fmu` (FMI 2.0) and `target/fmu/fmi3/UavPlant.fmu` and
//! `target/fmu/fmi3/FtcController.fmu` (FMI 3.0) around the cdylib built next to
//! this binary.

use std::path::PathBuf;
use std::process::ExitCode;

use ftc_fmu::package::write_all;

fn run() -> Result<Vec<PathBuf>, String> {
    let exe = std::env::current_exe().map_err(|e| format!("locating this program: {e}"))?;
    let profile_dir = exe.parent().ok_or("this program has no directory")?;
    let file = format!("{}ftc_fmu{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
    // Building this binary rebuilds the library in deps/; cargo copies it up to the
    // profile directory only when the library itself is a requested target.
    let library = [profile_dir.join("deps").join(&file), profile_dir.join(&file)]
        .into_iter()
        .filter_map(|p| Some((p.metadata().and_then(|m| m.modified()).ok()?, p)))
        .max()
        .map(|(_, p)| p)
        .ok_or_else(|| format!("{file} not found next to {}: build with `cargo build --release -p ftc-fmu`", exe.display()))?;
    let target = profile_dir.parent().ok_or("the profile directory has no parent")?;
    let out = target.join("fmu");
    std::fs::create_dir_all(&out).map_err(|e| format!("creating {}: {e}", out.display()))?;
    let archives = write_all(&library, &out).map_err(|e| format!("writing an FMU into {}: {e}", out.display()))?;
    Ok(archives.into_iter().map(|a| a.path).collect())
}

fn main() -> ExitCode {
    match run() {
        Ok(paths) => {
            for p in paths {
                println!("{}", p.display());
            }
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("ftc-fmu: {message}");
            ExitCode::FAILURE
        }
    }
}

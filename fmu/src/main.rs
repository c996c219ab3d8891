//! `cargo run --release -p ftc-fmu`: writes `target/fmu/UavPlant.fmu` and
//! `target/fmu/FtcController.fmu` (FMI 2.0) and `target/fmu/fmi3/UavPlant.fmu` and
//! `target/fmu/fmi3/FtcController.fmu` (FMI 3.0) around the cdylib built next to
//! this binary,
//! then the closed loop `target/fmu/ClosedLoop.ssp`, `target/fmu/osp/` and the
//! compatibility artifacts `target/fmu/compat/`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use ftc_fmu::compat::write_compat;
use ftc_fmu::osp::write_osp;
use ftc_fmu::package::write_all;
use ftc_fmu::ssp::write_ssp;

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
        .ok_or_else(|| {
            format!("{file} not found next to {}: build with `cargo build --release -p ftc-fmu`", exe.display())
        })?;
    let target = profile_dir.parent().ok_or("the profile directory has no parent")?;
    let out = target.join("fmu");
    std::fs::create_dir_all(&out).map_err(|e| format!("creating {}: {e}", out.display()))?;
    let archives = write_all(&library, &out).map_err(|e| format!("writing an FMU into {}: {e}", out.display()))?;
    let mut written: Vec<PathBuf> = archives.into_iter().map(|a| a.path).collect();
    written
        .extend(closed_loop_files(&out).map_err(|e| format!("writing the closed loop into {}: {e}", out.display()))?);
    Ok(written)
}

/// The SSP, the OSP structures and the compatibility artifacts around the FMUs in `out`.
fn closed_loop_files(out: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut written = vec![write_ssp(out)?];
    written.extend(write_osp(out)?);
    written.extend(write_compat(out)?);
    Ok(written)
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

//! `cargo run --release -p ftc-fmu [-- --binary PLATFORM=FILE ...]`: writes
//! `target/fmu/UavPlant.fmu` and `target/fmu/FtcController.fmu` (FMI 2.0) and
//! `target/fmu/fmi3/UavPlant.fmu` and `target/fmu/fmi3/FtcController.fmu` (FMI 3.0)
//! around the runtime's shared library: the one cargo built beside this program, or
//! each `--binary` given (`x86_64-windows=ftc_fmu.dll`: the FMI 3.0 platform tuple and
//! the file; `fmu/build-platforms` passes all four), then the closed loop
//! `target/fmu/ClosedLoop.ssp`, `target/fmu/osp/` and the compatibility artifacts
//! `target/fmu/compat/`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use ftc_fmu_packager::cross_check::write_cross_check;
use ftc_fmu_packager::osp::write_osp;
use ftc_fmu_packager::package::{write_all, Binary, Platform};
use ftc_fmu_packager::ssp::write_ssp;

fn run() -> Result<Vec<PathBuf>, String> {
    let exe = std::env::current_exe().map_err(|e| format!("locating this program: {e}"))?;
    let profile_dir = exe.parent().ok_or("this program has no directory")?;
    let mut binaries = given_binaries(std::env::args().skip(1))?;
    if binaries.is_empty() {
        binaries.push(built_beside(profile_dir)?);
    }
    let target = profile_dir.parent().ok_or("the profile directory has no parent")?;
    let out = target.join("fmu");
    std::fs::create_dir_all(&out).map_err(|e| format!("creating {}: {e}", out.display()))?;
    let archives = write_all(&binaries, &out).map_err(|e| format!("writing an FMU into {}: {e}", out.display()))?;
    let mut written: Vec<PathBuf> = archives.into_iter().map(|a| a.path).collect();
    written
        .extend(closed_loop_files(&out).map_err(|e| format!("writing the closed loop into {}: {e}", out.display()))?);
    Ok(written)
}

/// The `--binary PLATFORM=FILE` arguments.
fn given_binaries(mut args: impl Iterator<Item = String>) -> Result<Vec<Binary>, String> {
    let mut binaries = Vec::new();
    while let Some(arg) = args.next() {
        if arg != "--binary" {
            return Err(format!("unknown argument {arg:?}; usage: ftc-fmu [--binary PLATFORM=FILE ...]"));
        }
        let value = args.next().ok_or("--binary needs PLATFORM=FILE")?;
        let (name, file) =
            value.split_once('=').ok_or_else(|| format!("--binary {value:?}: expected PLATFORM=FILE"))?;
        let platform = Platform::named(name).ok_or_else(|| format!("--binary {value:?}: unknown platform {name:?}"))?;
        if binaries.iter().any(|b: &Binary| b.platform == platform) {
            return Err(format!("--binary {value:?}: {name} given twice"));
        }
        binaries.push(Binary { platform, path: PathBuf::from(file) });
    }
    Ok(binaries)
}

/// The runtime's shared library that cargo built for this machine beside this program.
fn built_beside(profile_dir: &Path) -> Result<Binary, String> {
    let platform = Platform::host().ok_or("no FMI platform folder for this machine")?;
    let file = format!("{}ftc_fmu{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
    // Building this program builds the runtime, a dependency, with its cdylib in deps/;
    // cargo copies it up to the profile directory only when it is a requested target.
    let path = [profile_dir.join("deps").join(&file), profile_dir.join(&file)]
        .into_iter()
        .filter_map(|p| Some((p.metadata().and_then(|m| m.modified()).ok()?, p)))
        .max()
        .map(|(_, p)| p)
        .ok_or_else(|| {
            format!("{file} not found next to {}: build with `cargo build --release -p ftc-fmu`", profile_dir.display())
        })?;
    Ok(Binary { platform, path })
}

/// The SSP, the OSP structures and the compatibility artifacts around the FMUs in `out`.
fn closed_loop_files(out: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut written = vec![write_ssp(out)?];
    written.extend(write_osp(out)?);
    written.extend(write_cross_check(out)?);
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

//! Writes the `.fmu` archives: a zip with forward-slash paths holding
//! `modelDescription.xml`, the binaries and `documentation/index.html`. The FMI 2.0
//! and FMI 3.0 archives of a model hold the same shared libraries (each exports the
//! `fmi2*` and the `fmi3*` functions), one per platform under its platform folder.

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

use crate::description::{documentation, model_description_fmi2, model_description_fmi3};
use ftc_fmu::model::Model;
use ftc_fmu::{FtcController, Plant};

/// The FMI versions an archive is written for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    Fmi2,
    Fmi3,
}

impl FmiVersion {
    /// The folder under the output directory: FMI 3.0 archives go to `fmi3/`.
    pub fn folder(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "",
            FmiVersion::Fmi3 => "fmi3",
        }
    }
}

/// A platform the runtime is built for, with its folders under `binaries/` (FMI 2.0
/// section 2.2.4, FMI 3.0 section 2.5.1) and its shared library's file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Platform {
    /// The FMI 3.0 platform tuple, which also names the platform on the command line.
    pub name: &'static str,
    /// The FMI 2.0 folder; `None` where FMI 2.0 defines none.
    pub fmi2: Option<&'static str>,
    /// `so`, `dll` or `dylib`.
    pub extension: &'static str,
}

/// Every platform the archives can hold. FMI 2.0 knows only `darwin64` for macOS: both
/// macOS builds go there, merged into one universal binary ([`crate::universal`]).
pub const PLATFORMS: [Platform; 5] = [
    Platform { name: "x86_64-linux", fmi2: Some("linux64"), extension: "so" },
    Platform { name: "aarch64-linux", fmi2: None, extension: "so" },
    Platform { name: "x86_64-windows", fmi2: Some("win64"), extension: "dll" },
    Platform { name: "aarch64-darwin", fmi2: Some("darwin64"), extension: "dylib" },
    Platform { name: "x86_64-darwin", fmi2: Some("darwin64"), extension: "dylib" },
];

impl Platform {
    /// The platform named `name` (its FMI 3.0 tuple).
    pub fn named(name: &str) -> Option<Platform> {
        PLATFORMS.into_iter().find(|p| p.name == name)
    }

    /// The platform this program runs on, which the runtime built beside it is for.
    pub fn host() -> Option<Platform> {
        Platform::named(&format!("{}-{}", std::env::consts::ARCH, std::env::consts::OS.replace("macos", "darwin")))
    }

    /// The folder of this platform's binary in an archive of `version`.
    pub fn folder(self, version: FmiVersion) -> Option<&'static str> {
        match version {
            FmiVersion::Fmi2 => self.fmi2,
            FmiVersion::Fmi3 => Some(self.name),
        }
    }
}

/// One platform's build of the runtime's shared library.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Binary {
    pub platform: Platform,
    pub path: PathBuf,
}

/// One archive written by [`write_all`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Archive {
    /// The `modelIdentifier`.
    pub model: &'static str,
    pub version: FmiVersion,
    pub path: PathBuf,
}

/// Writes every archive: both models as FMI 2.0 into `dir` and as FMI 3.0 into `dir/fmi3`,
/// each with every binary of `binaries` its version has a folder for.
pub fn write_all(binaries: &[Binary], dir: &Path) -> io::Result<Vec<Archive>> {
    let mut archives = Vec::new();
    for version in [FmiVersion::Fmi2, FmiVersion::Fmi3] {
        let files = binary_entries(binaries, version)?;
        archives.push(write_fmu::<Plant>(&files, dir, version)?);
        archives.push(write_fmu::<FtcController>(&files, dir, version)?);
    }
    Ok(archives)
}

/// One binary of an archive: `binaries/<folder>/<modelIdentifier>.<extension>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    pub folder: &'static str,
    pub extension: &'static str,
    pub contents: Vec<u8>,
}

/// The binaries an archive of `version` holds: one per platform folder, the builds that
/// share a folder merged into one universal binary.
fn binary_entries(binaries: &[Binary], version: FmiVersion) -> io::Result<Vec<Entry>> {
    let mut entries: Vec<(Entry, Vec<Vec<u8>>)> = Vec::new();
    for binary in binaries {
        let Some(folder) = binary.platform.folder(version) else { continue };
        let contents = std::fs::read(&binary.path)?;
        match entries.iter_mut().find(|(e, _)| e.folder == folder) {
            Some((_, slices)) => slices.push(contents),
            None => entries
                .push((Entry { folder, extension: binary.platform.extension, contents: Vec::new() }, vec![contents])),
        }
    }
    entries
        .into_iter()
        .map(|(entry, mut slices)| {
            let contents = if slices.len() == 1 { slices.remove(0) } else { crate::universal::merge(&slices)? };
            Ok(Entry { contents, ..entry })
        })
        .collect()
}

/// Writes `<dir>/[fmi3/]<modelIdentifier>.fmu` with `binaries` (the runtime's shared library
/// for each platform folder).
pub fn write_fmu<M: Model>(binaries: &[Entry], dir: &Path, version: FmiVersion) -> io::Result<Archive> {
    let dir = dir.join(version.folder());
    std::fs::create_dir_all(&dir)?;
    let path = dir.join(format!("{}.fmu", M::IDENTIFIER));
    let mut zip = ZipWriter::new(File::create(&path)?);
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated).unix_permissions(0o644);
    let description = match version {
        FmiVersion::Fmi2 => model_description_fmi2::<M>(),
        FmiVersion::Fmi3 => model_description_fmi3::<M>(),
    };
    zip.start_file("modelDescription.xml", options).map_err(io::Error::other)?;
    zip.write_all(description.as_bytes())?;
    for Entry { folder, extension, contents } in binaries {
        zip.start_file(format!("binaries/{folder}/{}.{extension}", M::IDENTIFIER), options)
            .map_err(io::Error::other)?;
        zip.write_all(contents)?;
    }
    zip.start_file("documentation/index.html", options).map_err(io::Error::other)?;
    zip.write_all(documentation::<M>().as_bytes())?;
    zip.finish().map_err(io::Error::other)?;
    Ok(Archive { model: M::IDENTIFIER, version, path })
}

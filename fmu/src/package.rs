//! Writes the `.fmu` archives: a zip with forward-slash paths holding
//! `modelDescription.xml`, the binary and `documentation/index.html`. The FMI 2.0
//! and FMI 3.0 archives of a model hold the same shared library (it exports the
//! `fmi2*` and the `fmi3*` functions) under their platform folder.

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

use crate::description::{documentation, model_description_fmi2, model_description_fmi3};
use crate::model::Model;
use crate::{FtcController, Plant};

/// The FMI versions an archive is written for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    Fmi2,
    Fmi3,
}

impl FmiVersion {
    /// The platform folder of the binary this build produces (FMI 2.0: `linux64`,
    /// FMI 3.0: `x86_64-linux`).
    pub fn platform(self) -> &'static str {
        match (
            self,
            cfg!(all(target_os = "linux", target_arch = "x86_64")),
            cfg!(all(target_os = "linux", target_arch = "aarch64")),
        ) {
            (FmiVersion::Fmi2, true, _) => "linux64",
            (FmiVersion::Fmi3, true, _) => "x86_64-linux",
            (FmiVersion::Fmi3, _, true) => "aarch64-linux",
            _ => "unsupported",
        }
    }

    /// The folder under the output directory: FMI 3.0 archives go to `fmi3/`.
    pub fn folder(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "",
            FmiVersion::Fmi3 => "fmi3",
        }
    }
}

/// One archive written by [`write_all`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Archive {
    /// The `modelIdentifier`.
    pub model: &'static str,
    pub version: FmiVersion,
    pub path: PathBuf,
}

/// Writes every archive: both models as FMI 2.0 into `dir` and as FMI 3.0 into `dir/fmi3`.
pub fn write_all(library: &Path, dir: &Path) -> io::Result<Vec<Archive>> {
    let mut archives = Vec::new();
    for version in [FmiVersion::Fmi2, FmiVersion::Fmi3] {
        archives.push(write_fmu::<Plant>(library, dir, version)?);
        archives.push(write_fmu::<FtcController>(library, dir, version)?);
    }
    Ok(archives)
}

/// Writes `<dir>/[fmi3/]<modelIdentifier>.fmu` with `library` (this crate's cdylib) as its binary.
pub fn write_fmu<M: Model>(library: &Path, dir: &Path, version: FmiVersion) -> io::Result<Archive> {
    let binary = std::fs::read(library)?;
    let dir = dir.join(version.folder());
    std::fs::create_dir_all(&dir)?;
    let path = dir.join(format!("{}.fmu", M::IDENTIFIER));
    let mut zip = ZipWriter::new(File::create(&path)?);
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated).unix_permissions(0o644);
    let description = match version {
        FmiVersion::Fmi2 => model_description_fmi2::<M>(),
        FmiVersion::Fmi3 => model_description_fmi3::<M>(),
    };
    let entries: [(String, Vec<u8>); 3] = [
        ("modelDescription.xml".into(), description.into_bytes()),
        (format!("binaries/{}/{}.so", version.platform(), M::IDENTIFIER), binary),
        ("documentation/index.html".into(), documentation::<M>().into_bytes()),
    ];
    for (name, data) in entries {
        zip.start_file(name, options).map_err(io::Error::other)?;
        zip.write_all(&data)?;
    }
    zip.finish().map_err(io::Error::other)?;
    Ok(Archive { model: M::IDENTIFIER, version, path })
}

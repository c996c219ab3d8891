//! Writes an `.fmu`: a zip with forward-slash paths holding `modelDescription.xml`,
//! `binaries/linux64/<modelIdentifier>.so` and `documentation/index.html`.

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

use crate::description::{documentation, model_description};
use crate::model::Model;

/// The FMI platform folder of the binary this build produces.
pub const PLATFORM: &str = if cfg!(all(target_os = "linux", target_pointer_width = "64")) { "linux64" } else { "unsupported" };

/// Writes `<dir>/<modelIdentifier>.fmu` with `library` (this crate's cdylib) as its binary.
pub fn write_fmu<M: Model>(library: &Path, dir: &Path) -> io::Result<PathBuf> {
    let binary = std::fs::read(library)?;
    let path = dir.join(format!("{}.fmu", M::IDENTIFIER));
    let mut zip = ZipWriter::new(File::create(&path)?);
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated).unix_permissions(0o644);
    let entries: [(String, Vec<u8>); 3] = [
        ("modelDescription.xml".into(), model_description::<M>().into_bytes()),
        (format!("binaries/{PLATFORM}/{}.so", M::IDENTIFIER), binary),
        ("documentation/index.html".into(), documentation::<M>().into_bytes()),
    ];
    for (name, data) in entries {
        zip.start_file(name, options).map_err(io::Error::other)?;
        zip.write_all(&data)?;
    }
    zip.finish().map_err(io::Error::other)?;
    Ok(path)
}

//! Writes standard FMU archives.

use crate::{xml, ModelInfo};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why an archive could not be written; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    #[error("cannot read the FMU library {path}: {source} (build it first)")]
    Library { path: PathBuf, source: std::io::Error },
    #[error("writing {path}: {why}")]
    Write { path: PathBuf, why: String },
}

/// What goes into the archive besides the model description and documentation.
pub struct Contents<'a> {
    /// the built library
    pub library: &'a Path,
    /// where it goes in the archive, e.g. `binaries/linux64/SuspensionPlant.so` (the
    /// platform folder and suffix of the target: the importer's `platform::binary`)
    pub binary: &'a Path,
    /// (name under `resources/`, content)
    pub resources: &'a [(String, Vec<u8>)],
}

/// Writes `out` (an `.fmu`) with the model description of FMI version `fmi_version`, the
/// binary, the documentation and the resources.
pub fn write_fmu(out: &Path, info: &ModelInfo, fmi_version: u8, c: &Contents) -> Result<(), PackageError> {
    let lib = std::fs::read(c.library).map_err(|source| PackageError::Library { path: c.library.into(), source })?;
    let err = |e: &dyn std::fmt::Display| PackageError::Write { path: out.into(), why: e.to_string() };
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let md = if fmi_version == 2 { xml::fmi2(info) } else { xml::fmi3(info) };
    let binary = c.binary.to_string_lossy().replace('\\', "/");
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), md.into_bytes()),
        (binary, lib),
        ("documentation/index.html".into(), xml::documentation(info).into_bytes()),
    ];
    for (name, data) in c.resources {
        entries.push((format!("resources/{name}"), data.clone()));
    }
    for (name, data) in entries {
        z.start_file(name, opts).map_err(|e| err(&e))?;
        z.write_all(&data).map_err(|e| err(&e))?;
    }
    let bytes = z.finish().map_err(|e| err(&e))?.into_inner();
    write_whole(out, &bytes).map_err(|e| err(&e))
}

/// Writes `bytes` to a temporary name beside `out` and renames it over `out`: a full disk or a
/// kill leaves the previous FMU, never a partial one.
fn write_whole(out: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = out.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let written = std::fs::File::create(&tmp).and_then(|mut f| f.write_all(bytes).and_then(|_| f.sync_all()));
    match written.and_then(|_| std::fs::rename(&tmp, out)) {
        Ok(()) => Ok(()),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

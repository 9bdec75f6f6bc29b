//! Writes standard FMU archives.

use crate::{xml, ModelInfo};
use std::io::Write;
use std::path::Path;

/// Platform folder of this host, per standard version.
pub fn platform(fmi_version: u8) -> &'static str {
    if fmi_version == 2 {
        "linux64"
    } else {
        "x86_64-linux"
    }
}

/// Writes `out` (an `.fmu`) with the model description, the binary renamed to
/// `<modelIdentifier>.so`, the documentation and the given resources.
pub fn write_fmu(out: &Path, info: &ModelInfo, fmi_version: u8, library: &Path, resources: &[(String, Vec<u8>)]) -> Result<(), String> {
    let lib = std::fs::read(library).map_err(|e| format!("cannot read the FMU library {}: {e} (build it first)", library.display()))?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let f = std::fs::File::create(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut z = zip::ZipWriter::new(f);
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let md = if fmi_version == 2 { xml::fmi2(info) } else { xml::fmi3(info) };
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), md.into_bytes()),
        (format!("binaries/{}/{}.so", platform(fmi_version), info.name), lib),
        ("documentation/index.html".into(), xml::documentation(info).into_bytes()),
    ];
    for (name, data) in resources {
        entries.push((format!("resources/{name}"), data.clone()));
    }
    let err = |e: &dyn std::fmt::Display| format!("writing {}: {e}", out.display());
    for (name, data) in entries {
        z.start_file(name, opts).map_err(|e| err(&e))?;
        z.write_all(&data).map_err(|e| err(&e))?;
    }
    z.finish().map_err(|e| err(&e))?;
    Ok(())
}

//! Extracting FMU and SSP archives into a private temporary folder.

use std::path::Path;

/// Extracts `path` (a zip; `what` names it in errors, e.g. "FMU") into a new temporary folder,
/// refusing entries that would land outside it.
pub fn extract(path: &Path, what: &str) -> Result<tempfile::TempDir, String> {
    let shown = path.display().to_string();
    let err = |m: String| format!("{shown}: {m}");
    let file = std::fs::File::open(path).map_err(|e| err(format!("cannot open: {e}")))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| err(format!("not a valid {what} (zip) archive: {e}")))?;
    let dir = tempfile::Builder::new().prefix("codesign-").tempdir().map_err(|e| err(format!("cannot create a temporary folder: {e}")))?;
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).map_err(|e| err(format!("corrupt archive entry {i}: {e}")))?;
        let Some(rel) = entry.enclosed_name() else {
            return Err(err(format!("archive entry '{}' would be extracted outside the {what} folder; refusing to open it", entry.name())));
        };
        let out = dir.path().join(rel);
        let fail = |e: std::io::Error| err(format!("extracting {}: {e}", out.display()));
        if entry.is_dir() {
            std::fs::create_dir_all(&out).map_err(fail)?;
            continue;
        }
        if let Some(p) = out.parent() {
            std::fs::create_dir_all(p).map_err(fail)?;
        }
        let mut f = std::fs::File::create(&out).map_err(fail)?;
        std::io::copy(&mut entry, &mut f).map_err(fail)?;
    }
    Ok(dir)
}

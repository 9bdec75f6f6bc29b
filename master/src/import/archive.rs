//! Extracting FMU and SSP archives into a private temporary folder.

use std::path::{Path, PathBuf};

/// Why an archive could not be opened; each names the archive.
#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    #[error("{path}: cannot open: {source}")]
    Open { path: PathBuf, source: std::io::Error },
    #[error("{path}: not a valid {what} (zip) archive: {source}")]
    NotZip { path: PathBuf, what: &'static str, source: zip::result::ZipError },
    #[error("{path}: corrupt archive entry {index}: {source}")]
    Entry { path: PathBuf, index: usize, source: zip::result::ZipError },
    #[error("{path}: archive entry '{entry}' would be extracted outside the {what} folder; refusing to open it")]
    Outside { path: PathBuf, entry: String, what: &'static str },
    #[error("{path}: cannot create a temporary folder: {source}")]
    TempDir { path: PathBuf, source: std::io::Error },
    #[error("{path}: extracting {target}: {source}")]
    Write { path: PathBuf, target: PathBuf, source: std::io::Error },
}

/// Extracts `path` (a zip; `what` names it in errors, e.g. "FMU") into a new temporary folder,
/// refusing entries that would land outside it.
pub fn extract(path: &Path, what: &'static str) -> Result<tempfile::TempDir, ArchiveError> {
    let p = || path.to_path_buf();
    let file = std::fs::File::open(path).map_err(|source| ArchiveError::Open { path: p(), source })?;
    let mut zip = zip::ZipArchive::new(file).map_err(|source| ArchiveError::NotZip { path: p(), what, source })?;
    let dir = tempfile::Builder::new().prefix("codesign-").tempdir().map_err(|source| ArchiveError::TempDir { path: p(), source })?;
    for index in 0..zip.len() {
        let mut entry = zip.by_index(index).map_err(|source| ArchiveError::Entry { path: p(), index, source })?;
        let Some(rel) = entry.enclosed_name() else {
            return Err(ArchiveError::Outside { path: p(), entry: entry.name().to_string(), what });
        };
        let target = dir.path().join(rel);
        let fail = |source: std::io::Error| ArchiveError::Write { path: p(), target: target.clone(), source };
        if entry.is_dir() {
            std::fs::create_dir_all(&target).map_err(fail)?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(fail)?;
        }
        let mut f = std::fs::File::create(&target).map_err(fail)?;
        std::io::copy(&mut entry, &mut f).map_err(fail)?;
    }
    Ok(dir)
}

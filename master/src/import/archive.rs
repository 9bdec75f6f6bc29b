//! Extracting FMU and SSP archives into a private temporary folder.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Bytes this process may have extracted at once, every archive's entries together (1 GiB
/// unless raised): a small archive can otherwise fill the disk (a "zip bomb"), and so can an
/// SSP whose many components name one inner FMU, each extracted on its own.
static MAX_EXTRACTED: AtomicU64 = AtomicU64::new(1 << 30);
/// Bytes extracted into the folders that exist now (each [`Extracted`] gives its own back).
static LIVE: AtomicU64 = AtomicU64::new(0);

/// An extraction folder, removed on drop, its bytes counted against the process's limit while
/// it exists.
pub struct Extracted {
    dir: tempfile::TempDir,
    bytes: u64,
}

impl Extracted {
    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for Extracted {
    fn drop(&mut self) {
        LIVE.fetch_sub(self.bytes, Ordering::SeqCst);
    }
}
/// Bytes a model description may have at most (256 MiB unless raised); it is read whole.
static MAX_MODEL_DESCRIPTION: AtomicU64 = AtomicU64::new(256 << 20);

/// Raises or lowers the limits for this process (the CLI's `--max-extract-mb` and
/// `--max-model-description-mb`).
pub fn set_limits(extracted: u64, model_description: u64) {
    MAX_EXTRACTED.store(extracted, Ordering::Relaxed);
    MAX_MODEL_DESCRIPTION.store(model_description, Ordering::Relaxed);
}

/// The extraction limit [bytes].
pub fn max_extracted() -> u64 {
    MAX_EXTRACTED.load(Ordering::Relaxed)
}

/// The model-description limit [bytes].
pub fn max_model_description() -> u64 {
    MAX_MODEL_DESCRIPTION.load(Ordering::Relaxed)
}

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
    #[error("{path}: the archive extracts to more than {limit_mb} MB (at '{entry}'){}; raise --max-extract-mb if it is meant to", already(*.before_mb))]
    TooLarge { path: PathBuf, entry: String, limit_mb: u64, before_mb: u64 },
    #[error("{path}: archive entry '{central}' is named '{local}' in its own header: a tampered archive (Python's zipfile, and so FMPy, refuse it too)")]
    NameMismatch { path: PathBuf, central: String, local: String },
}

fn already(mb: u64) -> String {
    if mb > 0 {
        format!(" with the {mb} MB this run has extracted already")
    } else {
        String::new()
    }
}

/// The name an entry's local header gives it (the central directory may say otherwise: two
/// tools would then read two different archives from one file).
fn local_name(file: &mut std::fs::File, header_start: u64) -> std::io::Result<Vec<u8>> {
    use std::io::{Read, Seek, SeekFrom};
    let mut fixed = [0u8; 30];
    file.seek(SeekFrom::Start(header_start))?;
    file.read_exact(&mut fixed)?;
    let n = u16::from_le_bytes([fixed[26], fixed[27]]) as usize;
    let mut name = vec![0u8; n];
    file.read_exact(&mut name)?;
    Ok(name)
}

/// Extraction folders are named `codesign-PID-...` so that a later process can tell the
/// ones whose process is gone (killed before it could remove them).
fn temp_prefix() -> String {
    format!("codesign-{}-", std::process::id())
}

/// The file inside each extraction folder that says it is one, holding its process id: only
/// folders with it are ever removed (a user's `codesign-2025-results` looks like ours by name).
const MARKER: &str = ".codesign-extraction";

/// Whether `dir` (a real folder, not a link) is an extraction folder of process `pid`.
fn ours(dir: &Path, pid: i32) -> bool {
    let real = std::fs::symlink_metadata(dir).is_ok_and(|m| m.is_dir());
    real && std::fs::read_to_string(dir.join(MARKER)).is_ok_and(|s| s.trim() == pid.to_string())
}

/// Held while an extraction folder is created or an entry written into one, and for good by
/// [`remove_own`]: a thread extracting when a signal came would otherwise leave a folder behind
/// (created after the listing, or refilled while it was being removed; seen as 1 of 3 folders
/// left after SIGINT during `simulate`).
static CREATING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Removes this process's own extraction folders (on a signal that ends it, when no destructor
/// will run); returns how many. No extraction folder is created after it: the process is
/// ending, and a thread about to create one waits for ever.
pub fn remove_own() -> usize {
    std::mem::forget(CREATING.lock().unwrap_or_else(|p| p.into_inner()));
    let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else { return 0 };
    let prefix = temp_prefix();
    let me = std::process::id() as i32;
    entries
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix) && ours(&e.path(), me))
        .filter(|e| std::fs::remove_dir_all(e.path()).is_ok())
        .count()
}

/// Removes the extraction folders of processes that no longer exist (left by a kill, a
/// signal or a crash); returns how many. Folders of live processes, and anything this program
/// did not make (no marker file of that process inside), are left alone.
pub fn remove_stale() -> usize {
    let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else { return 0 };
    let mut removed = 0;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = name.strip_prefix("codesign-").and_then(|r| r.split('-').next()).and_then(|p| p.parse::<i32>().ok()) else {
            continue;
        };
        // SAFETY: kill with signal 0 only asks whether the process exists
        let gone = pid > 0 && unsafe { libc::kill(pid, 0) } != 0 && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH);
        if gone && e.file_type().is_ok_and(|t| t.is_dir()) && ours(&e.path(), pid) && std::fs::remove_dir_all(e.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Extracts `path` (a zip; `what` names it in errors, e.g. "FMU") into a new temporary folder,
/// refusing entries that would land outside it; of the others only those `keep` accepts (by
/// their path inside the archive; None: all).
pub fn extract(path: &Path, what: &'static str, keep: Option<&dyn Fn(&Path) -> bool>) -> Result<Extracted, ArchiveError> {
    let p = || path.to_path_buf();
    let file = std::fs::File::open(path).map_err(|source| ArchiveError::Open { path: p(), source })?;
    let mut zip = zip::ZipArchive::new(file).map_err(|source| ArchiveError::NotZip { path: p(), what, source })?;
    let dir = {
        let _creating = CREATING.lock().unwrap_or_else(|p| p.into_inner());
        let dir =
            tempfile::Builder::new().prefix(&temp_prefix()).tempdir().map_err(|source| ArchiveError::TempDir { path: p(), source })?;
        std::fs::write(dir.path().join(MARKER), std::process::id().to_string())
            .map_err(|source| ArchiveError::TempDir { path: p(), source })?;
        dir
    };
    let limit = MAX_EXTRACTED.load(Ordering::Relaxed);
    // what this process has extracted already counts: the limit is the run's, not an archive's
    let before = LIVE.load(Ordering::SeqCst);
    let mut left = limit.saturating_sub(before);
    let start = left;
    let mut headers = std::fs::File::open(path).map_err(|source| ArchiveError::Open { path: p(), source })?;
    for index in 0..zip.len() {
        // an entry written while remove_own empties the folder would make it non-empty again
        let _writing = CREATING.lock().unwrap_or_else(|p| p.into_inner());
        let mut entry = zip.by_index(index).map_err(|source| ArchiveError::Entry { path: p(), index, source })?;
        let local = local_name(&mut headers, entry.header_start()).map_err(|source| ArchiveError::Open { path: p(), source })?;
        if local != entry.name_raw() {
            let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
            return Err(ArchiveError::NameMismatch { path: p(), central: text(entry.name_raw()), local: text(&local) });
        }
        let Some(rel) = entry.enclosed_name() else {
            return Err(ArchiveError::Outside { path: p(), entry: entry.name().to_string(), what });
        };
        if keep.is_some_and(|k| !k(&rel)) {
            continue;
        }
        let target = dir.path().join(&rel);
        let fail = |source: std::io::Error| ArchiveError::Write { path: p(), target: target.clone(), source };
        if entry.is_dir() {
            std::fs::create_dir_all(&target).map_err(fail)?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(fail)?;
        }
        let too_large =
            || ArchiveError::TooLarge { path: p(), entry: rel.display().to_string(), limit_mb: limit >> 20, before_mb: before >> 20 };
        // the declared size may lie: the bytes are counted as they are written too
        if entry.size() > left {
            return Err(too_large());
        }
        let mut f = std::fs::File::create(&target).map_err(fail)?;
        let n = std::io::copy(&mut std::io::Read::take(&mut entry, left + 1), &mut f).map_err(fail)?;
        if n > left {
            return Err(too_large());
        }
        left -= n;
    }
    let bytes = start - left;
    LIVE.fetch_add(bytes, Ordering::SeqCst);
    Ok(Extracted { dir, bytes })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Only folders this program made (with the marker of a process that is gone) are removed:
    /// a user's folder named like ours survives, with its files.
    #[test]
    fn only_our_own_stale_folders_are_removed() {
        let tmp = std::env::temp_dir();
        // beyond any pid_max: no such process
        let (dead, user) = (tmp.join("codesign-999999999-extract-test"), tmp.join("codesign-999999998-results"));
        for d in [&dead, &user] {
            std::fs::create_dir_all(d).unwrap();
            std::fs::write(d.join("data.csv"), "1").unwrap();
        }
        std::fs::write(dead.join(MARKER), "999999999").unwrap();
        remove_stale();
        assert!(!dead.exists(), "a stale extraction folder is removed");
        assert!(user.join("data.csv").exists(), "a folder without our marker is left alone");
        std::fs::remove_dir_all(&user).unwrap();
    }
}

//! Output files that are whole or absent: written to a temporary name beside the target
//! (unique per process and file) and renamed over it when complete, so that a full disk, a
//! crash or a kill never leaves a partial file where a good one was; and an advisory lock on
//! an output folder, so that two runs never write into one folder at once.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A file that could not be written, or a folder that is in use.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error("cannot write {path}: {source}")]
    Write { path: PathBuf, source: std::io::Error },
    #[error("{path} is in use by another run (process {pid}); wait for it to finish or choose another output folder")]
    Locked { path: PathBuf, pid: String },
    #[error("{path} is a symbolic link: the program writes only files of its own there; remove it")]
    Symlink { path: PathBuf },
    #[error("{path} would be written over the {role} it is made from; choose another output file")]
    OwnInput { path: PathBuf, role: &'static str },
}

/// Opens `path` for writing without following a symbolic link at its end (one planted there
/// would point the write at another file): a link is refused by name.
fn open_own(path: &Path, o: &mut std::fs::OpenOptions) -> Result<File, FileError> {
    use std::os::unix::fs::OpenOptionsExt;
    o.custom_flags(libc::O_NOFOLLOW).open(path).map_err(|source| {
        if source.raw_os_error() == Some(libc::ELOOP) || std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
            FileError::Symlink { path: path.to_path_buf() }
        } else {
            FileError::Write { path: path.to_path_buf(), source }
        }
    })
}

/// Refuses an output that is one of the files it is made from (`inputs`: (path, what it is)):
/// `run bb.fmu --output bb.fmu` would replace the FMU with its own table.
pub fn not_an_input(output: &Path, inputs: &[(&Path, &'static str)]) -> Result<(), FileError> {
    let canonical = |p: &Path| -> Option<PathBuf> {
        let parent = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        Some(std::fs::canonicalize(parent).ok()?.join(p.file_name()?))
    };
    let out = canonical(output);
    for (input, role) in inputs {
        let same = std::fs::canonicalize(input).ok().is_some_and(|i| out.as_ref() == Some(&i));
        if same {
            return Err(FileError::OwnInput { path: output.to_path_buf(), role });
        }
    }
    Ok(())
}

fn write_err(path: &Path) -> impl FnOnce(std::io::Error) -> FileError + '_ {
    move |source| FileError::Write { path: path.to_path_buf(), source }
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// The temporaries being written now, for [`remove_temporaries`] when a signal ends the
/// process (no destructor runs then).
static LIVE: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn forget_temporary(tmp: &Path) {
    LIVE.lock().unwrap_or_else(|e| e.into_inner()).retain(|p| p != tmp);
}

/// Removes the temporaries being written (on a signal that ends the process mid-write, e.g.
/// a SIGTERM while a checkpoint is written); returns how many.
pub fn remove_temporaries() -> usize {
    remove_live(&|_| true)
}

fn remove_live(which: &dyn Fn(&Path) -> bool) -> usize {
    let mut live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    let (gone, kept): (Vec<PathBuf>, Vec<PathBuf>) = std::mem::take(&mut *live).into_iter().partition(|p| which(p));
    *live = kept;
    gone.iter().filter(|p| std::fs::remove_file(p).is_ok()).count()
}

/// A temporary name beside `path`: hidden, and unique per process and call.
fn temporary(path: &Path) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

/// A file being written: `commit` puts it in place; dropped uncommitted, it is removed and the
/// target is untouched.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<std::io::BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `path` (its folder is created).
    pub fn create(path: &Path) -> Result<AtomicFile, FileError> {
        if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d).map_err(write_err(d))?;
        }
        let tmp = temporary(path);
        // a new file of our own: never one that exists, nor a link planted under its name
        let f = open_own(&tmp, std::fs::OpenOptions::new().write(true).create_new(true))?;
        LIVE.lock().unwrap_or_else(|e| e.into_inner()).push(tmp.clone());
        Ok(AtomicFile { path: path.into(), tmp, file: Some(std::io::BufWriter::new(f)) })
    }

    /// Flushes, syncs and renames the file over its target.
    pub fn commit(mut self) -> Result<(), FileError> {
        let path = self.path.clone();
        let w = self.file.take().expect("committed once");
        let done = w
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|f| f.sync_all())
            .and_then(|()| std::fs::rename(&self.tmp, &self.path))
            .map_err(write_err(&path));
        // a full disk or a file-size limit fails the flush: the temporary goes too
        if done.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        forget_temporary(&self.tmp);
        done
    }

    /// Renames what was written to `other` (e.g. a `.partial` beside the target) instead;
    /// when nothing was written, removes it (an empty file would only mislead) and says false.
    pub fn keep_as(mut self, other: &Path) -> Result<bool, FileError> {
        if let Some(mut w) = self.file.take() {
            let _ = w.flush();
        }
        forget_temporary(&self.tmp);
        if std::fs::metadata(&self.tmp).is_ok_and(|m| m.len() == 0) {
            let _ = std::fs::remove_file(&self.tmp);
            return Ok(false);
        }
        let kept = std::fs::rename(&self.tmp, other).map_err(write_err(other));
        if kept.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        kept.map(|()| true)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.as_mut().expect("not committed").write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.as_mut().expect("not committed").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
            forget_temporary(&self.tmp);
        }
    }
}

/// Writes `bytes` to `path` whole (or leaves what was there).
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(write_err(path))?;
    f.commit()
}

/// An advisory lock on an output folder for the life of the value (`flock` on
/// `DIR/.codesign.lock`, released by the kernel when the process ends, even by kill -9).
pub struct FolderLock {
    _file: File,
}

impl FolderLock {
    /// Locks `dir` (created if missing), or says which process holds it.
    pub fn acquire(dir: &Path) -> Result<FolderLock, FileError> {
        std::fs::create_dir_all(dir).map_err(write_err(dir))?;
        let path = dir.join(".codesign.lock");
        let mut file = open_own(&path, std::fs::OpenOptions::new().create(true).truncate(false).read(true).write(true))?;
        use std::os::fd::AsRawFd;
        // SAFETY: flock on a descriptor this function owns; LOCK_NB never blocks
        let r = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
        if r != 0 {
            let pid = std::fs::read_to_string(&path).unwrap_or_default().trim().to_string();
            return Err(FileError::Locked { path: dir.into(), pid: if pid.is_empty() { "unknown".into() } else { pid } });
        }
        file.set_len(0).map_err(write_err(&path))?;
        write!(file, "{}", std::process::id()).map_err(write_err(&path))?;
        Ok(FolderLock { _file: file })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lock file or a temporary name planted as a link to another file: refused, naming it,
    /// and the other file untouched.
    #[test]
    fn links_planted_in_an_output_folder_are_not_followed() {
        let d = tempfile::tempdir().unwrap();
        let victim = d.path().join("victim.txt");
        std::fs::write(&victim, "keep me").unwrap();
        let out = d.path().join("out");
        std::fs::create_dir(&out).unwrap();
        std::os::unix::fs::symlink(&victim, out.join(".codesign.lock")).unwrap();
        let e = FolderLock::acquire(&out).err().expect("refused").to_string();
        assert!(e.contains(".codesign.lock is a symbolic link"), "{e}");
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
        let mut o = std::fs::OpenOptions::new();
        let e = open_own(&out.join(".codesign.lock"), o.write(true).create_new(true)).err().unwrap().to_string();
        assert!(e.contains("symbolic link"), "{e}");
    }

    /// An output that is its own input is refused, by whatever path it is named.
    #[test]
    fn an_output_may_not_be_its_input() {
        let d = tempfile::tempdir().unwrap();
        let fmu = d.path().join("bb.fmu");
        std::fs::write(&fmu, "zip").unwrap();
        let again = d.path().join("sub/../bb.fmu");
        std::fs::create_dir(d.path().join("sub")).unwrap();
        let e = not_an_input(&again, &[(&fmu, "FMU")]).unwrap_err().to_string();
        assert!(e.contains("would be written over the FMU it is made from"), "{e}");
        assert!(not_an_input(&d.path().join("bb.csv"), &[(&fmu, "FMU")]).is_ok());
        assert_eq!(std::fs::read_to_string(&fmu).unwrap(), "zip");
    }

    #[test]
    fn a_file_is_whole_or_the_old_one_stays() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("sub/a.csv");
        write(&p, b"good\n").unwrap();
        {
            let mut f = AtomicFile::create(&p).unwrap();
            f.write_all(b"half").unwrap();
            // dropped without commit: a failed run
        }
        assert_eq!(std::fs::read(&p).unwrap(), b"good\n");
        let names: Vec<_> = std::fs::read_dir(p.parent().unwrap()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "no temporary left: {names:?}");
        let mut f = AtomicFile::create(&p).unwrap();
        f.write_all(b"new\n").unwrap();
        f.commit().unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new\n");
    }

    /// What a signal's cleanup removes: the temporaries being written, nothing committed.
    #[test]
    fn a_signal_mid_write_leaves_no_temporary() {
        let d = tempfile::tempdir().unwrap();
        let (done, busy) = (d.path().join("done.json"), d.path().join("checkpoint.json"));
        write(&done, b"kept").unwrap();
        let mut f = AtomicFile::create(&busy).unwrap();
        f.write_all(b"half a checkpoint").unwrap();
        f.flush().unwrap();
        // (the tests run at once: only this test's folder)
        assert_eq!(remove_live(&|p| p.starts_with(d.path())), 1);
        let names: Vec<_> = std::fs::read_dir(d.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, ["done.json"], "only the committed file is left");
        std::mem::forget(f);
    }

    #[test]
    fn a_locked_folder_is_refused_until_released() {
        let d = tempfile::tempdir().unwrap();
        let a = FolderLock::acquire(d.path()).unwrap();
        // flock is per open file description: a second open in this process conflicts too
        let e = FolderLock::acquire(d.path()).err().unwrap().to_string();
        assert!(e.contains("in use by another run") && e.contains(&std::process::id().to_string()), "{e}");
        drop(a);
        assert!(FolderLock::acquire(d.path()).is_ok());
    }
}

//! FMUs exported by pythonfmu embed a Python interpreter but do not link libpython: its
//! symbols must already be loaded, globally, when the FMU binary is. This finds and loads it.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Does this binary call into Python without linking libpython itself?
pub fn needs_libpython(lib: &Path) -> bool {
    let Ok(bytes) = std::fs::read(lib) else { return false };
    let has = |pat: &[u8]| bytes.windows(pat.len()).any(|w| w == pat);
    // a linked libpython appears as a NEEDED name such as libpython3.11.so.1.0
    has(b"Py_Initialize") && !has(b"libpython3.") && !has(b"libpython2.")
}

fn find() -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os("CODESIGN_LIBPYTHON") {
        return Ok(PathBuf::from(p));
    }
    let code =
        "import os, sysconfig; print(os.path.join(sysconfig.get_config_var('LIBDIR') or '', sysconfig.get_config_var('LDLIBRARY') or ''))";
    let out = std::process::Command::new("python3")
        .args(["-c", code])
        .output()
        .map_err(|e| format!("cannot run python3 to locate libpython: {e}"))?;
    let p = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    let shared = p.extension().is_some_and(|e| e == "so") || p.to_string_lossy().contains(".so.");
    if shared && p.exists() {
        return Ok(p);
    }
    Err(format!("python3 reports '{}', which is not a shared libpython (Python built without --enable-shared?)", p.display()))
}

/// Loads libpython with RTLD_GLOBAL once per process; the error says why it could not.
pub fn ensure_loaded() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        let p = find()?;
        let c = std::ffi::CString::new(p.to_string_lossy().as_bytes()).map_err(|e| e.to_string())?;
        // SAFETY: dlopen with a valid C string; the handle is kept for the process's life.
        let h = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_GLOBAL) };
        if h.is_null() {
            // SAFETY: dlerror returns the message of the failed dlopen (a valid C string)
            let why = unsafe { std::ffi::CStr::from_ptr(libc::dlerror()) }.to_string_lossy().into_owned();
            return Err(format!("dlopen({}) failed: {why}", p.display()));
        }
        Ok(())
    })
    .clone()
}

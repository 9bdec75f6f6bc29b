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

/// The loaded libpython's handle (as an address: handles are process-wide).
static HANDLE: OnceLock<Result<usize, String>> = OnceLock::new();

/// Loads libpython with RTLD_GLOBAL once per process; the error says why it could not.
pub fn ensure_loaded() -> Result<(), String> {
    HANDLE
        .get_or_init(|| {
            let p = find()?;
            let c = std::ffi::CString::new(p.to_string_lossy().as_bytes()).map_err(|e| e.to_string())?;
            // SAFETY: dlopen with a valid C string; the handle is kept for the process's life.
            let h = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_GLOBAL) };
            if h.is_null() {
                // SAFETY: dlerror returns the message of the failed dlopen (a valid C string)
                let why = unsafe { std::ffi::CStr::from_ptr(libc::dlerror()) }.to_string_lossy().into_owned();
                return Err(format!("dlopen({}) failed: {why}", p.display()));
            }
            Ok(h as usize)
        })
        .clone()
        .map(|_| ())
}

thread_local! {
    static ATTACHED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Gives this thread a Python thread state for its whole life, without holding the GIL.
///
/// pythonfmu wraps every FMI call in `PyGILState_Ensure`/`Release`; on a thread Python does
/// not know, each pair creates and destroys a thread state (with a 16 KiB data stack mapped
/// and unmapped), which took a third of an evaluation of a pythonfmu plant at 1 ms steps.
/// With the thread registered once, each pair only takes and releases the GIL, as it does
/// under FMPy. Called after an instance of such an FMU exists (the interpreter is running);
/// does nothing before libpython is loaded, or when it is not initialised.
pub fn attach_thread() {
    let Some(Ok(h)) = HANDLE.get() else { return };
    if ATTACHED.get() {
        return;
    }
    let h = *h as *mut libc::c_void;
    let sym = |name: &std::ffi::CStr| {
        // SAFETY: dlsym on the live libpython handle with a NUL-terminated name
        unsafe { libc::dlsym(h, name.as_ptr()) }
    };
    let (is_init, ensure, save) = (sym(c"Py_IsInitialized"), sym(c"PyGILState_Ensure"), sym(c"PyEval_SaveThread"));
    if is_init.is_null() || ensure.is_null() || save.is_null() {
        return;
    }
    // SAFETY: the symbols are libpython's C API functions of these signatures
    // (int Py_IsInitialized(void); PyGILState_STATE PyGILState_Ensure(void), an enum;
    // PyThreadState *PyEval_SaveThread(void)).
    unsafe {
        let is_init: extern "C" fn() -> libc::c_int = std::mem::transmute(is_init);
        let ensure: extern "C" fn() -> libc::c_int = std::mem::transmute(ensure);
        let save: extern "C" fn() -> *mut libc::c_void = std::mem::transmute(save);
        if is_init() == 0 {
            return;
        }
        // a new thread state for this thread, with the GIL; then the GIL released and the
        // state kept, so later Ensure/Release pairs find it
        ensure();
        save();
    }
    ATTACHED.set(true);
}

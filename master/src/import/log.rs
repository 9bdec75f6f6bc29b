//! The FMU's log messages, kept per instance. Both standards pass a pointer of the master's
//! choosing back with every message (FMI 2.0 `componentEnvironment`, FMI 3.0
//! `instanceEnvironment`): it points to that instance's [`Sink`], so no process-wide logger
//! or registry is involved. FMI 2.0's variadic logger is a C shim (`logger.c`).

use fmi::fmi2::binding as b2;
use fmi::fmi3::binding as b3;
use std::collections::VecDeque;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::Mutex;

/// Messages kept per instance (the most recent); errors carry them.
const KEEP: usize = 32;

#[derive(Default)]
pub struct Sink(Mutex<VecDeque<String>>);

impl Sink {
    pub fn push(&self, msg: String) {
        let mut v = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if v.len() == KEEP {
            v.pop_front();
        }
        v.push_back(msg);
    }

    pub fn all(&self) -> Vec<String> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).iter().cloned().collect()
    }

    /// The pointer both standards hand back with every message.
    /// Boxed by each instance, so the address stays put while the instance lives.
    pub fn env(&self) -> *mut c_void {
        self as *const Sink as *mut c_void
    }
}

/// `category` and `message` as one line, the category first (it says why the FMU spoke).
///
/// # Safety
/// Each pointer is null or a NUL-terminated string valid for the call.
unsafe fn line(category: *const c_char, message: *const c_char) -> String {
    // SAFETY: the caller's contract
    let text = |p: *const c_char| if p.is_null() { String::new() } else { unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned() };
    let (cat, msg) = (text(category), text(message));
    if cat.is_empty() {
        msg
    } else {
        format!("[{cat}] {msg}")
    }
}

/// # Safety
/// `env` is null or the [`Sink::env`] of a live instance.
unsafe fn deliver(env: *mut c_void, category: *const c_char, message: *const c_char) {
    if env.is_null() || message.is_null() {
        return;
    }
    // a panic must not unwind into the FMU's C code; a message lost is the lesser harm
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: the caller's contract; the sink outlives its instance's calls
        let sink = unsafe { &*(env as *const Sink) };
        // SAFETY: the standards pass NUL-terminated strings or null
        sink.push(unsafe { line(category, message) });
    });
}

/// Called by the C shim with the formatted message. Every status is accepted, Pending and
/// numbers outside the standard included: a log callback has nothing to refuse.
#[no_mangle]
unsafe extern "C" fn fmi_master_fmi2_log(
    env: *mut c_void,
    _instance: *const c_char,
    _status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: env is the sink pointer the master passed as componentEnvironment
    unsafe { deliver(env, category, message) }
}

extern "C" {
    /// `logger.c`; typed as the header's `fmi2CallbackLogger` (checked below).
    fn fmi_master_fmi2_logger(
        env: b2::fmi2ComponentEnvironment,
        instance: b2::fmi2String,
        status: b2::fmi2Status,
        category: b2::fmi2String,
        message: b2::fmi2String,
        ...
    );
}

/// The FMI 2.0 logger for `fmi2CallbackFunctions`.
pub const FMI2_LOGGER: b2::fmi2CallbackLogger = Some(fmi_master_fmi2_logger);

/// The FMI 3.0 log callback, typed as the header's `fmi3LogMessageCallback`.
pub const FMI3_LOGGER: b3::fmi3LogMessageCallback = Some(fmi3_log);

unsafe extern "C" fn fmi3_log(
    env: b3::fmi3InstanceEnvironment,
    _status: b3::fmi3Status,
    category: b3::fmi3String,
    message: b3::fmi3String,
) {
    // SAFETY: env is the sink pointer the master passed as instanceEnvironment
    unsafe { deliver(env, category, message) }
}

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

/// Messages an FMU logged with a null environment pointer (a bug in the FMU, but its reason
/// for an error all the same), with the instance name it gave (FMI 2.0; None in FMI 3.0,
/// whose callback has no name): the only state shared between instances, read by
/// [`Sink::all`] of the instance of that name (the master's names are unique per process).
static ORPHANS: Mutex<VecDeque<(u64, Option<String>, String)>> = Mutex::new(VecDeque::new());
/// Orphan messages so far: each is numbered, so that an instance claims the unnamed ones
/// logged while it lived, not those of FMUs before it.
static ORPHANS_SEEN: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

#[derive(Default)]
pub struct Sink {
    messages: Mutex<VecDeque<String>>,
    /// the instance's name, to claim its messages logged without the environment pointer
    instance: String,
    /// orphan messages logged before this instance
    since: u64,
}

fn bounded<T>(q: &mut VecDeque<T>, x: T) {
    if q.len() == KEEP {
        q.pop_front();
    }
    q.push_back(x);
}

impl Sink {
    pub fn named(instance: &str) -> Sink {
        let since = ORPHANS_SEEN.load(std::sync::atomic::Ordering::Relaxed);
        Sink { messages: Mutex::default(), instance: instance.into(), since }
    }

    pub fn push(&self, msg: String) {
        bounded(&mut self.messages.lock().unwrap_or_else(|e| e.into_inner()), msg);
    }

    /// The instance's messages, and those logged without an environment pointer under its
    /// name (or under none), marked as such.
    pub fn all(&self) -> Vec<String> {
        let mut out: Vec<String> = self.messages.lock().unwrap_or_else(|e| e.into_inner()).iter().cloned().collect();
        let orphans = ORPHANS.lock().unwrap_or_else(|e| e.into_inner());
        for (seq, name, msg) in orphans.iter() {
            match name {
                Some(n) if *n == self.instance => out.push(format!("{msg} (logged with a null componentEnvironment)")),
                None if *seq >= self.since => out.push(format!("{msg} (logged by an FMU with a null instanceEnvironment)")),
                _ => {}
            }
        }
        out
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
/// `env` is null or the [`Sink::env`] of a live instance; `instance` null or a NUL-terminated
/// string valid for the call.
unsafe fn deliver(env: *mut c_void, instance: *const c_char, category: *const c_char, message: *const c_char) {
    if message.is_null() {
        return;
    }
    if env.is_null() {
        let _ = std::panic::catch_unwind(|| {
            // SAFETY: the caller's contract
            let name = (!instance.is_null()).then(|| unsafe { CStr::from_ptr(instance) }.to_string_lossy().into_owned());
            // SAFETY: the standards pass NUL-terminated strings or null
            let line = unsafe { line(category, message) };
            let seq = ORPHANS_SEEN.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            bounded(&mut ORPHANS.lock().unwrap_or_else(|e| e.into_inner()), (seq, name, line));
        });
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
    instance: *const c_char,
    _status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: env is the sink pointer the master passed as componentEnvironment (or null)
    unsafe { deliver(env, instance, category, message) }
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
    // SAFETY: env is the sink pointer the master passed as instanceEnvironment (or null)
    unsafe { deliver(env, std::ptr::null(), category, message) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CString;

    fn orphan(instance: Option<&str>, msg: &str) {
        let (i, m, c) = (instance.map(|s| CString::new(s).unwrap()), CString::new(msg).unwrap(), CString::new("logStatusError").unwrap());
        // SAFETY: null environment; NUL-terminated strings that outlive the call
        unsafe { deliver(std::ptr::null_mut(), i.as_ref().map_or(std::ptr::null(), |s| s.as_ptr()), c.as_ptr(), m.as_ptr()) };
    }

    /// A message logged with a null environment goes to the instance of its name (FMI 2.0);
    /// one without a name (FMI 3.0) to the instances that lived when it was logged.
    #[test]
    fn null_environment_messages_are_claimed_by_their_instance() {
        orphan(None, "before anyone");
        let (a, b) = (Sink::named("log_test_a#0"), Sink::named("log_test_b#0"));
        orphan(Some("log_test_a#0"), "a's reason");
        orphan(None, "nameless");
        let (ma, mb) = (a.all().join(" | "), b.all().join(" | "));
        assert!(ma.contains("[logStatusError] a's reason (logged with a null componentEnvironment)"), "{ma}");
        assert!(!mb.contains("a's reason") && mb.contains("nameless") && !mb.contains("before anyone"), "{mb}");
        let later = Sink::named("log_test_c#0");
        assert!(!later.all().iter().any(|m| m.contains("nameless")));
    }
}

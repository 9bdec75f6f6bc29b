//! The FMU's log messages, kept per instance. FMI 2.0 and 3.0 pass a pointer of the master's
//! choosing back with every message (FMI 2.0 `componentEnvironment`, FMI 3.0
//! `instanceEnvironment`): it points to that instance's [`Sink`], so no process-wide logger
//! is involved. FMI 1.0 passes only the component and the instance name: its messages find
//! their sink by name in [`NAMED`] (the master's names are unique per process). The variadic
//! loggers of FMI 1.0 and 2.0 are C shims (`logger.c`).

use fmi::fmi2::binding as b2;
use fmi::fmi3::binding as b3;
use std::collections::VecDeque;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::Mutex;

/// Messages kept per instance (the most recent); errors carry them.
const KEEP: usize = 32;

/// Messages an FMU logged with a null environment pointer (a bug in the FMU, but its reason
/// for an error all the same), with the instance name it gave (FMI 2.0; None in FMI 3.0,
/// whose callback has no name) and a note saying how it came: read by [`Sink::all`] of the
/// instance of that name (the master's names are unique per process).
static ORPHANS: Mutex<VecDeque<Orphan>> = Mutex::new(VecDeque::new());

/// (number, instance name, message, how it came)
type Orphan = (u64, Option<String>, String, &'static str);

/// The sinks of the live FMI 1.0 instances by instance name (the address of each boxed sink).
static NAMED: Mutex<Vec<(String, usize)>> = Mutex::new(Vec::new());

/// An FMI 1.0 instance's entry in [`NAMED`], removed on drop: it must drop before its sink.
pub struct Named(String);

impl Named {
    /// `sink` must stay where it is until the returned entry is dropped (it is boxed).
    pub fn register(name: &str, sink: &Sink) -> Named {
        NAMED.lock().unwrap_or_else(|e| e.into_inner()).push((name.into(), sink as *const Sink as usize));
        Named(name.into())
    }
}

impl Drop for Named {
    fn drop(&mut self) {
        NAMED.lock().unwrap_or_else(|e| e.into_inner()).retain(|(n, _)| *n != self.0);
    }
}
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
        for (seq, name, msg, how) in orphans.iter() {
            let mine = match name {
                Some(n) => *n == self.instance,
                None => *seq >= self.since,
            };
            if mine {
                out.push(format!("{msg} ({how})"));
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
            let how =
                if name.is_some() { "logged with a null componentEnvironment" } else { "logged by an FMU with a null instanceEnvironment" };
            orphan(name, line, how);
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

fn orphan(name: Option<String>, line: String, how: &'static str) {
    let seq = ORPHANS_SEEN.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    bounded(&mut ORPHANS.lock().unwrap_or_else(|e| e.into_inner()), (seq, name, line, how));
}

/// Called by the FMI 1.0 C shim with the formatted message: to the sink of the instance
/// named, else kept for the instances alive now (an FMU that logs under another name).
#[no_mangle]
unsafe extern "C" fn fmi_master_fmi1_log(instance: *const c_char, _status: c_int, category: *const c_char, message: *const c_char) {
    if message.is_null() {
        return;
    }
    // a panic must not unwind into the FMU's C code; a message lost is the lesser harm
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: the standard passes NUL-terminated strings or null
        let line = unsafe { line(category, message) };
        // SAFETY: as above
        let name = (!instance.is_null()).then(|| unsafe { CStr::from_ptr(instance) }.to_string_lossy().into_owned());
        let named = NAMED.lock().unwrap_or_else(|e| e.into_inner());
        match named.iter().find(|(n, _)| Some(n) == name.as_ref()) {
            // SAFETY: a registered sink lives until its entry is removed, which takes this lock
            Some(&(_, sink)) => unsafe { &*(sink as *const Sink) }.push(line),
            None => {
                drop(named);
                let line = format!("{line} [instance '{}']", name.unwrap_or_default());
                orphan(None, line, "logged by an FMI 1.0 FMU under a name the master did not give it");
            }
        }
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

extern "C" {
    /// `logger.c`; typed as FMI 1.0's `fmiCallbackLogger` (checked below).
    fn fmi_master_fmi1_logger(
        component: super::fmi1::Component,
        instance: super::fmi1::FmiString,
        status: super::fmi1::FmiStatus,
        category: super::fmi1::FmiString,
        message: super::fmi1::FmiString,
        ...
    );
}

/// The FMI 1.0 logger for both interfaces' `fmiCallbackFunctions`.
pub const FMI1_LOGGER: super::fmi1::Logger = fmi_master_fmi1_logger;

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

    /// FMI 1.0 messages reach the sink registered under the instance name they give, while
    /// it is registered; one under a name nobody has goes to the instances alive, named.
    #[test]
    fn fmi1_messages_find_their_instance_by_name() {
        let log = |instance: &str, msg: &str| {
            let (i, m, c) = (CString::new(instance).unwrap(), CString::new(msg).unwrap(), CString::new("logStatusError").unwrap());
            // SAFETY: NUL-terminated strings that outlive the call
            unsafe { fmi_master_fmi1_log(i.as_ptr(), 3, c.as_ptr(), m.as_ptr()) };
        };
        let (a, b) = (Box::new(Sink::named("fmi1_test_a#0")), Box::new(Sink::named("fmi1_test_b#0")));
        let named_a = Named::register("fmi1_test_a#0", &a);
        let _named_b = Named::register("fmi1_test_b#0", &b);
        log("fmi1_test_a#0", "a's reason");
        log("someone else", "stray");
        let (ma, mb) = (a.all().join(" | "), b.all().join(" | "));
        assert!(ma.starts_with("[logStatusError] a's reason") && !mb.contains("a's reason"), "{ma} / {mb}");
        assert!(mb.contains("stray [instance 'someone else'] (logged by an FMI 1.0 FMU under a name"), "{mb}");
        drop(named_a);
        log("fmi1_test_a#0", "after its end");
        // no longer the sink's own message: a stray one, for whoever is alive
        assert!(!a.all().iter().any(|m| m == "[logStatusError] after its end"));
        assert!(b.all().iter().any(|m| m.starts_with("[logStatusError] after its end [instance 'fmi1_test_a#0']")));
    }
}

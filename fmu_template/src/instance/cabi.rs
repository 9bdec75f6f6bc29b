//! Helpers of the C entry points: the guard every call runs in (null instance, refusal after
//! Fatal, a panic turned into Fatal), C arrays and strings, resource locations.

use super::state::Mode;
use super::{Instance, Status};
use crate::Model;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs one C entry point: null check, refusal after Fatal, and a panic turned into Fatal.
/// Inlined into every entry point: get/set/doStep run several times per communication
/// step, and a non-inlined guard with its closure cost as much as the work itself.
///
/// # Safety
/// `ptr` is null or an instance this library handed out and has not freed, used by no other
/// call at the same time (the standards' preconditions).
#[inline(always)]
pub unsafe fn guard<M: Model>(ptr: *mut Instance<M>, fname: &str, f: impl FnOnce(&mut Instance<M>) -> Result<Status, Status>) -> Status {
    if ptr.is_null() {
        return Status::Error;
    }
    // SAFETY: non-null, so a live instance of ours (the caller's contract)
    let inst = unsafe { &mut *ptr };
    if inst.core.mode == Mode::Fatal {
        return after_fatal(inst, fname);
    }
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(Ok(s)) | Ok(Err(s)) => s,
        Err(payload) => on_panic(ptr, fname, payload),
    }
}

#[cold]
#[inline(never)]
fn after_fatal<M: Model>(inst: &Instance<M>, fname: &str) -> Status {
    inst.log(Status::Error, "logStatusError", &format!("{fname}: the instance is in Fatal state; only FreeInstance is allowed"));
    Status::Error
}

#[cold]
#[inline(never)]
fn on_panic<M: Model>(ptr: *mut Instance<M>, fname: &str, payload: Box<dyn std::any::Any + Send>) -> Status {
    let msg = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    // SAFETY: as in guard; the closure that panicked no longer holds the reference
    let inst = unsafe { &mut *ptr };
    inst.core.mode = Mode::Fatal;
    inst.log(Status::Fatal, "logStatusFatal", &format!("{fname}: internal error (panic): {msg}"));
    Status::Fatal
}

/// Catches a panic in functions that return no status (instantiate, free).
pub fn no_panic<T>(default: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(default)
}

/// A C array as a slice, refusing a null pointer with elements.
///
/// # Safety
/// `p` must be null or point to `n` valid elements.
pub unsafe fn c_slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-null with n valid elements (the caller's contract)
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// # Safety
/// `p` must be null or point to `n` valid elements that nothing else reads or writes.
pub unsafe fn c_slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-null with n valid, unaliased elements (the caller's contract)
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// Resolves the resource location (`file:` URI in FMI 2.0, a path in FMI 3.0) to a folder.
pub fn resource_dir(loc: &str) -> Option<std::path::PathBuf> {
    let path = if let Some(rest) = loc.strip_prefix("file://") {
        // file:///abs or file://localhost/abs
        let rest = rest.strip_prefix("localhost").unwrap_or(rest);
        percent_decode(rest)
    } else if let Some(rest) = loc.strip_prefix("file:") {
        percent_decode(rest)
    } else {
        loc.to_string()
    };
    let p = std::path::PathBuf::from(path);
    p.is_dir().then_some(p)
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        // by bytes: slicing the str after a '%' could split a multi-byte character
        let hex = |k: usize| b.get(k).and_then(|&c| (c as char).to_digit(16));
        if let (b'%', Some(hi), Some(lo)) = (b[i], hex(i + 1), hex(i + 2)) {
            out.push((hi * 16 + lo) as u8);
            i += 3;
            continue;
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

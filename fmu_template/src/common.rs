//! The entry points FMI 2.0 and FMI 3.0 share but for their names and C types: each
//! standard's file passes its function name (for messages) and converts its arguments.
//!
//! Every function here takes an instance pointer `c` that is null or an instance this library
//! handed out and has not freed, and C arrays that are null or hold the elements their count
//! says: the standards' preconditions, which the exported functions pass on.

use crate::instance::cabi::{c_slice, c_slice_mut, guard, no_panic};
use crate::instance::{Core, Instance, Interface, Status};
use crate::{CStatus, Model};
use std::ffi::{c_char, c_void, CStr};

pub fn st(r: Result<(), Status>) -> Result<Status, Status> {
    r.map(|_| Status::Ok)
}

/// # Safety
/// `p` is null or a NUL-terminated string.
pub unsafe fn cstr<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-null, NUL-terminated (the caller's contract)
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

pub fn inst<M: Model>(c: *mut c_void) -> *mut Instance<M> {
    c as *mut Instance<M>
}

/// Runs `f` on the instance behind `c` inside the guard (see [`guard`]).
///
/// # Safety
/// `c` is null or a live instance of this library.
#[inline(always)]
pub unsafe fn with<M: Model>(c: *mut c_void, fname: &str, f: impl FnOnce(&mut Instance<M>) -> Result<Status, Status>) -> CStatus {
    // SAFETY: the caller's contract
    unsafe { guard(inst::<M>(c), fname, f) as CStatus }
}

/// # Safety
/// `c` is null or a live instance of this library, not used after this call.
pub unsafe fn free_instance<M: Model>(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: the instance was boxed by instantiate and is freed once, here
        no_panic((), || drop(unsafe { Box::from_raw(inst::<M>(c)) }));
    }
}

/// A call with no arguments but the instance.
///
/// # Safety
/// `c` is null or a live instance of this library.
pub unsafe fn plain<M: Model>(c: *mut c_void, fname: &str, f: fn(&mut Instance<M>) -> Result<(), Status>) -> CStatus {
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, |i| st(f(i))) }
}

/// A Model Exchange call with no arguments but the instance.
///
/// # Safety
/// `c` is null or a live instance of this library.
pub unsafe fn plain_me<M: Model>(c: *mut c_void, fname: &str, f: fn(&mut Instance<M>) -> Result<(), Status>) -> CStatus {
    // SAFETY: the caller's contract
    unsafe {
        with::<M>(c, fname, |i| {
            i.only(fname, Interface::ModelExchange)?;
            st(f(i))
        })
    }
}

/// # Safety
/// `c` as in [`plain`]; `cats` is null or holds `n` strings.
pub unsafe fn set_debug_logging<M: Model>(c: *mut c_void, fname: &str, on: bool, n: usize, cats: *const *const c_char) -> CStatus {
    let body = |i: &mut Instance<M>| {
        // SAFETY: the caller's contract
        let cats = unsafe { c_slice(cats, n) }.ok_or_else(|| i.fail(format!("{fname}: categories is null")))?;
        for &p in cats {
            // SAFETY: each category is a C string (the caller's contract)
            let name = unsafe { cstr(p) }.unwrap_or("");
            if !crate::instance::LOG_CATEGORIES.iter().any(|(c, _)| *c == name) {
                return Err(i.fail(format!("{fname}: unknown log category '{name}'")));
            }
        }
        i.logging_on = on;
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// `enter`, `term`: the standard's boolean outputs, written as `yes`/`no`.
///
/// # Safety
/// `c` as in [`plain`]; `enter` and `term` are null or valid places to write.
pub unsafe fn completed_integrator_step<M: Model, B: Copy>(
    c: *mut c_void,
    fname: &str,
    enter: *mut B,
    term: *mut B,
    yes: B,
    no: B,
) -> CStatus {
    let body = |i: &mut Instance<M>| {
        i.only(fname, Interface::ModelExchange)?;
        if enter.is_null() || term.is_null() {
            return Err(i.fail(format!("{fname}: a null output argument")));
        }
        let event = i.completed_integrator_step()?;
        // SAFETY: both checked non-null, valid places (the caller's contract)
        unsafe {
            *enter = if event { yes } else { no };
            *term = no;
        }
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// # Safety
/// `c` as in [`plain`].
pub unsafe fn set_time<M: Model>(c: *mut c_void, fname: &str, t: f64) -> CStatus {
    let body = |i: &mut Instance<M>| {
        i.only(fname, Interface::ModelExchange)?;
        st(i.set_time(t))
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// `arg`: the standard's name of the array, for the message.
///
/// # Safety
/// `c` as in [`plain`]; `x` is null or holds `nx` values.
pub unsafe fn set_continuous_states<M: Model>(c: *mut c_void, fname: &str, arg: &str, x: *const f64, nx: usize) -> CStatus {
    let body = |i: &mut Instance<M>| {
        i.only(fname, Interface::ModelExchange)?;
        // SAFETY: the caller's contract
        let x = unsafe { c_slice(x, nx) }.ok_or_else(|| i.fail(format!("{fname}: {arg} is null")))?;
        st(i.set_states(x))
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// A state-vector getter of the instance (states, derivatives, nominals).
pub type VectorGetter<M> = fn(&mut Instance<M>, &str, &mut [f64]) -> Result<(), Status>;

/// The state-vector getters (states, derivatives, nominals).
///
/// # Safety
/// `c` as in [`plain`]; `x` is null or has room for `nx` values.
pub unsafe fn vector<M: Model>(c: *mut c_void, fname: &str, x: *mut f64, nx: usize, f: VectorGetter<M>) -> CStatus {
    let body = |i: &mut Instance<M>| {
        i.only(fname, Interface::ModelExchange)?;
        // SAFETY: the caller's contract
        let x = unsafe { c_slice_mut(x, nx) }.ok_or_else(|| i.fail(format!("{fname}: array is null")))?;
        st(f(i, fname, x))
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// This model family has no event indicators. `arg`: the standard's name of their count.
///
/// # Safety
/// `c` as in [`plain`].
pub unsafe fn get_event_indicators<M: Model>(c: *mut c_void, fname: &str, arg: &str, ni: usize) -> CStatus {
    let body = |i: &mut Instance<M>| {
        i.only(fname, Interface::ModelExchange)?;
        if ni != 0 {
            return Err(i.fail(format!("{fname}: {arg} = {ni}, but this model has no event indicators")));
        }
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

// FMU states, named after the function the host called. A state pointer is null or one that
// get/deserialize below boxed and free has not yet freed.

/// # Safety
/// `c` as in [`plain`]; `state` is null or a valid place holding null or a state of ours.
pub unsafe fn get_fmu_state<M: Model>(c: *mut c_void, state: *mut *mut c_void, fname: &str) -> CStatus {
    let body = |i: &mut Instance<M>| {
        if state.is_null() {
            return Err(i.fail(format!("{fname}: FMUstate is null")));
        }
        // SAFETY: the caller's contract (see above)
        unsafe { store(state, i.snapshot()) };
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// Puts `core` into the state `*state` points to, boxing a new one when it is null.
///
/// # Safety
/// `state` is a valid place holding null or a state of ours.
unsafe fn store(state: *mut *mut c_void, core: Core) {
    // SAFETY: the caller's contract
    unsafe {
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(core)) as *mut c_void;
        } else {
            *(*state as *mut Core) = core;
        }
    }
}

/// # Safety
/// `c` as in [`plain`]; `state` is null or a state of ours.
pub unsafe fn set_fmu_state<M: Model>(c: *mut c_void, state: *mut c_void, fname: &str) -> CStatus {
    let body = |i: &mut Instance<M>| {
        if state.is_null() {
            return Err(i.fail(format!("{fname}: FMUstate is null")));
        }
        // SAFETY: a state of ours (the caller's contract)
        let core = unsafe { &*(state as *const Core) }.clone();
        st(i.restore(&core, fname))
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// # Safety
/// `c` as in [`plain`]; `state` is null or a valid place holding null or a state of ours.
pub unsafe fn free_fmu_state<M: Model>(c: *mut c_void, state: *mut *mut c_void, fname: &str) -> CStatus {
    let body = |_: &mut Instance<M>| {
        // SAFETY: a state of ours, boxed by store and freed once (the caller's contract)
        unsafe {
            if !state.is_null() && !(*state).is_null() {
                drop(Box::from_raw(*state as *mut Core));
                *state = std::ptr::null_mut();
            }
        }
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// # Safety
/// `c` as in [`plain`]; `state` is null or a state of ours; `size` is null or a valid place.
pub unsafe fn serialized_fmu_state_size<M: Model>(c: *mut c_void, state: *mut c_void, size: *mut usize, fname: &str) -> CStatus {
    let body = |i: &mut Instance<M>| {
        if state.is_null() || size.is_null() {
            return Err(i.fail(format!("{fname}: FMUstate or size is null")));
        }
        // SAFETY: both checked non-null; a state of ours (the caller's contract)
        unsafe { *size = i.serialize(&*(state as *const Core)).len() };
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// # Safety
/// `c` as in [`plain`]; `state` is null or a state of ours; `buf` is null or has `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(c: *mut c_void, state: *mut c_void, buf: *mut u8, size: usize, fname: &str) -> CStatus {
    let body = |i: &mut Instance<M>| {
        if state.is_null() {
            return Err(i.fail(format!("{fname}: FMUstate is null")));
        }
        // SAFETY: a state of ours (the caller's contract)
        let bytes = i.serialize(unsafe { &*(state as *const Core) });
        if bytes.len() != size {
            return Err(i.fail(format!("{fname}: size = {size}, but the state needs {} bytes", bytes.len())));
        }
        // SAFETY: the caller's contract
        let out = unsafe { c_slice_mut(buf, size) }.ok_or_else(|| i.fail(format!("{fname}: serializedState is null")))?;
        out.copy_from_slice(&bytes);
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// # Safety
/// `c` as in [`plain`]; `buf` is null or has `size` bytes; `state` as in [`get_fmu_state`].
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: *mut c_void,
    buf: *const u8,
    size: usize,
    state: *mut *mut c_void,
    fname: &str,
) -> CStatus {
    let body = |i: &mut Instance<M>| {
        // SAFETY: the caller's contract
        let bytes = unsafe { c_slice(buf, size) }.ok_or_else(|| i.fail(format!("{fname}: serializedState is null")))?;
        if state.is_null() {
            return Err(i.fail(format!("{fname}: FMUstate is null")));
        }
        let core = i.deserialize(bytes, fname)?;
        // SAFETY: checked non-null; the caller's contract
        unsafe { store(state, core) };
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// Functions of capabilities this FMU does not declare: a logged Error, never a crash.
///
/// # Safety
/// `c` as in [`plain`].
pub unsafe fn unsupported<M: Model>(c: *mut c_void, fname: &str) -> CStatus {
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, |i| Err(i.fail(format!("{fname} is not supported by this FMU (see its capability flags)")))) }
}

/// Getters and setters of types this model family does not use: any value reference is
/// refused by name.
///
/// # Safety
/// `c` as in [`plain`]; `vr` is null or holds `nvr` value references.
pub unsafe fn no_such_type<M: Model>(c: *mut c_void, fname: &str, vr: *const u32, nvr: usize) -> CStatus {
    let body = |i: &mut Instance<M>| {
        // SAFETY: the caller's contract
        let vrs = unsafe { c_slice(vr, nvr) }.ok_or_else(|| i.fail(format!("{fname}: valueReferences is null")))?;
        match vrs.first() {
            None => Ok(Status::Ok),
            Some(vr) => Err(i.fail(format!(
                "{fname}: value reference {vr} is not a variable of this type (this FMU has only Float64, Int32 and Boolean variables)"
            ))),
        }
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

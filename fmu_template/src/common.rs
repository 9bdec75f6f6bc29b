//! The entry points FMI 2.0 and FMI 3.0 share but for their names and C types: each
//! standard's file passes its function name (for messages) and converts its arguments.

use crate::instance::{c_slice, c_slice_mut, guard, no_panic, Core, Instance, Interface, Status};
use crate::Model;
use std::ffi::{c_char, c_int, c_void, CStr};

pub fn st(r: Result<(), Status>) -> Result<Status, Status> {
    r.map(|_| Status::Ok)
}

pub unsafe fn cstr<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

pub fn inst<M: Model>(c: *mut c_void) -> *mut Instance<M> {
    c as *mut Instance<M>
}

pub unsafe fn free_instance<M: Model>(c: *mut c_void) {
    if !c.is_null() {
        no_panic((), || drop(Box::from_raw(inst::<M>(c))));
    }
}

/// A call with no arguments but the instance.
pub unsafe fn plain<M: Model>(c: *mut c_void, fname: &str, f: fn(&mut Instance<M>) -> Result<(), Status>) -> c_int {
    guard(inst::<M>(c), fname, |i| st(f(i))) as c_int
}

/// A Model Exchange call with no arguments but the instance.
pub unsafe fn plain_me<M: Model>(c: *mut c_void, fname: &str, f: fn(&mut Instance<M>) -> Result<(), Status>) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        i.only(fname, Interface::ModelExchange)?;
        st(f(i))
    }) as c_int
}

pub unsafe fn set_debug_logging<M: Model>(c: *mut c_void, fname: &str, on: bool, n: usize, cats: *const *const c_char) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        let cats = c_slice(cats, n).ok_or_else(|| i.fail(format!("{fname}: categories is null")))?;
        for &p in cats {
            let name = cstr(p).unwrap_or("");
            if !crate::instance::LOG_CATEGORIES.iter().any(|(c, _)| *c == name) {
                return Err(i.fail(format!("{fname}: unknown log category '{name}'")));
            }
        }
        i.logging_on = on;
        Ok(Status::Ok)
    }) as c_int
}

/// `enter`, `term`: the standard's boolean outputs, written as `yes`/`no`.
pub unsafe fn completed_integrator_step<M: Model, B: Copy>(c: *mut c_void, fname: &str, enter: *mut B, term: *mut B, yes: B, no: B) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        i.only(fname, Interface::ModelExchange)?;
        if enter.is_null() || term.is_null() {
            return Err(i.fail(format!("{fname}: a null output argument")));
        }
        *enter = if i.completed_integrator_step()? { yes } else { no };
        *term = no;
        Ok(Status::Ok)
    }) as c_int
}

pub unsafe fn set_time<M: Model>(c: *mut c_void, fname: &str, t: f64) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        i.only(fname, Interface::ModelExchange)?;
        st(i.set_time(t))
    }) as c_int
}

/// `arg`: the standard's name of the array, for the message.
pub unsafe fn set_continuous_states<M: Model>(c: *mut c_void, fname: &str, arg: &str, x: *const f64, nx: usize) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        i.only(fname, Interface::ModelExchange)?;
        let x = c_slice(x, nx).ok_or_else(|| i.fail(format!("{fname}: {arg} is null")))?;
        st(i.set_states(x))
    }) as c_int
}

/// The state-vector getters (states, derivatives, nominals).
pub unsafe fn vector<M: Model>(c: *mut c_void, fname: &str, x: *mut f64, nx: usize, f: fn(&mut Instance<M>, &str, &mut [f64]) -> Result<(), Status>) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        i.only(fname, Interface::ModelExchange)?;
        let x = c_slice_mut(x, nx).ok_or_else(|| i.fail(format!("{fname}: array is null")))?;
        st(f(i, fname, x))
    }) as c_int
}

/// This model family has no event indicators. `arg`: the standard's name of their count.
pub unsafe fn get_event_indicators<M: Model>(c: *mut c_void, fname: &str, arg: &str, ni: usize) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        i.only(fname, Interface::ModelExchange)?;
        if ni != 0 {
            return Err(i.fail(format!("{fname}: {arg} = {ni}, but this model has no event indicators")));
        }
        Ok(Status::Ok)
    }) as c_int
}

// FMU states, named after the function the host called.

pub unsafe fn get_fmu_state<M: Model>(c: *mut c_void, state: *mut *mut c_void, fname: &str) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        if state.is_null() {
            return Err(i.fail(format!("{fname}: FMUstate is null")));
        }
        let snap = i.snapshot();
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(snap)) as *mut c_void;
        } else {
            *(*state as *mut Core) = snap;
        }
        Ok(Status::Ok)
    }) as c_int
}

pub unsafe fn set_fmu_state<M: Model>(c: *mut c_void, state: *mut c_void, fname: &str) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        if state.is_null() {
            return Err(i.fail(format!("{fname}: FMUstate is null")));
        }
        let core = (*(state as *const Core)).clone();
        st(i.restore(&core, fname))
    }) as c_int
}

pub unsafe fn free_fmu_state<M: Model>(c: *mut c_void, state: *mut *mut c_void, fname: &str) -> c_int {
    guard(inst::<M>(c), fname, |_| {
        if !state.is_null() && !(*state).is_null() {
            drop(Box::from_raw(*state as *mut Core));
            *state = std::ptr::null_mut();
        }
        Ok(Status::Ok)
    }) as c_int
}

pub unsafe fn serialized_fmu_state_size<M: Model>(c: *mut c_void, state: *mut c_void, size: *mut usize, fname: &str) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        if state.is_null() || size.is_null() {
            return Err(i.fail(format!("{fname}: FMUstate or size is null")));
        }
        *size = i.serialize(&*(state as *const Core)).len();
        Ok(Status::Ok)
    }) as c_int
}

pub unsafe fn serialize_fmu_state<M: Model>(c: *mut c_void, state: *mut c_void, buf: *mut c_char, size: usize, fname: &str) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        if state.is_null() {
            return Err(i.fail(format!("{fname}: FMUstate is null")));
        }
        let bytes = i.serialize(&*(state as *const Core));
        if bytes.len() != size {
            return Err(i.fail(format!("{fname}: size = {size}, but the state needs {} bytes", bytes.len())));
        }
        let out = c_slice_mut(buf as *mut u8, size).ok_or_else(|| i.fail(format!("{fname}: serializedState is null")))?;
        out.copy_from_slice(&bytes);
        Ok(Status::Ok)
    }) as c_int
}

pub unsafe fn deserialize_fmu_state<M: Model>(c: *mut c_void, buf: *const c_char, size: usize, state: *mut *mut c_void, fname: &str) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        let bytes = c_slice(buf as *const u8, size).ok_or_else(|| i.fail(format!("{fname}: serializedState is null")))?;
        if state.is_null() {
            return Err(i.fail(format!("{fname}: FMUstate is null")));
        }
        let core = i.deserialize(bytes, fname)?;
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(core)) as *mut c_void;
        } else {
            *(*state as *mut Core) = core;
        }
        Ok(Status::Ok)
    }) as c_int
}

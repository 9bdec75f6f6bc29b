//! FMI 3.0 C functions, generic over the model; [`crate::export_fmu!`] exports them by name,
//! each declared with the header's types and checked against its `fmi3...TYPE` at compile time.
//! Boolean arrays the host passes in are read as bytes, so that a host writing 2 for true is
//! not undefined behaviour.
//!
//! Every function takes the standard's preconditions as its safety contract: the instance is
//! null or one this library handed out and has not freed, and every array is null or holds
//! the elements its count says.
#![allow(clippy::missing_safety_doc, non_snake_case)]

use crate::common::{cstr, st, with};
use crate::fmi3_sys as b;
use crate::instance::cabi::{c_slice, c_slice_mut, no_panic, resource_dir};
use crate::instance::{get_values, set_values, Instance, Interface, Status};
use crate::{CStatus, Model, Type};
use std::ffi::{c_char, CString};

pub use crate::common::{free_instance, no_such_type, unsupported};

pub fn get_version() -> *const c_char {
    c"3.0".as_ptr()
}

pub unsafe fn instantiate<M: Model>(
    interface: Interface,
    name: b::fmi3String,
    token: b::fmi3String,
    resources: b::fmi3String,
    logging_on: bool,
    env: b::fmi3InstanceEnvironment,
    log_message: b::fmi3LogMessageCallback,
) -> b::fmi3Instance {
    no_panic(std::ptr::null_mut(), || {
        let log = move |s: Status, cat: &str, msg: &str| {
            if let Some(f) = log_message {
                let cat = CString::new(cat).unwrap_or_default();
                let msg = CString::new(msg.replace('\0', " ")).unwrap_or_default();
                // SAFETY: the host's callback with its own environment and valid C strings
                unsafe { f(env, s as b::fmi3Status, cat.as_ptr(), msg.as_ptr()) };
            }
        };
        let fname = match interface {
            Interface::ModelExchange => "fmi3InstantiateModelExchange",
            Interface::CoSimulation => "fmi3InstantiateCoSimulation",
        };
        let fail = |msg: &str| {
            log(Status::Error, "logStatusError", &format!("{fname}: {msg}"));
            std::ptr::null_mut()
        };
        // SAFETY: the strings are null or NUL-terminated (the caller's contract)
        let (name_s, token, res) = unsafe { (cstr(name), cstr(token), cstr(resources)) };
        let Some(name_s) = name_s.filter(|s| !s.is_empty()) else { return fail("instanceName must be a non-empty string") };
        let Some(token) = token else { return fail("instantiationToken is null") };
        let res = res.and_then(resource_dir);
        match Instance::<M>::new(name_s, interface, 3, Some(token), res.as_deref(), logging_on, Box::new(log)) {
            Ok(i) => Box::into_raw(Box::new(i)) as b::fmi3Instance,
            Err(e) => fail(&e.to_string()),
        }
    })
}

/// The host's log callback for a function that can make no instance (Scheduled Execution).
pub unsafe fn refuse_instance(
    env: b::fmi3InstanceEnvironment,
    log_message: b::fmi3LogMessageCallback,
    msg: &std::ffi::CStr,
) -> b::fmi3Instance {
    if let Some(lm) = log_message {
        // SAFETY: the host's callback with its own environment and static C strings
        unsafe { lm(env, b::fmi3Status_fmi3Error, c"logStatusError".as_ptr(), msg.as_ptr()) };
    }
    std::ptr::null_mut()
}

pub unsafe fn enter_initialization_mode<M: Model>(c: b::fmi3Instance, start: f64, stop_def: bool, stop: f64) -> CStatus {
    let body = |i: &mut Instance<M>| st(i.enter_initialization(start, stop_def.then_some(stop)));
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, "fmi3EnterInitializationMode", body) }
}

/// # Safety
/// The caller's contract; `vr` holds `nvr` references and `out` has room for `nv` values.
// the C function's five arguments, plus its name, type and conversion
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub unsafe fn get_as<M: Model, T: Copy + 'static>(
    c: b::fmi3Instance,
    fname: &str,
    ty: Type,
    vr: *const u32,
    nvr: usize,
    out: *mut T,
    nv: usize,
    conv: impl Fn(f64) -> T,
) -> CStatus {
    let body = |i: &mut Instance<M>| {
        // SAFETY: the caller's contract
        let vrs = unsafe { c_slice(vr, nvr) }.ok_or_else(|| i.fail(format!("{fname}: valueReferences is null")))?;
        // SAFETY: the caller's contract
        let out = unsafe { c_slice_mut(out, nv) }.ok_or_else(|| i.fail(format!("{fname}: values is null")))?;
        get_values(i, fname, ty, vrs, out, conv)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// # Safety
/// The caller's contract; `vr` holds `nvr` references and `vals` holds `nv` values.
// the C function's five arguments, plus its name, type and conversion
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub unsafe fn set_as<M: Model, T: Copy + 'static>(
    c: b::fmi3Instance,
    fname: &str,
    ty: Type,
    vr: *const u32,
    nvr: usize,
    vals: *const T,
    nv: usize,
    conv: impl Fn(T) -> f64,
) -> CStatus {
    let body = |i: &mut Instance<M>| {
        // SAFETY: the caller's contract
        let vrs = unsafe { c_slice(vr, nvr) }.ok_or_else(|| i.fail(format!("{fname}: valueReferences is null")))?;
        // SAFETY: the caller's contract
        let vals = unsafe { c_slice(vals, nv) }.ok_or_else(|| i.fail(format!("{fname}: values is null")))?;
        set_values(i, fname, ty, vrs, vals, conv)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

fn dependent<M: Model>(i: &Instance<M>, fname: &str, vr: u32) -> Result<usize, Status> {
    let idx = (vr as usize).wrapping_sub(1);
    if idx >= i.model.info().vars.len() {
        return Err(i.fail(format!("{fname}: unknown value reference {vr}")));
    }
    Ok(idx)
}

pub unsafe fn get_number_of_variable_dependencies<M: Model>(c: b::fmi3Instance, vr: b::fmi3ValueReference, n: *mut usize) -> CStatus {
    let fname = "fmi3GetNumberOfVariableDependencies";
    let body = |i: &mut Instance<M>| {
        let var = dependent(i, fname, vr)?;
        if n.is_null() {
            return Err(i.fail(format!("{fname}: nDependencies is null")));
        }
        // SAFETY: checked non-null, a valid place (the caller's contract)
        unsafe { *n = i.var(var).depends_on.len() };
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

pub unsafe fn get_variable_dependencies<M: Model>(
    c: b::fmi3Instance,
    vr: b::fmi3ValueReference,
    ed: *mut usize,
    ind: *mut b::fmi3ValueReference,
    ei: *mut usize,
    kinds: *mut b::fmi3DependencyKind,
    n: usize,
) -> CStatus {
    let fname = "fmi3GetVariableDependencies";
    let body = |i: &mut Instance<M>| {
        let var = dependent(i, fname, vr)?;
        let deps = i.var(var).depends_on.clone();
        if n != deps.len() {
            return Err(i.fail(format!("{fname}: nDependencies = {n}, expected {}", deps.len())));
        }
        // SAFETY: the caller's contract: each array has room for n elements
        let arrays = unsafe { (c_slice_mut(ed, n), c_slice_mut(ind, n), c_slice_mut(ei, n), c_slice_mut(kinds, n)) };
        let (Some(ed), Some(ind), Some(ei), Some(kinds)) = arrays else { return Err(i.fail(format!("{fname}: a null array"))) };
        for (k, d) in deps.iter().enumerate() {
            ed[k] = 0;
            ind[k] = *d as u32 + 1;
            ei[k] = 0;
            kinds[k] = b::fmi3DependencyKind_fmi3Dependent;
        }
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// The arrays of a directional or adjoint derivative call.
pub struct Seeds {
    pub unknowns: *const u32,
    pub n_unknowns: usize,
    pub knowns: *const u32,
    pub n_knowns: usize,
    pub seed: *const f64,
    pub n_seed: usize,
    pub sensitivity: *mut f64,
    pub n_sensitivity: usize,
}

/// `adjoint`: seed over unknowns, sensitivity over knowns (J^T v, one known at a time).
pub unsafe fn get_directional_derivative<M: Model>(c: b::fmi3Instance, fname: &str, a: Seeds, adjoint: bool) -> CStatus {
    let body = |i: &mut Instance<M>| {
        // SAFETY: the caller's contract: each array holds its count
        let arrays = unsafe {
            (
                c_slice(a.unknowns, a.n_unknowns),
                c_slice(a.knowns, a.n_knowns),
                c_slice(a.seed, a.n_seed),
                c_slice_mut(a.sensitivity, a.n_sensitivity),
            )
        };
        let (Some(u), Some(k), Some(seed), Some(sens)) = arrays else { return Err(i.fail(format!("{fname}: a null array"))) };
        if !adjoint {
            return st(i.directional(fname, u, k, seed, sens));
        }
        let mut col = vec![0.0; seed.len()];
        for (kk, &kvr) in k.iter().enumerate() {
            i.directional(fname, u, &[kvr], &[1.0], &mut col)?;
            let s = sens
                .get_mut(kk)
                .ok_or_else(|| i.fail(format!("{fname}: nSensitivity = {} is below nKnowns = {}", a.n_sensitivity, k.len())))?;
            *s = col.iter().zip(seed).map(|(a, b)| a * b).sum();
        }
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

pub unsafe fn update_discrete_states<M: Model>(c: b::fmi3Instance, flags: [*mut bool; 5], ne: *mut f64) -> CStatus {
    let fname = "fmi3UpdateDiscreteStates";
    let body = |i: &mut Instance<M>| {
        i.only(fname, Interface::ModelExchange)?;
        if flags.iter().any(|p| p.is_null()) || ne.is_null() {
            return Err(i.fail(format!("{fname}: a null output argument")));
        }
        let next = i.update_discrete()?;
        let [need, term, nom, vals, ne_def] = flags;
        // SAFETY: each checked non-null, a valid place (the caller's contract)
        unsafe {
            (*need, *term, *nom, *vals) = (false, false, false, false);
            *ne_def = next.is_some();
            *ne = next.unwrap_or(0.0);
        }
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

pub unsafe fn get_number_of<M: Model>(c: b::fmi3Instance, fname: &str, n: *mut usize, states: bool) -> CStatus {
    let body = |i: &mut Instance<M>| {
        if n.is_null() {
            return Err(i.fail(format!("{fname}: output argument is null")));
        }
        // SAFETY: checked non-null, a valid place (the caller's contract)
        unsafe { *n = if states { i.model.info().states.len() } else { 0 } };
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

pub unsafe fn do_step<M: Model>(c: b::fmi3Instance, t: f64, h: f64, flags: [*mut bool; 3], last: *mut f64) -> CStatus {
    let body = |i: &mut Instance<M>| {
        i.only("fmi3DoStep", Interface::CoSimulation)?;
        if flags.iter().any(|p| p.is_null()) || last.is_null() {
            return Err(i.fail("fmi3DoStep: a null output argument"));
        }
        let r = i.do_step(t, h);
        let [event, term, early] = flags;
        // SAFETY: each checked non-null, a valid place (the caller's contract)
        unsafe {
            (*event, *term, *early) = (false, false, false);
            *last = i.core.time;
        }
        st(r)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, "fmi3DoStep", body) }
}

pub unsafe fn enter_configuration_mode<M: Model>(c: b::fmi3Instance) -> CStatus {
    // SAFETY: the caller's contract
    unsafe {
        with::<M>(c, "fmi3EnterConfigurationMode", |i| Err(i.fail("fmi3EnterConfigurationMode: this FMU has no structural parameters")))
    }
}

/// `fmi3Boolean` read as a byte (see the module text) and written back.
pub fn from_byte(x: u8) -> f64 {
    (x != 0) as i32 as f64
}

pub fn to_bool(x: f64) -> bool {
    x != 0.0
}

/// A getter and a setter of a type this model family does not have (inside `export_fmi3!`).
#[doc(hidden)]
#[macro_export]
macro_rules! export_no_such_type3 {
    ($get:ident: $gt:ident, $set:ident: $st:ident, $t:ty) => {
        $crate::export_fn!(fmi3_sys, $get: $gt (c: C, vr: Vr, n: usize, _v: *mut $t, _nv: usize) -> S { f::no_such_type::<M>(c, stringify!($get), vr, n) });
        $crate::export_fn!(fmi3_sys, $set: $st (c: C, vr: Vr, n: usize, _v: *const $t, _nv: usize) -> S { f::no_such_type::<M>(c, stringify!($set), vr, n) });
    };
}

/// A function of a capability this FMU does not declare (inside `export_fmi3!`).
#[doc(hidden)]
#[macro_export]
macro_rules! export_unsupported3 {
    ($name:ident: $ty:ident ($($arg:ident: $at:ty),*)) => {
        $crate::export_fn!(fmi3_sys, $name: $ty (c: C $(, $arg: $at)*) -> S { f::unsupported::<M>(c, stringify!($name)) });
    };
}

/// See [`crate::export_fmu!`].
#[macro_export]
macro_rules! export_fmi3 {
    ($m:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        mod __fmi3_exports {
            use super::*;
            use $crate::fmi3 as f;
            use $crate::fmi3_sys::*;
            use $crate::{common as c3, Instance as I, Interface, Type};
            type M = $m;
            type S = fmi3Status;
            type C = fmi3Instance;
            type Vr = *const fmi3ValueReference;
            type B = fmi3Boolean;
            #[no_mangle] pub extern "C" fn fmi3GetVersion() -> *const std::ffi::c_char { f::get_version() }
            const _: fmi3GetVersionTYPE = Some(fmi3GetVersion);
            $crate::export_fn!(fmi3_sys, fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE (c: C, on: B, n: usize, cats: *const fmi3String) -> S { c3::set_debug_logging::<M>(c, "fmi3SetDebugLogging", on, n, cats) });
            $crate::export_fn!(fmi3_sys, fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE (n: fmi3String, tok: fmi3String, res: fmi3String, _vis: B, log: B, env: fmi3InstanceEnvironment, lm: fmi3LogMessageCallback) -> C {
                f::instantiate::<M>(Interface::ModelExchange, n, tok, res, log, env, lm)
            });
            $crate::export_fn!(fmi3_sys, fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE (n: fmi3String, tok: fmi3String, res: fmi3String, _vis: B, log: B, _em: B, _er: B, _req: Vr, _nreq: usize, env: fmi3InstanceEnvironment, lm: fmi3LogMessageCallback, _iu: fmi3IntermediateUpdateCallback) -> C {
                f::instantiate::<M>(Interface::CoSimulation, n, tok, res, log, env, lm)
            });
            $crate::export_fn!(fmi3_sys, fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE (_n: fmi3String, _tok: fmi3String, _res: fmi3String, _vis: B, _log: B, env: fmi3InstanceEnvironment, lm: fmi3LogMessageCallback, _cu: fmi3ClockUpdateCallback, _lp: fmi3LockPreemptionCallback, _up: fmi3UnlockPreemptionCallback) -> C {
                f::refuse_instance(env, lm, c"fmi3InstantiateScheduledExecution: this FMU does not support Scheduled Execution")
            });
            $crate::export_fn!(fmi3_sys, fmi3FreeInstance: fmi3FreeInstanceTYPE (c: C) { f::free_instance::<M>(c) });
            $crate::export_fn!(fmi3_sys, fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE (c: C, _td: B, _tol: fmi3Float64, t0: fmi3Float64, sd: B, t1: fmi3Float64) -> S { f::enter_initialization_mode::<M>(c, t0, sd, t1) });
            $crate::export_fn!(fmi3_sys, fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE (c: C) -> S { c3::plain::<M>(c, "fmi3ExitInitializationMode", I::exit_initialization) });
            $crate::export_fn!(fmi3_sys, fmi3EnterEventMode: fmi3EnterEventModeTYPE (c: C) -> S { c3::plain_me::<M>(c, "fmi3EnterEventMode", I::enter_event_mode) });
            $crate::export_fn!(fmi3_sys, fmi3Terminate: fmi3TerminateTYPE (c: C) -> S { c3::plain::<M>(c, "fmi3Terminate", I::terminate) });
            $crate::export_fn!(fmi3_sys, fmi3Reset: fmi3ResetTYPE (c: C) -> S { c3::plain::<M>(c, "fmi3Reset", I::reset) });
            $crate::export_fn!(fmi3_sys, fmi3GetFloat64: fmi3GetFloat64TYPE (c: C, vr: Vr, n: usize, v: *mut fmi3Float64, nv: usize) -> S { f::get_as::<M, f64>(c, "fmi3GetFloat64", Type::Real, vr, n, v, nv, |x| x) });
            $crate::export_fn!(fmi3_sys, fmi3SetFloat64: fmi3SetFloat64TYPE (c: C, vr: Vr, n: usize, v: *const fmi3Float64, nv: usize) -> S { f::set_as::<M, f64>(c, "fmi3SetFloat64", Type::Real, vr, n, v, nv, |x| x) });
            $crate::export_fn!(fmi3_sys, fmi3GetInt32: fmi3GetInt32TYPE (c: C, vr: Vr, n: usize, v: *mut fmi3Int32, nv: usize) -> S { f::get_as::<M, i32>(c, "fmi3GetInt32", Type::Integer, vr, n, v, nv, |x| x as i32) });
            $crate::export_fn!(fmi3_sys, fmi3SetInt32: fmi3SetInt32TYPE (c: C, vr: Vr, n: usize, v: *const fmi3Int32, nv: usize) -> S { f::set_as::<M, i32>(c, "fmi3SetInt32", Type::Integer, vr, n, v, nv, |x| x as f64) });
            $crate::export_fn!(fmi3_sys, fmi3GetBoolean: fmi3GetBooleanTYPE (c: C, vr: Vr, n: usize, v: *mut B, nv: usize) -> S { f::get_as::<M, bool>(c, "fmi3GetBoolean", Type::Boolean, vr, n, v, nv, f::to_bool) });
            $crate::export_fn!(fmi3_sys, fmi3SetBoolean: fmi3SetBooleanTYPE (c: C, vr: Vr, n: usize, v: *const B, nv: usize) -> S { f::set_as::<M, u8>(c, "fmi3SetBoolean", Type::Boolean, vr, n, v as *const u8, nv, f::from_byte) });
            $crate::export_no_such_type3!(fmi3GetFloat32: fmi3GetFloat32TYPE, fmi3SetFloat32: fmi3SetFloat32TYPE, fmi3Float32);
            $crate::export_no_such_type3!(fmi3GetInt8: fmi3GetInt8TYPE, fmi3SetInt8: fmi3SetInt8TYPE, fmi3Int8);
            $crate::export_no_such_type3!(fmi3GetUInt8: fmi3GetUInt8TYPE, fmi3SetUInt8: fmi3SetUInt8TYPE, fmi3UInt8);
            $crate::export_no_such_type3!(fmi3GetInt16: fmi3GetInt16TYPE, fmi3SetInt16: fmi3SetInt16TYPE, fmi3Int16);
            $crate::export_no_such_type3!(fmi3GetUInt16: fmi3GetUInt16TYPE, fmi3SetUInt16: fmi3SetUInt16TYPE, fmi3UInt16);
            $crate::export_no_such_type3!(fmi3GetUInt32: fmi3GetUInt32TYPE, fmi3SetUInt32: fmi3SetUInt32TYPE, fmi3UInt32);
            $crate::export_no_such_type3!(fmi3GetInt64: fmi3GetInt64TYPE, fmi3SetInt64: fmi3SetInt64TYPE, fmi3Int64);
            $crate::export_no_such_type3!(fmi3GetUInt64: fmi3GetUInt64TYPE, fmi3SetUInt64: fmi3SetUInt64TYPE, fmi3UInt64);
            $crate::export_no_such_type3!(fmi3GetString: fmi3GetStringTYPE, fmi3SetString: fmi3SetStringTYPE, fmi3String);
            $crate::export_fn!(fmi3_sys, fmi3GetBinary: fmi3GetBinaryTYPE (c: C, vr: Vr, n: usize, _s: *mut usize, _v: *mut fmi3Binary, _nv: usize) -> S { f::no_such_type::<M>(c, "fmi3GetBinary", vr, n) });
            $crate::export_fn!(fmi3_sys, fmi3SetBinary: fmi3SetBinaryTYPE (c: C, vr: Vr, n: usize, _s: *const usize, _v: *const fmi3Binary, _nv: usize) -> S { f::no_such_type::<M>(c, "fmi3SetBinary", vr, n) });
            $crate::export_fn!(fmi3_sys, fmi3GetClock: fmi3GetClockTYPE (c: C, vr: Vr, n: usize, _v: *mut fmi3Clock) -> S { f::no_such_type::<M>(c, "fmi3GetClock", vr, n) });
            $crate::export_fn!(fmi3_sys, fmi3SetClock: fmi3SetClockTYPE (c: C, vr: Vr, n: usize, _v: *const fmi3Clock) -> S { f::no_such_type::<M>(c, "fmi3SetClock", vr, n) });
            $crate::export_fn!(fmi3_sys, fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE (c: C, vr: fmi3ValueReference, n: *mut usize) -> S { f::get_number_of_variable_dependencies::<M>(c, vr, n) });
            $crate::export_fn!(fmi3_sys, fmi3GetVariableDependencies: fmi3GetVariableDependenciesTYPE (c: C, vr: fmi3ValueReference, ed: *mut usize, ind: *mut fmi3ValueReference, ei: *mut usize, k: *mut fmi3DependencyKind, n: usize) -> S { f::get_variable_dependencies::<M>(c, vr, ed, ind, ei, k, n) });
            $crate::export_fn!(fmi3_sys, fmi3GetFMUState: fmi3GetFMUStateTYPE (c: C, s: *mut fmi3FMUState) -> S { c3::get_fmu_state::<M>(c, s, "fmi3GetFMUState") });
            $crate::export_fn!(fmi3_sys, fmi3SetFMUState: fmi3SetFMUStateTYPE (c: C, s: fmi3FMUState) -> S { c3::set_fmu_state::<M>(c, s, "fmi3SetFMUState") });
            $crate::export_fn!(fmi3_sys, fmi3FreeFMUState: fmi3FreeFMUStateTYPE (c: C, s: *mut fmi3FMUState) -> S { c3::free_fmu_state::<M>(c, s, "fmi3FreeFMUState") });
            $crate::export_fn!(fmi3_sys, fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE (c: C, s: fmi3FMUState, size: *mut usize) -> S { c3::serialized_fmu_state_size::<M>(c, s, size, "fmi3SerializedFMUStateSize") });
            $crate::export_fn!(fmi3_sys, fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE (c: C, s: fmi3FMUState, b: *mut fmi3Byte, size: usize) -> S { c3::serialize_fmu_state::<M>(c, s, b, size, "fmi3SerializeFMUState") });
            $crate::export_fn!(fmi3_sys, fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE (c: C, b: *const fmi3Byte, size: usize, s: *mut fmi3FMUState) -> S { c3::deserialize_fmu_state::<M>(c, b, size, s, "fmi3DeserializeFMUState") });
            $crate::export_fn!(fmi3_sys, fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE (c: C, u: Vr, nu: usize, k: Vr, nk: usize, s: *const fmi3Float64, ns: usize, o: *mut fmi3Float64, no: usize) -> S {
                let a = f::Seeds { unknowns: u, n_unknowns: nu, knowns: k, n_knowns: nk, seed: s, n_seed: ns, sensitivity: o, n_sensitivity: no };
                f::get_directional_derivative::<M>(c, "fmi3GetDirectionalDerivative", a, false)
            });
            $crate::export_fn!(fmi3_sys, fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE (c: C, u: Vr, nu: usize, k: Vr, nk: usize, s: *const fmi3Float64, ns: usize, o: *mut fmi3Float64, no: usize) -> S {
                let a = f::Seeds { unknowns: u, n_unknowns: nu, knowns: k, n_knowns: nk, seed: s, n_seed: ns, sensitivity: o, n_sensitivity: no };
                f::get_directional_derivative::<M>(c, "fmi3GetAdjointDerivative", a, true)
            });
            $crate::export_fn!(fmi3_sys, fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE (c: C) -> S { f::enter_configuration_mode::<M>(c) });
            $crate::export_unsupported3!(fmi3ExitConfigurationMode: fmi3ExitConfigurationModeTYPE ());
            $crate::export_unsupported3!(fmi3GetIntervalDecimal: fmi3GetIntervalDecimalTYPE (_vr: Vr, _n: usize, _i: *mut fmi3Float64, _q: *mut fmi3IntervalQualifier));
            $crate::export_unsupported3!(fmi3GetIntervalFraction: fmi3GetIntervalFractionTYPE (_vr: Vr, _n: usize, _i: *mut fmi3UInt64, _r: *mut fmi3UInt64, _q: *mut fmi3IntervalQualifier));
            $crate::export_unsupported3!(fmi3GetShiftDecimal: fmi3GetShiftDecimalTYPE (_vr: Vr, _n: usize, _s: *mut fmi3Float64));
            $crate::export_unsupported3!(fmi3GetShiftFraction: fmi3GetShiftFractionTYPE (_vr: Vr, _n: usize, _i: *mut fmi3UInt64, _r: *mut fmi3UInt64));
            $crate::export_unsupported3!(fmi3SetIntervalDecimal: fmi3SetIntervalDecimalTYPE (_vr: Vr, _n: usize, _i: *const fmi3Float64));
            $crate::export_unsupported3!(fmi3SetIntervalFraction: fmi3SetIntervalFractionTYPE (_vr: Vr, _n: usize, _i: *const fmi3UInt64, _r: *const fmi3UInt64));
            $crate::export_unsupported3!(fmi3SetShiftDecimal: fmi3SetShiftDecimalTYPE (_vr: Vr, _n: usize, _s: *const fmi3Float64));
            $crate::export_unsupported3!(fmi3SetShiftFraction: fmi3SetShiftFractionTYPE (_vr: Vr, _n: usize, _i: *const fmi3UInt64, _r: *const fmi3UInt64));
            $crate::export_unsupported3!(fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE ());
            $crate::export_fn!(fmi3_sys, fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE (c: C, a: *mut B, b: *mut B, d: *mut B, e: *mut B, g: *mut B, t: *mut fmi3Float64) -> S { f::update_discrete_states::<M>(c, [a, b, d, e, g], t) });
            $crate::export_fn!(fmi3_sys, fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE (c: C) -> S { c3::plain_me::<M>(c, "fmi3EnterContinuousTimeMode", I::enter_continuous_time_mode) });
            $crate::export_fn!(fmi3_sys, fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE (c: C, _np: B, e: *mut B, t: *mut B) -> S { c3::completed_integrator_step::<M, bool>(c, "fmi3CompletedIntegratorStep", e, t, true, false) });
            $crate::export_fn!(fmi3_sys, fmi3SetTime: fmi3SetTimeTYPE (c: C, t: fmi3Float64) -> S { c3::set_time::<M>(c, "fmi3SetTime", t) });
            $crate::export_fn!(fmi3_sys, fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE (c: C, x: *const fmi3Float64, n: usize) -> S { c3::set_continuous_states::<M>(c, "fmi3SetContinuousStates", "continuousStates", x, n) });
            $crate::export_fn!(fmi3_sys, fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE (c: C, x: *mut fmi3Float64, n: usize) -> S { c3::vector::<M>(c, "fmi3GetContinuousStateDerivatives", x, n, I::get_derivatives) });
            $crate::export_fn!(fmi3_sys, fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE (c: C, _z: *mut fmi3Float64, n: usize) -> S { c3::get_event_indicators::<M>(c, "fmi3GetEventIndicators", "nEventIndicators", n) });
            $crate::export_fn!(fmi3_sys, fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE (c: C, x: *mut fmi3Float64, n: usize) -> S { c3::vector::<M>(c, "fmi3GetContinuousStates", x, n, I::get_states) });
            $crate::export_fn!(fmi3_sys, fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE (c: C, x: *mut fmi3Float64, n: usize) -> S { c3::vector::<M>(c, "fmi3GetNominalsOfContinuousStates", x, n, I::get_nominals) });
            $crate::export_fn!(fmi3_sys, fmi3GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE (c: C, n: *mut usize) -> S { f::get_number_of::<M>(c, "fmi3GetNumberOfEventIndicators", n, false) });
            $crate::export_fn!(fmi3_sys, fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE (c: C, n: *mut usize) -> S { f::get_number_of::<M>(c, "fmi3GetNumberOfContinuousStates", n, true) });
            $crate::export_fn!(fmi3_sys, fmi3EnterStepMode: fmi3EnterStepModeTYPE (c: C) -> S { f::unsupported::<M>(c, "fmi3EnterStepMode (this FMU has no event mode in Co-Simulation)") });
            $crate::export_unsupported3!(fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE (_vr: Vr, _n: usize, _o: *const fmi3Int32, _v: *mut fmi3Float64, _nv: usize));
            $crate::export_fn!(fmi3_sys, fmi3DoStep: fmi3DoStepTYPE (c: C, t: fmi3Float64, h: fmi3Float64, _np: B, e: *mut B, term: *mut B, early: *mut B, last: *mut fmi3Float64) -> S { f::do_step::<M>(c, t, h, [e, term, early], last) });
            $crate::export_unsupported3!(fmi3ActivateModelPartition: fmi3ActivateModelPartitionTYPE (_clk: fmi3ValueReference, _t: fmi3Float64));
        }
    };
}

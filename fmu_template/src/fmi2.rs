//! FMI 2.0 C functions, generic over the model; [`crate::export_fmu!`] exports them by name,
//! each declared with the header's types and checked against its `fmi2...TYPE` at compile time.
//!
//! Every function takes the standard's preconditions as its safety contract: the component is
//! null or an instance this library handed out and has not freed, and every array is null or
//! holds the elements its count says.
#![allow(clippy::missing_safety_doc, non_snake_case)]

use crate::common::{self, cstr, st, with};
use crate::fmi2_sys as b;
use crate::instance::cabi::{c_slice, c_slice_mut, no_panic, resource_dir};
use crate::instance::{get_values, set_values, Instance, Interface, Mode, Status};
use crate::{CStatus, Model, Type};
use std::ffi::{c_char, c_int, CString};

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// The host's logger as a closure over its environment (the message passed as "%s", so the
/// host's printf never sees a format directive from us).
fn host_logger(functions: *const b::fmi2CallbackFunctions, name: &str) -> impl Fn(Status, &str, &str) + Clone + 'static {
    // SAFETY: functions is null or the host's callback struct, valid for this call
    let (logger, env) = match unsafe { functions.as_ref() } {
        Some(f) => (f.logger, f.componentEnvironment),
        None => (None, std::ptr::null_mut()),
    };
    let cname = CString::new(name).unwrap_or_default();
    move |s: Status, cat: &str, msg: &str| {
        if let Some(f) = logger {
            let cat = CString::new(cat).unwrap_or_default();
            let msg = CString::new(msg.replace('\0', " ")).unwrap_or_default();
            // SAFETY: the host's logger with its own environment and valid C strings
            unsafe { f(env, cname.as_ptr(), s as b::fmi2Status, cat.as_ptr(), c"%s".as_ptr(), msg.as_ptr()) };
        }
    }
}

pub unsafe fn instantiate<M: Model>(
    name: b::fmi2String,
    fmu_type: b::fmi2Type,
    guid: b::fmi2String,
    resources: b::fmi2String,
    functions: *const b::fmi2CallbackFunctions,
    _visible: b::fmi2Boolean,
    logging_on: b::fmi2Boolean,
) -> b::fmi2Component {
    no_panic(std::ptr::null_mut(), || {
        // SAFETY: the strings are null or NUL-terminated (the caller's contract)
        let (name_s, guid, res) = unsafe { (cstr(name).unwrap_or("").to_string(), cstr(guid), cstr(resources)) };
        let log = host_logger(functions, &name_s);
        let fail = |msg: &str| {
            log(Status::Error, "logStatusError", &format!("fmi2Instantiate: {msg}"));
            std::ptr::null_mut()
        };
        if name_s.is_empty() {
            return fail("instanceName must be a non-empty string");
        }
        let interface = match fmu_type {
            b::fmi2Type_fmi2ModelExchange => Interface::ModelExchange,
            b::fmi2Type_fmi2CoSimulation => Interface::CoSimulation,
            t => return fail(&format!("fmuType = {t} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)")),
        };
        let Some(guid) = guid else { return fail("fmuGUID is null") };
        let res = res.and_then(resource_dir);
        match Instance::<M>::new(&name_s, interface, 2, Some(guid), res.as_deref(), logging_on != 0, Box::new(log.clone())) {
            Ok(i) => Box::into_raw(Box::new(i)) as b::fmi2Component,
            Err(e) => fail(&e.to_string()),
        }
    })
}

pub unsafe fn setup_experiment<M: Model>(
    c: b::fmi2Component,
    _tol_def: b::fmi2Boolean,
    _tol: f64,
    start: f64,
    stop_def: b::fmi2Boolean,
    stop: f64,
) -> CStatus {
    let body = |i: &mut Instance<M>| {
        i.check_mode("fmi2SetupExperiment", &[Mode::Instantiated])?;
        if !start.is_finite() || (stop_def != 0 && (stop.is_nan() || stop < start)) {
            return Err(i.fail(format!("fmi2SetupExperiment: startTime = {start}, stopTime = {stop}")));
        }
        i.core.time = start;
        i.core.stop_time = (stop_def != 0).then_some(stop);
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, "fmi2SetupExperiment", body) }
}

pub unsafe fn enter_initialization_mode<M: Model>(c: b::fmi2Component) -> CStatus {
    let body = |i: &mut Instance<M>| {
        let (t, s) = (i.core.time, i.core.stop_time);
        st(i.enter_initialization(t, s))
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, "fmi2EnterInitializationMode", body) }
}

/// # Safety
/// The caller's contract; `vr` and `out` hold `n` elements.
#[inline(always)]
pub unsafe fn get_as<M: Model, T: Copy + 'static>(
    c: b::fmi2Component,
    fname: &str,
    ty: Type,
    vr: *const u32,
    n: usize,
    out: *mut T,
    conv: impl Fn(f64) -> T,
) -> CStatus {
    let body = |i: &mut Instance<M>| {
        // SAFETY: the caller's contract
        let vrs = unsafe { c_slice(vr, n) }.ok_or_else(|| i.fail(format!("{fname}: vr is null")))?;
        // SAFETY: the caller's contract
        let out = unsafe { c_slice_mut(out, n) }.ok_or_else(|| i.fail(format!("{fname}: value is null")))?;
        get_values(i, fname, ty, vrs, out, conv)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

/// # Safety
/// The caller's contract; `vr` and `vals` hold `n` elements.
#[inline(always)]
pub unsafe fn set_as<M: Model, T: Copy + 'static>(
    c: b::fmi2Component,
    fname: &str,
    ty: Type,
    vr: *const u32,
    n: usize,
    vals: *const T,
    conv: impl Fn(T) -> f64,
) -> CStatus {
    let body = |i: &mut Instance<M>| {
        // SAFETY: the caller's contract
        let vrs = unsafe { c_slice(vr, n) }.ok_or_else(|| i.fail(format!("{fname}: vr is null")))?;
        // SAFETY: the caller's contract
        let vals = unsafe { c_slice(vals, n) }.ok_or_else(|| i.fail(format!("{fname}: value is null")))?;
        set_values(i, fname, ty, vrs, vals, conv)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

pub unsafe fn get_directional_derivative<M: Model>(
    c: b::fmi2Component,
    u: *const b::fmi2ValueReference,
    nu: usize,
    k: *const b::fmi2ValueReference,
    nk: usize,
    dk: *const b::fmi2Real,
    du: *mut b::fmi2Real,
) -> CStatus {
    let fname = "fmi2GetDirectionalDerivative";
    let body = |i: &mut Instance<M>| {
        let null = |i: &Instance<M>| i.fail(format!("{fname}: a null array"));
        // SAFETY: the caller's contract: u and du hold nu elements, k and dk nk
        let (u, k, dk, du) = unsafe { (c_slice(u, nu), c_slice(k, nk), c_slice(dk, nk), c_slice_mut(du, nu)) };
        let (Some(u), Some(k), Some(dk), Some(du)) = (u, k, dk, du) else { return Err(null(i)) };
        st(i.directional(fname, u, k, dk, du))
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

pub unsafe fn new_discrete_states<M: Model>(c: b::fmi2Component, info: *mut b::fmi2EventInfo) -> CStatus {
    let fname = "fmi2NewDiscreteStates";
    let body = |i: &mut Instance<M>| {
        i.only(fname, Interface::ModelExchange)?;
        if info.is_null() {
            return Err(i.fail(format!("{fname}: eventInfo is null")));
        }
        let next = i.update_discrete()?;
        let terminate = matches!((next, i.core.stop_time), (Some(n), Some(s)) if n > s);
        let e = b::fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: (next.is_some() && !terminate) as b::fmi2Boolean,
            nextEventTime: next.unwrap_or(0.0),
        };
        // SAFETY: checked non-null, a valid place (the caller's contract)
        unsafe { *info = e };
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, fname, body) }
}

pub unsafe fn do_step<M: Model>(c: b::fmi2Component, t: f64, h: f64) -> CStatus {
    let body = |i: &mut Instance<M>| {
        i.only("fmi2DoStep", Interface::CoSimulation)?;
        st(i.do_step(t, h))
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, "fmi2DoStep", body) }
}

pub unsafe fn get_real_status<M: Model>(c: b::fmi2Component, kind: b::fmi2StatusKind, v: *mut b::fmi2Real) -> CStatus {
    let body = |i: &mut Instance<M>| {
        i.only("fmi2GetRealStatus", Interface::CoSimulation)?;
        if kind != b::fmi2StatusKind_fmi2LastSuccessfulTime || v.is_null() {
            return Err(
                i.fail(format!("fmi2GetRealStatus: only fmi2LastSuccessfulTime (2) is available, with a non-null value (kind = {kind})"))
            );
        }
        // SAFETY: checked non-null, a valid place (the caller's contract)
        unsafe { *v = i.core.time };
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, "fmi2GetRealStatus", body) }
}

pub unsafe fn get_boolean_status<M: Model>(c: b::fmi2Component, kind: b::fmi2StatusKind, v: *mut b::fmi2Boolean) -> CStatus {
    let body = |i: &mut Instance<M>| {
        i.only("fmi2GetBooleanStatus", Interface::CoSimulation)?;
        if kind != b::fmi2StatusKind_fmi2Terminated || v.is_null() {
            return Err(
                i.fail(format!("fmi2GetBooleanStatus: only fmi2Terminated (3) is available, with a non-null value (kind = {kind})"))
            );
        }
        // SAFETY: checked non-null, a valid place (the caller's contract)
        unsafe { *v = 0 };
        Ok(Status::Ok)
    };
    // SAFETY: the caller's contract
    unsafe { with::<M>(c, "fmi2GetBooleanStatus", body) }
}

/// `fmi2Boolean` as our f64 value and back.
pub fn from_bool(x: c_int) -> f64 {
    (x != 0) as i32 as f64
}

pub fn to_bool(x: f64) -> c_int {
    (x != 0.0) as c_int
}

pub use common::{free_instance, no_such_type, unsupported};

/// Exports every FMI 2.0 and FMI 3.0 function for model type `$m`.
#[macro_export]
macro_rules! export_fmu {
    ($m:ty) => {
        $crate::export_fmi2!($m);
        $crate::export_fmi3!($m);
    };
}

/// One exported C function, `$name` of the header's type `$ty`: the signature is checked
/// against the header at compile time.
#[doc(hidden)]
#[macro_export]
macro_rules! export_fn {
    ($sys:ident, $name:ident: $ty:ident ($($arg:ident: $at:ty),*) $(-> $ret:ty)? $body:block) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name($($arg: $at),*) $(-> $ret)? {
            // SAFETY: the host calls with the standard's preconditions, which are the
            // safety contract of every function this forwards to
            #[allow(unused_unsafe)]
            unsafe { $body }
        }
        const _: $crate::$sys::$ty = Some($name);
    };
}

#[macro_export]
macro_rules! export_fmi2 {
    ($m:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        mod __fmi2_exports {
            use super::*;
            use $crate::fmi2 as f;
            use $crate::fmi2_sys::*;
            use $crate::{common as c2, Instance as I, Type};
            type M = $m;
            type S = fmi2Status;
            type C = fmi2Component;
            type Vr = *const fmi2ValueReference;
            #[no_mangle] pub extern "C" fn fmi2GetTypesPlatform() -> *const std::ffi::c_char { f::get_types_platform() }
            const _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
            #[no_mangle] pub extern "C" fn fmi2GetVersion() -> *const std::ffi::c_char { f::get_version() }
            const _: fmi2GetVersionTYPE = Some(fmi2GetVersion);
            $crate::export_fn!(fmi2_sys, fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE (c: C, on: fmi2Boolean, n: usize, cats: *const fmi2String) -> S { c2::set_debug_logging::<M>(c, "fmi2SetDebugLogging", on != 0, n, cats) });
            $crate::export_fn!(fmi2_sys, fmi2Instantiate: fmi2InstantiateTYPE (n: fmi2String, t: fmi2Type, g: fmi2String, r: fmi2String, cb: *const fmi2CallbackFunctions, vis: fmi2Boolean, log: fmi2Boolean) -> C { f::instantiate::<M>(n, t, g, r, cb, vis, log) });
            $crate::export_fn!(fmi2_sys, fmi2FreeInstance: fmi2FreeInstanceTYPE (c: C) { f::free_instance::<M>(c) });
            $crate::export_fn!(fmi2_sys, fmi2SetupExperiment: fmi2SetupExperimentTYPE (c: C, td: fmi2Boolean, tol: fmi2Real, t0: fmi2Real, sd: fmi2Boolean, t1: fmi2Real) -> S { f::setup_experiment::<M>(c, td, tol, t0, sd, t1) });
            $crate::export_fn!(fmi2_sys, fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE (c: C) -> S { f::enter_initialization_mode::<M>(c) });
            $crate::export_fn!(fmi2_sys, fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE (c: C) -> S { c2::plain::<M>(c, "fmi2ExitInitializationMode", I::exit_initialization) });
            $crate::export_fn!(fmi2_sys, fmi2Terminate: fmi2TerminateTYPE (c: C) -> S { c2::plain::<M>(c, "fmi2Terminate", I::terminate) });
            $crate::export_fn!(fmi2_sys, fmi2Reset: fmi2ResetTYPE (c: C) -> S { c2::plain::<M>(c, "fmi2Reset", I::reset) });
            $crate::export_fn!(fmi2_sys, fmi2GetReal: fmi2GetRealTYPE (c: C, vr: Vr, n: usize, v: *mut fmi2Real) -> S { f::get_as::<M, f64>(c, "fmi2GetReal", Type::Real, vr, n, v, |x| x) });
            $crate::export_fn!(fmi2_sys, fmi2GetInteger: fmi2GetIntegerTYPE (c: C, vr: Vr, n: usize, v: *mut fmi2Integer) -> S { f::get_as::<M, fmi2Integer>(c, "fmi2GetInteger", Type::Integer, vr, n, v, |x| x as fmi2Integer) });
            $crate::export_fn!(fmi2_sys, fmi2GetBoolean: fmi2GetBooleanTYPE (c: C, vr: Vr, n: usize, v: *mut fmi2Boolean) -> S { f::get_as::<M, fmi2Boolean>(c, "fmi2GetBoolean", Type::Boolean, vr, n, v, f::to_bool) });
            $crate::export_fn!(fmi2_sys, fmi2GetString: fmi2GetStringTYPE (c: C, vr: Vr, n: usize, _v: *mut fmi2String) -> S { f::no_such_type::<M>(c, "fmi2GetString", vr, n) });
            $crate::export_fn!(fmi2_sys, fmi2SetReal: fmi2SetRealTYPE (c: C, vr: Vr, n: usize, v: *const fmi2Real) -> S { f::set_as::<M, f64>(c, "fmi2SetReal", Type::Real, vr, n, v, |x| x) });
            $crate::export_fn!(fmi2_sys, fmi2SetInteger: fmi2SetIntegerTYPE (c: C, vr: Vr, n: usize, v: *const fmi2Integer) -> S { f::set_as::<M, fmi2Integer>(c, "fmi2SetInteger", Type::Integer, vr, n, v, |x| x as f64) });
            $crate::export_fn!(fmi2_sys, fmi2SetBoolean: fmi2SetBooleanTYPE (c: C, vr: Vr, n: usize, v: *const fmi2Boolean) -> S { f::set_as::<M, fmi2Boolean>(c, "fmi2SetBoolean", Type::Boolean, vr, n, v, f::from_bool) });
            $crate::export_fn!(fmi2_sys, fmi2SetString: fmi2SetStringTYPE (c: C, vr: Vr, n: usize, _v: *const fmi2String) -> S { f::no_such_type::<M>(c, "fmi2SetString", vr, n) });
            $crate::export_fn!(fmi2_sys, fmi2GetFMUstate: fmi2GetFMUstateTYPE (c: C, s: *mut fmi2FMUstate) -> S { c2::get_fmu_state::<M>(c, s, "fmi2GetFMUstate") });
            $crate::export_fn!(fmi2_sys, fmi2SetFMUstate: fmi2SetFMUstateTYPE (c: C, s: fmi2FMUstate) -> S { c2::set_fmu_state::<M>(c, s, "fmi2SetFMUstate") });
            $crate::export_fn!(fmi2_sys, fmi2FreeFMUstate: fmi2FreeFMUstateTYPE (c: C, s: *mut fmi2FMUstate) -> S { c2::free_fmu_state::<M>(c, s, "fmi2FreeFMUstate") });
            $crate::export_fn!(fmi2_sys, fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE (c: C, s: fmi2FMUstate, size: *mut usize) -> S { c2::serialized_fmu_state_size::<M>(c, s, size, "fmi2SerializedFMUstateSize") });
            $crate::export_fn!(fmi2_sys, fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE (c: C, s: fmi2FMUstate, b: *mut fmi2Byte, size: usize) -> S { c2::serialize_fmu_state::<M>(c, s, b as *mut u8, size, "fmi2SerializeFMUstate") });
            $crate::export_fn!(fmi2_sys, fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE (c: C, b: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate) -> S { c2::deserialize_fmu_state::<M>(c, b as *const u8, size, s, "fmi2DeSerializeFMUstate") });
            $crate::export_fn!(fmi2_sys, fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE (c: C, u: Vr, nu: usize, k: Vr, nk: usize, dk: *const fmi2Real, du: *mut fmi2Real) -> S { f::get_directional_derivative::<M>(c, u, nu, k, nk, dk, du) });
            $crate::export_fn!(fmi2_sys, fmi2EnterEventMode: fmi2EnterEventModeTYPE (c: C) -> S { c2::plain_me::<M>(c, "fmi2EnterEventMode", I::enter_event_mode) });
            $crate::export_fn!(fmi2_sys, fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE (c: C, e: *mut fmi2EventInfo) -> S { f::new_discrete_states::<M>(c, e) });
            $crate::export_fn!(fmi2_sys, fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE (c: C) -> S { c2::plain_me::<M>(c, "fmi2EnterContinuousTimeMode", I::enter_continuous_time_mode) });
            $crate::export_fn!(fmi2_sys, fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE (c: C, _np: fmi2Boolean, e: *mut fmi2Boolean, t: *mut fmi2Boolean) -> S { c2::completed_integrator_step::<M, fmi2Boolean>(c, "fmi2CompletedIntegratorStep", e, t, 1, 0) });
            $crate::export_fn!(fmi2_sys, fmi2SetTime: fmi2SetTimeTYPE (c: C, t: fmi2Real) -> S { c2::set_time::<M>(c, "fmi2SetTime", t) });
            $crate::export_fn!(fmi2_sys, fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE (c: C, x: *const fmi2Real, n: usize) -> S { c2::set_continuous_states::<M>(c, "fmi2SetContinuousStates", "x", x, n) });
            $crate::export_fn!(fmi2_sys, fmi2GetDerivatives: fmi2GetDerivativesTYPE (c: C, x: *mut fmi2Real, n: usize) -> S { c2::vector::<M>(c, "fmi2GetDerivatives", x, n, I::get_derivatives) });
            $crate::export_fn!(fmi2_sys, fmi2GetEventIndicators: fmi2GetEventIndicatorsTYPE (c: C, _z: *mut fmi2Real, n: usize) -> S { c2::get_event_indicators::<M>(c, "fmi2GetEventIndicators", "ni", n) });
            $crate::export_fn!(fmi2_sys, fmi2GetContinuousStates: fmi2GetContinuousStatesTYPE (c: C, x: *mut fmi2Real, n: usize) -> S { c2::vector::<M>(c, "fmi2GetContinuousStates", x, n, I::get_states) });
            $crate::export_fn!(fmi2_sys, fmi2GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE (c: C, x: *mut fmi2Real, n: usize) -> S { c2::vector::<M>(c, "fmi2GetNominalsOfContinuousStates", x, n, I::get_nominals) });
            $crate::export_fn!(fmi2_sys, fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE (c: C, _vr: Vr, _n: usize, _o: *const fmi2Integer, _v: *const fmi2Real) -> S { f::unsupported::<M>(c, "fmi2SetRealInputDerivatives") });
            $crate::export_fn!(fmi2_sys, fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE (c: C, _vr: Vr, _n: usize, _o: *const fmi2Integer, _v: *mut fmi2Real) -> S { f::unsupported::<M>(c, "fmi2GetRealOutputDerivatives") });
            $crate::export_fn!(fmi2_sys, fmi2DoStep: fmi2DoStepTYPE (c: C, t: fmi2Real, h: fmi2Real, _np: fmi2Boolean) -> S { f::do_step::<M>(c, t, h) });
            $crate::export_fn!(fmi2_sys, fmi2CancelStep: fmi2CancelStepTYPE (c: C) -> S { f::unsupported::<M>(c, "fmi2CancelStep") });
            $crate::export_fn!(fmi2_sys, fmi2GetStatus: fmi2GetStatusTYPE (c: C, _k: fmi2StatusKind, _v: *mut fmi2Status) -> S { f::unsupported::<M>(c, "fmi2GetStatus") });
            $crate::export_fn!(fmi2_sys, fmi2GetRealStatus: fmi2GetRealStatusTYPE (c: C, k: fmi2StatusKind, v: *mut fmi2Real) -> S { f::get_real_status::<M>(c, k, v) });
            $crate::export_fn!(fmi2_sys, fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE (c: C, _k: fmi2StatusKind, _v: *mut fmi2Integer) -> S { f::unsupported::<M>(c, "fmi2GetIntegerStatus") });
            $crate::export_fn!(fmi2_sys, fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE (c: C, k: fmi2StatusKind, v: *mut fmi2Boolean) -> S { f::get_boolean_status::<M>(c, k, v) });
            $crate::export_fn!(fmi2_sys, fmi2GetStringStatus: fmi2GetStringStatusTYPE (c: C, _k: fmi2StatusKind, _v: *mut fmi2String) -> S { f::unsupported::<M>(c, "fmi2GetStringStatus") });
        }
    };
}

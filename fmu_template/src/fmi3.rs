//! FMI 3.0 C functions, generic over the model; [`crate::export_fmu!`] exports them by name.
//! `fmi3Boolean` arrives as `u8` so that a host passing 2 for true is not undefined behaviour.
#![allow(clippy::missing_safety_doc, non_snake_case)]

use crate::instance::{c_slice, c_slice_mut, get_values, guard, no_panic, set_values, resource_dir, Instance, Interface, Status};
use crate::common::{self, cstr, inst, st};
use crate::{Model, Type};
use std::ffi::{c_char, c_int, c_void, CString};

pub type LogMessage = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

pub fn get_version() -> *const c_char {
    c"3.0".as_ptr()
}

pub unsafe fn instantiate<M: Model>(
    interface: Interface,
    name: *const c_char,
    token: *const c_char,
    resources: *const c_char,
    logging_on: u8,
    env: *mut c_void,
    log_message: Option<LogMessage>,
) -> *mut c_void {
    no_panic(std::ptr::null_mut(), || {
        let log = move |s: Status, cat: &str, msg: &str| {
            if let Some(f) = log_message {
                let cat = CString::new(cat).unwrap_or_default();
                let msg = CString::new(msg.replace('\0', " ")).unwrap_or_default();
                f(env, s as c_int, cat.as_ptr(), msg.as_ptr());
            }
        };
        let fname = match interface {
            Interface::ModelExchange => "fmi3InstantiateModelExchange",
            Interface::CoSimulation => "fmi3InstantiateCoSimulation",
        };
        let Some(name_s) = cstr(name).filter(|s| !s.is_empty()) else {
            log(Status::Error, "logStatusError", &format!("{fname}: instanceName must be a non-empty string"));
            return std::ptr::null_mut();
        };
        let Some(token) = cstr(token) else {
            log(Status::Error, "logStatusError", &format!("{fname}: instantiationToken is null"));
            return std::ptr::null_mut();
        };
        let res = cstr(resources).and_then(resource_dir);
        match Instance::<M>::new(name_s, interface, 3, Some(token), res.as_deref(), logging_on != 0, Box::new(log.clone())) {
            Ok(i) => Box::into_raw(Box::new(i)) as *mut c_void,
            Err(e) => {
                log(Status::Error, "logStatusError", &format!("{fname}: {e}"));
                std::ptr::null_mut()
            }
        }
    })
}

pub unsafe fn free_instance<M: Model>(c: *mut c_void) {
    common::free_instance::<M>(c)
}

pub unsafe fn set_debug_logging<M: Model>(c: *mut c_void, on: u8, n: usize, cats: *const *const c_char) -> c_int {
    common::set_debug_logging::<M>(c, "fmi3SetDebugLogging", on != 0, n, cats)
}

pub unsafe fn enter_initialization_mode<M: Model>(c: *mut c_void, _td: u8, _tol: f64, start: f64, stop_def: u8, stop: f64) -> c_int {
    guard(inst::<M>(c), "fmi3EnterInitializationMode", |i| st(i.enter_initialization(start, (stop_def != 0).then_some(stop)))) as c_int
}

pub unsafe fn exit_initialization_mode<M: Model>(c: *mut c_void) -> c_int {
    common::plain::<M>(c, "fmi3ExitInitializationMode", Instance::exit_initialization)
}

pub unsafe fn enter_event_mode<M: Model>(c: *mut c_void) -> c_int {
    common::plain_me::<M>(c, "fmi3EnterEventMode", Instance::enter_event_mode)
}

pub unsafe fn terminate<M: Model>(c: *mut c_void) -> c_int {
    common::plain::<M>(c, "fmi3Terminate", Instance::terminate)
}

pub unsafe fn reset<M: Model>(c: *mut c_void) -> c_int {
    common::plain::<M>(c, "fmi3Reset", Instance::reset)
}

#[inline(always)]
pub unsafe fn get_as<M: Model, T: Copy + 'static>(c: *mut c_void, fname: &str, ty: Type, vr: *const u32, nvr: usize, out: *mut T, nv: usize, conv: impl Fn(f64) -> T) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        let vrs = c_slice(vr, nvr).ok_or_else(|| i.fail(format!("{fname}: valueReferences is null")))?;
        let out = c_slice_mut(out, nv).ok_or_else(|| i.fail(format!("{fname}: values is null")))?;
        get_values(i, fname, ty, vrs, out, conv)
    }) as c_int
}

#[inline(always)]
pub unsafe fn set_as<M: Model, T: Copy + 'static>(c: *mut c_void, fname: &str, ty: Type, vr: *const u32, nvr: usize, vals: *const T, nv: usize, conv: impl Fn(T) -> f64) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        let vrs = c_slice(vr, nvr).ok_or_else(|| i.fail(format!("{fname}: valueReferences is null")))?;
        let vals = c_slice(vals, nv).ok_or_else(|| i.fail(format!("{fname}: values is null")))?;
        set_values(i, fname, ty, vrs, vals, conv)
    }) as c_int
}

/// Getters and setters of types this model family does not use.
pub unsafe fn no_such_type<M: Model>(c: *mut c_void, fname: &str, vr: *const u32, nvr: usize) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        let vrs = c_slice(vr, nvr).ok_or_else(|| i.fail(format!("{fname}: valueReferences is null")))?;
        match vrs.first() {
            None => Ok(Status::Ok),
            Some(vr) => Err(i.fail(format!("{fname}: value reference {vr} is not a variable of this type (this FMU has only Float64, Int32 and Boolean variables)"))),
        }
    }) as c_int
}

pub unsafe fn get_number_of_variable_dependencies<M: Model>(c: *mut c_void, vr: u32, n: *mut usize) -> c_int {
    guard(inst::<M>(c), "fmi3GetNumberOfVariableDependencies", |i| {
        let var = dependent(i, vr)?;
        if n.is_null() {
            return Err(i.fail("fmi3GetNumberOfVariableDependencies: nDependencies is null"));
        }
        *n = i.var(var).depends_on.len();
        Ok(Status::Ok)
    }) as c_int
}

fn dependent<M: Model>(i: &Instance<M>, vr: u32) -> Result<usize, Status> {
    let idx = (vr as usize).wrapping_sub(1);
    if idx >= i.model.info().vars.len() {
        return Err(i.fail(format!("fmi3GetVariableDependencies: unknown value reference {vr}")));
    }
    Ok(idx)
}

pub unsafe fn get_variable_dependencies<M: Model>(c: *mut c_void, vr: u32, ed: *mut usize, ind: *mut u32, ei: *mut usize, kinds: *mut c_int, n: usize) -> c_int {
    guard(inst::<M>(c), "fmi3GetVariableDependencies", |i| {
        let var = dependent(i, vr)?;
        let deps = i.var(var).depends_on.clone();
        if n != deps.len() {
            return Err(i.fail(format!("fmi3GetVariableDependencies: nDependencies = {n}, expected {}", deps.len())));
        }
        let null = |i: &Instance<M>| i.fail("fmi3GetVariableDependencies: a null array");
        let ed = c_slice_mut(ed, n).ok_or_else(|| null(i))?;
        let ind = c_slice_mut(ind, n).ok_or_else(|| null(i))?;
        let ei = c_slice_mut(ei, n).ok_or_else(|| null(i))?;
        let kinds = c_slice_mut(kinds, n).ok_or_else(|| null(i))?;
        for (k, d) in deps.iter().enumerate() {
            ed[k] = 0;
            ind[k] = *d as u32 + 1;
            ei[k] = 0;
            kinds[k] = 5; // fmi3Dependent
        }
        Ok(Status::Ok)
    }) as c_int
}

pub unsafe fn get_fmu_state<M: Model>(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    common::get_fmu_state::<M>(c, state, "fmi3GetFMUState")
}
pub unsafe fn set_fmu_state<M: Model>(c: *mut c_void, state: *mut c_void) -> c_int {
    common::set_fmu_state::<M>(c, state, "fmi3SetFMUState")
}
pub unsafe fn free_fmu_state<M: Model>(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    common::free_fmu_state::<M>(c, state, "fmi3FreeFMUState")
}
pub unsafe fn serialized_fmu_state_size<M: Model>(c: *mut c_void, state: *mut c_void, size: *mut usize) -> c_int {
    common::serialized_fmu_state_size::<M>(c, state, size, "fmi3SerializedFMUStateSize")
}
pub unsafe fn serialize_fmu_state<M: Model>(c: *mut c_void, state: *mut c_void, b: *mut u8, size: usize) -> c_int {
    common::serialize_fmu_state::<M>(c, state, b as *mut c_char, size, "fmi3SerializeFMUState")
}
pub unsafe fn deserialize_fmu_state<M: Model>(c: *mut c_void, b: *const u8, size: usize, state: *mut *mut c_void) -> c_int {
    common::deserialize_fmu_state::<M>(c, b as *const c_char, size, state, "fmi3DeserializeFMUState")
}

#[allow(clippy::too_many_arguments)]
pub unsafe fn get_directional_derivative<M: Model>(c: *mut c_void, fname: &str, u: *const u32, nu: usize, k: *const u32, nk: usize, seed: *const f64, ns: usize, sens: *mut f64, nsens: usize, adjoint: bool) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        let null = |i: &Instance<M>| i.fail(format!("{fname}: a null array"));
        let u = c_slice(u, nu).ok_or_else(|| null(i))?;
        let k = c_slice(k, nk).ok_or_else(|| null(i))?;
        let seed = c_slice(seed, ns).ok_or_else(|| null(i))?;
        let sens = c_slice_mut(sens, nsens).ok_or_else(|| null(i))?;
        if adjoint {
            // seed over unknowns, sensitivity over knowns: J^T v, one known at a time
            let mut col = vec![0.0; ns];
            for (kk, &kvr) in k.iter().enumerate() {
                i.directional(fname, u, &[kvr], &[1.0], &mut col)?;
                sens[kk] = col.iter().zip(seed).map(|(a, b)| a * b).sum();
            }
            Ok(Status::Ok)
        } else {
            st(i.directional(fname, u, k, seed, sens))
        }
    }) as c_int
}

pub unsafe fn update_discrete_states<M: Model>(c: *mut c_void, need: *mut u8, term: *mut u8, nom: *mut u8, vals: *mut u8, ne_def: *mut u8, ne: *mut f64) -> c_int {
    guard(inst::<M>(c), "fmi3UpdateDiscreteStates", |i| {
        i.only("fmi3UpdateDiscreteStates", Interface::ModelExchange)?;
        if [need, term, nom, vals, ne_def].iter().any(|p| p.is_null()) || ne.is_null() {
            return Err(i.fail("fmi3UpdateDiscreteStates: a null output argument"));
        }
        let next = i.update_discrete()?;
        *need = 0;
        *term = 0;
        *nom = 0;
        *vals = 0;
        *ne_def = next.is_some() as u8;
        *ne = next.unwrap_or(0.0);
        Ok(Status::Ok)
    }) as c_int
}

pub unsafe fn enter_continuous_time_mode<M: Model>(c: *mut c_void) -> c_int {
    common::plain_me::<M>(c, "fmi3EnterContinuousTimeMode", Instance::enter_continuous_time_mode)
}

pub unsafe fn completed_integrator_step<M: Model>(c: *mut c_void, _np: u8, enter: *mut u8, term: *mut u8) -> c_int {
    common::completed_integrator_step::<M, _>(c, "fmi3CompletedIntegratorStep", enter, term, 1, 0)
}

pub unsafe fn set_time<M: Model>(c: *mut c_void, t: f64) -> c_int {
    common::set_time::<M>(c, "fmi3SetTime", t)
}

pub unsafe fn set_continuous_states<M: Model>(c: *mut c_void, x: *const f64, nx: usize) -> c_int {
    common::set_continuous_states::<M>(c, "fmi3SetContinuousStates", "continuousStates", x, nx)
}

pub unsafe fn get_derivatives<M: Model>(c: *mut c_void, dx: *mut f64, nx: usize) -> c_int {
    common::vector::<M>(c, "fmi3GetContinuousStateDerivatives", dx, nx, Instance::get_derivatives)
}
pub unsafe fn get_continuous_states<M: Model>(c: *mut c_void, x: *mut f64, nx: usize) -> c_int {
    common::vector::<M>(c, "fmi3GetContinuousStates", x, nx, Instance::get_states)
}
pub unsafe fn get_nominals<M: Model>(c: *mut c_void, x: *mut f64, nx: usize) -> c_int {
    common::vector::<M>(c, "fmi3GetNominalsOfContinuousStates", x, nx, Instance::get_nominals)
}

pub unsafe fn get_event_indicators<M: Model>(c: *mut c_void, _z: *mut f64, ni: usize) -> c_int {
    common::get_event_indicators::<M>(c, "fmi3GetEventIndicators", "nEventIndicators", ni)
}

pub unsafe fn get_number_of<M: Model>(c: *mut c_void, fname: &str, n: *mut usize, states: bool) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        if n.is_null() {
            return Err(i.fail(format!("{fname}: output argument is null")));
        }
        *n = if states { i.model.info().states.len() } else { 0 };
        Ok(Status::Ok)
    }) as c_int
}

#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(c: *mut c_void, t: f64, h: f64, _np: u8, event: *mut u8, term: *mut u8, early: *mut u8, last: *mut f64) -> c_int {
    guard(inst::<M>(c), "fmi3DoStep", |i| {
        i.only("fmi3DoStep", Interface::CoSimulation)?;
        if event.is_null() || term.is_null() || early.is_null() || last.is_null() {
            return Err(i.fail("fmi3DoStep: a null output argument"));
        }
        let r = i.do_step(t, h);
        *event = 0;
        *term = 0;
        *early = 0;
        *last = i.core.time;
        st(r)
    }) as c_int
}

/// Functions of capabilities this FMU does not declare: a logged Error, never a crash.
pub unsafe fn unsupported<M: Model>(c: *mut c_void, fname: &str) -> c_int {
    guard(inst::<M>(c), fname, |i| Err(i.fail(format!("{fname} is not supported by this FMU (see its capability flags)")))) as c_int
}

pub unsafe fn enter_configuration_mode<M: Model>(c: *mut c_void) -> c_int {
    guard(inst::<M>(c), "fmi3EnterConfigurationMode", |i| {
        Err(i.fail("fmi3EnterConfigurationMode: this FMU has no structural parameters"))
    }) as c_int
}

/// See [`crate::export_fmu!`].
#[macro_export]
macro_rules! export_fmi3 {
    ($m:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        mod __fmi3_exports {
            use super::*;
            use std::ffi::{c_char, c_int, c_void};
            use $crate::fmi3 as f;
            use $crate::Type;
            type M = $m;
            type B = u8;
            type Vr = *const u32;
            macro_rules! other_type {
                ($get:ident, $set:ident, $t:ty) => {
                    #[no_mangle] pub unsafe extern "C" fn $get(c: *mut c_void, vr: Vr, n: usize, _v: *mut $t, _nv: usize) -> c_int { f::no_such_type::<M>(c, stringify!($get), vr, n) }
                    #[no_mangle] pub unsafe extern "C" fn $set(c: *mut c_void, vr: Vr, n: usize, _v: *const $t, _nv: usize) -> c_int { f::no_such_type::<M>(c, stringify!($set), vr, n) }
                };
            }
            #[no_mangle] pub extern "C" fn fmi3GetVersion() -> *const c_char { f::get_version() }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetDebugLogging(c: *mut c_void, on: B, n: usize, cats: *const *const c_char) -> c_int { f::set_debug_logging::<M>(c, on, n, cats) }
            #[no_mangle] pub unsafe extern "C" fn fmi3InstantiateModelExchange(n: *const c_char, tok: *const c_char, res: *const c_char, _vis: B, log: B, env: *mut c_void, lm: Option<f::LogMessage>) -> *mut c_void {
                f::instantiate::<M>($crate::Interface::ModelExchange, n, tok, res, log, env, lm)
            }
            #[no_mangle] pub unsafe extern "C" fn fmi3InstantiateCoSimulation(n: *const c_char, tok: *const c_char, res: *const c_char, _vis: B, log: B, _em: B, _er: B, _req: Vr, _nreq: usize, env: *mut c_void, lm: Option<f::LogMessage>, _iu: *const c_void) -> *mut c_void {
                f::instantiate::<M>($crate::Interface::CoSimulation, n, tok, res, log, env, lm)
            }
            #[no_mangle] pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(_n: *const c_char, _tok: *const c_char, _res: *const c_char, _vis: B, _log: B, env: *mut c_void, lm: Option<f::LogMessage>, _cu: *const c_void, _lp: *const c_void, _up: *const c_void) -> *mut c_void {
                if let Some(lm) = lm { lm(env, 3, c"logStatusError".as_ptr(), c"fmi3InstantiateScheduledExecution: this FMU does not support Scheduled Execution".as_ptr()); }
                std::ptr::null_mut()
            }
            #[no_mangle] pub unsafe extern "C" fn fmi3FreeInstance(c: *mut c_void) { f::free_instance::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi3EnterInitializationMode(c: *mut c_void, td: B, tol: f64, t0: f64, sd: B, t1: f64) -> c_int { f::enter_initialization_mode::<M>(c, td, tol, t0, sd, t1) }
            #[no_mangle] pub unsafe extern "C" fn fmi3ExitInitializationMode(c: *mut c_void) -> c_int { f::exit_initialization_mode::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi3EnterEventMode(c: *mut c_void) -> c_int { f::enter_event_mode::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi3Terminate(c: *mut c_void) -> c_int { f::terminate::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi3Reset(c: *mut c_void) -> c_int { f::reset::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetFloat64(c: *mut c_void, vr: Vr, n: usize, v: *mut f64, nv: usize) -> c_int { f::get_as::<M, f64>(c, "fmi3GetFloat64", Type::Real, vr, n, v, nv, |x| x) }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetFloat64(c: *mut c_void, vr: Vr, n: usize, v: *const f64, nv: usize) -> c_int { f::set_as::<M, f64>(c, "fmi3SetFloat64", Type::Real, vr, n, v, nv, |x| x) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetInt32(c: *mut c_void, vr: Vr, n: usize, v: *mut i32, nv: usize) -> c_int { f::get_as::<M, i32>(c, "fmi3GetInt32", Type::Integer, vr, n, v, nv, |x| x as i32) }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetInt32(c: *mut c_void, vr: Vr, n: usize, v: *const i32, nv: usize) -> c_int { f::set_as::<M, i32>(c, "fmi3SetInt32", Type::Integer, vr, n, v, nv, |x| x as f64) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetBoolean(c: *mut c_void, vr: Vr, n: usize, v: *mut B, nv: usize) -> c_int { f::get_as::<M, B>(c, "fmi3GetBoolean", Type::Boolean, vr, n, v, nv, |x| (x != 0.0) as B) }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetBoolean(c: *mut c_void, vr: Vr, n: usize, v: *const B, nv: usize) -> c_int { f::set_as::<M, B>(c, "fmi3SetBoolean", Type::Boolean, vr, n, v, nv, |x| (x != 0) as i32 as f64) }
            other_type!(fmi3GetFloat32, fmi3SetFloat32, f32);
            other_type!(fmi3GetInt8, fmi3SetInt8, i8);
            other_type!(fmi3GetUInt8, fmi3SetUInt8, u8);
            other_type!(fmi3GetInt16, fmi3SetInt16, i16);
            other_type!(fmi3GetUInt16, fmi3SetUInt16, u16);
            other_type!(fmi3GetUInt32, fmi3SetUInt32, u32);
            other_type!(fmi3GetInt64, fmi3SetInt64, i64);
            other_type!(fmi3GetUInt64, fmi3SetUInt64, u64);
            other_type!(fmi3GetString, fmi3SetString, *const c_char);
            #[no_mangle] pub unsafe extern "C" fn fmi3GetBinary(c: *mut c_void, vr: Vr, n: usize, _s: *mut usize, _v: *mut *const u8, _nv: usize) -> c_int { f::no_such_type::<M>(c, "fmi3GetBinary", vr, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetBinary(c: *mut c_void, vr: Vr, n: usize, _s: *const usize, _v: *const *const u8, _nv: usize) -> c_int { f::no_such_type::<M>(c, "fmi3SetBinary", vr, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetClock(c: *mut c_void, vr: Vr, n: usize, _v: *mut B) -> c_int { f::no_such_type::<M>(c, "fmi3GetClock", vr, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetClock(c: *mut c_void, vr: Vr, n: usize, _v: *const B) -> c_int { f::no_such_type::<M>(c, "fmi3SetClock", vr, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(c: *mut c_void, vr: u32, n: *mut usize) -> c_int { f::get_number_of_variable_dependencies::<M>(c, vr, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetVariableDependencies(c: *mut c_void, vr: u32, ed: *mut usize, ind: *mut u32, ei: *mut usize, k: *mut c_int, n: usize) -> c_int { f::get_variable_dependencies::<M>(c, vr, ed, ind, ei, k, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetFMUState(c: *mut c_void, s: *mut *mut c_void) -> c_int { f::get_fmu_state::<M>(c, s) }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetFMUState(c: *mut c_void, s: *mut c_void) -> c_int { f::set_fmu_state::<M>(c, s) }
            #[no_mangle] pub unsafe extern "C" fn fmi3FreeFMUState(c: *mut c_void, s: *mut *mut c_void) -> c_int { f::free_fmu_state::<M>(c, s) }
            #[no_mangle] pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: *mut c_void, s: *mut c_void, size: *mut usize) -> c_int { f::serialized_fmu_state_size::<M>(c, s, size) }
            #[no_mangle] pub unsafe extern "C" fn fmi3SerializeFMUState(c: *mut c_void, s: *mut c_void, b: *mut u8, size: usize) -> c_int { f::serialize_fmu_state::<M>(c, s, b, size) }
            #[no_mangle] pub unsafe extern "C" fn fmi3DeserializeFMUState(c: *mut c_void, b: *const u8, size: usize, s: *mut *mut c_void) -> c_int { f::deserialize_fmu_state::<M>(c, b, size, s) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetDirectionalDerivative(c: *mut c_void, u: Vr, nu: usize, k: Vr, nk: usize, s: *const f64, ns: usize, o: *mut f64, no: usize) -> c_int { f::get_directional_derivative::<M>(c, "fmi3GetDirectionalDerivative", u, nu, k, nk, s, ns, o, no, false) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetAdjointDerivative(c: *mut c_void, u: Vr, nu: usize, k: Vr, nk: usize, s: *const f64, ns: usize, o: *mut f64, no: usize) -> c_int { f::get_directional_derivative::<M>(c, "fmi3GetAdjointDerivative", u, nu, k, nk, s, ns, o, no, true) }
            #[no_mangle] pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: *mut c_void) -> c_int { f::enter_configuration_mode::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: *mut c_void) -> c_int { f::unsupported::<M>(c, "fmi3ExitConfigurationMode") }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetIntervalDecimal(c: *mut c_void, _vr: Vr, _n: usize, _i: *mut f64, _q: *mut c_int) -> c_int { f::unsupported::<M>(c, "fmi3GetIntervalDecimal") }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetIntervalFraction(c: *mut c_void, _vr: Vr, _n: usize, _i: *mut u64, _r: *mut u64, _q: *mut c_int) -> c_int { f::unsupported::<M>(c, "fmi3GetIntervalFraction") }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetShiftDecimal(c: *mut c_void, _vr: Vr, _n: usize, _s: *mut f64) -> c_int { f::unsupported::<M>(c, "fmi3GetShiftDecimal") }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetShiftFraction(c: *mut c_void, _vr: Vr, _n: usize, _i: *mut u64, _r: *mut u64) -> c_int { f::unsupported::<M>(c, "fmi3GetShiftFraction") }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetIntervalDecimal(c: *mut c_void, _vr: Vr, _n: usize, _i: *const f64) -> c_int { f::unsupported::<M>(c, "fmi3SetIntervalDecimal") }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetIntervalFraction(c: *mut c_void, _vr: Vr, _n: usize, _i: *const u64, _r: *const u64) -> c_int { f::unsupported::<M>(c, "fmi3SetIntervalFraction") }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetShiftDecimal(c: *mut c_void, _vr: Vr, _n: usize, _s: *const f64) -> c_int { f::unsupported::<M>(c, "fmi3SetShiftDecimal") }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetShiftFraction(c: *mut c_void, _vr: Vr, _n: usize, _i: *const u64, _r: *const u64) -> c_int { f::unsupported::<M>(c, "fmi3SetShiftFraction") }
            #[no_mangle] pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: *mut c_void) -> c_int { f::unsupported::<M>(c, "fmi3EvaluateDiscreteStates") }
            #[no_mangle] pub unsafe extern "C" fn fmi3UpdateDiscreteStates(c: *mut c_void, a: *mut B, b: *mut B, d: *mut B, e: *mut B, g: *mut B, t: *mut f64) -> c_int { f::update_discrete_states::<M>(c, a, b, d, e, g, t) }
            #[no_mangle] pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: *mut c_void) -> c_int { f::enter_continuous_time_mode::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi3CompletedIntegratorStep(c: *mut c_void, np: B, e: *mut B, t: *mut B) -> c_int { f::completed_integrator_step::<M>(c, np, e, t) }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetTime(c: *mut c_void, t: f64) -> c_int { f::set_time::<M>(c, t) }
            #[no_mangle] pub unsafe extern "C" fn fmi3SetContinuousStates(c: *mut c_void, x: *const f64, n: usize) -> c_int { f::set_continuous_states::<M>(c, x, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: *mut c_void, x: *mut f64, n: usize) -> c_int { f::get_derivatives::<M>(c, x, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetEventIndicators(c: *mut c_void, z: *mut f64, n: usize) -> c_int { f::get_event_indicators::<M>(c, z, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetContinuousStates(c: *mut c_void, x: *mut f64, n: usize) -> c_int { f::get_continuous_states::<M>(c, x, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: *mut c_void, x: *mut f64, n: usize) -> c_int { f::get_nominals::<M>(c, x, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: *mut c_void, n: *mut usize) -> c_int { f::get_number_of::<M>(c, "fmi3GetNumberOfEventIndicators", n, false) }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: *mut c_void, n: *mut usize) -> c_int { f::get_number_of::<M>(c, "fmi3GetNumberOfContinuousStates", n, true) }
            #[no_mangle] pub unsafe extern "C" fn fmi3EnterStepMode(c: *mut c_void) -> c_int { f::unsupported::<M>(c, "fmi3EnterStepMode (this FMU has no event mode in Co-Simulation)") }
            #[no_mangle] pub unsafe extern "C" fn fmi3GetOutputDerivatives(c: *mut c_void, _vr: Vr, _n: usize, _o: *const i32, _v: *mut f64, _nv: usize) -> c_int { f::unsupported::<M>(c, "fmi3GetOutputDerivatives") }
            #[no_mangle] pub unsafe extern "C" fn fmi3DoStep(c: *mut c_void, t: f64, h: f64, np: B, e: *mut B, term: *mut B, early: *mut B, last: *mut f64) -> c_int { f::do_step::<M>(c, t, h, np, e, term, early, last) }
            #[no_mangle] pub unsafe extern "C" fn fmi3ActivateModelPartition(c: *mut c_void, _clk: u32, _t: f64) -> c_int { f::unsupported::<M>(c, "fmi3ActivateModelPartition") }
        }
    };
}

//! FMI 2.0 C functions, generic over the model; [`crate::export_fmu!`] exports them by name.
#![allow(clippy::missing_safety_doc, non_snake_case)]

use crate::instance::{c_slice, c_slice_mut, get_values, guard, no_panic, set_values, resource_dir, Instance, Interface, Mode, Status};
use crate::common::{self, cstr, inst, st};
use crate::{Model, Type};
use std::ffi::{c_char, c_int, c_void, CString};

pub type Fmi2Logger = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<Fmi2Logger>,
    pub allocate_memory: *const c_void,
    pub free_memory: *const c_void,
    pub step_finished: *const c_void,
    pub component_environment: *mut c_void,
}

#[repr(C)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_of_continuous_states_changed: c_int,
    pub values_of_continuous_states_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

pub unsafe fn instantiate<M: Model>(
    name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resources: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    no_panic(std::ptr::null_mut(), || {
        let (logger, env) = if functions.is_null() { (None, std::ptr::null_mut()) } else { ((*functions).logger, (*functions).component_environment) };
        let name_s = cstr(name).unwrap_or("").to_string();
        let cname = CString::new(name_s.clone()).unwrap_or_default();
        let log = move |s: Status, cat: &str, msg: &str| {
            if let Some(f) = logger {
                let cat = CString::new(cat).unwrap_or_default();
                let msg = CString::new(msg.replace('\0', " ")).unwrap_or_default();
                f(env, cname.as_ptr(), s as c_int, cat.as_ptr(), c"%s".as_ptr(), msg.as_ptr());
            }
        };
        if name.is_null() || name_s.is_empty() {
            log(Status::Error, "logStatusError", "fmi2Instantiate: instanceName must be a non-empty string");
            return std::ptr::null_mut();
        }
        let interface = match fmu_type {
            0 => Interface::ModelExchange,
            1 => Interface::CoSimulation,
            t => {
                log(Status::Error, "logStatusError", &format!("fmi2Instantiate: fmuType = {t} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"));
                return std::ptr::null_mut();
            }
        };
        let Some(guid) = cstr(guid) else {
            log(Status::Error, "logStatusError", "fmi2Instantiate: fmuGUID is null");
            return std::ptr::null_mut();
        };
        let res = cstr(resources).and_then(resource_dir);
        match Instance::<M>::new(&name_s, interface, 2, Some(guid), res.as_deref(), logging_on != 0, Box::new(log.clone())) {
            Ok(i) => Box::into_raw(Box::new(i)) as *mut c_void,
            Err(e) => {
                log(Status::Error, "logStatusError", &format!("fmi2Instantiate: {e}"));
                std::ptr::null_mut()
            }
        }
    })
}

pub unsafe fn free_instance<M: Model>(c: *mut c_void) {
    common::free_instance::<M>(c)
}

pub unsafe fn set_debug_logging<M: Model>(c: *mut c_void, on: c_int, n: usize, cats: *const *const c_char) -> c_int {
    common::set_debug_logging::<M>(c, "fmi2SetDebugLogging", on != 0, n, cats)
}

pub unsafe fn setup_experiment<M: Model>(c: *mut c_void, _tol_def: c_int, _tol: f64, start: f64, stop_def: c_int, stop: f64) -> c_int {
    guard(inst::<M>(c), "fmi2SetupExperiment", |i| {
        i.check_mode("fmi2SetupExperiment", &[Mode::Instantiated])?;
        if !start.is_finite() || (stop_def != 0 && !(stop >= start)) {
            return Err(i.fail(format!("fmi2SetupExperiment: startTime = {start}, stopTime = {stop}")));
        }
        i.core.time = start;
        i.core.stop_time = (stop_def != 0).then_some(stop);
        Ok(Status::Ok)
    }) as c_int
}

pub unsafe fn enter_initialization_mode<M: Model>(c: *mut c_void) -> c_int {
    guard(inst::<M>(c), "fmi2EnterInitializationMode", |i| {
        let (t, s) = (i.core.time, i.core.stop_time);
        st(i.enter_initialization(t, s))
    }) as c_int
}

pub unsafe fn exit_initialization_mode<M: Model>(c: *mut c_void) -> c_int {
    common::plain::<M>(c, "fmi2ExitInitializationMode", Instance::exit_initialization)
}

pub unsafe fn terminate<M: Model>(c: *mut c_void) -> c_int {
    common::plain::<M>(c, "fmi2Terminate", Instance::terminate)
}

pub unsafe fn reset<M: Model>(c: *mut c_void) -> c_int {
    common::plain::<M>(c, "fmi2Reset", Instance::reset)
}

#[inline(always)]
unsafe fn get_as<M: Model, T: Copy + 'static>(c: *mut c_void, fname: &str, ty: Type, vr: *const u32, n: usize, out: *mut T, conv: impl Fn(f64) -> T) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        let vrs = c_slice(vr, n).ok_or_else(|| i.fail(format!("{fname}: vr is null")))?;
        let out = c_slice_mut(out, n).ok_or_else(|| i.fail(format!("{fname}: value is null")))?;
        get_values(i, fname, ty, vrs, out, conv)
    }) as c_int
}

#[inline(always)]
unsafe fn set_as<M: Model, T: Copy + 'static>(c: *mut c_void, fname: &str, ty: Type, vr: *const u32, n: usize, vals: *const T, conv: impl Fn(T) -> f64) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        let vrs = c_slice(vr, n).ok_or_else(|| i.fail(format!("{fname}: vr is null")))?;
        let vals = c_slice(vals, n).ok_or_else(|| i.fail(format!("{fname}: value is null")))?;
        set_values(i, fname, ty, vrs, vals, conv)
    }) as c_int
}

pub unsafe fn get_real<M: Model>(c: *mut c_void, vr: *const u32, n: usize, v: *mut f64) -> c_int {
    get_as::<M, f64>(c, "fmi2GetReal", Type::Real, vr, n, v, |x| x)
}
pub unsafe fn get_integer<M: Model>(c: *mut c_void, vr: *const u32, n: usize, v: *mut c_int) -> c_int {
    get_as::<M, c_int>(c, "fmi2GetInteger", Type::Integer, vr, n, v, |x| x as c_int)
}
pub unsafe fn get_boolean<M: Model>(c: *mut c_void, vr: *const u32, n: usize, v: *mut c_int) -> c_int {
    get_as::<M, c_int>(c, "fmi2GetBoolean", Type::Boolean, vr, n, v, |x| (x != 0.0) as c_int)
}
pub unsafe fn set_real<M: Model>(c: *mut c_void, vr: *const u32, n: usize, v: *const f64) -> c_int {
    set_as::<M, f64>(c, "fmi2SetReal", Type::Real, vr, n, v, |x| x)
}
pub unsafe fn set_integer<M: Model>(c: *mut c_void, vr: *const u32, n: usize, v: *const c_int) -> c_int {
    set_as::<M, c_int>(c, "fmi2SetInteger", Type::Integer, vr, n, v, |x| x as f64)
}
pub unsafe fn set_boolean<M: Model>(c: *mut c_void, vr: *const u32, n: usize, v: *const c_int) -> c_int {
    set_as::<M, c_int>(c, "fmi2SetBoolean", Type::Boolean, vr, n, v, |x| (x != 0) as i32 as f64)
}

/// This model family has no String variables: any value reference is refused by name.
pub unsafe fn no_strings<M: Model>(c: *mut c_void, fname: &str, n: usize) -> c_int {
    guard(inst::<M>(c), fname, |i| {
        if n == 0 {
            Ok(Status::Ok)
        } else {
            Err(i.fail(format!("{fname}: this FMU has no String variables")))
        }
    }) as c_int
}

pub unsafe fn get_fmu_state<M: Model>(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    common::get_fmu_state::<M>(c, state, "fmi2GetFMUstate")
}
pub unsafe fn set_fmu_state<M: Model>(c: *mut c_void, state: *mut c_void) -> c_int {
    common::set_fmu_state::<M>(c, state, "fmi2SetFMUstate")
}
pub unsafe fn free_fmu_state<M: Model>(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    common::free_fmu_state::<M>(c, state, "fmi2FreeFMUstate")
}
pub unsafe fn serialized_fmu_state_size<M: Model>(c: *mut c_void, state: *mut c_void, size: *mut usize) -> c_int {
    common::serialized_fmu_state_size::<M>(c, state, size, "fmi2SerializedFMUstateSize")
}
pub unsafe fn serialize_fmu_state<M: Model>(c: *mut c_void, state: *mut c_void, buf: *mut c_char, size: usize) -> c_int {
    common::serialize_fmu_state::<M>(c, state, buf, size, "fmi2SerializeFMUstate")
}
pub unsafe fn deserialize_fmu_state<M: Model>(c: *mut c_void, buf: *const c_char, size: usize, state: *mut *mut c_void) -> c_int {
    common::deserialize_fmu_state::<M>(c, buf, size, state, "fmi2DeSerializeFMUstate")
}

pub unsafe fn get_directional_derivative<M: Model>(c: *mut c_void, u: *const u32, nu: usize, k: *const u32, nk: usize, dk: *const f64, du: *mut f64) -> c_int {
    guard(inst::<M>(c), "fmi2GetDirectionalDerivative", |i| {
        let null = |i: &Instance<M>| i.fail("fmi2GetDirectionalDerivative: a null array");
        let u = c_slice(u, nu).ok_or_else(|| null(i))?;
        let k = c_slice(k, nk).ok_or_else(|| null(i))?;
        let dk = c_slice(dk, nk).ok_or_else(|| null(i))?;
        let du = c_slice_mut(du, nu).ok_or_else(|| null(i))?;
        st(i.directional("fmi2GetDirectionalDerivative", u, k, dk, du))
    }) as c_int
}

pub unsafe fn enter_event_mode<M: Model>(c: *mut c_void) -> c_int {
    common::plain_me::<M>(c, "fmi2EnterEventMode", Instance::enter_event_mode)
}

pub unsafe fn new_discrete_states<M: Model>(c: *mut c_void, info: *mut EventInfo) -> c_int {
    guard(inst::<M>(c), "fmi2NewDiscreteStates", |i| {
        i.only("fmi2NewDiscreteStates", Interface::ModelExchange)?;
        if info.is_null() {
            return Err(i.fail("fmi2NewDiscreteStates: eventInfo is null"));
        }
        let next = i.update_discrete()?;
        let terminate = matches!((next, i.core.stop_time), (Some(n), Some(s)) if n > s);
        *info = EventInfo {
            new_discrete_states_needed: 0,
            terminate_simulation: 0,
            nominals_of_continuous_states_changed: 0,
            values_of_continuous_states_changed: 0,
            next_event_time_defined: (next.is_some() && !terminate) as c_int,
            next_event_time: next.unwrap_or(0.0),
        };
        Ok(Status::Ok)
    }) as c_int
}

pub unsafe fn enter_continuous_time_mode<M: Model>(c: *mut c_void) -> c_int {
    common::plain_me::<M>(c, "fmi2EnterContinuousTimeMode", Instance::enter_continuous_time_mode)
}

pub unsafe fn completed_integrator_step<M: Model>(c: *mut c_void, _no_prior: c_int, enter: *mut c_int, term: *mut c_int) -> c_int {
    common::completed_integrator_step::<M, _>(c, "fmi2CompletedIntegratorStep", enter, term, 1, 0)
}

pub unsafe fn set_time<M: Model>(c: *mut c_void, t: f64) -> c_int {
    common::set_time::<M>(c, "fmi2SetTime", t)
}

pub unsafe fn set_continuous_states<M: Model>(c: *mut c_void, x: *const f64, nx: usize) -> c_int {
    common::set_continuous_states::<M>(c, "fmi2SetContinuousStates", "x", x, nx)
}

pub unsafe fn get_derivatives<M: Model>(c: *mut c_void, dx: *mut f64, nx: usize) -> c_int {
    common::vector::<M>(c, "fmi2GetDerivatives", dx, nx, Instance::get_derivatives)
}
pub unsafe fn get_continuous_states<M: Model>(c: *mut c_void, x: *mut f64, nx: usize) -> c_int {
    common::vector::<M>(c, "fmi2GetContinuousStates", x, nx, Instance::get_states)
}
pub unsafe fn get_nominals<M: Model>(c: *mut c_void, x: *mut f64, nx: usize) -> c_int {
    common::vector::<M>(c, "fmi2GetNominalsOfContinuousStates", x, nx, Instance::get_nominals)
}

pub unsafe fn get_event_indicators<M: Model>(c: *mut c_void, _z: *mut f64, ni: usize) -> c_int {
    common::get_event_indicators::<M>(c, "fmi2GetEventIndicators", "ni", ni)
}

pub unsafe fn do_step<M: Model>(c: *mut c_void, t: f64, h: f64, _no_prior: c_int) -> c_int {
    guard(inst::<M>(c), "fmi2DoStep", |i| {
        i.only("fmi2DoStep", Interface::CoSimulation)?;
        st(i.do_step(t, h))
    }) as c_int
}

/// Functions of capabilities this FMU does not declare (input/output derivatives,
/// asynchronous steps, status queries): a logged Error, never a crash.
pub unsafe fn unsupported<M: Model>(c: *mut c_void, fname: &str) -> c_int {
    guard(inst::<M>(c), fname, |i| Err(i.fail(format!("{fname} is not supported by this FMU (see its capability flags)")))) as c_int
}

pub unsafe fn get_real_status<M: Model>(c: *mut c_void, kind: c_int, v: *mut f64) -> c_int {
    guard(inst::<M>(c), "fmi2GetRealStatus", |i| {
        i.only("fmi2GetRealStatus", Interface::CoSimulation)?;
        if kind != 2 || v.is_null() {
            return Err(i.fail(format!("fmi2GetRealStatus: only fmi2LastSuccessfulTime (2) is available, with a non-null value (kind = {kind})")));
        }
        *v = i.core.time;
        Ok(Status::Ok)
    }) as c_int
}

pub unsafe fn get_boolean_status<M: Model>(c: *mut c_void, kind: c_int, v: *mut c_int) -> c_int {
    guard(inst::<M>(c), "fmi2GetBooleanStatus", |i| {
        i.only("fmi2GetBooleanStatus", Interface::CoSimulation)?;
        if kind != 3 || v.is_null() {
            return Err(i.fail(format!("fmi2GetBooleanStatus: only fmi2Terminated (3) is available, with a non-null value (kind = {kind})")));
        }
        *v = 0;
        Ok(Status::Ok)
    }) as c_int
}

/// Exports every FMI 2.0 and FMI 3.0 function for model type `$m`.
#[macro_export]
macro_rules! export_fmu {
    ($m:ty) => {
        $crate::export_fmi2!($m);
        $crate::export_fmi3!($m);
    };
}

#[macro_export]
macro_rules! export_fmi2 {
    ($m:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        mod __fmi2_exports {
            use super::*;
            use std::ffi::{c_char, c_int, c_void};
            use $crate::fmi2 as f;
            type M = $m;
            #[no_mangle] pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char { f::get_types_platform() }
            #[no_mangle] pub extern "C" fn fmi2GetVersion() -> *const c_char { f::get_version() }
            #[no_mangle] pub unsafe extern "C" fn fmi2SetDebugLogging(c: *mut c_void, on: c_int, n: usize, cats: *const *const c_char) -> c_int { f::set_debug_logging::<M>(c, on, n, cats) }
            #[no_mangle] pub unsafe extern "C" fn fmi2Instantiate(n: *const c_char, t: c_int, g: *const c_char, r: *const c_char, cb: *const f::CallbackFunctions, vis: c_int, log: c_int) -> *mut c_void { f::instantiate::<M>(n, t, g, r, cb, vis, log) }
            #[no_mangle] pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) { f::free_instance::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi2SetupExperiment(c: *mut c_void, td: c_int, tol: f64, t0: f64, sd: c_int, t1: f64) -> c_int { f::setup_experiment::<M>(c, td, tol, t0, sd, t1) }
            #[no_mangle] pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> c_int { f::enter_initialization_mode::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> c_int { f::exit_initialization_mode::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> c_int { f::terminate::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> c_int { f::reset::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetReal(c: *mut c_void, vr: *const u32, n: usize, v: *mut f64) -> c_int { f::get_real::<M>(c, vr, n, v) }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetInteger(c: *mut c_void, vr: *const u32, n: usize, v: *mut c_int) -> c_int { f::get_integer::<M>(c, vr, n, v) }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetBoolean(c: *mut c_void, vr: *const u32, n: usize, v: *mut c_int) -> c_int { f::get_boolean::<M>(c, vr, n, v) }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetString(c: *mut c_void, _vr: *const u32, n: usize, _v: *mut *const c_char) -> c_int { f::no_strings::<M>(c, "fmi2GetString", n) }
            #[no_mangle] pub unsafe extern "C" fn fmi2SetReal(c: *mut c_void, vr: *const u32, n: usize, v: *const f64) -> c_int { f::set_real::<M>(c, vr, n, v) }
            #[no_mangle] pub unsafe extern "C" fn fmi2SetInteger(c: *mut c_void, vr: *const u32, n: usize, v: *const c_int) -> c_int { f::set_integer::<M>(c, vr, n, v) }
            #[no_mangle] pub unsafe extern "C" fn fmi2SetBoolean(c: *mut c_void, vr: *const u32, n: usize, v: *const c_int) -> c_int { f::set_boolean::<M>(c, vr, n, v) }
            #[no_mangle] pub unsafe extern "C" fn fmi2SetString(c: *mut c_void, _vr: *const u32, n: usize, _v: *const *const c_char) -> c_int { f::no_strings::<M>(c, "fmi2SetString", n) }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, s: *mut *mut c_void) -> c_int { f::get_fmu_state::<M>(c, s) }
            #[no_mangle] pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, s: *mut c_void) -> c_int { f::set_fmu_state::<M>(c, s) }
            #[no_mangle] pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, s: *mut *mut c_void) -> c_int { f::free_fmu_state::<M>(c, s) }
            #[no_mangle] pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: *mut c_void, s: *mut c_void, size: *mut usize) -> c_int { f::serialized_fmu_state_size::<M>(c, s, size) }
            #[no_mangle] pub unsafe extern "C" fn fmi2SerializeFMUstate(c: *mut c_void, s: *mut c_void, b: *mut c_char, size: usize) -> c_int { f::serialize_fmu_state::<M>(c, s, b, size) }
            #[no_mangle] pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: *mut c_void, b: *const c_char, size: usize, s: *mut *mut c_void) -> c_int { f::deserialize_fmu_state::<M>(c, b, size, s) }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetDirectionalDerivative(c: *mut c_void, u: *const u32, nu: usize, k: *const u32, nk: usize, dk: *const f64, du: *mut f64) -> c_int { f::get_directional_derivative::<M>(c, u, nu, k, nk, dk, du) }
            #[no_mangle] pub unsafe extern "C" fn fmi2EnterEventMode(c: *mut c_void) -> c_int { f::enter_event_mode::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi2NewDiscreteStates(c: *mut c_void, e: *mut f::EventInfo) -> c_int { f::new_discrete_states::<M>(c, e) }
            #[no_mangle] pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: *mut c_void) -> c_int { f::enter_continuous_time_mode::<M>(c) }
            #[no_mangle] pub unsafe extern "C" fn fmi2CompletedIntegratorStep(c: *mut c_void, np: c_int, e: *mut c_int, t: *mut c_int) -> c_int { f::completed_integrator_step::<M>(c, np, e, t) }
            #[no_mangle] pub unsafe extern "C" fn fmi2SetTime(c: *mut c_void, t: f64) -> c_int { f::set_time::<M>(c, t) }
            #[no_mangle] pub unsafe extern "C" fn fmi2SetContinuousStates(c: *mut c_void, x: *const f64, n: usize) -> c_int { f::set_continuous_states::<M>(c, x, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetDerivatives(c: *mut c_void, x: *mut f64, n: usize) -> c_int { f::get_derivatives::<M>(c, x, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetEventIndicators(c: *mut c_void, z: *mut f64, n: usize) -> c_int { f::get_event_indicators::<M>(c, z, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetContinuousStates(c: *mut c_void, x: *mut f64, n: usize) -> c_int { f::get_continuous_states::<M>(c, x, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(c: *mut c_void, x: *mut f64, n: usize) -> c_int { f::get_nominals::<M>(c, x, n) }
            #[no_mangle] pub unsafe extern "C" fn fmi2SetRealInputDerivatives(c: *mut c_void, _vr: *const u32, _n: usize, _o: *const c_int, _v: *const f64) -> c_int { f::unsupported::<M>(c, "fmi2SetRealInputDerivatives") }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(c: *mut c_void, _vr: *const u32, _n: usize, _o: *const c_int, _v: *mut f64) -> c_int { f::unsupported::<M>(c, "fmi2GetRealOutputDerivatives") }
            #[no_mangle] pub unsafe extern "C" fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, np: c_int) -> c_int { f::do_step::<M>(c, t, h, np) }
            #[no_mangle] pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> c_int { f::unsupported::<M>(c, "fmi2CancelStep") }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetStatus(c: *mut c_void, _k: c_int, _v: *mut c_int) -> c_int { f::unsupported::<M>(c, "fmi2GetStatus") }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, k: c_int, v: *mut f64) -> c_int { f::get_real_status::<M>(c, k, v) }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetIntegerStatus(c: *mut c_void, _k: c_int, _v: *mut c_int) -> c_int { f::unsupported::<M>(c, "fmi2GetIntegerStatus") }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetBooleanStatus(c: *mut c_void, k: c_int, v: *mut c_int) -> c_int { f::get_boolean_status::<M>(c, k, v) }
            #[no_mangle] pub unsafe extern "C" fn fmi2GetStringStatus(c: *mut c_void, _k: c_int, _v: *mut *const c_char) -> c_int { f::unsupported::<M>(c, "fmi2GetStringStatus") }
        }
    };
}

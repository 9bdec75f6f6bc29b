//! FMI 1.0 instance (Co-Simulation or Model Exchange, which 1.0 makes separate FMUs) behind
//! the same [`Slave`] as FMI 2.0 and 3.0.
//!
//! The `fmi` crate has no FMI 1.0 bindings, so the few types and functions used are declared
//! here as the standard's headers define them (`fmiPlatformTypes.h` / `fmiModelTypes.h`,
//! `fmiFunctions.h` for Co-Simulation, `fmiModelFunctions.h` for Model Exchange), each function
//! looked up under the model identifier's prefix (`BouncingBall_fmiDoStep`).
//!
//! The 1.0 life cycle mapped onto the 2.0 one the master drives: setup and initialisation are
//! one call (fmiInitializeSlave, or fmiSetTime + fmiInitialize), made when the master enters
//! initialisation mode, so the values it reads and sets before leaving it are those of an
//! initialised instance, as FMI 1.0 wants; event mode and continuous-time mode do not exist
//! (no-ops); the initial event iteration is fmiInitialize's own, handed out by the first
//! update of discrete states; fmiEventUpdate iterates to convergence itself (its
//! `intermediateResults` false). There is no reset of a Model Exchange instance and no FMU
//! state: each run after the first gets a fresh instance ([`Slave::can_reset`]).

use super::log::{Named, Sink, FMI1_LOGGER};
use super::value::Value;
use super::{c_string, EventUpdate, FmiResult, Fmu, Kind, LoadError, Slave, StepResult, VarType};
use std::ffi::{c_char, c_int, c_uint, c_void};

pub type Component = *mut c_void;
pub type FmiString = *const c_char;
pub type FmiStatus = c_int;
type Vr = c_uint;
type Boolean = c_char;
const OK: FmiStatus = 0;
const WARNING: FmiStatus = 1;

/// `fmiCallbackLogger`: `(component, instanceName, status, category, message, ...)`.
pub type Logger = unsafe extern "C" fn(Component, FmiString, FmiStatus, FmiString, FmiString, ...);
type Allocate = unsafe extern "C" fn(usize, usize) -> *mut c_void;
type Free = unsafe extern "C" fn(*mut c_void);

/// Model Exchange's `fmiCallbackFunctions` (passed by value).
#[repr(C)]
struct MeCallbacks {
    logger: Logger,
    allocate_memory: Allocate,
    free_memory: Free,
}

/// Co-Simulation's `fmiCallbackFunctions` (passed by value): Model Exchange's and
/// `stepFinished`, which the master leaves null (it does not run steps asynchronously).
#[repr(C)]
struct CsCallbacks {
    logger: Logger,
    allocate_memory: Allocate,
    free_memory: Free,
    step_finished: Option<unsafe extern "C" fn(Component, FmiStatus)>,
}

/// `fmiEventInfo` of Model Exchange.
#[repr(C)]
#[derive(Default, Clone, Copy)]
struct EventInfo {
    iteration_converged: Boolean,
    state_value_references_changed: Boolean,
    state_values_changed: Boolean,
    terminate_simulation: Boolean,
    upcoming_time_event: Boolean,
    next_event_time: f64,
}

impl EventInfo {
    fn update(&self, iterated: bool) -> EventUpdate {
        EventUpdate {
            // fmiInitialize iterates to the end whatever its flag says (the Reference FMUs set
            // it from newDiscreteStatesNeeded, inverted); fmiEventUpdate says if it did
            needs_update: !iterated && self.iteration_converged == 0,
            terminate: self.terminate_simulation != 0,
            nominals_changed: self.state_value_references_changed != 0,
            values_changed: self.state_values_changed != 0,
            next_event: (self.upcoming_time_event != 0).then_some(self.next_event_time),
        }
    }
}

/// The functions of both interfaces, each resolved under the model identifier's prefix
/// (None when the binary does not export it).
macro_rules! table {
    ($($f:ident: $ty:ty,)*) => {
        #[allow(non_snake_case)]
        struct Lib {
            $($f: Option<$ty>,)*
            /// dropped last of the table: the pointers above point into it
            _lib: libloading::Library,
        }

        // the standard's function names, also as the variables that hold them
        #[allow(non_snake_case)]
        impl Lib {
            fn resolve(lib: libloading::Library, id: &str) -> Lib {
                $(
                    // SAFETY: the symbol is typed as the FMI 1.0 header declares the function
                    let $f = unsafe { lib.get::<$ty>(format!("{id}_{}", stringify!($f)).as_bytes()) }.ok().map(|s| *s);
                )*
                Lib { $($f,)* _lib: lib }
            }

            /// (prefixed name, exported) of the functions named.
            fn exports(&self, id: &str, names: &[&str]) -> Vec<(String, bool)> {
                let all: &[(&str, bool)] = &[$((stringify!($f), self.$f.is_some()),)*];
                names.iter().map(|n| (format!("{id}_{n}"), all.iter().any(|(f, ok)| f == n && *ok))).collect()
            }
        }
    };
}

table! {
    fmiGetReal: unsafe extern "C" fn(Component, *const Vr, usize, *mut f64) -> FmiStatus,
    fmiSetReal: unsafe extern "C" fn(Component, *const Vr, usize, *const f64) -> FmiStatus,
    fmiGetInteger: unsafe extern "C" fn(Component, *const Vr, usize, *mut c_int) -> FmiStatus,
    fmiSetInteger: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int) -> FmiStatus,
    fmiGetBoolean: unsafe extern "C" fn(Component, *const Vr, usize, *mut Boolean) -> FmiStatus,
    fmiSetBoolean: unsafe extern "C" fn(Component, *const Vr, usize, *const Boolean) -> FmiStatus,
    fmiGetString: unsafe extern "C" fn(Component, *const Vr, usize, *mut FmiString) -> FmiStatus,
    fmiSetString: unsafe extern "C" fn(Component, *const Vr, usize, *const FmiString) -> FmiStatus,
    // Co-Simulation
    fmiInstantiateSlave: unsafe extern "C" fn(FmiString, FmiString, FmiString, FmiString, f64, Boolean, Boolean, CsCallbacks, Boolean) -> Component,
    fmiInitializeSlave: unsafe extern "C" fn(Component, f64, Boolean, f64) -> FmiStatus,
    fmiTerminateSlave: unsafe extern "C" fn(Component) -> FmiStatus,
    fmiFreeSlaveInstance: unsafe extern "C" fn(Component),
    fmiDoStep: unsafe extern "C" fn(Component, f64, f64, Boolean) -> FmiStatus,
    // Model Exchange
    fmiInstantiateModel: unsafe extern "C" fn(FmiString, FmiString, MeCallbacks, Boolean) -> Component,
    fmiFreeModelInstance: unsafe extern "C" fn(Component),
    fmiInitialize: unsafe extern "C" fn(Component, Boolean, f64, *mut EventInfo) -> FmiStatus,
    fmiTerminate: unsafe extern "C" fn(Component) -> FmiStatus,
    fmiSetTime: unsafe extern "C" fn(Component, f64) -> FmiStatus,
    fmiSetContinuousStates: unsafe extern "C" fn(Component, *const f64, usize) -> FmiStatus,
    fmiGetContinuousStates: unsafe extern "C" fn(Component, *mut f64, usize) -> FmiStatus,
    fmiGetNominalContinuousStates: unsafe extern "C" fn(Component, *mut f64, usize) -> FmiStatus,
    fmiGetDerivatives: unsafe extern "C" fn(Component, *mut f64, usize) -> FmiStatus,
    fmiGetEventIndicators: unsafe extern "C" fn(Component, *mut f64, usize) -> FmiStatus,
    fmiEventUpdate: unsafe extern "C" fn(Component, Boolean, *mut EventInfo) -> FmiStatus,
    fmiCompletedIntegratorStep: unsafe extern "C" fn(Component, *mut Boolean) -> FmiStatus,
}

const COMMON: &[&str] = &["fmiGetReal", "fmiSetReal"];
const CS: &[&str] = &["fmiInstantiateSlave", "fmiInitializeSlave", "fmiTerminateSlave", "fmiFreeSlaveInstance", "fmiDoStep"];
const ME: &[&str] = &[
    "fmiInstantiateModel",
    "fmiFreeModelInstance",
    "fmiInitialize",
    "fmiTerminate",
    "fmiSetTime",
    "fmiSetContinuousStates",
    "fmiGetContinuousStates",
    "fmiGetNominalContinuousStates",
    "fmiGetDerivatives",
    "fmiGetEventIndicators",
    "fmiEventUpdate",
    "fmiCompletedIntegratorStep",
];

pub struct Inst {
    lib: Lib,
    c: Component,
    name: String,
    kind: Kind,
    /// before the sink: the logger finds the sink through it while the instance lives
    _named: Named,
    sink: Box<Sink>,
    n_states: usize,
    n_event_indicators: usize,
    /// what fmiInitialize reported, for the first update of discrete states
    initial_event: Option<EventInfo>,
}

// SAFETY: an instance is used by one thread at a time (the master moves, never shares, it);
// FMI 1.0 lets an instance be called from any thread, one call at a time.
unsafe impl Send for Inst {}

impl Inst {
    pub fn new(fmu: &Fmu, id: &str, base: &str, kind: Kind, logging: bool) -> Result<Inst, LoadError> {
        let path = &fmu.path;
        // SAFETY: loading a library runs its initialisers; the binary is the FMU's own, from
        // the folder it was extracted to, and load_binary checked its header first.
        let lib = super::load_binary(fmu, id, |p| unsafe { libloading::Library::new(p) })?;
        let lib = Lib::resolve(lib, id);
        let own = if kind == Kind::CoSimulation { CS } else { ME };
        let functions: Vec<String> = lib.exports(id, &[COMMON, own].concat()).into_iter().filter(|(_, ok)| !ok).map(|(n, _)| n).collect();
        if !functions.is_empty() {
            return Err(LoadError::MissingFunctions { path: path.clone(), binary: fmu.binary_rel(id), kind, functions });
        }
        let name = super::unique_name(base);
        let sink = Box::new(Sink::named(&name));
        let named = Named::register(&name, &sink);
        let cname = c_string(&name, path, "the instance name")?;
        let guid = c_string(&fmu.md.token, path, "the GUID")?;
        // FMI 1.0 Co-Simulation: the URI of the unzipped FMU's folder, not of its resources
        let uri = super::file_uri(fmu.dir());
        let location = c_string(uri.trim_end_matches('/'), path, "the FMU location")?;
        let mime = c_string("application/x-fmu-sharedlibrary", path, "the MIME type")?;
        let (alloc, free) = (super::alloc as Allocate, super::free as Free);
        let on = Boolean::from(logging);
        // SAFETY: every pointer is valid for the call; the callbacks are copied by the FMU;
        // the function exists (checked above for this interface).
        let c = super::one_at_a_time(|| unsafe {
            match kind {
                Kind::CoSimulation => {
                    let cb = CsCallbacks { logger: FMI1_LOGGER, allocate_memory: alloc, free_memory: free, step_finished: None };
                    let f = lib.fmiInstantiateSlave.expect("checked above");
                    f(cname.as_ptr(), guid.as_ptr(), location.as_ptr(), mime.as_ptr(), 0.0, 0, 0, cb, on)
                }
                Kind::ModelExchange => {
                    let cb = MeCallbacks { logger: FMI1_LOGGER, allocate_memory: alloc, free_memory: free };
                    lib.fmiInstantiateModel.expect("checked above")(cname.as_ptr(), guid.as_ptr(), cb, on)
                }
            }
        });
        if c.is_null() {
            let call = if kind == Kind::CoSimulation { "fmiInstantiateSlave" } else { "fmiInstantiateModel" };
            return Err(LoadError::Instantiate { path: path.clone(), call, messages: sink.all() });
        }
        let (n_states, n_event_indicators) = (fmu.md.n_states, fmu.md.n_event_indicators);
        Ok(Inst { lib, c, name, kind, _named: named, sink, n_states, n_event_indicators, initial_event: None })
    }

    fn check(&self, call: &'static str, s: FmiStatus) -> FmiResult<()> {
        super::checked(s == OK || s == WARNING, &self.name, &self.sink, call, s)
    }

    /// A function of the table: those of this interface were checked at load, the others are
    /// refused here.
    fn f<F: Copy>(&self, f: Option<F>, call: &'static str) -> FmiResult<F> {
        f.ok_or_else(|| super::not_exported(&self.name, call))
    }

    fn none(&self, call: &'static str, what: &str) -> super::FmiError {
        super::arguments(&self.name, call, format!("FMI 1.0 has no {what}"))
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        let free = if self.kind == Kind::CoSimulation { self.lib.fmiFreeSlaveInstance } else { self.lib.fmiFreeModelInstance };
        if let Some(free) = free {
            // SAFETY: the instance is this library's, freed once, here
            unsafe { free(self.c) };
        }
    }
}

/// Calls that take the instance and plain arguments and return only a status.
macro_rules! plain {
    ($(fn $name:ident($($arg:ident: $ty:ty),*) => $c:ident($($e:expr),*);)*) => {
        $(fn $name(&mut self $(, $arg: $ty)*) -> FmiResult<()> {
            let f = self.f(self.lib.$c, stringify!($c))?;
            // SAFETY: the instance is live; each pointer argument comes with its slice's own
            // length, which is what the C function reads or writes.
            let s = unsafe { f(self.c $(, $e)*) };
            self.check(stringify!($c), s)
        })*
    };
}

impl super::ScalarStrings for Inst {
    const STANDARD: &'static str = "FMI 1.0";
    const CALLS: [&'static str; 5] = ["fmiGet*", "fmiSet*", "fmiSetReal", "fmiSetInteger", "fmiSetString"];
    fn get_strings(&mut self, vrs: &[u32]) -> FmiResult<Vec<String>> {
        let f = self.f(self.lib.fmiGetString, "fmiGetString")?;
        let mut ptrs: Vec<FmiString> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: ptrs has room for one pointer per value reference
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr()) };
        self.check("fmiGetString", s)?;
        // SAFETY: each pointer is null or a NUL-terminated string the FMU just returned
        Ok(ptrs.into_iter().map(|p| unsafe { super::c_text(p) }).collect())
    }
    fn set_strings(&mut self, vrs: &[u32], values: &[std::ffi::CString]) -> FmiResult<()> {
        super::same_len(&self.name, "fmiSetString", vrs.len(), values.len())?;
        let f = self.f(self.lib.fmiSetString, "fmiSetString")?;
        let ptrs: Vec<FmiString> = values.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: ptrs point to NUL-terminated strings alive for the call, one per reference
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) };
        self.check("fmiSetString", s)
    }
}

impl Slave for Inst {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> Kind {
        self.kind
    }
    fn can_reset(&self) -> bool {
        false
    }
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult<()> {
        super::same_len(&self.name, "fmiGetReal", vrs.len(), out.len())?;
        let f = self.f(self.lib.fmiGetReal, "fmiGetReal")?;
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmiGetReal", s)
    }
    fn set_real(&mut self, vrs: &[u32], v: &[f64]) -> FmiResult<()> {
        super::same_len(&self.name, "fmiSetReal", vrs.len(), v.len())?;
        let f = self.f(self.lib.fmiSetReal, "fmiSetReal")?;
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) };
        self.check("fmiSetReal", s)
    }
    fn get_int(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult<()> {
        super::same_len(&self.name, "fmiGetInteger", vrs.len(), out.len())?;
        let f = self.f(self.lib.fmiGetInteger, "fmiGetInteger")?;
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmiGetInteger", s)
    }
    fn set_int(&mut self, vrs: &[u32], v: &[i32]) -> FmiResult<()> {
        super::same_len(&self.name, "fmiSetInteger", vrs.len(), v.len())?;
        let f = self.f(self.lib.fmiSetInteger, "fmiSetInteger")?;
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) };
        self.check("fmiSetInteger", s)
    }
    fn get_bool(&mut self, vrs: &[u32], out: &mut [bool]) -> FmiResult<()> {
        super::same_len(&self.name, "fmiGetBoolean", vrs.len(), out.len())?;
        let f = self.f(self.lib.fmiGetBoolean, "fmiGetBoolean")?;
        let mut tmp: Vec<Boolean> = vec![0; vrs.len()];
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), tmp.as_mut_ptr()) };
        self.check("fmiGetBoolean", s)?;
        for (o, t) in out.iter_mut().zip(tmp) {
            *o = t != 0;
        }
        Ok(())
    }
    fn set_bool(&mut self, vrs: &[u32], v: &[bool]) -> FmiResult<()> {
        super::same_len(&self.name, "fmiSetBoolean", vrs.len(), v.len())?;
        let f = self.f(self.lib.fmiSetBoolean, "fmiSetBoolean")?;
        let tmp: Vec<Boolean> = v.iter().map(|&x| Boolean::from(x)).collect();
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), tmp.as_ptr()) };
        self.check("fmiSetBoolean", s)
    }
    fn enter_init(&mut self, start: f64, stop: Option<f64>, tolerance: Option<f64>) -> FmiResult<()> {
        if self.kind == Kind::CoSimulation {
            let f = self.f(self.lib.fmiInitializeSlave, "fmiInitializeSlave")?;
            // SAFETY: plain values
            let s = unsafe { f(self.c, start, Boolean::from(stop.is_some()), stop.unwrap_or(0.0)) };
            return self.check("fmiInitializeSlave", s);
        }
        self.set_time(start)?;
        let f = self.f(self.lib.fmiInitialize, "fmiInitialize")?;
        let mut e = EventInfo::default();
        // SAFETY: plain values and a place for the event info
        let s = unsafe { f(self.c, Boolean::from(tolerance.is_some()), tolerance.unwrap_or(0.0), &mut e) };
        self.check("fmiInitialize", s)?;
        self.initial_event = Some(e);
        Ok(())
    }
    fn exit_init(&mut self) -> FmiResult<()> {
        Ok(())
    }
    fn terminate(&mut self) -> FmiResult<()> {
        let (f, call) = match self.kind {
            Kind::CoSimulation => (self.lib.fmiTerminateSlave, "fmiTerminateSlave"),
            Kind::ModelExchange => (self.lib.fmiTerminate, "fmiTerminate"),
        };
        let f = self.f(f, call)?;
        // SAFETY: no arguments but the instance
        let s = unsafe { f(self.c) };
        self.check(call, s)
    }
    fn reset(&mut self) -> FmiResult<()> {
        Err(self.none("fmiResetSlave", "reset the master uses (each run gets a fresh instance)"))
    }
    fn do_step(&mut self, t: f64, h: f64) -> FmiResult<StepResult> {
        let f = self.f(self.lib.fmiDoStep, "fmiDoStep")?;
        // SAFETY: plain values
        let s = unsafe { f(self.c, t, h, 1) };
        self.check("fmiDoStep", s)?;
        Ok(StepResult { last_time: t + h, ..Default::default() })
    }
    fn get_state(&mut self) -> FmiResult<usize> {
        Err(self.none("fmiGetFMUstate", "FMU state"))
    }
    fn set_state(&mut self, _id: usize) -> FmiResult<()> {
        Err(self.none("fmiSetFMUstate", "FMU state"))
    }
    fn serialize_state(&mut self, _id: usize) -> FmiResult<Vec<u8>> {
        Err(self.none("fmiSerializeFMUstate", "FMU state"))
    }
    fn deserialize_state(&mut self, _bytes: &[u8]) -> FmiResult<usize> {
        Err(self.none("fmiDeSerializeFMUstate", "FMU state"))
    }
    plain! {
        fn set_time(t: f64) => fmiSetTime(t);
        fn set_states(x: &[f64]) => fmiSetContinuousStates(x.as_ptr(), x.len());
        fn get_states(x: &mut [f64]) => fmiGetContinuousStates(x.as_mut_ptr(), x.len());
        fn get_derivatives(dx: &mut [f64]) => fmiGetDerivatives(dx.as_mut_ptr(), dx.len());
        fn get_nominals(x: &mut [f64]) => fmiGetNominalContinuousStates(x.as_mut_ptr(), x.len());
        fn get_event_indicators(z: &mut [f64]) => fmiGetEventIndicators(z.as_mut_ptr(), z.len());
    }
    fn enter_event_mode(&mut self) -> FmiResult<()> {
        Ok(())
    }
    fn update_discrete_states(&mut self) -> FmiResult<EventUpdate> {
        if let Some(e) = self.initial_event.take() {
            return Ok(e.update(true));
        }
        let f = self.f(self.lib.fmiEventUpdate, "fmiEventUpdate")?;
        let mut e = EventInfo::default();
        // SAFETY: a place for the event info; intermediateResults false
        let s = unsafe { f(self.c, 0, &mut e) };
        self.check("fmiEventUpdate", s)?;
        Ok(e.update(false))
    }
    fn enter_continuous_time_mode(&mut self) -> FmiResult<()> {
        Ok(())
    }
    fn completed_integrator_step(&mut self) -> FmiResult<(bool, bool)> {
        let f = self.f(self.lib.fmiCompletedIntegratorStep, "fmiCompletedIntegratorStep")?;
        let mut call: Boolean = 0;
        // SAFETY: a place for the FMU's answer
        let s = unsafe { f(self.c, &mut call) };
        self.check("fmiCompletedIntegratorStep", s)?;
        Ok((call != 0, false))
    }
    fn directional_derivative(&mut self, _u: &[u32], _k: &[u32], _seed: &[f64], _out: &mut [f64]) -> FmiResult<()> {
        Err(self.none("fmiGetDirectionalDerivative", "directional derivatives"))
    }
    fn get_typed(&mut self, ty: VarType, vrs: &[u32], n: usize) -> FmiResult<Vec<Value>> {
        super::scalar_get_typed(self, ty, vrs, n)
    }
    fn set_typed(&mut self, ty: VarType, vrs: &[u32], values: &[Value]) -> FmiResult<()> {
        super::scalar_set_typed(self, ty, vrs, values)
    }
    fn enter_configuration_mode(&mut self) -> FmiResult<()> {
        Err(self.none("fmi3EnterConfigurationMode", "structural parameters"))
    }
    fn exit_configuration_mode(&mut self) -> FmiResult<()> {
        Err(self.none("fmi3ExitConfigurationMode", "structural parameters"))
    }
    fn number_of_states(&mut self) -> FmiResult<usize> {
        Ok(self.n_states)
    }
    fn number_of_event_indicators(&mut self) -> FmiResult<usize> {
        Ok(self.n_event_indicators)
    }
    fn messages(&self) -> Vec<String> {
        self.sink.all()
    }
}

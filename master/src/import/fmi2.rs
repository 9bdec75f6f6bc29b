//! FMI 2.0 instance on the `fmi` crate's raw bindings.

use super::log::{Sink, FMI2_LOGGER};
use super::value::Value;
use super::{c_string, EventUpdate, FmiResult, Fmu, Kind, LoadError, Slave, StepResult, VarType};
use fmi::fmi2::binding as b;

pub struct Inst {
    lib: b::Fmi2Binding,
    hot: Hot,
    c: b::fmi2Component,
    /// read by the FMU for the instance's whole life (the standard lets it keep the pointer)
    _callbacks: Box<b::fmi2CallbackFunctions>,
    name: String,
    kind: Kind,
    sink: Box<Sink>,
    states: Vec<b::fmi2FMUstate>,
    /// the model description's counts (FMI 2.0 has no call for them)
    n_states: usize,
    n_event_indicators: usize,
}

// SAFETY: an instance is used by one thread at a time (the master moves, never shares, it);
// FMI 2.0 allows a component to be called from any thread, one call at a time.
unsafe impl Send for Inst {}

type GetReal = unsafe extern "C" fn(b::fmi2Component, *const b::fmi2ValueReference, usize, *mut b::fmi2Real) -> b::fmi2Status;
type SetReal = unsafe extern "C" fn(b::fmi2Component, *const b::fmi2ValueReference, usize, *const b::fmi2Real) -> b::fmi2Status;
type DoStep = unsafe extern "C" fn(b::fmi2Component, b::fmi2Real, b::fmi2Real, b::fmi2Boolean) -> b::fmi2Status;

/// The calls of every communication step, read once at load.
type Hot = super::Hot<GetReal, SetReal, DoStep>;

impl Inst {
    pub fn new(fmu: &Fmu, id: &str, base: &str, kind: Kind, logging: bool) -> Result<Inst, LoadError> {
        let path = &fmu.path;
        // SAFETY: loading a library runs its initialisers; the binary is the FMU's own, from
        // the folder it was extracted to, and load_binary checked its header first.
        let lib = super::load_binary(fmu, id, |p| unsafe { b::Fmi2Binding::new(p) })?;
        let common = super::exports!(lib; fmi2Instantiate, fmi2FreeInstance, fmi2SetupExperiment, fmi2EnterInitializationMode,
            fmi2ExitInitializationMode, fmi2Terminate, fmi2Reset, fmi2GetReal, fmi2SetReal);
        let own: &[(&str, bool)] = match kind {
            Kind::CoSimulation => &super::exports!(lib; fmi2DoStep),
            Kind::ModelExchange => &super::exports!(lib; fmi2EnterEventMode, fmi2EnterContinuousTimeMode, fmi2NewDiscreteStates,
                fmi2CompletedIntegratorStep, fmi2SetTime, fmi2SetContinuousStates, fmi2GetContinuousStates, fmi2GetDerivatives,
                fmi2GetNominalsOfContinuousStates, fmi2GetEventIndicators),
        };
        let functions = super::missing(&[&common[..], own].concat());
        let hot = match Hot::of(&lib.fmi2GetReal, &lib.fmi2SetReal, &lib.fmi2DoStep) {
            Some(hot) if functions.is_empty() => hot,
            _ => return Err(LoadError::MissingFunctions { path: path.clone(), binary: fmu.binary_rel(id), kind, functions }),
        };
        let name = super::unique_name(base);
        let sink = Box::new(Sink::named(&name));
        let callbacks = Box::new(b::fmi2CallbackFunctions {
            logger: FMI2_LOGGER,
            allocateMemory: Some(super::alloc),
            freeMemory: Some(super::free),
            stepFinished: None,
            componentEnvironment: sink.env(),
        });
        let cname = c_string(&name, path, "the instance name")?;
        let guid = c_string(&fmu.md.token, path, "the GUID")?;
        let res = c_string(&super::file_uri(&fmu.resources()), path, "the resource location")?;
        let ty = match kind {
            Kind::CoSimulation => b::fmi2Type_fmi2CoSimulation,
            Kind::ModelExchange => b::fmi2Type_fmi2ModelExchange,
        };
        // SAFETY: every pointer is valid for the call; callbacks and sink outlive the instance.
        let c = super::one_at_a_time(|| unsafe {
            lib.fmi2Instantiate(cname.as_ptr(), ty, guid.as_ptr(), res.as_ptr(), &*callbacks, 0, logging as b::fmi2Boolean)
        });
        if c.is_null() {
            return Err(LoadError::Instantiate { path: path.clone(), call: "fmi2Instantiate", messages: sink.all() });
        }
        let (n_states, n_event_indicators) = (fmu.md.n_states, fmu.md.n_event_indicators);
        Ok(Inst { lib, hot, c, _callbacks: callbacks, name, kind, sink, states: vec![], n_states, n_event_indicators })
    }

    #[inline(always)]
    fn check(&self, call: &'static str, s: b::fmi2Status) -> FmiResult<()> {
        super::checked(s == b::fmi2Status_fmi2OK || s == b::fmi2Status_fmi2Warning, &self.name, &self.sink, call, s as i32)
    }

    #[inline(always)]
    fn same_len(&self, call: &'static str, vrs: usize, values: usize) -> FmiResult<()> {
        super::same_len(&self.name, call, vrs, values)
    }

    fn state(&self, call: &'static str, id: usize) -> FmiResult<b::fmi2FMUstate> {
        self.states.get(id).copied().ok_or_else(|| super::arguments(&self.name, call, format!("no FMU state {id}")))
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: the states and the instance are this library's, freed once, here.
        unsafe {
            if self.lib.fmi2FreeFMUstate.is_ok() {
                for s in &mut self.states {
                    self.lib.fmi2FreeFMUstate(self.c, s);
                }
            }
            // checked at load: the instance exists only when this is exported
            self.lib.fmi2FreeInstance(self.c);
        }
    }
}

impl Inst {
    /// After a discarded step: FMI 2.0 §4.2.3, a slave that wants to end the simulation
    /// discards the step and says so through fmi2Terminated.
    #[cold]
    #[inline(never)]
    fn terminated(&mut self, t: f64) -> Option<StepResult> {
        if self.lib.fmi2GetBooleanStatus.is_err() {
            return None;
        }
        let (mut term, mut last) = (0, t);
        // SAFETY: plain values and a place for one Boolean
        let q = unsafe { self.lib.fmi2GetBooleanStatus(self.c, b::fmi2StatusKind_fmi2Terminated, &mut term) };
        if q != b::fmi2Status_fmi2OK || term == 0 {
            return None;
        }
        if self.lib.fmi2GetRealStatus.is_ok() {
            // SAFETY: plain values and a place for one Real
            unsafe { self.lib.fmi2GetRealStatus(self.c, b::fmi2StatusKind_fmi2LastSuccessfulTime, &mut last) };
        }
        Some(StepResult { terminate: true, last_time: last, ..Default::default() })
    }
}

impl super::ScalarStrings for Inst {
    const STANDARD: &'static str = "FMI 2.0";
    const CALLS: [&'static str; 5] = ["fmi2Get*", "fmi2Set*", "fmi2SetReal", "fmi2SetInteger", "fmi2SetString"];
    fn get_strings(&mut self, vrs: &[u32]) -> FmiResult<Vec<String>> {
        let mut ptrs: Vec<b::fmi2String> = vec![std::ptr::null(); vrs.len()];
        super::exported(&self.lib.fmi2GetString, &self.name, stringify!(fmi2GetString))?;
        // SAFETY: ptrs has room for one pointer per value reference; the FMU keeps the
        // strings valid until its next call
        let s = unsafe { self.lib.fmi2GetString(self.c, vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr()) };
        self.check("fmi2GetString", s)?;
        // SAFETY: each pointer is null or a NUL-terminated string the FMU just returned
        Ok(ptrs.into_iter().map(|p| unsafe { super::c_text(p) }).collect())
    }
    fn set_strings(&mut self, vrs: &[u32], values: &[std::ffi::CString]) -> FmiResult<()> {
        self.same_len("fmi2SetString", vrs.len(), values.len())?;
        let ptrs: Vec<b::fmi2String> = values.iter().map(|c| c.as_ptr()).collect();
        super::exported(&self.lib.fmi2SetString, &self.name, stringify!(fmi2SetString))?;
        // SAFETY: ptrs point to NUL-terminated strings alive for the call, one per reference
        let s = unsafe { self.lib.fmi2SetString(self.c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) };
        self.check("fmi2SetString", s)
    }
}

impl Slave for Inst {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> Kind {
        self.kind
    }
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult<()> {
        self.same_len("fmi2GetReal", vrs.len(), out.len())?;
        // SAFETY: the FMU's own fmi2GetReal on its live instance; both arrays hold vrs.len()
        // elements
        let s = unsafe { (self.hot.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetReal", s)
    }
    fn set_real(&mut self, vrs: &[u32], v: &[f64]) -> FmiResult<()> {
        self.same_len("fmi2SetReal", vrs.len(), v.len())?;
        // SAFETY: the FMU's own fmi2SetReal on its live instance; both arrays hold vrs.len()
        // elements
        let s = unsafe { (self.hot.set_real)(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) };
        self.check("fmi2SetReal", s)
    }
    fn get_int(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult<()> {
        self.same_len("fmi2GetInteger", vrs.len(), out.len())?;
        super::exported(&self.lib.fmi2GetInteger, &self.name, stringify!(fmi2GetInteger))?;
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { self.lib.fmi2GetInteger(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetInteger", s)
    }
    fn set_int(&mut self, vrs: &[u32], v: &[i32]) -> FmiResult<()> {
        self.same_len("fmi2SetInteger", vrs.len(), v.len())?;
        super::exported(&self.lib.fmi2SetInteger, &self.name, stringify!(fmi2SetInteger))?;
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { self.lib.fmi2SetInteger(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) };
        self.check("fmi2SetInteger", s)
    }
    fn get_bool(&mut self, vrs: &[u32], out: &mut [bool]) -> FmiResult<()> {
        self.same_len("fmi2GetBoolean", vrs.len(), out.len())?;
        let mut tmp = vec![0 as b::fmi2Boolean; vrs.len()];
        super::exported(&self.lib.fmi2GetBoolean, &self.name, stringify!(fmi2GetBoolean))?;
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { self.lib.fmi2GetBoolean(self.c, vrs.as_ptr(), vrs.len(), tmp.as_mut_ptr()) };
        self.check("fmi2GetBoolean", s)?;
        for (o, t) in out.iter_mut().zip(tmp) {
            *o = t != 0;
        }
        Ok(())
    }
    fn set_bool(&mut self, vrs: &[u32], v: &[bool]) -> FmiResult<()> {
        self.same_len("fmi2SetBoolean", vrs.len(), v.len())?;
        let tmp: Vec<b::fmi2Boolean> = v.iter().map(|&x| x as b::fmi2Boolean).collect();
        super::exported(&self.lib.fmi2SetBoolean, &self.name, stringify!(fmi2SetBoolean))?;
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { self.lib.fmi2SetBoolean(self.c, vrs.as_ptr(), vrs.len(), tmp.as_ptr()) };
        self.check("fmi2SetBoolean", s)
    }
    fn enter_init(&mut self, start: f64, stop: Option<f64>, tolerance: Option<f64>) -> FmiResult<()> {
        let (td, tol, sd, st) = (tolerance.is_some() as i32, tolerance.unwrap_or(0.0), stop.is_some() as i32, stop.unwrap_or(0.0));
        // SAFETY: plain values
        let s = unsafe { self.lib.fmi2SetupExperiment(self.c, td, tol, start, sd, st) };
        self.check("fmi2SetupExperiment", s)?;
        // SAFETY: no arguments but the instance
        let s = unsafe { self.lib.fmi2EnterInitializationMode(self.c) };
        self.check("fmi2EnterInitializationMode", s)
    }
    fn do_step(&mut self, t: f64, h: f64) -> FmiResult<StepResult> {
        let Some(step) = self.hot.do_step else {
            return Err(super::not_exported(&self.name, "fmi2DoStep"));
        };
        // SAFETY: the FMU's own fmi2DoStep on its live instance, plain values
        let s = unsafe { step(self.c, t, h, 1) };
        if s == b::fmi2Status_fmi2Discard {
            if let Some(r) = self.terminated(t) {
                return Ok(r);
            }
        }
        self.check("fmi2DoStep", s)?;
        Ok(StepResult { last_time: t + h, ..Default::default() })
    }
    fn get_state(&mut self) -> FmiResult<usize> {
        let mut st: b::fmi2FMUstate = std::ptr::null_mut();
        super::exported(&self.lib.fmi2GetFMUstate, &self.name, stringify!(fmi2GetFMUstate))?;
        // SAFETY: st is a valid place for the FMU to write its state pointer
        let s = unsafe { self.lib.fmi2GetFMUstate(self.c, &mut st) };
        self.check("fmi2GetFMUstate", s)?;
        self.states.push(st);
        Ok(self.states.len() - 1)
    }
    fn set_state(&mut self, id: usize) -> FmiResult<()> {
        let st = self.state("fmi2SetFMUstate", id)?;
        super::exported(&self.lib.fmi2SetFMUstate, &self.name, stringify!(fmi2SetFMUstate))?;
        // SAFETY: a state this instance created
        let s = unsafe { self.lib.fmi2SetFMUstate(self.c, st) };
        self.check("fmi2SetFMUstate", s)
    }
    fn serialize_state(&mut self, id: usize) -> FmiResult<Vec<u8>> {
        let st = self.state("fmi2SerializeFMUstate", id)?;
        let mut n = 0usize;
        super::exported(&self.lib.fmi2SerializedFMUstateSize, &self.name, stringify!(fmi2SerializedFMUstateSize))?;
        // SAFETY: a state this instance created; n is a valid place for the size
        let s = unsafe { self.lib.fmi2SerializedFMUstateSize(self.c, st, &mut n) };
        self.check("fmi2SerializedFMUstateSize", s)?;
        let mut buf = vec![0u8; n];
        super::exported(&self.lib.fmi2SerializeFMUstate, &self.name, stringify!(fmi2SerializeFMUstate))?;
        // SAFETY: buf holds the n bytes the FMU asked for
        let s = unsafe { self.lib.fmi2SerializeFMUstate(self.c, st, buf.as_mut_ptr() as *mut _, n) };
        self.check("fmi2SerializeFMUstate", s)?;
        Ok(buf)
    }
    fn deserialize_state(&mut self, bytes: &[u8]) -> FmiResult<usize> {
        let mut st: b::fmi2FMUstate = std::ptr::null_mut();
        super::exported(&self.lib.fmi2DeSerializeFMUstate, &self.name, stringify!(fmi2DeSerializeFMUstate))?;
        // SAFETY: bytes holds bytes.len() bytes; st is a valid place for the new state
        let s = unsafe { self.lib.fmi2DeSerializeFMUstate(self.c, bytes.as_ptr() as *const _, bytes.len(), &mut st) };
        self.check("fmi2DeSerializeFMUstate", s)?;
        self.states.push(st);
        Ok(self.states.len() - 1)
    }
    // the ME functions are checked for ME instances only; a CS instance has no Me to call them
    super::calls! { loaded:
        fn exit_init() => fmi2ExitInitializationMode();
        fn terminate() => fmi2Terminate();
        fn reset() => fmi2Reset();
        fn set_time(t: f64) => fmi2SetTime(t);
        fn set_states(x: &[f64]) => fmi2SetContinuousStates(x.as_ptr(), x.len());
        fn get_states(x: &mut [f64]) => fmi2GetContinuousStates(x.as_mut_ptr(), x.len());
        fn get_derivatives(dx: &mut [f64]) => fmi2GetDerivatives(dx.as_mut_ptr(), dx.len());
        fn get_nominals(x: &mut [f64]) => fmi2GetNominalsOfContinuousStates(x.as_mut_ptr(), x.len());
        fn get_event_indicators(z: &mut [f64]) => fmi2GetEventIndicators(z.as_mut_ptr(), z.len());
        fn enter_event_mode() => fmi2EnterEventMode();
        fn enter_continuous_time_mode() => fmi2EnterContinuousTimeMode();
    }
    fn update_discrete_states(&mut self) -> FmiResult<EventUpdate> {
        let mut e = b::fmi2EventInfo::default();
        // SAFETY: e is a valid place for the event info
        let s = unsafe { self.lib.fmi2NewDiscreteStates(self.c, &mut e) };
        self.check("fmi2NewDiscreteStates", s)?;
        Ok(EventUpdate {
            needs_update: e.newDiscreteStatesNeeded != 0,
            terminate: e.terminateSimulation != 0,
            nominals_changed: e.nominalsOfContinuousStatesChanged != 0,
            values_changed: e.valuesOfContinuousStatesChanged != 0,
            next_event: (e.nextEventTimeDefined != 0).then_some(e.nextEventTime),
        })
    }
    fn completed_integrator_step(&mut self) -> FmiResult<(bool, bool)> {
        let (mut ev, mut term) = (0, 0);
        // SAFETY: both are valid places for the FMU's answers
        let s = unsafe { self.lib.fmi2CompletedIntegratorStep(self.c, 1, &mut ev, &mut term) };
        self.check("fmi2CompletedIntegratorStep", s)?;
        Ok((ev != 0, term != 0))
    }
    fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) -> FmiResult<()> {
        let call = "fmi2GetDirectionalDerivative";
        if seed.len() != knowns.len() || out.len() != unknowns.len() {
            let why = format!(
                "{} seed values for {} knowns and room for {} values for {} unknowns",
                seed.len(),
                knowns.len(),
                out.len(),
                unknowns.len()
            );
            return Err(super::arguments(&self.name, call, why));
        }
        let (u, k) = (unknowns.as_ptr(), knowns.as_ptr());
        super::exported(&self.lib.fmi2GetDirectionalDerivative, &self.name, stringify!(fmi2GetDirectionalDerivative))?;
        // SAFETY: seed has knowns.len() and out unknowns.len() elements, checked above
        let s =
            unsafe { self.lib.fmi2GetDirectionalDerivative(self.c, u, unknowns.len(), k, knowns.len(), seed.as_ptr(), out.as_mut_ptr()) };
        self.check(call, s)
    }
    fn get_typed(&mut self, ty: VarType, vrs: &[u32], n: usize) -> FmiResult<Vec<Value>> {
        super::scalar_get_typed(self, ty, vrs, n)
    }
    fn set_typed(&mut self, ty: VarType, vrs: &[u32], values: &[Value]) -> FmiResult<()> {
        super::scalar_set_typed(self, ty, vrs, values)
    }
    fn enter_configuration_mode(&mut self) -> FmiResult<()> {
        Err(super::arguments(&self.name, "fmi3EnterConfigurationMode", "FMI 2.0 has no structural parameters".into()))
    }
    fn exit_configuration_mode(&mut self) -> FmiResult<()> {
        Err(super::arguments(&self.name, "fmi3ExitConfigurationMode", "FMI 2.0 has no structural parameters".into()))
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

//! FMI 2.0 instance on the `fmi` crate's raw bindings.

use super::log::{Sink, FMI2_LOGGER};
use super::{c_string, EventUpdate, FmiResult, Fmu, Kind, LoadError, Slave, StepResult};
use fmi::fmi2::binding as b;

pub struct Inst {
    lib: b::Fmi2Binding,
    c: b::fmi2Component,
    /// read by the FMU for the instance's whole life (the standard lets it keep the pointer)
    _callbacks: Box<b::fmi2CallbackFunctions>,
    name: String,
    kind: Kind,
    sink: Box<Sink>,
    states: Vec<b::fmi2FMUstate>,
}

// SAFETY: an instance is used by one thread at a time (the master moves, never shares, it);
// FMI 2.0 allows a component to be called from any thread, one call at a time.
unsafe impl Send for Inst {}

impl Inst {
    pub fn new(fmu: &Fmu, id: &str, base: &str, kind: Kind, logging: bool) -> Result<Inst, LoadError> {
        let path = &fmu.path;
        // SAFETY: loading a library runs its initialisers; the binary is the FMU's own, from
        // the folder it was extracted to.
        let lib = unsafe { b::Fmi2Binding::new(fmu.library(id)) }.map_err(|e| LoadError::Library {
            path: path.clone(),
            identifier: id.into(),
            reason: e.to_string(),
        })?;
        let name = super::unique_name(base);
        let sink = Box::<Sink>::default();
        let callbacks = Box::new(b::fmi2CallbackFunctions {
            logger: FMI2_LOGGER,
            allocateMemory: Some(alloc),
            freeMemory: Some(free),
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
        let c = unsafe { lib.fmi2Instantiate(cname.as_ptr(), ty, guid.as_ptr(), res.as_ptr(), &*callbacks, 0, logging as b::fmi2Boolean) };
        if c.is_null() {
            return Err(LoadError::Instantiate { path: path.clone(), call: "fmi2Instantiate", messages: sink.all() });
        }
        Ok(Inst { lib, c, _callbacks: callbacks, name, kind, sink, states: vec![] })
    }

    #[inline(always)]
    fn check(&self, call: &'static str, s: b::fmi2Status) -> FmiResult<()> {
        super::checked(s == b::fmi2Status_fmi2OK || s == b::fmi2Status_fmi2Warning, &self.name, &self.sink, call, s as i32)
    }

    /// The FMI 2.0 C API takes one count for the value references and the values.
    fn same_len(&self, call: &'static str, vrs: usize, values: usize) -> FmiResult<()> {
        if vrs == values {
            return Ok(());
        }
        Err(super::arguments(&self.name, call, format!("{vrs} value references but room for {values} values")))
    }

    fn state(&self, call: &'static str, id: usize) -> FmiResult<b::fmi2FMUstate> {
        self.states.get(id).copied().ok_or_else(|| super::arguments(&self.name, call, format!("no FMU state {id}")))
    }
}

unsafe extern "C" fn alloc(n: usize, size: usize) -> *mut std::ffi::c_void {
    // SAFETY: calloc with any sizes is defined (null on failure)
    unsafe { libc::calloc(n, size) }
}

unsafe extern "C" fn free(p: *mut std::ffi::c_void) {
    // SAFETY: the FMU frees only what `alloc` gave it (or null)
    unsafe { libc::free(p) }
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: the states and the instance are this library's, freed once, here.
        unsafe {
            for s in &mut self.states {
                self.lib.fmi2FreeFMUstate(self.c, s);
            }
            self.lib.fmi2FreeInstance(self.c);
        }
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
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { self.lib.fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetReal", s)
    }
    fn set_real(&mut self, vrs: &[u32], v: &[f64]) -> FmiResult<()> {
        self.same_len("fmi2SetReal", vrs.len(), v.len())?;
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { self.lib.fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) };
        self.check("fmi2SetReal", s)
    }
    fn get_int(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult<()> {
        self.same_len("fmi2GetInteger", vrs.len(), out.len())?;
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { self.lib.fmi2GetInteger(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetInteger", s)
    }
    fn set_int(&mut self, vrs: &[u32], v: &[i32]) -> FmiResult<()> {
        self.same_len("fmi2SetInteger", vrs.len(), v.len())?;
        // SAFETY: both arrays hold vrs.len() elements
        let s = unsafe { self.lib.fmi2SetInteger(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) };
        self.check("fmi2SetInteger", s)
    }
    fn get_bool(&mut self, vrs: &[u32], out: &mut [bool]) -> FmiResult<()> {
        self.same_len("fmi2GetBoolean", vrs.len(), out.len())?;
        let mut tmp = vec![0 as b::fmi2Boolean; vrs.len()];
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
        // SAFETY: plain values
        let s = unsafe { self.lib.fmi2DoStep(self.c, t, h, 1) };
        self.check("fmi2DoStep", s)?;
        Ok(StepResult { last_time: t + h, ..Default::default() })
    }
    fn get_state(&mut self) -> FmiResult<usize> {
        let mut st: b::fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: st is a valid place for the FMU to write its state pointer
        let s = unsafe { self.lib.fmi2GetFMUstate(self.c, &mut st) };
        self.check("fmi2GetFMUstate", s)?;
        self.states.push(st);
        Ok(self.states.len() - 1)
    }
    fn set_state(&mut self, id: usize) -> FmiResult<()> {
        let st = self.state("fmi2SetFMUstate", id)?;
        // SAFETY: a state this instance created
        let s = unsafe { self.lib.fmi2SetFMUstate(self.c, st) };
        self.check("fmi2SetFMUstate", s)
    }
    fn serialize_state(&mut self, id: usize) -> FmiResult<Vec<u8>> {
        let st = self.state("fmi2SerializeFMUstate", id)?;
        let mut n = 0usize;
        // SAFETY: a state this instance created; n is a valid place for the size
        let s = unsafe { self.lib.fmi2SerializedFMUstateSize(self.c, st, &mut n) };
        self.check("fmi2SerializedFMUstateSize", s)?;
        let mut buf = vec![0u8; n];
        // SAFETY: buf holds the n bytes the FMU asked for
        let s = unsafe { self.lib.fmi2SerializeFMUstate(self.c, st, buf.as_mut_ptr() as *mut _, n) };
        self.check("fmi2SerializeFMUstate", s)?;
        Ok(buf)
    }
    fn deserialize_state(&mut self, bytes: &[u8]) -> FmiResult<usize> {
        let mut st: b::fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: bytes holds bytes.len() bytes; st is a valid place for the new state
        let s = unsafe { self.lib.fmi2DeSerializeFMUstate(self.c, bytes.as_ptr() as *const _, bytes.len(), &mut st) };
        self.check("fmi2DeSerializeFMUstate", s)?;
        self.states.push(st);
        Ok(self.states.len() - 1)
    }
    super::calls! {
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
        // SAFETY: seed has knowns.len() and out unknowns.len() elements, checked above
        let s =
            unsafe { self.lib.fmi2GetDirectionalDerivative(self.c, u, unknowns.len(), k, knowns.len(), seed.as_ptr(), out.as_mut_ptr()) };
        self.check(call, s)
    }
    fn messages(&self) -> Vec<String> {
        self.sink.all()
    }
}

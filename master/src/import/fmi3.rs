//! FMI 3.0 instance on the `fmi` crate's raw bindings (its own instance type has no FMU-state
//! calls); log messages come to our callback with the sink as instance environment.

use super::log::{Sink, FMI3_LOGGER};
use super::{c_string, EventUpdate, FmiResult, Fmu, Kind, LoadError, Slave, StepResult};
use fmi::fmi3::binding as b;

pub struct Inst {
    lib: b::Fmi3Binding,
    c: b::fmi3Instance,
    name: String,
    kind: Kind,
    sink: Box<Sink>,
    states: Vec<b::fmi3FMUState>,
}

// SAFETY: an instance is used by one thread at a time (the master moves, never shares, it);
// FMI 3.0 allows an instance to be called from any thread, one call at a time.
unsafe impl Send for Inst {}

impl Inst {
    pub fn new(fmu: &Fmu, id: &str, base: &str, kind: Kind, logging: bool) -> Result<Inst, LoadError> {
        let path = &fmu.path;
        // SAFETY: loading a library runs its initialisers; the binary is the FMU's own, from
        // the folder it was extracted to.
        let lib = unsafe { b::Fmi3Binding::new(fmu.library(id)) }.map_err(|e| LoadError::Library {
            path: path.clone(),
            identifier: id.into(),
            reason: e.to_string(),
        })?;
        let name = super::unique_name(base);
        let sink = Box::<Sink>::default();
        let env = sink.env();
        let cname = c_string(&name, path, "the instance name")?;
        let token = c_string(&fmu.md.token, path, "the instantiation token")?;
        let mut res = fmu.resources().display().to_string();
        if !res.ends_with('/') {
            res.push('/');
        }
        let res = c_string(&res, path, "the resource path")?;
        let (n, t, r) = (cname.as_ptr(), token.as_ptr(), res.as_ptr());
        // SAFETY: every pointer is valid for the call; the sink outlives the instance.
        let c = unsafe {
            match kind {
                Kind::CoSimulation => {
                    lib.fmi3InstantiateCoSimulation(n, t, r, false, logging, false, false, std::ptr::null(), 0, env, FMI3_LOGGER, None)
                }
                Kind::ModelExchange => lib.fmi3InstantiateModelExchange(n, t, r, false, logging, env, FMI3_LOGGER),
            }
        };
        if c.is_null() {
            let call = match kind {
                Kind::CoSimulation => "fmi3InstantiateCoSimulation",
                Kind::ModelExchange => "fmi3InstantiateModelExchange",
            };
            return Err(LoadError::Instantiate { path: path.clone(), call, messages: sink.all() });
        }
        Ok(Inst { lib, c, name, kind, sink, states: vec![] })
    }

    #[inline(always)]
    fn check(&self, call: &'static str, s: b::fmi3Status) -> FmiResult<()> {
        super::checked(s == b::fmi3Status_fmi3OK || s == b::fmi3Status_fmi3Warning, &self.name, &self.sink, call, s as i32)
    }

    fn state(&self, call: &'static str, id: usize) -> FmiResult<b::fmi3FMUState> {
        self.states.get(id).copied().ok_or_else(|| super::arguments(&self.name, call, format!("no FMU state {id}")))
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: the states and the instance are this library's, freed once, here.
        unsafe {
            for s in &mut self.states {
                self.lib.fmi3FreeFMUState(self.c, s);
            }
            self.lib.fmi3FreeInstance(self.c);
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
    super::calls! {
        fn get_real(vrs: &[u32], out: &mut [f64]) => fmi3GetFloat64(vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len());
        fn set_real(vrs: &[u32], v: &[f64]) => fmi3SetFloat64(vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len());
        fn get_int(vrs: &[u32], out: &mut [i32]) => fmi3GetInt32(vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len());
        fn set_int(vrs: &[u32], v: &[i32]) => fmi3SetInt32(vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len());
        fn set_bool(vrs: &[u32], v: &[bool]) => fmi3SetBoolean(vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len());
        fn exit_init() => fmi3ExitInitializationMode();
        fn terminate() => fmi3Terminate();
        fn reset() => fmi3Reset();
        fn set_time(t: f64) => fmi3SetTime(t);
        fn set_states(x: &[f64]) => fmi3SetContinuousStates(x.as_ptr(), x.len());
        fn get_states(x: &mut [f64]) => fmi3GetContinuousStates(x.as_mut_ptr(), x.len());
        fn get_derivatives(dx: &mut [f64]) => fmi3GetContinuousStateDerivatives(dx.as_mut_ptr(), dx.len());
        fn get_nominals(x: &mut [f64]) => fmi3GetNominalsOfContinuousStates(x.as_mut_ptr(), x.len());
        fn get_event_indicators(z: &mut [f64]) => fmi3GetEventIndicators(z.as_mut_ptr(), z.len());
        fn enter_event_mode() => fmi3EnterEventMode();
        fn enter_continuous_time_mode() => fmi3EnterContinuousTimeMode();
    }
    fn get_bool(&mut self, vrs: &[u32], out: &mut [bool]) -> FmiResult<()> {
        // read as bytes: an FMU that writes 2 for true must not make a Rust bool invalid
        let mut tmp = vec![0u8; out.len()];
        // SAFETY: tmp holds out.len() one-byte values, the size of fmi3Boolean
        let s = unsafe { self.lib.fmi3GetBoolean(self.c, vrs.as_ptr(), vrs.len(), tmp.as_mut_ptr() as *mut b::fmi3Boolean, tmp.len()) };
        self.check("fmi3GetBoolean", s)?;
        for (o, t) in out.iter_mut().zip(tmp) {
            *o = t != 0;
        }
        Ok(())
    }
    fn enter_init(&mut self, start: f64, stop: Option<f64>, tolerance: Option<f64>) -> FmiResult<()> {
        let (td, tol, sd, st) = (tolerance.is_some(), tolerance.unwrap_or(0.0), stop.is_some(), stop.unwrap_or(0.0));
        // SAFETY: plain values
        let s = unsafe { self.lib.fmi3EnterInitializationMode(self.c, td, tol, start, sd, st) };
        self.check("fmi3EnterInitializationMode", s)
    }
    fn do_step(&mut self, t: f64, h: f64) -> FmiResult<StepResult> {
        let (mut ev, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        let p = |x: &mut u8| x as *mut u8 as *mut b::fmi3Boolean;
        // SAFETY: each output is a valid one-byte place (read back as bytes) or an f64
        let s = unsafe { self.lib.fmi3DoStep(self.c, t, h, true, p(&mut ev), p(&mut term), p(&mut early), &mut last) };
        self.check("fmi3DoStep", s)?;
        Ok(StepResult { event_needed: ev != 0, terminate: term != 0, early_return: early != 0, last_time: last })
    }
    fn get_state(&mut self) -> FmiResult<usize> {
        let mut st: b::fmi3FMUState = std::ptr::null_mut();
        // SAFETY: st is a valid place for the FMU to write its state pointer
        let s = unsafe { self.lib.fmi3GetFMUState(self.c, &mut st) };
        self.check("fmi3GetFMUState", s)?;
        self.states.push(st);
        Ok(self.states.len() - 1)
    }
    fn set_state(&mut self, id: usize) -> FmiResult<()> {
        let st = self.state("fmi3SetFMUState", id)?;
        // SAFETY: a state this instance created
        let s = unsafe { self.lib.fmi3SetFMUState(self.c, st) };
        self.check("fmi3SetFMUState", s)
    }
    fn serialize_state(&mut self, id: usize) -> FmiResult<Vec<u8>> {
        let st = self.state("fmi3SerializeFMUState", id)?;
        let mut n = 0usize;
        // SAFETY: a state this instance created; n is a valid place for the size
        let s = unsafe { self.lib.fmi3SerializedFMUStateSize(self.c, st, &mut n) };
        self.check("fmi3SerializedFMUStateSize", s)?;
        let mut buf = vec![0u8; n];
        // SAFETY: buf holds the n bytes the FMU asked for
        let s = unsafe { self.lib.fmi3SerializeFMUState(self.c, st, buf.as_mut_ptr(), n) };
        self.check("fmi3SerializeFMUState", s)?;
        Ok(buf)
    }
    fn deserialize_state(&mut self, bytes: &[u8]) -> FmiResult<usize> {
        let mut st: b::fmi3FMUState = std::ptr::null_mut();
        // SAFETY: bytes holds bytes.len() bytes; st is a valid place for the new state
        let s = unsafe { self.lib.fmi3DeserializeFMUState(self.c, bytes.as_ptr(), bytes.len(), &mut st) };
        self.check("fmi3DeserializeFMUState", s)?;
        self.states.push(st);
        Ok(self.states.len() - 1)
    }
    fn update_discrete_states(&mut self) -> FmiResult<EventUpdate> {
        let mut f = [0u8; 5];
        let mut t = 0.0;
        let [need, term, nom, val, def] = f.each_mut().map(|x| x as *mut u8 as *mut b::fmi3Boolean);
        // SAFETY: each flag is a valid one-byte place (read back as bytes), t an f64
        let s = unsafe { self.lib.fmi3UpdateDiscreteStates(self.c, need, term, nom, val, def, &mut t) };
        self.check("fmi3UpdateDiscreteStates", s)?;
        Ok(EventUpdate {
            needs_update: f[0] != 0,
            terminate: f[1] != 0,
            nominals_changed: f[2] != 0,
            values_changed: f[3] != 0,
            next_event: (f[4] != 0).then_some(t),
        })
    }
    fn completed_integrator_step(&mut self) -> FmiResult<(bool, bool)> {
        let (mut ev, mut term) = (0u8, 0u8);
        let p = |x: &mut u8| x as *mut u8 as *mut b::fmi3Boolean;
        // SAFETY: both are valid one-byte places, read back as bytes
        let s = unsafe { self.lib.fmi3CompletedIntegratorStep(self.c, true, p(&mut ev), p(&mut term)) };
        self.check("fmi3CompletedIntegratorStep", s)?;
        Ok((ev != 0, term != 0))
    }
    fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) -> FmiResult<()> {
        let (u, k) = ((unknowns.as_ptr(), unknowns.len()), (knowns.as_ptr(), knowns.len()));
        // SAFETY: every array is passed with its own length, which FMI 3.0 takes separately
        let s = unsafe {
            self.lib.fmi3GetDirectionalDerivative(self.c, u.0, u.1, k.0, k.1, seed.as_ptr(), seed.len(), out.as_mut_ptr(), out.len())
        };
        self.check("fmi3GetDirectionalDerivative", s)
    }
    fn messages(&self) -> Vec<String> {
        self.sink.all()
    }
}

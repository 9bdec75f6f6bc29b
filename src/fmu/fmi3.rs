//! FMI 3.0 instance on the `fmi` crate's raw bindings (its own instance type has no FMU-state
//! calls); log messages come to our callback with the sink as instance environment.

use super::logcap::{self, Sink};
use super::{EventUpdate, Fmu, FmiResult, Kind, Slave};
use fmi::fmi3::binding as b;
use std::ffi::{c_void, CStr, CString};

pub struct Inst {
    lib: b::Fmi3Binding,
    p: b::fmi3Instance,
    name: String,
    kind: Kind,
    sink: Box<Sink>,
    states: Vec<b::fmi3FMUState>,
}

// SAFETY: an instance is used by one thread at a time (the master moves, never shares, it).
unsafe impl Send for Inst {}

unsafe extern "C" fn log_message(env: b::fmi3InstanceEnvironment, _status: b::fmi3Status, category: b::fmi3String, message: b::fmi3String) {
    if env.is_null() || message.is_null() {
        return;
    }
    let sink = &*(env as *const Sink);
    let cat = if category.is_null() { String::new() } else { CStr::from_ptr(category).to_string_lossy().into_owned() };
    let msg = CStr::from_ptr(message).to_string_lossy();
    // the category says why the FMU spoke (e.g. logStatusError); keep it with the message
    sink.push(if cat.is_empty() { msg.into_owned() } else { format!("[{cat}] {msg}") });
}

impl Inst {
    pub fn new(fmu: &Fmu, id: &str, base: &str, kind: Kind, logging: bool) -> Result<Inst, String> {
        let md = &fmu.md;
        let lib = unsafe { b::Fmi3Binding::new(fmu.library(id)) }.map_err(|e| format!("cannot load the binary of '{id}': {e}"))?;
        let name = super::unique_name(base);
        let sink = Box::new(Sink::default());
        let env = &*sink as *const Sink as *mut c_void;
        let cname = CString::new(name.clone()).map_err(|_| "instance name contains NUL")?;
        let token = CString::new(md.token.clone()).map_err(|_| "instantiation token contains NUL")?;
        let mut res = fmu.resources().display().to_string();
        if !res.ends_with('/') {
            res.push('/');
        }
        let res = CString::new(res).map_err(|_| "resource path contains NUL")?;
        let p = unsafe {
            match kind {
                Kind::CoSimulation => lib.fmi3InstantiateCoSimulation(
                    cname.as_ptr(), token.as_ptr(), res.as_ptr(), false, logging, false, false, std::ptr::null(), 0, env, Some(log_message), None,
                ),
                Kind::ModelExchange => lib.fmi3InstantiateModelExchange(cname.as_ptr(), token.as_ptr(), res.as_ptr(), false, logging, env, Some(log_message)),
            }
        };
        if p.is_null() {
            return Err(format!("fmi3Instantiate{kind:?} failed{}", sink.all().last().map(|m| format!(": {m}")).unwrap_or_default()));
        }
        Ok(Inst { lib, p, name, kind, sink, states: vec![] })
    }

    #[inline(always)]
    fn check(&self, call: &str, s: b::fmi3Status) -> FmiResult<()> {
        logcap::checked(s == b::fmi3Status_fmi3OK || s == b::fmi3Status_fmi3Warning, &self.name, &self.sink, call, s as i32)
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe {
            for s in &mut self.states {
                self.lib.fmi3FreeFMUState(self.p, s);
            }
            self.lib.fmi3FreeInstance(self.p);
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
        let s = unsafe { self.lib.fmi3GetFloat64(self.p, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        self.check("fmi3GetFloat64", s)
    }
    fn set_real(&mut self, vrs: &[u32], v: &[f64]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3SetFloat64(self.p, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) };
        self.check("fmi3SetFloat64", s)
    }
    fn get_int(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3GetInt32(self.p, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        self.check("fmi3GetInt32", s)
    }
    fn set_int(&mut self, vrs: &[u32], v: &[i32]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3SetInt32(self.p, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) };
        self.check("fmi3SetInt32", s)
    }
    fn get_bool(&mut self, vrs: &[u32], out: &mut [bool]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3GetBoolean(self.p, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        self.check("fmi3GetBoolean", s)
    }
    fn set_bool(&mut self, vrs: &[u32], v: &[bool]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3SetBoolean(self.p, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) };
        self.check("fmi3SetBoolean", s)
    }
    fn enter_init(&mut self, start: f64, stop: Option<f64>, tolerance: Option<f64>) -> FmiResult<()> {
        let s = unsafe {
            self.lib.fmi3EnterInitializationMode(self.p, tolerance.is_some(), tolerance.unwrap_or(0.0), start, stop.is_some(), stop.unwrap_or(0.0))
        };
        self.check("fmi3EnterInitializationMode", s)
    }
    fn exit_init(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3ExitInitializationMode(self.p) };
        self.check("fmi3ExitInitializationMode", s)
    }
    fn terminate(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3Terminate(self.p) };
        self.check("fmi3Terminate", s)
    }
    fn reset(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3Reset(self.p) };
        self.check("fmi3Reset", s)
    }
    fn do_step(&mut self, t: f64, h: f64) -> FmiResult<()> {
        let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
        let s = unsafe { self.lib.fmi3DoStep(self.p, t, h, true, &mut ev, &mut term, &mut early, &mut last) };
        self.check("fmi3DoStep", s)
    }
    fn get_state(&mut self) -> FmiResult<usize> {
        let mut st: b::fmi3FMUState = std::ptr::null_mut();
        let s = unsafe { self.lib.fmi3GetFMUState(self.p, &mut st) };
        self.check("fmi3GetFMUState", s)?;
        self.states.push(st);
        Ok(self.states.len() - 1)
    }
    fn set_state(&mut self, id: usize) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3SetFMUState(self.p, self.states[id]) };
        self.check("fmi3SetFMUState", s)
    }
    fn serialize_state(&mut self, id: usize) -> FmiResult<Vec<u8>> {
        let mut n = 0usize;
        let s = unsafe { self.lib.fmi3SerializedFMUStateSize(self.p, self.states[id], &mut n) };
        self.check("fmi3SerializedFMUStateSize", s)?;
        let mut buf = vec![0u8; n];
        let s = unsafe { self.lib.fmi3SerializeFMUState(self.p, self.states[id], buf.as_mut_ptr(), n) };
        self.check("fmi3SerializeFMUState", s)?;
        Ok(buf)
    }
    fn deserialize_state(&mut self, bytes: &[u8]) -> FmiResult<usize> {
        let mut st: b::fmi3FMUState = std::ptr::null_mut();
        let s = unsafe { self.lib.fmi3DeserializeFMUState(self.p, bytes.as_ptr(), bytes.len(), &mut st) };
        self.check("fmi3DeserializeFMUState", s)?;
        self.states.push(st);
        Ok(self.states.len() - 1)
    }
    fn set_time(&mut self, t: f64) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3SetTime(self.p, t) };
        self.check("fmi3SetTime", s)
    }
    fn set_states(&mut self, x: &[f64]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3SetContinuousStates(self.p, x.as_ptr(), x.len()) };
        self.check("fmi3SetContinuousStates", s)
    }
    fn get_states(&mut self, x: &mut [f64]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3GetContinuousStates(self.p, x.as_mut_ptr(), x.len()) };
        self.check("fmi3GetContinuousStates", s)
    }
    fn get_derivatives(&mut self, dx: &mut [f64]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3GetContinuousStateDerivatives(self.p, dx.as_mut_ptr(), dx.len()) };
        self.check("fmi3GetContinuousStateDerivatives", s)
    }
    fn get_event_indicators(&mut self, z: &mut [f64]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3GetEventIndicators(self.p, z.as_mut_ptr(), z.len()) };
        self.check("fmi3GetEventIndicators", s)
    }
    fn enter_event_mode(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3EnterEventMode(self.p) };
        self.check("fmi3EnterEventMode", s)
    }
    fn update_discrete_states(&mut self) -> FmiResult<EventUpdate> {
        let (mut need, mut term, mut nom, mut val, mut def, mut t) = (false, false, false, false, false, 0.0);
        let s = unsafe { self.lib.fmi3UpdateDiscreteStates(self.p, &mut need, &mut term, &mut nom, &mut val, &mut def, &mut t) };
        self.check("fmi3UpdateDiscreteStates", s)?;
        Ok(EventUpdate { needs_update: need, terminate: term, next_event: def.then_some(t) })
    }
    fn enter_continuous_time_mode(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3EnterContinuousTimeMode(self.p) };
        self.check("fmi3EnterContinuousTimeMode", s)
    }
    fn completed_integrator_step(&mut self) -> FmiResult<bool> {
        let (mut ev, mut term) = (false, false);
        let s = unsafe { self.lib.fmi3CompletedIntegratorStep(self.p, true, &mut ev, &mut term) };
        self.check("fmi3CompletedIntegratorStep", s)?;
        Ok(ev)
    }
    fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) -> FmiResult<()> {
        let s = unsafe {
            self.lib.fmi3GetDirectionalDerivative(self.p, unknowns.as_ptr(), unknowns.len(), knowns.as_ptr(), knowns.len(), seed.as_ptr(), seed.len(), out.as_mut_ptr(), out.len())
        };
        self.check("fmi3GetDirectionalDerivative", s)
    }
    fn messages(&self) -> Vec<String> {
        self.sink.all()
    }
}

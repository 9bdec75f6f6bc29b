//! FMI 2.0 instance on the `fmi` crate's raw bindings.

use super::logcap::{self, Sink};
use super::{EventUpdate, Fmu, FmiResult, Kind, Slave};
use fmi::fmi2::binding as b;
use std::ffi::CString;

pub struct Inst {
    lib: b::Fmi2Binding,
    c: b::fmi2Component,
    _callbacks: Box<fmi::fmi2::CallbackFunctions>,
    name: String,
    kind: Kind,
    sink: Sink,
    states: Vec<b::fmi2FMUstate>,
}

// SAFETY: an instance is used by one thread at a time (the master moves, never shares, it).
unsafe impl Send for Inst {}

impl Inst {
    pub fn new(fmu: &Fmu, id: &str, base: &str, kind: Kind, logging: bool) -> Result<Inst, String> {
        let md = &fmu.md;
        let lib = unsafe { b::Fmi2Binding::new(fmu.library(id)) }.map_err(|e| format!("cannot load the binary of '{id}': {e}"))?;
        let name = super::unique_name(base);
        let sink = logcap::register(&name);
        let callbacks = Box::<fmi::fmi2::CallbackFunctions>::default();
        let cname = CString::new(name.clone()).map_err(|_| "instance name contains NUL")?;
        let guid = CString::new(md.token.clone()).map_err(|_| "GUID contains NUL")?;
        let res = CString::new(super::file_uri(&fmu.resources())).map_err(|_| "resource path contains NUL")?;
        let ty = match kind {
            Kind::CoSimulation => b::fmi2Type_fmi2CoSimulation,
            Kind::ModelExchange => b::fmi2Type_fmi2ModelExchange,
        };
        let c = unsafe {
            lib.fmi2Instantiate(cname.as_ptr(), ty, guid.as_ptr(), res.as_ptr(), &*callbacks as *const _ as *const b::fmi2CallbackFunctions, 0, logging as b::fmi2Boolean)
        };
        if c.is_null() {
            let msgs = sink.all();
            logcap::unregister(&name);
            return Err(format!("fmi2Instantiate failed{}", msgs.last().map(|m| format!(": {m}")).unwrap_or_default()));
        }
        Ok(Inst { lib, c, _callbacks: callbacks, name, kind, sink, states: vec![] })
    }

    #[inline(always)]
    fn check(&self, call: &str, s: b::fmi2Status) -> FmiResult<()> {
        logcap::checked(s == b::fmi2Status_fmi2OK || s == b::fmi2Status_fmi2Warning, &self.name, &self.sink, call, s as i32)
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe {
            for s in &mut self.states {
                self.lib.fmi2FreeFMUstate(self.c, s);
            }
            self.lib.fmi2FreeInstance(self.c);
        }
        logcap::unregister(&self.name);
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
        assert_eq!(vrs.len(), out.len());
        let s = unsafe { self.lib.fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetReal", s)
    }
    fn set_real(&mut self, vrs: &[u32], v: &[f64]) -> FmiResult<()> {
        assert_eq!(vrs.len(), v.len());
        let s = unsafe { self.lib.fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) };
        self.check("fmi2SetReal", s)
    }
    fn get_int(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult<()> {
        assert_eq!(vrs.len(), out.len());
        let s = unsafe { self.lib.fmi2GetInteger(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetInteger", s)
    }
    fn set_int(&mut self, vrs: &[u32], v: &[i32]) -> FmiResult<()> {
        assert_eq!(vrs.len(), v.len());
        let s = unsafe { self.lib.fmi2SetInteger(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) };
        self.check("fmi2SetInteger", s)
    }
    fn get_bool(&mut self, vrs: &[u32], out: &mut [bool]) -> FmiResult<()> {
        let mut tmp = vec![0 as b::fmi2Boolean; vrs.len()];
        let s = unsafe { self.lib.fmi2GetBoolean(self.c, vrs.as_ptr(), vrs.len(), tmp.as_mut_ptr()) };
        self.check("fmi2GetBoolean", s)?;
        for (o, t) in out.iter_mut().zip(tmp) {
            *o = t != 0;
        }
        Ok(())
    }
    fn set_bool(&mut self, vrs: &[u32], v: &[bool]) -> FmiResult<()> {
        let tmp: Vec<b::fmi2Boolean> = v.iter().map(|&x| x as b::fmi2Boolean).collect();
        let s = unsafe { self.lib.fmi2SetBoolean(self.c, vrs.as_ptr(), vrs.len(), tmp.as_ptr()) };
        self.check("fmi2SetBoolean", s)
    }
    fn enter_init(&mut self, start: f64, stop: Option<f64>, tolerance: Option<f64>) -> FmiResult<()> {
        let s = unsafe {
            self.lib.fmi2SetupExperiment(self.c, tolerance.is_some() as _, tolerance.unwrap_or(0.0), start, stop.is_some() as _, stop.unwrap_or(0.0))
        };
        self.check("fmi2SetupExperiment", s)?;
        let s = unsafe { self.lib.fmi2EnterInitializationMode(self.c) };
        self.check("fmi2EnterInitializationMode", s)
    }
    fn exit_init(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2ExitInitializationMode(self.c) };
        self.check("fmi2ExitInitializationMode", s)
    }
    fn terminate(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2Terminate(self.c) };
        self.check("fmi2Terminate", s)
    }
    fn reset(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2Reset(self.c) };
        self.check("fmi2Reset", s)
    }
    fn do_step(&mut self, t: f64, h: f64) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2DoStep(self.c, t, h, 1) };
        self.check("fmi2DoStep", s)
    }
    fn get_state(&mut self) -> FmiResult<usize> {
        let mut st: b::fmi2FMUstate = std::ptr::null_mut();
        let s = unsafe { self.lib.fmi2GetFMUstate(self.c, &mut st) };
        self.check("fmi2GetFMUstate", s)?;
        self.states.push(st);
        Ok(self.states.len() - 1)
    }
    fn set_state(&mut self, id: usize) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2SetFMUstate(self.c, self.states[id]) };
        self.check("fmi2SetFMUstate", s)
    }
    fn serialize_state(&mut self, id: usize) -> FmiResult<Vec<u8>> {
        let mut n = 0usize;
        let s = unsafe { self.lib.fmi2SerializedFMUstateSize(self.c, self.states[id], &mut n) };
        self.check("fmi2SerializedFMUstateSize", s)?;
        let mut buf = vec![0u8; n];
        let s = unsafe { self.lib.fmi2SerializeFMUstate(self.c, self.states[id], buf.as_mut_ptr() as *mut _, n) };
        self.check("fmi2SerializeFMUstate", s)?;
        Ok(buf)
    }
    fn deserialize_state(&mut self, bytes: &[u8]) -> FmiResult<usize> {
        let mut st: b::fmi2FMUstate = std::ptr::null_mut();
        let s = unsafe { self.lib.fmi2DeSerializeFMUstate(self.c, bytes.as_ptr() as *const _, bytes.len(), &mut st) };
        self.check("fmi2DeSerializeFMUstate", s)?;
        self.states.push(st);
        Ok(self.states.len() - 1)
    }
    fn set_time(&mut self, t: f64) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2SetTime(self.c, t) };
        self.check("fmi2SetTime", s)
    }
    fn set_states(&mut self, x: &[f64]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2SetContinuousStates(self.c, x.as_ptr(), x.len()) };
        self.check("fmi2SetContinuousStates", s)
    }
    fn get_states(&mut self, x: &mut [f64]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2GetContinuousStates(self.c, x.as_mut_ptr(), x.len()) };
        self.check("fmi2GetContinuousStates", s)
    }
    fn get_derivatives(&mut self, dx: &mut [f64]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2GetDerivatives(self.c, dx.as_mut_ptr(), dx.len()) };
        self.check("fmi2GetDerivatives", s)
    }
    fn get_event_indicators(&mut self, z: &mut [f64]) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2GetEventIndicators(self.c, z.as_mut_ptr(), z.len()) };
        self.check("fmi2GetEventIndicators", s)
    }
    fn enter_event_mode(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2EnterEventMode(self.c) };
        self.check("fmi2EnterEventMode", s)
    }
    fn update_discrete_states(&mut self) -> FmiResult<EventUpdate> {
        let mut e = b::fmi2EventInfo::default();
        let s = unsafe { self.lib.fmi2NewDiscreteStates(self.c, &mut e) };
        self.check("fmi2NewDiscreteStates", s)?;
        Ok(EventUpdate {
            needs_update: e.newDiscreteStatesNeeded != 0,
            terminate: e.terminateSimulation != 0,
            next_event: (e.nextEventTimeDefined != 0).then_some(e.nextEventTime),
        })
    }
    fn enter_continuous_time_mode(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2EnterContinuousTimeMode(self.c) };
        self.check("fmi2EnterContinuousTimeMode", s)
    }
    fn completed_integrator_step(&mut self) -> FmiResult<bool> {
        let (mut ev, mut term) = (0, 0);
        let s = unsafe { self.lib.fmi2CompletedIntegratorStep(self.c, 1, &mut ev, &mut term) };
        self.check("fmi2CompletedIntegratorStep", s)?;
        Ok(ev != 0)
    }
    fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) -> FmiResult<()> {
        let s = unsafe {
            self.lib.fmi2GetDirectionalDerivative(self.c, unknowns.as_ptr(), unknowns.len(), knowns.as_ptr(), knowns.len(), seed.as_ptr(), out.as_mut_ptr())
        };
        self.check("fmi2GetDirectionalDerivative", s)
    }
    fn messages(&self) -> Vec<String> {
        self.sink.all()
    }
}


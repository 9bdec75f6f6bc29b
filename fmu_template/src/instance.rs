//! The instance behind both C APIs: mode (the standards' state machines), value access with
//! checks, stepping, events and FMU states. `fmi2.rs` and `fmi3.rs` only translate C calls.

use crate::{Causality, Initial, Model, Type, Values, Var, Variability};
use std::panic::{catch_unwind, AssertUnwindSafe};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

impl std::fmt::Display for Interface {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(match self {
            Interface::ModelExchange => "Model Exchange",
            Interface::CoSimulation => "Co-Simulation",
        })
    }
}

/// Instance modes of the FMI 2.0 and 3.0 state machines. FMI 2.0's "slave initialized"
/// and "step complete" are `Step`; its ME "event mode" and "continuous-time mode" are the same.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Instantiated,
    Configuration,
    Initialization,
    Event,
    ContinuousTime,
    Step,
    Terminated,
    Error,
    Fatal,
}

/// Same numbering in fmi2Status and fmi3Status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

pub type Logger = Box<dyn Fn(Status, &str, &str)>;

/// The part of an instance that an FMU state captures.
#[derive(Clone, Debug, PartialEq)]
pub struct Core {
    pub values: Values,
    pub time: f64,
    pub mode: Mode,
    pub next_event: Option<f64>,
    pub stop_time: Option<f64>,
}

pub struct Instance<M: Model> {
    pub name: String,
    pub interface: Interface,
    pub fmi_version: u8,
    pub model: M,
    pub core: Core,
    dirty: bool,
    needs_prepare: bool,
    logger: Logger,
    pub logging_on: bool,
    /// Indexed by value reference of this instance's standard: FMI 2.0 has one per element,
    /// FMI 3.0 one per variable. Flat, so get/set touch nothing else.
    refs: Vec<Ref>,
}

/// What get/set need to know about one value reference (40 bytes: a set touches one line).
#[derive(Clone, Copy, Debug)]
struct Ref {
    var: u32,
    elem: u32,
    slot: u32,
    len: u32,
    ty: Type,
    causality: Causality,
    /// bit `mode as u16` set: the value may be set in that mode
    settable: u16,
    min: f64,
    max: f64,
}

const NO_VAR: u32 = u32::MAX;

/// Longest scalar set taken by the one-lookup path of [`Instance::set`].
const SCALARS: usize = 16;

/// Finite, within [min, max], and whole for Int32. `as i64` rather than fract(): on baseline
/// x86-64 fract is a libm call, which the compiler evaluated for every value, Real or not.
#[inline(always)]
fn value_ok(r: &Ref, ty: Type, x: f64) -> bool {
    x.is_finite() && x >= r.min && x <= r.max && (ty != Type::Integer || (x as i64) as f64 == x)
}

/// The modes in which a variable may be set (FMI 2.0 Table "setXXX", FMI 3.0 §2.3.1).
fn settable_modes(causality: Causality, variability: Variability, exact_local: bool) -> u16 {
    use Mode::*;
    let modes: &[Mode] = match causality {
        Causality::Parameter => match variability {
            Variability::Fixed => &[Instantiated, Initialization],
            Variability::Tunable => &[Instantiated, Initialization, Event, Step],
            _ => &[],
        },
        Causality::Input if variability == Variability::Continuous => &[Instantiated, Initialization, Event, Step, ContinuousTime],
        Causality::Input => &[Instantiated, Initialization, Event, Step],
        // start values of states
        Causality::Local if exact_local => &[Instantiated, Initialization],
        _ => &[],
    };
    mode_mask(modes)
}

/// Bit `mode as u16` set for each mode listed.
#[inline(always)]
fn mode_mask(modes: &[Mode]) -> u16 {
    modes.iter().fold(0, |m, &x| m | 1 << x as u16)
}

pub const LOG_CATEGORIES: [(&str, &str); 3] = [
    ("logEvents", "Mode changes, events and steps"),
    ("logStatusError", "Calls that return Error, with the variable or argument at fault"),
    ("logStatusFatal", "Calls that return Fatal (a panic inside the model)"),
];

const TIME_EPS: f64 = 1e-9;

impl<M: Model> Instance<M> {
    pub fn new(
        name: &str,
        interface: Interface,
        fmi_version: u8,
        token: Option<&str>,
        resources: Option<&std::path::Path>,
        logging_on: bool,
        logger: Logger,
    ) -> Result<Self, String> {
        let mut model = M::new(resources)?;
        model.configure(interface);
        let info = model.info();
        let expected = info.token();
        if let Some(t) = token {
            if t != expected {
                return Err(format!(
                    "instantiation token/GUID '{t}' does not match this binary's '{expected}': the modelDescription.xml is not the one this library was built for"
                ));
            }
        }
        let time = Ref { var: NO_VAR, elem: 0, slot: 0, len: 0, ty: Type::Real, causality: Causality::Local, settable: 0, min: f64::NEG_INFINITY, max: f64::INFINITY };
        let mut refs = vec![time];
        for (i, v) in info.vars.iter().enumerate() {
            let exact_local = v.causality == Causality::Local && v.initial == Some(Initial::Exact) && v.derivative_of.is_none();
            let r = |elem: usize, slot: usize, len: usize| Ref {
                var: i as u32,
                elem: elem as u32,
                slot: slot as u32,
                len: len as u32,
                ty: v.ty,
                causality: v.causality,
                settable: settable_modes(v.causality, v.variability, exact_local),
                min: v.min.unwrap_or(f64::NEG_INFINITY),
                max: v.max.unwrap_or(f64::INFINITY),
            };
            if fmi_version == 2 {
                refs.extend((0..v.len()).map(|e| r(e, v.slot + e, 1)));
            } else {
                refs.push(r(0, v.slot, v.len()));
            }
        }
        let mut values = Values(info.start_values());
        model.init_internal(&mut values);
        Ok(Instance {
            name: name.to_string(),
            interface,
            fmi_version,
            model,
            core: Core { values, time: 0.0, mode: Mode::Instantiated, next_event: None, stop_time: None },
            dirty: true,
            needs_prepare: true,
            logger,
            logging_on,
            refs,
        })
    }

    pub fn log(&self, status: Status, category: &str, msg: &str) {
        (self.logger)(status, category, msg);
    }

    pub fn log_event(&self, msg: &str) {
        if self.logging_on {
            self.log(Status::Ok, "logEvents", msg);
        }
    }

    /// Logs an Error (always: a host needs to know why a call failed) and returns it.
    pub fn fail(&self, msg: impl AsRef<str>) -> Status {
        self.log(Status::Error, "logStatusError", msg.as_ref());
        Status::Error
    }

    /// Model computation failed: the standard's Error state (only reset, state restore,
    /// getters, terminate and free remain).
    pub fn fail_model(&mut self, msg: impl AsRef<str>) -> Status {
        self.core.mode = Mode::Error;
        self.fail(msg)
    }

    /// Inlined so that each call site's constant `allowed` folds into one mask test.
    #[inline(always)]
    pub fn check_mode(&self, fname: &str, allowed: &[Mode]) -> Result<(), Status> {
        if mode_mask(allowed) & mode_mask(&[self.core.mode]) != 0 {
            Ok(())
        } else {
            Err(self.wrong_mode(fname, allowed))
        }
    }

    #[cold]
    fn wrong_mode(&self, fname: &str, allowed: &[Mode]) -> Status {
        self.fail(format!("{fname} must not be called in {:?} mode (allowed: {:?})", self.core.mode, allowed))
    }

    pub fn var(&self, index: usize) -> &Var {
        &self.model.info().vars[index]
    }

    /// Resolves a value reference to (variable, first element, element count).
    fn resolve(&self, vr: u32) -> Result<(usize, usize, usize), Status> {
        self.entry(vr).map(|r| (r.var as usize, r.elem as usize, r.len as usize))
    }

    #[inline]
    fn entry(&self, vr: u32) -> Result<&Ref, Status> {
        match self.refs.get(vr as usize) {
            Some(r) if r.var != NO_VAR => Ok(r),
            Some(_) => Err(self.fail("value reference 0 is 'time', the independent variable: it can be read, not set")),
            None => Err(self.fail(format!("unknown value reference {vr}"))),
        }
    }

    fn type_name(&self, ty: Type) -> &'static str {
        match (self.fmi_version, ty) {
            (2, Type::Real) => "Real",
            (2, Type::Integer) => "Integer",
            (_, Type::Real) => "Float64",
            (_, Type::Integer) => "Int32",
            (_, Type::Boolean) => "Boolean",
        }
    }

    /// Re-checks parameters changed since the last prepare (tunable ones in step mode).
    #[inline(always)]
    fn prepare_if_needed(&mut self) -> Result<(), Status> {
        if self.needs_prepare && self.initialized() {
            return self.prepare_now();
        }
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn prepare_now(&mut self) -> Result<(), Status> {
        if let Err(e) = self.model.prepare(&mut self.core.values) {
            return Err(self.fail(e));
        }
        self.needs_prepare = false;
        self.dirty = true;
        Ok(())
    }

    /// Refuses a function of the other interface (a CS function on a ME instance and back).
    #[inline(always)]
    pub fn only(&self, fname: &str, want: Interface) -> Result<(), Status> {
        if self.interface == want {
            Ok(())
        } else {
            Err(self.wrong_interface(fname, want))
        }
    }

    #[cold]
    #[inline(never)]
    fn wrong_interface(&self, fname: &str, want: Interface) -> Status {
        self.fail(format!("{fname} is a {want} function, but this instance was instantiated for {}", self.interface))
    }

    #[inline(always)]
    fn refresh(&mut self) -> Result<(), Status> {
        self.prepare_if_needed()?;
        if self.dirty {
            let t = self.core.time;
            self.model.outputs(&mut self.core.values, t);
            self.dirty = false;
        }
        Ok(())
    }

    fn initialized(&self) -> bool {
        matches!(self.core.mode, Mode::Event | Mode::ContinuousTime | Mode::Step | Mode::Terminated)
    }

    /// Reads the values of `vrs` (type `ty`) into `out` as f64.
    #[inline]
    pub fn get(&mut self, fname: &str, ty: Type, vrs: &[u32], out: &mut [f64]) -> Result<(), Status> {
        use Mode::*;
        self.check_mode(fname, &[Instantiated, Configuration, Initialization, Event, ContinuousTime, Step, Terminated, Error])?;
        self.refresh()?;
        // hot path: every check in one pass, the message only when one fails (cold)
        let values = &self.core.values.0;
        let mut k = 0;
        for &vr in vrs {
            match self.refs.get(vr as usize) {
                Some(r) if r.var != NO_VAR && r.ty == ty && k + r.len as usize <= out.len() => {
                    let (slot, len) = (r.slot as usize, r.len as usize);
                    if len == 1 {
                        out[k] = values[slot];
                    } else {
                        out[k..k + len].copy_from_slice(&values[slot..slot + len]);
                    }
                    k += len;
                }
                // the independent variable reads as the instance's time (importers such as
                // libcosim read every variable, as the Modelica Reference FMUs allow)
                Some(_) if vr == 0 && ty == Type::Real && k < out.len() => {
                    out[k] = self.core.time;
                    k += 1;
                }
                _ => return Err(self.get_error(fname, ty, vrs, out.len())),
            }
        }
        if k != out.len() {
            return Err(self.get_error(fname, ty, vrs, out.len()));
        }
        Ok(())
    }

    /// Why a get was refused, logged.
    #[cold]
    #[inline(never)]
    fn get_error(&self, fname: &str, ty: Type, vrs: &[u32], n: usize) -> Status {
        let mut k = 0;
        for &vr in vrs {
            if vr == 0 && ty == Type::Real && k < n {
                k += 1;
                continue;
            }
            let r = match self.entry(vr) {
                Ok(r) => r,
                Err(s) => return s,
            };
            if r.ty != ty {
                return self.wrong_type(fname, vr, r);
            }
            if k + r.len as usize > n {
                return self.fail(format!("{fname}: nValues is too small for the requested variables"));
            }
            k += r.len as usize;
        }
        self.fail(format!("{fname}: nValues = {n} but the variables hold {k} values"))
    }

    fn wrong_type(&self, fname: &str, vr: u32, r: &Ref) -> Status {
        self.fail(format!("{fname}: value reference {vr} is '{}', a {} variable", self.var(r.var as usize).name, self.type_name(r.ty)))
    }

    fn check_value(&self, r: &Ref, elem: usize, x: f64) -> Result<(), String> {
        if value_ok(r, r.ty, x) {
            return Ok(());
        }
        // the name is formatted only on failure: this runs for every value a host sets
        let var = self.var(r.var as usize);
        let why = if !x.is_finite() {
            "is not a finite number".to_string()
        } else if r.ty == Type::Integer && x.fract() != 0.0 {
            "is not an integer".to_string()
        } else if x < r.min {
            format!("is below its minimum {}", r.min)
        } else {
            format!("is above its maximum {}", r.max)
        };
        Err(format!("{} = {x} {why}", var.element_name(elem)))
    }

    /// Writes `vals` (as f64) to `vrs` of type `ty`, all or nothing.
    #[inline]
    pub fn set(&mut self, fname: &str, ty: Type, vrs: &[u32], vals: &[f64]) -> Result<(), Status> {
        use Mode::*;
        self.check_mode(fname, &[Instantiated, Configuration, Initialization, Event, ContinuousTime, Step])?;
        // validate everything first, a refused call sets nothing; the hot path only decides,
        // the message comes from the cold re-check
        let mode_bit = mode_mask(&[self.core.mode]);
        // scalars (every FMI 2.0 call, most FMI 3.0 ones): one lookup per value, the slots
        // kept for the write; anything else, or anything refused, takes the general path
        if vrs.len() == vals.len() && vrs.len() <= SCALARS {
            let mut slots = [0u32; SCALARS];
            let mut parameter = false;
            let fast = vrs.iter().zip(vals).zip(&mut slots).all(|((&vr, &x), slot)| match self.refs.get(vr as usize) {
                Some(r) if r.settable & mode_bit != 0 && r.ty == ty && r.len == 1 && value_ok(r, ty, x) => {
                    *slot = r.slot;
                    parameter |= r.causality == Causality::Parameter;
                    true
                }
                _ => false,
            });
            if fast {
                let values = &mut self.core.values.0;
                for (&slot, &x) in slots.iter().zip(vals) {
                    values[slot as usize] = x;
                }
                self.needs_prepare |= parameter;
                self.dirty = true;
                return Ok(());
            }
        }
        let mut k = 0;
        for &vr in vrs {
            let ok = match self.refs.get(vr as usize) {
                // `settable` is 0 for `time` and unused references
                Some(r) if r.settable & mode_bit != 0 && r.ty == ty && k + r.len as usize <= vals.len() => {
                    let len = r.len as usize;
                    // `ty` rather than r.ty: a constant at each inlined call site
                    let in_range = if len == 1 { value_ok(r, ty, vals[k]) } else { vals[k..k + len].iter().all(|&x| value_ok(r, ty, x)) };
                    k += len;
                    in_range
                }
                _ => false,
            };
            if !ok {
                return Err(self.set_error(fname, ty, vrs, vals));
            }
        }
        if k != vals.len() {
            return Err(self.set_error(fname, ty, vrs, vals));
        }
        let (mut k, mut parameter) = (0, false);
        for &vr in vrs {
            let r = &self.refs[vr as usize];
            let (slot, len) = (r.slot as usize, r.len as usize);
            if len == 1 {
                self.core.values.0[slot] = vals[k];
            } else {
                self.core.values.0[slot..slot + len].copy_from_slice(&vals[k..k + len]);
            }
            parameter |= r.causality == Causality::Parameter;
            k += len;
        }
        self.needs_prepare |= parameter;
        self.dirty = true;
        Ok(())
    }

    /// Why a set was refused, logged.
    #[cold]
    #[inline(never)]
    fn set_error(&self, fname: &str, ty: Type, vrs: &[u32], vals: &[f64]) -> Status {
        let mode_bit = mode_mask(&[self.core.mode]);
        let mut k = 0;
        for &vr in vrs {
            let r = match self.entry(vr) {
                Ok(r) => r,
                Err(s) => return s,
            };
            let len = r.len as usize;
            if r.ty != ty {
                return self.wrong_type(fname, vr, r);
            }
            if r.settable & mode_bit == 0 {
                let var = self.var(r.var as usize);
                return self.fail(format!(
                    "{fname}: '{}' ({} {}) cannot be set in {:?} mode",
                    var.name,
                    var.variability.as_str(),
                    var.causality.as_str(),
                    self.core.mode
                ));
            }
            if k + len > vals.len() {
                return self.fail(format!("{fname}: nValues is too small for the given variables"));
            }
            for j in 0..len {
                if let Err(msg) = self.check_value(r, r.elem as usize + j, vals[k + j]) {
                    return self.fail(format!("{fname}: {msg}; nothing was set"));
                }
            }
            k += len;
        }
        self.fail(format!("{fname}: nValues = {} but the variables hold {k} values", vals.len()))
    }

    pub fn enter_initialization(&mut self, start: f64, stop: Option<f64>) -> Result<(), Status> {
        self.check_mode("EnterInitializationMode", &[Mode::Instantiated])?;
        if !start.is_finite() || stop.is_some_and(|s| !(s >= start)) {
            return Err(self.fail(format!("invalid experiment: startTime = {start}, stopTime = {stop:?}")));
        }
        self.core.time = start;
        self.core.stop_time = stop;
        self.core.mode = Mode::Initialization;
        self.dirty = true;
        self.log_event(&format!("enter initialization mode at t = {start}"));
        Ok(())
    }

    pub fn exit_initialization(&mut self) -> Result<(), Status> {
        self.check_mode("ExitInitializationMode", &[Mode::Initialization])?;
        if let Err(e) = self.model.prepare(&mut self.core.values) {
            return Err(self.fail(e));
        }
        self.needs_prepare = false;
        self.core.mode = match self.interface {
            Interface::CoSimulation => Mode::Step,
            Interface::ModelExchange => Mode::Event,
        };
        self.dirty = true;
        self.log_event("exit initialization mode");
        Ok(())
    }

    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), Status> {
        self.check_mode("DoStep", &[Mode::Step])?;
        if !(h > 0.0) || !h.is_finite() {
            return Err(self.fail(format!("communicationStepSize = {h} must be positive and finite")));
        }
        if (t - self.core.time).abs() > TIME_EPS * (1.0 + t.abs()) {
            return Err(self.fail(format!(
                "currentCommunicationPoint = {t} does not match the instance's time {}",
                self.core.time
            )));
        }
        // a step reads states and inputs, never outputs: no need to compute them first
        self.prepare_if_needed()?;
        if let Err(e) = self.model.do_step(&mut self.core.values, t, h) {
            return Err(self.fail_model(format!("step from t = {t} with h = {h}: {e}")));
        }
        self.core.time = t + h;
        self.dirty = true;
        Ok(())
    }

    pub fn set_time(&mut self, t: f64) -> Result<(), Status> {
        self.check_mode("SetTime", &[Mode::Event, Mode::ContinuousTime])?;
        if !t.is_finite() {
            return Err(self.fail(format!("time = {t} is not finite")));
        }
        self.core.time = t;
        self.dirty = true;
        Ok(())
    }

    fn check_nx(&self, fname: &str, n: usize) -> Result<(), Status> {
        let nx = self.model.info().states.len();
        if n != nx {
            return Err(self.fail(format!("{fname}: nx = {n}, but this model has {nx} continuous states")));
        }
        Ok(())
    }

    pub fn get_states(&mut self, fname: &str, x: &mut [f64]) -> Result<(), Status> {
        use Mode::*;
        self.check_mode(fname, &[Initialization, Event, ContinuousTime, Terminated, Error])?;
        self.check_nx(fname, x.len())?;
        for (k, &i) in self.model.info().states.iter().enumerate() {
            x[k] = self.core.values.0[self.model.info().vars[i].slot];
        }
        Ok(())
    }

    pub fn set_states(&mut self, x: &[f64]) -> Result<(), Status> {
        self.check_mode("SetContinuousStates", &[Mode::ContinuousTime])?;
        self.check_nx("SetContinuousStates", x.len())?;
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            let name = self.var(self.model.info().states[k]).name.clone();
            return Err(self.fail(format!("SetContinuousStates: state '{name}' = {} is not finite", x[k])));
        }
        for (k, &i) in self.model.info().states.iter().enumerate() {
            let slot = self.model.info().vars[i].slot;
            self.core.values.0[slot] = x[k];
        }
        self.dirty = true;
        Ok(())
    }

    pub fn get_derivatives(&mut self, fname: &str, dx: &mut [f64]) -> Result<(), Status> {
        use Mode::*;
        self.check_mode(fname, &[Initialization, Event, ContinuousTime, Terminated, Error])?;
        self.check_nx(fname, dx.len())?;
        self.refresh()?;
        self.model.derivatives(&self.core.values, dx);
        if let Some(k) = dx.iter().position(|v| !v.is_finite()) {
            let name = self.var(self.model.info().states[k]).name.clone();
            return Err(self.fail_model(format!("derivative of '{name}' is {} at t = {}", dx[k], self.core.time)));
        }
        Ok(())
    }

    pub fn get_nominals(&mut self, fname: &str, x: &mut [f64]) -> Result<(), Status> {
        use Mode::*;
        self.check_mode(fname, &[Instantiated, Initialization, Event, ContinuousTime, Terminated, Error])?;
        self.check_nx(fname, x.len())?;
        for (k, &i) in self.model.info().states.iter().enumerate() {
            x[k] = self.model.info().vars[i].nominal.unwrap_or(1.0);
        }
        Ok(())
    }

    /// Event iteration step (fmi2NewDiscreteStates / fmi3UpdateDiscreteStates).
    pub fn update_discrete(&mut self) -> Result<Option<f64>, Status> {
        self.check_mode("NewDiscreteStates/UpdateDiscreteStates", &[Mode::Event])?;
        self.refresh()?;
        let t = self.core.time;
        match self.model.event(&mut self.core.values, t) {
            Ok(next) => {
                self.core.next_event = next;
                self.dirty = true;
                Ok(next)
            }
            Err(e) => Err(self.fail_model(format!("event at t = {t}: {e}"))),
        }
    }

    pub fn enter_event_mode(&mut self) -> Result<(), Status> {
        self.check_mode("EnterEventMode", &[Mode::ContinuousTime, Mode::Event])?;
        self.core.mode = Mode::Event;
        Ok(())
    }

    pub fn enter_continuous_time_mode(&mut self) -> Result<(), Status> {
        self.check_mode("EnterContinuousTimeMode", &[Mode::Event])?;
        self.core.mode = Mode::ContinuousTime;
        Ok(())
    }

    pub fn completed_integrator_step(&mut self) -> Result<bool, Status> {
        self.check_mode("CompletedIntegratorStep", &[Mode::ContinuousTime])?;
        // Time events are announced through nextEventTime; no step events.
        Ok(false)
    }

    pub fn terminate(&mut self) -> Result<(), Status> {
        use Mode::*;
        self.check_mode("Terminate", &[Event, ContinuousTime, Step, Error])?;
        self.core.mode = Terminated;
        self.log_event("terminated");
        Ok(())
    }

    pub fn reset(&mut self) -> Result<(), Status> {
        self.check_mode("Reset", &[Mode::Instantiated, Mode::Configuration, Mode::Initialization,
            Mode::Event, Mode::ContinuousTime, Mode::Step, Mode::Terminated, Mode::Error])?;
        let mut values = Values(self.model.info().start_values());
        self.model.invalidate();
        self.model.init_internal(&mut values);
        self.core = Core { values, time: 0.0, mode: Mode::Instantiated, next_event: None, stop_time: None };
        self.dirty = true;
        self.needs_prepare = true;
        self.log_event("reset");
        Ok(())
    }

    /// d(unknowns)/d(knowns) * seed, for FMI 2.0 scalars and FMI 3.0 variables.
    pub fn directional(&mut self, fname: &str, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) -> Result<(), Status> {
        use Mode::*;
        if !self.model.info().directional_derivatives {
            return Err(self.fail(format!("{fname}: this FMU does not provide directional derivatives")));
        }
        self.check_mode(fname, &[Initialization, Event, ContinuousTime, Step, Terminated, Error])?;
        self.refresh()?;
        let slots = |me: &Self, vrs: &[u32]| -> Result<Vec<usize>, Status> {
            let mut s = vec![];
            for &vr in vrs {
                let (i, e, n) = me.resolve(vr)?;
                let base = me.var(i).slot + e;
                s.extend(base..base + n);
            }
            Ok(s)
        };
        let u = slots(self, unknowns)?;
        let k = slots(self, knowns)?;
        if seed.len() != k.len() || out.len() != u.len() {
            return Err(self.fail(format!(
                "{fname}: {} seed and {} sensitivity values given for {} knowns and {} unknowns",
                seed.len(), out.len(), k.len(), u.len()
            )));
        }
        for (o, &us) in out.iter_mut().zip(&u) {
            let mut acc = 0.0;
            for (&ks, &sd) in k.iter().zip(seed) {
                match self.model.partial(&self.core.values, us, ks) {
                    Some(p) => acc += p * sd,
                    None => return Err(self.fail(format!("{fname}: slot {us} is not an unknown of slot {ks}"))),
                }
            }
            *o = acc;
        }
        Ok(())
    }

    pub fn snapshot(&self) -> Core {
        self.core.clone()
    }

    pub fn restore(&mut self, core: &Core, fname: &str) -> Result<(), Status> {
        use Mode::*;
        self.check_mode(fname, &[Instantiated, Initialization, Event, ContinuousTime, Step, Terminated, Error])?;
        if core.values.0.len() != self.core.values.0.len() {
            return Err(self.fail(format!("{fname}: the FMU state belongs to a model of another size")));
        }
        self.core = core.clone();
        self.model.invalidate();
        self.needs_prepare = true;
        self.dirty = true;
        self.refresh()
    }

    pub fn serialize(&self, core: &Core) -> Vec<u8> {
        let mut b = Vec::with_capacity(64 + 8 * core.values.0.len());
        b.extend_from_slice(b"SCFMUST1");
        let token = self.model.info().token();
        b.extend_from_slice(&(token.len() as u64).to_le_bytes());
        b.extend_from_slice(token.as_bytes());
        b.push(mode_code(core.mode));
        for x in [core.time, core.next_event.unwrap_or(f64::NAN), core.stop_time.unwrap_or(f64::NAN)] {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b.extend_from_slice(&(core.values.0.len() as u64).to_le_bytes());
        for x in &core.values.0 {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b
    }

    pub fn deserialize(&self, b: &[u8], fname: &str) -> Result<Core, Status> {
        let bad = |why: &str| self.fail(format!("{fname}: {why}"));
        let mut r = Reader { b, p: 0 };
        if r.take(8) != Some(b"SCFMUST1".as_slice()) {
            return Err(bad("not an FMU state of this FMU (bad header)"));
        }
        let n = r.u64().ok_or_else(|| bad("truncated"))? as usize;
        let token = r.take(n).ok_or_else(|| bad("truncated"))?;
        if token != self.model.info().token().as_bytes() {
            return Err(bad("the state was saved by another model"));
        }
        let mode = r.take(1).and_then(|m| mode_from(m[0])).ok_or_else(|| bad("bad mode"))?;
        let f = |r: &mut Reader| r.u64().map(f64::from_bits);
        let time = f(&mut r).ok_or_else(|| bad("truncated"))?;
        let ne = f(&mut r).ok_or_else(|| bad("truncated"))?;
        let st = f(&mut r).ok_or_else(|| bad("truncated"))?;
        let n = r.u64().ok_or_else(|| bad("truncated"))? as usize;
        if n != self.core.values.0.len() || r.b.len() != r.p + 8 * n {
            return Err(bad("size does not match this model"));
        }
        let values = (0..n).map(|_| f(&mut r).unwrap()).collect();
        let opt = |x: f64| if x.is_nan() { None } else { Some(x) };
        Ok(Core { values: Values(values), time, mode, next_event: opt(ne), stop_time: opt(st) })
    }
}

struct Reader<'a> {
    b: &'a [u8],
    p: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let s = self.b.get(self.p..self.p.checked_add(n)?)?;
        self.p += n;
        Some(s)
    }
    fn u64(&mut self) -> Option<u64> {
        self.take(8).map(|s| u64::from_le_bytes(s.try_into().unwrap()))
    }
}

const MODES: [Mode; 9] = [
    Mode::Instantiated, Mode::Configuration, Mode::Initialization, Mode::Event, Mode::ContinuousTime,
    Mode::Step, Mode::Terminated, Mode::Error, Mode::Fatal,
];

fn mode_code(m: Mode) -> u8 {
    MODES.iter().position(|&x| x == m).unwrap() as u8
}

fn mode_from(c: u8) -> Option<Mode> {
    MODES.get(c as usize).copied()
}

/// Runs one C entry point: null check, refusal after Fatal, and a panic turned into Fatal.
/// Inlined into every entry point: get/set/doStep run several times per communication
/// step, and a non-inlined guard with its closure cost as much as the work itself.
#[inline(always)]
pub fn guard<M: Model>(ptr: *mut Instance<M>, fname: &str, f: impl FnOnce(&mut Instance<M>) -> Result<Status, Status>) -> Status {
    if ptr.is_null() {
        return Status::Error;
    }
    // SAFETY: a non-null instance pointer is one this library handed out and not yet freed.
    let inst = unsafe { &mut *ptr };
    if inst.core.mode == Mode::Fatal {
        return after_fatal(inst, fname);
    }
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(Ok(s)) | Ok(Err(s)) => s,
        Err(payload) => on_panic(ptr, fname, payload),
    }
}

#[cold]
#[inline(never)]
fn after_fatal<M: Model>(inst: &Instance<M>, fname: &str) -> Status {
    inst.log(Status::Error, "logStatusError", &format!("{fname}: the instance is in Fatal state; only FreeInstance is allowed"));
    Status::Error
}

#[cold]
#[inline(never)]
fn on_panic<M: Model>(ptr: *mut Instance<M>, fname: &str, payload: Box<dyn std::any::Any + Send>) -> Status {
    let msg = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    // SAFETY: as in guard; the closure that panicked no longer holds the reference
    let inst = unsafe { &mut *ptr };
    inst.core.mode = Mode::Fatal;
    inst.log(Status::Fatal, "logStatusFatal", &format!("{fname}: internal error (panic): {msg}"));
    Status::Fatal
}

/// `x` as a slice of f64 when `T` is f64 (the common case needs no conversion buffer).
fn as_f64<T: 'static>(x: &[T]) -> Option<&[f64]> {
    // SAFETY: T is f64, checked through its TypeId
    (std::any::TypeId::of::<T>() == std::any::TypeId::of::<f64>()).then(|| unsafe { std::slice::from_raw_parts(x.as_ptr() as *const f64, x.len()) })
}

fn as_f64_mut<T: 'static>(x: &mut [T]) -> Option<&mut [f64]> {
    // SAFETY: as in as_f64
    (std::any::TypeId::of::<T>() == std::any::TypeId::of::<f64>()).then(|| unsafe { std::slice::from_raw_parts_mut(x.as_mut_ptr() as *mut f64, x.len()) })
}

/// The getters of both standards for any C value type.
#[inline(always)]
pub fn get_values<M: Model, T: Copy + 'static>(i: &mut Instance<M>, fname: &str, ty: Type, vrs: &[u32], out: &mut [T], conv: impl Fn(f64) -> T) -> Result<Status, Status> {
    if let Some(o) = as_f64_mut(out) {
        return i.get(fname, ty, vrs, o).map(|_| Status::Ok);
    }
    with_scratch(out.len(), |tmp| {
        i.get(fname, ty, vrs, tmp)?;
        for (o, x) in out.iter_mut().zip(tmp.iter()) {
            *o = conv(*x);
        }
        Ok(Status::Ok)
    })
}

/// The setters of both standards for any C value type.
#[inline(always)]
pub fn set_values<M: Model, T: Copy + 'static>(i: &mut Instance<M>, fname: &str, ty: Type, vrs: &[u32], vals: &[T], conv: impl Fn(T) -> f64) -> Result<Status, Status> {
    if let Some(v) = as_f64(vals) {
        return i.set(fname, ty, vrs, v).map(|_| Status::Ok);
    }
    with_scratch(vals.len(), |tmp| {
        for (t, &v) in tmp.iter_mut().zip(vals) {
            *t = conv(v);
        }
        i.set(fname, ty, vrs, tmp).map(|_| Status::Ok)
    })
}

/// Runs `f` on a zeroed scratch buffer of `n` values, on the stack when small: the get/set
/// paths run several times per communication step and must not allocate.
pub fn with_scratch<R>(n: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    if n <= 16 {
        let mut buf = [0.0; 16];
        f(&mut buf[..n])
    } else {
        f(&mut vec![0.0; n])
    }
}

/// Catches a panic in functions that return no status (instantiate, free).
pub fn no_panic<T>(default: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(default)
}

/// Copies a C array into a slice, refusing a null pointer with elements.
/// # Safety
/// `p` must be null or point to `n` valid elements.
pub unsafe fn c_slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

/// # Safety
/// `p` must be null or point to `n` valid elements.
pub unsafe fn c_slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

/// Resolves the resource location (`file:` URI in FMI 2.0, a path in FMI 3.0) to a folder.
pub fn resource_dir(loc: &str) -> Option<std::path::PathBuf> {
    let path = if let Some(rest) = loc.strip_prefix("file://") {
        // file:///abs or file://localhost/abs
        let rest = rest.strip_prefix("localhost").unwrap_or(rest);
        percent_decode(rest)
    } else if let Some(rest) = loc.strip_prefix("file:") {
        percent_decode(rest)
    } else {
        loc.to_string()
    };
    let p = std::path::PathBuf::from(path);
    p.is_dir().then_some(p)
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() + 0 && i + 2 <= b.len() - 1 {
            if let Ok(v) = u8::from_str_radix(&s[i + 1..i + 3], 16) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

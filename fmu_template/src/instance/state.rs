//! The standards' state machines: the modes, which calls each allows, and the calls that move
//! an instance between them (initialisation, stepping, events, termination, reset).

use super::{Core, Instance, Interface, Status, TIME_EPS};
use crate::{Causality, Model, ModelError, Variability};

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

/// The modes in which a variable may be set (FMI 2.0 Table "setXXX", FMI 3.0 §2.3.1).
pub(super) fn settable_modes(causality: Causality, variability: Variability, exact_local: bool) -> u16 {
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
pub(super) fn mode_mask(modes: &[Mode]) -> u16 {
    modes.iter().fold(0, |m, &x| m | 1 << x as u16)
}

impl<M: Model> Instance<M> {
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

    pub fn enter_initialization(&mut self, start: f64, stop: Option<f64>) -> Result<(), Status> {
        self.check_mode("EnterInitializationMode", &[Mode::Instantiated])?;
        if !start.is_finite() || stop.is_some_and(|s| s.is_nan() || s < start) {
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
            return Err(self.fail(e.to_string()));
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
        // one range test, false for NaN too (the `!is_finite() || h <= 0.0` form took 10
        // instructions more on every step)
        if !(h > 0.0 && h < f64::INFINITY) {
            return Err(self.fail(format!("communicationStepSize = {h} must be positive and finite")));
        }
        if !(t.abs() < f64::INFINITY && (t - self.core.time).abs() <= TIME_EPS * (1.0 + t.abs())) {
            return Err(self.fail(format!("currentCommunicationPoint = {t} does not match the instance's time {}", self.core.time)));
        }
        // a step reads states and inputs, never outputs: no need to compute them first
        self.prepare_if_needed()?;
        match self.model.do_step(&mut self.core.values, t, h) {
            Ok(()) => {}
            Err(e @ ModelError::Step { .. }) => return Err(self.fail(format!("step from t = {t} with h = {h}: {e}"))),
            Err(e) => return Err(self.fail_model(format!("step from t = {t} with h = {h}: {e}"))),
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
        self.check_mode(
            "Reset",
            &[
                Mode::Instantiated,
                Mode::Configuration,
                Mode::Initialization,
                Mode::Event,
                Mode::ContinuousTime,
                Mode::Step,
                Mode::Terminated,
                Mode::Error,
            ],
        )?;
        let mut values = std::mem::take(&mut self.core.values);
        self.model.info().write_start_values(&mut values.0);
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
                seed.len(),
                out.len(),
                k.len(),
                u.len()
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
}

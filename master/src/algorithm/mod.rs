//! The co-simulation algorithm: any system of FMUs, fixed communication step, Gauss-Seidel
//! along the signal flow (or Jacobi); Model Exchange components are integrated by the master.
//!
//! **Step order.** Components are sorted so that a component whose outputs depend directly on
//! its inputs (declared in its model structure) comes after every component it reads from.
//! At each communication point t_k, for each component in that order, the master reads the
//! outputs its inputs are connected to and sets them; every output it reads is then final for
//! t_k (its component was handled before it, or has no direct feedthrough). Then every
//! component advances to t_k + h: Co-Simulation through `doStep`, Model Exchange by the
//! master's integrator with the inputs held (RK4 with fixed substeps, or adaptive Dopri5 from
//! `ode_solvers`), handling time events inside the step and those at t_k right after the
//! component's inputs are set. Jacobi: every component gets the connection values of the
//! previous point, all advance, then the outputs are read (fmpy.ssp's and libcosim's order).
//!
//! **Replay.** A Co-Simulation component with no connected inputs, whose variables no
//! registered signal reads and on which no registered parameter is set produces the same
//! outputs in every run of a system: nothing a run changes reaches it. The first run that
//! goes to the end records the values its connections carry at each communication point;
//! later runs with the same step and length write those values and skip the component's get
//! and doStep calls (it is still reset and initialised). This assumes the FMU is
//! deterministic, which FMI does not promise: `replay = false` in the system file steps every
//! component every time. Gauss-Seidel only.

mod build;
mod me;
mod replay;
mod schedule;

use crate::import::{FmiError, Fmu, LoadError, Slave, VarType, Variable};
use crate::observer::{Flow, Manipulator, Observer};
use crate::system::{NameError, SpecError};
use schedule::{perform, Op};

/// Times closer than this are the same instant [s] (communication points, time events).
pub const TIME_EPS: f64 = 1e-9;

#[derive(Clone, Copy, Debug)]
enum Start {
    Real(u32, f64),
    Int(u32, i32),
    Bool(u32, bool),
}

struct Component {
    name: String,
    fmu: Fmu,
    slave: Box<dyn Slave>,
    starts: Vec<Start>,
    me: Option<me::Me>,
}

/// A value an observer reads: a connection's (no FMI call) or any variable's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Signal {
    /// the value of connection slot i
    Conn(usize),
    /// read from a component: (component, value reference)
    Var(usize, u32),
}

/// A parameter or input set before each run: (component, value reference, type).
#[derive(Clone, Copy, Debug)]
pub struct Param {
    comp: usize,
    vr: u32,
    ty: VarType,
}

/// A Float64 input a [`Manipulator`] drives.
#[derive(Clone, Copy, Debug)]
pub struct Input {
    comp: usize,
    vr: u32,
}

/// Why a system could not be built, or a name in it not resolved.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Load(#[from] LoadError),
    #[error(transparent)]
    Spec(#[from] SpecError),
    #[error(transparent)]
    Name(#[from] NameError),
    #[error("component '{component}': start value {name} = {value} is not {want}")]
    Start { component: String, name: String, value: String, want: &'static str },
    #[error("component '{component}': {name} is {ty:?}, a type the master does not set")]
    StartType { component: String, name: String, ty: VarType },
    #[error("connection {from} -> {to}: {why}")]
    Connection { from: String, to: String, why: String },
    #[error("{0}")]
    Loop(String),
    #[error("'{name}': no component '{component}'")]
    NoComponent { name: String, component: String },
    #[error("'{0}': expected component.variable")]
    Ambiguous(String),
    #[error("'{name}' is {what}; {why}")]
    Use { name: String, what: String, why: &'static str },
}

/// Why a run stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Fmi(#[from] FmiError),
    #[error("component '{component}': {solver} from t = {t0} s to {t1} s: {why}")]
    Solver { component: String, solver: &'static str, t0: f64, t1: f64, why: String },
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outcome {
    /// communication points observed
    pub points: usize,
    /// an observer stopped the run early
    pub stopped: bool,
}

pub struct System {
    comps: Vec<Component>,
    order: Vec<usize>,
    /// at each communication point: Gauss-Seidel gets, sets and events along the step order
    /// (Jacobi: nothing)
    exchange: Vec<Op>,
    /// then: every component advances (Jacobi: sets, advances, gets)
    step: Vec<Op>,
    buf: Vec<f64>,
    /// (source component, destination component) of each connection slot's connection
    links: Vec<build::Link>,
    /// slot of each connection of the system spec, in its order
    slot: Vec<usize>,
    conn_names: Vec<(String, String)>,
    /// what the master decided on the user's behalf (printed by the CLI)
    pub notes: Vec<String>,
    h: f64,
    samples: usize,
    replay_allowed: bool,
    /// components read by a Var signal or set by a parameter: never replayed
    pinned: Vec<bool>,
    replay: replay::Replay,
}

/// Read and write access to a system at one communication point, for observers and
/// manipulators.
pub struct Point<'a> {
    buf: &'a [f64],
    comps: &'a mut [Component],
}

impl Point<'_> {
    #[inline]
    pub fn read(&mut self, s: Signal) -> Result<f64, FmiError> {
        match s {
            Signal::Conn(i) => Ok(self.buf[i]),
            Signal::Var(c, vr) => {
                let mut o = [0.0];
                self.comps[c].slave.get_real(&[vr], &mut o)?;
                Ok(o[0])
            }
        }
    }

    pub fn set(&mut self, i: Input, v: f64) -> Result<(), FmiError> {
        self.comps[i.comp].slave.set_real(&[i.vr], &[v])
    }
}

impl System {
    /// Opens the FMUs, checks every connection, derives the step order and instantiates.
    pub fn from_spec(spec: &crate::system::SystemSpec) -> Result<System, BuildError> {
        build::build(spec)
    }

    /// Communication step [s].
    pub fn step(&self) -> f64 {
        self.h
    }

    /// Communication steps in a run.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Sets the length of later runs in communication steps (a recording for replay is kept
    /// per length).
    pub fn set_samples(&mut self, n: usize) {
        self.samples = n;
    }

    /// The component names in step order.
    pub fn order(&self) -> Vec<&str> {
        self.order.iter().map(|&i| self.comps[i].name.as_str()).collect()
    }

    /// Looks up "component.variable" (or "variable" for a one-component system): its
    /// component and its model-description entry.
    pub fn variable(&self, name: &str) -> Result<(usize, &Variable), BuildError> {
        let named = crate::system::split(name).ok().and_then(|(c, v)| self.comps.iter().position(|x| x.name == c).map(|i| (i, v)));
        let (ci, var) = match named {
            Some(found) => found,
            None if self.comps.len() == 1 => (0, name),
            None => return Err(BuildError::Ambiguous(name.into())),
        };
        Ok((ci, self.comps[ci].fmu.var(var)?))
    }

    /// A signal for observers: a connection end ("component.variable" as the system file
    /// names it, no FMI call to read) or any Float64 variable (one get per read, and its
    /// component is never replayed).
    pub fn signal(&mut self, name: &str) -> Result<Signal, BuildError> {
        if let Some(i) = self.conn_names.iter().position(|(f, t)| f == name || t == name) {
            return Ok(Signal::Conn(self.slot[i]));
        }
        let (ci, v) = self.variable(name)?;
        if v.ty != VarType::Float64 || v.size != 1 {
            let what = format!("a {:?} variable of {} elements", v.ty, v.size);
            return Err(BuildError::Use { name: name.into(), what, why: "signals are scalar Float64 variables" });
        }
        let vr = v.vr;
        self.pin(ci);
        Ok(Signal::Var(ci, vr))
    }

    /// A parameter (or input) set before each run, after the system's start values.
    pub fn parameter(&mut self, name: &str) -> Result<Param, BuildError> {
        let (comp, v) = self.variable(name)?;
        if !matches!(v.ty, VarType::Float64 | VarType::Int32 | VarType::Boolean) || v.size != 1 {
            let what = format!("{:?}", v.ty);
            return Err(BuildError::Use { name: name.into(), what, why: "parameters are scalar Float64, Int32 or Boolean" });
        }
        let p = Param { comp, vr: v.vr, ty: v.ty };
        self.pin(comp);
        Ok(p)
    }

    /// A Float64 input to drive from a manipulator.
    pub fn input(&mut self, name: &str) -> Result<Input, BuildError> {
        let (comp, v) = self.variable(name)?;
        if v.ty != VarType::Float64 {
            let what = format!("{:?}", v.ty);
            return Err(BuildError::Use { name: name.into(), what, why: "only Float64 inputs can be driven from a table" });
        }
        let i = Input { comp, vr: v.vr };
        self.pin(comp);
        Ok(i)
    }

    /// Every scalar Float64 output of every component, as "component.variable" signals.
    pub fn outputs(&mut self) -> Vec<(String, Signal)> {
        let mut out = vec![];
        for ci in 0..self.comps.len() {
            let c = &self.comps[ci];
            let vars = c.fmu.md.variables.iter().filter(|v| v.causality == crate::import::Causality::Output);
            for v in vars.filter(|v| v.ty == VarType::Float64 && v.size == 1) {
                out.push((format!("{}.{}", c.name, v.name), Signal::Var(ci, v.vr)));
            }
            self.pin(ci);
        }
        out
    }

    fn pin(&mut self, ci: usize) {
        if !self.pinned[ci] {
            self.pinned[ci] = true;
            self.replay = replay::plan(self);
        }
    }

    /// The components the next run replays instead of stepping (empty until one run has
    /// gone to the end; see the module documentation).
    pub fn replayed(&self) -> Vec<&str> {
        let ready = self.replay_ready();
        self.comps.iter().zip(&self.replay.sources).filter(|(_, &r)| r && ready).map(|(c, _)| c.name.as_str()).collect()
    }

    fn replay_ready(&self) -> bool {
        self.replay.valid == Some(self.replay_key())
    }

    fn replay_key(&self) -> (u64, usize) {
        (self.h.to_bits(), self.samples)
    }

    /// FMI calls the master makes per communication step of a run (gets, sets and doSteps;
    /// Model Exchange components count their integrator's calls as none).
    pub fn calls_per_step(&self) -> usize {
        let replaying = self.replay_ready();
        let skip = |c: usize| replaying && self.replay.sources[c];
        self.exchange
            .iter()
            .chain(&self.step)
            .filter(|op| match op {
                Op::Get { comp, .. } => !skip(*comp),
                Op::Set { .. } => true,
                Op::Events { .. } => false,
                Op::Advance { comp } => self.comps[*comp].me.is_none() && !skip(*comp),
            })
            .count()
    }

    /// One get of nothing from component `comp`: the cost of an FMI call itself.
    pub fn empty_call(&mut self, comp: usize) -> Result<(), FmiError> {
        self.comps[comp].slave.get_real(&[], &mut [])
    }

    /// Reset, start values, `params`, initialisation with initial values propagated along the
    /// step order.
    fn initialize(&mut self, params: &[(Param, f64)]) -> Result<(), SimError> {
        let stop = Some(self.samples as f64 * self.h);
        for c in &mut self.comps {
            c.slave.reset()?;
            for s in &c.starts {
                match *s {
                    Start::Real(vr, v) => c.slave.set_real(&[vr], &[v])?,
                    Start::Int(vr, v) => c.slave.set_int(&[vr], &[v])?,
                    Start::Bool(vr, v) => c.slave.set_bool(&[vr], &[v])?,
                }
            }
        }
        for &(p, v) in params {
            let s = &mut self.comps[p.comp].slave;
            match p.ty {
                VarType::Int32 => s.set_int(&[p.vr], &[v as i32])?,
                VarType::Boolean => s.set_bool(&[p.vr], &[v != 0.0])?,
                _ => s.set_real(&[p.vr], &[v])?,
            }
        }
        for c in &mut self.comps {
            c.slave.enter_init(0.0, stop, None)?;
        }
        // Jacobi: the connections carry zeros into the first step, as in fmpy.ssp
        self.buf.fill(0.0);
        perform(&self.exchange, &mut self.comps, &mut self.buf, None, 0.0, self.h, true)?;
        for c in &mut self.comps {
            c.slave.exit_init()?;
            if let Some(m) = c.me.as_mut() {
                m.next_event = me::event_iteration(c.slave.as_mut())?;
                c.slave.enter_continuous_time_mode()?;
                c.slave.get_states(&mut m.x)?;
            }
        }
        Ok(())
    }

    /// One run from t = 0: reset, start values, `params`, initialisation, then at every
    /// communication point the manipulator, the exchange, the observer and the step. With
    /// `end_point` the observer also sees the stop time (no step after it).
    pub fn simulate<O: Observer>(
        &mut self,
        params: &[(Param, f64)],
        mut inputs: Option<&mut dyn Manipulator>,
        obs: &mut O,
        end_point: bool,
    ) -> Result<Outcome, SimError> {
        self.initialize(params)?;
        let last = if end_point { self.samples } else { self.samples - 1 };
        let w = self.replay.conns.len();
        let replaying = self.replay_ready() && self.replay.table.len() >= (last + 1) * w;
        let recording = !replaying && w > 0;
        if recording {
            self.replay.valid = None;
            self.replay.table.clear();
        }
        let skip = replaying.then_some(&self.replay.sources[..]);
        let mut out = Outcome { points: 0, stopped: false };
        for k in 0..=last {
            let t = k as f64 * self.h;
            if let Some(m) = inputs.as_deref_mut() {
                m.manipulate(k, t, &mut Point { buf: &self.buf, comps: &mut self.comps })?;
            }
            if replaying {
                for (&c, &v) in self.replay.conns.iter().zip(&self.replay.table[k * w..(k + 1) * w]) {
                    self.buf[c] = v;
                }
            }
            perform(&self.exchange, &mut self.comps, &mut self.buf, skip, t, self.h, false)?;
            if recording {
                self.replay.table.extend(self.replay.conns.iter().map(|&c| self.buf[c]));
            }
            out.points += 1;
            if obs.observe(k, t, &mut Point { buf: &self.buf, comps: &mut self.comps })? == Flow::Stop {
                out.stopped = true;
                break;
            }
            if k < self.samples {
                perform(&self.step, &mut self.comps, &mut self.buf, skip, t, self.h, false)?;
            }
        }
        if recording && !out.stopped {
            self.replay.valid = Some(self.replay_key());
        }
        Ok(out)
    }
}

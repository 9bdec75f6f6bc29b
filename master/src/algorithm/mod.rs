//! The co-simulation algorithm: any system of FMUs, fixed communication step, Gauss-Seidel
//! along the signal flow (or Jacobi); Model Exchange components are integrated by the master.
//!
//! **Step order.** Components are sorted so that a component whose outputs depend directly on
//! its inputs (declared in its model structure) comes after every component it reads from.
//! At each communication point t_k, for each component in that order, the master reads the
//! outputs its inputs are connected to and sets them; every output it reads is then final for
//! t_k (its component was handled before it, or has no direct feedthrough). Then every
//! component advances to t_k + h: Co-Simulation through `doStep`, Model Exchange by the
//! master's integrator with the inputs held (`me.rs`: RK4, Dopri5 or Rosenbrock, with time,
//! state and step events), an event at t_k handled right after the component's inputs are
//! set. Jacobi: every component gets the connection values of the previous point, all
//! advance, then the outputs are read (fmpy.ssp's and libcosim's order).
//!
//! **Time.** A run goes from the system's start to its stop time in steps of `step`; when the
//! span is not a whole number of steps the last one is shortened, so the last point is the
//! stop time exactly. The system's tolerance, when it has one, goes to every FMU. A
//! component that asks to terminate (CS `terminate`, ME `terminateSimulation`) ends the run.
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
mod grid;
pub(crate) mod me;
mod replay;
mod schedule;
mod step;

pub use me::{EVENT_TIME_TOL, MAX_EVENT_ITERATIONS};

use crate::import::{Causality, FmiError, Fmu, LoadError, Slave, Value, VarType, Variable};
use crate::system::{NameError, SpecError};
use grid::Grid;
use schedule::Op;

/// Times closer than this are the same instant [s] (communication points, time events).
pub const TIME_EPS: f64 = 1e-9;

/// A start value: every element of variable `vr`, set before initialisation; structural
/// parameters first, in configuration mode.
#[derive(Clone, Debug)]
struct Start {
    vr: u32,
    ty: VarType,
    values: Vec<Value>,
    structural: bool,
}

struct Component {
    name: String,
    fmu: Fmu,
    slave: Box<dyn Slave>,
    /// the interface it was instantiated for (a fresh instance, when Reset fails, gets it too)
    kind: crate::import::Kind,
    /// a run has started on this instance: the next one resets it first. A freshly
    /// instantiated FMU is not reset (FMI 2.0 §2.1.6 allows fmi2Reset only after
    /// initialisation; AMESim refuses it before, a JModelica FMU frees its logger in it).
    used: bool,
    /// its Reset failed once: every later run gets a fresh instance instead
    reset_fails: bool,
    starts: Vec<Start>,
    me: Option<me::Me>,
    /// the component asked to end the simulation
    terminated: bool,
    /// ... during a step it did not complete
    short: bool,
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

/// An input a [`Manipulator`](crate::observer::Manipulator) drives (numbers and Booleans).
#[derive(Clone, Copy, Debug)]
pub struct Input {
    comp: usize,
    vr: u32,
    ty: VarType,
}

/// A recorded variable of any type: every element of `vr`, `names` one per element.
#[derive(Clone, Debug)]
pub struct Column {
    pub names: Vec<String>,
    comp: usize,
    vr: u32,
    ty: VarType,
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
    #[error(transparent)]
    Value(#[from] crate::import::value::ValueError),
    #[error("{archive}, component '{component}': {why}")]
    InArchive { archive: std::path::PathBuf, component: String, why: String },
}

/// Why a run stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Fmi(#[from] FmiError),
    #[error("component '{component}': {solver} from t = {t0} s to {t1} s: {why}")]
    Solver { component: String, solver: &'static str, t0: f64, t1: f64, why: String },
    #[error("component '{component}': the event iteration at t = {t} s did not converge in {iterations} updates of the discrete states")]
    EventIteration { component: String, t: f64, iterations: usize },
    #[error("component '{component}': its Reset failed ({reset}), and so did a fresh instance: {source}")]
    Reinstantiate { component: String, reset: String, source: LoadError },
    /// `slot` is the connection's place in the master's buffer; `from` and `to` name it once
    /// the system has looked it up
    #[error("{from} is {value} at t = {t} s: it diverged or failed there ({to}, which it feeds, refused the value: {refused})")]
    NotFinite { slot: usize, from: String, to: String, value: f64, t: f64, refused: FmiError },
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outcome {
    /// communication points observed
    pub points: usize,
    /// an observer stopped the run early
    pub stopped: bool,
    /// a component asked to end the simulation
    pub terminated: bool,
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
    grid: Grid,
    tolerance: Option<f64>,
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

    /// Sets input `i` to `v` (rounded to its type: whole numbers, Booleans from 0 / not 0).
    pub fn set(&mut self, i: Input, v: f64) -> Result<(), FmiError> {
        let s = &mut self.comps[i.comp].slave;
        if i.ty == VarType::Float64 {
            return s.set_real(&[i.vr], &[v]);
        }
        let value = Value::from_f64(i.ty, v).map_err(|e| crate::import::arguments(s.name(), "set input", e.to_string()))?;
        s.set_typed(i.ty, &[i.vr], &[value])
    }

    /// Every element of a recorded column.
    pub fn read_column(&mut self, c: &Column) -> Result<Vec<Value>, FmiError> {
        self.comps[c.comp].slave.get_typed(c.ty, &[c.vr], c.names.len())
    }

    /// The rows recorded at events since the last point ([`System::record_events`]): time and
    /// every element of every column, in the columns' order.
    pub fn event_rows(&mut self) -> Vec<(f64, Vec<Value>)> {
        self.comps.iter_mut().filter_map(|c| c.me.as_mut()?.tap.as_mut()).flat_map(|t| std::mem::take(&mut t.rows)).collect()
    }
}

impl System {
    /// Opens the FMUs, checks every connection, derives the step order and instantiates.
    pub fn from_spec(spec: &crate::system::SystemSpec) -> Result<System, BuildError> {
        build::build(spec)
    }

    /// Communication step [s].
    pub fn step(&self) -> f64 {
        self.grid.h
    }

    /// Communication steps in a run.
    pub fn samples(&self) -> usize {
        self.grid.n
    }

    /// Sets the length of later runs to `n` steps from the start (a recording for replay is
    /// kept per length).
    pub fn set_samples(&mut self, n: usize) {
        self.grid = Grid::new(self.grid.start, self.grid.start + n as f64 * self.grid.h, self.grid.h);
    }

    /// Start and stop time of a run [s].
    pub fn span(&self) -> (f64, f64) {
        (self.grid.start, self.grid.stop)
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

    /// A scalar input of a number or Boolean type to drive from a manipulator.
    pub fn input(&mut self, name: &str) -> Result<Input, BuildError> {
        let (comp, v) = self.variable(name)?;
        if !v.ty.is_numeric() || v.size != 1 {
            let what = format!("a {:?} variable of {} elements", v.ty, v.size);
            return Err(BuildError::Use { name: name.into(), what, why: "a table drives scalar numbers and Booleans" });
        }
        let i = Input { comp, vr: v.vr, ty: v.ty };
        self.pin(comp);
        Ok(i)
    }

    /// Every scalar Float64 output of every component, as "component.variable" signals.
    pub fn outputs(&mut self) -> Vec<(String, Signal)> {
        let mut out = vec![];
        for ci in 0..self.comps.len() {
            let c = &self.comps[ci];
            let vars = c.fmu.md.variables.iter().filter(|v| v.causality == Causality::Output);
            for v in vars.filter(|v| v.ty == VarType::Float64 && v.size == 1) {
                out.push((format!("{}.{}", c.name, v.name), Signal::Var(ci, v.vr)));
            }
            self.pin(ci);
        }
        out
    }

    /// Columns to record: the variables named (any causality; "component.variable", or the
    /// name alone in a one-component system), else every output of a number or Boolean type
    /// of every component (Strings and Binaries are named in `notes`). Arrays give a column
    /// per element, `A[1,2]`, sized by the structural parameters' start values.
    pub fn columns(&mut self, names: Option<&[String]>) -> Result<Vec<Column>, BuildError> {
        let single = self.comps.len() == 1;
        let mut out = vec![];
        let mut skipped = vec![];
        let wanted: Vec<(usize, u32, String)> = match names {
            Some(list) => list.iter().map(|n| self.variable(n).map(|(ci, v)| (ci, v.vr, v.name.clone()))).collect::<Result<_, _>>()?,
            None => (0..self.comps.len()).flat_map(|ci| self.default_columns(ci)).collect(),
        };
        for (ci, _, vname) in wanted {
            let c = &self.comps[ci];
            let v = c.fmu.var(&vname)?;
            if names.is_none() && !v.ty.is_numeric() {
                skipped.push(format!("{}.{} ({:?})", c.name, v.name, v.ty));
                continue;
            }
            let dims = c.fmu.md.dims_of(v, &|vr| structural_size(&c.starts, vr));
            let prefix = if single { String::new() } else { format!("{}.", c.name) };
            let names = v.element_names(&dims).into_iter().map(|n| format!("{prefix}{n}")).collect();
            out.push(Column { names, comp: ci, vr: v.vr, ty: v.ty });
        }
        if !skipped.is_empty() {
            self.notes.push(format!(
                "note: not recorded (not numbers; name them with --output-variables to record them): {}",
                skipped.join(", ")
            ));
        }
        for ci in out.iter().map(|c| c.comp).collect::<Vec<_>>() {
            self.pin(ci);
        }
        Ok(out)
    }

    /// What a component records by default: its outputs, else (as FMPy does) its continuous
    /// states, said in a note: an FMU without outputs (a Dymola pendulum) is still seen.
    fn default_columns(&mut self, ci: usize) -> Vec<(usize, u32, String)> {
        let md = &self.comps[ci].fmu.md;
        let outputs: Vec<(usize, u32, String)> =
            md.variables.iter().filter(|v| v.causality == Causality::Output).map(|v| (ci, v.vr, v.name.clone())).collect();
        if !outputs.is_empty() {
            return outputs;
        }
        let states: Vec<(usize, u32, String)> = md.states().into_iter().map(|(v, _)| (ci, v.vr, v.name.clone())).collect();
        if !states.is_empty() {
            let names: Vec<&str> = states.iter().map(|(_, _, n)| n.as_str()).collect();
            self.notes.push(format!(
                "note: {} has no outputs: its continuous states are recorded instead ({}; name others with --output-variables)",
                self.comps[ci].name,
                names.join(", ")
            ));
        } else {
            // FMI 1.0 has no model structure, and a 2.0 or 3.0 FMU may have no states
            self.notes.push(format!(
                "note: {} has no outputs and its model description names no continuous states: only time is recorded (name variables with --output-variables)",
                self.comps[ci].name
            ));
        }
        states
    }

    /// Records `columns` before and after every event too (FMPy's `record_events`): for a
    /// Model Exchange FMU run alone, whose columns are all its own (in a system, the other
    /// components do not stand at an event inside a step). False when it does not apply.
    pub fn record_events(&mut self, columns: &[Column]) -> bool {
        let [c] = &mut self.comps[..] else { return false };
        let Some(me) = c.me.as_mut() else { return false };
        me.tap = Some(me::Tap { cols: columns.iter().map(|k| (k.ty, k.vr, k.names.len())).collect(), rows: vec![] });
        true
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
        (self.grid.h.to_bits(), self.grid.n)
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
}

/// A structural parameter's value among a component's start values, as a size.
fn structural_size(starts: &[Start], vr: u32) -> Option<usize> {
    let s = starts.iter().find(|s| s.vr == vr && s.structural)?;
    s.values.first()?.as_f64().map(|x| x as usize)
}

//! The master: any system of FMUs, fixed communication step, Gauss-Seidel along the signal
//! flow; Model Exchange components are integrated by the master.
//!
//! **Step order.** Components are sorted so that a component whose outputs depend directly on
//! its inputs (declared in its model structure) comes after every component it reads from.
//! At each communication point t_k, for each component in that order, the master reads the
//! outputs its inputs are connected to and sets them; every output it reads is then final for
//! t_k (its component was handled before it, or has no direct feedthrough). Then every
//! component advances to t_k + h: Co-Simulation through `doStep`, Model Exchange by the
//! master's integrator with the inputs held (RK4 with fixed substeps, or adaptive Dopri5 from
//! `ode_solvers`), handling time events inside the step and those at t_k right after the
//! component's inputs are set. For the default system the order is road, controller, plant,
//! which reproduces the reference equations exactly.
//!
//! **Replay.** A Co-Simulation component with no connected inputs, whose variables no probe
//! reads and which is not the design component (the road) produces the same outputs in every
//! evaluation of a system: nothing an evaluation changes reaches it. The first evaluation
//! that runs to the end records the values its connections carry at each communication
//! point; later evaluations with the same step and length write those values and skip the
//! component's get and doStep calls (it is still reset and initialised). This assumes the
//! FMU is deterministic, which FMI does not promise: `replay = false` in the system file
//! steps every component every time. Gauss-Seidel only; `run_table` never replays.

use crate::fmu::{EventUpdate, FmiError, Fmu, Kind, LoadError, Slave, VarType};
use crate::native::{Accum, Trace, DIVERGENCE_MM_S2};
use crate::system::{split, ComponentSpec, SystemSpec};
use std::cell::RefCell;
use suspension_models::{Design, DESIGN_KEYS};

const TIME_EPS: f64 = 1e-9;

#[derive(Clone, Copy, Debug)]
enum Start {
    Real(u32, f64),
    Int(u32, i32),
    Bool(u32, bool),
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Solver {
    Rk4(usize),
    Dopri5(f64),
}

struct Me {
    x: Vec<f64>,
    next_event: Option<f64>,
    solver: Solver,
}

struct Component {
    name: String,
    _fmu: Fmu,
    slave: Box<dyn Slave>,
    starts: Vec<Start>,
    me: Option<Me>,
}

/// One thing the master does at a communication point. The connection values live in
/// `System::buf`, one slot per connection, the slots a `Get` fills side by side.
enum Op {
    /// outputs `vrs` of `comp` into `buf[at..at + vrs.len()]`
    Get { comp: usize, vrs: Vec<u32>, at: usize },
    /// inputs `vrs` of `comp` from the slots `from`
    Set { comp: usize, vrs: Vec<u32>, from: Vec<usize> },
    /// time events of a Model Exchange `comp` due at t (not during initialisation)
    Events { comp: usize },
    /// `comp` from t to t + h
    Advance { comp: usize },
}

#[derive(Clone, Copy, Debug)]
enum Probe {
    /// the value of connection i
    Conn(usize),
    /// read from a component
    Var(usize, u32),
}

#[derive(Clone, Copy, Debug)]
struct EvalProbes {
    z: Probe,
    zddot: Probe,
    u: [Probe; 4],
    d: [Probe; 4],
}

#[derive(Debug)]
pub enum EvalError {
    Fmi(FmiError),
    Solver(String),
}

impl std::fmt::Display for EvalError {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            EvalError::Fmi(e) => write!(f, "{e}"),
            EvalError::Solver(e) => f.write_str(e),
        }
    }
}

impl From<FmiError> for EvalError {
    fn from(e: FmiError) -> Self {
        EvalError::Fmi(e)
    }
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
    /// the signals an evaluation reads (None when the system lacks them)
    eval_probes: Option<EvalProbes>,
    eval_missing: String,
    /// every output of every component, for `run_table`
    outputs: Vec<(String, usize, u32)>,
    /// what the master decided on the user's behalf (printed by the CLI)
    pub notes: Vec<String>,
    design: Option<(usize, Vec<(u32, VarType)>)>,
    pub h: f64,
    pub samples: usize,
    replay: Replay,
}

/// Recorded outputs of the input-free components (see the module documentation).
#[derive(Default)]
struct Replay {
    /// the components replayed
    sources: Vec<bool>,
    /// connections they feed, in recording order
    conns: Vec<usize>,
    /// `conns.len()` values per communication point
    table: Vec<f64>,
    /// (step bits, samples) of a complete recording
    valid: Option<(u64, usize)>,
}

/// The closed loop of the paper: the default system.
pub type ClosedLoop = System;

fn start_values(fmu: &Fmu, c: &ComponentSpec) -> Result<Vec<Start>, LoadError> {
    let mut out = vec![];
    for (name, val) in &c.start {
        let v = fmu.var(name)?;
        let bad = |want: &str| LoadError(format!("component '{}': start value {name} = {val} is not {want}", c.name));
        out.push(match v.ty {
            VarType::Real => Start::Real(v.vr, val.as_float().or(val.as_integer().map(|i| i as f64)).ok_or_else(|| bad("a number"))?),
            VarType::Integer => Start::Int(v.vr, val.as_integer().and_then(|i| i32::try_from(i).ok()).ok_or_else(|| bad("a 32-bit integer"))?),
            VarType::Boolean => Start::Bool(v.vr, val.as_bool().ok_or_else(|| bad("true or false"))?),
            _ => return Err(LoadError(format!("component '{}': {name} has a type the master does not set", c.name))),
        });
    }
    Ok(out)
}

impl System {
    /// Opens the FMUs, checks every connection, derives the step order and instantiates.
    pub fn from_spec(spec: &SystemSpec) -> Result<System, LoadError> {
        let mut comps = vec![];
        for c in &spec.components {
            let fmu = Fmu::open(spec.fmu_path(c))?;
            let kind = if c.interface == "me" { Kind::ModelExchange } else { Kind::CoSimulation };
            let starts = start_values(&fmu, c)?;
            let slave = fmu.instantiate(&c.name, kind, false)?;
            let me = (kind == Kind::ModelExchange).then(|| Me {
                x: vec![0.0; fmu.md.n_states],
                next_event: None,
                solver: if c.solver == "dopri5" { Solver::Dopri5(c.tolerance) } else { Solver::Rk4(c.substeps) },
            });
            comps.push(Component { name: c.name.clone(), _fmu: fmu, slave, starts, me });
        }
        let idx = |name: &str| comps.iter().position(|c| c.name == name).unwrap();
        // resolve and check the connections
        let mut conns = vec![];
        for conn in &spec.connections {
            let (sc, sv) = split(&conn.from).map_err(LoadError)?;
            let (dc, dv) = split(&conn.to).map_err(LoadError)?;
            let (si, di) = (idx(sc), idx(dc));
            let s = comps[si]._fmu.var(sv)?;
            let d = comps[di]._fmu.var(dv)?;
            let ends = format!("connection {} -> {}", conn.from, conn.to);
            if s.causality != "output" {
                return Err(LoadError(format!("{ends}: '{}' is {}, not an output", conn.from, s.causality)));
            }
            if d.causality != "input" {
                return Err(LoadError(format!("{ends}: '{}' is {}, not an input", conn.to, d.causality)));
            }
            if s.ty != d.ty {
                return Err(LoadError(format!("{ends}: type mismatch, {:?} -> {:?}", s.ty, d.ty)));
            }
            if s.ty != VarType::Real {
                return Err(LoadError(format!("{ends}: only Real (Float64) connections are supported, this one is {:?}", s.ty)));
            }
            if let (Some(a), Some(b)) = (&s.unit, &d.unit) {
                if a != b {
                    return Err(LoadError(format!("{ends}: unit mismatch, '{}' is in {a} but '{}' is in {b}", conn.from, conn.to)));
                }
            }
            let feed = comps[si]._fmu.md.feedthrough(s.vr);
            conns.push((si, s.vr, di, d.vr, feed));
        }
        // declared feedthrough orders the components; undeclared feedthrough too, unless that
        // makes a cycle, in which case those edges are dropped and the master says so
        let strict: Vec<_> = conns.iter().map(|&(a, b, c, d, f)| (a, b, c, d, f.unwrap_or(true))).collect();
        let mut notes = vec![];
        let order = match step_order(&comps, &strict) {
            Ok(o) => o,
            Err(e) => {
                let weak: Vec<String> = conns.iter().filter(|c| c.4.is_none()).map(|c| comps[c.0].name.clone()).collect();
                let relaxed: Vec<_> = conns.iter().map(|&(a, b, c, d, f)| (a, b, c, d, f.unwrap_or(false))).collect();
                match step_order(&comps, &relaxed) {
                    Ok(o) if !weak.is_empty() => {
                        let mut w = weak;
                        w.sort();
                        w.dedup();
                        notes.push(format!(
                            "note: {} declare(s) no output dependencies; treated as without direct feedthrough to break the loop (outputs are read at the communication point, before the inputs of that instant)",
                            w.join(", ")
                        ));
                        o
                    }
                    _ => return Err(e),
                }
            }
        };
        let conns = strict;
        let (exchange, step, slot) = schedule(&comps, &order, &conns, spec.order == "jacobi");
        let probe = |name: &str| -> Result<Probe, LoadError> {
            if let Some(i) = spec.connections.iter().position(|c| c.from == name || c.to == name) {
                return Ok(Probe::Conn(slot[i]));
            }
            let (c, v) = split(name).map_err(|e| LoadError(format!("probe: {e}")))?;
            let ci = comps.iter().position(|x| x.name == c).ok_or_else(|| LoadError(format!("probe '{name}': no component '{c}'")))?;
            Ok(Probe::Var(ci, comps[ci]._fmu.var(v)?.vr))
        };
        let p = &spec.probes;
        let eval = || -> Result<EvalProbes, LoadError> {
            let (z, zddot) = (probe(&p.z)?, probe(&p.zddot)?);
            let mut u = [Probe::Conn(0); 4];
            let mut d = [Probe::Conn(0); 4];
            for i in 0..4 {
                u[i] = probe(&p.u[i])?;
                d[i] = probe(&p.d[i])?;
            }
            Ok(EvalProbes { z, zddot, u, d })
        };
        let (eval_probes, eval_missing) = match eval() {
            Ok(e) => (Some(e), String::new()),
            Err(e) => (None, e.to_string()),
        };
        let mut outputs = vec![];
        for (ci, c) in comps.iter().enumerate() {
            for v in c._fmu.md.variables.iter().filter(|v| v.causality == "output" && v.ty == VarType::Real && v.size == 1) {
                outputs.push((format!("{}.{}", c.name, v.name), ci, v.vr));
            }
        }
        let design = match comps.iter().position(|c| c.name == spec.design) {
            Some(ci) => {
                let mut keys = vec![];
                for k in DESIGN_KEYS {
                    let v = comps[ci]._fmu.var(k)?;
                    keys.push((v.vr, v.ty));
                }
                Some((ci, keys))
            }
            None => None,
        };
        let replay = replay_plan(spec, &comps, &conns, &slot, eval_probes.as_ref(), design.as_ref().map(|d| d.0));
        Ok(System {
            buf: vec![0.0; conns.len()],
            comps,
            order,
            exchange,
            step,
            eval_probes,
            eval_missing,
            outputs,
            notes,
            design,
            h: spec.step,
            samples: (spec.stop / spec.step).round() as usize,
            replay,
        })
    }

    /// The components the next evaluation replays instead of stepping (empty until one
    /// evaluation has run to the end; see the module documentation).
    pub fn replayed(&self) -> Vec<&str> {
        let ready = self.replay_ready();
        self.comps.iter().zip(&self.replay.sources).filter(|(_, &r)| r && ready).map(|(c, _)| c.name.as_str()).collect()
    }

    /// A complete recording for this step and length exists.
    fn replay_ready(&self) -> bool {
        self.replay.valid == Some(self.replay_key())
    }

    fn replay_key(&self) -> (u64, usize) {
        (self.h.to_bits(), self.samples)
    }

    /// FMI calls the master makes per communication step of an evaluation (gets, sets and
    /// doSteps; Model Exchange components count their integrator's calls as none).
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

    /// The component names in step order.
    pub fn order(&self) -> Vec<&str> {
        self.order.iter().map(|&i| self.comps[i].name.as_str()).collect()
    }

    fn set_design(&mut self, d: &Design) -> Result<(), FmiError> {
        let Some((ci, keys)) = &self.design else { return Ok(()) };
        let vals = d.to_vec();
        let s = &mut self.comps[*ci].slave;
        for (i, &(vr, ty)) in keys.iter().enumerate() {
            match ty {
                VarType::Integer => s.set_int(&[vr], &[vals[i] as i32])?,
                VarType::Boolean => s.set_bool(&[vr], &[vals[i] != 0.0])?,
                _ => s.set_real(&[vr], &[vals[i]])?,
            }
        }
        Ok(())
    }

    fn read(&mut self, p: Probe) -> Result<f64, FmiError> {
        match p {
            Probe::Conn(i) => Ok(self.buf[i]),
            Probe::Var(c, vr) => {
                let mut o = [0.0];
                self.comps[c].slave.get_real(&[vr], &mut o)?;
                Ok(o[0])
            }
        }
    }

    /// Reset, start values, the design (if any), initialisation with initial values
    /// propagated along the step order.
    fn initialize(&mut self, design: Option<&Design>, extra: &[(usize, u32, f64)]) -> Result<(), EvalError> {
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
        for &(ci, vr, v) in extra {
            self.comps[ci].slave.set_real(&[vr], &[v])?;
        }
        if let Some(d) = design {
            self.set_design(d)?;
        }
        for c in &mut self.comps {
            c.slave.enter_init(0.0, stop, None)?;
        }
        // Jacobi: the connections carry zeros into the first step, as in fmpy.ssp
        self.buf.fill(0.0);
        perform(&self.exchange, &mut self.comps, &mut self.buf, None, 0.0, self.h, true)?;
        for c in &mut self.comps {
            c.slave.exit_init()?;
            if let Some(me) = c.me.as_mut() {
                me.next_event = event_iteration(c.slave.as_mut())?;
                c.slave.enter_continuous_time_mode()?;
                c.slave.get_states(&mut me.x)?;
            }
        }
        Ok(())
    }

    /// The communication point t: the exchange ops (replayed components skipped).
    fn exchange(&mut self, t: f64, replaying: bool) -> Result<(), EvalError> {
        let skip = replaying.then_some(&self.replay.sources[..]);
        perform(&self.exchange, &mut self.comps, &mut self.buf, skip, t, self.h, false)
    }

    /// Every component from t to t + h (Jacobi: with the exchange around it).
    fn advance(&mut self, t: f64, replaying: bool) -> Result<(), EvalError> {
        let skip = replaying.then_some(&self.replay.sources[..]);
        perform(&self.step, &mut self.comps, &mut self.buf, skip, t, self.h, false)
    }

    /// One evaluation from t = 0: reset, start values, design, initialisation, stepping.
    pub fn run(&mut self, design: &Design, record: bool) -> Result<Trace, EvalError> {
        let Some(p) = self.eval_probes else {
            return Err(EvalError::Solver(format!("this system cannot be evaluated: {}", self.eval_missing)));
        };
        self.initialize(Some(design), &[])?;
        let replaying = self.replay_ready();
        // replay_plan leaves nothing to record under Jacobi
        let recording = !replaying && !self.replay.conns.is_empty();
        if recording {
            self.replay.valid = None;
            self.replay.table.clear();
        }
        let w = self.replay.conns.len();
        let mut tr = Trace { ts: self.h, ..Default::default() };
        let mut acc = Accum::default();
        let (mut u, mut d) = ([0.0; 4], [0.0; 4]);
        for k in 0..self.samples {
            let t = k as f64 * self.h;
            if replaying {
                for (&c, &v) in self.replay.conns.iter().zip(&self.replay.table[k * w..(k + 1) * w]) {
                    self.buf[c] = v;
                }
            }
            self.exchange(t, replaying)?;
            if recording {
                self.replay.table.extend(self.replay.conns.iter().map(|&c| self.buf[c]));
            }
            let a = self.read(p.zddot)?;
            for i in 0..4 {
                u[i] = self.read(p.u[i])?;
                d[i] = self.read(p.d[i])?;
            }
            acc.add(a, &u, &d);
            if record {
                tr.zddot.push(a);
                let z = self.read(p.z)?;
                tr.z.push(z);
                for i in 0..4 {
                    tr.u[i].push(u[i]);
                    tr.d[i].push(d[i]);
                }
                tr.f_sat[0].push(u[0] - d[0]);
                tr.f_sat[1].push(u[2] - d[2]);
            }
            if !a.is_finite() || a.abs() > DIVERGENCE_MM_S2 {
                tr.unstable_at = Some(k);
                break;
            }
            self.advance(t, replaying)?;
        }
        if recording && tr.unstable_at.is_none() {
            self.replay.valid = Some(self.replay_key());
        }
        tr.metrics = acc.metrics(self.samples, tr.unstable_at.is_some());
        Ok(tr)
    }

    /// Looks up "component.variable" (or "variable" for a one-component system): its
    /// component and its model-description entry.
    pub fn variable(&self, name: &str) -> Result<(usize, &crate::fmu::md::Variable), String> {
        let (ci, var) = match split(name) {
            Ok((c, v)) if self.comps.iter().any(|x| x.name == c) => (self.comps.iter().position(|x| x.name == c).unwrap(), v),
            _ if self.comps.len() == 1 => (0, name),
            _ => return Err(format!("'{name}': expected component.variable")),
        };
        Ok((ci, self.comps[ci]._fmu.var(var).map_err(|e| e.to_string())?))
    }

    /// [`System::variable`] for a Real variable to drive: (component, value reference).
    pub fn resolve(&self, name: &str) -> Result<(usize, u32), String> {
        let (ci, v) = self.variable(name)?;
        if v.ty != VarType::Real {
            return Err(format!("'{name}' is {:?}; only Real inputs can be driven from a CSV", v.ty));
        }
        Ok((ci, v.vr))
    }

    /// A plain simulation: every Real output of every component at each communication
    /// point. `inputs(t)` gives the values of `driven` (component, vr) at t.
    pub fn run_table(&mut self, starts: &[(usize, u32, f64)], driven: &[(usize, u32)], inputs: &dyn Fn(f64) -> Vec<f64>) -> Result<(Vec<String>, Vec<Vec<f64>>), EvalError> {
        self.initialize(None, starts)?;
        let names: Vec<String> = std::iter::once("time".to_string()).chain(self.outputs.iter().map(|o| o.0.clone())).collect();
        let mut rows = vec![];
        for k in 0..=self.samples {
            let t = k as f64 * self.h;
            for (&(ci, vr), v) in driven.iter().zip(inputs(t)) {
                self.comps[ci].slave.set_real(&[vr], &[v])?;
            }
            self.exchange(t, false)?;
            let mut row = vec![t];
            for i in 0..self.outputs.len() {
                let (_, ci, vr) = self.outputs[i];
                let mut o = [0.0];
                self.comps[ci].slave.get_real(&[vr], &mut o)?;
                row.push(o[0]);
            }
            rows.push(row);
            if k < self.samples {
                self.advance(t, false)?;
            }
        }
        Ok((names, rows))
    }
}

/// The exchange and step ops of a system, and the buffer slot of each connection: the
/// connections into one component from one source get neighbouring slots, read by one `Get`.
fn schedule(comps: &[Component], order: &[usize], conns: &[(usize, u32, usize, u32, bool)], jacobi: bool) -> (Vec<Op>, Vec<Op>, Vec<usize>) {
    let mut slot = vec![0; conns.len()];
    let (mut gets, mut sets) = (vec![], vec![]);
    let mut next = 0;
    for &dest in order {
        let into: Vec<usize> = (0..conns.len()).filter(|&i| conns[i].2 == dest).collect();
        let mut sources = vec![];
        for &i in &into {
            if !sources.contains(&conns[i].0) {
                sources.push(conns[i].0);
            }
        }
        let mut dest_gets = vec![];
        for si in sources {
            let group: Vec<usize> = into.iter().copied().filter(|&i| conns[i].0 == si).collect();
            for (j, &i) in group.iter().enumerate() {
                slot[i] = next + j;
            }
            dest_gets.push(Op::Get { comp: si, vrs: group.iter().map(|&i| conns[i].1).collect(), at: next });
            next += group.len();
        }
        let set = (!into.is_empty()).then(|| Op::Set { comp: dest, vrs: into.iter().map(|&i| conns[i].3).collect(), from: into.iter().map(|&i| slot[i]).collect() });
        gets.push(dest_gets);
        sets.push(set);
    }
    let advances = (0..comps.len()).map(|comp| Op::Advance { comp });
    if jacobi {
        let step = sets.into_iter().flatten().chain(advances).chain(gets.into_iter().flatten()).collect();
        return (vec![], step, slot);
    }
    let mut exchange = vec![];
    for ((dest_gets, set), &dest) in gets.into_iter().zip(sets).zip(order) {
        exchange.extend(dest_gets);
        exchange.extend(set);
        if comps[dest].me.is_some() {
            exchange.push(Op::Events { comp: dest });
        }
    }
    (exchange, advances.collect(), slot)
}

/// Carries out `ops` at t (components marked in `skip` neither read nor advanced; no events
/// during initialisation).
fn perform(ops: &[Op], comps: &mut [Component], buf: &mut [f64], skip: Option<&[bool]>, t: f64, h: f64, init: bool) -> Result<(), EvalError> {
    let skipped = |c: usize| skip.is_some_and(|s| s[c]);
    for op in ops {
        match op {
            Op::Get { comp, vrs, at } => {
                if !skipped(*comp) {
                    comps[*comp].slave.get_real(vrs, &mut buf[*at..*at + vrs.len()])?;
                }
            }
            Op::Set { comp, vrs, from } => {
                let slave = &mut comps[*comp].slave;
                let gather = |vals: &mut [f64]| {
                    for (v, &i) in vals.iter_mut().zip(from) {
                        *v = buf[i];
                    }
                };
                if vrs.len() <= 16 {
                    let mut tmp = [0.0; 16];
                    gather(&mut tmp[..vrs.len()]);
                    slave.set_real(vrs, &tmp[..vrs.len()])?;
                } else {
                    let mut tmp = vec![0.0; vrs.len()];
                    gather(&mut tmp);
                    slave.set_real(vrs, &tmp)?;
                }
            }
            Op::Events { comp } => {
                let c = &mut comps[*comp];
                if let Some(me) = c.me.as_mut().filter(|_| !init) {
                    if me.next_event.is_some_and(|te| te <= t + TIME_EPS) {
                        me.next_event = handle_event(c.slave.as_mut(), &mut me.x)?;
                    }
                }
            }
            Op::Advance { comp } => {
                let c = &mut comps[*comp];
                match c.me.as_mut() {
                    None if skipped(*comp) => {}
                    None => c.slave.do_step(t, h)?,
                    Some(me) => integrate(c.slave.as_mut(), me, t, t + h)?,
                }
            }
        }
    }
    Ok(())
}

/// The components to replay and the slots of the connections they feed (see the module
/// documentation).
fn replay_plan(spec: &SystemSpec, comps: &[Component], conns: &[(usize, u32, usize, u32, bool)], slot: &[usize], probes: Option<&EvalProbes>, design: Option<usize>) -> Replay {
    let probed = |ci: usize| {
        probes.is_some_and(|p| [p.z, p.zddot].iter().chain(&p.u).chain(&p.d).any(|q| matches!(q, Probe::Var(c, _) if *c == ci)))
    };
    let sources: Vec<bool> = (0..comps.len())
        .map(|ci| spec.replay && spec.order != "jacobi" && comps[ci].me.is_none() && design != Some(ci) && !probed(ci) && !conns.iter().any(|c| c.2 == ci))
        .collect();
    let conns = (0..conns.len()).filter(|&i| sources[conns[i].0]).map(|i| slot[i]).collect();
    Replay { sources, conns, ..Default::default() }
}

/// Topological order of the direct-feedthrough graph (ties: the system file's order).
fn step_order(comps: &[Component], conns: &[(usize, u32, usize, u32, bool)]) -> Result<Vec<usize>, LoadError> {
    let n = comps.len();
    let mut indeg = vec![0; n];
    let mut edges = vec![vec![]; n];
    for &(s, _, d, _, feed) in conns {
        if feed && s != d && !edges[s].contains(&d) {
            edges[s].push(d);
            indeg[d] += 1;
        }
        if feed && s == d {
            return Err(LoadError(format!("component '{}' feeds an output that depends on its own inputs back to itself: an algebraic loop", comps[s].name)));
        }
    }
    let mut order = vec![];
    let mut done = vec![false; n];
    while order.len() < n {
        let Some(next) = (0..n).find(|&i| !done[i] && indeg[i] == 0) else {
            let left: Vec<&str> = (0..n).filter(|&i| !done[i]).map(|i| comps[i].name.as_str()).collect();
            return Err(LoadError(format!("algebraic loop: the outputs of {} depend directly on each other's inputs; break it with a component without direct feedthrough", left.join(", "))));
        };
        done[next] = true;
        order.push(next);
        for &d in &edges[next] {
            indeg[d] -= 1;
        }
    }
    Ok(order)
}

/// Event iteration in event mode; returns the next time event.
fn event_iteration(s: &mut dyn Slave) -> Result<Option<f64>, FmiError> {
    let mut ev = EventUpdate { needs_update: true, ..Default::default() };
    let mut guard = 0;
    while ev.needs_update {
        ev = s.update_discrete_states()?;
        guard += 1;
        if guard > 1000 {
            break;
        }
    }
    Ok(ev.next_event)
}

fn handle_event(s: &mut dyn Slave, x: &mut [f64]) -> Result<Option<f64>, FmiError> {
    s.enter_event_mode()?;
    let next = event_iteration(s)?;
    s.enter_continuous_time_mode()?;
    s.get_states(x)?;
    Ok(next)
}

fn derivatives(s: &mut dyn Slave, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), FmiError> {
    s.set_time(t)?;
    s.set_states(x)?;
    s.get_derivatives(dx)
}

/// Advances an ME component from t0 to t1 with its inputs held, stopping at time events
/// inside the interval (an event at t1 waits for the next communication point's inputs).
fn integrate(s: &mut dyn Slave, me: &mut Me, t0: f64, t1: f64) -> Result<(), EvalError> {
    let mut t = t0;
    while t < t1 - TIME_EPS {
        let te = me.next_event.filter(|&te| te > t + TIME_EPS && te < t1 - TIME_EPS);
        let tend = te.unwrap_or(t1);
        match me.solver {
            Solver::Rk4(sub) => rk4(s, &mut me.x, t, tend, ((sub as f64) * (tend - t) / (t1 - t0)).ceil().max(1.0) as usize)?,
            Solver::Dopri5(tol) => dopri5(s, &mut me.x, t, tend, tol)?,
        }
        t = tend;
        s.set_time(t)?;
        s.set_states(&me.x)?;
        let step_event = s.completed_integrator_step()?;
        if te.is_some() || step_event {
            me.next_event = handle_event(s, &mut me.x)?;
        }
    }
    Ok(())
}

fn rk4(s: &mut dyn Slave, x: &mut [f64], t0: f64, t1: f64, n: usize) -> Result<(), FmiError> {
    let nx = x.len();
    let h = (t1 - t0) / n as f64;
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (vec![0.0; nx], vec![0.0; nx], vec![0.0; nx], vec![0.0; nx], vec![0.0; nx]);
    for i in 0..n {
        let t = t0 + i as f64 * h;
        derivatives(s, t, x, &mut k1)?;
        for j in 0..nx {
            tmp[j] = x[j] + 0.5 * h * k1[j];
        }
        derivatives(s, t + 0.5 * h, &tmp, &mut k2)?;
        for j in 0..nx {
            tmp[j] = x[j] + 0.5 * h * k2[j];
        }
        derivatives(s, t + 0.5 * h, &tmp, &mut k3)?;
        for j in 0..nx {
            tmp[j] = x[j] + h * k3[j];
        }
        derivatives(s, t + h, &tmp, &mut k4)?;
        for j in 0..nx {
            x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
    Ok(())
}

struct OdeFmu<'a> {
    s: RefCell<&'a mut dyn Slave>,
    /// the first FMU error; the solver itself cannot carry one
    err: &'a RefCell<Option<FmiError>>,
}

impl ode_solvers::System<f64, ode_solvers::DVector<f64>> for OdeFmu<'_> {
    fn system(&self, t: f64, y: &ode_solvers::DVector<f64>, dy: &mut ode_solvers::DVector<f64>) {
        if self.err.borrow().is_some() {
            dy.fill(0.0);
            return;
        }
        let mut s = self.s.borrow_mut();
        if let Err(e) = derivatives(&mut **s, t, y.as_slice(), dy.as_mut_slice()) {
            *self.err.borrow_mut() = Some(e);
            dy.fill(0.0);
        }
    }
}

fn dopri5(s: &mut dyn Slave, x: &mut [f64], t0: f64, t1: f64, tol: f64) -> Result<(), EvalError> {
    let err = RefCell::new(None);
    let sys = OdeFmu { s: RefCell::new(s), err: &err };
    let y0 = ode_solvers::DVector::from_column_slice(x);
    let mut solver = ode_solvers::Dopri5::new(sys, t0, t1, t1 - t0, y0, tol, tol * 1e-3);
    let r = solver.integrate();
    if let Some(e) = err.borrow_mut().take() {
        return Err(EvalError::Fmi(e));
    }
    r.map_err(|e| EvalError::Solver(format!("Dopri5 from t = {t0} to {t1}: {e}")))?;
    let last = solver.y_out().last().ok_or_else(|| EvalError::Solver("Dopri5 returned no state".into()))?;
    x.copy_from_slice(last.as_slice());
    Ok(())
}

//! From a system spec to a [`System`]: the FMUs opened and instantiated, every connection
//! checked by name, causality, type and unit, the step order derived and scheduled.

use super::{grid::Grid, me, replay, schedule, BuildError, Component, Start, System};
use crate::import::{Causality, Fmu, Kind, Value, VarType};
use crate::system::{split, ComponentSpec, Interface, Order, SpecError, SystemSpec};

/// A checked connection: source (component, output vr), destination (component, input vr),
/// and whether the output depends directly on inputs (`None`: the FMU does not say).
#[derive(Clone, Copy, Debug)]
pub struct Link {
    pub from: usize,
    pub from_vr: u32,
    pub to: usize,
    pub to_vr: u32,
    pub feedthrough: Option<bool>,
    /// `input = gain * output + bias` between the two variables' declared units; None when
    /// the units are the same (or one side declares none)
    pub scale: Option<(f64, f64)>,
}

/// An error about a component of a system read from an SSP archive, told as the archive and
/// the FMU's place in it: the folder it was extracted to is temporary, and gone by the time a
/// user reads the message.
fn in_archive(spec: &SystemSpec, c: &ComponentSpec, e: BuildError) -> BuildError {
    let Some(archive) = &spec.archive else { return e };
    let folder = format!("{}/", spec.base.display());
    BuildError::InArchive { archive: archive.clone(), component: c.name.clone(), why: e.to_string().replace(&folder, "") }
}

pub fn build(spec: &SystemSpec) -> Result<System, BuildError> {
    // a spec built in code has not been through a file's checks
    spec.validate().map_err(|problem| SpecError::Invalid { origin: "the system".into(), problem })?;
    let comps = spec.components.iter().map(|c| component(spec, c)).collect::<Result<Vec<_>, _>>()?;
    let links = spec.connections.iter().map(|c| link(&comps, &c.from, &c.to)).collect::<Result<Vec<_>, _>>()?;
    let mut notes = vec![];
    unit_notes(spec, &comps, &mut notes)?;
    let order = order(&comps, &links, &mut notes)?;
    let (exchange, step, slot) = schedule::schedule(&comps, &order, &links, spec.order == Order::Jacobi);
    let n = comps.len();
    let mut sys = System {
        buf: vec![0.0; links.len()],
        comps,
        order,
        exchange,
        step,
        links,
        slot,
        conn_names: spec.connections.iter().map(|c| (c.from.clone(), c.to.clone())).collect(),
        notes,
        grid: Grid::new(spec.start, spec.stop, spec.step),
        tolerance: spec.tolerance,
        replay_allowed: spec.replay && spec.order != Order::Jacobi,
        pinned: vec![false; n],
        replay: Default::default(),
    };
    sys.replay = replay::plan(&sys);
    Ok(sys)
}

fn component(spec: &SystemSpec, c: &ComponentSpec) -> Result<Component, BuildError> {
    let fmu = Fmu::open(spec.fmu_path(c)).map_err(|e| in_archive(spec, c, e.into()))?;
    let kind = if c.interface == Interface::Me { Kind::ModelExchange } else { Kind::CoSimulation };
    let starts = start_values(&fmu, c).map_err(|e| in_archive(spec, c, e))?;
    let slave = fmu.instantiate(&c.name, kind, false).map_err(|e| in_archive(spec, c, e.into()))?;
    let me = (kind == Kind::ModelExchange).then(|| me::Me::new(fmu.md.n_states, c, fmu.md.needs_completed_integrator_step));
    Ok(Component { name: c.name.clone(), fmu, slave, kind, used: false, reset_fails: false, starts, me, terminated: false, short: false })
}

fn start_values(fmu: &Fmu, c: &ComponentSpec) -> Result<Vec<Start>, BuildError> {
    let mut out = vec![];
    for (name, val) in &c.start {
        let v = fmu.var(name)?;
        let bad = |want: &'static str| BuildError::Start { component: c.name.clone(), name: name.clone(), value: val.to_string(), want };
        if matches!(v.ty, VarType::Clock) {
            return Err(BuildError::StartType { component: c.name.clone(), name: name.clone(), ty: v.ty });
        }
        let values = match val {
            toml::Value::Array(items) => {
                items.iter().map(|x| element(v.ty, x)).collect::<Option<Vec<_>>>().ok_or_else(|| bad("a list of the variable's type"))?
            }
            toml::Value::String(s) => Value::parse_list(v.ty, s).map_err(|e| BuildError::Start {
                component: c.name.clone(),
                name: name.clone(),
                value: s.clone(),
                want: e.want,
            })?,
            x => vec![element(v.ty, x).ok_or_else(|| bad(type_name(v.ty)))?],
        };
        for x in &values {
            x.fits(v.ty).map_err(|e| BuildError::Start { component: c.name.clone(), name: name.clone(), value: e.text, want: e.want })?;
        }
        out.push(Start { vr: v.vr, ty: v.ty, values, structural: v.causality == Causality::StructuralParameter });
    }
    Ok(out)
}

/// One start value element from TOML, converted to the variable's type.
fn element(ty: VarType, x: &toml::Value) -> Option<Value> {
    match (ty, x) {
        (VarType::Float64 | VarType::Float32, toml::Value::Float(f)) => Some(Value::Float(*f)),
        (VarType::Float64 | VarType::Float32, toml::Value::Integer(i)) => Some(Value::Float(*i as f64)),
        (VarType::Boolean, toml::Value::Boolean(b)) => Some(Value::Bool(*b)),
        (VarType::Boolean, toml::Value::Integer(i @ (0 | 1))) => Some(Value::Bool(*i == 1)),
        (VarType::String | VarType::Binary, toml::Value::String(s)) => Value::parse(ty, s).ok(),
        (_, toml::Value::Integer(i)) => Value::from_f64(ty, *i as f64).ok().filter(|_| ty.is_numeric()),
        _ => None,
    }
}

fn type_name(ty: VarType) -> &'static str {
    match ty {
        VarType::Float64 | VarType::Float32 => "a number",
        VarType::Boolean => "true or false",
        VarType::String => "text",
        VarType::Binary => "hex bytes",
        _ => "a whole number",
    }
}

/// Resolves and checks one connection.
fn link(comps: &[Component], from: &str, to: &str) -> Result<Link, BuildError> {
    let bad = |why: String| BuildError::Connection { from: from.into(), to: to.into(), why };
    let idx = |name: &str| comps.iter().position(|c| c.name == name).expect("validated by the spec");
    let ((sc, sv), (dc, dv)) = (split(from)?, split(to)?);
    let (si, di) = (idx(sc), idx(dc));
    let s = comps[si].fmu.var(sv)?;
    let d = comps[di].fmu.var(dv)?;
    if s.causality != Causality::Output {
        return Err(bad(format!("'{from}' is {}, not an output", s.causality)));
    }
    if d.causality != Causality::Input {
        return Err(bad(format!("'{to}' is {}, not an input", d.causality)));
    }
    if s.ty != d.ty {
        return Err(bad(format!("type mismatch, {:?} -> {:?}", s.ty, d.ty)));
    }
    if s.ty != VarType::Float64 {
        return Err(bad(format!("only Float64 (FMI 2.0 Real) connections are supported, this one is {:?}", s.ty)));
    }
    let scale = match (&s.unit, &d.unit) {
        (Some(a), Some(b)) if a != b => conversion(&comps[si].fmu, a, &comps[di].fmu, b).map_err(bad)?,
        _ => None,
    };
    Ok(Link { from: si, from_vr: s.vr, to: di, to_vr: d.vr, feedthrough: comps[si].fmu.md.feedthrough(s.vr), scale })
}

/// From unit `a` of FMU `fa` into unit `b` of FMU `fb`: each as its FMU defines it, else as
/// its name reads (`import::units`). None when the two are the same unit.
fn conversion(fa: &Fmu, a: &str, fb: &Fmu, b: &str) -> Result<Option<(f64, f64)>, String> {
    let known = |f: &Fmu, u: &str| {
        f.md.unit(u).ok_or_else(|| {
            format!(
                "cannot convert {a} into {b}: {} neither defines unit '{u}' (UnitDefinitions) nor is it a unit name this master reads",
                f.path.display()
            )
        })
    };
    let (ua, ub) = (known(fa, a)?, known(fb, b)?);
    match ua.conversion(&ub) {
        Some((g, o)) if g == 1.0 && o == 0.0 => Ok(None),
        Some(k) => Ok(Some(k)),
        None => Err(format!("units that measure different things, {a} ({}) and {b} ({})", ua.base(), ub.base())),
    }
}

/// The connections one side of which declares no unit: they pass values as they are, which
/// is the master's rule, said once per system.
fn unit_notes(spec: &SystemSpec, comps: &[Component], notes: &mut Vec<String>) -> Result<(), BuildError> {
    let mut bare = vec![];
    for c in &spec.connections {
        let ((sc, sv), (dc, dv)) = (split(&c.from)?, split(&c.to)?);
        let unit =
            |comp: &str, var: &str| comps.iter().find(|x| x.name == comp).and_then(|x| x.fmu.md.variable(var)).and_then(|v| v.unit.clone());
        match (unit(sc, sv), unit(dc, dv)) {
            (None, Some(u)) => bare.push(format!("{} (read as {u})", c.from)),
            (Some(u), None) => bare.push(format!("{} (given values in {u})", c.to)),
            _ => {}
        }
    }
    if !bare.is_empty() {
        notes.push(format!(
            "note: no unit declared on {}: where one side of a connection declares no unit, values pass unconverted",
            bare.join(", ")
        ));
    }
    Ok(())
}

/// Declared feedthrough orders the components; undeclared feedthrough too, unless that makes
/// a cycle, in which case those edges are dropped and the master says so.
fn order(comps: &[Component], links: &[Link], notes: &mut Vec<String>) -> Result<Vec<usize>, BuildError> {
    let strict = schedule::step_order(comps, links, |l| l.feedthrough.unwrap_or(true));
    let Err(e) = strict else { return strict };
    let mut weak: Vec<String> = links.iter().filter(|l| l.feedthrough.is_none()).map(|l| comps[l.from].name.clone()).collect();
    if weak.is_empty() {
        return Err(e);
    }
    let relaxed = schedule::step_order(comps, links, |l| l.feedthrough.unwrap_or(false)).map_err(|_| e)?;
    weak.sort();
    weak.dedup();
    notes.push(format!(
        "note: {} declare(s) no output dependencies; treated as without direct feedthrough to break the loop (outputs are read at the communication point, before the inputs of that instant)",
        weak.join(", ")
    ));
    Ok(relaxed)
}

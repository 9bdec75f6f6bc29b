//! A system: components (an FMU each, with start values), connections by name, a
//! communication step and a stop time. Read from a small TOML form (SSP 1.0 in `ssp.rs`).
//!
//! ```toml
//! step = 0.001          # communication step [s]
//! stop = 30.0           # stop time [s]
//! design = "controller" # optional: the component an application sets parameters on per run
//!
//! [[component]]
//! name = "plant"
//! fmu = "fmi2/SuspensionPlant.fmu"  # relative to this file
//! interface = "cs"                  # or "me": integrated by the master
//! solver = "rk4"                    # ME: "rk4" (fixed, `substeps` per step) or "dopri5" (adaptive)
//! start = { }                       # parameter and input start values by name
//!
//! [[connection]]
//! from = "controller.u_fr"
//! to = "plant.u_fr"
//!
//! [probes]              # optional: named signals an application reads ("component.variable")
//! zddot = "plant.zddot"
//! u = ["controller.u_fr", "controller.u_fl"]
//! ```

use crate::import::md::Causality;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How a component is run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Interface {
    /// Co-Simulation: the FMU steps itself
    Cs,
    /// Model Exchange: the master integrates it
    Me,
}

/// The master's integrator for Model Exchange components.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// classical Runge-Kutta with `substeps` fixed steps per communication step
    Rk4,
    /// adaptive Dormand-Prince 5(4), relative tolerance `tolerance`
    Dopri5,
    /// adaptive, L-stable Rosenbrock 2(3) (ode23s) for stiff models, relative tolerance
    /// `tolerance`
    Rosenbrock,
}

/// The order of the exchange at a communication point (see `algorithm`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Order {
    /// along the signal flow, derived from the declared direct feedthrough
    GaussSeidel,
    /// every component gets the previous point's values (fmpy.ssp's and libcosim's order)
    Jacobi,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SystemSpec {
    pub step: f64,
    pub stop: f64,
    /// start time [s]
    #[serde(default)]
    pub start: f64,
    /// relative tolerance passed to every FMU (setupExperiment / enterInitializationMode);
    /// none when absent
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// communication steps a run may take at most
    #[serde(default = "default_max_steps")]
    pub max_steps: u64,
    /// The component an application sets its per-run parameters on (a design point).
    #[serde(default)]
    pub design: Option<String>,
    #[serde(rename = "component", default)]
    pub components: Vec<ComponentSpec>,
    #[serde(rename = "connection", default)]
    pub connections: Vec<ConnectionSpec>,
    /// Named signals an application reads, each "component.variable" or a list of them.
    #[serde(default)]
    pub probes: BTreeMap<String, ProbeSpec>,
    #[serde(default = "default_order")]
    pub order: Order,
    /// Record the outputs of input-free Co-Simulation components in the first complete run
    /// and replay them in later ones instead of stepping those FMUs (`algorithm`, "Replay");
    /// false steps every component in every run
    #[serde(default = "default_replay")]
    pub replay: bool,
    /// Folder that relative FMU paths start from (the system file's folder).
    #[serde(skip)]
    pub base: PathBuf,
    /// The SSP archive the system was read from, `base` being where it is extracted: errors
    /// about a component's FMU name the archive and the FMU's place in it, not a temporary
    /// folder
    #[serde(skip)]
    pub archive: Option<PathBuf>,
}

/// A run of more steps than this is refused unless the system allows it: a step of 1e-300
/// from a model description would otherwise never finish.
pub const DEFAULT_MAX_STEPS: u64 = 1_000_000_000;

fn default_max_steps() -> u64 {
    DEFAULT_MAX_STEPS
}

fn default_order() -> Order {
    Order::GaussSeidel
}

fn default_replay() -> bool {
    true
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentSpec {
    pub name: String,
    pub fmu: PathBuf,
    #[serde(default = "default_interface")]
    pub interface: Interface,
    #[serde(default = "default_solver")]
    pub solver: Solver,
    #[serde(default = "default_substeps")]
    pub substeps: usize,
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    #[serde(default)]
    pub start: BTreeMap<String, toml::Value>,
}

impl ComponentSpec {
    /// A component with the defaults of a system file.
    pub fn new(name: &str, fmu: PathBuf) -> ComponentSpec {
        ComponentSpec {
            name: name.into(),
            fmu,
            interface: default_interface(),
            solver: default_solver(),
            substeps: default_substeps(),
            tolerance: default_tolerance(),
            start: BTreeMap::new(),
        }
    }
}

fn default_interface() -> Interface {
    Interface::Cs
}
fn default_solver() -> Solver {
    Solver::Rk4
}
fn default_substeps() -> usize {
    10
}
fn default_tolerance() -> f64 {
    1e-10
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionSpec {
    pub from: String,
    pub to: String,
}

/// One probe: a signal, or a list of them.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum ProbeSpec {
    One(String),
    Many(Vec<String>),
}

impl ProbeSpec {
    pub fn names(&self) -> Vec<&str> {
        match self {
            ProbeSpec::One(s) => vec![s.as_str()],
            ProbeSpec::Many(v) => v.iter().map(String::as_str).collect(),
        }
    }

    fn names_mut(&mut self) -> Vec<&mut String> {
        match self {
            ProbeSpec::One(s) => vec![s],
            ProbeSpec::Many(v) => v.iter_mut().collect(),
        }
    }
}

/// Why a system file was refused; each names the file (or "the system") and the field.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    #[error("cannot read system file {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Toml(#[from] TomlError),
    #[error("{origin}: {problem}")]
    Invalid { origin: String, problem: Problem },
}

/// What is wrong in a system that parsed.
#[derive(Debug, thiserror::Error)]
pub enum Problem {
    #[error("step = {0} must be a positive number of seconds")]
    Step(f64),
    #[error("stop = {stop} must be after start = {start}")]
    Stop { stop: f64, start: f64 },
    #[error("start = {0} must be a finite number of seconds")]
    Start(f64),
    #[error("tolerance = {0} must be a positive number")]
    Tolerance(f64),
    #[error("{steps:.3e} communication steps of {step:e} s from {start} to {stop} s, more than max_steps = {max}: raise max_steps (run: --max-steps) or the step")]
    TooManySteps { steps: f64, step: f64, start: f64, stop: f64, max: u64 },
    #[error("the system has no [[component]]")]
    NoComponents,
    #[error("component name '{0}' is used twice")]
    DuplicateComponent(String),
    #[error("component name '{0}' must be non-empty and contain no '.'")]
    ComponentName(String),
    #[error("component '{0}': substeps must be at least 1")]
    Substeps(String),
    #[error("component '{0}': tolerance = {1} must be a positive number")]
    ComponentTolerance(String, f64),
    #[error("connection {from} -> {to}: {why}")]
    Connection { from: String, to: String, why: String },
    #[error("input '{0}' is connected twice")]
    ConnectedTwice(String),
    #[error("the system has no component '{0}' to swap")]
    NoSuchComponent(String),
    #[error("start value '{0}': expected component.variable")]
    StartName(String),
    #[error("{0}")]
    Name(#[from] NameError),
    #[error("rename {from}={to}: no connection or probe of component '{component}' uses '{from}' (they use: {})", .used.join(", "))]
    UnusedRename { component: String, from: String, to: String, used: Vec<String> },
    #[error(
        "component '{component}' ({fmu}) has no variable for {} of the names the system uses: {}; its inputs: {}; its outputs: {}{}",
        .missing.len(),
        .missing.join(", "),
        list(.inputs),
        list(.outputs),
        if .renames.is_empty() { String::new() } else { format!("; renames that fit: {}", .renames.join(" ")) }
    )]
    Unmatched { component: String, fmu: PathBuf, missing: Vec<String>, inputs: Vec<String>, outputs: Vec<String>, renames: Vec<String> },
}

fn list(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// A name that is not of the form "component.variable".
#[derive(Debug, thiserror::Error)]
#[error("'{0}' is not of the form component.variable")]
pub struct NameError(pub String);

/// A TOML file that did not parse, as one line: origin, line number and the line itself.
#[derive(Debug, thiserror::Error)]
#[error("{origin}{}: {message}", .line.as_ref().map(|(n, l)| format!(" line {n} ({l})")).unwrap_or_default())]
pub struct TomlError {
    pub origin: String,
    /// (1-based number, text) of the offending line
    pub line: Option<(usize, String)>,
    pub message: String,
}

impl TomlError {
    pub fn new(origin: &str, text: &str, e: &toml::de::Error) -> TomlError {
        let line = e.span().map(|s| {
            let at = s.start.min(text.len());
            let n = text[..at].matches('\n').count() + 1;
            (n, text.lines().nth(n - 1).unwrap_or("").trim().to_string())
        });
        TomlError { origin: origin.into(), line, message: e.message().trim().replace('\n', " ") }
    }
}

impl SystemSpec {
    pub fn parse(text: &str, origin: &str, base: &Path) -> Result<SystemSpec, SpecError> {
        let mut s: SystemSpec = toml::from_str(text).map_err(|e| TomlError::new(origin, text, &e))?;
        s.base = base.to_path_buf();
        s.validate().map_err(|problem| SpecError::Invalid { origin: origin.into(), problem })?;
        Ok(s)
    }

    pub fn load(path: &Path) -> Result<SystemSpec, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|source| SpecError::Read { path: path.into(), source })?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        SystemSpec::parse(&text, &path.display().to_string(), &base)
    }

    /// Sets a start value by name: "component.variable", or a variable of `default` (a
    /// component name) when the name does not start with one of the system's components.
    pub fn set_start(&mut self, name: &str, value: toml::Value, default: Option<&str>) -> Result<(), Problem> {
        let (comp, var) = match split(name) {
            Ok((c, v)) if self.components.iter().any(|x| x.name == c) => (c.to_string(), v.to_string()),
            _ => match default {
                Some(d) => (d.to_string(), name.to_string()),
                None => return Err(Problem::StartName(name.into())),
            },
        };
        let c = self.components.iter_mut().find(|c| c.name == comp).ok_or(Problem::NoSuchComponent(comp))?;
        c.start.insert(var, value);
        Ok(())
    }

    /// Puts another FMU in place of component `name` (its start values dropped); `map`
    /// renames that component's variables in the connections and probes (system name ->
    /// FMU name).
    pub fn swap(
        &mut self,
        name: &str,
        fmu: PathBuf,
        interface: Option<Interface>,
        solver: Option<Solver>,
        map: &[(String, String)],
    ) -> Result<(), Problem> {
        // every rename must name a variable the component is used by: a typo would otherwise
        // be dropped without a word and the swap fail later on the name it meant to change
        let mut used: Vec<String> = vec![];
        let ends =
            self.connections.iter().flat_map(|c| [c.from.as_str(), c.to.as_str()]).chain(self.probes.values().flat_map(|p| p.names()));
        for end in ends {
            if let Ok((comp, var)) = split(end) {
                if comp == name && !used.iter().any(|u| u == var) {
                    used.push(var.to_string());
                }
            }
        }
        if let Some((from, to)) = map.iter().find(|(from, _)| !used.contains(from)) {
            return Err(Problem::UnusedRename { component: name.into(), from: from.clone(), to: to.clone(), used });
        }
        let c = self.components.iter_mut().find(|c| c.name == name).ok_or_else(|| Problem::NoSuchComponent(name.into()))?;
        c.fmu = std::path::absolute(&fmu).unwrap_or(fmu);
        c.start.clear();
        if let Some(i) = interface {
            c.interface = i;
        }
        if let Some(s) = solver {
            c.solver = s;
        }
        let rename = |end: &mut String| {
            if let Ok((comp, var)) = split(end) {
                if comp == name {
                    if let Some((_, to)) = map.iter().find(|(from, _)| from == var) {
                        *end = format!("{comp}.{to}");
                    }
                }
            }
        };
        for conn in &mut self.connections {
            rename(&mut conn.from);
            rename(&mut conn.to);
        }
        for p in self.probes.values_mut() {
            p.names_mut().into_iter().for_each(rename);
        }
        self.validate()
    }

    /// Every name the system uses of `component` (its connections' ends and the probes)
    /// against the variables of its FMU, all at once: the unmatched ones with the role they
    /// play, the FMU's inputs and outputs with their units, and the renames that fit: where
    /// the unmatched names of a role and the FMU's unused variables of it are as many (taken
    /// in order), or else where one unused variable has the unit the name had in `before`
    /// (the FMU the component had). An FMU that cannot be read is left to the build.
    pub fn check_names(&self, component: &str, before: Option<&Path>) -> Result<(), Problem> {
        let Some(c) = self.components.iter().find(|c| c.name == component) else { return Ok(()) };
        let path = self.fmu_path(c);
        let Some(md) = crate::import::peek_model_description(&path) else { return Ok(()) };
        let mut want: Vec<(String, Causality)> = vec![];
        let mut add = |end: &str, role: Causality| {
            if let Ok((comp, var)) = split(end) {
                if comp == component && !want.iter().any(|(w, _)| w == var) {
                    want.push((var.to_string(), role));
                }
            }
        };
        for conn in &self.connections {
            add(&conn.from, Causality::Output);
            add(&conn.to, Causality::Input);
        }
        for p in self.probes.values() {
            p.names().into_iter().for_each(|n| add(n, Causality::Output));
        }
        let missing: Vec<&(String, Causality)> = want.iter().filter(|(w, _)| md.variable(w).is_none()).collect();
        if missing.is_empty() {
            return Ok(());
        }
        let of = |role: Causality| -> Vec<&crate::import::md::Variable> { md.variables.iter().filter(|v| v.causality == role).collect() };
        let shown = |vs: &[&crate::import::md::Variable]| -> Vec<String> {
            vs.iter().map(|v| v.unit.as_ref().map_or_else(|| v.name.clone(), |u| format!("{} [{u}]", v.name))).collect()
        };
        let mut renames = vec![];
        // the old plant's units, read only when a role's names are not matched by order
        let old = std::cell::OnceCell::new();
        for role in [Causality::Input, Causality::Output] {
            let unmatched: Vec<&String> = missing.iter().filter(|(_, r)| *r == role).map(|(w, _)| w).collect();
            let free: Vec<&String> = of(role).iter().map(|v| &v.name).filter(|n| !want.iter().any(|(w, _)| w == *n)).collect();
            // one name and one variable left of a role, or as many of each in the same order
            // (u_fr..u_rl onto u1..u4): the FMU's declaration order is its own
            if !unmatched.is_empty() && unmatched.len() == free.len() {
                renames.extend(unmatched.iter().zip(&free).map(|(w, n)| format!("{w}={n}")));
                continue;
            }
            let old = old.get_or_init(|| before.and_then(crate::import::peek_model_description));
            for w in unmatched {
                // the same quantity: m fits where mm was, the master converts
                let base = |m: &crate::import::md::ModelDescription, n: &str| {
                    m.variable(n)?.unit.as_deref().and_then(|u| m.unit(u)).map(|u| u.exp)
                };
                let was = old.as_ref().and_then(|o| base(o, w));
                let fits: Vec<&&String> = free.iter().filter(|n| was.is_some() && base(&md, n) == was).collect();
                if let [n] = fits[..] {
                    renames.push(format!("{w}={n}"));
                }
            }
        }
        Err(Problem::Unmatched {
            component: component.into(),
            fmu: path,
            missing: missing.iter().map(|(w, r)| format!("{w} ({r})")).collect(),
            inputs: shown(&of(Causality::Input)),
            outputs: shown(&of(Causality::Output)),
            renames,
        })
    }

    pub fn fmu_path(&self, c: &ComponentSpec) -> PathBuf {
        if c.fmu.is_absolute() {
            c.fmu.clone()
        } else {
            self.base.join(&c.fmu)
        }
    }

    pub fn validate(&self) -> Result<(), Problem> {
        if !(self.step > 0.0 && self.step.is_finite()) {
            return Err(Problem::Step(self.step));
        }
        if !self.start.is_finite() {
            return Err(Problem::Start(self.start));
        }
        if !(self.stop > self.start && self.stop.is_finite()) {
            return Err(Problem::Stop { stop: self.stop, start: self.start });
        }
        if let Some(tol) = self.tolerance.filter(|t| !(*t > 0.0 && t.is_finite())) {
            return Err(Problem::Tolerance(tol));
        }
        let steps = ((self.stop - self.start) / self.step).ceil();
        if steps > self.max_steps as f64 {
            return Err(Problem::TooManySteps { steps, step: self.step, start: self.start, stop: self.stop, max: self.max_steps });
        }
        let mut names: Vec<&str> = self.components.iter().map(|c| c.name.as_str()).collect();
        if names.is_empty() {
            return Err(Problem::NoComponents);
        }
        names.sort();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(Problem::DuplicateComponent(w[0].into()));
        }
        for c in &self.components {
            if c.name.is_empty() || c.name.contains('.') {
                return Err(Problem::ComponentName(c.name.clone()));
            }
            if c.substeps == 0 {
                return Err(Problem::Substeps(c.name.clone()));
            }
            if !(c.tolerance > 0.0 && c.tolerance.is_finite()) {
                return Err(Problem::ComponentTolerance(c.name.clone(), c.tolerance));
            }
        }
        for conn in &self.connections {
            for end in [&conn.from, &conn.to] {
                let bad = |why: String| Problem::Connection { from: conn.from.clone(), to: conn.to.clone(), why };
                let (comp, _) = split(end).map_err(|e| bad(e.to_string()))?;
                if !self.components.iter().any(|c| c.name == comp) {
                    return Err(bad(format!("no component '{comp}'")));
                }
            }
        }
        let mut targets: Vec<&str> = self.connections.iter().map(|c| c.to.as_str()).collect();
        targets.sort();
        if let Some(w) = targets.windows(2).find(|w| w[0] == w[1]) {
            return Err(Problem::ConnectedTwice(w[0].into()));
        }
        Ok(())
    }
}

/// "component.variable" -> (component, variable); the variable may itself contain dots.
pub fn split(s: &str) -> Result<(&str, &str), NameError> {
    s.split_once('.').filter(|(a, b)| !a.is_empty() && !b.is_empty()).ok_or_else(|| NameError(s.into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bad(t: &str) -> String {
        SystemSpec::parse(t, "s.toml", Path::new(".")).unwrap_err().to_string()
    }

    #[test]
    fn bad_systems_are_named() {
        assert!(bad("step = 0.0\nstop = 1.0\n[[component]]\nname='a'\nfmu='a.fmu'\n").contains("step = 0"));
        assert!(bad("step = 0.1\nstop = 1.0\n").contains("no [[component]]"));
        let e = bad("step = 0.1\nstop = 1.0\n[[component]]\nname='a'\nfmu='a.fmu'\n[[connection]]\nfrom='a.y'\nto='b.u'\n");
        assert!(e.contains("no component 'b'"), "{e}");
        let e = bad("step = 0.1\nstop = 1.0\n[[component]]\nname='a'\nfmu='a.fmu'\ninterface='xx'\n");
        assert!(e.contains("s.toml line 6 (interface='xx')") && e.contains("`cs` or `me`"), "{e}");
        let e = bad("step = 0.1\nstop = 1.0\nfoo = 1\n");
        assert!(e.contains("unknown field `foo`"), "{e}");
        let e = bad("step = 0.1\nstop = 1.0\norder = 'jacoby'\n[[component]]\nname='a'\nfmu='a.fmu'\n");
        assert!(e.contains("`gauss-seidel` or `jacobi`"), "{e}");
    }

    #[test]
    fn swapping_renames_connections_and_probes() {
        let t = "step = 0.1\nstop = 1.0\n[[component]]\nname='p'\nfmu='p.fmu'\nstart={k=1}\n[[component]]\nname='c'\nfmu='c.fmu'\n\
                 [[connection]]\nfrom='p.y'\nto='c.u'\n[probes]\na='p.y'\nb=['p.y','c.u']\n";
        let mut s = SystemSpec::parse(t, "s.toml", Path::new("/base")).unwrap();
        s.swap("p", PathBuf::from("/other.fmu"), Some(Interface::Me), None, &[("y".into(), "out".into())]).unwrap();
        assert_eq!(s.connections[0].from, "p.out");
        assert_eq!(s.probes["a"], ProbeSpec::One("p.out".into()));
        assert_eq!(s.probes["b"].names(), ["p.out", "c.u"]);
        // a rename of a variable nothing uses is refused, listing what is used
        let e = s.swap("p", "other.fmu".into(), None, None, &[("yy".into(), "x".into())]).unwrap_err().to_string();
        assert!(e.contains("rename yy=x: no connection or probe of component 'p' uses 'yy' (they use: out)"), "{e}");
        assert!(s.components[0].start.is_empty() && s.components[0].interface == Interface::Me);
        assert_eq!(s.fmu_path(&s.components[1]), PathBuf::from("/base/c.fmu"));
    }
}

//! `run`: simulate any single FMU or SSP system, like `fmpy simulate`: time settings from the
//! default experiment unless given, inputs from a CSV table, the outputs of every number and
//! Boolean type (or the variables named) written as CSV while the run goes.

use crate::algorithm::{BuildError, Outcome, SimError, System};
use crate::import::{Experiment, Fmu, LoadError};
use crate::observer::{Held, Table};
use crate::ssp::SspError;
use crate::system::{ComponentSpec, Interface, Order, Problem, Solver, SystemSpec, DEFAULT_MAX_STEPS};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What `run` simulates and how; `None` takes the model description's default experiment
/// (SSP: the system's), else the documented default.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub file: PathBuf,
    /// start values by name (`component.variable` in an SSP)
    pub start: Vec<(String, String)>,
    /// start time [s] [default experiment, else 0]
    pub start_time: Option<f64>,
    /// stop time [s] [default experiment, else start + 1 s]
    pub stop: Option<f64>,
    /// communication step (the output interval) [s] [default experiment, else span / 500;
    /// shortened to the span]
    pub step: Option<f64>,
    /// relative tolerance for the FMU and the master's adaptive integrators [default
    /// experiment; else none for the FMU and 1e-6 for the integrator]
    pub tolerance: Option<f64>,
    /// Co-Simulation or Model Exchange [Co-Simulation when the FMU has it]
    pub interface: Option<Interface>,
    /// the integrator for Model Exchange [dopri5]
    pub solver: Option<Solver>,
    /// the variables to record [every output of a number or Boolean type]
    pub output_variables: Option<Vec<String>>,
    /// communication steps a run may take at most [`DEFAULT_MAX_STEPS`]
    pub max_steps: Option<u64>,
    /// a CSV of inputs
    pub input: Option<PathBuf>,
    /// no rows at events (by default a Model Exchange FMU run alone gets one before and one
    /// after each event, at the event time, as FMPy's `record_events`)
    pub no_event_rows: bool,
}

impl RunOptions {
    /// Every setting at its default.
    pub fn new(file: impl Into<PathBuf>) -> RunOptions {
        RunOptions { file: file.into(), ..Default::default() }
    }
}

/// The relative tolerance of the master's integrator when neither the user nor the model
/// description gives one.
pub const DEFAULT_RUN_TOLERANCE: f64 = 1e-6;

/// Output intervals in a run when neither the user nor the model description gives a step
/// (FMPy's default).
pub const DEFAULT_INTERVALS: f64 = 500.0;

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}: expected a .fmu or .ssp file")]
    Extension(PathBuf),
    #[error(transparent)]
    Load(#[from] LoadError),
    #[error(transparent)]
    Ssp(#[from] SspError),
    #[error(transparent)]
    Build(#[from] BuildError),
    #[error("{}: {source} ({rows} rows written before it)", .file.display())]
    Sim { file: PathBuf, rows: usize, source: SimError },
    #[error("{}: {problem}", .file.display())]
    Invalid { file: PathBuf, problem: Problem },
    #[error("{}: '{name}' is not a finite number at t = {t} s; the simulation diverged or the FMU failed ({rows} rows written, the last one with it)", .file.display())]
    NotFinite { file: PathBuf, name: String, t: f64, rows: usize },
    #[error("{}: the FMU has no {interface:?} interface{}", .file.display(), if *.interface == Interface::Me { " (Model Exchange)" } else { " (Co-Simulation)" })]
    NoInterface { file: PathBuf, interface: Interface },
    #[error("--start {name}: {why}")]
    Start { name: String, why: String },
    #[error(transparent)]
    Input(#[from] InputError),
    #[error("cannot write the result: {0}")]
    Output(std::io::Error),
}

/// A start value from the command line, as TOML would give it: true/false, an integer, a
/// number, or else the text itself (String variables; the type is checked when the system
/// is built).
pub fn start_value(s: &str) -> toml::Value {
    let whole = |t: &str| t.strip_prefix('-').unwrap_or(t).bytes().all(|b| b.is_ascii_digit()) && !t.is_empty();
    match s {
        "true" => toml::Value::Boolean(true),
        "false" => toml::Value::Boolean(false),
        // a whole number beyond i64 (a UInt64's top half) stays text, parsed for its type
        // exactly: as a float it would lose its last digits
        _ if whole(s.trim()) && s.trim().parse::<i64>().is_err() => toml::Value::String(s.into()),
        _ => s
            .parse::<i64>()
            .map(toml::Value::Integer)
            .or_else(|_| s.parse::<f64>().map(toml::Value::Float))
            .unwrap_or_else(|_| toml::Value::String(s.into())),
    }
}

/// Why an input table was refused, naming the file and line.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("cannot read input file {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{path}: empty input file")]
    Empty { path: PathBuf },
    #[error("{path}: the first column must be \"time\" (or \"time [s]\")")]
    NoTime { path: PathBuf },
    #[error("{path}: column '{column}' is in {unit}, and the FMU's {column} in {declared}: {why}")]
    Unit { path: PathBuf, column: String, unit: String, declared: String, why: String },
    #[error("{path} line {line}: {why}")]
    Row { path: PathBuf, line: usize, why: String },
}

/// Input table: a CSV with a quoted header, time first; values hold until the next row.
/// Cells are numbers or true/false. A header cell may carry its unit, `name [unit]` (what
/// `codesign excite` and `run` write): time in s, another column converted to its variable's
/// declared unit where both are given.
pub struct InputTable {
    pub names: Vec<String>,
    /// each column's unit from the header, if it gives one
    pub units: Vec<Option<String>>,
    rows: Vec<Vec<f64>>,
    /// per column, the factor into its variable's unit ([`InputTable::convert`])
    scale: Vec<f64>,
}

/// `name [unit]` as (name, unit); a cell without brackets as (name, None).
fn named_unit(cell: &str) -> (String, Option<String>) {
    match cell.strip_suffix(']').and_then(|c| c.rsplit_once(" [")) {
        Some((name, unit)) if !unit.is_empty() => (name.trim().to_string(), Some(unit.trim().to_string())),
        _ => (cell.to_string(), None),
    }
}

/// A table cell: a number, or a Boolean as 1/0.
fn cell(x: &str) -> Option<f64> {
    match x.trim().trim_matches('"') {
        "true" => Some(1.0),
        "false" => Some(0.0),
        t => t.parse::<f64>().ok(),
    }
}

impl InputTable {
    pub fn load(path: &Path) -> Result<InputTable, InputError> {
        let p = || path.to_path_buf();
        let text = std::fs::read_to_string(path).map_err(|source| InputError::Read { path: p(), source })?;
        // a spreadsheet's UTF-8 byte-order mark is not part of the first column's name
        let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or_else(|| InputError::Empty { path: p() })?;
        let (names, units): (Vec<String>, Vec<Option<String>>) = header.split(',').map(|h| named_unit(h.trim().trim_matches('"'))).unzip();
        if names.first().map(String::as_str) != Some("time") || units[0].as_deref().is_some_and(|u| u != "s") {
            return Err(InputError::NoTime { path: p() });
        }
        if let Some(i) = (1..names.len()).find(|&i| names[..i].contains(&names[i])) {
            return Err(InputError::Row { path: p(), line: 1, why: format!("column '{}' appears twice", names[i]) });
        }
        let mut rows: Vec<Vec<f64>> = vec![];
        for (i, l) in lines {
            let row = |why: String| InputError::Row { path: p(), line: i + 1, why };
            let r: Vec<f64> =
                l.split(',').map(cell).collect::<Option<_>>().ok_or_else(|| row("not a row of numbers or true/false".into()))?;
            if r.len() != names.len() {
                return Err(row(format!("{} values for {} columns", r.len(), names.len())));
            }
            if !r[0].is_finite() {
                return Err(row(format!("time {} is not a finite number", r[0])));
            }
            if rows.last().is_some_and(|prev| prev[0] > r[0]) {
                return Err(row("time goes backwards".into()));
            }
            rows.push(r);
        }
        let n = names.len() - 1;
        Ok(InputTable { names: names[1..].to_vec(), units: units[1..].to_vec(), rows, scale: vec![1.0; n] })
    }

    /// Each column converted into the unit its variable declares (`declared`, in column
    /// order): by the units' factor where both are given; as it is where either is not; an
    /// incommensurable pair refused naming both.
    pub fn convert(&mut self, path: &Path, declared: &[Option<String>]) -> Result<(), InputError> {
        for (j, (unit, to)) in self.units.iter().zip(declared).enumerate() {
            if let (Some(u), Some(to)) = (unit, to) {
                self.scale[j] = crate::import::units::gain(u, to).map_err(|why| InputError::Unit {
                    path: path.into(),
                    column: self.names[j].clone(),
                    unit: u.clone(),
                    declared: to.clone(),
                    why,
                })?;
            }
        }
        Ok(())
    }

    /// The row in force at t (zeros before the first row), in the variables' units.
    pub fn at(&self, t: f64) -> Vec<f64> {
        let i = self.rows.partition_point(|r| r[0] <= t + 1e-12).saturating_sub(1);
        match self.rows.get(i) {
            Some(r) => r[1..].iter().zip(&self.scale).map(|(v, g)| v * g).collect(),
            None => vec![0.0; self.names.len()],
        }
    }
}

/// The time settings of a run: the user's, else the default experiment's, else the
/// documented defaults; a step longer than the span is shortened to it (with a note).
fn timing(o: &RunOptions, e: &Experiment, spec: &mut SystemSpec, notes: &mut Vec<String>) {
    spec.start = o.start_time.or(e.start).unwrap_or(0.0);
    spec.stop = o.stop.or(e.stop).unwrap_or(spec.start + 1.0);
    let span = spec.stop - spec.start;
    let step = o.step.or(e.step).unwrap_or(span / DEFAULT_INTERVALS);
    spec.step = if step > span && span > 0.0 {
        notes.push(format!("note: the step {step} s is longer than the run ({span} s): one step of {span} s"));
        span
    } else {
        step
    };
    spec.tolerance = o.tolerance.or(e.tolerance);
    if let Some(m) = o.max_steps {
        spec.max_steps = m;
    }
}

/// A system of one FMU, its component named after the model: Co-Simulation when the FMU has
/// it (or as asked), else Model Exchange integrated by `o.solver` (Dopri5 by default); time
/// settings as [`RunOptions`] documents, `o.start` applied. Not validated.
pub fn single_fmu_spec(o: &RunOptions) -> Result<(SystemSpec, Vec<String>), RunError> {
    let file = &o.file;
    let fmu = Fmu::open(file)?;
    let md = &fmu.md;
    let mut c = ComponentSpec::new(&md.model_name.replace('.', "_"), std::path::absolute(file).unwrap_or(file.into()));
    c.interface = match o.interface {
        Some(i) => i,
        None if md.cs_identifier.is_some() => Interface::Cs,
        None => Interface::Me,
    };
    let has = match c.interface {
        Interface::Cs => md.cs_identifier.is_some(),
        Interface::Me => md.me_identifier.is_some(),
    };
    if !has {
        return Err(RunError::NoInterface { file: file.clone(), interface: c.interface });
    }
    c.solver = o.solver.unwrap_or(Solver::Dopri5);
    c.tolerance = o.tolerance.or(md.experiment.tolerance).unwrap_or(DEFAULT_RUN_TOLERANCE);
    let mut spec = SystemSpec {
        step: 0.0,
        stop: 0.0,
        start: 0.0,
        tolerance: None,
        max_steps: DEFAULT_MAX_STEPS,
        design: None,
        components: vec![c],
        connections: vec![],
        probes: BTreeMap::new(),
        order: Order::GaussSeidel,
        replay: true,
        base: PathBuf::new(),
        archive: None,
    };
    let mut notes = vec![];
    timing(o, &md.experiment, &mut spec, &mut notes);
    apply_starts(&mut spec, &o.start)?;
    Ok((spec, notes))
}

/// How a run went.
#[derive(Debug)]
pub struct RunSummary {
    /// rows written (one per communication point)
    pub rows: usize,
    pub outcome: Outcome,
    /// what the master decided on the user's behalf
    pub notes: Vec<String>,
    /// the system, its instances not yet freed: the caller keeps its result (commits the
    /// table) first, so that an FMU that crashes in its FreeInstance cannot lose a finished run
    pub teardown: Teardown,
}

/// A finished run's instances, freed when this is dropped.
pub struct Teardown(#[allow(dead_code)] Option<System>);

impl std::fmt::Debug for Teardown {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("Teardown")
    }
}

/// Simulates `o.file` and writes the table to `sink` as the run goes (a run that fails keeps
/// the rows before the failure).
pub fn run(o: &RunOptions, sink: &mut dyn std::io::Write) -> Result<RunSummary, RunError> {
    let ext = o.file.extension().and_then(|e| e.to_str()).unwrap_or("");
    let (spec, mut notes, _keep) = match ext {
        "ssp" => {
            let s = crate::ssp::read(&o.file, o.step.unwrap_or(1e-3))?;
            let mut spec = s.spec.clone();
            let mut notes = vec![];
            let e = Experiment { start: Some(spec.start), stop: Some(spec.stop), tolerance: spec.tolerance, step: Some(spec.step) };
            timing(o, &e, &mut spec, &mut notes);
            if o.interface.is_some() || o.solver.is_some() {
                for c in &mut spec.components {
                    c.interface = o.interface.unwrap_or(c.interface);
                    c.solver = o.solver.unwrap_or(c.solver);
                }
            }
            apply_starts(&mut spec, &o.start)?;
            (spec, notes, Some(s))
        }
        "fmu" => {
            let (spec, notes) = single_fmu_spec(o)?;
            (spec, notes, None)
        }
        _ => return Err(RunError::Extension(o.file.clone())),
    };
    spec.validate().map_err(|problem| RunError::Invalid { file: o.file.clone(), problem })?;
    let mut sys = System::from_spec(&spec)?;
    let mut table = o.input.as_ref().map(|p| InputTable::load(p)).transpose()?;
    let inputs = match &table {
        Some(t) => t.names.iter().map(|n| sys.input(n)).collect::<Result<Vec<_>, _>>()?,
        None => vec![],
    };
    if let (Some(t), Some(path)) = (table.as_mut(), o.input.as_ref()) {
        let declared = t.names.iter().map(|n| sys.variable(n).map(|(_, v)| v.unit.clone())).collect::<Result<Vec<_>, _>>()?;
        t.convert(path, &declared)?;
    }
    let columns = sys.columns(o.output_variables.as_deref())?;
    if !o.no_event_rows {
        sys.record_events(&columns);
    }
    notes.append(&mut sys.notes);
    let values = |t: f64| table.as_ref().map(|tb| tb.at(t)).unwrap_or_default();
    let mut held = Held { inputs: &inputs, values: &values };
    let mut out = Table::new(columns, sink);
    let result = sys.simulate(&[], Some(&mut held), &mut out, true);
    let (rows, last, not_finite) = (out.rows, out.last, out.not_finite.clone());
    let written = out.finish().map_err(RunError::Output)?;
    let outcome = result.map_err(|source| RunError::Sim { file: o.file.clone(), rows, source })?;
    if let Some((name, t)) = not_finite {
        return Err(RunError::NotFinite { file: o.file.clone(), name, t, rows });
    }
    if outcome.terminated {
        notes.push(format!("note: the FMU ended the simulation at t = {} s", last.unwrap_or(spec.start)));
    }
    Ok(RunSummary { rows: written, outcome, notes, teardown: Teardown(Some(sys)) })
}

/// `--start NAME=VALUE`: "component.variable", or "variable" in a one-component system.
fn apply_starts(spec: &mut SystemSpec, start: &[(String, String)]) -> Result<(), RunError> {
    let single = (spec.components.len() == 1).then(|| spec.components[0].name.clone());
    for (name, v) in start {
        spec.set_start(name, start_value(v), single.as_deref())
            .map_err(|_| RunError::Start { name: name.clone(), why: "expected component.variable".into() })?;
    }
    Ok(())
}

/// CSV with a quoted header, time first (the FMI Cross-Check layout); numbers in Rust's
/// shortest round-trip form.
pub fn csv(columns: &[(&str, &[f64])]) -> String {
    let mut s = columns.iter().map(|(n, _)| format!("\"{n}\"")).collect::<Vec<_>>().join(",");
    s.push('\n');
    let rows = columns.iter().map(|(_, v)| v.len()).min().unwrap_or(0);
    for r in 0..rows {
        let line: Vec<String> = columns.iter().map(|(_, v)| format!("{:?}", v[r])).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

/// A file that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}")]
pub struct WriteError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

/// Writes `text` to `path` whole, creating its folder: a failed write leaves what was there.
pub fn write(path: &Path, text: &str) -> Result<(), WriteError> {
    write_bytes(path, text.as_bytes())
}

/// [`write`] for bytes.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    crate::files::write(path, bytes).map_err(|e| match e {
        crate::files::FileError::Write { path, source } => WriteError { path, source },
        locked => WriteError { path: path.into(), source: std::io::Error::other(locked.to_string()) },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_a_quoted_header_and_exact_numbers() {
        let c = csv(&[("time", &[0.0, 0.001]), ("zddot", &[1.5, 0.1 + 0.2])]);
        assert_eq!(c, "\"time\",\"zddot\"\n0.0,1.5\n0.001,0.30000000000000004\n");
    }
}

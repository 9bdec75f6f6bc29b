//! `run`: simulate any single FMU or SSP system, like `fmpy simulate`, with inputs from a CSV
//! table and every scalar Float64 output recorded.

use crate::algorithm::{BuildError, SimError, System};
use crate::import::{Fmu, LoadError};
use crate::observer::{Held, Recorder};
use crate::ssp::SspError;
use crate::system::{ComponentSpec, Interface, Order, Problem, SystemSpec};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub struct RunOptions {
    pub file: PathBuf,
    pub start: Vec<(String, String)>,
    pub stop: Option<f64>,
    pub step: Option<f64>,
    pub input: Option<PathBuf>,
    pub output: Option<PathBuf>,
}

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
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("{}: {problem}", .file.display())]
    Invalid { file: PathBuf, problem: Problem },
    #[error("--start {name}: {why}")]
    Start { name: String, why: String },
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// A start value from the command line: true/false, an integer, or a number.
fn value(name: &str, s: &str) -> Result<toml::Value, RunError> {
    match s {
        "true" => Ok(toml::Value::Boolean(true)),
        "false" => Ok(toml::Value::Boolean(false)),
        _ => s
            .parse::<i64>()
            .map(toml::Value::Integer)
            .or_else(|_| s.parse::<f64>().map(toml::Value::Float))
            .map_err(|_| RunError::Start { name: name.into(), why: format!("'{s}' is not a number or true/false") }),
    }
}

/// Why an input table was refused, naming the file and line.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("cannot read input file {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{path}: empty input file")]
    Empty { path: PathBuf },
    #[error("{path}: the first column must be \"time\"")]
    NoTime { path: PathBuf },
    #[error("{path} line {line}: {why}")]
    Row { path: PathBuf, line: usize, why: String },
}

/// Input table: a CSV with a quoted header, time first; values hold until the next row.
pub struct InputTable {
    pub names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl InputTable {
    pub fn load(path: &Path) -> Result<InputTable, InputError> {
        let p = || path.to_path_buf();
        let text = std::fs::read_to_string(path).map_err(|source| InputError::Read { path: p(), source })?;
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or_else(|| InputError::Empty { path: p() })?;
        let names: Vec<String> = header.split(',').map(|h| h.trim().trim_matches('"').to_string()).collect();
        if names.first().map(String::as_str) != Some("time") {
            return Err(InputError::NoTime { path: p() });
        }
        let mut rows: Vec<Vec<f64>> = vec![];
        for (i, l) in lines {
            let row = |why: String| InputError::Row { path: p(), line: i + 1, why };
            let r: Vec<f64> =
                l.split(',').map(|x| x.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| row("not a row of numbers".into()))?;
            if r.len() != names.len() {
                return Err(row(format!("{} values for {} columns", r.len(), names.len())));
            }
            if rows.last().is_some_and(|prev| prev[0] > r[0]) {
                return Err(row("time goes backwards".into()));
            }
            rows.push(r);
        }
        Ok(InputTable { names: names[1..].to_vec(), rows })
    }

    /// The row in force at t (zeros before the first row).
    pub fn at(&self, t: f64) -> Vec<f64> {
        let i = self.rows.partition_point(|r| r[0] <= t + 1e-12).saturating_sub(1);
        self.rows.get(i).map(|r| r[1..].to_vec()).unwrap_or_else(|| vec![0.0; self.names.len()])
    }
}

/// A system of one FMU (Co-Simulation when it has it, else Model Exchange with RK4), its
/// component named after the model; stop time and step from the default experiment unless given.
pub fn single_fmu_spec(file: &Path, stop: Option<f64>, step: Option<f64>) -> Result<SystemSpec, LoadError> {
    let fmu = Fmu::open(file)?;
    let md = &fmu.md;
    let stop = stop.or(md.default_stop).unwrap_or(1.0);
    let step = step.or(md.default_step).unwrap_or(stop / 500.0);
    let mut c = ComponentSpec::new(&md.model_name.replace('.', "_"), std::path::absolute(file).unwrap_or(file.into()));
    if md.cs_identifier.is_none() {
        c.interface = Interface::Me;
    }
    Ok(SystemSpec {
        step,
        stop,
        design: None,
        components: vec![c],
        connections: vec![],
        probes: BTreeMap::new(),
        order: Order::GaussSeidel,
        replay: true,
        base: PathBuf::new(),
    })
}

/// The simulated table as CSV (written to `o.output` too, when given).
pub fn run(o: &RunOptions) -> Result<String, RunError> {
    let ext = o.file.extension().and_then(|e| e.to_str()).unwrap_or("");
    let (mut spec, _keep) = match ext {
        "ssp" => {
            let s = crate::ssp::read(&o.file, o.step.unwrap_or(1e-3))?;
            (s.spec.clone(), Some(s))
        }
        "fmu" => (single_fmu_spec(&o.file, o.stop, o.step)?, None),
        _ => return Err(RunError::Extension(o.file.clone())),
    };
    if let Some(s) = o.stop {
        spec.stop = s;
    }
    if let Some(h) = o.step {
        spec.step = h;
    }
    apply_starts(&mut spec, &o.start)?;
    spec.validate().map_err(|problem| RunError::Invalid { file: o.file.clone(), problem })?;
    let mut sys = System::from_spec(&spec)?;
    let table = o.input.as_ref().map(|p| InputTable::load(p)).transpose()?;
    let inputs = match &table {
        Some(t) => t.names.iter().map(|n| sys.input(n)).collect::<Result<Vec<_>, _>>()?,
        None => vec![],
    };
    let values = |t: f64| table.as_ref().map(|tb| tb.at(t)).unwrap_or_default();
    let mut held = Held { inputs: &inputs, values: &values };
    let mut rec = Recorder::new(sys.outputs());
    sys.simulate(&[], Some(&mut held), &mut rec, true)?;
    let mut names = rec.header();
    if spec.components.len() == 1 {
        let prefix = format!("{}.", spec.components[0].name);
        for n in names.iter_mut() {
            if let Some(s) = n.strip_prefix(&prefix) {
                *n = s.to_string();
            }
        }
    }
    let cols: Vec<Vec<f64>> = (0..names.len()).map(|j| rec.rows.iter().map(|r| r[j]).collect()).collect();
    let refs: Vec<(&str, &[f64])> = names.iter().zip(&cols).map(|(n, c)| (n.as_str(), c.as_slice())).collect();
    let text = csv(&refs);
    if let Some(out) = &o.output {
        write(out, &text)?;
    }
    Ok(text)
}

/// `--start NAME=VALUE`: "component.variable", or "variable" in a one-component system.
fn apply_starts(spec: &mut SystemSpec, start: &[(String, String)]) -> Result<(), RunError> {
    let single = spec.components.len() == 1;
    for (name, v) in start {
        let (comp, var) = match crate::system::split(name) {
            Ok((c, v)) if spec.components.iter().any(|x| x.name == c) => (c.to_string(), v.to_string()),
            _ if single => (spec.components[0].name.clone(), name.clone()),
            _ => return Err(RunError::Start { name: name.clone(), why: "expected component.variable".into() }),
        };
        let value = value(name, v)?;
        let c = spec.components.iter_mut().find(|c| c.name == comp).expect("found above");
        c.start.insert(var, value);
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

/// Writes `text` to `path`, creating its folder.
pub fn write(path: &Path, text: &str) -> Result<(), WriteError> {
    let err = |source| WriteError { path: path.into(), source };
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(err)?;
    }
    std::fs::write(path, text).map_err(err)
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

//! `codesign run`: simulate any single FMU or SSP system, like `fmpy simulate`.

use crate::cosim::System;
use crate::fmu::Fmu;
use crate::system::{ComponentSpec, SystemSpec};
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

/// A start value from the command line: true/false, an integer, or a number.
fn value(s: &str) -> Result<toml::Value, String> {
    match s {
        "true" => Ok(toml::Value::Boolean(true)),
        "false" => Ok(toml::Value::Boolean(false)),
        _ => s.parse::<i64>().map(toml::Value::Integer).or_else(|_| s.parse::<f64>().map(toml::Value::Float)).map_err(|_| format!("--start value '{s}' is not a number or true/false")),
    }
}

/// Input table: a CSV with a quoted header, time first; values hold until the next row.
pub struct InputTable {
    pub names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl InputTable {
    pub fn load(path: &Path) -> Result<InputTable, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read input file {}: {e}", path.display()))?;
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header = lines.next().ok_or_else(|| format!("{}: empty input file", path.display()))?;
        let names: Vec<String> = header.split(',').map(|h| h.trim().trim_matches('"').to_string()).collect();
        if names.first().map(String::as_str) != Some("time") {
            return Err(format!("{}: the first column must be \"time\"", path.display()));
        }
        let mut rows = vec![];
        for (i, l) in lines.enumerate() {
            let r: Result<Vec<f64>, _> = l.split(',').map(|x| x.trim().parse::<f64>()).collect();
            let r = r.map_err(|_| format!("{} line {}: not a row of numbers", path.display(), i + 2))?;
            if r.len() != names.len() {
                return Err(format!("{} line {}: {} values for {} columns", path.display(), i + 2, r.len(), names.len()));
            }
            if rows.last().is_some_and(|p: &Vec<f64>| p[0] > r[0]) {
                return Err(format!("{} line {}: time goes backwards", path.display(), i + 2));
            }
            rows.push(r);
        }
        Ok(InputTable { names: names[1..].to_vec(), rows })
    }

    pub fn at(&self, t: f64) -> Vec<f64> {
        let i = self.rows.partition_point(|r| r[0] <= t + 1e-12).saturating_sub(1);
        self.rows.get(i).map(|r| r[1..].to_vec()).unwrap_or_else(|| vec![0.0; self.names.len()])
    }
}

/// A system of one FMU (Co-Simulation when it has it, else Model Exchange with RK4), its
/// component named after the model; stop time and step from the default experiment unless given.
pub fn single_fmu_spec(file: &Path, stop: Option<f64>, step: Option<f64>) -> Result<SystemSpec, String> {
    let fmu = Fmu::open(file).map_err(|e| e.to_string())?;
    let md = &fmu.md;
    let stop = stop.or(md.default_stop).unwrap_or(1.0);
    let step = step.or(md.default_step).unwrap_or(stop / 500.0);
    let interface = if md.cs_identifier.is_some() { "cs" } else { "me" };
    let c = ComponentSpec {
        name: md.model_name.replace('.', "_"),
        fmu: std::path::absolute(file).map_err(|e| e.to_string())?,
        interface: interface.into(),
        solver: "rk4".into(),
        substeps: 10,
        tolerance: 1e-10,
        start: BTreeMap::new(),
    };
    Ok(SystemSpec { step, stop, design: String::new(), components: vec![c], connections: vec![], probes: Default::default(), order: "gauss-seidel".into(), replay: true, base: PathBuf::new() })
}

pub fn run(o: &RunOptions) -> Result<String, String> {
    let ext = o.file.extension().and_then(|e| e.to_str()).unwrap_or("");
    let (mut spec, _keep) = match ext {
        "ssp" => {
            let s = crate::ssp::read(&o.file, o.step.unwrap_or(1e-3))?;
            (s.spec.clone(), Some(s))
        }
        "fmu" => (single_fmu_spec(&o.file, o.stop, o.step)?, None),
        _ => return Err(format!("{}: expected a .fmu or .ssp file", o.file.display())),
    };
    if let Some(s) = o.stop {
        spec.stop = s;
    }
    if let Some(h) = o.step {
        spec.step = h;
    }
    let single = spec.components.len() == 1;
    for (name, v) in &o.start {
        let (comp, var) = match crate::system::split(name) {
            Ok((c, v)) if spec.components.iter().any(|x| x.name == c) => (c.to_string(), v.to_string()),
            _ if single => (spec.components[0].name.clone(), name.clone()),
            _ => return Err(format!("--start {name}: expected component.variable")),
        };
        let c = spec.components.iter_mut().find(|c| c.name == comp).unwrap();
        c.start.insert(var, value(v)?);
    }
    spec.validate()?;
    let mut sys = System::from_spec(&spec).map_err(|e| e.to_string())?;
    let table = o.input.as_ref().map(|p| InputTable::load(p)).transpose()?;
    let mut driven = vec![];
    if let Some(t) = &table {
        for n in &t.names {
            driven.push(sys.resolve(n)?);
        }
    }
    let inputs = |t: f64| table.as_ref().map(|tb| tb.at(t)).unwrap_or_default();
    let (mut names, rows) = sys.run_table(&[], &driven, &inputs).map_err(|e| e.to_string())?;
    if single {
        let prefix = format!("{}.", spec.components[0].name);
        for n in names.iter_mut() {
            if let Some(s) = n.strip_prefix(&prefix) {
                *n = s.to_string();
            }
        }
    }
    let cols: Vec<Vec<f64>> = (0..names.len()).map(|j| rows.iter().map(|r| r[j]).collect()).collect();
    let refs: Vec<(&str, &[f64])> = names.iter().zip(&cols).map(|(n, c)| (n.as_str(), c.as_slice())).collect();
    let csv = crate::plot::csv(&refs);
    if let Some(out) = &o.output {
        crate::plot::write(out, &csv)?;
    }
    Ok(csv)
}

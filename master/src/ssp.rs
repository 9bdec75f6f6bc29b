//! SSP 1.0: `.ssp` archives with `SystemStructure.ssd` (the format FMPy, libcosim and
//! OMSimulator share). Reading maps components, connections and inline parameter values
//! onto a [`SystemSpec`]; writing exports a system with its FMUs under `resources/`.

use crate::import::archive::{self, ArchiveError};
use crate::import::{Causality, LoadError, VarType};
use crate::system::{split, ComponentSpec, ConnectionSpec, NameError, Order, Problem, SystemSpec};
use quick_xml::events::Event;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why an SSP archive could not be read or written; each names the archive.
#[derive(Debug, thiserror::Error)]
pub enum SspError {
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    #[error("{path}: no SystemStructure.ssd at the archive root")]
    NoSsd { path: PathBuf },
    #[error("{path}: SystemStructure.ssd: {why}")]
    Ssd { path: PathBuf, why: String },
    #[error("{path}: SystemStructure.ssd: {problem}")]
    Invalid { path: PathBuf, problem: Problem },
    #[error(transparent)]
    Load(#[from] LoadError),
    #[error(transparent)]
    Name(#[from] NameError),
    #[error("writing {path}: {why}")]
    Write { path: PathBuf, why: String },
}

/// An opened `.ssp`: the system, and the folder it was extracted to (kept alive with it).
pub struct Ssp {
    pub spec: SystemSpec,
    pub dir: crate::import::archive::Extracted,
}

fn local(name: &[u8]) -> String {
    let s = String::from_utf8_lossy(name);
    s.rsplit(':').next().unwrap_or("").to_string()
}

/// Reads an `.ssp`; `step` is the communication step (SSP 1.0 has no standard place for it).
pub fn read(path: &Path, step: f64) -> Result<Ssp, SspError> {
    let dir = archive::extract(path, "SSP", None)?;
    let ssd = std::fs::read_to_string(dir.path().join("SystemStructure.ssd")).map_err(|_| SspError::NoSsd { path: path.into() })?;
    let mut spec = parse_ssd(&ssd, dir.path(), step).map_err(|e| match e {
        Parsed::Why(why) => SspError::Ssd { path: path.into(), why },
        Parsed::Invalid(problem) => SspError::Invalid { path: path.into(), problem },
    })?;
    spec.archive = Some(path.into());
    Ok(Ssp { spec, dir })
}

/// What went wrong in a SystemStructure.ssd (the caller adds the archive's name).
#[derive(Debug)]
enum Parsed {
    Why(String),
    Invalid(Problem),
}

impl From<String> for Parsed {
    fn from(s: String) -> Parsed {
        Parsed::Why(s)
    }
}

impl From<&str> for Parsed {
    fn from(s: &str) -> Parsed {
        Parsed::Why(s.into())
    }
}

/// A component's `source` as a path inside the archive: relative, normalised, and never
/// leaving the archive's folder (no absolute paths, no URLs, no `..` past the root).
fn source_path(base: &Path, component: &str, source: &str) -> Result<PathBuf, Parsed> {
    let bad = |why: &str| Parsed::Why(format!("component '{component}': source '{source}' {why}"));
    let rel = source.strip_prefix("file:").unwrap_or(source);
    if rel.contains("://") || rel.contains(':') {
        return Err(bad("is not a path inside the archive (URLs and drive letters are refused)"));
    }
    let mut parts: Vec<&str> = vec![];
    for part in rel.split(['/', '\\']) {
        match part {
            "" if parts.is_empty() && rel.starts_with(['/', '\\']) => {
                return Err(bad("is an absolute path; sources are relative to the archive"))
            }
            "" | "." => {}
            ".." => {
                parts.pop().ok_or_else(|| bad("leads outside the archive"))?;
            }
            p => parts.push(p),
        }
    }
    if parts.is_empty() {
        return Err(bad("names no file"));
    }
    Ok(parts.iter().fold(base.to_path_buf(), |p, x| p.join(x)))
}

/// The system being read from the elements of a SystemStructure.ssd.
struct Ssd<'a> {
    base: &'a Path,
    comps: Vec<ComponentSpec>,
    conns: Vec<ConnectionSpec>,
    stop: Option<f64>,
    start: Option<f64>,
    depth_system: usize,
    param: Option<String>,
}

impl Ssd<'_> {
    fn start(&mut self, name: &str, a: &BTreeMap<String, String>) -> Result<(), Parsed> {
        let get = |k: &str| a.get(k).cloned();
        match name {
            "System" => {
                self.depth_system += 1;
                if self.depth_system > 1 {
                    return Err("nested systems are not supported".into());
                }
            }
            "Component" => {
                let n = get("name").ok_or("<Component> without a name")?;
                let src = get("source").ok_or_else(|| format!("component '{n}' has no source"))?;
                let path = source_path(self.base, &n, &src)?;
                self.comps.push(ComponentSpec::new(&n, path));
            }
            "Connection" => {
                let own = "connections to the system's own connectors are not supported";
                let sc = get("startConnector").ok_or("<Connection> without startConnector")?;
                let ec = get("endConnector").ok_or("<Connection> without endConnector")?;
                let (se, ee) = (get("startElement").ok_or(own)?, get("endElement").ok_or(own)?);
                self.conns.push(ConnectionSpec { from: format!("{se}.{sc}"), to: format!("{ee}.{ec}") });
            }
            "Parameter" => self.param = get("name"),
            "Real" | "Integer" | "Boolean" if self.param.is_some() => self.parameter_value(name, get("value"))?,
            "DefaultExperiment" => {
                self.start = get("startTime").and_then(|s| s.parse::<f64>().ok());
                self.stop = get("stopTime").and_then(|s| s.parse::<f64>().ok());
            }
            _ => {}
        }
        Ok(())
    }

    /// The value of the `<Parameter>` being read, as a start value of the last component.
    fn parameter_value(&mut self, ty: &str, value: Option<String>) -> Result<(), Parsed> {
        let p = self.param.clone().unwrap_or_default();
        let c = self.comps.last_mut().ok_or("a parameter value outside a component")?;
        let v = value.ok_or_else(|| format!("parameter '{p}' has no value"))?;
        let val = match ty {
            "Real" => toml::Value::Float(v.parse().map_err(|_| format!("parameter '{p}': '{v}' is not a number"))?),
            "Integer" => toml::Value::Integer(v.parse().map_err(|_| format!("parameter '{p}': '{v}' is not an integer"))?),
            _ => toml::Value::Boolean(v == "true" || v == "1"),
        };
        c.start.insert(p, val);
        Ok(())
    }

    fn end(&mut self, name: &str) {
        if name == "System" {
            self.depth_system = self.depth_system.saturating_sub(1);
        }
        if name == "Parameter" {
            self.param = None;
        }
    }
}

fn parse_ssd(xml: &str, base: &Path, step: f64) -> Result<SystemSpec, Parsed> {
    let mut r = quick_xml::Reader::from_str(xml);
    let mut ssd = Ssd { base, comps: vec![], conns: vec![], stop: None, start: None, depth_system: 0, param: None };
    loop {
        let ev = r.read_event().map_err(|e| format!("XML error at byte {}: {e}", r.buffer_position()))?;
        let e = match &ev {
            Event::Start(e) | Event::Empty(e) => e,
            Event::End(e) => {
                ssd.end(&local(e.name().as_ref()));
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let mut a = BTreeMap::new();
        for at in e.attributes() {
            let at = at.map_err(|e| e.to_string())?;
            a.insert(local(at.key.as_ref()), at.unescape_value().map_err(|e| e.to_string())?.to_string());
        }
        ssd.start(&local(e.name().as_ref()), &a)?;
    }
    let spec = SystemSpec {
        step,
        stop: ssd.stop.unwrap_or(30.0),
        start: ssd.start.unwrap_or(0.0),
        tolerance: None,
        max_steps: crate::system::DEFAULT_MAX_STEPS,
        design: None,
        components: ssd.comps,
        connections: ssd.conns,
        probes: BTreeMap::new(),
        order: Order::GaussSeidel,
        replay: true,
        base: base.to_path_buf(),
        archive: None,
    };
    spec.validate().map_err(Parsed::Invalid)?;
    Ok(spec)
}

/// Writes `out` (.ssp) for `spec`: SystemStructure.ssd and each FMU under resources/.
/// `<ssv:Parameter>` elements, one per line with `indent`: integers as Integer, booleans as
/// Boolean, everything else as Real.
fn parameters<'a>(values: impl Iterator<Item = (&'a str, &'a toml::Value)>, indent: &str) -> String {
    let mut out = String::new();
    for (k, v) in values {
        let (tag, val) = match v {
            toml::Value::Integer(i) => ("Integer", i.to_string()),
            toml::Value::Boolean(b) => ("Boolean", b.to_string()),
            other => ("Real", other.to_string()),
        };
        out.push_str(&format!("{indent}<ssv:Parameter name=\"{k}\"><ssv:{tag} value=\"{val}\"/></ssv:Parameter>\n"));
    }
    out
}

/// An SSP 1.0 parameter values file (.ssv) named `name` with `values`, for a tool to apply to
/// an FMU of a system.
pub fn parameter_values(name: &str, values: &[(&str, toml::Value)]) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"{name}\">\n  <ssv:Parameters>\n{}  </ssv:Parameters>\n</ssv:ParameterSet>\n",
        parameters(values.iter().map(|(k, v)| (*k, v)), "    ")
    )
}

pub fn write(spec: &SystemSpec, out: &Path) -> Result<(), SspError> {
    let mut ssd = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"suspension\">\n  <ssd:System name=\"closed_loop\">\n    <ssd:Elements>\n");
    let mut files: Vec<(String, PathBuf)> = vec![];
    for c in &spec.components {
        let fname = format!("resources/{}.fmu", c.name);
        files.push((fname.clone(), spec.fmu_path(c)));
        ssd.push_str(&format!("      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"{fname}\">\n", c.name));
        let fmu = crate::import::Fmu::open(spec.fmu_path(c))?;
        ssd.push_str("        <ssd:Connectors>\n");
        for v in fmu.md.variables.iter().filter(|v| matches!(v.causality, Causality::Input | Causality::Output) && v.ty == VarType::Float64)
        {
            ssd.push_str(&format!("          <ssd:Connector name=\"{}\" kind=\"{}\"><ssc:Real/></ssd:Connector>\n", v.name, v.causality));
        }
        ssd.push_str("        </ssd:Connectors>\n");
        if !c.start.is_empty() {
            ssd.push_str("        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version=\"1.0\" name=\"start\"><ssv:Parameters>\n");
            ssd.push_str(&parameters(c.start.iter().map(|(k, v)| (k.as_str(), v)), "          "));
            ssd.push_str(
                "        </ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>\n",
            );
        }
        ssd.push_str("      </ssd:Component>\n");
    }
    ssd.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for c in &spec.connections {
        let (a, b) = (split(&c.from)?, split(&c.to)?);
        ssd.push_str(&format!(
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>\n",
            a.0, a.1, b.0, b.1
        ));
    }
    ssd.push_str(&format!("    </ssd:Connections>\n  </ssd:System>\n  <ssd:DefaultExperiment startTime=\"{:?}\" stopTime=\"{:?}\"/>\n</ssd:SystemStructureDescription>\n", spec.start, spec.stop));
    let e = |x: &dyn std::fmt::Display| SspError::Write { path: out.into(), why: x.to_string() };
    // in memory, then written whole: a failed export leaves what was there
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default();
    z.start_file("SystemStructure.ssd", opts).map_err(|x| e(&x))?;
    z.write_all(ssd.as_bytes()).map_err(|x| e(&x))?;
    for (name, src) in files {
        let data = std::fs::read(&src).map_err(|x| e(&format!("{}: {x}", src.display())))?;
        z.start_file(name, opts).map_err(|x| e(&x))?;
        z.write_all(&data).map_err(|x| e(&x))?;
    }
    let bytes = z.finish().map_err(|x| e(&x))?.into_inner();
    crate::files::write(out, &bytes).map_err(|x| e(&x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sources_stay_inside_the_archive() {
        let base = Path::new("/x");
        assert_eq!(source_path(base, "c", "resources/a.fmu").unwrap(), PathBuf::from("/x/resources/a.fmu"));
        assert_eq!(source_path(base, "c", "file:./resources/../b.fmu").unwrap(), PathBuf::from("/x/b.fmu"));
        for bad in ["../../etc/a.fmu", "/abs/a.fmu", "http://host/a.fmu", "file:///abs/a.fmu", "C:\\a.fmu", "./", "resources/../.."] {
            assert!(source_path(base, "c", bad).is_err(), "{bad} accepted");
        }
    }
}

//! Loading any FMU (FMI 2.0 or 3.0, Co-Simulation or Model Exchange).
//!
//! Extraction, library loading and the raw C bindings come from the `fmi` crate; the thin
//! instance layer here (`fmi2.rs`, `fmi3.rs`) adds what the master needs on top of it: FMU
//! states in both standards, the FMU's own log messages in every error, and one
//! version-independent [`Slave`] trait.

pub mod md;
mod fmi2;
mod fmi3;
mod libpython;
mod logcap;

pub use md::{ModelDescription, VarType, Variable};

use std::fmt;
use std::path::{Path, PathBuf};

/// An FMI call that did not return OK/Warning, with what the FMU logged.
#[derive(Clone, Debug)]
pub struct FmiError {
    pub instance: String,
    pub call: String,
    pub status: i32,
    pub messages: Vec<String>,
}

impl FmiError {
    pub fn status_name(&self) -> &'static str {
        match self.status {
            1 => "Warning",
            2 => "Discard",
            3 => "Error",
            4 => "Fatal",
            5 => "Pending",
            _ => "an unknown status",
        }
    }
}

impl fmt::Display for FmiError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}: {} returned {}", self.instance, self.call, self.status_name())?;
        if let Some(m) = self.messages.last() {
            write!(f, ": {m}")?;
        }
        Ok(())
    }
}

impl std::error::Error for FmiError {}

pub type FmiResult<T> = Result<T, FmiError>;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    CoSimulation,
    ModelExchange,
}

/// Events reported by an ME event update.
#[derive(Clone, Copy, Debug, Default)]
pub struct EventUpdate {
    pub needs_update: bool,
    pub terminate: bool,
    pub next_event: Option<f64>,
}

/// One FMU instance, whichever the standard and interface.
pub trait Slave: Send {
    fn name(&self) -> &str;
    fn kind(&self) -> Kind;
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult<()>;
    fn set_real(&mut self, vrs: &[u32], v: &[f64]) -> FmiResult<()>;
    fn get_int(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult<()>;
    fn set_int(&mut self, vrs: &[u32], v: &[i32]) -> FmiResult<()>;
    fn get_bool(&mut self, vrs: &[u32], out: &mut [bool]) -> FmiResult<()>;
    fn set_bool(&mut self, vrs: &[u32], v: &[bool]) -> FmiResult<()>;
    /// setupExperiment (FMI 2.0) + enterInitializationMode.
    fn enter_init(&mut self, start: f64, stop: Option<f64>, tolerance: Option<f64>) -> FmiResult<()>;
    fn exit_init(&mut self) -> FmiResult<()>;
    fn terminate(&mut self) -> FmiResult<()>;
    fn reset(&mut self) -> FmiResult<()>;
    fn do_step(&mut self, t: f64, h: f64) -> FmiResult<()>;
    fn get_state(&mut self) -> FmiResult<usize>;
    fn set_state(&mut self, id: usize) -> FmiResult<()>;
    fn serialize_state(&mut self, id: usize) -> FmiResult<Vec<u8>>;
    fn deserialize_state(&mut self, bytes: &[u8]) -> FmiResult<usize>;
    // Model Exchange
    fn set_time(&mut self, t: f64) -> FmiResult<()>;
    fn set_states(&mut self, x: &[f64]) -> FmiResult<()>;
    fn get_states(&mut self, x: &mut [f64]) -> FmiResult<()>;
    fn get_derivatives(&mut self, dx: &mut [f64]) -> FmiResult<()>;
    fn get_event_indicators(&mut self, z: &mut [f64]) -> FmiResult<()>;
    fn enter_event_mode(&mut self) -> FmiResult<()>;
    fn update_discrete_states(&mut self) -> FmiResult<EventUpdate>;
    fn enter_continuous_time_mode(&mut self) -> FmiResult<()>;
    /// Returns true when the FMU asks for an event.
    fn completed_integrator_step(&mut self) -> FmiResult<bool>;
    /// Raw directional derivative (unknowns x knowns, seeded).
    fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) -> FmiResult<()>;
    /// The FMU's log messages so far (most recent last).
    fn messages(&self) -> Vec<String>;
}

/// Everything that can go wrong before an instance exists.
#[derive(Debug)]
pub struct LoadError(pub String);

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for LoadError {}

/// An opened FMU archive, extracted once into a private temporary folder (removed on drop).
pub struct Fmu {
    pub path: PathBuf,
    pub md: ModelDescription,
    dir: tempfile::TempDir,
}

impl Fmu {
    pub fn open(path: impl AsRef<Path>) -> Result<Fmu, LoadError> {
        let path = path.as_ref().to_path_buf();
        let shown = path.display().to_string();
        let err = |m: String| LoadError(format!("{shown}: {m}"));
        let dir = crate::archive::extract(&path, "FMU").map_err(LoadError)?;
        let xml = std::fs::read(dir.path().join("modelDescription.xml")).map_err(|_| err("the archive has no modelDescription.xml at its root".into()))?;
        let xml = String::from_utf8(xml).map_err(|e| err(format!("modelDescription.xml is not UTF-8 text: {e}")))?;
        let md = ModelDescription::parse(&xml).map_err(|e| err(format!("modelDescription.xml: {e}")))?;
        let fmu = Fmu { path, md, dir };
        for id in [&fmu.md.cs_identifier, &fmu.md.me_identifier].into_iter().flatten() {
            if !fmu.library(id).exists() {
                return Err(err(format!(
                    "no binary for this platform: {} is missing (the FMU was not built for {}-{})",
                    fmu.binary_rel(id).display(),
                    std::env::consts::ARCH,
                    std::env::consts::OS
                )));
            }
        }
        Ok(fmu)
    }

    pub fn dir(&self) -> &Path {
        self.dir.path()
    }

    fn binary_rel(&self, id: &str) -> PathBuf {
        let plat = if self.md.fmi_version == 2 { "linux64" } else { "x86_64-linux" };
        PathBuf::from("binaries").join(plat).join(format!("{id}.so"))
    }

    pub(crate) fn library(&self, id: &str) -> PathBuf {
        self.dir().join(self.binary_rel(id))
    }

    pub(crate) fn resources(&self) -> PathBuf {
        self.dir().join("resources")
    }

    pub fn name(&self) -> &str {
        &self.md.model_name
    }

    /// Resolves a variable by name, with a clear error listing what exists.
    pub fn var(&self, name: &str) -> Result<&Variable, LoadError> {
        self.md.variable(name).ok_or_else(|| {
            let mut names: Vec<&str> = self.md.variables.iter().filter(|v| v.causality != "local").map(|v| v.name.as_str()).collect();
            names.truncate(30);
            LoadError(format!("{}: no variable '{name}' (inputs, outputs and parameters: {})", self.path.display(), names.join(", ")))
        })
    }

    pub fn instantiate(&self, name: &str, kind: Kind, logging: bool) -> Result<Box<dyn Slave>, LoadError> {
        let err = |m: String| LoadError(format!("{}: {m}", self.path.display()));
        let id = match kind {
            Kind::CoSimulation => self.md.cs_identifier.as_ref(),
            Kind::ModelExchange => self.md.me_identifier.as_ref(),
        }
        .ok_or_else(|| err(format!("this FMU does not support {kind:?}")))?;
        if libpython::needs_libpython(&self.library(id)) {
            libpython::ensure_loaded().map_err(err)?;
        }
        match self.md.fmi_version {
            2 => fmi2::Inst::new(self, id, name, kind, logging).map(|s| Box::new(s) as Box<dyn Slave>).map_err(err),
            _ => fmi3::Inst::new(self, id, name, kind, logging).map(|s| Box::new(s) as Box<dyn Slave>).map_err(err),
        }
    }
}

/// `file:` URI of a folder (FMI 2.0 resource location), percent-encoding what URIs reserve.
pub(crate) fn file_uri(p: &Path) -> String {
    let mut s = String::from("file://");
    for b in p.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    if !s.ends_with('/') {
        s.push('/');
    }
    s
}

/// A process-wide counter so that instance names (the FMI 2.0 log key) are unique.
pub(crate) fn unique_name(base: &str) -> String {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    format!("{base}#{}", N.fetch_add(1, Ordering::Relaxed))
}

//! Loading any FMU (FMI 1.0, 2.0 or 3.0, Co-Simulation or Model Exchange).
//!
//! The archive is extracted by [`archive`] and its model description read by [`md`]; the C
//! calls go through the `fmi` crate's raw bindings (generated from the standard's headers),
//! and for FMI 1.0, which that crate lacks, through the few declarations of [`fmi1`].
//! [`fmi1`], [`fmi2`] and [`fmi3`] wrap one instance each behind the version-independent
//! [`Slave`] trait, with the FMU's own log messages kept per instance ([`log`]) for every error.

/// Wrappers of C calls that take the instance and plain arguments and return only a status:
/// one table per standard (`fmi2.rs`, `fmi3.rs`) instead of a hand-written copy of each.
macro_rules! calls {
    // functions `Inst::new` checked the binary exports for this kind: no check per call
    (loaded: $(fn $name:ident($($arg:ident: $ty:ty),*) => $c:ident($($e:expr),*);)*) => {
        $( $crate::import::calls!(@fn false, $name($($arg: $ty),*) => $c($($e),*)); )*
    };
    ($(fn $name:ident($($arg:ident: $ty:ty),*) => $c:ident($($e:expr),*);)*) => {
        $( $crate::import::calls!(@fn true, $name($($arg: $ty),*) => $c($($e),*)); )*
    };
    (@fn $guard:literal, $name:ident($($arg:ident: $ty:ty),*) => $c:ident($($e:expr),*)) => {
        fn $name(&mut self $(, $arg: $ty)*) -> $crate::import::FmiResult<()> {
            if $guard {
                $crate::import::exported(&self.lib.$c, &self.name, stringify!($c))?;
            }
            // SAFETY: the instance is live; each pointer argument comes with its slice's
            // own length, which is what the C function reads or writes.
            let s = unsafe { self.lib.$c(self.c $(, $e)*) };
            self.check(stringify!($c), s)
        }
    };
}
pub(crate) use calls;

pub mod archive;
pub mod elf;
mod fmi1;
mod fmi2;
mod fmi3;
mod libpython;
mod log;
mod marked;
pub use marked::in_call;
pub mod md;
pub mod platform;
/// Units as the standards define them (the `fmi-units` crate, shared with the export side).
pub use fmi_units as units;
pub mod value;

pub use md::{Causality, Experiment, ModelDescription, VarType, Variability, Variable};
pub use value::Value;

use std::path::{Path, PathBuf};

/// The status an FMI function returned (the same numbering in FMI 2.0 and 3.0, where FMI 2.0
/// has Pending and FMI 3.0 does not).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// a number outside both standards
    Unknown(i32),
}

impl Status {
    pub fn from_code(code: i32) -> Status {
        match code {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            n => Status::Unknown(n),
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Status::Unknown(n) => write!(f, "status {n}, which no standard defines"),
            s => write!(f, "{s:?}"),
        }
    }
}

/// An FMI call that did not succeed.
#[derive(Clone, Debug, thiserror::Error)]
pub enum FmiError {
    /// The FMU returned something other than OK or Warning; `messages` is what it logged.
    #[error("{instance}: {call} returned {status}{}", last_message(.messages))]
    Status { instance: String, call: &'static str, status: Status, messages: Vec<String> },
    /// The master refused to make the call: its arguments do not fit what the C function
    /// would read or write.
    #[error("{instance}: {call} not called: {reason}")]
    Arguments { instance: String, call: &'static str, reason: String },
}

fn last_message(m: &[String]) -> String {
    m.last().map(|m| format!(": {m}")).unwrap_or_default()
}

impl FmiError {
    /// The status the FMU returned, if it was called.
    pub fn status(&self) -> Option<Status> {
        match self {
            FmiError::Status { status, .. } => Some(*status),
            FmiError::Arguments { .. } => None,
        }
    }
}

pub type FmiResult<T> = Result<T, FmiError>;

/// Everything that can go wrong before an instance exists; each names the FMU file.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error(transparent)]
    Archive(#[from] archive::ArchiveError),
    #[error("{path}: the archive has no modelDescription.xml at its root")]
    NoModelDescription { path: PathBuf },
    #[error("{path}: modelDescription.xml has {size_mb} MB, more than {limit_mb} MB; raise --max-model-description-mb if it is meant to")]
    ModelDescriptionTooLarge { path: PathBuf, size_mb: u64, limit_mb: u64 },
    #[error("{path}: modelDescription.xml: {source}")]
    ModelDescription { path: PathBuf, source: md::MdError },
    #[error("{path}: no binary for this platform: {binary} is missing (the FMU was not built for {platform})")]
    NoBinary { path: PathBuf, binary: PathBuf, platform: String },
    #[error("{path}: this FMU does not support {kind}")]
    NoInterface { path: PathBuf, kind: Kind },
    #[error("{path}: the binary {} cannot be loaded: {why}", .binary.display())]
    Binary { path: PathBuf, binary: PathBuf, why: elf::ElfError },
    #[error("{path}: cannot load the binary of '{identifier}': {reason}")]
    Library { path: PathBuf, identifier: String, reason: String },
    #[error("{path}: the binary {} does not export {}, which {kind} needs (built without them, or with a function-name prefix?)", .binary.display(), .functions.join(", "))]
    MissingFunctions { path: PathBuf, binary: PathBuf, kind: Kind, functions: Vec<String> },
    #[error("{path}: {call} failed{}", last_message(.messages))]
    Instantiate { path: PathBuf, call: &'static str, messages: Vec<String> },
    #[error("{path}: {what} contains a NUL character")]
    Nul { path: PathBuf, what: &'static str },
    #[error("{path}: no variable '{name}' ({known})")]
    NoVariable { path: PathBuf, name: String, known: String },
    #[error("{path}: '{name}' is a negated alias (FMI 1.0) of '{of}', whose value is minus its own: name '{of}' instead")]
    NegatedAlias { path: PathBuf, name: String, of: String },
    #[error("{path}: this FMU's binary needs libpython, which could not be loaded ({reason}); set CODESIGN_LIBPYTHON=/path/to/libpython3.X.so, or start the program with LD_PRELOAD set to it")]
    LibPython { path: PathBuf, reason: String },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    CoSimulation,
    ModelExchange,
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(match self {
            Kind::CoSimulation => "Co-Simulation",
            Kind::ModelExchange => "Model Exchange",
        })
    }
}

/// What an ME event update reported.
#[derive(Clone, Copy, Debug, Default)]
pub struct EventUpdate {
    pub needs_update: bool,
    pub terminate: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event: Option<f64>,
}

/// What a Co-Simulation step reported (FMI 3.0; FMI 2.0 steps report nothing of it).
#[derive(Clone, Copy, Debug, Default)]
pub struct StepResult {
    pub event_needed: bool,
    pub terminate: bool,
    pub early_return: bool,
    pub last_time: f64,
}

/// One FMU instance, whichever the standard and interface.
pub trait Slave: Send {
    fn name(&self) -> &str;
    fn kind(&self) -> Kind;
    /// Whether a run after the first resets this instance (FMI 2.0, 3.0) or needs a fresh one
    /// (FMI 1.0: Model Exchange has no reset, and a Co-Simulation slave resets only before
    /// it terminates).
    fn can_reset(&self) -> bool {
        true
    }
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
    fn do_step(&mut self, t: f64, h: f64) -> FmiResult<StepResult>;
    fn get_state(&mut self) -> FmiResult<usize>;
    fn set_state(&mut self, id: usize) -> FmiResult<()>;
    fn serialize_state(&mut self, id: usize) -> FmiResult<Vec<u8>>;
    fn deserialize_state(&mut self, bytes: &[u8]) -> FmiResult<usize>;
    // Model Exchange
    fn set_time(&mut self, t: f64) -> FmiResult<()>;
    fn set_states(&mut self, x: &[f64]) -> FmiResult<()>;
    fn get_states(&mut self, x: &mut [f64]) -> FmiResult<()>;
    fn get_derivatives(&mut self, dx: &mut [f64]) -> FmiResult<()>;
    fn get_nominals(&mut self, x: &mut [f64]) -> FmiResult<()>;
    fn get_event_indicators(&mut self, z: &mut [f64]) -> FmiResult<()>;
    fn enter_event_mode(&mut self) -> FmiResult<()>;
    fn update_discrete_states(&mut self) -> FmiResult<EventUpdate>;
    fn enter_continuous_time_mode(&mut self) -> FmiResult<()>;
    /// (enter event mode, terminate simulation)
    fn completed_integrator_step(&mut self) -> FmiResult<(bool, bool)>;
    /// d(unknowns)/d(knowns) * seed; `seed` has one value per known, `out` one per unknown.
    fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) -> FmiResult<()>;
    /// `n` values of variables `vrs` of type `ty` (arrays give several each).
    fn get_typed(&mut self, ty: VarType, vrs: &[u32], n: usize) -> FmiResult<Vec<Value>>;
    /// Sets variables `vrs` of type `ty` (arrays take several values each).
    fn set_typed(&mut self, ty: VarType, vrs: &[u32], values: &[Value]) -> FmiResult<()>;
    /// FMI 3.0 configuration mode, where structural parameters are set.
    fn enter_configuration_mode(&mut self) -> FmiResult<()>;
    fn exit_configuration_mode(&mut self) -> FmiResult<()>;
    /// Continuous states and event indicators now (FMI 3.0 asks the instance: array sizes
    /// follow its structural parameters; FMI 2.0 has the model description's counts).
    fn number_of_states(&mut self) -> FmiResult<usize>;
    fn number_of_event_indicators(&mut self) -> FmiResult<usize>;
    /// The FMU's log messages so far (most recent last).
    fn messages(&self) -> Vec<String>;
}

/// An opened FMU archive, extracted once into a private temporary folder (removed on drop).
pub struct Fmu {
    pub path: PathBuf,
    pub md: ModelDescription,
    dir: archive::Extracted,
}

/// The model description of the FMU archive at `path`, read without extracting anything else
/// (for checks before a build; [`Fmu::open`] is what runs it). None when it cannot be read:
/// the build that follows says why.
pub fn peek_model_description(path: &Path) -> Option<ModelDescription> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).ok()?).ok()?;
    let entry = zip.by_name("modelDescription.xml").ok()?;
    let limit = archive::max_model_description();
    let mut xml = vec![];
    std::io::Read::read_to_end(&mut std::io::Read::take(entry, limit + 1), &mut xml).ok()?;
    if xml.len() as u64 > limit {
        return None;
    }
    ModelDescription::parse_bytes(&xml).ok()
}

/// What a run of an FMU needs from its archive: the model description, resources/ and this
/// platform's binaries (not the sources, the documentation, other platforms' binaries, extra/).
fn needed(rel: &Path) -> bool {
    let bin = Path::new("binaries");
    rel == Path::new("modelDescription.xml")
        || rel.starts_with("resources")
        || rel.starts_with(bin.join(platform::fmi2_folder()))
        || rel.starts_with(bin.join(platform::fmi3_folder()))
}

impl Fmu {
    pub fn open(path: impl AsRef<Path>) -> Result<Fmu, LoadError> {
        let path = path.as_ref().to_path_buf();
        let dir = archive::extract(&path, "FMU", Some(&needed))?;
        let md_path = dir.path().join("modelDescription.xml");
        let size = std::fs::metadata(&md_path).map_err(|_| LoadError::NoModelDescription { path: path.clone() })?.len();
        let limit = archive::max_model_description();
        if size > limit {
            return Err(LoadError::ModelDescriptionTooLarge { path, size_mb: size >> 20, limit_mb: limit >> 20 });
        }
        let xml = std::fs::read(&md_path).map_err(|_| LoadError::NoModelDescription { path: path.clone() })?;
        let md = ModelDescription::parse_bytes(&xml).map_err(|source| LoadError::ModelDescription { path: path.clone(), source })?;
        let fmu = Fmu { path, md, dir };
        for id in [&fmu.md.cs_identifier, &fmu.md.me_identifier].into_iter().flatten() {
            if !fmu.library(id).exists() {
                return Err(LoadError::NoBinary { path: fmu.path.clone(), binary: fmu.binary_rel(id), platform: platform::describe() });
            }
        }
        Ok(fmu)
    }

    pub fn dir(&self) -> &Path {
        self.dir.path()
    }

    fn binary_rel(&self, id: &str) -> PathBuf {
        platform::binary(self.md.fmi_version, id)
    }

    pub fn library(&self, id: &str) -> PathBuf {
        self.dir().join(self.binary_rel(id))
    }

    pub fn resources(&self) -> PathBuf {
        self.dir().join("resources")
    }

    pub fn name(&self) -> &str {
        &self.md.model_name
    }

    /// Resolves a variable by name, with a clear error: the names nearest to it, an array's
    /// element named of an FMI 3.0 array, and the first of what exists.
    pub fn var(&self, name: &str) -> Result<&Variable, LoadError> {
        if let Some(v) = self.md.variable(name).filter(|v| v.negated) {
            let of = v.alias_of.clone().unwrap_or_else(|| format!("value reference {}", v.vr));
            return Err(LoadError::NegatedAlias { path: self.path.clone(), name: name.into(), of });
        }
        self.md.variable(name).ok_or_else(|| {
            let all: Vec<&str> = self.md.variables.iter().map(|v| v.name.as_str()).collect();
            let mut known = String::new();
            if let Some(v) = name.split_once('[').and_then(|(base, _)| self.md.variable(base)).filter(|v| !v.dims.is_empty()) {
                known.push_str(&format!("'{}' is an array: name it whole, which gives a column per element; ", v.name));
            }
            let near = nearest(name, &all);
            if !near.is_empty() {
                known.push_str(&format!("nearest: {}; ", near.join(", ")));
            }
            let mut names: Vec<&str> =
                self.md.variables.iter().filter(|v| v.causality != Causality::Local).map(|v| v.name.as_str()).collect();
            let more = names.len().saturating_sub(30);
            names.truncate(30);
            known.push_str(&format!("inputs, outputs and parameters: {}", names.join(", ")));
            if more > 0 {
                known.push_str(&format!(" and {more} more"));
            }
            LoadError::NoVariable { path: self.path.clone(), name: name.into(), known }
        })
    }

    pub fn instantiate(&self, name: &str, kind: Kind, logging: bool) -> Result<Box<dyn Slave>, LoadError> {
        let id = match kind {
            Kind::CoSimulation => self.md.cs_identifier.as_ref(),
            Kind::ModelExchange => self.md.me_identifier.as_ref(),
        }
        .ok_or_else(|| LoadError::NoInterface { path: self.path.clone(), kind })?;
        let python = libpython::needs_libpython(&self.library(id));
        if python {
            libpython::ensure_loaded().map_err(|reason| LoadError::LibPython { path: self.path.clone(), reason })?;
        }
        let file = self.path.file_name().map_or_else(|| self.path.display().to_string(), |f| f.to_string_lossy().into_owned());
        let label = format!("instance '{name}' of {file}").into_boxed_str();
        let inst = {
            let _in = marked::call(&label, "Instantiate");
            match self.md.fmi_version {
                1 => fmi1::Inst::new(self, id, name, kind, logging).map(|s| Box::new(s) as Box<dyn Slave>),
                2 => fmi2::Inst::new(self, id, name, kind, logging).map(|s| Box::new(s) as Box<dyn Slave>),
                _ => fmi3::Inst::new(self, id, name, kind, logging).map(|s| Box::new(s) as Box<dyn Slave>),
            }?
        };
        if python {
            libpython::attach_thread();
        }
        Ok(Box::new(marked::Marked::new(inst, label)))
    }
}

/// The binary of `id`, its header checked (an ELF shared library for this platform), loaded
/// by `open` (each standard's own loader).
pub(crate) fn load_binary<T, E: std::fmt::Display>(
    fmu: &Fmu,
    id: &str,
    open: impl FnOnce(PathBuf) -> Result<T, E>,
) -> Result<T, LoadError> {
    let path = &fmu.path;
    elf::check(&fmu.library(id)).map_err(|why| LoadError::Binary { path: path.clone(), binary: fmu.binary_rel(id), why })?;
    open(fmu.library(id)).map_err(|e| LoadError::Library { path: path.clone(), identifier: id.into(), reason: e.to_string() })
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

/// Runs an fmiInstantiate call while no other thread of this process instantiates.
/// FMUs that start an embedded runtime on their first instantiation are not safe when two
/// threads do it at once: pythonfmu's Py_Initialize raced into "Fatal Python error:
/// pyinit_core_reconfigure" or heap corruption in about 1 of 6 sweeps with two threads.
/// Instantiation happens once per instance, so the lock costs nothing measurable.
pub(crate) fn one_at_a_time<T>(instantiate: impl FnOnce() -> T) -> T {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    // a thread that panicked while holding it left nothing half-done that the lock guards
    let _held = LOCK.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    instantiate()
}

/// A process-wide counter so that instance names are unique (messages name the instance).
pub(crate) fn unique_name(base: &str) -> String {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    format!("{base}#{}", N.fetch_add(1, Ordering::Relaxed))
}

/// A call's status as a result: Ok for OK and Warning, otherwise the error with the messages
/// the instance logged. Inlined at every call: the master makes several calls per step.
#[inline(always)]
pub(crate) fn checked(ok: bool, instance: &str, sink: &log::Sink, call: &'static str, status: i32) -> FmiResult<()> {
    if ok {
        Ok(())
    } else {
        Err(failed(instance, sink, call, status))
    }
}

#[cold]
#[inline(never)]
fn failed(instance: &str, sink: &log::Sink, call: &'static str, status: i32) -> FmiError {
    FmiError::Status { instance: instance.to_string(), call, status: Status::from_code(status), messages: sink.all() }
}

#[cold]
/// A string an FMU returned (null: empty).
///
/// # Safety
/// `p` is null or points to a NUL-terminated string that stays valid for the call.
pub(crate) unsafe fn c_text(p: *const std::ffi::c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: not null, and NUL-terminated by the caller's contract
    unsafe { std::ffi::CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// The functions of every communication step of one standard, their addresses read once at
/// load: the bindings' wrappers look each one up again (and panic without it) on every call.
pub(crate) struct Hot<G, S, D> {
    pub get_real: G,
    pub set_real: S,
    /// Co-Simulation only
    pub do_step: Option<D>,
}

impl<G: Copy, S: Copy, D: Copy> Hot<G, S, D> {
    /// None when the getter or the setter is missing.
    pub(crate) fn of<E>(get: &Result<G, E>, set: &Result<S, E>, step: &Result<D, E>) -> Option<Self> {
        Some(Hot { get_real: *get.as_ref().ok()?, set_real: *set.as_ref().ok()?, do_step: step.as_ref().ok().copied() })
    }
}

/// A function the FMU's binary does not export is refused before the call (the bindings
/// would panic on it).
#[inline(always)]
pub(crate) fn exported<F, E>(f: &Result<F, E>, instance: &str, call: &'static str) -> FmiResult<()> {
    if f.is_ok() {
        Ok(())
    } else {
        Err(not_exported(instance, call))
    }
}

#[cold]
#[inline(never)]
pub(crate) fn not_exported(instance: &str, call: &'static str) -> FmiError {
    arguments(instance, call, "the FMU's binary does not export this function".into())
}

/// The names of the functions in `found` (name, exported) that are missing.
pub(crate) fn missing(found: &[(&'static str, bool)]) -> Vec<String> {
    found.iter().filter(|(_, ok)| !ok).map(|(n, _)| n.to_string()).collect()
}

/// The memory callbacks of FMI 1.0 and 2.0.
pub(crate) unsafe extern "C" fn alloc(n: usize, size: usize) -> *mut std::ffi::c_void {
    // SAFETY: calloc with any sizes is defined (null on failure)
    unsafe { libc::calloc(n, size) }
}

pub(crate) unsafe extern "C" fn free(p: *mut std::ffi::c_void) {
    // SAFETY: the FMU frees only what `alloc` gave it (or null)
    unsafe { libc::free(p) }
}

/// FMI 1.0 and 2.0 take one count for the value references and the values. Inlined into
/// every get and set (a call with its error path's frame cost 22 instructions).
#[inline(always)]
pub(crate) fn same_len(instance: &str, call: &'static str, vrs: usize, values: usize) -> FmiResult<()> {
    if vrs == values {
        return Ok(());
    }
    Err(lengths_differ(instance, call, vrs, values))
}

#[cold]
#[inline(never)]
fn lengths_differ(instance: &str, call: &'static str, vrs: usize, values: usize) -> FmiError {
    arguments(instance, call, format!("{vrs} value references but room for {values} values"))
}

/// The String calls of a standard with scalar variables only (FMI 1.0 and 2.0), for
/// [`scalar_get_typed`] and [`scalar_set_typed`].
pub(crate) trait ScalarStrings: Slave {
    const STANDARD: &'static str;
    /// the names errors give the calls: get (any type), set (any type), setReal,
    /// setInteger, setString
    const CALLS: [&'static str; 5];
    fn get_strings(&mut self, vrs: &[u32]) -> FmiResult<Vec<String>>;
    fn set_strings(&mut self, vrs: &[u32], values: &[std::ffi::CString]) -> FmiResult<()>;
}

/// `get_typed` of FMI 1.0 and 2.0: Real, Integer (and Enumeration), Boolean, String.
pub(crate) fn scalar_get_typed<S: ScalarStrings>(s: &mut S, ty: VarType, vrs: &[u32], n: usize) -> FmiResult<Vec<Value>> {
    same_len(s.name(), S::CALLS[0], vrs.len(), n)?;
    match ty {
        VarType::Float64 => {
            let mut b = vec![0.0; n];
            s.get_real(vrs, &mut b)?;
            Ok(b.into_iter().map(Value::Float).collect())
        }
        VarType::Int32 | VarType::Enumeration => {
            let mut b = vec![0; n];
            s.get_int(vrs, &mut b)?;
            Ok(b.into_iter().map(|x| Value::Int(x as i64)).collect())
        }
        VarType::Boolean => {
            let mut b = vec![false; n];
            s.get_bool(vrs, &mut b)?;
            Ok(b.into_iter().map(Value::Bool).collect())
        }
        VarType::String => Ok(s.get_strings(vrs)?.into_iter().map(Value::Str).collect()),
        other => Err(arguments(s.name(), S::CALLS[0], format!("{} has no {other:?} variables", S::STANDARD))),
    }
}

/// `set_typed` of FMI 1.0 and 2.0.
pub(crate) fn scalar_set_typed<S: ScalarStrings>(s: &mut S, ty: VarType, vrs: &[u32], values: &[Value]) -> FmiResult<()> {
    let name = s.name().to_string();
    let refuse = |call, why: String| arguments(&name, call, why);
    match ty {
        VarType::Float64 => {
            let f = values
                .iter()
                .map(|v| v.as_f64().ok_or_else(|| refuse(S::CALLS[2], format!("{v:?} is not a number"))))
                .collect::<FmiResult<Vec<_>>>()?;
            s.set_real(vrs, &f)
        }
        VarType::Int32 | VarType::Enumeration => {
            let ints = values
                .iter()
                .map(|v| value::in_range(v, i32::MIN as i128, i32::MAX as i128, "an Integer").map(|x| x as i32))
                .collect::<Result<Vec<_>, _>>();
            s.set_int(vrs, &ints.map_err(|e| refuse(S::CALLS[3], e.to_string()))?)
        }
        VarType::Boolean => {
            let b: Vec<bool> = values.iter().map(|v| v.as_f64().is_some_and(|x| x != 0.0)).collect();
            s.set_bool(vrs, &b)
        }
        VarType::String => {
            let owned = values
                .iter()
                .map(|v| match v {
                    Value::Str(t) => std::ffi::CString::new(t.as_str()).map_err(|_| refuse(S::CALLS[4], format!("{t:?} contains a NUL"))),
                    other => Err(refuse(S::CALLS[4], format!("{other:?} is not text"))),
                })
                .collect::<FmiResult<Vec<_>>>()?;
            s.set_strings(vrs, &owned)
        }
        other => Err(refuse(S::CALLS[1], format!("{} has no {other:?} variables", S::STANDARD))),
    }
}

/// (name, exported) of each binding function named.
macro_rules! exports {
    ($lib:expr; $($f:ident),* $(,)?) => {
        [$((stringify!($f), $lib.$f.is_ok())),*]
    };
}
use exports;

pub(crate) fn arguments(instance: &str, call: &'static str, reason: String) -> FmiError {
    FmiError::Arguments { instance: instance.to_string(), call, reason }
}

/// A C string of `s` for an FMI call, or the error naming what held a NUL.
pub(crate) fn c_string(s: &str, path: &Path, what: &'static str) -> Result<std::ffi::CString, LoadError> {
    std::ffi::CString::new(s).map_err(|_| LoadError::Nul { path: path.to_path_buf(), what })
}

/// Up to 5 of `names` nearest to `name` (edit distance at most a third of its length, at
/// least 1; case ignored), nearest first.
fn nearest<'a>(name: &str, names: &[&'a str]) -> Vec<&'a str> {
    let lower = |s: &str| s.to_lowercase().chars().collect::<Vec<char>>();
    let want = lower(name);
    let limit = (want.len() / 3).max(1);
    let mut scored: Vec<(usize, &str)> = names
        .iter()
        .filter_map(|n| {
            let d = edit_distance(&want, &lower(n));
            (d <= limit).then_some((d, *n))
        })
        .collect();
    scored.sort();
    scored.dedup_by(|a, b| a.1 == b.1);
    scored.into_iter().take(5).map(|(_, n)| n).collect()
}

/// Levenshtein distance.
fn edit_distance(a: &[char], b: &[char]) -> usize {
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != cb)).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod near_tests {
    use super::nearest;

    #[test]
    fn the_nearest_names_come_first_and_far_ones_not_at_all() {
        let names = ["zddot", "zdot", "z", "theta", "u_fr", "A[1,1]"];
        assert_eq!(nearest("zddt", &names), ["zddot", "zdot"]);
        assert_eq!(nearest("U_FR", &names), ["u_fr"]);
        assert_eq!(nearest("a[1,2]", &names), ["A[1,1]"]);
        assert!(nearest("pressure", &names).is_empty());
    }
}

#[cfg(test)]
mod open_tests {
    use super::*;
    use std::io::Write;

    /// An FMU opened for a run extracts its model description, resources/ and this platform's
    /// binaries only: not the sources, the documentation, other platforms' binaries.
    #[test]
    fn only_what_a_run_needs_is_extracted() {
        let dir = tempfile::tempdir().unwrap();
        let fmu = dir.path().join("m.fmu");
        let md = r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><CoSimulation modelIdentifier="m"/>
          <ModelVariables><ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable></ModelVariables>
          <ModelStructure><Outputs><Unknown index="1"/></Outputs></ModelStructure></fmiModelDescription>"#;
        let mut z = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
        let here = format!("binaries/{}/m.so", platform::fmi2_folder());
        for (name, text) in [
            ("modelDescription.xml", md),
            ("resources/data.txt", "1"),
            (here.as_str(), "ELF"),
            ("binaries/win64/m.dll", "MZ"),
            ("sources/model.c", "int x;"),
            ("documentation/index.html", "<p/>"),
        ] {
            z.start_file(name, zip::write::SimpleFileOptions::default()).unwrap();
            z.write_all(text.as_bytes()).unwrap();
        }
        z.finish().unwrap();
        let f = Fmu::open(&fmu).unwrap();
        let there = |r: &str| f.dir().join(r).exists();
        assert!(there("modelDescription.xml") && there("resources/data.txt") && there(&here));
        assert!(!there("binaries/win64") && !there("sources") && !there("documentation"));
    }

    /// An FMI 1.0 negated alias is refused by name, naming the variable to use instead (its
    /// value would read with the wrong sign); its binary is in FMI 2.0's platform folder.
    #[test]
    fn a_negated_alias_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let fmu = dir.path().join("n.fmu");
        let md = r#"<fmiModelDescription fmiVersion="1.0" modelName="n" modelIdentifier="n" guid="g" numberOfContinuousStates="0">
          <ModelVariables><ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
          <ScalarVariable name="minus_y" valueReference="1" alias="negatedAlias"><Real/></ScalarVariable></ModelVariables></fmiModelDescription>"#;
        let mut z = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
        for (name, text) in [("modelDescription.xml", md), (&*format!("binaries/{}/n.so", platform::fmi2_folder()), "ELF")] {
            z.start_file(name, zip::write::SimpleFileOptions::default()).unwrap();
            z.write_all(text.as_bytes()).unwrap();
        }
        z.finish().unwrap();
        let f = Fmu::open(&fmu).unwrap();
        assert_eq!(f.var("y").unwrap().vr, 1);
        let e = f.var("minus_y").unwrap_err().to_string();
        assert!(e.contains("'minus_y' is a negated alias (FMI 1.0) of 'y'") && e.contains("name 'y' instead"), "{e}");
    }
}

//! Generic FMI 2.0 / 3.0 export layer.
//!
//! A model describes itself with a [`ModelInfo`] (its variable table: the one source of
//! truth for the C API and for both `modelDescription.xml` files) and implements the small
//! [`Model`] trait: what its outputs are, what a communication step does, its derivatives
//! and its time events. [`export_fmu!`] then provides every FMI 2.0 and FMI 3.0 C function,
//! each standard's state machine, logging through the host's callback, FMU state
//! get/set/serialize, reset, and a `catch_unwind` around every entry point.
//!
//! All of a model's dynamic state lives in [`Values`] (variable values and the model's
//! internal slots), so FMU states are plain copies of it; a model's own struct holds only
//! caches derived from parameters, rebuilt by [`Model::prepare`].

#[doc(hidden)]
pub mod common;
pub mod fmi2;
pub mod fmi3;
mod info;
mod instance;
#[cfg(feature = "package")]
pub mod package;
pub mod xml;

pub use info::*;
pub use instance::{Instance, InstantiateError, Interface, Mode, Status};

/// The C header types of both standards (bindgen output of the `fmi-sys` crate), which every
/// exported function is declared with and checked against.
pub use fmi_sys::{fmi2 as fmi2_sys, fmi3 as fmi3_sys};

/// Times closer than this are the same instant [s]: communication points against the
/// instance's time, sample and event times of the models.
pub const TIME_EPS: f64 = 1e-9;

/// A status as both standards return it (`fmi2Status` and `fmi3Status` are the same C type).
pub type CStatus = fmi2_sys::fmi2Status;
const _: fn(fmi3_sys::fmi3Status) -> CStatus = |s| s;

/// Why a model refused to be built, to take its parameters or to compute; the template logs
/// it through the host's callback and returns Error.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("cannot read resource {path}: {source}")]
    Resource { path: std::path::PathBuf, source: std::io::Error },
    #[error("resource {file}: {reason}")]
    File { file: String, reason: String },
    #[error("{name} = {value}: {reason}")]
    Parameter { name: String, value: f64, reason: String },
    #[error("{name} became {value} at t = {t} s ({reason})")]
    Diverged { name: String, value: f64, t: f64, reason: &'static str },
    /// like `Diverged`, found before any state changed: the instance stays usable
    #[error("{name} would become {value} at t = {t} s ({reason}); the step was not taken")]
    Step { name: String, value: f64, t: f64, reason: &'static str },
}

/// Values of all variables (one f64 per scalar element; Integer and Boolean stored exactly as
/// f64) followed by the model's internal slots.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Values(pub Vec<f64>);

impl Values {
    #[inline]
    pub fn get(&self, v: VarId) -> f64 {
        self.0[v.slot]
    }
    #[inline]
    pub fn set(&mut self, v: VarId, x: f64) {
        self.0[v.slot] = x;
    }
    #[inline]
    pub fn slice(&self, v: VarId) -> &[f64] {
        &self.0[v.slot..v.slot + v.len]
    }
    #[inline]
    pub fn slice_mut(&mut self, v: VarId) -> &mut [f64] {
        &mut self.0[v.slot..v.slot + v.len]
    }
    #[inline]
    pub fn int(&self, v: VarId) -> i64 {
        self.0[v.slot] as i64
    }
    #[inline]
    pub fn flag(&self, v: VarId) -> bool {
        self.0[v.slot] != 0.0
    }
}

/// Everything a model implements; the template does the rest.
pub trait Model: Sized + Send + 'static {
    /// Builds the model (its variable table and default values) from the FMU's resources
    /// folder; `None` when the host gave none, in which case embedded defaults apply.
    fn new(resources: Option<&std::path::Path>) -> Result<Self, ModelError>;
    fn info(&self) -> &ModelInfo;
    /// Checks parameters and rebuilds caches; called when leaving initialization mode and
    /// after an FMU state is restored. Must be cheap when nothing changed.
    fn prepare(&mut self, v: &mut Values) -> Result<(), ModelError>;
    /// Sets internal slots to their initial values (at instantiation and reset), after the
    /// start values of the variables are in place.
    fn init_internal(&mut self, _v: &mut Values) {}
    /// Values may have changed behind the model's back (reset, FMU state restored): drop any
    /// cache of parameters that `prepare` would not rebuild before the next use.
    fn invalidate(&mut self) {}
    /// Told once, at instantiation, which interface the instance serves.
    fn configure(&mut self, _interface: Interface) {}
    /// Computes outputs, derivatives and calculated values at time `t` from states, inputs
    /// and discrete states. Called before any get when something changed.
    fn outputs(&mut self, v: &mut Values, t: f64);
    /// Co-Simulation: advances from `t` to `t + h`.
    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), ModelError>;
    /// Model Exchange: `dx/dt`, in the order of [`ModelInfo::states`].
    fn derivatives(&mut self, _v: &Values, _dx: &mut [f64]) {}
    /// Model Exchange: handles the time event at `t` (the template calls it in event mode)
    /// and returns the next event time.
    fn event(&mut self, _v: &mut Values, _t: f64) -> Result<Option<f64>, ModelError> {
        Ok(None)
    }
    /// d(unknown slot)/d(known slot), for FMUs that provide directional derivatives.
    fn partial(&self, _v: &Values, _unknown: usize, _known: usize) -> Option<f64> {
        None
    }
}

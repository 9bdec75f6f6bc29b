//! The instance behind both C APIs: its data, construction and logging here; the state
//! machines in [`state`], value access in [`access`], FMU states in [`fmustate`] and the
//! helpers of the C entry points in [`cabi`]. `fmi2.rs` and `fmi3.rs` only translate C calls.

mod access;
pub mod cabi;
mod fmustate;
mod state;

pub use access::{get_values, set_values};
pub use fmustate::Core;
pub use state::Mode;

use crate::{Causality, Initial, Model, ModelError, Type, Values, Var, TIME_EPS};
use state::settable_modes;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

impl std::fmt::Display for Interface {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(match self {
            Interface::ModelExchange => "Model Exchange",
            Interface::CoSimulation => "Co-Simulation",
        })
    }
}

/// Same numbering in fmi2Status and fmi3Status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

pub type Logger = Box<dyn Fn(Status, &str, &str)>;

/// Why an instance could not be made (logged by the instantiate functions).
#[derive(Debug, thiserror::Error)]
pub enum InstantiateError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("instantiation token/GUID '{given}' does not match this binary's '{expected}': the modelDescription.xml is not the one this library was built for")]
    Token { given: String, expected: String },
}

pub struct Instance<M: Model> {
    pub name: String,
    pub interface: Interface,
    pub fmi_version: u8,
    pub model: M,
    pub core: Core,
    dirty: bool,
    needs_prepare: bool,
    logger: Logger,
    pub logging_on: bool,
    /// Indexed by value reference of this instance's standard: FMI 2.0 has one per element,
    /// FMI 3.0 one per variable. Flat, so get/set touch nothing else.
    refs: Vec<Ref>,
}

/// What get/set need to know about one value reference (40 bytes: a set touches one line).
#[derive(Clone, Copy, Debug)]
struct Ref {
    var: u32,
    elem: u32,
    slot: u32,
    len: u32,
    ty: Type,
    causality: Causality,
    /// bit `mode as u16` set: the value may be set in that mode
    settable: u16,
    /// the hot paths' one-word test, see [`scalar_key`]
    scalar: u32,
    /// the bounds, clamped to the finite numbers: `min <= x <= max` then also says that x is
    /// finite, one test fewer for every value a host sets
    min: f64,
    max: f64,
}

const _: () = assert!(std::mem::size_of::<Ref>() == 40, "a Ref spans 40 bytes");

/// The bit of `ty` in [`Ref::scalar`].
#[inline(always)]
fn type_bit(ty: Type) -> u32 {
    1 << (16 + ty as u32)
}

/// In [`Ref::scalar`]: the variable is a parameter (setting it means preparing again).
const PARAMETER_BIT: u32 = 1 << 24;

/// [`Ref::scalar`] of a reference to one value of a variable: the modes it may be set in
/// (bits 0-15), its type's bit and whether it is a parameter; 0 for an array element range
/// or an unused reference, which take the general paths. A get or set of scalars then tests
/// one word per value instead of the reference's kind, type, length and modes.
fn scalar_key(ty: Type, causality: Causality, settable: u16, len: usize) -> u32 {
    if len != 1 {
        return 0;
    }
    let parameter = if causality == Causality::Parameter { PARAMETER_BIT } else { 0 };
    settable as u32 | type_bit(ty) | parameter
}

const NO_VAR: u32 = u32::MAX;

/// Longest scalar set taken by the one-lookup path of [`Instance::set`].
const SCALARS: usize = 16;

/// Finite, within [min, max], and whole for Int32. `as i64` rather than fract(): on baseline
/// x86-64 fract is a libm call, which the compiler evaluated for every value, Real or not.
#[inline(always)]
fn value_ok(r: &Ref, ty: Type, x: f64) -> bool {
    // r.min and r.max are finite, so this refuses NaN and the infinities too
    x >= r.min && x <= r.max && (ty != Type::Integer || (x as i64) as f64 == x)
}

pub const LOG_CATEGORIES: [(&str, &str); 3] = [
    ("logEvents", "Mode changes, events and steps"),
    ("logStatusError", "Calls that return Error, with the variable or argument at fault"),
    ("logStatusFatal", "Calls that return Fatal (a panic inside the model)"),
];

impl<M: Model> Instance<M> {
    pub fn new(
        name: &str,
        interface: Interface,
        fmi_version: u8,
        token: Option<&str>,
        resources: Option<&std::path::Path>,
        logging_on: bool,
        logger: Logger,
    ) -> Result<Self, InstantiateError> {
        let mut model = M::new(resources)?;
        model.configure(interface);
        let info = model.info();
        let expected = info.token();
        if let Some(t) = token {
            if t != expected {
                return Err(InstantiateError::Token { given: t.into(), expected });
            }
        }
        let time = Ref {
            var: NO_VAR,
            elem: 0,
            slot: 0,
            len: 0,
            ty: Type::Real,
            causality: Causality::Local,
            settable: 0,
            scalar: 0,
            min: -f64::MAX,
            max: f64::MAX,
        };
        let mut refs = vec![time];
        for (i, v) in info.vars.iter().enumerate() {
            let exact_local = v.causality == Causality::Local && v.initial == Some(Initial::Exact) && v.derivative_of.is_none();
            let settable = settable_modes(v.causality, v.variability, exact_local);
            let r = |elem: usize, slot: usize, len: usize| Ref {
                var: i as u32,
                elem: elem as u32,
                slot: slot as u32,
                len: len as u32,
                ty: v.ty,
                causality: v.causality,
                settable,
                scalar: scalar_key(v.ty, v.causality, settable, len),
                min: v.min.map_or(-f64::MAX, |m| m.max(-f64::MAX)),
                max: v.max.map_or(f64::MAX, |m| m.min(f64::MAX)),
            };
            if fmi_version == 2 {
                refs.extend((0..v.len()).map(|e| r(e, v.slot + e, 1)));
            } else {
                refs.push(r(0, v.slot, v.len()));
            }
        }
        let mut values = Values(info.start_values());
        model.init_internal(&mut values);
        Ok(Instance {
            name: name.to_string(),
            interface,
            fmi_version,
            model,
            core: Core { values, time: 0.0, mode: Mode::Instantiated, next_event: None, stop_time: None },
            dirty: true,
            needs_prepare: true,
            logger,
            logging_on,
            refs,
        })
    }

    pub fn log(&self, status: Status, category: &str, msg: &str) {
        (self.logger)(status, category, msg);
    }

    pub fn log_event(&self, msg: &str) {
        if self.logging_on {
            self.log(Status::Ok, "logEvents", msg);
        }
    }

    /// Logs an Error (always: a host needs to know why a call failed) and returns it.
    pub fn fail(&self, msg: impl AsRef<str>) -> Status {
        self.log(Status::Error, "logStatusError", msg.as_ref());
        Status::Error
    }

    /// Model computation failed: the standard's Error state (only reset, state restore,
    /// getters, terminate and free remain).
    pub fn fail_model(&mut self, msg: impl AsRef<str>) -> Status {
        self.core.mode = Mode::Error;
        self.fail(msg)
    }

    pub fn var(&self, index: usize) -> &Var {
        &self.model.info().vars[index]
    }

    /// Resolves a value reference to (variable, first element, element count).
    fn resolve(&self, vr: u32) -> Result<(usize, usize, usize), Status> {
        self.entry(vr).map(|r| (r.var as usize, r.elem as usize, r.len as usize))
    }

    #[inline]
    fn entry(&self, vr: u32) -> Result<&Ref, Status> {
        match self.refs.get(vr as usize) {
            Some(r) if r.var != NO_VAR => Ok(r),
            Some(_) => Err(self.fail("value reference 0 is 'time', the independent variable: it can be read, not set")),
            None => Err(self.fail(format!("unknown value reference {vr}"))),
        }
    }

    fn type_name(&self, ty: Type) -> &'static str {
        match (self.fmi_version, ty) {
            (2, Type::Real) => "Real",
            (2, Type::Integer) => "Integer",
            (_, Type::Real) => "Float64",
            (_, Type::Integer) => "Int32",
            (_, Type::Boolean) => "Boolean",
        }
    }

    /// Re-checks parameters changed since the last prepare (tunable ones in step mode).
    #[inline(always)]
    fn prepare_if_needed(&mut self) -> Result<(), Status> {
        if self.needs_prepare && self.initialized() {
            return self.prepare_now();
        }
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn prepare_now(&mut self) -> Result<(), Status> {
        if let Err(e) = self.model.prepare(&mut self.core.values) {
            return Err(self.fail(e.to_string()));
        }
        self.needs_prepare = false;
        self.dirty = true;
        Ok(())
    }

    /// Refuses a function of the other interface (a CS function on a ME instance and back).
    #[inline(always)]
    pub fn only(&self, fname: &str, want: Interface) -> Result<(), Status> {
        if self.interface == want {
            Ok(())
        } else {
            Err(self.wrong_interface(fname, want))
        }
    }

    #[cold]
    #[inline(never)]
    fn wrong_interface(&self, fname: &str, want: Interface) -> Status {
        self.fail(format!("{fname} is a {want} function, but this instance was instantiated for {}", self.interface))
    }

    #[inline(always)]
    fn refresh(&mut self) -> Result<(), Status> {
        self.prepare_if_needed()?;
        if self.dirty {
            let t = self.core.time;
            self.model.outputs(&mut self.core.values, t);
            self.dirty = false;
        }
        Ok(())
    }

    fn initialized(&self) -> bool {
        matches!(self.core.mode, Mode::Event | Mode::ContinuousTime | Mode::Step | Mode::Terminated)
    }
}

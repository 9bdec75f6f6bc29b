//! Which FMU call this thread is in, for the last words of a process an FMU ends: an FMU that
//! calls exit() (or crashes) inside a call takes the process with it, and the message that
//! says so should name the instance, its FMU and the call, not only "an FMU". Every instance
//! [`crate::import::Fmu::instantiate`] makes is wrapped in [`Marked`], which notes each call
//! in a thread-local for its duration (two thread-local stores a call).

use super::{EventUpdate, FmiResult, Kind, Slave, StepResult, Value, VarType};
use std::cell::Cell;
use std::mem::ManuallyDrop;

thread_local! {
    /// The instance's label (borrowed from the live [`Marked`]) and the call, while in one.
    static IN_CALL: Cell<Option<(*const str, &'static str)>> = const { Cell::new(None) };
}

/// Marks this thread as in `call` of the instance `label` until dropped (calls nest: a
/// Model Exchange step inside a run is still that run's).
pub(crate) struct Call<'a> {
    before: Option<(*const str, &'static str)>,
    _label: std::marker::PhantomData<&'a str>,
}

pub(crate) fn call<'a>(label: &'a str, call: &'static str) -> Call<'a> {
    let before = IN_CALL.with(|c| c.replace(Some((label as *const str, call))));
    Call { before, _label: std::marker::PhantomData }
}

impl Drop for Call<'_> {
    fn drop(&mut self) {
        IN_CALL.with(|c| c.set(self.before));
    }
}

/// The instance label and FMI call this thread is in ("instance 'plant' of SiPlant.fmu",
/// "DoStep"), for a handler that runs on the thread an FMU ends the process from (an atexit
/// handler, a signal handler). Writes into `out` (no allocation: a signal handler may not)
/// and returns the bytes written, 0 when the thread is in no call.
///
/// # Safety
/// Only while no [`Call`] guard has been leaked with `mem::forget` (none is: they are local
/// to the wrappers below), so that a label noted is one still alive.
pub unsafe fn in_call(out: &mut [u8]) -> usize {
    let Some((label, call)) = IN_CALL.with(|c| c.get()) else { return 0 };
    // SAFETY: the label belongs to the Marked whose call is in progress on this thread (the
    // caller's contract), so it is alive
    let label = unsafe { &*label };
    let mut n = 0;
    for part in ["in ", call, " of ", label] {
        let take = part.len().min(out.len() - n);
        out[n..n + take].copy_from_slice(&part.as_bytes()[..take]);
        n += take;
    }
    n
}

/// An instance whose every call is noted ([`in_call`]); freeing it is the call "FreeInstance".
pub struct Marked {
    label: Box<str>,
    inner: ManuallyDrop<Box<dyn Slave>>,
}

impl Marked {
    /// `label`: "instance 'NAME' of FILE", what [`in_call`] tells.
    pub(crate) fn new(inner: Box<dyn Slave>, label: Box<str>) -> Marked {
        Marked { label, inner: ManuallyDrop::new(inner) }
    }
}

impl Drop for Marked {
    fn drop(&mut self) {
        let _in = call(&self.label, "FreeInstance");
        // SAFETY: dropped once, here, and never used after
        unsafe { ManuallyDrop::drop(&mut self.inner) };
    }
}

/// Each method: the call noted for its duration, then the instance's own.
macro_rules! marked {
    ($($name:literal fn $f:ident(&mut self $(, $a:ident: $t:ty)*) -> $r:ty;)*) => {
        $(fn $f(&mut self $(, $a: $t)*) -> $r {
            let _in = call(&self.label, $name);
            self.inner.$f($($a),*)
        })*
    };
}

impl Slave for Marked {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn kind(&self) -> Kind {
        self.inner.kind()
    }
    fn can_reset(&self) -> bool {
        self.inner.can_reset()
    }
    fn messages(&self) -> Vec<String> {
        self.inner.messages()
    }
    marked! {
        "GetReal" fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult<()>;
        "SetReal" fn set_real(&mut self, vrs: &[u32], v: &[f64]) -> FmiResult<()>;
        "GetInteger" fn get_int(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult<()>;
        "SetInteger" fn set_int(&mut self, vrs: &[u32], v: &[i32]) -> FmiResult<()>;
        "GetBoolean" fn get_bool(&mut self, vrs: &[u32], out: &mut [bool]) -> FmiResult<()>;
        "SetBoolean" fn set_bool(&mut self, vrs: &[u32], v: &[bool]) -> FmiResult<()>;
        "EnterInitializationMode" fn enter_init(&mut self, start: f64, stop: Option<f64>, tolerance: Option<f64>) -> FmiResult<()>;
        "ExitInitializationMode" fn exit_init(&mut self) -> FmiResult<()>;
        "Terminate" fn terminate(&mut self) -> FmiResult<()>;
        "Reset" fn reset(&mut self) -> FmiResult<()>;
        "DoStep" fn do_step(&mut self, t: f64, h: f64) -> FmiResult<StepResult>;
        "GetFMUState" fn get_state(&mut self) -> FmiResult<usize>;
        "SetFMUState" fn set_state(&mut self, id: usize) -> FmiResult<()>;
        "SerializeFMUState" fn serialize_state(&mut self, id: usize) -> FmiResult<Vec<u8>>;
        "DeserializeFMUState" fn deserialize_state(&mut self, bytes: &[u8]) -> FmiResult<usize>;
        "SetTime" fn set_time(&mut self, t: f64) -> FmiResult<()>;
        "SetContinuousStates" fn set_states(&mut self, x: &[f64]) -> FmiResult<()>;
        "GetContinuousStates" fn get_states(&mut self, x: &mut [f64]) -> FmiResult<()>;
        "GetDerivatives" fn get_derivatives(&mut self, dx: &mut [f64]) -> FmiResult<()>;
        "GetNominalsOfContinuousStates" fn get_nominals(&mut self, x: &mut [f64]) -> FmiResult<()>;
        "GetEventIndicators" fn get_event_indicators(&mut self, z: &mut [f64]) -> FmiResult<()>;
        "EnterEventMode" fn enter_event_mode(&mut self) -> FmiResult<()>;
        "UpdateDiscreteStates" fn update_discrete_states(&mut self) -> FmiResult<EventUpdate>;
        "EnterContinuousTimeMode" fn enter_continuous_time_mode(&mut self) -> FmiResult<()>;
        "CompletedIntegratorStep" fn completed_integrator_step(&mut self) -> FmiResult<(bool, bool)>;
        "GetDirectionalDerivative" fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) -> FmiResult<()>;
        "Get" fn get_typed(&mut self, ty: VarType, vrs: &[u32], n: usize) -> FmiResult<Vec<Value>>;
        "Set" fn set_typed(&mut self, ty: VarType, vrs: &[u32], values: &[Value]) -> FmiResult<()>;
        "EnterConfigurationMode" fn enter_configuration_mode(&mut self) -> FmiResult<()>;
        "ExitConfigurationMode" fn exit_configuration_mode(&mut self) -> FmiResult<()>;
        "GetNumberOfContinuousStates" fn number_of_states(&mut self) -> FmiResult<usize>;
        "GetNumberOfEventIndicators" fn number_of_event_indicators(&mut self) -> FmiResult<usize>;
    }
}

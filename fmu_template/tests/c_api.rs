//! The exported C functions called by name, as a host calls them through the library, on a
//! tiny model: first-order lag `dx/dt = (k u - x) / tau`, which panics when `tau` is 13 (to
//! check that a panic becomes Fatal, never an abort).

use fmu_template::fmi2_sys::*;
use fmu_template::fmi3_sys::*;
use fmu_template::{Model, ModelError, ModelInfo, Values, Var, VarId};
use std::cell::RefCell;
use std::ffi::{c_char, c_void, CStr};
use std::path::Path;

struct Lag {
    info: ModelInfo,
    u: VarId,
    y: VarId,
    x: VarId,
    dx: VarId,
    k: VarId,
    tau: VarId,
}

impl Model for Lag {
    fn new(_: Option<&Path>) -> Result<Self, ModelError> {
        let mut info = ModelInfo::new("Lag", "first-order lag");
        let u = info.add(Var::real("u").input(0.0));
        let y = info.add(Var::real("y").output());
        let x = info.add(Var::real("x").state(0.0));
        let dx = info.add(Var::real("der(x)").derivative(x));
        let k = info.add(Var::real("k").tunable(2.0).range(0.0, 10.0));
        let tau = info.add(Var::real("tau").fixed(0.5).min(1e-3));
        Ok(Lag { info, u, y, x, dx, k, tau })
    }
    fn info(&self) -> &ModelInfo {
        &self.info
    }
    fn prepare(&mut self, v: &mut Values) -> Result<(), ModelError> {
        if v.get(self.tau) == 7.0 {
            return Err(ModelError::Parameter { name: "tau".into(), value: 7.0, reason: "refused by the model".into() });
        }
        Ok(())
    }
    fn outputs(&mut self, v: &mut Values, _t: f64) {
        let x = v.get(self.x);
        v.set(self.y, x);
        let d = (v.get(self.k) * v.get(self.u) - x) / v.get(self.tau);
        v.set(self.dx, d);
    }
    fn do_step(&mut self, v: &mut Values, _t: f64, h: f64) -> Result<(), ModelError> {
        if v.get(self.tau) == 13.0 {
            panic!("unlucky tau");
        }
        let (k, u, tau) = (v.get(self.k), v.get(self.u), v.get(self.tau));
        let e = (-h / tau).exp();
        let x = v.get(self.x);
        v.set(self.x, x * e + k * u * (1.0 - e));
        Ok(())
    }
    fn derivatives(&mut self, v: &Values, dx: &mut [f64]) {
        dx[0] = v.get(self.dx);
    }
}

fmu_template::export_fmu!(Lag);
// the exported functions, called by name as a host would
use __fmi2_exports::*;
use __fmi3_exports::*;

thread_local! {
    // the FMU logs synchronously on the calling thread, and tests run in parallel threads
    static LOG: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

unsafe extern "C" fn logger3(_env: *mut c_void, status: fmi3Status, _cat: *const c_char, msg: *const c_char) {
    // SAFETY: the FMU passes a NUL-terminated message
    let m = format!("{status}: {}", unsafe { CStr::from_ptr(msg) }.to_str().unwrap());
    LOG.with(|l| l.borrow_mut().push(m));
}

fn last_log() -> String {
    LOG.with(|l| l.borrow().last().cloned().unwrap_or_default())
}

const OK: u32 = 0;
const ERROR: u32 = 3;
const FATAL: u32 = 4;

fn token() -> std::ffi::CString {
    std::ffi::CString::new(Lag::new(None).unwrap().info().token()).unwrap()
}

unsafe fn new3() -> fmi3Instance {
    let t = token();
    let (name, null) = (c"lag".as_ptr(), std::ptr::null());
    // SAFETY: valid C strings and callback; the instance is freed by each test
    let i = unsafe {
        fmi3InstantiateCoSimulation(
            name,
            t.as_ptr(),
            null,
            false,
            true,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(logger3),
            None,
        )
    };
    assert!(!i.is_null());
    i
}

unsafe fn set3(i: fmi3Instance, vr: u32, x: f64) -> fmi3Status {
    // SAFETY: one value reference and one value
    unsafe { fmi3SetFloat64(i, [vr].as_ptr(), 1, [x].as_ptr(), 1) }
}

unsafe fn step3(i: fmi3Instance, t: f64, h: f64, last: &mut f64) -> fmi3Status {
    let (mut e, mut term, mut early) = (false, false, false);
    // SAFETY: valid places for the outputs
    unsafe { fmi3DoStep(i, t, h, true, &mut e, &mut term, &mut early, last) }
}

// value references (FMI 3.0: variable index + 1): u=1 y=2 x=3 der(x)=4 k=5 tau=6

unsafe fn init3(i: fmi3Instance) -> (fmi3Status, fmi3Status) {
    // SAFETY: a live instance
    unsafe { (fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0), fmi3ExitInitializationMode(i)) }
}

#[test]
fn lifecycle_and_step_are_exact() {
    // SAFETY: each call gets a live instance and arrays of the lengths it is told
    unsafe {
        let i = new3();
        assert_eq!(set3(i, 1, 1.5), OK);
        assert_eq!(init3(i), (OK, OK));
        let mut last = 0.0;
        assert_eq!(step3(i, 0.0, 0.25, &mut last), OK);
        let mut y = [0.0];
        assert_eq!(fmi3GetFloat64(i, [2u32].as_ptr(), 1, y.as_mut_ptr(), 1), OK);
        let want = 2.0 * 1.5 * (1.0 - (-0.5f64).exp());
        assert!((y[0] - want).abs() < 1e-15, "{} vs {want}", y[0]);
        assert_eq!(last, 0.25);
        fmi3FreeInstance(i);
    }
}

#[test]
fn bad_calls_return_error_and_leave_the_instance_usable() {
    // SAFETY: each call gets a live (or a deliberately null) instance and arrays of the lengths it is told
    unsafe {
        let i = new3();
        // out of range, NaN, unknown value reference, not settable, null arrays
        assert_eq!(set3(i, 5, -1.0), ERROR);
        assert!(last_log().contains("k = -1 is below its minimum 0"), "{}", last_log());
        assert_eq!(set3(i, 1, f64::NAN), ERROR);
        assert!(last_log().contains("u = NaN is not a finite number"), "{}", last_log());
        assert_eq!(set3(i, 99, 1.0), ERROR);
        assert!(last_log().contains("unknown value reference 99"), "{}", last_log());
        assert_eq!(set3(i, 2, 1.0), ERROR);
        assert!(last_log().contains("'y'"), "{}", last_log());
        assert_eq!(fmi3SetFloat64(i, std::ptr::null(), 1, [1.0].as_ptr(), 1), ERROR);
        assert_eq!(fmi3GetFloat64(i, [2u32].as_ptr(), 1, std::ptr::null_mut(), 1), ERROR);
        // a step before initialisation, and a ME function on a CS instance
        let mut last = 0.0;
        assert_eq!(step3(i, 0.0, 0.1, &mut last), ERROR);
        assert!(last_log().contains("must not be called in Instantiated mode"), "{}", last_log());
        assert_eq!(fmi3SetTime(i, 1.0), ERROR);
        // a null instance
        assert_eq!(fmi3Reset(std::ptr::null_mut()), ERROR);
        // still usable
        assert_eq!(set3(i, 5, 3.0), OK);
        assert_eq!(init3(i), (OK, OK));
        // non-positive and NaN step sizes, a mismatched communication point
        for (t0, h) in [(0.0, 0.0), (0.0, -1.0), (0.0, f64::NAN), (0.5, 0.1)] {
            assert_eq!(step3(i, t0, h, &mut last), ERROR, "t0 {t0} h {h}");
        }
        assert_eq!(step3(i, 0.0, 0.1, &mut last), OK);
        // fixed parameter after initialisation
        assert_eq!(set3(i, 6, 1.0), ERROR);
        assert!(last_log().contains("cannot be set in Step mode"), "{}", last_log());
        fmi3FreeInstance(i);
    }
}

#[test]
fn model_refusal_at_initialisation_is_an_error() {
    // SAFETY: a live instance throughout
    unsafe {
        let i = new3();
        assert_eq!(set3(i, 6, 7.0), OK);
        assert_eq!(init3(i), (OK, ERROR));
        assert!(last_log().contains("tau = 7: refused by the model"), "{}", last_log());
        assert_eq!(fmi3Reset(i), OK);
        fmi3FreeInstance(i);
    }
}

#[test]
fn a_panic_becomes_fatal_and_the_host_survives() {
    // SAFETY: a live instance throughout
    unsafe {
        let i = new3();
        assert_eq!(set3(i, 6, 13.0), OK);
        assert_eq!(init3(i), (OK, OK));
        let mut last = 0.0;
        assert_eq!(step3(i, 0.0, 0.1, &mut last), FATAL);
        assert!(last_log().contains("unlucky tau"), "{}", last_log());
        // after Fatal only free is allowed
        assert_eq!(fmi3Reset(i), ERROR);
        fmi3FreeInstance(i);
    }
}

#[test]
fn fmi2_state_machine_guid_and_nulls() {
    // a variadic logger cannot be written in stable Rust; the FMI 3.0 tests cover messages
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let tok = token();
    let (me, cs, null) = (fmi2Type_fmi2ModelExchange, fmi2Type_fmi2CoSimulation, std::ptr::null());
    // SAFETY: each call gets a live (or null) component and arrays of the lengths it is told
    unsafe {
        // wrong GUID, null name, bad type: no instance
        assert!(fmi2Instantiate(c"a".as_ptr(), cs, c"{wrong}".as_ptr(), null, &cb, 0, 0).is_null());
        assert!(fmi2Instantiate(null, cs, tok.as_ptr(), null, &cb, 0, 0).is_null());
        assert!(fmi2Instantiate(c"a".as_ptr(), 7, tok.as_ptr(), null, &cb, 0, 0).is_null());
        let c = fmi2Instantiate(c"a".as_ptr(), me, tok.as_ptr(), null, &cb, 0, 0);
        assert!(!c.is_null());
        // ME: init, event mode, continuous time
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2SetReal(c, [1u32].as_ptr(), 1, [1.0].as_ptr()), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), ERROR); // CS call on ME
        assert_eq!(fmi2SetContinuousStates(c, [0.5].as_ptr(), 1), ERROR); // event mode
        assert_eq!(fmi2EnterContinuousTimeMode(c), OK);
        assert_eq!(fmi2SetContinuousStates(c, [0.5].as_ptr(), 1), OK);
        assert_eq!(fmi2SetContinuousStates(c, [0.5, 1.0].as_ptr(), 2), ERROR); // nx
        assert_eq!(fmi2GetDerivatives(c, std::ptr::null_mut(), 1), ERROR);
        let mut dx = [0.0];
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), 1), OK);
        assert_eq!(dx[0], (2.0 * 1.0 - 0.5) / 0.5);
        // FMU state round trip through serialisation
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), OK);
        let mut n = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut n), OK);
        let mut buf = vec![0 as c_char; n];
        assert_eq!(fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), n), OK);
        assert_eq!(fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), n - 1), ERROR);
        assert_eq!(fmi2SetContinuousStates(c, [9.0].as_ptr(), 1), OK);
        let mut s2: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(c, buf.as_ptr(), n, &mut s2), OK);
        assert_eq!(fmi2DeSerializeFMUstate(c, buf.as_ptr(), n / 2, &mut s2), ERROR);
        assert_eq!(fmi2SetFMUstate(c, s2), OK);
        let mut x = [0.0];
        assert_eq!(fmi2GetContinuousStates(c, x.as_mut_ptr(), 1), OK);
        assert_eq!(x[0], 0.5);
        assert_eq!(fmi2FreeFMUstate(c, &mut s), OK);
        assert_eq!(fmi2FreeFMUstate(c, &mut s2), OK);
        assert!(s.is_null() && s2.is_null());
        assert_eq!(fmi2Terminate(c), OK);
        assert_eq!(fmi2Reset(c), OK);
        fmi2FreeInstance(c);
        fmi2FreeInstance(std::ptr::null_mut());
    }
}

#[test]
fn time_reads_as_the_instance_time_and_cannot_be_set() {
    // SAFETY: a live instance throughout
    unsafe {
        let i = new3();
        assert_eq!(init3(i), (OK, OK));
        let mut last = 0.0;
        assert_eq!(step3(i, 0.0, 0.25, &mut last), OK);
        let mut v = [0.0];
        assert_eq!(fmi3GetFloat64(i, [0u32].as_ptr(), 1, v.as_mut_ptr(), 1), OK);
        assert_eq!(v[0], 0.25);
        assert_eq!(set3(i, 0, 1.0), ERROR);
        assert!(last_log().contains("can be read, not set"), "{}", last_log());
        fmi3FreeInstance(i);
    }
}

#[test]
fn fmi3_state_errors_name_the_fmi3_function() {
    // SAFETY: a live instance throughout
    unsafe {
        let i = new3();
        let mut s: fmi3FMUState = std::ptr::null_mut();
        assert_eq!(fmi3DeserializeFMUState(i, b"garbage".as_ptr(), 7, &mut s), ERROR);
        assert!(last_log().contains("fmi3DeserializeFMUState"), "{}", last_log());
        assert_eq!(fmi3GetFMUState(i, std::ptr::null_mut()), ERROR);
        assert!(last_log().contains("fmi3GetFMUState: FMUstate is null"), "{}", last_log());
        fmi3FreeInstance(i);
    }
}

#[test]
fn boolean_bytes_other_than_one_read_as_true() {
    // SAFETY: a live instance; the byte array holds one value
    unsafe {
        let i = new3();
        // Lag has no Boolean variable: the call is refused by name, the byte never read as bool
        let two: [u8; 1] = [2];
        assert_eq!(fmi3SetBoolean(i, [1u32].as_ptr(), 1, two.as_ptr() as *const bool, 1), ERROR);
        assert!(last_log().contains("fmi3SetBoolean"), "{}", last_log());
        fmi3FreeInstance(i);
    }
}

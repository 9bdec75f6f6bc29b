//! The generic C functions called directly (as a host would through the library) on a tiny
//! model: first-order lag `dx/dt = (k u - x) / tau`, which panics when `tau` is 13 (to check
//! that a panic becomes Fatal, never an abort).

use fmu_template::{fmi2, fmi3, Model, ModelInfo, Values, Var, VarId};
use std::ffi::{c_char, c_int, c_void, CStr};
use std::path::Path;
use std::cell::RefCell;

struct Lag {
    info: ModelInfo,
    u: VarId,
    y: VarId,
    x: VarId,
    k: VarId,
    tau: VarId,
}

impl Model for Lag {
    fn new(_: Option<&Path>) -> Result<Self, String> {
        let mut info = ModelInfo::new("Lag", "first-order lag");
        let u = info.add(Var::real("u").input(0.0));
        let y = info.add(Var::real("y").output());
        let x = info.add(Var::real("x").state(0.0));
        let dx = info.add(Var::real("der(x)").derivative(x));
        let _ = dx;
        let k = info.add(Var::real("k").tunable(2.0).range(0.0, 10.0));
        let tau = info.add(Var::real("tau").fixed(0.5).min(1e-3));
        Ok(Lag { info, u, y, x, k, tau })
    }
    fn info(&self) -> &ModelInfo {
        &self.info
    }
    fn prepare(&mut self, v: &mut Values) -> Result<(), String> {
        if v.get(self.tau) == 7.0 {
            return Err("tau = 7 is refused by the model".into());
        }
        Ok(())
    }
    fn outputs(&mut self, v: &mut Values, _t: f64) {
        let x = v.get(self.x);
        v.set(self.y, x);
        let d = (v.get(self.k) * v.get(self.u) - x) / v.get(self.tau);
        v.0[self.x.slot + 1] = d;
    }
    fn do_step(&mut self, v: &mut Values, _t: f64, h: f64) -> Result<(), String> {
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
        dx[0] = v.0[self.x.slot + 1];
    }
}

thread_local! {
    // the FMU logs synchronously on the calling thread, and tests run in parallel threads
    static LOG: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

unsafe extern "C" fn logger3(_env: *mut c_void, status: c_int, _cat: *const c_char, msg: *const c_char) {
    let m = format!("{status}: {}", CStr::from_ptr(msg).to_str().unwrap());
    LOG.with(|l| l.borrow_mut().push(m));
}

fn last_log() -> String {
    LOG.with(|l| l.borrow().last().cloned().unwrap_or_default())
}

const OK: c_int = 0;
const ERROR: c_int = 3;
const FATAL: c_int = 4;

fn token() -> std::ffi::CString {
    std::ffi::CString::new(Lag::new(None).unwrap().info().token()).unwrap()
}

unsafe fn new3() -> *mut c_void {
    let i = fmi3::instantiate::<Lag>(fmu_template::Interface::CoSimulation, c"lag".as_ptr(), token().as_ptr(), std::ptr::null(), 1, std::ptr::null_mut(), Some(logger3));
    assert!(!i.is_null());
    i
}

// value references (FMI 3.0: variable index + 1): u=1 y=2 x=3 der(x)=4 k=5 tau=6

#[test]
fn lifecycle_and_step_are_exact() {
    unsafe {
        let i = new3();
        assert_eq!(fmi3::set_as::<Lag, f64>(i, "set", fmu_template::Type::Real, [1u32].as_ptr(), 1, [1.5].as_ptr(), 1, |x| x), OK);
        assert_eq!(fmu_template::fmi3::enter_initialization_mode::<Lag>(i, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmu_template::fmi3::exit_initialization_mode::<Lag>(i), OK);
        let (mut e, mut t, mut er, mut last) = (0u8, 0u8, 0u8, 0.0);
        assert_eq!(fmi3::do_step::<Lag>(i, 0.0, 0.25, 1, &mut e, &mut t, &mut er, &mut last), OK);
        let mut y = [0.0];
        assert_eq!(fmi3::get_as::<Lag, f64>(i, "get", fmu_template::Type::Real, [2u32].as_ptr(), 1, y.as_mut_ptr(), 1, |x| x), OK);
        let want = 2.0 * 1.5 * (1.0 - (-0.5f64).exp());
        assert!((y[0] - want).abs() < 1e-15, "{} vs {want}", y[0]);
        assert_eq!(last, 0.25);
        fmi3::free_instance::<Lag>(i);
    }
}

#[test]
fn bad_calls_return_error_and_leave_the_instance_usable() {
    unsafe {
        let i = new3();
        let set = |vr: u32, x: f64| fmi3::set_as::<Lag, f64>(i, "fmi3SetFloat64", fmu_template::Type::Real, [vr].as_ptr(), 1, [x].as_ptr(), 1, |x| x);
        // out of range, NaN, unknown value reference, not settable, null arrays
        assert_eq!(set(5, -1.0), ERROR);
        assert!(last_log().contains("k = -1 is below its minimum 0"), "{}", last_log());
        assert_eq!(set(1, f64::NAN), ERROR);
        assert!(last_log().contains("u = NaN is not a finite number"), "{}", last_log());
        assert_eq!(set(99, 1.0), ERROR);
        assert!(last_log().contains("unknown value reference 99"), "{}", last_log());
        assert_eq!(set(2, 1.0), ERROR);
        assert!(last_log().contains("'y'"), "{}", last_log());
        assert_eq!(fmi3::set_as::<Lag, f64>(i, "fmi3SetFloat64", fmu_template::Type::Real, std::ptr::null(), 1, [1.0].as_ptr(), 1, |x| x), ERROR);
        assert_eq!(fmi3::get_as::<Lag, f64>(i, "fmi3GetFloat64", fmu_template::Type::Real, [2u32].as_ptr(), 1, std::ptr::null_mut(), 1, |x| x), ERROR);
        // a step before initialisation, and a ME function on a CS instance
        let (mut e, mut t, mut er, mut last) = (0u8, 0u8, 0u8, 0.0);
        assert_eq!(fmi3::do_step::<Lag>(i, 0.0, 0.1, 1, &mut e, &mut t, &mut er, &mut last), ERROR);
        assert!(last_log().contains("must not be called in Instantiated mode"), "{}", last_log());
        assert_eq!(fmi3::set_time::<Lag>(i, 1.0), ERROR);
        // a null instance
        assert_eq!(fmi3::reset::<Lag>(std::ptr::null_mut()), ERROR);
        // still usable
        assert_eq!(set(5, 3.0), OK);
        assert_eq!(fmi3::enter_initialization_mode::<Lag>(i, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi3::exit_initialization_mode::<Lag>(i), OK);
        // non-positive and NaN step sizes, a mismatched communication point
        for (t0, h) in [(0.0, 0.0), (0.0, -1.0), (0.0, f64::NAN), (0.5, 0.1)] {
            assert_eq!(fmi3::do_step::<Lag>(i, t0, h, 1, &mut e, &mut t, &mut er, &mut last), ERROR, "t0 {t0} h {h}");
        }
        assert_eq!(fmi3::do_step::<Lag>(i, 0.0, 0.1, 1, &mut e, &mut t, &mut er, &mut last), OK);
        // fixed parameter after initialisation
        assert_eq!(set(6, 1.0), ERROR);
        assert!(last_log().contains("cannot be set in Step mode"), "{}", last_log());
        fmi3::free_instance::<Lag>(i);
    }
}

#[test]
fn model_refusal_at_initialisation_is_an_error() {
    unsafe {
        let i = new3();
        let set = |vr: u32, x: f64| fmi3::set_as::<Lag, f64>(i, "fmi3SetFloat64", fmu_template::Type::Real, [vr].as_ptr(), 1, [x].as_ptr(), 1, |x| x);
        assert_eq!(set(6, 7.0), OK);
        assert_eq!(fmi3::enter_initialization_mode::<Lag>(i, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi3::exit_initialization_mode::<Lag>(i), ERROR);
        assert!(last_log().contains("tau = 7 is refused"), "{}", last_log());
        assert_eq!(fmi3::reset::<Lag>(i), OK);
        fmi3::free_instance::<Lag>(i);
    }
}

#[test]
fn a_panic_becomes_fatal_and_the_host_survives() {
    unsafe {
        let i = new3();
        let set = |vr: u32, x: f64| fmi3::set_as::<Lag, f64>(i, "fmi3SetFloat64", fmu_template::Type::Real, [vr].as_ptr(), 1, [x].as_ptr(), 1, |x| x);
        assert_eq!(set(6, 13.0), OK);
        assert_eq!(fmi3::enter_initialization_mode::<Lag>(i, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi3::exit_initialization_mode::<Lag>(i), OK);
        let (mut e, mut t, mut er, mut last) = (0u8, 0u8, 0u8, 0.0);
        assert_eq!(fmi3::do_step::<Lag>(i, 0.0, 0.1, 1, &mut e, &mut t, &mut er, &mut last), FATAL);
        assert!(last_log().contains("unlucky tau"), "{}", last_log());
        // after Fatal only free is allowed
        assert_eq!(fmi3::reset::<Lag>(i), ERROR);
        fmi3::free_instance::<Lag>(i);
    }
}

#[test]
fn fmi2_state_machine_guid_and_nulls() {
    unsafe {
        let cb = fmi2::CallbackFunctions {
            // a variadic logger cannot be written in stable Rust; FMI 3.0 tests cover messages
            logger: None,
            allocate_memory: std::ptr::null(),
            free_memory: std::ptr::null(),
            step_finished: std::ptr::null(),
            component_environment: std::ptr::null_mut(),
        };
        // wrong GUID, null name, bad type: no instance
        assert!(fmi2::instantiate::<Lag>(c"a".as_ptr(), 1, c"{wrong}".as_ptr(), std::ptr::null(), &cb, 0, 0).is_null());
        assert!(fmi2::instantiate::<Lag>(std::ptr::null(), 1, token().as_ptr(), std::ptr::null(), &cb, 0, 0).is_null());
        assert!(fmi2::instantiate::<Lag>(c"a".as_ptr(), 7, token().as_ptr(), std::ptr::null(), &cb, 0, 0).is_null());
        let c = fmi2::instantiate::<Lag>(c"a".as_ptr(), 0, token().as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert!(!c.is_null());
        // ME: init, event mode, continuous time
        assert_eq!(fmi2::setup_experiment::<Lag>(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2::enter_initialization_mode::<Lag>(c), OK);
        assert_eq!(fmi2::set_real::<Lag>(c, [1u32].as_ptr(), 1, [1.0].as_ptr()), OK);
        assert_eq!(fmi2::exit_initialization_mode::<Lag>(c), OK);
        assert_eq!(fmi2::do_step::<Lag>(c, 0.0, 0.1, 1), ERROR); // CS call on ME
        assert_eq!(fmi2::set_continuous_states::<Lag>(c, [0.5].as_ptr(), 1), ERROR); // event mode
        assert_eq!(fmi2::enter_continuous_time_mode::<Lag>(c), OK);
        assert_eq!(fmi2::set_continuous_states::<Lag>(c, [0.5].as_ptr(), 1), OK);
        assert_eq!(fmi2::set_continuous_states::<Lag>(c, [0.5, 1.0].as_ptr(), 2), ERROR); // nx
        assert_eq!(fmi2::get_derivatives::<Lag>(c, std::ptr::null_mut(), 1), ERROR);
        let mut dx = [0.0];
        assert_eq!(fmi2::get_derivatives::<Lag>(c, dx.as_mut_ptr(), 1), OK);
        assert_eq!(dx[0], (2.0 * 1.0 - 0.5) / 0.5);
        // FMU state round trip through serialisation
        let mut s: *mut c_void = std::ptr::null_mut();
        assert_eq!(fmi2::get_fmu_state::<Lag>(c, &mut s), OK);
        let mut n = 0;
        assert_eq!(fmi2::serialized_fmu_state_size::<Lag>(c, s, &mut n), OK);
        let mut buf = vec![0 as c_char; n];
        assert_eq!(fmi2::serialize_fmu_state::<Lag>(c, s, buf.as_mut_ptr(), n), OK);
        assert_eq!(fmi2::serialize_fmu_state::<Lag>(c, s, buf.as_mut_ptr(), n - 1), ERROR);
        assert_eq!(fmi2::set_continuous_states::<Lag>(c, [9.0].as_ptr(), 1), OK);
        let mut s2: *mut c_void = std::ptr::null_mut();
        assert_eq!(fmi2::deserialize_fmu_state::<Lag>(c, buf.as_ptr(), n, &mut s2), OK);
        assert_eq!(fmi2::deserialize_fmu_state::<Lag>(c, buf.as_ptr(), n / 2, &mut s2), ERROR);
        assert_eq!(fmi2::set_fmu_state::<Lag>(c, s2), OK);
        let mut x = [0.0];
        assert_eq!(fmi2::get_continuous_states::<Lag>(c, x.as_mut_ptr(), 1), OK);
        assert_eq!(x[0], 0.5);
        assert_eq!(fmi2::free_fmu_state::<Lag>(c, &mut s), OK);
        assert_eq!(fmi2::free_fmu_state::<Lag>(c, &mut s2), OK);
        assert!(s.is_null() && s2.is_null());
        assert_eq!(fmi2::terminate::<Lag>(c), OK);
        assert_eq!(fmi2::reset::<Lag>(c), OK);
        fmi2::free_instance::<Lag>(c);
        fmi2::free_instance::<Lag>(std::ptr::null_mut());
    }
}

#[test]
fn time_reads_as_the_instance_time_and_cannot_be_set() {
    unsafe {
        let i = new3();
        assert_eq!(fmi3::enter_initialization_mode::<Lag>(i, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi3::exit_initialization_mode::<Lag>(i), OK);
        let (mut e, mut t, mut er, mut last) = (0u8, 0u8, 0u8, 0.0);
        assert_eq!(fmi3::do_step::<Lag>(i, 0.0, 0.25, 1, &mut e, &mut t, &mut er, &mut last), OK);
        let mut v = [0.0];
        assert_eq!(fmi3::get_as::<Lag, f64>(i, "get", fmu_template::Type::Real, [0u32].as_ptr(), 1, v.as_mut_ptr(), 1, |x| x), OK);
        assert_eq!(v[0], 0.25);
        assert_eq!(fmi3::set_as::<Lag, f64>(i, "set", fmu_template::Type::Real, [0u32].as_ptr(), 1, [1.0].as_ptr(), 1, |x| x), ERROR);
        assert!(last_log().contains("can be read, not set"), "{}", last_log());
        fmi3::free_instance::<Lag>(i);
    }
}

#[test]
fn fmi3_state_errors_name_the_fmi3_function() {
    unsafe {
        let i = new3();
        let mut s: *mut c_void = std::ptr::null_mut();
        assert_eq!(fmi3::deserialize_fmu_state::<Lag>(i, b"garbage".as_ptr(), 7, &mut s), ERROR);
        assert!(last_log().contains("fmi3DeserializeFMUState"), "{}", last_log());
        assert_eq!(fmi3::get_fmu_state::<Lag>(i, std::ptr::null_mut()), ERROR);
        assert!(last_log().contains("fmi3GetFMUState: FMUstate is null"), "{}", last_log());
        fmi3::free_instance::<Lag>(i);
    }
}

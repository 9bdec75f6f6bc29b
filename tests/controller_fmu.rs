//! The SuspensionController FMU through the `fmi` crate, FMI 2.0 and 3.0, CS and ME:
//! saturation, switches, cost, bad input.

mod common;
use codesign::master::{Fmu, Slave};
use common::*;
use suspension_models::Catalogue;

struct Ctl {
    f: Fmu,
    s: Box<dyn Slave>,
    me: bool,
}

impl Ctl {
    fn new(version: u8, me_kind: bool) -> Ctl {
        let f = open(version, "SuspensionController");
        let s = if me_kind { me(&f) } else { cs(&f) };
        Ctl { f, s, me: me_kind }
    }
    fn int(&mut self, n: &str, v: i32) {
        let r = vr(&self.f, n);
        self.s.set_int(&[r], &[v]).unwrap();
    }
    fn flag(&mut self, n: &str, v: bool) {
        let r = vr(&self.f, n);
        self.s.set_bool(&[r], &[v]).unwrap();
    }
    fn real(&mut self, n: &str, v: f64) {
        let r = vr(&self.f, n);
        self.s.set_real(&[r], &[v]).unwrap();
    }
    fn get(&mut self, n: &str) -> f64 {
        let r = vr(&self.f, n);
        let mut o = [0.0];
        self.s.get_real(&[r], &mut o).unwrap();
        o[0]
    }
    /// Initialises and takes the sample at t = 0 with the given inputs.
    fn sample0(&mut self, z: f64, zddot: f64, d: [f64; 4]) {
        self.s.enter_init(0.0, Some(30.0), None).unwrap();
        self.s.exit_init().unwrap();
        self.real("z", z);
        self.real("zddot", zddot);
        for (c, v) in ["d_fr", "d_fl", "d_rr", "d_rl"].iter().zip(d) {
            self.real(c, v);
        }
        if self.me {
            self.s.update_discrete_states().unwrap();
        }
    }
}

fn each(f: impl Fn(&mut Ctl)) {
    for v in [2, 3] {
        for me_kind in [false, true] {
            f(&mut Ctl::new(v, me_kind));
        }
    }
}

#[test]
fn saturates_at_each_class_limit() {
    for class in 0..4 {
        for sign in [1.0, -1.0] {
            each(|c| {
                c.int("delay_samples", 0);
                c.int("i_act_f", class);
                c.int("i_act_r", 3 - class);
                c.flag("b_sen_zdd", true);
                c.flag("b_cl_zdd", true);
                c.real("kp_zdd_f", 0.05);
                c.real("kp_zdd_r", 0.05);
                // e = -zddot = sign * 1e5 mm/s^2: the effort 5000 Nm saturates any class
                c.sample0(0.0, -sign * 1e5, [0.25, -0.5, 0.125, 0.0]);
                let paper = Catalogue::paper();
                let (lf, lr) = (paper.limit(class as u8), paper.limit(3 - class as u8));
                assert_eq!(c.get("f_front_sat"), sign * lf);
                assert_eq!(c.get("f_rear_sat"), sign * lr);
                assert_eq!(c.get("u_fr"), sign * lf + 0.25);
                assert_eq!(c.get("u_fl"), sign * lf - 0.5);
                assert_eq!(c.get("u_rr"), sign * lr + 0.125);
                assert_eq!(c.get("u_rl"), sign * lr);
            });
        }
    }
    // below the limit the effort passes unchanged: 0.05 * 10 = 0.5 Nm < 1 Nm
    each(|c| {
        c.int("delay_samples", 0);
        c.int("i_act_f", 1);
        c.int("i_act_r", 0);
        c.flag("b_sen_zdd", true);
        c.flag("b_cl_zdd", true);
        c.real("kp_zdd_f", 0.05);
        c.real("kp_zdd_r", 0.05);
        c.sample0(0.0, -10.0, [0.0; 4]);
        assert!((c.get("u_fr") - 0.5).abs() < 1e-15);
        assert_eq!(c.get("u_rr"), 0.0);
    });
}

#[test]
fn a_loop_acts_only_with_its_sensor_and_switch() {
    for bits in 0..16u32 {
        let (sz, cz, sa, ca) = (bits & 1 != 0, bits & 2 != 0, bits & 4 != 0, bits & 8 != 0);
        each(|c| {
            c.int("delay_samples", 0);
            c.int("i_act_f", 3);
            c.int("i_act_r", 3);
            c.flag("b_sen_z", sz);
            c.flag("b_cl_z", cz);
            c.flag("b_sen_zdd", sa);
            c.flag("b_cl_zdd", ca);
            c.real("kp_z_f", 0.1);
            c.real("kp_z_r", 0.2);
            c.real("kp_zdd_f", 0.01);
            c.real("kp_zdd_r", 0.03);
            c.sample0(-1.0, -10.0, [0.0; 4]);
            let pz = (sz && cz) as i32 as f64;
            let pa = (sa && ca) as i32 as f64;
            assert!((c.get("u_fr") - (0.1 * pz + 0.1 * pa)).abs() < 1e-15, "bits {bits:04b}");
            assert!((c.get("u_rl") - (0.2 * pz + 0.3 * pa)).abs() < 1e-15, "bits {bits:04b}");
        });
    }
}

#[test]
fn cost_percent_matches_method_md() {
    // docs/method.md §6, with acceleration sensor and loop; rounded to 0.1 %
    for (f, r, want) in [(0, 1, 12.6), (1, 1, 18.6), (1, 2, 27.6), (2, 2, 36.6), (3, 2, 66.5), (3, 3, 96.3)] {
        each(|c| {
            c.int("i_act_f", f);
            c.int("i_act_r", r);
            c.flag("b_sen_zdd", true);
            c.flag("b_cl_zdd", true);
            c.sample0(0.0, 0.0, [0.0; 4]);
            let got = c.get("cost_percent");
            assert!((got - want).abs() < 0.05, "[{f},{r}]: {got} vs {want}");
            assert_eq!(got, Catalogue::paper().cost_of([f as u8, r as u8], false, true, false, true));
        });
    }
}

/// A catalogue of one's own through the FMU's parameters alone: two classes, other limits and
/// costs; saturation and cost_percent follow them, and a class beyond n_classes is refused.
#[test]
fn a_custom_catalogue_through_the_parameters() {
    let cat = Catalogue::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/catalogue_two_class.toml")).unwrap();
    let set = |c: &mut Ctl| {
        c.int("n_classes", 2);
        for (k, a) in cat.actuators.iter().enumerate() {
            c.real(&format!("class_limit_{}", k + 1), a.limit_nm);
            c.real(&format!("class_cost_{}", k + 1), a.cost);
        }
        c.real("sensor_z_cost", cat.sensor_z_cost);
        c.real("sensor_zdd_cost", cat.sensor_zdd_cost);
        c.real("loop_cost", cat.loop_cost);
        c.int("delay_samples", 0);
        c.flag("b_sen_zdd", true);
        c.flag("b_cl_zdd", true);
        c.real("kp_zdd_f", 0.05);
        c.real("kp_zdd_r", 0.05);
    };
    each(|c| {
        set(c);
        c.int("i_act_f", 2);
        c.int("i_act_r", 1);
        // e = -1000 mm/s^2: f = -50 Nm on both axles, saturated at 4 and 1.5 Nm
        c.sample0(0.0, 1000.0, [0.0; 4]);
        assert_eq!((c.get("f_front_sat"), c.get("f_rear_sat")), (-4.0, -1.5));
        let want = cat.cost_of([2, 1], false, true, false, true);
        assert_eq!(c.get("cost_percent"), want);
        assert!((want - 100.0 * (30.0 + 10.0 + 3.0 + 1.0) / (2.0 * 30.0 + 2.0 + 3.0 + 2.0)).abs() < 1e-12);
    });
    each(|c| {
        set(c);
        c.int("i_act_f", 3);
        let e = c.s.enter_init(0.0, Some(30.0), None).and_then(|_| c.s.exit_init()).unwrap_err().to_string();
        assert!(e.contains("i_act_f = 3") && e.contains("2 actuator classes"), "{e}");
    });
}

#[test]
fn delay_holds_the_effort_for_two_samples() {
    // default delay 2: u[k] = sat(f[k-2]); a constant e = 10 with kp 0.01 gives 0.1 from k = 2 on
    for v in [2, 3] {
        let mut c = Ctl::new(v, false);
        c.int("i_act_f", 3);
        c.flag("b_sen_zdd", true);
        c.flag("b_cl_zdd", true);
        c.real("kp_zdd_f", 0.01);
        c.sample0(0.0, -10.0, [0.0; 4]);
        let mut seen = vec![];
        for k in 0..4 {
            seen.push(c.get("u_fr"));
            c.s.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        assert_eq!(&seen[..2], &[0.0, 0.0]);
        assert!((seen[2] - 0.1).abs() < 1e-15 && (seen[3] - 0.1).abs() < 1e-15, "{seen:?}");
    }
}

fn fails_with<T: std::fmt::Debug>(r: Result<T, codesign::master::FmiError>, needle: &str) {
    match r {
        Ok(_) => panic!("expected an Error mentioning '{needle}'"),
        Err(e) => {
            assert_eq!(e.status(), Some(codesign::master::import::Status::Error), "{e}");
            assert!(e.to_string().contains(needle), "'{e}' does not mention '{needle}'");
        }
    }
}

#[test]
fn bad_input_returns_error_and_the_instance_survives() {
    for v in [2, 3] {
        let mut c = Ctl::new(v, false);
        let (ia, kp, z) = (vr(&c.f, "i_act_f"), vr(&c.f, "kp_zdd_f"), vr(&c.f, "z"));
        fails_with(c.s.set_int(&[ia], &[9]), "i_act_f = 9 is above its maximum 8");
        fails_with(c.s.set_real(&[kp], &[-0.01]), "kp_zdd_f = -0.01 is below its minimum 0");
        fails_with(c.s.set_real(&[kp], &[f64::NAN]), "kp_zdd_f = NaN is not a finite number");
        fails_with(c.s.set_real(&[z], &[f64::INFINITY]), "z = inf is not a finite number");
        fails_with(c.s.set_real(&[9999], &[1.0]), "unknown value reference 9999");
        // all or nothing: a value after an accepted one refused, or one reference given twice
        // with its second value refused, leaves the first as it was
        let kp0 = c.get("kp_zdd_f");
        fails_with(c.s.set_real(&[kp, z], &[kp0 + 0.5, f64::NAN]), "z = NaN is not a finite number");
        fails_with(c.s.set_real(&[kp, z, kp], &[kp0 + 0.5, 1.0, -1.0]), "kp_zdd_f = -1 is below its minimum 0");
        assert_eq!(c.get("kp_zdd_f"), kp0);
        fails_with(c.s.set_int(&[kp], &[1]), "kp_zdd_f");
        fails_with(c.s.do_step(0.0, 1e-3), "must not be called in Instantiated mode");
        fails_with(c.s.set_time(0.0), "Model Exchange function");
        // the instance is still usable and the refused values were not applied
        c.sample0(0.0, -10.0, [0.0; 4]);
        let mut i = [0];
        c.s.get_int(&[ia], &mut i).unwrap();
        assert_eq!(i[0], 0);
        fails_with(c.s.do_step(0.0, 0.0), "communicationStepSize = 0 must be positive");
        fails_with(c.s.do_step(0.0, -1e-3), "communicationStepSize = -0.001 must be positive");
        fails_with(c.s.do_step(0.0, f64::NAN), "communicationStepSize = NaN must be positive and finite");
        fails_with(c.s.do_step(0.0, f64::INFINITY), "communicationStepSize = inf must be positive and finite");
        fails_with(c.s.do_step(f64::NAN, 1e-3), "currentCommunicationPoint = NaN does not match");
        fails_with(c.s.do_step(f64::INFINITY, 1e-3), "currentCommunicationPoint = inf does not match");
        fails_with(c.s.do_step(0.5, 1e-3), "does not match the instance's time 0");
        let d = vr(&c.f, "delay_samples");
        fails_with(c.s.set_int(&[d], &[1]), "cannot be set in Step mode");
        c.s.do_step(0.0, 1e-3).unwrap();
        assert_eq!(c.get("cost_percent"), 0.0);
    }
}

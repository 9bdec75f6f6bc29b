//! The three FMUs stepped together reproduce the reference equations (the native loop), and
//! reset / FMU states reproduce runs bit for bit.

mod common;
use codesign::bench::designs;
use codesign::evaluate::fmu::FmuLoop;
use codesign::evaluate::native::NativeLoop;
use codesign::master::Slave;
use common::*;
use suspension_models::Design;

fn closed_loop(v: u8) -> FmuLoop {
    let sys = FmuLoop::default_system(&fmu_dir(), v).unwrap();
    assert_eq!(sys.system().order(), ["road", "controller", "plant"]);
    sys
}

#[test]
fn passive_fv_is_the_papers_value() {
    let native = NativeLoop::default_system().run(&Design::default(), true);
    assert_eq!(native.zddot.len(), 30_000);
    let fv = native.fv();
    assert!((fv - 85_526.0).abs() <= 1.0, "native passive FV = {fv}");
}

#[test]
fn fmus_equal_the_native_loop() {
    let native = NativeLoop::default_system();
    for v in [2, 3] {
        let mut lp = closed_loop(v);
        for (i, d) in designs().iter().enumerate() {
            let a = lp.run(d, true).unwrap();
            let b = native.run(d, true);
            assert_eq!(a.zddot.len(), b.zddot.len(), "FMI {v} design {i}: run length");
            let (fa, fb) = (a.fv(), b.fv());
            assert!(((fa - fb) / fb).abs() < 1e-9, "FMI {v} design {i}: FV {fa} vs native {fb}");
            if i == 0 {
                assert!((fa - 85_526.0).abs() <= 1.0, "FMI {v}: passive FV {fa}");
            }
            let peak = b.zddot.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let dev = a.zddot.iter().zip(&b.zddot).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(dev <= 1e-9 * peak, "FMI {v} design {i}: zddot deviates by {dev} (peak {peak})");
            for c in 0..4 {
                assert_eq!(a.u[c].len(), b.u[c].len(), "FMI {v} design {i}: u[{c}] length");
                let du = a.u[c].iter().zip(&b.u[c]).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
                assert!(du <= 1e-9, "FMI {v} design {i}: u[{c}] deviates by {du}");
            }
        }
    }
}

#[test]
fn rerun_after_reset_is_bit_identical() {
    for v in [2, 3] {
        let mut lp = closed_loop(v);
        let d = &designs()[3];
        let a = lp.run(d, true).unwrap();
        let _ = lp.run(&designs()[1], false).unwrap();
        let b = lp.run(d, true).unwrap();
        assert_eq!((a.zddot.len(), a.u[0].len()), (b.zddot.len(), b.u[0].len()), "FMI {v}: run lengths");
        assert!(a.zddot.iter().zip(&b.zddot).all(|(x, y)| x.to_bits() == y.to_bits()), "FMI {v}");
        assert!(a.u[0].iter().zip(&b.u[0]).all(|(x, y)| x.to_bits() == y.to_bits()), "FMI {v}");
    }
}

/// Steps one FMU from `from` to `to` (1 ms) with a deterministic input, recording `out`.
fn stepped(s: &mut Box<dyn Slave>, ins: &[u32], out: &[u32], from: usize, to: usize) -> Vec<u64> {
    let mut rec = vec![];
    let mut y = vec![0.0; out.len()];
    for k in from..to {
        let t = k as f64 * 1e-3;
        let u: Vec<f64> = (0..ins.len()).map(|i| (0.37 * k as f64 + i as f64).sin()).collect();
        s.set_real(ins, &u).unwrap();
        s.get_real(out, &mut y).unwrap();
        rec.extend(y.iter().map(|x| x.to_bits()));
        s.do_step(t, 1e-3).unwrap();
    }
    rec
}

#[test]
fn fmu_state_get_set_and_serialize_reproduce_a_run() {
    let cases: [(&str, &[&str], &[&str]); 3] = [
        ("SuspensionPlant", &["u_fr", "u_fl", "u_rr", "u_rl"], &["z", "zddot", "theta"]),
        ("SuspensionController", &["z", "zddot", "d_fr", "d_rl"], &["u_fr", "u_rr", "f_front_sat"]),
        ("RoadDisturbance", &[], &["d_fr", "d_fl", "d_rr", "d_rl", "zr_fr"]),
    ];
    for v in [2, 3] {
        for (model, ins, outs) in cases {
            let f = open(v, model);
            let ins: Vec<u32> = ins.iter().map(|n| vr(&f, n)).collect();
            let outs: Vec<u32> = outs.iter().map(|n| vr(&f, n)).collect();
            let mut s = cs(&f);
            if model == "SuspensionController" {
                let set = |s: &mut Box<dyn Slave>, n: &str| s.set_bool(&[vr(&f, n)], &[true]).unwrap();
                for n in ["b_sen_z", "b_sen_zdd", "b_cl_z", "b_cl_zdd"] {
                    set(&mut s, n);
                }
                s.set_int(&[vr(&f, "i_act_f")], &[2]).unwrap();
                s.set_real(&[vr(&f, "kp_zdd_f"), vr(&f, "ki_z_f"), vr(&f, "kd_zdd_f")], &[0.03, 0.01, 0.001]).unwrap();
            }
            s.enter_init(0.0, Some(30.0), None).unwrap();
            s.exit_init().unwrap();
            // the road is at rest for 5 s: start it at 5 s so the recorded part moves
            let start = if model == "RoadDisturbance" { 6000 } else { 0 };
            if start > 0 {
                for k in 0..start {
                    s.do_step(k as f64 * 1e-3, 1e-3).unwrap();
                }
            }
            stepped(&mut s, &ins, &outs, start, start + 500);
            let st = s.get_state().unwrap();
            let bytes = s.serialize_state(st).unwrap();
            let first = stepped(&mut s, &ins, &outs, start + 500, start + 1000);
            assert!(first.iter().any(|&b| f64::from_bits(b) != 0.0), "{model}: the recorded outputs are all zero");
            s.set_state(st).unwrap();
            let again = stepped(&mut s, &ins, &outs, start + 500, start + 1000);
            assert_eq!(first, again, "FMI {v} {model}: set FMU state");
            let st2 = s.deserialize_state(&bytes).unwrap();
            s.set_state(st2).unwrap();
            let third = stepped(&mut s, &ins, &outs, start + 500, start + 1000);
            assert_eq!(first, third, "FMI {v} {model}: deserialized FMU state");
            // a state from another model is refused
            let other = open(v, if model == "RoadDisturbance" { "SuspensionPlant" } else { "RoadDisturbance" });
            let mut o = cs(&other);
            let e = o.deserialize_state(&bytes).unwrap_err().to_string();
            assert!(e.contains("DeSerializeFMUstate") || e.contains("DeserializeFMUState") || e.contains("another"), "{e}");
        }
    }
}

#[test]
fn road_model_exchange_events_match_co_simulation() {
    for v in [2, 3] {
        let f = open(v, "RoadDisturbance");
        let outs: Vec<u32> = ["d_fr", "d_rl", "zr_fl"].iter().map(|n| vr(&f, n)).collect();
        let mut c = cs(&f);
        let mut m = me(&f);
        for s in [&mut c, &mut m] {
            s.enter_init(0.0, Some(30.0), None).unwrap();
            s.exit_init().unwrap();
        }
        let mut ev = m.update_discrete_states().unwrap();
        m.enter_continuous_time_mode().unwrap();
        let (mut yc, mut ym) = (vec![0.0; 3], vec![0.0; 3]);
        for k in 0..7000 {
            let t = k as f64 * 1e-3;
            if k > 0 {
                let te = ev.next_event.expect("the road announces its next sample");
                assert!((te - t).abs() < 1e-12, "next event {te} at step {k}");
                m.set_time(te).unwrap();
                m.enter_event_mode().unwrap();
                ev = m.update_discrete_states().unwrap();
                m.enter_continuous_time_mode().unwrap();
            }
            c.get_real(&outs, &mut yc).unwrap();
            m.get_real(&outs, &mut ym).unwrap();
            assert_eq!(yc, ym, "t = {t}");
            c.do_step(t, 1e-3).unwrap();
        }
        assert!(yc[0] != 0.0);
    }
}

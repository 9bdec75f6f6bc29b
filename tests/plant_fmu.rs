//! The SuspensionPlant FMU against the analytic response of its matrices, FMI 2.0 and 3.0.

mod common;
use common::*;
use nalgebra::{DMatrix, DVector};
use suspension_models::PlantSpec;

fn mats(s: &PlantSpec) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let m = |v: &Vec<Vec<f64>>| DMatrix::from_row_slice(v.len(), v[0].len(), &v.iter().flatten().copied().collect::<Vec<_>>());
    (m(&s.a), m(&s.b), m(&s.c))
}

/// y(t) for x(0) = 0 and a constant input u: C A^-1 (e^{At} - I) B u (A is invertible).
fn step_response(s: &PlantSpec, u: &DVector<f64>, t: f64) -> DVector<f64> {
    let (a, b, c) = mats(s);
    let n = a.nrows();
    let ainv = a.clone().try_inverse().unwrap();
    &c * &ainv * ((&a * t).exp() - DMatrix::identity(n, n)) * &b * u
}

fn rel_err(got: &[Vec<f64>], want: &[DVector<f64>]) -> f64 {
    let scale: Vec<f64> = (0..want[0].len()).map(|j| want.iter().map(|w| w[j].abs()).fold(0.0, f64::max).max(1e-300)).collect();
    let mut e: f64 = 0.0;
    for (g, w) in got.iter().zip(want) {
        for j in 0..w.len() {
            e = e.max((g[j] - w[j]).abs() / scale[j]);
        }
    }
    e
}

#[test]
fn co_simulation_step_response_is_exact() {
    let spec = PlantSpec::surrogate();
    let u = DVector::from_vec(vec![1.0, 0.0, -0.5, 0.25]);
    for v in [2, 3] {
        let f = open(v, "SuspensionPlant");
        let mut s = cs(&f);
        let uv: Vec<u32> = ["u_fr", "u_fl", "u_rr", "u_rl"].iter().map(|n| vr(&f, n)).collect();
        let yv: Vec<u32> = ["z", "zdot", "zddot", "theta"].iter().map(|n| vr(&f, n)).collect();
        s.enter_init(0.0, None, None).unwrap();
        s.exit_init().unwrap();
        s.set_real(&uv, u.as_slice()).unwrap();
        let (mut got, mut want) = (vec![], vec![]);
        for k in 0..=2000 {
            let t = k as f64 * 1e-3;
            if k % 50 == 0 && k > 0 {
                let mut y = vec![0.0; 4];
                s.get_real(&yv, &mut y).unwrap();
                got.push(y);
                want.push(step_response(&spec, &u, t));
            }
            s.do_step(t, 1e-3).unwrap();
        }
        let e = rel_err(&got, &want);
        assert!(e < 1e-9, "FMI {v} CS: max relative error {e:e}");
    }
}

#[test]
fn model_exchange_derivatives_and_jacobian_are_the_matrices() {
    let spec = PlantSpec::surrogate();
    let (a, b, c) = mats(&spec);
    for v in [2, 3] {
        let f = open(v, "SuspensionPlant");
        let mut s = me(&f);
        let uv: Vec<u32> = ["u_fr", "u_fl", "u_rr", "u_rl"].iter().map(|n| vr(&f, n)).collect();
        s.enter_init(0.0, None, None).unwrap();
        s.exit_init().unwrap();
        let ev = s.update_discrete_states().unwrap();
        assert!(ev.next_event.is_none());
        s.enter_continuous_time_mode().unwrap();
        let x: Vec<f64> = (0..8).map(|i| 0.1 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let uval = [0.3, -0.2, 0.1, 0.05];
        s.set_states(&x).unwrap();
        s.set_real(&uv, &uval).unwrap();
        let mut dx = vec![0.0; 8];
        s.get_derivatives(&mut dx).unwrap();
        let want = &a * DVector::from_vec(x.clone()) + &b * DVector::from_row_slice(&uval);
        for i in 0..8 {
            assert!((dx[i] - want[i]).abs() <= 1e-12 * want[i].abs().max(1.0), "FMI {v}: dx[{i}] {} vs {}", dx[i], want[i]);
        }
        // directional derivative d zddot / d x_z = C[3,1]
        let (zdd, xz) = (vr(&f, "zddot"), vr(&f, "x_z"));
        let mut o = [0.0];
        s.directional_derivative(&[zdd], &[xz], &[1.0], &mut o).unwrap();
        assert_eq!(o[0], c[(2, 0)]);
        let dxz = vr(&f, "der(x_zdot)");
        s.directional_derivative(&[dxz], &[uv[0]], &[2.0], &mut o).unwrap();
        assert_eq!(o[0], 2.0 * b[(1, 0)]);
    }
}

#[test]
fn model_exchange_integrates_to_the_analytic_response() {
    // classical RK4 at 0.1 ms through the FMU's derivatives, against expm
    let spec = PlantSpec::surrogate();
    let u = DVector::from_vec(vec![1.0, 1.0, 1.0, 1.0]);
    for v in [2, 3] {
        let f = open(v, "SuspensionPlant");
        let mut s = me(&f);
        let uv: Vec<u32> = ["u_fr", "u_fl", "u_rr", "u_rl"].iter().map(|n| vr(&f, n)).collect();
        let zdd = vr(&f, "zddot");
        s.enter_init(0.0, None, None).unwrap();
        s.exit_init().unwrap();
        s.update_discrete_states().unwrap();
        s.enter_continuous_time_mode().unwrap();
        s.set_real(&uv, u.as_slice()).unwrap();
        let h = 1e-4;
        let mut x = vec![0.0; 8];
        let deriv = |s: &mut Box<dyn codesign::master::Slave>, t: f64, x: &[f64]| {
            s.set_time(t).unwrap();
            s.set_states(x).unwrap();
            let mut d = vec![0.0; 8];
            s.get_derivatives(&mut d).unwrap();
            d
        };
        let (mut got, mut want) = (vec![], vec![]);
        for k in 0..5000 {
            let t = k as f64 * h;
            let k1 = deriv(&mut s, t, &x);
            let x2: Vec<f64> = x.iter().zip(&k1).map(|(a, b)| a + h / 2.0 * b).collect();
            let k2 = deriv(&mut s, t + h / 2.0, &x2);
            let x3: Vec<f64> = x.iter().zip(&k2).map(|(a, b)| a + h / 2.0 * b).collect();
            let k3 = deriv(&mut s, t + h / 2.0, &x3);
            let x4: Vec<f64> = x.iter().zip(&k3).map(|(a, b)| a + h * b).collect();
            let k4 = deriv(&mut s, t + h, &x4);
            for i in 0..8 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            if (k + 1) % 500 == 0 {
                s.set_states(&x).unwrap();
                let mut y = [0.0];
                s.get_real(&[zdd], &mut y).unwrap();
                got.push(vec![y[0]]);
                want.push(DVector::from_vec(vec![step_response(&spec, &u, t + h)[2]]));
            }
        }
        let e = rel_err(&got, &want);
        assert!(e < 1e-6, "FMI {v} ME: max relative error {e:e}");
    }
}

#[test]
fn a_bad_matrix_entry_is_refused_by_name() {
    for v in [2, 3] {
        let f = open(v, "SuspensionPlant");
        let mut s = cs(&f);
        let a = vr(&f, if v == 2 { "A[2,1]" } else { "A" });
        let r = if v == 2 {
            s.set_real(&[a], &[f64::NAN])
        } else {
            let mut vals = vec![0.0; 64];
            vals[8] = f64::NAN;
            s.set_real(&[a], &vals)
        };
        let e = r.unwrap_err().to_string();
        assert!(e.contains("A[2,1] = NaN is not a finite number"), "{e}");
        // a non-zero D where the exported model has none: refused at initialisation
        let d = vr(&f, if v == 2 { "D[1,1]" } else { "D" });
        let vals = if v == 2 { vec![1.0] } else { [1.0].into_iter().chain(std::iter::repeat_n(0.0, 15)).collect() };
        s.set_real(&[d], &vals).unwrap();
        s.enter_init(0.0, None, None).unwrap();
        let e = s.exit_init().unwrap_err().to_string();
        assert!(e.contains("D[1,1] = 1: this FMU was exported with D = 0"), "{e}");
    }
}

/// Steps the plant cannot take (a NaN time, a step so long the discretisation overflows) are
/// refused with an error naming them, and the instance goes on exactly where it was.
#[test]
fn refused_steps_leave_the_instance_usable() {
    for v in [2, 3] {
        let f = open(v, "SuspensionPlant");
        let (mut a, mut b) = (cs(&f), cs(&f));
        let uv: Vec<u32> = ["u_fr", "u_fl", "u_rr", "u_rl"].iter().map(|n| vr(&f, n)).collect();
        let zv = [vr(&f, "zddot")];
        for s in [&mut a, &mut b] {
            s.enter_init(0.0, None, None).unwrap();
            s.exit_init().unwrap();
            s.set_real(&uv, &[1.0, 0.0, -0.5, 0.25]).unwrap();
            s.do_step(0.0, 1e-3).unwrap();
        }
        let e = a.do_step(f64::NAN, 1e-3).unwrap_err().to_string();
        assert!(e.contains("currentCommunicationPoint = NaN"), "FMI {v}: {e}");
        let e = a.do_step(1e-3, 1e300).unwrap_err().to_string();
        assert!(e.contains("the step was not taken"), "FMI {v}: {e}");
        // a continues as b, which never saw the refused calls
        let (mut ya, mut yb) = ([0.0], [0.0]);
        for s in [&mut a, &mut b] {
            s.do_step(1e-3, 1e-3).unwrap();
        }
        a.get_real(&zv, &mut ya).unwrap();
        b.get_real(&zv, &mut yb).unwrap();
        assert_eq!(ya[0].to_bits(), yb[0].to_bits(), "FMI {v}");
    }
}

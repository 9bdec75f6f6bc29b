//! The classical baselines: gains re-derived by hand, stability verdicts against the
//! eigenvalues of the closed-loop linear model, the LTI form of the PID against the PID path.

use codesign::analysis::baseline::{self, eigen_verdict, settles, Verdict};
use codesign::analysis::linear::{closed_loop, LinearPlant, LtiLaw};
use codesign::evaluate::native::NativeLoop;
use nalgebra::{Complex, DMatrix};
use std::f64::consts::PI;
use suspension_models::{Catalogue, Design, PlantSpec};

const TS: f64 = 1e-3;

/// u(all four) -> zddot of the sampled surrogate at f, straight from the matrices.
fn g_all(f: f64) -> Complex<f64> {
    let p = PlantSpec::surrogate();
    let n = p.n();
    let flat = |x: &[Vec<f64>]| x.iter().flatten().copied().collect::<Vec<f64>>();
    let (ad, bd) = suspension_models::linalg::zoh(&flat(&p.a), &flat(&p.b), n, 4, TS);
    let c = |v: f64| Complex::new(v, 0.0);
    let z = Complex::from_polar(1.0, 2.0 * PI * f * TS);
    let m = DMatrix::from_fn(n, n, |i, j| if i == j { z } else { c(0.0) } - c(ad[i * n + j]));
    let b = DMatrix::from_fn(n, 1, |i, _| c((0..4).map(|j| bd[i * 4 + j]).sum()));
    let x = m.lu().solve(&b).unwrap();
    let ia = p.outputs().iter().position(|o| o == "zddot").unwrap();
    (0..n).map(|j| c(p.c[ia][j]) * x[j]).sum()
}

/// Frequency in [lo, hi] where the phase of G is `target` deg (phase falls with f there).
fn bisect(target: f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if g_all(mid).arg().to_degrees() > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn phase_margin_gains_rederived_by_hand() {
    let tuned = baseline::tuned_gains(&PlantSpec::surrogate(), TS).unwrap();
    let find = |kind: &str, pm: f64| tuned.iter().find(|t| t.kind == kind && t.pm_deg == pm).unwrap().clone();

    // P, PM 60: angle G = -120 deg, Kp = 1 / |G|
    let f = bisect(-120.0, 10.0, 20.0);
    let kp = 1.0 / g_all(f).norm();
    let t = find("P", 60.0);
    assert!((t.f_hz - f).abs() / f < 1e-4, "{} vs {f}", t.f_hz);
    assert!((t.kp - kp).abs() / kp < 1e-4, "{} vs {kp}", t.kp);
    // the published point (-120 deg at 15.8 Hz, 28.38 dB) gives 10^(-28.38/20) = 0.0381
    assert!((kp - 10f64.powf(-28.38 / 20.0)).abs() / kp < 0.03, "{kp}");

    // PI, PM 60: angle G = -180 + 60 + 90 - 60 = -90 deg; Ti w = tan 60 deg; |C G| = 1
    let f = bisect(-90.0, 5.0, 12.0);
    let w = 2.0 * PI * f;
    let ti = 3f64.sqrt() / w;
    let kp = ti * w / ((1.0 + (ti * w).powi(2)).sqrt() * g_all(f).norm());
    let t = find("PI", 60.0);
    assert!((t.kp - kp).abs() / kp < 1e-4, "{} vs {kp}", t.kp);
    assert!((t.ki - kp / ti).abs() / (kp / ti) < 1e-4, "{} vs {}", t.ki, kp / ti);
    // the controller then has angle -30 deg and gain 1/|G| at the crossover
    let w = 2.0 * PI * t.f_hz;
    let c = Complex::new(t.kp, 0.0) + Complex::new(0.0, -t.ki / w);
    assert!((c.arg().to_degrees() + 30.0).abs() < 1e-6);
}

fn p_design(kp: f64, class: u8) -> Design {
    Design { i_act_f: class, i_act_r: class, b_sen_zdd: true, b_cl_zdd: true, kp_zdd_f: kp, kp_zdd_r: kp, ..Design::default() }
}

/// The linear verdict (eigenvalues) and the simulated one, saturation off.
fn verdicts(native: &NativeLoop, plant: &LinearPlant, law: &LtiLaw, sim: Option<&Design>) -> (Verdict, f64, bool) {
    let (rho, v) = eigen_verdict(&closed_loop(plant, law, native.delay).unwrap());
    let tr = match sim {
        Some(d) => native.run(d, true),
        None => native.run_law(&mut law.clone(), (3, 3), true),
    };
    (v, rho, settles(&tr))
}

#[test]
fn stability_verdicts_agree_with_the_closed_loop_eigenvalues() {
    let spec = PlantSpec::surrogate();
    let mut native = baseline::verdict_loop(&spec, Catalogue::paper()).unwrap();
    native.saturation = false;
    let plant = LinearPlant::new(&spec, TS).unwrap();
    let k = plant.kept.len();
    let rho_p = |kp: f64| eigen_verdict(&closed_loop(&plant, &LtiLaw::pid(&p_design(kp, 3), TS, k), 2).unwrap()).0;

    // the stability limit of the P loop, by bisection on the spectral radius
    let (mut lo, mut hi) = (0.05, 0.5);
    assert!(rho_p(lo) < 1.0 && rho_p(hi) > 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if rho_p(mid) < 1.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let crit = lo;
    // docs/surrogate_plant.md: with the 2-sample delay P = 0.17 on zddot is unstable, 0.04 stable
    assert!(crit > 0.04 && crit < 0.17, "critical P gain {crit}");

    let mut cases: Vec<(String, Design)> =
        [0.01, 0.04, 0.1, 0.17, 0.3, 0.97 * crit, 1.03 * crit].iter().map(|kp| (format!("P {kp:.4}"), p_design(*kp, 3))).collect();
    let tuned = baseline::tuned_gains(&spec, TS).unwrap();
    for t in &tuned {
        cases.push((format!("{} PM {}", t.kind, t.pm_deg), baseline::pid_design(t, 3)));
    }
    let z_pid = Design {
        i_act_f: 3,
        i_act_r: 3,
        b_sen_z: true,
        b_cl_z: true,
        kp_z_f: 2.0,
        kp_z_r: 1.5,
        ki_z_f: 0.01,
        ki_z_r: 0.005,
        kd_z_f: 0.01,
        kd_z_r: 0.008,
        ..Design::default()
    };
    cases.push(("z PID".into(), z_pid));
    let (mut stable, mut unstable) = (0, 0);
    for (name, d) in &cases {
        let (v, rho, sim) = verdicts(&native, &plant, &LtiLaw::pid(d, TS, k), Some(d));
        assert_eq!(
            v.settles(),
            sim,
            "{name}: eigenvalues say {v:?} (rho {rho}), the simulation {}",
            if sim { "settles" } else { "does not settle" }
        );
        if sim {
            stable += 1
        } else {
            unstable += 1
        }
    }
    // LQR, full state and with the estimator, both weightings
    let (a, b2, _, _) = plant.reduced();
    let window = NativeLoop::default_system();
    let l = baseline::kalman_gain(&plant, &window).unwrap();
    // Bryson's weighting with class 3's limit (5 Nm)
    for bryson in [None, Some(Catalogue::paper().limit(3))] {
        let (q, r) = baseline::lqr_weights(&plant, &window, bryson);
        let gain = codesign::analysis::lqr::lqr(&a, &b2, &q, &r).unwrap();
        for law in [LtiLaw::state_feedback(&gain), LtiLaw::estimator(&gain, &l, &plant)] {
            let (v, rho, sim) = verdicts(&native, &plant, &law, None);
            assert_eq!(v.settles(), sim, "LQR {bryson:?}: eigenvalues say {v:?} (rho {rho})");
            if sim {
                stable += 1
            } else {
                unstable += 1
            }
        }
    }
    assert!(stable >= 5 && unstable >= 3, "{stable} stable, {unstable} unstable cases");
}

#[test]
fn pid_as_an_lti_law_runs_like_the_pid_path() {
    let native = NativeLoop::default_system();
    let k = native.kept.len();
    let designs = [
        p_design(0.03, 2),
        Design {
            i_act_f: 3,
            i_act_r: 1,
            b_sen_z: true,
            b_sen_zdd: true,
            b_cl_z: true,
            b_cl_zdd: true,
            kp_z_f: 1.2,
            ki_z_f: 0.004,
            kd_z_f: 0.007,
            kp_z_r: 0.4,
            kd_z_r: 0.002,
            kp_zdd_f: 0.02,
            ki_zdd_f: 0.006,
            kd_zdd_r: 0.0003,
            ..Design::default()
        },
    ];
    for d in &designs {
        let a = native.run(d, false).fv();
        let b = native.run_law(&mut LtiLaw::pid(d, TS, k), (d.i_act_f, d.i_act_r), false).fv();
        assert!((a - b).abs() <= 1e-9 * a, "{a} vs {b}");
    }
}

#[test]
fn every_baseline_is_reported_with_agreeing_verdicts() {
    let (tuned, all) = baseline::all(&PlantSpec::surrogate(), Catalogue::paper()).unwrap();
    assert_eq!(tuned.len(), 6);
    assert_eq!(all.len(), 6 * 3 + 3 * 2 * 2);
    for b in &all {
        assert!(b.cost_percent > 0.0 && b.cost_percent <= 100.0 + 1e-9, "{}", b.label());
        assert_eq!(b.linear.settles(), b.simulated_settles, "{}: {:?}, rho {}", b.label(), b.linear, b.spectral_radius);
        assert!(!b.fv.is_nan());
    }
    // P tuning costs what docs/method.md §6 says an acceleration loop with [1,1] costs: 18.6 %
    let p11 = all.iter().find(|b| b.method == "P" && b.classes == [1, 1]).unwrap();
    assert!((p11.cost_percent - 18.6).abs() < 0.05);
}

#[test]
fn compare_writes_the_table_and_the_figure_16_layout() {
    use codesign::optimise::Point;
    let native = NativeLoop::default_system();
    let active = p_design(0.03, 1);
    let front: Vec<Point> = [Design::default(), active]
        .iter()
        .enumerate()
        .map(|(i, d)| Point {
            point: i + 1,
            cap_percent: d.cost_percent(),
            cost_percent: d.cost_percent(),
            fv: native.run(d, false).fv(),
            nondominated: true,
            design: *d,
            generations: 0,
        })
        .collect();
    let (_, all) = baseline::all(&PlantSpec::surrogate(), Catalogue::paper()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    // the front re-simulated as the baselines are gives the FVs it was made with, bit for bit
    let rows = baseline::front_points(&front, &PlantSpec::surrogate(), Catalogue::paper()).unwrap();
    assert!(front.iter().zip(&rows).all(|(p, b)| p.fv.to_bits() == b.fv.to_bits() && b.stable()), "{rows:?}");
    let about =
        codesign::report::compare::About { plant: "the surrogate".into(), short: "surrogate plant".into(), catalogue: Catalogue::paper() };
    codesign::report::compare::write(dir.path(), &about, &front, &rows, &all, None).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("compare.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + front.len() + all.len());
    // a P [1,1] baseline's gap is measured against the active front point (same cost class)
    let p = all.iter().find(|b| b.method == "P" && b.tuning == "PM 60" && b.classes == [1, 1]).unwrap();
    let (f, g) = codesign::analysis::compare::gap(&front, p).unwrap();
    assert_eq!(f, front[1].fv);
    assert!((g - (p.fv - f) / f * 100.0).abs() < 1e-12);
    let md = std::fs::read_to_string(dir.path().join("compare.md")).unwrap();
    assert_eq!(md.lines().filter(|l| l.starts_with("| P ") || l.starts_with("| PI ") || l.starts_with("| LQR")).count(), all.len());
    let svg = std::fs::read_to_string(dir.path().join("compare.svg")).unwrap();
    // a marker per baseline: filled polygons for stable ones (and the front's points), outlines
    // for the others; each method in the legend; round ticks read back
    let stable = all.iter().filter(|b| b.stable()).count();
    assert!(svg.matches("<polygon").count() >= stable + front.len(), "{stable} stable baselines");
    for b in &all {
        assert!(svg.contains(&format!(">\n{}", b.method)) || svg.contains(&format!(">{}", b.method)), "{} not in the legend", b.method);
    }
    let (ys, xs) = codesign::report::plot::read_ticks(&svg);
    assert!(codesign::report::axis::is_round(&ys[0]) && codesign::report::axis::is_round(&xs), "{ys:?} {xs:?}");
    assert!(svg.trim_end().ends_with("</svg>"));
}

/// The per-design verdict that simulate and the sweep's points report: the paper's PM 30 P
/// tuning (kp_zdd = 0.17 on both axles, reported unstable by the paper; the surrogate's limit is
/// kp = 0.149 with the rig's delay) is linearly unstable with a spectral radius above 1, though
/// saturation holds its simulation in a limit cycle; kp_zdd = 0.04 is stable.
#[test]
fn a_design_past_the_stability_limit_is_reported_unstable() {
    let (p, cat) = (PlantSpec::surrogate(), Catalogue::paper());
    let pm30 = Design { i_act_f: 1, i_act_r: 1, b_sen_zdd: true, b_cl_zdd: true, kp_zdd_f: 0.17, kp_zdd_r: 0.17, ..Default::default() };
    let (rho, v) = baseline::design_verdict(&p, &pm30, cat).unwrap();
    assert_eq!(v, Verdict::Unstable);
    assert!(rho > 1.0 && rho < 1.1, "rho = {rho}");
    let ok = Design { kp_zdd_f: 0.04, kp_zdd_r: 0.04, ..pm30 };
    let (rho, v) = baseline::design_verdict(&p, &ok, cat).unwrap();
    assert!(v == Verdict::Stable && rho < 1.0, "{v:?} {rho}");
    // the simulation alone does not show it: it settles into a saturated limit cycle
    let native = NativeLoop::with_catalogue(&p, cat).unwrap();
    assert!(!native.run(&pm30, false).metrics.unstable);
}

/// The marginal modes: an integral gain on zddot puts an eigenvalue at exactly z = 1 (zddot has
/// no DC gain, so the integrator's constant is unobservable and harmless), and a tiny z-loop
/// integral gain (as the front's 1e-7..1e-14) one within 1e-10 of 1, below what the dense
/// eigenvalue solver resolves: neither is an instability.
#[test]
fn marginal_modes_are_not_instabilities() {
    let (p, cat) = (PlantSpec::surrogate(), Catalogue::paper());
    let zdd_i = Design {
        i_act_f: 2,
        i_act_r: 2,
        b_sen_zdd: true,
        b_cl_zdd: true,
        kp_zdd_f: 0.03,
        kp_zdd_r: 0.03,
        ki_zdd_f: 0.005,
        ki_zdd_r: 0.005,
        ..Default::default()
    };
    let (rho, v) = baseline::design_verdict(&p, &zdd_i, cat).unwrap();
    assert!(v == Verdict::Marginal && rho < 1.0, "{v:?} {rho}");
    for ki in [1e-7, 1e-10, 1e-14] {
        let z_i = Design { b_sen_z: true, b_cl_z: true, kp_z_f: 0.5, kp_z_r: 0.5, ki_z_f: ki, ki_z_r: ki, ..zdd_i };
        let (rho, v) = baseline::design_verdict(&p, &z_i, cat).unwrap();
        assert!(v != Verdict::Unstable && rho < 1.0, "ki_z = {ki}: {v:?} {rho}");
    }
}

/// `validate` on a plant whose actuators act twice as hard (B doubled: the surrogate's loop
/// gain x2): the front point the linear closed loop calls unstable there runs "stable" only
/// because saturation holds it; without saturation (limits at f64::MAX, an
/// independent check) its run diverges, and the stable point's does not.
#[test]
fn validate_reports_the_linear_verdict_on_the_other_plant() {
    use codesign::jobs::{pareto::EvalPath, validate};
    use codesign::optimise::Point;
    let cat = Catalogue::paper();
    let gentle = Design { i_act_f: 3, i_act_r: 3, b_sen_zdd: true, b_cl_zdd: true, kp_zdd_f: 0.03, kp_zdd_r: 0.03, ..Default::default() };
    let hard = Design { kp_zdd_f: 0.1, kp_zdd_r: 0.1, ..gentle };
    let point = |i: usize, d: Design| Point {
        point: i,
        cap_percent: 100.0,
        cost_percent: cat.cost_percent(&d),
        fv: 20_000.0 + i as f64,
        nondominated: true,
        design: d,
        generations: 1,
    };
    let dir = tempfile::tempdir().unwrap();
    let front = dir.path().join("pareto.json");
    std::fs::write(&front, serde_json::to_string(&[point(1, gentle), point(2, hard)]).unwrap()).unwrap();
    let mut other = PlantSpec::surrogate();
    for row in other.b.iter_mut() {
        for x in row.iter_mut() {
            *x *= 2.0;
        }
    }
    let path = EvalPath::Native { plant: Some(Box::new(other.clone())), catalogue: Box::new(cat.clone()) };
    let r = validate::run(&front, &path, &Default::default(), &dir.path().join("v"), 1).unwrap();
    let row = |i: usize| r.rows.iter().find(|x| x.point == i).unwrap();
    let (g, h) = (row(1), row(2));
    assert!(g.stable_other && g.linear_other.is_some_and(|(rho, v)| v != Verdict::Unstable && rho < 1.0), "{:?}", g.linear_other);
    assert!(h.stable_other && h.linear_other.is_some_and(|(rho, v)| v == Verdict::Unstable && rho > 1.0), "{:?}", h.linear_other);
    let mut free = cat.clone();
    for a in free.actuators.iter_mut() {
        a.limit_nm = f64::MAX;
    }
    let unsaturated = NativeLoop::with_catalogue(&other, &free).unwrap();
    let m = unsaturated.run(&hard, false).metrics;
    assert!(m.unstable, "the unsaturated run of the hard design settles: {m:?} {:?}", h.linear_other);
    assert!(!unsaturated.run(&gentle, false).metrics.unstable);
    let md = std::fs::read_to_string(dir.path().join("v/validate.md")).unwrap();
    assert!(md.contains("UNSTABLE (rho 1.") && md.contains("stable (rho 0.9"), "{md}");
    let csv = std::fs::read_to_string(dir.path().join("v/validate.csv")).unwrap();
    assert!(
        csv.lines().next().unwrap().ends_with("\"spectral_radius_other\",\"linear_verdict_other\"") && csv.contains(",Unstable"),
        "{csv}"
    );
}

/// `compare` never prints a front's recorded FVs beside baselines of another plant: it
/// re-simulates the front's designs on its own plant, and says when the recorded ones differ.
#[test]
fn compare_resimulates_a_front_made_on_another_plant() {
    let cat = Catalogue::paper();
    let d = Design { i_act_f: 2, i_act_r: 2, b_sen_zdd: true, b_cl_zdd: true, kp_zdd_f: 0.03, kp_zdd_r: 0.03, ..Default::default() };
    let native = NativeLoop::with_catalogue(&PlantSpec::surrogate(), cat).unwrap();
    let here = native.run(&d, false).fv();
    let dir = tempfile::tempdir().unwrap();
    for (name, recorded, moved) in [("same", here, false), ("other", 1.5 * here, true)] {
        let p = codesign::optimise::Point {
            point: 1,
            cap_percent: 100.0,
            cost_percent: cat.cost_percent(&d),
            fv: recorded,
            nondominated: true,
            design: d,
            generations: 1,
        };
        let front = dir.path().join(format!("{name}.json"));
        std::fs::write(&front, serde_json::to_string(&[p]).unwrap()).unwrap();
        let out = dir.path().join(name);
        let r = codesign::jobs::compare::run(&front, &out, &PlantSpec::surrogate(), codesign::report::record::PlantRecord::Surrogate, cat)
            .unwrap();
        assert_eq!(r.front[0].fv.to_bits(), here.to_bits(), "{name}");
        assert_eq!(r.recorded_difference > codesign::jobs::compare::SAME_PLANT, moved, "{name}: {}", r.recorded_difference);
        let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
        assert_eq!(md.contains("was made on another plant"), moved, "{name}");
    }
}

//! `codesign run` on a single FMU and on an SSP, and the SSP round trip of the default system.

mod common;
use codesign::evaluate::fmu::{default_spec, FmuLoop};
use codesign::master::run::{RunError, RunOptions};
use codesign::master::ssp;
use common::*;
use suspension_models::linalg::DiscreteLti;
use suspension_models::{Design, PlantSpec};

/// `run` into a string.
fn run(o: &RunOptions) -> Result<String, RunError> {
    let mut out = vec![];
    codesign::master::run::run(o, &mut out)?;
    Ok(String::from_utf8(out).unwrap())
}

fn parse(csv: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut l = csv.lines();
    let h = l.next().unwrap().split(',').map(|s| s.trim_matches('"').to_string()).collect();
    (h, l.map(|r| r.split(',').map(|x| x.parse().unwrap()).collect()).collect())
}

#[test]
fn run_a_plant_fmu_with_start_values_and_an_input_table() {
    let s = PlantSpec::surrogate();
    let f = |m: &Vec<Vec<f64>>| m.iter().flatten().copied().collect::<Vec<_>>();
    let lti = DiscreteLti::zoh(&f(&s.a), &f(&s.b), &f(&s.c), &f(&s.d), 8, 4, 1e-3);
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    std::fs::write(&input, "\"time\",\"u_rl\"\n0,0\n0.005,2\n").unwrap();
    for v in [2, 3] {
        let file = fmu_dir().join(format!("fmi{v}/SuspensionPlant.fmu"));
        let csv = run(&RunOptions {
            start: vec![("u_fr".into(), "1".into())],
            stop: Some(0.02),
            step: Some(1e-3),
            input: Some(input.clone()),
            ..RunOptions::new(file)
        })
        .unwrap();
        let (h, rows) = parse(&csv);
        assert_eq!(h, ["time", "z", "zdot", "zddot", "theta"]);
        assert_eq!(rows.len(), 21);
        // reference: the ZOH recursion with u_fr = 1 and u_rl = 0 before 5 ms, 2 from then on
        let (mut x, mut xn, mut y) = (vec![0.0; 8], vec![0.0; 8], vec![0.0; 4]);
        for (k, r) in rows.iter().enumerate() {
            lti.output(&x, &[0.0; 4], &mut y);
            for j in 0..4 {
                assert!(
                    (r[j + 1] - y[j]).abs() <= 1e-12 * y[j].abs().max(1e-9),
                    "FMI {v} k {k} col {}: {} vs {}",
                    h[j + 1],
                    r[j + 1],
                    y[j]
                );
            }
            let u = [1.0, 0.0, 0.0, if k >= 5 { 2.0 } else { 0.0 }];
            lti.step(&x, &u, &mut xn);
            std::mem::swap(&mut x, &mut xn);
        }
    }
}

#[test]
fn the_default_system_survives_an_ssp_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("default.ssp");
    for v in [2, 3] {
        let spec = default_spec(&fmu_dir(), v);
        ssp::write(&spec, &path).unwrap();
        let ssp = ssp::read(&path, 1e-3).unwrap();
        assert_eq!(ssp.spec.components.len(), 3);
        assert_eq!(ssp.spec.connections.len(), 10);
        assert_eq!(ssp.spec.stop, 30.0);
        let mut a = FmuLoop::new(&ssp.spec).unwrap();
        let mut b = FmuLoop::new(&spec).unwrap();
        assert_eq!(a.system().order(), b.system().order());
        let (fa, fb) = (a.run(&Design::default(), false).unwrap().fv(), b.run(&Design::default(), false).unwrap().fv());
        assert_eq!(fa.to_bits(), fb.to_bits(), "FMI {v}");
        // and `codesign run` on it writes every output
        let csv = run(&RunOptions { start: vec![("road.k".into(), "6".into())], stop: Some(0.01), ..RunOptions::new(&path) }).unwrap();
        let (h, rows) = parse(&csv);
        assert!(h.contains(&"plant.zddot".to_string()) && h.contains(&"controller.cost_percent".to_string()), "{h:?}");
        assert_eq!(rows.len(), 11);
    }
}

#[test]
fn bad_ssp_and_run_inputs_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.ssp");
    std::fs::write(&p, b"nope").unwrap();
    let e = ssp::read(&p, 1e-3).err().unwrap().to_string();
    assert!(e.contains("not a valid SSP (zip) archive"), "{e}");
    let input = dir.path().join("in.csv");
    std::fs::write(&input, "\"time\",\"nonexistent\"\n0,1\n").unwrap();
    let file = fmu_dir().join("fmi2/SuspensionPlant.fmu");
    let e = run(&RunOptions { stop: Some(0.01), input: Some(input.clone()), ..RunOptions::new(&file) }).err().unwrap().to_string();
    assert!(e.contains("no variable 'nonexistent'"), "{e}");
    std::fs::write(&input, "\"t\",\"u_fr\"\n0,1\n").unwrap();
    let e = run(&RunOptions { stop: Some(0.01), input: Some(input), ..RunOptions::new(&file) }).err().unwrap().to_string();
    assert!(e.contains("the first column must be \"time\""), "{e}");
    let e = run(&RunOptions { start: vec![("u_fr".into(), "abc".into())], stop: Some(0.01), ..RunOptions::new(file) })
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("u_fr = abc is not a number"), "{e}");
}

/// `run --output-variables`: a comma inside brackets belongs to the name, the flag repeats,
/// an unknown name is refused with the nearest ones, an unclosed bracket is refused.
#[test]
fn output_variables_take_bracketed_names_and_suggest_near_ones() {
    let fmu = fmu_dir().join("fmi2").join("SuspensionPlant.fmu");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.csv");
    let run = |vars: &[&str]| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_codesign"));
        c.args(["run", fmu.to_str().unwrap(), "--stop-time", "0.01", "--output", out.to_str().unwrap()]);
        for v in vars {
            c.args(["--output-variables", v]);
        }
        c.output().unwrap()
    };
    let o = run(&["A[1,2],zddot", "z"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(&out).unwrap();
    // the name with its comma quoted, as CSV readers expect
    assert_eq!(csv.lines().next().unwrap(), "\"time\",\"A[1,2]\",\"zddot\",\"z\"");
    let first: Vec<f64> = csv.lines().nth(1).unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(first[1], PlantSpec::surrogate().a[0][1], "A[1,2] is the plant's A[0][1]");
    let o = run(&["zddt"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("no variable 'zddt' (nearest: zddot, zdot;"), "{err}");
    let o = run(&["A[1,1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("an unclosed bracket"), "{err}");
}

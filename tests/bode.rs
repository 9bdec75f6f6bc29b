//! `codesign bode`: the response simulated through the plant FMUs against the analytic one.

mod common;

use codesign::analysis::frf::{self, SimSettings, CHANNELS};
use suspension_models::PlantSpec;

fn names() -> ([String; 4], Vec<String>) {
    (["u_fr", "u_fl", "u_rr", "u_rl"].map(String::from), vec!["zddot".into(), "z".into()])
}

#[test]
fn simulated_response_matches_the_analytic_one_from_1_to_100_hz() {
    let spec = PlantSpec::surrogate();
    let outs = spec.outputs();
    let idx = [outs.iter().position(|o| o == "zddot").unwrap(), outs.iter().position(|o| o == "z").unwrap()];
    let (inputs, outputs) = names();
    for (version, sine) in [(2, false), (3, false), (2, true)] {
        let s = SimSettings { sine, ..SimSettings::default() };
        let f = frf::grid(1.0, 100.0, if sine { 8 } else { 40 }, s.df);
        assert!(f[0] == 1.0 && *f.last().unwrap() == 100.0);
        let fmu = common::fmu_dir().join(format!("fmi{version}/SuspensionPlant.fmu"));
        let sim = frf::simulate(&fmu, &inputs, &outputs, &f, &s).unwrap();
        let an = frf::analytic(&spec, &idx, &f, Some(s.ts));
        for (ch, channel) in CHANNELS.iter().enumerate() {
            for (o, output) in outputs.iter().enumerate() {
                let (db, deg) = frf::difference(&sim.response.g[ch][o], &an.g[ch][o]);
                assert!(db < 0.1 && deg < 1.0, "FMI {version} {channel} -> {output}: {db} dB, {deg} deg");
                // far inside the acceptance: the response is exact once settled
                assert!(db < 1e-4 && deg < 1e-3, "FMI {version} {channel} -> {output}: {db} dB, {deg} deg");
            }
        }
        assert!(sim.window_mismatch < 1e-4, "{}", sim.window_mismatch);
    }
}

#[test]
fn one_actuator_is_a_quarter_of_all_four_on_heave() {
    // zddot at the CoG sees only the total force: each input alone gives 1/4 (-12.04 dB)
    let (inputs, outputs) = names();
    let s = SimSettings::default();
    let f = frf::grid(2.0, 50.0, 6, s.df);
    let sim = frf::simulate(&common::fmu_dir().join("fmi2/SuspensionPlant.fmu"), &inputs, &outputs, &f, &s).unwrap();
    for ch in 0..4 {
        for (a, b) in sim.response.g[ch][0].iter().zip(&sim.response.g[frf::ALL][0]) {
            assert!((a * 4.0 - b).norm() < 1e-6 * b.norm());
        }
    }
}

#[test]
fn bode_writes_the_table_and_the_figure() {
    let dir = tempfile::tempdir().unwrap();
    let o = codesign::analysis::bode::BodeOptions {
        fmu: common::fmu_dir().join("fmi3/SuspensionPlant.fmu"),
        map: vec![],
        f_lo: 1.0,
        f_hi: 100.0,
        points: 20,
        sim: SimSettings::default(),
    };
    let (r, _) = codesign::jobs::bode::run(&o, dir.path(), &mut |_, _| {}).unwrap();
    let (db, deg) = r.difference.expect("our plant FMU carries its matrices");
    assert!(db < 0.1 && deg < 1.0);
    let csv = std::fs::read_to_string(dir.path().join("bode.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + CHANNELS.len() * 2 * r.simulated.f_hz.len());
    assert!(csv.lines().nth(1).unwrap().split(',').all(|x| !x.is_empty()));
    let svg = std::fs::read_to_string(dir.path().join("bode.svg")).unwrap();
    // the published points, hollow markers in grey on the gain and phase panels, and their
    // legend entry
    assert_eq!(svg.matches(r##"stroke="#7F7F7F""##).count(), 2 * codesign::analysis::bode::PUBLISHED.len() + 1);
    assert_eq!(r.tuned.len(), 6);
}

#[test]
fn bad_bode_settings_are_named() {
    let (inputs, outputs) = names();
    let fmu = common::fmu_dir().join("fmi2/SuspensionPlant.fmu");
    let s = SimSettings::default();
    let e = frf::simulate(&fmu, &inputs, &outputs, &[600.0], &s).err().unwrap().to_string();
    assert!(e.contains("600") && e.contains("500"), "{e}");
    let e = frf::simulate(&fmu, &inputs, &outputs, &[1.0], &SimSettings { df: 0.3, ..s.clone() }).err().unwrap().to_string();
    assert!(e.contains("--df = 0.3"), "{e}");
    let bad = ["u_fr", "u_fl", "u_rr", "nope"].map(String::from);
    let e = frf::simulate(&fmu, &bad, &outputs, &[1.0], &s).err().unwrap().to_string();
    assert!(e.contains("nope"), "{e}");
    let e = frf::simulate(&fmu, &inputs, &["acc".to_string()], &[1.0], &s).err().unwrap().to_string();
    assert!(e.contains("acc") && e.contains("--map acc=NAME"), "{e}");
    // not a plant: its u_* are outputs
    let ctrl = common::fmu_dir().join("fmi2/SuspensionController.fmu");
    let e = frf::simulate(&ctrl, &inputs, &outputs, &[1.0], &s).err().unwrap().to_string();
    assert!(e.contains("'u_fr' is a continuous output, not an input") && e.contains("--map u_fr=NAME"), "{e}");
}

/// Our plant FMUs linearised as another tool's would be (their plant.json not read): through
/// Model Exchange, A, B, C, D equal the surrogate's (the FMU's own state derivatives and outputs
/// against the matrices it was built from), on both standards.
#[test]
fn a_plant_fmu_linearised_through_model_exchange_is_its_plant_file() {
    let want = PlantSpec::surrogate();
    for version in [2, 3] {
        let fmu = common::fmu_dir().join(format!("fmi{version}/SuspensionPlant.fmu"));
        let fmu = codesign::master::Fmu::open(&fmu).unwrap();
        let got = codesign::analysis::bode::linearised(&fmu, &[]).unwrap().expect("the plant FMU has Model Exchange");
        assert_eq!(got.input_names, ["u_fr", "u_fl", "u_rr", "u_rl"], "FMI {version}");
        assert_eq!(got.output_names, want.outputs(), "FMI {version}");
        for (name, g, w) in [("A", &got.a, &want.a), ("B", &got.b, &want.b), ("C", &got.c, &want.c), ("D", &got.d, &want.d)] {
            let scale = w.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
            assert_eq!((g.len(), g[0].len()), (w.len(), w[0].len()), "FMI {version} {name}");
            let worst = g.iter().flatten().zip(w.iter().flatten()).map(|(a, b)| (a - b).abs()).fold(0.0f64, f64::max);
            assert!(worst <= 1e-7 * scale, "FMI {version} {name}: off by {worst:e} (largest entry {scale:e})");
        }
        let how = codesign::analysis::bode::derived_how(&got).unwrap();
        assert!(how.contains("linearised at t = 0 by"), "{how}");
    }
}

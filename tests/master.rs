//! The master on systems other than the all-CS default: Model Exchange components, a plant
//! of another size, thread-count independence, and one clear error for each bad input.

mod common;
use codesign::evaluate::fmu::{default_spec, FmuLoop};
use codesign::evaluate::native::NativeLoop;
use codesign::evaluate::pool::{Factory, Pool};
use codesign::evaluate::Batch as _;
use codesign::evaluate::Evaluate;
use codesign::master::system::{Interface, Order, Solver, SystemSpec};
use codesign::master::Fmu;
use common::*;
use std::io::Write;
use std::sync::Arc;
use suspension_models::{Design, PlantSpec, RoadParams};

/// The acceleration loop on both axles, the bench's active design.
fn active() -> Design {
    codesign::bench::designs()[1]
}

fn with_interfaces(v: u8, f: impl Fn(&mut SystemSpec)) -> FmuLoop {
    let mut spec = default_spec(&fmu_dir(), v);
    f(&mut spec);
    FmuLoop::new(&spec).unwrap_or_else(|e| panic!("{e}"))
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn model_exchange_plant_with_co_simulation_controller() {
    let native = NativeLoop::default_system();
    for (v, solver) in [(2, Solver::Rk4), (3, Solver::Dopri5), (2, Solver::Rosenbrock)] {
        let mut sys = with_interfaces(v, |s| {
            let p = s.components.iter_mut().find(|c| c.name == "plant").unwrap();
            p.interface = Interface::Me;
            p.solver = solver;
        });
        for d in [Design::default(), active()] {
            let (a, b) = (sys.run(&d, false).unwrap().fv(), native.run(&d, false).fv());
            assert!(rel(a, b) < 1e-6, "FMI {v} ME plant ({solver:?}): FV {a} vs native {b}");
        }
    }
}

#[test]
fn model_exchange_controller_and_road_use_time_events_exactly() {
    let native = NativeLoop::default_system();
    for v in [2, 3] {
        let mut sys = with_interfaces(v, |s| {
            for c in s.components.iter_mut().filter(|c| c.name != "plant") {
                c.interface = Interface::Me;
            }
        });
        for d in [Design::default(), active()] {
            let (a, b) = (sys.run(&d, false).unwrap().fv(), native.run(&d, false).fv());
            assert!(rel(a, b) < 1e-9, "FMI {v} ME controller and road: FV {a} vs native {b}");
        }
    }
}

#[test]
fn a_plant_of_another_size_swaps_in_without_recompiling() {
    let tmp = tempfile::tempdir().unwrap();
    let plant_file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/plant_4state.json");
    let lib_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/release");
    let spec4 = PlantSpec::load(&plant_file).unwrap();
    codesign::export::package(tmp.path(), &spec4, &lib_dir).unwrap();
    assert_eq!(spec4.n(), 4);
    let native = NativeLoop::new(&spec4, &RoadParams::default(), 2).unwrap();
    for v in [2, 3] {
        let mut spec = default_spec(&fmu_dir(), v);
        spec.swap("plant", tmp.path().join(format!("fmi{v}/SuspensionPlant.fmu")), None, None, &[]).unwrap();
        let mut sys = FmuLoop::new(&spec).unwrap();
        for d in [Design::default(), active()] {
            let (a, b) = (sys.run(&d, false).unwrap().fv(), native.run(&d, false).fv());
            assert!(rel(a, b) < 1e-9, "FMI {v} 4-state plant: FV {a} vs native {b}");
            assert!(rel(a, 85_526.0) > 1e-3, "the 4-state plant should not reproduce the default");
        }
    }
}

#[test]
fn same_designs_same_results_whatever_the_thread_count() {
    let designs: Vec<Design> = (0..6).map(|i| Design { kp_zdd_f: 0.005 * i as f64, ..active() }).collect();
    let dir = fmu_dir();
    let mut got = vec![];
    for threads in [1, 2] {
        let d = dir.clone();
        let factory: Factory = Arc::new(move |_| Ok(Box::new(FmuLoop::default_system(&d, 2)?) as Box<dyn Evaluate>));
        let pool = Pool::new(threads, factory).unwrap();
        got.push(pool.map(&designs).into_iter().map(|r| r.unwrap().fv.to_bits()).collect::<Vec<_>>());
    }
    assert_eq!(got[0], got[1]);
    let native = NativeLoop::default_system();
    for (d, bits) in designs.iter().zip(&got[0]) {
        assert!(rel(f64::from_bits(*bits), native.run(d, false).fv()) < 1e-9);
    }
}

fn zip_with(entries: &[(&str, &[u8])]) -> tempfile::NamedTempFile {
    let f = tempfile::Builder::new().suffix(".fmu").tempfile().unwrap();
    let mut z = zip::ZipWriter::new(f.reopen().unwrap());
    for (name, data) in entries {
        z.start_file(*name, zip::write::SimpleFileOptions::default()).unwrap();
        z.write_all(data).unwrap();
    }
    z.finish().unwrap();
    f
}

fn open_err(path: &std::path::Path) -> String {
    match Fmu::open(path) {
        Ok(_) => panic!("{} opened", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_archives_give_one_clear_error() {
    let md = std::fs::read(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription/fmi2/SuspensionPlant.xml")).unwrap();
    let garbage = tempfile::Builder::new().suffix(".fmu").tempfile().unwrap();
    std::fs::write(garbage.path(), b"this is not a zip").unwrap();
    assert!(open_err(garbage.path()).contains("not a valid FMU (zip) archive"));
    let evil = zip_with(&[("modelDescription.xml", &md), ("../evil.txt", b"x")]);
    let e = open_err(evil.path());
    assert!(e.contains("'../evil.txt' would be extracted outside the FMU folder"), "{e}");
    let nobin = zip_with(&[("modelDescription.xml", &md)]);
    let e = open_err(nobin.path());
    assert!(e.contains("no binary for this platform: binaries/linux64/SuspensionPlant.so is missing"), "{e}");
    let broken = zip_with(&[(
        "modelDescription.xml",
        b"<fmiModelDescription fmiVersion=\"2.0\" modelName=\"x\" guid=\"{1}\"><CoSimulation modelIdentifier=\"x\"></fmiModelDescription",
    )]);
    let e = open_err(broken.path());
    assert!(e.contains("modelDescription.xml: XML error"), "{e}");
    let nomd = zip_with(&[("other.xml", b"<x/>")]);
    assert!(open_err(nomd.path()).contains("has no modelDescription.xml"));
    assert!(open_err(std::path::Path::new("/nonexistent/x.fmu")).contains("cannot open"));
}

fn system_err(edit: impl Fn(&mut SystemSpec)) -> String {
    let mut spec = default_spec(&fmu_dir(), 2);
    edit(&mut spec);
    match FmuLoop::new(&spec) {
        Ok(_) => panic!("the system loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_systems_give_one_clear_error() {
    let e = system_err(|s| s.connections[0].to = "controller.nonexistent".into());
    assert!(e.contains("no variable 'nonexistent'"), "{e}");
    let e = system_err(|s| s.connections[0].from = "road.k".into());
    assert!(e.contains("'road.k' is parameter, not an output"), "{e}");
    let e = system_err(|s| {
        s.connections.retain(|c| c.to != "controller.z");
        s.connections[0].to = "controller.z".into();
    });
    assert!(e.contains("road.d_fr -> controller.z: units that measure different things, Nm (kg.m2.s-2) and mm (m)"), "{e}");
    let e = system_err(|s| s.components[2].start.insert("nope".into(), toml::Value::Float(1.0)).map(|_| ()).unwrap_or(()));
    assert!(e.contains("no variable 'nope'"), "{e}");
    let e = system_err(|s| s.components[0].fmu = "missing.fmu".into());
    assert!(e.contains("missing.fmu: cannot open"), "{e}");
    let e = SystemSpec::parse(
        "step = 0.001\nstop = 30\n[[component]]\nname = \"a\"\nfmu = \"a.fmu\"\n[[component]]\nname = \"a\"\nfmu = \"b.fmu\"\n",
        "s.toml",
        std::path::Path::new("."),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("component name 'a' is used twice"), "{e}");
}

#[test]
fn an_fmu_error_fails_the_evaluation_with_its_message() {
    let mut spec = default_spec(&fmu_dir(), 3);
    spec.components[0].start.insert("k".into(), toml::Value::Float(12.0));
    let mut sys = FmuLoop::new(&spec).unwrap();
    let e = sys.run(&Design::default(), false).unwrap_err().to_string();
    assert!(e.contains("fmi3SetFloat64 returned Error") && e.contains("k = 12 is above its maximum 9"), "{e}");
}

#[test]
fn the_cli_names_bad_design_and_system_files() {
    let bin = env!("CARGO_BIN_EXE_codesign");
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        let o = std::process::Command::new(bin).args(args).env("CODESIGN_FMU_DIR", fmu_dir()).output().unwrap();
        assert!(!o.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(err.trim().lines().count(), 1, "one error line expected: {err}");
        err
    };
    let design = dir.path().join("d.toml");
    std::fs::write(&design, "i_act_f = 7\n").unwrap();
    let fmu_dir_s = fmu_dir().display().to_string();
    let e = run(&["simulate", "--fmu-dir", &fmu_dir_s, "--design", design.to_str().unwrap()]);
    assert!(e.contains("d.toml") && e.contains("i_act_f = 7"), "{e}");
    std::fs::write(&design, "kp_zdd_f = 0.01\nfoo = 1\n").unwrap();
    let e = run(&["simulate", "--fmu-dir", &fmu_dir_s, "--design", design.to_str().unwrap()]);
    assert!(e.contains("unknown field `foo`"), "{e}");
    let sysf = dir.path().join("s.toml");
    std::fs::write(&sysf, "step = -1\nstop = 30\n").unwrap();
    let e = run(&["simulate", "--system", sysf.to_str().unwrap()]);
    assert!(e.contains("s.toml") && e.contains("step = -1"), "{e}");
    let e = run(&["simulate", "--bogus"]);
    assert!(e.contains("unexpected argument '--bogus'"), "{e}");
}

#[test]
fn jacobi_order_differs_exactly_by_a_one_sample_late_disturbance() {
    // Jacobi (fmpy.ssp's order): the controller's u is read before its new d arrives, so the
    // plant sees the road one sample late and, the loop being time-invariant, the whole
    // response comes one sample later: the same FV, the series shifted by one
    let mut late = NativeLoop::default_system();
    late.d_lag = 1;
    let on_time = NativeLoop::default_system();
    for v in [2, 3] {
        let mut spec = default_spec(&fmu_dir(), v);
        spec.order = Order::Jacobi;
        let mut sys = FmuLoop::new(&spec).unwrap();
        for d in [Design::default(), active()] {
            let j = sys.run(&d, true).unwrap();
            let (l, g) = (late.run(&d, true), on_time.run(&d, true));
            assert!(rel(j.fv(), l.fv()) < 1e-9, "FMI {v} Jacobi: FV {} vs native with a late disturbance {}", j.fv(), l.fv());
            let peak = g.zddot.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let shifted = j.zddot[1..].iter().zip(&g.zddot).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            let unshifted = j.zddot.iter().zip(&g.zddot).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(shifted <= 1e-9 * peak, "FMI {v}: Jacobi series is not Gauss-Seidel's one sample later ({shifted})");
            assert!(unshifted > 1e-3 * peak, "FMI {v}: the orders should differ sample by sample");
        }
    }
}

#[test]
fn replaying_the_road_changes_no_bit() {
    // the road has no inputs: after one complete evaluation its outputs are replayed; every
    // sample of every signal must equal stepping it, whatever ran before
    let designs = [
        Design::default(),
        active(),
        Design { i_act_f: 3, i_act_r: 3, b_sen_z: true, b_cl_z: true, kp_z_f: 2.0, kp_z_r: 2.0, kd_z_f: 0.01, ..Default::default() },
    ];
    for v in [2, 3] {
        let mut stepped = with_interfaces(v, |s| s.replay = false);
        let mut replayed = with_interfaces(v, |_| {});
        assert!(replayed.system().replayed().is_empty(), "nothing to replay before a first evaluation");
        replayed.run(&designs[1], false).unwrap();
        assert_eq!(replayed.system().replayed(), vec!["road"], "FMI {v}");
        for d in designs.iter().chain(designs.iter().rev()) {
            let (a, b) = (stepped.run(d, true).unwrap(), replayed.run(d, true).unwrap());
            assert_eq!(a.fv().to_bits(), b.fv().to_bits(), "FMI {v}: FV {} stepped vs {} replayed", a.fv(), b.fv());
            for (x, y) in [(&a.zddot, &b.zddot), (&a.z, &b.z), (&a.d[0], &b.d[0]), (&a.d[3], &b.d[3]), (&a.u[2], &b.u[2])] {
                assert!(x.len() == y.len() && x.iter().zip(y.iter()).all(|(p, q)| p.to_bits() == q.to_bits()), "FMI {v}: a series differs");
            }
        }
        assert!(stepped.system().replayed().is_empty(), "replay = false");
        // another length: recorded again, not replayed from the 30-s table
        let full = replayed.run(&active(), false).unwrap().fv();
        replayed.system_mut().set_samples(12_000);
        assert!(replayed.system().replayed().is_empty());
        stepped.system_mut().set_samples(12_000);
        let (a, b) = (stepped.run(&active(), false).unwrap().fv(), replayed.run(&active(), false).unwrap().fv());
        assert_eq!(a.to_bits(), b.to_bits(), "FMI {v}: 12 s");
        assert_ne!(a, full);
        assert_eq!(replayed.system().replayed(), vec!["road"]);
    }
}

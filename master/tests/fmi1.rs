//! FMI 1.0 import on the Modelica Reference FMUs of v0.0.39 (`../shared/fixtures`, the
//! project's third-party fixtures): Dahlquist (`der(x) = -k x`) as Model Exchange against
//! its analytic solution and as Co-Simulation against itself, over several runs of one
//! system with another `k` each time (FMI 1.0 has no reset the master can use: every run
//! after the first gets a fresh instance), and the FMU's own reason in an error.

use fmi_master::observer::Recorder;
use fmi_master::run::{single_fmu_spec, RunOptions};
use fmi_master::system::Interface;
use fmi_master::System;
use std::path::PathBuf;

fn fixture(interface: &str, model: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/fixtures/reference-fmus/fmi1")
        .join(interface)
        .join(format!("{model}.fmu"));
    assert!(p.exists(), "{} is missing: the Reference FMUs are the project's fixtures (see the README)", p.display());
    p
}

/// x(t) of Dahlquist for each k in turn, all runs on one system.
fn runs(interface: Interface, ks: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let dir = if interface == Interface::Cs { "cs" } else { "me" };
    let mut o = RunOptions::new(fixture(dir, "Dahlquist"));
    (o.interface, o.stop, o.step, o.tolerance) = (Some(interface), Some(2.0), Some(0.1), Some(1e-10));
    let (spec, _) = single_fmu_spec(&o).unwrap();
    let mut sys = System::from_spec(&spec).unwrap_or_else(|e| panic!("{e}"));
    let (k, x) = (sys.parameter("k").unwrap(), sys.signal("x").unwrap());
    ks.iter()
        .map(|&kv| {
            let mut rec = Recorder::new(vec![("x".into(), x)]);
            sys.simulate(&[(k, kv)], None, &mut rec, true).unwrap_or_else(|e| panic!("k = {kv}: {e}"));
            rec.rows.iter().map(|r| (r[0], r[1])).collect()
        })
        .collect()
}

#[test]
fn model_exchange_follows_the_analytic_solution_run_after_run() {
    let ks = [1.0, 0.5, 2.0, 1.0];
    for (kv, rows) in ks.iter().zip(runs(Interface::Me, &ks)) {
        assert_eq!(rows.len(), 21, "k = {kv}");
        for (t, x) in rows {
            let want = (-kv * t).exp();
            assert!((x - want).abs() < 1e-7, "k = {kv}, t = {t}: x = {x}, e^(-kt) = {want}");
        }
    }
}

#[test]
fn co_simulation_runs_again_from_the_start() {
    // the slave's own fixed-step solver: not the analytic solution, but the same numbers for
    // the same k in every run, and a slower decay for a smaller k
    let r = runs(Interface::Cs, &[1.0, 0.5, 1.0]);
    assert_eq!(r[0], r[2], "a second run with the same k repeats the first");
    assert_eq!(r[0].len(), 21);
    let (fast, slow) = (r[0].last().unwrap().1, r[1].last().unwrap().1);
    assert!(fast < slow && fast > 0.0 && (fast - (-2.0f64).exp()).abs() < 0.05, "x(2) = {fast} (k = 1), {slow} (k = 0.5)");
}

#[test]
fn the_fmus_own_reason_is_in_the_error() {
    // FMI 1.0's logger gets the component, not an environment pointer: the message finds its
    // instance by name
    for dir in ["cs", "me"] {
        let mut o = RunOptions::new(fixture(dir, "Stair"));
        o.start = vec![("counter".into(), "11".into())];
        let e = fmi_master::run::run(&o, &mut Vec::new()).unwrap_err().to_string();
        assert!(e.contains("fmiSetInteger returned Error") && e.contains("The maximum value for variable \"counter\" is 10"), "{dir}: {e}");
    }
}

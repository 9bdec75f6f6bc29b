//! `fmi_master::linear` on the Modelica Reference FMUs (`../shared/fixtures`) against the
//! analytic Jacobians: VanDerPol at its start (x0, x1) = (2, 0), mu = 1, where
//! `der(x0) = x1`, `der(x1) = mu (1 - x0^2) x1 - x0` give A = [[0, 1], [-2 mu x0 x1 - 1,
//! mu (1 - x0^2)]] = [[0, 1], [-1, -3]] and its outputs x0, x1 give C = I; Feedthrough's
//! continuous output is its continuous input (D = 1, no states). FMI 2.0 and 3.0 VanDerPol
//! provide directional derivatives (of the state derivatives only); FMI 1.0 has none, and
//! Feedthrough declares none: those are central differences.

use fmi_master::linear::{linearise, Method};
use fmi_master::Fmu;
use std::path::PathBuf;

fn fixture(rel: &str) -> Fmu {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/fixtures/reference-fmus").join(rel);
    assert!(p.exists(), "{} is missing: the Reference FMUs are the project's fixtures (see the README)", p.display());
    Fmu::open(&p).unwrap()
}

fn close(got: &[Vec<f64>], want: &[&[f64]], tol: f64) -> bool {
    got.len() == want.len() && got.iter().zip(want).all(|(g, w)| g.len() == w.len() && g.iter().zip(*w).all(|(a, b)| (a - b).abs() <= tol))
}

#[test]
fn van_der_pol_at_its_start_on_every_standard() {
    for rel in ["fmi2/VanDerPol.fmu", "fmi3/VanDerPol.fmu", "fmi1/me/VanDerPol.fmu"] {
        let l = linearise(&fixture(rel), &[], &["x0", "x1"], 0.0).unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert!(close(&l.a, &[&[0.0, 1.0], &[-1.0, -3.0]], 1e-8), "{rel}: A = {:?}", l.a);
        assert!(close(&l.c, &[&[1.0, 0.0], &[0.0, 1.0]], 1e-8), "{rel}: C = {:?}", l.c);
        assert!(l.b.iter().all(Vec::is_empty) && l.d.iter().all(Vec::is_empty), "{rel}: no inputs");
        // the FMI 2.0 and 3.0 ones provide directional derivatives of the state derivatives
        // only (d(x0)/d(x0) comes out 0): checked against the differences, and not used
        assert_eq!(l.method, Method::CentralDifferences, "{rel}");
        let note = l.note.unwrap_or_default();
        assert_eq!(note.contains("d(x0)/d(x0) = 0 against 1"), !rel.starts_with("fmi1"), "{rel}: {note}");
        let names: Vec<&str> = l.states.iter().map(|(n, _)| n.as_str()).collect();
        // FMI 1.0 declares no state derivatives: the states are numbered
        assert_eq!(names, if rel.starts_with("fmi1") { ["x1", "x2"] } else { ["x0", "x1"] }, "{rel}");
    }
    for rel in ["fmi2/VanDerPol.fmu", "fmi3/VanDerPol.fmu"] {
        // A alone: where the FMU's directional derivatives hold, they are the model
        let l = linearise(&fixture(rel), &[], &[], 0.0).unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert_eq!((l.method, l.note), (Method::DirectionalDerivatives, None), "{rel}");
        assert!(close(&l.a, &[&[0.0, 1.0], &[-1.0, -3.0]], 1e-12), "{rel}: A = {:?}", l.a);
    }
}

#[test]
fn feedthrough_is_its_d_matrix() {
    for rel in ["fmi2/Feedthrough.fmu", "fmi1/me/Feedthrough.fmu"] {
        let l = linearise(&fixture(rel), &["Float64_continuous_input"], &["Float64_continuous_output"], 0.0)
            .unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert_eq!((l.a.len(), l.method), (0, Method::CentralDifferences), "{rel}");
        assert!(close(&l.d, &[&[1.0]], 1e-9), "{rel}: D = {:?}", l.d);
    }
}

#[test]
fn what_cannot_be_linearised_says_why() {
    let e = linearise(&fixture("fmi1/cs/VanDerPol.fmu"), &[], &["x0"], 0.0).unwrap_err().to_string();
    assert!(e.contains("no Model Exchange interface") && e.contains("VanDerPol.fmu"), "{e}");
    let e = linearise(&fixture("fmi2/Feedthrough.fmu"), &["Int32_input"], &["Float64_continuous_output"], 0.0).unwrap_err().to_string();
    assert!(e.contains("'Int32_input' is not a scalar Float64 input"), "{e}");
    let e = linearise(&fixture("fmi2/VanDerPol.fmu"), &[], &["x9"], 0.0).unwrap_err().to_string();
    assert!(e.contains("no variable 'x9'"), "{e}");
}

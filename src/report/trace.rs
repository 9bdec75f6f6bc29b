//! Files the commands write: a closed-loop run (CSV + the paper's Figure 12 layout as SVG) and
//! a road profile (CSV + SVG).

use super::plot::{svg as render, Axes, Figure, Layer, Mark};
use super::{csv, write, ReportError};
use crate::analysis::baseline::Verdict;
use crate::evaluate::Trace;
use std::path::{Path, PathBuf};
use suspension_models::RoadParams;

/// Writes `dir/simulation.csv` and `dir/simulation.svg`; returns the paths.
/// A JSON number, or null for infinity and NaN (JSON has neither).
fn json_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else {
        "null".into()
    }
}

pub fn write_trace(dir: &Path, tr: &Trace, title: &str, linear: Option<(f64, Verdict)>) -> Result<Vec<PathBuf>, ReportError> {
    let n = tr.zddot.len();
    let t: Vec<f64> = (0..n).map(|k| k as f64 * tr.ts).collect();
    let cols: Vec<(&str, &[f64])> = vec![
        ("time", &t),
        ("z", &tr.z),
        ("zddot", &tr.zddot),
        ("u_fr", &tr.u[0]),
        ("u_fl", &tr.u[1]),
        ("u_rr", &tr.u[2]),
        ("u_rl", &tr.u[3]),
        ("f_front_sat", &tr.f_sat[0]),
        ("f_rear_sat", &tr.f_sat[1]),
        ("d_fr", &tr.d[0]),
        ("d_fl", &tr.d[1]),
        ("d_rr", &tr.d[2]),
        ("d_rl", &tr.d[3]),
    ];
    // the metrics at full precision, for tools that compare them (the CLI prints 3 decimals)
    let m = &tr.metrics;
    // the linear verdict beside the simulated one: a run can settle into a limit cycle that
    // saturation holds while its linear closed loop is unstable
    let lin = match linear {
        Some((rho, v)) => format!(",\n  \"spectral_radius\": {},\n  \"linear_verdict\": \"{v:?}\"", json_number(rho)),
        None => {
            ",\n  \"spectral_radius\": null,\n  \"linear_verdict\": \"unknown (the plant is not an LTI model the tool knows)\"".to_string()
        }
    };
    let metrics = format!(
        "{{\n  \"fv_um_s2\": {},\n  \"peak_zddot_mm_s2\": {},\n  \"rms_effort_nm\": {},\n  \"unstable\": {}{lin}\n}}\n",
        json_number(m.fv),
        json_number(m.peak_zddot),
        json_number(m.rms_effort),
        m.unstable
    );
    let metrics_path = dir.join("metrics.json");
    write(&metrics_path, &metrics)?;
    let csv_path = dir.join("simulation.csv");
    write(&csv_path, &csv(&cols))?;
    let panel = |ylabel: &str, label: &str, color: usize, y: &[f64]| Axes {
        ylabel: ylabel.into(),
        layers: vec![Layer::series(label, color, &t, y, Mark::Line)],
    };
    let svg = render(&Figure::new(
        title,
        "time [s]",
        vec![
            panel("front actuator effort [Nm]", "f_front_sat", 0, &tr.f_sat[0]),
            panel("rear actuator effort [Nm]", "f_rear_sat", 1, &tr.f_sat[1]),
            panel("platform acceleration [mm/s^2]", "zddot", 2, &tr.zddot),
        ],
    ));
    let svg_path = dir.join("simulation.svg");
    write(&svg_path, &svg)?;
    Ok(vec![csv_path, svg_path, metrics_path])
}

/// Writes `dir/road.csv` and `dir/road.svg` for the road of `p`.
pub fn write_road(dir: &Path, p: &RoadParams) -> Result<Vec<PathBuf>, ReportError> {
    let n = p.window_samples();
    let zr = p.corner_heights(suspension_models::ROAD_SEED0_CSV, n)?;
    let d = p.disturbance(suspension_models::ROAD_SEED0_CSV, n)?;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * p.ts).collect();
    let mm: Vec<Vec<f64>> = zr.iter().map(|v| v.iter().map(|x| x * 1e3).collect()).collect();
    let mut cols: Vec<(&str, &[f64])> = vec![("time", &t)];
    let names_z = ["zr_fr", "zr_fl", "zr_rr", "zr_rl"];
    let names_d = ["d_fr", "d_fl", "d_rr", "d_rl"];
    for i in 0..4 {
        cols.push((names_z[i], &zr[i]));
    }
    for i in 0..4 {
        cols.push((names_d[i], &d[i]));
    }
    let csv_path = dir.join("road.csv");
    write(&csv_path, &csv(&cols))?;
    let title = format!("ISO 8608 road: k = {}, v = {} m/s, L = {} m, seed = {}", p.k, p.v, p.length, p.seed);
    let line = |label: &str, color: usize, y: &[f64]| Layer::series(label, color, &t, y, Mark::Line);
    let svg = render(&Figure::new(
        &title,
        "time [s]",
        vec![
            Axes {
                ylabel: "road height [mm]".into(),
                layers: vec![line("right track (fr)", 0, &mm[0]), line("left track (fl)", 1, &mm[1])],
            },
            Axes {
                ylabel: "disturbance [Nm]".into(),
                layers: vec![line("d_fr", 0, &d[0]), line("d_fl", 1, &d[1]), line("d_rr", 2, &d[2])],
            },
        ],
    ));
    let svg_path = dir.join("road.svg");
    write(&svg_path, &svg)?;
    Ok(vec![csv_path, svg_path])
}

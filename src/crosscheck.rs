//! `codesign crosscheck export DIR`: FMI Cross-Check files for each of our FMUs, per FMI
//! version: `<Model>.fmu`, `<Model>_ref.csv` (the master's result: quoted names, time first,
//! under 1 MB), `<Model>_in.csv` (inputs, one row per communication step) and
//! `<Model>_ref.opt` (StartTime, StopTime, StepSize, RelTol).

use fmi_master::run::{csv, run, write, write_bytes, RunError, RunOptions, WriteError};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Why the cross-check files could not be written; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum CrosscheckError {
    #[error("cannot copy {from} to {to}: {source}")]
    Copy { from: PathBuf, to: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error("{path}: {size} bytes, over the cross-check limit of 1 MB")]
    TooLarge { path: PathBuf, size: u64 },
}

const STEP: f64 = 1e-3;

/// (model, stop time, keep every n-th row of the reference, inputs as (name, signal)).
type Case = (&'static str, f64, usize, Vec<(&'static str, fn(f64) -> f64)>);

fn cases() -> Vec<Case> {
    vec![
        (
            "SuspensionPlant",
            2.0,
            2,
            vec![
                ("u_fr", |t| if t >= 0.1 { 1.0 } else { 0.0 }),
                ("u_fl", |t| 0.5 * (2.0 * PI * 3.0 * t).sin()),
                ("u_rr", |t| if t >= 0.5 { -0.5 } else { 0.0 }),
                ("u_rl", |t| 0.25 * (2.0 * PI * 7.0 * t).sin()),
            ],
        ),
        (
            "SuspensionController",
            1.0,
            1,
            vec![
                ("z", |t| 2.0 * (2.0 * PI * 2.0 * t).sin()),
                ("zddot", |t| 300.0 * (2.0 * PI * 5.0 * t).sin()),
                ("d_fr", |t| 0.2 * (2.0 * PI * 1.0 * t).sin()),
                ("d_fl", |t| 0.1 * (2.0 * PI * 4.0 * t).cos()),
                ("d_rr", |t| if t >= 0.3 { 0.3 } else { 0.0 }),
                ("d_rl", |t| -0.1 * t),
            ],
        ),
        ("RoadDisturbance", 8.0, 10, vec![]),
    ]
}

pub fn export(fmu_dir: &Path, out: &Path) -> Result<Vec<PathBuf>, CrosscheckError> {
    let mut written = vec![];
    for v in [2, 3] {
        for (model, stop, every, inputs) in cases() {
            let dir = out.join(format!("fmi{v}")).join(model);
            let fmu = dir.join(format!("{model}.fmu"));
            let src = fmu_dir.join(format!("fmi{v}")).join(format!("{model}.fmu"));
            let copy_err = |source| CrosscheckError::Copy { from: src.clone(), to: fmu.clone(), source };
            let bytes = std::fs::read(&src).map_err(copy_err)?;
            write_bytes(&fmu, &bytes)?;
            let n = (stop / STEP).round() as usize;
            let input = if inputs.is_empty() {
                None
            } else {
                let t: Vec<f64> = (0..=n).map(|k| k as f64 * STEP).collect();
                let cols: Vec<Vec<f64>> = inputs.iter().map(|(_, f)| t.iter().map(|&x| f(x)).collect()).collect();
                let mut named: Vec<(&str, &[f64])> = vec![("time", &t)];
                named.extend(inputs.iter().zip(&cols).map(|((n, _), c)| (*n, c.as_slice())));
                let p = dir.join(format!("{model}_in.csv"));
                write(&p, &csv(&named))?;
                written.push(p.clone());
                Some(p)
            };
            let mut out = vec![];
            run(&RunOptions { stop: Some(stop), step: Some(STEP), input, ..RunOptions::new(&fmu) }, &mut out)?;
            let csv = String::from_utf8_lossy(&out);
            // keep every n-th row (and the last): the cross-check rules cap a result at 1 MB
            let lines: Vec<&str> = csv.lines().collect();
            let mut kept: Vec<&str> = vec![lines[0]];
            kept.extend(lines[1..].iter().enumerate().filter(|(i, _)| i % every == 0 || *i == lines.len() - 2).map(|(_, l)| *l));
            let refp = dir.join(format!("{model}_ref.csv"));
            write(&refp, &(kept.join("\n") + "\n"))?;
            let size = std::fs::metadata(&refp).map(|m| m.len()).unwrap_or(0);
            if size > 1 << 20 {
                return Err(CrosscheckError::TooLarge { path: refp, size });
            }
            let opt = dir.join(format!("{model}_ref.opt"));
            write(&opt, &format!("StartTime, 0.0\nStopTime, {stop:?}\nStepSize, {STEP:?}\nRelTol, 1e-4\n"))?;
            written.extend([fmu, refp, opt]);
        }
    }
    Ok(written)
}

//! The sweep: same seed, same table; FV never increases with the cap; a run killed mid-way
//! and resumed ends with exactly the table of an uninterrupted run. Reduced GA settings.

use std::process::Command;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_codesign");
const SMALL: [&str; 10] = ["--population", "24", "--elite", "2", "--stall", "3", "--max-generations", "8", "--threads", "1"];

fn sweep(out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    Command::new(BIN).arg("pareto").args(SMALL).args(["--quiet", "--out", out.to_str().unwrap()]).args(extra).output().unwrap()
}

/// A child process killed when the guard goes, so that a failing test leaves no sweep running.
struct Killed(std::process::Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn table(out: &std::path::Path) -> String {
    std::fs::read_to_string(out.join("pareto.csv")).unwrap()
}

#[test]
fn same_seed_same_table_and_fv_never_increases() {
    let (a, b, c) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    for d in [&a, &b] {
        let o = sweep(d.path(), &["--seed", "7"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_eq!(table(a.path()), table(b.path()));
    assert!(sweep(c.path(), &["--seed", "8"]).status.success());
    assert_ne!(table(a.path()), table(c.path()), "another seed should explore differently");
    let rows: Vec<Vec<f64>> = table(a.path()).lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 15);
    for w in rows.windows(2) {
        assert!(w[1][3] <= w[0][3], "FV rose from cap {} to cap {}: {} -> {}", w[0][1], w[1][1], w[0][3], w[1][3]);
        assert!(w[1][2] <= w[1][1] + 1e-9, "cost {} above its cap {}", w[1][2], w[1][1]);
    }
    assert_eq!(rows[0][3].round(), 85_526.0, "at a 0 % cap only the passive rig is allowed");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(a.path().join("pareto.json")).unwrap()).unwrap();
    assert_eq!(json.as_array().unwrap().len(), 15);
    assert!(a.path().join("pareto.svg").exists() && a.path().join("points/point_01/simulation.svg").exists());
}

#[test]
fn a_killed_sweep_resumes_to_the_same_table() {
    let (full, cut) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    assert!(sweep(full.path(), &["--seed", "3"]).status.success());
    let mut child = Killed(
        Command::new(BIN)
            .arg("pareto")
            .args(SMALL)
            .args(["--quiet", "--seed", "3", "--out", cut.path().to_str().unwrap()])
            .spawn()
            .unwrap(),
    );
    let cp = cut.path().join("checkpoint.json");
    let t0 = Instant::now();
    // kill once a few caps are done, in the middle of a later cap; the uninterrupted run
    // above took the same work, so a minute is ample
    loop {
        if let Ok(text) = std::fs::read_to_string(&cp) {
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) {
                if v["done"].as_array().map_or(0, |d| d.len()) >= 4 && !v["current"].is_null() {
                    break;
                }
            }
        }
        assert!(child.0.try_wait().unwrap().is_none(), "the sweep ended before it reached cap 5");
        assert!(t0.elapsed() < Duration::from_secs(60), "the sweep never reached cap 5 within a minute");
        std::thread::sleep(Duration::from_millis(5));
    }
    drop(child);
    assert!(!cut.path().join("pareto.csv").exists(), "the sweep finished before it could be killed");
    let o = sweep(cut.path(), &["--seed", "3", "--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(table(full.path()), table(cut.path()));
    // resuming with other settings is refused, naming the file
    let o = sweep(cut.path(), &["--seed", "4", "--resume"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("checkpoint.json was written with other settings"));
}

#[test]
fn exact_and_nsga2_fronts_and_the_comparison_table() {
    let out = tempfile::tempdir().unwrap();
    let o = Command::new(BIN)
        .arg("pareto")
        .args([
            "--population",
            "10",
            "--elite",
            "1",
            "--stall",
            "2",
            "--max-generations",
            "3",
            "--threads",
            "2",
            "--quiet",
            "--exact",
            "--nsga2",
            "--nsga2-generations",
            "4",
            "--out",
        ])
        .arg(out.path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let exact = std::fs::read_to_string(out.path().join("exact.csv")).unwrap();
    assert_eq!(exact.lines().count(), 1 + 46);
    assert!(out.path().join("nsga2.csv").exists());
    assert!(text.contains("largest gap of the GA to the exact front"), "{text}");
    for m in ["GA sweep", "exact", "NSGA-II"] {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(m) && l.contains("points)"))
            .unwrap_or_else(|| panic!("no hypervolume line for {m}: {text}"));
        let hv: f64 = line.split_whitespace().nth(if m == "GA sweep" { 2 } else { 1 }).unwrap().parse().unwrap();
        assert!(hv > 0.0, "{line}");
    }
    // the exact front's passive point is the paper's passive FV
    let passive = exact.lines().nth(1).unwrap();
    assert!(passive.contains(",0.0,") && passive.split(',').nth(3).unwrap().starts_with("85526"), "{passive}");
}

/// The small-population sweep in which the GA's 0 % winner was infeasible only through unused
/// sensors: every cap reports its design's own FV (the passive 85,526 at 0 %), never the
/// penalty, for seeds 1..5.
#[test]
fn small_populations_report_real_fvs_not_penalties() {
    for seed in 1..=5 {
        let d = tempfile::tempdir().unwrap();
        let o = Command::new(BIN)
            .args(["pareto", "--caps", "3", "--population", "30", "--stall", "3", "--threads", "1", "--quiet", "--seed", &seed.to_string()])
            .args(["--out", d.path().to_str().unwrap()])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let rows: Vec<Vec<f64>> = table(d.path()).lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
        assert_eq!(rows[0][3].round(), 85_526.0, "seed {seed}: 0 % cap FV {}", rows[0][3]);
        assert!(rows.iter().all(|r| r[3] < 1e6), "seed {seed}: a penalty value in the table: {rows:?}");
    }
}

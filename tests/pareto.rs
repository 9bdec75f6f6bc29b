//! The sweep, by both methods: same seed, same table (and the same with 1 and 2 threads); FV
//! never increases with the cap; a run killed mid-way (the GA) or cut after some
//! architectures (the default method) and resumed ends with exactly the table of an
//! uninterrupted run. Reduced GA settings.

use std::process::Command;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_codesign");
const SMALL: [&str; 12] =
    ["--method", "ga", "--population", "24", "--elite", "2", "--stall", "3", "--max-generations", "8", "--threads", "1"];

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
    assert_eq!(json["points"].as_array().unwrap().len(), 15);
    // the file says what it was made from: the same record run.json carries
    let run: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(a.path().join("run.json")).unwrap()).unwrap();
    assert_eq!(json["run"]["inputs"], run["inputs"]);
    assert_eq!(json["run"]["inputs"]["plant"]["kind"], "surrogate", "{}", json["run"]);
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
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("checkpoint.json was written with another seed (3 then, 4 now)"), "{err}");
}

fn arch(out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    Command::new(BIN).args(["pareto", "--quiet", "--no-verify", "--out", out.to_str().unwrap()]).args(extra).output().unwrap()
}

fn rows(out: &std::path::Path) -> Vec<Vec<f64>> {
    table(out).lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect()
}

/// The default method: the same table bit for bit from 1 and 2 threads, FV never rising with
/// the cap, every cap's point within its cap, and the 46 architectures' optima listed.
#[test]
fn per_architecture_sweep_same_table_on_1_and_2_threads() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    for (d, t) in [(&a, "1"), (&b, "2")] {
        let o = arch(d.path(), &["--threads", t]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for f in ["pareto.csv", "pareto.json", "architectures.csv"] {
        assert_eq!(std::fs::read(a.path().join(f)).unwrap(), std::fs::read(b.path().join(f)).unwrap(), "{f} differs");
    }
    let r = rows(a.path());
    assert_eq!(r.len(), 15);
    for w in r.windows(2) {
        assert!(w[1][3] <= w[0][3], "FV rose from cap {} to cap {}", w[0][1], w[1][1]);
        assert!(w[1][2] <= w[1][1] + 1e-9, "cost {} above its cap {}", w[1][2], w[1][1]);
    }
    assert_eq!(r[0][3].round(), 85_526.0);
    let archs = std::fs::read_to_string(a.path().join("architectures.csv")).unwrap();
    assert_eq!(archs.lines().count(), 1 + 46, "{archs}");
    let run: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(a.path().join("run.json")).unwrap()).unwrap();
    let n = run["designs evaluated"].as_u64().unwrap();
    assert!((500..=3000).contains(&n), "{n} designs evaluated");
    // every front point's linear closed loop is stable (the integral modes at z = 1 aside)
    let mut points = 0;
    for e in std::fs::read_dir(a.path().join("points")).unwrap() {
        let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(e.unwrap().path().join("metrics.json")).unwrap()).unwrap();
        let (rho, v) = (m["spectral_radius"].as_f64().unwrap(), m["linear_verdict"].as_str().unwrap().to_string());
        assert!(rho < 1.0 && v != "Unstable", "a front point with spectral radius {rho} ({v})");
        points += 1;
    }
    assert!(points >= 5, "{points} front points");
}

/// The verdicts of a sweep's front points: (point, spectral radius, verdict).
fn verdicts(out: &std::path::Path) -> Vec<(String, f64, String)> {
    let mut v: Vec<(String, f64, String)> = std::fs::read_dir(out.join("points"))
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p.join("metrics.json")).unwrap()).unwrap();
            (
                p.file_name().unwrap().to_string_lossy().into(),
                m["spectral_radius"].as_f64().unwrap(),
                m["linear_verdict"].as_str().unwrap().into(),
            )
        })
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

/// With kp_zdd allowed up to 0.2 (examples/catalogue_wide_kp.toml) the search space holds
/// designs that saturation keeps in a limit cycle with a good FV while their linear closed
/// loop is unstable. With `--allow-unstable` some reach the front (so the check below can
/// fail); by default none does, and run.json says how they were treated.
#[test]
fn linearly_unstable_designs_never_reach_the_front_unless_allowed() {
    let wide = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/catalogue_wide_kp.toml");
    let (screened, allowed) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    for (d, extra) in [(&screened, None), (&allowed, Some("--allow-unstable"))] {
        let o = arch(d.path(), &["--catalogue", wide].into_iter().chain(extra).collect::<Vec<_>>());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let bad = |out: &std::path::Path| verdicts(out).into_iter().filter(|(_, rho, v)| *rho >= 1.0 || v == "Unstable").collect::<Vec<_>>();
    assert!(!bad(allowed.path()).is_empty(), "no unstable front point even when allowed: {:?}", verdicts(allowed.path()));
    assert!(bad(screened.path()).is_empty(), "unstable front points: {:?}", bad(screened.path()));
    let run: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(screened.path().join("run.json")).unwrap()).unwrap();
    assert!(run["linearly unstable designs"].as_str().unwrap().starts_with("infeasible"), "{run}");
    assert!(run["designs found linearly unstable"].as_u64().unwrap() > 0, "{run}");
    // a front without those designs can only be worse or equal at each cap
    for (s, a) in rows(screened.path()).iter().zip(rows(allowed.path())) {
        assert!(s[3] >= a[3] * (1.0 - 1e-12), "cap {}: screened {} below allowed {}", s[1], s[3], a[3]);
    }
}

/// A checkpoint cut after 20 of the 46 architectures (as a kill between two of them leaves
/// it) resumes to the uninterrupted table; a resume with another budget is refused, naming it.
#[test]
fn per_architecture_sweep_resumes_from_a_cut_checkpoint() {
    let (full, cut) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    assert!(arch(full.path(), &["--threads", "1"]).status.success());
    let cp: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(full.path().join("checkpoint.json")).unwrap()).unwrap();
    let mut cut_cp = cp.clone();
    let solved = cp["solved"].as_array().unwrap();
    assert_eq!(solved.len(), 46);
    cut_cp["solved"] = serde_json::Value::Array(solved[..20].to_vec());
    cut_cp["done"] = serde_json::Value::Array(vec![]);
    std::fs::write(cut.path().join("checkpoint.json"), serde_json::to_string(&cut_cp).unwrap()).unwrap();
    let o = arch(cut.path(), &["--threads", "2", "--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(table(full.path()), table(cut.path()));
    let o = arch(cut.path(), &["--resume", "--budget", "61"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("written with another arch.budget (60 then, 61 now)"), "{err}");
}

/// The resume identity holds what the run is made from: a plant file of the same order whose
/// contents changed, or another start value, is refused, naming it; the record is in run.json
/// with the file's sha256.
#[test]
fn a_resume_on_a_changed_plant_file_or_start_value_is_refused() {
    let out = tempfile::tempdir().unwrap();
    let plant = out.path().join("plant.json");
    let original = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/plant_4state.json")).unwrap();
    std::fs::write(&plant, &original).unwrap();
    let p = plant.to_str().unwrap();
    assert!(arch(out.path(), &["--plant-file", p, "--caps", "3"]).status.success());
    let run: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.path().join("run.json")).unwrap()).unwrap();
    let rec = &run["inputs"]["plant"];
    assert_eq!(rec["kind"], "plant_file", "{run}");
    assert_eq!(rec["sha256"].as_str().unwrap().len(), 64, "{rec}");
    // the same numbers in another layout: another file for the record, refused by --resume
    let changed: serde_json::Value = serde_json::from_str(&original).unwrap();
    std::fs::write(&plant, serde_json::to_string(&changed).unwrap()).unwrap();
    let o = arch(out.path(), &["--plant-file", p, "--caps", "3", "--resume"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("another inputs.plant.sha256"), "{err}");
    std::fs::write(&plant, &original).unwrap();
    assert!(arch(out.path(), &["--plant-file", p, "--caps", "3", "--resume"]).status.success());
    let fmu = tempfile::tempdir().unwrap();
    assert!(arch(fmu.path(), &["--fmu", "--caps", "3", "--start", "A[1,1]=0"]).status.success());
    let o = arch(fmu.path(), &["--fmu", "--caps", "3", "--start", "A[1,1]=1e-9", "--resume"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("another inputs.starts"), "{err}");
}

/// A GA setting with the per-architecture method (or the reverse) is refused, naming both.
#[test]
fn a_setting_of_the_other_method_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let o = arch(d.path(), &["--population", "50"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("population is a setting of method ga") && err.contains("--method ga"), "{err}");
    let o = arch(d.path(), &["--method", "ga", "--budget", "50"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("budget is a setting of method arch"), "{err}");
}

/// `--exact` and `--nsga2` beside the default sweep: 46 architectures, the sweep within 0.5 %
/// of the exact front at every cap, a hypervolume line per front.
#[test]
fn exact_and_nsga2_fronts_and_the_comparison_table() {
    let out = tempfile::tempdir().unwrap();
    let o = arch(out.path(), &["--threads", "2", "--exact", "--nsga2", "--nsga2-generations", "4"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let exact = std::fs::read_to_string(out.path().join("exact.csv")).unwrap();
    assert_eq!(exact.lines().count(), 1 + 46);
    assert!(out.path().join("nsga2.csv").exists());
    let gap: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix("largest gap of the sweep to the exact front: "))
        .and_then(|l| l.trim_end_matches(" %").parse().ok())
        .unwrap_or_else(|| panic!("no gap line: {text}"));
    assert!((0.0..=0.5).contains(&gap), "the sweep is {gap} % off the exact front");
    for m in ["sweep", "exact", "NSGA-II"] {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(m) && l.contains("points)"))
            .unwrap_or_else(|| panic!("no hypervolume line for {m}: {text}"));
        let hv: f64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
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
            .args(["pareto", "--method", "ga", "--caps", "3", "--population", "30", "--stall", "3", "--threads", "1", "--quiet"])
            .args(["--seed", &seed.to_string()])
            .args(["--out", d.path().to_str().unwrap()])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let rows: Vec<Vec<f64>> = table(d.path()).lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
        assert_eq!(rows[0][3].round(), 85_526.0, "seed {seed}: 0 % cap FV {}", rows[0][3]);
        assert!(rows.iter().all(|r| r[3] < 1e6), "seed {seed}: a penalty value in the table: {rows:?}");
    }
}

/// compare and validate write beside the front by default with a source.json naming it; the
/// report shows what was made from its own front and leaves out, saying why, a comparison
/// made from another front.
#[test]
fn the_report_leaves_out_results_of_another_front() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    assert!(arch(a.path(), &["--caps", "3"]).status.success());
    assert!(arch(b.path(), &["--caps", "3", "--seed", "2", "--budget", "20"]).status.success());
    let front = |d: &tempfile::TempDir| d.path().join("pareto.json").to_str().unwrap().to_string();
    let cli = |args: &[&str]| Command::new(BIN).args(args).output().unwrap();
    let page = |d: &tempfile::TempDir| {
        let o = cli(&["report", "--sweep", d.path().to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(d.path().join("report/index.html")).unwrap()
    };
    assert!(cli(&["compare", "--front", &front(&a)]).status.success());
    let plant = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/plant_4state.json");
    assert!(cli(&["validate", "--front", &front(&a), "--plant-file", plant]).status.success());
    for f in ["compare/compare.csv", "compare/source.json", "validate/validate.csv", "validate/source.json"] {
        assert!(a.path().join(f).exists(), "{f} not beside the front");
    }
    let source: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(a.path().join("validate/source.json")).unwrap()).unwrap();
    assert_eq!(source["plant"]["kind"], "plant_file", "{source}");
    let own = page(&a);
    assert!(
        !own.contains("Not shown") && own.contains("P PM 30 [1,1]") && own.contains("plant file plant_4state.json"),
        "own results missing"
    );
    // B's front compared into A's folder: A's report must not show it
    assert!(cli(&["compare", "--front", &front(&b), "--out", a.path().join("compare").to_str().unwrap()]).status.success());
    let mixed = page(&a);
    assert!(mixed.contains("Not shown") && mixed.contains("for another front"), "a comparison of another front was shown");
}

/// `simulate --front F --point N` runs that point's design: its FV is the sweep's (natively
/// and through the FMUs); a point the file lacks is refused listing the ones it has, and a
/// front given as --design is refused saying how to name it.
#[test]
fn simulate_runs_a_point_of_a_front() {
    let a = tempfile::tempdir().unwrap();
    assert!(arch(a.path(), &["--caps", "3"]).status.success());
    let front = a.path().join("pareto.json");
    let f = front.to_str().unwrap();
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&front).unwrap()).unwrap();
    let sim = |extra: &[&str]| Command::new(BIN).args(["simulate", "--front", f]).args(extra).output().unwrap();
    let fv_of = |o: &std::process::Output| -> f64 {
        let out = String::from_utf8_lossy(&o.stdout);
        out.lines().last().unwrap().split(' ').nth(2).unwrap().parse().unwrap()
    };
    for p in json["points"].as_array().unwrap().iter().filter(|p| p["nondominated"].as_bool().unwrap()) {
        let (n, fv) = (p["point"].to_string(), p["fv"].as_f64().unwrap());
        for path in [&["--native"][..], &[]] {
            let out = tempfile::tempdir().unwrap();
            let o = sim(&[&["--point", &n, "--out", out.path().to_str().unwrap()], path].concat());
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            assert!((fv_of(&o) - fv).abs() <= 1e-6 * fv, "point {n} {path:?}: {} against {fv}", fv_of(&o));
        }
    }
    let o = sim(&["--point", "99"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("no point 99; its points: 1*"), "{err}");
    let o = Command::new(BIN).args(["simulate", "--design", f]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains(&format!("--front {f} --point N")), "{err}");
}

/// Markup planted in what the report reads (a compare.csv cell, an SVG in the bode folder or a
/// point's folder, a validate.csv cell) never reaches the page as markup: cells are escaped,
/// figures are images (data URIs), in which a browser runs no script.
#[test]
fn markup_planted_in_a_sweeps_files_never_reaches_the_report() {
    let d = tempfile::tempdir().unwrap();
    assert!(arch(d.path(), &["--caps", "3"]).status.success());
    let cli = |args: &[&str]| Command::new(BIN).args(args).output().unwrap();
    let front = d.path().join("pareto.json");
    assert!(cli(&["compare", "--front", front.to_str().unwrap()]).status.success());
    let csv = d.path().join("compare/compare.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let row = lines.iter().position(|l| l.starts_with("P,")).expect("a P baseline");
    // method,"label",cost,fv,...: the label is quoted and holds a comma
    let (head, rest) = lines[row].split_once("\",").unwrap();
    let mut cells: Vec<String> = rest.split(',').map(String::from).collect();
    cells[1] = "<script>alert('csv')</script>".into();
    lines[row] = format!("{head}\",{}", cells.join(","));
    std::fs::write(&csv, lines.join("\n")).unwrap();
    let evil = r#"<svg xmlns="http://www.w3.org/2000/svg" onload="alert('svg')"><script>alert('svg')</script></svg>"#;
    std::fs::create_dir_all(d.path().join("bode")).unwrap();
    std::fs::write(d.path().join("bode/bode.svg"), evil).unwrap();
    std::fs::write(d.path().join("points/point_01/simulation.svg"), evil).unwrap();
    let o = cli(&["report", "--sweep", d.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = std::fs::read_to_string(d.path().join("report/index.html")).unwrap();
    assert!(!page.contains("<script") && !page.contains("onload="), "markup reached the page");
    assert!(
        page.contains("&lt;script&gt;alert(&#39;csv&#39;)") || page.contains("&lt;script&gt;alert('csv')"),
        "the cell is shown, escaped"
    );
    assert!(page.contains("<img alt=\"bode.svg\" src=\"data:image/svg+xml;base64,"), "figures are images");
}

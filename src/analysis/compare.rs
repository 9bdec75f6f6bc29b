//! `codesign compare`: the co-design front against every classical baseline: each baseline's
//! gap to the front and the one-line summary (the files are `report::compare`'s).

use super::baseline::{Baseline, Verdict};
use crate::optimise::{best_within, Point};

/// A baseline's distance to the front: the best front FV at no more cost, and the gap [%].
pub fn gap(front: &[Point], b: &Baseline) -> Option<(f64, f64)> {
    best_within(front, b.cost_percent + 1e-9).map(|f| (f, (b.fv - f) / f * 100.0))
}

pub fn verdict(b: &Baseline) -> &'static str {
    match (b.stable(), b.linear) {
        (false, _) => "unstable",
        (true, Verdict::Marginal) => "stable (integrator at z = 1)",
        (true, _) => "stable",
    }
}

/// One line: how many baselines are stable, and which of them reach below the front.
pub fn summary(front: &[Point], baselines: &[Baseline]) -> String {
    let stable: Vec<&Baseline> = baselines.iter().filter(|b| b.stable()).collect();
    let below: Vec<&&Baseline> = stable.iter().filter(|b| gap(front, b).is_some_and(|g| g.1 < 0.0)).collect();
    let outside = below.iter().filter(|b| !b.in_design_space).count();
    let names: Vec<String> = below.iter().map(|b| b.label()).collect();
    format!(
        "{} baselines, {} stable; {} of the stable ones below the front{}{}",
        baselines.len(),
        stable.len(),
        below.len(),
        if below.is_empty() { String::new() } else { format!(" ({})", names.join(", ")) },
        if below.is_empty() { String::new() } else { format!(", {outside} of them with gains outside the co-design search space") }
    )
}

/// Reads the nondominated points of a pareto.json, sorted by cost.
pub fn read_front(path: &std::path::Path) -> Result<Vec<Point>, super::AnalysisError> {
    let bad = |why: String| super::AnalysisError::Front { path: path.into(), why };
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let (points, _) = crate::report::front::parse_front(&text).map_err(|e| bad(format!("not a pareto.json ({e})")))?;
    checked(&points).map_err(bad)?;
    let mut front: Vec<Point> = points.into_iter().filter(|p| p.nondominated).collect();
    if front.is_empty() {
        return Err(bad("no nondominated points".into()));
    }
    front.sort_by(|x, y| x.cost_percent.total_cmp(&y.cost_percent));
    Ok(front)
}

/// A front file's points hold what a design file may (classes, gains finite and >= 0) and a
/// finite cost: a hand-edited or foreign one is checked as a design file is before anything
/// runs its designs.
fn checked(points: &[Point]) -> Result<(), String> {
    for p in points {
        p.design.validate().map_err(|e| format!("point {}: {e}", p.point))?;
        if !(p.cost_percent.is_finite() && p.cost_percent >= 0.0) {
            return Err(format!("point {}: cost_percent = {} is not a cost", p.point, p.cost_percent));
        }
    }
    Ok(())
}

/// Point `n` of the front file `path` (any of its points, dominated or not) and the file's
/// run record when it has one.
pub fn front_point(path: &std::path::Path, n: usize) -> Result<(Point, Option<serde_json::Value>), super::AnalysisError> {
    let bad = |why: String| super::AnalysisError::Front { path: path.into(), why };
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let (points, run) = crate::report::front::parse_front(&text).map_err(|e| bad(format!("not a front file like pareto.json ({e})")))?;
    checked(&points).map_err(bad)?;
    match points.iter().find(|p| p.point == n) {
        Some(p) => Ok((p.clone(), run)),
        None => {
            let have: Vec<String> = points.iter().map(|p| format!("{}{}", p.point, if p.nondominated { "*" } else { "" })).collect();
            Err(bad(format!("no point {n}; its points: {} (* on the front)", have.join(", "))))
        }
    }
}

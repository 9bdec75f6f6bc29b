//! A front as pareto.csv / pareto.json (the paper's Table 5 layout: point, cap, cost, FV,
//! the non-dominated mark and the 18 design values) and pareto.svg (cost vs FV).

use super::{write, ReportError};
use crate::optimise::{Point, UNSTABLE_FV};
use std::path::{Path, PathBuf};
use suspension_models::DESIGN_KEYS;

/// pareto.csv, pareto.json and pareto.svg (cost vs FV).
pub fn write_outputs(out: &Path, points: &[Point]) -> Result<Vec<PathBuf>, ReportError> {
    write_named(out, "pareto", points)
}

/// NAME.csv, NAME.json and NAME.svg.
pub fn write_named(out: &Path, name: &str, points: &[Point]) -> Result<Vec<PathBuf>, ReportError> {
    let mut csv = String::from("\"point\",\"cap_percent\",\"cost_percent\",\"fv_um_s2\",\"nondominated\"");
    for k in DESIGN_KEYS {
        csv.push_str(&format!(",\"{k}\""));
    }
    csv.push('\n');
    for p in points {
        csv.push_str(&format!("{},{:?},{:?},{:?},{}", p.point, p.cap_percent, p.cost_percent, p.fv, p.nondominated as u8));
        for v in p.design.to_vec() {
            csv.push_str(&format!(",{v:?}"));
        }
        csv.push('\n');
    }
    let csv_path = out.join(format!("{name}.csv"));
    write(&csv_path, &csv)?;
    let json_path = out.join(format!("{name}.json"));
    write(&json_path, &serde_json::to_string_pretty(points).expect("points serialise"))?;
    let svg_path = out.join(format!("{name}.svg"));
    write(&svg_path, &front_svg(points))?;
    Ok(vec![csv_path, json_path, svg_path])
}

fn front_svg(points: &[Point]) -> String {
    let (w, h, l, t, pw, ph) = (800.0, 520.0, 90.0, 40.0, 670.0, 420.0);
    let fv: Vec<f64> = points.iter().map(|p| p.fv).filter(|f| *f < UNSTABLE_FV).collect();
    let (lo, hi) = (fv.iter().copied().fold(f64::INFINITY, f64::min), fv.iter().copied().fold(0.0, f64::max));
    let (lo, hi) = if hi > lo { (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)) } else { (lo - 1.0, hi + 1.0) };
    let sx = |c: f64| l + c / 100.0 * pw;
    let sy = |f: f64| t + ph - (f - lo) / (hi - lo) * ph;
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/>"#
    );
    s.push_str(&format!(r##"<text x="{}" y="22" font-size="15" text-anchor="middle">cost / performance front (surrogate rig, default road)</text><rect x="{l}" y="{t}" width="{pw}" height="{ph}" fill="none" stroke="#444"/>"##, w / 2.0));
    for k in 0..=5 {
        let c = 20.0 * k as f64;
        let f = lo + (hi - lo) * k as f64 / 5.0;
        s.push_str(&format!(
            r#"<text x="{}" y="{}" text-anchor="middle">{c}</text><text x="{}" y="{}" text-anchor="end">{:.0}</text>"#,
            sx(c),
            t + ph + 16.0,
            l - 5.0,
            sy(f) + 4.0,
            f
        ));
    }
    s.push_str(&format!(r#"<text x="{}" y="{}" text-anchor="middle">cost [%]</text><text transform="translate(20,{}) rotate(-90)" text-anchor="middle">FV [um/s^2]</text>"#, l + pw / 2.0, t + ph + 34.0, t + ph / 2.0));
    let front: Vec<String> = points
        .iter()
        .filter(|p| p.nondominated && p.fv < UNSTABLE_FV)
        .map(|p| format!("{:.1},{:.1}", sx(p.cost_percent), sy(p.fv)))
        .collect();
    s.push_str(&format!(r##"<polyline fill="none" stroke="#1f77b4" points="{}"/>"##, front.join(" ")));
    for p in points.iter().filter(|p| p.fv < UNSTABLE_FV) {
        let c = if p.nondominated { "#1f77b4" } else { "#aaa" };
        s.push_str(&format!(
            r#"<circle cx="{:.1}" cy="{:.1}" r="4" fill="{c}"><title>point {}: cap {:.1} %, cost {:.1} %, FV {:.0}</title></circle>"#,
            sx(p.cost_percent),
            sy(p.fv),
            p.point,
            p.cap_percent,
            p.cost_percent,
            p.fv
        ));
    }
    s.push_str("</svg>\n");
    s
}

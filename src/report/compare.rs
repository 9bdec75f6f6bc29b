//! `codesign compare`'s files: one table (CSV and Markdown) and one figure.

use super::{write as write_file, ReportError};
use crate::analysis::baseline::Baseline;
use crate::analysis::compare::{gap, summary, verdict};
use crate::optimise::{Point, UNSTABLE_FV};
use std::fmt::Write;
use std::path::{Path, PathBuf};

const MD_HEAD: &str = "# Co-design front vs classical baselines

Surrogate of the Haemers et al. rig (not the paper's identified model), default road, the
rig's 2-sample effort delay. Phase-margin gains come from the sampled (1 kHz, zero-order
hold) response u(all four) -> zddot; every baseline runs on the native loop with
saturation. Verdict: eigenvalues of the closed-loop linear model (saturation inactive) and
the simulated decay after the road; both must agree that it settles for \"stable\". An
unstable loop saturates into a bounded limit cycle, so its FV is finite but not a result.
\"In the search space\": P/PI gains within docs/method.md §5's bounds (kp_zdd <= 0.05,
ki_zdd <= 0.01), i.e. designs the co-design GA could have found.

";

/// compare.csv, compare.md and compare.svg (the paper's Figure 16 layout: cost on x, FV on y,
/// the front as a staircase, each baseline as a marker, unstable ones hollow).
pub fn write(out: &Path, front: &[Point], baselines: &[Baseline]) -> Result<Vec<PathBuf>, ReportError> {
    let mut csv = String::from("\"series\",\"label\",\"cost_percent\",\"fv_um_s2\",\"verdict\",\"linear_verdict\",\"spectral_radius\",\"simulated_settles\",\"peak_zddot_mm_s2\",\"rms_effort_nm\",\"gains\",\"in_design_space\",\"front_fv_at_cost\",\"gap_percent\"\n");
    let mut md = String::from(MD_HEAD);
    md.push_str("| series | design | cost [%] | FV [um/s^2] | verdict | spectral radius | gains | in the search space | front FV at that cost | gap [%] |\n|---|---|---:|---:|---|---:|---|---|---:|---:|\n");
    for p in front {
        writeln!(csv, "co-design front,point {},{:?},{:?},stable,,,,,,,1,,", p.point, p.cost_percent, p.fv).unwrap();
        writeln!(
            md,
            "| co-design front | point {} (cap {:.1} %) | {:.1} | {:.0} | stable | | | yes | | |",
            p.point, p.cap_percent, p.cost_percent, p.fv
        )
        .unwrap();
    }
    for b in baselines {
        let g = gap(front, b);
        let (gf, gp) = g.map(|(f, p)| (format!("{f:?}"), format!("{p:?}"))).unwrap_or_default();
        writeln!(
            csv,
            "{},{},{:?},{:?},{},{:?},{:?},{},{:?},{:?},{},{},{gf},{gp}",
            b.method,
            b.label(),
            b.cost_percent,
            b.fv,
            verdict(b),
            b.linear,
            b.spectral_radius,
            b.simulated_settles,
            b.peak_zddot,
            b.rms_effort,
            b.gains,
            b.in_design_space as u8
        )
        .unwrap();
        let (mf, mg) = g.map(|(f, p)| (format!("{f:.0}"), format!("{p:+.1}"))).unwrap_or_default();
        let space = if b.in_design_space {
            "yes"
        } else if b.method.starts_with("LQR") {
            "no (another control law)"
        } else {
            "no (gains beyond the bounds)"
        };
        writeln!(
            md,
            "| {} | {} [{},{}] | {:.1} | {:.0} | {} | {:.6} | {} | {space} | {mf} | {mg} |",
            b.method,
            b.tuning,
            b.classes[0],
            b.classes[1],
            b.cost_percent,
            b.fv,
            verdict(b),
            b.spectral_radius,
            b.gains
        )
        .unwrap();
    }
    writeln!(md, "\n{}", summary(front, baselines)).unwrap();
    let (csv_path, md_path, svg_path) = (out.join("compare.csv"), out.join("compare.md"), out.join("compare.svg"));
    write_file(&csv_path, &csv)?;
    write_file(&md_path, &md)?;
    write_file(&svg_path, &svg(front, baselines))?;
    Ok(vec![csv_path, md_path, svg_path])
}

const STYLE: [(&str, &str); 4] = [("P", "#d62728"), ("PI", "#2ca02c"), ("LQR full state", "#9467bd"), ("LQR estimator", "#ff7f0e")];

fn svg(front: &[Point], baselines: &[Baseline]) -> String {
    let (w, h, l, t, pw, ph) = (860.0, 560.0, 90.0, 40.0, 560.0, 460.0);
    let fvs = front.iter().map(|p| p.fv).chain(baselines.iter().map(|b| b.fv)).filter(|f| f.is_finite() && *f < UNSTABLE_FV);
    let hi = fvs.fold(0.0f64, f64::max) * 1.05;
    let sx = |c: f64| l + c / 100.0 * pw;
    let sy = |f: f64| t + ph - f.min(hi) / hi * ph;
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/>"#
    );
    write!(s, r##"<text x="{}" y="22" font-size="15" text-anchor="middle">co-design front vs classical baselines (surrogate rig, default road)</text><rect x="{l}" y="{t}" width="{pw}" height="{ph}" fill="none" stroke="#444"/>"##, l + pw / 2.0).unwrap();
    for k in 0..=5 {
        let c = 20.0 * k as f64;
        let f = hi * k as f64 / 5.0;
        write!(s, r##"<text x="{}" y="{}" text-anchor="middle">{c}</text><text x="{}" y="{}" text-anchor="end">{:.0}</text><line x1="{l}" x2="{}" y1="{3}" y2="{3}" stroke="#eee"/>"##, sx(c), t + ph + 16.0, l - 5.0, sy(f), f, l + pw).unwrap();
    }
    write!(s, r#"<text x="{}" y="{}" text-anchor="middle">cost [%]</text><text transform="translate(20,{}) rotate(-90)" text-anchor="middle">FV [um/s^2]</text>"#, l + pw / 2.0, t + ph + 34.0, t + ph / 2.0).unwrap();
    // the front as a staircase: a design of cost c serves every cap >= c
    let mut pts = vec![];
    for (i, p) in front.iter().enumerate() {
        if i > 0 {
            pts.push(format!("{:.1},{:.1}", sx(p.cost_percent), sy(front[i - 1].fv)));
        }
        pts.push(format!("{:.1},{:.1}", sx(p.cost_percent), sy(p.fv)));
    }
    if let Some(last) = front.last() {
        pts.push(format!("{:.1},{:.1}", sx(100.0), sy(last.fv)));
    }
    write!(s, r##"<polyline fill="none" stroke="#1f77b4" stroke-width="2" points="{}"/>"##, pts.join(" ")).unwrap();
    for p in front {
        write!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="4" fill="#1f77b4"><title>front point {}: cost {:.1} %, FV {:.0}</title></circle>"##,
            sx(p.cost_percent),
            sy(p.fv),
            p.point,
            p.cost_percent,
            p.fv
        )
        .unwrap();
    }
    for (i, b) in baselines.iter().enumerate() {
        marker(&mut s, i, b, (sx(b.cost_percent), sy(if b.fv.is_finite() { b.fv } else { hi })));
    }
    legend(&mut s, l + pw + 20.0, t);
    s.push_str("</svg>\n");
    s
}

/// Baseline `i`'s marker at `at`: its method's shape and colour, hollow when unstable.
fn marker(s: &mut String, i: usize, b: &Baseline, at: (f64, f64)) {
    let color = STYLE.iter().find(|x| x.0 == b.method).map_or("#000", |x| x.1);
    let stable = b.stable();
    let fill = if stable { color } else { "none" };
    // nudge markers that share a cost apart horizontally
    let (x, y) = (at.0 + ((i % 3) as f64 - 1.0) * 4.0, at.1);
    let shape = match b.method.as_str() {
        "P" => format!(r#"<polygon points="{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}""#, x, y - 5.0, x - 5.0, y + 4.0, x + 5.0, y + 4.0),
        "PI" => format!(r#"<rect x="{:.1}" y="{:.1}" width="8" height="8""#, x - 4.0, y - 4.0),
        "LQR full state" => {
            format!(r#"<polygon points="{:.1},{:.1} {:.1},{:.1} {:.1},{:.1} {:.1},{:.1}""#, x, y - 5.0, x + 5.0, y, x, y + 5.0, x - 5.0, y)
        }
        _ => format!(r#"<circle cx="{x:.1}" cy="{y:.1}" r="4""#),
    };
    write!(
        s,
        r#"{shape} fill="{fill}" stroke="{color}" stroke-width="1.5"><title>{}: cost {:.1} %, FV {:.0}, {}</title></{}>"#,
        b.label(),
        b.cost_percent,
        b.fv,
        verdict(b),
        shape.split_whitespace().next().unwrap().trim_start_matches('<')
    )
    .unwrap();
}

/// The legend, from (lx, t) down.
fn legend(s: &mut String, lx: f64, t: f64) {
    write!(
        s,
        r##"<line x1="{lx}" x2="{}" y1="{}" y2="{1}" stroke="#1f77b4" stroke-width="2"/><text x="{}" y="{}">co-design front</text>"##,
        lx + 20.0,
        t + 10.0,
        lx + 26.0,
        t + 14.0
    )
    .unwrap();
    for (i, (m, c)) in STYLE.iter().enumerate() {
        let y = t + 34.0 + 20.0 * i as f64;
        write!(s, r#"<circle cx="{}" cy="{y}" r="4" fill="{c}"/><text x="{}" y="{}">{m}</text>"#, lx + 10.0, lx + 26.0, y + 4.0).unwrap();
    }
    let y = t + 34.0 + 20.0 * STYLE.len() as f64;
    write!(
        s,
        r#"<circle cx="{}" cy="{y}" r="4" fill="none" stroke="black"/><text x="{}" y="{}">hollow: unstable</text>"#,
        lx + 10.0,
        lx + 26.0,
        y + 4.0
    )
    .unwrap();
}

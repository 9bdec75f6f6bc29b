//! `codesign validate`: a front re-evaluated on another plant, the paper's model-versus-rig
//! table (its Table 6): per front point the FV the sweep found on its model, the FV on the
//! other plant, their ratio, and whether both runs are stable.

use super::pareto::EvalPath;
use super::JobError;
use crate::analysis::compare::read_front;
use crate::optimise::{Point, UNSTABLE_FV};
use crate::report::axis;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One front point on both plants.
#[derive(Clone, Debug)]
pub struct Row {
    pub point: usize,
    pub cost_percent: f64,
    /// the sweep's FV [um/s^2]
    pub model_fv: f64,
    /// FV on the other plant [um/s^2] (infinite when unstable there)
    pub other_fv: f64,
    pub stable_model: bool,
    pub stable_other: bool,
}

impl Row {
    pub fn ratio(&self) -> f64 {
        self.other_fv / self.model_fv
    }
}

pub struct Validated {
    pub rows: Vec<Row>,
    pub files: Vec<PathBuf>,
    pub path: String,
}

/// Every non-dominated point of `front_file` on `other` (on `threads` threads, or the MPI
/// ranks); files into `out`.
pub fn run(front_file: &Path, other: &EvalPath, out: &Path, threads: usize) -> Result<Validated, JobError> {
    let _lock = fmi_master::files::FolderLock::acquire(out)?;
    let front: Vec<Point> = read_front(front_file)?.into_iter().filter(|p| p.nondominated).collect();
    let designs: Vec<_> = front.iter().map(|p| p.design).collect();
    let mut rows = vec![];
    for (p, m) in front.iter().zip(other.backend(threads)?.map(&designs)) {
        let m = m?;
        let stable_other = !m.unstable && m.fv.is_finite();
        rows.push(Row {
            point: p.point,
            cost_percent: p.cost_percent,
            model_fv: p.fv,
            other_fv: if stable_other { m.fv } else { f64::INFINITY },
            stable_model: p.fv < UNSTABLE_FV,
            stable_other,
        });
    }
    let files = write(out, &rows, &other.name())?;
    Ok(Validated { rows, files, path: other.name() })
}

fn write(out: &Path, rows: &[Row], other: &str) -> Result<Vec<PathBuf>, JobError> {
    let mut csv =
        String::from("\"point\",\"cost_percent\",\"model_fv_um_s2\",\"other_fv_um_s2\",\"ratio\",\"stable_model\",\"stable_other\"\n");
    let mut md = format!(
        "# Front on another plant\n\nOther plant: {other}.\n\n| point | cost % | FV model [um/s^2] | FV other [um/s^2] | ratio | stable (model / other) |\n|---:|---:|---:|---:|---:|---|\n"
    );
    for r in rows {
        writeln!(
            csv,
            "{},{:?},{:?},{:?},{:?},{},{}",
            r.point,
            r.cost_percent,
            r.model_fv,
            r.other_fv,
            r.ratio(),
            r.stable_model as u8,
            r.stable_other as u8
        )
        .expect("a String takes writes");
        let yes = |b: bool| if b { "yes" } else { "no" };
        writeln!(
            md,
            "| {} | {:.1} | {:.0} | {:.0} | {:.3} | {} / {} |",
            r.point,
            r.cost_percent,
            r.model_fv,
            r.other_fv,
            r.ratio(),
            yes(r.stable_model),
            yes(r.stable_other)
        )
        .expect("a String takes writes");
    }
    let paths = [out.join("validate.csv"), out.join("validate.md"), out.join("validate.svg")];
    crate::report::write(&paths[0], &csv).map_err(crate::report::ReportError::from)?;
    crate::report::write(&paths[1], &md).map_err(crate::report::ReportError::from)?;
    crate::report::write(&paths[2], &svg(rows, other)).map_err(crate::report::ReportError::from)?;
    Ok(paths.to_vec())
}

/// FV against cost on both plants, round ticks.
fn svg(rows: &[Row], other: &str) -> String {
    let (w, h, l, t, pw, ph) = (800.0, 520.0, 90.0, 50.0, 670.0, 400.0);
    let fvs: Vec<f64> = rows.iter().flat_map(|r| [r.model_fv, r.other_fv]).filter(|f| f.is_finite()).collect();
    let yt = axis::ticks(fvs.iter().copied().fold(f64::INFINITY, f64::min), fvs.iter().copied().fold(0.0, f64::max), 6);
    let xt = axis::ticks(0.0, 100.0, 5);
    let (y0, y1) = (yt[0], *yt.last().expect("ticks"));
    let sx = |c: f64| l + c / 100.0 * pw;
    let sy = |f: f64| t + ph - (f - y0) / (y1 - y0) * ph;
    let mut s = format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/><text x="{}" y="24" font-size="15" text-anchor="middle">front on its model and on another plant</text><rect x="{l}" y="{t}" width="{pw}" height="{ph}" fill="none" stroke="#444"/>"##,
        w / 2.0
    );
    for (v, lab) in xt.iter().zip(axis::labels(&xt)) {
        write!(s, r#"<text x="{}" y="{}" text-anchor="middle">{lab}</text>"#, sx(*v), t + ph + 16.0).expect("a String takes writes");
    }
    for (v, lab) in yt.iter().zip(axis::labels(&yt)) {
        write!(s, r#"<text x="{}" y="{}" text-anchor="end">{lab}</text>"#, l - 5.0, sy(*v) + 4.0).expect("a String takes writes");
    }
    write!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">cost [%]</text><text transform="translate(22,{}) rotate(-90)" text-anchor="middle">FV [um/s^2]</text>"#,
        l + pw / 2.0,
        t + ph + 36.0,
        t + ph / 2.0
    )
    .expect("a String takes writes");
    let model: fn(&Row) -> f64 = |r| r.model_fv;
    let other_fv: fn(&Row) -> f64 = |r| r.other_fv;
    for (get, color, name) in [(model, "#1f77b4", "model (the sweep's plant)"), (other_fv, "#d62728", other)] {
        let pts: Vec<String> =
            rows.iter().filter(|r| get(r).is_finite()).map(|r| format!("{:.1},{:.1}", sx(r.cost_percent), sy(get(r)))).collect();
        write!(s, r#"<polyline fill="none" stroke="{color}" stroke-width="1.5" points="{}"/>"#, pts.join(" "))
            .expect("a String takes writes");
        for r in rows.iter().filter(|r| get(r).is_finite()) {
            write!(s, r#"<circle cx="{:.1}" cy="{:.1}" r="4" fill="{color}"/>"#, sx(r.cost_percent), sy(get(r)))
                .expect("a String takes writes");
        }
        let y = if color == "#1f77b4" { t + 16.0 } else { t + 34.0 };
        write!(
            s,
            r#"<circle cx="{}" cy="{}" r="4" fill="{color}"/><text x="{}" y="{}">{}</text>"#,
            l + pw - 300.0,
            y - 4.0,
            l + pw - 290.0,
            y,
            xml_escape(name)
        )
        .expect("a String takes writes");
    }
    s.push_str("</svg>\n");
    s
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

//! `codesign compare`'s files: one table (CSV and Markdown) and one figure.

use super::{write as write_file, ReportError};
use crate::analysis::baseline::Baseline;
use crate::analysis::compare::{gap, summary, verdict};
use crate::optimise::Point;
use std::fmt::Write;
use std::path::{Path, PathBuf};

const MD_HEAD: &str = "Phase-margin gains come from the sampled (at the catalogue's
period, zero-order hold) response u(all four) -> zddot; every baseline runs on the native loop with
saturation. Verdict: eigenvalues of the closed-loop linear model (saturation inactive) and
the simulated decay after the road; both must agree that it settles for \"stable\". An
unstable loop saturates into a bounded limit cycle, so its FV is finite but not a result.
\"In the search space\": P/PI gains within the catalogue's bounds (the paper's: kp_zdd <= 0.05,
ki_zdd <= 0.01, docs/method.md §5), i.e. designs the co-design GA could have found.

";

/// compare.csv, compare.md and compare.svg (the paper's Figure 16 layout: cost on x, FV on y,
/// the front as a staircase, each baseline as a marker, unstable ones hollow).
/// The plant (in a few words: [`super::record::PlantRecord::describe`]) and catalogue a
/// comparison ran on, for its text and title.
pub struct About<'a> {
    pub plant: String,
    /// the plant in the fewest words, for the figure's title
    pub short: String,
    pub catalogue: &'a suspension_models::Catalogue,
}

/// `front` is the front's points with the FVs of `front_rows`, its points evaluated as the
/// baselines are on the same plant; `note` says when the front was made on another plant.
pub fn write(
    out: &Path,
    about: &About,
    front: &[Point],
    front_rows: &[Baseline],
    baselines: &[Baseline],
    note: Option<&str>,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut csv = String::from("\"series\",\"label\",\"cost_percent\",\"fv_um_s2\",\"verdict\",\"linear_verdict\",\"spectral_radius\",\"simulated_settles\",\"peak_zddot_mm_s2\",\"rms_effort_nm\",\"gains\",\"in_design_space\",\"front_fv_at_cost\",\"gap_percent\"\n");
    let mut md = format!(
        "# Co-design front vs classical baselines\n\nPlant: {}; catalogue: {} ({} s sample period, {}-sample effort delay); the default road. ",
        about.plant, about.catalogue.name, about.catalogue.sample_period, about.catalogue.delay_samples
    );
    md.push_str(MD_HEAD);
    if let Some(n) = note {
        writeln!(md, "**{n}**\n").unwrap();
    }
    md.push_str("| series | design | cost [%] | FV [um/s^2] | verdict | spectral radius | gains | in the search space | front FV at that cost | gap [%] |\n|---|---|---:|---:|---|---:|---|---|---:|---:|\n");
    write_front(&mut csv, &mut md, front, front_rows);
    for b in baselines {
        let g = gap(front, b);
        csv_row(&mut csv, b, &b.label(), b.cost_percent, b.in_design_space, g);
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
    write_file(&svg_path, &svg(front, baselines, &about.short))?;
    Ok(vec![csv_path, md_path, svg_path])
}

/// One row of compare.csv: a design evaluated as the baselines are, and its gap to the front.
fn csv_row(csv: &mut String, b: &Baseline, label: &str, cost: f64, in_space: bool, gap: Option<(f64, f64)>) {
    let (gf, gp) = gap.map(|(f, p)| (format!("{f:?}"), format!("{p:?}"))).unwrap_or_default();
    writeln!(
        csv,
        "{},\"{label}\",{cost:?},{:?},{},{:?},{:?},{},{:?},{:?},\"{}\",{},{gf},{gp}",
        b.method,
        b.fv,
        verdict(b),
        b.linear,
        b.spectral_radius,
        b.simulated_settles,
        b.peak_zddot,
        b.rms_effort,
        b.gains,
        in_space as u8
    )
    .unwrap();
}

/// The front's rows of compare.csv and compare.md.
fn write_front(csv: &mut String, md: &mut String, front: &[Point], front_rows: &[Baseline]) {
    for (p, b) in front.iter().zip(front_rows) {
        csv_row(csv, b, &format!("point {}", p.point), p.cost_percent, true, None);
        writeln!(
            md,
            "| co-design front | point {} (cap {:.1} %) | {:.1} | {:.0} | {} | {:.6} | in pareto.json | yes | | |",
            p.point,
            p.cap_percent,
            p.cost_percent,
            b.fv,
            verdict(b),
            b.spectral_radius
        )
        .unwrap();
    }
}

/// A baseline as the front figure marks it.
pub fn marked(b: &Baseline) -> super::front::Marked {
    super::front::Marked { method: b.method.clone(), label: b.label(), cost_percent: b.cost_percent, fv: b.fv, stable: b.stable() }
}

fn svg(front: &[Point], baselines: &[Baseline], plant: &str) -> String {
    let marks: Vec<_> = baselines.iter().map(marked).collect();
    let title = format!("co-design front vs classical baselines ({plant})");
    super::plot::svg(&super::front::front_figure(&title, front, &marks, false))
}

//! `codesign validate`: a front re-evaluated on another plant, the paper's model-versus-rig
//! table (its Table 6): per front point the FV the sweep found on its model, the FV on the
//! other plant, their ratio, and whether both runs are stable.

use super::pareto::EvalPath;
use super::JobError;
use crate::analysis::baseline::{verdict_words, Screen, Verdict};
use crate::analysis::compare::read_front;
use crate::optimise::{Point, UNSTABLE_FV};
use crate::report::record::{FileRecord, Named, Source};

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
    /// the run on the other plant neither diverged nor failed
    pub stable_other: bool,
    /// the spectral radius and verdict of the linear closed loop on the other plant, when its
    /// linear model is known: saturation can hold an unstable loop in a limit cycle that
    /// the run shows as stable
    pub linear_other: Option<(f64, Verdict)>,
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
/// `named`: the files the other plant's flags name, for `source.json` beside the files.
pub fn run(front_file: &Path, other: &EvalPath, named: &Named, out: &Path, threads: usize) -> Result<Validated, JobError> {
    let _lock = fmi_master::files::FolderLock::acquire(out)?;
    let front: Vec<Point> = read_front(front_file)?.into_iter().filter(|p| p.nondominated).collect();
    // a front of another catalogue's classes: checked as a design file is before it runs
    let catalogue = match other {
        EvalPath::Native { catalogue, .. } => Some(catalogue.as_ref()),
        EvalPath::Fmu { limits, .. } => limits.as_deref(),
    };
    if let Some((p, cat)) = catalogue.and_then(|c| front.iter().find(|p| !c.has_classes(&p.design)).map(|p| (p, c))) {
        let why =
            format!("point {}: classes [{}, {}], but the catalogue has {}", p.point, p.design.i_act_f, p.design.i_act_r, cat.classes());
        return Err(crate::analysis::AnalysisError::Front { path: front_file.into(), why }.into());
    }
    let designs: Vec<_> = front.iter().map(|p| p.design).collect();
    let screen = other.linear().map(|(plant, cat)| Screen::new(&plant, cat)).transpose()?;
    let mut rows = vec![];
    for (p, m) in front.iter().zip(other.backend(threads)?.map(&designs)) {
        let m = m?;
        let linear_other = screen.as_ref().map(|s| s.verdict(&p.design)).transpose()?;
        let stable_other = !m.unstable && m.fv.is_finite();
        rows.push(Row {
            point: p.point,
            cost_percent: p.cost_percent,
            model_fv: p.fv,
            other_fv: if stable_other { m.fv } else { f64::INFINITY },
            stable_model: p.fv < UNSTABLE_FV,
            stable_other,
            linear_other,
        });
    }
    let mut files = write(out, &rows, &other.name())?;
    let front = Some(FileRecord::of(front_file)?);
    let source =
        Source { command: "validate".into(), front, plant: other.record(named)?.plant, recorded_difference: None, same_plant: None };
    files.push(source.write(out)?);
    Ok(Validated { rows, files, path: other.name() })
}

fn write(out: &Path, rows: &[Row], other: &str) -> Result<Vec<PathBuf>, JobError> {
    let mut csv =
        String::from("\"point\",\"cost_percent\",\"model_fv_um_s2\",\"other_fv_um_s2\",\"ratio\",\"stable_model\",\"stable_other\",\"spectral_radius_other\",\"linear_verdict_other\"\n");
    let mut md = format!(
        "# Front on another plant\n\nOther plant: {other}.\n\nStable (model / other): the runs neither diverged. Linear closed loop: the other plant's sampled loop with saturation left out (rho: its spectral radius); saturation can hold an UNSTABLE one in a limit cycle whose run looks stable.\n\n| point | cost % | FV model [um/s^2] | FV other [um/s^2] | ratio | stable (model / other) | linear closed loop (other) |\n|---:|---:|---:|---:|---:|---|---|\n"
    );
    for r in rows {
        let (rho, verdict) = match r.linear_other {
            Some((rho, v)) => (format!("{rho:?}"), format!("{v:?}")),
            None => (String::new(), "unknown".into()),
        };
        writeln!(
            csv,
            "{},{:?},{:?},{:?},{:?},{},{},{rho},{verdict}",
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
            "| {} | {:.1} | {:.0} | {:.0} | {:.3} | {} / {} | {} |",
            r.point,
            r.cost_percent,
            r.model_fv,
            r.other_fv,
            r.ratio(),
            yes(r.stable_model),
            yes(r.stable_other),
            verdict_words(r.linear_other)
        )
        .expect("a String takes writes");
    }
    let paths = [out.join("validate.csv"), out.join("validate.md"), out.join("validate.svg")];
    crate::report::write(&paths[0], &csv).map_err(crate::report::ReportError::from)?;
    crate::report::write(&paths[1], &md).map_err(crate::report::ReportError::from)?;
    crate::report::write(&paths[2], &svg(rows, other)).map_err(crate::report::ReportError::from)?;
    Ok(paths.to_vec())
}

/// FV against cost on both plants.
fn svg(rows: &[Row], other: &str) -> String {
    use crate::report::plot::{self, Axes, Figure, Layer, Mark, Shape};
    let pts = |get: fn(&Row) -> f64| rows.iter().filter(|r| get(r).is_finite()).map(|r| (r.cost_percent, get(r))).collect::<Vec<_>>();
    let dots = Mark::Dots { shape: Shape::Circle, hollow: false };
    let layers = vec![
        Layer::new("model (the sweep's plant)", 0, pts(|r| r.model_fv), Mark::Line),
        Layer::new("", 0, pts(|r| r.model_fv), dots),
        Layer::new(other, 1, pts(|r| r.other_fv), Mark::Line),
        Layer::new("", 1, pts(|r| r.other_fv), dots),
    ];
    let mut f = Figure::new(
        "front on its model and on another plant",
        "cost [% of the most expensive design]",
        vec![Axes { ylabel: "FV [um/s^2]".into(), layers }],
    );
    f.x_range = Some((0.0, 100.0));
    f.panel_height = 440;
    plot::svg(&f)
}

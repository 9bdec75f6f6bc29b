//! A front as pareto.csv / pareto.json (the paper's Table 5 layout: point, cap, cost, FV,
//! the non-dominated mark and the 18 design values) and pareto.svg (cost vs FV).

use super::plot::{self, Axes, Figure, Layer, Mark, Shape};
use super::{write, ReportError};
use crate::optimise::{Point, UNSTABLE_FV};
use std::path::{Path, PathBuf};
use suspension_models::{Design, DESIGN_KEYS};

/// pareto.csv, pareto.json and pareto.svg (cost vs FV).
pub fn write_outputs(out: &Path, points: &[Point], made: &Made) -> Result<Vec<PathBuf>, ReportError> {
    write_named(out, "pareto", points, made)
}

/// What a front was made from: NAME.json's "run" (the sweep's record: plant, files with their
/// sha256, settings) and the plant and catalogue in a few words for the figure's title.
pub struct Made<'a> {
    pub record: &'a serde_json::Value,
    pub about: &'a str,
}

/// A front file's points and its "run" record: `{"run": ..., "points": [...]}`, or a bare
/// array of points as earlier builds wrote it (no record).
pub fn parse_front(text: &str) -> Result<(Vec<Point>, Option<serde_json::Value>), serde_json::Error> {
    #[derive(serde::Deserialize)]
    #[serde(untagged)]
    enum File {
        Made { run: serde_json::Value, points: Vec<Point> },
        Bare(Vec<Point>),
    }
    Ok(match serde_json::from_str(text)? {
        File::Made { run, points } => (points, Some(run)),
        File::Bare(points) => (points, None),
    })
}

/// NAME.csv, NAME.json and NAME.svg.
pub fn write_named(out: &Path, name: &str, points: &[Point], made: &Made) -> Result<Vec<PathBuf>, ReportError> {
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
    let json = serde_json::json!({ "run": made.record, "points": points });
    write(&json_path, &serde_json::to_string_pretty(&json).expect("points serialise"))?;
    let svg_path = out.join(format!("{name}.svg"));
    let title = format!("cost / performance front ({}, default road)", made.about);
    write(&svg_path, &plot::svg(&front_figure(&title, points, &[], false)))?;
    Ok(vec![csv_path, json_path, svg_path])
}

/// A design's architecture in a few characters: actuator classes front/rear and the closed
/// loops ("2/1 z+zdd"; "passive" without loops), as the paper's Table 5 lists it.
pub fn architecture(d: &Design) -> String {
    let c = crate::optimise::canonical(d);
    let loops: Vec<&str> = [(c.b_cl_z, "z"), (c.b_cl_zdd, "zdd")].iter().filter(|x| x.0).map(|x| x.1).collect();
    if loops.is_empty() {
        "passive".into()
    } else {
        format!("{}/{} {}", c.i_act_f, c.i_act_r, loops.join("+"))
    }
}

/// A classical baseline as the front figure marks it.
#[derive(Clone, Debug, PartialEq)]
pub struct Marked {
    /// "P", "PI", "LQR full state", "LQR estimator": one marker shape and colour each
    pub method: String,
    pub label: String,
    pub cost_percent: f64,
    /// infinite when unstable (drawn at the top of the axis)
    pub fv: f64,
    pub stable: bool,
}

const METHODS: [(&str, usize, Shape); 4] =
    [("P", 1, Shape::Triangle), ("PI", 2, Shape::Square), ("LQR full state", 4, Shape::Circle), ("LQR estimator", 3, Shape::Cross)];

/// Cost against FV: the front as a staircase (a design of cost c serves every cap >= c), its
/// points labelled with their architecture (and linked to `#point-NN` when `links`), the other
/// sweep points in grey, and each baseline as its method's marker, hollow when unstable.
pub fn front_figure(title: &str, points: &[Point], baselines: &[Marked], links: bool) -> Figure {
    let stable = |p: &&Point| p.fv < UNSTABLE_FV;
    let front: Vec<&Point> = points.iter().filter(stable).filter(|p| p.nondominated).collect();
    let mut stairs: Vec<(f64, f64)> = front.iter().map(|p| (p.cost_percent, p.fv)).collect();
    if let Some(&(_, f)) = stairs.last() {
        stairs.push((100.0, f));
    }
    let dots = |hollow| Mark::Dots { shape: Shape::Circle, hollow };
    let mut layers = vec![Layer::new("co-design front", 0, stairs, Mark::Steps)];
    let others: Vec<(f64, f64)> = points.iter().filter(stable).filter(|p| !p.nondominated).map(|p| (p.cost_percent, p.fv)).collect();
    if !others.is_empty() {
        layers.push(Layer::new("dominated sweep points", 6, others, dots(false)));
    }
    let mut marked = Layer::new("", 0, front.iter().map(|p| (p.cost_percent, p.fv)).collect(), dots(false));
    marked.notes = front.iter().map(|p| format!("{}: {}", p.point, architecture(&p.design))).collect();
    if links {
        marked.links = front.iter().map(|p| format!("#point-{:02}", p.point)).collect();
    }
    layers.push(marked);
    let top =
        points.iter().filter(stable).map(|p| p.fv).chain(baselines.iter().map(|b| b.fv)).filter(|f| f.is_finite()).fold(0.0, f64::max);
    for (method, color, shape) in METHODS {
        for hollow in [false, true] {
            let pts: Vec<(f64, f64)> = baselines
                .iter()
                .filter(|b| b.method == method && b.stable != hollow)
                .map(|b| (b.cost_percent, if b.fv.is_finite() { b.fv } else { top }))
                .collect();
            if !pts.is_empty() {
                let label = format!("{method}{}", if hollow { " (unstable: hollow)" } else { "" });
                layers.push(Layer::new(&label, color, pts, Mark::Dots { shape, hollow }));
            }
        }
    }
    let mut f = Figure::new(title, "cost [% of the most expensive design]", vec![Axes { ylabel: "FV [um/s^2]".into(), layers }]);
    f.x_range = Some((0.0, 100.0));
    f.panel_height = 520;
    f
}

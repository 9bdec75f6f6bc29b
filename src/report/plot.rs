//! Every figure the tool writes, drawn by `plotters` (SVG backend) from one description: a
//! [`Figure`] of stacked [`Axes`] sharing the x axis (linear or logarithmic), each with
//! [`Layer`]s of lines, staircases or markers. Ticks are round (1-2-5 steps, or powers of ten
//! on a log axis) and labelled without float noise; every axis names its quantity and unit;
//! layers with a label get an entry in the first panel's legend; markers may carry a note (drawn beside them) and a
//! link (an `<a href>` over the marker, for the HTML report).

use fmu_template::xml::escape as xml;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt::Write as _;

/// How a layer's points are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mark {
    Line,
    Dashed,
    /// a staircase: each point's y holds until the next point's x (a front over cost caps)
    Steps,
    /// one marker per point; hollow ones are drawn as outlines
    Dots {
        shape: Shape,
        hollow: bool,
    },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Circle,
    Triangle,
    Square,
    Cross,
}

#[derive(Clone, Debug)]
pub struct Layer {
    /// legend text (empty: no legend entry)
    pub label: String,
    /// a colour index into the palette
    pub color: usize,
    pub points: Vec<(f64, f64)>,
    pub mark: Mark,
    /// per point, drawn beside its marker (empty: none)
    pub notes: Vec<String>,
    /// per point, a link target for the marker (empty: none)
    pub links: Vec<String>,
}

impl Layer {
    pub fn new(label: &str, color: usize, points: Vec<(f64, f64)>, mark: Mark) -> Layer {
        Layer { label: label.into(), color, points, mark, notes: vec![], links: vec![] }
    }

    /// A line over `x`, `y` (thinned to at most ~2400 points, keeping each bucket's extremes).
    pub fn series(label: &str, color: usize, x: &[f64], y: &[f64], mark: Mark) -> Layer {
        Layer::new(label, color, decimate(x, y, 2400), mark)
    }
}

#[derive(Clone, Debug, Default)]
pub struct Axes {
    /// the quantity and its unit, e.g. "FV [um/s^2]"
    pub ylabel: String,
    pub layers: Vec<Layer>,
}

#[derive(Clone, Debug)]
pub struct Figure {
    pub title: String,
    pub xlabel: String,
    pub xlog: bool,
    /// the x range (default: the data's, widened to round ticks)
    pub x_range: Option<(f64, f64)>,
    pub width: u32,
    pub panel_height: u32,
    pub panels: Vec<Axes>,
}

impl Figure {
    pub fn new(title: &str, xlabel: &str, panels: Vec<Axes>) -> Figure {
        Figure { title: title.into(), xlabel: xlabel.into(), xlog: false, x_range: None, width: 900, panel_height: 260, panels }
    }
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0x7f, 0x7f, 0x7f),
    RGBColor(0x17, 0xbe, 0xcf),
];

/// The colour of palette index `i`.
pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Keeps the min and max of each bucket so spikes survive the thinning to ~`n` points.
fn decimate(t: &[f64], y: &[f64], n: usize) -> Vec<(f64, f64)> {
    let len = t.len().min(y.len());
    if len <= n {
        return (0..len).map(|i| (t[i], y[i])).collect();
    }
    let bucket = len.div_ceil(n / 2);
    let mut out = Vec::with_capacity(n + 2);
    for start in (0..len).step_by(bucket) {
        let end = (start + bucket).min(len);
        let (mut lo, mut hi) = (start, start);
        for i in start..end {
            if y[i] < y[lo] {
                lo = i;
            }
            if y[i] > y[hi] {
                hi = i;
            }
        }
        let (a, b) = if lo < hi { (lo, hi) } else { (hi, lo) };
        out.push((t[a], y[a]));
        if b != a {
            out.push((t[b], y[b]));
        }
    }
    out
}

/// A tick label: the value rounded to 1e-9 of itself, without trailing zeros ("0.3", "85000").
/// `v` to `n` significant digits for a person to read (trailing zeros dropped; powers of ten
/// below 1e-3 and from 1e5 as exponents): a table's gains, whose full values are in the files.
pub fn significant(v: f64, n: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    if !(-3..5).contains(&e) {
        return format!("{v:.*e}", n.saturating_sub(1));
    }
    let decimals = (n as i32 - 1 - e).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

pub fn tick_label(v: f64) -> String {
    if v == 0.0 || v.abs() < 1e-12 {
        return "0".into();
    }
    let digits = (9 - v.abs().log10().floor() as i32).clamp(0, 15) as usize;
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// The finite extent of `values`, widened to round ticks (a unit around a constant).
fn round_range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (lo, hi) =
        values.filter(|v| v.is_finite() && (!log || *v > 0.0)).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return if log { (1.0, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        return (10f64.powf(lo.log10().floor()), 10f64.powf(hi.log10().ceil().max(lo.log10().floor() + 1.0)));
    }
    let t = super::axis::ticks(lo, hi, 5);
    (t[0], t[t.len() - 1])
}

/// The figure as an SVG document.
pub fn svg(f: &Figure) -> String {
    let n = f.panels.len().max(1) as u32;
    let height = 50 + f.panel_height * n + 10;
    let mut out = String::new();
    let mut links = vec![];
    {
        let root = SVGBackend::with_string(&mut out, (f.width, height)).into_drawing_area();
        // drawing into a String cannot fail; a failed draw leaves a figure without that part
        let _ = draw(&root, f, &mut links);
        let _ = root.present();
    }
    if !links.is_empty() {
        let mut a = String::new();
        for (x, y, href, title) in links {
            let _ = write!(
                a,
                r#"<a href="{}"><circle cx="{x}" cy="{y}" r="7" fill="white" fill-opacity="0" stroke="none"><title>{}</title></circle></a>"#,
                xml(&href),
                xml(&title)
            );
        }
        if let Some(end) = out.rfind("</svg>") {
            out.insert_str(end, &a);
        }
    }
    out
}

type Links = Vec<(i32, i32, String, String)>;

fn draw<'a>(root: &DrawingArea<SVGBackend<'a>, Shift>, f: &Figure, links: &mut Links) -> Result<(), Box<dyn std::error::Error + 'a>> {
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(40);
    title.titled(&f.title, ("sans-serif", 17))?;
    let xs = f.panels.iter().flat_map(|p| p.layers.iter().flat_map(|l| l.points.iter().map(|q| q.0)));
    let (x0, x1) = f.x_range.unwrap_or_else(|| round_range(xs, f.xlog));
    let areas = body.split_evenly((f.panels.len().max(1), 1));
    for (i, (p, area)) in f.panels.iter().zip(&areas).enumerate() {
        let last = i + 1 == f.panels.len();
        let (y0, y1) = round_range(p.layers.iter().flat_map(|l| l.points.iter().map(|q| q.1)), false);
        let mut b = ChartBuilder::on(area);
        b.margin_right(20).margin_top(8).y_label_area_size(80).x_label_area_size(if last { 45 } else { 8 });
        if f.xlog {
            let mut c = b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?;
            let decades = (x1 / x0).log10().round().max(1.0) as usize;
            mesh(&mut c.configure_mesh(), p, &f.xlabel, last).x_labels(decades + 1).draw()?;
            layers(&mut c, p, links, i == 0)?;
        } else {
            let mut c = b.build_cartesian_2d(x0..x1, y0..y1)?;
            mesh(&mut c.configure_mesh(), p, &f.xlabel, last).x_labels(11).draw()?;
            layers(&mut c, p, links, i == 0)?;
        }
    }
    Ok(())
}

/// The grid, tick labels and axis names of one panel (x labels on the last panel only).
fn mesh<'a, 'b, X, Y>(
    m: &'b mut plotters::chart::MeshStyle<'a, 'b, X, Y, SVGBackend<'a>>,
    p: &Axes,
    xlabel: &str,
    last: bool,
) -> &'b mut plotters::chart::MeshStyle<'a, 'b, X, Y, SVGBackend<'a>>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let m = m
        .y_desc(p.ylabel.clone())
        .y_labels(6)
        .y_label_formatter(&|v| tick_label(*v))
        .x_label_formatter(&|v| tick_label(*v))
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(0xdd, 0xdd, 0xdd))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14));
    if last {
        m.x_desc(xlabel.to_string())
    } else {
        m.x_label_formatter(&|_| String::new())
    }
}

fn layers<'a, X, Y>(
    c: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
    p: &Axes,
    links: &mut Links,
    with_legend: bool,
) -> Result<(), Box<dyn std::error::Error + 'a>>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    let mut legend = false;
    for l in &p.layers {
        let col = color(l.color);
        let pts: Vec<(f64, f64)> = l.points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
        let drawn = match l.mark {
            Mark::Line => c.draw_series(LineSeries::new(pts.clone(), col.stroke_width(1)))?,
            Mark::Dashed => c.draw_series(DashedLineSeries::new(pts.clone(), 6, 4, col.stroke_width(1)))?,
            Mark::Steps => {
                let mut st = vec![];
                for (i, q) in pts.iter().enumerate() {
                    if i > 0 {
                        st.push((q.0, pts[i - 1].1));
                    }
                    st.push(*q);
                }
                c.draw_series(LineSeries::new(st, col.stroke_width(2)))?
            }
            Mark::Dots { .. } => {
                let (poly, path, fill, stroke) = glyph(l.mark, col, 0);
                c.draw_series(
                    pts.iter().map(|&q| EmptyElement::at(q) + Polygon::new(poly.clone(), fill) + PathElement::new(path.clone(), stroke)),
                )?
            }
        };
        if !l.label.is_empty() {
            legend = true;
            let (poly, path, fill, stroke) = glyph(l.mark, col, 10);
            drawn
                .label(l.label.clone())
                .legend(move |(x, y)| EmptyElement::at((x, y)) + Polygon::new(poly.clone(), fill) + PathElement::new(path.clone(), stroke));
        }
        let notes = l.points.iter().zip(&l.notes).filter(|(q, n)| q.0.is_finite() && q.1.is_finite() && !n.is_empty());
        c.draw_series(
            notes.map(|(&q, n)| EmptyElement::at(q) + Text::new(n.clone(), (7, -14), ("sans-serif", 11).into_font().color(&col))),
        )?;
        for (i, (q, href)) in l.points.iter().zip(&l.links).enumerate() {
            if q.0.is_finite() && q.1.is_finite() {
                let (x, y) = c.backend_coord(q);
                let title = l.notes.get(i).cloned().unwrap_or_default();
                links.push((x, y, href.clone(), title));
            }
        }
    }
    if legend && with_legend {
        c.configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(0xaa, 0xaa, 0xaa))
            .label_font(("sans-serif", 12))
            .draw()?;
    }
    Ok(())
}

/// A mark's drawing centred `dx` pixels right of its anchor, as one element type for every
/// mark (plotters' boxed elements cannot outlive its SVG backend's borrow here): a filled
/// polygon (empty for lines and hollow markers) and a path (the line, or the outline).
#[allow(clippy::type_complexity)]
fn glyph(mark: Mark, col: RGBColor, dx: i32) -> (Vec<(i32, i32)>, Vec<(i32, i32)>, ShapeStyle, ShapeStyle) {
    let none = WHITE.mix(0.0).filled();
    let outline = |shape: Shape| -> Vec<(i32, i32)> {
        let ring = |n: usize, r: f64, phase: f64| -> Vec<(i32, i32)> {
            (0..=n)
                .map(|k| {
                    let a = phase + std::f64::consts::TAU * k as f64 / n as f64;
                    (dx + (r * a.cos()).round() as i32, (r * a.sin()).round() as i32)
                })
                .collect()
        };
        match shape {
            Shape::Circle => ring(12, 4.0, 0.0),
            Shape::Triangle => ring(3, 6.0, -std::f64::consts::FRAC_PI_2),
            Shape::Square => vec![(dx - 4, -4), (dx + 4, -4), (dx + 4, 4), (dx - 4, 4), (dx - 4, -4)],
            Shape::Cross => vec![(dx - 4, -4), (dx + 4, 4), (dx, 0), (dx + 4, -4), (dx - 4, 4)],
        }
    };
    match mark {
        Mark::Dots { shape, hollow } => {
            let o = outline(shape);
            let fill = if hollow || shape == Shape::Cross { none } else { col.filled() };
            (o.clone(), o, fill, col.stroke_width(2))
        }
        _ => (vec![(0, 0); 3], vec![(0, 0), (20, 0)], none, col.stroke_width(2)),
    }
}

/// The tick labels of an SVG this module wrote, per axis: (y labels of every panel, x labels),
/// read back from its text elements (y ticks are end-anchored, x ticks centred below).
pub fn read_ticks(svg: &str) -> (Vec<Vec<f64>>, Vec<f64>) {
    let (mut ys, mut xs) = (vec![], vec![]);
    let mut last_y: Option<f64> = None;
    for el in svg.split("<text").skip(1) {
        let (attrs, rest) = el.split_once('>').unwrap_or((el, ""));
        let text = rest.split("</text>").next().unwrap_or("").trim();
        let Ok(v) = text.parse::<f64>() else { continue };
        let attr = |k: &str| attrs.split(&format!(" {k}=\"")).nth(1).and_then(|s| s.split('"').next()).unwrap_or("");
        if attr("text-anchor") == "end" {
            let y: f64 = attr("y").parse().unwrap_or(0.0);
            // a panel's labels run upwards; a label below the previous one starts a new panel
            if last_y.is_none_or(|p| y > p) {
                ys.push(vec![]);
            }
            last_y = Some(y);
            ys.last_mut().expect("pushed above").push(v);
        } else if attr("text-anchor") == "middle" && attr("dy") == "0.76em" {
            xs.push(v);
        }
    }
    (ys, xs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_the_extremes() {
        let t: Vec<f64> = (0..10_000).map(|i| i as f64).collect();
        let mut y = vec![0.0; 10_000];
        y[4321] = 7.0;
        y[8000] = -3.0;
        let d = decimate(&t, &y, 100);
        assert!(d.len() <= 102);
        assert!(d.contains(&(4321.0, 7.0)) && d.contains(&(8000.0, -3.0)));
    }

    #[test]
    fn significant_digits_for_a_table() {
        let cases = [
            (0.038653602166, "0.03865"),
            (0.05, "0.05"),
            (0.00012299036311714802, "1.230e-4"),
            (1.2e-14, "1.200e-14"),
            (-2.345678, "-2.346"),
            (12345.6, "12346"),
            (123456.7, "1.235e5"),
            (0.0, "0"),
        ];
        for (v, want) in cases {
            assert_eq!(significant(v, 4), want, "{v}");
        }
    }

    #[test]
    fn tick_labels_carry_no_float_noise() {
        assert_eq!(tick_label(0.30000000000000004), "0.3");
        assert_eq!(tick_label(85000.0), "85000");
        assert_eq!(tick_label(-0.0), "0");
        assert_eq!(tick_label(2e-5), "0.00002");
        assert_eq!(tick_label(-2.5), "-2.5");
    }

    #[test]
    fn awkward_data_gets_round_ticks_read_back_from_the_svg() {
        // the ranges issue #17 found: 19.999..29.999, -0.202..4.542, 58126..89039
        let panel = |lo: f64, hi: f64| Axes {
            ylabel: "y [unit]".into(),
            layers: vec![Layer::new("data", 0, (0..50).map(|i| (i as f64 * 0.3, lo + (hi - lo) * i as f64 / 49.0)).collect(), Mark::Line)],
        };
        let f = Figure::new("t", "t [s]", vec![panel(19.999, 29.999), panel(-0.202, 4.542), panel(58126.0, 89039.0)]);
        let s = svg(&f);
        let (ys, xs) = read_ticks(&s);
        assert_eq!(ys.len(), 3, "{ys:?}");
        for y in &ys {
            assert!(y.len() >= 3 && super::super::axis::is_round(y), "{y:?}");
        }
        assert!(xs.len() >= 3 && super::super::axis::is_round(&xs), "{xs:?}");
        assert!(s.contains("t [s]") && s.contains("y [unit]"));
    }
}

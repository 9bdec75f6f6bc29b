//! Small SVG line plots: stacked panels sharing the time axis, and log-f Bode panels.

use std::fmt::Write;

pub struct Series<'a> {
    pub label: &'a str,
    pub y: &'a [f64],
}

pub struct Panel<'a> {
    pub ylabel: &'a str,
    pub series: Vec<Series<'a>>,
}

const COLORS: [&str; 6] = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"];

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

fn nice(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e4 || x.abs() < 1e-2 {
        format!("{x:.1e}")
    } else {
        format!("{}", (x * 1000.0).round() / 1000.0)
    }
}

fn header(s: &mut String, w: f64, h: f64, title: &str) {
    writeln!(s, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">"#).unwrap();
    writeln!(
        s,
        r#"<rect width="100%" height="100%" fill="white"/><text x="{}" y="22" font-size="15" text-anchor="middle">{}</text>"#,
        w / 2.0,
        xml(title)
    )
    .unwrap();
}

/// The y range of a panel's finite values; a unit margin around a constant or empty series.
fn y_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        (lo, hi) = (-1.0, 1.0);
    }
    if hi - lo < 1e-12 {
        (lo, hi) = (lo - 1.0, hi + 1.0);
    }
    (lo, hi)
}

/// A panel's frame, five y ticks with grid lines, and its y label.
fn y_axis(s: &mut String, left: f64, y0: f64, pw: f64, inner: f64, (lo, hi): (f64, f64), ylabel: &str) {
    let sy = |y: f64| y0 + inner - (y - lo) / (hi - lo) * inner;
    writeln!(s, r##"<rect x="{left}" y="{y0}" width="{pw}" height="{inner}" fill="none" stroke="#444"/>"##).unwrap();
    for k in 0..=4 {
        let v = lo + (hi - lo) * k as f64 / 4.0;
        writeln!(
            s,
            r##"<text x="{}" y="{}" text-anchor="end">{}</text><line x1="{left}" x2="{}" y1="{2}" y2="{2}" stroke="#ddd"/>"##,
            left - 5.0,
            sy(v) + 4.0,
            nice(v),
            left + pw
        )
        .unwrap();
    }
    writeln!(s, r#"<text transform="translate(18,{}) rotate(-90)" text-anchor="middle">{}</text>"#, y0 + inner / 2.0, xml(ylabel)).unwrap();
}

/// Stacked panels over a shared x axis.
pub fn panels(title: &str, xlabel: &str, t: &[f64], panels: &[Panel]) -> String {
    let (w, ph, left, top) = (900.0, 220.0, 90.0, 40.0);
    let h = top + ph * panels.len() as f64 + 50.0;
    let mut s = String::new();
    header(&mut s, w, h, title);
    let (t0, t1) = (t.first().copied().unwrap_or(0.0), t.last().copied().unwrap_or(1.0).max(1e-12));
    let pw = w - left - 30.0;
    for (pi, p) in panels.iter().enumerate() {
        let y0 = top + ph * pi as f64;
        let inner = ph - 40.0;
        let (lo, hi) = y_range(p.series.iter().flat_map(|se| se.y.iter().copied()));
        let sx = |x: f64| left + (x - t0) / (t1 - t0) * pw;
        let sy = |y: f64| y0 + inner - (y - lo) / (hi - lo) * inner;
        y_axis(&mut s, left, y0, pw, inner, (lo, hi), p.ylabel);
        for (si, se) in p.series.iter().enumerate() {
            let pts: String = decimate(t, se.y, 2400)
                .iter()
                .filter(|(_, y)| y.is_finite())
                .map(|(x, y)| format!("{:.1},{:.1} ", sx(*x), sy(*y)))
                .collect();
            let c = COLORS[si % COLORS.len()];
            writeln!(s, r#"<polyline fill="none" stroke="{c}" stroke-width="1" points="{pts}"/>"#).unwrap();
            writeln!(s, r#"<text x="{}" y="{}" fill="{c}">{}</text>"#, left + 10.0 + 150.0 * si as f64, y0 + 14.0, xml(se.label)).unwrap();
        }
        if pi == panels.len() - 1 {
            for k in 0..=6 {
                let x = t0 + (t1 - t0) * k as f64 / 6.0;
                writeln!(s, r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#, sx(x), y0 + inner + 16.0, nice(x)).unwrap();
            }
            writeln!(s, r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#, left + pw / 2.0, y0 + inner + 34.0, xml(xlabel)).unwrap();
        }
    }
    s.push_str("</svg>\n");
    s
}

/// A curve on an x-y panel; `dash` draws it dashed.
pub struct Curve<'a> {
    pub label: &'a str,
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub dash: bool,
}

/// A panel of [`xy`]: curves and labelled markers (circles).
pub struct XyPanel<'a> {
    pub ylabel: &'a str,
    pub curves: Vec<Curve<'a>>,
    pub markers: Vec<(&'a str, Vec<(f64, f64)>)>,
}

/// Stacked panels over a shared logarithmic x axis (a Bode plot).
pub fn logx(title: &str, xlabel: &str, panels: &[XyPanel]) -> String {
    let (w, ph, left, top) = (900.0, 260.0, 90.0, 40.0);
    let h = top + ph * panels.len() as f64 + 50.0;
    let pw = w - left - 30.0;
    let xs = panels
        .iter()
        .flat_map(|p| p.curves.iter().flat_map(|c| c.x.iter().copied()).chain(p.markers.iter().flat_map(|m| m.1.iter().map(|q| q.0))))
        .filter(|x| *x > 0.0);
    let (x0, x1) = xs.fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
    let (l0, l1) = (x0.log10().floor(), x1.log10().ceil().max(x0.log10().floor() + 1.0));
    let mut s = String::new();
    header(&mut s, w, h, title);
    let sx = |x: f64| left + (x.log10() - l0) / (l1 - l0) * pw;
    for (pi, p) in panels.iter().enumerate() {
        let y0 = top + ph * pi as f64;
        let inner = ph - 40.0;
        let (lo, hi) =
            y_range(p.curves.iter().flat_map(|c| c.y.iter().copied()).chain(p.markers.iter().flat_map(|m| m.1.iter().map(|q| q.1))));
        let sy = |y: f64| y0 + inner - (y - lo) / (hi - lo) * inner;
        y_axis(&mut s, left, y0, pw, inner, (lo, hi), p.ylabel);
        let mut d = l0;
        while d <= l1 + 1e-9 {
            let x = sx(10f64.powf(d));
            writeln!(s, r##"<line x1="{x}" x2="{x}" y1="{y0}" y2="{}" stroke="#ddd"/>"##, y0 + inner).unwrap();
            if pi == panels.len() - 1 {
                writeln!(s, r#"<text x="{x}" y="{}" text-anchor="middle">{}</text>"#, y0 + inner + 16.0, nice(10f64.powf(d))).unwrap();
            }
            d += 1.0;
        }
        let mut legend = 0.0;
        for (ci, c) in p.curves.iter().enumerate() {
            let pts: String =
                c.x.iter()
                    .zip(c.y)
                    .filter(|(x, y)| **x > 0.0 && y.is_finite())
                    .map(|(x, y)| format!("{:.1},{:.1} ", sx(*x), sy(*y)))
                    .collect();
            let col = COLORS[ci % COLORS.len()];
            let dash = if c.dash { r#" stroke-dasharray="6,3""# } else { "" };
            writeln!(s, r#"<polyline fill="none" stroke="{col}" stroke-width="1.2"{dash} points="{pts}"/>"#).unwrap();
            writeln!(s, r#"<text x="{}" y="{}" fill="{col}">{}</text>"#, left + 10.0 + legend, y0 + 14.0, xml(c.label)).unwrap();
            legend += 7.0 * c.label.len() as f64 + 20.0;
        }
        for (label, pts) in &p.markers {
            for (x, y) in pts {
                writeln!(s, r#"<circle cx="{:.1}" cy="{:.1}" r="4" fill="none" stroke="black"/>"#, sx(*x), sy(*y)).unwrap();
            }
            writeln!(s, r#"<text x="{}" y="{}">o {}</text>"#, left + 10.0 + legend, y0 + 14.0, xml(label)).unwrap();
        }
        if pi == panels.len() - 1 {
            writeln!(s, r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#, left + pw / 2.0, y0 + inner + 34.0, xml(xlabel)).unwrap();
        }
    }
    s.push_str("</svg>\n");
    s
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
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
}

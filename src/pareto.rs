//! `codesign pareto`: the paper's cost-capped sweep. One GA per cap (0 % to 100 % in equal
//! steps) minimises FV subject to cost <= cap; each cap's GA starts with the previous cap's
//! best design in its population, so FV never increases from one cap to the next. State is
//! checkpointed after every generation; `--resume` continues to exactly the table of an
//! uninterrupted run.

use crate::ga::{self, GaSettings, GaState, Gene};
use crate::native::Metrics;
use crate::plot;
use crate::pool::Pool;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;
use suspension_models::{design_bounds, Design, DESIGN_KEYS};

/// FV given to unstable designs [um/s^2]: worse than any stable one, still ordered.
pub const UNSTABLE_FV: f64 = 1e12;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub point: usize,
    pub cap_percent: f64,
    pub cost_percent: f64,
    pub fv: f64,
    pub nondominated: bool,
    pub design: Design,
    pub generations: usize,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepSettings {
    pub caps: usize,
    pub seed: u64,
    pub ga: GaSettings,
}

#[derive(Serialize, Deserialize)]
struct Checkpoint {
    settings: SweepSettings,
    evaluator: String,
    done: Vec<Point>,
    current: Option<GaState>,
}

pub fn genes() -> Vec<Gene> {
    design_bounds().iter().map(|&(lo, hi, int)| Gene { lo, hi, int }).collect()
}

fn key(x: &[f64]) -> [u64; 18] {
    let mut k = [0u64; 18];
    for (o, v) in k.iter_mut().zip(x) {
        *o = v.to_bits();
    }
    k
}

/// Evaluates batches through the pool, each distinct design once per sweep.
pub struct Evaluator {
    pool: Pool,
    cache: HashMap<[u64; 18], Metrics>,
    pub evaluations: usize,
    pub name: String,
}

impl Evaluator {
    pub fn new(pool: Pool, name: &str) -> Evaluator {
        Evaluator { pool, cache: HashMap::new(), evaluations: 0, name: name.into() }
    }

    pub fn fv(&mut self, xs: &[Vec<f64>]) -> Result<Vec<f64>, String> {
        let mut todo: Vec<Design> = vec![];
        let mut keys = vec![];
        for x in xs {
            let k = key(x);
            if !self.cache.contains_key(&k) && !keys.contains(&k) {
                keys.push(k);
                todo.push(Design::from_vec(x.as_slice().try_into().map_err(|_| "a design has 18 genes".to_string())?));
            }
        }
        for (k, r) in keys.into_iter().zip(self.pool.map(&todo)) {
            self.cache.insert(k, r?);
        }
        self.evaluations += todo.len();
        Ok(xs.iter().map(|x| {
            let m = self.cache[&key(x)];
            if m.unstable || !m.fv.is_finite() { UNSTABLE_FV } else { m.fv }
        }).collect())
    }
}

/// The cheapest design equivalent to `d`: a sensor without its loop, a loop without its
/// sensor, gains of inactive loops or axles, and actuators without any loop are all dropped.
/// The closed loop computes exactly the same, so FV is unchanged and the cost can only fall.
pub fn canonical(d: &Design) -> Design {
    let mut c = *d;
    let (z, a) = (d.b_sen_z && d.b_cl_z, d.b_sen_zdd && d.b_cl_zdd);
    (c.b_sen_z, c.b_cl_z, c.b_sen_zdd, c.b_cl_zdd) = (z, z, a, a);
    let mut v = c.to_vec();
    for (start, on, axle) in [(6, z, c.i_act_f), (9, z, c.i_act_r), (12, a, c.i_act_f), (15, a, c.i_act_r)] {
        if !on || axle == 0 {
            v[start..start + 3].fill(0.0);
        }
    }
    let mut c = Design::from_vec(&v);
    if !z && !a {
        c = Design::default();
    }
    c
}

/// The previous cap's best and its architectural neighbours (each loop toggled with its
/// sensor, each axle's class one up or down), as seeds for the next cap's GA: the GA's
/// integer moves alone rarely add a loop whose gains all start at zero.
fn neighbours(d: &Design) -> Vec<Vec<f64>> {
    let mut out = vec![d.to_vec().to_vec()];
    let mut push = |x: Design| {
        let v = x.to_vec().to_vec();
        if !out.contains(&v) {
            out.push(v);
        }
    };
    let mut t = *d;
    (t.b_sen_z, t.b_cl_z) = (!d.b_cl_z, !d.b_cl_z);
    push(t);
    let mut t = *d;
    (t.b_sen_zdd, t.b_cl_zdd) = (!d.b_cl_zdd, !d.b_cl_zdd);
    push(t);
    for (f, r) in [(1i8, 0i8), (-1, 0), (0, 1), (0, -1)] {
        let (nf, nr) = (d.i_act_f as i8 + f, d.i_act_r as i8 + r);
        if (0..4).contains(&nf) && (0..4).contains(&nr) {
            push(Design { i_act_f: nf as u8, i_act_r: nr as u8, ..*d });
        }
    }
    out
}

pub fn caps(n: usize) -> Vec<f64> {
    (0..n).map(|i| if n == 1 { 100.0 } else { 100.0 * i as f64 / (n - 1) as f64 }).collect()
}

/// Marks the points no other point beats in both cost and FV.
pub fn mark_front(points: &mut [Point]) {
    let snapshot: Vec<(f64, f64)> = points.iter().map(|p| (p.cost_percent, p.fv)).collect();
    for (i, p) in points.iter_mut().enumerate() {
        p.nondominated = !snapshot.iter().enumerate().any(|(j, &(c, f))| {
            j != i && c <= p.cost_percent && f <= p.fv && (c < p.cost_percent || f < p.fv)
        }) && !snapshot[..i].iter().any(|&(c, f)| c == p.cost_percent && f == p.fv);
    }
}

fn save(path: &Path, cp: &Checkpoint) -> Result<(), String> {
    // write then rename: a kill never leaves a half-written checkpoint
    let tmp = path.with_extension("json.tmp");
    let text = serde_json::to_string(cp).map_err(|e| e.to_string())?;
    std::fs::write(&tmp, text).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

pub struct Summary {
    pub points: Vec<Point>,
    pub seconds: f64,
    pub evaluations: usize,
}

/// The sweep; writes OUT/checkpoint.json as it goes and returns the table.
pub fn sweep(s: &SweepSettings, out: &Path, resume: bool, ev: &mut Evaluator, progress: bool) -> Result<Summary, String> {
    s.ga.validate()?;
    if s.caps < 2 {
        return Err(format!("caps = {}: the sweep needs at least 2 caps (0 % and 100 %)", s.caps));
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let cp_path = out.join("checkpoint.json");
    let mut cp = if resume {
        let text = std::fs::read_to_string(&cp_path).map_err(|e| format!("--resume: cannot read {}: {e}", cp_path.display()))?;
        let cp: Checkpoint = serde_json::from_str(&text).map_err(|e| format!("--resume: {} is not a checkpoint of this program: {e}", cp_path.display()))?;
        let same = serde_json::to_string(&cp.settings).unwrap() == serde_json::to_string(s).unwrap() && cp.evaluator == ev.name;
        if !same {
            return Err(format!("--resume: {} was written with other settings or another evaluator; rerun with the same flags, or without --resume", cp_path.display()));
        }
        cp
    } else {
        Checkpoint { settings: s.clone(), evaluator: ev.name.clone(), done: vec![], current: None }
    };
    let genes = genes();
    let t0 = Instant::now();
    let capv = caps(s.caps);
    for ci in cp.done.len()..s.caps {
        let cap = capv[ci];
        let seed = s.seed.wrapping_mul(1_000_003).wrapping_add(ci as u64);
        let start = match cp.current.take() {
            Some(st) => st,
            None => {
                let seeds: Vec<Vec<f64>> = cp.done.last().map(|p| neighbours(&p.design)).unwrap_or_default();
                ga::fresh(ga::initial(&s.ga, &genes, &seeds, seed))
            }
        };
        let tc = Instant::now();
        let mut failure = None;
        // Deb's penalty never uses an infeasible design's own FV (it scores the worst feasible
        // FV plus the violation), so only designs within the cap are simulated
        let mut evaluate = |xs: &[Vec<f64>]| -> Vec<ga::Score> {
            let viol: Vec<f64> = xs.iter().map(|x| (Design::from_vec(x.as_slice().try_into().unwrap()).cost_percent() - cap).max(0.0)).collect();
            let feasible: Vec<Vec<f64>> = xs.iter().zip(&viol).filter(|(_, v)| **v <= 0.0).map(|(x, _)| x.clone()).collect();
            let mut fv = match ev.fv(&feasible) {
                Ok(f) => f.into_iter(),
                Err(e) => {
                    failure.get_or_insert(e);
                    vec![UNSTABLE_FV; feasible.len()].into_iter()
                }
            };
            viol.iter().map(|&v| if v <= 0.0 { (fv.next().unwrap(), 0.0) } else { (UNSTABLE_FV, v) }).collect()
        };
        let mut write_err = None;
        let mut after = |st: &GaState| -> bool {
            cp.current = Some(st.clone());
            if let Err(e) = save(&cp_path, &cp) {
                write_err.get_or_insert(e);
                return false;
            }
            if progress {
                let b = st.best.last().copied().unwrap_or(f64::NAN);
                let rate = st.evaluations as f64 / tc.elapsed().as_secs_f64().max(1e-9);
                eprint!("\rcap {:>2}/{} ({cap:5.1} %): generation {:>3}, best FV {b:>10.1} um/s^2, {rate:>7.0} designs/s   ", ci + 1, s.caps, st.generation);
                let _ = std::io::stderr().flush();
            }
            true
        };
        let (st, _stop) = ga::run(&s.ga, &genes, seed, start, &mut evaluate, &mut after);
        if let Some(e) = failure.or(write_err) {
            return Err(e);
        }
        let i = ga::best_index(&st.scores);
        let design = canonical(&Design::from_vec(st.population[i].as_slice().try_into().unwrap()));
        cp.done.push(Point { point: ci + 1, cap_percent: cap, cost_percent: design.cost_percent(), fv: st.scores[i].0, nondominated: false, design, generations: st.generation + 1 });
        cp.current = None;
        save(&cp_path, &cp)?;
        if progress {
            eprintln!();
        }
    }
    let mut points = cp.done;
    mark_front(&mut points);
    Ok(Summary { points, seconds: t0.elapsed().as_secs_f64(), evaluations: ev.evaluations })
}

/// pareto.csv, pareto.json and pareto.svg (cost vs FV).
pub fn write_outputs(out: &Path, points: &[Point]) -> Result<Vec<PathBuf>, String> {
    write_named(out, "pareto", points)
}

/// NAME.csv, NAME.json and NAME.svg.
pub fn write_named(out: &Path, name: &str, points: &[Point]) -> Result<Vec<PathBuf>, String> {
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
    plot::write(&csv_path, &csv)?;
    let json_path = out.join(format!("{name}.json"));
    plot::write(&json_path, &serde_json::to_string_pretty(points).map_err(|e| e.to_string())?)?;
    let svg_path = out.join(format!("{name}.svg"));
    plot::write(&svg_path, &front_svg(points))?;
    Ok(vec![csv_path, json_path, svg_path])
}

fn front_svg(points: &[Point]) -> String {
    let (w, h, l, t, pw, ph) = (800.0, 520.0, 90.0, 40.0, 670.0, 420.0);
    let fv: Vec<f64> = points.iter().map(|p| p.fv).filter(|f| *f < UNSTABLE_FV).collect();
    let (lo, hi) = (fv.iter().copied().fold(f64::INFINITY, f64::min), fv.iter().copied().fold(0.0, f64::max));
    let (lo, hi) = if hi > lo { (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)) } else { (lo - 1.0, hi + 1.0) };
    let sx = |c: f64| l + c / 100.0 * pw;
    let sy = |f: f64| t + ph - (f - lo) / (hi - lo) * ph;
    let mut s = format!(r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/>"#);
    s.push_str(&format!(r##"<text x="{}" y="22" font-size="15" text-anchor="middle">cost / performance front (surrogate rig, default road)</text><rect x="{l}" y="{t}" width="{pw}" height="{ph}" fill="none" stroke="#444"/>"##, w / 2.0));
    for k in 0..=5 {
        let c = 20.0 * k as f64;
        let f = lo + (hi - lo) * k as f64 / 5.0;
        s.push_str(&format!(r#"<text x="{}" y="{}" text-anchor="middle">{c}</text><text x="{}" y="{}" text-anchor="end">{:.0}</text>"#, sx(c), t + ph + 16.0, l - 5.0, sy(f) + 4.0, f));
    }
    s.push_str(&format!(r#"<text x="{}" y="{}" text-anchor="middle">cost [%]</text><text transform="translate(20,{}) rotate(-90)" text-anchor="middle">FV [um/s^2]</text>"#, l + pw / 2.0, t + ph + 34.0, t + ph / 2.0));
    let front: Vec<String> = points.iter().filter(|p| p.nondominated && p.fv < UNSTABLE_FV).map(|p| format!("{:.1},{:.1}", sx(p.cost_percent), sy(p.fv))).collect();
    s.push_str(&format!(r##"<polyline fill="none" stroke="#1f77b4" points="{}"/>"##, front.join(" ")));
    for p in points.iter().filter(|p| p.fv < UNSTABLE_FV) {
        let c = if p.nondominated { "#1f77b4" } else { "#aaa" };
        s.push_str(&format!(r#"<circle cx="{:.1}" cy="{:.1}" r="4" fill="{c}"><title>point {}: cap {:.1} %, cost {:.1} %, FV {:.0}</title></circle>"#, sx(p.cost_percent), sy(p.fv), p.point, p.cap_percent, p.cost_percent, p.fv));
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(c: f64, f: f64) -> Point {
        Point { point: 0, cap_percent: c, cost_percent: c, fv: f, nondominated: false, design: Design::default(), generations: 1 }
    }

    #[test]
    fn canonical_designs_drop_what_does_nothing() {
        let d = Design { i_act_f: 2, i_act_r: 1, b_sen_z: true, b_cl_z: false, b_sen_zdd: true, b_cl_zdd: true, kp_z_f: 1.0, kp_zdd_f: 0.01, kd_zdd_r: 0.001, ..Default::default() };
        let c = canonical(&d);
        assert!(!c.b_sen_z && c.kp_z_f == 0.0 && c.kp_zdd_f == 0.01 && c.kd_zdd_r == 0.001);
        assert!(c.cost_percent() < d.cost_percent());
        let native = crate::native::NativeLoop::default_system();
        assert_eq!(native.run(&d, false).fv().to_bits(), native.run(&c, false).fv().to_bits());
        let idle = Design { i_act_f: 3, b_sen_z: true, kp_z_f: 1.0, ..Default::default() };
        assert_eq!(canonical(&idle), Design::default());
    }

    #[test]
    fn combinations_are_the_46_distinct_architectures() {
        let c = combinations();
        assert_eq!(c.len(), 1 + 15 * 3);
        let mut costs: Vec<String> = c.iter().map(|k| format!("{k:?}")).collect();
        costs.sort();
        costs.dedup();
        assert_eq!(costs.len(), 46);
        // a combination with the acceleration loop on the front axle only frees those gains
        let g = restricted_genes([2, 0, 0, 1]);
        let free: Vec<usize> = (0..18).filter(|&i| g[i].hi > g[i].lo).collect();
        assert_eq!(free, vec![12, 13, 14]);
        assert_eq!((g[0].lo, g[3].lo, g[5].lo), (2.0, 1.0, 1.0));
    }

    #[test]
    fn the_front_keeps_only_undominated_points() {
        let mut p = vec![pt(0.0, 10.0), pt(10.0, 8.0), pt(20.0, 8.0), pt(30.0, 5.0), pt(30.0, 5.0)];
        mark_front(&mut p);
        assert_eq!(p.iter().map(|x| x.nondominated).collect::<Vec<_>>(), [true, true, false, true, false]);
        assert_eq!(caps(15).len(), 15);
        assert!((caps(15)[1] - 100.0 / 14.0).abs() < 1e-12 && caps(15)[14] == 100.0);
    }
}

/// The hardware/architecture combinations worth optimising: per loop the sensor and the loop
/// come together (one without the other is the cheaper "neither"), no loop without an
/// actuator and no actuator without a loop (both are the passive rig at a higher cost).
pub fn combinations() -> Vec<[u8; 4]> {
    let mut out = vec![[0, 0, 0, 0]];
    for f in 0..4u8 {
        for r in 0..4u8 {
            if f == 0 && r == 0 {
                continue;
            }
            for (z, a) in [(1, 0), (0, 1), (1, 1)] {
                out.push([f, r, z, a]);
            }
        }
    }
    out
}

/// The GA's genes with everything but the combination's active gains pinned (lo = hi).
pub fn restricted_genes(c: [u8; 4]) -> Vec<Gene> {
    let mut g = genes();
    let pin = |g: &mut Gene, v: f64| {
        g.lo = v;
        g.hi = v;
    };
    pin(&mut g[0], c[0] as f64);
    pin(&mut g[1], c[1] as f64);
    pin(&mut g[2], c[2] as f64);
    pin(&mut g[3], c[3] as f64);
    pin(&mut g[4], c[2] as f64);
    pin(&mut g[5], c[3] as f64);
    // gains: z front (6..9), z rear (9..12), zdd front (12..15), zdd rear (15..18)
    for (start, loop_on, axle) in [(6, c[2], c[0]), (9, c[2], c[1]), (12, c[3], c[0]), (15, c[3], c[1])] {
        if loop_on == 0 || axle == 0 {
            for k in start..start + 3 {
                pin(&mut g[k], 0.0);
            }
        }
    }
    g
}

/// `--exact`: every combination, its gains optimised by the GA restricted to them.
pub fn exact(ga_s: &GaSettings, seed: u64, ev: &mut Evaluator, progress: bool) -> Result<Vec<Point>, String> {
    ga_s.validate()?;
    let mut points = vec![];
    let combos = combinations();
    for (k, c) in combos.iter().enumerate() {
        let genes = restricted_genes(*c);
        let s = seed.wrapping_mul(7_919).wrapping_add(k as u64);
        let st = ga::fresh(ga::initial(ga_s, &genes, &[], s));
        let mut failure = None;
        let mut evaluate = |xs: &[Vec<f64>]| -> Vec<ga::Score> {
            match ev.fv(xs) {
                Ok(f) => f.into_iter().map(|f| (f, 0.0)).collect(),
                Err(e) => {
                    failure.get_or_insert(e);
                    xs.iter().map(|_| (UNSTABLE_FV, 0.0)).collect()
                }
            }
        };
        let (st, _) = ga::run(ga_s, &genes, s, st, &mut evaluate, &mut |_| true);
        if let Some(e) = failure {
            return Err(e);
        }
        let i = ga::best_index(&st.scores);
        let design = Design::from_vec(st.population[i].as_slice().try_into().unwrap());
        if progress {
            eprint!("\rexact: combination {:>2}/{} (classes {}/{}, loops z {} zdd {}): FV {:>10.1}   ", k + 1, combos.len(), c[0], c[1], c[2], c[3], st.scores[i].0);
        }
        points.push(Point { point: k + 1, cap_percent: design.cost_percent(), cost_percent: design.cost_percent(), fv: st.scores[i].0, nondominated: false, design, generations: st.generation + 1 });
    }
    if progress {
        eprintln!();
    }
    mark_front(&mut points);
    Ok(points)
}

/// `--nsga2`: the whole front from one bi-objective run (cost, FV).
pub fn nsga2(s: &crate::nsga2::Nsga2Settings, seed: u64, ev: &mut Evaluator) -> Result<Vec<Point>, String> {
    let genes = genes();
    let mut failure = None;
    let mut evaluate = |xs: &[Vec<f64>]| -> Vec<crate::nsga2::Eval> {
        let f = ev.fv(xs).unwrap_or_else(|e| {
            failure.get_or_insert(e);
            vec![UNSTABLE_FV; xs.len()]
        });
        xs.iter().zip(f).map(|(x, f)| crate::nsga2::Eval { f: [Design::from_vec(x.as_slice().try_into().unwrap()).cost_percent(), f], violation: 0.0 }).collect()
    };
    let passive = vec![Design::default().to_vec().to_vec()];
    let (pop, evs) = crate::nsga2::run(s, &genes, seed, &passive, &mut evaluate);
    if let Some(e) = failure {
        return Err(e);
    }
    let mut points: Vec<Point> = pop
        .iter()
        .zip(&evs)
        .enumerate()
        .map(|(k, (x, e))| Point { point: k + 1, cap_percent: e.f[0], cost_percent: e.f[0], fv: e.f[1], nondominated: false, design: Design::from_vec(x.as_slice().try_into().unwrap()), generations: s.generations })
        .collect();
    mark_front(&mut points);
    points.retain(|p| p.nondominated);
    points.sort_by(|a, b| a.cost_percent.total_cmp(&b.cost_percent));
    for (k, p) in points.iter_mut().enumerate() {
        p.point = k + 1;
    }
    Ok(points)
}

/// Hypervolume reference: 100 % cost and the passive FV; both fronts' points must beat it.
pub fn reference(passive_fv: f64) -> [f64; 2] {
    [100.0 + 1e-9, passive_fv * 1.0000001]
}

pub fn hypervolume(points: &[Point], reference: [f64; 2]) -> f64 {
    let pts: Vec<[f64; 2]> = points.iter().filter(|p| p.fv < UNSTABLE_FV).map(|p| [p.cost_percent, p.fv]).collect();
    crate::nsga2::hypervolume(&pts, reference)
}

/// Best FV among `front` points that cost at most `cap`.
pub fn best_within(front: &[Point], cap: f64) -> Option<f64> {
    front.iter().filter(|p| p.cost_percent <= cap + 1e-9).map(|p| p.fv).min_by(f64::total_cmp)
}

//! The architectures of a catalogue (the combinations every per-architecture front is made
//! of: the sweep's default method and `--exact`, in [`super::arch`]), and the whole front from
//! one bi-objective NSGA-II run (`--nsga2`).

use super::ga::{Gene, SettingsError};
use super::nsga2::{self, Nsga2Settings};
use super::{canonical, design_of, genes, mark_front, Evaluator, Point, UNSTABLE_FV};
use crate::evaluate::EvalError;
use suspension_models::design::{class_index, gain_index, switch_indices};
use suspension_models::{Catalogue, Design, AXLES, LOOPS};

#[derive(Debug, thiserror::Error)]
pub enum FrontError {
    #[error(transparent)]
    Settings(#[from] SettingsError),
    #[error(transparent)]
    Eval(#[from] EvalError),
}

/// One hardware/architecture combination: the classes per axle, which loops act.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Combination {
    pub classes: [u8; 2],
    pub loops: [bool; 2],
}

/// The combinations worth optimising: per loop the sensor and the loop come together (one
/// without the other is the cheaper "neither"), no loop without an actuator and no actuator
/// without a loop (both are the passive rig at a higher cost).
pub fn combinations(cat: &Catalogue) -> Vec<Combination> {
    let n = cat.classes() as u8;
    let mut out = vec![Combination { classes: [0, 0], loops: [false, false] }];
    for f in 0..=n {
        for r in 0..=n {
            if f == 0 && r == 0 {
                continue;
            }
            for loops in [[true, false], [false, true], [true, true]] {
                out.push(Combination { classes: [f, r], loops });
            }
        }
    }
    out
}

/// The genes with everything but the combination's active gains pinned (lo = hi).
pub fn restricted_genes(c: Combination, cat: &Catalogue) -> Vec<Gene> {
    let mut g = genes(cat);
    let pin = |g: &mut Gene, v: f64| {
        g.lo = v;
        g.hi = v;
    };
    for a in AXLES {
        pin(&mut g[class_index(a)], c.classes[a as usize] as f64);
    }
    for l in LOOPS {
        let (sensor, switch) = switch_indices(l);
        let on = c.loops[l as usize] as i32 as f64;
        pin(&mut g[sensor], on);
        pin(&mut g[switch], on);
        for a in AXLES {
            if !c.loops[l as usize] || c.classes[a as usize] == 0 {
                let first = gain_index(l, a);
                for gene in &mut g[first..first + 3] {
                    pin(gene, 0.0);
                }
            }
        }
    }
    g
}

/// `--nsga2`: the whole front from one bi-objective run (cost, FV).
/// `progress(generation, designs evaluated so far)` after each generation (0: the initial one).
pub fn nsga2_front(
    s: &Nsga2Settings,
    seed: u64,
    ev: &mut Evaluator,
    cat: &Catalogue,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vec<Point>, FrontError> {
    let genes = genes(cat);
    let mut failure = None;
    let (mut generation, mut designs) = (0, 0);
    let mut evaluate = |xs: &[Vec<f64>]| -> Vec<nsga2::Eval> {
        let f = ev.fv(xs).unwrap_or_else(|e| {
            failure.get_or_insert(e);
            vec![UNSTABLE_FV; xs.len()]
        });
        designs += xs.len();
        progress(generation, designs);
        generation += 1;
        // the cost of what the design really buys (its canonical form)
        xs.iter().zip(f).map(|(x, f)| nsga2::Eval { f: [cat.cost_percent(&canonical(&design_of(x))), f], violation: 0.0 }).collect()
    };
    let passive = vec![Design::default().to_vec().to_vec()];
    let (pop, evs) = nsga2::run(s, &genes, seed, &passive, &mut evaluate);
    if let Some(e) = failure {
        return Err(e.into());
    }
    let point = |(k, (x, e)): (usize, (&Vec<f64>, &nsga2::Eval))| Point {
        point: k + 1,
        cap_percent: e.f[0],
        cost_percent: e.f[0],
        fv: e.f[1],
        nondominated: false,
        design: canonical(&design_of(x)),
        generations: s.generations,
    };
    let mut points: Vec<Point> = pop.iter().zip(&evs).enumerate().map(point).collect();
    mark_front(&mut points);
    points.retain(|p| p.nondominated && p.fv < UNSTABLE_FV);
    points.sort_by(|a, b| a.cost_percent.total_cmp(&b.cost_percent));
    for (k, p) in points.iter_mut().enumerate() {
        p.point = k + 1;
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;
    use suspension_models::{Axle, Loop};

    #[test]
    fn combinations_are_the_46_distinct_architectures() {
        let c = combinations(Catalogue::paper());
        assert_eq!(c.len(), 1 + 15 * 3);
        let mut all: Vec<String> = c.iter().map(|k| format!("{k:?}")).collect();
        all.sort();
        all.dedup();
        assert_eq!(all.len(), 46);
        // a combination with the acceleration loop on the front axle only frees those gains
        let g = restricted_genes(Combination { classes: [2, 0], loops: [false, true] }, Catalogue::paper());
        let free: Vec<usize> = (0..18).filter(|&i| g[i].hi > g[i].lo).collect();
        assert_eq!(free, vec![12, 13, 14]);
        assert_eq!(free[0], gain_index(Loop::Zdd, Axle::Front));
        assert_eq!((g[0].lo, g[3].lo, g[5].lo), (2.0, 1.0, 1.0));
    }
}

//! Mixed-integer genetic algorithm with MATLAB `ga` semantics for integer problems:
//! MI-LXPM (Deep, Singh, Kansal, Mohan 2009: Laplace crossover, power mutation, integer
//! truncation), binary tournament selection, elite count, crossover fraction, and Deb's
//! penalty for constraints (feasible: the objective; infeasible: the worst feasible
//! objective of the population plus the violation).
//!
//! Every generation draws from its own ChaCha8 stream seeded by (seed, generation), so a run
//! resumed from a checkpoint continues exactly as the uninterrupted run would.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaSettings {
    pub population: usize,
    pub elite_count: usize,
    pub crossover_fraction: f64,
    pub max_stall_generations: usize,
    pub function_tolerance: f64,
    pub max_generations: usize,
    /// seconds per run
    pub max_time: f64,
    /// the hybrid step after each cap's GA: the best designs of this many distinct
    /// architectures of the final population have their gains refined by BOBYQA (0: none, the
    /// GA alone)
    pub hybrid: usize,
}

impl Default for GaSettings {
    /// The paper's Table 4 (docs/method.md §7), "unlimited" generations, but for the function
    /// tolerance: the paper's 1e-10 relative over 10 generations is reset by every
    /// micro-improvement of a gain, so a cap whose best no longer moves spent another
    /// 900-1,450 evaluations confirming it; 1e-6 is the smallest change worth a generation
    /// (`--tolerance 1e-10` restores the paper's).
    fn default() -> Self {
        GaSettings {
            population: 200,
            elite_count: 20,
            crossover_fraction: 0.4,
            max_stall_generations: 10,
            function_tolerance: 1e-6,
            max_generations: usize::MAX,
            max_time: 7200.0,
            hybrid: 2,
        }
    }
}

/// A GA setting out of its range, named as in a sweep config file.
#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    #[error("population = {0} must be at least 2")]
    Population(usize),
    #[error("elite_count = {elite} must be below population = {population}")]
    Elite { elite: usize, population: usize },
    #[error("crossover_fraction = {0} must be in 0..1")]
    Crossover(f64),
    #[error("{name} = 0 must be at least 1")]
    Zero { name: &'static str },
    #[error("function_tolerance = {0} must be a number >= 0")]
    Tolerance(f64),
    #[error("max_time = {0} s must be positive")]
    Time(f64),
}

impl GaSettings {
    /// The settings as a person reads them (the report's run table), "unlimited" for no limit.
    pub fn describe(&self) -> String {
        let generations = if self.max_generations == usize::MAX { "unlimited".to_string() } else { self.max_generations.to_string() };
        let hybrid = match self.hybrid {
            0 => "no hybrid step".to_string(),
            n => format!("then BOBYQA on the best {n} architecture(s)"),
        };
        format!(
            "population {}, elites {}, crossover fraction {}, stall generations {}, function tolerance {:e}, generations {generations}, at most {} s per cap, {hybrid}",
            self.population, self.elite_count, self.crossover_fraction, self.max_stall_generations, self.function_tolerance, self.max_time
        )
    }

    pub fn validate(&self) -> Result<(), SettingsError> {
        if self.population < 2 {
            return Err(SettingsError::Population(self.population));
        }
        if self.elite_count >= self.population {
            return Err(SettingsError::Elite { elite: self.elite_count, population: self.population });
        }
        if !(0.0..=1.0).contains(&self.crossover_fraction) {
            return Err(SettingsError::Crossover(self.crossover_fraction));
        }
        for (name, v) in [("max_stall_generations", self.max_stall_generations), ("max_generations", self.max_generations)] {
            if v == 0 {
                return Err(SettingsError::Zero { name });
            }
        }
        if self.function_tolerance.is_nan() || self.function_tolerance < 0.0 {
            return Err(SettingsError::Tolerance(self.function_tolerance));
        }
        if self.max_time.is_nan() || self.max_time <= 0.0 {
            return Err(SettingsError::Time(self.max_time));
        }
        Ok(())
    }
}

/// One gene: bounds and whether it is an integer.
#[derive(Clone, Copy, Debug)]
pub struct Gene {
    pub lo: f64,
    pub hi: f64,
    pub int: bool,
}

/// Objective value and constraint violation (0 when feasible) of each individual.
pub type Score = (f64, f64);

/// The state after a generation: enough to continue the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GaState {
    pub generation: usize,
    pub population: Vec<Vec<f64>>,
    pub scores: Vec<Score>,
    /// best penalised fitness after each generation
    pub best: Vec<f64>,
    pub evaluations: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Stop {
    Stall,
    MaxGenerations,
    MaxTime,
}

/// Deb's penalty fitness (lower is better).
pub fn penalised(scores: &[Score]) -> Vec<f64> {
    let worst = scores.iter().filter(|s| s.1 <= 0.0).map(|s| s.0).fold(f64::NEG_INFINITY, f64::max);
    let worst = if worst.is_finite() { worst } else { 0.0 };
    scores.iter().map(|&(f, v)| if v <= 0.0 { f } else { worst + v }).collect()
}

fn rng_for(seed: u64, generation: usize) -> ChaCha8Rng {
    // splitmix-style mixing so that nearby seeds and generations give unrelated streams
    let mut z = seed ^ (generation as u64).wrapping_mul(0x9E3779B97F4A7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
    ChaCha8Rng::seed_from_u64(z ^ (z >> 31))
}

fn restrict(x: &mut [f64], genes: &[Gene], rng: &mut ChaCha8Rng) {
    for (v, g) in x.iter_mut().zip(genes) {
        *v = v.clamp(g.lo, g.hi);
        if g.int && v.fract() != 0.0 {
            // MI-LXPM truncation: floor or ceil with equal probability
            *v = if rng.gen::<f64>() < 0.5 { v.floor() } else { v.ceil() };
        }
    }
}

/// Laplace crossover (a = 0; b = 0.15 for real, 0.35 for integer genes).
fn laplace(p1: &[f64], p2: &[f64], genes: &[Gene], rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
    let (mut c1, mut c2) = (p1.to_vec(), p2.to_vec());
    for i in 0..genes.len() {
        let b = if genes[i].int { 0.35 } else { 0.15 };
        let u: f64 = rng.gen_range(f64::MIN_POSITIVE..1.0);
        let beta = if rng.gen::<f64>() <= 0.5 { -b * u.ln() } else { b * u.ln() };
        let d = (p1[i] - p2[i]).abs();
        c1[i] = p1[i] + beta * d;
        c2[i] = p2[i] + beta * d;
    }
    (c1, c2)
}

/// Power mutation (index 10 for real, 4 for integer genes). Deep et al.'s rule moves a gene
/// towards its lower bound when t = (x - lo) / (hi - lo) is below a uniform draw, else
/// towards its upper bound; a gene on a bound would then only be moved onto that bound again
/// (t = 0 always draws "down"), so switches, classes 0 and the top class, and gains that a
/// crossover clamped onto a bound could never leave it. Here a gene on its lower bound
/// always moves up and one on its upper bound always moves down (after truncation an integer
/// gene so moves by one with probability 1/2): a converged population can still reach a
/// neighbouring architecture (docs/method.md §7).
fn power_mutation(p: &[f64], genes: &[Gene], rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut c = p.to_vec();
    for i in 0..genes.len() {
        let g = genes[i];
        if g.hi <= g.lo {
            continue;
        }
        let idx = if g.int { 4.0 } else { 10.0 };
        let s = rng.gen::<f64>().powf(idx);
        let t = (p[i] - g.lo) / (g.hi - g.lo);
        let r = rng.gen::<f64>();
        let down = if p[i] <= g.lo {
            false
        } else if p[i] >= g.hi {
            true
        } else {
            t < r
        };
        c[i] = if down { p[i] - s * (p[i] - g.lo) } else { p[i] + s * (g.hi - p[i]) };
    }
    c
}

fn tournament(fit: &[f64], rng: &mut ChaCha8Rng) -> usize {
    let (a, b) = (rng.gen_range(0..fit.len()), rng.gen_range(0..fit.len()));
    if fit[b] < fit[a] {
        b
    } else {
        a
    }
}

/// The initial population: `seeds` first, the rest uniform within the bounds.
pub fn initial(settings: &GaSettings, genes: &[Gene], seeds: &[Vec<f64>], seed: u64) -> Vec<Vec<f64>> {
    let mut rng = rng_for(seed, usize::MAX);
    let mut pop: Vec<Vec<f64>> = seeds.iter().take(settings.population).cloned().collect();
    while pop.len() < settings.population {
        pop.push(
            genes
                .iter()
                .map(|g| if g.int { rng.gen_range(g.lo as i64..=g.hi as i64) as f64 } else { rng.gen_range(g.lo..=g.hi) })
                .collect(),
        );
    }
    pop
}

/// Builds the children of the next generation (elites first, unevaluated children after).
pub fn next_population(settings: &GaSettings, genes: &[Gene], st: &GaState, seed: u64) -> (Vec<Vec<f64>>, Vec<Score>) {
    let mut rng = rng_for(seed, st.generation);
    let fit = penalised(&st.scores);
    let mut order: Vec<usize> = (0..fit.len()).collect();
    order.sort_by(|&a, &b| fit[a].total_cmp(&fit[b]).then(a.cmp(&b)));
    let mut pop: Vec<Vec<f64>> = order[..settings.elite_count].iter().map(|&i| st.population[i].clone()).collect();
    let elite_scores: Vec<Score> = order[..settings.elite_count].iter().map(|&i| st.scores[i]).collect();
    let n_children = settings.population - settings.elite_count;
    let n_cross = (settings.crossover_fraction * n_children as f64).round() as usize;
    while pop.len() < settings.elite_count + n_cross {
        let (a, b) = (tournament(&fit, &mut rng), tournament(&fit, &mut rng));
        let (mut c1, mut c2) = laplace(&st.population[a], &st.population[b], genes, &mut rng);
        restrict(&mut c1, genes, &mut rng);
        restrict(&mut c2, genes, &mut rng);
        pop.push(c1);
        if pop.len() < settings.elite_count + n_cross {
            pop.push(c2);
        }
    }
    while pop.len() < settings.population {
        let a = tournament(&fit, &mut rng);
        let mut c = power_mutation(&st.population[a], genes, &mut rng);
        restrict(&mut c, genes, &mut rng);
        pop.push(c);
    }
    (pop, elite_scores)
}

/// Has the best fitness stopped improving over the last `max_stall_generations`?
pub fn stalled(settings: &GaSettings, best: &[f64]) -> bool {
    let n = settings.max_stall_generations;
    if best.len() <= n {
        return false;
    }
    let (old, now) = (best[best.len() - 1 - n], best[best.len() - 1]);
    old - now <= settings.function_tolerance * now.abs().max(1.0)
}

pub fn best_index(scores: &[Score]) -> usize {
    let fit = penalised(scores);
    (0..fit.len()).min_by(|&a, &b| fit[a].total_cmp(&fit[b]).then(a.cmp(&b))).unwrap()
}

/// Runs the GA from `st` (a fresh or a resumed state). `evaluate` scores a batch;
/// `after` sees each generation (checkpoints, progress) and may stop the run early.
pub fn run(
    settings: &GaSettings,
    genes: &[Gene],
    seed: u64,
    mut st: GaState,
    evaluate: &mut dyn FnMut(&[Vec<f64>]) -> Vec<Score>,
    after: &mut dyn FnMut(&GaState) -> bool,
) -> (GaState, Stop) {
    let t0 = std::time::Instant::now();
    if st.scores.len() != st.population.len() {
        st.scores = evaluate(&st.population);
        st.evaluations += st.population.len();
        let b = penalised(&st.scores)[best_index(&st.scores)];
        st.best.push(b);
        if !after(&st) {
            return (st, Stop::MaxTime);
        }
    }
    loop {
        if stalled(settings, &st.best) {
            return (st, Stop::Stall);
        }
        if st.generation + 1 >= settings.max_generations {
            return (st, Stop::MaxGenerations);
        }
        if t0.elapsed().as_secs_f64() > settings.max_time {
            return (st, Stop::MaxTime);
        }
        let (pop, elite_scores) = next_population(settings, genes, &st, seed);
        let children = &pop[elite_scores.len()..];
        let mut scores = elite_scores;
        scores.extend(evaluate(children));
        st.evaluations += children.len();
        st.population = pop;
        st.scores = scores;
        st.generation += 1;
        let b = penalised(&st.scores)[best_index(&st.scores)];
        st.best.push(b);
        if !after(&st) {
            return (st, Stop::MaxTime);
        }
    }
}

pub fn fresh(population: Vec<Vec<f64>>) -> GaState {
    GaState { generation: 0, population, scores: vec![], best: vec![], evaluations: 0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_settings_read_as_table_4() {
        let d = GaSettings::default().describe();
        assert_eq!(d, "population 200, elites 20, crossover fraction 0.4, stall generations 10, function tolerance 1e-6, generations unlimited, at most 7200 s per cap, then BOBYQA on the best 2 architecture(s)");
        let s = GaSettings { max_generations: 15, ..Default::default() };
        assert!(s.describe().contains("generations 15,"), "{}", s.describe());
    }

    /// Kocis & Grossmann (1988), problem 1 of Deep et al. (2009): min 2x + y subject to
    /// 1.25 - x^2 - y <= 0 and x + y <= 1.6, 0 <= x <= 1.6, y in {0, 1}; optimum f = 2 at
    /// (0.5, 1).
    fn kocis_grossmann(x: &[Vec<f64>]) -> Vec<Score> {
        x.iter()
            .map(|v| {
                let (a, y) = (v[0], v[1]);
                let g1 = (1.25 - a * a - y).max(0.0);
                let g2 = (a + y - 1.6).max(0.0);
                (2.0 * a + y, g1 + g2)
            })
            .collect()
    }

    #[test]
    fn finds_the_known_optimum_of_a_constrained_mixed_integer_problem() {
        let genes = [Gene { lo: 0.0, hi: 1.6, int: false }, Gene { lo: 0.0, hi: 1.0, int: true }];
        let s = GaSettings { population: 60, elite_count: 6, max_stall_generations: 30, ..Default::default() };
        let mut hits = 0;
        for seed in 0..10 {
            let st = fresh(initial(&s, &genes, &[], seed));
            let (st, _) = run(&s, &genes, seed, st, &mut kocis_grossmann, &mut |_| true);
            let i = best_index(&st.scores);
            let (f, v) = st.scores[i];
            if v <= 0.0 && (f - 2.0).abs() < 1e-3 {
                hits += 1;
            }
        }
        assert!(hits >= 9, "optimum found in {hits} of 10 seeds");
    }

    #[test]
    fn same_seed_same_run_and_integers_stay_integers() {
        let genes = [Gene { lo: 0.0, hi: 1.6, int: false }, Gene { lo: 0.0, hi: 3.0, int: true }];
        let s = GaSettings { population: 20, elite_count: 2, max_stall_generations: 5, max_generations: 15, ..Default::default() };
        let go = || run(&s, &genes, 42, fresh(initial(&s, &genes, &[], 42)), &mut kocis_grossmann, &mut |_| true).0;
        let (a, b) = (go(), go());
        assert_eq!(a, b);
        assert!(a.population.iter().all(|x| x[1].fract() == 0.0 && (0.0..=3.0).contains(&x[1])));
    }

    /// A population converged on one architecture (a class gene 0..3 on its lower bound, a
    /// switch off, both identical in every individual) where the neighbouring architectures
    /// are better: crossover of identical parents changes nothing, so only mutation can leave.
    /// Deep et al.'s power mutation never moves a gene off its lower bound, and the GA stayed
    /// on class 0 / switch 0 for ever; it must reach the optimum (class 3, switch on) within 15
    /// generations on every one of 10 seeds.
    #[test]
    fn a_converged_population_reaches_a_better_neighbouring_architecture() {
        let genes = [Gene { lo: 0.0, hi: 3.0, int: true }, Gene { lo: 0.0, hi: 1.0, int: true }, Gene { lo: 0.0, hi: 1.0, int: false }];
        let f =
            |x: &[Vec<f64>]| -> Vec<Score> { x.iter().map(|v| ((3.0 - v[0]) + 2.0 * (1.0 - v[1]) + (v[2] - 0.3).powi(2), 0.0)).collect() };
        let s = GaSettings { population: 30, elite_count: 3, max_stall_generations: 100, max_generations: 16, ..Default::default() };
        for seed in 0..10 {
            let start = fresh(vec![vec![0.0, 0.0, 0.3]; s.population]);
            let (st, _) = run(&s, &genes, seed, start, &mut |x| f(x), &mut |_| true);
            let b = &st.population[best_index(&st.scores)];
            assert_eq!((b[0], b[1]), (3.0, 1.0), "seed {seed}: best after {} generations {b:?}", st.generation);
        }
    }

    /// A continuous gene on either bound leaves it under mutation, and stays within bounds.
    #[test]
    fn mutation_moves_genes_off_their_bounds() {
        let genes = [Gene { lo: 0.0, hi: 2.0, int: false }, Gene { lo: 0.0, hi: 0.01, int: false }];
        let mut rng = rng_for(7, 0);
        let (mut up, mut down) = (0, 0);
        for _ in 0..1000 {
            let c = power_mutation(&[0.0, 0.01], &genes, &mut rng);
            up += (c[0] > 0.0) as usize;
            down += (c[1] < 0.01) as usize;
            assert!((0.0..=2.0).contains(&c[0]) && (0.0..=0.01).contains(&c[1]));
        }
        assert!(up > 950 && down > 950, "moved off the lower bound {up} times, off the upper {down} of 1000");
    }

    #[test]
    fn deb_penalty_ranks_feasible_first() {
        let p = penalised(&[(5.0, 0.0), (1.0, 0.5), (7.0, 0.0)]);
        assert_eq!(p, vec![5.0, 7.5, 7.0]);
    }
}

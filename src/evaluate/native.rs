//! The closed loop written directly in Rust, no FMI: the reference equations of
//! `docs/surrogate_plant.md`. It is the test oracle of the FMU path and its speed baseline.

use super::kernel::{Kernel, Observed};
use super::lanes::LANES;
use super::{diverged, Accum, EvalError, Evaluate, LoopError, Metrics, Trace};
use std::sync::{Arc, Mutex};
use suspension_models::controller::{pid_sample, saturate, PidState};
use suspension_models::linalg::DiscreteLti;
use suspension_models::{Catalogue, Design, PlantSpec, RoadParams};

/// The discretised plant, the road disturbance and the loop settings, prepared once and
/// reused for any number of designs.
pub struct NativeLoop {
    lti: DiscreteLti,
    /// the same plant, its size fixed at compile time where it can be
    kernel: Kernel,
    /// indices (in the plant's state vector) of the states the loop keeps, see [`observed_states`]
    pub kept: Vec<usize>,
    feedthrough: bool,
    pub ts: f64,
    pub delay: usize,
    pub samples: usize,
    /// road disturbance per sample, the four corners side by side (shared: see [`disturbance`])
    d: Arc<[[f64; 4]]>,
    /// samples by which the plant sees the disturbance late (0: the reference equations;
    /// 1: what a Jacobi step order does to the default system)
    pub d_lag: usize,
    /// false: efforts pass unsaturated (the linear loop, for stability checks)
    pub saturation: bool,
    /// output limit of actuator class 0..=n [Nm] (the catalogue's)
    limits: Vec<f64>,
    /// false: every sample is simulated, the rest before the road too (for the benchmark)
    pub skip_rest: bool,
    /// the first sample with a disturbance that is not zero (`samples` if none)
    road_from: usize,
}

/// The road's disturbance per sample, synthesised once per process for each road: a
/// synthesis (every harmonic over every sample) took about a quarter of a second, and every
/// worker thread and every front point's recorded run builds a loop. The lock is held while
/// synthesising, so workers starting together wait for one synthesis instead of each doing it.
fn disturbance(road: &RoadParams, samples: usize) -> Result<Arc<[[f64; 4]]>, LoopError> {
    type Memo = Vec<(RoadParams, usize, Arc<[[f64; 4]]>)>;
    static MEMO: Mutex<Memo> = Mutex::new(Vec::new());
    let mut memo = MEMO.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((.., d)) = memo.iter().find(|(r, n, _)| r == road && *n == samples) {
        return Ok(d.clone());
    }
    let dc = road.disturbance(suspension_models::ROAD_SEED0_CSV, samples)?;
    let d: Arc<[[f64; 4]]> = (0..samples).map(|k| [dc[0][k], dc[1][k], dc[2][k], dc[3][k]]).collect();
    if memo.len() >= 8 {
        memo.remove(0);
    }
    memo.push((road.clone(), samples, d.clone()));
    Ok(d)
}

/// Output limits of classes 0..=n.
fn limits(cat: &Catalogue) -> Vec<f64> {
    (0..=cat.classes()).map(|c| cat.limit(c as u8)).collect()
}

/// The states that output rows `rows` observe: those their C rows touch, closed under Ad.
/// For the surrogate that is the heave block (the pitch block never reaches z or zddot).
pub fn observed_states(ad: &[f64], c: &[f64], n: usize, rows: &[usize]) -> Vec<usize> {
    let mut keep = vec![false; n];
    for &r in rows {
        for j in 0..n {
            keep[j] |= c[r * n + j] != 0.0;
        }
    }
    let mut grew = true;
    while grew {
        grew = false;
        for i in 0..n {
            for j in 0..n {
                if keep[i] && ad[i * n + j] != 0.0 && !keep[j] {
                    keep[j] = true;
                    grew = true;
                }
            }
        }
    }
    (0..n).filter(|&i| keep[i]).collect()
}

/// The plant as the closed loop drives it: sampled by ZOH at `ts` (row-major `ad`, `bd`),
/// `c` and `d` as given, and the rows of its outputs z and zddot.
pub struct Sampled {
    pub ad: Vec<f64>,
    pub bd: Vec<f64>,
    pub c: Vec<f64>,
    pub d: Vec<f64>,
    pub n: usize,
    pub m: usize,
    /// rows of z and zddot in C and D
    pub rows: [usize; 2],
}

/// Refuses a plant without outputs z and zddot or without the loop's 4 inputs.
pub fn sampled(plant: &PlantSpec, ts: f64) -> Result<Sampled, LoopError> {
    // the loop computes in the controller's units, whatever units the plant file is in
    let plant = &plant.in_loop_units()?;
    let outputs = plant.outputs();
    let find = |name: &'static str| {
        outputs.iter().position(|o| o == name).ok_or_else(|| LoopError::NoOutput { name, outputs: outputs.join(", ") })
    };
    let rows = [find("z")?, find("zddot")?];
    if plant.m() != 4 {
        return Err(LoopError::Inputs(plant.m()));
    }
    let flat = |m: &[Vec<f64>]| m.iter().flatten().copied().collect::<Vec<f64>>();
    let (n, m) = (plant.n(), plant.m());
    let (ad, bd) = suspension_models::linalg::zoh(&flat(&plant.a), &flat(&plant.b), n, m, ts);
    Ok(Sampled { ad, bd, c: flat(&plant.c), d: flat(&plant.d), n, m, rows })
}

/// Rows `rs` and columns `cs` of a row-major matrix with `cols` columns.
pub fn pick(src: &[f64], cols: usize, rs: &[usize], cs: &[usize]) -> Vec<f64> {
    rs.iter().flat_map(|&r| cs.iter().map(move |&k| src[r * cols + k])).collect()
}

/// The observed part of the discrete system, which halves the work per step for the
/// surrogate. Outputs come back in `rows` order.
fn observed(s: &Sampled) -> (DiscreteLti, Vec<usize>) {
    use suspension_models::linalg::Sparse;
    let Sampled { ad, bd, c, d, n, m, rows } = s;
    let (n, m, rows) = (*n, *m, &rows[..]);
    let idx = observed_states(ad, c, n, rows);
    let all_u: Vec<usize> = (0..m).collect();
    let k = idx.len();
    let lti = DiscreteLti {
        ad: Sparse::from_dense(&pick(ad, n, &idx, &idx), k, k),
        bd: Sparse::from_dense(&pick(bd, m, &idx, &all_u), k, m),
        c: Sparse::from_dense(&pick(c, n, rows, &idx), rows.len(), k),
        d: Sparse::from_dense(&pick(d, m, rows, &all_u), rows.len(), m),
    };
    (lti, idx)
}

/// `i % len` for `i < 2 len`, without a division.
#[inline]
pub(super) fn wrap(i: usize, len: usize) -> usize {
    if i >= len {
        i - len
    } else {
        i
    }
}

/// A control law on the sample grid: from the measured z [mm] and zddot [mm/s^2] (and, for
/// idealised state feedback, the plant's observed state `x`) to the front and rear efforts
/// before saturation. `applied` then reports the saturated efforts the plant received at
/// this sample, for laws that track them (an estimator).
pub trait Law {
    fn effort(&mut self, z: f64, zddot: f64, x: &[f64]) -> (f64, f64);
    fn applied(&mut self, _f: (f64, f64)) {}
    /// Is the effort exactly zero, its state unchanged, while z, zddot and x are zero? Then
    /// a run may start where the road does.
    fn rests_at_zero(&self) -> bool {
        false
    }
}

/// The architecture's PID loops (the controller FMU's law).
pub struct PidLaw<'a> {
    design: &'a Design,
    ts: f64,
    state: PidState,
}

impl Law for PidLaw<'_> {
    #[inline]
    fn effort(&mut self, z: f64, zddot: f64, _x: &[f64]) -> (f64, f64) {
        let (f, next) = pid_sample(self.design, self.ts, &self.state, z, zddot);
        self.state = next;
        f
    }

    /// A zero error adds nothing to the integral and its difference is zero.
    fn rests_at_zero(&self) -> bool {
        true
    }
}

impl NativeLoop {
    pub fn new(plant: &PlantSpec, road: &RoadParams, delay: usize) -> Result<NativeLoop, LoopError> {
        let s = sampled(plant, road.ts)?;
        let feedthrough = s.d.iter().any(|&x| x != 0.0);
        let (lti, kept) = observed(&s);

        if delay == 0 && feedthrough {
            return Err(LoopError::AlgebraicLoop);
        }
        let samples = road.window_samples();
        let d = disturbance(road, samples)?;
        let road_from = d.iter().position(|d| d.iter().any(|&v| v != 0.0)).unwrap_or(samples);
        let limits = limits(Catalogue::paper());
        Ok(NativeLoop {
            kernel: Kernel::new(&lti),
            lti,
            kept,
            feedthrough,
            ts: road.ts,
            delay,
            samples,
            d,
            d_lag: 0,
            saturation: true,
            limits,
            skip_rest: true,
            road_from,
        })
    }

    /// The loop on `plant` and the default road with a catalogue's actuators and delay; its
    /// sample period must be the road's (the native loop runs at one rate).
    pub fn with_catalogue(plant: &PlantSpec, cat: &Catalogue) -> Result<NativeLoop, LoopError> {
        let road = RoadParams::default();
        if cat.sample_period != road.ts {
            return Err(LoopError::Rate { catalogue: cat.sample_period, road: road.ts });
        }
        let mut lp = NativeLoop::new(plant, &road, cat.delay_samples)?;
        lp.use_catalogue(cat);
        Ok(lp)
    }

    /// The catalogue's actuator limits from now on (its delay and rate are the caller's).
    pub fn use_catalogue(&mut self, cat: &Catalogue) {
        self.limits = limits(cat);
    }

    /// The default system: surrogate plant, default road, 2 samples of delay.
    pub fn default_system() -> NativeLoop {
        NativeLoop::new(&PlantSpec::surrogate(), &RoadParams::default(), 2).expect("default system")
    }

    /// Runs one design; `record` keeps every series (otherwise only zddot).
    pub fn run(&self, design: &Design, record: bool) -> Trace {
        let mut law = PidLaw { design, ts: self.ts, state: PidState::default() };
        self.run_law(&mut law, (design.i_act_f, design.i_act_r), record)
    }

    /// The first sample at which the plant's input is not zero (the road's, seen `d_lag` late).
    pub(super) fn first_input(&self) -> usize {
        (self.road_from + self.d_lag).min(self.samples)
    }

    /// The disturbance the plant sees at sample k (the road's, `d_lag` samples late).
    #[inline(always)]
    pub(super) fn lagged_disturbance(&self, k: usize) -> [f64; 4] {
        if k >= self.d_lag {
            self.d[k - self.d_lag]
        } else {
            [0.0; 4]
        }
    }

    /// Output limit of actuator class `c` [Nm] (0 beyond the catalogue).
    #[inline(always)]
    pub(super) fn limit(&self, c: u8) -> f64 {
        self.limits.get(c as usize).copied().unwrap_or(0.0)
    }

    /// Can designs run four at a time in SIMD lanes? The PID law on a plant of a fixed-size
    /// kernel without feedthrough, saturated (what the sweep evaluates).
    fn lanes_apply(&self) -> bool {
        #[cfg(target_arch = "x86_64")]
        let avx = std::is_x86_feature_detected!("avx");
        #[cfg(not(target_arch = "x86_64"))]
        let avx = false;
        avx && !matches!(self.kernel, Kernel::General) && !self.feedthrough && self.saturation
    }

    /// Up to four designs in one pass (lanes), or one by one where lanes do not apply.
    pub fn run_many(&self, designs: &[Design]) -> Vec<Metrics> {
        if !self.lanes_apply() || designs.len() < 2 {
            return designs.iter().map(|d| self.run(d, false).metrics).collect();
        }
        let mut out = Vec::with_capacity(designs.len());
        for chunk in designs.chunks(LANES) {
            // a short chunk fills its lanes with copies of its last design
            let four: [Design; LANES] = std::array::from_fn(|l| chunk[l.min(chunk.len() - 1)]);
            let m = match &self.kernel {
                Kernel::K2(k) => self.run_lanes(k, &four),
                Kernel::K4(k) => self.run_lanes(k, &four),
                Kernel::K6(k) => self.run_lanes(k, &four),
                Kernel::K8(k) => self.run_lanes(k, &four),
                Kernel::General => None,
            };
            match m {
                Some(m) => out.extend_from_slice(&m[..chunk.len()]),
                None => out.extend(chunk.iter().map(|d| self.run(d, false).metrics)),
            }
        }
        out
    }

    /// The road disturbance [Nm] at sample k, corners fr, fl, rr, rl.
    pub fn disturbance(&self, k: usize) -> [f64; 4] {
        self.d[k]
    }

    /// Runs any control law with actuator classes `classes` (front, rear).
    pub fn run_law<L: Law>(&self, law: &mut L, classes: (u8, u8), record: bool) -> Trace {
        match &self.kernel {
            Kernel::K2(k) => self.run_on(k, law, classes, record),
            Kernel::K4(k) => self.run_on(k, law, classes, record),
            Kernel::K6(k) => self.run_on(k, law, classes, record),
            Kernel::K8(k) => self.run_on(k, law, classes, record),
            Kernel::General => self.run_on(&self.lti, law, classes, record),
        }
    }

    fn run_on<P: Observed, L: Law>(&self, plant: &P, law: &mut L, classes: (u8, u8), record: bool) -> Trace {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX, checked just above
            return unsafe { self.run_avx(plant, law, classes, record) };
        }
        self.run_loop(plant, law, classes, record)
    }

    /// The loop compiled for AVX: the column products 4 rows at a time (no FMA, so the
    /// roundings and the results are those of the plain build).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn run_avx<P: Observed, L: Law>(&self, plant: &P, law: &mut L, classes: (u8, u8), record: bool) -> Trace {
        self.run_loop(plant, law, classes, record)
    }

    #[inline(always)]
    fn run_loop<P: Observed, L: Law>(&self, plant: &P, law: &mut L, classes: (u8, u8), record: bool) -> Trace {
        let mut x = plant.zero();
        let mut xn = plant.zero();
        let mut u = [0.0; 4];
        // ring buffer of the efforts: f[k - j] at (head + j) % len
        let len = self.delay + 1;
        let mut hist = vec![(0.0, 0.0); len];
        let mut head = 0;
        let mut tr = Trace { ts: self.ts, ..Default::default() };
        let mut acc = Accum::default();
        // from rest, with a law that rests at zero, every sample before the plant feels the
        // road is exactly zero and adds exactly 0.0 to every sum: the metrics are bit for bit
        // those of the whole run (the default road rests for its first 5 of 30 s)
        let start = if self.skip_rest && !record && law.rests_at_zero() { self.first_input() } else { 0 };
        let limits = (self.limit(classes.0), self.limit(classes.1));
        for k in start..self.samples {
            // D u is added below once u is known (zero for the default plant)
            let mut y = plant.output(&x);
            let dk = self.lagged_disturbance(k);
            // with delay >= 1 the effort applied now is known before this sample's PID
            let apply = |f: (f64, f64), u: &mut [f64; 4]| {
                let (sf, sr) = if self.saturation { (saturate(f.0, limits.0), saturate(f.1, limits.1)) } else { f };
                *u = [sf + dk[0], sf + dk[1], sr + dk[2], sr + dk[3]];
                (sf, sr)
            };
            if self.feedthrough {
                apply(hist[wrap(head + self.delay - 1, len)], &mut u);
                self.lti.d.apply(&u, &mut y, true);
            }
            let f = law.effort(y[0], y[1], x.as_ref());
            head = if head == 0 { len - 1 } else { head - 1 };
            hist[head] = f;
            let (sf, sr) = apply(hist[wrap(head + self.delay, len)], &mut u);
            law.applied((sf, sr));
            let a = y[1];
            acc.add(a, &u, &dk);
            if record {
                tr.push(y[0], a, &u, &dk, (sf, sr));
            }
            if diverged(a) {
                tr.unstable_at = Some(k);
                break;
            }
            plant.step(&x, &u, &mut xn);
            std::mem::swap(&mut x, &mut xn);
        }
        tr.metrics = acc.metrics(self.samples, tr.unstable_at.is_some());
        tr
    }
}

impl Evaluate for NativeLoop {
    fn evaluate(&mut self, design: &Design) -> Result<Metrics, EvalError> {
        Ok(self.run(design, false).metrics)
    }

    fn lanes(&self) -> usize {
        if self.lanes_apply() {
            LANES
        } else {
            1
        }
    }

    fn evaluate_many(&mut self, designs: &[Design]) -> Vec<Result<Metrics, EvalError>> {
        self.run_many(designs).into_iter().map(Ok).collect()
    }
}

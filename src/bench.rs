//! `codesign bench`: one closed-loop evaluation (30 s at 1 kHz) on the native path (one
//! design, and four in one pass of SIMD lanes) and through the FMUs (FMI 2.0, FMI 3.0),
//! measured side by side in one run (interleaved rounds, medians), the FMI calls of an
//! evaluation alone (empty gets), and pool throughput with 1 and 2 threads (alternated
//! batches).

use crate::evaluate::fmu::FmuLoop;
use crate::evaluate::native::NativeLoop;
use crate::evaluate::pool::{Factory, Pool, PoolError};
use crate::evaluate::Batch as _;
use crate::evaluate::{EvalError, Evaluate, LoopError};
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;
use suspension_models::Design;

/// Designs the bench cycles through: passive, acceleration loop, position loop, both.
pub fn designs() -> Vec<Design> {
    vec![
        Design::default(),
        Design {
            i_act_f: 1,
            i_act_r: 1,
            b_sen_zdd: true,
            b_cl_zdd: true,
            kp_zdd_f: 0.02,
            kp_zdd_r: 0.02,
            ki_zdd_f: 0.001,
            ki_zdd_r: 0.001,
            ..Default::default()
        },
        Design {
            i_act_f: 2,
            i_act_r: 2,
            b_sen_z: true,
            b_cl_z: true,
            kp_z_f: 0.5,
            kp_z_r: 0.4,
            kd_z_f: 0.005,
            kd_z_r: 0.004,
            ..Default::default()
        },
        Design {
            i_act_f: 3,
            i_act_r: 2,
            b_sen_z: true,
            b_sen_zdd: true,
            b_cl_z: true,
            b_cl_zdd: true,
            kp_z_f: 1.0,
            ki_z_f: 0.01,
            kd_z_f: 0.002,
            kp_z_r: 0.8,
            kp_zdd_f: 0.03,
            ki_zdd_f: 0.005,
            kd_zdd_f: 1e-5,
            kp_zdd_r: 0.01,
            ki_zdd_r: 0.002,
            ..Default::default()
        },
    ]
}

/// Why the benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Loop(#[from] LoopError),
    #[error(transparent)]
    Eval(#[from] EvalError),
    #[error(transparent)]
    Pool(#[from] PoolError),
    #[error(transparent)]
    Fmi(#[from] fmi_master::FmiError),
}

/// The middle value (the upper of the two middle ones); NaN for none.
pub(crate) fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s.get(s.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Evaluations of one path in a row per round: the first warms the caches and branch
/// predictors the other paths used in between (as in the GA, where a worker runs one path);
/// the others are timed.
const BURST: usize = 3;

/// Alternated batches per thread count.
const POOL_ROUNDS: usize = 9;

fn time_us(e: &mut dyn Evaluate, d: &Design, into: &mut Vec<f64>) -> Result<(), EvalError> {
    for i in 0..BURST {
        let t = Instant::now();
        e.evaluate(d)?;
        if i > 0 {
            into.push(t.elapsed().as_secs_f64() * 1e6);
        }
    }
    Ok(())
}

/// Medians of one evaluation [us] on each path, and what the FMI calls alone cost.
struct Single {
    native: f64,
    fmi2: f64,
    fmi3: f64,
    /// the `against` build's FMU path, FMI 2.0
    other: Option<f64>,
    calls_alone: f64,
    calls_per_step: usize,
    samples: usize,
    replayed: Vec<String>,
    /// the native path simulating the road's initial rest too
    native_full: f64,
    /// the native path, the bench's four designs in one pass of SIMD lanes, per design
    lanes: f64,
}

/// Every path's evaluation in interleaved rounds.
fn single(fmu_dir: &Path, rounds: usize, against: Option<&Path>, progress: Progress) -> Result<Single, BenchError> {
    let designs = designs();
    let mut native = NativeLoop::default_system();
    let mut full = NativeLoop::default_system();
    full.skip_rest = false;
    let (mut c2, mut c3) = (FmuLoop::default_system(fmu_dir, 2)?, FmuLoop::default_system(fmu_dir, 3)?);
    let mut other = against.map(|d| FmuLoop::default_system(d, 2)).transpose()?;
    // warm-up: caches (ZOH, road) and page faults
    for e in [&mut native as &mut dyn Evaluate, &mut full, &mut c2, &mut c3] {
        e.evaluate(&designs[0])?;
    }
    if let Some(o) = other.as_mut() {
        o.evaluate(&designs[0])?;
    }
    // the calls alone: as many empty gets as an evaluation makes calls
    let calls = c2.system().calls_per_step();
    let samples = c2.system().samples();
    let (mut tn, mut t2, mut t3, mut to, mut tf, mut tw) = (vec![], vec![], vec![], vec![], vec![], vec![]);
    let mut tl = vec![];
    for r in 0..rounds {
        let d = &designs[r % designs.len()];
        time_us(&mut native, d, &mut tn)?;
        for i in 0..BURST {
            let t = Instant::now();
            std::hint::black_box(native.run_many(&designs));
            if i > 0 {
                tl.push(t.elapsed().as_secs_f64() * 1e6 / designs.len() as f64);
            }
        }
        time_us(&mut full, d, &mut tw)?;
        time_us(&mut c2, d, &mut t2)?;
        time_us(&mut c3, d, &mut t3)?;
        if let Some(o) = other.as_mut() {
            time_us(o, d, &mut to)?;
        }
        let t = Instant::now();
        for _ in 0..calls * samples {
            c2.system_mut().empty_call(0)?;
        }
        tf.push(t.elapsed().as_secs_f64() * 1e6);
        progress("round", r + 1, rounds);
    }
    let replayed = c2.system().replayed().into_iter().map(String::from).collect();
    let other = other.map(|_| median(&to));
    Ok(Single {
        native: median(&tn),
        native_full: median(&tw),
        lanes: median(&tl),
        fmi2: median(&t2),
        fmi3: median(&t3),
        other,
        calls_alone: median(&tf),
        calls_per_step: calls,
        samples,
        replayed,
    })
}

/// A pool's throughput with 1 and with 2 threads on one path.
struct PoolRate {
    /// evaluations per second, median over the rounds
    per_s: [f64; 2],
    /// 2 threads / 1 thread per round (adjacent batches): median, lowest, highest
    ratio: [f64; 3],
    batch: usize,
}

/// Both pools stay alive and their batches alternate: a slow spell of this shared machine
/// hits both thread counts rather than one. A batch takes about a quarter of a second (a
/// shorter one made the ratio swing with every hiccup of the machine).
fn pools(factory: Factory, batch_len: usize, phase: &'static str, progress: Progress) -> Result<PoolRate, BenchError> {
    let designs = designs();
    let batch: Vec<Design> = (0..batch_len).map(|i| designs[i % designs.len()]).collect();
    let mut pools = vec![];
    for threads in [1, 2] {
        let pool = Pool::new(threads, factory.clone())?;
        pool.map(&batch[..threads]); // warm-up: each worker's caches (road recording, ZOH)
        pools.push(pool);
    }
    let mut per_s = [vec![], vec![]];
    for round in 0..POOL_ROUNDS {
        progress(phase, round, POOL_ROUNDS);
        for (pool, out) in pools.iter().zip(per_s.iter_mut()) {
            let t = Instant::now();
            for r in pool.map(&batch) {
                r?;
            }
            out.push(batch.len() as f64 / t.elapsed().as_secs_f64());
        }
    }
    progress(phase, POOL_ROUNDS, POOL_ROUNDS);
    let ratios: Vec<f64> = per_s[1].iter().zip(&per_s[0]).map(|(b, a)| b / a).collect();
    let (lo, hi) = ratios.iter().fold((f64::INFINITY, 0.0f64), |(l, h), r| (l.min(*r), h.max(*r)));
    Ok(PoolRate { per_s: [median(&per_s[0]), median(&per_s[1])], ratio: [median(&ratios), lo, hi], batch: batch.len() })
}

/// What the bench reports as it goes: (phase, done, of).
pub type Progress<'a> = &'a mut dyn FnMut(&'static str, usize, usize);

/// `against`: another FMU folder (another build of the FMUs) timed in the same rounds, FMI 2.0.
/// `progress` is told each round; it must leave stdout alone between its phases.
pub fn run(fmu_dir: &Path, rounds: usize, against: Option<&Path>, progress: Progress) -> Result<(), BenchError> {
    let s = single(fmu_dir, rounds, against, progress)?;
    println!(
        "one evaluation (30 s at 1 kHz, 30,000 steps), median of {rounds} interleaved rounds ({} timed of {BURST} in a row each):",
        BURST - 1
    );
    println!("  native path      {:>10.1} us", s.native);
    println!(
        "  native, every sample {:>6.1} us   ({:.2} x native: the road's rest simulated too)",
        s.native_full,
        s.native_full / s.native
    );
    println!(
        "  native, in lanes {:>10.1} us   per design, the {} bench designs in one pass ({:.2} x faster than one by one)",
        s.lanes,
        designs().len(),
        s.native / s.lanes
    );
    println!("  FMU path FMI 2.0 {:>10.1} us   ({:.2} x native)", s.fmi2, s.fmi2 / s.native);
    println!("  FMU path FMI 3.0 {:>10.1} us   ({:.2} x native)", s.fmi3, s.fmi3 / s.native);
    let calls = s.calls_per_step * s.samples;
    let replayed = if s.replayed.is_empty() { "nothing".to_string() } else { s.replayed.join(", ") };
    println!(
        "  FMI calls alone  {:>10.1} us   ({} calls per step x {} steps, each an empty fmi2GetReal: {:.1} ns; replayed: {replayed})",
        s.calls_alone,
        s.calls_per_step,
        s.samples,
        s.calls_alone * 1e3 / calls as f64
    );
    if let (Some(dir), Some(o)) = (against, s.other) {
        println!("  FMU path FMI 2.0 of {} {o:>10.1} us   ({:.2} x {})", dir.display(), o / s.fmi2, fmu_dir.display());
    }
    let native: Factory = Arc::new(|_| Ok(Box::new(NativeLoop::default_system()) as Box<dyn Evaluate>));
    let dir = fmu_dir.to_path_buf();
    let fmu: Factory = Arc::new(move |_| Ok(Box::new(FmuLoop::default_system(&dir, 2)?) as Box<dyn Evaluate>));
    // batches of about a quarter of a second on one thread
    let per_batch = |us: f64| ((0.25e6 / us).round() as usize).clamp(8, 2000) & !1;
    let rates = [
        ("native path", pools(native, per_batch(s.native), "pool batch pair, native", progress)?),
        ("FMU path FMI 2.0", pools(fmu, per_batch(s.fmi2), "pool batch pair, FMU path", progress)?),
    ];
    for (path, r) in &rates {
        println!(
            "  pool, {path}: 1 thread {:.1}/s, 2 threads {:.1}/s: 2/1 = {:.2} (rounds {:.2}-{:.2}; {POOL_ROUNDS} alternated batches of {})",
            r.per_s[0], r.per_s[1], r.ratio[0], r.ratio[1], r.ratio[2], r.batch
        );
    }
    println!(
        "bench: native_us={:.1} lanes_us={:.1} fmi2_us={:.1} fmi3_us={:.1} fmi2_over_native={:.2} fmi3_over_fmi2={:.2} pool_native_2_over_1={:.2} pool_fmu_2_over_1={:.2}",
        s.native,
        s.lanes,
        s.fmi2,
        s.fmi3,
        s.fmi2 / s.native,
        s.fmi3 / s.fmi2,
        rates[0].1.ratio[0],
        rates[1].1.ratio[0]
    );
    Ok(())
}

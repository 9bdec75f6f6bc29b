//! `codesign bench`: one closed-loop evaluation (30 s at 1 kHz) on the native path and
//! through the FMUs (FMI 2.0, FMI 3.0), measured side by side in one run (interleaved
//! rounds, medians), the FMI calls of an evaluation alone (empty gets), and pool throughput
//! with 1 and 2 threads (alternated batches).

use crate::evaluate::fmu::FmuLoop;
use crate::evaluate::native::NativeLoop;
use crate::evaluate::pool::{Factory, Pool, PoolError};
use crate::evaluate::{EvalError, Evaluate, LoopError};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use suspension_models::Design;

/// Designs the bench cycles through: passive, acceleration loop, position loop, both.
pub fn designs() -> Vec<Design> {
    vec![
        Design::default(),
        Design { i_act_f: 1, i_act_r: 1, b_sen_zdd: true, b_cl_zdd: true, kp_zdd_f: 0.02, kp_zdd_r: 0.02, ki_zdd_f: 0.001, ki_zdd_r: 0.001, ..Default::default() },
        Design { i_act_f: 2, i_act_r: 2, b_sen_z: true, b_cl_z: true, kp_z_f: 0.5, kp_z_r: 0.4, kd_z_f: 0.005, kd_z_r: 0.004, ..Default::default() },
        Design {
            i_act_f: 3, i_act_r: 2, b_sen_z: true, b_sen_zdd: true, b_cl_z: true, b_cl_zdd: true,
            kp_z_f: 1.0, ki_z_f: 0.01, kd_z_f: 0.002, kp_z_r: 0.8, kp_zdd_f: 0.03, ki_zdd_f: 0.005, kd_zdd_f: 1e-5, kp_zdd_r: 0.01, ki_zdd_r: 0.002,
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

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

/// Evaluations of one path in a row per round: the first warms the caches and branch
/// predictors the other paths used in between (as in the GA, where a worker runs one path);
/// the others are timed.
const BURST: usize = 3;

/// Alternated batches per thread count.
const POOL_ROUNDS: usize = 5;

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

/// `against`: another FMU folder (another build of the FMUs) timed in the same rounds, FMI 2.0.
pub fn run(fmu_dir: &PathBuf, rounds: usize, against: Option<&Path>) -> Result<(), BenchError> {
    let designs = designs();
    let mut native = NativeLoop::default_system();
    let (mut c2, mut c3) = (FmuLoop::default_system(fmu_dir, 2)?, FmuLoop::default_system(fmu_dir, 3)?);
    let mut other = against.map(|d| FmuLoop::default_system(d, 2)).transpose()?;
    // warm-up: caches (ZOH, road) and page faults
    for e in [&mut native as &mut dyn Evaluate, &mut c2, &mut c3] {
        e.evaluate(&designs[0])?;
    }
    if let Some(o) = other.as_mut() {
        o.evaluate(&designs[0])?;
    }
    // the calls alone: as many empty gets as an evaluation makes calls
    let calls = c2.system().calls_per_step();
    let samples = c2.system().samples();
    let (mut tn, mut t2, mut t3, mut to, mut tf) = (vec![], vec![], vec![], vec![], vec![]);
    for r in 0..rounds {
        let d = &designs[r % designs.len()];
        time_us(&mut native, d, &mut tn)?;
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
    }
    let (n_us, f2_us, f3_us, floor_us) = (median(tn), median(t2), median(t3), median(tf));
    println!("one evaluation (30 s at 1 kHz, 30,000 steps), median of {rounds} interleaved rounds ({} timed of {BURST} in a row each):", BURST - 1);
    println!("  native path      {n_us:>10.1} us");
    println!("  FMU path FMI 2.0 {f2_us:>10.1} us   ({:.2} x native)", f2_us / n_us);
    println!("  FMU path FMI 3.0 {f3_us:>10.1} us   ({:.2} x native)", f3_us / n_us);
    let replayed = c2.system().replayed();
    println!(
        "  FMI calls alone  {floor_us:>10.1} us   ({calls} calls per step x {} steps, each an empty fmi2GetReal: {:.1} ns; replayed: {})",
        samples,
        floor_us * 1e3 / (calls * samples) as f64,
        if replayed.is_empty() { "nothing".to_string() } else { replayed.join(", ") }
    );
    if let Some(dir) = against {
        let o_us = median(to);
        println!("  FMU path FMI 2.0 of {} {o_us:>10.1} us   ({:.2} x {})", dir.display(), o_us / f2_us, fmu_dir.display());
    }

    // both pools alive, their batches alternated: a slow spell of this shared machine hits
    // both thread counts rather than one
    let batch: Vec<Design> = (0..2 * rounds.max(4)).map(|i| designs[i % designs.len()]).collect();
    let pools = [1, 2]
        .map(|threads| {
            let dir = fmu_dir.clone();
            let factory: Factory = Arc::new(move |_| Ok(Box::new(FmuLoop::default_system(&dir, 2)?) as Box<dyn Evaluate>));
            let pool = Pool::new(threads, factory)?;
            pool.map(&batch[..threads]); // warm-up: each worker's road recording
            Ok::<_, BenchError>(pool)
        });
    let pools: Vec<Pool> = pools.into_iter().collect::<Result<_, _>>()?;
    let mut per_s = [vec![], vec![]];
    for _ in 0..POOL_ROUNDS {
        for (pool, out) in pools.iter().zip(per_s.iter_mut()) {
            let t = Instant::now();
            for r in pool.map(&batch) {
                r?;
            }
            out.push(batch.len() as f64 / t.elapsed().as_secs_f64());
        }
    }
    let rate: Vec<f64> = per_s.into_iter().map(median).collect();
    for (threads, r) in [1, 2].iter().zip(&rate) {
        println!("  pool, {threads} thread(s), FMI 2.0: {r:>8.1} evaluations/s (median of {POOL_ROUNDS} alternated batches of {})", batch.len());
    }
    let speedup = rate[1] / rate[0];
    println!(
        "bench: native_us={n_us:.1} fmi2_us={f2_us:.1} fmi3_us={f3_us:.1} fmi2_over_native={:.2} speedup_2_threads={speedup:.2}",
        f2_us / n_us
    );
    Ok(())
}

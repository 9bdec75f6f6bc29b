//! Parallel evaluation: worker threads that each keep their own evaluator (for the FMU path:
//! their own FMU instances, reset between evaluations) for the pool's whole life. Results come
//! back by index, so the same designs give the same answers whatever the thread count.

use super::{EvalError, Evaluate, LoopError, Metrics};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};
use suspension_models::Design;

/// Builds worker `i`'s evaluator.
pub type Factory = Arc<dyn Fn(usize) -> Result<Box<dyn Evaluate>, LoopError> + Send + Sync>;

type Job = (usize, Design, Sender<(usize, Result<Metrics, EvalError>)>);

/// A worker that could not start.
#[derive(Debug, thiserror::Error)]
pub enum PoolError {
    #[error("worker {worker}: {source}")]
    Worker { worker: usize, source: LoopError },
    #[error("a worker thread died while starting")]
    Died,
    #[error("cannot start worker thread {worker}: {source}")]
    Spawn { worker: usize, source: std::io::Error },
}

pub struct Pool {
    jobs: Option<Sender<Job>>,
    workers: Vec<std::thread::JoinHandle<()>>,
    pub threads: usize,
}

impl Pool {
    /// Starts `threads` workers, each building its evaluator with `factory(worker index)`.
    pub fn new(threads: usize, factory: Factory) -> Result<Pool, PoolError> {
        let threads = threads.max(1);
        let (tx, rx) = channel::<Job>();
        let rx = Arc::new(Mutex::new(rx));
        let (ready_tx, ready_rx) = channel::<Result<(), PoolError>>();
        let mut workers = vec![];
        for w in 0..threads {
            let (rx, factory, ready) = (rx.clone(), factory.clone(), ready_tx.clone());
            let spawned = std::thread::Builder::new().name(format!("evaluate-{w}")).spawn(move || worker(w, rx, factory, ready));
            workers.push(spawned.map_err(|source| PoolError::Spawn { worker: w, source })?);
        }
        for _ in 0..threads {
            ready_rx.recv().map_err(|_| PoolError::Died)??;
        }
        Ok(Pool { jobs: Some(tx), workers, threads })
    }
}

impl super::Batch for Pool {
    fn map(&self, designs: &[Design]) -> Vec<Result<Metrics, EvalError>> {
        let (tx, rx) = channel();
        let mut out: Vec<Result<Metrics, EvalError>> = (0..designs.len()).map(|_| Err(EvalError::WorkerDied(0))).collect();
        let Some(jobs) = self.jobs.as_ref() else { return out };
        for (i, d) in designs.iter().enumerate() {
            if jobs.send((i, *d, tx.clone())).is_err() {
                break;
            }
        }
        drop(tx);
        for (i, r) in rx {
            out[i] = r;
        }
        out
    }

    fn describe(&self) -> String {
        format!("{} thread(s)", self.threads)
    }

    fn width(&self) -> usize {
        self.threads
    }
}

fn worker(w: usize, rx: Arc<Mutex<Receiver<Job>>>, factory: Factory, ready: Sender<Result<(), PoolError>>) {
    let mut eval = match factory(w) {
        Ok(e) => {
            let _ = ready.send(Ok(()));
            e
        }
        Err(source) => {
            let _ = ready.send(Err(PoolError::Worker { worker: w, source }));
            return;
        }
    };
    let lanes = eval.lanes().max(1);
    loop {
        // one job, waiting for it, then as many more as the evaluator runs in one pass, if
        // they are already queued (the native loop's SIMD lanes)
        let mut batch: Vec<Job> = vec![];
        {
            let rx = rx.lock().unwrap_or_else(|e| e.into_inner());
            let Ok(first) = rx.recv() else { return };
            batch.push(first);
            while batch.len() < lanes {
                match rx.try_recv() {
                    Ok(j) => batch.push(j),
                    Err(_) => break,
                }
            }
        }
        let designs: Vec<Design> = batch.iter().map(|(_, d, _)| *d).collect();
        let results = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| eval.evaluate_many(&designs))).unwrap_or_else(|p| {
            let msg = p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned());
            let e = EvalError::Panicked(msg.unwrap_or_else(|| "unknown panic".into()));
            designs.iter().map(|_| Err(e.clone())).collect()
        });
        for ((i, _, back), r) in batch.into_iter().zip(results) {
            let _ = back.send((i, r));
        }
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        self.jobs.take();
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

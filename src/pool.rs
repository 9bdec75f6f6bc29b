//! Parallel evaluation: worker threads that each keep their own evaluator (for the FMU path:
//! their own FMU instances, reset between evaluations) for the pool's whole life. Results come
//! back by index, so the same designs give the same answers whatever the thread count.

use crate::native::Metrics;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};
use suspension_models::Design;

/// One closed-loop evaluator (native or FMU path), owned by one worker.
pub trait Evaluate: Send {
    fn evaluate(&mut self, design: &Design) -> Result<Metrics, String>;
}

impl Evaluate for crate::native::NativeLoop {
    fn evaluate(&mut self, design: &Design) -> Result<Metrics, String> {
        Ok(self.run(design, false).metrics)
    }
}

impl Evaluate for crate::cosim::System {
    fn evaluate(&mut self, design: &Design) -> Result<Metrics, String> {
        self.run(design, false).map(|t| t.metrics).map_err(|e| e.to_string())
    }
}

pub type Factory = Arc<dyn Fn(usize) -> Result<Box<dyn Evaluate>, String> + Send + Sync>;

type Job = (usize, Design, Sender<(usize, Result<Metrics, String>)>);

pub struct Pool {
    jobs: Option<Sender<Job>>,
    workers: Vec<std::thread::JoinHandle<()>>,
    pub threads: usize,
}

impl Pool {
    /// Starts `threads` workers, each building its evaluator with `factory(worker index)`.
    pub fn new(threads: usize, factory: Factory) -> Result<Pool, String> {
        let threads = threads.max(1);
        let (tx, rx) = channel::<Job>();
        let rx = Arc::new(Mutex::new(rx));
        let (ready_tx, ready_rx) = channel::<Result<(), String>>();
        let mut workers = vec![];
        for w in 0..threads {
            let (rx, factory, ready) = (rx.clone(), factory.clone(), ready_tx.clone());
            workers.push(std::thread::spawn(move || worker(w, rx, factory, ready)));
        }
        for _ in 0..threads {
            ready_rx.recv().map_err(|_| "a worker thread died while starting".to_string())??;
        }
        Ok(Pool { jobs: Some(tx), workers, threads })
    }

    /// Evaluates every design; `out[i]` belongs to `designs[i]`.
    pub fn map(&self, designs: &[Design]) -> Vec<Result<Metrics, String>> {
        let (tx, rx) = channel();
        let jobs = self.jobs.as_ref().expect("pool is running");
        for (i, d) in designs.iter().enumerate() {
            jobs.send((i, *d, tx.clone())).expect("workers are alive");
        }
        drop(tx);
        let mut out: Vec<Result<Metrics, String>> = (0..designs.len()).map(|_| Err("not evaluated (a worker died)".to_string())).collect();
        for (i, r) in rx {
            out[i] = r;
        }
        out
    }
}

fn worker(w: usize, rx: Arc<Mutex<Receiver<Job>>>, factory: Factory, ready: Sender<Result<(), String>>) {
    let mut eval = match factory(w) {
        Ok(e) => {
            let _ = ready.send(Ok(()));
            e
        }
        Err(e) => {
            let _ = ready.send(Err(format!("worker {w}: {e}")));
            return;
        }
    };
    loop {
        let job = rx.lock().unwrap_or_else(|e| e.into_inner()).recv();
        let Ok((i, d, back)) = job else { return };
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| eval.evaluate(&d)))
            .unwrap_or_else(|_| Err("the evaluation panicked".into()));
        let _ = back.send((i, r));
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

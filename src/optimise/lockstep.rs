//! Several sequential optimisers run at once, their evaluation requests gathered into one
//! batch per round. A model-based solver such as BOBYQA asks for one point at a time and
//! waits for its value; a level's architectures are independent problems, so each solver
//! runs on its own thread and blocks in its objective while the driver collects exactly one
//! request (or its end) from every solver still running, evaluates them together on the
//! backend (threads, worker processes, MPI ranks) and answers. Every solver sees the same
//! values in the same order whatever the backend, so the results do not depend on how the
//! batches were spread.

use std::sync::mpsc;

/// What a solver's thread sends: a point to evaluate, or its result.
enum Message<T> {
    Ask(usize, Vec<f64>),
    Done(usize, T),
}

/// An objective handed to a solver: one point in, its value out.
pub type Objective<'a> = dyn FnMut(&[f64]) -> f64 + 'a;

/// A solver: runs to its end, calling the objective as often as it needs.
pub type Solver<'a, T> = Box<dyn FnOnce(&mut Objective) -> T + Send + 'a>;

/// Runs every solver to its end; `evaluate` scores each round's points (in solver order) and
/// `done` sees each result as it arrives (for checkpoints and progress). Returns the results in
/// solver order. When `evaluate` answers with fewer values than asked (it failed), every
/// solver still running gets NaN from then on, which BOBYQA treats as the worst value and
/// ends on without further calls that cost anything.
pub fn run<'a, T: Send + 'a>(
    solvers: Vec<Solver<'a, T>>,
    evaluate: &mut dyn FnMut(&[Vec<f64>]) -> Vec<f64>,
    done: &mut dyn FnMut(usize, &T),
) -> Vec<T> {
    let n = solvers.len();
    let mut results: Vec<Option<T>> = (0..n).map(|_| None).collect();
    std::thread::scope(|scope| {
        let (ask_tx, ask_rx) = mpsc::channel::<Message<T>>();
        let mut replies = Vec::with_capacity(n);
        for (i, solver) in solvers.into_iter().enumerate() {
            let (reply_tx, reply_rx) = mpsc::channel::<f64>();
            replies.push(Some(reply_tx));
            let ask = ask_tx.clone();
            scope.spawn(move || {
                let mut objective = |x: &[f64]| -> f64 {
                    if ask.send(Message::Ask(i, x.to_vec())).is_err() {
                        return f64::NAN;
                    }
                    reply_rx.recv().unwrap_or(f64::NAN)
                };
                let r = solver(&mut objective);
                // the driver outlives every solver thread: a send cannot fail before it ends
                let _ = ask.send(Message::Done(i, r));
            });
        }
        drop(ask_tx);
        let mut live = n;
        let mut failed = false;
        while live > 0 {
            // every live solver sends exactly one message per round, then waits
            let mut asks: Vec<(usize, Vec<f64>)> = vec![];
            for _ in 0..live {
                match ask_rx.recv() {
                    Ok(Message::Ask(i, x)) => asks.push((i, x)),
                    Ok(Message::Done(i, r)) => {
                        done(i, &r);
                        results[i] = Some(r);
                        replies[i] = None;
                    }
                    // every sender gone: the remaining solvers panicked (scope re-raises it)
                    Err(_) => return,
                }
            }
            live = asks.len();
            if asks.is_empty() {
                break;
            }
            asks.sort_by_key(|a| a.0);
            let values = if failed { vec![] } else { evaluate(&asks.iter().map(|a| a.1.clone()).collect::<Vec<_>>()) };
            failed |= values.len() != asks.len();
            for (k, (i, _)) in asks.iter().enumerate() {
                let v = if failed { f64::NAN } else { values[k] };
                if let Some(tx) = &replies[*i] {
                    let _ = tx.send(v);
                }
            }
        }
    });
    results.into_iter().map(|r| r.expect("every solver ended with a result")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each solver asks for its own sequence of points; the batches hold one point of every
    /// live solver, and every solver gets back exactly its own values.
    #[test]
    fn each_round_batches_one_point_per_live_solver() {
        let solvers: Vec<Solver<Vec<f64>>> = (1..=3usize)
            .map(|k| Box::new(move |f: &mut Objective| (0..k).map(|j| f(&[k as f64, j as f64])).collect::<Vec<f64>>()) as Solver<Vec<f64>>)
            .collect();
        let mut sizes = vec![];
        let mut finished = vec![];
        let r = run(
            solvers,
            &mut |xs| {
                sizes.push(xs.len());
                xs.iter().map(|x| 10.0 * x[0] + x[1]).collect()
            },
            &mut |i, _| finished.push(i),
        );
        assert_eq!(r, vec![vec![10.0], vec![20.0, 21.0], vec![30.0, 31.0, 32.0]]);
        assert_eq!(sizes, vec![3, 2, 1]);
        finished.sort();
        assert_eq!(finished, vec![0, 1, 2]);
    }

    #[test]
    fn a_failed_evaluation_answers_nan_to_every_solver_from_then_on() {
        let solvers: Vec<Solver<Vec<f64>>> =
            (0..2).map(|_| Box::new(|f: &mut Objective| (0..3).map(|j| f(&[j as f64])).collect()) as Solver<Vec<f64>>).collect();
        let mut calls = 0;
        let r = run(
            solvers,
            &mut |xs| {
                calls += 1;
                if calls == 1 {
                    xs.iter().map(|x| x[0]).collect()
                } else {
                    vec![]
                }
            },
            &mut |_, _| {},
        );
        assert_eq!(calls, 2);
        for v in r {
            assert_eq!(v[0], 0.0);
            assert!(v[1].is_nan() && v[2].is_nan());
        }
    }
}

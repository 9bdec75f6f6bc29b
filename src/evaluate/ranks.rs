//! Evaluations on MPI ranks (`mpirun -n N codesign pareto ...`, built with `--features mpi`):
//! rank 0 runs the GA, checkpoints and writes every output; ranks 1..N-1 evaluate, each through
//! its own thread pool (so its own FMU instances, in process or in worker processes). Every
//! rank runs the same command line and builds the same evaluation path from it; only designs
//! and answers cross the wire.
//!
//! Work is handed out dynamically: a batch is as many designs as the rank has threads, and a
//! rank holds at most [`DEPTH`] batches, so a rank that meets slow designs (unstable ones, a
//! slow plant) simply gets fewer; batches go round the ranks, each idle one its first before
//! any its second. Answers come back in the isolated workers' line format
//! (numbers as the hex of their bits) and are put back by index, so the table is bit-identical
//! to one process's.
//!
//! Messages (tags): HELLO, worker -> 0: "ready THREADS" or "error MESSAGE"; PING, both ways, a
//! batch-sized message echoed to measure latency; WORK, 0 -> worker: f64s [batch id, then 18
//! values per design]; RESULT, worker -> 0: "batch ID COMPUTE_SECONDS_HEX" then one answer
//! line per design; STOP, 0 -> worker, empty. Waiting polls with short sleeps instead of MPI's
//! blocking receive, which busy-waits in Open MPI and would take a core from the evaluating
//! ranks on a machine with fewer cores than ranks.

use std::fmt::Write as _;

/// Batches a rank holds at once: one being evaluated, one waiting (hides the round trip).
pub const DEPTH: usize = 2;

/// What rank 0 measured of one batch.
#[derive(Clone, Debug, PartialEq)]
pub struct BatchRecord {
    pub rank: usize,
    pub designs: usize,
    /// the evaluating rank's time inside its pool
    pub compute_s: f64,
    /// from rank 0's send to its receipt of the answer (includes waiting behind the rank's
    /// other batch)
    pub round_trip_s: f64,
    /// rank 0's own time for the batch: encoding, sending, decoding
    pub handling_s: f64,
    pub bytes_out: usize,
    pub bytes_in: usize,
}

/// The messages of a run over MPI, written to OUT/mpi_batches.csv and OUT/mpi_maps.csv and
/// read by `scripts/mpi_model.py` for the scaling model.
#[derive(Clone, Debug, Default)]
pub struct Traffic {
    /// threads per evaluating rank (rank r at index r - 1)
    pub threads: Vec<usize>,
    /// median round trip of a one-design message per evaluating rank [s], with polling
    pub ping_s: Vec<f64>,
    pub batches: Vec<BatchRecord>,
    /// per map call (one generation's new designs): (designs, wall seconds)
    pub maps: Vec<(usize, f64)>,
}

impl Traffic {
    pub fn batches_csv(&self) -> String {
        let mut s = "batch,rank,designs,compute_s,round_trip_s,handling_s,bytes_out,bytes_in\n".to_string();
        for (i, b) in self.batches.iter().enumerate() {
            let _ = writeln!(
                s,
                "{i},{},{},{:.6e},{:.6e},{:.6e},{},{}",
                b.rank, b.designs, b.compute_s, b.round_trip_s, b.handling_s, b.bytes_out, b.bytes_in
            );
        }
        s
    }

    pub fn maps_csv(&self) -> String {
        let mut s = "map,designs,wall_s\n".to_string();
        for (i, (n, t)) in self.maps.iter().enumerate() {
            let _ = writeln!(s, "{i},{n},{t:.6e}");
        }
        s
    }

    /// One line: ranks, batches, mean compute per design, handling and latency.
    pub fn summary(&self) -> String {
        let n = self.batches.len().max(1) as f64;
        let designs: usize = self.batches.iter().map(|b| b.designs).sum();
        let compute: f64 = self.batches.iter().map(|b| b.compute_s).sum();
        let handling: f64 = self.batches.iter().map(|b| b.handling_s).sum();
        let bytes: usize = self.batches.iter().map(|b| b.bytes_out + b.bytes_in).sum();
        let ping = crate::bench::median(&self.ping_s);
        format!(
            "MPI: {} evaluating rank(s) ({} thread(s) in all), {} batches: {:.3} ms compute per design, \
             {:.1} us handling and {:.0} bytes per batch on rank 0, {:.1} us round trip of a one-design message",
            self.threads.len(),
            self.threads.iter().sum::<usize>(),
            self.batches.len(),
            1e3 * compute / designs.max(1) as f64,
            1e6 * handling / n,
            bytes as f64 / n,
            1e6 * ping
        )
    }
}

/// Why a run over MPI cannot go on.
#[derive(Debug, thiserror::Error)]
pub enum RanksError {
    #[error("MPI rank {rank} could not set up its evaluations: {message}")]
    Worker { rank: usize, message: String },
    #[error("MPI rank {rank} sent a message this program cannot read ({what}): are all ranks the same codesign build?")]
    Protocol { rank: usize, what: String },
    #[error(
        "started by an MPI launcher with {size} ranks, but this codesign was built without MPI: \
         build it with `cargo build --release --features mpi` (needs Open MPI's libopenmpi-dev), or run it without mpirun"
    )]
    NotBuilt { size: usize },
    #[error("MPI could not be initialised (MPI_Init failed, or it already ran in this process)")]
    Init,
    #[error("over MPI only `pareto` and `validate` run; run `{0}` without mpirun")]
    Command(String),
    #[error("this process already handed its MPI ranks to one evaluator")]
    Taken,
}

/// (rank, size) of the job this process was started in, from the launcher's environment
/// (Open MPI's mpirun, MPICH's Hydra or Slurm's PMI); None when not started by one.
pub fn launched() -> Option<(usize, usize)> {
    [("OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE"), ("PMI_RANK", "PMI_SIZE")].iter().find_map(|(r, s)| {
        let get = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<usize>().ok());
        Some((get(r)?, get(s)?))
    })
}

#[cfg(feature = "mpi")]
pub use imp::{connect, init, serve, Cluster, Ranks};

/// Under a launcher with more than one rank but without MPI built in: the error to stop with.
#[cfg(not(feature = "mpi"))]
pub fn init() -> Result<Option<()>, RanksError> {
    match launched() {
        Some((_, size)) if size > 1 => Err(RanksError::NotBuilt { size }),
        _ => Ok(None),
    }
}

/// This process's rank when it runs over MPI with more than one rank.
pub fn rank() -> Option<usize> {
    #[cfg(feature = "mpi")]
    {
        imp::ROLE.get().map(|r| r.0)
    }
    #[cfg(not(feature = "mpi"))]
    {
        None
    }
}

#[cfg(feature = "mpi")]
mod imp {
    use super::{BatchRecord, RanksError, Traffic, DEPTH};
    use crate::evaluate::isolated::{answer_line, hex, parse_answer, unhex};
    use crate::evaluate::{Batch, EvalError, Metrics};
    use mpi::point_to_point::{Destination, MatchedReceiveVec, Message, Source, Status};
    use mpi::topology::{Communicator, SimpleCommunicator};
    use mpi::Tag;
    use std::cell::RefCell;
    use std::collections::HashMap;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::OnceLock;
    use std::time::{Duration, Instant};
    use suspension_models::Design;

    const HELLO: Tag = 1;
    const PING: Tag = 2;
    const WORK: Tag = 3;
    const RESULT: Tag = 4;
    const STOP: Tag = 5;
    const PINGS: usize = 20;

    /// (rank, size), set once by [`init`].
    pub(super) static ROLE: OnceLock<(usize, usize)> = OnceLock::new();
    static STOPPED: AtomicBool = AtomicBool::new(false);
    static TAKEN: AtomicBool = AtomicBool::new(false);

    /// MPI for this process's life; on rank 0 its end tells every other rank to stop, so no
    /// rank is left waiting whatever way rank 0's command ended.
    pub struct Cluster {
        _universe: mpi::environment::Universe,
        pub rank: usize,
        pub size: usize,
    }

    /// MPI, when this process was started by a launcher with more than one rank.
    pub fn init() -> Result<Option<Cluster>, RanksError> {
        if !matches!(super::launched(), Some((_, s)) if s > 1) {
            return Ok(None);
        }
        let universe = mpi::initialize().ok_or(RanksError::Init)?;
        let w = universe.world();
        let (rank, size) = (w.rank() as usize, w.size() as usize);
        let _ = ROLE.set((rank, size));
        Ok(Some(Cluster { _universe: universe, rank, size }))
    }

    impl Drop for Cluster {
        fn drop(&mut self) {
            if self.rank == 0 {
                stop_all();
            }
        }
    }

    fn stop_all() {
        if STOPPED.swap(true, Ordering::SeqCst) {
            return;
        }
        let w = SimpleCommunicator::world();
        for r in 1..w.size() {
            w.process_at_rank(r).send_with_tag(&[0u8; 0][..], STOP);
        }
    }

    /// Waits for what `probe` finds: yielding at first, then sleeping 50 us, and after 5 ms
    /// 0.5 ms (a rank waiting on a slow plant's evaluations takes next to no CPU from it).
    fn poll<T>(mut probe: impl FnMut() -> Option<T>) -> T {
        let t0 = Instant::now();
        for i in 0u32.. {
            if let Some(x) = probe() {
                return x;
            }
            if i < 200 {
                std::thread::yield_now();
            } else if t0.elapsed() < Duration::from_millis(5) {
                std::thread::sleep(Duration::from_micros(50));
            } else {
                std::thread::sleep(Duration::from_micros(500));
            }
        }
        unreachable!("the loop above only ends by returning")
    }

    fn receive_bytes(m: Message, st: Status) -> Vec<u8> {
        (m, st).matched_receive_vec::<u8>().0
    }

    /// Rank 0's evaluator: hands batches to the other ranks and collects their answers.
    pub struct Ranks {
        world: SimpleCommunicator,
        threads: Vec<usize>,
        next_id: RefCell<u64>,
        traffic: RefCell<Traffic>,
    }

    /// Rank 0: waits for every other rank's HELLO (its pool built, or why not) and measures
    /// the round trip to each.
    pub fn connect() -> Result<Ranks, RanksError> {
        if TAKEN.swap(true, Ordering::SeqCst) {
            return Err(RanksError::Taken);
        }
        let world = SimpleCommunicator::world();
        let n = world.size() as usize;
        let mut threads = vec![0; n - 1];
        let mut failed = None;
        for _ in 1..n {
            let (m, st) = poll(|| world.any_process().immediate_matched_probe_with_tag(HELLO));
            let rank = st.source_rank() as usize;
            let text = String::from_utf8_lossy(&receive_bytes(m, st)).into_owned();
            match text.strip_prefix("ready ").and_then(|t| t.parse::<usize>().ok()) {
                Some(t) => threads[rank - 1] = t.max(1),
                None => {
                    let message = text.strip_prefix("error ").unwrap_or(&text).to_string();
                    failed.get_or_insert(RanksError::Worker { rank, message });
                }
            }
        }
        if let Some(e) = failed {
            stop_all();
            return Err(e);
        }
        let ping_s = (1..n).map(|r| ping(&world, r as i32)).collect();
        let traffic = Traffic { threads: threads.clone(), ping_s, ..Default::default() };
        Ok(Ranks { world, threads, next_id: RefCell::new(0), traffic: RefCell::new(traffic) })
    }

    /// Median round trip of a one-design WORK-sized message to `rank` and back.
    fn ping(world: &SimpleCommunicator, rank: i32) -> f64 {
        let msg = [0.0f64; 19];
        let p = world.process_at_rank(rank);
        let mut t: Vec<f64> = (0..PINGS)
            .map(|_| {
                let t0 = Instant::now();
                p.send_with_tag(&msg[..], PING);
                let _ = poll(|| p.immediate_matched_probe_with_tag(PING)).matched_receive_vec::<f64>();
                t0.elapsed().as_secs_f64()
            })
            .collect();
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    }

    struct Sent {
        rank: usize,
        first: usize,
        len: usize,
        at: Instant,
        bytes: usize,
        handling: f64,
    }

    impl Ranks {
        /// Sends designs[first..first+len] to evaluating rank `i` (0-based) as one batch.
        fn send(&self, i: usize, designs: &[Design], first: usize, len: usize) -> (u64, Sent) {
            let t0 = Instant::now();
            let id = {
                let mut n = self.next_id.borrow_mut();
                *n += 1;
                *n
            };
            let mut buf = Vec::with_capacity(1 + 18 * len);
            buf.push(id as f64);
            for d in &designs[first..first + len] {
                buf.extend(d.to_vec());
            }
            self.world.process_at_rank(i as i32 + 1).send_with_tag(&buf[..], WORK);
            let sent = Sent { rank: i + 1, first, len, at: Instant::now(), bytes: 8 * buf.len(), handling: t0.elapsed().as_secs_f64() };
            (id, sent)
        }

        /// Decodes an answer into `out`; the batch's id and compute time.
        fn take(
            &self,
            bytes: &[u8],
            st: Status,
            sent: &mut HashMap<u64, Sent>,
            out: &mut [Option<Result<Metrics, EvalError>>],
        ) -> Result<(Sent, f64), RanksError> {
            let rank = st.source_rank() as usize;
            let bad = |what: &str| RanksError::Protocol { rank, what: what.into() };
            let text = std::str::from_utf8(bytes).map_err(|_| bad("not UTF-8"))?;
            let mut lines = text.lines();
            let head: Vec<&str> = lines.next().unwrap_or("").split_whitespace().collect();
            let (id, compute) = match head[..] {
                ["batch", id, c] => (id.parse::<u64>().map_err(|_| bad("batch id"))?, unhex(c).ok_or_else(|| bad("compute time"))?),
                _ => return Err(bad("no batch header")),
            };
            let s = sent.remove(&id).ok_or_else(|| bad("an unknown batch"))?;
            let answers: Vec<&str> = lines.collect();
            if answers.len() != s.len {
                return Err(bad(&format!("{} answers for {} designs", answers.len(), s.len)));
            }
            for (k, l) in answers.into_iter().enumerate() {
                out[s.first + k] = Some(parse_answer(l));
            }
            Ok((s, compute))
        }

        fn try_map(&self, designs: &[Design]) -> Result<Vec<Result<Metrics, EvalError>>, RanksError> {
            let t_map = Instant::now();
            let n = designs.len();
            let mut out: Vec<Option<Result<Metrics, EvalError>>> = (0..n).map(|_| None).collect();
            let (mut next, mut done) = (0, 0);
            let mut held = vec![0usize; self.threads.len()];
            let mut sent = HashMap::new();
            while done < n {
                // every idle rank its first batch before any rank its second: filling rank 1 to
                // DEPTH first left a small map (n <= 2 ranks) on half the ranks
                for depth in 0..DEPTH {
                    for (i, &t) in self.threads.iter().enumerate() {
                        if held[i] == depth && next < n {
                            let len = t.min(n - next);
                            let (id, s) = self.send(i, designs, next, len);
                            sent.insert(id, s);
                            held[i] += 1;
                            next += len;
                        }
                    }
                }
                let (m, st) = poll(|| self.world.any_process().immediate_matched_probe_with_tag(RESULT));
                let bytes = receive_bytes(m, st);
                let t0 = Instant::now();
                let (s, compute_s) = self.take(&bytes, st, &mut sent, &mut out)?;
                held[s.rank - 1] -= 1;
                done += s.len;
                self.traffic.borrow_mut().batches.push(BatchRecord {
                    rank: s.rank,
                    designs: s.len,
                    compute_s,
                    round_trip_s: s.at.elapsed().as_secs_f64(),
                    handling_s: s.handling + t0.elapsed().as_secs_f64(),
                    bytes_out: s.bytes,
                    bytes_in: bytes.len(),
                });
            }
            self.traffic.borrow_mut().maps.push((n, t_map.elapsed().as_secs_f64()));
            Ok(out.into_iter().map(|o| o.expect("every design answered")).collect())
        }
    }

    impl Batch for Ranks {
        fn map(&self, designs: &[Design]) -> Vec<Result<Metrics, EvalError>> {
            match self.try_map(designs) {
                Ok(v) => v,
                // only a mismatched build gets here: every design fails with the reason
                Err(e) => designs.iter().map(|_| Err(EvalError::Crashed(e.to_string()))).collect(),
            }
        }

        fn traffic(&self) -> Option<Traffic> {
            Some(self.traffic.borrow().clone())
        }

        fn describe(&self) -> String {
            let t: Vec<String> = self.threads.iter().map(usize::to_string).collect();
            format!("{} MPI ranks evaluating with {} thread(s), rank 0 running the optimiser", self.threads.len(), t.join("+"))
        }

        fn width(&self) -> usize {
            self.threads.iter().sum()
        }
    }

    impl Drop for Ranks {
        fn drop(&mut self) {
            stop_all();
        }
    }

    /// A worker rank: says whether its pool started, then evaluates batches until STOP.
    pub fn serve<B: Batch, E: std::fmt::Display>(work: Result<B, E>, threads: usize) -> Result<(), RanksError> {
        let world = SimpleCommunicator::world();
        let root = world.process_at_rank(0);
        let hello = match &work {
            Ok(_) => format!("ready {threads}"),
            Err(e) => format!("error {}", e.to_string().replace('\n', " ")),
        };
        root.send_with_tag(hello.as_bytes(), HELLO);
        loop {
            let (m, st) = poll(|| root.immediate_matched_probe());
            match (st.tag(), &work) {
                (STOP, _) => {
                    receive_bytes(m, st);
                    return Ok(());
                }
                (PING, _) => {
                    let (v, _) = (m, st).matched_receive_vec::<f64>();
                    root.send_with_tag(&v[..], PING);
                }
                (WORK, Ok(b)) => {
                    let (v, _) = (m, st).matched_receive_vec::<f64>();
                    let designs: Vec<Design> =
                        v[1..].chunks_exact(18).map(|c| Design::from_vec(c.try_into().expect("chunks of 18"))).collect();
                    let t0 = Instant::now();
                    let r = b.map(&designs);
                    let mut text = format!("batch {} {}\n", v[0] as u64, hex(t0.elapsed().as_secs_f64()));
                    for x in &r {
                        text.push_str(&answer_line(x));
                        text.push('\n');
                    }
                    root.send_with_tag(text.as_bytes(), RESULT);
                }
                (tag, _) => {
                    receive_bytes(m, st);
                    return Err(RanksError::Protocol { rank: 0, what: format!("tag {tag}") });
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn traffic_files_list_every_batch_and_the_summary_averages_them() {
        let b = |rank, designs, compute_s| BatchRecord {
            rank,
            designs,
            compute_s,
            round_trip_s: compute_s + 1e-4,
            handling_s: 2e-5,
            bytes_out: 160,
            bytes_in: 70,
        };
        let t = Traffic {
            threads: vec![1, 2],
            ping_s: vec![3e-6, 1e-5, 5e-6],
            batches: vec![b(1, 1, 2.0), b(2, 2, 5.0)],
            maps: vec![(3, 5.1)],
        };
        let csv = t.batches_csv();
        assert_eq!(csv.lines().count(), 3);
        assert!(csv.lines().nth(2).unwrap().starts_with("1,2,2,5.000000e0,"), "{csv}");
        assert_eq!(t.maps_csv(), "map,designs,wall_s\n0,3,5.100000e0\n");
        let s = t.summary();
        // 7 s of compute for 3 designs; 20 us handling and 230 bytes per batch; median ping 5 us
        assert!(s.contains("2 evaluating rank(s) (3 thread(s) in all), 2 batches: 2333.333 ms compute per design"), "{s}");
        assert!(s.contains("20.0 us handling and 230 bytes") && s.contains("5.0 us round trip"), "{s}");
    }
}

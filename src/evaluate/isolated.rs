//! Evaluations in worker processes: an [`Evaluate`] whose FMU instances live in a child
//! process (`codesign worker`), so that an FMU that segfaults, aborts or never returns costs
//! one evaluation, not the sweep. The thread pool drives these as it drives in-process
//! evaluators (one child per pool thread); a child that dies or misses the watchdog is killed,
//! its evaluation fails with the cause, and the next evaluation starts a fresh child.
//!
//! Protocol, one line each way per message, numbers as the hex of their bits (exact):
//! the parent sends the system as JSON, the child answers `ready` or `error MESSAGE`; then per
//! evaluation the parent sends the 18 design values and the child answers
//! `ok FV PEAK EFFORT UNSTABLE` or `error MESSAGE`.

use super::fmu::FmuLoop;
use super::{EvalError, Evaluate, LoopError, Metrics};
use fmi_master::SystemSpec;
use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use suspension_models::Design;

/// How worker processes are started and watched.
#[derive(Clone, Debug)]
pub struct Isolation {
    /// the `codesign` executable (its hidden `worker` command serves evaluations)
    pub exe: PathBuf,
    /// an evaluation that takes longer fails and its worker is killed
    pub timeout: Duration,
}

/// Lines of a child's stderr kept for the error that reports its death.
const STDERR_LINES: usize = 5;

struct Worker {
    child: Child,
    stdin: ChildStdin,
    lines: Receiver<String>,
    stderr: Arc<Mutex<VecDeque<String>>>,
}

/// One worker process, restarted after a crash.
pub struct Isolated {
    iso: Isolation,
    spec: String,
    worker: Option<Worker>,
}

pub(crate) fn hex(x: f64) -> String {
    format!("{:x}", x.to_bits())
}

pub(crate) fn unhex(s: &str) -> Option<f64> {
    u64::from_str_radix(s, 16).ok().map(f64::from_bits)
}

/// A signal's name ("signal" for one a crash or a stop seldom is).
pub fn signal_name(sig: i32) -> &'static str {
    match sig {
        libc::SIGSEGV => "SIGSEGV",
        libc::SIGABRT => "SIGABRT",
        libc::SIGBUS => "SIGBUS",
        libc::SIGFPE => "SIGFPE",
        libc::SIGILL => "SIGILL",
        libc::SIGKILL => "SIGKILL",
        libc::SIGTERM => "SIGTERM",
        _ => "signal",
    }
}

/// How a child ended, in words: "killed by signal 11 (SIGSEGV)", "exited with code 3", and
/// for 128 + a signal, the code a crash report ends with, the signal named.
fn ended(status: std::process::ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.code(), status.signal()) {
        (Some(c), _) if (129..160).contains(&c) => format!("exited with code {c} (128 + {}, {})", c - 128, signal_name(c - 128)),
        (Some(c), _) => format!("exited with code {c}"),
        (None, Some(sig)) => format!("killed by signal {sig} ({})", signal_name(sig)),
        (None, None) => "ended".into(),
    }
}

impl Isolated {
    /// Starts a worker for `spec` and waits until it has built its system.
    pub fn new(iso: Isolation, spec: &SystemSpec) -> Result<Isolated, LoopError> {
        // the child resolves no relative paths: every FMU by its full path
        let mut spec = spec.clone();
        for i in 0..spec.components.len() {
            spec.components[i].fmu = spec.fmu_path(&spec.components[i]);
        }
        spec.base = PathBuf::new();
        let text = serde_json::to_string(&spec).expect("a system serialises");
        let mut me = Isolated { iso, spec: text, worker: None };
        me.start().map_err(LoopError::Worker)?;
        Ok(me)
    }

    fn start(&mut self) -> Result<(), String> {
        use fmi_master::import::archive::{max_extracted, max_model_description};
        // the worker opens the FMUs again: with this process's limits
        let mut child = Command::new(&self.iso.exe)
            .args(["--max-extract-mb", &(max_extracted() >> 20).to_string()])
            .args(["--max-model-description-mb", &(max_model_description() >> 20).to_string()])
            .arg("worker")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| format!("cannot start {} worker: {e}", self.iso.exe.display()))?;
        let (stdin, stdout, stderr) = (child.stdin.take(), child.stdout.take(), child.stderr.take());
        let (Some(mut stdin), Some(stdout), Some(err)) = (stdin, stdout, stderr) else { return Err("the worker has no pipes".into()) };
        let (tx, lines) = channel();
        std::thread::spawn(move || {
            for l in BufReader::new(stdout).lines().map_while(Result::ok) {
                if tx.send(l).is_err() {
                    break;
                }
            }
        });
        let kept = Arc::new(Mutex::new(VecDeque::new()));
        let sink = kept.clone();
        std::thread::spawn(move || {
            for l in BufReader::new(err).lines().map_while(Result::ok) {
                let mut q = sink.lock().unwrap_or_else(|e| e.into_inner());
                if q.len() == STDERR_LINES {
                    q.pop_front();
                }
                q.push_back(l);
            }
        });
        writeln!(stdin, "{}", self.spec).map_err(|e| format!("cannot send the system to the worker: {e}"))?;
        self.worker = Some(Worker { child, stdin, lines, stderr: kept });
        match self.answer() {
            Ok(l) if l == "ready" => Ok(()),
            Ok(l) => Err(l.strip_prefix("error ").unwrap_or(&l).to_string()),
            Err(e) => Err(e.to_string()),
        }
    }

    /// The worker's next line, or why there is none (its death, or the watchdog); a worker
    /// that gives none is gone afterwards.
    fn answer(&mut self) -> Result<String, EvalError> {
        let w = self.worker.as_mut().expect("a worker is running");
        let got = w.lines.recv_timeout(self.iso.timeout);
        if let Ok(l) = got {
            return Ok(l);
        }
        let mut w = self.worker.take().expect("a worker is running");
        let why = match got {
            Err(RecvTimeoutError::Timeout) => {
                let _ = w.child.kill();
                let _ = w.child.wait();
                format!("gave no answer within {} s: killed by the watchdog (--eval-timeout)", self.iso.timeout.as_secs_f64())
            }
            _ => w.child.wait().map(ended).unwrap_or_else(|e| format!("lost ({e})")),
        };
        // the reader threads may still be draining stderr
        std::thread::sleep(Duration::from_millis(20));
        let tail: Vec<String> = w.stderr.lock().unwrap_or_else(|e| e.into_inner()).iter().cloned().collect();
        let tail = if tail.is_empty() { String::new() } else { format!("; its last output: {}", tail.join(" | ")) };
        Err(EvalError::Crashed(format!("the worker process {why}{tail}")))
    }
}

impl Evaluate for Isolated {
    fn evaluate(&mut self, design: &Design) -> Result<Metrics, EvalError> {
        if self.worker.is_none() {
            self.start().map_err(EvalError::Crashed)?;
        }
        let line = design.to_vec().iter().map(|&x| hex(x)).collect::<Vec<_>>().join(" ");
        let w = self.worker.as_mut().expect("started above");
        // a worker that died since its last answer fails the write; the read below says how
        let _ = writeln!(w.stdin, "{line}").and_then(|_| w.stdin.flush());
        let l = self.answer()?;
        parse_answer(&l)
    }
}

impl Drop for Isolated {
    fn drop(&mut self) {
        if let Some(mut w) = self.worker.take() {
            drop(w.stdin);
            let _ = w.child.kill();
            let _ = w.child.wait();
        }
    }
}

/// One evaluation's answer as a line of the protocol (also the MPI ranks' result format).
pub(crate) fn answer_line(r: &Result<Metrics, EvalError>) -> String {
    match r {
        Ok(m) => format!(
            "ok {} {} {} {} {} {}",
            hex(m.fv),
            hex(m.peak_zddot),
            hex(m.rms_effort),
            hex(m.peak_effort[0]),
            hex(m.peak_effort[1]),
            m.unstable as u8
        ),
        Err(e) => format!("error {}", e.to_string().replace('\n', " ")),
    }
}

pub(crate) fn parse_answer(l: &str) -> Result<Metrics, EvalError> {
    if let Some(msg) = l.strip_prefix("error ") {
        return Err(EvalError::Remote(msg.into()));
    }
    let f: Vec<&str> = l.split_whitespace().collect();
    let bad = || EvalError::Crashed(format!("the worker answered '{l}'"));
    if f.len() != 7 || f[0] != "ok" {
        return Err(bad());
    }
    let n = |i: usize| unhex(f[i]).ok_or_else(bad);
    Ok(Metrics { fv: n(1)?, peak_zddot: n(2)?, rms_effort: n(3)?, peak_effort: [n(4)?, n(5)?], unstable: f[6] == "1" })
}

/// The child's side: reads the system, builds it, then answers one line per design until its
/// input ends. Errors of an evaluation are answers; only broken pipes end it early.
pub fn serve(input: impl BufRead, mut out: impl Write) -> std::io::Result<()> {
    let mut lines = input.lines();
    let Some(first) = lines.next().transpose()? else { return Ok(()) };
    let built =
        serde_json::from_str::<SystemSpec>(&first).map_err(|e| e.to_string()).and_then(|s| FmuLoop::new(&s).map_err(|e| e.to_string()));
    let mut lp = match built {
        Ok(lp) => {
            writeln!(out, "ready")?;
            lp
        }
        Err(e) => return writeln!(out, "error {}", e.replace('\n', " ")),
    };
    out.flush()?;
    for l in lines {
        let l = l?;
        let v: Option<Vec<f64>> = l.split_whitespace().map(unhex).collect();
        let answer = match v.as_deref().map(<&[f64; 18]>::try_from) {
            Some(Ok(x)) => answer_line(&lp.evaluate(&Design::from_vec(x))),
            _ => format!("error not a design: '{l}'"),
        };
        writeln!(out, "{answer}")?;
        out.flush()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn answers_round_trip_exactly() {
        let m =
            Metrics { fv: 85_526.000_123, peak_zddot: f64::INFINITY, rms_effort: 0.1 + 0.2, peak_effort: [1.0 / 3.0, 0.0], unstable: true };
        let l = format!("ok {} {} {} {} {} 1", hex(m.fv), hex(m.peak_zddot), hex(m.rms_effort), hex(1.0 / 3.0), hex(0.0));
        assert_eq!(parse_answer(&l).unwrap(), m);
        assert_eq!(answer_line(&Ok(m)), l);
        assert!(matches!(parse_answer("error FMU said no"), Err(EvalError::Remote(m)) if m == "FMU said no"));
        assert!(matches!(parse_answer("garbage"), Err(EvalError::Crashed(_))));
    }
}

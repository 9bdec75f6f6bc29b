//! `codesign`: parses the command line (declared in `cli/args.rs`) and runs the command.

mod cli;

use clap::error::ErrorKind;
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = match cli::args::Cli::try_parse() {
        Ok(a) => a,
        Err(e)
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) =>
        {
            e.exit()
        }
        Err(e) => {
            eprintln!("{}", one_line(&e.render().to_string()));
            return ExitCode::from(2);
        }
    };
    clean_up_on_signals();
    report_fmu_crashes();
    // SAFETY: registers a plain function; it only reads an atomic and writes to stderr
    unsafe { libc::atexit(exit_before_the_end) };
    // a panic of the main thread ends the process through exit() too: it is ours, not an FMU's
    let report = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().name() == Some("main") {
            FINISHED.store(true, std::sync::atomic::Ordering::SeqCst);
        }
        report(info);
    }));
    // a file-size limit (`ulimit -f`) makes a write fail with EFBIG, which is reported naming
    // the file, instead of killing the process without a word
    // SAFETY: setting a signal's disposition to ignore has no other effect
    unsafe { libc::signal(libc::SIGXFSZ, libc::SIG_IGN) };
    quiet_on_closed_pipe(&args.command);
    // rank 0's MPI ends last: its drop tells the other ranks to stop
    let (_mpi, outcome) = match mpi(&args.command) {
        Ok(m) => (m, cli::run(args)),
        Err(e) => (None, Err(e)),
    };
    FINISHED.store(true, std::sync::atomic::Ordering::SeqCst);
    if SIGNALLED.load(std::sync::atomic::Ordering::SeqCst) {
        // a signal came: its thread removes the extraction folders and ends the process with
        // 128 + the signal; what the command made of the folders vanishing under it is moot
        loop {
            std::thread::park();
        }
    }
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            use codesign::evaluate::ranks::{launched, RanksError};
            let rank = launched().filter(|&(_, size)| size > 1).map(|(r, _)| r);
            // every rank refuses a command that does not run over MPI: rank 0 says so once
            let said = matches!(e.downcast_ref::<RanksError>(), Some(RanksError::Command(_) | RanksError::NotBuilt { .. }));
            if !(said && rank.is_some_and(|r| r > 0)) {
                let who = rank.filter(|&r| r > 0).map(|r| format!("MPI rank {r}: ")).unwrap_or_default();
                eprintln!("{who}error: {}", cli::printable(&chain(&e)));
            }
            ExitCode::from(2)
        }
    }
}

/// Set when a signal came: the program ends with 128 + it, whatever the command was doing.
static SIGNALLED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Set when the command has finished (or a signal ends it): an exit before that is an FMU's.
static FINISHED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// An FMU (or a library it loaded) that calls exit() would otherwise end the process with its
/// status, often 0, and no output: a failed run that looks like a success.
extern "C" fn exit_before_the_end() {
    if !FINISHED.load(std::sync::atomic::Ordering::SeqCst) {
        // exit() runs this on the thread that called it: the FMU call it is in, if any
        let mut call = [0u8; 512];
        // SAFETY: the master's call guards are never leaked
        let n = unsafe { fmi_master::import::in_call(&mut call) };
        // no further handlers: they would run in a process an FMU is tearing down
        last_words(
            &[
                b"error: an FMU (or a library it loaded) ended the process by calling exit() ",
                if n > 0 { &call[..n] } else { b"outside any FMI call" },
                b", before the command finished; nothing it was computing is complete\n",
            ],
            2,
        );
    }
}

/// Writes `parts` to stderr and ends the process at once with `code`: all an exit or crash
/// handler may do (no allocation, no locks, no destructors).
fn last_words(parts: &[&[u8]], code: libc::c_int) -> ! {
    // SAFETY: write and _exit are async-signal-safe; each buffer is valid for its length
    unsafe {
        for p in parts {
            libc::write(2, p.as_ptr().cast(), p.len());
        }
        libc::_exit(code)
    }
}

/// The signals a crash inside an FMU raises.
const CRASHES: [libc::c_int; 5] = [libc::SIGSEGV, libc::SIGBUS, libc::SIGILL, libc::SIGFPE, libc::SIGABRT];

/// The handlers the crash signals had before [`report_fmu_crashes`] (the standard library's
/// stack-overflow report among them), for a crash that is not an FMU's.
static BEFORE: std::sync::OnceLock<Vec<(libc::c_int, libc::sigaction)>> = std::sync::OnceLock::new();

/// A crash inside an FMU call (a segfault in its DoStep, an abort in its FreeInstance) ends the
/// process with a line that names the call, the instance and its FMU, and 128 + the signal,
/// where the shell would say "Segmentation fault" and nothing of which FMU. A crash anywhere
/// else is left to the handler that was there before.
fn report_fmu_crashes() {
    let mut before = vec![];
    for sig in CRASHES {
        // SAFETY: sigaction structs are plain data; the handler only reads a thread-local and
        // a set-once table, writes to stderr and ends the process (async-signal-safe calls)
        unsafe {
            let mut new: libc::sigaction = std::mem::zeroed();
            new.sa_sigaction = fmu_crashed as *const () as usize;
            new.sa_flags = libc::SA_SIGINFO | libc::SA_ONSTACK;
            libc::sigemptyset(&mut new.sa_mask);
            let mut old: libc::sigaction = std::mem::zeroed();
            if libc::sigaction(sig, &new, &mut old) == 0 {
                before.push((sig, old));
            }
        }
    }
    let _ = BEFORE.set(before);
}

extern "C" fn fmu_crashed(sig: libc::c_int, _info: *mut libc::siginfo_t, _ctx: *mut libc::c_void) {
    let mut call = [0u8; 512];
    // SAFETY: the master's call guards are never leaked
    let n = unsafe { fmi_master::import::in_call(&mut call) };
    if n == 0 {
        // not an FMU's: the previous handler's, which the fault (or abort's raise) meets again
        if let Some((_, old)) = BEFORE.get().and_then(|b| b.iter().find(|(s, _)| *s == sig)) {
            // SAFETY: restoring a disposition this process had
            unsafe { libc::sigaction(sig, old, std::ptr::null_mut()) };
        }
        return;
    }
    let name = codesign::evaluate::isolated::signal_name(sig).as_bytes();
    let freeing = call[..n].starts_with(b"in FreeInstance");
    // nothing else is safe in a process an FMU has just corrupted
    last_words(
        &[
            b"error: an FMU crashed (",
            name,
            b") ",
            &call[..n],
            if freeing {
                b"; it was being freed after its run, whose results were written before\n"
            } else {
                b"; nothing it was computing is complete\n"
            },
        ],
        128 + sig,
    );
}

/// A command that only prints (`codesign identify ... | head`) ends quietly when its reader
/// closes the pipe, as Unix tools do, instead of panicking in `println!`. Not for the commands
/// that talk to worker processes over pipes: there a dead worker's pipe is an error to
/// report, not a reason to die.
fn quiet_on_closed_pipe(command: &cli::args::Command) {
    use cli::args::Command;
    if matches!(
        command,
        Command::Identify(_)
            | Command::Excite(_)
            | Command::Catalogue { .. }
            | Command::Completions { .. }
            | Command::Run(_)
            | Command::Road(_)
    ) {
        // SAFETY: sets the process-wide action of one signal that no other code here handles
        unsafe {
            libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        }
    }
}

/// MPI when an MPI launcher started this process with more than one rank: for the commands
/// that run over it; any other command refuses (each rank would run it whole).
#[cfg(feature = "mpi")]
type Mpi = Option<codesign::evaluate::ranks::Cluster>;
#[cfg(not(feature = "mpi"))]
type Mpi = Option<()>;

fn mpi(command: &cli::args::Command) -> anyhow::Result<Mpi> {
    use cli::args::Command;
    use codesign::evaluate::ranks::{launched, RanksError};
    match command {
        // a worker process of an isolated evaluation inherits its rank's environment: it is
        // not a rank
        Command::Worker => Ok(None),
        Command::Pareto(_) | Command::Validate(_) => Ok(codesign::evaluate::ranks::init()?),
        other if launched().is_some_and(|(_, size)| size > 1) => {
            let name = format!("{other:?}");
            Err(RanksError::Command(name.split(['(', ' ', '{']).next().unwrap_or("").to_lowercase()).into())
        }
        _ => Ok(None),
    }
}

/// clap's usage error as one line (its tips kept, the usage block left to `--help`): every
/// error of this program is one line.
fn one_line(rendered: &str) -> String {
    let parts: Vec<&str> = rendered
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:"))
        .filter(|l| !l.is_empty() && !l.starts_with("For more information"))
        .collect();
    format!("{} (see --help)", parts.join("; "))
}

/// The error and its causes on one line. The library's errors already print the error they
/// wrap (and name it as their source), so a cause whose text is already there is left out.
fn chain(e: &anyhow::Error) -> String {
    let mut msg = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if !msg.contains(&c) {
            if !msg.is_empty() {
                msg.push_str(": ");
            }
            msg.push_str(&c);
        }
    }
    // the master names the renames that fit; on the command line they are --map flags
    use fmi_master::system::Problem;
    if let Some(Problem::Unmatched { renames, .. }) = e.chain().find_map(|c| c.downcast_ref::<Problem>()) {
        if !renames.is_empty() {
            let flags: Vec<String> = renames.iter().map(|r| format!("--map {r}")).collect();
            msg.push_str(&format!("; add: {}", flags.join(" ")));
        }
    }
    msg
}

/// SIGINT, SIGTERM and SIGHUP end the program after removing its extraction folders (their
/// destructors would not run). The signals are blocked in every thread and taken by one that
/// waits for them; child processes start with none blocked.
fn clean_up_on_signals() {
    // SAFETY: sigset_t is plain data, initialised by sigemptyset before use
    let mut set: libc::sigset_t = unsafe { std::mem::zeroed() };
    // SAFETY: set is a valid sigset_t; blocking before any other thread exists covers them all
    unsafe {
        libc::sigemptyset(&mut set);
        for s in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
            libc::sigaddset(&mut set, s);
        }
        libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut());
    }
    std::thread::spawn(move || {
        let mut sig = 0;
        // SAFETY: set holds the blocked signals; sig is a valid place for the one received
        if unsafe { libc::sigwait(&set, &mut sig) } == 0 {
            SIGNALLED.store(true, std::sync::atomic::Ordering::SeqCst);
            codesign::master::import::archive::remove_own();
            codesign::master::files::remove_temporaries();
            if codesign::evaluate::ranks::rank() == Some(0) {
                // mpirun ends every rank this way when one of them dies or the job is cancelled
                eprintln!(
                    "MPI rank 0: stopped by signal {sig} (another rank failed, or the job was cancelled); \
                     `codesign pareto --resume` with the same flags, with or without mpirun, continues from the last checkpoint"
                );
            }
            FINISHED.store(true, std::sync::atomic::Ordering::SeqCst);
            std::process::exit(128 + sig);
        }
    });
}

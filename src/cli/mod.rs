//! The binary's commands: each maps its parsed flags onto a library job and prints the result.

pub mod args;
mod fmus;
mod identify;
mod progress;
mod sweep;

use args::*;
use codesign::analysis::bode::BodeOptions;
use codesign::analysis::frf::{SimSettings, CHANNELS};
use codesign::jobs::{self, simulate::Source, SystemOptions};
use codesign::master;
use std::path::PathBuf;
use suspension_models::{Catalogue, Design, PlantSpec, RoadParams};

pub fn run(cli: Cli) -> anyhow::Result<()> {
    let quiet = cli.quiet;
    master::import::archive::set_limits(cli.max_extract_mb << 20, cli.max_model_description_mb << 20);
    // what a killed run could not clean up
    master::import::archive::remove_stale();
    match cli.command {
        Command::Pareto(a) => sweep::pareto(&a, quiet),
        Command::Run(a) => run_fmu(a),
        Command::Simulate(a) => simulate(a),
        Command::Bode(a) => bode(a, quiet),
        Command::Compare(a) => sweep::compare(a, quiet),
        Command::Road(a) => road(a),
        Command::Report(a) => {
            let beside = codesign::report::html::Sources::beside(&a.sweep);
            sweep::report(codesign::report::html::Sources {
                compare: a.compare.unwrap_or(beside.compare),
                bode: a.bode.unwrap_or(beside.bode),
                validate: a.validate.unwrap_or(beside.validate),
                sweep: a.sweep,
            })
        }
        Command::Fmu(c) => fmu(c),
        Command::Ssp(SspCommand::Export { file, fmi, design }) => {
            let dir = fmus::ensure_default_fmus()?;
            let mut spec = codesign::evaluate::fmu::default_spec(&dir, fmi.number());
            if let Some(f) = design {
                codesign::evaluate::fmu::bind_design(&mut spec, &Design::load(&f)?);
            }
            master::ssp::write(&spec, &file)?;
            println!("wrote {}", file.display());
            Ok(())
        }
        Command::Crosscheck(CrosscheckCommand::Export { dir, fmu_dir }) => {
            let fmus = fmus::fmu_dir_or_default(fmu_dir)?;
            for p in codesign::crosscheck::export(&fmus, &dir)? {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::Bench(a) => {
            let dir = fmus::fmu_dir_or_default(a.fmu_dir)?;
            // a bar per phase on a terminal (cleared before each block of results); in a log a
            // line every 10 s
            let mut bars = progress::Bars::new(quiet, 10);
            let mut step = |phase: &'static str, done: usize, of: usize| {
                bars.phase(phase, of as u64, true);
                bars.at(done as u64, &format!("bench: {phase} {done}/{of}"));
                if done == of {
                    bars.done();
                }
            };
            Ok(codesign::bench::run(&dir, a.rounds as usize, a.against.as_deref(), &mut step)?)
        }
        Command::Worker => {
            // the protocol's pipe is ours alone: an FMU that prints would corrupt it
            let out = own_stdout()?;
            Ok(codesign::evaluate::isolated::serve(std::io::stdin().lock(), std::io::BufWriter::new(out))?)
        }
        Command::Catalogue { catalogue } => {
            let c = match catalogue {
                Some(f) => Catalogue::load(&f)?,
                None => Catalogue::paper().clone(),
            };
            print!("{}", if c.is_paper() { suspension_models::catalogue::PAPER_TOML.to_string() } else { c.to_toml() });
            Ok(())
        }
        Command::Validate(a) => sweep::validate(a),
        Command::Excite(a) => identify::excite(a),
        Command::Identify(a) => identify::identify(a, quiet),
        Command::Completions { shell } => {
            clap_complete::generate(shell, &mut <Cli as clap::CommandFactory>::command(), "codesign", &mut std::io::stdout());
            Ok(())
        }
    }
}

/// Ends the process after `seconds` unless `done` is set first: an FMU call that never returns
/// cannot be interrupted from inside the process, only left. Its extraction folders and the
/// temporaries being written are removed first.
fn watchdog(seconds: f64, file: PathBuf, done: std::sync::Arc<std::sync::atomic::AtomicBool>) {
    std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_secs_f64(seconds));
        if !done.load(std::sync::atomic::Ordering::SeqCst) {
            eprintln!("error: {}: the run did not finish within --timeout {seconds} s (an FMU call that never returns?)", file.display());
            master::import::archive::remove_own();
            master::files::remove_temporaries();
            // SAFETY: ends the process at once; the FMU's thread is stuck in its own code
            unsafe { libc::_exit(2) };
        }
    });
}

fn run_fmu(a: RunArgs) -> anyhow::Result<()> {
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    if let Some(s) = a.timeout {
        watchdog(s, a.file.clone(), done.clone());
    }
    let o = master::run::RunOptions {
        file: a.file,
        start: a.start,
        start_time: a.start_time,
        stop: a.stop_time,
        step: a.step,
        tolerance: a.tolerance,
        interface: a.interface.map(Into::into),
        solver: a.solver.map(Into::into),
        output_variables: (!a.output_variables.is_empty()).then(|| a.output_variables.into_iter().flat_map(|l| l.0).collect()),
        max_steps: Some(a.max_steps),
        input: a.input,
        no_event_rows: a.no_event_rows,
    };
    if let Some(p) = &a.output {
        let mut inputs = vec![(o.file.as_path(), "FMU or SSP")];
        inputs.extend(o.input.as_deref().map(|i| (i, "input table")));
        master::files::not_an_input(p, &inputs)?;
    }
    let summary = match &a.output {
        Some(p) => {
            // a failed run never replaces a good table: its rows go to OUTPUT.partial
            let mut f = master::files::AtomicFile::create(p)?;
            match master::run::run(&o, &mut f) {
                Ok(s) => {
                    f.commit()?;
                    let _ = std::fs::remove_file(p.with_extension("partial.csv"));
                    s
                }
                Err(e) => {
                    let partial = p.with_extension("partial.csv");
                    if f.keep_as(&partial)? {
                        anyhow::bail!("{e}; the rows before it are in {}", partial.display());
                    }
                    return Err(e.into());
                }
            }
        }
        // the table is the only thing on stdout: what an FMU prints goes to stderr
        None => master::run::run(&o, &mut std::io::BufWriter::new(own_stdout()?))?,
    };
    for n in &summary.notes {
        eprintln!("{}", printable(n));
    }
    if let Some(p) = &a.output {
        eprintln!("wrote {} ({} rows)", p.display(), summary.rows);
    }
    // the table is in place: now the FMUs may be freed (one that crashes there loses nothing)
    drop(summary.teardown);
    done.store(true, std::sync::atomic::Ordering::SeqCst);
    Ok(())
}

pub(crate) fn system_options(a: &SystemArgs) -> anyhow::Result<SystemOptions> {
    // the embedded system's FMUs are only needed when no system file names its own
    let fmu_dir = match (&a.fmu_dir, &a.system) {
        (Some(d), _) => d.clone(),
        (None, Some(_)) => PathBuf::new(),
        (None, None) => fmus::ensure_default_fmus()?,
    };
    Ok(SystemOptions {
        system: a.system.clone(),
        fmu_dir,
        fmi: a.fmi.number(),
        plant: a.plant.clone(),
        map: a.map.clone(),
        interface: a.interface.map(Into::into),
        solver: a.solver.map(Into::into),
        order: a.order.map(Into::into),
        starts: a.start.clone(),
        catalogue: Some(catalogue(a)?),
    })
}

/// `--catalogue FILE`, else the paper's.
pub(crate) fn catalogue(a: &SystemArgs) -> anyhow::Result<Catalogue> {
    Ok(match &a.catalogue {
        Some(f) => Catalogue::load(f)?,
        None => Catalogue::paper().clone(),
    })
}

/// The LTI plant of `--plant-file`, or of the system's plant FMU (`spec`, the system the
/// flags describe): the matrices ours carry, else another tool's linearised through Model
/// Exchange; None for a plant FMU with neither.
pub(crate) fn lti_plant(a: &SystemArgs, spec: Option<&fmi_master::system::SystemSpec>) -> anyhow::Result<Option<PlantSpec>> {
    Ok(match (&a.plant_file, spec) {
        (Some(f), _) => Some(PlantSpec::load(f)?),
        (None, Some(spec)) => said(jobs::linear_plant(spec, &a.map)?),
        (None, None) => None,
    })
}

/// The process's standard output for this program alone: a copy of it, with descriptor 1
/// (where an FMU's printf writes) pointed at standard error, so that what an FMU prints can
/// neither corrupt a table nor a worker's replies.
fn own_stdout() -> anyhow::Result<std::fs::File> {
    use std::os::fd::FromRawFd;
    std::io::Write::flush(&mut std::io::stdout())?;
    // SAFETY: dup of a descriptor the process has; the copy is owned by the File below
    let fd = unsafe { libc::dup(1) };
    // SAFETY: dup2 onto descriptor 1 only redirects it; both descriptors are valid
    if fd < 0 || unsafe { libc::dup2(2, 1) } < 0 {
        anyhow::bail!("cannot separate standard output from the FMUs' own output: {}", std::io::Error::last_os_error());
    }
    // SAFETY: fd is a fresh descriptor nothing else owns
    Ok(unsafe { std::fs::File::from_raw_fd(fd) })
}

/// `s` safe to print on a terminal, on one line: control characters from an FMU, a model
/// description or a data file (line breaks too) shown as escapes (`\u{1b}`, `\n`), so that
/// none can move the cursor, retitle the window or forge a line of its own.
pub(crate) fn printable(s: &str) -> String {
    s.chars().flat_map(|c| if c.is_control() && c != '\t' { c.escape_default().collect::<Vec<_>>() } else { vec![c] }).collect()
}

/// A linear model, said where it came from when another tool's plant was linearised for it.
pub(crate) fn said(linear: Option<PlantSpec>) -> Option<PlantSpec> {
    if let Some(how) = linear.as_ref().and_then(codesign::analysis::bode::derived_how) {
        eprintln!("note: the plant's linear model: {}", printable(how));
    }
    linear
}

/// The system's plant FMU and its start values as text (bode drives the plant alone).
fn plant_fmu(a: &SystemArgs) -> anyhow::Result<(PathBuf, Vec<(String, String)>)> {
    let spec = system_options(a)?.spec()?;
    let c = spec
        .components
        .iter()
        .find(|c| c.name == jobs::PLANT_COMPONENT)
        .ok_or_else(|| anyhow::anyhow!("the system has no component '{}' (the plant)", jobs::PLANT_COMPONENT))?;
    Ok((spec.fmu_path(c), jobs::start_texts(c)))
}

/// `--native` runs the plain-Rust loop on an LTI plant file: the flags that name another
/// plant or system would be silently ignored (the loop would run the surrogate), so they are
/// refused with it. How the FMUs would be stepped (`--order`, `--fmi`) does not change the
/// plant and is let through.
fn native_alone(native: bool, s: &SystemArgs) -> anyhow::Result<()> {
    let fmu_flags = [("--system", s.system.is_some()), ("--plant", s.plant.is_some()), ("--map", !s.map.is_empty())];
    if let (true, Some((flag, _))) = (native, fmu_flags.iter().find(|f| f.1)) {
        anyhow::bail!(
            "--native runs the plain-Rust loop on a plant file (--plant-file, or the surrogate), not a system of FMUs: {flag} would be ignored; drop --native to run the FMUs, or give the plant as --plant-file"
        );
    }
    Ok(())
}

fn simulate(a: SimulateArgs) -> anyhow::Result<()> {
    let design = match (&a.design, &a.front, a.point) {
        (Some(f), _, _) if f.extension().is_some_and(|e| e == "json") => anyhow::bail!(
            "--design {}: a design file is TOML (a front point's design.toml); to simulate a point of a front use --front {} --point N",
            f.display(),
            f.display()
        ),
        (Some(f), _, _) => Design::load(f)?,
        (None, Some(front), Some(n)) => {
            let (p, run) = codesign::analysis::compare::front_point(front, n)?;
            let made = run.as_ref().and_then(|r| serde_json::from_value::<codesign::report::record::Inputs>(r["inputs"].clone()).ok());
            eprintln!(
                "point {n} of {}: cost {:.1} %, FV {:.3} um/s^2 in its sweep{}",
                front.display(),
                p.cost_percent,
                p.fv,
                made.map(|m| format!(
                    " (on {}; give the same --plant/--plant-file, --map and --catalogue to simulate it there)",
                    m.describe()
                ))
                .unwrap_or_default()
            );
            p.design
        }
        _ => Design::default(),
    };
    native_alone(a.native, &a.system)?;
    let native = a.native || a.system.plant_file.is_some();
    let source =
        if native { Source::Native { plant_file: a.system.plant_file.clone() } } else { Source::Fmu(Box::new(system_options(&a.system)?)) };
    let cat = catalogue(&a.system)?;
    if let (Some(f), false) = (&a.design, cat.has_classes(&design)) {
        let (k, v) = if design.i_act_f as usize > cat.classes() { ("i_act_f", design.i_act_f) } else { ("i_act_r", design.i_act_r) };
        anyhow::bail!("design file {}: {k} = {v}: the catalogue has {} actuator classes", f.display(), cat.classes());
    }
    // our LTI plant FMUs carry their matrices; another tool's plant is linearised when it can be
    let linear = match &source {
        Source::Fmu(o) => said(o.spec().ok().and_then(|spec| jobs::linear_plant(&spec, &a.system.map).ok().flatten())),
        Source::Native { .. } => None,
    };
    let r = jobs::simulate::run(&jobs::simulate::SimulateJob { design, source, catalogue: cat.clone(), out: a.out.clone(), linear })?;
    for n in &r.notes {
        eprintln!("{}", printable(n));
    }
    for p in &r.files {
        println!("wrote {}", p.display());
    }
    let (m, tr) = (r.trace.metrics, &r.trace);
    println!("peak |zddot| = {:.3} mm/s^2, rms effort = {:.5} Nm, cost = {:.2} %", m.peak_zddot, m.rms_effort, cat.cost_percent(&design));
    if let Some(k) = tr.unstable_at {
        println!("unstable: |zddot| exceeded the divergence bound at t = {:.3} s", k as f64 * tr.ts);
    }
    use codesign::analysis::baseline::Verdict;
    match r.linear {
        Some((rho, Verdict::Unstable)) if tr.unstable_at.is_none() => println!(
            "linear closed loop: UNSTABLE, spectral radius {rho:.6} (saturation holds the simulation in a limit cycle; its FV is not that of a working controller)"
        ),
        Some((rho, Verdict::Unstable)) => println!("linear closed loop: unstable, spectral radius {rho:.6}"),
        Some((rho, Verdict::Marginal)) => println!(
            "linear closed loop: stable, spectral radius {rho:.6} without the eigenvalue at z = 1 of an integral on zddot (a constant zddot cannot see)"
        ),
        Some((rho, Verdict::Stable)) => println!("linear closed loop: stable, spectral radius {rho:.6}"),
        None => println!(
            "linear closed loop: unknown (the plant FMU carries no matrices, as ours do, and has no Model Exchange interface to linearise; or start values change it)"
        ),
    }
    println!("FV = {:.3} um/s^2", tr.fv());
    Ok(())
}

fn bode(a: BodeArgs, quiet: bool) -> anyhow::Result<()> {
    if a.system.plant_file.is_some() {
        anyhow::bail!("bode measures a plant FMU; build one from the plant file first: codesign fmu build --plant FILE");
    }
    let (fmu, starts) = plant_fmu(&a.system)?;
    let sim = SimSettings {
        ts: a.step,
        df: a.df,
        settle: a.settle,
        amplitude: a.amplitude,
        sine: matches!(a.excitation, Excitation::Sine),
        starts,
        interface: a.system.interface.map(Into::into),
        solver: a.system.solver.map(Into::into),
    };
    let o = BodeOptions { fmu: fmu.clone(), map: a.system.map.clone(), f_lo: a.fmin, f_hi: a.fmax, points: a.points as usize, sim };
    // one simulation per channel, or per channel and frequency with --excitation sine
    let mut bars = progress::Bars::new(quiet, 10);
    let (r, files) = jobs::bode::run(&o, &a.out, &mut |run, runs| {
        bars.phase("bode: simulation", runs as u64, true);
        bars.at(run as u64, &format!("bode: simulation {run}/{runs}"));
    })?;
    drop(bars);
    for f in &files {
        println!("wrote {}", f.display());
    }
    let n = r.simulated.f_hz.len();
    println!("{n} frequencies, {} channels; the two analysed windows differ by {:.1e} (relative)", CHANNELS.len(), r.window_mismatch);
    if r.window_mismatch > codesign::analysis::bode::SETTLED {
        anyhow::bail!(
            "the response has not settled: the two analysed periods differ by {:.1e} (more than {:.0e}), so the plant is unstable or not linear, or --settle is too short; no phase-margin gains from it (raise --settle or lower --amplitude)",
            r.window_mismatch,
            codesign::analysis::bode::SETTLED
        );
    }
    println!("phase-margin gains of the acceleration loop, from the simulated response (all four actuators):");
    for t in &r.tuned {
        println!(
            "  {:<2} PM {:>2.0} deg: phase {:>6.1} deg at {:>6.2} Hz, |G| = {:>6.2} dB -> kp = {:.5}, ki = {:.5}",
            t.kind, t.pm_deg, t.phase_deg, t.f_hz, t.gain_db, t.kp, t.ki
        );
    }
    match r.difference {
        Some((db, deg)) => println!("bode: simulated vs analytic (sampled), 1-100 Hz: max {db:.2e} dB, {deg:.2e} deg"),
        None => println!("bode: the plant's linear model is not known (no matrices, as ours carry, and no Model Exchange interface to linearise); simulated response only"),
    }
    Ok(())
}

fn road(a: RoadArgs) -> anyhow::Result<()> {
    let p = RoadParams { seed: a.seed, k: a.k, ..RoadParams::default() };
    for f in codesign::report::trace::write_road(&a.out, &p)? {
        println!("wrote {}", f.display());
    }
    Ok(())
}

fn fmu(c: FmuCommand) -> anyhow::Result<()> {
    match c {
        FmuCommand::Build { out, plant, lib_dir, max_states } => {
            let out = out.unwrap_or_else(fmus::default_fmu_dir);
            for p in fmus::build(&out, plant.as_deref(), lib_dir.as_deref(), max_states as usize)? {
                println!("wrote {}", p.display());
            }
        }
        FmuCommand::Descriptions { out, check: true } => {
            codesign::export::check_descriptions(&out)?;
            println!("{}: all model descriptions match the code", out.display());
        }
        FmuCommand::Descriptions { out, check: false } => {
            codesign::export::write_descriptions(&out)?;
            println!("wrote the model descriptions to {}", out.display());
        }
    }
    Ok(())
}

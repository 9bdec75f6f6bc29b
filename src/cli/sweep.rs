//! `codesign pareto` and `codesign compare` (which runs the default sweep when it has no front).

use super::args::{CompareArgs, GaArgs, ParetoArgs, SystemArgs};
use anyhow::Context;
use codesign::evaluate::isolated::Isolation;
use codesign::jobs::pareto::{self, EvalPath, Event, ParetoJob, ParetoReport, SweepConfig};
use codesign::optimise::ga::GaSettings;
use codesign::optimise::sweep::{describe, Method, SweepSettings};
use fmi_master::system::SystemSpec;
use std::path::PathBuf;
use suspension_models::{Catalogue, PlantSpec};

/// Flags over the config file over the defaults (the job merges them).
fn settings(a: &ParetoArgs) -> anyhow::Result<SweepSettings> {
    let file = match &a.config {
        Some(f) => SweepConfig::load(f)?,
        None => SweepConfig::default(),
    };
    let g: &GaArgs = &a.ga;
    let us = |x: Option<u64>| x.map(|v| v as usize);
    let flags = SweepConfig {
        seed: a.seed,
        caps: us(a.caps),
        method: a.method.map(|m| match m {
            super::args::Method::Arch => Method::Arch,
            super::args::Method::Ga => Method::Ga,
        }),
        budget: us(a.budget),
        starts: us(a.starts),
        population: us(g.population),
        elite_count: us(g.elite),
        crossover_fraction: g.crossover_fraction,
        max_stall_generations: us(g.stall),
        function_tolerance: g.tolerance,
        max_generations: us(g.max_generations),
        max_time: g.max_time,
        hybrid: us(g.hybrid),
        allow_unstable: a.allow_unstable.then_some(true),
    };
    Ok(flags.over(file).settings(super::catalogue(&a.system)?)?)
}

/// Progress on stderr ([`super::progress::Bars`]): a bar over the caps (generation, best FV,
/// designs/s, ETA), then over the exact front's combinations and NSGA-II's generations; in
/// a log one line per cap, and in between one every 30 s; nothing with --quiet.
fn progress(quiet: bool, caps: usize) -> impl FnMut(Event) {
    let mut bars = super::progress::Bars::new(quiet, 30);
    let (mut last, mut done) = (String::new(), 0u64);
    move |e: Event| match e {
        Event::Generation(p) => {
            bars.phase("cap", caps as u64, false);
            for (d, cause) in p.failed {
                bars.say(&format!("failed: design with {} (all values in failed.csv): {cause}", compact(d)));
            }
            last = describe(p);
            bars.at(done, &last);
        }
        Event::CapDone => {
            bars.say(&last);
            done += 1;
            bars.at(done, &last);
        }
        Event::Architecture(p) => architecture(&mut bars, "architecture", p),
        Event::Exact(p) => architecture(&mut bars, "exact", p),
        Event::Nsga2 { generation, generations, designs } => {
            bars.phase("NSGA-II", generations as u64, false);
            let line = format!("NSGA-II: generation {generation}/{generations}, {designs} designs evaluated");
            if generation == generations {
                bars.say(&line);
            }
            bars.at(generation as u64, &line);
        }
    }
}

/// The per-architecture method's progress on the bar of `phase`: each architecture solved
/// (in a log every tenth and the last), and between them the level's rounds (in a log one
/// line every 30 s), so that a slow plant's first level shows it is moving.
fn architecture(bars: &mut super::progress::Bars, phase: &'static str, p: &codesign::optimise::arch::ArchProgress) {
    bars.phase(phase, p.count as u64, false);
    let Some(latest) = p.latest else {
        let line =
            format!("{phase}: level {}, {}/{} architectures solved, {} designs evaluated", p.level, p.solved, p.count, p.evaluations);
        bars.at(p.solved as u64, &line);
        return;
    };
    let c = latest.combination;
    let line = format!(
        "{phase}: {:>2}/{} solved (level {}: classes {}/{}, loops z {} zdd {}): FV {:>10.1} um/s^2, {} designs evaluated",
        p.solved, p.count, p.level, c.classes[0], c.classes[1], c.loops[0] as u8, c.loops[1] as u8, latest.fv, p.evaluations
    );
    if p.solved.is_multiple_of(10) || p.solved == p.count {
        bars.say(&line);
    }
    bars.at(p.solved as u64, &line);
}

/// Native, or the FMU system the flags describe (isolated when asked, or by default when the
/// FMUs are not ours).
fn eval_path(a: &ParetoArgs) -> anyhow::Result<EvalPath> {
    let s = &a.system;
    let custom = s.system.is_some() || s.plant.is_some();
    let fmu = a.fmu || custom || !s.map.is_empty() || s.interface.is_some() || s.solver.is_some() || s.order.is_some();
    if !fmu {
        let plant = s.plant_file.as_ref().map(|f| PlantSpec::load(f)).transpose()?;
        return Ok(EvalPath::Native { plant: plant.map(Box::new), catalogue: Box::new(super::catalogue(s)?) });
    }
    let opts = super::system_options(s)?;
    let spec = opts.spec()?;
    let mut name = match &s.system {
        Some(f) => format!("fmu system={}", std::path::absolute(f).unwrap_or(f.clone()).display()),
        None => format!("fmu-fmi{}", opts.fmi),
    };
    if let Some(p) = &s.plant {
        name.push_str(&format!(" plant={}", std::path::absolute(p).unwrap_or(p.clone()).display()));
    }
    for (k, v) in &s.map {
        name.push_str(&format!(" map {k}={v}"));
    }
    for (flag, v) in [
        ("interface", opts.interface.map(|x| format!("{x:?}"))),
        ("solver", opts.solver.map(|x| format!("{x:?}"))),
        ("order", opts.order.map(|x| format!("{x:?}"))),
    ] {
        if let Some(v) = v {
            name.push_str(&format!(" {flag}={v}"));
        }
    }
    let isolate = (a.isolate || (custom && !a.no_isolate)).then(|| -> anyhow::Result<Isolation> {
        let exe = std::env::current_exe().context("cannot find this program's executable for the worker processes")?;
        Ok(Isolation { exe, timeout: std::time::Duration::from_secs_f64(a.eval_timeout) })
    });
    let (limits, linear) = limits_and_linear(s, &spec)?;
    Ok(EvalPath::Fmu { spec: Box::new(spec), name, isolate: isolate.transpose()?, limits, linear })
}

/// The catalogue when the system's controller is ours: its classes act only through the
/// catalogue's limits, unless a start value changes what it does; a system file's controller
/// may be anyone's.
fn limits(s: &SystemArgs) -> anyhow::Result<Option<Box<Catalogue>>> {
    let component = format!("{}.", codesign::evaluate::fmu::DESIGN_COMPONENT);
    let ours = s.system.is_none() && !s.start.iter().any(|(k, _)| k.starts_with(&component));
    Ok(if ours { Some(Box::new(super::catalogue(s)?)) } else { None })
}

/// [`limits`], and the plant's linear model when the controller is ours (the model matters
/// only with a law it knows).
#[allow(clippy::type_complexity)]
fn limits_and_linear(s: &SystemArgs, spec: &SystemSpec) -> anyhow::Result<(Option<Box<Catalogue>>, Option<Box<PlantSpec>>)> {
    let limits = limits(s)?;
    let linear = if limits.is_some() { super::said(codesign::jobs::linear_plant(spec, &s.map)?).map(Box::new) } else { None };
    Ok((limits, linear))
}

/// A design's hardware and loops in a few words.
fn compact(d: &suspension_models::Design) -> String {
    format!("actuator classes {}/{}, loops z {} zdd {}", d.i_act_f, d.i_act_r, d.b_cl_z as u8, d.b_cl_zdd as u8)
}

/// The FMU paths a native sweep's front is re-simulated on (FMI 2.0 and 3.0): the default
/// FMUs, or FMUs of the plant file packaged into OUT/fmu.
fn verify_paths(a: &ParetoArgs, path: &EvalPath) -> anyhow::Result<Vec<EvalPath>> {
    let EvalPath::Native { catalogue, .. } = path else { return Ok(vec![]) };
    if a.no_verify {
        return Ok(vec![]);
    }
    let dir = match &a.system.plant_file {
        Some(f) => {
            let dir = a.out.join("fmu");
            super::fmus::build(&dir, Some(f), None, suspension_models::plant::DEFAULT_MAX_STATES)
                .with_context(|| format!("the plant FMUs for checking the front ({})", dir.display()))?;
            dir
        }
        None => super::fmus::ensure_default_fmus()?,
    };
    Ok([2, 3]
        .map(|v| {
            let mut spec = codesign::evaluate::fmu::default_spec(&dir, v);
            codesign::evaluate::fmu::apply_catalogue(&mut spec, catalogue);
            EvalPath::Fmu {
                spec: Box::new(spec),
                name: format!("fmu-fmi{v}"),
                isolate: None,
                limits: Some(catalogue.clone()),
                linear: None,
            }
        })
        .into())
}

/// `--threads`, or every core.
fn threads(t: Option<u64>) -> usize {
    t.map(|t| t as usize).unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1))
}

/// On an evaluating MPI rank, serves `path`'s evaluations to rank 0 instead of running the job
/// (true when it did). A rank that cannot build the path says why to rank 0, which reports it.
fn served(path: &anyhow::Result<EvalPath>, threads: usize) -> anyhow::Result<bool> {
    #[cfg(feature = "mpi")]
    if codesign::evaluate::ranks::rank().is_some_and(|r| r > 0) {
        let pool = match path {
            Ok(p) => p.pool(threads).map_err(anyhow::Error::from),
            Err(e) => Err(anyhow::anyhow!("{e:#}")),
        };
        codesign::evaluate::ranks::serve(pool.map_err(|e| format!("{e:#}")), threads)?;
        return Ok(true);
    }
    let _ = (path, threads);
    Ok(false)
}

pub fn pareto(a: &ParetoArgs, quiet: bool) -> anyhow::Result<()> {
    let threads = threads(a.threads);
    let path = eval_path(a);
    if served(&path, threads)? {
        return Ok(());
    }
    let (mut settings, path) = (settings(a)?, path?);
    settings.inputs = serde_json::to_value(inputs(&a.system, &path)?).expect("a record serialises");
    let verify = verify_paths(a, &path)?;
    let job = ParetoJob {
        verify,
        out: a.out.clone(),
        settings,
        threads,
        path,
        resume: a.resume,
        exact: a.exact,
        nsga2: a.nsga2.then_some(a.nsga2_generations as usize),
    };
    let r = pareto::run(&job, &mut progress(quiet, job.settings.caps)).with_context(|| format!("the sweep into {}", a.out.display()))?;
    print_report(&job, &r);
    report(sources(&a.out, None))
}

/// The files the system flags `s` name, for the records beside results.
fn named(s: &SystemArgs) -> codesign::report::record::Named<'_> {
    codesign::report::record::Named {
        plant_file: s.plant_file.as_deref(),
        system_file: s.system.as_deref(),
        catalogue_file: s.catalogue.as_deref(),
        starts: &s.start,
        map: &s.map,
    }
}

/// What a run on `path` with the system flags `s` is made from.
fn inputs(s: &SystemArgs, path: &EvalPath) -> anyhow::Result<codesign::report::record::Inputs> {
    Ok(path.record(&named(s))?)
}

/// The report's sources for `sweep`: the folders of compare, bode and validate beside it (or
/// `compare`'s own).
fn sources(sweep: &std::path::Path, compare: Option<&std::path::Path>) -> codesign::report::html::Sources {
    let beside = codesign::report::html::Sources::beside(sweep);
    codesign::report::html::Sources { compare: compare.map(Into::into).unwrap_or(beside.compare), ..beside }
}

/// `DIR/NAME` beside the front file `front` (its sweep's folder), or `out` when given.
fn beside_front(front: &std::path::Path, name: &str, out: &Option<PathBuf>) -> PathBuf {
    match out {
        Some(o) => o.clone(),
        None => front.parent().unwrap_or(std::path::Path::new(".")).join(name),
    }
}

/// Writes SWEEP/report/index.html.
pub fn report(src: codesign::report::html::Sources) -> anyhow::Result<()> {
    let f = codesign::report::html::write_report(&src).with_context(|| format!("the report of {}", src.sweep.display()))?;
    println!("wrote {}", f.display());
    Ok(())
}

fn print_report(job: &ParetoJob, r: &ParetoReport) {
    if r.started_fresh {
        println!("note: --resume found no {}: the sweep ran from the beginning", job.out.join("checkpoint.json").display());
    }
    for p in r.files.iter().filter(|p| p.parent() == Some(job.out.as_path())) {
        println!("wrote {}", p.display());
    }
    println!("{:>5} {:>7} {:>7} {:>12}  front", "point", "cap %", "cost %", "FV um/s^2");
    for p in &r.points {
        println!("{:>5} {:>7.1} {:>7.1} {:>12.1}  {}", p.point, p.cap_percent, p.cost_percent, p.fv, if p.nondominated { "*" } else { "" });
    }
    if let Some(e) = &r.exact {
        println!("exact front: {} architectures in {:.1} s; the sweep vs exact at each cap:", e.points.len(), e.seconds);
        for (cap, fv, best, gap) in &e.gaps {
            println!("  cap {cap:>5.1} %: sweep {fv:>10.1}, exact {best:>10.1}, gap {gap:>6.2} %");
        }
        let worst = e.gaps.iter().map(|g| g.3).fold(0.0, f64::max);
        println!("largest gap of the sweep to the exact front: {worst:.2} %");
    }
    let cat = &job.settings.catalogue;
    let at: Vec<String> = r
        .points
        .iter()
        .filter(|p| p.nondominated)
        .filter_map(|p| {
            let keys = codesign::optimise::at_bounds(&p.design, cat);
            (!keys.is_empty()).then(|| format!("point {}: {}", p.point, keys.join(", ")))
        })
        .collect();
    if !at.is_empty() {
        println!("gains at their upper bound (the search space binds there; see --catalogue): {}", at.join("; "));
    }
    for (path, n, worst) in &r.verified {
        println!("verified: the {n} front points re-simulated on the {path} path agree to {worst:.1e} (relative, at most 1e-9)");
    }
    println!("hypervolume against (cost {:.0} %, FV {:.1} um/s^2) [% x um/s^2]:", r.reference[0], r.reference[1]);
    for (name, hv, n) in &r.hypervolumes {
        println!("  {name:<9} {hv:>14.1}  ({n} points)");
    }
    if let Some(t) = &r.traffic {
        println!("{t}");
    }
    let (unstable, how) = r.linearly_unstable;
    println!("linearly unstable designs: {how}; {unstable} found");
    let rate = r.evaluations as f64 / r.seconds.max(1e-9);
    let caps = job.settings.caps;
    println!(
        "pareto: {caps} caps in {:.1} s, {} designs evaluated ({} /s, {}, {} path){}",
        r.seconds,
        r.evaluations,
        per_second(rate),
        r.backend,
        r.path,
        against_paper(&job.settings, r.seconds)
    );
}

/// A rate to three significant figures: a slow plant's 0.709 designs/s is not "0 /s".
fn per_second(rate: f64) -> String {
    let decimals = (2 - rate.abs().max(1e-3).log10().floor() as i32).clamp(0, 5) as usize;
    format!("{rate:.decimals$}")
}

/// The speed-up against the paper's 8 h 18 min, claimed only for the GA with Table 4's
/// settings (the per-architecture method is another algorithm, and says so).
fn against_paper(s: &SweepSettings, seconds: f64) -> String {
    let paper = 8.0 * 3600.0 + 18.0 * 60.0;
    if s.caps == 15 && s.method == Method::Ga && s.ga == GaSettings::default() {
        format!(", {:.0}x faster than the paper's 8 h 18 min", paper / seconds.max(1e-9))
    } else {
        String::new()
    }
}

/// The default sweep's front, run first when `out/pareto/pareto.json` is missing.
fn default_front(quiet: bool) -> anyhow::Result<PathBuf> {
    let out = PathBuf::from("out/pareto");
    let f = out.join("pareto.json");
    if !f.exists() {
        eprintln!("{} is missing: running the default sweep first (codesign pareto --out {})", f.display(), out.display());
        let mut settings = SweepConfig::default().settings(Catalogue::paper().clone())?;
        let path = EvalPath::native();
        settings.inputs = serde_json::to_value(path.record(&Default::default())?).expect("a record serialises");
        let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
        let dir = super::fmus::ensure_default_fmus()?;
        let verify = [2, 3].map(|v| EvalPath::default_fmus(&dir, v)).into();
        let job = ParetoJob { out, settings, threads, path, verify, resume: false, exact: false, nsga2: None };
        let r = pareto::run(&job, &mut progress(quiet, job.settings.caps)).context("the default sweep")?;
        print_report(&job, &r);
    }
    Ok(f)
}

pub fn compare(a: CompareArgs, quiet: bool) -> anyhow::Result<()> {
    let front = match a.front {
        Some(f) => f,
        None => default_front(quiet)?,
    };
    // the system the flags describe, built once: its plant's matrices and its record
    let spec = if a.system.plant_file.is_none() { Some(super::system_options(&a.system)?.spec()?) } else { None };
    let cat = super::catalogue(&a.system)?;
    let plant = match (super::lti_plant(&a.system, spec.as_ref())?, &spec) {
        (Some(p), _) => p,
        // matrices and derivatives hidden (Co-Simulation only): the paper's route, a model
        // identified from a multisine through it
        (None, Some(spec)) => super::said(codesign::jobs::identify::through_fmu(spec, &a.system.map, cat.sample_period)?).ok_or_else(|| {
            anyhow::anyhow!("compare needs a linear plant for its baselines (LQR, closed-loop eigenvalues), and the model identified through the plant FMU does not have the loop's units: give one as --plant-file (`codesign excite --plant FMU`, then `codesign identify`)")
        })?,
        (None, None) => anyhow::bail!("compare needs a linear plant for its baselines: the system has no plant component"),
    };
    let out = beside_front(&front, "compare", &a.out);
    let record = codesign::report::record::PlantRecord::of(a.system.plant_file.as_deref(), spec.as_ref())?;
    let r = codesign::jobs::compare::run(&front, &out, &plant, record, &cat)
        .with_context(|| format!("comparing the baselines with {}", front.display()))?;
    println!("phase-margin gains from the sampled response u(all four) -> zddot:");
    for t in &r.tuned {
        println!(
            "  {:<2} PM {:>2.0} deg: {:>6.2} Hz, |G| = {:>6.2} dB -> kp = {:.5}, ki = {:.5}",
            t.kind, t.pm_deg, t.f_hz, t.gain_db, t.kp, t.ki
        );
    }
    for f in &r.files {
        println!("wrote {}", f.display());
    }
    if r.other_plant {
        println!(
            "note: {} was made on another plant (recorded FVs differ by up to {:.2} % from this plant's): the front below is re-simulated on this one",
            front.display(),
            100.0 * r.recorded_difference
        );
    }
    println!("{:<32} {:>7} {:>10} {:>9}  verdict (linear / simulated)", "design", "cost %", "FV", "rho");
    for b in r.front_rows.iter().chain(&r.baselines) {
        let settles = if b.simulated_settles { "settles" } else { "does not settle" };
        println!("{:<32} {:>7.1} {:>10.0} {:>9.6}  {:?} / {settles}", b.label(), b.cost_percent, b.fv, b.spectral_radius, b.linear);
    }
    println!("compare: {}", r.summary);
    match front.parent() {
        Some(sweep) if sweep.join("pareto.json") == front && !r.other_plant => report(sources(sweep, Some(&out))),
        Some(sweep) if sweep.join("pareto.json") == front => {
            println!("the sweep's report in {} left as it was: this comparison is on another plant", sweep.display());
            Ok(())
        }
        _ => Ok(()),
    }
}

/// `codesign validate`: the front on another plant (its FMU path, or natively on a plant file).
pub fn validate(a: super::args::ValidateArgs) -> anyhow::Result<()> {
    let threads = a.threads as usize;
    let other = validation_path(&a);
    if served(&other, threads)? {
        return Ok(());
    }
    let r = codesign::jobs::validate::run(&a.front, &other?, &named(&a.system), &beside_front(&a.front, "validate", &a.out), threads)
        .with_context(|| format!("validating {}", a.front.display()))?;
    for f in &r.files {
        println!("wrote {}", f.display());
    }
    println!(
        "{:>5} {:>7} {:>12} {:>12} {:>7}  {:<15}  linear closed loop (other)",
        "point", "cost %", "FV model", "FV other", "ratio", "runs stable"
    );
    let yes = |b: bool| if b { "yes" } else { "no" };
    for row in &r.rows {
        println!(
            "{:>5} {:>7.1} {:>12.1} {:>12.1} {:>7.3}  {:<15}  {}",
            row.point,
            row.cost_percent,
            row.model_fv,
            row.other_fv,
            row.ratio(),
            format!("{} / {}", yes(row.stable_model), yes(row.stable_other)),
            codesign::analysis::baseline::verdict_words(row.linear_other)
        );
    }
    let held = r.rows.iter().filter(|x| x.stable_other && x.linear_other.is_some_and(|(_, v)| !v.settles())).count();
    if held > 0 {
        println!(
            "note: {held} point(s) run stable on the other plant only because saturation holds a linearly UNSTABLE loop in a limit cycle"
        );
    }
    let worst = r.rows.iter().map(|x| (x.ratio() - 1.0).abs()).fold(0.0, f64::max);
    println!("validate: {} front points on {}; largest FV change {:.1} %", r.rows.len(), r.path, 100.0 * worst);
    Ok(())
}

/// The plant a front is validated on: natively on a plant file, or the system's FMUs.
fn validation_path(a: &super::args::ValidateArgs) -> anyhow::Result<EvalPath> {
    let s = &a.system;
    super::native_alone(a.native, s)?;
    Ok(if a.native || s.plant_file.is_some() {
        let plant = s.plant_file.as_ref().map(|f| PlantSpec::load(f)).transpose()?;
        EvalPath::Native { plant: plant.map(Box::new), catalogue: Box::new(super::catalogue(s)?) }
    } else {
        let opts = super::system_options(s)?;
        let mut name = match (&s.system, &s.plant) {
            (Some(f), _) => format!("the FMUs of {}", f.display()),
            (None, Some(p)) => format!("plant FMU {}", p.display()),
            (None, None) => format!("the default FMUs (FMI {})", opts.fmi),
        };
        for (k, v) in &s.start {
            name.push_str(&format!(", {k} = {v}"));
        }
        let spec = opts.spec()?;
        let (limits, linear) = limits_and_linear(s, &spec)?;
        EvalPath::Fmu { spec: Box::new(spec), name, isolate: None, limits, linear }
    })
}

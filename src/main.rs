//! `codesign`: the command-line front end. Thin: parsing and printing only.

use codesign::{cosim::System, export, native::NativeLoop, system::SystemSpec};
use std::path::PathBuf;
use suspension_models::Design;

const HELP: &str = "codesign - hardware and control co-design of an active suspension over FMI

USAGE:
    codesign <COMMAND> [OPTIONS]

COMMANDS:
    pareto            The paper's cost/performance sweep: one GA per cost cap (0..100 %)
        --out DIR         pareto.csv, pareto.json, pareto.svg, points/ [default: out/pareto]
        --seed S          [default: 1]; the same seed gives the same table
        --caps N          number of caps [default: 15]
        --population N  --elite N  --crossover-fraction F  --stall N  --tolerance F
        --max-generations N  --max-time S     GA settings [default: the paper's Table 4]
        --config FILE     TOML with any of: seed, caps, population, elite_count,
                          crossover_fraction, max_stall_generations, function_tolerance,
                          max_generations, max_time (flags override it)
        --threads N       evaluation threads [default: all cores]
        --fmu             evaluate through the FMUs (target/fmu, FMI 2.0) instead of natively
        --resume          continue from DIR/checkpoint.json after an interruption
        --exact           also every hardware/architecture combination (46 after removing
                          those equivalent to a cheaper one), gains by a GA restricted to them
                          (population 60): exact.csv/json/svg, and GA vs exact per cap
        --nsga2           also the whole front from one NSGA-II run: nsga2.csv/json/svg
        --nsga2-generations N   [default: 250, population 100]
        Both print the hypervolume of each front against (100 % cost, passive FV).
    run FILE          Simulate any single FMU (.fmu) or SSP system (.ssp), like fmpy simulate;
                      CSV with a quoted header, time first, every Real output
        --start NAME=VALUE  start value (repeat; component.variable in an SSP)
        --stop-time T     [default: the FMU's default experiment, else 1 s; SSP: 30 s]
        --step H          communication step [default: the FMU's, else T/500; SSP: 1 ms]
        --input CSV       inputs by name (time first; values hold until the next row)
        --output CSV      write the result there [default: print it]
    crosscheck export DIR   FMI Cross-Check files per FMU: <Model>_ref.csv, _in.csv, _ref.opt
        --fmu-dir DIR     [default: target/fmu, built if missing]
    ssp export FILE   The default system as an SSP 1.0 archive (FMUs under resources/)
        --fmi 2|3         [default: 2]
    (FMU folders default to $CODESIGN_FMU_DIR, else target/fmu, built there if missing)
    fmu build         Build the FMUs (FMI 2.0 and 3.0, CS and ME) into DIR/fmi2, DIR/fmi3
        --out DIR         output folder [default: target/fmu]
        --plant FILE      plant file (JSON or TOML: A, B, C, D, names, units) for the plant FMU
                          [default: the embedded surrogate of the Haemers et al. rig]
        --lib-dir DIR     use already built libfmu_*.so from DIR instead of running cargo
    fmu descriptions  Write the modelDescription.xml files of the default FMUs
        --out DIR         [default: modelDescription]
        --check           only compare with DIR; fail naming every file that differs
    simulate          Closed loop of one design on the default road; last line: FV = <value> um/s^2
        --system FILE     a system file (TOML; see examples/default_system.toml) [default: embedded]
        --design FILE     TOML with the controller's 18 parameters (missing keys: 0, passive)
        --plant FMU       another plant FMU (any tool's) in place of the system's plant
        --map A=B         plant variable B plays the system's A (repeat; e.g. --map zddot=acc)
        --interface cs|me run the plant as Co-Simulation or Model Exchange [default: cs]
        --solver rk4|dopri5   ME integrator: RK4 with 10 substeps, or adaptive Dopri5
        --order gauss-seidel|jacobi   step order [default: gauss-seidel; see src/cosim.rs]
        --fmu-dir DIR     FMUs to use [default: target/fmu, built if missing]
        --fmi 2|3         FMI version of the FMUs [default: 2]
        --native          the plain-Rust reference loop instead of the FMUs
        --plant-file FILE with --native: a plant file (JSON/TOML) instead of the surrogate
        --out DIR         where simulation.csv and simulation.svg go [default: out/simulate]
    road              The road profile and its actuator disturbances, CSV + SVG
        --seed S          0 = the default road [default: 0]
        --k K             ISO 8608 roughness factor 3..9 [default: 5]
        --out DIR         [default: out/road]

    bode              Frequency response of a plant FMU from each actuator input and from all
                      four together, to zddot and z: simulated (periodic multisine, one DFT bin
                      per frequency) and, for our LTI plant FMUs, analytic (sampled and
                      continuous). bode.csv, bode.svg (published points overlaid), and the
                      phase-margin P/PI gains derived from the simulated response
        --plant FMU       [default: the default plant FMU, FMI 2.0]
        --map A=B         plant variable B plays A (u_fr, u_fl, u_rr, u_rl, z, zddot; repeat)
        --fmin F  --fmax F  --points N   frequency grid [Hz] [default: 1, 100, 40]
        --df F            frequency resolution [Hz]; grid points are multiples [default: 0.25]
        --settle S        simulated time before the analysed windows [s] [default: 3]
        --amplitude A     peak excitation per input [Nm] [default: 0.5]
        --step H          communication step [s] [default: 0.001]
        --excitation multisine|sine   all frequencies at once, or one run each [default: multisine]
        --out DIR         [default: out/bode]
    compare           The co-design front against the paper's baselines (phase-margin P and
                      PI for PM 30/60/90 deg, LQR with Q, R = I and Bryson's rule, full state
                      and with an estimator), each with actuator classes [1,1], [2,2], [3,3]:
                      compare.csv, compare.md, compare.svg (the paper's Figure 16 layout)
        --front FILE      a pareto.json [default: out/pareto/pareto.json; when missing the
                          default sweep runs first, about 5 min on 2 cores]
        --out DIR         [default: out/compare]
                          (the default system: surrogate plant, default road, 2-sample delay,
                          the system the sweep optimises)
    bench             Time one evaluation on the native and FMU paths side by side, and the
                      pool with 1 and 2 threads; last line: bench: native_us=.. fmi2_us=.. ...
        --rounds N        interleaved rounds [default: 20]
        --fmu-dir DIR     [default: target/fmu, built if missing]
        --against DIR     also time the FMUs of DIR (another build) in the same rounds

    -h, --help        this text
";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Err(e) = run(&args) {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

struct Args {
    rest: Vec<String>,
}

impl Args {
    fn flag(&mut self, name: &str) -> bool {
        if let Some(i) = self.rest.iter().position(|a| a == name) {
            self.rest.remove(i);
            true
        } else {
            false
        }
    }
    fn value(&mut self, name: &str) -> Result<Option<String>, String> {
        match self.rest.iter().position(|a| a == name) {
            None => Ok(None),
            Some(i) if i + 1 < self.rest.len() => {
                let v = self.rest.remove(i + 1);
                self.rest.remove(i);
                Ok(Some(v))
            }
            Some(_) => Err(format!("{name} needs a value")),
        }
    }
    /// Every `name A=B` given (the flag repeats), as (A, B); `form` names the two sides.
    fn pairs(&mut self, name: &str, form: &str) -> Result<Vec<(String, String)>, String> {
        let mut out = vec![];
        while let Some(m) = self.value(name)? {
            let (x, y) = m.split_once('=').ok_or_else(|| format!("{name} {m}: expected {form}"))?;
            out.push((x.to_string(), y.to_string()));
        }
        Ok(out)
    }

    /// The number after `name`, if given.
    fn number(&mut self, name: &str) -> Result<Option<f64>, String> {
        self.value(name)?.map(|v| v.parse::<f64>().map_err(|_| format!("{name} {v}: not a number"))).transpose()
    }
    fn done(self) -> Result<(), String> {
        match self.rest.first() {
            None => Ok(()),
            Some(a) => Err(format!("unexpected argument '{a}' (see codesign --help)")),
        }
    }
}

fn run(args: &[String]) -> Result<(), String> {
    if args.is_empty() || args.iter().any(|a| a == "-h" || a == "--help") {
        print!("{HELP}");
        return Ok(());
    }
    let cmd: Vec<&str> = args.iter().take(2).map(String::as_str).collect();
    match cmd.as_slice() {
        ["pareto", ..] => pareto(args[1..].to_vec()),
        ["run", ..] => {
            let mut a = Args { rest: args[1..].to_vec() };
            let stop = a.number("--stop-time")?;
            let step = a.number("--step")?;
            let input = a.value("--input")?.map(PathBuf::from);
            let output = a.value("--output")?.map(PathBuf::from);
            let start = a.pairs("--start", "NAME=VALUE")?;
            let file = a.rest.first().cloned().ok_or("run needs a .fmu or .ssp file")?;
            a.rest.remove(0);
            a.done()?;
            let csv = codesign::run::run(&codesign::run::RunOptions { file: PathBuf::from(file), start, stop, step, input, output: output.clone() })?;
            match output {
                Some(p) => println!("wrote {}", p.display()),
                None => print!("{csv}"),
            }
            Ok(())
        }
        ["crosscheck", "export", ..] => {
            let mut a = Args { rest: args[2..].to_vec() };
            let dir = a.value("--fmu-dir")?.map(PathBuf::from);
            let out = PathBuf::from(a.rest.first().cloned().ok_or("crosscheck export needs an output folder")?);
            a.rest.remove(0);
            a.done()?;
            let dir = match dir {
                Some(d) => d,
                None => ensure_default_fmus()?,
            };
            for p in codesign::crosscheck::export(&dir, &out)? {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
        ["ssp", "export", ..] => {
            let mut a = Args { rest: args[2..].to_vec() };
            let ver = a.value("--fmi")?.unwrap_or_else(|| "2".into());
            let out = PathBuf::from(a.rest.first().cloned().ok_or("ssp export needs an output file (.ssp)")?);
            a.rest.remove(0);
            a.done()?;
            let dir = ensure_default_fmus()?;
            let spec = SystemSpec::default_system(&dir, if ver == "3" { 3 } else { 2 });
            codesign::ssp::write(&spec, &out)?;
            println!("wrote {}", out.display());
            Ok(())
        }
        ["fmu", "build", ..] => {
            let mut a = Args { rest: args[2..].to_vec() };
            let out = PathBuf::from(a.value("--out")?.unwrap_or_else(|| default_fmu_dir().display().to_string()));
            let plant = a.value("--plant")?.map(PathBuf::from);
            let lib_dir = a.value("--lib-dir")?.map(PathBuf::from);
            a.done()?;
            for p in export::build(&export::BuildOptions { out, plant, lib_dir })? {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
        ["fmu", "descriptions", ..] => {
            let mut a = Args { rest: args[2..].to_vec() };
            let out = PathBuf::from(a.value("--out")?.unwrap_or_else(|| "modelDescription".into()));
            let check = a.flag("--check");
            a.done()?;
            if check {
                export::check_descriptions(&out)?;
                println!("{}: all model descriptions match the code", out.display());
            } else {
                export::write_descriptions(&out)?;
                println!("wrote the model descriptions to {}", out.display());
            }
            Ok(())
        }
        ["simulate", ..] => {
            let mut a = Args { rest: args[1..].to_vec() };
            let design = match a.value("--design")? {
                Some(f) => load_design(&PathBuf::from(f))?,
                None => Design::default(),
            };
            let native = a.flag("--native");
            let dir = a.value("--fmu-dir")?.map(PathBuf::from);
            let ver = a.value("--fmi")?.unwrap_or_else(|| "2".into());
            let out = PathBuf::from(a.value("--out")?.unwrap_or_else(|| "out/simulate".into()));
            let system = a.value("--system")?.map(PathBuf::from);
            let plant_file = a.value("--plant-file")?.map(PathBuf::from);
            if plant_file.is_some() && !native {
                return Err("--plant-file goes with --native; for the FMU path export it first (codesign fmu build --plant FILE) and pass --plant FMU".into());
            }
            let plant = a.value("--plant")?.map(PathBuf::from);
            let interface = a.value("--interface")?;
            let solver = a.value("--solver")?;
            let order = a.value("--order")?;
            let map = a.pairs("--map", "SYSTEM_NAME=FMU_NAME")?;
            if ver != "2" && ver != "3" {
                return Err(format!("--fmi {ver}: expected 2 or 3"));
            }
            a.done()?;
            let trace = if native {
                let nl = match &plant_file {
                    Some(f) => NativeLoop::new(&suspension_models::PlantSpec::load(f)?, &suspension_models::RoadParams::default(), 2)?,
                    None => NativeLoop::default_system(),
                };
                nl.run(&design, true)
            } else {
                let dir = match (dir, &system) {
                    (Some(d), _) => d,
                    (None, Some(_)) => PathBuf::new(),
                    (None, None) => ensure_default_fmus()?,
                };
                let mut spec = match &system {
                    Some(f) => SystemSpec::load(f)?,
                    None => SystemSpec::default_system(&dir, if ver == "3" { 3 } else { 2 }),
                };
                if let Some(o) = &order {
                    spec.order = o.clone();
                    spec.validate()?;
                }
                if plant.is_some() || interface.is_some() || solver.is_some() || !map.is_empty() {
                    let comp = spec.components.iter().find(|c| c.name == "plant").ok_or("the system has no component 'plant'")?;
                    let fmu = plant.clone().unwrap_or_else(|| spec.fmu_path(comp));
                    spec.swap("plant", fmu, interface.as_deref(), solver.as_deref(), &map)?;
                }
                let mut sys = System::from_spec(&spec).map_err(|e| e.to_string())?;
                for n in &sys.notes {
                    eprintln!("{n}");
                }
                sys.run(&design, true).map_err(|e| e.to_string())?
            };
            let title = format!("{} path, cost {:.1} %", if native { "native" } else { "FMU" }, design.cost_percent());
            for p in codesign::report::write_trace(&out, &trace, &title)? {
                println!("wrote {}", p.display());
            }
            let m = trace.metrics;
            println!("peak |zddot| = {:.3} mm/s^2, rms effort = {:.5} Nm, cost = {:.2} %", m.peak_zddot, m.rms_effort, design.cost_percent());
            if let Some(k) = trace.unstable_at {
                println!("unstable: |zddot| exceeded the divergence bound at t = {:.3} s", k as f64 * trace.ts);
            }
            println!("FV = {:.3} um/s^2", trace.fv());
            Ok(())
        }
        ["road", ..] => {
            let mut a = Args { rest: args[1..].to_vec() };
            let mut p = suspension_models::RoadParams::default();
            if let Some(s) = a.value("--seed")? {
                p.seed = s.parse().map_err(|_| format!("--seed {s}: expected a whole number >= 0"))?;
            }
            if let Some(k) = a.value("--k")? {
                p.k = k.parse().map_err(|_| format!("--k {k}: expected a number"))?;
                if !(3.0..=9.0).contains(&p.k) {
                    return Err(format!("--k {k}: the ISO 8608 roughness factor is 3..9"));
                }
            }
            let out = PathBuf::from(a.value("--out")?.unwrap_or_else(|| "out/road".into()));
            a.done()?;
            for f in codesign::report::write_road(&out, &p)? {
                println!("wrote {}", f.display());
            }
            Ok(())
        }
        ["bode", ..] => bode(args[1..].to_vec()),
        ["compare", ..] => compare(args[1..].to_vec()),
        ["bench", ..] => {
            let mut a = Args { rest: args[1..].to_vec() };
            let rounds: usize = a.value("--rounds")?.map(|r| r.parse().map_err(|_| format!("--rounds {r}: not a whole number"))).transpose()?.unwrap_or(20);
            let dir = a.value("--fmu-dir")?.map(PathBuf::from);
            let against = a.value("--against")?.map(PathBuf::from);
            a.done()?;
            let dir = match dir {
                Some(d) => d,
                None => ensure_default_fmus()?,
            };
            codesign::bench::run(&dir, rounds.max(1), against.as_deref())
        }
        _ => Err(format!("unknown command '{}' (see codesign --help)", args.join(" "))),
    }
}

fn bode(rest: Vec<String>) -> Result<(), String> {
    let mut a = Args { rest };
    let plant = a.value("--plant")?.map(PathBuf::from);
    let map = a.pairs("--map", "SYSTEM_NAME=FMU_NAME")?;
    let (f_lo, f_hi) = (a.number("--fmin")?.unwrap_or(1.0), a.number("--fmax")?.unwrap_or(100.0));
    let points = a.number("--points")?.unwrap_or(40.0) as usize;
    let d = codesign::frf::SimSettings::default();
    let sim = codesign::frf::SimSettings {
        ts: a.number("--step")?.unwrap_or(d.ts),
        df: a.number("--df")?.unwrap_or(d.df),
        settle: a.number("--settle")?.unwrap_or(d.settle),
        amplitude: a.number("--amplitude")?.unwrap_or(d.amplitude),
        sine: match a.value("--excitation")?.as_deref() {
            None | Some("multisine") => false,
            Some("sine") => true,
            Some(x) => return Err(format!("--excitation {x}: expected multisine or sine")),
        },
    };
    let out = PathBuf::from(a.value("--out")?.unwrap_or_else(|| "out/bode".into()));
    a.done()?;
    let fmu = match plant {
        Some(p) => p,
        None => ensure_default_fmus()?.join("fmi2").join("SuspensionPlant.fmu"),
    };
    let r = codesign::bode::run(&codesign::bode::BodeOptions { fmu, map, f_lo, f_hi, points, sim, out })?;
    for f in &r.files {
        println!("wrote {}", f.display());
    }
    println!("{} frequencies, {} channels; the two analysed windows differ by {:.1e} (relative)", r.simulated.f_hz.len(), codesign::frf::CHANNELS.len(), r.window_mismatch);
    if r.window_mismatch > 1e-3 {
        eprintln!("warning: the response has not settled or the plant is not linear; raise --settle or lower --amplitude");
    }
    println!("phase-margin gains of the acceleration loop, from the simulated response (all four actuators):");
    for t in &r.tuned {
        println!("  {:<2} PM {:>2.0} deg: phase {:>6.1} deg at {:>6.2} Hz, |G| = {:>6.2} dB -> kp = {:.5}, ki = {:.5}", t.kind, t.pm_deg, t.phase_deg, t.f_hz, t.gain_db, t.kp, t.ki);
    }
    match r.difference {
        Some((db, deg)) => println!("bode: simulated vs analytic (sampled), 1-100 Hz: max {db:.2e} dB, {deg:.2e} deg"),
        None => println!("bode: the plant FMU carries no matrices (not one of ours); simulated response only"),
    }
    Ok(())
}

fn compare(rest: Vec<String>) -> Result<(), String> {
    let mut a = Args { rest };
    let front_file = a.value("--front")?.map(PathBuf::from);
    let out = PathBuf::from(a.value("--out")?.unwrap_or_else(|| "out/compare".into()));
    a.done()?;
    let front_file = match front_file {
        Some(f) => f,
        None => {
            let f = PathBuf::from("out/pareto/pareto.json");
            if !f.exists() {
                eprintln!("{} is missing: running the default sweep first (codesign pareto --out out/pareto)", f.display());
                pareto(vec!["--out".into(), "out/pareto".into(), "--quiet".into()])?;
            }
            f
        }
    };
    let text = std::fs::read_to_string(&front_file).map_err(|e| format!("cannot read front file {}: {e}", front_file.display()))?;
    let points: Vec<codesign::pareto::Point> = serde_json::from_str(&text).map_err(|e| format!("front file {}: not a pareto.json ({e})", front_file.display()))?;
    let mut front: Vec<codesign::pareto::Point> = points.into_iter().filter(|p| p.nondominated).collect();
    if front.is_empty() {
        return Err(format!("front file {}: no nondominated points", front_file.display()));
    }
    front.sort_by(|x, y| x.cost_percent.total_cmp(&y.cost_percent));
    // the sweep optimises the default system, so the baselines run on it too
    let (tuned, baselines) = codesign::baseline::all(&suspension_models::PlantSpec::surrogate(), 2)?;
    println!("phase-margin gains from the sampled response u(all four) -> zddot:");
    for t in &tuned {
        println!("  {:<2} PM {:>2.0} deg: {:>6.2} Hz, |G| = {:>6.2} dB -> kp = {:.5}, ki = {:.5}", t.kind, t.pm_deg, t.f_hz, t.gain_db, t.kp, t.ki);
    }
    for f in codesign::compare::write(&out, &front, &baselines)? {
        println!("wrote {}", f.display());
    }
    println!("{:<32} {:>7} {:>10} {:>9}  {}", "baseline", "cost %", "FV", "rho", "verdict (linear / simulated)");
    for b in &baselines {
        println!("{:<32} {:>7.1} {:>10.0} {:>9.6}  {:?} / {}", b.label(), b.cost_percent, b.fv, b.spectral_radius, b.linear, if b.simulated_settles { "settles" } else { "does not settle" });
    }
    println!("compare: {}", codesign::compare::summary(&front, &baselines));
    Ok(())
}

/// `CODESIGN_FMU_DIR`, else the workspace's target/fmu.
fn default_fmu_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("CODESIGN_FMU_DIR") {
        return PathBuf::from(d);
    }
    export::workspace_dir().join("target").join("fmu")
}

/// The default FMUs, built on first use.
fn ensure_default_fmus() -> Result<PathBuf, String> {
    let dir = default_fmu_dir();
    if !dir.join("fmi3").join("RoadDisturbance.fmu").exists() {
        eprintln!("building the default FMUs into {} ...", dir.display());
        export::build(&export::BuildOptions { out: dir.clone(), plant: None, lib_dir: None })?;
    }
    Ok(dir)
}

fn load_design(path: &PathBuf) -> Result<Design, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read design file {}: {e}", path.display()))?;
    let d: Design = toml::from_str(&text).map_err(|e| suspension_models::toml_error(&format!("design file {}", path.display()), &text, &e))?;
    d.validate().map_err(|e| format!("design file {}: {e}", path.display()))?;
    Ok(d)
}

#[derive(serde::Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct SweepConfig {
    seed: Option<u64>,
    caps: Option<usize>,
    population: Option<usize>,
    elite_count: Option<usize>,
    crossover_fraction: Option<f64>,
    max_stall_generations: Option<usize>,
    function_tolerance: Option<f64>,
    max_generations: Option<usize>,
    max_time: Option<f64>,
}

fn pareto(rest: Vec<String>) -> Result<(), String> {
    use codesign::pareto;
    use codesign::pool::{Evaluate, Factory, Pool};
    use std::sync::Arc;
    let mut a = Args { rest };
    let cfg: SweepConfig = match a.value("--config")? {
        Some(f) => {
            let text = std::fs::read_to_string(&f).map_err(|e| format!("cannot read config file {f}: {e}"))?;
            toml::from_str(&text).map_err(|e| suspension_models::toml_error(&format!("config file {f}"), &text, &e))?
        }
        None => SweepConfig::default(),
    };
    fn parse<T: std::str::FromStr>(a: &mut Args, flag: &str) -> Result<Option<T>, String> {
        a.value(flag)?.map(|v| v.parse::<T>().map_err(|_| format!("{flag} {v}: not a valid value"))).transpose()
    }
    let mut ga = codesign::ga::GaSettings::default();
    let seed = parse(&mut a, "--seed")?.or(cfg.seed).unwrap_or(1);
    let caps = parse(&mut a, "--caps")?.or(cfg.caps).unwrap_or(15);
    if let Some(v) = parse(&mut a, "--population")?.or(cfg.population) { ga.population = v; }
    if let Some(v) = parse(&mut a, "--elite")?.or(cfg.elite_count) { ga.elite_count = v; }
    if let Some(v) = parse(&mut a, "--crossover-fraction")?.or(cfg.crossover_fraction) { ga.crossover_fraction = v; }
    if let Some(v) = parse(&mut a, "--stall")?.or(cfg.max_stall_generations) { ga.max_stall_generations = v; }
    if let Some(v) = parse(&mut a, "--tolerance")?.or(cfg.function_tolerance) { ga.function_tolerance = v; }
    if let Some(v) = parse(&mut a, "--max-generations")?.or(cfg.max_generations) { ga.max_generations = v; }
    if let Some(v) = parse(&mut a, "--max-time")?.or(cfg.max_time) { ga.max_time = v; }
    let threads: usize = parse(&mut a, "--threads")?.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    let out = PathBuf::from(a.value("--out")?.unwrap_or_else(|| "out/pareto".into()));
    let fmu = a.flag("--fmu");
    let resume = a.flag("--resume");
    let quiet = a.flag("--quiet");
    let do_exact = a.flag("--exact");
    let do_nsga2 = a.flag("--nsga2");
    let nsga2_gens: usize = parse(&mut a, "--nsga2-generations")?.unwrap_or(250);
    a.done()?;
    let settings = pareto::SweepSettings { caps, seed, ga };
    settings.ga.validate()?;
    let (factory, name): (Factory, &str) = if fmu {
        let dir = ensure_default_fmus()?;
        (Arc::new(move |_| Ok(Box::new(codesign::bench::default_system(&dir, 2)?) as Box<dyn Evaluate>)), "fmu-fmi2")
    } else {
        (Arc::new(|_| Ok(Box::new(NativeLoop::default_system()) as Box<dyn Evaluate>)), "native")
    };
    let pool = Pool::new(threads, factory)?;
    let mut ev = pareto::Evaluator::new(pool, name);
    let sum = pareto::sweep(&settings, &out, resume, &mut ev, !quiet)?;
    for p in pareto::write_outputs(&out, &sum.points)? {
        println!("wrote {}", p.display());
    }
    let native = NativeLoop::default_system();
    for p in sum.points.iter().filter(|p| p.nondominated) {
        let tr = native.run(&p.design, true);
        let dir = out.join("points").join(format!("point_{:02}", p.point));
        let title = format!("point {}: cost {:.1} %, FV {:.0} um/s^2", p.point, p.cost_percent, p.fv);
        codesign::report::write_trace(&dir, &tr, &title)?;
    }
    println!("{:>5} {:>7} {:>7} {:>12}  front", "point", "cap %", "cost %", "FV um/s^2");
    for p in &sum.points {
        println!("{:>5} {:>7.1} {:>7.1} {:>12.1}  {}", p.point, p.cap_percent, p.cost_percent, p.fv, if p.nondominated { "*" } else { "" });
    }
    let passive = NativeLoop::default_system().run(&suspension_models::Design::default(), false).fv();
    let refp = pareto::reference(passive);
    let mut fronts: Vec<(&str, Vec<pareto::Point>)> = vec![("GA sweep", sum.points.iter().filter(|p| p.nondominated).cloned().collect())];
    if do_exact {
        let t = std::time::Instant::now();
        let pop = settings.ga.population.min(60);
        let ga_x = codesign::ga::GaSettings { population: pop, elite_count: (pop / 10).max(1), ..settings.ga.clone() };
        let pts = pareto::exact(&ga_x, seed, &mut ev, !quiet)?;
        for f in pareto::write_named(&out, "exact", &pts)? {
            println!("wrote {}", f.display());
        }
        let front: Vec<pareto::Point> = pts.iter().filter(|p| p.nondominated).cloned().collect();
        println!("exact front: {} combinations in {:.1} s; GA sweep vs exact at each cap:", pts.len(), t.elapsed().as_secs_f64());
        let mut worst: f64 = 0.0;
        for p in &sum.points {
            if let Some(best) = pareto::best_within(&front, p.cap_percent) {
                let gap = (p.fv - best) / best * 100.0;
                worst = worst.max(gap);
                println!("  cap {:>5.1} %: GA {:>10.1}, exact {:>10.1}, gap {:>6.2} %", p.cap_percent, p.fv, best, gap);
            }
        }
        println!("largest gap of the GA to the exact front: {worst:.2} %");
        fronts.push(("exact", front));
    }
    if do_nsga2 {
        let ns = codesign::nsga2::Nsga2Settings { generations: nsga2_gens, ..Default::default() };
        let pts = pareto::nsga2(&ns, seed, &mut ev)?;
        for f in pareto::write_named(&out, "nsga2", &pts)? {
            println!("wrote {}", f.display());
        }
        fronts.push(("NSGA-II", pts));
    }
    println!("hypervolume against (cost {:.0} %, FV {:.1} um/s^2) [% x um/s^2]:", refp[0], refp[1]);
    for (name, f) in &fronts {
        println!("  {name:<9} {:>14.1}  ({} points)", pareto::hypervolume(f, refp), f.len());
    }
    let paper = 8.0 * 3600.0 + 18.0 * 60.0;
    println!(
        "pareto: {} caps in {:.1} s, {} designs evaluated ({:.0} /s, {} thread(s), {} path), {:.0}x faster than the paper's 8 h 18 min",
        caps, sum.seconds, sum.evaluations, sum.evaluations as f64 / sum.seconds.max(1e-9), threads, name, paper / sum.seconds.max(1e-9)
    );
    Ok(())
}

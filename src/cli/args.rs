//! Every command and flag of `codesign`, declared once with its documentation: clap derives
//! the parser and `--help` from these declarations.

use clap::{Args, Parser, Subcommand, ValueEnum};
use codesign::master::system;
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "codesign",
    version,
    about = "Hardware and control co-design of an active car suspension over FMI",
    long_about = "Hardware and control co-design of an active car suspension over FMI, after Haemers et al., \
                  Machines 2021. The default plant is a surrogate of the paper's rig, not its identified model.",
    propagate_version = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// No progress output (results and files are still printed)
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// Megabytes this run may have extracted at once, every FMU and SSP archive together (an SSP
    /// whose components name one FMU extracts it for each)
    #[arg(long, global = true, default_value_t = 1024, value_parser = clap::value_parser!(u64).range(1..=1_048_576))]
    pub max_extract_mb: u64,
    /// Megabytes a model description may have at most
    #[arg(long, global = true, default_value_t = 256, value_parser = clap::value_parser!(u64).range(1..=65_536))]
    pub max_model_description_mb: u64,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// The paper's cost/performance sweep: the best design at each cost cap (0..100 %), every
    /// architecture's gains by BOBYQA (or one GA per cap with --method ga)
    Pareto(ParetoArgs),
    /// Simulate any single FMU (.fmu; FMI 1.0, 2.0 or 3.0) or SSP system (.ssp), like fmpy simulate
    Run(RunArgs),
    /// Closed loop of one design; last line: FV = <value> um/s^2
    Simulate(SimulateArgs),
    /// Frequency response of a plant FMU, and the phase-margin gains from it
    Bode(BodeArgs),
    /// The co-design front against the paper's baselines (P, PI, LQR)
    Compare(CompareArgs),
    /// The road profile and its actuator disturbances, CSV + SVG
    Road(RoadArgs),
    /// One self-contained HTML page of a sweep: SWEEP/report/index.html (also written by pareto)
    Report(ReportArgs),
    /// Build the FMUs, or write their model descriptions
    #[command(subcommand)]
    Fmu(FmuCommand),
    /// Export the default system as an SSP 1.0 archive
    #[command(subcommand)]
    Ssp(SspCommand),
    /// FMI Cross-Check files of our FMUs
    #[command(subcommand)]
    Crosscheck(CrosscheckCommand),
    /// Time one evaluation on the native and FMU paths side by side, and the pool
    Bench(BenchArgs),
    /// Shell completions for bash, zsh, fish, elvish or powershell, on stdout
    Completions {
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Serves evaluations on stdin/stdout for an isolated sweep (started by `pareto`)
    #[command(hide = true)]
    Worker,
    /// Print the hardware catalogue and search space (the paper's, or FILE checked)
    Catalogue {
        #[arg(long, value_name = "FILE")]
        catalogue: Option<PathBuf>,
    },
    /// Re-evaluate a front on another plant: the model-versus-rig table
    Validate(ValidateArgs),
    /// A multisine experiment to play on a rig (CSV), or recorded through a plant FMU
    Excite(ExciteArgs),
    /// A plant model from a periodic experiment's CSV: plant file, report, Figure 4
    Identify(IdentifyArgs),
}

/// An FMI version of our FMUs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Fmi {
    #[value(name = "2")]
    V2,
    #[value(name = "3")]
    V3,
}

impl Fmi {
    pub fn number(self) -> u8 {
        match self {
            Fmi::V2 => 2,
            Fmi::V3 => 3,
        }
    }
}

/// `--method`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Method {
    Arch,
    Ga,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Interface {
    /// Co-Simulation: the FMU steps itself
    Cs,
    /// Model Exchange: the master integrates it
    Me,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Solver {
    /// RK4 with the component's substeps (10) per communication step
    Rk4,
    /// adaptive Dormand-Prince 5(4)
    Dopri5,
    /// adaptive, L-stable Rosenbrock 2(3) (ode23s), for stiff models
    Rosenbrock,
}

impl From<Interface> for system::Interface {
    fn from(i: Interface) -> Self {
        match i {
            Interface::Cs => system::Interface::Cs,
            Interface::Me => system::Interface::Me,
        }
    }
}

impl From<Solver> for system::Solver {
    fn from(s: Solver) -> Self {
        match s {
            Solver::Rk4 => system::Solver::Rk4,
            Solver::Dopri5 => system::Solver::Dopri5,
            Solver::Rosenbrock => system::Solver::Rosenbrock,
        }
    }
}

impl From<Order> for system::Order {
    fn from(o: Order) -> Self {
        match o {
            Order::GaussSeidel => system::Order::GaussSeidel,
            Order::Jacobi => system::Order::Jacobi,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Order {
    /// along the signal flow, from the FMUs' declared direct feedthrough
    GaussSeidel,
    /// every component gets the previous step's values (fmpy.ssp, libcosim)
    Jacobi,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Excitation {
    /// all frequencies at once (Schroeder phases)
    Multisine,
    /// one run per frequency
    Sine,
}

#[derive(Args, Debug)]
pub struct ParetoArgs {
    /// Output folder: pareto.csv, pareto.json, pareto.svg, points/, checkpoint.json
    #[arg(long, default_value = "out/pareto")]
    pub out: PathBuf,
    /// Random seed; the same seed gives the same table [default: 1]
    #[arg(long)]
    pub seed: Option<u64>,
    /// Number of cost caps from 0 % to 100 % [default: 15]
    #[arg(long, value_parser = clap::value_parser!(u64).range(2..=10_000))]
    pub caps: Option<u64>,
    /// How each cap's best is found: `arch`, every architecture once with its gains by BOBYQA
    /// warm-started from its sub-architectures (a few thousand evaluations); `ga`, the paper's
    /// mixed-integer GA per cap (Table 4's settings below; some 10^5 evaluations) [default: arch]
    #[arg(long, value_enum)]
    pub method: Option<Method>,
    /// --method arch: evaluations per architecture, its start candidates included [default: 60]
    #[arg(long, value_parser = clap::value_parser!(u64).range(8..=1_000_000))]
    pub budget: Option<u64>,
    /// --method arch: starts per architecture (the best candidate, then the next ones)
    /// [default: 1]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub starts: Option<u64>,
    #[command(flatten)]
    pub ga: GaArgs,
    /// TOML with any of: seed, caps, method, budget, starts, population, elite_count,
    /// crossover_fraction, max_stall_generations, function_tolerance, max_generations, max_time,
    /// hybrid, allow_unstable (flags override it)
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Let designs whose linear closed loop is unstable compete: saturation can hold such a
    /// loop in a limit cycle whose FV looks good. By default they are infeasible (never
    /// simulated) wherever the plant's linear model is known: a plant file, the surrogate, our
    /// plant FMUs
    #[arg(long)]
    pub allow_unstable: bool,
    /// Evaluation threads [default: all cores; per evaluating rank under mpirun]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// Evaluate through the FMUs (the default system's, FMI --fmi) instead of natively; implied
    /// by --system, --plant, --map, --interface, --solver and --order
    #[arg(long)]
    pub fmu: bool,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Each evaluation thread's FMUs in a worker process: an FMU that crashes, aborts or hangs
    /// fails that design (listed in failed.csv), not the sweep [default: on with --system or
    /// --plant, whose FMUs are not ours]
    #[arg(long, overrides_with = "no_isolate")]
    pub isolate: bool,
    /// FMUs in this process even with --system or --plant
    #[arg(long, overrides_with = "isolate")]
    pub no_isolate: bool,
    /// A native sweep re-simulates its front through the FMUs (FMI 2.0 and 3.0) and fails on a
    /// mismatch above 1e-9; this skips that
    #[arg(long)]
    pub no_verify: bool,
    /// Seconds an isolated evaluation may take before its worker is killed and the design
    /// fails
    #[arg(long, default_value_t = 600.0, value_parser = positive, allow_negative_numbers = true)]
    pub eval_timeout: f64,
    /// Continue from OUT/checkpoint.json after an interruption (same flags); without a
    /// checkpoint the sweep starts from the beginning, so a batch job can always pass it
    #[arg(long)]
    pub resume: bool,
    /// Also the reference front: every architecture (46) with 10x the budget and 3 starts
    /// (exact.csv/json/svg), and the sweep's gap to it per cap
    #[arg(long)]
    pub exact: bool,
    /// Also the whole front from one NSGA-II run (population 100): nsga2.csv/json/svg
    #[arg(long)]
    pub nsga2: bool,
    /// NSGA-II generations
    #[arg(long, default_value_t = 250, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub nsga2_generations: u64,
}

/// The GA's settings [default: the paper's Table 4].
#[derive(Args, Debug)]
pub struct GaArgs {
    /// Population [default: 200]
    #[arg(long, value_parser = clap::value_parser!(u64).range(2..=1_000_000))]
    pub population: Option<u64>,
    /// Elite count [default: 20]
    #[arg(long)]
    pub elite: Option<u64>,
    /// Crossover fraction 0..1 [default: 0.4]
    #[arg(long, value_parser = fraction, allow_negative_numbers = true)]
    pub crossover_fraction: Option<f64>,
    /// Stall generations before a GA stops [default: 10]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub stall: Option<u64>,
    /// Function tolerance of the stall test [default: 1e-10]
    #[arg(long, value_parser = non_negative, allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Generations per GA at most [default: unlimited]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_generations: Option<u64>,
    /// Seconds per GA at most [default: 7200]
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub max_time: Option<f64>,
    /// After each cap's GA, refine the gains of the best design of this many distinct
    /// architectures of its final population by BOBYQA; 0: the GA alone [default: 2]
    #[arg(long, value_parser = clap::value_parser!(u64).range(0..=46))]
    pub hybrid: Option<u64>,
}

#[derive(Args, Debug)]
pub struct RunArgs {
    /// The .fmu or .ssp file
    pub file: PathBuf,
    /// A start value (repeat; component.variable in an SSP; arrays as "1 2 3")
    #[arg(long, value_name = "NAME=VALUE", value_parser = pair)]
    pub start: Vec<(String, String)>,
    /// Start time [s] [default: the default experiment's, else 0]
    #[arg(long, value_parser = number, allow_negative_numbers = true)]
    pub start_time: Option<f64>,
    /// Stop time [s] [default: the default experiment's, else start + 1 s]
    #[arg(long, value_parser = number, allow_negative_numbers = true)]
    pub stop_time: Option<f64>,
    /// Communication step = output interval [s] [default: the default experiment's, else
    /// (stop - start)/500; shortened to the run; the last step ends at the stop time]
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub step: Option<f64>,
    /// Relative tolerance, passed to the FMU and used by the adaptive ME integrators
    /// [default: the default experiment's; integrator 1e-6]
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Co-Simulation or Model Exchange [default: cs when the FMU has it]
    #[arg(long, value_enum)]
    pub interface: Option<Interface>,
    /// Model Exchange integrator [default: dopri5]
    #[arg(long, value_enum)]
    pub solver: Option<Solver>,
    /// Variables to record, any causality: comma-separated or the flag repeated; a comma inside
    /// brackets stays in the name (A[1,2]); an array named whole gives every element
    /// [default: every output of a number or Boolean type]
    #[arg(long, value_name = "NAME,...", value_parser = name_list)]
    pub output_variables: Vec<NameList>,
    /// Communication steps a run may take at most
    #[arg(long, default_value_t = system::DEFAULT_MAX_STEPS)]
    pub max_steps: u64,
    /// Wall-clock seconds the run may take at most: an FMU call that never returns ends it
    /// with an error (as pareto's --eval-timeout ends an evaluation) [default: no limit]
    #[arg(long, value_name = "SECONDS", value_parser = positive, allow_negative_numbers = true)]
    pub timeout: Option<f64>,
    /// No rows at events: by default a Model Exchange FMU gets a row before and one after
    /// each event, at the event time (as FMPy's record_events), so a bounce shows where it was
    #[arg(long)]
    pub no_event_rows: bool,
    /// Inputs by name (CSV, time first; numbers or true/false; values hold until the next row)
    #[arg(long, value_name = "CSV")]
    pub input: Option<PathBuf>,
    /// Write the result there [default: print it]
    #[arg(long, value_name = "CSV")]
    pub output: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// TOML with the controller's 18 parameters (missing keys: 0, the passive rig); each
    /// front point's folder has one (design.toml)
    #[arg(long, value_name = "FILE", conflicts_with = "front")]
    pub design: Option<PathBuf>,
    /// A front (pareto.json, exact.json, ...): simulate its point --point
    #[arg(long, value_name = "FILE", requires = "point")]
    pub front: Option<PathBuf>,
    /// The point of --front to simulate (the number in its table and in points/point_NN)
    #[arg(long, value_name = "N", requires = "front")]
    pub point: Option<usize>,
    #[command(flatten)]
    pub system: SystemArgs,
    /// The plain-Rust reference loop instead of the FMUs (implied by --plant-file)
    #[arg(long)]
    pub native: bool,
    /// Where simulation.csv and simulation.svg go
    #[arg(long, default_value = "out/simulate")]
    pub out: PathBuf,
}

/// The system a command runs on.
#[derive(Args, Debug)]
pub struct SystemArgs {
    /// A system file (TOML; see examples/default_system.toml) [default: the embedded one]
    #[arg(long, value_name = "FILE")]
    pub system: Option<PathBuf>,
    /// Another plant FMU (any tool's) in place of the system's component "plant"
    #[arg(long, value_name = "FMU")]
    pub plant: Option<PathBuf>,
    /// Plant variable B plays the system's A (repeat; e.g. --map zddot=acc)
    #[arg(long, value_name = "A=B", value_parser = pair)]
    pub map: Vec<(String, String)>,
    /// Run the plant as Co-Simulation or Model Exchange [default: the system file's, cs]
    #[arg(long, value_enum)]
    pub interface: Option<Interface>,
    /// Model Exchange integrator [default: rk4]
    #[arg(long, value_enum)]
    pub solver: Option<Solver>,
    /// Step order [default: gauss-seidel]
    #[arg(long, value_enum)]
    pub order: Option<Order>,
    /// FMUs of the embedded default system [default: $CODESIGN_FMU_DIR, else target/fmu, built if missing]
    #[arg(long, value_name = "DIR")]
    pub fmu_dir: Option<PathBuf>,
    /// FMI version of the default system's FMUs
    #[arg(long, value_enum, default_value = "2")]
    pub fmi: Fmi,
    /// A start value (repeat): component.variable=VALUE, or a plant variable's NAME=VALUE
    #[arg(long, value_name = "NAME=VALUE", value_parser = pair)]
    pub start: Vec<(String, String)>,
    /// An LTI plant file (JSON/TOML: A, B, C, D, names, units) on the native path instead of
    /// the surrogate
    #[arg(long, value_name = "FILE", conflicts_with_all = ["system", "plant", "map", "interface", "solver", "order", "start"])]
    pub plant_file: Option<PathBuf>,
    /// The hardware catalogue and search space (TOML; `codesign catalogue` prints the
    /// default) [default: the paper's]
    #[arg(long, value_name = "FILE")]
    pub catalogue: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct BodeArgs {
    /// The plant: the system's component "plant" (--plant FMU, --system FILE, --map for the
    /// roles u_fr, u_fl, u_rr, u_rl, z, zddot, --start for its parameters)
    #[command(flatten)]
    pub system: SystemArgs,
    /// Lowest frequency [Hz]
    #[arg(long, default_value_t = 1.0, value_parser = positive, allow_negative_numbers = true)]
    pub fmin: f64,
    /// Highest frequency [Hz]
    #[arg(long, default_value_t = 100.0, value_parser = positive, allow_negative_numbers = true)]
    pub fmax: f64,
    /// Frequencies on the grid (log-spaced, rounded to multiples of --df)
    #[arg(long, default_value_t = 40, value_parser = clap::value_parser!(u64).range(2..=10_000))]
    pub points: u64,
    /// Frequency resolution [Hz]; grid points are multiples of it
    #[arg(long, default_value_t = 0.25, value_parser = positive, allow_negative_numbers = true)]
    pub df: f64,
    /// Simulated time before the analysed windows [s]
    #[arg(long, default_value_t = 3.0, value_parser = non_negative, allow_negative_numbers = true)]
    pub settle: f64,
    /// Peak excitation per input [Nm]
    #[arg(long, default_value_t = 0.5, value_parser = positive, allow_negative_numbers = true)]
    pub amplitude: f64,
    /// Communication step [s]
    #[arg(long, default_value_t = 0.001, value_parser = positive, allow_negative_numbers = true)]
    pub step: f64,
    /// All frequencies at once, or one run each
    #[arg(long, value_enum, default_value = "multisine")]
    pub excitation: Excitation,
    /// Where bode.csv, bode.svg and bode.md go [default: out/pareto/bode, where the default
    /// sweep's report finds it; a sweep's report reads SWEEP/bode]
    #[arg(long, default_value = "out/pareto/bode")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// The front (a pareto.json) [default: out/pareto/pareto.json]
    #[arg(long, value_name = "FILE", default_value = "out/pareto/pareto.json")]
    pub front: PathBuf,
    /// The other plant and its system (--plant FMU, --system, --start, --plant-file, ...)
    #[command(flatten)]
    pub system: SystemArgs,
    /// Evaluate the other plant natively (implied by --plant-file)
    #[arg(long)]
    pub native: bool,
    /// Evaluation threads, each with its own instances of the other plant's FMUs (one by
    /// default: an FMU from another tool, e.g. pythonfmu's, may not take two in one process;
    /// under mpirun, per rank)
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: u64,
    /// Where validate.csv, validate.md and validate.svg go [default: validate/ beside the
    /// front, where the sweep's report finds it]
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// The sweep's folder (pareto.json, run.json, points/)
    #[arg(long, default_value = "out/pareto")]
    pub sweep: PathBuf,
    /// `codesign compare`'s folder: the baselines, marked on the front (left out when missing,
    /// refused when made from another front) [default: SWEEP/compare]
    #[arg(long)]
    pub compare: Option<PathBuf>,
    /// `codesign bode`'s folder: the frequency response (left out when missing, marked when of
    /// another plant than the sweep's) [default: SWEEP/bode]
    #[arg(long)]
    pub bode: Option<PathBuf>,
    /// `codesign validate`'s folder: the validation table (left out when missing, refused when
    /// made from another front) [default: SWEEP/validate]
    #[arg(long)]
    pub validate: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// A pareto.json [default: out/pareto/pareto.json; when missing the default sweep runs first]
    #[arg(long, value_name = "FILE")]
    pub front: Option<PathBuf>,
    /// The plant the front was optimised on: an LTI one, a plant file (--plant-file), one of our
    /// plant FMUs (they carry their matrices) or an FMU with Model Exchange (linearised at
    /// t = 0); and the catalogue
    #[command(flatten)]
    pub system: SystemArgs,
    /// Where compare.csv, compare.md and compare.svg go [default: compare/ beside the front,
    /// where the sweep's report finds it]
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct RoadArgs {
    /// 0 = the default road
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// ISO 8608 roughness factor, 3..9
    #[arg(long, default_value_t = 5.0, value_parser = roughness, allow_negative_numbers = true)]
    pub k: f64,
    #[arg(long, default_value = "out/road")]
    pub out: PathBuf,
}

#[derive(Subcommand, Debug)]
pub enum FmuCommand {
    /// Build the FMUs (FMI 2.0 and 3.0, CS and ME) into OUT/fmi2, OUT/fmi3
    Build {
        /// Output folder [default: $CODESIGN_FMU_DIR, else target/fmu]
        #[arg(long)]
        out: Option<PathBuf>,
        /// Plant file (JSON or TOML: A, B, C, D, names, units) for the plant FMU
        /// [default: the embedded surrogate of the Haemers et al. rig]
        #[arg(long, value_name = "FILE")]
        plant: Option<PathBuf>,
        /// Use the libfmu_*.so already built in DIR instead of running cargo
        #[arg(long, value_name = "DIR")]
        lib_dir: Option<PathBuf>,
        /// States the plant may have at most (its FMU carries A as n^2 parameters)
        #[arg(long, default_value_t = suspension_models::plant::DEFAULT_MAX_STATES as u64, value_parser = clap::value_parser!(u64).range(1..=5000))]
        max_states: u64,
    },
    /// Write the modelDescription.xml files of the default FMUs
    Descriptions {
        #[arg(long, default_value = "modelDescription")]
        out: PathBuf,
        /// Only compare with OUT; fail naming every file that differs
        #[arg(long)]
        check: bool,
    },
}

#[derive(Subcommand, Debug)]
pub enum SspCommand {
    /// The default system as an SSP 1.0 archive (FMUs under resources/)
    Export {
        /// The .ssp to write
        file: PathBuf,
        #[arg(long, value_enum, default_value = "2")]
        fmi: Fmi,
        /// The controller's design (a design.toml) bound to its component as parameter values,
        /// so that another SSP tool runs that closed loop [default: the passive rig]
        #[arg(long, value_name = "FILE")]
        design: Option<PathBuf>,
    },
}

#[derive(Subcommand, Debug)]
pub enum CrosscheckCommand {
    /// <Model>_ref.csv, _in.csv, _ref.opt per FMU and FMI version
    Export {
        /// Output folder
        dir: PathBuf,
        /// The FMUs [default: $CODESIGN_FMU_DIR, else target/fmu, built if missing]
        #[arg(long, value_name = "DIR")]
        fmu_dir: Option<PathBuf>,
    },
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Interleaved rounds
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub rounds: u64,
    /// The FMUs [default: $CODESIGN_FMU_DIR, else target/fmu, built if missing]
    #[arg(long, value_name = "DIR")]
    pub fmu_dir: Option<PathBuf>,
    /// Also time the FMUs of DIR (another build) in the same rounds
    #[arg(long, value_name = "DIR")]
    pub against: Option<PathBuf>,
}

/// The refinement's criterion (`identify --criterion`).
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Criterion {
    /// output error on the periodic spectra, each line weighted by its measured noise (the
    /// maximum-likelihood fit for periodic data with white noise per line)
    Oe,
    /// then the one-step prediction error of the innovations form in the time domain (adds
    /// a Kalman gain: for coloured noise)
    Pem,
}

/// How the inputs of `excite` share the frequency lines.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Layout {
    /// each line excites one input (lines dealt round-robin): a non-parametric FRF per input
    Disjoint,
    /// every input on every line, independent random phases (only the model separates them)
    Random,
    /// the same signal on every input: the response to all of them together
    Same,
}

#[derive(Args, Debug)]
pub struct ExciteArgs {
    /// The CSV written: time [s], the inputs, then the outputs when --plant records them
    #[arg(long, value_name = "FILE", default_value = "out/excite/experiment.csv")]
    pub out: PathBuf,
    /// The input channels (the plant FMU's input variables)
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "u_fr,u_fl,u_rr,u_rl")]
    pub inputs: Vec<String>,
    /// The inputs' unit in the header (`u_fr [Nm]`) when no --plant declares theirs
    #[arg(long, value_name = "UNIT", default_value = "Nm")]
    pub input_unit: String,
    /// Lowest excited frequency [Hz] (rounded up to the period's grid, 1/--period)
    #[arg(long, default_value_t = 0.1, value_parser = positive, allow_negative_numbers = true)]
    pub fmin: f64,
    /// Highest excited frequency [Hz] (below the Nyquist frequency, 0.5/--ts)
    #[arg(long, default_value_t = 200.0, value_parser = positive, allow_negative_numbers = true)]
    pub fmax: f64,
    /// Period of the multisine [s]: the frequency resolution is 1/period
    #[arg(long, default_value_t = 10.0, value_parser = positive, allow_negative_numbers = true)]
    pub period: f64,
    /// Periods in the record (identify leaves out the first as the transient)
    #[arg(long, default_value_t = 6, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub periods: u64,
    /// Peak of each input [input unit, Nm for our actuators]
    #[arg(long, default_value_t = 0.5, value_parser = positive, allow_negative_numbers = true)]
    pub amplitude: f64,
    /// Sample time [s]
    #[arg(long, default_value_t = 0.001, value_parser = positive, allow_negative_numbers = true)]
    pub ts: f64,
    /// Seed of the random phases (and of the measurement noise)
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// How the inputs share the lines
    #[arg(long, value_enum, default_value = "disjoint")]
    pub layout: Layout,
    /// Record the outputs through this plant FMU (any tool's), as a rig's log would have them
    #[arg(long, value_name = "FMU")]
    pub plant: Option<PathBuf>,
    /// The outputs recorded (with --plant)
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "z,zddot", requires = "plant")]
    pub outputs: Vec<String>,
    /// Measurement noise added to each output, in dB below its rms (with --plant) [default: none]
    #[arg(long, value_name = "DB", value_parser = number, allow_negative_numbers = true, requires = "plant")]
    pub snr_db: Option<f64>,
    /// A start value of the plant FMU (repeat)
    #[arg(long, value_name = "NAME=VALUE", value_parser = pair, requires = "plant")]
    pub start: Vec<(String, String)>,
    /// Run the plant as Co-Simulation or Model Exchange [default: cs when it has it]
    #[arg(long, value_enum, requires = "plant")]
    pub interface: Option<Interface>,
    /// Model Exchange integrator [default: rk4]
    #[arg(long, value_enum, requires = "plant")]
    pub solver: Option<Solver>,
}

#[derive(Args, Debug)]
pub struct IdentifyArgs {
    /// The experiment: CSV with a time column and the inputs and outputs (codesign excite's
    /// format; a header may give units as `name [unit]`)
    pub data: PathBuf,
    /// Model order (states) [default: chosen among 1..=--max-order, the least Akaike
    /// criterion; identify.md tabulates every order tried]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=50))]
    pub order: Option<u64>,
    /// The highest order tried when --order is not given
    #[arg(long, default_value_t = sysid::identify::MAX_ORDER as u64, value_parser = clap::value_parser!(u64).range(1..=50), conflicts_with = "order")]
    pub max_order: u64,
    /// What the model is refined on after the subspace step
    #[arg(long, value_enum, default_value = "oe")]
    pub criterion: Criterion,
    /// Where plant.json, identify.md, frf.csv and figure4.svg go
    #[arg(long, default_value = "out/identify")]
    pub out: PathBuf,
    /// The input columns
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "u_fr,u_fl,u_rr,u_rl")]
    pub inputs: Vec<String>,
    /// The output columns
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "z,zddot")]
    pub outputs: Vec<String>,
    /// The sample time the data must have [s] [default: the time column's]
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub ts: Option<f64>,
    /// The excitation's period [s] [default: found from the inputs]
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub period: Option<f64>,
    /// Leading periods left out as the transient
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(0..=1000))]
    pub skip_periods: u64,
    /// Share of the remaining periods kept (the last ones) for validation
    #[arg(long, default_value_t = 0.2, value_parser = fraction, allow_negative_numbers = true)]
    pub validation_fraction: f64,
    /// Estimate a direct feedthrough D [default: D = 0, as for a sampled physical plant]
    #[arg(long)]
    pub feedthrough: bool,
    /// Block rows of the subspace step [default: 2 order + 2]
    #[arg(long, value_parser = clap::value_parser!(u64).range(2..=200))]
    pub block_rows: Option<u64>,
    /// Levenberg-Marquardt iterations at most
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(0..=10_000))]
    pub max_iterations: u64,
    /// The band of the reported FRF error [Hz]
    #[arg(long, value_name = "LO,HI", value_parser = band, default_value = "1,100")]
    pub band: (f64, f64),
    /// Units of columns whose header gives none (`z [mm]` in the header is the other way):
    /// NAME=UNIT, comma-separated or repeated
    #[arg(long, value_name = "NAME=UNIT", value_parser = pair, value_delimiter = ',')]
    pub units: Vec<(String, String)>,
}

fn number(s: &str) -> Result<f64, String> {
    let x: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("'{s}' is not a finite number"))
    }
}

fn positive(s: &str) -> Result<f64, String> {
    number(s).and_then(|x| if x > 0.0 { Ok(x) } else { Err(format!("{x} must be positive")) })
}

fn non_negative(s: &str) -> Result<f64, String> {
    number(s).and_then(|x| if x >= 0.0 { Ok(x) } else { Err(format!("{x} must be zero or more")) })
}

fn fraction(s: &str) -> Result<f64, String> {
    number(s).and_then(|x| if (0.0..=1.0).contains(&x) { Ok(x) } else { Err(format!("{x} must be in 0..1")) })
}

fn roughness(s: &str) -> Result<f64, String> {
    number(s).and_then(|x| if (3.0..=9.0).contains(&x) { Ok(x) } else { Err(format!("{x}: the ISO 8608 roughness factor is 3..9")) })
}

fn band(s: &str) -> Result<(f64, f64), String> {
    let (lo, hi) = s.split_once(',').ok_or_else(|| format!("'{s}' is not of the form LO,HI"))?;
    let (lo, hi) = (positive(lo.trim())?, positive(hi.trim())?);
    if lo < hi {
        Ok((lo, hi))
    } else {
        Err(format!("'{s}': LO must be below HI"))
    }
}

fn pair(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((a, b)) if !a.is_empty() => Ok((a.to_string(), b.to_string())),
        _ => Err(format!("'{s}' is not of the form A=B")),
    }
}

/// Names given in one flag.
#[derive(Clone, Debug)]
pub struct NameList(pub Vec<String>);

/// Comma-separated names; commas inside brackets or quotes belong to the name (`A[1,2]`,
/// `"a,b"`).
fn name_list(s: &str) -> Result<NameList, String> {
    let (mut out, mut cur, mut depth, mut quoted) = (vec![], String::new(), 0i32, false);
    for c in s.chars() {
        match c {
            '"' => quoted = !quoted,
            '[' if !quoted => {
                depth += 1;
                cur.push(c);
            }
            ']' if !quoted => {
                depth -= 1;
                cur.push(c);
            }
            ',' if depth == 0 && !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    if quoted || depth != 0 {
        return Err(format!("'{s}': an unclosed {}", if quoted { "quote" } else { "bracket" }));
    }
    out.push(cur);
    let names: Vec<String> = out.into_iter().map(|n| n.trim().to_string()).collect();
    match names.iter().find(|n| n.is_empty()) {
        Some(_) => Err(format!("'{s}': an empty name (two commas, or one at an end)")),
        None => Ok(NameList(names)),
    }
}

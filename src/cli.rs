//! The command line: `demx run`, `demx gen`, `demx verify`, `demx calibrate`, `demx bench`,
//! `demx pack`, `demx check`.
//!
//! Exit codes: 0 ok, 1 the run (or a comparison) failed, 2 bad input.

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use crate::case::Case;
use crate::engine::external::Translator;
use crate::engine::{lammps, liggghts, native, yade};
use crate::error::{Error, Result};
use crate::io::packing::write_packing;
use crate::run_folder::RunFolder;
use crate::verify;

/// demx: a DEM solver for spheres and a cross-validation harness for LIGGGHTS and YADE.
#[derive(Parser, Debug)]
#[command(name = "demx", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The verbs.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a case and write its run folder (case, log, metrics.json, series, snapshots, VTK),
    /// or continue a stopped native run from its newest checkpoint with `--resume DIR`.
    Run {
        /// The case file (TOML); with --resume, by default the one the run was started with.
        #[arg(required_unless_present = "resume")]
        case: Option<PathBuf>,
        /// The run folder (default: runs/NAME).
        #[arg(long, conflicts_with = "resume")]
        out: Option<PathBuf>,
        /// Continue the native run in this run folder from its newest checkpoint
        /// (`output.checkpoint_interval`); the case must be unchanged.
        #[arg(long, value_name = "DIR")]
        resume: Option<PathBuf>,
        /// Stop a native run when a contact overlaps by more than this fraction of the smaller
        /// radius.
        #[arg(long, value_name = "FRACTION", default_value_t = native::guard::DEFAULT_MAX_OVERLAP)]
        max_overlap: f64,
        /// Threads for the native engine (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Print only errors.
        #[arg(long)]
        quiet: bool,
        /// Which engine runs it.
        #[arg(long, value_enum, default_value_t = EngineKind::Native)]
        engine: EngineKind,
        /// Wall-clock limit for an external engine, s.
        #[arg(long, default_value_t = 3600)]
        time_limit: u64,
        /// MPI ranks for LIGGGHTS or LAMMPS (more than one: `mpirun --allow-run-as-root -np N
        /// liggghts|lmp`).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
        np: u64,
    },
    /// Write another engine's input for a case: a LIGGGHTS deck (`demx gen liggghts CASE --out
    /// DIR`), a YADE script with its case.json (`demx gen yade CASE --out DIR`) or a LAMMPS deck
    /// (`demx gen lammps CASE --out DIR`). With `--check`, compare the committed inputs of every
    /// case in verification/cases with what the generators write now: the LIGGGHTS decks in
    /// liggghts_inputs/, the YADE scripts in yade_scripts/ and the LAMMPS decks in
    /// lammps_inputs/ (exit 1 naming each file that differs).
    Gen {
        /// The engine: liggghts, yade or lammps.
        #[arg(value_enum)]
        engine: Option<GenEngine>,
        /// The case file (TOML).
        case: Option<PathBuf>,
        /// The folder to write the deck into.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Compare liggghts_inputs/, yade_scripts/ and lammps_inputs/ with the generators'
        /// output for every case in verification/cases.
        #[arg(long)]
        check: bool,
        /// Rewrite liggghts_inputs/, yade_scripts/ and lammps_inputs/ from verification/cases.
        #[arg(long, conflicts_with = "check")]
        update: bool,
    },
    /// Generate (and settle, if the case asks) a case's particles and save them as a packing
    /// file that a case can load with `kind = "file"`.
    Pack {
        /// The case file (TOML).
        case: PathBuf,
        /// The packing file to write (CSV).
        #[arg(long)]
        out: PathBuf,
        /// Threads for settling.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Run a verification suite (default: the quick suite) in every engine it names, compare
    /// the results with each other and with analytic and published references, and write
    /// report.md, report.html, summary.json and junit.xml. Exit 0 if nothing failed, 1 if a comparison
    /// failed or stayed inconclusive, or an engine the suite needs is not installed (unless
    /// excluded by name with --engines or --allow-missing), 2 for bad input.
    Verify {
        /// The suite file (default: verification/quick.toml).
        suite: Option<PathBuf>,
        /// The engines to run, comma-separated (default: all; the others are excluded and
        /// reported as skipped).
        #[arg(long, value_delimiter = ',')]
        engines: Option<Vec<String>>,
        /// Engines that may be missing, comma-separated: skipped (and reported so) when not
        /// installed, instead of failing the run.
        #[arg(long, value_delimiter = ',', value_name = "ENGINES")]
        allow_missing: Option<Vec<String>>,
        /// The output folder (default: runs/verify-SUITE).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Runs in parallel (default: the free cores; never more).
        #[arg(long)]
        jobs: Option<usize>,
        /// Wall-clock limit of one external run, s.
        #[arg(long, default_value_t = 1800)]
        time_limit: u64,
        /// Print only the table.
        #[arg(long)]
        quiet: bool,
    },
    /// Time the same cases in native (1 and 2 threads), LIGGGHTS and LAMMPS (1 and 2 ranks) and
    /// YADE (1 thread) from one natively settled packing; write bench.json and bench.md.
    Bench(BenchArgs),
    /// One native timing of `demx bench`, in a process of its own so that its peak resident set
    /// is the run's alone (started by `demx bench`, not by hand).
    #[command(hide = true)]
    BenchNative(crate::bench::NativeChild),
    /// Calibrate contact parameters.
    ///
    /// `demx calibrate SPEC`: fit contact parameters to measured targets (a calibration spec)
    /// with native runs; write calibration.json, convergence and target plots, the fitted cases
    /// and their LIGGGHTS and YADE translations. Exit 0 when every target is reached, 1 when not
    /// (the best point is written all the same), 2 for bad input.
    ///
    /// `demx calibrate --from-targets FILE`: translate physical targets (restitution, collision
    /// time or stiffness, E and ν, friction) into every pair's parameters, native and as
    /// LIGGGHTS lines, YADE materials and LAMMPS lines; write translation.json,
    /// translation.md, liggghts_params_LAW.in, yade_materials_LAW.py and lammps_params_LAW.in,
    /// and print the table. `--confirm` then runs each pair's normal impact in native, LIGGGHTS,
    /// YADE and LAMMPS and checks e within 1e-3 and t_c within 1 % (exit 1 if one fails).
    Calibrate {
        /// The calibration spec (TOML).
        #[arg(
            required_unless_present = "from_targets",
            conflicts_with = "from_targets"
        )]
        spec: Option<PathBuf>,
        /// A targets file (TOML) to translate instead of fitting.
        #[arg(long, value_name = "FILE")]
        from_targets: Option<PathBuf>,
        /// The output folder (default: runs/calibrate-NAME).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Simulations in parallel (default: the free cores; never more). Fitting only.
        #[arg(long, conflicts_with = "from_targets")]
        jobs: Option<usize>,
        /// Evaluations at most (default: the spec's fit.budget). Fitting only.
        #[arg(long, conflicts_with = "from_targets")]
        budget: Option<usize>,
        /// Run the fitted (or translated) set in LIGGGHTS and YADE and report each target per
        /// engine.
        #[arg(long)]
        confirm: bool,
        /// Wall-clock limit of one external run (--confirm), s.
        #[arg(long, default_value_t = 1800)]
        time_limit: u64,
        /// Print only the result. Fitting only.
        #[arg(long, conflicts_with = "from_targets")]
        quiet: bool,
    },
    /// Check a case file and print its time-step report, without running it.
    Check {
        /// The case file (TOML).
        case: PathBuf,
    },
}

/// `demx bench`'s command line.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// The case files (default: the dense bed, benches/dense-bed/bed.toml, and the hopper
    /// verification/cases/hopper_small.toml).
    cases: Vec<PathBuf>,
    /// Particles of a case inserted in a box or a cylinder, the dense bed or a hopper's bin
    /// (default: the case's own count; a mill's charge keeps its own).
    #[arg(long)]
    particles: Option<usize>,
    /// Steps timed in each engine.
    #[arg(long, default_value_t = 2000)]
    steps: u64,
    /// The output folder.
    #[arg(long, default_value = "runs/bench")]
    out: PathBuf,
    /// Time the native engine only.
    #[arg(long)]
    native_only: bool,
    /// Rounds: every engine configuration once per round, round after round; bench.md and
    /// bench.json then add each configuration's median, range and median ratio to native.
    #[arg(long, default_value_t = 1)]
    repeat: usize,
    /// Build the dense bed of `--particles` in this many equal layers: one layer is
    /// settled, copied upward this many times and the stack settled again (a bed too deep
    /// to settle from one pour: the growth series' 80,000 and 320,000 spheres).
    #[arg(long, default_value_t = 1)]
    layers: usize,
    /// An external engine not to time (`liggghts`, `yade` or `lammps`; repeat the option
    /// for several): its rows are left out, not failed.
    #[arg(long, value_parser = ["liggghts", "yade", "lammps"])]
    exclude: Vec<String>,
}

/// The engines `demx run` can use.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum EngineKind {
    /// demx's own solver.
    Native,
    /// LIGGGHTS 3.8 (the `liggghts` executable).
    Liggghts,
    /// YADE 2023.02 (the `yade` executable, one thread).
    Yade,
    /// LAMMPS 29 Sep 2021 with GRANULAR (the `lmp` executable).
    Lammps,
}

/// The engines `demx gen` writes decks for.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum GenEngine {
    /// LIGGGHTS 3.8.
    Liggghts,
    /// YADE 2023.02 (script.py + case.json).
    Yade,
    /// LAMMPS 29 Sep 2021 (in.lammps + data.lammps).
    Lammps,
}

/// Runs the command line and returns the exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match execute(cli.command) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("demx: {e}");
            e.exit_code()
        }
    }
}

/// The most threads `--threads` may ask for, as a multiple of the machine's cores: a few more
/// threads than cores can help a test exercise the parallel paths, thousands only thrash.
pub const MAX_THREADS_PER_CORE: usize = 4;

fn threads_or_default(t: Option<usize>) -> Result<usize> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    match t {
        Some(0) => Err(Error::usage("--threads", "must be ≥ 1")),
        Some(n) if n > MAX_THREADS_PER_CORE * cores => Err(Error::usage(
            "--threads",
            format!(
                "{n} is more than {MAX_THREADS_PER_CORE} × the {cores} cores of this machine \
                 ({})",
                MAX_THREADS_PER_CORE * cores
            ),
        )),
        Some(n) => Ok(n),
        None => Ok(cores),
    }
}

/// Executes one verb.
pub fn execute(cmd: Command) -> Result<()> {
    match cmd {
        Command::Run {
            case,
            out,
            resume,
            max_overlap,
            threads,
            quiet,
            engine,
            time_limit,
            np,
        } => run_command(
            case,
            out,
            resume,
            max_overlap,
            threads,
            quiet,
            engine,
            time_limit,
            np,
        ),
        Command::Gen {
            engine,
            case,
            out,
            check,
            update,
        } => {
            if update {
                return gen_update();
            }
            gen(engine, case, out, check)
        }
        Command::Pack { case, out, threads } => pack_command(&case, &out, threads),
        Command::Verify {
            suite,
            engines,
            allow_missing,
            out,
            jobs,
            time_limit,
            quiet,
        } => verify_command(suite, engines, allow_missing, out, jobs, time_limit, quiet),
        Command::Bench(b) => bench_command(b),
        Command::BenchNative(c) => crate::bench::native_child(&c),
        Command::Calibrate {
            spec,
            from_targets,
            out,
            jobs,
            budget,
            confirm,
            time_limit,
            quiet,
        } => match (spec, from_targets) {
            (_, Some(targets)) => calibrate_from_targets(&targets, out, confirm, time_limit),
            (Some(spec), None) => {
                calibrate_command(&spec, out, jobs, budget, confirm, time_limit, quiet)
            }
            (None, None) => Err(Error::usage(
                "demx calibrate SPEC",
                "missing: give a calibration spec, or --from-targets FILE (a targets file)",
            )),
        },
        Command::Check { case } => check_command(&case),
    }
}

/// `demx run`: checks the options, loads the case (or the one a checkpoint names) and runs it
/// on the chosen engine into `--out` (or the resumed folder, or `runs/NAME`).
#[allow(clippy::too_many_arguments)]
fn run_command(
    case: Option<PathBuf>,
    out: Option<PathBuf>,
    resume: Option<PathBuf>,
    max_overlap: f64,
    threads: Option<usize>,
    quiet: bool,
    engine: EngineKind,
    time_limit: u64,
    np: u64,
) -> Result<()> {
    let threads = threads_or_default(threads)?;
    if max_overlap.is_nan() || max_overlap <= 0.0 {
        return Err(Error::usage(
            "--max-overlap",
            format!("must be > 0, got {max_overlap}"),
        ));
    }
    if np > 1 && !matches!(engine, EngineKind::Liggghts | EngineKind::Lammps) {
        return Err(Error::usage(
            "--np",
            "MPI ranks are for --engine liggghts or lammps; the native engine takes \
             --threads, YADE runs on one thread",
        ));
    }
    if quiet {
        crate::progress::silence();
    }
    if resume.is_some() && engine != EngineKind::Native {
        return Err(Error::usage(
            "--resume",
            "only native runs write checkpoints",
        ));
    }
    let case = load_run_case(case, &resume, &out)?;
    let opts = native::RunOptions {
        threads,
        limits: native::guard::Limits { max_overlap },
        resume: resume.is_some(),
    };
    let dir = resume
        .or(out)
        .unwrap_or_else(|| PathBuf::from("runs").join(case.name()));
    run_on_engine(engine, &case, &dir, &opts, time_limit, np, quiet)
}

/// The case `demx run` runs: the file given, or the one the checkpoint in `--resume DIR` names.
fn load_run_case(
    case: Option<PathBuf>,
    resume: &Option<PathBuf>,
    out: &Option<PathBuf>,
) -> Result<Case> {
    let case = match (case, resume) {
        (Some(c), _) => c,
        (None, Some(dir)) => native::checkpointed_case(dir)?,
        (None, None) => {
            return Err(Error::usage(
                "demx run CASE",
                "give a case file, or --resume DIR",
            ))
        }
    };
    match Case::load(&case) {
        Ok(c) => Ok(c),
        Err(e) => {
            // A user who named a new run folder finds the reason there too, and nothing
            // else; a folder another process holds is left alone.
            if let Some(dir) = out {
                if let Ok(folder) = RunFolder::create(dir, true) {
                    folder.note(&format!("demx: {e}"));
                }
            }
            Err(e)
        }
    }
}

/// Runs a loaded case into `dir` on one engine: natively, or through the external engine's
/// runner with its time limit (and MPI ranks for LIGGGHTS and LAMMPS).
fn run_on_engine(
    engine: EngineKind,
    case: &Case,
    dir: &Path,
    opts: &native::RunOptions,
    time_limit: u64,
    np: u64,
    quiet: bool,
) -> Result<()> {
    match engine {
        EngineKind::Native => run_native(case, dir, opts, quiet),
        EngineKind::Liggghts => {
            let runner = liggghts::Runner {
                timeout: std::time::Duration::from_secs(time_limit),
                ranks: np as usize,
                ..liggghts::Runner::default()
            };
            run_liggghts(case, dir, &runner, quiet)
        }
        EngineKind::Yade => {
            let runner = yade::Runner {
                timeout: std::time::Duration::from_secs(time_limit),
                ..yade::Runner::default()
            };
            run_yade(case, dir, &runner, quiet)
        }
        EngineKind::Lammps => {
            let runner = liggghts::Runner {
                timeout: std::time::Duration::from_secs(time_limit),
                ranks: np as usize,
                ..lammps::runner()
            };
            run_lammps(case, dir, &runner, quiet)
        }
    }
}

/// `demx gen --update`: rewrites the committed LIGGGHTS inputs, YADE scripts and LAMMPS
/// inputs from the verification cases.
fn gen_update() -> Result<()> {
    liggghts::write_inputs(Path::new(VERIFICATION_CASES), Path::new(LIGGGHTS_INPUTS))?;
    println!("wrote {LIGGGHTS_INPUTS}/");
    yade::write_inputs(Path::new(VERIFICATION_CASES), Path::new(YADE_SCRIPTS))?;
    println!("wrote {YADE_SCRIPTS}/");
    lammps::write_inputs(Path::new(VERIFICATION_CASES), Path::new(LAMMPS_INPUTS))?;
    println!("wrote {LAMMPS_INPUTS}/");
    Ok(())
}

/// `demx pack`: settles the case natively in a scratch folder beside `out` and writes the
/// settled spheres to `out` as a packing.
fn pack_command(case: &Path, out: &Path, threads: Option<usize>) -> Result<()> {
    let threads = threads_or_default(threads)?;
    let case = Case::load(case)?;
    let tmp = tempdir_for(out)?;
    let folder = RunFolder::create(&tmp, false)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Run(e.to_string()))?;
    let settled = pool.install(|| native::settle(&case, &folder))?;
    write_packing(out, &settled.spheres).map_err(|e| Error::io(out, e))?;
    drop(folder);
    let _ = std::fs::remove_dir_all(&tmp);
    eprintln!(
        "wrote {} particles to {}",
        settled.spheres.len(),
        out.display()
    );
    Ok(())
}

/// `demx bench`: the dense bed and the hopper unless cases are given, each for `steps` steps.
fn bench_command(b: BenchArgs) -> Result<()> {
    let mut opts = crate::bench::Options {
        cases: b.cases,
        particles: b.particles,
        steps: b.steps,
        out: b.out,
        native_only: b.native_only,
        repeat: b.repeat,
        layers: b.layers,
        exclude: b.exclude,
    };
    if opts.cases.is_empty() {
        opts.cases = vec![PathBuf::from(DENSE_BED), PathBuf::from(BENCH_HOPPER)];
    }
    if opts.steps == 0 || opts.particles == Some(0) || opts.repeat == 0 || opts.layers == 0 {
        return Err(Error::usage(
            "--steps/--particles/--repeat/--layers",
            "must be ≥ 1",
        ));
    }
    if opts.layers > 1 && opts.particles.is_none() {
        return Err(Error::usage(
            "--layers",
            "needs --particles (the bed's whole count, shared by its layers)",
        ));
    }
    crate::bench::run(&opts)?;
    Ok(())
}

/// `demx check`: loads a case and prints its size, steps, time step and cost estimate.
fn check_command(case: &Path) -> Result<()> {
    let case = Case::load(case)?;
    println!(
        "{}: {} particles, {} walls, {} steps; {}",
        case.name(),
        case.spheres.len(),
        case.walls.len(),
        case.steps,
        case.timestep.describe()
    );
    println!("cost: {}", case.cost.describe());
    Ok(())
}

/// Engine names from the command line (`--engines`, `--allow-missing`).
fn engine_list(option: &str, names: &[String]) -> Result<Vec<verify::Engine>> {
    names
        .iter()
        .map(|n| {
            verify::Engine::parse(n.trim()).ok_or_else(|| {
                Error::usage(
                    option,
                    format!("unknown engine {n:?} (native, liggghts, yade)"),
                )
            })
        })
        .collect()
}

#[allow(clippy::too_many_arguments)]
fn verify_command(
    suite: Option<PathBuf>,
    engines: Option<Vec<String>>,
    allow_missing: Option<Vec<String>>,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    time_limit: u64,
    quiet: bool,
) -> Result<()> {
    let suite = suite.unwrap_or_else(|| PathBuf::from(verify::QUICK_SUITE));
    let engines = match engines {
        None => verify::Engine::ALL.to_vec(),
        Some(names) => engine_list("--engines", &names)?,
    };
    let allow_missing = engine_list("--allow-missing", &allow_missing.unwrap_or_default())?;
    if jobs == Some(0) {
        return Err(Error::usage("--jobs", "must be ≥ 1"));
    }
    if let Some(o) = out.as_ref().filter(|o| o.exists() && !o.is_dir()) {
        return Err(Error::usage(
            "--out",
            format!("{} exists and is not a folder", o.display()),
        ));
    }
    let stem = suite
        .file_stem()
        .map_or("suite".into(), |s| s.to_string_lossy().to_string());
    let opts = verify::Options {
        engines,
        allow_missing,
        out: out.unwrap_or_else(|| PathBuf::from("runs").join(format!("verify-{stem}"))),
        jobs: jobs.unwrap_or(usize::MAX),
        time_limit: std::time::Duration::from_secs(time_limit),
        verbose: !quiet,
    };
    let verdict = verify::verify(&suite, &opts)?;
    verify::print_table(&verdict);
    if verdict.failed() {
        return Err(Error::Run(format!(
            "some comparisons failed (see {})",
            verdict.out.join("report.md").display()
        )));
    }
    Ok(())
}

/// `demx calibrate --from-targets`: everything is checked and translated before the first
/// file is written, so bad targets leave no output.
fn calibrate_from_targets(
    targets: &Path,
    out: Option<PathBuf>,
    confirm: bool,
    time_limit: u64,
) -> Result<()> {
    use crate::calibrate::translate::{self, confirm as conf, output};
    let tr = translate::translate_file(targets)?;
    let dir = out.unwrap_or_else(|| {
        PathBuf::from("runs").join(format!("calibrate-{}", tr.targets.file.name))
    });
    let files = output::write_all(&tr, &dir)?;
    println!("{}", output::markdown(&tr));
    for f in &files {
        eprintln!("wrote {}", f.display());
    }
    if !confirm {
        return Ok(());
    }
    let opts = conf::Options {
        time_limit: std::time::Duration::from_secs(time_limit),
        ..conf::Options::default()
    };
    let checks = conf::confirm(&tr, &dir.join("confirm"), &opts)?;
    let table = conf::markdown(&checks);
    println!("## Confirmation\n\n{table}");
    let json = serde_json::to_string_pretty(&checks).map_err(|e| Error::Run(e.to_string()))?;
    for (name, text) in [
        ("confirmation.json", json + "\n"),
        ("confirmation.md", table),
    ] {
        let p = dir.join(name);
        crate::io::atomic::write_atomic(&p, |w| std::io::Write::write_all(w, text.as_bytes()))
            .map_err(|e| Error::io(&p, e))?;
    }
    let failed = checks
        .iter()
        .filter(|c| matches!(c.status, conf::Status::Fail(_)))
        .count();
    if failed > 0 {
        return Err(Error::Run(format!(
            "{failed} of {} confirmation runs failed (see {})",
            checks.len(),
            dir.join("confirmation.md").display()
        )));
    }
    Ok(())
}

/// `demx calibrate SPEC`: the fit, its table of fitted values and its verdict.
fn calibrate_command(
    spec: &Path,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    budget: Option<usize>,
    confirm: bool,
    time_limit: u64,
    quiet: bool,
) -> Result<()> {
    if jobs == Some(0) {
        return Err(Error::usage("--jobs", "must be ≥ 1"));
    }
    let stem = spec
        .file_stem()
        .map_or("spec".into(), |s| s.to_string_lossy().to_string());
    let opts = crate::calibrate::Options {
        out: out.unwrap_or_else(|| PathBuf::from("runs").join(format!("calibrate-{stem}"))),
        jobs: jobs.unwrap_or(usize::MAX),
        budget,
        confirm,
        quiet,
        time_limit: std::time::Duration::from_secs(time_limit),
    };
    let c = crate::calibrate::calibrate(spec, &opts)?;
    let r = &c.report;
    print!("{}", crate::calibrate::report::choice_table(r));
    for p in &r.parameters {
        let sigma = p.sigma.map_or("—".to_string(), |s| format!("{s:.3e}"));
        println!(
            "{:<16} {:>14.6e}  ± {sigma:<10} [{}, {}]{}",
            p.name,
            p.value,
            p.min,
            p.max,
            if p.at_bound.is_empty() {
                String::new()
            } else {
                format!("  at {} bound", p.at_bound)
            }
        );
    }
    if let Some(points) = &r.confirmation {
        print!("{}", crate::calibrate::confirm::table(points));
    }
    for line in crate::calibrate::report::refusals(r) {
        println!("{line}");
    }
    println!("{}", r.statement);
    println!("{}", c.out.join("calibration.json").display());
    if !r.reached {
        return Err(Error::Run(format!(
            "the calibration did not reach its targets (see {})",
            c.out.join("calibration.json").display()
        )));
    }
    Ok(())
}

fn tempdir_for(out: &Path) -> Result<PathBuf> {
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let dir = parent.join(format!(".demx-pack-{}", std::process::id()));
    Ok(dir)
}

/// Runs a case natively into `dir` (or resumes the run there) and writes `metrics.json`.
pub fn run_native(case: &Case, dir: &Path, opts: &native::RunOptions, quiet: bool) -> Result<()> {
    let folder = if opts.resume {
        RunFolder::resume(dir, quiet)?
    } else {
        RunFolder::create(dir, quiet)?
    };
    conclude(case, &folder, opts.resume, || {
        let (traj, stats) = native::run_with(case, &folder, opts)?;
        let gas = stats.gas.clone();
        let stats = serde_json::to_value(stats).map_err(|e| Error::Run(e.to_string()))?;
        write_metrics(case, &folder, &traj, "native", stats, gas)
    })
}

/// Runs `run` in `folder` between a `status` of `running` and one of `ok` or `failed: REASON`
/// (src/run_folder.rs); the log keeps why a run ended (the command line prints it too). A resume
/// says `running` only once its checkpoint is accepted (src/engine/native/mod.rs), so a resume
/// refused for bad input leaves the folder as it was.
fn conclude(
    case: &Case,
    folder: &RunFolder,
    resume: bool,
    run: impl FnOnce() -> Result<()>,
) -> Result<()> {
    if !resume {
        folder.set_status("running")?;
    }
    folder.log(&format!("cost: {}", case.cost.describe()));
    match run() {
        Ok(()) => {
            folder.set_status("ok")?;
            folder.log(&format!("run folder: {}", folder.dir.display()));
            Ok(())
        }
        Err(e) => {
            folder.note(&format!("demx: {e}"));
            let refused = resume && e.exit_code() == 2;
            if !refused {
                if let Err(s) =
                    folder.set_status(&format!("failed: {}", crate::engine::process::reason(&e)))
                {
                    folder.note(&format!("demx: writing the status: {s}"));
                }
            }
            Err(e)
        }
    }
}

/// The dense-bed benchmark case `demx bench` times by default.
pub const DENSE_BED: &str = "benches/dense-bed/bed.toml";
/// The hopper `demx bench` times by default (settled natively, then the discharge).
pub const BENCH_HOPPER: &str = "verification/cases/hopper_small.toml";

/// Where `demx gen --check` finds the cases and the committed decks.
pub const VERIFICATION_CASES: &str = "verification/cases";
/// The committed LIGGGHTS decks, one folder per case.
pub const LIGGGHTS_INPUTS: &str = <liggghts::Liggghts as Translator>::COMMITTED;

fn gen(
    engine: Option<GenEngine>,
    case: Option<PathBuf>,
    out: Option<PathBuf>,
    check: bool,
) -> Result<()> {
    if check {
        let cases = Path::new(VERIFICATION_CASES);
        let committed = [
            (
                LIGGGHTS_INPUTS,
                liggghts::check_inputs(cases, Path::new(LIGGGHTS_INPUTS))?,
            ),
            (
                YADE_SCRIPTS,
                yade::check_inputs(cases, Path::new(YADE_SCRIPTS))?,
            ),
            (
                LAMMPS_INPUTS,
                lammps::check_inputs(cases, Path::new(LAMMPS_INPUTS))?,
            ),
        ];
        let all: Vec<String> = committed
            .iter()
            .flat_map(|(dir, diffs)| diffs.iter().map(move |d| format!("{dir}/{d}")))
            .collect();
        if all.is_empty() {
            println!(
                "{LIGGGHTS_INPUTS}/, {YADE_SCRIPTS}/ and {LAMMPS_INPUTS}/ match the generators"
            );
            return Ok(());
        }
        return Err(Error::Run(format!(
            "{LIGGGHTS_INPUTS}/, {YADE_SCRIPTS}/ or {LAMMPS_INPUTS}/ differs from what the generators write (regenerate with `demx gen --update`):\n  {}",
            all.join("\n  ")
        )));
    }
    if let Some(out) = out.as_ref().filter(|o| o.exists() && !o.is_dir()) {
        return Err(Error::input(
            out,
            "--out",
            "exists and is not a folder: name a folder for the deck",
        ));
    }
    if let (Some(GenEngine::Yade), Some(case), Some(out)) = (engine, &case, &out) {
        let case = Case::load(case)?;
        let s = yade::generate(&case, out)?;
        eprintln!("wrote {} files to {}", s.files.len(), out.display());
        return Ok(());
    }
    if let (Some(GenEngine::Lammps), Some(case), Some(out)) = (engine, &case, &out) {
        let case = Case::load(case)?;
        let deck = lammps::generate(&case, out)?;
        eprintln!("wrote {} files to {}", deck.files.len(), out.display());
        return Ok(());
    }
    let (Some(GenEngine::Liggghts), Some(case), Some(out)) = (engine, case, out) else {
        return Err(Error::usage(
            "demx gen",
            "usage: demx gen liggghts|yade|lammps CASE.toml --out DIR, or demx gen --check",
        ));
    };
    let case = Case::load(&case)?;
    let deck = liggghts::generate(&case, &out)?;
    eprintln!("wrote {} files to {}", deck.files.len(), out.display());
    Ok(())
}

/// Runs a case in LIGGGHTS into `dir` and writes `metrics.json` as [`run_native`] does.
pub fn run_liggghts(case: &Case, dir: &Path, runner: &liggghts::Runner, quiet: bool) -> Result<()> {
    let folder = RunFolder::create(dir, quiet)?;
    conclude(case, &folder, false, || {
        let (traj, stats) = liggghts::run(case, &folder, runner)?;
        let stats = serde_json::to_value(stats).map_err(|e| Error::Run(e.to_string()))?;
        write_metrics(case, &folder, &traj, "liggghts", stats, None)
    })
}

/// The committed LAMMPS decks, one folder per verification case.
pub const LAMMPS_INPUTS: &str = <lammps::Lammps as Translator>::COMMITTED;

/// Runs a case in LAMMPS into `dir` and writes `metrics.json` as [`run_native`] does.
pub fn run_lammps(case: &Case, dir: &Path, runner: &liggghts::Runner, quiet: bool) -> Result<()> {
    let folder = RunFolder::create(dir, quiet)?;
    conclude(case, &folder, false, || {
        let (traj, stats) = lammps::run(case, &folder, runner)?;
        let stats = serde_json::to_value(stats).map_err(|e| Error::Run(e.to_string()))?;
        write_metrics(case, &folder, &traj, "lammps", stats, None)
    })
}

/// The committed YADE scripts, one folder per verification case.
pub const YADE_SCRIPTS: &str = <yade::Yade as Translator>::COMMITTED;

/// Runs a case in YADE into `dir` and writes `metrics.json` as [`run_native`] does (its `run`
/// entry lists the script's caveats).
pub fn run_yade(case: &Case, dir: &Path, runner: &yade::Runner, quiet: bool) -> Result<()> {
    let folder = RunFolder::create(dir, quiet)?;
    conclude(case, &folder, false, || {
        let (traj, report) = yade::run(case, &folder, runner)?;
        let report = serde_json::to_value(report).map_err(|e| Error::Run(e.to_string()))?;
        write_metrics(case, &folder, &traj, "yade", report, None)
    })
}

/// `metrics.json` of any engine's trajectory (with the native gas phase's metrics as `gas`),
/// its `status` `ok`, or `failed: REASON` when the case's impact never happened (then the run
/// fails too: the impact is what such a case is run for).
fn write_metrics(
    case: &Case,
    folder: &RunFolder,
    traj: &crate::trajectory::Trajectory,
    engine: &str,
    stats: serde_json::Value,
    gas: Option<crate::fluid::record::GasMetrics>,
) -> Result<()> {
    let mut metrics = verify::measure::metrics(case, traj, engine, stats);
    if let Some(g) = gas {
        metrics["gas"] = serde_json::to_value(g).map_err(|e| Error::Run(e.to_string()))?;
    }
    if let Some(m) = metrics.get("impact") {
        // An undefined metric (null in metrics.json, with its reason there) reads "undefined".
        let g = |k: &str, unit: &str, sci: bool| {
            m.get(k)
                .and_then(|v| v.as_f64())
                .map_or("undefined".to_string(), |x| {
                    if sci {
                        format!("{x:.6e}{unit}")
                    } else {
                        format!("{x:.6}{unit}")
                    }
                })
        };
        folder.log(&format!(
            "impact: e_n = {}, e_t = {}, rebound angle {}, spin after {}, contact time {}, \
             max overlap {}, max force {}",
            g("restitution_normal", "", false),
            g("restitution_tangential", "", false),
            g("rebound_angle_deg", "°", false),
            g("spin_after", " rad/s", false),
            g("contact_time", " s", true),
            g("max_overlap", " m", true),
            g("max_force", " N", true)
        ));
    }
    for key in ["impact_error", "hopper_error", "mill_error"] {
        if let Some(e) = metrics.get(key) {
            folder.log(&format!("{key}: {e}"));
        }
    }
    for (key, what) in [("hopper", "discharge"), ("mill", "mill")] {
        if let Some(m) = metrics.get(key) {
            folder.log(&format!("{what}: {m}"));
        }
    }
    for p in verify::measure::write_artefacts(case, traj, &folder.dir) {
        folder.log(&format!("not drawn: {p}"));
    }
    let failed = metrics
        .get("impact_error")
        .map(|e| format!("no impact to measure: {}", e.as_str().unwrap_or_default()));
    metrics["status"] = match &failed {
        Some(why) => format!("failed: {why}"),
        None => "ok".to_string(),
    }
    .into();
    folder.write_json("metrics.json", &metrics)?;
    match failed {
        Some(why) => Err(Error::Run(why)),
        None => Ok(()),
    }
}

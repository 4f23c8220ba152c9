//! `demx bench`: the same cases timed in every engine, side by side, in one run — native on 1 and
//! 2 threads, LIGGGHTS and LAMMPS on 1 and 2 MPI ranks, YADE on 1 thread — from one packing
//! settled natively, so every engine steps the identical particles. Speeds are particle-steps
//! per second of the time loop alone (native's stepping time, LIGGGHTS' and LAMMPS' `Loop
//! time`, the YADE script's own timing of its `O.run` calls), and ratios are to native on one
//! thread. An engine that cannot express a case gets no figure, and its row says why. Runs go
//! one after another; the load of the machine before each is recorded, since a busy core makes
//! any figure meaningless.
//!
//! Every engine runs the same physics with no output in its timed loop beyond a progress line:
//! the external engines their timing inputs ([`external::Purpose::Timing`]: no per-particle wall forces,
//! wall loads, probe or particle dumps, the final state written after the loop), native with
//! its outputs at the first and the last step only ([`timing_outputs`]), its guards kept. The
//! table says what each computed besides the steps, checks from each engine's own report that
//! it ran every step, and gives the peak resident set of each run's processes: native runs in
//! a `demx` process of its own ([`native_child`]) so that the settling's memory is not counted.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::case::stack::{layer_id, stack};
use crate::case::Case;
use crate::engine::external;
use crate::engine::process::{self, Ended, Memory};
use crate::engine::{lammps, liggghts, native, yade};
use crate::error::{Error, Result};
use crate::io::atomic::write_atomic;
use crate::io::packing::{read_packing, write_packing};
use crate::run_folder::RunFolder;
use crate::verify::execute::load_average;
use crate::verify::suite::{load_case_doc, read_case_doc, set_key};

/// What to time.
#[derive(Clone, Debug)]
pub struct Options {
    /// The case files.
    pub cases: Vec<PathBuf>,
    /// Particles of a case inserted in a box or a cylinder (sets `particles.0.count` and the
    /// insertion region's height); `None` keeps the case's own count.
    pub particles: Option<usize>,
    /// Steps to time.
    pub steps: u64,
    /// The output folder.
    pub out: PathBuf,
    /// Skip LIGGGHTS, YADE and LAMMPS.
    pub native_only: bool,
    /// Rounds: every engine configuration once per round, the rounds one after another, so
    /// that a change of the machine's load falls on all of them alike.
    pub repeat: usize,
    /// Layers the bed is built of (1: poured and settled in one go): `particles / layers`
    /// spheres are settled and that layer stacked `layers` times ([`stack`]), then settled
    /// again.
    pub layers: usize,
    /// External engines not to time, by name (`liggghts`, `yade`, `lammps`).
    pub exclude: Vec<String>,
}

/// One timed run.
#[derive(Clone, Debug, Serialize)]
pub struct Timing {
    /// The case.
    pub case: String,
    /// `native`, `liggghts`, `yade` or `lammps`.
    pub engine: String,
    /// Threads or ranks.
    pub parallel: usize,
    /// Particles.
    pub particles: usize,
    /// Steps timed.
    pub steps: u64,
    /// Time-loop seconds.
    pub loop_s: Option<f64>,
    /// Particle-steps per second.
    pub particle_steps_per_s: Option<f64>,
    /// Ratio to native on one thread in the same round.
    pub ratio_to_native_1: Option<f64>,
    /// What the engine computed in its timed loop besides the steps (and what it wrote after).
    pub outputs: String,
    /// The peak resident set of the run's processes, MB (10⁶ bytes): [`Memory::total_bytes`].
    pub peak_rss_mb: Option<f64>,
    /// That peak per particle, bytes.
    pub rss_bytes_per_particle: Option<f64>,
    /// The memory in detail: the largest process's peak (exact), the sum over the processes,
    /// how many there were.
    pub memory: Option<Memory>,
    /// The round (0-based).
    pub round: usize,
    /// One-minute load average just before the run.
    pub load_before: f64,
    /// Why there is no figure (engine missing, run failed).
    pub note: String,
}

/// The solid fraction of the centres' box that `--particles` fills: the dense bed's own region
/// (5,000 spheres) has 0.23. Random sequential insertion slows down sharply as it nears its
/// jamming limit (about 0.38); at 0.32 — what the region height once computed from the whole
/// region at 30 % gave — 20,000 spheres did not fit in 2,000 attempts each.
const INSERT_FRACTION: f64 = 0.23;

/// Loads a bench case with `steps` steps (and `particles`, for a case inserted in a box or a
/// cylinder region: the region grows upward with the count so that the spheres fill
/// [`INSERT_FRACTION`] of the room their centres may take, as in the dense bed's own region).
fn load(path: &Path, particles: Option<usize>, steps: u64) -> Result<Case> {
    let mut doc = read_case_doc(path)?;
    // Other cases (a mill's charge, particles from a list or a packing file) keep their own
    // count. The document is not checked yet, so every key is looked up, never indexed
    // (indexing a missing key panics).
    let first = doc.get("particles").and_then(|p| p.get(0)).cloned();
    let region = at(first.as_ref(), "region");
    let shape = at(region.as_ref(), "shape").and_then(|s| s.as_str().map(str::to_string));
    let sized = matches!(shape.as_deref(), Some("box" | "cylinder"));
    if let Some(n) = particles.filter(|_| sized) {
        let bad = |m: String| Error::input(path, "particles.0", m);
        set_key(
            &mut doc,
            "particles.0.count",
            toml::Value::Integer(n as i64),
        )
        .map_err(bad)?;
        let r = at(at(first.as_ref(), "radius").as_ref(), "value")
            .and_then(|v| v.as_float())
            .ok_or_else(|| bad("--particles needs a constant radius".into()))?;
        let (key, room) = region_room(region.as_ref(), shape.as_deref(), r).map_err(bad)?;
        let volume = n as f64 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let top = room.bottom + 2.0 * r + volume / (INSERT_FRACTION * room.area);
        set_key(&mut doc, key, toml::Value::Float(top)).map_err(bad)?;
    }
    let mut case = load_case_doc(path, &doc)?;
    case.steps = steps;
    Ok(case)
}

/// The value of `key` in the table `v`, if both are there.
fn at(v: Option<&toml::Value>, key: &str) -> Option<toml::Value> {
    v.and_then(|v| v.get(key)).cloned()
}

/// The horizontal room of an insertion region's sphere centres: its cross-section, m², and
/// where the height the region's top is measured in starts (the box's floor, 0 for a
/// cylinder's height above its base), m.
struct Room {
    area: f64,
    bottom: f64,
}

/// The key of the region's top and the room of the centres of spheres of radius `r` in it
/// (`shape` its shape, a box unless `cylinder`): insertion keeps whole spheres inside the
/// region, so the centres stay r from its sides.
fn region_room(
    region: Option<&toml::Value>,
    shape: Option<&str>,
    r: f64,
) -> std::result::Result<(&'static str, Room), String> {
    let floats = |key: &str| -> Vec<f64> {
        at(region, key)
            .and_then(|v| v.as_array().cloned())
            .map(|a| a.iter().filter_map(toml::Value::as_float).collect())
            .unwrap_or_default()
    };
    let (key, room) = match shape {
        Some("cylinder") => {
            let radius = at(region, "radius")
                .and_then(|v| v.as_float())
                .ok_or("--particles needs the cylinder's radius")?;
            let inner = radius - r;
            let room = Room {
                area: std::f64::consts::PI * inner * inner,
                bottom: 0.0,
            };
            ("particles.0.region.height", (inner > 0.0).then_some(room))
        }
        _ => {
            let (min, max) = (floats("min"), floats("max"));
            if min.len() != 3 || max.len() != 3 {
                return Err("--particles needs a box insertion region".into());
            }
            let (wx, wy) = (max[0] - min[0] - 2.0 * r, max[1] - min[1] - 2.0 * r);
            let room = Room {
                area: wx * wy,
                bottom: min[2],
            };
            (
                "particles.0.region.max.2",
                (wx > 0.0 && wy > 0.0).then_some(room),
            )
        }
    };
    room.map(|room| (key, room))
        .ok_or_else(|| "--particles needs a region wider than a sphere".into())
}

/// Runs the benchmark and writes `bench.json` and `bench.md` into `opts.out`.
pub fn run(opts: &Options) -> Result<Vec<Timing>> {
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::io(&opts.out, e))?;
    let mut all = Vec::new();
    for path in &opts.cases {
        all.extend(bench_case(opts, path)?);
    }
    let summary = summarise(&all);
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "cores": std::thread::available_parallelism().map_or(1, |n| n.get()),
        "rounds": opts.repeat,
        "timings": all,
        "summary": summary,
    }))
    .map_err(|e| Error::Run(e.to_string()))?;
    let p = opts.out.join("bench.json");
    write_atomic(&p, |f| std::io::Write::write_all(f, json.as_bytes()))
        .map_err(|e| Error::io(&p, e))?;
    let mut table = table(&all);
    if opts.repeat > 1 {
        table.push('\n');
        table.push_str(&summary_table(&summary));
    }
    table.push_str(RSS_NOTE);
    let p = opts.out.join("bench.md");
    write_atomic(&p, |f| std::io::Write::write_all(f, table.as_bytes()))
        .map_err(|e| Error::io(&p, e))?;
    print!("{table}");
    Ok(all)
}

/// One case's timings: the case settled natively once (in `out/NAME/settle`, its packing kept as
/// `out/NAME/packing.csv` for native's timings in their own process), then timed on every
/// engine configuration from the same packing, each compared with native on one thread.
fn bench_case(opts: &Options, path: &Path) -> Result<Vec<Timing>> {
    let layers = opts.layers.max(1);
    let per_layer = match opts.particles {
        Some(n) if n % layers != 0 || n < layers => {
            return Err(Error::usage(
                "--layers",
                format!("{layers} layers cannot share --particles {n} equally"),
            ))
        }
        n => n.map(|n| n / layers),
    };
    let case = load(path, per_layer, opts.steps)?;
    if layers > 1 && Some(case.spheres.len()) != per_layer {
        return Err(Error::usage(
            "--layers",
            format!(
                "{} keeps its own {} spheres (--particles sizes only a bed inserted in a box \
                 or a cylinder region), so it cannot be built of layers",
                path.display(),
                case.spheres.len()
            ),
        ));
    }
    let name = case.name().to_string();
    let base = opts.out.join(&name);
    let case = settled(case, &base, layers)?;
    let packing = base.join("packing.csv");
    write_packing(&packing, &case.spheres).map_err(|e| Error::io(&packing, e))?;
    let source = Source {
        path,
        particles: per_layer,
        layers,
        steps: opts.steps,
        packing,
    };
    let configs: Vec<(&str, usize)> = [
        ("native", 1),
        ("native", 2),
        ("liggghts", 1),
        ("liggghts", 2),
        ("yade", 1),
        ("lammps", 1),
        ("lammps", 2),
    ]
    .into_iter()
    .filter(|(e, _)| *e == "native" || !(opts.native_only || opts.exclude.iter().any(|x| x == e)))
    .collect();
    let mut timings: Vec<Timing> = Vec::new();
    for round in 0..opts.repeat.max(1) {
        let mut this: Vec<Timing> = Vec::new();
        for &(engine, k) in &configs {
            let mut t = time_engine(&case, &source, &base, engine, k);
            t.round = round;
            this.push(t);
        }
        set_ratios(&mut this);
        timings.extend(this);
    }
    Ok(timings)
}

/// The bench case settled natively on two threads (in `base/settle`): poured in one go, or for
/// `layers` > 1 a layer poured and settled, stacked ([`stack`]) and the stack settled again
/// (in `base/settle-stack`) from the drop of each copy onto the one below.
fn settled(case: Case, base: &Path, layers: usize) -> Result<Case> {
    let name = case.name().to_string();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .map_err(|e| Error::Run(e.to_string()))?;
    let settle = RunFolder::create(&base.join("settle"), false)?;
    eprintln!("{name}: settling {} particles natively", case.spheres.len());
    let layer = pool.install(|| native::settle(&case, &settle))?;
    drop(settle);
    if layers == 1 {
        return Ok(layer);
    }
    let (spheres, rise) =
        stack(&layer.spheres, layers, layer.gravity).map_err(|m| Error::usage("--layers", m))?;
    let mut tall = layer;
    tall.spheres = spheres;
    tall.settle = case.settle.clone();
    let settle = RunFolder::create(&base.join("settle-stack"), false)?;
    eprintln!(
        "{name}: settling {layers} layers of {} particles, each {rise:.4} m above the one below",
        case.spheres.len()
    );
    // A copy's lowest sphere rests at most the layer's height above where it comes to rest.
    pool.install(|| native::settle_dropped(&tall, &settle, rise))
}

/// Where native's timing process finds the settled case: the case file and what bench loads
/// it with (its particles per layer, and the layers), and the settled packing.
struct Source<'a> {
    path: &'a Path,
    particles: Option<usize>,
    layers: usize,
    steps: u64,
    packing: PathBuf,
}

/// Each timing's ratio to native on one thread among `round`'s timings.
fn set_ratios(round: &mut [Timing]) {
    let reference = round
        .iter()
        .find(|t| t.engine == "native" && t.parallel == 1)
        .and_then(|t| t.particle_steps_per_s);
    for t in round {
        t.ratio_to_native_1 = match (t.particle_steps_per_s, reference) {
            (Some(s), Some(r)) => Some(s / r),
            _ => None,
        };
    }
}

/// One engine configuration over the rounds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The case.
    pub case: String,
    /// The engine.
    pub engine: String,
    /// Threads or ranks.
    pub parallel: usize,
    /// Rounds with a figure.
    pub rounds: usize,
    /// Median particle-steps per second.
    pub median: Option<f64>,
    /// The smallest and largest.
    pub range: Option<(f64, f64)>,
    /// The median of the rounds' ratios to native on one thread.
    pub median_ratio: Option<f64>,
}

/// The median of some numbers (the mean of the middle two for an even count).
fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

/// The timings of each case and engine configuration over the rounds, in the order first run.
pub fn summarise(timings: &[Timing]) -> Vec<Summary> {
    let mut out: Vec<Summary> = Vec::new();
    for t in timings {
        let key = (&t.case, &t.engine, t.parallel);
        if out.iter().any(|s| (&s.case, &s.engine, s.parallel) == key) {
            continue;
        }
        let same = |s: &Timing| (&s.case, &s.engine, s.parallel) == key;
        let speeds: Vec<f64> = timings
            .iter()
            .filter(|s| same(s))
            .filter_map(|s| s.particle_steps_per_s)
            .collect();
        let ratios: Vec<f64> = timings
            .iter()
            .filter(|s| same(s))
            .filter_map(|s| s.ratio_to_native_1)
            .collect();
        let range = speeds
            .iter()
            .copied()
            .reduce(f64::min)
            .zip(speeds.iter().copied().reduce(f64::max));
        out.push(Summary {
            case: t.case.clone(),
            engine: t.engine.clone(),
            parallel: t.parallel,
            rounds: speeds.len(),
            median: median(speeds),
            range,
            median_ratio: median(ratios),
        });
    }
    out
}

/// The Markdown table of the medians over the rounds.
pub fn summary_table(summary: &[Summary]) -> String {
    let mut s = String::from(
        "| case | engine | threads/ranks | rounds | median M particle-steps/s | range | median × native (1 thread) |\n|---|---|---|---|---|---|---|\n",
    );
    for m in summary {
        let f = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{:.3}", v / 1e6));
        let range = m.range.map_or("—".to_string(), |(lo, hi)| {
            format!("{:.3}–{:.3}", lo / 1e6, hi / 1e6)
        });
        let ratio = m
            .median_ratio
            .map_or("—".to_string(), |r| format!("{r:.2}"));
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {range} | {ratio} |\n",
            m.case,
            m.engine,
            m.parallel,
            m.rounds,
            f(m.median)
        ));
    }
    s
}

/// The limit of one timed run.
const LIMIT: Duration = Duration::from_secs(3600);

/// One engine on `k` threads or ranks, run into `base/ENGINE-k`: its speed in particle-steps
/// per second of its time loop, what it computed there and its memory, or a note saying why
/// there is no figure.
fn time_engine(case: &Case, src: &Source, base: &Path, engine: &str, k: usize) -> Timing {
    let (name, n) = (case.name(), case.spheres.len());
    let load_before = load_average().unwrap_or(f64::NAN);
    eprintln!("{name}: {engine} on {k} (load {load_before:.2}) …");
    let (measured, note) = match measure(case, src, &base.join(format!("{engine}-{k}")), engine, k)
    {
        Ok(m) => {
            let note = shortfall(&m, case).unwrap_or_default();
            (Some(m), note)
        }
        Err(e) => (None, e.to_string()),
    };
    // A run that did not do every step has no figure; its memory is still what it took.
    let loop_s = measured
        .as_ref()
        .filter(|_| note.is_empty())
        .and_then(|m| m.loop_s);
    let note = match (&measured, loop_s) {
        (Some(_), None) if note.is_empty() => "the engine reported no loop time".to_string(),
        _ => note,
    };
    let speed = loop_s.map(|t| n as f64 * case.steps as f64 / t);
    eprintln!(
        "{name}: {engine} on {k}: {}",
        speed.map_or(note.clone(), |s| format!(
            "{:.3} M particle-steps/s",
            s / 1e6
        ))
    );
    // What a run that never happened computed is nothing.
    let outputs = measured
        .as_ref()
        .map_or("—".to_string(), |_| outputs(case, engine));
    let memory = measured.map(|m| m.memory);
    let total = memory.map(|m| m.total_bytes as f64);
    Timing {
        case: name.to_string(),
        engine: engine.to_string(),
        parallel: k,
        particles: n,
        steps: case.steps,
        loop_s,
        particle_steps_per_s: speed,
        ratio_to_native_1: None,
        outputs,
        peak_rss_mb: total.map(|b| b / 1e6),
        rss_bytes_per_particle: total.map(|b| b / n.max(1) as f64),
        memory,
        round: 0,
        load_before,
        note,
    }
}

/// What one timed run reports.
struct Measured {
    /// Its time loop, s.
    loop_s: Option<f64>,
    /// The steps it says it did, where it says.
    steps: Option<u64>,
    /// The particles it says it ended with, where it says.
    particles: Option<u64>,
    /// Its processes' memory.
    memory: Memory,
}

/// Why a run's figure cannot stand: it did not say how many steps it did, or did fewer or more
/// than the case's. A different final particle count is noted, the figure kept (the steps are
/// what was timed).
fn shortfall(m: &Measured, case: &Case) -> Option<String> {
    let n = case.spheres.len() as u64;
    match (m.steps, m.particles) {
        (None, _) => Some("the engine did not report how many steps it ran".into()),
        (Some(s), _) if s != case.steps => Some(format!("ran {s} of {} steps", case.steps)),
        (_, Some(p)) if p != n => Some(format!("{p} particles at the end, of {n}")),
        _ => None,
    }
}

/// What an engine computes in its timed loop besides the steps, and what it writes after.
fn outputs(case: &Case, engine: &str) -> String {
    let every = liggghts::deck::thermo_every(case);
    match engine {
        "native" => format!(
            "guards; energies, wall loads and a frame at steps 0 and {} (timed)",
            case.steps
        ),
        "yade" => format!("progress line every {every} steps; done.json after the loop"),
        _ => format!("thermo every {every} steps; final dump after the loop"),
    }
}

/// Times one engine configuration into `dir`; an engine that is not installed is an error.
fn measure(case: &Case, src: &Source, dir: &Path, engine: &str, k: usize) -> Result<Measured> {
    if engine == "native" {
        return time_native(src, dir, k);
    }
    let folder = RunFolder::create(dir, true)?;
    let lig = |f: liggghts::Finished| Measured {
        loop_s: f.loop_time_s,
        steps: f.loop_steps,
        particles: f.atoms,
        memory: f.memory,
    };
    match engine {
        "liggghts" if liggghts::runner::available() => {
            let runner = liggghts::Runner {
                timeout: LIMIT,
                ranks: k,
                ..liggghts::Runner::default()
            };
            external::time(&liggghts::Liggghts, case, &folder, &runner).map(lig)
        }
        "lammps" if lammps::available() => {
            let runner = liggghts::Runner {
                timeout: LIMIT,
                ranks: k,
                ..lammps::runner()
            };
            external::time(&lammps::Lammps, case, &folder, &runner).map(lig)
        }
        "yade" if yade::runner::available() => {
            let runner = yade::Runner {
                timeout: LIMIT,
                threads: k,
                ..yade::Runner::default()
            };
            let f = external::time(&yade::Yade, case, &folder, &runner)?;
            Ok(Measured {
                loop_s: f.loop_s,
                steps: f.iterations,
                particles: None,
                memory: f.memory,
            })
        }
        _ => Err(Error::Run(format!(
            "{engine} is not installed (apt-get install {engine})"
        ))),
    }
}

/// Native on `k` threads, timed in a `demx` process of its own (`demx bench-native`, hidden):
/// its peak resident set is then the run's alone, where in this process the settling (and
/// every earlier timing) has left its high-water mark, which the kernel never lowers.
fn time_native(src: &Source, dir: &Path, k: usize) -> Result<Measured> {
    let exe = std::env::current_exe()
        .map_err(|e| Error::Run(format!("cannot find demx's own executable: {e}")))?;
    let mut cmd = Command::new(&exe);
    cmd.arg("bench-native")
        .arg(src.path)
        .arg("--packing")
        .arg(&src.packing)
        .arg("--steps")
        .arg(src.steps.to_string())
        .arg("--threads")
        .arg(k.to_string())
        .arg("--out")
        .arg(dir)
        .stdin(Stdio::null());
    if let Some(n) = src.particles {
        cmd.arg("--particles").arg(n.to_string());
    }
    cmd.arg("--layers").arg(src.layers.to_string());
    let mut child = process::spawn(&mut cmd)
        .map_err(|e| Error::Run(format!("cannot start {}: {e}", exe.display())))?;
    let ended = process::wait(&mut child, Instant::now(), LIMIT, None)
        .map_err(|e| Error::Run(format!("waiting for {}: {e}", exe.display())))?;
    let memory = match ended {
        Ended::Exited(s, m) if s.success() => m,
        Ended::Exited(s, _) => {
            return Err(Error::Run(format!(
                "native's timing process {}; its run folder is {}",
                process::describe(s),
                dir.display()
            )))
        }
        Ended::TimedOut => {
            return Err(Error::Run(format!(
                "native's timing process ran past {} s",
                LIMIT.as_secs()
            )))
        }
    };
    let p = dir.join(NATIVE_TIMING);
    let text = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
    let t: NativeTiming =
        serde_json::from_str(&text).map_err(|e| Error::Run(format!("{}: {e}", p.display())))?;
    Ok(Measured {
        loop_s: Some(t.wall_time_s),
        steps: Some(t.steps),
        particles: Some(t.particles),
        memory,
    })
}

/// The file native's timing process writes into its run folder.
const NATIVE_TIMING: &str = "bench_native.json";

/// What native's timing process reports.
#[derive(Debug, Deserialize, Serialize)]
struct NativeTiming {
    /// The stepping's wall time, s ([`native::RunStats::wall_time_s`]).
    wall_time_s: f64,
    /// Steps run.
    steps: u64,
    /// Particles at the end.
    particles: u64,
}

/// What `demx bench-native` (the process of one native timing) is given: its command line.
#[derive(Clone, Debug, clap::Args)]
pub struct NativeChild {
    /// The bench case file.
    pub case: PathBuf,
    /// The particles per layer of the bench (its `--particles` over its `--layers`).
    #[arg(long)]
    pub particles: Option<usize>,
    /// The bench's `--layers`: the packing's ids are the layer's, copied ([`stack`]).
    #[arg(long, default_value_t = 1)]
    pub layers: usize,
    /// Steps to time.
    #[arg(long)]
    pub steps: u64,
    /// The settled packing (the bench's `NAME/packing.csv`).
    #[arg(long)]
    pub packing: PathBuf,
    /// Threads.
    #[arg(long)]
    pub threads: usize,
    /// The run folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// One native timing in this process (`demx bench-native`): the bench case loaded as bench
/// loads it, its particles the settled packing's (each sphere's material from the case, by id:
/// the packing has none), the outputs of [`timing_outputs`]; the run's figures go into
/// [`NATIVE_TIMING`] in its run folder.
pub fn native_child(c: &NativeChild) -> Result<()> {
    let mut case = load(&c.case, c.particles, c.steps)?;
    let bad = |m: String| Error::Run(format!("{}: {m}", c.packing.display()));
    let mut spheres = read_packing(&c.packing).map_err(bad)?;
    // By id through a map: a search of the case's list for each sphere would be quadratic in
    // the spheres, which a growth series takes to hundreds of thousands.
    let material: std::collections::HashMap<u64, _> =
        case.spheres.iter().map(|o| (o.id, o.material)).collect();
    let span = case.spheres.iter().map(|o| o.id).max().unwrap_or(0);
    for s in &mut spheres {
        let id = match c.layers {
            1 => s.id,
            _ if span > 0 => layer_id(s.id, span),
            _ => return Err(bad("the case has no particles to stack".into())),
        };
        s.material = *material
            .get(&id)
            .ok_or_else(|| bad(format!("particle {} is not in the case", s.id)))?;
    }
    case.spheres = spheres;
    case.settle = None;
    timing_outputs(&mut case);
    let folder = RunFolder::create(&c.out, true)?;
    let (_, stats) = native::run(&case, &folder, c.threads)?;
    let t = NativeTiming {
        wall_time_s: stats.wall_time_s,
        steps: stats.steps,
        particles: stats.particles as u64,
    };
    folder.write_json(NATIVE_TIMING, &t).map(|_| ())
}

/// Native's outputs in a timing: the series (energies, wall loads, probes) and the snapshots at
/// the first and the last step only, no files of snapshots or VTK, no checkpoints. The recorder
/// cannot do with less: step 0 is recorded before the loop and the last step at its end (both
/// inside native's timer), one series row and one frame each, which the run needs to finish.
fn timing_outputs(case: &mut Case) {
    let o = &mut case.file.output;
    o.series_interval = case.steps as f64 * case.dt;
    o.snapshot_interval = 0.0;
    o.vtk = false;
    o.hdf5 = false;
    o.checkpoint_interval = 0.0;
}

/// The Markdown table of the timings.
pub fn table(timings: &[Timing]) -> String {
    let mut s = String::from(
        "| case | engine | threads/ranks | particles | steps | loop s | M particle-steps/s | × native (1 thread) | computed in the timed loop | peak RSS MB | RSS bytes/particle | load before | note |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for t in timings {
        let f = |v: Option<f64>, d: usize| v.map_or("—".to_string(), |v| format!("{v:.d$}"));
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {} |\n",
            t.case,
            t.engine,
            t.parallel,
            t.particles,
            t.steps,
            f(t.loop_s, 2),
            f(t.particle_steps_per_s.map(|v| v / 1e6), 3),
            f(t.ratio_to_native_1, 2),
            t.outputs,
            f(t.peak_rss_mb, 1),
            f(t.rss_bytes_per_particle, 0),
            t.load_before,
            t.note.replace('|', "/").replace('\n', " ")
        ));
    }
    s
}

/// What the memory columns measure, under the tables of `bench.md`.
const RSS_NOTE: &str = "\nPeak RSS: the peak resident set of each run's processes together, in MB of 10⁶ bytes: each process's VmHWM as last read (every 0.1 s), summed over a run of several (mpirun and its ranks, or the orted that Open MPI starts beside LIGGGHTS or LAMMPS on one rank), bench.json's memory giving the largest process alone. It includes each engine's binary, libraries and interpreter (YADE's Python), which dominate the bytes per particle of a small case. Native runs in a demx process of its own, so its settling is not counted.\n";

#[cfg(test)]
mod tests {
    use super::*;

    fn timing(engine: &str, parallel: usize, round: usize, speed: Option<f64>) -> Timing {
        Timing {
            case: "bed".into(),
            engine: engine.into(),
            parallel,
            particles: 1000,
            steps: 10,
            loop_s: speed.map(|s| 1e4 / s),
            particle_steps_per_s: speed,
            ratio_to_native_1: None,
            outputs: String::new(),
            peak_rss_mb: None,
            rss_bytes_per_particle: None,
            memory: None,
            round,
            load_before: 1.0,
            note: String::new(),
        }
    }

    #[test]
    fn the_summary_takes_medians_over_rounds_and_ratios_within_each() {
        let mut all = Vec::new();
        // Native 10, 8, 12 M; LIGGGHTS 4, 4, 3 M: ratios 0.4, 0.5, 0.25 within the rounds.
        for (round, (n, l)) in [(10.0, 4.0), (8.0, 4.0), (12.0, 3.0)]
            .into_iter()
            .enumerate()
        {
            let mut this = vec![
                timing("native", 1, round, Some(n * 1e6)),
                timing("liggghts", 1, round, Some(l * 1e6)),
                timing("yade", 1, round, None),
            ];
            set_ratios(&mut this);
            all.extend(this);
        }
        let s = summarise(&all);
        assert_eq!(s.len(), 3);
        assert_eq!((s[0].median, s[0].range), (Some(10e6), Some((8e6, 12e6))));
        assert_eq!(s[0].median_ratio, Some(1.0));
        assert_eq!(s[1].median, Some(4e6));
        assert_eq!(s[1].median_ratio, Some(0.4));
        assert_eq!(
            (s[2].rounds, s[2].median, s[2].median_ratio),
            (0, None, None)
        );
        let table = summary_table(&s);
        assert!(table.contains("| bed | native | 1 | 3 | 10.000 | 8.000–12.000 | 1.00 |"));
        assert!(table.contains("| bed | yade | 1 | 0 | — | — | — |"));
        assert_eq!(median(vec![3.0, 1.0, 2.0, 4.0]), Some(2.5));
    }

    /// `--particles` raises the top of a box or a cylinder region so that the centres fill
    /// [`INSERT_FRACTION`] of their room; the count of a mill's charge is its own.
    #[test]
    fn particles_size_a_box_or_a_cylinder_region() {
        let (n, r) = (600, 0.002);
        let ball = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let highest = |c: &Case| c.spheres.iter().map(|s| s.position[2]).fold(0.0, f64::max);
        // hopper_quick: a cylinder of radius 24 mm from z = 0.5 mm; the centres' room is
        // π (24 − 2)² mm², starting 2 mm above the base.
        let hopper = load(
            Path::new("verification/cases/hopper_quick.toml"),
            Some(n),
            10,
        )
        .unwrap();
        assert_eq!(hopper.spheres.len(), n);
        let area = std::f64::consts::PI * 0.022 * 0.022;
        let top = 0.0005 + 2.0 * r + n as f64 * ball / (INSERT_FRACTION * area);
        let z = highest(&hopper);
        assert!(z <= top - r && z > 0.8 * (top - r), "{z} against {top}");
        for s in &hopper.spheres {
            assert!(s.position[0].hypot(s.position[1]) <= 0.024 - r + 1e-12);
        }
        // The dense bed: a box 0.1206 m square from z = 2.1 mm.
        let bed = load(Path::new("benches/dense-bed/bed.toml"), Some(n), 10).unwrap();
        assert_eq!(bed.spheres.len(), n);
        let room = (0.1206 - 2.0 * r).powi(2);
        let top = 0.0021 + 2.0 * r + n as f64 * ball / (INSERT_FRACTION * room);
        let z = highest(&bed);
        assert!(z <= top - r && z > 0.8 * (top - r), "{z} against {top}");
        let mill = load(Path::new("verification/cases/mill_quick.toml"), Some(n), 10).unwrap();
        assert_eq!(mill.spheres.len(), 448);
    }

    #[test]
    fn a_run_that_did_not_do_every_step_has_no_figure() {
        let case = load(Path::new("benches/dense-bed/bed.toml"), None, 200).unwrap();
        let n = case.spheres.len() as u64;
        let run = |steps, particles| Measured {
            loop_s: Some(1.0),
            steps,
            particles,
            memory: Memory::default(),
        };
        assert_eq!(shortfall(&run(Some(200), Some(n)), &case), None);
        assert_eq!(shortfall(&run(Some(200), None), &case), None);
        assert_eq!(
            shortfall(&run(Some(150), Some(n)), &case).as_deref(),
            Some("ran 150 of 200 steps")
        );
        assert!(shortfall(&run(None, Some(n)), &case)
            .unwrap()
            .contains("did not report"));
        assert_eq!(
            shortfall(&run(Some(200), Some(n - 1)), &case),
            Some(format!("{} particles at the end, of {n}", n - 1))
        );
        // What each engine computes in its loop, a tenth of the run apart.
        assert_eq!(
            outputs(&case, "liggghts"),
            "thermo every 20 steps; final dump after the loop"
        );
        assert!(outputs(&case, "native").starts_with("guards; "));
        assert!(outputs(&case, "yade").starts_with("progress line every 20 steps"));
    }

    #[test]
    fn the_table_gives_what_each_engine_computed_and_its_memory() {
        let mut t = timing("liggghts", 2, 0, Some(4e6));
        t.outputs = "thermo every 1 steps; final dump after the loop".into();
        t.peak_rss_mb = Some(86.34);
        t.rss_bytes_per_particle = Some(86_340.0);
        let table = table(&[t, timing("yade", 1, 0, None)]);
        assert!(table.contains("| computed in the timed loop | peak RSS MB | RSS bytes/particle |"));
        assert!(
            table.contains(
                "| thermo every 1 steps; final dump after the loop | 86.3 | 86340 | 1.00 |"
            ),
            "{table}"
        );
        assert!(table.contains("|  | — | — | 1.00 |"), "{table}");
    }

    #[test]
    fn natives_timing_records_at_the_first_and_last_step_only() {
        let mut case = load(Path::new("benches/dense-bed/bed.toml"), None, 500).unwrap();
        timing_outputs(&mut case);
        let o = &case.file.output;
        let every = |i: f64| (i / case.dt).round() as u64;
        assert_eq!(every(o.series_interval), 500);
        assert_eq!(crate::trajectory::particle_dump_every(&case), 500);
        assert!(!o.vtk && !o.hdf5 && o.checkpoint_interval == 0.0);
    }
}

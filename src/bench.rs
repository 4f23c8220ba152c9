//! `demx bench`: the same cases timed in every engine, side by side, in one run — native on 1 and
//! 2 threads, LIGGGHTS and LAMMPS on 1 and 2 MPI ranks, YADE on 1 thread — from one packing
//! settled natively, so every engine steps the identical particles. Speeds are particle-steps
//! per second of the time loop alone (native's stepping time, LIGGGHTS' and LAMMPS' `Loop
//! time`, YADE's `O.realtime`), and ratios are to native on one thread. An engine that cannot
//! express a case gets no figure, and its row says why. Runs go one after another; the load
//! of the machine before each is recorded, since a busy core makes any figure meaningless.

use std::path::{Path, PathBuf};
use std::time::Duration;

use serde::Serialize;

use crate::case::Case;
use crate::engine::{lammps, liggghts, native, yade};
use crate::error::{Error, Result};
use crate::io::atomic::write_atomic;
use crate::run_folder::RunFolder;
use crate::verify::execute::load_average;
use crate::verify::suite::{load_case_doc, read_case_doc, set_key};

/// What to time.
#[derive(Clone, Debug)]
pub struct Options {
    /// The case files.
    pub cases: Vec<PathBuf>,
    /// Particles of an inserted case (sets `particles.0.count` and the insertion region's
    /// height); `None` keeps the case's own count.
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

/// Loads a bench case with `steps` steps (and `particles`, for an inserted case in a box region:
/// the region's height grows with the count so that the spheres fill [`INSERT_FRACTION`] of the
/// box their centres may take, as in the case's own region).
fn load(path: &Path, particles: Option<usize>, steps: u64) -> Result<Case> {
    let mut doc = read_case_doc(path)?;
    // `--particles` sizes the box-filled dense bed; other cases (a hopper's cylindrical bin,
    // particles from a list or a packing file) keep their own count. The document is not
    // checked yet, so every key is looked up, never indexed (indexing a missing key panics).
    let at = |v: Option<&toml::Value>, key: &str| v.and_then(|v| v.get(key)).cloned();
    let first = doc.get("particles").and_then(|p| p.get(0)).cloned();
    let region = at(first.as_ref(), "region");
    let boxed = at(region.as_ref(), "shape").is_some_and(|s| s.as_str() == Some("box"));
    if let Some(n) = particles.filter(|_| boxed) {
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
        let corner = |key: &str| -> Vec<f64> {
            at(region.as_ref(), key)
                .and_then(|v| v.as_array().cloned())
                .map(|a| a.iter().filter_map(toml::Value::as_float).collect())
                .unwrap_or_default()
        };
        let (min, max) = (corner("min"), corner("max"));
        if min.len() != 3 || max.len() != 3 {
            return Err(bad("--particles needs a box insertion region".into()));
        }
        // Insertion keeps whole spheres inside the region: the centres lie within r of its
        // faces, so the centres' box is 2r narrower in each direction.
        let area = (max[0] - min[0] - 2.0 * r) * (max[1] - min[1] - 2.0 * r);
        if area <= 0.0 {
            return Err(bad("--particles needs a region wider than a sphere".into()));
        }
        let volume = n as f64 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let top = min[2] + 2.0 * r + volume / (INSERT_FRACTION * area);
        set_key(
            &mut doc,
            "particles.0.region.max.2",
            toml::Value::Float(top),
        )
        .map_err(bad)?;
    }
    let mut case = load_case_doc(path, &doc)?;
    case.steps = steps;
    Ok(case)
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
    let p = opts.out.join("bench.md");
    write_atomic(&p, |f| std::io::Write::write_all(f, table.as_bytes()))
        .map_err(|e| Error::io(&p, e))?;
    print!("{table}");
    Ok(all)
}

/// One case's timings: the case settled natively once (in `out/NAME/settle`), then timed on
/// every engine configuration from the same packing, each compared with native on one thread.
fn bench_case(opts: &Options, path: &Path) -> Result<Vec<Timing>> {
    let case = load(path, opts.particles, opts.steps)?;
    let name = case.name().to_string();
    let base = opts.out.join(&name);
    let settle = RunFolder::create(&base.join("settle"), false)?;
    eprintln!("{name}: settling {} particles natively", case.spheres.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .map_err(|e| Error::Run(e.to_string()))?;
    let case = pool.install(|| native::settle(&case, &settle))?;
    drop(settle);
    let configs: Vec<(&str, usize)> = if opts.native_only {
        vec![("native", 1), ("native", 2)]
    } else {
        vec![
            ("native", 1),
            ("native", 2),
            ("liggghts", 1),
            ("liggghts", 2),
            ("yade", 1),
            ("lammps", 1),
            ("lammps", 2),
        ]
    };
    let mut timings: Vec<Timing> = Vec::new();
    for round in 0..opts.repeat.max(1) {
        let mut this: Vec<Timing> = Vec::new();
        for &(engine, k) in &configs {
            let mut t = time_engine(&case, &name, &base, engine, k)?;
            t.round = round;
            this.push(t);
        }
        set_ratios(&mut this);
        timings.extend(this);
    }
    Ok(timings)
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

/// One engine on `k` threads or ranks, run into `base/ENGINE-k`: its speed in particle-steps
/// per second of its time loop, or a note saying why there is none.
fn time_engine(case: &Case, name: &str, base: &Path, engine: &str, k: usize) -> Result<Timing> {
    let n = case.spheres.len();
    let load_before = load_average().unwrap_or(f64::NAN);
    let dir = base.join(format!("{engine}-{k}"));
    let folder = RunFolder::create(&dir, true)?;
    eprintln!("{name}: {engine} on {k} (load {load_before:.2}) …");
    let result = loop_seconds(case, &folder, engine, k);
    let (loop_s, note) = match result {
        Ok(Some(t)) => (Some(t), String::new()),
        Ok(None) => (None, "the engine reported no loop time".into()),
        Err(e) => (None, e.to_string()),
    };
    let speed = loop_s.map(|t| n as f64 * case.steps as f64 / t);
    eprintln!(
        "{name}: {engine} on {k}: {}",
        speed.map_or(note.clone(), |s| format!(
            "{:.3} M particle-steps/s",
            s / 1e6
        ))
    );
    Ok(Timing {
        case: name.to_string(),
        engine: engine.to_string(),
        parallel: k,
        particles: n,
        steps: case.steps,
        loop_s,
        particle_steps_per_s: speed,
        ratio_to_native_1: None,
        round: 0,
        load_before,
        note,
    })
}

/// The seconds one engine's time loop took on `k` threads or ranks (an hour at most), as the
/// engine reports them; an engine that is not installed is an error.
fn loop_seconds(case: &Case, folder: &RunFolder, engine: &str, k: usize) -> Result<Option<f64>> {
    let limit = Duration::from_secs(3600);
    match engine {
        "native" => native::run(case, folder, k)
            .map(|(_, s)| Some(s.particles as f64 * s.steps as f64 / s.particle_steps_per_s)),
        "liggghts" if liggghts::runner::available() => {
            let runner = liggghts::Runner {
                timeout: limit,
                ranks: k,
                ..liggghts::Runner::default()
            };
            liggghts::run(case, folder, &runner).map(|(_, f)| f.loop_time_s)
        }
        "lammps" if lammps::available() => {
            let runner = liggghts::Runner {
                timeout: limit,
                ranks: k,
                ..lammps::runner()
            };
            lammps::run(case, folder, &runner).map(|(_, f)| f.loop_time_s)
        }
        "yade" if yade::runner::available() => {
            let runner = yade::Runner {
                timeout: limit,
                threads: k,
                ..yade::Runner::default()
            };
            yade::run(case, folder, &runner).map(|(_, r)| r.finished.realtime_s)
        }
        _ => Err(Error::Run(format!(
            "{engine} is not installed (apt-get install {engine})"
        ))),
    }
}

/// The Markdown table of the timings.
pub fn table(timings: &[Timing]) -> String {
    let mut s = String::from(
        "| case | engine | threads/ranks | particles | steps | loop s | M particle-steps/s | × native (1 thread) | load before | note |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for t in timings {
        let f = |v: Option<f64>, d: usize| v.map_or("—".to_string(), |v| format!("{v:.d$}"));
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {} |\n",
            t.case,
            t.engine,
            t.parallel,
            t.particles,
            t.steps,
            f(t.loop_s, 2),
            f(t.particle_steps_per_s.map(|v| v / 1e6), 3),
            f(t.ratio_to_native_1, 2),
            t.load_before,
            t.note.replace('|', "/").replace('\n', " ")
        ));
    }
    s
}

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
}

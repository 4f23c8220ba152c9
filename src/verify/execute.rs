//! Running a suite's cases: every variant (entry × sweep value × seed) is loaded, settled once
//! natively when it asks (so every engine starts from the identical packing), then run in each
//! of its engines. Independent runs go in parallel up to the job count.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use super::engines::{Engine, Refusal};
use super::suite::{load_case_doc, set_key, Suite};
use crate::case::Case;
use crate::engine::native;
use crate::error::{Error, Result};
use crate::run_folder::RunFolder;

/// One case as run: an entry, at one sweep value and one seed.
pub struct Variant {
    /// Index of the entry in the suite.
    pub entry: usize,
    /// Index of the sweep value (0 without a sweep).
    pub point: usize,
    /// The sweep point's abscissa (its `at`, or the value where it is a number).
    pub sweep_value: Option<f64>,
    /// A label for reports (`target e = 0.5`), empty without a sweep.
    pub label: String,
    /// Index of the seed (0 without seeds).
    pub seed: usize,
    /// The resolved case, settled.
    pub case: Case,
    /// The variant's folder under the output folder.
    pub dir: PathBuf,
}

/// How one engine run of one variant ended.
pub enum Outcome {
    /// It ran; its metrics (the same JSON as `metrics.json`).
    Done {
        /// The metrics.
        metrics: serde_json::Value,
        /// Reasons the run cannot be compared although it ran.
        not_comparable: Vec<String>,
        /// Wall time, s.
        wall_time_s: f64,
    },
    /// The engine is not installed.
    Skipped(String),
    /// The engine cannot express the case.
    NotComparable(String),
    /// The run failed.
    Failed(String),
}

/// The runs of a suite.
pub struct Runs {
    /// Every variant.
    pub variants: Vec<Variant>,
    /// `outcomes[v]`: the outcome of each engine of variant v's entry, in the entry's order.
    pub outcomes: Vec<Vec<(Engine, Outcome)>>,
}

/// The folder name of a variant: `runs/ENTRY/p{point}_s{seed}`.
fn variant_dir(out: &Path, entry: &str, point: usize, seed: usize) -> PathBuf {
    out.join("runs")
        .join(entry)
        .join(format!("p{point}_s{seed}"))
}

/// The case of entry `k` with its sweep key set to `value` (for drawing a reference as a curve
/// between the sweep's points).
pub fn case_at(suite: &Suite, k: usize, value: f64) -> Result<Case> {
    let e = &suite.file.entries[k];
    let path = suite.case_path(e);
    let mut doc = suite.case_doc(k)?;
    if let Some(sw) = &e.sweep {
        set_key(&mut doc, &sw.key, toml::Value::Float(value))
            .map_err(|m| Error::input(&suite.path, format!("entry[{k}].sweep.key"), m))?;
    }
    load_case_doc(&path, &doc)
}

/// Which runs to make: per entry, the seed indices (into `seeds.values`; `[0]` without seeds)
/// and the engines (those of the entry, or fewer when seeds are added for an inconclusive test).
#[derive(Clone, Debug, Default)]
pub struct Plan {
    /// `entries[k]`: (seed indices, engines) of entry k; empty seeds run nothing.
    pub entries: Vec<(Vec<usize>, Vec<Engine>)>,
}

impl Plan {
    /// The first round: every entry in all its engines, at all its seeds — or, where the seeds
    /// grow (`initial`), at the first seed alone (see [`rest_of_initial`]).
    pub fn initial(suite: &Suite) -> Plan {
        Plan {
            entries: suite
                .file
                .entries
                .iter()
                .map(|e| {
                    let n = e.seeds.as_ref().map_or(1, |s| match s.initial {
                        Some(_) => 1,
                        None => s.values.len(),
                    });
                    ((0..n).collect(), e.engines.clone())
                })
                .collect(),
        }
    }

    /// Whether the plan runs nothing.
    pub fn is_empty(&self) -> bool {
        self.entries.iter().all(|(s, _)| s.is_empty())
    }
}

impl Runs {
    /// Adds another round's runs.
    pub fn extend(&mut self, more: Runs) {
        self.variants.extend(more.variants);
        self.outcomes.extend(more.outcomes);
    }

    /// The seed indices run so far for entry k.
    pub fn seeds_of(&self, k: usize) -> Vec<usize> {
        let mut s: Vec<usize> = self
            .variants
            .iter()
            .filter(|v| v.entry == k)
            .map(|v| v.seed)
            .collect();
        s.sort_unstable();
        s.dedup();
        s
    }
}

/// Loads the variants of the suite that `plan` asks for (bad cases and bad sweep keys are input
/// errors naming the suite's key).
pub fn variants(
    suite: &Suite,
    out: &Path,
    plan: &Plan,
) -> Result<Vec<(Variant, Option<crate::case::Settle>)>> {
    let mut all = Vec::new();
    for (k, e) in suite.file.entries.iter().enumerate() {
        let wanted = &plan.entries[k].0;
        if wanted.is_empty() {
            continue;
        }
        let path = suite.case_path(e);
        let doc = suite.case_doc(k)?;
        let points: Vec<Option<&toml::Value>> = match &e.sweep {
            Some(s) => s.values.iter().map(Some).collect(),
            None => vec![None],
        };
        let seeds: Vec<Option<&toml::Value>> = match &e.seeds {
            Some(s) => s.values.iter().map(Some).collect(),
            None => vec![None],
        };
        for (p, value) in points.iter().enumerate() {
            for (s, seed) in seeds.iter().enumerate() {
                if !wanted.contains(&s) {
                    continue;
                }
                let mut d = doc.clone();
                for (what, sweep, v) in [("sweep", &e.sweep, value), ("seeds", &e.seeds, seed)] {
                    if let (Some(sw), Some(v)) = (sweep, v) {
                        set_key(&mut d, &sw.key, (*v).clone()).map_err(|m| {
                            Error::input(&suite.path, format!("entry[{k}].{what}.key"), m)
                        })?;
                    }
                }
                let case = load_case_doc(&path, &d)?;
                let settle = case.settle.clone();
                all.push((
                    Variant {
                        entry: k,
                        point: p,
                        sweep_value: e.sweep.as_ref().and_then(|s| s.abscissa(p)),
                        label: e.sweep.as_ref().map_or(String::new(), |s| s.point_label(p)),
                        seed: s,
                        dir: variant_dir(out, &e.name, p, s),
                        case,
                    },
                    settle,
                ));
            }
        }
    }
    Ok(all)
}

/// The one-minute load average (Linux), if it can be read.
pub fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
}

/// The cores not busy right now (one minute load average), at least one: the harness never
/// starts more work than the machine has room for.
pub fn free_cores() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let load = load_average().unwrap_or(0.0);
    (cores as f64 - load).round().clamp(1.0, cores as f64) as usize
}

/// Runs `tasks` on up to `jobs` threads, calling `f` on each; results in task order.
pub fn parallel<T: Sync, R: Send>(tasks: &[T], jobs: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..tasks.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..jobs.clamp(1, tasks.len().max(1)) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k >= tasks.len() {
                    break;
                }
                let r = f(&tasks[k]);
                results.lock().unwrap_or_else(|p| p.into_inner())[k] = Some(r);
            });
        }
    });
    results
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
        .into_iter()
        .map(|r| r.expect("every task ran"))
        .collect()
}

/// Settles every variant of the plan that asks (in parallel) and runs each in the plan's engines
/// of its entry; an engine in `excluded` (with the reason) is reported as skipped, not run.
pub fn run_all(
    suite: &Suite,
    out: &Path,
    plan: &Plan,
    excluded: &[(Engine, String)],
    jobs: usize,
    time_limit: Duration,
    say: &(dyn Fn(&str) + Sync),
) -> Result<Runs> {
    let loaded = variants(suite, out, plan)?;
    let threads = if jobs > 1 { 1 } else { free_cores() };
    let settled: Vec<Result<Variant>> = parallel(&loaded, jobs, |(v, settle)| {
        let mut v = Variant {
            entry: v.entry,
            point: v.point,
            sweep_value: v.sweep_value,
            label: v.label.clone(),
            seed: v.seed,
            case: v.case.clone(),
            dir: v.dir.clone(),
        };
        if settle.is_some() {
            let t0 = Instant::now();
            v.case = settle_case(&v.case, &v.dir, threads)?;
            say(&format!(
                "settled {} {} in {:.1} s",
                suite.file.entries[v.entry].name,
                v.dir.file_name().unwrap_or_default().to_string_lossy(),
                t0.elapsed().as_secs_f64()
            ));
        }
        Ok(v)
    });
    let variants: Vec<Variant> = settled.into_iter().collect::<Result<_>>()?;
    let tasks: Vec<(usize, Engine)> = variants
        .iter()
        .enumerate()
        .flat_map(|(k, v)| plan.entries[v.entry].1.iter().map(move |&e| (k, e)))
        .collect();
    let done = AtomicUsize::new(0);
    let total = tasks.len();
    let outcomes = parallel(&tasks, jobs, |&(k, engine)| {
        let v = &variants[k];
        let outcome = match excluded.iter().find(|(e, _)| *e == engine) {
            Some((_, why)) => Outcome::Skipped(why.clone()),
            None => run_one(v, engine, threads, time_limit),
        };
        let n = done.fetch_add(1, Ordering::SeqCst) + 1;
        let status = match &outcome {
            Outcome::Done { wall_time_s, .. } => format!("done in {wall_time_s:.1} s"),
            Outcome::Skipped(r) => format!("skipped: {r}"),
            Outcome::NotComparable(r) => format!("not comparable: {r}"),
            Outcome::Failed(r) => format!("FAILED: {r}"),
        };
        say(&format!(
            "[{n}/{total}] {} {}{} {}: {status}",
            suite.file.entries[v.entry].name,
            v.label,
            if suite.file.entries[v.entry].seeds.is_some() {
                format!(" seed {}", seed_label(suite, v))
            } else {
                String::new()
            },
            engine.name()
        ));
        (k, engine, outcome)
    });
    let mut per: Vec<Vec<(Engine, Outcome)>> = variants.iter().map(|_| Vec::new()).collect();
    for (k, engine, o) in outcomes {
        per[k].push((engine, o));
    }
    Ok(Runs {
        variants,
        outcomes: per,
    })
}

/// A variant's seed as the suite writes it (the value the case key is set to, `seed 1`), not
/// its index.
pub fn seed_label(suite: &Suite, v: &Variant) -> String {
    suite.file.entries[v.entry]
        .seeds
        .as_ref()
        .and_then(|s| s.values.get(v.seed))
        .map_or_else(|| (v.seed + 1).to_string(), |x| x.to_string())
}

/// The second round of entries whose seeds grow: their other `initial` seeds, in the engines
/// whose first run is comparable. An engine whose first packing ran with a measured artefact,
/// or that cannot run the case, is not comparable whatever further packings give, so they are
/// not run; one that failed has failed.
pub fn rest_of_initial(suite: &Suite, runs: &Runs) -> Plan {
    let entries = suite
        .file
        .entries
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let Some(initial) = e.seeds.as_ref().and_then(|s| s.initial) else {
                return (Vec::new(), Vec::new());
            };
            let comparable = |engine: Engine| {
                runs.variants
                    .iter()
                    .zip(&runs.outcomes)
                    .filter(|(v, _)| v.entry == k)
                    .flat_map(|(_, o)| o.iter())
                    .filter(|(en, _)| *en == engine)
                    .all(|(_, o)| {
                        matches!(o, Outcome::Done { not_comparable, .. } if not_comparable.is_empty())
                    })
            };
            let engines: Vec<Engine> = e.engines.iter().copied().filter(|&en| comparable(en)).collect();
            if engines.is_empty() {
                return (Vec::new(), Vec::new());
            }
            ((1..initial).collect(), engines)
        })
        .collect();
    Plan { entries }
}

/// The seeds to add after a round: for each entry whose `seeds` allow growth (`initial`), the
/// engines of its inconclusive equivalence checks (and their references) at as many further
/// seeds as the interval's 1/√n shrinkage predicts it needs (at least one), within the seeds the
/// suite gives. Empty when nothing is inconclusive or the budget is spent.
pub fn more_seeds(suite: &Suite, runs: &Runs, comparisons: &[super::compare::Comparison]) -> Plan {
    let entries = suite
        .file
        .entries
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let none = (Vec::new(), Vec::new());
            let Some(seeds) = e.seeds.as_ref().filter(|s| s.initial.is_some()) else {
                return none;
            };
            let ran = runs.seeds_of(k);
            let budget = seeds.values.len();
            let mut target = ran.len();
            let mut engines: Vec<Engine> = Vec::new();
            for c in comparisons
                .iter()
                .filter(|c| c.entry == e.name && c.status == super::compare::Status::Inconclusive)
            {
                let need = match &c.equivalence {
                    Some(eq) => super::stats::seeds_needed(eq).unwrap_or(budget),
                    None => ran.len() + 1,
                };
                target = target.max(need.max(ran.len() + 1).min(budget));
                for name in [&c.engine, &c.reference] {
                    if let Some(en) = Engine::parse(name).filter(|en| !engines.contains(en)) {
                        engines.push(en);
                    }
                }
            }
            let add: Vec<usize> = (0..budget)
                .filter(|s| !ran.contains(s))
                .take(target.saturating_sub(ran.len()))
                .collect();
            if add.is_empty() || engines.is_empty() {
                return none;
            }
            engines.sort();
            (add, engines)
        })
        .collect();
    Plan { entries }
}

/// Settles a case natively in `dir/settle` on `threads` threads: the case every engine then
/// starts from, with the settled packing.
pub fn settle_case(case: &Case, dir: &Path, threads: usize) -> Result<Case> {
    let folder = RunFolder::create(&dir.join("settle"), true)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Run(e.to_string()))?;
    pool.install(|| native::settle(case, &folder))
}

/// Runs a variant in one engine into `v.dir/ENGINE`, writes its `metrics.json` and pictures.
pub fn run_one(v: &Variant, engine: Engine, threads: usize, time_limit: Duration) -> Outcome {
    let dir = v.dir.join(engine.name());
    let folder = match RunFolder::create(&dir, true) {
        Ok(f) => f,
        Err(e) => return Outcome::Failed(e.to_string()),
    };
    let t0 = Instant::now();
    match engine.run(&v.case, &folder, threads, time_limit) {
        Ok(run) => {
            let metrics = super::measure::metrics(&v.case, &run.traj, engine.name(), run.stats);
            if let Err(e) = folder.write_json("metrics.json", &metrics) {
                return Outcome::Failed(e.to_string());
            }
            for p in super::measure::write_artefacts(&v.case, &run.traj, &dir) {
                folder.log(&format!("not drawn: {p}"));
            }
            Outcome::Done {
                metrics,
                not_comparable: run.not_comparable,
                wall_time_s: t0.elapsed().as_secs_f64(),
            }
        }
        Err(Refusal::NotComparable(r)) => {
            folder.log(&format!("not comparable: {r}"));
            Outcome::NotComparable(r)
        }
        Err(Refusal::Failed(r)) => {
            folder.log(&format!("failed: {r}"));
            Outcome::Failed(format!("{r} (see {})", dir.join("run.log").display()))
        }
    }
}

//! The harness: `demx verify [SUITE]` runs a suite's cases in native, LIGGGHTS and YADE,
//! computes every metric with the same code, compares each with its references, and writes
//! `report.md`, `report.html`, `summary.json`, `junit.xml` and plots.
//!
//! Pipeline: [`suite`] (what to run and compare) → [`execute`] (settle once, run every engine,
//! in parallel) → [`measure`] (metrics.json of each run) → [`compare`] (values against
//! [`references`] — closed forms and the [`published`] curves — or other engines, with
//! tolerances; ensembles by [`stats`], with more packings added while a test is inconclusive)
//! → [`report_plots`] → [`report`] and [`report_html`] (with [`told`]: what each engine was
//! told, and [`units`]: each metric's unit).
//!
//! Verdicts fail closed: an engine that the suite runs and that is not installed stops the run
//! (exit 1) unless the user excluded it by name (`--engines`, `--allow-missing`); the excluded
//! ones are reported as skipped, with who excluded them.

pub mod compare;
pub mod engines;
pub mod execute;
pub mod measure;
pub mod published;
pub mod references;
pub mod report;
pub mod report_html;
pub mod report_plots;
pub mod report_published;
pub mod stats;
pub mod suite;
pub mod told;
pub mod units;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

pub use compare::{Comparison, Status};
pub use engines::Engine;
pub use suite::Suite;

use crate::error::{Error, Result};

/// The suite `demx verify` runs with no argument.
pub const QUICK_SUITE: &str = "verification/quick.toml";

/// How to run a suite.
#[derive(Clone, Debug)]
pub struct Options {
    /// The engines to run (the others are excluded: reported as skipped).
    pub engines: Vec<Engine>,
    /// Engines that may be missing: skipped, not failed, when not installed.
    pub allow_missing: Vec<Engine>,
    /// The output folder.
    pub out: PathBuf,
    /// Runs in parallel (capped at the free cores).
    pub jobs: usize,
    /// Wall-clock limit of one external run.
    pub time_limit: Duration,
    /// Print progress lines.
    pub verbose: bool,
}

/// What a verification found.
pub struct Verdict {
    /// Every comparison.
    pub comparisons: Vec<Comparison>,
    /// Where the reports are.
    pub out: PathBuf,
}

impl Verdict {
    /// Whether any comparison failed or stayed inconclusive.
    pub fn failed(&self) -> bool {
        self.comparisons.iter().any(|c| c.status.fails_the_run())
    }
}

/// Runs a suite and writes its reports into `opts.out`.
pub fn verify(suite_path: &Path, opts: &Options) -> Result<Verdict> {
    let suite = Suite::load(suite_path)?;
    crate::progress::silence();
    let t0 = Instant::now();
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::io(&opts.out, e))?;
    let jobs = opts.jobs.min(execute::free_cores()).max(1);
    let say = |m: &str| {
        if opts.verbose {
            eprintln!("{m}");
        }
    };
    let (availability, excluded) = engine_availability(&suite, opts)?;
    for (e, why) in &excluded {
        say(&format!("{}: skipped — {why}", e.name()));
    }
    say(&format!(
        "suite {} ({}): {} entries, {jobs} job(s)",
        suite.file.name,
        suite.path.display(),
        suite.file.entries.len()
    ));
    let runs = run_rounds(&suite, opts, &excluded, jobs, &say)?;
    let comparisons = compare::compare(&suite, &runs);
    let wall = t0.elapsed().as_secs_f64();
    write_reports(opts, &suite, &availability, &runs, &comparisons, wall)?;
    Ok(Verdict {
        comparisons,
        out: opts.out.clone(),
    })
}

/// Runs the suite's rounds: the first seed of every entry, then the rest of the initial plan,
/// then more seeds while an entry's equivalence test stays inconclusive.
fn run_rounds(
    suite: &Suite,
    opts: &Options,
    excluded: &[(Engine, String)],
    jobs: usize,
    say: &(dyn Fn(&str) + Sync),
) -> Result<execute::Runs> {
    let mut plan = execute::Plan::initial(suite);
    let mut runs = execute::Runs {
        variants: Vec::new(),
        outcomes: Vec::new(),
    };
    let mut round = 1;
    while !plan.is_empty() {
        let more = execute::run_all(
            suite,
            &opts.out,
            &plan,
            excluded,
            jobs,
            opts.time_limit,
            say,
        )?;
        runs.extend(more);
        plan = if round == 1 {
            execute::rest_of_initial(suite, &runs)
        } else {
            execute::more_seeds(suite, &runs, &compare::compare(suite, &runs))
        };
        round += 1;
        say_plan(suite, &runs, &plan, round, say);
    }
    Ok(runs)
}

/// Says what round `round`'s plan does: in round 2, the engines not run on more packings
/// because their first was not comparable; later, the inconclusive entries given more seeds.
fn say_plan(
    suite: &Suite,
    runs: &execute::Runs,
    plan: &execute::Plan,
    round: usize,
    say: &(dyn Fn(&str) + Sync),
) {
    for (k, (seeds, engines)) in plan.entries.iter().enumerate() {
        if round == 2 {
            let entry = &suite.file.entries[k];
            for en in entry.engines.iter().filter(|en| !engines.contains(en)) {
                if entry.seeds.as_ref().is_some_and(|s| s.initial.is_some()) {
                    say(&format!(
                        "{}: {}'s first packing is not comparable (or failed): not run on more",
                        entry.name,
                        en.name()
                    ));
                }
            }
        } else if !seeds.is_empty() {
            let names: Vec<&str> = engines.iter().map(|e| e.name()).collect();
            say(&format!(
                "round {round}: {} is inconclusive after {} seed(s); adding {} in {}",
                suite.file.entries[k].name,
                runs.seeds_of(k).len(),
                seeds.len(),
                names.join(", ")
            ));
        }
    }
}

/// Draws the figures and writes the reports (`summary.json`, `junit.xml`, `report.md`,
/// `report.html`) into `opts.out`.
fn write_reports(
    opts: &Options,
    suite: &Suite,
    availability: &[(Engine, std::result::Result<(), String>)],
    runs: &execute::Runs,
    comparisons: &[Comparison],
    wall: f64,
) -> Result<()> {
    let curve = |k: usize, n: usize| reference_curve(suite, k, n);
    let mut figures = report_plots::ensemble_figures(&opts.out, suite, comparisons)?;
    figures.extend(report_plots::write_plots(
        &opts.out,
        suite,
        comparisons,
        &curve,
    )?);
    figures.extend(report_plots::bulk_figures(&opts.out, suite, runs)?);
    figures.extend(report_published::published_figures(
        &opts.out,
        suite,
        comparisons,
    )?);
    report::write_summary(
        &opts.out.join("summary.json"),
        suite,
        availability,
        comparisons,
        wall,
    )?;
    report::write_junit(&opts.out.join("junit.xml"), suite, comparisons)?;
    report::write_markdown(
        &opts.out.join("report.md"),
        suite,
        availability,
        runs,
        comparisons,
        &figures,
        wall,
    )?;
    report_html::write_html(
        &opts.out.join("report.html"),
        suite,
        availability,
        runs,
        comparisons,
        &figures,
        wall,
    )
}

/// Each engine's availability for the report (`Err` with the reason where it does not run),
/// and the engines excluded from this run with the reason. An engine that an entry of the suite
/// runs, that the user did not exclude and that is not installed is an error: the run fails
/// closed, naming the package.
#[allow(clippy::type_complexity)]
fn engine_availability(
    suite: &Suite,
    opts: &Options,
) -> Result<(
    Vec<(Engine, std::result::Result<(), String>)>,
    Vec<(Engine, String)>,
)> {
    let mut availability = Vec::new();
    let mut excluded = Vec::new();
    let mut missing = Vec::new();
    for e in Engine::ALL {
        let used = suite.file.entries.iter().any(|x| x.engines.contains(&e));
        let why = if !opts.engines.contains(&e) {
            Some("excluded by --engines".to_string())
        } else {
            match e.available() {
                Ok(()) => None,
                Err(r) if opts.allow_missing.contains(&e) => {
                    Some(format!("not installed, allowed by --allow-missing: {r}"))
                }
                Err(r) => {
                    if used {
                        missing.push(r.clone());
                    }
                    Some(r)
                }
            }
        };
        match why {
            Some(w) => {
                availability.push((e, Err(w.clone())));
                excluded.push((e, w));
            }
            None => availability.push((e, Ok(()))),
        }
    }
    if !missing.is_empty() {
        return Err(Error::Run(format!(
            "{} (or exclude it by name: --engines native,… or --allow-missing NAME)",
            missing.join("; ")
        )));
    }
    Ok((availability, excluded))
}

/// An analytic reference of entry k's check n as a curve over the sweep's range (40 points),
/// empty where it cannot be drawn (no numeric sweep, not analytic, no closed form, or a sweep
/// plotted against its `at`, whose axis is not the key's).
fn reference_curve(suite: &Suite, k: usize, n: usize) -> Vec<(f64, f64)> {
    let e = &suite.file.entries[k];
    let (Some(sweep), suite::Reference::Analytic(name)) = (&e.sweep, &e.checks[n].reference) else {
        return Vec::new();
    };
    if sweep.at.is_some() {
        return Vec::new();
    }
    let xs: Vec<f64> = sweep.values.iter().filter_map(suite::number).collect();
    let (lo, hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if !(lo.is_finite() && hi > lo) {
        return Vec::new();
    }
    (0..=40)
        .filter_map(|i| {
            let x = lo + (hi - lo) * i as f64 / 40.0;
            let case = execute::case_at(suite, k, x).ok()?;
            references::evaluate(name, &case).ok().map(|(y, _)| (x, y))
        })
        .collect()
}

/// The short table `demx verify` prints.
pub fn print_table(v: &Verdict) {
    let width = v
        .comparisons
        .iter()
        .map(|c| c.name.chars().count())
        .max()
        .unwrap_or(10)
        .min(100);
    let mut header = String::from("comparison");
    while header.chars().count() < width {
        header.push(' ');
    }
    println!(
        "{header}  {:>12}  {:>12}  {:<14}  reason",
        "value", "reference", "verdict"
    );
    for c in &v.comparisons {
        let value = c.values.get(&c.engine).copied().flatten();
        let reference = c.values.get(&c.reference).copied().flatten();
        let num = |x: Option<f64>| x.map_or("—".to_string(), |x| format!("{x:.6}"));
        let mut name: String = c.name.chars().take(width).collect();
        while name.chars().count() < width {
            name.push(' ');
        }
        let why = if c.status == Status::Pass && c.equivalence.is_none() {
            String::new()
        } else {
            format!("  {}", c.reason)
        };
        println!(
            "{name}  {:>12}  {:>12}  {:<14}{why}",
            num(value),
            num(reference),
            c.status.word()
        );
    }
    println!(
        "{} — {} and {}",
        report::totals_line(&v.comparisons),
        v.out.join("report.md").display(),
        v.out.join("report.html").display()
    );
}

//! The PNG plots of a verification, under `plots/`, each in every engine's own colour
//! ([`crate::plot::engine_colour`]) and named after its entry and metric: swept metrics against
//! the sweep with the reference, each engine's difference from the reference within the
//! tolerance band, the ensemble intervals, the discharge curves and the mill's power. Each is
//! returned as a [`Figure`], which `report.md` links and `report.html` embeds.

use std::path::{Path, PathBuf};

use super::compare::Comparison;
use super::engines::Engine;
use super::execute::{Outcome, Runs, Variant};
use super::suite::{Check, Entry, Suite};
use super::units;
use crate::error::{Error, Result};
use crate::plot::{bar_chart, engine_colour, line_chart, Series};

/// One figure of an entry: one picture, or several side by side (each engine's occupancy map).
#[derive(Clone, Debug)]
pub struct Figure {
    /// The entry it belongs to.
    pub entry: String,
    /// What it shows.
    pub caption: String,
    /// (label, path relative to the output folder) of each picture.
    pub panels: Vec<(String, String)>,
}

impl Figure {
    /// One picture.
    pub(super) fn single(entry: &str, caption: String, rel: String) -> Figure {
        Figure {
            entry: entry.to_string(),
            panels: vec![(caption.clone(), rel)],
            caption,
        }
    }
}

/// A name fit for a file: letters, digits, `.`, `-` and `_` kept, anything else `_`.
pub fn file_stem(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Draws a line chart into `out/rel`, creating its folder.
pub(super) fn draw_line_chart(
    out: &Path,
    rel: &str,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<()> {
    let path = out.join(rel);
    std::fs::create_dir_all(path.parent().unwrap_or(out)).map_err(|err| Error::io(out, err))?;
    line_chart(&path, title, x_label, y_label, series).map_err(|err| Error::io(&path, err))
}

/// Plots of swept entries: each check's metric against the sweep value, one series per engine
/// and the reference as a line (`plots/ENTRY_METRIC_vs_REFERENCE.png`). Returns the figures
/// written.
///
/// `curve(entry, check)` gives a reference as a dense curve where one can be computed (an
/// analytic reference between the sweep's points); a second plot per check shows each engine's
/// difference from the reference with the tolerance band, where the first cannot show it.
pub fn write_plots(
    out: &Path,
    suite: &Suite,
    comparisons: &[Comparison],
    curve: &dyn Fn(usize, usize) -> Vec<(f64, f64)>,
) -> Result<Vec<Figure>> {
    let mut written = Vec::new();
    for (k, e) in suite.file.entries.iter().enumerate() {
        let Some(sweep) = &e.sweep else { continue };
        for (n, check) in e.checks.iter().enumerate() {
            let cs: Vec<&Comparison> = comparisons
                .iter()
                .filter(|c| c.entry == e.name && c.metric == check.metric)
                .collect();
            let Some(charts) = sweep_charts(e, check, &cs, curve(k, n)) else {
                continue;
            };
            let x_label = sweep.label.clone().unwrap_or_else(|| sweep.key.clone());
            for (rel, title, y_label, series) in charts {
                draw_line_chart(out, &rel, &title, &x_label, &y_label, &series)?;
                written.push(Figure::single(&e.name, title, rel));
            }
        }
    }
    Ok(written)
}

/// One line chart to draw: its file (relative to the output folder), title, y-axis label and
/// series.
type Chart = (String, String, String, Vec<Series>);

/// The points of engine (or reference) `label` in a check's comparisons: (sweep value, metric),
/// the first comparison's at each sweep value, by sweep value.
pub(super) fn sweep_points(cs: &[&Comparison], label: &str) -> Vec<(f64, f64)> {
    let mut seen = Vec::new();
    for c in cs {
        if let (Some(x), Some(Some(y))) = (c.sweep_value, c.values.get(label)) {
            if !seen.iter().any(|(a, _): &(f64, f64)| *a == x) {
                seen.push((x, *y));
            }
        }
    }
    seen.sort_by(|a, b| a.0.total_cmp(&b.0));
    seen
}

/// The charts of one check of a swept entry, from its comparisons `cs`: the metric against the
/// sweep, each engine's points with the reference as a line (`dense` where it could be computed,
/// else the reference's points), and where the engines meet the reference's sweep values, their
/// differences from it. `None` when there is nothing to draw.
fn sweep_charts(
    e: &Entry,
    check: &Check,
    cs: &[&Comparison],
    dense: Vec<(f64, f64)>,
) -> Option<Vec<Chart>> {
    let reference_label = check.reference.label();
    let mut series = Vec::new();
    let mut labels: Vec<String> = e.engines.iter().map(|x| x.name().to_string()).collect();
    labels.retain(|l| l != &reference_label);
    let reference_points = sweep_points(cs, &reference_label);
    if !dense.is_empty() {
        series.push(
            Series::line(reference_label.clone(), dense).coloured(engine_colour(&reference_label)),
        );
    } else if !reference_points.is_empty() {
        series.push(
            Series::line(reference_label.clone(), reference_points.clone())
                .coloured(engine_colour(&reference_label)),
        );
    }
    let mut differences = Vec::new();
    let mut band = Vec::new();
    for l in &labels {
        let p = sweep_points(cs, l);
        if p.is_empty() {
            continue;
        }
        let d: Vec<(f64, f64)> = p
            .iter()
            .filter_map(|(x, y)| {
                let r = reference_points.iter().find(|(a, _)| a == x)?.1;
                Some((*x, y - r))
            })
            .collect();
        if !d.is_empty() {
            differences.push(Series::points(l.clone(), d).coloured(engine_colour(l)));
        }
        series.push(Series::points(l.clone(), p).coloured(engine_colour(l)));
    }
    for c in cs {
        if let (Some(x), Some(a)) = (c.sweep_value, c.tolerance.allowed) {
            band.push((x, a));
        }
    }
    if series.is_empty() {
        return None;
    }
    band.sort_by(|a, b| a.0.total_cmp(&b.0));
    band.dedup_by(|a, b| a.0 == b.0);
    let stem = format!(
        "plots/{}_{}_vs_{}",
        file_stem(&e.name),
        file_stem(&check.metric),
        file_stem(&reference_label)
    );
    let mut charts = vec![(
        format!("{stem}.png"),
        format!("{}: {} against {reference_label}", e.name, check.metric),
        units::axis(&check.metric),
        series,
    )];
    if !differences.is_empty() {
        charts.push(difference_chart(
            &stem,
            e,
            check,
            &reference_label,
            &band,
            differences,
        ));
    }
    Some(charts)
}

/// The chart of each engine's difference from the reference over the sweep, between the dashed
/// ± tolerance lines of `band` (`STEM_difference.png`).
fn difference_chart(
    stem: &str,
    e: &Entry,
    check: &Check,
    reference_label: &str,
    band: &[(f64, f64)],
    differences: Vec<Series>,
) -> Chart {
    let band_colour = engine_colour("reference");
    let mut d = vec![
        Series::line("+tolerance", band.to_vec())
            .coloured(band_colour)
            .dashed(),
        Series::line("−tolerance", band.iter().map(|(x, a)| (*x, -a)).collect())
            .coloured(band_colour)
            .dashed(),
    ];
    d.extend(differences);
    let unit = match units::of(&check.metric) {
        Some(u) if u != "dimensionless" => format!(", {u}"),
        _ => String::new(),
    };
    (
        format!("{stem}_difference.png"),
        format!("{}: {} − {reference_label}", e.name, check.metric),
        format!("difference from {reference_label}{unit}"),
        d,
    )
}

/// Beverloo's C and k for the reference line of a discharge plot (docs/verification.md §4: C ≈
/// 0.55–0.65, k ≈ 1.5 for spheres).
const BEVERLOO_C: f64 = 0.58;
const BEVERLOO_K: f64 = 1.5;

/// Reads a discharge curve (`time,discharged_mass_kg`) written by a run.
fn read_curve(path: &Path) -> Option<Vec<(f64, f64)>> {
    let text = std::fs::read_to_string(path).ok()?;
    text.lines()
        .skip(1)
        .map(|l| {
            let mut it = l.split(',').map(|x| x.trim().parse::<f64>());
            Some((it.next()?.ok()?, it.next()?.ok()?))
        })
        .collect()
}

/// The plots and picture rows of bulk entries: every engine's discharge curve (each packing)
/// with the Beverloo line for the native bulk density, and for a mill the engines' occupancy maps
/// side by side and their power. Returns the figures, in the order they read under the entry.
pub fn bulk_figures(out: &Path, suite: &Suite, runs: &Runs) -> Result<Vec<Figure>> {
    let mut figures = Vec::new();
    for (k, e) in suite.file.entries.iter().enumerate() {
        let b = bulk_runs(out, runs, k);
        if !b.curves.is_empty() {
            figures.push(discharge_figure(out, &e.name, &b.curves, b.beverloo)?);
        }
        if !b.maps.is_empty() {
            figures.push(Figure {
                entry: e.name.clone(),
                caption: format!("{}: time-averaged solid fraction of each run", e.name),
                panels: b
                    .maps
                    .iter()
                    .map(|(name, rel)| (name.to_string(), rel.display().to_string()))
                    .collect(),
            });
        }
        if !b.powers.is_empty() {
            figures.push(power_figure(out, &e.name, &b.powers)?);
        }
    }
    Ok(figures)
}

/// What the runs of one bulk entry give to plot.
#[derive(Default)]
struct BulkRuns {
    /// Each hopper run's discharge curve (time, s; discharged mass, kg), by engine.
    curves: Vec<(&'static str, Vec<(f64, f64)>)>,
    /// Each mill run's drive power, W, by engine.
    powers: Vec<(&'static str, f64)>,
    /// Each mill run's occupancy map (relative to the output folder), by engine.
    maps: Vec<(&'static str, PathBuf)>,
    /// The Beverloo line of the first native hopper run: its mass rate (kg/s) and the run's
    /// duration (s).
    beverloo: Option<(f64, f64)>,
}

/// The discharge curves, mill powers and occupancy maps of entry `k`'s runs that are done, and
/// the Beverloo line of its first native hopper run.
fn bulk_runs(out: &Path, runs: &Runs, k: usize) -> BulkRuns {
    let mut b = BulkRuns::default();
    for (v, outcomes) in runs.variants.iter().zip(&runs.outcomes) {
        if v.entry != k {
            continue;
        }
        for (engine, o) in outcomes {
            let Outcome::Done { metrics, .. } = o else {
                continue;
            };
            let dir = v.dir.join(engine.name());
            if metrics.get("hopper").is_some() {
                if let Some(c) = read_curve(&dir.join("discharge.csv")) {
                    b.curves.push((engine.name(), c));
                }
                if *engine == Engine::Native && b.beverloo.is_none() {
                    b.beverloo = beverloo_line(v, metrics);
                }
            }
            if let Some(p) = metrics
                .get("mill")
                .and_then(|m| m.get("power_w"))
                .and_then(|p| p.as_f64())
            {
                b.powers.push((engine.name(), p));
                if dir.join("occupancy.png").is_file() {
                    if let Ok(rel) = dir.strip_prefix(out) {
                        b.maps.push((engine.name(), rel.join("occupancy.png")));
                    }
                }
            }
        }
    }
    b
}

/// Beverloo's mass rate (kg/s) for a hopper run's measured bulk density, its bin's orifice and
/// its largest particle, with the run's duration (s); `None` without a bulk density or a bin.
fn beverloo_line(v: &Variant, metrics: &serde_json::Value) -> Option<(f64, f64)> {
    let rho = metrics["hopper"]["bulk_density"].as_f64();
    let orifice = v.case.walls.iter().find_map(|w| match w.shape() {
        Some(crate::geometry::shapes::Shape::Bin(b)) => Some(b.orifice_width),
        _ => None,
    });
    let d = v
        .case
        .spheres
        .iter()
        .map(|s| 2.0 * s.radius)
        .fold(0.0, f64::max);
    let g = v.case.gravity;
    let g = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    let (Some(rho), Some(d0)) = (rho, orifice) else {
        return None;
    };
    let w = BEVERLOO_C * rho * g.sqrt() * (d0 - BEVERLOO_K * d).max(0.0).powf(2.5);
    Some((w, v.case.steps as f64 * v.case.dt))
}

/// The discharged mass against time of every engine and seed, with the Beverloo line
/// (`plots/ENTRY_hopper.discharged_mass.png`).
fn discharge_figure(
    out: &Path,
    entry: &str,
    curves: &[(&'static str, Vec<(f64, f64)>)],
    beverloo: Option<(f64, f64)>,
) -> Result<Figure> {
    let mut series = discharge_series(curves);
    if let Some((w, t)) = beverloo {
        series.push(
            Series::line(
                format!("Beverloo, C = {BEVERLOO_C}, k = {BEVERLOO_K}, measured ρ_b"),
                (0..=10)
                    .map(|i| {
                        let x = t * i as f64 / 10.0;
                        (x, w * x)
                    })
                    .collect(),
            )
            .coloured(engine_colour("reference"))
            .dashed(),
        );
    }
    let rel = format!("plots/{}_hopper.discharged_mass.png", file_stem(entry));
    let title = format!("{entry}: discharged mass");
    draw_line_chart(
        out,
        &rel,
        &title,
        "time since opening, s",
        "discharged mass, kg",
        &series,
    )?;
    Ok(Figure::single(entry, title, rel))
}

/// The mill's drive power of every engine as bars (`plots/ENTRY_mill.power_w.png`).
fn power_figure(out: &Path, entry: &str, powers: &[(&'static str, f64)]) -> Result<Figure> {
    let rel = format!("plots/{}_mill.power_w.png", file_stem(entry));
    let path = out.join(&rel);
    std::fs::create_dir_all(path.parent().unwrap_or(out)).map_err(|err| Error::io(out, err))?;
    let title = format!("{entry}: drive power τω");
    bar_chart(&path, &title, "power, W", "W", powers).map_err(|err| Error::io(&path, err))?;
    Ok(Figure::single(entry, title, rel))
}

/// The discharge curves of every engine and seed: each seed a thin line in its engine's colour,
/// the engine's ensemble mean (over the samples all its seeds have) a bold one.
fn discharge_series(curves: &[(&'static str, Vec<(f64, f64)>)]) -> Vec<Series> {
    let mut series: Vec<Series> = curves
        .iter()
        .map(|(engine, c)| {
            Series::line("", c.clone())
                .coloured(engine_colour(engine))
                .width(1)
        })
        .collect();
    let mut engines: Vec<&str> = Vec::new();
    for (e, _) in curves {
        if !engines.contains(e) {
            engines.push(e);
        }
    }
    for engine in engines {
        let mine: Vec<&Vec<(f64, f64)>> = curves
            .iter()
            .filter(|(e, _)| *e == engine)
            .map(|(_, c)| c)
            .collect();
        let n = mine.iter().map(|c| c.len()).min().unwrap_or(0);
        let mean: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let k = mine.len() as f64;
                (
                    mine.iter().map(|c| c[i].0).sum::<f64>() / k,
                    mine.iter().map(|c| c[i].1).sum::<f64>() / k,
                )
            })
            .collect();
        series.push(
            Series::line(format!("{engine}, mean of {} seeds", mine.len()), mean)
                .coloured(engine_colour(engine))
                .width(3),
        );
    }
    series
}

/// The ensemble checks of an entry as a plot (`plots/ENTRY_equivalence.png`): each test's 90 %
/// interval and mean difference in units of its margin, so that the margin is ±1 for every
/// metric; `None` where the entry has no ensemble test.
fn ensemble_plot(out: &Path, entry: &str, comparisons: &[Comparison]) -> Result<Option<Figure>> {
    let tests: Vec<(&Comparison, &super::stats::Equivalence)> = comparisons
        .iter()
        .filter(|c| c.entry == entry)
        .filter_map(|c| c.equivalence.as_ref().map(|e| (c, e)))
        .collect();
    if tests.is_empty() {
        return Ok(None);
    }
    let mut series = Vec::new();
    for (k, (c, e)) in tests.iter().enumerate() {
        let x = (k + 1) as f64;
        let colour = engine_colour(&c.engine);
        series.push(
            Series::line(
                format!(
                    "{k}: {} {} − {}",
                    c.metric,
                    c.engine,
                    c.reference,
                    k = k + 1
                ),
                vec![(x, e.interval.0 / e.margin), (x, e.interval.1 / e.margin)],
            )
            .coloured(colour)
            .width(4),
        );
        series.push(Series::points("", vec![(x, e.difference / e.margin)]).coloured(colour));
    }
    let span = (0.5, tests.len() as f64 + 0.5);
    for bound in [-1.0, 1.0] {
        series.push(
            Series::line(
                if bound > 0.0 { "margin ±Δ" } else { "" },
                vec![(span.0, bound), (span.1, bound)],
            )
            .coloured(engine_colour("reference"))
            .dashed(),
        );
    }
    let rel = format!("plots/{}_equivalence.png", file_stem(entry));
    let title = format!("{entry}: paired differences, 90 % intervals");
    draw_line_chart(out, &rel, &title, "test", "difference / margin Δ", &series)?;
    Ok(Some(Figure::single(entry, title, rel)))
}

/// The ensemble plot of every entry that has ensemble tests.
pub fn ensemble_figures(
    out: &Path,
    suite: &Suite,
    comparisons: &[Comparison],
) -> Result<Vec<Figure>> {
    let mut figures = Vec::new();
    for e in &suite.file.entries {
        figures.extend(ensemble_plot(out, &e.name, comparisons)?);
    }
    Ok(figures)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bar_chart_writes_a_png() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("power.png");
        bar_chart(
            &path,
            "mill: drive power τω",
            "power, W",
            "W",
            &[("native", 2.0828), ("liggghts", 2.0842), ("yade", 2.0894)],
        )
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"));
    }

    #[test]
    fn file_stems_keep_only_safe_characters() {
        assert_eq!(
            file_stem("analytic:collision_time"),
            "analytic_collision_time"
        );
        assert_eq!(file_stem("<script>/../x"), "_script__.._x");
    }
}

//! The figures that put entries side by side against one published curve: every entry of a
//! suite whose check names the same `reference = { published = NAME }` (one per tangential
//! model and engine of verification/micro_slip.toml) in one plot, `plots/published_NAME.png`,
//! one line per entry and engine and the curve's points the entries were compared at. Each
//! entry's own plots (report_plots.rs) show it alone against the curve, with its tolerance band.

use std::collections::BTreeMap;
use std::path::Path;

use super::compare::Comparison;
use super::report_plots::{draw_line_chart, file_stem, sweep_points, Figure};
use super::suite::{Reference, Suite};
use super::units;
use crate::error::Result;
use crate::plot::{engine_colour, Series};

/// One figure per published curve that two or more entries are compared with, attached to the
/// last of them (so the report shows it after the entries it draws).
pub fn published_figures(
    out: &Path,
    suite: &Suite,
    comparisons: &[Comparison],
) -> Result<Vec<Figure>> {
    let mut figures = Vec::new();
    for (name, group) in groups(suite) {
        if group.len() < 2 {
            continue;
        }
        let label = format!("published:{name}");
        let mut series = Vec::new();
        let mut reference = Vec::new();
        let mut x_label = String::new();
        let mut metric = String::new();
        for &(entry, check) in &group {
            let e = &suite.file.entries[entry];
            let m = &e.checks[check].metric;
            let cs: Vec<&Comparison> = comparisons
                .iter()
                .filter(|c| c.entry == e.name && &c.metric == m && c.reference == label)
                .collect();
            // An entry that runs another engine beside native (under that engine's rules) is
            // drawn as that engine's line: its native twin is compared with it in the entry's
            // own plots, and would only hide it here.
            let alone = e.engines.iter().all(|x| x.name() == "native");
            for engine in e.engines.iter().filter(|x| alone || x.name() != "native") {
                let p = sweep_points(&cs, engine.name());
                if !p.is_empty() {
                    let s = Series::line(format!("{} ({})", e.name, engine.name()), p);
                    // Other engines dashed, so they read apart from native's models.
                    series.push(if alone { s } else { s.dashed() });
                }
            }
            reference.extend(sweep_points(&cs, &label));
            if let Some(sw) = &e.sweep {
                x_label = sw.label.clone().unwrap_or_else(|| sw.key.clone());
            }
            metric.clone_from(m);
        }
        if series.is_empty() {
            continue;
        }
        reference.sort_by(|a, b| a.0.total_cmp(&b.0));
        reference.dedup_by(|a, b| a.0 == b.0);
        series.push(
            Series::points(format!("{name} (published)"), reference)
                .coloured(engine_colour("reference")),
        );
        let rel = format!("plots/published_{}.png", file_stem(&name));
        let title = format!(
            "{name}: {} entries against the published points",
            group.len()
        );
        draw_line_chart(out, &rel, &title, &x_label, &units::axis(&metric), &series)?;
        let last = &suite.file.entries[group[group.len() - 1].0].name;
        figures.push(Figure::single(last, title, rel));
    }
    Ok(figures)
}

/// Published curve name → the (entry, check) pairs that name it, in the suite's order.
fn groups(suite: &Suite) -> BTreeMap<String, Vec<(usize, usize)>> {
    let mut by_curve: BTreeMap<String, Vec<(usize, usize)>> = BTreeMap::new();
    for (k, e) in suite.file.entries.iter().enumerate() {
        if e.sweep.is_none() {
            continue;
        }
        for (n, check) in e.checks.iter().enumerate() {
            if let Reference::Published(name) = &check.reference {
                by_curve.entry(name.clone()).or_default().push((k, n));
            }
        }
    }
    by_curve
}

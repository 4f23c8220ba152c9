//! The reports of a verification: `report.md` (tables, plots linked, the parameter block of
//! every sweep point), `summary.json` (machine-readable, a list `comparisons`) and `junit.xml`
//! (one test case per comparison). `report.html` ([`super::report_html`]) shows the same as one
//! page; the plots are [`super::report_plots`]'. Every file is written to a temporary name and
//! renamed when complete.
//!
//! "Skipped" (an engine the user excluded) and "not comparable" (an engine that cannot express
//! the case, or a run with a measured artefact) are counted apart everywhere. JUnit knows only
//! `<skipped>`, so junit.xml marks both so, telling them apart by the message's first words
//! (`skipped: …`, `not comparable: …`) and a `demx.status` property; [`totals_line`] says the
//! same in report.md, report.html and on the terminal.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde_json::json;

use super::compare::{Comparison, Status};
use super::engines::Engine;
use super::execute::{seed_label, Outcome, Runs, Variant};
use super::report_plots::Figure;
use super::suite::Suite;
use super::told::{self, cell};
use super::units;
use crate::error::{Error, Result};
use crate::io::atomic::write_atomic;

/// Counts by status.
pub fn totals(comparisons: &[Comparison]) -> BTreeMap<&'static str, usize> {
    let mut t = BTreeMap::new();
    for s in [
        Status::Pass,
        Status::Fail,
        Status::Inconclusive,
        Status::Skipped,
        Status::NotComparable,
    ] {
        t.insert(
            s.key(),
            comparisons.iter().filter(|c| c.status == s).count(),
        );
    }
    t
}

/// The counts in words, the same in every report: what passed, failed, stayed inconclusive, and
/// what was not scored — skipped and not comparable apart, and how junit.xml counts them.
pub fn totals_line(comparisons: &[Comparison]) -> String {
    let t = totals(comparisons);
    format!(
        "{} pass, {} fail, {} inconclusive, {} skipped, {} not comparable ({} comparisons; junit.xml marks the {} skipped and the {} not comparable all as skipped, each message starting with its own word)",
        t["pass"],
        t["fail"],
        t["inconclusive"],
        t["skipped"],
        t["not_comparable"],
        comparisons.len(),
        t["skipped"],
        t["not_comparable"],
    )
}

/// The order rows read in where they are sorted for attention: failed, inconclusive, not
/// comparable, skipped, passed.
pub fn attention(status: Status) -> u8 {
    match status {
        Status::Fail => 0,
        Status::Inconclusive => 1,
        Status::NotComparable => 2,
        Status::Skipped => 3,
        Status::Pass => 4,
    }
}

/// A variant's name in reports: the sweep label and the seed, empty for the one run of an
/// entry without either.
pub fn variant_label(suite: &Suite, v: &Variant) -> String {
    let mut parts = Vec::new();
    if !v.label.is_empty() {
        parts.push(v.label.clone());
    }
    if suite.file.entries[v.entry].seeds.is_some() {
        parts.push(format!("seed {}", seed_label(suite, v)));
    }
    parts.join(", ")
}

/// Each run of entry `k` that finished: (variant label, [(engine, wall time, s)]), in run order.
pub fn run_times(suite: &Suite, runs: &Runs, k: usize) -> Vec<(String, Vec<(&'static str, f64)>)> {
    runs.variants
        .iter()
        .zip(&runs.outcomes)
        .filter(|(v, _)| v.entry == k)
        .map(|(v, o)| {
            let times = o
                .iter()
                .filter_map(|(eng, o)| match o {
                    Outcome::Done { wall_time_s, .. } => Some((eng.name(), *wall_time_s)),
                    _ => None,
                })
                .collect();
            (variant_label(suite, v), times)
        })
        .filter(|(_, t): &(String, Vec<_>)| !t.is_empty())
        .collect()
}

/// One variant per sweep point of entry `k` (its first seed): whose parameters the reports show.
/// Seeds change the packing, not what an engine is told.
pub fn sweep_points(runs: &Runs, k: usize) -> Vec<&Variant> {
    let mut points: Vec<&Variant> = Vec::new();
    for v in runs.variants.iter().filter(|v| v.entry == k) {
        match points.iter_mut().find(|p| p.point == v.point) {
            Some(p) if v.seed < p.seed => *p = v,
            Some(_) => {}
            None => points.push(v),
        }
    }
    points.sort_by_key(|v| v.point);
    points
}

/// The title of a parameter block: the sweep point's label where the entry sweeps.
pub fn parameters_title(v: &Variant) -> String {
    if v.label.is_empty() {
        "Parameters each engine was told".to_string()
    } else {
        format!("Parameters each engine was told ({})", v.label)
    }
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, |f| std::io::Write::write_all(f, text.as_bytes()))
        .map_err(|e| Error::io(path, e))
}

/// `summary.json`.
pub fn write_summary(
    path: &Path,
    suite: &Suite,
    engines: &[(Engine, std::result::Result<(), String>)],
    comparisons: &[Comparison],
    wall_time_s: f64,
) -> Result<()> {
    let engines: serde_json::Map<String, serde_json::Value> = engines
        .iter()
        .map(|(e, a)| {
            (
                e.name().to_string(),
                match a {
                    Ok(()) => json!({"available": true}),
                    Err(r) => json!({"available": false, "reason": r}),
                },
            )
        })
        .collect();
    let doc = json!({
        "suite": suite.file.name,
        "suite_file": suite.path,
        "engines": engines,
        "totals": totals(comparisons),
        "wall_time_s": wall_time_s,
        "comparisons": comparisons,
    });
    let text = serde_json::to_string_pretty(&doc).map_err(|e| Error::Run(e.to_string()))?;
    write_text(path, &(text + "\n"))
}

/// Escapes text for an XML attribute or element.
pub fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // XML 1.0 cannot carry most control characters at all.
            c if (c as u32) < 0x20 && !matches!(c, '\n' | '\t' | '\r') => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// `junit.xml`: one `testsuite` per entry, one `testcase` per comparison; a skipped or not
/// comparable one carries `<skipped message="skipped: …">` or `<skipped message="not comparable:
/// …">` and the property `demx.status` (`skipped`, `not_comparable`).
pub fn write_junit(path: &Path, suite: &Suite, comparisons: &[Comparison]) -> Result<()> {
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let t = totals(comparisons);
    let _ = writeln!(
        x,
        "<testsuites name=\"{}\" tests=\"{}\" failures=\"{}\" skipped=\"{}\">",
        xml_escape(&suite.file.name),
        comparisons.len(),
        t["fail"] + t["inconclusive"],
        t["skipped"] + t["not_comparable"]
    );
    for e in &suite.file.entries {
        let cs: Vec<&Comparison> = comparisons.iter().filter(|c| c.entry == e.name).collect();
        let fails = cs.iter().filter(|c| c.status.fails_the_run()).count();
        let skips = cs
            .iter()
            .filter(|c| matches!(c.status, Status::Skipped | Status::NotComparable))
            .count();
        let _ = writeln!(
            x,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{fails}\" skipped=\"{skips}\">",
            xml_escape(&e.name),
            cs.len()
        );
        for c in cs {
            let _ = write!(
                x,
                "    <testcase classname=\"{}.{}\" name=\"{}\"",
                xml_escape(&suite.file.name),
                xml_escape(&e.name),
                xml_escape(&c.name)
            );
            match c.status {
                Status::Pass => x.push_str("/>\n"),
                Status::Fail | Status::Inconclusive => {
                    let _ = writeln!(
                        x,
                        ">\n      <failure message=\"{}: {}\"/>\n    </testcase>",
                        c.status.word(),
                        xml_escape(&c.reason)
                    );
                }
                Status::Skipped | Status::NotComparable => {
                    let _ = writeln!(
                        x,
                        ">\n      <properties><property name=\"demx.status\" value=\"{}\"/></properties>\n      <skipped message=\"{}: {}\"/>\n    </testcase>",
                        c.status.key(),
                        c.status.word(),
                        xml_escape(&c.reason)
                    );
                }
            }
        }
        x.push_str("  </testsuite>\n");
    }
    x.push_str("</testsuites>\n");
    write_text(path, &x)
}

fn fmt(v: Option<f64>) -> String {
    v.map_or("—".into(), super::compare::number)
}

/// `report.md`.
pub fn write_markdown(
    path: &Path,
    suite: &Suite,
    engines: &[(Engine, std::result::Result<(), String>)],
    runs: &Runs,
    comparisons: &[Comparison],
    figures: &[Figure],
    wall_time_s: f64,
) -> Result<()> {
    let mut s = String::new();
    let _ = writeln!(s, "# demx verify: {}\n", suite.file.name);
    if !suite.file.description.is_empty() {
        let _ = writeln!(s, "{}\n", suite.file.description);
    }
    let _ = writeln!(
        s,
        "**{}**; {wall_time_s:.0} s in all.\n",
        totals_line(comparisons)
    );
    s.push_str("| engine | status |\n|---|---|\n");
    for (e, a) in engines {
        let _ = writeln!(
            s,
            "| {} | {} |",
            e.name(),
            match a {
                Ok(()) => "installed".to_string(),
                Err(r) => cell(r),
            }
        );
    }
    for (k, e) in suite.file.entries.iter().enumerate() {
        markdown_entry(&mut s, suite, runs, comparisons, k);
        markdown_figures(&mut s, figures.iter().filter(|f| f.entry == e.name));
        markdown_run_times(&mut s, suite, runs, k);
        for v in sweep_points(runs, k) {
            let _ = writeln!(
                s,
                "\n<details><summary>{}</summary>\n\n{}\n</details>",
                parameters_title(v),
                told::markdown(&told::told(&v.case))
            );
        }
    }
    write_text(path, &s)
}

/// Entry `k`'s section of `report.md` up to its figures: the heading, what the entry runs, its
/// comparison and ensemble tables, and where its tolerances come from.
fn markdown_entry(
    s: &mut String,
    suite: &Suite,
    runs: &Runs,
    comparisons: &[Comparison],
    k: usize,
) {
    let e = &suite.file.entries[k];
    let _ = write!(s, "\n## {}\n\nCase `{}`", e.name, e.case);
    if let Some(sw) = &e.sweep {
        let _ = write!(s, ", swept over `{}`", sw.key);
    }
    if let Some(sd) = &e.seeds {
        let _ = write!(
            s,
            ", repeated over packings (`{}`, {} run of at most {}); values are means over them",
            sd.key,
            runs.seeds_of(k).len(),
            sd.values.len()
        );
    }
    s.push_str(".\n");
    let rows: Vec<Vec<String>> = comparisons
        .iter()
        .filter(|c| c.entry == e.name)
        .map(comparison_row)
        .collect();
    let _ = write!(s, "\n{}", markdown_table(&COMPARISON_COLUMNS, &rows));
    let ensembles = ensemble_rows(comparisons.iter().filter(|c| c.entry == e.name));
    if !ensembles.is_empty() {
        let _ = write!(
            s,
            "\n{ENSEMBLE_INTRO}:\n\n{}",
            markdown_table(&ENSEMBLE_COLUMNS, &ensembles)
        );
    }
    let sources: Vec<&str> = e.checks.iter().map(|c| c.source.as_str()).collect();
    let _ = writeln!(s, "\nTolerances: {}.", cell(&sources.join("; ")));
}

/// An entry's figures in `report.md`: a single picture as an image, several side by side as a
/// table of pictures under their labels.
fn markdown_figures<'a>(s: &mut String, figures: impl Iterator<Item = &'a Figure>) {
    for f in figures {
        if let [(_, rel)] = &f.panels[..] {
            let _ = writeln!(s, "\n![{}]({rel})", cell(&f.caption));
            continue;
        }
        let _ = writeln!(s, "\n{}:\n", cell(&f.caption));
        let labels: Vec<String> = f.panels.iter().map(|(l, _)| cell(l)).collect();
        let pictures: Vec<String> = f
            .panels
            .iter()
            .map(|(l, rel)| format!("![{}]({rel})", cell(l)))
            .collect();
        let _ = writeln!(
            s,
            "| {} |\n|{}\n| {} |",
            labels.join(" | "),
            "---|".repeat(labels.len()),
            pictures.join(" | ")
        );
    }
}

/// Entry `k`'s run times in `report.md`: each engine's wall clock, per sweep point and seed.
fn markdown_run_times(s: &mut String, suite: &Suite, runs: &Runs, k: usize) {
    let times: Vec<String> = run_times(suite, runs, k)
        .into_iter()
        .map(|(label, t)| {
            let t: Vec<String> = t
                .iter()
                .map(|(eng, secs)| format!("{eng} {secs:.1} s"))
                .collect();
            if label.is_empty() {
                t.join(", ")
            } else {
                format!("{label}: {}", t.join(", "))
            }
        })
        .collect();
    if !times.is_empty() {
        let _ = writeln!(s, "\nRun times (wall clock): {}.", times.join("; "));
    }
}

/// The columns of an entry's comparison table.
pub const COMPARISON_COLUMNS: [&str; 8] = [
    "comparison",
    "unit",
    "value",
    "reference",
    "difference",
    "allowed",
    "status",
    "reason",
];

/// One comparison as a table row, [`COMPARISON_COLUMNS`] wide (plain text, not yet escaped).
pub fn comparison_row(c: &Comparison) -> Vec<String> {
    vec![
        c.name.clone(),
        units::cell(&c.metric).to_string(),
        fmt(c.values.get(&c.engine).copied().flatten()),
        fmt(c.values.get(&c.reference).copied().flatten()),
        fmt(c.difference),
        fmt(c.tolerance.allowed),
        c.status.word().to_string(),
        c.reason.clone(),
    ]
}

/// What an entry's ensemble table holds (shown above it).
pub const ENSEMBLE_INTRO: &str = "Ensembles (paired over the seeds both engines ran; equivalence by two one-sided tests at 90 %)";

/// The columns of an entry's ensemble table.
pub const ENSEMBLE_COLUMNS: [&str; 9] = [
    "metric",
    "unit",
    "engine (mean ± SE)",
    "reference (mean ± SE)",
    "difference ± SE",
    "90 % interval",
    "margin",
    "seeds",
    "outcome",
];

/// The ensemble checks of an entry as rows, [`ENSEMBLE_COLUMNS`] wide: each engine's mean ±
/// standard error, the paired difference with its 90 % interval, the margin and the outcome
/// (no rows without any).
pub fn ensemble_rows<'a>(comparisons: impl Iterator<Item = &'a Comparison>) -> Vec<Vec<String>> {
    let number = super::compare::number;
    comparisons
        .filter_map(|c| {
            let eq = c.equivalence.as_ref()?;
            let side = |label: &str| {
                c.ensembles.get(label).map_or("—".to_string(), |m| {
                    format!("{label} {} ± {}", number(m.mean), fmt(m.se))
                })
            };
            Some(vec![
                c.metric.clone(),
                units::cell(&c.metric).to_string(),
                side(&c.engine),
                side(&c.reference),
                format!("{} ± {}", number(eq.difference), number(eq.se)),
                format!("[{}, {}]", number(eq.interval.0), number(eq.interval.1)),
                format!("±{}", number(eq.margin)),
                eq.n.to_string(),
                match eq.outcome {
                    super::stats::Outcome::Equivalent => "equivalent",
                    super::stats::Outcome::Different => "different",
                    super::stats::Outcome::Inconclusive => "inconclusive",
                }
                .to_string(),
            ])
        })
        .collect()
}

/// A Markdown table.
pub fn markdown_table(columns: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = format!(
        "| {} |\n|{}\n",
        columns.join(" | "),
        "---|".repeat(columns.len())
    );
    for r in rows {
        let cells: Vec<String> = r.iter().map(|c| cell(c)).collect();
        let _ = writeln!(s, "| {} |", cells.join(" | "));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xml_is_escaped() {
        assert_eq!(
            xml_escape("a<b & \"c\"\u{1}"),
            "a&lt;b &amp; &quot;c&quot; "
        );
    }
}

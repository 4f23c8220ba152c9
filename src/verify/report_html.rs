//! `report.html`: the verification as one self-contained page for a reader without a Markdown
//! viewer — the counts and what needs attention at the top, then one section per entry
//! (anchored `#entry-NAME`), its failing, inconclusive and not-comparable rows first, its plots
//! embedded as base64 PNG data URIs (the page can be mailed or attached to a CI run alone), and
//! the parameter block of every sweep point.
//!
//! Every string that comes from a suite, a case or a run (names, reasons, sources, parameters)
//! goes through [`escape`]: a suite cannot inject markup into the page.

use std::fmt::Write as _;
use std::path::Path;

use super::compare::{Comparison, Status};
use super::engines::Engine;
use super::execute::Runs;
use super::report::{
    attention, comparison_row, ensemble_rows, parameters_title, run_times, sweep_points,
    totals_line, COMPARISON_COLUMNS, ENSEMBLE_COLUMNS, ENSEMBLE_INTRO,
};
use super::report_plots::{file_stem, Figure};
use super::suite::Suite;
use super::told::{self, Told};
use crate::error::{Error, Result};
use crate::io::atomic::write_atomic;

/// Escapes text for HTML element content and quoted attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The anchor of an entry's section (`entry-NAME`, NAME reduced to characters safe in an id).
pub fn anchor(entry: &str) -> String {
    format!("entry-{}", file_stem(entry))
}

/// Standard base64 (RFC 4648, padded), for the data URIs.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The page's style: readable tables, a colour per verdict.
const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:1.5em auto;max-width:1400px;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:0.6em 0;font-size:0.9em}\
th,td{border:1px solid #ccc;padding:0.25em 0.5em;text-align:left;vertical-align:top}\
th{background:#f2f2f2}\
tr.fail td,tr.inconclusive td{background:#fde2e2}\
tr.not_comparable td{background:#fff4d6}\
tr.skipped td{background:#eeeeee}\
.status-fail,.status-inconclusive{color:#b00020;font-weight:bold}\
.status-not_comparable{color:#8a6100;font-weight:bold}\
figure{display:inline-block;margin:0.5em}\
figure img{max-width:100%;height:auto;border:1px solid #ddd}\
pre{background:#f6f6f6;padding:0.5em;overflow-x:auto}\
.totals{font-size:1.1em;font-weight:bold}";

fn table(columns: &[&str], rows: &[(Option<&str>, Vec<String>)]) -> String {
    let mut s = String::from("<table>\n<thead><tr>");
    for c in columns {
        let _ = write!(s, "<th>{}</th>", escape(c));
    }
    s.push_str("</tr></thead>\n<tbody>\n");
    for (class, cells) in rows {
        match class {
            Some(c) => {
                let _ = write!(s, "<tr class=\"{c}\">");
            }
            None => s.push_str("<tr>"),
        }
        for c in cells {
            let _ = write!(s, "<td>{}</td>", escape(c));
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</tbody>\n</table>\n");
    s
}

/// The comparisons sorted for attention (failed first), each row classed by its status.
fn comparison_table(cs: &[&Comparison]) -> String {
    let mut sorted = cs.to_vec();
    sorted.sort_by_key(|c| attention(c.status));
    let rows: Vec<(Option<&str>, Vec<String>)> = sorted
        .iter()
        .map(|c| (Some(c.status.key()), comparison_row(c)))
        .collect();
    table(&COMPARISON_COLUMNS, &rows)
}

/// An `<img>` of a PNG under `out`, as a data URI; a note where the file cannot be read.
fn image(out: &Path, label: &str, rel: &str) -> String {
    match std::fs::read(out.join(rel)) {
        Ok(bytes) => format!(
            "<img alt=\"{}\" src=\"data:image/png;base64,{}\">",
            escape(label),
            base64(&bytes)
        ),
        Err(e) => format!(
            "<p>(picture {} cannot be read: {})</p>",
            escape(rel),
            escape(&e.to_string())
        ),
    }
}

fn figure(out: &Path, f: &Figure) -> String {
    let mut s = String::from("<figure>\n");
    for (label, rel) in &f.panels {
        s.push_str(&image(out, label, rel));
        s.push('\n');
    }
    let _ = write!(s, "<figcaption>{}", escape(&f.caption));
    if f.panels.len() > 1 {
        let labels: Vec<&str> = f.panels.iter().map(|(l, _)| l.as_str()).collect();
        let _ = write!(s, " (left to right: {})", escape(&labels.join(", ")));
    }
    s.push_str("</figcaption>\n</figure>\n");
    s
}

fn parameters(title: &str, t: &Told) -> String {
    let mut s = format!("<details>\n<summary>{}</summary>\n", escape(title));
    let _ = write!(
        s,
        "<p>{}. The case's contact options:</p>\n<pre>{}</pre>\n",
        escape(&t.step),
        escape(&t.contact)
    );
    let rows: Vec<(Option<&str>, Vec<String>)> =
        t.pairs.iter().map(|r| (None, r.clone())).collect();
    s.push_str(&table(&told::PAIR_COLUMNS, &rows));
    match &t.liggghts {
        Ok(lines) => {
            let _ = write!(
                s,
                "<p>LIGGGHTS was told:</p>\n<pre>{}</pre>\n",
                escape(lines)
            );
        }
        Err(e) => {
            let _ = writeln!(s, "<p>LIGGGHTS: not comparable — {}</p>", escape(e));
        }
    }
    match &t.yade {
        Ok(m) => {
            let _ = write!(
                s,
                "<p>YADE was told ({}):</p>\n<pre>{}</pre>\n",
                escape(told::YADE_NOTE),
                escape(m)
            );
        }
        Err(e) => {
            let _ = writeln!(s, "<p>YADE: not comparable — {}</p>", escape(e));
        }
    }
    if !t.yade_notes.is_empty() {
        s.push_str("<ul>\n");
        for n in &t.yade_notes {
            let _ = writeln!(s, "<li>YADE: {}</li>", escape(n));
        }
        s.push_str("</ul>\n");
    }
    match &t.lammps {
        Ok(lines) => {
            let _ = write!(s, "<p>LAMMPS was told:</p>\n<pre>{}</pre>\n", escape(lines));
        }
        Err(e) => {
            let _ = writeln!(s, "<p>LAMMPS: not comparable — {}</p>", escape(e));
        }
    }
    s.push_str("</details>\n");
    s
}

/// The top of the page: the counts, the engines, each entry's counts (entries with something
/// to look at first) and every comparison that did not pass, each linked to its entry.
fn summary(
    suite: &Suite,
    engines: &[(Engine, std::result::Result<(), String>)],
    comparisons: &[Comparison],
    wall_time_s: f64,
) -> String {
    let mut s = format!(
        "<section id=\"summary\">\n<h2>Summary</h2>\n<p class=\"totals\">{}; {wall_time_s:.0} s in all.</p>\n",
        escape(&totals_line(comparisons))
    );
    let rows: Vec<(Option<&str>, Vec<String>)> = engines
        .iter()
        .map(|(e, a)| {
            let status = match a {
                Ok(()) => "installed".to_string(),
                Err(r) => r.clone(),
            };
            (None, vec![e.name().to_string(), status])
        })
        .collect();
    s.push_str(&table(&["engine", "status"], &rows));
    entry_counts(&mut s, suite, comparisons);
    not_passed(&mut s, comparisons);
    s.push_str("</section>\n");
    s
}

/// The summary's table of each entry's comparisons by status, the entries with the worst
/// status first, each linked to its section.
fn entry_counts(s: &mut String, suite: &Suite, comparisons: &[Comparison]) {
    let statuses = [
        Status::Fail,
        Status::Inconclusive,
        Status::NotComparable,
        Status::Skipped,
        Status::Pass,
    ];
    let mut entries: Vec<(u8, &str, Vec<usize>)> = suite
        .file
        .entries
        .iter()
        .map(|e| {
            let counts: Vec<usize> = statuses
                .iter()
                .map(|st| {
                    comparisons
                        .iter()
                        .filter(|c| c.entry == e.name && c.status == *st)
                        .count()
                })
                .collect();
            let worst = statuses
                .iter()
                .zip(&counts)
                .find(|(_, n)| **n > 0)
                .map_or(u8::MAX, |(st, _)| attention(*st));
            (worst, e.name.as_str(), counts)
        })
        .collect();
    entries.sort_by_key(|(worst, _, _)| *worst);
    s.push_str("<table>\n<thead><tr><th>entry</th>");
    for st in statuses {
        let _ = write!(s, "<th>{}</th>", st.word());
    }
    s.push_str("</tr></thead>\n<tbody>\n");
    for (_, name, counts) in &entries {
        let _ = write!(
            s,
            "<tr><td><a href=\"#{}\">{}</a></td>",
            escape(&anchor(name)),
            escape(name)
        );
        for n in counts {
            let _ = write!(s, "<td>{n}</td>");
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</tbody>\n</table>\n");
}

/// The summary's table of every comparison that did not pass, the most urgent first, each
/// linked to its entry; nothing when all passed.
fn not_passed(s: &mut String, comparisons: &[Comparison]) {
    let mut open: Vec<&Comparison> = comparisons
        .iter()
        .filter(|c| c.status != Status::Pass)
        .collect();
    if !open.is_empty() {
        open.sort_by_key(|c| attention(c.status));
        s.push_str("<h3>Not passed</h3>\n<table>\n<thead><tr><th>entry</th><th>comparison</th><th>status</th><th>reason</th></tr></thead>\n<tbody>\n");
        for c in open {
            let _ = writeln!(
                s,
                "<tr class=\"{}\"><td><a href=\"#{}\">{}</a></td><td>{}</td><td class=\"status-{}\">{}</td><td>{}</td></tr>",
                c.status.key(),
                escape(&anchor(&c.entry)),
                escape(&c.entry),
                escape(&c.name),
                c.status.key(),
                c.status.word(),
                escape(&c.reason)
            );
        }
        s.push_str("</tbody>\n</table>\n");
    }
}

/// `report.html`: `figures` are read from under the folder `path` is in and embedded.
pub fn write_html(
    path: &Path,
    suite: &Suite,
    engines: &[(Engine, std::result::Result<(), String>)],
    runs: &Runs,
    comparisons: &[Comparison],
    figures: &[Figure],
    wall_time_s: f64,
) -> Result<()> {
    let out = path.parent().unwrap_or(Path::new("."));
    let title = format!("demx verify: {}", suite.file.name);
    let mut s = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<header>\n<h1>{}</h1>\n",
        escape(&title),
        escape(&title)
    );
    if !suite.file.description.is_empty() {
        let _ = writeln!(s, "<p>{}</p>", escape(&suite.file.description));
    }
    s.push_str("</header>\n<main>\n");
    s.push_str(&summary(suite, engines, comparisons, wall_time_s));
    for k in 0..suite.file.entries.len() {
        entry_section(&mut s, out, suite, runs, comparisons, figures, k);
    }
    s.push_str("</main>\n</body>\n</html>\n");
    write_atomic(path, |f| std::io::Write::write_all(f, s.as_bytes()))
        .map_err(|e| Error::io(path, e))
}

/// Entry `k`'s section of the page: what it runs, its comparison and ensemble tables, where its
/// tolerances come from, its figures (embedded from under `out`), its run times and the
/// parameters of each sweep point.
fn entry_section(
    s: &mut String,
    out: &Path,
    suite: &Suite,
    runs: &Runs,
    comparisons: &[Comparison],
    figures: &[Figure],
    k: usize,
) {
    let e = &suite.file.entries[k];
    let _ = write!(
        s,
        "<section id=\"{}\">\n<h2>{}</h2>\n<p>Case <code>{}</code>",
        escape(&anchor(&e.name)),
        escape(&e.name),
        escape(&e.case)
    );
    if let Some(sw) = &e.sweep {
        let _ = write!(s, ", swept over <code>{}</code>", escape(&sw.key));
    }
    if let Some(sd) = &e.seeds {
        let _ = write!(
            s,
            ", repeated over packings (<code>{}</code>, {} run of at most {}); values are means over them",
            escape(&sd.key),
            runs.seeds_of(k).len(),
            sd.values.len()
        );
    }
    s.push_str(".</p>\n");
    let mine: Vec<&Comparison> = comparisons.iter().filter(|c| c.entry == e.name).collect();
    s.push_str(&comparison_table(&mine));
    let ensembles = ensemble_rows(mine.iter().copied());
    if !ensembles.is_empty() {
        let rows: Vec<(Option<&str>, Vec<String>)> =
            ensembles.into_iter().map(|r| (None, r)).collect();
        let _ = writeln!(s, "<p>{}:</p>", escape(ENSEMBLE_INTRO));
        s.push_str(&table(&ENSEMBLE_COLUMNS, &rows));
    }
    let sources: Vec<&str> = e.checks.iter().map(|c| c.source.as_str()).collect();
    let _ = writeln!(s, "<p>Tolerances: {}.</p>", escape(&sources.join("; ")));
    for f in figures.iter().filter(|f| f.entry == e.name) {
        s.push_str(&figure(out, f));
    }
    run_times_table(s, suite, runs, k);
    for v in sweep_points(runs, k) {
        s.push_str(&parameters(&parameters_title(v), &told::told(&v.case)));
    }
    s.push_str("</section>\n");
}

/// Entry `k`'s run times: each engine's wall clock, per sweep point and seed; nothing when no
/// run finished.
fn run_times_table(s: &mut String, suite: &Suite, runs: &Runs, k: usize) {
    let times = run_times(suite, runs, k);
    if !times.is_empty() {
        let rows: Vec<(Option<&str>, Vec<String>)> = times
            .into_iter()
            .map(|(label, t)| {
                let t: Vec<String> = t
                    .iter()
                    .map(|(eng, secs)| format!("{eng} {secs:.1} s"))
                    .collect();
                // Classed so that a comparison of two reports can leave wall-clock
                // times out.
                (Some("wall-clock"), vec![label, t.join(", ")])
            })
            .collect();
        s.push_str("<p>Run times (wall clock):</p>\n");
        s.push_str(&table(&["run", "engines"], &rows));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648() {
        // RFC 4648 §10's test vectors.
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), coded);
        }
    }

    #[test]
    fn markup_is_escaped() {
        assert_eq!(
            escape("<script>alert('x') & \"y\"</script>"),
            "&lt;script&gt;alert(&#39;x&#39;) &amp; &quot;y&quot;&lt;/script&gt;"
        );
        assert_eq!(anchor("<b>"), "entry-_b_");
    }
}

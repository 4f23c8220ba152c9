//! The reports of a verification: `report.md` (tables, plots inline, the parameter table of every
//! case), `summary.json` (machine-readable, a list `comparisons`), `junit.xml` (one test case per
//! comparison; skipped and not-comparable ones marked as skipped with the reason) and the PNG
//! plots under `plots/`. Every file is written to a temporary name and renamed when complete.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde_json::json;

use super::compare::{Comparison, Status};
use super::engines::Engine;
use super::execute::{Outcome, Runs};
use super::suite::Suite;
use crate::case::Case;
use crate::error::{Error, Result};
use crate::io::atomic::write_atomic;
use crate::plot::{bar_chart, line_chart, Series};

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

/// `junit.xml`: one `testsuite` per entry, one `testcase` per comparison.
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
                        ">\n      <skipped message=\"{}: {}\"/>\n    </testcase>",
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

/// Markdown table cell: no pipes or line breaks from messages.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// Plots of swept entries: each check's metric against the sweep value, one series per engine
/// and the reference as a line. Returns (entry, relative path) of each plot written.
///
/// `curve(entry, check)` gives a reference as a dense curve where one can be computed (an
/// analytic reference between the sweep's points); a second plot per check shows each engine's
/// difference from the reference with the tolerance band, where the first cannot show it.
pub fn write_plots(
    out: &Path,
    suite: &Suite,
    comparisons: &[Comparison],
    curve: &dyn Fn(usize, usize) -> Vec<(f64, f64)>,
) -> Result<Vec<(String, String)>> {
    let mut written = Vec::new();
    for (k, e) in suite.file.entries.iter().enumerate() {
        let Some(sweep) = &e.sweep else { continue };
        for (n, check) in e.checks.iter().enumerate() {
            let cs: Vec<&Comparison> = comparisons
                .iter()
                .filter(|c| c.entry == e.name && c.metric == check.metric)
                .collect();
            let reference_label = check.reference.label();
            let mut series = Vec::new();
            let mut labels: Vec<String> = e.engines.iter().map(|x| x.name().to_string()).collect();
            labels.retain(|l| l != &reference_label);
            let points_of = |label: &str| -> Vec<(f64, f64)> {
                let mut seen = Vec::new();
                for c in &cs {
                    if let (Some(x), Some(Some(y))) = (c.sweep_value, c.values.get(label)) {
                        if !seen.iter().any(|(a, _): &(f64, f64)| *a == x) {
                            seen.push((x, *y));
                        }
                    }
                }
                seen.sort_by(|a, b| a.0.total_cmp(&b.0));
                seen
            };
            let reference_points = points_of(&reference_label);
            let dense = curve(k, n);
            if !dense.is_empty() {
                series.push(Series::line(reference_label.clone(), dense));
            } else if !reference_points.is_empty() {
                series.push(Series::line(
                    reference_label.clone(),
                    reference_points.clone(),
                ));
            }
            let mut differences = Vec::new();
            let mut band = Vec::new();
            for l in &labels {
                let p = points_of(l);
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
                    differences.push(Series::points(l.clone(), d));
                }
                series.push(Series::points(l.clone(), p));
            }
            for c in &cs {
                if let (Some(x), Some(a)) = (c.sweep_value, c.tolerance.allowed) {
                    band.push((x, a));
                }
            }
            if series.is_empty() {
                continue;
            }
            band.sort_by(|a, b| a.0.total_cmp(&b.0));
            band.dedup_by(|a, b| a.0 == b.0);
            let x_label = sweep.label.clone().unwrap_or_else(|| sweep.key.clone());
            let mut charts = vec![(
                format!("plots/{}_{n}.png", e.name),
                format!("{}: {}", e.name, check.metric),
                check.metric.clone(),
                series,
            )];
            if !differences.is_empty() {
                let mut d = vec![
                    Series::line("+tolerance", band.clone()),
                    Series::line("−tolerance", band.iter().map(|(x, a)| (*x, -a)).collect()),
                ];
                d.extend(differences);
                charts.push((
                    format!("plots/{}_{n}_difference.png", e.name),
                    format!("{}: {} − {reference_label}", e.name, check.metric),
                    format!("difference from {reference_label}"),
                    d,
                ));
            }
            for (rel, title, y_label, series) in charts {
                let path = out.join(&rel);
                std::fs::create_dir_all(path.parent().unwrap_or(out))
                    .map_err(|err| Error::io(out, err))?;
                line_chart(&path, &title, &x_label, &y_label, &series)
                    .map_err(|err| Error::io(&path, err))?;
                written.push((e.name.clone(), rel));
            }
        }
    }
    Ok(written)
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
/// side by side and their power. Returns (entry, Markdown) to place under each entry.
pub fn bulk_sections(out: &Path, suite: &Suite, runs: &Runs) -> Result<Vec<(String, String)>> {
    let mut sections = Vec::new();
    for (k, e) in suite.file.entries.iter().enumerate() {
        let mut md = String::new();
        let mut curves = Vec::new();
        let mut powers = Vec::new();
        let mut maps = Vec::new();
        let mut beverloo: Option<(f64, f64)> = None;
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
                        curves.push((engine.name(), c));
                    }
                    if *engine == Engine::Native && beverloo.is_none() {
                        let rho = metrics["hopper"]["bulk_density"].as_f64();
                        let orifice = v.case.walls.iter().find_map(|w| match &w.geometry {
                            crate::geometry::walls::WallGeometry::Mesh {
                                source:
                                    crate::geometry::walls::MeshSource::Generated {
                                        shape: crate::geometry::shapes::Shape::Bin(b),
                                        ..
                                    },
                                ..
                            } => Some(b.orifice_width),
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
                        if let (Some(rho), Some(d0)) = (rho, orifice) {
                            let w = BEVERLOO_C
                                * rho
                                * g.sqrt()
                                * (d0 - BEVERLOO_K * d).max(0.0).powf(2.5);
                            beverloo = Some((w, v.case.steps as f64 * v.case.dt));
                        }
                    }
                }
                if let Some(p) = metrics
                    .get("mill")
                    .and_then(|m| m.get("power_w"))
                    .and_then(|p| p.as_f64())
                {
                    powers.push((engine.name(), p));
                    if dir.join("occupancy.png").is_file() {
                        if let Ok(rel) = dir.strip_prefix(out) {
                            maps.push((engine.name(), rel.join("occupancy.png")));
                        }
                    }
                }
            }
        }
        if !curves.is_empty() {
            let mut series = discharge_series(&curves);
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
                    .coloured(crate::plot::engine_colour("reference"))
                    .dashed(),
                );
            }
            let rel = format!("plots/{}_discharge.png", e.name);
            let path = out.join(&rel);
            std::fs::create_dir_all(path.parent().unwrap_or(out))
                .map_err(|err| Error::io(out, err))?;
            line_chart(
                &path,
                &format!("{}: discharged mass", e.name),
                "time since opening, s",
                "discharged mass, kg",
                &series,
            )
            .map_err(|err| Error::io(&path, err))?;
            let _ = writeln!(md, "\n![{} discharge]({rel})", e.name);
        }
        if !maps.is_empty() {
            md.push_str("\n| ");
            for (name, _) in &maps {
                let _ = write!(md, "{name} | ");
            }
            md.push_str("\n|");
            md.push_str(&"---|".repeat(maps.len()));
            md.push_str("\n| ");
            for (name, rel) in &maps {
                let _ = write!(md, "![{name}]({}) | ", rel.display());
            }
            md.push('\n');
        }
        if !powers.is_empty() {
            let rel = format!("plots/{}_power.png", e.name);
            let path = out.join(&rel);
            std::fs::create_dir_all(path.parent().unwrap_or(out))
                .map_err(|err| Error::io(out, err))?;
            bar_chart(
                &path,
                &format!("{}: drive power τω", e.name),
                "power, W",
                "W",
                &powers,
            )
            .map_err(|err| Error::io(&path, err))?;
            let _ = writeln!(md, "\n![{} power]({rel})", e.name);
        }
        if !md.is_empty() {
            sections.push((e.name.clone(), md));
        }
    }
    Ok(sections)
}

/// What each engine was told for one case: the pair parameters in demx's terms, the lines of
/// the LIGGGHTS deck that set them, and YADE's per-material values — the translation users most
/// often get wrong between codes.
pub fn parameter_table(case: &Case) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "dt = {:e} s ({}), skin = {:e} m, normal force {}, Coulomb limit {:?}, lever arm {:?}\n",
        case.dt,
        case.timestep.describe(),
        case.skin,
        if case.attraction {
            "may turn attractive (unclipped)"
        } else {
            "clipped at zero (no attraction)"
        },
        case.file.contact.coulomb_limit,
        case.file.contact.lever_arm,
    );
    s.push_str("| pair | contact | k_n (N/m) | k_t (N/m) | η_n (N·s/m) | η_t (N·s/m) | E* (Pa) | G* (Pa) | β | μ | target e |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    let n = case.materials.len();
    for (kind, table) in [
        ("particle", &case.pairs.particle),
        ("wall", &case.pairs.wall),
    ] {
        for a in 0..n {
            for b in 0..n {
                if kind == "particle" && b < a {
                    continue;
                }
                let Some(p) = &table[a * n + b] else { continue };
                let (kn, kt, en, et) = p.linear.map_or((None, None, None, None), |l| {
                    (Some(l.k_n), Some(l.k_t), Some(l.eta_n), Some(l.eta_t))
                });
                let (es, gs, beta) = p.hertz.map_or((None, None, None), |h| {
                    (Some(h.e_star), Some(h.g_star), Some(h.beta))
                });
                let _ = writeln!(
                    s,
                    "| {} – {} | {kind} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    cell(&case.materials[a].name),
                    cell(&case.materials[b].name),
                    fmt(kn),
                    fmt(kt),
                    fmt(en),
                    fmt(et),
                    fmt(es),
                    fmt(gs),
                    fmt(beta),
                    fmt(Some(p.mu)),
                    fmt(p.restitution)
                );
            }
        }
    }
    match crate::engine::liggghts::deck::generate(case) {
        Ok(d) => {
            let text = String::from_utf8_lossy(&d.files[0].1).to_string();
            let told: Vec<&str> = text
                .lines()
                .filter(|l| {
                    let l = l.trim_start();
                    l.starts_with("pair_style")
                        || l.starts_with("timestep")
                        || l.starts_with("neighbor")
                        || (l.starts_with("fix") && l.contains("property/global"))
                        || (l.starts_with("fix") && l.contains("wall/gran"))
                })
                .collect();
            let _ = writeln!(s, "\nLIGGGHTS was told:\n\n```\n{}\n```", told.join("\n"));
        }
        Err(e) => {
            let _ = writeln!(s, "\nLIGGGHTS: not comparable — {e}");
        }
    }
    match crate::engine::yade::script::generate(case) {
        Ok(sc) => {
            let data = sc
                .files
                .iter()
                .find(|(n, _)| n == crate::engine::yade::script::DATA)
                .and_then(|(_, b)| serde_json::from_slice::<serde_json::Value>(b).ok());
            let materials = data
                .as_ref()
                .and_then(|d| d.get("materials"))
                .map(|m| serde_json::to_string_pretty(m).unwrap_or_default())
                .unwrap_or_else(|| "(no materials in case.json)".into());
            let _ = writeln!(
                s,
                "\nYADE was told (materials of case.json: for the linear law ViscElMat combines two materials in series, so each holds twice a same-material pair's value; for Hertz, E and ν per material and the damping per pair):\n\n```json\n{materials}\n```"
            );
            for c in sc.caveats.iter().chain(&sc.not_comparable) {
                let _ = writeln!(s, "\n- YADE: {}", cell(c));
            }
        }
        Err(e) => {
            let _ = writeln!(s, "\nYADE: not comparable — {e}");
        }
    }
    s
}

/// `report.md`.
#[allow(clippy::too_many_arguments)]
pub fn write_markdown(
    path: &Path,
    suite: &Suite,
    engines: &[(Engine, std::result::Result<(), String>)],
    runs: &Runs,
    comparisons: &[Comparison],
    plots: &[(String, String)],
    bulk: &[(String, String)],
    wall_time_s: f64,
) -> Result<()> {
    let mut s = String::new();
    let t = totals(comparisons);
    let _ = writeln!(s, "# demx verify: {}\n", suite.file.name);
    if !suite.file.description.is_empty() {
        let _ = writeln!(s, "{}\n", suite.file.description);
    }
    let _ = writeln!(
        s,
        "**{} pass, {} fail, {} inconclusive, {} skipped, {} not comparable** ({} comparisons, {:.0} s).\n",
        t["pass"],
        t["fail"],
        t["inconclusive"],
        t["skipped"],
        t["not_comparable"],
        comparisons.len(),
        wall_time_s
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
        s.push_str("\n| comparison | value | reference | difference | allowed | status | reason |\n|---|---|---|---|---|---|---|\n");
        for c in comparisons.iter().filter(|c| c.entry == e.name) {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} |",
                cell(&c.name),
                fmt(c.values.get(&c.engine).copied().flatten()),
                fmt(c.values.get(&c.reference).copied().flatten()),
                fmt(c.difference),
                fmt(c.tolerance.allowed),
                c.status.word(),
                cell(&c.reason)
            );
        }
        s.push_str(&ensemble_table(
            comparisons.iter().filter(|c| c.entry == e.name),
        ));
        let out = path.parent().unwrap_or(Path::new("."));
        if let Some(rel) = ensemble_plot(out, &e.name, comparisons)? {
            let _ = writeln!(s, "\n![{} ensembles]({rel})", e.name);
        }
        let sources: Vec<&str> = e.checks.iter().map(|c| c.source.as_str()).collect();
        let _ = writeln!(s, "\nTolerances: {}.", cell(&sources.join("; ")));
        for (_, rel) in plots.iter().filter(|(n, _)| n == &e.name) {
            let _ = writeln!(s, "\n![{}]({rel})", e.name);
        }
        for (_, md) in bulk.iter().filter(|(n, _)| n == &e.name) {
            s.push_str(md);
        }
        let times: Vec<String> = runs
            .variants
            .iter()
            .zip(&runs.outcomes)
            .filter(|(v, _)| v.entry == k)
            .flat_map(|(_, o)| o.iter())
            .filter_map(|(eng, o)| match o {
                Outcome::Done { wall_time_s, .. } => {
                    Some(format!("{} {:.1} s", eng.name(), wall_time_s))
                }
                _ => None,
            })
            .collect();
        if !times.is_empty() {
            let _ = writeln!(s, "\nRun times: {}.", times.join(", "));
        }
        if let Some(v) = runs.variants.iter().find(|v| v.entry == k) {
            let _ = writeln!(
                s,
                "\n<details><summary>Parameters each engine was told ({})</summary>\n\n{}\n</details>",
                v.label,
                parameter_table(&v.case)
            );
        }
    }
    write_text(path, &s)
}

/// The discharge curves of every engine and seed: each seed a thin line in its engine's colour,
/// the engine's ensemble mean (over the samples all its seeds have) a bold one.
fn discharge_series(curves: &[(&'static str, Vec<(f64, f64)>)]) -> Vec<Series> {
    let mut series: Vec<Series> = curves
        .iter()
        .map(|(engine, c)| {
            Series::line("", c.clone())
                .coloured(crate::plot::engine_colour(engine))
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
                .coloured(crate::plot::engine_colour(engine))
                .width(3),
        );
    }
    series
}

/// The ensemble checks of an entry as a plot (`plots/ENTRY_equivalence.png`): each test's 90 %
/// interval and mean difference in units of its margin, so that the margin is ±1 for every
/// metric; `None` where the entry has no ensemble test.
fn ensemble_plot(out: &Path, entry: &str, comparisons: &[Comparison]) -> Result<Option<String>> {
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
        let colour = crate::plot::engine_colour(&c.engine);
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
            .coloured(crate::plot::engine_colour("reference"))
            .dashed(),
        );
    }
    let rel = format!("plots/{entry}_equivalence.png");
    let path = out.join(&rel);
    std::fs::create_dir_all(path.parent().unwrap_or(out)).map_err(|err| Error::io(out, err))?;
    line_chart(
        &path,
        &format!("{entry}: paired differences, 90 % intervals"),
        "test",
        "difference / margin Δ",
        &series,
    )
    .map_err(|err| Error::io(&path, err))?;
    Ok(Some(rel))
}

/// The ensemble checks of an entry as a table: each engine's mean ± standard error, the paired
/// difference with its 90 % interval, the margin and the outcome (empty without any).
fn ensemble_table<'a>(comparisons: impl Iterator<Item = &'a Comparison>) -> String {
    let mut s = String::new();
    for c in comparisons {
        let Some(eq) = &c.equivalence else { continue };
        if s.is_empty() {
            s.push_str("\nEnsembles (paired over the seeds both engines ran; equivalence by two one-sided tests at 90 %):\n\n| metric | engine (mean ± SE) | reference (mean ± SE) | difference ± SE | 90 % interval | margin | seeds | outcome |\n|---|---|---|---|---|---|---|---|\n");
        }
        let side = |label: &str| {
            c.ensembles.get(label).map_or("—".to_string(), |m| {
                format!(
                    "{} {} ± {}",
                    label,
                    super::compare::number(m.mean),
                    fmt(m.se)
                )
            })
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} ± {} | [{}, {}] | ±{} | {} | {} |",
            cell(&c.metric),
            side(&c.engine),
            side(&c.reference),
            super::compare::number(eq.difference),
            super::compare::number(eq.se),
            super::compare::number(eq.interval.0),
            super::compare::number(eq.interval.1),
            super::compare::number(eq.margin),
            eq.n,
            match eq.outcome {
                super::stats::Outcome::Equivalent => "equivalent",
                super::stats::Outcome::Different => "**different**",
                super::stats::Outcome::Inconclusive => "**inconclusive**",
            }
        );
    }
    s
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
    fn xml_is_escaped() {
        assert_eq!(
            xml_escape("a<b & \"c\"\u{1}"),
            "a&lt;b &amp; &quot;c&quot; "
        );
    }
}

//! Issue 22: `report.html` is one self-contained page a newcomer can read without a Markdown
//! viewer, and the reports agree on what "skipped" and "not comparable" mean.
//!
//! A native-only suite, run by `demx verify`, gives a real page with a swept entry (plots), a
//! failing check and an engine excluded by the user (skipped); a page written in-process from
//! comparisons made by hand carries hostile names (an entry called `<script>…`, which a suite
//! file would refuse) and a not-comparable row. The page is checked structurally (no HTML
//! parser is a dependency): every element closed in order, every `<img>` a PNG data URI, every
//! entry anchored, the failing rows before the passing ones, hostile text escaped. Where a
//! headless browser is on PATH (chromium, firefox-esr) the page is also rendered to a
//! screenshot, which must be a non-empty PNG; otherwise that part is skipped, saying so.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use demx::verify::compare::{AppliedTolerance, Comparison, Status};
use demx::verify::execute::Runs;
use demx::verify::suite::{Suite, SuiteFile};
use demx::verify::Engine;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Elements without a closing tag.
const VOID: [&str; 4] = ["img", "meta", "br", "hr"];

/// One tag of a page: its name, whether it closes, and its attributes' text.
struct Tag {
    name: String,
    closing: bool,
    attributes: String,
}

/// Every tag of `html` in order, after checking that text never holds a bare `<` that is not a
/// tag (comments and the doctype skipped).
fn tags(html: &str) -> Vec<Tag> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(start) = rest.find('<') {
        rest = &rest[start + 1..];
        let end = rest.find('>').expect("a tag that never closes");
        let inner = &rest[..end];
        rest = &rest[end + 1..];
        if inner.starts_with('!') {
            continue;
        }
        let closing = inner.starts_with('/');
        let inner = inner.trim_start_matches('/');
        let name_end = inner
            .find(|c: char| c.is_whitespace() || c == '/')
            .unwrap_or(inner.len());
        let name = inner[..name_end].to_ascii_lowercase();
        assert!(
            !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric()),
            "not a tag: <{inner}>"
        );
        out.push(Tag {
            name,
            closing,
            attributes: inner[name_end..].to_string(),
        });
    }
    out
}

/// Checks that every element is closed, in order, and returns the tags.
fn well_formed(html: &str) -> Vec<Tag> {
    let all = tags(html);
    let mut open: Vec<&str> = Vec::new();
    for t in &all {
        if VOID.contains(&t.name.as_str()) {
            continue;
        }
        if t.closing {
            assert_eq!(
                open.pop(),
                Some(t.name.as_str()),
                "</{}> out of order",
                t.name
            );
        } else {
            open.push(&t.name);
        }
    }
    assert!(open.is_empty(), "never closed: {open:?}");
    all
}

/// The value of attribute `name` (double-quoted) in a tag's attribute text.
fn attribute<'a>(attributes: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = attributes.find(&key)? + key.len();
    let len = attributes[start..].find('"')?;
    Some(&attributes[start..start + len])
}

/// Decodes standard padded base64.
fn unbase64(s: &str) -> Vec<u8> {
    let value = |c: u8| -> u32 {
        match c {
            b'A'..=b'Z' => u32::from(c - b'A'),
            b'a'..=b'z' => u32::from(c - b'a') + 26,
            b'0'..=b'9' => u32::from(c - b'0') + 52,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {:?}", c as char),
        }
    };
    assert_eq!(s.len() % 4, 0, "base64 of {} characters", s.len());
    let mut out = Vec::new();
    for chunk in s.as_bytes().chunks(4) {
        let pad = chunk.iter().filter(|&&c| c == b'=').count();
        let n = chunk
            .iter()
            .map(|&c| if c == b'=' { 0 } else { value(c) })
            .fold(0u32, |acc, v| (acc << 6) | v);
        out.extend_from_slice(&n.to_be_bytes()[1..4 - pad]);
    }
    out
}

/// Checks the page's structure; returns the number of images.
fn check_page(html: &str, entries: &[&str]) -> usize {
    assert!(html.starts_with("<!DOCTYPE html>"));
    let all = well_formed(html);
    for t in &all {
        assert_ne!(t.name, "script", "the page runs no script");
        // Attribute names only: the quoted values are text.
        let names: String = t.attributes.split('"').step_by(2).collect();
        assert!(
            !names.to_ascii_lowercase().contains(" on"),
            "an event handler: <{}{}>",
            t.name,
            t.attributes
        );
    }
    let mut images = 0;
    for t in all.iter().filter(|t| t.name == "img") {
        let src = attribute(&t.attributes, "src").expect("an <img> without src");
        let data = src
            .strip_prefix("data:image/png;base64,")
            .unwrap_or_else(|| {
                panic!(
                    "an <img> that is no PNG data URI: {}",
                    &src[..40.min(src.len())]
                )
            });
        let png = unbase64(data);
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
        assert!(png.ends_with(b"IEND\xae\x42\x60\x82"), "a PNG cut short");
        images += 1;
    }
    let ids: Vec<&str> = all
        .iter()
        .filter_map(|t| attribute(&t.attributes, "id"))
        .collect();
    for e in entries {
        let id = demx::verify::report_html::anchor(e);
        assert!(ids.contains(&id.as_str()), "no anchor {id} for entry {e}");
        assert!(html.contains(&format!("href=\"#{id}\"")), "no link to {id}");
    }
    images
}

/// Renders the page with a headless browser, where one is installed, and checks the screenshot.
fn screenshot(page: &Path) {
    let on_path = |b: &str| {
        Command::new("sh")
            .args(["-c", &format!("command -v {b}")])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    let shot = page.with_file_name("report-screenshot.png");
    let url = format!("file://{}", page.display());
    let ran = if let Some(b) = ["chromium", "chromium-browser"]
        .into_iter()
        .find(|b| on_path(b))
    {
        Command::new(b)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--window-size=1400,2000",
            ])
            .arg(format!("--screenshot={}", shot.display()))
            .arg(&url)
            .status()
    } else if let Some(b) = ["firefox-esr", "firefox"].into_iter().find(|b| on_path(b)) {
        Command::new(b)
            .args(["--headless", "--window-size=1400,2000", "--screenshot"])
            .arg(&shot)
            .arg(&url)
            .status()
    } else {
        eprintln!(
            "SKIPPED (the screenshot only): no headless browser (chromium, firefox-esr) on PATH"
        );
        return;
    };
    assert!(
        ran.expect("the browser starts").success(),
        "the browser failed"
    );
    let png = std::fs::read(&shot).expect("the screenshot");
    assert!(
        png.len() > 1000 && png.starts_with(b"\x89PNG"),
        "an empty screenshot"
    );
}

#[test]
fn report_html_of_a_native_suite_is_one_readable_page() {
    let dir = crate::common::artefact_dir("report-html");
    let case = root().join("verification/cases/impact_plane_clipped.toml");
    let suite = dir.join("suite.toml");
    std::fs::write(
        &suite,
        format!(
            r#"version = 1
name = "html"
description = "A suite whose description tries <script>alert('description')</script>"

[[entry]]
name = "plane"
case = {case:?}
engines = ["native", "liggghts"]
sweep = {{ key = "interaction.0.restitution", values = [0.5, 0.9], label = "target e" }}

[[entry.check]]
metric = "impact.restitution_normal"
reference = {{ analytic = "restitution" }}
tolerance = {{ absolute = 1.0e-3 }}
source = "docs/verification.md §2 <img src=x onerror=alert('source')>"

[[entry.check]]
metric = "impact.contact_time"
reference = {{ value = 1.0 }}
tolerance = {{ absolute = 1.0e-3 }}
source = "deliberately wrong: fails"

[[entry]]
name = "plane_once"
case = {case:?}
engines = ["native"]

[[entry.check]]
metric = "impact.restitution_normal"
reference = {{ analytic = "restitution" }}
tolerance = {{ absolute = 1.0e-3 }}
source = "docs/verification.md §2"
"#
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_demx"))
        .args(["verify", "--quiet", "--engines", "native", "--out"])
        .arg(&out)
        .arg(&suite)
        .status()
        .expect("demx runs");
    assert_eq!(status.code(), Some(1), "a failing check exits 1");
    let page = out.join("report.html");
    let html = std::fs::read_to_string(&page).expect("report.html");
    // Both contact-time plots of the swept entry and both of its restitution: four images.
    assert_eq!(check_page(&html, &["plane", "plane_once"]), 4);
    assert!(html.contains("&lt;script&gt;alert(&#39;description&#39;)&lt;/script&gt;"));
    assert!(html.contains("&lt;img src=x onerror=alert(&#39;source&#39;)&gt;"));
    // The failing rows come first in the entry's table, before the skipped and passed ones.
    let section = &html[html.find("id=\"entry-plane\"").unwrap()..];
    let section = &section[..section.find("</table>").unwrap()];
    let rows: Vec<&str> = section
        .split("<tr class=\"")
        .skip(1)
        .map(|r| &r[..r.find('"').unwrap()])
        .collect();
    assert_eq!(
        rows.len(),
        2 * 2 + 2 * 2,
        "(native + liggghts) × 2 checks × 2 points"
    );
    assert_eq!(&rows[..2], ["fail", "fail"], "{rows:?}");
    let first_pass = rows.iter().position(|r| *r == "pass").unwrap();
    assert!(rows[..first_pass].iter().all(|r| *r != "pass"));
    assert!(rows.contains(&"skipped"), "liggghts excluded: {rows:?}");
    // Every sweep point has its parameter block; the entry without a sweep has one, untitled.
    assert!(html.contains("<summary>Parameters each engine was told (target e = 0.5)</summary>"));
    assert!(html.contains("<summary>Parameters each engine was told (target e = 0.9)</summary>"));
    assert!(html.contains("<summary>Parameters each engine was told</summary>"));
    assert!(!html.contains("told ()"));
    assert!(html.contains("coulomb_limit = &quot;spring&quot;"));
    // The counts say the same words in report.md, report.html and junit.xml.
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let junit = std::fs::read_to_string(out.join("junit.xml")).unwrap();
    let line = "3 pass, 2 fail, 0 inconclusive, 4 skipped, 0 not comparable";
    assert!(
        md.contains(line),
        "report.md: {}",
        md.lines().nth(4).unwrap_or("")
    );
    assert!(html.contains(line));
    assert!(junit.contains("skipped=\"4\""));
    assert_eq!(junit.matches("<skipped message=\"skipped: ").count(), 4);
    assert_eq!(junit.matches("value=\"skipped\"").count(), 4);
    // Plots are named after the entry, the metric and the reference.
    assert!(out
        .join("plots/plane_impact.contact_time_vs_value.png")
        .is_file());
    eprintln!("report.html: {} bytes", html.len());
    screenshot(&page);
}

fn comparison(entry: &str, status: Status, reason: &str) -> Comparison {
    Comparison {
        name: format!("{entry} impact.restitution_normal: yade vs native"),
        entry: entry.to_string(),
        variant: String::new(),
        sweep_value: None,
        metric: "impact.restitution_normal".into(),
        engine: "yade".into(),
        reference: "native".into(),
        values: BTreeMap::from([("yade".into(), Some(0.5)), ("native".into(), Some(0.55))]),
        ensembles: BTreeMap::new(),
        samples: BTreeMap::new(),
        equivalence: None,
        difference: Some(0.05),
        tolerance: AppliedTolerance {
            kind: "absolute",
            value: 1e-3,
            allowed: Some(1e-3),
            source: "a source".into(),
        },
        status,
        reason: reason.into(),
    }
}

/// Names no suite file would allow (`Suite::load` refuses them) still cannot break the page.
#[test]
fn hostile_names_are_escaped() {
    let hostile = "<script>alert(1)</script>";
    let file: SuiteFile = toml::from_str(&format!(
        r#"version = 1
name = "</title><script>alert(2)</script>"
[[entry]]
name = "{hostile}"
case = "cases/<b>.toml"
engines = ["native", "yade"]
[[entry.check]]
metric = "impact.restitution_normal"
reference = {{ engine = "native" }}
tolerance = {{ absolute = 1e-3 }}
source = "\"><script>alert(3)</script>"
"#
    ))
    .unwrap();
    let suite = Suite {
        path: "suite.toml".into(),
        file,
    };
    let comparisons = vec![
        comparison(hostile, Status::Pass, ""),
        comparison(hostile, Status::NotComparable, "<b>YADE</b> & \"edges\""),
    ];
    let runs = Runs {
        variants: Vec::new(),
        outcomes: Vec::new(),
    };
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("report.html");
    let engines = [
        (Engine::Native, Ok(())),
        (Engine::Yade, Err("<i>not installed</i>".to_string())),
    ];
    demx::verify::report_html::write_html(&page, &suite, &engines, &runs, &comparisons, &[], 1.0)
        .unwrap();
    let html = std::fs::read_to_string(&page).unwrap();
    assert_eq!(check_page(&html, &[hostile]), 0);
    assert!(html.contains("&lt;script&gt;alert(1)&lt;/script&gt;"));
    assert!(html.contains("&lt;b&gt;YADE&lt;/b&gt; &amp; &quot;edges&quot;"));
    let not_comparable = html.find("<tr class=\"not_comparable\">").unwrap();
    let pass = html.rfind("<tr class=\"pass\">").unwrap();
    assert!(not_comparable < pass, "the not-comparable row first");
    // junit.xml marks the not-comparable one skipped, saying which it is.
    let junit = dir.path().join("junit.xml");
    demx::verify::report::write_junit(&junit, &suite, &comparisons).unwrap();
    let x = std::fs::read_to_string(&junit).unwrap();
    assert!(x.contains("<skipped message=\"not comparable: &lt;b&gt;YADE"));
    assert!(x.contains("<property name=\"demx.status\" value=\"not_comparable\"/>"));
    assert!(demx::verify::report::totals_line(&comparisons)
        .starts_with("1 pass, 0 fail, 0 inconclusive, 0 skipped, 1 not comparable"));
}

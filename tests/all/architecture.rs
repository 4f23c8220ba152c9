//! Issue 18, item 4, kept true: the library's top-level modules depend on each other without a
//! cycle, and no function in `src/` is longer than 80 lines. Both read the sources as `cargo
//! fmt` leaves them (CI checks that it has): a function runs from its `fn` line to the closing
//! brace at the `fn`'s indentation; a module's dependencies are the `crate::NAME` paths in its
//! code, comments and `#[cfg(test)]` modules left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The longest a function may be (docs/design.md, "Layout").
const MAX_LINES: usize = 80;

fn sources() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"), &mut out);
    out.sort();
    out
}

/// The functions of a formatted source: (first line, length in lines, name).
fn functions(text: &str) -> Vec<(usize, usize, String)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let body = line.trim_start();
        let indent = &line[..line.len() - body.len()];
        let Some(at) = body.find("fn ") else {
            continue;
        };
        let head = &body[..at];
        let qualifiers = head.split_whitespace().all(|w| {
            w.starts_with("pub") || ["const", "unsafe", "async", "extern", "\"C\""].contains(&w)
        });
        if !qualifiers || body.starts_with("//") {
            continue;
        }
        let name: String = body[at + 3..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if name.is_empty() || line.trim_end().ends_with(';') {
            continue;
        }
        if line.trim_end().ends_with('}') {
            out.push((i + 1, 1, name));
            continue;
        }
        let close = format!("{indent}}}");
        if let Some(end) = (i..lines.len()).find(|&j| lines[j].trim_end() == close) {
            out.push((i + 1, end - i + 1, name));
        }
    }
    out
}

#[test]
fn no_function_in_src_is_longer_than_80_lines() {
    let mut all = Vec::new();
    for path in sources() {
        let text = std::fs::read_to_string(&path).unwrap();
        let rel = path
            .strip_prefix(env!("CARGO_MANIFEST_DIR"))
            .unwrap()
            .display()
            .to_string();
        for (line, n, name) in functions(&text) {
            all.push((n, format!("{rel}:{line} {name}")));
        }
    }
    assert!(all.len() > 1000, "only {} functions found", all.len());
    all.sort_by(|a, b| b.cmp(a));
    println!("the 10 longest functions:");
    for (n, at) in all.iter().take(10) {
        println!("{n:4} {at}");
    }
    let long: Vec<_> = all.iter().filter(|(n, _)| *n > MAX_LINES).collect();
    assert!(
        long.is_empty(),
        "functions over {MAX_LINES} lines: {long:?}"
    );
}

/// A source's code without its comments and its test modules.
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or("");
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_top_level_modules_depend_on_each_other_without_a_cycle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for path in sources() {
        let rel = path.strip_prefix(&src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if top == "lib" || top == "main" {
            continue;
        }
        let text = code(&std::fs::read_to_string(&path).unwrap());
        let deps = graph.entry(top.clone()).or_default();
        for (at, _) in text.match_indices("crate::") {
            let name: String = text[at + 7..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() && name != top {
                deps.insert(name);
            }
        }
    }
    assert!(graph.len() > 10, "only {} modules found", graph.len());
    for (m, deps) in &graph {
        println!(
            "{m} -> {}",
            deps.iter().cloned().collect::<Vec<_>>().join(", ")
        );
    }
    // Depth-first search; a module met again while it is still open closes a cycle.
    fn visit(
        m: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        open: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) {
        if done.contains(m) {
            return;
        }
        if let Some(k) = open.iter().position(|o| o == m) {
            panic!("module cycle: {} -> {m}", open[k..].join(" -> "));
        }
        open.push(m.to_string());
        for d in graph.get(m).into_iter().flatten() {
            visit(d, graph, open, done);
        }
        open.pop();
        done.insert(m.to_string());
    }
    let mut done = BTreeSet::new();
    for m in graph.keys() {
        visit(m, &graph, &mut Vec::new(), &mut done);
    }
}

#[test]
fn the_function_reader_finds_what_it_measures() {
    let text = "fn a() {}\n\npub(crate) fn b(\n    x: u32,\n) -> u32 {\n    x\n}\n\nimpl T {\n    // fn c() {\n    pub fn d(&self) {\n        let _ = 1;\n    }\n    fn e(&self);\n}\n";
    let found = functions(text);
    assert_eq!(
        found,
        [(1, 1, "a".into()), (3, 5, "b".into()), (11, 3, "d".into())]
    );
    assert_eq!(
        code("use crate::x; // crate::y\n#[cfg(test)]\nuse crate::z;"),
        "use crate::x; "
    );
}

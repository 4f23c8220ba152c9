//! Fuzzing the readers of what a user gives demx (issue 9.4): case files, STL meshes (binary and
//! ASCII) and packing CSV files, with proptest-generated inputs. The property, for every input:
//! the reader returns `Ok`, or an error whose message names the file it is about; it never
//! panics and never takes long (a reader that loops on a bad input is a hang).
//!
//! - case files: the valid cases of `verification/cases/` (all but the two largest), mutated —
//!   keys deleted, keys inserted, values replaced by values of other types and by extreme and
//!   non-finite numbers, then bytes of the text flipped, cut or spliced in;
//! - STL: random bytes; binary files whose triangle count disagrees with their size, truncated or
//!   padded, with NaN, infinite and huge vertices; ASCII files built from facets whose tokens are
//!   dropped, repeated or replaced by bad numbers, then cut — each read as bytes and, through a
//!   case's mesh wall, as a file;
//! - packing CSV: headers with columns missing, extra or misspelt, rows of random length holding
//!   numbers, non-finite values, text, quotes and empty fields, then cut — read through a case's
//!   `kind = "file"` particles.
//!
//! `DEMX_FUZZ_CASES` sets the number of generated inputs per property (default 200: about
//! 10 s of CPU for the three, ~600 executions); a campaign runs, for example,
//! `DEMX_FUZZ_CASES=40000 nice -n 10 cargo test --release --test all fuzz_readers:: -- --nocapture`.
//! Each property prints its executions. Inputs that once crashed a reader are kept in
//! `tests/fuzz_regressions/` and replayed by [`regressions_stay_fixed`].

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use demx::case::Case;
use demx::geometry::stl::read_stl_bytes;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};

/// Longest a reader may take on one input before it counts as a hang (generous: a shared
/// 2-core machine; valid inputs load in milliseconds).
const HANG: Duration = Duration::from_secs(20);

fn cases() -> u32 {
    std::env::var("DEMX_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200)
}

fn runner() -> TestRunner {
    TestRunner::new(Config {
        cases: cases(),
        // Crashing inputs go to tests/fuzz_regressions/ by hand, as files a person can read.
        failure_persistence: None,
        max_shrink_iters: 4096,
        // An input that takes long (a slow load is what is being found) shrinks slowly too.
        max_shrink_time: 120_000,
        ..Config::default()
    })
}

thread_local! {
    /// What the loads of this thread's property gave: loaded, input error (past the TOML
    /// parser: a value checked), parse or read error, other error.
    static OUTCOMES: std::cell::Cell<[u64; 4]> = const { std::cell::Cell::new([0; 4]) };
}

fn count(k: usize) {
    OUTCOMES.with(|c| {
        let mut v = c.get();
        v[k] += 1;
        c.set(v);
    });
}

/// Runs `property` on `cases()` inputs of `strategy`; reports the executions and what the loads
/// gave.
fn fuzz<S: Strategy>(
    name: &str,
    strategy: S,
    property: impl Fn(S::Value) -> Result<(), TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let n = std::sync::atomic::AtomicU64::new(0);
    let t = Instant::now();
    let result = runner().run(&strategy, |v| {
        n.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        property(v)
    });
    let o = OUTCOMES.with(|c| c.get());
    eprintln!(
        "fuzz {name}: {} executions in {:.1} s; case loads: {} ok, {} refused by a value check \
         (naming the key), {} by the TOML parser or the schema (syntax, type, unknown key), {} \
         otherwise",
        n.into_inner(),
        t.elapsed().as_secs_f64(),
        o[0],
        o[1],
        o[2],
        o[3]
    );
    if let Err(e) = result {
        panic!("fuzz {name}: {e}");
    }
}

/// Bytes that print as text (lossy) in a failure report, so a minimal input can be read.
#[derive(Clone)]
struct Bytes(Vec<u8>);

impl std::fmt::Debug for Bytes {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{:?}", String::from_utf8_lossy(&self.0))
    }
}

/// Loads the case at `path`, which must give `Ok` or an error naming one of `files`, without a
/// panic and in less than [`HANG`]; an error about the key `about.0` (the one that names the
/// generated file) must name the file `about.1` itself.
fn load_checked(
    path: &Path,
    files: &[&str],
    about: Option<(&str, &str)>,
) -> Result<(), TestCaseError> {
    let t = Instant::now();
    let r = std::panic::catch_unwind(|| Case::load(path));
    let took = t.elapsed();
    prop_assert!(took < HANG, "loading took {took:?}");
    match r {
        Err(p) => {
            let why = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(TestCaseError::fail(format!("Case::load panicked: {why}")))
        }
        Ok(Ok(_)) => {
            count(0);
            Ok(())
        }
        Ok(Err(e)) => {
            count(match e {
                demx::Error::Input { .. } => 1,
                demx::Error::Parse { .. } | demx::Error::Io { .. } => 2,
                demx::Error::Run(_) | demx::Error::Usage { .. } => 3,
            });
            let m = e.to_string();
            prop_assert!(
                files.iter().any(|f| m.contains(f)),
                "the error names none of {files:?}: {m}"
            );
            if let Some((key, file)) = about {
                prop_assert!(
                    !m.contains(key) || m.contains(file),
                    "an error about {key} does not name {file}: {m}"
                );
            }
            Ok(())
        }
    }
}

// ---------------------------------------------------------------- case files

/// The valid cases mutated: every one but the two largest (their insertion takes seconds).
fn seed_cases() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/cases");
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter(|p| !p.to_string_lossy().contains("_full"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

/// A scratch folder holding what the seed cases refer to (their meshes).
fn scratch() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/cases/meshes");
    std::fs::create_dir(d.path().join("meshes")).unwrap();
    for e in std::fs::read_dir(src).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, d.path().join("meshes").join(p.file_name().unwrap())).unwrap();
    }
    d
}

/// Numbers that break arithmetic, and ordinary ones.
fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(1e308),
        Just(-1e308),
        Just(5e-324),
        Just(1e-300),
        Just(1e12),
        Just(-1.0),
        any::<f64>(),
        -10.0..10.0f64,
    ]
}

fn int() -> impl Strategy<Value = i64> {
    prop_oneof![
        Just(i64::MAX),
        Just(i64::MIN),
        Just(0i64),
        Just(-1),
        Just(1_000_000_000),
        Just(4_294_967_296),
        any::<i64>(),
        0..20i64,
    ]
}

/// Strings that try to leave their place (paths, newlines, quotes, shell and Python syntax),
/// names the schema knows, and any text.
fn string() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        Just("../../../etc/passwd".to_string()),
        Just("a\nrun 1000000\n".to_string()),
        Just("x'); import os; os.system('touch PWNED') #".to_string()),
        Just("$(touch PWNED) & `touch PWNED`".to_string()),
        Just("linear".to_string()),
        Just("mesh".to_string()),
        Just("insert".to_string()),
        Just("x".repeat(5000)),
        "\\PC{0,12}",
    ]
}

/// Values a mutation puts into a case: every TOML type.
fn value() -> impl Strategy<Value = toml::Value> {
    let leaf = prop_oneof![
        float().prop_map(toml::Value::Float),
        int().prop_map(toml::Value::Integer),
        string().prop_map(toml::Value::String),
        any::<bool>().prop_map(toml::Value::Boolean)
    ];
    leaf.prop_recursive(2, 12, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(toml::Value::Array),
            prop::collection::btree_map(key(), inner, 0..3)
                .prop_map(|m| toml::Value::Table(m.into_iter().collect())),
        ]
    })
}

/// Keys a mutation inserts: the schema's own (so the insertion reaches deep checks) and others.
fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "count",
            "radius",
            "path",
            "file",
            "kind",
            "shape",
            "type",
            "seed",
            "dt",
            "dt_fraction",
            "duration",
            "kn",
            "restitution",
            "friction",
            "density",
            "velocity",
            "position",
            "spin",
            "region",
            "settle",
            "fill_fraction",
            "min",
            "max",
            "value",
            "scale",
            "translate",
            "lifters",
            "diameter",
            "normal",
            "point",
            "axis",
            "omega",
            "motion",
            "remove_at",
            "probes",
            "series_interval",
            "snapshot_interval",
            "checkpoint_interval",
            "materials",
            "cells",
            "cell_size",
            "gas",
            "output",
            "analysis",
            "wall",
            "particles",
            "spheres",
        ])
        .prop_map(str::to_string),
        "[a-z_]{1,12}",
    ]
}

/// One mutation of a case document or of its text.
#[derive(Clone, Debug)]
enum Mutation {
    /// Give the selected leaf another value of its type (so the schema still takes it and the
    /// value checks see it).
    /// (`None`: a number; the string leaves are left alone).
    Tweak(u64, f64, i64, Option<String>),
    /// Remove the node selected by the number.
    Delete(u64),
    /// Put a value in place of the selected node.
    Replace(u64, toml::Value),
    /// Insert a key into the selected table.
    Insert(u64, String, toml::Value),
    /// Set the byte at a position of the text.
    Flip(u64, u8),
    /// Cut the text at a position.
    Cut(u64),
    /// Insert bytes at a position.
    Splice(u64, Vec<u8>),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        10 => (any::<u64>(), float(), int())
            .prop_map(|(s, f, i)| Mutation::Tweak(s, f, i, None)),
        1 => (any::<u64>(), float(), int(), string())
            .prop_map(|(s, f, i, t)| Mutation::Tweak(s, f, i, Some(t))),
        2 => any::<u64>().prop_map(Mutation::Delete),
        2 => (any::<u64>(), value()).prop_map(|(s, v)| Mutation::Replace(s, v)),
        1 => (any::<u64>(), key(), value()).prop_map(|(s, k, v)| Mutation::Insert(s, k, v)),
        1 => (any::<u64>(), any::<u8>()).prop_map(|(p, b)| Mutation::Flip(p, b)),
        1 => any::<u64>().prop_map(Mutation::Cut),
        1 => (any::<u64>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(p, b)| Mutation::Splice(p, b)),
    ]
}

/// A step on the way to a node: a table key or an array index.
#[derive(Clone)]
enum Seg {
    Key(String),
    Index(usize),
}

/// Every node's path (depth first), the root's (empty) first.
fn paths(v: &toml::Value, at: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    out.push(at.clone());
    match v {
        toml::Value::Table(t) => {
            for (k, c) in t {
                at.push(Seg::Key(k.clone()));
                paths(c, at, out);
                at.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                at.push(Seg::Index(i));
                paths(c, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

fn node<'a>(v: &'a mut toml::Value, path: &[Seg]) -> Option<&'a mut toml::Value> {
    let mut v = v;
    for s in path {
        v = match (s, v) {
            (Seg::Key(k), toml::Value::Table(t)) => t.get_mut(k)?,
            (Seg::Index(i), toml::Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(v)
}

/// Applies the document mutations to `text`'s document, then the text mutations to its text.
fn mutate(text: &str, muts: &[Mutation]) -> Vec<u8> {
    let mut doc: toml::Value = toml::Value::Table(text.parse::<toml::Table>().unwrap());
    for m in muts {
        let mut all = Vec::new();
        paths(&doc, &mut Vec::new(), &mut all);
        let pick = |s: u64| all[(s % all.len() as u64) as usize].clone();
        match m {
            Mutation::Tweak(s, f, i, t) => {
                let leaves: Vec<&Vec<Seg>> = all
                    .iter()
                    .filter(|p| match node(&mut doc.clone(), p) {
                        Some(toml::Value::Float(_) | toml::Value::Integer(_)) => true,
                        Some(toml::Value::String(_)) => t.is_some(),
                        _ => false,
                    })
                    .collect();
                if leaves.is_empty() {
                    continue;
                }
                let p = leaves[(s % leaves.len() as u64) as usize].clone();
                match node(&mut doc, &p) {
                    Some(n @ toml::Value::Float(_)) => *n = toml::Value::Float(*f),
                    Some(n @ toml::Value::Integer(_)) => *n = toml::Value::Integer(*i),
                    Some(n @ toml::Value::String(_)) => {
                        *n = toml::Value::String(t.clone().unwrap_or_default())
                    }
                    _ => {}
                }
            }
            Mutation::Delete(s) => {
                let p = pick(*s);
                if let Some((last, parent)) = p.split_last() {
                    match (last, node(&mut doc, parent)) {
                        (Seg::Key(k), Some(toml::Value::Table(t))) => {
                            t.remove(k);
                        }
                        (Seg::Index(i), Some(toml::Value::Array(a))) => {
                            a.remove(*i);
                        }
                        _ => {}
                    }
                }
            }
            Mutation::Replace(s, v) => {
                let p = pick(*s);
                if !p.is_empty() {
                    if let Some(n) = node(&mut doc, &p) {
                        *n = v.clone();
                    }
                }
            }
            Mutation::Insert(s, k, v) => {
                let tables: Vec<Vec<Seg>> = all
                    .iter()
                    .filter(|p| matches!(node(&mut doc.clone(), p), Some(toml::Value::Table(_))))
                    .cloned()
                    .collect();
                let p = &tables[(s % tables.len() as u64) as usize];
                if let Some(toml::Value::Table(t)) = node(&mut doc, p) {
                    t.insert(k.clone(), v.clone());
                }
            }
            _ => {}
        }
    }
    // A document TOML cannot write (a table after a value in an array …) keeps the original.
    let mut bytes = toml::to_string(&doc)
        .unwrap_or_else(|_| text.to_string())
        .into_bytes();
    for m in muts {
        let at = |p: u64, len: usize| (p % (len as u64 + 1)) as usize;
        match m {
            Mutation::Flip(p, b) if !bytes.is_empty() => {
                let k = at(*p, bytes.len() - 1);
                bytes[k] = *b;
            }
            Mutation::Cut(p) => bytes.truncate(at(*p, bytes.len())),
            Mutation::Splice(p, b) => {
                let k = at(*p, bytes.len());
                bytes.splice(k..k, b.iter().copied());
            }
            _ => {}
        }
    }
    bytes
}

#[test]
fn mutated_case_files_load_or_name_the_file() {
    let seeds = seed_cases();
    let dir = scratch();
    let path = dir.path().join("case.toml");
    // Unmutated, every seed loads: the mutations start from inputs that reach every check.
    for (name, text) in &seeds {
        std::fs::write(&path, text).unwrap();
        Case::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let strategy = (0..seeds.len(), prop::collection::vec(mutation(), 1..6));
    fuzz("case files", strategy, |(k, muts)| {
        let bytes = mutate(&seeds[k].1, &muts);
        std::fs::write(&path, &bytes).unwrap();
        // The case's own meshes may be named in a message about them.
        load_checked(&path, &["case.toml", "meshes/"], None)
    });
}

// ---------------------------------------------------------------- STL

/// A float for a vertex: ordinary, huge, tiny or not finite.
fn coordinate() -> impl Strategy<Value = f32> {
    prop_oneof![
        200 => -2.0..2.0f32,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::MAX),
        1 => Just(f32::MIN_POSITIVE),
        1 => any::<f32>(),
    ]
}

/// A binary STL: a header (sometimes starting with `solid`), a declared count (the true one,
/// off by one, or anything), triangles, then cut or padded.
fn binary_stl() -> impl Strategy<Value = Vec<u8>> {
    (
        any::<bool>(),
        prop::collection::vec(prop::collection::vec(coordinate(), 12), 0..6),
        prop_oneof![
            6 => Just(0i64),
            1 => Just(1),
            1 => Just(-1),
            1 => any::<u32>().prop_map(i64::from)
        ],
        prop_oneof![3 => Just(None), 1 => (0usize..400).prop_map(Some)],
        prop_oneof![3 => Just(vec![]), 1 => prop::collection::vec(any::<u8>(), 1..3)],
    )
        .prop_map(|(solid, tris, count_shift, cut, pad)| {
            let mut b = vec![b' '; 80];
            if solid {
                b[..6].copy_from_slice(b"solid ");
            }
            let declared = if count_shift > 1 {
                count_shift as u32
            } else {
                (tris.len() as i64 + count_shift).max(0) as u32
            };
            b.extend_from_slice(&declared.to_le_bytes());
            for t in &tris {
                for (j, f) in t.iter().enumerate() {
                    // Ordinary heights below the case's sphere (z ≥ 0.0001), so a well-formed
                    // mesh can load; the special values stay as drawn.
                    let f = if j >= 3 && j % 3 == 2 && f.abs() <= 2.0 {
                        -f.abs() - 0.01
                    } else {
                        *f
                    };
                    b.extend_from_slice(&f.to_le_bytes());
                }
                b.extend_from_slice(&[0, 0]);
            }
            b.extend_from_slice(&pad);
            if let Some(c) = cut {
                b.truncate(c);
            }
            b
        })
}

/// An ASCII STL: facets whose tokens may be dropped, repeated or replaced by bad numbers; then
/// possibly cut.
fn ascii_stl() -> impl Strategy<Value = Vec<u8>> {
    let number = prop_oneof![
        60 => (-2.0..2.0f64).prop_map(|x| format!("{x}")),
        1 => prop::sample::select(vec!["nan", "inf", "-inf", "1e999", "-", "", "1.2.3", "0x10", "+", "e5"])
            .prop_map(str::to_string),
    ];
    let facet = prop::collection::vec(number, 12).prop_map(|mut n| {
        // Ordinary heights below the case's sphere, as for binary files.
        for z in [5, 8, 11] {
            if let Ok(v) = n[z].parse::<f64>() {
                if v.abs() <= 2.0 {
                    n[z] = format!("{}", -v.abs() - 0.01);
                }
            }
        }
        format!(
            "facet normal {} {} {}\nouter loop\nvertex {} {} {}\nvertex {} {} {}\nvertex {} {} {}\nendloop\nendfacet\n",
            n[0], n[1], n[2], n[3], n[4], n[5], n[6], n[7], n[8], n[9], n[10], n[11]
        )
    });
    (
        prop::collection::vec(facet, 0..4),
        prop_oneof![2 => Just(vec![]), 1 => prop::collection::vec((any::<u16>(), 0u8..3), 1..4)],
        prop_oneof![3 => Just(None), 1 => (0usize..600).prop_map(Some)],
        any::<bool>(),
    )
        .prop_map(|(facets, edits, cut, end)| {
            let mut tokens: Vec<String> = format!("solid fuzz\n{}", facets.concat())
                .split_whitespace()
                .map(str::to_string)
                .collect();
            if end {
                tokens.push("endsolid".into());
                tokens.push("fuzz".into());
            }
            for (at, what) in edits {
                if tokens.is_empty() {
                    break;
                }
                let k = at as usize % tokens.len();
                match what {
                    0 => {
                        tokens.remove(k);
                    }
                    1 => {
                        let t = tokens[k].clone();
                        tokens.insert(k, t);
                    }
                    _ => tokens[k] = "vertex".into(),
                }
            }
            let mut b = tokens.join("\n").into_bytes();
            if let Some(c) = cut {
                b.truncate(c);
            }
            b
        })
}

/// The mesh-face impact case with its mesh replaced by `fuzz.stl`.
fn mesh_case() -> String {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/cases/impact_mesh_face.toml"),
    )
    .unwrap();
    assert!(text.contains("meshes/square.stl"));
    text.replace("meshes/square.stl", "fuzz.stl")
}

#[test]
fn generated_stl_files_read_or_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("case.toml");
    std::fs::write(&case, mesh_case()).unwrap();
    let stl = dir.path().join("fuzz.stl");
    let square = Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/cases/meshes/square.stl");
    std::fs::copy(square, &stl).unwrap();
    Case::load(&case).expect("the mesh case loads with its own mesh");
    let strategy = prop_oneof![
        1 => prop::collection::vec(any::<u8>(), 0..300),
        3 => binary_stl(),
        3 => ascii_stl(),
    ];
    fuzz("STL", strategy.prop_map(Bytes), |Bytes(bytes)| {
        let t = Instant::now();
        let r = std::panic::catch_unwind(|| read_stl_bytes(&bytes).map(|t| t.len()));
        prop_assert!(r.is_ok(), "read_stl_bytes panicked");
        prop_assert!(t.elapsed() < HANG, "read_stl_bytes took {:?}", t.elapsed());
        std::fs::write(&stl, &bytes).unwrap();
        load_checked(&case, &["case.toml"], Some(("wall[0]", "fuzz.stl")))
    });
}

// ---------------------------------------------------------------- packing CSV

/// A case of one material whose particles come from `pack.csv`.
const PACKING_CASE: &str = r#"
version = 1
name = "fuzz_packing"

[simulation]
duration = 1.0e-3
dt_fraction = 0.01

[contact]
law = "linear"
attraction = false

[[material]]
name = "glass"
density = 2500.0

[[interaction]]
materials = ["glass", "glass"]
friction = 0.5
kn = 1.0e4
restitution = 0.5

[[particles]]
kind = "file"
material = "glass"
path = "pack.csv"
"#;

/// A packing file: a header (right, or with a column missing, extra or misspelt), rows of
/// fields (mostly valid numbers, spread so valid rows do not overlap), then possibly cut.
fn packing() -> impl Strategy<Value = Vec<u8>> {
    let header = prop_oneof![
        12 => Just("id,radius,x,y,z,vx,vy,vz,wx,wy,wz".to_string()),
        1 => Just("id,radius,x,y,z,vx,vy,vz,wx,wy".to_string()),
        1 => Just("id,radius,x,y,z,vx,vy,vz,wx,wy,wz,extra".to_string()),
        1 => Just("\u{feff}id,radius,x,y,z,vx,vy,vz,wx,wy,wz".to_string()),
        1 => Just(" id , radius,x,y,z,vx,vy,vz,wx,wy,wz".to_string()),
        1 => "\\PC{0,30}",
    ];
    let bad_field = prop_oneof![
        3 => prop::sample::select(vec![
            "nan", "inf", "-inf", "", "\"1\"", "\"", "1e999", "-1", "0", "1,2", "x",
            "18446744073709551616", "-0", "1e-320", "0.001", "0.0005",
        ])
        .prop_map(|s| s.to_string()),
        1 => any::<f64>().prop_map(|x| format!("{x}")),
    ];
    // A row: its length (mostly right), a few fields replaced (none, half the time), and whether
    // it repeats the previous row's id.
    let row = (
        prop_oneof![6 => Just(11usize), 1 => 9..13usize],
        prop_oneof![
            3 => Just(vec![]),
            1 => prop::collection::vec((0..13usize, bad_field), 1..3)
        ],
        prop::bool::weighted(0.1),
    );
    (
        header,
        prop::collection::vec(row, 0..8),
        prop_oneof![4 => Just(None), 1 => (0usize..500).prop_map(Some)],
        prop_oneof![4 => Just(vec![]), 1 => prop::collection::vec(any::<u8>(), 1..4)],
    )
        .prop_map(|(header, rows, cut, junk)| {
            let mut s = format!("{header}\n");
            for (k, (len, edits, dup)) in rows.iter().enumerate() {
                // A valid row, spread 10 radii apart; the id repeated when asked.
                let id = if *dup && k > 0 { k } else { k + 1 };
                let x = format!("{}", 0.01 * k as f64);
                let valid = [
                    &id.to_string(),
                    "0.001",
                    &x,
                    "0",
                    "0",
                    "0",
                    "0",
                    "-1",
                    "0",
                    "0",
                    "0",
                ];
                let mut cells: Vec<String> = (0..*len)
                    .map(|j| valid.get(j).map_or("0".to_string(), |v| v.to_string()))
                    .collect();
                for (j, f) in edits {
                    if let Some(c) = cells.get_mut(*j) {
                        *c = f.clone();
                    }
                }
                s += &cells.join(",");
                s += "\n";
            }
            let mut b = s.into_bytes();
            b.extend_from_slice(&junk);
            if let Some(c) = cut {
                b.truncate(c);
            }
            b
        })
}

#[test]
fn generated_packing_files_load_or_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("case.toml");
    std::fs::write(&case, PACKING_CASE).unwrap();
    let csv = dir.path().join("pack.csv");
    std::fs::write(
        &csv,
        "id,radius,x,y,z,vx,vy,vz,wx,wy,wz\n1,0.001,0,0,0,0,0,-1,0,0,0\n2,0.001,0.01,0,0,0,0,-1,0,0,0\n",
    )
    .unwrap();
    Case::load(&case).expect("the packing case loads with a valid packing");
    fuzz("packing CSV", packing().prop_map(Bytes), |Bytes(bytes)| {
        std::fs::write(&csv, &bytes).unwrap();
        load_checked(&case, &["case.toml"], Some(("particles[0]", "pack.csv")))
    });
}

// ---------------------------------------------------------------- regressions

/// The regression files: `NAME.toml` (a case, loaded as is, beside the seed cases' meshes),
/// `NAME.stl` (read as bytes and through the mesh case) and `NAME.csv` (a packing, through the
/// packing case).
fn regression_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| rd.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default();
    v.retain(|p| {
        p.extension()
            .is_some_and(|x| x == "toml" || x == "stl" || x == "csv")
    });
    v.sort();
    v
}

/// Every input that once crashed or hung a reader, replayed.
#[test]
fn regressions_stay_fixed() {
    let dir = scratch();
    for f in regression_files() {
        let bytes = std::fs::read(&f).unwrap();
        let ext = f.extension().unwrap().to_string_lossy().into_owned();
        let r = match ext.as_str() {
            "toml" => {
                let p = dir.path().join("case.toml");
                std::fs::write(&p, &bytes).unwrap();
                load_checked(&p, &["case.toml", "meshes/"], None)
            }
            "stl" => {
                assert!(std::panic::catch_unwind(|| read_stl_bytes(&bytes).map(|_| ())).is_ok());
                std::fs::write(dir.path().join("case.toml"), mesh_case()).unwrap();
                std::fs::write(dir.path().join("fuzz.stl"), &bytes).unwrap();
                load_checked(
                    &dir.path().join("case.toml"),
                    &["case.toml"],
                    Some(("wall[0]", "fuzz.stl")),
                )
            }
            _ => {
                std::fs::write(dir.path().join("case.toml"), PACKING_CASE).unwrap();
                std::fs::write(dir.path().join("pack.csv"), &bytes).unwrap();
                load_checked(
                    &dir.path().join("case.toml"),
                    &["case.toml"],
                    Some(("particles[0]", "pack.csv")),
                )
            }
        };
        if let Err(e) = r {
            panic!("{}: {e}", f.display());
        }
    }
}

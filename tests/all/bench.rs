//! `demx bench` on the real engines (issue 21): every engine is timed on its timing inputs —
//! the full inputs' physics without the outputs demx reads back — and the bench checks that
//! each ran every step, says what each computed in its timed loop and gives each run's peak
//! resident set.
//!
//! - The timing decks end where the full decks do: LIGGGHTS' and LAMMPS' final dump (written
//!   after the timed run) is, bit for bit, the full deck's last frame, so the outputs left out
//!   (`store_force`, a mesh's stress module, `contacts`, the loads, the dumps) were outputs only.
//! - `demx bench --steps 50` on two small cases (LIGGGHTS' and YADE's contact rules with a
//!   moving gate removed halfway and a tilted plane, both meshes in LIGGGHTS; and LAMMPS' rules
//!   in a plain box) gives every engine that can express a case a figure, its outputs and its
//!   memory, in about 5 s.

use std::path::Path;
use std::process::Command;

use demx::case::Case;
use demx::engine::external::{self, Translator};
use demx::engine::liggghts::reader::for_each_frame;
use demx::engine::{lammps, liggghts};
use demx::run_folder::RunFolder;

use crate::common;

/// Eight glass spheres r = 2 mm in a 24 mm box, stacked two high on a steel floor, each pressed
/// 10 µm into what is under it and sliding (so that contacts load, stick and slip from the first
/// step), linear law (e = 0.5, μ = 0.5), Δt = 4e-6 s, 50 steps; `rules` the contact rules,
/// `walls` more walls.
fn case(rules: &str, walls: &str) -> String {
    let mut spheres = Vec::new();
    for (k, (x, y, z)) in [0.006, 0.018]
        .iter()
        .flat_map(|&x| [0.006, 0.018].map(move |y| (x, y)))
        .flat_map(|(x, y)| [0.00199, 0.00598].map(move |z| (x, y, z)))
        .enumerate()
    {
        spheres.push(format!(
            "{{ id = {}, radius = 0.002, position = [{x}, {y}, {z}], velocity = [0.1, 0.05, -0.2] }}",
            k + 1
        ));
    }
    let plane = |name: &str, point: &str, normal: &str| {
        format!(
            "[[wall]]\nname = \"{name}\"\nmaterial = \"steel\"\nshape = {{ type = \"plane\", point = {point}, normal = {normal} }}\n"
        )
    };
    format!(
        r#"version = 1
name = "bench_box"
[simulation]
duration = 2.0e-4
dt = 4.0e-6
gravity = [0.0, 0.0, -9.81]
skin = 0.0004
[contact]
law = "linear"
{rules}
attraction = false
[[material]]
name = "glass"
density = 2500.0
[[material]]
name = "steel"
density = 7800.0
[[interaction]]
materials = ["glass", "glass"]
friction = 0.5
kn = 1.0e4
restitution = 0.5
[[interaction]]
materials = ["glass", "steel"]
friction = 0.5
kn = 1.0e4
restitution = 0.5
[[particles]]
kind = "list"
material = "glass"
spheres = [{}]
[output]
vtk = false
hdf5 = false
series_interval = 1.0e-4
{}{}{}{}{}{walls}"#,
        spheres.join(", "),
        plane("floor", "[0.0, 0.0, 0.0]", "[0.0, 0.0, 1.0]"),
        plane("x0", "[0.0, 0.0, 0.0]", "[1.0, 0.0, 0.0]"),
        plane("x1", "[0.024, 0.0, 0.0]", "[-1.0, 0.0, 0.0]"),
        plane("y0", "[0.0, 0.0, 0.0]", "[0.0, 1.0, 0.0]"),
        plane("y1", "[0.0, 0.024, 0.0]", "[0.0, -1.0, 0.0]"),
    )
}

/// LIGGGHTS' (and YADE's) contact rules, with a gate across the box that the spheres at
/// x = 18 mm press 10 µm into, drawn back at 1 mm/s (so a mesh in LIGGGHTS' deck, with its
/// stress module in the full deck only) and removed at step 26, and a tilted plane above the
/// spheres (a mesh too, which the remaining `wall/gran` fix keeps).
fn liggghts_case() -> String {
    case(
        "coulomb_limit = \"spring\"\nlever_arm = \"overlap_midpoint\"",
        "[[wall]]\nname = \"gate\"\nmaterial = \"steel\"\nshape = { type = \"plane\", point = [0.01999, 0.0, 0.0], normal = [-1.0, 0.0, 0.0] }\nmotion = { kind = \"translate\", velocity = [0.001, 0.0, 0.0] }\nremove_at = 1.0e-4\n\
         [[wall]]\nname = \"lid\"\nmaterial = \"steel\"\nshape = { type = \"plane\", point = [0.0, 0.0, 0.03], normal = [0.0, -0.6, -0.8] }\n",
    )
}

/// LAMMPS' contact rules in the plain box.
fn lammps_case() -> String {
    case(
        "coulomb_limit = \"total_less_dashpot\"\nlever_arm = \"midpoint_torque\"\nwall_lever_arm = \"radius\"",
        "",
    )
}

/// The last frame of a dump file.
fn last_frame(path: &Path) -> Vec<Vec<f64>> {
    let mut last = None;
    for_each_frame(path, |f| {
        last = Some((f.step, f.rows));
        Ok(())
    })
    .unwrap();
    let (step, rows) = last.expect("a frame");
    assert_eq!(step, 50, "{}", path.display());
    rows
}

/// Runs `case` in `t` with its full inputs and with its timing inputs; the full run's last
/// frame and the timing run's final dump.
fn full_and_timing<T: Translator<Runner = liggghts::Runner, Finished = liggghts::Finished>>(
    t: &T,
    toml: &str,
    runner: &liggghts::Runner,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    std::env::set_var("DEMX_QUIET", "1");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, toml).unwrap();
    let case = Case::load(&path).unwrap();
    let full = RunFolder::create(&dir.path().join("full"), true).unwrap();
    match external::run(t, &case, &full, runner).unwrap() {
        external::Outcome::Ran(..) => {}
        external::Outcome::Unsupported(u) => panic!("{u:?}"),
    }
    let timing = RunFolder::create(&dir.path().join("timing"), true).unwrap();
    let finished = external::time(t, &case, &timing, runner).unwrap();
    assert_eq!((finished.loop_steps, finished.atoms), (Some(50), Some(8)));
    let sub = T::SUBDIR;
    let full_dump = dir.path().join("full").join(sub).join("particles.dump");
    let final_dump = dir.path().join("timing").join(sub).join("final.dump");
    (last_frame(&full_dump), last_frame(&final_dump))
}

#[test]
fn the_timing_decks_end_in_the_full_decks_final_state() {
    if !crate::liggghts_common::liggghts_or_skip() {
        return;
    }
    let (full, timing) = full_and_timing(
        &liggghts::Liggghts,
        &liggghts_case(),
        &liggghts::Runner::default(),
    );
    assert_eq!(full.len(), 8);
    assert_eq!(timing, full, "LIGGGHTS' timing deck ends elsewhere");
    if !crate::lammps_impacts::lammps_or_skip() {
        return;
    }
    let (full, timing) = full_and_timing(&lammps::Lammps, &lammps_case(), &lammps::runner());
    assert_eq!(timing, full, "LAMMPS' timing deck ends elsewhere");
}

#[test]
fn demx_bench_times_every_engine_on_its_timing_inputs() {
    let engines = [
        ("liggghts", liggghts::runner::available()),
        ("yade", demx::engine::yade::runner::available()),
        ("lammps", lammps::available()),
    ];
    if let Some((missing, _)) = engines.iter().find(|(_, there)| !there) {
        common::engine_missing(missing);
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.toml"), dir.path().join("b.toml"));
    std::fs::write(&a, liggghts_case()).unwrap();
    std::fs::write(&b, lammps_case().replace("bench_box", "bench_box_lammps")).unwrap();
    let out = dir.path().join("bench");
    let run = Command::new(env!("CARGO_BIN_EXE_demx"))
        .arg("bench")
        .args([&a, &b])
        .args(["--steps", "50", "--repeat", "2", "--out"])
        .arg(&out)
        .env("DEMX_QUIET", "1")
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("bench.json")).unwrap()).unwrap();
    let timings = json["timings"].as_array().unwrap();
    // Two rounds, the second in the first's run folders.
    assert_eq!(timings.len(), 28);
    // Who runs which case: LAMMPS refuses LIGGGHTS' rules, LIGGGHTS and YADE LAMMPS'.
    let runs = |case: &str, engine: &str| match case {
        "bench_box" => engine != "lammps",
        _ => matches!(engine, "native" | "lammps"),
    };
    for t in timings {
        let (case, engine) = (t["case"].as_str().unwrap(), t["engine"].as_str().unwrap());
        let what = format!("{case} {engine} {}: {t}", t["parallel"]);
        if !runs(case, engine) {
            assert!(t["particle_steps_per_s"].is_null(), "{what}");
            assert!(
                t["note"].as_str().unwrap().contains("cannot express"),
                "{what}"
            );
            continue;
        }
        assert_eq!(t["note"], "", "{what}");
        assert!(t["particle_steps_per_s"].as_f64().unwrap() > 0.0, "{what}");
        let outputs = t["outputs"].as_str().unwrap();
        assert!(
            outputs.contains("every 5 steps") || outputs.starts_with("guards"),
            "{what}"
        );
        // A run's processes hold at least a few MB; mpirun adds a process per rank.
        let memory = &t["memory"];
        assert!(t["peak_rss_mb"].as_f64().unwrap() > 2.0, "{what}");
        let bytes = |key: &str| memory[key].as_u64().unwrap();
        assert!(bytes("total_bytes") >= bytes("largest_bytes"), "{what}");
        if engine != "native" && t["parallel"] == 2 {
            assert!(memory["processes"].as_u64().unwrap() >= 3, "{what}");
        }
    }
    let md = std::fs::read_to_string(out.join("bench.md")).unwrap();
    assert!(md.contains("| computed in the timed loop | peak RSS MB | RSS bytes/particle |"));
    assert!(md.contains("\nPeak RSS: "));
}

/// `--layers`: a bed of 600 spheres built of two layers of 300, the layer settled, stacked and
/// the stack settled again, 20 steps in native and LIGGGHTS (`--exclude` leaves YADE's and
/// LAMMPS' rows out): the timed packing holds both copies (each sphere's id one of the layer's
/// or that plus the layer's largest), the stack stands about twice as high as the layer, and
/// both engines run it (native's timing process taking each copy's material from the layer).
/// Layers that cannot share the count equally, or a case whose count `--particles` does not set,
/// are refused, naming the option.
#[test]
fn demx_bench_builds_a_deep_bed_of_settled_layers() {
    if !liggghts::runner::available() {
        common::engine_missing("liggghts");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let bench = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_demx"))
            .arg("bench")
            .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/dense-bed/bed.toml"))
            .args(args)
            .arg("--out")
            .arg(&out)
            .env("DEMX_QUIET", "1")
            .output()
            .unwrap()
    };
    let bad = bench(&["--particles", "601", "--layers", "2", "--native-only"]);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("--layers") && err.contains("601"), "{err}");
    // A case whose count --particles does not set (the mill's charge, a fill fraction of its
    // drum) is refused too.
    let mill = Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/cases/mill_quick.toml");
    let bad = Command::new(env!("CARGO_BIN_EXE_demx"))
        .arg("bench")
        .arg(&mill)
        .args([
            "--particles",
            "600",
            "--layers",
            "2",
            "--native-only",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("--layers") && err.contains("keeps its own 448 spheres"),
        "{err}"
    );
    let run = bench(&[
        "--particles",
        "600",
        "--layers",
        "2",
        "--steps",
        "20",
        "--exclude",
        "yade",
        "--exclude",
        "lammps",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let read = |p: &Path| demx::io::packing::read_packing(p).unwrap();
    let layer = read(&out.join("dense_bed/settle/packing.csv"));
    let stack = read(&out.join("dense_bed/packing.csv"));
    assert_eq!((layer.len(), stack.len()), (300, 600));
    let span = layer.iter().map(|s| s.id).max().unwrap();
    let mut ids: Vec<u64> = stack.iter().map(|s| s.id).collect();
    ids.sort_unstable();
    let mut want: Vec<u64> = layer.iter().flat_map(|s| [s.id, s.id + span]).collect();
    want.sort_unstable();
    assert_eq!(ids, want);
    let top = |p: &[demx::particles::InitialSphere]| {
        p.iter()
            .map(|s| s.position[2] + s.radius)
            .fold(0.0, f64::max)
    };
    let ratio = top(&stack) / top(&layer);
    assert!(
        (1.7..2.1).contains(&ratio),
        "the stack is {ratio} layers high"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("bench.json")).unwrap()).unwrap();
    let timings = json["timings"].as_array().unwrap();
    let engines: Vec<_> = timings
        .iter()
        .map(|t| t["engine"].as_str().unwrap())
        .collect();
    assert_eq!(engines, ["native", "native", "liggghts", "liggghts"]);
    for t in timings {
        assert_eq!(t["particles"], 600);
        assert!(t["particle_steps_per_s"].as_f64().unwrap() > 0.0, "{t}");
    }
}

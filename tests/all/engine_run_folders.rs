//! Issue 22: a LIGGGHTS, YADE or LAMMPS run folder holds the same `series/`, `snapshots/`, `vtk/` and
//! `walls/` as a native one (docs/run-folder.md), written by the same writers from the trajectory
//! read back. The impact on a plane with a snapshot every 2e-4 s runs in each engine; each
//! folder is read with the same checks — the PVD's frames, each VTU's particles, each HDF5
//! snapshot by the reader native's tests use — and must list the frames native lists, at the
//! same times; with `output.vtk = false` no VTK is written, as natively.

use std::path::Path;

use demx::io::snapshot::read_snapshot;

/// The case: one sphere dropped on a plane, a snapshot every 2e-4 s over 2e-3 s.
fn case(vtk: bool) -> String {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/cases/impact_plane_clipped.toml"),
    )
    .unwrap();
    format!("{text}\n[output]\nsnapshot_interval = 2.0e-4\nvtk = {vtk}\n")
}

/// The value of `name="…"` in an XML tag's text.
fn attr<'a>(tag: &'a str, name: &str) -> &'a str {
    let key = format!("{name}=\"");
    let start = tag
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {tag}"))
        + key.len();
    &tag[start..start + tag[start..].find('"').unwrap()]
}

/// What a run folder holds, checked the same way whatever the engine: (time, particle count) of
/// every frame of `vtk/particles.pvd` (empty without VTK), the HDF5 snapshots' (time, count),
/// and the series' header.
struct Contents {
    vtk: Vec<(f64, usize)>,
    snapshots: Vec<(f64, usize)>,
    energy_header: String,
}

fn contents(run: &Path) -> Contents {
    let mut vtk = Vec::new();
    let pvd = run.join("vtk/particles.pvd");
    if let Ok(xml) = std::fs::read_to_string(&pvd) {
        for tag in xml.split("<DataSet").skip(1) {
            let time: f64 = attr(tag, "timestep").parse().unwrap();
            let vtu = std::fs::read_to_string(run.join("vtk").join(attr(tag, "file"))).unwrap();
            assert!(vtu.contains("type=\"UnstructuredGrid\""));
            assert!(vtu.trim_end().ends_with("</VTKFile>"), "a VTU cut short");
            vtk.push((time, attr(&vtu, "NumberOfPoints").parse().unwrap()));
        }
        assert!(
            run.join("vtk/walls.pvd").is_file(),
            "the plane's VTK is missing"
        );
    } else {
        assert!(!run.join("vtk").exists(), "VTK written though vtk = false");
    }
    let mut files: Vec<_> = std::fs::read_dir(run.join("snapshots"))
        .unwrap()
        .map(|f| f.unwrap().path())
        .collect();
    files.sort();
    let snapshots = files
        .iter()
        .map(|f| {
            let frame = read_snapshot(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            (frame.time, frame.len())
        })
        .collect();
    let energy = std::fs::read_to_string(run.join("series/energy.csv")).unwrap();
    assert!(energy.lines().count() > 10, "series/energy.csv has no rows");
    assert!(run.join("series/probes.csv").is_file());
    assert!(run.join("series/walls.csv").is_file());
    assert!(run.join("walls/floor.stl").is_file());
    Contents {
        vtk,
        snapshots,
        energy_header: energy.lines().next().unwrap().to_string(),
    }
}

/// `engine`'s folder against native's: the same frames at the same times, the same columns.
fn same_as_native(engine: &str, native: &Contents, other: &Contents) {
    let times = |v: &[(f64, usize)]| -> Vec<(String, usize)> {
        v.iter().map(|(t, n)| (format!("{t:.9e}"), *n)).collect()
    };
    assert_eq!(
        times(&other.vtk),
        times(&native.vtk),
        "{engine}: VTK frames"
    );
    assert_eq!(
        times(&other.snapshots),
        times(&native.snapshots),
        "{engine}: HDF5 snapshots"
    );
    assert_eq!(
        other.energy_header, native.energy_header,
        "{engine}: columns"
    );
}

#[test]
fn external_run_folders_have_the_native_outputs() {
    let native_on = contents(
        &crate::common::run_toml(&case(true), 1)
            .dir
            .path()
            .join("run"),
    );
    // A frame every 2e-4 s of the 2e-3 s run, and the last.
    assert!(
        native_on.vtk.len() >= 10,
        "native: {} frames",
        native_on.vtk.len()
    );
    assert_eq!(native_on.snapshots.len(), native_on.vtk.len());
    let native_off = contents(
        &crate::common::run_toml(&case(false), 1)
            .dir
            .path()
            .join("run"),
    );
    assert!(native_off.vtk.is_empty());
    if crate::liggghts_common::liggghts_or_skip() {
        for (vtk, native) in [(true, &native_on), (false, &native_off)] {
            let run = crate::liggghts_common::run_liggghts(&case(vtk), &[]);
            same_as_native("liggghts", native, &contents(&run.dir.path().join("run")));
        }
    }
    if crate::yade_common::yade_or_skip() {
        let run = crate::yade_common::run_yade(&case(true), &[]);
        same_as_native("yade", &native_on, &contents(&run.dir.path().join("run")));
    }
    if crate::lammps_impacts::lammps_or_skip() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("case.toml");
        std::fs::write(&path, case(true)).unwrap();
        let case = demx::case::Case::load(&path).unwrap();
        let folder = demx::run_folder::RunFolder::create(&dir.path().join("run"), true).unwrap();
        demx::engine::lammps::run(&case, &folder, &demx::engine::lammps::runner())
            .unwrap_or_else(|e| panic!("LAMMPS run failed: {e}"));
        drop(folder);
        same_as_native("lammps", &native_on, &contents(&dir.path().join("run")));
    }
}

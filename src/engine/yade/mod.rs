//! The YADE 2023.02 engine: write an equivalent script and its data ([`script`]), run Debian's
//! `yade` on it ([`runner`]), read its CSV output back into the common trajectory ([`reader`]).
//!
//! What the script says, and why (docs/engines.md has the measurements behind it):
//!
//! - linear law → `ViscElMat` with explicit `kn`, `ks`, `cn`, `cs` (never the tc/en mode, which
//!   gives a wall the sphere's mass), per-material values solved so that YADE's series
//!   combination x₁x₂/(x₁+x₂) gives each pair's resolved value (2× for equal materials), and
//!   `frictionAngle` = atan(μ) (never YADE's default 0.5 rad);
//! - Hertz law → `FrictMat` + `Ip2_FrictMat_FrictMat_MindlinPhys` + `Law2_ScGeom_MindlinPhys_Mindlin`,
//!   the particles' E and ν as given, the walls' E and ν solved so that YADE's facet contact
//!   radius 2r/3 still gives native's stiffness (R* = r), and per-pair `betan = betas = −√(5/6)β`
//!   for LIGGGHTS' damping ([`materials`]);
//! - YADE always clips the normal force at zero: a case with `attraction = true` is refused as
//!   not comparable, with the reason (`demx gen --update` writes it to `NOT_COMPARABLE.txt`);
//! - both laws cap the shear spring alone (LIGGGHTS' rule) and facets put the contact point at
//!   r − δ/2: a case asking for `coulomb_limit = "total"` or `lever_arm = "radius"` is refused.
//!   Planes therefore become one large facet (not `utils.wall`, whose lever arm is r − δ and whose
//!   Hertz radius r/2 a wall modulus can compensate only up to 2.41× the particles' E/(1−ν²),
//!   against 4.45× for a facet's 2r/3; and not two triangles, whose shared diagonal YADE would
//!   count twice); meshes and cylinders become
//!   facets from the STL demx writes, moved by `TranslationEngine` / `RotationEngine`;
//! - the Euler integrator is not written (refused);
//! - a wall with `remove_at` is built only if it is there at the first step, and erased between
//!   two steps as native drops it;
//! - `NewtonIntegrator(damping=0)`, the case's gravity and fixed `O.dt`; the initial velocities
//!   are shifted by −g Δt/2 because YADE's leapfrog takes them as v(−Δt/2);
//! - recording by a `PyRunner` before `NewtonIntegrator` (see [`script`]'s header text for why it
//!   is not first), full-precision CSV.
//!
//! A run goes into `RUN/yade/` (script, data, STL, CSV, `yade.log`); the trajectory feeds the
//! same metrics as a native run, and `metrics.json` lists the script's caveats.

pub mod materials;
pub mod reader;
pub mod runner;
pub mod script;

use crate::case::Case;
use crate::error::{Error, Result};
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;

pub use runner::{Finished, Runner};

/// The folder inside the run folder that holds YADE's files.
pub const SUBDIR: &str = "yade";

/// The file that stands for a script the generator refuses to write (the reason).
pub const NOT_COMPARABLE: &str = "NOT_COMPARABLE.txt";

/// Generates the script of `case` into `dir` (for `demx gen yade`).
pub fn generate(case: &Case, dir: &std::path::Path) -> Result<script::Script> {
    let s = script::generate(case)?;
    s.write_to(dir)?;
    Ok(s)
}

/// What a YADE run reports (the runner's numbers and the script's caveats).
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunReport {
    /// The process.
    #[serde(flatten)]
    pub finished: Finished,
    /// Where the comparison with the other engines needs care.
    pub caveats: Vec<String>,
    /// Why this run is not comparable with the other engines (empty: it is).
    pub not_comparable: Vec<String>,
    /// Per wall, the spheres YADE gave more than one contact with one surface.
    pub doubled_contacts: Vec<reader::DoubledContacts>,
}

/// Runs a case in YADE: settles its particles natively first when the case asks, writes the
/// script into `RUN/yade/`, runs it and reads the trajectory back.
pub fn run(case: &Case, folder: &RunFolder, runner: &Runner) -> Result<(Trajectory, RunReport)> {
    folder.write("case.toml", case.source.as_bytes())?;
    let mut case = crate::engine::native::settle(case, folder)?;
    case.settle = None;
    let dir = folder.dir.join(SUBDIR);
    let s = generate(&case, &dir)?;
    folder.log(&format!(
        "YADE: {} steps of {:e} s, script {}",
        case.steps,
        case.dt,
        dir.join(script::SCRIPT).display()
    ));
    for c in &s.caveats {
        folder.log(&format!("caveat: {c}"));
    }
    for c in &s.not_comparable {
        folder.log(&format!("not comparable: {c}"));
    }
    // Outputs of an earlier run in this folder must not pass for this run's, should YADE end
    // without writing its own.
    for f in [
        script::PARTICLES,
        script::PROBES,
        script::CONTACTS,
        script::WALLS,
    ] {
        crate::engine::process::remove_stale(&dir.join(f))?;
    }
    let heartbeat = crate::engine::process::Heartbeat {
        engine: "YADE",
        log: dir.join(runner::LOG),
        step_of: runner::step_of,
        steps: case.steps,
        folder,
        every: crate::engine::process::BEAT,
    };
    let finished = runner.run(&dir, script::SCRIPT, script::DONE, Some(&heartbeat))?;
    folder.log(&format!(
        "YADE finished in {:.2} s ({})",
        finished.wall_time_s,
        finished
            .realtime_s
            .map_or("no O.realtime reported".to_string(), |t| format!(
                "O.realtime {t:.3} s"
            ))
    ));
    let (traj, doubled_contacts) = reader::read_all(&case, &s.layout, &dir).map_err(|e| {
        let log = dir.join(runner::LOG);
        Error::Run(format!(
            "YADE ended without an error, but its output cannot be read: {}; last lines of \
             {}:\n{}",
            crate::engine::process::reason(&e),
            log.display(),
            crate::engine::process::tail(&log, 20)
        ))
    })?;
    // The same series, snapshots and VTK files as a native run folder, from what was read.
    crate::engine::outputs::write_trajectory(&case, folder, &traj)?;
    let mut not_comparable = s.not_comparable;
    // Measured, not predicted: whatever the geometry, a run in which YADE touched one surface
    // twice is not scored.
    for reason in doubled_contacts
        .iter()
        .filter_map(reader::DoubledContacts::reason)
    {
        folder.log(&format!("not comparable: {reason}"));
        not_comparable.push(reason);
    }
    Ok((
        traj,
        RunReport {
            finished,
            caveats: s.caveats,
            not_comparable,
            doubled_contacts,
        },
    ))
}

/// The files `demx gen` writes for the case file `path` into `yade_scripts/NAME/`: the script's
/// files, or [`NOT_COMPARABLE`] with the reason when YADE cannot express the case.
pub fn expected_inputs(path: &std::path::Path) -> Result<Vec<(String, Vec<u8>)>> {
    let case = Case::load(path)?;
    Ok(match script::generate(&case) {
        Ok(s) if s.not_comparable.is_empty() => s.files,
        // YADE runs it, but the comparison is void: the script and the reason.
        Ok(s) => {
            let mut files = s.files;
            let reason: String = s
                .not_comparable
                .iter()
                .map(|r| format!("not comparable: {r}\n"))
                .collect();
            files.push((NOT_COMPARABLE.to_string(), reason.into_bytes()));
            files
        }
        Err(Error::Input { key, message, .. }) => vec![(
            NOT_COMPARABLE.to_string(),
            format!("not comparable: {key}: {message}\n").into_bytes(),
        )],
        Err(e) => return Err(e),
    })
}

fn case_files(cases: &std::path::Path) -> Result<Vec<std::path::PathBuf>> {
    let mut tomls: Vec<_> = std::fs::read_dir(cases)
        .map_err(|e| Error::io(cases, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    tomls.sort();
    Ok(tomls)
}

/// Writes `scripts/NAME/` for every `cases/NAME.toml` (what `demx gen --check` expects).
pub fn write_inputs(cases: &std::path::Path, scripts: &std::path::Path) -> Result<()> {
    for t in case_files(cases)? {
        let dir = scripts.join(t.file_stem().unwrap_or_default());
        let files = expected_inputs(&t)?;
        if dir.exists() {
            std::fs::remove_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        }
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        for (f, bytes) in files {
            let p = dir.join(f);
            std::fs::write(&p, bytes).map_err(|e| Error::io(&p, e))?;
        }
    }
    Ok(())
}

/// Compares `scripts/NAME/` with what the generator writes for every `cases/NAME.toml`; one
/// line per difference (empty: all match).
pub fn check_inputs(cases: &std::path::Path, scripts: &std::path::Path) -> Result<Vec<String>> {
    let mut diffs = Vec::new();
    for t in &case_files(cases)? {
        let name = t
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        let dir = scripts.join(&name);
        let files = expected_inputs(t)?;
        for (f, bytes) in &files {
            match std::fs::read(dir.join(f)) {
                Ok(b) if &b == bytes => {}
                Ok(_) => diffs.push(format!("{name}/{f}: differs")),
                Err(_) => diffs.push(format!("{name}/{f}: missing")),
            }
        }
        if let Ok(rd) = std::fs::read_dir(&dir) {
            for e in rd.flatten() {
                let f = e.file_name().to_string_lossy().to_string();
                if !files.iter().any(|(n, _)| *n == f) {
                    diffs.push(format!("{name}/{f}: not written by the generator"));
                }
            }
        }
    }
    Ok(diffs)
}

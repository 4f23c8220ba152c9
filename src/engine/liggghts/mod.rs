//! The LIGGGHTS 3.8 engine: write an equivalent deck ([`deck`]), run Debian's `liggghts` on it
//! ([`runner`]), read its dumps back into the common trajectory ([`reader`]).
//!
//! What the deck says, and why (docs/engines.md has the measurements behind it):
//!
//! - linear law → `model hooke/stiffness tangential history absolute_damping on`, with per type
//!   pair `kn`, `kt`, `gamman_abs`, `gammat_abs` taken from the resolved pair table (LIGGGHTS:
//!   F_n = k_n δ − γ_n v_n, F_t = −k_t ξ − γ_t v_t while sticking);
//! - Hertz law → `model hertz tangential history` with per-type `youngsModulus`,
//!   `poissonsRatio` and per-pair `coefficientRestitution` (LIGGGHTS derives E*, G*, β itself
//!   with the same formulas as `physics::conversions`);
//! - `limitForce on` when the case forbids attraction;
//! - the Coulomb limit on the spring alone and the contact point at r − δ/2 are LIGGGHTS' only
//!   rules: a case asking for anything else is refused, as is the Euler integrator;
//! - axis-aligned fixed planes and cylinders → `wall/gran … primitive`; everything else → an STL
//!   demx writes (`mesh/surface`, `move/mesh linear|rotate`).
//!
//! A run goes into `RUN/liggghts/` (deck, data, STL, dumps, `liggghts.log`); the trajectory
//! feeds the same metrics as a native run.

pub mod deck;
pub mod reader;
pub mod runner;

use crate::case::Case;
use crate::error::Result;
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;

pub use runner::{Finished, Runner};

/// The folder inside the run folder that holds LIGGGHTS' files.
pub const SUBDIR: &str = "liggghts";

/// Generates the deck of `case` into `dir` (for `demx gen liggghts`).
pub fn generate(case: &Case, dir: &std::path::Path) -> Result<deck::Deck> {
    let d = deck::generate(case)?;
    d.write_to(dir)?;
    Ok(d)
}

/// Runs a case in LIGGGHTS: settles its particles natively first when the case asks (so both
/// engines start from the same packing), writes the deck into `RUN/liggghts/`, runs it and reads
/// the trajectory back.
pub fn run(case: &Case, folder: &RunFolder, runner: &Runner) -> Result<(Trajectory, Finished)> {
    folder.write("case.toml", case.source.as_bytes())?;
    let mut case = crate::engine::native::settle(case, folder)?;
    case.settle = None;
    let dir = folder.dir.join(SUBDIR);
    let deck = deck::generate_for(&case, runner.ranks)?;
    deck.write_to(&dir)?;
    folder.log(&format!(
        "LIGGGHTS: {} steps of {:e} s on {} MPI rank(s), deck {}",
        case.steps,
        case.dt,
        runner.ranks.max(1),
        dir.join(deck::DECK).display()
    ));
    // Outputs of an earlier run in this folder must not pass for this run's, should LIGGGHTS
    // end without writing its own.
    for f in [deck::PARTICLE_DUMP, deck::PROBE_DUMP, deck::LOADS] {
        crate::engine::process::remove_stale(&dir.join(f))?;
    }
    let heartbeat = crate::engine::process::Heartbeat {
        engine: "LIGGGHTS",
        log: dir.join(runner::LOG),
        step_of: runner::step_of,
        steps: case.steps,
        folder,
        every: crate::engine::process::BEAT,
    };
    let finished = runner.run(&dir, deck::DECK, Some(&heartbeat))?;
    if let Some(n) = finished.dangerous_builds.filter(|&n| n > 0) {
        folder.log(&format!(
            "warning: LIGGGHTS reports {n} dangerous neighbour-list builds (contacts may have been missed): raise the skin"
        ));
    }
    folder.log(&format!(
        "LIGGGHTS finished in {:.2} s ({})",
        finished.wall_time_s,
        finished
            .loop_time_s
            .map_or("its log gives no loop time".to_string(), |t| format!(
                "loop time {t:.3} s"
            ))
    ));
    let traj = reader::read(&case, &deck.layout, &dir).map_err(|e| {
        let log = dir.join(runner::LOG);
        crate::error::Error::Run(format!(
            "LIGGGHTS ended without an error, but its output cannot be read: {}; last lines of \
             {}:\n{}",
            crate::engine::process::reason(&e),
            log.display(),
            crate::engine::process::tail(&log, 20)
        ))
    })?;
    // The same series, snapshots and VTK files as a native run folder, from what was read.
    crate::engine::outputs::write_trajectory(&case, folder, &traj)?;
    Ok((traj, finished))
}

/// The file that stands for a deck the generator refuses to write (its error message).
pub const UNSUPPORTED: &str = "UNSUPPORTED.txt";

/// The files `demx gen` writes for the case file `path` into `inputs/NAME/` (NAME: the file's
/// stem): the deck's files, or [`UNSUPPORTED`] with the reason when LIGGGHTS cannot express it.
pub fn expected_inputs(path: &std::path::Path) -> Result<Vec<(String, Vec<u8>)>> {
    let case = Case::load(path)?;
    Ok(match deck::generate(&case) {
        Ok(d) => d.files,
        // The reason without the case's path, so the file does not depend on where it is run.
        Err(crate::error::Error::Input { key, message, .. }) => {
            vec![(
                UNSUPPORTED.to_string(),
                format!("{key}: {message}\n").into_bytes(),
            )]
        }
        Err(e) => return Err(e),
    })
}

/// Writes `inputs/NAME/` for every `cases/NAME.toml` (what `demx gen --check` expects).
pub fn write_inputs(cases: &std::path::Path, inputs: &std::path::Path) -> Result<()> {
    for t in case_files(cases)? {
        let dir = inputs.join(t.file_stem().unwrap_or_default());
        let files = expected_inputs(&t)?;
        // Start the case's folder afresh, so no stale file of an earlier deck stays behind.
        if dir.exists() {
            std::fs::remove_dir_all(&dir).map_err(|e| crate::error::Error::io(&dir, e))?;
        }
        std::fs::create_dir_all(&dir).map_err(|e| crate::error::Error::io(&dir, e))?;
        for (f, bytes) in files {
            let p = dir.join(f);
            std::fs::write(&p, bytes).map_err(|e| crate::error::Error::io(&p, e))?;
        }
    }
    Ok(())
}

fn case_files(cases: &std::path::Path) -> Result<Vec<std::path::PathBuf>> {
    let mut tomls: Vec<_> = std::fs::read_dir(cases)
        .map_err(|e| crate::error::Error::io(cases, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    tomls.sort();
    Ok(tomls)
}

/// Compares `inputs/NAME/` with what the generator writes for every `cases/NAME.toml`; returns
/// one line per difference (empty: all match).
pub fn check_inputs(cases: &std::path::Path, inputs: &std::path::Path) -> Result<Vec<String>> {
    let tomls = case_files(cases)?;
    let mut diffs = Vec::new();
    for t in &tomls {
        let name = t
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        let dir = inputs.join(&name);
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

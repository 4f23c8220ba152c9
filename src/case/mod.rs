//! A case: the one description of a simulation that every engine translates.
//!
//! `Case::load` reads the TOML file ([`schema`]), checks every value with an error that names the
//! file and the key ([`check`]), reads the listed particles, builds the walls (generating the
//! meshes of the parametric shapes for the largest particle), inserts particles ([`insert`]),
//! converts the contact targets into the law's parameters ([`resolve`]) and fixes the time step
//! ([`timestep`]).

pub mod check;
pub mod cost;
pub mod insert;
pub mod resolve;
pub mod schema;
pub mod stack;
pub mod timestep;

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::geometry::walls::{particle_spread, MeshSource, WallBody, WallGeometry};
pub use crate::particles::InitialSphere;
pub use resolve::{PairParams, PairTable};
pub use schema::{Analysis, CaseFile, Integrator, LawKind, Output, Settle};
pub use timestep::TimestepReport;

/// A material after checking.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialModel {
    /// Name.
    pub name: String,
    /// Density, kg/m³.
    pub density: f64,
    /// Young's modulus, Pa (Hertz).
    pub youngs_modulus: Option<f64>,
    /// Poisson's ratio (Hertz).
    pub poisson_ratio: Option<f64>,
}

/// A checked, resolved case, ready for an engine.
#[derive(Clone, Debug)]
pub struct Case {
    /// The case file.
    pub path: PathBuf,
    /// Its text as given (copied into every run folder).
    pub source: String,
    /// The parsed file.
    pub file: CaseFile,
    /// Materials, in file order.
    pub materials: Vec<MaterialModel>,
    /// The initial particles, sorted by id.
    pub spheres: Vec<InitialSphere>,
    /// Settling of inserted particles before the run, if asked for.
    pub settle: Option<Settle>,
    /// Walls, in file order.
    pub walls: Vec<WallBody>,
    /// The contact law.
    pub law: LawKind,
    /// Whether the normal force may turn attractive.
    pub attraction: bool,
    /// Contact parameters for every pair that can touch.
    pub pairs: PairTable,
    /// Time step, s.
    pub dt: f64,
    /// Number of steps.
    pub steps: u64,
    /// The integrator.
    pub integrator: Integrator,
    /// Gravity, m/s².
    pub gravity: [f64; 3],
    /// Verlet skin, m.
    pub skin: f64,
    /// How the time step compares with the collision time.
    pub timestep: TimestepReport,
    /// The run's steps, particle-steps, output bytes and a time estimate.
    pub cost: cost::Cost,
    /// What demx chose while loading, one line each, for the run log and the decks: each
    /// generated wall's tessellation (and a mill's speed), each insertion count computed from a
    /// fill fraction.
    pub notes: Vec<String>,
}

impl Case {
    /// The [`particle_spread`] of the initial particles: the patch over which planes and
    /// cylinders are tessellated, the same for every engine.
    pub fn spread(&self) -> (crate::geometry::Vec3, f64) {
        particle_spread(self.spheres.iter().map(|s| (s.position, s.radius)))
    }

    /// Reads, checks and resolves a case file.
    pub fn load(path: &Path) -> Result<Case> {
        let source = crate::io::limited::read_input(path, "case file")?;
        Case::from_str(path, &source)
    }

    /// Checks and resolves a case given as text; `path` names it in errors and anchors relative
    /// paths.
    pub fn from_str(path: &Path, source: &str) -> Result<Case> {
        let file: CaseFile = toml::from_str(source).map_err(|e| toml_error(path, source, e))?;
        Case::from_file(path, source, file)
    }

    /// Checks and resolves an already parsed case.
    pub fn from_file(path: &Path, source: &str, file: CaseFile) -> Result<Case> {
        let ctx = check::Ctx::new(path);
        check::check_file(&ctx, &file)?;
        let materials = check::materials(&ctx, &file)?;
        let given = insert::given_spheres(&ctx, &file, &materials)?;
        let d = insert::largest_diameter(&ctx, &file, &given)?;
        let walls = check::walls(&ctx, &file, &materials, d)?;
        let (spheres, settle, fills) =
            insert::initial_spheres(&ctx, &file, &walls, &materials, given)?;
        let mut notes: Vec<String> = walls
            .iter()
            .filter_map(|w| match &w.geometry {
                WallGeometry::Mesh {
                    source: MeshSource::Generated { description, .. },
                    ..
                } => Some(format!("wall {}: {description}", w.name)),
                _ => None,
            })
            .collect();
        notes.extend(fills);
        let pairs = resolve::pair_table(&ctx, &file, &materials, &spheres, &walls)?;
        let skin = match file.simulation.skin {
            Some(s) => s,
            None => {
                let dmin = spheres
                    .iter()
                    .map(|s| 2.0 * s.radius)
                    .fold(f64::INFINITY, f64::min);
                if dmin.is_finite() {
                    0.1 * dmin
                } else {
                    0.0
                }
            }
        };
        let timestep = timestep::choose(&ctx, &file, &materials, &spheres, &walls, &pairs)?;
        let dt = timestep.dt;
        let cost = cost::estimate(&ctx, &file, dt, spheres.len(), walls.len())?;
        let steps = cost.steps;
        check::mesh_precision(&ctx, &spheres, &walls)?;
        check::initial_overlaps(&ctx, &file, &spheres, &walls)?;
        check::output(&ctx, &file, &spheres)?;
        Ok(Case {
            path: path.to_path_buf(),
            source: source.to_string(),
            materials,
            spheres,
            settle,
            walls,
            law: file.contact.law,
            attraction: file.contact.attraction,
            pairs,
            dt,
            steps,
            integrator: file.simulation.integrator,
            gravity: file.simulation.gravity,
            skin,
            timestep,
            cost,
            notes,
            file,
        })
    }

    /// The case's name.
    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// The folder the case file is in (relative paths in the case are relative to it).
    pub fn dir(&self) -> PathBuf {
        self.path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."))
    }
}

/// The unit vector against `gravity`, `None` without gravity (or with a non-finite one). For
/// gravity along −z it is exactly (−0, −0, 1), so heights along it are the z coordinates.
pub fn up(gravity: [f64; 3]) -> Option<[f64; 3]> {
    let g = (gravity[0] * gravity[0] + gravity[1] * gravity[1] + gravity[2] * gravity[2]).sqrt();
    (g > 0.0 && g.is_finite()).then(|| gravity.map(|c| -c / g))
}

/// Turns a TOML/serde error into one that names the file, the line and the key.
pub fn toml_error(path: &Path, source: &str, e: toml::de::Error) -> Error {
    let line = e
        .span()
        // 1 + the newlines before the span: `lines().count()` would name the line above when the
        // span starts a line (as it does for a misspelt key).
        .map(|s| {
            source.as_bytes()[..s.start.min(source.len())]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1
        });
    let message = e.message().trim().to_string();
    Error::Parse {
        file: path.to_path_buf(),
        message: match line {
            Some(l) => format!("line {l}: {message}"),
            None => message,
        },
    }
}

//! The case file as written by a user: versioned TOML, SI units, unknown keys rejected.
//!
//! These types mirror the file one to one; `case::validate` checks every value and `case::resolve`
//! turns them into the engine's terms. The reference for every key is docs/case-reference.md.

use serde::{Deserialize, Serialize};

pub use crate::geometry::shapes::Outline;

/// The case-file format this build reads.
pub const CASE_VERSION: u32 = 1;

/// A whole case file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    /// Format version; must equal [`CASE_VERSION`].
    pub version: u32,
    /// A short name for the case: letters, digits, `-`, `_`, `.` (it names files and decks).
    pub name: String,
    /// Free text for the reader.
    #[serde(default)]
    pub description: String,
    /// Time stepping and global settings.
    pub simulation: Simulation,
    /// The contact law and its options.
    pub contact: Contact,
    /// Materials, referenced by name from particles and walls.
    #[serde(rename = "material")]
    pub materials: Vec<Material>,
    /// Contact parameters for each pair of materials that can touch.
    #[serde(rename = "interaction")]
    pub interactions: Vec<Interaction>,
    /// Particle sets.
    #[serde(rename = "particles", default)]
    pub particles: Vec<ParticleSet>,
    /// Walls: planes, cylinders, meshes, and the generated hopper and mill shapes.
    #[serde(rename = "wall", default)]
    pub walls: Vec<Wall>,
    /// What to record and how often.
    #[serde(default)]
    pub output: Output,
    /// What to measure from the run.
    #[serde(default)]
    pub analysis: Option<Analysis>,
    /// The gas phase (native engine only): absent for a dry run.
    #[serde(default)]
    pub gas: Option<Gas>,
}

/// Time stepping and global settings.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// Simulated time, s.
    pub duration: f64,
    /// Fixed time step, s. Give this or `dt_fraction`.
    pub dt: Option<f64>,
    /// Time step as a fraction of the smallest collision time of the case.
    pub dt_fraction: Option<f64>,
    /// Allow a step above t_c/10 (refused otherwise).
    #[serde(default)]
    pub allow_large_dt: bool,
    /// Allow a run above the limits of src/case/cost.rs (particle-steps, output bytes).
    #[serde(default)]
    pub allow_long_run: bool,
    /// The integrator.
    #[serde(default)]
    pub integrator: Integrator,
    /// Gravity, m/s².
    #[serde(default)]
    pub gravity: [f64; 3],
    /// Verlet skin added to the contact distance, m; default 0.1 × the smallest diameter.
    pub skin: Option<f64>,
    /// Largest allowed initial overlap as a fraction of the smaller radius (default 0.01).
    pub max_initial_overlap: Option<f64>,
}

/// Time integration scheme.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Velocity Verlet, as LIGGGHTS' `fix nve/sphere` (second order).
    #[default]
    VelocityVerlet,
    /// The seed's explicit scheme, eqs. 10–12 (symplectic Euler: forces at the step's start, the
    /// new velocity moves the particle; the same positions as velocity Verlet, velocities reported
    /// at the half step).
    Euler,
}

/// Which contact law, and its options.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// `linear` (the seed's spring–dashpot) or `hertz` (Hertz–Mindlin, LIGGGHTS' definitions).
    pub law: LawKind,
    /// Whether the normal force may turn attractive at the end of a contact (the seed's eq. 1 and
    /// LIGGGHTS' default allow it; YADE never does). `false` clips it at zero.
    pub attraction: bool,
    /// What the Coulomb limit caps: `total` (spring and dashpot; the seed, default) or `spring`
    /// (LIGGGHTS 3.8).
    #[serde(default)]
    pub coulomb_limit: crate::physics::contact::CoulombLimit,
    /// The contact point's distance from the centres: `radius` (the seed, default) or
    /// `overlap_midpoint` (r − δ/2, LIGGGHTS).
    #[serde(default)]
    pub lever_arm: crate::physics::contact::LeverArm,
    /// The contact point's distance from the centre in a particle–wall contact, where it differs
    /// from `lever_arm` (LAMMPS' rule: r − δ/2 between particles, r at walls); absent: the
    /// same as `lever_arm`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_lever_arm: Option<crate::physics::contact::LeverArm>,
    /// The Hertz law's tangential model, `{ model = "…" }`: `history` (LIGGGHTS'; the default),
    /// `mindlin_rescale`, `mindlin_rescale_force` or `mindlin_deresiewicz`
    /// (docs/case-reference.md; src/physics/contact/laws.rs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangential: Option<Tangential>,
}

/// The tangential model of a contact law.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct Tangential {
    /// The model's name.
    pub model: crate::physics::contact::TangentialKind,
}

impl Contact {
    /// The tangential model (`history` unless the case names another).
    pub fn tangential_model(&self) -> crate::physics::contact::TangentialKind {
        self.tangential.map(|t| t.model).unwrap_or_default()
    }

    /// The lever arm of a particle–wall contact.
    pub fn wall_lever(&self) -> crate::physics::contact::LeverArm {
        self.wall_lever_arm.unwrap_or(self.lever_arm)
    }
}

/// The contact laws demx implements.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum LawKind {
    /// Linear spring–dashpot with a tangential spring and Coulomb limit (seed eqs. 1–6).
    Linear,
    /// Hertz–Mindlin with LIGGGHTS' `model hertz tangential history` definitions.
    Hertz,
}

/// A material.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name, referenced by particles, walls and interactions.
    pub name: String,
    /// Density, kg/m³ (particles; ignored for walls, which have infinite mass).
    pub density: f64,
    /// Young's modulus, Pa (Hertz law).
    pub youngs_modulus: Option<f64>,
    /// Poisson's ratio (Hertz law).
    pub poisson_ratio: Option<f64>,
}

/// The contact parameters of one pair of materials.
///
/// Linear law: the normal stiffness is `kn` or follows from `collision_time`; the normal damping is
/// `damping_n` (N·s/m) or follows from `restitution`; `kt` or `kt_ratio` × kn (default 2/7);
/// `damping_t` or the same damping ratio as the normal one. Hertz law: `restitution` (with E, ν of
/// the materials). Targets are converted with the reduced mass of the pair (see `reference_radius`).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Interaction {
    /// The two materials.
    #[serde(deserialize_with = "two_names")]
    pub materials: [String; 2],
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Normal stiffness, N/m (linear).
    pub kn: Option<f64>,
    /// Tangential stiffness, N/m (linear).
    pub kt: Option<f64>,
    /// kt / kn (linear; default 2/7).
    pub kt_ratio: Option<f64>,
    /// Normal dashpot coefficient η_n, N·s/m (linear).
    pub damping_n: Option<f64>,
    /// Tangential dashpot coefficient η_t, N·s/m (linear).
    pub damping_t: Option<f64>,
    /// Target coefficient of normal restitution, in (0, 1].
    pub restitution: Option<f64>,
    /// Target collision time, s (linear: sets kn).
    pub collision_time: Option<f64>,
    /// Radius used for the reduced mass when converting targets for polydisperse particles, m.
    pub reference_radius: Option<f64>,
}

/// A set of particles: an explicit list, a file, or an insertion.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ParticleSet {
    /// Particles given one by one.
    List {
        /// Material name.
        material: String,
        /// The spheres.
        spheres: Vec<Sphere>,
    },
    /// Particles from a packing file written by `demx pack` (CSV: id,radius,x,y,z,vx,vy,vz,wx,wy,wz).
    File {
        /// Material name.
        material: String,
        /// Path, relative to the case file.
        path: String,
    },
    /// Particles inserted without overlap in a region from a seed, optionally settled: `count`
    /// of them, or as many as fill `fill_fraction` of the region.
    Insert {
        /// Material name.
        material: String,
        /// Number of particles (give this or `fill_fraction`).
        count: Option<usize>,
        /// The fraction J of the region's volume V (a mill's: the drum less its lifters) that the
        /// settled charge is to fill: N = J·V·φ / v̄, φ = `solid_fraction`, v̄ the mean particle
        /// volume of the radius distribution. Give this or `count`.
        fill_fraction: Option<f64>,
        /// The bulk solid fraction φ of the settled charge that `fill_fraction` assumes (default
        /// 0.6, a random packing of spheres).
        solid_fraction: Option<f64>,
        /// Random seed (same seed, same particles).
        seed: u64,
        /// Radius distribution.
        radius: RadiusDistribution,
        /// Where to put them.
        region: Region,
        /// Initial velocity, m/s.
        #[serde(default)]
        velocity: [f64; 3],
        /// Settle under gravity before the run.
        settle: Option<Settle>,
    },
}

/// One sphere of an explicit list.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Sphere {
    /// Identifier (positive, unique in the case).
    pub id: u64,
    /// Radius, m.
    pub radius: f64,
    /// Centre, m.
    pub position: [f64; 3],
    /// Velocity, m/s.
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Angular velocity, rad/s.
    #[serde(default)]
    pub spin: [f64; 3],
}

/// A radius distribution for insertion.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "distribution", rename_all = "snake_case", deny_unknown_fields)]
pub enum RadiusDistribution {
    /// All the same radius.
    Constant {
        /// Radius, m.
        value: f64,
    },
    /// Uniform between min and max.
    Uniform {
        /// Smallest radius, m.
        min: f64,
        /// Largest radius, m.
        max: f64,
    },
}

/// An insertion region.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Region {
    /// An axis-aligned box.
    Box {
        /// Lower corner, m.
        min: [f64; 3],
        /// Upper corner, m.
        max: [f64; 3],
    },
    /// A cylinder along z.
    Cylinder {
        /// Centre of the bottom disc, m.
        base: [f64; 3],
        /// Radius, m.
        radius: f64,
        /// Height, m.
        height: f64,
    },
    /// The free space of a mill wall: inside its shell and end walls, outside its lifters.
    Mill {
        /// The mill wall's name.
        wall: String,
    },
}

/// Settling of an inserted packing before the run.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Settle {
    /// Stop once the kinetic energy per particle falls below this, J.
    pub kinetic_energy_per_particle: f64,
    /// Give up after this much simulated time, s.
    pub max_time: f64,
    /// Opt-in: stop only once the fastest particle is also slower than this, m/s (a mean
    /// energy lets a few particles still fall onto the bed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_speed: Option<f64>,
    /// Opt-in, with `height_window`: stop only once the bed's top (the 95th percentile of the
    /// particle tops along −g) has also moved by less than this over the last `height_window`, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_change: Option<f64>,
    /// The time over which `height_change` is measured, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_window: Option<f64>,
}

/// A wall: a body of infinite mass.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// Name (letters, digits, `-`, `_`, `.`).
    pub name: String,
    /// Material name.
    pub material: String,
    /// Shape.
    pub shape: WallShape,
    /// Motion (default fixed; a mill's follows from its `critical_fraction`).
    pub motion: Option<Motion>,
    /// Run time at which the wall is removed, s (a gate closing an orifice while the packing
    /// settles: 0 opens it as the run starts). Absent: the wall stays.
    pub remove_at: Option<f64>,
}

/// The shape of a wall.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum WallShape {
    /// An infinite plane; particles live on the side the normal points to.
    Plane {
        /// A point on the plane, m.
        point: [f64; 3],
        /// Normal, towards the particles.
        normal: [f64; 3],
    },
    /// An infinite circular cylinder.
    Cylinder {
        /// A point on the axis, m.
        point: [f64; 3],
        /// Axis direction.
        axis: [f64; 3],
        /// Radius, m.
        radius: f64,
        /// `inner`: particles inside; `outer`: particles outside.
        side: CylinderSide,
    },
    /// A triangle mesh from an STL file (ASCII or binary).
    Mesh {
        /// Path, relative to the case file.
        file: String,
        /// Scale applied to the file's coordinates (e.g. 0.001 for mm).
        #[serde(default = "one")]
        scale: f64,
        /// Translation applied after scaling, m.
        #[serde(default)]
        translate: [f64; 3],
    },
    /// A flat-bottomed bin about +z, open at the top, with an orifice centred in its floor
    /// (generated as a mesh; `geometry::shapes::bin`).
    Bin {
        /// Centre of the floor, m.
        floor: [f64; 3],
        /// The wall's section: `circle` (a cylindrical bin) or `square` (a box, sides along x, y).
        section: Outline,
        /// Diameter or side of the section, m.
        width: f64,
        /// Height of the wall above the floor, m.
        height: f64,
        /// The orifice's outline: `circle` or `square`.
        orifice: Outline,
        /// Diameter or side of the orifice, m.
        orifice_width: f64,
        /// What the bin's surfaces are (default `mesh`; `exact` for a circular section and
        /// orifice only).
        #[serde(default)]
        surfaces: ShapeSurfaces,
    },
    /// A conical funnel about +z, open at both ends (generated; `geometry::shapes::funnel`).
    Funnel {
        /// Centre of the outlet (the bottom), m.
        outlet: [f64; 3],
        /// Outlet diameter, m.
        outlet_diameter: f64,
        /// Half-angle of the cone from the vertical, degrees.
        half_angle_deg: f64,
        /// Height from the outlet to the top, m (give this or `top_diameter`).
        height: Option<f64>,
        /// Diameter at the top, m.
        top_diameter: Option<f64>,
    },
    /// A flat disc or square, e.g. the gate closing an orifice (generated;
    /// `geometry::shapes::plate`): of the orifice's outline and width, centred in it, it gets the
    /// orifice's own polygon.
    Plate {
        /// Centre, m.
        centre: [f64; 3],
        /// Normal, towards the particles.
        normal: [f64; 3],
        /// `circle` or `square`.
        outline: Outline,
        /// Diameter or side, m.
        width: f64,
    },
    /// A drum mill with semicircular lifter bars, turning about its axis at a fraction of the
    /// critical speed ω_c = √(2g/(D − d)), d the largest particle diameter (generated;
    /// `geometry::shapes::mill`). Its motion follows from `critical_fraction`: give no `motion`.
    Mill {
        /// Centre of the drum (on the axis, halfway along), m.
        centre: [f64; 3],
        /// Axis (horizontal; the drum turns right-handed about it). Default +y.
        #[serde(default = "y_axis")]
        axis: [f64; 3],
        /// Inner diameter D of the shell, m.
        diameter: f64,
        /// Length L between the end walls, m.
        length: f64,
        /// Close the drum with two end walls (default true).
        #[serde(default = "yes")]
        end_walls: bool,
        /// Number of lifter bars (default 0).
        #[serde(default)]
        lifters: u32,
        /// Lifter radius r_l, m (needed with lifters).
        lifter_radius: Option<f64>,
        /// The speed as a fraction of critical, > 0.
        critical_fraction: f64,
        /// What the drum's surfaces are (default `mesh`).
        #[serde(default)]
        surfaces: ShapeSurfaces,
    },
}

/// What a generated mill's or bin's surfaces are made of.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ShapeSurfaces {
    /// Triangles (`geometry::shapes`), the walls LIGGGHTS and YADE take.
    #[default]
    Mesh,
    /// Each surface exact (a drum's shell, lifters and end walls; a bin's side wall and floor
    /// with its rim), each a contact of its own: the walls LAMMPS' regions express
    /// (`geometry::surfaces`, docs/case-reference.md).
    Exact,
}

fn one() -> f64 {
    1.0
}

fn y_axis() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

/// Which side of a cylinder the particles are on.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum CylinderSide {
    /// Particles inside (a drum).
    Inner,
    /// Particles outside (a post).
    Outer,
}

/// How a wall moves. Its surface velocity enters every contact on it.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Motion {
    /// Does not move.
    #[default]
    Fixed,
    /// Translates at a constant velocity.
    Translate {
        /// Velocity, m/s.
        velocity: [f64; 3],
    },
    /// Rotates about an axis through `origin` at a constant angular speed.
    Rotate {
        /// A point on the axis, m.
        origin: [f64; 3],
        /// Axis direction (right-hand rule).
        axis: [f64; 3],
        /// Angular speed, rad/s.
        omega: f64,
    },
}

/// What to record.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Simulated time between snapshots (HDF5 and VTK), s; 0 = first and last only.
    #[serde(default)]
    pub snapshot_interval: f64,
    /// Simulated time between rows of the time series, s; 0 = every step.
    #[serde(default)]
    pub series_interval: f64,
    /// Particle ids whose full state is recorded in `series/probes.csv`.
    #[serde(default)]
    pub probes: Vec<u64>,
    /// Write VTK files for ParaView.
    #[serde(default = "yes")]
    pub vtk: bool,
    /// Write HDF5 snapshots.
    #[serde(default = "yes")]
    pub hdf5: bool,
    /// Simulated time between checkpoints of a native run (`checkpoints/`, the newest two
    /// kept), s; 0 = none. `demx run --resume` continues from the newest.
    #[serde(default)]
    pub checkpoint_interval: f64,
}

/// Exactly two material names: serde fills a `[String; 2]` from the first two items of a longer
/// array and ignores the rest, which would hide a pair the user meant.
fn two_names<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<[String; 2], D::Error> {
    let names = Vec::<String>::deserialize(d)?;
    let n = names.len();
    <[String; 2]>::try_from(names).map_err(|_| {
        serde::de::Error::custom(format!(
            "materials must name exactly two materials (a pair), got {n}"
        ))
    })
}

fn yes() -> bool {
    true
}

impl Default for Output {
    fn default() -> Self {
        Output {
            snapshot_interval: 0.0,
            series_interval: 0.0,
            probes: Vec::new(),
            vtk: true,
            hdf5: true,
            checkpoint_interval: 0.0,
        }
    }
}

/// What to measure from a run.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Analysis {
    /// A single impact of `particle` against a wall or another particle.
    Impact {
        /// The impacting particle's id (it must be a probe; demx adds it).
        particle: u64,
        /// The name of the wall it hits, or none when it hits `other`.
        wall: Option<String>,
        /// The other particle's id, for a sphere–sphere impact.
        other: Option<u64>,
    },
}

/// The gas phase (native engine only; `fluid`, docs/gas.md): a volume-averaged
/// incompressible gas on a uniform grid whose z axis points up (gravity must be along −z), with
/// the inlet at the bottom, the outlet (p = 0) at the top and walls on the four sides.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Gas {
    /// Density, kg/m³.
    pub density: f64,
    /// Dynamic viscosity, Pa·s.
    pub viscosity: f64,
    /// The grid's lower corner, m.
    pub origin: [f64; 3],
    /// Cell size along x, y, z, m.
    pub cell_size: [f64; 3],
    /// Cells along x, y, z (z at least 2).
    pub cells: [usize; 3],
    /// The side walls' tangential condition: `free_slip` (default) or `no_slip`.
    #[serde(default)]
    pub walls: WallKind,
    /// The inlet at the bottom.
    pub inlet: GasInlet,
    /// The drag closure: `gidaspow` (default), `di_felice` or `beetstra`.
    #[serde(default)]
    pub drag: Closure,
    /// The voidage: `volume` (default) or `count` (the seed's).
    #[serde(default)]
    pub voidage: Method,
    /// Particle steps per gas advance (default 1); the gas sub-steps within it as its CFL needs.
    pub coupling_interval: Option<u64>,
    /// Courant number of the gas's time step (default 0.5).
    pub cfl: Option<f64>,
    /// Relative residual of the pressure solve (default 1e-8).
    pub pressure_tolerance: Option<f64>,
    /// Iteration limit of the pressure solve (default 2000).
    pub max_iterations: Option<usize>,
    /// The turbulence model: `"laminar"` (default) or
    /// `{ model = "k_epsilon", intensity, length_scale, time_step_fraction }`.
    #[serde(default)]
    pub turbulence: GasTurbulence,
}

/// Which turbulence model the gas has.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum TurbulenceModel {
    /// None: laminar gas (the default).
    #[default]
    Laminar,
    /// The standard k–ε model (`fluid::turbulence`).
    KEpsilon,
}

/// The `[gas] turbulence` key: a model's name, or a table with the model and its inflow
/// (`case::check` says which keys each model needs).
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct GasTurbulence {
    /// The model.
    pub model: TurbulenceModel,
    /// The inflow's turbulence intensity u′/u (k_epsilon).
    pub intensity: Option<f64>,
    /// The inflow's turbulence length scale, m (k_epsilon).
    pub length_scale: Option<f64>,
    /// The largest gas step as a fraction of the turbulence's shortest time scale k/ε
    /// (k_epsilon; default 0.05).
    pub time_step_fraction: Option<f64>,
}

/// The table form of [`GasTurbulence`], with its keys checked.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GasTurbulenceTable {
    model: TurbulenceModel,
    intensity: Option<f64>,
    length_scale: Option<f64>,
    time_step_fraction: Option<f64>,
}

impl<'de> Deserialize<'de> for GasTurbulence {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<GasTurbulence, D::Error> {
        use serde::de::{self, IntoDeserializer};
        struct Either;
        impl<'de> de::Visitor<'de> for Either {
            type Value = GasTurbulence;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "\"laminar\" or a table { model = \"k_epsilon\", intensity, length_scale }",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<GasTurbulence, E> {
                let model = TurbulenceModel::deserialize(v.into_deserializer())?;
                Ok(GasTurbulence {
                    model,
                    ..GasTurbulence::default()
                })
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<GasTurbulence, A::Error> {
                let t =
                    GasTurbulenceTable::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(GasTurbulence {
                    model: t.model,
                    intensity: t.intensity,
                    length_scale: t.length_scale,
                    time_step_fraction: t.time_step_fraction,
                })
            }
        }
        d.deserialize_any(Either)
    }
}

/// The gas inlet: a background superficial velocity (constant or a ramp) and an optional jet.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GasInlet {
    /// Constant superficial velocity upwards, m/s (give this or `ramp`).
    pub velocity: Option<f64>,
    /// A linear ramp of the superficial velocity (give this or `velocity`).
    pub ramp: Option<GasRamp>,
    /// A central jet.
    pub jet: Option<GasJet>,
}

/// U(t) = `from` until `start`, linear to `to` at `end`, `to` after (run time, s; m/s).
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GasRamp {
    /// Start of the ramp, s.
    pub start: f64,
    /// End of the ramp, s.
    pub end: f64,
    /// Velocity before it, m/s.
    pub from: f64,
    /// Velocity after it, m/s.
    pub to: f64,
}

/// A rectangular jet centred on the bottom face: the inlet faces whose centres lie within it get
/// its velocity instead of the background's.
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GasJet {
    /// Width along x and y, m (covering at least one face's centre).
    pub width: [f64; 2],
    /// Superficial velocity upwards, m/s.
    pub velocity: f64,
}

// The gas phase's options, named here as the case spells them; `crate::fluid` implements them.

/// The tangential condition on the side walls.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum WallKind {
    /// No shear stress (the default: a thin bed's front and back walls then take no momentum).
    #[default]
    FreeSlip,
    /// Zero velocity at the wall.
    NoSlip,
}

/// A named drag closure.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Closure {
    /// Gidaspow (1994, *Multiphase Flow and Fluidization*, §5.4): Ergun (1952) for ε ≤ 0.8, Wen &
    /// Yu (1966) above, with the Schiller & Naumann (1933) single-sphere drag coefficient.
    #[default]
    Gidaspow,
    /// Di Felice (1994, Int. J. Multiphase Flow 20, 153): Dallavalle's C_d times ε^(2−χ).
    DiFelice,
    /// Beetstra, van der Hoef & Kuipers (2007, AIChE J. 53, 489), from lattice-Boltzmann
    /// simulations of random arrays, as unresolved CFD–DEM codes use it (F = 3πμdε F_B(ε, Re)).
    Beetstra,
}

/// How the particles' volume is assigned to cells.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Each cell gets the part of each sphere's volume inside it (default).
    #[default]
    Volume,
    /// Each sphere's volume goes to the cell of its centre (the seed's method).
    Count,
}

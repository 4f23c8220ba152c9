//! Checks of every value in a case file, each failing with the file, the key and what was expected.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use super::schema::{
    Analysis, CaseFile, CylinderSide, LawKind, Motion, ShapeSurfaces, Wall, WallShape, CASE_VERSION,
};
use super::{InitialSphere, MaterialModel};
use crate::error::{Error, Result};
use crate::geometry::shapes::{Bin, Funnel, Mill, Plate, Shape, ShapeError};
use crate::geometry::walls::{MeshSource, WallBody, WallGeometry, WallMotion};
use crate::geometry::Vec3;

/// A number for a message, as `{}` writes it unless that runs long: `{}` writes 1e300 with 301
/// digits, so a long rendering is given in exponent form.
pub fn num(v: f64) -> String {
    let s = format!("{v}");
    if s.len() > 24 {
        format!("{v:e}")
    } else {
        s
    }
}

/// `fraction` as a percentage with two decimals, in exponent form when huge.
fn percent(fraction: f64) -> String {
    let p = 100.0 * fraction;
    if p.abs() < 1e6 {
        format!("{p:.2}")
    } else {
        format!("{p:.3e}")
    }
}

/// Where errors point: the case file.
pub struct Ctx {
    /// The case file.
    pub file: PathBuf,
}

impl Ctx {
    /// A context for `file`.
    pub fn new(file: &Path) -> Ctx {
        Ctx {
            file: file.to_path_buf(),
        }
    }

    /// An input error at `key`.
    pub fn err(&self, key: impl Into<String>, message: impl Into<String>) -> Error {
        Error::input(&self.file, key, message)
    }

    /// `v` must be a finite number.
    pub fn finite(&self, key: &str, v: f64) -> Result<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be a finite number, got {}", num(v))))
        }
    }

    /// `v` must be finite and > 0.
    pub fn positive(&self, key: &str, v: f64) -> Result<f64> {
        self.finite(key, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be > 0, got {}", num(v))))
        }
    }

    /// `v` must be finite and ≥ 0.
    pub fn non_negative(&self, key: &str, v: f64) -> Result<f64> {
        self.finite(key, v)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be ≥ 0, got {}", num(v))))
        }
    }

    /// Every component finite.
    pub fn vector(&self, key: &str, v: [f64; 3]) -> Result<Vec3> {
        for (k, c) in v.iter().enumerate() {
            if !c.is_finite() {
                return Err(self.err(
                    key,
                    format!("component {k} must be a finite number, got {}", num(*c)),
                ));
            }
        }
        Ok(Vec3::new(v[0], v[1], v[2]))
    }

    /// A finite, non-zero direction, returned normalised.
    pub fn direction(&self, key: &str, v: [f64; 3]) -> Result<Vec3> {
        let d = self.vector(key, v)?;
        let l = d.norm();
        if l > 0.0 {
            Ok(d / l)
        } else {
            Err(self.err(key, "must be a non-zero vector"))
        }
    }

    /// A path in the case, relative to the case file's folder.
    pub fn relative(&self, p: &str) -> PathBuf {
        let dir = self.file.parent().unwrap_or(Path::new("."));
        dir.join(p)
    }
}

/// Names that become file names and deck identifiers: letters, digits, `-`, `_`, `.`.
pub fn check_name(ctx: &Ctx, key: &str, name: &str) -> Result<()> {
    if name.is_empty() || name.len() > 64 {
        return Err(ctx.err(key, "must be 1 to 64 characters"));
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')))
    {
        return Err(ctx.err(
            key,
            format!(
                "{name:?} contains {c:?}: names may hold only letters, digits, '-', '_' and '.' \
                 (they name files and appear in LIGGGHTS decks and YADE scripts)"
            ),
        ));
    }
    if name.starts_with('.') {
        return Err(ctx.err(key, "must not start with '.'"));
    }
    Ok(())
}

/// Checks the top-level and simulation settings.
pub fn check_file(ctx: &Ctx, f: &CaseFile) -> Result<()> {
    if f.version != CASE_VERSION {
        return Err(ctx.err(
            "version",
            format!(
                "this demx reads case version {CASE_VERSION}, got {}",
                f.version
            ),
        ));
    }
    check_name(ctx, "name", &f.name)?;
    let s = &f.simulation;
    ctx.positive("simulation.duration", s.duration)?;
    match (s.dt, s.dt_fraction) {
        (Some(dt), None) => {
            ctx.positive("simulation.dt", dt)?;
        }
        (None, Some(fr)) => {
            ctx.positive("simulation.dt_fraction", fr)?;
            if fr > 1.0 {
                return Err(ctx.err(
                    "simulation.dt_fraction",
                    format!("must be ≤ 1, got {}", num(fr)),
                ));
            }
        }
        (Some(_), Some(_)) => {
            return Err(ctx.err("simulation.dt", "give either dt or dt_fraction, not both"))
        }
        (None, None) => {
            return Err(ctx.err(
                "simulation.dt",
                "missing: give dt (s) or dt_fraction (of the collision time)",
            ))
        }
    }
    ctx.vector("simulation.gravity", s.gravity)?;
    if let Some(skin) = s.skin {
        ctx.non_negative("simulation.skin", skin)?;
    }
    if let Some(o) = s.max_initial_overlap {
        ctx.non_negative("simulation.max_initial_overlap", o)?;
    }
    if f.materials.is_empty() {
        return Err(ctx.err("material", "a case needs at least one [[material]]"));
    }
    if f.contact.law == super::LawKind::Linear
        && f.contact.tangential_model() != crate::physics::contact::TangentialKind::History
    {
        return Err(ctx.err(
            "contact.tangential.model",
            format!(
                "`{}` is a tangential model of the Hertz law (its stiffness 8G*a needs a contact \
                 radius); the linear law has its constant spring kt: use law = \"hertz\" or drop \
                 `tangential`",
                f.contact.tangential_model().name()
            ),
        ));
    }
    if let Some(g) = &f.gas {
        gas(ctx, g, s.gravity)?;
    }
    Ok(())
}

/// Checks the materials.
pub fn materials(ctx: &Ctx, f: &CaseFile) -> Result<Vec<MaterialModel>> {
    let mut seen = HashSet::new();
    let mut out = Vec::new();
    for (k, m) in f.materials.iter().enumerate() {
        let key = |s: &str| format!("material[{k}].{s}");
        check_name(ctx, &key("name"), &m.name)?;
        if !seen.insert(m.name.clone()) {
            return Err(ctx.err(
                key("name"),
                format!("material {:?} is defined twice", m.name),
            ));
        }
        ctx.positive(&key("density"), m.density)?;
        if let Some(e) = m.youngs_modulus {
            ctx.positive(&key("youngs_modulus"), e)?;
        }
        if let Some(nu) = m.poisson_ratio {
            ctx.finite(&key("poisson_ratio"), nu)?;
            // Both ends open: at ν = −1 the Hertz E* = E/(1 − ν²) is infinite (t_c = 0).
            if !(nu > -1.0 && nu < 0.5) {
                return Err(ctx.err(
                    key("poisson_ratio"),
                    format!("must lie in (-1, 0.5), got {nu}"),
                ));
            }
        }
        if f.contact.law == LawKind::Hertz {
            if m.youngs_modulus.is_none() {
                return Err(ctx.err(key("youngs_modulus"), "missing: the hertz law needs E (Pa)"));
            }
            if m.poisson_ratio.is_none() {
                return Err(ctx.err(key("poisson_ratio"), "missing: the hertz law needs ν"));
            }
        }
        out.push(MaterialModel {
            name: m.name.clone(),
            density: m.density,
            youngs_modulus: m.youngs_modulus,
            poisson_ratio: m.poisson_ratio,
        });
    }
    Ok(out)
}

/// Index of a material by name.
pub fn material_index(
    ctx: &Ctx,
    key: &str,
    materials: &[MaterialModel],
    name: &str,
) -> Result<u32> {
    materials
        .iter()
        .position(|m| m.name == name)
        .map(|i| i as u32)
        .ok_or_else(|| {
            let names: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
            ctx.err(
                key,
                format!("unknown material {name:?} (defined: {names:?})"),
            )
        })
}

/// Checks and builds the walls, reading their meshes and generating those of the parametric
/// shapes for particles of largest diameter `d` (`None`: the case has none).
pub fn walls(
    ctx: &Ctx,
    f: &CaseFile,
    materials: &[MaterialModel],
    d: Option<f64>,
) -> Result<Vec<WallBody>> {
    let gravity = ctx.vector("simulation.gravity", f.simulation.gravity)?;
    let mut names = HashSet::new();
    let mut out = Vec::new();
    for (k, w) in f.walls.iter().enumerate() {
        let key = |s: &str| wall_key(k, s);
        check_name(ctx, &key("name"), &w.name)?;
        if !names.insert(w.name.clone()) {
            return Err(ctx.err(key("name"), format!("wall {:?} is defined twice", w.name)));
        }
        let material = material_index(ctx, &key("material"), materials, &w.material)?;
        let (geometry, implied_motion) = wall_geometry(ctx, k, w, d, gravity)?;
        let motion = match implied_motion {
            Some(m) => m,
            None => wall_motion(ctx, k, w.motion.as_ref())?,
        };
        let mut body = WallBody::new(w.name.clone(), material, geometry, motion);
        if let Some(t) = w.remove_at {
            body.removed_at = Some(ctx.non_negative(&key("remove_at"), t)?);
        }
        out.push(body);
    }
    Ok(out)
}

/// The key of wall `k`'s field `s` in error messages.
fn wall_key(k: usize, s: &str) -> String {
    format!("wall[{k}].{s}")
}

/// Wall `k`'s geometry, and the motion its shape implies (a mill turns about its axis).
fn wall_geometry(
    ctx: &Ctx,
    k: usize,
    w: &Wall,
    d: Option<f64>,
    gravity: Vec3,
) -> Result<(WallGeometry, Option<WallMotion>)> {
    let key = |s: &str| wall_key(k, s);
    let geometry = match &w.shape {
        WallShape::Plane { point, normal } => WallGeometry::Plane {
            point: ctx.vector(&key("shape.point"), *point)?,
            normal: ctx.direction(&key("shape.normal"), *normal)?,
        },
        WallShape::Cylinder {
            point,
            axis,
            radius,
            side,
        } => WallGeometry::Cylinder {
            point: ctx.vector(&key("shape.point"), *point)?,
            axis: ctx.direction(&key("shape.axis"), *axis)?,
            radius: ctx.positive(&key("shape.radius"), *radius)?,
            inner: *side == CylinderSide::Inner,
        },
        WallShape::Mesh {
            file,
            scale,
            translate,
        } => mesh_file(ctx, k, file, *scale, *translate)?,
        WallShape::Bin { surfaces, .. } => {
            let bin = bin(ctx, k, w)?;
            match surfaces {
                ShapeSurfaces::Mesh => generated(ctx, k, Shape::Bin(bin), d)?,
                ShapeSurfaces::Exact => WallGeometry::bin(&bin).ok_or_else(|| {
                    ctx.err(
                        key("shape.surfaces"),
                        "\"exact\" is written for a circular section with a circular orifice \
                         only: use surfaces = \"mesh\"",
                    )
                })?,
            }
        }
        WallShape::Funnel { .. } => generated(ctx, k, Shape::Funnel(funnel(ctx, k, w)?), d)?,
        WallShape::Plate { .. } => generated(ctx, k, Shape::Plate(plate(ctx, k, w)?), d)?,
        WallShape::Mill { surfaces, .. } => {
            let mill = mill(ctx, k, w, d, gravity)?;
            let turning = WallMotion::Rotate {
                origin: mill.centre,
                axis: mill.axis,
                omega: mill.omega,
            };
            let geometry = match surfaces {
                ShapeSurfaces::Mesh => generated(ctx, k, Shape::Mill(mill), d)?,
                ShapeSurfaces::Exact => WallGeometry::drum(&mill),
            };
            return Ok((geometry, Some(turning)));
        }
    };
    Ok((geometry, None))
}

/// The error of a shape's constructor, at wall `k`'s key the constructor names.
fn shape_error(ctx: &Ctx, k: usize, e: ShapeError) -> Error {
    ctx.err(wall_key(k, &format!("shape.{}", e.key)), e.message)
}

/// A bin wall's floor, section and orifice.
fn bin(ctx: &Ctx, k: usize, w: &Wall) -> Result<Bin> {
    let key = |s: &str| wall_key(k, s);
    let WallShape::Bin {
        floor,
        section,
        width,
        height,
        orifice,
        orifice_width,
        ..
    } = &w.shape
    else {
        unreachable!("bin() is called for bin walls only");
    };
    Bin::new(
        ctx.vector(&key("shape.floor"), *floor)?,
        *section,
        ctx.positive(&key("shape.width"), *width)?,
        ctx.positive(&key("shape.height"), *height)?,
        *orifice,
        ctx.positive(&key("shape.orifice_width"), *orifice_width)?,
    )
    .map_err(|e| shape_error(ctx, k, e))
}

/// A funnel wall's outlet, cone and (optional) height or top diameter.
fn funnel(ctx: &Ctx, k: usize, w: &Wall) -> Result<Funnel> {
    let key = |s: &str| wall_key(k, s);
    let WallShape::Funnel {
        outlet,
        outlet_diameter,
        half_angle_deg,
        height,
        top_diameter,
    } = &w.shape
    else {
        unreachable!("funnel() is called for funnel walls only");
    };
    let positive = |name: &str, v: Option<f64>| -> Result<Option<f64>> {
        v.map(|v| ctx.positive(&key(&format!("shape.{name}")), v))
            .transpose()
    };
    Funnel::new(
        ctx.vector(&key("shape.outlet"), *outlet)?,
        ctx.positive(&key("shape.outlet_diameter"), *outlet_diameter)?,
        ctx.finite(&key("shape.half_angle_deg"), *half_angle_deg)?,
        positive("height", *height)?,
        positive("top_diameter", *top_diameter)?,
    )
    .map_err(|e| shape_error(ctx, k, e))
}

/// A plate wall's centre, normal, outline and width.
fn plate(ctx: &Ctx, k: usize, w: &Wall) -> Result<Plate> {
    let key = |s: &str| wall_key(k, s);
    let WallShape::Plate {
        centre,
        normal,
        outline,
        width,
    } = &w.shape
    else {
        unreachable!("plate() is called for plate walls only");
    };
    Ok(Plate {
        centre: ctx.vector(&key("shape.centre"), *centre)?,
        normal: ctx.direction(&key("shape.normal"), *normal)?,
        outline: *outline,
        width: ctx.positive(&key("shape.width"), *width)?,
    })
}

/// A mesh read from an STL file, scaled and moved as the case says.
fn mesh_file(
    ctx: &Ctx,
    k: usize,
    file: &str,
    scale: f64,
    translate: [f64; 3],
) -> Result<WallGeometry> {
    let key = |s: &str| wall_key(k, s);
    let s = ctx.positive(&key("shape.scale"), scale)?;
    let t = ctx.vector(&key("shape.translate"), translate)?;
    let path = ctx.relative(file);
    // A folder or a device is named as such by the reader.
    if !path.exists() {
        return Err(ctx.err(
            key("shape.file"),
            format!("mesh file {} does not exist", path.display()),
        ));
    }
    let tris = crate::geometry::stl::read_stl(&path)
        .map_err(|e| ctx.err(key("shape.file"), format!("{}: {e}", path.display())))?;
    let tris: Vec<[Vec3; 3]> = tris
        .iter()
        .map(|t3| [0, 1, 2].map(|v| t3[v] * s + t))
        .collect();
    WallGeometry::mesh(&tris, MeshSource::File(path.clone()))
        .map_err(|e| ctx.err(key("shape.file"), format!("{}: {e}", path.display())))
}

/// The mesh of a parametric shape, tessellated for particles of diameter `d`.
fn generated(ctx: &Ctx, k: usize, shape: Shape, d: Option<f64>) -> Result<WallGeometry> {
    let key = |s: &str| wall_key(k, s);
    if let Some(d) = d {
        let n = shape.size() / d;
        if n > crate::geometry::shapes::MAX_SIZE_IN_DIAMETERS {
            return Err(ctx.err(
                key("shape"),
                format!(
                    "the shape is {n:.4e} particle diameters across (size {:.4e} m, \
                     d = {d:.4e} m): more than the {} a generated mesh of triangles \
                     about d wide can hold; give an STL mesh instead",
                    shape.size(),
                    crate::geometry::shapes::MAX_SIZE_IN_DIAMETERS
                ),
            ));
        }
    }
    let t = shape.tessellate(d);
    let source = MeshSource::Generated {
        shape,
        description: t.description,
    };
    WallGeometry::mesh(&t.triangles, source)
        .map_err(|e| ctx.err(key("shape"), format!("the generated mesh is invalid: {e}")))
}

/// A mill wall's drum, lifters and speed; it turns by itself, so a `motion` is refused.
fn mill(ctx: &Ctx, k: usize, w: &Wall, d: Option<f64>, gravity: Vec3) -> Result<Mill> {
    let key = |s: &str| wall_key(k, s);
    let WallShape::Mill {
        centre,
        axis,
        diameter,
        length,
        end_walls,
        lifters,
        lifter_radius,
        critical_fraction,
        ..
    } = &w.shape
    else {
        unreachable!("mill() is called for mill walls only");
    };
    let lifter_radius = match (lifters, lifter_radius) {
        (0, None) => 0.0,
        (0, Some(_)) => {
            return Err(ctx.err(
                key("shape.lifter_radius"),
                "given without lifters: set shape.lifters too, or remove it",
            ))
        }
        (_, Some(r)) => ctx.positive(&key("shape.lifter_radius"), *r)?,
        (_, None) => {
            return Err(ctx.err(
                key("shape.lifter_radius"),
                format!("missing: {lifters} lifters need their radius (m)"),
            ))
        }
    };
    let mill = Mill::new(
        ctx.vector(&key("shape.centre"), *centre)?,
        ctx.direction(&key("shape.axis"), *axis)?,
        ctx.positive(&key("shape.diameter"), *diameter)?,
        ctx.positive(&key("shape.length"), *length)?,
        *end_walls,
        *lifters,
        lifter_radius,
        ctx.positive(&key("shape.critical_fraction"), *critical_fraction)?,
        gravity,
        d.unwrap_or(0.0),
    )
    .map_err(|e| ctx.err(key(&format!("shape.{}", e.key)), e.message))?;
    if w.motion.is_some() {
        return Err(ctx.err(
            key("motion"),
            format!(
                "a mill turns about its own axis at shape.critical_fraction × ω_c \
                 (here {} × {:.6e} = {:.6e} rad/s): remove `motion`, or change \
                 critical_fraction",
                mill.critical_fraction, mill.critical_speed, mill.omega
            ),
        ));
    }
    Ok(mill)
}

/// Wall `k`'s motion as the case gives it.
fn wall_motion(ctx: &Ctx, k: usize, motion: Option<&Motion>) -> Result<WallMotion> {
    let key = |s: &str| wall_key(k, s);
    Ok(match motion {
        None | Some(Motion::Fixed) => WallMotion::Fixed,
        Some(Motion::Translate { velocity }) => WallMotion::Translate {
            velocity: ctx.vector(&key("motion.velocity"), *velocity)?,
        },
        Some(Motion::Rotate {
            origin,
            axis,
            omega,
        }) => WallMotion::Rotate {
            origin: ctx.vector(&key("motion.origin"), *origin)?,
            axis: ctx.direction(&key("motion.axis"), *axis)?,
            omega: ctx.finite(&key("motion.omega"), *omega)?,
        },
    })
}

/// The most a mesh face's computed distance to a sphere may be off, as a share of the smallest
/// particle radius: a contact's overlap is ~1e-2 of the radius, so its start and end, and the
/// restitution, stay right to ~1e-4.
const MESH_ROUNDING_OF_RADIUS: f64 = 1e-6;

/// A mesh whose faces' distances cannot be computed to [`MESH_ROUNDING_OF_RADIUS`] of the
/// smallest particle radius is refused, naming its file and how far its corners reach: a face in
/// no axis plane with corners ~1e12 m out rounds a distance by ~2 mm (issue 17, item 4;
/// `TriMesh::face_distance_rounding`). Faces in axis planes are exact at any extent.
pub fn mesh_precision(ctx: &Ctx, spheres: &[InitialSphere], walls: &[WallBody]) -> Result<()> {
    let rmin = spheres
        .iter()
        .map(|s| s.radius)
        .fold(f64::INFINITY, f64::min);
    if !rmin.is_finite() {
        return Ok(());
    }
    for (k, w) in walls.iter().enumerate() {
        let WallGeometry::Mesh { mesh, source, .. } = &w.geometry else {
            continue;
        };
        let rounding = mesh.face_distance_rounding();
        if rounding <= MESH_ROUNDING_OF_RADIUS * rmin {
            continue;
        }
        let (lo, hi) = mesh.bounding_box();
        let (key, what) = match source {
            MeshSource::File(p) => (format!("wall[{k}].shape.file"), p.display().to_string()),
            MeshSource::Generated { .. } => (format!("wall[{k}].shape"), "the mesh".to_string()),
        };
        return Err(ctx.err(
            key,
            format!(
                "{what}: its corners reach {:.3e} m from the origin, where a sphere's distance to \
                 a face in no axis plane is rounded by up to {rounding:.2e} m, more than {} of \
                 the smallest particle radius ({} m): split the huge triangles or bring the \
                 mesh nearer the origin",
                lo.amax().max(hi.amax()),
                MESH_ROUNDING_OF_RADIUS,
                num(rmin)
            ),
        ));
    }
    Ok(())
}

/// No two particles, and no particle and wall, may start overlapping by more than the allowed
/// fraction of the smaller radius (default 1 %): such a start releases a spurious burst of energy.
pub fn initial_overlaps(
    ctx: &Ctx,
    f: &CaseFile,
    spheres: &[InitialSphere],
    walls: &[WallBody],
) -> Result<()> {
    let allowed = f.simulation.max_initial_overlap.unwrap_or(0.01);
    if spheres.is_empty() {
        return Ok(());
    }
    particle_overlaps(ctx, spheres, allowed)?;
    wall_overlaps(ctx, spheres, walls, allowed)
}

/// The first pair of particles that overlap by more than `allowed` of the smaller radius, as
/// an error; pairs are found in a grid of cells two largest radii wide.
fn particle_overlaps(ctx: &Ctx, spheres: &[InitialSphere], allowed: f64) -> Result<()> {
    let rmax = spheres.iter().map(|s| s.radius).fold(0.0, f64::max);
    let cell = 2.0 * rmax;
    let key = |p: &[f64; 3]| -> (i64, i64, i64) {
        (
            (p[0] / cell).floor() as i64,
            (p[1] / cell).floor() as i64,
            (p[2] / cell).floor() as i64,
        )
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    for (i, s) in spheres.iter().enumerate() {
        grid.entry(key(&s.position)).or_default().push(i);
    }
    for (i, s) in spheres.iter().enumerate() {
        let (cx, cy, cz) = key(&s.position);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&(cx + dx, cy + dy, cz + dz)) else {
                        continue;
                    };
                    for &j in list {
                        if j > i {
                            pair_overlap(ctx, s, &spheres[j], allowed)?;
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

/// Particles s and o must not overlap by more than `allowed` of the smaller radius.
fn pair_overlap(ctx: &Ctx, s: &InitialSphere, o: &InitialSphere, allowed: f64) -> Result<()> {
    let d = ((s.position[0] - o.position[0]).powi(2)
        + (s.position[1] - o.position[1]).powi(2)
        + (s.position[2] - o.position[2]).powi(2))
    .sqrt();
    let overlap = s.radius + o.radius - d;
    let rmin = s.radius.min(o.radius);
    if overlap > allowed * rmin {
        return Err(ctx.err(
            "particles",
            format!(
                "particles {} and {} start overlapping by {overlap:.4e} m \
                 ({} % of the smaller radius; at most {} % allowed, \
                 see simulation.max_initial_overlap)",
                s.id,
                o.id,
                percent(overlap / rmin),
                percent(allowed)
            ),
        ));
    }
    Ok(())
}

/// No particle may overlap a wall by more than `allowed` of its radius.
fn wall_overlaps(
    ctx: &Ctx,
    spheres: &[InitialSphere],
    walls: &[WallBody],
    allowed: f64,
) -> Result<()> {
    let mut contacts = Vec::new();
    for s in spheres {
        let c = Vec3::new(s.position[0], s.position[1], s.position[2]);
        for w in walls {
            w.contacts_brute(0.0, &c, s.radius, &mut contacts);
            for k in &contacts {
                if k.overlap > allowed * s.radius {
                    return Err(ctx.err(
                        "particles",
                        format!(
                            "particle {} starts overlapping wall {:?} by {:.4e} m ({} % of its \
                             radius; at most {} % allowed)",
                            s.id,
                            w.name,
                            k.overlap,
                            percent(k.overlap / s.radius),
                            percent(allowed)
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Checks the output and analysis settings against the particles and walls.
pub fn output(ctx: &Ctx, f: &CaseFile, spheres: &[InitialSphere]) -> Result<()> {
    ctx.non_negative("output.snapshot_interval", f.output.snapshot_interval)?;
    ctx.non_negative("output.series_interval", f.output.series_interval)?;
    if ctx.non_negative("output.checkpoint_interval", f.output.checkpoint_interval)? > 0.0 {
        // A resumed run reads its snapshots so far back into its trajectory.
        if !f.output.hdf5 {
            return Err(ctx.err(
                "output.checkpoint_interval",
                "checkpoints need output.hdf5 = true: a resumed run reads the snapshots written \
                 before the checkpoint back from snapshots/",
            ));
        }
        if f.gas.is_some() {
            return Err(ctx.err(
                "output.checkpoint_interval",
                "checkpoints do not hold the gas phase yet: a run with [gas] cannot be resumed",
            ));
        }
    }
    let ids: HashSet<u64> = spheres.iter().map(|s| s.id).collect();
    for (k, p) in f.output.probes.iter().enumerate() {
        if !ids.contains(p) {
            return Err(ctx.err(
                format!("output.probes[{k}]"),
                format!("no particle has id {p}"),
            ));
        }
    }
    if let Some(Analysis::Impact {
        particle,
        wall,
        other,
    }) = &f.analysis
    {
        if !ids.contains(particle) {
            return Err(ctx.err(
                "analysis.particle",
                format!("no particle has id {particle}"),
            ));
        }
        match (wall, other) {
            (Some(w), None) => {
                if !f.walls.iter().any(|x| &x.name == w) {
                    return Err(ctx.err("analysis.wall", format!("no wall is named {w:?}")));
                }
            }
            (None, Some(o)) => {
                if !ids.contains(o) || o == particle {
                    return Err(ctx.err("analysis.other", format!("no other particle has id {o}")));
                }
            }
            _ => {
                return Err(ctx.err(
                    "analysis",
                    "an impact names exactly one target: `wall` or `other`",
                ))
            }
        }
    }
    Ok(())
}

/// Checks the `[gas]` table (the native engine's gas phase, `crate::fluid`).
pub fn gas(ctx: &Ctx, g: &super::schema::Gas, gravity: [f64; 3]) -> Result<()> {
    ctx.positive("gas.density", g.density)?;
    ctx.positive("gas.viscosity", g.viscosity)?;
    gas_grid(ctx, g)?;
    if gravity[0] != 0.0 || gravity[1] != 0.0 || gravity[2] > 0.0 {
        return Err(ctx.err(
            "simulation.gravity",
            format!(
                "with a [gas] table gravity must point along −z (the gas grid's inlet is at the \
                 bottom, its outlet at the top), got {gravity:?}"
            ),
        ));
    }
    gas_inlet(ctx, g)?;
    gas_solver(ctx, g)?;
    turbulence(ctx, &g.turbulence)
}

/// Checks the gas grid: its origin, cell sizes and cell counts (at most 10⁷ cells).
fn gas_grid(ctx: &Ctx, g: &super::schema::Gas) -> Result<()> {
    ctx.vector("gas.origin", g.origin)?;
    for (a, &h) in g.cell_size.iter().enumerate() {
        ctx.positive(&format!("gas.cell_size[{a}]"), h)?;
    }
    for (a, &n) in g.cells.iter().enumerate() {
        if n == 0 {
            return Err(ctx.err(format!("gas.cells[{a}]"), "must be at least 1"));
        }
    }
    if g.cells[2] < 2 {
        return Err(ctx.err(
            "gas.cells[2]",
            "must be at least 2 (the pressure drop is extrapolated from the two lowest rows)",
        ));
    }
    if g.cells
        .iter()
        .try_fold(1usize, |a, &n| a.checked_mul(n))
        .is_none_or(|n| n > 10_000_000)
    {
        return Err(ctx.err("gas.cells", "at most 10⁷ cells"));
    }
    Ok(())
}

/// Checks `[gas] inlet`: a velocity or a ramp, and the jet's widths against the grid.
fn gas_inlet(ctx: &Ctx, g: &super::schema::Gas) -> Result<()> {
    let inlet = &g.inlet;
    match (inlet.velocity, &inlet.ramp) {
        (Some(u), None) => {
            ctx.finite("gas.inlet.velocity", u)?;
        }
        (None, Some(r)) => {
            ctx.non_negative("gas.inlet.ramp.start", r.start)?;
            ctx.finite("gas.inlet.ramp.end", r.end)?;
            if r.end <= r.start {
                return Err(ctx.err(
                    "gas.inlet.ramp.end",
                    format!("must be after start ({}), got {}", r.start, r.end),
                ));
            }
            ctx.finite("gas.inlet.ramp.from", r.from)?;
            ctx.finite("gas.inlet.ramp.to", r.to)?;
        }
        (Some(_), Some(_)) => {
            return Err(ctx.err("gas.inlet", "give either velocity or ramp, not both"))
        }
        (None, None) => {
            return Err(ctx.err(
                "gas.inlet",
                "missing: give velocity (m/s) or ramp = { start, end, from, to }",
            ))
        }
    }
    if let Some(j) = &inlet.jet {
        ctx.finite("gas.inlet.jet.velocity", j.velocity)?;
        for (a, &w) in j.width.iter().enumerate() {
            ctx.positive(&format!("gas.inlet.jet.width[{a}]"), w)?;
            // The jet's faces are those whose centres lie within it: it must hold one along
            // each axis (an odd count of cells puts one face at the centre).
            let n = g.cells[a];
            let h = g.cell_size[a];
            let covered =
                (0..n).any(|i| ((i as f64 + 0.5) * h - 0.5 * n as f64 * h).abs() < 0.5 * w);
            if !covered {
                return Err(ctx.err(
                    format!("gas.inlet.jet.width[{a}]"),
                    format!(
                        "{w} m covers no inlet face's centre ({n} cells of {h} m along this axis)"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Checks the gas solver's settings: coupling interval, CFL number, pressure tolerance and
/// iteration limit.
fn gas_solver(ctx: &Ctx, g: &super::schema::Gas) -> Result<()> {
    if let Some(n) = g.coupling_interval {
        if n == 0 {
            return Err(ctx.err("gas.coupling_interval", "must be at least 1 particle step"));
        }
    }
    if let Some(c) = g.cfl {
        ctx.positive("gas.cfl", c)?;
        if c > 1.0 {
            return Err(ctx.err(
                "gas.cfl",
                format!("must be ≤ 1 (explicit upwind advection), got {c}"),
            ));
        }
    }
    if let Some(t) = g.pressure_tolerance {
        ctx.positive("gas.pressure_tolerance", t)?;
        if t >= 1.0 {
            return Err(ctx.err("gas.pressure_tolerance", format!("must be < 1, got {t}")));
        }
    }
    if g.max_iterations == Some(0) {
        return Err(ctx.err("gas.max_iterations", "must be at least 1"));
    }
    Ok(())
}

/// Checks `[gas] turbulence`: k_epsilon needs the inflow's intensity and length scale; laminar
/// takes no keys.
fn turbulence(ctx: &Ctx, t: &super::schema::GasTurbulence) -> Result<()> {
    use super::schema::TurbulenceModel;
    let keys = [
        ("intensity", t.intensity),
        ("length_scale", t.length_scale),
        ("time_step_fraction", t.time_step_fraction),
    ];
    match t.model {
        TurbulenceModel::Laminar => {
            if let Some((key, _)) = keys.iter().find(|(_, v)| v.is_some()) {
                return Err(ctx.err(
                    format!("gas.turbulence.{key}"),
                    "only for model = \"k_epsilon\" (laminar gas has no turbulence to set)",
                ));
            }
        }
        TurbulenceModel::KEpsilon => {
            let intensity = t.intensity.ok_or_else(|| {
                ctx.err(
                    "gas.turbulence.intensity",
                    "missing: the inflow's turbulence intensity u′/u (e.g. 0.05), which sets its \
                     k = 3/2 (I u)²",
                )
            })?;
            ctx.positive("gas.turbulence.intensity", intensity)?;
            if intensity > 1.0 {
                return Err(ctx.err(
                    "gas.turbulence.intensity",
                    format!("must be ≤ 1 (u′/u), got {intensity}"),
                ));
            }
            let scale = t.length_scale.ok_or_else(|| {
                ctx.err(
                    "gas.turbulence.length_scale",
                    "missing: the inflow's turbulence length scale ℓ in m (e.g. 0.07 of the \
                     inlet's width), which sets its ε = C_μ^¾ k^{3/2}/ℓ",
                )
            })?;
            ctx.positive("gas.turbulence.length_scale", scale)?;
            if let Some(f) = t.time_step_fraction {
                ctx.positive("gas.turbulence.time_step_fraction", f)?;
                if f > 1.0 {
                    return Err(ctx.err(
                        "gas.turbulence.time_step_fraction",
                        format!("must be ≤ 1 (of the turbulence's time scale), got {f}"),
                    ));
                }
            }
        }
    }
    Ok(())
}

//! The initial particles: explicit lists, packing files, and seeded insertion.
//!
//! Insertion places `count` spheres one at a time at uniformly random positions in the region,
//! rejecting any that would overlap a placed sphere or a wall (random sequential addition). The
//! generator is ChaCha8 seeded from the case, so the same case gives the same particles on every
//! machine; these particles are what every engine starts from. Lists and packing files are read
//! first ([`given_spheres`]): their sizes, with the insertions' largest radii, set the largest
//! particle diameter that the generated walls are tessellated for, and insertions avoid them.
//! An insertion gives its `count`, or a `fill_fraction` J of its region's volume V from which
//! N = J·V·φ / v̄ (φ the settled charge's solid fraction, v̄ the mean particle volume).

use std::collections::{HashMap, HashSet};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::check::{material_index, Ctx};
use super::schema::{CaseFile, ParticleSet, RadiusDistribution, Region, Settle};
use super::{InitialSphere, MaterialModel};
use crate::error::Result;
use crate::geometry::shapes::{Mill, Shape};
use crate::geometry::walls::{WallBody, WallContact};
use crate::geometry::Vec3;
use crate::io::packing;

/// A cell of the insertion grid.
type Cell = (i64, i64, i64);

/// How many random positions insertion tries per particle before giving up.
const ATTEMPTS_PER_PARTICLE: usize = 2000;

/// The bulk solid fraction `fill_fraction` assumes by default: a random packing of spheres.
pub const DEFAULT_SOLID_FRACTION: f64 = 0.6;

/// The particles given one by one or in packing files, in file order. They come before every
/// insertion: they bound the walls' tessellation ([`largest_diameter`]), inserted particles
/// avoid them and take ids above theirs.
pub fn given_spheres(
    ctx: &Ctx,
    f: &CaseFile,
    materials: &[MaterialModel],
) -> Result<Vec<InitialSphere>> {
    let mut spheres: Vec<InitialSphere> = Vec::new();
    let mut ids = HashSet::new();
    for (k, set) in f.particles.iter().enumerate() {
        let key = |s: &str| format!("particles[{k}].{s}");
        match set {
            ParticleSet::List {
                material,
                spheres: list,
            } => {
                let m = material_index(ctx, &key("material"), materials, material)?;
                for (j, s) in list.iter().enumerate() {
                    let kk = |s: &str| format!("particles[{k}].spheres[{j}].{s}");
                    let sphere = InitialSphere {
                        id: s.id,
                        material: m,
                        radius: ctx.positive(&kk("radius"), s.radius)?,
                        position: ctx.vector(&kk("position"), s.position)?.into(),
                        velocity: ctx.vector(&kk("velocity"), s.velocity)?.into(),
                        spin: ctx.vector(&kk("spin"), s.spin)?.into(),
                    };
                    add(ctx, &kk("id"), &mut ids, &mut spheres, sphere)?;
                }
            }
            ParticleSet::File { material, path } => {
                let m = material_index(ctx, &key("material"), materials, material)?;
                let full = ctx.relative(path);
                let file = full.display();
                let rows = packing::read_packing(&full)
                    .map_err(|e| ctx.err(key("path"), format!("{file}: {e}")))?;
                // A header alone is what a packing cut short (a full disk) leaves.
                if rows.is_empty() {
                    return Err(ctx.err(key("path"), format!("{file}: holds no particles")));
                }
                for (j, mut s) in rows.into_iter().enumerate() {
                    s.material = m;
                    // The file's line (the header is line 1), as the reader's own errors say.
                    let kk = format!("particles[{k}].path (line {})", j + 2);
                    if !(s.radius > 0.0 && s.radius.is_finite()) {
                        return Err(
                            ctx.err(&kk, format!("{file}: radius must be > 0, got {}", s.radius))
                        );
                    }
                    add(ctx, &kk, &mut ids, &mut spheres, s)
                        .map_err(|e| in_file(e, &full.display().to_string()))?;
                }
            }
            ParticleSet::Insert { .. } => {}
        }
    }
    Ok(spheres)
}

/// The largest particle diameter the case can have: of the given spheres and the largest radius
/// of every insertion's distribution (so it does not depend on the draw). `None` without
/// particles.
pub fn largest_diameter(ctx: &Ctx, f: &CaseFile, given: &[InitialSphere]) -> Result<Option<f64>> {
    let mut r: Option<f64> = given.iter().map(|s| s.radius).reduce(f64::max);
    for (k, set) in f.particles.iter().enumerate() {
        if let ParticleSet::Insert { radius, .. } = set {
            let (_, hi) = radius_range(ctx, &format!("particles[{k}].radius"), radius)?;
            r = Some(r.map_or(hi, |r| r.max(hi)));
        }
    }
    Ok(r.map(|r| 2.0 * r))
}

/// Adds the inserted particles to the given ones: the initial particle list (sorted by id), the
/// settling request, if any, and one note per insertion whose count was computed.
pub fn initial_spheres(
    ctx: &Ctx,
    f: &CaseFile,
    walls: &[WallBody],
    materials: &[MaterialModel],
    given: Vec<InitialSphere>,
) -> Result<(Vec<InitialSphere>, Option<Settle>, Vec<String>)> {
    let mut ids: HashSet<u64> = given.iter().map(|s| s.id).collect();
    let mut spheres = given;
    let mut settle = None;
    let mut notes = Vec::new();
    let mut next_id = 1u64;
    for (k, set) in f.particles.iter().enumerate() {
        let key = |s: &str| format!("particles[{k}].{s}");
        let ParticleSet::Insert {
            material,
            count,
            fill_fraction,
            solid_fraction,
            seed,
            radius,
            region,
            velocity,
            settle: s,
        } = set
        else {
            continue;
        };
        let m = material_index(ctx, &key("material"), materials, material)?;
        let velocity: [f64; 3] = ctx.vector(&key("velocity"), *velocity)?.into();
        let (rmin, rmax) = radius_range(ctx, &key("radius"), radius)?;
        let space = space(ctx, &key("region"), region, walls)?;
        let count = insertion_count(
            ctx,
            k,
            (*count, *fill_fraction, *solid_fraction),
            &space,
            (rmin, rmax),
            &mut notes,
        )?;
        if let Some(st) = s {
            check_settle(ctx, &key("settle"), st)?;
            settle = Some(st.clone());
        }
        next_id = next_id.max(spheres.iter().map(|s| s.id + 1).max().unwrap_or(1));
        let placed =
            insert(count, *seed, rmin, rmax, &space, &spheres, walls).map_err(|placed| {
                ctx.err(
                    key("count"),
                    format!(
                        "could place only {placed} of {count} particles without overlap after \
                     {ATTEMPTS_PER_PARTICLE} attempts each: enlarge the region or insert fewer"
                    ),
                )
            })?;
        for (p, r) in placed {
            let sphere = InitialSphere {
                id: next_id,
                material: m,
                radius: r,
                position: p,
                velocity,
                spin: [0.0; 3],
            };
            next_id += 1;
            add(ctx, &key("count"), &mut ids, &mut spheres, sphere)?;
        }
    }
    spheres.sort_by_key(|s| s.id);
    Ok((spheres, settle, notes))
}

/// How many particles insertion `k` places: its `count`, or the number that fill its
/// `fill_fraction` of the region at the solid fraction (with a note saying how it was found).
fn insertion_count(
    ctx: &Ctx,
    k: usize,
    (count, fill_fraction, solid_fraction): (Option<usize>, Option<f64>, Option<f64>),
    space: &Space,
    (rmin, rmax): (f64, f64),
    notes: &mut Vec<String>,
) -> Result<usize> {
    let key = |s: &str| format!("particles[{k}].{s}");
    match (count, fill_fraction) {
        (Some(n), None) => {
            if solid_fraction.is_some() {
                return Err(ctx.err(
                    key("solid_fraction"),
                    "only used with fill_fraction (this insertion gives a count)",
                ));
            }
            if n == 0 {
                return Err(ctx.err(key("count"), "must be ≥ 1"));
            }
            Ok(n)
        }
        (None, Some(j)) => {
            let j = ctx.finite(&key("fill_fraction"), j)?;
            if !(j > 0.0 && j < 1.0) {
                return Err(ctx.err(key("fill_fraction"), format!("must lie in (0, 1), got {j}")));
            }
            let phi = match solid_fraction {
                None => DEFAULT_SOLID_FRACTION,
                Some(phi) => checked_solid_fraction(ctx, &key("solid_fraction"), phi)?,
            };
            let v = space.volume();
            let vp = mean_volume(rmin, rmax);
            let n = (j * v * phi / vp).round();
            if n < 1.0 {
                return Err(ctx.err(
                    key("fill_fraction"),
                    format!("{j} of the region ({v:.4e} m³) holds less than one particle"),
                ));
            }
            notes.push(format!(
                "particles[{k}]: {n} particles fill {j} of the region's {v:.6e} m³ at solid \
                 fraction {phi}: N = J·V·φ / v̄ with v̄ = {vp:.6e} m³"
            ));
            Ok(n as usize)
        }
        (Some(_), Some(_)) => Err(ctx.err(key("count"), "give count or fill_fraction, not both")),
        (None, None) => Err(ctx.err(
            key("count"),
            "missing: give count (particles) or fill_fraction (of the region's volume)",
        )),
    }
}

/// A settled charge's solid fraction φ: finite, in (0, π/√18].
fn checked_solid_fraction(ctx: &Ctx, key: &str, phi: f64) -> Result<f64> {
    let phi = ctx.finite(key, phi)?;
    // π/√18: no packing of equal spheres is denser.
    let densest = std::f64::consts::PI / 18f64.sqrt();
    if !(phi > 0.0 && phi <= densest) {
        return Err(ctx.err(
            key,
            format!(
                "must lie in (0, {densest:.4}] (π/√18, the densest packing of spheres), got {phi}"
            ),
        ));
    }
    Ok(phi)
}

/// The settling request (`key`: the insertion's `settle`): its energy and time positive, and
/// its opt-in stop criteria.
fn check_settle(ctx: &Ctx, key: &str, st: &Settle) -> Result<()> {
    ctx.positive(
        &format!("{key}.kinetic_energy_per_particle"),
        st.kinetic_energy_per_particle,
    )?;
    ctx.positive(&format!("{key}.max_time"), st.max_time)?;
    check_settle_stop(ctx, key, st)
}

/// The opt-in settling criteria: `max_speed` positive; `height_change` and `height_window`
/// positive, both or neither, the window shorter than `max_time`.
fn check_settle_stop(ctx: &Ctx, key: &str, st: &Settle) -> Result<()> {
    if let Some(v) = st.max_speed {
        ctx.positive(&format!("{key}.max_speed"), v)?;
    }
    match (st.height_change, st.height_window) {
        (None, None) => {}
        (Some(dh), Some(w)) => {
            ctx.positive(&format!("{key}.height_change"), dh)?;
            ctx.positive(&format!("{key}.height_window"), w)?;
            if w >= st.max_time {
                return Err(ctx.err(
                    format!("{key}.height_window"),
                    format!(
                        "must be shorter than max_time ({} s), got {w} s",
                        st.max_time
                    ),
                ));
            }
        }
        (Some(_), None) => {
            return Err(ctx.err(
                format!("{key}.height_window"),
                "missing: height_change needs the time it is measured over",
            ))
        }
        (None, Some(_)) => {
            return Err(ctx.err(
                format!("{key}.height_change"),
                "missing: height_window needs the change it bounds",
            ))
        }
    }
    Ok(())
}

fn add(
    ctx: &Ctx,
    key: &str,
    ids: &mut HashSet<u64>,
    spheres: &mut Vec<InitialSphere>,
    s: InitialSphere,
) -> Result<()> {
    if s.id == 0 {
        return Err(ctx.err(key, "particle ids must be ≥ 1"));
    }
    if !ids.insert(s.id) {
        return Err(ctx.err(key, format!("particle id {} is used twice", s.id)));
    }
    spheres.push(s);
    Ok(())
}

/// An input error whose message starts with the file a value came from (a packing file, named
/// beside the case's key).
fn in_file(e: crate::error::Error, file: &str) -> crate::error::Error {
    match e {
        crate::error::Error::Input {
            file: f,
            key,
            message,
        } => crate::error::Error::Input {
            file: f,
            key,
            message: format!("{file}: {message}"),
        },
        e => e,
    }
}

/// The smallest and largest radius of a distribution, checked (`key`: the distribution's).
fn radius_range(ctx: &Ctx, key: &str, radius: &RadiusDistribution) -> Result<(f64, f64)> {
    match radius {
        RadiusDistribution::Constant { value } => {
            let v = ctx.positive(&format!("{key}.value"), *value)?;
            Ok((v, v))
        }
        RadiusDistribution::Uniform { min, max } => {
            let lo = ctx.positive(&format!("{key}.min"), *min)?;
            let hi = ctx.positive(&format!("{key}.max"), *max)?;
            if hi < lo {
                return Err(ctx.err(format!("{key}.max"), format!("must be ≥ min ({lo})")));
            }
            Ok((lo, hi))
        }
    }
}

/// The mean volume of a sphere whose radius is uniform in [a, b]: 4/3 π E[r³], with
/// E[r³] = (b⁴ − a⁴) / (4 (b − a)).
fn mean_volume(a: f64, b: f64) -> f64 {
    let r3 = if b > a {
        (b.powi(4) - a.powi(4)) / (4.0 * (b - a))
    } else {
        a.powi(3)
    };
    4.0 / 3.0 * std::f64::consts::PI * r3
}

/// A checked insertion region.
enum Space<'a> {
    /// An axis-aligned box.
    Box { lo: [f64; 3], hi: [f64; 3] },
    /// A cylinder along z.
    Cylinder {
        base: [f64; 3],
        radius: f64,
        height: f64,
    },
    /// A mill's free space.
    Mill(&'a Mill),
}

/// Checks a region (`key`: the region's), finding a mill among the walls by name.
fn space<'a>(ctx: &Ctx, key: &str, region: &Region, walls: &'a [WallBody]) -> Result<Space<'a>> {
    match region {
        Region::Box { min, max } => {
            let lo: [f64; 3] = ctx.vector(&format!("{key}.min"), *min)?.into();
            let hi: [f64; 3] = ctx.vector(&format!("{key}.max"), *max)?.into();
            for k in 0..3 {
                if hi[k] <= lo[k] {
                    return Err(ctx.err(
                        format!("{key}.max"),
                        format!("component {k} must exceed min"),
                    ));
                }
            }
            Ok(Space::Box { lo, hi })
        }
        Region::Cylinder {
            base,
            radius,
            height,
        } => Ok(Space::Cylinder {
            base: ctx.vector(&format!("{key}.base"), *base)?.into(),
            radius: ctx.positive(&format!("{key}.radius"), *radius)?,
            height: ctx.positive(&format!("{key}.height"), *height)?,
        }),
        Region::Mill { wall } => walls
            .iter()
            .filter(|w| &w.name == wall)
            .find_map(|w| match w.shape() {
                Some(Shape::Mill(m)) => Some(Space::Mill(m)),
                _ => None,
            })
            .ok_or_else(|| {
                let mills: Vec<&str> = walls
                    .iter()
                    .filter(|w| matches!(w.shape(), Some(Shape::Mill(_))))
                    .map(|w| w.name.as_str())
                    .collect();
                ctx.err(
                    format!("{key}.wall"),
                    format!("no mill wall is named {wall:?} (mill walls: {mills:?})"),
                )
            }),
    }
}

impl Space<'_> {
    /// The axis-aligned bounds the random positions are drawn in.
    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        match self {
            Space::Box { lo, hi } => (*lo, *hi),
            Space::Cylinder {
                base: b,
                radius: r,
                height: h,
            } => ([b[0] - r, b[1] - r, b[2]], [b[0] + r, b[1] + r, b[2] + h]),
            Space::Mill(m) => {
                // A cylinder of radius R and length L about the unit axis a reaches
                // L/2 |a_k| + R √(1 − a_k²) from its centre along world axis k.
                let (c, a) = (m.centre, m.axis);
                let e: [f64; 3] = std::array::from_fn(|k| {
                    0.5 * m.length * a[k].abs()
                        + 0.5 * m.diameter * (1.0 - a[k] * a[k]).max(0.0).sqrt()
                });
                (
                    std::array::from_fn(|k| c[k] - e[k]),
                    std::array::from_fn(|k| c[k] + e[k]),
                )
            }
        }
    }

    /// Whether a sphere of radius r at p lies inside.
    fn holds(&self, p: &[f64; 3], r: f64) -> bool {
        match self {
            Space::Box { lo, hi } => (0..3).all(|k| p[k] - r >= lo[k] && p[k] + r <= hi[k]),
            Space::Cylinder {
                base,
                radius,
                height,
            } => {
                let dx = p[0] - base[0];
                let dy = p[1] - base[1];
                (dx * dx + dy * dy).sqrt() + r <= *radius
                    && p[2] - r >= base[2]
                    && p[2] + r <= base[2] + height
            }
            Space::Mill(m) => m.contains(&Vec3::from(*p), r),
        }
    }

    /// The volume, m³.
    fn volume(&self) -> f64 {
        match self {
            Space::Box { lo, hi } => (0..3).map(|k| hi[k] - lo[k]).product(),
            Space::Cylinder { radius, height, .. } => {
                std::f64::consts::PI * radius * radius * height
            }
            Space::Mill(m) => m.free_volume(),
        }
    }
}

/// The spheres placed so far, binned in cubic cells two largest radii wide, so that a sphere
/// can overlap only those in the 27 cells around its own.
struct PlacedGrid {
    /// The cells' edge, m.
    cell: f64,
    /// The centre and radius of each sphere, by cell.
    spheres: HashMap<Cell, Vec<([f64; 3], f64)>>,
}

impl PlacedGrid {
    /// An empty grid of cells `cell` wide.
    fn new(cell: f64) -> PlacedGrid {
        PlacedGrid {
            cell,
            spheres: HashMap::new(),
        }
    }

    /// The cell holding point p.
    fn cell_of(&self, p: &[f64; 3]) -> Cell {
        (
            (p[0] / self.cell).floor() as i64,
            (p[1] / self.cell).floor() as i64,
            (p[2] / self.cell).floor() as i64,
        )
    }

    /// Adds a sphere of radius r at p.
    fn add(&mut self, p: [f64; 3], r: f64) {
        self.spheres
            .entry(self.cell_of(&p))
            .or_default()
            .push((p, r));
    }

    /// Whether a sphere of radius r at p would overlap a placed one.
    fn overlaps(&self, p: &[f64; 3], r: f64) -> bool {
        let (cx, cy, cz) = self.cell_of(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = self.spheres.get(&(cx + dx, cy + dy, cz + dz)) {
                        for (q, rq) in list {
                            let d2 = (p[0] - q[0]).powi(2)
                                + (p[1] - q[1]).powi(2)
                                + (p[2] - q[2]).powi(2);
                            if d2 < (r + rq) * (r + rq) {
                                return true;
                            }
                        }
                    }
                }
            }
        }
        false
    }
}

/// Whether a sphere of radius r at p touches a wall (`contacts`: scratch space).
fn touches_wall(walls: &[WallBody], p: &[f64; 3], r: f64, contacts: &mut Vec<WallContact>) -> bool {
    let c = Vec3::new(p[0], p[1], p[2]);
    walls.iter().any(|w| {
        w.contacts_brute(0.0, &c, r, contacts);
        !contacts.is_empty()
    })
}

/// Random sequential addition; `Err(placed)` when the region is too full.
fn insert(
    count: usize,
    seed: u64,
    rmin: f64,
    rmax: f64,
    space: &Space,
    existing: &[InitialSphere],
    walls: &[WallBody],
) -> std::result::Result<Vec<([f64; 3], f64)>, usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let global_rmax = existing.iter().map(|s| s.radius).fold(rmax, f64::max);
    let mut grid = PlacedGrid::new(2.0 * global_rmax);
    for s in existing {
        grid.add(s.position, s.radius);
    }
    // The count is the user's (a fuzzed 2⁶³ − 1 overflowed the allocation): reserve no more than
    // a region can plausibly take; one that fills up ends the loop below with Err.
    let mut out = Vec::with_capacity(count.min(1 << 20));
    let mut contacts = Vec::new();
    let (lo, hi) = space.bounds();
    for _ in 0..count {
        let r = if rmax > rmin {
            rng.gen_range(rmin..=rmax)
        } else {
            rmin
        };
        let mut done = false;
        for _ in 0..ATTEMPTS_PER_PARTICLE {
            let p = [
                rng.gen_range(lo[0] + r..=(hi[0] - r).max(lo[0] + r)),
                rng.gen_range(lo[1] + r..=(hi[1] - r).max(lo[1] + r)),
                rng.gen_range(lo[2] + r..=(hi[2] - r).max(lo[2] + r)),
            ];
            if !space.holds(&p, r)
                || grid.overlaps(&p, r)
                || touches_wall(walls, &p, r, &mut contacts)
            {
                continue;
            }
            grid.add(p, r);
            out.push((p, r));
            done = true;
            break;
        }
        if !done {
            return Err(out.len());
        }
    }
    Ok(out)
}

//! Voidage ε per cell, the fraction of a cell's volume the gas fills, from the particles in it.
//!
//! Two methods: the seed's (Yuan 1999, §2: "counting the particles in each cell gives its
//! voidage"), which puts a sphere's whole volume in the cell holding its centre; and the default,
//! which puts in each cell the part of the sphere's volume that lies in it. The default splits
//! the sphere by the cell planes one axis at a time with the exact volume of a spherical slab and
//! takes the product of the three axes' fractions: exact when a sphere crosses cell planes along
//! one axis only, a close approximation at cell edges and corners, and always conserving the
//! sphere's volume (the fractions along each axis sum to 1). It keeps ε continuous as a sphere
//! crosses a cell plane, where counting jumps by V_p/V_cell.

use super::grid::Grid;

pub use crate::case::schema::Method;

/// The smallest voidage a cell is given. Counting can put more solid than a cell holds into a
/// small cell (several centres in it); the floor keeps the pressure equation's coefficients and
/// the dense-branch drag finite there. A random close packing is ε ≈ 0.36, well above it.
pub const MIN_VOIDAGE: f64 = 0.2;

/// The fraction of a sphere of radius r centred at 0 that lies below the plane at s:
/// the spherical cap of height h = r + s holds π h² (3r − h)/3, i.e. (1 + t)² (2 − t)/4, t = s/r.
#[inline(always)]
fn below(s: f64, r: f64) -> f64 {
    let t = (s / r).clamp(-1.0, 1.0);
    0.25 * (1.0 + t) * (1.0 + t) * (2.0 - t)
}

/// Solid volume per cell, m³, of spheres at `pos` with radii `radius`.
pub fn solid_volume(
    grid: &Grid,
    method: Method,
    pos: &[[f64; 3]],
    radius: &[f64],
    out: &mut [f64],
) {
    out.iter_mut().for_each(|v| *v = 0.0);
    for (x, &r) in pos.iter().zip(radius) {
        let vol = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        match method {
            Method::Count => out[grid.cell_of(x)] += vol,
            Method::Volume => {
                // Per axis: the cells the sphere reaches and its fraction in each (what lies
                // beyond the grid is counted in the outermost cell).
                let mut first = [0usize; 3];
                let mut frac = [[0.0f64; 4]; 3];
                let mut count = [0usize; 3];
                for a in 0..3 {
                    let h = grid.h[a];
                    let s = |x: f64| (x - grid.origin[a]) / h;
                    let last = grid.n[a] - 1;
                    let lo = (s(x[a] - r).floor().max(0.0) as usize).min(last);
                    let hi = (s(x[a] + r).floor().max(0.0) as usize).min(last);
                    // A sphere spans at most 4 cells along an axis when d ≤ 3h; in finer cells
                    // (which make little sense for volume averaging) it is counted along it.
                    if hi - lo >= 4 {
                        first[a] = (s(x[a]).floor().max(0.0) as usize).min(last);
                        frac[a][0] = 1.0;
                        count[a] = 1;
                        continue;
                    }
                    first[a] = lo;
                    count[a] = hi - lo + 1;
                    let mut prev = 0.0;
                    for (m, f) in frac[a].iter_mut().take(count[a]).enumerate() {
                        let i = lo + m;
                        let upper = if i == last {
                            1.0
                        } else {
                            below(grid.origin[a] + (i + 1) as f64 * h - x[a], r)
                        };
                        *f = upper - prev;
                        prev = upper;
                    }
                }
                for k in 0..count[2] {
                    for j in 0..count[1] {
                        let fjk = frac[1][j] * frac[2][k];
                        for (i, fi) in frac[0].iter().take(count[0]).enumerate() {
                            let c = grid.cell(first[0] + i, first[1] + j, first[2] + k);
                            out[c] += vol * fi * fjk;
                        }
                    }
                }
            }
        }
    }
}

/// Voidage per cell from the solid volume per cell.
pub fn voidage_from_solid(grid: &Grid, solid: &[f64], eps: &mut [f64]) {
    let v = grid.cell_volume();
    for (e, s) in eps.iter_mut().zip(solid) {
        *e = (1.0 - s / v).max(MIN_VOIDAGE);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Grid {
        Grid {
            origin: [0.0; 3],
            h: [0.01; 3],
            n: [3, 3, 3],
        }
    }

    #[test]
    fn both_methods_conserve_the_solid_volume() {
        let g = grid();
        let pos = [[0.0101, 0.015, 0.0195], [0.025, 0.005, 0.011]];
        let r = [0.0045, 0.003];
        let total: f64 = r
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .sum();
        for m in [Method::Volume, Method::Count] {
            let mut out = vec![0.0; g.cells()];
            solid_volume(&g, m, &pos, &r, &mut out);
            assert!(
                (out.iter().sum::<f64>() / total - 1.0).abs() < 1e-12,
                "{m:?}"
            );
        }
    }

    /// A sphere cut in half by a cell plane puts half its volume on each side.
    #[test]
    fn a_sphere_on_a_plane_is_split_in_half() {
        let g = grid();
        let mut out = vec![0.0; g.cells()];
        solid_volume(
            &g,
            Method::Volume,
            &[[0.01, 0.015, 0.015]],
            &[0.004],
            &mut out,
        );
        let a = out[g.cell(0, 1, 1)];
        let b = out[g.cell(1, 1, 1)];
        assert!((a - b).abs() < 1e-18 && a > 0.0);
        assert!(((a + b) / out.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}

//! The gas grid: uniform Cartesian cells with staggered (MAC, Harlow & Welch 1965) velocities.
//!
//! Cell (i, j, k) spans `origin + (i, j, k)·h` to `origin + (i+1, j+1, k+1)·h`; pressure and
//! voidage live at cell centres, the velocity component along axis a on the faces normal to a
//! (n_a + 1 of them along a). z points up: the inlet is the bottom face, the outlet the top.

/// A uniform grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Lower corner, m.
    pub origin: [f64; 3],
    /// Cell size along x, y, z, m.
    pub h: [f64; 3],
    /// Cells along x, y, z.
    pub n: [usize; 3],
}

/// Up to eight points of a grid and their trilinear weights (summing to 1).
#[derive(Clone, Copy, Debug, Default)]
pub struct Stencil {
    /// Indices into the array the stencil was made for (cells or one axis's faces).
    pub index: [usize; 8],
    /// Weights.
    pub weight: [f64; 8],
}

impl Grid {
    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Volume of a cell, m³.
    pub fn cell_volume(&self) -> f64 {
        self.h[0] * self.h[1] * self.h[2]
    }

    /// Area of a face normal to `axis`, m².
    pub fn face_area(&self, axis: usize) -> f64 {
        self.h[(axis + 1) % 3] * self.h[(axis + 2) % 3]
    }

    /// The index of cell (i, j, k), x fastest.
    #[inline(always)]
    pub fn cell(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.n[0] * (j + self.n[1] * k)
    }

    /// How many faces normal to `axis` lie along each direction.
    #[inline(always)]
    pub fn face_dims(&self, axis: usize) -> [usize; 3] {
        let mut d = self.n;
        d[axis] += 1;
        d
    }

    /// Number of faces normal to `axis`.
    pub fn faces(&self, axis: usize) -> usize {
        let d = self.face_dims(axis);
        d[0] * d[1] * d[2]
    }

    /// The index of face (i, j, k) normal to `axis` (face i along `axis` lies at `origin + i·h`).
    #[inline(always)]
    pub fn face(&self, axis: usize, i: usize, j: usize, k: usize) -> usize {
        let d = self.face_dims(axis);
        i + d[0] * (j + d[1] * k)
    }

    /// The cell holding point `x`, clamped to the grid.
    #[inline(always)]
    pub fn cell_of(&self, x: &[f64; 3]) -> usize {
        let mut c = [0usize; 3];
        for a in 0..3 {
            let s = ((x[a] - self.origin[a]) / self.h[a]).floor();
            c[a] = if s < 0.0 {
                0
            } else {
                (s as usize).min(self.n[a] - 1)
            };
        }
        self.cell(c[0], c[1], c[2])
    }

    /// Trilinear weights at `x` over cell centres (`axis` = None) or over the faces normal to
    /// `axis`. Beyond the outermost points the value of the nearest one is taken (the weights
    /// still sum to 1, so what is spread with a stencil is conserved).
    pub fn stencil(&self, axis: Option<usize>, x: &[f64; 3]) -> Stencil {
        let dims = match axis {
            Some(a) => self.face_dims(a),
            None => self.n,
        };
        // Per axis: the lower point, the step to the upper one (0 where clamped) and the
        // fraction of the way to it. s > 0 in the middle branch, so truncation is the floor.
        let mut lo = [0usize; 3];
        let mut step = [0usize; 3];
        let mut t = [0.0f64; 3];
        for d in 0..3 {
            let offset = if axis == Some(d) { 0.0 } else { 0.5 };
            let s = (x[d] - self.origin[d]) / self.h[d] - offset;
            let m = dims[d];
            if m == 1 || s <= 0.0 {
                (lo[d], step[d], t[d]) = (0, 0, 0.0);
            } else if s >= (m - 1) as f64 {
                (lo[d], step[d], t[d]) = (m - 1, 0, 0.0);
            } else {
                let i0 = s as usize;
                (lo[d], step[d], t[d]) = (i0, 1, s - i0 as f64);
            }
        }
        let stride = [1, dims[0], dims[0] * dims[1]];
        let base = lo[0] + stride[1] * lo[1] + stride[2] * lo[2];
        let off = [step[0], step[1] * stride[1], step[2] * stride[2]];
        let w = |d: usize, up: usize| if up == 1 { t[d] } else { 1.0 - t[d] };
        let mut st = Stencil::default();
        for corner in 0..8 {
            let (bx, by, bz) = (corner & 1, corner >> 1 & 1, corner >> 2 & 1);
            st.index[corner] = base + bx * off[0] + by * off[1] + bz * off[2];
            st.weight[corner] = w(0, bx) * w(1, by) * w(2, bz);
        }
        st
    }

    /// The centre of the grid's bottom face (x, y) and its width along x and y, m.
    pub fn footprint(&self) -> ([f64; 2], [f64; 2]) {
        let w = [self.n[0] as f64 * self.h[0], self.n[1] as f64 * self.h[1]];
        (
            [self.origin[0] + 0.5 * w[0], self.origin[1] + 0.5 * w[1]],
            w,
        )
    }
}

impl Stencil {
    /// Σ wₖ f[indexₖ].
    #[inline(always)]
    pub fn apply(&self, f: &[f64]) -> f64 {
        let mut s = 0.0;
        for c in 0..8 {
            s += self.weight[c] * f[self.index[c]];
        }
        s
    }

    /// f[indexₖ] += wₖ v.
    #[inline(always)]
    pub fn spread(&self, f: &mut [f64], v: f64) {
        for c in 0..8 {
            f[self.index[c]] += self.weight[c] * v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Grid {
        Grid {
            origin: [0.0, 0.0, 0.0],
            h: [0.1, 0.2, 0.1],
            n: [4, 1, 3],
        }
    }

    #[test]
    fn stencil_interpolates_linear_fields_exactly_inside() {
        let g = grid();
        // u on x-faces = 2 x + 3 z.
        let d = g.face_dims(0);
        let mut f = vec![0.0; g.faces(0)];
        for k in 0..d[2] {
            for i in 0..d[0] {
                f[g.face(0, i, 0, k)] = 2.0 * (i as f64 * 0.1) + 3.0 * ((k as f64 + 0.5) * 0.1);
            }
        }
        let x = [0.237, 0.05, 0.17];
        let s = g.stencil(Some(0), &x);
        assert!((s.apply(&f) - (2.0 * 0.237 + 3.0 * 0.17)).abs() < 1e-12);
        assert!((s.weight.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn stencil_clamps_and_conserves_at_the_edges() {
        let g = grid();
        let s = g.stencil(None, &[0.01, 0.19, 0.29]);
        assert!((s.weight.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        let mut f = vec![0.0; g.cells()];
        s.spread(&mut f, 2.0);
        assert!((f.iter().sum::<f64>() - 2.0).abs() < 1e-14);
        assert_eq!(g.cell_of(&[-1.0, 5.0, 0.29]), g.cell(0, 0, 2));
    }
}

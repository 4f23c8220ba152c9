//! The pressure equation's solver: conjugate gradients preconditioned by a modified incomplete
//! Cholesky factorisation, MIC(0) (Gustafsson 1978; the 7-point form of Bridson, *Fluid
//! Simulation for Computer Graphics*, 2nd ed. 2015, §5.4), plus a coarse correction with one
//! unknown per row of cells (an additive two-level preconditioner, e.g. Saad, *Iterative Methods
//! for Sparse Linear Systems*, 2nd ed. 2003, §14.3): M⁻¹ = M_MIC⁻¹ + P (Pᵀ A P)⁻¹ Pᵀ, P the
//! piecewise-constant prolongation from rows to cells, Pᵀ A P tridiagonal and solved exactly.
//! A bed is a tall column whose slowest pressure modes are nearly uniform across each row and
//! vary along the height; MIC(0) alone needs ~440 iterations on a 3 × 3 × 1900 column, the
//! coarse rows remove those modes.
//!
//! The matrix is the 7-point stencil of a variable-coefficient Poisson operator on the grid's
//! cells: A(c, c) = `diag[c]`, A(c, c + e_a) = −`off[a][c]` (symmetric, the coupling of cell c with
//! its neighbour along +a; zero across walls and past the last cell). MIC(0) keeps the row sums
//! of the factorisation (τ = 0.97 of the dropped fill is moved to the diagonal), which makes the
//! iteration count grow like √N on tall beds where plain Jacobi grows like N.

use super::grid::Grid;

/// How much of the dropped fill MIC(0) moves to the diagonal (Bridson's τ).
const TAU: f64 = 0.97;
/// A pivot below this fraction of the diagonal falls back to the diagonal (Bridson's σ).
const SIGMA: f64 = 0.25;

/// A symmetric 7-point matrix on the cells and the solver's work arrays.
#[derive(Clone, Debug, Default)]
pub struct Poisson {
    /// Diagonal.
    pub diag: Vec<f64>,
    /// Coupling with the neighbour along +x, +y, +z (A(c, c+e) = −off).
    pub off: [Vec<f64>; 3],
    precon: Vec<f64>,
    /// The rows' tridiagonal Pᵀ A P: diagonal, coupling with the row above, Thomas factors.
    coarse_diag: Vec<f64>,
    coarse_off: Vec<f64>,
    coarse_c: Vec<f64>,
    coarse_y: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    s: Vec<f64>,
    q: Vec<f64>,
}

/// The outcome of a solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveStats {
    /// Iterations taken.
    pub iterations: usize,
    /// Final ‖b − A x‖ / `scale`.
    pub residual: f64,
    /// Whether the tolerance was reached.
    pub converged: bool,
}

impl Poisson {
    /// Zeroed arrays for `grid`.
    pub fn new(grid: &Grid) -> Poisson {
        let n = grid.cells();
        Poisson {
            diag: vec![0.0; n],
            off: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            precon: vec![0.0; n],
            coarse_diag: vec![0.0; grid.n[2]],
            coarse_off: vec![0.0; grid.n[2]],
            coarse_c: vec![0.0; grid.n[2]],
            coarse_y: vec![0.0; grid.n[2]],
            r: vec![0.0; n],
            z: vec![0.0; n],
            s: vec![0.0; n],
            q: vec![0.0; n],
        }
    }

    /// y = A x.
    fn apply(&self, g: &Grid, x: &[f64], y: &mut [f64]) {
        let st = [1, g.n[0], g.n[0] * g.n[1]];
        for (c, yc) in y.iter_mut().enumerate() {
            *yc = self.diag[c] * x[c];
        }
        for a in 0..3 {
            let off = &self.off[a];
            for c in 0..x.len() - st[a].min(x.len()) {
                let o = off[c];
                if o != 0.0 {
                    y[c] -= o * x[c + st[a]];
                    y[c + st[a]] -= o * x[c];
                }
            }
        }
    }

    /// The MIC(0) factor (`precon[c]` = 1/√(pivot of c), cells in index order) and the rows'
    /// coarse matrix.
    fn factor(&mut self, g: &Grid) {
        let st = [1, g.n[0], g.n[0] * g.n[1]];
        let n = self.diag.len();
        for c in 0..n {
            let mut e = self.diag[c];
            for (a, &sa) in st.iter().enumerate() {
                if c < sa {
                    continue;
                }
                let b = c - sa;
                let o = self.off[a][b];
                if o == 0.0 {
                    continue;
                }
                let pb = self.precon[b];
                e -= (o * pb) * (o * pb);
                // The fill from b's other couplings that the factor drops, moved to the diagonal.
                let other: f64 = (0..3).filter(|&d| d != a).map(|d| self.off[d][b]).sum();
                e -= TAU * o * other * pb * pb;
            }
            if e < SIGMA * self.diag[c] {
                e = self.diag[c];
            }
            self.precon[c] = if e > 0.0 { 1.0 / e.sqrt() } else { 0.0 };
        }
        // Pᵀ A P: a row's entry sums A over its cells; the in-row couplings count twice.
        let row = g.n[0] * g.n[1];
        for k in 0..g.n[2] {
            let cells = k * row..(k + 1) * row;
            let mut d: f64 = self.diag[cells.clone()].iter().sum();
            d -= 2.0 * self.off[0][cells.clone()].iter().sum::<f64>();
            d -= 2.0 * self.off[1][cells.clone()].iter().sum::<f64>();
            self.coarse_diag[k] = d;
            self.coarse_off[k] = -self.off[2][cells].iter().sum::<f64>();
        }
    }

    /// y = (Pᵀ A P)⁻¹ y in place (Thomas algorithm on the rows' tridiagonal system).
    fn coarse_solve(&mut self) {
        let n = self.coarse_diag.len();
        let (d, o, c, y) = (
            &self.coarse_diag,
            &self.coarse_off,
            &mut self.coarse_c,
            &mut self.coarse_y,
        );
        c[0] = o[0] / d[0];
        y[0] /= d[0];
        for k in 1..n {
            let m = d[k] - o[k - 1] * c[k - 1];
            c[k] = o[k] / m;
            y[k] = (y[k] - o[k - 1] * y[k - 1]) / m;
        }
        for k in (0..n - 1).rev() {
            y[k] -= c[k] * y[k + 1];
        }
    }

    /// z = M⁻¹ r: the MIC(0) factorisation L Lᵀ's solve plus the rows' coarse correction.
    fn precondition(&mut self, g: &Grid) {
        let st = [1, g.n[0], g.n[0] * g.n[1]];
        let n = self.diag.len();
        let (r, z, q, p) = (&self.r, &mut self.z, &mut self.q, &self.precon);
        for c in 0..n {
            let mut t = r[c];
            for (off, &sa) in self.off.iter().zip(&st) {
                if c >= sa {
                    let b = c - sa;
                    t += off[b] * p[b] * q[b];
                }
            }
            q[c] = t * p[c];
        }
        for c in (0..n).rev() {
            let mut t = q[c];
            for a in 0..3 {
                if c + st[a] < n {
                    t += self.off[a][c] * p[c] * z[c + st[a]];
                }
            }
            z[c] = t * p[c];
        }
        let row = g.n[0] * g.n[1];
        for k in 0..g.n[2] {
            self.coarse_y[k] = self.r[k * row..(k + 1) * row].iter().sum();
        }
        self.coarse_solve();
        for k in 0..g.n[2] {
            let y = self.coarse_y[k];
            self.z[k * row..(k + 1) * row]
                .iter_mut()
                .for_each(|v| *v += y);
        }
    }

    /// Solves A x = b from the initial guess in `x` to ‖r‖ ≤ tol · `scale` or `max_iter`
    /// iterations. `scale` sets what the residual is small against: ‖b‖ alone would ask for
    /// round-off accuracy when the right side nearly cancels (a steady flow), so the caller
    /// passes the size of the terms that make b up.
    pub fn solve(
        &mut self,
        g: &Grid,
        b: &[f64],
        x: &mut [f64],
        tol: f64,
        scale: f64,
        max_iter: usize,
    ) -> SolveStats {
        let n = b.len();
        let bnorm = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(scale);
        if bnorm == 0.0 {
            x.iter_mut().for_each(|v| *v = 0.0);
            return SolveStats {
                iterations: 0,
                residual: 0.0,
                converged: true,
            };
        }
        self.factor(g);
        let mut ax = std::mem::take(&mut self.s);
        self.apply(g, x, &mut ax);
        for c in 0..n {
            self.r[c] = b[c] - ax[c];
        }
        self.s = ax;
        let mut rnorm = self.r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if rnorm <= tol * bnorm {
            return SolveStats {
                iterations: 0,
                residual: rnorm / bnorm,
                converged: true,
            };
        }
        self.precondition(g);
        self.s.copy_from_slice(&self.z);
        let mut rho: f64 = self.z.iter().zip(&self.r).map(|(a, b)| a * b).sum();
        let mut it = 0;
        while it < max_iter {
            it += 1;
            let mut q = std::mem::take(&mut self.q);
            self.apply(g, &self.s, &mut q);
            let sq: f64 = self.s.iter().zip(&q).map(|(a, b)| a * b).sum();
            let alpha = rho / sq;
            for c in 0..n {
                x[c] += alpha * self.s[c];
                self.r[c] -= alpha * q[c];
            }
            self.q = q;
            rnorm = self.r.iter().map(|v| v * v).sum::<f64>().sqrt();
            if rnorm <= tol * bnorm {
                break;
            }
            self.precondition(g);
            let rho_new: f64 = self.z.iter().zip(&self.r).map(|(a, b)| a * b).sum();
            let beta = rho_new / rho;
            rho = rho_new;
            for c in 0..n {
                self.s[c] = self.z[c] + beta * self.s[c];
            }
        }
        SolveStats {
            iterations: it,
            residual: rnorm / bnorm,
            converged: rnorm <= tol * bnorm,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3-D Laplacian with a Dirichlet top: the solver must reproduce x from b = A x.
    #[test]
    fn solves_a_variable_coefficient_poisson_problem() {
        let g = Grid {
            origin: [0.0; 3],
            h: [1.0; 3],
            n: [5, 3, 40],
        };
        let mut m = Poisson::new(&g);
        for k in 0..g.n[2] {
            for j in 0..g.n[1] {
                for i in 0..g.n[0] {
                    let c = g.cell(i, j, k);
                    let coef = 1.0 + 0.5 * ((i + 2 * j + 3 * k) % 5) as f64;
                    if i + 1 < g.n[0] {
                        m.off[0][c] = coef;
                    }
                    if j + 1 < g.n[1] {
                        m.off[1][c] = coef;
                    }
                    if k + 1 < g.n[2] {
                        m.off[2][c] = coef;
                    }
                }
            }
        }
        let st = [1, g.n[0], g.n[0] * g.n[1]];
        let n = g.cells();
        for (off, &sa) in m.off.iter().zip(&st) {
            for (c, &o) in off.iter().enumerate() {
                m.diag[c] += o;
                if o != 0.0 {
                    m.diag[c + sa] += o;
                }
            }
        }
        for j in 0..g.n[1] {
            for i in 0..g.n[0] {
                m.diag[g.cell(i, j, g.n[2] - 1)] += 2.0;
            }
        }
        let want: Vec<f64> = (0..n).map(|c| ((c * 7) % 11) as f64 - 5.0).collect();
        let mut b = vec![0.0; n];
        m.apply(&g, &want, &mut b);
        let mut x = vec![0.0; n];
        let s = m.solve(&g, &b, &mut x, 1e-12, 0.0, 500);
        assert!(s.converged, "{s:?}");
        assert!(s.iterations < 100, "{s:?}");
        let err = x
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-8, "max error {err}");
    }

    /// A point source in a tall 3 × 3 × 1900 column: MIC(0) alone needs ~440 iterations, the
    /// rows' coarse correction brings it to ~20.
    #[test]
    fn a_tall_column_converges_in_few_iterations() {
        let g = Grid {
            origin: [0.0; 3],
            h: [1.0; 3],
            n: [3, 3, 1900],
        };
        let mut m = Poisson::new(&g);
        let st = [1, g.n[0], g.n[0] * g.n[1]];
        for k in 0..g.n[2] {
            for j in 0..g.n[1] {
                for i in 0..g.n[0] {
                    let c = g.cell(i, j, k);
                    if i + 1 < g.n[0] {
                        m.off[0][c] = 1.0;
                    }
                    if j + 1 < g.n[1] {
                        m.off[1][c] = 1.0;
                    }
                    if k + 1 < g.n[2] {
                        m.off[2][c] = 1.0;
                    }
                }
            }
        }
        let n = g.cells();
        for (off, &sa) in m.off.iter().zip(&st) {
            for (c, &o) in off.iter().enumerate() {
                m.diag[c] += o;
                if o != 0.0 {
                    m.diag[c + sa] += o;
                }
            }
        }
        for j in 0..g.n[1] {
            for i in 0..g.n[0] {
                m.diag[g.cell(i, j, g.n[2] - 1)] += 2.0;
            }
        }
        let mut b = vec![0.0; n];
        b[g.cell(1, 1, 900)] = 1.0;
        let mut x = vec![0.0; n];
        let s = m.solve(&g, &b, &mut x, 1e-8, 0.0, 5000);
        assert!(s.converged && s.iterations < 40, "{s:?}");
    }
}

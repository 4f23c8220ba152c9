//! Neighbour search: a cell grid and a Verlet list with a skin, rebuilt when some particle has
//! moved more than half the skin since the last build.
//!
//! Every build also sorts the particles by cell, so neighbours in space are neighbours in memory.
//! The list is a half list in compressed rows: row i holds the j > i within r_i + r_j + skin.
//! With the particles sorted by cell and the cells visited in a forward half-stencil, every j of
//! row i is larger than i and each row comes out sorted, whatever the number of threads.

use rayon::prelude::*;

/// Rows of particles handled together; fixed so that results never depend on the thread count.
pub const BLOCK: usize = 512;

/// Rows per block of the pair-force pass, a function of the particle count only (never of the
/// thread count, so that sums keep their order). Large blocks keep most partners j inside the
/// block, where their share is added directly; about 8 blocks leave work for every thread of a
/// small machine (docs/performance.md has the measurement behind the 8).
pub fn pair_block(n: usize) -> usize {
    (n / 8).clamp(256, 4096).next_multiple_of(64)
}

/// A uniform cell grid over the particles' bounding box.
#[derive(Clone, Debug)]
pub struct CellGrid {
    lo: [f64; 3],
    inv_cell: f64,
    dims: [usize; 3],
}

impl CellGrid {
    /// A grid with cells at least `cell` wide over the points, with at most ~2 cells per point
    /// (cells are enlarged when the points are spread far apart).
    pub fn new(pos: &[[f64; 3]], cell: f64) -> CellGrid {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in pos {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if pos.is_empty() {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        let cap = (2 * pos.len()).clamp(64, 1 << 24) as f64;
        let mut cell = cell.max(1e-12);
        loop {
            let n: f64 = (0..3)
                .map(|k| ((hi[k] - lo[k]) / cell).floor() + 1.0)
                .product();
            if n <= cap {
                break;
            }
            cell *= 1.26;
        }
        let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / cell).floor() as usize) + 1);
        CellGrid {
            lo,
            inv_cell: 1.0 / cell,
            dims,
        }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Whether the grid has no cells (never: a grid has at least one).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn coords(&self, p: &[f64; 3]) -> [usize; 3] {
        [0, 1, 2].map(|k| {
            let c = ((p[k] - self.lo[k]) * self.inv_cell).floor();
            (c.max(0.0) as usize).min(self.dims[k] - 1)
        })
    }

    /// Linear index of the cell holding p (x fastest).
    pub fn index(&self, p: &[f64; 3]) -> usize {
        let c = self.coords(p);
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }
}

/// The result of a build: the new particle order and the list in that order.
#[derive(Clone, Debug, Default)]
pub struct PairList {
    /// Row starts (len n + 1) into `j`.
    pub row_start: Vec<u32>,
    /// The partner j of each pair (j > row).
    pub j: Vec<u32>,
    /// Rows per block of the pair-force pass ([`pair_block`]).
    pub block: usize,
    /// For each particle k, the pairs whose row lies in another pair block than k (their share
    /// for k is stored and gathered): starts (len n + 1) into `rev_pair`.
    pub rev_start: Vec<u32>,
    /// Where the share of each such pair is stored, grouped by partner, in pair order. The
    /// shares are stored compactly: the pairs that cross a block, numbered in pair order, so
    /// that a block writes its shares one after the other.
    pub rev_pair: Vec<u32>,
    /// For each pair block, the number of crossing pairs before it (len blocks + 1): its shares
    /// are `cross_start[b]..cross_start[b + 1]`.
    pub cross_start: Vec<u32>,
}

impl PairList {
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.j.len()
    }

    /// Whether the list is empty.
    pub fn is_empty(&self) -> bool {
        self.j.is_empty()
    }

    /// The pair index of (i, j), i < j, if listed.
    pub fn find(&self, i: usize, j: u32) -> Option<usize> {
        let (a, b) = (self.row_start[i] as usize, self.row_start[i + 1] as usize);
        self.j[a..b].binary_search(&j).ok().map(|k| a + k)
    }
}

/// The order that sorts particles by cell (stable: ties keep their current order).
pub fn cell_order(grid: &CellGrid, pos: &[[f64; 3]]) -> Vec<u32> {
    let cells: Vec<u32> = pos.iter().map(|p| grid.index(p) as u32).collect();
    let mut count = vec![0u32; grid.len() + 1];
    for &c in &cells {
        count[c as usize + 1] += 1;
    }
    for k in 1..count.len() {
        count[k] += count[k - 1];
    }
    let mut order = vec![0u32; pos.len()];
    for (i, &c) in cells.iter().enumerate() {
        order[count[c as usize] as usize] = i as u32;
        count[c as usize] += 1;
    }
    order
}

/// Builds the half list for particles already sorted by cell of `grid`.
pub fn build(grid: &CellGrid, pos: &[[f64; 3]], radius: &[f64], skin: f64) -> PairList {
    let n = pos.len();
    let ncell = grid.len();
    let cell_of: Vec<u32> = pos.iter().map(|p| grid.index(p) as u32).collect();
    let cell_start = cell_starts(&cell_of, ncell);
    let [nx, ny, nz] = grid.dims;
    let stencil = forward_stencil(grid.dims);
    let blocks: Vec<(Vec<u32>, Vec<u32>)> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|b| {
            let lo = b * BLOCK;
            let hi = (lo + BLOCK).min(n);
            let mut counts = Vec::with_capacity(hi - lo);
            let mut js = Vec::new();
            for i in lo..hi {
                let before = js.len();
                let c = cell_of[i] as usize;
                let (cx, cy, cz) = (c % nx, (c / nx) % ny, c / (nx * ny));
                let pi = pos[i];
                let ri = radius[i] + skin;
                // Each j is written and kept by advancing the length, not by a branch: whether
                // a j in the stencil lies within the cut is a coin toss in a dense bed, and a
                // mispredicted branch waits for the distance (the pair pass does the same).
                let visit = |cell: usize, from: usize, js: &mut Vec<u32>| {
                    for j in from.max(cell_start[cell] as usize)..cell_start[cell + 1] as usize {
                        let dx = pos[j][0] - pi[0];
                        let dy = pos[j][1] - pi[1];
                        let dz = pos[j][2] - pi[2];
                        let cut = ri + radius[j];
                        let within = dx * dx + dy * dy + dz * dz < cut * cut;
                        js.push(j as u32);
                        js.truncate(js.len() - usize::from(!within));
                    }
                };
                visit(c, i + 1, &mut js);
                for &(dx, dy, dz) in &stencil {
                    let (x, y, z) = (cx as i64 + dx, cy as i64 + dy, cz as i64 + dz);
                    if x < 0 || y < 0 || z < 0 || x >= nx as i64 || y >= ny as i64 || z >= nz as i64
                    {
                        continue;
                    }
                    let cell = x as usize + nx * (y as usize + ny * z as usize);
                    visit(cell, 0, &mut js);
                }
                counts.push((js.len() - before) as u32);
            }
            (counts, js)
        })
        .collect();
    let (row_start, j) = compress_rows(n, blocks);
    with_cross_index(n, row_start, j)
}

/// Where each cell's particles start (len cells + 1), for particles sorted by cell.
fn cell_starts(cell_of: &[u32], ncell: usize) -> Vec<u32> {
    let mut cell_start = vec![0u32; ncell + 1];
    for &c in cell_of {
        cell_start[c as usize + 1] += 1;
    }
    for k in 1..=ncell {
        cell_start[k] += cell_start[k - 1];
    }
    cell_start
}

/// The forward half of the 26 neighbouring cells: every cell with a larger linear index, in the
/// order of that index.
fn forward_stencil(dims: [usize; 3]) -> Vec<(i64, i64, i64)> {
    let [nx, ny, _] = dims;
    let mut stencil = Vec::new();
    for dz in -1i64..=1 {
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                let lin = dx + nx as i64 * (dy + ny as i64 * dz);
                if lin > 0 {
                    stencil.push((dx, dy, dz));
                }
            }
        }
    }
    stencil.sort_by_key(|&(dx, dy, dz)| dx + nx as i64 * (dy + ny as i64 * dz));
    stencil
}

/// The compressed rows (`row_start`, `j`) of the `n` particles from each block's row lengths and
/// partners, in block order.
fn compress_rows(n: usize, blocks: Vec<(Vec<u32>, Vec<u32>)>) -> (Vec<u32>, Vec<u32>) {
    let mut row_start = Vec::with_capacity(n + 1);
    row_start.push(0u32);
    let mut j = Vec::with_capacity(blocks.iter().map(|b| b.1.len()).sum());
    for (counts, js) in blocks {
        for c in counts {
            row_start.push(row_start.last().copied().unwrap_or(0) + c);
        }
        j.extend_from_slice(&js);
    }
    (row_start, j)
}

/// The half list of the compressed rows, with the reverse index of the pairs that cross a pair
/// block.
fn with_cross_index(n: usize, row_start: Vec<u32>, j: Vec<u32>) -> PairList {
    // Reverse index of the pairs that cross a pair block: for each partner, in pair order.
    let block = pair_block(n);
    let crosses = |row: usize, jj: u32| row / block != jj as usize / block;
    let mut rev_start = vec![0u32; n + 1];
    for row in 0..n {
        for &jj in &j[row_start[row] as usize..row_start[row + 1] as usize] {
            if crosses(row, jj) {
                rev_start[jj as usize + 1] += 1;
            }
        }
    }
    for k in 1..=n {
        rev_start[k] += rev_start[k - 1];
    }
    let mut fill = rev_start.clone();
    let mut rev_pair = vec![0u32; rev_start[n] as usize];
    let mut cross_start = vec![0u32];
    let mut slot = 0u32;
    for row in 0..n {
        for &jj in &j[row_start[row] as usize..row_start[row + 1] as usize] {
            if crosses(row, jj) {
                rev_pair[fill[jj as usize] as usize] = slot;
                fill[jj as usize] += 1;
                slot += 1;
            }
        }
        if (row + 1) % block == 0 || row + 1 == n {
            cross_start.push(slot);
        }
    }
    PairList {
        row_start,
        j,
        block,
        rev_start,
        rev_pair,
        cross_start,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_list_equals_brute_force() {
        // A deterministic cloud of points (LCG).
        let mut s = 12345u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 3000;
        let mut pos: Vec<[f64; 3]> = (0..n).map(|_| [rnd(), rnd() * 0.5, rnd() * 0.3]).collect();
        let radius: Vec<f64> = (0..n).map(|_| 0.01 + 0.01 * rnd()).collect();
        let skin = 0.004;
        let grid = CellGrid::new(&pos, 2.0 * 0.02 + skin);
        let order = cell_order(&grid, &pos);
        pos = order.iter().map(|&k| pos[k as usize]).collect();
        let radius: Vec<f64> = order.iter().map(|&k| radius[k as usize]).collect();
        let list = build(&grid, &pos, &radius, skin);
        let mut brute = 0;
        for i in 0..n {
            for j in i + 1..n {
                let d2: f64 = (0..3).map(|k| (pos[i][k] - pos[j][k]).powi(2)).sum();
                let cut = radius[i] + radius[j] + skin;
                if d2 < cut * cut {
                    brute += 1;
                    assert!(list.find(i, j as u32).is_some(), "missing pair {i} {j}");
                }
            }
        }
        assert_eq!(brute, list.len());
        // The crossing pairs in pair order: each one's slot, and each block's first.
        let mut partner_of_slot = Vec::new();
        let mut firsts = vec![0];
        for i in 0..n {
            for p in list.row_start[i]..list.row_start[i + 1] {
                let j = list.j[p as usize] as usize;
                if i / list.block != j / list.block {
                    partner_of_slot.push(j);
                }
            }
            if (i + 1) % list.block == 0 || i + 1 == n {
                firsts.push(partner_of_slot.len() as u32);
            }
        }
        assert!(!partner_of_slot.is_empty(), "no pair crosses a block");
        assert_eq!(partner_of_slot.len(), list.rev_pair.len());
        assert_eq!(firsts, list.cross_start);
        // Every particle's slots are its own crossing pairs, in pair order.
        for k in 0..n {
            let slots = &list.rev_pair[list.rev_start[k] as usize..list.rev_start[k + 1] as usize];
            assert!(slots.windows(2).all(|w| w[0] < w[1]));
            for &q in slots {
                assert_eq!(partner_of_slot[q as usize], k);
            }
        }
    }
}

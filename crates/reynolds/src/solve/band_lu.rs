//! Band LU factorisation with partial pivoting, for the non-symmetric systems of the
//! mass-conserving film (pressure where the film is full, oil content where it is not).
//!
//! The mixed system has the 5-point pattern of the Reynolds matrix, so in the θ-major
//! numbering it is a band of half-width `b = n_z − 2` on both sides, in the z-major one of
//! `n_theta/2 + 1` (the half ring has no wrap-around); the narrower is used, through a
//! permutation of the unknowns that callers never see. Row interchanges
//! widen the upper band to `2b`; each row stores columns `r − b ..= r + 2b`, so a row swap
//! within the pivot window moves whole rows without shifting. Sequential and in a fixed
//! order: the same bits for any thread count.

use super::{check_memory, FACTOR_BYTES_LIMIT};
use crate::error::{Error, Result};
use crate::grid::Grid;

/// An `n × n` band matrix with `kl = ku = b`, factorised in place as `P A = L U`.
#[derive(Debug, Clone)]
pub struct BandLu {
    n: usize,
    b: usize,
    /// Band position of each unknown (`Grid::unknown` numbering).
    pos: Vec<usize>,
    /// `pos` is the identity (the θ-major numbering): no permutation in the solves.
    identity: bool,
    /// Last nonzero column of each row of `U` (row interchanges widen it up to `2b`).
    ext: Vec<usize>,
    /// Row width `3b + 1`: row `r` holds columns `r − b ..= r + 2b`.
    w: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
    factorized: bool,
    /// Scratch reused from call to call: each column's largest entry (`factorize`) and a
    /// right-hand side in the band's numbering (the solves, when `pos` permutes).
    col_scale: Vec<f64>,
    permuted: Vec<f64>,
}

impl BandLu {
    /// Storage for the unknowns of `grid`; refuses one larger than `FACTOR_BYTES_LIMIT`.
    pub fn new(grid: Grid) -> Result<Self> {
        check_memory(grid, "banded", Self::bytes(grid), FACTOR_BYTES_LIMIT)?;
        let n = grid.n_unknowns();
        let (m, nzi) = (grid.n_half(), grid.n_z - 2);
        let b = Self::half_width(grid);
        let pos = (0..n)
            .map(|u| {
                let (i, jj) = (u / nzi, u % nzi);
                if b == nzi {
                    u
                } else {
                    jj * m + i
                }
            })
            .collect();
        let w = 3 * b + 1;
        Ok(Self {
            n,
            b,
            identity: b == nzi,
            pos,
            ext: vec![0; n],
            w,
            a: vec![0.0; n * w],
            piv: vec![0; n],
            factorized: false,
            col_scale: vec![0.0; n],
            permuted: vec![0.0; n],
        })
    }

    /// Half-width of the band: the narrower of the θ-major and z-major numberings.
    pub fn half_width(grid: Grid) -> usize {
        (grid.n_z - 2).min(grid.n_half())
    }

    /// Memory of the storage for `grid` (bytes).
    pub fn bytes(grid: Grid) -> usize {
        grid.n_unknowns()
            .saturating_mul(3 * Self::half_width(grid) + 1)
            .saturating_mul(std::mem::size_of::<f64>())
    }

    /// Position of `(row, col)` in the storage; `col` must lie in `row − b ..= row + 2b`.
    #[inline]
    fn at(&self, row: usize, col: usize) -> usize {
        debug_assert!(col + self.b >= row && col <= row + 2 * self.b);
        row * self.w + (col + self.b - row)
    }

    /// Zeroes the matrix before assembly.
    pub fn clear(&mut self) {
        self.a.iter_mut().for_each(|v| *v = 0.0);
        self.factorized = false;
    }

    /// Adds `v` to entry `(row, col)` of unknowns numbered as `Grid::unknown`; they must
    /// be grid neighbours (or the same unknown).
    #[inline]
    pub fn add(&mut self, row: usize, col: usize, v: f64) {
        let k = self.at(self.pos[row], self.pos[col]);
        self.a[k] += v;
    }

    /// Factorises the assembled matrix in place: Gaussian elimination with threshold
    /// partial pivoting within the band (a row is exchanged only when its entry beats the
    /// diagonal by `1/PIVOT_THRESHOLD`, as sparse LU codes do), tracking each row's extent
    /// so that rows never exchanged cost a band of `b`, not `2b`.
    pub fn factorize(&mut self) -> Result<()> {
        let (n, b) = (self.n, self.b);
        if self.a.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "the mass-conserving film matrix",
                crank_angle: None,
            });
        }
        // The unknowns have different units (pressure, oil content): judge each pivot
        // against its own column.
        let mut col_scale = std::mem::take(&mut self.col_scale);
        col_scale.clear();
        col_scale.resize(n, 0.0);
        for r in 0..n {
            for col in r.saturating_sub(b)..=(r + b).min(n - 1) {
                col_scale[col] = col_scale[col].max(self.a[self.at(r, col)].abs());
            }
        }
        for (r, e) in self.ext.iter_mut().enumerate() {
            *e = (r + b).min(n - 1);
        }
        for c in 0..n {
            let last = (c + b).min(n - 1);
            let diag = self.a[self.at(c, c)].abs();
            let (mut p, mut best) = (c, diag);
            for r in c + 1..=last {
                let v = self.a[self.at(r, c)].abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if !(best > 1e-300 && best > 1e-14 * col_scale[c]) {
                self.col_scale = col_scale;
                return Err(Error::LinearAlgebra(format!(
                    "the mass-conserving film matrix is singular at unknown {c} (a cavity with \
                     neither sliding nor a time step to carry its oil?)"
                )));
            }
            if p != c && diag < Self::PIVOT_THRESHOLD * best {
                let hi = self.ext[c].max(self.ext[p]);
                for col in c..=hi {
                    let (i, j) = (self.at(c, col), self.at(p, col));
                    self.a.swap(i, j);
                }
                self.ext.swap(c, p);
                self.piv[c] = p;
            } else {
                self.piv[c] = c;
            }
            let hi = self.ext[c];
            let row_c = self.at(c, c);
            let len = hi - c;
            // Row c lies wholly before row r in the storage: split to update with slices
            // (no bounds checks in the inner loop, which then vectorises).
            let (head, tail) = self.a.split_at_mut((c + 1) * self.w);
            let pivot = &head[row_c..=row_c + len];
            let d = pivot[0];
            for r in c + 1..=last {
                let k = r * self.w + (c + b - r) - (c + 1) * self.w;
                let l = tail[k] / d;
                tail[k] = l;
                if l == 0.0 {
                    continue;
                }
                for (x, &u) in tail[k + 1..=k + len].iter_mut().zip(&pivot[1..]) {
                    *x -= l * u;
                }
                self.ext[r] = self.ext[r].max(hi);
            }
        }
        self.col_scale = col_scale;
        self.factorized = true;
        Ok(())
    }

    /// Rows are exchanged when the diagonal is below this fraction of the column's largest
    /// candidate.
    pub const PIVOT_THRESHOLD: f64 = 0.1;

    fn substitute(&self, x: &mut [f64]) {
        let (n, b) = (self.n, self.b);
        for c in 0..n {
            let p = self.piv[c];
            if p != c {
                x.swap(c, p);
            }
            let xc = x[c];
            if xc != 0.0 {
                for r in c + 1..=(c + b).min(n - 1) {
                    x[r] -= self.a[self.at(r, c)] * xc;
                }
            }
        }
        for c in (0..n).rev() {
            let hi = self.ext[c];
            let row = self.at(c, c);
            let u = &self.a[row..=row + (hi - c)];
            let mut s = x[c];
            for (&a, &xv) in u[1..].iter().zip(&x[c + 1..=hi]) {
                s -= a * xv;
            }
            x[c] = s / u[0];
        }
    }

    fn check(&self, len: usize) -> Result<()> {
        super::check_solve(self.factorized, self.n, len)
    }

    /// `substitute` in the callers' numbering (through the reused `permuted` when the band
    /// numbering is not theirs: nothing allocated per solve).
    fn solve_permuted(&mut self, x: &mut [f64]) {
        if self.identity {
            self.substitute(x);
            return;
        }
        let mut y = std::mem::take(&mut self.permuted);
        y.resize(self.n, 0.0);
        for (u, &p) in self.pos.iter().enumerate() {
            y[p] = x[u];
        }
        self.substitute(&mut y);
        for (u, &p) in self.pos.iter().enumerate() {
            x[u] = y[p];
        }
        self.permuted = y;
    }

    /// Solves `A x = rhs` in place.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<()> {
        self.check(rhs.len())?;
        self.solve_permuted(rhs);
        Ok(())
    }

    /// Solves several right-hand sides, one after another.
    pub fn solve_many(&mut self, rhs: &mut [Vec<f64>]) -> Result<()> {
        for c in rhs.iter() {
            self.check(c.len())?;
        }
        // Sequential: these factors are small, a task each costs more than it saves.
        rhs.iter_mut().for_each(|c| self.solve_permuted(c));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random non-symmetric band matrix with a zero leading diagonal (pivoting needed)
    /// against its own product: `A (A⁻¹ y) = y`.
    #[test]
    fn band_lu_solves_a_system_that_needs_pivoting() {
        let g = Grid::new(8, 6).unwrap(); // n = 5·4 = 20, b = 4
        let n = g.n_unknowns();
        let b = g.n_z - 2;
        let mut lu = BandLu::new(g).unwrap();
        let mut dense = vec![vec![0.0; n]; n];
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for r in 0..n {
            for c in r.saturating_sub(b)..=(r + b).min(n - 1) {
                let v = if r == c && r < 3 { 0.0 } else { rnd() };
                dense[r][c] = v;
                lu.add(r, c, v);
            }
        }
        lu.factorize().unwrap();
        let y: Vec<f64> = (0..n).map(|k| (k as f64 * 0.37).sin()).collect();
        let mut x = y.clone();
        lu.solve_in_place(&mut x).unwrap();
        for r in 0..n {
            let ax: f64 = (0..n).map(|c| dense[r][c] * x[c]).sum();
            assert!((ax - y[r]).abs() < 1e-10, "row {r}: {ax} vs {}", y[r]);
        }
    }

    /// The z-major numbering (a long band: `n_z − 2 > n_theta/2 + 1`), which the solves
    /// permute through their reused scratch: a random non-symmetric 5-point matrix on the
    /// grid's neighbours against its own product, twice (the scratch of the first solve
    /// reused by the second and by `solve_many`).
    #[test]
    fn band_lu_solves_in_the_z_major_numbering() {
        let g = Grid::new(8, 14).unwrap(); // n_half = 5 < n_z − 2 = 12: permuted
        assert!(BandLu::half_width(g) < g.n_z - 2);
        let (n, m, nzi) = (g.n_unknowns(), g.n_half(), g.n_z - 2);
        let mut lu = BandLu::new(g).unwrap();
        let mut dense = vec![vec![0.0; n]; n];
        let mut seed = 977u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for u in 0..n {
            let (i, jj) = (u / nzi, u % nzi);
            let mut nb = vec![u];
            if i > 0 {
                nb.push(u - nzi);
            }
            if i + 1 < m {
                nb.push(u + nzi);
            }
            if jj > 0 {
                nb.push(u - 1);
            }
            if jj + 1 < nzi {
                nb.push(u + 1);
            }
            for c in nb {
                let v = rnd();
                dense[u][c] += v;
                lu.add(u, c, v);
            }
        }
        lu.factorize().unwrap();
        let residual = |x: &[f64], y: &[f64]| {
            (0..n)
                .map(|r| ((0..n).map(|c| dense[r][c] * x[c]).sum::<f64>() - y[r]).abs())
                .fold(0.0, f64::max)
        };
        for shift in [0.0, 1.0] {
            let y: Vec<f64> = (0..n).map(|k| (k as f64 * 0.37 + shift).sin()).collect();
            let mut x = y.clone();
            lu.solve_in_place(&mut x).unwrap();
            // Round-off of a 60-unknown elimination of O(1) entries: 2.1e-15 and 3.7e-15
            // measured, 2e-14 leaves a margin of about 5.
            assert!(residual(&x, &y) < 2e-14, "{}", residual(&x, &y));
            let mut cols = vec![y.clone(), y.iter().map(|v| -v).collect()];
            lu.solve_many(&mut cols).unwrap();
            assert_eq!(cols[0], x, "solve_many and solve_in_place differ");
            assert!(residual(&cols[1], &y.iter().map(|v| -v).collect::<Vec<_>>()) < 2e-14);
        }
    }
}

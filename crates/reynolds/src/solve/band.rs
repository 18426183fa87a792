//! Banded Cholesky factorisation of the film matrix.
//!
//! Numbered θ-major (`u = i·(n_z−2) + j − 1`), the half-ring matrix couples each unknown
//! with its axial neighbour (`u ± 1`) and its angular neighbour (`u ± (n_z−2)`): a band of
//! half-width `b = n_z − 2` with no wrap-around, because the half ring is not periodic. A
//! dense band factorisation has fill only inside the band and contiguous inner loops that
//! vectorise, which on these small, short grids beats a general sparse factorisation
//! (see `docs/performance.md`). It is an alternative to `solve::DirectSolver`; both solve the
//! same system and a test holds them together.

use super::{check_memory, FACTOR_BYTES_LIMIT};
use crate::assemble::Stencil;
use crate::error::{Error, Result};
use crate::grid::Grid;

/// Lower band storage: column `u` holds `L[u..=u+b, u]` at `ab[u·(b+1) ..]`.
#[derive(Debug, Clone)]
pub struct BandSolver {
    grid: Grid,
    n: usize,
    b: usize,
    ab: Vec<f64>,
    factorized: bool,
}

impl BandSolver {
    /// Allocates the band for `grid`; refuses one larger than `FACTOR_BYTES_LIMIT`.
    pub fn new(grid: Grid) -> Result<Self> {
        check_memory(grid, "banded", Self::bytes(grid), FACTOR_BYTES_LIMIT)?;
        let n = grid.n_unknowns();
        let b = grid.n_z - 2;
        Ok(Self {
            grid,
            n,
            b,
            ab: vec![0.0; n * (b + 1)],
            factorized: false,
        })
    }

    /// Memory of the band storage for `grid` (bytes).
    pub fn bytes(grid: Grid) -> usize {
        grid.n_unknowns()
            .saturating_mul(grid.n_z - 1)
            .saturating_mul(std::mem::size_of::<f64>())
    }

    /// Half-bandwidth and stored entries.
    pub fn band(&self) -> (usize, usize) {
        (self.b, self.ab.len())
    }

    /// Assembles and factorises `K` for `stencil`; nodes flagged `active` (a half-ring node
    /// field) become identity rows and columns, as in `DirectSolver::factorize`.
    pub fn factorize(&mut self, stencil: &Stencil, active: Option<&[bool]>) -> Result<()> {
        let g = self.grid;
        debug_assert_eq!(stencil.grid, g);
        let (b, w) = (self.b, self.b + 1);
        let m = g.n_half();
        let is_active = |i: usize, j: usize| active.is_some_and(|a| a[g.node(i, j)]);
        self.factorized = false;
        self.ab.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..m {
            for j in 1..g.n_z - 1 {
                let u = g.unknown(i, j);
                let col = u * w;
                if is_active(i, j) {
                    self.ab[col] = 1.0;
                    continue;
                }
                self.ab[col] = stencil.diagonal(i, j);
                if j + 2 < g.n_z && !is_active(i, j + 1) {
                    self.ab[col + 1] = -stencil.a_north(i, j);
                }
                if i + 1 < m && !is_active(i + 1, j) {
                    self.ab[col + b] = -stencil.a_east(i, j);
                }
            }
        }
        let n = self.n;
        for j in 0..n {
            let (head, tail) = self.ab.split_at_mut((j + 1) * w);
            let cj = &mut head[j * w..];
            let d = cj[0];
            if !(d.is_finite() && d > 0.0) {
                return Err(Error::LinearAlgebra(format!(
                    "the film matrix is not positive definite (band Cholesky pivot {d:e} at \
                     unknown {j}): a degenerate film or grid"
                )));
            }
            let l = d.sqrt();
            cj[0] = l;
            let len = b.min(n - 1 - j);
            for v in &mut cj[1..=len] {
                *v /= l;
            }
            // Trailing update of the columns j+1 ..= j+len.
            for k in 1..=len {
                let lk = cj[k];
                let col = &mut tail[(k - 1) * w..(k - 1) * w + (len - k + 1)];
                for (a, &lt) in col.iter_mut().zip(&cj[k..=len]) {
                    *a -= lt * lk;
                }
            }
        }
        self.factorized = true;
        Ok(())
    }

    fn check(&self, len: usize) -> Result<()> {
        super::check_solve(self.factorized, self.n, len)
    }

    fn substitute(&self, x: &mut [f64]) {
        let (n, b, w) = (self.n, self.b, self.b + 1);
        for j in 0..n {
            let c = &self.ab[j * w..];
            let len = b.min(n - 1 - j);
            let y = x[j] / c[0];
            x[j] = y;
            for (xt, &l) in x[j + 1..=j + len].iter_mut().zip(&c[1..=len]) {
                *xt -= l * y;
            }
        }
        for j in (0..n).rev() {
            let c = &self.ab[j * w..];
            let len = b.min(n - 1 - j);
            let s: f64 = x[j + 1..=j + len]
                .iter()
                .zip(&c[1..=len])
                .map(|(a, l)| a * l)
                .sum();
            x[j] = (x[j] - s) / c[0];
        }
    }

    /// `substitute` for `M` right-hand sides in one pass over the factor: each column of
    /// `L` is read once for all of them, and the backward sums of the right-hand sides are
    /// independent chains. Each right-hand side gets exactly the arithmetic of
    /// `substitute`, so the bits are the same.
    fn substitute_fused<const M: usize>(&self, xs: [&mut [f64]; M]) {
        let (n, b, w) = (self.n, self.b, self.b + 1);
        for j in 0..n {
            let c = &self.ab[j * w..];
            let len = b.min(n - 1 - j);
            let mut y = [0.0; M];
            for q in 0..M {
                y[q] = xs[q][j] / c[0];
                xs[q][j] = y[q];
            }
            for t in 1..=len {
                let l = c[t];
                for q in 0..M {
                    xs[q][j + t] -= l * y[q];
                }
            }
        }
        for j in (0..n).rev() {
            let c = &self.ab[j * w..];
            let len = b.min(n - 1 - j);
            let mut s = [0.0; M];
            for t in 1..=len {
                let l = c[t];
                for q in 0..M {
                    s[q] += xs[q][j + t] * l;
                }
            }
            for q in 0..M {
                xs[q][j] = (xs[q][j] - s[q]) / c[0];
            }
        }
    }

    /// Solves `K x = rhs` in place (`rhs` indexed by unknown).
    pub fn solve_in_place(&self, rhs: &mut [f64]) -> Result<()> {
        self.check(rhs.len())?;
        self.substitute(rhs);
        Ok(())
    }

    /// Solves several right-hand sides, fused three at a time (sequential: the same bits
    /// for any thread count, and faster than one task each on these small factors).
    pub fn solve_many(&self, rhs: &mut [Vec<f64>]) -> Result<()> {
        for c in rhs.iter() {
            self.check(c.len())?;
        }
        for chunk in rhs.chunks_mut(3) {
            match chunk {
                [a, b, c] => self.substitute_fused([a, b, c]),
                [a, b] => self.substitute_fused([a, b]),
                [a] => self.substitute(a),
                _ => {}
            }
        }
        Ok(())
    }
}

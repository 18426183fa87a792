//! Linear solvers for `K p = f`: a sparse Cholesky factorisation through faer (symbolic
//! analysis once per grid, numeric factorisation per film) and red–black SOR.

use crate::assemble::Stencil;
use crate::error::{Error, Result};
use crate::grid::Grid;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
pub use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use rayon::prelude::*;

const NONE: usize = usize::MAX;

/// Sparse Cholesky solver for the film matrix on one grid. The sparsity pattern depends on
/// the grid only, so the fill-reducing ordering and symbolic factorisation are computed
/// once and reused for every numeric factorisation.
pub struct DirectSolver {
    grid: Grid,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Position in `values` of the diagonal of each unknown.
    pos_diag: Vec<usize>,
    /// Position of the entry coupling unknown `u` with its east neighbour.
    pos_east: Vec<usize>,
    /// Position of the entry coupling unknown `u` with its north neighbour (`NONE` on the
    /// last interior row).
    pos_north: Vec<usize>,
    values: Vec<f64>,
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    factor_mem: MemBuffer,
    solve_req: StackReq,
    solve_mem: MemBuffer,
    factorized: bool,
}

impl std::fmt::Debug for DirectSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DirectSolver")
            .field("grid", &self.grid)
            .field("nnz", &self.row_idx.len())
            .field("factor_nnz", &self.l_values.len())
            .finish()
    }
}

fn la(err: impl std::fmt::Debug) -> Error {
    Error::LinearAlgebra(format!("{err:?}"))
}

impl DirectSolver {
    /// Builds the pattern (upper triangle, CSC) and its symbolic factorisation.
    pub fn new(grid: Grid) -> Result<Self> {
        Self::with_threshold(grid, SupernodalThreshold::AUTO)
    }

    /// As `new`, choosing between the simplicial and supernodal factorisations.
    pub fn with_threshold(grid: Grid, threshold: SupernodalThreshold) -> Result<Self> {
        let n = grid.n_unknowns();
        let nzi = grid.n_z - 2;
        let m = grid.n_half();
        // Couplings of each unknown with a larger index: east and north.
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for c in 0..n {
            let (i, jj) = (c / nzi, c % nzi);
            if i > 0 {
                row_idx.push(c - nzi); // west
            }
            if jj > 0 {
                row_idx.push(c - 1); // south
            }
            row_idx.push(c);
            col_ptr.push(row_idx.len());
        }
        let find = |r: usize, c: usize| -> usize {
            let s = &row_idx[col_ptr[c]..col_ptr[c + 1]];
            match s.binary_search(&r) {
                Ok(k) => col_ptr[c] + k,
                Err(_) => NONE,
            }
        };
        let mut pos_diag = vec![0; n];
        let mut pos_east = vec![NONE; n];
        let mut pos_north = vec![NONE; n];
        for i in 0..m {
            for jj in 0..nzi {
                let u = i * nzi + jj;
                pos_diag[u] = find(u, u);
                if i + 1 < m {
                    pos_east[u] = find(u, u + nzi);
                }
                if jj + 1 < nzi {
                    pos_north[u] = find(u, u + 1);
                }
            }
        }
        let nnz = row_idx.len();
        let symbolic = {
            let a = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
            let params = CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: threshold,
                ..Default::default()
            };
            factorize_symbolic_cholesky(a, Side::Upper, SymmetricOrdering::Amd, params)
                .map_err(la)?
        };
        let factor_req =
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let solve_req = symbolic.solve_in_place_scratch::<f64>(1, Par::Seq);
        let l_values = vec![0.0; symbolic.len_val()];
        Ok(Self {
            grid,
            col_ptr,
            row_idx,
            pos_diag,
            pos_east,
            pos_north,
            values: vec![0.0; nnz],
            symbolic,
            l_values,
            factor_mem: MemBuffer::try_new(factor_req).map_err(la)?,
            solve_req,
            solve_mem: MemBuffer::try_new(solve_req).map_err(la)?,
            factorized: false,
        })
    }

    /// The grid this solver was built for.
    pub fn grid(&self) -> Grid {
        self.grid
    }

    /// Number of stored entries of the upper triangle of `K`, and of the Cholesky factor.
    pub fn nnz(&self) -> (usize, usize) {
        (self.row_idx.len(), self.l_values.len())
    }

    /// Numeric factorisation of `K` for `stencil`. Nodes flagged in `active` (a node field)
    /// are held at a known pressure: their rows and columns become the identity, which keeps
    /// the matrix symmetric and the pattern (hence the symbolic factorisation) unchanged.
    pub fn factorize(&mut self, stencil: &Stencil, active: Option<&[bool]>) -> Result<()> {
        let g = self.grid;
        debug_assert_eq!(stencil.grid, g);
        let nzi = g.n_z - 2;
        let is_active = |i: usize, j: usize| active.is_some_and(|a| a[g.node(i, j)]);
        self.values.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..g.n_half() {
            for j in 1..g.n_z - 1 {
                let u = i * nzi + (j - 1);
                if is_active(i, j) {
                    self.values[self.pos_diag[u]] = 1.0;
                    continue;
                }
                self.values[self.pos_diag[u]] = stencil.diagonal(i, j);
                if self.pos_east[u] != NONE && !is_active(i + 1, j) {
                    self.values[self.pos_east[u]] = -stencil.a_east(i, j);
                }
                if self.pos_north[u] != NONE && !is_active(i, j + 1) {
                    self.values[self.pos_north[u]] = -stencil.a_north(i, j);
                }
            }
        }
        let n = g.n_unknowns();
        let a = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx),
            &self.values,
        );
        self.factorized = false;
        self.symbolic
            .factorize_numeric_llt(
                &mut self.l_values,
                a,
                Side::Upper,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.factor_mem),
                Default::default(),
            )
            .map_err(la)?;
        self.factorized = true;
        Ok(())
    }

    fn ensure_factorized(&self) -> Result<()> {
        if self.factorized {
            Ok(())
        } else {
            Err(Error::LinearAlgebra(
                "solve called before a successful factorisation".into(),
            ))
        }
    }

    /// Solves `K x = rhs` in place (`rhs` indexed by unknown).
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<()> {
        self.ensure_factorized()?;
        let n = self.grid.n_unknowns();
        if rhs.len() != n {
            return Err(Error::LinearAlgebra(format!(
                "right-hand side has {} entries, expected {n}",
                rhs.len()
            )));
        }
        let llt = LltRef::new(&self.symbolic, &self.l_values);
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            MemStack::new(&mut self.solve_mem),
        );
        Ok(())
    }

    /// Solves several right-hand sides with the current factorisation, one per rayon task.
    /// Each column is solved by the same sequential code, so the bits do not depend on the
    /// number of threads.
    pub fn solve_many(&self, rhs: &mut [Vec<f64>]) -> Result<()> {
        self.ensure_factorized()?;
        let n = self.grid.n_unknowns();
        if let Some(bad) = rhs.iter().find(|c| c.len() != n) {
            return Err(Error::LinearAlgebra(format!(
                "right-hand side has {} entries, expected {n}",
                bad.len()
            )));
        }
        let llt = LltRef::new(&self.symbolic, &self.l_values);
        let req = self.solve_req;
        rhs.par_iter_mut().try_for_each_init(
            || MemBuffer::try_new(req),
            |mem, col| -> Result<()> {
                let mem = mem.as_mut().map_err(|e| la(*e))?;
                llt.solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(col, n, 1),
                    Par::Seq,
                    MemStack::new(mem),
                );
                Ok(())
            },
        )
    }
}

/// Right-hand side (indexed by unknown) for node source `f`, end pressures `p_top`,
/// `p_bottom`, with the nodes flagged `active` held at `held` (half-ring node fields).
pub fn rhs(
    stencil: &Stencil,
    f: &[f64],
    p_top: f64,
    p_bottom: f64,
    active: Option<(&[bool], &[f64])>,
) -> Vec<f64> {
    let g = stencil.grid;
    let (m, nz) = (g.n_half(), g.n_z);
    let mut b = vec![0.0; g.n_unknowns()];
    for i in 0..m {
        for j in 1..nz - 1 {
            let k = g.node(i, j);
            let u = g.unknown(i, j);
            if let Some((act, held)) = active {
                if act[k] {
                    b[u] = held[k];
                    continue;
                }
            }
            let mut v = f[k];
            if j == 1 {
                v += stencil.a_north(i, 0) * p_top;
            }
            if j == nz - 2 {
                v += stencil.a_north(i, nz - 2) * p_bottom;
            }
            if let Some((act, held)) = active {
                let mut couple = |nb: usize, a: f64| {
                    if act[nb] {
                        v += a * held[nb];
                    }
                };
                if i + 1 < m {
                    couple(g.node(i + 1, j), stencil.a_east(i, j));
                }
                if i > 0 {
                    couple(g.node(i - 1, j), stencil.a_east(i - 1, j));
                }
                if j + 1 < nz - 1 {
                    couple(g.node(i, j + 1), stencil.a_north(i, j));
                }
                if j > 1 {
                    couple(g.node(i, j - 1), stencil.a_north(i, j - 1));
                }
            }
            b[u] = v;
        }
    }
    b
}

/// Scatters the unknowns `x` into a half-ring node field with the given end pressures.
pub fn scatter(grid: Grid, x: &[f64], p_top: f64, p_bottom: f64) -> Vec<f64> {
    let nz = grid.n_z;
    let mut p = vec![0.0; grid.half_nodes()];
    for i in 0..grid.n_half() {
        p[grid.node(i, 0)] = p_top;
        p[grid.node(i, nz - 1)] = p_bottom;
        for j in 1..nz - 1 {
            p[grid.node(i, j)] = x[grid.unknown(i, j)];
        }
    }
    p
}

/// Options of the (projected) SOR iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SorOptions {
    /// Relaxation factor in (0, 2); `None` picks the optimum for the concentric film.
    pub omega: Option<f64>,
    /// Stop when the estimated error is below `tol` times the pressure scale.
    pub tol: f64,
    /// Maximum number of sweeps.
    pub max_iter: usize,
}

impl Default for SorOptions {
    fn default() -> Self {
        Self {
            omega: None,
            tol: 1e-8,
            max_iter: 200_000,
        }
    }
}

/// Counters of a finished SOR run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SorStats {
    pub iterations: usize,
    /// Estimated remaining error relative to the pressure scale.
    pub error_estimate: f64,
    pub omega: f64,
}

/// Optimal SOR factor for the concentric film: `ω = 2/(1 + √(1 − ρ_J²))` with the Jacobi
/// spectral radius of the scaled stencil (the θ-constant mode is the slowest).
pub fn optimal_omega(stencil: &Stencil) -> f64 {
    let g = stencil.grid;
    let dth = g.dtheta();
    let ax = stencil.dzb / dth;
    let ay = dth / stencil.dzb;
    let rho = (2.0 * ax + 2.0 * ay * (std::f64::consts::PI / (g.n_z - 1) as f64).cos())
        / (2.0 * ax + 2.0 * ay);
    2.0 / (1.0 + (1.0 - rho * rho).max(0.0).sqrt())
}

/// Grids with at least this many nodes sweep their columns on rayon; below it the task
/// overhead exceeds the work. Either way each node gets the same arithmetic.
const PARALLEL_NODES: usize = 16_384;

/// Red–black (projected) SOR on the half-ring node field `p` (boundary rows hold the
/// Dirichlet values; the interior is the initial guess). With `lower`, each update is
/// clamped to `p >= lower` (Christopherson's projection for the Reynolds condition).
///
/// Stopping test: with `δ_k` the largest change in sweep `k` and `ρ` the observed
/// contraction over the last sweeps, the remaining error is estimated as `δ_k ρ/(1−ρ)` and
/// must fall below `tol · scale`, `scale` the largest gauge pressure in the field.
pub fn sor(
    stencil: &Stencil,
    f: &[f64],
    p: &mut [f64],
    lower: Option<&[f64]>,
    opts: SorOptions,
) -> Result<SorStats> {
    let g = stencil.grid;
    let (m, nz) = (g.n_half(), g.n_z);
    let omega = opts.omega.unwrap_or_else(|| optimal_omega(stencil));
    let p_ref = p[g.node(0, nz - 1)];
    let parallel = g.half_nodes() >= PARALLEL_NODES;
    const WINDOW: usize = 8;
    let mut history = [0.0_f64; WINDOW + 1];
    let mut upd = vec![0.0; p.len()];
    // New values of one colour depend on the other colour only: the order of the columns
    // does not matter, so they may be updated in parallel with identical results.
    let sweep_column = |pr: &[f64], i: usize, out: &mut [f64], colour: usize| -> f64 {
        let mut d: f64 = 0.0;
        let first = 1 + (i + 1 + colour) % 2;
        for j in (first..nz - 1).step_by(2) {
            let k = g.node(i, j);
            let r = f[k] - stencil.apply(pr, i, j);
            let mut v = pr[k] + omega * r / stencil.diag[k];
            if let Some(lo) = lower {
                v = v.max(lo[k]);
            }
            d = d.max((v - pr[k]).abs());
            out[j] = v;
        }
        d
    };
    for it in 1..=opts.max_iter {
        let mut delta: f64 = 0.0;
        for colour in 0..2 {
            let pr: &[f64] = p;
            let chunks = upd[..m * nz].par_chunks_mut(nz);
            delta = if parallel {
                chunks
                    .enumerate()
                    .map(|(i, out)| sweep_column(pr, i, out, colour))
                    .reduce(|| delta, f64::max)
            } else {
                upd[..m * nz]
                    .chunks_mut(nz)
                    .enumerate()
                    .fold(delta, |a, (i, out)| a.max(sweep_column(pr, i, out, colour)))
            };
            for i in 0..m {
                let first = 1 + (i + 1 + colour) % 2;
                for j in (first..nz - 1).step_by(2) {
                    let k = g.node(i, j);
                    p[k] = upd[k];
                }
            }
        }
        if !delta.is_finite() {
            return Err(Error::Convergence {
                method: "SOR",
                iterations: it,
                residual: delta,
            });
        }
        history.copy_within(1.., 0);
        history[WINDOW] = delta;
        let abs_max = p.iter().fold(0.0_f64, |a, &v| a.max(v.abs()));
        if delta <= 64.0 * f64::EPSILON * abs_max {
            // Nothing left to change but round-off.
            return Ok(SorStats {
                iterations: it,
                error_estimate: 0.0,
                omega,
            });
        }
        if it > WINDOW {
            let rho = (delta / history[0]).powf(1.0 / WINDOW as f64);
            if rho < 1.0 {
                let err = delta * rho / (1.0 - rho) / pressure_scale(p, p_ref);
                if err <= opts.tol {
                    return Ok(SorStats {
                        iterations: it,
                        error_estimate: err,
                        omega,
                    });
                }
            }
        }
        if it == opts.max_iter {
            return Err(Error::Convergence {
                method: "SOR",
                iterations: it,
                residual: delta / pressure_scale(p, p_ref),
            });
        }
    }
    Err(Error::Convergence {
        method: "SOR",
        iterations: 0,
        residual: f64::NAN,
    })
}

/// Largest gauge pressure `max |p − p_ref|`, floored at round-off of the absolute values.
pub fn pressure_scale(p: &[f64], p_ref: f64) -> f64 {
    let (gauge, abs) = p.iter().fold((0.0_f64, 0.0_f64), |(g, a), &v| {
        (g.max((v - p_ref).abs()), a.max(v.abs()))
    });
    gauge.max(1e-12 * abs).max(f64::MIN_POSITIVE)
}

/// A factorisation of the film matrix: faer's sparse Cholesky or the band Cholesky.
#[derive(Debug)]
pub enum Factor {
    Sparse(Box<DirectSolver>),
    Band(crate::band::BandSolver),
}

impl Factor {
    /// The sparse (faer) or the band factorisation for `grid`.
    pub fn new(grid: Grid, banded: bool) -> Result<Self> {
        Ok(if banded {
            Self::Band(crate::band::BandSolver::new(grid))
        } else {
            Self::Sparse(Box::new(DirectSolver::new(grid)?))
        })
    }

    pub fn factorize(&mut self, stencil: &Stencil, active: Option<&[bool]>) -> Result<()> {
        match self {
            Self::Sparse(d) => d.factorize(stencil, active),
            Self::Band(b) => b.factorize(stencil, active),
        }
    }

    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<()> {
        match self {
            Self::Sparse(d) => d.solve_in_place(rhs),
            Self::Band(b) => b.solve_in_place(rhs),
        }
    }

    pub fn solve_many(&self, rhs: &mut [Vec<f64>]) -> Result<()> {
        match self {
            Self::Sparse(d) => d.solve_many(rhs),
            Self::Band(b) => b.solve_many(rhs),
        }
    }
}

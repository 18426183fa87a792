//! Solvers of the film equations `K p = f`.
//!
//! - `sparse`: sparse Cholesky (faer), symbolic analysis once per grid;
//! - `band`: dense band Cholesky of the θ-major numbering, faster on short bands;
//! - `band_lu`: band LU with partial pivoting, for the non-symmetric mass-conserving film;
//! - `sor`: red–black (projected) SOR, the paper's method;
//! - `active_set`: the Swift–Stieber complementarity problem on either factorisation.
//!
//! `Method` names the choice once for the film solver, the stepper and the bindings, with
//! the `auto` rule (band while the band is short, sparse beyond) and a memory check that
//! refuses a grid before allocating what it cannot hold.

pub mod active_set;
pub mod band;
pub mod band_lu;
pub mod sor;
pub mod sparse;

pub use active_set::{active_set, ActiveSetSolution};
pub use band::BandSolver;
pub use band_lu::BandLu;
pub use sor::{optimal_omega, sor, SorOptions, SorStats};
pub use sparse::{DirectSolver, SupernodalThreshold};

use crate::assemble::Stencil;
use crate::error::{invalid, Error, Result, Value};
use crate::grid::Grid;

/// A hook polled during long solves; returning `true` abandons the work with
/// `Error::Interrupted` (the bindings use it to honour Ctrl-C).
pub type Interrupt<'a> = dyn Fn() -> bool + Sync + 'a;

/// Never interrupts.
pub fn never() -> bool {
    false
}

/// Largest memory a factorisation may take (bytes): a guard that turns a runaway grid into
/// an error instead of an aborted process.
pub const FACTOR_BYTES_LIMIT: usize = 4 << 30;

/// How the linear (or complementarity) film problem is solved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// `Banded` while `n_z <= Method::BAND_MAX_NZ` and the band fits in memory, else `Direct`.
    Auto,
    /// Sparse Cholesky (faer); with `Reynolds` cavitation, a primal–dual active-set loop.
    Direct,
    /// Band Cholesky of the θ-major numbering (same system, faster on short bands).
    Banded,
    /// Red–black SOR; with `Reynolds` cavitation, projected SOR.
    Sor(SorOptions),
}

impl std::str::FromStr for Method {
    type Err = Error;
    /// `"auto"`, `"direct"`, `"banded"` or `"sor"` (SOR with default options).
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "auto" => Ok(Self::Auto),
            "direct" => Ok(Self::Direct),
            "banded" => Ok(Self::Banded),
            "sor" => Ok(Self::Sor(SorOptions::default())),
            other => Err(invalid(
                "solver",
                Value::Name(other.to_string()),
                "must be one of 'auto', 'direct', 'banded', 'sor'",
            )),
        }
    }
}

impl Method {
    /// Largest `n_z` for which `Auto` picks the band factorisation: measured faster up to
    /// here on this project's machines (docs/performance.md), the sparse one beyond.
    pub const BAND_MAX_NZ: usize = 26;

    pub fn name(&self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Direct => "direct",
            Self::Banded => "banded",
            Self::Sor(_) => "sor",
        }
    }

    /// The concrete method for `grid`: `Auto` resolved, the band's memory checked (the
    /// sparse factor is checked once its symbolic analysis gives the size).
    pub fn resolve(self, grid: Grid) -> Result<Self> {
        match self {
            Self::Auto => {
                let fits = BandSolver::bytes(grid) <= FACTOR_BYTES_LIMIT;
                Ok(if grid.n_z <= Self::BAND_MAX_NZ && fits {
                    Self::Banded
                } else {
                    Self::Direct
                })
            }
            Self::Banded => {
                check_memory(grid, "banded", BandSolver::bytes(grid), FACTOR_BYTES_LIMIT)?;
                Ok(self)
            }
            Self::Direct | Self::Sor(_) => Ok(self),
        }
    }
}

/// A band solver's guard before a solve: factorised, and a right-hand side of its size
/// (a failure is a bug of the caller, `Error::Internal`).
pub(crate) fn check_solve(factorized: bool, n: usize, len: usize) -> Result<()> {
    if !factorized {
        return Err(Error::Internal(
            "solve called before a successful factorisation".into(),
        ));
    }
    if len != n {
        return Err(Error::Internal(format!(
            "right-hand side has {len} entries, expected {n}"
        )));
    }
    Ok(())
}

/// `Error::TooLarge` when `bytes` exceeds `limit`.
pub(crate) fn check_memory(
    grid: Grid,
    method: &'static str,
    bytes: usize,
    limit: usize,
) -> Result<()> {
    if bytes > limit {
        return Err(Error::TooLarge {
            n_theta: grid.n_theta,
            n_z: grid.n_z,
            method,
            bytes,
            limit,
        });
    }
    Ok(())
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
    let mut b = vec![0.0; stencil.grid.n_unknowns()];
    rhs_into(stencil, f, p_top, p_bottom, active, &mut b);
    b
}

/// `rhs` into `b` (indexed by unknown; every entry written).
pub fn rhs_into(
    stencil: &Stencil,
    f: &[f64],
    p_top: f64,
    p_bottom: f64,
    active: Option<(&[bool], &[f64])>,
    b: &mut [f64],
) {
    let g = stencil.grid;
    let (m, nz) = (g.n_half(), g.n_z);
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
}

/// Scatters the unknowns `x` into a half-ring node field with the given end pressures.
pub fn scatter(grid: Grid, x: &[f64], p_top: f64, p_bottom: f64) -> Vec<f64> {
    let mut p = vec![0.0; grid.half_nodes()];
    scatter_into(grid, x, p_top, p_bottom, &mut p);
    p
}

/// `scatter` into the half-ring node field `p` (every node written).
pub fn scatter_into(grid: Grid, x: &[f64], p_top: f64, p_bottom: f64, p: &mut [f64]) {
    let nz = grid.n_z;
    for i in 0..grid.n_half() {
        p[grid.node(i, 0)] = p_top;
        p[grid.node(i, nz - 1)] = p_bottom;
        for j in 1..nz - 1 {
            p[grid.node(i, j)] = x[grid.unknown(i, j)];
        }
    }
}

/// Largest gauge pressure `max |p − p_ref|`, floored at round-off of the absolute values.
pub fn pressure_scale(p: &[f64], p_ref: f64) -> f64 {
    let (gauge, abs) = p.iter().fold((0.0_f64, 0.0_f64), |(g, a), &v| {
        (g.max((v - p_ref).abs()), a.max(v.abs()))
    });
    gauge.max(1e-12 * abs).max(f64::MIN_POSITIVE)
}

/// The three linear parts of the film pressure, `p = base + ė_t·top + ė_b·bottom`, for a
/// fixed set of held nodes (none, or the cavitated nodes of `Reynolds`). Half-ring node
/// fields (`i <= n_theta/2`, index `i·n_z + j`).
#[derive(Debug, Clone)]
pub struct LinearParts {
    /// End pressures, the Couette wedge and the held values (Pa), node field.
    pub base: Vec<f64>,
    /// Pressure per unit crown velocity (Pa per m/s).
    pub top: Vec<f64>,
    /// Pressure per unit skirt-bottom velocity (Pa per m/s).
    pub bottom: Vec<f64>,
}

impl LinearParts {
    /// The pressure for squeeze velocities `v = (ė_t, ė_b)` (m/s), into `out`.
    pub fn combine(&self, v: [f64; 2], out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.base[k] + v[0] * self.top[k] + v[1] * self.bottom[k];
        }
    }
}

/// Factorises `K` (held nodes as identity rows) and solves for the three linear parts: one
/// factorisation, three right-hand sides (in parallel only with the sparse factorisation,
/// with the same bits for any thread count). Held nodes keep `held_values` in `base`
/// and zero in the velocity parts.
pub fn linear_parts(
    factor: &mut Factor,
    st: &Stencil,
    p_top: f64,
    p_bottom: f64,
    held: Option<(&[bool], &[f64])>,
) -> Result<LinearParts> {
    let mut buffers = PartsBuffers::new(st.grid);
    let mut parts = LinearParts::zeros(st.grid);
    linear_parts_into(factor, st, p_top, p_bottom, held, &mut buffers, &mut parts)?;
    Ok(parts)
}

/// The right-hand sides of `linear_parts` (unknown numbering) and the zero held values of
/// its velocity parts: reused by `linear_parts_into`.
#[derive(Debug, Clone)]
pub struct PartsBuffers {
    cols: [Vec<f64>; 3],
    zeros: Vec<f64>,
}

impl PartsBuffers {
    pub fn new(grid: Grid) -> Self {
        let n = grid.n_unknowns();
        Self {
            cols: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            zeros: vec![0.0; grid.half_nodes()],
        }
    }
}

impl LinearParts {
    /// Zero parts of `grid`'s half-ring nodes.
    pub fn zeros(grid: Grid) -> Self {
        let n = grid.half_nodes();
        Self {
            base: vec![0.0; n],
            top: vec![0.0; n],
            bottom: vec![0.0; n],
        }
    }
}

/// `linear_parts` into `parts`, with the right-hand sides in `buffers` (of the stencil's
/// grid): the same arithmetic, nothing allocated with the band factorisation.
pub fn linear_parts_into(
    factor: &mut Factor,
    st: &Stencil,
    p_top: f64,
    p_bottom: f64,
    held: Option<(&[bool], &[f64])>,
    buffers: &mut PartsBuffers,
    parts: &mut LinearParts,
) -> Result<()> {
    let g = st.grid;
    factor.factorize(st, held.map(|(h, _)| h))?;
    let PartsBuffers { cols, zeros } = buffers;
    let held_zero = held.map(|(h, _)| (h, zeros.as_slice()));
    let [c0, c1, c2] = &mut *cols;
    rhs_into(st, &st.src_couette, p_top, p_bottom, held, c0);
    rhs_into(st, &st.src_top, 0.0, 0.0, held_zero, c1);
    rhs_into(st, &st.src_bottom, 0.0, 0.0, held_zero, c2);
    factor.solve_many(&mut cols[..])?;
    let [base, top, bottom] = &*cols;
    scatter_into(g, base, p_top, p_bottom, &mut parts.base);
    scatter_into(g, top, 0.0, 0.0, &mut parts.top);
    scatter_into(g, bottom, 0.0, 0.0, &mut parts.bottom);
    Ok(())
}

/// A factorisation of the film matrix: faer's sparse Cholesky or the band Cholesky.
#[derive(Debug)]
pub enum Factor {
    Sparse(Box<DirectSolver>),
    Band(BandSolver),
}

impl Factor {
    /// The factorisation `method` names for `grid` (`Auto` resolved; SOR has none and is
    /// given the sparse one, which its callers use for the direct parts).
    pub fn new(grid: Grid, method: Method) -> Result<Self> {
        Ok(match method.resolve(grid)? {
            Method::Banded => Self::Band(BandSolver::new(grid)?),
            _ => Self::Sparse(Box::new(DirectSolver::new(grid)?)),
        })
    }

    /// `Method::Banded` or `Method::Direct`.
    pub fn method(&self) -> Method {
        match self {
            Self::Sparse(_) => Method::Direct,
            Self::Band(_) => Method::Banded,
        }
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

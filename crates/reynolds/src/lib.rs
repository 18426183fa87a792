//! `reynolds`: the numerical kernel of pistondyn.
//!
//! Film geometry of a ringless piston in its bore, the finite-volume Reynolds equation,
//! its solvers (sparse Cholesky through faer, red–black SOR), cavitation (gas-line
//! clamping or Swift–Stieber complementarity) and the load, friction and flow integrals.
//! All quantities are SI. Conventions are those of the project's DESIGN document: `z` from
//! the crown toward the skirt, `+x` (θ = 0) the thrust side, `h = C − e(z) cos θ`.
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod assemble;
pub mod band;
pub mod cavitation;
pub mod error;
pub mod film;
pub mod grid;
pub mod loads;
pub mod solve;
pub mod stepper;

pub use cavitation::Cavitation;
pub use error::{Error, Result};
pub use film::FilmInput;
pub use grid::Grid;
pub use loads::Loads;
pub use solve::{SorOptions, SorStats};
pub use stepper::{PistonParams, State, StepInput, StepOutput, Stepper};

use assemble::Stencil;
use error::invalid;
use solve::Factor;

/// How the linear (or complementarity) film problem is solved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Sparse Cholesky (faer); with `Reynolds` cavitation, a primal–dual active-set loop.
    Direct,
    /// Band Cholesky of the θ-major numbering (same system, faster on short bands).
    Banded,
    /// Red–black SOR; with `Reynolds` cavitation, projected SOR.
    Sor(SorOptions),
}

/// The film at one instant: pressure, loads and diagnostics.
#[derive(Debug, Clone)]
pub struct FilmSolution {
    /// Integrated loads and end flows.
    pub loads: Loads,
    /// Pressure used in the load integrals, node field `i·n_z + j` (Pa, absolute).
    pub pressure: Vec<f64>,
    /// Minimum film thickness over the band (m), exact for the linear `e(z)`.
    pub min_film: f64,
    /// Where the minimum is: axial position (m) and angle (rad, 0 or π).
    pub min_film_z: f64,
    pub min_film_theta: f64,
    /// Area fraction of the band at the gas pressure (0 for `None`).
    pub cavitated_fraction: f64,
    /// SOR sweeps, or linear solves of the direct method (1 without the active set).
    pub iterations: usize,
    /// Largest residual of the solved equations over the free nodes, relative to
    /// `diagonal × pressure scale`.
    pub residual: f64,
}

/// The three linear parts of the film pressure, `p = base + ė_t·top + ė_b·bottom`, valid
/// without cavitation and, before clamping, for `Gumbel`. Half-ring node fields
/// (`i <= n_theta/2`, index `i·n_z + j`).
#[derive(Debug, Clone)]
pub struct LinearParts {
    /// End pressures and the Couette wedge (Pa), node field.
    pub base: Vec<f64>,
    /// Pressure per unit crown velocity (Pa per m/s).
    pub top: Vec<f64>,
    /// Pressure per unit skirt-bottom velocity (Pa per m/s).
    pub bottom: Vec<f64>,
}

/// A film solver bound to one grid; reuse it: the sparse symbolic analysis is done once.
#[derive(Debug)]
pub struct FilmSolver {
    grid: Grid,
    cavitation: Cavitation,
    method: Method,
    factor: Option<Factor>,
    /// Cap on active-set iterations.
    pub max_active_set_iterations: usize,
}

impl FilmSolver {
    pub fn new(grid: Grid, cavitation: Cavitation, method: Method) -> Result<Self> {
        if let Method::Sor(o) = method {
            if let Some(w) = o.omega {
                if !(w.is_finite() && w > 0.0 && w < 2.0) {
                    return Err(invalid("omega", w, "must lie in (0, 2)"));
                }
            }
            if !(o.tol.is_finite() && o.tol > 0.0 && o.tol < 1.0) {
                return Err(invalid("tol", o.tol, "must lie in (0, 1)"));
            }
            if o.max_iter == 0 {
                return Err(invalid("max_iter", o.max_iter, "must be >= 1"));
            }
        }
        let factor = match method {
            Method::Direct => Some(Factor::new(grid, false)?),
            Method::Banded => Some(Factor::new(grid, true)?),
            Method::Sor(_) => None,
        };
        Ok(Self {
            grid,
            cavitation,
            method,
            factor,
            max_active_set_iterations: 500,
        })
    }

    pub fn grid(&self) -> Grid {
        self.grid
    }

    pub fn cavitation(&self) -> Cavitation {
        self.cavitation
    }

    pub fn method(&self) -> Method {
        self.method
    }

    fn direct(&mut self) -> Result<&mut Factor> {
        if self.factor.is_none() {
            self.factor = Some(Factor::new(self.grid, false)?);
        }
        self.factor
            .as_mut()
            .ok_or_else(|| Error::LinearAlgebra("direct solver unavailable".into()))
    }

    /// Solves the film for `input`.
    pub fn solve(&mut self, input: &FilmInput) -> Result<FilmSolution> {
        input.validate()?;
        let grid = self.grid;
        let st = Stencil::new(grid, input);
        let f = st.source(input.de_top, input.de_bottom);
        let gas = cavitation::gas_line(&st, input);
        let (raw, active, iterations) = match (self.method, self.cavitation) {
            (Method::Direct | Method::Banded, Cavitation::Reynolds) => {
                let max_it = self.max_active_set_iterations;
                let s = cavitation::active_set(
                    self.direct()?,
                    &st,
                    &f,
                    &gas,
                    input.p_top,
                    input.p_bottom,
                    max_it,
                )?;
                (s.pressure, Some(s.active), s.iterations)
            }
            (Method::Direct | Method::Banded, _) => {
                let d = self.direct()?;
                d.factorize(&st, None)?;
                let mut x = solve::rhs(&st, &f, input.p_top, input.p_bottom, None);
                d.solve_in_place(&mut x)?;
                (
                    solve::scatter(grid, &x, input.p_top, input.p_bottom),
                    None,
                    1,
                )
            }
            (Method::Sor(opts), cav) => {
                let mut p = gas.clone();
                let lower = (cav == Cavitation::Reynolds).then_some(gas.as_slice());
                let stats = solve::sor(&st, &f, &mut p, lower, opts)?;
                let active = lower.map(|g| {
                    p.iter()
                        .zip(g)
                        .enumerate()
                        .map(|(k, (pk, gk))| {
                            let j = k % grid.n_z;
                            j > 0 && j + 1 < grid.n_z && pk <= gk
                        })
                        .collect::<Vec<bool>>()
                });
                (p, active, stats.iterations)
            }
        };
        let residual = relative_residual(&st, &f, &raw, active.as_deref(), input.p_bottom);
        let (pressure, flags) = match self.cavitation {
            Cavitation::None => (raw.clone(), vec![false; grid.half_nodes()]),
            Cavitation::Gumbel => {
                let flags: Vec<bool> = raw.iter().zip(&gas).map(|(p, g)| p < g).collect();
                let clamped = raw.iter().zip(&gas).map(|(p, g)| p.max(*g)).collect();
                (clamped, flags)
            }
            Cavitation::Reynolds => {
                let flags = active.unwrap_or_else(|| vec![false; grid.half_nodes()]);
                (raw.clone(), flags)
            }
        };
        // Flows from the field the equation was solved for (the linear one for Gumbel).
        let loads = loads::integrate(input, &st, &pressure, &raw);
        let (min_film, min_film_z) = input.min_film();
        Ok(FilmSolution {
            loads,
            pressure: grid.mirror(&pressure),
            min_film,
            min_film_z,
            min_film_theta: input.min_film_theta(),
            cavitated_fraction: loads::flagged_fraction(&st, &flags),
            iterations,
            residual,
        })
    }

    /// The three linear parts of the pressure (one factorisation, three solves on rayon).
    pub fn linear_parts(&mut self, input: &FilmInput) -> Result<LinearParts> {
        input.validate()?;
        let grid = self.grid;
        let st = Stencil::new(grid, input);
        let d = self.direct()?;
        d.factorize(&st, None)?;
        let mut cols = vec![
            solve::rhs(&st, &st.src_couette, input.p_top, input.p_bottom, None),
            solve::rhs(&st, &st.src_top, 0.0, 0.0, None),
            solve::rhs(&st, &st.src_bottom, 0.0, 0.0, None),
        ];
        d.solve_many(&mut cols)?;
        let mut it = cols.iter().map(|x| solve::scatter(grid, x, 0.0, 0.0));
        let mut next = || it.next().unwrap_or_default();
        let mut base = next();
        let (top, bottom) = (next(), next());
        for i in 0..grid.n_half() {
            base[grid.node(i, 0)] = input.p_top;
            base[grid.node(i, grid.n_z - 1)] = input.p_bottom;
        }
        Ok(LinearParts { base, top, bottom })
    }

    /// Squeeze-film damping matrix of the full (uncavitated) film in the generalised
    /// coordinates `(e_t, e_b)`: `D_ij = −∂Q_i/∂ė_j` (N·s/m) with `Q_t = −∫∫ p cos θ (1 − z/L) dA`
    /// and `Q_b = −∫∫ p cos θ (z/L) dA`. Symmetric positive definite by reciprocity.
    pub fn squeeze_damping(&mut self, input: &FilmInput) -> Result<[[f64; 2]; 2]> {
        let parts = self.linear_parts(input)?;
        let st = Stencil::new(self.grid, input);
        let lt = loads::integrate(input, &st, &parts.top, &parts.top);
        let lb = loads::integrate(input, &st, &parts.bottom, &parts.bottom);
        Ok([
            [-lt.force_top, -lb.force_top],
            [-lt.force_bottom, -lb.force_bottom],
        ])
    }
}

/// `max |K p − f| / (diag · scale)` over free interior nodes.
fn relative_residual(
    st: &Stencil,
    f: &[f64],
    p: &[f64],
    active: Option<&[bool]>,
    p_ref: f64,
) -> f64 {
    let g = st.grid;
    let scale = solve::pressure_scale(p, p_ref);
    let mut worst: f64 = 0.0;
    for i in 0..g.n_half() {
        for j in 1..g.n_z - 1 {
            let k = g.node(i, j);
            if active.is_some_and(|a| a[k]) {
                continue;
            }
            let r = (st.apply(p, i, j) - f[k]).abs() / (st.diagonal(i, j) * scale);
            worst = worst.max(r);
        }
    }
    worst
}

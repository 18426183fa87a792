//! Cavitation models and the complementarity (Swift–Stieber) solve.
//!
//! The cavitation threshold is the gas line `p_g(z)`, linear between the end pressures
//! (DESIGN §3). `None` keeps the full (Sommerfeld) film, `Gumbel` solves the linear problem
//! and replaces `p < p_g` by `p_g` in the load integrals, `Reynolds` imposes `p >= p_g` with
//! complementarity, which at the rupture boundary gives `p = p_g` and zero normal gradient.

use crate::assemble::Stencil;
use crate::error::{invalid, Error, Result};
use crate::film::FilmInput;
use crate::solve::{rhs, scatter, Factor};

/// The cavitation model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cavitation {
    /// Full film: negative gauge pressures are kept (an oracle, not physics).
    None,
    /// Half-Sommerfeld style: clamp to the gas line after the linear solve.
    Gumbel,
    /// Swift–Stieber: `p >= p_g` with complementarity.
    Reynolds,
}

impl std::str::FromStr for Cavitation {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "none" => Ok(Self::None),
            "gumbel" => Ok(Self::Gumbel),
            "reynolds" => Ok(Self::Reynolds),
            other => Err(invalid(
                "cavitation",
                format!("{other:?}"),
                "must be one of 'none', 'gumbel', 'reynolds'",
            )),
        }
    }
}

impl Cavitation {
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Gumbel => "gumbel",
            Self::Reynolds => "reynolds",
        }
    }
}

/// The gas line as a half-ring node field.
pub fn gas_line(stencil: &Stencil, input: &FilmInput) -> Vec<f64> {
    let g = stencil.grid;
    let mut out = vec![0.0; g.half_nodes()];
    for i in 0..g.n_half() {
        for j in 0..g.n_z {
            out[g.node(i, j)] = input.gas_pressure(j as f64 * stencil.dz);
        }
    }
    out
}

/// Outcome of the complementarity solve.
#[derive(Debug, Clone)]
pub struct ActiveSetSolution {
    /// Half-ring pressure node field (Pa), `>= p_g` everywhere.
    pub pressure: Vec<f64>,
    /// Nodes held at the gas line.
    pub active: Vec<bool>,
    /// Number of linear solves (factorisations) used.
    pub iterations: usize,
}

/// Primal–dual active-set method for `p >= g`, `K p − f >= 0`, `(p − g)·(K p − f) = 0`
/// (Hintermüller, Ito & Kunisch 2003). `K` is an M-matrix, so the iteration terminates in a
/// finite number of steps with the unique solution, the same one projected SOR converges to.
pub fn active_set(
    solver: &mut Factor,
    stencil: &Stencil,
    f: &[f64],
    gas: &[f64],
    p_top: f64,
    p_bottom: f64,
    max_iter: usize,
) -> Result<ActiveSetSolution> {
    let g = stencil.grid;
    let nz = g.n_z;
    let mut active = vec![false; g.half_nodes()];
    let mut p = Vec::new();
    for it in 1..=max_iter {
        solver.factorize(stencil, if it == 1 { None } else { Some(&active) })?;
        let mut x = rhs(
            stencil,
            f,
            p_top,
            p_bottom,
            if it == 1 { None } else { Some((&active, gas)) },
        );
        solver.solve_in_place(&mut x)?;
        p = scatter(g, &x, p_top, p_bottom);
        // Round-off in absolute pressures sets the floor of the decision tolerance.
        let pscale = p
            .iter()
            .fold(p_top.abs().max(p_bottom.abs()), |a, &v| a.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        let tol = 1e-10 * pscale;
        let mut changed = false;
        for i in 0..g.n_half() {
            for j in 1..nz - 1 {
                let k = g.node(i, j);
                let now = if active[k] {
                    // Multiplier λ = (K p − f)_k; release the node when it pulls the film up.
                    let lambda = stencil.apply(&p, i, j) - f[k];
                    lambda > -tol * stencil.diagonal(i, j)
                } else {
                    p[k] < gas[k] - tol
                };
                if now != active[k] {
                    active[k] = now;
                    changed = true;
                }
            }
        }
        if !changed {
            for (pk, gk) in p.iter_mut().zip(gas) {
                // Round-off only: the inactive nodes satisfy p >= g - tol.
                *pk = pk.max(*gk);
            }
            return Ok(ActiveSetSolution {
                pressure: p,
                active,
                iterations: it,
            });
        }
    }
    let worst = p
        .iter()
        .zip(gas)
        .fold(0.0_f64, |a, (pk, gk)| a.max(gk - pk));
    Err(Error::Convergence {
        method: "active-set cavitation solve",
        iterations: max_iter,
        residual: worst,
    })
}

//! The Swift–Stieber complementarity problem `p >= g`, `K p − f >= 0`,
//! `(p − g)·(K p − f) = 0` by the primal–dual active-set method on a factorisation.

use super::{rhs, scatter, Factor, Interrupt};
use crate::assemble::Stencil;
use crate::cavitation::swift_stieber::update_held;
use crate::error::{Error, Result};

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

/// Primal–dual active-set iteration (Hintermüller, Ito & Kunisch 2003). `K` is an
/// M-matrix, so it terminates in finitely many steps with the unique solution, the one
/// projected SOR converges to. Held nodes become identity rows, so the sparsity pattern —
/// and the symbolic factorisation — stays the same.
#[allow(clippy::too_many_arguments)]
pub fn active_set(
    solver: &mut Factor,
    stencil: &Stencil,
    f: &[f64],
    gas: &[f64],
    p_top: f64,
    p_bottom: f64,
    max_iter: usize,
    interrupted: &Interrupt<'_>,
) -> Result<ActiveSetSolution> {
    let g = stencil.grid;
    let mut active = vec![false; g.half_nodes()];
    let mut p = Vec::new();
    for it in 1..=max_iter {
        if interrupted() {
            return Err(Error::Interrupted);
        }
        let held = (it > 1).then_some(active.as_slice());
        solver.factorize(stencil, held)?;
        let mut x = rhs(stencil, f, p_top, p_bottom, held.map(|h| (h, gas)));
        solver.solve_in_place(&mut x)?;
        p = scatter(g, &x, p_top, p_bottom);
        if !update_held(stencil, &p, f, gas, (p_top, p_bottom), &mut active) {
            for (pk, gk) in p.iter_mut().zip(gas) {
                // Round-off only: the free nodes satisfy p >= g − tol.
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
        crank_angle: None,
    })
}

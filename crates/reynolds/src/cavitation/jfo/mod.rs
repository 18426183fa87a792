//! The mass-conserving film (Jakobsson–Floberg–Olsson, in the p–θ form of Elrod–Adams):
//! pressure and oil content from one conservative finite-volume balance
//! (docs/theory.md, "Mass-conserving cavitation").
//!
//! Unknowns per interior node: the pressure `p` where the film is full (`θ = 1`), the oil
//! content `m = θ h` (m of oil per unit area) where it is cavitated (`p = p_cav`). The cell
//! balance, in the stencil's scaling (`K p = f`, times `κ = C³/(6μ)` it is m³/s):
//!
//! `Σ a_f (p_k − p_nb) + c_U Σ_± ∓ h̄_{j±½} θ_up + c_t (m_k^{n+1} − m_k^n) = 0`,
//!
//! with the Couette flux `−(U/2) h θ` of the piston frame upwinded in the content only (the
//! face gap is exact, so a full film reduces to the Reynolds stencil bit for bit) and
//! implicit Euler in time. In a full cell `m^{n+1} = h^{n+1} = h^n + Δt ∂h/∂t(v)`, which is
//! the squeeze term linear in the velocities; in a cavitated cell the content itself is the
//! unknown. In the unknowns of complementarity, the gauge pressure `P = p − p_cav` and the
//! void `r = h^{n+1} − m^{n+1}` (`P >= 0`, `r >= 0`, `P r = 0`), the balance is linear in
//! `(P, r)` and in the velocities `v`; the content carried across a face is `1 − r/h^n` of
//! the upwind node (exactly 1 in the full film). `Problem::solve` is a semismooth Newton on
//! the balance, the complementarity and (in the stepper) the equations of motion: with the
//! min function each step solves one split into full and cavitated cells exactly (the
//! primal–dual active-set method); where those steps cycle it falls back to the
//! Fischer–Burmeister function with a line search (the FBNS method of Woloszynski et al.
//! 2015) and ends with an active-set step, so the balance closes to round-off either way.

mod content;
mod newton;
mod problem;
mod transport;

pub use content::{node_film, remap, remap_tangent, volume, Content, Remap};
pub use newton::{Coupling, Linear, Ncp, PositionDerivative, Seen, Solved, VelocityColumns};
pub use problem::{Pair, Problem};
pub use transport::Transport;

use crate::error::{invalid, pressure, Result};
use crate::supply::EndSupply;

/// Boundary conditions of the mass-conserving film.
#[derive(Debug, Clone, PartialEq)]
pub struct Jfo {
    /// Cavity pressure `p_cav` (Pa, absolute); `None`: the pressure at the band's lower end
    /// (the crankcase: the oil is saturated with refrigerant there and gives gas off below).
    pub cavity_pressure: Option<f64>,
    /// The oil fed at the crown and at the band's lower end.
    pub supply: EndSupply,
    /// The face oil fraction of the Couette transport of the content.
    pub transport: Transport,
}

impl Default for Jfo {
    fn default() -> Self {
        Self {
            cavity_pressure: None,
            supply: EndSupply::FLOODED,
            transport: Transport::Upwind,
        }
    }
}

impl Jfo {
    pub fn validate(&self) -> Result<()> {
        self.supply.validate()?;
        if let Some(p) = self.cavity_pressure {
            pressure("cavity_pressure", p)?;
        }
        Ok(())
    }

    /// The cavity pressure for end pressures `p_top`, `p_bottom`; it may not exceed either.
    pub fn cavity_pressure_for(&self, p_top: f64, p_bottom: f64) -> Result<f64> {
        let p = self.cavity_pressure.unwrap_or(p_bottom);
        if p > p_top.min(p_bottom) * (1.0 + 1e-12) {
            return Err(invalid(
                "cavity_pressure",
                p,
                &format!(
                    "must not exceed the end pressures ({p_top} Pa at the crown, {p_bottom} Pa \
                     at the band's end)"
                ),
            ));
        }
        Ok(p)
    }
}

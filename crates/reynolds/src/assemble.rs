//! The 5-point finite-volume stencil of the Reynolds equation (paper Eqs. 9–10).
//!
//! The equation is scaled by `R²/C³` (θ and `z̄ = z/R`, `h̄ = h/C`), pressure stays in Pa:
//!
//! `∂θ(h̄³ ∂θ p) + ∂z̄(h̄³ ∂z̄ p) = −6 μ U (R/C²) ∂h̄/∂z̄ + 12 μ (R²/C³) ∂h/∂t`.
//!
//! Integrated over the cell of node `(i, j)` it reads `Σ a_f (p_nb − p_P) = S ΔθΔz̄`, which
//! we store as the symmetric positive definite system `K p = f` with `K_PP = Σ a_f`,
//! `K_P,nb = −a_f` and `f = −S ΔθΔz̄` (+ Dirichlet terms). `h̄³` is evaluated at the face
//! midpoints; the Couette source uses face values of `h̄`, so it is conservative and, `h`
//! being linear in `z`, exact.

use crate::film::FilmInput;
use crate::grid::Grid;

/// Face coefficients and source terms of one film problem.
#[derive(Debug, Clone)]
pub struct Stencil {
    pub grid: Grid,
    /// `a_E` between node `(i, j)` and `(i+1 mod n_theta, j)`, at `node(i, j)`.
    pub ae: Vec<f64>,
    /// `a_N` between node `(i, j)` and `(i, j+1)`, at `i·(n_z−1) + j`.
    pub an: Vec<f64>,
    /// Couette (wedge) source per node (zero on the boundary rows).
    pub src_couette: Vec<f64>,
    /// Squeeze source per node for a unit crown velocity `ė_t = 1 m/s`.
    pub src_top: Vec<f64>,
    /// Squeeze source per node for a unit skirt-bottom velocity `ė_b = 1 m/s`.
    pub src_bottom: Vec<f64>,
    /// Axial node spacing (m).
    pub dz: f64,
    /// Axial node spacing over the radius, `Δz̄ = Δz/R`.
    pub dzb: f64,
}

impl Stencil {
    /// Builds the stencil for `input` on `grid`. `input` must have been validated.
    pub fn new(grid: Grid, input: &FilmInput) -> Self {
        let (nt, nz) = (grid.n_theta, grid.n_z);
        let r = input.radius;
        let c = input.clearance;
        let dth = grid.dtheta();
        let dz = input.band_end / (nz - 1) as f64;
        let dzb = dz / r;
        let hbar = |theta: f64, z: f64| input.film(theta, z) / c;

        let mut ae = vec![0.0; nt * nz];
        let mut an = vec![0.0; nt * (nz - 1)];
        for i in 0..nt {
            let th = grid.theta(i);
            let th_e = th + 0.5 * dth;
            for j in 0..nz {
                let z = j as f64 * dz;
                ae[grid.node(i, j)] = hbar(th_e, z).powi(3) * dzb / dth;
                if j + 1 < nz {
                    an[i * (nz - 1) + j] = hbar(th, z + 0.5 * dz).powi(3) * dth / dzb;
                }
            }
        }

        let couette = 6.0 * input.viscosity * input.sliding_speed * r / (c * c) * dth;
        let squeeze = 12.0 * input.viscosity * r * r / (c * c * c) * dth * dzb;
        let mut src_couette = vec![0.0; nt * nz];
        let mut src_top = vec![0.0; nt * nz];
        let mut src_bottom = vec![0.0; nt * nz];
        for i in 0..nt {
            let th = grid.theta(i);
            let cos = th.cos();
            for j in 1..nz - 1 {
                let z = j as f64 * dz;
                let k = grid.node(i, j);
                src_couette[k] = couette * (hbar(th, z + 0.5 * dz) - hbar(th, z - 0.5 * dz));
                let s = z / input.piston_length;
                // ∂h/∂t = −(ė_t (1 − s) + ė_b s) cos θ, and f = −S ΔθΔz̄.
                src_top[k] = squeeze * (1.0 - s) * cos;
                src_bottom[k] = squeeze * s * cos;
            }
        }
        Self {
            grid,
            ae,
            an,
            src_couette,
            src_top,
            src_bottom,
            dz,
            dzb,
        }
    }

    /// `a_N` between `(i, j)` and `(i, j+1)`.
    #[inline]
    pub fn a_north(&self, i: usize, j: usize) -> f64 {
        self.an[i * (self.grid.n_z - 1) + j]
    }

    /// `a_E` between `(i, j)` and `(i+1, j)`.
    #[inline]
    pub fn a_east(&self, i: usize, j: usize) -> f64 {
        self.ae[self.grid.node(i, j)]
    }

    /// West neighbour column of `i` on the periodic ring.
    #[inline]
    pub fn west(&self, i: usize) -> usize {
        (i + self.grid.n_theta - 1) % self.grid.n_theta
    }

    /// East neighbour column of `i` on the periodic ring.
    #[inline]
    pub fn east(&self, i: usize) -> usize {
        (i + 1) % self.grid.n_theta
    }

    /// Diagonal `K_PP` at interior node `(i, j)`.
    #[inline]
    pub fn diagonal(&self, i: usize, j: usize) -> f64 {
        self.a_east(i, j)
            + self.a_east(self.west(i), j)
            + self.a_north(i, j)
            + self.a_north(i, j - 1)
    }

    /// `(K p)` at interior node `(i, j)` for a full node field `p` (boundary rows included).
    #[inline]
    pub fn apply(&self, p: &[f64], i: usize, j: usize) -> f64 {
        let g = &self.grid;
        let w = self.west(i);
        let e = self.east(i);
        self.diagonal(i, j) * p[g.node(i, j)]
            - self.a_east(i, j) * p[g.node(e, j)]
            - self.a_east(w, j) * p[g.node(w, j)]
            - self.a_north(i, j) * p[g.node(i, j + 1)]
            - self.a_north(i, j - 1) * p[g.node(i, j - 1)]
    }

    /// Source `f` per node for the given squeeze velocities (m/s), without Dirichlet terms.
    pub fn source(&self, de_top: f64, de_bottom: f64) -> Vec<f64> {
        self.src_couette
            .iter()
            .zip(&self.src_top)
            .zip(&self.src_bottom)
            .map(|((c, t), b)| c + de_top * t + de_bottom * b)
            .collect()
    }
}

//! Load, friction and flow integrals over the wetted band (DESIGN §4).
//!
//! Pressure integrals use the trapezoidal rule in `z` and the rectangle rule in `θ`
//! (spectrally accurate on the periodic ring); shear integrals use the midpoint rule on the
//! axial faces, where `∂p/∂z` is a centred difference. End flows use a second-order
//! one-sided difference for `∂p/∂z`, independent of the interior balance, so the mass
//! balance is a genuine check.

use crate::assemble::Stencil;
use crate::film::FilmInput;

/// Integrated film quantities. SI units; signs as DESIGN §4.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Loads {
    /// Film force `F_h = −∫∫ p cos θ dA` (N, `+x`).
    pub force: f64,
    /// Film moment about the pin `M_h = −∫∫ p cos θ (z − z_pin) dA` (N·m).
    pub moment: f64,
    /// Friction force on the piston `F_f = ∫∫ τ dA` (N, `+z`).
    pub friction_force: f64,
    /// Friction moment about the pin `M_f = −∫∫ τ R cos θ dA` (N·m).
    pub friction_moment: f64,
    /// Axial flow relative to the bore through the crown end (m³/s, `+z`).
    pub flow_top: f64,
    /// Axial flow relative to the bore through the band's lower end (m³/s, `+z`).
    pub flow_bottom: f64,
    /// Generalised film force conjugate to `e_t`: `−∫∫ p cos θ (1 − z/L) dA` (N).
    pub force_top: f64,
    /// Generalised film force conjugate to `e_b`: `−∫∫ p cos θ (z/L) dA` (N).
    pub force_bottom: f64,
}

/// Integrates the loads of half-ring node field `p` (Pa) and the end flows of `p_flow`.
pub fn integrate(input: &FilmInput, stencil: &Stencil, p: &[f64], p_flow: &[f64]) -> Loads {
    let g = stencil.grid;
    let nz = g.n_z;
    let r = input.radius;
    let mu = input.viscosity;
    let u = input.sliding_speed;
    let dth = g.dtheta();
    let dz = stencil.dz;
    let l = input.piston_length;

    let mut out = Loads::default();
    for i in 0..g.n_half() {
        let cos = stencil.cos[i];
        let wr = g.ring_weight(i);
        // Pressure integrals, one column (fixed θ) at a time so that the sum order is fixed.
        let (mut fh, mut mh, mut ft, mut fb) = (0.0, 0.0, 0.0, 0.0);
        for j in 0..nz {
            let w = if j == 0 || j == nz - 1 { 0.5 * dz } else { dz };
            let z = j as f64 * dz;
            let pw = p[g.node(i, j)] * w;
            fh += pw;
            mh += pw * (z - input.pin_z);
            ft += pw * (1.0 - z / l);
            fb += pw * (z / l);
        }
        let a = -cos * r * dth * wr;
        out.force += a * fh;
        out.moment += a * mh;
        out.force_top += a * ft;
        out.force_bottom += a * fb;

        let (mut ff, mut mf) = (0.0, 0.0);
        for j in 0..nz - 1 {
            let z = (j as f64 + 0.5) * dz;
            let h = input.clearance - input.eccentricity(z) * cos;
            let dpdz = (p[g.node(i, j + 1)] - p[g.node(i, j)]) / dz;
            let tau = -0.5 * h * dpdz - mu * u / h;
            ff += tau;
            mf += tau;
        }
        out.friction_force += ff * r * dth * dz * wr;
        out.friction_moment -= mf * r * cos * r * dth * dz * wr;

        let q = |j0: usize, j1: usize, j2: usize, z: f64, sign: f64| {
            let dpdz = sign
                * (-3.0 * p_flow[g.node(i, j0)] + 4.0 * p_flow[g.node(i, j1)]
                    - p_flow[g.node(i, j2)])
                / (2.0 * dz);
            let h = input.clearance - input.eccentricity(z) * cos;
            (0.5 * u * h - h * h * h / (12.0 * mu) * dpdz) * r * dth * wr
        };
        out.flow_top += q(0, 1, 2, 0.0, 1.0);
        out.flow_bottom += q(nz - 1, nz - 2, nz - 3, input.band_end, -1.0);
    }
    out
}

/// Area-weighted fraction of the band whose (half-ring) nodes are flagged.
pub fn flagged_fraction(stencil: &Stencil, flags: &[bool]) -> f64 {
    let g = stencil.grid;
    let nz = g.n_z;
    let mut hit = 0.0;
    for i in 0..g.n_half() {
        for j in 0..nz {
            if flags[g.node(i, j)] {
                hit += g.ring_weight(i) * if j == 0 || j == nz - 1 { 0.5 } else { 1.0 };
            }
        }
    }
    hit / (g.n_theta as f64 * (nz - 1) as f64)
}

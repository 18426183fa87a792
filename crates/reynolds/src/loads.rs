//! Load, friction and flow integrals over the wetted band (docs/theory.md, "Loads").
//!
//! Pressure integrals use the trapezoidal rule in `z` and the rectangle rule in `θ`
//! (spectrally accurate on the periodic ring); shear integrals use the midpoint rule on the
//! axial faces, where `∂p/∂z` is a centred difference. Every load is linear in the nodal
//! pressures, so the quadrature is written once, as weights (`LoadWeights`), and used by
//! the film solver and the stepper alike. End flows use a second-order one-sided
//! difference for `∂p/∂z`, independent of the interior balance, so the mass balance is a
//! genuine check.

use crate::assemble::Stencil;
use crate::film::FilmInput;
use crate::grid::Grid;

/// The ring rule of every band integral (the rectangle rule in `θ`, spectrally accurate on
/// the periodic ring): the arc of half-ring column `i`, `w_i R Δθ` (m; `w_i` counts the
/// mirrored column).
#[inline]
pub fn arc(g: Grid, radius: f64, i: usize) -> f64 {
    g.ring_weight(i) * radius * g.dtheta()
}

/// The trapezoid rule in `z`: the length of node row `j` of a band of node spacing `dz`
/// (m; half a cell at the two ends).
#[inline]
pub fn trapezoid(g: Grid, dz: f64, j: usize) -> f64 {
    if j == 0 || j == g.n_z - 1 {
        0.5 * dz
    } else {
        dz
    }
}

/// Integrated film quantities. SI units; signs as docs/theory.md.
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

/// The loads as linear functionals of a half-ring pressure field:
/// `load = Σ_k w_k p_k + constant` (the constant is the Couette shear).
#[derive(Debug, Clone)]
pub struct LoadWeights {
    pub force: Vec<f64>,
    pub moment: Vec<f64>,
    pub friction: Vec<f64>,
    pub friction_moment: Vec<f64>,
    pub force_top: Vec<f64>,
    pub force_bottom: Vec<f64>,
    /// Couette shear `∫∫ −μU/h dA` (N) and its moment (N·m).
    pub friction0: f64,
    pub friction_moment0: f64,
}

impl LoadWeights {
    pub fn new(st: &Stencil, input: &FilmInput) -> Self {
        let mut w = Self::for_grid(st.grid);
        w.rebuild(st, input);
        w
    }

    /// Zero weights of `grid`'s half-ring nodes (`rebuild` fills them).
    pub fn for_grid(grid: Grid) -> Self {
        let n = grid.half_nodes();
        Self {
            force: vec![0.0; n],
            moment: vec![0.0; n],
            friction: vec![0.0; n],
            friction_moment: vec![0.0; n],
            force_top: vec![0.0; n],
            force_bottom: vec![0.0; n],
            friction0: 0.0,
            friction_moment0: 0.0,
        }
    }

    /// The weights of the film `input` on stencil `st` (of the weights' grid), in place:
    /// the arithmetic of `new`, without allocating.
    pub fn rebuild(&mut self, st: &Stencil, input: &FilmInput) {
        let g = st.grid;
        let nz = g.n_z;
        let (r, dz) = (input.radius, st.dz);
        let l = input.piston_length;
        let mu_u = input.viscosity * input.sliding_speed;
        let w = self;
        w.friction0 = 0.0;
        w.friction_moment0 = 0.0;
        for i in 0..g.n_half() {
            let cos = st.cos[i];
            let ring = arc(g, r, i);
            let h_face = |j: usize| st.face_film(input, i, j);
            for j in 0..nz {
                let k = g.node(i, j);
                let wz = trapezoid(g, dz, j);
                let z = j as f64 * dz;
                w.force[k] = -cos * ring * wz;
                w.moment[k] = w.force[k] * (z - input.pin_z);
                w.force_top[k] = w.force[k] * (1.0 - z / l);
                w.force_bottom[k] = w.force[k] * (z / l);
                // τ_p = −(h/2) ∂p/∂z on the faces j±½, summed with weight Δz.
                let mut f = 0.0;
                if j + 1 < nz {
                    f += 0.5 * h_face(j);
                }
                if j > 0 {
                    f -= 0.5 * h_face(j - 1);
                }
                w.friction[k] = ring * f;
                w.friction_moment[k] = -r * cos * ring * f;
            }
            for j in 0..nz - 1 {
                let tau0 = -mu_u / h_face(j);
                w.friction0 += ring * dz * tau0;
                w.friction_moment0 -= r * cos * ring * dz * tau0;
            }
        }
    }

    /// `[F_h, M_h, F_f, M_f]` of pressure field `p` (N, N·m).
    pub fn apply(&self, p: &[f64]) -> [f64; 4] {
        let [a, b, c, d] = self.linear(p);
        [a, b, c + self.friction0, d + self.friction_moment0]
    }

    /// The pressure-linear part of `apply` (for a pressure increment or a sensitivity).
    pub fn linear(&self, p: &[f64]) -> [f64; 4] {
        [
            dot(&self.force, p),
            dot(&self.moment, p),
            dot(&self.friction, p),
            dot(&self.friction_moment, p),
        ]
    }

    /// `Σ_k |w_k p_k|` per load `[F_h, M_h, F_f, M_f]`: the scale of the round-off of
    /// `linear(p)` (an absolute pressure integrates to a small net load from large terms).
    pub fn magnitude(&self, p: &[f64]) -> [f64; 4] {
        let abs_dot = |a: &[f64]| -> f64 { a.iter().zip(p).map(|(x, y)| (x * y).abs()).sum() };
        [
            abs_dot(&self.force),
            abs_dot(&self.moment),
            abs_dot(&self.friction),
            abs_dot(&self.friction_moment),
        ]
    }

    /// The weights of node `k`: `[F_h, M_h, F_f, M_f]` per Pa.
    #[inline]
    pub fn at(&self, k: usize) -> [f64; 4] {
        [
            self.force[k],
            self.moment[k],
            self.friction[k],
            self.friction_moment[k],
        ]
    }
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// End flows relative to the bore `(Q(0), Q(z1))` of half-ring field `p` (m³/s, `+z`).
pub fn end_flows(input: &FilmInput, stencil: &Stencil, p: &[f64]) -> (f64, f64) {
    let g = stencil.grid;
    let nz = g.n_z;
    let (r, mu, u) = (input.radius, input.viscosity, input.sliding_speed);
    let (dth, dz) = (g.dtheta(), stencil.dz);
    let (mut top, mut bottom) = (0.0, 0.0);
    for i in 0..g.n_half() {
        let (cos, cos2) = (stencil.cos[i], stencil.cos2[i]);
        let wr = g.ring_weight(i);
        let q = |j0: usize, j1: usize, j2: usize, z: f64, sign: f64| {
            let dpdz = sign * (-3.0 * p[g.node(i, j0)] + 4.0 * p[g.node(i, j1)] - p[g.node(i, j2)])
                / (2.0 * dz);
            let h = input.film_cos(cos, cos2, z);
            (0.5 * u * h - h * h * h / (12.0 * mu) * dpdz) * r * dth * wr
        };
        top += q(0, 1, 2, 0.0, 1.0);
        bottom += q(nz - 1, nz - 2, nz - 3, input.band_end, -1.0);
    }
    (top, bottom)
}

/// The gap's cross-section at `z` around the ring (m²): `Σ_i w_i R Δθ h(θ_i, z)`, the ring
/// rule of the load integrals (`2πR (C + δ(z))` to round-off: the `cos θ`, `cos 2θ` terms
/// sum to zero).
pub fn cross_section(input: &FilmInput, stencil: &Stencil, z: f64) -> f64 {
    let g = stencil.grid;
    (0..g.n_half())
        .map(|i| arc(g, input.radius, i) * input.film_cos(stencil.cos[i], stencil.cos2[i], z))
        .sum()
}

/// The flows through the band's two ends in every frame (m³/s, `+z`; docs/theory.md,
/// "Leakage"), converted in one place for every model.
///
/// The crown moves with the piston, so the flow relative to the crown is the flow relative
/// to the piston; relative to the bore it adds the gap's cross-section times the piston's
/// speed `U`. The band's lower end moves relative to the piston too when the skirt
/// protrudes from the bore (`z1` changes): the oil that end's own motion takes into the
/// band (`moved`) is subtracted from the flow out relative to the piston.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndFlows {
    /// Relative to the bore, at the crown and at the band's lower end.
    pub bore: (f64, f64),
    /// Relative to the piston, at the crown and at the band's lower end.
    pub piston: (f64, f64),
    /// Into the band at the crown, relative to the crown.
    pub inflow: f64,
    /// Out of the band at its lower end, relative to that end.
    pub leakage: f64,
}

impl EndFlows {
    /// From the flows relative to the piston `piston` and the oil `moved` into the band
    /// across its ends by the ends' motion relative to the piston over `dt` (m³, `> 0` in;
    /// `(0, 0)` for ends at rest on the piston, and for the steady film, `dt = None`).
    pub fn from_piston(
        input: &FilmInput,
        stencil: &Stencil,
        piston: (f64, f64),
        moved: (f64, f64),
        dt: Option<f64>,
    ) -> Self {
        let u = input.sliding_speed;
        let bore = (
            piston.0 + u * cross_section(input, stencil, 0.0),
            piston.1 + u * cross_section(input, stencil, input.band_end),
        );
        Self::frames(bore, piston, moved, dt)
    }

    /// As `from_piston`, from the flows relative to the bore.
    pub fn from_bore(
        input: &FilmInput,
        stencil: &Stencil,
        bore: (f64, f64),
        moved: (f64, f64),
        dt: Option<f64>,
    ) -> Self {
        let u = input.sliding_speed;
        let piston = (
            bore.0 - u * cross_section(input, stencil, 0.0),
            bore.1 - u * cross_section(input, stencil, input.band_end),
        );
        Self::frames(bore, piston, moved, dt)
    }

    /// As `from_bore`, with the ends' displacements relative to the bore over the step `dt`
    /// (m, `+z`): the crown's and the band's lower end's. The oil they sweep is the
    /// cross-section there times that displacement, so over a periodic cycle the swept
    /// volumes sum to zero exactly (with a speed at the step's end instead, the mismatch is
    /// O(Δt) per step in a volume some 10⁶ times the leakage of a step when the skirt has a
    /// profile).
    pub fn from_bore_displaced(
        input: &FilmInput,
        stencil: &Stencil,
        bore: (f64, f64),
        displaced: (f64, f64),
        dt: f64,
    ) -> Self {
        let u = input.sliding_speed;
        let (a_top, a_bottom) = (
            cross_section(input, stencil, 0.0),
            cross_section(input, stencil, input.band_end),
        );
        Self {
            bore,
            piston: (bore.0 - u * a_top, bore.1 - u * a_bottom),
            inflow: bore.0 - a_top * displaced.0 / dt,
            leakage: bore.1 - a_bottom * displaced.1 / dt,
        }
    }

    fn frames(bore: (f64, f64), piston: (f64, f64), moved: (f64, f64), dt: Option<f64>) -> Self {
        let (inflow, leakage) = match dt {
            Some(dt) => (piston.0 + moved.0 / dt, piston.1 - moved.1 / dt),
            None => piston,
        };
        Self {
            bore,
            piston,
            inflow,
            leakage,
        }
    }
}

/// Integrates the loads of half-ring node field `p` (Pa) and the end flows of `p_flow`.
pub fn integrate(input: &FilmInput, stencil: &Stencil, p: &[f64], p_flow: &[f64]) -> Loads {
    let w = LoadWeights::new(stencil, input);
    let [force, moment, friction_force, friction_moment] = w.apply(p);
    let (flow_top, flow_bottom) = end_flows(input, stencil, p_flow);
    Loads {
        force,
        moment,
        friction_force,
        friction_moment,
        flow_top,
        flow_bottom,
        force_top: dot(&w.force_top, p),
        force_bottom: dot(&w.force_bottom, p),
    }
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

impl LoadWeights {
    /// `∂[F_h, M_h, F_f, M_f]/∂e_w` of the load integrals at a held pressure field `p`
    /// (`w = 0` crown, `1` skirt bottom): only the shear depends on the gap, through
    /// `τ = −(h/2) ∂p/∂z − μU/h` with `∂h/∂e_w = −φ_w(z) cos θ`.
    pub fn position_derivative(st: &Stencil, input: &FilmInput, p: &[f64], w: usize) -> [f64; 4] {
        let g = st.grid;
        let nz = g.n_z;
        let (r, dz) = (input.radius, st.dz);
        let l = input.piston_length;
        let mu_u = input.viscosity * input.sliding_speed;
        let shape = |z: f64| if w == 0 { 1.0 - z / l } else { z / l };
        let (mut ff, mut fm) = (0.0, 0.0);
        for i in 0..g.n_half() {
            let cos = st.cos[i];
            let ring = arc(g, r, i);
            let mut col = 0.0;
            for j in 0..nz - 1 {
                let zf = (j as f64 + 0.5) * dz;
                let h = st.face_film(input, i, j);
                let dh = -shape(zf) * cos;
                col +=
                    0.5 * dh * (p[g.node(i, j)] - p[g.node(i, j + 1)]) + dz * mu_u / (h * h) * dh;
            }
            ff += ring * col;
            fm -= r * cos * ring * col;
        }
        [0.0, 0.0, ff, fm]
    }
}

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
//!
//! The problem is solved on the half ring (see `grid`): the cells of the columns at θ = 0
//! and π are half cells, their rows are scaled by `1/2`, which keeps `K` symmetric.

use crate::film::FilmInput;
use crate::grid::Grid;

/// Face coefficients and source terms of one film problem on the half ring.
#[derive(Debug, Clone)]
pub struct Stencil {
    pub grid: Grid,
    /// `a_E` between node `(i, j)` and `(i+1, j)`, at `node(i, j)`, `i < n_theta/2`.
    pub ae: Vec<f64>,
    /// `a_N` between node `(i, j)` and `(i, j+1)`, at `i·(n_z−1) + j`, already multiplied by
    /// the row scale of column `i`.
    pub an: Vec<f64>,
    /// Couette (wedge) source per node, row-scaled (zero on the boundary rows), with the
    /// squeeze of the bore's profile sliding under the piston (also ∝ `U`).
    pub src_couette: Vec<f64>,
    /// Squeeze source per node for a unit crown velocity `ė_t = 1 m/s`, row-scaled.
    pub src_top: Vec<f64>,
    /// Squeeze source per node for a unit skirt-bottom velocity `ė_b = 1 m/s`, row-scaled.
    pub src_bottom: Vec<f64>,
    /// Diagonal `K_PP` per node (interior rows).
    pub diag: Vec<f64>,
    /// `cos θ_i` per half-ring column.
    pub cos: Vec<f64>,
    /// `cos 2θ_i` per half-ring column.
    pub cos2: Vec<f64>,
    /// The Couette coefficient `6 μ U R/C² Δθ` of the wedge source (row scale apart; the
    /// mass-conserving film's flux factor too).
    pub couette: f64,
    /// The squeeze coefficient `12 μ R²/C³ Δθ Δz̄` (the mass-conserving film's storage
    /// factor is this over `Δt`).
    pub squeeze: f64,
    /// Axial node spacing (m).
    pub dz: f64,
    /// Axial node spacing over the radius, `Δz̄ = Δz/R`.
    pub dzb: f64,
    /// The tables `rebuild` evaluates the coefficients from, kept for the next rebuild.
    tables: Tables,
}

/// The per-film tables of `Stencil::rebuild` (reused: a rebuild allocates nothing).
#[derive(Debug, Clone, Default)]
struct Tables {
    /// `cos(θ_i + Δθ/2)`: the angular faces (the grid's only).
    cos_face: Vec<f64>,
    /// `e(z)/C` at the nodes and at the axial faces.
    e_node: Vec<f64>,
    e_face: Vec<f64>,
    /// The gap's deviation over `C` (skirt and bore) at the nodes and at the axial faces.
    d_node: Vec<f64>,
    d_face: Vec<f64>,
    /// The bore's deviation over `C` at the axial faces (empty for a straight bore).
    b_face: Vec<f64>,
}

/// The row scale of half-ring column `i`: half its ring weight (the symmetry columns 0
/// and π are half cells), which keeps `K` symmetric.
#[inline]
fn row_scale(grid: Grid, i: usize) -> f64 {
    0.5 * grid.ring_weight(i)
}

/// `cos 2θ`.
#[inline]
fn cos2(t: f64) -> f64 {
    (2.0 * t).cos()
}

impl Stencil {
    /// The row scale of half-ring column `i` (see `an`).
    #[inline]
    pub fn row_scale(&self, i: usize) -> f64 {
        row_scale(self.grid, i)
    }

    /// Builds the stencil for `input` on `grid`. `input` must have been validated.
    pub fn new(grid: Grid, input: &FilmInput) -> Self {
        let mut st = Self::for_grid(grid);
        st.rebuild(input);
        st
    }

    /// A stencil of `grid` with its storage allocated and the coefficients zero (`rebuild`
    /// fills them).
    pub fn for_grid(grid: Grid) -> Self {
        let (m, nz) = (grid.n_half(), grid.n_z);
        let dth = grid.dtheta();
        let n = m * nz;
        Self {
            grid,
            ae: vec![0.0; n],
            an: vec![0.0; m * (nz - 1)],
            src_couette: vec![0.0; n],
            src_top: vec![0.0; n],
            src_bottom: vec![0.0; n],
            diag: vec![0.0; n],
            cos: (0..m).map(|i| grid.theta(i).cos()).collect(),
            cos2: (0..m).map(|i| cos2(grid.theta(i))).collect(),
            couette: 0.0,
            squeeze: 0.0,
            dz: 0.0,
            dzb: 0.0,
            tables: Tables {
                cos_face: (0..m).map(|i| (grid.theta(i) + 0.5 * dth).cos()).collect(),
                e_node: Vec::with_capacity(nz),
                e_face: Vec::with_capacity(nz - 1),
                d_node: Vec::with_capacity(nz),
                d_face: Vec::with_capacity(nz - 1),
                b_face: Vec::with_capacity(nz - 1),
            },
        }
    }

    /// Rebuilds the coefficients and sources in place for `input` (validated), on the
    /// stencil's own grid: the arithmetic of `new`, without allocating.
    pub fn rebuild(&mut self, input: &FilmInput) {
        let grid = self.grid;
        let (m, nz) = (grid.n_half(), grid.n_z);
        let r = input.radius;
        let c = input.clearance;
        let dth = grid.dtheta();
        let dz = input.band_end / (nz - 1) as f64;
        let dzb = dz / r;
        let Tables {
            cos_face,
            e_node,
            e_face,
            d_node,
            d_face,
            b_face,
        } = &mut self.tables;
        let cos = &self.cos;
        // e(z)/C at the nodes and at the axial faces.
        let ebar = |z: f64| input.eccentricity(z) / c;
        refill(e_node, (0..nz).map(|j| ebar(j as f64 * dz)));
        refill(e_face, (0..nz - 1).map(|j| ebar((j as f64 + 0.5) * dz)));
        // The skirt's profile over C: δ(z)/C at nodes and faces, δ₂/C. Skipped entirely for
        // the straight, round skirt, whose arithmetic stays exactly as without a profile.
        let prof = &input.profile;
        let flat = prof.is_zero();
        // The bore's deviation facing the piston, δ_b(s + z)/C, joins the skirt's in the gap
        // (nodes and faces); its faces also give the bore's sliding squeeze below.
        let gap_dev = |z: f64| {
            if prof.bore.is_zero() {
                prof.axial(z) / c
            } else {
                (prof.axial(z) + prof.bore_at(z)) / c
            }
        };
        refill(d_node, (0..nz).map(|j| gap_dev(j as f64 * dz)));
        refill(d_face, (0..nz - 1).map(|j| gap_dev((j as f64 + 0.5) * dz)));
        b_face.clear();
        if !prof.bore.is_zero() {
            b_face.extend((0..nz - 1).map(|j| prof.bore_at((j as f64 + 0.5) * dz) / c));
        }
        let d2 = prof.ovality / c;
        let scale = |i: usize| row_scale(grid, i);

        let (ae, an) = (&mut self.ae, &mut self.an);
        ae.fill(0.0);
        an.fill(0.0);
        for i in 0..m {
            let (c2_face, c2) = (cos2(grid.theta(i) + 0.5 * dth), cos2(grid.theta(i)));
            for j in 0..nz {
                if i + 1 < m {
                    let mut h = 1.0 - e_node[j] * cos_face[i];
                    if !flat {
                        h += d_node[j] + d2 * c2_face;
                    }
                    ae[grid.node(i, j)] = h.powi(3) * dzb / dth;
                }
                if j + 1 < nz {
                    let mut h = 1.0 - e_face[j] * cos[i];
                    if !flat {
                        h += d_face[j] + d2 * c2;
                    }
                    an[i * (nz - 1) + j] = scale(i) * h.powi(3) * dth / dzb;
                }
            }
        }

        let couette = 6.0 * input.viscosity * input.sliding_speed * r / (c * c) * dth;
        let squeeze = 12.0 * input.viscosity * r * r / (c * c * c) * dth * dzb;
        let (src_couette, src_top, src_bottom, diag) = (
            &mut self.src_couette,
            &mut self.src_top,
            &mut self.src_bottom,
            &mut self.diag,
        );
        for v in [
            &mut *src_couette,
            &mut *src_top,
            &mut *src_bottom,
            &mut *diag,
        ] {
            v.fill(0.0);
        }
        for i in 0..m {
            let (sc, cs) = (scale(i), cos[i]);
            for j in 1..nz - 1 {
                let k = grid.node(i, j);
                // Face values of h̄ differ by −(ē_{j+½} − ē_{j−½}) cos θ + δ̄_{j+½} − δ̄_{j−½}.
                let mut dh = -(e_face[j] - e_face[j - 1]) * cs;
                if !flat {
                    dh += d_face[j] - d_face[j - 1];
                }
                if !b_face.is_empty() {
                    // The bore slides at −U under the piston: ∂h/∂t gains U δ_b'(s + z),
                    // whose cell integral is U (δ_b,j+½ − δ_b,j−½); in f = −S ΔθΔz̄ it is
                    // −2 c_U Δδ̄_b, so the bore's net term is −c_U Δδ̄_b, the skirt's
                    // wedge with the opposite sign (docs/theory.md).
                    dh -= 2.0 * (b_face[j] - b_face[j - 1]);
                }
                src_couette[k] = sc * couette * dh;
                let s = j as f64 * dz / input.piston_length;
                // ∂h/∂t = −(ė_t (1 − s) + ė_b s) cos θ, and f = −S ΔθΔz̄.
                src_top[k] = sc * squeeze * (1.0 - s) * cs;
                src_bottom[k] = sc * squeeze * s * cs;
                let west = if i > 0 { ae[grid.node(i - 1, j)] } else { 0.0 };
                diag[k] = ae[k] + west + an[i * (nz - 1) + j] + an[i * (nz - 1) + j - 1];
            }
        }
        self.couette = couette;
        self.squeeze = squeeze;
        self.dz = dz;
        self.dzb = dzb;
    }

    /// The film thickness `h` (m) at axial face `j + ½` of half-ring column `i`: the one
    /// evaluation of the face gaps for the shear, the conductances' position derivative
    /// and the mass-conserving film's face flux (the conductances of `rebuild` take theirs
    /// from the tables of `e/C` and `δ/C`, rounded otherwise: kept for their bits).
    #[inline]
    pub fn face_film(&self, input: &FilmInput, i: usize, j: usize) -> f64 {
        input.film_cos(self.cos[i], self.cos2[i], (j as f64 + 0.5) * self.dz)
    }

    /// `a_N` (row-scaled) between `(i, j)` and `(i, j+1)`.
    #[inline]
    pub fn a_north(&self, i: usize, j: usize) -> f64 {
        self.an[i * (self.grid.n_z - 1) + j]
    }

    /// `a_E` between `(i, j)` and `(i+1, j)`; zero past θ = π.
    #[inline]
    pub fn a_east(&self, i: usize, j: usize) -> f64 {
        self.ae[self.grid.node(i, j)]
    }

    /// Diagonal `K_PP` at interior node `(i, j)`.
    #[inline]
    pub fn diagonal(&self, i: usize, j: usize) -> f64 {
        self.diag[self.grid.node(i, j)]
    }

    /// `(K p)` at interior node `(i, j)` for a half-ring node field `p` (boundary rows
    /// included).
    #[inline]
    pub fn apply(&self, p: &[f64], i: usize, j: usize) -> f64 {
        let g = &self.grid;
        let k = g.node(i, j);
        let mut v =
            self.diag[k] * p[k] - self.a_north(i, j) * p[k + 1] - self.a_north(i, j - 1) * p[k - 1];
        if i + 1 < g.n_half() {
            v -= self.ae[k] * p[g.node(i + 1, j)];
        }
        if i > 0 {
            let w = g.node(i - 1, j);
            v -= self.ae[w] * p[w];
        }
        v
    }

    /// Source `f` per node for the given squeeze velocities (m/s), without Dirichlet terms.
    pub fn source(&self, de_top: f64, de_bottom: f64) -> Vec<f64> {
        let mut f = vec![0.0; self.src_couette.len()];
        self.source_into(de_top, de_bottom, &mut f);
        f
    }

    /// `source` into `out` (a half-ring node field).
    pub fn source_into(&self, de_top: f64, de_bottom: f64, out: &mut [f64]) {
        let parts = self
            .src_couette
            .iter()
            .zip(&self.src_top)
            .zip(&self.src_bottom);
        for (o, ((c, t), b)) in out.iter_mut().zip(parts) {
            *o = c + de_top * t + de_bottom * b;
        }
    }
}

/// Refills `v` from `it` (its capacity reused).
fn refill(v: &mut Vec<f64>, it: impl Iterator<Item = f64>) {
    v.clear();
    v.extend(it);
}

impl Stencil {
    /// The sensitivity sources of the film to the held positions: `∂f/∂e_w − (∂K/∂e_w) p`
    /// for `w = 0` (crown, `e_t`) and `1` (skirt bottom, `e_b`), half-ring node fields
    /// (zero on the boundary rows). `p` is the solved pressure with its boundary rows.
    /// Solving `K q = ·` with them gives `∂p/∂e_w` at fixed velocities: the film's part of
    /// the tangent of a crank step. `h̄` is linear in `e` (`∂h̄/∂e_w = −φ_w(z) cos θ / C`
    /// with `φ_0 = 1 − z/L`, `φ_1 = z/L`), so the Couette source's derivative is constant;
    /// a face's `∂a/∂e_w` is `φ_w` at the face times one factor shared by both `w`.
    pub fn position_sensitivities(&self, input: &FilmInput, p: &[f64]) -> [Vec<f64>; 2] {
        let n = self.grid.half_nodes();
        let mut out = [vec![0.0; n], vec![0.0; n]];
        self.position_sensitivities_into(input, p, &mut SensitivityTables::default(), &mut out);
        out
    }

    /// `position_sensitivities` into `out` (resized to the half-ring nodes, every node
    /// written), its tables in `tables`: the same arithmetic, nothing allocated once the
    /// buffers have their sizes (the tracked tangent's, `tests/alloc.rs`).
    pub fn position_sensitivities_into(
        &self,
        input: &FilmInput,
        p: &[f64],
        tables: &mut SensitivityTables,
        out: &mut [Vec<f64>; 2],
    ) {
        let g = self.grid;
        let (m, nz) = (g.n_half(), g.n_z);
        let (c, l) = (input.clearance, input.piston_length);
        let dth = g.dtheta();
        let (dz, dzb) = (self.dz, self.dzb);
        let scale = |i: usize| row_scale(g, i);
        let couette = 6.0 * input.viscosity * input.sliding_speed * input.radius / (c * c) * dth;
        let hbar = |cos_t: f64, cos_2t: f64, z: f64| input.film_cos(cos_t, cos_2t, z) / c;
        // ∂a/∂e over φ_w: a_E between (i, j) and (i + 1, j) at node (i, j); a_N between
        // (i, j) and (i, j + 1) at i·(n_z − 1) + j.
        let SensitivityTables {
            dae,
            dan,
            node_shape,
            face_shape,
        } = tables;
        zeroed(dae, m * nz);
        zeroed(dan, m * (nz - 1));
        for i in 0..m {
            let (tf, t) = (g.theta(i) + 0.5 * dth, g.theta(i));
            let (cf, c2f, ct) = (tf.cos(), (2.0 * tf).cos(), t.cos());
            for j in 0..nz {
                if i + 1 < m {
                    let h = hbar(cf, c2f, j as f64 * dz);
                    dae[g.node(i, j)] = 3.0 * h * h * (-cf / c) * dzb / dth;
                }
                if j + 1 < nz {
                    let h = self.face_film(input, i, j) / c;
                    dan[i * (nz - 1) + j] = scale(i) * 3.0 * h * h * (-ct / c) * dth / dzb;
                }
            }
        }
        // φ_1 at the nodes and faces (φ_0 = 1 − φ_1).
        refill(node_shape, (0..nz).map(|j| j as f64 * dz / l));
        refill(face_shape, (0..nz - 1).map(|j| (j as f64 + 0.5) * dz / l));
        for field in out.iter_mut() {
            zeroed(field, g.half_nodes());
        }
        for i in 0..m {
            let ct = self.cos[i];
            for j in 1..nz - 1 {
                let k = g.node(i, j);
                let mut ring = 0.0;
                if i + 1 < m {
                    ring += dae[k] * (p[k] - p[g.node(i + 1, j)]);
                }
                if i > 0 {
                    let west = g.node(i - 1, j);
                    ring += dae[west] * (p[k] - p[west]);
                }
                let north = dan[i * (nz - 1) + j] * (p[k] - p[g.node(i, j + 1)]);
                let south = dan[i * (nz - 1) + j - 1] * (p[k] - p[g.node(i, j - 1)]);
                let (s_n, s_s, s_k) = (face_shape[j], face_shape[j - 1], node_shape[j]);
                for (w, field) in out.iter_mut().enumerate() {
                    let phi = |s: f64| if w == 0 { 1.0 - s } else { s };
                    let kp = phi(s_k) * ring + phi(s_n) * north + phi(s_s) * south;
                    // f_couette = sc c_U (h̄_{j+½} − h̄_{j−½}): its derivative is
                    // −sc c_U (φ(z_{j+½}) − φ(z_{j−½})) cos θ / C.
                    let df = -scale(i) * couette * (phi(s_n) - phi(s_s)) * ct / c;
                    field[k] = df - kp;
                }
            }
        }
    }
}

/// The tables of `Stencil::position_sensitivities_into`, kept by a caller that repeats it:
/// the faces' `∂a/∂e` over the shape function and the shape functions at the nodes and
/// faces.
#[derive(Debug, Clone, Default)]
pub struct SensitivityTables {
    dae: Vec<f64>,
    dan: Vec<f64>,
    node_shape: Vec<f64>,
    face_shape: Vec<f64>,
}

/// `v` as `n` zeros (its capacity reused).
fn zeroed(v: &mut Vec<f64>, n: usize) {
    v.clear();
    v.resize(n, 0.0);
}

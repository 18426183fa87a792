//! The discretisation of the mass-conserving film: the unknowns `(P, r)`, the conservative
//! cell balance, its columns, loads and face flows.

use super::content::node_film;
use super::transport::Transport;
use crate::assemble::Stencil;
use crate::film::FilmInput;
use crate::grid::Grid;
use crate::loads::{arc, LoadWeights};
use crate::supply::EndSupply;

/// The unknowns of a mass-conserving solve at every half-ring node: the gauge pressure
/// `P = p − p_cav` (Pa) and the void `r = h^{n+1} − m^{n+1}` (m), the gap the oil does not
/// fill after the step. Complementarity: `P >= 0`, `r >= 0`, `P r = 0`. Boundary rows hold
/// their known values.
#[derive(Debug, Clone, PartialEq)]
pub struct Pair {
    pub p: Vec<f64>,
    pub r: Vec<f64>,
}

/// One mass-conserving film problem at held positions: the stencil, the content it starts
/// from, the boundary data and the time step (`None`: steady).
pub struct Problem<'a> {
    pub st: &'a Stencil,
    pub input: &'a FilmInput,
    pub p_cav: f64,
    /// The oil fed at the ends (the boundary rows' content).
    pub supply: EndSupply,
    /// Gap at the nodes at the held positions (m).
    pub h: Vec<f64>,
    /// Gap over `C` at the axial faces, `i·(n_z−1) + j` for face `j + ½`.
    pub(super) hf: Vec<f64>,
    /// Couette factor `c_U` per column (row-scaled).
    pub(super) cu: Vec<f64>,
    /// Storage factor `c_t` per column (row-scaled; 0 when steady).
    pub(super) ct: Vec<f64>,
    pub dt: Option<f64>,
    /// Content at the start of the step, on this band.
    pub m_old: &'a [f64],
    /// Scales of the complementarity variables: `P̂ = P/p_ref`, `r̂ = r/r_ref`.
    pub(super) p_ref: f64,
    pub(super) r_ref: f64,
    /// The face oil fraction of the Couette transport (`with_transport`; upwind by default).
    pub transport: Transport,
    /// `Limited`: the face derivatives at the last residual's point (`linearize`).
    pub(super) lin: std::cell::RefCell<Vec<[f64; 3]>>,
    /// `shear(i, face)` per axial face (`i·(n_z−1) + face`), made once: the loads are
    /// evaluated at every Newton iteration.
    shear_faces: Vec<(f64, f64)>,
    /// The most the gap may take in across the crown's and the lower end's face per column
    /// (`EndFill::available` over the step, in the flux units of the cell balances; infinite
    /// but for an end fed from the bore).
    cap: [Vec<f64>; 2],
    /// Whether either end is capped at all (else the caps are skipped).
    any_cap: bool,
    /// Per column, whether the last residual's inflow met the cap at each end (then the
    /// end face carries the cap, a constant, and its derivatives leave the Jacobian).
    capped: std::cell::RefCell<Vec<[bool; 2]>>,
}

impl<'a> Problem<'a> {
    pub fn new(
        st: &'a Stencil,
        input: &'a FilmInput,
        p_cav: f64,
        supply: EndSupply,
        dt: Option<f64>,
        m_old: &'a [f64],
    ) -> Self {
        let g = st.grid;
        let (m, nz) = (g.n_half(), g.n_z);
        let (c, mu) = (input.clearance, input.viscosity);
        let sc = |i: usize| st.row_scale(i);
        let mut hf = vec![0.0; m * (nz - 1)];
        for i in 0..m {
            for j in 0..nz - 1 {
                hf[i * (nz - 1) + j] = st.face_film(input, i, j) / c;
            }
        }
        // The stencil's Couette and squeeze coefficients: storage is the squeeze over Δt.
        let couette = st.couette;
        let storage = dt.map_or(0.0, |dt| st.squeeze / dt);
        // Pressure scale: the end pressures over the cavity, the wedge's own pressure, at
        // least a hundredth of the absolute pressures (both ends may sit at the cavity).
        let wedge = 6.0 * mu * input.sliding_speed.abs() * input.band_end / (c * c);
        let p_ref = (input.p_top - p_cav)
            .abs()
            .max((input.p_bottom - p_cav).abs())
            .max(wedge)
            .max(1e-2 * input.p_top.max(input.p_bottom))
            .max(1.0);
        // Flux units of the balances: `flows` is `C³/(6μ)` times them, per column (m³/s).
        let kappa = c.powi(3) / (6.0 * mu);
        let cap_of = |end: &crate::supply::EndFill| -> Vec<f64> {
            (0..m)
                .map(|i| match dt {
                    Some(dt) if end.is_capped() => end.available(i) / (dt * kappa),
                    _ => f64::INFINITY,
                })
                .collect()
        };
        let cap = [cap_of(&supply.crown), cap_of(&supply.skirt)];
        let any_cap = cap.iter().flatten().any(|c| c.is_finite());
        Self {
            st,
            input,
            p_cav,
            supply,
            h: node_film(st, input),
            hf,
            cu: (0..m).map(|i| sc(i) * couette).collect(),
            ct: (0..m).map(|i| sc(i) * storage).collect(),
            dt,
            m_old,
            p_ref,
            r_ref: c,
            transport: Transport::Upwind,
            lin: Default::default(),
            shear_faces: Vec::new(),
            cap,
            any_cap,
            capped: Default::default(),
        }
        .with_shear_faces()
    }

    fn with_shear_faces(mut self) -> Self {
        let g = self.grid();
        let faces = (0..g.n_half())
            .flat_map(|i| (0..g.n_z - 1).map(move |face| (i, face)))
            .map(|(i, face)| self.shear_of(i, face))
            .collect();
        self.shear_faces = faces;
        self
    }

    /// The problem with the Couette transport `transport`.
    pub fn with_transport(mut self, transport: Transport) -> Self {
        self.transport = transport;
        self
    }

    pub(super) fn grid(&self) -> Grid {
        self.st.grid
    }

    /// The upwind node of axial face `j + ½`.
    #[inline]
    pub(super) fn upwind(&self, j: usize) -> usize {
        // Couette flux −(U/2) h θ: toward −z for U > 0, so the upwind node is the upper one.
        if self.input.sliding_speed > 0.0 {
            j + 1
        } else {
            j
        }
    }

    #[inline]
    pub(super) fn is_interior(&self, j: usize) -> bool {
        j > 0 && j + 1 < self.grid().n_z
    }

    /// Oil fraction carried across a face from node `(i, q)`: `1 − r/h^n` inside (1 in the
    /// full film, exactly), the boundary's own content at the ends.
    #[inline]
    pub(super) fn fill(&self, pair: &Pair, i: usize, q: usize) -> f64 {
        let g = self.grid();
        if q == 0 {
            self.supply.crown.fraction(i)
        } else if q + 1 == g.n_z {
            self.supply.skirt.fraction(i)
        } else {
            let k = g.node(i, q);
            1.0 - pair.r[k] / self.h[k]
        }
    }

    /// The gap after the step at velocities `v` (m); the held gap when steady.
    pub fn gap_after(&self, v: [f64; 2]) -> Vec<f64> {
        let Some(dt) = self.dt else {
            return self.h.clone();
        };
        let g = self.grid();
        let l = self.input.piston_length;
        let mut h = self.h.clone();
        for i in 0..g.n_half() {
            for j in 0..g.n_z {
                let s = j as f64 * self.st.dz / l;
                let rate = -(v[0] * (1.0 - s) + v[1] * s) * self.st.cos[i];
                h[g.node(i, j)] += dt * rate;
            }
        }
        h
    }

    /// The pressure scale raised to the largest pressure of `pair` (a warm start), so that
    /// the scaled unknowns stay O(1) when the ends sit at the cavity pressure.
    pub fn scaled_to(mut self, pair: &Pair) -> Self {
        let top = pair.p.iter().fold(0.0_f64, |a, &x| a.max(x.abs()));
        if top.is_finite() {
            self.p_ref = self.p_ref.max(top);
        }
        self
    }

    /// A starting point: the last step's state extrapolated linearly from the one before
    /// (a cavity edge moving steadily is then met where it will be), else the last step's
    /// state, else the split of the content (full where the cell is full: `P = p_ref`,
    /// `r = 0`; cavitated: `P = 0`).
    pub fn start(&self, last: Option<&Pair>, before: Option<&Pair>) -> Pair {
        let g = self.grid();
        let n = g.half_nodes();
        if let Some(p) = last.filter(|p| p.p.len() == n) {
            let mut out = p.clone();
            if let Some(q) = before.filter(|q| q.p.len() == n) {
                for k in 0..n {
                    out.p[k] = 2.0 * p.p[k] - q.p[k];
                    out.r[k] = 2.0 * p.r[k] - q.r[k];
                }
            }
            return out;
        }
        let mut pair = Pair {
            p: vec![0.0; n],
            r: vec![0.0; n],
        };
        for k in 0..n {
            // Clearly part-filled cells start cavitated, the rest full.
            let void = self.h[k] - self.m_old[k];
            if void > 1e-4 * self.h[k] {
                pair.r[k] = void;
            } else {
                pair.p[k] = self.p_ref;
            }
        }
        pair
    }

    /// Absolute pressure node field (Pa) of `pair`.
    pub fn pressure(&self, pair: &Pair) -> Vec<f64> {
        let g = self.grid();
        let nz = g.n_z;
        let mut p: Vec<f64> = pair.p.iter().map(|x| self.p_cav + x).collect();
        for i in 0..g.n_half() {
            p[g.node(i, 0)] = self.input.p_top;
            p[g.node(i, nz - 1)] = self.input.p_bottom;
        }
        p
    }

    /// Interior nodes where the void dominates (`r̂ > P̂`): the cavitated ones.
    pub fn cavitated(&self, pair: &Pair) -> Vec<bool> {
        let g = self.grid();
        (0..g.half_nodes())
            .map(|k| self.is_interior(k % g.n_z) && pair.r[k] / self.r_ref > pair.p[k] / self.p_ref)
            .collect()
    }

    /// Residual of the cell balances (unknown numbering, the stencil's scaling):
    /// `Σ a (p_k − p_nb) − c_U (h̄_{j+½} θ_{j+½} − h̄_{j−½} θ_{j−½}) + c_t (m_k − m_k^n)`.
    pub fn residual(&self, pair: &Pair, v: [f64; 2]) -> Vec<f64> {
        let g = self.grid();
        let (m, nz) = (g.n_half(), g.n_z);
        let st = self.st;
        let p = self.pressure(pair);
        let h_new = self.gap_after(v);
        self.linearize(pair);
        let mut out = vec![0.0; g.n_unknowns()];
        let mut capped = self.capped.borrow_mut();
        capped.resize(m, [false; 2]);
        for i in 0..m {
            for j in 1..nz - 1 {
                let k = g.node(i, j);
                let mut x = st.apply(&p, i, j);
                let above = self.hf[i * (nz - 1) + j] * self.face_fill(pair, i, j);
                let below = self.hf[i * (nz - 1) + j - 1] * self.face_fill(pair, i, j - 1);
                x -= self.cu[i] * (above - below);
                x += self.ct[i] * (h_new[k] - pair.r[k] - self.m_old[k]);
                out[g.unknown(i, j)] = x;
            }
            if !self.any_cap {
                continue;
            }
            // A capped end carries at most its cap inward: row 1 holds `−F_0`, row n_z − 2
            // holds `+F_b`; the excess over the cap is taken back.
            let (f0, fb) = (
                self.face_flux(&p, pair, i, 0),
                self.face_flux(&p, pair, i, nz - 2),
            );
            let (c0, cb) = (self.cap[0][i], self.cap[1][i]);
            capped[i] = [f0 > c0, -fb > cb];
            if capped[i][0] {
                out[g.unknown(i, 1)] += f0 - c0;
            }
            if capped[i][1] {
                out[g.unknown(i, nz - 2)] += -cb - fb;
            }
        }
        out
    }

    /// The flux of axial face `face + ½` of column `i` (`+z`, the balances' units) at the
    /// node pressures `p`, uncapped.
    #[inline]
    fn face_flux(&self, p: &[f64], pair: &Pair, i: usize, face: usize) -> f64 {
        let g = self.grid();
        let (lo, hi) = (g.node(i, face), g.node(i, face + 1));
        self.st.a_north(i, face) * (p[lo] - p[hi])
            - self.cu[i] * self.hf[i * (g.n_z - 1) + face] * self.face_fill(pair, i, face)
    }

    /// The end faces' fluxes of column `i` (`+z`, the balances' units), each inflow capped
    /// by its end's available oil.
    fn end_fluxes(&self, p: &[f64], pair: &Pair, i: usize) -> (f64, f64) {
        let nz = self.grid().n_z;
        let f0 = self.face_flux(p, pair, i, 0).min(self.cap[0][i]);
        let fb = self.face_flux(p, pair, i, nz - 2).max(-self.cap[1][i]);
        (f0, fb)
    }

    /// Whether face `face`'s entries in balance row `row` of column `i` are cut: a capped
    /// end face carries a constant inflow.
    #[inline]
    fn cut(&self, i: usize, face: usize, row: usize) -> bool {
        if !self.any_cap {
            return false;
        }
        let nz = self.grid().n_z;
        let capped = self.capped.borrow();
        let Some(c) = capped.get(i) else {
            return false;
        };
        (c[0] && face == 0 && row == 1) || (c[1] && face == nz - 2 && row == nz - 2)
    }

    /// Row scale of the balance for the convergence test.
    pub(super) fn row_scale(&self, i: usize, j: usize) -> f64 {
        self.st.diagonal(i, j) * self.p_ref + self.ct[i] * self.r_ref + self.cu[i].abs() + 1e-300
    }

    /// Calls `add(row, value)` for the entries of `∂G/∂P̂` at node `(i, j)` (scaled).
    pub(super) fn col_p(&self, i: usize, j: usize, add: &mut impl FnMut(usize, f64)) {
        let g = self.grid();
        let (m, nz) = (g.n_half(), g.n_z);
        let st = self.st;
        let s = self.p_ref;
        add(g.unknown(i, j), st.diagonal(i, j) * s);
        // A capped end face's conductance leaves the diagonal.
        if self.cut(i, 0, j) {
            add(g.unknown(i, j), -st.a_north(i, 0) * s);
        }
        if nz > 2 && self.cut(i, nz - 2, j) {
            add(g.unknown(i, j), -st.a_north(i, nz - 2) * s);
        }
        if i + 1 < m {
            add(g.unknown(i + 1, j), -st.a_east(i, j) * s);
        }
        if i > 0 {
            add(g.unknown(i - 1, j), -st.a_east(i - 1, j) * s);
        }
        if j + 2 < nz {
            add(g.unknown(i, j + 1), -st.a_north(i, j) * s);
        }
        if j > 1 {
            add(g.unknown(i, j - 1), -st.a_north(i, j - 1) * s);
        }
    }

    /// Calls `add(row, value)` for the entries of `∂G/∂r̂` at node `(i, j)` (scaled): the
    /// storage `−c_t` and the Couette flux of the faces `(i, j)` is upwind of.
    pub(super) fn col_r(&self, i: usize, j: usize, add: &mut impl FnMut(usize, f64)) {
        let g = self.grid();
        let nz = g.n_z;
        let k = g.node(i, j);
        let s = self.r_ref;
        add(g.unknown(i, j), -self.ct[i] * s);
        if self.transport == Transport::Limited {
            self.col_r_limited(i, j, add);
            return;
        }
        // Face f between nodes f and f + 1: row f carries −c_U h̄ θ, row f + 1 carries +.
        for face in [j - 1, j] {
            if self.upwind(face) != j {
                continue;
            }
            let dfill = -1.0 / self.h[k];
            let c = self.cu[i] * self.hf[i * (nz - 1) + face] * dfill * s;
            if self.is_interior(face) && !self.cut(i, face, face) {
                add(g.unknown(i, face), -c);
            }
            if self.is_interior(face + 1) && !self.cut(i, face, face + 1) {
                add(g.unknown(i, face + 1), c);
            }
        }
    }

    /// `col_r`'s Couette part for `Transport::Limited`: the faces up to two nodes away
    /// depend on the node's content. Rows two nodes away are outside the band LU's band when
    /// it numbers the unknowns z-major (`n_z − 2 > n_theta/2 + 1`); they are left out there
    /// (the Newton step is then inexact there and converges linearly).
    fn col_r_limited(&self, i: usize, j: usize, add: &mut impl FnMut(usize, f64)) {
        let g = self.grid();
        let nz = g.n_z;
        let reach2 = crate::solve::BandLu::half_width(g) == nz - 2;
        for (face, dfill) in self.limited_faces(i, j) {
            let c = self.cu[i] * self.hf[i * (nz - 1) + face] * dfill;
            for (row, x) in [(face, -c), (face + 1, c)] {
                let near = reach2 || row.abs_diff(j) < 2;
                if self.is_interior(row) && near && !self.cut(i, face, row) {
                    add(g.unknown(i, row), x);
                }
            }
        }
    }

    /// The column of `P̂` (`which = 0`) or `r̂` (`which = 1`) at node `(i, j)` (generic in
    /// `add`, so that the assembly loops inline it).
    pub(super) fn col(&self, which: u8, i: usize, j: usize, add: &mut impl FnMut(usize, f64)) {
        if which == 0 {
            self.col_p(i, j, add);
        } else {
            self.col_r(i, j, add);
        }
    }

    /// `∂G/∂v` (unknown numbering): the squeeze through the gap after the step.
    pub(super) fn d_velocity(&self) -> [Vec<f64>; 2] {
        let g = self.grid();
        let n = g.n_unknowns();
        let (mut t, mut b) = (vec![0.0; n], vec![0.0; n]);
        if self.dt.is_some() {
            for i in 0..g.n_half() {
                for j in 1..g.n_z - 1 {
                    let (k, u) = (g.node(i, j), g.unknown(i, j));
                    t[u] = -self.st.src_top[k];
                    b[u] = -self.st.src_bottom[k];
                }
            }
        }
        [t, b]
    }

    /// Film loads `[F_h, M_h, F_f, M_f]`: the pressure integrals as the other models, the
    /// Couette shear `−θ μ U/h` carried by the upwind oil fraction of each face.
    pub fn loads(&self, w: &LoadWeights, pair: &Pair) -> [f64; 4] {
        let g = self.grid();
        let nz = g.n_z;
        let [f, m, ff, fm] = w.linear(&self.pressure(pair));
        let (mut sf, mut sm) = (0.0, 0.0);
        for i in 0..g.n_half() {
            for face in 0..nz - 1 {
                let th = self.face_fill(pair, i, face);
                let (a, b) = self.shear(i, face);
                sf += a * th;
                sm += b * th;
            }
        }
        [f, m, ff + sf, fm + sm]
    }

    /// Couette shear force and moment of face `j + ½` of column `i` per unit oil fraction.
    #[inline]
    pub(super) fn shear(&self, i: usize, face: usize) -> (f64, f64) {
        self.shear_faces[i * (self.grid().n_z - 1) + face]
    }

    fn shear_of(&self, i: usize, face: usize) -> (f64, f64) {
        let g = self.grid();
        let r = self.input.radius;
        let ring = arc(g, r, i);
        let mu_u = self.input.viscosity * self.input.sliding_speed;
        let tau = -mu_u / (self.input.clearance * self.hf[i * (g.n_z - 1) + face]);
        let a = ring * self.st.dz * tau;
        (a, -r * self.st.cos[i] * a)
    }

    /// `∂loads/∂P̂` and `∂loads/∂r̂` at node `(i, j)` (scaled).
    pub(super) fn d_loads(&self, w: &LoadWeights, i: usize, j: usize) -> ([f64; 4], [f64; 4]) {
        let g = self.grid();
        let k = g.node(i, j);
        let mut dp = w.at(k);
        for x in &mut dp {
            *x *= self.p_ref;
        }
        let mut dr = [0.0; 4];
        if self.transport == Transport::Limited {
            for (face, dfill) in self.limited_faces(i, j) {
                let (a, b) = self.shear(i, face);
                dr[2] += a * dfill;
                dr[3] += b * dfill;
            }
            return (dp, dr);
        }
        for face in [j - 1, j] {
            if self.upwind(face) == j {
                let (a, b) = self.shear(i, face);
                let dfill = -self.r_ref / self.h[k];
                dr[2] += a * dfill;
                dr[3] += b * dfill;
            }
        }
        (dp, dr)
    }

    /// Conservative flows through the first and last interior faces (m³/s, `+z`, relative
    /// to the piston): the very fluxes of the cell balances.
    pub fn flows(&self, pair: &Pair) -> (f64, f64) {
        let g = self.grid();
        let p = self.pressure(pair);
        let kappa = self.input.clearance.powi(3) / (6.0 * self.input.viscosity);
        let (mut top, mut bottom) = (0.0, 0.0);
        for i in 0..g.n_half() {
            let (a, b) = self.end_fluxes(&p, pair, i);
            top += a;
            bottom += b;
        }
        (kappa * top, kappa * bottom)
    }

    /// `flows` per half-ring column (m³/s, `+z`, relative to the piston): the first and last
    /// interior faces' fluxes of column `i` (the oil film on the bore needs them per column).
    pub fn column_flows(&self, pair: &Pair) -> Vec<(f64, f64)> {
        let g = self.grid();
        let p = self.pressure(pair);
        let kappa = self.input.clearance.powi(3) / (6.0 * self.input.viscosity);
        (0..g.n_half())
            .map(|i| {
                let (a, b) = self.end_fluxes(&p, pair, i);
                (kappa * a, kappa * b)
            })
            .collect()
    }

    /// The content after the step (m): the gap less the void inside, the boundary content
    /// at the ends.
    pub fn content_after(&self, pair: &Pair, v: [f64; 2]) -> Vec<f64> {
        let g = self.grid();
        let nz = g.n_z;
        let mut out = self.gap_after(v);
        for i in 0..g.n_half() {
            out[g.node(i, 0)] *= self.supply.crown.fraction(i);
            out[g.node(i, nz - 1)] *= self.supply.skirt.fraction(i);
            for j in 1..nz - 1 {
                let k = g.node(i, j);
                out[k] -= pair.r[k];
            }
        }
        out
    }
}

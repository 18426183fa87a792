//! The tangent of the steps: the position derivative of the step's loads and the
//! product of the steps' Jacobians (docs/theory.md, "Settling the orbit").

use super::*;
use crate::assemble::SensitivityTables;

/// The columns of the tangent a `jfo` step carries: the two position columns
/// `∂/∂(e_t, e_b)`, the cycle map's Jacobian with the rates held (all the settling reads).
pub(super) const JFO_COLUMNS: usize = 2;

/// What the tangent of a `jfo` step needs from the step.
pub(super) struct JfoStep<'a> {
    pub(super) prob: &'a Problem<'a>,
    pub(super) film: &'a FilmInput,
    pub(super) st: &'a Stencil,
    pub(super) w: &'a LoadWeights,
    pub(super) pair: &'a jfo::Pair,
    pub(super) coupling: &'a MotionCoupling<'a>,
    /// The split the band LU holds factorised (`Solved::split`).
    pub(super) split: Option<&'a [bool]>,
    /// Its solves of the velocity columns and its Schur complement
    /// (`Solved::velocity_columns`).
    pub(super) velocity: Option<&'a jfo::VelocityColumns>,
    /// The content before the step's remap, and its band (m).
    pub(super) m0: &'a [f64],
    pub(super) band0: f64,
    pub(super) dt: f64,
}

/// The buffers of `film_position_derivative`, sized once for the grid (in the step's
/// workspace): a tracked superposed step allocates nothing after the first.
#[derive(Debug)]
pub(super) struct TangentBuffers {
    /// The two sensitivity sources (half-ring node fields) and their tables.
    sources: [Vec<f64>; 2],
    tables: SensitivityTables,
    /// Their right-hand sides, solved in place (unknown numbering).
    cols: [Vec<f64>; 2],
    /// The held nodes' values in the sensitivity's right-hand side: zeros.
    zeros: Vec<f64>,
    /// The load field of the step's pressure, its flags, and one scattered sensitivity.
    p_load: Vec<f64>,
    flags: Vec<bool>,
    dp: Vec<f64>,
}

impl TangentBuffers {
    pub(super) fn new(grid: Grid) -> Self {
        let (n, u) = (grid.half_nodes(), grid.n_unknowns());
        Self {
            sources: [vec![0.0; n], vec![0.0; n]],
            tables: SensitivityTables::default(),
            cols: [vec![0.0; u], vec![0.0; u]],
            zeros: vec![0.0; n],
            p_load: vec![0.0; n],
            flags: vec![false; n],
            dp: vec![0.0; n],
        }
    }
}

impl Stepper {
    /// `∂[F_h, M_h, F_f, M_f]/∂(e_t, e_b)` of the step's film (and contact) at fixed
    /// velocities: two more solves with the step's factorisation (docs/theory.md,
    /// "Settling the orbit"), in the buffers of `buf`. `p` is the linear (or held-set)
    /// field of the step's final set of held nodes.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn film_position_derivative(
        &mut self,
        model: Superposed,
        st: &Stencil,
        film: &FilmInput,
        w: &LoadWeights,
        p: &[f64],
        gas: &[f64],
        buf: &mut TangentBuffers,
    ) -> Result<[[f64; 4]; 2]> {
        let TangentBuffers {
            sources,
            tables,
            cols,
            zeros,
            p_load,
            flags,
            dp,
        } = buf;
        let held = self.held.iter().any(|&h| h).then_some(self.held.as_slice());
        st.position_sensitivities_into(film, p, tables, sources);
        for (col, r) in cols.iter_mut().zip(sources.iter()) {
            col.resize(self.grid.n_unknowns(), 0.0);
            solve::rhs_into(st, r, 0.0, 0.0, held.map(|h| (h, zeros.as_slice())), col);
        }
        self.factor
            .as_mut()
            .ok_or_else(|| Error::Internal("a superposed step without a factorisation".into()))?
            .solve_many(&mut cols[..])?;
        model.load_field(p, gas, &self.held, p_load, flags);
        let mut out = [[0.0; 4]; 2];
        for (wi, col) in cols.iter().enumerate() {
            solve::scatter_into(self.grid, col, 0.0, 0.0, dp);
            model.mask_sensitivity(p, gas, dp);
            let a = w.linear(dp);
            let b = LoadWeights::position_derivative(st, film, p_load, wi);
            let c = self
                .asperity
                .map(|asp| asp.loads_derivative(film, st, wi))
                .unwrap_or_default();
            for q in 0..4 {
                out[wi][q] = a[q] + b[q] + c[q];
            }
        }
        Ok(out)
    }

    /// Multiplies the tracked tangent by the step's: with `R_v` the Newton Jacobian and
    /// `D_F` the equations' dependence on the loads, `dv' = R_v⁻¹ ((M/Δt) dv − D_F F_e de)`
    /// and `de' = de + Δt dv'`.
    pub(super) fn advance_tangent(
        &mut self,
        motion: &Motion,
        jac: &Matrix2<f64>,
        fe: [[f64; 4]; 2],
        dt: f64,
    ) {
        let Some(t) = self.tangent.as_mut() else {
            return;
        };
        let Some(inv) = jac.try_inverse() else {
            self.tangent = None;
            return;
        };
        let tb = motion.rod_friction * motion.tan_beta;
        let df = |ld: [f64; 4]| [-ld[0] + tb * ld[2], -ld[1] - ld[3]];
        let (re0, re1) = (df(fe[0]), df(fe[1]));
        let re = Matrix2::new(re0[0], re1[0], re0[1], re1[1]);
        let mdt = Matrix2::new(
            motion.m1[0] / dt,
            motion.m1[1] / dt,
            motion.m2[0] / dt,
            motion.m2[1] / dt,
        );
        let a_e = -(inv * re);
        let a_v = inv * mdt;
        // Step matrix on (e_t, e_b, v_t, v_b).
        let mut step = [[0.0; 4]; 4];
        for r in 0..2 {
            for c in 0..2 {
                step[r][c] = f64::from(u8::from(r == c)) + dt * a_e[(r, c)];
                step[r][c + 2] = dt * a_v[(r, c)];
                step[r + 2][c] = a_e[(r, c)];
                step[r + 2][c + 2] = a_v[(r, c)];
            }
        }
        let old = *t;
        for r in 0..4 {
            for c in 0..4 {
                t[r][c] = (0..4).map(|q| step[r][q] * old[q][c]).sum();
            }
        }
    }

    /// The tangent of a `jfo` step (docs/theory.md, "Settling the orbit"): the implicit
    /// function theorem at the converged semismooth Newton point, `J (dy, dv) =
    /// −∂F/∂(e, v⁰, m) d(e, v⁰, m)` with `J` the active-set Jacobian of the converged split
    /// (its factorisation, velocity columns and Schur complement reused when the Newton left
    /// them), the content perturbation carried through the remap of the band and the content
    /// after the step. The content's tangent starts from the start content's fractions held
    /// (`m = θ h`: what `set_state` and `set_content` hold fixed). Only the position columns
    /// `∂/∂(e_t, e_b)` are carried (`JFO_COLUMNS`): the settling reads no other, and each
    /// column costs a band substitution and a content field per step.
    pub(super) fn advance_tangent_jfo(&mut self, lu: &mut BandLu, s: &JfoStep<'_>) -> Result<()> {
        let Some(t) = self.tangent else {
            return Ok(());
        };
        let g = self.grid;
        let n = g.half_nodes();
        let (nz, l) = (g.n_z, self.params.length);
        let film = s.film;
        let shape = |w: usize, z: f64| if w == 0 { 1.0 - z / l } else { z / l };
        let dm0 = match self.content_tangent.take() {
            Some(d) if d.len() == n => d,
            _ => {
                // Fractions held: dm = θ ∂h/∂e on the content's own band.
                let dz = s.band0 / (nz - 1) as f64;
                let mut d = vec![[0.0; 4]; n];
                for i in 0..g.n_half() {
                    let (cos, cos2) = (s.st.cos[i], s.st.cos2[i]);
                    for j in 0..nz {
                        let (k, z) = (g.node(i, j), j as f64 * dz);
                        let fill = s.m0[k] / film.film_cos(cos, cos2, z);
                        for (w, x) in d[k].iter_mut().take(2).enumerate() {
                            *x = -fill * shape(w, z) * cos;
                        }
                    }
                }
                d
            }
        };
        let pd = s.prob.d_positions(s.pair);
        let contact: [[f64; 4]; 2] = self.asperity.map_or([[0.0; 4]; 2], |a| {
            [
                a.loads_derivative(film, s.st, 0),
                a.loads_derivative(film, s.st, 1),
            ]
        });
        let dl = s.coupling.d_loads();
        let mdt = s.coupling.d_velocity();
        // The untracked columns enter the remap as zeros (it maps four at once).
        let des: [[f64; 2]; 4] = std::array::from_fn(|c| {
            if c < JFO_COLUMNS {
                [t[0][c], t[1][c]]
            } else {
                [0.0, 0.0]
            }
        });
        let dmr = jfo::remap_tangent(s.st, film, s.m0, s.band0, &dm0, &des, &self.model.jfo);
        let mut rhs = Vec::with_capacity(JFO_COLUMNS);
        for (c, &de) in des.iter().enumerate().take(JFO_COLUMNS) {
            let dv0 = [t[2][c], t[3][c]];
            let dm: Vec<f64> = dmr.iter().map(|x| x[c]).collect();
            let bg = s.prob.perturbation(&pd, de, &dm);
            let mut be = [0.0; 2];
            for (q, b) in be.iter_mut().enumerate() {
                let mut x = 0.0;
                for tt in 0..4 {
                    let dload = (pd[0].loads[tt] + contact[0][tt]) * de[0]
                        + (pd[1].loads[tt] + contact[1][tt]) * de[1];
                    x -= dl[q][tt] * dload;
                }
                // ∂E/∂v⁰ = −M/Δt.
                *b = x + mdt[q][0] * dv0[0] + mdt[q][1] * dv0[1];
            }
            rhs.push((bg, be));
        }
        let lin = s
            .prob
            .linearise(lu, s.w, s.pair, s.coupling, s.split, s.velocity, rhs)?;
        // The velocity columns are not tracked: NaN, never a stale number.
        let mut new = [[f64::NAN; 4]; 4];
        let mut dm_new = vec![[0.0; 4]; n];
        for (c, x) in lin.iter().enumerate() {
            let de = [t[0][c] + s.dt * x.dv[0], t[1][c] + s.dt * x.dv[1]];
            new[0][c] = de[0];
            new[1][c] = de[1];
            new[2][c] = x.dv[0];
            new[3][c] = x.dv[1];
            // The content after the step, `h^{n+1} − r` (the supply's fraction of the gap
            // on the boundary rows), at the new positions.
            let dh = s.prob.gap_derivative(de);
            for i in 0..g.n_half() {
                let (crown, skirt) = (
                    s.prob.supply.crown.fraction(i),
                    s.prob.supply.skirt.fraction(i),
                );
                for j in 0..nz {
                    let k = g.node(i, j);
                    dm_new[k][c] = if j == 0 {
                        crown * dh[k]
                    } else if j + 1 == nz {
                        skirt * dh[k]
                    } else {
                        dh[k] - x.dr[k]
                    };
                }
            }
        }
        self.tangent = Some(new);
        self.content_tangent = Some(dm_new);
        Ok(())
    }

    /// Tracks the tangent of the steps from the current state on (`∂state/∂state_0`, a 4×4
    /// matrix over `(e_t, e_b, v_t, v_b)`), reset to the identity by `set_state`. For `jfo`
    /// the start content's oil fractions are held (the content's own perturbation is
    /// carried from step to step), and only the position columns `∂/∂(e_t, e_b)` are
    /// tracked: after a `jfo` step the velocity columns are NaN.
    pub fn track_tangent(&mut self, on: bool) {
        self.tracking = on;
        self.tangent = on.then_some(IDENTITY4);
        self.content_tangent = None;
    }

    /// The tracked tangent since the last `set_state`, if tracking and available (for
    /// `jfo` its velocity columns are NaN once a step was taken: not tracked).
    pub fn tangent(&self) -> Option<[[f64; 4]; 4]> {
        self.tangent
    }
}

//! The tangent of the steps: the position derivative of the step's loads and the
//! product of the steps' Jacobians (docs/theory.md, "Settling the orbit").

use super::*;

impl Stepper {
    /// `∂[F_h, M_h, F_f, M_f]/∂(e_t, e_b)` of the step's film (and contact) at fixed
    /// velocities: two more solves with the step's factorisation (docs/theory.md,
    /// "Settling the orbit"). `p` is the linear (or held-set) field of the step's final
    /// set of held nodes.
    pub(super) fn film_position_derivative(
        &mut self,
        model: Superposed,
        st: &Stencil,
        film: &FilmInput,
        w: &LoadWeights,
        p: &[f64],
        gas: &[f64],
    ) -> Result<[[f64; 4]; 2]> {
        let n = self.grid.half_nodes();
        let zeros = vec![0.0; n];
        let held = self.held.iter().any(|&h| h).then_some(self.held.as_slice());
        let sources = st.position_sensitivities(film, p);
        let mut cols: Vec<Vec<f64>> = sources
            .iter()
            .map(|r| solve::rhs(st, r, 0.0, 0.0, held.map(|h| (h, zeros.as_slice()))))
            .collect();
        self.factor
            .as_mut()
            .ok_or_else(|| Error::Internal("a superposed step without a factorisation".into()))?
            .solve_many(&mut cols)?;
        let (mut p_load, mut flags) = (vec![0.0; n], vec![false; n]);
        model.load_field(p, gas, &self.held, &mut p_load, &mut flags);
        let mut out = [[0.0; 4]; 2];
        for (wi, col) in cols.iter().enumerate() {
            let mut dp = solve::scatter(self.grid, col, 0.0, 0.0);
            model.mask_sensitivity(p, gas, &mut dp);
            let a = w.linear(&dp);
            let b = LoadWeights::position_derivative(st, film, &p_load, wi);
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

    /// Tracks the tangent of the steps from the current state on (`∂state/∂state_0`, a 4×4
    /// matrix over `(e_t, e_b, v_t, v_b)`), reset to the identity by `set_state`. Not
    /// available for `jfo` (its tangent is dropped to `None`).
    pub fn track_tangent(&mut self, on: bool) {
        self.tracking = on;
        self.tangent = on.then_some(IDENTITY4);
    }

    /// The tracked tangent since the last `set_state`, if tracking and available.
    pub fn tangent(&self) -> Option<[[f64; 4]; 4]> {
        self.tangent
    }
}

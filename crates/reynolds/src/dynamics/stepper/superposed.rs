//! The superposed models' step (`none`, `gumbel`, `reynolds`): the held-set iteration
//! around the superposition of linear parts, and Newton on the velocities.

use super::*;

impl Stepper {
    /// Newton on the velocities for one set of linear parts, with a backtracking line
    /// search (for `gumbel` the residual is piecewise linear in `v`, and a plain
    /// semi-smooth Newton can cycle between masks). Returns `v` and the iterations used.
    pub(super) fn newton(
        &self,
        motion: &Motion,
        resp: &Response,
        v0: [f64; 2],
        p: &mut [f64],
        pe: &mut [f64],
    ) -> std::result::Result<([f64; 2], usize), (usize, f64)> {
        let l = self.params.length;
        let eval = |v: [f64; 2], p: &mut [f64], pe: &mut [f64]| {
            let (ld, d) = resp.eval(v, p, pe);
            (motion.residual(v, ld), motion.jacobian(d))
        };
        // Residual norm: the moment equation is scaled by the piston length.
        let norm = |r: &Vector2<f64>| r[0].abs().max(r[1].abs() / l);
        // Velocity scale for the update test; residual scale for a direct hit.
        let vs_floor = self.params.clearance / motion.dt * 1e-6;
        let ld_base = resp.base();
        let rscale = (motion.axial_force * motion.tan_beta).abs()
            + ld_base[0].abs()
            + (ld_base[1].abs() + ld_base[3].abs()) / l
            + 1e-9;
        // The round-off of the residual itself: the loads are sums of terms `w_k p_k` of
        // absolute pressures much larger than their net (at a low speed the net is tiny
        // and `rscale` with it), so a residual below a few ulps of `Σ|w_k p_k|` that no
        // step can decrease is a solution.
        let mag = resp.magnitude();
        let round_off = 16.0
            * f64::EPSILON
            * (mag[0] + mag[2] * motion.tan_beta.abs() + (mag[1] + mag[3]) / l + rscale);
        let vscale = |v: [f64; 2]| v[0].abs().max(v[1].abs()).max(vs_floor);
        let mut v = v0;
        let (mut r, mut jac) = eval(v, p, pe);
        for it in 1..=self.max_newton {
            // A residual at round-off of the forces in play is a solution.
            let jmax = jac[(0, 0)]
                .abs()
                .max(jac[(1, 1)].abs())
                .max(jac[(0, 1)].abs());
            if norm(&r) <= 1e-13 * (rscale + jmax * vscale(v)) {
                return Ok((v, it));
            }
            let Some(dv) = jac
                .lu()
                .solve(&r)
                .filter(|d| d.iter().all(|x| x.is_finite()))
            else {
                return Err((it, norm(&r)));
            };
            // The full Newton correction is negligible: converged (this also ends the
            // iteration when the residual is at round-off and cannot decrease further).
            // The correction is taken all the same: with the squeeze film's damping
            // (~1e7 N s/m) a velocity 1e-10 off leaves a force residual of ~1e-8 N.
            let step = dv[0].abs().max(dv[1].abs());
            if step <= self.tol * vscale(v) {
                return Ok(([v[0] - dv[0], v[1] - dv[1]], it));
            }
            let r0 = norm(&r);
            let mut lambda = 1.0;
            loop {
                let vt = [v[0] - lambda * dv[0], v[1] - lambda * dv[1]];
                let (rt, jt) = eval(vt, p, pe);
                if lambda < 1e-6 && r0 <= round_off {
                    // No step decreases a residual already at its round-off: converged.
                    return Ok((v, it));
                }
                if norm(&rt) <= (1.0 - 1e-4 * lambda) * r0 || lambda < 1e-6 {
                    (v, r, jac) = (vt, rt, jt);
                    break;
                }
                lambda *= 0.5;
            }
            // A small full step that also took the residual down by orders (not across a
            // kink of the Gümbel clamp, where it need not have): converged.
            if lambda == 1.0 && step <= self.tol * vscale(v) && norm(&r) <= 1e-3 * r0 {
                return Ok((v, it));
            }
        }
        Err((self.max_newton, norm(&r)))
    }

    /// Newton on `v` for the film of one cavitation set, located errors.
    pub(super) fn solve_velocities(
        &self,
        s: &StepInput,
        motion: &Motion,
        resp: &Response,
        v: [f64; 2],
        newton: usize,
        scratch: &mut (Vec<f64>, Vec<f64>),
    ) -> Result<([f64; 2], usize)> {
        self.newton(motion, resp, v, &mut scratch.0, &mut scratch.1)
            .map_err(|(its, residual)| Error::Convergence {
                method: "Newton on the piston velocities",
                iterations: newton + its,
                residual,
                crank_angle: Some(s.crank_angle),
            })
    }

    /// The superposed models (`none`, `gumbel`, `reynolds`): the held-set iteration around
    /// the superposition (one pass for a model without a held set), in the buffers of `ws`
    /// (its stencil and load weights already the held film's).
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    pub(super) fn film_superposed(
        &mut self,
        model: Superposed,
        s: &StepInput,
        film: &FilmInput,
        ws: &mut Workspace,
        motion: &Motion,
        mut v: [f64; 2],
    ) -> Result<([f64; 2], Outcome, usize, usize)> {
        let constant = match self.model.threshold {
            cavitation::Threshold::GasLine => None,
            cavitation::Threshold::CavityPressure => Some(
                self.model
                    .jfo
                    .cavity_pressure_for(film.p_top, film.p_bottom)
                    .map_err(|e| e.at(s.crank_angle))?,
            ),
        };
        let mut p_load = ws.take_load(self.grid.half_nodes());
        let Workspace {
            st,
            w,
            gas,
            parts,
            buffers,
            p,
            scratch,
            f,
            flags,
            tangent,
            ..
        } = ws;
        let (st, w) = (&*st, &*w);
        cavitation::threshold_into(st, film, constant, gas);
        let gas = &*gas;
        if !model.holds_set() {
            self.held.iter_mut().for_each(|h| *h = false);
        }
        let n = self.grid.half_nodes();
        let (mut newton, mut factorizations) = (0, 0);
        loop {
            let held = self.held.iter().any(|&h| h).then_some(self.held.as_slice());
            linear_parts_into(
                self.factor.as_mut().ok_or_else(|| {
                    Error::Internal("a superposed step without a factorisation".into())
                })?,
                st,
                film.p_top,
                film.p_bottom,
                held.map(|h| (h, gas.as_slice())),
                buffers,
                parts,
            )?;
            factorizations += 1;
            all_finite("the film pressure", &parts.base).map_err(|e| e.at(s.crank_angle))?;
            let resp = model.response(&*parts, w, gas);
            let (v_new, its) = self.solve_velocities(s, motion, &resp, v, newton, scratch)?;
            v = v_new;
            newton += its;
            parts.combine(v, p);
            let done = !model.holds_set() || {
                st.source_into(v[0], v[1], f);
                let ends = (film.p_top, film.p_bottom);
                !model.update_set(st, p, f, gas, ends, &mut self.held)
            };
            if done {
                if self.tangent.is_some() {
                    let (_, d) = resp.eval(v, &mut scratch.0, &mut scratch.1);
                    let jac = motion.jacobian(d);
                    let fe = self.film_position_derivative(model, st, film, w, p, gas, tangent)?;
                    self.advance_tangent(motion, &jac, fe, s.dt);
                }
                break;
            }
            if factorizations >= self.max_newton {
                return Err(Error::Convergence {
                    method: "the Swift–Stieber cavitation set",
                    iterations: factorizations,
                    residual: f64::NAN,
                    crank_angle: Some(s.crank_angle),
                });
            }
        }
        // The load field and flags are lent to the record, which gives them back.
        let mut flags = std::mem::take(flags);
        flags.resize(n, false);
        model.load_field(p, gas, &self.held, &mut p_load, &mut flags);
        let p = &*p;
        let mut solved = film.clone();
        (solved.de_top, solved.de_bottom) = (v[0], v[1]);
        let p_flow = model.flow_field(p, &p_load, self.model.gumbel_flows);
        let bore = loads::end_flows(&solved, st, p_flow);
        let dz1 = self.band_end_before.map_or(0.0, |z0| film.band_end - z0);
        let flows = match (s.displacement, self.displacement_before) {
            // The ends' exact displacements relative to the bore over the step: the crown's
            // is the piston's, the lower end's the piston's plus the band end's on it (0 to
            // round-off while the skirt protrudes: that end is the bore's).
            (Some(x), Some(x0)) => {
                let ds = x - x0;
                let mut f = EndFlows::from_bore_displaced(film, st, bore, (ds, ds + dz1), s.dt);
                let b = &film.profile.bore;
                if !b.is_zero() {
                    // The cross-section over the bore's profile changes along the way: the
                    // oil swept is its exact integral, not the end value times the
                    // displacement (so the swept volumes still sum to zero over a cycle).
                    let ring = 2.0 * std::f64::consts::PI * film.radius;
                    let excess = |from: f64, to: f64| {
                        ring * (b.integral(from, to) - b.deviation(to) * (to - from))
                    };
                    let z0 = self.band_end_before.unwrap_or(film.band_end);
                    f.inflow -= excess(x0, x) / s.dt;
                    f.leakage -= excess(x0 + z0, x + film.band_end) / s.dt;
                }
                f
            }
            _ => {
                // The lower end's motion on the piston over the step took the gap's full
                // cross-section of oil into the band (out of it when the band shrinks).
                let moved = loads::cross_section(film, st, film.band_end) * dz1;
                EndFlows::from_bore(film, st, bore, (0.0, moved), Some(s.dt))
            }
        };
        let outcome = Outcome {
            loads: w.apply(&p_load),
            flows,
            pressure: p_load,
            flags,
            oil: None,
        };
        Ok((v, outcome, newton, factorizations))
    }
}

//! The `jfo` step: the mass-conserving film and the equations of motion in one
//! semismooth Newton, the content carried from the last step.

use super::bore::supply_record;
use super::tangent::JfoStep;
use super::*;

impl Stepper {
    /// `jfo`: the mass-conserving film and the equations of motion solved together (one
    /// semismooth Newton, `jfo::Problem::solve`), the content carried from the last step
    /// (remapped when the band changed).
    #[allow(clippy::type_complexity)]
    pub(super) fn film_jfo(
        &mut self,
        s: &StepInput,
        film: &FilmInput,
        st: &Stencil,
        w: &LoadWeights,
        motion: &Motion,
        mut v: [f64; 2],
    ) -> Result<([f64; 2], Outcome, usize, usize)> {
        let g = self.grid;
        let mut jfo = self.model.jfo.clone();
        let p_cav = jfo
            .cavity_pressure_for(film.p_top, film.p_bottom)
            .map_err(|e| e.at(s.crank_angle))?;
        let mut content = match self.content.take() {
            Some(c) => c,
            // Flooded at the last crown position: the step then sees the bore's sliding
            // squeeze from its first step on (the same film without a bore profile).
            None => {
                let mut before = film.clone();
                before.profile.crown = self.crown;
                Content::flooded(st, &before)
            }
        };
        // `bore_film`: the step's supply from the oil on the bore.
        let plan = self.bore_plan(s, film, st, content.band_end)?;
        if let Some(p) = &plan {
            jfo.supply = p.supply.clone();
            // The step's tangent is not derived through the bore film: probes take over.
            self.tangent = None;
        }
        // The oil before the step, on the band it lived on; the remap moves some across
        // the ends.
        let v_old = jfo::volume(g, film.radius, content.band_end, &content.m);
        // The content before the remap, for the tangent's remap.
        let before = self
            .tangent
            .is_some()
            .then(|| (content.m.clone(), content.band_end));
        let moved = jfo::remap(st, film, &mut content, &jfo);
        let mut lu = match self.lu.take() {
            Some(lu) => lu,
            None => BandLu::new(g)?,
        };
        let mut prob = Problem::new(st, film, p_cav, jfo.supply.clone(), Some(s.dt), &content.m);
        prob = prob.with_transport(jfo.transport);
        if let Some(last) = &content.pair {
            prob = prob.scaled_to(last);
        }
        let mut pair = prob.start(content.pair.as_ref(), content.previous.as_ref());
        let coupling = MotionCoupling {
            motion,
            scale: self.newton_scale(motion, w, film),
        };
        let solved = prob
            .solve(
                &mut lu,
                w,
                &mut pair,
                &mut v,
                Some(&coupling),
                self.max_newton,
                &solve::never,
            )
            .map_err(|e| e.at(s.crank_angle))?;
        if let Some((m0, band0)) = before {
            let step = JfoStep {
                prob: &prob,
                film,
                st,
                w,
                pair: &pair,
                coupling: &coupling,
                split: solved.split.as_deref(),
                velocity: solved.velocity_columns.as_ref(),
                m0: &m0,
                band0,
                dt: s.dt,
            };
            if self.advance_tangent_jfo(&mut lu, &step).is_err() {
                // A singular linearisation (never seen): the tangent is unavailable.
                self.tangent = None;
            }
        }
        self.lu = Some(lu);
        all_finite("the film pressure", &pair.p).map_err(|e| e.at(s.crank_angle))?;
        let loads = prob.loads(w, &pair);
        let (q_top, q_bottom) = prob.flows(&pair);
        let m_new = prob.content_after(&pair, v);
        let v_new = jfo::volume(g, film.radius, film.band_end, &m_new);
        let flows = EndFlows::from_piston(
            film,
            st,
            (q_top, q_bottom),
            (moved.top, moved.bottom),
            Some(s.dt),
        );
        let residual = (v_new - v_old) / s.dt - flows.inflow + flows.leakage;
        let bore = plan.map(|p| self.bore_update(&p, &prob, &pair, moved, s.dt));
        let flags = prob.cavitated(&pair);
        let pressure = prob.pressure(&pair);
        content.m = m_new;
        content.previous = content.pair.replace(pair);
        self.content = Some(content);
        // A tangent of the step is not derived for the limited transport (its balance is
        // nonlinear in the content): finite-difference probes take over.
        if jfo.transport != jfo::Transport::Upwind {
            self.tangent = None;
        }
        let outcome = Outcome {
            loads,
            flows,
            pressure,
            flags,
            oil: Some(OilBalance {
                volume: v_new,
                residual,
                violation: solved.violation,
                supply: supply_record(g, film.radius, &jfo.supply, bore),
            }),
        };
        Ok((v, outcome, solved.iterations, solved.iterations))
    }

    /// Residual scales of the equations of motion (force, moment over the length).
    pub(super) fn newton_scale(
        &self,
        motion: &Motion,
        w: &LoadWeights,
        film: &FilmInput,
    ) -> [f64; 2] {
        let l = self.params.length;
        let ld = w.apply(&vec![film.p_top.max(film.p_bottom); w.force.len()]);
        let f = (motion.axial_force * motion.tan_beta).abs()
            + ld[2].abs() * motion.tan_beta.abs()
            + (film.p_top - film.p_bottom).abs() * film.radius * film.band_end
            + 1e-9;
        [f, f * l]
    }
}

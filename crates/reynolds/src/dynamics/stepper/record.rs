//! What a step gives the record: its film's outcome, the residual at the converged
//! velocities, the new state and the `StepOutput`.

use super::*;

/// What a step's film gives the record: loads, flows and fields at the converged `v`.
pub(super) struct Outcome {
    /// `[F_h, M_h, F_f, M_f]` (N, N·m).
    pub(super) loads: [f64; 4],
    /// The flows through the band's ends, in every frame.
    pub(super) flows: EndFlows,
    /// The pressure the loads were integrated from (half ring, Pa).
    pub(super) pressure: Vec<f64>,
    /// Cavitated (or clamped, or held) nodes.
    pub(super) flags: Vec<bool>,
    /// Mass-conserving bookkeeping (`jfo` only).
    pub(super) oil: Option<OilBalance>,
}

/// The oil balance of a mass-conserving step. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct OilBalance {
    /// Oil in the band's interior cells after the step (m³).
    pub(super) volume: f64,
    /// `ΔV/Δt − inflow + leakage` (m³/s): zero to round-off.
    pub(super) residual: f64,
    /// Largest complementarity violation of the accepted split (0 when exact).
    pub(super) violation: f64,
    /// The ends' supply and the bore film's bookkeeping.
    pub(super) supply: super::bore::SupplyRecord,
}

impl Stepper {
    /// The residual at the converged velocities, the new state and the record.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn record(
        &mut self,
        s: &StepInput,
        film: &FilmInput,
        ws: &mut Workspace,
        motion: &Motion,
        contact: &ContactLoads,
        outcome: Outcome,
        v: [f64; 2],
        newton_iterations: usize,
        factorizations: usize,
    ) -> Result<StepOutput> {
        let ld = outcome.loads;
        let (flow_top, flow_bottom) = outcome.flows.bore;
        let r = motion.residual(v, ld);
        let tx = motion.side_force(ld[2]);
        let c = contact.as_array();
        all_finite(
            "a film load",
            &[ld[0], ld[1], ld[2], ld[3], flow_top, flow_bottom, tx],
        )
        .map_err(|e| e.at(s.crank_angle))?;
        let peak = tx
            .abs()
            .max(ld[0].abs())
            .max(c[0].abs())
            .max(f64::MIN_POSITIVE);
        let peak_m = ld[1]
            .abs()
            .max(ld[3].abs())
            .max(c[1].abs())
            .max(c[3].abs())
            .max(f64::MIN_POSITIVE);

        let new = State {
            e_top: film.e_top + v[0] * s.dt,
            e_bottom: film.e_bottom + v[1] * s.dt,
            v_top: v[0],
            v_bottom: v[1],
        };
        let mut after = film.clone();
        after.e_top = new.e_top;
        after.e_bottom = new.e_bottom;
        let (min_film, min_film_z) = after.min_film();
        if min_film <= Self::WALL * film.clearance {
            // The step carried the piston to (or through) the wall: report it in this step.
            return Err(Error::Contact {
                crank_angle: Some(s.crank_angle),
                h_min: min_film,
                z: min_film_z,
                eccentricity: after.eccentricity(min_film_z),
                clearance: film.clearance,
            });
        }
        self.state = new;
        self.band_end_before = Some(film.band_end);
        self.displacement_before = s.displacement;
        if let Some(x) = s.displacement {
            self.crown = x;
        }
        let mut solved = film.clone();
        (solved.de_top, solved.de_bottom) = (v[0], v[1]);
        let cavitated_fraction = loads::flagged_fraction(&ws.st, &outcome.flags);
        // The replaced film's pressure and the flags go back to the workspace.
        ws.flags = outcome.flags;
        let replaced = self.last.replace(LastFilm {
            input: solved,
            pressure: outcome.pressure,
        });
        if let Some(old) = replaced {
            ws.give_back(old.pressure);
        }
        let nan = f64::NAN;
        let oil = outcome.oil;
        Ok(StepOutput {
            e_top: new.e_top,
            e_bottom: new.e_bottom,
            v_top: v[0],
            v_bottom: v[1],
            force: ld[0],
            moment: ld[1],
            friction_force: ld[2],
            friction_moment: ld[3],
            side_force: tx,
            contact_force: c[0],
            contact_moment: c[1],
            contact_normal_load: contact.normal_load,
            boundary_friction: c[2],
            boundary_friction_moment: c[3],
            flow_top,
            flow_bottom,
            inflow: outcome.flows.inflow,
            leakage: outcome.flows.leakage,
            oil_volume: oil.map_or(nan, |o| o.volume),
            mass_residual: oil.map_or(nan, |o| o.residual),
            cavitation_violation: oil.map_or(0.0, |o| o.violation.max(0.0)),
            supply_crown: oil.map_or(nan, |o| o.supply.crown),
            supply_lower: oil.map_or(nan, |o| o.supply.lower),
            bore_oil: oil.map_or(nan, |o| o.supply.bore_oil),
            cylinder_oil_flow: oil.map_or(nan, |o| o.supply.to_cylinder),
            crankcase_oil_flow: oil.map_or(nan, |o| o.supply.from_crankcase),
            min_film,
            min_film_z,
            cavitated_fraction,
            newton_iterations,
            factorizations,
            residual: (r[0].abs() / peak).max(r[1].abs() / peak_m),
        })
    }
}

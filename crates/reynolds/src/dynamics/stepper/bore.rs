//! The stepper's side of the oil film on the bore (`dynamics::bore_film`): the step's
//! supply from it, and its update from the step's end flows once the step is solved.

use super::*;
use crate::cavitation::jfo::{Pair, Remap};
use crate::dynamics::bore_film::{Exchange, Plan};
use crate::supply::EndSupply;

/// What a `jfo` step records of its supply. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SupplyRecord {
    /// Arc-weighted mean fill fraction fed at the crown and at the band's lower end.
    pub(super) crown: f64,
    pub(super) lower: f64,
    /// The bore film's oil after the step (m³; NaN without one).
    pub(super) bore_oil: f64,
    /// Into the cylinder, from the crankcase, over the step per second (m³/s; NaN without).
    pub(super) to_cylinder: f64,
    pub(super) from_crankcase: f64,
}

/// The record of a step fed with `supply`, with the bore film's `(oil, to cylinder, from
/// crankcase)` when it has one.
pub(super) fn supply_record(
    g: Grid,
    radius: f64,
    supply: &EndSupply,
    bore: Option<(f64, f64, f64)>,
) -> SupplyRecord {
    let nan = f64::NAN;
    let (bore_oil, to_cylinder, from_crankcase) = bore.unwrap_or((nan, nan, nan));
    SupplyRecord {
        crown: BoreFilm::mean_fill(g, radius, &supply.crown),
        lower: BoreFilm::mean_fill(g, radius, &supply.skirt),
        bore_oil,
        to_cylinder,
        from_crankcase,
    }
}

impl Stepper {
    /// The supply of step `s` from the bore film (`None` without one), the content's band
    /// before the step `band_before`.
    pub(super) fn bore_plan(
        &self,
        s: &StepInput,
        film: &FilmInput,
        st: &Stencil,
        band_before: f64,
    ) -> Result<Option<Plan>> {
        let Some(bore) = &self.bore else {
            return Ok(None);
        };
        let Some(x) = s.displacement else {
            return Err(invalid(
                "displacement",
                Value::Shown("None".into()),
                "must be given with the bore film (the ends read the bore where they are)",
            )
            .at(s.crank_angle));
        };
        Ok(Some(bore.plan(
            st,
            film,
            (self.crown, x),
            (band_before, film.band_end),
        )))
    }

    /// Updates the bore film after the step of `plan` (solved `pair`, the remap's `moved`
    /// volumes) and returns `(oil on the bore, to the cylinder, from the crankcase)` (m³,
    /// m³/s, m³/s).
    pub(super) fn bore_update(
        &mut self,
        plan: &Plan,
        prob: &Problem,
        pair: &Pair,
        moved: Remap,
        dt: f64,
    ) -> (f64, f64, f64) {
        let g = self.grid;
        let r = self.params.radius;
        let cols = prob.column_flows(pair);
        let top = BoreFilm::shares(g, r, moved.top);
        let bottom = BoreFilm::shares(g, r, moved.bottom);
        let ex = Exchange {
            crown: (0..g.n_half()).map(|i| cols[i].0 * dt + top[i]).collect(),
            lower: (0..g.n_half())
                .map(|i| -cols[i].1 * dt + bottom[i])
                .collect(),
            lower_remap: bottom,
        };
        let Some(bore) = self.bore.as_mut() else {
            return (f64::NAN, f64::NAN, f64::NAN);
        };
        let (c0, k0) = (bore.to_cylinder, bore.from_crankcase);
        bore.update(g, r, plan, &ex);
        (
            bore.volume(g, r),
            (bore.to_cylinder - c0) / dt,
            (bore.from_crankcase - k0) / dt,
        )
    }
}

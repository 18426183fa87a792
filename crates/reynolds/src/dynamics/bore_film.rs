//! The oil film on the bore (docs/theory.md, "The oil supply from the bore"): what the
//! skirt's ends leave on the bore and take from it, the supply of the mass-conserving film
//! with `oil.supply = "bore_film"`.
//!
//! The bore carries a film thickness `f` (m: oil volume per unit of bore area) per half-ring
//! column `i` on its own grid of `cells` equal cells over `[0, length]`, the bore coordinate
//! `x` from the crown's TDC position toward the crankcase (the band is at
//! `crown + z`). Per accepted step, from that step's end flows (relative to the piston, the
//! very fluxes of the film's cell balances):
//! - an end that *uncovers* bore (the trailing end) leaves there what left the gap across
//!   it, spread evenly over the uncovered strip;
//! - an end that *covers* bore (the leading end) sweeps the film of the covered strip into
//!   the oil it pushes ahead (its *ridge*, per column); the film solve is fed at that end
//!   with the fill fraction `θ = min(1, (swept film + ridge)/(swept length × gap))`, and
//!   what the gap takes in across that end is taken from the ridge. The excess stays ahead
//!   of the edge and moves with it (a ridge pushed ahead, not left on the bore);
//! - what the gap takes in across an end over a step is capped by the oil there
//!   (`EndFill::available`): a leading end's swept film and ridge; a trailing end's ridge
//!   and the film on the strip just outside its edge, as long as the step's travel (a
//!   pressure-driven inflow draws the oil the end last left there, never more);
//! - when an end reverses, its ridge is left on the bore where it turned; the crown
//!   reverses at TDC, the bore's head end: its ridge goes into the cylinder there
//!   (`to_cylinder`);
//! - while the skirt protrudes from the bore the band's lower end is the bore's edge: it is
//!   fed with the crankcase's fraction and exchanges with the crankcase (`from_crankcase`,
//!   net in), and a ridge or film pushed past the bore's end returns to the crankcase.
//!
//! Conservation (a test): the oil in the gap + on the bore + in the ridges + carried into the
//! cylinder − supplied by the crankcase is constant to round-off.

use crate::assemble::Stencil;
use crate::error::{invalid, positive, Result};
use crate::film::FilmInput;
use crate::grid::Grid;
use crate::loads::arc;
use crate::supply::{EndFill, EndSupply};
use std::sync::Arc;

/// Relative tolerance on positions (of the bore's length): an end this close to the bore's
/// head end is at TDC, a band this close to the piston's length is the whole piston.
const TOL: f64 = 1e-12;

/// The oil on the bore: films per column and cell, the ridges ahead of the two ends and
/// the oil exchanged with the cylinder and the crankcase. SI units; volumes full ring.
#[derive(Debug, Clone, PartialEq)]
pub struct BoreFilm {
    /// The bore's length from the crown's TDC position to its lower end (m).
    pub length: f64,
    /// Cells along the bore.
    pub cells: usize,
    /// The fill fraction the crankcase feeds the protruding skirt with, in `[0, 1]`.
    pub crankcase: f64,
    /// Film thickness (m), `i * cells + k` for column `i`, cell `k`.
    pub film: Vec<f64>,
    /// Oil pushed ahead of the crown and of the band's lower end, per column (m³).
    pub ridge: [Vec<f64>; 2],
    /// Oil carried into the cylinder past the crown since the counters were reset (m³).
    pub to_cylinder: f64,
    /// Net oil supplied by the crankcase at the band's lower end since then (m³).
    pub from_crankcase: f64,
}

/// What a step's supply was made from (`BoreFilm::plan`), for `BoreFilm::update`.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The crown's position before and after the step (m).
    crown: (f64, f64),
    /// The band's lower end below the crown before and after the step (m).
    band: (f64, f64),
    /// The piston's length (m).
    piston: f64,
    /// The supply the film was fed with.
    pub supply: EndSupply,
}

/// The gap's exchange across its two ends over one step, per column (m³, `> 0` into the
/// gap's interior cells): through the end faces and by the remap of a changing band.
#[derive(Debug, Clone, PartialEq)]
pub struct Exchange {
    pub crown: Vec<f64>,
    pub lower: Vec<f64>,
    /// The part of `lower` the remap moved (the band's lower end moving on the piston).
    pub lower_remap: Vec<f64>,
}

impl BoreFilm {
    /// A dry bore (no film, no ridges) of `length` (m) in `cells` cells for grid `g`.
    pub fn new(g: Grid, length: f64, cells: usize, crankcase: f64) -> Result<Self> {
        positive("bore_length", length)?;
        if cells == 0 {
            return Err(invalid("bore_cells", cells, "must be >= 1"));
        }
        if !(crankcase.is_finite() && (0.0..=1.0).contains(&crankcase)) {
            return Err(invalid("crankcase_supply", crankcase, "must lie in [0, 1]"));
        }
        let n = g.n_half();
        Ok(Self {
            length,
            cells,
            crankcase,
            film: vec![0.0; n * cells],
            ridge: [vec![0.0; n], vec![0.0; n]],
            to_cylinder: 0.0,
            from_crankcase: 0.0,
        })
    }

    /// The film's shape fits grid `g` and its values are finite.
    pub fn check(&self, g: Grid) -> Result<()> {
        let n = g.n_half();
        if self.cells == 0 || self.film.len() != n * self.cells {
            return Err(invalid(
                "bore_film",
                self.film.len(),
                &format!("must have {n} columns × cells (cells >= 1) entries"),
            ));
        }
        if self.ridge.iter().any(|r| r.len() != n) {
            return Err(invalid(
                "ridge",
                self.ridge[0].len(),
                &format!("must have {n} entries"),
            ));
        }
        positive("bore_length", self.length)?;
        let values = self.film.iter().chain(&self.ridge[0]).chain(&self.ridge[1]);
        if let Some(bad) = values.copied().find(|x| !x.is_finite()) {
            return Err(invalid("bore_film", bad, "must be finite"));
        }
        Ok(())
    }

    fn columns(&self) -> usize {
        self.ridge[0].len()
    }

    fn dx(&self) -> f64 {
        self.length / self.cells as f64
    }

    /// The cells strip `[a, b]` overlaps, with the overlap (m).
    fn overlaps(&self, a: f64, b: f64) -> impl Iterator<Item = (usize, f64)> + '_ {
        let dx = self.dx();
        let (a, b) = (a.max(0.0), b.min(self.length));
        let first = if b > a {
            ((a / dx).floor() as usize).min(self.cells - 1)
        } else {
            self.cells
        };
        (first..self.cells)
            .map(move |k| {
                let (lo, hi) = (k as f64 * dx, (k + 1) as f64 * dx);
                (k, b.min(hi) - a.max(lo))
            })
            .take_while(move |&(k, _)| (k as f64) * dx < b)
            .filter(|&(_, w)| w > 0.0)
    }

    /// `overlaps` of strip `[a, b]` weighted to where each cell's oil lies: a cell the
    /// skirt's span `skirt` (before the step) partly covers holds its oil on its open part
    /// only (the skirt took the rest when it covered it), so the strip holds the share
    /// `overlap / open` of it; returned as that share times the cell (m), `overlap` itself
    /// for an open cell. Without it a cell swept in many short steps kept `e⁻¹` of its oil
    /// under the skirt.
    fn open_overlaps(&self, a: f64, b: f64, skirt: (f64, f64)) -> Vec<(usize, f64)> {
        let dx = self.dx();
        self.overlaps(a, b)
            .map(|(k, o)| {
                let (lo, hi) = (k as f64 * dx, (k + 1) as f64 * dx);
                let cover = (hi.min(skirt.1) - lo.max(skirt.0)).max(0.0);
                let open = dx - cover;
                if cover <= 0.0 {
                    (k, o)
                } else if open > o {
                    (k, o * dx / open)
                } else {
                    (k, dx)
                }
            })
            .collect()
    }

    /// The film on strip `[a, b]` of column `i` (m³ with the column's arc `w`), the skirt
    /// spanning `skirt` (`open_overlaps`).
    fn peek(&self, i: usize, a: f64, b: f64, w: f64, skirt: (f64, f64)) -> f64 {
        let f = &self.film[i * self.cells..(i + 1) * self.cells];
        self.open_overlaps(a, b, skirt)
            .into_iter()
            .map(|(k, o)| f[k] * o)
            .sum::<f64>()
            * w
    }

    /// Removes the film on strip `[a, b]` of column `i`; returns it (m³).
    fn take(&mut self, i: usize, a: f64, b: f64, w: f64, skirt: (f64, f64)) -> f64 {
        let dx = self.dx();
        let mut got = 0.0;
        for (k, o) in self.open_overlaps(a, b, skirt) {
            let f = &mut self.film[i * self.cells + k];
            got += *f * o * w;
            *f -= *f * o / dx;
        }
        got
    }

    /// A trailing end's exchange `ex` (m³, `> 0` into the gap) of column `i`: an inflow is
    /// taken from `ridge`, then from the film on `strip` in proportion (what `plan` capped
    /// it by); returns what is left to put on the bore (the outflow, or an inflow the strip
    /// could not cover: round-off under the cap).
    fn draw(
        &mut self,
        i: usize,
        ridge: &mut f64,
        ex: f64,
        strip: (f64, f64),
        w: f64,
        skirt: (f64, f64),
    ) -> f64 {
        if ex <= 0.0 {
            return ex;
        }
        let from_ridge = ex.min(*ridge);
        *ridge -= from_ridge;
        let mut rest = ex - from_ridge;
        let (a, b) = strip;
        let there = self.peek(i, a, b, w, skirt);
        if rest > 0.0 && there > 0.0 {
            let share = (rest / there).min(1.0);
            let dx = self.dx();
            for (k, o) in self.open_overlaps(a, b, skirt) {
                let f = &mut self.film[i * self.cells + k];
                let got = *f * (o / dx) * share;
                *f -= got;
                rest -= got * w * dx;
            }
        }
        rest
    }

    /// Spreads `vol` (m³) evenly over strip `[a, b]` of column `i` (into the cell at `a`
    /// when the strip is empty).
    fn deposit(&mut self, i: usize, a: f64, b: f64, vol: f64, w: f64) {
        let dx = self.dx();
        let parts: Vec<(usize, f64)> = self.overlaps(a, b).collect();
        let span: f64 = parts.iter().map(|p| p.1).sum();
        if span > 0.0 {
            for (k, o) in parts {
                self.film[i * self.cells + k] += vol * (o / span) / (w * dx);
            }
        } else {
            let k = ((a.max(0.0) / dx).floor() as usize).min(self.cells - 1);
            self.film[i * self.cells + k] += vol / (w * dx);
        }
    }

    /// The oil on the bore and in the ridges (m³).
    pub fn volume(&self, g: Grid, radius: f64) -> f64 {
        let dx = self.dx();
        (0..self.columns())
            .map(|i| {
                let f: f64 = self.film[i * self.cells..(i + 1) * self.cells].iter().sum();
                f * dx * arc(g, radius, i) + self.ridge[0][i] + self.ridge[1][i]
            })
            .sum()
    }

    /// The supply of the step from crown position `crown` (before, after) with the band's
    /// lower end `band` (before, after) below the crown, for the film `film` (held
    /// positions, band after the step).
    pub fn plan(
        &self,
        st: &Stencil,
        film: &FilmInput,
        crown: (f64, f64),
        band: (f64, f64),
    ) -> Plan {
        let g = st.grid;
        let l = film.piston_length;
        let (x0, x1) = crown;
        let inside = |b: f64| b >= l * (1.0 - TOL);
        let fill = |avail: f64, swept: f64, h: f64| {
            if avail >= swept * h {
                1.0
            } else if avail <= 0.0 {
                0.0
            } else {
                avail / (swept * h)
            }
        };
        let n = g.n_half();
        let (mut crown_fill, mut crown_avail) = (vec![1.0; n], vec![0.0; n]);
        let (mut lower_fill, mut lower_avail) = (vec![1.0; n], vec![0.0; n]);
        let (b0, b1) = (x0 + band.0, x1 + band.1);
        for i in 0..n {
            let w = arc(g, film.radius, i);
            let h = |z: f64| film.film_cos(st.cos[i], st.cos2[i], z);
            // The strip the end passes over in the step: covered when leading, the same
            // length outside its edge when trailing.
            crown_avail[i] =
                self.ridge[0][i] + self.peek(i, x1.min(2.0 * x0 - x1), x0, w, (x0, b0));
            if x1 < x0 {
                // The crown leads (toward the head end): it covers [x1, x0].
                crown_fill[i] = fill(crown_avail[i], (x0 - x1) * w, h(0.0));
            }
            lower_avail[i] =
                self.ridge[1][i] + self.peek(i, b0, b1.max(2.0 * b0 - b1), w, (x0, b0));
            if inside(band.0) && inside(band.1) && b1 > b0 {
                lower_fill[i] = fill(lower_avail[i], (b1 - b0) * w, h(film.band_end));
            }
        }
        let lower = if inside(band.0) && inside(band.1) {
            EndFill::Bore {
                fill: Arc::from(lower_fill),
                available: Arc::from(lower_avail),
            }
        } else {
            // The band's lower end is (or was) the bore's edge: the crankcase's splash.
            EndFill::from_fraction(self.crankcase)
        };
        Plan {
            crown,
            band,
            piston: l,
            supply: EndSupply {
                crown: EndFill::Bore {
                    fill: Arc::from(crown_fill),
                    available: Arc::from(crown_avail),
                },
                skirt: lower,
            },
        }
    }

    /// Updates the film, the ridges and the counters after the step of `plan`, with the
    /// gap's exchange `ex` across its ends over the step (m³ per column).
    pub fn update(&mut self, g: Grid, radius: f64, plan: &Plan, ex: &Exchange) {
        let (x0, x1) = plan.crown;
        let l = plan.piston;
        let inside = |b: f64| b >= l * (1.0 - TOL);
        let (b0, b1) = (x0 + plan.band.0, x1 + plan.band.1);
        // The skirt's span on the bore before the step: where the cells' oil is not.
        let skirt = (x0, b0);
        let len = self.length;
        let at_head = |x: f64| x <= TOL * len;
        let at_end = |x: f64| x >= len * (1.0 - TOL);
        for i in 0..g.n_half() {
            let w = arc(g, radius, i);
            // The crown.
            if x1 < x0 {
                let swept = self.take(i, x1, x0, w, skirt);
                self.ridge[0][i] += swept - ex.crown[i];
                if at_head(x1) {
                    // At TDC: what the crown pushed ahead is past the bore it covers.
                    self.to_cylinder += self.ridge[0][i];
                    self.ridge[0][i] = 0.0;
                }
            } else {
                // Trailing: an inflow comes from the ridge, then from the strip outside
                // the edge (`plan`'s cap); an outflow stays on the bore uncovered.
                let mut ridge = std::mem::take(&mut self.ridge[0][i]);
                let rest = self.draw(i, &mut ridge, ex.crown[i], (2.0 * x0 - x1, x0), w, skirt);
                if at_head(x0) {
                    self.to_cylinder += ridge;
                } else {
                    self.deposit(i, x0, x0, ridge, w);
                }
                self.deposit(i, x0, x1, -rest, w);
            }
            // The band's lower end.
            if !inside(plan.band.1) {
                // At the bore's edge after the step: exchanges with the crankcase; a ridge
                // and the film the end swept on its way out return to it.
                let mut back = std::mem::take(&mut self.ridge[1][i]);
                if inside(plan.band.0) {
                    back += self.take(i, b0, self.length, w, skirt);
                }
                self.from_crankcase += ex.lower[i] - back;
            } else if !inside(plan.band.0) {
                // Back into the bore: the remap brought the crankcase's oil, the face's
                // outflow stays on the bore the end uncovered.
                self.from_crankcase += ex.lower_remap[i];
                let face = ex.lower[i] - ex.lower_remap[i];
                self.deposit(i, b1, self.length, -face, w);
            } else if b1 > b0 {
                let swept = self.take(i, b0, b1, w, skirt);
                self.ridge[1][i] += swept - ex.lower[i];
                if at_end(b1) {
                    self.from_crankcase -= self.ridge[1][i];
                    self.ridge[1][i] = 0.0;
                }
            } else {
                let mut ridge = std::mem::take(&mut self.ridge[1][i]);
                let rest = self.draw(i, &mut ridge, ex.lower[i], (b0, 2.0 * b0 - b1), w, skirt);
                self.deposit(i, b0, b0, ridge, w);
                self.deposit(i, b1, b0, -rest, w);
            }
        }
    }

    /// Per-column shares of a full-ring volume `v` (by arc).
    pub fn shares(g: Grid, radius: f64, v: f64) -> Vec<f64> {
        let total: f64 = (0..g.n_half()).map(|i| arc(g, radius, i)).sum();
        (0..g.n_half())
            .map(|i| v * arc(g, radius, i) / total)
            .collect()
    }

    /// The arc-weighted mean of an end's fill fraction (for the record).
    pub fn mean_fill(g: Grid, radius: f64, fill: &EndFill) -> f64 {
        let (mut s, mut t) = (0.0, 0.0);
        for i in 0..g.n_half() {
            let w = arc(g, radius, i);
            s += w * fill.fraction(i);
            t += w;
        }
        s / t
    }
}

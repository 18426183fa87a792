//! The film at one instant: `FilmSolver` binds a grid, a cavitation model and a solver.

use crate::assemble::Stencil;
use crate::cavitation::jfo::{self, Content, Jfo};
use crate::cavitation::{self, Cavitation, GumbelFlows, Scheme, Threshold};
use crate::error::{all_finite, invalid, positive, Result, Value};
use crate::film::FilmInput;
use crate::grid::Grid;
use crate::loads::{self, LoadWeights, Loads};
use crate::solve::{
    self, active_set, linear_parts, BandLu, Factor, Interrupt, LinearParts, Method,
};

/// The film at one instant: pressure, loads and diagnostics.
#[derive(Debug, Clone)]
pub struct FilmSolution {
    /// Integrated loads and end flows.
    pub loads: Loads,
    /// Pressure used in the load integrals, full-ring node field `i·n_z + j` (Pa, absolute).
    pub pressure: Vec<f64>,
    /// Minimum film thickness over the band (m), exact for the linear `e(z)`.
    pub min_film: f64,
    /// Where the minimum is: axial position (m) and angle (rad, 0 or π).
    pub min_film_z: f64,
    pub min_film_theta: f64,
    /// Area fraction of the band at the gas pressure (0 for `None`).
    pub cavitated_fraction: f64,
    /// SOR sweeps, or linear solves of the direct method (1 without the active set).
    pub iterations: usize,
    /// Largest residual of the solved equations over the free nodes, relative to
    /// `diagonal × pressure scale`.
    pub residual: f64,
    /// The mass-conserving film's oil (`jfo` only).
    pub oil: Option<OilContent>,
}

/// The oil of a mass-conserving film solve. SI units.
#[derive(Debug, Clone)]
pub struct OilContent {
    /// Oil fraction (the fill `m/h`) after the solve, full-ring node field (`i·n_z + j`).
    pub content: Vec<f64>,
    /// Oil in the band's interior cells (m³).
    pub oil_volume: f64,
    /// `ΔV/Δt − (Q_in − Q_out)` with the conservative face flows (m³/s); for a steady
    /// solve `Q_in − Q_out`. Zero to round-off.
    pub mass_residual: f64,
    /// The conservative flows through the first and last interior faces, relative to the
    /// piston (m³/s, `+z`).
    pub face_flows: (f64, f64),
}

/// A film solver bound to one grid; reuse it: the sparse symbolic analysis is done once.
#[derive(Debug)]
pub struct FilmSolver {
    grid: Grid,
    cavitation: Cavitation,
    method: Method,
    factor: Option<Factor>,
    lu: Option<BandLu>,
    /// Constant cavitation threshold of the current solve (`None`: the gas line).
    threshold: Option<f64>,
    /// Cap on active-set iterations.
    pub max_active_set_iterations: usize,
    /// Whether a steady mass-conserving solve from a flooded band starts from the grid
    /// halved (`coarse_start`; on by default, the answer is the same to the Newton
    /// tolerance); off: from the flooded film.
    pub coarse_start: bool,
    /// The mass-conserving film's steady solve on the grid halved in both directions, whose
    /// split starts this grid's (`coarse_start`); made on first use.
    coarse: Option<Box<FilmSolver>>,
}

impl FilmSolver {
    /// `method` `Auto` is resolved for `grid` here (`FilmSolver::method` tells the choice).
    /// The mass-conserving film always factorises its band LU: `Auto` and `Banded` name it,
    /// `Direct` and `Sor` are refused rather than ignored.
    pub fn new(grid: Grid, cavitation: Cavitation, method: Method) -> Result<Self> {
        let conserving = cavitation.scheme() == Scheme::MassConserving;
        let method = if conserving {
            mass_conserving_solver(method)?
        } else {
            method.resolve(grid)?
        };
        if let Method::Sor(o) = method {
            if let Some(w) = o.omega {
                if !(w.is_finite() && w > 0.0 && w < 2.0) {
                    return Err(invalid("omega", w, "must lie in (0, 2)"));
                }
            }
            if !(o.tol.is_finite() && o.tol > 0.0 && o.tol < 1.0) {
                return Err(invalid("tol", o.tol, "must lie in (0, 1)"));
            }
            if o.max_iter == 0 {
                return Err(invalid("max_iter", o.max_iter, "must be >= 1"));
            }
        }
        let factor = match method {
            Method::Sor(_) => None,
            // The mass-conserving film has its own (LU) factorisation, made on first use.
            _ if conserving => None,
            m => Some(Factor::new(grid, m)?),
        };
        Ok(Self {
            grid,
            cavitation,
            method,
            factor,
            lu: None,
            threshold: None,
            max_active_set_iterations: 500,
            coarse_start: true,
            coarse: None,
        })
    }

    pub fn grid(&self) -> Grid {
        self.grid
    }

    pub fn cavitation(&self) -> Cavitation {
        self.cavitation
    }

    /// The resolved method (never `Auto`).
    pub fn method(&self) -> Method {
        self.method
    }

    /// The factorisation (the SOR solver builds a sparse one when a direct solve is asked).
    fn factor(&mut self) -> Result<&mut Factor> {
        let f = match self.factor.take() {
            Some(f) => f,
            None => Factor::new(self.grid, Method::Direct)?,
        };
        Ok(self.factor.insert(f))
    }

    /// The film of the chosen model at one instant, with the options of every model:
    /// `threshold` where the superposed models cavitate (the gas line, or the constant cavity
    /// pressure of `jfo`: by default the pressure at the band's lower end), `jfo` the cavity
    /// pressure and the end supply (a starved end only for the mass-conserving film), and
    /// for the mass-conserving film only the start `content` and the step `dt` (see
    /// `solve_jfo`). A cavity pressure that would not be used is refused.
    pub fn solve_model(
        &mut self,
        input: &FilmInput,
        threshold: Threshold,
        jfo: &Jfo,
        content: Option<&[f64]>,
        dt: Option<f64>,
        interrupted: &Interrupt<'_>,
    ) -> Result<FilmSolution> {
        self.cavitation.check_supply(&jfo.supply)?;
        if self.cavitation.scheme() == Scheme::MassConserving {
            return self.solve_jfo(input, jfo, content, dt, interrupted);
        }
        if content.is_some() || dt.is_some() {
            return Err(invalid(
                "content",
                Value::Shown("given".into()),
                "content and dt belong to cavitation='jfo'",
            ));
        }
        let constant = match (threshold, jfo.cavity_pressure) {
            (Threshold::GasLine, None) => None,
            (Threshold::GasLine, Some(p)) => {
                return Err(invalid(
                    "cavity_pressure",
                    p,
                    &format!(
                        "is the threshold of '{}' only with cavitation_threshold = \
                         'cavity_pressure' (it is 'gas_line')",
                        self.cavitation.name()
                    ),
                ))
            }
            (Threshold::CavityPressure, _) => {
                input.validate()?;
                jfo.validate()?;
                Some(jfo.cavity_pressure_for(input.p_top, input.p_bottom)?)
            }
        };
        self.solve_threshold(input, constant, interrupted)
    }

    /// Solves the film for `input`.
    pub fn solve(&mut self, input: &FilmInput) -> Result<FilmSolution> {
        self.solve_with(input, &solve::never)
    }

    /// As `solve_with`, with `Gumbel`/`Reynolds` cavitating below the constant
    /// `threshold` (Pa) instead of the gas line when it is given.
    pub fn solve_threshold(
        &mut self,
        input: &FilmInput,
        threshold: Option<f64>,
        interrupted: &Interrupt<'_>,
    ) -> Result<FilmSolution> {
        self.threshold = threshold;
        let out = self.solve_with(input, interrupted);
        self.threshold = None;
        out
    }

    /// The mass-conserving film (`cavitation = Jfo`): steady without `dt` (the squeeze
    /// velocities must then be zero), else one implicit step of `dt` (s) from the oil
    /// fractions `content` (half-ring node field; `None`: flooded) at the given velocities.
    pub fn solve_jfo(
        &mut self,
        input: &FilmInput,
        jfo: &Jfo,
        content: Option<&[f64]>,
        dt: Option<f64>,
        interrupted: &Interrupt<'_>,
    ) -> Result<FilmSolution> {
        input.validate()?;
        jfo.validate()?;
        if !input.profile.bore.is_zero() {
            // Its sliding squeeze lives in the change of the gap over a step, from a content
            // made at the last crown position: only the stepper carries that.
            return Err(invalid(
                "bore_profile",
                Value::Shown("given".into()),
                "the instantaneous mass-conserving film ('jfo') takes no bore profile (its \
                 squeeze over the step needs the content at the last crown position): use \
                 the Stepper, or a superposed model",
            ));
        }
        if let Some(dt) = dt {
            positive("dt", dt)?;
        } else if input.de_top != 0.0 || input.de_bottom != 0.0 {
            return Err(invalid(
                "dt",
                Value::Shown("None".into()),
                "a squeeze velocity needs a time step: give dt (s), or de_top = de_bottom = 0 \
                 for the steady film",
            ));
        }
        let grid = self.grid;
        let st = Stencil::new(grid, input);
        all_finite("the film equation's coefficients", &st.diag)?;
        let p_cav = jfo.cavity_pressure_for(input.p_top, input.p_bottom)?;
        let start = match content {
            Some(fill) => Content::from_fractions(&st, input, fill)?,
            None => Content::flooded(&st, input),
        };
        // A steady film from a flooded band: start from the split of the same film on the
        // grid halved (its active-set steps cost a sixth), not from a flooded film whose
        // cavity boundary the steps move a few cells at a time.
        let coarse = match (dt, content) {
            (None, None) => self.coarse_start(input, jfo, &st, p_cav, interrupted)?,
            _ => None,
        };
        let lu = match &mut self.lu {
            Some(lu) => lu,
            slot => slot.insert(BandLu::new(grid)?),
        };
        let prob = jfo::Problem::new(&st, input, p_cav, jfo.supply.clone(), dt, &start.m)
            .with_transport(jfo.transport);
        let w = LoadWeights::new(&st, input);
        let mut pair = coarse.unwrap_or_else(|| prob.start(None, None));
        let mut v = [input.de_top, input.de_bottom];
        let max_it = self.max_active_set_iterations;
        let solved = prob.solve(lu, &w, &mut pair, &mut v, None, max_it, interrupted)?;
        all_finite("the film pressure", &pair.p)?;
        let iterations = solved.iterations;
        let [force, moment, friction_force, friction_moment] = prob.loads(&w, &pair);
        let (q_top, q_bottom) = prob.flows(&pair);
        let m_new = prob.content_after(&pair, v);
        let h_new = prob.gap_after(v);
        let cav = prob.cavitated(&pair);
        let p = prob.pressure(&pair);
        let oil_volume = jfo::volume(grid, input.radius, input.band_end, &m_new);
        let mass_residual = match dt {
            Some(dt) => {
                let before = jfo::volume(grid, input.radius, input.band_end, &start.m);
                (oil_volume - before) / dt - (q_top - q_bottom)
            }
            None => q_top - q_bottom,
        };
        let fill: Vec<f64> = m_new
            .iter()
            .zip(&h_new)
            .map(|(m, h)| (m / h).min(1.0))
            .collect();
        let (ft, fb) = (
            face_force(&w.force_top, &p),
            face_force(&w.force_bottom, &p),
        );
        // One instant: the band's ends do not move on the piston.
        let flows = loads::EndFlows::from_piston(input, &st, (q_top, q_bottom), (0.0, 0.0), dt);
        let loads = Loads {
            force,
            moment,
            friction_force,
            friction_moment,
            flow_top: flows.bore.0,
            flow_bottom: flows.bore.1,
            force_top: ft,
            force_bottom: fb,
        };
        all_finite(
            "a film load",
            &[
                force,
                moment,
                friction_force,
                friction_moment,
                q_top,
                q_bottom,
            ],
        )?;
        let (min_film, min_film_z) = input.min_film();
        Ok(FilmSolution {
            loads,
            pressure: grid.mirror(&p),
            min_film,
            min_film_z,
            min_film_theta: input.min_film_theta(),
            cavitated_fraction: loads::flagged_fraction(&st, &cav),
            iterations,
            residual: 0.0,
            oil: Some(OilContent {
                content: grid.mirror(&fill),
                oil_volume,
                mass_residual,
                face_flows: (q_top, q_bottom),
            }),
        })
    }

    /// Grids with fewer unknowns than this start the steady mass-conserving film flooded
    /// (their active-set steps are cheap); larger ones from the grid halved.
    pub const COARSE_START_UNKNOWNS: usize = 300;

    /// The start of a steady mass-conserving solve from the same film on the grid halved
    /// in both directions (itself started the same way): its gauge pressure and oil
    /// fraction interpolated bilinearly onto this grid, the void `r = (1 − θ) h`. Only the
    /// split matters (an active-set step solves its split exactly), so the answer is the
    /// flooded start's to the Newton tolerance. `None` on a grid too small or not halvable,
    /// or when the coarse solve fails (the fine one then starts flooded).
    fn coarse_start(
        &mut self,
        input: &FilmInput,
        jfo: &Jfo,
        st: &Stencil,
        p_cav: f64,
        interrupted: &Interrupt<'_>,
    ) -> Result<Option<jfo::Pair>> {
        let g = self.grid;
        if !self.coarse_start || g.n_unknowns() < Self::COARSE_START_UNKNOWNS || g.n_theta % 4 != 0
        {
            return Ok(None);
        }
        let Ok(gc) = Grid::new(g.n_theta / 2, g.n_z.div_ceil(2)) else {
            return Ok(None);
        };
        let mut coarse = match self.coarse.take() {
            Some(c) if c.grid == gc && c.cavitation == self.cavitation => c,
            _ => Box::new(FilmSolver::new(gc, self.cavitation, self.method)?),
        };
        let solved = coarse.solve_jfo(input, jfo, None, None, interrupted);
        self.coarse = Some(coarse);
        let sol = match solved {
            Ok(s) => s,
            Err(crate::Error::Interrupted) => return Err(crate::Error::Interrupted),
            Err(_) => return Ok(None),
        };
        let Some(oil) = &sol.oil else {
            return Ok(None);
        };
        let (nzc, nz) = (gc.n_z, g.n_z);
        // Coarse half-ring node (i, j): the full-ring fields' first n_half rows.
        let at = |f: &[f64], x: f64, y: f64| {
            let (i0, j0) = (x.floor() as usize, y.floor() as usize);
            let (i1, j1) = ((i0 + 1).min(gc.n_half() - 1), (j0 + 1).min(nzc - 1));
            let (a, b) = (x - i0 as f64, y - j0 as f64);
            let v = |i: usize, j: usize| f[i * nzc + j];
            (1.0 - a) * ((1.0 - b) * v(i0, j0) + b * v(i0, j1))
                + a * ((1.0 - b) * v(i1, j0) + b * v(i1, j1))
        };
        let h = jfo::node_film(st, input);
        let n = g.half_nodes();
        let mut pair = jfo::Pair {
            p: vec![0.0; n],
            r: vec![0.0; n],
        };
        let zs = (nzc - 1) as f64 / (nz - 1) as f64;
        for i in 0..g.n_half() {
            for j in 0..nz {
                let (x, y) = (0.5 * i as f64, j as f64 * zs);
                let k = g.node(i, j);
                pair.p[k] = (at(&sol.pressure, x, y) - p_cav).max(0.0);
                pair.r[k] = ((1.0 - at(&oil.content, x, y)) * h[k]).max(0.0);
            }
        }
        Ok(Some(pair))
    }

    /// As `solve`, polling `interrupted` during long iterations.
    pub fn solve_with(
        &mut self,
        input: &FilmInput,
        interrupted: &Interrupt<'_>,
    ) -> Result<FilmSolution> {
        let model = match self.cavitation.scheme() {
            Scheme::MassConserving => {
                return self.solve_jfo(input, &Jfo::default(), None, None, interrupted);
            }
            Scheme::Superposed(model) => model,
        };
        input.validate()?;
        let grid = self.grid;
        let st = Stencil::new(grid, input);
        let f = st.source(input.de_top, input.de_bottom);
        all_finite("the film equation's coefficients", &st.diag)?;
        all_finite("the film equation's source", &f)?;
        if let Some(p) = self.threshold {
            crate::error::pressure("cavity_pressure", p)?;
        }
        let gas = cavitation::threshold(&st, input, self.threshold);
        let (raw, held, iterations) = match self.method {
            Method::Sor(opts) => {
                let mut p = gas.clone();
                let lower = model.holds_set().then_some(gas.as_slice());
                let stats = solve::sor(&st, &f, &mut p, lower, opts, interrupted)?;
                let held = lower.map(|g| {
                    p.iter()
                        .zip(g)
                        .enumerate()
                        .map(|(k, (pk, gk))| {
                            let j = k % grid.n_z;
                            j > 0 && j + 1 < grid.n_z && pk <= gk
                        })
                        .collect::<Vec<bool>>()
                });
                (p, held, stats.iterations)
            }
            _ if model.holds_set() => {
                let max_it = self.max_active_set_iterations;
                let s = active_set(
                    self.factor()?,
                    &st,
                    &f,
                    &gas,
                    input.p_top,
                    input.p_bottom,
                    max_it,
                    interrupted,
                )?;
                (s.pressure, Some(s.active), s.iterations)
            }
            _ => {
                let d = self.factor()?;
                d.factorize(&st, None)?;
                let mut x = solve::rhs(&st, &f, input.p_top, input.p_bottom, None);
                d.solve_in_place(&mut x)?;
                (
                    solve::scatter(grid, &x, input.p_top, input.p_bottom),
                    None,
                    1,
                )
            }
        };
        all_finite("the film pressure", &raw)?;
        let residual = relative_residual(&st, &f, &raw, held.as_deref(), input.p_bottom);
        let n = grid.half_nodes();
        let held = held.unwrap_or_else(|| vec![false; n]);
        let (mut pressure, mut flags) = (vec![0.0; n], vec![false; n]);
        model.load_field(&raw, &gas, &held, &mut pressure, &mut flags);
        // Flows from the field the equation was solved for (the linear one for Gumbel).
        let p_flow = model.flow_field(&raw, &pressure, GumbelFlows::Linear);
        let loads = loads::integrate(input, &st, &pressure, p_flow);
        all_finite(
            "a film load",
            &[
                loads.force,
                loads.moment,
                loads.friction_force,
                loads.friction_moment,
                loads.flow_top,
                loads.flow_bottom,
            ],
        )?;
        let (min_film, min_film_z) = input.min_film();
        Ok(FilmSolution {
            loads,
            pressure: grid.mirror(&pressure),
            min_film,
            min_film_z,
            min_film_theta: input.min_film_theta(),
            cavitated_fraction: loads::flagged_fraction(&st, &flags),
            iterations,
            residual,
            oil: None,
        })
    }

    /// The three linear parts of the pressure of the uncavitated film (one factorisation,
    /// three solves).
    pub fn linear_parts(&mut self, input: &FilmInput) -> Result<LinearParts> {
        input.validate()?;
        let st = Stencil::new(self.grid, input);
        linear_parts(self.factor()?, &st, input.p_top, input.p_bottom, None)
    }

    /// Squeeze-film damping matrix of the full (uncavitated) film in the generalised
    /// coordinates `(e_t, e_b)`: `D_ij = −∂Q_i/∂ė_j` (N·s/m) with `Q_t = −∫∫ p cos θ (1 − z/L) dA`
    /// and `Q_b = −∫∫ p cos θ (z/L) dA`. Symmetric positive definite by reciprocity.
    pub fn squeeze_damping(&mut self, input: &FilmInput) -> Result<[[f64; 2]; 2]> {
        let parts = self.linear_parts(input)?;
        let st = Stencil::new(self.grid, input);
        let w = LoadWeights::new(&st, input);
        let q = |wq: &[f64], p: &[f64]| -> f64 { wq.iter().zip(p).map(|(a, b)| a * b).sum() };
        Ok([
            [
                -q(&w.force_top, &parts.top),
                -q(&w.force_top, &parts.bottom),
            ],
            [
                -q(&w.force_bottom, &parts.top),
                -q(&w.force_bottom, &parts.bottom),
            ],
        ])
    }
}

/// The factorisation of the mass-conserving film for the asked `method`: always its band
/// LU (`Banded`); `Direct` and `Sor` would be ignored, so they are refused.
pub fn mass_conserving_solver(method: Method) -> Result<Method> {
    match method {
        Method::Auto | Method::Banded => Ok(Method::Banded),
        m => Err(invalid(
            "solver",
            Value::Name(m.name().into()),
            "is not offered for 'jfo', which factorises its band LU (use 'auto' or 'banded')",
        )),
    }
}

fn face_force(w: &[f64], p: &[f64]) -> f64 {
    w.iter().zip(p).map(|(a, b)| a * b).sum()
}

/// `max |K p − f| / (diag · scale)` over free interior nodes.
fn relative_residual(st: &Stencil, f: &[f64], p: &[f64], held: Option<&[bool]>, p_ref: f64) -> f64 {
    let g = st.grid;
    let scale = solve::pressure_scale(p, p_ref);
    let mut worst: f64 = 0.0;
    for i in 0..g.n_half() {
        for j in 1..g.n_z - 1 {
            let k = g.node(i, j);
            if held.is_some_and(|a| a[k]) {
                continue;
            }
            let r = (st.apply(p, i, j) - f[k]).abs() / (st.diagonal(i, j) * scale);
            worst = worst.max(r);
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The steady mass-conserving film started from the grid halved solves the same
    /// problem as from a flooded band: the same cavity and loads to the Newton tolerance
    /// (achieved: equal to ~1e-15 relative; 1e-10 allows a different last split step),
    /// in fewer factorisations of the fine grid.
    #[test]
    fn the_coarse_start_finds_the_flooded_starts_film() {
        let c = 4e-6;
        let input = FilmInput {
            radius: 11.5e-3,
            clearance: c,
            viscosity: 5e-3,
            piston_length: 22e-3,
            band_end: 20.8e-3,
            pin_z: 11e-3,
            e_top: 0.3 * c,
            e_bottom: -0.2 * c,
            de_top: 0.0,
            de_bottom: 0.0,
            sliding_speed: -2.83,
            p_top: 600e3,
            p_bottom: 114.8e3,
            profile: Default::default(),
        };
        let jfo = Jfo::default();
        let grid = Grid::new(72, 24).unwrap();
        let mut runs = Vec::new();
        for coarse in [false, true] {
            let mut s = FilmSolver::new(grid, Cavitation::Jfo, Method::Auto).unwrap();
            s.coarse_start = coarse;
            runs.push(
                s.solve_jfo(&input, &jfo, None, None, &solve::never)
                    .unwrap(),
            );
        }
        let (flooded, coarse) = (&runs[0], &runs[1]);
        assert!(coarse.cavitated_fraction > 0.1, "the film must cavitate");
        assert_eq!(coarse.cavitated_fraction, flooded.cavitated_fraction);
        let l = |s: &FilmSolution| {
            let q = s.oil.as_ref().map_or((0.0, 0.0), |o| o.face_flows);
            [
                s.loads.force,
                s.loads.moment,
                s.loads.friction_force,
                q.0,
                q.1,
            ]
        };
        for (a, b) in l(coarse).iter().zip(l(flooded)) {
            assert!((a - b).abs() <= 1e-10 * b.abs(), "{a} vs {b}");
        }
        assert!(
            coarse.iterations < flooded.iterations,
            "{} vs {}",
            coarse.iterations,
            flooded.iterations
        );
    }
}

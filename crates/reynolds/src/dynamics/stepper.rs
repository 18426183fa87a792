//! The secondary-dynamics stepper (docs/theory.md, "Time stepping").
//!
//! Per crank step the positions `e^n` are held and the new velocities `v = ė^{n+1}` are the
//! unknowns. The film is factorised once at `e^n`; its pressure is linear in `v`,
//! `p = base + v_t·top + v_b·bottom` (three solves of one factorisation), so the equations of
//! motion are solved by Newton on `v` without further film solves:
//! - `none`: the residual is linear in `v`, one Newton step is exact;
//! - `gumbel`: the clamp `max(p, p_g)` makes it piecewise linear: semi-smooth Newton on the
//!   clamp mask, exact once the mask stops changing;
//! - `reynolds`: for a fixed set of held (cavitated) nodes the film is linear again; the set
//!   is updated from the complementarity conditions at the new `v` and the step repeated
//!   until it is consistent (usually at once: it is warm-started from the previous step).
//!
//! Then `e^{n+1} = e^n + v Δt`. Implicit in the stiff squeeze damping, explicit in position.

use super::piston::{Model, PistonParams, State, StepInput, StepOutput};
use crate::assemble::Stencil;
use crate::cavitation::jfo::{self, Content, Coupling, Problem};
use crate::cavitation::{self, Cavitation, Response, Scheme, Superposed};
use crate::contact::{Asperity, ContactLoads};
use crate::error::{all_finite, finite, invalid, positive, pressure, Error, Result, Value};
use crate::film::{FilmInput, Profile};
use crate::grid::Grid;
use crate::loads::{self, EndFlows, LoadWeights};
use crate::solve::{self, linear_parts, BandLu, Factor, Interrupt, Method};
use nalgebra::{Matrix2, Vector2};

/// The film solved in the last step: its input (positions held at the step's start,
/// velocities of the step) and the pressure the loads were integrated from.
#[derive(Debug, Clone)]
pub struct LastFilm {
    pub input: FilmInput,
    /// Half-ring node field (Pa, absolute); `Grid::mirror` gives the full ring.
    pub pressure: Vec<f64>,
}

const IDENTITY4: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// Advances the piston over crank steps.
#[derive(Debug)]
pub struct Stepper {
    params: PistonParams,
    grid: Grid,
    model: Model,
    profile: Profile,
    asperity: Option<Asperity>,
    factor: Factor,
    state: State,
    /// Held nodes of the `reynolds` model, carried from step to step.
    held: Vec<bool>,
    /// Oil content of the `jfo` model, carried from step to step (`None`: flooded).
    content: Option<Content>,
    /// Factorisation of the mass-conserving system (made on first use).
    lu: Option<BandLu>,
    /// The band's lower end in the last step (the superposed models' record of its motion;
    /// the `jfo` content carries its own band).
    band_end_before: Option<f64>,
    /// Whether to track the tangent of the steps, and the tangent since `set_state`.
    tracking: bool,
    tangent: Option<[[f64; 4]; 4]>,
    last: Option<LastFilm>,
    /// Cap on Newton (mask) iterations per step.
    pub max_newton: usize,
    /// Relative tolerance on the velocity update.
    pub tol: f64,
}

/// The equations of motion of one step in the generalised coordinates `(e_t, e_b)`, as a
/// residual in the new velocities `v` given the film loads `[F_h, M_h, F_f, M_f]`.
struct Motion {
    /// Mass-matrix rows acting on the accelerations `(a_t, a_b)`.
    m1: [f64; 2],
    m2: [f64; 2],
    v0: [f64; 2],
    dt: f64,
    axial_force: f64,
    tan_beta: f64,
    /// 1 when the film friction enters the rod force, else 0.
    rod_friction: f64,
    /// Loads that are constants of the step (asperity contact at the held positions),
    /// `[F, M, F_f, M_f]` added to the film's.
    extra: [f64; 4],
}

impl Motion {
    fn new(pp: &PistonParams, model: &Model, st0: &State, s: &StepInput, extra: [f64; 4]) -> Self {
        let l = pp.length;
        let sg = pp.cg_z / l;
        let m = pp.mass;
        let ig = pp.inertia_cg();
        let arm = pp.cg_z - pp.pin_z;
        Self {
            m1: [m * (1.0 - sg), m * sg],
            m2: [-ig / l + m * arm * (1.0 - sg), ig / l + m * arm * sg],
            v0: [st0.v_top, st0.v_bottom],
            dt: s.dt,
            axial_force: s.axial_force,
            tan_beta: s.tan_beta,
            rod_friction: if model.friction_in_rod_force {
                1.0
            } else {
                0.0
            },
            extra,
        }
    }

    /// The rod's lateral force `T_x` (N) for film friction `friction` (N); the boundary
    /// friction of the contact enters with it.
    fn side_force(&self, friction: f64) -> f64 {
        -(self.axial_force + self.rod_friction * (friction + self.extra[2])) * self.tan_beta
    }

    /// Residual of the equations of motion for the film loads `ld` (`extra` added here).
    fn residual(&self, v: [f64; 2], ld: [f64; 4]) -> Vector2<f64> {
        let a = [(v[0] - self.v0[0]) / self.dt, (v[1] - self.v0[1]) / self.dt];
        let x = self.extra;
        Vector2::new(
            self.m1[0] * a[0] + self.m1[1] * a[1] - self.side_force(ld[2]) - ld[0] - x[0],
            self.m2[0] * a[0] + self.m2[1] * a[1] - ld[1] - ld[3] - x[1] - x[3],
        )
    }

    /// Jacobian of the residual for load derivatives `d[j] = ∂loads/∂v_j`.
    fn jacobian(&self, d: [[f64; 4]; 2]) -> Matrix2<f64> {
        let tb = self.rod_friction * self.tan_beta;
        Matrix2::new(
            self.m1[0] / self.dt + tb * d[0][2] - d[0][0],
            self.m1[1] / self.dt + tb * d[1][2] - d[1][0],
            self.m2[0] / self.dt - d[0][1] - d[0][3],
            self.m2[1] / self.dt - d[1][1] - d[1][3],
        )
    }
}

/// The equations of motion as the mass-conserving solve sees them.
struct MotionCoupling<'a> {
    motion: &'a Motion,
    scale: [f64; 2],
}

impl Coupling for MotionCoupling<'_> {
    fn residual(&self, v: [f64; 2], loads: [f64; 4]) -> [f64; 2] {
        let r = self.motion.residual(v, loads);
        [r[0], r[1]]
    }

    fn d_velocity(&self) -> [[f64; 2]; 2] {
        let m = self.motion;
        [
            [m.m1[0] / m.dt, m.m1[1] / m.dt],
            [m.m2[0] / m.dt, m.m2[1] / m.dt],
        ]
    }

    fn d_loads(&self) -> [[f64; 4]; 2] {
        let tb = self.motion.rod_friction * self.motion.tan_beta;
        [[-1.0, 0.0, tb, 0.0], [0.0, -1.0, 0.0, -1.0]]
    }

    fn scale(&self) -> [f64; 2] {
        self.scale
    }
}

/// What a step's film gives the record: loads, flows and fields at the converged `v`.
struct Outcome {
    /// `[F_h, M_h, F_f, M_f]` (N, N·m).
    loads: [f64; 4],
    /// The flows through the band's ends, in every frame.
    flows: EndFlows,
    /// The pressure the loads were integrated from (half ring, Pa).
    pressure: Vec<f64>,
    /// Cavitated (or clamped, or held) nodes.
    flags: Vec<bool>,
    /// Mass-conserving bookkeeping (`jfo` only).
    oil: Option<OilBalance>,
}

/// The oil balance of a mass-conserving step. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OilBalance {
    /// Oil in the band's interior cells after the step (m³).
    volume: f64,
    /// `ΔV/Δt − inflow + leakage` (m³/s): zero to round-off.
    residual: f64,
    /// Largest complementarity violation of the accepted split (0 when exact).
    violation: f64,
}

impl Stepper {
    /// A film thinner than this fraction of the clearance after a step is wall contact: the
    /// squeeze film's resistance grows as `h⁻³`, so without asperities a piston pressed
    /// into the wall creeps toward `h = 0` without reaching it (films of 1e-21 m were seen);
    /// below 1e-4 C (0.4 nm at 4 µm) the continuum film has no meaning.
    pub const WALL: f64 = 1e-4;

    /// A stepper with the default model for `cavitation` and the `Auto` factorisation.
    pub fn new(params: PistonParams, grid: Grid, cavitation: Cavitation) -> Result<Self> {
        Self::with_model(params, grid, Model::new(cavitation), Method::Auto)
    }

    /// A stepper with a model and a factorisation (`Auto`, `Banded` or `Direct`; SOR is
    /// not offered in the dynamics: the superposition needs a factorisation).
    pub fn with_model(
        params: PistonParams,
        grid: Grid,
        model: Model,
        method: Method,
    ) -> Result<Self> {
        params.validate()?;
        model.jfo.validate()?;
        model.cavitation.check_supply(&model.jfo.supply)?;
        if let Method::Sor(_) = method {
            return Err(invalid(
                "solver",
                Value::Name("sor".into()),
                "must be 'auto', 'banded' or 'direct' for the dynamics",
            ));
        }
        Ok(Self {
            params,
            grid,
            model,
            profile: Profile::default(),
            asperity: None,
            factor: Factor::new(grid, method)?,
            state: State::default(),
            held: vec![false; grid.half_nodes()],
            content: None,
            lu: None,
            band_end_before: None,
            tracking: false,
            tangent: None,
            last: None,
            max_newton: 60,
            tol: 1e-10,
        })
    }

    pub fn params(&self) -> PistonParams {
        self.params
    }

    pub fn grid(&self) -> Grid {
        self.grid
    }

    pub fn model(&self) -> Model {
        self.model
    }

    pub fn cavitation(&self) -> Cavitation {
        self.model.cavitation
    }

    /// The factorisation in use (`Banded` or `Direct`).
    pub fn method(&self) -> Method {
        self.factor.method()
    }

    pub fn state(&self) -> State {
        self.state
    }

    /// Sets the skirt's profile (default: straight and round).
    pub fn set_profile(&mut self, profile: Profile) -> Result<()> {
        profile.validate(self.params.length)?;
        self.profile = profile;
        Ok(())
    }

    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// Sets the asperity contact model (`None`: a vanishing film is contact at once).
    pub fn set_asperity(&mut self, asperity: Option<Asperity>) -> Result<()> {
        if let Some(a) = &asperity {
            a.validate()?;
        }
        self.asperity = asperity;
        Ok(())
    }

    pub fn asperity(&self) -> Option<Asperity> {
        self.asperity
    }

    /// The film solved in the last successful step, if any.
    pub fn last_film(&self) -> Option<&LastFilm> {
        self.last.as_ref()
    }

    /// The film of the piston at positions `s` over the band `band_end`, at rest with zero
    /// end pressures (the one place a `FilmInput` is built from the piston).
    fn film_at(&self, s: &State, band_end: f64) -> FilmInput {
        let pp = self.params;
        FilmInput {
            radius: pp.radius,
            clearance: pp.clearance,
            viscosity: pp.viscosity,
            piston_length: pp.length,
            band_end,
            pin_z: pp.pin_z,
            e_top: s.e_top,
            e_bottom: s.e_bottom,
            de_top: 0.0,
            de_bottom: 0.0,
            sliding_speed: 0.0,
            p_top: 0.0,
            p_bottom: 0.0,
            profile: self.profile.clone(),
        }
    }

    /// The `jfo` oil fractions `θ` at the current positions (half-ring node field) and the
    /// band they live on; `None` before the first `jfo` step (the band is then flooded).
    pub fn content(&self) -> Option<(Vec<f64>, f64)> {
        let c = self.content.as_ref()?;
        let film = self.film_at(&self.state, c.band_end);
        let st = Stencil::new(self.grid, &film);
        Some((c.fractions(&st, &film), c.band_end))
    }

    /// Sets the `jfo` oil fractions (half-ring node field, in `[0, 1]`) on the band
    /// `band_end` at the current positions.
    pub fn set_content(&mut self, theta: &[f64], band_end: f64) -> Result<()> {
        positive("band_end", band_end)?;
        if band_end > self.params.length * (1.0 + 1e-12) {
            return Err(invalid(
                "band_end",
                band_end,
                "must be <= the piston length",
            ));
        }
        let film = self.film_at(&self.state, band_end);
        let st = Stencil::new(self.grid, &film);
        self.content = Some(Content::from_fractions(&st, &film, theta)?);
        Ok(())
    }

    /// Floods the band again (`θ = 1`) at the next step.
    pub fn reset_content(&mut self) {
        self.content = None;
    }

    /// Sets the state; the positions must leave a film on the whole piston. A `jfo`
    /// content keeps each node's oil fraction at the new positions.
    pub fn set_state(&mut self, s: State) -> Result<()> {
        finite("e_top", s.e_top)?;
        finite("e_bottom", s.e_bottom)?;
        finite("v_top", s.v_top)?;
        finite("v_bottom", s.v_bottom)?;
        let c = self.params.clearance;
        for (name, e) in [("e_top", s.e_top), ("e_bottom", s.e_bottom)] {
            if e.abs() >= c {
                return Err(invalid(name, e, &format!("|e| must be < clearance = {c}")));
            }
        }
        if let Some(mut c) = self.content.take() {
            let (old, new) = (
                self.film_at(&self.state, c.band_end),
                self.film_at(&s, c.band_end),
            );
            if new.validate().is_ok() {
                c.rescale(&Stencil::new(self.grid, &old), &old, &new);
                // A jump: no extrapolation of the warm start across it.
                c.previous = None;
                self.content = Some(c);
            }
        }
        self.state = s;
        self.held.iter_mut().for_each(|h| *h = false);
        self.last = None;
        self.tangent = self.tracking.then_some(IDENTITY4);
        Ok(())
    }

    fn check_input(&self, s: &StepInput) -> Result<()> {
        finite("crank_angle", s.crank_angle)?;
        positive("dt", s.dt)?;
        finite("sliding_speed", s.sliding_speed)?;
        positive("band_end", s.band_end)?;
        pressure("p_top", s.p_top)?;
        pressure("p_bottom", s.p_bottom)?;
        finite("axial_force", s.axial_force)?;
        finite("tan_beta", s.tan_beta)?;
        if s.band_end > self.params.length * (1.0 + 1e-12) {
            return Err(invalid(
                "band_end",
                s.band_end,
                "must be <= the piston length",
            ));
        }
        Ok(())
    }

    /// The film at the held positions of the step's start; wall contact located at the
    /// step's crank angle.
    fn held_film(&self, s: &StepInput) -> Result<FilmInput> {
        let mut film = self.film_at(&self.state, s.band_end.min(self.params.length));
        film.sliding_speed = s.sliding_speed;
        film.p_top = s.p_top;
        film.p_bottom = s.p_bottom;
        film.validate().map_err(|e| e.at(s.crank_angle))?;
        Ok(film)
    }

    /// Newton on the velocities for one set of linear parts, with a backtracking line
    /// search (for `gumbel` the residual is piecewise linear in `v`, and a plain
    /// semi-smooth Newton can cycle between masks). Returns `v` and the iterations used.
    fn newton(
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

    /// Advances one crank step. A failed step leaves the stepper as it was (state and
    /// `jfo` content).
    pub fn step(&mut self, s: &StepInput) -> Result<StepOutput> {
        let before = self.content.clone();
        let out = self.try_step(s);
        if out.is_err() {
            self.content = before;
        }
        out
    }

    fn try_step(&mut self, s: &StepInput) -> Result<StepOutput> {
        self.check_input(s)?;
        let film = self.held_film(s)?;
        let st = Stencil::new(self.grid, &film);
        let w = LoadWeights::new(&st, &film);
        all_finite("the film equation's coefficients", &st.diag)
            .map_err(|e| e.at(s.crank_angle))?;
        // Contact at the held positions: constants of the step.
        let contact = self
            .asperity
            .map(|a| a.loads(&film, &st))
            .unwrap_or_default();
        let motion = Motion::new(
            &self.params,
            &self.model,
            &self.state,
            s,
            contact.as_array(),
        );
        let v0 = [self.state.v_top, self.state.v_bottom];
        let (v, outcome, newton, factorizations) = match self.model.cavitation.scheme() {
            Scheme::MassConserving => self.film_jfo(s, &film, &st, &w, &motion, v0)?,
            Scheme::Superposed(model) => {
                self.film_superposed(model, s, &film, &st, &w, &motion, v0)?
            }
        };
        all_finite("the piston velocity", &v).map_err(|e| e.at(s.crank_angle))?;
        self.record(
            s,
            &film,
            &st,
            &motion,
            &contact,
            outcome,
            v,
            newton,
            factorizations,
        )
    }

    /// Newton on `v` for the film of one cavitation set, located errors.
    fn solve_velocities(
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
    /// the superposition (one pass for a model without a held set).
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    fn film_superposed(
        &mut self,
        model: Superposed,
        s: &StepInput,
        film: &FilmInput,
        st: &Stencil,
        w: &LoadWeights,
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
        let gas = cavitation::threshold(st, film, constant);
        if !model.holds_set() {
            self.held.iter_mut().for_each(|h| *h = false);
        }
        let n = self.grid.half_nodes();
        let mut scratch = (vec![0.0; n], vec![0.0; n]);
        let mut p = vec![0.0; n];
        let (mut newton, mut factorizations) = (0, 0);
        loop {
            let held = self.held.iter().any(|&h| h).then_some(self.held.as_slice());
            let parts = linear_parts(
                &mut self.factor,
                st,
                film.p_top,
                film.p_bottom,
                held.map(|h| (h, gas.as_slice())),
            )?;
            factorizations += 1;
            all_finite("the film pressure", &parts.base).map_err(|e| e.at(s.crank_angle))?;
            let resp = model.response(&parts, w, &gas);
            let (v_new, its) = self.solve_velocities(s, motion, &resp, v, newton, &mut scratch)?;
            v = v_new;
            newton += its;
            parts.combine(v, &mut p);
            let done = !model.holds_set() || {
                let f = st.source(v[0], v[1]);
                let ends = (film.p_top, film.p_bottom);
                !model.update_set(st, &p, &f, &gas, ends, &mut self.held)
            };
            if done {
                if self.tangent.is_some() {
                    let (_, d) = resp.eval(v, &mut scratch.0, &mut scratch.1);
                    let jac = motion.jacobian(d);
                    let fe = self.film_position_derivative(model, st, film, w, &p, &gas)?;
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
        let (mut p_load, mut flags) = (vec![0.0; n], vec![false; n]);
        model.load_field(&p, &gas, &self.held, &mut p_load, &mut flags);
        let mut solved = film.clone();
        (solved.de_top, solved.de_bottom) = (v[0], v[1]);
        let p_flow = model.flow_field(&p, &p_load, self.model.gumbel_flows);
        // The lower end's motion on the piston over the step took the gap's full
        // cross-section of oil into the band (out of it when the band shrinks).
        let moved = self.band_end_before.map_or(0.0, |z0| {
            loads::cross_section(film, st, film.band_end) * (film.band_end - z0)
        });
        let bore = loads::end_flows(&solved, st, p_flow);
        let flows = EndFlows::from_bore(film, st, bore, (0.0, moved), Some(s.dt));
        let outcome = Outcome {
            loads: w.apply(&p_load),
            flows,
            pressure: p_load,
            flags,
            oil: None,
        };
        Ok((v, outcome, newton, factorizations))
    }

    /// `∂[F_h, M_h, F_f, M_f]/∂(e_t, e_b)` of the step's film (and contact) at fixed
    /// velocities: two more solves with the step's factorisation (docs/theory.md,
    /// "Settling the orbit"). `p` is the linear (or held-set) field of the step's final
    /// set of held nodes.
    fn film_position_derivative(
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
        self.factor.solve_many(&mut cols)?;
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
    fn advance_tangent(&mut self, motion: &Motion, jac: &Matrix2<f64>, fe: [[f64; 4]; 2], dt: f64) {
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

    /// `jfo`: the mass-conserving film and the equations of motion solved together (one
    /// semismooth Newton, `jfo::Problem::solve`), the content carried from the last step
    /// (remapped when the band changed).
    #[allow(clippy::type_complexity)]
    fn film_jfo(
        &mut self,
        s: &StepInput,
        film: &FilmInput,
        st: &Stencil,
        w: &LoadWeights,
        motion: &Motion,
        mut v: [f64; 2],
    ) -> Result<([f64; 2], Outcome, usize, usize)> {
        let g = self.grid;
        let jfo = self.model.jfo;
        let p_cav = jfo
            .cavity_pressure_for(film.p_top, film.p_bottom)
            .map_err(|e| e.at(s.crank_angle))?;
        let mut content = match self.content.take() {
            Some(c) => c,
            None => Content::flooded(st, film),
        };
        // The oil before the step, on the band it lived on; the remap moves some across
        // the ends.
        let v_old = jfo::volume(g, film.radius, content.band_end, &content.m);
        let moved = jfo::remap(st, film, &mut content, &jfo);
        let mut lu = match self.lu.take() {
            Some(lu) => lu,
            None => BandLu::new(g)?,
        };
        let mut prob = Problem::new(st, film, p_cav, jfo.supply, Some(s.dt), &content.m);
        if let Some(last) = &content.pair {
            prob = prob.scaled_to(last);
        }
        let mut pair = prob.start(content.pair.as_ref(), content.previous.as_ref());
        let coupling = MotionCoupling {
            motion,
            scale: self.newton_scale(motion, w, film),
        };
        // The tangent of the mass-conserving step is not derived: drop it.
        self.tangent = None;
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
        let flags = prob.cavitated(&pair);
        let pressure = prob.pressure(&pair);
        content.m = m_new;
        content.previous = content.pair.replace(pair);
        self.content = Some(content);
        let outcome = Outcome {
            loads,
            flows,
            pressure,
            flags,
            oil: Some(OilBalance {
                volume: v_new,
                residual,
                violation: solved.violation,
            }),
        };
        Ok((v, outcome, solved.iterations, solved.iterations))
    }

    /// Residual scales of the equations of motion (force, moment over the length).
    fn newton_scale(&self, motion: &Motion, w: &LoadWeights, film: &FilmInput) -> [f64; 2] {
        let l = self.params.length;
        let ld = w.apply(&vec![film.p_top.max(film.p_bottom); w.force.len()]);
        let f = (motion.axial_force * motion.tan_beta).abs()
            + ld[2].abs() * motion.tan_beta.abs()
            + (film.p_top - film.p_bottom).abs() * film.radius * film.band_end
            + 1e-9;
        [f, f * l]
    }

    /// The residual at the converged velocities, the new state and the record.
    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        s: &StepInput,
        film: &FilmInput,
        st: &Stencil,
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
        let mut solved = film.clone();
        (solved.de_top, solved.de_bottom) = (v[0], v[1]);
        self.last = Some(LastFilm {
            input: solved,
            pressure: outcome.pressure,
        });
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
            min_film,
            min_film_z,
            cavitated_fraction: loads::flagged_fraction(st, &outcome.flags),
            newton_iterations,
            factorizations,
            residual: (r[0].abs() / peak).max(r[1].abs() / peak_m),
        })
    }

    /// Advances over all `inputs` in order; stops at the first failure.
    pub fn run(&mut self, inputs: &[StepInput]) -> Result<Vec<StepOutput>> {
        self.run_with(inputs, &solve::never)
    }

    /// As `run`, polling `interrupted` between steps.
    pub fn run_with(
        &mut self,
        inputs: &[StepInput],
        interrupted: &Interrupt<'_>,
    ) -> Result<Vec<StepOutput>> {
        let mut out = Vec::with_capacity(inputs.len());
        for s in inputs {
            if interrupted() {
                return Err(Error::Interrupted);
            }
            out.push(self.step(s)?);
        }
        Ok(out)
    }
}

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
//!
//! One file per concept: here the `Stepper` (state, inputs, one step, runs); `motion` (the
//! equations of motion), `superposed` (the held-set iteration and Newton on the velocities
//! of `none`/`gumbel`/`reynolds`), `mass_conserving` (the `jfo` step), `tangent` (the
//! tangent of the steps), `record` (the record of a step). The film's response to the
//! velocities is `cavitation::response`.

use super::bore_film::BoreFilm;
use super::piston::{Model, PistonParams, State, StepInput, StepOutput};
use crate::assemble::Stencil;
use crate::cavitation::jfo::{self, Content, Coupling, Problem};
use crate::cavitation::{self, Cavitation, Response, Scheme, Superposed};
use crate::contact::{Asperity, ContactLoads};
use crate::error::{all_finite, finite, invalid, positive, pressure, Error, Result, Value};
use crate::film::{FilmInput, Profile};
use crate::grid::Grid;
use crate::loads::{self, EndFlows, LoadWeights};
use crate::solve::{self, linear_parts_into, BandLu, Factor, Interrupt, LinearParts, Method};
use nalgebra::{Matrix2, Vector2};

mod bore;
mod mass_conserving;
mod motion;
mod record;
mod superposed;
mod tangent;
mod workspace;

use motion::{Motion, MotionCoupling};
use record::{OilBalance, Outcome};
use workspace::Workspace;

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
    /// The superposed models' factorisation (`None` for `jfo`, which has its band LU).
    factor: Option<Factor>,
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
    /// The piston's displacement in the last step, when the inputs give it.
    displacement_before: Option<f64>,
    /// The crown's position in the bore at the current state (m from its head end): the
    /// last step's displacement, TDC (0) before the first. Where the bore's profile is read.
    crown: f64,
    /// Whether to track the tangent of the steps, and the tangent since `set_state`.
    tracking: bool,
    tangent: Option<[[f64; 4]; 4]>,
    /// `jfo`: the tangent of the content (per half-ring node, the four columns of
    /// `tangent`; `None`: the start content's fractions held, set at the next step).
    content_tangent: Option<Vec<[f64; 4]>>,
    last: Option<LastFilm>,
    /// The step's buffers (made at the first step; `None` while a step holds them).
    workspace: Option<Workspace>,
    /// `jfo` with `oil.supply = "bore_film"`: the oil on the bore, updated once per
    /// accepted step (`None`: the ends are fed by `model.jfo.supply`).
    bore: Option<BoreFilm>,
    /// Cap on Newton (mask) iterations per step.
    pub max_newton: usize,
    /// Relative tolerance on the velocity update.
    pub tol: f64,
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
        // The mass-conserving film factorises its own band LU: no other factorisation.
        let factor = match model.cavitation.scheme() {
            Scheme::MassConserving => {
                crate::film_solver::mass_conserving_solver(method)?;
                None
            }
            Scheme::Superposed(_) => Some(Factor::new(grid, method)?),
        };
        Ok(Self {
            params,
            grid,
            model,
            profile: Profile::default(),
            asperity: None,
            factor,
            state: State::default(),
            held: vec![false; grid.half_nodes()],
            content: None,
            lu: None,
            band_end_before: None,
            displacement_before: None,
            crown: 0.0,
            tracking: false,
            tangent: None,
            content_tangent: None,
            last: None,
            workspace: None,
            bore: None,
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
        self.model.clone()
    }

    pub fn cavitation(&self) -> Cavitation {
        self.model.cavitation
    }

    /// The factorisation in use (`Banded` or `Direct`; `Banded` for `jfo`: its band LU).
    pub fn method(&self) -> Method {
        self.factor.as_ref().map_or(Method::Banded, Factor::method)
    }

    pub fn state(&self) -> State {
        self.state
    }

    /// Sets the skirt's profile and the bore's (default: straight and round; the bore's
    /// is read at each step's `displacement`, which it then needs).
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
    /// end pressures, the crown where the last step left it (the one place a `FilmInput`
    /// is built from the piston).
    fn film_at(&self, s: &State, band_end: f64) -> FilmInput {
        let pp = self.params;
        let mut profile = self.profile.clone();
        profile.crown = self.crown;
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
            profile,
        }
    }

    /// The `jfo` oil fractions (fills `m/h`) at the current positions (half-ring node
    /// field) and the band they live on; `None` before the first `jfo` step (the band is
    /// then flooded).
    pub fn content(&self) -> Option<(Vec<f64>, f64)> {
        let c = self.content.as_ref()?;
        let film = self.film_at(&self.state, c.band_end);
        let st = Stencil::new(self.grid, &film);
        Some((c.fractions(&st, &film), c.band_end))
    }

    /// Sets the `jfo` oil fractions (half-ring node field, in `[0, 1]`) on the band
    /// `band_end` at the current positions.
    pub fn set_content(&mut self, fill: &[f64], band_end: f64) -> Result<()> {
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
        self.content = Some(Content::from_fractions(&st, &film, fill)?);
        self.content_tangent = None;
        Ok(())
    }

    /// Floods the band again (fill 1) at the next step.
    pub fn reset_content(&mut self) {
        self.content = None;
        self.content_tangent = None;
    }

    /// Sets the state; the positions must leave a film on the whole piston. A `jfo`
    /// content keeps each node's oil fraction at the new positions.
    pub fn set_state(&mut self, s: State) -> Result<()> {
        finite("e_top", s.e_top)?;
        finite("e_bottom", s.e_bottom)?;
        finite("v_top", s.v_top)?;
        finite("v_bottom", s.v_bottom)?;
        // The gap C − e(z) cos θ + δ(z) + δ₂ cos 2θ over the whole piston: a barrel or an
        // edge relief gives the skirt's ends room beyond the clearance.
        let length = self.params.length;
        let (h_min, z) = self.film_at(&s, length).min_film();
        if h_min.is_nan() || h_min <= 0.0 {
            let (name, e) = if z < 0.5 * length {
                ("e_top", s.e_top)
            } else {
                ("e_bottom", s.e_bottom)
            };
            return Err(invalid(
                name,
                e,
                &format!(
                    "leaves no film at {z} m below the crown (h_min = {h_min} m): the \
                     positions must leave a gap on the whole piston"
                ),
            ));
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
        // The last film is forgotten; its pressure buffer goes back to the workspace.
        if let (Some(last), Some(ws)) = (self.last.take(), self.workspace.as_mut()) {
            ws.give_back(last.pressure);
        }
        self.tangent = self.tracking.then_some(IDENTITY4);
        self.content_tangent = None;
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
        if let Some(x) = s.displacement {
            finite("displacement", x)?;
        } else if !self.profile.bore.is_zero() {
            return Err(invalid(
                "displacement",
                Value::Shown("None".into()),
                "must be given with a bore profile (the film reads the bore where the piston is)",
            ));
        }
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
        // The bore is read at the step's end, with the speed and the band (a `jfo` content
        // made at the last crown position then carries the bore's sliding squeeze).
        if let Some(x) = s.displacement {
            film.profile.crown = x;
        }
        film.sliding_speed = s.sliding_speed;
        film.p_top = s.p_top;
        film.p_bottom = s.p_bottom;
        film.validate().map_err(|e| e.at(s.crank_angle))?;
        Ok(film)
    }

    /// Advances one crank step. A failed step leaves the stepper as it was (state, `jfo`
    /// content and bore film).
    pub fn step(&mut self, s: &StepInput) -> Result<StepOutput> {
        let before = self.content.clone();
        let bore = self.bore.clone();
        let out = self.try_step(s);
        if out.is_err() {
            self.content = before;
            self.bore = bore;
        }
        out
    }

    /// Sets the oil film on the bore (`jfo` only; `None`: the ends are fed by the model's
    /// `EndSupply`). Its grid's columns must be the half ring's.
    pub fn set_bore_film(&mut self, bore: Option<BoreFilm>) -> Result<()> {
        if let Some(b) = &bore {
            if self.model.cavitation.scheme() != Scheme::MassConserving {
                return Err(invalid(
                    "supply",
                    Value::Name("bore_film".into()),
                    "the oil film on the bore needs the mass-conserving film ('jfo')",
                ));
            }
            b.check(self.grid)?;
        }
        self.bore = bore;
        Ok(())
    }

    /// Where the piston was before the next step: the crown's displacement from TDC (m;
    /// `None`: unknown, the first step then sweeps with `U Δt`) and the band's lower end
    /// below the crown (m, capped at the piston's length as a step caps it). A run of
    /// steps otherwise starts from where the last step ended, also after a failed run.
    pub fn set_position(&mut self, displacement: Option<f64>, band_end: f64) -> Result<()> {
        if let Some(x) = displacement {
            finite("displacement", x)?;
        }
        positive("band_end", band_end)?;
        self.displacement_before = displacement;
        self.band_end_before = Some(band_end.min(self.params.length));
        if let Some(x) = displacement {
            self.crown = x;
        }
        Ok(())
    }

    /// The oil film on the bore, if the stepper carries one.
    pub fn bore_film(&self) -> Option<&BoreFilm> {
        self.bore.as_ref()
    }

    fn try_step(&mut self, s: &StepInput) -> Result<StepOutput> {
        self.check_input(s)?;
        let film = self.held_film(s)?;
        // The workspace leaves `self` for the step (its buffers are borrowed beside the
        // stepper's own fields) and comes back whatever the outcome.
        let mut ws = self
            .workspace
            .take()
            .unwrap_or_else(|| Workspace::new(self.grid));
        let out = self.step_in(s, &film, &mut ws);
        self.workspace = Some(ws);
        out
    }

    /// One step of the held film `film`, with the buffers of `ws`.
    fn step_in(
        &mut self,
        s: &StepInput,
        film: &FilmInput,
        ws: &mut Workspace,
    ) -> Result<StepOutput> {
        ws.st.rebuild(film);
        ws.w.rebuild(&ws.st, film);
        let st = &ws.st;
        all_finite("the film equation's coefficients", &st.diag)
            .map_err(|e| e.at(s.crank_angle))?;
        // Contact at the held positions: constants of the step.
        let contact = self.asperity.map(|a| a.loads(film, st)).unwrap_or_default();
        let motion = Motion::new(
            &self.params,
            &self.model,
            &self.state,
            s,
            contact.as_array(),
        );
        let v0 = [self.state.v_top, self.state.v_bottom];
        let (v, outcome, newton, factorizations) = match self.model.cavitation.scheme() {
            Scheme::MassConserving => self.film_jfo(s, film, st, &ws.w, &motion, v0)?,
            Scheme::Superposed(model) => self.film_superposed(model, s, film, ws, &motion, v0)?,
        };
        all_finite("the piston velocity", &v).map_err(|e| e.at(s.crank_angle))?;
        self.record(
            s,
            film,
            ws,
            &motion,
            &contact,
            outcome,
            v,
            newton,
            factorizations,
        )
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

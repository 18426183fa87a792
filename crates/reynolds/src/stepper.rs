//! The secondary-dynamics stepper (DESIGN §6–7).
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

use crate::assemble::Stencil;
use crate::cavitation::{gas_line, Cavitation};
use crate::error::{finite, invalid, positive, Error, Result};
use crate::film::FilmInput;
use crate::grid::Grid;
use crate::loads;
use crate::solve::{rhs, scatter, Factor};

/// The piston: mass, inertia, geometry, clearance and oil. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PistonParams {
    /// Piston mass `m` (kg).
    pub mass: f64,
    /// Moment of inertia about the wrist pin (kg·m²), about the axis normal to the rod plane.
    pub inertia_pin: f64,
    /// Radius `R` (m).
    pub radius: f64,
    /// Length `L` (m).
    pub length: f64,
    /// Wrist pin below the crown (m).
    pub pin_z: f64,
    /// Centre of mass below the crown (m), on the axis.
    pub cg_z: f64,
    /// Radial clearance `C` (m).
    pub clearance: f64,
    /// Oil viscosity `μ` (Pa·s).
    pub viscosity: f64,
}

impl PistonParams {
    pub fn validate(&self) -> Result<()> {
        positive("mass", self.mass)?;
        positive("inertia_pin", self.inertia_pin)?;
        positive("radius", self.radius)?;
        positive("length", self.length)?;
        positive("clearance", self.clearance)?;
        positive("viscosity", self.viscosity)?;
        for (name, z) in [("pin_z", self.pin_z), ("cg_z", self.cg_z)] {
            finite(name, z)?;
            if !(0.0..=self.length).contains(&z) {
                return Err(invalid(
                    name,
                    z,
                    &format!("must lie on the piston, in [0, {}]", self.length),
                ));
            }
        }
        if self.inertia_cg() <= 0.0 {
            return Err(invalid(
                "inertia_pin",
                self.inertia_pin,
                "must exceed m·(cg_z − pin_z)² (the inertia about the centre of mass must be > 0)",
            ));
        }
        Ok(())
    }

    /// Inertia about the centre of mass, `I_g = I_pin − m (z_g − z_pin)²` (kg·m²).
    pub fn inertia_cg(&self) -> f64 {
        self.inertia_pin - self.mass * (self.cg_z - self.pin_z).powi(2)
    }
}

/// What drives one crank step, all evaluated at the end of the step. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInput {
    /// Crank angle at the end of the step (rad), for reports.
    pub crank_angle: f64,
    /// Time step (s).
    pub dt: f64,
    /// Axial piston speed relative to the bore (m/s), `+z`.
    pub sliding_speed: f64,
    /// Lower end of the wetted band (m).
    pub band_end: f64,
    /// Cylinder pressure at the crown (Pa, absolute).
    pub p_top: f64,
    /// Crankcase pressure at the band's lower end (Pa, absolute).
    pub p_bottom: f64,
    /// `F_gas − m a` (N): net gas force on the piston minus its axial inertia force, `+z`.
    pub axial_force: f64,
    /// `tan β` of the rod; the rod's lateral force is `T_x = −(F_gas + F_f − m a) tan β`.
    pub tan_beta: f64,
}

/// Everything recorded at the end of one step. SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutput {
    pub e_top: f64,
    pub e_bottom: f64,
    pub v_top: f64,
    pub v_bottom: f64,
    /// Film force and moment about the pin (N, N·m).
    pub force: f64,
    pub moment: f64,
    /// Friction force (N, `+z`) and its moment about the pin (N·m).
    pub friction_force: f64,
    pub friction_moment: f64,
    /// Lateral rod force on the piston `T_x` (N).
    pub side_force: f64,
    /// Flows relative to the bore at the crown and the band's end (m³/s, `+z`).
    pub flow_top: f64,
    pub flow_bottom: f64,
    /// Minimum film over the band at the new position (m) and where (m below the crown).
    pub min_film: f64,
    pub min_film_z: f64,
    pub cavitated_fraction: f64,
    pub newton_iterations: usize,
    pub factorizations: usize,
    /// Largest equation-of-motion residual relative to the peak load of the step.
    pub residual: f64,
}

/// Pressure-linear load functionals of one film: `load = Σ w_k p_k + constant`.
struct LoadWeights {
    force: Vec<f64>,
    moment: Vec<f64>,
    friction: Vec<f64>,
    friction_moment: Vec<f64>,
    friction0: f64,
    friction_moment0: f64,
}

impl LoadWeights {
    /// Same quadrature as `loads::integrate` (a test holds them together).
    fn new(st: &Stencil, input: &FilmInput) -> Self {
        let g = st.grid;
        let nz = g.n_z;
        let n = g.half_nodes();
        let (r, dth, dz) = (input.radius, g.dtheta(), st.dz);
        let mu_u = input.viscosity * input.sliding_speed;
        let mut w = Self {
            force: vec![0.0; n],
            moment: vec![0.0; n],
            friction: vec![0.0; n],
            friction_moment: vec![0.0; n],
            friction0: 0.0,
            friction_moment0: 0.0,
        };
        for i in 0..g.n_half() {
            let cos = st.cos[i];
            let ring = g.ring_weight(i) * r * dth;
            let h_face =
                |j: usize| input.clearance - input.eccentricity((j as f64 + 0.5) * dz) * cos;
            for j in 0..nz {
                let k = g.node(i, j);
                let wz = if j == 0 || j == nz - 1 { 0.5 * dz } else { dz };
                let z = j as f64 * dz;
                w.force[k] = -cos * ring * wz;
                w.moment[k] = w.force[k] * (z - input.pin_z);
                // τ_p = −(h/2) ∂p/∂z on the faces j±½, summed with weight Δz.
                let mut f = 0.0;
                if j + 1 < nz {
                    f += 0.5 * h_face(j);
                }
                if j > 0 {
                    f -= 0.5 * h_face(j - 1);
                }
                w.friction[k] = ring * f;
                w.friction_moment[k] = -r * cos * ring * f;
            }
            for j in 0..nz - 1 {
                let tau0 = -mu_u / h_face(j);
                w.friction0 += ring * dz * tau0;
                w.friction_moment0 -= r * cos * ring * dz * tau0;
            }
        }
        w
    }
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Film loads `[F_h, M_h, F_f, M_f]` of a pressure field.
fn apply(w: &LoadWeights, p: &[f64]) -> [f64; 4] {
    [
        dot(&w.force, p),
        dot(&w.moment, p),
        dot(&w.friction, p) + w.friction0,
        dot(&w.friction_moment, p) + w.friction_moment0,
    ]
}

/// The piston state: positions (m) and velocities (m/s) at the crown and the skirt bottom.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    pub e_top: f64,
    pub e_bottom: f64,
    pub v_top: f64,
    pub v_bottom: f64,
}

/// Advances the piston over crank steps.
#[derive(Debug)]
pub struct Stepper {
    params: PistonParams,
    grid: Grid,
    cavitation: Cavitation,
    factor: Factor,
    state: State,
    /// Held nodes of the `reynolds` model, carried from step to step.
    held: Vec<bool>,
    /// Cap on Newton (mask) iterations per step.
    pub max_newton: usize,
    /// Relative tolerance on the velocity update.
    pub tol: f64,
}

impl Stepper {
    /// A stepper with the band Cholesky film solver.
    pub fn new(params: PistonParams, grid: Grid, cavitation: Cavitation) -> Result<Self> {
        Self::with_solver(params, grid, cavitation, true)
    }

    /// A stepper with the band (`banded = true`) or the sparse (faer) factorisation.
    pub fn with_solver(
        params: PistonParams,
        grid: Grid,
        cavitation: Cavitation,
        banded: bool,
    ) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            params,
            grid,
            cavitation,
            factor: Factor::new(grid, banded)?,
            state: State::default(),
            held: vec![false; grid.half_nodes()],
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

    pub fn cavitation(&self) -> Cavitation {
        self.cavitation
    }

    pub fn state(&self) -> State {
        self.state
    }

    /// Sets the state; the positions must leave a film on the whole piston.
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
        self.state = s;
        self.held.iter_mut().for_each(|h| *h = false);
        Ok(())
    }

    fn check_input(&self, s: &StepInput) -> Result<()> {
        finite("crank_angle", s.crank_angle)?;
        positive("dt", s.dt)?;
        finite("sliding_speed", s.sliding_speed)?;
        positive("band_end", s.band_end)?;
        finite("p_top", s.p_top)?;
        finite("p_bottom", s.p_bottom)?;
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

    /// Advances one crank step.
    pub fn step(&mut self, s: &StepInput) -> Result<StepOutput> {
        self.check_input(s)?;
        let pp = self.params;
        let st0 = self.state;
        let film = FilmInput {
            radius: pp.radius,
            clearance: pp.clearance,
            viscosity: pp.viscosity,
            piston_length: pp.length,
            band_end: s.band_end.min(pp.length),
            pin_z: pp.pin_z,
            e_top: st0.e_top,
            e_bottom: st0.e_bottom,
            de_top: 0.0,
            de_bottom: 0.0,
            sliding_speed: s.sliding_speed,
            p_top: s.p_top,
            p_bottom: s.p_bottom,
        };
        film.validate().map_err(|e| match e {
            Error::Contact { h_min, z, .. } => Error::WallContact {
                crank_angle: s.crank_angle,
                h_min,
                z,
            },
            other => other,
        })?;
        let g = self.grid;
        let st = Stencil::new(g, &film);
        let w = LoadWeights::new(&st, &film);
        let gas = gas_line(&st, &film);
        let reynolds = self.cavitation == Cavitation::Reynolds;
        if !reynolds {
            self.held.iter_mut().for_each(|h| *h = false);
        }
        let zeros = vec![0.0; g.half_nodes()];

        // Equations of motion in the generalised coordinates (e_t, e_b).
        let l = pp.length;
        let (sg, dt) = (pp.cg_z / l, s.dt);
        let m = pp.mass;
        let ig = pp.inertia_cg();
        let arm = pp.cg_z - pp.pin_z;
        // Mass-matrix rows acting on the accelerations (a_t, a_b).
        let m1 = [m * (1.0 - sg), m * sg];
        let m2 = [-ig / l + m * arm * (1.0 - sg), ig / l + m * arm * sg];
        let residual = |v: [f64; 2], ld: [f64; 4]| -> [f64; 2] {
            let a = [(v[0] - st0.v_top) / dt, (v[1] - st0.v_bottom) / dt];
            let tx = -(s.axial_force + ld[2]) * s.tan_beta;
            [
                m1[0] * a[0] + m1[1] * a[1] - tx - ld[0],
                m2[0] * a[0] + m2[1] * a[1] - ld[1] - ld[3],
            ]
        };

        let mut v = [st0.v_top, st0.v_bottom];
        let mut newton = 0;
        let mut factorizations = 0;
        let mut p = vec![0.0; g.half_nodes()];
        let mut pe = vec![0.0; g.half_nodes()];
        loop {
            // Film solves for the current set of held nodes.
            let any_held = self.held.iter().any(|&h| h);
            let held = any_held.then_some(self.held.as_slice());
            self.factor.factorize(&st, held)?;
            factorizations += 1;
            let mut cols = vec![
                rhs(
                    &st,
                    &st.src_couette,
                    film.p_top,
                    film.p_bottom,
                    held.map(|h| (h, gas.as_slice())),
                ),
                rhs(
                    &st,
                    &st.src_top,
                    0.0,
                    0.0,
                    held.map(|h| (h, zeros.as_slice())),
                ),
                rhs(
                    &st,
                    &st.src_bottom,
                    0.0,
                    0.0,
                    held.map(|h| (h, zeros.as_slice())),
                ),
            ];
            self.factor.solve_many(&mut cols)?;
            let base = scatter(g, &cols[0], film.p_top, film.p_bottom);
            let top = scatter(g, &cols[1], 0.0, 0.0);
            let bottom = scatter(g, &cols[2], 0.0, 0.0);
            let wt = [
                dot(&w.force, &top),
                dot(&w.moment, &top),
                dot(&w.friction, &top),
                dot(&w.friction_moment, &top),
            ];
            let wb = [
                dot(&w.force, &bottom),
                dot(&w.moment, &bottom),
                dot(&w.friction, &bottom),
                dot(&w.friction_moment, &bottom),
            ];

            // Newton on v with a backtracking line search (for `gumbel` the residual is
            // piecewise linear in v, and a plain semi-smooth Newton can cycle between masks).
            let gumbel = self.cavitation == Cavitation::Gumbel;
            let eval = |v: [f64; 2], p: &mut [f64], pe: &mut [f64]| -> ([f64; 2], [[f64; 2]; 2]) {
                for k in 0..p.len() {
                    p[k] = base[k] + v[0] * top[k] + v[1] * bottom[k];
                }
                let (mut jt, mut jb) = (wt, wb);
                let ld = if gumbel {
                    for k in 0..p.len() {
                        if p[k] < gas[k] {
                            pe[k] = gas[k];
                            // Clamped nodes do not respond to v.
                            let (t, b) = (top[k], bottom[k]);
                            let wk = [w.force[k], w.moment[k], w.friction[k], w.friction_moment[k]];
                            for q in 0..4 {
                                jt[q] -= wk[q] * t;
                                jb[q] -= wk[q] * b;
                            }
                        } else {
                            pe[k] = p[k];
                        }
                    }
                    apply(&w, pe)
                } else {
                    apply(&w, p)
                };
                let r = residual(v, ld);
                // Jacobian of the residual: mass terms, rod force through F_f, film loads.
                let jac = [
                    [
                        m1[0] / dt + s.tan_beta * jt[2] - jt[0],
                        m1[1] / dt + s.tan_beta * jb[2] - jb[0],
                    ],
                    [m2[0] / dt - jt[1] - jt[3], m2[1] / dt - jb[1] - jb[3]],
                ];
                (r, jac)
            };
            // Residual norm: the moment equation is scaled by the piston length.
            let norm = |r: [f64; 2]| r[0].abs().max(r[1].abs() / l);
            // Velocity scale for the update test; residual scale for a direct hit.
            let vs_floor = pp.clearance / dt * 1e-6;
            let ld_base = apply(&w, &base);
            let rscale = (s.axial_force * s.tan_beta).abs()
                + ld_base[0].abs()
                + (ld_base[1].abs() + ld_base[3].abs()) / l
                + 1e-9;
            let mut converged = false;
            let (mut r, mut jac) = eval(v, &mut p, &mut pe);
            for _ in 0..self.max_newton {
                newton += 1;
                // A residual at round-off of the forces in play is a solution.
                let jmax = jac[0][0].abs().max(jac[1][1].abs()).max(jac[0][1].abs());
                let vs = v[0].abs().max(v[1].abs()).max(vs_floor);
                if norm(r) <= 1e-13 * (rscale + jmax * vs) {
                    converged = true;
                    break;
                }
                let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
                if !(det.is_finite() && det != 0.0) {
                    break;
                }
                let dv = [
                    (jac[1][1] * r[0] - jac[0][1] * r[1]) / det,
                    (-jac[1][0] * r[0] + jac[0][0] * r[1]) / det,
                ];
                // The full Newton correction is negligible: converged (this also ends the
                // iteration when the residual is at round-off and cannot decrease further).
                if dv[0].abs().max(dv[1].abs()) <= self.tol * vs {
                    converged = true;
                    break;
                }
                let r0 = norm(r);
                let mut lambda = 1.0;
                let mut trial;
                loop {
                    let vt = [v[0] - lambda * dv[0], v[1] - lambda * dv[1]];
                    trial = (vt, eval(vt, &mut p, &mut pe));
                    if norm(trial.1 .0) <= (1.0 - 1e-4 * lambda) * r0 || lambda < 1e-6 {
                        break;
                    }
                    lambda *= 0.5;
                }
                v = trial.0;
                (r, jac) = trial.1;
                let vs = v[0].abs().max(v[1].abs()).max(vs_floor);
                if lambda == 1.0 && dv[0].abs().max(dv[1].abs()) <= self.tol * vs {
                    converged = true;
                    break;
                }
            }
            if !converged {
                return Err(Error::NewtonFailed {
                    crank_angle: s.crank_angle,
                    iterations: newton,
                    residual: norm(r),
                });
            }
            // Final field at the converged v.
            for k in 0..p.len() {
                p[k] = base[k] + v[0] * top[k] + v[1] * bottom[k];
            }
            if !reynolds {
                break;
            }
            // Complementarity at the new v: update the held set, repeat if it changed.
            let f = st.source(v[0], v[1]);
            let pscale = p
                .iter()
                .fold(film.p_top.abs().max(film.p_bottom.abs()), |a, &x| {
                    a.max(x.abs())
                });
            let tol = 1e-10 * pscale;
            let mut changed = false;
            for i in 0..g.n_half() {
                for j in 1..g.n_z - 1 {
                    let k = g.node(i, j);
                    let now = if self.held[k] {
                        st.apply(&p, i, j) - f[k] > -tol * st.diagonal(i, j)
                    } else {
                        p[k] < gas[k] - tol
                    };
                    if now != self.held[k] {
                        self.held[k] = now;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
            if factorizations >= self.max_newton {
                return Err(Error::NewtonFailed {
                    crank_angle: s.crank_angle,
                    iterations: newton,
                    residual: f64::NAN,
                });
            }
        }

        // Loads, flows and residual at the converged velocities.
        let (p_load, flags): (Vec<f64>, Vec<bool>) = match self.cavitation {
            Cavitation::None => (p.clone(), vec![false; p.len()]),
            Cavitation::Gumbel => {
                let fl: Vec<bool> = p.iter().zip(&gas).map(|(a, b)| a < b).collect();
                (p.iter().zip(&gas).map(|(a, b)| a.max(*b)).collect(), fl)
            }
            Cavitation::Reynolds => (
                p.iter().zip(&gas).map(|(a, b)| a.max(*b)).collect(),
                self.held.clone(),
            ),
        };
        let ld = apply(&w, &p_load);
        let r = residual(v, ld);
        let mut flow_input = film;
        flow_input.de_top = v[0];
        flow_input.de_bottom = v[1];
        let full = loads::integrate(&flow_input, &st, &p_load, &p);
        let tx = -(s.axial_force + ld[2]) * s.tan_beta;
        let peak = tx.abs().max(ld[0].abs()).max(f64::MIN_POSITIVE);
        let peak_m = ld[1].abs().max(ld[3].abs()).max(f64::MIN_POSITIVE);

        let new = State {
            e_top: st0.e_top + v[0] * dt,
            e_bottom: st0.e_bottom + v[1] * dt,
            v_top: v[0],
            v_bottom: v[1],
        };
        self.state = new;
        let mut after = film;
        after.e_top = new.e_top;
        after.e_bottom = new.e_bottom;
        let (min_film, min_film_z) = after.min_film();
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
            flow_top: full.flow_top,
            flow_bottom: full.flow_bottom,
            min_film,
            min_film_z,
            cavitated_fraction: loads::flagged_fraction(&st, &flags),
            newton_iterations: newton,
            factorizations,
            residual: (r[0].abs() / peak).max(r[1].abs() / peak_m),
        })
    }

    /// Advances over all `inputs` in order; stops at the first failure.
    pub fn run(&mut self, inputs: &[StepInput]) -> Result<Vec<StepOutput>> {
        inputs.iter().map(|s| self.step(s)).collect()
    }
}

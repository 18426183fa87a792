//! The semismooth Newton of the mass-conserving film: the complementarity functions, the
//! active-set steps and the Fischer–Burmeister fallback, coupled to the equations of motion.

use super::problem::{Pair, Problem};
use crate::error::{Error, Result};
use crate::loads::LoadWeights;
use crate::solve::BandLu;

/// The equations of motion a step couples to the film (the stepper's), linear in the new
/// velocities and the loads.
pub trait Coupling {
    /// Residual of the two equations at velocities `v` (m/s) for film loads
    /// `[F_h, M_h, F_f, M_f]` (N, N·m).
    fn residual(&self, v: [f64; 2], loads: [f64; 4]) -> [f64; 2];
    /// `∂residual/∂v` with the loads held.
    fn d_velocity(&self) -> [[f64; 2]; 2];
    /// `∂residual/∂loads`.
    fn d_loads(&self) -> [[f64; 4]; 2];
    /// Scale of each residual for the convergence test.
    fn scale(&self) -> [f64; 2];
}

/// The complementarity function of a Newton iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ncp {
    /// `min(P̂, r̂)`: each step solves the balance exactly for one split into full and
    /// cavitated nodes (the primal–dual active-set method); fast, can cycle.
    Min,
    /// Fischer–Burmeister `P̂ + r̂ − √(P̂² + r̂²)` with a line search (Woloszynski et al.,
    /// Tribol. Lett. 58, 2015): robust where the active-set steps cycle.
    FischerBurmeister,
}

/// Outcome of a mass-conserving solve.
#[derive(Debug, Clone)]
pub struct Solved {
    /// Factorisations used.
    pub iterations: usize,
    /// Largest complementarity violation left (`max(−P̂, −r̂)`, scaled): 0 when exact.
    pub violation: f64,
    /// Whether the Fischer–Burmeister iteration was needed.
    pub fallback: bool,
    /// The split (`true`: cavitated, `P̂` eliminated) whose active-set system the band LU
    /// holds factorised and the returned state solves exactly (`None` when the solve took
    /// no step): `Problem::linearise` reuses that factorisation.
    pub split: Option<Vec<bool>>,
    /// With `split` and a coupling: that system's solves of the velocity columns and its
    /// Schur complement, reused by `Problem::linearise`.
    pub velocity_columns: Option<VelocityColumns>,
}

/// What a coupled active-set step leaves for the linearisation at its split: the solves
/// of the velocity columns `S⁻¹ ∂G/∂v` (unknown numbering), the loads' dependence on the
/// kept unknowns `E_y` and the Schur complement `E_v − E_y S⁻¹ G_v` of the equations of
/// motion.
#[derive(Debug, Clone)]
pub struct VelocityColumns {
    pub columns: [Vec<f64>; 2],
    pub(super) e_y: Vec<[f64; 2]>,
    pub(super) schur: [[f64; 2]; 2],
}

impl Problem<'_> {
    /// Complementarity function values and derivatives `(φ, D_P̂, D_r̂)` at node `k`.
    #[inline]
    fn ncp(&self, ncp: Ncp, pair: &Pair, k: usize) -> (f64, f64, f64) {
        let (a, b) = (pair.p[k] / self.p_ref, pair.r[k] / self.r_ref);
        match ncp {
            Ncp::Min => {
                if a <= b {
                    (a, 1.0, 0.0)
                } else {
                    (b, 0.0, 1.0)
                }
            }
            Ncp::FischerBurmeister => {
                let s = a.hypot(b);
                if s == 0.0 {
                    let d = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
                    (0.0, d, d)
                } else {
                    (a + b - s, 1.0 - a / s, 1.0 - b / s)
                }
            }
        }
    }

    /// Active-set steps before the Fischer–Burmeister fallback.
    pub const MIN_STEPS: usize = 12;
    /// Complementarity violation (scaled: of the pressure scale, of the clearance) accepted
    /// after an active-set step rather than another factorisation.
    pub const ACCEPT: f64 = 1e-6;
    /// Complementarity violation accepted when the Fischer–Burmeister merit stalls at
    /// round-off (scaled: of the pressure scale, of the clearance); the balance still holds
    /// exactly, so no oil is lost.
    pub const STALL_TOLERANCE: f64 = 1e-6;
    /// Returns to active-set steps after a stalled Fischer–Burmeister iteration.
    pub const RESTARTS: usize = 4;

    /// Largest violation of `P >= 0`, `r >= 0` (scaled).
    pub fn violation(&self, pair: &Pair) -> f64 {
        let g = self.grid();
        let mut worst: f64 = 0.0;
        for k in 0..g.half_nodes() {
            if self.is_interior(k % g.n_z) {
                worst = worst
                    .max(-pair.p[k] / self.p_ref)
                    .max(-pair.r[k] / self.r_ref);
            }
        }
        worst
    }

    /// Solves the problem: semismooth Newton on the balance, the complementarity of every
    /// node and, with `coupling`, the equations of motion in the velocities `v` (held
    /// otherwise). Active-set steps (`Ncp::Min`) first; if they cycle, Fischer–Burmeister
    /// with a line search, then one active-set step that makes the balance exact again.
    /// When that step still leaves a violation above `STALL_TOLERANCE` (on fine grids the
    /// Fischer–Burmeister iteration can crawl at the degenerate nodes of a cavity's edges),
    /// the active-set steps resume from it, at most `RESTARTS` times. A non-finite iterate
    /// is `Error::NonFiniteIterate` at once; a failure reports the iterations it took and
    /// the residual it left.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &self,
        lu: &mut BandLu,
        w: &LoadWeights,
        pair: &mut Pair,
        v: &mut [f64; 2],
        coupling: Option<&dyn Coupling>,
        max_iter: usize,
        interrupted: &crate::solve::Interrupt<'_>,
    ) -> Result<Solved> {
        let g = self.grid();
        let mut seen = Seen::default();
        let mut ncp = Ncp::Min;
        let mut fallback = false;
        let (mut crawl, mut last_fb) = (0_usize, f64::INFINITY);
        // Active-set steps since the last switch to them, restarts after a stalled
        // Fischer–Burmeister iteration, and the residual left when giving up.
        let (mut min_steps, mut restarts, mut left) = (0_usize, 0_usize, f64::NAN);
        let mut iterations = max_iter;
        // The split of the last active-set step taken (what `lu` holds factorised).
        let mut split: Option<Vec<bool>> = None;
        let mut columns: Option<VelocityColumns> = None;
        for it in 1..=max_iter {
            if interrupted() {
                return Err(Error::Interrupted);
            }
            let merit = self.merit(w, pair, *v, coupling, ncp);
            // A non-finite iterate is a defect of the iteration (a singular or overflowing
            // step), never a state to iterate on: say where, not "did not converge".
            if !merit.value.is_finite() {
                return Err(Error::NonFiniteIterate {
                    method: "the mass-conserving cavitation split",
                    what: if pair.p.iter().chain(&pair.r).all(|x| x.is_finite()) {
                        "the residual of the balance or the equations of motion"
                    } else {
                        "the pressure or void of a Newton step"
                    },
                    iteration: it,
                    crank_angle: None,
                });
            }
            left = merit.balance.max(merit.complementarity);

            // After an active-set step the balance holds to round-off; a kept unknown that
            // came out barely negative (a cavity edge reaching a node within the step) is
            // accepted up to ACCEPT rather than paid for with another factorisation.
            let edge = ncp == Ncp::Min && min_steps > 0 && merit.balance <= 1e-11;
            if ncp == Ncp::Min
                && (merit.converged || (edge && merit.complementarity <= Self::ACCEPT))
            {
                return Ok(Solved {
                    iterations: it - 1,
                    violation: self.violation(pair).max(0.0),
                    fallback,
                    split,
                    velocity_columns: columns,
                });
            }
            if ncp == Ncp::FischerBurmeister && merit.converged {
                // Back to an exact split: one active-set step from the Fischer–Burmeister
                // solution (the balance then holds to round-off).
                let step = self.newton_step(lu, w, pair, *v, coupling, Ncp::Min, Some(merit.at))?;
                step.apply(pair, v, 1.0);
                return Ok(Solved {
                    iterations: it,
                    violation: self.violation(pair).max(0.0),
                    fallback,
                    split: Some(step.split),
                    velocity_columns: step.velocity,
                });
            }
            let step = self.newton_step(lu, w, pair, *v, coupling, ncp, Some(merit.at))?;
            match ncp {
                Ncp::Min => {
                    step.apply(pair, v, 1.0);
                    split = Some(step.split);
                    columns = step.velocity;
                    min_steps += 1;
                    let visited: Vec<bool> = (0..g.half_nodes())
                        .map(|k| pair.p[k] / self.p_ref <= pair.r[k] / self.r_ref)
                        .collect();
                    // A cycle, or a front that moves a cell per step: Fischer–Burmeister.
                    if seen.repeats(&visited) || min_steps >= Self::MIN_STEPS {
                        ncp = Ncp::FischerBurmeister;
                        fallback = true;
                        (crawl, last_fb) = (0, f64::INFINITY);
                    }
                }
                Ncp::FischerBurmeister => {
                    (split, columns) = (None, None);
                    // Armijo backtracking on the merit; when no step decreases it, or three
                    // steps in a row take off less than a tenth each (a crawl at the
                    // round-off of the balance), finish with the exact split step.
                    let mut lambda = 1.0;
                    let mut stalled = false;
                    crawl = if merit.value > 0.9 * last_fb {
                        crawl + 1
                    } else {
                        0
                    };
                    last_fb = merit.value;
                    if crawl >= 3 {
                        stalled = true;
                    }
                    while !stalled {
                        let (mut tp, mut tv) = (pair.clone(), *v);
                        step.apply(&mut tp, &mut tv, lambda);
                        let m = self.merit(w, &tp, tv, coupling, ncp).value;
                        if m <= (1.0 - 1e-4 * lambda) * merit.value {
                            (*pair, *v) = (tp, tv);
                            break;
                        }
                        if lambda < 1e-6 {
                            stalled = true;
                            break;
                        }
                        lambda *= 0.5;
                    }
                    if stalled {
                        let polish = self.newton_step(lu, w, pair, *v, coupling, Ncp::Min, None)?;
                        polish.apply(pair, v, 1.0);
                        split = Some(polish.split);
                        columns = polish.velocity;
                        let violation = self.violation(pair).max(0.0);
                        if violation <= Self::STALL_TOLERANCE {
                            return Ok(Solved {
                                iterations: it + 1,
                                violation,
                                fallback,
                                split,
                                velocity_columns: columns,
                            });
                        }
                        if restarts >= Self::RESTARTS {
                            (left, iterations) = (violation, it + 1);
                            break;
                        }
                        // The stall left a split close to the solution but a few nodes off
                        // (on fine grids the degenerate nodes at a cavity's edges slow the
                        // Fischer–Burmeister iteration to a crawl): active-set steps again
                        // from the polished state.
                        restarts += 1;
                        ncp = Ncp::Min;
                        seen = Seen::default();
                        min_steps = 1;
                    }
                }
            }
        }
        Err(Error::Convergence {
            method: "the mass-conserving cavitation split",
            iterations,
            residual: left,
            crank_angle: None,
        })
    }

    /// Merit of the system at a state: squared scaled residuals, and whether it is solved.
    fn merit(
        &self,
        w: &LoadWeights,
        pair: &Pair,
        v: [f64; 2],
        coupling: Option<&dyn Coupling>,
        ncp: Ncp,
    ) -> Merit {
        let g = self.grid();
        let res = self.residual(pair, v);
        let mut loads = None;
        let (mut value, mut balance, mut complementarity) = (0.0, 0.0_f64, 0.0_f64);
        for i in 0..g.n_half() {
            for j in 1..g.n_z - 1 {
                let x = res[g.unknown(i, j)] / self.row_scale(i, j);
                value += x * x;
                balance = balance.max(x.abs());
                let (phi, _, _) = self.ncp(ncp, pair, g.node(i, j));
                value += phi * phi;
                complementarity = complementarity.max(phi.abs());
            }
        }
        if let Some(c) = coupling {
            let ld = self.loads(w, pair);
            loads = Some(ld);
            let e = c.residual(v, ld);
            let s = c.scale();
            // The film's own loads and a floor at the round-off of the load integrals: the
            // lateral loads are small differences of the absolute pressure's force on the
            // band (at the dead centres the rod's force vanishes and the film's loads are
            // a few 1e-4 N against ~1e2 N of uniform pressure, whose cancellation leaves
            // ~1e-14 N); 1e-4 of that force puts the 1e-11 test at ten round-offs.
            let p_abs = pair
                .p
                .iter()
                .fold(self.input.p_top.max(self.input.p_bottom), |a, &x| {
                    a.max((self.p_cav + x).abs())
                });
            let ring = 2.0 * std::f64::consts::PI * self.input.radius * self.input.band_end;
            let floor = (1e-4 * p_abs * ring).max(1e-9 * self.p_ref * ring);
            let l = self.input.piston_length;
            let scale = [
                s[0].max(ld[0].abs()).max(floor),
                s[1].max(ld[1].abs()).max(ld[3].abs()).max(floor * l),
            ];
            for q in 0..2 {
                let x = e[q] / scale[q];
                value += x * x;
                balance = balance.max(x.abs());
            }
        }
        Merit {
            at: Evaluated {
                residual: res,
                loads,
            },
            value,
            balance,
            complementarity,
            converged: balance.max(complementarity) <= 1e-11,
        }
    }

    /// The Newton step of `ncp` at a state: per node the unknown with the larger derivative
    /// of the complementarity function is eliminated, the other kept; the balance of the
    /// kept unknowns is a band system (5-point pattern), the velocities a 2×2 Schur step.
    /// `at`: the residual and loads at this state when the caller has them (`merit`).
    #[allow(clippy::too_many_arguments)]
    fn newton_step(
        &self,
        lu: &mut BandLu,
        w: &LoadWeights,
        pair: &Pair,
        v: [f64; 2],
        coupling: Option<&dyn Coupling>,
        ncp: Ncp,
        at: Option<Evaluated>,
    ) -> Result<Step> {
        let g = self.grid();
        let n = g.n_unknowns();
        let (mut rhs, loads) = match at {
            Some(Evaluated { residual, loads }) => (residual, loads),
            None => (self.residual(pair, v), None),
        };
        rhs.iter_mut().for_each(|x| *x = -*x);
        // Per node: eliminate (0: P̂, 1: r̂), the ratio D_keep/D_elim, and −φ/D_elim.
        let mut plan = vec![(0u8, 0.0, 0.0); g.half_nodes()];
        let mut split = vec![false; g.half_nodes()];
        let mut e_y = vec![[0.0; 2]; n];
        let mut e_rhs = [0.0; 2];
        let lmap = coupling.map(|c| c.d_loads());
        lu.clear();
        for i in 0..g.n_half() {
            for j in 1..g.n_z - 1 {
                let k = g.node(i, j);
                let u = g.unknown(i, j);
                let (phi, dp, dr) = self.ncp(ncp, pair, k);
                let (elim, d_elim, d_keep) = if dp >= dr { (0, dp, dr) } else { (1, dr, dp) };
                split[k] = elim == 0;
                let ratio = d_keep / d_elim;
                let shift = -phi / d_elim;
                plan[k] = (elim, ratio, shift);
                // Column of the kept unknown minus ratio × that of the eliminated one; the
                // eliminated unknown's shift moves to the right-hand side.
                self.col(1 - elim, i, j, &mut |row, x| lu.add(row, u, x));
                self.col(elim, i, j, &mut |row, x| {
                    lu.add(row, u, -ratio * x);
                    rhs[row] -= shift * x;
                });
                if let Some(l) = lmap {
                    let (dlp, dlr) = self.d_loads(w, i, j);
                    let (dk, de) = if elim == 0 { (dlr, dlp) } else { (dlp, dlr) };
                    for q in 0..2 {
                        let (mut a, mut b) = (0.0, 0.0);
                        for t in 0..4 {
                            a += l[q][t] * (dk[t] - ratio * de[t]);
                            b += l[q][t] * de[t];
                        }
                        e_y[u][q] = a;
                        e_rhs[q] -= b * shift;
                    }
                }
            }
        }
        lu.factorize()?;
        let (dy, dv, velocity) = match coupling {
            None => {
                lu.solve_in_place(&mut rhs)?;
                (rhs, [0.0, 0.0], None)
            }
            Some(c) => {
                let [gt, gb] = self.d_velocity();
                let mut cols = vec![rhs, gt, gb];
                lu.solve_many(&mut cols)?;
                let e = c.residual(v, loads.unwrap_or_else(|| self.loads(w, pair)));
                let dvel = c.d_velocity();
                // (E_v − E_y S⁻¹ G_v) Δv = −E − Σ E_elim shift − E_y S⁻¹ (right-hand side).
                let mut a = dvel;
                let mut b = [-e[0] + e_rhs[0], -e[1] + e_rhs[1]];
                for u in 0..n {
                    for q in 0..2 {
                        a[q][0] -= e_y[u][q] * cols[1][u];
                        a[q][1] -= e_y[u][q] * cols[2][u];
                        b[q] -= e_y[u][q] * cols[0][u];
                    }
                }
                let m = nalgebra::Matrix2::new(a[0][0], a[0][1], a[1][0], a[1][1]);
                let Some(x) = m.lu().solve(&nalgebra::Vector2::new(b[0], b[1])) else {
                    return Err(Error::LinearAlgebra(
                        "the coupled film–motion step is singular".into(),
                    ));
                };
                let dv = [x[0], x[1]];
                let mut cols = cols.into_iter();
                let (mut dy, t, bo) = match (cols.next(), cols.next(), cols.next()) {
                    (Some(a), Some(b), Some(c)) => (a, b, c),
                    _ => return Err(Error::Internal("missing solve".into())),
                };
                for u in 0..n {
                    dy[u] -= t[u] * dv[0] + bo[u] * dv[1];
                }
                let reuse = VelocityColumns {
                    columns: [t, bo],
                    e_y,
                    schur: a,
                };
                (dy, dv, Some(reuse))
            }
        };
        // Back to (ΔP, Δr), unscaled.
        let mut dp = vec![0.0; g.half_nodes()];
        let mut dr = vec![0.0; g.half_nodes()];
        for i in 0..g.n_half() {
            for j in 1..g.n_z - 1 {
                let k = g.node(i, j);
                let (elim, ratio, shift) = plan[k];
                let y = dy[g.unknown(i, j)];
                let x = shift - ratio * y;
                let (ph, rh) = if elim == 0 { (x, y) } else { (y, x) };
                dp[k] = ph * self.p_ref;
                dr[k] = rh * self.r_ref;
            }
        }
        Ok(Step {
            dp,
            dr,
            dv,
            split,
            velocity,
        })
    }
}

/// The linearised response of a converged step to one perturbation of its data
/// (`Problem::linearise`), unscaled.
#[derive(Debug, Clone)]
pub struct Linear {
    /// Gauge pressure increments (Pa) at the half-ring nodes (0 on the boundary rows).
    pub dp: Vec<f64>,
    /// Void increments (m).
    pub dr: Vec<f64>,
    /// Velocity increments (m/s).
    pub dv: [f64; 2],
}

/// The derivative of the step's equations in one position `e_w` at fixed unknowns.
#[derive(Debug, Clone)]
pub struct PositionDerivative {
    /// `∂G/∂e_w` of the cell balances (unknown numbering, the stencil's scaling, per m).
    pub balance: Vec<f64>,
    /// `∂[F_h, M_h, F_f, M_f]/∂e_w` of the film's loads (N/m, N).
    pub loads: [f64; 4],
}

impl Problem<'_> {
    /// `∂h/∂e_w` at node `(i, j)` (dimensionless): `−φ_w(z) cos θ`.
    #[inline]
    fn dh_node(&self, w: usize, i: usize, j: usize) -> f64 {
        let s = j as f64 * self.st.dz / self.input.piston_length;
        -(if w == 0 { 1.0 - s } else { s }) * self.st.cos[i]
    }

    /// `∂h/∂e_w` at axial face `j + ½` of column `i` (dimensionless).
    #[inline]
    fn dh_face(&self, w: usize, i: usize, j: usize) -> f64 {
        let s = (j as f64 + 0.5) * self.st.dz / self.input.piston_length;
        -(if w == 0 { 1.0 - s } else { s }) * self.st.cos[i]
    }

    /// `∂h_k/∂e_w` at every half-ring node for a position perturbation `de` (m).
    pub fn gap_derivative(&self, de: [f64; 2]) -> Vec<f64> {
        let g = self.grid();
        let mut out = vec![0.0; g.half_nodes()];
        for i in 0..g.n_half() {
            for j in 0..g.n_z {
                out[g.node(i, j)] = self.dh_node(0, i, j) * de[0] + self.dh_node(1, i, j) * de[1];
            }
        }
        out
    }

    /// `∂θ/∂e_w` of the oil fraction carried from node `(i, q)` at fixed void: `r h'/h²`
    /// inside, 0 at the boundary rows (their supply is prescribed).
    #[inline]
    fn dfill(&self, pair: &Pair, w: usize, i: usize, q: usize) -> f64 {
        if !self.is_interior(q) {
            return 0.0;
        }
        let k = self.grid().node(i, q);
        pair.r[k] * self.dh_node(w, i, q) / (self.h[k] * self.h[k])
    }

    /// The derivative of the cell balances and the film's loads in the held positions
    /// `e_w` (`w = 0` crown, `1` skirt bottom) at fixed `(P, r, v)`, exact: the stencil's
    /// `h³` coefficients (`Stencil::position_sensitivities`), the Couette flux `h̄ θ` with
    /// `θ = 1 − r/h`, the storage `h^{n+1}`, the Poiseuille friction
    /// (`LoadWeights::position_derivative`) and the Couette shear `−θ μU/h`. An end whose
    /// inflow is capped (the bore film's supply) is not derived: the stepper derives no
    /// tangent with it (the settling probes).
    pub fn d_positions(&self, pair: &Pair) -> [PositionDerivative; 2] {
        let g = self.grid();
        let (m, nz) = (g.n_half(), g.n_z);
        let p = self.pressure(pair);
        let sens = self.st.position_sensitivities(self.input, &p);
        let zeros = vec![0.0; g.half_nodes()];
        let c = self.input.clearance;
        let r = self.input.radius;
        let one = |wi: usize| {
            let mut balance = vec![0.0; g.n_unknowns()];
            for i in 0..m {
                for j in 1..nz - 1 {
                    let k = g.node(i, j);
                    let (qa, qb) = (self.upwind(j), self.upwind(j - 1));
                    let (ta, tb) = (self.fill(pair, i, qa), self.fill(pair, i, qb));
                    let (hfa, hfb) = (self.hf[i * (nz - 1) + j], self.hf[i * (nz - 1) + j - 1]);
                    let (dfa, dfb) = (self.dh_face(wi, i, j) / c, self.dh_face(wi, i, j - 1) / c);
                    // The stencil's sensitivity is −∂(K p − f)/∂e with the full film's
                    // Couette source (θ = 1): remove θ's deficit, add θ's own derivative.
                    let mut x = -sens[wi][k];
                    x += self.cu[i] * (dfa * (1.0 - ta) - dfb * (1.0 - tb));
                    x -= self.cu[i]
                        * (hfa * self.dfill(pair, wi, i, qa) - hfb * self.dfill(pair, wi, i, qb));
                    x += self.ct[i] * self.dh_node(wi, i, j);
                    balance[g.unknown(i, j)] = x;
                }
            }
            // Poiseuille friction: the full-film derivative less its Couette part.
            let a = LoadWeights::position_derivative(self.st, self.input, &p, wi);
            let b = LoadWeights::position_derivative(self.st, self.input, &zeros, wi);
            let mut loads = [0.0, 0.0, a[2] - b[2], a[3] - b[3]];
            for i in 0..m {
                for face in 0..nz - 1 {
                    let q = self.upwind(face);
                    let th = self.fill(pair, i, q);
                    let (sa, _) = self.shear(i, face);
                    let h = c * self.hf[i * (nz - 1) + face];
                    // a = −ring Δz μU/h: ∂a/∂e = −a h'/h.
                    let da = -sa * self.dh_face(wi, i, face) / h;
                    let d = da * th + sa * self.dfill(pair, wi, i, q);
                    loads[2] += d;
                    loads[3] -= r * self.st.cos[i] * d;
                }
            }
            PositionDerivative { balance, loads }
        };
        [one(0), one(1)]
    }

    /// The right-hand side `−(∂G/∂e de + ∂G/∂m dm)` of the linearised balances for a
    /// perturbation `de` of the held positions (m) and `dm` of the start content (m, this
    /// band's half-ring nodes); `d` from `d_positions`.
    pub fn perturbation(&self, d: &[PositionDerivative; 2], de: [f64; 2], dm: &[f64]) -> Vec<f64> {
        let g = self.grid();
        let mut out = vec![0.0; g.n_unknowns()];
        for i in 0..g.n_half() {
            for j in 1..g.n_z - 1 {
                let (k, u) = (g.node(i, j), g.unknown(i, j));
                // The storage c_t (h^{n+1} − r − m^n): ∂G/∂m^n = −c_t.
                out[u] = -(d[0].balance[u] * de[0] + d[1].balance[u] * de[1]) + self.ct[i] * dm[k];
            }
        }
        out
    }

    /// The linearisation of a converged step (implicit function theorem): for each
    /// right-hand side `(b_G, b_E)` (balance rows in the unknown numbering, equations of
    /// motion) solves `J (dy, dv) = (b_G, 0, b_E)` with `J` the semismooth Newton's
    /// Jacobian of the min function at the converged split — a cavitated node keeps
    /// `dP = 0`, a full one `dr = 0`; at a degenerate node (`P̂ = r̂`) the min function's
    /// own convention (cavitated) — and the equations of motion. With `split` the band LU
    /// holds that split factorised (`Solved::split`) and is reused; otherwise it is
    /// factorised once at the split of `pair`; `velocity_columns` (`Solved::velocity_columns`)
    /// spare the two solves of the velocity columns and the Schur complement.
    #[allow(clippy::too_many_arguments)]
    pub fn linearise(
        &self,
        lu: &mut BandLu,
        w: &LoadWeights,
        pair: &Pair,
        coupling: &dyn Coupling,
        split: Option<&[bool]>,
        velocity_columns: Option<&VelocityColumns>,
        rhs: Vec<(Vec<f64>, [f64; 2])>,
    ) -> Result<Vec<Linear>> {
        let g = self.grid();
        let n = g.n_unknowns();
        let own: Vec<bool>;
        let (split, factored) = match split {
            Some(s) if s.len() == g.half_nodes() => (s, true),
            _ => {
                own = (0..g.half_nodes())
                    .map(|k| pair.p[k] / self.p_ref <= pair.r[k] / self.r_ref)
                    .collect();
                (own.as_slice(), false)
            }
        };
        let ncol = rhs.len();
        let mut cols: Vec<Vec<f64>> = rhs.iter().map(|(b, _)| b.clone()).collect();
        let reuse = velocity_columns.filter(|c| factored && c.columns.iter().all(|x| x.len() == n));
        let own_reuse: VelocityColumns;
        let reuse = match reuse {
            // The Newton's last step left this split's velocity columns, E_y and Schur
            // complement (the same arithmetic as below, so the same bits).
            Some(r) => {
                lu.solve_many(&mut cols)?;
                r
            }
            None => {
                if !factored {
                    lu.clear();
                }
                let l = coupling.d_loads();
                let mut e_y = vec![[0.0; 2]; n];
                for i in 0..g.n_half() {
                    for j in 1..g.n_z - 1 {
                        let k = g.node(i, j);
                        let u = g.unknown(i, j);
                        let keep = if split[k] { 1 } else { 0 };
                        if !factored {
                            self.col(keep, i, j, &mut |row, x| lu.add(row, u, x));
                        }
                        let (dlp, dlr) = self.d_loads(w, i, j);
                        let dk = if keep == 1 { dlr } else { dlp };
                        for q in 0..2 {
                            e_y[u][q] = (0..4).map(|t| l[q][t] * dk[t]).sum();
                        }
                    }
                }
                if !factored {
                    lu.factorize()?;
                }
                let [gt, gb] = self.d_velocity();
                cols.push(gt);
                cols.push(gb);
                lu.solve_many(&mut cols)?;
                let (gb, gt) = match (cols.pop(), cols.pop()) {
                    (Some(b), Some(t)) => (b, t),
                    _ => return Err(Error::Internal("missing solve".into())),
                };
                let mut a = coupling.d_velocity();
                for u in 0..n {
                    for q in 0..2 {
                        a[q][0] -= e_y[u][q] * gt[u];
                        a[q][1] -= e_y[u][q] * gb[u];
                    }
                }
                own_reuse = VelocityColumns {
                    columns: [gt, gb],
                    e_y,
                    schur: a,
                };
                &own_reuse
            }
        };
        let [vt, vb] = &reuse.columns;
        let (e_y, a) = (&reuse.e_y, reuse.schur);
        let schur = nalgebra::Matrix2::new(a[0][0], a[0][1], a[1][0], a[1][1]);
        let Some(inv) = schur.try_inverse() else {
            return Err(Error::LinearAlgebra(
                "the linearised film–motion step is singular".into(),
            ));
        };
        let mut out = Vec::with_capacity(ncol);
        for (c, (_, be)) in rhs.iter().enumerate() {
            let mut b = *be;
            for u in 0..n {
                for q in 0..2 {
                    b[q] -= e_y[u][q] * cols[c][u];
                }
            }
            let x = inv * nalgebra::Vector2::new(b[0], b[1]);
            let dv = [x[0], x[1]];
            let (mut dp, mut dr) = (vec![0.0; g.half_nodes()], vec![0.0; g.half_nodes()]);
            for i in 0..g.n_half() {
                for j in 1..g.n_z - 1 {
                    let (k, u) = (g.node(i, j), g.unknown(i, j));
                    let y = cols[c][u] - vt[u] * dv[0] - vb[u] * dv[1];
                    if split[k] {
                        dr[k] = y * self.r_ref;
                    } else {
                        dp[k] = y * self.p_ref;
                    }
                }
            }
            out.push(Linear { dp, dr, dv });
        }
        Ok(out)
    }
}

struct Merit {
    /// The balance residual and the loads it was judged at (reused by the Newton step
    /// taken from the same point).
    at: Evaluated,
    value: f64,
    /// Largest scaled residual of the balance and the equations of motion.
    balance: f64,
    /// Largest |φ|.
    complementarity: f64,
    converged: bool,
}

/// The balance residual (unknown numbering) and the film's loads at one state.
struct Evaluated {
    residual: Vec<f64>,
    loads: Option<[f64; 4]>,
}

/// A Newton correction.
struct Step {
    dp: Vec<f64>,
    dr: Vec<f64>,
    dv: [f64; 2],
    /// The split the step solved for (`true`: `P̂` eliminated).
    split: Vec<bool>,
    /// `S⁻¹ ∂G/∂v`, `E_y` and the Schur complement of that split (with a coupling).
    velocity: Option<VelocityColumns>,
}

impl Step {
    fn apply(&self, pair: &mut Pair, v: &mut [f64; 2], lambda: f64) {
        for k in 0..pair.p.len() {
            pair.p[k] += lambda * self.dp[k];
            pair.r[k] += lambda * self.dr[k];
        }
        v[0] += lambda * self.dv[0];
        v[1] += lambda * self.dv[1];
    }
}

/// The splits an iteration has visited (to notice a cycle).
#[derive(Debug, Default)]
pub struct Seen(Vec<u64>);

impl Seen {
    /// Records `cav`; `true` if it was seen before.
    pub fn repeats(&mut self, cav: &[bool]) -> bool {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        cav.hash(&mut h);
        let key = h.finish();
        if self.0.contains(&key) {
            true
        } else {
            self.0.push(key);
            false
        }
    }
}

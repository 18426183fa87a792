//! Asperity contact where the film is thin: Greenwood–Tripp, with the exact integral of
//! Gaussian asperity heights (the default) or the curve fit of Hu et al. (1994), and
//! boundary friction (docs/theory.md, "Asperity contact").
//!
//! `p_c = K E* F(λ)`, `λ = h/σ`, with `K = (16√2/15) π (ηβσ)² √(σ/β)` and `F` one of
//! (`AsperityModel`): the exact Greenwood–Tripp integral of Gaussian asperity heights,
//! `F_{5/2}(λ) = (2π)^{-1/2} ∫_λ^∞ (s − λ)^{5/2} e^{−s²/2} ds`, defined and growing for
//! every `λ` (tabulated once, see `gaussian`; the default); or Hu et al.'s fit
//! `F(λ) = A (Ω − λ)^Z` for `λ < Ω` (else 0), continued below `λ = 0` as it stands. `E*` is the contact modulus of Hertz theory,
//! `1/E* = (1−ν₁²)/E₁ + (1−ν₂²)/E₂`, which is what Greenwood–Tripp's `K` pairs with; the
//! composite modulus a user gives, `E′` with `2/E′ = (1−ν₁²)/E₁ + (1−ν₂²)/E₂`, is `2 E*`.

use crate::error::{invalid, positive, Error, Result, Value};
use crate::loads::{arc, trapezoid};

/// The law `F(λ)` of the asperity pressure `p_c = K E* F(λ)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AsperityModel {
    /// Hu et al. (1994): `A (Ω − λ)^Z` for `λ < Ω`, 0 above; not clamped below `λ = 0`.
    HuFit,
    /// The exact `F_{5/2}(λ)` of Gaussian heights; 0 above `λ = gaussian::CUTOFF` (where
    /// `F_{5/2}` is below 1e-15). The default: valid below `λ = 0` and above `λ = 2`,
    /// where the fit is not (docs/validation.md, "The asperity law").
    #[default]
    Gaussian,
}

impl std::str::FromStr for AsperityModel {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "hu_fit" => Ok(Self::HuFit),
            "gaussian" => Ok(Self::Gaussian),
            other => Err(invalid(
                "asperity_model",
                Value::Name(other.to_string()),
                "must be 'gaussian' or 'hu_fit'",
            )),
        }
    }
}

impl AsperityModel {
    pub fn name(self) -> &'static str {
        match self {
            Self::HuFit => "hu_fit",
            Self::Gaussian => "gaussian",
        }
    }
}

/// The asperity contact model and boundary friction. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Asperity {
    /// Composite rms roughness `σ` (m).
    pub roughness: f64,
    /// Asperity density parameter `ηβσ` (-).
    pub density: f64,
    /// Asperity slope ratio `σ/β` (-).
    pub ratio: f64,
    /// Composite modulus `E′` (Pa), `2/E′ = (1−ν₁²)/E₁ + (1−ν₂²)/E₂`.
    pub modulus: f64,
    /// Boundary friction coefficient `f_b` (-).
    pub friction: f64,
    /// The law `F(λ)`.
    pub model: AsperityModel,
}

impl Asperity {
    /// Hu et al. (1994) fit of Greenwood–Tripp's `F_{5/2}`: `A (Ω − λ)^Z`.
    pub const A: f64 = 4.4086e-5;
    pub const OMEGA: f64 = 4.0;
    pub const Z: f64 = 6.804;
    /// Speed over which the boundary shear changes sign: `τ_c = −f_b p_c tanh(U/U₀)` (m/s).
    pub const U0: f64 = 1e-3;

    pub fn validate(&self) -> Result<()> {
        positive("roughness", self.roughness)?;
        positive("asperity_density", self.density)?;
        positive("asperity_ratio", self.ratio)?;
        positive("modulus", self.modulus)?;
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(invalid(
                "friction_coefficient",
                self.friction,
                "must be >= 0",
            ));
        }
        Ok(())
    }

    /// `K E*` (Pa): the contact pressure per unit `F`.
    pub fn stiffness(&self) -> f64 {
        let k = 16.0 * std::f64::consts::SQRT_2 / 15.0
            * std::f64::consts::PI
            * self.density.powi(2)
            * self.ratio.sqrt();
        k * 0.5 * self.modulus
    }

    /// Contact pressure (Pa) at film thickness `h` (m); zero from the onset up.
    #[inline]
    pub fn pressure(&self, h: f64) -> f64 {
        let lambda = h / self.roughness;
        match self.model {
            AsperityModel::HuFit => {
                if lambda >= Self::OMEGA {
                    0.0
                } else {
                    self.stiffness() * Self::A * (Self::OMEGA - lambda).powf(Self::Z)
                }
            }
            AsperityModel::Gaussian => self.stiffness() * gaussian::f52(lambda).0,
        }
    }

    /// `∂p_c/∂h` (Pa/m) at film thickness `h` (m).
    #[inline]
    pub fn pressure_slope(&self, h: f64) -> f64 {
        let lambda = h / self.roughness;
        match self.model {
            AsperityModel::HuFit => {
                if lambda >= Self::OMEGA {
                    0.0
                } else {
                    -self.stiffness() * Self::A * Self::Z / self.roughness
                        * (Self::OMEGA - lambda).powf(Self::Z - 1.0)
                }
            }
            AsperityModel::Gaussian => self.stiffness() * gaussian::f52(lambda).1 / self.roughness,
        }
    }

    /// Film thickness below which the asperities touch (m): `Ω σ` for the fit,
    /// `gaussian::CUTOFF σ` for the Gaussian integral.
    pub fn onset(&self) -> f64 {
        match self.model {
            AsperityModel::HuFit => Self::OMEGA * self.roughness,
            AsperityModel::Gaussian => gaussian::CUTOFF * self.roughness,
        }
    }

    /// The nodal contact pressure `p_c(h)` (Pa) of each film thickness in `film` (m), by
    /// [`Asperity::pressure`]: the law the loads integrate, for a caller that needs it node
    /// by node (the wear map, `pistondyn.Result.wear_map`). Validates the model first; a
    /// non-finite thickness is an error (`film`), a thickness at or below zero is not (the
    /// Gaussian law is defined there, the fit continued).
    pub fn pressures(&self, film: &[f64]) -> Result<Vec<f64>> {
        self.validate()?;
        film.iter()
            .map(|&h| {
                if h.is_finite() {
                    Ok(self.pressure(h))
                } else {
                    Err(invalid("film", h, "every film thickness must be finite"))
                }
            })
            .collect()
    }

    /// Boundary shear on the piston per unit contact pressure, `−f_b tanh(U/U₀)` (-).
    pub fn shear_factor(&self, sliding_speed: f64) -> f64 {
        -self.friction * (sliding_speed / Self::U0).tanh()
    }
}

/// Contact loads on the piston, with the film's signs and quadrature (trapezoid in `z`,
/// rectangle in θ on the nodes). SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactLoads {
    /// `F_c = −∫∫ p_c cos θ dA` (N, `+x`).
    pub force: f64,
    /// `M_c = −∫∫ p_c cos θ (z − z_pin) dA` (N·m).
    pub moment: f64,
    /// Boundary friction `F_fc = ∫∫ τ_c dA` (N, `+z`).
    pub friction: f64,
    /// Its moment about the pin `M_fc = −∫∫ τ_c R cos θ dA` (N·m).
    pub friction_moment: f64,
    /// Largest contact pressure on the band (Pa).
    pub peak_pressure: f64,
    /// Total asperity normal load `W_c = ∫∫ p_c dA` over the whole ring (N, `>= 0`): what
    /// the asperities carry, of which `F_c` is the net lateral resultant (opposite sides
    /// of the ring cancel in `F_c`, not in `W_c`).
    pub normal_load: f64,
}

impl ContactLoads {
    /// `[F_c, M_c, F_fc, M_fc]`, in the order of the film's loads.
    pub fn as_array(&self) -> [f64; 4] {
        [self.force, self.moment, self.friction, self.friction_moment]
    }
}

impl Asperity {
    /// The contact loads of the film `input` on the stencil's nodes.
    pub fn loads(&self, input: &crate::FilmInput, st: &crate::assemble::Stencil) -> ContactLoads {
        let g = st.grid;
        let nz = g.n_z;
        let (r, dz) = (input.radius, st.dz);
        let mut out = ContactLoads::default();
        let onset = self.onset();
        let tau = self.shear_factor(input.sliding_speed);
        for i in 0..g.n_half() {
            let (cos, cos2) = (st.cos[i], st.cos2[i]);
            let ring = arc(g, r, i);
            let (mut f, mut m, mut a) = (0.0, 0.0, 0.0);
            for j in 0..nz {
                let z = j as f64 * dz;
                let h = input.film_cos(cos, cos2, z);
                if h >= onset {
                    continue;
                }
                let pc = self.pressure(h);
                out.peak_pressure = out.peak_pressure.max(pc);
                let w = trapezoid(g, dz, j) * pc;
                a += w;
                f += w;
                m += w * (z - input.pin_z);
            }
            out.force -= cos * ring * f;
            out.moment -= cos * ring * m;
            out.normal_load += ring * a;
            out.friction += tau * ring * a;
            out.friction_moment -= tau * r * cos * ring * a;
        }
        out
    }
}

impl Asperity {
    /// `∂[F_c, M_c, F_fc, M_fc]/∂e_w` at the film `input` (`w = 0` crown, `1` skirt
    /// bottom): `∂p_c/∂h = −K E* A Z (Ω − λ)^{Z−1}/σ`, `∂h/∂e_w = −φ_w(z) cos θ`.
    pub fn loads_derivative(
        &self,
        input: &crate::FilmInput,
        st: &crate::assemble::Stencil,
        w: usize,
    ) -> [f64; 4] {
        let g = st.grid;
        let nz = g.n_z;
        let (r, dz) = (input.radius, st.dz);
        let l = input.piston_length;
        let shape = |z: f64| if w == 0 { 1.0 - z / l } else { z / l };
        let onset = self.onset();
        let tau = self.shear_factor(input.sliding_speed);
        let k = self.stiffness() * Self::A * Self::Z / self.roughness;
        let mut out = [0.0; 4];
        for i in 0..g.n_half() {
            let (cos, cos2) = (st.cos[i], st.cos2[i]);
            let ring = arc(g, r, i);
            let (mut f, mut m, mut a) = (0.0, 0.0, 0.0);
            for j in 0..nz {
                let z = j as f64 * dz;
                let h = input.film_cos(cos, cos2, z);
                if h >= onset {
                    continue;
                }
                let lambda = h / self.roughness;
                let slope = match self.model {
                    AsperityModel::HuFit => -k * (Self::OMEGA - lambda).powf(Self::Z - 1.0),
                    AsperityModel::Gaussian => self.pressure_slope(h),
                };
                let dpc = slope * (-shape(z) * cos);
                let wz = trapezoid(g, dz, j) * dpc;
                a += wz;
                f += wz;
                m += wz * (z - input.pin_z);
            }
            out[0] -= cos * ring * f;
            out[1] -= cos * ring * m;
            out[2] += tau * ring * a;
            out[3] -= tau * r * cos * ring * a;
        }
        out
    }
}

/// The exact Greenwood–Tripp integrals of Gaussian asperity heights,
/// `F_n(λ) = (2π)^{-1/2} ∫_0^∞ t^n e^{−(λ+t)²/2} dt`, with `t = u²` a smooth integrand
/// (`2 u^{2n+1} e^{−(λ+u²)²/2}`) integrated by composite Gauss–Legendre. `F_{5/2}` is
/// tabulated once on `[LOW, CUTOFF]` as `ln F_{5/2}` with its exact slope
/// `(ln F_{5/2})′ = −(5/2) F_{3/2}/F_{5/2}` at every node; between nodes the cubic Hermite
/// interpolant of those values and slopes (its monotonicity and accuracy, 1e-10 relative,
/// are checked in the tests). Below `LOW` (a film more than `−LOW` roughnesses into the
/// wall) the integral is evaluated directly.
pub mod gaussian {
    use std::sync::OnceLock;

    /// Table range in `λ` and node spacing.
    pub const LOW: f64 = -4.0;
    pub const CUTOFF: f64 = 7.0;
    pub const STEP: f64 = 0.02;

    /// `(F_{5/2}(λ), F_{3/2}(λ))` by quadrature (relative accuracy ~1e-14).
    pub fn integrals(lambda: f64) -> (f64, f64) {
        // Gauss–Legendre, 6 points on [−1, 1].
        const X: [f64; 3] = [
            0.238_619_186_083_196_9,
            0.661_209_386_466_264_5,
            0.932_469_514_203_152,
        ];
        const W: [f64; 3] = [
            0.467_913_934_572_691,
            0.360_761_573_048_138_6,
            0.171_324_492_379_170_3,
        ];
        // Beyond u_max the exponent exceeds ~70 above its smallest value.
        let u_max = (12.0 + (-lambda).max(0.0)).sqrt();
        let panels = 600;
        let du = u_max / panels as f64;
        let (mut f52, mut f32) = (0.0, 0.0);
        for k in 0..panels {
            let mid = (k as f64 + 0.5) * du;
            for q in 0..3 {
                for sign in [-1.0, 1.0] {
                    let u = mid + sign * X[q] * 0.5 * du;
                    let u2 = u * u;
                    let g = (-(lambda + u2).powi(2) * 0.5).exp() * 2.0 * W[q] * 0.5 * du;
                    f32 += g * u2 * u2;
                    f52 += g * u2 * u2 * u2;
                }
            }
        }
        let norm = 1.0 / (2.0 * std::f64::consts::PI).sqrt();
        (f52 * norm, f32 * norm)
    }

    struct Table {
        y: Vec<f64>,
        dy: Vec<f64>,
    }

    fn table() -> &'static Table {
        static TABLE: OnceLock<Table> = OnceLock::new();
        TABLE.get_or_init(|| {
            let n = ((CUTOFF - LOW) / STEP).round() as usize + 1;
            let (mut y, mut dy) = (Vec::with_capacity(n), Vec::with_capacity(n));
            for k in 0..n {
                let (f52, f32) = integrals(LOW + k as f64 * STEP);
                y.push(f52.ln());
                dy.push(-2.5 * f32 / f52);
            }
            Table { y, dy }
        })
    }

    /// `(F_{5/2}(λ), dF_{5/2}/dλ)`; `(0, 0)` from `CUTOFF` up.
    pub fn f52(lambda: f64) -> (f64, f64) {
        if lambda >= CUTOFF || lambda.is_nan() {
            return (0.0, 0.0);
        }
        if lambda < LOW {
            let (f52, f32) = integrals(lambda);
            return (f52, -2.5 * f32);
        }
        let t = table();
        let x = (lambda - LOW) / STEP;
        let k = (x.floor() as usize).min(t.y.len() - 2);
        let s = x - k as f64;
        let (y0, y1, d0, d1) = (t.y[k], t.y[k + 1], t.dy[k] * STEP, t.dy[k + 1] * STEP);
        // Cubic Hermite in s ∈ [0, 1].
        let (s2, s3) = (s * s, s * s * s);
        let y = (2.0 * s3 - 3.0 * s2 + 1.0) * y0
            + (s3 - 2.0 * s2 + s) * d0
            + (-2.0 * s3 + 3.0 * s2) * y1
            + (s3 - s2) * d1;
        let dyds = (6.0 * s2 - 6.0 * s) * y0
            + (3.0 * s2 - 4.0 * s + 1.0) * d0
            + (-6.0 * s2 + 6.0 * s) * y1
            + (3.0 * s2 - 2.0 * s) * d1;
        let f = y.exp();
        (f, f * dyds / STEP)
    }
}

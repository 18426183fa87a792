//! The instantaneous film problem: piston geometry, position, velocities and end pressures.

use crate::bore::Bore;
use crate::error::{finite, invalid, positive, pressure, Error, Result, Value};
use std::sync::Arc;

/// The skirt as machined: a radial deviation from the nominal radius that adds to the gap,
/// `h = C − e(z) cos θ + δ(z) + δ₂ cos 2θ` (m; positive = more clearance). `δ(z)` is
/// piecewise linear through `(z, δ)` pairs from the crown (`z = 0`) to the skirt bottom
/// (`z = L`); a barrel or a taper is given as such a table. Every term is even in θ, so the
/// half-ring reduction still holds. The default is the straight, round skirt.
///
/// The bore's own profile adds `δ_b(s + z)`, the bore's deviation where the point `z` of
/// the piston faces it, `s` (`crown`) the crown's position in the bore (its displacement
/// from TDC): `h = C − e cos θ + δ(z) + δ_b(s + z) + δ₂ cos 2θ` (docs/theory.md, "The
/// bore's own profile").
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Profile {
    /// `(z, δ)` pairs (m, m), `z` strictly increasing from 0 to the piston length; empty
    /// for no axial profile.
    pub table: Arc<[(f64, f64)]>,
    /// Ovality `δ₂` (m): the gap grows by `δ₂` on the thrust axis and shrinks by it at 90°.
    pub ovality: f64,
    /// The bore's own profile (default: straight).
    pub bore: Bore,
    /// The crown's position in the bore `s` (m from the bore's head end, `+z`): where the
    /// bore's profile is read; unused for a straight bore.
    pub crown: f64,
}

impl Profile {
    /// `true` for the straight, round skirt in a straight bore (then `h` is computed
    /// exactly as without a profile).
    #[inline]
    pub fn is_zero(&self) -> bool {
        self.table.is_empty() && self.ovality == 0.0 && self.bore.is_zero()
    }

    /// The bore's deviation facing the piston's point `z` (m): `δ_b(s + z)`.
    #[inline]
    pub fn bore_at(&self, z: f64) -> f64 {
        if self.bore.is_zero() {
            0.0
        } else {
            self.bore.deviation(self.crown + z)
        }
    }

    /// `δ(z)` (m), linear between the table's pairs, constant beyond its ends.
    pub fn axial(&self, z: f64) -> f64 {
        crate::bore::piecewise_linear(&self.table, z)
    }

    /// Checks the table against the piston length `length` (m).
    pub fn validate(&self, length: f64) -> Result<()> {
        finite("ovality", self.ovality)?;
        self.bore.validate()?;
        finite("crown", self.crown)?;
        let t = &self.table;
        if t.is_empty() {
            return Ok(());
        }
        if t.len() < 2 {
            return Err(invalid(
                "profile",
                t.len(),
                "needs at least two (z, δ) pairs, the first at the crown and the last at the skirt bottom",
            ));
        }
        for &(z, d) in t.iter() {
            finite("profile z", z)?;
            finite("profile δ", d)?;
        }
        if t.windows(2).any(|w| w[1].0 <= w[0].0) {
            return Err(invalid(
                "profile z",
                Value::Shown("table".into()),
                "must increase strictly",
            ));
        }
        let tol = 1e-9 * length;
        if t[0].0.abs() > tol || (t[t.len() - 1].0 - length).abs() > tol {
            return Err(invalid(
                "profile z",
                Value::Shown(format!("[{}, {}]", t[0].0, t[t.len() - 1].0)),
                &format!("must run from 0 (the crown) to the piston length {length}"),
            ));
        }
        Ok(())
    }

    /// Breakpoints of `δ` and of `δ_b(s + z)` strictly inside `(0, z1)`.
    pub(crate) fn breakpoints(&self, z1: f64) -> impl Iterator<Item = f64> + '_ {
        let bore = self.bore.breakpoints().map(move |zeta| zeta - self.crown);
        self.table
            .iter()
            .map(|&(z, _)| z)
            .chain(bore)
            .filter(move |&z| z > 0.0 && z < z1)
    }
}

/// Everything that defines the film at one instant. SI units; pressures absolute.
///
/// Conventions (docs/theory.md): `z` runs from the crown (`z = 0`) toward the skirt bottom;
/// `e_top`/`e_bottom` are the lateral displacements of the piston axis at the crown and at
/// the skirt bottom (`z = piston_length`), `+x` (θ = 0) the thrust side; the film is
/// `h = C − e(z) cos θ` (plus the `profile`: the skirt's and the bore's). `sliding_speed` is the piston's axial
/// speed relative to the bore, positive toward `+z` (down-stroke).
#[derive(Debug, Clone, PartialEq)]
pub struct FilmInput {
    /// Piston radius `R` (m).
    pub radius: f64,
    /// Radial clearance `C` (m).
    pub clearance: f64,
    /// Dynamic viscosity `μ` (Pa·s).
    pub viscosity: f64,
    /// Piston length `L` (m): the eccentricities are given at `z = 0` and `z = L`.
    pub piston_length: f64,
    /// Lower end of the wetted band `z1` (m), `0 < z1 <= L`.
    pub band_end: f64,
    /// Axial position of the wrist pin below the crown (m), the point moments are taken about.
    pub pin_z: f64,
    /// Lateral displacement at the crown (m).
    pub e_top: f64,
    /// Lateral displacement at the skirt bottom (m).
    pub e_bottom: f64,
    /// Lateral velocity at the crown (m/s).
    pub de_top: f64,
    /// Lateral velocity at the skirt bottom (m/s).
    pub de_bottom: f64,
    /// Axial sliding speed `U` (m/s), `+z` toward the crankcase.
    pub sliding_speed: f64,
    /// Pressure at the crown end of the band (Pa, absolute).
    pub p_top: f64,
    /// Pressure at the lower end of the band (Pa, absolute).
    pub p_bottom: f64,
    /// The skirt's profile (default: straight and round).
    pub profile: Profile,
}

impl FilmInput {
    /// Checks every field; a film that would touch the wall is `Error::Contact`.
    pub fn validate(&self) -> Result<()> {
        positive("radius", self.radius)?;
        positive("clearance", self.clearance)?;
        positive("viscosity", self.viscosity)?;
        positive("piston_length", self.piston_length)?;
        positive("band_end", self.band_end)?;
        finite("pin_z", self.pin_z)?;
        finite("e_top", self.e_top)?;
        finite("e_bottom", self.e_bottom)?;
        finite("de_top", self.de_top)?;
        finite("de_bottom", self.de_bottom)?;
        finite("sliding_speed", self.sliding_speed)?;
        pressure("p_top", self.p_top)?;
        pressure("p_bottom", self.p_bottom)?;
        self.profile.validate(self.piston_length)?;
        if self.band_end > self.piston_length * (1.0 + 1e-12) {
            return Err(invalid(
                "band_end",
                self.band_end,
                &format!(
                    "must be <= piston_length = {} (the band lies on the piston)",
                    self.piston_length
                ),
            ));
        }
        if self.clearance >= self.radius {
            return Err(invalid(
                "clearance",
                self.clearance,
                &format!("must be < radius = {}", self.radius),
            ));
        }
        let (h_min, z, _) = self.min_film_at();
        if h_min <= 0.0 {
            return Err(Error::Contact {
                crank_angle: None,
                h_min,
                z,
                eccentricity: self.eccentricity(z),
                clearance: self.clearance,
            });
        }
        Ok(())
    }

    /// Lateral displacement of the axis at `z` (m).
    #[inline]
    pub fn eccentricity(&self, z: f64) -> f64 {
        self.e_top + (self.e_bottom - self.e_top) * z / self.piston_length
    }

    /// Lateral velocity of the axis at `z` (m/s).
    #[inline]
    pub fn eccentricity_rate(&self, z: f64) -> f64 {
        self.de_top + (self.de_bottom - self.de_top) * z / self.piston_length
    }

    /// Film thickness (m) where `cos θ = cos_t`, `cos 2θ = cos_2t`.
    #[inline]
    pub fn film_cos(&self, cos_t: f64, cos_2t: f64, z: f64) -> f64 {
        let h = self.clearance - self.eccentricity(z) * cos_t;
        if self.profile.is_zero() {
            h
        } else {
            h + self.profile.axial(z) + self.profile.bore_at(z) + self.profile.ovality * cos_2t
        }
    }

    /// Film thickness (m).
    #[inline]
    pub fn film(&self, theta: f64, z: f64) -> f64 {
        self.film_cos(theta.cos(), (2.0 * theta).cos(), z)
    }

    /// Smallest film over θ at station `z`, and the angle (rad in [0, π]) where it is.
    fn min_over_theta(&self, z: f64) -> (f64, f64) {
        let e = self.eccentricity(z);
        let d2 = self.profile.ovality;
        let base = self.clearance + self.profile.axial(z) + self.profile.bore_at(z);
        // −e cos θ + δ₂ cos 2θ: extremes at θ = 0, π and, for δ₂ > 0, at cos θ = e/(4δ₂).
        let mut best = (base - e + d2, 0.0);
        let at_pi = base + e + d2;
        if at_pi < best.0 {
            best = (at_pi, std::f64::consts::PI);
        }
        if d2 > 0.0 && e.abs() < 4.0 * d2 {
            let c = e / (4.0 * d2);
            let inner = base - d2 - e * e / (8.0 * d2);
            if inner < best.0 {
                best = (inner, c.acos());
            }
        }
        best
    }

    /// Exact minimum of `h` over the band: `(h, z, θ)`. For each `z` the minimum over θ is
    /// concave in `e`, hence in `z` between the breakpoints of the skirt's profile and of
    /// the bore's (at `ζ_k − s`), so it is taken at a band end or a breakpoint.
    pub fn min_film_at(&self) -> (f64, f64, f64) {
        let z1 = self.band_end;
        let mut best = (f64::INFINITY, 0.0, 0.0);
        let mut consider = |z: f64| {
            let (h, t) = self.min_over_theta(z);
            if h < best.0 {
                best = (h, z, t);
            }
        };
        consider(0.0);
        consider(z1);
        for z in self.profile.breakpoints(z1) {
            consider(z);
        }
        best
    }

    /// Minimum film and its axial position `(h, z)` (m).
    pub fn min_film(&self) -> (f64, f64) {
        let (h, z, _) = self.min_film_at();
        (h, z)
    }

    /// Angle of the minimum film (rad): 0 where the axis is displaced to `+x` (no ovality).
    pub fn min_film_theta(&self) -> f64 {
        self.min_film_at().2
    }

    /// Gas pressure line `p_g(z)`, linear between the end pressures (Pa).
    #[inline]
    pub fn gas_pressure(&self, z: f64) -> f64 {
        self.p_top + (self.p_bottom - self.p_top) * z / self.band_end
    }
}

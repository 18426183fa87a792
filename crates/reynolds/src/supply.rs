//! The oil supply at the band's two ends (docs/theory.md, "Mass-conserving cavitation"):
//! what each end feeds the film with. Every model reads it: the mass-conserving film as the
//! oil fraction of the boundary rows (and of the band a moving end uncovers), the superposed
//! models only flooded (their ends are Dirichlet pressures of a full film).
//!
//! An end's fill is read per column `i` of the half ring (`EndFill::fraction`), so a fill
//! that varies around the ring and from step to step (the oil left on the bore) is one
//! more variant of `EndFill`, read by the same calls.

use crate::error::{invalid, Result};

/// The oil at one end of the band.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum EndFill {
    /// Full of oil (`θ = 1`).
    #[default]
    Flooded,
    /// A fill fraction `θ` in `[0, 1]` of the gap, the same around the ring.
    Fraction(f64),
}

impl EndFill {
    /// `Flooded` for 1, else `Fraction(f)`.
    pub fn from_fraction(f: f64) -> Self {
        if f == 1.0 {
            Self::Flooded
        } else {
            Self::Fraction(f)
        }
    }

    /// The oil fraction fed at half-ring column `i`.
    #[inline]
    pub fn fraction(&self, _i: usize) -> f64 {
        match *self {
            Self::Flooded => 1.0,
            Self::Fraction(f) => f,
        }
    }

    pub fn is_flooded(&self) -> bool {
        match *self {
            Self::Flooded => true,
            Self::Fraction(f) => f == 1.0,
        }
    }

    /// `name` names the argument in the error.
    pub fn validate(&self, name: &'static str) -> Result<()> {
        if let Self::Fraction(f) = *self {
            if !(f.is_finite() && (0.0..=1.0).contains(&f)) {
                return Err(invalid(name, f, "must lie in [0, 1]"));
            }
        }
        Ok(())
    }
}

/// The supply at both ends: the crown (`z = 0`, the compression chamber's side) and the
/// skirt (the band's lower end, the crankcase's side).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EndSupply {
    pub crown: EndFill,
    pub skirt: EndFill,
}

impl EndSupply {
    /// Both ends flooded.
    pub const FLOODED: Self = Self {
        crown: EndFill::Flooded,
        skirt: EndFill::Flooded,
    };

    /// From the two fractions (1: flooded).
    pub fn fractions(crown: f64, skirt: f64) -> Self {
        Self {
            crown: EndFill::from_fraction(crown),
            skirt: EndFill::from_fraction(skirt),
        }
    }

    pub fn validate(&self) -> Result<()> {
        self.crown.validate("crown_fraction")?;
        self.skirt.validate("skirt_fraction")
    }

    pub fn is_flooded(&self) -> bool {
        self.crown.is_flooded() && self.skirt.is_flooded()
    }

    /// The first starved end as `(argument name, fraction)`, if any (for a model that
    /// needs both ends flooded to say which is not).
    pub fn starved(&self) -> Option<(&'static str, f64)> {
        [
            ("crown_fraction", self.crown),
            ("skirt_fraction", self.skirt),
        ]
        .into_iter()
        .find(|(_, e)| !e.is_flooded())
        .map(|(n, e)| (n, e.fraction(0)))
    }
}

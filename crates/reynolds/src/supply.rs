//! The oil supply at the band's two ends (docs/theory.md, "Mass-conserving cavitation"):
//! what each end feeds the film with. Every model reads it: the mass-conserving film as the
//! oil fraction of the boundary rows (and of the band a moving end uncovers), the superposed
//! models only flooded (their ends are Dirichlet pressures of a full film).
//!
//! An end's fill is read per column `i` of the half ring (`EndFill::fraction`), so a fill
//! that varies around the ring and from step to step (the oil left on the bore) is one
//! more variant of `EndFill`, read by the same calls.

use crate::error::{invalid, Result};
use std::sync::Arc;

/// The oil at one end of the band.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum EndFill {
    /// Full of oil (`θ = 1`).
    #[default]
    Flooded,
    /// A fill fraction `θ` in `[0, 1]` of the gap, the same around the ring.
    Fraction(f64),
    /// A fill fraction per half-ring column, in `[0, 1]`, set for one step (the oil on the
    /// bore, `dynamics::bore_film`).
    Columns(Arc<[f64]>),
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
    pub fn fraction(&self, i: usize) -> f64 {
        match *self {
            Self::Flooded => 1.0,
            Self::Fraction(f) => f,
            Self::Columns(ref c) => c[i],
        }
    }

    pub fn is_flooded(&self) -> bool {
        match *self {
            Self::Flooded => true,
            Self::Fraction(f) => f == 1.0,
            Self::Columns(ref c) => c.iter().all(|&f| f == 1.0),
        }
    }

    /// `name` names the argument in the error.
    pub fn validate(&self, name: &'static str) -> Result<()> {
        let bad = |f: f64| !(f.is_finite() && (0.0..=1.0).contains(&f));
        match self {
            Self::Fraction(f) if bad(*f) => Err(invalid(name, *f, "must lie in [0, 1]")),
            Self::Columns(c) => match c.iter().find(|&&f| bad(f)) {
                Some(&f) => Err(invalid(name, f, "must lie in [0, 1]")),
                None => Ok(()),
            },
            _ => Ok(()),
        }
    }
}

/// The supply at both ends: the crown (`z = 0`, the compression chamber's side) and the
/// skirt (the band's lower end, the crankcase's side).
#[derive(Debug, Clone, PartialEq, Default)]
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
            ("crown_fraction", &self.crown),
            ("skirt_fraction", &self.skirt),
        ]
        .into_iter()
        .find(|(_, e)| !e.is_flooded())
        .map(|(n, e)| (n, e.fraction(0)))
    }
}

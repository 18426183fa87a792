//! The oil supply at the band's two ends (docs/theory.md, "Mass-conserving cavitation"):
//! what each end feeds the film with. Every model reads it: the mass-conserving film as the
//! oil fraction of the boundary rows (and of the band a moving end uncovers), the superposed
//! models only flooded (their ends are Dirichlet pressures of a full film).
//!
//! An end's fill is read per column `i` of the half ring (`EndFill::fraction`), so a fill
//! that varies around the ring and from step to step (the oil left on the bore) is one
//! more variant of `EndFill`, read by the same calls. An end fed from the bore also caps
//! what the gap may take in across it over the step (`EndFill::available`): the oil that
//! is there, so a pressure-driven inflow cannot draw oil the bore does not hold.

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
    /// The oil on the bore for one step (`dynamics::bore_film`): a fill fraction per
    /// half-ring column in `[0, 1]` and the most oil each column may take in across the
    /// end over the step (m³, `>= 0`, the column's share of the full ring).
    Bore {
        fill: Arc<[f64]>,
        available: Arc<[f64]>,
    },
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
            Self::Bore { ref fill, .. } => fill[i],
        }
    }

    /// The most oil (m³) half-ring column `i` may take in across the end over a step:
    /// infinite but for an end fed from the bore.
    #[inline]
    pub fn available(&self, i: usize) -> f64 {
        match *self {
            Self::Bore { ref available, .. } => available[i],
            _ => f64::INFINITY,
        }
    }

    /// Whether the inflow across the end is capped (`available`).
    pub fn is_capped(&self) -> bool {
        matches!(self, Self::Bore { .. })
    }

    pub fn is_flooded(&self) -> bool {
        match *self {
            Self::Flooded => true,
            Self::Fraction(f) => f == 1.0,
            Self::Bore { .. } => false,
        }
    }

    /// `name` names the argument in the error.
    pub fn validate(&self, name: &'static str) -> Result<()> {
        let bad = |f: f64| !(f.is_finite() && (0.0..=1.0).contains(&f));
        match self {
            Self::Fraction(f) if bad(*f) => Err(invalid(name, *f, "must lie in [0, 1]")),
            Self::Bore { fill, available } => {
                if let Some(&f) = fill.iter().find(|&&f| bad(f)) {
                    return Err(invalid(name, f, "must lie in [0, 1]"));
                }
                match available.iter().find(|&&a| !(a.is_finite() && a >= 0.0)) {
                    Some(&a) => Err(invalid(name, a, "available oil must be finite and >= 0")),
                    None => Ok(()),
                }
            }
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

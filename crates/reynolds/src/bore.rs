//! The bore's own profile: its radial deviation against the axial position in the bore
//! (docs/theory.md, "The bore's own profile").
//!
//! `ζ` is measured in the bore from its head end, which is the crown's position at TDC, so
//! a point `z` below the crown of a piston displaced `s` from TDC faces the bore at
//! `ζ = s + z`. The deviation `δ_b(ζ)` (m; positive = more clearance) adds to the gap.

use crate::error::{finite, invalid, Result, Value};
use std::sync::Arc;

/// The bore's radial deviation `δ_b(ζ)`: piecewise linear through `(ζ, δ)` pairs, constant
/// beyond its ends; empty for the straight, round bore (the default).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Bore {
    /// `(ζ, δ)` pairs (m, m), `ζ` strictly increasing; empty for a straight bore.
    pub table: Arc<[(f64, f64)]>,
}

impl Bore {
    /// A bore from its `(ζ, δ)` pairs (m, m).
    pub fn new(table: Vec<(f64, f64)>) -> Self {
        Self {
            table: table.into(),
        }
    }

    /// `true` for the straight bore (the gap is then computed exactly as without one).
    #[inline]
    pub fn is_zero(&self) -> bool {
        self.table.is_empty()
    }

    /// `δ_b(ζ)` (m), linear between the pairs, constant beyond the ends.
    pub fn deviation(&self, zeta: f64) -> f64 {
        piecewise_linear(&self.table, zeta)
    }

    /// `∫ δ_b dζ` from `a` to `b` (m²), exact for the piecewise-linear deviation.
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        if a == b || self.is_zero() {
            return 0.0;
        }
        let (lo, hi, sign) = if a < b { (a, b, 1.0) } else { (b, a, -1.0) };
        // The trapezoid rule is exact on each piece between breakpoints; the knots `lo`, the
        // breakpoints inside, `hi` are walked in pairs (no list of them is built).
        let inside = self.breakpoints().filter(|&z| z > lo && z < hi);
        let sum: f64 = inside
            .chain(std::iter::once(hi))
            .scan(lo, |prev, z| Some((std::mem::replace(prev, z), z)))
            .map(|(z0, z1)| 0.5 * (z1 - z0) * (self.deviation(z0) + self.deviation(z1)))
            .sum();
        sign * sum
    }

    /// The breakpoints `ζ_k` of the table.
    pub fn breakpoints(&self) -> impl Iterator<Item = f64> + '_ {
        self.table.iter().map(|&(z, _)| z)
    }

    /// The smallest deviation of the bore (m; 0 for a straight bore).
    pub fn lowest(&self) -> f64 {
        self.table
            .iter()
            .map(|&(_, d)| d)
            .fold(if self.is_zero() { 0.0 } else { f64::INFINITY }, f64::min)
    }

    /// Checks the table: finite pairs, at least two, `ζ` strictly increasing from `ζ >= 0`.
    pub fn validate(&self) -> Result<()> {
        let t = &self.table;
        if t.is_empty() {
            return Ok(());
        }
        if t.len() < 2 {
            return Err(invalid(
                "bore_profile",
                t.len(),
                "needs at least two (ζ, δ) pairs (ζ from the bore's head end)",
            ));
        }
        for &(z, d) in t.iter() {
            finite("bore_profile ζ", z)?;
            finite("bore_profile δ", d)?;
        }
        if t.windows(2).any(|w| w[1].0 <= w[0].0) {
            return Err(invalid(
                "bore_profile ζ",
                Value::Shown("table".into()),
                "must increase strictly",
            ));
        }
        if t[0].0 < 0.0 {
            return Err(invalid(
                "bore_profile ζ",
                t[0].0,
                "must be >= 0 (ζ runs from the bore's head end, the crown's position at TDC)",
            ));
        }
        Ok(())
    }
}

/// The value at `x` of a table of `(x, y)` pairs with `x` increasing: linear between the
/// pairs, constant beyond the ends, 0 for an empty table (the skirt's and the bore's
/// profiles both).
pub(crate) fn piecewise_linear(t: &[(f64, f64)], x: f64) -> f64 {
    match t.len() {
        0 => 0.0,
        1 => t[0].1,
        n => {
            if x <= t[0].0 {
                return t[0].1;
            }
            if x >= t[n - 1].0 {
                return t[n - 1].1;
            }
            let k = t.partition_point(|&(xk, _)| xk <= x).clamp(1, n - 1);
            let ((x0, y0), (x1, y1)) = (t[k - 1], t[k]);
            y0 + (y1 - y0) * (x - x0) / (x1 - x0)
        }
    }
}

//! The step's response: the film's loads as functions of the new velocities for one set of
//! linear parts (docs/theory.md, "Time stepping"), what the stepper's Newton on the
//! velocities evaluates.

use crate::loads::LoadWeights;
use crate::solve::LinearParts;

/// The film's loads as functions of the new velocities `v` for one cavitation set.
pub enum Response<'a> {
    /// Affine in `v`: `base + v_t d[0] + v_b d[1]` (`none`, `reynolds` and `jfo` with a
    /// fixed set).
    Affine {
        base: [f64; 4],
        d: [[f64; 4]; 2],
        /// `Σ|w_k p_k|` of the base field (the round-off scale of `base`).
        magnitude: [f64; 4],
    },
    /// Gümbel: the clamp of the linear parts.
    Clamp {
        parts: &'a LinearParts,
        w: &'a LoadWeights,
        gas: &'a [f64],
        /// Load derivatives of the unclamped field, `[∂/∂v_t, ∂/∂v_b]`.
        d: [[f64; 4]; 2],
    },
}

impl<'a> Response<'a> {
    pub fn linear(parts: &'a LinearParts, w: &'a LoadWeights) -> Self {
        Self::Affine {
            base: w.apply(&parts.base),
            d: [w.linear(&parts.top), w.linear(&parts.bottom)],
            magnitude: w.magnitude(&parts.base),
        }
    }

    pub fn clamp(parts: &'a LinearParts, w: &'a LoadWeights, gas: &'a [f64]) -> Self {
        let d = [w.linear(&parts.top), w.linear(&parts.bottom)];
        Self::Clamp { parts, w, gas, d }
    }

    /// Loads at `v = 0` (a scale for the Newton tests).
    pub fn base(&self) -> [f64; 4] {
        match self {
            Self::Affine { base, .. } => *base,
            Self::Clamp { parts, w, .. } => w.apply(&parts.base),
        }
    }

    /// `Σ|w_k p_k|` of the field at `v = 0`: the scale of the loads' round-off.
    pub fn magnitude(&self) -> [f64; 4] {
        match self {
            Self::Affine { magnitude, .. } => *magnitude,
            Self::Clamp { parts, w, .. } => w.magnitude(&parts.base),
        }
    }

    /// Loads and their derivatives at `v`; `p`, `pe` are scratch for the clamp.
    pub fn eval(&self, v: [f64; 2], p: &mut [f64], pe: &mut [f64]) -> ([f64; 4], [[f64; 4]; 2]) {
        match self {
            Self::Affine { base, d, .. } => {
                let mut ld = *base;
                for q in 0..4 {
                    ld[q] += v[0] * d[0][q] + v[1] * d[1][q];
                }
                (ld, *d)
            }
            Self::Clamp { parts, w, gas, d } => {
                parts.combine(v, p);
                let mut d = *d;
                for k in 0..p.len() {
                    if p[k] < gas[k] {
                        pe[k] = gas[k];
                        // Clamped nodes do not respond to v.
                        let wk = w.at(k);
                        let (t, b) = (parts.top[k], parts.bottom[k]);
                        for q in 0..4 {
                            d[0][q] -= wk[q] * t;
                            d[1][q] -= wk[q] * b;
                        }
                    } else {
                        pe[k] = p[k];
                    }
                }
                (w.apply(pe), d)
            }
        }
    }
}

//! `gumbel`: Gümbel's clamp. The linear film is solved and `p < p_g` replaced by `p_g` in
//! the load integrals; the end flows come from the linear field (mass-conserving) or, as an
//! option, from the clamped one.

use crate::error::{invalid, Error, Result, Value};

/// Gümbel's clamp: `max(p, p_g)` into `out`, and `flags[k] = p_k < p_g,k`.
pub fn clamp(p: &[f64], gas: &[f64], out: &mut [f64], flags: &mut [bool]) {
    for k in 0..p.len() {
        let below = p[k] < gas[k];
        flags[k] = below;
        out[k] = if below { gas[k] } else { p[k] };
    }
}

/// Zeroes the position sensitivity `dp` at the clamped nodes of `p` (`p < gas`).
pub fn mask_sensitivity(p: &[f64], gas: &[f64], dp: &mut [f64]) {
    for k in 0..p.len() {
        if p[k] < gas[k] {
            dp[k] = 0.0;
        }
    }
}

/// Which pressure field Gümbel's end flows are integrated from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GumbelFlows {
    /// The linear (unclamped) field the equation was solved for: it conserves mass.
    Linear,
    /// The clamped field the loads use: consistent with the loads, not mass-conserving.
    Clamped,
}

impl std::str::FromStr for GumbelFlows {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "linear" => Ok(Self::Linear),
            "clamped" => Ok(Self::Clamped),
            other => Err(invalid(
                "gumbel_flows",
                Value::Name(other.to_string()),
                "must be 'linear' or 'clamped'",
            )),
        }
    }
}

impl GumbelFlows {
    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Clamped => "clamped",
        }
    }
}

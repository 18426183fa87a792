//! The cavitation model, one concept: the choice `Cavitation`, the threshold, and one
//! module per model (`full_film`, `gumbel`, `swift_stieber`, `jfo`).
//!
//! The cavitation threshold is the gas line `p_g(z)`, linear between the end pressures
//! (docs/theory.md). `None` keeps the full (Sommerfeld) film, `Gumbel` solves the linear
//! problem and replaces `p < p_g` by `p_g` in the load integrals, `Reynolds` imposes
//! `p >= p_g` with complementarity, which at the rupture boundary gives `p = p_g` and zero
//! normal gradient; `Jfo` conserves the oil (`jfo`).
//!
//! Two schemes solve a model (`Cavitation::scheme`): the first three are `Superposed`
//! (the pressure is linear in the squeeze velocities for a fixed set of cavitated nodes;
//! `Superposed`'s methods are everything the film solver and the stepper ask of them), the
//! mass-conserving film its own Newton (`jfo`). The only `match` on the choice is here.

pub mod full_film;
pub mod gumbel;
pub mod jfo;
pub mod response;
pub mod swift_stieber;

pub use gumbel::GumbelFlows;
pub use response::Response;

use crate::assemble::Stencil;
use crate::error::{invalid, Error, Result, Value};
use crate::film::FilmInput;
use crate::loads::LoadWeights;
use crate::solve::LinearParts;
use crate::supply::EndSupply;

/// The cavitation model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cavitation {
    /// Full film: negative gauge pressures are kept (an oracle, not physics).
    None,
    /// Half-Sommerfeld style: clamp to the gas line after the linear solve.
    Gumbel,
    /// Swift–Stieber: `p >= p_g` with complementarity.
    Reynolds,
    /// Mass-conserving (JFO / Elrod–Adams): pressure and oil content, cavity at a constant
    /// pressure (see `jfo`).
    Jfo,
}

impl std::str::FromStr for Cavitation {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "none" => Ok(Self::None),
            "gumbel" => Ok(Self::Gumbel),
            "reynolds" => Ok(Self::Reynolds),
            "jfo" => Ok(Self::Jfo),
            other => Err(invalid(
                "cavitation",
                Value::Name(other.to_string()),
                "must be one of 'none', 'gumbel', 'reynolds', 'jfo'",
            )),
        }
    }
}

/// A model solved by superposition: for a fixed set of held nodes the pressure is linear in
/// the squeeze velocities (`LinearParts`); the model says what the set is and how the loads
/// and flows are read from the linear field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Superposed {
    /// `none`: the full film (`full_film`).
    FullFilm,
    /// `gumbel`: the clamp after the linear solve (`gumbel`).
    Gumbel,
    /// `reynolds`: the Swift–Stieber held set (`swift_stieber`).
    SwiftStieber,
}

/// How a model is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheme {
    /// By superposition of linear parts (`Superposed`).
    Superposed(Superposed),
    /// Pressure and oil content in one semismooth Newton (`jfo`), with the equations of
    /// motion in the stepper.
    MassConserving,
}

impl Cavitation {
    /// How this model is solved.
    pub fn scheme(self) -> Scheme {
        match self {
            Self::None => Scheme::Superposed(Superposed::FullFilm),
            Self::Gumbel => Scheme::Superposed(Superposed::Gumbel),
            Self::Reynolds => Scheme::Superposed(Superposed::SwiftStieber),
            Self::Jfo => Scheme::MassConserving,
        }
    }

    /// Whether the model can take `supply`: the mass-conserving film any fill, the
    /// superposed models (a full film between Dirichlet ends) only flooded ends.
    pub fn check_supply(self, supply: &EndSupply) -> Result<()> {
        supply.validate()?;
        match (self.scheme(), supply.starved()) {
            (Scheme::Superposed(_), Some((name, f))) => Err(invalid(
                name,
                f,
                &format!(
                    "a starved end (< 1) needs the mass-conserving film, cavitation = 'jfo' \
                     (it is '{}')",
                    self.name()
                ),
            )),
            _ => Ok(()),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Gumbel => "gumbel",
            Self::Reynolds => "reynolds",
            Self::Jfo => "jfo",
        }
    }
}

/// The pressure below which `Gumbel` and `Reynolds` cavitate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Threshold {
    /// The paper's gas line `p_g(z)`, linear between the end pressures.
    GasLine,
    /// A constant cavity pressure (the `jfo` model's, by default the crankcase pressure):
    /// separates the effect of conservation from that of the threshold.
    CavityPressure,
}

impl std::str::FromStr for Threshold {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "gas_line" => Ok(Self::GasLine),
            "cavity_pressure" => Ok(Self::CavityPressure),
            other => Err(invalid(
                "cavitation_threshold",
                Value::Name(other.to_string()),
                "must be 'gas_line' or 'cavity_pressure'",
            )),
        }
    }
}

impl Threshold {
    pub fn name(self) -> &'static str {
        match self {
            Self::GasLine => "gas_line",
            Self::CavityPressure => "cavity_pressure",
        }
    }
}

/// The cavitation threshold as a half-ring node field: the gas line, or the constant
/// `constant` (Pa) in the interior (the end rows keep their Dirichlet pressures).
pub fn threshold(stencil: &Stencil, input: &FilmInput, constant: Option<f64>) -> Vec<f64> {
    let mut out = vec![0.0; stencil.grid.half_nodes()];
    threshold_into(stencil, input, constant, &mut out);
    out
}

/// `threshold` into the half-ring node field `out` (every node written).
pub fn threshold_into(
    stencil: &Stencil,
    input: &FilmInput,
    constant: Option<f64>,
    out: &mut [f64],
) {
    let g = stencil.grid;
    for i in 0..g.n_half() {
        for j in 0..g.n_z {
            let interior = j > 0 && j + 1 < g.n_z;
            out[g.node(i, j)] = match constant {
                Some(p) if interior => p,
                _ => input.gas_pressure(j as f64 * stencil.dz),
            };
        }
    }
}

/// The superposed models' part of the film solver and the stepper.
impl Superposed {
    /// Whether the model imposes `p >= p_g` on a set of held nodes solved with the pressure
    /// (the linear solves then hold those nodes at the threshold).
    pub fn holds_set(self) -> bool {
        matches!(self, Self::SwiftStieber)
    }

    /// One update of the held set for the linear field `p` of source `f` (see
    /// `swift_stieber::update_held`); whether it changed (never, without a set).
    pub fn update_set(
        self,
        st: &Stencil,
        p: &[f64],
        f: &[f64],
        gas: &[f64],
        p_ends: (f64, f64),
        held: &mut [bool],
    ) -> bool {
        match self {
            Self::SwiftStieber => swift_stieber::update_held(st, p, f, gas, p_ends, held),
            Self::FullFilm | Self::Gumbel => false,
        }
    }

    /// The step's response of the loads to the new velocities for the linear parts of one
    /// held set: affine, or Gümbel's clamp of it.
    pub fn response<'a>(
        self,
        parts: &'a LinearParts,
        w: &'a LoadWeights,
        gas: &'a [f64],
    ) -> Response<'a> {
        match self {
            Self::Gumbel => Response::clamp(parts, w, gas),
            Self::FullFilm | Self::SwiftStieber => Response::linear(parts, w),
        }
    }

    /// The pressure the loads integrate (`out`) and the cavitated nodes (`flags`) of the
    /// linear field `p` with threshold `gas` and held set `held`.
    pub fn load_field(
        self,
        p: &[f64],
        gas: &[f64],
        held: &[bool],
        out: &mut [f64],
        flags: &mut [bool],
    ) {
        match self {
            Self::FullFilm => full_film::load_field(p, out, flags),
            Self::Gumbel => gumbel::clamp(p, gas, out, flags),
            Self::SwiftStieber => swift_stieber::load_field(p, gas, held, out, flags),
        }
    }

    /// The field the end flows are integrated from: the linear field `p`, or for Gümbel
    /// with `GumbelFlows::Clamped` the load field `p_load`.
    pub fn flow_field<'a>(self, p: &'a [f64], p_load: &'a [f64], flows: GumbelFlows) -> &'a [f64] {
        match (self, flows) {
            (Self::Gumbel, GumbelFlows::Clamped) => p_load,
            _ => p,
        }
    }

    /// The sensitivity `dp` of the linear field `p` to a position, as the load field sees
    /// it (Gümbel's clamped nodes sit at the threshold, which does not move with the piston).
    pub fn mask_sensitivity(self, p: &[f64], gas: &[f64], dp: &mut [f64]) {
        match self {
            Self::Gumbel => gumbel::mask_sensitivity(p, gas, dp),
            Self::FullFilm | Self::SwiftStieber => {}
        }
    }
}

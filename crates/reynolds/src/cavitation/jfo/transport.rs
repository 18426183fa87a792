//! The oil fraction a Couette face flux carries (`Transport`): the upwind node's (first
//! order) or a van Leer limited reconstruction from the upwind side (second order where the
//! content is smooth, the upwind node's where it jumps or has an extremum).

use super::problem::{Pair, Problem};
use crate::error::{invalid, Error, Result, Value};

/// How the Couette flux `−(U/2) h θ` of a face takes its oil fraction `θ`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Transport {
    /// `θ` of the upwind node: first order in the axial spacing where the film cavitates.
    #[default]
    Upwind,
    /// `θ_u + ½ L(θ_u − θ_uu, θ_d − θ_u)` with van Leer's limiter `L(a, b) = 2ab/(a + b)`
    /// (`0` when `ab ≤ 0`): second order where `θ` is smooth, the upwind value at a jump or
    /// an extremum; the face value lies between the upwind and downwind nodes' (TVD), so
    /// it stays in `[0, 1]`, and it is 1 exactly in a full film (the Reynolds stencil).
    Limited,
}

impl Transport {
    pub fn name(self) -> &'static str {
        match self {
            Self::Upwind => "upwind",
            Self::Limited => "limited",
        }
    }
}

impl std::str::FromStr for Transport {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "upwind" => Ok(Self::Upwind),
            "limited" => Ok(Self::Limited),
            other => Err(invalid(
                "content_transport",
                Value::Name(other.to_string()),
                "must be one of 'upwind', 'limited'",
            )),
        }
    }
}

/// Van Leer's limited slope `2ab/(a + b)` (0 unless `a`, `b` have one sign) and its partial
/// derivatives in `a` and `b`.
#[inline]
fn van_leer(a: f64, b: f64) -> (f64, f64, f64) {
    if a * b <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let s = a + b;
    let s2 = s * s;
    (2.0 * a * b / s, 2.0 * b * b / s2, 2.0 * a * a / s2)
}

impl Problem<'_> {
    /// The nodes of axial face `f` (between nodes `f` and `f + 1`): downwind, upwind and
    /// the one upwind of that (`None` when the upwind node is a boundary row).
    #[inline]
    pub(super) fn face_nodes(&self, f: usize) -> (usize, usize, Option<usize>) {
        let nz = self.grid().n_z;
        let u = self.upwind(f);
        if u == f + 1 {
            (f, u, (u + 1 < nz).then_some(u + 1))
        } else {
            (f + 1, u, u.checked_sub(1))
        }
    }

    /// The oil fraction of face `f` of column `i` and its derivatives in the oil fractions
    /// of the face's downwind, upwind and far-upwind nodes (`face_nodes`).
    #[inline]
    pub(super) fn face_fill_d(&self, pair: &Pair, i: usize, f: usize) -> (f64, [f64; 3]) {
        let (d, u, uu) = self.face_nodes(f);
        let tu = self.fill(pair, i, u);
        match (self.transport, uu) {
            (Transport::Limited, Some(uu)) => {
                let (td, tuu) = (self.fill(pair, i, d), self.fill(pair, i, uu));
                let (l, la, lb) = van_leer(tu - tuu, td - tu);
                (tu + 0.5 * l, [0.5 * lb, 1.0 + 0.5 * (la - lb), -0.5 * la])
            }
            _ => (tu, [0.0, 1.0, 0.0]),
        }
    }

    /// The oil fraction carried by face `f` of column `i`.
    #[inline]
    pub(super) fn face_fill(&self, pair: &Pair, i: usize, f: usize) -> f64 {
        match self.transport {
            Transport::Upwind => self.fill(pair, i, self.upwind(f)),
            Transport::Limited => self.face_fill_d(pair, i, f).0,
        }
    }

    /// Records the face derivatives at `pair` for the Jacobian columns (`Limited`: the
    /// columns are nonlinear in the content; the Newton step evaluates the residual at its
    /// point before it assembles them).
    pub(super) fn linearize(&self, pair: &Pair) {
        if self.transport == Transport::Upwind {
            return;
        }
        let g = self.grid();
        let nf = g.n_z - 1;
        let mut lin = self.lin.borrow_mut();
        lin.resize(g.n_half() * nf, [0.0; 3]);
        for i in 0..g.n_half() {
            for f in 0..nf {
                lin[i * nf + f] = self.face_fill_d(pair, i, f).1;
            }
        }
    }

    /// `∂θ_f/∂r̂` of node `(i, j)` for the faces `f` whose oil fraction depends on it, as
    /// `(f, derivative)` (at the point of the last residual; `Limited` only).
    pub(super) fn limited_faces(&self, i: usize, j: usize) -> Vec<(usize, f64)> {
        let g = self.grid();
        let nf = g.n_z - 1;
        let lin = self.lin.borrow();
        let dfill = -self.r_ref / self.h[g.node(i, j)];
        let mut out = Vec::with_capacity(4);
        for f in j.saturating_sub(2)..(j + 2).min(nf) {
            let (d, u, uu) = self.face_nodes(f);
            let Some(der) = lin.get(i * nf + f) else {
                continue;
            };
            let mut x = 0.0;
            if d == j {
                x += der[0];
            }
            if u == j {
                x += der[1];
            }
            if uu == Some(j) {
                x += der[2];
            }
            if x != 0.0 {
                out.push((f, x * dfill));
            }
        }
        out
    }
}

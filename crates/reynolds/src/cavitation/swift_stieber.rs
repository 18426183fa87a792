//! `reynolds`: the Swift–Stieber condition `p >= p_g` with complementarity, as a held set
//! of nodes solved with the pressure (the active-set method of the film solver, the
//! held-set iteration of the stepper).

use crate::assemble::Stencil;

/// One primal–dual update of the Swift–Stieber held set (Hintermüller, Ito & Kunisch 2003)
/// for the pressure `p` of the current set: a held node is released when its multiplier
/// `λ = (K p − f)_k` pulls the film up (`λ < 0`), a free node is held when `p < p_g`.
/// Returns whether the set changed. The decision tolerance is round-off of the absolute
/// pressures in play (`p_ends` are the end pressures).
pub fn update_held(
    st: &Stencil,
    p: &[f64],
    f: &[f64],
    gas: &[f64],
    p_ends: (f64, f64),
    held: &mut [bool],
) -> bool {
    let g = st.grid;
    let pscale = p
        .iter()
        .fold(p_ends.0.abs().max(p_ends.1.abs()), |a, &v| a.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let tol = 1e-10 * pscale;
    let mut changed = false;
    for i in 0..g.n_half() {
        for j in 1..g.n_z - 1 {
            let k = g.node(i, j);
            let now = if held[k] {
                st.apply(p, i, j) - f[k] > -tol * st.diagonal(i, j)
            } else {
                p[k] < gas[k] - tol
            };
            if now != held[k] {
                held[k] = now;
                changed = true;
            }
        }
    }
    changed
}

/// The load field of a converged held set: `max(p, p_g)` (free nodes may sit below the
/// threshold by the set's decision tolerance), the held nodes flagged.
pub fn load_field(p: &[f64], gas: &[f64], held: &[bool], out: &mut [f64], flags: &mut [bool]) {
    for k in 0..p.len() {
        out[k] = if p[k] < gas[k] { gas[k] } else { p[k] };
    }
    flags.copy_from_slice(held);
}

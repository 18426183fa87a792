//! `none`: the full (Sommerfeld) film, negative gauge pressures kept (an oracle, not
//! physics): the loads integrate the linear field itself.

/// The load field is the linear field; no node cavitates.
pub fn load_field(p: &[f64], out: &mut [f64], flags: &mut [bool]) {
    out.copy_from_slice(p);
    flags.iter_mut().for_each(|f| *f = false);
}

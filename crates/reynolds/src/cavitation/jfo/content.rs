//! The oil content a mass-conserving film carries from step to step, and its conservative
//! remap onto a new band.

use super::problem::Pair;
use super::Jfo;
use crate::assemble::Stencil;
use crate::error::{invalid, Result};
use crate::film::FilmInput;
use crate::grid::Grid;
use crate::loads::arc;

/// The oil content carried from step to step: content heights `m = θ h` (m) on the
/// half-ring nodes of the band `[0, band_end]` and the last steps' solutions.
#[derive(Debug, Clone, PartialEq)]
pub struct Content {
    /// Half-ring node field of content heights (m); boundary rows hold the boundary content.
    pub m: Vec<f64>,
    /// The band the field lives on (m).
    pub band_end: f64,
    /// The last step's solution (a warm start).
    pub pair: Option<Pair>,
    /// The one before it (to extrapolate the warm start).
    pub previous: Option<Pair>,
}

impl Content {
    /// A flooded band (`θ = 1`) for the film `input`.
    pub fn flooded(st: &Stencil, input: &FilmInput) -> Self {
        Self {
            m: node_film(st, input),
            band_end: input.band_end,
            pair: None,
            previous: None,
        }
    }

    /// From oil fractions `theta` (half-ring node field) and the film `input`.
    pub fn from_fractions(st: &Stencil, input: &FilmInput, theta: &[f64]) -> Result<Self> {
        let g = st.grid;
        if theta.len() != g.half_nodes() {
            return Err(invalid(
                "content",
                theta.len(),
                &format!("must have {} half-ring entries", g.half_nodes()),
            ));
        }
        if let Some(bad) = theta
            .iter()
            .find(|t| !(t.is_finite() && (0.0..=1.0).contains(*t)))
        {
            return Err(invalid("content", bad, "oil fractions must lie in [0, 1]"));
        }
        let h = node_film(st, input);
        let m: Vec<f64> = h.iter().zip(theta).map(|(h, t)| h * t).collect();
        Ok(Self {
            m,
            band_end: input.band_end,
            pair: None,
            previous: None,
        })
    }

    /// Oil fractions `θ = m/h` for the film `input` (the positions the content belongs to).
    pub fn fractions(&self, st: &Stencil, input: &FilmInput) -> Vec<f64> {
        let h = node_film(st, input);
        self.m
            .iter()
            .zip(&h)
            .map(|(m, h)| (m / h).min(1.0))
            .collect()
    }

    /// Carries the content to new positions keeping each node's oil fraction (a jump of the
    /// settling solver must not squeeze oil out of full cells).
    pub fn rescale(&mut self, st: &Stencil, old: &FilmInput, new: &FilmInput) {
        let (h0, h1) = (node_film(st, old), node_film(st, new));
        for k in 0..self.m.len() {
            self.m[k] *= h1[k] / h0[k];
        }
    }
}

/// Film thickness at the half-ring nodes (m).
pub fn node_film(st: &Stencil, input: &FilmInput) -> Vec<f64> {
    let g = st.grid;
    let mut h = vec![0.0; g.half_nodes()];
    for i in 0..g.n_half() {
        for j in 0..g.n_z {
            h[g.node(i, j)] = input.film_cos(st.cos[i], st.cos2[i], j as f64 * st.dz);
        }
    }
    h
}

/// Volume moved by a remap of the content onto a new band (m³, full ring).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Remap {
    /// Into the interior cells through the crown end (> 0 in).
    pub top: f64,
    /// Into the interior cells through the band's lower end (> 0 in; < 0 when the band
    /// shrinks and oil leaves with the moving end).
    pub bottom: f64,
}

/// Remaps `content` conservatively onto the band of `input` (overlap of the old cells' oil
/// fractions times the exact gap, per column); new band beyond the old is filled with the
/// lower boundary's content, oil beyond the new band leaves. Returns the volumes moved
/// across each end.
pub fn remap(st: &Stencil, input: &FilmInput, content: &mut Content, jfo: &Jfo) -> Remap {
    let g = st.grid;
    let nz = g.n_z;
    let (z_old, z_new) = (content.band_end, input.band_end);
    if z_old == z_new {
        return Remap::default();
    }
    let (dz_o, dz_n) = (z_old / (nz - 1) as f64, z_new / (nz - 1) as f64);
    let ring = |i: usize| arc(g, input.radius, i);
    // Pieces of the old band: (from, to, content height, label 0 top / 1 interior / 2 bottom).
    let mut out = Remap::default();
    let mut m_new = vec![0.0; g.half_nodes()];
    for i in 0..g.n_half() {
        let (cos, cos2) = (st.cos[i], st.cos2[i]);
        let h = |z: f64| input.film_cos(cos, cos2, z);
        // The old content as a fraction θ, constant per cell, times the exact gap h(z):
        // a full region maps onto full cells of the new band exactly (h is linear between
        // the profile's stations), so the remap makes no spurious squeeze.
        let mut old: Vec<(f64, f64, f64, u8)> = Vec::with_capacity(nz + 1);
        let (crown, skirt) = (jfo.supply.crown.fraction(i), jfo.supply.skirt.fraction(i));
        old.push((0.0, 0.5 * dz_o, crown, 0));
        for j in 1..nz - 1 {
            let zc = j as f64 * dz_o;
            let theta = content.m[g.node(i, j)] / h(zc);
            old.push((zc - 0.5 * dz_o, zc + 0.5 * dz_o, theta, 1));
        }
        old.push((z_old - 0.5 * dz_o, z_old, skirt, 2));
        if z_new > z_old {
            // The band the lower end uncovers holds the supply there.
            old.push((z_old, z_new, skirt, 2));
        }
        // Pieces of the new band: label 0 top / 1 interior (cell j) / 2 bottom / 3 outside.
        let new_piece = |z: f64| -> (u8, usize) {
            if z < 0.5 * dz_n {
                (0, 0)
            } else if z < z_new - 0.5 * dz_n {
                (1, ((z / dz_n) + 0.5).floor() as usize)
            } else if z < z_new {
                (2, nz - 1)
            } else {
                (3, nz)
            }
        };
        let mut edges: Vec<f64> = vec![0.5 * dz_n, z_new - 0.5 * dz_n, z_new];
        edges.extend((1..nz - 1).map(|j| (j as f64 + 0.5) * dz_n));
        let (mut to_int_top, mut from_int_top, mut to_int_bot, mut from_int_bot) =
            (0.0, 0.0, 0.0, 0.0);
        for &(a, b, theta, label) in &old {
            // Split [a, b) at the new cell edges.
            let mut cuts: Vec<f64> = edges.iter().copied().filter(|&e| e > a && e < b).collect();
            cuts.push(a);
            cuts.push(b);
            cuts.sort_by(f64::total_cmp);
            for w in cuts.windows(2) {
                let (lo, hi) = (w[0], w[1]);
                if hi <= lo {
                    continue;
                }
                let vol = theta * h(0.5 * (lo + hi)) * (hi - lo);
                let (nl, j) = new_piece(0.5 * (lo + hi));
                match (label, nl) {
                    (_, 1) => {
                        m_new[g.node(i, j)] += vol;
                        match label {
                            0 => to_int_top += vol,
                            2 => to_int_bot += vol,
                            _ => {}
                        }
                    }
                    (1, 0) => from_int_top += vol,
                    (1, _) => from_int_bot += vol,
                    _ => {}
                }
            }
        }
        out.top += ring(i) * (to_int_top - from_int_top);
        out.bottom += ring(i) * (to_int_bot - from_int_bot);
        m_new[g.node(i, 0)] = crown * h(0.0);
        m_new[g.node(i, nz - 1)] = skirt * h(z_new);
        for j in 1..nz - 1 {
            m_new[g.node(i, j)] /= dz_n;
        }
    }
    content.m = m_new;
    content.band_end = z_new;
    out
}

/// Oil volume in the interior cells of content field `m` on the band `[0, band_end]` (m³,
/// full ring; `radius` in m).
pub fn volume(g: Grid, radius: f64, band_end: f64, m: &[f64]) -> f64 {
    let dz = band_end / (g.n_z - 1) as f64;
    let mut v = 0.0;
    for i in 0..g.n_half() {
        let mut col = 0.0;
        for j in 1..g.n_z - 1 {
            col += m[g.node(i, j)];
        }
        v += arc(g, radius, i) * dz * col;
    }
    v
}

/// The derivative of `remap` (the content it leaves on the band of `input`) along four
/// perturbations at once: `dm[k][c]` of the content `m` (on the band `band_old`, at the
/// positions of `input`) and `de[c]` of the positions (m), exact: the remap is linear in
/// `m` and, with the band ends prescribed, its pieces are fixed; the positions enter
/// through `θ = m/h(z_j)` and the gap `h` it is multiplied by. Returns the perturbations
/// of the remapped content (boundary rows: the supply's fraction of `∂h`).
pub fn remap_tangent(
    st: &Stencil,
    input: &FilmInput,
    m: &[f64],
    band_old: f64,
    dm: &[[f64; 4]],
    de: &[[f64; 2]; 4],
    jfo: &Jfo,
) -> Vec<[f64; 4]> {
    let g = st.grid;
    let nz = g.n_z;
    let z_new = input.band_end;
    let l = input.piston_length;
    if band_old == z_new {
        return dm.to_vec();
    }
    let mut out = vec![[0.0; 4]; g.half_nodes()];
    let (dz_o, dz_n) = (band_old / (nz - 1) as f64, z_new / (nz - 1) as f64);
    // The new band's cell edges, sorted; a piece of the old band is cut at those inside it.
    let mut edges: Vec<f64> = vec![0.5 * dz_n, z_new - 0.5 * dz_n, z_new];
    edges.extend((1..nz - 1).map(|j| (j as f64 + 0.5) * dz_n));
    edges.sort_by(f64::total_cmp);
    // Old pieces (from, to, old interior node or none), as in `remap`.
    let mut pieces: Vec<(f64, f64, Option<usize>)> = Vec::with_capacity(nz + 1);
    pieces.push((0.0, 0.5 * dz_o, None));
    for j in 1..nz - 1 {
        let zc = j as f64 * dz_o;
        pieces.push((zc - 0.5 * dz_o, zc + 0.5 * dz_o, Some(j)));
    }
    pieces.push((band_old - 0.5 * dz_o, band_old, None));
    if z_new > band_old {
        pieces.push((band_old, z_new, None));
    }
    // The overlaps (from, to, new interior node, old piece), the same for every column.
    let mut overlaps: Vec<(f64, f64, usize, usize)> = Vec::with_capacity(2 * nz + 4);
    for (q, &(a, b, _)) in pieces.iter().enumerate() {
        let mut lo = a;
        for &e in edges
            .iter()
            .filter(|&&e| e > a && e < b)
            .chain(std::iter::once(&b))
        {
            let zm = 0.5 * (lo + e);
            // Interior cells of the new band only (the others carry no unknown).
            if e > lo && zm >= 0.5 * dz_n && zm < z_new - 0.5 * dz_n {
                overlaps.push((lo, e, ((zm / dz_n) + 0.5).floor() as usize, q));
            }
            lo = e;
        }
    }
    let mut theta = vec![(0.0, [0.0; 4]); pieces.len()];
    for i in 0..g.n_half() {
        let (cos, cos2) = (st.cos[i], st.cos2[i]);
        let h = |z: f64| input.film_cos(cos, cos2, z);
        let dh = |z: f64, c: usize| -(de[c][0] * (1.0 - z / l) + de[c][1] * z / l) * cos;
        let (crown, skirt) = (jfo.supply.crown.fraction(i), jfo.supply.skirt.fraction(i));
        for (q, &(_, _, node)) in pieces.iter().enumerate() {
            theta[q] = match node {
                Some(j) => {
                    let (k, zc) = (g.node(i, j), j as f64 * dz_o);
                    let hc = h(zc);
                    let mut d = [0.0; 4];
                    for (c, x) in d.iter_mut().enumerate() {
                        *x = dm[k][c] / hc - m[k] * dh(zc, c) / (hc * hc);
                    }
                    (m[k] / hc, d)
                }
                None => (if q == 0 { crown } else { skirt }, [0.0; 4]),
            };
        }
        for &(lo, hi, j, q) in &overlaps {
            let zm = 0.5 * (lo + hi);
            let (t, dt) = theta[q];
            let hm = h(zm);
            let k = g.node(i, j);
            for c in 0..4 {
                out[k][c] += (dt[c] * hm + t * dh(zm, c)) * (hi - lo) / dz_n;
            }
        }
        for c in 0..4 {
            out[g.node(i, 0)][c] = crown * dh(0.0, c);
            out[g.node(i, nz - 1)][c] = skirt * dh(z_new, c);
        }
    }
    out
}

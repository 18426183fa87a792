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
    /// A flooded band (fill 1) for the film `input`.
    pub fn flooded(st: &Stencil, input: &FilmInput) -> Self {
        Self {
            m: node_film(st, input),
            band_end: input.band_end,
            pair: None,
            previous: None,
        }
    }

    /// From oil fractions `fill` (half-ring node field) and the film `input`.
    pub fn from_fractions(st: &Stencil, input: &FilmInput, fill: &[f64]) -> Result<Self> {
        let g = st.grid;
        if fill.len() != g.half_nodes() {
            return Err(invalid(
                "content",
                fill.len(),
                &format!("must have {} half-ring entries", g.half_nodes()),
            ));
        }
        if let Some(bad) = fill
            .iter()
            .find(|t| !(t.is_finite() && (0.0..=1.0).contains(*t)))
        {
            return Err(invalid("content", bad, "oil fractions must lie in [0, 1]"));
        }
        let h = node_film(st, input);
        let m: Vec<f64> = h.iter().zip(fill).map(|(h, f)| h * f).collect();
        Ok(Self {
            m,
            band_end: input.band_end,
            pair: None,
            previous: None,
        })
    }

    /// Oil fractions (fills `m/h`) for the film `input` (the positions the content belongs to).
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

/// Where a stretch of the band lay before a remap and where it lies after.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Old {
    /// The crown's boundary half-cell (its content: the crown supply).
    Top,
    /// Interior cell `j` of the old band.
    Cell(usize),
    /// The lower boundary half-cell, or the band the lower end uncovers (the skirt supply).
    Bottom,
}

/// The new band's part a stretch falls into.
#[derive(Debug, Clone, Copy, PartialEq)]
enum New {
    Top,
    Cell(usize),
    Bottom,
    /// Beyond the new band's end (the oil leaves with the moving end).
    Outside,
}

/// The stretches `[lo, hi)` of the old band ∪ new band on which the old cell, the new cell
/// and the gap's linear piece are all one: cut at the old and new cells' edges and at the
/// breakpoints of the skirt's and the bore's profiles (the same for every ring column, as
/// the gap is `C − e(z) cos θ + δ(z) + δ_b(s + z) + δ₂ cos 2θ`). On each stretch the gap is
/// linear in `z`, so its midpoint value times the length is its exact integral.
fn stretches(nz: usize, z_old: f64, input: &FilmInput) -> Vec<(f64, f64, Old, New)> {
    let z_new = input.band_end;
    let (dz_o, dz_n) = (z_old / (nz - 1) as f64, z_new / (nz - 1) as f64);
    let z_max = z_old.max(z_new);
    let mut cuts: Vec<f64> = Vec::with_capacity(2 * nz + 8);
    cuts.extend([0.0, z_old, z_new]);
    cuts.extend((0..nz - 1).map(|j| (j as f64 + 0.5) * dz_o));
    cuts.extend((0..nz - 1).map(|j| (j as f64 + 0.5) * dz_n));
    cuts.extend(input.profile.breakpoints(z_max));
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let old_of = |z: f64| -> Old {
        if z < 0.5 * dz_o {
            Old::Top
        } else if z < z_old - 0.5 * dz_o {
            Old::Cell(((z / dz_o) + 0.5).floor() as usize)
        } else {
            Old::Bottom
        }
    };
    let new_of = |z: f64| -> New {
        if z < 0.5 * dz_n {
            New::Top
        } else if z < z_new - 0.5 * dz_n {
            New::Cell(((z / dz_n) + 0.5).floor() as usize)
        } else if z < z_new {
            New::Bottom
        } else {
            New::Outside
        }
    };
    cuts.windows(2)
        .filter(|w| w[1] > w[0] && w[0] < z_max)
        .map(|w| {
            let zm = 0.5 * (w[0] + w[1]);
            (w[0], w[1], old_of(zm), new_of(zm))
        })
        .collect()
}

/// Remaps `content` conservatively onto the band of `input`: each old interior cell's oil
/// (`m_j Δz`, what `volume` counts) is shared among the stretches it is cut into in
/// proportion to the exact gap integral over each (a constant oil fraction per old cell,
/// times the gap), so the remap makes and loses no oil whatever the profile; the new band
/// beyond the old is filled with the lower boundary's supply, oil beyond the new band
/// leaves. Returns the volumes moved across each end.
pub fn remap(st: &Stencil, input: &FilmInput, content: &mut Content, jfo: &Jfo) -> Remap {
    let g = st.grid;
    let nz = g.n_z;
    let (z_old, z_new) = (content.band_end, input.band_end);
    if z_old == z_new {
        return Remap::default();
    }
    let (dz_o, dz_n) = (z_old / (nz - 1) as f64, z_new / (nz - 1) as f64);
    let pieces = stretches(nz, z_old, input);
    let mut out = Remap::default();
    let mut m_new = vec![0.0; g.half_nodes()];
    let mut cell_gap = vec![0.0; nz];
    let mut gap = vec![0.0; pieces.len()];
    for i in 0..g.n_half() {
        let (cos, cos2) = (st.cos[i], st.cos2[i]);
        let h = |z: f64| input.film_cos(cos, cos2, z);
        cell_gap.fill(0.0);
        for (q, &(lo, hi, old, _)) in pieces.iter().enumerate() {
            gap[q] = h(0.5 * (lo + hi)) * (hi - lo);
            if let Old::Cell(j) = old {
                cell_gap[j] += gap[q];
            }
        }
        let (crown, skirt) = (jfo.supply.crown.fraction(i), jfo.supply.skirt.fraction(i));
        let (mut to_int_top, mut from_int_top, mut to_int_bot, mut from_int_bot) =
            (0.0, 0.0, 0.0, 0.0);
        for (q, &(_, _, old, new)) in pieces.iter().enumerate() {
            let vol = match old {
                Old::Top => crown * gap[q],
                Old::Cell(j) => content.m[g.node(i, j)] * dz_o * gap[q] / cell_gap[j],
                Old::Bottom => skirt * gap[q],
            };
            match (old, new) {
                (_, New::Cell(k)) => {
                    m_new[g.node(i, k)] += vol;
                    match old {
                        Old::Top => to_int_top += vol,
                        Old::Bottom => to_int_bot += vol,
                        Old::Cell(_) => {}
                    }
                }
                (Old::Cell(_), New::Top) => from_int_top += vol,
                (Old::Cell(_), _) => from_int_bot += vol,
                _ => {}
            }
        }
        let ring = arc(g, input.radius, i);
        out.top += ring * (to_int_top - from_int_top);
        out.bottom += ring * (to_int_bot - from_int_bot);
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
/// `m` and, with the band ends prescribed, its stretches are fixed; the positions enter
/// through the gap integrals that share each old cell's oil (`m_j Δz · G_q / G_j`) and
/// that the supply's fractions multiply. Returns the perturbations of the remapped content
/// (boundary rows: the supply's fraction of `∂h`).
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
    let pieces = stretches(nz, band_old, input);
    let mut cell_gap = vec![(0.0, [0.0; 4]); nz];
    let mut gap = vec![(0.0, [0.0; 4]); pieces.len()];
    for i in 0..g.n_half() {
        let (cos, cos2) = (st.cos[i], st.cos2[i]);
        let h = |z: f64| input.film_cos(cos, cos2, z);
        let dh = |z: f64, c: usize| -(de[c][0] * (1.0 - z / l) + de[c][1] * z / l) * cos;
        cell_gap.fill((0.0, [0.0; 4]));
        for (q, &(lo, hi, old, _)) in pieces.iter().enumerate() {
            let zm = 0.5 * (lo + hi);
            let mut d = [0.0; 4];
            for (c, x) in d.iter_mut().enumerate() {
                *x = dh(zm, c) * (hi - lo);
            }
            gap[q] = (h(zm) * (hi - lo), d);
            if let Old::Cell(j) = old {
                cell_gap[j].0 += gap[q].0;
                for c in 0..4 {
                    cell_gap[j].1[c] += d[c];
                }
            }
        }
        let (crown, skirt) = (jfo.supply.crown.fraction(i), jfo.supply.skirt.fraction(i));
        for (q, &(_, _, old, new)) in pieces.iter().enumerate() {
            // Interior cells of the new band only (the others carry no unknown).
            let New::Cell(kn) = new else { continue };
            let k = g.node(i, kn);
            let (gq, dgq) = gap[q];
            for c in 0..4 {
                let d = match old {
                    Old::Top => crown * dgq[c],
                    Old::Bottom => skirt * dgq[c],
                    Old::Cell(j) => {
                        let ko = g.node(i, j);
                        let (gj, dgj) = cell_gap[j];
                        dz_o * (dm[ko][c] * gq / gj
                            + m[ko] * (dgq[c] * gj - gq * dgj[c]) / (gj * gj))
                    }
                };
                out[k][c] += d / dz_n;
            }
        }
        for c in 0..4 {
            out[g.node(i, 0)][c] = crown * dh(0.0, c);
            out[g.node(i, nz - 1)][c] = skirt * dh(z_new, c);
        }
    }
    out
}

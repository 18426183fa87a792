//! The mass-conserving film against the full film where nothing cavitates, the exact
//! steady 1-D JFO solution of a converging–diverging gap, and the exact oscillating-squeeze
//! solution; conservation to round-off.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use reynolds::cavitation::jfo::Jfo;
use reynolds::solve::never;
use reynolds::{Cavitation, FilmInput, FilmSolver, Grid, Method, Profile};

const R: f64 = 11.5e-3;
const C: f64 = 4e-6;
const MU: f64 = 5e-3;
const L: f64 = 22e-3;

fn busy() -> FilmInput {
    FilmInput {
        radius: R,
        clearance: C,
        viscosity: MU,
        piston_length: L,
        band_end: 20e-3,
        pin_z: 11e-3,
        e_top: 0.3 * C,
        e_bottom: -0.2 * C,
        de_top: 0.0,
        de_bottom: 0.0,
        sliding_speed: -2.5,
        p_top: 9e5,
        p_bottom: 1.148e5,
        profile: Profile::default(),
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// With nothing cavitated (a cavity pressure far below the film's), the mass-conserving
/// film is the full film: steady and for one implicit squeeze step from a flooded band.
#[test]
fn without_cavitation_jfo_is_the_full_film() {
    let g = Grid::new(48, 16).unwrap();
    let mut none = FilmSolver::new(g, Cavitation::None, Method::Direct).unwrap();
    let mut jfo = FilmSolver::new(g, Cavitation::Jfo, Method::Auto).unwrap();
    let deep = Jfo {
        cavity_pressure: Some(0.0),
        supply: reynolds::EndSupply::FLOODED,
        ..Jfo::default()
    };
    for (de_top, de_bottom, dt) in [(0.0, 0.0, None), (3e-6, -5e-6, Some(4.6e-5))] {
        let mut inp = busy();
        // Slow sliding: the full film stays above absolute zero everywhere.
        inp.sliding_speed = -0.1;
        inp.de_top = de_top;
        inp.de_bottom = de_bottom;
        let a = none.solve(&inp).unwrap();
        let b = jfo.solve_jfo(&inp, &deep, None, dt, &never).unwrap();
        assert_eq!(b.cavitated_fraction, 0.0);
        let (la, lb) = (a.loads, b.loads);
        for (x, y) in [
            (la.force, lb.force),
            (la.moment, lb.moment),
            (la.friction_force, lb.friction_force),
            (la.friction_moment, lb.friction_moment),
        ] {
            assert!(rel(y, x) < 1e-10, "{x} vs {y}");
        }
        let oil = b.oil.unwrap();
        assert!(oil.content.iter().all(|&t| t == 1.0));
        // The conservative face flows close the balance to round-off of the flows.
        let scale = la.flow_top.abs();
        assert!(
            oil.mass_residual.abs() < 1e-12 * scale,
            "{}",
            oil.mass_residual
        );
    }
}

/// Gap of an axisymmetric barrelled skirt: `C + H ((z − z_c)/ℓ)²`, tabulated finely (the
/// profile is piecewise linear by definition; the oracle integrates the same table).
fn barrel(height: f64, crest: f64, n: usize) -> Profile {
    let ell = crest.max(L - crest);
    let table: Vec<(f64, f64)> = (0..=n)
        .map(|k| {
            let z = L * k as f64 / n as f64;
            (z, height * ((z - crest) / ell).powi(2))
        })
        .collect();
    Profile {
        table: table.into(),
        ovality: 0.0,
        ..Default::default()
    }
}

/// A crown relief `d (1 − z/l)` on `[0, l]` and a bore taper, so that the gap has kinks
/// inside cells (the skirt's at `l`, the bore's where its table turns).
fn relieved(depth: f64, length: f64, crown: f64) -> Profile {
    Profile {
        table: vec![(0.0, depth), (length, 0.0), (L, 0.0)].into(),
        ovality: 0.3e-6,
        bore: reynolds::Bore::new(vec![(0.0, 0.0), (9e-3, 0.0), (40e-3, 1.5e-6)]),
        crown,
    }
}

/// The remap onto a band whose lower end moved, on profiled gaps (a relief with its kink
/// inside a cell, a bore taper, a barrel): (1) the oil it leaves on the new band's interior
/// cells is the old interior oil plus the volumes it reports moved across the ends, to
/// round-off (a conservation law: before, the gap at the pieces' midpoints times the node
/// fraction made oil wherever the gap is not linear over a cell); (2) a uniform oil fraction
/// `θ₀` (the old cells holding `θ₀ ∫ h`, both supplies `θ₀`) is carried exactly: each new
/// cell holds `θ₀ ∫ h` over itself, the integral taken here between the kinks the test
/// puts into the geometry.
#[test]
fn the_remap_conserves_oil_on_a_profiled_gap() {
    use reynolds::assemble::Stencil;
    use reynolds::cavitation::jfo::{self, Content};
    use reynolds::{EndFill, EndSupply};
    let grid = Grid::new(24, 8).unwrap();
    let nz = grid.n_z;
    // Each profile with the gap's kinks as this test knows them (the relief's end, the
    // bore's turn seen from the crown, the barrel's stations).
    let barrel_kinks: Vec<f64> = (1..40).map(|k| L * k as f64 / 40.0).collect();
    let profiles = [
        (
            "relief 1 µm × 3 mm",
            relieved(1e-6, 3e-3, 2e-3),
            vec![3e-3, 7e-3],
        ),
        (
            "relief 2 µm × 0.5 mm",
            relieved(2e-6, 0.5e-3, 5e-3),
            vec![0.5e-3, 4e-3],
        ),
        ("barrel 1 µm", barrel(1e-6, 13.75e-3, 40), barrel_kinks),
    ];
    let fill0 = 0.8;
    for (name, profile, kinks) in profiles {
        for (old, new) in [(19e-3, 20.3e-3), (20.3e-3, 19.1e-3), (21.9e-3, 14e-3)] {
            let at = |band: f64| FilmInput {
                band_end: band,
                profile: profile.clone(),
                ..busy()
            };
            let target = at(new);
            let st = Stencil::new(grid, &target);
            let model = |f: f64| Jfo {
                supply: EndSupply {
                    crown: EndFill::Fraction(f),
                    skirt: EndFill::Fraction(f),
                },
                ..Jfo::default()
            };
            // (1) A part-filled content with starved ends.
            let n = grid.half_nodes();
            let h = jfo::node_film(&st, &at(old));
            let m: Vec<f64> = (0..n)
                .map(|k| h[k] * (0.3 + 0.7 * (k as f64 * 0.37).sin().abs()))
                .collect();
            let mut content = Content {
                m: m.clone(),
                band_end: old,
                pair: None,
                previous: None,
            };
            let moved = jfo::remap(&st, &target, &mut content, &model(0.6));
            let v_old = jfo::volume(grid, R, old, &m);
            let v_new = jfo::volume(grid, R, new, &content.m);
            let err = (v_new - v_old - moved.top - moved.bottom).abs() / v_old;
            // Achieved ≤ 3e-16 (round-off of sums of ~10² terms); a margin of 100.
            assert!(err < 1e-13, "{name}, {old} -> {new}: balance {err:e}");
            assert!(
                moved.bottom.abs() > 1e-3 * v_old,
                "{name}: the end must move oil"
            );
            // (2) A uniform fraction, the cells' gap integrals by the trapezoid rule between
            // the kinks (exact: the gap is linear between them).
            let integral = |i: usize, a: f64, b: f64| -> f64 {
                let mut z: Vec<f64> = kinks.iter().copied().filter(|&k| k > a && k < b).collect();
                z.push(a);
                z.push(b);
                z.sort_by(f64::total_cmp);
                let h = |z: f64| target.film_cos(st.cos[i], st.cos2[i], z);
                z.windows(2)
                    .map(|w| 0.5 * (h(w[0]) + h(w[1])) * (w[1] - w[0]))
                    .sum()
            };
            let (dz_o, dz_n) = (old / (nz - 1) as f64, new / (nz - 1) as f64);
            let mut m0 = vec![0.0; n];
            for i in 0..grid.n_half() {
                for j in 1..nz - 1 {
                    let zc = j as f64 * dz_o;
                    m0[grid.node(i, j)] =
                        fill0 * integral(i, zc - 0.5 * dz_o, zc + 0.5 * dz_o) / dz_o;
                }
            }
            let mut content = Content {
                m: m0,
                band_end: old,
                pair: None,
                previous: None,
            };
            jfo::remap(&st, &target, &mut content, &model(fill0));
            let mut worst: f64 = 0.0;
            for i in 0..grid.n_half() {
                for j in 1..nz - 1 {
                    let zc = j as f64 * dz_n;
                    let want = fill0 * integral(i, zc - 0.5 * dz_n, zc + 0.5 * dz_n) / dz_n;
                    worst = worst.max(rel(content.m[grid.node(i, j)], want));
                }
            }
            // The fine rule's error at a kink is ~ (slope jump) dz²: achieved 1e-11 or
            // less; a margin of ~10.
            assert!(
                worst < 1e-10,
                "{name}, {old} -> {new}: uniform fraction {worst:e}"
            );
            eprintln!("{name}, {old} -> {new}: balance {err:.1e}, uniform {worst:.1e}");
        }
    }
}

/// The exact steady 1-D JFO solution of a slider moving at `u` (> 0, toward `+z`) over the
/// gap `h(z)`, gauge end pressures `p_in`, `p_out` (a single cavity): the flux per unit
/// width `q` (m²/s), rupture and reformation stations and the pressure at `z`.
struct Exact1d {
    z: Vec<f64>,
    i2: Vec<f64>,
    i3: Vec<f64>,
    q: f64,
    x_r: f64,
    x_f: f64,
    mu: f64,
    u: f64,
    p_in: f64,
    p_out: f64,
}

impl Exact1d {
    fn new(h: impl Fn(f64) -> f64, len: f64, u: f64, mu: f64, p_in: f64, p_out: f64) -> Self {
        let n = 400_000;
        let z: Vec<f64> = (0..=n).map(|k| len * k as f64 / n as f64).collect();
        let (mut i2, mut i3) = (vec![0.0; n + 1], vec![0.0; n + 1]);
        for k in 1..=n {
            let (a, b) = (h(z[k - 1]), h(z[k]));
            let dz = z[k] - z[k - 1];
            i2[k] = i2[k - 1] + 0.5 * dz * (a.powi(-2) + b.powi(-2));
            i3[k] = i3[k - 1] + 0.5 * dz * (a.powi(-3) + b.powi(-3));
        }
        let p1 = |k: usize, q: f64| p_in + 6.0 * mu * u * i2[k] - 12.0 * mu * q * i3[k];
        let q_ff = (p_in - p_out + 6.0 * mu * u * i2[n]) / (12.0 * mu * i3[n]);
        let full = (0..=n).all(|k| p1(k, q_ff) >= 0.0);
        let (q, kr) = if full {
            (q_ff, n)
        } else {
            (1..=n)
                .map(|k| ((p_in + 6.0 * mu * u * i2[k]) / (12.0 * mu * i3[k]), k))
                .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
        };
        // Reformation: the last zero of the pressure integrated back from the outlet.
        let p2 =
            |k: usize| p_out - 6.0 * mu * u * (i2[n] - i2[k]) + 12.0 * mu * q * (i3[n] - i3[k]);
        let mut kf = n;
        if !full {
            while kf > kr && p2(kf - 1) >= 0.0 {
                kf -= 1;
            }
        }
        Self {
            x_r: z[kr],
            x_f: z[kf],
            z,
            i2,
            i3,
            q,
            mu,
            u,
            p_in,
            p_out,
        }
    }

    fn pressure(&self, x: f64) -> f64 {
        let n = self.z.len() - 1;
        let k = ((x / self.z[n]) * n as f64).round() as usize;
        let (mu, u, q) = (self.mu, self.u, self.q);
        if x <= self.x_r {
            self.p_in + 6.0 * mu * u * self.i2[k] - 12.0 * mu * q * self.i3[k]
        } else if x < self.x_f {
            0.0
        } else {
            self.p_out - 6.0 * mu * u * (self.i2[n] - self.i2[k])
                + 12.0 * mu * q * (self.i3[n] - self.i3[k])
        }
    }
}

/// An untilted barrelled piston sliding up (the bore carries oil toward `+z` in the piston's
/// frame) is the 1-D JFO slider: rupture in the diverging gap, the flux carried unchanged
/// through the cavity, reformation where the outlet pressure closes it. Against the exact
/// solution: flux, pressure and the cavity's ends, converging with the grid.
#[test]
fn steady_axisymmetric_barrel_matches_the_exact_1d_solution() {
    let (height, crest) = (2e-6, 0.3 * L);
    let profile = barrel(height, crest, 220);
    let p_amb = 1.0e5;
    let u_piston = -5.0; // the piston moves up: oil is dragged toward +z relative to it
    let h = |z: f64| C + profile.axial(z);
    let ex = Exact1d::new(h, L, -u_piston, MU, p_amb, p_amb);
    assert!(
        ex.x_f > ex.x_r + 1e-3,
        "a real cavity: {} .. {}",
        ex.x_r,
        ex.x_f
    );
    let mut errs = Vec::new();
    for nz in [56, 111, 221] {
        let g = Grid::new(8, nz).unwrap();
        let mut s = FilmSolver::new(g, Cavitation::Jfo, Method::Banded).unwrap();
        let mut inp = busy();
        inp.e_top = 0.0;
        inp.e_bottom = 0.0;
        inp.band_end = L;
        inp.sliding_speed = u_piston;
        inp.p_top = p_amb;
        inp.p_bottom = p_amb;
        inp.profile = profile.clone();
        let jfo = Jfo {
            cavity_pressure: Some(0.0),
            supply: reynolds::EndSupply::FLOODED,
            ..Jfo::default()
        };
        let sol = s.solve_jfo(&inp, &jfo, None, None, &never).unwrap();
        let oil = sol.oil.as_ref().unwrap();
        let q = oil.face_flows.0 / (2.0 * std::f64::consts::PI * R);
        let dz = L / (nz - 1) as f64;
        let p_max = (0..nz)
            .map(|j| ex.pressure(j as f64 * dz))
            .fold(0.0, f64::max);
        let p_err = (0..nz)
            .map(|j| (sol.pressure[j] - ex.pressure(j as f64 * dz)).abs())
            .fold(0.0, f64::max)
            / p_max;
        // Cavity ends from the content of column 0.
        let cav: Vec<usize> = (1..nz - 1).filter(|&j| oil.content[j] < 1.0).collect();
        let (zr, zf) = (cav[0] as f64 * dz, *cav.last().unwrap() as f64 * dz);
        assert!((zr - ex.x_r).abs() < 1.5 * dz, "rupture {zr} vs {}", ex.x_r);
        assert!(
            (zf - ex.x_f).abs() < 1.5 * dz,
            "reformation {zf} vs {}",
            ex.x_f
        );
        // In the cavity the oil is carried by the Couette flux alone: θ h = 2q/U.
        for &j in &cav[1..cav.len() - 1] {
            let th = 2.0 * ex.q / (-u_piston * h(j as f64 * dz));
            assert!(
                (oil.content[j] - th).abs() < 0.02,
                "θ at {j}: {} vs {th}",
                oil.content[j]
            );
        }
        assert!(oil.mass_residual.abs() < 1e-12 * oil.face_flows.0.abs());
        errs.push((rel(q, ex.q), p_err));
        eprintln!(
            "n_z {nz}: flux error {:.2e}, pressure error {:.2e}",
            rel(q, ex.q),
            p_err
        );
    }
    // First order at the cavity's ends: halving Δz at least ~halves the errors.
    for w in errs.windows(2) {
        assert!(w[1].0 < 0.7 * w[0].0 || w[1].0 < 1e-4, "{errs:?}");
        assert!(w[1].1 < 0.7 * w[0].1, "{errs:?}");
    }
    // Achieved at n_z = 221: flux 1.7e-6, pressure 1.3e-4 of the peak (margins 3× and 2.3×).
    assert!(errs[2].0 < 5e-6 && errs[2].1 < 3e-4, "{errs:?}");
}

/// The exact solution of the oscillating parallel squeeze (1-D, both ends flooded at `P_a`
/// above the cavity pressure, gap `h(t) = 1 − ½ cos 2πt`, `L = 1`, `μ = 1/12`,
/// `P_a = ½`, the problem class of Optasanu & Bonneau 2000 used by Ausas et al. 2009):
/// full film until `3μḣL²/(2h³) = P_a`; a rupture front `a_R = √(P_a h³/(6μḣ))` while it
/// recedes; then reformation `ȧ = [h² P_a/(12μa) − ḣ a/(2h)] / (1 − H_s(a)/h)` with the
/// content `H_s(a)` the swept point kept, until the cavity collapses. `a` is the width of
/// the full film from each end. Returns `(t_onset, t_min, a_min, t_collapse, a(t))`.
fn squeeze_exact() -> (f64, f64, f64, f64, impl Fn(f64) -> Option<f64>) {
    use std::f64::consts::PI;
    let (mu, pa, len) = (1.0 / 12.0, 0.5, 1.0);
    let h = |t: f64| 1.0 - 0.5 * (2.0 * PI * t).cos();
    let hd = |t: f64| PI * (2.0 * PI * t).sin();
    let hdd = |t: f64| 2.0 * PI * PI * (2.0 * PI * t).cos();
    let bisect = |f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64| {
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if f(a) * f(m) <= 0.0 {
                b = m;
            } else {
                a = m;
            }
        }
        0.5 * (a + b)
    };
    let t_on = bisect(
        &|t| 3.0 * mu * hd(t) * len * len / (2.0 * h(t).powi(3)) - pa,
        1e-6,
        0.25,
    );
    let t_min = bisect(&|t| 3.0 * hd(t).powi(2) - h(t) * hdd(t), t_on + 1e-9, 0.25);
    let a_r = move |t: f64| (pa * h(t).powi(3) / (6.0 * mu * hd(t))).sqrt();
    let a_min = a_r(t_min);
    // Content left at a swept point: the gap when the receding front passed it.
    let h_s = move |a: f64| {
        let ts = bisect(&|t| a_r(t) - a, t_on, t_min);
        h(ts)
    };
    let rate = move |t: f64, a: f64| {
        (h(t).powi(2) * pa / (12.0 * mu * a) - hd(t) * a / (2.0 * h(t))) / (1.0 - h_s(a) / h(t))
    };
    let (dt, mut t, mut a) = (2e-6, t_min + 1e-6, a_min);
    let mut traj = vec![(t, a)];
    while a < 0.5 * len && t < 0.5 {
        let k1 = rate(t, a);
        let k2 = rate(t + 0.5 * dt, (a + 0.5 * dt * k1).min(0.5));
        let k3 = rate(t + 0.5 * dt, (a + 0.5 * dt * k2).min(0.5));
        let k4 = rate(t + dt, (a + dt * k3).min(0.5));
        a += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        t += dt;
        traj.push((t, a));
    }
    let t_col = t;
    let a_of = move |tt: f64| -> Option<f64> {
        if tt <= t_on || tt >= t_col {
            None
        } else if tt <= t_min {
            Some(a_r(tt))
        } else {
            let k = traj.partition_point(|p| p.0 < tt).min(traj.len() - 1);
            Some(traj[k].1.min(0.5))
        }
    };
    (t_on, t_min, a_min, t_col, a_of)
}

/// The exact solution above (its onset, narrowest full film and collapse reproduce an
/// independent derivation: 0.02652, 0.33795 at 0.09618, 0.31207), against implicit steps
/// of the mass-conserving film: the cavity's edge within a cell and a step, the oil
/// balance closed to round-off at every step.
#[test]
fn oscillating_squeeze_matches_the_exact_solution() {
    use reynolds::assemble::Stencil;
    use reynolds::cavitation::jfo::{self, Problem};
    use reynolds::solve::BandLu;
    use std::f64::consts::PI;
    let (t_on, t_min, a_min, t_col, a_exact) = squeeze_exact();
    assert!((t_on - 0.02652).abs() < 2e-5, "{t_on}");
    assert!((t_min - 0.09618).abs() < 2e-5 && (a_min - 0.33795).abs() < 2e-5);
    assert!((t_col - 0.31207).abs() < 2e-4, "{t_col}");

    let nz = 201;
    let g = Grid::new(8, nz).unwrap();
    let dz = 1.0 / (nz - 1) as f64;
    let dt = 5e-4;
    let h = |t: f64| 1.0 - 0.5 * (2.0 * PI * t).cos();
    let film = |t: f64| FilmInput {
        radius: 100.0,
        clearance: h(t),
        viscosity: 1.0 / 12.0,
        piston_length: 1.0,
        band_end: 1.0,
        pin_z: 0.5,
        e_top: 0.0,
        e_bottom: 0.0,
        de_top: 0.0,
        de_bottom: 0.0,
        sliding_speed: 0.0,
        p_top: 0.5,
        p_bottom: 0.5,
        profile: Profile::default(),
    };
    let mut lu = BandLu::new(g).unwrap();
    // Full at t = 0: content heights = the gap.
    let mut m = vec![h(0.0); g.half_nodes()];
    let mut last: Option<jfo::Pair> = None;
    let (mut fallbacks, mut iterations) = (0, 0);
    let (mut worst_edge, mut worst_balance, mut steps) = (0.0_f64, 0.0_f64, 0);
    let mut amplitude = 0.0_f64;
    let (mut seen_on, mut seen_col) = (None, None);
    for n in 0..(0.4 / dt) as usize {
        let t1 = (n + 1) as f64 * dt;
        // The gap at the end of the step; the content carried from the last one.
        let inp = film(t1);
        let st = Stencil::new(g, &inp);
        let prob = Problem::new(&st, &inp, 0.0, reynolds::EndSupply::FLOODED, Some(dt), &m);
        let w = reynolds::loads::LoadWeights::new(&st, &inp);
        let mut pair = prob.start(last.as_ref(), None);
        let mut v = [0.0, 0.0];
        let solved = prob
            .solve(&mut lu, &w, &mut pair, &mut v, None, 100, &never)
            .unwrap();
        fallbacks += usize::from(solved.fallback);
        iterations += solved.iterations;
        let cav = prob.cavitated(&pair);
        let (q_top, q_bottom) = prob.flows(&pair);
        let m_new = prob.content_after(&pair, v);
        last = Some(pair);
        let (v0, v1) = (
            jfo::volume(g, inp.radius, 1.0, &m),
            jfo::volume(g, inp.radius, 1.0, &m_new),
        );
        worst_balance = worst_balance.max(((v1 - v0) / dt - (q_top - q_bottom)).abs());
        amplitude = amplitude.max(q_top.abs()).max(q_bottom.abs());
        m = m_new;
        let cavity: Vec<usize> = (1..nz - 1).filter(|&j| cav[j]).collect();
        if !cavity.is_empty() && seen_on.is_none() {
            seen_on = Some(t1);
        }
        if cavity.is_empty() && seen_on.is_some() && seen_col.is_none() {
            seen_col = Some(t1);
        }
        if let (Some(a), Some(&first)) = (a_exact(t1), cavity.first()) {
            // The full film ends half a cell before the first cavitated node.
            let a_num = (first as f64 - 0.5) * dz;
            worst_edge = worst_edge.max((a_num - a).abs());
            steps += 1;
        }
    }
    let worst_balance = worst_balance / amplitude;
    eprintln!("{iterations} factorisations, {fallbacks} Fischer–Burmeister fallbacks");
    eprintln!(
        "edge error {worst_edge:.4} (dz {dz}), onset {seen_on:?} vs {t_on:.5}, collapse \
         {seen_col:?} vs {t_col:.5}, balance {worst_balance:.1e}"
    );
    assert!(steps > 300);
    assert!(worst_edge < 2.0 * dz, "{worst_edge}");
    assert!((seen_on.unwrap() - t_on).abs() < 4.0 * dt);
    assert!((seen_col.unwrap() - t_col).abs() < 0.01, "{seen_col:?}");
    // Relative to the largest end flow of the run: the round-off of ΔV/Δt, ε V/Δt, is
    // 1e-11 of it here (achieved 1.0e-11).
    assert!(worst_balance < 5e-11, "{worst_balance}");
}

/// The steady state of the defects issue: the piston tilted across the clearance at the
/// mid-stroke speed, a wide cavity (39 % of the band). At 288×96 the Fischer–Burmeister
/// iteration crawled at the cavity's edges, the exact-split step after it left a violation
/// of 1e-3 and the solve gave up ("after 500 iterations, residual NaN": it had taken 28,
/// and the NaN was a placeholder).
fn fine_grid_state() -> FilmInput {
    FilmInput {
        radius: 0.0115,
        clearance: 5e-6,
        viscosity: 0.01,
        piston_length: 0.022,
        band_end: 0.0140999,
        pin_z: 0.011,
        e_top: 2.18159e-6,
        e_bottom: -2.13104e-6,
        de_top: 0.0,
        de_bottom: 0.0,
        sliding_speed: 2.46178,
        p_top: 145473.5,
        p_bottom: 114800.0,
        profile: Profile::default(),
    }
}

/// The fine grid solves: the split is exact (no complementarity violation), the steady oil
/// balance closes to round-off, and the loads of 72×24, 144×48 and 288×96 converge at the
/// orders of the discretisation: second for the pressure's force and moment (the Reynolds
/// stencil of the full film), first for what the upwinded content carries (the Couette
/// shear, the end flow).
#[test]
fn steady_split_solves_on_the_fine_grid_and_converges_at_the_expected_order() {
    let inp = fine_grid_state();
    let mut loads = Vec::new();
    for (nt, nz) in [(72, 24), (144, 48), (288, 96)] {
        let g = Grid::new(nt, nz).unwrap();
        let mut s = FilmSolver::new(g, Cavitation::Jfo, Method::Auto).unwrap();
        let sol = s
            .solve_jfo(&inp, &Jfo::default(), None, None, &never)
            .unwrap_or_else(|e| panic!("{nt}×{nz}: {e}"));
        let oil = sol.oil.unwrap();
        assert!(sol.cavitated_fraction > 0.3, "{}", sol.cavitated_fraction);
        // Steady: what enters at the crown leaves at the band's end. Achieved 1.1e-15 of
        // the flow at 288×96; the bound is 100 round-offs.
        let flow = sol.loads.flow_top.abs();
        assert!(
            oil.mass_residual.abs() < 1e-13 * flow,
            "{nt}×{nz}: {} of {flow}",
            oil.mass_residual
        );
        assert!(
            (sol.loads.flow_top - sol.loads.flow_bottom).abs() < 1e-13 * flow,
            "{nt}×{nz}"
        );
        loads.push(sol.loads);
    }
    let order = |f: &dyn Fn(&reynolds::Loads) -> f64| {
        let (a, b, c) = (f(&loads[0]), f(&loads[1]), f(&loads[2]));
        ((a - b) / (b - c)).abs().log2()
    };
    // Observed 2.04 (force), 2.00 (moment), 1.07 (friction), 1.07 (flow): within ±0.25
    // of the formal orders.
    let (of, om) = (order(&|l| l.force), order(&|l| l.moment));
    let (oq, ot) = (order(&|l| l.friction_force), order(&|l| l.flow_top));
    eprintln!("observed orders: force {of:.3}, moment {om:.3}, friction {oq:.3}, flow {ot:.3}");
    assert!(
        (of - 2.0).abs() < 0.25 && (om - 2.0).abs() < 0.25,
        "{of} {om}"
    );
    assert!(
        (oq - 1.0).abs() < 0.25 && (ot - 1.0).abs() < 0.25,
        "{oq} {ot}"
    );
}

/// A non-finite iterate is reported at once, as such, with the iteration it appeared in
/// (it used to be iterated on to the iteration limit and reported as "did not converge").
#[test]
fn a_non_finite_iterate_is_a_typed_error_at_once() {
    use reynolds::assemble::Stencil;
    use reynolds::cavitation::jfo::{node_film, Problem};
    use reynolds::loads::LoadWeights;
    use reynolds::solve::BandLu;
    use reynolds::Error;
    let inp = fine_grid_state();
    let g = Grid::new(24, 8).unwrap();
    let st = Stencil::new(g, &inp);
    let m = node_film(&st, &inp);
    let prob = Problem::new(
        &st,
        &inp,
        inp.p_bottom,
        reynolds::EndSupply::FLOODED,
        None,
        &m,
    );
    let w = LoadWeights::new(&st, &inp);
    let mut lu = BandLu::new(g).unwrap();
    let mut pair = prob.start(None, None);
    pair.p[g.node(3, 4)] = f64::NAN;
    let mut v = [0.0, 0.0];
    let err = prob
        .solve(&mut lu, &w, &mut pair, &mut v, None, 500, &never)
        .unwrap_err();
    match &err {
        Error::NonFiniteIterate {
            method, iteration, ..
        } => {
            assert_eq!(*iteration, 1);
            assert!(method.contains("mass-conserving"));
        }
        other => panic!("{other:?}"),
    }
    let located = err.at(1.0);
    assert!(located
        .to_string()
        .contains("non-finite at iteration 1 at crank angle 57.30°"));
}

/// A starved skirt end feeds the film in proportion to its fill. Parallel gap (`e = 0`),
/// both ends at the cavity pressure, the piston sliding toward the crankcase (`U > 0`): in
/// the piston's frame the bore drags the oil toward the crown, so it enters through the
/// skirt end. Nothing builds a pressure (no wedge, no squeeze, equal end pressures): `p =
/// p_cav` everywhere, and the steady balance carries the fill `f` fed at the skirt
/// unchanged through every face as the Couette flux `−(U/2) C f` per unit of
/// circumference: `Q = −π R U C f` through every face (`+z`, the piston's frame), `∝ f`.
/// `f = 1` written as a fraction gives the flooded end's bits.
#[test]
fn a_starved_skirt_end_feeds_the_film_in_proportion_to_its_fill() {
    use reynolds::{EndFill, EndSupply};
    let g = Grid::new(24, 8).unwrap();
    let mut solver = FilmSolver::new(g, Cavitation::Jfo, Method::Auto).unwrap();
    let u = 2.5;
    let mut inp = busy();
    (inp.e_top, inp.e_bottom, inp.sliding_speed) = (0.0, 0.0, u);
    inp.p_top = inp.p_bottom;
    for f in [1.0, 0.6, 0.25, 0.0] {
        let jfo = Jfo {
            cavity_pressure: None,
            supply: EndSupply {
                crown: EndFill::Flooded,
                skirt: EndFill::from_fraction(f),
            },
            ..Jfo::default()
        };
        let sol = solver.solve_jfo(&inp, &jfo, None, None, &never).unwrap();
        let (q_top, q_bottom) = sol.oil.unwrap().face_flows;
        let exact = -std::f64::consts::PI * R * u * C * f;
        // Round-off of a sum over 24 columns of the ring (a few ulp each): 1e-13 of the
        // flooded flow.
        let scale = std::f64::consts::PI * R * u * C;
        assert!(
            (q_bottom - exact).abs() < 1e-13 * scale,
            "f = {f}: {q_bottom} vs {exact}"
        );
        assert!(
            (q_top - exact).abs() < 1e-13 * scale,
            "f = {f}: {q_top} vs {exact}"
        );
    }
    // f = 1 as a fraction is the flooded end, bit for bit, on a busy transient film.
    let mut inp = busy();
    (inp.de_top, inp.de_bottom) = (2e-6, -3e-6);
    let mut solve = |skirt: EndFill| {
        let jfo = Jfo {
            cavity_pressure: None,
            supply: EndSupply {
                crown: EndFill::Flooded,
                skirt,
            },
            ..Jfo::default()
        };
        solver
            .solve_jfo(&inp, &jfo, None, Some(4.6e-5), &never)
            .unwrap()
    };
    let (a, b) = (solve(EndFill::Flooded), solve(EndFill::Fraction(1.0)));
    assert_eq!(a.loads, b.loads);
    assert_eq!(a.pressure, b.pressure);
    assert_eq!(a.oil.unwrap().content, b.oil.unwrap().content);
}

/// Cavity content of the steady barrelled slider of
/// `steady_axisymmetric_barrel_matches_the_exact_1d_solution` with `transport`, at `n_z`
/// (`n_theta` large enough that the band LU numbers the unknowns θ-major, where the
/// limited transport's Newton is exact): the largest error of `θ` against the exact
/// `θ h = 2q/U` over the middle half of the cavity's nodes, the number of
/// Newton iterations, the oil fractions' range and the oil balance over the flow.
fn barrel_cavity_content(
    transport: reynolds::cavitation::jfo::Transport,
    nz: usize,
) -> (f64, usize, (f64, f64), f64) {
    let (height, crest) = (2e-6, 0.3 * L);
    let profile = barrel(height, crest, 220);
    let p_amb = 1.0e5;
    let u_piston = -5.0;
    let h = |z: f64| C + profile.axial(z);
    let ex = Exact1d::new(h, L, -u_piston, MU, p_amb, p_amb);
    let n_theta = 2 * (nz - 2);
    let g = Grid::new(n_theta, nz).unwrap();
    assert_eq!(reynolds::solve::BandLu::half_width(g), nz - 2);
    let mut s = FilmSolver::new(g, Cavitation::Jfo, Method::Banded).unwrap();
    let mut inp = busy();
    inp.e_top = 0.0;
    inp.e_bottom = 0.0;
    inp.band_end = L;
    inp.sliding_speed = u_piston;
    inp.p_top = p_amb;
    inp.p_bottom = p_amb;
    inp.profile = profile.clone();
    let jfo = Jfo {
        cavity_pressure: Some(0.0),
        transport,
        ..Jfo::default()
    };
    let sol = s.solve_jfo(&inp, &jfo, None, None, &never).unwrap();
    let oil = sol.oil.as_ref().unwrap();
    let dz = L / (nz - 1) as f64;
    let cav: Vec<usize> = (1..nz - 1).filter(|&j| oil.content[j] < 1.0).collect();
    // The middle half of the cavity: the limiter falls back to the upwind value at the
    // kink of θ at rupture and the jump at reformation (a local first-order error that
    // decays over a fixed number of cells), so the order is measured a fixed distance away.
    let (first, last) = (cav[0], *cav.last().unwrap());
    let quarter = (last - first) / 4;
    let err = (first + quarter..=last - quarter)
        .map(|j| {
            let th = 2.0 * ex.q / (-u_piston * h(j as f64 * dz));
            (oil.content[j] - th).abs()
        })
        .fold(0.0, f64::max);
    let range = oil
        .content
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
            (a.min(t), b.max(t))
        });
    let balance = oil.mass_residual.abs() / oil.face_flows.0.abs();
    (err, sol.iterations, range, balance)
}

/// The Couette transport's order on the steady slider's cavity (the content carried
/// through the diverging gap, exact `θ h = 2q/U`): first order with the upwind node's
/// fraction, second with the van Leer limited reconstruction; θ within [0, 1] and the oil
/// balance at round-off for both.
#[test]
fn limited_transport_is_second_order_in_the_cavity() {
    use reynolds::cavitation::jfo::Transport;
    for (transport, lo, hi) in [
        (Transport::Upwind, 0.9, 1.1),
        (Transport::Limited, 1.8, 3.2),
    ] {
        let runs: Vec<_> = [28, 55, 109]
            .iter()
            .map(|&nz| barrel_cavity_content(transport, nz))
            .collect();
        eprintln!("{transport:?}: {runs:?}");
        for (err, iterations, (tmin, tmax), balance) in &runs {
            assert!(*tmin >= 0.0 && *tmax <= 1.0, "{tmin} {tmax}");
            assert!(*balance < 1e-12, "{balance}");
            assert!(*iterations < 30, "{iterations}");
            assert!(*err > 0.0);
        }
        // Observed order over the two halvings of Δz (dz = L/27, L/54, L/108); achieved
        // 1.00/1.00 upwind (error 1.2e-2 → 3.1e-3), 2.88/2.33 limited (5.8e-4 → 1.6e-5):
        // the limited reconstruction's leading error is second order, the bounds say so.
        for w in runs.windows(2) {
            let order = (w[0].0 / w[1].0).log2();
            assert!(
                order > lo && order < hi,
                "{transport:?}: order {order}, {runs:?}"
            );
        }
    }
}

/// The semismooth Newton with the limited transport's columns: on the steady slider the
/// residual left after `k` steps (each run stopped at `k` iterations) falls quadratically
/// once the split into full and cavitated nodes is found, as with the upwind node's.
#[test]
fn limited_transport_newton_converges_quadratically() {
    use reynolds::cavitation::jfo::Transport;
    use reynolds::Error;
    let (height, crest) = (2e-6, 0.3 * L);
    let profile = barrel(height, crest, 220);
    let nz = 55;
    let g = Grid::new(2 * (nz - 2), nz).unwrap();
    let mut inp = busy();
    inp.e_top = 0.0;
    inp.e_bottom = 0.0;
    inp.band_end = L;
    inp.sliding_speed = -5.0;
    inp.p_top = 1e5;
    inp.p_bottom = 1e5;
    inp.profile = profile;
    for transport in [Transport::Upwind, Transport::Limited] {
        let jfo = Jfo {
            cavity_pressure: Some(0.0),
            transport,
            ..Jfo::default()
        };
        let mut history = Vec::new();
        let mut done = None;
        for k in 1..40 {
            let mut s = FilmSolver::new(g, Cavitation::Jfo, Method::Banded).unwrap();
            s.max_active_set_iterations = k;
            match s.solve_jfo(&inp, &jfo, None, None, &never) {
                Ok(sol) => {
                    done = Some(sol.iterations);
                    break;
                }
                Err(Error::Convergence { residual, .. }) => history.push(residual),
                Err(e) => panic!("{e}"),
            }
        }
        eprintln!(
            "{transport:?}: {done:?} iterations, residuals {:?}",
            history
                .iter()
                .map(|r| format!("{r:.1e}"))
                .collect::<Vec<_>>()
        );
        // Achieved 7 (upwind) and 10 (limited) factorisations, no fallback needed.
        let done = done.unwrap();
        assert!(done <= 12, "{done}");
        if transport == Transport::Limited {
            // The split found, the residual's last steps: 7.7e-6 → 7.5e-7 → 5.2e-9 → done,
            // r_{k+1} ≈ 1e4 r_k² (quadratic; a linear rate of 0.1 would leave 7.5e-8 and
            // fail the bound 1e5 r_k² = 5.6e-8 of the last step).
            let n = history.len();
            for k in [n - 2, n - 1] {
                assert!(
                    history[k] < 1e5 * history[k - 1].powi(2),
                    "not quadratic: {history:?}"
                );
            }
        }
    }
}

mod tangent {
    //! The tracked tangent of `jfo` steps (the implicit function theorem at the converged
    //! semismooth Newton point, carried through the content remap) against central
    //! differences of the same runs, the start content's fractions held: a consistency
    //! check of the derivation, not of the physics.
    use reynolds::{Cavitation, Grid, Profile, State, StepInput, Stepper};
    use std::sync::Arc;

    use crate::common::piston;

    /// Steps of a suction stroke (the crown at the suction pressure, a quarter of the film
    /// cavitated) whose band grows then shrinks (the remap moves oil across the lower end
    /// each step).
    fn inputs(n: usize) -> Vec<StepInput> {
        (0..n)
            .map(|k| {
                let x = k as f64 / n as f64;
                StepInput {
                    crank_angle: 4.0 + 0.01 * k as f64,
                    dt: 1.0 / (60.0 * 360.0),
                    sliding_speed: 2.5 - 1.0 * x,
                    displacement: None,
                    band_end: 20e-3 + 1.5e-3 * (std::f64::consts::PI * x).sin(),
                    p_top: 1.2e5,
                    p_bottom: 1.148e5,
                    axial_force: 50.0 - 20.0 * x,
                    tan_beta: -0.06,
                }
            })
            .collect()
    }

    /// A parabolic barrel of height `h` (m) with its crest at mid-length, tabulated.
    fn barrel(h: f64, l: f64) -> Profile {
        let table: Vec<(f64, f64)> = (0..=44)
            .map(|k| {
                let z = l * k as f64 / 44.0;
                let s = (z - 0.5 * l) / (0.5 * l);
                (z, h * s * s)
            })
            .collect();
        Profile {
            table: Arc::from(table),
            ovality: 0.0,
            ..Profile::default()
        }
    }

    struct Case {
        grid: Grid,
        profile: Profile,
        /// Warm-up steps before the tracked run (the content then is no longer flooded).
        warm: Vec<StepInput>,
        run: Vec<StepInput>,
    }

    impl Case {
        fn stepper(&self) -> Stepper {
            let mut st = Stepper::new(piston(), self.grid, Cavitation::Jfo).unwrap();
            st.set_profile(self.profile.clone()).unwrap();
            st
        }

        /// The state and content where the tracked runs start.
        fn start(&self) -> (State, Option<(Vec<f64>, f64)>) {
            let c = piston().clearance;
            let mut st = self.stepper();
            st.set_state(State {
                e_top: 0.3 * c,
                e_bottom: -0.2 * c,
                v_top: 0.0,
                v_bottom: 0.0,
            })
            .unwrap();
            st.run(&self.warm).unwrap();
            (st.state(), st.content())
        }

        /// The end state of the run from `s0` with the content's fractions `content`, the
        /// tangent when tracked, and the largest cavitated fraction of its steps.
        fn go(
            &self,
            s0: State,
            content: &Option<(Vec<f64>, f64)>,
            track: bool,
        ) -> ([f64; 4], Option<[[f64; 4]; 4]>, f64) {
            let mut st = self.stepper();
            st.track_tangent(track);
            st.set_state(s0).unwrap();
            match content {
                Some((fill, band)) => st.set_content(fill, *band).unwrap(),
                None => st.reset_content(),
            }
            let out = st.run(&self.run).unwrap();
            let cav = out.iter().fold(0.0_f64, |a, o| a.max(o.cavitated_fraction));
            let s = st.state();
            (
                [s.e_top, s.e_bottom, s.v_top, s.v_bottom],
                st.tangent(),
                cav,
            )
        }

        /// Largest difference between the tangent and central differences, over the
        /// departure of each column from the identity.
        fn check(&self) -> f64 {
            let (s0, content) = self.start();
            let (_, t, cav) = self.go(s0, &content, true);
            assert!(cav > 0.05, "the film must cavitate ({cav})");
            let t = t.expect("jfo tracks its tangent");
            let c = piston().clearance;
            let dt = self.run[0].dt;
            let mut worst: f64 = 0.0;
            // The jfo step tracks the position columns only (what the settling reads).
            assert!(t.iter().all(|row| row[2].is_nan() && row[3].is_nan()));
            for col in 0..2 {
                // 1e-4 C in the positions, a velocity moving them by as much over a step.
                let h = if col < 2 { 1e-4 * c } else { 1e-4 * c / dt };
                let shift = |sign: f64| {
                    let mut s = s0;
                    match col {
                        0 => s.e_top += sign * h,
                        1 => s.e_bottom += sign * h,
                        2 => s.v_top += sign * h,
                        _ => s.v_bottom += sign * h,
                    }
                    s
                };
                let (a, _, _) = self.go(shift(1.0), &content, false);
                let (b, _, _) = self.go(shift(-1.0), &content, false);
                let id = |r: usize| f64::from(u8::from(r == col));
                let fd: Vec<f64> = (0..4).map(|r| (a[r] - b[r]) / (2.0 * h)).collect();
                // Rows in one unit per column: positions and velocities over Δt.
                let unit = |r: usize| if r < 2 { 1.0 } else { dt };
                let scale = (0..4)
                    .map(|r| ((t[r][col] - id(r)) * unit(r)).abs())
                    .fold(0.0, f64::max);
                assert!(
                    scale > 1e-3 * unit(col),
                    "the steps must move the state ({scale:e})"
                );
                for r in 0..4 {
                    let err = ((t[r][col] - fd[r]) * unit(r)).abs() / scale;
                    // Achieved ≤ 2.2e-7 (48×16, 50 steps), ≤ 6e-9 elsewhere: a factor 4.
                    assert!(
                        err < 1e-6,
                        "d{r}/d{col}: tangent {} vs difference {} ({err:.1e})",
                        t[r][col],
                        fd[r]
                    );
                    worst = worst.max(err);
                }
            }
            worst
        }
    }

    /// `remap_tangent` against central differences of `remap` itself, for a band that
    /// grows and one that shrinks, a part-filled content and starved ends (the remap is
    /// affine in the content for prescribed band ends, its stretches fixed; the positions
    /// enter through the gap integrals that share each old cell's oil).
    #[test]
    fn the_remap_derivative_matches_central_differences() {
        use reynolds::assemble::Stencil;
        use reynolds::cavitation::jfo::{self, Content, Jfo};
        use reynolds::{EndFill, EndSupply, FilmInput};
        let grid = Grid::new(24, 8).unwrap();
        let c = 4e-6;
        let film = |e: [f64; 2], band: f64| FilmInput {
            radius: 11.5e-3,
            clearance: c,
            viscosity: 5e-3,
            piston_length: 22e-3,
            band_end: band,
            pin_z: 11e-3,
            e_top: e[0],
            e_bottom: e[1],
            de_top: 0.0,
            de_bottom: 0.0,
            sliding_speed: 2.0,
            p_top: 1.2e5,
            p_bottom: 1.148e5,
            profile: barrel(1e-6, 22e-3),
        };
        let model = Jfo {
            cavity_pressure: None,
            supply: EndSupply {
                crown: EndFill::Fraction(0.7),
                skirt: EndFill::Fraction(0.9),
            },
            ..Jfo::default()
        };
        let e0 = [0.3 * c, -0.2 * c];
        for (old, new) in [(19e-3, 20.3e-3), (20.3e-3, 19e-3)] {
            let at = |e: [f64; 2]| film(e, old);
            let st = Stencil::new(grid, &at(e0));
            // A part-filled content at e0 (fractions between 0.35 and 1).
            let h = jfo::node_film(&st, &at(e0));
            let n = h.len();
            let m: Vec<f64> = (0..n)
                .map(|k| h[k] * (0.35 + 0.65 * ((k as f64 * 0.37).sin().abs())))
                .collect();
            // Four directions: positions only, content only, both, the other position.
            let de = [[1.0, 0.0], [0.0, 0.0], [0.4, -0.7], [0.0, 1.0]];
            let dm: Vec<[f64; 4]> = (0..n)
                .map(|k| {
                    // Per metre of the difference parameter, as the positions.
                    let x = 0.3 * h[k] / c * (k as f64 * 0.11).cos();
                    [0.0, x, -x, 0.5 * x]
                })
                .collect();
            let got = jfo::remap_tangent(&st, &film(e0, new), &m, old, &dm, &de, &model);
            let step = 1e-4 * c;
            let remap_at = |sign: f64, col: usize| {
                let e = [
                    e0[0] + sign * step * de[col][0],
                    e0[1] + sign * step * de[col][1],
                ];
                let mut content = Content {
                    m: (0..n).map(|k| m[k] + sign * step * dm[k][col]).collect(),
                    band_end: old,
                    pair: None,
                    previous: None,
                };
                let target = film(e, new);
                jfo::remap(&Stencil::new(grid, &target), &target, &mut content, &model);
                content.m
            };
            let mut worst: f64 = 0.0;
            for col in 0..4 {
                let (a, b) = (remap_at(1.0, col), remap_at(-1.0, col));
                let scale = got.iter().map(|x| x[col].abs()).fold(0.0, f64::max);
                for k in 0..n {
                    let fd = (a[k] - b[k]) / (2.0 * step);
                    let err = (got[k][col] - fd).abs() / scale;
                    worst = worst.max(err);
                }
            }
            // Achieved 5e-11 (round-off of the 1e-4 C difference); a margin of 200.
            assert!(worst < 1e-8, "{old} -> {new}: worst {worst:e}");
            eprintln!("remap {old} -> {new}: worst {worst:.1e}");
        }
    }

    /// The straight skirt for `h = 0`, else a barrel of height `h` (m) on the 22 mm skirt,
    /// cresting at mid-length.
    fn straight_or_barrel(h: f64) -> Profile {
        if h == 0.0 {
            Profile::default()
        } else {
            barrel(h, 22e-3)
        }
    }

    #[test]
    fn one_jfo_step_tangent_matches_central_differences() {
        for (nt, nz) in [(24, 8), (48, 16)] {
            for h in [0.0, 1e-6] {
                let case = Case {
                    grid: Grid::new(nt, nz).unwrap(),
                    profile: straight_or_barrel(h),
                    warm: inputs(12),
                    run: inputs(13)[12..].to_vec(),
                };
                let worst = case.check();
                eprintln!("{nt}x{nz} barrel {h:e}: one step, worst {worst:.2e}");
            }
        }
    }

    #[test]
    fn jfo_run_tangent_matches_central_differences() {
        for (nt, nz) in [(24, 8), (48, 16)] {
            for h in [0.0, 1e-6] {
                let all = inputs(60);
                let case = Case {
                    grid: Grid::new(nt, nz).unwrap(),
                    profile: straight_or_barrel(h),
                    warm: all[..10].to_vec(),
                    run: all[10..].to_vec(),
                };
                let worst = case.check();
                eprintln!("{nt}x{nz} barrel {h:e}: 50 steps, worst {worst:.2e}");
            }
        }
    }
}

//! Film kernel against closed-form solutions, conservation laws and grid-convergence orders.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use reynolds::{Cavitation, Error, FilmInput, FilmSolver, Grid, Method, SorOptions};
use std::f64::consts::PI;

const R: f64 = 11.5e-3;
const C: f64 = 4e-6;
const MU: f64 = 5e-3;
const L: f64 = 22e-3;

fn base() -> FilmInput {
    FilmInput {
        radius: R,
        clearance: C,
        viscosity: MU,
        piston_length: L,
        band_end: L,
        pin_z: 11e-3,
        e_top: 0.0,
        e_bottom: 0.0,
        de_top: 0.0,
        de_bottom: 0.0,
        sliding_speed: 0.0,
        p_top: 1.0e5,
        p_bottom: 1.0e5,
        profile: Default::default(),
    }
}

fn solver(nt: usize, nz: usize, cav: Cavitation) -> FilmSolver {
    FilmSolver::new(Grid::new(nt, nz).unwrap(), cav, Method::Direct).unwrap()
}

fn sor(nt: usize, nz: usize, cav: Cavitation, tol: f64) -> FilmSolver {
    let opts = SorOptions {
        omega: None,
        tol,
        max_iter: 500_000,
    };
    FilmSolver::new(Grid::new(nt, nz).unwrap(), cav, Method::Sor(opts)).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Observed order of convergence from errors on grids refined by 2.
fn order(e_coarse: f64, e_fine: f64) -> f64 {
    (e_coarse / e_fine).log2()
}

#[test]
fn concentric_film_has_no_lateral_load() {
    let mut s = solver(72, 24, Cavitation::None);
    let mut inp = base();
    inp.sliding_speed = 4.0;
    inp.p_top = 1.4e6;
    let sol = s.solve(&inp).unwrap();
    let scale = PI * R * R * (inp.p_top - inp.p_bottom);
    assert!(sol.loads.force.abs() < 1e-12 * scale, "{}", sol.loads.force);
    assert!(sol.loads.moment.abs() < 1e-12 * scale * L);
}

#[test]
fn parallel_piston_flow_is_exact() {
    for eps in [0.0, 0.5] {
        let mut s = solver(72, 24, Cavitation::None);
        let mut inp = base();
        inp.e_top = eps * C;
        inp.e_bottom = eps * C;
        inp.sliding_speed = 3.0;
        inp.p_top = 1.4e6;
        let sol = s.solve(&inp).unwrap();
        let dp = inp.p_top - inp.p_bottom;
        let exact = PI * R * C * inp.sliding_speed
            + 2.0 * PI * R * C.powi(3) * (1.0 + 1.5 * eps * eps) * dp / (12.0 * MU * L);
        assert!(
            rel(sol.loads.flow_top, exact) < 1e-10,
            "eps {eps}: {} vs {exact}",
            sol.loads.flow_top
        );
        assert!(rel(sol.loads.flow_bottom, exact) < 1e-10);
    }
}

#[test]
fn parallel_piston_friction_is_exact() {
    for eps in [0.0, 0.5] {
        let mut s = solver(72, 24, Cavitation::None);
        let mut inp = base();
        inp.e_top = eps * C;
        inp.e_bottom = eps * C;
        inp.sliding_speed = 3.0;
        inp.p_top = 1.4e6;
        let sol = s.solve(&inp).unwrap();
        let dp = inp.p_top - inp.p_bottom;
        let exact = PI * R * C * dp
            - 2.0 * PI * MU * inp.sliding_speed * R * L / (C * (1.0 - eps * eps).sqrt());
        assert!(
            rel(sol.loads.friction_force, exact) < 1e-10,
            "{} vs {exact}",
            sol.loads.friction_force
        );
    }
}

#[test]
fn parallel_piston_friction_moment_is_exact() {
    for (eps, u) in [(0.3, 3.0), (0.5, -2.0), (-0.6, 5.0)] {
        let mut s = solver(72, 24, Cavitation::None);
        let mut inp = base();
        let e = eps * C;
        inp.e_top = e;
        inp.e_bottom = e;
        inp.sliding_speed = u;
        inp.p_top = 1.4e6;
        let sol = s.solve(&inp).unwrap();
        let dpdz = (inp.p_bottom - inp.p_top) / L;
        let exact = R
            * R
            * L
            * (2.0 * PI * MU * u * (C / (C * C - e * e).sqrt() - 1.0) / e - PI * e * dpdz / 2.0);
        assert!(
            rel(sol.loads.friction_moment, exact) < 1e-9,
            "{} vs {exact}",
            sol.loads.friction_moment
        );
    }
}

/// Concentric finite-length squeeze: `F = −12π μ R⁴ ė/C³ [l − 2 tanh(l/2)]`, `l = z1/R`.
#[test]
fn concentric_squeeze_converges_at_second_order() {
    let mut inp = base();
    inp.de_top = 1e-4;
    inp.de_bottom = 1e-4;
    let l = L / R;
    let exact = -12.0 * PI * MU * R.powi(4) * inp.de_top / C.powi(3) * (l - 2.0 * (l / 2.0).tanh());
    let errs: Vec<f64> = [(24, 12), (48, 24), (96, 48)]
        .iter()
        .map(|&(nt, nz)| {
            let f = solver(nt, nz, Cavitation::None)
                .solve(&inp)
                .unwrap()
                .loads
                .force;
            rel(f, exact)
        })
        .collect();
    assert!(errs[2] < 2e-3, "{errs:?}");
    for w in errs.windows(2) {
        let p = order(w[0], w[1]);
        assert!((1.8..2.3).contains(&p), "order {p}, errors {errs:?}");
    }
}

fn eccentric_squeeze_force(l: f64, eps: f64, nt: usize, nz: usize) -> f64 {
    let mut inp = base();
    inp.band_end = l * R;
    inp.piston_length = l * R;
    inp.pin_z = 0.5 * l * R;
    inp.e_top = eps * C;
    inp.e_bottom = eps * C;
    inp.de_top = 1e-4;
    inp.de_bottom = 1e-4;
    let f = solver(nt, nz, Cavitation::None)
        .solve(&inp)
        .unwrap()
        .loads
        .force;
    // Nondimensional: F̄ = F C³/(μ R⁴ ė).
    f * C.powi(3) / (MU * R.powi(4) * inp.de_top)
}

#[test]
fn eccentric_squeeze_tends_to_short_bearing_limit() {
    let eps: f64 = 0.5;
    let short = |l: f64| -PI * l.powi(3) * (1.0 + 2.0 * eps * eps) / (1.0 - eps * eps).powf(2.5);
    let errs: Vec<f64> = [0.4, 0.2, 0.1]
        .iter()
        .map(|&l| rel(eccentric_squeeze_force(l, eps, 144, 24), short(l)))
        .collect();
    // The short-bearing correction is O(l²): each halving cuts the error about four-fold.
    assert!(errs[2] < 0.01, "{errs:?}");
    for w in errs.windows(2) {
        assert!(w[1] < 0.4 * w[0], "{errs:?}");
    }
}

#[test]
fn eccentric_squeeze_tends_to_long_bearing_limit() {
    let eps: f64 = 0.5;
    let long = -12.0 * PI / (1.0 - eps * eps).powf(1.5);
    let errs: Vec<f64> = [5.0, 10.0, 20.0]
        .iter()
        .map(|&l| {
            rel(
                eccentric_squeeze_force(l, eps, 96, (l * 12.0) as usize + 1) / l,
                long,
            )
        })
        .collect();
    // End effects decay like 1/l (the error is about 1.5/l).
    assert!(errs[2] < 0.08, "{errs:?}");
    for w in errs.windows(2) {
        assert!(w[1] < 0.6 * w[0], "{errs:?}");
    }
}

/// Without cavitation the film conserves mass: the lateral motion leaves the band's volume
/// unchanged (∫cos θ dθ = 0), so what enters at the crown leaves at the bottom.
#[test]
fn full_film_conserves_mass_with_grid_convergence() {
    let mut inp = base();
    inp.e_top = 0.3 * C;
    inp.e_bottom = -0.5 * C;
    inp.de_top = 2e-4;
    inp.de_bottom = -1e-4;
    inp.sliding_speed = 4.0;
    inp.p_top = 1.2e6;
    let imbalance: Vec<f64> = [(24, 12), (48, 24), (96, 48)]
        .iter()
        .map(|&(nt, nz)| {
            let l = solver(nt, nz, Cavitation::None).solve(&inp).unwrap().loads;
            (l.flow_top - l.flow_bottom).abs() / l.flow_top.abs()
        })
        .collect();
    assert!(imbalance[2] < 1e-3, "{imbalance:?}");
    for w in imbalance.windows(2) {
        assert!(order(w[0], w[1]) > 1.7, "{imbalance:?}");
    }
}

/// Sliding drags oil into the narrowing gap: pressure rises above the gas line there.
#[test]
fn wedge_sign() {
    let mut inp = base();
    inp.e_top = 0.0;
    inp.e_bottom = 0.5 * C; // at θ = π the gap widens toward the skirt; at θ = 0 it narrows
    inp.sliding_speed = 5.0; // the bore slides toward the crown relative to the piston
    let g = Grid::new(72, 24).unwrap();
    let sol = solver(72, 24, Cavitation::None).solve(&inp).unwrap();
    let mid = g.n_z / 2;
    let at_pi = sol.pressure[g.node(g.n_theta / 2, mid)];
    let at_0 = sol.pressure[g.node(0, mid)];
    assert!(at_pi > inp.p_top, "converging side (θ = π): {at_pi}");
    assert!(at_0 < inp.p_top, "diverging side (θ = 0): {at_0}");
    // The wedge pushes the skirt bottom away from θ = π, i.e. toward +x.
    assert!(sol.loads.force > 0.0);
    inp.sliding_speed = -5.0;
    let sol = solver(72, 24, Cavitation::None).solve(&inp).unwrap();
    assert!(sol.pressure[g.node(0, mid)] > inp.p_top);
    assert!(sol.loads.force < 0.0);
}

fn busy_input() -> FilmInput {
    let mut inp = base();
    inp.e_top = 0.4 * C;
    inp.e_bottom = -0.3 * C;
    inp.de_top = 3e-5;
    inp.de_bottom = -5e-5;
    inp.sliding_speed = -3.0;
    inp.p_top = 8e5;
    inp
}

#[test]
fn sor_agrees_with_direct() {
    for cav in [Cavitation::None, Cavitation::Gumbel, Cavitation::Reynolds] {
        let inp = busy_input();
        let tol = 1e-9;
        let d = solver(48, 16, cav).solve(&inp).unwrap();
        let s = sor(48, 16, cav, tol).solve(&inp).unwrap();
        let scale = d
            .pressure
            .iter()
            .fold(0.0_f64, |a, &p| a.max((p - inp.p_bottom).abs()));
        let diff = d
            .pressure
            .iter()
            .zip(&s.pressure)
            .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
        assert!(
            diff <= 3.0 * tol * scale,
            "{cav:?}: {diff:e} vs {:e}",
            tol * scale
        );
        assert!(rel(s.loads.force, d.loads.force) < 1e-6, "{cav:?}");
        if cav != Cavitation::None {
            assert!(
                d.cavitated_fraction > 0.05,
                "{cav:?} should cavitate: {}",
                d.cavitated_fraction
            );
        }
    }
}

#[test]
fn band_and_sparse_factorisations_agree() {
    for cav in [Cavitation::None, Cavitation::Gumbel, Cavitation::Reynolds] {
        let inp = busy_input();
        let g = Grid::new(48, 16).unwrap();
        let a = FilmSolver::new(g, cav, Method::Direct)
            .unwrap()
            .solve(&inp)
            .unwrap();
        let b = FilmSolver::new(g, cav, Method::Banded)
            .unwrap()
            .solve(&inp)
            .unwrap();
        let scale = a
            .pressure
            .iter()
            .fold(0.0_f64, |m, &p| m.max((p - inp.p_bottom).abs()));
        let diff = a
            .pressure
            .iter()
            .zip(&b.pressure)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(diff < 1e-11 * scale, "{cav:?}: {diff:e}");
        assert_eq!(a.iterations, b.iterations, "{cav:?}: same active-set path");
    }
}

#[test]
fn reynolds_solution_is_complementary() {
    let inp = busy_input();
    let g = Grid::new(48, 16).unwrap();
    let sol = solver(48, 16, Cavitation::Reynolds).solve(&inp).unwrap();
    let gumbel = solver(48, 16, Cavitation::Gumbel).solve(&inp).unwrap();
    for j in 0..g.n_z {
        let pg = inp.gas_pressure(j as f64 * L / (g.n_z - 1) as f64);
        for i in 0..g.n_theta {
            assert!(sol.pressure[g.node(i, j)] >= pg - 1e-9 * pg);
        }
    }
    assert!(sol.residual < 1e-10, "{}", sol.residual);
    assert!(sol.cavitated_fraction > 0.0);
    // Swift–Stieber differs from the clamped linear solution.
    assert!(rel(sol.loads.force, gumbel.loads.force) > 1e-3);
}

#[test]
fn squeeze_damping_is_symmetric_positive_definite() {
    let inp = busy_input();
    let d = solver(72, 24, Cavitation::None)
        .squeeze_damping(&inp)
        .unwrap();
    assert!((d[0][1] - d[1][0]).abs() < 1e-12 * d[0][0].abs(), "{d:?}");
    assert!(d[0][0] > 0.0 && d[1][1] > 0.0 && d[0][0] * d[1][1] > d[0][1] * d[1][0]);
    // Superposition reproduces the full solve.
    let full = solver(72, 24, Cavitation::None).solve(&inp).unwrap();
    let mut still = inp.clone();
    still.de_top = 0.0;
    still.de_bottom = 0.0;
    let f0 = solver(72, 24, Cavitation::None)
        .solve(&still)
        .unwrap()
        .loads;
    let qt = f0.force_top - d[0][0] * inp.de_top - d[0][1] * inp.de_bottom;
    assert!(rel(qt, full.loads.force_top) < 1e-9);
}

#[test]
fn mirror_flips_lateral_loads() {
    for cav in [Cavitation::None, Cavitation::Gumbel, Cavitation::Reynolds] {
        let inp = busy_input();
        let mut m = inp.clone();
        m.e_top = -inp.e_top;
        m.e_bottom = -inp.e_bottom;
        m.de_top = -inp.de_top;
        m.de_bottom = -inp.de_bottom;
        let a = solver(72, 24, cav).solve(&inp).unwrap().loads;
        let b = solver(72, 24, cav).solve(&m).unwrap().loads;
        assert!(rel(-b.force, a.force) < 1e-9, "{cav:?}");
        assert!(rel(-b.moment, a.moment) < 1e-9, "{cav:?}");
        assert!(rel(-b.friction_moment, a.friction_moment) < 1e-9, "{cav:?}");
        assert!(rel(b.friction_force, a.friction_force) < 1e-9, "{cav:?}");
    }
}

fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let inp = busy_input();
    for method in [
        Method::Direct,
        Method::Banded,
        Method::Sor(SorOptions::default()),
    ] {
        for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
            let run = || {
                let mut s = FilmSolver::new(Grid::new(48, 16).unwrap(), cav, method).unwrap();
                let sol = s.solve(&inp).unwrap();
                let parts = s.linear_parts(&inp).unwrap();
                (sol.pressure, sol.loads, parts.top)
            };
            let one = with_threads(1, run);
            let four = with_threads(4, run);
            assert!(one
                .0
                .iter()
                .zip(&four.0)
                .all(|(a, b)| a.to_bits() == b.to_bits()));
            assert_eq!(one.1, four.1);
            assert!(one
                .2
                .iter()
                .zip(&four.2)
                .all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    assert!(matches!(
        Grid::new(7, 24),
        Err(Error::InvalidInput {
            name: "n_theta",
            ..
        })
    ));
    assert!(matches!(
        Grid::new(72, 2),
        Err(Error::InvalidInput { name: "n_z", .. })
    ));
    let mut s = solver(24, 8, Cavitation::Reynolds);
    let mut inp = base();
    inp.viscosity = -1.0;
    assert!(matches!(
        s.solve(&inp),
        Err(Error::InvalidInput {
            name: "viscosity",
            ..
        })
    ));
    let mut inp = base();
    inp.p_top = f64::NAN;
    assert!(matches!(
        s.solve(&inp),
        Err(Error::InvalidInput { name: "p_top", .. })
    ));
    let mut inp = base();
    inp.band_end = 2.0 * L;
    assert!(matches!(
        s.solve(&inp),
        Err(Error::InvalidInput {
            name: "band_end",
            ..
        })
    ));
    let mut inp = base();
    inp.e_bottom = 1.01 * C;
    assert!(matches!(s.solve(&inp), Err(Error::Contact { .. })));
    // Contact on the band, not beyond it: the band ends where e is still inside the clearance.
    let mut inp = base();
    inp.e_bottom = 1.5 * C;
    inp.band_end = 0.5 * L;
    let r = s.solve(&inp);
    assert!(r.is_ok(), "{r:?}");
    let bad = SorOptions {
        omega: Some(2.5),
        ..SorOptions::default()
    };
    assert!(matches!(
        FilmSolver::new(
            Grid::new(24, 8).unwrap(),
            Cavitation::None,
            Method::Sor(bad)
        ),
        Err(Error::InvalidInput { name: "omega", .. })
    ));
}

#[test]
fn sor_that_cannot_converge_reports_it() {
    let opts = SorOptions {
        omega: None,
        tol: 1e-12,
        max_iter: 3,
    };
    let mut s = FilmSolver::new(
        Grid::new(48, 16).unwrap(),
        Cavitation::None,
        Method::Sor(opts),
    )
    .unwrap();
    assert!(matches!(
        s.solve(&busy_input()),
        Err(Error::Convergence { .. })
    ));
}

/// The abort: a 2000 × 2000 banded grid would need ~32 GB. It is refused before
/// anything is allocated, naming the grid, the method and the estimate; `Auto` picks the
/// sparse factorisation, whose factor fits.
#[test]
fn a_grid_too_large_for_memory_is_refused_before_allocating() {
    let g = Grid::new(2000, 2000).unwrap();
    let err = FilmSolver::new(g, Cavitation::Gumbel, Method::Banded).unwrap_err();
    match &err {
        Error::TooLarge {
            n_theta,
            n_z,
            method,
            bytes,
            ..
        } => {
            assert_eq!((*n_theta, *n_z, *method), (2000, 2000, "banded"));
            // n_unknowns · (n_z − 1) doubles: 1001·1998·1999·8 bytes.
            assert_eq!(*bytes, 1001 * 1998 * 1999 * 8);
        }
        other => panic!("{other:?}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("2000×2000") && msg.contains("'banded'") && msg.contains("32.0 GB"));
    assert_eq!(Method::Auto.resolve(g).unwrap(), Method::Direct);
    assert_eq!(
        Method::Auto.resolve(Grid::new(48, 16).unwrap()).unwrap(),
        Method::Banded
    );
    assert_eq!(
        Method::Auto.resolve(Grid::new(48, 27).unwrap()).unwrap(),
        Method::Direct
    );
}

#[test]
fn methods_parse_from_their_names() {
    for name in ["auto", "direct", "banded", "sor"] {
        assert_eq!(name.parse::<Method>().unwrap().name(), name);
    }
    assert!(matches!(
        "cholesky".parse::<Method>(),
        Err(Error::InvalidInput { name: "solver", .. })
    ));
}

/// Inputs so extreme that the arithmetic overflows give an error, never a silent NaN;
/// subnormal and negative absolute pressures are refused.
#[test]
fn overflowing_or_unphysical_inputs_are_errors() {
    let mut s = solver(24, 8, Cavitation::Gumbel);
    let mut inp = busy_input();
    inp.viscosity = 1e300;
    assert!(
        matches!(s.solve(&inp), Err(Error::NonFinite { .. })),
        "{:?}",
        s.solve(&inp)
    );
    let mut inp = busy_input();
    inp.sliding_speed = 1e300;
    assert!(matches!(s.solve(&inp), Err(Error::NonFinite { .. })));
    let mut inp = busy_input();
    inp.radius = 1e-310;
    assert!(matches!(
        s.solve(&inp),
        Err(Error::InvalidInput { name: "radius", .. })
    ));
    let mut inp = busy_input();
    inp.p_bottom = -1e5;
    let err = s.solve(&inp).unwrap_err();
    assert!(matches!(
        err,
        Error::InvalidInput {
            name: "p_bottom",
            ..
        }
    ));
    assert!(err.to_string().contains("absolute pressure"));
    // Every result that is returned is finite.
    for u in [1e-200, 1e-3, 1e3, 1e100] {
        let mut inp = busy_input();
        inp.sliding_speed = u;
        if let Ok(sol) = s.solve(&inp) {
            let l = sol.loads;
            for v in [
                l.force,
                l.moment,
                l.friction_force,
                l.friction_moment,
                l.flow_bottom,
            ] {
                assert!(v.is_finite(), "U = {u}: {l:?}");
            }
        }
    }
}

fn barrel(height: f64, crest: f64, n: usize) -> reynolds::Profile {
    let ell = crest.max(L - crest);
    let table: Vec<(f64, f64)> = (0..=n)
        .map(|k| {
            let z = L * k as f64 / n as f64;
            (z, height * ((z - crest) / ell).powi(2))
        })
        .collect();
    reynolds::Profile {
        table: table.into(),
        ovality: 0.0,
        ..Default::default()
    }
}

/// The exact minimum film of a profiled, oval skirt against a dense brute-force search of
/// the same `h(θ, z)`.
#[test]
fn profiled_min_film_matches_brute_force() {
    for (ov, et, eb, z1) in [
        (0.0, 0.5 * C, -0.3 * C, L),
        (0.3e-6, 0.2 * C, 0.1 * C, 0.8 * L),
        (0.5e-6, -0.05 * C, 0.02 * C, L),
        (-0.4e-6, 0.6 * C, 0.6 * C, 0.7 * L),
    ] {
        let mut inp = base();
        inp.e_top = et;
        inp.e_bottom = eb;
        inp.band_end = z1;
        inp.profile = barrel(1.5e-6, 0.45 * L, 16);
        inp.profile.ovality = ov;
        let (h, z, t) = inp.min_film_at();
        // Dense samples in θ; in z a dense grid plus the table's stations (the profile is
        // piecewise linear by definition, so its kinks are where a minimum can hide).
        let mut zs: Vec<f64> = (0..=2000).map(|b| z1 * b as f64 / 2000.0).collect();
        zs.extend(inp.profile.table.iter().map(|p| p.0).filter(|&z| z <= z1));
        let mut best = f64::INFINITY;
        for a in 0..=8000 {
            let th = PI * a as f64 / 8000.0;
            for &zz in &zs {
                best = best.min(inp.film(th, zz));
            }
        }
        // Sampling θ every π/8000 misses the minimum by at most e·Δθ²/2 ≈ 2e-13 m.
        assert!(h <= best + 1e-15, "{h} > brute force {best}");
        assert!(best - h < 1e-12, "{h} vs {best}");
        assert!((inp.film(t, z) - h).abs() < 1e-18);
    }
}

/// A zero profile given as a table is the same film as none.
#[test]
fn zero_profile_is_no_profile() {
    let mut s = solver(48, 16, Cavitation::Gumbel);
    let plain = s.solve(&busy_input()).unwrap();
    let mut inp = busy_input();
    inp.profile = reynolds::Profile {
        table: vec![(0.0, 0.0), (L, 0.0)].into(),
        ovality: 0.0,
        ..Default::default()
    };
    let zero = s.solve(&inp).unwrap();
    assert!(rel(zero.loads.force, plain.loads.force) < 1e-14);
    assert!(rel(zero.loads.friction_force, plain.loads.friction_force) < 1e-14);
}

#[test]
fn bad_profiles_are_typed_errors() {
    let mut s = solver(24, 8, Cavitation::Gumbel);
    for table in [
        vec![(0.0, 0.0)],
        vec![(0.0, 0.0), (0.5 * L, 0.0)],
        vec![(0.0, 0.0), (0.6 * L, 1e-6), (0.4 * L, 0.0), (L, 0.0)],
        vec![(0.0, f64::NAN), (L, 0.0)],
    ] {
        let mut inp = base();
        inp.profile.table = table.into();
        assert!(
            matches!(s.solve(&inp), Err(Error::InvalidInput { .. })),
            "{:?}",
            inp.profile
        );
    }
    // A profile that closes the gap is contact.
    let mut inp = base();
    inp.profile.table = vec![(0.0, 0.0), (L, -1.1 * C)].into();
    assert!(matches!(s.solve(&inp), Err(Error::Contact { .. })));
}

/// Contact loads against a direct evaluation of the formula on a concentric, parallel
/// piston displaced toward the thrust side: `F_c = −∫∫ p_c(h) cos θ R dθ dz` by an
/// independent midpoint quadrature in θ on a fine grid.
#[test]
fn contact_loads_match_an_independent_quadrature() {
    use reynolds::Asperity;
    let a = Asperity {
        roughness: 0.3e-6,
        density: 0.04,
        ratio: 0.001,
        modulus: 1e11,
        friction: 0.1,
        model: reynolds::contact::AsperityModel::HuFit,
    };
    let mut inp = base();
    let e = C - 2.0 * a.roughness; // λ = 2 at θ = 0
    inp.e_top = e;
    inp.e_bottom = e;
    inp.sliding_speed = -2.0;
    let g = Grid::new(720, 8).unwrap();
    let st = reynolds::assemble::Stencil::new(g, &inp);
    let c = a.loads(&inp, &st);
    let n = 200_000;
    let mut f = 0.0;
    for k in 0..n {
        let th = 2.0 * PI * (k as f64 + 0.5) / n as f64;
        f -= a.pressure(C - e * th.cos()) * th.cos();
    }
    let f = f * R * (2.0 * PI / n as f64) * L;
    assert!(rel(c.force, f) < 1e-3, "{} vs {f}", c.force);
    assert!(
        c.force < 0.0,
        "contact pushes the piston off the thrust wall"
    );
    // Uniform along z: the moment about the mid-piston pin vanishes.
    assert!(c.moment.abs() < 1e-9 * c.force.abs() * L);
    // Up-stroke (U < 0): friction on the piston points down (+z), f_b times the normal load.
    let normal: f64 = {
        let mut s = 0.0;
        for k in 0..n {
            let th = 2.0 * PI * (k as f64 + 0.5) / n as f64;
            s += a.pressure(C - e * th.cos());
        }
        s * R * (2.0 * PI / n as f64) * L
    };
    assert!(rel(c.friction, 0.1 * (2.0f64 / 1e-3).tanh() * normal) < 1e-3);
    // Friction on the thrust side in the up-stroke turns the skirt bottom toward −x.
    assert!(c.friction_moment < 0.0);
    // Below the onset λ = 4 nothing touches.
    let mut far = inp.clone();
    far.e_top = C - 4.01 * a.roughness;
    far.e_bottom = far.e_top;
    assert_eq!(a.loads(&far, &st).force, 0.0);
}

#[test]
fn jfo_with_sor_is_refused_at_construction() {
    let g = Grid::new(24, 8).unwrap();
    let err = FilmSolver::new(g, Cavitation::Jfo, "sor".parse().unwrap()).unwrap_err();
    match err {
        reynolds::Error::InvalidInput { name, value, .. } => {
            assert_eq!(name, "solver");
            assert_eq!(value, reynolds::Value::Name("sor".into()));
        }
        other => panic!("expected InvalidInput, got {other:?}"),
    }
}

/// The mass-conserving film factorises its band LU whatever is asked: `auto` and `banded`
/// name it (reported as `banded`), `direct` would be ignored and is refused, in the film
/// solver and in the stepper alike; the stepper builds no other factorisation for it.
#[test]
fn jfo_reports_its_band_lu_and_refuses_an_ignored_solver() {
    use reynolds::{Model, Stepper};
    let g = Grid::new(24, 8).unwrap();
    for m in [Method::Auto, Method::Banded] {
        let s = FilmSolver::new(g, Cavitation::Jfo, m).unwrap();
        assert_eq!(s.method(), Method::Banded);
    }
    let err = FilmSolver::new(g, Cavitation::Jfo, Method::Direct).unwrap_err();
    assert!(
        matches!(err, Error::InvalidInput { name: "solver", .. }),
        "{err}"
    );
    let p = common::piston();
    let model = Model::new(Cavitation::Jfo);
    let s = Stepper::with_model(p, g, model.clone(), Method::Auto).unwrap();
    assert_eq!(s.method(), Method::Banded);
    let err = Stepper::with_model(p, g, model, Method::Direct).unwrap_err();
    assert!(
        matches!(err, Error::InvalidInput { name: "solver", .. }),
        "{err}"
    );
}

//! The asperity pressure laws: the tabulated Gaussian `F_{5/2}` against its defining
//! integral (evaluated here by an independent rule), its monotonicity, the slopes against
//! differences, the Hu fit continued below `λ = 0`, and the loads' derivatives.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use reynolds::assemble::Stencil;
use reynolds::contact::{gaussian, AsperityModel};
use reynolds::{Asperity, FilmInput, Grid, Profile};

fn asperity(model: AsperityModel) -> Asperity {
    Asperity {
        roughness: 0.4e-6,
        density: 0.04,
        ratio: 0.001,
        modulus: 1e11,
        friction: 0.1,
        model,
    }
}

/// `F_n(λ) = (2π)^{-1/2} ∫_λ^∞ (s − λ)^n e^{−s²/2} ds` by composite Simpson in `t = s − λ`
/// (4e5 panels up to where the integrand is below 1e-40; the `t^n` start costs
/// `O(Δt^{n+1})`, below 1e-12 relative here) — a rule apart from the kernel's.
fn f_simpson(n: f64, lambda: f64) -> f64 {
    let t_max = 14.0 + (-lambda).max(0.0);
    let panels = 400_000;
    let dt = t_max / panels as f64;
    let g = |t: f64| t.powf(n) * (-(lambda + t).powi(2) / 2.0).exp();
    let mut sum = g(0.0) + g(t_max);
    for k in 1..panels {
        sum += g(k as f64 * dt) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * dt / 3.0 / (2.0 * std::f64::consts::PI).sqrt()
}

#[test]
fn gaussian_table_matches_the_integral_and_is_monotone() {
    // Against Simpson's rule over the table: ≤ 1e-10 relative (achieved 1.4e-11).
    let mut worst: f64 = 0.0;
    for k in 0..=220 {
        let lambda = -3.97 + 0.0499 * k as f64;
        if lambda >= gaussian::CUTOFF {
            break;
        }
        let exact = f_simpson(2.5, lambda);
        let (f, _) = gaussian::f52(lambda);
        worst = worst.max((f / exact - 1.0).abs());
    }
    eprintln!("table vs Simpson: worst relative {worst:.2e}");
    assert!(worst < 1e-10, "{worst}");
    // F_{5/2}(0) from its closed form (2π)^{-1/2} ∫_0^∞ s^{5/2} e^{−s²/2} ds
    // = (2π)^{-1/2} 2^{3/4} Γ(7/4).
    let gamma_7_4 = 0.919_062_526_848_883_5;
    let f0 = 2f64.powf(0.75) * gamma_7_4 / (2.0 * std::f64::consts::PI).sqrt();
    assert!((gaussian::f52(0.0).0 / f0 - 1.0).abs() < 1e-12);
    // Monotone and smooth: the interpolant decreases everywhere (fine sampling across the
    // nodes), and its slope is −(5/2) F_{3/2} (≤ 1e-8 relative; achieved 1.1e-9, the
    // cubic's O(Δλ³) in the slope).
    let mut last = f64::INFINITY;
    for k in 0..110_000 {
        let lambda = gaussian::LOW + 1e-4 * k as f64 + 3.3e-6;
        if lambda >= gaussian::CUTOFF {
            break;
        }
        let (f, d) = gaussian::f52(lambda);
        assert!(f < last && d < 0.0, "{lambda}");
        last = f;
        if k % 997 == 0 {
            let slope = -2.5 * f_simpson(1.5, lambda);
            assert!((d / slope - 1.0).abs() < 1e-8, "{lambda}: {d} vs {slope}");
        }
    }
    // Below the table the integral itself: continuous across LOW.
    let (a, b) = (
        gaussian::f52(gaussian::LOW - 1e-12).0,
        gaussian::f52(gaussian::LOW).0,
    );
    assert!((a / b - 1.0).abs() < 1e-10);
}

#[test]
fn pressure_laws_and_their_slopes() {
    for model in [AsperityModel::HuFit, AsperityModel::Gaussian] {
        let a = asperity(model);
        let s = a.roughness;
        // The slope against central differences, above and below λ = 0 (≤ 1e-7).
        for lambda in [-1.5, -0.3, 0.0, 0.2, 1.0, 2.5, 3.5] {
            let h = lambda * s;
            let d = 1e-6 * s;
            let fd = (a.pressure(h + d) - a.pressure(h - d)) / (2.0 * d);
            let slope = a.pressure_slope(h);
            assert!(
                (slope / fd - 1.0).abs() < 1e-7,
                "{model:?} {lambda}: {slope} vs {fd}"
            );
            assert!(a.pressure(h) > 0.0 && slope < 0.0);
        }
        assert_eq!(a.pressure(a.onset()), 0.0);
    }
    // The fit is not clamped at λ = 0: A (Ω − λ)^Z continues below (λ = −0.5).
    let a = asperity(AsperityModel::HuFit);
    let expect = a.stiffness() * 4.4086e-5 * 4.5f64.powf(6.804);
    assert!((a.pressure(-0.5 * a.roughness) / expect - 1.0).abs() < 1e-14);
    assert_eq!(a.onset(), 4.0 * a.roughness);
    assert_eq!(
        asperity(AsperityModel::Gaussian).onset(),
        gaussian::CUTOFF * a.roughness
    );
}

#[test]
fn gaussian_load_derivatives_match_differences() {
    let g = Grid::new(48, 12).unwrap();
    let a = asperity(AsperityModel::Gaussian);
    let c = 2e-6;
    let mut inp = FilmInput {
        radius: 11.5e-3,
        clearance: c,
        viscosity: 5e-3,
        piston_length: 22e-3,
        band_end: 20e-3,
        pin_z: 11e-3,
        e_top: c - 0.5 * a.roughness,
        e_bottom: 0.2 * c,
        de_top: 0.0,
        de_bottom: 0.0,
        sliding_speed: 1.0,
        p_top: 1e5,
        p_bottom: 1e5,
        profile: Profile::default(),
    };
    let st = Stencil::new(g, &inp);
    let base = a.loads(&inp, &st);
    assert!(base.normal_load > base.force.abs() && base.force < 0.0);
    for w in 0..2 {
        let der = a.loads_derivative(&inp, &st, w);
        let d = 1e-6 * a.roughness;
        let mut plus = inp.clone();
        let mut minus = inp.clone();
        if w == 0 {
            plus.e_top += d;
            minus.e_top -= d;
        } else {
            plus.e_bottom += d;
            minus.e_bottom -= d;
        }
        let (lp, lm) = (
            a.loads(&plus, &Stencil::new(g, &plus)).as_array(),
            a.loads(&minus, &Stencil::new(g, &minus)).as_array(),
        );
        for q in 0..4 {
            let fd = (lp[q] - lm[q]) / (2.0 * d);
            let scale = der[q].abs().max(1e-6 * der[0].abs());
            assert!(
                (der[q] - fd).abs() < 1e-6 * scale,
                "w {w} q {q}: {} vs {fd}",
                der[q]
            );
        }
    }
    inp.e_top = 0.0;
    inp.e_bottom = 0.0;
    let centred = a.loads(&inp, &Stencil::new(g, &inp));
    // Centred, λ = 5 everywhere: the Gaussian law still carries a (tiny) load, the fit none.
    assert!(centred.normal_load > 0.0);
    let hu = asperity(AsperityModel::HuFit).loads(&inp, &Stencil::new(g, &inp));
    assert_eq!(hu.normal_load, 0.0);
}

#[test]
fn nodal_pressures_are_the_law_of_the_loads_and_refuse_non_finite_films() {
    // The wear map's nodal pressures: each one K E* F(λ) with F by the independent Simpson
    // rule (Gaussian, 1e-9 relative: the table's 1.4e-11 with margin), zero from the onset.
    let a = asperity(AsperityModel::Gaussian);
    let sigma = a.roughness;
    let lambdas = [-1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 4.5, 6.5, 7.0, 8.0];
    let film: Vec<f64> = lambdas.iter().map(|l| l * sigma).collect();
    let p = a.pressures(&film).unwrap();
    let k_e = 16.0 * std::f64::consts::SQRT_2 / 15.0
        * std::f64::consts::PI
        * 0.04_f64.powi(2)
        * 0.001_f64.sqrt()
        * 0.5e11;
    for (l, got) in lambdas.iter().zip(&p) {
        if *l >= gaussian::CUTOFF {
            assert_eq!(*got, 0.0, "λ = {l}");
        } else {
            let want = k_e * f_simpson(2.5, *l);
            assert!(
                (got / want - 1.0).abs() < 1e-9,
                "λ = {l}: {got} against {want}"
            );
        }
    }
    // The fit: A (4 − λ)^Z below 4, zero from 4 on.
    let hu = asperity(AsperityModel::HuFit);
    let q = hu.pressures(&film).unwrap();
    for (l, got) in lambdas.iter().zip(&q) {
        let want = if *l < 4.0 {
            k_e * 4.4086e-5 * (4.0 - l).powf(6.804)
        } else {
            0.0
        };
        assert!(
            (got - want).abs() <= 1e-12 * want,
            "λ = {l}: {got} against {want}"
        );
    }
    for bad in [f64::NAN, f64::INFINITY] {
        let err = a.pressures(&[sigma, bad]).unwrap_err();
        assert!(err.to_string().starts_with("film = "), "{err}");
    }
    let mut wrong = a;
    wrong.roughness = -1.0;
    assert!(wrong.pressures(&film).is_err());
}

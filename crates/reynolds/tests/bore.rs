//! The bore's own profile in the kernel: the straight bore's identity, the exact minimum
//! film over the bore's breakpoints, a uniform bore deviation as a uniform gap, the film's
//! mass balance with the bore sliding under it, and the inputs it refuses.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use reynolds::cavitation::jfo::Jfo;
use reynolds::{
    Bore, Cavitation, EndSupply, Error, FilmInput, FilmSolver, Grid, Method, Model, PistonParams,
    Profile, State, StepInput, Stepper,
};

const C: f64 = 4e-6;
const L: f64 = 22e-3;
const R: f64 = 11.5e-3;

fn film() -> FilmInput {
    FilmInput {
        radius: R,
        clearance: C,
        viscosity: 5e-3,
        piston_length: L,
        band_end: L,
        pin_z: 11e-3,
        e_top: 0.4 * C,
        e_bottom: -0.3 * C,
        de_top: 3e-5,
        de_bottom: -5e-5,
        sliding_speed: -3.0,
        p_top: 8e5,
        p_bottom: 1.148e5,
        profile: Profile::default(),
    }
}

fn solver(cav: Cavitation) -> FilmSolver {
    FilmSolver::new(Grid::new(48, 16).unwrap(), cav, Method::Auto).unwrap()
}

fn piston() -> PistonParams {
    PistonParams {
        mass: 0.043,
        inertia_pin: 3.93e-6,
        radius: R,
        length: L,
        pin_z: 11e-3,
        cg_z: 11e-3,
        clearance: C,
        viscosity: 5e-3,
    }
}

/// A few steps of a down-stroke from TDC with the displacement given.
fn steps() -> Vec<StepInput> {
    let dt = 1.0 / (60.0 * 360.0);
    (1..=6)
        .map(|k| {
            let phi = k as f64 * std::f64::consts::PI / 180.0;
            StepInput {
                crank_angle: phi,
                dt,
                sliding_speed: 7.5e-3 * 2.0 * std::f64::consts::PI * 60.0 * phi.sin(),
                displacement: Some(7.5e-3 * (1.0 - phi.cos())),
                band_end: L,
                p_top: 9e5,
                p_bottom: 1.148e5,
                axial_force: 300.0,
                tan_beta: 0.02,
            }
        })
        .collect()
}

fn tilted() -> State {
    State {
        e_top: 0.3 * C,
        e_bottom: -0.2 * C,
        v_top: 0.0,
        v_bottom: 0.0,
    }
}

/// A straight bore read anywhere is the film without one, bit for bit: the film solver at a
/// displaced crown, with and without a skirt profile, and the stepper over a few steps.
#[test]
fn a_straight_bore_gives_todays_results_bit_for_bit() {
    let skirt: Vec<(f64, f64)> = vec![(0.0, 1e-6), (0.4 * L, 0.0), (L, 0.8e-6)];
    for table in [Vec::new(), skirt] {
        let mut plain = film();
        plain.profile.table = table.clone().into();
        let mut moved = plain.clone();
        moved.profile.crown = 7.3e-3;
        for cav in [Cavitation::None, Cavitation::Gumbel, Cavitation::Reynolds] {
            let (a, b) = (
                solver(cav).solve(&plain).unwrap(),
                solver(cav).solve(&moved).unwrap(),
            );
            assert_eq!(a.pressure, b.pressure);
            assert_eq!(a.loads, b.loads);
            assert_eq!((a.min_film, a.min_film_z), (b.min_film, b.min_film_z));
        }
    }
    for cav in [Cavitation::Gumbel, Cavitation::Jfo] {
        let run = |displaced: bool| {
            let mut st = Stepper::new(piston(), Grid::new(24, 8).unwrap(), cav).unwrap();
            st.set_state(tilted()).unwrap();
            let mut inputs = steps();
            if !displaced {
                inputs.iter_mut().for_each(|s| s.displacement = None);
            }
            st.run(&inputs).unwrap()
        };
        // The displacement changes only the swept-volume conversion of the superposed
        // models' end flows (an existing path): compare the film's own outputs.
        for (a, b) in run(true).iter().zip(run(false).iter()) {
            assert_eq!(
                (
                    a.e_top,
                    a.e_bottom,
                    a.force,
                    a.moment,
                    a.friction_force,
                    a.min_film
                ),
                (
                    b.e_top,
                    b.e_bottom,
                    b.force,
                    b.moment,
                    b.friction_force,
                    b.min_film
                )
            );
        }
    }
}

/// The minimum film over the band against a dense brute-force search of the same gap,
/// with the bore's breakpoints (mapped to `z = ζ − s`) between the skirt's: a bore with a
/// narrow waist inside the band is found at the waist.
#[test]
fn the_minimum_film_considers_the_bores_breakpoints() {
    let mut inp = film();
    inp.e_top = 0.35 * C;
    inp.e_bottom = 0.25 * C;
    inp.profile.table = vec![(0.0, 0.5e-6), (0.3 * L, 0.0), (L, 0.6e-6)].into();
    // A waist 1.2 µm deep at ζ = 15 mm, flat elsewhere.
    inp.profile.bore = Bore::new(vec![
        (0.0, 0.0),
        (14e-3, 0.0),
        (15e-3, -1.2e-6),
        (16e-3, 0.0),
        (40e-3, 0.0),
    ]);
    for crown in [0.0, 2.5e-3, 6.0e-3, 9.0e-3, 14.5e-3] {
        inp.profile.crown = crown;
        let (h, z, _) = inp.min_film_at();
        let mut brute = f64::INFINITY;
        let (nt, nz) = (720, 22_001);
        for j in 0..nz {
            let zz = L * j as f64 / (nz - 1) as f64;
            for i in 0..nt {
                let t = std::f64::consts::PI * i as f64 / (nt - 1) as f64;
                brute = brute.min(inp.film(t, zz));
            }
        }
        // The exact minimum is never above the sampled one and the samples (1 µm apart in
        // z, 0.25° in θ) come within 2e-10 m of it.
        assert!(h <= brute + 1e-18, "crown {crown}: {h} > {brute}");
        assert!(brute - h < 2e-10, "crown {crown}: {h} vs {brute}");
        let waist = 15e-3 - crown;
        if (0.0..=L).contains(&waist) {
            assert!(
                (z - waist).abs() < 1e-12,
                "crown {crown}: the minimum at {z}, the waist at {waist}"
            );
        }
    }
}

/// A uniform bore deviation δ is a uniform gap: bit for bit the film of a uniform skirt
/// deviation δ, and to round-off that of a clearance C + δ (the stencil is scaled by C).
#[test]
fn a_uniform_bore_deviation_is_a_clearance_change() {
    let d = 0.7e-6;
    let mut bore = film();
    bore.profile.bore = Bore::new(vec![(0.0, d), (30e-3, d)]);
    bore.profile.crown = 4.1e-3;
    let mut skirt = film();
    skirt.profile.table = vec![(0.0, d), (L, d)].into();
    let mut wider = film();
    wider.clearance = C + d;
    for cav in [Cavitation::None, Cavitation::Gumbel, Cavitation::Reynolds] {
        let a = solver(cav).solve(&bore).unwrap();
        let b = solver(cav).solve(&skirt).unwrap();
        let c = solver(cav).solve(&wider).unwrap();
        let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-300);
        assert_eq!(a.pressure, b.pressure);
        assert_eq!(a.loads, b.loads);
        let scale = a.pressure.iter().fold(0.0_f64, |m, p| m.max(p.abs()));
        let dp = a
            .pressure
            .iter()
            .zip(&c.pressure)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        // Measured 2e-15 of the largest pressure; 1e-12 leaves the factorisation's round-off.
        assert!(dp < 1e-12 * scale, "{cav:?}: {dp}");
        // The loads and flows: measured within 2e-15 relative; 1e-12 allowed.
        assert!(rel(a.loads.force, c.loads.force) < 1e-12);
        assert!(rel(a.loads.friction_force, c.loads.friction_force) < 1e-12);
        assert!(rel(a.loads.flow_bottom, c.loads.flow_bottom) < 1e-12);
        assert!((a.min_film - c.min_film).abs() < 1e-12 * C);
    }
}

/// With the bore sliding under the piston the film's end flows (second-order one-sided
/// differences, independent of the cell balance) close the oil balance of the band in the
/// piston's frame: `q_p(0) − q_p(z1) = ∫∫ ∂h/∂t dA = 2πR U (δ_b(s + z1) − δ_b(s))` for a
/// piston at rest laterally, and the sign of that squeeze is the one derived.
#[test]
fn the_bores_sliding_squeeze_closes_the_oil_balance() {
    let mut inp = film();
    (inp.e_top, inp.e_bottom, inp.de_top, inp.de_bottom) = (0.0, 0.0, 0.0, 0.0);
    inp.p_top = inp.p_bottom;
    // 1.5 µm more clearance over 30 mm of bore: a taper opening toward the crankcase.
    inp.profile.bore = Bore::new(vec![(0.0, 0.0), (30e-3, 1.5e-6)]);
    inp.profile.crown = 5e-3;
    let b = inp.profile.bore.clone();
    for u in [-3.0, 3.0] {
        inp.sliding_speed = u;
        let sol = FilmSolver::new(Grid::new(8, 161).unwrap(), Cavitation::None, Method::Direct)
            .unwrap()
            .solve(&inp)
            .unwrap();
        let area = |z: f64| 2.0 * std::f64::consts::PI * R * (C + b.deviation(5e-3 + z));
        let q_top = sol.loads.flow_top - u * area(0.0);
        let q_bottom = sol.loads.flow_bottom - u * area(L);
        let squeeze =
            2.0 * std::f64::consts::PI * R * u * (b.deviation(5e-3 + L) - b.deviation(5e-3));
        // The ends' one-sided differences are second order: 3.6e-6 of the Couette flow
        // measured at 161 axial nodes; 1e-4 of it allowed. The squeeze is 52 % of it, so
        // a squeeze left out or of the wrong sign fails by orders.
        let couette = (u * area(0.0) / 2.0).abs();
        assert!(
            (q_top - q_bottom - squeeze).abs() < 1e-4 * couette,
            "U = {u}: {} vs {squeeze}",
            q_top - q_bottom
        );
    }
}

/// Inputs a bore profile cannot be used with name what is missing.
#[test]
fn a_bore_profile_refuses_what_it_cannot_use() {
    let bore = Bore::new(vec![(0.0, 0.0), (30e-3, 1e-6)]);
    let mut st = Stepper::new(piston(), Grid::new(24, 8).unwrap(), Cavitation::Gumbel).unwrap();
    st.set_profile(Profile {
        bore: bore.clone(),
        ..Default::default()
    })
    .unwrap();
    st.set_state(tilted()).unwrap();
    let mut s = steps()[0];
    s.displacement = None;
    match st.step(&s) {
        Err(Error::InvalidInput { name, .. }) => assert_eq!(name, "displacement"),
        other => panic!("{other:?}"),
    }
    let mut inp = film();
    (inp.de_top, inp.de_bottom) = (0.0, 0.0);
    inp.profile.bore = bore;
    match solver(Cavitation::Jfo).solve(&inp) {
        Err(Error::InvalidInput { name, .. }) => assert_eq!(name, "bore_profile"),
        other => panic!("{other:?}"),
    }
    for bad in [
        vec![(0.0, 0.0)],
        vec![(0.0, 0.0), (0.0, 1e-6)],
        vec![(-1e-3, 0.0), (1e-3, 0.0)],
        vec![(0.0, f64::NAN), (1e-3, 0.0)],
    ] {
        let mut inp = film();
        inp.profile.bore = Bore::new(bad.clone());
        assert!(
            matches!(
                solver(Cavitation::Gumbel).solve(&inp),
                Err(Error::InvalidInput { .. })
            ),
            "{bad:?}"
        );
    }
}

/// The bore's exact integral over a piecewise-linear table (against the trapezoid rule on
/// a fine grid, exact for it up to the pieces' kinks, which fall on the grid).
#[test]
fn the_bores_integral_is_exact() {
    let b = Bore::new(vec![(1e-3, 1e-6), (4e-3, -2e-6), (10e-3, 3e-6)]);
    let n = 110_000;
    let (lo, hi) = (0.0, 11e-3);
    let h = (hi - lo) / n as f64;
    let mut sum = 0.0;
    for k in 0..n {
        let (a, c) = (lo + k as f64 * h, lo + (k + 1) as f64 * h);
        sum += 0.5 * h * (b.deviation(a) + b.deviation(c));
    }
    assert!((b.integral(lo, hi) - sum).abs() < 1e-15);
    assert!((b.integral(hi, lo) + sum).abs() < 1e-15);
    assert_eq!(b.integral(2e-3, 2e-3), 0.0);
    // Inside one piece: the mean of the ends times the length.
    let want = 0.5 * (b.deviation(5e-3) + b.deviation(7e-3)) * 2e-3;
    assert!((b.integral(5e-3, 7e-3) - want).abs() < 1e-20);
}

/// Where nothing cavitates the mass-conserving film is the Reynolds equation: over a
/// tapered bore at a constant sliding speed, `jfo`'s storage `(h(s + UΔt) − h(s))/Δt` is
/// exactly the superposed models' `U δ_b'`, so a `jfo` stepper and a `none` stepper take the
/// same steps to round-off (the lateral squeeze, the wedge and the bore's squeeze all
/// active). Without the bore's squeeze in `jfo` its bore term would be `+c_U Δδ̄_b` instead
/// of `−c_U Δδ̄_b`: the bore's pressure would change sign.
#[test]
fn jfo_carries_the_bores_sliding_squeeze_like_the_superposed_models() {
    // Narrowing toward the crankcase, the piston moving down: the bore's wedge raises the
    // pressure, so nothing cavitates. The crown starts at TDC, where the stepper starts it.
    let bore = Bore::new(vec![(0.0, 0.15e-6), (30e-3, 0.0)]);
    let (u, dt) = (1.0, 1.0 / (60.0 * 360.0));
    let inputs: Vec<StepInput> = (1..=8)
        .map(|k| StepInput {
            crank_angle: k as f64 * 1e-2,
            dt,
            sliding_speed: u,
            displacement: Some(u * dt * k as f64),
            band_end: L,
            p_top: 3e5,
            p_bottom: 3e5,
            axial_force: 200.0,
            tan_beta: 0.03,
        })
        .collect();
    let run = |model: Model| {
        let mut st =
            Stepper::with_model(piston(), Grid::new(24, 12).unwrap(), model, Method::Auto).unwrap();
        st.set_profile(Profile {
            bore: bore.clone(),
            ..Default::default()
        })
        .unwrap();
        st.set_state(tilted()).unwrap();
        let out = st.run(&inputs).unwrap();
        (out, st.last_film().unwrap().pressure.clone())
    };
    let mut jfo = Model::new(Cavitation::Jfo);
    jfo.jfo = Jfo {
        cavity_pressure: Some(1e4),
        supply: EndSupply::FLOODED,
        ..Jfo::default()
    };
    let ((a, pa), (b, pb)) = (run(jfo), run(Model::new(Cavitation::None)));
    // The last step's pressures: the bore's wedge and squeeze are 0.13 MPa here.
    let scale = pb.iter().fold(0.0_f64, |m, p| m.max((p - 3e5).abs()));
    let dp = pa
        .iter()
        .zip(&pb)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(scale > 5e4, "{scale}");
    // Measured 8e-13 of it (forces 2e-12, positions 1e-16 C, friction 3e-16); 1e-9 allowed.
    assert!(dp < 1e-9 * scale, "{dp} of {scale}");
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.cavitated_fraction, 0.0);
        let rel = |p: f64, q: f64, s: f64| (p - q).abs() / s;
        assert!(
            rel(x.e_top, y.e_top, C) < 1e-9,
            "{} vs {}",
            x.e_top,
            y.e_top
        );
        assert!(rel(x.e_bottom, y.e_bottom, C) < 1e-9);
        assert!(
            rel(x.force, y.force, y.force.abs()) < 1e-9,
            "{} vs {}",
            x.force,
            y.force
        );
        assert!(rel(x.friction_force, y.friction_force, y.friction_force.abs()) < 1e-9);
    }
}

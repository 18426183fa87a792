//! The stepper against the film kernel's squeeze damping and its own load integrals.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use reynolds::{
    Cavitation, Error, FilmInput, FilmSolver, Grid, Method, Model, PistonParams, Profile, State,
    StepInput, StepOutput, Stepper,
};

use common::piston;

fn still(tan_beta: f64, axial_force: f64) -> StepInput {
    StepInput {
        crank_angle: 1.0,
        dt: 1.0 / (60.0 * 360.0),
        sliding_speed: 0.0,
        displacement: None,
        band_end: 22e-3,
        p_top: 2e5,
        p_bottom: 2e5,
        axial_force,
        tan_beta,
    }
}

/// Under a constant side force at the pin and no sliding, the velocity after one step is
/// the squeeze film's terminal velocity `D v = Q` (the inertia is negligible), with `D` the
/// kernel's damping matrix and `Q = T_x (1 − z_p/L, z_p/L)` the generalised force.
#[test]
fn terminal_velocity_matches_the_squeeze_damping_matrix() {
    let p = piston();
    let grid = Grid::new(48, 16).unwrap();
    let mut st = Stepper::new(p, grid, Cavitation::None).unwrap();
    let e = (0.2 * p.clearance, -0.1 * p.clearance);
    st.set_state(State {
        e_top: e.0,
        e_bottom: e.1,
        v_top: 0.0,
        v_bottom: 0.0,
    })
    .unwrap();
    let input = still(-0.05, 400.0); // T_x = −400 · (−0.05) = 20 N toward +x
    let out = st.step(&input).unwrap();
    let tx = -(400.0 + out.friction_force) * -0.05;
    assert!((out.side_force - tx).abs() < 1e-12 * tx.abs());

    let film = FilmInput {
        radius: p.radius,
        clearance: p.clearance,
        viscosity: p.viscosity,
        piston_length: p.length,
        band_end: input.band_end,
        pin_z: p.pin_z,
        e_top: e.0,
        e_bottom: e.1,
        de_top: 0.0,
        de_bottom: 0.0,
        sliding_speed: 0.0,
        p_top: input.p_top,
        p_bottom: input.p_bottom,
        profile: Default::default(),
    };
    let d = FilmSolver::new(grid, Cavitation::None, Method::Direct)
        .unwrap()
        .squeeze_damping(&film)
        .unwrap();
    let s = p.pin_z / p.length;
    let q = [out.side_force * (1.0 - s), out.side_force * s];
    let det = d[0][0] * d[1][1] - d[0][1] * d[1][0];
    let v = [
        (d[1][1] * q[0] - d[0][1] * q[1]) / det,
        (-d[1][0] * q[0] + d[0][0] * q[1]) / det,
    ];
    // The mass term m v/dt is about 1e-4 of the damping term D v here.
    for (got, want) in [(out.v_top, v[0]), (out.v_bottom, v[1])] {
        assert!(
            (got - want).abs() < 2e-3 * want.abs().max(v[0].abs()),
            "{got} vs {want}"
        );
    }
    assert!(
        out.v_top > 0.0,
        "a push toward +x moves the piston toward +x"
    );
    assert!(out.residual < 1e-9);
}

/// A sliding, compressing, tilted-film step: every term of the stepper is active.
fn compression_step() -> StepInput {
    StepInput {
        crank_angle: 4.0,
        dt: 1.0 / (60.0 * 360.0),
        sliding_speed: -2.5,
        displacement: None,
        band_end: 20e-3,
        p_top: 9e5,
        p_bottom: 1.148e5,
        axial_force: 300.0,
        tan_beta: -0.06,
    }
}

/// The piston displaced and tilted (`e_t = 0.3 C`, `e_b = −0.2 C`), at rest.
fn tilted(p: &PistonParams) -> State {
    State {
        e_top: 0.3 * p.clearance,
        e_bottom: -0.2 * p.clearance,
        v_top: 0.0,
        v_bottom: 0.0,
    }
}

/// The stepper's load functionals equal the kernel's integrals of the same field.
#[test]
fn stepper_loads_equal_film_solver_loads() {
    let p = piston();
    let grid = Grid::new(48, 16).unwrap();
    for cav in [Cavitation::None, Cavitation::Gumbel, Cavitation::Reynolds] {
        let mut st = Stepper::new(p, grid, cav).unwrap();
        let (et, eb) = (tilted(&p).e_top, tilted(&p).e_bottom);
        st.set_state(tilted(&p)).unwrap();
        let input = compression_step();
        let out = st.step(&input).unwrap();
        let film = FilmInput {
            radius: p.radius,
            clearance: p.clearance,
            viscosity: p.viscosity,
            piston_length: p.length,
            band_end: input.band_end,
            pin_z: p.pin_z,
            e_top: et,
            e_bottom: eb,
            de_top: out.v_top,
            de_bottom: out.v_bottom,
            sliding_speed: input.sliding_speed,
            p_top: input.p_top,
            p_bottom: input.p_bottom,
            profile: Default::default(),
        };
        let sol = FilmSolver::new(grid, cav, Method::Direct)
            .unwrap()
            .solve(&film)
            .unwrap();
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-30);
        assert!(
            rel(out.force, sol.loads.force) < 1e-7,
            "{cav:?}: {} vs {}",
            out.force,
            sol.loads.force
        );
        assert!(rel(out.moment, sol.loads.moment) < 1e-7, "{cav:?}");
        assert!(
            rel(out.friction_force, sol.loads.friction_force) < 1e-7,
            "{cav:?}"
        );
        assert!(
            rel(out.friction_moment, sol.loads.friction_moment) < 1e-7,
            "{cav:?}"
        );
        assert!(
            rel(out.flow_bottom, sol.loads.flow_bottom) < 1e-7,
            "{cav:?}"
        );
        // Side force balanced by the film (negligible inertia).
        assert!(
            (out.side_force + out.force).abs() < 1e-2 * out.side_force.abs(),
            "{cav:?}"
        );
    }
}

#[test]
fn contact_is_reported_in_the_step_that_reaches_the_wall() {
    let p = piston();
    let mut st = Stepper::new(p, Grid::new(24, 8).unwrap(), Cavitation::Gumbel).unwrap();
    let start = State {
        e_top: 0.999 * p.clearance,
        e_bottom: 0.0,
        v_top: 0.0,
        v_bottom: 0.0,
    };
    st.set_state(start).unwrap();
    // A mega-newton side force toward +x carries the crown past the wall within a step.
    let mut input = still(0.05, -2e7);
    input.crank_angle = 0.5;
    let err = st.step(&input).unwrap_err();
    match err {
        Error::Contact {
            crank_angle, h_min, ..
        } => {
            assert_eq!(crank_angle, Some(0.5));
            assert!(h_min <= 0.0);
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("28.65°"), "{err}");
    // The failed step leaves the state as it was.
    assert_eq!(st.state(), start);
}

/// A state whose velocity would carry the piston through the wall in one step (the issue's
/// `set_state(0, 0, 1e6, 0)`) fails in that step, not the next.
#[test]
fn a_huge_initial_velocity_is_a_contact_in_the_first_step() {
    let p = piston();
    let mut st = Stepper::new(p, Grid::new(24, 8).unwrap(), Cavitation::Gumbel).unwrap();
    st.set_state(State {
        v_top: 1e6,
        ..State::default()
    })
    .unwrap();
    let err = st.step(&still(0.0, 0.0)).unwrap_err();
    assert!(
        matches!(
            err,
            Error::Contact {
                crank_angle: Some(_),
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn bad_piston_parameters_are_typed_errors() {
    let mut p = piston();
    p.pin_z = 0.03;
    let e = Stepper::new(p, Grid::new(24, 8).unwrap(), Cavitation::Gumbel).unwrap_err();
    assert!(matches!(e, Error::InvalidInput { name: "pin_z", .. }));
    let mut p = piston();
    p.cg_z = 0.0;
    p.inertia_pin = 1e-9;
    let e = Stepper::new(p, Grid::new(24, 8).unwrap(), Cavitation::Gumbel).unwrap_err();
    assert!(matches!(
        e,
        Error::InvalidInput {
            name: "inertia_pin",
            ..
        }
    ));
    let mut st = Stepper::new(piston(), Grid::new(24, 8).unwrap(), Cavitation::Gumbel).unwrap();
    let e = st
        .set_state(State {
            e_top: 5e-6,
            ..State::default()
        })
        .unwrap_err();
    assert!(matches!(e, Error::InvalidInput { name: "e_top", .. }));
    let mut bad = still(0.0, 0.0);
    bad.dt = 0.0;
    assert!(matches!(
        st.step(&bad),
        Err(Error::InvalidInput { name: "dt", .. })
    ));
}

#[test]
fn band_and_sparse_steppers_agree() {
    let p = piston();
    let grid = Grid::new(48, 16).unwrap();
    for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
        let run = |banded: bool| {
            let mut st = Stepper::with_model(
                p,
                grid,
                Model::new(cav),
                if banded {
                    Method::Banded
                } else {
                    Method::Direct
                },
            )
            .unwrap();
            st.set_state(tilted(&p)).unwrap();
            let input = compression_step();
            (0..5).map(|_| st.step(&input).unwrap()).last().unwrap()
        };
        let (a, b) = (run(true), run(false));
        let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
        assert!(
            rel(a.e_top, b.e_top) < 1e-9 && rel(a.force, b.force) < 1e-9,
            "{cav:?}"
        );
    }
}

/// The tracked tangent of a run of steps against central finite differences of the same
/// runs (a consistency check of the derivation: film sensitivity solves, the clamp mask,
/// the held set, the shear's dependence on the gap, contact): every model but `jfo`.
#[test]
fn tracked_tangent_matches_finite_differences() {
    let p = piston();
    let grid = Grid::new(24, 8).unwrap();
    let inputs: Vec<StepInput> = (0..40)
        .map(|k| {
            let mut s = compression_step();
            s.crank_angle = 4.0 + 0.01 * k as f64;
            s.sliding_speed = -2.5 + 0.05 * k as f64;
            s
        })
        .collect();
    let start = tilted(&p);
    for (cav, contact) in [
        (Cavitation::None, false),
        (Cavitation::Gumbel, false),
        (Cavitation::Reynolds, false),
        (Cavitation::Gumbel, true),
    ] {
        let run = |s0: State, track: bool| {
            let mut st = Stepper::new(p, grid, cav).unwrap();
            if contact {
                // λ = h/σ reaches 2.8/0.8 = 3.5 < 4 on the thrust side: in contact.
                st.set_asperity(Some(reynolds::Asperity {
                    roughness: 0.8e-6,
                    density: 0.04,
                    ratio: 0.001,
                    modulus: 1e11,
                    friction: 0.1,
                    model: reynolds::contact::AsperityModel::HuFit,
                }))
                .unwrap();
            }
            st.track_tangent(track);
            st.set_state(s0).unwrap();
            let out = st.run(&inputs).unwrap();
            assert_eq!(out[0].contact_force != 0.0, contact);
            (st.state(), st.tangent())
        };
        let mut worst: f64 = 0.0;
        let (_, tangent) = run(start, true);
        let t = tangent.unwrap();
        let vec = |s: State| [s.e_top, s.e_bottom, s.v_top, s.v_bottom];
        for c in 0..2 {
            let h = 1e-4 * p.clearance;
            let (mut up, mut down) = (start, start);
            if c == 0 {
                up.e_top += h;
                down.e_top -= h;
            } else {
                up.e_bottom += h;
                down.e_bottom -= h;
            }
            let (a, b) = (vec(run(up, false).0), vec(run(down, false).0));
            // Judge the departure from the identity (the film's response), not the identity.
            let id = |r: usize| f64::from(u8::from(r == c));
            let scale = (t[0][c] - id(0)).abs().max((t[1][c] - id(1)).abs());
            assert!(
                scale > 1e-3,
                "{cav:?}: the steps must move the state ({scale:e})"
            );
            for r in 0..2 {
                let fd = (a[r] - b[r]) / (2.0 * h);
                worst = worst.max((t[r][c] - fd).abs() / scale);
                // Achieved ≤ 1e-8 of the departure (central differences of 1e-4 C).
                assert!(
                    (t[r][c] - fd).abs() < 1e-6 * scale,
                    "{cav:?} contact {contact}: d{r}/de{c}: tangent {} vs difference {fd}",
                    t[r][c]
                );
            }
        }
        eprintln!("{cav:?} contact {contact}: worst relative difference {worst:.2e}");
    }
}

/// A `jfo` step that fails (here at the wall) leaves the oil content as it was, with the
/// state: the caller can retry from where it stood.
#[test]
fn a_failed_jfo_step_keeps_the_content() {
    let p = piston();
    let mut st = Stepper::new(p, Grid::new(24, 8).unwrap(), Cavitation::Jfo).unwrap();
    st.set_state(tilted(&p)).unwrap();
    let mut input = compression_step();
    for _ in 0..3 {
        st.step(&input).unwrap();
        input.crank_angle += 1.0;
    }
    let content = st.content().expect("a content after jfo steps");
    let state = st.state();
    st.set_state(State {
        v_top: 1e6,
        ..state
    })
    .unwrap();
    let err = st.step(&input).unwrap_err();
    assert!(matches!(err, Error::Contact { .. }), "{err:?}");
    assert_eq!(st.content(), Some(content));
}

/// At a dead centre the rod's force and the sliding vanish and both ends sit at one
/// pressure: the film's lateral loads are small differences of the uniform pressure's
/// force. The `jfo` solve converges there (its test floor sits at the round-off of the
/// load integrals, not below it).
#[test]
fn jfo_converges_at_a_dead_centre() {
    let p = piston();
    for p_cav in [1e4, 5e4, 1e5] {
        let mut model = Model::new(Cavitation::Jfo);
        model.jfo.cavity_pressure = Some(p_cav);
        let grid = Grid::new(24, 8).unwrap();
        let mut st = Stepper::with_model(p, grid, model, Method::Auto).unwrap();
        st.set_state(tilted(&p)).unwrap();
        let mut input = compression_step();
        for _ in 0..3 {
            st.step(&input).unwrap();
            input.crank_angle += 1.0;
        }
        for k in 0..3 {
            let mut dc = still(0.0, 0.0);
            dc.crank_angle = 180.0 + k as f64;
            st.step(&dc)
                .unwrap_or_else(|e| panic!("cavity pressure {p_cav}: {e}"));
        }
    }
}

/// The record's `inflow` and `leakage` within `tol` (m³/s) of the expected pair.
fn assert_end_flows(what: &str, out: &StepOutput, (inflow, leakage): (f64, f64), tol: f64) {
    assert!(
        (out.inflow - inflow).abs() < tol,
        "{what}: inflow {} vs {inflow}",
        out.inflow
    );
    assert!(
        (out.leakage - leakage).abs() < tol,
        "{what}: leakage {} vs {leakage}",
        out.leakage
    );
}

/// Every model's record has the flows in the frames of the band's ends: for the straight,
/// round skirt the gap's cross-section is `A = 2πRC` whatever the eccentricity, the crown
/// moves with the piston (`inflow = Q(0) − A U`) and the band's lower end at `U + Δz1/Δt`
/// (`leakage = Q(z1) − A (U + Δz1/Δt)`), `Δz1` from the last step's band (0 on the first).
/// (`jfo` takes its flows at the first and last interior faces, which the remap onto the
/// new band moves too; its balance is checked in tests/jfo.rs.)
#[test]
fn inflow_and_leakage_are_in_the_frames_of_the_ends_for_every_model() {
    let p = piston();
    let area = 2.0 * std::f64::consts::PI * p.radius * p.clearance;
    for cav in [Cavitation::None, Cavitation::Gumbel, Cavitation::Reynolds] {
        let mut st = Stepper::new(p, Grid::new(24, 8).unwrap(), cav).unwrap();
        st.set_state(tilted(&p)).unwrap();
        let mut z0: Option<f64> = None;
        for (k, (band_end, u)) in [(22e-3, 2.0), (21e-3, 1.5), (20.5e-3, -1.0), (22e-3, 2.5)]
            .into_iter()
            .enumerate()
        {
            let s = StepInput {
                crank_angle: k as f64,
                sliding_speed: u,
                band_end,
                ..compression_step()
            };
            let out = st.step(&s).unwrap();
            let dz = z0.map_or(0.0, |z| band_end - z);
            let inflow = out.flow_top - area * u;
            let leakage = out.flow_bottom - area * (u + dz / s.dt);
            // Round-off of A's ring sum and of the subtractions: 1e-12 of the Couette flow.
            let tol = 1e-12 * area * u.abs().max(dz.abs() / s.dt);
            assert_end_flows(&format!("{cav:?} {k}"), &out, (inflow, leakage), tol);
            z0 = Some(band_end);
        }
    }
}

/// With the piston's displacement given and a profiled skirt, the ends' oil is swept by the
/// exact displacements over the step: `inflow = Q(0) − A(0) Δs/Δt` and `leakage = Q(z1) −
/// A(z1) (Δs + Δz1)/Δt`, with `A(z) = 2πR (C + δ(z))` (the cos θ terms vanish around the
/// ring) from the profile's own table, linear between its nodes; the first step, with no
/// displacement before it, sweeps with `U Δt` as without one.
#[test]
fn a_profiled_skirt_sweeps_the_ends_oil_with_the_displacements_over_the_step() {
    let p = piston();
    let table: Vec<(f64, f64)> = vec![(0.0, 1.5e-6), (11e-3, 0.0), (22e-3, 2e-6)];
    let delta = |z: f64| -> f64 {
        let (a, b) = if z <= 11e-3 {
            (table[0], table[1])
        } else {
            (table[1], table[2])
        };
        a.1 + (b.1 - a.1) * (z - a.0) / (b.0 - a.0)
    };
    let area = |z: f64| 2.0 * std::f64::consts::PI * p.radius * (p.clearance + delta(z));
    for cav in [Cavitation::None, Cavitation::Gumbel, Cavitation::Reynolds] {
        let mut st = Stepper::new(p, Grid::new(24, 8).unwrap(), cav).unwrap();
        st.set_profile(Profile {
            table: table.clone().into(),
            ovality: 0.0,
            ..Default::default()
        })
        .unwrap();
        st.set_state(tilted(&p)).unwrap();
        let mut before: Option<(f64, f64)> = None;
        let steps = [
            (22e-3, 2.0, 0.010),
            (21e-3, 1.5, 0.0110),
            (20.5e-3, -1.0, 0.0115),
            (22e-3, 2.5, 0.0101),
        ];
        for (k, (band_end, u, x)) in steps.into_iter().enumerate() {
            let s = StepInput {
                crank_angle: k as f64,
                sliding_speed: u,
                displacement: Some(x),
                band_end,
                ..compression_step()
            };
            let out = st.step(&s).unwrap();
            let (ds, dz) = before.map_or((u * s.dt, 0.0), |(z0, x0)| (x - x0, band_end - z0));
            let inflow = out.flow_top - area(0.0) * ds / s.dt;
            let leakage = out.flow_bottom - area(band_end) * (ds + dz) / s.dt;
            // Round-off of A's ring sum and of the subtractions: 1e-12 of the swept flow.
            let tol = 1e-12 * area(band_end) * (ds.abs() + dz.abs()) / s.dt;
            assert_end_flows(&format!("{cav:?} {k}"), &out, (inflow, leakage), tol);
            before = Some((band_end, x));
        }
    }
}

//! The oil film on the bore (`dynamics::bore_film`): its deposit and pick-up against closed
//! forms, and the conservation of the oil in the gap, on the bore, in the cylinder and from
//! the crankcase, step by step.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use reynolds::{BoreFilm, Cavitation, Grid, PistonParams, StepInput, StepOutput, Stepper};

const P: f64 = 1.148e5;

use common::piston;

/// Bore cells of 2⁻¹⁰ m (exact in binary, so steps of one cell sweep whole cells).
const DX: f64 = 1.0 / 1024.0;

/// A piston so heavy that it stays at rest radially: the degenerate split of a film at
/// the cavity pressure leaves pressures of tens of Pa (within the solver's accepted
/// complementarity) that would otherwise set it moving.
fn heavy() -> PistonParams {
    PistonParams {
        mass: 1e12,
        inertia_pin: 1e12,
        ..piston()
    }
}

fn stepper(g: Grid, bore: BoreFilm) -> Stepper {
    let mut s = Stepper::new(heavy(), g, Cavitation::Jfo).unwrap();
    s.set_bore_film(Some(bore)).unwrap();
    s
}

/// A centred piston at rest radially (no side load), the whole skirt in the bore, both ends
/// at the cavity pressure (no pressure flow: every face carries the Couette flux alone),
/// moving one bore cell per step at a constant speed `u` (m/s) from crown position `x0`.
fn stroke(x0: f64, u: f64, n: usize) -> Vec<StepInput> {
    let dt = DX / u.abs();
    (1..=n)
        .map(|k| StepInput {
            crank_angle: k as f64 * 1e-3,
            dt,
            sliding_speed: u,
            displacement: Some(x0 + u.signum() * k as f64 * DX),
            band_end: piston().length,
            p_top: P,
            p_bottom: P,
            axial_force: 0.0,
            tan_beta: 0.0,
        })
        .collect()
}

fn bore(g: Grid, cells: usize, film: f64) -> BoreFilm {
    let mut b = BoreFilm::new(g, cells as f64 * DX, cells, 1.0).unwrap();
    b.film.iter_mut().for_each(|f| *f = film);
    b
}

#[test]
fn a_trailing_crown_leaves_half_the_gap_on_the_bore() {
    // The Couette flux of a full film is U h/2: the crown leaving bore behind it at speed U
    // deposits a film of C/2 there (closed form), and the oil on the bore is the outflow
    // across the crown integrated over the stroke.
    let g = Grid::new(24, 8).unwrap();
    let n = 16;
    let cells = 64;
    // The bore ahead of the skirt's lower end (from 22 mm, cell 22 on) carries a film as
    // thick as the gap, so that end is flooded: a starved one would drain the band, and the
    // implicit upwind transport carries a trace of that up to the crown at once.
    let mut b = bore(g, cells, 0.0);
    for i in 0..g.n_half() {
        b.film[i * cells + 22..(i + 1) * cells].fill(piston().clearance);
    }
    let mut s = stepper(g, b);
    let out = s.run(&stroke(0.0, 2.0, n)).unwrap();
    let b = s.bore_film().unwrap();
    let c = piston().clearance;
    for i in 0..g.n_half() {
        for k in 0..n {
            let f = b.film[i * cells + k];
            // Achieved 1e-16 relative; round-off margin.
            assert!(
                (f / (0.5 * c) - 1.0).abs() < 1e-12,
                "column {i} cell {k}: {f}"
            );
        }
    }
    let outflow: f64 = out
        .iter()
        .map(|o| -o.inflow * stroke(0.0, 2.0, 1)[0].dt)
        .sum();
    let on_bore: f64 = (0..g.n_half())
        .map(|i| {
            let w = reynolds::loads::arc(g, piston().radius, i);
            (0..n).map(|k| b.film[i * cells + k]).sum::<f64>() * DX * w
        })
        .sum();
    let closed = 0.5 * c * 2.0 * std::f64::consts::PI * piston().radius * n as f64 * DX;
    assert!(
        (on_bore / closed - 1.0).abs() < 1e-12,
        "{on_bore} vs {closed}"
    );
    assert!(
        (outflow / closed - 1.0).abs() < 1e-12,
        "{outflow} vs {closed}"
    );
    // The lower end swept a film as thick as the gap: flooded.
    assert!(out
        .iter()
        .all(|o| o.supply_lower == 1.0 && o.supply_crown == 1.0));
}

#[test]
fn a_leading_crown_takes_the_film_in_and_pushes_the_rest_ahead() {
    // A film f₀ = C/4 ahead of the crown moving toward the head end, one cell per step:
    // with the ridge R ahead the fill is (f₀ Δx + R)/(Δx C) and the gap takes in half of
    // it (the Couette flux U h θ/2), so R_n = f₀ Δx (1 − 2⁻ⁿ) and the fill of step n is
    // (2 − 2¹⁻ⁿ) f₀/C; at TDC the ridge goes into the cylinder.
    let g = Grid::new(24, 8).unwrap();
    let n = 12;
    let cells = 64;
    let c = piston().clearance;
    let f0 = 0.25 * c;
    let mut s = stepper(g, bore(g, cells, f0));
    // A first step at rest brings the crown (at TDC before the first step) to n Δx: it
    // uncovers the bore without a flow across the crown, so leaves the film there as it was.
    let mut steps = stroke(n as f64 * DX, -2.0, 1);
    steps[0].sliding_speed = 0.0;
    steps[0].displacement = Some(n as f64 * DX);
    steps.extend(stroke(n as f64 * DX, -2.0, n));
    let out: Vec<StepOutput> = s.run(&steps).unwrap();
    for (k, o) in out.iter().skip(1).enumerate() {
        let expect = (2.0 - 2f64.powi(-(k as i32))) * f0 / c;
        // Achieved 1e-16; round-off margin.
        assert!(
            (o.supply_crown - expect).abs() < 1e-12,
            "step {k}: {} vs {expect}",
            o.supply_crown
        );
    }
    let b = s.bore_film().unwrap();
    let ring = 2.0 * std::f64::consts::PI * piston().radius;
    let expect = f0 * DX * (1.0 - 2f64.powi(-(n as i32))) * ring;
    // Achieved 2e-16.
    assert!(
        (b.to_cylinder / expect - 1.0).abs() < 1e-12,
        "{} vs {expect}",
        b.to_cylinder
    );
    // The swept cells are bare; the ones under the piston (which the crown never swept)
    // keep their film.
    for i in 0..g.n_half() {
        assert!((0..n).all(|k| b.film[i * cells + k].abs() < 1e-12 * f0));
        assert!((n..22).all(|k| b.film[i * cells + k] == f0));
    }
}

/// Crank steps of a piston whose skirt protrudes from the bore around BDC (stroke 20 mm,
/// bore 28.85 mm below the crown's TDC position, skirt 22 mm), with a pressure cycle at
/// the crown and a side load from the rod.
fn crank(steps: usize, cycles: usize) -> Vec<StepInput> {
    let (r, l, w) = (10e-3, 60e-3, 2.0 * std::f64::consts::PI * 60.0);
    let dt = 1.0 / (60.0 * steps as f64);
    (1..=steps * cycles)
        .map(|k| {
            let phi = k as f64 * 2.0 * std::f64::consts::PI / steps as f64;
            let (sn, cs) = phi.sin_cos();
            let root = (l * l - r * r * sn * sn).sqrt();
            let x = r * (1.0 - cs) + l - root;
            let u = w * (r * sn + r * r * sn * cs / root);
            let p_top = P + 5e4 * (0.5 + 0.5 * cs).powi(4);
            let area = std::f64::consts::PI * piston().radius.powi(2);
            StepInput {
                crank_angle: phi,
                dt,
                sliding_speed: u,
                displacement: Some(x),
                band_end: piston().length.min(28.85e-3 - x),
                p_top,
                p_bottom: P,
                axial_force: (p_top - P) * area,
                tan_beta: r * sn / root,
            }
        })
        .collect()
}

#[test]
fn the_oil_in_the_gap_on_the_bore_and_exchanged_is_conserved_step_by_step() {
    // Gap + bore + ridges + carried into the cylinder − from the crankcase is constant: a
    // dry bore, a flooded gap to start, a crank revolution with the skirt leaving and
    // re-entering the bore, the crown reaching TDC at its end.
    let g = Grid::new(24, 8).unwrap();
    let pp = piston();
    let mut s = Stepper::new(pp, g, Cavitation::Jfo).unwrap();
    s.set_bore_film(Some(BoreFilm::new(g, 28.85e-3, 64, 0.6).unwrap()))
        .unwrap();
    let steps = crank(180, 1);
    let out = s.run(&steps).unwrap();
    let ring = 2.0 * std::f64::consts::PI * pp.radius;
    // The flooded start: the interior cells of a centred, straight gap.
    let v0 = ring * pp.clearance * steps[0].band_end * 6.0 / 7.0;
    let scale = ring * pp.clearance * pp.length;
    let (mut cyl, mut case) = (0.0, 0.0);
    let mut worst: f64 = 0.0;
    for (o, st) in out.iter().zip(&steps) {
        cyl += o.cylinder_oil_flow * st.dt;
        case += o.crankcase_oil_flow * st.dt;
        let total = o.oil_volume + o.bore_oil + cyl - case;
        worst = worst.max((total - v0).abs() / scale);
    }
    // Achieved ~1e-15 of the gap's volume over 240 steps; round-off margin.
    assert!(
        worst < 1e-12,
        "oil balance off by {worst:e} of the gap's volume"
    );
    // Something was exchanged each way, and the counters agree with the record.
    let b = s.bore_film().unwrap();
    assert!(b.to_cylinder != 0.0 && b.from_crankcase != 0.0);
    assert!((b.to_cylinder - cyl).abs() < 1e-12 * scale);
    // The supply the kernel fed: a fraction in [0, 1] at each end, the crankcase's while
    // the skirt protrudes.
    for (o, st) in out.iter().zip(&steps) {
        assert!((0.0..=1.0).contains(&o.supply_crown) && (0.0..=1.0).contains(&o.supply_lower));
        if st.band_end < pp.length {
            assert_eq!(o.supply_lower, 0.6);
        }
    }
}

#[test]
fn a_bore_film_needs_the_mass_conserving_film_and_a_displacement() {
    let g = Grid::new(24, 8).unwrap();
    let mut s = Stepper::new(piston(), g, Cavitation::Gumbel).unwrap();
    let err = s.set_bore_film(Some(bore(g, 8, 0.0))).unwrap_err();
    assert!(err.to_string().contains("mass-conserving"), "{err}");
    let mut s = stepper(g, bore(g, 64, 0.0));
    let mut step = stroke(0.0, 2.0, 1)[0];
    step.displacement = None;
    let err = s.step(&step).unwrap_err();
    assert!(err.to_string().contains("displacement"), "{err}");
    // A wrong shape is refused.
    let mut b = bore(g, 8, 0.0);
    b.film.pop();
    assert!(Stepper::new(piston(), g, Cavitation::Jfo)
        .unwrap()
        .set_bore_film(Some(b))
        .is_err());
}

/// `stroke` with the crown at `p_top` over the crankcase's `P`: the gas pressure drives oil
/// in across the crown (no side load: the piston stays centred).
fn pressed(x0: f64, u: f64, n: usize, p_top: f64) -> Vec<StepInput> {
    stroke(x0, u, n)
        .into_iter()
        .map(|s| StepInput { p_top, ..s })
        .collect()
}

#[test]
fn gas_pressure_draws_no_more_oil_across_the_crown_than_the_bore_holds() {
    // The crown at 10 bar over 1.15 bar below, creeping at 1 cm/s, would drive a
    // pressure inflow across the first cell far above the Couette flux of the oil ahead;
    // the bore ahead holds f₀ = C/8 per unit area, so the leading crown takes in exactly
    // what it sweeps, f₀ Δx·2πR per step (closed form), its ridge stays empty, and nothing
    // reaches the cylinder. A dry bore gives nothing.
    let g = Grid::new(24, 8).unwrap();
    let (n, cells) = (12, 64);
    let c = piston().clearance;
    let ring = 2.0 * std::f64::consts::PI * piston().radius;
    for f0 in [0.125 * c, 0.0] {
        let mut s = stepper(g, bore(g, cells, f0));
        let mut steps = pressed(n as f64 * DX, -0.01, 1, P);
        steps[0].sliding_speed = 0.0;
        steps[0].displacement = Some(n as f64 * DX);
        steps.extend(pressed(n as f64 * DX, -0.01, n, 1e6));
        let out: Vec<StepOutput> = s.run(&steps).unwrap();
        let expect = f0 * DX * ring;
        for (k, (o, st)) in out.iter().zip(&steps).enumerate().skip(1) {
            let taken = o.inflow * st.dt;
            // Achieved ~1e-16 of the swept oil; round-off margin.
            assert!(
                (taken - expect).abs() <= 1e-12 * f0.max(c) * DX * ring,
                "f0 {f0:e}, step {k}: took {taken:e}, bore held {expect:e}"
            );
        }
        let b = s.bore_film().unwrap();
        assert!(
            b.to_cylinder.abs() < 1e-12 * c * DX * ring,
            "{}",
            b.to_cylinder
        );
        assert!(b.ridge[0].iter().all(|&r| r.abs() < 1e-12 * c * DX * ring));
    }
}

#[test]
fn a_trailing_crown_under_gas_pressure_never_leaves_the_bore_overdrawn() {
    // Creeping toward the crankcase with the crown at 10 bar: the gas would push oil in across
    // the trailing crown, but the bore outside it holds only what the crown left there.
    // The film on the bore stays >= 0 (a signed film went negative before the cap) and the
    // oil balance closes step by step.
    let g = Grid::new(24, 8).unwrap();
    let cells = 64;
    let c = piston().clearance;
    let mut b = bore(g, cells, 0.0);
    for i in 0..g.n_half() {
        b.film[i * cells + 22..(i + 1) * cells].fill(c);
    }
    let mut s = stepper(g, b);
    let steps = pressed(0.0, 0.01, 16, 1e6);
    let out = s.run(&steps).unwrap();
    let b = s.bore_film().unwrap();
    let ring = 2.0 * std::f64::consts::PI * piston().radius;
    let low = b.film.iter().copied().fold(f64::INFINITY, f64::min);
    // Round-off margin on a film of order C.
    assert!(low >= -1e-12 * c, "bore film {low:e}");
    // Gap + bore + ridges is constant (no cylinder or crankcase exchange here).
    let v0 =
        ring * c * piston().length * 6.0 / 7.0 + bore(g, cells, 0.0).volume(g, piston().radius);
    let first = out[0].oil_volume + out[0].bore_oil;
    for o in &out {
        let total = o.oil_volume + o.bore_oil;
        assert!((total - first).abs() < 1e-12 * v0, "{total:e} vs {first:e}");
    }
}

#[test]
fn an_end_sweeping_a_cell_in_short_steps_leaves_none_of_its_oil_under_the_skirt() {
    // The crown leads over a film f₀ a quarter of a bore cell per step: each cell's oil lies
    // on its part the skirt has not covered yet, so the swept cells are bare once covered
    // and the gap and the ridge hold all of f₀ n Δx·2πR (a cell-average pick-up left
    // (3/4)⁴ ≈ 0.32 of each cell's oil under the skirt).
    let g = Grid::new(24, 8).unwrap();
    let (n, cells) = (8, 64);
    let c = piston().clearance;
    let f0 = 0.25 * c;
    let mut s = stepper(g, bore(g, cells, f0));
    let x0 = n as f64 * DX;
    let u: f64 = -2.0;
    let dt = 0.25 * DX / u.abs();
    let mut steps = stroke(x0, u, 1);
    steps[0].sliding_speed = 0.0;
    steps[0].displacement = Some(x0);
    let template = steps[0];
    steps.extend((1..=4 * n).map(|k| StepInput {
        crank_angle: (k + 1) as f64 * 1e-3,
        dt,
        sliding_speed: u,
        displacement: Some(x0 - k as f64 * 0.25 * DX),
        ..template
    }));
    let out = s.run(&steps).unwrap();
    let b = s.bore_film().unwrap();
    // The crown reached TDC: cells 0..n are under the skirt now.
    for i in 0..g.n_half() {
        for k in 0..n {
            let f = b.film[i * cells + k];
            // Round-off margin on f₀.
            assert!(f.abs() < 1e-12 * f0, "column {i} cell {k}: {f:e}");
        }
    }
    let ring = 2.0 * std::f64::consts::PI * piston().radius;
    let taken: f64 = out.iter().zip(&steps).map(|(o, st)| o.inflow * st.dt).sum();
    let expect = f0 * n as f64 * DX * ring;
    // Into the gap or pushed to the cylinder at TDC: all the swept oil (to round-off).
    let got = taken + b.to_cylinder;
    assert!((got / expect - 1.0).abs() < 1e-12, "{got:e} vs {expect:e}");
}

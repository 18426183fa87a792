//! A baseline-like piston and crank revolution for the stepper's tests and benches.
#![allow(dead_code)]

use reynolds::{PistonParams, StepInput};

/// The baseline compressor's piston (the default case's).
pub fn piston() -> PistonParams {
    PistonParams {
        mass: 0.043,
        inertia_pin: 3.93e-6,
        radius: 11.5e-3,
        length: 22e-3,
        pin_z: 11e-3,
        cg_z: 11e-3,
        clearance: 4e-6,
        viscosity: 5e-3,
    }
}

/// A crank revolution at 60 Hz, `n` steps: a slider-crank stroke of 15 mm, the skirt protruding
/// from the bore below mid-stroke (the band shrinks to half the skirt at BDC), a compression pressure at the crown over the top quarter of the stroke.
pub fn cycle(n: usize) -> Vec<StepInput> {
    let (r, l_rod, f) = (7.5e-3, 32e-3, 60.0);
    let dt = 1.0 / (f * n as f64);
    let w = 2.0 * std::f64::consts::PI * f;
    (1..=n)
        .map(|k| {
            let phi = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let lam = r / l_rod;
            let sin_b = lam * phi.sin();
            let cos_b = (1.0 - sin_b * sin_b).sqrt();
            let p_top = 1.148e5 + 8e5 * (0.5 + 0.5 * phi.cos()).powi(4);
            let displacement = r * (1.0 - phi.cos()) + l_rod * (1.0 - cos_b);
            StepInput {
                crank_angle: phi,
                dt,
                sliding_speed: r * w * (phi.sin() + lam * phi.sin() * phi.cos() / cos_b),
                displacement: Some(displacement),
                band_end: (26e-3 - displacement).min(22e-3),
                p_top,
                p_bottom: 1.148e5,
                axial_force: p_top * 3.0e-4,
                tan_beta: sin_b / cos_b,
            }
        })
        .collect()
}

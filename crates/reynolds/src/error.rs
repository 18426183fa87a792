//! Typed errors of the kernel. Every failure reachable from user input is one of these.

/// Errors returned by the film kernel and the stepper.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// An input value breaks a rule; `name` is the argument as the caller spells it.
    #[error("{name} = {value}: {rule}")]
    InvalidInput {
        name: &'static str,
        value: String,
        rule: String,
    },
    /// The film thickness reaches zero: the piston touches the bore.
    #[error(
        "wall contact: film thickness {h_min:.3e} m <= 0 at z = {z:.4e} m from the crown \
         (eccentricity {eccentricity:.4e} m against clearance {clearance:.4e} m)"
    )]
    Contact {
        h_min: f64,
        z: f64,
        eccentricity: f64,
        clearance: f64,
    },
    /// An iterative method did not meet its tolerance.
    #[error("{method} did not converge in {iterations} iterations (residual {residual:.3e})")]
    Convergence {
        method: &'static str,
        iterations: usize,
        residual: f64,
    },
    /// The film vanished during a step: the piston touches the bore.
    #[error(
        "wall contact at crank angle {:.2}°: film thickness {h_min:.3e} m <= 0 at z = {z:.4e} m \
         below the crown",
        crank_angle.to_degrees()
    )]
    WallContact {
        crank_angle: f64,
        h_min: f64,
        z: f64,
    },
    /// Newton on the step's velocities failed.
    #[error(
        "Newton on the piston velocities did not converge at crank angle {:.2}° after \
         {iterations} iterations (residual {residual:.3e})",
        crank_angle.to_degrees()
    )]
    NewtonFailed {
        crank_angle: f64,
        iterations: usize,
        residual: f64,
    },
    /// The sparse factorisation failed (the matrix was not positive definite).
    #[error("linear algebra failure: {0}")]
    LinearAlgebra(String),
}

/// Result alias of the kernel.
pub type Result<T> = std::result::Result<T, Error>;

pub(crate) fn invalid(name: &'static str, value: impl std::fmt::Display, rule: &str) -> Error {
    Error::InvalidInput {
        name,
        value: value.to_string(),
        rule: rule.to_string(),
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(invalid(name, value, "must be a finite number"))
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(invalid(name, value, "must be > 0"))
    }
}

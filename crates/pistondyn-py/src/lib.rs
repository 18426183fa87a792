//! Python bindings of the `reynolds` kernel: conversion and delegation only. Each concept
//! has its file (`film`, `stepper`); every kernel error is mapped in `error`.

mod arg;
mod error;
mod film;
mod stepper;

use numpy::ndarray::ArrayD;
use numpy::{AllowTypeChange, PyArrayDyn, PyArrayLikeDyn};
use pyo3::prelude::*;
use reynolds::{Grid, StepOutput};

// The `#[pyo3(signature)]` defaults of `FilmSolver` and `Stepper` are literals (so that
// Python's signature shows them); they must be the kernel's defaults.
const _: () = assert!(Grid::DEFAULT_THETA == 48 && Grid::DEFAULT_Z == 16);

/// The kernel's nodal asperity contact pressure `p_c(h)` (Pa) of an array of film
/// thicknesses (m), any shape (see `_core.pyi`): the one contact law, for the wear map.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (film, *, roughness, asperity_density, asperity_ratio, modulus, model, friction_coefficient=0.0))]
fn asperity_pressure<'py>(
    py: Python<'py>,
    film: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    roughness: f64,
    asperity_density: f64,
    asperity_ratio: f64,
    modulus: f64,
    model: &str,
    friction_coefficient: f64,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let asp = reynolds::Asperity {
        roughness,
        density: asperity_density,
        ratio: asperity_ratio,
        modulus,
        friction: friction_coefficient,
        model: model.parse().map_err(error::to_py)?,
    };
    let h = film.as_array();
    let shape = h.shape().to_vec();
    let values: Vec<f64> = h.iter().copied().collect();
    let p = py.detach(|| asp.pressures(&values)).map_err(error::to_py)?;
    let out = ArrayD::from_shape_vec(shape, p).map_err(error::internal)?;
    Ok(PyArrayDyn::from_owned_array(py, out))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<film::PyFilmSolver>()?;
    m.add_function(wrap_pyfunction!(asperity_pressure, m)?)?;
    m.add_class::<film::FilmSolution>()?;
    m.add_class::<stepper::PyStepper>()?;
    m.add("STEP_OUTPUTS", StepOutput::FIELDS.to_vec())?;
    m.add("DEFAULT_N_THETA", Grid::DEFAULT_THETA)?;
    m.add("DEFAULT_N_Z", Grid::DEFAULT_Z)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The error tree lives in `pistondyn.errors`; the classes are reachable from here too
    // (they are the same objects) for code that imports them from the extension.
    let errors = m.py().import("pistondyn.errors")?;
    for name in [
        "PistondynError",
        "CaseError",
        "ContactError",
        "ConvergenceError",
        "NumericalError",
    ] {
        m.add(name, errors.getattr(name)?)?;
    }
    Ok(())
}

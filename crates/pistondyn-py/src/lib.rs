//! Python bindings of the `reynolds` kernel: conversion and delegation only.

use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use reynolds::{
    Cavitation, Error, FilmInput, Grid, Method, PistonParams, SorOptions, State, StepInput,
    StepOutput,
};

create_exception!(
    pistondyn,
    PistondynError,
    PyException,
    "Base class of the errors pistondyn raises for physical or numerical failure."
);
create_exception!(
    pistondyn,
    ContactError,
    PistondynError,
    "The film thickness reached zero: the piston touches the bore."
);
create_exception!(
    pistondyn,
    ConvergenceError,
    PistondynError,
    "An iterative solve did not meet its tolerance."
);

/// Maps a kernel error to the Python exception a user catches.
fn to_py(err: Error) -> PyErr {
    let msg = err.to_string();
    match err {
        Error::InvalidInput { .. } => PyValueError::new_err(msg),
        Error::Contact { .. } | Error::WallContact { .. } => ContactError::new_err(msg),
        Error::Convergence { .. } | Error::NewtonFailed { .. } => ConvergenceError::new_err(msg),
        Error::LinearAlgebra(_) => PistondynError::new_err(msg),
    }
}

/// For the instantaneous solver an eccentricity beyond the clearance is bad input.
fn input_error(err: Error, input: &FilmInput) -> PyErr {
    match err {
        Error::Contact { h_min, z, .. } => PyValueError::new_err(format!(
            "e_top = {:e}, e_bottom = {:e}: |e(z)| must stay below clearance = {:e} over the \
             band [0, band_end]; h = {h_min:e} m at z = {z:e} m",
            input.e_top, input.e_bottom, input.clearance
        )),
        other => to_py(other),
    }
}

/// Film solver bound to one grid (see `_core.pyi` for the documentation).
#[pyclass(name = "FilmSolver", module = "pistondyn._core")]
struct PyFilmSolver {
    inner: reynolds::FilmSolver,
}

#[pymethods]
impl PyFilmSolver {
    #[new]
    #[pyo3(signature = (n_theta=72, n_z=24, cavitation="reynolds", method="direct", *, omega=None, tol=1e-8, max_iter=200_000))]
    fn new(
        n_theta: i64,
        n_z: i64,
        cavitation: &str,
        method: &str,
        omega: Option<f64>,
        tol: f64,
        max_iter: i64,
    ) -> PyResult<Self> {
        let count = |name: &'static str, v: i64| -> PyResult<usize> {
            usize::try_from(v)
                .map_err(|_| PyValueError::new_err(format!("{name} = {v}: must be >= 0")))
        };
        let grid = Grid::new(count("n_theta", n_theta)?, count("n_z", n_z)?).map_err(to_py)?;
        let cav: Cavitation = cavitation.parse().map_err(to_py)?;
        let method = match method {
            "direct" => Method::Direct,
            "banded" => Method::Banded,
            "sor" => Method::Sor(SorOptions {
                omega,
                tol,
                max_iter: count("max_iter", max_iter)?,
            }),
            other => {
                return Err(PyValueError::new_err(format!(
                    "method = {other:?}: must be one of 'direct', 'banded', 'sor'"
                )))
            }
        };
        let inner = reynolds::FilmSolver::new(grid, cav, method).map_err(to_py)?;
        Ok(Self { inner })
    }

    #[getter]
    fn n_theta(&self) -> usize {
        self.inner.grid().n_theta
    }

    #[getter]
    fn n_z(&self) -> usize {
        self.inner.grid().n_z
    }

    #[getter]
    fn cavitation(&self) -> &'static str {
        self.inner.cavitation().name()
    }

    #[getter]
    fn method(&self) -> &'static str {
        match self.inner.method() {
            Method::Direct => "direct",
            Method::Banded => "banded",
            Method::Sor(_) => "sor",
        }
    }

    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (*, radius, clearance, viscosity, piston_length, band_end, pin_z, e_top, e_bottom, de_top, de_bottom, sliding_speed, p_top, p_bottom, return_pressure=false))]
    fn solve(
        &mut self,
        py: Python<'_>,
        radius: f64,
        clearance: f64,
        viscosity: f64,
        piston_length: f64,
        band_end: f64,
        pin_z: f64,
        e_top: f64,
        e_bottom: f64,
        de_top: f64,
        de_bottom: f64,
        sliding_speed: f64,
        p_top: f64,
        p_bottom: f64,
        return_pressure: bool,
    ) -> PyResult<FilmSolution> {
        let input = FilmInput {
            radius,
            clearance,
            viscosity,
            piston_length,
            band_end,
            pin_z,
            e_top,
            e_bottom,
            de_top,
            de_bottom,
            sliding_speed,
            p_top,
            p_bottom,
        };
        let inner = &mut self.inner;
        let grid = inner.grid();
        let sol = py
            .detach(move || inner.solve(&input))
            .map_err(|e| input_error(e, &input))?;
        let pressure = if return_pressure {
            let arr = Array2::from_shape_vec((grid.n_theta, grid.n_z), sol.pressure)
                .map_err(|e| PistondynError::new_err(e.to_string()))?;
            Some(PyArray2::from_owned_array(py, arr).unbind())
        } else {
            None
        };
        let l = sol.loads;
        Ok(FilmSolution {
            force: l.force,
            moment: l.moment,
            friction_force: l.friction_force,
            friction_moment: l.friction_moment,
            flow_top: l.flow_top,
            flow_bottom: l.flow_bottom,
            min_film: sol.min_film,
            min_film_z: sol.min_film_z,
            min_film_theta: sol.min_film_theta,
            cavitated_fraction: sol.cavitated_fraction,
            iterations: sol.iterations,
            residual: sol.residual,
            pressure,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "FilmSolver(n_theta={}, n_z={}, cavitation={:?}, method={:?})",
            self.n_theta(),
            self.n_z(),
            self.cavitation(),
            self.method()
        )
    }
}

/// The film at one instant (see `_core.pyi`).
#[pyclass(module = "pistondyn._core", frozen)]
struct FilmSolution {
    #[pyo3(get)]
    force: f64,
    #[pyo3(get)]
    moment: f64,
    #[pyo3(get)]
    friction_force: f64,
    #[pyo3(get)]
    friction_moment: f64,
    #[pyo3(get)]
    flow_top: f64,
    #[pyo3(get)]
    flow_bottom: f64,
    #[pyo3(get)]
    min_film: f64,
    #[pyo3(get)]
    min_film_z: f64,
    #[pyo3(get)]
    min_film_theta: f64,
    #[pyo3(get)]
    cavitated_fraction: f64,
    #[pyo3(get)]
    iterations: usize,
    #[pyo3(get)]
    residual: f64,
    #[pyo3(get)]
    pressure: Option<Py<PyArray2<f64>>>,
}

#[pymethods]
impl FilmSolution {
    fn __repr__(&self) -> String {
        format!(
            "FilmSolution(force={:.6e} N, moment={:.6e} N·m, friction_force={:.6e} N, \
             friction_moment={:.6e} N·m, min_film={:.4e} m, cavitated_fraction={:.3})",
            self.force,
            self.moment,
            self.friction_force,
            self.friction_moment,
            self.min_film,
            self.cavitated_fraction
        )
    }
}

fn count(name: &'static str, v: i64) -> PyResult<usize> {
    usize::try_from(v).map_err(|_| PyValueError::new_err(format!("{name} = {v}: must be >= 0")))
}

/// Secondary-dynamics stepper (see `_core.pyi`).
#[pyclass(name = "Stepper", module = "pistondyn._core")]
struct PyStepper {
    inner: reynolds::Stepper,
}

const OUTPUTS: [&str; 17] = [
    "e_top",
    "e_bottom",
    "v_top",
    "v_bottom",
    "force",
    "moment",
    "friction_force",
    "friction_moment",
    "side_force",
    "flow_top",
    "flow_bottom",
    "min_film",
    "min_film_z",
    "cavitated_fraction",
    "newton_iterations",
    "factorizations",
    "residual",
];

fn output_row(o: &StepOutput) -> [f64; 17] {
    [
        o.e_top,
        o.e_bottom,
        o.v_top,
        o.v_bottom,
        o.force,
        o.moment,
        o.friction_force,
        o.friction_moment,
        o.side_force,
        o.flow_top,
        o.flow_bottom,
        o.min_film,
        o.min_film_z,
        o.cavitated_fraction,
        o.newton_iterations as f64,
        o.factorizations as f64,
        o.residual,
    ]
}

#[pymethods]
impl PyStepper {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (*, mass, inertia_pin, radius, length, pin_z, cg_z, clearance, viscosity, n_theta=72, n_z=24, cavitation="gumbel", solver="banded"))]
    fn new(
        mass: f64,
        inertia_pin: f64,
        radius: f64,
        length: f64,
        pin_z: f64,
        cg_z: f64,
        clearance: f64,
        viscosity: f64,
        n_theta: i64,
        n_z: i64,
        cavitation: &str,
        solver: &str,
    ) -> PyResult<Self> {
        let banded = match solver {
            "banded" => true,
            "direct" => false,
            other => {
                return Err(PyValueError::new_err(format!(
                    "solver = {other:?}: must be one of 'banded', 'direct'"
                )))
            }
        };
        let params = PistonParams {
            mass,
            inertia_pin,
            radius,
            length,
            pin_z,
            cg_z,
            clearance,
            viscosity,
        };
        let grid = Grid::new(count("n_theta", n_theta)?, count("n_z", n_z)?).map_err(to_py)?;
        let cav: Cavitation = cavitation.parse().map_err(to_py)?;
        let inner = reynolds::Stepper::with_solver(params, grid, cav, banded).map_err(to_py)?;
        Ok(Self { inner })
    }

    #[getter]
    fn state(&self) -> (f64, f64, f64, f64) {
        let s = self.inner.state();
        (s.e_top, s.e_bottom, s.v_top, s.v_bottom)
    }

    #[pyo3(signature = (e_top, e_bottom, v_top=0.0, v_bottom=0.0))]
    fn set_state(&mut self, e_top: f64, e_bottom: f64, v_top: f64, v_bottom: f64) -> PyResult<()> {
        self.inner
            .set_state(State {
                e_top,
                e_bottom,
                v_top,
                v_bottom,
            })
            .map_err(to_py)
    }

    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (*, crank_angle, dt, sliding_speed, band_end, p_top, p_bottom, axial_force, tan_beta))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        crank_angle: f64,
        dt: f64,
        sliding_speed: f64,
        band_end: f64,
        p_top: f64,
        p_bottom: f64,
        axial_force: f64,
        tan_beta: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let input = StepInput {
            crank_angle,
            dt,
            sliding_speed,
            band_end,
            p_top,
            p_bottom,
            axial_force,
            tan_beta,
        };
        let inner = &mut self.inner;
        let out = py.detach(move || inner.step(&input)).map_err(to_py)?;
        let d = PyDict::new(py);
        for (k, v) in OUTPUTS.iter().zip(output_row(&out)) {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// Runs many steps in one call (arrays of equal length); GIL released.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (*, crank_angle, dt, sliding_speed, band_end, p_top, p_bottom, axial_force, tan_beta))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        crank_angle: PyReadonlyArray1<'py, f64>,
        dt: f64,
        sliding_speed: PyReadonlyArray1<'py, f64>,
        band_end: PyReadonlyArray1<'py, f64>,
        p_top: PyReadonlyArray1<'py, f64>,
        p_bottom: PyReadonlyArray1<'py, f64>,
        axial_force: PyReadonlyArray1<'py, f64>,
        tan_beta: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let cols = [
            ("crank_angle", crank_angle.as_slice()?),
            ("sliding_speed", sliding_speed.as_slice()?),
            ("band_end", band_end.as_slice()?),
            ("p_top", p_top.as_slice()?),
            ("p_bottom", p_bottom.as_slice()?),
            ("axial_force", axial_force.as_slice()?),
            ("tan_beta", tan_beta.as_slice()?),
        ];
        let n = cols[0].1.len();
        for (name, c) in &cols {
            if c.len() != n {
                return Err(PyValueError::new_err(format!(
                    "{name} has {} entries: all step arrays must have the length of crank_angle ({n})",
                    c.len()
                )));
            }
        }
        let inputs: Vec<StepInput> = (0..n)
            .map(|k| StepInput {
                crank_angle: cols[0].1[k],
                dt,
                sliding_speed: cols[1].1[k],
                band_end: cols[2].1[k],
                p_top: cols[3].1[k],
                p_bottom: cols[4].1[k],
                axial_force: cols[5].1[k],
                tan_beta: cols[6].1[k],
            })
            .collect();
        let inner = &mut self.inner;
        let outs = py.detach(move || inner.run(&inputs)).map_err(to_py)?;
        let d = PyDict::new(py);
        for (q, key) in OUTPUTS.iter().enumerate() {
            let col: Vec<f64> = outs.iter().map(|o| output_row(o)[q]).collect();
            d.set_item(key, PyArray1::from_vec(py, col))?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let g = self.inner.grid();
        format!(
            "Stepper(n_theta={}, n_z={}, cavitation={:?})",
            g.n_theta,
            g.n_z,
            self.inner.cavitation().name()
        )
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyFilmSolver>()?;
    m.add_class::<FilmSolution>()?;
    m.add_class::<PyStepper>()?;
    m.add("PistondynError", py.get_type::<PistondynError>())?;
    m.add("ContactError", py.get_type::<ContactError>())?;
    m.add("ConvergenceError", py.get_type::<ConvergenceError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

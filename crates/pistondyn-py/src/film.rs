//! `FilmSolver` and `FilmSolution`: the film at one instant (see `_core.pyi`).

use crate::error::{internal, Signals};
use numpy::ndarray::Array2;
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use reynolds::cavitation::jfo::Jfo;
use reynolds::cavitation::Threshold;
use reynolds::EndSupply;
use reynolds::{Bore, Cavitation, FilmInput, Grid, Method, Profile, SorOptions, Value};

/// The skirt's profile from `(z, δ)` pairs (m, m) and an ovality (m).
pub fn profile(table: Option<Vec<(f64, f64)>>, ovality: f64) -> Profile {
    Profile {
        table: table.unwrap_or_default().into(),
        ovality,
        ..Default::default()
    }
}

/// The bore's profile from `(ζ, δ)` pairs (m, m), `ζ` from the bore's head end.
pub fn bore(table: Option<Vec<(f64, f64)>>) -> Bore {
    Bore::new(table.unwrap_or_default())
}

/// The half ring (`i <= n_theta/2`) of a full-ring field `(n_theta, n_z)`, which must be
/// even in θ (the film of in-plane motion is).
pub fn half_ring(g: Grid, a: &PyReadonlyArray2<'_, f64>, name: &'static str) -> PyResult<Vec<f64>> {
    let bad = |rule: String| {
        crate::error::to_py(reynolds::Error::InvalidInput {
            name,
            value: Value::Shown(format!("{:?}", a.as_array().shape())),
            rule,
        })
    };
    let arr = a.as_array();
    if arr.shape() != [g.n_theta, g.n_z] {
        return Err(bad(format!("must have shape ({}, {})", g.n_theta, g.n_z)));
    }
    for i in 1..g.n_theta / 2 {
        for j in 0..g.n_z {
            let (x, y) = (arr[[i, j]], arr[[g.n_theta - i, j]]);
            if (x - y).abs() > 1e-12 * x.abs().max(y.abs()).max(1.0) {
                return Err(bad(
                    "must be even in θ (row i equals row n_theta − i)".into()
                ));
            }
        }
    }
    let mut out = Vec::with_capacity(g.half_nodes());
    for i in 0..g.n_half() {
        for j in 0..g.n_z {
            out.push(arr[[i, j]]);
        }
    }
    Ok(out)
}

/// A count from Python (an `int`), as a `usize`.
pub fn count(name: &'static str, v: i64) -> PyResult<usize> {
    usize::try_from(v).map_err(|_| {
        crate::error::to_py(reynolds::Error::InvalidInput {
            name,
            value: Value::Int(v),
            rule: "must be >= 0".into(),
        })
    })
}

/// Reynolds film solver on an ``n_theta × n_z`` node grid over the wetted band.
///
/// ``cavitation``: ``"none"`` (full film), ``"gumbel"`` (the default, as in ``Stepper``
/// and the case: clamp to the gas line after the linear solve), ``"reynolds"``
/// (Swift–Stieber complementarity) or ``"jfo"`` (mass-conserving: pressure and oil
/// content, cavity at a constant pressure).
/// ``solver`` (the factorisation, as ``Stepper``'s and ``numerics.solver``): ``"auto"``
/// (``"banded"`` up to ``n_z = 26``, ``"direct"`` beyond),
/// ``"direct"`` (faer sparse Cholesky; the symbolic factorisation is done once per
/// solver), ``"banded"`` (band Cholesky of the same system, faster on short bands) or
/// ``"sor"`` (red–black SOR with relaxation ``omega``, default the concentric-film optimum,
/// stopping when the estimated error is below ``tol`` times the largest gauge pressure).
/// ``n_theta`` must be even and >= 8, ``n_z`` >= 4; a grid whose factorisation would need
/// more than 4.3 GB is refused (``CaseError``). ``"jfo"`` always factorises its band LU:
/// ``"auto"`` and ``"banded"`` name it (``solver`` then reads ``"banded"``), ``"direct"``
/// and ``"sor"`` would be ignored and are refused here (``CaseError`` naming ``solver``).
/// Long solves honour Ctrl-C.
#[pyclass(name = "FilmSolver", module = "pistondyn._core")]
pub struct PyFilmSolver {
    inner: reynolds::FilmSolver,
}

#[pymethods]
impl PyFilmSolver {
    #[new]
    #[pyo3(signature = (n_theta=48, n_z=16, cavitation="gumbel", solver="auto", *, omega=None, tol=1e-8, max_iter=200_000))]
    fn new(
        #[pyo3(from_py_with = crate::arg::n_theta)] n_theta: i64,
        #[pyo3(from_py_with = crate::arg::n_z)] n_z: i64,
        cavitation: &str,
        solver: &str,
        omega: Option<f64>,
        #[pyo3(from_py_with = crate::arg::tol)] tol: f64,
        #[pyo3(from_py_with = crate::arg::max_iter)] max_iter: i64,
    ) -> PyResult<Self> {
        let to_py = crate::error::to_py;
        let grid = Grid::new(count("n_theta", n_theta)?, count("n_z", n_z)?).map_err(to_py)?;
        let cav: Cavitation = cavitation.parse().map_err(to_py)?;
        let method = match solver.parse::<Method>().map_err(to_py)? {
            Method::Sor(_) => Method::Sor(SorOptions {
                omega,
                tol,
                max_iter: count("max_iter", max_iter)?,
            }),
            m => m,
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
    fn solver(&self) -> &'static str {
        self.inner.method().name()
    }

    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (*, radius, clearance, viscosity, piston_length, band_end, pin_z, e_top, e_bottom, de_top, de_bottom, sliding_speed, p_top, p_bottom, profile=None, ovality=0.0, bore_profile=None, crown_position=0.0, content=None, dt=None, cavity_pressure=None, crown_fraction=1.0, skirt_fraction=1.0, cavitation_threshold="gas_line", return_pressure=false, content_transport="upwind"))]
    fn solve(
        &mut self,
        py: Python<'_>,
        #[pyo3(from_py_with = crate::arg::radius)] radius: f64,
        #[pyo3(from_py_with = crate::arg::clearance)] clearance: f64,
        #[pyo3(from_py_with = crate::arg::viscosity)] viscosity: f64,
        #[pyo3(from_py_with = crate::arg::piston_length)] piston_length: f64,
        #[pyo3(from_py_with = crate::arg::band_end)] band_end: f64,
        #[pyo3(from_py_with = crate::arg::pin_z)] pin_z: f64,
        #[pyo3(from_py_with = crate::arg::e_top)] e_top: f64,
        #[pyo3(from_py_with = crate::arg::e_bottom)] e_bottom: f64,
        #[pyo3(from_py_with = crate::arg::de_top)] de_top: f64,
        #[pyo3(from_py_with = crate::arg::de_bottom)] de_bottom: f64,
        #[pyo3(from_py_with = crate::arg::sliding_speed)] sliding_speed: f64,
        #[pyo3(from_py_with = crate::arg::p_top)] p_top: f64,
        #[pyo3(from_py_with = crate::arg::p_bottom)] p_bottom: f64,
        profile: Option<Vec<(f64, f64)>>,
        #[pyo3(from_py_with = crate::arg::ovality)] ovality: f64,
        bore_profile: Option<Vec<(f64, f64)>>,
        #[pyo3(from_py_with = crate::arg::crown_position)] crown_position: f64,
        content: Option<PyReadonlyArray2<'_, f64>>,
        dt: Option<f64>,
        cavity_pressure: Option<f64>,
        #[pyo3(from_py_with = crate::arg::crown_fraction)] crown_fraction: f64,
        #[pyo3(from_py_with = crate::arg::skirt_fraction)] skirt_fraction: f64,
        cavitation_threshold: &str,
        #[pyo3(from_py_with = crate::arg::return_pressure)] return_pressure: bool,
        content_transport: &str,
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
            profile: Profile {
                bore: self::bore(bore_profile),
                crown: crown_position,
                ..self::profile(profile, ovality)
            },
        };
        let inner = &mut self.inner;
        let grid = inner.grid();
        let threshold: Threshold = cavitation_threshold.parse().map_err(crate::error::to_py)?;
        let half = content
            .as_ref()
            .map(|c| half_ring(grid, c, "content"))
            .transpose()?;
        let model = Jfo {
            cavity_pressure,
            supply: EndSupply::fractions(crown_fraction, skirt_fraction),
            transport: content_transport.parse().map_err(crate::error::to_py)?,
        };
        let signals = Signals::new();
        let sol = py
            .detach(|| {
                let stop = || signals.check();
                inner.solve_model(&input, threshold, &model, half.as_deref(), dt, &stop)
            })
            .map_err(|e| signals.to_py(e))?;
        let pressure = if return_pressure {
            let arr =
                Array2::from_shape_vec((grid.n_theta, grid.n_z), sol.pressure).map_err(internal)?;
            Some(PyArray2::from_owned_array(py, arr).unbind())
        } else {
            None
        };
        let l = sol.loads;
        let (content, oil_volume, mass_residual) = match sol.oil {
            Some(o) => {
                let arr = Array2::from_shape_vec((grid.n_theta, grid.n_z), o.content)
                    .map_err(internal)?;
                (
                    Some(PyArray2::from_owned_array(py, arr).unbind()),
                    Some(o.oil_volume),
                    Some(o.mass_residual),
                )
            }
            None => (None, None, None),
        };
        Ok(FilmSolution {
            content,
            oil_volume,
            mass_residual,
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
            "FilmSolver(n_theta={}, n_z={}, cavitation={:?}, solver={:?})",
            self.n_theta(),
            self.n_z(),
            self.cavitation(),
            self.solver()
        )
    }
}

#[pyclass(module = "pistondyn._core", frozen)]
pub struct FilmSolution {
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
    #[pyo3(get)]
    content: Option<Py<PyArray2<f64>>>,
    #[pyo3(get)]
    oil_volume: Option<f64>,
    #[pyo3(get)]
    mass_residual: Option<f64>,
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

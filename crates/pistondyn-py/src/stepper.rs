//! `Stepper`: the secondary-dynamics integrator (see `_core.pyi`).

use crate::error::{internal, to_py, Signals};
use crate::film::count;
use numpy::ndarray::{Array1, Array2};
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyAnyMethods;
use pyo3::types::PyDict;
use reynolds::cavitation::jfo::Jfo;
use reynolds::EndSupply;
use reynolds::{
    Asperity, Cavitation, Grid, GumbelFlows, Method, Model, PistonParams, State, StepInput,
    StepOutput,
};

/// A step series: any 1-D array-like of numbers (converted to `float64`).
type Steps<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;

/// The asperity model from a dict of its fields (see `_core.pyi`).
fn asperity(d: &Bound<'_, PyDict>) -> PyResult<Asperity> {
    let get = |k: &str| -> PyResult<f64> {
        match d.get_item(k)? {
            Some(v) => v.extract::<f64>(),
            None => Err(to_py(reynolds::Error::InvalidInput {
                name: "asperity",
                value: reynolds::Value::Name(k.to_string()),
                rule: "missing key: give roughness, asperity_density, asperity_ratio, modulus, \
                       friction_coefficient"
                    .into(),
            })),
        }
    };
    let model = match d.get_item("model")? {
        Some(v) => v
            .extract::<String>()?
            .parse::<reynolds::contact::AsperityModel>()
            .map_err(to_py)?,
        None => reynolds::contact::AsperityModel::default(),
    };
    Ok(Asperity {
        roughness: get("roughness")?,
        density: get("asperity_density")?,
        ratio: get("asperity_ratio")?,
        modulus: get("modulus")?,
        friction: get("friction_coefficient")?,
        model,
    })
}

/// The secondary-dynamics integrator of the piston over crank steps: the film, the
/// equations of motion and the contact at each step (see `pistondyn/_core.pyi`). `run`
/// releases the GIL and polls Ctrl-C at most every 50 ms.
#[pyclass(name = "Stepper", module = "pistondyn._core")]
pub struct PyStepper {
    inner: reynolds::Stepper,
}

fn outputs_dict<'py>(py: Python<'py>, outs: &[StepOutput]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (q, key) in StepOutput::FIELDS.iter().enumerate() {
        let col: Vec<f64> = outs.iter().map(|o| o.values()[q]).collect();
        d.set_item(key, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

#[pymethods]
impl PyStepper {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (*, mass, inertia_pin, radius, length, pin_z, cg_z, clearance, viscosity, n_theta=48, n_z=16, cavitation="gumbel", solver="auto", friction_in_rod_force=true, gumbel_flows="linear", profile=None, ovality=0.0, bore_profile=None, asperity=None, cavity_pressure=None, crown_fraction=1.0, skirt_fraction=1.0, cavitation_threshold="gas_line", content_transport="upwind"))]
    fn new(
        #[pyo3(from_py_with = crate::arg::mass)] mass: f64,
        #[pyo3(from_py_with = crate::arg::inertia_pin)] inertia_pin: f64,
        #[pyo3(from_py_with = crate::arg::radius)] radius: f64,
        #[pyo3(from_py_with = crate::arg::length)] length: f64,
        #[pyo3(from_py_with = crate::arg::pin_z)] pin_z: f64,
        #[pyo3(from_py_with = crate::arg::cg_z)] cg_z: f64,
        #[pyo3(from_py_with = crate::arg::clearance)] clearance: f64,
        #[pyo3(from_py_with = crate::arg::viscosity)] viscosity: f64,
        #[pyo3(from_py_with = crate::arg::n_theta)] n_theta: i64,
        #[pyo3(from_py_with = crate::arg::n_z)] n_z: i64,
        cavitation: &str,
        solver: &str,
        #[pyo3(from_py_with = crate::arg::friction_in_rod_force)] friction_in_rod_force: bool,
        gumbel_flows: &str,
        profile: Option<Vec<(f64, f64)>>,
        #[pyo3(from_py_with = crate::arg::ovality)] ovality: f64,
        bore_profile: Option<Vec<(f64, f64)>>,
        asperity: Option<Bound<'_, PyDict>>,
        cavity_pressure: Option<f64>,
        #[pyo3(from_py_with = crate::arg::crown_fraction)] crown_fraction: f64,
        #[pyo3(from_py_with = crate::arg::skirt_fraction)] skirt_fraction: f64,
        cavitation_threshold: &str,
        content_transport: &str,
    ) -> PyResult<Self> {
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
        let method: Method = solver.parse().map_err(to_py)?;
        let model = Model {
            cavitation: cav,
            friction_in_rod_force,
            gumbel_flows: gumbel_flows.parse::<GumbelFlows>().map_err(to_py)?,
            jfo: Jfo {
                cavity_pressure,
                supply: EndSupply::fractions(crown_fraction, skirt_fraction),
                transport: content_transport.parse().map_err(to_py)?,
            },
            threshold: cavitation_threshold.parse().map_err(to_py)?,
        };
        let mut inner =
            reynolds::Stepper::with_model(params, grid, model, method).map_err(to_py)?;
        inner
            .set_profile(reynolds::Profile {
                bore: crate::film::bore(bore_profile),
                ..crate::film::profile(profile, ovality)
            })
            .map_err(to_py)?;
        let asp = asperity.as_ref().map(self::asperity).transpose()?;
        inner.set_asperity(asp).map_err(to_py)?;
        Ok(Self { inner })
    }

    /// The factorisation in use: "banded" or "direct".
    #[getter]
    fn solver(&self) -> &'static str {
        self.inner.method().name()
    }

    #[getter]
    fn state(&self) -> (f64, f64, f64, f64) {
        let s = self.inner.state();
        (s.e_top, s.e_bottom, s.v_top, s.v_bottom)
    }

    #[pyo3(signature = (e_top, e_bottom, v_top=0.0, v_bottom=0.0))]
    fn set_state(
        &mut self,
        #[pyo3(from_py_with = crate::arg::e_top)] e_top: f64,
        #[pyo3(from_py_with = crate::arg::e_bottom)] e_bottom: f64,
        #[pyo3(from_py_with = crate::arg::v_top)] v_top: f64,
        #[pyo3(from_py_with = crate::arg::v_bottom)] v_bottom: f64,
    ) -> PyResult<()> {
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
    #[pyo3(signature = (*, crank_angle, dt, sliding_speed, band_end, p_top, p_bottom, axial_force, tan_beta, displacement=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::arg::crank_angle)] crank_angle: f64,
        #[pyo3(from_py_with = crate::arg::dt)] dt: f64,
        #[pyo3(from_py_with = crate::arg::sliding_speed)] sliding_speed: f64,
        #[pyo3(from_py_with = crate::arg::band_end)] band_end: f64,
        #[pyo3(from_py_with = crate::arg::p_top)] p_top: f64,
        #[pyo3(from_py_with = crate::arg::p_bottom)] p_bottom: f64,
        #[pyo3(from_py_with = crate::arg::axial_force)] axial_force: f64,
        #[pyo3(from_py_with = crate::arg::tan_beta)] tan_beta: f64,
        displacement: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let input = StepInput {
            crank_angle,
            dt,
            sliding_speed,
            displacement,
            band_end,
            p_top,
            p_bottom,
            axial_force,
            tan_beta,
        };
        let inner = &mut self.inner;
        let out = py.detach(move || inner.step(&input)).map_err(to_py)?;
        let d = PyDict::new(py);
        for (k, v) in StepOutput::FIELDS.iter().zip(out.values()) {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// Runs many steps in one call (arrays of equal length); GIL released, Ctrl-C honoured.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (*, crank_angle, dt, sliding_speed, band_end, p_top, p_bottom, axial_force, tan_beta, displacement=None))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        crank_angle: Steps<'py>,
        #[pyo3(from_py_with = crate::arg::dt)] dt: f64,
        sliding_speed: Steps<'py>,
        band_end: Steps<'py>,
        p_top: Steps<'py>,
        p_bottom: Steps<'py>,
        axial_force: Steps<'py>,
        tan_beta: Steps<'py>,
        displacement: Option<Steps<'py>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let displacement = match &displacement {
            Some(x) => Some(x.as_slice()?),
            None => None,
        };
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
        let given = displacement.map(|x| ("displacement", x));
        for (name, c) in cols.iter().chain(given.iter()) {
            if c.len() != n {
                return Err(to_py(reynolds::Error::InvalidInput {
                    name,
                    value: reynolds::Value::Count(c.len()),
                    rule: format!(
                        "entries: all step arrays must have the length of crank_angle ({n})"
                    ),
                }));
            }
        }
        let inputs: Vec<StepInput> = (0..n)
            .map(|k| StepInput {
                crank_angle: cols[0].1[k],
                dt,
                sliding_speed: cols[1].1[k],
                displacement: displacement.map(|x| x[k]),
                band_end: cols[2].1[k],
                p_top: cols[3].1[k],
                p_bottom: cols[4].1[k],
                axial_force: cols[5].1[k],
                tan_beta: cols[6].1[k],
            })
            .collect();
        let inner = &mut self.inner;
        let signals = Signals::new();
        let outs = py
            .detach(|| inner.run_with(&inputs, &|| signals.check()))
            .map_err(|e| signals.to_py(e))?;
        outputs_dict(py, &outs)
    }

    /// Track the tangent of the steps (`∂state/∂state₀` over `(e_t, e_b, v_t, v_b)`), reset
    /// to the identity by `set_state`.
    fn track_tangent(&mut self, on: bool) {
        self.inner.track_tangent(on);
    }

    /// The tangent since the last `set_state` as a 4×4 array, or `None` (not tracking, or
    /// a step whose linearisation was singular). For `jfo` the start content's oil
    /// fractions are held and only the position columns are tracked (the velocity
    /// columns are NaN).
    #[getter]
    fn tangent<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let Some(t) = self.inner.tangent() else {
            return Ok(None);
        };
        let flat: Vec<f64> = t.iter().flatten().copied().collect();
        let arr = Array2::from_shape_vec((4, 4), flat).map_err(internal)?;
        Ok(Some(PyArray2::from_owned_array(py, arr)))
    }

    /// The `jfo` oil fractions ``(n_theta, n_z)`` at the current positions and the band
    /// they live on (m), or `None` before the first `jfo` step.
    fn content<'py>(&self, py: Python<'py>) -> PyResult<Option<(Bound<'py, PyArray2<f64>>, f64)>> {
        let Some((fill, band_end)) = self.inner.content() else {
            return Ok(None);
        };
        let g = self.inner.grid();
        let arr = Array2::from_shape_vec((g.n_theta, g.n_z), g.mirror(&fill)).map_err(internal)?;
        Ok(Some((PyArray2::from_owned_array(py, arr), band_end)))
    }

    /// Sets the `jfo` oil fractions ``(n_theta, n_z)`` on the band `band_end` (m).
    // `theta` is the Python argument's name (`_core.pyi`), kept: the oil fractions.
    fn set_content(&mut self, theta: PyReadonlyArray2<'_, f64>, band_end: f64) -> PyResult<()> {
        let half = crate::film::half_ring(self.inner.grid(), &theta, "content")?;
        self.inner.set_content(&half, band_end).map_err(to_py)
    }

    /// Where the piston was before the next step: ``displacement`` the crown's displacement
    /// from TDC (m; ``None``: unknown, the first step then sweeps with ``U Δt``) and
    /// ``band_end`` the band's lower end below the crown (m). Without it a run starts from
    /// where the last step ended (also after a failed run).
    #[pyo3(signature = (*, band_end, displacement=None))]
    fn set_position(&mut self, band_end: f64, displacement: Option<f64>) -> PyResult<()> {
        self.inner
            .set_position(displacement, band_end)
            .map_err(to_py)
    }

    /// Floods the band again at the next step.
    fn reset_content(&mut self) {
        self.inner.reset_content();
    }

    /// The oil film on the bore (`oil.supply = "bore_film"`), or `None`: a dict of `film`
    /// (m, `(n_theta/2 + 1, cells)`, half-ring columns from θ = 0 by the grid's spacing,
    /// cells along the bore from the crown's TDC position), `ridge` (m³ per column,
    /// `(2, n_theta/2 + 1)`: ahead of the crown and of the band's lower end), `length` (m),
    /// `crankcase` (-), `to_cylinder` and `from_crankcase` (m³ since it was set).
    fn bore_film<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(b) = self.inner.bore_film() else {
            return Ok(None);
        };
        let n = self.inner.grid().n_half();
        let d = PyDict::new(py);
        let film = Array2::from_shape_vec((n, b.cells), b.film.clone()).map_err(internal)?;
        d.set_item("film", PyArray2::from_owned_array(py, film))?;
        let ridge: Vec<f64> = b.ridge.iter().flatten().copied().collect();
        let ridge = Array2::from_shape_vec((2, n), ridge).map_err(internal)?;
        d.set_item("ridge", PyArray2::from_owned_array(py, ridge))?;
        d.set_item("length", b.length)?;
        d.set_item("crankcase", b.crankcase)?;
        d.set_item("to_cylinder", b.to_cylinder)?;
        d.set_item("from_crankcase", b.from_crankcase)?;
        Ok(Some(d))
    }

    /// Sets the oil film on the bore: `film` (m, `(n_theta/2 + 1, cells)`) over the bore's
    /// `length` (m) from the crown's TDC position, `ridge` (m³, `(2, n_theta/2 + 1)`; `None`:
    /// none), the crankcase's fill fraction `crankcase`; the counters start at 0. `film =
    /// None` removes it (the ends are fed by the fractions again).
    #[pyo3(signature = (film, length=1.0, crankcase=1.0, ridge=None))]
    fn set_bore_film(
        &mut self,
        film: Option<PyReadonlyArray2<'_, f64>>,
        length: f64,
        crankcase: f64,
        ridge: Option<PyReadonlyArray2<'_, f64>>,
    ) -> PyResult<()> {
        let Some(film) = film else {
            return self.inner.set_bore_film(None).map_err(to_py);
        };
        let g = self.inner.grid();
        let n = g.n_half();
        let shape = film.as_array().shape().to_vec();
        if shape[0] != n || shape[1] == 0 {
            return Err(to_py(reynolds::Error::InvalidInput {
                name: "bore_film",
                value: reynolds::Value::Shown(format!("{shape:?}")),
                rule: format!("must have shape ({n}, cells >= 1): the half ring's columns"),
            }));
        }
        let mut b = reynolds::BoreFilm::new(g, length, shape[1], crankcase).map_err(to_py)?;
        b.film = film.as_array().iter().copied().collect();
        if let Some(r) = ridge {
            if r.as_array().shape() != [2, n] {
                return Err(to_py(reynolds::Error::InvalidInput {
                    name: "ridge",
                    value: reynolds::Value::Shown(format!("{:?}", r.as_array().shape())),
                    rule: format!("must have shape (2, {n})"),
                }));
            }
            let a = r.as_array();
            b.ridge = [a.row(0).to_vec(), a.row(1).to_vec()];
        }
        self.inner.set_bore_film(Some(b)).map_err(to_py)
    }

    /// The film solved in the last step (positions held at the step's start, velocities of
    /// the step): `theta` (rad), `z` (m), `film` (m) and `pressure` (Pa) on the full grid;
    /// `None` before the first step after `set_state`.
    fn last_film<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(last) = self.inner.last_film() else {
            return Ok(None);
        };
        let g = self.inner.grid();
        let f = &last.input;
        let theta: Vec<f64> = (0..g.n_theta).map(|i| g.theta(i)).collect();
        let dz = f.band_end / (g.n_z - 1) as f64;
        let z: Vec<f64> = (0..g.n_z).map(|j| j as f64 * dz).collect();
        let film: Vec<f64> = theta
            .iter()
            .flat_map(|&t| z.iter().map(move |&zz| f.film(t, zz)))
            .collect();
        let shape = (g.n_theta, g.n_z);
        let d = PyDict::new(py);
        d.set_item("theta", PyArray1::from_owned_array(py, Array1::from(theta)))?;
        d.set_item("z", PyArray1::from_owned_array(py, Array1::from(z)))?;
        let film = Array2::from_shape_vec(shape, film).map_err(internal)?;
        d.set_item("film", PyArray2::from_owned_array(py, film))?;
        let p = Array2::from_shape_vec(shape, g.mirror(&last.pressure)).map_err(internal)?;
        d.set_item("pressure", PyArray2::from_owned_array(py, p))?;
        Ok(Some(d))
    }

    fn __repr__(&self) -> String {
        let g = self.inner.grid();
        format!(
            "Stepper(n_theta={}, n_z={}, cavitation={:?}, solver={:?})",
            g.n_theta,
            g.n_z,
            self.inner.cavitation().name(),
            self.solver()
        )
    }
}

//! Scalar arguments whose conversion errors name the argument.
//!
//! PyO3 attaches the argument's name to a failed conversion only as an exception note
//! (`while processing 'radius'`), which `str(error)` does not show; these converters put
//! it in the message, as `TypeError: argument 'radius': must be real number, not str`.
//! Used with `#[pyo3(from_py_with = arg::radius)]`.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

fn named(name: &str, ob: &Bound<'_, PyAny>, e: PyErr) -> PyErr {
    PyTypeError::new_err(format!("argument '{name}': {}", e.value(ob.py())))
}

macro_rules! converters {
    ($t:ty: $($name:ident),* $(,)?) => {
        $(
            pub fn $name(ob: &Bound<'_, PyAny>) -> PyResult<$t> {
                ob.extract::<$t>().map_err(|e| named(stringify!($name), ob, e))
            }
        )*
    };
}

converters!(f64: radius, clearance, viscosity, piston_length, band_end, pin_z, e_top,
    e_bottom, de_top, de_bottom, sliding_speed, p_top, p_bottom, ovality, crown_fraction,
    skirt_fraction, crown_position,
    tol, mass, inertia_pin, length, cg_z, v_top, v_bottom, crank_angle, dt, axial_force,
    tan_beta);
converters!(i64: n_theta, n_z, max_iter);
converters!(bool: return_pressure, friction_in_rod_force);

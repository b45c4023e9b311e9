//! The Python package `mrqp` (module `mrqp._mrqp`, wrapped by `python/mrqp/__init__.py`): a thin layer of
//! pyo3 bindings over the Rust crates. Every computation is a call into `mrqp-dynamics`, `mrqp-urdf`,
//! `mrqp-human`, `mrqp-mocap`, `mrqp` and `mrqp-scenario`; this crate only converts numpy arrays to slices
//! (views where the array is contiguous float64, ADR 0016) and Rust errors to Python exceptions.
//!
//! Function names and argument orders are Pinocchio's Python API (`rnea(model, data, q, v, a)`, ...), so
//! that a Pinocchio user swaps calls one for one; the conventions (free-flyer `q = [x, y, z, qx, qy, qz,
//! qw]`, its velocity in the base frame, spatial vectors `[linear; angular]`) are Pinocchio's too.

mod arrays;
mod builder;
mod controller;
mod dynamics;
mod errors;
mod human;
mod mocap;
mod parts;
mod scenario;

use pyo3::prelude::*;

/// The native module `mrqp._mrqp`.
#[pymodule]
#[pyo3(name = "_mrqp")]
fn mrqp_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    dynamics::register(m)?;
    human::register(m)?;
    mocap::register(m)?;
    controller::register(m)?;
    scenario::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

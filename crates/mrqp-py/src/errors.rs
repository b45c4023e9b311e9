//! Rust errors as Python exceptions (ADR 0016): every Rust error becomes `mrqp.MrqpError` (a `ValueError`)
//! carrying the Rust message; an unreadable file becomes `OSError` (`FileNotFoundError` when it is missing);
//! wrong array types `TypeError`, wrong shapes `ValueError`; an unknown frame or joint name `KeyError`.

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    mrqp,
    MrqpError,
    PyValueError,
    "An error reported by the Rust library (invalid input, a model or file that cannot be used); the message \
     says where and how to fix it."
);

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MrqpError", m.py().get_type::<MrqpError>())?;
    Ok(())
}

/// Any Rust error as `MrqpError` with its message (and its sources, `: `-separated).
pub(crate) fn rust_err(e: impl std::error::Error) -> PyErr {
    MrqpError::new_err(message(&e))
}

/// A Rust error's message and its sources' messages not already in it, `: `-separated.
pub(crate) fn message(e: &dyn std::error::Error) -> String {
    let mut msg = e.to_string();
    let mut src = e.source();
    while let Some(s) = src {
        let t = s.to_string();
        if !msg.contains(&t) {
            msg.push_str(": ");
            msg.push_str(&t);
        }
        src = s.source();
    }
    msg
}

/// An IO error on `path` as `FileNotFoundError` or `OSError`, with the Rust message.
pub(crate) fn io_err(kind: std::io::ErrorKind, msg: String) -> PyErr {
    if kind == std::io::ErrorKind::NotFound {
        PyFileNotFoundError::new_err(msg)
    } else {
        PyOSError::new_err(msg)
    }
}

/// A URDF error: `OSError` for an unreadable file, `MrqpError` otherwise.
pub(crate) fn urdf_err(e: mrqp_urdf::UrdfError) -> PyErr {
    match &e {
        mrqp_urdf::UrdfError::Io { source, .. } => io_err(source.kind(), e.to_string()),
        _ => rust_err(e),
    }
}

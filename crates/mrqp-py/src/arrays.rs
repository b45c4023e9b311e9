//! numpy arrays in and out. Inputs are float64 arrays of the documented shape: a C-contiguous one is read in
//! place (a view, no copy); a strided view (e.g. `x[::2]`, a column of a C-ordered matrix) is copied once
//! into a vector, because the Rust functions take slices. Any other dtype is refused (`TypeError`), never
//! converted; a wrong number of dimensions is refused (`ValueError`); lengths and finiteness are checked by
//! the Rust functions, whose messages name the argument.

use numpy::ndarray::{Array2, ShapeBuilder};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyReadonlyArray1, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A 1-D float64 input: borrowed from the array when contiguous, else copied.
pub(crate) enum Vector<'py> {
    View(PyReadonlyArray1<'py, f64>),
    Owned(Vec<f64>),
}

impl Vector<'_> {
    /// The values.
    pub(crate) fn as_slice(&self) -> &[f64] {
        match self {
            Vector::View(a) => a.as_slice().unwrap_or(&[]),
            Vector::Owned(v) => v,
        }
    }
    /// Whether the values are read in place.
    pub(crate) fn is_view(&self) -> bool {
        matches!(self, Vector::View(_))
    }
}

fn untyped<'a, 'py>(
    obj: &'a Bound<'py, PyAny>,
    what: &str,
    shape: &str,
) -> PyResult<&'a Bound<'py, PyUntypedArray>> {
    let arr = obj.cast::<PyUntypedArray>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what} must be a numpy float64 array of shape {shape}, got {}",
            type_name(obj)
        ))
    })?;
    let f64_dtype = numpy::dtype::<f64>(obj.py());
    if !arr.dtype().is_equiv_to(&f64_dtype) {
        return Err(PyTypeError::new_err(format!(
            "{what} must be a numpy float64 array of shape {shape}, got dtype {} (convert with \
             np.asarray({what}, dtype=np.float64))",
            arr.dtype()
        )));
    }
    Ok(arr)
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "an object".into())
}

/// Reads a 1-D float64 array named `what` (expected length `n`, for the messages).
pub(crate) fn vector<'py>(obj: &Bound<'py, PyAny>, what: &str, n: usize) -> PyResult<Vector<'py>> {
    vector_named(obj, n, || what.to_string())
}

/// As [`vector`], the name made only for an error message (nothing formatted on the good path).
pub(crate) fn vector_named<'py>(
    obj: &Bound<'py, PyAny>,
    n: usize,
    what: impl Fn() -> String,
) -> PyResult<Vector<'py>> {
    // The good path checks type, dimensions and dtype once (numpy's own extraction); only a refused input
    // is examined again to say what is wrong.
    let Ok(a) = obj.extract::<PyReadonlyArray1<'py, f64>>() else {
        let (what, shape) = (what(), format!("({n},)"));
        let arr = untyped(obj, &what, &shape)?;
        if arr.ndim() == 1 {
            // A float64 vector numpy would not lend (e.g. already borrowed mutably): numpy's reason.
            return Err(obj
                .extract::<PyReadonlyArray1<'py, f64>>()
                .err()
                .unwrap_or_else(|| {
                    PyValueError::new_err(format!("{what} cannot be read as a float64 array"))
                }));
        }
        return Err(PyValueError::new_err(format!(
            "{what} must have shape {shape}, got shape {:?} (flatten it with .ravel())",
            arr.shape()
        )));
    };
    if a.as_slice().is_ok() {
        Ok(Vector::View(a))
    } else {
        Ok(Vector::Owned(a.as_array().iter().copied().collect()))
    }
}

/// Reads an optional 1-D float64 array (`None` is `None`).
pub(crate) fn opt_vector<'py>(
    obj: Option<&Bound<'py, PyAny>>,
    what: &str,
    n: usize,
) -> PyResult<Option<Vector<'py>>> {
    match obj {
        Some(o) if !o.is_none() => vector(o, what, n).map(Some),
        _ => Ok(None),
    }
}

/// A new 1-D array with a copy of `x`.
pub(crate) fn out_vector<'py>(py: Python<'py>, x: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, x)
}

/// A new `(rows, cols)` array from a column-major slice (Fortran order, as Eigen's and Pinocchio's).
pub(crate) fn out_matrix_col_major<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    data: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = Array2::from_shape_vec((rows, cols).f(), data)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py))
}

/// A new `(rows, cols)` array from a faer view.
pub(crate) fn out_faer<'py>(
    py: Python<'py>,
    m: faer::MatRef<'_, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (r, c) = (m.nrows(), m.ncols());
    let mut data = Vec::with_capacity(r * c);
    for j in 0..c {
        for i in 0..r {
            data.push(m[(i, j)]);
        }
    }
    out_matrix_col_major(py, r, c, data)
}

/// Whether `x` (a 1-D float64 array) is read in place by the functions of this module (`True`) or copied
/// once because it is strided (`False`).
#[pyfunction]
#[pyo3(name = "_reads_in_place")]
pub(crate) fn reads_in_place(x: &Bound<'_, PyAny>) -> PyResult<bool> {
    let n = x.len().unwrap_or(0);
    Ok(vector(x, "x", n)?.is_view())
}

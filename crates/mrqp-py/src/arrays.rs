//! numpy arrays in and out. Inputs are float64 arrays of the documented shape: a contiguous one of at most
//! [`COPY_MAX`] elements (every state vector of JVRC-1 and the human) is copied once, a longer one is read
//! in place (a view); a strided view (e.g. `x[::2]`, a column of a C-ordered matrix) is copied once into a
//! vector, because the Rust functions take slices. Any other dtype is refused (`TypeError`), never
//! converted; a wrong number of dimensions is refused (`ValueError`); lengths and finiteness are checked by
//! the Rust functions, whose messages name the argument.
//!
//! Why short vectors are copied: a view is lent by the numpy crate's borrow checker, which locks a mutex
//! and inserts the array into a map (and removes it afterwards) for every argument; measured on JVRC-1's
//! RNEA (three arrays of 50 and 51), reading them through views cost 0.19 µs more per call than copying
//! them (`mrqp._probe_rnea` stages 2 and 3, `tools/bench_overhead.py`), and the copy stays cheaper up to
//! about 150 elements per array.

use numpy::ndarray::{Array2, ShapeBuilder};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyReadonlyArray1, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// Contiguous float64 vectors of at most this many elements are copied rather than borrowed (see the
/// module docs: below it the copy is cheaper than numpy's borrow check).
pub(crate) const COPY_MAX: usize = 128;

/// A 1-D float64 input: borrowed from the array when contiguous and long, else copied.
pub(crate) enum Vector<'py> {
    /// Read in place.
    View(PyReadonlyArray1<'py, f64>),
    /// A contiguous array of at most [`COPY_MAX`] elements, copied.
    Copy(Vec<f64>),
    /// A strided array, copied.
    Strided(Vec<f64>),
}

impl Vector<'_> {
    /// The values.
    pub(crate) fn as_slice(&self) -> &[f64] {
        match self {
            Vector::View(a) => a.as_slice().unwrap_or(&[]),
            Vector::Copy(v) | Vector::Strided(v) => v,
        }
    }
    /// How the values were read: `"view"`, `"copy"` or `"strided copy"`.
    pub(crate) fn mode(&self) -> &'static str {
        match self {
            Vector::View(_) => "view",
            Vector::Copy(_) => "copy",
            Vector::Strided(_) => "strided copy",
        }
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
    // The good path checks type, dimensions and dtype once (numpy's own type check); only a refused input
    // is examined again to say what is wrong.
    if let Ok(arr) = obj.cast::<PyArray1<f64>>()
        && arr.len() <= COPY_MAX
        && let Ok(v) = arr.to_vec()
    {
        return Ok(Vector::Copy(v));
    }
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
        Ok(Vector::Strided(a.as_array().iter().copied().collect()))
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

/// How the functions of this module read `x` (a 1-D float64 array): `"view"` (in place: contiguous and
/// longer than `COPY_MAX` = 128 elements), `"copy"` (contiguous and short) or `"strided copy"`.
#[pyfunction]
#[pyo3(name = "_read_mode")]
pub(crate) fn read_mode(x: &Bound<'_, PyAny>) -> PyResult<&'static str> {
    let n = x.len().unwrap_or(0);
    Ok(vector(x, "x", n)?.mode())
}

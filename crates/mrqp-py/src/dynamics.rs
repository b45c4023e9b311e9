//! `Model`, `Data`, `SE3`, `ReferenceFrame` and the dynamics functions in Pinocchio's Python names
//! (`rnea(model, data, q, v, a)`, ...). Each function validates its inputs in Rust and raises with the Rust
//! message; outputs are new numpy arrays (also kept in `Data`, as Pinocchio keeps them).

use std::sync::{Arc, Mutex};

use faer::Mat;
use mrqp_dynamics::spatial::{Mat3, Se3, Vec3};
use mrqp_dynamics::{self as dyn_, FrameKind, RootJoint};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;

use crate::arrays::{Vector, opt_vector, out_faer, out_matrix_col_major, out_vector, vector};
use crate::errors::{rust_err, urdf_err};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_class::<PyData>()?;
    m.add_class::<PySe3>()?;
    m.add_class::<PyReferenceFrame>()?;
    m.add("LOCAL", PyReferenceFrame::Local)?;
    m.add("WORLD", PyReferenceFrame::World)?;
    m.add("LOCAL_WORLD_ALIGNED", PyReferenceFrame::LocalWorldAligned)?;
    m.add_function(wrap_pyfunction!(rnea, m)?)?;
    m.add_function(wrap_pyfunction!(crba, m)?)?;
    m.add_function(wrap_pyfunction!(aba, m)?)?;
    m.add_function(wrap_pyfunction!(non_linear_effects, m)?)?;
    m.add_function(wrap_pyfunction!(compute_generalized_gravity, m)?)?;
    m.add_function(wrap_pyfunction!(forward_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(update_frame_placements, m)?)?;
    m.add_function(wrap_pyfunction!(update_frame_placement, m)?)?;
    m.add_function(wrap_pyfunction!(frames_forward_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(compute_joint_jacobians, m)?)?;
    m.add_function(wrap_pyfunction!(get_frame_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(compute_frame_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(get_joint_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(center_of_mass, m)?)?;
    m.add_function(wrap_pyfunction!(jacobian_center_of_mass, m)?)?;
    m.add_function(wrap_pyfunction!(ccrba, m)?)?;
    m.add_function(wrap_pyfunction!(compute_centroidal_momentum, m)?)?;
    m.add_function(wrap_pyfunction!(neutral, m)?)?;
    m.add_function(wrap_pyfunction!(integrate, m)?)?;
    m.add_function(wrap_pyfunction!(difference, m)?)?;
    m.add_function(wrap_pyfunction!(random_configuration, m)?)?;
    m.add_function(wrap_pyfunction!(seed, m)?)?;
    m.add_function(wrap_pyfunction!(time_rnea, m)?)?;
    m.add_function(wrap_pyfunction!(probe_rnea, m)?)?;
    m.add_function(wrap_pyfunction!(crate::arrays::read_mode, m)?)?;
    Ok(())
}

/// A compiled kinematic tree (Pinocchio's `Model`), immutable. Build it with `Model.from_urdf(path)`,
/// `Model.from_urdf_string(text)` or `Model.load(name)`; per-call buffers live in `Data(model)`.
#[pyclass(name = "Model", module = "mrqp", frozen)]
pub(crate) struct PyModel {
    pub(crate) inner: Arc<dyn_::Model>,
}

impl PyModel {
    pub(crate) fn new(model: dyn_::Model) -> Self {
        PyModel {
            inner: Arc::new(model),
        }
    }
}

fn root_joint(free_flyer: bool) -> RootJoint {
    if free_flyer {
        RootJoint::FreeFlyer
    } else {
        RootJoint::Fixed
    }
}

fn compile(spec: &dyn_::ModelSpec) -> PyResult<PyModel> {
    dyn_::Model::compile(spec).map(PyModel::new).map_err(rust_err)
}

/// The URDF file of a model fetched into the model cache by `cargo xtask models`.
/// A missing cache or file raises `FileNotFoundError`; an unknown model or a broken index `KeyError`.
pub(crate) fn cached_urdf(name: &str) -> PyResult<std::path::PathBuf> {
    use mrqp::models::ModelCacheError as E;
    mrqp::models::urdf_path(name).map_err(|e| match e {
        E::IndexUnreadable { .. } | E::FileMissing { .. } => {
            pyo3::exceptions::PyFileNotFoundError::new_err(e.to_string())
        }
        _ => PyKeyError::new_err(e.to_string()),
    })
}

#[pymethods]
impl PyModel {
    /// Reads a URDF file (Pinocchio's `buildModelFromUrdf(path, JointModelFreeFlyer())`): the root link on a
    /// free flyer `root_joint` (q = [x, y, z, qx, qy, qz, qw], m and unit quaternion) unless
    /// `free_flyer=False` (fixed base). Joints are ordered as Pinocchio orders them.
    #[staticmethod]
    #[pyo3(signature = (path, free_flyer = true))]
    fn from_urdf(py: Python<'_>, path: std::path::PathBuf, free_flyer: bool) -> PyResult<PyModel> {
        let urdf = py
            .detach(|| mrqp_urdf::load_file(&path, root_joint(free_flyer)).map_err(Box::new))
            .map_err(|e| urdf_err(*e))?;
        compile(&urdf.spec)
    }

    /// Parses URDF text (see `from_urdf`).
    #[staticmethod]
    #[pyo3(signature = (text, free_flyer = true))]
    fn from_urdf_string(text: &str, free_flyer: bool) -> PyResult<PyModel> {
        let urdf = mrqp_urdf::parse_str(text, root_joint(free_flyer)).map_err(urdf_err)?;
        compile(&urdf.spec)
    }

    /// A model of the model cache by name (`"jvrc1"`, `"talos"`, `"g1"`, ...; `models/registry.json`),
    /// fetched by `cargo xtask models` into `$MRQP_MODEL_CACHE` or `~/.cache/mrqp/models`, on a free flyer.
    #[staticmethod]
    #[pyo3(signature = (name, free_flyer = true))]
    fn load(py: Python<'_>, name: &str, free_flyer: bool) -> PyResult<PyModel> {
        let path = cached_urdf(name)?;
        Self::from_urdf(py, path, free_flyer)
    }

    /// The path of a cached model's URDF file (to load the same file in Pinocchio).
    #[staticmethod]
    fn cached_urdf_path(name: &str) -> PyResult<std::path::PathBuf> {
        cached_urdf(name)
    }

    /// A new `Data` for this model (Pinocchio's `model.createData()`).
    #[pyo3(name = "createData")]
    fn create_data(slf: &Bound<'_, Self>) -> PyData {
        PyData::from_model(slf.get())
    }

    /// Model name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    /// Configuration size.
    #[getter]
    fn nq(&self) -> usize {
        self.inner.nq
    }
    /// Velocity size.
    #[getter]
    fn nv(&self) -> usize {
        self.inner.nv
    }
    /// Number of joints, the universe included.
    #[getter]
    fn njoints(&self) -> usize {
        self.inner.njoints
    }
    /// Number of frames.
    #[getter]
    fn nframes(&self) -> usize {
        self.inner.frames.len()
    }
    /// Joint names (`names[0] == "universe"`, a free flyer is `"root_joint"`).
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner.names.clone()
    }
    /// Frame names, in frame-id order.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.inner.frames.iter().map(|f| f.name.clone()).collect()
    }
    /// First configuration index of each joint.
    #[getter]
    fn idx_qs(&self) -> Vec<usize> {
        self.inner.idx_q.clone()
    }
    /// First velocity index of each joint.
    #[getter]
    fn idx_vs(&self) -> Vec<usize> {
        self.inner.idx_v.clone()
    }
    /// Parent joint of each joint.
    #[getter]
    fn parents(&self) -> Vec<usize> {
        self.inner.parents.clone()
    }
    /// Lower position limits (nq; `-inf` where unbounded).
    #[getter(lowerPositionLimit)]
    fn lower_position_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out_vector(py, &self.inner.lower_position_limit)
    }
    /// Upper position limits (nq; `+inf` where unbounded).
    #[getter(upperPositionLimit)]
    fn upper_position_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out_vector(py, &self.inner.upper_position_limit)
    }
    /// Velocity limits (nv).
    #[getter(velocityLimit)]
    fn velocity_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out_vector(py, &self.inner.velocity_limit)
    }
    /// Effort limits (nv).
    #[getter(effortLimit)]
    fn effort_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out_vector(py, &self.inner.effort_limit)
    }
    /// Gravity as a spatial acceleration `[g; 0]` (6,; m/s²).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let g = self.inner.gravity;
        out_vector(
            py,
            &[
                g.linear.x,
                g.linear.y,
                g.linear.z,
                g.angular.x,
                g.angular.y,
                g.angular.z,
            ],
        )
    }
    /// Total mass (kg).
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }
    /// Whether the root is a free flyer.
    fn has_free_flyer(&self) -> bool {
        self.inner.has_free_flyer()
    }
    /// The id of the frame `name` (Pinocchio's `getFrameId`). Raises `KeyError` for an unknown name (where
    /// Pinocchio returns `nframes`).
    #[pyo3(name = "getFrameId")]
    fn get_frame_id(&self, name: &str) -> PyResult<usize> {
        self.inner.frame_id(name).ok_or_else(|| {
            PyKeyError::new_err(format!(
                "model '{}' has no frame '{name}' (frames: {})",
                self.inner.name,
                listing(self.inner.frames.iter().map(|f| f.name.as_str()))
            ))
        })
    }
    /// Whether a frame `name` exists (Pinocchio's `existFrame`).
    #[pyo3(name = "existFrame")]
    fn exist_frame(&self, name: &str) -> bool {
        self.inner.frame_id(name).is_some()
    }
    /// The id of the joint `name` (Pinocchio's `getJointId`). Raises `KeyError` for an unknown name.
    #[pyo3(name = "getJointId")]
    fn get_joint_id(&self, name: &str) -> PyResult<usize> {
        self.inner.joint_id(name).ok_or_else(|| {
            PyKeyError::new_err(format!(
                "model '{}' has no joint '{name}' (joints: {})",
                self.inner.name,
                listing(self.inner.names.iter().map(String::as_str))
            ))
        })
    }
    /// Frame `id`'s name, its parent joint and its kind (`"JOINT"`, `"FIXED_JOINT"`, `"BODY"`,
    /// `"OP_FRAME"`), and its placement in the parent joint's frame.
    fn frame(&self, id: usize) -> PyResult<(String, usize, &'static str, PySe3)> {
        let f = self.inner.frames.get(id).ok_or_else(|| {
            PyValueError::new_err(format!(
                "frame id {id} out of range (model has {})",
                self.inner.frames.len()
            ))
        })?;
        let kind = match f.kind {
            FrameKind::Joint => "JOINT",
            FrameKind::FixedJoint => "FIXED_JOINT",
            FrameKind::Body => "BODY",
            FrameKind::Operational => "OP_FRAME",
        };
        Ok((f.name.clone(), f.parent_joint, kind, PySe3(f.joint_from_frame)))
    }
    fn __repr__(&self) -> String {
        format!(
            "Model('{}', nq={}, nv={}, njoints={}, nframes={})",
            self.inner.name,
            self.inner.nq,
            self.inner.nv,
            self.inner.njoints,
            self.inner.frames.len()
        )
    }
}

fn listing<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let v: Vec<&str> = names.collect();
    if v.len() > 12 {
        format!("{}, ... ({} in all)", v[..12].join(", "), v.len())
    } else {
        v.join(", ")
    }
}

/// Per-call buffers of the algorithms for one `Model` (Pinocchio's `Data`): `Data(model)` or
/// `model.createData()`. A `Data` is used with the model it was made for only.
#[pyclass(name = "Data", module = "mrqp")]
pub(crate) struct PyData {
    model: Arc<dyn_::Model>,
    pub(crate) inner: dyn_::Data,
    jac: Mat<f64>,
}

impl PyData {
    fn from_model(m: &PyModel) -> PyData {
        PyData {
            model: m.inner.clone(),
            inner: dyn_::Data::new(&m.inner),
            jac: Mat::zeros(6, m.inner.nv),
        }
    }
}

fn se3_list(x: &[Se3]) -> Vec<PySe3> {
    x.iter().map(|m| PySe3(*m)).collect()
}

fn v3(x: Vec3) -> [f64; 3] {
    [x.x, x.y, x.z]
}

#[pymethods]
impl PyData {
    #[new]
    fn py_new(model: &Bound<'_, PyModel>) -> PyData {
        PyData::from_model(model.get())
    }
    /// Joint torques (nv; N·m, N): the output of `rnea`, `nonLinearEffects`, `computeGeneralizedGravity`.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out_vector(py, &self.inner.tau)
    }
    /// Generalised accelerations (nv): the output of `aba`.
    #[getter]
    fn ddq<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out_vector(py, &self.inner.ddq)
    }
    /// The joint-space mass matrix (nv, nv), full and symmetric (Pinocchio's `crba` fills the upper
    /// triangle only).
    #[getter(M)]
    fn mass_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_faer(py, self.inner.mass_matrix())
    }
    /// The CoM Jacobian (3, nv; world frame), written by `jacobianCenterOfMass`.
    #[getter(Jcom)]
    fn jcom<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_faer(py, self.inner.com_jacobian())
    }
    /// The centroidal momentum matrix `A_G` (6, nv), written by `ccrba`.
    #[getter(Ag)]
    fn ag<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_faer(py, self.inner.centroidal_momentum_matrix())
    }
    /// The joint Jacobians (6, nv; WORLD convention), written by `computeJointJacobians`.
    #[getter(J)]
    fn j<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_faer(py, self.inner.joint_jacobians())
    }
    /// The centroidal momentum `h_G = [p; L_G]` (6,; kg·m/s, kg·m²/s; world axes, about the CoM).
    #[getter]
    fn hg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let h = self.inner.centroidal_momentum;
        out_vector(
            py,
            &[
                h.linear.x,
                h.linear.y,
                h.linear.z,
                h.angular.x,
                h.angular.y,
                h.angular.z,
            ],
        )
    }
    /// The CoM of each subtree (njoints × 3; m, world); `com[0]` is the model's.
    #[getter]
    fn com(&self) -> Vec<[f64; 3]> {
        self.inner.subtree_com.iter().map(|c| v3(*c)).collect()
    }
    /// The CoM velocity (3,; m/s, world), written by `centerOfMass(model, data, q, v)`.
    #[getter]
    fn vcom<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out_vector(py, &v3(self.inner.com_velocity))
    }
    /// The CoM acceleration (3,; m/s², world), written by `centerOfMass(model, data, q, v, a)`.
    #[getter]
    fn acom<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out_vector(py, &v3(self.inner.com_acceleration))
    }
    /// The mass of each subtree (njoints; kg).
    #[getter]
    fn mass(&self) -> Vec<f64> {
        self.inner.subtree_mass.clone()
    }
    /// Placement of each joint in the world (`oMi`), written by `forwardKinematics`.
    #[getter(oMi)]
    fn o_mi(&self) -> Vec<PySe3> {
        se3_list(&self.inner.world_from_joint)
    }
    /// Placement of each frame in the world (`oMf`), written by `updateFramePlacements`.
    #[getter(oMf)]
    fn o_mf(&self) -> Vec<PySe3> {
        se3_list(&self.inner.world_from_frame)
    }
    /// Placement of each joint in its parent (`liMi`).
    #[getter(liMi)]
    fn li_mi(&self) -> Vec<PySe3> {
        se3_list(&self.inner.parent_from_joint)
    }
}

/// A rigid transform (Pinocchio's `SE3`): `translation` (3,; m), `rotation` (3, 3), `homogeneous` (4, 4).
#[pyclass(name = "SE3", module = "mrqp", frozen)]
#[derive(Clone)]
pub(crate) struct PySe3(pub(crate) Se3);

/// A (3, 3) float64 rotation matrix (orthonormal, determinant +1, to 1e-9).
fn rotation_in(x: &Bound<'_, PyAny>) -> PyResult<Mat3> {
    let a = x.extract::<numpy::PyReadonlyArray2<'_, f64>>().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "rotation must be a numpy float64 array of shape (3, 3) (np.asarray(R, dtype=np.float64))",
        )
    })?;
    let a = a.as_array();
    if a.shape() != [3, 3] {
        return Err(PyValueError::new_err(format!(
            "rotation must have shape (3, 3), got {:?}",
            a.shape()
        )));
    }
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = a[[i, j]];
        }
    }
    let r = Mat3 { m };
    let rrt = r * r.transpose();
    let off = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| (rrt.m[i][j] - if i == j { 1.0 } else { 0.0 }).abs())
        .fold(0.0, f64::max);
    if !(off <= 1e-9 && r.determinant() > 0.0) {
        return Err(PyValueError::new_err(format!(
            "rotation is not a rotation matrix: |R Rᵀ − I| = {off:.3e} (must be ≤ 1e-9), det = {:.6} (must be \
             +1)",
            r.determinant()
        )));
    }
    Ok(r)
}

#[pymethods]
impl PySe3 {
    /// `SE3(rotation, translation)` (Pinocchio's `pin.SE3(R, p)`): `rotation` (3, 3) orthonormal with
    /// determinant +1, `translation` (3,; m); each defaults to the identity's.
    #[new]
    #[pyo3(signature = (rotation = None, translation = None))]
    fn py_new(rotation: Option<&Bound<'_, PyAny>>, translation: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let r = rotation.map(rotation_in).transpose()?.unwrap_or(Mat3::IDENTITY);
        let t = match opt_vector(translation, "translation", 3)? {
            Some(v) => match v.as_slice() {
                [x, y, z] => Vec3::new(*x, *y, *z),
                s => {
                    return Err(PyValueError::new_err(format!(
                        "translation must have shape (3,), got length {}",
                        s.len()
                    )));
                }
            },
            None => Vec3::ZERO,
        };
        if !(t.x.is_finite() && t.y.is_finite() && t.z.is_finite()) {
            return Err(PyValueError::new_err("translation must be finite"));
        }
        Ok(PySe3(Se3::new(r, t)))
    }
    /// The identity transform (Pinocchio's `SE3.Identity()`).
    #[staticmethod]
    #[pyo3(name = "Identity")]
    fn identity() -> Self {
        PySe3(Se3::IDENTITY)
    }
    /// Translation (3,; m).
    #[getter]
    fn translation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out_vector(py, &v3(self.0.translation))
    }
    /// Rotation matrix (3, 3).
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let r = &self.0.rotation.m;
        let data = (0..3).flat_map(|j| (0..3).map(move |i| r[i][j])).collect();
        out_matrix_col_major(py, 3, 3, data)
    }
    /// Homogeneous matrix (4, 4).
    #[getter]
    fn homogeneous<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let r = &self.0.rotation.m;
        let t = v3(self.0.translation);
        let mut data = vec![0.0; 16];
        for j in 0..4 {
            for i in 0..4 {
                data[j * 4 + i] = match (i, j) {
                    (3, 3) => 1.0,
                    (3, _) => 0.0,
                    (_, 3) => t[i],
                    _ => r[i][j],
                };
            }
        }
        out_matrix_col_major(py, 4, 4, data)
    }
    /// The inverse transform.
    fn inverse(&self) -> PySe3 {
        PySe3(self.0.inverse())
    }
    fn __mul__(&self, other: &PySe3) -> PySe3 {
        PySe3(self.0 * other.0)
    }
    fn __repr__(&self) -> String {
        format!(
            "SE3(translation={:?}, rotation={:?})",
            v3(self.0.translation),
            self.0.rotation.m
        )
    }
}

/// The frame a Jacobian or a spatial velocity is expressed in (Pinocchio's `ReferenceFrame`).
#[pyclass(name = "ReferenceFrame", module = "mrqp", eq, eq_int, frozen, from_py_object)]
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum PyReferenceFrame {
    /// World axes at the world origin (the spatial velocity).
    #[pyo3(name = "WORLD")]
    World,
    /// The frame's own axes at its origin (the body velocity).
    #[pyo3(name = "LOCAL")]
    Local,
    /// World axes at the frame's origin.
    #[pyo3(name = "LOCAL_WORLD_ALIGNED")]
    LocalWorldAligned,
}

impl From<PyReferenceFrame> for dyn_::ReferenceFrame {
    fn from(r: PyReferenceFrame) -> Self {
        match r {
            PyReferenceFrame::World => dyn_::ReferenceFrame::World,
            PyReferenceFrame::Local => dyn_::ReferenceFrame::Local,
            PyReferenceFrame::LocalWorldAligned => dyn_::ReferenceFrame::LocalWorldAligned,
        }
    }
}

/// Checks that `data` was made for `model`.
fn same(model: &PyModel, data: &PyData) -> PyResult<()> {
    if Arc::ptr_eq(&model.inner, &data.model) {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "data was made for model '{}' (nv = {}), not for this model '{}' (nv = {}): use model.createData()",
            data.model.name, data.model.nv, model.inner.name, model.inner.nv
        )))
    }
}

/// The first checks of every wrapper that takes a state: `data` made for `model`, then `q` (nq,) read.
fn state_q<'py>(model: &PyModel, data: &PyData, q: &Bound<'py, PyAny>) -> PyResult<Vector<'py>> {
    same(model, data)?;
    q_in(model, q)
}

/// [`state_q`] and one velocity-sized array (`(name, array)`, nv).
fn state_qv<'py>(
    model: &PyModel,
    data: &PyData,
    q: &Bound<'py, PyAny>,
    (what, v): (&str, &Bound<'py, PyAny>),
) -> PyResult<(Vector<'py>, Vector<'py>)> {
    Ok((state_q(model, data, q)?, v_in(model, v, what)?))
}

/// [`state_q`] and two velocity-sized arrays.
fn state_qvv<'py>(
    model: &PyModel,
    data: &PyData,
    q: &Bound<'py, PyAny>,
    (w1, x1): (&str, &Bound<'py, PyAny>),
    (w2, x2): (&str, &Bound<'py, PyAny>),
) -> PyResult<(Vector<'py>, Vector<'py>, Vector<'py>)> {
    let (q, x1) = state_qv(model, data, q, (w1, x1))?;
    Ok((q, x1, v_in(model, x2, w2)?))
}

fn q_in<'py>(model: &PyModel, q: &Bound<'py, PyAny>) -> PyResult<Vector<'py>> {
    vector(q, "q", model.inner.nq)
}
fn v_in<'py>(model: &PyModel, x: &Bound<'py, PyAny>, what: &str) -> PyResult<Vector<'py>> {
    vector(x, what, model.inner.nv)
}

/// Inverse dynamics: `tau = M(q) a + b(q, v)` (nv; N·m, N) into `data.tau`. `q`: (nq,), `v`, `a`: (nv,).
#[pyfunction]
fn rnea<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, v, a) = state_qvv(&model, &data, q, ("v", v), ("a", a))?;
    dyn_::rnea(
        &model.inner,
        &mut data.inner,
        q.as_slice(),
        v.as_slice(),
        a.as_slice(),
    )
    .map_err(rust_err)?;
    Ok(out_vector(py, &data.inner.tau))
}

/// The joint-space mass matrix `M(q)` (nv, nv; full and symmetric) into `data.M`. `q`: (nq,). Also writes
/// `data.liMi`, not `data.oMi` or `data.J` (as Pinocchio's `crba` in its LOCAL convention).
#[pyfunction]
fn crba<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let q = state_q(&model, &data, q)?;
    dyn_::crba(&model.inner, &mut data.inner, q.as_slice()).map_err(rust_err)?;
    out_faer(py, data.inner.mass_matrix())
}

/// Forward dynamics: `ddq = M⁻¹ (tau - b)` (nv) into `data.ddq`. `q`: (nq,), `v`, `tau`: (nv,).
#[pyfunction]
fn aba<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, v, tau) = state_qvv(&model, &data, q, ("v", v), ("tau", tau))?;
    dyn_::aba(
        &model.inner,
        &mut data.inner,
        q.as_slice(),
        v.as_slice(),
        tau.as_slice(),
    )
    .map_err(rust_err)?;
    Ok(out_vector(py, &data.inner.ddq))
}

/// The non-linear effects `b(q, v) = C(q, v) v + g(q)` (nv) into `data.tau` (Pinocchio's
/// `nonLinearEffects`).
#[pyfunction]
#[pyo3(name = "nonLinearEffects")]
fn non_linear_effects<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, v) = state_qv(&model, &data, q, ("v", v))?;
    dyn_::nonlinear_effects(&model.inner, &mut data.inner, q.as_slice(), v.as_slice()).map_err(rust_err)?;
    Ok(out_vector(py, &data.inner.tau))
}

/// The generalised gravity `g(q)` (nv) into `data.tau` (Pinocchio's `computeGeneralizedGravity`).
#[pyfunction]
#[pyo3(name = "computeGeneralizedGravity")]
fn compute_generalized_gravity<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let q = state_q(&model, &data, q)?;
    dyn_::generalized_gravity(&model.inner, &mut data.inner, q.as_slice()).map_err(rust_err)?;
    Ok(out_vector(py, &data.inner.tau))
}

/// Forward kinematics (Pinocchio's `forwardKinematics(model, data, q[, v[, a]])`): joint placements
/// `data.oMi`, and with `v` (and `a`) the joints' velocities (and accelerations).
#[pyfunction]
#[pyo3(name = "forwardKinematics", signature = (model, data, q, v = None, a = None))]
fn forward_kinematics<'py>(
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
    v: Option<&Bound<'py, PyAny>>,
    a: Option<&Bound<'py, PyAny>>,
) -> PyResult<()> {
    let q = state_q(&model, &data, q)?;
    let v = opt_vector(v, "v", model.inner.nv)?;
    let a = opt_vector(a, "a", model.inner.nv)?;
    let (m, d) = (&*model.inner, &mut data.inner);
    match (&v, &a) {
        (None, None) => dyn_::forward_kinematics(m, d, q.as_slice()),
        (Some(v), None) => dyn_::forward_kinematics_velocity(m, d, q.as_slice(), v.as_slice()),
        (Some(v), Some(a)) => {
            dyn_::forward_kinematics_acceleration(m, d, q.as_slice(), v.as_slice(), a.as_slice())
        }
        (None, Some(_)) => return Err(PyValueError::new_err("forwardKinematics: a given without v")),
    }
    .map_err(rust_err)
}

/// Frame placements `data.oMf` from the joint placements of the last `forwardKinematics`.
#[pyfunction]
#[pyo3(name = "updateFramePlacements")]
fn update_frame_placements(model: PyRef<'_, PyModel>, mut data: PyRefMut<'_, PyData>) -> PyResult<()> {
    same(&model, &data)?;
    dyn_::update_frame_placements(&model.inner, &mut data.inner);
    Ok(())
}

/// The placement of frame `frame_id` in the world after `forwardKinematics` (also stored in `data.oMf`).
#[pyfunction]
#[pyo3(name = "updateFramePlacement")]
fn update_frame_placement(
    model: PyRef<'_, PyModel>,
    mut data: PyRefMut<'_, PyData>,
    frame_id: usize,
) -> PyResult<PySe3> {
    same(&model, &data)?;
    let m = dyn_::frame_placement(&model.inner, &data.inner, frame_id).map_err(rust_err)?;
    data.inner.world_from_frame[frame_id] = m;
    Ok(PySe3(m))
}

/// `forwardKinematics(model, data, q)` then `updateFramePlacements(model, data)`.
#[pyfunction]
#[pyo3(name = "framesForwardKinematics")]
fn frames_forward_kinematics<'py>(
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
) -> PyResult<()> {
    let q = state_q(&model, &data, q)?;
    dyn_::forward_kinematics(&model.inner, &mut data.inner, q.as_slice()).map_err(rust_err)?;
    dyn_::update_frame_placements(&model.inner, &mut data.inner);
    Ok(())
}

/// Forward kinematics and the joint Jacobians (6, nv; WORLD convention) into `data.J`. `q`: (nq,).
#[pyfunction]
#[pyo3(name = "computeJointJacobians")]
fn compute_joint_jacobians<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let q = state_q(&model, &data, q)?;
    dyn_::compute_joint_jacobians(&model.inner, &mut data.inner, q.as_slice()).map_err(rust_err)?;
    out_faer(py, data.inner.joint_jacobians())
}

fn frame_jac<'py>(
    py: Python<'py>,
    model: &PyModel,
    data: &mut PyData,
    frame_id: usize,
    rf: PyReferenceFrame,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let PyData { inner, jac, .. } = data;
    dyn_::frame_jacobian(&model.inner, inner, frame_id, rf.into(), jac.as_mut()).map_err(rust_err)?;
    out_faer(py, jac.as_ref())
}

/// The Jacobian (6, nv) of frame `frame_id` in `rf` from the last `computeJointJacobians`
/// (Pinocchio's `getFrameJacobian`). Rows `[linear; angular]`.
#[pyfunction]
#[pyo3(name = "getFrameJacobian")]
fn get_frame_jacobian<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    frame_id: usize,
    rf: PyReferenceFrame,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    same(&model, &data)?;
    frame_jac(py, &model, &mut data, frame_id, rf)
}

/// `computeJointJacobians(model, data, q)` then the Jacobian (6, nv) of frame `frame_id` in `rf`
/// (default `LOCAL`, as Pinocchio's `computeFrameJacobian`).
#[pyfunction]
#[pyo3(name = "computeFrameJacobian", signature = (model, data, q, frame_id, rf = PyReferenceFrame::Local))]
fn compute_frame_jacobian<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
    frame_id: usize,
    rf: PyReferenceFrame,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let q = state_q(&model, &data, q)?;
    dyn_::compute_joint_jacobians(&model.inner, &mut data.inner, q.as_slice()).map_err(rust_err)?;
    frame_jac(py, &model, &mut data, frame_id, rf)
}

/// The Jacobian (6, nv) of joint `joint_id`'s frame in `rf` from the last `computeJointJacobians`
/// (Pinocchio's `getJointJacobian`).
#[pyfunction]
#[pyo3(name = "getJointJacobian")]
fn get_joint_jacobian<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    joint_id: usize,
    rf: PyReferenceFrame,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    same(&model, &data)?;
    let PyData { inner, jac, .. } = &mut *data;
    dyn_::joint_jacobian(&model.inner, inner, joint_id, rf.into(), jac.as_mut()).map_err(rust_err)?;
    out_faer(py, jac.as_ref())
}

/// The centre of mass (3,; m, world) into `data.com[0]`; with `v` (and `a`) also `data.vcom` (and
/// `data.acom`). Pinocchio's `centerOfMass(model, data, q[, v[, a]])`.
#[pyfunction]
#[pyo3(name = "centerOfMass", signature = (model, data, q, v = None, a = None))]
fn center_of_mass<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
    v: Option<&Bound<'py, PyAny>>,
    a: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let q = state_q(&model, &data, q)?;
    let v = opt_vector(v, "v", model.inner.nv)?;
    let a = opt_vector(a, "a", model.inner.nv)?;
    let c = dyn_::center_of_mass(
        &model.inner,
        &mut data.inner,
        q.as_slice(),
        v.as_ref().map(Vector::as_slice),
        a.as_ref().map(Vector::as_slice),
    )
    .map_err(rust_err)?;
    Ok(out_vector(py, &v3(c)))
}

/// The CoM Jacobian (3, nv; world) into `data.Jcom`, and the CoM into `data.com[0]`. `q`: (nq,).
#[pyfunction]
#[pyo3(name = "jacobianCenterOfMass")]
fn jacobian_center_of_mass<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let q = state_q(&model, &data, q)?;
    dyn_::jacobian_center_of_mass(&model.inner, &mut data.inner, q.as_slice()).map_err(rust_err)?;
    out_faer(py, data.inner.com_jacobian())
}

/// The centroidal momentum matrix `A_G` (6, nv) into `data.Ag`, `h_G = A_G v` into `data.hg`, the CoM into
/// `data.com[0]`. `q`: (nq,), `v`: (nv,).
#[pyfunction]
fn ccrba<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (q, v) = state_qv(&model, &data, q, ("v", v))?;
    dyn_::ccrba(&model.inner, &mut data.inner, q.as_slice(), v.as_slice()).map_err(rust_err)?;
    out_faer(py, data.inner.centroidal_momentum_matrix())
}

/// The centroidal momentum `h_G = [p; L_G]` (6,; world axes, about the CoM) into `data.hg`
/// (Pinocchio's `computeCentroidalMomentum`, returned as a 6-vector).
#[pyfunction]
#[pyo3(name = "computeCentroidalMomentum")]
fn compute_centroidal_momentum<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, v) = state_qv(&model, &data, q, ("v", v))?;
    dyn_::ccrba(&model.inner, &mut data.inner, q.as_slice(), v.as_slice()).map_err(rust_err)?;
    let h = data.inner.centroidal_momentum;
    Ok(out_vector(
        py,
        &[
            h.linear.x,
            h.linear.y,
            h.linear.z,
            h.angular.x,
            h.angular.y,
            h.angular.z,
        ],
    ))
}

/// The neutral configuration (nq): zero joint angles, identity quaternions.
#[pyfunction]
fn neutral<'py>(py: Python<'py>, model: PyRef<'py, PyModel>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut q = vec![0.0; model.inner.nq];
    dyn_::neutral(&model.inner, &mut q).map_err(rust_err)?;
    Ok(out_vector(py, &q))
}

/// `q ⊕ v` (nq): the configuration reached from `q` (nq,) with velocity `v` (nv,) for one second.
#[pyfunction]
fn integrate<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, v) = (q_in(&model, q)?, v_in(&model, v, "v")?);
    let mut out = vec![0.0; model.inner.nq];
    dyn_::integrate(&model.inner, q.as_slice(), v.as_slice(), &mut out).map_err(rust_err)?;
    Ok(out_vector(py, &out))
}

/// `q1 ⊖ q0` (nv): the velocity that takes `q0` to `q1` in one second.
#[pyfunction]
fn difference<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    q0: &Bound<'py, PyAny>,
    q1: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q0, q1) = (
        vector(q0, "q0", model.inner.nq)?,
        vector(q1, "q1", model.inner.nq)?,
    );
    let mut out = vec![0.0; model.inner.nv];
    dyn_::difference(&model.inner, q0.as_slice(), q1.as_slice(), &mut out).map_err(rust_err)?;
    Ok(out_vector(py, &out))
}

static RNG: Mutex<Option<mrqp_test_support::SplitMix64>> = Mutex::new(None);

/// Seeds the generator of `randomConfiguration` (Pinocchio's `seed`).
#[pyfunction]
fn seed(seed: u64) {
    if let Ok(mut g) = RNG.lock() {
        *g = Some(mrqp_test_support::SplitMix64::new(seed));
    }
}

/// A random configuration (nq): joints uniform within their limits (`[-π, π]` where unbounded, free-flyer
/// translation in `[-1, 1]` m), rotations uniform on SO(3). Seeded by `seed(n)` (default seed 0).
#[pyfunction]
#[pyo3(name = "randomConfiguration")]
fn random_configuration<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut q = vec![0.0; model.inner.nq];
    let mut g = RNG
        .lock()
        .map_err(|_| PyValueError::new_err("the random generator is unusable after a panic; call seed()"))?;
    let rng = g.get_or_insert_with(|| mrqp_test_support::SplitMix64::new(0));
    dyn_::random_configuration(&model.inner, &mut || rng.uniform(), &mut q).map_err(rust_err)?;
    Ok(out_vector(py, &q))
}

/// Times `n` calls of the Rust RNEA on these inputs inside Rust (no Python in the loop): seconds per call.
/// The benchmark's baseline for the Python call overhead.
#[pyfunction]
#[pyo3(name = "_time_rnea")]
fn time_rnea<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
    n: usize,
) -> PyResult<f64> {
    let (q, v, a) = state_qvv(&model, &data, q, ("v", v), ("a", a))?;
    let (q, v, a) = (q.as_slice(), v.as_slice(), a.as_slice());
    let m = model.inner.clone();
    let d = &mut data.inner;
    py.detach(|| {
        let start = std::time::Instant::now();
        for _ in 0..n.max(1) {
            dyn_::rnea(&m, d, std::hint::black_box(q), v, a)?;
        }
        Ok::<f64, dyn_::DynamicsError>(start.elapsed().as_secs_f64() / n.max(1) as f64)
    })
    .map_err(rust_err)
}

/// The parts of a `rnea` call, for the overhead benchmark (`tools/bench_overhead.py`): `stage` 0 parses the
/// arguments only (the model, the data borrowed mutably, three objects); 1 also checks that `data` is
/// `model`'s and reads `q`, `v`, `a` as `rnea` reads them; 2 reads them through numpy's borrow-checked
/// view instead (`PyReadonlyArray1`, no copy); 3 through a copy (`to_vec`, no borrow); 4 is stage 1 and the
/// output array (nv, a copy of `data.tau`) without the dynamics; 5 is `rnea` itself; 6 is stage 1 and a
/// release and retake of the GIL (`Python::detach` of nothing). Returns `None`, or the output array.
#[pyfunction]
#[pyo3(name = "_probe_rnea")]
#[allow(clippy::too_many_arguments)]
fn probe_rnea<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    mut data: PyRefMut<'py, PyData>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
    stage: u8,
) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
    use numpy::{PyArrayMethods, PyReadonlyArray1};
    let n = |x: usize| x;
    match stage {
        0 => Ok(None),
        1 => {
            let (q, v, a) = state_qvv(&model, &data, q, ("v", v), ("a", a))?;
            std::hint::black_box((q.as_slice(), v.as_slice(), a.as_slice()));
            Ok(None)
        }
        2 => {
            same(&model, &data)?;
            let r = |x: &Bound<'py, PyAny>| x.extract::<PyReadonlyArray1<'py, f64>>();
            let (q, v, a) = (r(q)?, r(v)?, r(a)?);
            std::hint::black_box((q.as_slice()?, v.as_slice()?, a.as_slice()?));
            Ok(None)
        }
        3 => {
            same(&model, &data)?;
            let r = |x: &Bound<'py, PyAny>| -> PyResult<Vec<f64>> {
                let arr = x.cast::<PyArray1<f64>>()?;
                arr.to_vec().map_err(|e| PyValueError::new_err(e.to_string()))
            };
            std::hint::black_box((r(q)?, r(v)?, r(a)?));
            Ok(None)
        }
        4 => {
            let (q, v, a) = state_qvv(&model, &data, q, ("v", v), ("a", a))?;
            std::hint::black_box((q.as_slice(), v.as_slice(), a.as_slice()));
            Ok(Some(out_vector(py, &data.inner.tau[..n(model.inner.nv)])))
        }
        6 => {
            let (q, v, a) = state_qvv(&model, &data, q, ("v", v), ("a", a))?;
            let (q, v, a) = (q.as_slice(), v.as_slice(), a.as_slice());
            py.detach(|| std::hint::black_box((q, v, a)));
            Ok(None)
        }
        _ => {
            let (q, v, a) = state_qvv(&model, &data, q, ("v", v), ("a", a))?;
            dyn_::rnea(
                &model.inner,
                &mut data.inner,
                q.as_slice(),
                v.as_slice(),
                a.as_slice(),
            )
            .map_err(rust_err)?;
            Ok(Some(out_vector(py, &data.inner.tau)))
        }
    }
}

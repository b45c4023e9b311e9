//! Motion capture from Python: `read_take(path)` reads any take `mrqp_mocap::read_take` detects (MVNX v3/v4,
//! MVN's BVH export, a generic BVH humanoid) into a `Take` whose arrays are in MVN's world (Z up, m, s;
//! quaternions `[qx, qy, qz, qw]`, rotation world <- segment); `retarget(take, ...)` gives the generated
//! human's `t, q, v, a` (T x nq, T x nv) and the model they refer to.

use std::path::PathBuf;
use std::sync::Arc;

use mrqp_mocap::retarget::{OutputRate, RetargetOptions, Retargeter, params_for_subject};
use mrqp_mocap::{Clip, ClipInfo, MocapError, MvnAngleSequence, SkeletonOptions, TakeOptions, UpAxis};
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::dynamics::PyModel;
use crate::errors::{io_err, rust_err};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTake>()?;
    m.add_class::<PyRetargeted>()?;
    m.add_function(wrap_pyfunction!(read_take, m)?)?;
    m.add_function(wrap_pyfunction!(retarget, m)?)?;
    m.add_function(wrap_pyfunction!(convention_bvh, m)?)?;
    Ok(())
}

/// A motion-capture error: an unreadable file as `OSError` (`FileNotFoundError` when missing), anything else
/// as `MrqpError`; the message is the Rust one (file, line, frame).
pub(crate) fn mocap_err(e: MocapError) -> PyErr {
    match &e {
        MocapError::Io { source, .. } => io_err(source.kind(), e.to_string()),
        _ => rust_err(e),
    }
}

/// A recording read into MVN's 23 segments (`mrqp.read_take(path)`), in MVN's world: right-handed, Z up,
/// SI units. Every array is a new float64 array; `T` is the number of normal frames (special frames such
/// as the T-pose are not included).
#[pyclass(name = "Take", module = "mrqp", frozen)]
pub(crate) struct PyTake {
    clip: Arc<Clip>,
    path: PathBuf,
}

fn shape_err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("internal shape error: {e}"))
}

impl PyTake {
    /// `(T, S, 3)` from a per-frame, per-segment triple.
    fn per_segment<'py>(
        &self,
        py: Python<'py>,
        width: usize,
        f: impl Fn(&mrqp_mocap::Frame, usize) -> [f64; 4],
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let t = self.clip.frames.len();
        let s = self.clip.subject().segments.len();
        let mut data = Vec::with_capacity(t * s * width);
        for fr in &self.clip.frames {
            for k in 0..s {
                data.extend_from_slice(&f(fr, k)[..width]);
            }
        }
        Ok(Array3::from_shape_vec((t, s, width), data)
            .map_err(shape_err)?
            .into_pyarray(py))
    }
}

#[pymethods]
impl PyTake {
    /// The file the take was read from.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }
    /// The format as detected from the content: `"MVNX v4"`, `"MVNX v3"`, `"BVH (MVN skeleton)"`, ...
    #[getter]
    fn format(&self) -> String {
        ClipInfo::of_clip(&self.path, &self.clip).format
    }
    /// The subject's label in the file.
    #[getter]
    fn subject(&self) -> String {
        self.clip.subject().label.clone()
    }
    /// The frame rate (Hz).
    #[getter]
    fn frame_rate(&self) -> f64 {
        self.clip.frame_rate()
    }
    /// The number of normal frames `T`.
    #[getter]
    fn n_frames(&self) -> usize {
        self.clip.frames.len()
    }
    fn __len__(&self) -> usize {
        self.clip.frames.len()
    }
    /// MVN's configuration of the recording (`"FullBody"`, `"UpperBody"`, ...) when the file names it.
    #[getter]
    fn configuration(&self) -> Option<String> {
        self.clip.subject().configuration.clone()
    }
    /// The special frames the file has (`"identity"`, `"tpose"`, `"npose"`, ...).
    #[getter]
    fn special_frames(&self) -> Vec<String> {
        let h = &self.clip.header;
        h.special_frames
            .iter()
            .map(|f| f.kind.as_str().to_string())
            .collect()
    }
    /// Time of each frame (T,; s), from the file's time stamps (MVNX `time`, ms; BVH frame time).
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let t: Array1<f64> = self.clip.frames.iter().map(|f| f.time_s()).collect();
        t.into_pyarray(py)
    }
    /// The segment labels (S = 23, MVN order: `Pelvis`, `L5`, ..., `LeftToe`).
    #[getter]
    fn segment_names(&self) -> Vec<String> {
        let s = self.clip.subject();
        s.segments.iter().map(|x| x.label.clone()).collect()
    }
    /// The joint labels (22, file order: `jL5S1`, ..., `jLeftBallFoot`), the rows of `joint_angles()`.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        let s = self.clip.subject();
        s.joints.iter().map(|x| x.label.clone()).collect()
    }
    /// Segment origins (T, S, 3; m, world).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        self.per_segment(py, 3, |f, s| {
            let p = f.position[s];
            [p.x, p.y, p.z, 0.0]
        })
    }
    /// Segment orientations (T, S, 4): unit quaternions `[qx, qy, qz, qw]` (Pinocchio's order; MVN writes
    /// `w x y z`), rotation world <- segment. In the identity pose every segment's x points forward, y left,
    /// z up.
    #[getter]
    fn orientations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        self.per_segment(py, 4, |f, s| {
            let q = f.orientation[s];
            [q.x, q.y, q.z, q.w]
        })
    }
    /// The whole-body centre of mass the file records (T, 3; m, world), or `None` when it has none.
    #[getter]
    fn center_of_mass<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let frames = &self.clip.frames;
        if frames.is_empty() || frames.iter().any(|f| f.center_of_mass.is_none()) {
            return Ok(None);
        }
        let data: Vec<f64> = frames
            .iter()
            .flat_map(|f| {
                let c = f.center_of_mass.unwrap_or_default();
                [c.x, c.y, c.z]
            })
            .collect();
        Ok(Some(
            Array2::from_shape_vec((frames.len(), 3), data)
                .map_err(shape_err)?
                .into_pyarray(py),
        ))
    }
    /// MVN's joint angles (T, 22, 3; degrees) computed from the segment orientations as MVN defines
    /// `jointAngle` (`sequence="zxy"`, the default) or `jointAngleXZY` (`"xzy"`): per joint (x, y, z) in
    /// ISB axes with MVN's signs (flexion, abduction, internal rotation positive on both sides); rows in
    /// `joint_names` order. The same numbers as `cargo xtask mocap angles`.
    #[pyo3(signature = (sequence = "zxy"))]
    fn joint_angles<'py>(&self, py: Python<'py>, sequence: &str) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let seq = match sequence.to_ascii_lowercase().as_str() {
            "zxy" => MvnAngleSequence::Zxy,
            "xzy" => MvnAngleSequence::Xzy,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "sequence is '{sequence}'; give 'zxy' (MVN's jointAngle) or 'xzy' (jointAngleXZY)"
                )));
            }
        };
        let model = mrqp_mocap::JointAngleModel::new(self.clip.subject(), &self.clip.header.isb_offsets)
            .map_err(mocap_err)?;
        let (t, n) = (self.clip.frames.len(), model.joint_count());
        let mut angles = vec![mrqp_dynamics::spatial::Vec3::ZERO; n];
        let mut data = Vec::with_capacity(t * n * 3);
        for f in &self.clip.frames {
            model
                .compute_into(&f.orientation, seq, &mut angles)
                .map_err(mocap_err)?;
            data.extend(angles.iter().flat_map(|a| [a.x, a.y, a.z]));
        }
        Ok(Array3::from_shape_vec((t, n, 3), data)
            .map_err(shape_err)?
            .into_pyarray(py))
    }
    /// The subject's segment points `{segment: {point: (x, y, z)}}` (m, segment frame), the form
    /// `mrqp.human(..., segment_points=...)` takes.
    #[getter]
    fn segment_points(
        &self,
    ) -> std::collections::BTreeMap<String, std::collections::BTreeMap<String, [f64; 3]>> {
        self.clip
            .subject()
            .segments
            .iter()
            .map(|s| {
                let points = s
                    .points
                    .iter()
                    .map(|p| (p.label.clone(), [p.position.x, p.position.y, p.position.z]))
                    .collect();
                (s.label.clone(), points)
            })
            .collect()
    }
    fn __repr__(&self) -> String {
        format!(
            "Take('{}', {}, subject '{}', {} frames at {} Hz)",
            self.path.display(),
            self.format(),
            self.clip.subject().label,
            self.clip.frames.len(),
            self.clip.frame_rate()
        )
    }
}

fn up_axis(s: &str) -> PyResult<UpAxis> {
    match s.to_ascii_lowercase().as_str() {
        "y" => Ok(UpAxis::Y),
        "z" => Ok(UpAxis::Z),
        _ => Err(PyValueError::new_err(format!(
            "up_axis is '{s}'; give 'y' or 'z' (or None to detect it from the rest pose)"
        ))),
    }
}

/// Reads a motion-capture take: MVNX (v3, v4), MVN's BVH export or a generic BVH humanoid (CMU, Mixamo,
/// ...), the format read from the content. For a generic BVH, `up_axis` (`"y"` or `"z"`) and `length_unit_m`
/// (m per file unit, e.g. 0.01 for cm) override what the skeleton map detects from the rest pose.
///
/// Raises `FileNotFoundError` / `OSError` for an unreadable file and `mrqp.MrqpError` for a file that is
/// neither format or is malformed, with the Rust message (file, line, frame). The GIL is released while
/// reading.
#[pyfunction]
#[pyo3(signature = (path, up_axis = None, length_unit_m = None))]
fn read_take(
    py: Python<'_>,
    path: PathBuf,
    up_axis: Option<&str>,
    length_unit_m: Option<f64>,
) -> PyResult<PyTake> {
    if let Some(u) = length_unit_m.filter(|u| !(u.is_finite() && *u > 0.0)) {
        return Err(PyValueError::new_err(format!(
            "length_unit_m is {u}; give metres per file unit > 0 (0.01 for centimetres) or None"
        )));
    }
    let opts = TakeOptions {
        skeleton: SkeletonOptions {
            up: up_axis.map(self::up_axis).transpose()?,
            length_unit_m,
        },
    };
    let clip = py
        .detach(|| mrqp_mocap::read_take(&path, &opts).map_err(Box::new))
        .map_err(|e| mocap_err(*e))?;
    Ok(PyTake {
        clip: Arc::new(clip),
        path,
    })
}

/// A take retargeted onto the generated human (`mrqp.retarget(take, ...)`): `t` (T,; s), `q` (T, nq), `v`,
/// `a` (T, nv) in Pinocchio's conventions for `model` (free flyer `[x, y, z, qx, qy, qz, qw]` on the pelvis,
/// its velocity `[v; w]` in the pelvis frame; nq = 73, nv = 72), and that model's URDF text.
#[pyclass(name = "Retargeted", module = "mrqp", frozen)]
pub(crate) struct PyRetargeted {
    /// Sample times (T,; s).
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// Configurations (T, nq).
    #[pyo3(get)]
    q: Py<PyArray2<f64>>,
    /// Velocities (T, nv).
    #[pyo3(get)]
    v: Py<PyArray2<f64>>,
    /// Accelerations (T, nv), the time derivative of `v`.
    #[pyo3(get)]
    a: Py<PyArray2<f64>>,
    /// The human model `q`, `v`, `a` refer to.
    #[pyo3(get)]
    model: Py<PyModel>,
    /// The model's URDF text (load it in Pinocchio with `buildModelFromXML(urdf, JointModelFreeFlyer())`).
    #[pyo3(get)]
    urdf: String,
    /// Names of the `q` columns (`root_x`, ..., `root_qw`, then `<joint>_rot<axis>`).
    #[pyo3(get)]
    q_names: Vec<String>,
    /// Names of the `v` and `a` columns.
    #[pyo3(get)]
    v_names: Vec<String>,
    /// Largest distance (m) between a segment origin of the take and the model's at the same frame: zero
    /// up to the file's rounding when the model has the subject's geometry (`fit_subject=True`).
    #[pyo3(get)]
    max_segment_residual_m: f64,
}

#[pymethods]
impl PyRetargeted {
    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len().unwrap_or(0)
    }
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Retargeted({} samples, nq = {}, nv = {}, segment residual {:.3e} m)",
            self.__len__(py),
            self.q_names.len(),
            self.v_names.len(),
            self.max_segment_residual_m
        )
    }
}

fn rows<'py>(py: Python<'py>, n: usize, width: usize, data: Vec<f64>) -> PyResult<Py<PyArray2<f64>>> {
    Ok(Array2::from_shape_vec((n, width), data)
        .map_err(shape_err)?
        .into_pyarray(py)
        .unbind())
}

/// Retargets `take` onto the generated human: `rate_hz` resamples at `t0 + i / rate_hz` (quintic
/// interpolation, consistent `v` and `a`; `None`: the take's own frames). The human is `height_m` tall (m;
/// `None`: the subject's stature from its segment points), `mass_kg` (kg), `sex` `"male"` or `"female"`;
/// with `fit_subject=True` (default) the model has the subject's segment points, so segment positions are
/// reproduced too, else it is the generic model of `mrqp.human(height_m, mass_kg, sex)` (what `cargo xtask
/// mocap retarget` uses). The GIL is released while retargeting.
#[pyfunction]
#[pyo3(signature = (take, rate_hz = None, height_m = None, mass_kg = 70.0, sex = "male", fit_subject = true))]
fn retarget(
    py: Python<'_>,
    take: &PyTake,
    rate_hz: Option<f64>,
    height_m: Option<f64>,
    mass_kg: f64,
    sex: &str,
    fit_subject: bool,
) -> PyResult<PyRetargeted> {
    let sex = crate::human::sex(sex)?;
    let rate = match rate_hz {
        None => OutputRate::Native,
        Some(r) if r.is_finite() && r > 0.0 && r <= 10_000.0 => OutputRate::Hz(r),
        Some(r) => {
            return Err(PyValueError::new_err(format!(
                "rate_hz is {r}; give a rate in (0, 10000] Hz or None for the take's frames"
            )));
        }
    };
    let subject = take.clip.subject();
    let params = if fit_subject {
        params_for_subject(subject, height_m, mass_kg, sex).map_err(mocap_err)?
    } else {
        let h = height_m.ok_or_else(|| {
            PyValueError::new_err("fit_subject=False needs height_m (the generic model's stature, m)")
        })?;
        mrqp_human::HumanParams::new(h, mass_kg, sex)
    };
    let human = mrqp_human::build_human(&params).map_err(rust_err)?;
    let (model, urdf) = crate::human::model_and_urdf(&human)?;
    let clip = take.clip.clone();
    let (traj, rt_names) = py
        .detach(|| {
            let rt = Retargeter::new(&human, clip.subject(), RetargetOptions::default())?;
            let traj = rt.trajectory(clip.frames.iter().map(Ok), rate)?;
            Ok::<_, MocapError>((traj, rt.model().names.clone()))
        })
        .map_err(mocap_err)?;
    // The retargeter's model is compiled from the generator's spec; `model` from its URDF text (Pinocchio's
    // order). Columns are moved by joint name from the first to the second.
    let m = &model.inner;
    if (m.nq, m.nv, m.njoints) != (traj.nq, traj.nv, rt_names.len()) || m.nq != m.njoints + 5 {
        return Err(PyValueError::new_err(format!(
            "internal: the URDF model (nq {}, nv {}) is not laid out as the retargeted one (nq {}, nv {})",
            m.nq, m.nv, traj.nq, traj.nv
        )));
    }
    let mut q_cols = vec![0usize; m.nq];
    let mut v_cols = vec![0usize; m.nv];
    (0..7).for_each(|i| q_cols[i] = i);
    (0..6).for_each(|i| v_cols[i] = i);
    for j in 2..m.njoints {
        let k = rt_names
            .iter()
            .skip(2)
            .position(|n| *n == m.names[j])
            .map(|k| k + 2)
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "internal: joint '{}' not in the retargeted model",
                    m.names[j]
                ))
            })?;
        q_cols[m.idx_q[j]] = 7 + k - 2;
        v_cols[m.idx_v[j]] = 6 + k - 2;
    }
    let permute = |x: &[f64], width: usize, cols: &[usize]| -> Vec<f64> {
        x.chunks_exact(width)
            .flat_map(|r| cols.iter().map(move |&c| r[c]))
            .collect()
    };
    let n = traj.len();
    let q_names = {
        let mut names: Vec<String> = mrqp_mocap::retarget::ROOT_Q_NAMES
            .iter()
            .map(|s| s.to_string())
            .collect();
        names.extend(m.names.iter().skip(2).cloned());
        names
    };
    let v_names = {
        let mut names: Vec<String> = mrqp_mocap::retarget::ROOT_V_NAMES
            .iter()
            .map(|s| s.to_string())
            .collect();
        names.extend(m.names.iter().skip(2).cloned());
        names
    };
    Ok(PyRetargeted {
        t: Array1::from(traj.times.clone()).into_pyarray(py).unbind(),
        q: rows(py, n, m.nq, permute(&traj.q, traj.nq, &q_cols))?,
        v: rows(py, n, m.nv, permute(&traj.v, traj.nv, &v_cols))?,
        a: rows(py, n, m.nv, permute(&traj.a, traj.nv, &v_cols))?,
        model: Py::new(py, model)?,
        urdf,
        q_names,
        v_names,
        max_segment_residual_m: traj.stats.max_segment_residual_m,
    })
}

/// `take` (MVN's 23 segments) as the text of a BVH file, returned as bytes (the caller writes them):
/// `"mvn"`, MVN's own BVH export (`mrqp_mocap::bvh::write_bvh_to`, `Yrotation Xrotation Zrotation`, shortest
/// exact numbers), or another skeleton convention (`"cmu"`, `"mixamo"`, `"zup-game"`) with
/// `mrqp_mocap::convention::write_convention_bvh`, the writer of the Rust tests
/// (`crates/mrqp-scenario/tests/conventions.rs`): `length_unit_m` metres per file unit, the arms lowered by
/// `arm_drop_deg` in the rest pose, `stature_m` for the end landmarks. The tests read such a file back.
#[pyfunction]
#[pyo3(name = "_convention_bvh", signature = (take, convention, length_unit_m, stature_m = 1.75, arm_drop_deg = 0.0))]
fn convention_bvh<'py>(
    py: Python<'py>,
    take: PyRef<'_, PyTake>,
    convention: &str,
    length_unit_m: f64,
    stature_m: f64,
    arm_drop_deg: f64,
) -> PyResult<Bound<'py, PyBytes>> {
    use mrqp_mocap::convention::{BvhConvention, ConventionOptions};
    let clip = take.clip.clone();
    let bytes = if convention == "mvn" {
        let opts = mrqp_mocap::bvh::BvhWriteOptions {
            length_unit_m,
            ..Default::default()
        };
        py.detach(|| mrqp_mocap::bvh::write_bvh_to(Vec::new(), &clip, &opts).map_err(Box::new))
            .map_err(|e| mocap_err(*e))?
    } else {
        let convention = match convention {
            "cmu" => BvhConvention::Cmu,
            "mixamo" => BvhConvention::Mixamo,
            "zup-game" => BvhConvention::ZUpGame,
            other => {
                return Err(PyValueError::new_err(format!(
                    "convention '{other}': give 'mvn', 'cmu', 'mixamo' or 'zup-game'"
                )));
            }
        };
        let opts = ConventionOptions {
            convention,
            length_unit_m,
            arm_drop_deg,
            stature_m,
        };
        py.detach(|| mrqp_mocap::convention::write_convention_bvh(Vec::new(), &clip, &opts).map_err(Box::new))
            .map_err(|e| mocap_err(*e))?
    };
    Ok(PyBytes::new(py, &bytes))
}

//! The controller from Python: `Controller.from_scenario(path, **overrides)` builds, with the scenario
//! crate's own system builder (`mrqp_scenario::run::controller_builder`), the controller `mrqp scenario`
//! runs for that file (robot, human and pole, their contacts and tasks, the file's weights and gains), and
//! `step(states)` runs one tick of it on numpy states.
//!
//! **Arrays.** Inputs are C-contiguous float64 arrays read in place (a strided view is copied once, ADR
//! 0016). Outputs are written into arrays allocated once with the controller and overwritten by every
//! step (`Step` holds references to them): a step allocates no array, and the Rust step itself allocates
//! nothing. Keep a result past the next step with `.copy()`.
//!
//! **Task targets** are set through the typed handles the builder returned (`ComTaskId`,
//! `PostureTaskId`, `FramePoseTaskId`, `MirroredHandTaskId`, `ContactId`): a setter takes only its own
//! handle type, so a target cannot go to a task of another kind or be lost to a misspelt name.

use std::sync::Arc;

use mrqp::{
    ComTask, ContactId, Controller, EntityInput, FramePoseTask, FrameTarget, MirroredHandTask, PostureTask,
    StepOutput, TaskId,
};
use mrqp_dynamics::spatial::{Mat3, Motion, Quat, Se3, Vec3};
use mrqp_dynamics::{Data, Model};
use mrqp_mocap::retarget::{RetargetOptions, Retargeter, Sample};
use mrqp_scenario::run::{HUMAN_PALMS, controller_builder, load_models};
use mrqp_scenario::spec::ScenarioSpec;
use mrqp_scenario::synth::SynthLayout;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::arrays::{Vector, vector, vector_named};
use crate::dynamics::{PyModel, PySe3};
use crate::errors::{io_err, rust_err};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    m.add_class::<PyStep>()?;
    m.add_class::<PyComTaskId>()?;
    m.add_class::<PyPostureTaskId>()?;
    m.add_class::<PyFramePoseTaskId>()?;
    m.add_class::<PyMirroredHandTaskId>()?;
    m.add_class::<PyContactId>()?;
    Ok(())
}

macro_rules! handle {
    ($py:ident, $name:literal, $inner:ty, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(name = $name, module = "mrqp", frozen, from_py_object)]
        #[derive(Clone)]
        pub(crate) struct $py {
            id: $inner,
            /// The task's or contact's name (for display only: the handle, not the name, selects it).
            name: Arc<str>,
        }
        #[pymethods]
        impl $py {
            /// The task's or contact's name (for display; the handle itself selects it).
            #[getter]
            fn name(&self) -> &str {
                &self.name
            }
            fn __repr__(&self) -> String {
                format!("{}('{}')", $name, self.name)
            }
        }
    };
}

handle!(
    PyComTaskId,
    "ComTaskId",
    TaskId<ComTask>,
    "A handle of a CoM task (`Controller.set_com_target`)."
);
handle!(
    PyPostureTaskId,
    "PostureTaskId",
    TaskId<PostureTask>,
    "A handle of a posture task (`Controller.set_posture_target`)."
);
handle!(
    PyFramePoseTaskId,
    "FramePoseTaskId",
    TaskId<FramePoseTask>,
    "A handle of a frame pose task (`Controller.set_frame_target`)."
);
handle!(
    PyMirroredHandTaskId,
    "MirroredHandTaskId",
    TaskId<MirroredHandTask>,
    "A handle of a mirrored-hand task (`Controller.set_mirrored_hand_inputs`)."
);
handle!(
    PyContactId,
    "ContactId",
    ContactId,
    "A handle of a contact (`Controller.set_contact_active`)."
);

/// The scenario's handles, as Python objects.
struct Handles {
    robot_com: PyComTaskId,
    robot_hands: [PyMirroredHandTaskId; 2],
    robot_grips: [PyContactId; 2],
    human_posture: Option<PyPostureTaskId>,
    human_palms: Option<[PyFramePoseTaskId; 2]>,
}

/// The result of one `Controller.step`: references to the controller's output arrays (overwritten by the
/// next step) and the solver's figures.
#[pyclass(name = "Step", module = "mrqp", frozen)]
pub(crate) struct PyStep {
    /// Solver status: `"Solved"`, `"AlmostSolved"`, `"PrimalInfeasible"`, `"MaxIterations"`, ...
    #[pyo3(get)]
    status: &'static str,
    /// `True` when the solve failed and the outputs are the fallback command (zero accelerations and
    /// forces, torques `b`).
    #[pyo3(get)]
    fallback: bool,
    /// The QP objective `½ xᵀ H x + gᵀ x` (NaN on fallback).
    #[pyo3(get)]
    objective: f64,
    /// Solver iterations.
    #[pyo3(get)]
    iterations: u32,
    /// Largest constraint violation of the QP solution.
    #[pyo3(get)]
    primal_residual: f64,
    /// Per entity (controller order), its acceleration `q̈` (nv,).
    #[pyo3(get)]
    accelerations: Py<PyTuple>,
    /// Per entity, `τ = M q̈ + b − Σ Jᵀ G λ` (nv,; N·m, N); zero up to the solver's accuracy where unactuated.
    #[pyo3(get)]
    torques: Py<PyTuple>,
    /// The wrench each contact's entity (side A) receives (n_contacts, 6): `[f; n]` in world axes, moment
    /// about the world origin (N, N·m; Pinocchio's WORLD convention). Side B receives the opposite.
    #[pyo3(get)]
    wrenches: Py<PyArray2<f64>>,
    /// Whether each contact was active at this step (n_contacts,).
    #[pyo3(get)]
    contact_active: Py<PyArray1<bool>>,
    /// Stage wall times (7,; µs): first stage, dynamics, rows, assembly, solve, output, total
    /// (`Controller.timing_names`).
    #[pyo3(get)]
    timings_us: Py<PyArray1<f64>>,
}

/// One entity's output arrays.
struct EntityArrays {
    acceleration: Py<PyArray1<f64>>,
    torques: Py<PyArray1<f64>>,
}

/// The multi-robot QP controller of a scenario (`Controller.from_scenario`): JVRC-1 (or the file's robot),
/// the generated human and the pole in one QP per tick of `dt` seconds.
#[pyclass(name = "Controller", module = "mrqp", unsendable)]
pub(crate) struct PyController {
    inner: Controller,
    dt: f64,
    names: Vec<String>,
    models: Vec<Py<PyModel>>,
    initial: Vec<(Vec<f64>, Vec<f64>)>,
    handles: Handles,
    contact_names: Vec<String>,
    task_names: Vec<String>,
    entities: Vec<EntityArrays>,
    wrenches: Py<PyArray2<f64>>,
    contact_active: Py<PyArray1<bool>>,
    timings: Py<PyArray1<f64>>,
    human_model: Option<Arc<Model>>,
}

/// The name a handle keeps for display.
fn handle_name(name: &str) -> Arc<str> {
    Arc::from(name)
}

fn status_name(s: mrqp::SolveStatus) -> &'static str {
    use mrqp::SolveStatus as S;
    match s {
        S::Solved => "Solved",
        S::AlmostSolved => "AlmostSolved",
        S::PrimalInfeasible => "PrimalInfeasible",
        S::DualInfeasible => "DualInfeasible",
        S::MaxIterations => "MaxIterations",
        S::MaxTime => "MaxTime",
        S::NumericalError => "NumericalError",
        S::InvalidInput => "InvalidInput",
    }
}

/// The names of `Step.timings_us`'s entries.
const TIMING_NAMES: [&str; 7] = [
    "first_stage",
    "dynamics",
    "rows",
    "assembly",
    "solve",
    "output",
    "total",
];

/// The run's first configurations of the human (nq) and the pole (7), and the human's palms in the pole
/// frame (m).
struct FirstStates {
    q_human: Vec<f64>,
    q_pole: Vec<f64>,
    grips: [Vec3; 2],
}

/// A `(q, v)` pair of new arrays.
type StatePair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// The first configurations of the run (`mrqp_scenario::run`'s set-up, repeated here because it is not a
/// public function of the scenario crate): the take's first sample placed with its feet midpoint and
/// heading on the layout's human frame, the pole between the palms, world axes.
fn first_configurations(
    m: &mrqp_scenario::run::Models,
    sample: &Sample,
) -> Result<FirstStates, mrqp_scenario::run::ScenarioError> {
    let world_from_href = SynthLayout::default().world_from_human();
    let (r, l) = (
        sample.contact_poses[2].translation,
        sample.contact_poses[3].translation,
    );
    let mid = (r + l) * 0.5;
    let rot = Quat::new(sample.q[3], sample.q[4], sample.q[5], sample.q[6]).to_rotation();
    let yaw = rot.m[1][0].atan2(rot.m[0][0]);
    let align = world_from_href * Se3::new(Mat3::rot_z(yaw), Vec3::new(mid.x, mid.y, 0.0)).inverse();
    let base = Se3::new(rot, Vec3::new(sample.q[0], sample.q[1], sample.q[2]));
    let placed = align * base;
    let quat = Quat::from_rotation(&placed.rotation);
    let mut q = sample.q.clone();
    q[0..3].copy_from_slice(&[placed.translation.x, placed.translation.y, placed.translation.z]);
    q[3..7].copy_from_slice(&[quat.x, quat.y, quat.z, quat.w]);
    let mut data = Data::new(&m.human);
    mrqp_dynamics::forward_kinematics(&m.human, &mut data, &q)?;
    mrqp_dynamics::update_frame_placements(&m.human, &mut data);
    let mut palms = [Se3::IDENTITY; 2];
    for (p, name) in palms.iter_mut().zip(HUMAN_PALMS) {
        let id = m.human.frame_id(name).ok_or_else(|| {
            mrqp_scenario::run::ScenarioError::Setup(format!("the human has no frame {name}"))
        })?;
        *p = mrqp_dynamics::frame_placement(&m.human, &data, id)?;
    }
    let pole0 = Se3::from_translation((palms[0].translation + palms[1].translation) * 0.5);
    let grips = palms.map(|p| pole0.act_inv_point(p.translation));
    let p = pole0.translation;
    Ok(FirstStates {
        q_human: q,
        q_pole: vec![p.x, p.y, p.z, 0.0, 0.0, 0.0, 1.0],
        grips,
    })
}

impl PyController {
    fn build(py: Python<'_>, spec: &ScenarioSpec) -> PyResult<PyController> {
        let opts = crate::scenario::options(spec)?;
        let dt = 1.0 / opts.rate_hz;
        if !(opts.rate_hz.is_finite() && (10.0..=10_000.0).contains(&opts.rate_hz)) {
            return Err(PyValueError::new_err(format!(
                "rate_hz = {} is outside [10, 10000] Hz",
                opts.rate_hz
            )));
        }
        let take = mrqp_mocap::TakeOptions {
            skeleton: opts.mocap_input.skeleton.clone(),
        };
        let built = py.detach(|| {
            let clip = mrqp_mocap::read_take(&opts.mocap, &take).map_err(mocap_err_msg)?;
            let check = mrqp_mocap::check::check_take(&clip, opts.height_m);
            if !check.can_drive() {
                return Err(SetupError::Other(format!(
                    "{}: the take cannot drive a scenario: {check}",
                    opts.mocap.display()
                )));
            }
            let params = mrqp_mocap::retarget::params_for_subject(
                clip.subject(),
                opts.height_m,
                opts.mass_kg,
                opts.sex,
            )
            .map_err(mocap_err_msg)?;
            let human = mrqp_human::build_human(&params)
                .map_err(|e| SetupError::Other(format!("human model: {e}")))?;
            let m = load_models(&opts.robot_urdf, human).map_err(other)?;
            let rt = Retargeter::new(&m.human_model, clip.subject(), RetargetOptions::default())
                .map_err(mocap_err_msg)?;
            let mut spline = rt.spline(clip.frames.iter().map(Ok)).map_err(mocap_err_msg)?;
            let mut sample = Sample::new();
            spline
                .sample_into(spline.start_time(), &mut sample)
                .map_err(mocap_err_msg)?;
            let first = first_configurations(&m, &sample).map_err(other)?;
            Ok((m, first))
        });
        let (m, first) = built.map_err(SetupError::into_py)?;
        let FirstStates {
            q_human: q_human0,
            q_pole: q_pole0,
            grips,
        } = first;
        // The controller holds its QP backend (not `Send`): built with the GIL held.
        let (b, h) =
            controller_builder(&m, opts.method, dt, &q_human0, grips, &opts.tuning).map_err(rust_err)?;
        let c = b.build().map_err(rust_err)?;
        let name_of = |i: usize, what: &str| -> String {
            match what {
                "contact" => c
                    .output()
                    .contacts
                    .get(i)
                    .map(|o| o.name.clone())
                    .unwrap_or_default(),
                _ => c
                    .output()
                    .task_costs
                    .get(i)
                    .map(|o| o.name.clone())
                    .unwrap_or_default(),
            }
        };
        let handles = Handles {
            robot_com: PyComTaskId {
                id: h.robot_com,
                name: handle_name(&name_of(h.robot_com.index(), "task")),
            },
            robot_hands: h.robot_hands.map(|id| PyMirroredHandTaskId {
                id,
                name: handle_name(&name_of(id.index(), "task")),
            }),
            robot_grips: h.robot_grips.map(|id| PyContactId {
                id,
                name: handle_name(&name_of(id.index(), "contact")),
            }),
            human_posture: h.human.map(|t| PyPostureTaskId {
                id: t.posture,
                name: handle_name(&name_of(t.posture.index(), "task")),
            }),
            human_palms: h.human.map(|t| {
                t.palms.map(|id| PyFramePoseTaskId {
                    id,
                    name: handle_name(&name_of(id.index(), "task")),
                })
            }),
        };
        let out = c.output();
        let names: Vec<String> = out.entities.iter().map(|e| e.name.clone()).collect();
        let mut models = Vec::new();
        let mut initial = Vec::new();
        let mut entities = Vec::new();
        let mut human_model = None;
        for (i, e) in out.entities.iter().enumerate() {
            let id = match i {
                0 => h.robot,
                _ if i + 1 == out.entities.len() => h.pole,
                _ => h.human.map(|t| t.entity).unwrap_or(h.pole),
            };
            let model = c.model(id).map_err(rust_err)?.clone();
            let q0 = if i == 0 {
                m.q_robot.clone()
            } else if id == h.pole {
                q_pole0.clone()
            } else {
                human_model = Some(model.clone());
                q_human0.clone()
            };
            initial.push((q0, vec![0.0; model.nv]));
            entities.push(EntityArrays {
                acceleration: PyArray1::zeros(py, e.acceleration.len(), false).unbind(),
                torques: PyArray1::zeros(py, e.torques.len(), false).unbind(),
            });
            models.push(Py::new(py, PyModel { inner: model })?);
        }
        let nc = out.contacts.len();
        Ok(PyController {
            dt,
            names,
            models,
            initial,
            handles,
            contact_names: out.contacts.iter().map(|o| o.name.clone()).collect(),
            task_names: out.task_costs.iter().map(|o| o.name.clone()).collect(),
            entities,
            wrenches: PyArray2::zeros(py, (nc, 6), false).unbind(),
            contact_active: PyArray1::from_vec(py, vec![false; nc]).unbind(),
            timings: PyArray1::zeros(py, TIMING_NAMES.len(), false).unbind(),
            human_model,
            inner: c,
        })
    }

    /// The states as `EntityInput`s (read in place where contiguous).
    fn inputs<'py>(&self, states: &Bound<'py, PyAny>) -> PyResult<Vec<(Vector<'py>, Vector<'py>)>> {
        let n = self.names.len();
        let len = states.len().map_err(|_| {
            PyTypeError::new_err(format!(
                "states must be a sequence of {n} (q, v) pairs of float64 arrays, one per entity ({})",
                self.names.join(", ")
            ))
        })?;
        if len != n {
            return Err(PyValueError::new_err(format!(
                "{len} states given for {n} entities ({}); give one (q, v) pair each",
                self.names.join(", ")
            )));
        }
        let mut out = Vec::with_capacity(n);
        for (i, model) in self.models.iter().enumerate() {
            let pair = states.get_item(i)?;
            let name = &self.names[i];
            let (q, v): (Bound<'py, PyAny>, Bound<'py, PyAny>) = pair.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "states[{i}] ({name}) must be a (q, v) pair of float64 arrays"
                ))
            })?;
            let m = &model.get().inner;
            out.push((
                vector_named(&q, m.nq, || format!("states[{i}] ({name}) q"))?,
                vector_named(&v, m.nv, || format!("states[{i}] ({name}) v"))?,
            ));
        }
        Ok(out)
    }

    /// Copies the Rust step's output into the preallocated arrays and returns the `Step`.
    fn publish(&self, py: Python<'_>, out: &StepOutput) -> PyResult<PyStep> {
        let mut acc = Vec::with_capacity(self.entities.len());
        let mut tau = Vec::with_capacity(self.entities.len());
        for (arrays, e) in self.entities.iter().zip(&out.entities) {
            let a = arrays.acceleration.bind(py);
            a.readwrite().as_slice_mut()?.copy_from_slice(&e.acceleration);
            let t = arrays.torques.bind(py);
            t.readwrite().as_slice_mut()?.copy_from_slice(&e.torques);
            acc.push(a.clone());
            tau.push(t.clone());
        }
        {
            let w = self.wrenches.bind(py);
            let mut w = w.readwrite();
            let w = w.as_slice_mut()?;
            for (row, c) in w.chunks_exact_mut(6).zip(&out.contacts) {
                let (f, n) = (c.wrench_world.linear, c.wrench_world.angular);
                row.copy_from_slice(&[f.x, f.y, f.z, n.x, n.y, n.z]);
            }
            let act = self.contact_active.bind(py);
            let mut act = act.readwrite();
            for (a, c) in act.as_slice_mut()?.iter_mut().zip(&out.contacts) {
                *a = c.active;
            }
            let t = &out.timings;
            let us = |d: std::time::Duration| d.as_secs_f64() * 1e6;
            let tm = self.timings.bind(py);
            tm.readwrite().as_slice_mut()?.copy_from_slice(&[
                us(t.first_stage),
                us(t.dynamics),
                us(t.rows),
                us(t.assembly),
                us(t.solve),
                us(t.output),
                us(t.total),
            ]);
        }
        Ok(PyStep {
            status: status_name(out.status),
            fallback: out.fallback,
            objective: out.objective,
            iterations: out.iterations,
            primal_residual: out.primal_residual,
            accelerations: PyTuple::new(py, acc)?.unbind(),
            torques: PyTuple::new(py, tau)?.unbind(),
            wrenches: self.wrenches.clone_ref(py),
            contact_active: self.contact_active.clone_ref(py),
            timings_us: self.timings.clone_ref(py),
        })
    }
}

/// A set-up error as plain data (to cross the GIL release): an unreadable file's kind and message, or a
/// message.
enum SetupError {
    Io(std::io::ErrorKind, String),
    Other(String),
}

impl SetupError {
    fn into_py(self) -> PyErr {
        match self {
            SetupError::Io(kind, msg) => io_err(kind, msg),
            SetupError::Other(msg) => crate::errors::MrqpError::new_err(msg),
        }
    }
}

fn mocap_err_msg(e: mrqp_mocap::MocapError) -> SetupError {
    match &e {
        mrqp_mocap::MocapError::Io { source, .. } => SetupError::Io(source.kind(), e.to_string()),
        _ => SetupError::Other(crate::errors::message(&e)),
    }
}

fn other(e: impl std::error::Error) -> SetupError {
    SetupError::Other(crate::errors::message(&e))
}

fn vec3(x: &Vector<'_>) -> Vec3 {
    let s = x.as_slice();
    Vec3::new(s[0], s[1], s[2])
}

fn motion(x: &Vector<'_>) -> Motion {
    let s = x.as_slice();
    Motion {
        linear: Vec3::new(s[0], s[1], s[2]),
        angular: Vec3::new(s[3], s[4], s[5]),
    }
}

fn opt3<'py>(x: Option<&Bound<'py, PyAny>>, what: &str) -> PyResult<Vec3> {
    match crate::arrays::opt_vector(x, what, 3)? {
        Some(v) if v.as_slice().len() == 3 => Ok(vec3(&v)),
        Some(v) => Err(PyValueError::new_err(format!(
            "{what} has length {}, expected 3",
            v.as_slice().len()
        ))),
        None => Ok(Vec3::ZERO),
    }
}

fn opt6<'py>(x: Option<&Bound<'py, PyAny>>, what: &str) -> PyResult<Motion> {
    match crate::arrays::opt_vector(x, what, 6)? {
        Some(v) if v.as_slice().len() == 6 => Ok(motion(&v)),
        Some(v) => Err(PyValueError::new_err(format!(
            "{what} has length {}, expected 6",
            v.as_slice().len()
        ))),
        None => Ok(Motion {
            linear: Vec3::ZERO,
            angular: Vec3::ZERO,
        }),
    }
}

#[pymethods]
impl PyController {
    /// The controller `mrqp scenario FILE` runs: `path_or_name` is a scenario file (`.toml`) or a shipped
    /// scenario's name (`"balance-assist"`); `sets` are `--set` assignments (`["human.mass_kg=80"]`; the
    /// Python wrapper `Controller.from_scenario(path, **overrides)` makes them). The take is read and checked
    /// and the human fitted to it as the run does; `initial_states()` are the run's first states.
    #[staticmethod]
    #[pyo3(name = "_from_scenario_file")]
    fn from_scenario_file(py: Python<'_>, path: std::path::PathBuf, sets: Vec<String>) -> PyResult<Self> {
        if !path.is_file() {
            return Err(io_err(
                std::io::ErrorKind::NotFound,
                format!("scenario file {} does not exist", path.display()),
            ));
        }
        let spec = ScenarioSpec::load(&path, &sets).map_err(rust_err)?;
        Self::build(py, &spec)
    }

    /// The control period (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.dt
    }
    /// The entities' names, in the order `step` takes their states (robot, human, pole).
    #[getter]
    fn entity_names(&self) -> Vec<String> {
        self.names.clone()
    }
    /// The entities' models (same order): the ones `mrqp.rnea` etc. take.
    #[getter]
    fn models(&self, py: Python<'_>) -> Vec<Py<PyModel>> {
        self.models.iter().map(|m| m.clone_ref(py)).collect()
    }
    /// The contacts' names, the rows of `Step.wrenches`.
    #[getter]
    fn contact_names(&self) -> Vec<String> {
        self.contact_names.clone()
    }
    /// The tasks' names (builder order).
    #[getter]
    fn task_names(&self) -> Vec<String> {
        self.task_names.clone()
    }
    /// The names of `Step.timings_us`'s entries.
    #[getter]
    fn timing_names(&self) -> Vec<&'static str> {
        TIMING_NAMES.to_vec()
    }
    /// The run's first states, one `(q, v)` pair per entity (new arrays): the robot standing, the human at
    /// the take's first frame placed in the layout, the pole between its palms; zero velocities.
    fn initial_states<'py>(&self, py: Python<'py>) -> Vec<StatePair<'py>> {
        self.initial
            .iter()
            .map(|(q, v)| (PyArray1::from_slice(py, q), PyArray1::from_slice(py, v)))
            .collect()
    }
    /// The robot's CoM task.
    #[getter]
    fn robot_com(&self) -> PyComTaskId {
        self.handles.robot_com.clone()
    }
    /// The robot's mirrored-hand tasks (right, left).
    #[getter]
    fn robot_hands(&self) -> (PyMirroredHandTaskId, PyMirroredHandTaskId) {
        let [r, l] = &self.handles.robot_hands;
        (r.clone(), l.clone())
    }
    /// The robot's grips on the pole (right, left), inactive until the grasp.
    #[getter]
    fn robot_grips(&self) -> (PyContactId, PyContactId) {
        let [r, l] = &self.handles.robot_grips;
        (r.clone(), l.clone())
    }
    /// The human's whole-body posture task (`None` for the hand-target method, which has no human).
    #[getter]
    fn human_posture(&self) -> Option<PyPostureTaskId> {
        self.handles.human_posture.clone()
    }
    /// The human's palm pose tasks (right, left), or `None`.
    #[getter]
    fn human_palms(&self) -> Option<(PyFramePoseTaskId, PyFramePoseTaskId)> {
        self.handles
            .human_palms
            .as_ref()
            .map(|[r, l]| (r.clone(), l.clone()))
    }

    /// One control tick. `states`: one `(q, v)` pair per entity in `entity_names` order (float64 arrays of
    /// the model's nq and nv; read in place when C-contiguous). Returns a `Step` whose arrays are the
    /// controller's output arrays, overwritten by the next step. Raises `TypeError` (dtype, not an array),
    /// `ValueError` (shape, count) or `mrqp.MrqpError` (NaN, a non-unit quaternion) with the Rust message;
    /// a failed solve is not an error (`Step.fallback`).
    fn step(&mut self, py: Python<'_>, states: &Bound<'_, PyAny>) -> PyResult<PyStep> {
        let inputs = self.inputs(states)?;
        let mut states = [EntityInput::new(&[], &[]); mrqp::MAX_STAGE_ENTITIES];
        let n = inputs.len().min(states.len());
        for (s, (q, v)) in states.iter_mut().zip(&inputs) {
            *s = EntityInput::new(q.as_slice(), v.as_slice());
        }
        self.inner.step(&states[..n]).map_err(rust_err)?;
        self.publish(py, self.inner.output())
    }

    /// Times `n` steps on `states` inside Rust (no Python in the loop; the GIL is held, the controller is
    /// not `Send`): seconds per step. The benchmark's baseline for the Python call overhead of `step`.
    #[pyo3(name = "_time_step")]
    fn time_step(&mut self, states: &Bound<'_, PyAny>, n: usize) -> PyResult<f64> {
        let inputs = self.inputs(states)?;
        let states: Vec<EntityInput<'_>> = inputs
            .iter()
            .map(|(q, v)| EntityInput::new(q.as_slice(), v.as_slice()))
            .collect();
        let start = std::time::Instant::now();
        for _ in 0..n.max(1) {
            self.inner.step(std::hint::black_box(&states)).map_err(rust_err)?;
        }
        Ok(start.elapsed().as_secs_f64() / n.max(1) as f64)
    }

    /// The same tick through plain Python lists of floats (`states`: `[(q_list, v_list), ...]`), returning
    /// `(accelerations, torques, wrenches, objective)` as lists: the reference the tests compare `step`
    /// with (no numpy on either side).
    #[pyo3(name = "_step_lists")]
    #[allow(clippy::type_complexity)]
    fn step_lists(
        &mut self,
        states: Vec<(Vec<f64>, Vec<f64>)>,
    ) -> PyResult<(Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<[f64; 6]>, f64)> {
        let inputs: Vec<EntityInput<'_>> = states.iter().map(|(q, v)| EntityInput::new(q, v)).collect();
        let out = self.inner.step(&inputs).map_err(rust_err)?;
        Ok((
            out.entities.iter().map(|e| e.acceleration.clone()).collect(),
            out.entities.iter().map(|e| e.torques.clone()).collect(),
            out.contacts
                .iter()
                .map(|c| {
                    let (f, n) = (c.wrench_world.linear, c.wrench_world.angular);
                    [f.x, f.y, f.z, n.x, n.y, n.z]
                })
                .collect(),
            out.objective,
        ))
    }

    /// Sets a CoM task's target: position `c` (3,; m, world), velocity `dc` (m/s) and acceleration `ddc`
    /// (m/s²; both default zero).
    #[pyo3(signature = (task, c, dc = None, ddc = None))]
    fn set_com_target(
        &mut self,
        task: PyComTaskId,
        c: &Bound<'_, PyAny>,
        dc: Option<&Bound<'_, PyAny>>,
        ddc: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let (c, dc, ddc) = (opt3(Some(c), "c")?, opt3(dc, "dc")?, opt3(ddc, "ddc")?);
        self.inner
            .task_mut(task.id)
            .map_err(rust_err)?
            .set_target(c, dc, ddc)
            .map_err(rust_err)
    }

    /// Sets a posture task's target configuration `q` (the entity's nq,) and its reference velocity `v`
    /// and acceleration `a` (nv,; default zero).
    #[pyo3(signature = (task, q, v = None, a = None))]
    fn set_posture_target(
        &mut self,
        task: PyPostureTaskId,
        q: &Bound<'_, PyAny>,
        v: Option<&Bound<'_, PyAny>>,
        a: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let model = self.human_model.clone().ok_or_else(|| {
            PyValueError::new_err("this controller has no human entity (the hand-target method)")
        })?;
        let q = vector(q, "q", model.nq)?;
        let zeros = vec![0.0; model.nv];
        let v = crate::arrays::opt_vector(v, "v", model.nv)?;
        let a = crate::arrays::opt_vector(a, "a", model.nv)?;
        let t = self.inner.task_mut(task.id).map_err(rust_err)?;
        t.set_target(&model, q.as_slice()).map_err(rust_err)?;
        t.set_reference(
            v.as_ref().map_or(&zeros[..], Vector::as_slice),
            a.as_ref().map_or(&zeros[..], Vector::as_slice),
        )
        .map_err(rust_err)
    }

    /// Sets a frame pose task's target: `placement` (an `SE3`, world <- frame), reference velocity and
    /// acceleration `[linear; angular]` (6,; m/s, rad/s and m/s², rad/s²; world axes at the frame, default
    /// zero).
    #[pyo3(signature = (task, placement, velocity = None, acceleration = None))]
    fn set_frame_target(
        &mut self,
        task: PyFramePoseTaskId,
        placement: PyRef<'_, PySe3>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let target = FrameTarget {
            placement: placement.0,
            velocity: opt6(velocity, "velocity")?,
            acceleration: opt6(acceleration, "acceleration")?,
        };
        self.inner
            .task_mut(task.id)
            .map_err(rust_err)?
            .set_target(target)
            .map_err(rust_err)
    }

    /// Sets a mirrored-hand task's inputs: the robot's reference frame in the world and the human's hand in
    /// the human's reference frame (both `SE3`).
    fn set_mirrored_hand_inputs(
        &mut self,
        task: PyMirroredHandTaskId,
        world_from_robot_ref: PyRef<'_, PySe3>,
        human_ref_from_hand: PyRef<'_, PySe3>,
    ) -> PyResult<()> {
        self.inner
            .task_mut(task.id)
            .map_err(rust_err)?
            .set_inputs(world_from_robot_ref.0, human_ref_from_hand.0)
            .map_err(rust_err)
    }

    /// Makes (`True`) or breaks (`False`) a contact; its anchor is where its frames are at the next step.
    fn set_contact_active(&mut self, contact: PyContactId, active: bool) -> PyResult<()> {
        self.inner
            .set_contact_active(contact.id, active)
            .map_err(rust_err)
    }

    /// Whether a contact is active.
    fn contact_active(&self, contact: PyContactId) -> PyResult<bool> {
        self.inner.contact_active(contact.id).map_err(rust_err)
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller({} at {} Hz, {} contacts, {} tasks)",
            self.names.join(" + "),
            1.0 / self.dt,
            self.contact_names.len(),
            self.task_names.len()
        )
    }
}

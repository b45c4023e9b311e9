//! The controller from Python: `Controller.from_scenario(path, **overrides)` builds, with the scenario
//! crate's own system builder (`mrqp_scenario::run::controller_builder`) and first states
//! (`mrqp_scenario::run::initial_states`), the controller `mrqp scenario` runs for that file (robot, human
//! and pole, their contacts and tasks, the file's weights and gains); `mrqp.ControllerBuilder`
//! (`crate::builder`) builds one from Python calls. `step(states)` runs one tick on numpy states.
//!
//! **Arrays and the GIL.** The states (float64 arrays, ADR 0016) are copied into buffers allocated once
//! with the controller, then the step runs without the GIL: other Python threads run meanwhile and cannot
//! change what the step reads. Outputs are written into arrays allocated once with the controller and
//! overwritten by every step (`Step` holds references to them): a step allocates no array, and the Rust
//! step itself allocates nothing. Keep a result past the next step with `.copy()`.
//!
//! **Task targets** are set through the typed handles the builder returned (`ComTaskId`,
//! `PostureTaskId`, `FramePoseTaskId`, `MirroredHandTaskId`, `ContactId`): a setter takes only its own
//! handle type, so a target cannot go to a task of another kind or be lost to a misspelt name.

use std::sync::Arc;

use mrqp::{
    ComTask, ContactId, Controller, EntityInput, FramePoseTask, FrameTarget, MirroredHandTask, PostureTask,
    StepOutput, Task, TaskAccess, TaskId,
};
use mrqp_dynamics::spatial::{Motion, Vec3};
use mrqp_mocap::retarget::{RetargetOptions, Retargeter, Sample};
use mrqp_scenario::run::{InitialStates, controller_builder, initial_states, load_models};
use mrqp_scenario::spec::ScenarioSpec;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::arrays::{Vector, vector, vector_named};
use crate::dynamics::{PyModel, PySe3};
use crate::errors::{io_err, rust_err};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    m.add_class::<crate::builder::PyControllerBuilder>()?;
    m.add_function(wrap_pyfunction!(crate::builder::standing_jvrc1_in_rust, m)?)?;
    m.add_class::<PyStep>()?;
    m.add_class::<PyComTaskId>()?;
    m.add_class::<PyPostureTaskId>()?;
    m.add_class::<PyFramePoseTaskId>()?;
    m.add_class::<PyMirroredHandTaskId>()?;
    m.add_class::<PyContactId>()?;
    m.add_class::<PyEntityId>()?;
    m.add_class::<PyForceRegularisationTaskId>()?;
    m.add_class::<PyFramePositionTaskId>()?;
    m.add_class::<PyFrameOrientationTaskId>()?;
    m.add_class::<PyRelativePoseTaskId>()?;
    m.add_class::<PyMomentumTaskId>()?;
    m.add_class::<PyJointTorqueTaskId>()?;
    m.add_class::<PyComDamperId>()?;
    m.add_class::<PyGeometryId>()?;
    m.add_class::<PyCollisionPairId>()?;
    m.add_class::<crate::builder::PyGeometry>()?;
    Ok(())
}

macro_rules! handle {
    ($py:ident, $name:literal, $inner:ty, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(name = $name, module = "mrqp", frozen, from_py_object)]
        #[derive(Clone)]
        pub(crate) struct $py {
            pub(crate) id: $inner,
            /// The task's or contact's name (for display only: the handle, not the name, selects it).
            pub(crate) name: Arc<str>,
            /// The entity it acts on (a contact: its side A; a collision pair: geometry `a`'s), `None` for
            /// the force regularisations.
            pub(crate) entity: Option<mrqp::EntityId>,
        }
        #[pymethods]
        impl $py {
            /// The task's or contact's name (for display; the handle itself selects it).
            #[getter]
            fn name(&self) -> &str {
                &self.name
            }
            /// Its index in its builder's order (for a contact, its row of `Step.wrenches`).
            #[getter]
            fn index(&self) -> usize {
                self.id.index()
            }
            /// The index of the entity it acts on (a contact: the entity carrying it) in its builder's
            /// order (`Controller.entity_names` for the main controller's handles); 0 for the force
            /// regularisations, which act on every contact.
            #[getter]
            fn entity(&self) -> usize {
                self.entity.map_or(0, |e| e.index())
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
    PyEntityId,
    "EntityId",
    mrqp::EntityId,
    "A handle of an entity (`ControllerBuilder.add_robot`, `add_object`): what contacts and tasks act on."
);
handle!(
    PyForceRegularisationTaskId,
    "ForceRegularisationTaskId",
    TaskId<mrqp::ForceRegularisationTask>,
    "A handle of the contact-force regularisation `w ‖λ‖²` (`ControllerBuilder.add_force_regularisation`)."
);
handle!(
    PyFramePositionTaskId,
    "FramePositionTaskId",
    TaskId<mrqp::FramePositionTask>,
    "A handle of a frame position task (`ControllerBuilder.add_frame_position_task`)."
);
handle!(
    PyFrameOrientationTaskId,
    "FrameOrientationTaskId",
    TaskId<mrqp::FrameOrientationTask>,
    "A handle of a frame orientation task (`ControllerBuilder.add_frame_orientation_task`)."
);
handle!(
    PyRelativePoseTaskId,
    "RelativePoseTaskId",
    TaskId<mrqp::RelativePoseTask>,
    "A handle of a relative pose task (`ControllerBuilder.add_relative_pose_task`)."
);
handle!(
    PyMomentumTaskId,
    "MomentumTaskId",
    TaskId<mrqp::MomentumTask>,
    "A handle of a centroidal momentum task (`ControllerBuilder.add_momentum_task`)."
);
handle!(
    PyJointTorqueTaskId,
    "JointTorqueTaskId",
    TaskId<mrqp::HumanTorqueTask>,
    "A handle of a joint-torque task (`ControllerBuilder.add_joint_torque_task`)."
);
handle!(
    PyComDamperId,
    "ComDamperId",
    mrqp::ComDamperId,
    "A handle of a CoM bound damper (`Controller.com_bound_distances`)."
);
handle!(
    PyGeometryId,
    "GeometryId",
    mrqp::GeometryId,
    "A handle of a collision geometry (`ControllerBuilder.add_collision_avoidance`)."
);
handle!(
    PyCollisionPairId,
    "CollisionPairId",
    mrqp::CollisionPairId,
    "A handle of a collision-avoidance pair (`ControllerBuilder.add_collision_avoidance`)."
);
handle!(
    PyContactId,
    "ContactId",
    ContactId,
    "A handle of a contact (`Controller.set_contact_active`)."
);

/// The scenario's handles, as Python objects.
pub(crate) struct Handles {
    robot_com: PyComTaskId,
    robot_hands: [PyMirroredHandTaskId; 2],
    robot_grips: [PyContactId; 2],
    human_posture: Option<PyPostureTaskId>,
    human_palms: Option<[PyFramePoseTaskId; 2]>,
    stage_posture: Option<PyPostureTaskId>,
    stage_palms: Option<[PyFramePoseTaskId; 2]>,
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
#[pyclass(name = "Controller", module = "mrqp")]
pub(crate) struct PyController {
    inner: Controller,
    dt: f64,
    names: Vec<String>,
    models: Vec<Py<PyModel>>,
    /// A scenario's first states (empty for a controller built by `ControllerBuilder`).
    initial: Vec<(Vec<f64>, Vec<f64>)>,
    /// A scenario's handles (`None` for a controller built by `ControllerBuilder`).
    handles: Option<Handles>,
    /// A scenario's system parts (`crate::parts`; `None` for a controller built by `ControllerBuilder`).
    parts: Option<Py<pyo3::types::PyDict>>,
    contact_names: Vec<String>,
    task_names: Vec<String>,
    entities: Vec<EntityArrays>,
    wrenches: Py<PyArray2<f64>>,
    contact_active: Py<PyArray1<bool>>,
    timings: Py<PyArray1<f64>>,
    /// The states of the step running, copied from the numpy arrays so that the step runs without the GIL
    /// on memory no Python thread can change (one `(q, v)` pair per entity, allocated once).
    states: Vec<(Vec<f64>, Vec<f64>)>,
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

/// A `(q, v)` pair of new arrays.
type StatePair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

impl PyController {
    /// The controller holding `task`: this one, or the cascade's first stage (for the stage builder's
    /// handles); a handle of neither is the Rust `ForeignHandle` error of this controller.
    fn owner<T: TaskAccess>(&mut self, task: TaskId<T>) -> PyResult<&mut Controller> {
        let Some(err) = self.inner.task(task).err() else {
            return Ok(&mut self.inner);
        };
        let staged = self.inner.first_stage().is_some_and(|s| s.task(task).is_ok());
        match self.inner.first_stage_mut() {
            Some(stage) if staged => Ok(stage),
            _ => Err(rust_err(err)),
        }
    }

    /// The scenario's handles, or the error of a controller built by `ControllerBuilder`.
    fn scenario(&self) -> PyResult<&Handles> {
        self.handles.as_ref().ok_or_else(|| {
            PyValueError::new_err(
                "this controller was built by mrqp.ControllerBuilder, not from a scenario: it has no scenario \
                 handles or first states (use the handles its add_* calls returned, and your own states)",
            )
        })
    }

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
            let m = load_models(&opts.robot_urdf, &opts.robot, human).map_err(other)?;
            let rt = Retargeter::new(&m.human_model, clip.subject(), RetargetOptions::default())
                .map_err(mocap_err_msg)?;
            let mut spline = rt.spline(clip.frames.iter().map(Ok)).map_err(mocap_err_msg)?;
            let mut sample = Sample::new();
            spline
                .sample_into(spline.start_time(), &mut sample)
                .map_err(mocap_err_msg)?;
            let first = initial_states(&m, &sample, opts.lean_scale).map_err(other)?;
            Ok((m, first))
        });
        let (m, first) = built.map_err(SetupError::into_py)?;
        let parts = crate::parts::system_parts(py, &m, opts.method, &first, &opts.tuning)?;
        let InitialStates {
            q_human: q_human0,
            q_pole: q_pole0,
            grips_in_pole,
            ..
        } = first;
        let (b, h) = controller_builder(&m, opts.method, dt, &q_human0, grips_in_pole, &opts.tuning)
            .map_err(rust_err)?;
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
                entity: Some(h.robot),
            },
            robot_hands: h.robot_hands.map(|id| PyMirroredHandTaskId {
                id,
                name: handle_name(&name_of(id.index(), "task")),
                entity: Some(h.robot),
            }),
            robot_grips: h.robot_grips.map(|id| PyContactId {
                id,
                name: handle_name(&name_of(id.index(), "contact")),
                entity: Some(h.robot),
            }),
            human_posture: h.human.map(|t| PyPostureTaskId {
                id: t.posture,
                name: handle_name(&name_of(t.posture.index(), "task")),
                entity: Some(t.entity),
            }),
            human_palms: h.human.map(|t| {
                t.palms.map(|id| PyFramePoseTaskId {
                    id,
                    name: handle_name(&name_of(id.index(), "task")),
                    entity: Some(t.entity),
                })
            }),
            // The first stage's tasks carry the main controller's task names (the stage's human part is
            // built by the same function).
            stage_posture: h.stage_human.map(|t| PyPostureTaskId {
                id: t.posture,
                name: handle_name("human_posture"),
                entity: Some(t.entity),
            }),
            stage_palms: h.stage_human.map(|t| {
                let [r, l] = t.palms;
                let palm = |id, name| PyFramePoseTaskId {
                    id,
                    name: handle_name(name),
                    entity: Some(t.entity),
                };
                [palm(r, "human_right_hand"), palm(l, "human_left_hand")]
            }),
        };
        // The controller's entities: the robot, the human (not for the hand-target method), the pole.
        let mut ids = vec![(h.robot, m.q_robot.clone())];
        if let Some(t) = h.human {
            ids.push((t.entity, q_human0));
        }
        ids.push((h.pole, q_pole0));
        let mut initial = Vec::new();
        for (id, q0) in &ids {
            let nv = c.model(*id).map_err(rust_err)?.nv;
            initial.push((q0.clone(), vec![0.0; nv]));
        }
        let ids: Vec<mrqp::EntityId> = ids.into_iter().map(|(id, _)| id).collect();
        let mut controller = Self::from_controller(py, c, dt, &ids, initial, Some(handles))?;
        controller.parts = Some(parts);
        Ok(controller)
    }

    /// The Python controller around a built controller: its models, names and output arrays (allocated
    /// here, once).
    /// `ids`: the controller's entities in their order; `dt`: its period (s).
    pub(crate) fn from_controller(
        py: Python<'_>,
        c: Controller,
        dt: f64,
        ids: &[mrqp::EntityId],
        initial: Vec<(Vec<f64>, Vec<f64>)>,
        handles: Option<Handles>,
    ) -> PyResult<PyController> {
        let out = c.output();
        let names: Vec<String> = out.entities.iter().map(|e| e.name.clone()).collect();
        if ids.len() != names.len() {
            return Err(PyValueError::new_err(format!(
                "internal: {} entity handles for {} entities",
                ids.len(),
                names.len()
            )));
        }
        let mut models = Vec::new();
        let mut entities = Vec::new();
        let mut states = Vec::new();
        for (&id, e) in ids.iter().zip(&out.entities) {
            let model = c.model(id).map_err(rust_err)?.clone();
            states.push((vec![0.0; model.nq], vec![0.0; model.nv]));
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
            parts: None,
            contact_names: out.contacts.iter().map(|o| o.name.clone()).collect(),
            task_names: out.task_costs.iter().map(|o| o.name.clone()).collect(),
            entities,
            wrenches: PyArray2::zeros(py, (nc, 6), false).unbind(),
            contact_active: PyArray1::from_vec(py, vec![false; nc]).unbind(),
            timings: PyArray1::zeros(py, TIMING_NAMES.len(), false).unbind(),
            states,
            inner: c,
        })
    }

    /// Copies the states (one `(q, v)` pair of float64 arrays per entity) into `self.states`: the step then
    /// reads memory no Python thread can write while the GIL is released. A wrong length is kept, for the
    /// Rust step to refuse with its message.
    fn copy_states(&mut self, states: &Bound<'_, PyAny>) -> PyResult<()> {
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
        for (i, (model, (qb, vb))) in self.models.iter().zip(&mut self.states).enumerate() {
            let pair = states.get_item(i)?;
            let name = &self.names[i];
            let (q, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = pair.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "states[{i}] ({name}) must be a (q, v) pair of float64 arrays"
                ))
            })?;
            let m = &model.get().inner;
            let q = vector_named(&q, m.nq, || format!("states[{i}] ({name}) q"))?;
            let v = vector_named(&v, m.nv, || format!("states[{i}] ({name}) v"))?;
            // No allocation when the lengths are right (the buffers were made with nq and nv).
            qb.clear();
            qb.extend_from_slice(q.as_slice());
            vb.clear();
            vb.extend_from_slice(v.as_slice());
        }
        Ok(())
    }

    /// `n` steps on the copied states, without the GIL when `release_gil`: the Rust error's message, if any.
    fn run_steps(&mut self, py: Python<'_>, n: usize, release_gil: bool) -> Result<(), String> {
        let PyController { inner, states, .. } = self;
        let mut run = move || {
            let mut stack = [EntityInput::new(&[], &[]); mrqp::MAX_STAGE_ENTITIES];
            let heap: Vec<EntityInput<'_>>;
            let inputs: &[EntityInput<'_>] = if states.len() <= stack.len() {
                for (s, (q, v)) in stack.iter_mut().zip(states.iter()) {
                    *s = EntityInput::new(q, v);
                }
                &stack[..states.len()]
            } else {
                heap = states.iter().map(|(q, v)| EntityInput::new(q, v)).collect();
                &heap
            };
            for _ in 0..n {
                inner
                    .step(std::hint::black_box(inputs))
                    .map_err(|e| crate::errors::message(&e))?;
            }
            Ok(())
        };
        if release_gil { py.detach(run) } else { run() }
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
    /// the take's first frame placed in the layout, the pole between its palms; zero velocities. Raises
    /// `ValueError` for a controller built by `ControllerBuilder` (it has no scenario: give your states).
    fn initial_states<'py>(&self, py: Python<'py>) -> PyResult<Vec<StatePair<'py>>> {
        self.scenario()?;
        Ok(self
            .initial
            .iter()
            .map(|(q, v)| (PyArray1::from_slice(py, q), PyArray1::from_slice(py, v)))
            .collect())
    }
    /// What the scenario runner's system is made of, read from the Rust side (a dict: entity names, the
    /// feet's, soles' and grips' surfaces as `points` (m, in their frame) and `placement` (frame <- contact),
    /// the palms, `mu`, the `tuning`, the collision parts and damper, the grasps, the robot's standing
    /// `q_robot`): the numbers to build the same system from `ControllerBuilder` calls.
    #[pyo3(name = "_system_parts")]
    fn system_parts(&self, py: Python<'_>) -> PyResult<Py<pyo3::types::PyDict>> {
        self.scenario()?;
        self.parts
            .as_ref()
            .map(|p| p.clone_ref(py))
            .ok_or_else(|| PyValueError::new_err("this controller has no scenario parts"))
    }

    /// The robot's CoM task (a scenario's controller; `ValueError` otherwise).
    #[getter]
    fn robot_com(&self) -> PyResult<PyComTaskId> {
        Ok(self.scenario()?.robot_com.clone())
    }
    /// The robot's mirrored-hand tasks (right, left).
    #[getter]
    fn robot_hands(&self) -> PyResult<(PyMirroredHandTaskId, PyMirroredHandTaskId)> {
        let [r, l] = &self.scenario()?.robot_hands;
        Ok((r.clone(), l.clone()))
    }
    /// The robot's grips on the pole (right, left), inactive until the grasp.
    #[getter]
    fn robot_grips(&self) -> PyResult<(PyContactId, PyContactId)> {
        let [r, l] = &self.scenario()?.robot_grips;
        Ok((r.clone(), l.clone()))
    }
    /// The human's whole-body posture task (`None` for the hand-target method, which has no human).
    #[getter]
    fn human_posture(&self) -> PyResult<Option<PyPostureTaskId>> {
        Ok(self.scenario()?.human_posture.clone())
    }
    /// The human's palm pose tasks (right, left), or `None`.
    #[getter]
    fn human_palms(&self) -> PyResult<Option<(PyFramePoseTaskId, PyFramePoseTaskId)>> {
        Ok(self
            .scenario()?
            .human_palms
            .as_ref()
            .map(|[r, l]| (r.clone(), l.clone())))
    }

    /// The cascade's first stage's posture task on the human (the cascaded method; `None` otherwise): set
    /// its target with `set_posture_target` as the main controller's.
    #[getter]
    fn stage_human_posture(&self) -> PyResult<Option<PyPostureTaskId>> {
        Ok(self.scenario()?.stage_posture.clone())
    }
    /// The cascade's first stage's palm pose tasks (right, left), or `None`.
    #[getter]
    fn stage_human_palms(&self) -> PyResult<Option<(PyFramePoseTaskId, PyFramePoseTaskId)>> {
        Ok(self
            .scenario()?
            .stage_palms
            .as_ref()
            .map(|[r, l]| (r.clone(), l.clone())))
    }

    /// One control tick. `states`: one `(q, v)` pair per entity in `entity_names` order (float64 arrays of
    /// the model's nq and nv). The states are copied into buffers of the controller (no allocation) and the
    /// step runs without the GIL, so other Python threads run meanwhile. Returns a `Step` whose arrays are
    /// the controller's output arrays, overwritten by the next step. Raises `TypeError` (dtype, not an
    /// array), `ValueError` (shape, count) or `mrqp.MrqpError` (NaN, a non-unit quaternion) with the Rust
    /// message; a failed solve is not an error (`Step.fallback`).
    fn step(&mut self, py: Python<'_>, states: &Bound<'_, PyAny>) -> PyResult<PyStep> {
        self.copy_states(states)?;
        self.run_steps(py, 1, true)
            .map_err(crate::errors::MrqpError::new_err)?;
        self.publish(py, self.inner.output())
    }

    /// Times `n` steps on `states` inside Rust (no Python in the loop), without the GIL unless
    /// `release_gil=False`: seconds per step. The benchmark's baseline for the Python call overhead of
    /// `step`, and the tests' control of the GIL release.
    #[pyo3(name = "_time_step", signature = (states, n, release_gil = true))]
    fn time_step(
        &mut self,
        py: Python<'_>,
        states: &Bound<'_, PyAny>,
        n: usize,
        release_gil: bool,
    ) -> PyResult<f64> {
        self.copy_states(states)?;
        let start = std::time::Instant::now();
        self.run_steps(py, n.max(1), release_gil)
            .map_err(crate::errors::MrqpError::new_err)?;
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
        self.owner(task.id)?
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
        // The handle is checked first (a foreign handle is refused with the Rust message); the model is its
        // entity's in the controller holding it (this one or the cascade's first stage).
        let name = task.name.clone();
        let owner = self.owner(task.id)?;
        let model = task
            .entity
            .and_then(|e| owner.model(e).ok())
            .cloned()
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "posture task '{name}' names no entity of this controller"
                ))
            })?;
        let q = vector(q, "q", model.nq)?;
        let zeros = vec![0.0; model.nv];
        let v = crate::arrays::opt_vector(v, "v", model.nv)?;
        let a = crate::arrays::opt_vector(a, "a", model.nv)?;
        let t = owner.task_mut(task.id).map_err(rust_err)?;
        t.set_target(&model, q.as_slice()).map_err(rust_err)?;
        t.set_reference(
            v.as_ref().map_or(&zeros[..], Vector::as_slice),
            a.as_ref().map_or(&zeros[..], Vector::as_slice),
        )
        .map_err(rust_err)
    }

    /// Sets a frame pose, position or orientation task's target: `placement` (an `SE3`, world <- frame; a
    /// position task reads its translation, an orientation task its rotation), reference velocity and
    /// acceleration `[linear; angular]` (6,; m/s, rad/s and m/s², rad/s²; world axes at the frame, default
    /// zero).
    #[pyo3(signature = (task, placement, velocity = None, acceleration = None))]
    fn set_frame_target(
        &mut self,
        task: &Bound<'_, PyAny>,
        placement: PyRef<'_, PySe3>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let target = FrameTarget {
            placement: placement.0,
            velocity: opt6(velocity, "velocity")?,
            acceleration: opt6(acceleration, "acceleration")?,
        };
        if let Ok(t) = task.extract::<PyFramePoseTaskId>() {
            self.owner(t.id)?.task_mut(t.id).map_err(rust_err)?.set_target(target)
        } else if let Ok(t) = task.extract::<PyFramePositionTaskId>() {
            self.owner(t.id)?.task_mut(t.id).map_err(rust_err)?.set_target(target)
        } else if let Ok(t) = task.extract::<PyFrameOrientationTaskId>() {
            self.owner(t.id)?.task_mut(t.id).map_err(rust_err)?.set_target(target)
        } else {
            return Err(PyTypeError::new_err(format!(
                "set_frame_target takes a FramePoseTaskId, FramePositionTaskId or FrameOrientationTaskId, got {}",
                task.get_type().name()?
            )));
        }
        .map_err(rust_err)
    }

    /// Sets a relative pose task's target `b_from_a` (an `SE3`: frame a's placement in frame b).
    fn set_relative_pose_target(
        &mut self,
        task: PyRelativePoseTaskId,
        b_from_a: PyRef<'_, PySe3>,
    ) -> PyResult<()> {
        self.owner(task.id)?
            .task_mut(task.id)
            .map_err(rust_err)?
            .set_target(b_from_a.0)
            .map_err(rust_err)
    }

    /// Sets a centroidal momentum task's target `h` and its rate `hdot` (6,; `[linear; angular]`, kg·m/s and
    /// kg·m²/s, world axes, angular about the CoM; `hdot` in N and N·m, default zero).
    #[pyo3(signature = (task, h, hdot = None))]
    fn set_momentum_target(
        &mut self,
        task: PyMomentumTaskId,
        h: &Bound<'_, PyAny>,
        hdot: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let force = |m: Motion| mrqp_dynamics::spatial::Force {
            linear: m.linear,
            angular: m.angular,
        };
        let (h, hdot) = (force(opt6(Some(h), "h")?), force(opt6(hdot, "hdot")?));
        self.owner(task.id)?
            .task_mut(task.id)
            .map_err(rust_err)?
            .set_target(h, hdot)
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
        self.owner(task.id)?
            .task_mut(task.id)
            .map_err(rust_err)?
            .set_inputs(world_from_robot_ref.0, human_ref_from_hand.0)
            .map_err(rust_err)
    }

    /// Enters the mirrored hand's contact mode (the paper's eq. 11) at a grasp: the robot hand's and the human
    /// hand's lateral offsets (`y` in their reference frames, m) at this moment are kept as the contact
    /// onset, from the hand's placement at the last step and the current inputs. Call it when the robot's
    /// grip is made, as the scenario runner does.
    fn begin_mirrored_hand_contact(&mut self, task: PyMirroredHandTaskId) -> PyResult<()> {
        self.owner(task.id)?
            .task_mut(task.id)
            .map_err(rust_err)?
            .begin_contact()
            .map_err(rust_err)
    }

    /// Leaves the mirrored hand's contact mode (the hand mirrors the human's again, eqs. 8-10).
    fn end_mirrored_hand_contact(&mut self, task: PyMirroredHandTaskId) -> PyResult<()> {
        self.owner(task.id)?
            .task_mut(task.id)
            .map_err(rust_err)?
            .end_contact();
        Ok(())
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

    /// A CoM bound damper's signed distances (m) of the CoM to each half-plane of its support polygon at the
    /// last step (`inf` for unused rows; a new array).
    fn com_bound_distances<'py>(
        &self,
        py: Python<'py>,
        damper: PyComDamperId,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let d = self.inner.com_bound_distances(damper.id).map_err(rust_err)?;
        Ok(PyArray1::from_slice(py, d))
    }

    /// Sets a task's weight `w` (its rows' weights are `w · W_i`), for any task handle of this controller
    /// or of its cascade's first stage.
    fn set_task_weight(&mut self, task: &Bound<'_, PyAny>, weight: f64) -> PyResult<()> {
        macro_rules! try_kind {
            ($($ty:ty),*) => {
                $(if let Ok(h) = task.extract::<$ty>() {
                    return self.owner(h.id)?.task_mut(h.id).map_err(rust_err)?.set_weight(weight).map_err(rust_err);
                })*
            };
        }
        try_kind!(
            PyComTaskId,
            PyPostureTaskId,
            PyFramePoseTaskId,
            PyMirroredHandTaskId,
            PyForceRegularisationTaskId,
            PyFramePositionTaskId,
            PyFrameOrientationTaskId,
            PyRelativePoseTaskId,
            PyMomentumTaskId,
            PyJointTorqueTaskId
        );
        Err(PyTypeError::new_err(format!(
            "set_task_weight takes a task handle (ComTaskId, PostureTaskId, ...), got {}",
            task.get_type().name()?
        )))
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

//! The controller from Python calls: `ControllerBuilder(dt)` over `mrqp::ControllerBuilder`. Entities from
//! models (`add_robot`, `add_object`, `add_entity`), contacts on surfaces (`add_contact`: with the
//! environment or between two entities), tasks with weights and gains (`add_com_task`, `add_posture_task`,
//! `add_frame_pose_task`, `add_force_regularisation`), joint-limit dampers; each `add_*` returns the typed
//! handle of the Rust builder (`EntityId`, `ContactId`, `ComTaskId`, ...), and `build()` checks every frame
//! name and handle (the Rust errors, as `mrqp.MrqpError`) and returns a `Controller`.

use std::sync::Arc;

use mrqp::{
    ContactKind, ContactSpec, ContactSurface, ControllerBuilder, EntityId, EntitySpec, Gains, Se3, TaskSpec,
    TorqueLimits, Vec3,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::vector;
use crate::controller::{
    PyComTaskId, PyContactId, PyController, PyEntityId, PyForceRegularisationTaskId, PyFramePoseTaskId,
    PyPostureTaskId,
};
use crate::dynamics::{PyModel, PySe3};
use crate::errors::rust_err;

/// The description of a `Controller` as Python calls (`mrqp::ControllerBuilder`): `dt` is the control
/// period (s). Every `add_*` returns a handle that only this builder's controller accepts.
#[pyclass(name = "ControllerBuilder", module = "mrqp")]
pub(crate) struct PyControllerBuilder {
    inner: ControllerBuilder,
    /// The entities added, in order.
    entities: Vec<EntityId>,
}

/// `K_p = stiffness` with `K_d = damping`, or critically damped (`K_d = 2 √K_p`) when `damping` is `None`.
fn gains(stiffness: f64, damping: Option<f64>) -> PyResult<Gains> {
    match damping {
        Some(d) => Gains::new(stiffness, d),
        None => Gains::critically_damped(stiffness),
    }
    .map_err(rust_err)
}

fn vec3(x: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec3> {
    let v = vector(x, what, 3)?;
    match v.as_slice() {
        [a, b, c] => Ok(Vec3::new(*a, *b, *c)),
        s => Err(PyValueError::new_err(format!(
            "{what} must have shape (3,), got length {}",
            s.len()
        ))),
    }
}

impl PyControllerBuilder {
    fn entity(&mut self, spec: EntitySpec) -> PyEntityId {
        let name = Arc::from(spec.name.as_str());
        let id = self.inner.add_entity(spec);
        self.entities.push(id);
        PyEntityId {
            id,
            name,
            entity: id.index(),
        }
    }
}

#[pymethods]
impl PyControllerBuilder {
    #[new]
    fn py_new(dt: f64) -> PyResult<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PyValueError::new_err(format!(
                "dt = {dt} s: the control period must be finite and > 0 (e.g. 0.005 for 200 Hz)"
            )));
        }
        Ok(PyControllerBuilder {
            inner: ControllerBuilder::new(dt),
            entities: Vec::new(),
        })
    }

    /// The control period (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt()
    }

    /// A robot: every coordinate actuated except a free flyer's six, torque limits `±model.effortLimit`.
    fn add_robot(&mut self, name: &str, model: PyRef<'_, PyModel>) -> PyEntityId {
        self.entity(EntitySpec::robot(name, model.inner.clone()))
    }

    /// An unactuated object (a pole): moved only by its contacts and gravity.
    fn add_object(&mut self, name: &str, model: PyRef<'_, PyModel>) -> PyEntityId {
        self.entity(EntitySpec::object(name, model.inner.clone()))
    }

    /// An entity with an explicit actuation: `actuated` (nv booleans) and the torque limits `lower`,
    /// `upper` of the actuated coordinates, in coordinate order (N·m, N; checked at `build`).
    fn add_entity(
        &mut self,
        name: &str,
        model: PyRef<'_, PyModel>,
        actuated: Vec<bool>,
        lower: Vec<f64>,
        upper: Vec<f64>,
    ) -> PyEntityId {
        let limits = TorqueLimits { lower, upper };
        self.entity(EntitySpec::new(name, model.inner.clone(), actuated, limits))
    }

    /// A contact of `entity`'s frame `frame`: with the environment (held at its placement of the first
    /// step), or with `other`'s frame `other_frame` (one shared force block: `entity` receives `+f`,
    /// `other` `−f`). The surface is a rectangle of half extents `half_extents = (hx, hy)` (m) in the x-y
    /// plane of the contact frame `placement` (frame <- contact, an `SE3`; its z axis the normal into the
    /// link), or the contact frame's origin alone when `half_extents` is `None`. The force: a linearised
    /// friction cone (`mu`, `generators` edges) or, with `max_force` (N), a bilateral grasp. Inactive until
    /// `Controller.set_contact_active` when `active=False`.
    #[pyo3(signature = (name, entity, frame, half_extents = None, placement = None, mu = 0.7, generators = 4,
                        max_force = None, other = None, other_frame = None, active = true))]
    #[allow(clippy::too_many_arguments)]
    fn add_contact(
        &mut self,
        name: &str,
        entity: PyEntityId,
        frame: &str,
        half_extents: Option<(f64, f64)>,
        placement: Option<PyRef<'_, PySe3>>,
        mu: f64,
        generators: usize,
        max_force: Option<f64>,
        other: Option<PyEntityId>,
        other_frame: Option<&str>,
        active: bool,
    ) -> PyResult<PyContactId> {
        let frame_from_contact = placement.map_or(Se3::IDENTITY, |p| p.0);
        let surface = match half_extents {
            Some((hx, hy)) => ContactSurface::rectangle(hx, hy, frame_from_contact),
            None => ContactSurface::point(frame_from_contact),
        }
        .map_err(rust_err)?;
        let kind = match max_force {
            Some(f) => ContactKind::bilateral(f),
            None => ContactKind::unilateral(mu, generators),
        }
        .map_err(rust_err)?;
        let spec = match (other, other_frame) {
            (None, None) => ContactSpec::with_environment(name, entity.id, frame, surface, kind),
            (Some(b), Some(bf)) => ContactSpec::between(name, (entity.id, frame), (b.id, bf), surface, kind),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "contact '{name}': give both other and other_frame (a contact between entities) or \
                     neither (a contact with the environment)"
                )));
            }
        };
        let spec = if active { spec } else { spec.initially_inactive() };
        let id = self.inner.add_contact(spec);
        Ok(PyContactId {
            id,
            name: Arc::from(name),
            entity: entity.entity,
        })
    }

    /// The CoM of `entity` towards `target` (3,; m, world): gains `stiffness` (1/s²) and `damping` (1/s;
    /// default critically damped), task weight `weight`.
    #[pyo3(signature = (name, entity, target, stiffness, weight, damping = None))]
    fn add_com_task(
        &mut self,
        name: &str,
        entity: PyEntityId,
        target: &Bound<'_, PyAny>,
        stiffness: f64,
        weight: f64,
        damping: Option<f64>,
    ) -> PyResult<PyComTaskId> {
        let spec = TaskSpec::com(
            name,
            entity.id,
            vec3(target, "target")?,
            gains(stiffness, damping)?,
            weight,
        );
        Ok(PyComTaskId {
            id: self.inner.add_task(spec),
            name: Arc::from(name),
            entity: entity.entity,
        })
    }

    /// The posture of `entity` towards `target` (the model's nq,), the free-flyer coordinates left out
    /// when `skip_free_flyer`; gains and weight as `add_com_task`.
    #[pyo3(signature = (name, entity, target, stiffness, weight, skip_free_flyer = true, damping = None))]
    #[allow(clippy::too_many_arguments)]
    fn add_posture_task(
        &mut self,
        name: &str,
        entity: PyEntityId,
        target: &Bound<'_, PyAny>,
        stiffness: f64,
        weight: f64,
        skip_free_flyer: bool,
        damping: Option<f64>,
    ) -> PyResult<PyPostureTaskId> {
        let n = target.len().unwrap_or(0);
        let target = vector(target, "target", n)?.as_slice().to_vec();
        let spec = TaskSpec::posture(
            name,
            entity.id,
            target,
            skip_free_flyer,
            gains(stiffness, damping)?,
            weight,
        );
        Ok(PyPostureTaskId {
            id: self.inner.add_task(spec),
            name: Arc::from(name),
            entity: entity.entity,
        })
    }

    /// The pose of `entity`'s frame `frame` towards `target` (an `SE3`, world <- frame); gains and weight
    /// as `add_com_task`.
    #[pyo3(signature = (name, entity, frame, target, stiffness, weight, damping = None))]
    #[allow(clippy::too_many_arguments)]
    fn add_frame_pose_task(
        &mut self,
        name: &str,
        entity: PyEntityId,
        frame: &str,
        target: PyRef<'_, PySe3>,
        stiffness: f64,
        weight: f64,
        damping: Option<f64>,
    ) -> PyResult<PyFramePoseTaskId> {
        let spec = TaskSpec::frame_pose(
            name,
            entity.id,
            frame,
            target.0,
            gains(stiffness, damping)?,
            weight,
        );
        Ok(PyFramePoseTaskId {
            id: self.inner.add_task(spec),
            name: Arc::from(name),
            entity: entity.entity,
        })
    }

    /// `weight ‖λ‖²` over every contact's force coefficients (weight in 1/N²).
    fn add_force_regularisation(&mut self, name: &str, weight: f64) -> PyForceRegularisationTaskId {
        PyForceRegularisationTaskId {
            id: self.inner.add_task(TaskSpec::force_regularisation(name, weight)),
            name: Arc::from(name),
            entity: 0,
        }
    }

    /// Joint-limit velocity dampers (bounds on the accelerations) on `entity`.
    fn add_joint_limit_dampers(&mut self, entity: PyEntityId) {
        self.inner.add_joint_limit_dampers(entity.id);
    }

    /// The controller: every frame name, handle, size and setting checked (`mrqp.MrqpError` with the Rust
    /// message: `entity 'jvrc1' has no frame 'L_FOOT'`, a handle of another builder, ...). The builder can
    /// be built again (a new, independent controller).
    fn build(&self, py: Python<'_>) -> PyResult<PyController> {
        let c = self.inner.build().map_err(rust_err)?;
        PyController::from_controller(py, c, self.inner.dt(), &self.entities, Vec::new(), None)
    }

    fn __repr__(&self) -> String {
        format!(
            "ControllerBuilder(dt={}, {} entities, {} contacts)",
            self.inner.dt(),
            self.inner.entities().len(),
            self.inner.contacts().len()
        )
    }
}

/// JVRC-1 standing on its soles, built in Rust with `mrqp::ControllerBuilder` (the system of
/// `crates/mrqp/examples/standing.rs`): the reference the tests compare a Python-built controller with.
/// `model`: JVRC-1 on a free flyer; `dt` (s).
///
/// Soles: mc_rtc's jvrc_description surfaces (0.2 m × 0.08 m, centre (0.0303, −0.0012, −0.1077) m in the
/// ankle frame), μ = 0.7 with 4 edges; CoM 2 cm below its neutral height (stiffness 20, weight 1e3);
/// neutral posture (stiffness 10, weight 1); force regularisation 1e-5; joint-limit dampers.
#[pyfunction]
#[pyo3(name = "_standing_jvrc1_in_rust")]
pub(crate) fn standing_jvrc1_in_rust(
    py: Python<'_>,
    model: PyRef<'_, PyModel>,
    dt: f64,
) -> PyResult<PyController> {
    let robot = model.inner.clone();
    let mut q = vec![0.0; robot.nq];
    mrqp::dynamics::neutral(&robot, &mut q).map_err(rust_err)?;
    let c0 = mrqp::dynamics::center_of_mass(&robot, &mut mrqp::Data::new(&robot), &q, None, None)
        .map_err(rust_err)?;
    let mut b = ControllerBuilder::new(dt);
    let jvrc1 = b.add_entity(EntitySpec::robot("jvrc1", robot.clone()));
    let sole = ContactSurface::rectangle(
        0.1,
        0.04,
        Se3::from_translation(Vec3::new(0.0303, -0.0012, -0.1077)),
    )
    .map_err(rust_err)?;
    for foot in ["L_ANKLE_P_S", "R_ANKLE_P_S"] {
        let kind = ContactKind::unilateral(0.7, 4).map_err(rust_err)?;
        b.add_contact(ContactSpec::with_environment(
            foot,
            jvrc1,
            foot,
            sole.clone(),
            kind,
        ));
    }
    let target = c0 - Vec3::new(0.0, 0.0, 0.02);
    let stiff = |k: f64| Gains::critically_damped(k).map_err(rust_err);
    b.add_task(TaskSpec::com("com", jvrc1, target, stiff(20.0)?, 1e3));
    b.add_task(TaskSpec::posture("posture", jvrc1, q, true, stiff(10.0)?, 1.0));
    b.add_task(TaskSpec::force_regularisation("forces", 1e-5));
    b.add_joint_limit_dampers(jvrc1);
    let c = b.build().map_err(rust_err)?;
    PyController::from_controller(py, c, dt, &[jvrc1], Vec::new(), None)
}

//! The controller from Python calls: `ControllerBuilder(dt)` over `mrqp::ControllerBuilder`, every call of
//! the Rust builder. Entities from models (`add_robot`, `add_object`, `add_entity`), contacts on surfaces
//! (`add_contact`: with the environment or between two entities, one shared force block; a linearised
//! cone, the exact cone or a bilateral grasp), tasks with weights and gains (CoM, posture, frame pose,
//! position and orientation, relative pose, momentum, the mirrored hand, the human's joint torques, force
//! regularisation and force rate), joint-limit and CoM bound dampers, collision geometries and avoidance,
//! and the settings (`kinematic_only`, `cascade`, `contact_gains`, `diagonal_regularisation`,
//! `torques_as_variables`, `backend`); each `add_*` returns the typed handle of the Rust builder
//! (`EntityId`, `ContactId`, `ComTaskId`, ...), and `build()` checks every frame name and handle (the Rust
//! errors, as `mrqp.MrqpError`) and returns a `Controller`. No default of the Rust side is repeated here:
//! what the Rust builder defaults (contact gains, backend settings, regularisation) it keeps unless a call
//! sets it.

use std::sync::Arc;

use mrqp::{
    ActiveSetSettings, BackendChoice, ClarabelSettings, ContactGains, ContactKind, ContactSpec,
    ContactSurface, ControllerBuilder, DamperParams, EntityId, EntitySpec, Gains, Geometry, Se3, TaskSpec,
    TorqueLimits, Vec3,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::vector;
use crate::controller::{
    PyCollisionPairId, PyComDamperId, PyComTaskId, PyContactId, PyController, PyEntityId,
    PyForceRegularisationTaskId, PyFrameOrientationTaskId, PyFramePoseTaskId, PyFramePositionTaskId,
    PyJointTorqueTaskId, PyMirroredHandTaskId, PyMomentumTaskId, PyPostureTaskId, PyRelativePoseTaskId,
};
use crate::dynamics::{PyModel, PySe3};
use crate::errors::rust_err;

/// The description of a `Controller` as Python calls (`mrqp::ControllerBuilder`): `dt` is the control
/// period (s). Every `add_*` returns a handle that only this builder's controller accepts.
#[pyclass(name = "ControllerBuilder", module = "mrqp")]
pub(crate) struct PyControllerBuilder {
    pub(crate) inner: ControllerBuilder,
    /// The entities added, in order.
    entities: Vec<EntityId>,
}

/// A convex collision shape placed in a frame (`mrqp::Geometry`): `Geometry.sphere`, `capsule`, `cuboid`,
/// `convex_hull`, each with `placement` (frame <- geometry, an `SE3`; identity by default). Lengths in m.
#[pyclass(name = "Geometry", module = "mrqp", frozen)]
#[derive(Clone)]
pub(crate) struct PyGeometry(pub(crate) Geometry);

fn placed(placement: Option<PyRef<'_, PySe3>>) -> Se3 {
    placement.map_or(Se3::IDENTITY, |p| p.0)
}

#[pymethods]
impl PyGeometry {
    /// A sphere of `radius` (m) centred at the placement's origin.
    #[staticmethod]
    #[pyo3(signature = (radius, placement = None))]
    fn sphere(radius: f64, placement: Option<PyRef<'_, PySe3>>) -> PyResult<Self> {
        Geometry::sphere(radius, placed(placement))
            .map(PyGeometry)
            .map_err(rust_err)
    }

    /// A capsule: the segment `a`-`b` (3,; m, in the placement's frame) swept by a sphere of `radius` (m).
    #[staticmethod]
    #[pyo3(signature = (a, b, radius, placement = None))]
    fn capsule(
        a: &Bound<'_, PyAny>,
        b: &Bound<'_, PyAny>,
        radius: f64,
        placement: Option<PyRef<'_, PySe3>>,
    ) -> PyResult<Self> {
        Geometry::capsule(vec3(a, "a")?, vec3(b, "b")?, radius, placed(placement))
            .map(PyGeometry)
            .map_err(rust_err)
    }

    /// A box of half extents `half_extents` (3,; m) along the placement's axes.
    #[staticmethod]
    #[pyo3(signature = (half_extents, placement = None))]
    fn cuboid(half_extents: &Bound<'_, PyAny>, placement: Option<PyRef<'_, PySe3>>) -> PyResult<Self> {
        Geometry::cuboid(vec3(half_extents, "half_extents")?, placed(placement))
            .map(PyGeometry)
            .map_err(rust_err)
    }

    /// The convex hull of `points` (n rows of 3 coordinates; m, in the placement's frame).
    #[staticmethod]
    #[pyo3(signature = (points, placement = None))]
    fn convex_hull(points: Vec<[f64; 3]>, placement: Option<PyRef<'_, PySe3>>) -> PyResult<Self> {
        let pts: Vec<Vec3> = points.iter().map(|[x, y, z]| Vec3::new(*x, *y, *z)).collect();
        Geometry::convex_hull(&pts, placed(placement))
            .map(PyGeometry)
            .map_err(rust_err)
    }

    fn __repr__(&self) -> String {
        format!("Geometry({:?})", self.0)
    }
}

/// The damper parameters of `add_com_bound_damper` and `add_collision_avoidance` (`mrqp::DamperParams`): it
/// switches on below `interaction` (m) and holds `security` (m), with damping `damping` (m/s; 0 for the
/// automatic damping) and `damping_offset` (m/s, of the automatic damping).
fn damper(interaction: f64, security: f64, damping: f64, damping_offset: f64) -> DamperParams {
    DamperParams {
        interaction,
        security,
        damping,
        damping_offset,
    }
}

/// The contact kind: `"linearised"` (the inscribed pyramid of `generators` edges, coefficient `mu`),
/// `"exact"` (the second-order cone of `mu`) or `"bilateral"` (`max_force`, N). No kind: bilateral when
/// `max_force` is given, else linearised.
fn contact_kind(
    name: &str,
    kind: Option<&str>,
    mu: f64,
    generators: usize,
    max_force: Option<f64>,
) -> PyResult<ContactKind> {
    let kind = kind.unwrap_or(if max_force.is_some() {
        "bilateral"
    } else {
        "linearised"
    });
    match (kind, max_force) {
        ("linearised", None) => ContactKind::unilateral(mu, generators).map_err(rust_err),
        ("exact", None) => ContactKind::unilateral_soc(mu).map_err(rust_err),
        ("bilateral", Some(f)) => ContactKind::bilateral(f).map_err(rust_err),
        ("bilateral", None) => Err(PyValueError::new_err(format!(
            "contact '{name}': a bilateral contact needs max_force (N), e.g. max_force=2000.0"
        ))),
        ("linearised" | "exact", Some(_)) => Err(PyValueError::new_err(format!(
            "contact '{name}': max_force is for kind='bilateral'; a friction cone ('{kind}') takes mu"
        ))),
        (other, _) => Err(PyValueError::new_err(format!(
            "contact '{name}': kind '{other}' is not one of 'linearised', 'exact', 'bilateral'"
        ))),
    }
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
            entity: Some(id),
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
    /// `other` `−f`). The surface, in the contact frame `placement` (frame <- contact, an `SE3`; its z axis
    /// the normal into the link): a rectangle of half extents `half_extents = (hx, hy)` (m) in its x-y
    /// plane, or the points `points` (n rows of 3 coordinates, m, in the frame `frame`), or the contact
    /// frame's origin alone. `kind`: `"linearised"` (the inscribed pyramid of `generators` edges, friction
    /// coefficient `mu`), `"exact"` (the exact cone `‖f_t‖ ≤ μ f_n`) or `"bilateral"` (each point force
    /// component within `±max_force`, N); by default bilateral when `max_force` is given, else linearised.
    /// Inactive until `Controller.set_contact_active` when `active=False`.
    #[pyo3(signature = (name, entity, frame, half_extents = None, placement = None, mu = 0.7, generators = 4,
                        max_force = None, other = None, other_frame = None, active = true, kind = None,
                        points = None))]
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
        kind: Option<&str>,
        points: Option<Vec<[f64; 3]>>,
    ) -> PyResult<PyContactId> {
        let frame_from_contact = placed(placement);
        let surface = match (half_extents, points) {
            (Some((hx, hy)), None) => ContactSurface::rectangle(hx, hy, frame_from_contact),
            (None, Some(p)) => ContactSurface::from_points_in_link(
                frame_from_contact,
                p.iter().map(|[x, y, z]| Vec3::new(*x, *y, *z)).collect(),
            ),
            (None, None) => ContactSurface::point(frame_from_contact),
            (Some(_), Some(_)) => {
                return Err(PyValueError::new_err(format!(
                    "contact '{name}': give half_extents (a rectangle) or points, not both"
                )));
            }
        }
        .map_err(rust_err)?;
        let kind = contact_kind(name, kind, mu, generators, max_force)?;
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
            entity: Some(entity.id),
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
            entity: Some(entity.id),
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
            entity: Some(entity.id),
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
            entity: Some(entity.id),
        })
    }

    /// `weight ‖λ‖²` over every contact's force coefficients (weight in 1/N²).
    fn add_force_regularisation(&mut self, name: &str, weight: f64) -> PyForceRegularisationTaskId {
        PyForceRegularisationTaskId {
            id: self.inner.add_task(TaskSpec::force_regularisation(name, weight)),
            name: Arc::from(name),
            entity: None,
        }
    }

    /// Joint-limit velocity dampers (bounds on the accelerations) on `entity`.
    fn add_joint_limit_dampers(&mut self, entity: PyEntityId) {
        self.inner.add_joint_limit_dampers(entity.id);
    }

    /// The position of `entity`'s frame `frame` towards `target` (3,; m, world); gains and weight as
    /// `add_com_task`.
    #[pyo3(signature = (name, entity, frame, target, stiffness, weight, damping = None))]
    #[allow(clippy::too_many_arguments)]
    fn add_frame_position_task(
        &mut self,
        name: &str,
        entity: PyEntityId,
        frame: &str,
        target: &Bound<'_, PyAny>,
        stiffness: f64,
        weight: f64,
        damping: Option<f64>,
    ) -> PyResult<PyFramePositionTaskId> {
        let g = gains(stiffness, damping)?;
        let spec = TaskSpec::frame_position(name, entity.id, frame, vec3(target, "target")?, g, weight);
        Ok(PyFramePositionTaskId {
            id: self.inner.add_task(spec),
            name: Arc::from(name),
            entity: Some(entity.id),
        })
    }

    /// The orientation of `entity`'s frame `frame` towards `target`'s rotation (an `SE3`, world <- frame;
    /// its translation is ignored, the position left free; 3 rows); gains and weight as `add_com_task`.
    #[pyo3(signature = (name, entity, frame, target, stiffness, weight, damping = None))]
    #[allow(clippy::too_many_arguments)]
    fn add_frame_orientation_task(
        &mut self,
        name: &str,
        entity: PyEntityId,
        frame: &str,
        target: PyRef<'_, PySe3>,
        stiffness: f64,
        weight: f64,
        damping: Option<f64>,
    ) -> PyResult<PyFrameOrientationTaskId> {
        let g = gains(stiffness, damping)?;
        let spec = TaskSpec::frame_orientation(name, entity.id, frame, target.0.rotation, g, weight);
        Ok(PyFrameOrientationTaskId {
            id: self.inner.add_task(spec),
            name: Arc::from(name),
            entity: Some(entity.id),
        })
    }

    /// The pose of `entity`'s frame `frame` relative to `other`'s frame `other_frame`, towards `target`
    /// (an `SE3`, other_frame <- frame; 6 rows over both entities' accelerations); gains and weight as
    /// `add_com_task`.
    #[pyo3(signature = (name, entity, frame, other, other_frame, target, stiffness, weight, damping = None))]
    #[allow(clippy::too_many_arguments)]
    fn add_relative_pose_task(
        &mut self,
        name: &str,
        entity: PyEntityId,
        frame: &str,
        other: PyEntityId,
        other_frame: &str,
        target: PyRef<'_, PySe3>,
        stiffness: f64,
        weight: f64,
        damping: Option<f64>,
    ) -> PyResult<PyRelativePoseTaskId> {
        let g = gains(stiffness, damping)?;
        let spec = TaskSpec::relative_pose(
            name,
            (entity.id, frame),
            (other.id, other_frame),
            target.0,
            g,
            weight,
        );
        Ok(PyRelativePoseTaskId {
            id: self.inner.add_task(spec),
            name: Arc::from(name),
            entity: Some(entity.id),
        })
    }

    /// The centroidal momentum of `entity` towards zero (`A_G q̈ = −Ȧ_G v − K h`, 6 rows; `gain` K in 1/s),
    /// task weight `weight`.
    fn add_momentum_task(
        &mut self,
        name: &str,
        entity: PyEntityId,
        gain: f64,
        weight: f64,
    ) -> PyMomentumTaskId {
        PyMomentumTaskId {
            id: self
                .inner
                .add_task(TaskSpec::momentum(name, entity.id, gain, weight)),
            name: Arc::from(name),
            entity: Some(entity.id),
        }
    }

    /// The mirrored hand of the paper (eqs. 8–12) on the robot hand frame `frame` of `entity`: the robot's
    /// hand mirrors the human's hand about the robot's reference frame, whose inputs (the robot's reference
    /// in the world, the human's hand in the human's reference frame) are set every tick with
    /// `Controller.set_mirrored_hand_inputs`. `position_only`: track the mirrored position alone (3 rows)
    /// or the full pose (6); gains and weight as `add_com_task`.
    #[pyo3(signature = (name, entity, frame, stiffness, weight, position_only = true, damping = None))]
    #[allow(clippy::too_many_arguments)]
    fn add_mirrored_hand_task(
        &mut self,
        name: &str,
        entity: PyEntityId,
        frame: &str,
        stiffness: f64,
        weight: f64,
        position_only: bool,
        damping: Option<f64>,
    ) -> PyResult<PyMirroredHandTaskId> {
        let g = gains(stiffness, damping)?;
        let spec = TaskSpec::mirrored_hand(name, entity.id, frame, position_only, g, weight);
        Ok(PyMirroredHandTaskId {
            id: self.inner.add_task(spec),
            name: Arc::from(name),
            entity: Some(entity.id),
        })
    }

    /// `weight ‖τ_actuated‖²` over `entity`'s actuated joint torques (the simulated human's: the robot takes
    /// load off them); weight in 1/(N·m)².
    fn add_joint_torque_task(&mut self, name: &str, entity: PyEntityId, weight: f64) -> PyJointTorqueTaskId {
        PyJointTorqueTaskId {
            id: self
                .inner
                .add_task(TaskSpec::joint_torque(name, entity.id, weight)),
            name: Arc::from(name),
            entity: Some(entity.id),
        }
    }

    /// The force-rate regularisation `weight ‖λ_c − λ_c⁻‖²` over the coefficients of `contacts` (their
    /// coefficients at the last successful step; weight in 1/N²). `weight = w_f τ / dt` relaxes their
    /// forces to the regularised sharing of `add_force_regularisation`'s `w_f` within about `τ` seconds
    /// (`mrqp::TaskSpec::force_rate`).
    fn add_force_rate_regularisation(
        &mut self,
        name: &str,
        contacts: Vec<PyContactId>,
        weight: f64,
    ) -> PyForceRegularisationTaskId {
        let ids: Vec<mrqp::ContactId> = contacts.iter().map(|c| c.id).collect();
        PyForceRegularisationTaskId {
            id: self.inner.add_task(TaskSpec::force_rate(name, &ids, weight)),
            name: Arc::from(name),
            entity: None,
        }
    }

    /// The CoM bound damper of the paper's eq. 7 on `entity`: its CoM's ground projection stays inside the
    /// support polygon of the active contacts among `support` (their surface points projected on the
    /// ground), a velocity damper switching on at `interaction` (m) from an edge and holding `security`
    /// (m), with damping `damping` (m/s; 0: automatic) and `damping_offset` (m/s). Its distances are
    /// `Controller.com_bound_distances`.
    fn add_com_bound_damper(
        &mut self,
        entity: PyEntityId,
        support: Vec<PyContactId>,
        interaction: f64,
        security: f64,
        damping: f64,
        damping_offset: f64,
    ) -> PyComDamperId {
        let ids: Vec<mrqp::ContactId> = support.iter().map(|c| c.id).collect();
        let params = damper(interaction, security, damping, damping_offset);
        PyComDamperId {
            id: self.inner.add_com_bound_damper(entity.id, &ids, params),
            name: Arc::from("com_bound"),
            entity: Some(entity.id),
        }
    }

    /// Attaches `geometry` (a `Geometry`, placed in the frame) to `entity`'s frame `frame` under `name`
    /// (unique within the entity), for `add_collision_avoidance`.
    fn add_collision_geometry(
        &mut self,
        entity: PyEntityId,
        frame: &str,
        name: &str,
        geometry: PyRef<'_, PyGeometry>,
    ) -> crate::controller::PyGeometryId {
        crate::controller::PyGeometryId {
            id: self
                .inner
                .add_collision_geometry(entity.id, frame, name, geometry.0.clone()),
            name: Arc::from(name),
            entity: Some(entity.id),
        }
    }

    /// Keeps geometry `a` away from geometry `b` (between two entities or within one) with a collision
    /// velocity damper: one inequality row, active below `interaction` (m), holding `security` (m);
    /// damping as `add_com_bound_damper`.
    #[allow(clippy::too_many_arguments)]
    fn add_collision_avoidance(
        &mut self,
        name: &str,
        a: crate::controller::PyGeometryId,
        b: crate::controller::PyGeometryId,
        interaction: f64,
        security: f64,
        damping: f64,
        damping_offset: f64,
    ) -> PyCollisionPairId {
        let params = damper(interaction, security, damping, damping_offset);
        PyCollisionPairId {
            id: self.inner.add_collision_avoidance(name, a.id, b.id, params),
            name: Arc::from(name),
            entity: a.entity,
        }
    }

    /// Makes this a kinematic controller: no dynamics rows and no contact forces; the contacts only
    /// constrain the motion (the cascade's first stage).
    fn kinematic_only(&mut self) {
        self.inner.kinematic_only();
    }

    /// The cascaded QP-MRQP (paper, section III-B, method 2): every step first runs `stage` (a builder of a
    /// controller on `entity` alone, e.g. `kinematic_only` mocap tracking; copied as it is now), then
    /// imposes its accelerations of `entity` on this controller (entities matched by name). The stage's
    /// handles reach its tasks on the built controller (`Controller.set_posture_target`, ... find them).
    fn cascade(&mut self, entity: PyEntityId, stage: PyRef<'_, PyControllerBuilder>) {
        self.inner.cascade(entity.id, stage.inner.clone());
    }

    /// The gains of the contacts' kinematic rows `J q̈ = −J̇ v − K_d v − K_p e` (`stiffness` K_p in 1/s²,
    /// `damping` K_d in 1/s; the Rust builder's default is zero for both).
    fn contact_gains(&mut self, stiffness: f64, damping: f64) {
        self.inner.contact_gains(ContactGains { stiffness, damping });
    }

    /// Adds `epsilon` to the whole diagonal of the QP's Hessian (the Rust default is 0: the active set needs
    /// none; for backends that need a definite Hessian).
    fn diagonal_regularisation(&mut self, epsilon: f64) {
        self.inner.diagonal_regularisation(epsilon);
    }

    /// Keeps the actuated torques as QP variables (`x = [q̈ | τ | λ]`) instead of eliminating them: the same
    /// optimum, a larger QP.
    fn torques_as_variables(&mut self) {
        self.inner.torques_as_variables();
    }

    /// The QP backend: `"active_set"` (the Rust default: the dense dual active set, allocation-free, warm
    /// started) or `"clarabel"` (the interior-point reference), each with its Rust default settings.
    fn backend(&mut self, name: &str) -> PyResult<()> {
        let choice = match name {
            "active_set" => BackendChoice::ActiveSet(ActiveSetSettings::default()),
            "clarabel" => BackendChoice::Clarabel(ClarabelSettings::default()),
            other => {
                return Err(PyValueError::new_err(format!(
                    "backend '{other}' is not one of 'active_set', 'clarabel'"
                )));
            }
        };
        self.inner.backend(choice);
        Ok(())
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

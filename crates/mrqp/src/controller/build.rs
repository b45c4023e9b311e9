//! [`ControllerBuilder::build`]: the description resolved (handles, frames, names, settings) and every
//! buffer of the steps allocated.

use std::sync::Arc;

use faer::Mat;
use mrqp_contact::{Side, SupportPolygon};
use mrqp_dynamics::Data;
use mrqp_dynamics::spatial::{Force, Se3, Vec3};
use mrqp_qp::{ActiveSetBackend, ClarabelBackend, QpAssembler, QpBackend, SolveStatus};
use mrqp_tasks::{
    BoundRows, ComBoundDamper, DynamicsRows, EntityScratch, JointLimitDamper, VariableBlock, VariableLayout,
};

use super::cones::ExactConeSettings;
use super::contacts::{self, ContactRt, MAX_CONTACTS_PER_ENTITY};
use super::resolve::{Resolver, index_of};
use super::tasks::build_task;
use super::{Cascade, ComDamperRt, Controller, EntityRt, MAX_STAGE_ENTITIES, collision};
use crate::builder::ControllerBuilder;
use crate::error::ControllerError;
use crate::output::{ContactOutput, EntityOutput, StepOutput, StepTimings, TaskCost};
use crate::spec::{BackendChoice, TaskKindSpec};

impl ControllerBuilder {
    /// Validates the description (handles, frame names, unique names, sizes, settings) and allocates the
    /// controller. Every error names what is wrong: the entity and frame, the duplicate name, the setting.
    pub fn build(&self) -> Result<Controller, ControllerError> {
        build(self)
    }
}

/// The first stage of a cascade, built, and its entities' indices in this controller.
fn build_cascade(
    b: &ControllerBuilder,
    r: &Resolver<'_>,
) -> Result<Option<(usize, Vec<usize>, Controller)>, ControllerError> {
    let Some((entity, stage)) = &b.cascade else {
        return Ok(None);
    };
    let e = r.entity(*entity)?;
    let stage = stage.build()?;
    let name = &b.entities[e].name;
    let se = stage.output.entities.iter().position(|o| &o.name == name).ok_or(
        ControllerError::InvalidSetting {
            what: "cascade",
            reason: "the first stage must contain the cascaded entity (same name)",
        },
    )?;
    if !Arc::ptr_eq(&stage.entities[se].model, &b.entities[e].model) {
        return Err(ControllerError::InvalidSetting {
            what: "cascade",
            reason: "the first stage's cascaded entity must share this controller's model",
        });
    }
    if stage.entities.len() > MAX_STAGE_ENTITIES {
        return Err(ControllerError::InvalidSetting {
            what: "cascade",
            reason: "the first stage has more than MAX_STAGE_ENTITIES entities",
        });
    }
    let mut map = Vec::with_capacity(stage.entities.len());
    for out in &stage.output.entities {
        map.push(r.entity_named(&out.name)?);
    }
    Ok(Some((e, map, stage)))
}

fn build(b: &ControllerBuilder) -> Result<Controller, ControllerError> {
    let r = Resolver { builder: b };
    r.check()?;
    // The cascade's first stage, built and checked on its own; it may carry other entities too (the object
    // the human holds), only the cascaded entity's accelerations are imposed.
    let cascade = build_cascade(b, &r)?;

    // Contacts: handles, frames, sizes.
    let mut resolved = Vec::with_capacity(b.contacts.len());
    for c in &b.contacts {
        resolved.push(contacts::resolve(c, &r)?);
    }
    for (e, spec) in b.entities.iter().enumerate() {
        let n = resolved
            .iter()
            .filter(|p| p.entity == e || p.other.as_ref().is_some_and(|o| o.0 == e))
            .count();
        if n > MAX_CONTACTS_PER_ENTITY {
            return Err(ControllerError::InvalidEntity {
                entity: spec.name.clone(),
                reason: "takes part in more contacts than MAX_CONTACTS_PER_ENTITY",
            });
        }
    }

    // Layout.
    let mut lb = VariableLayout::builder();
    for e in &b.entities {
        lb = if b.torque_variables && !b.kinematic_only && e.actuated.iter().any(|&a| a) {
            lb.entity_with_torques(e.name.clone(), &e.actuated)
        } else {
            lb.entity(e.name.clone(), &e.actuated)
        };
    }
    for (c, p) in b.contacts.iter().zip(&resolved) {
        lb = lb.contact(c.name.clone(), p.contact.n_coefficients());
    }
    let layout = lb.build()?;

    // Contacts' run-time data.
    let nv: Vec<usize> = b.entities.iter().map(|e| e.model.nv).collect();
    let gains = (b.contact_gains.stiffness, b.contact_gains.damping);
    let imposed: &[usize] = cascade.as_ref().map_or(&[], |c| &c.1);
    // With the active set, an exact friction cone is its outer polyhedral approximation, refined at each step
    // (ADR 0022); with Clarabel, the cone itself.
    let cones_as_cuts = matches!(b.backend, BackendChoice::ActiveSet(_));
    let mut contacts = Vec::with_capacity(resolved.len());
    for (i, (p, spec)) in resolved.into_iter().zip(&b.contacts).enumerate() {
        contacts.push(ContactRt::new(
            i,
            p,
            spec,
            &layout,
            &nv,
            gains,
            b.kinematic_only,
            imposed,
            cones_as_cuts,
        )?);
    }

    // Entities' run-time data.
    let mut entities = Vec::with_capacity(b.entities.len());
    let (mut n_eq, mut n_in) = (0, 6 * contacts.len());
    for (e, spec) in b.entities.iter().enumerate() {
        let mut own: Vec<(usize, Side)> = Vec::new();
        for (c, rt) in contacts.iter().enumerate() {
            if rt.entity == e {
                own.push((c, Side::A));
            } else if rt.other.as_ref().is_some_and(|o| o.entity == e) {
                own.push((c, Side::B));
            }
        }
        let ids: Vec<usize> = own.iter().map(|&(c, _)| c).collect();
        let dynamics = DynamicsRows::new(&layout, e, &ids, spec.torque_limits.clone())?;
        if !b.kinematic_only {
            n_eq += dynamics.unactuated.nrows();
            n_in += dynamics.actuated.nrows();
        }
        let model = spec.model.clone();
        let damper = if b.dampers.iter().any(|d| d.index() == e) {
            Some(JointLimitDamper::new(&layout, e, &model, b.dt)?)
        } else {
            None
        };
        let centroidal = b.tasks.iter().any(|t| {
            matches!(t.kind, TaskKindSpec::Momentum { entity, .. } if r.entity(entity).is_ok_and(|i| i == e))
        });
        entities.push(EntityRt {
            data: Data::new(&model),
            scratch: EntityScratch::new(&model),
            m: Mat::zeros(model.nv, model.nv),
            b: vec![0.0; model.nv],
            dynamics,
            contacts: own,
            damper,
            centroidal,
            model,
        });
    }

    // CoM bound dampers.
    let mut com_dampers = Vec::with_capacity(b.com_dampers.len());
    for d in &b.com_dampers {
        let e = r.entity(d.entity)?;
        let mut support = Vec::with_capacity(d.support.len());
        let mut n_points = 0;
        for &c in &d.support {
            let c = r.contact(c)?;
            n_points += contacts[c].contact.n_points();
            support.push(c);
        }
        if n_points < 3 {
            return Err(ControllerError::InvalidSetting {
                what: "CoM bound damper",
                reason: "its support contacts have fewer than 3 points",
            });
        }
        let mut polygon = SupportPolygon::from_points(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])?;
        polygon.reserve(n_points);
        n_in += n_points;
        com_dampers.push(ComDamperRt {
            entity: e,
            support,
            damper: ComBoundDamper::new(&layout, e, n_points, d.params, b.dt)?,
            polygon,
            points: Vec::with_capacity(n_points),
            normals: Vec::with_capacity(n_points),
            offsets: Vec::with_capacity(n_points),
            dirty: true,
        });
    }

    // Collision avoidance.
    let geometry = |g: crate::GeometryId| index_of(&g, b.tag, b.geometries.len());
    let collisions = collision::Collisions::new(b, &r, geometry, &layout, &entities)?;
    n_in += collisions.len();

    // Tasks.
    let mut tasks = Vec::with_capacity(b.tasks.len());
    let mut max_rows = 0;
    for t in &b.tasks {
        let task = build_task(t, &r, &layout, &entities, contacts.len())?;
        max_rows = max_rows.max(task.kind.rows().nrows());
        tasks.push(task);
    }

    let cascade = match cascade {
        Some((e, map, stage)) => {
            let mut imposed = Vec::with_capacity(map.len());
            for &m in &map {
                imposed.push(BoundRows::new(&layout, VariableBlock::Acceleration(m))?);
            }
            Some(Cascade {
                entity: e,
                stage_map: map,
                stage: Box::new(stage),
                imposed,
            })
        }
        None => None,
    };

    let cone_sizes: Vec<usize> = contacts.iter().flat_map(|c| c.cones.iter().map(|_| 3)).collect();
    n_in += contacts
        .iter()
        .filter_map(|c| c.cuts.as_ref())
        .map(|cuts| cuts.rows.nrows())
        .sum::<usize>();
    let has_cuts = contacts.iter().any(|c| c.cuts.is_some());
    let cut_slots = contacts
        .iter()
        .filter_map(|c| c.cuts.as_ref())
        .map(|cuts| cuts.slots())
        .sum();
    let assembler = QpAssembler::with_cones(&layout, n_eq, n_in, &cone_sizes);
    let mut backend: Box<dyn QpBackend> = match &b.backend {
        BackendChoice::ActiveSet(s) => Box::new(ActiveSetBackend::new(s.clone())?),
        BackendChoice::Clarabel(s) => Box::new(ClarabelBackend::new(s.clone())?),
    };
    backend.setup(assembler.dims())?;

    let output = initial_output(b, &layout, &contacts, &tasks);
    let n = layout.n();
    Ok(Controller {
        tag: b.tag,
        layout,
        entities,
        contacts,
        tasks,
        com_dampers,
        collisions,
        cascade,
        assembler,
        backend,
        diagonal_regularisation: b.diagonal_regularisation,
        kinematic_only: b.kinematic_only,
        cost_scratch: vec![0.0; max_rows],
        output,
        tick_limit: None,
        backend_limit: match &b.backend {
            BackendChoice::ActiveSet(s) => s.time_limit,
            BackendChoice::Clarabel(_) => None,
        },
        has_cuts,
        cone_settings: ExactConeSettings::default(),
        cone_clock: 0,
        cone_x: vec![0.0; n],
        cone_rows: Vec::with_capacity(cut_slots),
    })
}

/// The output before the first step: every buffer at its size, the status `InvalidInput` (no step yet).
fn initial_output(
    b: &ControllerBuilder,
    layout: &VariableLayout,
    contacts: &[ContactRt],
    tasks: &[super::tasks::TaskRt],
) -> StepOutput {
    StepOutput {
        status: SolveStatus::InvalidInput,
        fallback: true,
        objective: f64::NAN,
        iterations: 0,
        primal_residual: 0.0,
        x: vec![0.0; layout.n()],
        entities: b
            .entities
            .iter()
            .map(|e| EntityOutput {
                name: e.name.clone(),
                acceleration: vec![0.0; e.model.nv],
                torques: vec![0.0; e.model.nv],
            })
            .collect(),
        contacts: b
            .contacts
            .iter()
            .zip(contacts)
            .map(|(s, c)| ContactOutput {
                name: s.name.clone(),
                active: c.active,
                coefficients: vec![0.0; c.contact.n_coefficients()],
                points_world: vec![Vec3::ZERO; c.contact.n_points()],
                point_forces_world: vec![Vec3::ZERO; c.contact.n_points()],
                wrench_world: Force::ZERO,
                reaction_world: Force::ZERO,
                wrench_contact: Force::ZERO,
                frame_placement: Se3::IDENTITY,
            })
            .collect(),
        collisions: b
            .avoidances
            .iter()
            .map(|p| collision::initial_output(&p.name))
            .collect(),
        cone_residual: 0.0,
        cone_rounds: 0,
        task_costs: tasks
            .iter()
            .map(|t| TaskCost {
                name: t.name.clone(),
                value: 0.0,
            })
            .collect(),
        timings: StepTimings::default(),
    }
}

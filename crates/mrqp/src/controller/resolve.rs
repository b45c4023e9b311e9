//! Resolution of a builder's description: handles to indices, frame names to frames, settings and names
//! checked, each error naming what is wrong.

use mrqp_dynamics::Model;
use mrqp_tasks::FrameState;

use crate::builder::ControllerBuilder;
use crate::error::ControllerError;
use crate::handle::{ContactId, EntityId, Handle};

/// Resolves handles and names against one builder.
pub(super) struct Resolver<'a> {
    pub(super) builder: &'a ControllerBuilder,
}

/// The index of handle `h` among `n` items of builder `tag`. Error: another builder's handle.
pub(super) fn index_of<H: Handle>(h: &H, tag: u32, n: usize) -> Result<usize, ControllerError> {
    let (index, builder) = h.parts();
    if builder != tag || index >= n {
        return Err(ControllerError::ForeignHandle { what: H::WHAT, index });
    }
    Ok(index)
}

impl<'a> Resolver<'a> {
    /// The entity's index.
    pub(super) fn entity(&self, e: EntityId) -> Result<usize, ControllerError> {
        index_of(&e, self.builder.tag, self.builder.entities.len())
    }
    /// The contact's index.
    pub(super) fn contact(&self, c: ContactId) -> Result<usize, ControllerError> {
        index_of(&c, self.builder.tag, self.builder.contacts.len())
    }
    /// The frame `frame` of entity `e` (an index). Error: the model has no such frame.
    pub(super) fn frame(&self, e: usize, frame: &str) -> Result<FrameState, ControllerError> {
        let spec = &self.builder.entities[e];
        frame_state(&spec.model, &spec.name, frame)
    }
    /// The index of the entity named `name`. Error: no such entity.
    pub(super) fn entity_named(&self, name: &str) -> Result<usize, ControllerError> {
        self.builder
            .entities
            .iter()
            .position(|e| e.name == name)
            .ok_or_else(|| ControllerError::UnknownEntity(name.to_string()))
    }

    /// The settings, the names (unique), the entities' actuation masks.
    pub(super) fn check(&self) -> Result<(), ControllerError> {
        let b = self.builder;
        if !(b.dt.is_finite() && b.dt > 0.0) {
            return Err(ControllerError::InvalidSetting {
                what: "dt",
                reason: "must be finite and > 0",
            });
        }
        let g = b.contact_gains;
        if !(g.stiffness.is_finite() && g.stiffness >= 0.0 && g.damping.is_finite() && g.damping >= 0.0) {
            return Err(ControllerError::InvalidSetting {
                what: "contact gains",
                reason: "must be finite and >= 0",
            });
        }
        if !(b.diagonal_regularisation.is_finite() && b.diagonal_regularisation >= 0.0) {
            return Err(ControllerError::InvalidSetting {
                what: "diagonal regularisation",
                reason: "must be finite and >= 0",
            });
        }
        if b.entities.is_empty() {
            return Err(ControllerError::InvalidSetting {
                what: "entities",
                reason: "a controller needs at least one entity",
            });
        }
        duplicates("entity", b.entities.iter().map(|e| e.name.as_str()))?;
        duplicates("contact", b.contacts.iter().map(|c| c.name.as_str()))?;
        duplicates("task", b.tasks.iter().map(|t| t.name.as_str()))?;
        duplicates("collision pair", b.avoidances.iter().map(|p| p.name.as_str()))?;
        for e in &b.entities {
            if e.actuated.len() != e.model.nv {
                return Err(ControllerError::InvalidEntity {
                    entity: e.name.clone(),
                    reason: "the actuation mask must have nv entries",
                });
            }
        }
        for &d in &b.dampers {
            self.entity(d)?;
        }
        Ok(())
    }
}

/// The frame `frame` of `model` (entity `entity`). Error: no such frame.
pub(super) fn frame_state(model: &Model, entity: &str, frame: &str) -> Result<FrameState, ControllerError> {
    if model.frame_id(frame).is_none() {
        return Err(ControllerError::UnknownFrame {
            entity: entity.to_string(),
            frame: frame.to_string(),
        });
    }
    Ok(FrameState::new(model, frame)?)
}

fn duplicates<'a>(what: &'static str, names: impl Iterator<Item = &'a str>) -> Result<(), ControllerError> {
    let names: Vec<&str> = names.collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(ControllerError::DuplicateName {
                what,
                name: n.to_string(),
            });
        }
    }
    Ok(())
}

//! Closed-loop simulation of several entities (robot, human, object) driven by the controller's output.
//!
//! The reference integrator is the one the paper used for the robot (section V: the QP's accelerations are
//! integrated twice) and the one mc_rtc's Tasks backend uses (RBDyn's Euler integration): for each entity,
//! with time step `Δt` and acceleration `v̇` (nv),
//!
//! ```text
//! q_{k+1} = q_k ⊕ (v_k Δt + ½ v̇ Δt²)        (on the configuration manifold, `mrqp_dynamics::integrate`)
//! v_{k+1} = v_k + v̇ Δt
//! ```
//!
//! which is exact for constant accelerations on vector spaces. Velocities stay in each joint's convention
//! (the free-flyer's in its local frame), so `v̇` is the QP's acceleration block as is.
//!
//! [`Simulator`] is the interface the scenarios use, so that an independent physics engine (`mrqp-mujoco`)
//! can replace [`KinematicIntegrator`]: it takes the controller's commands ([`EntityCommand`]: accelerations,
//! torques, a reference) and returns the next states. An engine is built from a [`World`], the
//! simulator-neutral description of what to simulate (entities and how each is driven, box soles, welds), and
//! reports what it measured ([`Measurements`]: grasp wrenches, centres of pressure, stray floor contacts).

mod world;

pub use world::{
    Drive, EntityCommand, Feedforward, Measurements, PdGains, ReferenceSource, SoleReading, SoleSpec, Weld,
    WeldReading, World, WorldEntity,
};

use std::sync::Arc;

use mrqp_dynamics::{DynamicsError, Model, integrate, normalize};

/// An error of the simulation: bad sizes, non-finite values, an unknown entity.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A state or command has the wrong size or value for its entity's model.
    #[error("entity '{entity}': {source}")]
    Dynamics {
        /// Entity name.
        entity: String,
        /// The underlying error.
        #[source]
        source: DynamicsError,
    },
    /// The number of commands does not match the number of entities.
    #[error("{got} acceleration vectors given for {expected} entities")]
    EntityCount {
        /// Entities in the simulator.
        expected: usize,
        /// Commands given.
        got: usize,
    },
    /// The time step is not positive and finite.
    #[error("time step {0} s must be positive and finite")]
    BadTimeStep(f64),
    /// No weld of that name in the world.
    #[error("no weld named '{0}' in the simulated world")]
    UnknownWeld(String),
    /// A world description the engine cannot simulate (with what to change).
    #[error("world description: {0}")]
    BadWorld(String),
    /// The engine could not be loaded or rejected the generated model (which step failed, and why).
    #[error("physics engine: {0}")]
    Engine(String),
    /// The simulation diverged (non-finite or exploding state); the state before the step is kept.
    #[error("the simulation diverged at t = {time_s:.3} s: {what}")]
    Diverged {
        /// Simulated time (s).
        time_s: f64,
        /// What was found.
        what: String,
    },
}

/// The state of one entity: configuration `q` (nq) and velocity `v` (nv).
#[derive(Clone, Debug, PartialEq)]
pub struct EntityState {
    /// Configuration (nq), Pinocchio conventions.
    pub q: Vec<f64>,
    /// Velocity (nv).
    pub v: Vec<f64>,
}

/// A closed-loop simulator of several entities.
pub trait Simulator {
    /// The entities' names, in order.
    fn entity_names(&self) -> &[String];
    /// The current states, in entity order.
    fn states(&self) -> &[EntityState];
    /// Simulated time (s).
    fn time(&self) -> f64;
    /// Advances by `dt` (s) with the commanded accelerations `accelerations[e]` (nv of entity `e`).
    fn step(&mut self, accelerations: &[&[f64]], dt: f64) -> Result<(), SimError>;
    /// Advances by `dt` (s) with the controller's full commands, one per entity (an integrator of the QP's
    /// own accelerations uses the accelerations only).
    fn step_with(&mut self, commands: &[EntityCommand<'_>], dt: f64) -> Result<(), SimError>;
    /// Makes or breaks the weld `name` of the [`World`] (a grasp). Simulators without physical attachments
    /// (the kinematic integrator, where the QP's contacts are the attachments) accept and ignore it.
    fn set_weld_active(&mut self, name: &str, active: bool) -> Result<(), SimError> {
        let _ = (name, active);
        Ok(())
    }
    /// What the last step measured (`None` for simulators that measure nothing beyond the states).
    fn measurements(&self) -> Option<&Measurements> {
        None
    }
}

/// The reference integrator: integrates each entity's commanded acceleration on its configuration manifold
/// (see the crate docs). Allocation-free after construction.
#[derive(Clone, Debug)]
pub struct KinematicIntegrator {
    names: Vec<String>,
    models: Vec<Arc<Model>>,
    states: Vec<EntityState>,
    scratch_dq: Vec<Vec<f64>>,
    scratch_q: Vec<Vec<f64>>,
    time: f64,
}

impl KinematicIntegrator {
    /// A simulator of the given entities, each `(name, model, initial state)`. Checks sizes, finiteness and
    /// unit quaternions of the initial states.
    pub fn new(entities: Vec<(String, Arc<Model>, EntityState)>) -> Result<Self, SimError> {
        let mut names = Vec::new();
        let mut models = Vec::new();
        let mut states = Vec::new();
        let mut scratch_dq = Vec::new();
        let mut scratch_q = Vec::new();
        for (name, model, state) in entities {
            let err = |source| SimError::Dynamics {
                entity: name.clone(),
                source,
            };
            let mut q_check = vec![0.0; model.nq];
            // `integrate` with zero velocity validates q (length, finiteness, unit quaternions).
            integrate(&model, &state.q, &vec![0.0; model.nv], &mut q_check).map_err(err)?;
            if state.v.len() != model.nv {
                return Err(err(DynamicsError::WrongLength {
                    what: "v",
                    expected: model.nv,
                    got: state.v.len(),
                }));
            }
            if let Some((index, &value)) = state.v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(err(DynamicsError::NonFinite {
                    what: "v",
                    index,
                    value,
                }));
            }
            scratch_dq.push(vec![0.0; model.nv]);
            scratch_q.push(vec![0.0; model.nq]);
            names.push(name);
            models.push(model);
            states.push(state);
        }
        Ok(KinematicIntegrator {
            names,
            models,
            states,
            scratch_dq,
            scratch_q,
            time: 0.0,
        })
    }

    /// The model of entity `e`.
    pub fn model(&self, e: usize) -> &Model {
        &self.models[e]
    }
}

impl Simulator for KinematicIntegrator {
    fn entity_names(&self) -> &[String] {
        &self.names
    }
    fn states(&self) -> &[EntityState] {
        &self.states
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn step(&mut self, accelerations: &[&[f64]], dt: f64) -> Result<(), SimError> {
        self.advance(accelerations.len(), |e| accelerations[e], dt)
    }
    fn step_with(&mut self, commands: &[EntityCommand<'_>], dt: f64) -> Result<(), SimError> {
        self.advance(commands.len(), |e| commands[e].acceleration, dt)
    }
}

impl KinematicIntegrator {
    /// One integration step with the acceleration of entity `e` given by `acc(e)` (`n` commands).
    fn advance<'a>(&mut self, n: usize, acc: impl Fn(usize) -> &'a [f64], dt: f64) -> Result<(), SimError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(SimError::BadTimeStep(dt));
        }
        if n != self.states.len() {
            return Err(SimError::EntityCount {
                expected: self.states.len(),
                got: n,
            });
        }
        // Validate every command before changing any state, so a failed step leaves the simulator unchanged.
        for e in 0..n {
            let a = acc(e);
            let nv = self.models[e].nv;
            let err = |source| SimError::Dynamics {
                entity: self.names[e].clone(),
                source,
            };
            if a.len() != nv {
                return Err(err(DynamicsError::WrongLength {
                    what: "acceleration",
                    expected: nv,
                    got: a.len(),
                }));
            }
            if let Some((index, &value)) = a.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(err(DynamicsError::NonFinite {
                    what: "acceleration",
                    index,
                    value,
                }));
            }
        }
        for e in 0..n {
            let a = acc(e);
            let model = &self.models[e];
            let state = &mut self.states[e];
            let dq = &mut self.scratch_dq[e];
            for k in 0..model.nv {
                dq[k] = state.v[k] * dt + 0.5 * a[k] * dt * dt;
            }
            let q_next = &mut self.scratch_q[e];
            let name = &self.names[e];
            integrate(model, &state.q, dq, q_next).map_err(|source| SimError::Dynamics {
                entity: name.clone(),
                source,
            })?;
            normalize(model, q_next).map_err(|source| SimError::Dynamics {
                entity: name.clone(),
                source,
            })?;
            state.q.copy_from_slice(q_next);
            for k in 0..model.nv {
                state.v[k] += a[k] * dt;
            }
        }
        self.time += dt;
        Ok(())
    }
}

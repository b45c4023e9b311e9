//! Models for the builder, at set-up time (these functions read files and allocate; none is for the tick):
//! a robot from the model cache that `cargo xtask models` fills ([`load_robot`]) or from a URDF file
//! ([`load_urdf`]), a generated human ([`human_model`]), and where a frame is at a configuration
//! ([`frame_world_placement`], for placing entities and choosing targets).
//!
//! ```
//! let robot = mrqp::load_robot("jvrc1")?; // after `cargo xtask models`
//! let mut q = vec![0.0; robot.nq];
//! mrqp::dynamics::neutral(&robot, &mut q)?;
//! let ankle = mrqp::frame_world_placement(&robot, &q, "L_ANKLE_P_S")?; // world_from_frame
//! assert!(ankle.translation.y > 0.0); // the left ankle, on the left (+y)
//! # Ok::<(), mrqp::LoadError>(())
//! ```

use std::path::Path;
use std::sync::Arc;

use mrqp_dynamics::spatial::Se3;
use mrqp_dynamics::{Data, DynamicsError, Model, ModelError, RootJoint};
use mrqp_human::{HumanError, HumanModel, HumanParams};
use mrqp_models::ModelCacheError;
use mrqp_urdf::UrdfError;

/// Why a model cannot be loaded or queried; each variant carries the underlying error, which names the file,
/// line, link, joint or frame.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// The model is not in the cache (the message says which command fills it).
    #[error(transparent)]
    Cache(#[from] ModelCacheError),
    /// The URDF cannot be read or is malformed (file, line and column; boxed, it is large).
    #[error(transparent)]
    Urdf(Box<UrdfError>),
    /// The human parameters are out of range.
    #[error(transparent)]
    Human(#[from] HumanError),
    /// The model does not compile.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The configuration is not the model's (size, non-finite, non-unit quaternion).
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The model has no frame of that name.
    #[error("model `{model}` has no frame `{frame}`")]
    UnknownFrame {
        /// The model's name.
        model: String,
        /// The name asked for.
        frame: String,
    },
}

impl From<UrdfError> for LoadError {
    fn from(e: UrdfError) -> Self {
        LoadError::Urdf(Box::new(e))
    }
}

/// The cached model `name` (`jvrc1`, `talos`, `g1`, ...; [`mrqp_models::urdf_path`]) on a free-flyer root
/// joint (`q[0..7] = [x, y, z, qx, qy, qz, qw]`, m and unit quaternion), as Pinocchio's
/// `buildModel(urdf, JointModelFreeFlyer())` orders it.
pub fn load_robot(name: &str) -> Result<Arc<Model>, LoadError> {
    load_urdf(mrqp_models::urdf_path(name)?, RootJoint::FreeFlyer)
}

/// The model of a URDF file with the given root joint (free flyer for a humanoid, fixed for an arm).
pub fn load_urdf(path: impl AsRef<Path>, root: RootJoint) -> Result<Arc<Model>, LoadError> {
    Ok(Arc::new(Model::compile(&mrqp_urdf::load_file(path, root)?.spec)?))
}

/// The generated human (Xsens MVN segments, de Leva's mass distribution) and its compiled model
/// (`nq = 73`, `nv = 72`: a free-flyer pelvis and 22 joints of 3 revolute DoF). The [`HumanModel`] gives the
/// standing configuration ([`mrqp_human::standing_configuration`]) and the soles' and palms' surfaces.
pub fn human_model(params: &HumanParams) -> Result<(HumanModel, Arc<Model>), LoadError> {
    let human = mrqp_human::build_human(params)?;
    let model = Arc::new(Model::compile(&human.spec)?);
    Ok((human, model))
}

/// The placement `world_from_frame` of `model`'s frame `frame` at configuration `q` (`nq`), by one forward
/// kinematics pass.
pub fn frame_world_placement(model: &Model, q: &[f64], frame: &str) -> Result<Se3, LoadError> {
    let id = model.frame_id(frame).ok_or_else(|| LoadError::UnknownFrame {
        model: model.name.clone(),
        frame: frame.to_owned(),
    })?;
    let mut data = Data::new(model);
    mrqp_dynamics::forward_kinematics(model, &mut data, q)?;
    mrqp_dynamics::update_frame_placements(model, &mut data);
    Ok(mrqp_dynamics::frame_placement(model, &data, id)?)
}

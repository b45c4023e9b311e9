//! Column names of a run log (`log.csv`): an entity's configuration and velocity named after its joints. The
//! scenario runner writes these names and the replay reads them, so the rule lives here, in one place.

use mrqp_dynamics::{JointType, Model, configuration_names, velocity_names};

/// The log columns of `entity`'s configuration `q` then its velocity `v` (`model.nq + model.nv` names, in
/// the order of `q` and `v`): `<entity>_q_<coordinate>` and `<entity>_v_<coordinate>`, the coordinate names of
/// [`mrqp_dynamics::configuration_names`] / [`mrqp_dynamics::velocity_names`], except that a free-flyer root
/// joint is called `base` whatever its URDF name:
///
/// | joint | `q` columns | `v` columns |
/// |---|---|---|
/// | free flyer of the root | `<e>_q_base_x`, `_y`, `_z`, `_qx`, `_qy`, `_qz`, `_qw` | `<e>_v_base_vx`, `_vy`, `_vz`, `_wx`, `_wy`, `_wz` (base frame) |
/// | spherical `J` | `<e>_q_J_qx`, `_qy`, `_qz`, `_qw` | `<e>_v_J_wx`, `_wy`, `_wz` |
/// | revolute or prismatic `J` | `<e>_q_J` | `<e>_v_J` |
/// | unbounded revolute `J` | `<e>_q_J_cos`, `<e>_q_J_sin` | `<e>_v_J` |
///
/// e.g. `jvrc1_q_L_HIP_P` and `jvrc1_v_L_HIP_P` for JVRC-1's left hip pitch, `human_q_jL5S1_qx` for the
/// generated human, `pole_q_base_z` for the pole's height.
///
/// ```
/// use mrqp_dynamics::{InertialSpec, Model, ModelSpec};
/// let spec = ModelSpec::rigid_body("pole", "pole", InertialSpec::solid_cylinder_y(5.0, 0.015, 1.0));
/// let model = Model::compile(&spec)?;
/// let columns = mrqp_replay::state_columns("pole", &model);
/// assert_eq!(columns[0], "pole_q_base_x");
/// assert_eq!(columns[7], "pole_v_base_vx");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn state_columns(entity: &str, model: &Model) -> Vec<String> {
    // The root free-flyer's coordinates are the first 7 of q and 6 of v (its joint is joint 1).
    let root = match model.joints.get(1) {
        Some(JointType::FreeFlyer) => Some(model.names[1].as_str()),
        _ => None,
    };
    let column = |kind: &str, i: usize, n_root: usize, coordinate: String| -> String {
        match root.and_then(|r| coordinate.strip_prefix(r)) {
            Some(rest) if i < n_root => format!("{entity}_{kind}_base{rest}"),
            _ => format!("{entity}_{kind}_{coordinate}"),
        }
    };
    let q = (configuration_names(model).into_iter().enumerate()).map(|(i, c)| column("q", i, 7, c));
    let v = (velocity_names(model).into_iter().enumerate()).map(|(i, c)| column("v", i, 6, c));
    q.chain(v).collect()
}

//! Column names of a run log: an entity's configuration and velocity named after its joints.

use mrqp_dynamics::{JointType, Model};

/// The log columns of `entity`'s configuration `q` then its velocity `v` (`model.nq + model.nv` names, in
/// the order of `q` and `v`), named after the joints:
///
/// | joint | `q` columns | `v` columns |
/// |---|---|---|
/// | free flyer of the root | `<e>_q_base_x`, `_y`, `_z`, `_qx`, `_qy`, `_qz`, `_qw` | `<e>_v_base_vx`, `_vy`, `_vz`, `_wx`, `_wy`, `_wz` (base frame) |
/// | spherical `J` | `<e>_q_J_qx`, `_qy`, `_qz`, `_qw` | `<e>_v_J_wx`, `_wy`, `_wz` |
/// | revolute or prismatic `J` | `<e>_q_J` | `<e>_v_J` |
/// | unbounded revolute `J` | `<e>_q_J_cos`, `<e>_q_J_sin` | `<e>_v_J` |
///
/// e.g. `jvrc1_q_L_HIP_P` and `jvrc1_v_L_HIP_P` for JVRC-1's left hip pitch, `human_q_jL5S1_rotx` for the
/// generated human, `pole_q_base_z` for the pole's height (conventions: `docs/conventions.md`).
///
/// ```
/// use mrqp_dynamics::{InertialSpec, Model, ModelSpec};
/// let spec = ModelSpec::rigid_body("pole", "pole", InertialSpec::solid_cylinder_y(5.0, 0.015, 1.0));
/// let model = Model::compile(&spec)?;
/// let columns = mrqp_scenario::report::state_columns("pole", &model);
/// assert_eq!(columns[0], "pole_q_base_x");
/// assert_eq!(columns[7], "pole_v_base_vx");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn state_columns(entity: &str, model: &Model) -> Vec<String> {
    let mut q = vec![String::new(); model.nq];
    let mut v = vec![String::new(); model.nv];
    for j in 1..model.njoints {
        let name = if j == 1 && model.joints[j] == JointType::FreeFlyer {
            "base"
        } else {
            model.names[j].as_str()
        };
        let (q_parts, v_parts): (&[&str], &[&str]) = match model.joints[j] {
            JointType::FreeFlyer => (
                &["_x", "_y", "_z", "_qx", "_qy", "_qz", "_qw"],
                &["_vx", "_vy", "_vz", "_wx", "_wy", "_wz"],
            ),
            JointType::Spherical => (&["_qx", "_qy", "_qz", "_qw"], &["_wx", "_wy", "_wz"]),
            JointType::RevoluteUnbounded(_) => (&["_cos", "_sin"], &[""]),
            JointType::Revolute(_) | JointType::Prismatic(_) => (&[""], &[""]),
        };
        for (k, part) in q_parts.iter().enumerate() {
            if let Some(c) = q.get_mut(model.idx_q[j] + k) {
                *c = format!("{entity}_q_{name}{part}");
            }
        }
        for (k, part) in v_parts.iter().enumerate() {
            if let Some(c) = v.get_mut(model.idx_v[j] + k) {
                *c = format!("{entity}_v_{name}{part}");
            }
        }
    }
    q.extend(v);
    q
}

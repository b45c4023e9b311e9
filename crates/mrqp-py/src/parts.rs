//! What the scenario runner's one definition of the three-entity system (`mrqp_scenario::run`'s
//! `controller_builder` on its `Models`) is made of, as plain Python data read from the Rust side: the
//! entity names, the contact surfaces (points in their frames and contact frame), the feet's friction, the
//! tuning, the collision geometries and damper, the grasps. `Controller._system_parts()` returns it for a
//! scenario's controller, so that a test (or a user) builds the same system from `ControllerBuilder` calls
//! on the same models and states, without a second copy of the runner's numbers.

use mrqp::ContactSurface;
use mrqp_scenario::run::{
    COLLISION_DAMPER, Friction, GRASP_CONTACTS, HUMAN, HUMAN_PALMS, HUMAN_SOLES, InitialStates, MU, Method,
    Models, POLE, Tuning, collision_parts,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::builder::PyGeometry;
use crate::dynamics::PySe3;
use crate::errors::rust_err;

/// A surface as `{"points": [[x, y, z], ...] (m, in its frame), "placement": SE3 (frame <- contact)}`.
fn surface<'py>(py: Python<'py>, s: &ContactSurface) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let pts: Vec<[f64; 3]> = s.points().iter().map(|p| [p.x, p.y, p.z]).collect();
    d.set_item("points", pts)?;
    d.set_item("placement", Py::new(py, PySe3(*s.link_from_contact()))?)?;
    Ok(d)
}

fn tuning<'py>(py: Python<'py>, t: &Tuning) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("human_weight", t.human_weight)?;
    d.set_item("human_stiffness", t.human_stiffness)?;
    d.set_item("robot_com_weight", t.robot_com_weight)?;
    d.set_item("robot_com_stiffness", t.robot_com_stiffness)?;
    d.set_item("robot_posture_weight", t.robot_posture_weight)?;
    d.set_item("robot_posture_stiffness", t.robot_posture_stiffness)?;
    d.set_item("robot_hand_weight", t.robot_hand_weight)?;
    d.set_item("robot_hand_stiffness", t.robot_hand_stiffness)?;
    d.set_item("force_regularisation", t.force_regularisation)?;
    d.set_item("grasp_force_time_constant_s", t.grasp_force_time_constant_s)?;
    d.set_item("contact_stiffness", t.contact_gains.stiffness)?;
    d.set_item("contact_damping", t.contact_gains.damping)?;
    let friction = match t.friction {
        Friction::Linearised => "linearised",
        Friction::Exact => "exact",
    };
    d.set_item("friction", friction)?;
    Ok(d)
}

/// The parts of the system `controller_builder(m, method, dt, first.q_human, first.grips_in_pole, t)`
/// builds (see the module docs).
pub(crate) fn system_parts(
    py: Python<'_>,
    m: &Models,
    method: Method,
    first: &InitialStates,
    t: &Tuning,
) -> PyResult<Py<PyDict>> {
    let d = PyDict::new(py);
    d.set_item("method", method.name())?;
    d.set_item("robot", m.profile.name.to_string())?;
    d.set_item("human", HUMAN)?;
    d.set_item("pole", POLE)?;
    d.set_item("mu", MU)?;
    d.set_item("tuning", tuning(py, t)?)?;
    let feet = PyDict::new(py);
    for f in m.profile.feet.iter() {
        feet.set_item(f.to_string(), surface(py, &m.robot_sole(f).map_err(rust_err)?)?)?;
    }
    d.set_item("robot_feet", feet)?;
    let palms: Vec<String> = m.profile.palm_frames().iter().map(|p| p.to_string()).collect();
    d.set_item("robot_palms", palms)?;
    let soles = PyDict::new(py);
    for s in HUMAN_SOLES {
        soles.set_item(s, surface(py, &m.human_sole(s).map_err(rust_err)?)?)?;
    }
    d.set_item("human_soles", soles)?;
    d.set_item("human_palms", HUMAN_PALMS.to_vec())?;
    d.set_item("grip", surface(py, &m.grip_surface().map_err(rust_err)?)?)?;
    let grips: Vec<[f64; 3]> = first.grips_in_pole.iter().map(|g| [g.x, g.y, g.z]).collect();
    d.set_item("grips_in_pole", grips)?;
    d.set_item("grasp_contacts", GRASP_CONTACTS.to_vec())?;
    let mut parts = Vec::new();
    for p in collision_parts(&m.profile).map_err(rust_err)? {
        let g = Py::new(py, PyGeometry(p.geometry.clone()))?;
        parts.push((p.on_robot, p.frame.to_string(), p.name.to_string(), g));
    }
    d.set_item("collision_parts", parts)?;
    let damper = PyDict::new(py);
    damper.set_item("interaction", COLLISION_DAMPER.interaction)?;
    damper.set_item("security", COLLISION_DAMPER.security)?;
    damper.set_item("damping", COLLISION_DAMPER.damping)?;
    damper.set_item("damping_offset", COLLISION_DAMPER.damping_offset)?;
    d.set_item("collision_damper", damper)?;
    d.set_item("q_robot", m.q_robot.clone())?;
    Ok(d.unbind())
}

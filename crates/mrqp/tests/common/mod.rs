//! JVRC-1 standing on two feet: model, standing configuration, controller.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions
#![allow(dead_code)]

use std::sync::Arc;

use mrqp::dynamics::{
    Data, JointType, RootJoint, center_of_mass, frame_placement, neutral, update_frame_placements,
};
use mrqp::{
    ComTask, ContactGains, ContactId, ContactKind, ContactSpec, ContactSurface, Controller,
    ControllerBuilder, EntityId, EntitySpec, Gains, Model, PostureTask, Se3, TaskId, TaskSpec, Vec3,
};

pub const ROBOT: &str = "jvrc1";
pub const FEET: [&str; 2] = ["L_ANKLE_P_S", "R_ANKLE_P_S"];
/// Sole rectangle (mc_rtc's JVRC-1 values): 0.2 m × 0.08 m, centred under the ankle.
pub const SOLE_HALF: (f64, f64) = (0.1, 0.04);
/// Height of the sole plane below the ankle pitch frame. The cached URDF has only meshes (not in the
/// cache) as foot geometry, so this is the assumed JVRC-1 ankle height; the base is then placed so that
/// the sole plane is at z = 0.
pub const SOLE_DEPTH: f64 = 0.1;
pub const MU: f64 = 0.7;

pub fn jvrc1() -> Arc<Model> {
    let path = mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}"));
    let spec = mrqp_urdf::load_file(&path, RootJoint::FreeFlyer).unwrap().spec;
    Arc::new(Model::compile(&spec).unwrap())
}

pub fn set_joint(model: &Model, q: &mut [f64], name: &str, value: f64) {
    let j = model.joint_id(name).unwrap_or_else(|| panic!("no joint {name}"));
    q[model.idx_q[j]] = value;
}

/// The sole corners in the ankle frame.
pub fn sole_surface() -> ContactSurface {
    ContactSurface::rectangle(
        SOLE_HALF.0,
        SOLE_HALF.1,
        Se3::from_translation(Vec3::new(0.0, 0.0, -SOLE_DEPTH)),
    )
    .unwrap()
}

/// A standing configuration with bent knees: every 1-DoF joint at 0 moved 5 % of its range inside its
/// limits, legs at hip pitch −0.3, knee 0.6, ankle pitch −0.3 (all pitch axes parallel: the soles stay
/// parallel to the pelvis), base upright and placed so that the soles are on z = 0, centred on x = y = 0.
pub fn standing(model: &Model) -> Vec<f64> {
    let mut q = vec![0.0; model.nq];
    neutral(model, &mut q).unwrap();
    for j in 1..model.njoints {
        if let JointType::Revolute(_) | JointType::Prismatic(_) = model.joints[j] {
            let iq = model.idx_q[j];
            let (lo, up) = (model.lower_position_limit[iq], model.upper_position_limit[iq]);
            let m = 0.05 * (up - lo);
            q[iq] = 0.0f64.clamp(lo + m, up - m);
        }
    }
    for side in ["L", "R"] {
        set_joint(model, &mut q, &format!("{side}_HIP_P"), -0.3);
        set_joint(model, &mut q, &format!("{side}_KNEE"), 0.6);
        set_joint(model, &mut q, &format!("{side}_ANKLE_P"), -0.3);
    }
    let mut data = Data::new(model);
    let soles = sole_centres(model, &mut data, &q);
    let mid = (soles[0] + soles[1]) * 0.5;
    q[0] -= mid.x;
    q[1] -= mid.y;
    q[2] -= mid.z;
    q
}

/// World positions of the two sole centres at `q`.
pub fn sole_centres(model: &Model, data: &mut Data, q: &[f64]) -> [Vec3; 2] {
    center_of_mass(model, data, q, None, None).unwrap();
    update_frame_placements(model, data);
    FEET.map(|f| {
        let p = frame_placement(model, data, model.frame_id(f).unwrap()).unwrap();
        p.act_point(Vec3::new(0.0, 0.0, -SOLE_DEPTH))
    })
}

/// World placements of the two ankle frames at `q`.
pub fn foot_placements(model: &Model, data: &mut Data, q: &[f64]) -> [Se3; 2] {
    center_of_mass(model, data, q, None, None).unwrap();
    update_frame_placements(model, data);
    FEET.map(|f| frame_placement(model, data, model.frame_id(f).unwrap()).unwrap())
}

pub fn com(model: &Model, data: &mut Data, q: &[f64]) -> Vec3 {
    center_of_mass(model, data, q, None, None).unwrap()
}

/// The standing controller's description and the handles of what it holds.
pub struct Standing {
    pub builder: ControllerBuilder,
    pub robot: EntityId,
    pub com: TaskId<ComTask>,
    pub posture: TaskId<PostureTask>,
    /// Left foot, right foot (the frames of [`FEET`], in that order).
    pub feet: [ContactId; 2],
}

/// The standing controller: CoM task (K_p 20, weight 1000), posture (K_p 10, weight 1, joints only),
/// force regularisation (1e-5), dynamics with the model's torque limits, both feet as unilateral
/// contacts (4 corners × 4 generators, μ = 0.7), contact gains K_p 100, K_d 20, joint-limit dampers.
pub fn standing_builder(model: &Arc<Model>, q0: &[f64], com_target: Vec3, dt: f64) -> Standing {
    standing_builder_for(EntitySpec::robot(ROBOT, model.clone()), q0, com_target, dt)
}

/// [`standing_builder`] with an explicit entity description (e.g. other torque limits).
pub fn standing_builder_for(spec: EntitySpec, q0: &[f64], com_target: Vec3, dt: f64) -> Standing {
    standing_builder_with_feet(spec, q0, com_target, dt, ContactKind::unilateral(MU, 4).unwrap())
}

/// [`standing_builder_for`] with the feet's contact kind `feet` (e.g. the exact friction cone).
pub fn standing_builder_with_feet(
    spec: EntitySpec,
    q0: &[f64],
    com_target: Vec3,
    dt: f64,
    feet: ContactKind,
) -> Standing {
    let mut b = ControllerBuilder::new(dt);
    let robot = b.add_entity(spec);
    let com = b.add_task(TaskSpec::com(
        "com",
        robot,
        com_target,
        Gains::critically_damped(20.0).unwrap(),
        1000.0,
    ));
    let posture = b.add_task(TaskSpec::posture(
        "posture",
        robot,
        q0.to_vec(),
        true,
        Gains::critically_damped(10.0).unwrap(),
        1.0,
    ));
    b.add_task(TaskSpec::force_regularisation("forces", 1e-5));
    b.add_joint_limit_dampers(robot);
    b.contact_gains(ContactGains {
        stiffness: 100.0,
        damping: 20.0,
    });
    let feet = [("left_foot", FEET[0]), ("right_foot", FEET[1])].map(|(name, frame)| {
        b.add_contact(ContactSpec::with_environment(
            name,
            robot,
            frame,
            sole_surface(),
            feet.clone(),
        ))
    });
    Standing {
        builder: b,
        robot,
        com,
        posture,
        feet,
    }
}

/// The CoM target used by the tests: over the middle of the two soles, 1 cm below the standing CoM.
pub fn com_target(model: &Model, q0: &[f64]) -> Vec3 {
    let mut data = Data::new(model);
    let c = com(model, &mut data, q0);
    let s = sole_centres(model, &mut data, q0);
    let mid = (s[0] + s[1]) * 0.5;
    Vec3::new(mid.x + 0.01, mid.y, c.z - 0.01)
}

pub fn standing_controller(dt: f64) -> (Arc<Model>, Vec<f64>, Controller) {
    let model = jvrc1();
    let q0 = standing(&model);
    let target = com_target(&model, &q0);
    let c = standing_builder(&model, &q0, target, dt).builder.build().unwrap();
    (model, q0, c)
}
/// A kinematic integrator over `(name, model, q)` entities, all at rest.
pub fn at_rest(entities: &[(&str, &Arc<Model>, &[f64])]) -> mrqp_sim::KinematicIntegrator {
    let list = entities
        .iter()
        .map(|(name, model, q)| {
            let state = mrqp_sim::EntityState {
                q: q.to_vec(),
                v: vec![0.0; model.nv],
            };
            (name.to_string(), Arc::clone(model), state)
        })
        .collect();
    mrqp_sim::KinematicIntegrator::new(list).unwrap()
}

//! The page's "collision geometry" layer: each [`CollisionShape`] as a three.js mesh fixed in a drawn link.
//!
//! A shape on frame `F` of joint `j` is drawn as a child of a drawn link `L` of the same joint (a link is
//! added to the entity's drawn links when joint `j`'s body has none), so it needs no data per display frame:
//! `L_from_mesh = (j_from_L)⁻¹ · j_from_F · F_from_shape · shape_from_mesh`, where `shape_from_mesh` is the
//! identity for a sphere or a box and, for a capsule, the segment's midpoint with three.js's capsule axis
//! (its `y`) turned onto `b − a`. The page also carries `F_from_mesh`, so that a check can place the mesh from
//! the forward kinematics of `F` alone, independently of `L`, and `L_from_F` for a frame that only the run's
//! model has (an operational frame added to the URDF's, such as a palm).

use mrqp_dynamics::spatial::{Quat, Se3, Vec3};
use mrqp_dynamics::{FrameId, FrameKind};
use serde_json::{Value, json};

use crate::frames::pose7;
use crate::{CollisionKind, CollisionShape, Entity, ReplayError};

/// The rotation turning the unit `y` axis onto the unit vector `d`.
fn y_onto(d: Vec3) -> Quat {
    let c = Vec3::Y.dot(d);
    if c < -1.0 + 1e-12 {
        return Quat::from_axis_angle(Vec3::X, std::f64::consts::PI);
    }
    let axis = Vec3::Y.cross(d);
    let s = axis.norm();
    if s < 1e-12 {
        return Quat::IDENTITY;
    }
    Quat::from_axis_angle(axis * (1.0 / s), s.atan2(c))
}

/// The page's description of `entity`'s collision shapes (`shapes` filtered by entity), attaching each to a
/// drawn link of its frame's joint and adding that joint's body to `links` when none is drawn.
pub(crate) fn collision_meta(
    entity: &Entity,
    shapes: &[CollisionShape],
    links: &mut Vec<(String, FrameId)>,
) -> Result<Vec<Value>, ReplayError> {
    let model = entity.model;
    let mut out = Vec::new();
    for c in shapes.iter().filter(|c| c.entity == entity.name) {
        let unknown = |what: &str| {
            ReplayError::Input(format!(
                "collision shape {} is on frame {} of {}, {what}",
                c.name, c.frame, entity.name
            ))
        };
        let f = model
            .frame_id(&c.frame)
            .ok_or_else(|| unknown("which its model does not have"))?;
        let joint = model.frames[f].parent_joint;
        let link = match links.iter().find(|(_, l)| model.frames[*l].parent_joint == joint) {
            Some((name, l)) => (name.clone(), *l),
            None => {
                let l = (model.frames.iter())
                    .position(|x| x.kind == FrameKind::Body && x.parent_joint == joint)
                    .ok_or_else(|| unknown("whose joint has no body frame"))?;
                links.push((model.frames[l].name.clone(), l));
                (model.frames[l].name.clone(), l)
            }
        };
        let (shape_from_mesh, params) = match c.kind {
            CollisionKind::Sphere { radius } => (Se3::IDENTITY, json!({"kind": "sphere", "radius": radius})),
            CollisionKind::Box { half_extents: h } => (
                Se3::IDENTITY,
                json!({"kind": "box", "size": [2.0 * h[0], 2.0 * h[1], 2.0 * h[2]]}),
            ),
            CollisionKind::Capsule { a, b, radius } => {
                let (a, b) = (Vec3::new(a[0], a[1], a[2]), Vec3::new(b[0], b[1], b[2]));
                let d = b - a;
                let length = d.norm();
                let q = if length > 0.0 {
                    y_onto(d * (1.0 / length))
                } else {
                    y_onto(Vec3::Y)
                };
                (
                    Se3::from_quat(&q, (a + b) * 0.5),
                    json!({"kind": "capsule", "radius": radius, "length": length}),
                )
            }
        };
        let frame_from_mesh = c.frame_from_shape * shape_from_mesh;
        let joint_from_mesh = model.frames[f].joint_from_frame * frame_from_mesh;
        let link_from_frame =
            (model.frames[link.1].joint_from_frame).inv_mul(&model.frames[f].joint_from_frame);
        let link_from_mesh = model.frames[link.1].joint_from_frame.inv_mul(&joint_from_mesh);
        let mut v = params;
        v["name"] = json!(c.name);
        v["frame"] = json!(c.frame);
        v["link"] = json!(link.0);
        v["link_from_mesh"] = json!(pose7(&link_from_mesh));
        v["frame_from_mesh"] = json!(pose7(&frame_from_mesh));
        // For a check whose model has no frame `F` (an operational frame added to the URDF's model).
        v["link_from_frame"] = json!(pose7(&link_from_frame));
        out.push(v);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_capsule_axis_is_turned_onto_the_segment() {
        for d in [
            Vec3::X,
            Vec3::Y,
            Vec3::Y * -1.0,
            Vec3::new(0.3, -0.4, 0.866).normalized(),
        ] {
            let got = y_onto(d).rotate(Vec3::Y);
            assert!((got - d).norm() < 1e-12, "{d:?} -> {got:?}");
        }
    }
}

//! The exact (second-order) friction cone option: JVRC-1 on two feet with `ContactKind::UnilateralSoc`,
//! solved by Clarabel. Physics is checked by RNEA, every point force lies in its exact cone, and with a
//! sideways-diagonal CoM demand beyond what friction allows the exact cone lets the feet push harder than the
//! inscribed four-sided pyramid of the same μ (whose diagonal reach is μ/√2).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use mrqp::dynamics::{Data, forward_kinematics, rnea_with_external_forces};
use mrqp::spatial::Force;
use mrqp::{
    BackendChoice, ClarabelSettings, ContactId, ContactKind, ControllerError, EntityInput, EntitySpec, Gains,
    Model, StepOutput, TaskSpec, Vec3,
};

/// Low friction so that the demand saturates it.
const MU_LOW: f64 = 0.2;
const DT: f64 = 0.005;

/// One step from standing at rest with the CoM task pulled 5 cm diagonally (K_p 400: ~20 m/s² demanded,
/// far beyond μ g ≈ 2 m/s²), feet of kind `feet`, Clarabel (tight); the controller and its feet.
fn diagonal_push(
    model: &std::sync::Arc<Model>,
    q0: &[f64],
    feet: ContactKind,
) -> (StepOutput, mrqp::Controller, [ContactId; 2]) {
    let mut target = com_target(model, q0);
    target.x += 0.05;
    target.y += 0.05;
    let mut st = standing_builder_with_feet(EntitySpec::robot(ROBOT, model.clone()), q0, target, DT, feet);
    st.builder.add_task(TaskSpec::com(
        "push",
        st.robot,
        target,
        Gains::critically_damped(400.0).unwrap(),
        1e4,
    ));
    st.builder
        .backend(BackendChoice::Clarabel(ClarabelSettings::tight()))
        .diagonal_regularisation(1e-10);
    let mut c = st.builder.build().unwrap();
    let v = vec![0.0; model.nv];
    let out = c.step(&[EntityInput::new(q0, &v)]).unwrap().clone();
    (out, c, st.feet)
}

/// `|RNEA(q, 0, q̈, f_ext) − Sᵀτ|` over every coordinate, the contact wrenches applied at the feet frames.
fn residual(model: &Model, q: &[f64], out: &StepOutput) -> f64 {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    let mut fext = vec![Force::ZERO; model.njoints];
    for (co, frame) in out.contacts.iter().zip(FEET) {
        let j = model.frames[model.frame_id(frame).unwrap()].parent_joint;
        fext[j] += data.world_from_joint[j].act_inv_force(&co.wrench_world);
    }
    let v = vec![0.0; model.nv];
    rnea_with_external_forces(model, &mut data, q, &v, &out.entities[0].acceleration, &fext).unwrap();
    (0..model.nv)
        .map(|k| {
            let s_tau = if k < 6 { 0.0 } else { out.entities[0].torques[k] };
            (data.tau[k] - s_tau).abs()
        })
        .fold(0.0, f64::max)
}

/// Horizontal force of both feet over their normal force: `(|f_t|, f_t · d / f_n)` with `d` the demanded
/// diagonal direction.
fn friction_ratio(out: &StepOutput) -> (f64, f64) {
    let f = out
        .contacts
        .iter()
        .fold(Vec3::ZERO, |f, c| f + c.wrench_world.linear);
    (f.x.hypot(f.y) / f.z, (f.x + f.y) / 2f64.sqrt() / f.z)
}

#[test]
fn exact_cones_hold_the_physics_and_reach_further_than_the_inscribed_pyramid() {
    let model = jvrc1();
    let q0 = standing(&model);
    let (soc, c, feet) = diagonal_push(&model, &q0, ContactKind::unilateral_soc(MU_LOW).unwrap());
    assert!(soc.status.is_solved() && !soc.fallback, "{:?}", soc.status);
    let r = residual(&model, &q0, &soc);
    println!("exact cone: RNEA residual {r:e}");
    assert!(r < 1e-8, "equation of motion residual {r:e}");
    // Every point force inside its exact cone, in the contact frame; the contact frame is the sole's.
    let mut worst = f64::NEG_INFINITY;
    for foot in feet {
        let co = &soc.contacts[foot.index()];
        let kind = c.contact(foot).unwrap().kind();
        for p in co.coefficients.chunks(3) {
            worst = worst.max(kind.cone_violation(Vec3::new(p[0], p[1], p[2])));
        }
    }
    println!("exact cone: worst ‖f_t‖ − μ f_n = {worst:e} N");
    assert!(worst <= 1e-7, "a point force leaves its cone by {worst:e} N");

    let (pyramid, _, _) = diagonal_push(&model, &q0, ContactKind::unilateral(MU_LOW, 4).unwrap());
    assert!(pyramid.status.is_solved(), "{:?}", pyramid.status);
    assert!(residual(&model, &q0, &pyramid) < 1e-8);
    let ((soc_t, soc_d), (pyr_t, pyr_d)) = (friction_ratio(&soc), friction_ratio(&pyramid));
    println!(
        "diagonal push, μ = {MU_LOW}: |f_t|/f_n exact cone {soc_t:.4}, pyramid {pyr_t:.4}; \
         along the demand: exact cone {soc_d:.4}, pyramid {pyr_d:.4}"
    );
    // Saturated: the exact cone uses all of μ, nearly along the demand; the pyramid (edges on the sole's
    // axes) reaches μ only along an axis, and at most μ/√2 along the diagonal.
    assert!(soc_t <= MU_LOW + 1e-7 && pyr_t <= MU_LOW + 1e-7);
    assert!(
        soc_t > 0.99 * MU_LOW,
        "the demand did not saturate friction: {soc_t}"
    );
    assert!(pyr_d <= MU_LOW / 2f64.sqrt() + 1e-7, "{pyr_d}");
    assert!(soc_d > 1.3 * pyr_d, "{soc_d} vs {pyr_d}");
}

#[test]
fn exact_cones_with_the_active_set_backend_are_a_clear_build_error() {
    let model = jvrc1();
    let q0 = standing(&model);
    let target = com_target(&model, &q0);
    let err = standing_builder_with_feet(
        EntitySpec::robot(ROBOT, model.clone()),
        &q0,
        target,
        DT,
        ContactKind::unilateral_soc(0.7).unwrap(),
    )
    .builder
    .build()
    .err()
    .expect("built with the active set");
    println!("{err}");
    assert!(matches!(err, ControllerError::InvalidSetting { .. }));
    assert!(err.to_string().contains("Clarabel"));
    assert!(ContactKind::unilateral_soc(f64::NAN).is_err());
    assert!(ContactKind::unilateral_soc(0.0).is_err());
}

//! The exact (second-order) friction cone option: JVRC-1 on two feet with `ContactKind::UnilateralSoc`.
//! Solved by Clarabel (the cone rows themselves): physics is checked by RNEA, every point force lies in its
//! exact cone, and with a sideways-diagonal CoM demand beyond what friction allows the exact cone lets the
//! feet push harder than the inscribed four-sided pyramid of the same μ (whose diagonal reach is μ/√2).
//! Solved by the active set (cut rows refined at each step, ADR 0022): the same point forces as Clarabel's
//! on saturated pushes, one step and every tick of a closed-loop run, the cone residual within its
//! tolerance; without the refinement, or with a wrong cut, the checks fail.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

mod common;

use common::*;
use mrqp::dynamics::{Data, forward_kinematics, rnea_with_external_forces};
use mrqp::spatial::Force;
use mrqp::{
    ActiveSetSettings, BackendChoice, ClarabelSettings, ContactId, ContactKind, Controller, ControllerError,
    EntityInput, EntitySpec, ExactConeSettings, Gains, Model, StepOutput, TaskSpec, Vec3, WrongCut,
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
    let mut c = push_controller(model, q0, feet, [0.05, 0.05], Backend::Clarabel, 1e-10);
    let feet = [0, 1].map(|i| c.contacts_ids[i]);
    let v = vec![0.0; model.nv];
    let out = c.controller.step(&[EntityInput::new(q0, &v)]).unwrap().clone();
    (out, c.controller, feet)
}

#[derive(Clone, Copy, PartialEq)]
enum Backend {
    Clarabel,
    ActiveSet,
}

struct Push {
    controller: Controller,
    contacts_ids: [ContactId; 2],
}

/// The standing controller with a second CoM task pulled by `shift` (m, x and y) with K_p 400, feet of kind
/// `feet`, on `backend` (Clarabel: tight settings; the active set: its defaults), diagonal regularisation
/// `epsilon` (0 for the comparisons: the active set solves the semi-definite QP as it is).
fn push_controller(
    model: &std::sync::Arc<Model>,
    q0: &[f64],
    feet: ContactKind,
    shift: [f64; 2],
    backend: Backend,
    epsilon: f64,
) -> Push {
    let mut target = com_target(model, q0);
    target.x += shift[0];
    target.y += shift[1];
    let mut st = standing_builder_with_feet(EntitySpec::robot(ROBOT, model.clone()), q0, target, DT, feet);
    st.builder.add_task(TaskSpec::com(
        "push",
        st.robot,
        target,
        Gains::critically_damped(400.0).unwrap(),
        1e4,
    ));
    st.builder
        .backend(match backend {
            Backend::Clarabel => BackendChoice::Clarabel(ClarabelSettings::tight()),
            Backend::ActiveSet => BackendChoice::ActiveSet(ActiveSetSettings::default()),
        })
        .diagonal_regularisation(epsilon);
    Push {
        controller: st.builder.build().unwrap(),
        contacts_ids: st.feet,
    }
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

/// Largest difference between two steps' contact coefficients (the point forces in the contact frames, N).
fn force_difference(a: &StepOutput, b: &StepOutput) -> f64 {
    a.contacts
        .iter()
        .zip(&b.contacts)
        .flat_map(|(ca, cb)| ca.coefficients.iter().zip(&cb.coefficients))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Agreement of the active set's point forces with Clarabel's on the same QP (N). The active set's answer is
/// exact for the cuts, whose cone residual is at most 1e-4 N; how far that moves the forces depends on how
/// well the QP determines them: the split between the eight sole points only through the force
/// regularisation (weight 1e-5). Measured (μ = 0.7, tolerance 1e-4 N): one step, 0.053 N lateral,
/// 0.020 N diagonal (0.014 and 0.007 N with a 1e-5 N tolerance); the closed-loop diagonal push at 1 kHz,
/// at most 0.18 N over 40 ticks; the negative controls differ by 13-90 N.
const FORCE_TOL: f64 = 0.25;

/// The exact cones' default tolerance (N), that `StepOutput::cone_residual` must meet.
fn cone_tol() -> f64 {
    ExactConeSettings::default().tolerance
}

/// The pushes of the comparison: lateral (along the soles' y axis: a facet of the initial square is
/// tangent at the answer) and diagonal (the square's corner: only the refinement reaches the cone).
const PUSHES: [(&str, [f64; 2]); 2] = [("lateral", [0.0, 0.05]), ("diagonal", [0.05, 0.05])];

fn one_step(c: &mut Controller, q0: &[f64], nv: usize) -> StepOutput {
    let v = vec![0.0; nv];
    c.step(&[EntityInput::new(q0, &v)]).unwrap().clone()
}

#[test]
fn the_active_set_with_exact_cones_gives_clarabels_forces_on_saturated_pushes() {
    let model = jvrc1();
    let q0 = standing(&model);
    let kind = ContactKind::unilateral_soc(MU).unwrap();
    for (name, shift) in PUSHES {
        let mut clarabel =
            push_controller(&model, &q0, kind.clone(), shift, Backend::Clarabel, 0.0).controller;
        let mut active =
            push_controller(&model, &q0, kind.clone(), shift, Backend::ActiveSet, 0.0).controller;
        let reference = one_step(&mut clarabel, &q0, model.nv);
        let out = one_step(&mut active, &q0, model.nv);
        assert!(
            out.status.is_solved() && !out.fallback,
            "{name}: {:?}",
            out.status
        );
        let diff = force_difference(&out, &reference);
        let (ratio, _) = friction_ratio(&out);
        println!(
            "{name} push: |f_t|/f_n {ratio:.6}, rounds {}, cuts {}, cone residual {:e} N (Clarabel {:e} N), \
             force difference to Clarabel {diff:e} N, solve {:?} (Clarabel {:?})",
            out.cone_rounds,
            active.exact_cone_cuts(),
            out.cone_residual,
            reference.cone_residual,
            out.timings.solve,
            reference.timings.solve
        );
        assert!(
            ratio > 0.99 * MU_LOW,
            "{name}: the push does not saturate friction ({ratio})"
        );
        assert!(
            out.cone_residual <= cone_tol(),
            "{name}: cone residual {:e} N",
            out.cone_residual
        );
        assert!(
            diff <= FORCE_TOL,
            "{name}: forces differ from Clarabel's by {diff:e} N"
        );
        let r = residual(&model, &q0, &out);
        println!("{name} push: RNEA residual {r:e}");
        // The active set's equality rows with the cut rows in its working set: 1.8e-7 measured (the
        // pyramid's standing test holds 1e-8; Clarabel above 1e-13).
        assert!(r < 1e-6, "{name}: equation of motion residual {r:e}");
    }
}

#[test]
fn without_refinement_or_with_a_wrong_cut_the_checks_fail() {
    let model = jvrc1();
    let q0 = standing(&model);
    let kind = ContactKind::unilateral_soc(MU).unwrap();
    let shift = PUSHES[1].1;
    let mut clarabel = push_controller(&model, &q0, kind.clone(), shift, Backend::Clarabel, 0.0).controller;
    let reference = one_step(&mut clarabel, &q0, model.nv);
    let run = |settings: ExactConeSettings| {
        let mut c = push_controller(&model, &q0, kind.clone(), shift, Backend::ActiveSet, 0.0).controller;
        c.set_exact_cone_settings(settings).unwrap();
        let out = one_step(&mut c, &q0, model.nv);
        assert!(out.status.is_solved(), "{:?}", out.status);
        let diff = force_difference(&out, &reference);
        (out, diff)
    };
    // The control: the default settings pass both checks.
    let (good, diff) = run(ExactConeSettings::default());
    assert!(good.cone_residual <= cone_tol() && diff <= FORCE_TOL);

    // Only the circumscribed square: the diagonal push sits at its corner, outside the cone.
    let (off, diff) = run(ExactConeSettings {
        max_rounds: 0,
        ..ExactConeSettings::default()
    });
    println!(
        "refinement off: cone residual {:e} N, force difference {diff:e} N",
        off.cone_residual
    );
    assert_eq!(off.cone_rounds, 0);
    assert!(off.cone_residual > 1e3 * cone_tol(), "{:e}", off.cone_residual);
    assert!(diff > 100.0 * FORCE_TOL, "{diff:e}");

    // A valid cut that does not separate the force: the refinement runs out of rounds above tolerance.
    let (rotated, diff) = run(ExactConeSettings {
        wrong_cut: WrongCut::Rotated(0.5),
        ..ExactConeSettings::default()
    });
    println!(
        "cut turned by 0.5 rad: rounds {}, cone residual {:e} N, force difference {diff:e} N",
        rotated.cone_rounds, rotated.cone_residual
    );
    assert!(rotated.cone_residual > cone_tol(), "{:e}", rotated.cone_residual);

    // A cut into the cone (‖a‖ = 1.05): inside the true cone, but not Clarabel's answer.
    let (scaled, diff) = run(ExactConeSettings {
        wrong_cut: WrongCut::Scaled(1.05),
        ..ExactConeSettings::default()
    });
    println!(
        "cut scaled by 1.05: rounds {}, cone residual {:e} N, force difference {diff:e} N",
        scaled.cone_rounds, scaled.cone_residual
    );
    assert!(scaled.cone_residual <= cone_tol());
    assert!(diff > FORCE_TOL, "{diff:e}");
}

#[test]
fn every_tick_of_a_closed_loop_push_is_in_the_exact_cone_and_matches_clarabel() {
    let model = jvrc1();
    let q0 = standing(&model);
    let kind = ContactKind::unilateral_soc(MU).unwrap();
    let shift = PUSHES[1].1;
    let mut clarabel = push_controller(&model, &q0, kind.clone(), shift, Backend::Clarabel, 0.0).controller;
    let mut active = push_controller(&model, &q0, kind, shift, Backend::ActiveSet, 0.0).controller;
    let mut sim = at_rest(&[(ROBOT, &model, &q0)]);
    // 1 kHz, the loop's rate.
    let dt = 1e-3;
    let (mut worst_residual, mut worst_diff, mut rounds, mut ticks_with_rounds) = (0.0f64, 0.0f64, 0, 0);
    let ticks = 40;
    for tick in 0..ticks {
        let st = &mrqp_sim::Simulator::states(&sim)[0];
        let (q, v) = (st.q.clone(), st.v.clone());
        let input = [EntityInput::new(&q, &v)];
        let reference = clarabel.step(&input).unwrap().clone();
        let out = active.step(&input).unwrap();
        assert!(
            out.status.is_solved() && reference.status.is_solved(),
            "tick {tick}: {:?} (Clarabel {:?})",
            out.status,
            reference.status
        );
        worst_residual = worst_residual.max(out.cone_residual);
        worst_diff = worst_diff.max(force_difference(out, &reference));
        rounds += out.cone_rounds;
        ticks_with_rounds += u32::from(out.cone_rounds > 0);
        let acc = out.entities[0].acceleration.clone();
        mrqp_sim::Simulator::step(&mut sim, &[&acc], dt).unwrap();
    }
    println!(
        "{ticks} ticks: worst cone residual {worst_residual:e} N, worst force difference {worst_diff:e} N, \
         {rounds} refinement rounds over {ticks_with_rounds} ticks, {} cuts in use",
        active.exact_cone_cuts()
    );
    assert!(worst_residual <= cone_tol(), "{worst_residual:e}");
    assert!(worst_diff <= FORCE_TOL, "{worst_diff:e}");
}

#[test]
fn exact_cone_settings_are_checked() {
    let model = jvrc1();
    let q0 = standing(&model);
    let kind = ContactKind::unilateral_soc(0.7).unwrap();
    let mut c = push_controller(&model, &q0, kind, [0.0, 0.0], Backend::ActiveSet, 0.0).controller;
    for tolerance in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = c
            .set_exact_cone_settings(ExactConeSettings {
                tolerance,
                ..ExactConeSettings::default()
            })
            .unwrap_err();
        assert!(matches!(err, ControllerError::InvalidSetting { .. }), "{err}");
        assert!(err.to_string().contains("tolerance"), "{err}");
    }
    let err = c
        .set_exact_cone_settings(ExactConeSettings {
            max_round_changes: 0,
            ..ExactConeSettings::default()
        })
        .unwrap_err();
    assert!(err.to_string().contains("max_round_changes"), "{err}");
    assert_eq!(c.exact_cone_settings(), ExactConeSettings::default());
    assert!(ContactKind::unilateral_soc(f64::NAN).is_err());
    assert!(ContactKind::unilateral_soc(0.0).is_err());
}

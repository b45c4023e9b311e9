//! `Controller::step` on the three-entity problem of the paper, the scenarios' system (`tests/common`:
//! JVRC-1, the generated human, the pole; feet and hand contacts), warm-started, with per-stage medians.
//! (JVRC-1 standing alone is `step/jvrc1_standing`, mrqp's bench.)
//!
//! `MRQP_BENCH_QUICK=1` shortens the run (50 ms warm-up, 200 ms measurement, 10 samples).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use mrqp::EntityInput;

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    if std::env::var_os("MRQP_BENCH_QUICK").is_some() {
        g.warm_up_time(Duration::from_millis(50))
            .measurement_time(Duration::from_millis(200))
            .sample_size(10);
    }

    // JVRC-1, the generated human and the pole: 4 feet and 4 hand contacts, warm-started.
    let s = common::system();
    let mut three = common::three_entity_builder(&s, 0.005).builder.build().unwrap();
    let (vr, vh, vp) = (vec![0.0; s.robot.nv], vec![0.0; s.human.nv], vec![0.0; 6]);
    let states = [
        EntityInput::new(&s.q_robot, &vr),
        EntityInput::new(&s.q_human, &vh),
        EntityInput::new(&s.q_pole, &vp),
    ];
    three.step(&states).unwrap();
    g.bench_function("three_entity", |b| {
        b.iter(|| {
            let out = three.step(&states).unwrap();
            assert!(!out.fallback);
        })
    });
    // The same problem with the actuated torques as QP variables (228 -> 338 variables).
    let mut t = common::three_entity_builder(&s, 0.005);
    t.builder.torques_as_variables();
    let mut with_torques = t.builder.build().unwrap();
    with_torques.step(&states).unwrap();
    g.bench_function("three_entity_torque_variables", |b| {
        b.iter(|| {
            let out = with_torques.step(&states).unwrap();
            assert!(!out.fallback);
        })
    });
    // Per stage, from the step's own timers (median over a run of steps).
    let mut stages: Vec<[f64; 6]> = Vec::new();
    for _ in 0..200 {
        let t = three.step(&states).unwrap().timings;
        stages.push([
            t.first_stage.as_secs_f64(),
            t.dynamics.as_secs_f64(),
            t.rows.as_secs_f64(),
            t.assembly.as_secs_f64(),
            t.solve.as_secs_f64(),
            t.output.as_secs_f64(),
        ]);
    }
    g.finish();
    let names = ["first_stage", "dynamics", "rows", "assembly", "solve", "output"];
    for (k, name) in names.iter().enumerate() {
        let mut v: Vec<f64> = stages.iter().map(|s| s[k]).collect();
        v.sort_by(f64::total_cmp);
        println!(
            "step/three_entity stage {name}: median {:.1} us",
            v[v.len() / 2] * 1e6
        );
    }
}

criterion_group!(benches, step);
criterion_main!(benches);

//! `Controller::step` on JVRC-1 standing on two feet (CoM, posture, force regularisation, dynamics,
//! contacts, joint-limit dampers; active-set backend, warm-started). The three-entity problem of the paper
//! (`step/three_entity`, `step/three_entity_torque_variables`) is mrqp-scenario's bench, on the scenarios'
//! system.
//!
//! `MRQP_BENCH_QUICK=1` shortens the run (50 ms warm-up, 200 ms measurement, 10 samples).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use mrqp::EntityInput;

fn step(c: &mut Criterion) {
    let (model, q0, mut controller) = common::standing_controller(0.005);
    let v = vec![0.0; model.nv];
    let states = [EntityInput::new(&q0, &v)];
    controller.step(&states).unwrap();
    let mut g = c.benchmark_group("step");
    if std::env::var_os("MRQP_BENCH_QUICK").is_some() {
        g.warm_up_time(Duration::from_millis(50))
            .measurement_time(Duration::from_millis(200))
            .sample_size(10);
    }
    g.bench_function("jvrc1_standing", |b| {
        b.iter(|| {
            let out = controller.step(&states).unwrap();
            assert!(!out.fallback);
        })
    });
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);

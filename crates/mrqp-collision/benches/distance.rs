//! Criterion benchmarks of single distance queries with a reused workspace, on link-sized shapes.
//!
//! Names: `distance/<pair>/<case>` with `apart` (the usual case for collision avoidance) and `penetrating`.
//! `MRQP_BENCH_QUICK=1` shortens measurement (CI runs the suite that way).
#![allow(clippy::unwrap_used)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use mrqp_collision::{DistanceWorkspace, Geometry, distance_with};
use mrqp_spatial::{Mat3, Se3, Vec3};

fn config() -> Criterion {
    let c = Criterion::default();
    if std::env::var_os("MRQP_BENCH_QUICK").is_some() {
        c.warm_up_time(Duration::from_millis(50))
            .measurement_time(Duration::from_millis(200))
            .sample_size(10)
    } else {
        c.warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2))
    }
}

fn bench(c: &mut Criterion) {
    // A forearm capsule, an upper-arm capsule, a torso box.
    let forearm = Geometry::capsule(Vec3::ZERO, Vec3::new(0.25, 0.0, 0.0), 0.04, Se3::IDENTITY).unwrap();
    let upper_arm = Geometry::capsule(Vec3::ZERO, Vec3::new(0.0, 0.0, -0.28), 0.05, Se3::IDENTITY).unwrap();
    let torso = Geometry::cuboid(Vec3::new(0.12, 0.18, 0.3), Se3::IDENTITY).unwrap();
    let world_from_forearm = Se3::new(Mat3::from_rpy(0.3, -0.2, 0.9), Vec3::new(0.35, 0.1, 1.1));
    let world_from_torso = Se3::new(Mat3::rot_z(0.2), Vec3::new(0.0, 0.0, 1.0));
    let forearm_near_torso = |p: Vec3| world_from_torso * Se3::new(Mat3::from_rpy(0.3, -0.2, 0.9), p);
    let upper_arm_near_forearm = |p: Vec3| world_from_forearm * Se3::new(Mat3::rot_y(0.4), p);
    // (name, A, world_from_A, B, world_from_B); the box cases penetrate with the capsule's axis inside the box
    // (the separating-axis path).
    let cases = [
        (
            "capsule_capsule/apart",
            &forearm,
            world_from_forearm,
            &upper_arm,
            upper_arm_near_forearm(Vec3::new(0.1, 0.2, 0.15)),
        ),
        (
            "capsule_capsule/penetrating",
            &forearm,
            world_from_forearm,
            &upper_arm,
            upper_arm_near_forearm(Vec3::new(0.1, 0.05, 0.1)),
        ),
        (
            "box_capsule/apart",
            &torso,
            world_from_torso,
            &forearm,
            forearm_near_torso(Vec3::new(0.25, 0.0, 0.1)),
        ),
        (
            "box_capsule/penetrating",
            &torso,
            world_from_torso,
            &forearm,
            forearm_near_torso(Vec3::new(0.08, 0.0, 0.1)),
        ),
    ];
    let mut workspace = DistanceWorkspace::new();
    for (name, a, xa, b, xb) in cases {
        let d = distance_with(&mut workspace, a, &xa, b, &xb).unwrap().distance;
        assert_eq!(d > 0.0, name.ends_with("apart"), "{name}: distance {d}");
        c.bench_function(&format!("distance/{name}"), |bencher| {
            bencher.iter(|| {
                distance_with(
                    &mut workspace,
                    black_box(a),
                    black_box(&xa),
                    black_box(b),
                    black_box(&xb),
                )
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench
}
criterion_main!(benches);

//! Criterion benchmarks of the dynamics algorithms on JVRC-1 (free-flyer, nq 51, nv 50; from the model cache
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // a benchmark fails loudly on a broken fixture
//! written by `cargo xtask models`) and on a 22-spherical-joint human-sized tree (nq 95, nv 72).
//!
//! Names: `<algorithm>/<model>`. `MRQP_BENCH_QUICK=1` shortens measurement (CI runs the suite that way).
//! These benchmarks of mrqp-dynamics live in mrqp-urdf, the crate above it, because JVRC-1 is read from URDF.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use faer::Mat;
use mrqp_dynamics::sample::spherical_human;
use mrqp_dynamics::*;
use mrqp_test_support::SplitMix64;

struct Case {
    name: &'static str,
    model: Model,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

fn case(name: &'static str, model: Model) -> Case {
    let mut rng = SplitMix64::new(42);
    let mut q = vec![0.0; model.nq];
    random_configuration(&model, &mut || rng.uniform(), &mut q).expect("sizes match");
    let mut v = vec![0.0; model.nv];
    let mut a = vec![0.0; model.nv];
    rng.fill(&mut v, 1.0);
    rng.fill(&mut a, 1.0);
    Case { name, model, q, v, a }
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    match mrqp_test_support::model_urdf_path("jvrc1") {
        Ok(path) => {
            let urdf = mrqp_urdf::load_file(&path, RootJoint::FreeFlyer).expect("JVRC-1 URDF parses");
            out.push(case(
                "jvrc1",
                Model::compile(&urdf.spec).expect("JVRC-1 compiles"),
            ));
        }
        Err(e) => panic!("{e}"),
    }
    out.push(case(
        "human22sph",
        Model::compile(&spherical_human(0)).expect("sample compiles"),
    ));
    out
}

fn bench(c: &mut Criterion) {
    for k in cases() {
        let (m, q, v, a) = (&k.model, &k.q[..], &k.v[..], &k.a[..]);
        let mut d = Data::new(m);
        let name = k.name;
        rnea(m, &mut d, q, v, a).expect("valid state");
        let tau = d.tau.clone();
        c.bench_function(&format!("rnea/{name}"), |b| {
            b.iter(|| rnea(m, &mut d, black_box(q), v, a))
        });
        c.bench_function(&format!("nle/{name}"), |b| {
            b.iter(|| nonlinear_effects(m, &mut d, black_box(q), v))
        });
        c.bench_function(&format!("crba/{name}"), |b| {
            b.iter(|| crba(m, &mut d, black_box(q)))
        });
        c.bench_function(&format!("aba/{name}"), |b| {
            b.iter(|| aba(m, &mut d, black_box(q), v, &tau))
        });
        c.bench_function(&format!("joint_jacobians/{name}"), |b| {
            b.iter(|| compute_joint_jacobians(m, &mut d, black_box(q)))
        });
        c.bench_function(&format!("com_jacobian/{name}"), |b| {
            b.iter(|| jacobian_center_of_mass(m, &mut d, black_box(q)))
        });
        c.bench_function(&format!("forward_kinematics/{name}"), |b| {
            b.iter(|| forward_kinematics_acceleration(m, &mut d, black_box(q), v, a))
        });
        c.bench_function(&format!("frames_forward_kinematics/{name}"), |b| {
            b.iter(|| {
                forward_kinematics(m, &mut d, black_box(q))?;
                update_frame_placements(m, &mut d);
                Ok::<(), DynamicsError>(())
            })
        });
        c.bench_function(&format!("ccrba/{name}"), |b| {
            b.iter(|| ccrba(m, &mut d, black_box(q), v))
        });
        c.bench_function(&format!("centroidal_rate/{name}"), |b| {
            b.iter(|| centroidal_momentum_time_variation(m, &mut d, black_box(q), v, a))
        });
        let mut jac = Mat::<f64>::zeros(6, m.nv);
        compute_joint_jacobians(m, &mut d, q).expect("valid state");
        let frame = m.frames.len() - 1;
        c.bench_function(&format!("frame_jacobian/{name}"), |b| {
            b.iter(|| {
                frame_jacobian(
                    m,
                    &d,
                    black_box(frame),
                    ReferenceFrame::LocalWorldAligned,
                    jac.as_mut(),
                )
            })
        });
        let mut qo = vec![0.0; m.nq];
        c.bench_function(&format!("integrate/{name}"), |b| {
            b.iter(|| integrate(m, black_box(q), v, &mut qo))
        });
    }
}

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

criterion_group! { name = benches; config = config(); targets = bench }
criterion_main!(benches);

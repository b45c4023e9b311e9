//! Criterion benchmarks of the dynamics algorithms on JVRC-1 (free-flyer, nq 51, nv 50; from the model cache
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // a benchmark fails loudly on a broken fixture
//! written by `cargo xtask models`) and on a 22-spherical-joint human-sized tree (nq 95, nv 72).
//!
//! Names: `<algorithm>/<model>`. `MRQP_BENCH_QUICK=1` shortens measurement (CI runs the suite that way).
//! These benchmarks of mrqp-dynamics live in mrqp-urdf, the crate above it, because JVRC-1 is read from URDF.
//!
//! With `MRQP_BENCH_STATE_DIR=DIR` the bench also writes `DIR/<model>.state`: the model (JVRC-1 as its URDF
//! path, the generated human joint by joint), the exact timed state (q, v, a, tau), the frame of
//! `frame_jacobian/<model>` and mrqp's RNEA torques on that state. `cargo xtask bench` hands these files to the
//! C++ timing program `tools/bench/pinocchio_cpp/pinocchio_timing.cpp`, which times Pinocchio on the same model
//! and state and first checks that its RNEA equals ours.

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use faer::Mat;
use mrqp_dynamics::sample::spherical_human;
use mrqp_dynamics::*;
use mrqp_test_support::SplitMix64;

struct Case {
    name: &'static str,
    /// The URDF the model was read from (`None` for a generated tree).
    urdf: Option<PathBuf>,
    model: Model,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

fn case(name: &'static str, urdf: Option<PathBuf>, model: Model) -> Case {
    let mut rng = SplitMix64::new(42);
    let mut q = vec![0.0; model.nq];
    random_configuration(&model, &mut || rng.uniform(), &mut q).expect("sizes match");
    let mut v = vec![0.0; model.nv];
    let mut a = vec![0.0; model.nv];
    rng.fill(&mut v, 1.0);
    rng.fill(&mut a, 1.0);
    Case {
        name,
        urdf,
        model,
        q,
        v,
        a,
    }
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    match mrqp_test_support::model_urdf_path("jvrc1") {
        Ok(path) => {
            let urdf = mrqp_urdf::load_file(&path, RootJoint::FreeFlyer).expect("JVRC-1 URDF parses");
            out.push(case(
                "jvrc1",
                Some(path.clone()),
                Model::compile(&urdf.spec).expect("JVRC-1 compiles"),
            ));
        }
        Err(e) => panic!("{e}"),
    }
    out.push(case(
        "human22sph",
        None,
        Model::compile(&spherical_human(0)).expect("sample compiles"),
    ));
    out
}

fn numbers(out: &mut String, key: &str, x: &[f64]) {
    out.push_str(key);
    for v in x {
        // `{}` prints the shortest text that reads back to the same f64.
        let _ = write!(out, " {v}");
    }
    out.push('\n');
}

/// The state file of one case (format: `tools/bench/pinocchio_cpp/pinocchio_timing.cpp`).
fn state_text(k: &Case, tau: &[f64], rnea_tau: &[f64]) -> String {
    let m = &k.model;
    let mut out = String::from("mrqp-bench-state 1\n");
    let _ = writeln!(out, "name {}", k.name);
    match &k.urdf {
        Some(path) => {
            let _ = writeln!(out, "urdf {}", path.display());
        }
        None => {
            out.push_str("tree\n");
            for i in 1..m.njoints {
                let (kind, axis) = match m.joints[i] {
                    JointType::FreeFlyer => ("freeflyer", None),
                    JointType::Spherical => ("spherical", None),
                    JointType::Revolute(ax) => ("revolute", Some(ax.vector())),
                    JointType::RevoluteUnbounded(ax) => ("continuous", Some(ax.vector())),
                    JointType::Prismatic(ax) => ("prismatic", Some(ax.vector())),
                };
                let _ = write!(out, "joint {} {} {kind}", m.names[i], m.parents[i]);
                if let Some(a) = axis {
                    let _ = write!(out, " {} {} {}", a.x, a.y, a.z);
                }
                let p = &m.joint_placements[i];
                for row in &p.rotation.m {
                    let _ = write!(out, " {} {} {}", row[0], row[1], row[2]);
                }
                let t = p.translation;
                let y = &m.inertias[i];
                let (c, r) = (y.lever, &y.rotational.m);
                let _ = write!(out, " {} {} {} {} {} {} {}", t.x, t.y, t.z, y.mass, c.x, c.y, c.z);
                let _ = write!(
                    out,
                    " {} {} {} {} {} {}",
                    r[0][0], r[0][1], r[0][2], r[1][1], r[1][2], r[2][2]
                );
                // The joint's body: its first body frame placed at the joint.
                let body = m
                    .frames
                    .iter()
                    .find(|f| f.parent_joint == i && f.kind == FrameKind::Body)
                    .map_or(m.names[i].as_str(), |f| f.name.as_str());
                let _ = writeln!(out, " {body}");
            }
        }
    }
    let _ = writeln!(out, "frame {}", m.frames[m.frames.len() - 1].name);
    let _ = writeln!(out, "nq {}\nnv {}", m.nq, m.nv);
    numbers(&mut out, "q", &k.q);
    numbers(&mut out, "v", &k.v);
    numbers(&mut out, "a", &k.a);
    numbers(&mut out, "tau", tau);
    numbers(&mut out, "rnea", rnea_tau);
    out
}

fn write_state(dir: &Path, k: &Case, tau: &[f64], rnea_tau: &[f64]) {
    std::fs::create_dir_all(dir).expect("MRQP_BENCH_STATE_DIR can be created");
    let path = dir.join(format!("{}.state", k.name));
    std::fs::write(&path, state_text(k, tau, rnea_tau))
        .unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
}

fn bench(c: &mut Criterion) {
    let state_dir = std::env::var_os("MRQP_BENCH_STATE_DIR").map(PathBuf::from);
    for k in cases() {
        let (m, q, v, a) = (&k.model, &k.q[..], &k.v[..], &k.a[..]);
        let mut d = Data::new(m);
        let name = k.name;
        rnea(m, &mut d, q, v, a).expect("valid state");
        // ABA's torques: the RNEA torques of the timed acceleration (a state ABA maps back to `a`).
        let tau = d.tau.clone();
        if let Some(dir) = &state_dir {
            write_state(dir, &k, &tau, &d.tau);
        }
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

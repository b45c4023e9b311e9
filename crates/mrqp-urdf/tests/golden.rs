//! Every algorithm against Pinocchio 4.1.0 golden fixtures (`fixtures/dynamics/*.json`, written by
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions
//! `cargo xtask golden`): JVRC-1, the humanoids of example-robot-data, and random trees (with spherical,
//! continuous, prismatic and fixed joints). Tolerance: 1e-9 relative to max(1, |value|).
//!
//! Robot URDFs come from the model cache (`cargo xtask models`); random trees carry their spec in the fixture.
//! These tests of mrqp-dynamics live in mrqp-urdf, the crate above it, because the robots are read from URDF.

use faer::Mat;
use mrqp_dynamics::spatial::{Mat3, Se3, Vec3};
use mrqp_dynamics::*;
use mrqp_test_support::{
    Matrix, Placement, f64_vec, golden_names, is_unbounded, load_golden, model_urdf_path,
};
use serde_json::Value;

const TOL: f64 = 1e-9;

fn num(v: &Value, key: &str) -> f64 {
    v.get(key)
        .and_then(Value::as_f64)
        .unwrap_or_else(|| panic!("missing number {key}"))
}
fn vec3(v: &Value) -> Vec3 {
    Vec3::from_slice(&f64_vec(v).expect("3-vector"))
}

fn model_from_tree(tree: &Value) -> ModelSpec {
    let mut spec = ModelSpec::new("tree");
    spec.root_joint = match tree["root_joint"].as_str() {
        Some("free_flyer") => RootJoint::FreeFlyer,
        _ => RootJoint::Fixed,
    };
    spec.gravity = vec3(&tree["gravity"]);
    for l in tree["links"].as_array().expect("links") {
        let i = f64_vec(&l["inertia"]).expect("inertia");
        spec.links.push(LinkSpec {
            name: l["name"].as_str().expect("name").into(),
            inertial: Some(InertialSpec {
                mass: num(l, "mass"),
                com: vec3(&l["com"]),
                inertia: Mat3::symmetric(i[0], i[1], i[2], i[3], i[4], i[5]),
            }),
        });
    }
    for j in tree["joints"].as_array().expect("joints") {
        let r = f64_vec(&j["rotation"]).expect("rotation");
        let axis = j.get("axis").map(vec3).unwrap_or(Vec3::X);
        let kind = match j["type"].as_str().expect("type") {
            "revolute" => JointKind::Revolute { axis },
            "continuous" => JointKind::Continuous { axis },
            "prismatic" => JointKind::Prismatic { axis },
            "spherical" => JointKind::Spherical,
            "fixed" => JointKind::Fixed,
            t => panic!("unknown joint type {t}"),
        };
        let get = |k: &str, d: f64| j.get(k).and_then(Value::as_f64).unwrap_or(d);
        spec.joints.push(JointSpec {
            name: j["name"].as_str().expect("name").into(),
            kind,
            parent: j["parent"].as_str().expect("parent").into(),
            child: j["child"].as_str().expect("child").into(),
            parent_from_joint: Se3::new(
                Mat3::from_rows([[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]]),
                vec3(&j["xyz"]),
            ),
            limits: JointLimits {
                lower: get("lower", f64::NEG_INFINITY),
                upper: get("upper", f64::INFINITY),
                velocity: get("velocity", f64::INFINITY),
                effort: get("effort", f64::INFINITY),
            },
        });
    }
    spec
}

fn build(case: &str, golden: &Value) -> Model {
    let generated = golden["provenance"]["source"].get("generated_by").is_some();
    let spec = match golden.get("tree") {
        Some(tree) => model_from_tree(tree),
        None if generated => {
            // A model the project generates and commits (the human model's URDF).
            let file = golden["provenance"]["source"]["file"]
                .as_str()
                .expect("source file");
            let path = mrqp_test_support::workspace_root().join(file);
            mrqp_urdf::load_file(&path, RootJoint::FreeFlyer)
                .unwrap_or_else(|e| panic!("{case}: {e}"))
                .spec
        }
        None => {
            let path = model_urdf_path(case).unwrap_or_else(|e| panic!("{e}"));
            mrqp_urdf::load_file(&path, RootJoint::FreeFlyer)
                .unwrap_or_else(|e| panic!("{case}: {e}"))
                .spec
        }
    };
    Model::compile(&spec).unwrap_or_else(|e| panic!("{case}: {e}"))
}

struct Checker {
    case: String,
    worst: f64,
}

impl Checker {
    fn close(&mut self, what: &str, got: f64, want: f64) {
        let err = (got - want).abs() / 1f64.max(want.abs());
        self.worst = self.worst.max(err);
        assert!(
            err <= TOL || (got == want),
            "{}: {what}: got {got}, Pinocchio {want} (rel. error {err:e})",
            self.case
        );
    }
    fn slice(&mut self, what: &str, got: &[f64], want: &[f64]) {
        assert_eq!(got.len(), want.len(), "{}: {what}: length", self.case);
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            self.close(&format!("{what}[{k}]"), *g, *w);
        }
    }
    fn vector(&mut self, what: &str, got: &[f64], want: &Value) {
        let want = f64_vec(want).unwrap_or_else(|| panic!("{}: {what} missing", self.case));
        self.slice(what, got, &want);
    }
    fn matrix(&mut self, what: &str, got: faer::MatRef<'_, f64>, want: &Value) {
        let m = Matrix::from_json(want).unwrap_or_else(|| panic!("{}: {what} missing", self.case));
        assert_eq!(
            (got.nrows(), got.ncols()),
            (m.rows, m.cols),
            "{}: {what}: shape",
            self.case
        );
        for r in 0..m.rows {
            for c in 0..m.cols {
                self.close(&format!("{what}({r},{c})"), got[(r, c)], m.get(r, c));
            }
        }
    }
    fn placement(&mut self, what: &str, got: &Se3, want: &Value) {
        let p = Placement::from_json(want).unwrap_or_else(|| panic!("{}: {what} missing", self.case));
        self.slice(
            &format!("{what}.translation"),
            &got.translation.to_array(),
            &p.translation,
        );
        let rot: Vec<f64> = got.rotation.m.iter().flatten().copied().collect();
        self.slice(&format!("{what}.rotation"), &rot, &p.rotation);
    }
}

fn check(case: &str) {
    let g = load_golden(case);
    let model = build(case, &g);
    let mut data = Data::new(&model);
    let mut ck = Checker {
        case: case.to_string(),
        worst: 0.0,
    };
    let gm = &g["model"];

    assert_eq!(model.nq, gm["nq"].as_u64().unwrap() as usize, "{case}: nq");
    assert_eq!(model.nv, gm["nv"].as_u64().unwrap() as usize, "{case}: nv");
    assert_eq!(
        model.njoints,
        gm["njoints"].as_u64().unwrap() as usize,
        "{case}: njoints"
    );
    let names: Vec<&str> = gm["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert_eq!(model.names, names, "{case}: joint order");
    let idx = |k: &str| -> Vec<usize> {
        gm[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap() as usize)
            .collect()
    };
    assert_eq!(model.idx_q, idx("idx_q"), "{case}: idx_q");
    assert_eq!(model.idx_v, idx("idx_v"), "{case}: idx_v");
    ck.close("total mass", model.total_mass(), num(gm, "total_mass"));
    for (key, ours) in [
        ("lower_position_limit", &model.lower_position_limit),
        ("upper_position_limit", &model.upper_position_limit),
        ("velocity_limit", &model.velocity_limit),
        ("effort_limit", &model.effort_limit),
    ] {
        let theirs = f64_vec(&gm[key]).unwrap();
        assert_eq!(ours.len(), theirs.len(), "{case}: {key} length");
        for j in 1..model.njoints {
            // Quaternion and free-flyer bounds are conventions, not model data; compare 1-DoF joints.
            if model.nqs[j] != 1 {
                continue;
            }
            let k = if key.starts_with("velocity") || key.starts_with("effort") {
                model.idx_v[j]
            } else {
                model.idx_q[j]
            };
            let (o, t) = (ours[k], theirs[k]);
            if is_unbounded(t) || t.is_infinite() {
                assert!(
                    o.is_infinite() || is_unbounded(o),
                    "{case}: {key}[{k}] {o} vs unbounded"
                );
            } else {
                ck.close(&format!("{key}[{k}]"), o, t);
            }
        }
    }

    let frames: Vec<String> = g["jacobian_frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    let mut jac = Mat::<f64>::zeros(6, model.nv);
    let states = g["states"].as_array().unwrap();
    assert!(states.len() >= 2, "{case}: too few states");
    for (si, s) in states.iter().enumerate() {
        let (q, v, a, tau) = (
            f64_vec(&s["q"]).unwrap(),
            f64_vec(&s["v"]).unwrap(),
            f64_vec(&s["a"]).unwrap(),
            f64_vec(&s["tau"]).unwrap(),
        );
        let r = &s["results"];
        let tag = |w: &str| format!("state {si}: {w}");

        rnea(&model, &mut data, &q, &v, &a).unwrap();
        ck.vector(&tag("rnea"), &data.tau, &r["rnea"]);
        nonlinear_effects(&model, &mut data, &q, &v).unwrap();
        ck.vector(&tag("nle"), &data.tau, &r["nle"]);
        generalized_gravity(&model, &mut data, &q).unwrap();
        ck.vector(&tag("gravity"), &data.tau, &r["gravity"]);
        crba(&model, &mut data, &q).unwrap();
        ck.matrix(&tag("crba"), data.mass_matrix(), &r["crba"]);
        match r.get("aba") {
            Some(want) => {
                aba(&model, &mut data, &q, &v, &tau).unwrap_or_else(|e| panic!("{case}: aba: {e}"));
                ck.vector(&tag("aba"), &data.ddq, want);
            }
            None => assert!(
                r.get("aba_skipped").is_some(),
                "{case}: aba missing without reason"
            ),
        }

        forward_kinematics_acceleration(&model, &mut data, &q, &v, &a).unwrap();
        update_frame_placements(&model, &mut data);
        for (j, want) in r["joint_placements"].as_array().unwrap().iter().enumerate() {
            ck.placement(
                &tag(&format!("oMi[{}]", j + 1)),
                &data.world_from_joint[j + 1],
                want,
            );
        }
        for (name, want) in r["frame_placements"].as_object().unwrap() {
            let f = model
                .frame_id_of_kind(name, FrameKind::Body)
                .unwrap_or_else(|| panic!("{case}: no body frame {name}"));
            ck.placement(&tag(&format!("oMf[{name}]")), &data.world_from_frame[f], want);
        }
        for name in &frames {
            let f = model.frame_id_of_kind(name, FrameKind::Body).unwrap();
            let fv = |rf| frame_velocity(&model, &data, f, rf).unwrap().to_array();
            ck.vector(
                &tag(&format!("v_local[{name}]")),
                &fv(ReferenceFrame::Local),
                &r["frame_velocity_local"][name],
            );
            ck.vector(
                &tag(&format!("v_lwa[{name}]")),
                &fv(ReferenceFrame::LocalWorldAligned),
                &r["frame_velocity_lwa"][name],
            );
            let acc = frame_acceleration(&model, &data, f, ReferenceFrame::Local)
                .unwrap()
                .to_array();
            ck.vector(
                &tag(&format!("a_local[{name}]")),
                &acc,
                &r["frame_acceleration_local"][name],
            );
            let cl = frame_classical_acceleration(&model, &data, f, ReferenceFrame::LocalWorldAligned)
                .unwrap()
                .to_array();
            ck.vector(
                &tag(&format!("a_classical_lwa[{name}]")),
                &cl,
                &r["frame_classical_acceleration_lwa"][name],
            );
        }
        let zeros = vec![0.0; model.nv];
        forward_kinematics_acceleration(&model, &mut data, &q, &v, &zeros).unwrap();
        for name in &frames {
            let f = model.frame_id_of_kind(name, FrameKind::Body).unwrap();
            let d = frame_classical_acceleration(&model, &data, f, ReferenceFrame::LocalWorldAligned)
                .unwrap()
                .to_array();
            ck.vector(
                &tag(&format!("drift_lwa[{name}]")),
                &d,
                &r["frame_drift_lwa"][name],
            );
        }

        compute_joint_jacobians(&model, &mut data, &q).unwrap();
        ck.matrix(&tag("J"), data.joint_jacobians(), &r["joint_jacobians"]);
        for name in &frames {
            let f = model.frame_id_of_kind(name, FrameKind::Body).unwrap();
            for (rf, key) in [
                (ReferenceFrame::Local, "frame_jacobian_local"),
                (ReferenceFrame::World, "frame_jacobian_world"),
                (
                    ReferenceFrame::LocalWorldAligned,
                    "frame_jacobian_local_world_aligned",
                ),
            ] {
                frame_jacobian(&model, &data, f, rf, jac.as_mut()).unwrap();
                ck.matrix(&tag(&format!("{key}[{name}]")), jac.as_ref(), &r[key][name]);
            }
        }

        let com = center_of_mass(&model, &mut data, &q, Some(&v), Some(&a)).unwrap();
        ck.vector(&tag("com"), &com.to_array(), &r["com"]);
        ck.vector(&tag("vcom"), &data.com_velocity.to_array(), &r["vcom"]);
        ck.vector(&tag("acom"), &data.com_acceleration.to_array(), &r["acom"]);
        jacobian_center_of_mass(&model, &mut data, &q).unwrap();
        ck.matrix(&tag("jcom"), data.com_jacobian(), &r["jcom"]);

        ccrba(&model, &mut data, &q, &v).unwrap();
        ck.matrix(&tag("Ag"), data.centroidal_momentum_matrix(), &r["ag"]);
        ck.vector(&tag("hg"), &data.centroidal_momentum.to_array(), &r["hg"]);
        centroidal_momentum_time_variation(&model, &mut data, &q, &v, &a).unwrap();
        ck.vector(&tag("dhg"), &data.centroidal_momentum_rate.to_array(), &r["dhg"]);
        ck.vector(&tag("dAg v"), &data.centroidal_drift.to_array(), &r["dag_v"]);

        let dv = f64_vec(&r["integrate"]["v"]).unwrap();
        let mut q1 = vec![0.0; model.nq];
        integrate(&model, &q, &dv, &mut q1).unwrap();
        ck.vector(&tag("integrate"), &q1, &r["integrate"]["q"]);
        let q1 = f64_vec(&r["difference"]["q1"]).unwrap();
        let mut d = vec![0.0; model.nv];
        difference(&model, &q, &q1, &mut d).unwrap();
        ck.vector(&tag("difference"), &d, &r["difference"]["dq"]);
    }
    eprintln!("{case}: worst relative error {:e}", ck.worst);
}

#[test]
fn every_fixture_is_checked() {
    let mut names = golden_names();
    names.sort();
    let covered = [
        "g1",
        "human",
        "icub",
        "jvrc1",
        "mvn_human",
        "random_spherical_human",
        "random_tree_0",
        "random_tree_1",
        "romeo",
        "talos",
        "talos_full",
    ];
    assert_eq!(
        names, covered,
        "a fixture without a test (or a test without a fixture)"
    );
}

#[test]
fn jvrc1() {
    check("jvrc1");
}
#[test]
fn talos() {
    check("talos");
}
#[test]
fn talos_full() {
    check("talos_full");
}
#[test]
fn g1() {
    check("g1");
}
#[test]
fn icub() {
    check("icub");
}
#[test]
fn romeo() {
    check("romeo");
}
#[test]
fn human() {
    check("human");
}
#[test]
fn mvn_human() {
    check("mvn_human");
}
#[test]
fn random_tree_0() {
    check("random_tree_0");
}
#[test]
fn random_tree_1() {
    check("random_tree_1");
}
#[test]
fn random_spherical_human() {
    check("random_spherical_human");
}

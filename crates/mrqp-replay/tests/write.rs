//! The writer on a small robot, the generated human and a pole, with a stand-in library (the browser checks
//! of the real page are `cargo xtask replay-check` and xtask's tests): what the page holds, damaged and
//! partial logs, missing files.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::fmt::Write as _;
use std::io::Read;
use std::path::{Path, PathBuf};

use mrqp_dynamics::spatial::{Quat, Se3, Vec3};
use mrqp_dynamics::{InertialSpec, Model, ModelSpec, RootJoint};
use mrqp_replay::{
    ArrowAt, CollisionKind, CollisionShape, ContactArrow, DISPLAY_RATE_HZ, Entity, Ghost, Look, Replay,
    ReplayError, ReplayInput, RunInput,
};
use serde_json::Value;

const URDF: &str = r#"<?xml version="1.0"?>
<robot name="bot">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base">
    <inertial><mass value="2"/><origin xyz="0 0 0"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
    <visual><origin xyz="0 0 0.1" rpy="0 0 1.5708"/><geometry><mesh filename="package://bot/meshes/body.dae"/></geometry><material name="grey"/></visual>
  </link>
  <link name="arm">
    <inertial><mass value="1"/><origin xyz="0 0 -0.15"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><box size="0.1 0.1 0.3"/></geometry></visual>
  </link>
  <link name="palm"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0.2 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
  </joint>
  <joint name="palm_fixed" type="fixed"><parent link="arm"/><child link="palm"/><origin xyz="0 0 -0.3"/></joint>
</robot>
"#;

const DAE: &str = "<?xml version=\"1.0\"?><COLLADA><library_images><image id=\"t\"><init_from>skin.jpg</init_from></image></library_images></COLLADA>\n";

/// A stand-in three.js: the entry modules and their imports, with the package's layout and a manifest.
fn fake_web(dir: &Path) -> PathBuf {
    let three = dir.join("web").join("three");
    let files = [
        ("LICENSE", "The MIT License\n\nCopyright test authors\n"),
        ("build/three.core.js", "export const REVISION = '0';\n"),
        (
            "build/three.module.js",
            "import { REVISION } from './three.core.js';\nexport { REVISION } from './three.core.js';\n",
        ),
        (
            "examples/jsm/controls/OrbitControls.js",
            "import {\n\tREVISION\n} from 'three';\nexport class OrbitControls {}\n",
        ),
        (
            "examples/jsm/loaders/ColladaLoader.js",
            "import { REVISION } from 'three';\nimport { P } from './collada/ColladaParser.js';\nexport class ColladaLoader {}\n",
        ),
        (
            "examples/jsm/loaders/collada/ColladaParser.js",
            "export const P = 1;\n",
        ),
        (
            "examples/jsm/loaders/STLLoader.js",
            "import {\n\tREVISION\n} from 'three';\nexport class STLLoader {}\n",
        ),
    ];
    let mut manifest = String::from(
        "{\"package\": \"three\", \"version\": \"0.0.0-test\", \"licence\": \"MIT\", \"files\": {",
    );
    for (i, (f, text)) in files.iter().enumerate() {
        let p = three.join(f);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, text).unwrap();
        write!(manifest, "{}\"{f}\": \"00\"", if i > 0 { ", " } else { "" }).unwrap();
    }
    manifest.push_str("}}\n");
    std::fs::write(three.join("manifest.json"), manifest).unwrap();
    dir.join("web")
}

struct Fixture {
    dir: tempfile::TempDir,
    web: PathBuf,
    urdf: PathBuf,
    robot: Model,
    human_model: mrqp_human::HumanModel,
    human: Model,
    pole: Model,
}

fn fixture() -> Fixture {
    let dir = tempfile::tempdir().unwrap();
    let web = fake_web(dir.path());
    let urdf = dir.path().join("bot").join("bot.urdf");
    std::fs::create_dir_all(urdf.parent().unwrap().join("meshes")).unwrap();
    std::fs::write(&urdf, URDF).unwrap();
    std::fs::write(urdf.parent().unwrap().join("meshes/body.dae"), DAE).unwrap();
    std::fs::write(
        urdf.parent().unwrap().join("meshes/skin.jpg"),
        [0xff, 0xd8, 0xff, 0xd9],
    )
    .unwrap();
    let robot = Model::compile(&mrqp_urdf::parse_str(URDF, RootJoint::FreeFlyer).unwrap().spec).unwrap();
    let human_model =
        mrqp_human::build_human(&mrqp_human::HumanParams::new(1.75, 72.0, mrqp_human::Sex::Male)).unwrap();
    let human = Model::compile(&human_model.spec).unwrap();
    let pole = Model::compile(&ModelSpec::rigid_body(
        "pole",
        "pole",
        InertialSpec::solid_cylinder_y(5.0, 0.015, 1.0),
    ))
    .unwrap();
    Fixture {
        dir,
        web,
        urdf,
        robot,
        human_model,
        human,
        pole,
    }
}

/// A 2 s log at 200 Hz: the robot's base moves along x and its shoulder turns, the human stands, the pole
/// rises; a foot wrench with its CoP at (0.05, -0.02), a grip force; one failed solve at tick 101.
fn log_text(f: &Fixture, with_reference: bool) -> String {
    let mut h = vec!["time_s".to_string(), "grasp".into(), "status".into()];
    // The entities' columns named after their joints, as the scenario runner writes them; the ghost's in the
    // numbered form of older logs (`human_ref_q0`, ...), which the replay still reads.
    h.extend(
        mrqp_replay::state_columns("bot", &f.robot)
            .into_iter()
            .take(f.robot.nq),
    );
    h.extend(
        mrqp_replay::state_columns("human", &f.human)
            .into_iter()
            .take(f.human.nq),
    );
    if with_reference {
        h.extend((0..f.human.nq).map(|i| format!("human_ref_q{i}")));
    }
    h.extend(["x", "y", "z", "qx", "qy", "qz", "qw"].map(|c| format!("pole_q_base_{c}")));
    for c in ["bot_foot", "bot_grip"] {
        for a in ["fx_n", "fy_n", "fz_n", "nx_nm", "ny_nm", "nz_nm"] {
            h.push(format!("{c}_{a}"));
        }
    }
    h.push("human_com_margin_m".into());
    let mut s = h.join(",") + "\n";
    let human_q = mrqp_human::standing_configuration(&f.human_model);
    for k in 0..=400 {
        let t = k as f64 * 0.005;
        let mut row: Vec<String> = vec![
            t.to_string(),
            u8::from(t >= 1.0).to_string(),
            if k == 101 {
                "MaxIterations".into()
            } else {
                "Solved".into()
            },
        ];
        let q = [0.1 * t, 0.0, 0.8, 0.0, 0.0, 0.0, 1.0, 0.5 * t];
        row.extend(q.iter().map(f64::to_string));
        let mut hq = human_q.clone();
        hq[0] = 0.9;
        row.extend(hq.iter().map(f64::to_string));
        if with_reference {
            hq[0] = 1.2;
            row.extend(hq.iter().map(f64::to_string));
        }
        row.extend(
            [0.45, 0.0, 1.0 + 0.05 * t, 0.0, 0.0, 0.0, 1.0]
                .iter()
                .map(f64::to_string),
        );
        // f = (10, 0, 300) at p = (0.05, -0.02, 0): n = p × f.
        let (p, fo) = (Vec3::new(0.05, -0.02, 0.0), Vec3::new(10.0, 0.0, 300.0));
        let n = p.cross(fo);
        row.extend([fo.x, fo.y, fo.z, n.x, n.y, n.z].iter().map(f64::to_string));
        let g = if t >= 1.0 { 20.0 } else { 0.0 };
        row.extend(
            [g, 0.0, -5.0 * g / 20.0, 0.0, 0.0, 0.0]
                .iter()
                .map(f64::to_string),
        );
        row.push((0.05 - 0.1 * t).to_string());
        s += &(row.join(",") + "\n");
    }
    s
}

fn input<'a>(f: &'a Fixture, logs: &[(&str, PathBuf)]) -> ReplayInput<'a> {
    ReplayInput {
        title: "test <scene>".into(),
        subtitle: "kinematic".into(),
        entities: vec![
            Entity {
                name: "bot",
                model: &f.robot,
                look: Look::Urdf(&f.urdf),
            },
            Entity {
                name: "human",
                model: &f.human,
                look: Look::Human(&f.human_model),
            },
            Entity {
                name: "pole",
                model: &f.pole,
                look: Look::Cylinder,
            },
        ],
        ghosts: vec![Ghost {
            prefix: "human_ref",
            of: "human",
            label: "reference",
        }],
        contacts: vec![
            ContactArrow {
                contact: "bot_foot".into(),
                entity: "bot".into(),
                at: ArrowAt::Floor,
            },
            ContactArrow {
                contact: "bot_grip".into(),
                entity: "bot".into(),
                at: ArrowAt::Frame("palm".into()),
            },
        ],
        collision: vec![
            CollisionShape {
                entity: "bot".into(),
                frame: "palm".into(),
                name: "palm ball".into(),
                kind: CollisionKind::Sphere { radius: 0.06 },
                frame_from_shape: Se3::IDENTITY,
            },
            CollisionShape {
                entity: "human".into(),
                frame: "T8".into(),
                name: "torso".into(),
                kind: CollisionKind::Capsule {
                    a: [0.0, 0.0, -0.1],
                    b: [0.0, 0.0, 0.15],
                    radius: 0.12,
                },
                frame_from_shape: Se3::IDENTITY,
            },
        ],
        runs: logs
            .iter()
            .map(|(label, log)| RunInput {
                label: label.to_string(),
                log: log.clone(),
                supports: vec![("bot".into(), vec![[0.0, 0.0], [0.1, 0.0], [0.1, 0.1]])],
                stopped: None,
            })
            .collect(),
        summary: Some(serde_json::json!({"duration_s": 2.0, "note": "</script>"})),
        web_dir: Some(f.web.clone()),
        display_rate_hz: DISPLAY_RATE_HZ,
    }
}

fn meta(html: &str) -> Value {
    let start = html.find("id=\"mrqp-meta\">").unwrap() + "id=\"mrqp-meta\">".len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

fn asset(html: &str, name: &str) -> Vec<u8> {
    let key = format!("data-asset=\"{name}\"");
    let i = html.find(&key).unwrap_or_else(|| panic!("no asset {name}"));
    let rest = &html[i..];
    let head = &rest[..rest.find('>').unwrap()];
    let body = &rest[rest.find('>').unwrap() + 1..rest.find("</script>").unwrap()];
    let raw = b64(body);
    if head.contains("data-gzip=\"true\"") {
        let mut v = Vec::new();
        flate2_decode(&raw, &mut v);
        v
    } else {
        raw
    }
}

fn flate2_decode(raw: &[u8], out: &mut Vec<u8>) {
    // The gzip container: the test reads it with the same crate the writer uses (a dev-dependency of
    // nothing else), through its reader.
    let mut d = flate2::read::GzDecoder::new(raw);
    d.read_to_end(out).unwrap();
}

fn b64(s: &str) -> Vec<u8> {
    let mut out = Vec::new();
    let (mut acc, mut bits) = (0u32, 0);
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => continue,
        };
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    out
}

/// Decodes channel `c` of a run's data block (what the page does).
fn channel(html: &str, run: &Value, c: usize) -> Vec<f64> {
    let bytes = asset(html, run["data"].as_str().unwrap());
    let n = run["frames"].as_u64().unwrap() as usize;
    let scale = run["scales"][c].as_f64().unwrap();
    let mut acc = 0i32;
    (0..n)
        .map(|k| {
            let i = (c * n + k) * 4;
            acc = acc.wrapping_add(i32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()));
            if acc == i32::MIN {
                f64::NAN
            } else {
                f64::from(acc) * scale
            }
        })
        .collect()
}

#[test]
fn the_page_holds_the_library_models_and_every_run_frame() {
    let f = fixture();
    let log = f.dir.path().join("log.csv");
    std::fs::write(&log, log_text(&f, true)).unwrap();
    let out = f.dir.path().join("replay.html");
    let w = mrqp_replay::write(&out, &input(&f, &[("main", log)])).unwrap();
    let html = std::fs::read_to_string(&out).unwrap();
    assert_eq!(w.bytes, html.len());
    assert!(w.warnings.is_empty(), "{:?}", w.warnings);
    // 2 s at 50 frames per second, both ends.
    assert_eq!(w.frames, 101);
    assert!(html.contains("<title>test &lt;scene&gt;</title>"));
    assert!(
        html.contains("Copyright test authors"),
        "the library's licence is in the file"
    );
    let m = meta(&html);
    assert!(
        !html.contains("\"note\":\"</script>\""),
        "JSON is escaped inside the script element"
    );
    assert_eq!(m["summary"]["note"], "</script>");
    // The collision shapes: the palm ball drawn in the arm's link (the palm is a fixed child 0.3 m below
    // it), in its own frame at the origin; the torso capsule on T8, turned from three.js's y onto z.
    let bot = m["models"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["name"] == "bot")
        .unwrap();
    let ball = &bot["collision"][0];
    assert_eq!(
        (ball["kind"].as_str(), ball["link"].as_str()),
        (Some("sphere"), Some("arm"))
    );
    assert_eq!(ball["radius"], 0.06);
    let p: Vec<f64> = ball["link_from_mesh"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (p[2] + 0.3).abs() < 1e-12 && p[0].abs() < 1e-12 && (p[6] - 1.0).abs() < 1e-12,
        "{p:?}"
    );
    let human = m["models"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["name"] == "human")
        .unwrap();
    let torso = &human["collision"][0];
    assert_eq!(
        (torso["kind"].as_str(), torso["link"].as_str()),
        (Some("capsule"), Some("T8"))
    );
    assert!((torso["length"].as_f64().unwrap() - 0.25).abs() < 1e-12);
    let p: Vec<f64> = torso["frame_from_mesh"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let q = Quat::from_xyzw(&p[3..7]);
    assert!(
        (q.rotate(Vec3::Y) - Vec3::Z).norm() < 1e-12 && (p[2] - 0.025).abs() < 1e-12,
        "{p:?}"
    );
    // The library's modules, relative imports rewritten to the import map's names.
    let module = String::from_utf8(asset(&html, "three/build/three.module.js")).unwrap();
    assert!(module.contains("from 'three/build/three.core.js'"), "{module}");
    let loader = String::from_utf8(asset(&html, "three/examples/jsm/loaders/ColladaLoader.js")).unwrap();
    assert!(loader.contains("from 'three/examples/jsm/loaders/collada/ColladaParser.js'"));
    // The robot's URDF, its mesh and the mesh's texture; the human's model as URDF.
    assert_eq!(asset(&html, "urdf/bot"), URDF.as_bytes());
    assert_eq!(asset(&html, "mesh/body.dae"), DAE.as_bytes());
    assert_eq!(asset(&html, "mesh/skin.jpg"), [0xff, 0xd8, 0xff, 0xd9]);
    let human_urdf = String::from_utf8(asset(&html, "urdf/human")).unwrap();
    let back = Model::compile(
        &mrqp_urdf::parse_str(&human_urdf, RootJoint::FreeFlyer)
            .unwrap()
            .spec,
    )
    .unwrap();
    assert_eq!((back.nq, back.names.clone()), (f.human.nq, f.human.names.clone()));

    let models = m["models"].as_array().unwrap();
    assert_eq!(
        models[0]["links"],
        serde_json::json!(["base", "arm"]),
        "links with visuals"
    );
    assert_eq!(models[1]["shapes"].as_array().unwrap().len(), 23);
    assert_eq!(models[2]["look"], "cylinder");
    let run = &m["runs"][0];
    assert_eq!(run["frames"], 101);
    assert_eq!(run["ticks"], 401);
    assert_eq!(run["grasp_time"], 1.0);
    // The failed solve at tick 101 (t = 0.505 s) shows on the frame that covers it (t = 0.52 s).
    let names = run["status_names"].as_array().unwrap();
    let status: Vec<&str> = run["status"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| names[i.as_u64().unwrap() as usize].as_str().unwrap())
        .collect();
    assert_eq!(status[26], "MaxIterations");
    assert_eq!(status.iter().filter(|s| **s != "Solved").count(), 1);
    let times = channel(&html, run, run["time"].as_u64().unwrap() as usize);
    assert!((times[26] - 0.52).abs() < 1e-6 && (times[100] - 2.0).abs() < 1e-6);

    // Entities: the robot, the human, the pole and the reference ghost, with their link poses.
    let ents = run["entities"].as_array().unwrap();
    let names: Vec<&str> = ents.iter().map(|e| e["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["bot", "human", "pole", "human_ref"]);
    assert_eq!(ents[3]["ghost"], true);
    let bot = ents[0]["ch"].as_u64().unwrap() as usize;
    // The base at t = 2 s: x = 0.2, z = 0.8; the arm: base + (0, 0.2, 0.3), turned 1 rad about y.
    let frame = 100;
    let at = |c: usize| channel(&html, run, c)[frame];
    assert!((at(bot) - 0.2).abs() < 1e-5 && (at(bot + 2) - 0.8).abs() < 1e-5);
    assert!((at(bot + 7) - 0.2).abs() < 1e-5 && (at(bot + 8) - 0.2).abs() < 1e-5);
    assert!((at(bot + 9) - 1.1).abs() < 1e-5);
    let q = Quat::from_xyzw(&[at(bot + 10), at(bot + 11), at(bot + 12), at(bot + 13)]);
    let want = Quat::from_axis_angle(Vec3::Y, 1.0);
    assert!(q.dot(&want).abs() > 1.0 - 1e-9, "{q:?}");
    // The robot's CoM (2 kg at the base, 1 kg at 0.15 m down the arm).
    let com = ents[0]["com"].as_u64().unwrap() as usize;
    let arm_com_x = 0.2 - 0.15 * 1f64.sin();
    assert!((at(com) - (2.0 * 0.2 + arm_com_x) / 3.0).abs() < 1e-5);
    // The ghost is the reference, 0.3 m ahead of the human.
    let (h, g) = (
        ents[1]["ch"].as_u64().unwrap() as usize,
        ents[3]["ch"].as_u64().unwrap() as usize,
    );
    assert!((at(g) - at(h) - 0.3).abs() < 1e-5);

    // Arrows: the foot's at its CoP on the floor, the grip's at the palm, 0.3 m below the shoulder.
    let arrows = run["arrows"].as_array().unwrap();
    let foot = arrows[0]["ch"].as_u64().unwrap() as usize;
    assert_eq!(arrows[0]["floor"], true);
    assert!((at(foot) - 0.05).abs() < 1e-5 && (at(foot + 1) + 0.02).abs() < 1e-5 && at(foot + 2) == 0.0);
    assert!((at(foot + 5) - 300.0).abs() < 1e-3);
    let grip = arrows[1]["ch"].as_u64().unwrap() as usize;
    assert!((at(grip) - (0.2 - 0.3 * 1f64.sin())).abs() < 1e-5);
    assert!((at(grip + 3) - 20.0).abs() < 1e-3);
    assert_eq!(
        channel(&html, run, grip + 3)[0],
        0.0,
        "no grip force before the grasp"
    );
    // The series present in the log.
    let series: Vec<&str> = run["series"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["key"].as_str().unwrap())
        .collect();
    assert_eq!(series, ["human_com_margin_m"]);
}

#[test]
fn a_partial_or_damaged_log_gives_a_page_with_what_was_logged() {
    let f = fixture();
    let text = log_text(&f, false);
    // Cut in the middle of a line (a run stopped while writing), one damaged line before.
    let cut = text.len() * 2 / 3;
    let mut partial = text[..cut].to_string();
    let line_7 = partial.match_indices('\n').nth(7).unwrap().0;
    partial.replace_range(line_7 + 1..line_7 + 5, "zzzz");
    let log = f.dir.path().join("log.csv");
    std::fs::write(&log, &partial).unwrap();
    let missing = f.dir.path().join("log_missing.csv");
    let empty = f.dir.path().join("log_empty.csv");
    std::fs::write(&empty, "").unwrap();
    let out = f.dir.path().join("replay.html");
    let w = mrqp_replay::write(
        &out,
        &input(&f, &[("main", log), ("gone", missing), ("empty", empty)]),
    )
    .unwrap();
    let complete_rows = partial.matches('\n').count() - 1;
    let m = meta(&std::fs::read_to_string(&out).unwrap());
    let run = &m["runs"][0];
    assert_eq!(
        run["ticks"].as_u64().unwrap() as usize,
        complete_rows - 1,
        "the damaged line is skipped"
    );
    assert!(run["frames"].as_u64().unwrap() > 10);
    let warnings = w.warnings.join("\n");
    assert!(warnings.contains("incomplete"), "{warnings}");
    assert!(
        warnings.contains("1 damaged line(s) skipped (first: line 9"),
        "{warnings}"
    );
    assert!(warnings.contains("cannot be read"), "{warnings}");
    assert!(warnings.contains("empty"), "{warnings}");
    assert_eq!(m["runs"][1]["frames"], 0);
    assert!(
        m["runs"][0]["entities"].as_array().unwrap().len() == 3,
        "no reference columns: no ghost"
    );
}

#[test]
fn missing_files_and_bad_input_are_errors_that_say_what_to_do() {
    let f = fixture();
    let log = f.dir.path().join("log.csv");
    std::fs::write(&log, log_text(&f, false)).unwrap();
    let mut i = input(&f, &[("main", log.clone())]);
    i.web_dir = Some(f.dir.path().join("nowhere"));
    let e = Replay::build(&i).unwrap_err();
    assert!(matches!(e, ReplayError::Asset { .. }));
    let msg = e.to_string();
    assert!(
        msg.contains("nowhere") && msg.contains("cargo xtask models"),
        "{msg}"
    );

    std::fs::remove_file(f.urdf.parent().unwrap().join("meshes/skin.jpg")).unwrap();
    let msg = Replay::build(&input(&f, &[("main", log.clone())]))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("skin.jpg"), "{msg}");

    let mut i = input(&f, &[("main", log.clone())]);
    i.display_rate_hz = 0.0;
    assert!(matches!(Replay::build(&i).unwrap_err(), ReplayError::Input(_)));
    let mut i = input(&f, &[]);
    i.display_rate_hz = DISPLAY_RATE_HZ;
    assert!(Replay::build(&i).unwrap_err().to_string().contains("no run"));
    let mut i = input(&f, &[("main", log.clone())]);
    i.contacts[1].at = ArrowAt::Frame("no_such_frame".into());
    std::fs::write(f.urdf.parent().unwrap().join("meshes/skin.jpg"), [0u8]).unwrap();
    assert!(
        Replay::build(&i)
            .unwrap_err()
            .to_string()
            .contains("no_such_frame")
    );
    let mut i = input(&f, &[("main", log)]);
    i.collision[0].frame = "no_such_palm".into();
    let msg = Replay::build(&i).unwrap_err().to_string();
    assert!(msg.contains("no_such_palm") && msg.contains("palm ball"), "{msg}");
}

#[test]
fn a_replay_can_be_altered_on_purpose_for_negative_controls() {
    let f = fixture();
    let log = f.dir.path().join("log.csv");
    std::fs::write(&log, log_text(&f, false)).unwrap();
    let mut r = Replay::build(&input(&f, &[("main", log)])).unwrap();
    let before = r.runs[0].entities[0].poses[50][0];
    r.runs[0].entities[0].translate([0.03, 0.0, 0.0]);
    let after = r.runs[0].entities[0].poses[50][0];
    assert!((after[0] - before[0] - 0.03).abs() < 1e-15 && after[1..] == before[1..]);
    let out = f.dir.path().join("replay.html");
    r.write(&out).unwrap();
    let html = std::fs::read_to_string(&out).unwrap();
    let m = meta(&html);
    let x = channel(
        &html,
        &m["runs"][0],
        m["runs"][0]["entities"][0]["ch"].as_u64().unwrap() as usize,
    );
    assert!((x[50] - after[0]).abs() < 1e-5);
}

//! No input makes the reader panic: truncated documents, random edits and garbage all give a value or an
//! error.
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests")]

use mrqp_dynamics::sample::random_tree;
use mrqp_dynamics::{JointKind, Model, RootJoint};
use mrqp_spatial::Vec3;
use mrqp_test_support::SplitMix64;
use mrqp_urdf::{parse_str, write_urdf};

/// A document with every element kind the reader knows or ignores.
fn rich_document() -> String {
    let mut spec = random_tree(11, 12, RootJoint::FreeFlyer);
    for j in &mut spec.joints {
        if j.kind == JointKind::Spherical {
            j.kind = JointKind::Continuous { axis: Vec3::Y };
        }
    }
    let text = write_urdf(&spec).unwrap();
    let extras = r#"  <material name="m"><color rgba="1 0 0 1"/></material>
  <transmission name="t"><joint name="joint1"/></transmission>
  <gazebo reference="link0"><mu1>1</mu1></gazebo>
  <!-- a comment --><?pi data?>
</robot>"#;
    text.replace("</robot>\n", extras)
        .replace(
            "<link name=\"link1\">",
            "<link name=\"link1\"><visual><geometry><mesh filename=\"package://x/y.stl\"/></geometry></visual>",
        )
        .replace("<robot name", "<robot version=\"1.1\" name")
}

/// Parses; the result must be an error or a model that compiles.
fn check(doc: &str) -> bool {
    match parse_str(doc, RootJoint::FreeFlyer) {
        Ok(u) => {
            Model::compile(&u.spec).unwrap();
            // Errors must display.
            true
        }
        Err(e) => {
            assert!(!e.to_string().is_empty());
            false
        }
    }
}

#[test]
fn the_rich_document_parses() {
    let doc = rich_document();
    assert!(check(&doc), "{doc}");
}

#[test]
fn every_truncation_is_an_error_or_a_model() {
    let doc = rich_document();
    let mut ok = 0;
    for (i, _) in doc.char_indices() {
        ok += check(&doc[..i]) as usize;
    }
    // The document ends with `</robot>`: every cut leaves it incomplete.
    assert_eq!(ok, 0, "{ok} truncations parsed");
}

#[test]
fn random_edits_never_panic() {
    let doc = rich_document();
    let bytes = doc.as_bytes();
    let alphabet = b"<>&;\"'/= \n\t!?-[]x0.e9#abc";
    let mut rng = SplitMix64::new(42);
    let mut parsed = 0;
    for _ in 0..3000 {
        let mut b = bytes.to_vec();
        for _ in 0..1 + rng.next_u64() % 3 {
            let k = (rng.next_u64() as usize) % b.len();
            let c = alphabet[(rng.next_u64() as usize) % alphabet.len()];
            match rng.next_u64() % 3 {
                0 => b[k] = c,
                1 => {
                    b.remove(k);
                }
                _ => b.insert(k, c),
            }
        }
        // The document is ASCII, the edits too: still UTF-8.
        let s = String::from_utf8(b).unwrap();
        parsed += check(&s) as usize;
    }
    assert!(
        parsed > 0 && parsed < 3000,
        "{parsed} of 3000 edited documents parsed"
    );
}

#[test]
fn garbage_never_panics() {
    let mut rng = SplitMix64::new(7);
    for len in [0usize, 1, 2, 5, 17, 100, 1000] {
        for _ in 0..200 {
            let s: String = (0..len)
                .map(|_| char::from_u32((rng.next_u64() % 0x2FF) as u32).unwrap_or('?'))
                .collect();
            check(&s);
            check(&format!("<robot name=\"g\">{s}</robot>"));
        }
    }
    for s in [
        "<robot name=\"r\"><link name=\"a\"><inertial><mass value=\"1e308\"/><inertia ixx=\"1e308\" ixy=\"1e308\" ixz=\"1e308\" iyy=\"1e308\" iyz=\"1e308\" izz=\"1e308\"/></inertial></link></robot>",
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><origin xyz=\"1e308 -1e308 1e308\" rpy=\"1e308 1e308 1e308\"/><axis xyz=\"1e-320 0 0\"/><limit lower=\"-1e308\" upper=\"1e308\" effort=\"0\" velocity=\"0\"/></joint></robot>",
        &"<a>".repeat(100_000),
        &format!("<robot name=\"{}\"/>", "x".repeat(100_000)),
        "\u{feff}",
        "<robot name=\"r\"><link name=\"\u{0}\"/></robot>",
    ] {
        check(s);
    }
}

/// A chain of `n` joints of this type.
fn chain(n: usize, ty: &str) -> String {
    let mut s = String::from("<robot name=\"chain\">\n");
    for i in 0..=n {
        s.push_str(&format!("<link name=\"l{i}\"/>\n"));
    }
    for i in 0..n {
        s.push_str(&format!(
            "<joint name=\"j{i}\" type=\"{ty}\"><parent link=\"l{i}\"/><child link=\"l{}\"/></joint>\n",
            i + 1
        ));
    }
    s.push_str("</robot>\n");
    s
}

#[test]
fn very_deep_trees_are_an_error_not_a_stack_overflow() {
    use mrqp_urdf::{MAX_TREE_DEPTH, UrdfError};
    let u = parse_str(&chain(MAX_TREE_DEPTH, "continuous"), RootJoint::FreeFlyer).unwrap();
    assert_eq!(Model::compile(&u.spec).unwrap().nv, 6 + MAX_TREE_DEPTH);
    for n in [MAX_TREE_DEPTH + 1, 50_000] {
        let e = parse_str(&chain(n, "fixed"), RootJoint::FreeFlyer).unwrap_err();
        let UrdfError::TooDeep { link, limit, at } = &e else {
            panic!("{e:?}")
        };
        assert_eq!(
            (link.as_str(), *limit),
            (format!("l{}", MAX_TREE_DEPTH + 1).as_str(), MAX_TREE_DEPTH)
        );
        assert_eq!(at.line, MAX_TREE_DEPTH as u32 + 3);
    }
}

//! Every error path: the variant, the line and column, and a message that names the element and the link or
//! joint at fault.
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests")]

use mrqp_dynamics::{ModelError, RootJoint};
use mrqp_urdf::{UrdfError, load_file, parse_str};

const INERTIAL: &str =
    r#"<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

fn err(xml: &str) -> UrdfError {
    match parse_str(xml, RootJoint::FreeFlyer) {
        Err(e) => e,
        Ok(u) => panic!("expected an error, got {:?}\n{xml}", u.spec),
    }
}

/// The line of the error's location.
fn line(e: &UrdfError) -> u32 {
    e.location()
        .unwrap_or_else(|| panic!("no location in {e:?}"))
        .line
}

/// Asserts the message contains every piece.
fn says(e: &UrdfError, pieces: &[&str]) {
    let msg = e.to_string();
    for p in pieces {
        assert!(msg.contains(p), "message {msg:?} should contain {p:?}");
    }
}

/// A robot: links `a` and `b` on lines 2 and 3, then `body` from line 4 on.
fn robot(body: &str) -> String {
    format!(
        "<robot name=\"r\">\n  <link name=\"a\">{INERTIAL}</link>\n  <link name=\"b\">{INERTIAL}</link>\n{body}\n</robot>"
    )
}

/// [`robot`] with a joint `j` from `a` to `b` on line 4, of this type and content.
fn joint(ty: &str, content: &str) -> String {
    robot(&format!(
        "  <joint name=\"j\" type=\"{ty}\"><parent link=\"a\"/><child link=\"b\"/>{content}</joint>"
    ))
}

#[test]
fn malformed_xml_reports_line_and_column() {
    let e = err("<robot name=\"r\">\n  <link name=\"a\">\n  </lnk>\n</robot>");
    let UrdfError::Xml { at, message } = &e else {
        panic!("{e:?}")
    };
    assert_eq!((at.line, at.column), (3, 3));
    assert!(message.contains("</lnk>"), "{message}");
    says(&e, &["line 3, column 3", "malformed XML"]);

    for (xml, l) in [
        ("<robot name=\"r\">\n  <link name=\"a\"\n", 2),
        (
            "<robot name=\"r\">\n<link name=\"a\"/>\n<link name='b\"/>\n</robot>",
            3,
        ),
        ("<robot name=\"r\">\n\n<joint name=j/>\n</robot>", 3),
        ("<robot name=\"r\"><link name=\"a\"/></robot>\n<robot/>", 2),
        ("<robot name=\"r\">\n<link name=\"a&b\"/></robot>", 2),
        ("", 1),
    ] {
        let e = err(xml);
        assert!(matches!(e, UrdfError::Xml { .. }), "{e:?}");
        assert_eq!(line(&e), l, "{xml:?}: {e}");
    }
}

#[test]
fn malformed_file_reports_path_line_and_column() {
    let dir = std::env::temp_dir().join(format!("mrqp-urdf-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("broken.urdf");
    std::fs::write(
        &path,
        "<robot name=\"r\">\n  <link name=\"a\">\n  </lnk>\n</robot>",
    )
    .unwrap();
    let e = load_file(&path, RootJoint::FreeFlyer).unwrap_err();
    assert!(matches!(e, UrdfError::Xml { .. }), "{e:?}");
    says(&e, &[&format!("{}:3:3", path.display())]);
    assert_eq!(e.location().unwrap().file.as_deref(), Some(path.as_path()));
    // Semantic errors get the file too.
    std::fs::write(&path, robot("  <joint name=\"j\" type=\"ball\"/>")).unwrap();
    let e = load_file(&path, RootJoint::FreeFlyer).unwrap_err();
    says(&e, &[&format!("{}:4:3", path.display()), "joint 'j'", "ball"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_file_names_the_path() {
    let path = std::env::temp_dir().join("mrqp-urdf-no-such-dir/robot.urdf");
    let e = load_file(&path, RootJoint::FreeFlyer).unwrap_err();
    let UrdfError::Io { path: p, source } = &e else {
        panic!("{e:?}")
    };
    assert_eq!(p, &path);
    assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
    says(&e, &["mrqp-urdf-no-such-dir/robot.urdf"]);
}

#[test]
fn root_element_must_be_robot() {
    let e = err("<?xml version=\"1.0\"?>\n<sdf version=\"1.6\"/>");
    assert!(
        matches!(&e, UrdfError::NotARobot { found, .. } if found == "sdf"),
        "{e:?}"
    );
    assert_eq!(line(&e), 2);
    says(&e, &["<sdf>", "<robot>"]);
}

#[test]
fn missing_attributes() {
    let cases: Vec<(String, u32, &str, &str, &str)> = vec![
        (
            "<robot>\n<link name=\"a\"/></robot>".into(),
            1,
            "robot",
            "name",
            "the document",
        ),
        (robot("  <link/>"), 4, "link", "name", "robot 'r'"),
        (
            robot("  <joint type=\"fixed\"/>"),
            4,
            "joint",
            "name",
            "robot 'r'",
        ),
        (
            robot("  <joint name=\"j\"><parent link=\"a\"/><child link=\"b\"/></joint>"),
            4,
            "joint",
            "type",
            "joint 'j'",
        ),
        (
            robot(
                "  <link name=\"c\">\n    <inertial><mass/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>",
            ),
            5,
            "mass",
            "value",
            "link 'c'",
        ),
        (
            robot(
                "  <link name=\"c\">\n    <inertial><mass value=\"1\"/>\n<inertia ixx=\"1\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>",
            ),
            6,
            "inertia",
            "ixy",
            "link 'c'",
        ),
        (
            robot("  <joint name=\"j\" type=\"fixed\">\n<parent/><child link=\"b\"/></joint>"),
            5,
            "parent",
            "link",
            "joint 'j'",
        ),
        (
            joint("revolute", &format!("\n<axis/>{LIMIT}")),
            5,
            "axis",
            "xyz",
            "joint 'j'",
        ),
        (
            joint("revolute", "\n<limit lower=\"-1\" upper=\"1\" velocity=\"1\"/>"),
            5,
            "limit",
            "effort",
            "joint 'j'",
        ),
        (
            joint("continuous", "\n<limit effort=\"1\"/>"),
            5,
            "limit",
            "velocity",
            "joint 'j'",
        ),
    ];
    for (xml, l, element, attribute, owner) in cases {
        let e = err(&xml);
        let UrdfError::MissingAttribute {
            element: el,
            attribute: at,
            owner: ow,
            ..
        } = &e
        else {
            panic!("{e:?}\n{xml}")
        };
        assert_eq!(
            (el.as_str(), at.as_str(), ow.as_str()),
            (element, attribute, owner),
            "{xml}"
        );
        assert_eq!(line(&e), l, "{e}");
        says(&e, &[&format!("<{element}>"), &format!("'{attribute}'"), owner]);
    }
    // URDF 1.2: revolute and prismatic joints need both position limits.
    let xml =
        joint("prismatic", "\n<limit upper=\"1\"/>").replace("name=\"r\"", "name=\"r\" version=\"1.2\"");
    let e = err(&xml);
    assert!(
        matches!(&e, UrdfError::MissingAttribute { attribute, .. } if attribute == "lower"),
        "{e:?}"
    );
    assert_eq!(line(&e), 5);
}

#[test]
fn missing_elements() {
    let cases: Vec<(String, u32, &str, &str)> = vec![
        (
            robot("  <joint name=\"j\" type=\"fixed\"><child link=\"b\"/></joint>"),
            4,
            "parent",
            "joint 'j'",
        ),
        (
            robot("  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/></joint>"),
            4,
            "child",
            "joint 'j'",
        ),
        (
            robot(
                "  <link name=\"c\">\n<inertial><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>",
            ),
            5,
            "mass",
            "link 'c'",
        ),
        (
            robot("  <link name=\"c\"><inertial>\n<mass value=\"1\"/></inertial></link>"),
            4,
            "inertia",
            "link 'c'",
        ),
        (joint("revolute", ""), 4, "limit", "joint 'j'"),
        (
            joint("prismatic", "<axis xyz=\"0 0 1\"/>"),
            4,
            "limit",
            "joint 'j'",
        ),
    ];
    for (xml, l, element, owner) in cases {
        let e = err(&xml);
        let UrdfError::MissingElement {
            element: el,
            owner: ow,
            ..
        } = &e
        else {
            panic!("{e:?}\n{xml}")
        };
        assert_eq!((el.as_str(), ow.as_str()), (element, owner));
        assert_eq!(line(&e), l, "{e}");
        says(&e, &[&format!("<{element}>"), owner]);
    }
}

#[test]
fn duplicate_elements() {
    let e = err(&joint(
        "fixed",
        "\n<origin xyz=\"0 0 1\"/>\n<origin xyz=\"0 0 2\"/>",
    ));
    assert!(
        matches!(&e, UrdfError::DuplicateElement { element, owner, .. } if element == "origin" && owner == "joint 'j'")
    );
    assert_eq!(line(&e), 6);
    let e = err(&robot(&format!(
        "  <link name=\"c\">{INERTIAL}\n{INERTIAL}</link>"
    )));
    assert!(
        matches!(&e, UrdfError::DuplicateElement { element, .. } if element == "inertial"),
        "{e:?}"
    );
    assert_eq!(line(&e), 5);
    says(&e, &["link 'c'", "<inertial>"]);
}

#[test]
fn invalid_numbers() {
    let origin = |attrs: &str| joint("fixed", &format!("\n<origin {attrs}/>"));
    let cases: Vec<(String, u32, &str, &str)> = vec![
        (origin("xyz=\"1 2\""), 5, "xyz", "expected 3 numbers, found 2"),
        (origin("xyz=\"1 2 3 4\""), 5, "xyz", "expected 3 numbers, found 4"),
        (origin("rpy=\"a b c\""), 5, "rpy", "'a' is not a number"),
        (origin("xyz=\"1 x 2 3\""), 5, "xyz", "'x' is not a number"),
        (origin("xyz=\"nan 0 0\""), 5, "xyz", "not a finite number"),
        (origin("xyz=\"inf 0 0\""), 5, "xyz", "not a finite number"),
        (origin("xyz=\"1e999 0 0\""), 5, "xyz", "not a finite number"),
        (origin("xyz=\"\""), 5, "xyz", "found 0"),
        (
            robot(
                "  <link name=\"c\"><inertial>\n<mass value=\"NaN\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>",
            ),
            5,
            "value",
            "not a finite number",
        ),
        (
            robot(
                "  <link name=\"c\"><inertial><mass value=\"1\"/>\n<inertia ixx=\"-inf\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>",
            ),
            5,
            "ixx",
            "not a finite number",
        ),
        (
            joint(
                "revolute",
                "\n<limit lower=\"-1\" upper=\"one\" effort=\"1\" velocity=\"1\"/>",
            ),
            5,
            "upper",
            "not a number",
        ),
        (
            joint("revolute", &format!("\n<axis xyz=\"0 0 nan\"/>{LIMIT}")),
            5,
            "xyz",
            "not a finite number",
        ),
    ];
    for (xml, l, attribute, reason) in cases {
        let e = err(&xml);
        let UrdfError::InvalidNumber { attribute: a, .. } = &e else {
            panic!("{e:?}\n{xml}")
        };
        assert_eq!(a, attribute, "{e}");
        assert_eq!(line(&e), l, "{e}");
        says(&e, &[reason, attribute]);
    }
    // URDF 1.2 rejects negative effort and velocity limits; zero quaternions are not rotations.
    let v12 = joint("revolute", "\n<limit lower=\"-1\" upper=\"1\" effort=\"-3\"/>")
        .replace("name=\"r\"", "name=\"r\" version=\"1.2\"");
    let e = err(&v12);
    assert!(
        matches!(&e, UrdfError::InvalidNumber { attribute, .. } if attribute == "effort"),
        "{e:?}"
    );
    says(&e, &["joint 'j'", "negative"]);
    // Before 1.2 as well (urdfdom accepts it there): the fuzz target's inputs, a negative effort or velocity
    // that the writer could not write back. Negative control: with the check on 1.2 only, both parse.
    for limit in [
        "<limit lower=\"2\" effort=\"-2\" upper=\"50\" velocity=\"3\"/>",
        "<limit lower=\"-1\" upper=\"1\" effort=\"73.3\" velocity=\"-0.5\"/>",
    ] {
        let xml = joint("revolute", &format!("\n<axis xyz=\"0 1 0\"/>{limit}"))
            .replace("name=\"r\"", "name=\"r\" version=\"1.0\"");
        let e = err(&xml);
        assert!(
            matches!(&e, UrdfError::InvalidNumber { element, .. } if element == "limit"),
            "{e:?}\n{xml}"
        );
        assert_eq!(line(&e), 5, "{e}");
        says(&e, &["joint 'j'", "negative"]);
    }
    let q = joint("fixed", "\n<origin quat_xyzw=\"0 0 0 0\"/>")
        .replace("name=\"r\"", "name=\"r\" version=\"1.1\"");
    let e = err(&q);
    assert!(
        matches!(&e, UrdfError::InvalidNumber { attribute, .. } if attribute == "quat_xyzw"),
        "{e:?}"
    );
    assert_eq!(line(&e), 5);
}

#[test]
fn rpy_and_quaternion_together() {
    let xml = joint("fixed", "\n<origin rpy=\"0 0 1\" quat_xyzw=\"0 0 0 1\"/>")
        .replace("name=\"r\"", "name=\"r\" version=\"1.1\"");
    let e = err(&xml);
    assert!(
        matches!(&e, UrdfError::ConflictingAttributes { first, second, .. } if first == "rpy" && second == "quat_xyzw")
    );
    assert_eq!(line(&e), 5);
    says(&e, &["joint 'j'", "rpy", "quat_xyzw"]);
}

#[test]
fn unknown_and_unsupported_joint_types() {
    for ty in ["weird", "spherical", "Revolute", "ball"] {
        let e = err(&joint(ty, ""));
        assert!(
            matches!(&e, UrdfError::UnknownJointType { joint, kind, .. } if joint == "j" && kind == ty),
            "{e:?}"
        );
        assert_eq!(line(&e), 4);
        says(&e, &["joint 'j'", ty]);
    }
    for ty in ["floating", "planar"] {
        let e = err(&joint(ty, ""));
        assert!(
            matches!(&e, UrdfError::UnsupportedJointType { kind, .. } if kind == ty),
            "{e:?}"
        );
        assert_eq!(line(&e), 4);
        says(&e, &["joint 'j'", ty, "not supported"]);
    }
}

/// The model error inside a [`UrdfError::Model`] with its line.
fn model_err(xml: &str) -> (ModelError, u32, String) {
    let e = err(xml);
    let msg = e.to_string();
    let l = line(&e);
    let UrdfError::Model { source, .. } = e else {
        panic!("{e:?}")
    };
    (source, l, msg)
}

#[test]
fn joint_with_missing_parent_or_child_link() {
    let (e, l, msg) = model_err(&robot(
        "  <joint name=\"j\" type=\"fixed\">\n    <parent link=\"nowhere\"/><child link=\"b\"/></joint>",
    ));
    assert!(
        matches!(&e, ModelError::MissingLink { what: "joint parent", name, link } if name == "j" && link == "nowhere"),
        "{e:?}"
    );
    assert_eq!(l, 5);
    assert!(msg.contains("'j'") && msg.contains("'nowhere'"), "{msg}");
    let (e, l, _) = model_err(&robot(
        "  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/>\n<child link=\"zz\"/></joint>",
    ));
    assert!(
        matches!(
            &e,
            ModelError::MissingLink {
                what: "joint child",
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(l, 5);
}

#[test]
fn tree_structure_errors() {
    // Several roots.
    let (e, l, msg) = model_err(&robot(
        "  <link name=\"c\"/>\n  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>",
    ));
    assert!(
        matches!(&e, ModelError::RootCount { found } if found == &["a", "c"]),
        "{e:?}"
    );
    assert_eq!(l, 4);
    assert!(msg.contains("\"a\", \"c\""), "{msg}");
    // A cycle through every link: no root at all.
    let (e, l, _) = model_err(&robot(
        "  <joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n  <joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>",
    ));
    assert!(
        matches!(&e, ModelError::RootCount { found } if found.is_empty()),
        "{e:?}"
    );
    assert_eq!(l, 1);
    // A cycle beside a root.
    let (e, l, msg) = model_err(&robot(
        "  <link name=\"c\"/>\n  <joint name=\"j1\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n  <joint name=\"j2\" type=\"fixed\"><parent link=\"c\"/><child link=\"b\"/></joint>",
    ));
    assert!(matches!(&e, ModelError::Cycle { link } if link == "b"), "{e:?}");
    assert_eq!(l, 3);
    assert!(msg.contains("cycle") && msg.contains("'b'"), "{msg}");
    // Two parents.
    let (e, l, _) = model_err(&robot(
        "  <link name=\"c\"/>\n  <joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>\n  <joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>",
    ));
    assert!(
        matches!(&e, ModelError::MultipleParents { link, second, .. } if link == "c" && second == "j2"),
        "{e:?}"
    );
    assert_eq!(l, 6);
    // Duplicate names.
    let (e, l, _) = model_err(&robot("  <link name=\"a\"/>"));
    assert!(
        matches!(&e, ModelError::DuplicateName { what: "link", name } if name == "a"),
        "{e:?}"
    );
    assert_eq!(l, 4);
    let (e, l, _) = model_err(&robot(
        "  <link name=\"c\"/>\n  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>",
    ));
    assert!(
        matches!(&e, ModelError::DuplicateName { what: "joint", name } if name == "j"),
        "{e:?}"
    );
    assert_eq!(l, 6);
    // No link at all.
    let (e, l, _) = model_err("<robot name=\"empty\">\n</robot>");
    assert!(matches!(&e, ModelError::Empty { .. }), "{e:?}");
    assert_eq!(l, 1);
}

#[test]
fn invalid_inertias_name_the_link() {
    let link = |mass: &str, ixx: &str, ixy: &str| {
        robot(&format!(
            "  <link name=\"heavy\">\n    <inertial><mass value=\"{mass}\"/><inertia ixx=\"{ixx}\" ixy=\"{ixy}\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>\n  </link>\n  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"heavy\"/></joint>\n  <joint name=\"k\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>"
        ))
    };
    for (xml, reason) in [
        (link("-2", "1", "0"), "negative mass"),
        (link("1", "-1", "0"), "positive semi-definite"),
        (link("1", "1", "5"), "positive semi-definite"),
    ] {
        let (e, l, msg) = model_err(&xml);
        assert!(
            matches!(&e, ModelError::InvalidInertia { link, .. } if link == "heavy"),
            "{e:?}"
        );
        assert_eq!(l, 5);
        assert!(msg.contains("'heavy'") && msg.contains(reason), "{msg}");
    }
}

/// Found by the `urdf` fuzz target (`cargo xtask fuzz`): finite but huge tensor entries (an off-diagonal
/// 1e308) passed the checks and compiled into a non-finite spatial inertia. The exact input, then the same
/// entry in the test robot.
#[test]
fn overflowing_inertias_are_refused_naming_the_link() {
    let found = r#"<robot name="arm">
  <link name="base"/>
  <link name="upper">
    <inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="01e308" izz="0.01"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <origin xyz="0 0 0.5" rpy="0 0 1.57"/>
    <parent link="base"/><child link="upper"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="50" velocity="3"/>
  </joint>
</robot>
"#;
    let (e, l, msg) = model_err(found);
    assert!(
        matches!(&e, ModelError::InvalidInertia { link, .. } if link == "upper"),
        "{e:?}"
    );
    assert_eq!(l, 4);
    assert!(msg.contains("'upper'") && msg.contains("too large"), "{msg}");
    let heavy = robot(
        "  <link name=\"heavy\">\n    <inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"1e308\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>\n  </link>\n  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"heavy\"/></joint>\n  <joint name=\"k\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>",
    );
    let (e, _, msg) = model_err(&heavy);
    assert!(
        matches!(&e, ModelError::InvalidInertia { link, .. } if link == "heavy"),
        "{e:?}"
    );
    assert!(msg.contains("too large"), "{msg}");
    // A large but representable tensor still compiles (the check is on overflow, not on size).
    let large = robot(
        "  <link name=\"heavy\">\n    <inertial><mass value=\"1\"/><inertia ixx=\"1e150\" ixy=\"0\" ixz=\"0\" iyy=\"1e150\" iyz=\"0\" izz=\"1e150\"/></inertial>\n  </link>\n  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"heavy\"/></joint>\n  <joint name=\"k\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>",
    );
    assert!(parse_str(&large, RootJoint::FreeFlyer).is_ok());
}

#[test]
fn invalid_joints_name_the_joint() {
    let (e, l, msg) = model_err(&joint("revolute", &format!("<axis xyz=\"0 0 0\"/>{LIMIT}")));
    assert!(
        matches!(&e, ModelError::InvalidJoint { joint, .. } if joint == "j"),
        "{e:?}"
    );
    assert_eq!(l, 4);
    assert!(msg.contains("axis"), "{msg}");
    // Inverted limits (urdfdom accepts them before URDF 1.2; they are rejected here).
    let (e, _, msg) = model_err(&joint(
        "revolute",
        "<limit lower=\"1\" upper=\"-1\" effort=\"1\" velocity=\"1\"/>",
    ));
    assert!(
        matches!(&e, ModelError::InvalidJoint { joint, .. } if joint == "j"),
        "{e:?}"
    );
    assert!(msg.contains("lower limit"), "{msg}");
    // A joint named like the free-flyer.
    let (e, _, _) = model_err(&robot(
        "  <joint name=\"root_joint\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>",
    ));
    assert!(
        matches!(&e, ModelError::DuplicateName { what: "joint", name } if name == "root_joint"),
        "{e:?}"
    );
}

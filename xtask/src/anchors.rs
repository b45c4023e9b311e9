//! Reference timings for `cargo xtask bench`, keyed by criterion benchmark id.
//!
//! Transcribed from the project's performance anchors (`shared/reference/anchors.md`: medians in µs measured
//! on a 2-core x86-64 machine of the project's kind; Pinocchio 4.1.0 and TSID 1.10.0 from their wheels, C++
//! compiled header-only with `-O3 -march=native` against the wheels' headers). Compare ratios measured in one
//! run, not absolute numbers across days: those machines drift by up to 1.6x. (The "pinocchio C++" column of
//! `cargo xtask bench` is measured in the same run instead, built for generic x86-64 like the Rust side:
//! ADR 0021.)
//!
//! Where the source gives a range, [`Anchor::us`] is its midpoint and [`Anchor::source`] quotes the range.

/// One reference timing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anchor {
    /// Criterion benchmark id (`rnea/jvrc1`, `qp/active_set/cold/196`, ...).
    pub name: &'static str,
    /// Reference median (µs).
    pub us: f64,
    /// What was measured, and how.
    pub source: &'static str,
}

const PIN_JVRC1: &str = "Pinocchio 4.1.0 C++ header-only, JVRC-1 (nq 51, nv 50)";
const PIN_HUMAN: &str = "Pinocchio 4.1.0 C++ header-only, human22sph (nq 95, nv 72)";

const fn a(name: &'static str, us: f64, source: &'static str) -> Anchor {
    Anchor { name, us, source }
}

/// The anchors. Rows of the bench table without an entry here show "-".
pub const ANCHORS: &[Anchor] = &[
    // Rigid-body dynamics, free-flyer root.
    a("rnea/jvrc1", 7.9, PIN_JVRC1),
    a("nle/jvrc1", 7.6, PIN_JVRC1),
    a("crba/jvrc1", 5.0, PIN_JVRC1),
    a("aba/jvrc1", 14.9, PIN_JVRC1),
    a("joint_jacobians/jvrc1", 2.5, PIN_JVRC1),
    a(
        "com_jacobian/jvrc1",
        6.0,
        "Pinocchio 4.1.0 C++ header-only, JVRC-1: centerOfMass + jacobianCenterOfMass",
    ),
    a(
        "forward_kinematics/jvrc1",
        4.4,
        "Pinocchio 4.1.0 C++ header-only, JVRC-1: forwardKinematics(q, v, a)",
    ),
    a("frames_forward_kinematics/jvrc1", 3.3, PIN_JVRC1),
    a("ccrba/jvrc1", 4.9, PIN_JVRC1),
    a("rnea/human22sph", 3.45, PIN_HUMAN),
    a("nle/human22sph", 3.69, PIN_HUMAN),
    a("crba/human22sph", 4.99, PIN_HUMAN),
    a("aba/human22sph", 8.88, PIN_HUMAN),
    a("joint_jacobians/human22sph", 1.33, PIN_HUMAN),
    a(
        "com_jacobian/human22sph",
        2.96,
        "Pinocchio 4.1.0 C++ header-only, human22sph: centerOfMass + jacobianCenterOfMass",
    ),
    a(
        "forward_kinematics/human22sph",
        2.13,
        "Pinocchio 4.1.0 C++ header-only, human22sph: forwardKinematics(q, v, a)",
    ),
    a("frames_forward_kinematics/human22sph", 1.27, PIN_HUMAN),
    a("ccrba/human22sph", 2.41, PIN_HUMAN),
    // Whole-body QPs, solved cold unless noted.
    a(
        "qp/active_set/cold/62",
        97.5,
        "TSID Talos QP (62 vars): DAQP 94-101 (eiquadprog-fast C++ 82-116)",
    ),
    a(
        "qp/clarabel/62",
        1400.0,
        "TSID Talos QP (62 vars): Clarabel 0.11.1 from Rust, setup excluded",
    ),
    a(
        "qp/active_set/cold/196",
        1965.0,
        "three-entity QP, torques eliminated (196 vars): DAQP 1850-2080 (eiquadprog 2470)",
    ),
    a(
        "qp/clarabel/196",
        13000.0,
        "three-entity QP, torques eliminated (196 vars): Clarabel 0.11.1 from Rust, setup excluded",
    ),
    a(
        "qp/active_set/cold/294",
        6075.0,
        "three-entity QP, torques as variables (294 vars): DAQP 5550-6600",
    ),
    a(
        "qp/clarabel/294",
        6800.0,
        "three-entity QP, torques as variables (294 vars): Clarabel 0.11.1 from Rust, setup excluded",
    ),
    // Targets.
    a(
        "step/three_entity",
        1000.0,
        "target: one 1 kHz control tick of the three-entity problem",
    ),
];

/// The anchor of a benchmark id, if any.
pub fn lookup(name: &str) -> Option<&'static Anchor> {
    ANCHORS.iter().find(|a| a.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anchors_are_unique_positive_and_sourced() {
        for (i, x) in ANCHORS.iter().enumerate() {
            assert!(x.us > 0.0 && x.us.is_finite(), "{}", x.name);
            assert!(!x.source.is_empty(), "{}", x.name);
            assert!(ANCHORS[..i].iter().all(|y| y.name != x.name), "{} twice", x.name);
        }
        assert_eq!(lookup("aba/jvrc1").map(|a| a.us), Some(14.9));
        assert_eq!(lookup("ccrba/human22sph").map(|a| a.us), Some(2.41));
        assert!(lookup("integrate/jvrc1").is_none());
    }
}

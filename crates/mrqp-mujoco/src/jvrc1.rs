//! JVRC-1's actuation data for MuJoCo, from the robot's public MuJoCo description and mc_mujoco.
//!
//! - **Armature** (reflected rotor inertia, kg·m²) per joint: `isri-aist/jvrc_mj_description`,
//!   `xml/jvrc1.xml` (BSD-2-Clause), the `armature` attribute of each joint; its joints also carry a viscous
//!   damping of 0.2 N·m·s/rad (the file's joint default).
//! - **PD gains** (N·m/rad, N·m·s/rad) per joint group: mc_mujoco's JVRC-1 defaults (`rohanpsingh/mc_mujoco`,
//!   as summarised in the project's reference notes): hips 5000/30, knees 6000/50, ankles 3000/20, waist
//!   5000/32, neck 1000/21, shoulders 1100/70, elbows 1200/80, wrists 500/24, fingers 501/25.

/// Joint damping of every JVRC-1 joint (N·m·s/rad), `jvrc1.xml`'s joint default.
pub const DAMPING: f64 = 0.2;

/// The armature (kg·m²) of a JVRC-1 joint by name (the same for the left and right joints), `None` for a
/// name that is not a JVRC-1 joint.
pub fn armature(joint: &str) -> Option<f64> {
    let base = joint
        .strip_prefix("R_")
        .or_else(|| joint.strip_prefix("L_"))
        .unwrap_or(joint);
    Some(match base {
        "HIP_P" => 0.1925,
        "HIP_R" => 0.1813,
        "HIP_Y" => 0.1237,
        "KNEE" => 0.1305,
        "ANKLE_R" => 0.0653,
        "ANKLE_P" => 0.1337,
        "WAIST_Y" => 0.1221,
        "WAIST_P" => 0.1813,
        "WAIST_R" => 0.1054,
        "NECK_Y" => 0.0567,
        "NECK_R" => 0.0596,
        "NECK_P" => 0.0596,
        "SHOULDER_P" => 0.1210,
        "SHOULDER_R" => 0.1210,
        "SHOULDER_Y" => 0.1231,
        "ELBOW_P" => 0.1054,
        "ELBOW_Y" => 0.1240,
        "WRIST_R" => 0.0876,
        "WRIST_Y" => 0.1240,
        "UTHUMB" => 0.0130,
        "LTHUMB" => 0.0320,
        "UINDEX" => 0.0073,
        "LINDEX" => 0.0039,
        "ULITTLE" => 0.0073,
        "LLITTLE" => 0.0039,
        _ => return None,
    })
}

/// mc_mujoco's PD gains `(k_p, k_d)` of a JVRC-1 joint by name, `None` for an unknown name.
pub fn position_gains(joint: &str) -> Option<(f64, f64)> {
    let base = joint
        .strip_prefix("R_")
        .or_else(|| joint.strip_prefix("L_"))
        .unwrap_or(joint);
    Some(if base.starts_with("HIP") {
        (5000.0, 30.0)
    } else if base == "KNEE" {
        (6000.0, 50.0)
    } else if base.starts_with("ANKLE") {
        (3000.0, 20.0)
    } else if base.starts_with("WAIST") {
        (5000.0, 32.0)
    } else if base.starts_with("NECK") {
        (1000.0, 21.0)
    } else if base.starts_with("SHOULDER") {
        (1100.0, 70.0)
    } else if base.starts_with("ELBOW") {
        (1200.0, 80.0)
    } else if base.starts_with("WRIST") {
        (500.0, 24.0)
    } else if ["UTHUMB", "LTHUMB", "UINDEX", "LINDEX", "ULITTLE", "LLITTLE"].contains(&base) {
        (501.0, 25.0)
    } else {
        return None;
    })
}

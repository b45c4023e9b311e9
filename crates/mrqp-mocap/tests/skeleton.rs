//! The skeleton map: MVN motions written as CMU, Mixamo and Z-up BVH skeletons come back onto MVN's segments
//! with their orientations and joint angles; wrong or incomplete skeletons are refused with a reason.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp_mocap::angles::{JointAngleModel, MvnAngleSequence};
use mrqp_mocap::convention::{BvhConvention, ConventionOptions, write_convention_bvh};
use mrqp_mocap::skeleton::{SegmentSource, SkeletonOptions, UpAxis, map_skeleton};
use mrqp_mocap::testing::{SyntheticOptions, synthetic_clip};
use mrqp_mocap::{Clip, TakeOptions, mvn, read_take};
use std::path::{Path, PathBuf};

fn source() -> Clip {
    synthetic_clip(&SyntheticOptions {
        frames: 40,
        frame_rate: 60.0,
        seed: 7,
        amplitude_deg: 35.0,
        derivatives: false,
    })
    .unwrap()
}

fn write(dir: &Path, clip: &Clip, convention: BvhConvention, unit: f64, arm_drop_deg: f64) -> PathBuf {
    let bytes = write_convention_bvh(
        Vec::new(),
        clip,
        &ConventionOptions {
            convention,
            length_unit_m: unit,
            arm_drop_deg,
            stature_m: 1.75,
        },
    )
    .unwrap();
    let path = dir.join(format!("{convention:?}.bvh"));
    std::fs::write(&path, bytes).unwrap();
    path
}

fn angle_deg(a: mrqp_mocap::clip::Frame, b: &mrqp_mocap::clip::Frame, s: usize) -> f64 {
    2.0 * a.orientation[s]
        .dot(&b.orientation[s])
        .abs()
        .min(1.0)
        .acos()
        .to_degrees()
}

/// Segments taken straight from a BVH joint that follows that very segment in the file: all but L5, L3 and
/// T12 (interpolated along the spine, see `mrqp_mocap::skeleton`), and for the Z-up rig (no clavicles, no
/// toes) all but those too.
fn direct(convention: BvhConvention) -> Vec<usize> {
    let skip: &[usize] = match convention {
        BvhConvention::Cmu | BvhConvention::Mixamo => &[1, 2, 3],
        BvhConvention::ZUpGame => &[1, 2, 3, 7, 11, 18, 22],
    };
    (0..23).filter(|s| !skip.contains(s)).collect()
}

#[test]
fn three_conventions_map_back_to_the_source_motion() {
    let dir = tempfile::tempdir().unwrap();
    let src = source();
    let model = JointAngleModel::new(src.subject(), &src.header.isb_offsets).unwrap();
    for (convention, unit, drop, up, unit_name) in [
        (BvhConvention::Cmu, 0.0254 / 0.45, 0.0, UpAxis::Y, "CMU"),
        (BvhConvention::Mixamo, 0.01, 40.0, UpAxis::Y, "cm"),
        (BvhConvention::ZUpGame, 1.0, 0.0, UpAxis::Z, "m"),
    ] {
        let path = write(dir.path(), &src, convention, unit, drop);
        // Read back through the generic map: everything detected.
        let clip = read_take(&path, &TakeOptions::default()).unwrap();
        let sk = mrqp_mocap::BvhReader::open(&path, Default::default())
            .unwrap()
            .skeleton()
            .clone();
        let map = map_skeleton(&path, &sk, &SkeletonOptions::default()).unwrap();
        assert_eq!(map.up, up, "{convention:?}");
        assert!(
            (map.length_unit_m - unit).abs() < 1e-12,
            "{convention:?}: unit {} ({unit_name})",
            map.length_unit_m
        );
        assert!(
            (map.stature_m - 1.75).abs() < 0.10,
            "{convention:?}: stature {}",
            map.stature_m
        );
        assert_eq!(clip.frames.len(), src.frames.len());
        // Orientations: exact (1e-4°, see below) for the segments the file has; heading aside, the map's world is
        // the rest pose's (forward, left, up), which for these files is MVN's own.
        let mut worst_direct = 0.0f64;
        let mut worst_any = 0.0f64;
        for (a, b) in clip.frames.iter().zip(&src.frames) {
            for s in 0..23 {
                let d = angle_deg(a.clone(), b, s);
                if direct(convention).contains(&s) {
                    assert!(
                        d < 1e-4,
                        "{convention:?}: segment {} off by {d}°",
                        mvn::SEGMENT_LABELS[s]
                    );
                    worst_direct = worst_direct.max(d);
                }
                worst_any = worst_any.max(d);
            }
            // The pelvis origin is where the source's is.
            assert!((a.position[0] - b.position[0]).norm() < 1e-9, "{convention:?}");
        }
        assert!(
            worst_direct < 1e-4,
            "{convention:?}: direct segments off by {worst_direct}°"
        );
        // Joint angles: every joint whose two segments the file has is MVN's to 1e-4° (the file's text is exact;
        // Euler angles near their singularity lose digits).
        let mapped_model = JointAngleModel::new(clip.subject(), &clip.header.isb_offsets).unwrap();
        let mut worst_joint = 0.0f64;
        for (a, b) in clip.frames.iter().zip(&src.frames) {
            let ja = mapped_model.compute(a, MvnAngleSequence::Zxy).unwrap();
            let jb = model.compute(b, MvnAngleSequence::Zxy).unwrap();
            for (k, mj) in mvn::JOINTS.iter().enumerate() {
                if direct(convention).contains(&mj.parent) && direct(convention).contains(&mj.child) {
                    worst_joint = worst_joint.max((ja[k] - jb[k]).max_abs());
                }
            }
        }
        assert!(
            worst_joint < 1e-4,
            "{convention:?}: joint angles off by {worst_joint}°"
        );
        println!(
            "{convention:?}: unit {} m, stature {:.3} m, direct segments {worst_direct:.2e}°, joints {worst_joint:.2e}°, \
             interpolated segments up to {worst_any:.1}°",
            map.length_unit_m, map.stature_m
        );
    }
}

#[test]
fn the_rest_pose_calibration_is_what_makes_an_a_pose_right() {
    // The same motion under an A-pose rest (arms 40° down): read as if the rest were MVN's identity, the
    // shoulders would be 40° off; the calibration recovers them.
    let dir = tempfile::tempdir().unwrap();
    let src = source();
    let path = write(dir.path(), &src, BvhConvention::Mixamo, 0.01, 40.0);
    let sk = mrqp_mocap::BvhReader::open(&path, Default::default())
        .unwrap()
        .skeleton()
        .clone();
    let map = map_skeleton(&path, &sk, &SkeletonOptions::default()).unwrap();
    let drop = |s: usize| {
        2.0 * mrqp_spatial::Quat::from_rotation(&map.rest[s])
            .w
            .abs()
            .min(1.0)
            .acos()
            .to_degrees()
    };
    for s in [8, 9, 10, 12, 13, 14] {
        assert!((drop(s) - 40.0).abs() < 1e-6, "segment {s}: rest {}°", drop(s));
    }
    assert!(drop(15) < 1e-6 && drop(4) < 1e-9);
}

#[test]
fn interpolated_segments_are_documented_sources() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), &source(), BvhConvention::ZUpGame, 1.0, 0.0);
    let sk = mrqp_mocap::BvhReader::open(&path, Default::default())
        .unwrap()
        .skeleton()
        .clone();
    let map = map_skeleton(&path, &sk, &SkeletonOptions::default()).unwrap();
    assert_eq!(map.sources[1], SegmentSource::Spine(0.25));
    assert!(matches!(map.sources[7], SegmentSource::Rigid(_)));
    assert!(matches!(map.sources[18], SegmentSource::Rigid(_)));
    assert!(matches!(map.sources[4], SegmentSource::Joint(_)));
}

#[test]
fn a_skeleton_without_a_leg_is_refused_naming_the_segments() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), &source(), BvhConvention::Mixamo, 0.01, 0.0);
    let text = std::fs::read_to_string(&path).unwrap();
    // Rename the left leg's joints to something no table knows (the hierarchy stays valid).
    let cut = text
        .replace("mixamorig:LeftUpLeg", "mixamorig:Prop1")
        .replace("mixamorig:LeftLeg", "mixamorig:Prop2")
        .replace("mixamorig:LeftFoot", "mixamorig:Prop3")
        .replace("mixamorig:LeftToeBase", "mixamorig:Prop4")
        .replace("mixamorig:LeftToe_End", "mixamorig:Prop5");
    let bad = dir.path().join("one-leg.bvh");
    std::fs::write(&bad, cut).unwrap();
    let e = read_take(&bad, &TakeOptions::default()).unwrap_err().to_string();
    for s in ["LeftUpperLeg", "LeftLowerLeg", "LeftFoot", "LeftToe"] {
        assert!(e.contains(s), "{e}");
    }
    assert!(!e.contains("RightUpperLeg"), "{e}");
    assert!(e.contains("one-leg.bvh"), "{e}");
}

#[test]
fn a_wrongly_declared_up_axis_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), &source(), BvhConvention::Mixamo, 0.01, 0.0);
    let opts = TakeOptions {
        skeleton: SkeletonOptions {
            up: Some(UpAxis::Z),
            length_unit_m: None,
        },
    };
    let e = read_take(&path, &opts).unwrap_err().to_string();
    assert!(e.contains("declared up axis +Z") && e.contains("wrong"), "{e}");
    // The right declaration and a declared unit are accepted and agree with detection.
    let opts = TakeOptions {
        skeleton: SkeletonOptions {
            up: Some(UpAxis::Y),
            length_unit_m: Some(0.01),
        },
    };
    let declared = read_take(&path, &opts).unwrap();
    let detected = read_take(&path, &TakeOptions::default()).unwrap();
    assert_eq!(declared, detected);
    // A wrongly declared unit gives a giant, which the map's subject shows (the take check refuses it).
    let opts = TakeOptions {
        skeleton: SkeletonOptions {
            up: None,
            length_unit_m: Some(1.0),
        },
    };
    let giant = read_take(&path, &opts).unwrap();
    assert!(mrqp_mocap::retarget::estimate_height(giant.subject()).unwrap() > 100.0);
}

#[test]
fn mvn_bvh_export_reads_with_mvn_labels_and_its_t_pose_apart() {
    let dir = tempfile::tempdir().unwrap();
    let src = source();
    let path = dir.path().join("export.data");
    mrqp_mocap::write_bvh(
        &path,
        &src,
        &mrqp_mocap::BvhWriteOptions {
            tpose_first: true,
            ..Default::default()
        },
    )
    .unwrap();
    let clip = read_take(&path, &TakeOptions::default()).unwrap();
    assert_eq!(clip.frames.len(), src.frames.len());
    assert!(clip.tpose().is_some());
    for (a, b) in clip.frames.iter().zip(&src.frames) {
        for s in 0..23 {
            let d = angle_deg(a.clone(), b, s);
            assert!(d < 1e-4, "frame {:?} segment {s}: {d}°", a.index);
            assert!((a.position[s] - b.position[s]).norm() < 1e-9);
        }
    }
    // Without the T-pose line nothing is dropped.
    mrqp_mocap::write_bvh(&path, &src, &Default::default()).unwrap();
    let clip = read_take(&path, &TakeOptions::default()).unwrap();
    assert_eq!(clip.frames.len(), src.frames.len());
    assert!(clip.tpose().is_none());
}

#[test]
fn neither_format_is_refused_by_content_whatever_the_extension() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("take.bvh");
    std::fs::write(&bad, "MOTION\n").unwrap();
    let e = read_take(&bad, &TakeOptions::default()).unwrap_err().to_string();
    assert!(e.contains("neither MVNX") && e.contains("give an MVNX"), "{e}");
}

//! The functions behind `cargo xtask mocap info` and `cargo xtask mocap angles`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp_mocap::bvh::{BvhWriteOptions, write_bvh};
use mrqp_mocap::mvnx::{
    MvnxReader, MvnxVersion, MvnxWriteOptions, read_clip_from, write_mvnx, write_mvnx_to,
};
use mrqp_mocap::testing::{SyntheticOptions, synthetic_clip};
use mrqp_mocap::{
    Clip, IsbOffsetSource, info, mvnx_angles_to_csv, write_angles_csv, write_angles_csv_streaming,
};

fn take() -> Clip {
    synthetic_clip(&SyntheticOptions {
        frames: 30,
        frame_rate: 60.0,
        ..Default::default()
    })
    .unwrap()
}

#[test]
fn info_of_mvnx_and_bvh_files() {
    let dir = tempfile::tempdir().unwrap();
    let clip = take();
    let v4 = dir.path().join("a.mvnx");
    let v3 = dir.path().join("b.mvnx");
    let b = dir.path().join("c.bvh");
    write_mvnx(&v4, &clip, &MvnxWriteOptions::default()).unwrap();
    write_mvnx(
        &v3,
        &clip,
        &MvnxWriteOptions {
            version: MvnxVersion::V3,
            ..Default::default()
        },
    )
    .unwrap();
    write_bvh(&b, &clip, &BvhWriteOptions::default()).unwrap();

    let i = info(&v4).unwrap();
    assert_eq!(i.format, "MVNX v4");
    assert_eq!(i.software.as_deref(), Some("MVN 2019.0.0 (mrqp synthetic)"));
    assert_eq!(i.subject, "Synthetic subject");
    assert_eq!((i.frame_rate, i.frame_count), (60.0, 30));
    assert!((i.duration_s - 0.5).abs() < 1e-12);
    assert_eq!((i.first_time_ms, i.last_time_ms), (Some(0.0), Some(483.0)));
    assert_eq!(i.special_frames, ["identity", "tpose", "tpose-isb"]);
    assert_eq!(i.segments.len(), 23);
    assert_eq!(i.joints.len(), 22);
    assert_eq!(i.sensors, 5);
    assert_eq!(i.isb_offsets, IsbOffsetSource::FileFrames);
    assert_eq!(
        i.fields,
        [
            "orientation",
            "position",
            "velocity",
            "acceleration",
            "angularVelocity",
            "angularAcceleration",
            "footContacts",
            "jointAngle",
            "jointAngleXZY",
            "centerOfMass"
        ]
    );
    let text = i.to_string();
    for needle in [
        "format:         MVNX v4",
        "frames:         30 normal; special: identity, tpose, tpose-isb",
        "segments:       23: Pelvis, L5",
    ] {
        assert!(text.contains(needle), "{needle} not in\n{text}");
    }

    let i = info(&v3).unwrap();
    assert_eq!(i.format, "MVNX v3");
    assert_eq!(i.special_frames, ["npose", "tpose"]);
    assert!(i.joints.contains(&"jRightC7Shoulder".to_string()));
    assert!(!i.fields.contains(&"footContacts".to_string()));

    let i = info(&b).unwrap();
    assert_eq!(i.format, "BVH (MVN skeleton)");
    assert_eq!(i.frame_count, 30);
    assert!((i.frame_rate - 60.0).abs() < 1e-9);
    assert_eq!(i.isb_offsets, IsbOffsetSource::MvnDefault);
    assert!(i.to_string().contains("BVH (MVN skeleton)"));
}

#[test]
fn unknown_frame_fields_are_listed_and_skipped() {
    let clip = take();
    let text =
        String::from_utf8(write_mvnx_to(Vec::new(), &clip, &MvnxWriteOptions::default(), "m").unwrap())
            .unwrap();
    let extra =
        "<sensorFreeAcceleration>1 2 3</sensorFreeAcceleration>\n<marker><label>x</label></marker>\n</frame>";
    let edited = text
        .replace(
            "<centerOfMass>",
            "<sensorOrientation>1 0 0 0</sensorOrientation>\n<centerOfMass>",
        )
        .replace(
            "</frame>\n<frame time=\"17\"",
            &format!("{extra}\n<frame time=\"17\""),
        );
    let back = read_clip_from(edited.as_bytes(), "m").unwrap();
    assert!(back.fields.contains(&"sensorFreeAcceleration".to_string()));
    assert!(back.fields.contains(&"sensorOrientation".to_string()));
    assert!(back.fields.contains(&"marker".to_string()));
    let plain = read_clip_from(text.as_bytes(), "m").unwrap();
    assert_eq!(back.frames, plain.frames);
}

fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn angles_csv_matches_the_oracle() {
    let clip = take();
    for version in [MvnxVersion::V3, MvnxVersion::V4] {
        let opts = MvnxWriteOptions {
            version,
            decimals: Some(6),
            ..Default::default()
        };
        let bytes = write_mvnx_to(Vec::new(), &clip, &opts, "m").unwrap();
        let back = read_clip_from(&bytes[..], "m").unwrap();
        let mut out = Vec::new();
        write_angles_csv(&back, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let (header, rows) = parse_csv(&text);
        assert_eq!(header.len(), 2 + 66);
        assert_eq!(
            &header[..5],
            ["frame", "time_ms", "jL5S1_x", "jL5S1_y", "jL5S1_z"]
        );
        let shoulder = if version == MvnxVersion::V3 {
            "jRightC7Shoulder_x"
        } else {
            "jRightT4Shoulder_x"
        };
        assert_eq!(header[2 + 18], shoulder);
        assert_eq!(header.last().unwrap(), "jLeftBallFoot_z");
        assert_eq!(rows.len(), 30);
        let mut worst = 0.0_f64;
        for (row, f) in rows.iter().zip(&clip.frames) {
            assert_eq!(row[0], f.index.unwrap() as f64);
            assert_eq!(row[1], f.time_ms);
            for (j, a) in f.joint_angle_deg.as_ref().unwrap().iter().enumerate() {
                for k in 0..3 {
                    worst = worst.max((row[2 + 3 * j + k] - a[k]).abs());
                }
            }
        }
        assert!(worst < 0.05, "{version:?}: CSV vs known angles {worst} deg");
        // Streaming gives the same bytes.
        let mut reader = MvnxReader::new(&bytes[..], "m").unwrap();
        let mut streamed = Vec::new();
        assert_eq!(
            write_angles_csv_streaming(&mut reader, &mut streamed).unwrap(),
            30
        );
        assert_eq!(String::from_utf8(streamed).unwrap(), text);
    }
}

#[test]
fn angles_csv_file_to_file() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("take.mvnx");
    let output = dir.path().join("take.csv");
    write_mvnx(&input, &take(), &MvnxWriteOptions::default()).unwrap();
    assert_eq!(mvnx_angles_to_csv(&input, &output).unwrap(), 30);
    let text = std::fs::read_to_string(&output).unwrap();
    assert_eq!(text.lines().count(), 31);
    let e = mvnx_angles_to_csv(&input, dir.path().join("missing/dir/x.csv")).unwrap_err();
    assert!(e.to_string().contains("missing/dir/x.csv"), "{e}");
    // A take that fails half way leaves the older output as it was and no temporary file.
    let mvnx = std::fs::read_to_string(&input).unwrap();
    let cut = mvnx.rfind("<frame ").unwrap();
    let broken = dir.path().join("broken.mvnx");
    std::fs::write(&broken, format!("{}<frame time=\"x\">garbage", &mvnx[..cut])).unwrap();
    assert!(mvnx_angles_to_csv(&broken, &output).is_err());
    assert_eq!(std::fs::read_to_string(&output).unwrap(), text);
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(
        names.iter().all(|n| !n.to_string_lossy().ends_with(".tmp")),
        "{names:?}"
    );
}

#[test]
fn format_detection() {
    let dir = tempfile::tempdir().unwrap();
    let odd = dir.path().join("odd.dat");
    std::fs::write(&odd, "ééééééééé HIERARCHY").unwrap();
    let e = info(&odd).unwrap_err();
    assert!(e.to_string().contains("neither MVNX"), "{e}");
    let bvh_named_txt = dir.path().join("x.txt");
    write_bvh(&bvh_named_txt, &take(), &BvhWriteOptions::default()).unwrap();
    assert_eq!(info(&bvh_named_txt).unwrap().frame_count, 30);
    assert_eq!(
        mrqp_mocap::info::read_any(&bvh_named_txt).unwrap().frames.len(),
        30
    );
}

//! Inputs found by the fuzz targets (fuzz/, `cargo xtask fuzz`) that once broke a reader, minimised; each
//! test also reads the nearest valid input, which must still pass (the negative control).
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp_mocap::MocapError;
use mrqp_mocap::bvh::{BvhOptions, read_bvh_from};

/// A one-joint BVH with three motion lines and the given `Frame Time:` text.
fn bvh_with_frame_time(time: &str) -> Vec<u8> {
    format!(
        "HIERARCHY\nROOT Hips\n{{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n}}\nMOTION\n\
         Frames: 3\nFrame Time: {time}\n0 0 0\n1 2 3\n4 5 6\n"
    )
    .into_bytes()
}

fn read(bytes: &[u8]) -> Result<mrqp_mocap::Clip, MocapError> {
    read_bvh_from(bytes, "take.bvh", BvhOptions::default())
}

#[test]
fn a_frame_time_with_an_infinite_rate_or_overflowing_time_stamps_is_refused() {
    // Found by the `bvh` target: `Frame Time: 1e-320` (denormal) read as a take at an infinite frame rate;
    // 1e306 s overflows the second frame's time stamp in ms.
    for time in ["1e-320", "4.9e-324", "1e306"] {
        let e = read(&bvh_with_frame_time(time)).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.starts_with("take.bvh:") && msg.contains("bad frame time"),
            "{time}: {msg}"
        );
    }
    for time in ["0.008333", "1e-6", "1e300"] {
        let clip = read(&bvh_with_frame_time(time)).unwrap();
        assert!(clip.subject().frame_rate.is_finite(), "{time}");
        assert_eq!(clip.frames.len(), 3, "{time}");
        assert!(clip.frames.iter().all(|f| f.time_ms.is_finite()), "{time}");
    }
}

/// The three-frame MVNX seed of `fuzz/corpus/mvnx/` with `comment` as the file's `<comment>`.
fn mvnx_with_comment(comment: &str) -> std::path::PathBuf {
    let seed = mrqp_test_support::workspace_root().join("fuzz/corpus/mvnx/balance-assist-3-frames-v4.mvnx");
    let text = std::fs::read_to_string(seed).unwrap().replacen(
        "<comment>synthetic motion `balance-assist` (mrqp, cargo xtask mocap synth balance-assist)</comment>",
        &format!("<comment>{comment}</comment>"),
        1,
    );
    assert!(text.contains(comment));
    let dir = tempfile::tempdir().unwrap().keep();
    let path = dir.join("comment.mvnx");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn cdata_in_a_comment_is_kept_verbatim_and_entities_are_resolved_once() {
    // Noticed while fuzzing: `<![CDATA[a & b]]>` was refused ("Cannot find ';' after '&'"): the CDATA
    // section was unescaped with the text around it.
    let cases = [
        ("<![CDATA[a & b]]>", "a & b"),
        ("<![CDATA[&lt; stays]]>", "&lt; stays"),
        ("x &amp; <![CDATA[&]]> &#38; &lt;", "x & & & <"),
        // The controls: plain text with the predefined entities, as before.
        ("a &amp; b", "a & b"),
        ("&quot;q&quot; &apos;", "\"q\" '"),
    ];
    for (comment, want) in cases {
        let clip = mrqp_mocap::mvnx::read_clip(mvnx_with_comment(comment)).unwrap();
        assert_eq!(clip.header.comment.as_deref(), Some(want), "{comment}");
    }
    // An entity XML does not define is still refused, naming it and the file.
    let e = mrqp_mocap::mvnx::read_clip(mvnx_with_comment("a &bogus; b"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("&bogus;") && e.contains("comment.mvnx"), "{e}");
}

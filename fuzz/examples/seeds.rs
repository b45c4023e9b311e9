//! Writes the generated seeds of `fuzz/corpus/`: the shipped `balance-assist` fixture trimmed to three normal frames,
//! as MVNX v4 and v3 and as MVN's BVH export (with and without the T-pose line), and its first frame as MVN
//! network-stream datagrams (a quaternion pose in one datagram and split in two, meta data, scaling). The hand-made seeds beside
//! them are committed as they are. Run from `fuzz/`: `cargo afl run --release --example seeds`.

use std::path::Path;

use mrqp_mocap::bvh::{BvhWriteOptions, write_bvh_to};
use mrqp_mocap::mvnx::{MvnxVersion, MvnxWriteOptions, read_clip, write_mvnx_to};
use mrqp_mocap::stream::{
    BODY_SEGMENTS, Character, PoseEncoder, PoseItem, encode_metadata, encode_scaling_segments, frame_to_items,
    subject_segment_map,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let fixtures = root.join("../fixtures/mocap");
    for take in ["balance-assist"] {
        let mut clip = read_clip(fixtures.join(format!("{take}.mvnx")))?;
        clip.frames.truncate(3);
        for (version, tag) in [(MvnxVersion::V4, "v4"), (MvnxVersion::V3, "v3")] {
            let opts = MvnxWriteOptions {
                version,
                decimals: Some(4),
                ..Default::default()
            };
            let name = format!("{take}-3-frames-{tag}.mvnx");
            let bytes = write_mvnx_to(Vec::new(), &clip, &opts, &name)?;
            std::fs::write(root.join("corpus/mvnx").join(&name), bytes)?;
        }
        for (tpose_first, tag) in [(true, "mvn-export"), (false, "no-tpose")] {
            let opts = BvhWriteOptions {
                tpose_first,
                decimals: Some(3),
                ..Default::default()
            };
            let bytes = write_bvh_to(Vec::new(), &clip, &opts)?;
            std::fs::write(root.join("corpus/bvh").join(format!("{take}-3-frames-{tag}.bvh")), bytes)?;
        }
    }
    let clip = read_clip(fixtures.join("balance-assist.mvnx"))?;
    let map = subject_segment_map(clip.subject())?;
    let mut items = [PoseItem::default(); BODY_SEGMENTS];
    frame_to_items(&clip.frames[0], &map, &mut items).ok_or("the first frame lacks a segment")?;
    let dir = root.join("corpus/stream");
    std::fs::create_dir_all(&dir)?;
    let character = Character::default();
    let mut one = PoseEncoder::new(BODY_SEGMENTS, character);
    std::fs::write(dir.join("pose-23-items.bin"), one.datagram(7, 1000, &items, 0).ok_or("no datagram")?)?;
    let mut split = PoseEncoder::new(12, character);
    for i in 0..split.datagrams(items.len()) {
        let d = split.datagram(8, 1017, &items, i).ok_or("no datagram")?.to_vec();
        std::fs::write(dir.join(format!("pose-split-{i}.bin")), d)?;
    }
    let mut meta = Vec::new();
    encode_metadata(&mut meta, 0, character, &[("name", "subject"), ("xmid", "1234"), ("color", "ff0000")]);
    std::fs::write(dir.join("metadata.bin"), meta)?;
    let mut scaling = Vec::new();
    let segments: Vec<(&str, [f32; 3])> = clip
        .subject()
        .segments
        .iter()
        .zip(&clip.frames[0].position)
        .map(|(s, p)| (s.label.as_str(), [p.x as f32, p.y as f32, p.z as f32]))
        .collect();
    encode_scaling_segments(&mut scaling, 0, character, &segments);
    std::fs::write(dir.join("scaling-segments.bin"), scaling)?;
    Ok(())
}

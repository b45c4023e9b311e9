//! Writes the generated seeds of `fuzz/corpus/`: the shipped `balance-assist` fixture trimmed to three normal frames,
//! as MVNX v4 and v3 and as MVN's BVH export (with and without the T-pose line). The hand-made seeds beside
//! them are committed as they are. Run from `fuzz/`: `cargo afl run --release --example seeds`.

use std::path::Path;

use mrqp_mocap::bvh::{BvhWriteOptions, write_bvh_to};
use mrqp_mocap::mvnx::{MvnxVersion, MvnxWriteOptions, read_clip, write_mvnx_to};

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
    Ok(())
}

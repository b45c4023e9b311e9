//! Any recording as a scenario's take: MVNX (v3, v4), MVN's BVH export, or a generic BVH humanoid mapped onto
//! MVN's 23 segments ([`crate::skeleton`]).
//!
//! The format is detected from the file's content only (`<` for XML, `HIERARCHY` for BVH, after an optional
//! byte-order mark and white space), whatever the extension. A BVH file whose hierarchy is
//! MVN's own export (the 23 joints of [`crate::mvn::BVH_NAMES`] in MVN's tree) is read with MVN's labels;
//! any other hierarchy goes through the skeleton map.
//!
//! **MVN's T-pose line.** MVN's BVH export writes the T-pose as its first motion line (reference §1.9 of
//! `human-and-mocap.md`: "the first line is the T-pose"), but a BVH written by other tools from an MVN take
//! does not. The first line is taken as the T-pose (and kept as the clip's `tpose` special frame, not played)
//! when some segment turns by more than [`TPOSE_JUMP_DEG`] between lines 1 and 2 while no segment turns by
//! more than a fifth of that between lines 2 and 3: a recorded motion does not jump like that in one sample.

use crate::bvh::{BvhOptions, BvhReader};
use crate::clip::{Clip, FrameKind};
use crate::error::{Location, MocapError};
use crate::info::FileFormat;
use crate::skeleton::{SkeletonOptions, map_bvh};
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

/// The smallest segment turn (degrees) from the first motion line to the second that marks the first line as
/// MVN's T-pose (see the module docs).
pub const TPOSE_JUMP_DEG: f64 = 20.0;

/// How a take is read.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TakeOptions {
    /// The skeleton map of non-MVN BVH hierarchies (axes, unit).
    pub skeleton: SkeletonOptions,
}

/// Reads a recording as a clip in MVN's segments (23, MVN order and labels) and MVN's world (Z up, metres).
///
/// Errors: the file is neither MVNX nor BVH, cannot be read, or its skeleton cannot be mapped onto MVN's
/// (the message names the missing segments).
pub fn read_take(path: impl AsRef<Path>, opts: &TakeOptions) -> Result<Clip, MocapError> {
    let path = path.as_ref();
    let format = sniff_format(path)?;
    match format {
        FileFormat::Mvnx => crate::mvnx::read_clip(path),
        FileFormat::Bvh => {
            let f = File::open(path).map_err(|e| MocapError::Io {
                file: path.to_path_buf(),
                source: e,
            })?;
            let reader = BvhReader::new(
                BufReader::with_capacity(1 << 16, f),
                path,
                BvhOptions {
                    length_unit_m: 1.0,
                    first_frame_is_tpose: false,
                },
            )?;
            if reader.is_mvn() {
                let unit = opts.skeleton.length_unit_m.unwrap_or(0.01);
                let mut clip = reader.into_clip()?;
                scale_lengths(&mut clip, unit);
                split_tpose(&mut clip);
                Ok(clip)
            } else {
                let skeleton = reader.skeleton().clone();
                let frame_time = reader.frame_time();
                let raw = reader.into_clip()?;
                map_bvh(path, &skeleton, frame_time, &raw, &opts.skeleton)
            }
        }
    }
}

/// Multiplies every length of a clip read in file units by `unit` (m per unit).
fn scale_lengths(clip: &mut Clip, unit: f64) {
    for s in &mut clip.header.subject.segments {
        for p in &mut s.points {
            p.position = p.position * unit;
        }
    }
    for f in clip
        .frames
        .iter_mut()
        .chain(clip.header.special_frames.iter_mut())
    {
        for p in &mut f.position {
            *p = *p * unit;
        }
    }
}

/// Largest rotation angle (degrees) of any segment between two frames.
fn largest_turn_deg(a: &crate::Frame, b: &crate::Frame) -> f64 {
    a.orientation
        .iter()
        .zip(&b.orientation)
        .map(|(p, q)| 2.0 * p.dot(q).abs().min(1.0).acos().to_degrees())
        .fold(0.0, f64::max)
}

/// Moves MVN's T-pose line out of the motion (see the module docs) and renumbers the frames from 0.
fn split_tpose(clip: &mut Clip) {
    if clip.frames.len() < 3 {
        return;
    }
    let first = largest_turn_deg(&clip.frames[0], &clip.frames[1]);
    let next = largest_turn_deg(&clip.frames[1], &clip.frames[2]);
    if first > TPOSE_JUMP_DEG && next < first / 5.0 {
        let mut t = clip.frames.remove(0);
        t.kind = FrameKind::TPose;
        t.index = None;
        t.time_ms = 0.0;
        clip.header.special_frames.push(t);
        let dt_ms = 1000.0 / clip.header.subject.frame_rate;
        for (i, f) in clip.frames.iter_mut().enumerate() {
            f.index = Some(i as i64);
            f.time_ms = i as f64 * dt_ms;
        }
    }
}

/// The format from the first bytes; neither is an error that says what to give.
fn sniff_format(path: &Path) -> Result<FileFormat, MocapError> {
    let io = |e| MocapError::Io {
        file: path.to_path_buf(),
        source: e,
    };
    let mut head = Vec::with_capacity(512);
    File::open(path)
        .map_err(io)?
        .take(512)
        .read_to_end(&mut head)
        .map_err(io)?;
    let text = String::from_utf8_lossy(&head);
    let t = text.trim_start_matches('\u{feff}').trim_start();
    if t.starts_with('<') {
        Ok(FileFormat::Mvnx)
    } else if t.get(..9).is_some_and(|h| h.eq_ignore_ascii_case("HIERARCHY")) {
        Ok(FileFormat::Bvh)
    } else {
        Err(MocapError::Format {
            file: path.to_path_buf(),
            at: Location::line(1),
            problem:
                "neither MVNX (XML) nor BVH (`HIERARCHY`); give an MVNX v3/v4 file exported by MVN or a BVH \
                      file (MVN's export or a humanoid skeleton), e.g. fixtures/mocap/balance-assist.mvnx"
                    .to_string(),
        })
    }
}

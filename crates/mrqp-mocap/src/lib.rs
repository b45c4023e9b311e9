//! Motion capture for `mrqp`: Xsens MVN recordings (MVNX v3 and v4) and BVH files read into one clip type,
//! an MVNX writer, a BVH writer, and MVN's joint angles computed from segment orientations.
//!
//! # Formats
//!
//! * **MVNX** ([`mvnx`]): Xsens MVN's XML export, versions 3 (MVN 4.x) and 4 (MVN 2018+). Read by a streaming
//!   pull parser ([`MvnxReader`], memory independent of the file's size), written by [`MvnxWriter`] (v4; v3 too,
//!   for tests).
//! * **BVH** ([`bvh`]): MVN's BVH export (Y-up, centimetres, MVN's 23 joints under BVH names) and generic
//!   skeletons with any channel order; streaming reader and a writer.
//! * **Retargeting** ([`retarget`]): a clip onto a generated human model ([`mrqp_human`]): `q(t), v(t), a(t)`
//!   and the poses of its contact frames and segments, resampled to any control rate with consistent
//!   derivatives, streamed or whole; CSV output for `cargo xtask mocap retarget`.
//!
//! # Conventions and units
//!
//! Everything in a [`Clip`] is in MVN's global frame: right-handed, **Z up**, SI units (m, m/s, m/s², rad/s,
//! rad/s²). Segment orientations are unit quaternions in the workspace's [`mrqp_spatial::Quat`] (MVN writes
//! `w x y z`; it is converted once, at the file boundary), rotation **global <- segment**, in the frames the
//! segment points are given in: in the `identity` pose each segment's x points forward, y left, z up, arms
//! lateral. So for every clip, whatever its source, `point_global = position[s] + R(q[s]) · point_in_segment`.
//! Time stamps stay in milliseconds as MVN writes them ([`Frame::time_ms`]); the file's own `jointAngle` is kept
//! in degrees as an oracle only ([`Frame::joint_angle_deg`]).
//!
//! Joint angles ([`angles`]) are computed from the orientations exactly as MVN defines `jointAngle`: the
//! parent-to-child rotation in ISB axes (x forward, y up, z right, with the arms' ISB offsets), intrinsic Euler
//! Z-X-Y, reported as (x, y, z) in degrees with MVN's per-joint signs (flexion, abduction, internal rotation
//! positive on both sides). The 23 segments, 22 joints and these tables are in [`mvn`].
//!
//! # Errors
//!
//! Every failure is a [`MocapError`] naming the file, the line and/or frame, and the problem. No input makes
//! the readers panic.
//!
//! ```
//! use mrqp_mocap::{mvnx, testing, angles::{JointAngleModel, MvnAngleSequence}};
//! let clip = testing::synthetic_clip(&testing::SyntheticOptions { frames: 3, ..Default::default() })?;
//! let bytes = mvnx::write_mvnx_to(Vec::new(), &clip, &mvnx::MvnxWriteOptions::default(), "take.mvnx")?;
//! let back = mvnx::read_clip_from(&bytes[..], "take.mvnx")?;
//! let model = JointAngleModel::new(back.subject(), &back.header.isb_offsets)?;
//! let angles = model.compute(&back.frames[0], MvnAngleSequence::Zxy)?;
//! let oracle = back.frames[0].joint_angle_deg.as_ref().unwrap();
//! assert!((angles[15] - oracle[15]).max_abs() < 0.05); // jRightKnee
//! # Ok::<(), mrqp_mocap::MocapError>(())
//! ```

pub mod angles;
pub mod bvh;
pub mod check;
pub mod clip;
pub mod convention;
pub mod error;
pub mod info;
pub mod legs;
pub mod mvn;
pub mod mvnx;
pub mod retarget;
pub mod skeleton;
pub mod stream;
pub mod take;
#[cfg(feature = "testing")]
pub mod testing;

pub use angles::{JointAngleModel, JointCentre, MvnAngleSequence, joint_centres};
pub use bvh::{BvhOptions, BvhReader, BvhWriteOptions, read_bvh, write_bvh};
pub use clip::{
    Clip, ClipHeader, ErgonomicJoint, Frame, FrameKind, IsbOffsetSource, Joint, Point, Segment, SegmentPoint,
    SourceFormat, Subject,
};
pub use error::{Location, MocapError};
pub use info::{ClipInfo, info, mvnx_angles_to_csv, write_angles_csv, write_angles_csv_streaming};
pub use mvnx::{MvnxOptions, MvnxReader, MvnxVersion, MvnxWriteOptions, MvnxWriter, read_clip, write_mvnx};
pub use skeleton::{SkeletonMap, SkeletonOptions, UpAxis};
pub use take::{TakeOptions, read_take};

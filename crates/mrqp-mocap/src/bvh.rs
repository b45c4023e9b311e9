//! BVH (Biovision hierarchy) reader and writer: MVN's BVH export and generic skeletons.
//!
//! # Reading
//!
//! The hierarchy (`ROOT`/`JOINT` with `OFFSET`, `CHANNELS`, `End Site`) is parsed first; then the motion lines
//! are read one at a time (bounded memory). Each joint becomes a segment whose frame is the BVH joint frame:
//! rotations compose in the order the channels are listed (`Yrotation Xrotation Zrotation` is
//! `R = Ry Rx Rz`, degrees), a joint's translation is its `OFFSET` with each position channel replacing the
//! matching component, and segment poses follow by forward kinematics. BVH's world is Y-up; it is turned into
//! MVN's Z-up world by the proper rotation `x_mvn = z_bvh, y_mvn = x_bvh, z_mvn = y_bvh` (a character facing +Z
//! in BVH faces +x in MVN), and lengths are multiplied by [`BvhOptions::length_unit_m`] (0.01: centimetres, as
//! MVN exports). In the rest pose (all channels zero) every segment frame is aligned with the world, which for
//! MVN's export is MVN's `identity` pose, so orientations are directly comparable with MVNX v4.
//!
//! # Names
//!
//! When the skeleton is MVN's (its 23 joints carry the names of [`crate::mvn::BVH_NAMES`] with MVN's tree),
//! segments get the MVN labels (`Hips` -> Pelvis, `Chest`..`Chest4` -> L5, L3, T12, T8, `Neck`, `Head`,
//! `RightCollar` -> RightShoulder, `RightShoulder` -> RightUpperArm, `RightElbow` -> RightForeArm, `RightWrist` ->
//! RightHand, `RightHip` -> RightUpperLeg, `RightKnee` -> RightLowerLeg, `RightAnkle` -> RightFoot, `RightToe`, and
//! the left side alike), in MVN order, with the 22 MVN joints and their point names (`jL5S1`, ...). BVH has no
//! ISB offsets; MVN's usual ones are assumed. Any other skeleton keeps its own names: each segment has a point
//! named after itself at its origin and one named after each child joint at that child's offset; joints are
//! named after the child.
//!
//! MVN's export writes the T-pose as its first motion line; [`BvhOptions::mvn_export`] takes it as the `tpose`
//! special frame.

use crate::angles::EulerSequence;
use crate::clip::{
    Clip, ClipHeader, Frame, FrameKind, IsbOffsetSource, Joint, Point, Segment, SegmentPoint, SourceFormat,
    Subject,
};
use crate::error::{Location, MocapError, short_token};
use crate::mvn;
use mrqp_spatial::{Mat3, Quat, Vec3};
use std::collections::VecDeque;
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// Longest accepted line (bytes).
const MAX_LINE: u64 = 16 << 20;
/// Most joints accepted in a hierarchy.
const MAX_JOINTS: usize = 10_000;

/// `x_mvn = P x_bvh`.
const P_BVH_TO_MVN: Mat3 = Mat3::from_rows([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);

/// Reader settings.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhOptions {
    /// Metres per BVH length unit (0.01 for centimetres).
    pub length_unit_m: f64,
    /// Take the first motion line as the `tpose` special frame (MVN's export does this).
    pub first_frame_is_tpose: bool,
}

impl Default for BvhOptions {
    fn default() -> Self {
        BvhOptions {
            length_unit_m: 0.01,
            first_frame_is_tpose: false,
        }
    }
}

impl BvhOptions {
    /// Settings for MVN's BVH export: centimetres, first line is the T-pose.
    pub fn mvn_export() -> Self {
        BvhOptions {
            length_unit_m: 0.01,
            first_frame_is_tpose: true,
        }
    }
}

/// One BVH channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Channel {
    /// `Xposition`.
    Xposition,
    /// `Yposition`.
    Yposition,
    /// `Zposition`.
    Zposition,
    /// `Xrotation` (degrees).
    Xrotation,
    /// `Yrotation` (degrees).
    Yrotation,
    /// `Zrotation` (degrees).
    Zrotation,
}

impl Channel {
    /// Parses a channel name (case-insensitive).
    pub fn parse(s: &str) -> Option<Channel> {
        Some(match s.to_ascii_lowercase().as_str() {
            "xposition" => Channel::Xposition,
            "yposition" => Channel::Yposition,
            "zposition" => Channel::Zposition,
            "xrotation" => Channel::Xrotation,
            "yrotation" => Channel::Yrotation,
            "zrotation" => Channel::Zrotation,
            _ => return None,
        })
    }
    /// The channel's name in BVH.
    pub fn name(self) -> &'static str {
        match self {
            Channel::Xposition => "Xposition",
            Channel::Yposition => "Yposition",
            Channel::Zposition => "Zposition",
            Channel::Xrotation => "Xrotation",
            Channel::Yrotation => "Yrotation",
            Channel::Zrotation => "Zrotation",
        }
    }
    fn rotation_axis(self) -> Option<crate::angles::Axis> {
        use crate::angles::Axis;
        match self {
            Channel::Xrotation => Some(Axis::X),
            Channel::Yrotation => Some(Axis::Y),
            Channel::Zrotation => Some(Axis::Z),
            _ => None,
        }
    }
}

/// One joint of a BVH hierarchy, in BVH units and axes.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhJoint {
    /// Name.
    pub name: String,
    /// Parent joint index (`None` for the root).
    pub parent: Option<usize>,
    /// `OFFSET` from the parent joint, in the parent frame.
    pub offset: Vec3,
    /// `CHANNELS`, in file order.
    pub channels: Vec<Channel>,
    /// Index of this joint's first value on a motion line.
    pub first_channel: usize,
    /// The `End Site` offset, if any.
    pub end_site: Option<Vec3>,
}

/// A parsed BVH hierarchy; joints in file order (parents first).
#[derive(Clone, Debug, PartialEq)]
pub struct BvhSkeleton {
    /// Joints.
    pub joints: Vec<BvhJoint>,
    /// Values per motion line.
    pub channel_count: usize,
}

impl BvhSkeleton {
    /// For each joint, the MVN segment it is, when the whole skeleton is MVN's.
    pub fn mvn_segments(&self) -> Option<Vec<usize>> {
        if self.joints.len() != mvn::SEGMENT_COUNT {
            return None;
        }
        let seg: Vec<usize> = self
            .joints
            .iter()
            .map(|j| mvn::segment_from_bvh_name(&j.name))
            .collect::<Option<Vec<_>>>()?;
        let mut seen = [false; mvn::SEGMENT_COUNT];
        for (j, &s) in seg.iter().enumerate() {
            if seen[s] || self.joints[j].parent.map(|p| seg[p]) != mvn::SEGMENT_PARENTS[s] {
                return None;
            }
            seen[s] = true;
        }
        Some(seg)
    }
}

/// Streaming BVH reader: the hierarchy on construction, then an iterator over the normal frames.
pub struct BvhReader<R: BufRead> {
    src: R,
    file: PathBuf,
    opts: BvhOptions,
    line: u64,
    bytes: Vec<u8>,
    tokens: VecDeque<String>,
    skeleton: BvhSkeleton,
    declared_frames: usize,
    frame_time: f64,
    motion_lines: usize,
    normal_frames: usize,
    seg_of_joint: Vec<usize>,
    header: ClipHeader,
    values: Vec<f64>,
    globals: Vec<(Mat3, Vec3)>,
    finished: bool,
}

impl BvhReader<BufReader<File>> {
    /// Opens a file.
    pub fn open(path: impl AsRef<Path>, opts: BvhOptions) -> Result<Self, MocapError> {
        let path = path.as_ref();
        let f = File::open(path).map_err(|e| MocapError::Io {
            file: path.to_path_buf(),
            source: e,
        })?;
        Self::new(BufReader::with_capacity(1 << 16, f), path, opts)
    }
}

impl<R: BufRead> BvhReader<R> {
    /// Parses the hierarchy and the motion header from `src`; `name` is used in error messages.
    pub fn new(src: R, name: impl Into<PathBuf>, opts: BvhOptions) -> Result<Self, MocapError> {
        let mut r = BvhReader {
            src,
            file: name.into(),
            opts,
            line: 0,
            bytes: Vec::new(),
            tokens: VecDeque::new(),
            skeleton: BvhSkeleton {
                joints: Vec::new(),
                channel_count: 0,
            },
            declared_frames: 0,
            frame_time: 0.0,
            motion_lines: 0,
            normal_frames: 0,
            seg_of_joint: Vec::new(),
            header: ClipHeader {
                source: SourceFormat::Bvh,
                mvn_version: None,
                mvn_build: None,
                comment: None,
                subject: Subject::default(),
                isb_offsets: Vec::new(),
                isb_offset_source: IsbOffsetSource::Identity,
                special_frames: Vec::new(),
            },
            values: Vec::new(),
            globals: Vec::new(),
            finished: false,
        };
        if !(r.opts.length_unit_m.is_finite() && r.opts.length_unit_m > 0.0) {
            return Err(MocapError::InvalidClip {
                problem: "BVH length unit must be positive".to_string(),
            });
        }
        r.parse_hierarchy()?;
        r.parse_motion_header()?;
        r.build_header();
        if r.opts.first_frame_is_tpose {
            let mut f = Frame::new(FrameKind::TPose, 0);
            if r.read_motion_line(&mut f)? {
                f.kind = FrameKind::TPose;
                f.index = None;
                f.time_ms = 0.0;
                r.header.special_frames.push(f);
            }
        }
        Ok(r)
    }

    /// The hierarchy.
    pub fn skeleton(&self) -> &BvhSkeleton {
        &self.skeleton
    }
    /// The header (subject, special frames).
    pub fn header(&self) -> &ClipHeader {
        &self.header
    }
    /// `Frames:` of the file (motion lines, including a T-pose line).
    pub fn declared_frames(&self) -> usize {
        self.declared_frames
    }
    /// `Frame Time:` (s).
    pub fn frame_time(&self) -> f64 {
        self.frame_time
    }
    /// True when the skeleton was recognised as MVN's.
    pub fn is_mvn(&self) -> bool {
        matches!(self.header.isb_offset_source, IsbOffsetSource::MvnDefault)
    }

    /// The next normal frame, or `None` after the last motion line.
    pub fn next_frame(&mut self) -> Result<Option<Frame>, MocapError> {
        let mut f = Frame::new(FrameKind::Normal, 0);
        Ok(if self.read_motion_line(&mut f)? {
            Some(f)
        } else {
            None
        })
    }

    /// Reads the remaining frames into a [`Clip`].
    pub fn into_clip(mut self) -> Result<Clip, MocapError> {
        let mut frames = Vec::with_capacity(self.declared_frames.min(1 << 20));
        while let Some(f) = self.next_frame()? {
            frames.push(f);
        }
        Ok(Clip {
            header: self.header,
            frames,
            fields: vec!["orientation".to_string(), "position".to_string()],
        })
    }

    // ----- lines and tokens -------------------------------------------------------------------------------

    fn at(&self) -> Location {
        Location::line(self.line)
    }

    fn syntax(&self, problem: impl Into<String>) -> MocapError {
        MocapError::BvhSyntax {
            file: self.file.clone(),
            at: self.at(),
            problem: problem.into(),
        }
    }

    /// Reads the next line into `self.bytes`; `false` at the end of the file.
    fn read_line(&mut self) -> Result<bool, MocapError> {
        self.bytes.clear();
        let n = (&mut self.src)
            .take(MAX_LINE)
            .read_until(b'\n', &mut self.bytes)
            .map_err(|e| MocapError::Io {
                file: self.file.clone(),
                source: e,
            })?;
        if n == 0 {
            return Ok(false);
        }
        self.line += 1;
        if n as u64 == MAX_LINE && !self.bytes.ends_with(b"\n") {
            return Err(self.syntax(format!("line longer than {MAX_LINE} bytes")));
        }
        Ok(true)
    }

    fn next_token(&mut self) -> Result<Option<String>, MocapError> {
        while self.tokens.is_empty() {
            if !self.read_line()? {
                return Ok(None);
            }
            let text = String::from_utf8_lossy(&self.bytes);
            self.tokens.extend(text.split_whitespace().map(str::to_string));
        }
        Ok(self.tokens.pop_front())
    }

    fn expect_token(&mut self, what: &str) -> Result<String, MocapError> {
        match self.next_token()? {
            Some(t) => Ok(t),
            None => Err(MocapError::Truncated {
                file: self.file.clone(),
                at: self.at(),
                inside: format!("the hierarchy (expected {what})"),
            }),
        }
    }

    fn expect_keyword(&mut self, kw: &str) -> Result<(), MocapError> {
        let t = self.expect_token(&format!("`{kw}`"))?;
        if t.eq_ignore_ascii_case(kw) {
            Ok(())
        } else {
            Err(self.syntax(format!("expected `{kw}`, found `{}`", short_token(&t))))
        }
    }

    fn expect_number(&mut self, what: &str) -> Result<f64, MocapError> {
        let t = self.expect_token(what)?;
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.syntax(format!(
                "expected a number for {what}, found `{}`",
                short_token(&t)
            ))),
        }
    }

    fn expect_vec3(&mut self, what: &str) -> Result<Vec3, MocapError> {
        Ok(Vec3::new(
            self.expect_number(what)?,
            self.expect_number(what)?,
            self.expect_number(what)?,
        ))
    }

    // ----- hierarchy --------------------------------------------------------------------------------------

    fn new_joint(&mut self, parent: Option<usize>) -> Result<usize, MocapError> {
        let name = self.expect_token("a joint name")?;
        if name == "{" {
            return Err(self.syntax("joint without a name"));
        }
        if self.skeleton.joints.iter().any(|j| j.name == name) {
            return Err(self.syntax(format!("joint `{}` is defined twice", short_token(&name))));
        }
        if self.skeleton.joints.len() >= MAX_JOINTS {
            return Err(self.syntax(format!("more than {MAX_JOINTS} joints")));
        }
        self.expect_keyword("{")?;
        self.skeleton.joints.push(BvhJoint {
            name,
            parent,
            offset: Vec3::ZERO,
            channels: Vec::new(),
            first_channel: 0,
            end_site: None,
        });
        Ok(self.skeleton.joints.len() - 1)
    }

    fn parse_hierarchy(&mut self) -> Result<(), MocapError> {
        match self.next_token()? {
            Some(t) if t.eq_ignore_ascii_case("HIERARCHY") => {}
            Some(t) => return Err(self.syntax(format!("not a BVH file: starts with `{}`", short_token(&t)))),
            None => return Err(self.syntax("empty file")),
        }
        self.expect_keyword("ROOT")?;
        let root = self.new_joint(None)?;
        let mut stack = vec![root];
        let mut channels = 0usize;
        while let Some(&cur) = stack.last() {
            let tok = self.expect_token("`}`")?;
            match tok.to_ascii_uppercase().as_str() {
                "OFFSET" => self.skeleton.joints[cur].offset = self.expect_vec3("OFFSET")?,
                "CHANNELS" => {
                    let n = self.expect_token("a channel count")?;
                    let n = n
                        .parse::<usize>()
                        .ok()
                        .filter(|n| *n <= 6)
                        .ok_or_else(|| self.syntax(format!("bad channel count `{}`", short_token(&n))))?;
                    let mut list = Vec::with_capacity(n);
                    for _ in 0..n {
                        let c = self.expect_token("a channel name")?;
                        let ch = Channel::parse(&c)
                            .ok_or_else(|| self.syntax(format!("unknown channel `{}`", short_token(&c))))?;
                        if list.contains(&ch) {
                            return Err(self.syntax(format!("channel `{c}` listed twice")));
                        }
                        list.push(ch);
                    }
                    if !self.skeleton.joints[cur].channels.is_empty() {
                        let name = self.skeleton.joints[cur].name.clone();
                        return Err(self.syntax(format!("joint `{name}` has two CHANNELS lines")));
                    }
                    let j = &mut self.skeleton.joints[cur];
                    j.channels = list;
                    j.first_channel = channels;
                    channels += n;
                }
                "JOINT" => {
                    let j = self.new_joint(Some(cur))?;
                    stack.push(j);
                }
                "END" => {
                    self.expect_keyword("Site")?;
                    self.expect_keyword("{")?;
                    self.expect_keyword("OFFSET")?;
                    let v = self.expect_vec3("End Site OFFSET")?;
                    self.expect_keyword("}")?;
                    self.skeleton.joints[cur].end_site = Some(v);
                }
                "}" => {
                    stack.pop();
                }
                "ROOT" => return Err(self.syntax("`ROOT` inside a joint")),
                "MOTION" => return Err(self.syntax("`MOTION` before the hierarchy is closed (missing `}`)")),
                _ => return Err(self.syntax(format!("unexpected `{}` in the hierarchy", short_token(&tok)))),
            }
        }
        self.skeleton.channel_count = channels;
        Ok(())
    }

    fn parse_motion_header(&mut self) -> Result<(), MocapError> {
        match self.next_token()? {
            Some(t) if t.eq_ignore_ascii_case("MOTION") => {}
            Some(t) if t.eq_ignore_ascii_case("ROOT") => {
                return Err(self.syntax("several ROOT hierarchies are not supported"));
            }
            Some(t) => return Err(self.syntax(format!("expected `MOTION`, found `{}`", short_token(&t)))),
            None => {
                return Err(MocapError::Truncated {
                    file: self.file.clone(),
                    at: self.at(),
                    inside: "the file before `MOTION`".to_string(),
                });
            }
        }
        let t = self.expect_token("`Frames:`")?;
        let count = match t.strip_prefix("Frames:").or_else(|| t.strip_prefix("frames:")) {
            Some("") => self.expect_token("a frame count")?,
            Some(rest) => rest.to_string(),
            None => return Err(self.syntax(format!("expected `Frames:`, found `{}`", short_token(&t)))),
        };
        self.declared_frames = count
            .parse::<usize>()
            .map_err(|_| self.syntax(format!("bad frame count `{}`", short_token(&count))))?;
        self.expect_keyword("Frame")?;
        let t = self.expect_token("`Time:`")?;
        let time = match t.strip_prefix("Time:").or_else(|| t.strip_prefix("time:")) {
            Some("") => self.expect_token("a frame time")?,
            Some(rest) => rest.to_string(),
            None => return Err(self.syntax(format!("expected `Time:`, found `{}`", short_token(&t)))),
        };
        // The rate (1 / frame time) and every time stamp (index · frame time, ms) must be finite too: a
        // denormal frame time has an infinite rate, a huge one overflows the later time stamps.
        let frames = self.declared_frames.max(1) as f64;
        self.frame_time = time
            .parse::<f64>()
            .ok()
            .filter(|t| {
                t.is_finite() && *t > 0.0 && (1.0 / t).is_finite() && (frames * t * 1000.0).is_finite()
            })
            .ok_or_else(|| self.syntax(format!("bad frame time `{}`", short_token(&time))))?;
        if !self.tokens.is_empty() {
            return Err(self.syntax("motion data on the `Frame Time:` line"));
        }
        Ok(())
    }

    fn build_header(&mut self) {
        let unit = self.opts.length_unit_m;
        let sk = &self.skeleton;
        let to_mvn = |v: Vec3| P_BVH_TO_MVN * v * unit;
        let mvn_map = sk.mvn_segments();
        let n = sk.joints.len();
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, j) in sk.joints.iter().enumerate() {
            if let Some(p) = j.parent {
                children[p].push(i);
            }
        }
        let subject = &mut self.header.subject;
        subject.frame_rate = 1.0 / self.frame_time;
        subject.label = self
            .file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        match &mvn_map {
            Some(seg) => {
                // MVN order; the joint point names of the MVN model.
                let mut joint_of_seg = vec![0usize; n];
                for (j, &s) in seg.iter().enumerate() {
                    joint_of_seg[s] = j;
                }
                for (s, &j) in joint_of_seg.iter().enumerate() {
                    let mut points = vec![Point {
                        label: mvn::origin_point(s).to_string(),
                        position: Vec3::ZERO,
                    }];
                    for &c in &children[j] {
                        points.push(Point {
                            label: mvn::origin_point(seg[c]).to_string(),
                            position: to_mvn(sk.joints[c].offset),
                        });
                    }
                    if let Some(e) = sk.joints[j].end_site {
                        points.push(Point {
                            label: "EndSite".to_string(),
                            position: to_mvn(e),
                        });
                    }
                    subject.segments.push(Segment {
                        label: mvn::SEGMENT_LABELS[s].to_string(),
                        id: Some(s as u32 + 1),
                        points,
                    });
                }
                for mj in mvn::JOINTS.iter() {
                    let pp = subject.segments[mj.parent].point_index(mj.label_v4).unwrap_or(0);
                    subject.joints.push(Joint {
                        label: mj.label_v4.to_string(),
                        parent: SegmentPoint {
                            segment: mj.parent,
                            point: pp,
                        },
                        child: SegmentPoint {
                            segment: mj.child,
                            point: 0,
                        },
                    });
                }
                self.seg_of_joint = seg.clone();
                self.header.isb_offsets = (0..n).map(mvn::default_isb_offset).collect();
                self.header.isb_offset_source = IsbOffsetSource::MvnDefault;
            }
            None => {
                for (j, joint) in sk.joints.iter().enumerate() {
                    let mut points = vec![Point {
                        label: joint.name.clone(),
                        position: Vec3::ZERO,
                    }];
                    for &c in &children[j] {
                        points.push(Point {
                            label: sk.joints[c].name.clone(),
                            position: to_mvn(sk.joints[c].offset),
                        });
                    }
                    if let Some(e) = joint.end_site {
                        points.push(Point {
                            label: "EndSite".to_string(),
                            position: to_mvn(e),
                        });
                    }
                    subject.segments.push(Segment {
                        label: joint.name.clone(),
                        id: Some(j as u32 + 1),
                        points,
                    });
                }
                for (j, joint) in sk.joints.iter().enumerate() {
                    if let Some(p) = joint.parent {
                        let pp = subject.segments[p].point_index(&joint.name).unwrap_or(0);
                        subject.joints.push(Joint {
                            label: joint.name.clone(),
                            parent: SegmentPoint {
                                segment: p,
                                point: pp,
                            },
                            child: SegmentPoint { segment: j, point: 0 },
                        });
                    }
                }
                self.seg_of_joint = (0..n).collect();
                self.header.isb_offsets = vec![Quat::IDENTITY; n];
                self.header.isb_offset_source = IsbOffsetSource::Identity;
            }
        }
        self.globals = vec![(Mat3::IDENTITY, Vec3::ZERO); n];
    }

    // ----- motion -----------------------------------------------------------------------------------------

    /// Reads one motion line into `f`; `false` after the declared number of lines.
    fn read_motion_line(&mut self, f: &mut Frame) -> Result<bool, MocapError> {
        if self.finished {
            return Ok(false);
        }
        loop {
            if !self.read_line()? {
                if self.motion_lines < self.declared_frames {
                    self.finished = true;
                    return Err(MocapError::Truncated {
                        file: self.file.clone(),
                        at: self.at(),
                        inside: format!(
                            "MOTION: {} of the {} declared frames",
                            self.motion_lines, self.declared_frames
                        ),
                    });
                }
                self.finished = true;
                return Ok(false);
            }
            if self.bytes.iter().all(|b| b.is_ascii_whitespace()) {
                continue;
            }
            if self.motion_lines >= self.declared_frames {
                self.finished = true;
                return Err(self.syntax(format!(
                    "more motion lines than the declared {}",
                    self.declared_frames
                )));
            }
            break;
        }
        let frame_label = if self.opts.first_frame_is_tpose && self.motion_lines == 0 {
            "tpose".to_string()
        } else {
            self.normal_frames.to_string()
        };
        let at = Location::frame(self.line, frame_label);
        self.values.clear();
        for tok in self
            .bytes
            .split(|b| b.is_ascii_whitespace())
            .filter(|t| !t.is_empty())
        {
            match std::str::from_utf8(tok).ok().and_then(|s| s.parse::<f64>().ok()) {
                Some(v) if v.is_finite() => self.values.push(v),
                Some(_) => {
                    self.finished = true;
                    return Err(MocapError::NonFinite {
                        file: self.file.clone(),
                        at,
                        element: "MOTION".to_string(),
                        segment: "-".to_string(),
                    });
                }
                None => {
                    self.finished = true;
                    return Err(MocapError::BadNumber {
                        file: self.file.clone(),
                        at,
                        element: "MOTION".to_string(),
                        token: short_token(&String::from_utf8_lossy(tok)),
                    });
                }
            }
        }
        if self.values.len() != self.skeleton.channel_count {
            self.finished = true;
            return Err(MocapError::WrongValueCount {
                file: self.file.clone(),
                at,
                element: "MOTION".to_string(),
                expected: self.skeleton.channel_count,
                found: self.values.len(),
            });
        }
        let is_tpose = self.opts.first_frame_is_tpose && self.motion_lines == 0;
        self.motion_lines += 1;
        self.pose_from_values(f);
        if !is_tpose {
            f.kind = FrameKind::Normal;
            f.index = Some(self.normal_frames as i64);
            f.time_ms = self.normal_frames as f64 * self.frame_time * 1000.0;
            self.normal_frames += 1;
        }
        Ok(true)
    }

    fn pose_from_values(&mut self, f: &mut Frame) {
        let unit = self.opts.length_unit_m;
        let n = self.skeleton.joints.len();
        f.orientation.clear();
        f.orientation.resize(n, Quat::IDENTITY);
        f.position.clear();
        f.position.resize(n, Vec3::ZERO);
        for (j, joint) in self.skeleton.joints.iter().enumerate() {
            let mut r = Mat3::IDENTITY;
            let mut t = joint.offset;
            for (k, ch) in joint.channels.iter().enumerate() {
                let v = self.values[joint.first_channel + k];
                match ch {
                    Channel::Xposition => t.x = v,
                    Channel::Yposition => t.y = v,
                    Channel::Zposition => t.z = v,
                    _ => {
                        if let Some(axis) = ch.rotation_axis() {
                            r = r * axis.rotation(v.to_radians());
                        }
                    }
                }
            }
            let (rg, pg) = match joint.parent {
                Some(p) => {
                    let (rp, pp) = self.globals[p];
                    (rp * r, pp + rp * t)
                }
                None => (r, t),
            };
            self.globals[j] = (rg, pg);
            let s = self.seg_of_joint[j];
            f.orientation[s] = Quat::from_rotation(&(P_BVH_TO_MVN * rg.mul_transpose(&P_BVH_TO_MVN)));
            f.position[s] = P_BVH_TO_MVN * pg * unit;
        }
    }
}

impl<R: BufRead> Iterator for BvhReader<R> {
    type Item = Result<Frame, MocapError>;
    fn next(&mut self) -> Option<Self::Item> {
        self.next_frame().transpose()
    }
}

/// Reads a whole BVH file.
pub fn read_bvh(path: impl AsRef<Path>, opts: BvhOptions) -> Result<Clip, MocapError> {
    BvhReader::open(path, opts)?.into_clip()
}

/// Reads a whole BVH document from `reader`; `name` is used in error messages.
pub fn read_bvh_from<R: BufRead>(
    reader: R,
    name: impl Into<PathBuf>,
    opts: BvhOptions,
) -> Result<Clip, MocapError> {
    BvhReader::new(reader, name, opts)?.into_clip()
}

/// Writer settings.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhWriteOptions {
    /// The rotation channel order of every joint (MVN's export: `Yrotation Xrotation Zrotation`).
    pub rotation_order: EulerSequence,
    /// Metres per BVH length unit.
    pub length_unit_m: f64,
    /// Write the clip's `tpose` frame (or the identity pose) as the first motion line, as MVN does.
    pub tpose_first: bool,
    /// Digits after the decimal point; `None`: shortest exact text.
    pub decimals: Option<usize>,
}

impl Default for BvhWriteOptions {
    fn default() -> Self {
        BvhWriteOptions {
            rotation_order: EulerSequence::YXZ,
            length_unit_m: 0.01,
            tpose_first: false,
            decimals: None,
        }
    }
}

fn axis_channel(a: crate::angles::Axis) -> &'static str {
    match a {
        crate::angles::Axis::X => "Xrotation",
        crate::angles::Axis::Y => "Yrotation",
        crate::angles::Axis::Z => "Zrotation",
    }
}

/// Writes a clip as BVH: the subject's joint tree (MVN names when the subject is MVN's), offsets from the
/// parents' joint points, the root position and per-joint rotations from the segment orientations.
/// Each child segment's joint point must be its origin (as in MVN).
pub fn write_bvh_to<W: Write>(mut out: W, clip: &Clip, opts: &BvhWriteOptions) -> Result<W, MocapError> {
    let subject = clip.subject();
    let n = subject.segments.len();
    let invalid = |p: String| MocapError::InvalidClip { problem: p };
    if !opts.rotation_order.is_valid() {
        return Err(invalid("the rotation order repeats an axis".to_string()));
    }
    if !(opts.length_unit_m.is_finite() && opts.length_unit_m > 0.0) {
        return Err(invalid("the length unit must be positive".to_string()));
    }
    subject.joint_order()?;
    let parents = subject.parents();
    let roots: Vec<usize> = (0..n).filter(|&s| parents[s].is_none()).collect();
    if roots.len() != 1 {
        return Err(invalid(format!(
            "BVH needs exactly one root segment, the subject has {}",
            roots.len()
        )));
    }
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut offset = vec![Vec3::ZERO; n];
    for j in &subject.joints {
        children[j.parent.segment].push(j.child.segment);
        let pc = subject.point(j.child).unwrap_or(Vec3::ZERO);
        if pc.norm() > 1e-9 {
            return Err(invalid(format!(
                "joint `{}` is not at the origin of its child segment",
                j.label
            )));
        }
        offset[j.child.segment] = subject.point(j.parent).unwrap_or(Vec3::ZERO);
    }
    let mvn_names = n == mvn::SEGMENT_COUNT
        && subject
            .segments
            .iter()
            .enumerate()
            .all(|(i, s)| s.label == mvn::SEGMENT_LABELS[i]);
    let name = |s: usize| {
        if mvn_names {
            mvn::BVH_NAMES[s].to_string()
        } else {
            subject.segments[s].label.clone()
        }
    };
    let to_bvh = |v: Vec3| P_BVH_TO_MVN.transpose_mul_vec(v) * (1.0 / opts.length_unit_m);
    let io = |e: std::io::Error| MocapError::Io {
        file: PathBuf::from("<bvh output>"),
        source: e,
    };
    let fmt = |v: f64| match opts.decimals {
        Some(d) => format!("{v:.d$}"),
        None => format!("{v:?}"),
    };
    let rot_channels = opts.rotation_order.0.map(axis_channel).join(" ");

    // Hierarchy, depth first.
    let mut order = Vec::with_capacity(n);
    let mut text = String::from("HIERARCHY\n");
    let mut stack: Vec<(usize, usize, bool)> = vec![(roots[0], 0, false)];
    while let Some((s, depth, closing)) = stack.pop() {
        let ind = "  ".repeat(depth);
        if closing {
            text.push_str(&format!("{ind}}}\n"));
            continue;
        }
        order.push(s);
        let o = if parents[s].is_some() {
            to_bvh(offset[s])
        } else {
            Vec3::ZERO
        };
        if parents[s].is_none() {
            text.push_str(&format!("ROOT {}\n{{\n", name(s)));
            text.push_str(&format!("{ind}  OFFSET {} {} {}\n", fmt(o.x), fmt(o.y), fmt(o.z)));
            text.push_str(&format!(
                "{ind}  CHANNELS 6 Xposition Yposition Zposition {rot_channels}\n"
            ));
        } else {
            text.push_str(&format!("{ind}JOINT {}\n{ind}{{\n", name(s)));
            text.push_str(&format!("{ind}  OFFSET {} {} {}\n", fmt(o.x), fmt(o.y), fmt(o.z)));
            text.push_str(&format!("{ind}  CHANNELS 3 {rot_channels}\n"));
        }
        if children[s].is_empty() {
            let tip = subject.segments[s]
                .points
                .iter()
                .map(|p| p.position)
                .fold(Vec3::ZERO, |a, b| if b.norm() > a.norm() { b } else { a });
            let e = to_bvh(tip);
            text.push_str(&format!(
                "{ind}  End Site\n{ind}  {{\n{ind}    OFFSET {} {} {}\n{ind}  }}\n",
                fmt(e.x),
                fmt(e.y),
                fmt(e.z)
            ));
        }
        stack.push((s, depth, true));
        for &c in children[s].iter().rev() {
            stack.push((c, depth + 1, false));
        }
    }
    let tpose = if opts.tpose_first {
        Some(
            clip.tpose()
                .or(clip.identity())
                .cloned()
                .unwrap_or_else(|| Frame::new(FrameKind::TPose, n)),
        )
    } else {
        None
    };
    let lines = clip.frames.len() + usize::from(tpose.is_some());
    let rate = if clip.frame_rate() > 0.0 {
        clip.frame_rate()
    } else {
        60.0
    };
    text.push_str(&format!(
        "MOTION\nFrames: {lines}\nFrame Time: {}\n",
        fmt(1.0 / rate)
    ));
    out.write_all(text.as_bytes()).map_err(io)?;

    let mut line = String::new();
    for f in tpose.iter().chain(clip.frames.iter()) {
        if f.orientation.len() != n || f.position.len() != n {
            return Err(invalid("a frame's size does not match the subject".to_string()));
        }
        line.clear();
        let root = order[0];
        let p = to_bvh(f.position[root]);
        line.push_str(&format!("{} {} {}", fmt(p.x), fmt(p.y), fmt(p.z)));
        for &s in &order {
            let rg = P_BVH_TO_MVN.transpose_mul(&(f.orientation[s].to_rotation() * P_BVH_TO_MVN));
            let local = match parents[s] {
                Some(ps) => {
                    let rp = P_BVH_TO_MVN.transpose_mul(&(f.orientation[ps].to_rotation() * P_BVH_TO_MVN));
                    rp.transpose_mul(&rg)
                }
                None => rg,
            };
            for a in opts.rotation_order.decompose(&local) {
                line.push(' ');
                line.push_str(&fmt(a.to_degrees()));
            }
        }
        line.push('\n');
        out.write_all(line.as_bytes()).map_err(io)?;
    }
    out.flush().map_err(io)?;
    Ok(out)
}

/// Writes a clip to a BVH file.
pub fn write_bvh(path: impl AsRef<Path>, clip: &Clip, opts: &BvhWriteOptions) -> Result<(), MocapError> {
    let path = path.as_ref();
    let f = File::create(path).map_err(|e| MocapError::Io {
        file: path.to_path_buf(),
        source: e,
    })?;
    write_bvh_to(BufWriter::new(f), clip, opts).map_err(|e| match e {
        MocapError::Io { source, .. } => MocapError::Io {
            file: path.to_path_buf(),
            source,
        },
        other => other,
    })?;
    Ok(())
}

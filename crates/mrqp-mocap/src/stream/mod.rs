//! Xsens MVN's real-time network streaming protocol: a pure, allocation-free datagram decoder
//! ([`parse_datagram`]), an encoder for the streamer and tests ([`PoseEncoder`], [`encode_metadata`],
//! [`encode_scaling_segments`], [`encode_scaling_points`]), the mapping of a pose onto a clip [`Frame`]
//! ([`frame_to_items`], [`items_to_frame`]) and a non-blocking UDP [`Receiver`].
//!
//! # The protocol
//!
//! Section numbers refer to Xsens, *MVN real-time network streaming Protocol Specification*, document
//! MV0305P, revision N (September 2018):
//!
//! * every datagram is a 24-byte header and a payload, all numbers big-endian ("network byte order", §2.4,
//!   §2.5.11);
//! * header (§2.4.1): 6-byte ASCII id `MXTP` + two-digit message type (§2.4.1.1), `u32` sample counter
//!   (§2.4.1.2), datagram counter (§2.4.1.3: a 7-bit index from 0, the most significant bit set on the last
//!   datagram of a sample), `u8` item count (§2.4.1.4), `u32` time code in ms since the start of the recording
//!   (§2.4.1.5), `u8` character id (§2.4.1.6), `u8` body segment count (23, §2.4.1.7), `u8` prop count (0 to 4,
//!   §2.4.1.8), `u8` finger segment count (0 or 40, §2.4.1.9), 2 reserved bytes (§2.4.1.10), `u16` payload size
//!   (§2.4.1.11);
//! * pose type 02 (§2.5.3): per item 32 bytes: `i32` segment id, position `x y z` (`f32`), orientation
//!   quaternion `q1..q4 = (re, i, j, k)` (`f32`, normalised, §2.5.8), Z up, right-handed; body segments first,
//!   then props, then the left and right fingers (§2.5.1); segment id = MVN segment index + 1 (§3.1, table 1);
//! * meta data type 12 (§2.6.1): text lines `tag:value`, tags `name`, `xmid`, `color`, others skipped;
//! * scale information type 13 (§2.6.2): `i32` segment count, per segment a string name and the null pose
//!   origin (3 × `f32`), then `i32` point count, per point `u16` segment id, `u16` point id, string name, `u32`
//!   flags, position in the segment (3 × `f32`); strings are an `i32` byte length and UTF-8 bytes, not
//!   terminated (§2.5.12);
//! * a sample too large for one datagram is split into several with the same sample counter and indices
//!   0, 1, ..., the last flagged (§2.4.1.3); items are whole in each datagram.
//!
//! **Units.** §2.5.6 gives positions in cm, but MVN's user manual (document MV0319P, "Network Streaming":
//! "Position + Orientation (Quaternion) ... position units are in meters") and Xsens' knowledge base
//! ("Network Streamer in MVN") give metres for the quaternion datagram, which is what MVN sends: type 02
//! positions are read and written in metres ([`POSITION_UNIT_M`]). MVN's global frame of type 02 is the
//! clip's (Z up, right-handed, §2.4.1.1 table, §2.5.3) and the quaternion is global <- segment in the
//! segment-point frames, as in MVNX v4: a pose maps onto a [`Frame`] by reordering `(re, i, j, k)` into
//! [`Quat`] and widening `f32` to `f64`, nothing else.

mod player;
mod receiver;

pub use player::{Faults, PlayOptions, PlayStats, play};
pub use receiver::{LatestPose, Receiver, ReceiverOptions, StreamStats};

use crate::clip::{Frame, Subject};
use crate::mvn;
use mrqp_spatial::{Quat, Vec3};

/// MVN's default UDP port (§2.3: "9 = X, M = 6, E = 3").
pub const DEFAULT_PORT: u16 = 9763;
/// Header size in bytes (§2.4).
pub const HEADER_LEN: usize = 24;
/// The first four bytes of every datagram's id string (§2.4.1.1).
pub const ID_PREFIX: [u8; 4] = *b"MXTP";
/// The datagram counter's last-datagram flag (§2.4.1.3).
pub const LAST_DATAGRAM: u8 = 0x80;
/// Bytes per item of a quaternion pose (§2.5.3).
pub const QUATERNION_ITEM_LEN: usize = 32;
/// Regular body segments of an MVN character (§2.4.1.7, §3.1 table 1).
pub const BODY_SEGMENTS: usize = mvn::SEGMENT_COUNT;
/// The largest UDP payload over IPv4 (65 535 − 8 − 20 bytes): no datagram is larger.
pub const MAX_DATAGRAM_LEN: usize = 65_507;
/// Items a datagram can hold (the item count is one byte, §2.4.1.4).
pub const MAX_ITEMS: usize = 255;
/// Metres per unit of a type 02 position (see the module docs: MVN's user manual, not §2.5.6's cm).
pub const POSITION_UNIT_M: f64 = 1.0;
/// Largest accepted `| |q| − 1 |` of a streamed quaternion (§2.5.8 says normalised; `f32` rounding is ~1e-7).
pub const QUATERNION_NORM_TOLERANCE: f32 = 1e-3;
/// Largest accepted position coordinate (m): a person on a capture floor is within a kilometre.
pub const MAX_POSITION_M: f32 = 1000.0;

/// Message types the crate interprets (§2.4.1.1, table of message types).
pub mod message {
    /// Pose, Euler (Y up): recognised, not used.
    pub const POSE_EULER: u8 = 1;
    /// Pose, quaternion (Z up): the one pose format the receiver uses.
    pub const POSE_QUATERNION: u8 = 2;
    /// Character meta data.
    pub const META_DATA: u8 = 12;
    /// Character scale information (null pose, points).
    pub const SCALING: u8 = 13;
}

/// What is wrong with a datagram. Every message names the datagram's sample and what to change.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StreamError {
    /// Shorter than a header.
    #[error(
        "datagram of {len} bytes is shorter than the {HEADER_LEN}-byte MVN header; is the sender MVN's network streamer?"
    )]
    TooShort {
        /// Bytes received.
        len: usize,
    },
    /// The id string does not start with `MXTP` or its type is not two digits.
    #[error(
        "datagram does not start with `MXTP` and a two-digit type (first bytes {first:02x?}); another program sends to this port"
    )]
    NotMvn {
        /// The first six bytes (fewer when shorter).
        first: [u8; 6],
    },
    /// The header's payload size is not the datagram's.
    #[error(
        "sample {sample}: the header announces a {declared}-byte payload, the datagram carries {actual}; it was cut or padded on the way"
    )]
    PayloadSize {
        /// Sample counter.
        sample: u32,
        /// Header's payload size.
        declared: usize,
        /// Bytes after the header.
        actual: usize,
    },
    /// A pose payload is not `items × 32` bytes.
    #[error(
        "sample {sample}: {items} items of {QUATERNION_ITEM_LEN} bytes do not fill the {payload}-byte payload"
    )]
    ItemCount {
        /// Sample counter.
        sample: u32,
        /// Header's item count.
        items: usize,
        /// Payload bytes.
        payload: usize,
    },
    /// The header's body segment count is not MVN's 23.
    #[error(
        "sample {sample}: the character has {segments} body segments, MVN's model has {BODY_SEGMENTS}; stream an MVN full-body character"
    )]
    SegmentCount {
        /// Sample counter.
        sample: u32,
        /// Header's body segment count.
        segments: usize,
    },
    /// A segment id outside the character's segments, or twice in one sample.
    #[error("sample {sample}, item {item}: segment id {id} is {problem}")]
    SegmentId {
        /// Sample counter.
        sample: u32,
        /// Item index within the datagram.
        item: usize,
        /// The id.
        id: i32,
        /// "out of range", "repeated".
        problem: &'static str,
    },
    /// A position or quaternion is not finite, or out of range, or the quaternion is not unit.
    #[error("sample {sample}, item {item} (segment id {id}): {problem}")]
    BadValue {
        /// Sample counter.
        sample: u32,
        /// Item index within the datagram.
        item: usize,
        /// The segment id.
        id: i32,
        /// What is wrong.
        problem: &'static str,
    },
    /// A meta data or scaling payload is malformed.
    #[error("sample {sample}: type {kind:02} payload malformed at byte {offset}: {problem}")]
    Malformed {
        /// Sample counter.
        sample: u32,
        /// Message type.
        kind: u8,
        /// Byte offset in the payload.
        offset: usize,
        /// What is wrong.
        problem: &'static str,
    },
    /// A datagram counter index of 0x7f with more to come: a sample of more than 128 datagrams.
    #[error(
        "sample {sample}: datagram index {index} without the last flag leaves no room for more (at most 128 per sample)"
    )]
    DatagramIndex {
        /// Sample counter.
        sample: u32,
        /// Index.
        index: u8,
    },
}

/// The kinds of [`StreamError`], for counting rejected datagrams by reason.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum RejectReason {
    /// [`StreamError::TooShort`].
    TooShort,
    /// [`StreamError::NotMvn`].
    NotMvn,
    /// [`StreamError::PayloadSize`].
    PayloadSize,
    /// [`StreamError::ItemCount`].
    ItemCount,
    /// [`StreamError::SegmentCount`].
    SegmentCount,
    /// [`StreamError::SegmentId`].
    SegmentId,
    /// [`StreamError::BadValue`].
    BadValue,
    /// [`StreamError::Malformed`].
    Malformed,
    /// [`StreamError::DatagramIndex`].
    DatagramIndex,
}

impl RejectReason {
    /// Every reason, in [`RejectReason::index`] order.
    pub const ALL: [RejectReason; 9] = [
        RejectReason::TooShort,
        RejectReason::NotMvn,
        RejectReason::PayloadSize,
        RejectReason::ItemCount,
        RejectReason::SegmentCount,
        RejectReason::SegmentId,
        RejectReason::BadValue,
        RejectReason::Malformed,
        RejectReason::DatagramIndex,
    ];
    /// Position in [`RejectReason::ALL`].
    pub fn index(self) -> usize {
        RejectReason::ALL.iter().position(|r| *r == self).unwrap_or(0)
    }
    /// A snake-case name (`not_mvn`, ...) for summaries.
    pub fn name(self) -> &'static str {
        match self {
            RejectReason::TooShort => "too_short",
            RejectReason::NotMvn => "not_mvn",
            RejectReason::PayloadSize => "payload_size",
            RejectReason::ItemCount => "item_count",
            RejectReason::SegmentCount => "segment_count",
            RejectReason::SegmentId => "segment_id",
            RejectReason::BadValue => "bad_value",
            RejectReason::Malformed => "malformed",
            RejectReason::DatagramIndex => "datagram_index",
        }
    }
}

impl StreamError {
    /// The reason, for counting.
    pub fn reason(&self) -> RejectReason {
        match self {
            StreamError::TooShort { .. } => RejectReason::TooShort,
            StreamError::NotMvn { .. } => RejectReason::NotMvn,
            StreamError::PayloadSize { .. } => RejectReason::PayloadSize,
            StreamError::ItemCount { .. } => RejectReason::ItemCount,
            StreamError::SegmentCount { .. } => RejectReason::SegmentCount,
            StreamError::SegmentId { .. } => RejectReason::SegmentId,
            StreamError::BadValue { .. } => RejectReason::BadValue,
            StreamError::Malformed { .. } => RejectReason::Malformed,
            StreamError::DatagramIndex { .. } => RejectReason::DatagramIndex,
        }
    }
}

/// A datagram header (§2.4.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Header {
    /// Message type, the id string's two digits (02: quaternion pose).
    pub message_type: u8,
    /// Sample counter (§2.4.1.2).
    pub sample_counter: u32,
    /// Datagram index within the sample, 0 to 127 (§2.4.1.3).
    pub datagram_index: u8,
    /// The last datagram of its sample (§2.4.1.3).
    pub last: bool,
    /// Items in this datagram (§2.4.1.4).
    pub item_count: u8,
    /// Time since the start of the recording (ms, §2.4.1.5).
    pub time_code_ms: u32,
    /// Character (§2.4.1.6).
    pub character_id: u8,
    /// Body segments of the character (23, §2.4.1.7).
    pub body_segments: u8,
    /// Props (0 to 4, §2.4.1.8).
    pub props: u8,
    /// Finger tracking segments (0 or 40, §2.4.1.9).
    pub finger_segments: u8,
    /// Payload bytes (§2.4.1.11).
    pub payload_len: u16,
}

impl Header {
    /// The header's 24 bytes.
    pub fn to_bytes(&self) -> [u8; HEADER_LEN] {
        let mut b = [0u8; HEADER_LEN];
        b[0..4].copy_from_slice(&ID_PREFIX);
        b[4] = b'0' + (self.message_type / 10) % 10;
        b[5] = b'0' + self.message_type % 10;
        b[6..10].copy_from_slice(&self.sample_counter.to_be_bytes());
        b[10] = (self.datagram_index & 0x7f) | if self.last { LAST_DATAGRAM } else { 0 };
        b[11] = self.item_count;
        b[12..16].copy_from_slice(&self.time_code_ms.to_be_bytes());
        b[16] = self.character_id;
        b[17] = self.body_segments;
        b[18] = self.props;
        b[19] = self.finger_segments;
        // b[20..22]: reserved (§2.4.1.10).
        b[22..24].copy_from_slice(&self.payload_len.to_be_bytes());
        b
    }
}

/// One item of a quaternion pose (§2.5.3), as sent.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PoseItem {
    /// Segment id (MVN index + 1 for body segments, §3.1).
    pub segment_id: i32,
    /// Position, global, Z up (m, see [`POSITION_UNIT_M`]).
    pub position: [f32; 3],
    /// Orientation `(re, i, j, k)`, global <- segment.
    pub orientation: [f32; 4],
}

/// The items of one datagram: a fixed buffer of [`MAX_ITEMS`] (no allocation when decoding).
#[derive(Clone, Debug)]
pub struct PoseItems {
    items: [PoseItem; MAX_ITEMS],
    len: usize,
}

impl Default for PoseItems {
    fn default() -> Self {
        PoseItems {
            items: [PoseItem::default(); MAX_ITEMS],
            len: 0,
        }
    }
}

impl PoseItems {
    /// An empty buffer.
    pub fn new() -> Self {
        Self::default()
    }
    /// The items decoded.
    pub fn as_slice(&self) -> &[PoseItem] {
        &self.items[..self.len]
    }
}

/// A decoded datagram (borrowing the bytes for text payloads).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Message<'a> {
    /// A quaternion pose datagram; its items are in the [`PoseItems`] given to [`parse_datagram`].
    Pose(Header),
    /// Meta data (§2.6.1).
    MetaData(Header, MetaData<'a>),
    /// Scale information (§2.6.2), validated.
    Scaling(Header, Scaling<'a>),
    /// A well-formed MVN datagram of a type not interpreted here (Euler pose, joint angles, ...).
    Other(Header),
}

/// The meta data text of a type 12 datagram (§2.6.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MetaData<'a> {
    text: &'a str,
}

impl<'a> MetaData<'a> {
    /// The `(tag, value)` pairs, in the order sent; lines without `:` are skipped.
    pub fn tags(&self) -> impl Iterator<Item = (&'a str, &'a str)> + 'a {
        self.text
            .split('\n')
            .filter_map(|l| l.split_once(':'))
            .map(|(t, v)| (t.trim(), v.trim_end_matches('\r')))
    }
    /// The value of `tag` (`name`, `xmid`, `color`).
    pub fn tag(&self, tag: &str) -> Option<&'a str> {
        self.tags().find(|(t, _)| *t == tag).map(|(_, v)| v)
    }
}

/// A validated type 13 payload (§2.6.2): iterate its segments and points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Scaling<'a> {
    payload: &'a [u8],
    segments: usize,
    points: usize,
}

/// One point of a scale information datagram.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScalingPoint<'a> {
    /// Segment id.
    pub segment_id: u16,
    /// Point id within the segment.
    pub point_id: u16,
    /// Name.
    pub name: &'a str,
    /// Flags.
    pub flags: u32,
    /// Position in the segment, null pose (m).
    pub position: [f32; 3],
}

impl<'a> Scaling<'a> {
    /// Number of segments (the first datagram of a sequence; 0 in the points' datagrams).
    pub fn segment_count(&self) -> usize {
        self.segments
    }
    /// Number of points.
    pub fn point_count(&self) -> usize {
        self.points
    }
    /// The segments: name and null-pose origin, global (m).
    pub fn segments(&self) -> impl Iterator<Item = (&'a str, [f32; 3])> + 'a {
        let mut r = Cursor::new(self.payload);
        r.pos = 4;
        let n = self.segments;
        (0..n).filter_map(move |_| {
            let name = r.string().ok()?;
            let p = r.vec3().ok()?;
            Some((name, p))
        })
    }
    /// The points.
    pub fn points(&self) -> impl Iterator<Item = ScalingPoint<'a>> + 'a {
        let mut r = Cursor::new(self.payload);
        r.pos = 4;
        for _ in 0..self.segments {
            let _ = r.string();
            let _ = r.vec3();
        }
        r.pos += 4;
        let n = self.points;
        (0..n).filter_map(move |_| {
            Some(ScalingPoint {
                segment_id: r.u16().ok()?,
                point_id: r.u16().ok()?,
                name: r.string().ok()?,
                flags: r.u32().ok()?,
                position: r.vec3().ok()?,
            })
        })
    }
}

struct Cursor<'a> {
    b: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn new(b: &'a [u8]) -> Self {
        Cursor { b, pos: 0 }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], (usize, &'static str)> {
        let end = self.pos.checked_add(n).ok_or((self.pos, "length overflows"))?;
        let s = self.b.get(self.pos..end).ok_or((self.pos, "ends early"))?;
        self.pos = end;
        Ok(s)
    }
    fn u16(&mut self) -> Result<u16, (usize, &'static str)> {
        let s = self.take(2)?;
        Ok(u16::from_be_bytes([s[0], s[1]]))
    }
    fn u32(&mut self) -> Result<u32, (usize, &'static str)> {
        let s = self.take(4)?;
        Ok(u32::from_be_bytes([s[0], s[1], s[2], s[3]]))
    }
    fn i32(&mut self) -> Result<i32, (usize, &'static str)> {
        self.u32().map(|u| u as i32)
    }
    fn f32(&mut self) -> Result<f32, (usize, &'static str)> {
        self.u32().map(f32::from_bits)
    }
    fn vec3(&mut self) -> Result<[f32; 3], (usize, &'static str)> {
        let at = self.pos;
        let v = [self.f32()?, self.f32()?, self.f32()?];
        if v.iter().all(|x| x.is_finite()) {
            Ok(v)
        } else {
            Err((at, "a coordinate is not finite"))
        }
    }
    fn count(&mut self) -> Result<usize, (usize, &'static str)> {
        let at = self.pos;
        let n = self.i32()?;
        usize::try_from(n).map_err(|_| (at, "a negative count"))
    }
    fn string(&mut self) -> Result<&'a str, (usize, &'static str)> {
        let at = self.pos;
        let n = self.count()?;
        let s = self.take(n)?;
        std::str::from_utf8(s).map_err(|_| (at, "a string is not UTF-8"))
    }
}

/// Decodes the header of a datagram (its first [`HEADER_LEN`] bytes), checking the id string only.
pub fn parse_header(bytes: &[u8]) -> Result<Header, StreamError> {
    if bytes.len() < HEADER_LEN {
        return Err(StreamError::TooShort { len: bytes.len() });
    }
    let b = &bytes[..HEADER_LEN];
    let (d1, d2) = (b[4], b[5]);
    if b[0..4] != ID_PREFIX || !d1.is_ascii_digit() || !d2.is_ascii_digit() {
        let mut first = [0u8; 6];
        first.copy_from_slice(&b[..6]);
        return Err(StreamError::NotMvn { first });
    }
    Ok(Header {
        message_type: (d1 - b'0') * 10 + (d2 - b'0'),
        sample_counter: u32::from_be_bytes([b[6], b[7], b[8], b[9]]),
        datagram_index: b[10] & 0x7f,
        last: b[10] & LAST_DATAGRAM != 0,
        item_count: b[11],
        time_code_ms: u32::from_be_bytes([b[12], b[13], b[14], b[15]]),
        character_id: b[16],
        body_segments: b[17],
        props: b[18],
        finger_segments: b[19],
        payload_len: u16::from_be_bytes([b[22], b[23]]),
    })
}

/// Decodes and validates one datagram. A quaternion pose's items go into `items` (its previous content is
/// replaced); text payloads are borrowed from `bytes`. Pure and allocation-free: the same bytes give the same
/// result, and no input panics.
///
/// Checks: the header (§2.4.1), the payload size against the datagram (§2.4.1.11), for type 02 the item count
/// against the payload (§2.4.1.4), 23 body segments (§2.4.1.7), segment ids in `1..=segments + props +
/// fingers` and not repeated within the datagram, finite positions within [`MAX_POSITION_M`], unit quaternions
/// within [`QUATERNION_NORM_TOLERANCE`]; for types 12 and 13 the text and the lengths.
pub fn parse_datagram<'a>(bytes: &'a [u8], items: &mut PoseItems) -> Result<Message<'a>, StreamError> {
    items.len = 0;
    let h = parse_header(bytes)?;
    let sample = h.sample_counter;
    let payload = &bytes[HEADER_LEN..];
    if payload.len() != usize::from(h.payload_len) {
        return Err(StreamError::PayloadSize {
            sample,
            declared: usize::from(h.payload_len),
            actual: payload.len(),
        });
    }
    if !h.last && h.datagram_index == 0x7f {
        return Err(StreamError::DatagramIndex {
            sample,
            index: h.datagram_index,
        });
    }
    match h.message_type {
        message::POSE_QUATERNION => {
            let n = usize::from(h.item_count);
            if n * QUATERNION_ITEM_LEN != payload.len() {
                return Err(StreamError::ItemCount {
                    sample,
                    items: n,
                    payload: payload.len(),
                });
            }
            if usize::from(h.body_segments) != BODY_SEGMENTS {
                return Err(StreamError::SegmentCount {
                    sample,
                    segments: usize::from(h.body_segments),
                });
            }
            let max_id = i32::from(h.body_segments) + i32::from(h.props) + i32::from(h.finger_segments);
            // Ids seen in this datagram: at most 23 + 255 + 255, a bitset on the stack.
            let mut seen = [0u64; 9];
            for (k, chunk) in payload.chunks_exact(QUATERNION_ITEM_LEN).enumerate() {
                let w = |i: usize| u32::from_be_bytes([chunk[i], chunk[i + 1], chunk[i + 2], chunk[i + 3]]);
                let id = w(0) as i32;
                if id < 1 || id > max_id {
                    return Err(StreamError::SegmentId {
                        sample,
                        item: k,
                        id,
                        problem: "out of range",
                    });
                }
                let bit = id as usize;
                if seen[bit / 64] & (1 << (bit % 64)) != 0 {
                    return Err(StreamError::SegmentId {
                        sample,
                        item: k,
                        id,
                        problem: "repeated",
                    });
                }
                seen[bit / 64] |= 1 << (bit % 64);
                let position = [4, 8, 12].map(|i| f32::from_bits(w(i)));
                let orientation = [16, 20, 24, 28].map(|i| f32::from_bits(w(i)));
                let bad = |problem| StreamError::BadValue {
                    sample,
                    item: k,
                    id,
                    problem,
                };
                if !position
                    .iter()
                    .all(|x| x.is_finite() && x.abs() <= MAX_POSITION_M)
                {
                    return Err(bad("position not finite or beyond 1 km"));
                }
                if !orientation.iter().all(|x| x.is_finite()) {
                    return Err(bad("quaternion not finite"));
                }
                let norm = orientation.iter().map(|x| x * x).sum::<f32>().sqrt();
                if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
                    return Err(bad("quaternion not of unit norm"));
                }
                items.items[k] = PoseItem {
                    segment_id: id,
                    position,
                    orientation,
                };
            }
            items.len = n;
            Ok(Message::Pose(h))
        }
        message::META_DATA => {
            let text = std::str::from_utf8(payload).map_err(|e| StreamError::Malformed {
                sample,
                kind: h.message_type,
                offset: e.valid_up_to(),
                problem: "text is not UTF-8",
            })?;
            Ok(Message::MetaData(h, MetaData { text }))
        }
        message::SCALING => {
            let bad = |(offset, problem): (usize, &'static str)| StreamError::Malformed {
                sample,
                kind: h.message_type,
                offset,
                problem,
            };
            let mut r = Cursor::new(payload);
            let segments = r.count().map_err(bad)?;
            for _ in 0..segments {
                r.string().map_err(bad)?;
                r.vec3().map_err(bad)?;
            }
            let points = r.count().map_err(bad)?;
            for _ in 0..points {
                r.u16().map_err(bad)?;
                r.u16().map_err(bad)?;
                r.string().map_err(bad)?;
                r.u32().map_err(bad)?;
                r.vec3().map_err(bad)?;
            }
            if r.pos != payload.len() {
                return Err(bad((r.pos, "bytes after the last point")));
            }
            Ok(Message::Scaling(
                h,
                Scaling {
                    payload,
                    segments,
                    points,
                },
            ))
        }
        _ => Ok(Message::Other(h)),
    }
}

/// What every datagram of a stream shares: the character and its segment counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Character {
    /// Character id (§2.4.1.6).
    pub id: u8,
    /// Body segments (23).
    pub body_segments: u8,
    /// Props.
    pub props: u8,
    /// Finger segments.
    pub finger_segments: u8,
}

impl Default for Character {
    fn default() -> Self {
        Character {
            id: 0,
            body_segments: BODY_SEGMENTS as u8,
            props: 0,
            finger_segments: 0,
        }
    }
}

/// Splits quaternion poses into datagrams of at most `max_items` items (§2.4.1.3) and writes them.
#[derive(Clone, Debug)]
pub struct PoseEncoder {
    /// Items per datagram (1 to 255; MVN fits 23 segments, 760 bytes, in one).
    pub max_items: usize,
    /// The character.
    pub character: Character,
    buf: Vec<u8>,
}

impl PoseEncoder {
    /// An encoder of at most `max_items` (clamped to 1..=255) items per datagram.
    pub fn new(max_items: usize, character: Character) -> Self {
        let max_items = max_items.clamp(1, MAX_ITEMS);
        PoseEncoder {
            max_items,
            character,
            buf: Vec::with_capacity(HEADER_LEN + max_items * QUATERNION_ITEM_LEN),
        }
    }
    /// Number of datagrams a pose of `items` items takes.
    pub fn datagrams(&self, items: usize) -> usize {
        items.div_ceil(self.max_items).max(1)
    }
    /// Encodes datagram `index` of a pose (see [`PoseEncoder::datagrams`]); the bytes are valid until the next
    /// call. `None` when `index` is past the last datagram or beyond 128.
    pub fn datagram(
        &mut self,
        sample_counter: u32,
        time_code_ms: u32,
        items: &[PoseItem],
        index: usize,
    ) -> Option<&[u8]> {
        let n = self.datagrams(items.len());
        if index >= n || index > 0x7f {
            return None;
        }
        let chunk = items.chunks(self.max_items).nth(index).unwrap_or(&[]);
        let h = Header {
            message_type: message::POSE_QUATERNION,
            sample_counter,
            datagram_index: index as u8,
            last: index + 1 == n,
            item_count: chunk.len() as u8,
            time_code_ms,
            character_id: self.character.id,
            body_segments: self.character.body_segments,
            props: self.character.props,
            finger_segments: self.character.finger_segments,
            payload_len: (chunk.len() * QUATERNION_ITEM_LEN) as u16,
        };
        self.buf.clear();
        self.buf.extend_from_slice(&h.to_bytes());
        for it in chunk {
            self.buf.extend_from_slice(&it.segment_id.to_be_bytes());
            for x in it.position.iter().chain(&it.orientation) {
                self.buf.extend_from_slice(&x.to_bits().to_be_bytes());
            }
        }
        Some(&self.buf)
    }
}

fn put_header(out: &mut [u8], kind: u8, sample_counter: u32, character: Character, start: usize) {
    let len = out.len() - start - HEADER_LEN;
    let h = Header {
        message_type: kind,
        sample_counter,
        datagram_index: 0,
        last: true,
        item_count: 0,
        time_code_ms: 0,
        character_id: character.id,
        body_segments: character.body_segments,
        props: character.props,
        finger_segments: character.finger_segments,
        payload_len: len.min(usize::from(u16::MAX)) as u16,
    };
    out[start..start + HEADER_LEN].copy_from_slice(&h.to_bytes());
}

fn put_string(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as i32).to_be_bytes());
    out.extend_from_slice(s.as_bytes());
}

fn put_vec3(out: &mut Vec<u8>, v: [f32; 3]) {
    for x in v {
        out.extend_from_slice(&x.to_bits().to_be_bytes());
    }
}

/// Appends a meta data datagram (type 12, §2.6.1) of `tags` (`("name", "Alice")`, ...) to `out`.
pub fn encode_metadata(out: &mut Vec<u8>, sample_counter: u32, character: Character, tags: &[(&str, &str)]) {
    let start = out.len();
    out.resize(start + HEADER_LEN, 0);
    for (t, v) in tags {
        out.extend_from_slice(t.as_bytes());
        out.push(b':');
        out.extend_from_slice(v.as_bytes());
        out.push(b'\n');
    }
    put_header(out, message::META_DATA, sample_counter, character, start);
}

/// Appends the first scale information datagram (type 13, §2.6.2): the segments' names and null-pose origins
/// (global, m), no points.
pub fn encode_scaling_segments(
    out: &mut Vec<u8>,
    sample_counter: u32,
    character: Character,
    segments: &[(&str, [f32; 3])],
) {
    let start = out.len();
    out.resize(start + HEADER_LEN, 0);
    out.extend_from_slice(&(segments.len() as i32).to_be_bytes());
    for (name, p) in segments {
        put_string(out, name);
        put_vec3(out, *p);
    }
    out.extend_from_slice(&0i32.to_be_bytes());
    put_header(out, message::SCALING, sample_counter, character, start);
}

/// Appends a points datagram of scale information (type 13, §2.6.2): no segments, then `points`.
pub fn encode_scaling_points(
    out: &mut Vec<u8>,
    sample_counter: u32,
    character: Character,
    points: &[ScalingPoint<'_>],
) {
    let start = out.len();
    out.resize(start + HEADER_LEN, 0);
    out.extend_from_slice(&0i32.to_be_bytes());
    out.extend_from_slice(&(points.len() as i32).to_be_bytes());
    for p in points {
        out.extend_from_slice(&p.segment_id.to_be_bytes());
        out.extend_from_slice(&p.point_id.to_be_bytes());
        put_string(out, p.name);
        out.extend_from_slice(&p.flags.to_be_bytes());
        put_vec3(out, p.position);
    }
    put_header(out, message::SCALING, sample_counter, character, start);
}

/// For each MVN segment (MVN order), its index in `subject.segments` (by label), or an error naming the
/// missing segment: what [`frame_to_items`] needs.
pub fn subject_segment_map(subject: &Subject) -> Result<[usize; BODY_SEGMENTS], String> {
    let mut map = [0usize; BODY_SEGMENTS];
    for (s, label) in mvn::SEGMENT_LABELS.iter().enumerate() {
        map[s] = subject.segment_index(label).ok_or_else(|| {
            format!(
                "the take has no MVN segment `{label}`; only takes with MVN's 23 segments can be streamed"
            )
        })?;
    }
    Ok(map)
}

/// The 23 body-segment items of a clip frame (MVN order, ids 1..=23), `map` from [`subject_segment_map`].
/// Positions and quaternions are rounded to `f32`. `None` when the frame lacks a segment of `map`.
pub fn frame_to_items(
    frame: &Frame,
    map: &[usize; BODY_SEGMENTS],
    out: &mut [PoseItem; BODY_SEGMENTS],
) -> Option<()> {
    for (s, item) in out.iter_mut().enumerate() {
        let q = frame.orientation.get(map[s])?;
        let p = frame.position.get(map[s])?;
        let k = (1.0 / POSITION_UNIT_M) as f32;
        *item = PoseItem {
            segment_id: s as i32 + 1,
            position: [p.x as f32 * k, p.y as f32 * k, p.z as f32 * k],
            orientation: [q.w as f32, q.x as f32, q.y as f32, q.z as f32],
        };
    }
    Some(())
}

/// Writes body-segment items (ids 1..=23; other ids are skipped) into a frame of the MVN subject (23 segments,
/// MVN order): orientation `(re, i, j, k)` -> [`Quat`], position in m. Returns a bit mask of the segments
/// written (bit `s` for MVN segment `s`).
pub fn items_to_frame(items: &[PoseItem], frame: &mut Frame) -> u32 {
    let mut mask = 0u32;
    for it in items {
        let Ok(s) = usize::try_from(it.segment_id - 1) else {
            continue;
        };
        if s >= BODY_SEGMENTS || s >= frame.orientation.len() || s >= frame.position.len() {
            continue;
        }
        let [w, x, y, z] = it.orientation.map(f64::from);
        frame.orientation[s] = Quat::new(x, y, z, w);
        let [px, py, pz] = it.position.map(|v| f64::from(v) * POSITION_UNIT_M);
        frame.position[s] = Vec3::new(px, py, pz);
        mask |= 1 << s;
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::*;

    fn item(id: i32) -> PoseItem {
        PoseItem {
            segment_id: id,
            position: [0.1 * id as f32, -0.2, 0.9],
            orientation: [1.0, 0.0, 0.0, 0.0],
        }
    }

    #[test]
    fn header_round_trip_and_layout() {
        let h = Header {
            message_type: 2,
            sample_counter: 0x0102_0304,
            datagram_index: 2,
            last: true,
            item_count: 23,
            time_code_ms: 0x0a0b_0c0d,
            character_id: 1,
            body_segments: 23,
            props: 0,
            finger_segments: 40,
            payload_len: 736,
        };
        let b = h.to_bytes();
        assert_eq!(&b[0..6], b"MXTP02");
        assert_eq!(&b[6..10], &[1, 2, 3, 4]);
        assert_eq!(b[10], 0x82); // §2.4.1.3's example: the third and last datagram
        assert_eq!(&b[22..24], &[0x02, 0xe0]);
        assert_eq!(parse_header(&b), Ok(h));
    }

    #[test]
    fn split_pose_decodes_item_by_item() {
        let items: Vec<PoseItem> = (1..=23).map(item).collect();
        let mut enc = PoseEncoder::new(10, Character::default());
        assert_eq!(enc.datagrams(23), 3);
        let mut got = Vec::new();
        let mut buf = PoseItems::new();
        for k in 0..3 {
            let d = enc.datagram(7, 70, &items, k).unwrap().to_vec();
            match parse_datagram(&d, &mut buf).unwrap() {
                Message::Pose(h) => {
                    assert_eq!((h.sample_counter, h.datagram_index, h.last), (7, k as u8, k == 2));
                }
                m => panic!("{m:?}"),
            }
            got.extend_from_slice(buf.as_slice());
        }
        assert_eq!(got, items);
        assert!(enc.datagram(7, 70, &items, 3).is_none());
    }

    #[test]
    fn every_defect_is_rejected_with_its_reason() {
        let items: Vec<PoseItem> = (1..=23).map(item).collect();
        let mut enc = PoseEncoder::new(23, Character::default());
        let good = enc.datagram(1, 0, &items, 0).unwrap().to_vec();
        let mut buf = PoseItems::new();
        assert!(parse_datagram(&good, &mut buf).is_ok());
        let reason = |b: &[u8]| parse_datagram(b, &mut PoseItems::new()).unwrap_err().reason();
        assert_eq!(reason(&good[..10]), RejectReason::TooShort);
        let mut b = good.clone();
        b[0] = b'N';
        assert_eq!(reason(&b), RejectReason::NotMvn);
        assert_eq!(reason(&good[..good.len() - 1]), RejectReason::PayloadSize);
        let mut b = good.clone();
        b[11] = 22;
        assert_eq!(reason(&b), RejectReason::ItemCount);
        let mut b = good.clone();
        b[17] = 22;
        assert_eq!(reason(&b), RejectReason::SegmentCount);
        let mut b = good.clone();
        b[HEADER_LEN + 32..HEADER_LEN + 36].copy_from_slice(&1i32.to_be_bytes());
        assert_eq!(reason(&b), RejectReason::SegmentId);
        let mut b = good.clone();
        b[HEADER_LEN..HEADER_LEN + 4].copy_from_slice(&99i32.to_be_bytes());
        assert_eq!(reason(&b), RejectReason::SegmentId);
        let mut b = good.clone();
        b[HEADER_LEN + 16..HEADER_LEN + 20].copy_from_slice(&0.5f32.to_bits().to_be_bytes());
        assert_eq!(reason(&b), RejectReason::BadValue);
        let mut b = good.clone();
        b[HEADER_LEN + 4..HEADER_LEN + 8].copy_from_slice(&f32::NAN.to_bits().to_be_bytes());
        assert_eq!(reason(&b), RejectReason::BadValue);
        let mut b = good;
        b[10] = 0x7f;
        assert_eq!(reason(&b), RejectReason::DatagramIndex);
    }

    #[test]
    fn metadata_and_scaling_round_trip() {
        let ch = Character::default();
        let mut out = Vec::new();
        encode_metadata(
            &mut out,
            3,
            ch,
            &[("name", "Subject A"), ("xmid", "12345"), ("color", "ff0000")],
        );
        let mut buf = PoseItems::new();
        match parse_datagram(&out, &mut buf).unwrap() {
            Message::MetaData(h, m) => {
                assert_eq!(h.message_type, 12);
                assert_eq!(m.tag("name"), Some("Subject A"));
                assert_eq!(m.tag("color"), Some("ff0000"));
                assert_eq!(m.tag("other"), None);
            }
            m => panic!("{m:?}"),
        }
        out.clear();
        encode_scaling_segments(
            &mut out,
            4,
            ch,
            &[("Pelvis", [0.0, 0.0, 0.95]), ("L5", [0.0, 0.0, 1.05])],
        );
        match parse_datagram(&out, &mut buf).unwrap() {
            Message::Scaling(_, s) => {
                let v: Vec<_> = s.segments().collect();
                assert_eq!(v, vec![("Pelvis", [0.0, 0.0, 0.95]), ("L5", [0.0, 0.0, 1.05])]);
                assert_eq!(s.point_count(), 0);
            }
            m => panic!("{m:?}"),
        }
        out.clear();
        let p = ScalingPoint {
            segment_id: 1,
            point_id: 13,
            name: "pSacrum",
            flags: 0,
            position: [-0.1, 0.0, 0.05],
        };
        encode_scaling_points(&mut out, 5, ch, &[p]);
        match parse_datagram(&out, &mut buf).unwrap() {
            Message::Scaling(_, s) => assert_eq!(s.points().collect::<Vec<_>>(), vec![p]),
            m => panic!("{m:?}"),
        }
        // A string length past the end.
        out[HEADER_LEN + 8 + 4..HEADER_LEN + 8 + 8].copy_from_slice(&1000i32.to_be_bytes());
        assert_eq!(
            parse_datagram(&out, &mut buf).unwrap_err().reason(),
            RejectReason::Malformed
        );
    }

    #[test]
    fn random_bytes_never_panic() {
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        let mut buf = PoseItems::new();
        for n in 0..20_000usize {
            let len = n % 900;
            let mut b: Vec<u8> = (0..len)
                .map(|_| {
                    rng ^= rng << 13;
                    rng ^= rng >> 7;
                    rng ^= rng << 17;
                    rng as u8
                })
                .collect();
            if n % 2 == 0 && len >= 6 {
                b[..6].copy_from_slice(if n % 4 == 0 { b"MXTP02" } else { b"MXTP13" });
            }
            let _ = parse_datagram(&b, &mut buf);
        }
    }
}

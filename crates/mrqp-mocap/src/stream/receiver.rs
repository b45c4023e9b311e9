//! The non-blocking UDP receiver: reassembles samples split over datagrams, keeps the latest complete pose and
//! counts what went wrong. Every buffer is allocated in [`Receiver::bind`]; [`Receiver::poll`] and
//! [`Receiver::handle`] never allocate.

use std::io;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::time::Instant;

use mrqp_spatial::{Quat, Vec3};

use super::{
    BODY_SEGMENTS, Header, MAX_DATAGRAM_LEN, Message, PoseItems, RejectReason, parse_datagram, parse_header,
};
use crate::clip::Frame;
use crate::mvn;

/// Receiver settings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReceiverOptions {
    /// The character to follow; `None`: the first one heard (§2.4.1.6: one stream may carry several).
    pub character_id: Option<u8>,
}

/// What the receiver counted since it was bound. "Datagram" counts are of UDP datagrams, "sample" counts of
/// MVN samples (one pose, possibly several datagrams).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StreamStats {
    /// Datagrams received (all, valid or not).
    pub datagrams: u64,
    /// Complete poses assembled.
    pub poses: u64,
    /// Samples missing between complete poses, by sample counter (includes [`StreamStats::incomplete`]).
    pub lost: u64,
    /// Samples of which some datagrams arrived but never all (a newer sample started first).
    pub incomplete: u64,
    /// Pose datagrams of a sample older than the one being assembled or the latest pose (reordered or late),
    /// dropped.
    pub late: u64,
    /// Pose datagrams received twice (same sample and datagram index), dropped.
    pub duplicates: u64,
    /// Datagrams rejected by [`super::parse_datagram`], by [`RejectReason::index`].
    pub rejected: [u64; RejectReason::ALL.len()],
    /// Pose datagrams of another character than the one followed, ignored.
    pub other_character: u64,
    /// Times the stream changed subject: another character id appeared, or the followed character's meta
    /// data `name` changed.
    pub subject_changes: u64,
    /// Times the header's body segment count changed from one datagram to the next.
    pub segment_count_changes: u64,
    /// Meta data datagrams (type 12).
    pub metadata: u64,
    /// Scale information datagrams (type 13).
    pub scaling: u64,
    /// Valid MVN datagrams of other types (Euler pose, joint angles, ...), ignored.
    pub other_types: u64,
}

impl StreamStats {
    /// Rejected datagrams, all reasons.
    pub fn rejected_total(&self) -> u64 {
        self.rejected.iter().sum()
    }
    /// Rejected datagrams of one reason.
    pub fn rejected(&self, reason: RejectReason) -> u64 {
        self.rejected[reason.index()]
    }
}

/// The latest complete pose: the 23 MVN segments in MVN order, Z up, m.
#[derive(Clone, Debug, PartialEq)]
pub struct LatestPose {
    /// Sample counter (§2.4.1.2).
    pub sample_counter: u32,
    /// Time code (ms since the start of the recording, §2.4.1.5).
    pub time_code_ms: u32,
    /// Character id.
    pub character_id: u8,
    /// When the datagram that completed the pose was read from the socket.
    pub received_at: Instant,
    /// Orientation of each segment, global <- segment.
    pub orientation: [Quat; BODY_SEGMENTS],
    /// Position of each segment origin (m).
    pub position: [Vec3; BODY_SEGMENTS],
    /// Number of complete poses before this one (changes whenever a new pose arrives).
    pub serial: u64,
}

impl LatestPose {
    /// Writes the pose into `frame` (of an MVN subject: 23 segments in MVN order): orientations, positions,
    /// `time_ms` from the time code, `index` from the sample counter. No allocation when `frame` has 23
    /// segments.
    pub fn write_frame(&self, frame: &mut Frame) {
        frame.orientation.resize(BODY_SEGMENTS, Quat::IDENTITY);
        frame.position.resize(BODY_SEGMENTS, Vec3::ZERO);
        frame.orientation.copy_from_slice(&self.orientation);
        frame.position.copy_from_slice(&self.position);
        frame.time_ms = f64::from(self.time_code_ms);
        frame.index = None;
    }
}

struct Assembly {
    sample: u32,
    time_code_ms: u32,
    character_id: u8,
    /// Datagram indices received (bit i).
    datagrams: u128,
    /// The last datagram's index, once received.
    last: Option<u8>,
    /// Segments written (bit s).
    segments: u32,
    orientation: [Quat; BODY_SEGMENTS],
    position: [Vec3; BODY_SEGMENTS],
}

/// Serial-number comparison of sample counters (RFC 1982 style): `a − b` as a signed distance.
fn distance(a: u32, b: u32) -> i64 {
    i64::from(a.wrapping_sub(b) as i32)
}

/// Receives MVN quaternion poses on a UDP socket without blocking.
pub struct Receiver {
    socket: Option<UdpSocket>,
    opts: ReceiverOptions,
    buf: Vec<u8>,
    items: Box<PoseItems>,
    assembly: Option<Assembly>,
    latest: Option<LatestPose>,
    stats: StreamStats,
    character: Option<u8>,
    last_foreign: Option<u8>,
    last_body_segments: Option<u8>,
    name: [u8; 64],
    name_len: Option<usize>,
    null_pose: [Option<Vec3>; BODY_SEGMENTS],
}

impl std::fmt::Debug for Receiver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Receiver")
            .field("local_addr", &self.local_addr().ok())
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

impl Receiver {
    /// A receiver on a non-blocking UDP socket bound to `addr` (`0.0.0.0:9763` for MVN's default port).
    pub fn bind(addr: impl ToSocketAddrs, opts: ReceiverOptions) -> io::Result<Self> {
        let socket = UdpSocket::bind(addr)?;
        socket.set_nonblocking(true)?;
        let mut r = Receiver::detached(opts);
        r.socket = Some(socket);
        Ok(r)
    }

    /// A receiver without a socket: feed it with [`Receiver::handle`] (tests, benchmarks, fuzzing).
    pub fn detached(opts: ReceiverOptions) -> Self {
        Receiver {
            socket: None,
            opts,
            buf: vec![0; MAX_DATAGRAM_LEN + 1],
            items: Box::default(),
            assembly: None,
            latest: None,
            stats: StreamStats::default(),
            character: opts.character_id,
            last_foreign: None,
            last_body_segments: None,
            name: [0; 64],
            name_len: None,
            null_pose: [None; BODY_SEGMENTS],
        }
    }

    /// The bound address (an error for a detached receiver).
    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        match &self.socket {
            Some(s) => s.local_addr(),
            None => Err(io::Error::new(io::ErrorKind::NotConnected, "detached receiver")),
        }
    }

    /// Reads every datagram waiting on the socket (never blocks). Returns how many new complete poses arrived.
    pub fn poll(&mut self) -> io::Result<usize> {
        self.poll_with(|_| {})
    }

    /// [`Receiver::poll`], calling `each` with every pose completed, in arrival order (so that a caller
    /// that polls less often than poses arrive sees them all).
    pub fn poll_with(&mut self, mut each: impl FnMut(&LatestPose)) -> io::Result<usize> {
        let Some(socket) = self.socket.take() else {
            return Ok(0);
        };
        let mut new = 0;
        let result = loop {
            match socket.recv_from(&mut self.buf) {
                Ok((n, _)) => {
                    let now = Instant::now();
                    // Move the buffer out to hand its bytes to `handle` (no copy, no allocation).
                    let buf = std::mem::take(&mut self.buf);
                    if self.handle(&buf[..n.min(buf.len())], now) {
                        new += 1;
                        if let Some(p) = &self.latest {
                            each(p);
                        }
                    }
                    self.buf = buf;
                }
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => break Ok(new),
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                // ICMP "port unreachable" from an earlier send on some systems: not ours to act on.
                Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => continue,
                Err(e) => break Err(e),
            }
        };
        self.socket = Some(socket);
        result
    }

    /// Handles one datagram read at `now`; true when it completed a new pose.
    pub fn handle(&mut self, bytes: &[u8], now: Instant) -> bool {
        self.stats.datagrams += 1;
        match parse_datagram(bytes, &mut self.items) {
            Ok(Message::Pose(h)) => {
                if self.last_body_segments.is_some_and(|b| b != h.body_segments) {
                    self.stats.segment_count_changes += 1;
                }
                self.last_body_segments = Some(h.body_segments);
                self.pose(&h, now)
            }
            Err(e) if e.reason() == RejectReason::SegmentCount => {
                if let Ok(h) = parse_header(bytes) {
                    if self.last_body_segments.is_some_and(|b| b != h.body_segments) {
                        self.stats.segment_count_changes += 1;
                    }
                    self.last_body_segments = Some(h.body_segments);
                }
                self.stats.rejected[e.reason().index()] += 1;
                false
            }
            Err(e) => {
                self.stats.rejected[e.reason().index()] += 1;
                false
            }
            Ok(Message::MetaData(h, m)) => {
                self.stats.metadata += 1;
                if self.follows(h.character_id)
                    && let Some(name) = m.tag("name")
                {
                    let b = name.as_bytes();
                    let n = b.len().min(self.name.len());
                    match self.name_len {
                        Some(len) if self.name[..len] == b[..n] => {}
                        old => {
                            if old.is_some() {
                                self.stats.subject_changes += 1;
                            }
                            self.name[..n].copy_from_slice(&b[..n]);
                            self.name_len = Some(n);
                        }
                    }
                }
                false
            }
            Ok(Message::Scaling(h, s)) => {
                self.stats.scaling += 1;
                if self.follows(h.character_id) {
                    for (name, p) in s.segments() {
                        if let Some(i) = mvn::segment_index(name) {
                            self.null_pose[i] = Some(Vec3::new(p[0].into(), p[1].into(), p[2].into()));
                        }
                    }
                }
                false
            }
            Ok(_) => {
                self.stats.other_types += 1;
                false
            }
        }
    }

    fn follows(&self, id: u8) -> bool {
        self.character.is_none_or(|c| c == id)
    }

    fn pose(&mut self, h: &Header, now: Instant) -> bool {
        match self.character {
            None => self.character = Some(h.character_id),
            Some(c) if c != h.character_id => {
                self.stats.other_character += 1;
                if self.last_foreign != Some(h.character_id) {
                    self.stats.subject_changes += 1;
                    self.last_foreign = Some(h.character_id);
                }
                return false;
            }
            Some(_) => {}
        }
        let s = h.sample_counter;
        if let Some(l) = &self.latest {
            let d = distance(s, l.sample_counter);
            if d == 0 {
                self.stats.duplicates += 1;
                return false;
            }
            if d < 0 {
                self.stats.late += 1;
                return false;
            }
        }
        let bit = 1u128 << h.datagram_index;
        match &mut self.assembly {
            Some(a) if a.sample == s => {
                if a.datagrams & bit != 0 {
                    self.stats.duplicates += 1;
                    return false;
                }
            }
            Some(a) if distance(s, a.sample) < 0 => {
                self.stats.late += 1;
                return false;
            }
            current => {
                if current.is_some() {
                    self.stats.incomplete += 1;
                }
                *current = Some(Assembly {
                    sample: s,
                    time_code_ms: h.time_code_ms,
                    character_id: h.character_id,
                    datagrams: 0,
                    last: None,
                    segments: 0,
                    orientation: [Quat::IDENTITY; BODY_SEGMENTS],
                    position: [Vec3::ZERO; BODY_SEGMENTS],
                });
            }
        }
        let Some(a) = self.assembly.as_mut() else {
            return false;
        };
        a.datagrams |= bit;
        if h.last {
            a.last = Some(h.datagram_index);
        }
        for it in self.items.as_slice() {
            let Ok(k) = usize::try_from(it.segment_id - 1) else {
                continue;
            };
            if k >= BODY_SEGMENTS {
                continue; // props and fingers
            }
            let [w, x, y, z] = it.orientation.map(f64::from);
            a.orientation[k] = Quat::new(x, y, z, w);
            let [px, py, pz] = it.position.map(|v| f64::from(v) * super::POSITION_UNIT_M);
            a.position[k] = Vec3::new(px, py, pz);
            a.segments |= 1 << k;
        }
        let all_datagrams = a.last.map(|l| (1u128 << (u32::from(l) + 1)) - 1);
        let complete = all_datagrams == Some(a.datagrams) && a.segments == (1u32 << BODY_SEGMENTS) - 1;
        if !complete {
            return false;
        }
        let Some(a) = self.assembly.take() else {
            return false;
        };
        if let Some(l) = &self.latest {
            self.stats.lost += (distance(a.sample, l.sample_counter) - 1).max(0) as u64;
        }
        let serial = self.stats.poses;
        self.stats.poses += 1;
        self.latest = Some(LatestPose {
            sample_counter: a.sample,
            time_code_ms: a.time_code_ms,
            character_id: a.character_id,
            received_at: now,
            orientation: a.orientation,
            position: a.position,
            serial,
        });
        true
    }

    /// The latest complete pose, if any arrived.
    pub fn latest(&self) -> Option<&LatestPose> {
        self.latest.as_ref()
    }

    /// The counters.
    pub fn stats(&self) -> &StreamStats {
        &self.stats
    }

    /// The character followed (the first heard, or [`ReceiverOptions::character_id`]).
    pub fn character(&self) -> Option<u8> {
        self.character
    }

    /// The followed character's name from its meta data (§2.6.1), at most 64 bytes, if sent.
    pub fn character_name(&self) -> Option<&str> {
        let n = self.name_len?;
        std::str::from_utf8(&self.name[..n]).ok()
    }

    /// The null-pose origins of the segments (global, m) from the scale information (§2.6.2), MVN order;
    /// `None` for a segment not received.
    pub fn null_pose(&self) -> &[Option<Vec3>; BODY_SEGMENTS] {
        &self.null_pose
    }

    /// The settings.
    pub fn options(&self) -> ReceiverOptions {
        self.opts
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Character, PoseEncoder, PoseItem};
    use super::*;

    fn pose(k: u32) -> Vec<PoseItem> {
        (1..=23)
            .map(|id| PoseItem {
                segment_id: id,
                position: [(k % 100) as f32 * 0.01, id as f32 * 0.1, 1.0],
                orientation: [1.0, 0.0, 0.0, 0.0],
            })
            .collect()
    }

    fn datagrams(enc: &mut PoseEncoder, k: u32) -> Vec<Vec<u8>> {
        let items = pose(k);
        (0..enc.datagrams(items.len()))
            .map(|i| enc.datagram(k, k * 10, &items, i).unwrap().to_vec())
            .collect()
    }

    #[test]
    fn reassembles_in_any_order_and_counts_faults() {
        let mut enc = PoseEncoder::new(8, Character::default());
        let mut r = Receiver::detached(ReceiverOptions::default());
        let now = Instant::now();
        // Sample 0 in order, sample 1 reversed.
        for d in datagrams(&mut enc, 0) {
            r.handle(&d, now);
        }
        assert_eq!(r.latest().unwrap().sample_counter, 0);
        let mut d1 = datagrams(&mut enc, 1);
        d1.reverse();
        let done: Vec<bool> = d1.iter().map(|d| r.handle(d, now)).collect();
        assert_eq!(done, vec![false, false, true]);
        let l = r.latest().unwrap();
        assert_eq!((l.sample_counter, l.time_code_ms), (1, 10));
        assert!((l.position[22].y - 2.3).abs() < 1e-6);
        // Duplicate of a complete sample; sample 3 partly, then sample 4 (3 incomplete, 2 and 3 lost).
        r.handle(&d1[0], now);
        let d3 = datagrams(&mut enc, 3);
        r.handle(&d3[0], now);
        r.handle(&d3[0], now);
        for d in datagrams(&mut enc, 4) {
            r.handle(&d, now);
        }
        // Late: sample 3's rest after 4.
        r.handle(&d3[1], now);
        r.handle(b"garbage datagram, definitely not MVN", now);
        let s = *r.stats();
        assert_eq!(s.poses, 3);
        assert_eq!(s.lost, 2);
        assert_eq!(s.incomplete, 1);
        assert_eq!(s.duplicates, 2);
        assert_eq!(s.late, 1);
        assert_eq!(s.rejected(RejectReason::NotMvn), 1);
        assert_eq!(r.latest().unwrap().sample_counter, 4);
    }

    #[test]
    fn other_character_and_segment_count_changes() {
        let mut enc = PoseEncoder::new(23, Character::default());
        let mut other = PoseEncoder::new(
            23,
            Character {
                id: 1,
                ..Character::default()
            },
        );
        let mut fewer = PoseEncoder::new(
            23,
            Character {
                body_segments: 22,
                ..Character::default()
            },
        );
        let mut r = Receiver::detached(ReceiverOptions::default());
        let now = Instant::now();
        assert!(r.handle(&datagrams(&mut enc, 0)[0], now));
        assert!(!r.handle(&datagrams(&mut other, 1)[0], now));
        assert!(!r.handle(&datagrams(&mut fewer, 2)[0], now));
        assert!(r.handle(&datagrams(&mut enc, 3)[0], now));
        let s = r.stats();
        assert_eq!((s.other_character, s.subject_changes), (1, 1));
        assert_eq!(s.rejected(RejectReason::SegmentCount), 1);
        assert_eq!(s.segment_count_changes, 2);
        assert_eq!(s.lost, 2);
    }

    #[test]
    fn sample_counter_wraps() {
        let mut enc = PoseEncoder::new(23, Character::default());
        let mut r = Receiver::detached(ReceiverOptions::default());
        let now = Instant::now();
        for k in [u32::MAX - 1, u32::MAX, 0, 1] {
            let items = pose(k);
            assert!(r.handle(enc.datagram(k, 0, &items, 0).unwrap(), now), "{k}");
        }
        assert_eq!(r.stats().lost, 0);
    }
}

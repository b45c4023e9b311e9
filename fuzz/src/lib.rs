//! The checks of the fuzz targets: one function per reader, from bytes to a verdict.
//!
//! Each function feeds the bytes to a reader of the project exactly as a user's file would be read and
//! **panics** when a property that must hold does not; AFL++ counts the panic (an abort) as a crash. A
//! normal return means the input was handled: read correctly, or refused with a typed error that names
//! the input. What must hold:
//!
//! - no panic, no abort, no hang, no unbounded memory (the last two are AFL++'s time and memory limits);
//! - an error is the reader's typed error and its message starts with the input's name (`fuzz.mvnx`, ...),
//!   so that it says where;
//! - on success every number the reader returns is finite, quaternions are unit, and every per-segment or
//!   per-joint array has the size the header (or model) announces.
//!
//! A target's binary run outside AFL++ reads one input from its standard input and checks it once
//! (`fuzz/target/release/mvnx < crash-file`): a crash reproduces with its panic message and backtrace.

use std::io::Cursor;

use mrqp_dynamics::{Model, RootJoint};
use mrqp_mocap::bvh::{BvhOptions, BvhReader};
use mrqp_mocap::mvnx::MvnxReader;
use mrqp_mocap::{ClipHeader, Frame, MocapError};
use mrqp_dynamics::spatial::Quat;

/// With `MRQP_FUZZ_VERBOSE` set, the outcome of each read is printed to stderr (to look at a seed or a
/// reproduced input); unset under the fuzzer.
fn verbose() -> bool {
    static V: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *V.get_or_init(|| std::env::var_os("MRQP_FUZZ_VERBOSE").is_some())
}

macro_rules! note {
    ($($t:tt)*) => {
        if verbose() {
            eprintln!($($t)*);
        }
    };
}

/// Largest accepted `| |q| - 1 |` of a quaternion the readers return (they normalise what they accept).
const UNIT_TOL: f64 = 1e-9;

fn assert_error_names_input(e: &MocapError, name: &str) {
    let msg = e.to_string();
    assert!(msg.starts_with(name), "error does not name the input `{name}`: {msg}");
}

fn assert_unit(q: &Quat, what: &str) {
    let n = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    assert!(
        n.is_finite() && (n - 1.0).abs() <= UNIT_TOL,
        "{what}: quaternion {q:?} has norm {n}"
    );
}

/// The sizes and values of one frame against its header.
fn assert_frame(h: &ClipHeader, f: &Frame, what: &str) {
    let n = h.subject.segments.len();
    assert_eq!(f.orientation.len(), n, "{what}: orientations vs {n} segments");
    assert_eq!(f.position.len(), n, "{what}: positions vs {n} segments");
    for q in &f.orientation {
        assert_unit(q, what);
    }
    assert!(f.time_ms.is_finite(), "{what}: time {} ms", f.time_ms);
    for (field, v) in [
        ("position", Some(&f.position)),
        ("velocity", f.velocity.as_ref()),
        ("acceleration", f.acceleration.as_ref()),
        ("angular velocity", f.angular_velocity.as_ref()),
        ("angular acceleration", f.angular_acceleration.as_ref()),
    ] {
        if let Some(v) = v {
            assert_eq!(v.len(), n, "{what}: {field} vs {n} segments");
            assert!(v.iter().all(|x| x.is_finite()), "{what}: non-finite {field} {v:?}");
        }
    }
    let joints = h.subject.joints.len();
    for (field, v) in [
        ("jointAngle", f.joint_angle_deg.as_ref()),
        ("jointAngleXZY", f.joint_angle_xzy_deg.as_ref()),
    ] {
        if let Some(v) = v {
            if joints > 0 {
                assert_eq!(v.len(), joints, "{what}: {field} vs {joints} joints");
            }
            assert!(v.iter().all(|x| x.is_finite()), "{what}: non-finite {field}");
        }
    }
    if let (Some(c), false) = (&f.foot_contacts, h.subject.foot_contacts.is_empty()) {
        assert_eq!(c.len(), h.subject.foot_contacts.len(), "{what}: foot contacts vs definitions");
    }
    if let Some(c) = f.center_of_mass {
        assert!(c.is_finite(), "{what}: centre of mass {c:?}");
    }
}

fn assert_header(h: &ClipHeader) {
    let s = &h.subject;
    assert!(
        s.frame_rate.is_finite() && s.frame_rate >= 0.0,
        "header: frame rate {}",
        s.frame_rate
    );
    for seg in &s.segments {
        for p in &seg.points {
            assert!(p.position.is_finite(), "header: segment {} point {}", seg.label, p.label);
        }
    }
    for j in &s.joints {
        for sp in [&j.parent, &j.child] {
            assert!(sp.segment < s.segments.len(), "header: joint {} names segment {}", j.label, sp.segment);
            assert!(
                sp.point < s.segments[sp.segment].points.len().max(1),
                "header: joint {} names point {} of segment {}",
                j.label,
                sp.point,
                sp.segment
            );
        }
    }
    if !h.isb_offsets.is_empty() {
        assert_eq!(h.isb_offsets.len(), s.segments.len(), "header: ISB offsets vs segments");
    }
    for q in &h.isb_offsets {
        assert_unit(q, "header: ISB offset");
    }
    for (i, f) in h.special_frames.iter().enumerate() {
        assert_frame(h, f, &format!("special frame {i} ({:?})", f.kind));
    }
}

/// MVNX: the bytes as a file, read by [`MvnxReader`] over a cursor, every frame pulled twice, once by
/// [`MvnxReader::next_frame`] and once by [`MvnxReader::read_frame_into`] into one reused frame (the
/// streaming path): both give the same frames and end alike.
pub fn mvnx(data: &[u8]) {
    const NAME: &str = "fuzz.mvnx";
    let fresh = MvnxReader::new(Cursor::new(data), NAME);
    let reused = MvnxReader::new(Cursor::new(data), NAME);
    let (mut a, mut b) = match (fresh, reused) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), Err(e2)) => {
            note!("mvnx: refused: {e}");
            assert_error_names_input(&e, NAME);
            assert_eq!(e.to_string(), e2.to_string(), "two reads of one input end differently");
            return;
        }
        (a, b) => panic!("two reads of one input: {:?} vs {:?}", a.err(), b.err()),
    };
    assert_header(a.header());
    let mut buf = Frame::new(mrqp_mocap::FrameKind::Normal, 0);
    let mut k = 0usize;
    loop {
        let x = a.next_frame();
        let y = b.read_frame_into(&mut buf);
        match (x, y) {
            (Ok(Some(f)), Ok(true)) => {
                assert_frame(a.header(), &f, &format!("frame {k}"));
                assert_eq!(f, buf, "frame {k}: next_frame and read_frame_into differ");
            }
            (Ok(None), Ok(false)) => {
                note!("mvnx: {k} frames, {} segments", a.header().subject.segments.len());
                break;
            }
            (Err(e), Err(e2)) => {
                note!("mvnx: {k} frames, then: {e}");
                assert_error_names_input(&e, NAME);
                assert_eq!(e.to_string(), e2.to_string(), "frame {k}: the two reads fail differently");
                break;
            }
            (x, y) => panic!("frame {k}: next_frame {x:?} vs read_frame_into {y:?}"),
        }
        k += 1;
    }
    // The header is complete before the first normal frame and special frames met later are added: it
    // stays consistent to the end.
    assert_header(a.header());
    assert_eq!(a.header(), b.header(), "the two reads end with different headers");
}

/// BVH: the bytes as a file, read by [`BvhReader`] as a generic skeleton and as MVN's export (first motion
/// line the T-pose), every frame pulled.
pub fn bvh(data: &[u8]) {
    const NAME: &str = "fuzz.bvh";
    for opts in [BvhOptions::default(), BvhOptions::mvn_export()] {
        let mut r = match BvhReader::new(Cursor::new(data), NAME, opts) {
            Ok(r) => r,
            Err(e) => {
                note!("bvh: refused: {e}");
                assert_error_names_input(&e, NAME);
                continue;
            }
        };
        let n = r.skeleton().joints.len();
        assert_eq!(r.header().subject.segments.len(), n, "segments vs BVH joints");
        let channels: usize = r.skeleton().joints.iter().map(|j| j.channels.len()).sum();
        assert_eq!(channels, r.skeleton().channel_count, "channel count");
        assert!(r.frame_time().is_finite() && r.frame_time() > 0.0, "frame time {}", r.frame_time());
        assert_header(r.header());
        let mut k = 0usize;
        loop {
            match r.next_frame() {
                Ok(Some(f)) => {
                    assert_frame(r.header(), &f, &format!("frame {k}"));
                    k += 1;
                }
                Ok(None) => {
                    note!("bvh: {k} frames, {n} joints");
                    break;
                }
                Err(e) => {
                    note!("bvh: {k} frames, then: {e}");
                    assert_error_names_input(&e, NAME);
                    break;
                }
            }
        }
        assert!(k <= r.declared_frames(), "{k} frames read, {} declared", r.declared_frames());
    }
}

/// URDF: the bytes as UTF-8 text (a file that is not UTF-8 is refused before parsing, as
/// [`mrqp_urdf::load_file`] does), parsed with a fixed and a free-flyer root; the spec of a successful parse
/// must compile ([`mrqp_urdf::UrdfModel::spec`]'s promise) into a model whose sizes agree and whose numbers
/// are finite; writing the spec back and parsing it again gives the same model sizes.
pub fn urdf(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for root in [RootJoint::Fixed, RootJoint::FreeFlyer] {
        let parsed = match mrqp_urdf::parse_str(text, root) {
            Ok(m) => m,
            Err(e) => {
                note!("urdf ({root:?} root): refused: {e}");
                assert!(!e.to_string().is_empty(), "empty error message");
                continue;
            }
        };
        let model = match Model::compile(&parsed.spec) {
            Ok(m) => m,
            Err(e) => panic!("parse_str accepted a spec that does not compile: {e}"),
        };
        note!("urdf ({root:?} root): nq {}, nv {}, {} joints", model.nq, model.nv, model.njoints);
        assert_model(&model, &parsed.spec, root);
        match mrqp_urdf::write_urdf(&parsed.spec) {
            Ok(back) => match mrqp_urdf::parse_str(&back, root) {
                Ok(again) => {
                    let m2 = Model::compile(&again.spec).unwrap_or_else(|e| panic!("written URDF: {e}"));
                    assert_eq!(
                        (m2.nq, m2.nv, m2.njoints, m2.frames.len()),
                        (model.nq, model.nv, model.njoints, model.frames.len()),
                        "parse -> write -> parse changed the model's sizes"
                    );
                    assert_eq!(m2.names, model.names, "parse -> write -> parse changed the joint order");
                }
                Err(e) => panic!("the written URDF of a parsed one does not parse: {e}\n{back}"),
            },
            Err(e) => panic!("a parsed spec cannot be written: {e}"),
        }
    }
}

fn assert_model(m: &Model, spec: &mrqp_dynamics::ModelSpec, root: RootJoint) {
    let nj = m.njoints;
    for (what, len) in [
        ("names", m.names.len()),
        ("joints", m.joints.len()),
        ("parents", m.parents.len()),
        ("joint placements", m.joint_placements.len()),
        ("inertias", m.inertias.len()),
        ("idx_q", m.idx_q.len()),
        ("idx_v", m.idx_v.len()),
        ("nqs", m.nqs.len()),
        ("nvs", m.nvs.len()),
        ("subtree_len", m.subtree_len.len()),
        ("subtree_nv", m.subtree_nv.len()),
    ] {
        assert_eq!(len, nj, "model: {what} vs {nj} joints");
    }
    let moving = spec
        .joints
        .iter()
        .filter(|j| !matches!(j.kind, mrqp_dynamics::JointKind::Fixed))
        .count();
    let free = usize::from(root == RootJoint::FreeFlyer);
    assert_eq!(nj, 1 + free + moving, "model: joints vs the spec's moving joints");
    assert_eq!(m.nqs.iter().sum::<usize>(), m.nq, "model: nq");
    assert_eq!(m.nvs.iter().sum::<usize>(), m.nv, "model: nv");
    for i in 1..nj {
        assert!(m.parents[i] < i, "model: joint {i}'s parent {} is not before it", m.parents[i]);
        assert!(m.idx_q[i] + m.nqs[i] <= m.nq && m.idx_v[i] + m.nvs[i] <= m.nv, "model: joint {i} indices");
        assert!(i + m.subtree_len[i] <= nj, "model: joint {i} subtree");
    }
    assert!(m.joint_placements.iter().all(|p| p.is_finite()), "model: non-finite placement");
    assert!(m.inertias.iter().all(|p| p.is_finite()), "model: non-finite inertia");
    assert_eq!(m.lower_position_limit.len(), m.nq, "model: lower limits");
    assert_eq!(m.upper_position_limit.len(), m.nq, "model: upper limits");
    assert_eq!(m.velocity_limit.len(), m.nv, "model: velocity limits");
    assert_eq!(m.effort_limit.len(), m.nv, "model: effort limits");
    for (k, (lo, hi)) in m.lower_position_limit.iter().zip(&m.upper_position_limit).enumerate() {
        assert!(lo <= hi, "model: q[{k}] limits [{lo}, {hi}]");
    }
    // Before URDF 1.2 a negative effort or velocity is accepted (as urdfdom does): only NaN is wrong.
    for x in m.velocity_limit.iter().chain(&m.effort_limit) {
        assert!(!x.is_nan(), "model: velocity or effort limit {x}");
    }
    assert!(m.gravity.is_finite(), "model: gravity");
    assert_eq!(m.dof_parent.len(), m.nv, "model: dof_parent");
    assert_eq!(m.dof_joint.len(), m.nv, "model: dof_joint");
}

/// MVN network stream: the bytes as one UDP datagram, decoded by [`mrqp_mocap::stream::parse_datagram`]
/// twice (it is pure: the same result both times). A quaternion pose has the header's item count of items
/// with ids in range and not repeated, finite positions within the bound and unit quaternions, and maps onto
/// an MVN frame ([`mrqp_mocap::stream::items_to_frame`]) with one bit per body item; a scaling message yields
/// the segments and points it counts; meta data yields its tags.
pub fn stream(data: &[u8]) {
    use mrqp_mocap::stream::{
        BODY_SEGMENTS, MAX_POSITION_M, Message, PoseItems, QUATERNION_NORM_TOLERANCE, items_to_frame,
        parse_datagram,
    };
    let mut items = PoseItems::new();
    let mut again = PoseItems::new();
    let first = parse_datagram(data, &mut items);
    let second = parse_datagram(data, &mut again);
    assert_eq!(first, second, "two decodings of one datagram differ");
    assert_eq!(items.as_slice(), again.as_slice(), "two decodings give different items");
    let msg = match first {
        Ok(m) => m,
        Err(e) => {
            note!("stream: refused ({:?}): {e}", e.reason());
            assert!(!e.to_string().is_empty(), "empty error message");
            assert!(items.as_slice().is_empty(), "a refused datagram left items");
            return;
        }
    };
    match msg {
        Message::Pose(h) => {
            let it = items.as_slice();
            note!("stream: pose, {} items", it.len());
            assert_eq!(it.len(), usize::from(h.item_count), "items vs the header's count");
            let max_id = i64::from(h.body_segments) + i64::from(h.props) + i64::from(h.finger_segments);
            let mut seen = std::collections::BTreeSet::new();
            for p in it {
                let id = i64::from(p.segment_id);
                assert!((1..=max_id).contains(&id), "segment id {id} outside 1..={max_id}");
                assert!(seen.insert(id), "segment id {id} repeated");
                assert!(
                    p.position.iter().all(|x| x.is_finite() && x.abs() <= MAX_POSITION_M),
                    "position {:?}",
                    p.position
                );
                let n = p.orientation.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>().sqrt();
                assert!(
                    (n - 1.0).abs() <= f64::from(QUATERNION_NORM_TOLERANCE) * 1.0001,
                    "quaternion {:?} has norm {n}",
                    p.orientation
                );
            }
            let mut frame = Frame::new(mrqp_mocap::FrameKind::Normal, BODY_SEGMENTS);
            let mask = items_to_frame(it, &mut frame);
            let body = it.iter().filter(|p| (1..=BODY_SEGMENTS as i32).contains(&p.segment_id)).count();
            assert_eq!(mask.count_ones() as usize, body, "frame mask vs body items");
            assert!(frame.position.iter().all(|v| v.is_finite()), "frame positions");
        }
        Message::Scaling(_, s) => {
            note!("stream: scaling, {} segments, {} points", s.segment_count(), s.point_count());
            assert_eq!(s.segments().count(), s.segment_count(), "scaling segments vs count");
            assert_eq!(s.points().count(), s.point_count(), "scaling points vs count");
            for (_, p) in s.segments() {
                assert!(p.iter().all(|x| x.is_finite()), "segment origin {p:?}");
            }
            for p in s.points() {
                assert!(p.position.iter().all(|x| x.is_finite()), "point {:?}", p.position);
            }
        }
        Message::MetaData(_, m) => {
            note!("stream: meta data, {} tags", m.tags().count());
            for (t, v) in m.tags() {
                assert!(!t.contains('\n') && !v.contains('\n'), "tag line `{t}:{v}`");
            }
        }
        Message::Other(h) => note!("stream: message type {}", h.message_type),
    }
}

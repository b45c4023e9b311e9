//! The live input's costs per pose (group `live`, `cargo xtask bench --filter live`): decoding one MVN
//! quaternion-pose datagram (23 segments, 760 bytes, MV0305P §2.5.3), the receiver handling it (decode and
//! assembly, a new sample counter every pose), and one datagram sent over loopback UDP and received by a
//! non-blocking [`Receiver`] (send, the kernel's loopback, recv, decode, assembly). The datagram-in to
//! command-out latency of a live run is `mrqp-scenario`'s `live/datagram_to_command` bench.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::Criterion;
use mrqp_mocap::stream::{
    BODY_SEGMENTS, Character, PoseEncoder, PoseItem, PoseItems, Receiver, ReceiverOptions, frame_to_items,
    parse_datagram, subject_segment_map,
};
use mrqp_mocap::testing::{SyntheticOptions, synthetic_clip};
use std::hint::black_box;
use std::net::UdpSocket;
use std::time::{Duration, Instant};

/// Byte offset of the sample counter in the header (§2.4.1.2: after the 6-byte id string).
const SAMPLE_COUNTER_AT: usize = 6;

/// One pose of a synthetic MVN take as a single datagram (23 items).
fn pose_datagram() -> Vec<u8> {
    let clip = synthetic_clip(&SyntheticOptions::default()).unwrap();
    let map = subject_segment_map(clip.subject()).unwrap();
    let mut items = [PoseItem::default(); BODY_SEGMENTS];
    frame_to_items(&clip.frames[0], &map, &mut items).unwrap();
    let mut enc = PoseEncoder::new(BODY_SEGMENTS, Character::default());
    enc.datagram(0, 0, &items, 0).unwrap().to_vec()
}

/// Sets the datagram's sample counter (big-endian, §2.4.1.2).
fn set_counter(d: &mut [u8], n: u32) {
    d[SAMPLE_COUNTER_AT..SAMPLE_COUNTER_AT + 4].copy_from_slice(&n.to_be_bytes());
}

fn main() {
    let quick = std::env::var("MRQP_BENCH_QUICK").is_ok_and(|v| v == "1");
    let mut c = Criterion::default().configure_from_args();
    let mut g = c.benchmark_group("live");
    g.warm_up_time(Duration::from_millis(if quick { 100 } else { 1000 }));
    g.measurement_time(Duration::from_secs(if quick { 1 } else { 5 }));
    let datagram = pose_datagram();
    assert_eq!(datagram.len(), 24 + 23 * 32);

    let mut items = PoseItems::new();
    g.bench_function("decode_pose_datagram", |b| {
        b.iter(|| black_box(parse_datagram(black_box(&datagram), &mut items).unwrap()));
    });

    let mut receiver = Receiver::detached(ReceiverOptions::default());
    let mut d = datagram.clone();
    let mut n = 0u32;
    g.bench_function("receiver_handle_pose", |b| {
        b.iter(|| {
            n = n.wrapping_add(1);
            set_counter(&mut d, n);
            assert!(receiver.handle(black_box(&d), Instant::now()));
        });
    });

    let mut receiver = Receiver::bind("127.0.0.1:0", ReceiverOptions::default()).unwrap();
    let to = receiver.local_addr().unwrap();
    let sender = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut n = 0u32;
    g.bench_function("loopback_send_to_pose", |b| {
        b.iter(|| {
            n = n.wrapping_add(1);
            set_counter(&mut d, n);
            sender.send_to(&d, to).unwrap();
            // Non-blocking: poll until the kernel hands the datagram over (loopback delivers it at once).
            while receiver.poll().unwrap() == 0 {
                std::hint::spin_loop();
            }
        });
    });
    g.finish();
    c.final_summary();
}

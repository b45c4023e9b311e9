#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions
//! The stream receiver allocates nothing in steady state: decoding, reassembly, duplicates, late and
//! garbage datagrams included.

use std::time::Instant;

use mrqp_mocap::stream::{Character, PoseEncoder, PoseItem, Receiver, ReceiverOptions};

#[global_allocator]
static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;

fn pose(k: u32) -> Vec<PoseItem> {
    (1..=23)
        .map(|id| PoseItem {
            segment_id: id,
            position: [(k % 100) as f32 * 0.01, id as f32 * 0.05, 1.0],
            orientation: [1.0, 0.0, 0.0, 0.0],
        })
        .collect()
}

#[test]
fn receiving_allocates_nothing_per_datagram() {
    let mut enc = PoseEncoder::new(8, Character::default());
    let poses: Vec<Vec<Vec<u8>>> = (0..400u32)
        .map(|k| {
            let items = pose(k);
            (0..enc.datagrams(23))
                .map(|d| enc.datagram(k, k * 16, &items, d).unwrap().to_vec())
                .collect()
        })
        .collect();
    let garbage = b"MXTP02 not really a pose datagram".to_vec();
    let mut r = Receiver::detached(ReceiverOptions::default());
    let now = Instant::now();
    // Warm up: the first pose.
    for d in &poses[0] {
        r.handle(d, now);
    }
    let ((), allocations) = mrqp_test_support::alloc::count(|| {
        for (k, p) in poses.iter().enumerate().skip(1) {
            if k % 10 == 3 {
                continue; // lost
            }
            for (i, d) in p.iter().enumerate().rev() {
                r.handle(d, now);
                if i == 1 {
                    r.handle(d, now); // duplicate
                }
            }
            r.handle(&garbage, now);
            r.handle(&poses[k - 1][0], now); // late
        }
    });
    let s = *r.stats();
    assert_eq!(allocations, 0, "{s:?}");
    assert!(
        s.poses > 300 && s.lost > 30 && s.duplicates > 300 && s.late > 300 && s.rejected_total() > 300,
        "{s:?}"
    );
}

//! Streaming retargeting holds a bounded window: the peak of live heap bytes while resampling does not grow
//! with the number of frames (the counting allocator of mrqp-test-support measures it).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use mrqp_human::{Sex, build_human};
use mrqp_mocap::retarget::{OutputRate, RetargetOptions, Retargeter, Sample, params_for_subject};
use mrqp_mocap::testing::{SyntheticOptions, synthetic_clip};
use mrqp_mocap::{Frame, MocapError};
use mrqp_test_support::alloc;

#[global_allocator]
static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;

/// Resamples `n` frames (one second of a 240 Hz take, cycled with increasing index) to 1 kHz; returns
/// (samples, peak live heap growth once streaming has started).
fn stream(n: usize) -> (usize, usize) {
    // The allocator counts this thread's allocations only: streams of parallel tests do not mix.
    let clip = synthetic_clip(&SyntheticOptions {
        frames: 240,
        frame_rate: 240.0,
        ..Default::default()
    })
    .unwrap();
    let human = build_human(&params_for_subject(clip.subject(), None, 70.0, Sex::Male).unwrap()).unwrap();
    let rt = Retargeter::new(&human, clip.subject(), RetargetOptions::default()).unwrap();
    let frames = (0..n).map(|i| -> Result<Frame, MocapError> {
        let mut f = clip.frames[i % 240].clone();
        f.index = Some(i as i64);
        Ok(f)
    });
    let mut stream = rt.stream(frames, OutputRate::Hz(1000.0)).unwrap();
    let mut s = Sample::new();
    let mut count = 0;
    for _ in 0..50 {
        assert!(stream.next_into(&mut s).unwrap());
        count += 1;
    }
    alloc::start();
    while stream.next_into(&mut s).unwrap() {
        count += 1;
    }
    let peak = alloc::stop_usage().peak_bytes;
    assert_eq!(stream.stats().frames, n);
    (count, peak)
}

#[test]
fn streaming_retargeting_memory_is_bounded() {
    let (small, peak_small) = stream(2_000);
    let (big, peak_big) = stream(20_000);
    let samples = |n: usize| ((n - 1) as f64 / 240.0 * 1000.0 + 1e-9).floor() as usize + 1;
    assert_eq!((small, big), (samples(2_000), samples(20_000)));
    eprintln!("peak heap growth: {peak_small} B (2000 frames), {peak_big} B (20000 frames)");
    // One frame in flight and the knot window: a few kilobytes.
    assert!(peak_small < 16 * 1024, "peak growth {peak_small} B");
    assert!(
        peak_big <= peak_small + 256,
        "peak growth {peak_big} B for 20000 frames vs {peak_small} B for 2000"
    );
}

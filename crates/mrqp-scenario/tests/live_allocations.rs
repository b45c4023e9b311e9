#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions
//! The live loop allocates nothing per tick: a 1 kHz live run over loopback (10 % loss, garbage, duplicates,
//! reordering) with its CSV log, counted by mrqp-test-support's counting allocator on the run's thread
//! from tick to tick ([`mrqp_scenario::run::TickObserver`]: between two calls lies one whole tick: the wait,
//! the socket read, the reference, the controller step, the integration, the metrics and the log row).
//! Counted: every tick from t = 1 s to the last tick. Not counted: the set-up before the first tick, the
//! first second (faer's thread-local buffers and the log's row buffer grow once there) and what the run
//! does after its loop (statistics, summary, plot). The player runs on its own thread and is not counted.
//!
//! Negative control: the same run with one allocation made inside one tick (by the observer) must be seen
//! as exactly one tick with one allocation.
//!
//! A single test in this binary (the allocator is global); about 7 s of wall time.

use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use mrqp_mocap::stream::{Faults, PlayOptions, play};
use mrqp_scenario::run::{LiveOptions, REACH_S, RunOptions, TickInfo, TickObserver, run_live_scenario};

#[global_allocator]
static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;

mod paper;

fn options(seconds: f64) -> RunOptions {
    RunOptions {
        rate_hz: 1000.0,
        ..paper::options("jvrc1", "balance-assist", seconds)
    }
}

/// Per-tick allocation counts of a live run: counted ticks, ticks that allocated, allocations, the first
/// tick (run time, ms) that allocated.
#[derive(Debug, Default)]
struct Counts {
    ticks: AtomicU64,
    allocating_ticks: AtomicU64,
    allocations: AtomicUsize,
    first_allocating_ms: AtomicU64,
}

/// A live run of `motion_s` at 1 kHz over loopback with faults; `allocate_at_s`: the observer allocates
/// once inside the tick of that time (the negative control).
fn counted_live_run(motion_s: f64, allocate_at_s: Option<f64>) -> (Arc<Counts>, PathBuf) {
    let addr: SocketAddr = UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
    let clip = mrqp_mocap::mvnx::read_clip(
        mrqp_test_support::workspace_root().join("fixtures/mocap/balance-assist.mvnx"),
    )
    .unwrap();
    let play_opts = PlayOptions {
        lead_in_s: REACH_S,
        duration_s: Some(motion_s + 1.0),
        faults: Faults {
            loss: 0.1,
            garbage: 0.2,
            duplicate: 0.05,
            reorder: 0.05,
            seed: 11,
            ..Faults::default()
        },
        ..PlayOptions::default()
    };
    let sender = std::thread::spawn(move || play(&clip, addr, &play_opts, None).unwrap());
    let counts = Arc::new(Counts {
        first_allocating_ms: AtomicU64::new(u64::MAX),
        ..Counts::default()
    });
    let seen = counts.clone();
    let counting = std::sync::atomic::AtomicBool::new(false);
    let mut live = LiveOptions::new(addr);
    live.on_tick = Some(TickObserver(Arc::new(move |tick: &TickInfo| {
        let t = tick.t;
        if t < 1.0 {
            return;
        }
        if counting.swap(true, Ordering::Relaxed) {
            // The tick that just ended.
            let n = mrqp_test_support::alloc::stop();
            seen.ticks.fetch_add(1, Ordering::Relaxed);
            if n > 0 {
                seen.allocating_ticks.fetch_add(1, Ordering::Relaxed);
                seen.allocations.fetch_add(n, Ordering::Relaxed);
                seen.first_allocating_ms
                    .fetch_min((t * 1e3).round() as u64, Ordering::Relaxed);
            }
        }
        mrqp_test_support::alloc::start();
        if allocate_at_s.is_some_and(|at| (t - at).abs() < 0.5e-3) {
            std::hint::black_box(Box::new(t));
        }
    })));
    let dir = tempfile::tempdir().unwrap();
    let out = run_live_scenario(&options(motion_s), &live, dir.path()).unwrap();
    mrqp_test_support::alloc::stop();
    sender.join().unwrap();
    let l = out.summary.live.as_ref().unwrap();
    println!("live: {l:?}");
    assert_eq!(l.safe_stop_s, None, "{:?}", l.safe_stop_reason);
    assert!(
        l.lost > 0 && !l.rejected.is_empty(),
        "the faults were injected: {l:?}"
    );
    assert!(out.runs[0].stopped.is_none(), "{:?}", out.runs[0].stopped);
    let log = dir.path().join("log.csv");
    assert!(std::fs::metadata(&log).unwrap().len() > 0);
    (counts, log)
}

#[test]
fn the_live_loop_allocates_nothing_per_tick() {
    let motion_s = 3.0;
    let (counts, _) = counted_live_run(motion_s, None);
    println!("{counts:?}");
    let ticks = counts.ticks.load(Ordering::Relaxed);
    // From t = 1 s to the end: (REACH_S + motion_s - 1) s at 1 kHz.
    assert!(
        ticks as f64 >= (REACH_S + motion_s - 1.0) * 1e3 - 2.0,
        "{ticks} ticks counted"
    );
    assert_eq!(
        counts.allocations.load(Ordering::Relaxed),
        0,
        "allocations in the live loop after 1 s: {counts:?} (first at t = {} ms)",
        counts.first_allocating_ms.load(Ordering::Relaxed)
    );

    // Negative control: one allocation in the tick at t = 2 s is seen, in that tick only.
    let (counts, _) = counted_live_run(1.0, Some(2.0));
    println!("negative control: {counts:?}");
    assert_eq!(counts.allocating_ticks.load(Ordering::Relaxed), 1);
    assert_eq!(counts.allocations.load(Ordering::Relaxed), 1);
    assert_eq!(counts.first_allocating_ms.load(Ordering::Relaxed), 2001);
}

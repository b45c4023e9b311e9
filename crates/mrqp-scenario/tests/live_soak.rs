#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions
//! The live soak (ignored: it takes its length in wall time, 10 min by default, and about one core):
//!
//! ```sh
//! cargo test --release -p mrqp-scenario --test live_soak -- --ignored --nocapture
//! MRQP_SOAK_S=60 cargo test --release -p mrqp-scenario --test live_soak -- --ignored --nocapture  # 1 min
//! ```
//!
//! balance-assist at 1 kHz, live over loopback: the take played back and forth (`--loop`) with 10 % loss,
//! 200 ms silences every 2 s on average, 10 % garbage datagrams, 2 % duplicates and 2 % reordering (the
//! player's faults, seeded). Asserted:
//! - no panic and no safe stop (every silence is shorter than the 0.5 s hold);
//! - no NaN: every tick's record is finite, and so are the summary's figures and its live block;
//! - no allocation per tick from t = 1 s to the end (the counting allocator on the run's thread, tick to tick
//!   through [`TickObserver`], as in `tests/live_allocations.rs`; the CSV log is off: 10 minutes of it are
//!   gigabytes, and its row writing is counted there);
//! - bounded memory: RSS (`VmRSS` of `/proc/self/status`, sampled by a monitor thread at the start and the
//!   end of every minute) never exceeds its value at the first tick by more than the run's own per-tick
//!   records (`size_of::<Tick>()` bytes per tick, preallocated for the whole run and committed page by page
//!   as they are written, plus 8 bytes per latency sample) and 16 MiB;
//! - the robot balanced throughout: its CoM margin in its support polygon > 0 at every tick.
//!
//! Printed: latency (datagram in to command out) median, p99 and max, the receiver's counts, deadline
//! misses, RSS per minute, allocations.

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use mrqp_mocap::stream::{Faults, PlayOptions, play};
use mrqp_scenario::run::{LiveOptions, REACH_S, RunOptions, Tick, TickInfo, TickObserver, run_live_scenario};

#[global_allocator]
static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;

/// `VmRSS` of this process (bytes).
fn rss_bytes() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmRSS:")).unwrap();
    let kb: u64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
    kb * 1024
}

#[test]
#[ignore = "10 minutes of wall time; run with --ignored (see the file's docs)"]
fn ten_minutes_live_at_1khz_with_faults() {
    let motion_s: f64 = std::env::var("MRQP_SOAK_S")
        .ok()
        .map_or(600.0, |s| s.parse().expect("MRQP_SOAK_S: seconds of motion"));
    let root = mrqp_test_support::workspace_root();
    let take = root.join("fixtures/mocap/balance-assist.mvnx");
    let opts = RunOptions {
        rate_hz: 1000.0,
        height_m: Some(1.75),
        max_motion_s: Some(motion_s),
        ..RunOptions::new(
            "balance-assist",
            mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}")),
            take.clone(),
        )
    };
    let addr: SocketAddr = UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
    let clip = mrqp_mocap::mvnx::read_clip(&take).unwrap();
    let play_opts = PlayOptions {
        lead_in_s: REACH_S,
        // Until the run is over, however far behind real time a loaded machine makes it.
        duration_s: None,
        loops: true,
        faults: Faults {
            loss: 0.1,
            burst_every_s: 2.0,
            burst_s: 0.2,
            garbage: 0.1,
            duplicate: 0.02,
            reorder: 0.02,
            seed: 2026,
        },
        ..PlayOptions::default()
    };
    let stop_player = Arc::new(AtomicBool::new(false));
    let sender = {
        let stop = stop_player.clone();
        std::thread::spawn(move || play(&clip, addr, &play_opts, Some(stop)).unwrap())
    };

    // The run's thread: per-tick allocations from t = 1 s; the latest tick's time for the monitor.
    let now_t = Arc::new(AtomicU64::new(f64::NAN.to_bits()));
    let allocations = Arc::new(AtomicUsize::new(0));
    let allocating_ticks = Arc::new(AtomicU64::new(0));
    let counted_ticks = Arc::new(AtomicU64::new(0));
    let (t_seen, a_seen, at_seen, ct_seen) = (
        now_t.clone(),
        allocations.clone(),
        allocating_ticks.clone(),
        counted_ticks.clone(),
    );
    let counting = AtomicBool::new(false);
    let mut live = LiveOptions::new(addr);
    live.log = false;
    live.on_tick = Some(TickObserver(Arc::new(move |tick: &TickInfo| {
        let t = tick.t;
        t_seen.store(t.to_bits(), Ordering::Relaxed);
        if t < 1.0 {
            return;
        }
        if counting.swap(true, Ordering::Relaxed) {
            let n = mrqp_test_support::alloc::stop();
            ct_seen.fetch_add(1, Ordering::Relaxed);
            if n > 0 {
                a_seen.fetch_add(n, Ordering::Relaxed);
                at_seen.fetch_add(1, Ordering::Relaxed);
            }
        }
        mrqp_test_support::alloc::start();
    })));

    // The monitor: RSS at the first tick, then at every minute's end (= the next minute's start).
    let done = Arc::new(AtomicBool::new(false));
    let monitor = {
        let (done, now_t) = (done.clone(), now_t.clone());
        std::thread::spawn(move || {
            let mut samples: Vec<(f64, u64, String)> = Vec::new();
            let load = || {
                std::fs::read_to_string("/proc/loadavg")
                    .unwrap_or_default()
                    .split_whitespace()
                    .take(3)
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            while f64::from_bits(now_t.load(Ordering::Relaxed)).is_nan() {
                std::thread::sleep(Duration::from_millis(1));
            }
            let start = Instant::now();
            samples.push((f64::from_bits(now_t.load(Ordering::Relaxed)), rss_bytes(), load()));
            let mut minute = 1;
            while !done.load(Ordering::Relaxed) {
                if start.elapsed() >= Duration::from_secs(60 * minute) {
                    samples.push((f64::from_bits(now_t.load(Ordering::Relaxed)), rss_bytes(), load()));
                    minute += 1;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            samples.push((f64::from_bits(now_t.load(Ordering::Relaxed)), rss_bytes(), load()));
            samples
        })
    };

    let dir = tempfile::tempdir().unwrap();
    let wall = Instant::now();
    let out = run_live_scenario(&opts, &live, dir.path()).unwrap();
    mrqp_test_support::alloc::stop();
    let wall_s = wall.elapsed().as_secs_f64();
    done.store(true, Ordering::Relaxed);
    stop_player.store(true, Ordering::Relaxed);
    let rss = monitor.join().unwrap();
    let sent = sender.join().unwrap();

    let s = &out.summary;
    let run = &out.runs[0];
    let l = s.live.as_ref().unwrap();
    println!("wall {wall_s:.1} s, {} ticks; player {sent:?}", run.ticks.len());
    println!(
        "latency median {:.0} us, p99 {:.0} us, max {:.0} us over {} poses",
        l.latency_us.median, l.latency_us.p99, l.latency_us.max, l.latency_samples
    );
    println!(
        "receiver: {} datagrams, {} poses, {} lost, {} incomplete, {} late, {} duplicates, rejected {:?}",
        l.datagrams, l.poses, l.lost, l.incomplete, l.late, l.duplicates, l.rejected
    );
    println!(
        "ticks held {}, extrapolated {}, behind the buffer {}; deadline misses {}, worst lateness {:.0} us",
        l.ticks_held,
        l.ticks_extrapolated,
        l.ticks_behind_buffer,
        l.deadline_misses,
        l.worst_tick_lateness_us
    );
    println!(
        "step time median {:.0} us, p99 {:.0} us, max {:.0} us; robot CoM margin min {:.4} m; human CoM margin \
         min {:.4} m; hand error max {:.4} m",
        s.step_time_us.median,
        s.step_time_us.p99,
        s.step_time_us.max,
        s.robot_com_margin_m.min,
        s.human_com_margin_m.min,
        s.human_tracking_error_m.hands_max
    );
    let per_tick = std::mem::size_of::<Tick>() as u64 + 8;
    let base = rss[0].1;
    let mut worst_excess: i64 = i64::MIN;
    for (t, b, load) in &rss {
        let ticks = if t.is_finite() { (t * 1e3) as u64 } else { 0 };
        let excess = *b as i64 - base as i64 - (per_tick * ticks) as i64;
        worst_excess = worst_excess.max(excess);
        println!(
            "RSS at t = {t:7.1} s: {:7.1} MiB (records {:6.1} MiB, other growth {:+6.1} MiB); load average {load}",
            *b as f64 / 1048576.0,
            (per_tick * ticks) as f64 / 1048576.0,
            excess as f64 / 1048576.0
        );
    }
    let allocations = allocations.load(Ordering::Relaxed);
    let counted = counted_ticks.load(Ordering::Relaxed);
    println!(
        "allocations from t = 1 s: {allocations} in {} of {counted} ticks",
        allocating_ticks.load(Ordering::Relaxed)
    );

    assert!(run.stopped.is_none(), "{:?}", run.stopped);
    assert_eq!(l.safe_stop_s, None, "{:?}", l.safe_stop_reason);
    assert!(
        l.lost > 0 && l.duplicates > 0 && !l.rejected.is_empty(),
        "faults injected: {l:?}"
    );
    let expected = ((REACH_S + motion_s) * 1e3).floor() as usize;
    assert!(
        run.ticks.len() > expected,
        "{} ticks, want {expected}",
        run.ticks.len()
    );
    assert!(
        counted as f64 >= (REACH_S + motion_s - 1.0) * 1e3 - 2.0,
        "{counted} ticks counted"
    );
    assert_eq!(allocations, 0, "allocations per tick in the live loop");
    for r in &run.ticks {
        let values = [
            r.t,
            r.step_us,
            r.hand_error,
            r.com_error,
            r.robot_margin,
            r.human_margin,
            r.pull_force,
            r.right_hand_fx,
            r.mirror_error,
            r.robot_human_distance,
        ];
        let all = values
            .iter()
            .chain(&r.robot_com)
            .chain(&r.human_com)
            .chain(&r.pole);
        assert!(
            all.clone().all(|x| x.is_finite()),
            "a non-finite value at t = {}: {r:?}",
            r.t
        );
        assert!(
            r.robot_margin > 0.0,
            "robot CoM margin {} m at t = {}",
            r.robot_margin,
            r.t
        );
        assert!(!r.failed, "a failed solve at t = {}", r.t);
    }
    let figures = [
        s.step_time_us.median,
        s.step_time_us.p99,
        s.step_time_us.max,
        s.robot_com_margin_m.min,
        s.human_com_margin_m.min,
        s.human_tracking_error_m.hands_max,
        s.human_tracking_error_m.com_max,
        s.robot_pull_force_n.max,
        s.robot_mirror_error_m.max,
        l.latency_us.median,
        l.latency_us.p99,
        l.latency_us.max,
        l.worst_tick_lateness_us,
    ];
    assert!(figures.iter().all(|x| x.is_finite()), "{figures:?}");
    assert!(
        worst_excess <= 16 * 1024 * 1024,
        "RSS grew {:.1} MiB beyond the run's records",
        worst_excess as f64 / 1048576.0
    );
}

#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions
//! Live runs over loopback UDP: a fixture streamed as MVN's real-time protocol drives the scenario like the
//! file does; faults are survived or end in the safe stop with the robot balanced; a broken stream mapping is
//! caught by the same comparison (negative control).
//!
//! Each live run takes its length in wall time (about 4.5 s here).

use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;

use mrqp_mocap::stream::{Faults, PlayOptions, play};
use mrqp_scenario::report::Summary;
use mrqp_scenario::run::{LiveOptions, REACH_S, RunOptions, TickLimit, run_live_scenario, run_scenario};

const MOTION_S: f64 = 3.0;

/// The live runs are paced by the wall clock: one at a time.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn fixture() -> PathBuf {
    mrqp_test_support::workspace_root().join("fixtures/mocap/balance-assist.mvnx")
}

mod paper;

fn options(seconds: f64) -> RunOptions {
    RunOptions {
        rate_hz: 1000.0,
        // Compared with the file run's failures: no paced tick limit, whose fallbacks on ticks preempted past
        // two periods would depend on the machine's load (tests/tick_limit.rs tests the limit).
        tick_limit: TickLimit::Off,
        ..paper::options("jvrc1", "balance-assist", seconds)
    }
}

/// A free loopback port (bound, read, released).
fn free_port() -> SocketAddr {
    UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap()
}

/// Streams `clip` to a live run of `seconds` of motion and returns its summary.
fn live_run(clip: mrqp_mocap::Clip, play_opts: PlayOptions, seconds: f64, hold_s: f64) -> Summary {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let addr = free_port();
    let sender = std::thread::spawn(move || play(&clip, addr, &play_opts, None).unwrap());
    let dir = tempfile::tempdir().unwrap();
    let mut live = LiveOptions::new(addr);
    live.hold_s = hold_s;
    let out = run_live_scenario(&options(seconds), &live, dir.path()).unwrap();
    let sent = sender.join().unwrap();
    println!("sent {sent:?}");
    let log = std::fs::read_to_string(dir.path().join("log.csv")).unwrap();
    assert!(log.lines().next().unwrap().ends_with(",reference"));
    assert!(
        dir.path().join("replay.html").is_file(),
        "no replay: {:?}",
        out.summary.notes
    );
    println!("{}", out.summary.to_json().unwrap());
    out.summary
}

fn streamed(faults: Faults) -> PlayOptions {
    PlayOptions {
        lead_in_s: REACH_S,
        duration_s: Some(MOTION_S + 0.5),
        faults,
        ..PlayOptions::default()
    }
}

/// The summary figures a live run must reproduce, with their tolerances: `(name, file, live, tolerance)`.
fn compare(file: &Summary, live: &Summary) -> Result<(), String> {
    let rows = [
        (
            "hand error max (m)",
            file.human_tracking_error_m.hands_max,
            live.human_tracking_error_m.hands_max,
            0.01,
        ),
        (
            "CoM error max (m)",
            file.human_tracking_error_m.com_max,
            live.human_tracking_error_m.com_max,
            0.01,
        ),
        (
            "robot CoM margin min (m)",
            file.robot_com_margin_m.min,
            live.robot_com_margin_m.min,
            0.005,
        ),
        (
            "human CoM margin min (m)",
            file.human_com_margin_m.min,
            live.human_com_margin_m.min,
            0.01,
        ),
        (
            "robot CoM backward shift (m)",
            file.robot_com_backward_shift_m,
            live.robot_com_backward_shift_m,
            0.005,
        ),
        (
            "pole lateral travel (m)",
            file.pole_lateral_travel_m,
            live.pole_lateral_travel_m,
            0.01,
        ),
        (
            "robot mirror error max (m)",
            file.robot_mirror_error_m.max,
            live.robot_mirror_error_m.max,
            0.01,
        ),
        (
            "robot pull max (N)",
            file.robot_pull_force_n.max,
            live.robot_pull_force_n.max,
            10.0,
        ),
    ];
    let mut bad = Vec::new();
    for (name, f, l, tol) in rows {
        println!(
            "{name:32} file {f:10.5}  live {l:10.5}  |diff| {:9.5}  tolerance {tol}",
            (f - l).abs()
        );
        let within = (f - l).abs() <= tol; // false for NaN
        if !within {
            bad.push(format!("{name}: file {f}, live {l}"));
        }
    }
    if live.qp_failures != file.qp_failures {
        bad.push(format!(
            "QP failures: file {}, live {}",
            file.qp_failures, live.qp_failures
        ));
    }
    if bad.is_empty() {
        Ok(())
    } else {
        Err(bad.join("; "))
    }
}

fn file_summary() -> Summary {
    let dir = tempfile::tempdir().unwrap();
    run_scenario(&options(MOTION_S), dir.path()).unwrap().summary
}

#[test]
fn loopback_live_run_matches_the_file_run_and_a_wrong_mapping_does_not() {
    let file = file_summary();
    let clip = mrqp_mocap::mvnx::read_clip(fixture()).unwrap();
    let live = live_run(clip.clone(), streamed(Faults::default()), MOTION_S, 0.5);
    let l = live.live.as_ref().unwrap();
    assert_eq!(l.safe_stop_s, None);
    assert!(l.poses > 200 && l.lost == 0 && l.rejected.is_empty(), "{l:?}");
    assert!(l.latency_us.median.is_finite());
    compare(&file, &live).unwrap();

    // Negative control: the sender maps the hands' and forearms' segments left for right.
    let mut swapped = clip;
    for (a, b) in [("RightHand", "LeftHand"), ("RightForeArm", "LeftForeArm")] {
        let (ia, ib) = (
            swapped.subject().segment_index(a).unwrap(),
            swapped.subject().segment_index(b).unwrap(),
        );
        swapped.header.subject.segments[ia].label = b.to_string();
        swapped.header.subject.segments[ib].label = a.to_string();
    }
    let wrong = live_run(swapped, streamed(Faults::default()), MOTION_S, 0.5);
    let err = compare(&file, &wrong).expect_err("a left-right swap of the hands must change the figures");
    println!("negative control caught: {err}");
}

#[test]
fn faults_are_counted_and_a_long_silence_makes_the_safe_stop_with_the_robot_balanced() {
    let clip = mrqp_mocap::mvnx::read_clip(fixture()).unwrap();
    // Loss, duplicates, reordering, garbage and 200 ms silences below the 0.5 s hold: the run goes on.
    let faults = Faults {
        loss: 0.1,
        burst_every_s: 1.0,
        burst_s: 0.2,
        garbage: 0.2,
        duplicate: 0.05,
        reorder: 0.05,
        seed: 7,
    };
    let s = live_run(clip.clone(), streamed(faults), MOTION_S, 0.5);
    let l = s.live.as_ref().unwrap();
    assert_eq!(l.safe_stop_s, None, "{:?}", l.safe_stop_reason);
    assert!(l.lost > 0 && l.duplicates > 0 && !l.rejected.is_empty(), "{l:?}");
    // A run that keeps the pace holds the reference in the 200 ms silences; a run slower than real time
    // (a loaded machine) interpolates across them from its buffer.
    println!(
        "held ticks {}, worst lateness {} us",
        l.ticks_held, l.worst_tick_lateness_us
    );
    assert!(s.robot_com_margin_m.min > 0.0);
    assert!(s.notes.is_empty(), "{:?}", s.notes);

    // The stream ends 1 s into the motion: after the hold, the safe stop; the robot stays balanced.
    let short = PlayOptions {
        duration_s: Some(1.0),
        ..streamed(Faults::default())
    };
    let s = live_run(clip, short, MOTION_S, 0.3);
    let l = s.live.as_ref().unwrap();
    let at = l.safe_stop_s.expect("a safe stop");
    assert!((at - (REACH_S + 1.0 + 0.3)).abs() < 0.1, "safe stop at {at}");
    assert!(
        l.safe_stop_reason.as_ref().unwrap().contains("silence"),
        "{:?}",
        l.safe_stop_reason
    );
    assert!(s.robot_com_margin_m.min > 0.0);
    assert!(
        (s.duration_s - (at + 1.0)).abs() < 0.01,
        "the run ends 1 s after the stop: {}",
        s.duration_s
    );
    assert!(s.notes.iter().any(|n| n.contains("safe stop")));
}

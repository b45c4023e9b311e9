//! Datagram in to command out over loopback (`live/datagram_to_command`, `cargo xtask bench --filter live`):
//! a live balance-assist run at 1 kHz (kinematic integrator, no log) listens on a loopback port; each
//! iteration sends one MVN pose datagram (the fixture's take at its recorded speed, back and forth, its first
//! pose held through the reach; time code = wall time since the first pose) and ends when the run's [`TickObserver`] reports a tick that used that pose, its commands out (the
//! observer's own clock). So one iteration is: send, the kernel's loopback, the wait for the next tick, the
//! receive and decode, the retargeting, the reference, the controller step. Poses are sent one at a time, at
//! most 240 per second (MVN's highest streaming rate, the rate of its 240 Hz recordings); a pose is the take's
//! frame at the time it is sent, so the human moves as recorded. Besides criterion's mean, the median, p99 and max of
//! every measured pose are printed. The run starts when the bench is selected, holds the reach (1.5 s), and
//! ends with its safe stop when the bench stops sending. `MRQP_LIVE_RATE_HZ` sets another control rate (a
//! machine that cannot keep 1 kHz makes the run fall behind real time, and a pose waits for its time to come).
//! The figure printed on stderr is `rate_hz`, the per-pose median, p99 and max, and how far the run fell
//! behind real time at worst (its wall-clock time less its run time, over every tick after the first): on a
//! loaded machine the latency is mostly that lag. A pose waits as long as the run is alive (at most 120 s):
//! a run behind real time is a measurement, not a failure; a run that ended is one, with its error.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::Criterion;
use mrqp_mocap::stream::{
    BODY_SEGMENTS, Character, PoseEncoder, PoseItem, frame_to_items, subject_segment_map,
};
use mrqp_scenario::run::{LiveOptions, REACH_S, RunOptions, TickInfo, TickObserver, run_live_scenario};
use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The highest rate poses are sent at (Hz): MVN's highest streaming rate.
const MAX_POSE_RATE_HZ: f64 = 240.0;

/// The live run's control rate (Hz): 1000, or `MRQP_LIVE_RATE_HZ`.
fn rate_hz() -> f64 {
    std::env::var("MRQP_LIVE_RATE_HZ")
        .ok()
        .map_or(1000.0, |s| s.parse().expect("MRQP_LIVE_RATE_HZ: a rate in Hz"))
}

/// A live run listening on loopback, and the sender's state.
struct LiveBench {
    socket: UdpSocket,
    to: SocketAddr,
    frames: Vec<[PoseItem; BODY_SEGMENTS]>,
    /// The frames' times from the take's first (s).
    times_s: Vec<f64>,
    /// When the motion started (the first measured pose): the take's time counts from here.
    motion_start: Option<Instant>,
    encoder: PoseEncoder,
    base: Instant,
    /// Ticks' reports: run time (µs), poses used, when (ns since `base`).
    t_us: Arc<AtomicU64>,
    used: Arc<AtomicU64>,
    used_at_ns: Arc<AtomicU64>,
    /// Over the ticks: the least and the greatest wall-clock time less run time (ns since `base`).
    lag_min_ns: Arc<AtomicU64>,
    lag_max_ns: Arc<AtomicU64>,
    sent: u64,
    last_tc_ms: Option<u32>,
    last_send: Option<Instant>,
    latencies_us: Vec<f64>,
    run: Option<JoinHandle<()>>,
    _dir: tempfile::TempDir,
}

impl LiveBench {
    fn start() -> LiveBench {
        let root = mrqp_test_support::workspace_root();
        let take = root.join("fixtures/mocap/balance-assist.mvnx");
        let clip = mrqp_mocap::mvnx::read_clip(&take).unwrap();
        let map = subject_segment_map(clip.subject()).unwrap();
        let frames = clip
            .frames
            .iter()
            .map(|f| {
                let mut items = [PoseItem::default(); BODY_SEGMENTS];
                frame_to_items(f, &map, &mut items).unwrap();
                items
            })
            .collect();
        let times_s = clip
            .frames
            .iter()
            .map(|f| (f.time_ms - clip.frames[0].time_ms) * 1e-3)
            .collect();
        let opts = RunOptions {
            rate_hz: rate_hz(),
            height_m: Some(1.75),
            max_motion_s: Some(600.0),
            ..RunOptions::new(
                "balance-assist",
                mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}")),
                take,
            )
        };
        let to = UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
        let base = Instant::now();
        let (t_us, used, used_at_ns) = (
            Arc::new(AtomicU64::new(0)),
            Arc::new(AtomicU64::new(0)),
            Arc::new(AtomicU64::new(0)),
        );
        let (lag_min_ns, lag_max_ns) = (Arc::new(AtomicU64::new(u64::MAX)), Arc::new(AtomicU64::new(0)));
        let mut live = LiveOptions::new(to);
        live.log = false;
        live.on_tick = Some({
            let (t_us, used, used_at_ns) = (t_us.clone(), used.clone(), used_at_ns.clone());
            let (lag_min_ns, lag_max_ns) = (lag_min_ns.clone(), lag_max_ns.clone());
            TickObserver(Arc::new(move |tick: &TickInfo| {
                let now = base.elapsed().as_nanos() as u64;
                let d = now.saturating_sub((tick.t * 1e9) as u64);
                lag_min_ns.fetch_min(d, Ordering::Relaxed);
                lag_max_ns.fetch_max(d, Ordering::Relaxed);
                t_us.store((tick.t * 1e6) as u64, Ordering::Relaxed);
                if tick.poses_used > used.load(Ordering::Relaxed) {
                    used_at_ns.store(now, Ordering::Relaxed);
                    used.store(tick.poses_used, Ordering::Release);
                }
            }))
        });
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().to_path_buf();
        let run = std::thread::spawn(move || {
            run_live_scenario(&opts, &live, &out).unwrap();
        });
        let mut b = LiveBench {
            socket: UdpSocket::bind("127.0.0.1:0").unwrap(),
            to,
            frames,
            times_s,
            motion_start: None,
            encoder: PoseEncoder::new(BODY_SEGMENTS, Character::default()),
            base,
            t_us,
            used,
            used_at_ns,
            lag_min_ns,
            lag_max_ns,
            sent: 0,
            last_tc_ms: None,
            last_send: None,
            latencies_us: Vec::new(),
            run: Some(run),
            _dir: dir,
        };
        // The run sets up, waits for the first pose and holds it through the reach: stream at 60 Hz until the
        // motion starts.
        let wait = Instant::now();
        while (b.t_us.load(Ordering::Relaxed) as f64) < (REACH_S + 0.2) * 1e6 {
            assert!(
                wait.elapsed() < Duration::from_secs(60),
                "the live run did not start"
            );
            b.send();
            std::thread::sleep(Duration::from_micros(16_667));
        }
        b
    }

    /// Sends the next pose (time code: ms since `base`, always advancing); returns its ordinal (1-based) and
    /// when it was sent (ns since `base`).
    fn send(&mut self) -> (u64, u64) {
        if let Some(at) = self.last_send {
            let next = at + Duration::from_secs_f64(1.0 / MAX_POSE_RATE_HZ);
            let now = Instant::now();
            if next > now {
                std::thread::sleep(next - now);
            }
        }
        self.last_send = Some(Instant::now());
        let mut now_ms = self.base.elapsed().as_millis() as u32;
        while self.last_tc_ms.is_some_and(|t| now_ms <= t) {
            std::thread::sleep(Duration::from_micros(100));
            now_ms = self.base.elapsed().as_millis() as u32;
        }
        self.last_tc_ms = Some(now_ms);
        // The take's time: 0 before the motion, then back and forth at the recorded speed.
        let span = self.times_s.last().copied().unwrap_or(0.0);
        let i = match self.motion_start {
            Some(t0) if span > 0.0 => {
                let t = t0.elapsed().as_secs_f64() % (2.0 * span);
                let t = if t <= span { t } else { 2.0 * span - t };
                self.times_s.partition_point(|&x| x <= t).saturating_sub(1)
            }
            _ => 0,
        };
        let bytes = self
            .encoder
            .datagram(self.sent as u32, now_ms, &self.frames[i], 0)
            .unwrap();
        let at = self.base.elapsed().as_nanos() as u64;
        self.socket.send_to(bytes, self.to).unwrap();
        self.sent += 1;
        (self.sent, at)
    }

    /// One pose in, its commands out: the latency.
    fn one(&mut self) -> Duration {
        // One pose in flight at a time: the previous one was used, so the next pose used is this one (the
        // poses sent before the run listened were lost: count from here, not from the first send).
        self.motion_start.get_or_insert_with(Instant::now);
        let before = self.used.load(Ordering::Acquire);
        let (ordinal, sent_at) = self.send();
        let wait = Instant::now();
        while self.used.load(Ordering::Acquire) <= before {
            if self.run.as_ref().is_some_and(JoinHandle::is_finished) {
                let run = self.run.take().unwrap();
                match run.join() {
                    Ok(()) => panic!(
                        "pose {ordinal} was not used: the live run ended ({} s of run time); its summary's live \
                         block: {}",
                        self.t_us.load(Ordering::Relaxed) as f64 * 1e-6,
                        std::fs::read_to_string(self._dir.path().join("summary.json"))
                            .ok()
                            .and_then(|s| s.find("\"live\"").map(|i| s[i..].to_string()))
                            .unwrap_or_default()
                    ),
                    Err(e) => std::panic::resume_unwind(e),
                }
            }
            assert!(
                wait.elapsed() < Duration::from_secs(120),
                "pose {ordinal} was not used within 120 s: the live run at {} Hz is {:.1} s behind real time; \
                 try MRQP_LIVE_RATE_HZ=200",
                rate_hz(),
                self.lag_s()
            );
            std::thread::sleep(Duration::from_micros(50));
        }
        let ns = self.used_at_ns.load(Ordering::Relaxed).saturating_sub(sent_at);
        self.latencies_us.push(ns as f64 * 1e-3);
        Duration::from_nanos(ns)
    }

    /// How far the run is behind real time at worst so far (s): its wall-clock time less its run time, less
    /// the least such difference (the run's start).
    fn lag_s(&self) -> f64 {
        let lo = self.lag_min_ns.load(Ordering::Relaxed);
        let hi = self.lag_max_ns.load(Ordering::Relaxed);
        hi.saturating_sub(lo) as f64 * 1e-9
    }

    /// Stops sending: the run makes its safe stop and ends.
    fn finish(mut self) {
        let mut l = std::mem::take(&mut self.latencies_us);
        l.sort_by(f64::total_cmp);
        if let Some(max) = l.last() {
            let q = |p: f64| l[((l.len() - 1) as f64 * p).round() as usize];
            eprintln!(
                "live/datagram_to_command at {} Hz: {} poses, median {:.0} us, p99 {:.0} us, max {max:.0} us; \
                 the run behind real time by {:.1} ms at worst",
                rate_hz(),
                l.len(),
                q(0.5),
                q(0.99),
                self.lag_s() * 1e3
            );
        }
        if let Some(run) = self.run.take() {
            run.join().unwrap();
        }
    }
}

fn main() {
    let quick = std::env::var("MRQP_BENCH_QUICK").is_ok_and(|v| v == "1");
    let mut c = Criterion::default().configure_from_args();
    let mut g = c.benchmark_group("live");
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(if quick { 200 } else { 1000 }));
    g.measurement_time(Duration::from_secs(if quick { 2 } else { 10 }));
    let mut bench: Option<LiveBench> = None;
    g.bench_function("datagram_to_command", |b| {
        let live = bench.get_or_insert_with(LiveBench::start);
        b.iter_custom(|iters| (0..iters).map(|_| live.one()).sum());
    });
    g.finish();
    if let Some(b) = bench {
        b.finish();
    }
    c.final_summary();
}

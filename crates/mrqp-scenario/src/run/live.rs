//! Live runs: the human reference from an MVN suit's real-time stream ([`mrqp_mocap::stream`]) instead of a
//! file, the controller paced by the wall clock (ADR 0018).
//!
//! Per tick the run waits for the tick's wall-clock time, reads every datagram waiting on the socket and
//! builds the reference from the latest complete pose:
//!
//! * `q`: [`Retargeter::frame_configuration`] of the pose (branches nearest to the previous pose's);
//! * `v`: the backward difference of the last two poses over their time codes (§2.4.1.5, ms), low-passed with
//!   time constant [`VELOCITY_TAU_S`]; `a`: the backward difference of the filtered `v`, low-passed with
//!   [`ACCELERATION_TAU_S`]. Causal: only poses already received are used;
//! * the reference at the tick is `q ⊕ v·τ` with `τ` the wall time since the pose was received (the pose's
//!   age, at most [`EXTRAPOLATE_S`]): the stream's time code drives the estimate, the wall clock only ages
//!   it.
//!
//! **Faults.** Lost, late, reordered, duplicated and garbage datagrams are dropped by the receiver (and
//! counted); a pose older than [`EXTRAPOLATE_S`] is held (`v = a = 0`, status `held`); with no new pose for
//! [`LiveOptions::hold_s`] (silence, a subject or segment-count change, garbage only) the run makes its
//! **safe stop**: the reference stays at the held pose with zero velocity, the controller keeps the robot
//! balanced for [`SAFE_STOP_S`], then the run ends. Every tick's status is in the log's `reference` column,
//! and the summary says when and why the run stopped.
//!
//! **Tick limit.** A live run's steps are bounded by default ([`super::TickLimit::Paced`]): a step's solves
//! stop [`super::PACED_TICK_LIMIT_PERIODS`] control periods after its start (2 ms at 1 kHz) and the step falls
//! back, the solver keeping its working set for the next tick (ADR 0020); `RunOptions::tick_limit` changes it.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use mrqp_dynamics::{Data, difference, frame_placement, integrate, update_frame_placements};
use mrqp_mocap::retarget::{CONTACT_FRAMES, Retargeter, Sample};
use mrqp_mocap::stream::{LatestPose, Receiver, ReceiverOptions, RejectReason, StreamStats};
use mrqp_mocap::{Frame, FrameKind};

use super::{ReferenceSource, ReferenceStatus, ScenarioError};
use crate::report::LiveSummary;

/// Largest age of a pose (s) the reference is extrapolated over; older poses are held.
pub const EXTRAPOLATE_S: f64 = 0.1;
/// Default [`LiveOptions::hold_s`] (s): longer than the 200 ms silences a wireless suit shows when a
/// sensor reconnects, shorter than a human's fall.
pub const HOLD_S: f64 = 0.5;
/// How long the safe stop keeps the controller running on the held reference before the run ends (s).
pub const SAFE_STOP_S: f64 = 1.0;
/// Time constant of the velocity estimate's low-pass (s).
pub const VELOCITY_TAU_S: f64 = 0.02;
/// Time constant of the acceleration estimate's low-pass (s).
pub const ACCELERATION_TAU_S: f64 = 0.04;

/// A live run's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveOptions {
    /// Where to listen (`0.0.0.0:9763`: MVN's default port on every interface).
    pub addr: SocketAddr,
    /// How long the first pose may take to arrive (s).
    pub first_pose_timeout_s: f64,
    /// No new pose for this long (s) makes the safe stop.
    pub hold_s: f64,
    /// Write `log.csv` (every tick's row: about 4 kB per tick, 2.4 GB for 10 minutes at 1 kHz); `false`: the
    /// summary and the plot only.
    pub log: bool,
    /// Called at every tick's start (see [`TickObserver`]); `None`: nothing.
    pub on_tick: Option<TickObserver>,
}

impl LiveOptions {
    /// Listening on `addr`, 10 s for the first pose, [`HOLD_S`], with the log, no tick observer.
    pub fn new(addr: SocketAddr) -> Self {
        LiveOptions {
            addr,
            first_pose_timeout_s: 10.0,
            hold_s: HOLD_S,
            log: true,
            on_tick: None,
        }
    }
}

/// Instrumentation of a live run's loop: called on the run's thread at the start of every tick, before the
/// tick waits for its wall-clock time, with [`TickInfo`]. Between two calls lies exactly one tick of the
/// loop: the wait, the socket read, the reference, the controller step, the integration, the metrics and the
/// log row. For allocation counters, latency probes, watchdogs or memory probes; it must return quickly (its
/// time counts against the tick).
#[derive(Clone)]
pub struct TickObserver(pub Arc<dyn Fn(&TickInfo) + Send + Sync>);

/// What a [`TickObserver`] is told at a tick's start.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct TickInfo {
    /// The tick's run time (s).
    pub t: f64,
    /// How far the references have come: the newest pose an earlier tick's reference used is the
    /// `poses_used`-th complete pose taken from the stream (0: none yet; a pose whose time code does not
    /// advance is not taken). The previous tick's commands are out when the observer is called, so that pose
    /// has reached the controller's output.
    pub poses_used: u64,
}

impl std::fmt::Debug for TickObserver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("TickObserver(..)")
    }
}

impl PartialEq for TickObserver {
    /// The same function (the same `Arc`).
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// Poses kept for the time-code lookup (17 s at MVN's 60 Hz, 2 MB): how far a run slower than real time
/// may fall behind the stream.
const RING: usize = 1024;
/// Poses handed over by one poll at most before they are processed.
const PENDING: usize = 256;

/// The live reference: receiver, pose buffer by time code, estimate, pacing and statistics. Every buffer is
/// allocated in [`LiveReference::new`].
pub(crate) struct LiveReference<'r> {
    rt: &'r Retargeter,
    receiver: Receiver,
    opts: LiveOptions,
    dt: f64,
    nq: usize,
    nv: usize,
    frame: Frame,
    data: Data,
    contact_ids: [usize; 4],
    pending: Vec<LatestPose>,
    /// Ring of poses: configuration, velocity and acceleration estimates, time code (s), arrival, serial.
    ring_q: Vec<f64>,
    ring_v: Vec<f64>,
    ring_a: Vec<f64>,
    ring_tc: Vec<f64>,
    ring_at: Vec<Instant>,
    ring_serial: Vec<u64>,
    /// Next slot, poses held, poses pushed ever.
    head: usize,
    len: usize,
    pushed: u64,
    q_first: Vec<f64>,
    q_prev: Vec<f64>,
    q_new: Vec<f64>,
    tc_first: f64,
    dq: Vec<f64>,
    last_used: Option<u64>,
    fresh: Option<Instant>,
    start: Option<Instant>,
    latencies_us: Vec<f64>,
    deadline_misses: u64,
    late_max_us: f64,
    caught_up: bool,
    safe_stop: Option<(f64, String)>,
    stopped_at: Option<f64>,
    stats_at_pose: StreamStats,
    ticks_held: u64,
    ticks_extrapolated: u64,
    ticks_behind_buffer: u64,
}

impl<'r> LiveReference<'r> {
    /// Binds the receiver; `ticks`: the run's length (latency buffer), `dt` the control period.
    pub(crate) fn new(
        rt: &'r Retargeter,
        opts: &LiveOptions,
        dt: f64,
        ticks: usize,
    ) -> Result<Self, ScenarioError> {
        let receiver = Receiver::bind(opts.addr, ReceiverOptions::default()).map_err(|e| {
            ScenarioError::Setup(format!(
                "cannot listen on UDP {} ({e}); choose another --live address or port",
                opts.addr
            ))
        })?;
        let model = rt.model();
        let mut contact_ids = [0; 4];
        for (id, name) in contact_ids.iter_mut().zip(CONTACT_FRAMES) {
            *id = model
                .frame_id(name)
                .ok_or_else(|| ScenarioError::Setup(format!("the human model has no frame {name}")))?;
        }
        let (nq, nv) = (model.nq, model.nv);
        let now = Instant::now();
        Ok(LiveReference {
            rt,
            receiver,
            opts: opts.clone(),
            dt,
            nq,
            nv,
            frame: Frame::new(FrameKind::Normal, mrqp_mocap::mvn::SEGMENT_COUNT),
            data: Data::new(model),
            contact_ids,
            pending: Vec::with_capacity(PENDING),
            ring_q: vec![0.0; RING * nq],
            ring_v: vec![0.0; RING * nv],
            ring_a: vec![0.0; RING * nv],
            ring_tc: vec![0.0; RING],
            ring_at: vec![now; RING],
            ring_serial: vec![0; RING],
            head: 0,
            len: 0,
            pushed: 0,
            q_first: vec![0.0; nq],
            q_prev: vec![0.0; nq],
            q_new: vec![0.0; nq],
            tc_first: 0.0,
            dq: vec![0.0; nv],
            last_used: None,
            fresh: None,
            start: None,
            latencies_us: Vec::with_capacity(ticks + 1),
            deadline_misses: 0,
            late_max_us: 0.0,
            caught_up: false,
            safe_stop: None,
            stopped_at: None,
            stats_at_pose: StreamStats::default(),
            ticks_held: 0,
            ticks_extrapolated: 0,
            ticks_behind_buffer: 0,
        })
    }

    /// Ring slot of the `i`-th newest pose (0: the newest).
    fn slot(&self, i: usize) -> usize {
        (self.head + RING - 1 - i) % RING
    }

    /// Reads the socket and takes every new pose into the ring. True when one arrived.
    fn update(&mut self) -> Result<bool, ScenarioError> {
        let pending = &mut self.pending;
        self.receiver
            .poll_with(|p| {
                if pending.len() < pending.capacity() {
                    pending.push(p.clone());
                }
            })
            .map_err(|e| ScenarioError::Setup(format!("reading the MVN stream failed: {e}")))?;
        let mut any = false;
        let mut pending = std::mem::take(&mut self.pending);
        for p in pending.iter() {
            any |= self.take_pose(p)?;
        }
        pending.clear();
        self.pending = pending;
        Ok(any)
    }

    /// One received pose into the ring: its configuration and the causal `v`, `a` estimates.
    fn take_pose(&mut self, p: &LatestPose) -> Result<bool, ScenarioError> {
        let (nq, nv) = (self.nq, self.nv);
        p.write_frame(&mut self.frame);
        let tc = f64::from(p.time_code_ms) * 1e-3;
        let prev = (self.len > 0).then(|| self.slot(0));
        if let Some(i) = prev {
            if tc <= self.ring_tc[i] {
                return Ok(false); // the time code did not advance: nothing to place in time
            }
            self.q_prev.copy_from_slice(&self.ring_q[i * nq..(i + 1) * nq]);
        }
        let previous = prev.map(|_| &self.q_prev[..]);
        if self
            .rt
            .frame_configuration(&self.frame, p.serial as usize, previous, &mut self.q_new)
            .is_err()
        {
            return Ok(false); // a pose the model cannot take (a jump of the pelvis): not used
        }
        let k = self.head;
        self.ring_q[k * nq..(k + 1) * nq].copy_from_slice(&self.q_new);
        match prev {
            Some(i) if tc - self.ring_tc[i] < self.opts.hold_s.max(EXTRAPOLATE_S) => {
                let h = tc - self.ring_tc[i];
                difference(self.rt.model(), &self.q_prev, &self.q_new, &mut self.dq)?;
                let av = h / (VELOCITY_TAU_S + h);
                let aa = h / (ACCELERATION_TAU_S + h);
                for c in 0..nv {
                    let v_old = self.ring_v[i * nv + c];
                    let v = v_old + av * (self.dq[c] / h - v_old);
                    let a_old = self.ring_a[i * nv + c];
                    self.ring_v[k * nv + c] = v;
                    self.ring_a[k * nv + c] = a_old + aa * ((v - v_old) / h - a_old);
                }
            }
            _ => {
                // The first pose, or after a gap: the difference means nothing; start from rest.
                self.ring_v[k * nv..(k + 1) * nv].fill(0.0);
                self.ring_a[k * nv..(k + 1) * nv].fill(0.0);
            }
        }
        self.ring_tc[k] = tc;
        self.ring_at[k] = p.received_at;
        self.ring_serial[k] = self.pushed;
        if self.pushed == 0 {
            self.q_first.copy_from_slice(&self.q_new);
            self.tc_first = tc;
        }
        self.pushed += 1;
        self.head = (k + 1) % RING;
        self.len = (self.len + 1).min(RING);
        self.stats_at_pose = *self.receiver.stats();
        Ok(true)
    }

    /// The reference at stream time `tau` (s) into `out` (`q`, `v`, `a`), and its status.
    fn at(&mut self, tau: f64, out: &mut Sample) -> Result<(ReferenceStatus, f64), ScenarioError> {
        let (nq, nv) = (self.nq, self.nv);
        let n = self.slot(0);
        let age = tau - self.ring_tc[n];
        out.time_s = tau;
        let used;
        let status = if age >= 0.0 {
            used = n;
            if age <= EXTRAPOLATE_S {
                // q ⊕ v·age.
                for c in 0..nv {
                    self.dq[c] = self.ring_v[n * nv + c] * age;
                }
                integrate(
                    self.rt.model(),
                    &self.ring_q[n * nq..(n + 1) * nq],
                    &self.dq,
                    &mut out.q,
                )?;
                out.v.copy_from_slice(&self.ring_v[n * nv..(n + 1) * nv]);
                out.a.copy_from_slice(&self.ring_a[n * nv..(n + 1) * nv]);
                if age > 0.0 && self.last_used == Some(self.ring_serial[n]) {
                    self.ticks_extrapolated += 1;
                }
                ReferenceStatus::Live
            } else {
                out.q.copy_from_slice(&self.ring_q[n * nq..(n + 1) * nq]);
                out.v.fill(0.0);
                out.a.fill(0.0);
                if age <= self.opts.hold_s {
                    self.ticks_held += 1;
                    ReferenceStatus::Held
                } else {
                    ReferenceStatus::SafeStop
                }
            }
        } else {
            // Behind the newest pose (the run is slower than real time, or the pose came early): the two
            // poses around `tau`, interpolated.
            let mut i = 1;
            while i < self.len && self.ring_tc[self.slot(i)] > tau {
                i += 1;
            }
            if i >= self.len {
                // Older than the buffer: its oldest pose.
                self.ticks_behind_buffer += 1;
                let o = self.slot(self.len - 1);
                used = o;
                out.q.copy_from_slice(&self.ring_q[o * nq..(o + 1) * nq]);
                out.v.copy_from_slice(&self.ring_v[o * nv..(o + 1) * nv]);
                out.a.copy_from_slice(&self.ring_a[o * nv..(o + 1) * nv]);
            } else {
                let (lo, hi) = (self.slot(i), self.slot(i - 1));
                used = lo;
                let s = (tau - self.ring_tc[lo]) / (self.ring_tc[hi] - self.ring_tc[lo]);
                let (q_lo, q_hi) = (
                    &self.ring_q[lo * nq..(lo + 1) * nq],
                    &self.ring_q[hi * nq..(hi + 1) * nq],
                );
                difference(self.rt.model(), q_lo, q_hi, &mut self.dq)?;
                self.dq.iter_mut().for_each(|x| *x *= s);
                integrate(self.rt.model(), q_lo, &self.dq, &mut out.q)?;
                out.v.copy_from_slice(&self.ring_v[hi * nv..(hi + 1) * nv]);
                out.a.copy_from_slice(&self.ring_a[hi * nv..(hi + 1) * nv]);
            }
            ReferenceStatus::Live
        };
        if self.last_used.is_none_or(|u| u < self.ring_serial[used]) {
            self.last_used = Some(self.ring_serial[used]);
            self.fresh = Some(self.ring_at[used]);
        }
        Ok((status, age))
    }

    fn hold_first(&self, out: &mut Sample) {
        out.q.copy_from_slice(&self.q_first);
        out.v.fill(0.0);
        out.a.fill(0.0);
        out.time_s = self.tc_first;
    }

    /// Why poses stopped coming, from what the receiver counted since the last good one.
    fn silence_reason(&self, silent_s: f64) -> String {
        let now = self.receiver.stats();
        let then = &self.stats_at_pose;
        let mut why = format!("no complete pose for {:.0} ms of stream time", silent_s * 1e3);
        if now.subject_changes > then.subject_changes || now.other_character > then.other_character {
            why.push_str(" (the stream changed subject: another character id or name)");
        } else if now.segment_count_changes > then.segment_count_changes
            || now.rejected(RejectReason::SegmentCount) > then.rejected(RejectReason::SegmentCount)
        {
            why.push_str(" (the stream's body segment count changed from MVN's 23)");
        } else if now.rejected_total() > then.rejected_total() && now.poses == then.poses {
            why.push_str(&format!(
                " (only rejected datagrams: {} since)",
                now.rejected_total() - then.rejected_total()
            ));
        } else if now.datagrams == then.datagrams {
            why.push_str(" (silence: nothing received)");
        } else {
            why.push_str(" (datagrams lost or incomplete)");
        }
        why
    }

    /// The live figures for the summary.
    fn summary(&self) -> LiveSummary {
        let s = self.receiver.stats();
        let mut l = self.latencies_us.clone();
        l.sort_by(f64::total_cmp);
        let q = |p: f64| {
            if l.is_empty() {
                f64::NAN
            } else {
                l[((l.len() - 1) as f64 * p).round() as usize]
            }
        };
        LiveSummary {
            address: self.opts.addr.to_string(),
            hold_s: self.opts.hold_s,
            latency_us: crate::report::StepTime {
                median: q(0.5),
                p99: q(0.99),
                max: l.last().copied().unwrap_or(f64::NAN),
            },
            latency_samples: l.len() as u64,
            datagrams: s.datagrams,
            poses: s.poses,
            lost: s.lost,
            incomplete: s.incomplete,
            late: s.late,
            duplicates: s.duplicates,
            rejected: RejectReason::ALL
                .iter()
                .map(|r| (r.name().to_string(), s.rejected(*r)))
                .filter(|(_, n)| *n > 0)
                .collect(),
            other_character: s.other_character,
            subject_changes: s.subject_changes,
            segment_count_changes: s.segment_count_changes,
            ticks_extrapolated: self.ticks_extrapolated,
            ticks_held: self.ticks_held,
            ticks_behind_buffer: self.ticks_behind_buffer,
            deadline_misses: self.deadline_misses,
            worst_tick_lateness_us: self.late_max_us,
            safe_stop_s: self.safe_stop.as_ref().map(|s| s.0),
            safe_stop_reason: self.safe_stop.as_ref().map(|s| s.1.clone()),
        }
    }
}

impl ReferenceSource for LiveReference<'_> {
    fn first_into(&mut self, out: &mut Sample) -> Result<(), ScenarioError> {
        let t_wait = Instant::now();
        while self.len == 0 {
            self.update()?;
            if self.len > 0 {
                break;
            }
            if t_wait.elapsed().as_secs_f64() > self.opts.first_pose_timeout_s {
                let s = self.receiver.stats();
                return Err(ScenarioError::Setup(format!(
                    "no complete MVN pose on UDP {} within {:.0} s ({} datagrams, {} rejected); start MVN's \
                     network streamer (Position + Orientation (Quaternion), Z up) to this address, or \
                     `cargo xtask mocap stream FILE --to {}`",
                    self.opts.addr,
                    self.opts.first_pose_timeout_s,
                    s.datagrams,
                    s.rejected_total(),
                    self.opts.addr
                )));
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        self.hold_first(out);
        // The contact frames' placements: the run places the take with the first pose's feet.
        mrqp_dynamics::forward_kinematics(self.rt.model(), &mut self.data, &out.q)?;
        update_frame_placements(self.rt.model(), &mut self.data);
        for (pose, id) in out.contact_poses.iter_mut().zip(self.contact_ids) {
            *pose = frame_placement(self.rt.model(), &self.data, id)?;
        }
        // The run's clock starts with the stream's first pose (stream time `tc_first`); the set-up after it
        // is caught up on in the reach, where the first pose is held anyway.
        self.start = Some(self.ring_at[self.slot(0)]);
        Ok(())
    }

    fn sample_into(
        &mut self,
        t: f64,
        _tm: f64,
        hold_first: bool,
        out: &mut Sample,
    ) -> Result<ReferenceStatus, ScenarioError> {
        if let Some(observer) = &self.opts.on_tick {
            (observer.0)(&TickInfo {
                t,
                poses_used: self.last_used.map_or(0, |s| s + 1),
            });
        }
        let start = *self.start.get_or_insert_with(Instant::now);
        // Pace: wait for the tick's wall-clock time.
        let due = start + Duration::from_secs_f64(t);
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
            self.caught_up = true;
        } else {
            let late = (now - due).as_secs_f64();
            self.late_max_us = self.late_max_us.max(late * 1e6);
            // Missed deadlines are counted once the run has caught up with the stream's start.
            if self.caught_up && late > self.dt {
                self.deadline_misses += 1;
            }
        }
        self.update()?;
        if let Some(stopped) = self.stopped_at {
            if t - stopped >= SAFE_STOP_S {
                return Ok(ReferenceStatus::Ended);
            }
            // The held pose of the stop, at rest.
            out.v.fill(0.0);
            out.a.fill(0.0);
            return Ok(ReferenceStatus::SafeStop);
        }
        if hold_first {
            // The reach: the first pose held; the stream is read (and buffered) meanwhile.
            self.hold_first(out);
            return Ok(ReferenceStatus::Live);
        }
        // The stream's time code drives the reference: stream time = first pose's time code + run time.
        let (status, age) = self.at(self.tc_first + t, out)?;
        if status == ReferenceStatus::SafeStop {
            let why = self.silence_reason(age);
            self.safe_stop = Some((t, why));
            self.stopped_at = Some(t);
        }
        Ok(status)
    }

    fn commands_out(&mut self) {
        if let Some(r) = self.fresh.take()
            && self.latencies_us.len() < self.latencies_us.capacity()
        {
            self.latencies_us
                .push(Instant::now().saturating_duration_since(r).as_secs_f64() * 1e6);
        }
    }

    fn is_live(&self) -> bool {
        true
    }

    fn live_summary(&self) -> Option<LiveSummary> {
        Some(self.summary())
    }
}

/// A live scenario end to end: one run of `opts.method` on the live stream (`log.csv`, with the `reference`
/// column), the CoM-versus-support plot, `replay.html` (when the log is written) and `summary.json` with its
/// `live` block in `out_dir`. Only the method asked for runs: a live stream cannot be replayed for the
/// comparison runs of a file scenario.
pub fn run_live_scenario(
    opts: &super::RunOptions,
    live: &LiveOptions,
    out_dir: &std::path::Path,
) -> Result<super::Outcome, ScenarioError> {
    std::fs::create_dir_all(out_dir).map_err(|e| {
        ScenarioError::Setup(format!(
            "cannot create {} ({e}); choose another --out",
            out_dir.display()
        ))
    })?;
    let log = live.log.then(|| out_dir.join("log.csv"));
    let (main, live_summary) = super::run_with(opts, log.as_deref(), Some(live))?;
    let mut s = crate::report::Summary::new(
        opts.scenario.clone(),
        if opts.method == super::Method::Cascaded {
            crate::report::Method::Cascaded
        } else {
            crate::report::Method::Single
        },
    );
    s.control_rate_hz = opts.rate_hz;
    super::outputs::main_figures(&mut s, &main, log.as_deref())?;
    s.plots = super::outputs::com_support(&opts.scenario, &main, out_dir)?;
    if let Some(l) = &live_summary
        && let (Some(at), Some(why)) = (l.safe_stop_s, &l.safe_stop_reason)
    {
        s.notes.push(format!(
            "live run: safe stop at t = {at:.3} s: {why}; the robot was kept balanced on the held reference for \
             {SAFE_STOP_S} s"
        ));
    }
    if let Some(e) = &main.stopped {
        s.notes
            .push(format!("{} run stopped early: {e}", main.method.name()));
    }
    s.live = live_summary;
    // The 3D replay of what was logged (its human from `--mocap`'s subject); the summary says why if not.
    if let Some(log) = &log
        && let Err(e) = super::outputs::write_replay_page(
            opts,
            &out_dir.join("replay.html"),
            std::slice::from_ref(&main),
            std::slice::from_ref(log),
            serde_json::to_value(&s).ok(),
        )
    {
        s.notes.push(format!("replay.html not written: {e}"));
    }
    crate::report::write_summary(out_dir.join("summary.json"), &s)?;
    Ok(super::Outcome {
        summary: s,
        runs: vec![main],
    })
}

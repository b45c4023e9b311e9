//! Plays a clip as an MVN quaternion stream over UDP in real time, with optional fault injection: what
//! `cargo xtask mocap stream` runs, and the sender of the live tests.

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use super::{
    BODY_SEGMENTS, Character, PoseEncoder, PoseItem, encode_metadata, frame_to_items, subject_segment_map,
};
use crate::clip::Clip;
use crate::error::MocapError;

/// Faults to inject (all off by default).
#[derive(Clone, Debug, PartialEq)]
pub struct Faults {
    /// Probability of dropping each datagram.
    pub loss: f64,
    /// Mean time between silences (s) of [`Faults::burst_s`]; 0: none.
    pub burst_every_s: f64,
    /// Length of each silence (s).
    pub burst_s: f64,
    /// Probability of sending a garbage datagram after each datagram.
    pub garbage: f64,
    /// Probability of sending a datagram twice.
    pub duplicate: f64,
    /// Probability of holding a datagram back and sending it after the next (reordering).
    pub reorder: f64,
    /// Seed of the fault draws.
    pub seed: u64,
}

impl Default for Faults {
    fn default() -> Self {
        Faults {
            loss: 0.0,
            burst_every_s: 0.0,
            burst_s: 0.0,
            garbage: 0.0,
            duplicate: 0.0,
            reorder: 0.0,
            seed: 1,
        }
    }
}

/// How to play.
#[derive(Clone, Debug, PartialEq)]
pub struct PlayOptions {
    /// Poses per second sent; `None`: the clip's frame rate.
    pub rate_hz: Option<f64>,
    /// Seconds the first frame is sent before the motion starts (a scenario's reach).
    pub lead_in_s: f64,
    /// Stop after this many seconds of motion; `None`: the clip once, or forever with [`PlayOptions::loops`].
    pub duration_s: Option<f64>,
    /// Play the clip back and forth (continuous poses) until `duration_s`.
    pub loops: bool,
    /// Items per datagram (23: one datagram per pose, as MVN sends; fewer splits every pose).
    pub items_per_datagram: usize,
    /// Faults.
    pub faults: Faults,
}

impl Default for PlayOptions {
    fn default() -> Self {
        PlayOptions {
            rate_hz: None,
            lead_in_s: 0.0,
            duration_s: None,
            loops: false,
            items_per_datagram: BODY_SEGMENTS,
            faults: Faults::default(),
        }
    }
}

/// What a play sent.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PlayStats {
    /// Poses (samples) sent or dropped.
    pub samples: u64,
    /// Datagrams sent (duplicates and garbage included).
    pub sent: u64,
    /// Datagrams dropped by the loss draw or a silence.
    pub dropped: u64,
    /// Garbage datagrams sent.
    pub garbage: u64,
    /// Duplicates sent.
    pub duplicates: u64,
    /// Datagrams sent out of order.
    pub reordered: u64,
}

/// Sends `clip` to `to` as MVN quaternion poses (type 02) paced by the wall clock, with a meta data datagram
/// (type 12) every second; returns when done or when `stop` is set.
pub fn play(
    clip: &Clip,
    to: SocketAddr,
    opts: &PlayOptions,
    stop: Option<Arc<AtomicBool>>,
) -> Result<PlayStats, MocapError> {
    let io = |e: std::io::Error| MocapError::Io {
        file: format!("udp://{to}").into(),
        source: e,
    };
    let map = subject_segment_map(clip.subject()).map_err(|problem| MocapError::InvalidClip { problem })?;
    if clip.frames.is_empty() {
        return Err(MocapError::InvalidClip {
            problem: "the take has no frames to stream".to_string(),
        });
    }
    let socket = UdpSocket::bind(if to.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" }).map_err(io)?;
    let fps = clip.frame_rate();
    let rate = opts.rate_hz.unwrap_or(if fps > 0.0 { fps } else { 60.0 });
    let period = 1.0 / rate;
    let frame_dt = if fps > 0.0 { 1.0 / fps } else { period };
    let take_s = (clip.frames.len() - 1) as f64 * frame_dt;
    let motion_s = opts
        .duration_s
        .unwrap_or(if opts.loops { f64::INFINITY } else { take_s });
    let mut enc = PoseEncoder::new(opts.items_per_datagram, Character::default());
    let mut items = [PoseItem::default(); BODY_SEGMENTS];
    let mut rng = SplitMix::new(opts.faults.seed);
    let mut stats = PlayStats::default();
    let mut meta = Vec::new();
    let name = clip.subject().label.clone();
    let mut held: Option<Vec<u8>> = None;
    let mut garbage = [0u8; 64];
    let start = Instant::now();
    let mut burst_until = -1.0f64;
    let mut next_burst = if opts.faults.burst_every_s > 0.0 {
        opts.faults.burst_every_s * (0.5 + rng.next_f64())
    } else {
        f64::INFINITY
    };
    let f = &opts.faults;
    for k in 0u64.. {
        if stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed)) {
            break;
        }
        let t = k as f64 * period;
        let tm = t - opts.lead_in_s;
        if tm > motion_s + 1e-9 {
            break;
        }
        // Take time, back and forth when looping.
        let mut u = tm.max(0.0);
        if opts.loops && take_s > 0.0 {
            u %= 2.0 * take_s;
            if u > take_s {
                u = 2.0 * take_s - u;
            }
        }
        let idx = ((u / frame_dt).round() as usize).min(clip.frames.len() - 1);
        frame_to_items(&clip.frames[idx], &map, &mut items).ok_or_else(|| MocapError::InvalidClip {
            problem: format!("frame {idx} lacks a segment"),
        })?;
        let due = start + Duration::from_secs_f64(t);
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        }
        if k % (rate.round().max(1.0) as u64) == 0 {
            meta.clear();
            encode_metadata(&mut meta, k as u32, Character::default(), &[("name", &name)]);
            socket.send_to(&meta, to).map_err(io)?;
            stats.sent += 1;
        }
        if t >= next_burst {
            burst_until = t + f.burst_s;
            next_burst = t + f.burst_every_s * (0.5 + rng.next_f64());
        }
        stats.samples += 1;
        let time_code = (t * 1e3).round() as u32;
        for d in 0..enc.datagrams(BODY_SEGMENTS) {
            let Some(bytes) = enc.datagram(k as u32, time_code, &items, d) else {
                break;
            };
            if t < burst_until || rng.next_f64() < f.loss {
                stats.dropped += 1;
                continue;
            }
            if rng.next_f64() < f.reorder && held.is_none() {
                held = Some(bytes.to_vec());
                stats.reordered += 1;
                continue;
            }
            socket.send_to(bytes, to).map_err(io)?;
            stats.sent += 1;
            if rng.next_f64() < f.duplicate {
                socket.send_to(bytes, to).map_err(io)?;
                stats.sent += 1;
                stats.duplicates += 1;
            }
            if let Some(h) = held.take() {
                socket.send_to(&h, to).map_err(io)?;
                stats.sent += 1;
            }
            if rng.next_f64() < f.garbage {
                // Random bytes, half of them with a valid-looking `MXTP02` start.
                let len = 8 + (rng.next_u64() % 56) as usize;
                for b in garbage.iter_mut() {
                    *b = rng.next_u64() as u8;
                }
                if rng.next_f64() < 0.5 {
                    garbage[..6].copy_from_slice(b"MXTP02");
                }
                socket.send_to(&garbage[..len], to).map_err(io)?;
                stats.sent += 1;
                stats.garbage += 1;
            }
        }
    }
    Ok(stats)
}

/// SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014; the
/// constants of Vigna's reference implementation): the fault draws, reproducible from the seed.
struct SplitMix(u64);

impl SplitMix {
    fn new(seed: u64) -> Self {
        SplitMix(seed)
    }
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

//! `summary.json`: the machine-readable result of one scenario run.
//!
//! Every quantity is in SI units, the unit being the suffix of the key (`_m`, `_n`, `_s`, `_hz`), except
//! `step_time_us` (microseconds). The key set is fixed: optional blocks (`cascaded`, `comparison`) are
//! written as `null` when absent, never left out.
//!
//! **Which hand.** A key about the hands says which: `both_hands` is the sum of the two hands' forces (or
//! the pooled samples of both), `worst_hand` the larger of the two hands' values at each tick; a
//! per-grasp map is keyed by the contact (`robot_right_grip`, ...). The paper's Fig. 6 shows one hand's
//! force (the robot's right hand, world x): `robot_pull_force_both_hands_n` adds both hands' pull along
//! the human → robot direction, so with the load shared about evenly its peak is about twice Fig. 6's.
//! Files written before these names (`robot_pull_force_n`, `hands_max`, ...) are still read.
//!
//! **Non-finite numbers.** JSON has no NaN or infinity: every `f64` of these types is written as `null`
//! when it is not finite, and `null` is read back as NaN. NaN is the value of a metric that was not
//! measured (see [`Summary::new`]); an infinite value is thus read back as NaN too.

use std::collections::BTreeMap;
use std::fmt;
use std::fs;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::ReportError;
use super::stats::Stats;

/// How the human is reconstructed in the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// One MRQP with high-weight human tracking tasks (`"single"`).
    Single,
    /// A human-only QP first, its accelerations imposed on the MRQP (`"cascaded"`).
    Cascaded,
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Single => "single",
            Self::Cascaded => "cascaded",
        })
    }
}

/// Controller step times over a run, in microseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepTime {
    /// Median step time (µs).
    #[serde(with = "nan_as_null")]
    pub median: f64,
    /// 99th percentile (µs).
    #[serde(with = "nan_as_null")]
    pub p99: f64,
    /// Longest step (µs).
    #[serde(with = "nan_as_null")]
    pub max: f64,
}

impl StepTime {
    /// From the per-tick step times in microseconds (NaN skipped; see [`Stats`]).
    pub fn from_us(step_us: &[f64]) -> Self {
        let s = Stats::of(step_us);
        Self {
            median: s.median,
            p99: s.p99,
            max: s.max,
        }
    }
}

/// Tracking errors of the reconstructed human against the motion capture, in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tracking {
    /// Largest palm position error over the run, the worse hand at each tick (m; key `worst_hand_max`).
    #[serde(with = "nan_as_null", rename = "worst_hand_max", alias = "hands_max")]
    pub hands_max: f64,
    /// RMS over the run of the worse hand's palm position error (m; key `worst_hand_rms`).
    #[serde(with = "nan_as_null", rename = "worst_hand_rms", alias = "hands_rms")]
    pub hands_rms: f64,
    /// Largest CoM position error (m).
    #[serde(with = "nan_as_null")]
    pub com_max: f64,
    /// RMS of the CoM position error (m).
    #[serde(with = "nan_as_null")]
    pub com_rms: f64,
}

impl Tracking {
    /// From per-tick error norms (m): `hands[k]` the hand error at tick k (e.g. the larger of the two
    /// hands), `com[k]` the CoM error. NaN skipped.
    pub fn from_errors(hands: &[f64], com: &[f64]) -> Self {
        let (h, c) = (Stats::of(hands), Stats::of(com));
        Self {
            hands_max: h.max,
            hands_rms: h.rms,
            com_max: c.max,
            com_rms: c.rms,
        }
    }
}

/// Smallest and mean value of a series (for CoM margins, m: the signed distance of the CoM ground
/// projection to the support polygon's boundary, positive inside).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MinMean {
    /// Smallest value.
    #[serde(with = "nan_as_null")]
    pub min: f64,
    /// Mean value.
    #[serde(with = "nan_as_null")]
    pub mean: f64,
}

impl MinMean {
    /// From a per-tick series (NaN skipped).
    pub fn of(values: &[f64]) -> Self {
        let s = Stats::of(values);
        Self {
            min: s.min,
            mean: s.mean,
        }
    }
}

/// Largest and RMS value of a series (for errors, m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MaxRms {
    /// Largest value.
    #[serde(with = "nan_as_null")]
    pub max: f64,
    /// Root mean square.
    #[serde(with = "nan_as_null")]
    pub rms: f64,
}

impl MaxRms {
    /// From a per-tick series (NaN skipped).
    pub fn of(values: &[f64]) -> Self {
        let s = Stats::of(values);
        Self {
            max: s.max,
            rms: s.rms,
        }
    }
}

/// The force with which the robot pulls the human back, both hands together (N): the sum of the robot's
/// two grips' forces on the pole, projected on the horizontal direction from the human to the robot
/// (positive when pulling).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PullForce {
    /// Largest pull force over the run (N).
    #[serde(with = "nan_as_null")]
    pub max: f64,
    /// Mean pull force over the ticks where the human's CoM is outside its support polygon (N); NaN
    /// (`null`) if it never is.
    #[serde(with = "nan_as_null")]
    pub mean_while_human_outside: f64,
}

impl PullForce {
    /// From the per-tick pull force (N) and, tick by tick, whether the human's CoM is outside its
    /// support polygon. Ticks beyond the shorter of the two slices are ignored for the mean.
    pub fn from_series(force: &[f64], human_outside: &[bool]) -> Self {
        let outside: Vec<f64> = force
            .iter()
            .zip(human_outside)
            .filter_map(|(&f, &out)| out.then_some(f))
            .collect();
        Self {
            max: Stats::of(force).max,
            mean_while_human_outside: Stats::of(&outside).mean,
        }
    }
}

/// Results of a comparison run, e.g. with a robot unaware of the human's whole-body dynamics.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Comparison {
    /// What was compared, in a sentence.
    pub description: String,
    /// Named metrics of the comparison run, key suffixed by its unit like the summary's keys
    /// (e.g. `"human_com_margin_min_m"`); non-finite values are written as `null`.
    #[serde(with = "nan_as_null::map")]
    pub metrics: BTreeMap<String, f64>,
}

/// The content of `summary.json` (see the module documentation for units and `null`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Scenario name (e.g. `"symmetric_placement"`, `"balance_assistance"`).
    pub scenario: String,
    /// Human reconstruction method of the run.
    pub method: Method,
    /// Control rate (Hz).
    #[serde(with = "nan_as_null")]
    pub control_rate_hz: f64,
    /// Simulated duration (s).
    #[serde(with = "nan_as_null")]
    pub duration_s: f64,
    /// Number of control ticks run.
    pub ticks: u64,
    /// Number of ticks whose QP failed (the controller's fallback was used).
    pub qp_failures: u64,
    /// Controller step times (µs).
    pub step_time_us: StepTime,
    /// Tracking errors of the human reconstructed by `method` (m).
    pub human_tracking_error_m: Tracking,
    /// Tracking errors of the cascaded method when it was also run (m); `null` otherwise.
    pub cascaded: Option<Tracking>,
    /// Robot CoM margin in its support polygon (m, positive inside).
    pub robot_com_margin_m: MinMean,
    /// Human CoM margin in its support polygon (m, positive inside).
    pub human_com_margin_m: MinMean,
    /// Pull of the robot on the human, both hands together (N; key `robot_pull_force_both_hands_n`; about
    /// twice the peak of Fig. 6, which shows the right hand alone).
    #[serde(rename = "robot_pull_force_both_hands_n", alias = "robot_pull_force_n")]
    pub robot_pull_force_n: PullForce,
    /// How far the robot's CoM moved backwards, away from the human, from its initial position (m).
    #[serde(with = "nan_as_null")]
    pub robot_com_backward_shift_m: f64,
    /// Lateral travel of the pole's centre over the run (m).
    #[serde(with = "nan_as_null")]
    pub pole_lateral_travel_m: f64,
    /// Error of the robot's palm to the mirrored human hand pose, the worse hand at each tick (m; key
    /// `robot_mirror_error_worst_hand_m`).
    #[serde(rename = "robot_mirror_error_worst_hand_m", alias = "robot_mirror_error_m")]
    pub robot_mirror_error_m: MaxRms,
    /// Smallest distance between the robot's and the human's collision geometries over the run (m; `null`
    /// when not measured).
    #[serde(with = "nan_as_null", default = "not_measured")]
    pub robot_human_min_distance_m: f64,
    /// For each grasp (contact name: the robot's and the human's grips on the pole, or the hand-target
    /// comparison's hand target), the largest change of its force between two consecutive ticks while the
    /// robot holds the pole (N): `max_k ‖f_k − f_{k−1}‖`, `f` the force the contact's first side receives
    /// (world axes), from the run's `log.csv` ([`grasp_force_max_steps`]). Empty when not measured.
    #[serde(with = "nan_as_null::map", default)]
    pub grasp_force_max_step_n: BTreeMap<String, f64>,
    /// Plot files, relative to the directory of `summary.json`.
    pub plots: Vec<String>,
    /// A comparison run, if any; `null` otherwise.
    pub comparison: Option<Comparison>,
    /// What a physics engine measured, when the loop was closed through one; `null` otherwise.
    #[serde(default)]
    pub physics: Option<super::PhysicsSummary>,
    /// A live run's stream, latency and fault figures (`cargo xtask scenario ... --live ADDR`); absent
    /// otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub live: Option<LiveSummary>,
    /// Free-form remarks (what was skipped, warnings).
    pub notes: Vec<String>,
}

/// A live run's figures: latency from the datagram that completed a pose to the tick's commands out, what
/// the receiver counted, the reference's held and extrapolated ticks, the pacing, and the safe stop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LiveSummary {
    /// The UDP address listened on.
    pub address: String,
    /// No new pose for this long (s) made the safe stop.
    #[serde(with = "nan_as_null")]
    pub hold_s: f64,
    /// Datagram received -> commands out (µs): median, p99, max over the poses used.
    pub latency_us: StepTime,
    /// Poses the latency was measured on.
    pub latency_samples: u64,
    /// UDP datagrams received.
    pub datagrams: u64,
    /// Complete poses assembled.
    pub poses: u64,
    /// Samples missing by sample counter.
    pub lost: u64,
    /// Samples partly received, never completed.
    pub incomplete: u64,
    /// Late or reordered datagrams dropped.
    pub late: u64,
    /// Duplicated datagrams dropped.
    pub duplicates: u64,
    /// Rejected datagrams by reason (`not_mvn`, `payload_size`, ...).
    pub rejected: BTreeMap<String, u64>,
    /// Datagrams of another character, ignored.
    pub other_character: u64,
    /// Subject changes seen (another character id or name).
    pub subject_changes: u64,
    /// Body segment count changes seen.
    pub segment_count_changes: u64,
    /// Ticks whose reference was the latest pose extrapolated over its age without a new pose.
    pub ticks_extrapolated: u64,
    /// Ticks whose reference was held (pose older than the extrapolation window).
    pub ticks_held: u64,
    /// Ticks whose stream time was older than the pose buffer (the run fell more than the buffer behind).
    pub ticks_behind_buffer: u64,
    /// Ticks that started more than one control period late.
    pub deadline_misses: u64,
    /// The latest a tick started after its wall-clock time (µs).
    #[serde(with = "nan_as_null")]
    pub worst_tick_lateness_us: f64,
    /// When the safe stop began (s of run time); `null` when the run was not stopped.
    pub safe_stop_s: Option<f64>,
    /// Why.
    pub safe_stop_reason: Option<String>,
}

fn not_measured() -> f64 {
    f64::NAN
}

impl Summary {
    /// A summary with every metric unmeasured (NaN, written as `null`), counters at zero and no optional
    /// block; the runner fills in what it measures.
    pub fn new(scenario: impl Into<String>, method: Method) -> Self {
        let nan = f64::NAN;
        let tracking = Tracking {
            hands_max: nan,
            hands_rms: nan,
            com_max: nan,
            com_rms: nan,
        };
        Self {
            scenario: scenario.into(),
            method,
            control_rate_hz: nan,
            duration_s: nan,
            ticks: 0,
            qp_failures: 0,
            step_time_us: StepTime {
                median: nan,
                p99: nan,
                max: nan,
            },
            human_tracking_error_m: tracking,
            cascaded: None,
            robot_com_margin_m: MinMean { min: nan, mean: nan },
            human_com_margin_m: MinMean { min: nan, mean: nan },
            robot_pull_force_n: PullForce {
                max: nan,
                mean_while_human_outside: nan,
            },
            robot_com_backward_shift_m: nan,
            pole_lateral_travel_m: nan,
            robot_mirror_error_m: MaxRms { max: nan, rms: nan },
            robot_human_min_distance_m: nan,
            grasp_force_max_step_n: BTreeMap::new(),
            plots: Vec::new(),
            comparison: None,
            physics: None,
            live: None,
            notes: Vec::new(),
        }
    }

    /// The summary as pretty-printed JSON (two-space indent), without trailing newline.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self)
    }
}

/// For each of the contacts `grasps` logged in the run log `log` (a file written by the scenario runner:
/// columns `grasp`, 1 while the robot holds the pole, and `<contact>_fx_n`, `_fy_n`, `_fz_n`), the largest
/// change of its force between two consecutive grasp ticks, `max_k ‖f_k − f_{k−1}‖` (N; see
/// [`max_step`](super::stats::max_step)); contacts the log does not have are left out, NaN for a run with
/// fewer than two grasp ticks.
///
/// The first grasp tick is not compared with the last free one (the grasp is made between them).
pub fn grasp_force_max_steps(
    log: impl AsRef<Path>,
    grasps: &[&str],
) -> Result<BTreeMap<String, f64>, ReportError> {
    let mut names = vec!["grasp".to_string()];
    for g in grasps {
        names.extend(["fx_n", "fy_n", "fz_n"].map(|a| format!("{g}_{a}")));
    }
    let refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let mut cols = super::csv::read_columns(log.as_ref(), &refs)?.into_iter();
    let Some(Some(grasp)) = cols.next() else {
        return Err(ReportError::invalid(
            format!("{} has no `grasp` column", log.as_ref().display()),
            "give the log.csv of a scenario run",
        ));
    };
    let within: Vec<bool> = grasp.iter().map(|&g| g == 1.0).collect();
    let mut out = BTreeMap::new();
    for g in grasps {
        let (fx, fy, fz) = (
            cols.next().flatten(),
            cols.next().flatten(),
            cols.next().flatten(),
        );
        if let (Some(fx), Some(fy), Some(fz)) = (fx, fy, fz) {
            let f: Vec<[f64; 3]> = fx
                .iter()
                .zip(&fy)
                .zip(&fz)
                .map(|((&x, &y), &z)| [x, y, z])
                .collect();
            out.insert(g.to_string(), super::stats::max_step(&f, &within));
        }
    }
    Ok(out)
}

/// Writes `summary` to `path` as pretty-printed JSON ending with a newline (the file is replaced once the
/// new one is complete, [`write_atomic`](super::write_atomic)).
pub fn write_summary(path: impl AsRef<Path>, summary: &Summary) -> Result<(), ReportError> {
    let path = path.as_ref();
    let mut text = summary.to_json().map_err(|source| ReportError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    text.push('\n');
    super::write_atomic(path, text.as_bytes())
}

/// Reads a summary written by [`write_summary`] (`null` numbers become NaN).
pub fn read_summary(path: impl AsRef<Path>) -> Result<Summary, ReportError> {
    let path = path.as_ref();
    let text = fs::read_to_string(path).map_err(|e| ReportError::io("cannot read", path, e))?;
    serde_json::from_str(&text).map_err(|source| ReportError::Json {
        path: path.to_path_buf(),
        source,
    })
}

/// Serde helpers: a non-finite `f64` is written as `null`, `null` is read as NaN.
pub(crate) mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub(crate) fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_finite() {
            s.serialize_f64(*x)
        } else {
            s.serialize_none()
        }
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }

    /// The same for the values of a string-keyed map.
    pub(crate) mod map {
        use std::collections::BTreeMap;

        use serde::ser::SerializeMap;
        use serde::{Deserialize, Deserializer, Serializer};

        pub(crate) fn serialize<S: Serializer>(m: &BTreeMap<String, f64>, s: S) -> Result<S::Ok, S::Error> {
            let mut out = s.serialize_map(Some(m.len()))?;
            for (k, v) in m {
                out.serialize_entry(k, &v.is_finite().then_some(*v))?;
            }
            out.end()
        }

        pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
            d: D,
        ) -> Result<BTreeMap<String, f64>, D::Error> {
            let m = BTreeMap::<String, Option<f64>>::deserialize(d)?;
            Ok(m.into_iter().map(|(k, v)| (k, v.unwrap_or(f64::NAN))).collect())
        }
    }
}

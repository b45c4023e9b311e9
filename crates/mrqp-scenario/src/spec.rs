//! [`ScenarioSpec`]: a scenario as a file (TOML). The two paper scenarios ship as
//! `scenarios/balance-assist.toml` and `scenarios/pole-placement.toml`; a copy with another subject, other
//! weights or gains, another take or rate runs without recompiling.
//!
//! ```toml
//! scenario = "balance-assist"         # the experiment: its phases, metrics and plots
//! method = "single"                   # or "cascaded" (paper, section III-B)
//! rate_hz = 200.0
//! # mocap = "my-take.mvnx"            # relative to this file; default: the scenario's shipped take
//! # mocap.file = "upper-body.bvh"     # or as a table with the take's options:
//! # mocap.legs = "standing"           #   hold untracked legs standing (MVN UpperBody takes)
//! # mocap.up = "z"                    #   a BVH take's up axis, y or z (default: detected)
//! # mocap.unit = "cm"                 #   its length unit, m dm cm mm inch ft cmu (default: detected)
//! # duration_s = 5.0                  # default: the whole take
//! [robot]
//! model = "jvrc1"                     # or "talos"; from the model cache (`cargo xtask models`)
//! # urdf = "my-robot.urdf"            # or any humanoid's URDF, relative to this file, with its profile:
//! # [robot.profile]                   #   see below and scenarios/examples/custom-robot.toml
//! [human]
//! mass_kg = 70.0                      # height_m: default the take's own (1.75 for the shipped takes)
//! sex = "male"
//! [simulator]
//! engine = "kinematic"                # or "mujoco", with control = "torque" | "position"
//! [tasks]
//! human = { weight = 1e4, stiffness = 100.0 }
//! robot_com = { weight = 1e3, stiffness = 20.0 }
//! ```
//!
//! Every key is optional except `scenario`; a missing one takes the value of the command line's default
//! (and of [`Tuning::default`]). Unknown keys are errors.
//!
//! **The robot's profile** ([`ProfileTable`], [`ScenarioSpec::robot_profile`]). What the scenarios need of a
//! robot beyond its URDF: its feet, soles, palms, a chest box and how it stands. JVRC-1 and TALOS have one
//! built in (`crates/mrqp-scenario/src/run/robot.rs`); any other humanoid URDF (its `<robot name>` not
//! one of them) runs with a `[robot.profile]` table, which for JVRC-1 or TALOS replaces the built-in one
//! (the summary's notes say so). Every field is required but `title`; frames, links and joints are the
//! URDF's, lengths in metres in the named frame, angles in radians:
//!
//! ```toml
//! [robot.profile]
//! source = "sole: mc_rtc_data jvrc_description/rsdf/jvrc1/*_ANKLE_P_S.rsdf; palms, chest: measured"
//! title = "My robot"                        # default: the URDF's <robot name>
//! feet = ["L_ANKLE_P_S", "R_ANKLE_P_S"]     # the ankle frames the soles are fixed to (left, right)
//! sole_centre = [0.0303, -0.0012, -0.1077]  # the sole rectangle's centre in the ankle frame
//! sole_half = [0.1, 0.04]                   # its half sizes along the ankle frame's x and y
//! palms = [                                 # grasp frames added to the model (right, left)
//!   { name = "r_palm", link = "R_WRIST_Y_S", offset = [0.0, 0.0, -0.09] },
//!   { name = "l_palm", link = "L_WRIST_Y_S", offset = [0.0, 0.0, -0.09] },
//! ]
//! chest_link = "WAIST_R_S"                  # the chest box kept away from the human: its link,
//! chest_centre = [0.0, 0.0, 0.2]            #   centre in that link
//! chest_half = [0.1, 0.14, 0.12]            #   and half sizes
//! [robot.profile.standing]                  # 1-DoF joints (left, right); knees bent, elbows bent
//! knees = ["L_KNEE", "R_KNEE"]
//! hip_pitches = ["L_HIP_P", "R_HIP_P"]
//! ankle_pitches = ["L_ANKLE_P", "R_ANKLE_P"]
//! elbows = ["L_ELBOW_P", "R_ELBOW_P"]
//! knee_rad = 0.6
//! elbow_rad = -0.5
//! ```
//!
//! A robot without a built-in profile and without the table, a table without `source`, or a frame, link or
//! joint the URDF lacks (the message lists the URDF's nearest names) is refused before any work. `--set key=value` (a dotted key, a TOML value)
//! changes one value before the file is read. Every error names the file, the line and the key, and says
//! what is accepted.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::Deserialize;

pub use mrqp_mocap::UpAxis;

use crate::report::Range;
use crate::run::Tuning;
use crate::run::robot::{AddedFrame, BUILTIN, ProfileOrigin, RobotProfile, StandingRecipe};

/// What is wrong with a scenario file (or a `--set` override): where, which key, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct SpecError {
    /// The file (or `--set`).
    pub origin: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// What is wrong (with the key).
    pub message: String,
}

/// Why a robot's profile could not be had ([`ScenarioSpec::robot_profile`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ProfileError {
    /// The robot's URDF could not be read (the file and the parser's message, with its line).
    #[error("robot model: {0}")]
    Urdf(String),
    /// The scenario file's profile is missing or wrong: where, which key, and why.
    #[error(transparent)]
    Spec(#[from] SpecError),
}

/// A task's weight and stiffness `K_p` (1/s²; the damping is critical, `2 √K_p`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TaskTuning {
    /// Task weight.
    pub weight: Option<f64>,
    /// Stiffness `K_p` (1/s²).
    pub stiffness: Option<f64>,
}

/// The `[tasks]` table: each task's weight and gains.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TasksSpec {
    /// The human's posture and palm tracking.
    pub human: Option<TaskTuning>,
    /// The robot's CoM.
    pub robot_com: Option<TaskTuning>,
    /// The robot's posture.
    pub robot_posture: Option<TaskTuning>,
    /// The robot's mirrored hands.
    pub robot_hands: Option<TaskTuning>,
    /// The force regularisation `w ‖λ‖²` (weight only, 1/N²).
    pub forces: Option<TaskTuning>,
}

/// The `[contacts]` table.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactsSpec {
    /// Stiffness `K_p` (1/s²) of the contacts' kinematic rows (kinematic runs).
    pub stiffness: Option<f64>,
    /// Damping `K_d` (1/s) of the contacts' kinematic rows (kinematic runs).
    pub damping: Option<f64>,
    /// Time constant (s) of the grasp forces' new load sharing; 0 for none.
    pub grasp_force_time_constant_s: Option<f64>,
    /// The feet's friction cones: `"linearised"` (default, the paper's pyramids) or `"exact"`.
    pub friction: Option<crate::run::Friction>,
}

/// The `[robot]` table.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// A model of the cache by name (`jvrc1`, `talos`: the robots of [`crate::run::robot::BUILTIN`]).
    pub model: Option<String>,
    /// Or a URDF file (relative to the scenario file).
    pub urdf: Option<PathBuf>,
    /// The robot's profile (required for a robot without a built-in one; replaces a built-in one).
    pub profile: Option<ProfileTable>,
}

/// The `[robot.profile]` table: a [`RobotProfile`] as data, with its source (see the [module docs](self)).
/// Its name is the URDF's `<robot name>`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProfileTable {
    /// Where the numbers come from (required, not empty): papers, data files, measurements.
    pub source: String,
    /// The name people know the robot by; default the URDF's `<robot name>`.
    pub title: Option<String>,
    /// The ankle frames the soles are fixed to (left, right).
    pub feet: [String; 2],
    /// Centre of the sole rectangle in the ankle frame (m).
    pub sole_centre: [f64; 3],
    /// Half sizes of the sole rectangle along the ankle frame's x and y axes (m), in (0, 0.5].
    pub sole_half: [f64; 2],
    /// The palm frames added to the model (right, left).
    pub palms: [AddedFrame; 2],
    /// The chest box's link.
    pub chest_link: String,
    /// The chest box's centre in that link (m).
    pub chest_centre: [f64; 3],
    /// The chest box's half sizes (m), in (0, 0.5].
    pub chest_half: [f64; 3],
    /// How it stands.
    pub standing: StandingRecipe,
}

impl ProfileTable {
    /// The profile of the robot `name` (its URDF's `<robot name>`) this table describes, read from `file`.
    pub fn to_profile(&self, name: &str, file: PathBuf) -> RobotProfile {
        RobotProfile {
            name: name.to_string(),
            title: self.title.clone().unwrap_or_else(|| name.to_string()),
            feet: self.feet.clone(),
            sole_centre: self.sole_centre,
            sole_half: self.sole_half,
            palms: self.palms.clone(),
            chest_link: self.chest_link.clone(),
            chest_centre: self.chest_centre,
            chest_half: self.chest_half,
            standing: self.standing.clone(),
            source: self.source.clone(),
            origin: ProfileOrigin::ScenarioFile {
                file,
                replaces_builtin: BUILTIN.contains(&name),
            },
        }
    }
}

/// The fields of a `[robot.profile]` table, for messages.
const PROFILE_FIELDS: &str = "source, feet, sole_centre, sole_half, palms, chest_link, chest_centre, \
                              chest_half and [robot.profile.standing] (knees, hip_pitches, ankle_pitches, \
                              elbows, knee_rad, elbow_rad)";
/// The shipped example of a `[robot.profile]` table.
const PROFILE_EXAMPLE: &str = "scenarios/examples/custom-robot.toml";

/// Where a scenario's text came from, to say where a key was set in later errors.
#[derive(Clone, Debug, Default, PartialEq)]
struct Located {
    /// The file (or `"test.toml"`).
    origin: String,
    /// Its text.
    text: String,
    /// The `--set` assignments applied.
    sets: Vec<String>,
}

impl Located {
    /// An error about `key`: where it was set (the last `--set` of it, else its line in the file, else the
    /// line of its nearest enclosing key).
    fn at_key(&self, key: &str, message: String) -> SpecError {
        let set = self.sets.iter().rev().find(|s| {
            s.split('=').next().map(str::trim).is_some_and(|k| {
                key.strip_prefix(k)
                    .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
            })
        });
        let line = || {
            let mut k = key.to_string();
            loop {
                if let Some(l) = line_of(&self.text, &k) {
                    return Some(l);
                }
                if !k.starts_with("robot.profile") {
                    return None;
                }
                // `robot.profile.palms[0].link`: the line of `palms`, then of the table.
                let cut = k.rfind(['.', '['])?;
                k.truncate(cut);
            }
        };
        SpecError {
            origin: set.map_or_else(|| self.origin.clone(), |s| format!("--set {s}")),
            line: if set.is_some() { None } else { line() },
            message,
        }
    }
}

/// The `[human]` table: the generated subject.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HumanSpec {
    /// Stature (m); default the take's own.
    pub height_m: Option<f64>,
    /// Mass (kg).
    pub mass_kg: Option<f64>,
    /// `"male"` or `"female"` (the mass distribution).
    pub sex: Option<String>,
}

/// The `[simulator]` table.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimulatorSpec {
    /// `"kinematic"` or `"mujoco"`.
    pub engine: Option<String>,
    /// MuJoCo: `"torque"` or `"position"`.
    pub control: Option<String>,
    /// MuJoCo: the human `"torque"`-driven or `"kinematic"`.
    pub human: Option<String>,
    /// MuJoCo time step (s).
    pub step_s: Option<f64>,
}

/// The `mocap` table's options (`mocap.legs = "standing"`, `mocap.up = "y"`, `mocap.unit = "cm"`), beside its
/// `mocap.file`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MocapOptionsSpec {
    /// `"standing"`: hold untracked legs standing (an MVN `UpperBody` take); `"tracked"`: as recorded.
    pub legs: Option<String>,
    /// A BVH take's up axis, `"y"` or `"z"` (default: detected).
    pub up: Option<String>,
    /// A BVH take's length unit ([`parse_unit`]; default: detected).
    pub unit: Option<String>,
}

/// A scenario file (see the [module docs](self)).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// The experiment: `"balance-assist"` or `"pole-placement"`.
    pub scenario: String,
    /// `"single"` or `"cascaded"`.
    pub method: Option<String>,
    /// Control rate (Hz).
    pub rate_hz: Option<f64>,
    /// The take (MVNX or BVH), relative to the file: `mocap = "take.bvh"`, or `mocap.file = "take.bvh"`
    /// beside the options of [`ScenarioSpec::mocap_options`].
    pub mocap: Option<PathBuf>,
    /// How the take is read and used: `mocap.legs`, `mocap.up`, `mocap.unit`.
    #[serde(skip)]
    pub mocap_options: MocapOptionsSpec,
    /// Stop after this much of the take (s).
    pub duration_s: Option<f64>,
    /// Scale of the take's motion about its first frame.
    pub lean_scale: Option<f64>,
    /// `"moment-rule"` or `"fixed"`.
    pub com_target: Option<String>,
    /// The robot.
    #[serde(default)]
    pub robot: RobotSpec,
    /// The human subject.
    #[serde(default)]
    pub human: HumanSpec,
    /// The closed loop.
    #[serde(default)]
    pub simulator: SimulatorSpec,
    /// Task weights and gains.
    #[serde(default)]
    pub tasks: TasksSpec,
    /// Contact gains and the grasp forces' time constant.
    #[serde(default)]
    pub contacts: ContactsSpec,
    /// The folder of the file (relative paths are resolved against it).
    #[serde(skip)]
    pub base_dir: PathBuf,
    /// Where the text came from (for [`ScenarioSpec::robot_profile`]'s errors).
    #[serde(skip)]
    located: Located,
}

/// The accepted values of the scenarios' numbers, in the files and on the command lines.
/// Control rate: at 10 Hz a tick (0.1 s) is already a third of a standing humanoid's falling time
/// constant (√(h/g) ≈ 0.3 s), so slower loops cannot balance; 10 kHz is ten times the 1 kHz goal.
pub const RATE_HZ: Range = Range::closed(10.0, 10_000.0, "Hz");
/// Duration cut: positive; an hour is far beyond any take (the shipped ones last about 12 s) and its log at
/// 1 kHz would already hold 3.6 million rows.
pub const DURATION_S: Range = Range::above(0.0, 3600.0, "s");
/// Human stature: the generator's anthropometric tables ([`mrqp_human::HEIGHT_RANGE_M`]).
pub const HEIGHT_M: Range = Range::closed(mrqp_human::HEIGHT_RANGE_M.0, mrqp_human::HEIGHT_RANGE_M.1, "m");
/// Human mass: the generator's range ([`mrqp_human::MASS_RANGE_KG`]).
pub const MASS_KG: Range = Range::closed(mrqp_human::MASS_RANGE_KG.0, mrqp_human::MASS_RANGE_KG.1, "kg");
/// Physics step: MuJoCo's contacts of these models stay stable up to 2 ms (ADR 0011); it must also divide
/// the control period (checked after parsing).
pub const PHYSICS_STEP_S: Range = Range::above(0.0, 0.002, "s");
/// Scale of the take's motion about its first frame: 0 holds the first frame; at 10 the recorded lean
/// (the CoM 4.5 cm out of the support) becomes 45 cm, beyond any foothold, so larger scales only measure
/// the inverse kinematics failing.
pub const LEAN_SCALE: Range = Range::closed(0.0, 10.0, "");
/// A BVH take's up axis (`--mocap-up`, `mocap.up`): `y` or `z`.
pub fn parse_up(s: &str) -> Result<mrqp_mocap::UpAxis, String> {
    mrqp_mocap::UpAxis::parse(s).ok_or_else(|| format!("`{s}` is not an up axis: give y or z"))
}

/// A BVH take's length unit (`--mocap-unit`, `mocap.unit`), in metres: a name of
/// [`mrqp_mocap::skeleton::UNIT_NAMES`].
pub fn parse_unit(s: &str) -> Result<f64, String> {
    mrqp_mocap::skeleton::length_unit_m(s).ok_or_else(|| {
        let names: Vec<&str> = mrqp_mocap::skeleton::UNIT_NAMES.iter().map(|(n, _)| *n).collect();
        format!("`{s}` is not a length unit: give one of {}", names.join(", "))
    })
}

/// Weights, stiffnesses, dampings: non-negative and finite.
const NON_NEGATIVE: Range = Range::closed(0.0, f64::MAX, "");

/// The 1-based line where `key` (dotted) is set in `text`: its `[table]` or `table = {` and the key on a
/// line inside it; `None` when not found (a key set by `--set`, or a default).
fn line_of(text: &str, key: &str) -> Option<usize> {
    let parts: Vec<&str> = key.split('.').collect();
    let (last, tables) = parts.split_last()?;
    let mut table: Vec<String> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if let Some(h) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            table = h.split('.').map(|s| s.trim().to_string()).collect();
            if table == parts {
                return Some(i + 1);
            }
            continue;
        }
        let Some((k, rest)) = line.split_once('=') else {
            continue;
        };
        let k = k.trim();
        let here: Vec<&str> = table.iter().map(String::as_str).collect();
        if here == tables && k == *last {
            return Some(i + 1);
        }
        // A dotted key `mocap.legs = ...` (in its table, or at the top level).
        let dotted: Vec<&str> = here.iter().copied().chain(k.split('.').map(str::trim)).collect();
        if k.contains('.') && dotted == parts {
            return Some(i + 1);
        }
        // An inline table `name = { last = ... }` inside `tables[..n-1]`.
        if let Some((inline, outer)) = tables.split_last()
            && here == outer
            && k == *inline
            && rest.contains(&format!("{last} ="))
        {
            return Some(i + 1);
        }
    }
    None
}

/// Applies `key=value` (a dotted key, a TOML value or a bare string) to `table`.
fn set(table: &mut toml::Table, assignment: &str) -> Result<(), SpecError> {
    let err = |message: String| SpecError {
        origin: format!("--set {assignment}"),
        line: None,
        message,
    };
    let (key, value) = assignment
        .split_once('=')
        .ok_or_else(|| err("give key=value, e.g. --set human.mass_kg=80".into()))?;
    let (key, text) = (key.trim(), value.trim());
    let value = match toml::from_str::<toml::Table>(&format!("v = {text}")) {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(text.to_string())),
        Err(_) => toml::Value::String(text.to_string()),
    };
    let parts: Vec<&str> = key.split('.').collect();
    let Some((last, tables)) = parts.split_last() else {
        return Err(err("empty key".into()));
    };
    let mut t = table;
    for p in tables {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry
            .as_table_mut()
            .ok_or_else(|| err(format!("`{p}` is not a table")))?;
    }
    t.insert(last.to_string(), value);
    Ok(())
}

/// A `[robot.profile]` table's values: a `source`, positive half sizes, finite numbers.
fn check_profile(p: &ProfileTable) -> Result<(), (String, String)> {
    if p.source.trim().is_empty() {
        return Err((
            "robot.profile.source".into(),
            "is empty: say where the numbers come from (a paper, a data file, a measurement)".into(),
        ));
    }
    let range = |key: &str, xs: &[f64], r: &Range| match xs.iter().find(|x| !r.contains(**x)) {
        Some(x) => Err((format!("robot.profile.{key}"), format!("must be in {r}, got {x}"))),
        None => Ok(()),
    };
    range("sole_centre", &p.sole_centre, &PROFILE_OFFSET_M)?;
    range("sole_half", &p.sole_half, &PROFILE_HALF_M)?;
    range("chest_centre", &p.chest_centre, &PROFILE_OFFSET_M)?;
    range("chest_half", &p.chest_half, &PROFILE_HALF_M)?;
    for (i, palm) in p.palms.iter().enumerate() {
        range(&format!("palms[{i}].offset"), &palm.offset, &PROFILE_OFFSET_M)?;
    }
    let s = &p.standing;
    range("standing.knee_rad", &[s.knee_rad], &PROFILE_ANGLE_RAD)?;
    range("standing.elbow_rad", &[s.elbow_rad], &PROFILE_ANGLE_RAD)?;
    Ok(())
}

/// A profile's offsets (m, in a link frame): a humanoid's links are within 2 m of each other.
const PROFILE_OFFSET_M: Range = Range::closed(-2.0, 2.0, "m");
/// A profile's half sizes (sole, chest box; m): positive, and a half metre is beyond any humanoid's sole or
/// chest.
const PROFILE_HALF_M: Range = Range::above(0.0, 0.5, "m");
/// A profile's standing angles (rad): within a half turn.
const PROFILE_ANGLE_RAD: Range = Range::closed(-std::f64::consts::PI, std::f64::consts::PI, "rad");

impl ScenarioSpec {
    /// Reads the file at `path`, applies the `--set` assignments, checks every value.
    pub fn load(path: &Path, sets: &[String]) -> Result<Self, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|e| SpecError {
            origin: path.display().to_string(),
            line: None,
            message: format!("cannot read the scenario file: {e}"),
        })?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::parse(&text, &path.display().to_string(), base, sets)
    }

    /// Parses `text` (from `origin`, for the messages; relative paths against `base_dir`), applies the
    /// `--set` assignments, checks every value.
    pub fn parse(text: &str, origin: &str, base_dir: PathBuf, sets: &[String]) -> Result<Self, SpecError> {
        let at = |e: &toml::de::Error| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].lines().count().max(1));
            (line, e.message().to_string())
        };
        let mut table: toml::Table = toml::from_str(text).map_err(|e| {
            let (line, message) = at(&e);
            SpecError {
                origin: origin.to_string(),
                line,
                message: format!("not valid TOML: {message}"),
            }
        })?;
        for s in sets {
            set(&mut table, s)?;
        }
        // `mocap` is a file name, or a table of the file and its options: the options come out here.
        let mut mocap_options = MocapOptionsSpec::default();
        if let Some(toml::Value::Table(m)) = table.get("mocap").cloned() {
            let bad = |key: &str, message: String| SpecError {
                origin: origin.to_string(),
                line: line_of(text, &format!("mocap.{key}")).or_else(|| line_of(text, "mocap")),
                message: format!("`mocap.{key}` {message}"),
            };
            table.remove("mocap");
            for (k, v) in m {
                let toml::Value::String(v) = v else {
                    return Err(bad(&k, format!("must be a string, got {v}")));
                };
                match k.as_str() {
                    "file" => {
                        table.insert("mocap".to_string(), toml::Value::String(v));
                    }
                    "legs" => mocap_options.legs = Some(v),
                    "up" => mocap_options.up = Some(v),
                    "unit" => mocap_options.unit = Some(v),
                    _ => return Err(bad(&k, "is not a key: give file, legs, up or unit".to_string())),
                }
            }
        }
        let located = Located {
            origin: origin.to_string(),
            text: text.to_string(),
            sets: sets.to_vec(),
        };
        let at_key = |key: &str, message: String| located.at_key(key, message);
        let mut spec: ScenarioSpec =
            serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
                // The dotted key of the bad value ("contacts.friction"), "." when the file's top level.
                let key = e.path().to_string();
                let message = e.inner().message();
                let see = if key.starts_with("robot.profile") {
                    format!("(a [robot.profile] table has {PROFILE_FIELDS}; an example: {PROFILE_EXAMPLE})")
                } else {
                    "(see scenarios/*.toml for the keys and their values)".to_string()
                };
                if key == "." {
                    at_key(&key, format!("{message} {see}"))
                } else {
                    at_key(&key, format!("`{key}`: {message} {see}"))
                }
            })?;
        spec.base_dir = base_dir;
        spec.mocap_options = mocap_options;
        spec.check()
            .map_err(|(key, message)| at_key(&key, format!("`{key}` {message}")))?;
        spec.located = located;
        Ok(spec)
    }

    /// Every value in its range, every name one of its choices: `Err((key, what is accepted))`.
    fn check(&self) -> Result<(), (String, String)> {
        let one_of = |key: &str, v: &Option<String>, choices: &[&str]| match v {
            Some(v) if !choices.contains(&v.as_str()) => Err((
                key.to_string(),
                format!("is \"{v}\"; give one of {}", choices.join(", ")),
            )),
            _ => Ok(()),
        };
        let m = &self.mocap_options;
        one_of("mocap.legs", &m.legs, &["standing", "tracked"])?;
        if let Some(up) = &m.up {
            parse_up(up).map_err(|e| ("mocap.up".to_string(), e))?;
        }
        if let Some(unit) = &m.unit {
            parse_unit(unit).map_err(|e| ("mocap.unit".to_string(), e))?;
        }
        let range = |key: &str, v: Option<f64>, r: &Range| match v {
            Some(x) if !r.contains(x) => Err((key.to_string(), format!("must be in {r}, got {x}"))),
            _ => Ok(()),
        };
        let scenario = Some(self.scenario.clone());
        one_of("scenario", &scenario, &["balance-assist", "pole-placement"])?;
        one_of("method", &self.method, &["single", "cascaded"])?;
        one_of("com_target", &self.com_target, &["moment-rule", "fixed"])?;
        one_of("human.sex", &self.human.sex, &["male", "female"])?;
        one_of(
            "simulator.engine",
            &self.simulator.engine,
            &["kinematic", "mujoco"],
        )?;
        one_of(
            "simulator.control",
            &self.simulator.control,
            &["torque", "position"],
        )?;
        one_of("simulator.human", &self.simulator.human, &["torque", "kinematic"])?;
        one_of("robot.model", &self.robot.model, &BUILTIN)?;
        if let Some(p) = &self.robot.profile {
            check_profile(p)?;
        }
        range("rate_hz", self.rate_hz, &RATE_HZ)?;
        range("duration_s", self.duration_s, &DURATION_S)?;
        range("lean_scale", self.lean_scale, &LEAN_SCALE)?;
        range("human.height_m", self.human.height_m, &HEIGHT_M)?;
        range("human.mass_kg", self.human.mass_kg, &MASS_KG)?;
        range("simulator.step_s", self.simulator.step_s, &PHYSICS_STEP_S)?;
        let t = &self.tasks;
        for (name, task) in [
            ("human", t.human),
            ("robot_com", t.robot_com),
            ("robot_posture", t.robot_posture),
            ("robot_hands", t.robot_hands),
            ("forces", t.forces),
        ] {
            if let Some(task) = task {
                range(&format!("tasks.{name}.weight"), task.weight, &NON_NEGATIVE)?;
                range(&format!("tasks.{name}.stiffness"), task.stiffness, &NON_NEGATIVE)?;
            }
        }
        let c = &self.contacts;
        range("contacts.stiffness", c.stiffness, &NON_NEGATIVE)?;
        range("contacts.damping", c.damping, &NON_NEGATIVE)?;
        range(
            "contacts.grasp_force_time_constant_s",
            c.grasp_force_time_constant_s,
            &NON_NEGATIVE,
        )?;
        if self.robot.model.is_some() && self.robot.urdf.is_some() {
            return Err((
                "robot.urdf".into(),
                "and robot.model are both set; give one".into(),
            ));
        }
        Ok(())
    }

    /// The profile of the robot whose URDF is `urdf` (the file the run loads: `robot.urdf`, `robot.model`'s
    /// in the model cache, or the command line's): the `[robot.profile]` table where given (replacing a
    /// built-in one), else the built-in profile of the URDF's `<robot name>`, checked against the URDF.
    ///
    /// Errors: [`ProfileError::Urdf`], the URDF cannot be read; [`ProfileError::Spec`] (the file, the line,
    /// the key), a robot without a built-in profile and without the table (the message names the fields and
    /// the shipped example), or a frame, link or joint of the table that the URDF lacks (with the URDF's
    /// nearest names).
    pub fn robot_profile(&self, urdf: &Path) -> Result<RobotProfile, ProfileError> {
        let l = &self.located;
        let model = mrqp_urdf::load_file(urdf, mrqp_dynamics::RootJoint::FreeFlyer)
            .map_err(|e| ProfileError::Urdf(e.to_string()))?
            .spec;
        let name = model.name.as_str();
        let file = if l.origin.is_empty() {
            PathBuf::from("(no file)")
        } else {
            PathBuf::from(&l.origin)
        };
        let profile = match &self.robot.profile {
            Some(table) => table.to_profile(name, file),
            None => RobotProfile::builtin(name).ok_or_else(|| {
                let key = if self.robot.urdf.is_some() { "robot.urdf" } else { "robot.profile" };
                let mut e = l.at_key(
                    key,
                    format!(
                        "`robot.profile` is missing: the robot `{name}` of {} has no built-in profile (built in: \
                         {}); add a [robot.profile] table with {PROFILE_FIELDS}, as in {PROFILE_EXAMPLE}",
                        urdf.display(),
                        RobotProfile::known()
                    ),
                );
                if self.robot.urdf.is_none() {
                    e.line = None;
                }
                e
            })?,
        };
        profile.check_against(&model).map_err(|e| {
            let key = format!("robot.profile.{}", e.field);
            l.at_key(&key, format!("`{key}` {}", e.detail()))
        })?;
        Ok(profile)
    }

    /// The weights and gains: the file's where given, [`Tuning::default`]'s otherwise.
    pub fn tuning(&self) -> Tuning {
        let mut t = Tuning::default();
        let pick = |slot: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *slot = v;
            }
        };
        let tasks = &self.tasks;
        if let Some(x) = tasks.human {
            pick(&mut t.human_weight, x.weight);
            pick(&mut t.human_stiffness, x.stiffness);
        }
        if let Some(x) = tasks.robot_com {
            pick(&mut t.robot_com_weight, x.weight);
            pick(&mut t.robot_com_stiffness, x.stiffness);
        }
        if let Some(x) = tasks.robot_posture {
            pick(&mut t.robot_posture_weight, x.weight);
            pick(&mut t.robot_posture_stiffness, x.stiffness);
        }
        if let Some(x) = tasks.robot_hands {
            pick(&mut t.robot_hand_weight, x.weight);
            pick(&mut t.robot_hand_stiffness, x.stiffness);
        }
        if let Some(x) = tasks.forces {
            pick(&mut t.force_regularisation, x.weight);
        }
        pick(&mut t.contact_gains.stiffness, self.contacts.stiffness);
        pick(&mut t.contact_gains.damping, self.contacts.damping);
        pick(
            &mut t.grasp_force_time_constant_s,
            self.contacts.grasp_force_time_constant_s,
        );
        if let Some(f) = self.contacts.friction {
            t.friction = f;
        }
        t
    }

    /// The command-line options this file stands for (`--method single --rate 200 ...`), in the command
    /// line's syntax; options given after them on the command line take precedence.
    pub fn to_args(&self) -> Vec<String> {
        let mut a = Vec::new();
        let mut push = |flag: &str, v: String| {
            a.push(format!("--{flag}"));
            a.push(v);
        };
        let path = |p: &PathBuf| {
            let p = self.base_dir.join(p);
            std::fs::canonicalize(&p).unwrap_or(p).display().to_string()
        };
        if let Some(v) = &self.method {
            push("method", v.clone());
        }
        if let Some(v) = self.rate_hz {
            push("rate", v.to_string());
        }
        if let Some(v) = &self.mocap {
            push("mocap", path(v));
        }
        if let Some(v) = &self.mocap_options.up {
            push("mocap-up", v.clone());
        }
        if let Some(v) = &self.mocap_options.unit {
            push("mocap-unit", v.clone());
        }
        if let Some(v) = self.duration_s {
            push("duration", v.to_string());
        }
        if let Some(v) = self.lean_scale {
            push("lean-scale", v.to_string());
        }
        if let Some(v) = &self.com_target {
            push("com-target", v.clone());
        }
        if let Some(v) = &self.robot.model {
            push("robot", v.clone());
        }
        if let Some(v) = &self.robot.urdf {
            push("robot-urdf", path(v));
        }
        if let Some(v) = self.human.height_m {
            push("height", v.to_string());
        }
        if let Some(v) = self.human.mass_kg {
            push("mass", v.to_string());
        }
        if let Some(v) = &self.human.sex {
            push("sex", v.clone());
        }
        if let Some(v) = &self.simulator.engine {
            push("sim", v.clone());
        }
        if let Some(v) = &self.simulator.control {
            push("control", v.clone());
        }
        if let Some(v) = &self.simulator.human {
            push("human", v.clone());
        }
        if let Some(v) = self.simulator.step_s {
            push("physics-step", v.to_string());
        }
        if self.mocap_options.legs.as_deref() == Some("standing") {
            a.push("--legs-standing".to_string());
        }
        a
    }
}

impl fmt::Display for ScenarioSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}", self.scenario, self.to_args().join(" "))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]

    use super::*;

    fn parse(text: &str, sets: &[&str]) -> Result<ScenarioSpec, SpecError> {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        ScenarioSpec::parse(text, "test.toml", PathBuf::from("/base"), &sets)
    }

    #[test]
    fn the_shipped_files_parse_and_stand_for_the_defaults() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        for name in ["balance-assist", "pole-placement"] {
            let spec = ScenarioSpec::load(&root.join(format!("{name}.toml")), &[]).unwrap();
            assert_eq!(spec.scenario, name);
            assert_eq!(
                spec.tuning(),
                Tuning::default(),
                "{name}: the file's weights are the defaults"
            );
        }
    }

    #[test]
    fn errors_name_the_file_line_and_key() {
        let text = "scenario = \"balance-assist\"\nrate_hz = 200.0\n[human]\nmass_kg = 500.0\n";
        let e = parse(text, &[]).unwrap_err();
        assert_eq!((e.origin.as_str(), e.line), ("test.toml", Some(4)));
        assert!(
            e.to_string()
                .starts_with("test.toml:4: `human.mass_kg` must be in ["),
            "{e}"
        );
        let text = "scenario = \"balance-assist\"\n[tasks]\nrobot_com = { weight = -1.0 }\n";
        let e = parse(text, &[]).unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        assert!(
            e.to_string()
                .starts_with("test.toml:3: `tasks.robot_com.weight` must be in"),
            "{e}"
        );
        let e = parse("scenario = \"balance-assist\"\nrate = 200\n", &[]).unwrap_err();
        assert!(e.message.contains("rate"), "an unknown key is named: {e}");
        let e = parse("scenario = \"squat\"\n", &[]).unwrap_err();
        assert!(e.message.contains("balance-assist, pole-placement"), "{e}");
        let e = parse("scenario = \"balance-assist\"\nrate_hz = = 3\n", &[]).unwrap_err();
        assert_eq!(e.line, Some(2), "a syntax error has its line: {e}");
        // A value of the wrong type or outside an enum's choices: its key and line too.
        let text = "scenario = \"balance-assist\"\n[contacts]\nstiffness = 100.0\nfriction = \"exakt\"\n";
        let e = parse(text, &[]).unwrap_err();
        assert_eq!(e.line, Some(4), "{e}");
        assert!(
            e.to_string()
                .starts_with("test.toml:4: `contacts.friction`: unknown variant `exakt`"),
            "{e}"
        );
        let text = "scenario = \"balance-assist\"\n[tasks]\nhuman = { weight = \"heavy\" }\n";
        let e = parse(text, &[]).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("test.toml:3: `tasks.human.weight`: invalid type"),
            "{e}"
        );
        // Set on the command line: the `--set` is named, not a line of the file.
        let e = parse(
            "scenario = \"balance-assist\"\n",
            &["contacts.friction=\"exakt\""],
        )
        .unwrap_err();
        assert_eq!(
            (e.origin.as_str(), e.line),
            ("--set contacts.friction=\"exakt\"", None),
            "{e}"
        );
    }

    #[test]
    fn set_overrides_change_one_value_and_are_checked() {
        let text = "scenario = \"balance-assist\"\n[human]\nmass_kg = 70.0\n";
        let spec = parse(
            text,
            &[
                "human.mass_kg=80",
                "tasks.robot_com.weight=500",
                "method=cascaded",
            ],
        )
        .unwrap();
        assert_eq!(spec.human.mass_kg, Some(80.0));
        assert_eq!(spec.tuning().robot_com_weight, 500.0);
        assert_eq!(spec.method.as_deref(), Some("cascaded"));
        assert!(spec.to_args().windows(2).any(|w| w == ["--mass", "80"]));
        let e = parse(text, &["rate_hz=1e9"]).unwrap_err();
        assert!(
            e.to_string().contains("`rate_hz` must be in [10, 10000] Hz"),
            "{e}"
        );
        assert!(parse(text, &["no-equals-sign"]).is_err());
    }

    #[test]
    fn relative_paths_are_the_file_s() {
        let spec = parse("scenario = \"pole-placement\"\nmocap = \"takes/a.mvnx\"\n", &[]).unwrap();
        assert!(
            spec.to_args()
                .windows(2)
                .any(|w| w == ["--mocap", "/base/takes/a.mvnx"])
        );
        assert!(
            parse(
                "scenario = \"pole-placement\"\n[robot]\nmodel = \"jvrc1\"\nurdf = \"x.urdf\"\n",
                &[]
            )
            .is_err()
        );
    }

    #[test]
    fn the_mocap_table_gives_the_file_and_its_options() {
        let text = "scenario = \"balance-assist\"\nmocap.file = \"takes/u.bvh\"\nmocap.legs = \"standing\"\n\
                    mocap.up = \"z\"\nmocap.unit = \"cm\"\n";
        let spec = parse(text, &[]).unwrap();
        let args = spec.to_args();
        for want in [
            &["--mocap", "/base/takes/u.bvh"][..],
            &["--mocap-up", "z"],
            &["--mocap-unit", "cm"],
            &["--legs-standing"],
        ] {
            assert!(
                args.windows(want.len()).any(|w| w == want),
                "{want:?} in {args:?}"
            );
        }
        // A plain file name has no options.
        let plain = parse("scenario = \"balance-assist\"\nmocap = \"a.mvnx\"\n", &[]).unwrap();
        assert_eq!(plain.mocap_options, MocapOptionsSpec::default());
        assert!(
            !plain
                .to_args()
                .iter()
                .any(|a| a.starts_with("--legs") || a.starts_with("--mocap-u"))
        );
        // Wrong values and keys are refused with the line and the key.
        for (bad, key, line) in [
            ("mocap.legs = \"sitting\"", "mocap.legs", 2),
            ("mocap.up = \"x\"", "mocap.up", 2),
            ("mocap.unit = \"furlong\"", "mocap.unit", 2),
            ("mocap.speed = \"fast\"", "mocap.speed", 2),
        ] {
            let e = parse(&format!("scenario = \"balance-assist\"\n{bad}\n"), &[]).unwrap_err();
            assert!(e.message.contains(&format!("`{key}`")), "{e}");
            assert_eq!(e.line, Some(line), "{e}");
        }
    }
}

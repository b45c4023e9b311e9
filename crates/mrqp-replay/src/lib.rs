//! The 3D replay of a scenario run: `replay.html`, one self-contained file that opens offline in a current
//! browser (no server, nothing fetched when it is opened), built on three.js, which is inlined.
//!
//! [`write`] takes the models of the run's entities and the per-tick logs the scenario wrote (`log.csv`
//! and the comparison runs' `log_<method>.csv`), and writes a page that shows, in a Z-up world with a floor
//! grid:
//!
//! - the robot with its own meshes (its URDF's visuals, COLLADA meshes and their textures, each file
//!   inlined once and shared by every run that shows the robot), the human as the inertia-equivalent
//!   ellipsoids of its segments ([`shapes`]), the pole as its inertia-equivalent cylinder;
//! - the contact forces as red arrows ([`ContactArrow`]), the support polygons and the CoM ground
//!   projections, the human's motion-capture reference as a ghost when the log has it ([`Ghost`]);
//! - a timeline (play, pause, scrub, speed), camera presets, the logged time series with a cursor, the
//!   phase and the QP status, and the comparison runs, which can be toggled into the scene.
//!
//! **What is computed here.** Every display frame (the ticks closest to multiples of
//! `1 / display_rate_hz`, plus the last tick) gets the world placement of every drawn link of every entity
//! by the forward kinematics of `mrqp-dynamics` on the logged configuration; the page only places objects
//! and interpolates between frames. Contact arrows start at the frame origin named by their
//! [`ArrowAt`], or, for floor contacts, at the centre of pressure on `z = 0` computed from the logged wrench.
//!
//! **Data format** (see `docs/adr/` for the choices): the page carries a JSON description (`meta`) and one
//! data block per run, channels of quantised, delta-coded integers, gzipped (module `encode`); the library,
//! the meshes and the URDFs are gzipped too; the page inflates them with the browser's
//! `DecompressionStream`. The human's model is also inlined as URDF (`mrqp_urdf::write_urdf`), so that a
//! checker can recompute its poses from the log.
//!
//! **A damaged or partial log** (a run stopped early, a truncated last line) gives a page with what was
//! logged and the reasons in its warnings; a run whose log cannot be read at all is listed with its
//! reason. Only a missing library or mesh, or an input that makes no sense, is an error.
//!
//! **The page's JavaScript interface** (`window.mrqpReplay`, for tests and scripts): `ready` (a promise),
//! `seek(t)`, `play()`, `pause()`, `setSpeed(x)`, `setView(name)`, `setRunVisible(i, on)`,
//! `drawnPoses()`, `drawnArrows()`, `quality()`, `setQuality(mode)` (`auto`, `full`, `fast`),
//! `measureFps(seconds, mode, opts)` (mode `full`, or the baselines `shadow-kept`, `empty`, `no-webgl`; opts
//! the quality, a resolution scale, shadow-map size and detail, parts of the scene left out); see
//! `web/replay.js`.
//!
//! **Drawing quality.** The page starts in `auto`: while frames take longer than the display's period it
//! lowers the resolution (a smaller pixel ratio, the canvas stretched), then the shadow map, then the human's
//! and the pole's tessellation, and raises them again when frames keep the display's rate; `full` and `fast`
//! fix the best and the lowest level (side panel, or `#quality=full` in the address). `?antialias=0` makes
//! the renderer without multisampling.

mod assets;
mod collision;
mod columns;
mod encode;
mod error;
mod frames;
mod html;
mod log;
pub mod shapes;

use std::path::{Path, PathBuf};

use mrqp_dynamics::Model;

pub use assets::web_dir;
pub use columns::state_columns;
pub use error::ReplayError;
pub use frames::{DrawnLinks, RunData};
pub use html::Written;

/// The default number of display frames per second (Hz): the page interpolates between them.
pub const DISPLAY_RATE_HZ: f64 = 50.0;

/// How an entity is drawn.
#[derive(Clone, Copy, Debug)]
pub enum Look<'a> {
    /// Its URDF's visuals (meshes resolved in `<URDF folder>/meshes`).
    Urdf(&'a Path),
    /// The inertia-equivalent ellipsoid of each segment of a generated human.
    Human(&'a mrqp_human::HumanModel),
    /// The inertia-equivalent solid cylinder of each body with mass (an object such as the pole).
    Cylinder,
}

/// An entity of the scenes: its log name, its model and how it is drawn.
#[derive(Clone, Copy, Debug)]
pub struct Entity<'a> {
    /// The entity's name in the logs: its configuration is in the columns
    /// [`state_columns`]`(name, model)[..nq]` (`<name>_q_base_x`, ..., `<name>_q_<joint>`), or `<name>_q0 ..
    /// <name>_q<nq-1>` in older logs.
    pub name: &'a str,
    /// Its compiled model (the one the run used: the log's `q` layout is this model's).
    pub model: &'a Model,
    /// How it is drawn.
    pub look: Look<'a>,
}

/// A translucent copy of an entity's model at another logged configuration: the human's motion-capture
/// reference beside the reconstruction.
#[derive(Clone, Copy, Debug)]
pub struct Ghost<'a> {
    /// The configuration's columns are [`state_columns`]`(prefix, model)[..nq]` (e.g. `human_ref_q_base_x`, ...), or
    /// `<prefix>_q0 .. <prefix>_q<nq-1>` in older logs.
    pub prefix: &'a str,
    /// The entity whose model and look it has.
    pub of: &'a str,
    /// What it is, for the legend.
    pub label: &'a str,
}

/// Where a contact's force arrow starts.
#[derive(Clone, Debug, PartialEq)]
pub enum ArrowAt {
    /// The origin of this frame of the contact's entity (a palm).
    Frame(String),
    /// The centre of pressure on the floor `z = 0`, from the wrench's moment about the world origin:
    /// `p = (−n_y / f_z, n_x / f_z, 0)` (a sole).
    Floor,
}

/// A contact drawn as an arrow: the force its entity receives.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactArrow {
    /// The contact's name in the logs: its wrench on `entity` (world axes, N and N·m about the world
    /// origin) is in the columns `<name>_fx_n, _fy_n, _fz_n, _nx_nm, _ny_nm, _nz_nm`.
    pub contact: String,
    /// The entity receiving the wrench.
    pub entity: String,
    /// Where the arrow starts.
    pub at: ArrowAt,
}

/// The convex shape of a [`CollisionShape`], in its own frame (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CollisionKind {
    /// A ball of this radius centred at the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// The points within `radius` of the segment `a`-`b`.
    Capsule {
        /// First end point (m).
        a: [f64; 3],
        /// Second end point (m).
        b: [f64; 3],
        /// Radius (m).
        radius: f64,
    },
    /// A box centred at the origin, axis-aligned in its frame.
    Box {
        /// Half extents along x, y, z (m).
        half_extents: [f64; 3],
    },
}

/// A collision geometry the controller keeps away from another, drawn in the page's "collision geometry"
/// layer (hidden until toggled on): a convex shape fixed in a frame of an entity.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionShape {
    /// The entity (an [`Entity::name`]).
    pub entity: String,
    /// The frame of the entity's model that carries it (any kind: a body or an operational frame).
    pub frame: String,
    /// Its name (shown in the page).
    pub name: String,
    /// The shape.
    pub kind: CollisionKind,
    /// Its placement in `frame`.
    pub frame_from_shape: mrqp_dynamics::spatial::Se3,
}

/// One run to show.
#[derive(Clone, Debug, PartialEq)]
pub struct RunInput {
    /// What it is ("single MRQP", "hand target only", ...).
    pub label: String,
    /// Its per-tick log (the scenario's CSV format).
    pub log: PathBuf,
    /// The support polygons drawn on the floor: entity name and vertices (m, counter-clockwise).
    pub supports: Vec<(String, Vec<[f64; 2]>)>,
    /// Why the run stopped early, if it did (shown in the page).
    pub stopped: Option<String>,
}

/// Everything [`write`] needs.
#[derive(Clone, Debug)]
pub struct ReplayInput<'a> {
    /// The page's title (scenario, method).
    pub title: String,
    /// A line under the title (engine, control mode, rate).
    pub subtitle: String,
    /// The entities (the first is the one the camera presets look at from the front: the robot).
    pub entities: Vec<Entity<'a>>,
    /// Ghosts (drawn when a run's log has their columns).
    pub ghosts: Vec<Ghost<'a>>,
    /// Contact arrows (drawn when a run's log has their columns).
    pub contacts: Vec<ContactArrow>,
    /// Collision geometries (the "collision geometry" layer).
    pub collision: Vec<CollisionShape>,
    /// The runs; the first is the main run, the others are comparisons (hidden until toggled on).
    pub runs: Vec<RunInput>,
    /// The run's `summary.json` content, shown in the page.
    pub summary: Option<serde_json::Value>,
    /// three.js's folder (`<model cache>/web`); `None`: [`web_dir`] finds it from the robot's URDF.
    pub web_dir: Option<PathBuf>,
    /// Display frames per second (Hz, in `[1, 1000]`).
    pub display_rate_hz: f64,
}

/// A replay ready to be written: the runs' frames computed, the assets read.
#[derive(Debug)]
pub struct Replay {
    /// The runs' display frames (public so that tests can alter a page on purpose).
    pub runs: Vec<RunData>,
    page: html::Page,
}

impl Replay {
    /// Computes every run's display frames and reads the assets.
    pub fn build(input: &ReplayInput) -> Result<Replay, ReplayError> {
        if !(input.display_rate_hz.is_finite() && (1.0..=1000.0).contains(&input.display_rate_hz)) {
            return Err(ReplayError::Input(format!(
                "display rate {} Hz is outside [1, 1000] Hz; {DISPLAY_RATE_HZ} is the default",
                input.display_rate_hz
            )));
        }
        if input.runs.is_empty() {
            return Err(ReplayError::Input("no run to show".into()));
        }
        if input.entities.is_empty() {
            return Err(ReplayError::Input("no entity to draw".into()));
        }
        let page = html::Page::assemble(input)?;
        let runs = input
            .runs
            .iter()
            .map(|r| frames::run_data(input, &page.tracked, r))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Replay { runs, page })
    }

    /// Writes the page to `path` (through a temporary file beside it, so that a crash never leaves half a
    /// page behind).
    pub fn write(&self, path: &Path) -> Result<Written, ReplayError> {
        self.page.write(path, &self.runs)
    }
}

/// Builds and writes the replay of `input` to `path` (usually `<output folder>/replay.html`).
pub fn write(path: &Path, input: &ReplayInput) -> Result<Written, ReplayError> {
    Replay::build(input)?.write(path)
}

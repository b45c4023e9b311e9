//! Logs (CSV), metrics, plots (PNG and SVG) and the JSON summary of a scenario run.
//!
//! The runner of a scenario uses this module in four places:
//! - per tick: one [`CsvLog`] row (time, states, errors, forces...) and [`Progress::inc`];
//! - at the end: [`Stats`] of the logged series, folded into a [`Summary`];
//! - figures: [`write_figure`] (stacked [`LinePlot`] panels, e.g. the paper's Fig. 4 and 6) and
//!   [`write_top_view`] (support polygons and CoM paths in the ground plane), each as PNG and SVG;
//! - [`write_summary`] to `summary.json`, listing the plot files.
//!
//! Every file is written under a temporary name and renamed when complete ([`StagedFile`]): a failure
//! leaves no partial file. The log's state columns are named after the joints ([`state_columns`]). The
//! command lines print errors with [`error_chain`] and bound their numbers with [`Range`].
//!
//! Units are SI (m, N, s, Hz), step times in µs. Every fallible function returns [`ReportError`]; none
//! panics on its input.

mod atomic;
mod cli;
mod csv;
mod error;
mod physics;
mod plot;
mod progress;
mod stats;
mod summary;

pub use atomic::{StagedFile, write_atomic};
pub use cli::{Range, error_chain};
pub use csv::{CsvLog, read_columns};
pub use error::ReportError;
pub use mrqp_replay::state_columns;
pub use physics::{PhysicsRun, PhysicsSummary};
pub use plot::{
    FIGURE_WIDTH, Figure, GroundPath, GroundPolygon, LinePlot, PANEL_HEIGHT, Series, TITLE_HEIGHT,
    TOP_PANEL_SIZE, TopPanel, TopView, write_figure, write_top_view,
};
pub use progress::Progress;
pub use stats::{Stats, max_step, quantile};
pub use summary::{
    Comparison, LiveSummary, MaxRms, Method, MinMean, PullForce, StepTime, Summary, Tracking,
    grasp_force_max_steps, read_summary, write_summary,
};

//! The paper's experiments (section IV) end to end: synthetic human motions ([`synth`]), closed-loop runs
//! of the MRQP controller, and their logs, metrics, plots and summaries ([`report`]).

pub mod report;
pub mod run;
pub mod spec;
pub mod synth;

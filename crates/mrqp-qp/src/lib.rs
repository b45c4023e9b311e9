//! The QP layer of mrqp: a dense QP problem type, the [`QpBackend`] trait and two backends.
//!
//! $$
//! \begin{aligned}
//! \min_{x \in \mathbb R^n}\ & \tfrac12 x^\top H x + g^\top x \\
//! \text{s.t. }\ & A_{eq} x = b_{eq}, \quad l \le C x \le u, \quad lb \le x \le ub, \\
//! & D x + e \in \mathcal K_{k_1} \times \dots \times \mathcal K_{k_p}
//! \end{aligned}
//! $$
//!
//! with `H` symmetric positive semi-definite, `±∞` allowed in `l, u, lb, ub`, and optional second-order cones
//! `K_k = { s ∈ ℝᵏ | ‖(s₁, …, s_{k−1})‖ ≤ s₀ }` (e.g. exact Coulomb friction cones); a problem without cone
//! rows is a plain QP.
//!
//! * [`QpProblem`] owns preallocated dense column-major storage sized once from [`QpDims`]; each control tick
//!   overwrites its values. [`QpProblem::validate`] turns bad values into a [`QpError`].
//! * [`QpBackend`] is the solver interface: [`setup`](QpBackend::setup) once, [`solve`](QpBackend::solve)
//!   each tick. The outcome is a [`SolveReport`] with a [`SolveStatus`] (infeasibility is a status, not an
//!   error), and [`Multipliers`] carry the duals in one sign convention.
//! * [`ActiveSetBackend`]: a dense dual active-set method (Goldfarb–Idnani in DAQP's range-space form) with
//!   warm starts from the previous working set and a block-diagonal Hessian factorisation; allocation-free
//!   after setup. The real-time path. It does not solve cone rows ([`QpError::Unsupported`]).
//! * [`ClarabelBackend`]: Clarabel's interior-point method, the reference backend, and the one for cone rows.
//! * [`QpAssembler`] ([`assembly`]): fills the problem of one tick from the task and constraint rows of
//!   `mrqp-tasks`, over a `VariableLayout`, exploiting the rows' block structure; allocation-free.
//! * [`dump`]: the QP dump, a solver-neutral binary record of the problems a run solved and the project's
//!   answers (`docs/qp-dump.md`), written to and read from any stream.
//! * `testing` (with the `testing` feature): seeded generators of small QPs and of whole-body-like multi-robot
//!   QPs for tests and benchmarks.
//!
//! The choice between the backends and the measured numbers are in `docs/adr/0003-qp-solvers.md`.

#![forbid(unsafe_code)]
#![allow(non_snake_case)]

pub mod active_set;
pub mod assembly;
pub mod backend;
pub mod clarabel_backend;
pub mod dump;
pub mod error;
pub mod problem;
#[cfg(feature = "testing")]
pub mod testing;

pub use active_set::{ActiveConstraint, ActiveSetBackend, ActiveSetSettings, ActiveSide};
pub use assembly::{AssemblyError, QpAssembler};
pub use backend::{Multipliers, QpBackend, SolveReport, SolveStatus};
pub use clarabel_backend::{ClarabelBackend, ClarabelSettings, PatternSource};
pub use dump::{DumpContact, DumpError, DumpSolution, QpDumpReader, QpDumpWriter, QpRecord, Stage};
pub use error::QpError;
pub use problem::{QpDims, QpProblem};

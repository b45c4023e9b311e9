//! Preallocated row storage: [`TaskRows`] (least-squares cost rows), [`ConstraintRows`] (two-sided linear
//! rows) and [`BoundRows`] (bounds on one variable block).
//!
//! # Sign convention (once for the whole crate)
//!
//! A task writes a matrix `J` (k × n, stored as k × size pieces over an explicit list of variable blocks;
//! all other columns are zero) and a right-hand side `r` (k) such that its cost is
//!
//! ```text
//! cost(x) = Σ_i weights_i · (J x − r)_i²  =  w ‖J x − r‖²_W ,   weights_i = w · W_i
//! ```
//!
//! For a task with residual `e`, drift `J̇ v` and desired acceleration `ÿ* = −K_p e − K_d ė + ÿ_ref`:
//! `J x = J q̈` and `r = ÿ* − J̇ v`. In the dense QP form `½ xᵀ H x + gᵀ x` the assembly adds
//! `H += 2 Jᵀ diag(weights) J`, `g += −2 Jᵀ diag(weights) r` (or both halved, consistently for every task).
//!
//! A constraint writes `J` and bounds `lower ≤ J x ≤ upper` (equality: `lower = upper`; one-sided: `±∞`).
//! Rows are never added or removed after construction: an inactive row has infinite bounds.

use faer::{Mat, MatMut, MatRef};

use crate::common::check_weights;
use crate::error::TaskError;
use crate::layout::{VariableBlock, VariableLayout};
use std::ops::Range;

/// A piece of `J` over one variable block: `k × size` where `size` is the block's width.
#[derive(Clone, Debug)]
pub struct RowBlock {
    /// The variable block.
    pub block: VariableBlock,
    /// Its columns in `x`.
    pub columns: Range<usize>,
    /// The `k × size` matrix piece.
    pub matrix: Mat<f64>,
}

/// `k` rows of a matrix `J` over `x`, stored as pieces over an explicit list of distinct variable blocks.
#[derive(Clone, Debug)]
pub struct BlockRows {
    rows: usize,
    n: usize,
    blocks: Vec<RowBlock>,
}

impl BlockRows {
    /// `k` zero rows over the given (distinct) blocks of `layout`.
    pub fn new(layout: &VariableLayout, k: usize, blocks: &[VariableBlock]) -> Result<Self, TaskError> {
        let mut out = Vec::with_capacity(blocks.len());
        for (i, &b) in blocks.iter().enumerate() {
            if blocks[..i].contains(&b) {
                return Err(TaskError::InvalidParameter {
                    what: "row blocks",
                    reason: "a variable block appears twice",
                });
            }
            let columns = layout.block(b)?;
            out.push(RowBlock {
                block: b,
                matrix: Mat::zeros(k, columns.len()),
                columns,
            });
        }
        Ok(BlockRows {
            rows: k,
            n: layout.n(),
            blocks: out,
        })
    }

    /// Number of rows `k`.
    pub fn nrows(&self) -> usize {
        self.rows
    }
    /// Number of columns of the full `J`: the layout's `n`.
    pub fn ncols(&self) -> usize {
        self.n
    }
    /// The pieces, in the order given at construction.
    pub fn blocks(&self) -> &[RowBlock] {
        &self.blocks
    }
    /// The piece over block number `i` (order of construction).
    pub fn piece(&self, i: usize) -> MatRef<'_, f64> {
        self.blocks[i].matrix.as_ref()
    }
    /// Mutable piece over block number `i` (order of construction).
    pub fn piece_mut(&mut self, i: usize) -> MatMut<'_, f64> {
        self.blocks[i].matrix.as_mut()
    }
    /// The piece over variable block `b`, if present.
    pub fn piece_of(&self, b: VariableBlock) -> Option<MatRef<'_, f64>> {
        self.blocks
            .iter()
            .find(|p| p.block == b)
            .map(|p| p.matrix.as_ref())
    }
    /// Sets every entry to zero.
    pub fn clear(&mut self) {
        for b in &mut self.blocks {
            b.matrix.fill(0.0);
        }
    }
    /// `out = J x` (k), `x`: n.
    pub fn mul(&self, x: &[f64], out: &mut [f64]) -> Result<(), TaskError> {
        if x.len() != self.n {
            return Err(TaskError::WrongSize {
                what: "x",
                expected: self.n,
                got: x.len(),
            });
        }
        if out.len() != self.rows {
            return Err(TaskError::WrongSize {
                what: "out",
                expected: self.rows,
                got: out.len(),
            });
        }
        out.fill(0.0);
        for b in &self.blocks {
            for (j, c) in b.columns.clone().enumerate() {
                let xc = x[c];
                if xc != 0.0 {
                    // A piece's column is contiguous (column-major `k × size`): one pass, no index checks.
                    for (o, &m) in out.iter_mut().zip(b.matrix.col_as_slice(j)) {
                        *o += m * xc;
                    }
                }
            }
        }
        Ok(())
    }
    /// Writes the dense `J` (k × n) into `out`, zero outside the blocks.
    pub fn write_dense(&self, mut out: MatMut<'_, f64>) -> Result<(), TaskError> {
        if out.nrows() != self.rows || out.ncols() != self.n {
            return Err(TaskError::WrongSize {
                what: "dense J (k x n)",
                expected: self.rows * self.n,
                got: out.nrows() * out.ncols(),
            });
        }
        out.fill(0.0);
        for b in &self.blocks {
            for (j, c) in b.columns.clone().enumerate() {
                for i in 0..self.rows {
                    out[(i, c)] = b.matrix[(i, j)];
                }
            }
        }
        Ok(())
    }
    /// The dense `J` (k × n), allocated (for tests and diagnostics, not for the control loop).
    pub fn to_dense(&self) -> Mat<f64> {
        let mut m = Mat::zeros(self.rows, self.n);
        for b in &self.blocks {
            for (j, c) in b.columns.clone().enumerate() {
                for i in 0..self.rows {
                    m[(i, c)] = b.matrix[(i, j)];
                }
            }
        }
        m
    }
}

/// Cost rows of a task: `cost(x) = Σ_i weights_i (J x − r)_i²` (see the module docs for the convention).
#[derive(Clone, Debug)]
pub struct TaskRows {
    /// `J` (k × n) as pieces over the task's blocks.
    pub jacobian: BlockRows,
    /// `r` (k).
    pub rhs: Vec<f64>,
    /// Per-row weights `w · W_i` (k), `>= 0`: written by [`set_weight`](Self::set_weight) and
    /// [`set_dim_weights`](Self::set_dim_weights) (a task's rows are reached only through
    /// [`Task`](crate::Task), which exposes those two alone).
    pub weights: Vec<f64>,
    /// The task weight `w`.
    weight: f64,
    /// The per-row weights `W_i` (k).
    dim_weights: Vec<f64>,
}

impl TaskRows {
    /// `k` zero rows over `blocks`, with unit weights.
    pub fn new(layout: &VariableLayout, k: usize, blocks: &[VariableBlock]) -> Result<Self, TaskError> {
        Ok(TaskRows {
            jacobian: BlockRows::new(layout, k, blocks)?,
            rhs: vec![0.0; k],
            weights: vec![1.0; k],
            weight: 1.0,
            dim_weights: vec![1.0; k],
        })
    }
    /// `k` zero rows over `blocks` with task weight `weight` (`>= 0`) and unit per-row weights.
    pub fn weighted(
        layout: &VariableLayout,
        k: usize,
        blocks: &[VariableBlock],
        weight: f64,
    ) -> Result<Self, TaskError> {
        let mut rows = TaskRows::new(layout, k, blocks)?;
        rows.set_weight(weight)?;
        Ok(rows)
    }
    /// The task weight `w`.
    pub fn weight(&self) -> f64 {
        self.weight
    }
    /// The per-row weights `W_i` (k).
    pub fn dim_weights(&self) -> &[f64] {
        &self.dim_weights
    }
    /// Sets the task weight `w >= 0` (the rows' weights become `w · W_i`).
    pub fn set_weight(&mut self, weight: f64) -> Result<(), TaskError> {
        check_weights(weight, &self.dim_weights, self.nrows())?;
        self.weight = weight;
        self.apply_weights();
        Ok(())
    }
    /// Sets the per-row weights `W_i` (k values `>= 0`, in the task's row order).
    pub fn set_dim_weights(&mut self, dim_weights: &[f64]) -> Result<(), TaskError> {
        check_weights(self.weight, dim_weights, self.nrows())?;
        self.dim_weights.copy_from_slice(dim_weights);
        self.apply_weights();
        Ok(())
    }
    /// Number of rows `k`.
    pub fn nrows(&self) -> usize {
        self.rhs.len()
    }
    /// The cost `Σ_i weights_i (J x − r)_i²` at `x` (n). Allocates a k-vector (diagnostics).
    pub fn cost(&self, x: &[f64]) -> Result<f64, TaskError> {
        let mut jx = vec![0.0; self.nrows()];
        self.jacobian.mul(x, &mut jx)?;
        Ok(jx
            .iter()
            .zip(&self.rhs)
            .zip(&self.weights)
            .map(|((a, r), w)| w * (a - r) * (a - r))
            .sum())
    }
    /// The cost `Σ_i weights_i (J x − r)_i²` at `x` (n), with `scratch` (at least k entries) for `J x`.
    /// Allocation-free.
    pub fn cost_with(&self, x: &[f64], scratch: &mut [f64]) -> Result<f64, TaskError> {
        let k = self.nrows();
        if scratch.len() < k {
            return Err(TaskError::WrongSize {
                what: "cost scratch",
                expected: k,
                got: scratch.len(),
            });
        }
        let jx = &mut scratch[..k];
        self.jacobian.mul(x, jx)?;
        Ok(jx
            .iter()
            .zip(&self.rhs)
            .zip(&self.weights)
            .map(|((a, r), w)| w * (a - r) * (a - r))
            .sum())
    }
    fn apply_weights(&mut self) {
        for (o, d) in self.weights.iter_mut().zip(&self.dim_weights) {
            *o = self.weight * d;
        }
    }
}

/// Linear constraint rows `lower ≤ J x ≤ upper`.
#[derive(Clone, Debug)]
pub struct ConstraintRows {
    /// `J` (k × n) as pieces over the constraint's blocks.
    pub jacobian: BlockRows,
    /// Lower bounds (k), `−∞` allowed.
    pub lower: Vec<f64>,
    /// Upper bounds (k), `+∞` allowed.
    pub upper: Vec<f64>,
}

impl ConstraintRows {
    /// `k` zero rows over `blocks`, inactive (infinite bounds).
    pub fn new(layout: &VariableLayout, k: usize, blocks: &[VariableBlock]) -> Result<Self, TaskError> {
        Ok(ConstraintRows {
            jacobian: BlockRows::new(layout, k, blocks)?,
            lower: vec![f64::NEG_INFINITY; k],
            upper: vec![f64::INFINITY; k],
        })
    }
    /// Number of rows `k`.
    pub fn nrows(&self) -> usize {
        self.lower.len()
    }
    /// Whether row `i` is an equality (`lower == upper`).
    pub fn is_equality(&self, i: usize) -> bool {
        self.lower[i] == self.upper[i]
    }
    /// The largest violation `max_i max(lower_i − (Jx)_i, (Jx)_i − upper_i, 0)` at `x`. Allocates (diagnostics).
    pub fn max_violation(&self, x: &[f64]) -> Result<f64, TaskError> {
        let mut jx = vec![0.0; self.nrows()];
        self.jacobian.mul(x, &mut jx)?;
        Ok(jx
            .iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(a, (l, u))| (l - a).max(a - u).max(0.0))
            .fold(0.0, f64::max))
    }
}

/// Bounds `lower ≤ x[block] ≤ upper` on one variable block.
#[derive(Clone, Debug)]
pub struct BoundRows {
    /// The block.
    pub block: VariableBlock,
    /// Its columns in `x`.
    pub columns: Range<usize>,
    /// Lower bounds (block size), `−∞` allowed.
    pub lower: Vec<f64>,
    /// Upper bounds (block size), `+∞` allowed.
    pub upper: Vec<f64>,
}

impl BoundRows {
    /// Infinite bounds on `block`.
    pub fn new(layout: &VariableLayout, block: VariableBlock) -> Result<Self, TaskError> {
        let columns = layout.block(block)?;
        let k = columns.len();
        Ok(BoundRows {
            block,
            columns,
            lower: vec![f64::NEG_INFINITY; k],
            upper: vec![f64::INFINITY; k],
        })
    }
}

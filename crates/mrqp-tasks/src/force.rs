//! [`ForceRegularisationTask`]: `w ‖λ‖²_W` over chosen force blocks, or `w ‖G λ_c − f*‖²_W` on one block.

use faer::MatRef;

use crate::error::{TaskError, shaped, sized};
use crate::layout::{ContactId, VariableBlock, VariableLayout};
use crate::rows::TaskRows;
use crate::task::impl_task;

/// Force regularisation (units: N²). Either identity rows over several force blocks (`r = 0`), or the
/// rows `G λ_c = f*` of one block with a given `G` (k × size, e.g. the generators stacked per point, in the
/// contact's frame or the world) and target `f*` (k, N).
#[derive(Clone, Debug)]
pub struct ForceRegularisationTask {
    rows: TaskRows,
    mapped: bool,
}

impl ForceRegularisationTask {
    /// `w ‖λ‖²` over the blocks `contacts` (rows: the blocks' coefficients in order).
    pub fn new(layout: &VariableLayout, contacts: &[ContactId], weight: f64) -> Result<Self, TaskError> {
        let blocks: Vec<VariableBlock> = contacts.iter().map(|&c| VariableBlock::Force(c)).collect();
        let mut sizes = Vec::with_capacity(blocks.len());
        for &b in &blocks {
            sizes.push(layout.block(b)?.len());
        }
        let k: usize = sizes.iter().sum();
        let mut rows = TaskRows::new(layout, k, &blocks)?;
        let mut r0 = 0;
        for (i, &s) in sizes.iter().enumerate() {
            let mut p = rows.jacobian.piece_mut(i);
            for j in 0..s {
                p[(r0 + j, j)] = 1.0;
            }
            r0 += s;
        }
        rows.set_weight(weight)?;
        Ok(ForceRegularisationTask { rows, mapped: false })
    }

    /// `w ‖G λ_c − f*‖²` on block `contact`, `G` (k × size) given now (and by [`Self::set_mapping`]), `f* = 0`.
    pub fn with_mapping(
        layout: &VariableLayout,
        contact: ContactId,
        g: MatRef<'_, f64>,
        weight: f64,
    ) -> Result<Self, TaskError> {
        let size = layout.block(VariableBlock::Force(contact))?.len();
        let k = g.nrows();
        shaped("G", g, k, size)?;
        let mut rows = TaskRows::new(layout, k, &[VariableBlock::Force(contact)])?;
        rows.jacobian.piece_mut(0).copy_from(g);
        rows.set_weight(weight)?;
        Ok(ForceRegularisationTask { rows, mapped: true })
    }

    /// Replaces `G` (same shape). Allocation-free.
    pub fn set_mapping(&mut self, g: MatRef<'_, f64>) -> Result<(), TaskError> {
        if !self.mapped {
            return Err(TaskError::InvalidParameter {
                what: "force mapping",
                reason: "this task regularises the coefficients themselves",
            });
        }
        let p = self.rows.jacobian.piece(0);
        shaped("G", g, p.nrows(), p.ncols())?;
        self.rows.jacobian.piece_mut(0).copy_from(g);
        Ok(())
    }
    /// Sets the target `f*` (k, N; or coefficient targets for the identity form). Allocation-free.
    pub fn set_target(&mut self, f: &[f64]) -> Result<(), TaskError> {
        sized("force target", f, self.rows.nrows())?;
        self.rows.rhs.copy_from_slice(f);
        Ok(())
    }
}

impl_task!(ForceRegularisationTask, rows: rows);

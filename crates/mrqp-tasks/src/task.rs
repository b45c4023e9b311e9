//! [`Task`]: what every task of the cost has in common, its weighted rows and, for the tracking tasks, its
//! PD gains; the one place they are read and set.
//!
//! A task owns its [`TaskRows`]: only its own `update` writes the Jacobian and the right-hand side, and the
//! rows' weights `w · W_i` change only through [`Task::set_weight`] and [`Task::set_dim_weights`].

use crate::common::Gains;
use crate::error::TaskError;
use crate::rows::TaskRows;

/// Write access to a task's weights, and to nothing else of its rows (see [`Task::weights_mut`]).
#[derive(Debug)]
pub struct WeightsMut<'a>(&'a mut TaskRows);

impl<'a> WeightsMut<'a> {
    /// The weights of `rows` (for the implementations of [`Task`]).
    pub fn new(rows: &'a mut TaskRows) -> Self {
        WeightsMut(rows)
    }
    /// Sets the task weight `w >= 0`.
    pub fn set_weight(self, weight: f64) -> Result<(), TaskError> {
        self.0.set_weight(weight)
    }
    /// Sets the per-row weights `W_i` (one per row, `>= 0`, in the task's row order).
    pub fn set_dim_weights(self, dim_weights: &[f64]) -> Result<(), TaskError> {
        self.0.set_dim_weights(dim_weights)
    }
}

/// A task of the controller's cost: `½ Σ_i w W_i (J x − r)_i²` over its rows.
///
/// Every task of this crate implements it; the controller hands out typed references to them, so the
/// weight of any task is set the same way:
///
/// ```
/// # use mrqp_tasks::{Task, ForceRegularisationTask, VariableLayout};
/// let layout = VariableLayout::builder().entity("e", &[true; 2]).contact("c", 4).build()?;
/// let mut task = ForceRegularisationTask::new(&layout, &[0], 1e-3)?;
/// task.set_weight(2e-3)?;
/// task.set_dim_weights(&[1.0, 1.0, 1.0, 0.5])?;
/// assert_eq!(task.rows().weights, [2e-3, 2e-3, 2e-3, 1e-3]);
/// assert!(task.set_weight(-1.0).is_err()); // a negative weight is refused, the old one kept
/// assert_eq!(task.weight(), 2e-3);
/// # Ok::<(), mrqp_tasks::TaskError>(())
/// ```
pub trait Task {
    /// The rows written by the last update, with their weights.
    fn rows(&self) -> &TaskRows;
    /// Write access to the rows' weights only.
    fn weights_mut(&mut self) -> WeightsMut<'_>;
    /// The PD gains, for a tracking task; `None` for a task without gains.
    fn gains(&self) -> Option<Gains> {
        None
    }
    /// Sets the PD gains (`>= 0`). Error: negative gains, or a task without gains.
    fn set_gains(&mut self, gains: Gains) -> Result<(), TaskError> {
        let _ = gains;
        Err(TaskError::InvalidParameter {
            what: "gains",
            reason: "this task has no PD gains",
        })
    }
    /// The task weight `w`.
    fn weight(&self) -> f64 {
        self.rows().weight()
    }
    /// Sets the task weight `w >= 0`; on error the old weight is kept.
    fn set_weight(&mut self, weight: f64) -> Result<(), TaskError> {
        self.weights_mut().set_weight(weight)
    }
    /// Sets the per-row weights `W_i` (one per row, `>= 0`, in the task's row order and axes); on error
    /// the old ones are kept.
    fn set_dim_weights(&mut self, dim_weights: &[f64]) -> Result<(), TaskError> {
        self.weights_mut().set_dim_weights(dim_weights)
    }
}

/// `impl Task for $t`, its rows at the field path `rows: a.b`, its gains (if any) at `gains: c.d`.
macro_rules! impl_task {
    ($t:ty, rows: $($r:ident).+ $(, gains: $($g:ident).+)?) => {
        impl $crate::task::Task for $t {
            fn rows(&self) -> &$crate::rows::TaskRows {
                &self.$($r).+
            }
            fn weights_mut(&mut self) -> $crate::task::WeightsMut<'_> {
                $crate::task::WeightsMut::new(&mut self.$($r).+)
            }
            $(
                fn gains(&self) -> Option<$crate::common::Gains> {
                    Some(self.$($g).+)
                }
                fn set_gains(&mut self, gains: $crate::common::Gains) -> Result<(), $crate::error::TaskError> {
                    gains.check()?;
                    self.$($g).+ = gains;
                    Ok(())
                }
            )?
        }
    };
}
pub(crate) use impl_task;

/// A boxed task is the task.
impl<T: Task + ?Sized> Task for Box<T> {
    fn rows(&self) -> &TaskRows {
        (**self).rows()
    }
    fn weights_mut(&mut self) -> WeightsMut<'_> {
        (**self).weights_mut()
    }
    fn gains(&self) -> Option<Gains> {
        (**self).gains()
    }
    fn set_gains(&mut self, gains: Gains) -> Result<(), TaskError> {
        (**self).set_gains(gains)
    }
}

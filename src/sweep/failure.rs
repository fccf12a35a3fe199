//! [`PointFailure`]: why one point of a sweep, map, basin study or design
//! evaluation has no result.

use crate::study::KnobError;
use crate::trajectory::DynamicsError;
use serde::{Deserialize, Serialize};

/// Why a point failed (a failed point does not stop the sweep). The text
/// is the reason result files and the console give: the inner error's own
/// message. Serialisable as a typed enum: shard files and journals carry
/// it between machines.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PointFailure {
    /// The case at the point's parameter values cannot be built (a value
    /// out of range, a derived quantity out of its range, ...).
    #[error(transparent)]
    Value(#[from] KnobError),
    /// The simulation failed: it diverged, or the integrator could not be
    /// set up.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// A start by continuation from a neighbouring speed (basin studies):
    /// the continuation path failed before it reached this speed.
    #[error("the continuation path failed before this speed")]
    NoContinuation,
    /// A state handed to a point that is not one of the model's (another
    /// model's result, or an edited file).
    #[error("the state handed over has {got} values; this study's model has {expected} states")]
    StateLength {
        /// Values given.
        got: usize,
        /// The model's state dimension.
        expected: usize,
    },
}

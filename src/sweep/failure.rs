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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::IntegrateError;
    use crate::study::case::DeriveError;

    fn every_kind() -> Vec<PointFailure> {
        vec![
            PointFailure::Value(KnobError::OutOfRange {
                what: "pinion speed (rpm)".into(),
                value: 0.0,
                accepted: "0 < value <= 1e7".into(),
            }),
            PointFailure::Value(KnobError::Derived(DeriveError {
                key: "operating.pinion_speed_rpm",
                message: "speed = 9 rpm gives Omega = 200, out of range".into(),
            })),
            PointFailure::Dynamics(DynamicsError::Diverged {
                t: 12.5,
                segment: 3,
                magnitude: f64::INFINITY,
                bound: 1e6,
            }),
            PointFailure::Dynamics(DynamicsError::Setup(IntegrateError::Setup(
                "no steps".into(),
            ))),
            PointFailure::NoContinuation,
            PointFailure::StateLength {
                got: 10,
                expected: 2,
            },
        ]
    }

    /// The reason a failed point gives is its inner error's own text.
    #[test]
    fn the_text_is_the_inner_errors() {
        let f = every_kind();
        assert_eq!(
            f[0].to_string(),
            "pinion speed (rpm) = 0 is out of range; accepted: 0 < value <= 1e7"
        );
        assert_eq!(
            f[1].to_string(),
            "speed = 9 rpm gives Omega = 200, out of range"
        );
        assert!(f[2]
            .to_string()
            .starts_with("the simulation diverged at t = 12.500000"));
        assert_eq!(f[3].to_string(), "integrator set-up: no steps");
        assert_eq!(
            f[4].to_string(),
            "the continuation path failed before this speed"
        );
        assert_eq!(
            f[5].to_string(),
            "the state handed over has 10 values; this study's model has 2 states"
        );
    }

    /// Shard files and journals carry failed points: typed, and back.
    #[test]
    fn failures_survive_a_shard_file() {
        for f in every_kind() {
            let outcome: Result<(), PointFailure> = Err(f.clone());
            let json = serde_json::to_string(&outcome).unwrap();
            let back: Result<(), PointFailure> = serde_json::from_str(&json).unwrap();
            assert_eq!(back, Err(f), "{json}");
        }
    }
}

//! The integration plan of an operating point: the solver settings, the
//! verdict method, and the grid and transient chosen for a point (the grid
//! and transient rules of the module docs).

use crate::model::Modes;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How a point's motion is decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Periodic orbits by shooting with Floquet multipliers, else the long
    /// run (module docs).
    Shooting,
    /// Transient and record with the Benettin LLE only.
    LongRun,
}

/// When a quasi-periodic or chaotic verdict is re-checked on a record
/// twice as long.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RecheckRule {
    /// Unless its evidence is decisive: chaos whose LLE clears the tolerance
    /// and four times its convergence, whose record halves agree, and whose
    /// 0-1 test gives K >= 0.9 on at least 400 section samples stops there
    /// (the sequential rule of the module docs of `analysis`).
    #[default]
    Borderline,
    /// Always (every non-periodic verdict costs its doubled record).
    Always,
}

/// Integration settings of an operating point (validated by the study).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverSettings {
    /// Least RK4 steps per mesh period.
    pub min_steps_per_period: usize,
    /// Least RK4 steps per period of the fastest natural mode.
    pub steps_per_mode: usize,
    /// Least transient mesh periods.
    pub transient_periods_min: usize,
    /// Most transient mesh periods.
    pub transient_periods_max: usize,
    /// Decay factor of the slowest mode the transient waits for.
    pub settle_factor: f64,
    /// Recorded mesh periods.
    pub record_periods: usize,
    /// Least time-history samples per mesh period.
    pub min_samples_per_period: usize,
    /// Compute the LLE (tangent integration).
    pub lyapunov: bool,
    /// Verdict method.
    #[serde(default = "defaults::method")]
    pub method: Method,
    /// Shooting residual tolerance `max |P^n(x) - x|` (units of b).
    #[serde(default = "defaults::shooting_tolerance")]
    pub shooting_tolerance: f64,
    /// Most Newton iterations per shooting attempt.
    #[serde(default = "defaults::shooting_iterations")]
    pub shooting_iterations: usize,
    /// Mesh periods integrated before the first shooting attempt.
    #[serde(default = "defaults::settle_periods")]
    pub settle_periods: usize,
    /// Most recorded mesh periods when an unresolved verdict is extended
    /// (at least `record_periods`).
    #[serde(default = "defaults::record_periods_max")]
    pub record_periods_max: usize,
    /// When a non-periodic verdict is re-checked on a doubled record.
    #[serde(default)]
    pub recheck: RecheckRule,
}

mod defaults {
    use super::Method;
    pub fn method() -> Method {
        Method::Shooting
    }
    pub fn shooting_tolerance() -> f64 {
        1e-10
    }
    pub fn shooting_iterations() -> usize {
        16
    }
    pub fn settle_periods() -> usize {
        24
    }
    pub fn record_periods_max() -> usize {
        800
    }
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            min_steps_per_period: 256,
            steps_per_mode: 64,
            transient_periods_min: 10,
            transient_periods_max: 20_000,
            settle_factor: 1e-6,
            record_periods: 200,
            min_samples_per_period: 32,
            lyapunov: true,
            method: defaults::method(),
            shooting_tolerance: defaults::shooting_tolerance(),
            shooting_iterations: defaults::shooting_iterations(),
            settle_periods: defaults::settle_periods(),
            record_periods_max: defaults::record_periods_max(),
            recheck: RecheckRule::default(),
        }
    }
}

/// The grid and transient chosen for one point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PointPlan {
    /// Mesh period in tau.
    pub mesh_period: f64,
    /// RK4 steps per mesh period.
    pub steps_per_period: usize,
    /// Time-history samples per mesh period.
    pub samples_per_period: usize,
    /// Transient mesh periods.
    pub transient_periods: usize,
    /// Recorded mesh periods.
    pub record_periods: usize,
}

/// Plans the grid and transient of a point (module docs give the rules).
pub fn plan(modes: &Modes, omega: f64, s: &SolverSettings) -> PointPlan {
    let t = 2.0 * PI / omega;
    let w_max = modes.damped_frequencies.last().copied().unwrap_or(1.0);
    let cycles = t * w_max / (2.0 * PI);
    let samples = s
        .min_samples_per_period
        .max((16.0 * cycles).ceil() as usize);
    let steps = s
        .min_steps_per_period
        .max((cycles * s.steps_per_mode as f64).ceil() as usize);
    let steps = samples * steps.div_ceil(samples);
    let sigma = modes.slowest_decay_rate.max(1e-12);
    let need = ((1.0 / s.settle_factor).ln() / (sigma * t)).ceil();
    let transient = if need.is_finite() {
        (need.min(1e9) as usize).clamp(s.transient_periods_min, s.transient_periods_max)
    } else {
        s.transient_periods_max
    };
    PointPlan {
        mesh_period: t,
        steps_per_period: steps,
        samples_per_period: samples,
        transient_periods: transient,
        record_periods: s.record_periods,
    }
}

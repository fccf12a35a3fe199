//! # Motion classes from the Poincaré section and the LLE
//!
//! Owns the decision *periodic / quasi-periodic / chaotic*. Every decision is
//! backed by the largest Lyapunov exponent `lambda` (per unit time):
//!
//! | Poincaré points | `lambda` | class |
//! |---|---|---|
//! | repeat with period n <= `max_period` | `<= lle_tolerance` | `period-n` |
//! | do not repeat | `> lle_tolerance` and `> 2 x` its convergence | `chaotic` |
//! | do not repeat | `abs <= lle_tolerance` (or not clearly positive) | `quasi-periodic` |
//! | anything else (stable but no repeat, or repeating with `lambda > tol`) | | `unresolved` |
//!
//! "Repeat with period n" means: over the second half of the recorded section
//! points, `max_k |P_{k+n} - P_k|_inf <= poincare_tolerance * (1 + max|P|)`,
//! with n the smallest such period. `unresolved` is reported honestly instead
//! of forcing a class: it is a period longer than `max_period` or a transient
//! that has not died out (lengthen the transient).

use crate::ode::State;
use serde::{Serialize, Serializer};
use std::fmt;

/// Thresholds of the classification.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct ClassifySettings {
    /// Largest period searched for in the Poincaré points.
    pub max_period: usize,
    /// Relative tolerance for two Poincaré points to be the same.
    pub poincare_tolerance: f64,
    /// LLE (per unit time) below which the motion is not chaotic.
    pub lle_tolerance: f64,
}

impl Default for ClassifySettings {
    fn default() -> Self {
        Self {
            max_period: 32,
            poincare_tolerance: 1e-4,
            lle_tolerance: 1e-3,
        }
    }
}

/// The nature of the motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionClass {
    /// Period-n motion: n distinct Poincaré points.
    Periodic(usize),
    /// Quasi-periodic: LLE ~ 0, non-repeating points.
    QuasiPeriodic,
    /// Chaotic: LLE > 0, non-repeating points.
    Chaotic,
    /// Neither decided: long period or unsettled transient.
    Unresolved,
}

impl MotionClass {
    /// Period n for periodic motion.
    pub fn period(&self) -> Option<usize> {
        match self {
            MotionClass::Periodic(n) => Some(*n),
            _ => None,
        }
    }

    /// Short class name without the period (`periodic`, `quasi-periodic`,
    /// `chaotic`, `unresolved`).
    pub fn family(&self) -> &'static str {
        match self {
            MotionClass::Periodic(_) => "periodic",
            MotionClass::QuasiPeriodic => "quasi-periodic",
            MotionClass::Chaotic => "chaotic",
            MotionClass::Unresolved => "unresolved",
        }
    }
}

impl fmt::Display for MotionClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MotionClass::Periodic(n) => write!(f, "period-{n}"),
            other => f.write_str(other.family()),
        }
    }
}

impl Serialize for MotionClass {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl std::str::FromStr for MotionClass {
    type Err = String;
    /// The inverse of `Display`: `period-n`, `quasi-periodic`, `chaotic`,
    /// `unresolved`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "quasi-periodic" => Ok(MotionClass::QuasiPeriodic),
            "chaotic" => Ok(MotionClass::Chaotic),
            "unresolved" => Ok(MotionClass::Unresolved),
            _ => s
                .strip_prefix("period-")
                .and_then(|n| n.parse::<usize>().ok())
                .filter(|&n| n >= 1)
                .map(MotionClass::Periodic)
                .ok_or_else(|| {
                    format!("`{s}` is not a motion class (period-n, quasi-periodic, chaotic, unresolved)")
                }),
        }
    }
}

impl<'de> serde::Deserialize<'de> for MotionClass {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// Smallest n <= `max_period` with which the second half of `points` repeats.
pub fn poincare_period<const N: usize>(
    points: &[State<N>],
    max_period: usize,
    tolerance: f64,
) -> Option<usize> {
    let tail = &points[points.len() / 2..];
    let scale = 1.0 + tail.iter().map(|p| p.amax()).fold(0.0, f64::max);
    let tol = tolerance * scale;
    (1..=max_period).find(|&n| {
        tail.len() >= 2 * n && (0..tail.len() - n).all(|k| (tail[k + n] - tail[k]).amax() <= tol)
    })
}

/// Classifies from the Poincaré points and the LLE (`lle`, `lle_convergence`
/// per unit time).
pub fn classify<const N: usize>(
    points: &[State<N>],
    lle: f64,
    lle_convergence: f64,
    settings: &ClassifySettings,
) -> MotionClass {
    let period = poincare_period(points, settings.max_period, settings.poincare_tolerance);
    let tol = settings.lle_tolerance;
    match period {
        Some(n) if lle <= tol => MotionClass::Periodic(n),
        Some(_) => MotionClass::Unresolved,
        None if lle > tol && lle > 2.0 * lle_convergence => MotionClass::Chaotic,
        None if lle >= -tol => MotionClass::QuasiPeriodic,
        None => MotionClass::Unresolved,
    }
}

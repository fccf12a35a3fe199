//! # Largest Lyapunov exponent (Benettin's method)
//!
//! Owns the bookkeeping of the largest Lyapunov exponent (LLE): the tangent
//! vector is integrated with the state (see [`crate::integrate::rk4`]),
//! renormalised at every section time, and the logarithms of its growth are
//! summed over the recorded segments. The running estimate after each segment
//! is kept so that its convergence can be judged.
//!
//! For the gear model the vector field is continuous across the backlash
//! switches, so the tangent vector needs no saltation (jump) at a switch
//! (MODEL.md section 5).
//!
//! ## References
//! * G. Benettin, L. Galgani, A. Giorgilli, J.-M. Strelcyn, *Lyapunov
//!   characteristic exponents for smooth dynamical systems*, Meccanica 15
//!   (1980) 9–30.
//! * A. Wolf et al., *Determining Lyapunov exponents from a time series*,
//!   Physica D 16 (1985) 285–317 (Lorenz reference value 0.9056).

use crate::ode::State;
use serde::Serialize;

/// Accumulates the logarithmic growth of a tangent vector.
#[derive(Debug, Clone, Default)]
pub struct Benettin {
    log_sum: f64,
    time: f64,
    running: Vec<f64>,
}

impl Benettin {
    /// An empty accumulator expecting about `segments` renormalisations.
    pub fn with_capacity(segments: usize) -> Self {
        Self {
            log_sum: 0.0,
            time: 0.0,
            running: Vec::with_capacity(segments),
        }
    }

    /// Normalises `v` to unit length and returns the logarithm of its norm
    /// (`None` if the norm is zero or not finite).
    pub fn normalise<const N: usize>(v: &mut State<N>) -> Option<f64> {
        let n = v.norm();
        if !(n.is_finite() && n > 0.0) {
            return None;
        }
        *v /= n;
        Some(n.ln())
    }

    /// Records a growth of `log_growth` over an interval of length `dt`.
    pub fn record(&mut self, log_growth: f64, dt: f64) {
        self.log_sum += log_growth;
        self.time += dt;
        self.running.push(self.log_sum / self.time);
    }

    /// The estimate so far; `segment` is the section period used to express it
    /// per segment (per mesh period for the gear model).
    pub fn estimate(&self, segment: f64) -> LleEstimate {
        let lle = if self.time > 0.0 {
            self.log_sum / self.time
        } else {
            f64::NAN
        };
        let half = self.running.len() / 2;
        let convergence = self.running[half..]
            .iter()
            .map(|r| (r - lle).abs())
            .fold(0.0, f64::max);
        LleEstimate {
            per_time: lle,
            per_segment: lle * segment,
            convergence,
            averaging_time: self.time,
            running: self.running.clone(),
        }
    }
}

/// The largest Lyapunov exponent and how settled it is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LleEstimate {
    /// Exponent per unit of the system's time (per unit `tau` for the gear).
    pub per_time: f64,
    /// Exponent per segment (per mesh period: `lambda * 2 pi / Omega`).
    pub per_segment: f64,
    /// Largest distance of the running estimate from the final value over the
    /// second half of the averaging time (same unit as `per_time`).
    pub convergence: f64,
    /// Length of the averaging time.
    pub averaging_time: f64,
    /// Running estimate after each recorded segment.
    #[serde(skip)]
    pub running: Vec<f64>,
}

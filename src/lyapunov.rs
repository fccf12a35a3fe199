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

/// The leading Lyapunov exponents by QR re-orthonormalisation (Benettin et
/// al. 1980, part 2; the "standard method" of Geist, Parlitz & Lauterborn,
/// Prog. Theor. Phys. 83 (1990) 875): each segment's tangent map `M` is
/// applied to the orthonormal frame `Q`, `M Q = Q' R`, and `ln |R_jj|`
/// summed per direction `j`. A torus of a stroboscopic map has one zero
/// exponent, a stable focus two equal negative ones, chaos a positive one.
#[derive(Debug, Clone)]
pub struct QrSpectrum<const N: usize> {
    q: nalgebra::SMatrix<f64, N, N>,
    log_sums: [f64; N],
    time: f64,
    running: Vec<[f64; N]>,
}

impl<const N: usize> Default for QrSpectrum<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> QrSpectrum<N> {
    /// The identity frame, nothing recorded.
    pub fn new() -> Self {
        Self {
            q: nalgebra::SMatrix::identity(),
            log_sums: [0.0; N],
            time: 0.0,
            running: vec![],
        }
    }

    /// The frame the next segment's tangent map acts on.
    pub fn frame(&self) -> &nalgebra::SMatrix<f64, N, N> {
        &self.q
    }

    /// Records a segment of length `dt` whose tangent map took the frame to
    /// `mq` (`M Q`). `None` when the growth is not finite.
    pub fn record(&mut self, mq: nalgebra::SMatrix<f64, N, N>, dt: f64) -> Option<()> {
        // QR by modified Gram-Schmidt, each column orthogonalised twice
        // ("twice is enough", Giraud et al. 2005): R's diagonal is the norm
        // left after the projections, positive by construction.
        let mut q = mq;
        for j in 0..N {
            for _ in 0..2 {
                for i in 0..j {
                    let c = q.column(i).dot(&q.column(j));
                    let qi = q.column(i).into_owned();
                    q.column_mut(j).axpy(-c, &qi, 1.0);
                }
            }
            let d = q.column(j).norm();
            if !(d.is_finite() && d > 0.0) {
                return None;
            }
            self.log_sums[j] += d.ln();
            q.column_mut(j).unscale_mut(d);
        }
        self.q = q;
        self.time += dt;
        let t = self.time;
        self.running.push(self.log_sums.map(|s| s / t));
        Some(())
    }

    /// The exponents so far, per unit time, with their convergence (the
    /// running estimate's largest distance from the final value over the
    /// second half of the averaging time).
    pub fn estimate(&self) -> Spectrum {
        let t = self.time;
        let exponents: Vec<f64> = if t > 0.0 {
            self.log_sums.iter().map(|s| s / t).collect()
        } else {
            vec![f64::NAN; N]
        };
        let half = self.running.len() / 2;
        let convergence: Vec<f64> = (0..N)
            .map(|j| {
                self.running[half..]
                    .iter()
                    .map(|r| (r[j] - exponents[j]).abs())
                    .fold(0.0, f64::max)
            })
            .collect();
        Spectrum::new(exponents, convergence, t)
    }
}

impl Spectrum {
    /// The spectrum of `exponents` with their `convergence`, sorted largest
    /// first (on a short record, or with a complex pair, the QR order need
    /// not be), with its Kaplan–Yorke dimension.
    pub fn new(exponents: Vec<f64>, convergence: Vec<f64>, averaging_time: f64) -> Self {
        let mut order: Vec<usize> = (0..exponents.len()).collect();
        order.sort_by(|a, b| exponents[*b].total_cmp(&exponents[*a]));
        let sorted: Vec<f64> = order.iter().map(|&j| exponents[j]).collect();
        Spectrum {
            kaplan_yorke: kaplan_yorke(&sorted),
            convergence: order
                .iter()
                .map(|&j| convergence.get(j).copied().unwrap_or(0.0))
                .collect(),
            exponents: sorted,
            averaging_time,
        }
    }
}

/// A Lyapunov spectrum, descending (per unit time of the system).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Spectrum {
    /// The exponents, largest first.
    pub exponents: Vec<f64>,
    /// Per exponent, how far its running estimate still moved over the
    /// second half of the averaging time (same unit).
    pub convergence: Vec<f64>,
    /// The Kaplan–Yorke (Lyapunov) dimension `j + sum_{i<=j} l_i / |l_{j+1}|`,
    /// `j` the most exponents with a non-negative partial sum (0 when the
    /// largest is negative).
    pub kaplan_yorke: f64,
    /// Length of the averaging time.
    pub averaging_time: f64,
}

/// The Kaplan–Yorke dimension of a descending spectrum (Kaplan & Yorke,
/// Lecture Notes in Math. 730 (1979) 204): `j + S_j / |l_{j+1}|` with `S_j`
/// the sum of the `j` largest and `j` the largest index with `S_j >= 0`;
/// all of them (`n`) when every partial sum is non-negative.
pub fn kaplan_yorke(exponents: &[f64]) -> f64 {
    let mut sum = 0.0;
    for (j, l) in exponents.iter().enumerate() {
        if sum + l < 0.0 {
            return j as f64 + sum / l.abs();
        }
        sum += l;
    }
    exponents.len() as f64
}

//! # Power spectra of recorded responses
//!
//! Owns the spectral analysis of a uniformly sampled signal: the mean is
//! removed, a Hann window applied, the FFT taken (RustFFT) and the one-sided
//! power spectrum returned with its frequencies. For the gear model the
//! frequency axis is expressed in *mesh orders* (multiples of the mesh
//! frequency), so the mesh harmonics sit at 1, 2, ... and a period-n motion
//! adds lines at multiples of 1/n.
//!
//! ## References
//! * F. J. Harris, *On the use of windows for harmonic analysis with the DFT*,
//!   Proc. IEEE 66 (1978) 51–83.

use rustfft::{num_complex::Complex, FftPlanner};
use serde::Serialize;

/// One-sided power spectrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spectrum {
    /// Frequencies, in the unit `1 / (sample spacing unit)` scaled by the
    /// caller (mesh orders for the gear model).
    pub frequency: Vec<f64>,
    /// Power per bin (squared amplitude units; Hann-window normalised so
    /// a pure sine of amplitude A gives a peak bin near A^2 / 4 ... A^2 / 2).
    pub power: Vec<f64>,
}

/// A spectral line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Peak {
    /// Frequency of the line.
    pub frequency: f64,
    /// Power of the peak bin.
    pub power: f64,
    /// Amplitude estimate of the sinusoid behind the line.
    pub amplitude: f64,
}

/// Power spectrum of `signal` sampled every `dt`; frequencies are multiplied
/// by `freq_unit` (pass the mesh period to get mesh orders).
pub fn power_spectrum(signal: &[f64], dt: f64, freq_unit: f64) -> Spectrum {
    let n = signal.len();
    if n < 4 {
        return Spectrum {
            frequency: vec![],
            power: vec![],
        };
    }
    let mean = signal.iter().sum::<f64>() / n as f64;
    let w = |k: usize| {
        let s = (std::f64::consts::PI * k as f64 / n as f64).sin();
        s * s
    };
    let wsum: f64 = (0..n).map(w).sum();
    let mut buf: Vec<Complex<f64>> = signal
        .iter()
        .enumerate()
        .map(|(k, &x)| Complex::new((x - mean) * w(k), 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let half = n / 2;
    let df = 1.0 / (n as f64 * dt) * freq_unit;
    let norm = 1.0 / (wsum * wsum);
    let frequency = (0..=half).map(|k| k as f64 * df).collect();
    let power = (0..=half)
        .map(|k| {
            let p = buf[k].norm_sqr() * norm;
            if k == 0 || (n % 2 == 0 && k == half) {
                p
            } else {
                2.0 * p
            }
        })
        .collect();
    Spectrum { frequency, power }
}

impl Spectrum {
    /// The `count` strongest local maxima (over +-2 bins) with power above
    /// `rel_floor` times the strongest bin, strongest first.
    pub fn peaks(&self, count: usize, rel_floor: f64) -> Vec<Peak> {
        let p = &self.power;
        let pmax = p.iter().copied().fold(0.0, f64::max);
        if pmax <= 0.0 {
            return vec![];
        }
        let mut peaks: Vec<Peak> = (1..p.len())
            .filter(|&k| {
                let lo = k.saturating_sub(2).max(1);
                let hi = (k + 2).min(p.len() - 1);
                p[k] >= rel_floor * pmax && (lo..=hi).all(|j| j == k || p[j] < p[k])
            })
            .map(|k| Peak {
                frequency: self.frequency[k],
                power: p[k],
                // Hann window: a sine of amplitude A spreads A^2/2 over ~1.5 bins.
                amplitude: (2.0
                    * p[k.saturating_sub(1)..=(k + 1).min(p.len() - 1)]
                        .iter()
                        .sum::<f64>()
                    / 1.5)
                    .sqrt(),
            })
            .collect();
        peaks.sort_by(|a, b| b.power.total_cmp(&a.power));
        peaks.truncate(count);
        peaks
    }

    /// Fraction of the total power (DC excluded) outside +-3 bins of the
    /// `lines` strongest peaks: near 0 for periodic motion, large for a
    /// broadband (chaotic) response.
    pub fn broadband_fraction(&self, lines: usize) -> f64 {
        let total: f64 = self.power.iter().skip(1).sum();
        if total <= 0.0 || self.frequency.len() < 2 {
            return 0.0;
        }
        let df = self.frequency[1] - self.frequency[0];
        let mut in_line = vec![false; self.power.len()];
        for pk in self.peaks(lines, 1e-12) {
            let k = (pk.frequency / df).round() as usize;
            for flag in in_line
                .iter_mut()
                .take((k + 4).min(self.power.len()))
                .skip(k.saturating_sub(3))
            {
                *flag = true;
            }
        }
        let outside: f64 = self
            .power
            .iter()
            .zip(&in_line)
            .skip(1)
            .filter(|(_, &l)| !l)
            .map(|(p, _)| p)
            .sum();
        outside / total
    }
}

//! The generic part of robust design, on any cost function of the
//! variables: band samples, combinations, scenario grids (worst case plus
//! Latin hypercube) and the worst-case objective [`WorstCase`].

use super::Distribution;
use crate::grid::linspace;
use crate::optimise::search::Objective;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};

/// The values of band `(centre, width)` sampled at `n` points (ends
/// included; the centre alone for `n = 1` or a zero width).
pub fn band_points(centre: f64, width: f64, n: usize) -> Vec<f64> {
    if n <= 1 || width <= 0.0 {
        return vec![centre];
    }
    linspace(centre - 0.5 * width, centre + 0.5 * width, n)
}

/// Every combination of one value from each list (the first list varies
/// slowest).
pub fn combinations(lists: &[Vec<f64>]) -> Vec<Vec<f64>> {
    lists.iter().fold(vec![vec![]], |acc, l| {
        acc.iter()
            .flat_map(|head| {
                l.iter().map(move |v| {
                    let mut h = head.clone();
                    h.push(*v);
                    h
                })
            })
            .collect()
    })
}

/// Worst-case grid plus `samples` Latin-hypercube samples of the uncertain
/// parameters (seeded; each parameter's strata in an independent shuffled
/// order).
pub fn scenarios(params: &[Distribution], samples: usize, seed: u64) -> Vec<Vec<f64>> {
    if params.is_empty() {
        return vec![vec![]];
    }
    let mut out = combinations(&params.iter().map(Distribution::grid).collect::<Vec<_>>());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let columns: Vec<Vec<f64>> = params
        .iter()
        .map(|d| {
            let mut strata: Vec<usize> = (0..samples).collect();
            strata.shuffle(&mut rng);
            strata
                .iter()
                .map(|&k| d.quantile((k as f64 + rng.random_range(0.0..1.0)) / samples as f64))
                .collect()
        })
        .collect();
    for s in 0..samples {
        out.push(columns.iter().map(|c| c[s]).collect());
    }
    out
}

/// A generic robust objective on the unit box: each coordinate is a band
/// centre in `[lo, hi]` with a fixed `width`; the cost is the worst (largest)
/// `f` over the band samples and scenarios.
pub struct WorstCase<F> {
    /// `(lo, hi, width)` per coordinate.
    pub boxes: Vec<(f64, f64, f64)>,
    /// Samples across each band.
    pub samples: usize,
    /// Scenario values passed to `f` after the variables.
    pub scenarios: Vec<Vec<f64>>,
    /// The cost of one concrete point.
    pub f: F,
}

impl<F> WorstCase<F> {
    /// Band centres at unit point `u`.
    pub fn centres(&self, u: &[f64]) -> Vec<f64> {
        self.boxes
            .iter()
            .zip(u)
            .map(|(&(lo, hi, _), &x)| lo + x * (hi - lo))
            .collect()
    }
}

impl<F: Fn(&[f64], &[f64]) -> f64 + Sync> Objective for WorstCase<F> {
    type Detail = Vec<f64>;
    fn dim(&self) -> usize {
        self.boxes.len()
    }
    fn evaluate(&self, u: &[f64]) -> (f64, Vec<f64>) {
        let c = self.centres(u);
        let bands: Vec<Vec<f64>> = c
            .iter()
            .zip(&self.boxes)
            .map(|(&x, &(_, _, w))| band_points(x, w, self.samples))
            .collect();
        let worst = combinations(&bands)
            .iter()
            .flat_map(|x| self.scenarios.iter().map(move |s| (self.f)(x, s)))
            .fold(f64::NEG_INFINITY, f64::max);
        (worst, c)
    }
}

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

/// Where [`search_worst`] found the worst case, and how bad it is.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WorstFound<M> {
    /// The coordinates of the worst point found.
    pub at: Vec<f64>,
    /// Its failure measure.
    pub measure: M,
    /// Measures evaluated.
    pub evaluations: usize,
}

/// Golden-section steps per coordinate of [`search_worst`]: the bracket
/// shrinks to 0.618^12 = 0.3 % of the range.
pub const WORST_STEPS: usize = 12;

/// A bounded search for the worst case (the largest `measure`) over the box
/// `bounds`, from `start` (the worst sample found): per coordinate in turn,
/// a golden-section search over its whole range with the others held at
/// the worst point so far, `passes` times round. Samples only see a
/// resonance inside a range if one lands on it; the search climbs to it.
/// Every point evaluated counts (the result is never worse than `start`);
/// coordinates with an empty range are left alone. Deterministic: the
/// points tried depend only on the measures seen.
pub fn search_worst<M: PartialOrd + Clone>(
    measure: impl Fn(&[f64]) -> M,
    start: &[f64],
    bounds: &[(f64, f64)],
    passes: usize,
) -> WorstFound<M> {
    const INV_PHI: f64 = 0.618_033_988_749_895;
    let mut best = WorstFound {
        at: start.to_vec(),
        measure: measure(start),
        evaluations: 1,
    };
    for _ in 0..passes {
        for (i, &(lo, hi)) in bounds.iter().enumerate() {
            if hi <= lo {
                continue;
            }
            let eval = |x: f64, best: &mut WorstFound<M>| -> M {
                let mut p = best.at.clone();
                p[i] = x;
                let m = measure(&p);
                best.evaluations += 1;
                if m > best.measure {
                    best.measure = m.clone();
                    best.at = p;
                }
                m
            };
            let (mut a, mut b) = (lo, hi);
            let mut c = b - INV_PHI * (b - a);
            let mut d = a + INV_PHI * (b - a);
            let mut fc = eval(c, &mut best);
            let mut fd = eval(d, &mut best);
            for _ in 0..WORST_STEPS {
                if fc > fd {
                    b = d;
                    d = c;
                    fd = fc;
                    c = b - INV_PHI * (b - a);
                    fc = eval(c, &mut best);
                } else {
                    a = c;
                    c = d;
                    fc = fd;
                    d = a + INV_PHI * (b - a);
                    fd = eval(d, &mut best);
                }
            }
        }
    }
    best
}

//! The robust settings: bands of design variables, uncertain parameters
//! and their distributions, the starts tried at every speed, and
//! [`RobustSpec`], the robust part of an optimisation.

use crate::study::Knob;
use serde::{Deserialize, Serialize};

/// A design variable given as a band: centre searched, width fixed or
/// bounded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// Least width (the key's unit).
    pub width_min: f64,
    /// Largest width (equal to `width_min`: fixed).
    pub width_max: f64,
    /// Values sampled across the band (>= 2: both ends).
    pub samples: usize,
}

/// How an uncertain parameter is distributed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Distribution {
    /// Uniform on `[lo, hi]`.
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// Normal with `mean` and `sd`, truncated to `[lo, hi]`.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// One of the listed values, each equally likely.
    Values(Vec<f64>),
}

impl Distribution {
    /// The worst-case grid values: the ends (bounds) or every listed value.
    pub fn grid(&self) -> Vec<f64> {
        match self {
            Distribution::Uniform { lo, hi } | Distribution::Normal { lo, hi, .. } => {
                if hi <= lo {
                    vec![*lo]
                } else {
                    vec![*lo, *hi]
                }
            }
            Distribution::Values(v) => v.clone(),
        }
    }

    /// The value at cumulative probability `p` in `[0, 1)`.
    pub fn quantile(&self, p: f64) -> f64 {
        match self {
            Distribution::Uniform { lo, hi } => lo + p * (hi - lo),
            Distribution::Normal { mean, sd, lo, hi } => {
                let (a, b) = (normal_cdf((lo - mean) / sd), normal_cdf((hi - mean) / sd));
                (mean + sd * normal_quantile(a + p * (b - a))).clamp(*lo, *hi)
            }
            Distribution::Values(v) => v[((p * v.len() as f64) as usize).min(v.len() - 1)],
        }
    }

    /// Its range `(lo, hi)`.
    pub fn range(&self) -> (f64, f64) {
        match self {
            Distribution::Uniform { lo, hi } | Distribution::Normal { lo, hi, .. } => (*lo, *hi),
            Distribution::Values(v) => (
                v.iter().copied().fold(f64::INFINITY, f64::min),
                v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ),
        }
    }
}

/// Standard normal CDF (Abramowitz & Stegun 26.2.17 through erfc, |error| < 1.5e-7).
pub fn normal_cdf(x: f64) -> f64 {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * z);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erfc = poly * (-z * z).exp();
    if x >= 0.0 {
        1.0 - 0.5 * erfc
    } else {
        0.5 * erfc
    }
}

/// Standard normal quantile (Acklam's rational approximation, relative
/// error < 1.2e-9), `p` in `(0, 1)`.
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// An uncertain parameter: a study key and its distribution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Uncertain {
    /// The key.
    #[serde(rename = "key", with = "crate::optimise::knob_name")]
    pub knob: Knob,
    /// Its distribution.
    pub distribution: Distribution,
}

/// How the continuation starts of a robust study are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Continuation {
    /// No continuation starts.
    None,
    /// From the attractor the lower and the upper neighbouring grid speed
    /// reached from equilibrium.
    Neighbour,
    /// Whole run-up and run-down paths along the grid.
    Path,
}

/// The starts tried at every speed of every scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Starts {
    /// Continuation both ways.
    pub continuation: Continuation,
    /// The static equilibrium, fresh at every speed.
    pub equilibrium: bool,
    /// Kicks added to X' of the equilibrium (one fresh start each).
    pub kicks: Vec<f64>,
    /// Seeded random states per speed (the basin box of `sweep::basins`).
    pub random: usize,
}

impl Starts {
    /// Starts per speed and scenario.
    pub fn count(&self) -> usize {
        2 * usize::from(self.continuation != Continuation::None)
            + usize::from(self.equilibrium)
            + self.kicks.len()
            + self.random
    }

    /// The starts, named.
    pub fn names(&self) -> Vec<String> {
        let mut v = vec![];
        match self.continuation {
            Continuation::None => {}
            Continuation::Neighbour => {
                v.extend(["lower-neighbour".to_string(), "upper-neighbour".to_string()]);
            }
            Continuation::Path => v.extend(["run-up".to_string(), "run-down".to_string()]),
        }
        if self.equilibrium {
            v.push("equilibrium".into());
        }
        v.extend(self.kicks.iter().map(|k| format!("kick {k:+}")));
        if self.random > 0 {
            v.push(format!("{} random", self.random));
        }
        v
    }

    /// Twice as many starts: mirrored and halved kicks added, twice the
    /// random starts (at least 2).
    pub fn doubled(&self) -> Starts {
        let mut kicks = self.kicks.clone();
        for k in &self.kicks {
            for extra in [-k, 0.5 * k] {
                if kicks.len() < 2 * self.kicks.len().max(1) && !kicks.contains(&extra) {
                    kicks.push(extra);
                }
            }
        }
        if kicks.is_empty() {
            kicks.push(-1.5);
        }
        Starts {
            continuation: self.continuation,
            equilibrium: self.equilibrium,
            kicks,
            random: (2 * self.random).max(2),
        }
    }
}

/// The robust part of an optimisation (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustSpec {
    /// Speed window that must be stable, rpm.
    pub required_rpm: (f64, f64),
    /// Range scanned for the stable window, rpm.
    pub scan_rpm: (f64, f64),
    /// Speeds across `scan_rpm` (the required window's ends are added).
    pub scan_speeds: usize,
    /// Uncertain parameters.
    pub uncertain: Vec<Uncertain>,
    /// Latin-hypercube samples beyond the worst-case grid.
    pub uncertain_samples: usize,
    /// Starts per speed.
    pub starts: Starts,
    /// Largest share of bad starts at a stable speed (0: none).
    pub max_bad_basin: f64,
    /// Seed of the samples and random starts.
    pub seed: u64,
}

//! # Robust design: tolerance bands, uncertain parameters, coexisting attractors
//!
//! Owns the robust form of the design question: which *band* of a design
//! variable (its centre searched, its width the manufacturing tolerance)
//! keeps a *required* speed window in stable periodic motion within the
//! load limit for every value of the uncertain parameters and from every
//! start tried, and how wide is the stable speed window around it.
//!
//! ## Judging a design
//! A design is a centre (and, when bounded, a width) for each band variable
//! and a value for each plain variable. It is judged on *scenarios*: every
//! combination of
//! * band samples: `band_samples` equally spaced values across each band
//!   (its ends, and the centre for 3 or more), and
//! * uncertain values: the worst-case grid (the ends of every range, the
//!   bounds of a normal distribution, every listed value; all combinations)
//!   plus `uncertain_samples` Latin-hypercube samples (seeded), drawn from
//!   the distribution (uniform, truncated normal, or the listed values).
//!
//! For each scenario the pair runs over a speed grid (`scan_speeds` speeds
//! across `speed_range_rpm`, plus the required window's ends) from several
//! starts: the static equilibrium, the kicked equilibrium for every
//! `kicks`, `random_starts` seeded random states per speed (the basin box
//! of `sweep::basins`), and continuation both ways ([`Continuation`]):
//! by default from the neighbouring speeds (each speed started from the
//! attractor its lower and its upper grid neighbour reached from
//! equilibrium, so a coexisting attractor one speed step away is seen), or
//! as whole run-up and run-down paths along the grid (a machine that runs
//! through the entire scanned range). A start is *good* when it ends periodic within the
//! load limit. A speed is *stable* when, in every scenario, the share of
//! bad starts is at most `max_bad_basin` (default 0: every start good).
//!
//! ## What is preferred
//! Among designs whose required window is stable at every grid speed: the
//! widest contiguous stable speed window containing it, then the largest
//! margin (distance from the required window to the nearest unstable speed,
//! the smaller side), then the lowest worst-case dynamic factor over the
//! window. The search minimises one cost that ranks in that order
//! ([`robust_cost`]); every evaluated design is kept, and the designs not
//! dominated in (window width, worst-case dynamic factor, band centre) form
//! the Pareto set (smaller band centres preferred: less backlash, less
//! impact energy and positioning error).
//!
//! The generic part ([`band_points`], [`scenarios`], [`WorstCase`]) works
//! on any cost function of the variables; a synthetic objective in the tests
//! uses it as the gear pair does.

use super::search::{Objective, SearchResult, SearchSettings};
use super::{DesignVar, FAILED_DYNAMIC_FACTOR};
use crate::analysis::InitialState;
use crate::classify::MotionClass;
use crate::grid::linspace;
use crate::study::{Case, Knob};
use crate::sweep::{sweep_point, GearSweep, Parametric, PointClass, PointOutcome};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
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
    #[serde(rename = "key", with = "super::knob_name")]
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

// ----------------------------------------------------------- generic part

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

// --------------------------------------------------------------- gear part

/// A robust design: band centres (plain variables: their value) and widths
/// (0 for plain variables).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustDesign {
    /// Centre (or value) per variable.
    pub centres: Vec<f64>,
    /// Band width per variable (0: not a band).
    pub widths: Vec<f64>,
}

/// One concrete case of a design: variable values and uncertain values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Value per design variable.
    pub values: Vec<f64>,
    /// Value per uncertain parameter.
    pub uncertain: Vec<f64>,
}

/// A check that failed: where, in which scenario, from which start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustFailure {
    /// Speed, rpm.
    pub rpm: f64,
    /// The scenario.
    pub scenario: Scenario,
    /// The start.
    pub start: String,
    /// Class reached.
    pub class: PointClass,
    /// Dynamic factor reached.
    pub dynamic_factor: Option<f64>,
}

/// What a robust evaluation found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustScore {
    /// The design.
    pub design: RobustDesign,
    /// Every grid speed stable (in every scenario, from the starts allowed)
    /// across the required window.
    pub feasible: bool,
    /// Share of failing checks (scenario x start) inside the required window.
    pub violation: f64,
    /// Widest contiguous stable window containing the required one, rpm.
    pub window: Option<(f64, f64)>,
    /// Its width, rpm (0 if none).
    pub width_rpm: f64,
    /// Smaller distance from the required window to the window's ends, rpm.
    pub margin_rpm: f64,
    /// Largest dynamic factor over the window (or the required window when
    /// infeasible), every scenario and start.
    pub worst_dynamic_factor: f64,
    /// The first failing check inside the required window (lowest speed).
    pub first_failure: Option<RobustFailure>,
    /// When infeasible: the stable grid speeds from the required window's
    /// lower end upward, rpm (None if that end itself fails).
    #[serde(default)]
    pub partial_window: Option<(f64, f64)>,
    /// The failures just outside the stable window (below and above).
    pub nearest_instability: Vec<RobustFailure>,
    /// Scenarios judged.
    pub scenarios: usize,
    /// Starts per speed and scenario.
    pub starts: usize,
    /// Grid speeds.
    pub speeds: usize,
    /// Point analyses run.
    pub analyses: usize,
    /// Cost (lower is better).
    pub cost: f64,
}

/// The cost that ranks designs as the module docs say: feasible designs by
/// window width, then margin, then worst-case dynamic factor (all below 1);
/// infeasible ones above 10 by their violation.
pub fn robust_cost(s: &RobustScore, scan_width: f64) -> f64 {
    let df = s.worst_dynamic_factor.min(FAILED_DYNAMIC_FACTOR);
    if s.feasible {
        -(s.width_rpm / scan_width) - 0.1 * (s.margin_rpm / scan_width) + 1e-3 * df
    } else {
        10.0 + 10.0 * s.violation + 1e-3 * df
    }
}

/// The speed grid: `n` speeds across the scan range plus the required
/// window's ends, increasing.
pub fn speed_grid(r: &RobustSpec, factor: usize) -> Vec<f64> {
    let mut g = linspace(r.scan_rpm.0, r.scan_rpm.1, (r.scan_speeds * factor).max(2));
    g.extend([r.required_rpm.0, r.required_rpm.1]);
    g.sort_by(f64::total_cmp);
    g.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
    g
}

/// The scenarios of a design: band samples x uncertain values.
pub fn design_scenarios(
    vars: &[DesignVar],
    r: &RobustSpec,
    d: &RobustDesign,
    sample_factor: usize,
) -> Vec<Scenario> {
    let bands: Vec<Vec<f64>> = vars
        .iter()
        .zip(d.centres.iter().zip(&d.widths))
        .map(|(v, (&c, &w))| band_points(c, w, v.band.map_or(1, |b| b.samples)))
        .collect();
    let dists: Vec<Distribution> = r.uncertain.iter().map(|u| u.distribution.clone()).collect();
    let unc = scenarios(
        &dists,
        r.uncertain_samples * sample_factor,
        r.seed ^ 0x005E_ED0F_u64.wrapping_mul(sample_factor as u64),
    );
    combinations(&bands)
        .into_iter()
        .flat_map(|values| {
            unc.iter().map(move |u| Scenario {
                values: values.clone(),
                uncertain: u.clone(),
            })
        })
        .collect()
}

/// The case of one scenario (why not, when a value cannot be set).
pub fn scenario_case(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    s: &Scenario,
) -> Result<Case, String> {
    let mut c = case.clone();
    for (v, x) in vars.iter().zip(&s.values) {
        let x = if v.knob.is_whole() { x.round() } else { *x };
        c = v.knob.apply(&c, x)?;
    }
    for (u, x) in r.uncertain.iter().zip(&s.uncertain) {
        c = u.knob.apply(&c, *x)?;
    }
    Ok(c)
}

/// A fresh start at every grid speed (in parallel, grid order).
fn fresh(grid: &[f64], f: impl Fn(usize, f64) -> PointOutcome + Sync) -> Vec<PointOutcome> {
    grid.par_iter()
        .enumerate()
        .with_max_len(1)
        .map(|(i, &v)| f(i, v))
        .collect()
}

/// A continuation path along `order` (indices into the grid).
fn path(
    model: &GearSweep<'_>,
    grid: &[f64],
    order: impl Iterator<Item = usize>,
) -> Vec<PointOutcome> {
    let mut out: Vec<Option<PointOutcome>> = vec![None; grid.len()];
    let mut x0 = None;
    for i in order {
        let r = model.analyse(grid[i], x0.as_ref());
        x0 = r.as_ref().ok().map(GearSweep::final_state);
        out[i] = Some(r);
    }
    out.into_iter()
        .map(|p| p.expect("every speed run"))
        .collect()
}

/// A seeded random start at `rpm` (the basin box of `sweep::basins`).
fn random_point(case: &Case, rpm: f64, k: usize, seed: u64) -> PointOutcome {
    use crate::sweep::basins::defaults::{BOX_DISPLACEMENT, BOX_VELOCITY};
    let c = Knob::Rpm.apply(case, rpm)?;
    let sys = crate::model::GearSystem::new(&c.groups, c.omega);
    let mut x = sys.static_equilibrium();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(
        seed ^ rpm.to_bits().rotate_left(17) ^ (k as u64).wrapping_mul(0x9E37_79B9),
    );
    x[0] += BOX_DISPLACEMENT * rng.random_range(-1.0..=1.0);
    x[5] += BOX_VELOCITY * c.omega * rng.random_range(-1.0..=1.0);
    sweep_point(&c, rpm, &InitialState::State(x))
}

/// Every start of one scenario over the grid: outcomes per job, in grid
/// order, and the point analyses run.
fn scenario_runs(
    case: &Case,
    grid: &[f64],
    jobs: &[StartJob],
    continuation: Continuation,
    seed: u64,
) -> (Vec<Vec<PointOutcome>>, usize) {
    let model = GearSweep::new(case, Knob::Rpm);
    let needs_eq = jobs.contains(&StartJob::Kick(0.0)) || continuation == Continuation::Neighbour;
    let eq = needs_eq.then(|| fresh(grid, |_, v| model.analyse(v, None)));
    let mut analyses = eq.as_ref().map_or(0, Vec::len);
    let n = grid.len();
    let runs = jobs
        .iter()
        .map(|job| {
            let out = match (job, continuation) {
                (StartJob::Kick(k), _) if *k == 0.0 => {
                    return eq.clone().expect("computed");
                }
                (StartJob::Up, Continuation::Path) => path(&model, grid, 0..n),
                (StartJob::Down, Continuation::Path) => path(&model, grid, (0..n).rev()),
                (StartJob::Up | StartJob::Down, _) => {
                    let eq = eq.as_ref().expect("computed");
                    let up = matches!(job, StartJob::Up);
                    fresh(grid, |i, v| {
                        let from = if up {
                            i.checked_sub(1)
                        } else {
                            Some(i + 1).filter(|&j| j < n)
                        };
                        match from.map(|j| &eq[j]) {
                            Some(Ok(p)) => model.analyse(v, Some(&GearSweep::final_state(p))),
                            // No neighbour (or it failed): the equilibrium's own result.
                            _ => eq[i].clone(),
                        }
                    })
                }
                (StartJob::Kick(k), _) => {
                    let m = GearSweep {
                        case,
                        knob: Knob::Rpm,
                        kick: *k,
                    };
                    fresh(grid, |_, v| m.analyse(v, None))
                }
                (StartJob::Random(k), _) => fresh(grid, |_, v| random_point(case, v, *k, seed)),
            };
            analyses += out.len();
            out
        })
        .collect();
    (runs, analyses)
}

/// A start as a job over the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
enum StartJob {
    Up,
    Down,
    Kick(f64),
    Random(usize),
}

impl StartJob {
    fn name(&self, continuation: Continuation) -> String {
        let path = continuation == Continuation::Path;
        match self {
            StartJob::Up if path => "run-up".into(),
            StartJob::Down if path => "run-down".into(),
            StartJob::Up => "lower-neighbour".into(),
            StartJob::Down => "upper-neighbour".into(),
            StartJob::Kick(k) if *k == 0.0 => "equilibrium".into(),
            StartJob::Kick(k) => format!("kick {k:+}"),
            StartJob::Random(k) => format!("random {k}"),
        }
    }
}

fn start_jobs(s: &Starts) -> Vec<StartJob> {
    let mut v = vec![];
    if s.continuation != Continuation::None {
        v.extend([StartJob::Up, StartJob::Down]);
    }
    if s.equilibrium {
        v.push(StartJob::Kick(0.0));
    }
    v.extend(s.kicks.iter().map(|&k| StartJob::Kick(k)));
    v.extend((0..s.random).map(StartJob::Random));
    v
}

/// Whether an outcome is good: periodic within the load limit.
fn good(p: &PointOutcome, limit: Option<f64>) -> bool {
    p.as_ref().is_ok_and(|p| {
        matches!(p.class, MotionClass::Periodic(_)) && limit.is_none_or(|l| p.dynamic_factor <= l)
    })
}

fn dynamic_factor(p: &PointOutcome) -> f64 {
    p.as_ref()
        .map(|p| p.dynamic_factor)
        .unwrap_or(FAILED_DYNAMIC_FACTOR)
}

/// The checks of a robust evaluation: the speed grid, the scenarios and the
/// starts. Each scenario is an independent unit of work ([`run_scenario`]),
/// so an evaluation can be split over machines and assembled
/// ([`score_runs`]) from the scenarios' outcomes in any grouping.
#[derive(Debug, Clone)]
pub struct RobustPlan {
    /// Speeds, rpm.
    pub grid: Vec<f64>,
    /// Scenarios (band samples x uncertain values).
    pub scenarios: Vec<Scenario>,
    jobs: Vec<StartJob>,
    continuation: Continuation,
}

impl RobustPlan {
    /// The plan of design `d`: `factor` multiplies the speeds and the
    /// uncertain samples (re-verification: 2).
    pub fn new(
        vars: &[DesignVar],
        r: &RobustSpec,
        d: &RobustDesign,
        factor: usize,
        starts: &Starts,
    ) -> RobustPlan {
        RobustPlan {
            grid: speed_grid(r, factor),
            scenarios: design_scenarios(vars, r, d, factor),
            jobs: start_jobs(starts),
            continuation: starts.continuation,
        }
    }

    /// Starts per speed and scenario.
    pub fn starts(&self) -> usize {
        self.jobs.len()
    }

    /// Outcomes of one scenario ([`run_scenario`]): starts x speeds.
    pub fn outcomes_per_scenario(&self) -> usize {
        self.jobs.len() * self.grid.len()
    }

    /// Point analyses a scenario that can be set up runs (the equilibrium
    /// once, shared by its start and the neighbour continuations).
    fn analyses(&self) -> usize {
        let needs_eq = self.jobs.contains(&StartJob::Kick(0.0))
            || self.continuation == Continuation::Neighbour;
        let own = self
            .jobs
            .iter()
            .filter(|j| **j != StartJob::Kick(0.0))
            .count();
        (usize::from(needs_eq) + own) * self.grid.len()
    }
}

/// Runs scenario `s` of `plan`: every start over the grid, start by start
/// (each in grid order), flattened.
pub fn run_scenario(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    plan: &RobustPlan,
    s: usize,
) -> Vec<PointOutcome> {
    match scenario_case(case, vars, r, &plan.scenarios[s]) {
        Ok(c) => scenario_runs(&c, &plan.grid, &plan.jobs, plan.continuation, r.seed)
            .0
            .into_iter()
            .flatten()
            .collect(),
        Err(e) => vec![Err(e); plan.outcomes_per_scenario()],
    }
}

/// Evaluates a robust design (module docs). `factor` multiplies the speeds,
/// the uncertain samples (re-verification: 2); `starts` may be doubled too.
pub fn evaluate_robust(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    limit: Option<f64>,
    d: &RobustDesign,
    factor: usize,
    starts: &Starts,
) -> RobustScore {
    let plan = RobustPlan::new(vars, r, d, factor, starts);
    let per: Vec<Vec<PointOutcome>> = (0..plan.scenarios.len())
        .into_par_iter()
        .with_max_len(1)
        .map(|s| run_scenario(case, vars, r, &plan, s))
        .collect();
    score_runs(case, vars, r, limit, d, &plan, &per)
}

/// Per grid speed of an evaluation: whether it is stable, the largest share
/// of bad starts over the scenarios, the worst dynamic factor.
pub fn speed_verdicts(
    r: &RobustSpec,
    limit: Option<f64>,
    plan: &RobustPlan,
    per: &[Vec<PointOutcome>],
) -> Vec<(bool, f64, f64)> {
    let (n, m) = (plan.grid.len(), plan.jobs.len());
    (0..n)
        .map(|i| {
            let bad =
                |run: &Vec<PointOutcome>| (0..m).filter(|&j| !good(&run[j * n + i], limit)).count();
            let worst = per.iter().map(bad).max().unwrap_or(0);
            let df = per
                .iter()
                .flat_map(|run| (0..m).map(move |j| dynamic_factor(&run[j * n + i])))
                .fold(0.0, f64::max);
            // The same test as the score's stable speeds.
            let stable = worst as f64 <= r.max_bad_basin * m as f64 + 1e-12;
            (stable, worst as f64 / m.max(1) as f64, df)
        })
        .collect()
}

/// The score of design `d` from its scenarios' outcomes `per`
/// ([`run_scenario`], in scenario order).
pub fn score_runs(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    limit: Option<f64>,
    d: &RobustDesign,
    plan: &RobustPlan,
    per: &[Vec<PointOutcome>],
) -> RobustScore {
    let (grid, scen, jobs) = (&plan.grid, &plan.scenarios, &plan.jobs);
    let analyses = scen
        .iter()
        .filter(|sc| scenario_case(case, vars, r, sc).is_ok())
        .count()
        * plan.analyses();
    let n = grid.len();
    let runs: Vec<Vec<PointOutcome>> = per
        .iter()
        .flat_map(|p| p.chunks(n.max(1)).map(<[PointOutcome]>::to_vec))
        .collect();
    let pairs: Vec<(usize, usize)> = (0..scen.len())
        .flat_map(|s| (0..jobs.len()).map(move |j| (s, j)))
        .collect();
    let per_scenario = jobs.len().max(1);
    // A speed is stable when every scenario's bad share is within the limit.
    let stable: Vec<bool> = (0..grid.len())
        .map(|i| {
            (0..scen.len()).all(|s| {
                let bad = (0..jobs.len())
                    .filter(|&j| !good(&runs[s * per_scenario + j][i], limit))
                    .count();
                bad as f64 <= r.max_bad_basin * jobs.len() as f64 + 1e-12
            })
        })
        .collect();
    let failure = |i: usize| -> Option<RobustFailure> {
        pairs.iter().enumerate().find_map(|(k, &(s, j))| {
            let p = &runs[k][i];
            (!good(p, limit)).then(|| RobustFailure {
                rpm: grid[i],
                scenario: scen[s].clone(),
                start: jobs[j].name(plan.continuation),
                class: PointClass::of(p),
                dynamic_factor: p.as_ref().ok().map(|p| p.dynamic_factor),
            })
        })
    };
    let (rlo, rhi) = r.required_rpm;
    let inside: Vec<usize> = (0..grid.len())
        .filter(|&i| grid[i] >= rlo - 1e-9 && grid[i] <= rhi + 1e-9)
        .collect();
    let checks = inside.len() * pairs.len();
    let failing = inside
        .iter()
        .map(|&i| runs.iter().filter(|run| !good(&run[i], limit)).count())
        .sum::<usize>();
    let feasible = inside.iter().all(|&i| stable[i]);
    let worst = |idx: &[usize]| {
        idx.iter()
            .flat_map(|&i| runs.iter().map(move |run| dynamic_factor(&run[i])))
            .fold(0.0, f64::max)
    };
    let (window, span, nearest) = if feasible && !inside.is_empty() {
        let (mut a, mut b) = (inside[0], *inside.last().expect("non-empty"));
        while a > 0 && stable[a - 1] {
            a -= 1;
        }
        while b + 1 < grid.len() && stable[b + 1] {
            b += 1;
        }
        let mut near = vec![];
        if a > 0 {
            near.extend(failure(a - 1));
        }
        if b + 1 < grid.len() {
            near.extend(failure(b + 1));
        }
        (Some((grid[a], grid[b])), (a..=b).collect::<Vec<_>>(), near)
    } else {
        (None, inside.clone(), vec![])
    };
    let partial_window = if feasible || inside.is_empty() || !stable[inside[0]] {
        None
    } else {
        let a = inside[0];
        let mut b = a;
        while b + 1 < grid.len() && stable[b + 1] {
            b += 1;
        }
        Some((grid[a], grid[b]))
    };
    let width_rpm = window.map_or(0.0, |(a, b)| b - a);
    let margin_rpm = window.map_or(0.0, |(a, b)| (rlo - a).min(b - rhi));
    let mut score = RobustScore {
        design: d.clone(),
        feasible,
        violation: if checks > 0 {
            failing as f64 / checks as f64
        } else {
            0.0
        },
        window,
        width_rpm,
        margin_rpm,
        worst_dynamic_factor: worst(&span),
        first_failure: inside.iter().find_map(|&i| failure(i)),
        partial_window,
        nearest_instability: nearest,
        scenarios: scen.len(),
        starts: jobs.len(),
        speeds: grid.len(),
        analyses,
        cost: 0.0,
    };
    score.cost = robust_cost(&score, r.scan_rpm.1 - r.scan_rpm.0);
    score
}

/// The robust search box: the variables with a non-empty range, then the
/// widths of bands with a bounded width.
pub fn robust_dims(vars: &[DesignVar]) -> (Vec<usize>, Vec<usize>) {
    let centres = (0..vars.len())
        .filter(|&i| vars[i].max > vars[i].min)
        .collect();
    let widths = (0..vars.len())
        .filter(|&i| vars[i].band.is_some_and(|b| b.width_max > b.width_min))
        .collect();
    (centres, widths)
}

/// The robust design at unit point `u`.
pub fn robust_design(vars: &[DesignVar], u: &[f64]) -> RobustDesign {
    let (cs, ws) = robust_dims(vars);
    let mut centres: Vec<f64> = vars.iter().map(|v| v.min).collect();
    let mut widths: Vec<f64> = vars
        .iter()
        .map(|v| v.band.map_or(0.0, |b| b.width_min))
        .collect();
    let mut k = 0;
    for &i in &cs {
        centres[i] = vars[i].min + u[k] * (vars[i].max - vars[i].min);
        k += 1;
    }
    for &i in &ws {
        let b = vars[i].band.expect("a band");
        widths[i] = b.width_min + u[k] * (b.width_max - b.width_min);
        k += 1;
    }
    RobustDesign { centres, widths }
}

/// The gear robust design problem on the unit box.
pub struct RobustObjective<'a> {
    /// Base case.
    pub case: &'a Case,
    /// Variables (bands and plain).
    pub vars: &'a [DesignVar],
    /// The robust settings.
    pub robust: &'a RobustSpec,
    /// Load limit (dynamic factor).
    pub limit: Option<f64>,
}

impl Objective for RobustObjective<'_> {
    type Detail = RobustScore;
    fn dim(&self) -> usize {
        let (c, w) = robust_dims(self.vars);
        c.len() + w.len()
    }
    fn evaluate(&self, u: &[f64]) -> (f64, RobustScore) {
        let d = robust_design(self.vars, u);
        let s = evaluate_robust(
            self.case,
            self.vars,
            self.robust,
            self.limit,
            &d,
            1,
            &self.robust.starts,
        );
        (s.cost, s)
    }
}

/// Runs the robust search.
pub fn search_robust(
    o: &RobustObjective<'_>,
    settings: &SearchSettings,
    tick: &(dyn Fn() + Sync),
    checkpoint: Option<&super::search::Checkpoint<'_, RobustScore>>,
) -> Result<SearchResult<RobustScore>, String> {
    super::search::search_with(o, settings, tick, checkpoint)
}

/// The evaluated designs not dominated in (larger window width, smaller
/// worst-case dynamic factor, smaller first centre), feasible ones only,
/// ordered by width (widest first).
pub fn pareto(scores: &[RobustScore]) -> Vec<RobustScore> {
    let feasible: Vec<&RobustScore> = scores.iter().filter(|s| s.feasible).collect();
    let key = |s: &RobustScore| {
        (
            -s.width_rpm,
            s.worst_dynamic_factor,
            s.design.centres.first().copied().unwrap_or(0.0),
        )
    };
    let dominates = |a: &RobustScore, b: &RobustScore| {
        let (ka, kb) = (key(a), key(b));
        ka.0 <= kb.0 && ka.1 <= kb.1 && ka.2 <= kb.2 && ka != kb
    };
    let mut front: Vec<RobustScore> = feasible
        .iter()
        .filter(|s| !feasible.iter().any(|o| dominates(o, s)))
        .map(|s| (*s).clone())
        .collect();
    front.sort_by(|a, b| {
        key(a)
            .partial_cmp(&key(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    front.dedup_by(|a, b| key(a) == key(b));
    front
}

/// Distance in each band variable from the design to the nearest centre
/// whose required window is not stable (the other variables at the design),
/// searched outward in steps of a quarter band width up to `steps` steps
/// each side: `(below, above)`, None where none was found within the
/// steps (or the variable's range ended first).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BandMargin {
    /// The variable.
    pub key: String,
    /// Distance below the centre to the nearest unstable centre.
    pub below: Option<f64>,
    /// Distance above.
    pub above: Option<f64>,
    /// Furthest distance checked each side.
    pub searched: f64,
}

/// The band margins of `d` (see [`BandMargin`]).
pub fn band_margins(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    limit: Option<f64>,
    d: &RobustDesign,
    steps: usize,
) -> Vec<BandMargin> {
    vars.iter()
        .enumerate()
        .filter(|(_, v)| v.band.is_some())
        .map(|(i, v)| {
            let step = 0.25 * d.widths[i].max(1e-12);
            let side = |sign: f64| -> Option<f64> {
                (1..=steps)
                    .find_map(|k| {
                        let mut dd = d.clone();
                        dd.centres[i] += sign * step * k as f64;
                        // Stop where the band leaves the key's accepted values.
                        let ends = band_points(dd.centres[i], dd.widths[i], 2);
                        let valid = ends.iter().all(|&x| v.knob.apply(case, x).is_ok());
                        if !valid {
                            return Some(None);
                        }
                        let s = evaluate_robust(case, vars, r, limit, &dd, 1, &r.starts);
                        (!s.feasible).then_some(Some(step * k as f64))
                    })
                    .flatten()
            };
            BandMargin {
                key: v.key().to_string(),
                below: side(-1.0),
                above: side(1.0),
                searched: step * steps as f64,
            }
        })
        .collect()
}

/// A certification: one design judged on the full grid (`factor` times
/// the speeds and uncertain samples; starts doubled from 2). Recorded in
/// shard files so that `merge` rebuilds the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CertifyTask {
    /// The design judged.
    pub design: RobustDesign,
    /// Multiplier of speeds and uncertain samples (>= 1).
    pub factor: usize,
}

impl CertifyTask {
    /// The starts of the certification.
    pub fn starts(&self, r: &RobustSpec) -> Starts {
        if self.factor >= 2 {
            r.starts.doubled()
        } else {
            r.starts.clone()
        }
    }
}

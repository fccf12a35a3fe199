//! The checks of a robust evaluation and how they run: a design, its
//! scenarios and speed grid, the starts as jobs over the grid, the plan
//! ([`RobustPlan`]), one scenario's runs ([`run_scenario`]), and the
//! certification task.

use super::checks::Checks;
use super::{band_points, combinations, scenarios, Continuation, Distribution, RobustSpec, Starts};
use crate::analysis::InitialState;
use crate::grid::linspace;
use crate::optimise::DesignVar;
use crate::study::{Case, Knob, KnobError};
use crate::sweep::{equilibrium, knob_point, start_point, PointOutcome, PointStart};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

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

/// The speed grid: `n` speeds across the scan range plus the required
/// window's ends, increasing.
pub fn speed_grid(r: &RobustSpec, factor: usize) -> Vec<f64> {
    let g = linspace(r.scan_rpm.0, r.scan_rpm.1, (r.scan_speeds * factor).max(2));
    with_speeds(g, &[r.required_rpm.0, r.required_rpm.1])
}

/// `grid` with the speeds `extra` inserted: increasing, each speed once
/// (speeds within 1e-9 relative are one).
pub(super) fn with_speeds(mut grid: Vec<f64>, extra: &[f64]) -> Vec<f64> {
    grid.extend_from_slice(extra);
    grid.sort_by(f64::total_cmp);
    grid.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
    grid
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
) -> Result<Case, KnobError> {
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

/// A continuation path along `order` (indices into the grid).
pub(super) fn path(
    case: &Case,
    grid: &[f64],
    order: impl Iterator<Item = usize>,
) -> Vec<PointOutcome> {
    let mut out: Vec<Option<PointOutcome>> = vec![None; grid.len()];
    let mut x0: Option<Vec<f64>> = None;
    for i in order {
        let r = knob_point(
            case,
            Knob::Rpm,
            InitialState::Equilibrium,
            grid[i],
            x0.as_deref(),
        );
        x0 = r.as_ref().ok().map(|p| p.handover.clone());
        out[i] = Some(r);
    }
    out.into_iter()
        .map(|p| p.expect("every speed run"))
        .collect()
}

/// A seeded random start at `rpm` (the basin box of `sweep::basins`).
pub(super) fn random_point(case: &Case, rpm: f64, k: usize, seed: u64) -> PointOutcome {
    use crate::sweep::basins::defaults::{BOX_DISPLACEMENT, BOX_VELOCITY};
    let c = Knob::Rpm.apply(case, rpm)?;
    let mut x = equilibrium(&c);
    let rate = x.len() / 2;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(
        seed ^ rpm.to_bits().rotate_left(17) ^ (k as u64).wrapping_mul(0x9E37_79B9),
    );
    x[0] += BOX_DISPLACEMENT * rng.random_range(-1.0..=1.0);
    x[rate] += BOX_VELOCITY * c.omega * rng.random_range(-1.0..=1.0);
    start_point(&c, rpm, &PointStart::State(x))
}

/// A start as a job over the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum StartJob {
    Up,
    Down,
    Kick(f64),
    Random(usize),
}

impl StartJob {
    pub(super) fn name(&self, continuation: Continuation) -> String {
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

pub(super) fn start_jobs(s: &Starts) -> Vec<StartJob> {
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

/// The checks of a robust evaluation: the speed grid, the scenarios and the
/// starts. Each scenario is an independent unit of work ([`run_scenario`]),
/// so an evaluation can be split over machines and assembled
/// ([`score_runs`](super::score_runs)) from the scenarios' outcomes in any grouping.
#[derive(Debug, Clone)]
pub struct RobustPlan {
    /// Speeds, rpm.
    pub grid: Vec<f64>,
    /// Scenarios (band samples x uncertain values).
    pub scenarios: Vec<Scenario>,
    pub(super) jobs: Vec<StartJob>,
    pub(super) continuation: Continuation,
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

    /// Whether the equilibrium start runs at every speed: as a start of its
    /// own, or as the state the neighbour starts begin from.
    pub(super) fn needs_equilibrium(&self) -> bool {
        self.jobs.contains(&StartJob::Kick(0.0)) || self.continuation == Continuation::Neighbour
    }

    /// Point analyses a scenario that can be set up runs (the equilibrium
    /// once, shared by its start and the neighbour continuations).
    pub(super) fn analyses(&self) -> usize {
        let needs_eq = self.needs_equilibrium();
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
    let one = RobustPlan {
        scenarios: vec![plan.scenarios[s].clone()],
        ..plan.clone()
    };
    let mut checks = Checks::new(case, vars, r, &one);
    checks.ensure(&(0..one.grid.len()).collect::<Vec<_>>());
    checks.into_outcomes().into_flat()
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

//! Scoring a robust design from its scenarios' outcomes: good starts,
//! stable speeds, the stable window and its margin, the worst-case dynamic
//! factor, the failures, and the cost that ranks designs.

use super::checks::Outcomes;
use super::{scenario_case, RobustDesign, RobustPlan, RobustSpec, Scenario};
use crate::classify::MotionClass;
use crate::optimise::{DesignVar, FAILED_DYNAMIC_FACTOR};
use crate::study::Case;
use crate::sweep::{PointClass, PointOutcome};
use serde::{Deserialize, Serialize};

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

/// Tie tolerance of the window width and of the margin: 1e-4 of the
/// scanned speed range (0.4 rpm for a 4,000 rpm scan); widths or margins
/// closer than this tie and the next level decides.
pub const WINDOW_TIE: f64 = 1e-4;

/// Tie tolerance of the worst-case dynamic factor (absolute).
pub const DYNAMIC_FACTOR_TIE: f64 = 1e-3;

/// Tie tolerance of the violation share of an infeasible design.
pub const VIOLATION_TIE: f64 = 1e-6;

/// The cost that ranks designs exactly lexicographically, as the module
/// docs say: every feasible design before every infeasible one; feasible
/// designs by window width (larger first), then margin (larger first), then
/// worst-case dynamic factor (smaller first); infeasible ones by violation
/// share (smaller first), then worst-case dynamic factor. Each level is
/// quantised by its tie tolerance ([`WINDOW_TIE`] of the scan width,
/// [`DYNAMIC_FACTOR_TIE`], [`VIOLATION_TIE`]) to a whole number, and the
/// levels are packed into one integer-valued cost with a radix above each
/// lower level's largest value, so no weighting trades one level against
/// another (all values stay below 2^53, exact in f64).
pub fn robust_cost(s: &RobustScore, scan_width: f64) -> f64 {
    let q = |x: f64, tie: f64, max: f64| (x.clamp(0.0, max) / tie).round();
    let df_max = FAILED_DYNAMIC_FACTOR;
    let df = q(s.worst_dynamic_factor, DYNAMIC_FACTOR_TIE, df_max);
    let df_radix = (df_max / DYNAMIC_FACTOR_TIE).round() + 1.0;
    let unit = WINDOW_TIE * scan_width.max(f64::MIN_POSITIVE);
    let w_max = 1.0 / WINDOW_TIE;
    let w_radix = w_max.round() + 1.0;
    if s.feasible {
        let width = q(s.width_rpm, unit, w_max * unit);
        let margin = q(s.margin_rpm, unit, w_max * unit);
        -((width * w_radix + margin) * df_radix) + df
    } else {
        // Above every feasible cost (those are at most df_radix).
        let v = q(s.violation, VIOLATION_TIE, 1.0);
        df_radix + 1.0 + v * df_radix + df
    }
}

/// The cost of the earlier weighted form (window width, 0.1 x margin and
/// 1e-3 x dynamic factor summed), kept to show where it ranks wrongly.
pub fn weighted_cost(s: &RobustScore, scan_width: f64) -> f64 {
    let df = s.worst_dynamic_factor.min(FAILED_DYNAMIC_FACTOR);
    if s.feasible {
        -(s.width_rpm / scan_width) - 0.1 * (s.margin_rpm / scan_width) + 1e-3 * df
    } else {
        10.0 + 10.0 * s.violation + 1e-3 * df
    }
}

/// Whether an outcome is good: periodic within the load limit (and the
/// ISO 6336 rating of a rated study).
pub(super) fn good(p: &PointOutcome, limit: Option<f64>) -> bool {
    p.as_ref()
        .is_ok_and(|p| matches!(p.class, MotionClass::Periodic(_)) && p.load_within(limit))
}

fn dynamic_factor(p: &PointOutcome) -> f64 {
    p.as_ref()
        .map(|p| p.dynamic_factor)
        .unwrap_or(FAILED_DYNAMIC_FACTOR)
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
/// ([`run_scenario`](super::run_scenario), in scenario order): every check
/// of the plan run.
pub fn score_runs(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    limit: Option<f64>,
    d: &RobustDesign,
    plan: &RobustPlan,
    per: &[Vec<PointOutcome>],
) -> RobustScore {
    let analyses = plan
        .scenarios
        .iter()
        .filter(|sc| scenario_case(case, vars, r, sc).is_ok())
        .count()
        * plan.analyses();
    score_outcomes(r, limit, d, plan, &Outcomes::full(plan, per), analyses)
}

/// Whether grid speed `i` is stable: in every scenario the share of bad
/// starts is within `max_bad_basin` (reads the checks at `i` only).
pub(super) fn stable_at(
    r: &RobustSpec,
    limit: Option<f64>,
    plan: &RobustPlan,
    runs: &Outcomes,
    i: usize,
) -> bool {
    let m = plan.jobs.len();
    (0..plan.scenarios.len()).all(|s| {
        let bad = (0..m)
            .filter(|&j| !good(runs.at(s * m + j, i), limit))
            .count();
        bad as f64 <= r.max_bad_basin * m as f64 + 1e-12
    })
}

/// The first failing check (scenario by scenario, start by start) at grid
/// speed `i`, if any.
pub(super) fn failure_at(
    limit: Option<f64>,
    plan: &RobustPlan,
    runs: &Outcomes,
    i: usize,
) -> Option<RobustFailure> {
    let m = plan.jobs.len();
    (0..plan.scenarios.len() * m).find_map(|k| {
        let p = runs.at(k, i);
        (!good(p, limit)).then(|| RobustFailure {
            rpm: plan.grid[i],
            scenario: plan.scenarios[k / m].clone(),
            start: plan.jobs[k % m].name(plan.continuation),
            class: PointClass::of(p),
            dynamic_factor: p.as_ref().ok().map(|p| p.dynamic_factor),
        })
    })
}

/// The grid indices inside the required window.
pub(super) fn inside_indices(r: &RobustSpec, grid: &[f64]) -> Vec<usize> {
    let (rlo, rhi) = r.required_rpm;
    (0..grid.len())
        .filter(|&i| grid[i] >= rlo - 1e-9 && grid[i] <= rhi + 1e-9)
        .collect()
}

/// The score of design `d` from the checks `runs` with `analyses` point
/// analyses run. It reads the required window's speeds and, only when all
/// are stable, the speeds outward from it up to the first unstable one
/// each side ([`super::checks`] runs exactly those).
pub(super) fn score_outcomes(
    r: &RobustSpec,
    limit: Option<f64>,
    d: &RobustDesign,
    plan: &RobustPlan,
    runs: &Outcomes,
    analyses: usize,
) -> RobustScore {
    let (grid, scen, jobs) = (&plan.grid, &plan.scenarios, &plan.jobs);
    let pairs: Vec<(usize, usize)> = (0..scen.len())
        .flat_map(|s| (0..jobs.len()).map(move |j| (s, j)))
        .collect();
    let stable = |i: usize| stable_at(r, limit, plan, runs, i);
    let failure = |i: usize| failure_at(limit, plan, runs, i);
    let (rlo, rhi) = r.required_rpm;
    let inside = inside_indices(r, grid);
    let checks = inside.len() * pairs.len();
    let failing = inside
        .iter()
        .map(|&i| {
            (0..runs.runs())
                .filter(|&k| !good(runs.at(k, i), limit))
                .count()
        })
        .sum::<usize>();
    let feasible = inside.iter().all(|&i| stable(i));
    let worst = |idx: &[usize]| {
        idx.iter()
            .flat_map(|&i| (0..runs.runs()).map(move |k| dynamic_factor(runs.at(k, i))))
            .fold(0.0, f64::max)
    };
    let (window, span, nearest) = if feasible && !inside.is_empty() {
        let (mut a, mut b) = (inside[0], *inside.last().expect("non-empty"));
        while a > 0 && stable(a - 1) {
            a -= 1;
        }
        while b + 1 < grid.len() && stable(b + 1) {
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
    let partial_window = if feasible || inside.is_empty() || !stable(inside[0]) {
        None
    } else {
        let a = inside[0];
        let mut b = a;
        while b + 1 < grid.len() && stable(b + 1) {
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

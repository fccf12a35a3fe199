//! The robust design search: evaluating a design over its plan, the search
//! box and objective on the unit box ([`RobustObjective`]), the search
//! itself, and the band margins of a design.

use super::checks::Checks;
use super::score::{inside_indices, score_outcomes, stable_at};
use super::{
    band_points, search_worst, Distribution, RobustDesign, RobustPlan, RobustScore, RobustSpec,
    Scenario, Starts,
};
use crate::optimise::search::{Checkpoint, Objective, SearchError, SearchResult, SearchSettings};
use crate::optimise::DesignVar;
use crate::study::Case;
use serde::{Deserialize, Serialize};

/// Evaluates a robust design (module docs). `factor` multiplies the speeds,
/// the uncertain samples (re-verification: 2); `starts` may be doubled too.
/// Only the checks the score reads are run ([`super::checks`]).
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
    evaluate_plan(case, vars, r, limit, d, &plan)
}

/// The score of `d` on `plan`: the required window's speeds first; when
/// all are stable, outward one grid step a side at a time until a side
/// meets an unstable speed or the grid's end.
fn evaluate_plan(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    limit: Option<f64>,
    d: &RobustDesign,
    plan: &RobustPlan,
) -> RobustScore {
    let mut checks = Checks::new(case, vars, r, plan);
    let inside = inside_indices(r, &plan.grid);
    checks.ensure(&inside);
    let stable = |c: &Checks<'_>, i: usize| stable_at(r, limit, plan, c.outcomes(), i);
    if let (Some(&lo), Some(&hi)) = (inside.first(), inside.last()) {
        if inside.iter().all(|&i| stable(&checks, i)) {
            let n = plan.grid.len();
            let (mut a, mut b) = (lo, hi);
            let (mut down, mut up) = (a > 0, b + 1 < n);
            while down || up {
                let next: Vec<usize> = [down.then(|| a - 1), up.then(|| b + 1)]
                    .into_iter()
                    .flatten()
                    .collect();
                checks.ensure(&next);
                if down {
                    down = stable(&checks, a - 1);
                    if down {
                        a -= 1;
                        down = a > 0;
                    }
                }
                if up {
                    up = stable(&checks, b + 1);
                    if up {
                        b += 1;
                        up = b + 1 < n;
                    }
                }
            }
        }
    }
    score_outcomes(r, limit, d, plan, checks.outcomes(), checks.analyses())
}

/// The failure measure of one scenario: its share of failing checks in
/// the required window, then its worst dynamic factor (larger is worse).
fn failure_measure(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    limit: Option<f64>,
    d: &RobustDesign,
    plan: &RobustPlan,
    scenario: Scenario,
) -> RobustScore {
    let one = RobustPlan {
        scenarios: vec![scenario],
        ..plan.clone()
    };
    evaluate_plan(case, vars, r, limit, d, &one)
}

fn measure_of(s: &RobustScore) -> (f64, f64) {
    (s.violation, s.worst_dynamic_factor)
}

/// The worst case of a design searched for, not only sampled (issue 24).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorstCaseSearch {
    /// The worst values found: each band variable's value, then each
    /// uncertain parameter's, as `(key, value)`.
    pub values: Vec<(String, f64)>,
    /// Share of failing checks (scenario = these values, every start and
    /// speed in the required window) there.
    pub violation: f64,
    /// Worst dynamic factor there (over the stable window, or the
    /// required one when it fails).
    pub worst_dynamic_factor: f64,
    /// Whether the required window is stable there.
    pub holds: bool,
    /// The same for the worst sampled scenario the search started from.
    pub sampled_violation: f64,
    /// See `sampled_violation`.
    pub sampled_dynamic_factor: f64,
    /// Scenario runs the search took.
    pub evaluations: usize,
}

/// Searches the worst case of design `d` (the plan of `factor`, `starts`):
/// from its worst sampled scenario, a bounded golden-section search
/// ([`search_worst`]) over each band's values and each uncertain range
/// (listed values stay as sampled), maximising the failure measure (the
/// share of failing checks in the required window, then the worst dynamic
/// factor).
pub fn search_worst_case(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    limit: Option<f64>,
    d: &RobustDesign,
    factor: usize,
    starts: &Starts,
) -> WorstCaseSearch {
    let plan = RobustPlan::new(vars, r, d, factor, starts);
    let measures: Vec<(f64, f64)> = plan
        .scenarios
        .iter()
        .map(|s| measure_of(&failure_measure(case, vars, r, limit, d, &plan, s.clone())))
        .collect();
    let worst = (0..measures.len())
        .max_by(|&a, &b| {
            measures[a]
                .partial_cmp(&measures[b])
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(b.cmp(&a))
        })
        .unwrap_or(0);
    let start_scenario = plan.scenarios[worst].clone();
    let nv = vars.len();
    let mut bounds: Vec<(f64, f64)> = vars
        .iter()
        .zip(d.centres.iter().zip(&d.widths))
        .map(|(v, (&c, &w))| match v.band {
            Some(_) if w > 0.0 => (c - 0.5 * w, c + 0.5 * w),
            _ => (c, c),
        })
        .collect();
    bounds.extend(
        r.uncertain
            .iter()
            .zip(&start_scenario.uncertain)
            .map(|(u, &x)| match u.distribution {
                Distribution::Values(_) => (x, x),
                _ => u.distribution.range(),
            }),
    );
    let start: Vec<f64> = start_scenario
        .values
        .iter()
        .chain(&start_scenario.uncertain)
        .copied()
        .collect();
    let found = search_worst(
        |x| {
            let sc = Scenario {
                values: x[..nv].to_vec(),
                uncertain: x[nv..].to_vec(),
            };
            measure_of(&failure_measure(case, vars, r, limit, d, &plan, sc))
        },
        &start,
        &bounds,
        1,
    );
    let at = Scenario {
        values: found.at[..nv].to_vec(),
        uncertain: found.at[nv..].to_vec(),
    };
    let holds = failure_measure(case, vars, r, limit, d, &plan, at).feasible;
    let names = vars
        .iter()
        .map(|v| v.key().to_string())
        .chain(r.uncertain.iter().map(|u| u.knob.name().to_string()));
    WorstCaseSearch {
        values: names.zip(found.at.iter().copied()).collect(),
        violation: found.measure.0,
        worst_dynamic_factor: found.measure.1,
        holds,
        sampled_violation: measures[worst].0,
        sampled_dynamic_factor: measures[worst].1,
        evaluations: measures.len() + found.evaluations + 1,
    }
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
        centres[i] = vars[i].at(u[k]);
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

/// The fewest generations the robust search's swarm runs (issue 37): a
/// swarm of `particles` that the budget lets move once is a random sample,
/// not a search, so the swarm is shrunk until its share of the budget
/// buys this many generations.
pub const MIN_GENERATIONS: usize = 4;

/// The settings the robust search runs with: the study's, the swarm
/// shrunk (never below `dim + 1` particles) so that its share of the
/// budget gives at least [`MIN_GENERATIONS`] generations.
pub fn robust_settings(s: &SearchSettings, dim: usize) -> SearchSettings {
    let global = (s.budget as f64 * s.global_fraction).floor() as usize;
    let fit = (global / MIN_GENERATIONS).max(dim + 1).max(2);
    SearchSettings {
        particles: s.particles.min(fit),
        ..*s
    }
}

/// How the robust search stops, with its numbers (robust.json's
/// `stopping`): the swarm's particles and generations within its share of
/// the budget, then the Nelder–Mead polish until its simplex's costs agree
/// (spread below 1e-6: converged) or the budget is spent (not converged).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Stopping {
    /// Designs per swarm generation.
    pub particles: usize,
    /// Swarm generations run (the first included).
    pub generations: u64,
    /// Distinct design evaluations allowed in all.
    pub budget: usize,
    /// Whether the polish ended on its own convergence test rather than
    /// at the budget.
    pub converged: bool,
}

impl Stopping {
    /// The rule and how this search met it, in words.
    pub fn text(&self) -> String {
        if self.particles == 0 {
            return "its stopping rule was not recorded".into();
        }
        format!(
            "a particle swarm of {} designs for {} generations, then Nelder-Mead until its simplex's costs agree to 1e-6 or {} designs in all are spent: {}",
            self.particles,
            self.generations,
            self.budget,
            if self.converged {
                "converged"
            } else {
                "stopped at the budget, not converged"
            }
        )
    }
}

/// Runs the robust search with [`robust_settings`]; the result's
/// [`Stopping`] says how it ended.
pub fn search_robust(
    o: &RobustObjective<'_>,
    settings: &SearchSettings,
    tick: &(dyn Fn() + Sync),
    checkpoint: Option<&Checkpoint<'_, RobustScore>>,
) -> Result<(SearchResult<RobustScore>, Stopping), SearchError> {
    let s = robust_settings(settings, o.dim());
    let r = crate::optimise::search::search_with(o, &s, tick, checkpoint)?;
    let t = &r.termination;
    let stopping = Stopping {
        particles: s.particles,
        generations: t.global.as_ref().map_or(0, |g| g.iterations + 1),
        budget: s.budget,
        // A box of no dimension is one design: nothing left to search.
        converged: o.dim() == 0
            || t.local
                .as_ref()
                .is_some_and(|l| l.status == crate::optimise::search::StopReason::SolverConverged),
    };
    Ok((r, stopping))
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

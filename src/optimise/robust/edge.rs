//! Where a design's stable speed window ends, located, and which input
//! moves that end (issue 37).
//!
//! The robust score knows its window to a grid step (the re-verification
//! grid of a seed study is 330 rpm wide); a design answer needs the edge
//! itself. [`locate_edge`] bisects between the last speed that holds in
//! every scenario and from every start and the first that fails, each
//! midpoint judged by the same rule as a grid speed of the score (every
//! scenario, every start, [`RobustSpec::max_bad_basin`]). The grid is the
//! base grid with every bisection speed inserted, so a neighbour start at a
//! midpoint begins from the attractors of the tightest bracket's ends and a
//! run-up/run-down path runs the whole refined path: a midpoint is judged
//! as a grid speed there would be.
//!
//! [`levers`] asks of every design variable and every uncertain input
//! whether it moves the failure: the failure speed of the failing scenario
//! with that one value set to the low end, the middle and the high end of
//! its range (a design variable: its search box; an uncertain input: its
//! range), each located the same way. A failure speed that does not change
//! across a lever's range is the computed statement "this lever does not
//! control the failure".

use super::checks::Checks;
use super::plan::{start_jobs, with_speeds};
use super::scenario_case;
use super::score::{failure_at, stable_at};
use super::{speed_grid, RobustFailure, RobustPlan, RobustSpec, Scenario, Starts};
use crate::optimise::DesignVar;
use crate::study::{Case, Knob};
use serde::{Deserialize, Serialize};

/// Which end of a stable window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Side {
    /// The low-speed end: failures below it.
    Lower,
    /// The high-speed end: failures above it.
    Upper,
}

/// Default tolerance of a located edge, rpm: the bracket (last speed
/// holding, first failing) is closed to at most this.
pub const EDGE_TOLERANCE_RPM: f64 = 10.0;

/// One end of a stable speed window, located by bisection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocatedEdge {
    /// Which end.
    pub side: Side,
    /// The speed nearest the failure that holds in every scenario and
    /// from every start, rpm: the certified end.
    pub stable_rpm: f64,
    /// The speed nearest `stable_rpm` found failing, rpm.
    pub failing_rpm: f64,
    /// The tolerance asked for, rpm (`|failing - stable|` is at most it).
    pub tolerance_rpm: f64,
    /// The first failing check at `failing_rpm` (scenario, start, motion).
    pub failure: Option<RobustFailure>,
    /// Share of the checks (scenario x start) failing at `failing_rpm`:
    /// the sampled basin share of the failing motion over the cases.
    pub failing_share: f64,
    /// Share of the starts failing at `failing_rpm` in the case of
    /// `failure`: below one the failing motion coexists with a good one in
    /// that case (a basin share), at one it is that case's only motion.
    #[serde(default)]
    pub share_in_case: f64,
    /// Bisection steps taken.
    pub steps: usize,
    /// Point analyses run.
    pub analyses: usize,
    /// Where the failing orbit exists (an upper edge whose failure is
    /// periodic): continued down in speed from the failing check, the fold
    /// at which it is born ([`super::origin`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<super::origin::OrbitOrigin>,
    /// The failing case's basins at `failing_rpm` (an upper edge with a
    /// failing check): how much of the start box ends on a bad attractor,
    /// from a basin study of its own ([`crate::sweep::basins`]) rather than
    /// from the checks' few starts (issue 37: a mechanism rests on the
    /// attractor's existence and basin share).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub basin: Option<EdgeBasin>,
}

/// The basin study at a located edge's failing speed, in the failing case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EdgeBasin {
    /// Starts run: the equilibrium, the kicks, the seeded random states
    /// of the box and both neighbouring speeds' continuations.
    pub starts: usize,
    /// Seeded random starts among them (in +-`box_b` b of X and +-`box_b`
    /// b Omega of X' around the equilibrium).
    pub random_starts: usize,
    /// Half width of the start box, units of b.
    pub box_b: f64,
    /// Attractors found.
    pub attractors: usize,
    /// Share of the starts on a bad attractor (not periodic, or over the
    /// load limit or the rating), 0..1.
    pub bad_share: f64,
}

/// The basins of `case` at `rpm` with the default basin study (None
/// without a speed scale).
fn edge_basin(case: &Case, rpm: f64, limit: Option<f64>) -> Option<EdgeBasin> {
    let per = case.rpm_per_omega()?;
    let c = crate::study::Knob::Omega.apply(case, rpm / per).ok()?;
    let spec = crate::sweep::basins::BasinSpec::default();
    let b = crate::sweep::basins::point_basins(&c, &spec);
    Some(EdgeBasin {
        starts: b.starts.len(),
        random_starts: spec.random_starts,
        box_b: spec.box_displacement,
        attractors: b.attractors.len(),
        bad_share: b.bad_fraction(limit),
    })
}

/// The judgement of one speed: whether it holds, its first failing check
/// and the share of failing checks, and the analyses it ran.
struct Judged {
    holds: bool,
    failure: Option<RobustFailure>,
    share: f64,
    /// The failing share of the starts in the first failing check's case.
    share_in_case: f64,
    /// The first failing check's scenario index and point, when it ran.
    failing_point: Option<(usize, crate::sweep::SweepPoint)>,
    analyses: usize,
}

/// Judges speed `rpm` for `scenarios` from `starts`, on the grid `base`
/// with `rpm` inserted.
#[allow(clippy::too_many_arguments)]
fn judge(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    limit: Option<f64>,
    scenarios: &[Scenario],
    starts: &Starts,
    base: &[f64],
    rpm: f64,
) -> Judged {
    let grid = with_speeds(base.to_vec(), &[rpm]);
    let i = grid
        .iter()
        .position(|g| (g - rpm).abs() <= 1e-9 * rpm.abs())
        .expect("the speed judged is on its grid");
    let plan = RobustPlan {
        grid,
        scenarios: scenarios.to_vec(),
        jobs: start_jobs(starts),
        continuation: starts.continuation,
    };
    let mut checks = Checks::new(case, vars, r, &plan);
    checks.ensure(&[i]);
    let runs = checks.outcomes();
    let bad = |k: usize| !super::score::good(runs.at(k, i), limit);
    let failing = (0..runs.runs()).filter(|&k| bad(k)).count();
    // The first failing check's case: its starts are runs s*m .. s*m+m.
    let m = plan.jobs.len().max(1);
    let first = (0..runs.runs()).find(|&k| bad(k));
    let share_in_case = first.map_or(0.0, |k| {
        let s = k / m;
        (s * m..s * m + m).filter(|&j| bad(j)).count() as f64 / m as f64
    });
    let failing_point = first.and_then(|k| runs.at(k, i).as_ref().ok().map(|p| (k / m, p.clone())));
    Judged {
        holds: stable_at(r, limit, &plan, runs, i),
        failure: failure_at(limit, &plan, runs, i),
        share: failing as f64 / runs.runs().max(1) as f64,
        share_in_case,
        failing_point,
        analyses: checks.analyses(),
    }
}

/// Locates the edge between `stable_rpm` (holds for every scenario and
/// start) and `failing_rpm` (fails) to `tolerance_rpm` by bisection, on the
/// grid `base` (the evaluation's own speeds) refined by every midpoint.
/// `failure`: the failing check already known at `failing_rpm`, if any.
#[allow(clippy::too_many_arguments)]
pub fn locate_edge(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    limit: Option<f64>,
    scenarios: &[Scenario],
    starts: &Starts,
    base: &[f64],
    (stable_rpm, failing_rpm): (f64, f64),
    failure: Option<RobustFailure>,
    tolerance_rpm: f64,
) -> LocatedEdge {
    let side = if failing_rpm > stable_rpm {
        Side::Upper
    } else {
        Side::Lower
    };
    let (mut a, mut b) = (stable_rpm, failing_rpm);
    let mut grid = base.to_vec();
    let mut edge = LocatedEdge {
        side,
        stable_rpm,
        failing_rpm,
        tolerance_rpm,
        failure,
        failing_share: 0.0,
        share_in_case: 0.0,
        steps: 0,
        analyses: 0,
        origin: None,
        basin: None,
    };
    // The failing end's own share (and failure, when not given).
    let at_b = judge(case, vars, r, limit, scenarios, starts, &grid, b);
    edge.analyses += at_b.analyses;
    edge.failing_share = at_b.share;
    edge.share_in_case = at_b.share_in_case;
    let mut failing_point = at_b.failing_point;
    if edge.failure.is_none() {
        edge.failure = at_b.failure;
    }
    while (b - a).abs() > tolerance_rpm {
        let m = 0.5 * (a + b);
        let j = judge(case, vars, r, limit, scenarios, starts, &grid, m);
        grid.push(m);
        edge.steps += 1;
        edge.analyses += j.analyses;
        if j.holds {
            a = m;
        } else {
            b = m;
            edge.failure = j.failure;
            edge.failing_share = j.share;
            edge.share_in_case = j.share_in_case;
            failing_point = j.failing_point;
        }
    }
    edge.stable_rpm = a;
    edge.failing_rpm = b;
    // The failing orbit followed down to the lowest speed the checks ran.
    let lowest = base.iter().copied().fold(f64::INFINITY, f64::min);
    if side == Side::Upper && lowest < b {
        let failing_case = failing_point
            .as_ref()
            .and_then(|(s, _)| super::scenario_case(case, vars, r, scenarios.get(*s)?).ok());
        edge.origin = failing_point
            .as_ref()
            .and_then(|(_, p)| super::origin::orbit_origin(failing_case.as_ref()?, p, b, lowest));
        edge.basin = failing_case.and_then(|c| edge_basin(&c, b, limit));
    }
    edge
}

/// What one lever does to the failure speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LeverEffect {
    /// The study key.
    pub key: String,
    /// `design` (a variable of the search) or `uncertain` (an input
    /// property, never a recommendation).
    pub role: String,
    /// The values tried (the key's unit), increasing.
    pub values: Vec<f64>,
    /// The located failure speed at each value, rpm (the first failing
    /// speed of the bracket): None where the scenario holds to the end of
    /// the scanned range.
    pub failure_rpm: Vec<Option<f64>>,
    /// Whether the scenario fails already at the required window's lower
    /// end at that value (its failure then lies below the window).
    pub fails_at_window_start: Vec<bool>,
}

impl LeverEffect {
    /// Largest change of the failure speed over the lever's values, rpm
    /// (a value holding to the scan end counts as the scan end `scan_hi`).
    pub fn span_rpm(&self, scan_hi: f64) -> f64 {
        let v: Vec<f64> = self
            .failure_rpm
            .iter()
            .map(|f| f.unwrap_or(scan_hi))
            .collect();
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        if v.is_empty() {
            0.0
        } else {
            hi - lo
        }
    }
}

/// The failure speed above `from` (rpm) of one scenario: the first grid
/// speed of `grid` above `from` that fails, bisected against the last that
/// holds; None when it holds to the grid's end. `from` itself failing is
/// `Some(from)` with the flag.
#[allow(clippy::too_many_arguments)]
fn failure_speed(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    limit: Option<f64>,
    scenario: &Scenario,
    starts: &Starts,
    grid: &[f64],
    from: f64,
    tolerance_rpm: f64,
) -> (Option<f64>, bool) {
    let one = std::slice::from_ref(scenario);
    if !judge(case, vars, r, limit, one, starts, grid, from).holds {
        return (Some(from), true);
    }
    let mut last = from;
    for &g in grid.iter().filter(|&&g| g > from + 1e-9) {
        let j = judge(case, vars, r, limit, one, starts, grid, g);
        if !j.holds {
            let e = locate_edge(
                case,
                vars,
                r,
                limit,
                one,
                starts,
                grid,
                (last, g),
                j.failure,
                tolerance_rpm,
            );
            return (Some(e.failing_rpm), false);
        }
        last = g;
    }
    (None, false)
}

/// The values a lever is tried at: the ends and the middle of `(lo, hi)`
/// and the failing case's own value `own`, increasing, each once.
fn lever_values(lo: f64, hi: f64, own: f64) -> Vec<f64> {
    let mut v = vec![lo, 0.5 * (lo + hi), hi, own];
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs().max(1e-12));
    v
}

/// What each design variable and each uncertain input does to the failure
/// speed of `scenario` (module docs): its failure speed above the required
/// window's lower end at the ends and the middle of the lever's range and
/// at the scenario's own value, the other values as in `scenario`, on the
/// grid of `factor` times the scan speeds with `speeds` added (the located
/// edge's bracket: at the scenario's own values the failure is then found
/// where the edge found it, the same starts judged at the same speeds).
#[allow(clippy::too_many_arguments)]
pub fn levers(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    limit: Option<f64>,
    scenario: &Scenario,
    starts: &Starts,
    factor: usize,
    speeds: &[f64],
    tolerance_rpm: f64,
) -> Vec<LeverEffect> {
    let grid = with_speeds(speed_grid(r, factor), speeds);
    let from = r.required_rpm.0;
    let failure_in = |case: &Case, s: &Scenario| {
        failure_speed(case, vars, r, limit, s, starts, &grid, from, tolerance_rpm)
    };
    let run = |values: &[f64], set: &dyn Fn(&mut Scenario, f64)| {
        let mut failure_rpm = vec![];
        let mut fails = vec![];
        for &x in values {
            let mut s = scenario.clone();
            set(&mut s, x);
            let (f, at_start) = failure_in(case, &s);
            failure_rpm.push(f);
            fails.push(at_start);
        }
        (failure_rpm, fails)
    };
    let mut out = vec![];
    for (k, v) in vars.iter().enumerate() {
        let values = lever_values(v.min, v.max, scenario.values[k]);
        let (failure_rpm, fails_at_window_start) = run(&values, &|s, x| s.values[k] = x);
        out.push(LeverEffect {
            key: v.key().to_string(),
            role: "design".into(),
            values,
            failure_rpm,
            fails_at_window_start,
        });
    }
    for (k, u) in r.uncertain.iter().enumerate() {
        let (lo, hi) = u.distribution.range();
        let values = lever_values(lo, hi, scenario.uncertain[k]);
        let (failure_rpm, fails_at_window_start) = run(&values, &|s, x| s.uncertain[k] = x);
        out.push(LeverEffect {
            key: u.knob.name().to_string(),
            role: "uncertain".into(),
            values,
            failure_rpm,
            fails_at_window_start,
        });
    }
    // The inputs the study neither searches nor declares uncertain, probed
    // at ±PROBE_SHARE of the failing case's value: does a stiffer mesh, a
    // smaller transmission error or a lighter load move the failure?
    let declared = |k: &str| {
        vars.iter().any(|v| v.key() == k) || r.uncertain.iter().any(|u| u.knob.name() == k)
    };
    for key in PROBE_KEYS.iter().filter(|k| !declared(k)) {
        let Some((knob, own)) = Knob::resolve(key, case)
            .ok()
            .and_then(|kn| Some((kn, kn.get(&scenario_case(case, vars, r, scenario).ok()?)?)))
        else {
            continue;
        };
        if own == 0.0 {
            continue;
        }
        let mut values = vec![];
        let mut failure_rpm = vec![];
        let mut fails_at_window_start = vec![];
        for x in [1.0 - PROBE_SHARE, 1.0, 1.0 + PROBE_SHARE].map(|f| f * own) {
            // The base case with the input set; the scenario's values go
            // on top of it as for every other check. A value outside the
            // key's range is not tried (never read as "holds").
            let Ok(c) = knob.apply(case, x) else {
                continue;
            };
            let (f, at_start) = failure_in(&c, scenario);
            values.push(x);
            failure_rpm.push(f);
            fails_at_window_start.push(at_start);
        }
        if values.len() < 2 {
            continue;
        }
        out.push(LeverEffect {
            key: knob.name().to_string(),
            role: "probe".into(),
            values,
            failure_rpm,
            fails_at_window_start,
        });
    }
    out
}

/// Study inputs probed as levers when the study does not declare them
/// (issue 37: stiffness, transmission-error amplitude, load); a key the
/// case's model does not have is skipped.
pub const PROBE_KEYS: [&str; 3] = [
    "mesh.stiffness_n_per_m",
    "transmission_error.amplitude_um",
    "load.pinion_torque_nm",
];

/// The probed inputs are tried at their value times 1 ∓ this.
pub const PROBE_SHARE: f64 = 0.2;

/// The located ends of the stable window of evaluation `score` (its plan
/// of `factor` and `starts`): each end that meets a failing grid speed
/// (the window's, or when the required window fails, the partial window's
/// upper end), bisected to `tolerance_rpm`. An end at the scanned range's
/// end is no edge.
#[allow(clippy::too_many_arguments)]
pub fn window_edges(
    case: &Case,
    vars: &[DesignVar],
    r: &RobustSpec,
    limit: Option<f64>,
    score: &super::RobustScore,
    factor: usize,
    starts: &Starts,
    tolerance_rpm: f64,
) -> Vec<LocatedEdge> {
    let grid = speed_grid(r, factor);
    let scenarios = super::design_scenarios(vars, r, &score.design, factor);
    let below = |x: f64| grid.iter().rev().copied().find(|&g| g < x - 1e-9);
    let above = |x: f64| grid.iter().copied().find(|&g| g > x + 1e-9);
    let known = |rpm: f64| {
        score
            .nearest_instability
            .iter()
            .chain(&score.first_failure)
            .find(|f| (f.rpm - rpm).abs() <= 1e-9 * rpm)
            .cloned()
    };
    let mut brackets = vec![];
    if let Some((a, b)) = score.window {
        brackets.extend(below(a).map(|f| (a, f)));
        brackets.extend(above(b).map(|f| (b, f)));
    } else if let Some((_, b)) = score.partial_window {
        brackets.extend(above(b).map(|f| (b, f)));
    }
    brackets
        .into_iter()
        .map(|(s, f)| {
            locate_edge(
                case,
                vars,
                r,
                limit,
                &scenarios,
                starts,
                &grid,
                (s, f),
                known(f),
                tolerance_rpm,
            )
        })
        .collect()
}

//! The robust design search: evaluating a design over its plan, the search
//! box and objective on the unit box ([`RobustObjective`]), the search
//! itself, and the band margins of a design.

use super::{
    band_points, run_scenario, score_runs, RobustDesign, RobustPlan, RobustScore, RobustSpec,
    Starts,
};
use crate::optimise::search::{Checkpoint, Objective, SearchError, SearchResult, SearchSettings};
use crate::optimise::DesignVar;
use crate::study::Case;
use crate::sweep::PointOutcome;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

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

/// Runs the robust search.
pub fn search_robust(
    o: &RobustObjective<'_>,
    settings: &SearchSettings,
    tick: &(dyn Fn() + Sync),
    checkpoint: Option<&Checkpoint<'_, RobustScore>>,
) -> Result<SearchResult<RobustScore>, SearchError> {
    crate::optimise::search::search_with(o, settings, tick, checkpoint)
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

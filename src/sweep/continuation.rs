//! The gear pair as a [`Family`] over any [`Knob`] (speed, damping,
//! backlash, any numeric key), and the gear continuation study: branches
//! of periodic orbits from settled starts, period-doubling cascades followed
//! to a set depth, bifurcations in study units with Omega and rpm.

use crate::analysis::{plan, ImpactRegime};
use crate::continuation::{
    continue_branch, switch_to_doubled, Bifurcation, BifurcationKind, Branch, ContinuationSettings,
    Family,
};
use crate::model::{GearState, GearSystem};
use crate::shooting::StrobeMap;
use crate::study::{Case, Knob};
use serde::{Deserialize, Serialize};

/// The gear pair of a case with one knob turned.
pub struct GearFamily<'c> {
    /// The base case.
    pub case: &'c Case,
    /// The continuation parameter.
    pub knob: Knob,
}

impl GearFamily<'_> {
    /// The case at parameter value `p`.
    pub fn case_at(&self, p: f64) -> Result<Case, String> {
        self.knob.apply(self.case, p)
    }

    fn omega_at(&self, p: f64) -> f64 {
        match self.knob {
            Knob::Omega => p,
            _ => self.case_at(p).map_or(self.case.omega, |c| c.omega),
        }
    }
}

impl Family<10> for GearFamily<'_> {
    type System = GearSystem;
    fn system(&self, p: f64) -> Result<GearSystem, String> {
        let c = self.case_at(p)?;
        Ok(GearSystem::new(&c.groups, c.omega))
    }
    fn period(&self, p: f64) -> f64 {
        2.0 * std::f64::consts::PI / self.omega_at(p)
    }
    fn steps(&self, p: f64) -> usize {
        let omega = self.omega_at(p);
        match self.case_at(p) {
            Ok(c) => {
                let sys = GearSystem::new(&c.groups, omega);
                plan(&sys.modes(), omega, &c.solver).steps_per_period
            }
            Err(_) => self.case.solver.min_steps_per_period.max(64),
        }
    }
}

/// What a gear continuation does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContinuationSpec {
    /// The parameter (a knob name).
    pub param: String,
    /// Range start (study units).
    pub from: f64,
    /// Range end.
    pub to: f64,
    /// Parameter values at which a branch is started from the settled
    /// motion (the range start when empty).
    pub starts: Vec<f64>,
    /// Period n of the orbits started.
    pub period: usize,
    /// Most points per branch.
    pub max_steps: usize,
    /// Period doublings followed: 0 none, 1 the doubled branch, 2 also its
    /// doubling, ...
    pub doubling_depth: usize,
    /// Mesh periods run from the static equilibrium before shooting a start.
    pub settle_periods: usize,
}

/// One branch of the gear study, with its id and parent.
#[derive(Debug, Clone)]
pub struct GearBranch {
    /// Id (0, 1, ...).
    pub id: usize,
    /// The branch it was switched from (period doubling), if any.
    pub parent: Option<usize>,
    /// The continued branch.
    pub branch: Branch<10>,
}

/// The impact regime of an orbit from its switching-function extrema
/// (`Delta - 1`, `Delta + 1`).
pub fn regime(extrema: &[[f64; 2]]) -> ImpactRegime {
    match extrema {
        [s0, s1, ..] if s1[0] <= 0.0 && s0[0] <= 0.0 => ImpactRegime::DoubleSided,
        [s0, ..] if s0[0] <= 0.0 => ImpactRegime::SingleSided,
        _ => ImpactRegime::NoImpact,
    }
}

/// Whether `p, x` lies on a branch already found (within the branch's
/// resolution).
fn on_branch(branches: &[GearBranch], p: f64, x: &GearState, n: usize) -> bool {
    branches.iter().any(|b| {
        b.branch.period == n
            && b.branch.points.windows(2).any(|w| {
                let (a, c) = (&w[0], &w[1]);
                let inside = (p - a.p) * (p - c.p) <= 0.0;
                inside && {
                    let t = if (c.p - a.p).abs() > 0.0 {
                        (p - a.p) / (c.p - a.p)
                    } else {
                        0.0
                    };
                    let xi = a.x + (c.x - a.x) * t;
                    (xi - x).amax() <= 1e-3 * (1.0 + x.amax()) + (c.x - a.x).amax()
                }
            })
    })
}

/// The settled state at `p`: `settle` mesh periods from the static
/// equilibrium.
fn settled(family: &GearFamily<'_>, p: f64, settle: usize) -> Result<GearState, String> {
    let sys = family.system(p)?;
    let mut m =
        StrobeMap::new(&sys, 0.0, family.period(p), family.steps(p)).map_err(|e| e.to_string())?;
    m.map(&sys.static_equilibrium(), settle)
        .map_err(|e| e.to_string())
}

/// Runs the gear continuation: from every start, both ways; then every
/// period doubling met (to `doubling_depth`). Starts that fail (no orbit
/// of the period: the motion there is not period-n) are reported, not
/// fatal; the study fails only when no branch is found.
pub fn continue_gear(
    case: &Case,
    knob: &Knob,
    spec: &ContinuationSpec,
    tick: &(dyn Fn() + Sync),
) -> (Vec<GearBranch>, Vec<String>) {
    let family = GearFamily { case, knob: *knob };
    let mut settings = ContinuationSettings::for_range(spec.from, spec.to);
    settings.max_steps = spec.max_steps;
    settings.tolerance = case.solver.shooting_tolerance.max(1e-11);
    let starts = if spec.starts.is_empty() {
        vec![spec.from]
    } else {
        spec.starts.clone()
    };
    let mut branches: Vec<GearBranch> = vec![];
    let mut notes = vec![];
    for &p0 in &starts {
        let x0 = match settled(&family, p0, spec.settle_periods) {
            Ok(x) => x,
            Err(e) => {
                notes.push(format!("start {} = {p0}: {e}", knob.name()));
                continue;
            }
        };
        for dir in [1.0, -1.0] {
            match continue_branch(&family, &x0, p0, spec.period, dir, &settings) {
                Ok(b) => {
                    let first = &b.points[0];
                    if dir < 0.0 || !on_branch(&branches, first.p, &first.x, b.period) {
                        if b.points.len() > 1 {
                            let id = branches.len();
                            branches.push(GearBranch {
                                id,
                                parent: None,
                                branch: b,
                            });
                        }
                    } else {
                        // Started on a known branch: nothing new either way.
                        break;
                    }
                }
                Err(e) => {
                    notes.push(format!("start {} = {p0}: {e}", knob.name()));
                    break;
                }
            }
            tick();
        }
    }
    // Period doublings, breadth first, to the set depth.
    let mut frontier: Vec<usize> = (0..branches.len()).collect();
    for _ in 0..spec.doubling_depth {
        let mut next = vec![];
        for id in frontier {
            let pds: Vec<Bifurcation<10>> = branches[id]
                .branch
                .bifurcations
                .iter()
                .filter(|b| b.kind == BifurcationKind::PeriodDoubling)
                .cloned()
                .collect();
            let n = branches[id].branch.period;
            for pd in pds {
                if on_branch(&branches, pd.p, &pd.x, 2 * n) {
                    continue;
                }
                match switch_to_doubled(&family, &pd, n, 0.05, &settings) {
                    Ok(b) if b.points.len() > 1 => {
                        let nid = branches.len();
                        branches.push(GearBranch {
                            id: nid,
                            parent: Some(id),
                            branch: b,
                        });
                        next.push(nid);
                    }
                    Ok(_) => {}
                    Err(e) => notes.push(format!(
                        "period doubling at {} = {:.8}: {e}",
                        knob.name(),
                        pd.p
                    )),
                }
                tick();
            }
        }
        frontier = next;
    }
    (branches, notes)
}

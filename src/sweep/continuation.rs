//! The continuation study of a case's model along any [`Knob`] (speed,
//! damping, backlash, any numeric key): branches of periodic orbits from
//! settled starts, period-doubling cascades followed to a set depth,
//! bifurcations in study units with Omega and rpm. Written once over the
//! erased [`DynFamily`] of the model seam: every model runs the same study.

use super::PointFailure;
use crate::analysis::ImpactRegime;
use crate::continuation::{
    BifurcationKind, BranchEnd, ContinuationSettings, ModelBifurcation, ModelBranch,
};
use crate::study::case_model::{family, system, DynFamily};
use crate::study::{Case, ErrorKind, Knob, Study, StudyError};
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

pub use crate::study::case_model::{CaseFamily, GearFamily};

/// What a gear continuation does (`[continuation]`, validated).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContinuationSpec {
    /// The parameter.
    pub param: Knob,
    /// Range start (study units of the parameter).
    pub from: f64,
    /// Range end.
    pub to: f64,
    /// Parameter values at which a branch is started from the settled
    /// motion (the range start when empty).
    pub starts: Vec<f64>,
    /// Period n of the orbits started (mesh periods).
    pub period: usize,
    /// Most points per branch.
    pub max_steps: usize,
    /// Period doublings followed: 0 none, 1 the doubled branch, 2 also its
    /// doubling, ...
    pub doubling_depth: usize,
    /// Mesh periods run from the static equilibrium before shooting a start.
    pub settle_periods: usize,
}

/// `[continuation]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawContinuation {
    param: Option<String>,
    from: Option<f64>,
    to: Option<f64>,
    starts: Option<Vec<f64>>,
    period: Option<i64>,
    max_steps: Option<i64>,
    doubling_depth: Option<i64>,
    settle_periods: Option<i64>,
}

/// Accepted ranges of the whole-number keys: (key, default, min, max).
const WHOLE: [(&str, usize, usize, usize); 4] = [
    ("continuation.period", 1, 1, 16),
    ("continuation.max_steps", 2000, 10, 100_000),
    ("continuation.doubling_depth", 1, 0, 4),
    ("continuation.settle_periods", 400, 1, 1_000_000),
];

impl ContinuationSpec {
    /// The study's `[continuation]` section, validated (None without one).
    pub fn from_study(study: &Study) -> Result<Option<ContinuationSpec>, StudyError> {
        let Some(r) = study.section::<RawContinuation>("continuation")? else {
            return Ok(None);
        };
        let err = |key: &str, m: String| study.error(key, ErrorKind::Invalid(m));
        let name = r.param.as_deref().ok_or_else(|| {
            err(
                "continuation.param",
                "missing: name the parameter (omega, rpm, damping, backlash, total_backlash or a numeric dotted key)".into(),
            )
        })?;
        let knob = Knob::resolve(name, &study.case)
            .map_err(|m| err("continuation.param", m.to_string()))?;
        if knob.is_whole() {
            return Err(err(
                "continuation.param",
                format!(
                    "`{}` takes whole numbers only; a branch is continued in a continuous parameter (sweep a whole-number key instead)",
                    knob.name()
                ),
            ));
        }
        let value = |key: &str, v: Option<f64>, what: &str| -> Result<f64, StudyError> {
            let v = v.ok_or_else(|| err(key, format!("missing: give the {what}")))?;
            knob.apply(&study.case, v)
                .map_err(|m| err(key, format!("{} = {v}: {m}", knob.name())))?;
            Ok(v)
        };
        let from = value("continuation.from", r.from, "range start")?;
        let to = value("continuation.to", r.to, "range end")?;
        if (from - to).abs() <= 1e-12 * from.abs().max(to.abs()) {
            return Err(err(
                "continuation.to",
                format!("the range is empty (from = to = {from}); give two different values"),
            ));
        }
        let (lo, hi) = (from.min(to), from.max(to));
        let starts = r.starts.unwrap_or_default();
        for &v in &starts {
            if !(lo..=hi).contains(&v) {
                return Err(err(
                    "continuation.starts",
                    format!("start {v} is outside the range; accepted: {lo} <= value <= {hi}"),
                ));
            }
        }
        let whole = |i: usize, v: Option<i64>| whole_key(study, WHOLE[i], v);
        Ok(Some(ContinuationSpec {
            param: knob,
            from,
            to,
            starts,
            period: whole(0, r.period)?,
            max_steps: whole(1, r.max_steps)?,
            doubling_depth: whole(2, r.doubling_depth)?,
            settle_periods: whole(3, r.settle_periods)?,
        }))
    }
}

/// A whole-number key of a section, `(key, default, min, max)`: its
/// value, the default when absent, or an out-of-range error naming the key
/// (`what`: the key's last part in words).
pub(crate) fn whole_key(
    study: &Study,
    (key, default, min, max): (&str, usize, usize, usize),
    v: Option<i64>,
) -> Result<usize, StudyError> {
    match v {
        None => Ok(default),
        Some(n) if (min as i64..=max as i64).contains(&n) => Ok(n as usize),
        Some(n) => Err(study.error(
            key,
            ErrorKind::OutOfRange {
                what: key.rsplit('.').next().unwrap_or(key).replace('_', " "),
                value: n.to_string(),
                accepted: format!("whole number {min} <= value <= {max}"),
            },
        )),
    }
}

/// One branch of the study, with its id and parent.
#[derive(Debug, Clone)]
pub struct CaseBranch {
    /// Id (0, 1, ...).
    pub id: usize,
    /// The branch it was switched from (period doubling), if any.
    pub parent: Option<usize>,
    /// The continued branch.
    pub branch: ModelBranch,
    /// Each point's orbit load and rating, in the order of the points
    /// (None where its orbit could not be integrated).
    pub loads: Vec<Option<BranchLoad>>,
}

/// The load of a branch point's orbit (its section state integrated over
/// one period of the orbit) and, for a rated study, its ISO 6336 rating
/// with that dynamic factor in place of `K_v` (issue 38: every analysed
/// point rated, continuation branches too — unstable orbits included, so a
/// boundary's load is known on both of its sides).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchLoad {
    /// Dynamic factor of the orbit: largest mesh force over the static one.
    pub dynamic_factor: f64,
    /// The smaller `S_H` of the two gears (rated studies).
    pub s_h: Option<f64>,
    /// The smaller `S_F` of the two gears (rated studies).
    pub s_f: Option<f64>,
    /// The rating's allowable dynamic factor at the point's speed (rated
    /// studies).
    pub allowable_dynamic_factor: Option<f64>,
}

/// The loads of `branch`'s points (in parallel over the points; each is a
/// pure function of its point, so the result does not depend on the
/// thread count).
fn branch_loads(family: &dyn DynFamily, branch: &ModelBranch) -> Vec<Option<BranchLoad>> {
    use rayon::prelude::*;
    branch
        .points
        .par_iter()
        .map(|q| {
            let c = family.case_at(q.p).ok()?;
            let sys = system(&c, c.omega);
            let load = sys
                .orbit_load(q.x.as_slice(), branch.period, &c.solver)
                .ok()?;
            let rpm = c.groups.scale.as_ref().map(|s| s.rpm(c.omega));
            let rated = c.rate(rpm, load.dynamic_factor).map(|a| a.safety());
            Some(BranchLoad {
                dynamic_factor: load.dynamic_factor,
                s_h: rated.map(|a| a.s_h),
                s_f: rated.map(|a| a.s_f),
                allowable_dynamic_factor: rated.map(|a| a.allowable_dynamic_factor),
            })
        })
        .collect()
}

/// One branch of the helical pair's study (the name the helical-only API
/// had; any model's branch is a [`CaseBranch`]).
pub type GearBranch = CaseBranch;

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
fn on_branch(branches: &[CaseBranch], p: f64, x: &DVector<f64>, n: usize) -> bool {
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
                    let xi = &a.x + (&c.x - &a.x) * t;
                    (xi - x).amax() <= 1e-3 * (1.0 + x.amax()) + (&c.x - &a.x).amax()
                }
            })
    })
}

/// The settled state at `p`: `settle` mesh periods from the static
/// equilibrium.
fn settled(family: &dyn DynFamily, p: f64, settle: usize) -> Result<DVector<f64>, PointFailure> {
    let sys = family.system_at(p)?;
    let x0 = sys.static_equilibrium();
    Ok(sys.strobe(
        x0.as_slice(),
        0.0,
        family.period_at(p),
        family.steps_at(p),
        settle,
    )?)
}

/// Runs the gear continuation: from every start, both ways; then every
/// period doubling met (to `doubling_depth`). Starts that fail (no orbit
/// of the period: the motion there is not period-n) are reported, not
/// fatal; the study fails only when no branch is found.
pub fn continue_case(
    case: &Case,
    spec: &ContinuationSpec,
    tick: &(dyn Fn() + Sync),
) -> (Vec<CaseBranch>, Vec<String>) {
    let knob = &spec.param;
    let family = family(case, *knob);
    let family = family.as_ref();
    let mut settings = ContinuationSettings::for_range(spec.from, spec.to);
    settings.max_steps = spec.max_steps;
    settings.tolerance = case.solver.shooting_tolerance.max(1e-11);
    let starts = if spec.starts.is_empty() {
        vec![spec.from]
    } else {
        spec.starts.clone()
    };
    let mut branches: Vec<CaseBranch> = vec![];
    let mut notes = vec![];
    for &p0 in &starts {
        // A front end that lives on after an interrupt gets control back
        // between branches (its results are refused anyway).
        if crate::progress::interrupted() {
            break;
        }
        let x0 = match settled(family, p0, spec.settle_periods) {
            Ok(x) => x,
            Err(e) => {
                notes.push(format!("start {} = {p0}: {e}", knob.name()));
                continue;
            }
        };
        for dir in [1.0, -1.0] {
            match family.branch(x0.as_slice(), p0, spec.period, dir, &settings) {
                Ok(b) => {
                    let first = &b.points[0];
                    if dir < 0.0 || !on_branch(&branches, first.p, &first.x, b.period) {
                        if b.points.len() > 1 {
                            let id = branches.len();
                            branches.push(CaseBranch {
                                id,
                                parent: None,
                                branch: b,
                                loads: vec![],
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
        if crate::progress::interrupted() {
            break;
        }
        let mut next = vec![];
        for id in frontier {
            let pds: Vec<ModelBifurcation> = branches[id]
                .branch
                .bifurcations
                .iter()
                .filter(|b| b.kind == BifurcationKind::PeriodDoubling && b.located)
                .cloned()
                .collect();
            let n = branches[id].branch.period;
            let parent_pds: Vec<f64> = pds.iter().map(|b| b.p).collect();
            for pd in pds {
                // A doubled branch joins two period doublings of its parent:
                // the second one is the first one's end.
                let known = branches.iter().any(|b| {
                    b.branch.period == 2 * n
                        && b.parent == Some(id)
                        && (matches!(b.branch.end, BranchEnd::Merged { at } if (at - pd.p).abs() <= 1e-6 * (1.0 + pd.p.abs()))
                            || (b.branch.points[0].p - pd.p).abs() <= 1e-3 * (1.0 + pd.p.abs()))
                });
                if known {
                    continue;
                }
                // Smaller offsets when the orbit is strongly unstable (the
                // first guess falls off the doubled branch).
                let switched = [0.05, 0.01, 0.002]
                    .iter()
                    .map(|&o| family.doubled(&pd, n, o, &settings))
                    .find(|r| r.is_ok())
                    .unwrap_or_else(|| family.doubled(&pd, n, 0.05, &settings));
                match switched {
                    Ok(mut b) if b.points.len() > 1 => {
                        // Snap the meeting point to the parent's located
                        // period doubling nearest it (within the last step).
                        if let BranchEnd::Merged { at } = b.end {
                            let k = b.points.len();
                            let step = (b.points[k - 1].p - b.points[k.saturating_sub(2)].p).abs();
                            if let Some(q) = parent_pds
                                .iter()
                                .copied()
                                .filter(|q| (q - at).abs() <= 2.0 * step + 1e-6)
                                .min_by(|x, y| (x - at).abs().total_cmp(&(y - at).abs()))
                            {
                                b.end = BranchEnd::Merged { at: q };
                            }
                        }
                        let nid = branches.len();
                        branches.push(CaseBranch {
                            id: nid,
                            parent: Some(id),
                            branch: b,
                            loads: vec![],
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
    for b in &mut branches {
        b.loads = branch_loads(family, &b.branch);
    }
    (branches, notes)
}

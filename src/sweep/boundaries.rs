//! # Design boundaries: the curves of folds, flips, Neimark–Sacker points and grazings in two parameters
//!
//! Owns `[boundaries]` (validated into [`BoundariesSpec`]) and
//! [`trace_boundaries`]: the one-parameter continuation of the study's
//! periodic branches in the first parameter at the study's value of the
//! second ([`continue_case`]), then every located special point of a
//! followed kind continued in both parameters, both ways
//! ([`crate::continuation::curve`]) through the erased seam
//! ([`crate::study::case_model::plane`]). A start that lies on a curve
//! already traced (the two folds of one hysteresis are one fold curve
//! through a cusp) is not traced again. The two ways from a start are
//! traced in parallel (rayon); the result does not depend on the threads.

use super::continuation::{continue_case, whole_key, CaseBranch, ContinuationSpec};
use crate::continuation::{BifurcationKind, CurveSettings, ModelBifurcation, ModelCurve};
use crate::study::case_model::plane;
use crate::study::{Case, ErrorKind, Knob, Study, StudyError};
use serde::{Deserialize, Serialize};

/// The codimension-one kinds a boundary study can follow, by name.
pub const FOLLOWABLE: [&str; 4] = ["fold", "period-doubling", "neimark-sacker", "grazing"];

/// What a boundary study does (`[boundaries]`, validated).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoundariesSpec {
    /// The first parameter (the one-parameter continuation's).
    pub param: Knob,
    /// Its range start (study units).
    pub from: f64,
    /// Its range end.
    pub to: f64,
    /// The second parameter.
    pub second: Knob,
    /// Its range start.
    pub second_from: f64,
    /// Its range end.
    pub second_to: f64,
    /// The second parameter's value in the study (where the one-parameter
    /// continuation runs and the curves start).
    pub second_at: f64,
    /// The kinds followed ([`FOLLOWABLE`] names).
    pub follow: Vec<String>,
    /// First-parameter values at which branches start (the range start
    /// when empty).
    pub starts: Vec<f64>,
    /// Period n of the orbits started (mesh periods).
    pub period: usize,
    /// Period doublings followed in the one-parameter continuation.
    pub doubling_depth: usize,
    /// Most points per curve and direction.
    pub max_points: usize,
    /// Most points per one-parameter branch.
    pub branch_max_steps: usize,
    /// Mesh periods run from the static equilibrium before a start.
    pub settle_periods: usize,
}

/// `[boundaries]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBoundaries {
    param: Option<String>,
    from: Option<f64>,
    to: Option<f64>,
    second: Option<String>,
    second_from: Option<f64>,
    second_to: Option<f64>,
    follow: Option<Vec<String>>,
    starts: Option<Vec<f64>>,
    period: Option<i64>,
    doubling_depth: Option<i64>,
    max_points: Option<i64>,
    branch_max_steps: Option<i64>,
    settle_periods: Option<i64>,
}

/// Accepted ranges of the whole-number keys: (key, default, min, max).
const WHOLE: [(&str, usize, usize, usize); 5] = [
    ("boundaries.period", 1, 1, 16),
    ("boundaries.doubling_depth", 0, 0, 3),
    ("boundaries.max_points", 400, 10, 20_000),
    ("boundaries.branch_max_steps", 2000, 10, 100_000),
    ("boundaries.settle_periods", 400, 1, 1_000_000),
];

impl BoundariesSpec {
    /// The study's `[boundaries]`, validated (None without one).
    pub fn from_study(study: &Study) -> Result<Option<BoundariesSpec>, StudyError> {
        let Some(r) = study.section::<RawBoundaries>("boundaries")? else {
            return Ok(None);
        };
        let err = |key: &str, m: String| study.error(key, ErrorKind::Invalid(m));
        let knob = |key: &str, name: Option<&str>| -> Result<Knob, StudyError> {
            let name = name.ok_or_else(|| {
                err(
                    key,
                    "missing: name the parameter (omega, rpm, damping, backlash, total_backlash or a numeric dotted key)".into(),
                )
            })?;
            let k = Knob::resolve(name, &study.case).map_err(|m| err(key, m.to_string()))?;
            if k.is_whole() {
                return Err(err(
                    key,
                    format!(
                        "`{}` takes whole numbers only; a boundary is traced in continuous parameters",
                        k.name()
                    ),
                ));
            }
            // Numerical settings and starts do not move a special point:
            // a "curve" in one would be a line of the same point.
            if ["solver.", "classify.", "initial."]
                .iter()
                .any(|p| k.name().starts_with(p))
            {
                return Err(err(
                    key,
                    format!(
                        "`{}` is a numerical setting or a start, not a parameter of the pair: the special points do not move with it; accepted: omega, rpm, damping, backlash, total_backlash or a numeric key of the pair (mesh., load., model., ...)",
                        k.name()
                    ),
                ));
            }
            Ok(k)
        };
        let param = knob("boundaries.param", r.param.as_deref())?;
        let second = knob("boundaries.second", r.second.as_deref())?;
        if param.name() == second.name() || (param.sets_speed() && second.sets_speed()) {
            return Err(err(
                "boundaries.second",
                format!(
                    "`{}` is the first parameter (`{}`) again; give a second one (damping, backlash, a load or another numeric key)",
                    second.name(),
                    param.name()
                ),
            ));
        }
        let range = |k: &Knob, fk: &str, tk: &str, f: Option<f64>, t: Option<f64>| {
            let value = |key: &str, v: Option<f64>, what: &str| -> Result<f64, StudyError> {
                let v = v.ok_or_else(|| err(key, format!("missing: give the {what}")))?;
                k.apply(&study.case, v)
                    .map_err(|m| err(key, format!("{} = {v}: {m}", k.name())))?;
                Ok(v)
            };
            let (from, to) = (value(fk, f, "range start")?, value(tk, t, "range end")?);
            if (from - to).abs() <= 1e-12 * from.abs().max(to.abs()) {
                return Err(err(
                    tk,
                    format!("the range is empty (from = to = {from}); give two different values"),
                ));
            }
            Ok((from, to))
        };
        let (from, to) = range(&param, "boundaries.from", "boundaries.to", r.from, r.to)?;
        let (second_from, second_to) = range(
            &second,
            "boundaries.second_from",
            "boundaries.second_to",
            r.second_from,
            r.second_to,
        )?;
        let second_at = second.get(&study.case).ok_or_else(|| {
            err(
                "boundaries.second",
                format!(
                    "the study gives no value of `{}` to start from",
                    second.name()
                ),
            )
        })?;
        let (lo, hi) = (second_from.min(second_to), second_from.max(second_to));
        if !(lo..=hi).contains(&second_at) {
            return Err(err(
                "boundaries.second_from",
                format!(
                    "the study's {} = {second_at} (where the curves start) is outside the range; accepted: a range holding it, {lo} .. {hi} does not",
                    second.name()
                ),
            ));
        }
        let mut follow = r
            .follow
            .unwrap_or_else(|| FOLLOWABLE.iter().map(|s| s.to_string()).collect());
        // Each kind once, in the order given.
        let mut seen = std::collections::BTreeSet::new();
        follow.retain(|f| seen.insert(f.clone()));
        for f in &follow {
            if !FOLLOWABLE.contains(&f.as_str()) {
                return Err(err(
                    "boundaries.follow",
                    format!(
                        "`{f}` is not a kind of boundary; accepted: {}",
                        FOLLOWABLE.join(", ")
                    ),
                ));
            }
        }
        if follow.is_empty() {
            return Err(err(
                "boundaries.follow",
                format!("empty: name at least one of {}", FOLLOWABLE.join(", ")),
            ));
        }
        let starts = r.starts.unwrap_or_default();
        let (plo, phi) = (from.min(to), from.max(to));
        for &v in &starts {
            if !(plo..=phi).contains(&v) {
                return Err(err(
                    "boundaries.starts",
                    format!("start {v} is outside the range; accepted: {plo} <= value <= {phi}"),
                ));
            }
        }
        let whole = |i: usize, v: Option<i64>| whole_key(study, WHOLE[i], v);
        Ok(Some(BoundariesSpec {
            param,
            from,
            to,
            second,
            second_from,
            second_to,
            second_at,
            follow,
            starts,
            period: whole(0, r.period)?,
            doubling_depth: whole(1, r.doubling_depth)?,
            max_points: whole(2, r.max_points)?,
            branch_max_steps: whole(3, r.branch_max_steps)?,
            settle_periods: whole(4, r.settle_periods)?,
        }))
    }

    /// The one-parameter continuation the curves start from.
    pub fn continuation(&self) -> ContinuationSpec {
        ContinuationSpec {
            param: self.param,
            from: self.from,
            to: self.to,
            starts: self.starts.clone(),
            period: self.period,
            max_steps: self.branch_max_steps,
            doubling_depth: self.doubling_depth,
            settle_periods: self.settle_periods,
        }
    }

    /// Whether the spec follows `kind`.
    pub fn follows(&self, kind: &BifurcationKind) -> bool {
        self.follow.iter().any(|f| f == kind.name())
    }
}

/// One traced curve with where it came from.
#[derive(Debug, Clone)]
pub struct CaseCurve {
    /// Id (in trace order).
    pub id: usize,
    /// The one-parameter branch its start lies on.
    pub branch: usize,
    /// The start's first-parameter value.
    pub start: f64,
    /// +1 towards the larger second parameter (or first, where the curve
    /// starts tangent to the second's axis), −1 the other way.
    pub direction: f64,
    /// The curve.
    pub curve: ModelCurve,
}

/// What [`trace_boundaries`] found.
#[derive(Debug, Clone)]
pub struct Traced {
    /// The one-parameter branches at the study's second value.
    pub branches: Vec<CaseBranch>,
    /// The curves.
    pub curves: Vec<CaseCurve>,
    /// Starts that failed or were skipped, and why.
    pub notes: Vec<String>,
}

/// Whether the curve passes through `(p, q0)` (within `tol` in `p`),
/// other than at its own start.
fn passes_through(curve: &ModelCurve, p: f64, q0: f64, tol: f64) -> bool {
    curve.points.windows(2).skip(1).any(|w| {
        let (a, b) = (&w[0], &w[1]);
        if (a.q - q0) * (b.q - q0) > 0.0 || (a.q - b.q).abs() <= 0.0 {
            return false;
        }
        let at = a.p + (b.p - a.p) * (q0 - a.q) / (b.q - a.q);
        (at - p).abs() <= tol
    })
}

/// Traces the study's boundaries (module docs); `tick` after each curve.
pub fn trace_boundaries(case: &Case, spec: &BoundariesSpec, tick: &(dyn Fn() + Sync)) -> Traced {
    let (branches, mut notes) = continue_case(case, &spec.continuation(), tick);
    let mut starts: Vec<(usize, usize, ModelBifurcation)> = vec![];
    for b in &branches {
        for f in &b.branch.bifurcations {
            if !spec.follows(&f.kind) {
                continue;
            }
            if !f.located {
                notes.push(format!(
                    "a {} near {} = {} was not located; its curve is not traced",
                    f.kind.name(),
                    spec.param.name(),
                    f.p
                ));
                continue;
            }
            let dup = starts.iter().any(|(_, n, g)| {
                g.kind == f.kind
                    && *n == b.branch.period
                    && (g.p - f.p).abs() <= 1e-6 * (1.0 + f.p.abs())
            });
            if !dup {
                starts.push((b.id, b.branch.period, f.clone()));
            }
        }
    }
    if starts.is_empty() && !branches.is_empty() {
        notes.push(format!(
            "no located {} on the branches over {} = {} .. {} at {} = {}: no boundary of those kinds crosses that line, so none was traced",
            spec.follow.join(", "),
            spec.param.name(),
            spec.from,
            spec.to,
            spec.second.name(),
            spec.second_at
        ));
    }
    let plane = plane(case, spec.param, spec.second);
    let mut settings =
        CurveSettings::for_box((spec.from, spec.to), (spec.second_from, spec.second_to));
    settings.max_steps = spec.max_points;
    settings.tolerance = case.solver.shooting_tolerance.max(1e-11);
    let tol = 1e-4 * settings.p_scale;
    let mut curves: Vec<CaseCurve> = vec![];
    for (branch, period, start) in starts {
        if crate::progress::interrupted() {
            break;
        }
        if let Some(c) = curves.iter().find(|c| {
            c.curve.kind == start.kind
                && c.curve.period == period
                && passes_through(&c.curve, start.p, spec.second_at, tol)
        }) {
            notes.push(format!(
                "the {} at {} = {} lies on curve {} (traced from {}): not traced again",
                start.kind.name(),
                spec.param.name(),
                start.p,
                c.id,
                c.start
            ));
            continue;
        }
        // The two ways from a start are independent: traced side by side
        // (each deterministic, kept in this order whatever the threads).
        let trace = |direction: f64| {
            let c = plane.curve(&start, spec.second_at, period, direction, &settings);
            tick();
            (direction, c)
        };
        let (up, down) = rayon::join(|| trace(1.0), || trace(-1.0));
        for (direction, traced) in [up, down] {
            match traced {
                Ok(curve) => curves.push(CaseCurve {
                    id: curves.len(),
                    branch,
                    start: start.p,
                    direction,
                    curve,
                }),
                Err(e) => notes.push(format!(
                    "the {} at {} = {}: {e}",
                    start.kind.name(),
                    spec.param.name(),
                    start.p
                )),
            }
        }
    }
    Traced {
        branches,
        curves,
        notes,
    }
}

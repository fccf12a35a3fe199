//! Plain-language findings: ranges to avoid, heavily loaded ranges, smooth
//! ranges, hysteresis between run-up and run-down, map shares, and the
//! recommended design.

use super::content::{
    CertifyResults, ContinuationResults, MapResults, OptimiseResults, PointResults, RobustResults,
    RunupResults,
};
use super::format::{rpm, sig, signed};
use super::render::{Block, Section};
use super::{Findings, Part, ResultSet, DEFAULT_LOAD_LIMIT, GAP_DAMPING_FLAG};
use crate::optimise::Status;
use crate::results::sweep::PointRow;
use crate::sweep::{Direction, PointClass};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// `run-up` / `run-down`.
pub(super) fn run_name(d: Direction) -> &'static str {
    if d == Direction::Up {
        "run-up"
    } else {
        "run-down"
    }
}

pub(super) fn load_limit(sets: &[ResultSet]) -> f64 {
    sets.iter()
        .find_map(|s| s.content.load_limit())
        .unwrap_or(DEFAULT_LOAD_LIMIT)
}

fn sweep_findings(set: &ResultSet, sets: &[ResultSet], limit: f64) -> Vec<String> {
    let Some((sum, points)) = set.sweep() else {
        return vec![];
    };
    let label = sum.parameter_label.clone();
    let axis = &sum.sweep.axis;
    let n = (axis.points as f64).max(2.0);
    let step = (axis.to - axis.from).abs() / (n - 1.0);
    let gap = 1.01 * step;
    let speed = set.is_speed_sweep();
    let what = if speed {
        "speed".to_string()
    } else {
        label.clone()
    };
    // One line per band of the combined verdict (run-up and run-down
    // together), one-point bands joined to a neighbour with a note.
    // A speed sweep's safe bands state the decision record's located ends.
    let located: Vec<(f64, f64)> = if speed {
        super::decision::Decision::of(sets, limit)
            .filter(|d| d.nominal_by.as_deref() == Some(set.study()))
            .map(|d| {
                d.nominal_intervals()
                    .iter()
                    .map(|i| (i.lower.rpm, i.upper.rpm))
                    .collect()
            })
            .unwrap_or_default()
    } else {
        vec![]
    };
    let mut out = super::verdict::finding_lines(points, limit, speed, &label, &located);
    out.extend(kv_findings(points, gap));
    let worst = points
        .iter()
        .filter_map(|r| r.point.gap_damping_share.map(|s| (s, r.value)))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((share, at)) = worst.filter(|w| w.0 > GAP_DAMPING_FLAG && flags_gap_damping(set)) {
        let n = points
            .iter()
            .filter(|r| {
                r.point
                    .gap_damping_share
                    .is_some_and(|s| s > GAP_DAMPING_FLAG)
            })
            .count();
        out.push(gap_damping_text(
            share,
            &format!("{label} = {}", sig(at, 4)),
            Some(n),
        ));
    }
    if let Some(h) = hysteresis(points, speed) {
        out.push(format!(
            "Run-up and run-down settle into different motions over {} of the {what} points: coexisting attractors, so the history of the operation matters there{}.",
            h.0, h.1
        ));
    }
    out
}

/// How much the dynamic factor of a computed point exceeds ISO K_v (when
/// the study has a drawing).
fn kv_excess(r: &PointRow) -> Option<(f64, f64, f64)> {
    let p = &r.point;
    match (p.dynamic_factor, p.kv_iso) {
        (Some(df), Some(kv)) if p.class != PointClass::Failed => Some((df - kv, df, kv)),
        _ => None,
    }
}

/// The nonlinear dynamic factor against ISO 6336-1 K_v (method B) over a
/// speed sweep: the largest excess, where the model exceeds K_v, and where
/// K_v is the larger.
fn kv_findings(points: &[PointRow], gap: f64) -> Vec<String> {
    let rows: Vec<(&PointRow, (f64, f64, f64))> = points
        .iter()
        .filter_map(|r| kv_excess(r).map(|e| (r, e)))
        .collect();
    let Some((worst, (dx, df, kv))) = rows
        .iter()
        .copied()
        .max_by(|a, b| a.1 .0.total_cmp(&b.1 .0))
    else {
        return vec![];
    };
    let at = |r: &PointRow| {
        format!(
            "{} rpm (Omega {:.3}, {})",
            r.point.rpm.map(rpm).unwrap_or_else(|| "?".into()),
            r.point.omega.unwrap_or(r.value),
            run_name(r.direction)
        )
    };
    // Speeds where either direction's model exceeds K_v, merged on the grid.
    let spans = |exceeds: bool| {
        let mut v: Vec<(f64, Option<f64>)> = rows
            .iter()
            .filter(|(_, e)| (e.0 > 0.0) == exceeds)
            .map(|(r, _)| (r.value, r.point.rpm))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        // (value, rpm) of each span's first and last point.
        type Ends = (f64, Option<f64>);
        let mut out: Vec<(Ends, Ends)> = vec![];
        for p in v {
            match out.last_mut() {
                Some(s) if p.0 <= s.1 .0 + gap => s.1 = p,
                _ => out.push((p, p)),
            }
        }
        out.iter()
            .map(|(a, b)| match (a.1, b.1) {
                (Some(x), Some(y)) => format!("{}–{} rpm", rpm(x), rpm(y)),
                _ => format!("Omega {:.3}–{:.3}", a.0, b.0),
            })
            .collect::<Vec<_>>()
    };
    let mut out = vec![];
    if dx > 0.0 {
        let over = spans(true);
        out.push(format!(
            "The nonlinear model's dynamic factor exceeds ISO 6336-1 K_v (method B) by up to {dx:.2} ({df:.2} against {kv:.3}, {:.2} times) at {}; it exceeds K_v over {}. Method B assumes permanent contact: rate these speeds by the model, not by K_v.",
            df / kv,
            at(worst),
            over.join(", ")
        ));
    } else {
        out.push(format!(
            "The nonlinear model's dynamic factor stays below ISO 6336-1 K_v (method B) at every computed speed (closest: {df:.2} against {kv:.3} at {}): K_v is the conservative rating here.",
            at(worst)
        ));
    }
    let under = spans(false);
    if dx > 0.0 && !under.is_empty() {
        out.push(format!(
            "ISO K_v is the larger (conservative) over {}.",
            under.join(", ")
        ));
    }
    out
}

/// Points where the two directions disagree: `(count, " (e.g. ...)")`.
fn hysteresis(points: &[PointRow], speed: bool) -> Option<(usize, String)> {
    // Keyed by the value's bits: the two directions visit the same grid.
    let mut up = BTreeMap::new();
    let mut down = BTreeMap::new();
    for p in points {
        let target = if p.direction == Direction::Up {
            &mut up
        } else {
            &mut down
        };
        target.insert(p.value.to_bits(), p);
    }
    let diff: Vec<(&PointRow, &PointRow)> = up
        .iter()
        .filter_map(|(k, u)| {
            down.get(k)
                .filter(|d| {
                    let key = |p: &PointRow| {
                        (
                            p.point.class.to_string(),
                            p.point.period,
                            p.point.dynamic_factor,
                        )
                    };
                    let (a, b) = (key(u), key(d));
                    super::verdict::distinct((&a.0, a.1, a.2), (&b.0, b.1, b.2))
                })
                .map(|d| (*u, *d))
        })
        .collect();
    let mut diff = diff;
    diff.sort_by(|a, b| a.0.value.total_cmp(&b.0.value));
    if diff.is_empty() {
        return None;
    }
    let (u, d) = diff[diff.len() / 2];
    let at = if speed {
        u.point
            .rpm
            .map(|r| format!("{} rpm", rpm(r)))
            .unwrap_or_else(|| format!("Omega {}", sig(u.value, 3)))
    } else {
        sig(u.value, 3)
    };
    let motion = |p: &PointRow| match (
        p.point.class == u.point.class && p.point.class == d.point.class,
        p.point.dynamic_factor,
    ) {
        (true, Some(df)) => format!("{} at dynamic factor {df:.2}", p.point.class),
        _ => p.point.class.to_string(),
    };
    Some((
        diff.len(),
        format!(
            " (e.g. at {at}: {} on run-up, {} on run-down)",
            motion(u),
            motion(d)
        ),
    ))
}

/// Shares of the map cells by class family: `(periodic, chaotic, other, total)`.
pub(super) fn map_shares(counts: &BTreeMap<String, usize>) -> (f64, f64, f64, f64) {
    let total: usize = counts.values().sum();
    let by = |pred: &dyn Fn(PointClass) -> bool| -> f64 {
        counts
            .iter()
            .filter(|(k, _)| k.parse::<PointClass>().is_ok_and(pred))
            .map(|(_, n)| *n as f64)
            .sum::<f64>()
            // An empty float sum is -0.0 ("-0 % chaotic").
            + 0.0
    };
    let periodic = by(&|c| c.is_periodic());
    let chaotic = by(&|c| c == PointClass::Motion(crate::classify::MotionClass::Chaotic));
    let other = total as f64 - periodic - chaotic;
    (periodic, chaotic, other, total as f64)
}

fn map_findings(set: &ResultSet) -> Vec<String> {
    let Some(MapResults { summary, .. }) = set.get::<MapResults>() else {
        return vec![];
    };
    let (periodic, chaotic, other, total) = map_shares(&summary.class_counts);
    let pct = |x: f64| 100.0 * x / total.max(1.0);
    vec![format!(
        "{:.0} % of the {} map cells are periodic, {:.0} % chaotic, {:.0} % quasi-periodic or unresolved (see the class map).",
        pct(periodic),
        total,
        pct(chaotic),
        pct(other)
    )]
}

/// A design variable in words.
pub(super) fn variable_text(key: &str, v: f64) -> String {
    match key {
        "mesh.half_backlash_mm" => {
            format!("half backlash {:.3} mm (total 2b = {:.0} µm)", v, 2e3 * v)
        }
        "mesh.damping_ratio" => format!("mesh damping ratio {v:.3}"),
        other => format!("{other} = {}", sig(v, 4)),
    }
}

/// The least total backlash by ISO/TR 10064-2 some study of the report
/// states (a design study's constraint), µm.
fn iso_minimum_um(sets: &[ResultSet]) -> Option<f64> {
    sets.iter().find_map(|s| {
        let spec = match (s.get::<RobustResults>(), s.get::<OptimiseResults>()) {
            (Some(r), _) => &r.0.settings,
            (_, Some(o)) => &o.best.settings,
            _ => return None,
        };
        spec.min_backlash.as_ref().map(|m| m.total_um)
    })
}

/// A design's total backlash 2b, µm, when backlash is one of its values.
fn total_backlash_um(values: &[(String, f64)]) -> Option<f64> {
    values.iter().find_map(|(k, v)| match k.as_str() {
        "mesh.half_backlash_mm" => Some(2e3 * v),
        "mesh.total_backlash_um" => Some(*v),
        _ => None,
    })
}

fn design_findings(set: &ResultSet, sets: &[ResultSet]) -> Vec<String> {
    let Some(OptimiseResults { best: b, windows }) = set.get::<OptimiseResults>() else {
        return vec![];
    };
    let d = &b.design;
    let parts: Vec<String> = d.values.iter().map(|(k, v)| variable_text(k, *v)).collect();
    let m = &b.scored.metrics;
    // Below the ISO minimum a design is never called recommended.
    let below = match (total_backlash_um(&d.values), iso_minimum_um(sets)) {
        (Some(t), Some(min)) if t < min - 1e-6 => Some(min),
        _ => None,
    };
    let name = match below {
        Some(min) => format!(
            "Best design found (below the ISO/TR 10064-2 minimum total backlash of {min:.0} µm: not a recommendation)"
        ),
        None => "Best design found".to_string(),
    };
    let mut out = vec![format!(
        "{name}: {}, operated at {}–{} rpm: {} of the window periodic, dynamic factor at most {:.2}, largest LLE {} per tau — re-verification {}.",
        parts.join(", "),
        rpm(d.rpm_lo),
        rpm(d.rpm_hi),
        format!("{:.0} %", 100.0 * (1.0 - m.nonperiodic_fraction)),
        m.max_dynamic_factor,
        signed(m.max_lle, 3),
        if b.status == Status::Verified { "passed" } else { "FAILED" }
    )];
    let nm = &b.nominal.metrics;
    out.push(format!(
        "The nominal design on the same window: {:.0} % periodic, dynamic factor up to {:.2}.",
        100.0 * (1.0 - nm.nonperiodic_fraction),
        nm.max_dynamic_factor
    ));
    if let Some(sw) = &windows.nominal_speed_window {
        // A window of zero width (one scan speed) is a speed, not a window:
        // never called verified.
        let mut t = if rpm(sw.rpm_lo) == rpm(sw.rpm_hi) {
            format!(
                "The nominal design has no stable speed window on the scan: one scan speed holds, {} rpm.",
                rpm(sw.rpm_lo)
            )
        } else {
            format!(
                "The nominal design's widest stable speed window on the scan is {}–{} rpm ({}).",
                rpm(sw.rpm_lo),
                rpm(sw.rpm_hi),
                if sw.status == Status::Verified {
                    "re-verified"
                } else {
                    "it FAILED re-verification"
                }
            )
        };
        match sw.verified_subwindow {
            Some((a, b)) if rpm(a) != rpm(b) => {
                let _ = write!(t, " The part {}–{} rpm passed.", rpm(a), rpm(b));
            }
            Some((a, _)) => {
                let _ = write!(t, " Only {} rpm passed: no window.", rpm(a));
            }
            None => {}
        }
        out.push(t);
    }
    out
}

/// Whether mesh damping in the gap is flagged: for the helical pair, whose
/// `mesh.damping` can confine it to contact; the spur pair of Kahraman &
/// Singh damps always by definition.
fn flags_gap_damping(set: &ResultSet) -> bool {
    set.parameters().model.flags_gap_damping()
}

/// The flag of mesh damping acting in the gap (module constant
/// [`GAP_DAMPING_FLAG`]).
fn gap_damping_text(share: f64, at: &str, points: Option<usize>) -> String {
    format!(
        "Mesh damping acts with the teeth apart at up to {:.0} % of the static tooth force (at {at}{}), above {:.0} %: the seed's equations damp the free flight; check the verdicts with `mesh.damping = \"contact\"`.",
        100.0 * share,
        points.map_or(String::new(), |n| format!("; {n} points above the flag")),
        100.0 * GAP_DAMPING_FLAG
    )
}

/// What the ISO 6336 rating says of rated points `(rpm, dynamic factor,
/// allowable dynamic factor)` (`what` names them: "stable branch points",
/// "steady linear responses"): how many fail it (their dynamic factor above
/// the allowable one at their speed, so S_H or S_F below its minimum) and
/// over which speeds, or that every one keeps it. None without rated points.
pub(crate) fn rating_failures(points: &[(f64, f64, f64)], what: &str) -> Option<String> {
    if points.is_empty() {
        return None;
    }
    let failing: Vec<f64> = points
        .iter()
        .filter(|(_, df, allowed)| df > allowed)
        .map(|p| p.0)
        .collect();
    if failing.is_empty() {
        return Some(format!(
            "Every one of the {} rated {what} keeps the ISO 6336 rating with its own dynamic factor.",
            points.len()
        ));
    }
    let (lo, hi) = failing
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let span = if hi > lo {
        format!("{}–{} rpm", rpm(lo), rpm(hi))
    } else {
        format!("{} rpm", rpm(lo))
    };
    Some(format!(
        "{} of {} rated {what} fail the ISO 6336 rating with their own dynamic factor (above the allowable one at their speed: S_H or S_F below its minimum), at {span}.",
        failing.len(),
        points.len()
    ))
}

fn point_findings(set: &ResultSet) -> Vec<String> {
    let Some(PointResults(p)) = set.get::<PointResults>() else {
        return vec![];
    };
    let mut out = vec![];
    if let Some(r) = &p.rating {
        let keeps = p.dynamic_factor <= r.allowable_dynamic_factor;
        out.push(format!(
            "{} the ISO 6336 rating here: with its nonlinear dynamic factor {:.2} (the rating allows {:.3} at this speed, limited by {}) S_H is {:.3} and S_F {:.3}, the smaller gear's.",
            if keeps { "Keeps" } else { "Fails" },
            p.dynamic_factor,
            r.allowable_dynamic_factor,
            r.limit.describe(),
            r.s_h_min(),
            r.s_f_min()
        ));
    }
    if p.gap_damping_share > GAP_DAMPING_FLAG && flags_gap_damping(set) {
        out.push(gap_damping_text(
            p.gap_damping_share,
            &format!("Omega = {:.3}", p.omega),
            None,
        ));
    }
    let kv = p
        .kv_iso
        .map(|k| {
            format!(
                " (ISO 6336-1 K_v {:.3}, resonance ratio N = {:.3})",
                k.kv, k.ratio
            )
        })
        .unwrap_or_default();
    out.insert(
        0,
        format!(
            "At Omega = {:.3}{}: {}, dynamic factor {:.2}{kv}, {}.",
            p.omega,
            p.rpm
                .map(|r| format!(" ({} rpm)", rpm(r)))
                .unwrap_or_default(),
            p.class,
            p.dynamic_factor,
            p.impact_regime
        ),
    );
    out
}

/// The findings section: every result set's findings (by its kind's
/// part), design answers first, then speed sweeps, then the rest.
pub(super) fn section(dir: &Path, sets: &[ResultSet], parts: &[&Part]) -> Section {
    let mut all: Vec<Findings> = sets
        .iter()
        .filter_map(|set| {
            let part = parts.iter().find(|p| p.kind == set.kind)?;
            (part.findings)(set, sets)
        })
        .collect();
    all.sort_by_key(|f| f.rank);
    let mut blocks = vec![];
    for f in all {
        if !f.items.is_empty() {
            blocks.push(Block::Para(f.title));
            blocks.push(Block::Bullets(f.items));
        }
    }
    let names: Vec<&str> = sets.iter().map(ResultSet::study).collect();
    let mut head = vec![Block::Para(format!(
        "Is this gear pair dynamically safe, and where? Studies in this report: {}. The verdict first, then the findings, the evidence in the sections below.",
        names.join(", ")
    ))];
    head.extend(super::verdict::verdict(dir, sets, load_limit(sets)));
    blocks.splice(0..0, head);
    Section {
        id: "findings".into(),
        title: "Findings".into(),
        blocks,
    }
}

/// The findings of a design study.
pub(super) fn of_design(set: &ResultSet, sets: &[ResultSet]) -> Option<Findings> {
    // Last, titled with its assumptions: the plain optimiser treats every
    // design variable (damping included) as a free choice and judges the
    // nominal pair from one start per speed.
    Some(Findings {
        rank: 9,
        title: format!(
            "The plain optimiser ({}), under its assumptions: every design variable, mesh damping included, a free choice; the nominal parameters; one start per speed:",
            set.study()
        ),
        items: design_findings(set, sets),
    })
}

/// The findings of a certification.
pub(super) fn of_certify(set: &ResultSet, _: &[ResultSet]) -> Option<Findings> {
    Some(Findings {
        rank: 0,
        title: format!("Certification ({}):", set.study()),
        items: set
            .get::<CertifyResults>()
            .map(|r| vec![r.0.answer.clone()])
            .unwrap_or_default(),
    })
}

/// The findings of a calibration: what the observations pin down and how
/// well the calibrated model reproduces them.
pub(super) fn of_calibrate(set: &ResultSet, _: &[ResultSet]) -> Option<Findings> {
    let r = &set.get::<crate::report::content::CalibrationResults>()?.0;
    Some(Findings {
        rank: 3,
        title: format!("Calibration ({}):", set.study()),
        items: vec![crate::report::sections::calibration_verdict(r)],
    })
}

/// The findings of a robust design study: the decision record's design
/// answer when the record rests on this study, else its own answer.
pub(super) fn of_robust(set: &ResultSet, sets: &[ResultSet]) -> Option<Findings> {
    let decision = super::decision::Decision::of(sets, load_limit(sets))
        .filter(|d| d.certified_by == set.study());
    Some(Findings {
        rank: 0,
        title: format!("Design answer ({}, every case and start):", set.study()),
        items: match decision {
            Some(d) => d.statements(),
            None => set
                .get::<RobustResults>()
                .map(|r| vec![r.0.answer.clone()])
                .unwrap_or_default(),
        },
    })
}

/// The findings of a sweep (a speed sweep ranks before other sweeps).
pub(super) fn of_sweep(set: &ResultSet, sets: &[ResultSet]) -> Option<Findings> {
    let name = set.study();
    let title = if set.is_speed_sweep() {
        format!("Over speed ({name}, run-up and run-down):")
    } else {
        let sum = set.sweep().map(|s| s.0);
        let at = match sum.map(|s| (s.base_rpm, s.base_omega)) {
            Some((Some(r), w)) => format!(" at {} rpm (Omega {w:.3})", rpm(r)),
            Some((None, w)) => format!(" at Omega {w:.3}"),
            None => String::new(),
        };
        let label = sum.map(|s| s.parameter_label.as_str()).unwrap_or("");
        format!("Over {label}{at} ({name}):")
    };
    Some(Findings {
        rank: if set.is_speed_sweep() { 2 } else { 3 },
        title,
        items: sweep_findings(set, sets, load_limit(sets)),
    })
}

/// The findings of one operating point.
pub(super) fn of_point(set: &ResultSet, _: &[ResultSet]) -> Option<Findings> {
    Some(Findings {
        rank: 4,
        title: format!("Operating point ({}):", set.study()),
        items: point_findings(set),
    })
}

/// The findings of a continuation.
pub(super) fn of_continuation(set: &ResultSet, sets: &[ResultSet]) -> Option<Findings> {
    Some(Findings {
        rank: 3,
        title: format!("Bifurcations ({}):", set.study()),
        items: continuation_findings(set, sets),
    })
}

/// The findings of a transient run.
pub(super) fn of_runup(set: &ResultSet, sets: &[ResultSet]) -> Option<Findings> {
    Some(Findings {
        rank: 3,
        title: format!("Transient run ({}):", set.study()),
        items: runup_findings(set, sets),
    })
}

/// The findings of a map.
pub(super) fn of_map(set: &ResultSet, _: &[ResultSet]) -> Option<Findings> {
    Some(Findings {
        rank: 5,
        title: format!("Stability map ({}):", set.study()),
        items: map_findings(set),
    })
}

/// What a continuation says: its bifurcations in a line per type, and for
/// a speed sweep of the same pair in the same report, which fold each jump
/// of the run-up or run-down sits at.
fn continuation_findings(set: &ResultSet, sets: &[ResultSet]) -> Vec<String> {
    use crate::results::continuation::{jump_at, stability_folds, sweep_jumps};
    let Some(ContinuationResults(c, _)) = set.get::<ContinuationResults>() else {
        return vec![];
    };
    let at = |b: &crate::results::continuation::BifurcationRecord| match b.rpm {
        Some(r) if c.spec.param.is_speed() => format!("{} rpm", rpm(r)),
        _ => format!("{} = {}", c.spec.param.name(), sig(b.value, 6)),
    };
    let mut out = vec![];
    let rated: Vec<(f64, f64, f64)> = set
        .get::<ContinuationResults>()
        .map(|ContinuationResults(_, rows)| {
            rows.iter()
                .filter(|r| r.stable)
                .filter_map(|r| Some((r.rpm?, r.dynamic_factor?, r.allowable_dynamic_factor?)))
                .collect()
        })
        .unwrap_or_default();
    out.extend(rating_failures(&rated, "stable branch points"));
    for kind in ["fold", "period-doubling", "neimark-sacker", "grazing"] {
        let list: Vec<String> = c
            .bifurcations
            .iter()
            .filter(|b| b.kind.name() == kind)
            .map(|b| {
                let unlocated = if b.located {
                    String::new()
                } else {
                    format!(", not located: within ± {}", sig(0.5 * b.bracket, 2))
                };
                format!("{} (period {}{unlocated})", at(b), b.period)
            })
            .collect();
        if !list.is_empty() {
            out.push(format!("{kind}: {}.", list.join(", ")));
        }
    }
    if !c.spec.param.is_speed() {
        return out;
    }
    // The same pair's speed sweep, if the report has one.
    let sweep = sets.iter().find_map(|s| {
        let (_, points) = s.sweep()?;
        (s.is_speed_sweep() && s.parameters().dimensionless == set.parameters().dimensionless)
            .then_some(points)
    });
    let Some(points) = sweep else {
        return out;
    };
    let jumps = sweep_jumps(points);
    let mut matched = 0;
    let folds = stability_folds(c);
    for f in &folds {
        if let Some(j) = jump_at(&jumps, f.omega, f.period, 1.5) {
            matched += 1;
            out.push(format!(
                "The {} jumps at the fold at {} (period-{} branch).",
                if j.direction == crate::sweep::Direction::Up {
                    "run-up"
                } else {
                    "run-down"
                },
                at(f),
                f.period
            ));
        }
    }
    out.extend(band_ends(c, points, &at));
    if folds.len() > matched {
        out.push(format!(
            "{} of the {} folds that end a stable part lie at no jump of the speed sweep: the sweep is on another attractor there.",
            folds.len() - matched,
            folds.len()
        ));
    }
    out
}

/// For every non-periodic band of the run-up and run-down (two or more
/// consecutive non-periodic points), the located bifurcation nearest each
/// end within 1.5 grid spacings: "the run-up's non-periodic band 5,320 –
/// 6,130 rpm begins at the fold at 5,292 rpm and ends at ...".
fn band_ends(
    c: &crate::results::continuation::ContinuationReport,
    points: &[crate::results::sweep::PointRow],
    at: &dyn Fn(&crate::results::continuation::BifurcationRecord) -> String,
) -> Vec<String> {
    let omega = |p: &crate::results::sweep::PointRow| p.point.omega.unwrap_or(p.value);
    let bad = |p: &crate::results::sweep::PointRow| {
        !p.point.class.is_periodic() && p.point.class != crate::sweep::PointClass::Failed
    };
    let mut out = vec![];
    let mut i = 0;
    while i < points.len() {
        if !bad(&points[i]) {
            i += 1;
            continue;
        }
        let mut j = i;
        while j + 1 < points.len()
            && points[j + 1].direction == points[i].direction
            && bad(&points[j + 1])
        {
            j += 1;
        }
        if j > i {
            let (first, last) = (&points[i], &points[j]);
            let spacing = (omega(&points[i + 1]) - omega(first)).abs();
            let nearest = |w: f64| {
                c.bifurcations
                    .iter()
                    .filter(|b| (b.omega - w).abs() <= 1.5 * spacing)
                    .min_by(|a, b| (a.omega - w).abs().total_cmp(&(b.omega - w).abs()))
            };
            let end = |w: f64, edge: bool| match nearest(w) {
                Some(b) => format!("the {} at {} (period {})", b.kind.name(), at(b), b.period),
                None if edge => "the end of the swept range".into(),
                None => "no located bifurcation (a crisis, or an orbit not continued)".into(),
            };
            let starts_run = i == 0 || points[i - 1].direction != first.direction;
            let ends_run = j + 1 == points.len() || points[j + 1].direction != first.direction;
            let show = |p: &crate::results::sweep::PointRow| match p.point.rpm {
                Some(r) => format!("{} rpm", rpm(r)),
                None => format!("Omega {:.4}", omega(p)),
            };
            out.push(format!(
                "The {}'s non-periodic band {} – {} begins at {} and ends at {}.",
                if first.direction == crate::sweep::Direction::Up {
                    "run-up"
                } else {
                    "run-down"
                },
                show(first),
                show(last),
                end(omega(first), starts_run),
                end(omega(last), ends_run)
            ));
        }
        i = j + 1;
    }
    out
}

/// The speed sweep of the same pair in the report, if any.
fn same_pair_speed_sweep<'a>(
    set: &ResultSet,
    sets: &'a [ResultSet],
) -> Option<(
    &'a crate::results::sweep::SweepSummary,
    &'a [crate::results::sweep::PointRow],
)> {
    sets.iter().find_map(|s| {
        let (sum, points) = s.sweep()?;
        (s.is_speed_sweep() && s.parameters().dimensionless == set.parameters().dimensionless)
            .then_some((sum, points))
    })
}

/// What a transient run says: its peak and where, against the steady worst
/// case over the same speeds (with a speed sweep of the same pair), the ramp
/// family ("pass it faster than"), and the time spent in each steady regime.
fn runup_findings(set: &ResultSet, sets: &[ResultSet]) -> Vec<String> {
    let Some(RunupResults { report, cycles }) = set.get::<RunupResults>() else {
        return vec![];
    };
    let mut out = vec![format!(
        "Peak dynamic factor during the run {:.2} at {} rpm (t = {:.2} s); contact lost in {:.0} % of the mesh cycles.",
        report.peak.dynamic_factor,
        rpm(report.peak.rpm),
        report.peak.time_s,
        100.0 * report.contact_loss_share
    )];
    if let Some(i) = report.inertia_torque_share {
        out.push(format!(
            "The inertia torque of the steepest ramp is {:.1} % of the gear torque; the model leaves it out of the transmitted load{}.",
            100.0 * i,
            if i > crate::results::runup::INERTIA_SHARE_WARN { " — too fast a ramp for that assumption" } else { "" }
        ));
    }
    if !report.ramps.is_empty() {
        let list: Vec<String> = report
            .ramps
            .iter()
            .map(|r| {
                format!(
                    "{} s: {:.2} at {} rpm",
                    sig(r.time_s, 3),
                    r.peak.dynamic_factor,
                    rpm(r.peak.rpm)
                )
            })
            .collect();
        out.push(format!(
            "Peak dynamic factor by ramp time — {}.",
            list.join("; ")
        ));
    }
    let Some((_, points)) = same_pair_speed_sweep(set, sets) else {
        return out;
    };
    let (lo, hi) = cycles
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
            (a.min(c.rpm), b.max(c.rpm))
        });
    let steady = points
        .iter()
        .filter(|p| p.point.rpm.is_some_and(|r| r >= lo && r <= hi))
        .filter_map(|p| Some((p.point.dynamic_factor?, p.point.rpm?)))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((df, at)) = steady {
        out.push(format!(
            "The steady sweep's worst dynamic factor over the same speeds is {df:.2} at {} rpm: the run's peak is {:.0} % of it.",
            rpm(at),
            100.0 * report.peak.dynamic_factor / df
        ));
    }
    // Time in each steady regime: the run's time at speeds whose nearest
    // run-up sweep point has that class.
    let up: Vec<&crate::results::sweep::PointRow> = points
        .iter()
        .filter(|p| p.direction == crate::sweep::Direction::Up && p.point.rpm.is_some())
        .collect();
    if up.is_empty() {
        return out;
    }
    let mut time: BTreeMap<String, f64> = BTreeMap::new();
    let mut prev_t = 0.0;
    for c in cycles {
        let near = up
            .iter()
            .min_by(|a, b| {
                (a.point.rpm.unwrap_or(0.0) - c.rpm)
                    .abs()
                    .total_cmp(&(b.point.rpm.unwrap_or(0.0) - c.rpm).abs())
            })
            .expect("not empty");
        *time.entry(near.point.class.to_string()).or_default() += c.time_s - prev_t;
        prev_t = c.time_s;
    }
    let list: Vec<String> = time.iter().map(|(k, t)| format!("{k} {t:.2} s")).collect();
    out.push(format!(
        "Time spent at speeds of each steady (run-up) regime: {}.",
        list.join(", ")
    ));
    out
}

/// The decision record's statements about the design boundaries, for the
/// boundary study's findings when the record is not a robust study's
/// (whose design answer states them).
pub(super) fn boundary_statements(sets: &[ResultSet]) -> Vec<String> {
    match super::decision::Decision::of(sets, load_limit(sets)) {
        Some(d) if d.band.is_none() && d.required_rpm.is_none() => d.boundary_statements(),
        _ => vec![],
    }
}

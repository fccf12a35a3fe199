//! # The decision record: one design answer behind every statement
//!
//! Owns `decision.json` (schema in docs/decision.md): the answer of a
//! report computed once from all its result sets, and the only source of
//! the verdict lines, the operating-speed chart's rows and the design
//! answers among the findings, so that no two statements of a report
//! disagree about the safe speeds or the backlash band.
//!
//! ## How the answer is made
//! * **Certified speeds.** With a robust design study in the report: the
//!   re-verified stable window of its best band (every case of the band and
//!   the uncertain inputs, every start), each end that meets a failure
//!   *located* by bisection in the robust run
//!   ([`crate::optimise::robust::locate_edge`], default tolerance
//!   [`EDGE_TOLERANCE_RPM`]), never a grid step. Without one: the nominal
//!   speed sweep's safe speeds in both directions, each end at the located
//!   bifurcation of the continuation inside the grid cell when the report
//!   has one, else at the cell's middle with half the cell as its
//!   tolerance ("not located", said so).
//! * **The band to specify** comes only from the design variables of the
//!   robust study; uncertain inputs (damping, ...) are never
//!   recommendations. A design below the ISO/TR 10064-2 minimum backlash
//!   is never called recommended.
//! * **Infeasible is an answer**: the certified part of the required
//!   window, what fails beyond it (motion, start, share of failing starts
//!   in the failing case: below one a coexisting attractor, not the case's
//!   only motion), and
//!   each lever's computed effect on the failure speed (the robust run's
//!   [`crate::optimise::robust::levers`]); the lever is the one that moves
//!   it most, and a lever whose failure speeds lie within two edge
//!   tolerances "does not move it".
//! * **How sure**: cases, starts, the speed step of the checks, the edge
//!   tolerance and the margin from the certified set to the nearest located
//!   failure.

use super::content::{ContinuationResults, RobustResults};
use super::format::{rpm, sig};
use super::sections::boundaries::BoundariesResults;
use super::verdict::{Band, Verdict};
use super::ResultSet;
use crate::optimise::robust::{LeverEffect, LocatedEdge, Side, EDGE_TOLERANCE_RPM};
use crate::results::robust::RobustReport;
use crate::results::sweep::PointRow;
use serde::{Deserialize, Serialize};

mod text;

pub use text::{lever_value_text, words};
use text::{verdict_lines, warnings};

/// `decision.json`'s schema name and version.
pub const DECISION_SCHEMA: &str = "gearchaos.decision/1";

/// The file the record is written to, in the report folder.
pub const DECISION_FILE: &str = "decision.json";

/// The most words the verdict may take.
pub const VERDICT_WORDS: usize = 80;

/// The unit of the speeds of the record: rpm for a study with physical
/// scales (every robust study), else the dimensionless Omega.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpeedUnit {
    /// Pinion speed, rpm (the `*_rpm` fields are rpm).
    Rpm,
    /// Omega = w_mesh / w_n (the `*_rpm` fields hold Omega).
    Omega,
}

impl SpeedUnit {
    /// One speed with its unit.
    pub fn value(self, x: f64) -> String {
        match self {
            SpeedUnit::Rpm => format!("{} rpm", rpm(x)),
            SpeedUnit::Omega => format!("Omega {}", sig(x, 4)),
        }
    }

    /// A range with its unit, written once when its ends show alike.
    pub fn range(self, (a, b): (f64, f64)) -> String {
        match self {
            SpeedUnit::Rpm => rpm_range((a, b)),
            SpeedUnit::Omega if sig(a, 4) == sig(b, 4) => format!("Omega {}", sig(a, 4)),
            SpeedUnit::Omega => format!("Omega {}–{}", sig(a, 4), sig(b, 4)),
        }
    }
}

/// How an edge of a safe interval was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EdgeBasis {
    /// Bisected between a holding and a failing speed (every case, start).
    Bisection,
    /// A located bifurcation of the continuation inside the grid cell.
    Bifurcation,
    /// The middle of the grid cell: not located.
    GridCell,
    /// The end of the required window (the checks start or end there).
    WindowEnd,
    /// The end of the scanned range (nothing failed before it).
    ScanEnd,
}

/// One end of a safe interval.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Edge {
    /// Where, rpm.
    pub rpm: f64,
    /// How far the true end may lie from `rpm`, rpm (0 at a window or scan
    /// end).
    pub tolerance_rpm: f64,
    /// How it was found.
    pub basis: EdgeBasis,
    /// What limits the speeds beyond it, in words (e.g. "period-1 at
    /// dynamic factor 6.23 from the kick -1.5 start").
    pub limit: String,
    /// The evidence: study and what of it.
    pub evidence: String,
}

/// A safe speed interval with its located ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Lower end.
    pub lower: Edge,
    /// Upper end.
    pub upper: Edge,
}

impl Interval {
    /// `a–b rpm` (or `Omega a–b`) as the report writes it.
    pub fn text(&self, unit: SpeedUnit) -> String {
        unit.range((self.lower.rpm, self.upper.rpm))
    }
}

/// The band to specify, or why there is none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BandAnswer {
    /// The study key (a design variable of the robust study).
    pub key: String,
    /// The band `(lo, hi)` in the key's unit (None: no band keeps the
    /// required window).
    pub band: Option<(f64, f64)>,
    /// The search box of the key, its unit.
    pub searched: (f64, f64),
    /// The band in words.
    pub text: String,
    /// The least total backlash by ISO/TR 10064-2, µm, when known.
    pub iso_minimum_um: Option<f64>,
    /// Whether the band is recommended (feasible, re-verified, not below
    /// the ISO minimum).
    pub recommended: bool,
    /// Whether the best band sits on a bound of the search box.
    pub on_bound: bool,
    /// Other bands searched whose worst-case dynamic factor ties the best's.
    pub ties: usize,
    /// Bands searched.
    pub searched_designs: usize,
    /// The best band's worst-case dynamic factor.
    pub worst_dynamic_factor: f64,
}

/// One lever and what it does to the failure speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Lever {
    /// The study key.
    pub key: String,
    /// `design` or `uncertain`.
    pub role: String,
    /// Values tried (the key's unit).
    pub values: Vec<f64>,
    /// Failure speed at each value, rpm (None: holds to the scan end).
    pub failure_rpm: Vec<Option<f64>>,
    /// Whether it moves the failure by more than two edge tolerances.
    pub moves: bool,
    /// The largest change of the failure speed, rpm.
    pub span_rpm: f64,
}

/// What fails beyond the certified speeds inside the required window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// The first failing speed found, rpm.
    pub rpm: f64,
    /// The fold at which the failing orbit is born, rpm: its branch
    /// continued down in speed from the failing check, in its case (None:
    /// not periodic, or no fold met).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub born_at_fold_rpm: Option<f64>,
    /// The motion, in words.
    pub motion: String,
    /// The case (values of the design variables and uncertain inputs).
    pub case: Vec<(String, f64)>,
    /// The start that reached it.
    pub start: String,
    /// Share of the checks failing there (cases x starts), when located.
    pub share: Option<f64>,
    /// Share of the starts failing there in the failing case, when
    /// located: below one a coexisting attractor (a basin share), at one
    /// the case's only motion there.
    pub share_in_case: Option<f64>,
    /// Share of the starts of a basin study in the failing case at the
    /// failing speed that end on a bad attractor (None: not run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub basin_share: Option<f64>,
    /// The mechanism in words.
    pub mechanism: String,
    /// The mechanism in the verdict's few words.
    pub short: String,
}

/// How sure the answer is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sureness {
    /// What the certified speeds hold for, in words.
    pub sampled: String,
    /// Cases judged per speed.
    pub cases: usize,
    /// Starts per case and speed.
    pub starts: usize,
    /// Speed step of the checks, rpm.
    pub speed_step_rpm: f64,
    /// Tolerance of the located edges, rpm.
    pub edge_tolerance_rpm: f64,
    /// Distance from the required window to the nearest located failure,
    /// rpm (negative: the failure lies inside the required window).
    pub margin_rpm: Option<f64>,
    /// The one direction a nominal sweep ran (`run-up` or `run-down`);
    /// none when it ran both ways (or for a certified record).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub one_way: Option<String>,
}

/// A row of the operating-speed chart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChartRow {
    /// Row label.
    pub label: String,
    /// Bands `(from, to, verdict)`, rpm.
    pub bands: Vec<(f64, f64, Verdict)>,
}

/// `decision.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    /// [`DECISION_SCHEMA`].
    pub schema: String,
    /// What "safe" means here.
    pub criterion: String,
    /// The unit of every speed of the record.
    pub unit: SpeedUnit,
    /// The required operating window, rpm.
    pub required_rpm: Option<(f64, f64)>,
    /// The study behind the certified speeds.
    pub certified_by: String,
    /// The certified safe speeds.
    pub safe: Vec<Interval>,
    /// Whether the certified speeds cover the required window.
    pub covers_required: Option<bool>,
    /// The nominal pair's safe speeds (speed sweep, both directions), when
    /// the report has a sweep and the certificate is another study's.
    pub nominal: Vec<Interval>,
    /// The speed sweep behind the nominal intervals.
    pub nominal_by: Option<String>,
    /// The band to specify.
    pub band: Option<BandAnswer>,
    /// What fails beyond the certified speeds.
    pub failure: Option<Failure>,
    /// Each lever's effect on the failure speed.
    pub levers: Vec<Lever>,
    /// How sure.
    pub sureness: Sureness,
    /// The chart's rows.
    pub chart: Vec<ChartRow>,
    /// How far to trust this: the model's and the evidence's own warnings.
    pub warnings: Vec<String>,
    /// How the design boundaries of the report move the edges of the safe
    /// speeds (a boundary study's curve through an edge's bifurcation).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boundaries: Vec<BoundaryMove>,
    /// The verdict, line by line.
    pub verdict: Vec<String>,
}

/// One end of an arc of a boundary curve from an edge of the safe speeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoundaryEnd {
    /// The second parameter there.
    pub value: f64,
    /// The speed there (the record's unit).
    pub speed: f64,
    /// The codimension-two point that ends the arc (`cusp`, ...; None: the
    /// curve's own end).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub special: Option<String>,
    /// Why the trace stopped there, when the arc ends at the curve's own
    /// end inside the box (its step budget, a corrector failure).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped: Option<String>,
}

/// How a curve of a boundary study moves one edge of the safe speeds over
/// its second parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoundaryMove {
    /// The edge's speed (the record's unit).
    pub edge: f64,
    /// The bifurcation at the edge (`fold`, `period-doubling`, ...).
    pub kind: String,
    /// The second parameter's study key.
    pub key: String,
    /// Its value where the edge was found (the boundary study's).
    pub at: f64,
    /// Where the edge goes: the end of each arc of the curves from the
    /// edge to the curve's end or to its first codimension-two point.
    pub ends: Vec<BoundaryEnd>,
    /// The least and greatest speed along those curves.
    pub speeds: (f64, f64),
    /// Whether the edge moves by more than the edge's own tolerance (at
    /// least 1e-6 of it).
    pub moves: bool,
    /// The boundary study.
    pub study: String,
}

/// A key in words: the last part of its dotted name with its unit.
fn key_words(key: &str) -> String {
    match key {
        "mesh.total_backlash_um" => "total backlash".into(),
        "mesh.half_backlash_mm" => "half backlash".into(),
        "mesh.damping_ratio" => "mesh damping ratio".into(),
        "model.zeta" => "damping ratio zeta".into(),
        "mesh.stiffness_n_per_m" => "mesh stiffness".into(),
        "transmission_error.amplitude_um" => "transmission-error amplitude".into(),
        "load.pinion_torque_nm" => "pinion torque".into(),
        k => k.rsplit('.').next().unwrap_or(k).replace('_', " "),
    }
}

/// `x` to 3 significant digits without trailing zeros (0.03, not 0.0300).
fn short(x: f64) -> String {
    let s = sig(x, 3);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A value of `key` in words with its unit.
fn value_words(key: &str, v: f64) -> String {
    match key {
        "mesh.total_backlash_um" => format!("{v:.0} µm"),
        "mesh.half_backlash_mm" => format!("{} mm", short(v)),
        "mesh.stiffness_n_per_m" => format!("{v:.3e} N/m"),
        "transmission_error.amplitude_um" => format!("{} µm", short(v)),
        "load.pinion_torque_nm" => format!("{v:.0} N m"),
        _ => short(v),
    }
}

/// A range of `key` in words, written once when its ends are equal.
fn range_words(key: &str, (a, b): (f64, f64)) -> String {
    let (x, y) = (value_words(key, a), value_words(key, b));
    if x == y {
        x
    } else {
        let unit = |s: &str| {
            s.split_once(' ')
                .map(|(n, u)| (n.to_string(), u.to_string()))
        };
        match (unit(&x), unit(&y)) {
            (Some((n, u)), Some((m, w))) if u == w => format!("{n}–{m} {u}"),
            _ => format!("{x}–{y}"),
        }
    }
}

/// An rpm range, written once when its ends round alike.
fn rpm_range((a, b): (f64, f64)) -> String {
    if rpm(a) == rpm(b) {
        format!("{} rpm", rpm(a))
    } else {
        format!("{}–{} rpm", rpm(a), rpm(b))
    }
}

impl Decision {
    /// The record of a report's result sets, or None when the report has
    /// neither a speed sweep nor a robust study (no speed answer to give).
    pub fn of(sets: &[ResultSet], limit: f64) -> Option<Decision> {
        let robust = sets.iter().find_map(|s| s.get::<RobustResults>());
        let sweep = sets
            .iter()
            .find(|s| s.is_speed_sweep())
            .and_then(|s| s.sweep().map(|(sum, pts)| (s.study(), sum, pts)));
        let unit = match (robust, sweep) {
            (Some(_), _) => SpeedUnit::Rpm,
            (None, Some((_, _, pts))) if pts.iter().all(|p| p.point.rpm.is_some()) => {
                SpeedUnit::Rpm
            }
            (None, Some(_)) => SpeedUnit::Omega,
            (None, None) => return None,
        };
        let bifurcations = continuation_speeds(sets, unit);
        let nominal = sweep
            .map(|(study, _, pts)| sweep_intervals(study, pts, limit, &bifurcations, unit))
            .unwrap_or_default();
        let mut d = match robust {
            Some(r) => robust_decision(&r.0, nominal),
            None => {
                let (study, _, pts) = sweep?;
                let set = sets.iter().find(|s| s.study() == study);
                let rating = set
                    .and_then(|s| s.parameters().rating.as_ref())
                    .filter(|_| super::verdict::rated(pts));
                sweep_decision(study, pts, limit, rating, nominal)
            }
        };
        d.unit = unit;
        d.nominal_by = sweep.map(|s| s.0.to_string());
        d.chart = chart_rows(&d, sweep.map(|s| s.2), limit, sets);
        d.warnings = warnings(&d, sets, robust.map(|r| &r.0), sweep.map(|s| s.2));
        d.boundaries = boundary_moves(&d, sets);
        d.verdict = verdict_lines(&d);
        Some(d)
    }

    /// The nominal speed sweep's safe intervals: the certified ones when
    /// the sweep is the certificate, else [`Decision::nominal`].
    pub fn nominal_intervals(&self) -> &[Interval] {
        if self.required_rpm.is_some() {
            &self.nominal
        } else {
            &self.safe
        }
    }

    /// The verdict as one paragraph of lines.
    pub fn verdict_text(&self) -> String {
        self.verdict.join("\n")
    }
}

/// Every located bifurcation of the report's continuations: (rpm, bracket
/// in rpm, words).
fn continuation_speeds(sets: &[ResultSet], unit: SpeedUnit) -> Vec<(f64, f64, String)> {
    let mut out = vec![];
    // A boundary study's own one-parameter continuation locates the same
    // bifurcations (at its second parameter's study value).
    let records = sets.iter().filter_map(|s| {
        s.get::<ContinuationResults>()
            .map(|c| &c.0)
            .or_else(|| s.get::<BoundariesResults>().map(|b| &b.0.continuation))
    });
    for c in records {
        for b in &c.bifurcations {
            let at = match unit {
                SpeedUnit::Rpm => b.rpm,
                SpeedUnit::Omega => Some(b.omega),
            };
            let Some(r) = at else { continue };
            if !b.located {
                continue;
            }
            // The bracket is in the continued parameter: in rpm by the
            // ratio of rpm to that parameter at the point.
            let per = if b.value != 0.0 { r / b.value } else { 0.0 };
            out.push((
                r,
                (b.bracket * per).abs(),
                format!(
                    "the {} at {} (period {}, {})",
                    b.kind.name(),
                    unit.value(r),
                    b.period,
                    c.study
                ),
            ));
        }
    }
    out
}

/// The nominal sweep's safe intervals (both directions together), each
/// end at a located bifurcation inside its grid cell, else the cell's
/// middle.
fn sweep_intervals(
    study: &str,
    points: &[PointRow],
    limit: f64,
    bifurcations: &[(f64, f64, String)],
    unit: SpeedUnit,
) -> Vec<Interval> {
    let judged = super::verdict::both_points(points, limit);
    let n = judged.len();
    let mut out = vec![];
    let edge_between = |a: usize, b: usize, what: Verdict| -> Edge {
        let (xa, xb) = (judged[a].0, judged[b].0);
        let (lo, hi) = (xa.min(xb), xa.max(xb));
        let limit = format!("{} beyond", what.name());
        match bifurcations
            .iter()
            .filter(|(r, _, _)| *r >= lo && *r <= hi)
            .min_by(|p, q| (p.0 - xa).abs().total_cmp(&(q.0 - xa).abs()))
        {
            Some((r, tol, words)) => Edge {
                rpm: *r,
                tolerance_rpm: 0.5 * tol,
                basis: EdgeBasis::Bifurcation,
                limit,
                evidence: words.clone(),
            },
            None => Edge {
                rpm: 0.5 * (lo + hi),
                tolerance_rpm: 0.5 * (hi - lo),
                basis: EdgeBasis::GridCell,
                limit,
                evidence: format!("{study}: grid cell {}, not located", unit.range((lo, hi))),
            },
        }
    };
    let scan_end = |i: usize| Edge {
        rpm: judged[i].0,
        tolerance_rpm: 0.0,
        basis: EdgeBasis::ScanEnd,
        limit: "the end of the swept range".into(),
        evidence: format!("{study}: the sweep's end"),
    };
    let mut i = 0;
    while i < n {
        if judged[i].1 != Verdict::Safe {
            i += 1;
            continue;
        }
        let start = i;
        while i + 1 < n && judged[i + 1].1 == Verdict::Safe {
            i += 1;
        }
        let lower = if start == 0 {
            scan_end(0)
        } else {
            edge_between(start, start - 1, judged[start - 1].1)
        };
        let upper = if i + 1 == n {
            scan_end(i)
        } else {
            edge_between(i, i + 1, judged[i + 1].1)
        };
        out.push(Interval { lower, upper });
        i += 1;
    }
    out
}

/// A robust failure's motion in words.
fn motion_words(class: &str, df: Option<f64>) -> String {
    match df {
        Some(d) => format!("{class} at dynamic factor {}", sig(d, 3)),
        None => class.to_string(),
    }
}

fn robust_decision(r: &RobustReport, nominal: Vec<Interval>) -> Decision {
    let spec = &r.settings;
    let rs = spec.robust.as_ref();
    let required = rs.map(|x| x.required_rpm);
    let scan = rs.map_or((0.0, 0.0), |x| x.scan_rpm);
    let v = &r.verification;
    let edge_of = |side: Side| r.edges.iter().find(|e| e.side == side);
    let located = |e: &LocatedEdge| {
        let f = e.failure.as_ref();
        Edge {
            rpm: e.stable_rpm,
            tolerance_rpm: (e.failing_rpm - e.stable_rpm).abs(),
            basis: EdgeBasis::Bisection,
            limit: f.map_or_else(
                || "a failing check".into(),
                |f| {
                    format!(
                        "{} from the {} start",
                        motion_words(&f.class.to_string(), f.dynamic_factor),
                        f.start
                    )
                },
            ),
            evidence: format!(
                "{}: bisected on the re-verification's {} cases x {} starts",
                r.study, v.scenarios, v.starts
            ),
        }
    };
    let plain = |rpm: f64, basis: EdgeBasis, limit: &str| Edge {
        rpm,
        tolerance_rpm: 0.0,
        basis,
        limit: limit.into(),
        evidence: format!("{}: re-verification grid", r.study),
    };
    let end_or = |side: Side, x: f64| match edge_of(side) {
        Some(e) => located(e),
        None if (side == Side::Upper && x >= scan.1 - 1e-6)
            || (side == Side::Lower && x <= scan.0 + 1e-6) =>
        {
            plain(x, EdgeBasis::ScanEnd, "the end of the scanned range")
        }
        None => plain(x, EdgeBasis::WindowEnd, "not checked beyond"),
    };
    let mut safe = vec![];
    if let Some((a, b)) = v.window {
        safe.push(Interval {
            lower: end_or(Side::Lower, a),
            upper: end_or(Side::Upper, b),
        });
    } else if let Some((a, b)) = v.partial_window {
        safe.push(Interval {
            lower: plain(
                a,
                EdgeBasis::WindowEnd,
                "the checks start at the required window",
            ),
            upper: end_or(Side::Upper, b),
        });
    }
    let covers = required.map(|(lo, hi)| {
        safe.iter()
            .any(|i| i.lower.rpm <= lo + 1e-6 && i.upper.rpm >= hi - 1e-6)
    });
    let minimum = spec.min_backlash.as_ref().map(|m| m.total_um);
    let band = spec
        .space
        .vars
        .iter()
        .zip(r.best.design.centres.iter().zip(&r.best.design.widths))
        .next()
        .map(|(var, (&c, &w))| {
            let b = (c - 0.5 * w, c + 0.5 * w);
            let key = var.key();
            let total_um = match key {
                "mesh.total_backlash_um" => Some(b.0),
                "mesh.half_backlash_mm" => Some(2e3 * b.0),
                _ => None,
            };
            let below = matches!((total_um, minimum), (Some(t), Some(m)) if t < m - 1e-6);
            let on_bound = (c - var.min).abs() <= 1e-6 * var.max.abs().max(1.0)
                || (c - var.max).abs() <= 1e-6 * var.max.abs().max(1.0);
            let feasible = covers == Some(true) && r.status == crate::optimise::Status::Verified;
            BandAnswer {
                key: key.into(),
                band: feasible.then_some(b),
                searched: (var.min, var.max),
                text: format!("{} {}", key_words(key), range_words(key, b)),
                iso_minimum_um: minimum,
                recommended: feasible && !below,
                on_bound,
                ties: r.ties,
                searched_designs: r.evaluations,
                worst_dynamic_factor: r.best.worst_dynamic_factor,
            }
        });
    let failure = edge_of(Side::Upper)
        .and_then(|e| e.failure.as_ref().map(|f| (e, f)))
        .map(|(e, f)| {
            failure_of(
                spec,
                e.failing_rpm,
                Some((e.failing_share, e.share_in_case)),
                f,
                e.origin.as_ref(),
                e.basin.as_ref(),
            )
        })
        .or_else(|| {
            v.first_failure
                .as_ref()
                .map(|f| failure_of(spec, f.rpm, None, f, None, None))
        });
    let tol = r
        .edges
        .first()
        .map_or(EDGE_TOLERANCE_RPM, |e| e.tolerance_rpm);
    let levers = r.levers.iter().map(|l| lever_of(l, scan.1, tol)).collect();
    // The widest step of the re-verification's grid inside the required
    // window (the grid is the scan's speeds plus the window's ends).
    let step = rs.map_or(0.0, |x| {
        let (lo, hi) = x.required_rpm;
        let g = crate::optimise::robust::speed_grid(x, 2);
        g.windows(2)
            .filter(|w| w[1] > lo && w[0] < hi)
            .map(|w| w[1].min(hi) - w[0].max(lo))
            .fold(0.0, f64::max)
    });
    // Signed distance from the required window to the nearest located
    // failure (negative: the failure lies inside the window).
    let margin = required.and_then(|(lo, hi)| {
        r.edges
            .iter()
            .map(|e| match e.side {
                Side::Upper => e.failing_rpm - hi,
                Side::Lower => lo - e.failing_rpm,
            })
            .reduce(f64::min)
    });
    Decision {
        schema: DECISION_SCHEMA.into(),
        unit: SpeedUnit::Rpm,
        criterion: criterion(spec),
        required_rpm: required,
        certified_by: r.study.clone(),
        safe,
        covers_required: covers,
        nominal,
        nominal_by: None,
        band,
        failure,
        levers,
        sureness: Sureness {
            sampled: format!("every case and start of {}'s re-verification", r.study),
            cases: v.scenarios,
            starts: v.starts,
            speed_step_rpm: step,
            edge_tolerance_rpm: tol,
            margin_rpm: margin,
            one_way: None,
        },
        chart: vec![],
        warnings: vec![],
        boundaries: vec![],
        verdict: vec![],
    }
}

/// What "safe" means for a design study.
fn criterion(spec: &crate::optimise::OptimiseSpec) -> String {
    let mut c = "periodic".to_string();
    if let Some(l) = spec.objective.max_dynamic_factor {
        c.push_str(&format!(", dynamic factor ≤ {}", sig(l, 3)));
    }
    if let Some(r) = &spec.rating {
        c.push_str(&format!(", {r}"));
    }
    c
}

fn failure_of(
    spec: &crate::optimise::OptimiseSpec,
    at: f64,
    shares: Option<(f64, f64)>,
    f: &crate::optimise::robust::RobustFailure,
    origin: Option<&crate::optimise::robust::OrbitOrigin>,
    basin: Option<&crate::optimise::robust::EdgeBasin>,
) -> Failure {
    let mut case: Vec<(String, f64)> = spec
        .space
        .vars
        .iter()
        .zip(&f.scenario.values)
        .map(|(v, x)| (v.key().to_string(), *x))
        .collect();
    if let Some(rs) = &spec.robust {
        case.extend(
            rs.uncertain
                .iter()
                .zip(&f.scenario.uncertain)
                .map(|(u, x)| (u.knob.name().to_string(), *x)),
        );
    }
    let motion = motion_words(&f.class.to_string(), f.dynamic_factor);
    let start = &f.start;
    // Where the orbit exists, when its continuation found its fold.
    let born = origin.and_then(|o| o.fold_rpm);
    let (born_long, born_short) = born.map_or((String::new(), String::new()), |b| {
        (
            format!(
                ", an orbit born at the fold at {} rpm (continued down in speed from the failing check, in its case)",
                rpm(b)
            ),
            format!("born at {} rpm, ", rpm(b)),
        )
    });
    // The failing case's own basin study, when it ran.
    let basin_long = basin.map_or(String::new(), |b| {
        format!(
            "; a basin study there ({} starts: equilibrium, kicks, {} random in ±{} b of X and X', both neighbouring speeds' continuations) ends {:.0} % of them on bad attractors ({} attractors found)",
            b.starts,
            b.random_starts,
            b.box_b,
            100.0 * b.bad_share,
            b.attractors
        )
    });
    let (mechanism, short) = match shares {
        Some((all, case)) if case < 1.0 => (
            format!(
                "a coexisting attractor ({motion}){born_long} reached from the {start} start; in that case {:.0} % of the starts reach it, over all cases {:.1} % of the checks{basin_long}",
                100.0 * case,
                100.0 * all
            ),
            // The verdict's few words: where the orbit exists and how much
            // of the start box it takes say more than which start found it
            // (the findings name the start).
            match (born, basin) {
                (Some(_), Some(b)) => format!(
                    "a coexisting {motion} ({born_short}basin {:.0} %)",
                    100.0 * b.bad_share
                ),
                (Some(_), None) => format!(
                    "a coexisting {motion} ({born_short}{:.1} % of checks)",
                    100.0 * all
                ),
                (None, _) => format!(
                    "a coexisting {motion} ({start} start, {:.1} % of checks)",
                    100.0 * all
                ),
            },
        ),
        Some(_) => (
            format!("{motion} from every start in that case"),
            format!("{motion} from every start in one case"),
        ),
        None => (
            format!("{motion} from the {start} start (not located)"),
            format!("{motion} ({start} start)"),
        ),
    };
    Failure {
        rpm: at,
        born_at_fold_rpm: born,
        motion,
        case,
        start: f.start.clone(),
        share: shares.map(|s| s.0),
        share_in_case: shares.map(|s| s.1),
        basin_share: basin.map(|b| b.bad_share),
        mechanism,
        short,
    }
}

fn lever_of(l: &LeverEffect, scan_hi: f64, tol: f64) -> Lever {
    let span = l.span_rpm(scan_hi);
    Lever {
        key: l.key.clone(),
        role: l.role.clone(),
        values: l.values.clone(),
        failure_rpm: l.failure_rpm.clone(),
        moves: span > 2.0 * tol,
        span_rpm: span,
    }
}

fn sweep_decision(
    study: &str,
    points: &[PointRow],
    limit: f64,
    rating: Option<&crate::rating::RatingSheet>,
    nominal: Vec<Interval>,
) -> Decision {
    let n = points
        .iter()
        .filter(|p| p.direction == crate::sweep::Direction::Up)
        .count()
        .max(points.len().min(1));
    let xs: Vec<f64> = super::verdict::both_points(points, limit)
        .iter()
        .map(|p| p.0)
        .collect();
    let step = match (xs.first(), xs.last()) {
        (Some(a), Some(b)) if xs.len() > 1 => (b - a) / (xs.len() - 1) as f64,
        _ => 0.0,
    };
    let worst_tol = nominal
        .iter()
        .flat_map(|i| [&i.lower, &i.upper])
        .map(|e| e.tolerance_rpm)
        .fold(0.0, f64::max);
    let ran = |d: crate::sweep::Direction| points.iter().any(|p| p.direction == d);
    let one_way = match (
        ran(crate::sweep::Direction::Up),
        ran(crate::sweep::Direction::Down),
    ) {
        (true, false) => Some("run-up".to_string()),
        (false, true) => Some("run-down".to_string()),
        _ => None,
    };
    Decision {
        schema: DECISION_SCHEMA.into(),
        unit: SpeedUnit::Rpm,
        criterion: match rating {
            Some(r) => format!(
                "periodic, S_H ≥ {} and S_F ≥ {} by ISO 6336 with the nonlinear dynamic load",
                r.required[0], r.required[1]
            ),
            None => format!("periodic, dynamic factor ≤ {}", sig(limit, 3)),
        },
        required_rpm: None,
        certified_by: study.into(),
        safe: nominal,
        covers_required: None,
        nominal: vec![],
        nominal_by: None,
        band: None,
        failure: None,
        levers: vec![],
        sureness: Sureness {
            sampled: match &one_way {
                None => format!(
                    "the nominal pair of {study}, one start per speed and direction (run-up, run-down)"
                ),
                Some(w) => format!("the nominal pair of {study}, one start per speed ({w} only)"),
            },
            cases: 1,
            starts: if n > 0 && one_way.is_none() { 2 } else { 1 },
            speed_step_rpm: step,
            edge_tolerance_rpm: worst_tol,
            margin_rpm: None,
            one_way,
        },
        chart: vec![],
        warnings: vec![],
        boundaries: vec![],
        verdict: vec![],
    }
}

/// The chart rows from the record: the certified speeds (painted safe
/// only there; the rest of the required window avoid), then the nominal
/// sweep's rows and ISO's.
fn chart_rows(
    d: &Decision,
    sweep: Option<&[PointRow]>,
    limit: f64,
    sets: &[ResultSet],
) -> Vec<ChartRow> {
    let mut rows = vec![];
    if let Some((lo, hi)) = d.required_rpm {
        // Painted safe: each certified interval whole (it may reach beyond
        // the required window); avoid: the rest of the required window.
        let mut bands: Vec<Band> = vec![];
        let mut at = lo;
        for i in &d.safe {
            let (a, b) = (i.lower.rpm, i.upper.rpm);
            if b <= a || b < lo || a > hi {
                continue;
            }
            if a > at {
                bands.push((at, a, Verdict::Avoid));
            }
            bands.push((a, b, Verdict::Safe));
            at = at.max(b);
        }
        if at < hi {
            bands.push((at, hi, Verdict::Avoid));
        }
        rows.push(ChartRow {
            label: "certified (every case, start)".into(),
            bands,
        });
    }
    if let Some(points) = sweep {
        for (label, mut bands) in super::verdict::sweep_rows(points, limit) {
            if label == "both directions" {
                snap_to_edges(&mut bands, d.nominal_intervals());
            }
            rows.push(ChartRow {
                label: format!("nominal: {label}"),
                bands,
            });
        }
    }
    let lo = rows
        .iter()
        .flat_map(|r| r.bands.iter().map(|b| b.0))
        .fold(f64::INFINITY, f64::min);
    let hi = rows
        .iter()
        .flat_map(|r| r.bands.iter().map(|b| b.1))
        .fold(f64::NEG_INFINITY, f64::max);
    let kv = sets
        .iter()
        .find_map(|s| s.parameters().gear.as_ref().and_then(|g| g.kv.clone()));
    if let Some(kv) = kv.filter(|_| hi > lo) {
        let (label, bands) = super::verdict::iso_row(&kv, (lo, hi));
        rows.push(ChartRow { label, bands });
    }
    rows
}

/// The both-directions bands with the ends of their safe bands moved to
/// the located ends of the intervals that hold them (and the neighbours'
/// ends with them), so that the chart paints the record's intervals.
fn snap_to_edges(bands: &mut [Band], intervals: &[Interval]) {
    for k in 0..bands.len() {
        if bands[k].2 != Verdict::Safe {
            continue;
        }
        let (a, b) = (bands[k].0, bands[k].1);
        let Some(i) = intervals
            .iter()
            .find(|i| i.lower.rpm <= b && i.upper.rpm >= a)
        else {
            continue;
        };
        bands[k].0 = i.lower.rpm;
        bands[k].1 = i.upper.rpm;
        if k > 0 {
            bands[k - 1].1 = i.lower.rpm;
        }
        if k + 1 < bands.len() {
            bands[k + 1].0 = i.upper.rpm;
        }
    }
}

/// The curves of the report's boundary studies that pass through an edge
/// of the safe speeds (a curve point, or a segment crossing the study's
/// second value, at the edge's speed within its tolerance), and where they
/// take it: each arc from the edge runs to the curve's end or to its first
/// codimension-two point (past a cusp the curve is another fold).
fn boundary_moves(d: &Decision, sets: &[ResultSet]) -> Vec<BoundaryMove> {
    use crate::results::boundaries::BoundaryRow;
    let mut edges: Vec<&Edge> = d
        .safe
        .iter()
        .chain(&d.nominal)
        .flat_map(|i| [&i.lower, &i.upper])
        .filter(|e| matches!(e.basis, EdgeBasis::Bifurcation | EdgeBasis::Bisection))
        .collect();
    edges.dedup_by(|a, b| (a.rpm - b.rpm).abs() <= 1e-9 * b.rpm.abs());
    let mut out = vec![];
    for set in sets {
        let Some(BoundariesResults(b, rows)) = set.get::<BoundariesResults>() else {
            continue;
        };
        if !b.spec.param.is_speed() {
            continue;
        }
        let speed = |r: &BoundaryRow| match d.unit {
            SpeedUnit::Rpm => r.rpm,
            SpeedUnit::Omega => Some(r.omega),
        };
        let at = b.spec.second_at;
        let (wp, wq) = (
            (b.spec.to - b.spec.from).abs().max(1e-300),
            (b.spec.second_to - b.spec.second_from).abs().max(1e-300),
        );
        for e in &edges {
            let tol = e.tolerance_rpm.max(1e-6 * e.rpm.abs());
            let mut ends = vec![];
            let mut speeds = (f64::INFINITY, f64::NEG_INFINITY);
            let mut kind = None;
            for c in &b.curves {
                let pts: Vec<&BoundaryRow> = rows.iter().filter(|r| r.curve == c.id).collect();
                // The row nearest each codimension-two point of the curve.
                let specials: Vec<(usize, &crate::results::boundaries::Codim2Record)> = b
                    .codim2
                    .iter()
                    .filter(|x| x.curve == c.id)
                    .filter_map(|x| {
                        let k = (0..pts.len()).min_by(|&i, &j| {
                            let dist = |r: &BoundaryRow| {
                                ((r.first - x.first) / wp).hypot((r.second - x.second) / wq)
                            };
                            dist(pts[i]).total_cmp(&dist(pts[j]))
                        })?;
                        Some((k, x))
                    })
                    .collect();
                // Where the curve passes the edge: its start, or a segment
                // across the second value (interpolated, to 1e-4 of it).
                let crossing = (0..pts.len()).find_map(|k| {
                    let v = speed(pts[k])?;
                    if (pts[k].second - at).abs() <= 1e-12 * at.abs().max(1e-300)
                        && (v - e.rpm).abs() <= tol
                    {
                        return Some((k, k));
                    }
                    let n = pts.get(k + 1)?;
                    let w = speed(n)?;
                    let (q0, q1) = (pts[k].second - at, n.second - at);
                    if q0 * q1 >= 0.0 {
                        return None;
                    }
                    let x = v + (w - v) * q0 / (q0 - q1);
                    ((x - e.rpm).abs() <= tol.max(1e-4 * e.rpm.abs())).then_some((k, k + 1))
                });
                let Some((back, ahead)) = crossing else {
                    continue;
                };
                kind = Some(c.kind.name());
                let mut arc = |range: &mut dyn Iterator<Item = usize>| {
                    let mut last = None;
                    for k in range {
                        let Some(v) = speed(pts[k]) else { continue };
                        speeds = (speeds.0.min(v), speeds.1.max(v));
                        last = Some(BoundaryEnd {
                            value: pts[k].second,
                            speed: v,
                            special: None,
                            stopped: (k + 1 == pts.len()
                                && !matches!(c.end, crate::continuation::CurveEnd::LeftBox { .. }))
                            .then(|| c.end.to_string()),
                        });
                        if let Some((_, x)) = specials.iter().find(|(i, _)| *i == k) {
                            last = Some(BoundaryEnd {
                                value: x.second,
                                speed: match d.unit {
                                    SpeedUnit::Rpm => x.rpm.unwrap_or(v),
                                    SpeedUnit::Omega => x.omega,
                                },
                                special: Some(x.name.clone()),
                                stopped: None,
                            });
                            break;
                        }
                    }
                    last
                };
                let forward = arc(&mut (ahead..pts.len()));
                let backward = if back == ahead {
                    None
                } else {
                    arc(&mut (0..=back).rev())
                };
                ends.extend(forward.into_iter().chain(backward));
            }
            let Some(kind) = kind else { continue };
            out.push(BoundaryMove {
                edge: e.rpm,
                kind: kind.into(),
                key: b.spec.second.name().into(),
                at,
                ends,
                speeds,
                moves: speeds.1 - speeds.0 > 2.0 * tol,
                study: b.study.clone(),
            });
        }
    }
    out
}

//! `boundaries.json`, `boundaries.csv` and the boundary figure of a design
//! boundary study (`gearchaos boundaries`).
//!
//! Both parameters are in their study units, with Omega and (for a
//! physical study) the pinion rpm beside every point; the figure draws the
//! first parameter on x (rpm with Omega on top for a speed of a physical
//! study) and the second on y.

use super::{
    column, create_dir, csv_text, e12, e9, opt_e9, parse_cell, parse_req, shown, write_fig,
    write_json, write_text, Column, OutputError, ParameterRecord, Table,
};
use crate::continuation::{BifurcationKind, Codim2Kind, CurveEnd};
use crate::grid::sig;
use crate::plot::{thousands, Figure, Mark, Note, Panel, Series};
use crate::results::axes::XAxis;
use crate::results::continuation::ContinuationReport;
use crate::results::sweep::class_colour;
use crate::study::Study;
use crate::sweep::boundaries::{BoundariesSpec, Traced};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Omega and rpm of a point of the plane.
fn speeds(study: &Study, spec: &BoundariesSpec, p: f64, q: f64) -> (f64, Option<f64>) {
    let omega = spec
        .param
        .apply(&study.case, p)
        .and_then(|c| spec.second.apply(&c, q))
        .map_or(study.case.omega, |c| c.omega);
    (omega, study.rpm_per_omega().map(|r| r * omega))
}

/// One traced curve.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CurveRecord {
    /// Id.
    pub id: usize,
    /// The kind of its points (`fold`, `period-doubling`, ...).
    pub kind: BifurcationKind,
    /// Period of the orbits (mesh periods).
    pub period: usize,
    /// The one-parameter branch its start lies on.
    pub branch: usize,
    /// The start's first-parameter value (at the study's second value).
    pub start: f64,
    /// +1: towards the larger second parameter; −1: the other way.
    pub direction: f64,
    /// Points.
    pub points: usize,
    /// Range of the first parameter along it.
    pub first_range: [f64; 2],
    /// Range of the second parameter along it.
    pub second_range: [f64; 2],
    /// Why it ended.
    pub end: CurveEnd,
    /// Codimension-two points detected but not located.
    pub warnings: Vec<String>,
    /// RK4 steps spent.
    pub rk4_steps: u64,
}

/// One codimension-two point.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Codim2Record {
    /// The curve it lies on.
    pub curve: usize,
    /// That curve's kind.
    pub curve_kind: BifurcationKind,
    /// What it is.
    pub kind: Codim2Kind,
    /// Its short name (`cusp`, `fold-flip`, `resonance-1:3`, ...).
    pub name: String,
    /// First parameter (study units).
    pub first: f64,
    /// Second parameter (study units).
    pub second: f64,
    /// Omega there.
    pub omega: f64,
    /// Pinion speed there, rpm (physical studies).
    pub rpm: Option<f64>,
    /// Every multiplier `[re, im]`, by decreasing modulus.
    pub multipliers: Vec<[f64; 2]>,
    /// Whether it was located; if not, it is the last curve point before.
    pub located: bool,
    /// Location bracket (scaled arclength times the larger range width).
    pub bracket: f64,
    /// What it means, in words.
    pub meaning: String,
}

/// `boundaries.json`: the study's answer.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BoundariesReport {
    /// Study name.
    pub study: String,
    /// What was traced.
    pub spec: BoundariesSpec,
    /// Axis label of the first parameter.
    pub first_label: String,
    /// Axis label of the second parameter.
    pub second_label: String,
    /// The curves.
    pub curves: Vec<CurveRecord>,
    /// Codimension-two points, by curve and arclength.
    pub codim2: Vec<Codim2Record>,
    /// The one-parameter continuation the curves start from.
    pub continuation: ContinuationReport,
    /// Starts that failed or were skipped.
    pub notes: Vec<String>,
    /// Total RK4 steps (the curves'; the continuation's are in its own
    /// record).
    pub rk4_steps: u64,
    /// Wall time, s (not part of the result).
    #[serde(skip)]
    pub seconds: f64,
    /// Parameters.
    pub parameters: ParameterRecord,
}

impl BoundariesReport {
    /// The record of a finished trace.
    pub fn new(study: &Study, spec: &BoundariesSpec, traced: &Traced, seconds: f64) -> Self {
        let continuation =
            ContinuationReport::new(study, &spec.continuation(), &traced.branches, vec![], 0.0);
        let range = |v: &mut dyn Iterator<Item = f64>| {
            v.fold([f64::INFINITY, f64::NEG_INFINITY], |r, x| {
                [r[0].min(x), r[1].max(x)]
            })
        };
        let curves = traced
            .curves
            .iter()
            .map(|c| CurveRecord {
                id: c.id,
                kind: c.curve.kind,
                period: c.curve.period,
                branch: c.branch,
                start: c.start,
                direction: c.direction,
                points: c.curve.points.len(),
                first_range: range(&mut c.curve.points.iter().map(|p| p.p)),
                second_range: range(&mut c.curve.points.iter().map(|p| p.q)),
                end: c.curve.end.clone(),
                warnings: c.curve.warnings.clone(),
                rk4_steps: c.curve.rk4_steps,
            })
            .collect();
        let mut codim2 = vec![];
        for c in &traced.curves {
            for s in &c.curve.special {
                let (omega, rpm) = speeds(study, spec, s.p, s.q);
                codim2.push(Codim2Record {
                    curve: c.id,
                    curve_kind: c.curve.kind,
                    kind: s.kind,
                    name: s.kind.name(c.curve.kind),
                    first: s.p,
                    second: s.q,
                    omega,
                    rpm,
                    multipliers: s.floquet.multipliers.clone(),
                    located: s.located,
                    bracket: s.bracket,
                    meaning: s.kind.meaning(c.curve.kind),
                });
            }
        }
        Self {
            study: study.name.clone(),
            spec: spec.clone(),
            first_label: spec.param.label(),
            second_label: spec.second.label(),
            curves,
            codim2,
            continuation,
            notes: traced.notes.clone(),
            rk4_steps: traced.curves.iter().map(|c| c.curve.rk4_steps).sum(),
            seconds,
            parameters: ParameterRecord::of(study),
        }
    }

    /// The console summary.
    pub fn human(&self) -> String {
        let mut s = format!(
            "{}: {} curve(s) in {} = {} .. {} x {} = {} .. {} from {} special point(s) at {} = {}\n",
            self.study,
            self.curves.len(),
            self.spec.param.name(),
            self.spec.from,
            self.spec.to,
            self.spec.second.name(),
            self.spec.second_from,
            self.spec.second_to,
            self.continuation.bifurcations.len(),
            self.spec.second.name(),
            self.spec.second_at
        );
        for c in &self.curves {
            s.push_str(&format!(
                "  curve {} {:<16} from {} = {} ({}): {} points, {} {} .. {}, {} {} .. {}; {}\n",
                c.id,
                c.kind.name(),
                self.spec.param.name(),
                sig(c.start, 7),
                if c.direction > 0.0 { "up" } else { "down" },
                c.points,
                self.spec.param.name(),
                sig(c.first_range[0], 7),
                sig(c.first_range[1], 7),
                self.spec.second.name(),
                sig(c.second_range[0], 7),
                sig(c.second_range[1], 7),
                c.end
            ));
        }
        for p in &self.codim2 {
            let rpm = p.rpm.map(|r| format!(", {r:.0} rpm")).unwrap_or_default();
            s.push_str(&format!(
                "  {:<22} on curve {} at {} = {:.8}, {} = {:.8} (Omega {:.6}{rpm}){}\n",
                p.name,
                p.curve,
                self.spec.param.name(),
                p.first,
                self.spec.second.name(),
                p.second,
                p.omega,
                if p.located { "" } else { ", NOT LOCATED" }
            ));
        }
        for n in &self.notes {
            s.push_str(&format!("  note: {n}\n"));
        }
        s.push_str(&format!(
            "  {:.1} s, {:.3e} RK4 steps ({:.3e} of the curves, {:.3e} of the one-parameter continuation)",
            self.seconds,
            (self.rk4_steps + self.continuation.rk4_steps) as f64,
            self.rk4_steps as f64,
            self.continuation.rk4_steps as f64
        ));
        s
    }
}

/// One row of `boundaries.csv`: a curve point.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BoundaryRow {
    /// Curve id.
    pub curve: usize,
    /// The curve's kind.
    pub kind: String,
    /// Period (mesh periods).
    pub period: usize,
    /// Point index along the curve.
    pub point: usize,
    /// First parameter (study units).
    pub first: f64,
    /// Second parameter (study units).
    pub second: f64,
    /// Omega.
    pub omega: f64,
    /// Pinion speed, rpm (physical studies).
    pub rpm: Option<f64>,
    /// X at the section (units of b).
    pub x_section_b: f64,
    /// Largest multiplier modulus.
    pub max_multiplier: f64,
    /// Real part of the multiplier nearest the unit circle.
    pub nearest_re: f64,
    /// Its imaginary part.
    pub nearest_im: f64,
    /// Whether the orbit there is stable apart from its critical
    /// multiplier (the side of the boundary on which it is stable).
    pub stable: bool,
}

impl Table for BoundaryRow {
    const COLUMNS: &'static [Column<BoundaryRow>] = &[
        column!(BoundaryRow, "curve", curve, shown, parse_req, "curve id"),
        column!(BoundaryRow, "kind", kind, shown, parse_req, "curve kind"),
        column!(BoundaryRow, "period", period, shown, parse_req, "period"),
        column!(BoundaryRow, "point", point, shown, parse_req, "point index"),
        column!(
            BoundaryRow,
            "first",
            first,
            e12,
            parse_req,
            "first parameter"
        ),
        column!(
            BoundaryRow,
            "second",
            second,
            e12,
            parse_req,
            "second parameter"
        ),
        column!(BoundaryRow, "omega", omega, e12, parse_req, "Omega"),
        column!(BoundaryRow, "rpm", rpm, opt_e9, parse_cell, "rpm"),
        column!(BoundaryRow, "x_section_b", x_section_b, e9, parse_req, "X"),
        column!(
            BoundaryRow,
            "max_multiplier",
            max_multiplier,
            e9,
            parse_req,
            "multiplier"
        ),
        column!(
            BoundaryRow,
            "nearest_re",
            nearest_re,
            e12,
            parse_req,
            "multiplier"
        ),
        column!(
            BoundaryRow,
            "nearest_im",
            nearest_im,
            e12,
            parse_req,
            "multiplier"
        ),
        column!(
            BoundaryRow,
            "stable",
            stable,
            shown,
            parse_req,
            "stable flag"
        ),
    ];
}

/// Whether every multiplier but the one nearest the unit circle (two for
/// a complex critical pair) lies inside it.
fn stable_but_critical(multipliers: &[[f64; 2]], nearest: [f64; 2]) -> bool {
    let drop = if nearest[1].abs() > 1e-9 { 2 } else { 1 };
    let mut outside = multipliers
        .iter()
        .filter(|m| m[0].hypot(m[1]) >= 1.0)
        .count();
    let critical_outside = multipliers
        .iter()
        .filter(|m| {
            (m[0] - nearest[0]).abs() < 1e-12 && (m[1].abs() - nearest[1].abs()).abs() < 1e-12
        })
        .filter(|m| m[0].hypot(m[1]) >= 1.0)
        .count();
    outside -= critical_outside.min(drop);
    outside == 0
}

/// The rows of `boundaries.csv`.
pub fn boundary_rows(study: &Study, spec: &BoundariesSpec, traced: &Traced) -> Vec<BoundaryRow> {
    let mut out = vec![];
    for c in &traced.curves {
        for (k, p) in c.curve.points.iter().enumerate() {
            let (omega, rpm) = speeds(study, spec, p.p, p.q);
            out.push(BoundaryRow {
                curve: c.id,
                kind: c.curve.kind.name().into(),
                period: c.curve.period,
                point: k,
                first: p.p,
                second: p.q,
                omega,
                rpm,
                x_section_b: p.x[0],
                max_multiplier: p.floquet.max_modulus,
                nearest_re: p.floquet.nearest[0],
                nearest_im: p.floquet.nearest[1],
                stable: stable_but_critical(&p.floquet.multipliers, p.floquet.nearest),
            });
        }
    }
    out
}

/// The colour of a curve kind (the branch figure's marker colours).
fn kind_colour(kind: &str) -> (u8, u8, u8) {
    match kind {
        "fold" => (200, 30, 30),
        "period-doubling" => (30, 30, 200),
        "neimark-sacker" => (20, 150, 20),
        _ => (0, 0, 0),
    }
}

/// The boundary figure: every curve in the plane (first parameter on x,
/// second on y), one colour per kind (grazing dashed: the boundary of a
/// contact pattern, not of stability), the codimension-two points as
/// labelled markers, the study's second value as a thin grey line (where
/// the one-parameter continuation ran).
///
/// `cells`: a stability map's cells on the same axes `(first, second,
/// class)`, drawn beneath in pale class colours with one legend entry per
/// class.
pub fn boundary_figure(
    title: &str,
    report: &BoundariesReport,
    rows: &[BoundaryRow],
    axis: &XAxis,
    cells: &[(f64, f64, String)],
) -> Figure {
    let mut series = vec![];
    let pale = |c: (u8, u8, u8)| {
        let m = |v: u8| ((u16::from(v) + 2 * 255) / 3) as u8;
        (m(c.0), m(c.1), m(c.2))
    };
    let mut classes: Vec<&str> = cells.iter().map(|c| c.2.as_str()).collect();
    classes.sort();
    classes.dedup();
    for class in classes {
        series.push(Series {
            label: format!("map: {class}"),
            points: cells
                .iter()
                .filter(|c| c.2 == class)
                .map(|c| (axis.at(c.0), c.1))
                .collect(),
            color: pale(class_colour(class)),
            mark: Mark::Dots(4),
        });
    }
    let mut ids: Vec<usize> = rows.iter().map(|r| r.curve).collect();
    ids.dedup();
    for id in ids {
        let pts: Vec<&BoundaryRow> = rows.iter().filter(|r| r.curve == id).collect();
        let kind = pts[0].kind.as_str();
        series.push(Series {
            label: String::new(),
            points: pts.iter().map(|r| (axis.at(r.first), r.second)).collect(),
            color: kind_colour(kind),
            mark: if kind == "grazing" {
                Mark::Dashed(2)
            } else {
                Mark::Line(2)
            },
        });
    }
    let (lo, hi) = (
        axis.at(report.spec.from.min(report.spec.to)),
        axis.at(report.spec.from.max(report.spec.to)),
    );
    series.push(Series {
        label: format!(
            "{} = {} (the one-parameter continuation)",
            report.spec.second.name(),
            report.spec.second_at
        ),
        points: vec![(lo, report.spec.second_at), (hi, report.spec.second_at)],
        color: (170, 170, 170),
        mark: Mark::Dotted(1),
    });
    let mut kinds: Vec<&str> = report.curves.iter().map(|c| c.kind.name()).collect();
    kinds.sort();
    kinds.dedup();
    for k in kinds {
        let label = match k {
            "fold" => "fold (jump; coexisting orbits between folds)",
            "period-doubling" => "period doubling (stability lost, period 2n born)",
            "neimark-sacker" => "Neimark-Sacker (torus born)",
            _ => "grazing (contact loss begins)",
        };
        series.push(Series {
            label: label.into(),
            points: vec![],
            color: kind_colour(k),
            mark: if k == "grazing" {
                Mark::Dashed(2)
            } else {
                Mark::Line(2)
            },
        });
    }
    if !report.codim2.is_empty() {
        series.push(Series {
            label: "codimension-two points".into(),
            points: report
                .codim2
                .iter()
                .map(|c| (axis.at(c.first), c.second))
                .collect(),
            color: (120, 0, 120),
            mark: Mark::Dots(5),
        });
    }
    let notes = report
        .codim2
        .iter()
        .map(|c| {
            let speed = match (c.rpm, axis.top.is_some()) {
                (Some(r), true) => format!(" {} rpm", thousands(r)),
                _ => String::new(),
            };
            Note {
                at: (axis.at(c.first), c.second),
                text: format!("{}{speed}", c.name),
                color: (60, 0, 60),
                size: 12,
            }
        })
        .collect();
    Figure {
        title: title.into(),
        size: (1100, 720),
        panels: vec![Panel {
            caption: "design boundaries: curves of special points traced in both parameters".into(),
            x_label: axis.label.clone(),
            y_label: report.second_label.clone(),
            series,
            x_range: Some((lo, hi)),
            weight: 1.0,
            top: axis.top.clone(),
            notes,
        }],
    }
}

/// Writes `boundaries.json`, `boundaries.csv` and the `boundaries` figure.
pub fn write_boundaries(
    dir: &Path,
    study: &Study,
    report: &BoundariesReport,
    traced: &Traced,
) -> Result<(), OutputError> {
    create_dir(dir)?;
    let rows = boundary_rows(study, &report.spec, traced);
    write_text(dir, "boundaries.csv", &csv_text(&rows))?;
    let title = format!("{} — design boundaries", study.name);
    let axis = XAxis::of(&report.spec.param, study.rpm_per_omega());
    write_fig(
        dir,
        "boundaries",
        &boundary_figure(&title, report, &rows, &axis, &[]),
    )?;
    write_json(dir, "boundaries.json", report)
}

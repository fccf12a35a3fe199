//! Result files of sweeps (`points.csv`, `bifurcation.csv`, `summary.json`,
//! the bifurcation / LLE figure) and maps (`map.csv`, `summary.json`, heat maps
//! of class, LLE and dynamic factor).

use super::{
    cell, create_dir, csv_text, parse_cell, parse_req, write_fig, write_json, write_text, CsvRow,
    OutputError, ParameterRecord,
};
use crate::analysis::{ImpactRegime, LleMethod};
use crate::geometry::KvModel;
use crate::plot::{
    diverging, sequential, write_heatmap, Figure, HeatMap, Mark, Panel, Series, PALETTE,
};
use crate::study::Study;
use crate::sweep::{
    regime_intervals, Direction, DirectionRun, MapResult, MapSpec, PointClass, PointOutcome,
    RegimeInterval, Start, SweepPoint, SweepSpec,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Colour of a class label.
pub fn class_colour(label: &str) -> (u8, u8, u8) {
    match label {
        "period-1" => (0, 114, 178),
        "period-2" => (0, 158, 115),
        "quasi-periodic" => (230, 159, 0),
        "chaotic" => (213, 40, 40),
        "unresolved" => (150, 150, 150),
        "failed" => (0, 0, 0),
        l if l.starts_with("period-") => (204, 121, 167),
        _ => (86, 180, 233),
    }
}

/// Legend order of class labels.
fn class_rank(label: &str) -> (usize, usize) {
    match label {
        l if l.starts_with("period-") => (0, l[7..].parse().unwrap_or(usize::MAX)),
        "quasi-periodic" => (1, 0),
        "chaotic" => (2, 0),
        "unresolved" => (3, 0),
        _ => (4, 0),
    }
}

fn class_label(p: &PointOutcome) -> String {
    PointClass::of(p).to_string()
}

/// The per-point columns shared by `points.csv` and `map.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointColumns {
    /// Omega (empty for a failed point).
    pub omega: Option<f64>,
    /// Pinion speed, rpm.
    pub rpm: Option<f64>,
    /// LLE per tau.
    pub lle: Option<f64>,
    /// LLE per mesh period.
    pub lle_per_period: Option<f64>,
    /// Class, or `failed`.
    pub class: PointClass,
    /// Period n of a periodic point.
    pub period: Option<usize>,
    /// Dynamic factor.
    pub dynamic_factor: Option<f64>,
    /// Fraction of time in contact loss.
    pub contact_loss_fraction: Option<f64>,
    /// Fraction of time in back-side contact.
    pub backside_contact_fraction: Option<f64>,
    /// Impact regime.
    pub impact_regime: Option<ImpactRegime>,
    /// How the LLE was obtained.
    pub lle_method: Option<LleMethod>,
    /// Floquet stability exponent per tau of a periodic point's orbit.
    pub stability_exponent: Option<f64>,
    /// Its largest multiplier modulus.
    pub max_multiplier: Option<f64>,
    /// Distance to grazing (no-impact motion), units of b.
    pub grazing_margin: Option<f64>,
    /// ISO 6336-1 method B dynamic factor at the point's speed (studies
    /// with a `[gear]` drawing and an accuracy grade).
    pub kv_iso: Option<f64>,
}

const POINT_HEADER: &str = "omega,rpm,lle,lle_per_period,class,period,dynamic_factor,contact_loss_fraction,backside_contact_fraction,impact_regime,lle_method,stability_exponent,max_multiplier,grazing_margin,kv_iso";

impl PointColumns {
    /// The columns of a computed (or failed) point; `kv` gives the ISO
    /// dynamic factor at its speed.
    pub fn of(p: &PointOutcome, kv: Option<&KvModel>) -> Self {
        let kv_iso = |rpm: Option<f64>| kv.zip(rpm).map(|(k, r)| k.at(r).kv);
        match p {
            Ok(p) => Self {
                omega: Some(p.omega),
                rpm: p.rpm,
                lle: p.lle,
                lle_per_period: p.lle_per_period,
                class: PointClass::Motion(p.class),
                period: p.class.period(),
                dynamic_factor: Some(p.dynamic_factor),
                contact_loss_fraction: Some(p.contact_loss_fraction),
                backside_contact_fraction: Some(p.backside_contact_fraction),
                impact_regime: Some(p.impact_regime),
                lle_method: Some(p.lle_method),
                stability_exponent: p.stability_exponent,
                max_multiplier: p.max_multiplier,
                grazing_margin: p.grazing_margin,
                kv_iso: kv_iso(p.rpm),
            },
            Err(_) => Self {
                omega: None,
                rpm: None,
                lle: None,
                lle_per_period: None,
                class: PointClass::Failed,
                period: None,
                dynamic_factor: None,
                contact_loss_fraction: None,
                backside_contact_fraction: None,
                impact_regime: None,
                lle_method: None,
                stability_exponent: None,
                max_multiplier: None,
                grazing_margin: None,
                kv_iso: None,
            },
        }
    }

    fn to_csv(&self) -> String {
        let method = |m: LleMethod| match m {
            LleMethod::Floquet => "floquet",
            LleMethod::Benettin => "benettin",
            LleMethod::None => "none",
        };
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            cell(self.omega),
            cell(self.rpm),
            cell(self.lle),
            cell(self.lle_per_period),
            self.class,
            self.period.map(|n| n.to_string()).unwrap_or_default(),
            cell(self.dynamic_factor),
            cell(self.contact_loss_fraction),
            cell(self.backside_contact_fraction),
            self.impact_regime
                .map(|r| r.to_string())
                .unwrap_or_default(),
            self.lle_method.map(method).unwrap_or_default(),
            cell(self.stability_exponent),
            cell(self.max_multiplier),
            cell(self.grazing_margin),
            cell(self.kv_iso)
        )
    }

    fn from_csv(f: &[&str]) -> Result<Self, String> {
        Ok(Self {
            omega: parse_cell(f[0], "Omega")?,
            rpm: parse_cell(f[1], "speed")?,
            lle: parse_cell(f[2], "LLE")?,
            lle_per_period: parse_cell(f[3], "LLE per period")?,
            class: f[4].parse()?,
            period: parse_cell(f[5], "period")?,
            dynamic_factor: parse_cell(f[6], "dynamic factor")?,
            contact_loss_fraction: parse_cell(f[7], "contact-loss fraction")?,
            backside_contact_fraction: parse_cell(f[8], "back-side fraction")?,
            impact_regime: match f[9] {
                "" => None,
                r => Some(r.parse()?),
            },
            lle_method: match f[10] {
                "" => None,
                "floquet" => Some(LleMethod::Floquet),
                "benettin" => Some(LleMethod::Benettin),
                "none" => Some(LleMethod::None),
                other => return Err(format!("`{other}` is not an LLE method")),
            },
            stability_exponent: parse_cell(f[11], "stability exponent")?,
            max_multiplier: parse_cell(f[12], "multiplier modulus")?,
            grazing_margin: parse_cell(f[13], "grazing margin")?,
            kv_iso: parse_cell(f[14], "K_v")?,
        })
    }
}

/// One row of `points.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointRow {
    /// Swept value.
    pub value: f64,
    /// Direction of the path.
    pub direction: Direction,
    /// The point.
    #[serde(flatten)]
    pub point: PointColumns,
}

impl CsvRow for PointRow {
    fn header() -> String {
        format!("value,direction,{POINT_HEADER}")
    }
    fn to_csv(&self) -> String {
        format!(
            "{:.9e},{},{}",
            self.value,
            self.direction.name(),
            self.point.to_csv()
        )
    }
    fn from_csv(f: &[&str]) -> Result<Self, String> {
        Ok(Self {
            value: parse_req(f[0], "swept value")?,
            direction: parse_direction(f[1])?,
            point: PointColumns::from_csv(&f[2..])?,
        })
    }
}

fn parse_direction(s: &str) -> Result<Direction, String> {
    match s {
        "up" => Ok(Direction::Up),
        "down" => Ok(Direction::Down),
        other => Err(format!("`{other}` is not a sweep direction (up, down)")),
    }
}

/// One row of `bifurcation.csv`: a recorded Poincaré point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BifurcationRow {
    /// Swept value.
    pub value: f64,
    /// Direction.
    pub direction: Direction,
    /// Index of the Poincaré point.
    pub k: usize,
    /// X at the section.
    pub x: f64,
    /// X' at the section.
    pub dx: f64,
}

impl CsvRow for BifurcationRow {
    fn header() -> String {
        "value,direction,k,X,dX".into()
    }
    fn to_csv(&self) -> String {
        format!(
            "{:.9e},{},{},{:.9e},{:.9e}",
            self.value,
            self.direction.name(),
            self.k,
            self.x,
            self.dx
        )
    }
    fn from_csv(f: &[&str]) -> Result<Self, String> {
        Ok(Self {
            value: parse_req(f[0], "swept value")?,
            direction: parse_direction(f[1])?,
            k: parse_req(f[2], "index")?,
            x: parse_req(f[3], "X")?,
            dx: parse_req(f[4], "dX")?,
        })
    }
}

/// One cell of `map.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapCell {
    /// X value.
    pub x: f64,
    /// Y value.
    pub y: f64,
    /// The point.
    #[serde(flatten)]
    pub point: PointColumns,
}

impl CsvRow for MapCell {
    fn header() -> String {
        format!("x,y,{POINT_HEADER}")
    }
    fn to_csv(&self) -> String {
        format!("{:.9e},{:.9e},{}", self.x, self.y, self.point.to_csv())
    }
    fn from_csv(f: &[&str]) -> Result<Self, String> {
        Ok(Self {
            x: parse_req(f[0], "x")?,
            y: parse_req(f[1], "y")?,
            point: PointColumns::from_csv(&f[2..])?,
        })
    }
}

/// The rows of `points.csv` (with the ISO K_v of `kv` at each speed).
pub fn point_rows(runs: &[DirectionRun], kv: Option<&KvModel>) -> Vec<PointRow> {
    runs.iter()
        .flat_map(|run| {
            run.values
                .iter()
                .zip(&run.points)
                .map(move |(v, p)| PointRow {
                    value: *v,
                    direction: run.direction,
                    point: PointColumns::of(p, kv),
                })
        })
        .collect()
}

/// `points.csv` text of a sweep (without ISO K_v).
pub fn points_csv(runs: &[DirectionRun]) -> String {
    csv_text(&point_rows(runs, None))
}

/// The ISO K_v model of a study's drawing, when it has one.
pub fn kv_model(study: &Study) -> Option<&KvModel> {
    study.gear.as_ref().and_then(|g| g.kv.as_ref())
}

/// The rows of `bifurcation.csv`: every recorded Poincaré point `(X, X')`.
pub fn bifurcation_rows(runs: &[DirectionRun]) -> Vec<BifurcationRow> {
    let mut out = vec![];
    for run in runs {
        for (v, p) in run.values.iter().zip(&run.points) {
            if let Ok(p) = p {
                for (k, (x, dx)) in p.poincare.iter().enumerate() {
                    out.push(BifurcationRow {
                        value: *v,
                        direction: run.direction,
                        k,
                        x: *x,
                        dx: *dx,
                    });
                }
            }
        }
    }
    out
}

/// `bifurcation.csv` text.
pub fn bifurcation_csv(runs: &[DirectionRun]) -> String {
    csv_text(&bifurcation_rows(runs))
}

/// A point that failed, as reported.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailedPoint {
    /// Direction (or `y = ...` for a map row).
    pub direction: String,
    /// Value (x for a map).
    pub value: f64,
    /// Why.
    pub error: String,
}

/// `summary.json` of a sweep.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepSummary {
    /// Study name.
    pub study: String,
    /// What was swept, how.
    pub sweep: SweepSpec,
    /// Axis label with unit.
    pub parameter_label: String,
    /// Operating point of the base study (the fixed speed of a non-speed sweep).
    pub base_omega: f64,
    /// The same in rpm.
    pub base_rpm: Option<f64>,
    /// Contiguous class ranges, per direction.
    pub regime_intervals: Vec<RegimeInterval>,
    /// Points per class, per direction.
    pub class_counts: BTreeMap<String, BTreeMap<String, usize>>,
    /// Points that failed (diverged, or invalid parameters).
    pub failed_points: Vec<FailedPoint>,
    /// Integration steps over the whole sweep.
    pub total_steps: u64,
    /// Parameters of the base study.
    pub parameters: ParameterRecord,
}

impl SweepSummary {
    /// The summary of `runs`.
    pub fn new(study: &Study, spec: &SweepSpec, runs: &[DirectionRun]) -> Self {
        let mut class_counts = BTreeMap::new();
        let mut failed_points = vec![];
        let mut regime = vec![];
        let mut total_steps = 0;
        for run in runs {
            let counts: &mut BTreeMap<String, usize> = class_counts
                .entry(run.direction.name().to_string())
                .or_default();
            for (v, p) in run.values.iter().zip(&run.points) {
                *counts.entry(class_label(p)).or_default() += 1;
                match p {
                    Ok(p) => total_steps += p.steps,
                    Err(e) => failed_points.push(FailedPoint {
                        direction: run.direction.name().into(),
                        value: *v,
                        error: e.clone(),
                    }),
                }
            }
            regime.extend(regime_intervals(run, &spec.axis.param));
        }
        Self {
            study: study.name.clone(),
            sweep: spec.clone(),
            parameter_label: spec.axis.param.label(),
            base_omega: study.case.omega,
            base_rpm: study.case.rpm(),
            regime_intervals: regime,
            class_counts,
            failed_points,
            total_steps,
            parameters: ParameterRecord::of(study),
        }
    }

    /// Short human summary: the regime intervals.
    pub fn human(&self) -> String {
        let mut s = format!("{}: sweep of {}\n", self.study, self.parameter_label);
        for r in &self.regime_intervals {
            let rpm = match (r.from_rpm, r.to_rpm) {
                (Some(a), Some(b)) => format!("  ({a:.0} .. {b:.0} rpm)"),
                _ => String::new(),
            };
            let lle = r
                .lle_max
                .map(|l| format!(", LLE <= {l:+.4}"))
                .unwrap_or_default();
            let df = r
                .max_dynamic_factor
                .map(|d| format!(", dyn. factor <= {d:.2}"))
                .unwrap_or_default();
            let _ = writeln!(
                s,
                "  {:>4} {:>10.5} .. {:<10.5}{rpm} {:<15} {} pts{lle}{df}",
                r.direction.name(),
                r.from,
                r.to,
                r.class.to_string(),
                r.points
            );
        }
        if !self.failed_points.is_empty() {
            let _ = writeln!(
                s,
                "  {} point(s) failed, see summary.json",
                self.failed_points.len()
            );
        }
        s
    }
}

/// Legend entries for class labels; periods of 3 and more share a colour and
/// so one entry.
pub fn legend_of(labels: impl Iterator<Item = String>) -> Vec<(String, (u8, u8, u8))> {
    let labels: Vec<String> = labels.collect();
    let mut out: Vec<(String, (u8, u8, u8))> = Vec::new();
    for l in sorted_labels(labels.iter()) {
        let high = l
            .strip_prefix("period-")
            .and_then(|n| n.parse::<usize>().ok())
            .is_some_and(|n| n >= 3);
        let name = if high {
            "period-n, n >= 3".to_string()
        } else {
            l.clone()
        };
        if !out.iter().any(|(n, _)| *n == name) {
            out.push((name, class_colour(&l)));
        }
    }
    out
}

fn sorted_labels<'a>(labels: impl Iterator<Item = &'a String>) -> Vec<String> {
    let mut v: Vec<String> = labels.cloned().collect();
    v.sort_by_key(|l| class_rank(l));
    v.dedup();
    v
}

/// Poincaré points per swept value drawn in the bifurcation diagram (the
/// last ones recorded; `bifurcation.csv` keeps them all).
pub const BIFURCATION_POINTS: usize = 100;

/// The class labels of a run, in legend order.
fn run_labels(run: &DirectionRun) -> Vec<String> {
    sorted_labels(
        run.points
            .iter()
            .map(class_label)
            .collect::<Vec<_>>()
            .iter(),
    )
}

/// `(value, X)` of the last Poincaré points of the kept points of a run.
fn cloud(run: &DirectionRun, keep: impl Fn(&PointOutcome) -> bool) -> Vec<(f64, f64)> {
    run.values
        .iter()
        .zip(&run.points)
        .filter(|(_, p)| keep(p))
        .filter_map(|(v, p)| p.as_ref().ok().map(|p| (v, p)))
        .flat_map(|(v, p)| {
            p.poincare
                .iter()
                .rev()
                .take(BIFURCATION_POINTS)
                .map(move |q| (*v, q.0))
        })
        .collect()
}

/// `(value, LLE)` of the kept points of a run.
fn lle_curve(run: &DirectionRun, keep: impl Fn(&PointOutcome) -> bool) -> Vec<(f64, f64)> {
    run.values
        .iter()
        .zip(&run.points)
        .filter(|(_, p)| keep(p))
        .filter_map(|(v, p)| p.as_ref().ok().and_then(|p| p.lle.map(|l| (*v, l))))
        .collect()
}

/// The bifurcation diagram of X over the LLE curve.
pub fn bifurcation_figure(study: &Study, spec: &SweepSpec, runs: &[DirectionRun]) -> Figure {
    let both = runs.len() > 1;
    let vals = runs.iter().flat_map(|r| r.values.iter().copied());
    let lo = vals.clone().fold(f64::INFINITY, f64::min);
    let hi = vals.fold(f64::NEG_INFINITY, f64::max);
    let x_range = if hi > lo { Some((lo, hi)) } else { None };
    let mut top = vec![];
    let mut bottom = vec![];
    for (d, run) in runs.iter().enumerate() {
        let dname = run.direction.name();
        if both {
            top.push(Series {
                label: format!("Poincaré X, sweep {dname}"),
                points: cloud(run, |_| true),
                color: PALETTE[d],
                mark: Mark::Dots(1),
            });
        } else {
            for l in run_labels(run) {
                top.push(Series {
                    label: l.clone(),
                    points: cloud(run, |p| class_label(p) == l),
                    color: class_colour(&l),
                    mark: Mark::Dots(1),
                });
            }
        }
        bottom.push(Series {
            label: if both {
                format!("LLE, sweep {dname}")
            } else {
                "LLE".into()
            },
            points: lle_curve(run, |_| true),
            color: if both { PALETTE[d] } else { PALETTE[6] },
            mark: Mark::Line(if both { 2 } else { 1 }),
        });
    }
    if !both {
        if let Some(run) = runs.first() {
            for l in run_labels(run) {
                bottom.push(Series {
                    label: String::new(),
                    points: lle_curve(run, |p| class_label(p) == l),
                    color: class_colour(&l),
                    mark: Mark::Dots(3),
                });
            }
        }
    }
    if let Some((a, b)) = x_range {
        bottom.push(Series {
            label: String::new(),
            points: vec![(a, 0.0), (b, 0.0)],
            color: (120, 120, 120),
            mark: Mark::Line(1),
        });
    }
    let start = match spec.start {
        Start::Continue => "continuation",
        Start::Fresh => "fresh start per point",
    };
    Figure {
        title: format!(
            "{} — bifurcation diagram and LLE over {} ({start})",
            study.name,
            spec.axis.param.label()
        ),
        size: (1200, 900),
        panels: vec![
            Panel {
                caption: "Poincaré section (once per mesh period)".into(),
                x_label: spec.axis.param.label(),
                y_label: "X = x / b".into(),
                series: top,
                x_range,
                weight: 1.6,
            },
            Panel {
                caption: "Largest Lyapunov exponent".into(),
                x_label: spec.axis.param.label(),
                y_label: "LLE (per tau = w_n t)".into(),
                series: bottom,
                x_range,
                weight: 1.0,
            },
        ],
    }
}

/// Dynamic factor over speed per direction, with ISO 6336-1 K_v (method B)
/// when the study has a drawing with an accuracy grade.
pub fn dynamic_factor_figure(study: &Study, spec: &SweepSpec, runs: &[DirectionRun]) -> Figure {
    let mut series = vec![];
    for (d, run) in runs.iter().enumerate() {
        series.push(Series {
            label: format!("nonlinear model, sweep {}", run.direction.name()),
            points: run
                .values
                .iter()
                .zip(&run.points)
                .filter_map(|(v, p)| p.as_ref().ok().map(|p| (*v, p.dynamic_factor)))
                .collect(),
            color: PALETTE[d],
            mark: Mark::Line(2),
        });
    }
    if let (Some(kv), Some(run)) = (kv_model(study), runs.first()) {
        series.push(Series {
            label: "ISO 6336-1 K_v (method B)".into(),
            points: run
                .values
                .iter()
                .zip(&run.points)
                .filter_map(|(v, p)| {
                    p.as_ref()
                        .ok()
                        .and_then(|p| p.rpm)
                        .map(|r| (*v, kv.at(r).kv))
                })
                .collect(),
            color: PALETTE[6],
            mark: Mark::Line(1),
        });
    }
    Figure {
        title: format!("{} — dynamic factor over speed", study.name),
        size: (1100, 600),
        panels: vec![Panel {
            caption: "max tooth contact force / static force".into(),
            x_label: spec.axis.param.label(),
            y_label: "dynamic factor".into(),
            series,
            x_range: None,
            weight: 1.0,
        }],
    }
}

/// Writes every sweep file into `dir`.
pub fn write_sweep(
    dir: &Path,
    study: &Study,
    spec: &SweepSpec,
    runs: &[DirectionRun],
) -> Result<SweepSummary, OutputError> {
    create_dir(dir)?;
    let summary = SweepSummary::new(study, spec, runs);
    write_text(
        dir,
        "points.csv",
        &csv_text(&point_rows(runs, kv_model(study))),
    )?;
    if spec.axis.param.is_speed() {
        write_fig(
            dir,
            "dynamic_factor",
            &dynamic_factor_figure(study, spec, runs),
        )?;
    }
    write_text(dir, "bifurcation.csv", &bifurcation_csv(runs))?;
    write_fig(dir, "bifurcation", &bifurcation_figure(study, spec, runs))?;
    write_json(dir, "summary.json", &summary)?;
    Ok(summary)
}

/// The cells of `map.csv`, row by row.
pub fn map_cells(m: &MapResult, kv: Option<&KvModel>) -> Vec<MapCell> {
    m.cells
        .iter()
        .enumerate()
        .flat_map(|(j, row)| {
            row.iter().enumerate().map(move |(i, p)| MapCell {
                x: m.x[i],
                y: m.y[j],
                point: PointColumns::of(p, kv),
            })
        })
        .collect()
}

/// `map.csv` text (without ISO K_v).
pub fn map_csv(m: &MapResult) -> String {
    csv_text(&map_cells(m, None))
}

/// `summary.json` of a map.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MapSummary {
    /// Study name.
    pub study: String,
    /// The map axes.
    pub map: MapSpec,
    /// Cells per class.
    pub class_counts: BTreeMap<String, usize>,
    /// Cells that failed.
    pub failed_points: Vec<FailedPoint>,
    /// Parameters of the base study.
    pub parameters: ParameterRecord,
}

fn heat(study: &Study, spec: &MapSpec, m: &MapResult, what: &str) -> HeatMap {
    HeatMap {
        title: format!("{} — {what}", study.name),
        x_label: spec.x.param.label(),
        y_label: spec.y.param.label(),
        x: m.x.clone(),
        y: m.y.clone(),
        cells: vec![],
        legend: vec![],
        overlay: vec![],
        highlight: None,
    }
}

fn binned_legend(
    lo: f64,
    hi: f64,
    colour: impl Fn(f64) -> (u8, u8, u8),
    digits: usize,
) -> Vec<(String, (u8, u8, u8))> {
    (0..6)
        .map(|k| {
            let v = lo + (hi - lo) * k as f64 / 5.0;
            (format!("{v:.digits$}"), colour(v))
        })
        .collect()
}

/// Cell colours of a map from the computed points (failed cells stay empty).
fn paint(
    m: &MapResult,
    colour: impl Fn(&SweepPoint) -> Option<(u8, u8, u8)>,
) -> Vec<Vec<Option<(u8, u8, u8)>>> {
    m.cells
        .iter()
        .map(|r| {
            r.iter()
                .map(|p| p.as_ref().ok().and_then(&colour))
                .collect()
        })
        .collect()
}

/// The colour scales of map figures: the |LLE| bound of the diverging
/// scale and the dynamic-factor range, so that the slices of a 3-D map can
/// share one scale.
#[derive(Debug, Clone, Copy)]
pub struct MapScales {
    /// Largest |LLE| (per tau), at least 1e-6.
    pub lle: f64,
    /// Smallest and largest dynamic factor.
    pub dynamic_factor: (f64, f64),
}

impl MapScales {
    /// The scales of the computed points among `points`.
    pub fn of<'a>(points: impl Iterator<Item = &'a PointOutcome> + Clone) -> MapScales {
        let ok = || points.clone().filter_map(|p| p.as_ref().ok());
        let lle = ok()
            .filter_map(|p| p.lle)
            .map(f64::abs)
            .fold(0.0, f64::max)
            .max(1e-6);
        let dmax = ok().map(|p| p.dynamic_factor).fold(0.0, f64::max);
        let dmin = ok()
            .map(|p| p.dynamic_factor)
            .fold(f64::INFINITY, f64::min)
            .min(dmax);
        MapScales {
            lle,
            dynamic_factor: (dmin, dmax),
        }
    }
}

/// The three heat maps of a map: class, LLE, dynamic factor, on the map's
/// own colour scales.
pub fn map_figures(study: &Study, spec: &MapSpec, m: &MapResult) -> Vec<(String, HeatMap)> {
    map_figures_on(study, spec, m, MapScales::of(m.cells.iter().flatten()))
}

/// [`map_figures`] on given colour scales.
pub fn map_figures_on(
    study: &Study,
    spec: &MapSpec,
    m: &MapResult,
    scales: MapScales,
) -> Vec<(String, HeatMap)> {
    let mut class = heat(study, spec, m, "motion class");
    class.cells = m
        .cells
        .iter()
        .map(|r| {
            r.iter()
                .map(|p| Some(class_colour(&class_label(p))))
                .collect()
        })
        .collect();
    class.legend = sorted_labels(
        m.cells
            .iter()
            .flatten()
            .map(class_label)
            .collect::<Vec<_>>()
            .iter(),
    )
    .into_iter()
    .map(|l| {
        let c = class_colour(&l);
        (l, c)
    })
    .collect();

    let amax = scales.lle;
    let mut lle = heat(study, spec, m, "largest Lyapunov exponent (per tau)");
    lle.cells = paint(m, |p| p.lle.map(|l| diverging(l, amax)));
    lle.legend = binned_legend(-amax, amax, |v| diverging(v, amax), 4);

    let (dmin, dmax) = scales.dynamic_factor;
    let mut df = heat(study, spec, m, "dynamic factor max F_n / F_n,static");
    df.cells = paint(m, |p| Some(sequential(p.dynamic_factor, dmin, dmax)));
    df.legend = binned_legend(dmin, dmax, |v| sequential(v, dmin, dmax), 2);
    vec![
        ("map_class".into(), class),
        ("map_lle".into(), lle),
        ("map_dynamic_factor".into(), df),
    ]
}

/// Writes every map file into `dir`.
pub fn write_map(
    dir: &Path,
    study: &Study,
    spec: &MapSpec,
    m: &MapResult,
) -> Result<MapSummary, OutputError> {
    create_dir(dir)?;
    let mut class_counts = BTreeMap::new();
    let mut failed_points = vec![];
    for (j, row) in m.cells.iter().enumerate() {
        for (i, p) in row.iter().enumerate() {
            *class_counts.entry(class_label(p)).or_default() += 1;
            if let Err(e) = p {
                failed_points.push(FailedPoint {
                    direction: format!("y = {}", m.y[j]),
                    value: m.x[i],
                    error: e.clone(),
                });
            }
        }
    }
    let summary = MapSummary {
        study: study.name.clone(),
        map: spec.clone(),
        class_counts,
        failed_points,
        parameters: ParameterRecord::of(study),
    };
    write_text(dir, "map.csv", &csv_text(&map_cells(m, kv_model(study))))?;
    for (stem, h) in map_figures(study, spec, m) {
        let p = dir.join(&stem);
        write_heatmap(&p, &h, (1100, 800)).map_err(|message| OutputError {
            path: p.display().to_string(),
            message,
        })?;
    }
    write_json(dir, "summary.json", &summary)?;
    Ok(summary)
}

/// One z slice of a 3-D map in `map3d.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SliceSummary {
    /// Slice index.
    pub index: usize,
    /// Its z value.
    pub z: f64,
    /// Its folder (a complete x-y map).
    pub folder: String,
    /// Share of its cells that are periodic.
    pub periodic_fraction: f64,
    /// Cells per class.
    pub class_counts: BTreeMap<String, usize>,
}

/// `map3d.json`: the axes, the slices, the class counts over all of them.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Map3dSummary {
    /// Study name.
    pub study: String,
    /// The axes (with z).
    pub map: MapSpec,
    /// Cells per class over every slice.
    pub class_counts: BTreeMap<String, usize>,
    /// Every slice.
    pub slices: Vec<SliceSummary>,
    /// Parameters of the base study.
    pub parameters: ParameterRecord,
}

/// The figure grids of a 3-D map in `dir`: `map3d_class`, `map3d_lle` and
/// `map3d_dynamic_factor` (SVG and PNG), one panel per z slice, the LLE and
/// dynamic factor on one colour scale over every slice so that the slices
/// compare. `slices`: each slice's z value, study and map.
pub fn write_map3d_figures(
    dir: &Path,
    study: &Study,
    spec: &MapSpec,
    slices: &[(f64, &Study, &MapResult)],
) -> Result<(), OutputError> {
    let Some(z) = &spec.z else {
        return Ok(());
    };
    let scales = MapScales::of(slices.iter().flat_map(|s| s.2.cells.iter().flatten()));
    let slice = spec.slice();
    let mut grids: Vec<(String, Vec<HeatMap>)> = vec![];
    for (zv, sk, m) in slices {
        for (k, (stem, mut h)) in map_figures_on(sk, &slice, m, scales)
            .into_iter()
            .enumerate()
        {
            h.title = format!("{} = {}", z.param.label(), short(*zv));
            if grids.len() <= k {
                grids.push((stem.replace("map_", "map3d_"), vec![]));
            }
            grids[k].1.push(h);
        }
    }
    let what = [
        "motion class",
        "largest Lyapunov exponent (per tau, one scale)",
        "dynamic factor (one scale)",
    ];
    for ((stem, maps), what) in grids.iter().zip(what) {
        let p = dir.join(stem);
        let cols = if maps.len() <= 4 {
            maps.len()
        } else {
            maps.len().div_ceil(2).min(4)
        };
        crate::plot::write_heatmap_grid(
            &p,
            &format!("{} — {what} per slice", study.name),
            maps,
            cols,
            (620, 440),
        )
        .map_err(|message| OutputError {
            path: p.display().to_string(),
            message,
        })?;
    }
    Ok(())
}

/// `v` to 4 significant digits, trailing zeros dropped (a panel title).
fn short(v: f64) -> String {
    let t = format!("{:.*e}", 3, v);
    t.parse::<f64>().map_or(t, |x| format!("{x}"))
}

/// The `map.csv` of a 3-D map: `z` then the columns of a 2-D map's cells.
pub fn map3d_csv(tables: &[(f64, Vec<MapCell>)]) -> String {
    let mut s = format!("z,{}\n", MapCell::header());
    for (z, cells) in tables {
        for c in cells {
            s.push_str(&format!("{z:.9e},{}\n", c.to_csv()));
        }
    }
    s
}

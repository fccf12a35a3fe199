//! Result files of sweeps (`points.csv`, `bifurcation.csv`, `summary.json`,
//! the bifurcation / LLE figure) and maps (`map.csv`, `summary.json`, heat maps
//! of class, LLE and dynamic factor).

use super::{create_dir, write_fig, write_text, OutputError, ParameterRecord};
use crate::plot::{
    diverging, sequential, write_heatmap, Figure, HeatMap, Mark, Panel, Series, PALETTE,
};
use crate::study::Study;
use crate::sweep::{
    class_label, regime_intervals, DirectionRun, MapResult, MapSpec, RegimeInterval, SweepPoint,
    SweepSpec,
};
use serde::Serialize;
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

fn direction_name(d: crate::sweep::Direction) -> &'static str {
    match d {
        crate::sweep::Direction::Up => "up",
        crate::sweep::Direction::Down => "down",
        crate::sweep::Direction::Both => "both",
    }
}

fn num(v: Option<f64>) -> String {
    v.filter(|x| x.is_finite())
        .map(|x| format!("{x:.9e}"))
        .unwrap_or_default()
}

const POINT_HEADER: &str = "lle,lle_per_period,class,period,dynamic_factor,contact_loss_fraction,backside_contact_fraction,impact_regime";

fn point_columns(p: &Result<SweepPoint, String>) -> String {
    match p {
        Ok(p) => format!(
            "{},{},{},{},{:.9e},{:.9e},{:.9e},{}",
            num(p.lle),
            num(p.lle_per_period),
            p.class,
            p.class.period().map(|n| n.to_string()).unwrap_or_default(),
            p.dynamic_factor,
            p.contact_loss_fraction,
            p.backside_contact_fraction,
            p.impact_regime
        ),
        Err(_) => ",,failed,,,,,".into(),
    }
}

/// `points.csv` text of a sweep.
pub fn points_csv(runs: &[DirectionRun]) -> String {
    let mut s = format!("value,direction,omega,rpm,{POINT_HEADER}\n");
    for run in runs {
        for (v, p) in run.values.iter().zip(&run.points) {
            let (omega, rpm) = match p {
                Ok(p) => (Some(p.omega), p.rpm),
                Err(_) => (None, None),
            };
            let _ = writeln!(
                s,
                "{v:.9e},{},{},{},{}",
                direction_name(run.direction),
                num(omega),
                num(rpm),
                point_columns(p)
            );
        }
    }
    s
}

/// `bifurcation.csv` text: every recorded Poincaré point `(X, X')`.
pub fn bifurcation_csv(runs: &[DirectionRun]) -> String {
    let mut s = String::from("value,direction,k,X,dX\n");
    for run in runs {
        for (v, p) in run.values.iter().zip(&run.points) {
            if let Ok(p) = p {
                for (k, (x, dx)) in p.poincare.iter().enumerate() {
                    let _ = writeln!(
                        s,
                        "{v:.9e},{},{k},{x:.9e},{dx:.9e}",
                        direction_name(run.direction)
                    );
                }
            }
        }
    }
    s
}

/// A point that failed, as reported.
#[derive(Debug, Clone, Serialize)]
pub struct FailedPoint {
    /// Direction.
    pub direction: String,
    /// Swept value.
    pub value: f64,
    /// Why.
    pub error: String,
}

/// `summary.json` of a sweep.
#[derive(Debug, Clone, Serialize)]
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
                .entry(direction_name(run.direction).to_string())
                .or_default();
            for (v, p) in run.values.iter().zip(&run.points) {
                *counts.entry(class_label(p)).or_default() += 1;
                match p {
                    Ok(p) => total_steps += p.steps,
                    Err(e) => failed_points.push(FailedPoint {
                        direction: direction_name(run.direction).into(),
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
            base_omega: study.omega,
            base_rpm: study.rpm_per_omega().map(|k| k * study.omega),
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
                direction_name(r.direction),
                r.from,
                r.to,
                r.class,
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
fn cloud(
    run: &DirectionRun,
    keep: impl Fn(&Result<SweepPoint, String>) -> bool,
) -> Vec<(f64, f64)> {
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
fn lle_curve(
    run: &DirectionRun,
    keep: impl Fn(&Result<SweepPoint, String>) -> bool,
) -> Vec<(f64, f64)> {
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
        let dname = direction_name(run.direction);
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
        crate::sweep::Start::Continue => "continuation",
        crate::sweep::Start::Fresh => "fresh start per point",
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

/// Writes every sweep file into `dir`.
pub fn write_sweep(
    dir: &Path,
    study: &Study,
    spec: &SweepSpec,
    runs: &[DirectionRun],
) -> Result<SweepSummary, OutputError> {
    create_dir(dir)?;
    let summary = SweepSummary::new(study, spec, runs);
    write_text(dir, "points.csv", &points_csv(runs))?;
    write_text(dir, "bifurcation.csv", &bifurcation_csv(runs))?;
    write_fig(dir, "bifurcation", &bifurcation_figure(study, spec, runs))?;
    let json = serde_json::to_string_pretty(&summary).map_err(|e| OutputError {
        path: dir.join("summary.json").display().to_string(),
        message: e.to_string(),
    })?;
    write_text(dir, "summary.json", &(json + "\n"))?;
    Ok(summary)
}

/// `map.csv` text.
pub fn map_csv(m: &MapResult) -> String {
    let mut s = format!("x,y,omega,rpm,{POINT_HEADER}\n");
    for (j, row) in m.cells.iter().enumerate() {
        for (i, p) in row.iter().enumerate() {
            let (omega, rpm) = match p {
                Ok(p) => (Some(p.omega), p.rpm),
                Err(_) => (None, None),
            };
            let _ = writeln!(
                s,
                "{:.9e},{:.9e},{},{},{}",
                m.x[i],
                m.y[j],
                num(omega),
                num(rpm),
                point_columns(p)
            );
        }
    }
    s
}

/// `summary.json` of a map.
#[derive(Debug, Clone, Serialize)]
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

/// The three heat maps of a map: class, LLE, dynamic factor.
pub fn map_figures(study: &Study, spec: &MapSpec, m: &MapResult) -> Vec<(String, HeatMap)> {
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

    let ok = || m.cells.iter().flatten().filter_map(|p| p.as_ref().ok());
    let amax = ok()
        .filter_map(|p| p.lle)
        .map(f64::abs)
        .fold(0.0, f64::max)
        .max(1e-6);
    let mut lle = heat(study, spec, m, "largest Lyapunov exponent (per tau)");
    lle.cells = paint(m, |p| p.lle.map(|l| diverging(l, amax)));
    lle.legend = binned_legend(-amax, amax, |v| diverging(v, amax), 4);

    let dmax = ok().map(|p| p.dynamic_factor).fold(0.0, f64::max);
    let dmin = ok()
        .map(|p| p.dynamic_factor)
        .fold(f64::INFINITY, f64::min)
        .min(dmax);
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
    write_text(dir, "map.csv", &map_csv(m))?;
    for (stem, h) in map_figures(study, spec, m) {
        let p = dir.join(&stem);
        write_heatmap(&p, &h, (1100, 800)).map_err(|message| OutputError {
            path: p.display().to_string(),
            message,
        })?;
    }
    let json = serde_json::to_string_pretty(&summary).map_err(|e| OutputError {
        path: dir.join("summary.json").display().to_string(),
        message: e.to_string(),
    })?;
    write_text(dir, "summary.json", &(json + "\n"))?;
    Ok(summary)
}

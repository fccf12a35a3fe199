//! `basins.json`, `starts.csv` and the basin figure of `gearchaos basins`.

use super::{create_dir, write_fig, write_json, write_text, OutputError, ParameterRecord};
use crate::plot::{sequential, write_heatmap, Figure, HeatMap, Mark, Panel, Series, PALETTE};
use crate::study::Study;
use crate::sweep::basins::{BasinSpec, PointBasins, ScanPoint, StartKind};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `basins.json`: the attractors at one operating point.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BasinSummary {
    /// Study name.
    pub study: String,
    /// The starts tried.
    pub spec: BasinSpec,
    /// Attractors and starts.
    pub basins: PointBasins,
    /// Share of the starts on non-periodic, failed or overloaded attractors
    /// (load limit: `load_limit`).
    pub bad_basin_fraction: f64,
    /// The load limit applied (dynamic factor), if any.
    pub load_limit: Option<f64>,
    /// Parameters.
    pub parameters: ParameterRecord,
}

/// `starts.csv`: every start, where it began and which attractor it reached.
pub fn starts_csv(b: &PointBasins) -> String {
    let c = |v: Option<f64>| v.map(|x| format!("{x:.9e}")).unwrap_or_default();
    let mut out = String::from("start,x0,dx0,attractor,class,dynamic_factor,lle\n");
    for s in &b.starts {
        out.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            s.kind,
            c(s.x0.map(|x| x.0)),
            c(s.x0.map(|x| x.1)),
            s.attractor + 1,
            s.class,
            c(s.dynamic_factor),
            c(s.lle)
        ));
    }
    out
}

/// The basin figure: where the random starts went (coloured by attractor)
/// and each attractor's Poincaré points.
pub fn basin_figure(study: &Study, b: &PointBasins) -> Figure {
    let colour = |a: usize| PALETTE[a % PALETTE.len()];
    let label = |a: usize| {
        let at = &b.attractors[a];
        format!(
            "attractor {} ({}, {:.0} %)",
            a + 1,
            at.class,
            100.0 * at.fraction
        )
    };
    let mut starts = vec![];
    let mut sets = vec![];
    for (a, at) in b.attractors.iter().enumerate() {
        starts.push(Series {
            label: label(a),
            points: b
                .starts
                .iter()
                .filter(|s| s.attractor == a && matches!(s.kind, StartKind::Random(_)))
                .filter_map(|s| s.x0)
                .collect(),
            color: colour(a),
            mark: Mark::Dots(4),
        });
        sets.push(Series {
            label: label(a),
            points: at.poincare.clone(),
            color: colour(a),
            // An orbit's few points drawn large, over the clouds.
            mark: Mark::Dots(if at.class.is_periodic() { 7 } else { 3 }),
        });
    }
    sets.sort_by_key(|s| std::cmp::Reverse(s.points.len()));
    let at = match b.rpm {
        Some(r) => format!("Omega = {:.4} ({r:.0} rpm)", b.omega),
        None => format!("Omega = {:.4}", b.omega),
    };
    let o = study.case.model.observable();
    Figure {
        title: format!("{} — attractors at {at}", study.name),
        size: (900, 1100),
        panels: vec![
            Panel {
                caption: "random starts, coloured by the attractor they reach".into(),
                x_label: format!("{o}0 (units of b)"),
                y_label: format!("{o}0' (units of b w_n)"),
                series: starts,
                x_range: None,
                weight: 1.0,
                ..Default::default()
            },
            Panel {
                caption: "Poincaré points of each attractor".into(),
                x_label: format!("{o} (units of b)"),
                y_label: format!("{o}' (units of b w_n)"),
                series: sets,
                x_range: None,
                weight: 1.0,
                ..Default::default()
            },
        ],
    }
}

/// Writes `basins.json`, `starts.csv` and `basins.svg/png` into `dir`.
pub fn write_basins(
    dir: &Path,
    study: &Study,
    spec: &BasinSpec,
    b: &PointBasins,
    load_limit: Option<f64>,
) -> Result<BasinSummary, OutputError> {
    create_dir(dir)?;
    let summary = BasinSummary {
        study: study.name.clone(),
        spec: spec.clone(),
        basins: b.clone(),
        bad_basin_fraction: b.bad_fraction(load_limit),
        load_limit,
        parameters: ParameterRecord::of(study),
    };
    write_text(dir, "starts.csv", &starts_csv(b))?;
    write_fig(dir, "basins", &basin_figure(study, b))?;
    write_json(dir, "basins.json", &summary)?;
    Ok(summary)
}

/// `basin_scan.json`: the attractors at every point of a scan.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BasinScanSummary {
    /// Study name.
    pub study: String,
    /// The starts tried at each point.
    pub spec: BasinSpec,
    /// The x parameter (dotted key or `omega` / `rpm`).
    pub x_param: String,
    /// The y parameter, for a map.
    pub y_param: Option<String>,
    /// Load limit applied.
    pub load_limit: Option<f64>,
    /// Every point.
    pub points: Vec<ScanRecord>,
    /// Parameters.
    pub parameters: ParameterRecord,
}

/// One point of `basin_scan.json`: where, and its attractors or why the
/// point could not be set up (the reason's text).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScanRecord {
    /// Value of the first (x) parameter.
    pub x: f64,
    /// Value of the second (y) parameter, for a map.
    pub y: Option<f64>,
    /// The attractors, or why not.
    pub basins: ScanBasins,
}

/// The attractors of a scan point as recorded: `{"Ok": {...}}` or
/// `{"Err": "why"}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ScanBasins {
    /// The attractors found.
    #[serde(rename = "Ok")]
    Found(PointBasins),
    /// Why the point could not be set up.
    #[serde(rename = "Err")]
    Failed(String),
}

impl ScanRecord {
    /// The record of a computed scan point.
    pub fn of(p: &ScanPoint) -> Self {
        ScanRecord {
            x: p.x,
            y: p.y,
            basins: match &p.basins {
                Ok(b) => ScanBasins::Found(b.clone()),
                Err(e) => ScanBasins::Failed(e.to_string()),
            },
        }
    }

    /// The attractors, when the point could be set up.
    pub fn found(&self) -> Option<&PointBasins> {
        match &self.basins {
            ScanBasins::Found(b) => Some(b),
            ScanBasins::Failed(_) => None,
        }
    }
}

/// `basin_scan.csv`: one row per point.
pub fn scan_csv(points: &[ScanRecord], limit: Option<f64>) -> String {
    let mut out = String::from("x,y,omega,rpm,attractors,bad_basin_fraction,attractor_classes\n");
    for p in points {
        let y = p.y.map(|v| format!("{v:.9e}")).unwrap_or_default();
        match p.found() {
            Some(b) => {
                let classes: Vec<String> = b
                    .attractors
                    .iter()
                    .map(|a| format!("{}:{:.4}", a.class, a.fraction))
                    .collect();
                out.push_str(&format!(
                    "{:.9e},{y},{:.9e},{},{},{:.6},{}\n",
                    p.x,
                    b.omega,
                    b.rpm.map(|r| format!("{r:.6e}")).unwrap_or_default(),
                    b.attractors.len(),
                    b.bad_fraction(limit),
                    classes.join(";")
                ));
            }
            None => out.push_str(&format!("{:.9e},{y},,,0,1.000000,failed\n", p.x)),
        }
    }
    out
}

/// Writes `basin_scan.json`, `basin_scan.csv` and the figure (bad-basin
/// fraction and number of attractors along x; a heat map for a grid).
pub fn write_basin_scan(
    dir: &Path,
    study: &Study,
    summary: &BasinScanSummary,
    x_label: &str,
    y_label: Option<&str>,
) -> Result<(), OutputError> {
    create_dir(dir)?;
    let limit = summary.load_limit;
    write_text(dir, "basin_scan.csv", &scan_csv(&summary.points, limit))?;
    let bad = |p: &ScanRecord| p.found().map_or(1.0, |b| b.bad_fraction(limit));
    match y_label {
        None => {
            let series = |f: &dyn Fn(&ScanRecord) -> f64, colour| Series {
                label: String::new(),
                points: summary.points.iter().map(|p| (p.x, f(p))).collect(),
                color: colour,
                mark: Mark::Line(2),
            };
            let count = |p: &ScanRecord| p.found().map_or(0.0, |b| b.attractors.len() as f64);
            let fig = Figure {
                title: format!("{} — coexisting attractors", study.name),
                size: (1000, 800),
                panels: vec![
                    Panel {
                        caption:
                            "share of the starts on non-periodic, failed or overloaded attractors"
                                .into(),
                        x_label: x_label.into(),
                        y_label: "bad basin fraction".into(),
                        series: vec![series(&bad, PALETTE[1])],
                        x_range: None,
                        weight: 1.0,
                        ..Default::default()
                    },
                    Panel {
                        caption: "attractors found".into(),
                        x_label: x_label.into(),
                        y_label: "attractors".into(),
                        series: vec![series(&count, PALETTE[0])],
                        x_range: None,
                        weight: 0.6,
                        ..Default::default()
                    },
                ],
            };
            write_fig(dir, "basin_scan", &fig)?;
        }
        Some(yl) => {
            let mut xs: Vec<f64> = summary.points.iter().map(|p| p.x).collect();
            xs.dedup();
            xs.truncate(
                summary
                    .points
                    .iter()
                    .take_while(|p| p.y == summary.points[0].y)
                    .count(),
            );
            let mut ys: Vec<f64> = summary.points.iter().filter_map(|p| p.y).collect();
            ys.dedup();
            let cells: Vec<Vec<Option<(u8, u8, u8)>>> = summary
                .points
                .chunks(xs.len().max(1))
                .map(|row| {
                    row.iter()
                        .map(|p| Some(sequential(bad(p), 0.0, 1.0)))
                        .collect()
                })
                .collect();
            let legend = [0.0, 0.25, 0.5, 0.75, 1.0]
                .iter()
                .map(|&v| (format!("{v:.2} bad"), sequential(v, 0.0, 1.0)))
                .collect();
            let h = HeatMap {
                title: format!("{} — bad basin fraction", study.name),
                x_label: x_label.into(),
                y_label: yl.into(),
                x: xs,
                y: ys,
                cells,
                legend,
                overlay: vec![],
                highlight: None,
                ..Default::default()
            };
            write_heatmap(&dir.join("basin_scan"), &h, (1000, 700)).map_err(|e| OutputError {
                path: dir.join("basin_scan.svg").display().to_string(),
                message: e.to_string(),
            })?;
        }
    }
    write_json(dir, "basin_scan.json", summary)
}

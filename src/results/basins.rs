//! `basins.json`, `starts.csv` and the basin figure of `gearchaos basins`.

use super::{write_fig, write_json, write_text, OutputError, ParameterRecord};
use crate::plot::{Figure, Mark, Panel, Series, PALETTE};
use crate::study::Study;
use crate::sweep::basins::{BasinSpec, PointBasins, StartKind};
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
    Figure {
        title: format!("{} — attractors at {at}", study.name),
        size: (900, 1100),
        panels: vec![
            Panel {
                caption: "random starts, coloured by the attractor they reach".into(),
                x_label: "X0 (units of b)".into(),
                y_label: "X0' (units of b w_n)".into(),
                series: starts,
                x_range: None,
                weight: 1.0,
            },
            Panel {
                caption: "Poincaré points of each attractor".into(),
                x_label: "X (units of b)".into(),
                y_label: "X' (units of b w_n)".into(),
                series: sets,
                x_range: None,
                weight: 1.0,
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

//! Result files of a design optimisation: `history.csv` (every evaluation),
//! `best.json`, `windows.json`, and the figures `convergence` and
//! `designs_map` (evaluated designs over the coarse stability map).

use super::{create_dir, write_fig, write_json, write_text, OutputError, ParameterRecord};
use crate::optimise::search::{Phase, SearchResult, Termination};
use crate::optimise::{
    evaluate_design, Design, Metrics, OptimiseSpec, Scored, Status, Verification, Windows,
};
use crate::plot::{write_heatmap, Figure, HeatMap, Mark, Panel, Series, PALETTE};
use crate::study::Study;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// A design in reporting form: named values and both speed units.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DesignReport {
    /// Variable values by key.
    pub values: Vec<(String, f64)>,
    /// Total backlash 2b, um (when the half backlash is a variable).
    pub total_backlash_um: Option<f64>,
    /// Speed window, rpm.
    pub rpm_lo: f64,
    /// See `rpm_lo`.
    pub rpm_hi: f64,
    /// The window in Omega.
    pub omega_lo: f64,
    /// See `omega_lo`.
    pub omega_hi: f64,
}

impl DesignReport {
    /// Reporting form of `d`.
    pub fn new(study: &Study, spec: &OptimiseSpec, d: &Design) -> Self {
        let per = study.rpm_per_omega().unwrap_or(1.0);
        let values: Vec<(String, f64)> = spec
            .space
            .vars
            .iter()
            .map(|v| v.key().to_string())
            .zip(d.values.iter().copied())
            .collect();
        Self {
            total_backlash_um: values
                .iter()
                .find(|(k, _)| k == "mesh.half_backlash_mm")
                .map(|(_, v)| v * 2e3),
            values,
            rpm_lo: d.rpm_lo,
            rpm_hi: d.rpm_hi,
            omega_lo: d.rpm_lo / per,
            omega_hi: d.rpm_hi / per,
        }
    }
}

/// `best.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BestReport {
    /// Study name.
    pub study: String,
    /// The best design.
    pub design: DesignReport,
    /// Its scores and cost.
    pub scored: Scored,
    /// The cost when the best design is simulated again from scratch.
    pub resimulated_objective: f64,
    /// Re-verification on the finer grid and from the kicked state.
    pub verification: Verification,
    /// Verified (stable and passed re-verification), or failed.
    pub status: Status,
    /// The nominal design (the study's own values) on the same speed window.
    pub nominal: Scored,
    /// Distinct model evaluations of the search (each = one design = `speeds` operating points).
    pub evaluations: usize,
    /// Requests the cache served.
    pub cache_hits: usize,
    /// How the search's swarm and polish ended (argmin's termination
    /// status and iterations).
    #[serde(default)]
    pub termination: Termination,
    /// The optimisation settings.
    pub settings: OptimiseSpec,
    /// Parameters of the base study.
    pub parameters: ParameterRecord,
}

/// One row of `history.csv`: one distinct evaluation, in search order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    /// Evaluation number.
    pub evaluation: usize,
    /// Search stage.
    pub phase: Phase,
    /// Variable values (columns named by their keys).
    pub values: Vec<f64>,
    /// Speed window, rpm.
    pub rpm_lo: f64,
    /// See `rpm_lo`.
    pub rpm_hi: f64,
    /// Scores.
    pub metrics: Metrics,
    /// Whether the design was stable.
    pub stable: bool,
    /// Cost.
    pub objective: f64,
    /// Best cost so far.
    pub best_so_far: f64,
}

/// The rows of `history.csv`.
pub fn history_rows(r: &SearchResult<Scored>) -> Vec<HistoryRow> {
    let mut best = f64::INFINITY;
    r.history
        .iter()
        .enumerate()
        .map(|(i, e)| {
            best = best.min(e.cost);
            HistoryRow {
                evaluation: i,
                phase: e.phase,
                values: e.detail.design.values.clone(),
                rpm_lo: e.detail.design.rpm_lo,
                rpm_hi: e.detail.design.rpm_hi,
                metrics: e.detail.metrics.clone(),
                stable: e.detail.stable,
                objective: e.cost,
                best_so_far: best,
            }
        })
        .collect()
}

/// `history.csv` text (the header names the variables by key).
pub fn history_csv(spec: &OptimiseSpec, r: &SearchResult<Scored>) -> String {
    let mut s = String::from("evaluation,phase");
    for v in &spec.space.vars {
        let _ = write!(s, ",{}", v.key());
    }
    s.push_str(",rpm_lo,rpm_hi,max_lle,nonperiodic_fraction,max_dynamic_factor,rms_dynamic_factor,contact_loss_fraction,failed,stable,objective,best_so_far\n");
    for h in history_rows(r) {
        let _ = write!(s, "{},{}", h.evaluation, h.phase.name());
        for v in &h.values {
            let _ = write!(s, ",{v:.9e}");
        }
        let m = &h.metrics;
        let _ = writeln!(
            s,
            ",{:.6},{:.6},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{},{},{:.9e},{:.9e}",
            h.rpm_lo,
            h.rpm_hi,
            m.max_lle,
            m.nonperiodic_fraction,
            m.max_dynamic_factor,
            m.rms_dynamic_factor,
            m.contact_loss_fraction,
            m.failed,
            h.stable,
            h.objective,
            h.best_so_far
        );
    }
    s
}

fn convergence_figure(study: &Study, r: &SearchResult<Scored>) -> Figure {
    // Penalties make the costs span decades: plot log10 when all are positive.
    let log = r.history.iter().all(|e| e.cost > 0.0);
    let y = |c: f64| if log { c.log10() } else { c };
    let mut best = f64::INFINITY;
    let best_line: Vec<(f64, f64)> = r
        .history
        .iter()
        .enumerate()
        .map(|(i, e)| {
            best = best.min(e.cost);
            (i as f64, y(best))
        })
        .collect();
    let phase_series = |name: &str, colour, phase| Series {
        label: name.into(),
        points: r
            .history
            .iter()
            .enumerate()
            .filter(|(_, e)| e.phase == phase)
            .map(|(i, e)| (i as f64, y(e.cost)))
            .collect(),
        color: colour,
        mark: Mark::Dots(3),
    };
    Figure {
        title: format!("{} — design search convergence", study.name),
        size: (1000, 600),
        panels: vec![Panel {
            caption: "objective of every evaluated design (lower is better)".into(),
            x_label: "evaluation".into(),
            y_label: if log { "log10 objective" } else { "objective" }.into(),
            series: vec![
                phase_series("particle swarm", PALETTE[5], Phase::Global),
                phase_series("Nelder-Mead polish", PALETTE[1], Phase::Local),
                Series {
                    label: "best so far".into(),
                    points: best_line,
                    color: PALETTE[6],
                    mark: Mark::Line(2),
                },
            ],
            x_range: None,
            weight: 1.0,
            ..Default::default()
        }],
    }
}

fn designs_map(
    study: &Study,
    spec: &OptimiseSpec,
    w: &Windows,
    r: &SearchResult<Scored>,
    best: &Design,
) -> Option<HeatMap> {
    let m = w.map.as_ref()?;
    let stable_c = (0, 158, 115);
    let chaotic_c = (240, 190, 190);
    Some(HeatMap {
        title: format!(
            "{} — stable designs at {:.0}-{:.0} rpm (dots: evaluated designs)",
            study.name, best.rpm_lo, best.rpm_hi
        ),
        x_label: spec.space.vars[0].label(),
        y_label: spec.space.vars[1].label(),
        x: m.x.clone(),
        y: m.y.clone(),
        cells: m
            .scored
            .iter()
            .map(|row| {
                row.iter()
                    .map(|s| Some(if s.stable { stable_c } else { chaotic_c }))
                    .collect()
            })
            .collect(),
        legend: vec![
            ("stable window".into(), stable_c),
            ("not stable".into(), chaotic_c),
            ("evaluated design".into(), (0, 0, 0)),
            ("best design".into(), (213, 40, 40)),
        ],
        overlay: r
            .history
            .iter()
            .map(|e| (e.detail.design.values[0], e.detail.design.values[1]))
            .collect(),
        highlight: Some((best.values[0], best.values[1])),
        ..Default::default()
    })
}

/// Writes `history.csv`, `best.json`, `windows.json` and the figures.
pub fn write_optimise(
    dir: &Path,
    study: &Study,
    spec: &OptimiseSpec,
    r: &SearchResult<Scored>,
    verification: Verification,
    windows: &Windows,
) -> Result<BestReport, OutputError> {
    create_dir(dir)?;
    let best = &r.best_detail;
    let case = &study.case;
    let again = evaluate_design(case, &spec.space, &spec.objective, &best.design);
    let nominal_design = Design {
        values: crate::optimise::nominal_values(case, &spec.space),
        ..best.design.clone()
    };
    let report = BestReport {
        study: study.name.clone(),
        design: DesignReport::new(study, spec, &best.design),
        scored: best.clone(),
        resimulated_objective: again.objective,
        status: Status::of(verification.passed && best.stable),
        verification,
        nominal: evaluate_design(case, &spec.space, &spec.objective, &nominal_design),
        evaluations: r.history.len(),
        cache_hits: r.cache_hits,
        termination: r.termination.clone(),
        settings: spec.clone(),
        parameters: ParameterRecord::of(study),
    };
    write_text(dir, "history.csv", &history_csv(spec, r))?;
    write_fig(dir, "convergence", &convergence_figure(study, r))?;
    if let Some(h) = designs_map(study, spec, windows, r, &best.design) {
        let p = dir.join("designs_map");
        write_heatmap(&p, &h, (1100, 800)).map_err(|e| OutputError {
            path: p.display().to_string(),
            message: e.to_string(),
        })?;
    }
    write_json(dir, "windows.json", windows)?;
    write_json(dir, "best.json", &report)?;
    Ok(report)
}

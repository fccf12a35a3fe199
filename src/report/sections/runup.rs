//! The transient run section: the run-up figures (with the steady sweep of
//! the same pair overlaid) and the Campbell diagram.

use crate::report::content::RunupResults;
use crate::report::format::{rpm, sig};
use crate::report::render::{Block, Section};
use crate::report::ResultSet;
use std::path::Path;

/// The transient runs: figures (the dynamic factor over speed with the
/// steady sweep of the same pair overlaid, when the report has one) and the
/// Campbell diagram.
pub(in crate::report) fn runup(dir: &Path, sets: &[ResultSet]) -> Option<Section> {
    let runs: Vec<&ResultSet> = sets
        .iter()
        .filter(|s| s.get::<RunupResults>().is_some())
        .collect();
    if runs.is_empty() {
        return None;
    }
    let mut blocks = vec![];
    for set in runs {
        let Some(RunupResults { report, cycles }) = set.get::<RunupResults>() else {
            continue;
        };
        let p = &report.spec.profile;
        let knots: Vec<String> = p
            .iter()
            .map(|(t, r)| format!("{} s: {} rpm", sig(*t, 4), rpm(*r)))
            .collect();
        blocks.push(Block::Para(format!(
            "{}: speed profile {} (piecewise linear; the mesh phase is the integral of the mesh frequency); {} mesh cycles, {:.2e} RK4 steps.",
            set.rel,
            knots.join(" → "),
            report.cycles,
            report.steps as f64
        )));
        let steady: Vec<(f64, f64)> = sets
            .iter()
            .find_map(|s| {
                let (_, pts) = s.sweep()?;
                (s.is_speed_sweep()
                    && s.parameters().dimensionless == set.parameters().dimensionless)
                    .then_some(pts)
            })
            .map(|pts| {
                pts.iter()
                    .filter_map(|p| Some((p.point.rpm?, p.point.dynamic_factor?)))
                    .collect()
            })
            .unwrap_or_default();
        let mut fig = set.dir.join("runup.svg");
        if !steady.is_empty() {
            let out = dir.join("report_points");
            let stem = out.join(format!("{}-over-steady", report.study).replace(['/', ' '], "_"));
            let f = crate::results::runup::runup_figure(
                &report.study,
                report.parameters.model,
                cycles,
                &steady,
            );
            if std::fs::create_dir_all(&out).is_ok() && crate::plot::write_figure(&stem, &f).is_ok()
            {
                fig = stem.with_extension("svg");
            }
        }
        if fig.is_file() {
            blocks.push(Block::Figure {
                svg: fig,
                caption: "Response envelope and dynamic factor per mesh cycle over the instantaneous speed: the run-up blue (max) and green (min), the run-down vermillion and purple (the steady sweep's points black over it when the report has one).".into(),
            });
        }
        let camp = set.dir.join("campbell.svg");
        if camp.is_file() {
            blocks.push(Block::Figure {
                svg: camp,
                caption: "Campbell diagram: short-time spectrum of X over speed, colour: amplitude in dB (re 1 µm for a physical study, re b otherwise) over the 60 dB below the strongest cell; thin solid lines: mesh orders 1x-3x, dotted: half orders (drawn when the run passes through period 2), dashed: natural frequencies in permanent contact, named by mode.".into(),
            });
        }
    }
    Some(Section {
        id: "runup".into(),
        title: "Transient run".into(),
        blocks,
    })
}

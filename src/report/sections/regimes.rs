//! The motion regimes section: the regime table and the bifurcation diagram
//! of every sweep.

use crate::report::findings::run_name;
use crate::report::format::{opt, rpm, sig, signed};
use crate::report::render::{Block, Section};
use crate::report::ResultSet;
use crate::sweep::Start;

/// Regime tables and bifurcation diagrams of every sweep.
pub(in crate::report) fn regimes(sets: &[ResultSet]) -> Option<Section> {
    let sweeps: Vec<&ResultSet> = sets.iter().filter(|s| s.sweep().is_some()).collect();
    if sweeps.is_empty() {
        return None;
    }
    let mut blocks = vec![];
    for set in sweeps {
        let Some((sum, _)) = set.sweep() else {
            continue;
        };
        let speed = set.is_speed_sweep();
        let label = &sum.parameter_label;
        let mut header = vec!["direction".to_string()];
        if speed {
            header.extend(["Omega".into(), "speed (rpm)".into()]);
        } else {
            header.push(label.to_string());
        }
        header.extend([
            "class".into(),
            "points".into(),
            "LLE per tau".into(),
            "max dynamic factor".into(),
        ]);
        let rows = sum
            .regime_intervals
            .iter()
            .map(|v| {
                let mut cells = vec![run_name(v.direction).to_string()];
                if speed {
                    cells.push(format!(
                        "{:.3}–{:.3}",
                        v.from_omega.unwrap_or(f64::NAN),
                        v.to_omega.unwrap_or(f64::NAN)
                    ));
                    cells.push(format!(
                        "{}–{}",
                        rpm(v.from_rpm.unwrap_or(f64::NAN)),
                        rpm(v.to_rpm.unwrap_or(f64::NAN))
                    ));
                } else {
                    cells.push(format!("{}–{}", sig(v.from, 4), sig(v.to, 4)));
                }
                cells.push(v.class.to_string());
                cells.push(v.points.to_string());
                cells.push(match (v.lle_min, v.lle_max) {
                    (Some(lo), Some(hi)) => format!("{} … {}", signed(lo, 2), signed(hi, 2)),
                    _ => "–".into(),
                });
                cells.push(opt(v.max_dynamic_factor, |d| format!("{d:.2}")));
                let attrs = vec![
                    ("data-from".to_string(), format!("{:e}", v.from)),
                    ("data-to".to_string(), format!("{:e}", v.to)),
                    ("data-class".to_string(), v.class.to_string()),
                    ("data-direction".to_string(), v.direction.name().to_string()),
                ];
                (cells, attrs)
            })
            .collect();
        let start = match sum.sweep.start {
            Start::Continue => "continue",
            Start::Fresh => "fresh",
        };
        blocks.push(Block::Para(format!(
            "{} — sweep of {} ({} points per direction, {}); classes from the Poincaré points backed by the LLE.",
            set.rel, label, sum.sweep.axis.points, start
        )));
        blocks.push(Block::Table {
            header,
            rows,
            row_class: "regime".into(),
        });
        let fig = set.dir.join("bifurcation.svg");
        if fig.is_file() {
            blocks.push(Block::Figure {
                svg: fig,
                caption: format!(
                    "Bifurcation diagram of the dynamic transmission error {} (Poincaré section once per mesh period) over {label}, with the largest Lyapunov exponent beneath.",
                    set.parameters().model.observable()
                ),
            });
        }
    }
    Some(Section {
        id: "regimes".into(),
        title: "Motion regimes and bifurcation diagrams".into(),
        blocks,
    })
}

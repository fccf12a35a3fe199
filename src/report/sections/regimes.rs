//! The motion regimes section: the regime table and the bifurcation diagram
//! of every sweep, and a rated sweep's ISO 6336 verdict with its figures.

use crate::report::findings::run_name;
use crate::report::format::{opt, rpm, sig, signed, span};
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
                    cells.push(span(
                        format!("{:.3}", v.from_omega.unwrap_or(f64::NAN)),
                        format!("{:.3}", v.to_omega.unwrap_or(f64::NAN)),
                        "–",
                    ));
                    cells.push(span(
                        rpm(v.from_rpm.unwrap_or(f64::NAN)),
                        rpm(v.to_rpm.unwrap_or(f64::NAN)),
                        "–",
                    ));
                } else {
                    cells.push(span(sig(v.from, 4), sig(v.to, 4), "–"));
                }
                cells.push(v.class.to_string());
                cells.push(v.points.to_string());
                cells.push(match (v.lle_min, v.lle_max) {
                    (Some(lo), Some(hi)) => span(signed(lo, 2), signed(hi, 2), " … "),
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
        if let Some(r) = &sum.rating {
            blocks.extend(rating_blocks(set, r));
        }
    }
    Some(Section {
        id: "regimes".into(),
        title: "Motion regimes and bifurcation diagrams".into(),
        blocks,
    })
}

/// A rated sweep: where the nonlinear dynamic load fails the ISO 6336
/// rating, which gear and mode limit it, and the safety-factor and
/// dynamic-factor figures.
fn rating_blocks(set: &ResultSet, r: &crate::results::sweep::SweepRating) -> Vec<Block> {
    let worst = |f: fn(&crate::results::sweep::DirectionRating) -> (f64, f64)| {
        r.directions
            .iter()
            .map(f)
            .min_by(|a, b| a.0.total_cmp(&b.0))
    };
    let (h, f) = (worst(|d| d.min_s_h), worst(|d| d.min_s_f));
    let lowest = match (h, f) {
        (Some(h), Some(f)) => format!(
            " The smallest safety factors with the nonlinear dynamic load are S_H {:.3} and S_F {:.3} (required {} and {}).",
            h.0, f.0, r.required[0], r.required[1]
        ),
        _ => String::new(),
    };
    let ranges = if r.failing.is_empty() {
        "The nonlinear dynamic load keeps the ISO 6336 rating over the whole sweep.".to_string()
    } else {
        let list: Vec<String> = r
            .failing
            .iter()
            .map(|x| {
                let span = match (x.from_rpm, x.to_rpm) {
                    (Some(a), Some(b)) => format!("{} – {}", rpm(a.min(b)), rpm(a.max(b))),
                    _ => format!(
                        "{} – {}",
                        sig(x.from.min(x.to), 4),
                        sig(x.from.max(x.to), 4)
                    ),
                };
                format!(
                    "{span} ({}, S_H down to {:.3}, S_F down to {:.3}; {} limits the load)",
                    x.direction.name(),
                    x.min_s_h,
                    x.min_s_f,
                    x.limited_by
                )
            })
            .collect();
        format!(
            "The nonlinear dynamic load FAILS the ISO 6336 rating over {}.",
            list.join("; ")
        )
    };
    let mut blocks = vec![Block::Para(format!(
        "ISO 6336-2/-3 rating of {} ({}), each point with its own dynamic factor in the place of K_v. {ranges}{lowest}",
        set.rel, r.material
    ))];
    blocks.extend(Block::figures_in(
        &set.dir,
        &[
            (
                "rating.svg",
                "Safety factors against pitting (S_H) and root breakage (S_F), the smaller gear, with the nonlinear dynamic load per sweep direction and with ISO's K_v, against the required minima.".into(),
            ),
            (
                "dynamic_factor.svg",
                "Dynamic factor over speed per sweep direction against ISO 6336-1's K_v and the allowable dynamic factor of the rating.".into(),
            ),
        ],
    ));
    blocks
}

//! `frf.svg/png`: X per mesh order and the linear dynamic factor over
//! speed, the instability tongues marked.

use super::row::{FrfRow, ORDERS};
use super::stability::Tongue;
use crate::model::ModelKind;
use crate::plot::{Figure, Mark, Panel, Series};

/// 20 log10 of `v`, or nothing for zero.
fn db(v: f64) -> f64 {
    if v > 0.0 {
        20.0 * v.log10()
    } else {
        f64::NAN
    }
}

/// The runs of consecutive rows with a steady response (a line is not
/// drawn across an instability tongue).
fn steady_runs(rows: &[FrfRow]) -> Vec<&[FrfRow]> {
    rows.split(|r| !r.stable())
        .filter(|r| !r.is_empty())
        .collect()
}

/// One line per steady run, the label on the first.
fn run_series(
    rows: &[FrfRow],
    label: &str,
    color: (u8, u8, u8),
    y: &dyn Fn(&FrfRow) -> Option<(f64, f64)>,
) -> Vec<Series> {
    steady_runs(rows)
        .into_iter()
        .enumerate()
        .map(|(k, run)| Series {
            label: if k == 0 {
                label.to_string()
            } else {
                String::new()
            },
            points: run.iter().filter_map(y).collect(),
            color,
            mark: Mark::Line(2),
        })
        .collect()
}

/// The figure: X per mesh order (dB re 1 um, or re b) and the linear
/// dynamic factor (with ISO K_v) over speed, the instability tongues
/// (no steady response) marked by their located edges.
pub fn figure(study: &str, model: ModelKind, rows: &[FrfRow], tongues: &[Tongue]) -> Figure {
    let o = model.observable();
    let physical = rows.iter().all(|r| r.rpm.is_some())
        && rows
            .iter()
            .all(|r| r.steady.as_ref().is_none_or(|s| s.x_um.is_some()));
    let xs = |r: &FrfRow| {
        if physical {
            r.rpm.unwrap_or(r.omega)
        } else {
            r.omega
        }
    };
    let colors = [
        crate::plot::PALETTE[0],
        crate::plot::PALETTE[1],
        crate::plot::PALETTE[2],
    ];
    let mut orders: Vec<Series> = vec![];
    for k in 0..ORDERS {
        orders.extend(run_series(
            rows,
            &format!("order {}", k + 1),
            colors[k],
            &|r: &FrfRow| {
                let s = r.steady.as_ref()?;
                let a = if physical {
                    s.x_um.map_or(f64::NAN, |x| x[k])
                } else {
                    s.x[k]
                };
                Some((xs(r), db(a)))
            },
        ));
    }
    let mut df = run_series(
        rows,
        "linear dynamic factor",
        crate::plot::PALETTE[0],
        &|r: &FrfRow| Some((xs(r), r.dynamic_factor()?)),
    );
    if rows.iter().any(|r| r.iso_kv.is_some()) {
        df.push(Series {
            label: "ISO 6336-1 K_v".into(),
            points: rows
                .iter()
                .filter_map(|r| Some((xs(r), r.iso_kv?)))
                .collect(),
            color: crate::plot::PALETTE[3],
            mark: Mark::Line(2),
        });
    }
    let lost: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.stable() && !r.in_contact())
        .filter_map(|r| Some((xs(r), r.dynamic_factor()?)))
        .collect();
    if !lost.is_empty() {
        df.push(Series {
            label: "contact lost (linear answer invalid)".into(),
            points: lost,
            color: crate::plot::PALETTE[5],
            mark: Mark::Dots(3),
        });
    }
    let top_df = rows
        .iter()
        .filter_map(FrfRow::dynamic_factor)
        .chain(rows.iter().filter_map(|r| r.iso_kv))
        .fold(1.0f64, f64::max);
    let mut notes = vec![];
    for (k, t) in tongues.iter().enumerate() {
        let (a, b) = match (physical, t.rpm) {
            (true, Some(r)) => r,
            _ => t.omega,
        };
        for (e, x) in [a, b].into_iter().enumerate() {
            df.push(Series {
                label: if k == 0 && e == 0 {
                    "instability tongue (no steady response)".into()
                } else {
                    String::new()
                },
                points: vec![(x, 0.0), (x, top_df)],
                color: crate::plot::PALETTE[6],
                mark: Mark::Dashed(2),
            });
        }
        notes.push(crate::plot::Note {
            at: (0.5 * (a + b), 0.9 * top_df),
            text: "unstable".into(),
            color: crate::plot::PALETTE[6],
            size: 13,
        });
    }
    let x_label = if physical {
        "pinion speed (rpm)"
    } else {
        "Omega = w_h / w_n"
    };
    // rpm on the bottom, Omega on top (the figures' one rule for speed).
    let top = rows
        .iter()
        .find_map(|r| Some(r.rpm? / r.omega).filter(|k| physical && k.is_finite() && *k > 0.0))
        .map(crate::results::axes::omega_top);
    Figure {
        title: format!("{study}: linear response in permanent contact"),
        panels: vec![
            Panel {
                caption: String::new(),
                x_label: x_label.into(),
                y_label: if physical {
                    format!("{o} amplitude (dB re 1 um)")
                } else {
                    format!("{o} amplitude (dB re b)")
                },
                series: orders,
                x_range: None,
                weight: 1.0,
                top,
                ..Default::default()
            },
            Panel {
                caption: String::new(),
                x_label: x_label.into(),
                y_label: "dynamic factor".into(),
                series: df,
                x_range: None,
                weight: 0.8,
                notes,
                ..Default::default()
            },
        ],
        size: (1100, 820),
    }
}

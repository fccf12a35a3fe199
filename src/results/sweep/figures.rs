//! The figures of a sweep: the bifurcation diagram over the LLE curve, and
//! the dynamic factor over speed with ISO 6336-1 K_v.

use super::classes::{class_colour, class_label, sorted_labels};
use super::columns::kv_model;
use crate::plot::{Figure, Mark, Panel, Series, PALETTE};
use crate::results::axes::XAxis;
use crate::study::{Knob, Study};
use crate::sweep::{DirectionRun, PointOutcome, Start, SweepSpec};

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

/// How the Poincaré observable is drawn: in units of b, or — when b itself
/// is swept — physically, x = X·b in µm, since in units of the swept b a
/// smaller backlash looks like a larger motion (the seed's backlash sweep
/// rose to X = 19 at b = 0.01 mm with x nearly constant).
#[derive(Debug, Clone, Copy)]
enum Observable {
    /// X as the model states it (units of b).
    UnitsOfB,
    /// x in µm: the half backlash in µm is the swept value times this.
    Micrometres(f64),
}

impl Observable {
    fn of(knob: &Knob) -> Self {
        match knob.name() {
            "mesh.half_backlash_mm" => Self::Micrometres(1e3),
            "mesh.total_backlash_um" => Self::Micrometres(0.5),
            _ => Self::UnitsOfB,
        }
    }

    /// The drawn value of observable `x` at swept value `v`.
    fn at(self, v: f64, x: f64) -> f64 {
        match self {
            Self::UnitsOfB => x,
            Self::Micrometres(b_um_per_v) => x * v * b_um_per_v,
        }
    }

    fn label(self, study: &Study) -> String {
        match self {
            Self::UnitsOfB => study.case.model.observable_label().into(),
            Self::Micrometres(_) => "dynamic transmission error x = X·b (µm)".into(),
        }
    }
}

/// `(drawn x, drawn X)` of the last Poincaré points of the kept points of
/// a run.
fn cloud(
    run: &DirectionRun,
    axis: &XAxis,
    y: Observable,
    keep: impl Fn(&PointOutcome) -> bool,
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
                .map(move |q| (axis.at(*v), y.at(*v, q.0)))
        })
        .collect()
}

/// `(drawn x, LLE)` of the kept points of a run.
fn lle_curve(
    run: &DirectionRun,
    axis: &XAxis,
    keep: impl Fn(&PointOutcome) -> bool,
) -> Vec<(f64, f64)> {
    run.values
        .iter()
        .zip(&run.points)
        .filter(|(_, p)| keep(p))
        .filter_map(|(v, p)| {
            p.as_ref()
                .ok()
                .and_then(|p| p.lle.map(|l| (axis.at(*v), l)))
        })
        .collect()
}

/// The bifurcation diagram of X over the LLE curve.
pub fn bifurcation_figure(study: &Study, spec: &SweepSpec, runs: &[DirectionRun]) -> Figure {
    let both = runs.len() > 1;
    let axis = XAxis::of(&spec.axis.param, study.rpm_per_omega());
    let y = Observable::of(&spec.axis.param);
    let vals = runs
        .iter()
        .flat_map(|r| r.values.iter().map(|v| axis.at(*v)));
    let lo = vals.clone().fold(f64::INFINITY, f64::min);
    let hi = vals.fold(f64::NEG_INFINITY, f64::max);
    let x_range = if hi > lo { Some((lo, hi)) } else { None };
    let mut top = vec![];
    let mut bottom = vec![];
    for (d, run) in runs.iter().enumerate() {
        let dname = run.direction.name();
        if both {
            // The second direction in rings under the first's dots, so
            // neither hides the other where they coincide.
            top.insert(
                0,
                Series {
                    label: format!("Poincaré points, sweep {dname}"),
                    points: cloud(run, &axis, y, |_| true),
                    color: PALETTE[d],
                    mark: if d == 0 {
                        Mark::Dots(1)
                    } else {
                        Mark::Rings(2)
                    },
                },
            );
        } else {
            for l in run_labels(run) {
                top.push(Series {
                    label: l.clone(),
                    points: cloud(run, &axis, y, |p| class_label(p) == l),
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
            points: lle_curve(run, &axis, |_| true),
            color: if both { PALETTE[d] } else { PALETTE[6] },
            mark: Mark::Line(if both { 2 } else { 1 }),
        });
    }
    if !both {
        if let Some(run) = runs.first() {
            for l in run_labels(run) {
                bottom.push(Series {
                    label: String::new(),
                    points: lle_curve(run, &axis, |p| class_label(p) == l),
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
            study.name, axis.label
        ),
        size: (1200, 900),
        panels: vec![
            Panel {
                caption: "Poincaré section (once per mesh period)".into(),
                x_label: axis.label.clone(),
                y_label: y.label(study),
                series: top,
                x_range,
                weight: 1.6,
                top: axis.top.clone(),
                ..Default::default()
            },
            Panel {
                caption: "Largest Lyapunov exponent".into(),
                x_label: axis.label.clone(),
                y_label: "LLE (per tau = w_n t)".into(),
                series: bottom,
                x_range,
                weight: 1.0,
                ..Default::default()
            },
        ],
    }
}

/// Dynamic factor over speed per direction, with ISO 6336-1 K_v (method B)
/// when the study has a drawing with an accuracy grade, and the allowable
/// dynamic factor of its ISO 6336 rating when it has a `[rating]`.
pub fn dynamic_factor_figure(study: &Study, spec: &SweepSpec, runs: &[DirectionRun]) -> Figure {
    let axis = XAxis::of(&spec.axis.param, study.rpm_per_omega());
    let mut series = vec![];
    for (d, run) in runs.iter().enumerate() {
        series.push(Series {
            label: format!("nonlinear model, sweep {}", run.direction.name()),
            points: run
                .values
                .iter()
                .zip(&run.points)
                .filter_map(|(v, p)| p.as_ref().ok().map(|p| (axis.at(*v), p.dynamic_factor)))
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
                        .map(|r| (axis.at(*v), kv.at(r).kv))
                })
                .collect(),
            color: PALETTE[6],
            mark: Mark::Line(1),
        });
    }
    if let (Some(rating), Some(run)) = (study.case.rating.as_deref(), runs.first()) {
        // The largest dynamic factor the ISO 6336 rating allows at each
        // speed: above it a flank or a root fails its minimum safety factor.
        series.push(Series {
            label: format!(
                "allowable (ISO 6336-2/-3: S_H >= {}, S_F >= {})",
                rating.spec.s_h_min, rating.spec.s_f_min
            ),
            points: run
                .values
                .iter()
                .zip(&run.points)
                .filter_map(|(v, p)| {
                    Some((axis.at(*v), p.as_ref().ok()?.allowable_dynamic_factor?))
                })
                .collect(),
            color: PALETTE[3],
            mark: Mark::Line(1),
        });
    }
    Figure {
        title: format!("{} — dynamic factor over speed", study.name),
        size: (1100, 600),
        panels: vec![Panel {
            caption: "max tooth contact force / static force".into(),
            x_label: axis.label.clone(),
            top: axis.top.clone(),
            y_label: "dynamic factor".into(),
            series,
            x_range: None,
            weight: 1.0,
            ..Default::default()
        }],
    }
}

/// ISO 6336 safety factors over speed (studies with `[rating]`): the
/// smaller gear's `S_H` (top) and `S_F` (bottom) with the nonlinear
/// dynamic factor per direction, with ISO's `K_v`, and the required minima.
pub fn rating_figure(study: &Study, spec: &SweepSpec, runs: &[DirectionRun]) -> Option<Figure> {
    let rating = study.case.rating.as_deref()?;
    let axis = XAxis::of(&spec.axis.param, study.rpm_per_omega());
    // ISO's rating at each speed of the first path, once for both panels:
    // `(x, [S_H, S_F])`.
    let iso: Vec<(f64, [f64; 2])> = runs
        .first()
        .map(|run| {
            run.values
                .iter()
                .zip(&run.points)
                .filter_map(|(v, p)| {
                    let at = rating.iso(p.as_ref().ok()?.rpm?);
                    Some((axis.at(*v), [at.s_h_min(), at.s_f_min()]))
                })
                .collect()
        })
        .unwrap_or_default();
    let panel = |pitting: bool| {
        let k = usize::from(!pitting);
        let mut series = vec![];
        for (d, run) in runs.iter().enumerate() {
            series.push(Series {
                label: format!("nonlinear dynamic load, sweep {}", run.direction.name()),
                points: run
                    .values
                    .iter()
                    .zip(&run.points)
                    .filter_map(|(v, p)| Some((axis.at(*v), p.as_ref().ok()?.safety?[k])))
                    .collect(),
                color: PALETTE[d],
                mark: Mark::Line(2),
            });
        }
        series.push(Series {
            label: "ISO 6336-1 K_v (method B)".into(),
            points: iso.iter().map(|&(x, s)| (x, s[k])).collect(),
            color: PALETTE[6],
            mark: Mark::Line(1),
        });
        let min = if pitting {
            rating.spec.s_h_min
        } else {
            rating.spec.s_f_min
        };
        series.push(Series {
            label: format!("required minimum {min}"),
            points: iso.iter().map(|&(x, _)| (x, min)).collect(),
            color: PALETTE[3],
            mark: Mark::Dashed(1),
        });
        Panel {
            caption: if pitting {
                "pitting (ISO 6336-2), the smaller of pinion and wheel".into()
            } else {
                "tooth-root breakage (ISO 6336-3), the smaller of pinion and wheel".into()
            },
            x_label: axis.label.clone(),
            top: if pitting { axis.top.clone() } else { None },
            y_label: if pitting { "S_H".into() } else { "S_F".into() },
            series,
            x_range: None,
            weight: 1.0,
            ..Default::default()
        }
    };
    Some(Figure {
        title: format!(
            "{} — ISO 6336 safety factors over speed ({})",
            study.name,
            rating.material_label()
        ),
        size: (1100, 800),
        panels: vec![panel(true), panel(false)],
    })
}

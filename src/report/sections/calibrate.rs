//! The calibration section: which parameters the observations pin down and
//! how well the calibrated model reproduces them — the verdict, the
//! unknowns, the fit per regime interval, steady point and Campbell track, and the
//! figures of observed against calibrated.

use crate::report::content::{CalibratedUnknown, CalibrationRecord, CalibrationResults};
use crate::report::format::sig;
use crate::report::render::{Block, Section, TableRow};
use crate::report::ResultSet;

/// The share of the observed speed range whose class agrees, in percent.
fn agreement(disagreement: Option<f64>) -> String {
    disagreement.map_or("-".into(), |d| format!("{:.0} %", 100.0 * (1.0 - d)))
}

/// The root mean squared log ratio of the points as a typical error.
fn typical_error(points: Option<f64>) -> String {
    points.map_or("-".into(), |p| {
        format!("{:.1} %", 100.0 * (p.sqrt().exp() - 1.0))
    })
}

/// The verdict in one paragraph: what is pinned down, what is not, and how
/// well the calibrated model reproduces the observations.
pub(in crate::report) fn calibration_verdict(r: &CalibrationRecord) -> String {
    let names = |identified: bool| -> Vec<String> {
        r.unknowns
            .iter()
            .filter(|u| u.identified == identified)
            .map(|u| format!("{} = {}", u.key, sig(u.fitted, 4)))
            .collect()
    };
    let (pinned, flat) = (names(true), names(false));
    let mut s = match pinned.is_empty() {
        true => "The observations pin down none of the unknowns".to_string(),
        false => format!("The observations pin down {}", pinned.join(", ")),
    };
    if !flat.is_empty() {
        let keys = |at_minimum: bool, interval: bool| -> Vec<&str> {
            r.unknowns
                .iter()
                .filter(|u| {
                    !u.identified
                        && u.at_minimum == at_minimum
                        && (at_minimum && u.interval_95.is_some()) == interval
                        && !one_sided(u, r.score_after)
                })
                .map(|u| u.key.as_str())
                .collect()
        };
        let (flat_keys, short, wide) = (keys(true, false), keys(false, false), keys(true, true));
        if !wide.is_empty() {
            s.push_str(&format!(
                "; they do not confine {} (its 95 % interval at the stated noise reaches its bounds or is wider than allowed)",
                wide.join(", ")
            ));
        }
        if !flat_keys.is_empty() {
            let (it, its) = match flat_keys.len() {
                1 => ("it", "its value is"),
                _ => ("each of them", "their values are"),
            };
            s.push_str(&format!(
                "; they cannot identify {} (the score is flat in {it} at ±10 %: {its} not a recovery)",
                flat_keys.join(", ")
            ));
        }
        let edges: Vec<&str> = r
            .unknowns
            .iter()
            .filter(|u| !u.identified && one_sided(u, r.score_after))
            .map(|u| u.key.as_str())
            .collect();
        if !edges.is_empty() {
            s.push_str(&format!(
                "; they bound {} on one side only (the score rises at one ±10 % step and not at the other: the fitted value is the edge of a plateau of equal scores, not a value)",
                edges.join(", ")
            ));
        }
        if !short.is_empty() {
            s.push_str(&format!(
                "; the search stopped short of the minimum in {} (a ±10 % step lowers the score: raise calibrate.budget)",
                short.join(", ")
            ));
        }
    }
    s.push_str(&format!(
        ". Score {} with the study's values, {} calibrated",
        sig(r.score_before, 3),
        sig(r.score_after, 3)
    ));
    if r.after.regimes.is_some() {
        s.push_str(&format!(
            "; the regime table agrees over {} of the observed speed range (study's values: {})",
            agreement(r.after.regimes),
            agreement(r.before.regimes)
        ));
    }
    if r.after.points.is_some() {
        s.push_str(&format!(
            "; the steady amplitudes are matched within a typical {} (study's values: {})",
            typical_error(r.after.points),
            typical_error(r.before.points)
        ));
    }
    if r.after.campbell.is_some() {
        s.push_str(&format!(
            "; the measured Campbell matrix's mesh-order tracks within a typical {} ({} track points; study's values: {})",
            typical_error(r.after.campbell),
            r.after.track_fit.len(),
            typical_error(r.before.campbell)
        ));
    }
    s.push('.');
    s
}

/// Calibrations: the verdict, the unknowns, the fits, the figures.
pub(in crate::report) fn calibrate(sets: &[ResultSet]) -> Option<Section> {
    let mut blocks = vec![];
    for set in sets {
        let Some(CalibrationResults(r)) = set.get::<CalibrationResults>() else {
            continue;
        };
        blocks.push(Block::Verdict(format!(
            "{}: {}",
            r.study,
            calibration_verdict(r)
        )));
        let rows: Vec<TableRow> = r
            .unknowns
            .iter()
            .map(|u| {
                (
                    vec![
                        u.key.clone(),
                        format!("{} .. {}", sig(u.min, 4), sig(u.max, 4)),
                        sig(u.start, 4),
                        sig(u.fitted, 4),
                        u.interval_95
                            .map(|[a, b]| format!("{} .. {}", sig(a, 4), sig(b, 4)))
                            .unwrap_or_else(|| "–".into()),
                        match (u.identified, u.at_minimum) {
                            (true, _) => "yes",
                            (false, false) => "no: not at a minimum",
                            (false, true) if one_sided(u, r.score_after) => {
                                "no: one-sided (a bound)"
                            }
                            (false, true) if u.interval_95.is_some() => "no: not confined",
                            (false, true) => "no: flat",
                        }
                        .into(),
                        sig(u.score_change, 3),
                    ],
                    vec![],
                )
            })
            .collect();
        blocks.push(Block::Table {
            header: [
                "unknown",
                "bounds",
                "study's value",
                "fitted",
                "95 % interval",
                "identified",
                "score change at ±10 %",
            ]
            .map(String::from)
            .to_vec(),
            rows,
            row_class: "design".into(),
        });
        if !r.after.regime_fit.is_empty() {
            let rows: Vec<TableRow> = r
                .after
                .regime_fit
                .iter()
                .zip(&r.before.regime_fit)
                .map(|(a, b)| {
                    (
                        vec![
                            format!("{} .. {}", sig(a.from_omega, 4), sig(a.to_omega, 4)),
                            a.direction.clone(),
                            a.observed.clone(),
                            b.model.join(", "),
                            a.model.join(", "),
                            format!("{:.0} %", 100.0 * a.agreement),
                        ],
                        vec![],
                    )
                })
                .collect();
            blocks.push(Block::Table {
                header: [
                    "Omega",
                    "direction",
                    "observed",
                    "model, study's values",
                    "model, calibrated",
                    "agree",
                ]
                .map(String::from)
                .to_vec(),
                rows,
                row_class: "design".into(),
            });
        }
        for (stem, caption) in [
            ("calibration_regimes", "The regime table as observed, with the study's values and calibrated: one band per sample of each interval, coloured by motion class."),
            ("calibration_points", "Steady points: observed amplitudes (dots) against the model with the study's values (dashed) and calibrated (line)."),
            ("calibration_campbell", "The measured Campbell matrix along the mesh-order tracks (dots; the stronger of the two columns bracketing each order's frequency) against the model's quasi-steady run through the same speeds with the study's values (dashed) and calibrated (line), dB re 1 µm of the transmission error X."),
        ] {
            let svg = set.dir.join(format!("{stem}.svg"));
            if svg.is_file() {
                blocks.push(Block::Figure {
                    svg,
                    caption: caption.into(),
                });
            }
        }
        blocks.push(Block::Para(format!(
            "{} distinct evaluations; the calibrated study is {}/calibrated.toml (it extends the input with the fitted values and runs as it is).",
            r.evaluations, set.rel
        )));
    }
    (!blocks.is_empty()).then(|| Section {
        id: "calibrate".into(),
        title: "Calibration".into(),
        blocks,
    })
}

/// An unknown at a minimum whose score rises (by more than the flatness
/// threshold of a calibration scoring `score`) at one ±10 % step only, and
/// no interval: a regime table's plateau edge.
fn one_sided(u: &CalibratedUnknown, score: f64) -> bool {
    u.at_minimum
        && u.interval_95.is_none()
        && !u.bounded
        && u.score_change > crate::calibrate::flatness(score)
}

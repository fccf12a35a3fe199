//! The verdict at the top of the report: one paragraph answering "is this
//! pair safe, where, and with which backlash", and the operating-speed
//! chart behind it — the speed range as bands, one row per evidence (the
//! speed sweep's run-up and run-down and both together, the robust
//! study's check over every case and start, ISO 6336-1's K_v regions),
//! coloured safe / periodic but overloaded / avoid / coexisting
//! attractors, with the required window and the resonance speed n_E1
//! marked. A designer pastes this chart into a design review.
//!
//! Rules (one place): a speed-sweep point is *safe* when periodic with a
//! dynamic factor at most the load limit, *overloaded* when periodic above
//! it, *avoid* otherwise (not periodic, unresolved, failed); each point
//! covers the speeds half-way to its neighbours. "Both directions" is the
//! worse of the two where they settle into the same motion and *coexisting
//! attractors* where run-up and run-down settle into different motions.
//! The robust row is safe over the stable window the robust study found
//! (every case, every start) and avoid from its first failure across the
//! rest of the required window. ISO's row: main resonance (N_S < N <=
//! 1.15) avoid, the intermediate range (1.15 < N < 1.5) overloaded, the
//! sub- and supercritical ranges safe.

use super::content::RobustResults;
use super::format::rpm;
use super::render::Block;
use super::ResultSet;
use crate::plot::{write_bands, BandChart, BandMark, BandRow};
use crate::results::axes::{omega_top, RPM_LABEL};
use crate::results::sweep::PointRow;
use crate::sweep::Direction;
use std::path::Path;

/// What a speed is, by one piece of evidence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verdict {
    /// Periodic with a dynamic factor at most the load limit.
    Safe,
    /// Periodic, dynamic factor above the load limit.
    Overloaded,
    /// Run-up and run-down settle into different motions.
    Coexisting,
    /// Not periodic (chaotic, quasi-periodic, unresolved) or failed.
    Avoid,
}

impl Verdict {
    /// Colour on the chart.
    pub fn colour(self) -> (u8, u8, u8) {
        match self {
            Verdict::Safe => (0, 158, 115),
            Verdict::Overloaded => (230, 159, 0),
            Verdict::Coexisting => (204, 121, 167),
            Verdict::Avoid => (213, 40, 40),
        }
    }

    /// Name in the legend and the text.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Safe => "safe",
            Verdict::Overloaded => "periodic but overloaded",
            Verdict::Coexisting => "coexisting attractors",
            Verdict::Avoid => "avoid",
        }
    }
}

/// A speed interval with its verdict, rpm.
pub type Band = (f64, f64, Verdict);

/// A point's speed (rpm), verdict and motion (class and period).
type Judged = (f64, Verdict, (String, Option<usize>));

/// One direction's verdict per point in ascending speed.
fn direction_points(points: &[PointRow], d: Direction, limit: f64) -> Vec<Judged> {
    let mut out: Vec<_> = points
        .iter()
        .filter(|p| p.direction == d)
        .filter_map(|p| {
            let x = p.point.rpm?;
            let periodic = p.point.class.is_periodic();
            let v = match p.point.dynamic_factor {
                Some(df) if periodic && df <= limit => Verdict::Safe,
                Some(_) if periodic => Verdict::Overloaded,
                _ => Verdict::Avoid,
            };
            Some((x, v, (p.point.class.to_string(), p.point.period)))
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Bands from points: each covers the speeds half-way to its neighbours;
/// neighbours of one verdict merge.
fn bands_of(points: &[(f64, Verdict)]) -> Vec<Band> {
    let n = points.len();
    let mut out: Vec<Band> = vec![];
    for (i, &(x, v)) in points.iter().enumerate() {
        let lo = if i == 0 {
            x
        } else {
            0.5 * (points[i - 1].0 + x)
        };
        let hi = if i + 1 == n {
            x
        } else {
            0.5 * (x + points[i + 1].0)
        };
        match out.last_mut() {
            Some(last) if last.2 == v => last.1 = hi,
            _ => out.push((lo, hi, v)),
        }
    }
    out
}

/// The run-up, run-down and both-directions rows of a speed sweep.
pub fn sweep_rows(points: &[PointRow], limit: f64) -> Vec<(String, Vec<Band>)> {
    let up = direction_points(points, Direction::Up, limit);
    let down = direction_points(points, Direction::Down, limit);
    let strip = |v: &[Judged]| -> Vec<(f64, Verdict)> { v.iter().map(|p| (p.0, p.1)).collect() };
    let mut rows = vec![];
    if !up.is_empty() {
        rows.push(("run-up".to_string(), bands_of(&strip(&up))));
    }
    if !down.is_empty() {
        rows.push(("run-down".to_string(), bands_of(&strip(&down))));
    }
    if !up.is_empty() && !down.is_empty() {
        // The same grid both ways: pair the points by speed.
        let both: Vec<(f64, Verdict)> = up
            .iter()
            .filter_map(|u| {
                let d = down
                    .iter()
                    .find(|d| (d.0 - u.0).abs() <= 1e-9 * u.0.abs().max(1.0))?;
                let v = if u.2 != d.2 {
                    Verdict::Coexisting
                } else {
                    u.1.max(d.1)
                };
                Some((u.0, v))
            })
            .collect();
        rows.push(("both directions".to_string(), bands_of(&both)));
    }
    rows
}

/// The robust row: safe over the stable window, avoid from the first
/// failure to the end of the required window.
fn robust_row(r: &crate::results::robust::RobustReport) -> Option<(String, Vec<Band>)> {
    let rs = r.settings.robust.as_ref()?;
    let (lo, hi) = rs.required_rpm;
    let s = &r.verification;
    let mut bands = vec![];
    if let Some((a, b)) = s.window {
        bands.push((a, b, Verdict::Safe));
    } else if let Some((a, b)) = s.partial_window {
        bands.push((a, b, Verdict::Safe));
        if let Some(f) = &s.first_failure {
            bands.push((b.max(lo), hi.max(f.rpm), Verdict::Avoid));
        }
    } else {
        bands.push((lo, hi, Verdict::Avoid));
    }
    Some(("robust (every case, start)".to_string(), bands))
}

/// The ISO 6336-1 row from a drawing's K_v model over `(lo, hi)` rpm, and
/// the resonance speed n_E1.
fn iso_row(kv: &crate::geometry::KvModel, (lo, hi): (f64, f64)) -> (String, Vec<Band>) {
    let n = kv.resonance_speed_rpm;
    let cuts = [
        (0.0, kv.n_s, Verdict::Safe),
        (kv.n_s, 1.15, Verdict::Avoid),
        (1.15, 1.5, Verdict::Overloaded),
        (1.5, f64::INFINITY, Verdict::Safe),
    ];
    let bands = cuts
        .iter()
        .map(|&(a, b, v)| ((a * n).max(lo), (b * n).min(hi), v))
        .filter(|(a, b, _)| b > a)
        .collect();
    ("ISO 6336-1 K_v region".to_string(), bands)
}

/// The merged text of one row: the bands of each verdict, rpm.
fn ranges_text(bands: &[Band], v: Verdict) -> Vec<String> {
    bands
        .iter()
        .filter(|b| b.2 == v)
        .map(|b| format!("{}–{} rpm", rpm(b.0), rpm(b.1)))
        .collect()
}

/// The verdict paragraph and the operating-speed chart (written into
/// `dir/report_points/`), when the report has a speed sweep or a robust
/// study of a pair with physical scales.
pub(super) fn verdict(dir: &Path, sets: &[ResultSet], limit: f64) -> Vec<Block> {
    let sweep = sets.iter().find(|s| s.is_speed_sweep());
    let robust = sets
        .iter()
        .find_map(|s| s.get::<RobustResults>().map(|r| &r.0));
    let mut rows: Vec<(String, Vec<Band>)> = vec![];
    if let Some((_, points)) = sweep.and_then(|s| s.sweep()) {
        rows.extend(sweep_rows(points, limit));
    }
    if let Some(r) = robust.and_then(robust_row) {
        rows.push(r);
    }
    let all = rows.iter().flat_map(|r| r.1.iter());
    let lo = all.clone().map(|b| b.0).fold(f64::INFINITY, f64::min);
    let hi = all.map(|b| b.1).fold(f64::NEG_INFINITY, f64::max);
    if rows.is_empty() || hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return vec![];
    }
    let anchor = sweep.or_else(|| sets.iter().find(|s| s.get::<RobustResults>().is_some()));
    let params = anchor.map(ResultSet::parameters);
    let kv = params
        .and_then(|p| p.gear.as_ref())
        .and_then(|g| g.kv.as_ref());
    if let Some(kv) = kv {
        rows.push(iso_row(kv, (lo, hi)));
    }
    let mut text = vec![];
    let merged = rows
        .iter()
        .find(|r| r.0 == "both directions")
        .or_else(|| rows.first());
    if let Some((name, bands)) = merged {
        let safe = ranges_text(bands, Verdict::Safe);
        let avoid = ranges_text(bands, Verdict::Avoid);
        let coexist = ranges_text(bands, Verdict::Coexisting);
        let heavy = ranges_text(bands, Verdict::Overloaded);
        text.push(format!(
            "Over speed ({name}): safe (periodic, dynamic factor ≤ {limit:.1}) at {}",
            if safe.is_empty() {
                "no speed".into()
            } else {
                safe.join(", ")
            }
        ));
        if !avoid.is_empty() {
            text.push(format!("avoid {} (not periodic)", avoid.join(", ")));
        }
        if !coexist.is_empty() {
            text.push(format!(
                "coexisting attractors at {} (the motion depends on how the speed was reached)",
                coexist.join(", ")
            ));
        }
        if !heavy.is_empty() {
            text.push(format!("periodic but overloaded at {}", heavy.join(", ")));
        }
    }
    // The robust answer leads: it holds for every case and start, where
    // the sweep is one nominal pair from one start per speed.
    let mut verdict = match robust {
        Some(r) => format!(
            "Robust ({}, every case and start): {} Nominal pair, one start per speed: {}.",
            r.study,
            r.answer,
            text.join("; ")
        ),
        None => text.join("; ") + ".",
    };
    if let Some(kv) = kv {
        verdict.push_str(&format!(
            " ISO 6336-1 puts the main resonance at n_E1 = {} rpm.",
            rpm(kv.resonance_speed_rpm)
        ));
    }
    let mut blocks = vec![Block::Verdict(verdict)];
    if let Some(svg) = chart(dir, &rows, robust, kv, params, (lo, hi)) {
        blocks.push(Block::Figure {
            svg,
            caption: "Operating-speed verdict: one row per evidence over the pinion speed. Green safe (periodic, dynamic factor within the limit), amber periodic but overloaded, purple coexisting attractors (run-up and run-down settle into different motions), red avoid (not periodic, or the robust check fails for some case and start); ISO row: main resonance red, intermediate range amber. Black outline: the required window; dashed: ISO's resonance speed n_E1.".into(),
        });
    }
    blocks
}

fn chart(
    dir: &Path,
    rows: &[(String, Vec<Band>)],
    robust: Option<&crate::results::robust::RobustReport>,
    kv: Option<&crate::geometry::KvModel>,
    params: Option<&crate::results::ParameterRecord>,
    (lo, hi): (f64, f64),
) -> Option<std::path::PathBuf> {
    let per = params
        .and_then(|p| p.dimensionless.scale.as_ref())
        .map(|s| s.rpm_per_omega());
    let c = BandChart {
        title: "Operating-speed verdict".into(),
        x_label: RPM_LABEL.into(),
        x_range: (lo, hi),
        rows: rows
            .iter()
            .map(|(label, bands)| BandRow {
                label: label.clone(),
                bands: bands.iter().map(|b| (b.0, b.1, b.2.colour())).collect(),
            })
            .collect(),
        legend: [
            Verdict::Safe,
            Verdict::Overloaded,
            Verdict::Coexisting,
            Verdict::Avoid,
        ]
        .iter()
        .map(|v| (v.name().to_string(), v.colour()))
        .collect(),
        marks: kv
            .map(|k| BandMark {
                at: k.resonance_speed_rpm,
                label: format!("n_E1 {} rpm", rpm(k.resonance_speed_rpm)),
            })
            .filter(|m| m.at > lo && m.at < hi)
            .into_iter()
            .collect(),
        window: robust.and_then(|r| r.settings.robust.as_ref()).map(|rs| {
            (
                rs.required_rpm.0,
                rs.required_rpm.1,
                format!(
                    "required {}–{} rpm",
                    rpm(rs.required_rpm.0),
                    rpm(rs.required_rpm.1)
                ),
            )
        }),
        top: per.map(omega_top),
    };
    let out = dir.join("report_points");
    std::fs::create_dir_all(&out).ok()?;
    let stem = out.join("verdict-speed");
    let height = 150 + 56 * rows.len() as u32;
    write_bands(&stem, &c, (1100, height)).ok()?;
    Some(stem.with_extension("svg"))
}

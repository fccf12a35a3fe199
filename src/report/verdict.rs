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
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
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

/// One point of a sweep as judged: where it is drawn (rpm for a speed
/// sweep with physical scales, else the swept value), its verdict, motion
/// (class and period) and dynamic factor.
#[derive(Debug, Clone)]
struct Judged {
    x: f64,
    verdict: Verdict,
    motion: (String, Option<usize>),
    dynamic_factor: Option<f64>,
}

/// One line of the findings per band of a sweep (see [`finding_bands`]):
/// where, the verdict, the motions per direction and the largest dynamic
/// factor. `label`: the swept quantity's label (for a sweep not drawn in
/// rpm); `limit`: the load limit.
/// `located`: the safe intervals of the decision record (rpm, their ends
/// located), which a safe band's range states instead of its first and
/// last grid point, so that the findings and the record say one thing.
pub fn finding_lines(
    points: &[PointRow],
    limit: f64,
    speed: bool,
    label: &str,
    located: &[(f64, f64)],
) -> Vec<String> {
    let in_rpm = speed && points.iter().all(|p| p.point.rpm.is_some());
    let per = points
        .iter()
        .find_map(|p| Some(p.point.rpm? / p.point.omega?))
        .filter(|k| k.is_finite() && *k > 0.0);
    let at = |x: f64| {
        if in_rpm {
            format!("{} rpm", rpm(x))
        } else {
            format!("{} {label}", crate::report::format::sig(x, 3))
        }
    };
    finding_bands(points, limit, speed)
        .iter()
        .map(|b| {
            let (from, to) = if in_rpm && b.verdict == Verdict::Safe {
                located_range((b.from, b.to), located)
            } else {
                (b.from, b.to)
            };
            let range = if in_rpm {
                let omega = per
                    .map(|k| format!(" (Omega {:.3}–{:.3})", from / k, to / k))
                    .unwrap_or_default();
                format!("{}–{} rpm{omega}", rpm(from), rpm(to))
            } else {
                format!(
                    "{}–{} {label}",
                    crate::report::format::sig(b.from, 3),
                    crate::report::format::sig(b.to, 3)
                )
            };
            let what = match b.verdict {
                Verdict::Safe => "Runs smoothly".to_string(),
                Verdict::Overloaded if rated(points) => {
                    "Periodic but failing the ISO 6336 rating (S_H or S_F below its minimum with the nonlinear dynamic load)".to_string()
                }
                Verdict::Overloaded => format!("Periodic but heavily loaded (limit {limit:.1})"),
                Verdict::Coexisting if speed => {
                    "Coexisting attractors: run-up and run-down settle into different motions"
                        .into()
                }
                Verdict::Coexisting => {
                    "Coexisting attractors: the two sweep directions settle into different motions"
                        .into()
                }
                Verdict::Avoid => "Avoid".into(),
            };
            let same = b.classes.len() == 2 && b.classes[0].1 == b.classes[1].1;
            let motions = if same && b.verdict == Verdict::Coexisting {
                format!(
                    "{} both ways, on different orbits (dynamic factors more than {:.0} % apart)",
                    join(&b.classes[0].1),
                    100.0 * DISTINCT_LOAD
                )
            } else if same {
                format!("{} both ways", join(&b.classes[0].1))
            } else {
                b.classes
                    .iter()
                    .map(|(d, c)| format!("{} on {d}", join(c)))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let joined = if b.joined.is_empty() {
                String::new()
            } else {
                format!(
                    " (joined in, narrower than the grid spacing: {})",
                    b.joined
                        .iter()
                        .map(|(x, v)| format!("{} at {}", v.name(), at(*x)))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            };
            format!(
                "{range}: {what} — {motions}; dynamic factor up to {:.2}{joined}.",
                b.max_dynamic_factor
            )
        })
        .collect()
}

/// The located range of a safe band `(from, to)` (grid points): the
/// union of the located intervals that overlap it, else the band itself.
fn located_range((from, to): (f64, f64), located: &[(f64, f64)]) -> (f64, f64) {
    let over: Vec<&(f64, f64)> = located
        .iter()
        .filter(|(a, b)| *a <= to && *b >= from)
        .collect();
    if over.is_empty() {
        return (from, to);
    }
    (
        over.iter().map(|x| x.0).fold(f64::INFINITY, f64::min),
        over.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max),
    )
}

fn join(set: &std::collections::BTreeSet<String>) -> String {
    set.iter().cloned().collect::<Vec<_>>().join(" / ")
}

/// Where a sweep's points are drawn: rpm when every point of a speed sweep
/// has one, else the swept value.
fn x_of(points: &[PointRow], speed: bool) -> impl Fn(&PointRow) -> f64 {
    let rpm = speed && points.iter().all(|p| p.point.rpm.is_some());
    move |p: &PointRow| {
        if rpm {
            p.point.rpm.unwrap_or(p.value)
        } else {
            p.value
        }
    }
}

/// One direction's points, judged, in ascending x.
fn judged(
    points: &[PointRow],
    d: Direction,
    limit: f64,
    x: &dyn Fn(&PointRow) -> f64,
) -> Vec<Judged> {
    let mut out: Vec<Judged> = points
        .iter()
        .filter(|p| p.direction == d)
        .map(|p| {
            let periodic = p.point.class.is_periodic();
            // A rated study's limit is its ISO 6336 rating at the point's
            // speed (S_H >= S_Hmin and S_F >= S_Fmin with the point's own
            // dynamic factor); the fixed load limit otherwise.
            let limit = p.point.allowable_dynamic_factor.unwrap_or(limit);
            let verdict = match p.point.dynamic_factor {
                Some(df) if periodic && df <= limit => Verdict::Safe,
                Some(_) if periodic => Verdict::Overloaded,
                _ => Verdict::Avoid,
            };
            Judged {
                x: x(p),
                verdict,
                motion: (p.point.class.to_string(), p.point.period),
                dynamic_factor: p.point.dynamic_factor,
            }
        })
        .collect();
    out.sort_by(|a, b| a.x.total_cmp(&b.x));
    out
}

/// Bands from points: each covers the speeds half-way to its neighbours;
/// neighbours of one verdict merge.
pub fn bands_of(points: &[(f64, Verdict)]) -> Vec<Band> {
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

/// How far apart (relative to the smaller) the dynamic factors of two
/// periodic motions of the same period at one point must be for them to
/// be two attractors (the rule of the sweep's jumps,
/// [`crate::results::continuation::sweep_jumps`]).
const DISTINCT_LOAD: f64 = 0.2;

/// Whether run-up and run-down settled into different attractors at one
/// point: another class or period, or the same periodic motion at dynamic
/// factors more than [`DISTINCT_LOAD`] apart (two orbits of one period,
/// e.g. a non-impacting and an impacting one: the jump of a backlash
/// oscillator's frequency response).
pub(super) fn distinct(
    a: (&str, Option<usize>, Option<f64>),
    b: (&str, Option<usize>, Option<f64>),
) -> bool {
    if (a.0, a.1) != (b.0, b.1) {
        return true;
    }
    match (a.1, a.2, b.2) {
        (Some(_), Some(x), Some(y)) => (x - y).abs() > DISTINCT_LOAD * x.min(y),
        _ => false,
    }
}

impl Judged {
    fn key(&self) -> (&str, Option<usize>, Option<f64>) {
        (&self.motion.0, self.motion.1, self.dynamic_factor)
    }
}

/// The points of both directions paired by x, each with the combined
/// verdict: the worse of the two where they settle into the same motion,
/// coexisting attractors where not. One direction alone: its own points.
fn combined(up: &[Judged], down: &[Judged]) -> Vec<(Judged, Option<Judged>)> {
    if up.is_empty() || down.is_empty() {
        return up.iter().chain(down).map(|j| (j.clone(), None)).collect();
    }
    up.iter()
        .filter_map(|u| {
            let d = down
                .iter()
                .find(|d| (d.x - u.x).abs() <= 1e-9 * u.x.abs().max(1.0))?;
            let mut both = u.clone();
            both.verdict = if distinct(u.key(), d.key()) {
                Verdict::Coexisting
            } else {
                u.verdict.max(d.verdict)
            };
            Some((both, Some(d.clone())))
        })
        .collect()
}

/// The speed sweep's points with their combined verdict (both directions
/// together, [`combined`]), in ascending rpm.
pub(super) fn both_points(points: &[PointRow], limit: f64) -> Vec<(f64, Verdict)> {
    let x = x_of(points, true);
    let up = judged(points, Direction::Up, limit, &x);
    let down = judged(points, Direction::Down, limit, &x);
    combined(&up, &down)
        .iter()
        .map(|(j, _)| (j.x, j.verdict))
        .collect()
}

/// The direction rows and the both-directions row of a sweep; `names`: the
/// two directions' row labels.
fn rows_of(up: &[Judged], down: &[Judged], names: [&str; 2]) -> Vec<(String, Vec<Band>)> {
    let strip =
        |v: &[Judged]| -> Vec<(f64, Verdict)> { v.iter().map(|p| (p.x, p.verdict)).collect() };
    let mut rows = vec![];
    for (name, pts) in names.iter().zip([up, down]) {
        if !pts.is_empty() {
            rows.push((name.to_string(), bands_of(&strip(pts))));
        }
    }
    if !up.is_empty() && !down.is_empty() {
        let both: Vec<(f64, Verdict)> = combined(up, down)
            .iter()
            .map(|(j, _)| (j.x, j.verdict))
            .collect();
        rows.push(("both directions".to_string(), bands_of(&both)));
    }
    rows
}

/// Whether the points carry an ISO 6336 rating (the study has `[rating]`).
pub fn rated(points: &[PointRow]) -> bool {
    points
        .iter()
        .any(|p| p.point.allowable_dynamic_factor.is_some())
}

/// The run-up, run-down and both-directions rows of a speed sweep.
pub fn sweep_rows(points: &[PointRow], limit: f64) -> Vec<(String, Vec<Band>)> {
    let x = x_of(points, true);
    let up = judged(points, Direction::Up, limit, &x);
    let down = judged(points, Direction::Down, limit, &x);
    rows_of(&up, &down, ["run-up", "run-down"])
}

/// A band of the findings: consecutive grid points of one combined
/// verdict, with one-point bands of another verdict joined in.
#[derive(Debug, Clone)]
pub struct FindingBand {
    /// First and last grid point (rpm or the swept value).
    pub from: f64,
    /// Last grid point.
    pub to: f64,
    /// The combined verdict.
    pub verdict: Verdict,
    /// Classes seen per direction name.
    pub classes: Vec<(String, std::collections::BTreeSet<String>)>,
    /// Largest dynamic factor over the band, both directions.
    pub max_dynamic_factor: f64,
    /// Joined one-point bands: where, and their verdict.
    pub joined: Vec<(f64, Verdict)>,
    /// Grid points in the band.
    pub points: usize,
}

/// The findings bands of a sweep: the combined verdict per grid point,
/// runs of one verdict merged, and a band of a single grid point (narrower
/// than the grid spacing) joined to the neighbour with the worse verdict,
/// keeping that neighbour's verdict and naming the joined point.
pub fn finding_bands(points: &[PointRow], limit: f64, speed: bool) -> Vec<FindingBand> {
    let x = x_of(points, speed);
    let up = judged(points, Direction::Up, limit, &x);
    let down = judged(points, Direction::Down, limit, &x);
    let names = if speed {
        ["run-up", "run-down"]
    } else {
        ["sweep up", "sweep down"]
    };
    let pairs = combined(&up, &down);
    let mut bands: Vec<FindingBand> = vec![];
    for (j, other) in &pairs {
        let mut classes = vec![(
            if up.is_empty() { names[1] } else { names[0] }.to_string(),
            std::collections::BTreeSet::from([j.motion.0.clone()]),
        )];
        if let Some(d) = other {
            classes.push((
                names[1].to_string(),
                std::collections::BTreeSet::from([d.motion.0.clone()]),
            ));
        }
        let df = j
            .dynamic_factor
            .into_iter()
            .chain(other.as_ref().and_then(|d| d.dynamic_factor))
            .fold(0.0, f64::max);
        match bands.last_mut() {
            Some(b) if b.verdict == j.verdict => {
                b.to = j.x;
                b.points += 1;
                b.max_dynamic_factor = b.max_dynamic_factor.max(df);
                for ((_, set), (_, new)) in b.classes.iter_mut().zip(classes) {
                    set.extend(new);
                }
            }
            _ => bands.push(FindingBand {
                from: j.x,
                to: j.x,
                verdict: j.verdict,
                classes,
                max_dynamic_factor: df,
                joined: vec![],
                points: 1,
            }),
        }
    }
    join_single_points(bands)
}

/// Joins every one-point band (with neighbours) into its worse neighbour.
pub fn join_single_points(mut bands: Vec<FindingBand>) -> Vec<FindingBand> {
    loop {
        let n = bands.len();
        let Some(i) = (0..n).find(|&i| n > 1 && bands[i].points == 1 && bands[i].joined.is_empty())
        else {
            return bands;
        };
        let single = bands.remove(i);
        // The neighbour: the worse of the previous and the next.
        let target = match (i.checked_sub(1), (i < bands.len()).then_some(i)) {
            (Some(p), Some(q)) if bands[q].verdict > bands[p].verdict => q,
            (Some(p), _) => p,
            (None, Some(q)) => q,
            (None, None) => return vec![single],
        };
        let t = &mut bands[target];
        t.from = t.from.min(single.from);
        t.to = t.to.max(single.to);
        t.max_dynamic_factor = t.max_dynamic_factor.max(single.max_dynamic_factor);
        for ((_, set), (_, new)) in t.classes.iter_mut().zip(single.classes) {
            set.extend(new);
        }
        t.joined.push((single.from, single.verdict));
        t.points += 1;
        // Neighbours of one verdict that now touch merge.
        let mut merged: Vec<FindingBand> = vec![];
        for b in bands {
            match merged.last_mut() {
                Some(m) if m.verdict == b.verdict => {
                    m.to = b.to;
                    m.points += b.points;
                    m.max_dynamic_factor = m.max_dynamic_factor.max(b.max_dynamic_factor);
                    for ((_, set), (_, new)) in m.classes.iter_mut().zip(b.classes) {
                        set.extend(new);
                    }
                    m.joined.extend(b.joined);
                }
                _ => merged.push(b),
            }
        }
        bands = merged;
    }
}

/// The ISO 6336-1 row from a drawing's K_v model over `(lo, hi)` rpm, and
/// the resonance speed n_E1.
pub(super) fn iso_row(kv: &crate::geometry::KvModel, (lo, hi): (f64, f64)) -> (String, Vec<Band>) {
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

/// The verdict lines and the operating-speed chart (written into
/// `dir/report_points/`), both from the report's decision record
/// ([`super::decision::Decision`]); without one (no speed evidence), the
/// charts over the other swept quantities alone.
pub(super) fn verdict(dir: &Path, sets: &[ResultSet], limit: f64) -> Vec<Block> {
    let Some(d) = super::decision::Decision::of(sets, limit) else {
        return quantity_charts(dir, sets, limit);
    };
    let mut blocks = vec![Block::Verdict(d.verdict_text())];
    let rows: Vec<(String, Vec<Band>)> = d
        .chart
        .iter()
        .map(|r| (r.label.clone(), r.bands.clone()))
        .collect();
    let all = rows.iter().flat_map(|r| r.1.iter());
    let lo = all.clone().map(|b| b.0).fold(f64::INFINITY, f64::min);
    let hi = all.map(|b| b.1).fold(f64::NEG_INFINITY, f64::max);
    let robust = sets
        .iter()
        .find_map(|s| s.get::<RobustResults>().map(|r| &r.0));
    let sweep = sets.iter().find(|s| s.is_speed_sweep());
    let anchor = sweep.or_else(|| sets.iter().find(|s| s.get::<RobustResults>().is_some()));
    let params = anchor.map(ResultSet::parameters);
    let in_rpm = robust.is_some()
        || sweep.and_then(|s| s.sweep()).is_some_and(|(sum, pts)| {
            sum.sweep.axis.param == crate::study::Knob::Rpm
                || pts.iter().all(|p| p.point.rpm.is_some())
        });
    // ISO's resonance from any study with the pair's drawing (the record's
    // ISO row takes it from the same place).
    let kv = sets
        .iter()
        .find_map(|s| s.parameters().gear.as_ref().and_then(|g| g.kv.as_ref()));
    if hi > lo {
        if let Some(svg) = chart(dir, &rows, robust, kv, params.filter(|_| in_rpm), (lo, hi)) {
            blocks.push(Block::Figure {
                svg,
                caption: "Operating-speed verdict from the decision record: the certified row (every case and start) is painted safe only where certified, the rest of the required window red; the nominal rows are the speed sweep's run-up, run-down and both together. Green safe, amber periodic but overloaded, purple coexisting attractors (run-up and run-down settle into different motions), red avoid; ISO row: main resonance red, intermediate range amber. Black outline: the required window; dashed: ISO's resonance speed n_E1.".into(),
            });
        }
    }
    if !d.warnings.is_empty() {
        blocks.push(Block::Para("How far to trust this:".into()));
        blocks.push(Block::Bullets(d.warnings.clone()));
    }
    blocks.extend(quantity_charts(dir, sets, limit));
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
        x_label: if per.is_some() || robust.is_some() {
            RPM_LABEL.into()
        } else {
            "Omega = w_mesh / w_n".into()
        },
        x_range: (lo, hi),
        rows: band_rows(rows),
        legend: legend(),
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

/// The same band chart over each sweep of another quantity (backlash,
/// damping, ...): rows sweep up, sweep down and both directions.
fn quantity_charts(dir: &Path, sets: &[ResultSet], limit: f64) -> Vec<Block> {
    let mut out = vec![];
    for set in sets.iter().filter(|s| !s.is_speed_sweep()) {
        let Some((sum, points)) = set.sweep() else {
            continue;
        };
        let x = x_of(points, false);
        let up = judged(points, Direction::Up, limit, &x);
        let down = judged(points, Direction::Down, limit, &x);
        let rows = rows_of(&up, &down, ["sweep up", "sweep down"]);
        let (a, b) = (sum.sweep.axis.from, sum.sweep.axis.to);
        let (lo, hi) = (a.min(b), a.max(b));
        if rows.is_empty() || hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            continue;
        }
        let at = match (sum.base_rpm, sum.base_omega) {
            (Some(r), w) => format!(" at {} rpm (Omega {w:.3})", rpm(r)),
            (None, w) => format!(" at Omega {w:.3}"),
        };
        let c = BandChart {
            title: format!("Verdict over {}{at} ({})", sum.parameter_label, set.study()),
            x_label: sum.parameter_label.clone(),
            x_range: (lo, hi),
            rows: band_rows(&rows),
            legend: legend(),
            ..Default::default()
        };
        let folder = dir.join("report_points");
        if std::fs::create_dir_all(&folder).is_err() {
            continue;
        }
        let stem = folder.join(format!("verdict-{}", set.study()).replace(['/', ' '], "_"));
        if write_bands(&stem, &c, (1100, 150 + 56 * rows.len() as u32)).is_ok() {
            out.push(Block::Figure {
                svg: stem.with_extension("svg"),
                caption: format!(
                    "Verdict over {}{at} ({}): the same rules and colours as over speed, one row per sweep direction and both together.",
                    sum.parameter_label,
                    set.study()
                ),
            });
        }
    }
    out
}

/// The chart rows of judged bands.
fn band_rows(rows: &[(String, Vec<Band>)]) -> Vec<BandRow> {
    rows.iter()
        .map(|(label, bands)| BandRow {
            label: label.clone(),
            bands: bands.iter().map(|b| (b.0, b.1, b.2.colour())).collect(),
        })
        .collect()
}

/// The chart legend: every verdict, in order.
fn legend() -> Vec<(String, (u8, u8, u8))> {
    [
        Verdict::Safe,
        Verdict::Overloaded,
        Verdict::Coexisting,
        Verdict::Avoid,
    ]
    .iter()
    .map(|v| (v.name().to_string(), v.colour()))
    .collect()
}

//! `runup.csv`, `runup.json`, `ramps.csv` and the figures of a transient
//! run-up (`gearchaos runup`): the response envelope and the dynamic factor
//! over the instantaneous speed, and the Campbell diagram.

use super::{
    column, create_dir, csv_text, e6, e9, parse_req, shown, write_fig, write_json, write_text,
    Column, OutputError, ParameterRecord, Table,
};
use crate::plot::{
    thousands, write_heatmap, ColourBar, ColourScale, Figure, HeatMap, Mark, Note, Panel, Series,
    PALETTE,
};
use crate::results::axes::omega_top;
use crate::spectrum::power_spectrum;
use crate::study::Study;
use crate::sweep::runup::{Cycle, RunRecord, RunupSpec};
use serde::{Deserialize, Serialize};
use std::path::Path;

impl Table for Cycle {
    const COLUMNS: &'static [Column<Cycle>] = &[
        column!(Cycle, "time_s", time_s, e9, parse_req, "time"),
        column!(Cycle, "rpm", rpm, e6, parse_req, "rpm"),
        column!(Cycle, "omega", omega, e9, parse_req, "Omega"),
        column!(Cycle, "x_section", x_section, e6, parse_req, "X"),
        column!(Cycle, "x_max", x_max, e6, parse_req, "X max"),
        column!(Cycle, "x_min", x_min, e6, parse_req, "X min"),
        column!(Cycle, "delta_min", delta_min, e6, parse_req, "Delta min"),
        column!(
            Cycle,
            "contact_force_max_n",
            contact_force_max_n,
            e6,
            parse_req,
            "contact force"
        ),
        column!(
            Cycle,
            "dynamic_factor",
            dynamic_factor,
            e6,
            parse_req,
            "dynamic factor"
        ),
        column!(
            Cycle,
            "contact_loss",
            contact_loss,
            shown,
            parse_req,
            "contact-loss flag"
        ),
        column!(
            Cycle,
            "back_contact",
            back_contact,
            shown,
            parse_req,
            "back-contact flag"
        ),
    ];
}

/// The peak of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    /// Largest dynamic factor of any mesh cycle.
    pub dynamic_factor: f64,
    /// Its speed, rpm.
    pub rpm: f64,
    /// Its time, s.
    pub time_s: f64,
}

impl Peak {
    /// The peak of `cycles` (None for none).
    pub fn of(cycles: &[Cycle]) -> Option<Peak> {
        cycles
            .iter()
            .max_by(|a, b| a.dynamic_factor.total_cmp(&b.dynamic_factor))
            .map(|c| Peak {
                dynamic_factor: c.dynamic_factor,
                rpm: c.rpm,
                time_s: c.time_s,
            })
    }
}

/// One ramp of the family.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RampResult {
    /// Ramp time, s.
    pub time_s: f64,
    /// Its peak.
    pub peak: Peak,
    /// Share of its mesh cycles with contact loss.
    pub contact_loss_share: f64,
}

/// A run-up's mesh cycles rated (ISO 6336): the worst cycle and the speed
/// ranges the run passes with a safety factor below its minimum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunupRating {
    /// Smallest `S_H` of any cycle (the smaller gear) and its speed, rpm.
    pub min_s_h: (f64, f64),
    /// Smallest `S_F` of any cycle and its speed, rpm.
    pub min_s_f: (f64, f64),
    /// The rating of the cycle with the smallest margin.
    pub worst: crate::rating::RatingAt,
    /// Speed ranges `[first, last]` (rpm, in run order) of consecutive
    /// cycles that fail the rating.
    pub failing_rpm: Vec<[f64; 2]>,
}

impl RunupRating {
    /// The rating of `cycles` of a run of `case` (None without `[rating]`).
    pub fn of(case: &crate::study::Case, cycles: &[Cycle]) -> Option<RunupRating> {
        let rated: Vec<(f64, crate::rating::RatingAt)> = cycles
            .iter()
            .filter_map(|c| Some((c.rpm, case.rate(Some(c.rpm), c.dynamic_factor)?)))
            .collect();
        let margin = |a: &crate::rating::RatingAt| a.allowable_dynamic_factor / a.dynamic_factor;
        let worst = rated
            .iter()
            .min_by(|a, b| margin(&a.1).total_cmp(&margin(&b.1)))?
            .1
            .clone();
        let min_by = |f: fn(&crate::rating::RatingAt) -> f64| {
            rated
                .iter()
                .map(|(r, a)| (f(a), *r))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .expect("rated cycles")
        };
        let mut failing_rpm: Vec<[f64; 2]> = vec![];
        let mut open = false;
        for (rpm, a) in &rated {
            let fails = margin(a) < 1.0;
            match (fails, open) {
                (true, true) => failing_rpm.last_mut().expect("open")[1] = *rpm,
                (true, false) => failing_rpm.push([*rpm, *rpm]),
                _ => {}
            }
            open = fails;
        }
        Some(RunupRating {
            min_s_h: min_by(crate::rating::RatingAt::s_h_min),
            min_s_f: min_by(crate::rating::RatingAt::s_f_min),
            worst,
            failing_rpm,
        })
    }
}

/// `runup.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunupReport {
    /// Study name.
    pub study: String,
    /// The profile and the family.
    pub spec: RunupSpec,
    /// The main run's peak.
    pub peak: Peak,
    /// Mesh cycles of the main run.
    pub cycles: usize,
    /// Share of them with contact loss.
    pub contact_loss_share: f64,
    /// Share with back-flank contact.
    pub back_contact_share: f64,
    /// The inertia torque of the steepest piece over the gear torque
    /// (neglected in the model).
    pub inertia_torque_share: Option<f64>,
    /// The ramp family, by ramp time.
    pub ramps: Vec<RampResult>,
    /// The ISO 6336 rating of the main run's mesh cycles, each with its
    /// own peak dynamic factor at its instantaneous speed (studies with
    /// `[rating]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rating: Option<RunupRating>,
    /// RK4 steps of the main run.
    pub steps: u64,
    /// Wall time of the main run, s (not part of the result).
    #[serde(skip)]
    pub seconds: f64,
    /// Parameters.
    pub parameters: ParameterRecord,
}

/// Inertia torque share above which a run's constant-load assumption is
/// said not to hold (the findings use the same bound).
pub const INERTIA_SHARE_WARN: f64 = 0.05;

impl RunupReport {
    /// Console summary.
    pub fn human(&self) -> String {
        let mut s = format!(
            "{}: {} mesh cycles; peak dynamic factor {:.3} at {:.0} rpm (t = {} s); contact lost in {:.1} % of the cycles\n",
            self.study,
            self.cycles,
            self.peak.dynamic_factor,
            self.peak.rpm,
            crate::grid::sig(self.peak.time_s, 3),
            100.0 * self.contact_loss_share
        );
        if let Some(r) = &self.rating {
            s.push_str(&format!(
                "  rating: S_H >= {:.3} (at {:.0} rpm), S_F >= {:.3} (at {:.0} rpm){}\n",
                r.min_s_h.0,
                r.min_s_h.1,
                r.min_s_f.0,
                r.min_s_f.1,
                if r.failing_rpm.is_empty() {
                    "; every cycle keeps the rating".to_string()
                } else {
                    format!(
                        "; FAILS the rating over {} ({} limits the load)",
                        r.failing_rpm
                            .iter()
                            .map(|[a, b]| format!("{a:.0}-{b:.0} rpm"))
                            .collect::<Vec<_>>()
                            .join(", "),
                        r.worst.limit.describe()
                    )
                }
            ));
        }
        if let Some(i) = self.inertia_torque_share {
            s.push_str(&format!(
                "  inertia torque of the steepest ramp: {:.2} % of the gear torque (neglected)\n",
                100.0 * i
            ));
            if i > INERTIA_SHARE_WARN {
                s.push_str(&format!(
                    "  warning: above {:.0} % the constant transmitted load the run assumes does not hold: read this run as qualitative, or ramp more slowly\n",
                    100.0 * INERTIA_SHARE_WARN
                ));
            }
        }
        for r in &self.ramps {
            s.push_str(&format!(
                "  ramp {:>7} s: peak dynamic factor {:.3} at {:.0} rpm\n",
                crate::grid::sig(r.time_s, 3),
                r.peak.dynamic_factor,
                r.peak.rpm
            ));
        }
        s.push_str(&format!(
            "  {:.3e} RK4 steps in {} s",
            self.steps as f64,
            crate::grid::sig(self.seconds, 3),
        ));
        if self.seconds > 0.0 {
            s.push_str(&format!(
                " ({:.2e} steps/s)",
                self.steps as f64 / self.seconds
            ));
        }
        s
    }
}

/// The legs of a run: the cycles up to the highest speed (run-up) and from
/// it (run-down), each with its name; a run that only rises or only falls
/// is one leg. Speed is monotone within each leg (a ramp), so the peak
/// splits them.
fn legs(cycles: &[Cycle]) -> Vec<(&'static str, &[Cycle])> {
    let Some((first, last)) = cycles.first().zip(cycles.last()) else {
        return vec![];
    };
    let peak = cycles
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.rpm.total_cmp(&b.1.rpm))
        .map_or(0, |(i, _)| i);
    let name = |a: &Cycle, b: &Cycle| if b.rpm >= a.rpm { "run-up" } else { "run-down" };
    if peak == 0 || peak + 1 >= cycles.len() {
        return vec![(name(first, last), cycles)];
    }
    vec![("run-up", &cycles[..=peak]), ("run-down", &cycles[peak..])]
}

/// Envelope and dynamic factor over the instantaneous speed, each leg of
/// the run (run-up, run-down) in its own colours and legend entries, with
/// an optional steady curve `(rpm, dynamic factor)` overlaid.
pub fn runup_figure(
    name: &str,
    model: crate::model::ModelKind,
    cycles: &[Cycle],
    steady: &[(f64, f64)],
) -> Figure {
    let o = model.observable();
    let top = rpm_per_omega(cycles).map(omega_top);
    let pts = |leg: &[Cycle], f: &dyn Fn(&Cycle) -> f64| {
        leg.iter().map(|c| (c.rpm, f(c))).collect::<Vec<_>>()
    };
    // Run-up blue (max) / green (min), run-down vermillion / purple: the
    // dynamic factor of each leg in its max colour.
    const COLOURS: [[usize; 2]; 2] = [[0, 2], [1, 3]];
    let mut envelope = vec![];
    let mut df = vec![];
    for (k, (leg_name, leg)) in legs(cycles).into_iter().enumerate() {
        let [c_max, c_min] = COLOURS[k.min(1)].map(|i| PALETTE[i]);
        envelope.push(Series {
            label: format!("{o} max, {leg_name}"),
            points: pts(leg, &|c| c.x_max),
            color: c_max,
            mark: Mark::Line(1),
        });
        envelope.push(Series {
            label: format!("{o} min, {leg_name}"),
            points: pts(leg, &|c| c.x_min),
            color: c_min,
            mark: Mark::Line(1),
        });
        df.push(Series {
            label: format!("{leg_name} (per mesh cycle)"),
            points: pts(leg, &|c| c.dynamic_factor),
            color: c_max,
            mark: Mark::Line(1),
        });
    }
    if !steady.is_empty() {
        df.push(Series {
            label: "steady sweep".into(),
            points: steady.to_vec(),
            color: PALETTE[6],
            mark: Mark::Dots(3),
        });
    }
    Figure {
        title: format!("{name} — transient run"),
        size: (1100, 800),
        panels: vec![
            Panel {
                caption: format!("response envelope: {o} max / min per mesh cycle"),
                x_label: "pinion speed (rpm)".into(),
                y_label: model.observable_label().into(),
                series: envelope,
                x_range: None,
                weight: 1.0,
                top,
                ..Default::default()
            },
            Panel {
                caption: "dynamic factor (largest contact force over the static mesh force)".into(),
                x_label: "pinion speed (rpm)".into(),
                y_label: "dynamic factor".into(),
                series: df,
                x_range: None,
                weight: 1.0,
                ..Default::default()
            },
        ],
    }
}

/// rpm per unit Omega along a run (the same at every cycle: both are the
/// one instantaneous speed).
fn rpm_per_omega(cycles: &[Cycle]) -> Option<f64> {
    cycles
        .iter()
        .find(|c| c.omega > 0.0 && c.rpm.is_finite())
        .map(|c| c.rpm / c.omega)
}

/// A natural frequency drawn on the Campbell diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct NaturalFrequency {
    /// What the mode mostly is (e.g. "mesh (torsional)").
    pub mode: String,
    /// Frequency, Hz.
    pub hz: f64,
}

/// Whether the run passes through period-2 motion: at least 20 mesh
/// cycles in a row whose section value returns after two cycles (to a
/// tenth of its change after one, which is above 1e-3 b). The speed changes
/// slowly over a run, so a period-2 orbit shows as this alternation.
pub fn has_period_two(cycles: &[Cycle]) -> bool {
    let mut run = 0;
    for w in cycles.windows(3) {
        let one = (w[2].x_section - w[1].x_section).abs();
        let two = (w[2].x_section - w[0].x_section).abs();
        run = if one > 1e-3 && two < 0.1 * one {
            run + 1
        } else {
            0
        };
        if run >= 20 {
            return true;
        }
    }
    false
}

/// Rows (frequency bands) of the Campbell diagram.
const CAMPBELL_ROWS: usize = 160;

/// Dynamic range of the Campbell diagram's colour scale, dB below its
/// strongest cell.
pub const CAMPBELL_RANGE_DB: f64 = 60.0;

/// The Campbell diagram: short-time spectra of X (Hann windows, half
/// overlap) over the speed at each window's centre. A cell is the largest
/// amplitude in its frequency band (the amplitude of a sine centred on a
/// bin, `sqrt(2 P)`), in dB re 1 µm for a study with physical scales and re
/// b otherwise, over the 60 dB below the strongest cell. Thin labelled
/// lines: mesh orders 1x-3x (solid), the half orders 0.5x-2.5x when the run
/// passes through period 2 (dotted), the natural frequencies in permanent
/// contact with their mode names (dashed).
pub fn campbell(
    study: &Study,
    run: &RunRecord,
    teeth_pinion: f64,
    natural: &[NaturalFrequency],
) -> Option<HeatMap> {
    let n_total = run.samples.len();
    if n_total < 512 {
        return None;
    }
    let win = (n_total / 100).next_power_of_two().clamp(256, 8192);
    let hop = win / 2;
    let rpm_at = |t: f64| {
        let k = run.cycles.partition_point(|c| c.time_s < t);
        run.cycles
            .get(k.min(run.cycles.len().saturating_sub(1)))
            .map_or(0.0, |c| c.rpm)
    };
    let mut cols = vec![];
    let mut start = 0;
    while start + win <= n_total {
        let s = power_spectrum(&run.samples[start..start + win], run.sample_dt_s, 1.0);
        let centre = (start + win / 2) as f64 * run.sample_dt_s;
        cols.push((rpm_at(centre), s));
        start += hop;
    }
    let nyquist = 0.5 / run.sample_dt_s;
    let band = nyquist / CAMPBELL_ROWS as f64;
    let freqs: Vec<f64> = (0..CAMPBELL_ROWS)
        .map(|j| (j as f64 + 0.5) * band)
        .collect();
    let b_um = study
        .case
        .groups
        .scale
        .as_ref()
        .map(|s| s.half_backlash_m * 1e6);
    let unit = b_um.unwrap_or(1.0);
    // The strongest bin of each band: a line between two rows' centres
    // still shows at full strength.
    let amp = |s: &crate::spectrum::Spectrum, j: usize| {
        let df = s.frequency.get(1).copied().unwrap_or(1.0);
        let (lo, hi) = (j as f64 * band / df, (j + 1) as f64 * band / df);
        let last = s.power.len().saturating_sub(1);
        let (k0, k1) = (
            (lo.ceil() as usize).min(last),
            (hi.floor() as usize).min(last),
        );
        let strongest = (k0..=k1.max(k0)).map(|k| s.power[k]).fold(0.0, f64::max);
        (2.0 * strongest).sqrt() * unit
    };
    let db = |a: f64| 20.0 * a.max(1e-300).log10();
    let grid: Vec<Vec<f64>> = (0..CAMPBELL_ROWS)
        .map(|j| cols.iter().map(|(_, s)| db(amp(s, j))).collect())
        .collect();
    let hi = grid
        .iter()
        .flatten()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    if !hi.is_finite() {
        return None;
    }
    let bar = ColourBar {
        label: if b_um.is_some() {
            "amplitude, dB re 1 µm".into()
        } else {
            "amplitude, dB re b".into()
        },
        lo: hi - CAMPBELL_RANGE_DB,
        hi,
        scale: ColourScale::Sequential,
    };
    let cells = grid
        .iter()
        .map(|row| row.iter().map(|&a| Some(bar.colour(a))).collect())
        .collect();
    let xs: Vec<f64> = cols.iter().map(|c| c.0).collect();
    let (rmin, rmax) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
            (a.min(r), b.max(r))
        });
    let (lines, notes) = campbell_lines(
        (rmin, rmax),
        nyquist,
        teeth_pinion,
        has_period_two(&run.cycles),
        natural,
    );
    Some(HeatMap {
        title: format!(
            "{} — Campbell diagram (mesh orders solid, natural frequencies dashed)",
            study.name
        ),
        x_label: "pinion speed (rpm)".into(),
        y_label: "frequency (Hz)".into(),
        x: xs,
        y: freqs,
        cells,
        colour_bar: Some(bar),
        lines,
        notes,
        top: rpm_per_omega(&run.cycles).map(omega_top),
        ..Default::default()
    })
}

/// The order and natural-frequency lines of a Campbell diagram over
/// `(rmin, rmax)` rpm below `nyquist` Hz, with their labels.
fn campbell_lines(
    (rmin, rmax): (f64, f64),
    nyquist: f64,
    teeth: f64,
    half_orders: bool,
    natural: &[NaturalFrequency],
) -> (Vec<Series>, Vec<Note>) {
    const LINE: (u8, u8, u8) = (255, 255, 255);
    const MODE: (u8, u8, u8) = (255, 170, 170);
    let mut lines = vec![];
    let mut notes = vec![];
    let mut orders: Vec<(f64, bool)> = (1..=3).map(|o| (o as f64, true)).collect();
    if half_orders {
        orders.extend([0.5, 1.5, 2.5].map(|o| (o, false)));
    }
    for (order, whole) in orders {
        // Straight through the origin: two points, clipped to the top.
        let hz = |r: f64| order * teeth * r / 60.0;
        let r_end = rmax.min(nyquist * 60.0 / (order * teeth));
        if r_end <= rmin {
            continue;
        }
        lines.push(Series {
            label: String::new(),
            points: vec![(rmin, hz(rmin)), (r_end, hz(r_end))],
            color: LINE,
            mark: if whole {
                Mark::Line(1)
            } else {
                Mark::Dotted(1)
            },
        });
        let r_label = rmin + 0.9 * (r_end - rmin);
        notes.push(Note {
            at: (r_label, hz(r_label)),
            text: format!("{order}x"),
            color: LINE,
            size: 13,
        });
    }
    // Labels of modes closer than 5 % of the frequency axis go side by
    // side (four columns across the speed range) instead of on top of each
    // other.
    let mut columns: Vec<Vec<f64>> = vec![vec![]; 4];
    let mut modes: Vec<&NaturalFrequency> = natural
        .iter()
        .filter(|m| m.hz > 0.0 && m.hz < nyquist)
        .collect();
    modes.sort_by(|a, b| a.hz.total_cmp(&b.hz));
    for m in modes {
        lines.push(Series {
            label: String::new(),
            points: vec![(rmin, m.hz), (rmax, m.hz)],
            color: MODE,
            mark: Mark::Dashed(1),
        });
        let clear = |c: &Vec<f64>| c.iter().all(|f| (f - m.hz).abs() > 0.05 * nyquist);
        let col = columns.iter().position(clear).unwrap_or(0);
        columns[col].push(m.hz);
        notes.push(Note {
            at: (rmin + (0.01 + 0.24 * col as f64) * (rmax - rmin), m.hz),
            text: format!("{} {} Hz", m.mode, thousands(m.hz)),
            color: MODE,
            size: 12,
        });
    }
    (lines, notes)
}

/// `ramps.csv`: the family.
pub fn ramps_csv(ramps: &[RampResult]) -> String {
    let mut s =
        String::from("time_s,peak_dynamic_factor,peak_rpm,peak_time_s,contact_loss_share\n");
    for r in ramps {
        s.push_str(&format!(
            "{:.6e},{:.6e},{:.6e},{:.6e},{:.6}\n",
            r.time_s, r.peak.dynamic_factor, r.peak.rpm, r.peak.time_s, r.contact_loss_share
        ));
    }
    s
}

/// Writes `runup.csv`, `ramps.csv` (with a family), the figures and
/// `runup.json`.
pub fn write_runup(
    dir: &Path,
    study: &Study,
    report: &RunupReport,
    run: &RunRecord,
    natural: &[NaturalFrequency],
) -> Result<(), OutputError> {
    create_dir(dir)?;
    write_text(dir, "runup.csv", &csv_text(&run.cycles))?;
    if !report.ramps.is_empty() {
        write_text(dir, "ramps.csv", &ramps_csv(&report.ramps))?;
    }
    write_fig(
        dir,
        "runup",
        &runup_figure(&study.name, study.case.model, &run.cycles, &[]),
    )?;
    let z = study
        .case
        .groups
        .scale
        .as_ref()
        .map_or(1.0, |s| s.teeth_pinion as f64);
    if let Some(h) = campbell(study, run, z, natural) {
        write_heatmap(&dir.join("campbell"), &h, (1100, 700)).map_err(|e| OutputError {
            path: dir.join("campbell.svg").display().to_string(),
            message: e.to_string(),
        })?;
    }
    write_json(dir, "runup.json", report)
}

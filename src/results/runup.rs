//! `runup.csv`, `runup.json`, `ramps.csv` and the figures of a transient
//! run-up (`gearchaos runup`): the response envelope and the dynamic factor
//! over the instantaneous speed, and the Campbell diagram.

use super::{
    create_dir, csv_text, fields, parse_req, write_fig, write_json, write_text, CsvError, CsvRow,
    OutputError, ParameterRecord,
};
use crate::plot::{sequential, write_heatmap, Figure, HeatMap, Mark, Panel, Series, PALETTE};
use crate::spectrum::power_spectrum;
use crate::study::Study;
use crate::sweep::runup::{Cycle, RunRecord, RunupSpec};
use serde::{Deserialize, Serialize};
use std::path::Path;

impl CsvRow for Cycle {
    fn header() -> String {
        "time_s,rpm,omega,x_section,x_max,x_min,delta_min,contact_force_max_n,dynamic_factor,contact_loss,back_contact".into()
    }
    fn to_csv(&self) -> String {
        format!(
            "{:.9e},{:.6e},{:.9e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{},{}",
            self.time_s,
            self.rpm,
            self.omega,
            self.x_section,
            self.x_max,
            self.x_min,
            self.delta_min,
            self.contact_force_max_n,
            self.dynamic_factor,
            self.contact_loss,
            self.back_contact
        )
    }
    fn from_csv(f: &[&str]) -> Result<Self, CsvError> {
        fields(f, 11)?;
        Ok(Self {
            time_s: parse_req(f[0], "time")?,
            rpm: parse_req(f[1], "rpm")?,
            omega: parse_req(f[2], "Omega")?,
            x_section: parse_req(f[3], "X")?,
            x_max: parse_req(f[4], "X max")?,
            x_min: parse_req(f[5], "X min")?,
            delta_min: parse_req(f[6], "Delta min")?,
            contact_force_max_n: parse_req(f[7], "contact force")?,
            dynamic_factor: parse_req(f[8], "dynamic factor")?,
            contact_loss: parse_req(f[9], "contact-loss flag")?,
            back_contact: parse_req(f[10], "back-contact flag")?,
        })
    }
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
    /// RK4 steps of the main run.
    pub steps: u64,
    /// Wall time of the main run, s (not part of the result).
    #[serde(skip)]
    pub seconds: f64,
    /// Parameters.
    pub parameters: ParameterRecord,
}

impl RunupReport {
    /// Console summary.
    pub fn human(&self) -> String {
        let mut s = format!(
            "{}: {} mesh cycles; peak dynamic factor {:.3} at {:.0} rpm (t = {:.3} s); contact lost in {:.1} % of the cycles\n",
            self.study,
            self.cycles,
            self.peak.dynamic_factor,
            self.peak.rpm,
            self.peak.time_s,
            100.0 * self.contact_loss_share
        );
        if let Some(i) = self.inertia_torque_share {
            s.push_str(&format!(
                "  inertia torque of the steepest ramp: {:.2} % of the gear torque (neglected)\n",
                100.0 * i
            ));
        }
        for r in &self.ramps {
            s.push_str(&format!(
                "  ramp {:>7.2} s: peak dynamic factor {:.3} at {:.0} rpm\n",
                r.time_s, r.peak.dynamic_factor, r.peak.rpm
            ));
        }
        s.push_str(&format!(
            "  {:.3e} RK4 steps in {:.2} s ({:.2e} steps/s)",
            self.steps as f64,
            self.seconds,
            self.steps as f64 / self.seconds.max(1e-9)
        ));
        s
    }
}

/// Envelope and dynamic factor over the instantaneous speed, with an
/// optional steady curve `(rpm, dynamic factor)` overlaid.
pub fn runup_figure(name: &str, cycles: &[Cycle], steady: &[(f64, f64)]) -> Figure {
    let pts = |f: &dyn Fn(&Cycle) -> f64| cycles.iter().map(|c| (c.rpm, f(c))).collect();
    let mut df = vec![Series {
        label: "run-up (per mesh cycle)".into(),
        points: pts(&|c| c.dynamic_factor),
        color: PALETTE[0],
        mark: Mark::Line(1),
    }];
    if !steady.is_empty() {
        df.push(Series {
            label: "steady sweep".into(),
            points: steady.to_vec(),
            color: PALETTE[1],
            mark: Mark::Dots(3),
        });
    }
    Figure {
        title: format!("{name} — transient run"),
        size: (1100, 800),
        panels: vec![
            Panel {
                caption: "response envelope: X max / min per mesh cycle".into(),
                x_label: "pinion speed (rpm)".into(),
                y_label: "X = x / b".into(),
                series: vec![
                    Series {
                        label: "X max".into(),
                        points: pts(&|c| c.x_max),
                        color: PALETTE[0],
                        mark: Mark::Line(1),
                    },
                    Series {
                        label: "X min".into(),
                        points: pts(&|c| c.x_min),
                        color: PALETTE[2],
                        mark: Mark::Line(1),
                    },
                ],
                x_range: None,
                weight: 1.0,
            },
            Panel {
                caption: "dynamic factor (largest contact force over the static mesh force)".into(),
                x_label: "pinion speed (rpm)".into(),
                y_label: "dynamic factor".into(),
                series: df,
                x_range: None,
                weight: 1.0,
            },
        ],
    }
}

/// The Campbell diagram: short-time spectra of X (Hann windows, half
/// overlap) over the speed at each window's centre, colour for log
/// amplitude; mesh orders 1, 2, 3 and the natural frequencies drawn as
/// dotted lines.
pub fn campbell(
    study: &Study,
    run: &RunRecord,
    teeth_pinion: f64,
    natural_hz: &[f64],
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
    let rows = 160;
    let freqs: Vec<f64> = (0..rows)
        .map(|j| (j as f64 + 0.5) / rows as f64 * nyquist)
        .collect();
    let amp = |s: &crate::spectrum::Spectrum, f: f64| {
        let df = s.frequency.get(1).copied().unwrap_or(1.0);
        let k = ((f / df).round() as usize).min(s.power.len().saturating_sub(1));
        s.power.get(k).map_or(0.0, |p| p.sqrt())
    };
    let grid: Vec<Vec<f64>> = freqs
        .iter()
        .map(|&f| cols.iter().map(|(_, s)| amp(s, f)).collect())
        .collect();
    let top = grid
        .iter()
        .flatten()
        .copied()
        .fold(0.0, f64::max)
        .max(1e-300);
    let lo = (top * 1e-4).log10();
    let hi = top.log10();
    let cells = grid
        .iter()
        .map(|row| {
            row.iter()
                .map(|&a| Some(sequential(a.max(1e-300).log10(), lo, hi)))
                .collect()
        })
        .collect();
    let xs: Vec<f64> = cols.iter().map(|c| c.0).collect();
    let (rmin, rmax) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
            (a.min(r), b.max(r))
        });
    let mut overlay = vec![];
    for order in 1..=3 {
        for k in 0..=200 {
            let r = rmin + (rmax - rmin) * k as f64 / 200.0;
            let f = order as f64 * teeth_pinion * r / 60.0;
            if f < nyquist {
                overlay.push((r, f));
            }
        }
    }
    for &f in natural_hz.iter().filter(|&&f| f < nyquist) {
        for k in 0..=100 {
            overlay.push((rmin + (rmax - rmin) * k as f64 / 100.0, f));
        }
    }
    let legend = [0.0, 0.25, 0.5, 0.75, 1.0]
        .iter()
        .map(|&v| {
            let l = lo + (hi - lo) * v;
            (format!("1e{l:.1} b"), sequential(l, lo, hi))
        })
        .collect();
    Some(HeatMap {
        title: format!(
            "{} — Campbell diagram (mesh orders 1-3 and natural frequencies dotted)",
            study.name
        ),
        x_label: "pinion speed (rpm)".into(),
        y_label: "frequency (Hz)".into(),
        x: xs,
        y: freqs,
        cells,
        legend,
        overlay,
        highlight: None,
    })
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
    natural_hz: &[f64],
) -> Result<(), OutputError> {
    create_dir(dir)?;
    write_text(dir, "runup.csv", &csv_text(&run.cycles))?;
    if !report.ramps.is_empty() {
        write_text(dir, "ramps.csv", &ramps_csv(&report.ramps))?;
    }
    write_fig(dir, "runup", &runup_figure(&study.name, &run.cycles, &[]))?;
    let z = study
        .case
        .groups
        .scale
        .as_ref()
        .map_or(1.0, |s| s.teeth_pinion as f64);
    if let Some(h) = campbell(study, run, z, natural_hz) {
        write_heatmap(&dir.join("campbell"), &h, (1100, 700)).map_err(|e| OutputError {
            path: dir.join("campbell.svg").display().to_string(),
            message: e.to_string(),
        })?;
    }
    write_json(dir, "runup.json", report)
}

//! # `frf`: the linear forced response in permanent contact
//!
//! The response of the pair linearised in permanent drive-side contact to
//! its mesh excitation (time-varying stiffness and transmission error) over
//! a speed range, by harmonic balance of the linear time-periodic equations
//! ([`solve`]), solved directly at each speed — no time integration.
//! Outputs: `frf.csv` (per speed: X and contact force per mesh order, the
//! linear dynamic factor, the grazing margin and whether contact holds,
//! ISO K_v where the study has a `[gear]` drawing), `frf.json` (the modes
//! with their names, the resonances located to 1e-6 in Omega with the mode
//! each meets, the largest dynamic factor, the speed ranges where the
//! linear answer does not hold because contact is lost) and `frf.svg/png`.
//! A designer sets it beside the nonlinear sweep: where the two differ,
//! contact loss changes the answer.
//!
//! Study section `[frf]`: `param` (`omega` or `rpm`), `from`, `to`,
//! `points` (default 200), `spacing` (`lin` / `log`), `harmonics` (H,
//! default 24: harmonics kept in the balance).

mod section;
pub mod solve;

use super::{missing, no_shards, Kind};
use crate::app::cli::{
    key_overrides, kind_override, out_args, study_args, ArgSpec, Args, CommandSpec, ValueKind,
};
use crate::app::exec::{Analysis, Ctx, Runnable};
use crate::app::Error;
use crate::model::ModelKind;
use crate::plot::{Figure, Mark, Panel, Series};
use crate::results::{
    csv_text, write_fig, write_json, write_text, CsvError, CsvRow, ParameterRecord,
};
use crate::study::{ErrorKind, Knob, Override, Study, StudyError};
use crate::sweep::spec::AxisFault;
use crate::sweep::{Axis, Spacing};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use solve::{Linear, Mode};
use std::path::Path;

/// The kind.
pub static KIND: Kind = Kind {
    name: "frf",
    models: super::ALL_MODELS,
    uses_initial: false,
    study_kinds: &["frf"],
    section: Some("frf"),
    command,
    overrides,
    check: |s| FrfSpec::from_study(s).map(|_| ()),
    prepare,
    from_shard: no_shards,
    report: &[&section::PART],
};

/// Mesh orders written per speed.
pub const ORDERS: usize = 3;
/// Samples per mesh period for the extremes of the response.
const SAMPLES: usize = 2048;
/// How near (relative) a peak's order times Omega must be to a natural
/// frequency for the peak to count as a resonance.
const MODE_MATCH: f64 = 0.05;

fn command() -> CommandSpec {
    let mut args = study_args();
    args.extend([
        ArgSpec::new(
            "param",
            ValueKind::Choice(&["omega", "rpm"]),
            "Speed axis: omega or rpm.",
        )
        .key("frf.param"),
        ArgSpec::float("from", "First speed.").key("frf.from"),
        ArgSpec::float("to", "Last speed.").key("frf.to"),
        ArgSpec::int("points", "Number of speeds (default 200).").key("frf.points"),
        ArgSpec::int("harmonics", "Harmonics kept in the balance (default 24).")
            .key("frf.harmonics"),
    ]);
    args.extend(out_args());
    CommandSpec {
        name: "frf",
        about: "Linear forced response in permanent contact over a speed range (harmonic balance, no time integration): mesh orders, linear dynamic factor, resonances with their modes.",
        args,
    }
}

fn overrides(args: &Args) -> Result<Vec<Override>, StudyError> {
    let mut o = vec![kind_override("frf")];
    o.extend(key_overrides(&command(), args));
    Ok(o)
}

fn prepare(study: Study, _: &Args) -> Result<Box<dyn Runnable>, Error> {
    let spec =
        FrfSpec::from_study(&study)?.ok_or_else(|| missing(&study, "frf", "param, from, to"))?;
    Ok(Box::new(Frf { study, spec }))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFrf {
    param: Option<String>,
    from: Option<f64>,
    to: Option<f64>,
    points: Option<i64>,
    spacing: Option<Spacing>,
    harmonics: Option<i64>,
}

/// The validated `[frf]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrfSpec {
    /// The speed axis (Omega or rpm).
    pub axis: Axis,
    /// Harmonics kept in the balance.
    pub harmonics: usize,
}

impl FrfSpec {
    /// The study's `[frf]` section, validated (None without one).
    pub fn from_study(study: &Study) -> Result<Option<FrfSpec>, StudyError> {
        let Some(r) = study.section::<RawFrf>("frf")? else {
            return Ok(None);
        };
        let err = |key: &str, m: String| study.error(key, ErrorKind::Invalid(m));
        let name = r.param.as_deref().unwrap_or("omega");
        let knob = Knob::resolve(name, &study.case).map_err(|m| err("frf.param", m.to_string()))?;
        if !knob.is_speed() {
            return Err(err(
                "frf.param",
                format!("`{name}`: accepted omega or rpm (a frequency response is over speed)"),
            ));
        }
        let from = r
            .from
            .ok_or_else(|| err("frf.from", "missing: give the first speed".into()))?;
        let to =
            r.to.ok_or_else(|| err("frf.to", "missing: give the last speed".into()))?;
        let range = |key: &str, what: &str, v: i64, lo: i64, hi: i64| {
            study.error(
                key,
                ErrorKind::OutOfRange {
                    what: what.into(),
                    value: v.to_string(),
                    accepted: format!("whole number {lo} <= value <= {hi}"),
                },
            )
        };
        let points = match r.points.unwrap_or(200) {
            n @ 2..=100_000 => n as usize,
            n => return Err(range("frf.points", "number of speeds", n, 2, 100_000)),
        };
        let harmonics = match r.harmonics.unwrap_or(24) {
            n @ 3..=64 => n as usize,
            n => return Err(range("frf.harmonics", "harmonics", n, 3, 64)),
        };
        // A response is over a range of speeds (at least 2 points): the
        // sweep axis's alternative of one point does not apply.
        if from.to_bits() == to.to_bits() {
            return Err(err(
                "frf.to",
                format!("{to} equals the first speed {from}; accepted: a last speed other than the first (a frequency response spans a range of at least 2 speeds)"),
            ));
        }
        let axis = Axis::new(
            knob,
            from,
            to,
            points,
            r.spacing.unwrap_or(Spacing::Lin),
            &study.case,
        )
        .map_err(|f| match f {
            AxisFault::From(m) => err("frf.from", m),
            AxisFault::To(m) => err("frf.to", m),
            AxisFault::Points(m) => err("frf.points", m),
            AxisFault::Spacing(m) => err("frf.spacing", m),
        })?;
        Ok(Some(FrfSpec { axis, harmonics }))
    }
}

/// The steady periodic response at one speed (the balance's solution,
/// written only where the linear time-periodic system is stable).
#[derive(Debug, Clone, PartialEq)]
pub struct Steady {
    /// Mean X, units of b.
    pub x_mean: f64,
    /// Amplitude of X per mesh order 1..=3 (`2 |X_k|`), units of b.
    pub x: [f64; ORDERS],
    /// The same in um (physical studies).
    pub x_um: Option<[f64; ORDERS]>,
    /// Mean contact force, units of k_m b.
    pub force_mean: f64,
    /// Amplitude of the contact force per mesh order, units of k_m b.
    pub force: [f64; ORDERS],
    /// The same in N (physical studies).
    pub force_n: Option<[f64; ORDERS]>,
    /// Largest contact force over the static force `F_m / cc`.
    pub dynamic_factor: f64,
    /// Least `Delta - 1` over the period: contact holds while positive.
    pub grazing_margin: f64,
}

/// The response at one speed (a row of `frf.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct FrfRow {
    /// Mesh frequency ratio.
    pub omega: f64,
    /// Pinion speed, rpm (physical studies).
    pub rpm: Option<f64>,
    /// Mesh frequency, Hz (physical studies).
    pub mesh_frequency_hz: Option<f64>,
    /// Largest modulus of the linear time-periodic system's Floquet
    /// multipliers: below 1 the response below is the steady motion, above
    /// 1 (inside an instability tongue) there is none.
    pub max_multiplier: f64,
    /// The steady response; `None` inside an instability tongue.
    pub steady: Option<Steady>,
    /// ISO 6336-1 K_v at this speed (studies with a `[gear]` drawing).
    pub iso_kv: Option<f64>,
}

impl FrfRow {
    /// Whether the linear system is stable here (a steady response exists).
    pub fn stable(&self) -> bool {
        self.steady.is_some()
    }

    /// Whether the linear answer holds: stable, and contact is never lost.
    pub fn in_contact(&self) -> bool {
        self.steady.as_ref().is_some_and(|s| s.grazing_margin > 0.0)
    }

    /// The linear dynamic factor, where there is a steady response.
    pub fn dynamic_factor(&self) -> Option<f64> {
        self.steady.as_ref().map(|s| s.dynamic_factor)
    }

    fn contact_word(&self) -> &'static str {
        match &self.steady {
            None => "",
            Some(_) if self.in_contact() => "kept",
            Some(_) => "lost",
        }
    }
}

fn num(v: f64) -> String {
    format!("{v}")
}

fn opt(v: Option<f64>) -> String {
    v.map(num).unwrap_or_default()
}

fn parse(s: &str, col: &str) -> Result<f64, CsvError> {
    s.parse::<f64>().map_err(|_| CsvError::NotANumber {
        column: col.into(),
        value: s.into(),
    })
}

fn parse_opt(s: &str, col: &str) -> Result<Option<f64>, CsvError> {
    if s.is_empty() {
        Ok(None)
    } else {
        parse(s, col).map(Some)
    }
}

/// The columns of `frf.csv`, in order.
const COLUMNS: &str = "omega,rpm,mesh_frequency_hz,x_mean,x_1,x_2,x_3,x_1_um,x_2_um,x_3_um,force_mean,force_1,force_2,force_3,force_1_n,force_2_n,force_3_n,dynamic_factor,grazing_margin,contact,iso_kv,stability,max_multiplier";

impl CsvRow for FrfRow {
    fn header() -> String {
        COLUMNS.into()
    }
    fn to_csv(&self) -> String {
        let three = |v: Option<[f64; ORDERS]>| match v {
            Some(a) => a.map(num).to_vec(),
            None => vec![String::new(); ORDERS],
        };
        let mut f = vec![num(self.omega), opt(self.rpm), opt(self.mesh_frequency_hz)];
        match &self.steady {
            Some(r) => {
                f.push(num(r.x_mean));
                f.extend(r.x.map(num));
                f.extend(three(r.x_um));
                f.push(num(r.force_mean));
                f.extend(r.force.map(num));
                f.extend(three(r.force_n));
                f.extend([num(r.dynamic_factor), num(r.grazing_margin)]);
            }
            // No steady response: its 16 cells are empty.
            None => f.extend(std::iter::repeat_n(String::new(), 16)),
        }
        f.extend([
            self.contact_word().to_string(),
            opt(self.iso_kv),
            (if self.stable() { "stable" } else { "unstable" }).to_string(),
            num(self.max_multiplier),
        ]);
        f.join(",")
    }
    fn from_csv(f: &[&str]) -> Result<Self, CsvError> {
        let cols: Vec<&str> = COLUMNS.split(',').collect();
        let p = |i: usize| parse(f[i], cols[i]);
        let po = |i: usize| parse_opt(f[i], cols[i]);
        let three = |i: usize| -> Result<Option<[f64; ORDERS]>, CsvError> {
            Ok(match (po(i)?, po(i + 1)?, po(i + 2)?) {
                (Some(a), Some(b), Some(c)) => Some([a, b, c]),
                _ => None,
            })
        };
        let stable = match f[21] {
            "stable" => true,
            "unstable" => false,
            other => {
                return Err(CsvError::NotANumber {
                    column: "stability".into(),
                    value: other.into(),
                })
            }
        };
        let steady = if stable {
            Some(Steady {
                x_mean: p(3)?,
                x: [p(4)?, p(5)?, p(6)?],
                x_um: three(7)?,
                force_mean: p(10)?,
                force: [p(11)?, p(12)?, p(13)?],
                force_n: three(14)?,
                dynamic_factor: p(17)?,
                grazing_margin: p(18)?,
            })
        } else {
            None
        };
        let row = FrfRow {
            omega: p(0)?,
            rpm: po(1)?,
            mesh_frequency_hz: po(2)?,
            max_multiplier: p(22)?,
            steady,
            iso_kv: po(20)?,
        };
        if let Some(r) = &row.steady {
            if f[19] != row.contact_word() {
                return Err(CsvError::Contradicts {
                    column: "contact".into(),
                    value: f[19].into(),
                    other: "grazing_margin".into(),
                    other_value: r.grazing_margin,
                });
            }
            if !(r.dynamic_factor.is_finite() && r.dynamic_factor >= 0.0) {
                return Err(CsvError::OutOfRange {
                    column: "dynamic_factor".into(),
                    value: r.dynamic_factor,
                    what: "a dynamic factor".into(),
                });
            }
        }
        if stable != (row.max_multiplier < 1.0) {
            return Err(CsvError::Contradicts {
                column: "stability".into(),
                value: f[21].into(),
                other: "max_multiplier".into(),
                other_value: row.max_multiplier,
            });
        }
        Ok(row)
    }
}

/// A located resonance: a peak of one mesh order's X amplitude.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Resonance {
    /// The mesh order whose amplitude peaks.
    pub order: usize,
    /// Where, Omega (located to 1e-6 by golden-section search).
    pub omega: f64,
    /// Where, rpm (physical studies).
    pub rpm: Option<f64>,
    /// Peak amplitude of X in that order, units of b.
    pub x_amplitude: f64,
    /// The same in um.
    pub x_amplitude_um: Option<f64>,
    /// The mode met there (index into the modes, by frequency).
    pub mode: usize,
    /// Its name.
    pub mode_name: String,
    /// The mesh order that meets the mode (`exciting_order * omega` nearest
    /// its frequency): this peak's own order, or another order whose
    /// resonance the stiffness variation carries into this one.
    pub exciting_order: usize,
    /// `exciting_order * omega / mode frequency`: 1 at the undamped natural
    /// frequency.
    pub frequency_ratio: f64,
    /// Linear dynamic factor at the peak.
    pub dynamic_factor: f64,
}

/// A mode in the report: undamped and damped frequency, name, shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeRecord {
    /// The undamped mode.
    #[serde(flatten)]
    pub mode: Mode,
    /// Damped natural frequency in contact, units of w_n (the imaginary
    /// part of the contact linearisation's eigenvalue), when it oscillates.
    pub damped_frequency: Option<f64>,
    /// The undamped frequency in Hz (physical studies).
    pub frequency_hz: Option<f64>,
    /// The pinion speed at which mesh order 1 meets it, rpm.
    pub order_1_rpm: Option<f64>,
}

/// A speed range where contact is lost (the linear answer does not hold).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LossRange {
    /// First and last Omega of the range on the grid.
    pub omega: (f64, f64),
    /// The same in rpm.
    pub rpm: Option<(f64, f64)>,
    /// Least grazing margin in it (most negative).
    pub worst_margin: f64,
}

/// A speed range where the linear time-periodic system is unstable: an
/// instability tongue of the parametric (stiffness) excitation, inside
/// which no steady response exists — the motion grows until contact is
/// lost (the nonlinear sweep decides what it becomes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tongue {
    /// Its edges, Omega: where the largest multiplier modulus passes 1,
    /// located by bisection to 1e-9 (relative) between grid speeds; a range
    /// end where the tongue runs past it.
    pub omega: (f64, f64),
    /// The same in rpm (physical studies).
    pub rpm: Option<(f64, f64)>,
    /// Whether each edge was located (false: the range ends inside it).
    pub located: (bool, bool),
    /// The largest multiplier modulus on the grid inside it.
    pub max_multiplier: f64,
    /// The critical multiplier there: `minus-one` (a period-2 response
    /// grows: the principal tongue at twice a natural frequency and its
    /// like), `plus-one`, or `complex` (a combination resonance).
    pub kind: crate::shooting::MultiplierKind,
}

impl Tongue {
    /// One line: where, why, what it means.
    pub fn describe(&self) -> String {
        let at = |w: f64, r: Option<f64>| match r {
            Some(n) => format!("{n:.0} rpm (Omega {w:.7})"),
            None => format!("Omega {w:.7}"),
        };
        let edge = |located: bool| if located { "" } else { " (range end)" };
        let why = match self.kind {
            crate::shooting::MultiplierKind::MinusOne => {
                "a multiplier through -1: a response at half the mesh frequency grows (parametric resonance)"
            }
            crate::shooting::MultiplierKind::PlusOne => {
                "a real multiplier through +1 (parametric resonance)"
            }
            crate::shooting::MultiplierKind::Complex => {
                "a complex pair through |mu| = 1 (combination resonance)"
            }
        };
        format!(
            "unstable (instability tongue, no steady response) over {}{} – {}{}: {why}, largest |mu| {:.4}; the nonlinear sweep decides the motion there",
            at(self.omega.0, self.rpm.map(|r| r.0)),
            edge(self.located.0),
            at(self.omega.1, self.rpm.map(|r| r.1)),
            edge(self.located.1),
            self.max_multiplier
        )
    }
}

/// `frf.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FrfReport {
    /// Study name.
    pub study: String,
    /// The settings.
    pub spec: FrfSpec,
    /// Speeds computed.
    pub points: usize,
    /// The modes in contact, ascending.
    pub modes: Vec<ModeRecord>,
    /// Every resonance on the range.
    pub resonances: Vec<Resonance>,
    /// The largest linear dynamic factor of the steady response and where
    /// (Omega, rpm): the peak located by golden-section search between the
    /// grid neighbours of the grid's largest (none when no speed of the
    /// range has a steady response).
    pub max_dynamic_factor: Option<(f64, f64, Option<f64>)>,
    /// Where the linear time-periodic system is unstable (no steady
    /// response: parametric resonance), edges located to 1e-9 in Omega.
    pub tongues: Vec<Tongue>,
    /// Where contact is lost.
    pub contact_lost: Vec<LossRange>,
    /// The parameters.
    pub parameters: ParameterRecord,
}

/// A frequency-response run.
pub struct Frf {
    study: Study,
    spec: FrfSpec,
}

/// The row of `frf.csv` at `omega`: the multipliers, and the steady
/// response where the system is stable.
fn row_of(study: &Study, omega: f64, max_multiplier: f64, r: Option<&solve::Response>) -> FrfRow {
    let g = &study.case.groups;
    let scale = g.scale.as_ref();
    let rpm = scale.map(|s| s.rpm(omega));
    FrfRow {
        omega,
        rpm,
        mesh_frequency_hz: scale.map(|s| s.mesh_frequency_hz(omega)),
        max_multiplier,
        steady: r.map(|r| steady_of(study, r)),
        iso_kv: rpm.and_then(|n| crate::results::sweep::kv_model(study).map(|m| m.at(n).kv)),
    }
}

/// The response's mesh orders, dynamic factor and grazing margin.
fn steady_of(study: &Study, r: &solve::Response) -> Steady {
    let g = &study.case.groups;
    let scale = g.scale.as_ref();
    let (margin, fmax) = r.extremes(SAMPLES);
    // The model's observable: X for the helical pair, the deflection x for
    // the spur pair (its line-of-action groups make the helical pair's
    // linear system its own, the bearings decoupled and at rest).
    let obs = |k: usize| match study.case.model {
        ModelKind::Helical => r.x(k),
        ModelKind::SpurSdof => r.deflection(k),
    };
    let x: [f64; ORDERS] = std::array::from_fn(|k| 2.0 * obs(k + 1).norm());
    let force: [f64; ORDERS] = std::array::from_fn(|k| 2.0 * r.contact_force(k + 1).norm());
    Steady {
        x_mean: obs(0).re,
        x,
        x_um: scale.map(|s| x.map(|v| v * s.half_backlash_m * 1e6)),
        force_mean: r.contact_force(0).re,
        force,
        force_n: scale.map(|s| force.map(|v| v * s.force_n())),
        dynamic_factor: fmax / (g.f_m / g.cc),
        grazing_margin: margin,
    }
}

/// The maximiser of `f` between `x0` and `x1` (a single peak inside) by
/// golden-section search, to `rel` of the upper end.
fn golden_max(
    x0: f64,
    x1: f64,
    rel: f64,
    f: impl Fn(f64) -> Result<f64, Error>,
) -> Result<f64, Error> {
    let (mut a, mut b) = (x0.min(x1), x0.max(x1));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    while b - a > rel * b {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d)?;
        }
    }
    Ok(0.5 * (a + b))
}

/// The largest multiplier modulus at `omega`.
fn max_multiplier(lin: &Linear, omega: f64) -> f64 {
    lin.floquet(omega).max_modulus
}

/// The speed between `stable` and `unstable` where the largest multiplier
/// modulus passes 1, by bisection to 1e-9 (relative).
fn tongue_edge(lin: &Linear, mut stable: f64, mut unstable: f64) -> f64 {
    while (unstable - stable).abs() > 1e-9 * stable.abs().max(unstable.abs()) {
        let mid = 0.5 * (stable + unstable);
        if max_multiplier(lin, mid) < 1.0 {
            stable = mid;
        } else {
            unstable = mid;
        }
    }
    0.5 * (stable + unstable)
}

/// The contiguous unstable runs of the grid, with located edges.
fn tongues(lin: &Linear, study: &Study, rows: &[FrfRow]) -> Vec<Tongue> {
    let scale = study.case.groups.scale.as_ref();
    let mut out = vec![];
    let mut i = 0;
    while i < rows.len() {
        if rows[i].stable() {
            i += 1;
            continue;
        }
        let mut j = i;
        while j + 1 < rows.len() && !rows[j + 1].stable() {
            j += 1;
        }
        let lo = match i {
            0 => (rows[0].omega, false),
            _ => (tongue_edge(lin, rows[i - 1].omega, rows[i].omega), true),
        };
        let hi = match rows.get(j + 1) {
            None => (rows[j].omega, false),
            Some(next) => (tongue_edge(lin, next.omega, rows[j].omega), true),
        };
        let worst = (i..=j)
            .max_by(|a, b| rows[*a].max_multiplier.total_cmp(&rows[*b].max_multiplier))
            .unwrap_or(i);
        let f = lin.floquet(rows[worst].omega);
        let top = f.multipliers.first().copied().unwrap_or([0.0, 0.0]);
        let kind = if top[1].abs() > 1e-9 * top[0].hypot(top[1]) {
            crate::shooting::MultiplierKind::Complex
        } else if top[0] < 0.0 {
            crate::shooting::MultiplierKind::MinusOne
        } else {
            crate::shooting::MultiplierKind::PlusOne
        };
        out.push(Tongue {
            omega: (lo.0, hi.0),
            rpm: scale.map(|s| (s.rpm(lo.0), s.rpm(hi.0))),
            located: (lo.1, hi.1),
            max_multiplier: rows[worst].max_multiplier,
            kind,
        });
        i = j + 1;
    }
    out
}

impl Frf {
    fn solve(&self, lin: &Linear, omega: f64) -> Result<solve::Response, Error> {
        lin.solve(omega, self.spec.harmonics).map_err(|e| {
            Error::Input(format!(
                "{}: {e}; move the speed grid or {}",
                self.study.file,
                self.study.case.model.damping_hint()
            ))
        })
    }

    /// The resonance of `order` near grid point `i` (a local maximum),
    /// located by golden-section search between its neighbours.
    fn resonance(
        &self,
        lin: &Linear,
        modes: &[ModeRecord],
        omegas: &[f64],
        i: usize,
        order: usize,
    ) -> Result<Resonance, Error> {
        let amp = |w: f64| self.solve(lin, w).map(|r| 2.0 * r.x(order).norm());
        let w = golden_max(omegas[i - 1], omegas[i + 1], 1e-7, amp)?;
        let r = self.solve(lin, w)?;
        let row = steady_of(&self.study, &r);
        let rpm = self.study.case.groups.scale.as_ref().map(|s| s.rpm(w));
        // The (order, mode) pair whose frequencies meet best.
        let miss = |m: usize, j: usize| (m as f64 * w / modes[j].mode.frequency).ln().abs();
        let (exciting_order, mode) = (1..=ORDERS)
            .flat_map(|m| (0..modes.len()).map(move |j| (m, j)))
            .min_by(|a, b| miss(a.0, a.1).total_cmp(&miss(b.0, b.1)))
            .expect("the pair has modes");
        let m = &modes[mode];
        Ok(Resonance {
            order,
            omega: w,
            rpm,
            x_amplitude: row.x[order - 1],
            x_amplitude_um: row.x_um.map(|x| x[order - 1]),
            mode,
            mode_name: m.mode.name.clone(),
            exciting_order,
            frequency_ratio: exciting_order as f64 * w / m.mode.frequency,
            dynamic_factor: row.dynamic_factor,
        })
    }

    /// The largest linear dynamic factor: the grid's largest steady one,
    /// located by golden-section search between its grid neighbours when
    /// both have a steady response (else the grid value).
    fn peak_dynamic_factor(
        &self,
        lin: &Linear,
        rows: &[FrfRow],
    ) -> Result<Option<(f64, f64, Option<f64>)>, Error> {
        let Some(i) = (0..rows.len())
            .filter(|&i| rows[i].stable())
            .max_by(|a, b| {
                let df = |k: usize| rows[k].dynamic_factor().unwrap_or(f64::NEG_INFINITY);
                df(*a).total_cmp(&df(*b))
            })
        else {
            return Ok(None);
        };
        let grid = (
            rows[i].dynamic_factor().unwrap_or(0.0),
            rows[i].omega,
            rows[i].rpm,
        );
        let inner = i > 0 && i + 1 < rows.len() && rows[i - 1].stable() && rows[i + 1].stable();
        if !inner {
            return Ok(Some(grid));
        }
        let df = |w: f64| -> Result<f64, Error> {
            Ok(steady_of(&self.study, &self.solve(lin, w)?).dynamic_factor)
        };
        let w = golden_max(rows[i - 1].omega, rows[i + 1].omega, 1e-9, df)?;
        let v = df(w)?;
        // A peak between grid speeds inside an unresolved tongue is no
        // steady peak: keep the grid's.
        if v < grid.0 || max_multiplier(lin, w) >= 1.0 {
            return Ok(Some(grid));
        }
        let rpm = self.study.case.groups.scale.as_ref().map(|s| s.rpm(w));
        Ok(Some((v, w, rpm)))
    }

    fn modes(&self, lin: &Linear) -> Vec<ModeRecord> {
        let g = &self.study.case.groups;
        let damped = crate::study::case_model::modes(&self.study.case).damped_frequencies;
        let undamped = match self.study.case.model {
            ModelKind::Helical => lin.modes(),
            // One mode: the mesh on its line of action, at w_n (the
            // decoupled bearings of its line-of-action groups are none of
            // the model's).
            ModelKind::SpurSdof => vec![Mode {
                frequency: 1.0,
                share: [1.0, 0.0, 0.0, 0.0, 0.0],
                name: solve::DOF_NAMES[0].to_string(),
            }],
        };
        let paired = damped.len() == undamped.len();
        undamped
            .into_iter()
            .enumerate()
            .map(|(j, mode)| ModeRecord {
                damped_frequency: paired.then(|| damped[j]),
                frequency_hz: g
                    .scale
                    .as_ref()
                    .map(|s| s.mesh_frequency_hz(mode.frequency)),
                order_1_rpm: g.scale.as_ref().map(|s| s.rpm(mode.frequency)),
                mode,
            })
            .collect()
    }
}

/// The contiguous grid ranges where contact is lost.
fn loss_ranges(rows: &[FrfRow]) -> Vec<LossRange> {
    let mut out: Vec<LossRange> = vec![];
    let mut open = false;
    for r in rows {
        let Some(steady) = &r.steady else {
            open = false;
            continue;
        };
        if r.in_contact() {
            open = false;
            continue;
        }
        match (open, out.last_mut()) {
            (true, Some(l)) => {
                l.omega.1 = r.omega;
                l.rpm = l.rpm.zip(r.rpm).map(|(a, b)| (a.0, b));
                l.worst_margin = l.worst_margin.min(steady.grazing_margin);
            }
            _ => out.push(LossRange {
                omega: (r.omega, r.omega),
                rpm: r.rpm.map(|v| (v, v)),
                worst_margin: steady.grazing_margin,
            }),
        }
        open = true;
    }
    out
}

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

impl Analysis for Frf {
    type Unit = ();
    type Output = FrfReport;

    fn kind(&self) -> &'static str {
        "frf"
    }
    fn study(&self) -> &Study {
        &self.study
    }
    fn fingerprint(&self) -> String {
        crate::results::shard::fingerprint(&self.study, &self.spec)
    }
    fn write(&self, _: Vec<()>, dir: &Path, ctx: &Ctx<'_>) -> Result<FrfReport, Error> {
        let lin = Linear::of(&self.study.case.groups);
        let c = &self.study.case;
        let omegas: Vec<f64> = self
            .spec
            .axis
            .values()
            .into_iter()
            .map(|v| {
                self.spec
                    .axis
                    .param
                    .apply(c, v)
                    .map(|c| c.omega)
                    .map_err(|m| Error::Input(format!("{}: {m}", self.spec.axis.param.name())))
            })
            .collect::<Result<_, _>>()?;
        ctx.progress.begin(omegas.len() as u64, "speeds");
        let rows: Vec<FrfRow> = omegas
            .par_iter()
            .map(|&w| {
                let mu = max_multiplier(&lin, w);
                let r = if mu < 1.0 {
                    self.solve(&lin, w)
                        .map(|r| row_of(&self.study, w, mu, Some(&r)))
                } else {
                    Ok(row_of(&self.study, w, mu, None))
                };
                ctx.progress.tick();
                r
            })
            .collect::<Result<_, _>>()?;
        ctx.progress.end();
        let modes = self.modes(&lin);
        let mut resonances = vec![];
        for order in 1..=ORDERS {
            for i in 1..rows.len().saturating_sub(1) {
                // A peak between steady neighbours (a tongue's edge is no
                // resonance of the steady response).
                let amp = |k: usize| rows[k].steady.as_ref().map(|s| s.x[order - 1]);
                let (Some(a), Some(b), Some(n)) = (amp(i - 1), amp(i), amp(i + 1)) else {
                    continue;
                };
                if b > a && b >= n {
                    let r = self.resonance(&lin, &modes, &omegas, i, order)?;
                    // A peak that meets no mode (a shoulder between an
                    // anti-resonance and a resonance) is not a resonance.
                    if (r.frequency_ratio - 1.0).abs() <= MODE_MATCH {
                        resonances.push(r);
                    }
                }
            }
        }
        resonances.sort_by(|a, b| a.omega.total_cmp(&b.omega).then(a.order.cmp(&b.order)));
        let max_dynamic_factor = self.peak_dynamic_factor(&lin, &rows)?;
        let tongues = tongues(&lin, &self.study, &rows);
        let report = FrfReport {
            study: self.study.name.clone(),
            spec: self.spec.clone(),
            points: rows.len(),
            modes,
            resonances,
            max_dynamic_factor,
            tongues,
            contact_lost: loss_ranges(&rows),
            parameters: ParameterRecord::of(&self.study),
        };
        write_text(dir, "frf.csv", &csv_text(&rows))?;
        write_json(dir, "frf.json", &report)?;
        write_fig(
            dir,
            "frf",
            &figure(
                &self.study.name,
                self.study.case.model,
                &rows,
                &report.tongues,
            ),
        )?;
        Ok(report)
    }
    fn summary(&self, r: &FrfReport, dir: &Path, seconds: f64) -> String {
        let at = |w: f64, rpm: Option<f64>| match rpm {
            Some(n) => format!("{n:.0} rpm (Omega {w:.4})"),
            None => format!("Omega {w:.4}"),
        };
        let mut t = format!(
            "{}: linear response in permanent contact at {} speeds, {} harmonics\n",
            r.study, r.points, r.spec.harmonics
        );
        for m in &r.resonances {
            let by = if m.exciting_order == m.order {
                String::new()
            } else {
                format!(" by order {}", m.exciting_order)
            };
            t.push_str(&format!(
                "  peak of order {} at {}: mode {} ({}) met{by}, dynamic factor {:.3}\n",
                m.order,
                at(m.omega, m.rpm),
                m.mode + 1,
                m.mode_name,
                m.dynamic_factor
            ));
        }
        match r.max_dynamic_factor {
            Some((df, w, rpm)) => t.push_str(&format!(
                "  largest linear dynamic factor {df:.3} at {}\n",
                at(w, rpm)
            )),
            None => t.push_str("  no speed of the range has a steady response\n"),
        }
        for g in &r.tongues {
            t.push_str(&format!("  {}\n", g.describe()));
        }
        for l in &r.contact_lost {
            t.push_str(&format!(
                "  contact lost (the linear answer does not hold) over {} – {}\n",
                at(l.omega.0, l.rpm.map(|x| x.0)),
                at(l.omega.1, l.rpm.map(|x| x.1))
            ));
        }
        t.push_str(&format!("  {seconds:.1} s; results in {}\n", dir.display()));
        t
    }
}

//! # The `[calibrate]` section: unknowns, observations, settings
//!
//! Owns what a calibration may say and its validation against the study's
//! case: unknowns are numeric study keys ([`Knob`]s) with bounds (and an
//! optional prior value and scale); observations — a regime table and
//! steady points — come from the section itself or from the TOML or CSV
//! file it names (`observations = "rig.toml"`), every one checked with the
//! file, the line and the accepted range: unknown class names, reversed or
//! overlapping intervals, speeds outside the study's range, NaN, negative
//! amplitudes, ragged CSV rows.

use super::campbell::{campbell, CampbellObs, RawCampbell, Scales};
use crate::analysis::MESH_ORDERS;
use crate::classify::MotionClass;
use crate::optimise::search::SearchSettings;
use crate::study::{Document, ErrorKind, Knob, Study, StudyError, OMEGA_MAX, OMEGA_MIN};
use serde::Deserialize;
use std::path::{Path, PathBuf};

mod observations;
use observations::{observations_file, points, regimes};

/// The `[calibrate]` section as written.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct RawCalibrate {
    budget: Option<i64>,
    seed: Option<i64>,
    particles: Option<i64>,
    global_fraction: Option<f64>,
    samples_per_interval: Option<i64>,
    direction: Option<String>,
    dynamic_factor_of: Option<String>,
    observations: Option<String>,
    #[serde(default)]
    unknown: Vec<RawUnknown>,
    #[serde(default)]
    regime: Vec<RawRegime>,
    #[serde(default)]
    point: Vec<RawPoint>,
    weights: Option<RawWeights>,
    noise: Option<RawNoise>,
    identified_within: Option<f64>,
    campbell: Option<RawCampbell>,
}

#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
struct RawNoise {
    dynamic_factor: Option<f64>,
    rms_dte: Option<f64>,
    orders: Option<f64>,
    campbell: Option<f64>,
}

#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct RawUnknown {
    key: String,
    min: f64,
    max: f64,
    prior: Option<f64>,
    scale: Option<f64>,
}

#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct RawRegime {
    from_rpm: Option<f64>,
    to_rpm: Option<f64>,
    from_omega: Option<f64>,
    to_omega: Option<f64>,
    class: String,
    direction: Option<String>,
}

#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
struct RawPoint {
    rpm: Option<f64>,
    omega: Option<f64>,
    dynamic_factor: Option<f64>,
    rms_dte_um: Option<f64>,
    rms_dte: Option<f64>,
    order1_um: Option<f64>,
    order2_um: Option<f64>,
    order3_um: Option<f64>,
    order1: Option<f64>,
    order2: Option<f64>,
    order3: Option<f64>,
}

#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
struct RawWeights {
    regimes: Option<f64>,
    points: Option<f64>,
    prior: Option<f64>,
    campbell: Option<f64>,
}

/// An observations file: the same tables as the section.
#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
struct RawObservations {
    #[serde(default)]
    regime: Vec<RawRegime>,
    #[serde(default)]
    point: Vec<RawPoint>,
}

/// A motion class as observed on a rig.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Observed {
    /// `period-N`: exactly that period.
    Period(usize),
    /// `period-n`: periodic with a period of at least 2 (a
    /// period-doubling route seen, its period not counted).
    PeriodN,
    /// `quasi-periodic`.
    QuasiPeriodic,
    /// `chaotic`.
    Chaotic,
    /// `not periodic`: quasi-periodic, chaotic or unresolved.
    NotPeriodic,
}

/// The class names an observation may give.
pub const CLASS_NAMES: &str =
    "period-1, period-2, ... (period-N), period-n (any period >= 2), quasi-periodic, chaotic, not periodic";

impl Observed {
    /// The observed class of `name`, None for a name of no class.
    pub fn parse(name: &str) -> Option<Observed> {
        match name.trim() {
            "period-n" => Some(Observed::PeriodN),
            "quasi-periodic" => Some(Observed::QuasiPeriodic),
            "chaotic" => Some(Observed::Chaotic),
            "not periodic" | "not-periodic" => Some(Observed::NotPeriodic),
            n => n
                .strip_prefix("period-")
                .and_then(|k| k.parse::<usize>().ok())
                .filter(|&k| k >= 1)
                .map(Observed::Period),
        }
    }

    /// Whether the model's class `c` agrees with this observation.
    pub fn agrees(&self, c: &MotionClass) -> bool {
        match (self, c) {
            (Observed::Period(n), MotionClass::Periodic(m)) => n == m,
            (Observed::PeriodN, MotionClass::Periodic(m)) => *m >= 2,
            (Observed::QuasiPeriodic, MotionClass::QuasiPeriodic) => true,
            (Observed::Chaotic, MotionClass::Chaotic) => true,
            (Observed::NotPeriodic, c) => c.period().is_none(),
            _ => false,
        }
    }
}

impl std::fmt::Display for Observed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Observed::Period(n) => write!(f, "period-{n}"),
            Observed::PeriodN => f.write_str("period-n"),
            Observed::QuasiPeriodic => f.write_str("quasi-periodic"),
            Observed::Chaotic => f.write_str("chaotic"),
            Observed::NotPeriodic => f.write_str("not periodic"),
        }
    }
}

/// Which force an observed dynamic factor divides by the static force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ForceOf {
    /// The tooth contact force `kappa g(Delta)` (the model's dynamic factor).
    Contact,
    /// The total mesh force, contact and damping: what a strain-gauge rig
    /// measures.
    Mesh,
}

/// A sweep direction of observations: the run-up or the run-down.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Way {
    /// Rising speed.
    Up,
    /// Falling speed.
    Down,
}

impl Way {
    fn parse(s: &str) -> Option<Way> {
        match s {
            "up" => Some(Way::Up),
            "down" => Some(Way::Down),
            _ => None,
        }
    }

    /// The directions a regime's `direction` names: `up`, `down`, or
    /// `both` (the interval was seen so on the run-up and on the run-down).
    fn parse_many(s: &str) -> Option<Vec<Way>> {
        match s {
            "both" => Some(vec![Way::Up, Way::Down]),
            _ => Way::parse(s).map(|w| vec![w]),
        }
    }
}

/// One interval of the regime table (Omega), with its observed class.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Regime {
    /// Lower end, Omega.
    pub from_omega: f64,
    /// Upper end, Omega.
    pub to_omega: f64,
    /// What was seen.
    pub class: Observed,
    /// In which direction.
    pub direction: Way,
}

/// One steady operating point with its measured amplitudes.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SteadyPoint {
    /// Omega of the point.
    pub omega: f64,
    /// Peak over static mesh force, if measured.
    pub dynamic_factor: Option<f64>,
    /// RMS dynamic transmission error, um, if measured (physical studies;
    /// compared with the model's in um, so a fitted backlash keeps it).
    pub rms_dte_um: Option<f64>,
    /// RMS dynamic transmission error in units of b, if measured.
    pub rms_dte: Option<f64>,
    /// Amplitudes of the DTE's mesh orders 1-3, um, where measured.
    pub orders_um: [Option<f64>; MESH_ORDERS],
    /// Amplitudes of the DTE's mesh orders 1-3 in units of b, where measured.
    pub orders: [Option<f64>; MESH_ORDERS],
}

/// An unknown: a study key and its bounds, optionally a prior.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Unknown {
    /// The key.
    pub knob: Knob,
    /// Lower bound, in the key's unit.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// The value the study states (the starting point; the "before").
    pub start: f64,
    /// Prior value and scale: a penalty `((x - prior) / scale)^2`.
    pub prior: Option<(f64, f64)>,
}

impl Unknown {
    /// The value at unit coordinate `u` in [0, 1].
    pub fn at(&self, u: f64) -> f64 {
        self.min + u.clamp(0.0, 1.0) * (self.max - self.min)
    }
}

/// The stated observation noise: the standard deviation of `ln(observed)`
/// per kind of observation (a relative error: 0.02 is about 2 %).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Noise {
    /// A dynamic factor (default 0.02).
    pub dynamic_factor: f64,
    /// An RMS dynamic transmission error (default 0.05).
    pub rms_dte: f64,
    /// A mesh order's amplitude (default 0.05).
    pub orders: f64,
    /// A Campbell matrix's track amplitude (default 0.1).
    pub campbell: f64,
}

impl Default for Noise {
    fn default() -> Self {
        Self {
            dynamic_factor: 0.02,
            rms_dte: 0.05,
            orders: 0.05,
            campbell: 0.1,
        }
    }
}

/// Weights of the score's parts.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Weights {
    /// The regime table's disagreement (share of the observed speed range).
    pub regimes: f64,
    /// The points' mean squared log ratio.
    pub points: f64,
    /// The priors' penalty.
    pub prior: f64,
    /// The Campbell tracks' mean squared log ratio.
    #[serde(default)]
    pub campbell: f64,
}

/// A validated calibration.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CalibrateSpec {
    /// The unknowns.
    pub unknowns: Vec<Unknown>,
    /// The regime table.
    pub regimes: Vec<Regime>,
    /// The steady points.
    pub points: Vec<SteadyPoint>,
    /// Class samples per regime interval.
    pub samples_per_interval: usize,
    /// The score's weights.
    pub weights: Weights,
    /// The search.
    pub search: SearchSettings,
    /// The observations file, if the observations came from one.
    pub observations_file: Option<String>,
    /// A measured Campbell matrix's mesh-order tracks.
    pub campbell: Option<CampbellObs>,
    /// The force of an observed dynamic factor.
    pub dynamic_factor_of: ForceOf,
    /// The observation noise the intervals assume.
    pub noise: Noise,
    /// An unknown counts as identified when its 95 % interval lies inside
    /// its bounds and its half-width is at most this share of its value.
    pub identified_within: f64,
}

/// Checks of one file's values: errors at a key of `doc`.
struct At<'d> {
    doc: &'d Document,
}

impl At<'_> {
    fn err(&self, key: &str, m: impl Into<String>) -> StudyError {
        self.doc.error(key, ErrorKind::Invalid(m.into()))
    }
    fn range(&self, key: &str, what: &str, v: f64, accepted: String) -> StudyError {
        self.doc.error(
            key,
            ErrorKind::OutOfRange {
                what: what.into(),
                value: crate::study::error::num(v),
                accepted,
            },
        )
    }
}

impl CalibrateSpec {
    /// The study's `[calibrate]` section, validated; None without one.
    pub fn from_study(study: &Study) -> Result<Option<CalibrateSpec>, StudyError> {
        let Some(r) = study.section::<RawCalibrate>("calibrate")? else {
            return Ok(None);
        };
        let at = At {
            doc: study.document(),
        };
        let per = study.rpm_per_omega();
        let physical = study.case.physical.is_some();
        let count = |key: &str, v: Option<i64>, d: usize, lo: i64, hi: i64| match v {
            None => Ok(d),
            Some(v) if (lo..=hi).contains(&v) => Ok(v as usize),
            Some(v) => Err(at.range(
                key,
                key,
                v as f64,
                format!("whole number {lo} <= value <= {hi}"),
            )),
        };
        let budget = count("calibrate.budget", r.budget, 60, 1, 100_000)?;
        let particles = count("calibrate.particles", r.particles, 8, 2, 1000)?;
        let samples_per_interval = count(
            "calibrate.samples_per_interval",
            r.samples_per_interval,
            3,
            1,
            50,
        )?;
        let seed = match r.seed {
            None => 1,
            Some(s) if s >= 0 => s as u64,
            Some(s) => {
                return Err(at.range(
                    "calibrate.seed",
                    "seed",
                    s as f64,
                    format!("whole number 0 <= value <= {}", i64::MAX),
                ))
            }
        };
        let global_fraction = match r.global_fraction {
            None => 0.6,
            Some(x) if x.is_finite() && x > 0.0 && x < 1.0 => x,
            Some(x) => {
                return Err(at.range(
                    "calibrate.global_fraction",
                    "share of the budget for the swarm",
                    x,
                    "0 < value < 1".into(),
                ))
            }
        };
        let dynamic_factor_of = match r.dynamic_factor_of.as_deref() {
            None | Some("contact") => ForceOf::Contact,
            Some("mesh") => ForceOf::Mesh,
            Some(d) => {
                return Err(at.err(
                    "calibrate.dynamic_factor_of",
                    format!("`{d}`: accepted contact (the tooth contact force) or mesh (the total mesh force, contact and damping)"),
                ))
            }
        };
        let default_ways = match r.direction.as_deref() {
            None => vec![Way::Up],
            Some(d) => Way::parse_many(d).ok_or_else(|| {
                at.err(
                    "calibrate.direction",
                    format!("`{d}`: accepted up, down or both"),
                )
            })?,
        };
        // A Campbell run is one run: with `both` it is the run-up unless
        // its own `direction` says otherwise.
        let default_way = default_ways[0];
        let w = r.weights.clone().unwrap_or_default();
        let weight = |key: &str, v: Option<f64>| match v {
            None => Ok(1.0),
            Some(x) if x.is_finite() && x >= 0.0 => Ok(x),
            Some(x) => Err(at.range(key, "weight", x, "a finite value >= 0".into())),
        };
        let n = r.noise.clone().unwrap_or_default();
        let d = Noise::default();
        let sd = |key: &str, v: Option<f64>, default: f64| match v {
            None => Ok(default),
            Some(x) if x.is_finite() && x > 0.0 && x <= 1.0 => Ok(x),
            Some(x) => Err(at.range(
                key,
                "standard deviation of ln(observed)",
                x,
                "0 < value <= 1".into(),
            )),
        };
        let noise = Noise {
            dynamic_factor: sd(
                "calibrate.noise.dynamic_factor",
                n.dynamic_factor,
                d.dynamic_factor,
            )?,
            rms_dte: sd("calibrate.noise.rms_dte", n.rms_dte, d.rms_dte)?,
            orders: sd("calibrate.noise.orders", n.orders, d.orders)?,
            campbell: sd("calibrate.noise.campbell", n.campbell, d.campbell)?,
        };
        let identified_within = match r.identified_within {
            None => 0.25,
            Some(x) if x.is_finite() && x > 0.0 && x <= 10.0 => x,
            Some(x) => {
                return Err(at.range(
                    "calibrate.identified_within",
                    "largest interval half-width over the value",
                    x,
                    "0 < value <= 10".into(),
                ))
            }
        };
        let weights = Weights {
            regimes: weight("calibrate.weights.regimes", w.regimes)?,
            points: weight("calibrate.weights.points", w.points)?,
            prior: weight("calibrate.weights.prior", w.prior)?,
            campbell: weight("calibrate.weights.campbell", w.campbell)?,
        };
        let mut regs = regimes(
            &at,
            "calibrate.",
            &r.regime,
            per,
            &default_ways,
            study.case.classify.max_period,
        )?;
        let mut pts = points(&at, "calibrate.", &r.point, per, physical)?;
        let observations_file = match &r.observations {
            None => None,
            Some(name) => {
                let path = relative_to(&study.file, name);
                let file = path.display().to_string();
                let (fr, fp) = observations_file(
                    &path,
                    &file,
                    per,
                    physical,
                    &default_ways,
                    study.case.classify.max_period,
                )?;
                regs.extend(fr);
                pts.extend(fp);
                Some(file)
            }
        };
        let scales = per.and_then(|per| {
            let sc = study.case.groups.scale.as_ref()?;
            Some(Scales {
                rpm_per_omega: per,
                mesh_hz_per_rpm: sc.mesh_frequency_hz(1.0) / per,
            })
        });
        let campbell = match &r.campbell {
            None => None,
            Some(c) => Some(campbell(
                c,
                &relative_to(&study.file, &c.file),
                scales,
                default_way,
                &|key, m| at.err(key, m),
            )?),
        };
        if regs.is_empty() && pts.is_empty() && campbell.is_none() {
            return Err(at.err("calibrate", "no observations: add [[calibrate.regime]] or [[calibrate.point]] entries, name a file in `observations`, or a Campbell matrix in [calibrate.campbell]"));
        }
        if r.unknown.is_empty() {
            return Err(at.err(
                "calibrate.unknown",
                "no unknown: add [[calibrate.unknown]] entries with key, min, max",
            ));
        }
        let mut unknowns = vec![];
        for (i, u) in r.unknown.iter().enumerate() {
            let key = format!("calibrate.unknown[{i}]");
            let knob =
                Knob::resolve(&u.key, &study.case).map_err(|e| at.err(&key, e.to_string()))?;
            if knob.sets_speed() {
                return Err(at.err(
                    &key,
                    format!("`{}`: the speed is what the observations are over, not an unknown; accepted: a real-valued key that is not a speed", u.key),
                ));
            }
            if knob.is_whole() {
                return Err(at.err(
                    &key,
                    format!("`{}` takes whole numbers, which a continuous fit cannot give; accepted: a real-valued key (state the whole number in the study)", knob.name()),
                ));
            }
            if unknowns.iter().any(|o: &Unknown| o.knob == knob) {
                return Err(at.err(&key, format!("`{}` is an unknown twice", knob.name())));
            }
            if !(u.min.is_finite() && u.max.is_finite() && u.min < u.max) {
                return Err(at.err(
                    &key,
                    format!(
                        "min = {} and max = {}: accepted finite with min < max",
                        u.min, u.max
                    ),
                ));
            }
            for x in [u.min, u.max] {
                knob.apply(&study.case, x).map_err(|e| {
                    at.err(&key, format!("the bound {x} of `{}`: {e}", knob.name()))
                })?;
            }
            let start = match knob.get(&study.case) {
                // The study's value is scored as the "before"; outside the
                // bounds it could win and be reported as the fit.
                Some(v) if !(u.min..=u.max).contains(&v) => {
                    return Err(at.err(
                        &key,
                        format!(
                            "the study states `{}` = {} outside the unknown's bounds {} .. {}; accepted: a study value inside [min, max] (move a bound or the study's value)",
                            knob.name(),
                            crate::study::error::num(v),
                            u.min,
                            u.max
                        ),
                    ))
                }
                Some(v) => v,
                None => 0.5 * (u.min + u.max),
            };
            let prior = match (u.prior, u.scale) {
                (None, None) => None,
                (Some(p), s) => {
                    if !(p.is_finite() && (u.min..=u.max).contains(&p)) {
                        return Err(at.range(
                            &format!("{key}.prior"),
                            "prior value",
                            p,
                            format!("{} <= value <= {}", u.min, u.max),
                        ));
                    }
                    let s = s.unwrap_or(0.25 * (u.max - u.min));
                    if !(s.is_finite() && s > 0.0) {
                        return Err(at.range(
                            &format!("{key}.scale"),
                            "prior scale",
                            s,
                            "a finite value > 0".into(),
                        ));
                    }
                    Some((p, s))
                }
                (None, Some(_)) => {
                    return Err(at.err(&format!("{key}.scale"), "a scale needs a `prior` value"))
                }
            };
            unknowns.push(Unknown {
                knob,
                min: u.min,
                max: u.max,
                start,
                prior,
            });
        }
        Ok(Some(CalibrateSpec {
            unknowns,
            regimes: regs,
            points: pts,
            samples_per_interval,
            weights,
            search: SearchSettings {
                budget,
                seed,
                particles,
                global_fraction,
                // The whole budget: a calibration's polish restarts (issue 39).
                fill_budget: true,
            },
            observations_file,
            campbell,
            dynamic_factor_of,
            noise,
            identified_within,
        }))
    }
}

/// `name` relative to the folder of the study file `study_file`.
fn relative_to(study_file: &str, name: &str) -> PathBuf {
    let p = Path::new(name);
    if p.is_absolute() {
        return p.to_path_buf();
    }
    Path::new(study_file)
        .parent()
        .unwrap_or(Path::new(""))
        .join(p)
}

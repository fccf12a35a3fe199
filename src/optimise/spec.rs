//! # Optimisation specification: schema, defaults, validation
//!
//! Owns what an `[optimise]` section may say, its defaults and its
//! validation against the study's case: the design variables resolve to
//! [`Knob`]s whose bounds are valid values of the case, the speed range lies
//! in the accepted Omega range, weights and budgets are in range.

use super::robust::{Band, Continuation, Distribution, RobustSpec, Starts, Uncertain};
use super::search::SearchSettings;
use super::{DesignSpace, DesignVar, MinBacklash, ObjectiveSpec, OptimiseSpec};
use crate::study::{ErrorKind, Knob, Study, StudyError, OMEGA_MAX, OMEGA_MIN};
use serde::Deserialize;

/// The `[optimise]` section as written.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawOptimise {
    budget: Option<i64>,
    seed: Option<i64>,
    particles: Option<i64>,
    global_fraction: Option<f64>,
    speeds: Option<i64>,
    speed_range_rpm: [f64; 2],
    window_width_rpm: Option<[f64; 2]>,
    window_points: Option<i64>,
    map_points: Option<[i64; 2]>,
    verify_factor: Option<i64>,
    speed_scan_points: Option<i64>,
    verify_kick: Option<f64>,
    #[serde(default)]
    variable: Vec<RawVariable>,
    objective: Option<RawObjective>,
    constraints: Option<RawConstraints>,
    required_window_rpm: Option<[f64; 2]>,
    #[serde(default)]
    uncertain: Vec<RawUncertain>,
    robust: Option<RawRobust>,
}

#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct RawVariable {
    key: String,
    min: f64,
    max: f64,
    width: Option<f64>,
    width_min: Option<f64>,
    width_max: Option<f64>,
    band_samples: Option<i64>,
}

#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct RawUncertain {
    key: String,
    range: Option<[f64; 2]>,
    normal: Option<[f64; 2]>,
    bounds: Option<[f64; 2]>,
    values: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
struct RawRobust {
    scan_speeds: Option<i64>,
    uncertain_samples: Option<i64>,
    continuation: Option<Continuation>,
    equilibrium: Option<bool>,
    kicks: Option<Vec<f64>>,
    random_starts: Option<i64>,
}

#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
struct RawObjective {
    nonperiodic: Option<f64>,
    max_lle: Option<f64>,
    max_dynamic_factor: Option<f64>,
    rms_dynamic_factor: Option<f64>,
    contact_loss: Option<f64>,
}

#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
struct RawConstraints {
    all_periodic: Option<bool>,
    max_dynamic_factor: Option<f64>,
    penalty: Option<f64>,
    min_backlash: Option<toml::Value>,
    min_backlash_um: Option<f64>,
    max_bad_basin: Option<f64>,
}

/// Defaults of the settings the section may omit.
pub mod defaults {
    /// Distinct design evaluations.
    pub const BUDGET: usize = 300;
    /// Seed of the search.
    pub const SEED: u64 = 1;
    /// Swarm size.
    pub const PARTICLES: usize = 12;
    /// Share of the budget for the swarm.
    pub const GLOBAL_FRACTION: f64 = 0.75;
    /// Speeds per window evaluation.
    pub const SPEEDS: usize = 12;
    /// Points of each 1-D variable scan.
    pub const WINDOW_POINTS: usize = 16;
    /// Points of the coarse 2-D map.
    pub const MAP_POINTS: (usize, usize) = (10, 8);
    /// Verification grid factor.
    pub const VERIFY_FACTOR: usize = 2;
    /// Speeds of the nominal design's speed scan.
    pub const SPEED_SCAN_POINTS: usize = 60;
    /// X' kick of the second verification start.
    pub const VERIFY_KICK: f64 = -1.5;
}

struct Check<'s>(&'s Study);

/// `(lo, lo inclusive, hi)`: accepted `lo <(=) value <= hi`.
#[derive(Clone, Copy)]
struct Bounds(f64, bool, f64);

impl Check<'_> {
    fn err(&self, key: &str, m: impl Into<String>) -> StudyError {
        self.0.error(key, ErrorKind::Invalid(m.into()))
    }

    fn range(&self, key: &str, what: &str, v: f64, b: Bounds) -> Result<f64, StudyError> {
        let Bounds(lo, lo_incl, hi) = b;
        let ok_lo = if lo_incl { v >= lo } else { v > lo };
        if v.is_finite() && ok_lo && v <= hi {
            Ok(v)
        } else {
            Err(self.0.error(
                key,
                ErrorKind::OutOfRange {
                    what: what.into(),
                    value: crate::study::error::num(v),
                    accepted: format!(
                        "{} {} value <= {}",
                        crate::study::error::num(lo),
                        if lo_incl { "<=" } else { "<" },
                        crate::study::error::num(hi)
                    ),
                },
            ))
        }
    }

    fn real(
        &self,
        key: &str,
        what: &str,
        v: Option<f64>,
        d: f64,
        b: Bounds,
    ) -> Result<f64, StudyError> {
        v.map_or(Ok(d), |v| self.range(key, what, v, b))
    }

    fn count(
        &self,
        key: &str,
        what: &str,
        v: Option<i64>,
        d: usize,
        lo: i64,
        hi: i64,
    ) -> Result<usize, StudyError> {
        match v {
            None => Ok(d),
            Some(v) if (lo..=hi).contains(&v) => Ok(v as usize),
            Some(v) => Err(self.0.error(
                key,
                ErrorKind::OutOfRange {
                    what: what.into(),
                    value: v.to_string(),
                    accepted: format!("whole number {lo} <= value <= {hi}"),
                },
            )),
        }
    }
}

/// `constraints.min_backlash = "iso"` (the ISO/TR 10064-2 guidance of the
/// study's `[gear]` drawing) or `constraints.min_backlash_um` (total normal
/// backlash, um): raises the lower bound of the backlash variable, or checks
/// the study's backlash when it is not a variable.
fn min_backlash(
    c: &Check<'_>,
    study: &Study,
    co: &RawConstraints,
    vars: &mut [DesignVar],
) -> Result<Option<MinBacklash>, StudyError> {
    const KEY: &str = "optimise.constraints.min_backlash";
    let (total_um, source) = match (&co.min_backlash, co.min_backlash_um) {
        (None, None) => return Ok(None),
        (Some(_), Some(_)) => {
            return Err(c.err(KEY, "give either `min_backlash = \"iso\"` or `min_backlash_um`, not both"))
        }
        (Some(toml::Value::String(s)), None) if s == "iso" => match &study.gear {
            Some(g) => (
                g.backlash.iso_minimum_um,
                format!(
                    "ISO/TR 10064-2 guidance for a = {:.2} mm, m_n = {} mm",
                    g.geometry.centre_distance, g.geometry.normal_module
                ),
            ),
            None => {
                return Err(c.err(KEY, "`\"iso\"` needs the [gear] drawing (centre distance and module); give `min_backlash_um` (total normal backlash, um) instead"))
            }
        },
        (Some(_), None) => {
            return Err(c.err(KEY, "accepted: the string \"iso\" (ISO/TR 10064-2 guidance of the [gear] drawing); for a value use `min_backlash_um` (total normal backlash 2b, um)"))
        }
        (None, Some(v)) => (
            c.range(
                "optimise.constraints.min_backlash_um",
                "least total normal backlash (um)",
                v,
                Bounds(0.0, false, 2e4),
            )?,
            "given".to_string(),
        ),
    };
    // The variable's unit: half backlash in mm or total in um; a band's
    // centre must keep its whole (widest) band above the minimum.
    let bound_of = |v: &DesignVar| {
        let half = v.band.map_or(0.0, |b| 0.5 * b.width_max);
        match v.key() {
            "mesh.half_backlash_mm" => Some(total_um * 5e-4 + half),
            "mesh.total_backlash_um" => Some(total_um + half),
            _ => None,
        }
    };
    let mut raised_bound = None;
    match vars.iter_mut().find_map(|v| bound_of(v).map(|b| (v, b))) {
        Some((v, lo)) => {
            if v.max < lo {
                return Err(c.err(
                    KEY,
                    format!(
                        "the least backlash {total_um:.1} um ({source}) is above the whole range of `{}` ({} to {}): no design can meet it; raise its max to at least {lo:.4}",
                        v.key(),
                        v.min,
                        v.max
                    ),
                ));
            }
            if v.min < lo {
                raised_bound = Some((v.min, lo));
                v.min = lo;
            }
        }
        None => {
            let have = 2e6
                * study
                    .case
                    .physical
                    .as_ref()
                    .map_or(f64::INFINITY, |p| p.half_backlash_m);
            if have < total_um {
                return Err(c.err(
                    KEY,
                    format!(
                        "the study's backlash 2b = {have:.1} um is below the least {total_um:.1} um ({source}) and backlash is not a design variable; add a variable `backlash` or `total_backlash` with min >= the least value"
                    ),
                ));
            }
        }
    }
    Ok(Some(MinBacklash {
        total_um,
        source,
        raised_bound,
    }))
}

/// A variable's band (`width`, or `width_min` .. `width_max`), checked:
/// positive widths, whole bands inside the key's accepted values.
fn band_of(
    c: &Check<'_>,
    study: &Study,
    key: &str,
    knob: &Knob,
    v: &RawVariable,
) -> Result<Option<Band>, StudyError> {
    let (lo, hi) = match (v.width, v.width_min, v.width_max) {
        (None, None, None) => {
            if v.band_samples.is_some() {
                return Err(c.err(
                    key,
                    "`band_samples` needs a band: give `width` or `width_min`",
                ));
            }
            return Ok(None);
        }
        (Some(w), None, None) => (w, w),
        (None, Some(a), b) => (a, b.unwrap_or(a)),
        _ => {
            return Err(c.err(
                key,
                "give either `width` (a fixed band) or `width_min` with an optional `width_max`, not both",
            ))
        }
    };
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
        return Err(c.err(
            key,
            format!(
                "band widths {lo} .. {hi} of `{}`: accepted 0 < width_min <= width_max",
                knob.name()
            ),
        ));
    }
    let samples = c.count(
        &format!("{key}.band_samples"),
        "band samples",
        v.band_samples,
        3,
        2,
        9,
    )?;
    for x in [v.min - 0.5 * hi, v.max + 0.5 * hi] {
        knob.apply(&study.case, x).map_err(|e| {
            c.err(
                key,
                format!(
                    "the band reaches {x} of `{}` (centre {} .. {}, width up to {hi}), outside the accepted range: {e}",
                    knob.name(),
                    v.min,
                    v.max
                ),
            )
        })?;
    }
    Ok(Some(Band {
        width_min: lo,
        width_max: hi,
        samples,
    }))
}

/// One uncertain parameter, checked.
fn uncertain_of(
    c: &Check<'_>,
    study: &Study,
    key: &str,
    u: &RawUncertain,
) -> Result<Uncertain, StudyError> {
    let knob = Knob::resolve(&u.key, &study.case).map_err(|m| c.err(key, m.to_string()))?;
    if knob.is_speed() {
        return Err(c.err(key, "the speed is not uncertain here: it is scanned"));
    }
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let distribution = match (u.range, u.normal, u.bounds, &u.values) {
        (Some([a, b]), None, None, None) if finite(&[a, b]) && a <= b => {
            Distribution::Uniform { lo: a, hi: b }
        }
        (None, Some([m, sd]), bounds, None) if finite(&[m, sd]) && sd > 0.0 => {
            let [a, b] = bounds.unwrap_or([m - 3.0 * sd, m + 3.0 * sd]);
            if !(finite(&[a, b]) && a < b && a <= m && m <= b) {
                return Err(c.err(
                    key,
                    format!("bounds [{a}, {b}] must be finite, increasing and hold the mean {m}"),
                ));
            }
            Distribution::Normal {
                mean: m,
                sd,
                lo: a,
                hi: b,
            }
        }
        (None, None, None, Some(v)) if !v.is_empty() && v.len() <= 64 && finite(v) => {
            Distribution::Values(v.clone())
        }
        _ => {
            return Err(c.err(
                key,
                "give one of: range = [min, max] (uniform, min <= max), normal = [mean, sd > 0] with optional bounds = [min, max] (default mean +- 3 sd), or values = [...] (1 to 64 values)",
            ))
        }
    };
    for x in distribution.grid() {
        knob.apply(&study.case, x).map_err(|e| {
            c.err(
                key,
                format!(
                    "value {x} of `{}` is outside the accepted range: {e}",
                    knob.name()
                ),
            )
        })?;
    }
    Ok(Uncertain { knob, distribution })
}

/// The robust settings, when `required_window_rpm` asks for them; an error
/// when bands, uncertain parameters, `[optimise.robust]` or
/// `max_bad_basin` are given without it.
fn robust_of(
    c: &Check<'_>,
    study: &Study,
    r: &RawOptimise,
    co: &RawConstraints,
    vars: &[DesignVar],
    scan: (f64, f64),
) -> Result<Option<RobustSpec>, StudyError> {
    let Some([lo, hi]) = r.required_window_rpm else {
        let robust_only = vars.iter().any(|v| v.band.is_some())
            || !r.uncertain.is_empty()
            || r.robust.is_some()
            || co.max_bad_basin.is_some();
        if robust_only {
            return Err(c.err(
                "optimise.required_window_rpm",
                "bands, [[optimise.uncertain]], [optimise.robust] and constraints.max_bad_basin judge a required speed window: give required_window_rpm = [min, max] (rpm)",
            ));
        }
        return Ok(None);
    };
    if !(lo.is_finite() && hi.is_finite() && scan.0 <= lo && lo < hi && hi <= scan.1) {
        return Err(c.err(
            "optimise.required_window_rpm",
            format!(
                "[{lo}, {hi}] is not an accepted required window; accepted: {} <= min < max <= {} rpm (inside speed_range_rpm)",
                scan.0, scan.1
            ),
        ));
    }
    if r.window_width_rpm.is_some() {
        return Err(c.err(
            "optimise.window_width_rpm",
            "a robust study (required_window_rpm) finds the stable window around the required one; the window width is its outcome, not an input: remove window_width_rpm",
        ));
    }
    let mut uncertain: Vec<Uncertain> = vec![];
    for (i, u) in r.uncertain.iter().enumerate() {
        let key = format!("optimise.uncertain[{i}]");
        let un = uncertain_of(c, study, &key, u)?;
        let taken = vars
            .iter()
            .map(|v| &v.knob)
            .chain(uncertain.iter().map(|x| &x.knob))
            .any(|k| crate::sweep::spec::same_quantity(k, &un.knob));
        if taken {
            return Err(c.err(
                &key,
                format!(
                    "`{}` is already a design variable or uncertain",
                    un.knob.name()
                ),
            ));
        }
        uncertain.push(un);
    }
    let rr = r.robust.clone().unwrap_or_default();
    let kicks = rr.kicks.unwrap_or_else(|| robust_defaults::KICKS.to_vec());
    if kicks.iter().any(|k| !k.is_finite() || k.abs() > 1e3) || kicks.len() > 16 {
        return Err(c.err(
            "optimise.robust.kicks",
            "accepted: at most 16 finite kicks, -1e3 <= kick <= 1e3",
        ));
    }
    let starts = Starts {
        continuation: rr.continuation.unwrap_or(Continuation::Neighbour),
        equilibrium: rr.equilibrium.unwrap_or(true),
        kicks,
        random: c.count(
            "optimise.robust.random_starts",
            "random starts",
            rr.random_starts,
            0,
            0,
            1000,
        )?,
    };
    if starts.count() == 0 {
        return Err(c.err(
            "optimise.robust",
            "no start left: give continuation = \"neighbour\" or \"path\", equilibrium = true, kicks or random_starts",
        ));
    }
    let max_bad_basin = c.real(
        "optimise.constraints.max_bad_basin",
        "largest share of bad starts",
        co.max_bad_basin,
        0.0,
        Bounds(0.0, true, 1.0),
    )?;
    Ok(Some(RobustSpec {
        required_rpm: (lo, hi),
        scan_rpm: scan,
        scan_speeds: c.count(
            "optimise.robust.scan_speeds",
            "scan speeds",
            rr.scan_speeds,
            robust_defaults::SCAN_SPEEDS,
            2,
            10_000,
        )?,
        uncertain,
        uncertain_samples: c.count(
            "optimise.robust.uncertain_samples",
            "Latin-hypercube samples",
            rr.uncertain_samples,
            robust_defaults::UNCERTAIN_SAMPLES,
            0,
            10_000,
        )?,
        starts,
        max_bad_basin,
        seed: r.seed.map_or(defaults::SEED, |s| s.max(0) as u64),
    }))
}

/// Defaults of `[optimise.robust]`.
pub mod robust_defaults {
    /// Speeds across the scan range.
    pub const SCAN_SPEEDS: usize = 16;
    /// Latin-hypercube samples of the uncertain parameters.
    pub const UNCERTAIN_SAMPLES: usize = 2;
    /// Kicks of the fresh starts.
    pub const KICKS: [f64; 1] = [-1.5];
}

impl OptimiseSpec {
    /// The study's `[optimise]` section, validated (None without one).
    pub fn from_study(study: &Study) -> Result<Option<OptimiseSpec>, StudyError> {
        let Some(r) = study.section::<RawOptimise>("optimise")? else {
            return Ok(None);
        };
        let c = Check(study);
        let per = study.rpm_per_omega().ok_or_else(|| {
            c.err("optimise", "the optimiser works on speed windows in rpm and needs physical scales; this dimensionless study has none")
        })?;
        let [a, b] = r.speed_range_rpm;
        let (min_rpm, max_rpm) = (OMEGA_MIN * per, OMEGA_MAX * per);
        if !(a.is_finite() && b.is_finite() && a >= min_rpm && a < b && b <= max_rpm) {
            return Err(c.err(
                "optimise.speed_range_rpm",
                format!("[{a}, {b}] is not an accepted speed range; accepted: {min_rpm:.1} <= min < max <= {max_rpm:.0} rpm"),
            ));
        }
        let [wmin, wmax] = r
            .window_width_rpm
            .unwrap_or([0.25 * (b - a), 0.25 * (b - a)]);
        if !(wmin.is_finite() && wmax.is_finite() && wmin > 0.0 && wmin <= wmax && wmax <= b - a) {
            return Err(c.err(
                "optimise.window_width_rpm",
                format!("[{wmin}, {wmax}] is not an accepted width range; accepted: 0 < min <= max <= {} rpm (the speed range)", b - a),
            ));
        }
        if r.variable.is_empty() {
            return Err(c.err("optimise.variable", "no design variable: add [[optimise.variable]] entries with key, min, max (e.g. key = \"backlash\")"));
        }
        let mut vars: Vec<DesignVar> = vec![];
        for (i, v) in r.variable.iter().enumerate() {
            let key = format!("optimise.variable[{i}]");
            let knob =
                Knob::resolve(&v.key, &study.case).map_err(|m| c.err(&key, m.to_string()))?;
            if knob.sets_speed() {
                return Err(c.err(&key, "the speed is optimised through speed_range_rpm and window_width_rpm, not as a variable"));
            }
            if !(v.min.is_finite() && v.max.is_finite() && v.min <= v.max) {
                return Err(c.err(
                    &key,
                    format!(
                        "`{}`: min = {} and max = {} must be finite with min <= max",
                        knob.name(),
                        v.min,
                        v.max
                    ),
                ));
            }
            if vars
                .iter()
                .any(|d| crate::sweep::spec::same_quantity(&d.knob, &knob))
            {
                return Err(c.err(&key, format!("`{}` is declared twice", knob.name())));
            }
            for x in [v.min, v.max] {
                knob.apply(&study.case, x).map_err(|e| {
                    c.err(
                        &key,
                        format!(
                            "bound {x} of `{}` is outside the accepted range: {e}",
                            knob.name()
                        ),
                    )
                })?;
            }
            let band = band_of(&c, study, &key, &knob, v)?;
            vars.push(DesignVar {
                knob,
                min: v.min,
                max: v.max,
                band,
            });
        }
        let ob = r.objective.clone().unwrap_or_default();
        let co = r.constraints.clone().unwrap_or_default();
        let d = ObjectiveSpec::default();
        let w = |key: &str, v: Option<f64>, dv: f64| {
            c.real(key, "weight", v, dv, Bounds(0.0, true, 1e6))
        };
        let objective = ObjectiveSpec {
            w_nonperiodic: w(
                "optimise.objective.nonperiodic",
                ob.nonperiodic,
                d.w_nonperiodic,
            )?,
            w_max_lle: w("optimise.objective.max_lle", ob.max_lle, d.w_max_lle)?,
            w_max_dynamic_factor: w(
                "optimise.objective.max_dynamic_factor",
                ob.max_dynamic_factor,
                d.w_max_dynamic_factor,
            )?,
            w_rms_dynamic_factor: w(
                "optimise.objective.rms_dynamic_factor",
                ob.rms_dynamic_factor,
                d.w_rms_dynamic_factor,
            )?,
            w_contact_loss: w(
                "optimise.objective.contact_loss",
                ob.contact_loss,
                d.w_contact_loss,
            )?,
            all_periodic: co.all_periodic.unwrap_or(d.all_periodic),
            max_dynamic_factor: match co.max_dynamic_factor {
                Some(v) => Some(c.range(
                    "optimise.constraints.max_dynamic_factor",
                    "dynamic factor limit",
                    v,
                    Bounds(0.0, false, 1e6),
                )?),
                None => None,
            },
            penalty: c.real(
                "optimise.constraints.penalty",
                "penalty",
                co.penalty,
                d.penalty,
                Bounds(0.0, true, 1e12),
            )?,
        };
        let min_backlash = min_backlash(&c, study, &co, &mut vars)?;
        let map_points = match r.map_points {
            Some([x, y]) => (
                c.count(
                    "optimise.map_points",
                    "map points along x",
                    Some(x),
                    0,
                    2,
                    200,
                )?,
                c.count(
                    "optimise.map_points",
                    "map points along y",
                    Some(y),
                    0,
                    2,
                    200,
                )?,
            ),
            None => defaults::MAP_POINTS,
        };
        let robust = robust_of(&c, study, &r, &co, &vars, (a, b))?;
        let (space_range, space_width) = match &robust {
            // The required window is the design's window; the stable
            // window around it is the outcome, not a search dimension.
            Some(rs) => (rs.required_rpm, {
                let w = rs.required_rpm.1 - rs.required_rpm.0;
                (w, w)
            }),
            None => ((a, b), (wmin, wmax)),
        };
        Ok(Some(OptimiseSpec {
            rating: study.case.rating.as_deref().map(|r| {
                format!(
                    "S_H ≥ {} and S_F ≥ {} by ISO 6336 with the nonlinear dynamic load ({})",
                    r.spec.s_h_min,
                    r.spec.s_f_min,
                    r.material_label()
                )
            }),
            space: DesignSpace {
                vars,
                speed_range_rpm: space_range,
                window_width_rpm: space_width,
                speeds: c.count(
                    "optimise.speeds",
                    "speeds per window",
                    r.speeds,
                    defaults::SPEEDS,
                    1,
                    1000,
                )?,
            },
            objective,
            search: SearchSettings {
                budget: c.count(
                    "optimise.budget",
                    "evaluation budget",
                    r.budget,
                    defaults::BUDGET,
                    1,
                    1_000_000,
                )?,
                seed: c.count(
                    "optimise.seed",
                    "seed",
                    r.seed,
                    defaults::SEED as usize,
                    0,
                    i64::MAX,
                )? as u64,
                particles: c.count(
                    "optimise.particles",
                    "swarm size",
                    r.particles,
                    defaults::PARTICLES,
                    2,
                    1000,
                )?,
                global_fraction: c.real(
                    "optimise.global_fraction",
                    "share of the budget for the swarm",
                    r.global_fraction,
                    defaults::GLOBAL_FRACTION,
                    Bounds(0.0, false, 1.0),
                )?,
                fill_budget: false,
            },
            window_points: c.count(
                "optimise.window_points",
                "points per variable scan",
                r.window_points,
                defaults::WINDOW_POINTS,
                2,
                1000,
            )?,
            map_points,
            verify_factor: c.count(
                "optimise.verify_factor",
                "verification grid factor",
                r.verify_factor,
                defaults::VERIFY_FACTOR,
                1,
                20,
            )?,
            speed_scan_points: c.count(
                "optimise.speed_scan_points",
                "speed-scan points",
                r.speed_scan_points,
                defaults::SPEED_SCAN_POINTS,
                2,
                100_000,
            )?,
            verify_kick: c.real(
                "optimise.verify_kick",
                "kick of the second initial state",
                r.verify_kick,
                defaults::VERIFY_KICK,
                Bounds(-1e3, true, 1e3),
            )?,
            min_backlash,
            robust,
        }))
    }
}

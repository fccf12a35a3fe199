//! # Study files: TOML in, validated parameters out
//!
//! Owns the boundary between users and the library. A study file (TOML) is
//! read into a raw table, `--set KEY=VALUE` overrides are applied by dotted
//! path, the table is deserialised into raw structs that reject unknown keys
//! and wrong types, and the raw values are validated *once* into typed
//! structs ([`Study`], [`Physical`], [`Groups`], [`SolverSettings`], ...).
//! Nothing downstream re-checks.
//!
//! Every error names the file, the dotted key (and the line where it can be
//! found) and the accepted range, in one paragraph.
//!
//! Values the seed study did not give default to MODEL.md section 4 and are
//! listed in [`Study::assumed`] so reports can flag them.
//!
//! The key reference is `docs/study-keys.md`.

use crate::analysis::SolverSettings;
use crate::classify::ClassifySettings;
use crate::model::{Groups, Physical, Scale};
use crate::optimise::search::SearchSettings;
use crate::optimise::{DesignSpace, DesignVar, ObjectiveSpec, OptimiseSpec};
use crate::sweep::{Axis, Direction, MapSpec, Param, Spacing, Start, SweepSpec};
use serde::Deserialize;
use std::f64::consts::PI;
use std::fmt;
use std::path::Path;

/// A study-file error: the file, and what is wrong in one paragraph.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyError {
    /// The study file (or `<override>` / `<inline>`).
    pub file: String,
    /// The dotted key at fault, when known.
    pub key: Option<String>,
    /// What is wrong and what is accepted.
    pub message: String,
}

impl fmt::Display for StudyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.file, self.message)
    }
}

impl std::error::Error for StudyError {}

// ---------------------------------------------------------------- raw layer

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawStudy {
    name: Option<String>,
    description: Option<String>,
    assumptions: Option<Vec<String>>,
    analysis: Option<RawAnalysis>,
    geometry: Option<RawGeometry>,
    mesh: Option<RawMesh>,
    transmission_error: Option<RawTe>,
    bearings: Option<RawBearings>,
    load: Option<RawLoad>,
    dimensionless: Option<RawDimensionless>,
    operating: Option<RawOperating>,
    solver: Option<RawSolver>,
    classify: Option<RawClassify>,
    sweep: Option<RawSweep>,
    map: Option<RawMap>,
    optimise: Option<RawOptimise>,
}

#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct RawOptimise {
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
}

#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct RawVariable {
    key: String,
    min: f64,
    max: f64,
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
}

#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    param: String,
    from: f64,
    to: f64,
    points: i64,
    spacing: Option<String>,
    direction: Option<String>,
    start: Option<String>,
}

#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct RawMap {
    x_param: String,
    x_from: f64,
    x_to: f64,
    x_points: i64,
    x_spacing: Option<String>,
    y_param: String,
    y_from: f64,
    y_to: f64,
    y_points: i64,
    y_spacing: Option<String>,
    start: Option<String>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawAnalysis {
    kind: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGeometry {
    teeth_pinion: i64,
    teeth_gear: i64,
    mesh_radius_pinion_mm: f64,
    mesh_radius_gear_mm: f64,
    normal_module_mm: f64,
    pressure_angle_deg: f64,
    helix_angle_deg: f64,
    face_width_mm: f64,
    density_kg_m3: Option<f64>,
    mass_pinion_kg: Option<f64>,
    mass_gear_kg: Option<f64>,
    inertia_pinion_kg_m2: Option<f64>,
    inertia_gear_kg_m2: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMesh {
    stiffness_n_per_m: f64,
    stiffness_cos: Option<Vec<f64>>,
    stiffness_sin: Option<Vec<f64>>,
    half_backlash_mm: Option<f64>,
    total_backlash_um: Option<f64>,
    damping_ratio: Option<f64>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawTe {
    mean_um: Option<f64>,
    amplitude_um: Option<f64>,
    phase_deg: Option<f64>,
    phase_rad: Option<f64>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawBearings {
    stiffness_n_per_m: Option<f64>,
    damping_ratio: Option<f64>,
    pinion_y_stiffness_n_per_m: Option<f64>,
    pinion_z_stiffness_n_per_m: Option<f64>,
    gear_y_stiffness_n_per_m: Option<f64>,
    gear_z_stiffness_n_per_m: Option<f64>,
    pinion_y_damping_ratio: Option<f64>,
    pinion_z_damping_ratio: Option<f64>,
    gear_y_damping_ratio: Option<f64>,
    gear_z_damping_ratio: Option<f64>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawLoad {
    pinion_torque_nm: Option<f64>,
    tangential_force_n: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDimensionless {
    cc: Option<f64>,
    cs: Option<f64>,
    pressure_angle_deg: Option<f64>,
    helix_angle_deg: Option<f64>,
    mu_1: f64,
    mu_2: f64,
    r_1y: f64,
    r_1z: f64,
    r_2y: f64,
    r_2z: f64,
    zeta_bearing: Option<f64>,
    zeta_1y: Option<f64>,
    zeta_1z: Option<f64>,
    zeta_2y: Option<f64>,
    zeta_2z: Option<f64>,
    zeta_m: f64,
    f_m: f64,
    e_0: Option<f64>,
    e_a: Option<f64>,
    phase_rad: Option<f64>,
    kappa_cos: Option<Vec<f64>>,
    kappa_sin: Option<Vec<f64>>,
    natural_frequency_rad_s: Option<f64>,
    teeth_pinion: Option<i64>,
    half_backlash_mm: Option<f64>,
    mesh_stiffness_n_per_m: Option<f64>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawOperating {
    omega: Option<f64>,
    pinion_speed_rpm: Option<f64>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawSolver {
    min_steps_per_period: Option<i64>,
    steps_per_mode: Option<i64>,
    transient_periods_min: Option<i64>,
    transient_periods_max: Option<i64>,
    settle_factor: Option<f64>,
    record_periods: Option<i64>,
    min_samples_per_period: Option<i64>,
    lyapunov: Option<bool>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawClassify {
    max_period: Option<i64>,
    poincare_tolerance: Option<f64>,
    lle_tolerance: Option<f64>,
}

// -------------------------------------------------------------- typed layer

/// A suite: several study files run into one folder with one report
/// (`analysis.kind = "suite"`, `[suite] studies = [...]`, paths relative to
/// the suite file).
#[derive(Debug, Clone, PartialEq)]
pub struct Suite {
    /// Suite name (`name`, or the file stem): the output folder.
    pub name: String,
    /// The member study files.
    pub studies: Vec<std::path::PathBuf>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSuiteFile {
    name: Option<String>,
    description: Option<String>,
    analysis: RawAnalysis,
    suite: RawSuite,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSuite {
    studies: Vec<String>,
}

impl Suite {
    /// The suite in `path`, or None when the file is an ordinary study.
    pub fn load(path: &Path) -> Result<Option<Suite>, StudyError> {
        let file = path.display().to_string();
        let source = std::fs::read_to_string(path).map_err(|e| StudyError {
            file: file.clone(),
            key: None,
            message: format!("cannot read the study file: {e}"),
        })?;
        let table = parse_table(&source, &file)?;
        let is_suite = table
            .get("analysis")
            .and_then(|a| a.get("kind"))
            .and_then(|k| k.as_str())
            .is_some_and(|k| k == "suite");
        if !is_suite {
            return Ok(None);
        }
        let raw: RawSuiteFile = serde_path_to_error::deserialize(toml::Value::Table(table))
            .map_err(|e| StudyError {
                file: file.clone(),
                key: Some(e.path().to_string()),
                message: format!(
                    "key `{}`: {}",
                    e.path(),
                    one_paragraph(&e.inner().to_string())
                ),
            })?;
        let _ = (&raw.description, &raw.analysis.kind);
        let dir = path.parent().unwrap_or(Path::new("."));
        let studies: Vec<std::path::PathBuf> =
            raw.suite.studies.iter().map(|s| dir.join(s)).collect();
        if studies.is_empty() {
            return Err(StudyError {
                file,
                key: Some("suite.studies".into()),
                message: "key `suite.studies`: the list is empty; name at least one study file"
                    .into(),
            });
        }
        for s in &studies {
            if !s.is_file() {
                return Err(StudyError {
                    file: file.clone(),
                    key: Some("suite.studies".into()),
                    message: format!("key `suite.studies`: `{}` is not a file", s.display()),
                });
            }
        }
        let name = raw.name.unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "suite".into())
        });
        Ok(Some(Suite { name, studies }))
    }
}

/// What a study asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum AnalysisKind {
    /// One operating point.
    Simulate,
    /// A one-parameter sweep (`[sweep]`).
    Sweep,
    /// A two-parameter map (`[map]`).
    Map,
    /// A design optimisation (`[optimise]`).
    Optimise,
}

/// A validated study.
#[derive(Debug, Clone)]
pub struct Study {
    /// Study name (the `name` key, or the file stem).
    pub name: String,
    /// What the study is for.
    pub description: String,
    /// The file it came from.
    pub file: String,
    /// Physical parameters (absent for a study given in dimensionless groups).
    pub physical: Option<Physical>,
    /// Dimensionless groups of the model.
    pub groups: Groups,
    /// Operating point: mesh frequency ratio Omega.
    pub omega: f64,
    /// Integration settings.
    pub solver: SolverSettings,
    /// Classification thresholds.
    pub classify: ClassifySettings,
    /// Keys that took a default (assumed, not given) value, with the value.
    pub assumed: Vec<(String, String)>,
    /// What to run.
    pub kind: AnalysisKind,
    /// The `KEY=VALUE` overrides applied on top of the file (command line,
    /// speed options), in order, so a result can be reproduced.
    pub overrides: Vec<String>,
    /// The declared sweep (`[sweep]`), validated.
    pub sweep: Option<SweepSpec>,
    /// The declared map (`[map]`), validated.
    pub map: Option<MapSpec>,
    /// The declared optimisation (`[optimise]`), validated.
    pub optimise: Option<OptimiseSpec>,
    table: toml::Table,
    raw_sweep: Option<RawSweep>,
    raw_map: Option<RawMap>,
    raw_optimise: Option<RawOptimise>,
}

struct Ctx<'a> {
    file: &'a str,
    source: Option<&'a str>,
    assumed: Vec<(String, String)>,
}

impl Ctx<'_> {
    fn err(&self, key: &str, msg: impl fmt::Display) -> StudyError {
        let line = self
            .source
            .and_then(|s| line_of(s, key))
            .map(|l| format!(" (line {l})"))
            .unwrap_or_default();
        StudyError {
            file: self.file.to_string(),
            key: Some(key.to_string()),
            message: format!("key `{key}`{line}: {msg}"),
        }
    }

    /// A finite value inside `[lo, hi]` (bounds inclusive as flagged).
    fn range(
        &self,
        key: &str,
        v: f64,
        lo: f64,
        lo_incl: bool,
        hi: f64,
        what: &str,
    ) -> Result<f64, StudyError> {
        let ok_lo = if lo_incl { v >= lo } else { v > lo };
        if v.is_finite() && ok_lo && v <= hi {
            Ok(v)
        } else {
            let op = if lo_incl { "<=" } else { "<" };
            Err(self.err(
                key,
                format!(
                    "{what} = {v} is out of range; accepted: {} {op} value <= {}",
                    num(lo),
                    num(hi)
                ),
            ))
        }
    }

    fn positive(&self, key: &str, v: f64, hi: f64, what: &str) -> Result<f64, StudyError> {
        self.range(key, v, 0.0, false, hi, what)
    }

    fn count(&self, key: &str, v: i64, lo: i64, hi: i64, what: &str) -> Result<usize, StudyError> {
        if (lo..=hi).contains(&v) {
            Ok(v as usize)
        } else {
            Err(self.err(
                key,
                format!(
                    "{what} = {v} is out of range; accepted: whole number {lo} <= value <= {hi}"
                ),
            ))
        }
    }

    fn default_f(&mut self, key: &str, v: Option<f64>, default: f64) -> f64 {
        v.unwrap_or_else(|| {
            self.assumed.push((key.to_string(), format!("{default}")));
            default
        })
    }

    fn one_of(
        &self,
        a: (&str, Option<f64>),
        b: (&str, Option<f64>),
    ) -> Result<Option<(usize, f64)>, StudyError> {
        match (a.1, b.1) {
            (Some(_), Some(_)) => {
                Err(self.err(b.0, format!("give either `{}` or `{}`, not both", a.0, b.0)))
            }
            (Some(x), None) => Ok(Some((0, x))),
            (None, Some(x)) => Ok(Some((1, x))),
            (None, None) => Ok(None),
        }
    }
}

/// Line (1-based) of a dotted key `section.leaf` in TOML source, if found.
fn line_of(source: &str, key: &str) -> Option<usize> {
    let (section, leaf) = match key.rsplit_once('.') {
        Some((s, l)) => (s, l),
        None => ("", key),
    };
    let mut current = String::new();
    for (i, line) in source.lines().enumerate() {
        let t = line.trim();
        if let Some(h) = t.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
            current = h.trim().to_string();
            continue;
        }
        if current == section {
            if let Some(rest) = t.strip_prefix(leaf) {
                if rest.trim_start().starts_with('=') {
                    return Some(i + 1);
                }
            }
        }
    }
    None
}

fn parse_table(source: &str, file: &str) -> Result<toml::Table, StudyError> {
    source.parse().map_err(|e: toml::de::Error| StudyError {
        file: file.to_string(),
        key: None,
        message: format!("not valid TOML: {}", one_paragraph(&e.to_string())),
    })
}

/// `extends = "other.toml"` (relative to the study's folder): the other
/// study's table is the base and this file's keys override it.
fn resolve_extends(
    mut table: toml::Table,
    file: &str,
    depth: usize,
) -> Result<toml::Table, StudyError> {
    let Some(ext) = table.remove("extends") else {
        return Ok(table);
    };
    let err = |m: String| StudyError {
        file: file.to_string(),
        key: Some("extends".into()),
        message: format!("key `extends`: {m}"),
    };
    let name = ext
        .as_str()
        .ok_or_else(|| err("must be the path of another study file (a string)".into()))?;
    if depth >= 8 {
        return Err(err("more than 8 levels of `extends` (a cycle?)".into()));
    }
    let base_path = Path::new(file)
        .parent()
        .unwrap_or(Path::new("."))
        .join(name);
    let base_file = base_path.display().to_string();
    let source = std::fs::read_to_string(&base_path)
        .map_err(|e| err(format!("cannot read `{base_file}`: {e}")))?;
    let mut base = resolve_extends(parse_table(&source, &base_file)?, &base_file, depth + 1)?;
    // A derived study is its own study: it is named after its own file unless
    // it says otherwise, so it never writes into the base study's results.
    base.remove("name");
    base.remove("description");
    Ok(merge(base, table, ""))
}

/// The other key of an alternative pair.
fn alternate_of(key: &str) -> Option<&'static str> {
    ALTERNATES.iter().find_map(|(a, b)| {
        if *a == key {
            Some(*b)
        } else if *b == key {
            Some(*a)
        } else {
            None
        }
    })
}

fn merge(mut base: toml::Table, over: toml::Table, prefix: &str) -> toml::Table {
    // A key given at this level replaces its alternative from the base only;
    // both alternatives in the same file stay, so validation reports them.
    let own: Vec<String> = over.keys().cloned().collect();
    for (k, v) in over {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match (base.remove(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => {
                base.insert(k, toml::Value::Table(merge(b, o, &path)));
            }
            (_, v) => {
                if let Some((_, leaf)) = alternate_of(&path).and_then(|o| o.rsplit_once('.')) {
                    if !own.iter().any(|o| o == leaf) {
                        base.remove(leaf);
                    }
                }
                base.insert(k, v);
            }
        }
    }
    base
}

/// Parses a `KEY=VALUE` override into its dotted key and TOML value.
pub fn parse_override(spec: &str) -> Result<(String, toml::Value), StudyError> {
    let bad = |m: String| StudyError {
        file: "<--set>".into(),
        key: None,
        message: m,
    };
    let (k, v) = spec.split_once('=').ok_or_else(|| {
        bad(format!(
            "override `{spec}` must have the form KEY=VALUE (e.g. mesh.damping_ratio=0.05)"
        ))
    })?;
    let (k, v) = (k.trim(), v.trim());
    if k.is_empty() || k.split('.').any(str::is_empty) {
        return Err(bad(format!(
            "override `{spec}`: the key must be a dotted path such as mesh.damping_ratio"
        )));
    }
    let value = if let Ok(i) = v.parse::<i64>() {
        toml::Value::Integer(i)
    } else if let Ok(f) = v.parse::<f64>() {
        toml::Value::Float(f)
    } else if let Ok(b) = v.parse::<bool>() {
        toml::Value::Boolean(b)
    } else {
        toml::Value::String(v.to_string())
    };
    Ok((k.to_string(), value))
}

/// Pairs of keys that give the same quantity; a study uses one of each.
const ALTERNATES: [(&str, &str); 4] = [
    ("mesh.half_backlash_mm", "mesh.total_backlash_um"),
    ("operating.omega", "operating.pinion_speed_rpm"),
    ("load.pinion_torque_nm", "load.tangential_force_n"),
    (
        "transmission_error.phase_deg",
        "transmission_error.phase_rad",
    ),
];

/// Sets `key` (dotted path) in `table` to `value`, creating tables on the way.
pub fn set_key(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), StudyError> {
    let bad = |m: String| StudyError {
        file: "<--set>".into(),
        key: Some(key.to_string()),
        message: m,
    };
    let parts: Vec<&str> = key.split('.').collect();
    let mut t = table;
    for p in &parts[..parts.len() - 1] {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry
            .as_table_mut()
            .ok_or_else(|| bad(format!("key `{key}`: `{p}` is not a table")))?;
    }
    let leaf = parts[parts.len() - 1];
    // Setting one of two alternative keys replaces the other.
    if let Some(alt) = alternate_of(key) {
        if let Some((_, alt_leaf)) = alt.rsplit_once('.') {
            t.remove(alt_leaf);
        }
    }
    // An integer given for a float key stays a float, so `x=1` works for both;
    // a whole float given for an integer key becomes an integer (sweeps).
    let value = match (t.get(leaf), value) {
        (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (Some(toml::Value::Integer(_)), toml::Value::Float(f))
            if f.fract() == 0.0 && f.abs() < 9e15 =>
        {
            toml::Value::Integer(f as i64)
        }
        (Some(toml::Value::Array(_)), _) => {
            return Err(bad(format!(
                "key `{key}` is a list; lists cannot be set with --set"
            )))
        }
        (_, v) => v,
    };
    t.insert(leaf.to_string(), value);
    Ok(())
}

impl Study {
    /// Reads and validates a study file, applying `overrides` (`KEY=VALUE`).
    pub fn load(path: &Path, overrides: &[String]) -> Result<Study, StudyError> {
        let file = path.display().to_string();
        let source = std::fs::read_to_string(path).map_err(|e| StudyError {
            file: file.clone(),
            key: None,
            message: format!("cannot read the study file: {e}"),
        })?;
        Self::from_source(&source, &file, overrides)
    }

    /// Validates study-file text (`file` names it in errors).
    pub fn from_source(
        source: &str,
        file: &str,
        overrides: &[String],
    ) -> Result<Study, StudyError> {
        let table = parse_table(source, file)?;
        let mut table = resolve_extends(table, file, 0)?;
        for o in overrides {
            let (k, v) = parse_override(o)?;
            set_key(&mut table, &k, v)?;
        }
        let stem = Path::new(file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "study".into());
        let mut study = Self::from_table(table, file, Some(source), &stem)?;
        study.overrides = overrides.to_vec();
        study.attach_specs(Some(source))?;
        Ok(study)
    }

    /// Validates the `[sweep]` / `[map]` sections (they need the rest of the
    /// study to check their ranges) and the analysis kind against them.
    fn attach_specs(&mut self, source: Option<&str>) -> Result<(), StudyError> {
        let ctx = Ctx {
            file: &self.file,
            source,
            assumed: vec![],
        };
        let word = |key: &str,
                    v: Option<&str>,
                    default: &str,
                    accepted: &[&str]|
         -> Result<String, StudyError> {
            let v = v.unwrap_or(default);
            if accepted.contains(&v) {
                Ok(v.to_string())
            } else {
                Err(ctx.err(
                    key,
                    format!("`{v}` is not accepted; accepted: {}", accepted.join(", ")),
                ))
            }
        };
        let axis = |keys: [&str; 4],
                    param: &str,
                    from: f64,
                    to: f64,
                    points: i64,
                    spacing: Option<&str>|
         -> Result<Axis, StudyError> {
            let p = Param::parse(param, self).map_err(|m| ctx.err(keys[0], m))?;
            let n = ctx.count(keys[3], points, 1, 100_000, "number of points")?;
            let sp = match word(keys[1], spacing, "lin", &["lin", "log"])?.as_str() {
                "log" => Spacing::Log,
                _ => Spacing::Lin,
            };
            Axis::new(p, from, to, n, sp, self).map_err(|m| ctx.err(keys[2], m))
        };
        let start_of = |key: &str, v: Option<&str>, default: &str| -> Result<Start, StudyError> {
            Ok(
                match word(key, v, default, &["continue", "fresh"])?.as_str() {
                    "continue" => Start::Continue,
                    _ => Start::Fresh,
                },
            )
        };
        let sweep = match &self.raw_sweep {
            Some(r) => {
                let axis = axis(
                    ["sweep.param", "sweep.spacing", "sweep.from", "sweep.points"],
                    &r.param,
                    r.from,
                    r.to,
                    r.points,
                    r.spacing.as_deref(),
                )?;
                let direction = match word(
                    "sweep.direction",
                    r.direction.as_deref(),
                    "up",
                    &["up", "down", "both"],
                )?
                .as_str()
                {
                    "down" => Direction::Down,
                    "both" => Direction::Both,
                    _ => Direction::Up,
                };
                let start = start_of("sweep.start", r.start.as_deref(), "continue")?;
                Some(SweepSpec {
                    axis,
                    direction,
                    start,
                })
            }
            None => None,
        };
        let map = match &self.raw_map {
            Some(r) => {
                let x = axis(
                    ["map.x_param", "map.x_spacing", "map.x_from", "map.x_points"],
                    &r.x_param,
                    r.x_from,
                    r.x_to,
                    r.x_points,
                    r.x_spacing.as_deref(),
                )?;
                let y = axis(
                    ["map.y_param", "map.y_spacing", "map.y_from", "map.y_points"],
                    &r.y_param,
                    r.y_from,
                    r.y_to,
                    r.y_points,
                    r.y_spacing.as_deref(),
                )?;
                let start = start_of("map.start", r.start.as_deref(), "fresh")?;
                Some(MapSpec { x, y, start })
            }
            None => None,
        };
        let optimise = match &self.raw_optimise {
            Some(r) => Some(self.optimise_spec(&ctx, r)?),
            None => None,
        };
        if self.kind == AnalysisKind::Optimise && optimise.is_none() {
            return Err(ctx.err("optimise", "analysis.kind = \"optimise\" needs an [optimise] section (speed_range_rpm and [[optimise.variable]] entries)"));
        }
        self.optimise = optimise;
        match (self.kind, &sweep, &map) {
            (AnalysisKind::Sweep, None, _) => return Err(ctx.err("sweep", "analysis.kind = \"sweep\" needs a [sweep] section (param, from, to, points)")),
            (AnalysisKind::Map, _, None) => return Err(ctx.err("map", "analysis.kind = \"map\" needs a [map] section (x_param, x_from, x_to, x_points, y_...)")),
            _ => {}
        }
        self.sweep = sweep;
        self.map = map;
        Ok(())
    }

    /// A copy of this study with more overrides applied (used by sweeps).
    pub fn with_overrides(&self, overrides: &[(String, toml::Value)]) -> Result<Study, StudyError> {
        let mut table = self.table.clone();
        for (k, v) in overrides {
            set_key(&mut table, k, v.clone())?;
        }
        let mut s = Self::from_table(table, &self.file, None, &self.name)?;
        s.name.clone_from(&self.name);
        s.sweep.clone_from(&self.sweep);
        s.map.clone_from(&self.map);
        s.optimise.clone_from(&self.optimise);
        s.overrides.clone_from(&self.overrides);
        s.overrides
            .extend(overrides.iter().map(|(k, v)| format!("{k}={v}")));
        Ok(s)
    }

    /// The raw (override-applied) table of this study.
    pub fn table(&self) -> &toml::Table {
        &self.table
    }

    fn from_table(
        table: toml::Table,
        file: &str,
        source: Option<&str>,
        stem: &str,
    ) -> Result<Study, StudyError> {
        let raw: RawStudy = serde_path_to_error::deserialize(toml::Value::Table(table.clone()))
            .map_err(|e| {
                let path = e.path().to_string();
                let inner = one_paragraph(&e.inner().to_string());
                let ctx = Ctx {
                    file,
                    source,
                    assumed: vec![],
                };
                if path == "." || path.is_empty() {
                    StudyError {
                        file: file.to_string(),
                        key: None,
                        message: inner,
                    }
                } else {
                    ctx.err(&path, inner)
                }
            })?;
        let mut ctx = Ctx {
            file,
            source,
            assumed: vec![],
        };
        let kind = match raw
            .analysis
            .as_ref()
            .and_then(|a| a.kind.as_deref())
            .unwrap_or("simulate")
        {
            "simulate" => AnalysisKind::Simulate,
            "sweep" => AnalysisKind::Sweep,
            "map" => AnalysisKind::Map,
            "optimise" | "optimize" => AnalysisKind::Optimise,
            other => {
                return Err(ctx.err(
                    "analysis.kind",
                    format!(
                        "unknown analysis kind `{other}`; accepted: simulate, sweep, map, optimise"
                    ),
                ))
            }
        };
        let (physical, groups) = match (&raw.dimensionless, &raw.geometry) {
            (Some(_), Some(_)) => {
                return Err(ctx.err(
                    "dimensionless",
                    "a study gives either physical parameters ([geometry], [mesh], ...) or [dimensionless] groups, not both",
                ))
            }
            (Some(d), None) => {
                for (sec, present) in [
                    ("mesh", raw.mesh.is_some()),
                    ("transmission_error", raw.transmission_error.is_some()),
                    ("bearings", raw.bearings.is_some()),
                    ("load", raw.load.is_some()),
                ] {
                    if present {
                        return Err(ctx.err(
                            sec,
                            format!("[{sec}] cannot be combined with [dimensionless]; give the groups there"),
                        ));
                    }
                }
                (None, dimensionless(&mut ctx, d)?)
            }
            (None, Some(g)) => {
                let p = physical(&mut ctx, &raw, g)?;
                let groups = p.groups();
                check_groups(&ctx, &groups)?;
                (Some(p), groups)
            }
            (None, None) => {
                return Err(StudyError {
                    file: file.to_string(),
                    key: Some("geometry".into()),
                    message: "the study gives no gear pair: add [geometry], [mesh], [load] (physical parameters) or [dimensionless] (groups)".into(),
                })
            }
        };
        for key in raw.assumptions.iter().flatten() {
            // The value may be given through the key's alternative (e.g. an
            // override replaced the torque by a tangential force).
            let found = lookup_value(&table, key)
                .map(|v| (key.clone(), v))
                .or_else(|| {
                    alternate_of(key)
                        .and_then(|a| lookup_value(&table, a).map(|v| (a.to_string(), v)))
                });
            let (key, v) = found.ok_or_else(|| {
                ctx.err(
                    "assumptions",
                    format!("`{key}` is listed as an assumption but the study has no such key"),
                )
            })?;
            if !ctx.assumed.iter().any(|(k, _)| *k == key) {
                ctx.assumed
                    .push((key, format!("{v} (declared assumption)")));
            }
        }
        let omega = operating(&ctx, raw.operating.as_ref(), &groups)?;
        let solver = solver(&ctx, raw.solver.as_ref())?;
        let classify = classify(&ctx, raw.classify.as_ref())?;
        Ok(Study {
            name: raw.name.clone().unwrap_or_else(|| stem.to_string()),
            description: raw.description.clone().unwrap_or_default(),
            file: file.to_string(),
            physical,
            groups,
            omega,
            solver,
            classify,
            assumed: ctx.assumed,
            kind,
            overrides: vec![],
            sweep: None,
            map: None,
            optimise: None,
            table,
            raw_sweep: raw.sweep.clone(),
            raw_map: raw.map.clone(),
            raw_optimise: raw.optimise.clone(),
        })
    }

    fn optimise_spec(&self, ctx: &Ctx<'_>, r: &RawOptimise) -> Result<OptimiseSpec, StudyError> {
        let per = self.rpm_per_omega().ok_or_else(|| {
            ctx.err("optimise", "the optimiser works on speed windows in rpm and needs physical scales; this dimensionless study has none")
        })?;
        let n = |key: &str, v: Option<i64>, d: usize, lo: i64, hi: i64, what: &str| match v {
            Some(v) => ctx.count(key, v, lo, hi, what),
            None => Ok(d),
        };
        let f = |key: &str, v: Option<f64>, d: f64, lo: f64, lo_incl: bool, hi: f64, what: &str| {
            match v {
                Some(v) => ctx.range(key, v, lo, lo_incl, hi, what),
                None => Ok(d),
            }
        };
        let [a, b] = r.speed_range_rpm;
        let max_rpm = 100.0 * per;
        let min_rpm = OMEGA_MIN * per;
        if !(a.is_finite() && b.is_finite() && a >= min_rpm && a < b && b <= max_rpm) {
            return Err(ctx.err(
                "optimise.speed_range_rpm",
                format!("[{a}, {b}] is not an accepted speed range; accepted: {min_rpm:.1} <= min < max <= {max_rpm:.0} rpm"),
            ));
        }
        let [wmin, wmax] = r
            .window_width_rpm
            .unwrap_or([0.25 * (b - a), 0.25 * (b - a)]);
        if !(wmin.is_finite() && wmax.is_finite() && wmin > 0.0 && wmin <= wmax && wmax <= b - a) {
            return Err(ctx.err(
                "optimise.window_width_rpm",
                format!("[{wmin}, {wmax}] is not an accepted width range; accepted: 0 < min <= max <= {} rpm (the speed range)", b - a),
            ));
        }
        if r.variable.is_empty() {
            return Err(ctx.err("optimise.variable", "no design variable: add [[optimise.variable]] entries with key, min, max (e.g. key = \"backlash\")"));
        }
        let mut vars = vec![];
        for (i, v) in r.variable.iter().enumerate() {
            let key = format!("optimise.variable[{i}]");
            let p = Param::parse(&v.key, self).map_err(|m| ctx.err(&key, m))?;
            let Param::Key(k) = p else {
                return Err(ctx.err(&key, "the speed is optimised through speed_range_rpm and window_width_rpm, not as a variable"));
            };
            if !(v.min.is_finite() && v.max.is_finite() && v.min <= v.max) {
                return Err(ctx.err(
                    &key,
                    format!(
                        "`{k}`: min = {} and max = {} must be finite with min <= max",
                        v.min, v.max
                    ),
                ));
            }
            if vars.iter().any(|d: &DesignVar| d.key == k) {
                return Err(ctx.err(&key, format!("`{k}` is declared twice")));
            }
            for x in [v.min, v.max] {
                Param::Key(k.clone()).apply(self, x).map_err(|e| {
                    ctx.err(
                        &key,
                        format!(
                            "bound {x} of `{k}` is outside the accepted range: {}",
                            e.message
                        ),
                    )
                })?;
            }
            vars.push(DesignVar {
                key: k,
                min: v.min,
                max: v.max,
            });
        }
        let ob = r.objective.clone().unwrap_or_default();
        let co = r.constraints.clone().unwrap_or_default();
        let d = ObjectiveSpec::default();
        let w = |key: &str, v: Option<f64>, dv: f64| f(key, v, dv, 0.0, true, 1e6, "weight");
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
                Some(v) => Some(ctx.range(
                    "optimise.constraints.max_dynamic_factor",
                    v,
                    0.0,
                    false,
                    1e6,
                    "dynamic factor limit",
                )?),
                None => None,
            },
            penalty: f(
                "optimise.constraints.penalty",
                co.penalty,
                d.penalty,
                0.0,
                true,
                1e12,
                "penalty",
            )?,
        };
        let map_points = match r.map_points {
            Some([x, y]) => (
                ctx.count("optimise.map_points", x, 2, 200, "map points along x")?,
                ctx.count("optimise.map_points", y, 2, 200, "map points along y")?,
            ),
            None => (10, 8),
        };
        Ok(OptimiseSpec {
            space: DesignSpace {
                vars,
                speed_range_rpm: (a, b),
                window_width_rpm: (wmin, wmax),
                speeds: n(
                    "optimise.speeds",
                    r.speeds,
                    12,
                    1,
                    1000,
                    "speeds per window",
                )?,
            },
            objective,
            search: SearchSettings {
                budget: n(
                    "optimise.budget",
                    r.budget,
                    300,
                    1,
                    1_000_000,
                    "evaluation budget",
                )?,
                seed: n("optimise.seed", r.seed, 1, 0, i64::MAX, "seed")? as u64,
                particles: n("optimise.particles", r.particles, 12, 2, 1000, "swarm size")?,
                global_fraction: f(
                    "optimise.global_fraction",
                    r.global_fraction,
                    0.75,
                    0.0,
                    false,
                    1.0,
                    "share of the budget for the swarm",
                )?,
            },
            window_points: n(
                "optimise.window_points",
                r.window_points,
                16,
                2,
                1000,
                "points per variable scan",
            )?,
            map_points,
            verify_factor: n(
                "optimise.verify_factor",
                r.verify_factor,
                2,
                1,
                20,
                "verification grid factor",
            )?,
            speed_scan_points: n(
                "optimise.speed_scan_points",
                r.speed_scan_points,
                60,
                2,
                100_000,
                "speed-scan points",
            )?,
            verify_kick: f(
                "optimise.verify_kick",
                r.verify_kick,
                -1.5,
                -1e3,
                true,
                1e3,
                "kick of the second initial state",
            )?,
        })
    }

    /// The numeric value of a dotted key in this study: as written, through
    /// its alternative key (half <-> total backlash, torque <-> force,
    /// deg <-> rad, Omega <-> rpm), or the assumed default.
    pub fn value_of(&self, key: &str) -> Option<f64> {
        let num = |k: &str| lookup_value(&self.table, k).and_then(|v| v.trim().parse::<f64>().ok());
        if let Some(v) = num(key) {
            return Some(v);
        }
        let r1 = self.physical.as_ref().map(|p| p.mesh_radius_m[0]);
        let converted = alternate_of(key).and_then(|alt| {
            let a = num(alt)?;
            Some(match key {
                "mesh.half_backlash_mm" => a / 2000.0,
                "mesh.total_backlash_um" => a * 2000.0,
                "load.pinion_torque_nm" => a * r1?,
                "load.tangential_force_n" => a / r1?,
                "transmission_error.phase_deg" => a.to_degrees(),
                "transmission_error.phase_rad" => a.to_radians(),
                "operating.omega" => a / self.rpm_per_omega()?,
                "operating.pinion_speed_rpm" => a * self.rpm_per_omega()?,
                _ => return None,
            })
        });
        converted.or_else(|| {
            self.assumed
                .iter()
                .find(|(k, _)| k == key)
                .and_then(|(_, v)| v.split_whitespace().next()?.parse().ok())
        })
    }

    /// Pinion rpm per unit Omega, when the study has physical scales.
    pub fn rpm_per_omega(&self) -> Option<f64> {
        self.groups.scale.as_ref().map(Scale::rpm_per_omega)
    }

    /// Replaces the operating point by a command-line `--omega` or `--rpm`
    /// (also in the study's table, so later overrides keep it).
    pub fn set_speed(&mut self, omega: Option<f64>, rpm: Option<f64>) -> Result<(), StudyError> {
        let err = |key: &str, m: String| StudyError {
            file: "<command line>".into(),
            key: Some(key.into()),
            message: format!("option `{key}`: {m}"),
        };
        let w = match (omega, rpm) {
            (Some(_), Some(_)) => {
                return Err(err(
                    "--rpm",
                    "give either --omega or --rpm, not both".into(),
                ))
            }
            (Some(w), None) => {
                if !(w.is_finite() && (OMEGA_MIN..=OMEGA_MAX).contains(&w)) {
                    return Err(err(
                        "--omega",
                        format!("Omega = {w} is out of range; accepted: {OMEGA_MIN} <= Omega <= {OMEGA_MAX}"),
                    ));
                }
                w
            }
            (None, Some(r)) => {
                let per = self.rpm_per_omega().ok_or_else(|| {
                    err(
                        "--rpm",
                        "this study is dimensionless without physical scales; give --omega".into(),
                    )
                })?;
                let w = r / per;
                if !(r.is_finite() && (OMEGA_MIN..=OMEGA_MAX).contains(&w)) {
                    return Err(err(
                        "--rpm",
                        format!(
                            "speed = {r} rpm is out of range; accepted: {:.1} <= rpm <= {:.0} (Omega {OMEGA_MIN} to {OMEGA_MAX})",
                            OMEGA_MIN * per,
                            OMEGA_MAX * per
                        ),
                    ));
                }
                w
            }
            (None, None) => return Ok(()),
        };
        self.omega = w;
        set_key(&mut self.table, "operating.omega", toml::Value::Float(w))?;
        self.overrides.push(format!("operating.omega={w}"));
        Ok(())
    }
}

/// The value at a dotted key of a study table.
pub fn lookup_key<'t>(t: &'t toml::Table, key: &str) -> Option<&'t toml::Value> {
    let (path, leaf) = key.rsplit_once('.').unwrap_or(("", key));
    let mut cur = t;
    for p in path.split('.').filter(|p| !p.is_empty()) {
        cur = cur.get(p)?.as_table()?;
    }
    cur.get(leaf)
}

/// The value at a dotted key, as TOML text.
fn lookup_value(t: &toml::Table, key: &str) -> Option<String> {
    lookup_key(t, key).map(toml::Value::to_string)
}

/// A bound as a person writes it: `1e16`, not sixteen zeros.
fn num(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-3) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn one_paragraph(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

const MAX_STIFFNESS: f64 = 1e16;

/// Smallest accepted Omega: below it a mesh period holds more than ~70,000
/// steps of the fastest mode and a point costs minutes (the seed's range
/// starts at 0.0273).
pub const OMEGA_MIN: f64 = 1e-3;
/// Largest accepted Omega.
pub const OMEGA_MAX: f64 = 100.0;

/// `(gear, direction, stiffness key, value, damping key, value)`.
type BearingEntry<'a> = (usize, usize, &'a str, Option<f64>, &'a str, Option<f64>);

fn physical(ctx: &mut Ctx<'_>, raw: &RawStudy, g: &RawGeometry) -> Result<Physical, StudyError> {
    let teeth_p = ctx.count(
        "geometry.teeth_pinion",
        g.teeth_pinion,
        1,
        10_000,
        "pinion teeth",
    )? as u32;
    let teeth_g = ctx.count("geometry.teeth_gear", g.teeth_gear, 1, 10_000, "gear teeth")? as u32;
    let r1 = ctx.positive(
        "geometry.mesh_radius_pinion_mm",
        g.mesh_radius_pinion_mm,
        1e4,
        "pinion mesh radius (mm)",
    )? * 1e-3;
    let r2 = ctx.positive(
        "geometry.mesh_radius_gear_mm",
        g.mesh_radius_gear_mm,
        1e4,
        "gear mesh radius (mm)",
    )? * 1e-3;
    let mn = ctx.positive(
        "geometry.normal_module_mm",
        g.normal_module_mm,
        100.0,
        "normal module (mm)",
    )? * 1e-3;
    let alpha = ctx.range(
        "geometry.pressure_angle_deg",
        g.pressure_angle_deg,
        0.0,
        false,
        60.0,
        "pressure angle (deg)",
    )?;
    let beta = g.helix_angle_deg;
    if !(beta.is_finite() && beta.abs() < 60.0) {
        return Err(ctx.err(
            "geometry.helix_angle_deg",
            format!("helix angle (deg) = {beta} is out of range; accepted: -60 < value < 60 (sign = hand)"),
        ));
    }
    let width = ctx.positive(
        "geometry.face_width_mm",
        g.face_width_mm,
        1e4,
        "face width (mm)",
    )? * 1e-3;
    let rho_in = ctx.default_f("geometry.density_kg_m3", g.density_kg_m3, 7850.0);
    let rho = ctx.positive("geometry.density_kg_m3", rho_in, 1e5, "density (kg/m^3)")?;
    let disc = |r: f64| Physical::disc_mass(rho, r, width);
    let mut mass = [disc(r1), disc(r2)];
    let mut inertia = [mass[0] * r1 * r1 / 2.0, mass[1] * r2 * r2 / 2.0];
    for (i, (mk, jk)) in [
        ("geometry.mass_pinion_kg", "geometry.inertia_pinion_kg_m2"),
        ("geometry.mass_gear_kg", "geometry.inertia_gear_kg_m2"),
    ]
    .iter()
    .enumerate()
    {
        let (m_raw, j_raw) = if i == 0 {
            (g.mass_pinion_kg, g.inertia_pinion_kg_m2)
        } else {
            (g.mass_gear_kg, g.inertia_gear_kg_m2)
        };
        match m_raw {
            Some(m) => mass[i] = ctx.positive(mk, m, 1e7, "mass (kg)")?,
            None => ctx
                .assumed
                .push((mk.to_string(), format!("{:.4} (solid disc)", mass[i]))),
        }
        match j_raw {
            Some(j) => inertia[i] = ctx.positive(jk, j, 1e7, "polar moment of inertia (kg m^2)")?,
            None => ctx
                .assumed
                .push((jk.to_string(), format!("{:.4} (solid disc)", inertia[i]))),
        }
    }

    let mesh = raw.mesh.as_ref().ok_or_else(|| {
        ctx.err(
            "mesh",
            "the [mesh] section is missing (stiffness_n_per_m, backlash, damping_ratio)",
        )
    })?;
    let km = ctx.positive(
        "mesh.stiffness_n_per_m",
        mesh.stiffness_n_per_m,
        MAX_STIFFNESS,
        "mean mesh stiffness (N/m)",
    )?;
    let (cos, sin) = harmonics(
        ctx,
        ("mesh.stiffness_cos", mesh.stiffness_cos.as_deref()),
        ("mesh.stiffness_sin", mesh.stiffness_sin.as_deref()),
        &[0.19, 0.066],
    )?;
    let b = match ctx.one_of(
        ("mesh.half_backlash_mm", mesh.half_backlash_mm),
        ("mesh.total_backlash_um", mesh.total_backlash_um),
    )? {
        Some((0, v)) => {
            ctx.positive("mesh.half_backlash_mm", v, 10.0, "half backlash (mm)")? * 1e-3
        }
        Some((_, v)) => {
            ctx.positive("mesh.total_backlash_um", v, 2e4, "total backlash (um)")? * 0.5e-6
        }
        None => {
            return Err(ctx.err(
                "mesh.half_backlash_mm",
                "the backlash is missing: give `half_backlash_mm` or `total_backlash_um` (> 0)",
            ))
        }
    };
    let zm_in = ctx.default_f("mesh.damping_ratio", mesh.damping_ratio, 0.03);
    let zeta_m = ctx.range(
        "mesh.damping_ratio",
        zm_in,
        0.0,
        true,
        10.0,
        "mesh damping ratio",
    )?;

    let te = raw.transmission_error.as_ref();
    let te_mean = te.and_then(|t| t.mean_um);
    let te_mean = ctx.default_f("transmission_error.mean_um", te_mean, 0.0);
    let te_mean = ctx.range(
        "transmission_error.mean_um",
        te_mean,
        -1e5,
        true,
        1e5,
        "mean transmission error (um)",
    )?;
    let te_amp = te.and_then(|t| t.amplitude_um);
    let te_amp = ctx.default_f("transmission_error.amplitude_um", te_amp, 24.0);
    let te_amp = ctx.range(
        "transmission_error.amplitude_um",
        te_amp,
        0.0,
        true,
        1e5,
        "transmission error amplitude (um)",
    )?;
    let phase = match ctx.one_of(
        ("transmission_error.phase_deg", te.and_then(|t| t.phase_deg)),
        ("transmission_error.phase_rad", te.and_then(|t| t.phase_rad)),
    )? {
        Some((0, v)) => ctx
            .range(
                "transmission_error.phase_deg",
                v,
                -3600.0,
                true,
                3600.0,
                "phase (deg)",
            )?
            .to_radians(),
        Some((_, v)) => ctx.range(
            "transmission_error.phase_rad",
            v,
            -100.0,
            true,
            100.0,
            "phase (rad)",
        )?,
        None => {
            ctx.assumed
                .push(("transmission_error.phase_deg".into(), "270".into()));
            1.5 * PI
        }
    };

    let br = raw.bearings.as_ref();
    let get = |f: fn(&RawBearings) -> Option<f64>| br.and_then(f);
    let k_all = ctx.default_f(
        "bearings.stiffness_n_per_m",
        get(|b| b.stiffness_n_per_m),
        9.1e8,
    );
    let z_all = ctx.default_f("bearings.damping_ratio", get(|b| b.damping_ratio), 0.049);
    let k_all = ctx.positive(
        "bearings.stiffness_n_per_m",
        k_all,
        MAX_STIFFNESS,
        "bearing stiffness (N/m)",
    )?;
    let z_all = ctx.range(
        "bearings.damping_ratio",
        z_all,
        0.0,
        true,
        10.0,
        "bearing damping ratio",
    )?;
    let mut ks = [[k_all; 2]; 2];
    let mut zs = [[z_all; 2]; 2];
    let each: [BearingEntry<'_>; 4] = [
        (
            0,
            0,
            "bearings.pinion_y_stiffness_n_per_m",
            get(|b| b.pinion_y_stiffness_n_per_m),
            "bearings.pinion_y_damping_ratio",
            get(|b| b.pinion_y_damping_ratio),
        ),
        (
            0,
            1,
            "bearings.pinion_z_stiffness_n_per_m",
            get(|b| b.pinion_z_stiffness_n_per_m),
            "bearings.pinion_z_damping_ratio",
            get(|b| b.pinion_z_damping_ratio),
        ),
        (
            1,
            0,
            "bearings.gear_y_stiffness_n_per_m",
            get(|b| b.gear_y_stiffness_n_per_m),
            "bearings.gear_y_damping_ratio",
            get(|b| b.gear_y_damping_ratio),
        ),
        (
            1,
            1,
            "bearings.gear_z_stiffness_n_per_m",
            get(|b| b.gear_z_stiffness_n_per_m),
            "bearings.gear_z_damping_ratio",
            get(|b| b.gear_z_damping_ratio),
        ),
    ];
    for (i, j, kk, kv, zk, zv) in each {
        if let Some(k) = kv {
            ks[i][j] = ctx.positive(kk, k, MAX_STIFFNESS, "bearing stiffness (N/m)")?;
        }
        if let Some(z) = zv {
            zs[i][j] = ctx.range(zk, z, 0.0, true, 10.0, "bearing damping ratio")?;
        }
    }

    let load = raw.load.as_ref();
    let ft = match ctx.one_of(
        (
            "load.pinion_torque_nm",
            load.and_then(|l| l.pinion_torque_nm),
        ),
        (
            "load.tangential_force_n",
            load.and_then(|l| l.tangential_force_n),
        ),
    )? {
        Some((0, t)) => ctx.positive("load.pinion_torque_nm", t, 1e9, "pinion torque (N m)")? / r1,
        Some((_, f)) => ctx.positive("load.tangential_force_n", f, 1e10, "tangential load (N)")?,
        None => {
            ctx.assumed
                .push(("load.tangential_force_n".into(), "88625".into()));
            88_625.0
        }
    };

    Ok(Physical {
        teeth: [teeth_p, teeth_g],
        mesh_radius_m: [r1, r2],
        normal_module_m: mn,
        pressure_angle_rad: alpha.to_radians(),
        helix_angle_rad: beta.to_radians(),
        face_width_m: width,
        density_kg_m3: rho,
        mass_kg: mass,
        inertia_kg_m2: inertia,
        mesh_stiffness_n_m: km,
        stiffness_cos: cos,
        stiffness_sin: sin,
        half_backlash_m: b,
        mesh_damping_ratio: zeta_m,
        te_mean_m: te_mean * 1e-6,
        te_amplitude_m: te_amp * 1e-6,
        te_phase_rad: phase,
        bearing_stiffness_n_m: ks,
        bearing_damping_ratio: zs,
        tangential_force_n: ft,
    })
}

/// The dimensionless groups of physical parameters must lie where the
/// dimensionless form accepts them (extreme but individually valid inputs,
/// e.g. a mesh stiffness of 1e-300 N/m, would otherwise give infinities).
fn check_groups(ctx: &Ctx<'_>, g: &Groups) -> Result<(), StudyError> {
    let checks: [(&str, &str, f64, f64, f64); 5] = [
        (
            "mesh.stiffness_n_per_m",
            "natural frequency w_n (rad/s)",
            g.scale.as_ref().map_or(1.0, |s| s.natural_frequency_rad_s),
            1e-6,
            1e12,
        ),
        (
            "bearings.stiffness_n_per_m",
            "bearing frequency ratio r = sqrt(k_b/m) / w_n",
            g.r.iter().copied().fold(0.0, f64::max),
            1e-6,
            1e4,
        ),
        (
            "geometry.mass_pinion_kg",
            "mass ratio mu = m_e / m",
            g.mu[0].max(g.mu[1]),
            1e-9,
            1e3,
        ),
        (
            "load.pinion_torque_nm",
            "dimensionless load F_m = F_T / (k_m b)",
            g.f_m,
            1e-12,
            1e6,
        ),
        (
            "transmission_error.amplitude_um",
            "dimensionless error amplitude e_a / b",
            g.e_a,
            0.0,
            1e6,
        ),
    ];
    for (key, what, v, lo, hi) in checks {
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(ctx.err(
                key,
                format!("the parameters give {what} = {v:e}, outside {lo:e} ... {hi:e}; check the stiffnesses, masses, load and backlash"),
            ));
        }
    }
    let r_min = g.r.iter().copied().fold(f64::INFINITY, f64::min);
    if !(r_min.is_finite() && r_min >= 1e-6) {
        return Err(ctx.err("bearings.stiffness_n_per_m", format!("the parameters give a bearing frequency ratio {r_min:e} < 1e-6; check the bearing stiffnesses and masses")));
    }
    Ok(())
}

/// Stiffness harmonics (relative to k_m), padded to equal length; the
/// stiffness must stay positive: `sum |a_n| + |b_n| < 1`.
fn harmonics(
    ctx: &mut Ctx<'_>,
    cos: (&str, Option<&[f64]>),
    sin: (&str, Option<&[f64]>),
    default_cos: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), StudyError> {
    let c: Vec<f64> = match cos.1 {
        Some(v) => v.to_vec(),
        None => {
            ctx.assumed.push((cos.0.into(), format!("{default_cos:?}")));
            default_cos.to_vec()
        }
    };
    let mut s: Vec<f64> = sin.1.map(<[f64]>::to_vec).unwrap_or_default();
    let mut c = c;
    let n = c.len().max(s.len());
    if n > 64 {
        return Err(ctx.err(cos.0, format!("{n} harmonics given; accepted: at most 64")));
    }
    c.resize(n, 0.0);
    s.resize(n, 0.0);
    for (key, list) in [(cos.0, &c), (sin.0, &s)] {
        if let Some(bad) = list.iter().find(|v| !v.is_finite()) {
            return Err(ctx.err(
                key,
                format!("harmonic amplitude {bad} is not a finite number"),
            ));
        }
    }
    let sum: f64 = c.iter().chain(&s).map(|v| v.abs()).sum();
    if sum >= 1.0 {
        return Err(ctx.err(
            cos.0,
            format!("the harmonic amplitudes (relative to the mean stiffness) sum to {sum:.4}; accepted: sum of |a_n| + |b_n| < 1, so that the mesh stiffness stays positive"),
        ));
    }
    Ok((c, s))
}

fn dimensionless(c: &mut Ctx<'_>, d: &RawDimensionless) -> Result<Groups, StudyError> {
    let (cc, cs) = match (d.cc, d.cs, d.pressure_angle_deg, d.helix_angle_deg) {
        (Some(cc), Some(cs), None, None) => (
            c.range("dimensionless.cc", cc, 0.0, false, 1.0, "tangential direction cosine cc")?,
            c.range("dimensionless.cs", cs, -1.0, true, 1.0, "axial direction cosine cs")?,
        ),
        (None, None, Some(a), Some(b)) => {
            let a = c.range("dimensionless.pressure_angle_deg", a, 0.0, false, 60.0, "pressure angle (deg)")?.to_radians();
            let b = c.range("dimensionless.helix_angle_deg", b, -60.0, false, 60.0, "helix angle (deg)")?.to_radians();
            (a.cos() * b.cos(), a.cos() * b.sin())
        }
        _ => {
            return Err(c.err(
                "dimensionless.cc",
                "give the direction cosines either as `cc` and `cs` or as `pressure_angle_deg` and `helix_angle_deg`",
            ))
        }
    };
    let mu1 = c.range(
        "dimensionless.mu_1",
        d.mu_1,
        0.0,
        true,
        1e3,
        "mass ratio mu_1 = m_e/m_1",
    )?;
    let mu2 = c.range(
        "dimensionless.mu_2",
        d.mu_2,
        0.0,
        true,
        1e3,
        "mass ratio mu_2 = m_e/m_2",
    )?;
    let r = [
        c.positive("dimensionless.r_1y", d.r_1y, 1e4, "frequency ratio r_1y")?,
        c.positive("dimensionless.r_1z", d.r_1z, 1e4, "frequency ratio r_1z")?,
        c.positive("dimensionless.r_2y", d.r_2y, 1e4, "frequency ratio r_2y")?,
        c.positive("dimensionless.r_2z", d.r_2z, 1e4, "frequency ratio r_2z")?,
    ];
    let zb_all = c.default_f("dimensionless.zeta_bearing", d.zeta_bearing, 0.049);
    let zb_all = c.range(
        "dimensionless.zeta_bearing",
        zb_all,
        0.0,
        true,
        10.0,
        "bearing damping ratio",
    )?;
    let mut zb = [zb_all; 4];
    for (i, (k, v)) in [
        ("dimensionless.zeta_1y", d.zeta_1y),
        ("dimensionless.zeta_1z", d.zeta_1z),
        ("dimensionless.zeta_2y", d.zeta_2y),
        ("dimensionless.zeta_2z", d.zeta_2z),
    ]
    .into_iter()
    .enumerate()
    {
        if let Some(z) = v {
            zb[i] = c.range(k, z, 0.0, true, 10.0, "bearing damping ratio")?;
        }
    }
    let zeta_m = c.range(
        "dimensionless.zeta_m",
        d.zeta_m,
        0.0,
        true,
        10.0,
        "mesh damping ratio",
    )?;
    let f_m = c.positive("dimensionless.f_m", d.f_m, 1e6, "dimensionless load F_m")?;
    let e_0_in = c.default_f("dimensionless.e_0", d.e_0, 0.0);
    let e_a_in = c.default_f("dimensionless.e_a", d.e_a, 0.0);
    let phase_rad_in = c.default_f("dimensionless.phase_rad", d.phase_rad, 0.0);
    let e_0 = c.range(
        "dimensionless.e_0",
        e_0_in,
        -1e6,
        true,
        1e6,
        "mean error e_0/b",
    )?;
    let e_a = c.range(
        "dimensionless.e_a",
        e_a_in,
        0.0,
        true,
        1e6,
        "error amplitude e_a/b",
    )?;
    let phase = c.range(
        "dimensionless.phase_rad",
        phase_rad_in,
        -100.0,
        true,
        100.0,
        "phase (rad)",
    )?;
    let (kc, ks) = harmonics(
        c,
        ("dimensionless.kappa_cos", d.kappa_cos.as_deref()),
        ("dimensionless.kappa_sin", d.kappa_sin.as_deref()),
        &[],
    )?;
    let scale = match (d.natural_frequency_rad_s, d.teeth_pinion) {
        (Some(wn), Some(z1)) => {
            let wn = c.positive("dimensionless.natural_frequency_rad_s", wn, 1e9, "natural frequency (rad/s)")?;
            let z1 = c.count("dimensionless.teeth_pinion", z1, 1, 10_000, "pinion teeth")? as u32;
            let b = c.positive("dimensionless.half_backlash_mm", d.half_backlash_mm.unwrap_or(f64::NAN), 10.0, "half backlash (mm), needed with natural_frequency_rad_s for physical units")? * 1e-3;
            let km = c.positive("dimensionless.mesh_stiffness_n_per_m", d.mesh_stiffness_n_per_m.unwrap_or(f64::NAN), MAX_STIFFNESS, "mesh stiffness (N/m), needed with natural_frequency_rad_s for physical units")?;
            Some(Scale {
                half_backlash_m: b,
                natural_frequency_rad_s: wn,
                mesh_stiffness_n_m: km,
                teeth_pinion: z1,
                equivalent_mass_kg: km / (wn * wn),
            })
        }
        (None, None) => None,
        _ => {
            return Err(c.err(
                "dimensionless.natural_frequency_rad_s",
                "give `natural_frequency_rad_s` and `teeth_pinion` together (with `half_backlash_mm` and `mesh_stiffness_n_per_m`) to get physical units, or none of them",
            ))
        }
    };
    Ok(Groups {
        cc,
        cs,
        mu: [mu1, mu2],
        r,
        zeta_b: zb,
        zeta_m,
        f_m,
        e_0,
        e_a,
        phase,
        kappa_cos: kc,
        kappa_sin: ks,
        scale,
    })
}

fn operating(ctx: &Ctx<'_>, op: Option<&RawOperating>, groups: &Groups) -> Result<f64, StudyError> {
    let op = op.ok_or_else(|| ctx.err("operating", "the [operating] section is missing: give `omega` (mesh frequency / natural frequency) or `pinion_speed_rpm`"))?;
    match ctx.one_of(
        ("operating.omega", op.omega),
        ("operating.pinion_speed_rpm", op.pinion_speed_rpm),
    )? {
        Some((0, w)) => ctx.range(
            "operating.omega",
            w,
            OMEGA_MIN,
            true,
            OMEGA_MAX,
            "mesh frequency ratio Omega",
        ),
        Some((_, rpm)) => {
            let rpm = ctx.positive("operating.pinion_speed_rpm", rpm, 1e7, "pinion speed (rpm)")?;
            let per = groups.scale.as_ref().map(Scale::rpm_per_omega).ok_or_else(|| {
                ctx.err("operating.pinion_speed_rpm", "a speed in rpm needs physical scales; this dimensionless study has none (give `omega`)")
            })?;
            ctx.range(
                "operating.pinion_speed_rpm",
                rpm / per,
                OMEGA_MIN,
                true,
                OMEGA_MAX,
                "resulting Omega",
            )?;
            Ok(rpm / per)
        }
        None => Err(ctx.err(
            "operating.omega",
            "no operating point: give `omega` or `pinion_speed_rpm`",
        )),
    }
}

fn solver(ctx: &Ctx<'_>, s: Option<&RawSolver>) -> Result<SolverSettings, StudyError> {
    let d = SolverSettings::default();
    let Some(s) = s else { return Ok(d) };
    let n = |key: &str, v: Option<i64>, dv: usize, lo: i64, hi: i64, what: &str| match v {
        Some(v) => ctx.count(key, v, lo, hi, what),
        None => Ok(dv),
    };
    let out = SolverSettings {
        min_steps_per_period: n(
            "solver.min_steps_per_period",
            s.min_steps_per_period,
            d.min_steps_per_period,
            8,
            1 << 22,
            "least steps per mesh period",
        )?,
        steps_per_mode: n(
            "solver.steps_per_mode",
            s.steps_per_mode,
            d.steps_per_mode,
            8,
            1 << 16,
            "least steps per period of the fastest mode",
        )?,
        transient_periods_min: n(
            "solver.transient_periods_min",
            s.transient_periods_min,
            d.transient_periods_min,
            0,
            10_000_000,
            "least transient mesh periods",
        )?,
        transient_periods_max: n(
            "solver.transient_periods_max",
            s.transient_periods_max,
            d.transient_periods_max,
            0,
            10_000_000,
            "most transient mesh periods",
        )?,
        settle_factor: match s.settle_factor {
            Some(v) => ctx.range("solver.settle_factor", v, 0.0, false, 1.0, "settle factor")?,
            None => d.settle_factor,
        },
        record_periods: n(
            "solver.record_periods",
            s.record_periods,
            d.record_periods,
            8,
            10_000_000,
            "recorded mesh periods",
        )?,
        min_samples_per_period: n(
            "solver.min_samples_per_period",
            s.min_samples_per_period,
            d.min_samples_per_period,
            4,
            1 << 16,
            "least time-history samples per mesh period",
        )?,
        lyapunov: s.lyapunov.unwrap_or(d.lyapunov),
    };
    if out.transient_periods_min > out.transient_periods_max {
        return Err(ctx.err(
            "solver.transient_periods_min",
            format!(
                "transient_periods_min = {} exceeds transient_periods_max = {}; accepted: min <= max",
                out.transient_periods_min, out.transient_periods_max
            ),
        ));
    }
    Ok(out)
}

fn classify(ctx: &Ctx<'_>, c: Option<&RawClassify>) -> Result<ClassifySettings, StudyError> {
    let d = ClassifySettings::default();
    let Some(c) = c else { return Ok(d) };
    Ok(ClassifySettings {
        max_period: match c.max_period {
            Some(v) => ctx.count("classify.max_period", v, 1, 4096, "largest period searched")?,
            None => d.max_period,
        },
        poincare_tolerance: match c.poincare_tolerance {
            Some(v) => ctx.positive("classify.poincare_tolerance", v, 1.0, "Poincaré tolerance")?,
            None => d.poincare_tolerance,
        },
        lle_tolerance: match c.lle_tolerance {
            Some(v) => ctx.positive(
                "classify.lle_tolerance",
                v,
                10.0,
                "LLE tolerance (per unit tau)",
            )?,
            None => d.lle_tolerance,
        },
    })
}

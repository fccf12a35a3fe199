//! # Automated design reports
//!
//! Owns `report.html` (one self-contained file: inline SVG figures, inline
//! CSS, no network) and `report.md` (figures as PNG files beside it) built
//! from the result folders of `simulate`, `sweep`, `map` and `optimise` runs
//! found in a directory (the directory itself and its sub-folders).
//!
//! Order: plain-language findings first, then the evidence — the gear pair
//! (assumed values flagged), the motion-regime table over speed, the
//! bifurcation diagram with the LLE, the stability maps, the design windows
//! and the recommended design, one representative motion per regime (phase
//! portrait, Poincaré map, spectrum; simulated afresh from the study file),
//! and how to reproduce the results (solver settings, tool version).
//!
//! "Heavily loaded" in the findings means a dynamic factor above the
//! optimisation's `max_dynamic_factor` when a design study is part of the
//! report, else above [`DEFAULT_LOAD_LIMIT`].

use crate::analysis::analyse_point;
use crate::output::{write_atomic, write_point};
use crate::study::Study;
use crate::sweep::{continuation_start, Param};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Dynamic factor above which findings call a periodic range heavily loaded
/// when no design study sets a limit.
pub const DEFAULT_LOAD_LIMIT: f64 = 2.0;

/// Kind of a result folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `simulate`.
    Point,
    /// `sweep`.
    Sweep,
    /// `map`.
    Map,
    /// `optimise`.
    Optimise,
}

/// One result folder.
#[derive(Debug, Clone)]
pub struct ResultSet {
    /// Kind.
    pub kind: Kind,
    /// Folder.
    pub dir: PathBuf,
    /// Folder relative to the report (`.` for the report folder itself).
    pub rel: String,
    /// `summary.json` (or `best.json` for an optimisation).
    pub summary: Value,
    /// `windows.json` of an optimisation.
    pub windows: Option<Value>,
}

/// Report errors.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Nothing to report.
    #[error("{0}: no results found (expected summary.json or best.json from simulate, sweep, map or optimise, in the folder or its sub-folders)")]
    Empty(String),
    /// A file could not be read or parsed.
    #[error("{path}: {message}")]
    File {
        /// File.
        path: String,
        /// What went wrong.
        message: String,
    },
}

fn read_json(p: &Path) -> Result<Value, ReportError> {
    let t = std::fs::read_to_string(p).map_err(|e| ReportError::File {
        path: p.display().to_string(),
        message: e.to_string(),
    })?;
    serde_json::from_str(&t).map_err(|e| ReportError::File {
        path: p.display().to_string(),
        message: format!("not valid JSON: {e}"),
    })
}

fn classify_dir(dir: &Path, rel: String) -> Result<Option<ResultSet>, ReportError> {
    let best = dir.join("best.json");
    if best.is_file() {
        let windows = dir.join("windows.json");
        return Ok(Some(ResultSet {
            kind: Kind::Optimise,
            dir: dir.to_path_buf(),
            rel,
            summary: read_json(&best)?,
            windows: windows.is_file().then(|| read_json(&windows)).transpose()?,
        }));
    }
    let sum = dir.join("summary.json");
    if !sum.is_file() {
        return Ok(None);
    }
    let v = read_json(&sum)?;
    let kind = if v.get("regime_intervals").is_some() {
        Kind::Sweep
    } else if v.get("map").is_some() {
        Kind::Map
    } else if v.get("plan").is_some() {
        Kind::Point
    } else {
        return Ok(None);
    };
    Ok(Some(ResultSet {
        kind,
        dir: dir.to_path_buf(),
        rel,
        summary: v,
        windows: None,
    }))
}

/// Result folders in `dir` and its immediate sub-folders (sorted by name).
pub fn discover(dir: &Path) -> Result<Vec<ResultSet>, ReportError> {
    let mut sets = vec![];
    if let Some(s) = classify_dir(dir, ".".into())? {
        sets.push(s);
    }
    let mut subs: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| ReportError::File {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir() && p.file_name().is_some_and(|n| n != "report_points"))
        .collect();
    subs.sort();
    for s in subs {
        let rel = s
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if let Some(r) = classify_dir(&s, rel)? {
            sets.push(r);
        }
    }
    if sets.is_empty() {
        return Err(ReportError::Empty(dir.display().to_string()));
    }
    Ok(sets)
}

// ------------------------------------------------------------ formatting

/// Thousands separators: 12141.3 -> "12,141".
pub fn thousands(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    let neg = x < 0.0;
    let digits = format!("{:.0}", x.abs());
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    if neg {
        format!("-{out}")
    } else {
        out
    }
}

/// Speed for engineers: nearest 10 rpm above 1,000 rpm, with separators.
pub fn rpm(x: f64) -> String {
    if x.abs() >= 1000.0 {
        thousands((x / 10.0).round() * 10.0)
    } else {
        thousands(x)
    }
}

fn sig(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    let dec = (digits as i32 - 1 - mag).max(0) as usize;
    format!("{x:.dec$}")
}

fn signed(x: f64, digits: usize) -> String {
    let s = sig(x, digits);
    if x > 0.0 {
        format!("+{s}")
    } else {
        s
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn f(v: &Value, k: &str) -> Option<f64> {
    v.get(k).and_then(Value::as_f64)
}

fn s<'a>(v: &'a Value, k: &str) -> &'a str {
    v.get(k).and_then(Value::as_str).unwrap_or("")
}

// --------------------------------------------------------------- content

/// A table row: cells and HTML `(attribute, value)` pairs.
pub type TableRow = (Vec<String>, Vec<(String, String)>);

/// Class and rpm of one point of a sweep direction.
type PointClass = (String, String);

/// A block of report content.
#[derive(Debug, Clone)]
pub enum Block {
    /// A paragraph (plain text).
    Para(String),
    /// A bullet list (plain text items).
    Bullets(Vec<String>),
    /// A table; each row may carry HTML data attributes.
    Table {
        /// Column titles.
        header: Vec<String>,
        /// Rows: cells and `(attribute, value)` pairs.
        rows: Vec<TableRow>,
        /// HTML class of the rows.
        row_class: String,
    },
    /// A figure: an SVG file (inlined in HTML) with its PNG twin (for Markdown).
    Figure {
        /// The SVG file.
        svg: PathBuf,
        /// Caption.
        caption: String,
    },
    /// Several figures side by side.
    Row(Vec<(PathBuf, String)>),
}

/// A report section.
#[derive(Debug, Clone)]
pub struct Section {
    /// Anchor id.
    pub id: String,
    /// Title.
    pub title: String,
    /// Content.
    pub blocks: Vec<Block>,
}

/// A built report.
#[derive(Debug, Clone)]
pub struct Report {
    /// Title.
    pub title: String,
    /// Sections in order.
    pub sections: Vec<Section>,
}

fn param_of(v: &Value) -> Option<Param> {
    match v {
        Value::String(s) if s == "omega" => Some(Param::Omega),
        Value::String(s) if s == "rpm" => Some(Param::Rpm),
        Value::Object(o) => o
            .get("key")
            .and_then(Value::as_str)
            .map(|k| Param::Key(k.into())),
        _ => None,
    }
}

fn is_speed_sweep(set: &ResultSet) -> bool {
    set.kind == Kind::Sweep
        && set.summary["sweep"]["axis"]["param"]
            .as_str()
            .is_some_and(|p| p == "omega" || p == "rpm")
}

fn nonperiodic(class: &str) -> bool {
    !class.starts_with("period-")
}

/// A merged range of the swept value with what happens in it.
struct Range {
    from: f64,
    to: f64,
    from_rpm: Option<f64>,
    to_rpm: Option<f64>,
    from_omega: f64,
    to_omega: f64,
    classes: BTreeMap<String, Vec<String>>,
    max_df: f64,
}

fn merge_ranges(intervals: &[&Value], gap: f64) -> Vec<Range> {
    let mut items: Vec<&Value> = intervals.to_vec();
    items.sort_by(|a, b| {
        let lo = |v: &Value| f(v, "from").unwrap_or(0.0).min(f(v, "to").unwrap_or(0.0));
        lo(a).total_cmp(&lo(b))
    });
    let mut out: Vec<Range> = vec![];
    for v in items {
        let (a, b) = (f(v, "from").unwrap_or(0.0), f(v, "to").unwrap_or(0.0));
        let (lo, hi) = (a.min(b), a.max(b));
        let (ra, rb) = (f(v, "from_rpm"), f(v, "to_rpm"));
        let (rlo, rhi) = match (ra, rb) {
            (Some(x), Some(y)) => (Some(x.min(y)), Some(x.max(y))),
            _ => (None, None),
        };
        let (oa, ob) = (
            f(v, "from_omega").unwrap_or(f64::NAN),
            f(v, "to_omega").unwrap_or(f64::NAN),
        );
        let (olo, ohi) = (oa.min(ob), oa.max(ob));
        let class = s(v, "class").to_string();
        let dir = s(v, "direction").to_string();
        let df = f(v, "max_dynamic_factor").unwrap_or(0.0);
        match out.last_mut() {
            Some(r) if lo <= r.to + gap => {
                if hi > r.to {
                    r.to = hi;
                    r.to_rpm = rhi;
                    r.to_omega = ohi;
                }
                r.classes.entry(class).or_default().push(dir);
                r.max_df = r.max_df.max(df);
            }
            _ => out.push(Range {
                from: lo,
                to: hi,
                from_rpm: rlo,
                to_rpm: rhi,
                from_omega: olo,
                to_omega: ohi,
                classes: BTreeMap::from([(class, vec![dir])]),
                max_df: df,
            }),
        }
    }
    out
}

fn range_text(r: &Range, unit_label: &str) -> String {
    match (r.from_rpm, r.to_rpm) {
        (Some(a), Some(b)) => format!(
            "{}–{} rpm (Omega {:.3}–{:.3})",
            rpm(a),
            rpm(b),
            r.from_omega,
            r.to_omega
        ),
        _ => format!("{}–{} {unit_label}", sig(r.from, 3), sig(r.to, 3)),
    }
}

fn class_text(classes: &BTreeMap<String, Vec<String>>) -> String {
    classes
        .iter()
        .map(|(c, dirs)| {
            let mut d: Vec<&str> = dirs
                .iter()
                .map(|x| if x == "up" { "run-up" } else { "run-down" })
                .collect();
            d.sort();
            d.dedup();
            let d = if d.len() > 1 {
                "both directions".to_string()
            } else {
                d.join("")
            };
            format!("{c} ({d})")
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn load_limit(sets: &[ResultSet]) -> f64 {
    sets.iter()
        .find(|s| s.kind == Kind::Optimise)
        .and_then(|s| f(&s.summary["settings"]["objective"], "max_dynamic_factor"))
        .unwrap_or(DEFAULT_LOAD_LIMIT)
}

fn sweep_findings(set: &ResultSet, limit: f64) -> Vec<String> {
    let sum = &set.summary;
    let label = s(sum, "parameter_label").to_string();
    let ivs: Vec<&Value> = sum["regime_intervals"]
        .as_array()
        .map(|a| a.iter().collect())
        .unwrap_or_default();
    let axis = &sum["sweep"]["axis"];
    let n = f(axis, "points").unwrap_or(2.0).max(2.0);
    let step = (f(axis, "to").unwrap_or(1.0) - f(axis, "from").unwrap_or(0.0)).abs() / (n - 1.0);
    let gap = 1.01 * step;
    let speed = is_speed_sweep(set);
    let what = if speed {
        "speed".to_string()
    } else {
        label.clone()
    };
    let mut out = vec![];
    let bad: Vec<&Value> = ivs
        .iter()
        .copied()
        .filter(|v| nonperiodic(s(v, "class")))
        .collect();
    for r in merge_ranges(&bad, gap) {
        out.push(format!(
            "Avoid {}: {}, dynamic factor up to {:.2}.",
            range_text(&r, &label),
            class_text(&r.classes),
            r.max_df
        ));
    }
    let heavy: Vec<&Value> = ivs
        .iter()
        .copied()
        .filter(|v| {
            !nonperiodic(s(v, "class")) && f(v, "max_dynamic_factor").unwrap_or(0.0) > limit
        })
        .collect();
    for r in merge_ranges(&heavy, gap) {
        out.push(format!(
            "Periodic but heavily loaded at {}: {}, dynamic factor up to {:.2} (limit {:.1}).",
            range_text(&r, &label),
            class_text(&r.classes),
            r.max_df,
            limit
        ));
    }
    let good: Vec<&Value> = ivs
        .iter()
        .copied()
        .filter(|v| {
            !nonperiodic(s(v, "class"))
                && f(v, "max_dynamic_factor").unwrap_or(f64::INFINITY) <= limit
        })
        .collect();
    for r in merge_ranges(&good, gap) {
        if r.to - r.from >= 2.0 * step {
            out.push(format!(
                "Runs smoothly over {}: {}, dynamic factor at most {:.2}.",
                range_text(&r, &label),
                class_text(&r.classes),
                r.max_df
            ));
        }
    }
    if let Some(h) = hysteresis(set, speed) {
        out.push(format!(
            "Run-up and run-down settle into different motions over {} of the {what} points: coexisting attractors, so the history of the operation matters there{}.",
            h.0, h.1
        ));
    }
    out
}

/// Points where the two directions disagree: `(count, " (e.g. ...)")`.
fn hysteresis(set: &ResultSet, speed: bool) -> Option<(usize, String)> {
    let text = std::fs::read_to_string(set.dir.join("points.csv")).ok()?;
    let mut up = BTreeMap::new();
    let mut down = BTreeMap::new();
    for line in text.lines().skip(1) {
        let c: Vec<&str> = line.split(',').collect();
        if c.len() < 7 {
            continue;
        }
        let target = if c[1] == "up" { &mut up } else { &mut down };
        target.insert(c[0].to_string(), (c[3].to_string(), c[6].to_string()));
    }
    let diff: Vec<(&String, &PointClass, &PointClass)> = up
        .iter()
        .filter_map(|(k, u)| down.get(k).filter(|d| d.1 != u.1).map(|d| (k, u, d)))
        .collect();
    if diff.is_empty() {
        return None;
    }
    let (value, u, d) = diff[diff.len() / 2];
    let at = if speed {
        u.0.parse::<f64>()
            .ok()
            .map(|r| format!("{} rpm", rpm(r)))
            .unwrap_or_default()
    } else {
        value.parse::<f64>().map(|v| sig(v, 3)).unwrap_or_default()
    };
    Some((
        diff.len(),
        format!(" (e.g. at {at}: {} on run-up, {} on run-down)", u.1, d.1),
    ))
}

fn map_findings(set: &ResultSet) -> Vec<String> {
    let counts = &set.summary["class_counts"];
    let total: f64 = counts
        .as_object()
        .map(|o| o.values().filter_map(Value::as_f64).sum())
        .unwrap_or(0.0);
    let by = |pred: &dyn Fn(&str) -> bool| -> f64 {
        counts
            .as_object()
            .map(|o| {
                o.iter()
                    .filter(|(k, _)| pred(k))
                    .filter_map(|(_, v)| v.as_f64())
                    .sum()
            })
            .unwrap_or(0.0)
    };
    let pct = |x: f64| 100.0 * x / total.max(1.0);
    vec![format!(
        "{:.0} % of the {} map cells are periodic, {:.0} % chaotic, {:.0} % quasi-periodic or unresolved (see the class map).",
        pct(by(&|k| k.starts_with("period-"))),
        total,
        pct(by(&|k| k == "chaotic")),
        pct(by(&|k| k == "quasi-periodic" || k == "unresolved" || k == "failed"))
    )]
}

fn design_findings(set: &ResultSet) -> Vec<String> {
    let b = &set.summary;
    let d = &b["design"];
    let mut parts = vec![];
    for kv in d["values"].as_array().into_iter().flatten() {
        let (k, v) = (
            kv[0].as_str().unwrap_or(""),
            kv[1].as_f64().unwrap_or(f64::NAN),
        );
        parts.push(match k {
            "mesh.half_backlash_mm" => {
                format!("half backlash {:.3} mm (total 2b = {:.0} um)", v, 2e3 * v)
            }
            "mesh.damping_ratio" => format!("mesh damping ratio {v:.3}"),
            other => format!("{other} = {}", sig(v, 4)),
        });
    }
    let m = &b["scored"]["metrics"];
    let status = s(b, "status");
    let mut out = vec![format!(
        "Recommended design: {}, operated at {}–{} rpm: {} of the window periodic, dynamic factor at most {:.2}, largest LLE {} per tau — re-verification {}.",
        parts.join(", "),
        rpm(f(d, "rpm_lo").unwrap_or(f64::NAN)),
        rpm(f(d, "rpm_hi").unwrap_or(f64::NAN)),
        format!("{:.0} %", 100.0 * (1.0 - f(m, "nonperiodic_fraction").unwrap_or(1.0))),
        f(m, "max_dynamic_factor").unwrap_or(f64::NAN),
        signed(f(m, "max_lle").unwrap_or(f64::NAN), 3),
        if status == "verified" { "passed" } else { "FAILED" }
    )];
    let nm = &b["nominal"]["metrics"];
    out.push(format!(
        "The nominal design on the same window: {:.0} % periodic, dynamic factor up to {:.2}.",
        100.0 * (1.0 - f(nm, "nonperiodic_fraction").unwrap_or(1.0)),
        f(nm, "max_dynamic_factor").unwrap_or(f64::NAN)
    ));
    if let Some(sw) = set
        .windows
        .as_ref()
        .and_then(|w| w.get("nominal_speed_window"))
        .filter(|v| !v.is_null())
    {
        let mut t = format!(
            "The nominal design's widest stable speed window on the scan is {}–{} rpm ({}).",
            rpm(f(sw, "rpm_lo").unwrap_or(f64::NAN)),
            rpm(f(sw, "rpm_hi").unwrap_or(f64::NAN)),
            if s(sw, "status") == "verified" {
                "re-verified"
            } else {
                "it FAILED re-verification"
            }
        );
        if let Some(sub) = sw["verified_subwindow"].as_array() {
            let _ = write!(
                t,
                " The part {}–{} rpm passed.",
                rpm(sub[0].as_f64().unwrap_or(f64::NAN)),
                rpm(sub[1].as_f64().unwrap_or(f64::NAN))
            );
        }
        out.push(t);
    }
    out
}

fn gear_section(sets: &[ResultSet]) -> Section {
    let p = sets
        .iter()
        .map(|s| &s.summary["parameters"])
        .find(|p| !p.is_null())
        .cloned()
        .unwrap_or(Value::Null);
    let assumed: BTreeMap<String, String> = p["assumed"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|a| Some((a[0].as_str()?.to_string(), a[1].as_str()?.to_string())))
        .collect();
    let flag = |keys: &[&str]| {
        if keys.iter().any(|k| assumed.contains_key(*k)) {
            "assumed".to_string()
        } else {
            "given".to_string()
        }
    };
    let mut rows = vec![];
    let ph = &p["physical"];
    if !ph.is_null() {
        let pair = |k: &str, i: usize| ph[k][i].as_f64().unwrap_or(f64::NAN);
        let mut row = |name: &str, value: String, keys: &[&str]| {
            rows.push((vec![name.to_string(), value, flag(keys)], vec![]));
        };
        row(
            "teeth z1 / z2",
            format!("{} / {}", ph["teeth"][0], ph["teeth"][1]),
            &[],
        );
        row(
            "mesh radius R1 / R2",
            format!(
                "{:.3} / {:.3} mm",
                1e3 * pair("mesh_radius_m", 0),
                1e3 * pair("mesh_radius_m", 1)
            ),
            &[],
        );
        row(
            "normal module",
            format!(
                "{:.2} mm",
                1e3 * f(ph, "normal_module_m").unwrap_or(f64::NAN)
            ),
            &[],
        );
        row(
            "pressure / helix angle",
            format!(
                "{:.1} / {:.1} deg",
                f(ph, "pressure_angle_rad").unwrap_or(f64::NAN).to_degrees(),
                f(ph, "helix_angle_rad").unwrap_or(f64::NAN).to_degrees()
            ),
            &[],
        );
        row(
            "face width",
            format!("{:.1} mm", 1e3 * f(ph, "face_width_m").unwrap_or(f64::NAN)),
            &[],
        );
        row(
            "density",
            format!("{:.0} kg/m³", f(ph, "density_kg_m3").unwrap_or(f64::NAN)),
            &["geometry.density_kg_m3"],
        );
        row(
            "mass m1 / m2",
            format!("{:.3} / {:.2} kg", pair("mass_kg", 0), pair("mass_kg", 1)),
            &["geometry.mass_pinion_kg", "geometry.mass_gear_kg"],
        );
        row(
            "inertia J1 / J2",
            format!(
                "{:.4} / {:.3} kg m²",
                pair("inertia_kg_m2", 0),
                pair("inertia_kg_m2", 1)
            ),
            &[
                "geometry.inertia_pinion_kg_m2",
                "geometry.inertia_gear_kg_m2",
            ],
        );
        row(
            "mean mesh stiffness k_m",
            format!(
                "{:.4e} N/m",
                f(ph, "mesh_stiffness_n_m").unwrap_or(f64::NAN)
            ),
            &[],
        );
        row(
            "stiffness harmonics a_n/k_m, b_n/k_m",
            format!("{} / {}", ph["stiffness_cos"], ph["stiffness_sin"]),
            &["mesh.stiffness_cos", "mesh.stiffness_sin"],
        );
        let b = f(ph, "half_backlash_m").unwrap_or(f64::NAN);
        row(
            "backlash b / 2b",
            format!("{:.1} / {:.1} µm", 1e6 * b, 2e6 * b),
            &[],
        );
        row(
            "mesh damping ratio ζ_m",
            format!("{:.3}", f(ph, "mesh_damping_ratio").unwrap_or(f64::NAN)),
            &["mesh.damping_ratio"],
        );
        row(
            "transmission error e0 / ea / phase",
            format!(
                "{:.1} / {:.1} µm / {:.0} deg",
                1e6 * f(ph, "te_mean_m").unwrap_or(f64::NAN),
                1e6 * f(ph, "te_amplitude_m").unwrap_or(f64::NAN),
                f(ph, "te_phase_rad").unwrap_or(f64::NAN).to_degrees()
            ),
            &[
                "transmission_error.mean_um",
                "transmission_error.amplitude_um",
                "transmission_error.phase_deg",
            ],
        );
        row(
            "bearing stiffness (pinion y, z; gear y, z)",
            format!(
                "{:.3e}, {:.3e}; {:.3e}, {:.3e} N/m",
                ph["bearing_stiffness_n_m"][0][0]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                ph["bearing_stiffness_n_m"][0][1]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                ph["bearing_stiffness_n_m"][1][0]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                ph["bearing_stiffness_n_m"][1][1]
                    .as_f64()
                    .unwrap_or(f64::NAN)
            ),
            &["bearings.stiffness_n_per_m"],
        );
        row(
            "bearing damping ratio",
            format!("{}", ph["bearing_damping_ratio"]),
            &["bearings.damping_ratio"],
        );
        let ft = f(ph, "tangential_force_n").unwrap_or(f64::NAN);
        row(
            "tangential load F_T / pinion torque",
            format!(
                "{} N / {} N m",
                thousands(ft),
                thousands(ft * pair("mesh_radius_m", 0))
            ),
            &["load.pinion_torque_nm", "load.tangential_force_n"],
        );
    }
    let g = &p["dimensionless"];
    let mut drows = vec![];
    let mut d = |name: &str, value: String| drows.push((vec![name.to_string(), value], vec![]));
    d(
        "cc, cs (direction cosines)",
        format!(
            "{}, {}",
            sig(f(g, "cc").unwrap_or(f64::NAN), 5),
            sig(f(g, "cs").unwrap_or(f64::NAN), 5)
        ),
    );
    d(
        "μ1, μ2 = m_e / m_i",
        format!(
            "{}, {}",
            sig(g["mu"][0].as_f64().unwrap_or(f64::NAN), 5),
            sig(g["mu"][1].as_f64().unwrap_or(f64::NAN), 5)
        ),
    );
    d(
        "r_1y, r_1z, r_2y, r_2z",
        g["r"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|x| sig(x.as_f64().unwrap_or(f64::NAN), 5))
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default(),
    );
    d("ζ_m", sig(f(g, "zeta_m").unwrap_or(f64::NAN), 3));
    d(
        "F_m = F_T / (k_m b)",
        sig(f(g, "f_m").unwrap_or(f64::NAN), 5),
    );
    d(
        "E_0, E_a = e / b",
        format!(
            "{}, {}",
            sig(f(g, "e_0").unwrap_or(0.0), 4),
            sig(f(g, "e_a").unwrap_or(f64::NAN), 5)
        ),
    );
    let sc = &g["scale"];
    if !sc.is_null() {
        let wn = f(sc, "natural_frequency_rad_s").unwrap_or(f64::NAN);
        let z1 = f(sc, "teeth_pinion").unwrap_or(f64::NAN);
        d(
            "natural frequency w_n",
            format!(
                "{} rad/s ({} Hz)",
                thousands(wn),
                thousands(wn / std::f64::consts::TAU)
            ),
        );
        d(
            "equivalent mass m_e",
            format!("{:.4} kg", f(sc, "equivalent_mass_kg").unwrap_or(f64::NAN)),
        );
        d(
            "pinion rpm per unit Omega",
            format!("{:.1} rpm", wn * 60.0 / (std::f64::consts::TAU * z1)),
        );
    }
    let mut blocks = vec![Block::Para(format!(
        "Study file {}. The seed's 6-DOF bending–torsion–axial lumped model (5 DOF after removing the rigid-body rotation). Values marked “assumed” were not given by the seed study and are defaults or declared assumptions.",
        p["study_file"].as_str().unwrap_or("?")
    ))];
    if !rows.is_empty() {
        blocks.push(Block::Table {
            header: vec!["physical parameter".into(), "value".into(), "source".into()],
            rows,
            row_class: "param".into(),
        });
    }
    blocks.push(Block::Table {
        header: vec!["dimensionless group".into(), "value".into()],
        rows: drows,
        row_class: "group".into(),
    });
    if !assumed.is_empty() {
        blocks.push(Block::Bullets(
            assumed
                .iter()
                .map(|(k, v)| format!("assumed: {k} = {v}"))
                .collect(),
        ));
    }
    Section {
        id: "gear-pair".into(),
        title: "The gear pair".into(),
        blocks,
    }
}

fn regime_section(sets: &[ResultSet]) -> Option<Section> {
    let sweeps: Vec<&ResultSet> = sets.iter().filter(|s| s.kind == Kind::Sweep).collect();
    if sweeps.is_empty() {
        return None;
    }
    let mut blocks = vec![];
    for set in sweeps {
        let sum = &set.summary;
        let speed = is_speed_sweep(set);
        let label = s(sum, "parameter_label");
        let mut header = vec!["direction".to_string()];
        if speed {
            header.extend(["Omega".into(), "speed (rpm)".into()]);
        } else {
            header.push(label.to_string());
        }
        header.extend([
            "class".into(),
            "points".into(),
            "LLE per tau".into(),
            "max dynamic factor".into(),
        ]);
        let rows = sum["regime_intervals"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|v| {
                let (a, b) = (
                    f(v, "from").unwrap_or(f64::NAN),
                    f(v, "to").unwrap_or(f64::NAN),
                );
                let mut cells = vec![if s(v, "direction") == "up" {
                    "run-up"
                } else {
                    "run-down"
                }
                .to_string()];
                if speed {
                    cells.push(format!(
                        "{:.3}–{:.3}",
                        f(v, "from_omega").unwrap_or(f64::NAN),
                        f(v, "to_omega").unwrap_or(f64::NAN)
                    ));
                    cells.push(format!(
                        "{}–{}",
                        rpm(f(v, "from_rpm").unwrap_or(f64::NAN)),
                        rpm(f(v, "to_rpm").unwrap_or(f64::NAN))
                    ));
                } else {
                    cells.push(format!("{}–{}", sig(a, 4), sig(b, 4)));
                }
                cells.push(s(v, "class").to_string());
                cells.push(v["points"].to_string());
                cells.push(match (f(v, "lle_min"), f(v, "lle_max")) {
                    (Some(lo), Some(hi)) => format!("{} … {}", signed(lo, 2), signed(hi, 2)),
                    _ => "–".into(),
                });
                cells.push(
                    f(v, "max_dynamic_factor")
                        .map(|d| format!("{d:.2}"))
                        .unwrap_or("–".into()),
                );
                let attrs = vec![
                    ("data-from".to_string(), format!("{a:e}")),
                    ("data-to".to_string(), format!("{b:e}")),
                    ("data-class".to_string(), s(v, "class").to_string()),
                    ("data-direction".to_string(), s(v, "direction").to_string()),
                ];
                (cells, attrs)
            })
            .collect();
        blocks.push(Block::Para(format!(
            "{} — sweep of {} ({} points per direction, {}); classes from the Poincaré points backed by the LLE.",
            set.rel,
            label,
            sum["sweep"]["axis"]["points"],
            s(&sum["sweep"], "start")
        )));
        blocks.push(Block::Table {
            header,
            rows,
            row_class: "regime".into(),
        });
        let fig = set.dir.join("bifurcation.svg");
        if fig.is_file() {
            blocks.push(Block::Figure {
                svg: fig,
                caption: format!(
                    "Bifurcation diagram of the dynamic transmission error X (Poincaré section once per mesh period) over {label}, with the largest Lyapunov exponent beneath."
                ),
            });
        }
    }
    Some(Section {
        id: "regimes".into(),
        title: "Motion regimes and bifurcation diagrams".into(),
        blocks,
    })
}

fn map_section(sets: &[ResultSet]) -> Option<Section> {
    let maps: Vec<&ResultSet> = sets.iter().filter(|s| s.kind == Kind::Map).collect();
    if maps.is_empty() {
        return None;
    }
    let mut blocks = vec![];
    for set in maps {
        let counts = &set.summary["class_counts"];
        let total: f64 = counts
            .as_object()
            .map(|o| o.values().filter_map(Value::as_f64).sum())
            .unwrap_or(0.0);
        let periodic: f64 = counts
            .as_object()
            .map(|o| {
                o.iter()
                    .filter(|(k, _)| k.starts_with("period-"))
                    .filter_map(|(_, v)| v.as_f64())
                    .sum()
            })
            .unwrap_or(0.0);
        blocks.push(Block::Para(format!(
            "{}: {:.0} % of the {} cells periodic.",
            set.rel,
            100.0 * periodic / total.max(1.0),
            total
        )));
        let figs: Vec<(PathBuf, String)> = [
            ("map_class.svg", "motion class"),
            ("map_lle.svg", "largest Lyapunov exponent"),
            ("map_dynamic_factor.svg", "dynamic factor"),
        ]
        .iter()
        .map(|(f, c)| (set.dir.join(f), c.to_string()))
        .filter(|(p, _)| p.is_file())
        .collect();
        for (svg, caption) in figs {
            blocks.push(Block::Figure {
                svg,
                caption: format!("Stability map: {caption}."),
            });
        }
    }
    Some(Section {
        id: "maps".into(),
        title: "Stability maps".into(),
        blocks,
    })
}

fn interval_rows(list: &Value, prefix: &str) -> Vec<TableRow> {
    list.as_array()
        .into_iter()
        .flatten()
        .map(|iv| {
            let tb = iv["total_backlash_um"]
                .as_array()
                .map(|a| {
                    format!(
                        " (2b = {:.0}–{:.0} µm)",
                        a[0].as_f64().unwrap_or(f64::NAN),
                        a[1].as_f64().unwrap_or(f64::NAN)
                    )
                })
                .unwrap_or_default();
            (
                vec![
                    prefix.to_string(),
                    format!(
                        "{}–{}{tb}",
                        sig(f(iv, "from").unwrap_or(f64::NAN), 3),
                        sig(f(iv, "to").unwrap_or(f64::NAN), 3)
                    ),
                    f(iv, "margin").map(|m| sig(m, 2)).unwrap_or("–".into()),
                    sig(f(iv, "resolution").unwrap_or(f64::NAN), 2),
                    s(iv, "status").to_string(),
                ],
                vec![("data-status".into(), s(iv, "status").to_string())],
            )
        })
        .collect()
}

fn design_section(sets: &[ResultSet]) -> Option<Section> {
    let set = sets.iter().find(|s| s.kind == Kind::Optimise)?;
    let b = &set.summary;
    let d = &b["design"];
    let m = &b["scored"]["metrics"];
    let mut rows = vec![];
    for kv in d["values"].as_array().into_iter().flatten() {
        let k = kv[0].as_str().unwrap_or("");
        let v = kv[1].as_f64().unwrap_or(f64::NAN);
        let shown = if k == "mesh.half_backlash_mm" {
            format!("{v:.4} mm (2b = {:.1} µm)", 2e3 * v)
        } else {
            sig(v, 4)
        };
        rows.push((vec![k.to_string(), shown], vec![]));
    }
    rows.push((
        vec![
            "speed window".into(),
            format!(
                "{}–{} rpm (Omega {:.3}–{:.3})",
                rpm(f(d, "rpm_lo").unwrap_or(f64::NAN)),
                rpm(f(d, "rpm_hi").unwrap_or(f64::NAN)),
                f(d, "omega_lo").unwrap_or(f64::NAN),
                f(d, "omega_hi").unwrap_or(f64::NAN)
            ),
        ],
        vec![],
    ));
    for (name, key, digits) in [
        ("largest LLE (per tau)", "max_lle", 3),
        ("non-periodic fraction", "nonperiodic_fraction", 2),
        ("max dynamic factor", "max_dynamic_factor", 3),
        ("RMS dynamic factor", "rms_dynamic_factor", 3),
        ("mean contact-loss fraction", "contact_loss_fraction", 2),
    ] {
        rows.push((
            vec![name.into(), sig(f(m, key).unwrap_or(f64::NAN), digits)],
            vec![],
        ));
    }
    rows.push((
        vec![
            "objective (re-simulated)".into(),
            format!(
                "{} ({})",
                sig(f(&b["scored"], "objective").unwrap_or(f64::NAN), 5),
                sig(f(b, "resimulated_objective").unwrap_or(f64::NAN), 5)
            ),
        ],
        vec![],
    ));
    rows.push((
        vec![
            "re-verification".into(),
            format!(
                "{} ({} speeds, equilibrium and kicked starts)",
                s(b, "status"),
                b["verification"]["speeds"]
            ),
        ],
        vec![],
    ));
    rows.push((
        vec![
            "evaluations".into(),
            format!(
                "{} distinct ({} from cache)",
                b["evaluations"], b["cache_hits"]
            ),
        ],
        vec![],
    ));
    let mut blocks = vec![
        Block::Para("Recommended design (best of the search), its scores over its speed window and its re-verification:".into()),
        Block::Table {
            header: vec!["quantity".into(), "value".into()],
            rows,
            row_class: "design".into(),
        },
    ];
    if let Some(w) = &set.windows {
        let mut irows = vec![];
        for v in w["variables"].as_array().into_iter().flatten() {
            irows.extend(interval_rows(
                &v["intervals"],
                &format!("{} (others at best)", s(v, "key")),
            ));
        }
        if let Some(map) = w.get("map").filter(|m| !m.is_null()) {
            for row in map["rows"].as_array().into_iter().flatten() {
                irows.extend(interval_rows(
                    &row["intervals"],
                    &format!(
                        "{} at {} = {}",
                        s(map, "x_key"),
                        s(map, "y_key"),
                        sig(f(row, "y").unwrap_or(f64::NAN), 3)
                    ),
                ));
            }
        }
        let seen: Vec<String> = w["evaluated"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|e| {
                Some(format!(
                    "{}: {}–{} over {} stable evaluated designs",
                    s(e, "key"),
                    sig(f(e, "min")?, 3),
                    sig(f(e, "max")?, 3),
                    e["stable_designs"]
                ))
            })
            .collect();
        if !seen.is_empty() {
            blocks.push(Block::Para(format!(
                "What the search itself saw (each design on its own speed window, not re-verified): {}.",
                seen.join("; ")
            )));
        }
        blocks.push(Block::Para("Stable design windows: ranges over which the whole speed window stays periodic within the load limit; margin = distance of the best design to the nearer end; each window re-verified at both ends and the middle on a finer speed grid and from a kicked start.".into()));
        blocks.push(Block::Table {
            header: vec![
                "variable".into(),
                "stable range".into(),
                "margin".into(),
                "grid resolution".into(),
                "status".into(),
            ],
            rows: irows,
            row_class: "window".into(),
        });
    }
    for (file, caption) in [
        (
            "designs_map.svg",
            "Evaluated designs over the coarse stability map at the best speed window.",
        ),
        (
            "convergence.svg",
            "Objective of every evaluated design and the best so far.",
        ),
    ] {
        let p = set.dir.join(file);
        if p.is_file() {
            blocks.push(Block::Figure {
                svg: p,
                caption: caption.into(),
            });
        }
    }
    Some(Section {
        id: "design".into(),
        title: "Design windows and recommended design".into(),
        blocks,
    })
}

/// Representative points: `(label, value in the swept unit, direction)`.
fn representatives(set: &ResultSet) -> Vec<(String, f64, String)> {
    let Ok(text) = std::fs::read_to_string(set.dir.join("points.csv")) else {
        return vec![];
    };
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .filter(|r: &Vec<String>| r.len() >= 7)
        .collect();
    let mut best: BTreeMap<String, (usize, f64, String)> = BTreeMap::new();
    let mut i = 0;
    while i < rows.len() {
        let mut j = i;
        while j + 1 < rows.len() && rows[j + 1][6] == rows[i][6] && rows[j + 1][1] == rows[i][1] {
            j += 1;
        }
        let class = rows[i][6].clone();
        let len = j - i + 1;
        let mid = rows[(i + j) / 2][0].parse::<f64>().unwrap_or(f64::NAN);
        if class != "failed" && best.get(&class).is_none_or(|b| len > b.0) {
            best.insert(class.clone(), (len, mid, rows[i][1].clone()));
        }
        i = j + 1;
    }
    let mut v: Vec<(String, f64, String, usize)> = best
        .into_iter()
        .map(|(c, (n, x, d))| (c, x, d, n))
        .collect();
    v.sort_by_key(|x| std::cmp::Reverse(x.3));
    v.truncate(8);
    v.into_iter().map(|(c, x, d, _)| (c, x, d)).collect()
}

/// The values of one direction of a sweep, in run order, up to `value`.
fn path_to(set: &ResultSet, direction: &str, value: f64) -> Vec<f64> {
    let Ok(text) = std::fs::read_to_string(set.dir.join("points.csv")) else {
        return vec![];
    };
    let mut out = vec![];
    for line in text.lines().skip(1) {
        let c: Vec<&str> = line.split(',').collect();
        if c.len() > 1 && c[1] == direction {
            if let Ok(v) = c[0].parse::<f64>() {
                out.push(v);
                if (v - value).abs() <= 1e-12 * value.abs().max(1.0) {
                    break;
                }
            }
        }
    }
    out
}

fn representative_section(out_dir: &Path, sets: &[ResultSet]) -> Option<Section> {
    let set = sets
        .iter()
        .find(|s| is_speed_sweep(s))
        .or_else(|| sets.iter().find(|s| s.kind == Kind::Sweep))?;
    let file = set.summary["parameters"]["study_file"]
        .as_str()?
        .to_string();
    let param = param_of(&set.summary["sweep"]["axis"]["param"])?;
    let mut blocks = vec![];
    let overrides: Vec<String> = set.summary["parameters"]["overrides"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|v| v.as_str().map(str::to_string))
        .collect();
    let study = match Study::load(Path::new(&file), &overrides) {
        Ok(s) => s,
        Err(e) => {
            return Some(Section {
                id: "motions".into(),
                title: "Representative motions".into(),
                blocks: vec![Block::Para(format!("The study file could not be re-loaded, so no representative motions are shown: {e}"))],
            })
        }
    };
    for (class, value, direction) in representatives(set) {
        let Ok(st) = param.apply(&study, value) else {
            continue;
        };
        // Continuation sweeps may sit on a coexisting attractor: try the
        // equilibrium first, then a start with the mesh kicked open.
        let mut found = None;
        for kick in [0.0, -1.5, 1.5] {
            let sys = crate::model::GearSystem::new(&st.groups, st.omega);
            let mut x0 = sys.static_equilibrium();
            x0[5] += kick;
            if let Ok(r) = analyse_point(&st.groups, st.omega, Some(x0), &st.solver, &st.classify) {
                let matched = r.class.to_string() == class;
                if matched || found.is_none() {
                    found = Some((r, kick));
                }
                if matched {
                    break;
                }
            }
        }
        // Still another attractor: replay the sweep's own path up to the point.
        let matched = found
            .as_ref()
            .is_some_and(|(r, _)| r.class.to_string() == class);
        if !matched && s(&set.summary["sweep"], "start") == "continue" {
            let path = path_to(set, &direction, value);
            if let Some(x0) = continuation_start(&study, &param, &path) {
                if let Ok(r) =
                    analyse_point(&st.groups, st.omega, Some(x0), &st.solver, &st.classify)
                {
                    if r.class.to_string() == class || found.is_none() {
                        found = Some((r, f64::NAN));
                    }
                }
            }
        }
        let Some((r, kick)) = found else { continue };
        let slug = format!(
            "{}-{}",
            class.replace(' ', "-"),
            thousands(value * 1e4).replace(',', "")
        );
        let dir = out_dir.join("report_points").join(&slug);
        if write_point(&dir, &st, &r).is_err() {
            continue;
        }
        let speed = r
            .rpm
            .map(|x| format!("{} rpm, ", rpm(x)))
            .unwrap_or_default();
        let note = if r.class.to_string() == class {
            String::new()
        } else {
            format!(" The sweep found {class} here on its run-{direction} path; simulated again the pair settles into {} (coexisting attractors).", r.class)
        };
        let start = if kick.is_nan() {
            format!("the sweep's run-{direction} path replayed up to this point")
        } else if kick == 0.0 {
            "static equilibrium".to_string()
        } else {
            format!("equilibrium with X' + {kick}")
        };
        blocks.push(Block::Para(format!(
            "{class}: {speed}Omega = {:.4}, LLE {} per tau, dynamic factor {:.2}, {} (from {start}).{note}",
            r.omega,
            r.lle.as_ref().map(|l| signed(l.per_time, 3)).unwrap_or("–".into()),
            r.load.dynamic_factor,
            r.load.impact_regime
        )));
        blocks.push(Block::Row(vec![
            (
                dir.join("phase_portrait.svg"),
                format!("{class}: phase portrait"),
            ),
            (dir.join("poincare.svg"), format!("{class}: Poincaré map")),
            (dir.join("spectrum.svg"), format!("{class}: spectrum of X")),
        ]));
    }
    Some(Section {
        id: "motions".into(),
        title: "Representative motions".into(),
        blocks,
    })
}

fn reproduce_section(sets: &[ResultSet]) -> Section {
    let p = &sets[0].summary["parameters"];
    let sv = &p["solver"];
    let cl = &p["classify"];
    let mut rows = vec![];
    for (k, v) in sv.as_object().into_iter().flatten() {
        rows.push((vec![format!("solver.{k}"), v.to_string()], vec![]));
    }
    for (k, v) in cl.as_object().into_iter().flatten() {
        rows.push((vec![format!("classify.{k}"), v.to_string()], vec![]));
    }
    let mut cmds: Vec<String> = sets
        .iter()
        .filter_map(|s| {
            let p = &s.summary["parameters"];
            let sets: String = p["overrides"]
                .as_array()
                .into_iter()
                .flatten()
                .filter_map(|o| o.as_str().map(|o| format!(" --set {o}")))
                .collect();
            p["study_file"]
                .as_str()
                .map(|f| format!("gearchaos run {f}{sets}   # -> {}", s.rel))
        })
        .collect();
    cmds.dedup();
    Section {
        id: "reproduce".into(),
        title: "Reproducing these results".into(),
        blocks: vec![
            Block::Para(format!(
                "gearchaos {} — results are deterministic (same input, same output, any thread count). Integration: RK4 with steps ending on every backlash switch; the grid and the transient of each point follow from the settings below (transient long enough in tau for the slowest mode to decay by settle_factor).",
                p["gearchaos_version"].as_str().unwrap_or("?")
            )),
            Block::Table {
                header: vec!["setting".into(), "value".into()],
                rows,
                row_class: "setting".into(),
            },
            Block::Bullets(cmds),
        ],
    }
}

/// Builds the report of the result sets in `dir`; representative points are
/// simulated into `dir/report_points/`.
pub fn build(dir: &Path, sets: &[ResultSet]) -> Report {
    let limit = load_limit(sets);
    let mut findings = vec![];
    let order = |s: &ResultSet| match s.kind {
        Kind::Optimise => 0,
        Kind::Sweep if is_speed_sweep(s) => 1,
        Kind::Sweep => 2,
        Kind::Point => 3,
        Kind::Map => 4,
    };
    let mut ordered: Vec<&ResultSet> = sets.iter().collect();
    ordered.sort_by_key(|s| order(s));
    for set in ordered {
        let name = s(&set.summary, "study").to_string();
        let (title, items) = match set.kind {
            Kind::Optimise => (format!("Recommendation ({name}):"), design_findings(set)),
            Kind::Sweep => {
                let sum = &set.summary;
                let title = if is_speed_sweep(set) {
                    format!("Over speed ({name}, run-up and run-down):")
                } else {
                    let at = match (f(sum, "base_rpm"), f(sum, "base_omega")) {
                        (Some(r), Some(w)) => format!(" at {} rpm (Omega {w:.3})", rpm(r)),
                        (None, Some(w)) => format!(" at Omega {w:.3}"),
                        _ => String::new(),
                    };
                    format!("Over {}{at} ({name}):", s(sum, "parameter_label"))
                };
                (title, sweep_findings(set, limit))
            }
            Kind::Point => (
                format!("Operating point ({name}):"),
                vec![format!(
                    "At Omega = {:.3}{}: {}, dynamic factor {:.2}, {}.",
                    f(&set.summary, "omega").unwrap_or(f64::NAN),
                    f(&set.summary, "rpm")
                        .map(|r| format!(" ({} rpm)", rpm(r)))
                        .unwrap_or_default(),
                    s(&set.summary, "class"),
                    f(&set.summary, "dynamic_factor").unwrap_or(f64::NAN),
                    s(&set.summary, "impact_regime")
                )],
            ),
            Kind::Map => (format!("Stability map ({name}):"), map_findings(set)),
        };
        if !items.is_empty() {
            findings.push(Block::Para(title));
            findings.push(Block::Bullets(items));
        }
    }
    let study_names: Vec<String> = sets
        .iter()
        .filter_map(|s| {
            s.summary
                .get("study")
                .and_then(Value::as_str)
                .map(str::to_string)
        })
        .collect();
    let mut sections = vec![Section {
        id: "findings".into(),
        title: "Findings".into(),
        blocks: findings,
    }];
    sections.push(gear_section(sets));
    sections.extend(regime_section(sets));
    sections.extend(map_section(sets));
    sections.extend(design_section(sets));
    sections.extend(representative_section(dir, sets));
    sections.push(reproduce_section(sets));
    let folder = dir
        .canonicalize()
        .ok()
        .and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "results".into());
    sections[0].blocks.insert(
        0,
        Block::Para(format!(
            "Is this gear pair dynamically safe, and where? Studies in this report: {}. Findings first, the evidence in the sections below.",
            study_names.join(", ")
        )),
    );
    Report {
        title: format!("Dynamic design report — {folder}"),
        sections,
    }
}

// ------------------------------------------------------------- rendering

const CSS: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,'DejaVu Sans',sans-serif;max-width:1180px;margin:2em auto;padding:0 1.2em;color:#1d2330;line-height:1.45}
h1{font-size:1.7em;border-bottom:3px solid #0072b2;padding-bottom:.3em}h2{margin-top:2em;color:#0b3d66;border-bottom:1px solid #d6dde8;padding-bottom:.2em}
nav a{margin-right:1em;color:#0072b2;text-decoration:none}table{border-collapse:collapse;margin:1em 0;font-size:.92em;width:100%}
th,td{border:1px solid #d6dde8;padding:.35em .6em;text-align:left;vertical-align:top}th{background:#eef3f9}tr:nth-child(even) td{background:#f8fafc}
td.num{text-align:right;font-variant-numeric:tabular-nums}figure{margin:1.2em 0}figure svg{width:100%;height:auto;border:1px solid #e3e8ef}
figcaption{font-size:.9em;color:#4a5568;margin-top:.3em}.row{display:grid;grid-template-columns:repeat(3,1fr);gap:.8em}
.findings li{margin:.45em 0}.findings{background:#f3f8fd;border-left:4px solid #0072b2;padding:.6em 1.2em .6em 2em}
.badge{display:inline-block;padding:0 .45em;border-radius:.6em;color:#fff;font-size:.85em}.b-period{background:#0072b2}.b-chaotic{background:#d52828}
.b-quasi-periodic{background:#e69f00}.b-unresolved,.b-failed{background:#777}.b-assumed{background:#cc79a7}.b-given{background:#009e73}.b-verified{background:#009e73}";

fn svg_inline(path: &Path) -> String {
    match std::fs::read_to_string(path) {
        Ok(t) => {
            let t = t.trim_start();
            let t = if t.starts_with("<?xml") {
                t.split_once("?>").map_or(t, |x| x.1)
            } else {
                t
            };
            // The namespace URI is not needed inline; dropping it keeps the
            // file free of any URL.
            t.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1)
        }
        Err(e) => format!(
            "<p>figure {} missing: {}</p>",
            esc(&path.display().to_string()),
            esc(&e.to_string())
        ),
    }
}

fn badge(cell: &str) -> String {
    let c = cell.trim();
    let cls = if c.starts_with("period-") {
        Some("b-period")
    } else {
        match c {
            "chaotic" => Some("b-chaotic"),
            "quasi-periodic" => Some("b-quasi-periodic"),
            "unresolved" => Some("b-unresolved"),
            "failed" => Some("b-failed"),
            "assumed" => Some("b-assumed"),
            "given" => Some("b-given"),
            "verified" => Some("b-verified"),
            _ => None,
        }
    };
    match cls {
        Some(k) => format!("<span class=\"badge {k}\">{}</span>", esc(c)),
        None => esc(c),
    }
}

/// The self-contained HTML.
pub fn render_html(r: &Report) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width,initial-scale=1\"><title>{}</title><style>{CSS}</style></head><body>\n<h1>{}</h1>\n<nav>",
        esc(&r.title),
        esc(&r.title)
    );
    for s in &r.sections {
        let _ = write!(h, "<a href=\"#{}\">{}</a>", s.id, esc(&s.title));
    }
    h.push_str("</nav>\n");
    for s in &r.sections {
        let _ = writeln!(h, "<section id=\"{}\"><h2>{}</h2>", s.id, esc(&s.title));
        for b in &s.blocks {
            match b {
                Block::Para(t) => {
                    let _ = writeln!(h, "<p>{}</p>", esc(t));
                }
                Block::Bullets(items) => {
                    let cls = if s.id == "findings" {
                        " class=\"findings\""
                    } else {
                        ""
                    };
                    let _ = write!(h, "<ul{cls}>");
                    for i in items {
                        let _ = write!(h, "<li>{}</li>", esc(i));
                    }
                    h.push_str("</ul>\n");
                }
                Block::Table {
                    header,
                    rows,
                    row_class,
                } => {
                    h.push_str("<table><thead><tr>");
                    for c in header {
                        let _ = write!(h, "<th>{}</th>", esc(c));
                    }
                    h.push_str("</tr></thead><tbody>\n");
                    for (cells, attrs) in rows {
                        let _ = write!(h, "<tr class=\"{row_class}\"");
                        for (k, v) in attrs {
                            let _ = write!(h, " {k}=\"{}\"", esc(v));
                        }
                        h.push('>');
                        for c in cells {
                            let _ = write!(h, "<td>{}</td>", badge(c));
                        }
                        h.push_str("</tr>\n");
                    }
                    h.push_str("</tbody></table>\n");
                }
                Block::Figure { svg, caption } => {
                    let _ = writeln!(
                        h,
                        "<figure>{}<figcaption>{}</figcaption></figure>",
                        svg_inline(svg),
                        esc(caption)
                    );
                }
                Block::Row(figs) => {
                    h.push_str("<div class=\"row\">");
                    for (svg, caption) in figs {
                        let _ = write!(
                            h,
                            "<figure>{}<figcaption>{}</figcaption></figure>",
                            svg_inline(svg),
                            esc(caption)
                        );
                    }
                    h.push_str("</div>\n");
                }
            }
        }
        h.push_str("</section>\n");
    }
    h.push_str("</body></html>\n");
    h
}

fn rel_png(base: &Path, svg: &Path) -> String {
    let png = svg.with_extension("png");
    png.strip_prefix(base).unwrap_or(&png).display().to_string()
}

/// The Markdown form (figures referenced as PNG files relative to `base`).
pub fn render_md(r: &Report, base: &Path) -> String {
    let mut m = format!("# {}\n\n", r.title);
    for s in &r.sections {
        let _ = writeln!(m, "## {}\n", s.title);
        for b in &s.blocks {
            match b {
                Block::Para(t) => {
                    let _ = writeln!(m, "{t}\n");
                }
                Block::Bullets(items) => {
                    for i in items {
                        let _ = writeln!(m, "* {i}");
                    }
                    m.push('\n');
                }
                Block::Table { header, rows, .. } => {
                    let _ = writeln!(m, "| {} |", header.join(" | "));
                    let _ = writeln!(m, "|{}", "---|".repeat(header.len()));
                    for (cells, _) in rows {
                        let _ = writeln!(
                            m,
                            "| {} |",
                            cells
                                .iter()
                                .map(|c| c.replace('|', "\\|"))
                                .collect::<Vec<_>>()
                                .join(" | ")
                        );
                    }
                    m.push('\n');
                }
                Block::Figure { svg, caption } => {
                    let _ = writeln!(m, "![{caption}]({})\n\n*{caption}*\n", rel_png(base, svg));
                }
                Block::Row(figs) => {
                    for (svg, caption) in figs {
                        let _ = write!(m, "![{caption}]({}) ", rel_png(base, svg));
                    }
                    m.push_str("\n\n");
                }
            }
        }
    }
    m
}

/// Builds and writes `report.html` and `report.md` into `dir`.
pub fn write_report(dir: &Path) -> Result<Report, ReportError> {
    let sets = discover(dir)?;
    let report = build(dir, &sets);
    let io = |p: PathBuf| {
        move |e: std::io::Error| ReportError::File {
            path: p.display().to_string(),
            message: e.to_string(),
        }
    };
    let html = dir.join("report.html");
    write_atomic(&html, render_html(&report).as_bytes()).map_err(io(html.clone()))?;
    let md = dir.join("report.md");
    write_atomic(&md, render_md(&report, dir).as_bytes()).map_err(io(md.clone()))?;
    Ok(report)
}

//! # What a result folder holds, typed
//!
//! Owns [`Content`], the interface every result set of the report offers
//! (its study, its parameters, its load limit when it is a design study),
//! and the typed contents of the kinds whose files the report reads, each
//! with the reader that recognises its folder by its marker file. Every
//! file is read through the results schema ([`crate::results`]): a folder
//! whose files are missing, truncated or of another version is an error
//! naming the file.

use crate::optimise::Windows;
use crate::results::continuation::ContinuationReport;
use crate::results::optimise::BestReport;
use crate::results::point::PointSummary;
use crate::results::robust::{CertifyReport, RobustReport};
use crate::results::runup::RunupReport;
use crate::results::sweep::{HandoverRow, MapCell, MapSummary, PointRow, SweepSummary};
use crate::results::{read_csv, read_json, ParameterRecord, ReadError};
use std::any::Any;
use std::path::Path;

/// A result set's content, as the report's sections and findings use it.
pub trait Content: Any + Send + Sync {
    /// The study name.
    fn study(&self) -> &str;
    /// The parameters the results were computed with.
    fn parameters(&self) -> &ParameterRecord;
    /// The dynamic factor a design study holds its designs to, if it is
    /// one (the findings call periodic motion above it heavily loaded).
    fn load_limit(&self) -> Option<f64> {
        None
    }
    /// Itself, for typed access ([`super::ResultSet::get`]).
    fn as_any(&self) -> &dyn Any;
}

/// The `Content` methods of a type whose record has `study` and
/// `parameters` fields.
macro_rules! content_of {
    ($t:ty, $f:tt) => {
        impl Content for $t {
            fn study(&self) -> &str {
                &self.$f.study
            }
            fn parameters(&self) -> &ParameterRecord {
                &self.$f.parameters
            }
            fn as_any(&self) -> &dyn Any {
                self
            }
        }
    };
}

/// The value of `file` in `dir` when it is a file (the folder's marker).
fn marker(dir: &Path, file: &str) -> Option<std::path::PathBuf> {
    let p = dir.join(file);
    p.is_file().then_some(p)
}

/// The `summary.json` of `dir` when it has the key `key` (sweeps, maps and
/// points share the file name; the key tells them apart).
fn summary_with(dir: &Path, key: &str) -> Result<Option<std::path::PathBuf>, ReadError> {
    let Some(sum) = marker(dir, "summary.json") else {
        return Ok(None);
    };
    let probe: serde_json::Value = read_json(&sum)?;
    Ok(probe.get(key).is_some().then_some(sum))
}

/// `summary.json` of one operating point.
#[derive(Debug, Clone)]
pub struct PointResults(pub PointSummary);
content_of!(PointResults, 0);

impl PointResults {
    /// Reads a `simulate` folder.
    pub fn read(dir: &Path) -> Result<Option<Box<dyn Content>>, ReadError> {
        Ok(match summary_with(dir, "plan")? {
            Some(sum) => Some(Box::new(PointResults(checked_point(
                &sum,
                read_json(&sum)?,
            )?))),
            None => None,
        })
    }
}

/// `summary.json` and `points.csv` of a sweep.
#[derive(Debug, Clone)]
pub struct SweepResults {
    /// The summary.
    pub summary: SweepSummary,
    /// Every point, in run order per direction.
    pub points: Vec<PointRow>,
    /// The state each point handed to the next (`handover.csv`, continued
    /// sweeps; None for a fresh sweep or a folder written before it).
    pub handover: Option<Vec<HandoverRow>>,
}
content_of!(SweepResults, summary);

impl SweepResults {
    /// Reads a `sweep` folder.
    pub fn read(dir: &Path) -> Result<Option<Box<dyn Content>>, ReadError> {
        Ok(match summary_with(dir, "regime_intervals")? {
            Some(sum) => {
                let points: Vec<PointRow> = read_csv(&dir.join("points.csv"))?;
                let handover = match marker(dir, "handover.csv") {
                    Some(p) => Some(checked_handover(&p, read_csv(&p)?, &points)?),
                    None => None,
                };
                Some(Box::new(SweepResults {
                    summary: read_json(&sum)?,
                    points,
                    handover,
                }))
            }
            None => None,
        })
    }
}

/// Largest magnitude of a handed-over state component: the models'
/// divergence bound in units of b (in m, any real state is far smaller).
const MAX_HANDOVER_STATE: f64 = 1e6;

/// A simulate `summary.json` checked as strictly as the sweep's points.
fn checked_point(path: &Path, s: PointSummary) -> Result<PointSummary, ReadError> {
    let d = s.dynamic_factor;
    if !crate::results::dynamic_factor_ok(d) {
        return Err(ReadError {
            path: path.display().to_string(),
            line: None,
            message: format!(
                "dynamic_factor = {}: accepted a finite ratio 0 <= value <= {} (a damaged or edited file)",
                crate::study::error::num(d),
                crate::study::error::num(crate::results::MAX_DYNAMIC_FACTOR)
            ),
        });
    }
    Ok(s)
}

/// `handover.csv` checked against the sweep's own points: every row a
/// point of points.csv in a direction the sweep ran, every state finite
/// and bounded, a row for every point that ran. A file that fails is
/// refused: the report would replay motions from it and claim coexisting
/// attractors.
fn checked_handover(
    path: &Path,
    rows: Vec<HandoverRow>,
    points: &[PointRow],
) -> Result<Vec<HandoverRow>, ReadError> {
    let bad = |line: Option<usize>, message: String| ReadError {
        path: path.display().to_string(),
        line,
        message,
    };
    if rows.is_empty() && !points.is_empty() {
        return Err(bad(
            Some(1),
            format!(
                "no rows, while points.csv has {} points: accepted a row per point of the sweep (a damaged or edited file)",
                points.len()
            ),
        ));
    }
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-300);
    for (i, r) in rows.iter().enumerate() {
        let line = Some(i + 2);
        if let Some(x) = r
            .state
            .iter()
            .find(|x| !(x.is_finite() && x.abs() <= MAX_HANDOVER_STATE))
        {
            return Err(bad(
                line,
                format!(
                    "state component {}: accepted finite values of magnitude <= {} (a damaged or edited file)",
                    crate::study::error::num(*x),
                    crate::study::error::num(MAX_HANDOVER_STATE)
                ),
            ));
        }
        let of_sweep = points
            .iter()
            .any(|p| p.direction == r.direction && same(r.value, p.value));
        if !of_sweep {
            return Err(bad(
                line,
                format!(
                    "value {} in direction {} is no point of the sweep in points.csv: accepted the sweep's own points and directions (a damaged or edited file)",
                    crate::study::error::num(r.value),
                    r.direction.name()
                ),
            ));
        }
    }
    Ok(rows)
}

/// `summary.json` and `map.csv` of a map.
#[derive(Debug, Clone)]
pub struct MapResults {
    /// The summary.
    pub summary: MapSummary,
    /// Every cell.
    pub cells: Vec<MapCell>,
}
content_of!(MapResults, summary);

impl MapResults {
    /// Reads a (2-D) `map` folder.
    pub fn read(dir: &Path) -> Result<Option<Box<dyn Content>>, ReadError> {
        Ok(match summary_with(dir, "map")? {
            Some(sum) => Some(Box::new(MapResults {
                summary: read_json(&sum)?,
                cells: read_csv(&dir.join("map.csv"))?,
            })),
            None => None,
        })
    }
}

/// `best.json` and `windows.json` of an optimisation.
#[derive(Debug, Clone)]
pub struct OptimiseResults {
    /// The best design.
    pub best: BestReport,
    /// The stable windows.
    pub windows: Windows,
}

impl Content for OptimiseResults {
    fn study(&self) -> &str {
        &self.best.study
    }
    fn parameters(&self) -> &ParameterRecord {
        &self.best.parameters
    }
    fn load_limit(&self) -> Option<f64> {
        self.best.settings.objective.max_dynamic_factor
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

impl OptimiseResults {
    /// Reads a (plain) `optimise` folder.
    pub fn read(dir: &Path) -> Result<Option<Box<dyn Content>>, ReadError> {
        Ok(match marker(dir, "best.json") {
            Some(best) => Some(Box::new(OptimiseResults {
                best: read_json(&best)?,
                windows: read_json(&dir.join("windows.json"))?,
            })),
            None => None,
        })
    }
}

/// `robust.json` of a robust design study.
#[derive(Debug, Clone)]
pub struct RobustResults(pub RobustReport);

impl Content for RobustResults {
    fn study(&self) -> &str {
        &self.0.study
    }
    fn parameters(&self) -> &ParameterRecord {
        &self.0.parameters
    }
    fn load_limit(&self) -> Option<f64> {
        self.0.settings.objective.max_dynamic_factor
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

impl RobustResults {
    /// Reads a robust `optimise` folder.
    pub fn read(dir: &Path) -> Result<Option<Box<dyn Content>>, ReadError> {
        Ok(match marker(dir, "robust.json") {
            Some(f) => Some(Box::new(RobustResults(read_json(&f)?))),
            None => None,
        })
    }
}

/// `certify.json` of a certification.
#[derive(Debug, Clone)]
pub struct CertifyResults(pub CertifyReport);

impl Content for CertifyResults {
    fn study(&self) -> &str {
        &self.0.study
    }
    fn parameters(&self) -> &ParameterRecord {
        &self.0.parameters
    }
    fn load_limit(&self) -> Option<f64> {
        self.0.settings.objective.max_dynamic_factor
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

impl CertifyResults {
    /// Reads a `certify` folder.
    pub fn read(dir: &Path) -> Result<Option<Box<dyn Content>>, ReadError> {
        Ok(match marker(dir, "certify.json") {
            Some(f) => Some(Box::new(CertifyResults(read_json(&f)?))),
            None => None,
        })
    }
}

/// One unknown of `calibration.json`.
#[derive(Debug, Clone, serde::Deserialize)]
pub struct CalibratedUnknown {
    /// The key.
    pub key: String,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// The study's value.
    pub start: f64,
    /// The fitted value.
    pub fitted: f64,
    /// Whether the observations pin it down.
    pub identified: bool,
    /// Whether no ±10 % step lowers the score (absent in older files: yes).
    #[serde(default = "at_minimum_default")]
    pub at_minimum: bool,
    /// Whether the score rises on both sides of the fitted value.
    #[serde(default = "at_minimum_default")]
    pub bounded: bool,
    /// The largest change of the score at ±10 %.
    pub score_change: f64,
    /// The 95 % interval (with amplitude observations).
    #[serde(default)]
    pub interval_95: Option<[f64; 2]>,
}

/// What the report reads of `calibration.json`.
#[derive(Debug, Clone, serde::Deserialize)]
pub struct CalibrationRecord {
    /// Study name.
    pub study: String,
    /// The unknowns.
    pub unknowns: Vec<CalibratedUnknown>,
    /// The score with the study's values.
    pub score_before: f64,
    /// The score with the fitted values.
    pub score_after: f64,
    /// The study's values, scored.
    pub before: crate::calibrate::Scored,
    /// The fitted values, scored.
    pub after: crate::calibrate::Scored,
    /// Distinct evaluations.
    pub evaluations: usize,
    /// The parameters.
    pub parameters: ParameterRecord,
}

/// `calibration.json` of a calibration.
#[derive(Debug, Clone)]
pub struct CalibrationResults(pub CalibrationRecord);
content_of!(CalibrationResults, 0);

impl CalibrationResults {
    /// Reads a `calibrate` folder.
    pub fn read(dir: &Path) -> Result<Option<Box<dyn Content>>, ReadError> {
        Ok(match marker(dir, "calibration.json") {
            Some(f) => Some(Box::new(CalibrationResults(read_json(&f)?))),
            None => None,
        })
    }
}

/// `bifurcations.json` and `branches.csv` of a continuation (both read
/// when the folder is found: a damaged or older branches.csv is an input
/// error, not a report silently without its branch figure).
#[derive(Debug, Clone)]
pub struct ContinuationResults(
    pub ContinuationReport,
    pub Vec<crate::results::continuation::BranchRow>,
);
content_of!(ContinuationResults, 0);

impl ContinuationResults {
    /// Reads a `continue` folder.
    pub fn read(dir: &Path) -> Result<Option<Box<dyn Content>>, ReadError> {
        Ok(match marker(dir, "bifurcations.json") {
            Some(f) => Some(Box::new(ContinuationResults(
                read_json(&f)?,
                read_csv(&dir.join("branches.csv"))?,
            ))),
            None => None,
        })
    }
}

/// `runup.json` and `runup.csv` of a transient run.
#[derive(Debug, Clone)]
pub struct RunupResults {
    /// The summary.
    pub report: RunupReport,
    /// Every mesh cycle.
    pub cycles: Vec<crate::sweep::runup::Cycle>,
}
content_of!(RunupResults, report);

impl RunupResults {
    /// Reads a `runup` folder.
    pub fn read(dir: &Path) -> Result<Option<Box<dyn Content>>, ReadError> {
        Ok(match marker(dir, "runup.json") {
            Some(f) => Some(Box::new(RunupResults {
                report: read_json(&f)?,
                cycles: read_csv(&dir.join("runup.csv"))?,
            })),
            None => None,
        })
    }
}

fn at_minimum_default() -> bool {
    true
}

//! # The results schema: every record written, and reading it back
//!
//! Owns the files that analyses write and the report reads. Every record is
//! a `Serialize + Deserialize` type defined here (or in the module that
//! computes it and re-exported here): `summary.json` of a point, sweep or
//! map ([`point::PointSummary`], [`sweep::SweepSummary`],
//! [`sweep::MapSummary`]), the rows of `points.csv`, `bifurcation.csv`,
//! `map.csv` ([`sweep::PointRow`], [`sweep::BifurcationRow`],
//! [`sweep::MapCell`]), `best.json`, `windows.json` and the rows of
//! `history.csv` ([`optimise::BestReport`], [`crate::optimise::Windows`],
//! [`optimise::HistoryRow`]). Writers and readers use the same types.
//!
//! Every JSON file carries `schema_version` ([`SCHEMA_VERSION`]); a reader
//! refuses a file without it or from another version, and a CSV file with
//! a different header, a short or unparsable row — each with an error naming
//! the file and line ([`ReadError`]).
//!
//! Files are written to a temporary name and renamed into place
//! ([`write_atomic`]), so an interrupted run never leaves a file that looks
//! complete but is not.

pub mod axes;
pub mod basins;
pub mod boundaries;
pub mod continuation;
pub mod journal;
pub mod manifest;
pub mod optimise;
pub mod point;
pub mod robust;
pub mod runup;
pub mod shard;
pub mod sweep;

use crate::analysis::{InitialState, SolverSettings};
use crate::classify::ClassifySettings;
use crate::model::spur_sdof::SpurParams;
use crate::model::{Groups, ModelKind, Physical};
use crate::plot::{write_figure, Figure};
use crate::study::Study;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Version of the result files' schema; bumped when a field changes meaning
/// or disappears (added fields keep the version).
pub const SCHEMA_VERSION: u32 = 1;

/// The error of a write refused because the process is being interrupted
/// ([`crate::progress::interrupt`]): nothing more goes into a staging
/// folder that is being removed.
fn refuse_when_interrupted() -> std::io::Result<()> {
    if crate::progress::interrupted() {
        Err(std::io::Error::other("interrupted"))
    } else {
        Ok(())
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder
/// (refused once the process is being interrupted).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    refuse_when_interrupted()?;
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("out")
    ));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// Largest dynamic factor a result file may state: far above any motion
/// the divergence check lets through, so only a damaged or made-up file
/// is refused when read back.
pub const MAX_DYNAMIC_FACTOR: f64 = 1e9;

/// Whether `d` is a dynamic factor a result file may state.
pub fn dynamic_factor_ok(d: f64) -> bool {
    d.is_finite() && (0.0..=MAX_DYNAMIC_FACTOR).contains(&d)
}

/// Error writing results.
#[derive(Debug, thiserror::Error)]
#[error("writing {path}: {message}")]
pub struct OutputError {
    /// The file or folder.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> OutputError + '_ {
    move |e| OutputError {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Creates the output folder.
pub fn create_dir(dir: &Path) -> Result<(), OutputError> {
    refuse_when_interrupted().map_err(io_err(dir))?;
    std::fs::create_dir_all(dir).map_err(io_err(dir))
}

/// Writes `text` to `dir/name` atomically.
pub fn write_text(dir: &Path, name: &str, text: &str) -> Result<PathBuf, OutputError> {
    let p = dir.join(name);
    write_atomic(&p, text.as_bytes()).map_err(io_err(&p))?;
    Ok(p)
}

/// Writes a figure (SVG + PNG), mapping plot errors to [`OutputError`].
pub fn write_fig(dir: &Path, stem: &str, fig: &Figure) -> Result<(), OutputError> {
    let p = dir.join(stem);
    refuse_when_interrupted().map_err(io_err(&p))?;
    write_figure(&p, fig).map_err(|e| OutputError {
        path: p.display().to_string(),
        message: e.to_string(),
    })
}

/// A JSON record with the schema version in front.
#[derive(Serialize, Deserialize)]
struct Versioned<T> {
    schema_version: u32,
    #[serde(flatten)]
    record: T,
}

/// Writes `record` as pretty JSON with `schema_version` to `dir/name`.
pub fn write_json<T: Serialize>(dir: &Path, name: &str, record: &T) -> Result<(), OutputError> {
    let v = Versioned {
        schema_version: SCHEMA_VERSION,
        record,
    };
    let json = serde_json::to_string_pretty(&v).map_err(|e| OutputError {
        path: dir.join(name).display().to_string(),
        message: e.to_string(),
    })?;
    write_text(dir, name, &(json + "\n")).map(|_| ())
}

/// A result file that cannot be read as the schema says.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}{}: {message}", line.map(|l| format!(" (line {l})")).unwrap_or_default())]
pub struct ReadError {
    /// The file.
    pub path: String,
    /// The line at fault, when known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl ReadError {
    fn new(path: &Path, line: Option<usize>, message: impl Into<String>) -> Self {
        Self {
            path: path.display().to_string(),
            line,
            message: message.into(),
        }
    }
}

/// What a result, shard, search or journal file may be, for messages.
pub fn accepted_result_file() -> String {
    format!(
        "a regular file of at most {} MiB (a file gearchaos wrote)",
        crate::files::MAX_RESULT_BYTES / (1024 * 1024)
    )
}

/// The text of a result file, read with the bounded reader
/// ([`crate::files::read_bounded`]).
fn read_text(path: &Path) -> Result<String, ReadError> {
    crate::files::read_text_bounded(path, crate::files::MAX_RESULT_BYTES).map_err(|e| {
        ReadError::new(
            path,
            None,
            if e.not_found() {
                "missing (the result folder is incomplete: run the analysis again)".to_string()
            } else {
                e.message(&accepted_result_file())
            },
        )
    })
}

/// Reads a JSON record written by [`write_json`], checking its version.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, ReadError> {
    let text = read_text(path)?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        ReadError::new(
            path,
            Some(e.line()),
            format!("not valid JSON (truncated or damaged?): {e}"),
        )
    })?;
    match value.get("schema_version").and_then(serde_json::Value::as_u64) {
        Some(v) if v == u64::from(SCHEMA_VERSION) => {}
        Some(v) => {
            return Err(ReadError::new(
                path,
                None,
                format!("written with results schema {v}; this gearchaos {} reads schema {SCHEMA_VERSION} (re-run the analysis with this version)", env!("CARGO_PKG_VERSION")),
            ))
        }
        None => {
            return Err(ReadError::new(
                path,
                None,
                format!("no `schema_version`: not a gearchaos result file, or written by a version before schema {SCHEMA_VERSION}"),
            ))
        }
    }
    serde_path_to_error::deserialize::<_, Versioned<T>>(value)
        .map(|v| v.record)
        .map_err(|e| {
            // The document itself (path `.`) is not a field to name.
            let at = e.path().to_string();
            let m = if at == "." {
                e.inner().to_string()
            } else {
                format!("field `{at}`: {}", e.inner())
            };
            ReadError::new(path, None, m)
        })
}

/// A row of a CSV result file.
pub trait CsvRow: Sized {
    /// The header line (column names).
    fn header() -> String;
    /// The row as a CSV line (no newline).
    fn to_csv(&self) -> String;
    /// Parses the fields of one line.
    fn from_csv(fields: &[&str]) -> Result<Self, CsvError>;
}

/// One column of a CSV table, declared once: its name (the header), how
/// a row writes its cell and how a cell is read into a row. A table is a
/// list of them ([`header_of`], [`cells_of`], [`read_cells`]): the header,
/// the writer and the reader cannot disagree.
pub struct Column<R> {
    /// The column's name in the header.
    pub name: &'static str,
    /// The row's cell.
    pub write: fn(&R) -> String,
    /// Sets the row's field from a cell.
    pub read: fn(&mut R, &str) -> Result<(), CsvError>,
}

/// The header of the columns `cols` (names joined by commas).
pub fn header_of<R>(cols: &[Column<R>]) -> String {
    cols.iter().map(|c| c.name).collect::<Vec<_>>().join(",")
}

/// The cells of `row` in the columns `cols`, joined by commas.
pub fn cells_of<R>(cols: &[Column<R>], row: &R) -> String {
    cols.iter()
        .map(|c| (c.write)(row))
        .collect::<Vec<_>>()
        .join(",")
}

/// A row type whose file columns are one [`Column`] list: its
/// [`CsvRow`] (header, writer, reader) follows from the list.
pub trait Table: Default + 'static {
    /// The columns, in file order.
    const COLUMNS: &'static [Column<Self>];
}

impl<T: Table> CsvRow for T {
    fn header() -> String {
        header_of(T::COLUMNS)
    }
    fn to_csv(&self) -> String {
        cells_of(T::COLUMNS, self)
    }
    fn from_csv(fields: &[&str]) -> Result<Self, CsvError> {
        let mut row = T::default();
        read_cells(T::COLUMNS, &mut row, fields)?;
        Ok(row)
    }
}

/// A row whose leading columns are its own ([`Keyed::KEYS`]: a sweep's
/// value and direction, a map cell's x and y) and whose other columns are a
/// nested [`Table`] row's (a point's): both lists declared once, so the
/// header, the writer and the reader follow from them ([`keyed_header`],
/// [`keyed_cells`], [`read_keyed`]).
pub trait Keyed: Sized + 'static {
    /// The nested row.
    type Inner: Table;
    /// The leading columns, in file order.
    const KEYS: &'static [Column<Self>];
    /// A row around `inner` (its keys to be read or set).
    fn around(inner: Self::Inner) -> Self;
    /// The nested row.
    fn inner(&self) -> &Self::Inner;
    /// The nested row, to be read into.
    fn inner_mut(&mut self) -> &mut Self::Inner;
}

/// The header of a [`Keyed`] row.
pub fn keyed_header<K: Keyed>() -> String {
    format!(
        "{},{}",
        header_of(K::KEYS),
        header_of(<K::Inner as Table>::COLUMNS)
    )
}

/// The cells of a [`Keyed`] row, joined by commas.
pub fn keyed_cells<K: Keyed>(row: &K) -> String {
    format!(
        "{},{}",
        cells_of(K::KEYS, row),
        cells_of(<K::Inner as Table>::COLUMNS, row.inner())
    )
}

/// A [`Keyed`] row of the fields of one line: the keys first, then the
/// nested row (an error names the first bad cell).
pub fn read_keyed<K: Keyed>(fields: &[&str]) -> Result<K, CsvError> {
    let n = K::KEYS.len();
    let inner = <K::Inner as Table>::COLUMNS;
    if fields.len() != n + inner.len() {
        return Err(CsvError::Fields {
            found: fields.len(),
            expected: n + inner.len(),
        });
    }
    let mut row = K::around(K::Inner::default());
    read_cells(K::KEYS, &mut row, &fields[..n])?;
    read_cells(inner, row.inner_mut(), &fields[n..])?;
    Ok(row)
}

/// A [`Column`] of the field `$field` of the row type `$row`: written by
/// `$write` (a function of the field's value), read by `$read`
/// ([`parse_req`] or [`parse_cell`]) with `$what` naming it in a message.
macro_rules! column {
    ($row:ty, $name:literal, $field:ident, $write:expr, $read:path, $what:literal) => {
        $crate::results::Column::<$row> {
            name: $name,
            write: |r: &$row| ($write)(&r.$field),
            read: |r: &mut $row, s: &str| {
                r.$field = $read(s, $what)?;
                Ok(())
            },
        }
    };
}
pub(crate) use column;

/// `{:.9e}` of a number (a CSV cell).
pub(crate) fn e9(v: &f64) -> String {
    format!("{v:.9e}")
}

/// `{:.6e}` of a number (a CSV cell).
pub(crate) fn e6(v: &f64) -> String {
    format!("{v:.6e}")
}

/// `{:.12e}` of a number (a CSV cell).
pub(crate) fn e12(v: &f64) -> String {
    format!("{v:.12e}")
}

/// A value's `Display` (a CSV cell).
pub(crate) fn shown<T: std::fmt::Display>(v: &T) -> String {
    v.to_string()
}

/// `{:.9e}` of a present value, else empty (a CSV cell; see [`cell`]).
pub(crate) fn opt_e9(v: &Option<f64>) -> String {
    v.map(|x| format!("{x:.9e}")).unwrap_or_default()
}

/// A present value's `Display`, else empty (a CSV cell).
pub(crate) fn opt_shown<T: std::fmt::Display>(v: &Option<T>) -> String {
    v.as_ref().map(|x| x.to_string()).unwrap_or_default()
}

/// Reads `fields` (one per column of `cols`, in order) into `row`.
pub fn read_cells<R>(cols: &[Column<R>], row: &mut R, fields: &[&str]) -> Result<(), CsvError> {
    if fields.len() != cols.len() {
        return Err(CsvError::Fields {
            found: fields.len(),
            expected: cols.len(),
        });
    }
    cols.iter()
        .zip(fields)
        .try_for_each(|(c, f)| (c.read)(row, f))
}

/// Why the fields of one CSV line do not make a row ([`read_csv`] gives
/// it with the file and line, as a [`ReadError`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CsvError {
    /// A cell that does not parse as what its column holds.
    #[error("`{value}` is not a valid {what}")]
    Invalid {
        /// What the column holds (e.g. `dynamic factor`).
        what: String,
        /// The cell.
        value: String,
    },
    /// A required cell that is empty.
    #[error("the {what} is missing")]
    Missing {
        /// What the column holds.
        what: String,
    },
    /// A cell that is none of the words its column takes.
    #[error("`{value}` is not {expected}")]
    NotOneOf {
        /// The cell.
        value: String,
        /// What it should be, with the words (e.g. `a sweep direction
        /// (up, down)`).
        expected: String,
    },
    /// A cell of a named column that is not a number.
    #[error("column `{column}`: `{value}` is not a number")]
    NotANumber {
        /// The column's name in the header.
        column: String,
        /// The cell.
        value: String,
    },
    /// A cell that contradicts another cell of the row.
    #[error("column `{column}`: `{value}` contradicts {other} {}", crate::study::error::num(*other_value))]
    Contradicts {
        /// The column's name in the header.
        column: String,
        /// The cell.
        value: String,
        /// The other column.
        other: String,
        /// Its value.
        other_value: f64,
    },
    /// A number outside what its column holds.
    #[error("column `{column}`: {} is not {what}", crate::study::error::num(*value))]
    OutOfRange {
        /// The column's name in the header.
        column: String,
        /// The value.
        value: f64,
        /// What the column holds (e.g. `a dynamic factor`).
        what: String,
    },
    /// A class cell that is not a class.
    #[error(transparent)]
    Class(#[from] crate::classify::ParseClassError),
    /// An impact-regime cell that is not an impact regime.
    #[error(transparent)]
    Regime(#[from] crate::analysis::ParseRegimeError),
    /// A line with another number of fields than the row has.
    #[error("{found} fields, expected {expected}")]
    Fields {
        /// Fields on the line.
        found: usize,
        /// Fields of a row.
        expected: usize,
    },
}

/// CSV text of rows: the header, then one line per row.
pub fn csv_text<R: CsvRow>(rows: &[R]) -> String {
    let mut s = R::header();
    s.push('\n');
    for r in rows {
        s.push_str(&r.to_csv());
        s.push('\n');
    }
    s
}

/// Reads a CSV file of rows `R`: same header, every line complete.
pub fn read_csv<R: CsvRow>(path: &Path) -> Result<Vec<R>, ReadError> {
    let text = read_text(path)?;
    if !text.ends_with('\n') {
        return Err(ReadError::new(
            path,
            Some(text.lines().count()),
            "the last line is incomplete (the file is truncated)",
        ));
    }
    let mut lines = text.lines();
    let header = R::header();
    match lines.next() {
        Some(h) if h == header => {}
        Some(h) => {
            return Err(ReadError::new(
                path,
                Some(1),
                format!(
                "unexpected header `{h}`; expected `{header}` (a file of another kind or version)"
            ),
            ))
        }
        None => return Err(ReadError::new(path, Some(1), "empty file")),
    }
    let columns = header.split(',').count();
    lines
        .enumerate()
        .map(|(i, line)| {
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != columns {
                return Err(ReadError::new(
                    path,
                    Some(i + 2),
                    format!("{} fields, expected {columns}", fields.len()),
                ));
            }
            R::from_csv(&fields).map_err(|e| ReadError::new(path, Some(i + 2), e.to_string()))
        })
        .collect()
}

/// `{:.9e}` of a present finite value, else empty (a CSV cell).
pub(crate) fn cell(v: Option<f64>) -> String {
    v.filter(|x| x.is_finite())
        .map(|x| format!("{x:.9e}"))
        .unwrap_or_default()
}

/// Parses a CSV cell: empty is None.
pub(crate) fn parse_cell<T: std::str::FromStr>(s: &str, what: &str) -> Result<Option<T>, CsvError> {
    if s.is_empty() {
        Ok(None)
    } else {
        s.parse().map(Some).map_err(|_| CsvError::Invalid {
            what: what.into(),
            value: s.into(),
        })
    }
}

/// Parses a required CSV cell.
pub(crate) fn parse_req<T: std::str::FromStr>(s: &str, what: &str) -> Result<T, CsvError> {
    parse_cell(s, what)?.ok_or_else(|| CsvError::Missing { what: what.into() })
}

/// The parameters a result was computed with.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ParameterRecord {
    /// Study file.
    pub study_file: String,
    /// The model (`[model] kind`; not written for the helical pair, the
    /// default, so its result files are as before).
    #[serde(default, skip_serializing_if = "ModelKind::is_default")]
    pub model: ModelKind,
    /// The spur pair's parameters (spur-sdof studies): `zeta`, `f_m`,
    /// `f_e`, `kappa`, `kappa_phase` (rad), in the model's own time origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spur: Option<SpurParams>,
    /// Physical parameters (SI), when given.
    pub physical: Option<Physical>,
    /// Dimensionless groups.
    pub dimensionless: Groups,
    /// Keys that took assumed default values, with those values.
    pub assumed: Vec<(String, String)>,
    /// `KEY=VALUE` overrides applied on top of the study file.
    pub overrides: Vec<String>,
    /// Solver settings.
    pub solver: SolverSettings,
    /// Classification thresholds.
    pub classify: ClassifySettings,
    /// Tool version.
    pub gearchaos_version: String,
    /// What the `[gear]` drawing gave (geometry, ISO 6336 stiffness and K_v
    /// model, tolerances, backlash), when the study has one.
    #[serde(default)]
    pub gear: Option<crate::geometry::GearReport>,
    /// The ISO 6336 rating at the operating speed with ISO's K_v, when the
    /// study has a `[rating]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rating: Option<crate::rating::RatingSheet>,
    /// The start of simulate and of a sweep's first point (`[initial]`).
    #[serde(default)]
    pub initial: InitialRecord,
}

/// The `[initial]` start as run: `kind` is `equilibrium`, `kick` (the
/// static equilibrium with `kick_dx` added to X') or `state` (the ten
/// states, positions in units of b, rates per tau).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InitialRecord {
    /// `equilibrium`, `kick` or `state`.
    pub kind: String,
    /// The kick added to X' (dimensionless), for `kick`.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub kick_dx: Option<f64>,
    /// The state, for `state`.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub state: Option<Vec<f64>>,
}

impl Default for InitialRecord {
    fn default() -> Self {
        Self::of(&InitialState::Equilibrium)
    }
}

impl InitialRecord {
    /// The record of a start.
    pub fn of(s: &InitialState) -> Self {
        let (kind, kick_dx, state) = match s {
            InitialState::Equilibrium => ("equilibrium", None, None),
            InitialState::Kicked(k) => ("kick", Some(*k), None),
            InitialState::State(x) => ("state", None, Some(x.clone())),
        };
        Self {
            kind: kind.into(),
            kick_dx,
            state,
        }
    }
}

impl ParameterRecord {
    /// The record of `study`.
    pub fn of(study: &Study) -> Self {
        let c = &study.case;
        Self {
            study_file: study.file.clone(),
            model: c.model,
            spur: c.spur(),
            physical: c.physical.clone(),
            dimensionless: c.groups.clone(),
            assumed: study.assumed.clone(),
            overrides: study.overrides.clone(),
            solver: c.solver.clone(),
            classify: c.classify,
            gearchaos_version: env!("CARGO_PKG_VERSION").to_string(),
            gear: study.gear.as_deref().cloned(),
            rating: c.rating_sheet(),
            initial: InitialRecord::of(&c.initial),
        }
    }
}

//! # A measured Campbell matrix, read along the mesh-order tracks
//!
//! Owns `[calibrate.campbell]`: a run-up's measured Campbell matrix (a CSV
//! file: rpm × frequency → amplitude of the dynamic transmission error X,
//! µm), validated with the file, the line and the accepted range, and read
//! along the mesh-order tracks `f = n f_mesh(rpm)`, n = 1..=3, at up to
//! `speeds` of its rows.
//!
//! ## The file
//! ```text
//! rpm,250,500,750,1000,...      <- "rpm", then the columns' frequencies, Hz (ascending)
//! 2000,0.012,0.034,,0.51,...    <- a row per speed: rpm, amplitudes in µm
//! ```
//! An empty cell is not measured; amplitudes are the sine amplitudes of
//! X = R1 theta1 - R2 theta2 (what encoders on both shafts measure), finite
//! and >= 0; lines starting with `#` are comments. Rows may come in any
//! order, each speed once, every speed inside the study's range.
//!
//! ## The tracks
//! The observed amplitude of order n at a row is the larger of the two
//! columns whose frequencies bracket `n f_mesh` (a short-time spectrum's
//! line falls between bins; the stronger neighbour is its level, as the
//! run-up's own Campbell diagram does). Orders above the last column or
//! below the first, or with an unmeasured neighbour, are not used.
//! Amplitudes below `floor_um` (the rig's noise floor) count as the floor,
//! for the model's too, so the fit does not chase noise.

use super::spec::Way;
use crate::analysis::MESH_ORDERS;
use crate::study::{ErrorKind, Location, Origin, StudyError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[calibrate.campbell]` as written.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCampbell {
    pub(super) file: String,
    pub(super) speeds: Option<i64>,
    pub(super) floor_um: Option<f64>,
    pub(super) direction: Option<String>,
}

/// One used row of the matrix: its speed and the observed track amplitudes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackRow {
    /// Pinion speed, rpm.
    pub rpm: f64,
    /// Omega of the speed.
    pub omega: f64,
    /// Observed amplitude of mesh orders 1-3, µm (None: not on the matrix).
    pub observed_um: [Option<f64>; MESH_ORDERS],
}

/// A validated Campbell observation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CampbellObs {
    /// The file, as named (relative to the study's folder).
    pub file: String,
    /// The rows used, in ascending speed.
    pub rows: Vec<TrackRow>,
    /// Rows in the file.
    pub rows_in_file: usize,
    /// Noise floor, µm.
    pub floor_um: f64,
    /// The run's direction (the model's speeds are continued this way).
    pub direction: Way,
}

impl CampbellObs {
    /// Track points observed (rows × orders with a value).
    pub fn observations(&self) -> usize {
        self.rows
            .iter()
            .map(|r| r.observed_um.iter().flatten().count())
            .sum()
    }
}

/// Scales the tracks need: rpm per Omega and mesh Hz per rpm.
#[derive(Debug, Clone, Copy)]
pub(super) struct Scales {
    pub(super) rpm_per_omega: f64,
    pub(super) mesh_hz_per_rpm: f64,
}

/// An error at `line` of `file`.
pub(super) fn at_line(file: &str, line: usize, m: String) -> StudyError {
    StudyError {
        location: Box::new(Location {
            origin: Origin::File {
                path: file.into(),
                line: Some(line),
            },
            key: None,
        }),
        kind: ErrorKind::Invalid(m),
    }
}

/// The text of an observation CSV file (`what`, at most `limit` bytes),
/// its read errors naming the file and what it should be.
pub(super) fn read_csv(
    path: &Path,
    file: &str,
    what: &str,
    limit: u64,
) -> Result<String, StudyError> {
    crate::files::read_text_bounded(path, limit).map_err(|e| StudyError {
        location: Box::new(Location {
            origin: Origin::File {
                path: file.into(),
                line: None,
            },
            key: None,
        }),
        kind: ErrorKind::Invalid(format!(
            "cannot read {what}: {}",
            e.message(&format!("a UTF-8 CSV file of at most {} MiB", limit >> 20))
        )),
    })
}

/// The lines of a CSV text that carry data, `(line number, trimmed line)`:
/// blank lines and `#` comments skipped, a UTF-8 byte-order mark dropped,
/// line ends `\n`, `\r\n` or (old Mac files) a lone `\r`.
pub(super) fn csv_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let sep = if text.contains('\n') { '\n' } else { '\r' };
    text.split(sep)
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
}

/// Rows of a matrix file: `(line, rpm, cells)` and the columns' Hz.
type Matrix = (Vec<f64>, Vec<(usize, f64, Vec<Option<f64>>)>);

/// Reads and checks the matrix (module docs) against the speed range
/// `rpm_range`.
fn read_matrix(path: &Path, file: &str, rpm_range: (f64, f64)) -> Result<Matrix, StudyError> {
    let text = read_csv(path, file, "the Campbell matrix", 64 << 20)?;
    let mut lines = csv_lines(&text);
    let Some((h, header)) = lines.next() else {
        return Err(at_line(file, 1, "no header (the file is empty or only comments); accepted: a header `rpm,<Hz>,<Hz>,...` and a row per speed `<rpm>,<um>,<um>,...`".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    if names[0] != "rpm" {
        return Err(at_line(
            file,
            h,
            format!(
                "the header starts with `{}`; accepted: `rpm`, then the columns' frequencies in Hz",
                names[0]
            ),
        ));
    }
    if names.len() < 3 {
        return Err(at_line(
            file,
            h,
            "fewer than two frequency columns; accepted: `rpm,<Hz>,<Hz>,...` with at least two"
                .into(),
        ));
    }
    let mut hz = vec![];
    for n in &names[1..] {
        let f: f64 = n
            .parse()
            .ok()
            .filter(|f: &f64| f.is_finite() && *f > 0.0)
            .ok_or_else(|| {
                at_line(
                    file,
                    h,
                    format!("column `{n}` is no frequency; accepted: finite Hz > 0"),
                )
            })?;
        if hz.last().is_some_and(|&p| f <= p) {
            if hz.last() == Some(&f) {
                return Err(at_line(
                    file,
                    h,
                    format!(
                        "the column {f} Hz is there twice: accepted each frequency once, ascending"
                    ),
                ));
            }
            return Err(at_line(
                file,
                h,
                format!(
                    "the column frequencies must ascend: {f} Hz follows {} Hz",
                    hz[hz.len() - 1]
                ),
            ));
        }
        hz.push(f);
    }
    let mut rows: Vec<(usize, f64, Vec<Option<f64>>)> = vec![];
    for (line, l) in lines {
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(at_line(
                file,
                line,
                format!(
                    "{} cells, the header has {}: accepted rows of the header's length",
                    cells.len(),
                    names.len()
                ),
            ));
        }
        let rpm: f64 = cells[0].parse().map_err(|_| {
            at_line(
                file,
                line,
                format!("`{}` in column `rpm` is not a number", cells[0]),
            )
        })?;
        let (lo, hi) = rpm_range;
        if !(rpm.is_finite() && (lo..=hi).contains(&rpm)) {
            return Err(StudyError {
                kind: ErrorKind::OutOfRange {
                    what: "pinion speed (rpm)".into(),
                    value: cells[0].into(),
                    accepted: format!(
                        "{} <= value <= {}",
                        crate::study::case::inward(lo, true),
                        crate::study::case::inward(hi, false)
                    ),
                },
                ..at_line(file, line, String::new())
            });
        }
        let mut amps = vec![];
        for (c, f) in cells[1..].iter().zip(&hz) {
            if c.is_empty() {
                amps.push(None);
                continue;
            }
            let a: f64 = c.parse().map_err(|_| {
                at_line(
                    file,
                    line,
                    format!("`{c}` in column {f} Hz is not a number"),
                )
            })?;
            if !(a.is_finite() && a >= 0.0) {
                return Err(StudyError {
                    kind: ErrorKind::OutOfRange {
                        what: format!("amplitude (um) at {f} Hz"),
                        value: c.to_string(),
                        accepted: "a finite value >= 0 (empty: not measured)".into(),
                    },
                    ..at_line(file, line, String::new())
                });
            }
            amps.push(Some(a));
        }
        if let Some((l0, _, _)) = rows.iter().find(|r| r.1.to_bits() == rpm.to_bits()) {
            return Err(at_line(
                file,
                line,
                format!("{rpm} rpm is also the speed of line {l0}: accepted each speed once"),
            ));
        }
        rows.push((line, rpm, amps));
    }
    if rows.is_empty() {
        return Err(at_line(
            file,
            h,
            "a header and no row; accepted: a row per speed".into(),
        ));
    }
    rows.sort_by(|a, b| a.1.total_cmp(&b.1));
    Ok((hz, rows))
}

/// The observed amplitude (µm) at `f` Hz of one row of the matrix (module
/// docs): the larger of the two cells `cells` whose column frequencies `hz`
/// (Hz, ascending) bracket `f`; None off the matrix or with an unmeasured
/// neighbour.
pub fn track_at(hz: &[f64], cells: &[Option<f64>], f: f64) -> Option<f64> {
    if f < hz[0] || f > hz[hz.len() - 1] {
        return None;
    }
    let j = hz.partition_point(|&x| x <= f).clamp(1, hz.len() - 1);
    Some(cells[j - 1]?.max(cells[j]?))
}

/// Indices of `speeds` rows spread evenly over `n` (all of them when
/// there are no more).
// public for the tests in tests/units_*.rs
#[doc(hidden)]
pub fn spread(n: usize, speeds: usize) -> Vec<usize> {
    if n <= speeds {
        return (0..n).collect();
    }
    let mut v: Vec<usize> = (0..speeds)
        .map(|i| ((i as f64) * (n - 1) as f64 / (speeds - 1).max(1) as f64).round() as usize)
        .collect();
    v.dedup();
    v
}

/// `[calibrate.campbell]`, validated; errors at the section's keys through
/// `key_err`, in the file at its lines.
pub(super) fn campbell(
    raw: &RawCampbell,
    path: &Path,
    scales: Option<Scales>,
    default_way: Way,
    key_err: &dyn Fn(&str, String) -> StudyError,
) -> Result<CampbellObs, StudyError> {
    let file = path.display().to_string();
    let Some(sc) = scales else {
        return Err(key_err(
            "calibrate.campbell",
            "a Campbell matrix is over rpm and Hz and needs physical scales; this dimensionless study has none".into(),
        ));
    };
    let speeds = match raw.speeds {
        None => 12,
        Some(s) if (1..=200).contains(&s) => s as usize,
        Some(s) => {
            return Err(key_err(
                "calibrate.campbell.speeds",
                format!("{s}: accepted a whole number 1 <= value <= 200 (rows of the matrix used)"),
            ))
        }
    };
    let floor_um = match raw.floor_um {
        None => 0.0,
        Some(f) if f.is_finite() && f >= 0.0 => f,
        Some(f) => {
            return Err(key_err(
                "calibrate.campbell.floor_um",
                format!("{f}: accepted a finite value >= 0 (um)"),
            ))
        }
    };
    let direction = match raw.direction.as_deref() {
        None => default_way,
        Some("up") => Way::Up,
        Some("down") => Way::Down,
        Some(d) => {
            return Err(key_err(
                "calibrate.campbell.direction",
                format!("`{d}`: accepted up or down"),
            ))
        }
    };
    let per = sc.rpm_per_omega;
    let range = (crate::study::OMEGA_MIN * per, crate::study::OMEGA_MAX * per);
    let (hz, all) = read_matrix(path, &file, range)?;
    let mut rows: Vec<TrackRow> = vec![];
    for i in spread(all.len(), speeds) {
        let (line, rpm, cells) = &all[i];
        let row = TrackRow {
            rpm: *rpm,
            omega: rpm / per,
            observed_um: std::array::from_fn(|n| {
                track_at(&hz, cells, (n + 1) as f64 * sc.mesh_hz_per_rpm * rpm)
            }),
        };
        // On a log scale a zero needs a floor to be compared with.
        if floor_um == 0.0 {
            if let Some(n) = row.observed_um.iter().position(|a| *a == Some(0.0)) {
                return Err(at_line(
                    &file,
                    *line,
                    format!(
                        "mesh order {} reads 0 um at {rpm} rpm: amplitudes are compared on a log scale; give `floor_um` (the rig's noise floor) > 0 in [calibrate.campbell]",
                        n + 1
                    ),
                ));
            }
        }
        rows.push(row);
    }
    let obs = CampbellObs {
        file: file.clone(),
        rows,
        rows_in_file: all.len(),
        floor_um,
        direction,
    };
    if obs.observations() == 0 {
        return Err(at_line(
            &file,
            1,
            format!(
                "no mesh order 1-3 of the rows used falls on a measured cell: the columns span {} .. {} Hz, the mesh frequency of the rows {:.1} .. {:.1} Hz",
                hz[0],
                hz[hz.len() - 1],
                sc.mesh_hz_per_rpm * all[0].1,
                sc.mesh_hz_per_rpm * all[all.len() - 1].1
            ),
        ));
    }
    Ok(obs)
}

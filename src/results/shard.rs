//! Shard files of a map or sweep run on several machines (`--shard K/N`)
//! and their merge: `shard-K-of-N.json` holds the finished units of one
//! shard with a
//! fingerprint of the study (every parameter, the solver, the map spec and
//! the tool version), so that shards of another study, another version or
//! another shard count are refused by `gearchaos merge`.

use super::{read_json, write_json, OutputError, ParameterRecord, ReadError};
use crate::study::Study;
use crate::sweep::{DirectionRun, MapResult, MapSpec, PointOutcome, Start, SweepSpec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One shard's units: fresh cells or continued rows of a map, or points (fresh) / direction paths
/// (continued) of a sweep.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShardFile {
    /// `map`, `sweep`, `basins`, `certify` or `optimise` (its window stage).
    #[serde(default = "map_kind")]
    pub kind: String,
    /// Study name.
    pub study: String,
    /// Fingerprint of the study and the map ([`fingerprint`]).
    pub fingerprint: String,
    /// This shard (1-based).
    pub shard: usize,
    /// Shard count.
    pub shards: usize,
    /// Units of the whole run.
    pub rows: usize,
    /// `KEY=VALUE` overrides the shard ran with (command-line axes and
    /// `--set`): `merge` loads the study with them.
    pub overrides: Vec<String>,
    /// This shard's share of the expected cost of the whole run (the cost
    /// model the units were balanced by), for checking the balance against
    /// the measured times.
    #[serde(default)]
    pub expected_share: f64,
    /// The basin task a `basins` shard ran (its starts, scan axes and load
    /// limit: command-line options, not study keys).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub basins: Option<crate::sweep::basins::BasinTask>,
    /// The certification a `certify` shard ran (design and factor).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub certify: Option<crate::optimise::robust::CertifyTask>,
    /// The search an `optimise` window shard started from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimise: Option<crate::optimise::WindowTask>,
    /// `(unit index, its points)`: a map row's cells along x, a sweep's
    /// point or continued direction.
    pub cells: Vec<(usize, Vec<PointOutcome>)>,
}

fn map_kind() -> String {
    "map".into()
}

/// FNV-1a (64 bit) of the study's parameter record and the map or sweep
/// spec as JSON: equal exactly when every input of the computation is
/// equal.
pub fn fingerprint<T: Serialize>(study: &Study, spec: &T) -> String {
    let text =
        serde_json::to_string(&(ParameterRecord::of(study), spec)).expect("parameters serialise");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The file name of shard `k` of `n`.
pub fn shard_name(k: usize, n: usize) -> String {
    format!("shard-{k}-of-{n}.json")
}

/// Writes a shard file into `dir`.
pub fn write_shard(dir: &Path, s: &ShardFile) -> Result<PathBuf, OutputError> {
    super::create_dir(dir)?;
    let name = shard_name(s.shard, s.shards);
    write_json(dir, &name, s)?;
    Ok(dir.join(name))
}

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A file could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// No shard file in the folders.
    #[error("no shard files (shard-K-of-N.json) in {0}")]
    None(String),
    /// A shard of another study, version or shard count.
    #[error("{file}: {message}")]
    Foreign {
        /// The file.
        file: String,
        /// What differs.
        message: String,
    },
    /// The same shard twice.
    #[error("shard {shard} of {shards} is given twice: {first} and {second}")]
    Duplicate {
        /// Shard.
        shard: usize,
        /// Count.
        shards: usize,
        /// One file.
        first: String,
        /// The other.
        second: String,
    },
    /// A unit in no shard file although every shard is present.
    #[error("unit {unit} of the run is in none of the shard files (all {shards} present): a shard file was cut short or edited; run its shard again")]
    Incomplete {
        /// The unit.
        unit: usize,
        /// Count.
        shards: usize,
    },
    /// Shards missing.
    #[error("shard(s) {missing:?} of {shards} missing; the folders given hold shards {present:?}")]
    Missing {
        /// The missing ones.
        missing: Vec<usize>,
        /// Count.
        shards: usize,
        /// Those found.
        present: Vec<usize>,
    },
}

/// The shard files in `dirs` (each a folder holding shard files, or a
/// shard file itself), sorted by path.
pub fn find_shards(dirs: &[PathBuf]) -> Vec<PathBuf> {
    let mut out = vec![];
    for d in dirs {
        if d.is_file() {
            out.push(d.clone());
        } else if let Ok(rd) = std::fs::read_dir(d) {
            for e in rd.flatten() {
                let p = e.path();
                let n = p
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                if n.starts_with("shard-") && n.ends_with(".json") {
                    out.push(p);
                }
            }
        }
    }
    out.sort();
    out
}

/// The checked shard files of `dirs`: one count, this fingerprint, each
/// shard once, none missing.
fn checked(
    study: &Study,
    want: &str,
    dirs: &[PathBuf],
) -> Result<Vec<(PathBuf, ShardFile)>, MergeError> {
    let files = find_shards(dirs);
    if files.is_empty() {
        return Err(MergeError::None(
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
        ));
    }
    let mut shards: Vec<(PathBuf, ShardFile)> = vec![];
    for f in files {
        let s: ShardFile = read_json(&f)?;
        let foreign = |message: String| MergeError::Foreign {
            file: f.display().to_string(),
            message,
        };
        if s.fingerprint != want {
            return Err(foreign(format!(
                "a shard of another study or settings (`{}`, fingerprint {}; this study `{}` has {want}): merge the shards with the study file and --set options they were run with",
                s.study, s.fingerprint, study.name
            )));
        }
        if let Some((p, first)) = shards.first() {
            if s.shards != first.shards {
                return Err(foreign(format!(
                    "one of {} shards, but {} is one of {}",
                    s.shards,
                    p.display(),
                    first.shards
                )));
            }
        }
        if let Some((p, _)) = shards.iter().find(|(_, o)| o.shard == s.shard) {
            return Err(MergeError::Duplicate {
                shard: s.shard,
                shards: s.shards,
                first: p.display().to_string(),
                second: f.display().to_string(),
            });
        }
        shards.push((f, s));
    }
    let n = shards[0].1.shards;
    let mut present: Vec<usize> = shards.iter().map(|s| s.1.shard).collect();
    present.sort_unstable();
    let missing: Vec<usize> = (1..=n).filter(|k| !present.contains(k)).collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing {
            missing,
            shards: n,
            present,
        });
    }
    Ok(shards)
}

/// Every unit `0..units` exactly once, each of the length `len(unit)`
/// (when it is known).
fn units(
    shards: Vec<(PathBuf, ShardFile)>,
    units: usize,
    len: &dyn Fn(usize) -> Option<usize>,
) -> Result<Vec<Vec<PointOutcome>>, MergeError> {
    let n = shards[0].1.shards;
    let mut cells: Vec<Option<Vec<PointOutcome>>> = vec![None; units];
    for (f, s) in shards {
        for (j, row) in s.cells {
            if j >= units || cells[j].is_some() || len(j).is_some_and(|l| row.len() != l) {
                return Err(MergeError::Foreign {
                    file: f.display().to_string(),
                    message: format!(
                        "unit {j} is out of place (duplicated, out of range or of the wrong length)"
                    ),
                });
            }
            cells[j] = Some(row);
        }
    }
    if let Some(j) = cells.iter().position(Option::is_none) {
        return Err(MergeError::Incomplete { unit: j, shards: n });
    }
    Ok(cells.into_iter().map(|c| c.expect("checked")).collect())
}

/// Merges the shards in `dirs` into the maps of `study`, one per slice
/// (`slices` z values; 1 for a 2-D map).
pub fn merge(
    study: &Study,
    spec: &MapSpec,
    slices: usize,
    dirs: &[PathBuf],
) -> Result<Vec<MapResult>, MergeError> {
    let shards = checked(study, &fingerprint(study, spec), dirs)?;
    let all = crate::sweep::map_units(spec, slices);
    let cells = units(shards, all.len(), &|j| {
        Some(if all[j].cell.is_some() {
            1
        } else {
            spec.x.points
        })
    })?;
    Ok(crate::sweep::maps_from_units(
        spec,
        slices,
        cells.into_iter().enumerate(),
    ))
}

/// The units `0..count` of the checked shards in `dirs` (fingerprint
/// `want`), each once, of the length `len(unit)` where it is known.
pub fn merge_units(
    study: &Study,
    want: &str,
    dirs: &[PathBuf],
    count: usize,
    len: &dyn Fn(usize) -> Option<usize>,
) -> Result<Vec<Vec<PointOutcome>>, MergeError> {
    units(checked(study, want, dirs)?, count, len)
}

/// The units of a sweep: every point of every direction for fresh starts
/// (`(direction, index)` flattened), every direction path for continued
/// ones.
pub fn sweep_units(spec: &SweepSpec) -> Vec<(usize, Option<usize>)> {
    let dirs = crate::sweep::direction_paths(spec).len();
    match spec.start {
        Start::Fresh => (0..dirs)
            .flat_map(|d| (0..spec.axis.points).map(move |i| (d, Some(i))))
            .collect(),
        Start::Continue => (0..dirs).map(|d| (d, None)).collect(),
    }
}

/// Merges the shards in `dirs` into the sweep of `study`.
pub fn merge_sweep(
    study: &Study,
    spec: &SweepSpec,
    dirs: &[PathBuf],
) -> Result<Vec<DirectionRun>, MergeError> {
    let shards = checked(study, &fingerprint(study, spec), dirs)?;
    let u = sweep_units(spec);
    let points = spec.axis.points;
    let cells = units(shards, u.len(), &|j| {
        Some(if u[j].1.is_some() { 1 } else { points })
    })?;
    Ok(runs_from_units(spec, cells.into_iter().enumerate()))
}

/// The direction runs of a sweep from its units' points `(unit, points)`
/// in unit order ([`sweep_units`]): what a full sweep returns.
pub fn runs_from_units(
    spec: &SweepSpec,
    cells: impl IntoIterator<Item = (usize, Vec<PointOutcome>)>,
) -> Vec<DirectionRun> {
    let u = sweep_units(spec);
    let mut runs: Vec<DirectionRun> = crate::sweep::direction_paths(spec)
        .into_iter()
        .map(|(direction, values)| DirectionRun {
            direction,
            values,
            points: vec![],
        })
        .collect();
    for (k, c) in cells {
        runs[u[k].0].points.extend(c);
    }
    runs
}

//! Shard files of a run split over several machines (`--shard K/N`) and
//! their merge: `shard-K-of-N.json` holds the finished units of one shard
//! with a fingerprint of every input (every parameter, the solver, the
//! kind's settings and task, the tool version), so that shards of another
//! study, another version or another shard count are refused by
//! `gearchaos merge`. One file format for every kind: the kind's name, its
//! task (what the merge needs beyond the study: the starts of a basin
//! study, the design of a certification, the search of a window stage) as
//! one tagged value, and the units' records of the kind's own type,
//! sealed by a digest of the records ([`super::manifest::records_digest`]):
//! a shard file whose records were edited is refused by the merge.

use super::{read_json, write_json, OutputError, ParameterRecord, ReadError};
use crate::study::Study;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One shard's units (records of type `U`) and what they were computed
/// from.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShardFile<U> {
    /// The kind that ran (`map`, `sweep`, `basins`, `certify`, `optimise`
    /// for its window stage, ...).
    pub kind: String,
    /// Study name.
    pub study: String,
    /// Fingerprint of the study and the kind's settings ([`fingerprint`]).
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
    /// The kind's task (null when the study and overrides say everything).
    #[serde(default, skip_serializing_if = "serde_json::Value::is_null")]
    pub task: serde_json::Value,
    /// `(unit index, its record)`.
    pub cells: Vec<(usize, U)>,
    /// The digest of `cells` ([`super::manifest::records_digest`]), set by
    /// [`write_shard`].
    #[serde(default)]
    pub digest: String,
}

/// What `merge` reads first: a shard file without its units.
#[derive(Debug, Clone, Deserialize)]
pub struct ShardHeader {
    /// The kind that ran.
    pub kind: String,
    /// Study name.
    pub study: String,
    /// Fingerprint.
    pub fingerprint: String,
    /// The overrides the shard ran with.
    pub overrides: Vec<String>,
    /// The kind's task.
    #[serde(default)]
    pub task: serde_json::Value,
}

/// The most shards a run may be split into (`--shard K/N`, `gearchaos
/// slurm --shards N`): N <= this.
pub const MAX_SHARDS: usize = 100_000;

/// What a fingerprint hashes: every input of the computation, and nothing
/// about how it was typed.
#[derive(Serialize)]
struct Inputs<'a, T> {
    /// The parameter record without the study path and the override texts.
    record: ParameterRecord,
    /// The operating point (a knob may have moved it).
    omega: f64,
    /// The study's merged table (`extends` resolved, overrides applied)
    /// without `name` and `description`.
    table: toml::Table,
    /// The kind's settings and task.
    spec: &'a T,
}

/// FNV-1a (64 bit) of every input of the computation as JSON: the study's
/// parameter record, its operating point, its merged table (every section,
/// the file's own keys and every override applied: keys are sorted) and
/// the kind's spec. Equal exactly when every input of the computation is
/// equal: it does not depend on the study path as typed (`./seed.toml`,
/// `seed.toml` or absolute, or another copy of the same text), on the order
/// or spelling of overrides that give the same values, nor on the study's
/// `name` and `description`. The record written into result files is not
/// changed: the fingerprint is taken from a normalised copy.
pub fn fingerprint<T: Serialize>(study: &Study, spec: &T) -> String {
    let mut record = ParameterRecord::of(study);
    record.study_file.clear();
    record.overrides.clear();
    let mut table = study.document().table().clone();
    table.remove("name");
    table.remove("description");
    let inputs = Inputs {
        record,
        omega: study.case.omega,
        table,
        spec,
    };
    let text = serde_json::to_string(&inputs).expect("parameters serialise");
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

/// Whether the file at shard `k` of `n`'s place in `dir` may be replaced:
/// absent, or a sealed gearchaos shard file (its records match their
/// digest). Anything else there is a user's file, refused before the run
/// (the journal's rule: never replace what the tool did not write).
pub fn check_shard_place(dir: &Path, k: usize, n: usize) -> Result<(), OutputError> {
    let path = dir.join(shard_name(k, n));
    if std::fs::symlink_metadata(&path).is_err() {
        return Ok(());
    }
    let sealed = path.is_file()
        && !path.is_symlink()
        && crate::files::read_bounded(&path, crate::files::MAX_RESULT_BYTES)
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
            .is_some_and(|v| {
                v.get("kind").is_some_and(serde_json::Value::is_string) && sealed(&v) == Some(true)
            });
    if sealed {
        Ok(())
    } else {
        Err(OutputError {
            path: path.display().to_string(),
            message: "it has the name of this shard's file but is not a gearchaos shard file (a JSON shard whose records match their digest), so nothing was run or touched; move it away or give another --out".into(),
        })
    }
}

/// Writes a shard file into `dir`, its records sealed by their digest.
pub fn write_shard<U: Serialize>(dir: &Path, mut s: ShardFile<U>) -> Result<PathBuf, OutputError> {
    super::create_dir(dir)?;
    s.digest = super::manifest::records_digest(&s.cells);
    let name = shard_name(s.shard, s.shards);
    write_json(dir, &name, &s)?;
    Ok(dir.join(name))
}

/// Whether a shard file's records match their digest (None: it has no
/// digest).
fn sealed(v: &serde_json::Value) -> Option<bool> {
    let digest = v.get("digest").and_then(serde_json::Value::as_str)?;
    Some(v.get("cells").map(super::manifest::value_digest).as_deref() == Some(digest))
}

/// Reads a shard file, checking the digest of its records.
fn read_shard<U: DeserializeOwned>(f: &Path) -> Result<ShardFile<U>, MergeError> {
    let v: serde_json::Value = read_json(f)?;
    let seal = sealed(&v);
    if seal != Some(true) {
        return Err(MergeError::Foreign {
            file: f.display().to_string(),
            message: if seal.is_none() {
                "no digest of its units' records (written by an older gearchaos?); run its shard again".into()
            } else {
                "its units' records do not match their digest: the shard file was edited or damaged; run its shard again".into()
            },
        });
    }
    serde_path_to_error::deserialize(v).map_err(|e| {
        MergeError::Read(ReadError {
            path: f.display().to_string(),
            line: None,
            message: format!("field `{}`: {}", e.path(), e.inner()),
        })
    })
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
fn checked<U: DeserializeOwned>(
    study: &Study,
    want: &str,
    dirs: &[PathBuf],
) -> Result<Vec<(PathBuf, ShardFile<U>)>, MergeError> {
    let files = find_shards(dirs);
    if files.is_empty() {
        return Err(MergeError::None(
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
        ));
    }
    let mut shards: Vec<(PathBuf, ShardFile<U>)> = vec![];
    for f in files {
        let s: ShardFile<U> = read_shard(&f)?;
        let foreign = |message: String| MergeError::Foreign {
            file: f.display().to_string(),
            message,
        };
        if s.shards == 0 || s.shards > MAX_SHARDS || s.shard == 0 || s.shard > s.shards {
            return Err(foreign(format!(
                "shard {} of {} is not a shard of a run; accepted: 1 <= shard <= shards <= {MAX_SHARDS}",
                s.shard, s.shards
            )));
        }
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

/// Every unit `0..units` exactly once, each accepted by `fits(unit,
/// record)`.
fn units<U>(
    shards: Vec<(PathBuf, ShardFile<U>)>,
    units: usize,
    fits: &dyn Fn(usize, &U) -> bool,
) -> Result<Vec<U>, MergeError> {
    let n = shards[0].1.shards;
    let mut cells: Vec<Option<U>> = (0..units).map(|_| None).collect();
    for (f, s) in shards {
        for (j, row) in s.cells {
            if j >= units || cells[j].is_some() || !fits(j, &row) {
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

/// The units `0..count` of the checked shards in `dirs` (fingerprint
/// `want`), each once, each accepted by `fits(unit, record)`.
pub fn merge_units<U: DeserializeOwned>(
    study: &Study,
    want: &str,
    dirs: &[PathBuf],
    count: usize,
    fits: &dyn Fn(usize, &U) -> bool,
) -> Result<Vec<U>, MergeError> {
    units(checked(study, want, dirs)?, count, fits)
}

/// The header of the first shard file in `dirs` (by path), or None when
/// there is none.
pub fn first_header(dirs: &[PathBuf]) -> Result<Option<ShardHeader>, ReadError> {
    match find_shards(dirs).first() {
        Some(f) => read_json(f).map(Some),
        None => Ok(None),
    }
}

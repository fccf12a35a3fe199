//! # The registry of analysis kinds
//!
//! Owns [`KINDS`], the one list of what gearchaos can run: each entry is a
//! [`Kind`] declared by its own module — its command line, the study
//! section it owns, how its options become study overrides, how a study
//! (with the options) becomes an [`Analysis`](super::exec::Analysis) to run,
//! and how a shard file of it is merged back. Everything else (the command
//! line, `run`, `merge`, `slurm`, the checks of a study's sections and
//! `analysis.kind`) reads this list. Adding a kind is one module here plus
//! one line in [`KINDS`].

mod basins;
mod certify;
mod continuation;
pub mod frf;
mod map;
mod optimise;
mod runup;
mod simulate;
mod sweep;

pub use basins::BasinOutcome;
pub use optimise::OptimiseOutcome;

use super::cli::{option_error, Args, CommandSpec};
use super::exec::Runnable;
use super::Error;
use crate::report::Part;
use crate::study::{ErrorKind, Override, Study, StudyError, STUDY_FIELDS};

/// A prepared run, or why it cannot be.
pub type Prepared = Result<Box<dyn Runnable>, Error>;

/// One kind of analysis (module docs).
pub struct Kind {
    /// Its command (`gearchaos NAME`) and the tag of its shard files.
    pub name: &'static str,
    /// The `analysis.kind` names of a study that `gearchaos run` runs as
    /// this kind (none: only its command runs it).
    pub study_kinds: &'static [&'static str],
    /// The study section it owns.
    pub section: Option<&'static str>,
    /// Its command line.
    pub command: fn() -> CommandSpec,
    /// The study overrides its options make (its `analysis.kind` first).
    pub overrides: fn(&Args) -> Result<Vec<Override>, StudyError>,
    /// Checks its section of any study that has one, so that a typo fails
    /// before anything runs.
    pub check: fn(&Study) -> Result<(), StudyError>,
    /// What to run, from a validated study and the command's options.
    pub prepare: fn(Study, &Args) -> Prepared,
    /// What a shard file of this kind ran, from the study loaded with the
    /// shard's overrides and the shard's task (for `merge`).
    pub from_shard: fn(Study, &serde_json::Value) -> Prepared,
    /// What its result sets contribute to the design report.
    pub report: &'static [&'static Part],
}

/// Every kind, in the order of help and of checks.
pub static KINDS: &[&Kind] = &[
    &simulate::KIND,
    &sweep::KIND,
    &map::KIND,
    &optimise::KIND,
    &continuation::KIND,
    &runup::KIND,
    &basins::KIND,
    &certify::KIND,
    &frf::KIND,
];

/// The report parts of every kind, in the registry's order.
pub fn report_parts() -> Vec<&'static Part> {
    KINDS
        .iter()
        .flat_map(|k| k.report.iter().copied())
        .collect()
}

/// The kind whose command is `name`.
pub fn by_name(name: &str) -> Option<&'static Kind> {
    KINDS.iter().copied().find(|k| k.name == name)
}

/// The kind `gearchaos run` runs for a study of `analysis.kind` `kind`.
pub fn for_study_kind(kind: &str) -> Option<&'static Kind> {
    KINDS
        .iter()
        .copied()
        .find(|k| k.study_kinds.contains(&kind))
}

/// Checks what the study layer leaves to the registry: every top-level
/// section belongs to a kind, every present section is valid, and
/// `analysis.kind` names a kind. Returns that kind.
pub fn validate(study: &Study) -> Result<&'static Kind, StudyError> {
    let sections: Vec<&str> = KINDS.iter().filter_map(|k| k.section).collect();
    for s in study.sections() {
        if !sections.contains(&s) {
            let expected: Vec<String> = STUDY_FIELDS
                .iter()
                .chain(&sections)
                .map(|f| format!("`{f}`"))
                .collect();
            return Err(study.error(
                s,
                ErrorKind::Schema(format!(
                    "unknown field `{s}`, expected one of {}",
                    expected.join(", ")
                )),
            ));
        }
    }
    for k in KINDS {
        (k.check)(study)?;
    }
    for_study_kind(&study.kind).ok_or_else(|| {
        let names: Vec<String> = KINDS
            .iter()
            .flat_map(|k| k.study_kinds.iter())
            .chain(&["suite"])
            .map(|n| format!("`{n}`"))
            .collect();
        study.error(
            "analysis.kind",
            ErrorKind::Schema(format!(
                "unknown variant `{}`, expected one of {} in `analysis.kind`",
                study.kind,
                names.join(", ")
            )),
        )
    })
}

/// A kind that has no section to check.
fn no_check(_: &Study) -> Result<(), StudyError> {
    Ok(())
}

/// A kind that does not run in shards: nothing to merge.
fn no_shards(study: Study, _: &serde_json::Value) -> Result<Box<dyn Runnable>, Error> {
    Err(Error::Input(format!(
        "{}: shards are of map, sweep, basin, certification and optimise-window runs; this study is none of them",
        study.file
    )))
}

/// The error of a study whose kind needs a section it does not have.
fn missing(study: &Study, section: &str, what: &str) -> StudyError {
    study.error(
        section,
        ErrorKind::Invalid(format!(
            "analysis.kind = \"{section}\" needs a [{section}] section ({what})"
        )),
    )
}

/// `--omega` / `--rpm` as overrides of the operating point.
fn speed_overrides(args: &Args) -> Result<Vec<Override>, StudyError> {
    use super::cli::opt_override;
    Ok(match (args.float("omega"), args.float("rpm")) {
        (Some(_), Some(_)) => {
            return Err(option_error(
                "--rpm",
                "give either --omega or --rpm, not both".into(),
            ))
        }
        (Some(w), None) => vec![opt_override(
            "operating.omega",
            toml::Value::Float(w),
            "--omega",
        )],
        (None, Some(r)) => vec![opt_override(
            "operating.pinion_speed_rpm",
            toml::Value::Float(r),
            "--rpm",
        )],
        (None, None) => vec![],
    })
}

/// The first failure of a run whose every point failed.
fn all_failed<'a>(
    mut points: impl Iterator<Item = &'a crate::sweep::PointOutcome>,
) -> Option<Error> {
    let mut n = 0;
    let mut first = None;
    for p in points.by_ref() {
        n += 1;
        match p {
            Ok(_) => return None,
            Err(e) if first.is_none() => first = Some(e.to_string()),
            Err(_) => {}
        }
    }
    first.map(|first| Error::AllFailed { points: n, first })
}

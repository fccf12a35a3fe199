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
mod boundaries;
mod calibrate;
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
use crate::model::ModelKind;
use crate::report::Part;
use crate::study::{ErrorKind, Override, Study, StudyError, STUDY_FIELDS};

/// A prepared run, or why it cannot be.
pub type Prepared = Result<Box<dyn Runnable>, Error>;

/// One kind of analysis (module docs).
pub struct Kind {
    /// Its command (`gearchaos NAME`) and the tag of its shard files.
    pub name: &'static str,
    /// The models it runs (`[model] kind`); a study of another model is
    /// refused before anything runs.
    pub models: &'static [ModelKind],
    /// Whether it starts where the study's `[initial]` says (simulate,
    /// sweeps, maps, run-ups); the others make their own starts, and a run
    /// of them with a stated `[initial]` says so.
    pub uses_initial: bool,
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
    /// before anything runs: in full for a run of this kind, for its keys
    /// and types (the raw section, read first) for any other run.
    pub check: fn(&Study) -> Result<(), StudyError>,
    /// What to run, from a validated study and the command's options.
    pub prepare: fn(Study, &Args) -> Prepared,
    /// What a shard file of this kind ran, from the study loaded with the
    /// shard's overrides and the shard's task (for `merge`).
    pub from_shard: fn(Study, &serde_json::Value) -> Prepared,
    /// What its result sets contribute to the design report.
    pub report: &'static [&'static Part],
}

/// Every model: a kind that reaches its model through the erased seam
/// ([`crate::study::case_model::model`]) runs them all (every kind today; a
/// kind that runs fewer lists them, and a study of another model is refused
/// by [`check_model`]).
const ALL_MODELS: &[ModelKind] = &ModelKind::ALL;

/// Every kind, in the order of help and of checks.
pub static KINDS: &[&Kind] = &[
    &simulate::KIND,
    &sweep::KIND,
    &map::KIND,
    &optimise::KIND,
    &continuation::KIND,
    &boundaries::KIND,
    &runup::KIND,
    &basins::KIND,
    &certify::KIND,
    &frf::KIND,
    &calibrate::KIND,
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
/// section belongs to a kind, `analysis.kind` names a kind, the section
/// that kind runs is valid in full, and every other section present has
/// only known keys of the right types ([`check_sections`]). Returns that
/// kind.
pub fn validate(study: &Study) -> Result<&'static Kind, StudyError> {
    let kind = for_study_kind(&study.kind);
    check_sections(study, kind).map_err(|e| match kind {
        Some(k) => with_option_hint(k, e),
        None => e,
    })?;
    let kind = kind.ok_or_else(|| study.error("analysis.kind", unknown_kind_error(&study.kind)))?;
    check_model(study, kind)?;
    Ok(kind)
}

/// A missing key that one of the kind's options also gives says so, for the
/// user of the command line who left the option out (`--to` without
/// `--from`).
fn with_option_hint(kind: &Kind, mut e: StudyError) -> StudyError {
    let Some(key) = e.location.key.clone() else {
        return e;
    };
    let message = match &mut e.kind {
        ErrorKind::Invalid(m) | ErrorKind::Schema(m) if m.starts_with("missing") => m,
        _ => return e,
    };
    let spec = (kind.command)();
    if let Some(a) = spec.args.iter().find(|a| a.key == Some(key.as_str())) {
        let (section, leaf) = key.rsplit_once('.').unwrap_or(("", &key));
        message.push_str(&format!(
            " (option `--{}`, or `{leaf}` in [{section}])",
            a.id
        ));
    }
    e
}

/// Refuses a study whose model the kind does not run, naming the kinds
/// that do.
pub fn check_model(study: &Study, kind: &Kind) -> Result<(), StudyError> {
    let model = study.case.model;
    if kind.models.contains(&model) {
        return Ok(());
    }
    let runs: Vec<&str> = KINDS
        .iter()
        .filter(|k| k.models.contains(&model))
        .map(|k| k.name)
        .collect();
    let key = if study.document().lookup("model.kind").is_some() {
        "model.kind"
    } else {
        "analysis.kind"
    };
    Err(study.error(
        key,
        ErrorKind::Invalid(format!(
            "`{}` does not run the {model} model (it runs: {}); the {model} model runs with: {}",
            kind.name,
            kind.models
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(", "),
            runs.join(", ")
        )),
    ))
}

/// As [`validate`] for a command that runs no section (`params`): the
/// sections' keys and types, and `analysis.kind` naming a kind.
pub fn validate_keys(study: &Study) -> Result<(), StudyError> {
    check_sections(study, None)?;
    match for_study_kind(&study.kind) {
        Some(_) => Ok(()),
        None => Err(study.error("analysis.kind", unknown_kind_error(&study.kind))),
    }
}

/// The sections of a study, checked for a run of `run` (None: a run of no
/// section, such as `params`): every top-level section belongs to a kind;
/// the section `run` runs is validated in full; every other section present
/// is checked for its keys and their types only (so a typo anywhere is
/// caught, while a section that this run does not run need not be complete
/// nor in range: `simulate --set sweep.points=5` runs).
pub fn check_sections(study: &Study, run: Option<&Kind>) -> Result<(), StudyError> {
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
        let runs = run.is_some_and(|r| std::ptr::eq(r, *k));
        match (k.check)(study) {
            // A section this run does not run: its keys and types only
            // (every kind reads its raw section first, so these come
            // before any check of values).
            Err(e) if !runs && !matches!(e.kind, ErrorKind::Schema(_)) => {}
            r => r?,
        }
    }
    Ok(())
}

/// What is wrong with an `analysis.kind` that names no kind.
fn unknown_kind_error(kind: &str) -> ErrorKind {
    let names: Vec<String> = KINDS
        .iter()
        .flat_map(|k| k.study_kinds.iter())
        .chain(&["suite"])
        .map(|n| format!("`{n}`"))
        .collect();
    ErrorKind::Schema(format!(
        "unknown variant `{kind}`, expected one of {} in `analysis.kind`",
        names.join(", ")
    ))
}

/// Refuses an override of `analysis.kind` (a `--set`) that names no kind,
/// as `run` does, also where a command then sets the kind itself.
pub fn check_kind_override(o: &Override) -> Result<(), StudyError> {
    if o.key != "analysis.kind" {
        return Ok(());
    }
    let at = |kind: ErrorKind| StudyError {
        location: Box::new(crate::study::Location {
            origin: crate::study::Origin::Override {
                label: o.label.clone(),
            },
            key: Some("analysis.kind".into()),
        }),
        kind,
    };
    match o.value.as_str() {
        Some(k) if for_study_kind(k).is_some() => Ok(()),
        Some("suite") => Err(at(ErrorKind::Invalid(
            "a suite is a file of its own (`analysis.kind = \"suite\"` with `[suite] studies = [...]`, run with `gearchaos run`); it cannot be set with an override".into(),
        ))),
        Some(k) => Err(at(unknown_kind_error(k))),
        None => Err(at(unknown_kind_error(&o.value.to_string()))),
    }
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
            "this run needs a [{section}] section ({what}), and the study has none"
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

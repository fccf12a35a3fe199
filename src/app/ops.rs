//! # Requests: a command and its arguments, executed
//!
//! Owns the one entry point of every front end, [`execute`]: a command of
//! the registry runs its kind in the mode its options ask for (whole,
//! `--resume`, `--shard K/N`); the operations over kinds — `run` (what the
//! study declares, then the report; suites), `merge`, `slurm`, `report`,
//! `params` — are written once here for every kind. Console text goes to
//! the [`Progress`] observer; nothing here prints.

use super::cli::{
    out_args, parse_shard, set_overrides, study_args, ArgSpec, Args, CommandSpec, ValueKind,
};
use super::exec::{check_resources, Mode, Runnable};
use super::kinds::{self, Kind};
use super::staging::{check_out, default_out, final_name, lock_out, staged, study_inputs, Input};
use super::Error;
use crate::progress::{Buffered, NoBar, Progress};
use crate::study::suite::is_suite;
use crate::study::{Document, ErrorKind, Override, Study, StudyError, Suite};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// A command and the arguments a front end parsed for it.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// The command (`sweep`, `run`, ...).
    pub command: String,
    /// Its arguments.
    pub args: Args,
}

/// Every command: the operations and the registry's kinds, in help order.
pub fn commands() -> Vec<CommandSpec> {
    let mut out = vec![params_command()];
    out.extend(kinds::KINDS.iter().map(|k| (k.command)()));
    out.extend([
        run_command(),
        report_command(),
        merge_command(),
        slurm_command(),
    ]);
    out
}

/// Executes a request: console text and staging folders go to `progress`.
pub fn execute(req: &Request, progress: &dyn Progress) -> Result<(), Error> {
    let args = &req.args;
    match req.command.as_str() {
        "params" => params(args, progress),
        "run" => run(args, progress),
        "report" => report(args, progress),
        "merge" => merge(args, progress),
        "slurm" => slurm(args, progress),
        name => match kinds::by_name(name) {
            Some(kind) => analysis(kind, args, progress),
            None => Err(Error::Input(format!("`{name}` is not a command"))),
        },
    }
}

/// What a study file holds, validated: a study of a kind, or a suite.
#[derive(Debug, Clone)]
pub enum Loaded {
    /// One study (its kind's settings valid).
    Study(Box<Study>),
    /// A suite and the overrides for every member.
    Suite(Suite, Vec<Override>),
}

/// Loads `path` with `overrides` and validates everything it declares:
/// the study, what its `analysis.kind` needs (that kind's section in full)
/// and the keys and types of every other analysis section present (so a
/// typo fails before anything runs; see [`kinds::check_sections`]).
pub fn load(path: &Path, overrides: &[Override]) -> Result<Loaded, Error> {
    let doc = Document::load(path)?;
    if is_suite(&doc) {
        return Ok(Loaded::Suite(
            Suite::from_document(&doc)?,
            overrides.to_vec(),
        ));
    }
    let study = Study::from_document(doc, overrides)?;
    prepare(study.clone(), &Args::new())?;
    Ok(Loaded::Study(Box::new(study)))
}

/// A validated study's kind (its sections and `analysis.kind` checked
/// against the registry), prepared to run with the command's `args`.
pub fn prepare(study: Study, args: &Args) -> Result<Box<dyn Runnable>, Error> {
    let kind = kinds::validate(&study)?;
    (kind.prepare)(study, args)
}

/// The study of a command: the file with `--set` and the command's own
/// overrides, validated with its sections and kind.
fn load_study(args: &Args, options: Vec<Override>) -> Result<(Study, &'static Kind), Error> {
    let path = args
        .study()
        .ok_or_else(|| Error::Input("no study file given".into()))?;
    let mut ov = set_overrides(args)?;
    for o in &ov {
        kinds::check_kind_override(o)?;
    }
    ov.extend(options);
    let study = Study::from_document(Document::load(path)?, &ov)?;
    let kind = kinds::validate(&study)?;
    Ok((study, kind))
}

/// A stated `[initial]` that the kind does not use is said, not silently
/// ignored (its result still records the study's `[initial]`).
fn note_initial(kind: &Kind, study: &Study, progress: &dyn Progress) {
    if !kind.uses_initial && study.case.initial != crate::analysis::InitialState::Equilibrium {
        progress.note(&format!(
            "note: `[initial]` does not apply to {}: it makes its own starts (the recorded `parameters.initial` is the study's, unused here)\n",
            kind.name
        ));
    }
}

/// The output folder: `--out`, else the run's own default.
fn out_dir(args: &Args, r: &dyn Runnable) -> PathBuf {
    args.path("out")
        .map(Path::to_path_buf)
        .unwrap_or_else(|| r.default_out())
}

/// The inputs of a command that its output folder must not be or contain:
/// the study file with its `extends` chain and every other path option
/// (`--from-search`, ...).
fn inputs(spec: &CommandSpec, args: &Args) -> Vec<Input> {
    let mut out = args.study().map(study_inputs).unwrap_or_default();
    for a in &spec.args {
        if a.id == "out" || a.id == "study" {
            continue;
        }
        let given: Vec<PathBuf> = match a.kind {
            ValueKind::Path => args.path(a.id).map(Path::to_path_buf).into_iter().collect(),
            ValueKind::Paths => args.paths(a.id).to_vec(),
            _ => vec![],
        };
        out.extend(given.into_iter().map(|p| (p, format!("given as {}", a.id))));
    }
    out
}

/// A kind's own command, in the mode its options ask for.
fn analysis(kind: &Kind, args: &Args, progress: &dyn Progress) -> Result<(), Error> {
    let (study, _) = load_study(args, (kind.overrides)(args)?)?;
    note_initial(kind, &study, progress);
    let r = (kind.prepare)(study, args)?;
    let out = out_dir(args, r.as_ref());
    let quiet = NoBar(progress);
    let p: &dyn Progress = if args.quiet() { &quiet } else { progress };
    let resume = args.flag("resume");
    let mode = match args.text("shard") {
        Some(s) => {
            let (k, n) = parse_shard(s)?;
            Mode::Shard { k, n, resume }
        }
        None => Mode::Whole {
            resume,
            report: false,
        },
    };
    let shard = match mode {
        Mode::Whole { .. } => {
            check_out(&out, &inputs(&(kind.command)(), args), p)?;
            None
        }
        Mode::Shard { k, n, .. } => {
            super::staging::check_shard_out(&out)?;
            Some((k, n))
        }
        Mode::Merge { .. } => {
            super::staging::check_shard_out(&out)?;
            None
        }
    };
    check_resources(r.as_ref(), args.float("max-memory"), p)?;
    let _lock = lock_out(&out, shard)?;
    r.run(mode, &out, p)
}

fn params_command() -> CommandSpec {
    let mut args = study_args();
    args.push(ArgSpec::flag("json", "Print JSON instead of text."));
    CommandSpec {
        name: "params",
        about: "Physical and dimensionless parameters of a study.",
        args,
    }
}

/// `params`: the physical and dimensionless parameters of a study.
fn params(args: &Args, progress: &dyn Progress) -> Result<(), Error> {
    let path = args
        .study()
        .ok_or_else(|| Error::Input("no study file given".into()))?;
    let ov = set_overrides(args)?;
    for o in &ov {
        kinds::check_kind_override(o)?;
    }
    let study = Study::from_document(Document::load(path)?, &ov)?;
    // `params` runs no section: their keys are checked, not their values.
    kinds::validate_keys(&study)?;
    let p = crate::params::ParamsReport::new(&study);
    if args.flag("json") {
        progress.say(&format!(
            "{}\n",
            serde_json::to_string_pretty(&p).expect("a parameter report serialises")
        ));
    } else {
        progress.say(&p.human());
    }
    Ok(())
}

fn report_command() -> CommandSpec {
    CommandSpec {
        name: "report",
        about: "Write report.html and report.md from the results in DIR (and its sub-folders).",
        args: vec![
            ArgSpec::positional("dir", ValueKind::Path, "Results folder."),
            pdf_arg(),
        ],
    }
}

/// `--pdf`: report.pdf printed by headless Chromium.
fn pdf_arg() -> ArgSpec {
    ArgSpec::flag(
        "pdf",
        "Also write report.pdf (report.html printed by headless Chromium: A4, a page per section, page numbers; the browser is found on PATH or named by GEARCHAOS_CHROMIUM).",
    )
}

/// The browser for `--pdf`, looked for before any work so that a missing
/// one fails fast.
fn pdf_browser(args: &Args) -> Result<Option<std::path::PathBuf>, Error> {
    if args.flag("pdf") {
        Ok(Some(crate::report::pdf::find_chromium()?))
    } else {
        Ok(None)
    }
}

/// Prints `dir/report.html` to `dir/report.pdf` when `--pdf` asked for it.
fn print_pdf(dir: &Path, browser: Option<&Path>, progress: &dyn Progress) -> Result<(), Error> {
    if let Some(b) = browser {
        let pdf = crate::report::pdf::write_pdf(dir, b)?;
        progress.say(&format!("  report.pdf: {}\n", pdf.display()));
    }
    Ok(())
}

/// `report DIR`: the design report of the result sets in a folder.
fn report(args: &Args, progress: &dyn Progress) -> Result<(), Error> {
    let dir = args
        .path("dir")
        .ok_or_else(|| Error::Input("no results folder given".into()))?;
    if !dir.is_dir() {
        let what = if std::fs::symlink_metadata(dir).is_ok() {
            "not a folder"
        } else {
            "no such results folder"
        };
        return Err(Error::Input(format!(
            "{}: {what} (give the folder a run wrote, e.g. results/seed)",
            dir.display()
        )));
    }
    let browser = pdf_browser(args)?;
    let r = crate::report::write_report(dir, &kinds::report_parts())?;
    progress.say(&format!(
        "{}: report.html and report.md in {} ({} sections)\n",
        r.title,
        dir.display(),
        r.sections.len()
    ));
    print_pdf(dir, browser.as_deref(), progress)
}

fn run_command() -> CommandSpec {
    let mut args = study_args();
    args.extend(out_args());
    args.push(ArgSpec::flag(
        "resume",
        "Take what the journal of an interrupted run holds (map, sweep, basins, certify, optimise studies; a suite keeps no journal).",
    ));
    args.push(pdf_arg());
    CommandSpec {
        name: "run",
        about: "Run whatever the study declares (`analysis.kind`: simulate, sweep, map, optimise, continuation, runup, suite), then the report.",
        args,
    }
}

/// `run STUDY`: what the study declares, then the report; a suite runs
/// every member into one folder with one report.
fn run(args: &Args, progress: &dyn Progress) -> Result<(), Error> {
    let path = args
        .study()
        .ok_or_else(|| Error::Input("no study file given".into()))?;
    let quiet = NoBar(progress);
    let p: &dyn Progress = if args.quiet() { &quiet } else { progress };
    let doc = Document::load(path)?;
    if is_suite(&doc) {
        let suite = Suite::from_document(&doc)?;
        if args.flag("resume") {
            return Err(Error::Input(format!(
                "{}: a suite keeps no journal, so there is nothing to --resume; run it again without",
                suite.file
            )));
        }
        let out = args
            .path("out")
            .map(Path::to_path_buf)
            .unwrap_or_else(|| default_out(&suite.name));
        let browser = pdf_browser(args)?;
        run_suite(&suite, &set_overrides(args)?, &out, p)?;
        return print_pdf(&out, browser.as_deref(), p);
    }
    let (study, kind) = load_study(args, vec![])?;
    note_initial(kind, &study, p);
    let r = (kind.prepare)(study, &Args::new())?;
    let out = out_dir(args, r.as_ref());
    check_out(&out, &study_inputs(path), p)?;
    check_resources(r.as_ref(), args.float("max-memory"), p)?;
    let browser = pdf_browser(args)?;
    let _lock = lock_out(&out, None)?;
    r.run(
        Mode::Whole {
            resume: args.flag("resume"),
            report: true,
        },
        &out,
        p,
    )?;
    print_pdf(&out, browser.as_deref(), p)
}

/// Every member of a suite run into `out/<member>/`, then one report, all
/// as one result set. Members with the same output folder are an error.
fn run_suite(
    suite: &Suite,
    overrides: &[Override],
    out: &Path,
    progress: &dyn Progress,
) -> Result<(), Error> {
    // Validate every member before running any, so a typo fails fast.
    let mut members: Vec<(String, Box<dyn Runnable>)> = vec![];
    for p in &suite.studies {
        let doc = Document::load(p)?;
        if is_suite(&doc) {
            return Err(StudyError::of_file(
                &suite.file,
                ErrorKind::Invalid(format!(
                    "key `suite.studies`: `{}` is itself a suite; a suite lists studies, not suites",
                    doc.file()
                )),
            )
            .into());
        }
        let study = Study::from_document(doc, overrides)?;
        let r = prepare(study, &Args::new())?;
        let folder = super::folder_name(&r.study().name);
        if let Some((_, other)) = members.iter().find(|(f, _)| *f == folder) {
            return Err(StudyError::of_file(
                &suite.file,
                ErrorKind::Invalid(format!(
                    "key `suite.studies`: `{}` and `{}` both write into `{folder}/` (the same study name); give each member its own `name`",
                    r.study().file,
                    other.study().file
                )),
            )
            .into());
        }
        members.push((folder, r));
    }
    let mut inputs = study_inputs(Path::new(&suite.file));
    for p in &suite.studies {
        inputs.extend(study_inputs(p));
    }
    check_out(out, &inputs, progress)?;
    let _lock = lock_out(out, None)?;
    let report = staged(out, "suite", progress, |dir| {
        // The members run side by side: one that runs on one thread for a
        // while (a continuation, a run-up's longest ramp) leaves the other
        // core to the next member's points. Each member's results are those
        // of it run alone (thread-count independent); its console text is
        // kept and printed in the suite's order, and the first member that
        // fails (in that order) is the suite's error.
        progress.begin(members.len() as u64, "studies");
        let done: Vec<(Result<String, Error>, String, Vec<String>)> = members
            .par_iter()
            .with_max_len(1)
            .map(|(folder, r)| {
                let member = dir.join(folder);
                let kept = Buffered::new(progress);
                let res = r
                    .run_into(&member, &out.join(folder), &kept)
                    .and_then(|text| {
                        // Each member is a result set of its own.
                        crate::results::manifest::write_marker(&member, r.kind())?;
                        Ok(text)
                    });
                progress.tick();
                let (said, notes) = kept.into_parts();
                (res, said, notes)
            })
            .collect();
        progress.end();
        for ((_, r), (res, said, notes)) in members.iter().zip(done) {
            for n in &notes {
                progress.note(n);
            }
            progress.say(&said);
            let text = res?;
            progress.say(&format!("== {} ({})\n", r.study().name, r.study().file));
            progress.say(&text);
        }
        Ok(crate::report::write_report_as(
            dir,
            &final_name(out),
            &kinds::report_parts(),
        )?)
    })?;
    progress.say(&format!(
        "{}: {}\n",
        report.title,
        out.join("report.html").display()
    ));
    Ok(())
}

fn merge_command() -> CommandSpec {
    let mut args = study_args();
    args.push(ArgSpec::positional(
        "shards",
        ValueKind::Paths,
        "Folders holding shard files (or the files).",
    ));
    args.extend(out_args());
    CommandSpec {
        name: "merge",
        about: "Merge the shard files of a run in shards (`--shard K/N`) into the files one machine writes.",
        args,
    }
}

/// `merge STUDY DIR...`: the shard files of any kind into the files of one
/// run. The study is loaded with the overrides the shards ran with (their
/// axes given as options), and every shard's fingerprint must then match.
fn merge(args: &Args, progress: &dyn Progress) -> Result<(), Error> {
    let dirs = args.paths("shards");
    let Some(header) = crate::results::shard::first_header(dirs)
        .map_err(crate::results::shard::MergeError::from)?
    else {
        return Err(crate::results::shard::MergeError::None(
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
        )
        .into());
    };
    let kind = kinds::by_name(&header.kind).ok_or_else(|| {
        Error::Input(format!(
            "the shards are of a `{}` run, which this version does not know",
            header.kind
        ))
    })?;
    let set = args.texts("set");
    let opts = header
        .overrides
        .iter()
        .filter(|o| !set.contains(o))
        .map(|o| Override::parse_labelled(o, "the shard files' overrides"))
        .collect::<Result<Vec<_>, _>>()?;
    // The shards' settings are what they computed with: a `--set` of one of
    // their keys to another value cannot change it, and is refused rather
    // than silently ignored.
    for given in set {
        let g = Override::parse(given)?;
        if let Some(o) = opts.iter().find(|o| o.key == g.key && o.value != g.value) {
            let number = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64));
            let same = matches!((number(&o.value), number(&g.value)), (Some(a), Some(b)) if a.to_bits() == b.to_bits());
            return Err(Error::Input(if same {
                format!(
                    "`--set {given}`: the shards ran with `{}`, the same number written otherwise; a merge takes the shards' settings: leave this `--set` out, or write it as the shards did",
                    o.spec()
                )
            } else {
                format!(
                    "`--set {given}`: the shards ran with `{}`, and a merge cannot change what they computed; merge without this `--set` (the shards' value is used), or run the shards again with it",
                    o.spec()
                )
            }));
        }
    }
    // A study that cannot take the shards' settings is most likely not the
    // study they ran with: say what the shards are.
    let of = |e: Error| {
        match e {
        Error::Study(e) => Error::Input(format!(
            "the shards are of a `{}` run of study `{}`, and this study cannot take their settings ({e}); merge them with the study file they ran with",
            header.kind, header.study
        )),
        other => other,
    }
    };
    let (study, _) = load_study(args, opts).map_err(of)?;
    let r = (kind.from_shard)(study, &header.task).map_err(of)?;
    let out = out_dir(args, r.as_ref());
    let mut inputs = args.study().map(study_inputs).unwrap_or_default();
    inputs.extend(
        dirs.iter()
            .map(|d| (d.clone(), "shards being merged".to_string())),
    );
    check_out(&out, &inputs, progress)?;
    let _lock = lock_out(&out, None)?;
    r.run(Mode::Merge { dirs }, &out, &NoBar(progress))
}

fn slurm_command() -> CommandSpec {
    let mut args = study_args();
    args.extend([
        ArgSpec::new(
            "shards",
            ValueKind::Count,
            "Number of shards (array tasks).",
        )
        .required(),
        ArgSpec::text("partition", "Slurm partition."),
        ArgSpec::text(
            "time",
            "Time limit per task (Slurm syntax, e.g. 01:00:00).",
        )
        .default("01:00:00"),
        ArgSpec::new(
            "cpus-per-task",
            ValueKind::Count,
            "CPUs per task (RAYON_NUM_THREADS follows the allocation).",
        )
        .default("1"),
        ArgSpec::new(
            "out",
            ValueKind::Path,
            "Run folder: scripts in OUT/slurm, shards in OUT/shards, the merged results in OUT/result.",
        ),
        ArgSpec::flag(
            "submit",
            "Submit with sbatch (the array, then the merge with afterok).",
        ),
        ArgSpec::text(
            "basins",
            "Run a basin study in shards instead: the `basins` options, as one word list (values without spaces), e.g. \"--x rpm:2000:6000:41 --starts 64\".",
        )
        .value_name("OPTIONS")
        .hyphen_values(),
        ArgSpec::text(
            "certify",
            "Run the certification of a robust design in shards instead: the `certify` options, as one word list, e.g. \"--design total_backlash=500 --factor 4\".",
        )
        .value_name("OPTIONS")
        .hyphen_values()
        .conflicts_with("basins"),
    ]);
    CommandSpec {
        name: "slurm",
        about: "Write (and with --submit, submit) a Slurm job array that runs a study in shards, and its merge job.",
        args,
    }
}

/// `slurm STUDY --shards N`: the job-array scripts of a run in shards
/// (a map, sweep or plain optimise study; a basin study or certification
/// given as options), and with `--submit` their submission.
fn slurm(args: &Args, progress: &dyn Progress) -> Result<(), Error> {
    let (study, kind) = load_study(args, vec![])?;
    let r = (kind.prepare)(study, &Args::new())?;
    let dir = out_dir(args, r.as_ref());
    let adir = std::path::absolute(&dir).map_err(|e| {
        super::staging::out_err(&dir, format!("cannot make the path absolute: {e}"))
    })?;
    let stages = if let Some(b) = args.text("basins") {
        task_words(args, "basins", b)?
    } else if let Some(c) = args.text("certify") {
        task_words(args, "certify", c)?
    } else {
        r.slurm(&adir).ok_or_else(|| {
            Error::Input(format!(
                "{}: the Slurm array runs map (2-D or 3-D), sweep and (plain) optimise studies in shards, a basin study with --basins, a certification with --certify; this study is none of them",
                r.study().file
            ))
        })?
    };
    let study_path = args.study().expect("loaded");
    super::staging::check_run_folder(&dir, &study_inputs(study_path))?;
    let exe = std::env::current_exe()
        .map_err(|e| Error::Slurm(format!("cannot find this executable: {e}")))?;
    let scripts = super::slurm::write_scripts(&super::slurm::Plan {
        command: stages.command,
        extra: stages.extra,
        pre: stages.pre,
        exe,
        study: std::fs::canonicalize(study_path)
            .map_err(|e| Error::Input(format!("{}: {e}", study_path.display())))?,
        set: args.texts("set").to_vec(),
        shards: args.count("shards").unwrap_or(0),
        partition: args.text("partition").map(String::from),
        time: args.text("time").unwrap_or("01:00:00").to_string(),
        cpus_per_task: args.count("cpus-per-task").unwrap_or(1),
        dir: adir,
    })?;
    progress.say(&format!("{}\n", scripts.command));
    if args.flag("submit") {
        let id = super::slurm::submit(&scripts)?;
        progress.say(&format!("submitted: {id}\n"));
    }
    Ok(())
}

/// Options the Slurm scripts give every array task themselves.
const SLURM_SETS: [&str; 5] = ["out", "shard", "resume", "quiet", "set"];

/// The array tasks of `slurm --basins` / `--certify`: the command's
/// options `text` parsed as its command line parses them (refusing the
/// ones the scripts set) and the run prepared from the study with them,
/// so what every task would refuse is refused now (exit status 2) instead
/// of in each task of the array.
fn task_words(
    args: &Args,
    name: &'static str,
    text: &str,
) -> Result<super::exec::SlurmStages, Error> {
    let option = format!("--{name}");
    let kind = kinds::by_name(name).ok_or_else(|| Error::Input(format!("no `{name}` kind")))?;
    let spec = (kind.command)();
    let mut task = super::cli::parse_words(
        &spec,
        &option,
        text,
        &SLURM_SETS,
        "is set by the Slurm scripts (the run folder, each task's shard, --resume and --quiet; give --set to `slurm` itself, which passes it to every task and the merge)",
    )?;
    for id in ["study", "set"] {
        if let Some(v) = args.get(id) {
            task.set(id, v.clone());
        }
    }
    let within = |e: Error| match e {
        Error::Study(e) => Error::Input(format!(
            "option `{option}` (the `{name}` options of every array task): {e}"
        )),
        other => other,
    };
    let overrides = (kind.overrides)(&task).map_err(|e| within(e.into()))?;
    let (study, _) = load_study(&task, overrides).map_err(within)?;
    (kind.prepare)(study, &task).map_err(within)?;
    Ok(super::exec::SlurmStages {
        command: name,
        extra: text.split_whitespace().map(String::from).collect(),
        pre: None,
    })
}

/// The declared arguments of `command`, if it is one.
pub fn command(name: &str) -> Option<CommandSpec> {
    commands().into_iter().find(|c| c.name == name)
}

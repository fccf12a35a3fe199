//! # Slurm job arrays
//!
//! Owns the scripts of a sharded run on a Slurm cluster (`gearchaos
//! slurm`): one array task per shard (`RAYON_NUM_THREADS` from the
//! allocation), a merge job that depends on the whole array (`afterok`),
//! an optional first stage the array depends on, and the `sbatch`
//! commands. The scripts call the gearchaos executable. Tasks run with
//! `--resume` and are requeueable, so a pre-empted or requeued task
//! continues from its shard's journal instead of starting over.

use super::cli::{option_error, MAX_SHARDS};
use super::staging::SLURM_KIND;
use super::Error;
use crate::results::manifest;
use crate::results::OutputError;
use crate::study::StudyError;
use std::path::{Path, PathBuf};

/// Most CPUs one task may ask for: more than any node has today (a task
/// runs on one node), so a larger value is a typo, refused before a job
/// waits in the queue for a node that cannot exist.
pub const MAX_CPUS_PER_TASK: usize = 4096;

/// What to write.
pub struct Plan {
    /// The sharded command: `map`, `sweep`, `basins` or `certify`.
    pub command: &'static str,
    /// Options of the sharded command after the study (the basin task).
    pub extra: Vec<String>,
    /// A first stage the array depends on (`afterok`): its options after
    /// the command and study (the optimiser's search: `--search-only`).
    pub pre: Option<Vec<String>>,
    /// This executable (absolute).
    pub exe: PathBuf,
    /// The study file (absolute).
    pub study: PathBuf,
    /// `--set` overrides, passed on to every task and the merge.
    pub set: Vec<String>,
    /// Shards (array tasks).
    pub shards: usize,
    /// Partition.
    pub partition: Option<String>,
    /// Time limit per task.
    pub time: String,
    /// CPUs per task.
    pub cpus_per_task: usize,
    /// Run folder (absolute).
    pub dir: PathBuf,
}

/// The written scripts.
pub struct Scripts {
    /// The first-stage script the array depends on, if any.
    pub pre: Option<PathBuf>,
    /// The array script.
    pub array: PathBuf,
    /// The merge script.
    pub merge: PathBuf,
    /// The shell command that submits both.
    pub command: String,
}

/// Single-quoted for sh.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

fn q(p: &Path) -> String {
    quote(&p.display().to_string())
}

/// The accepted forms of `--time`, for messages.
const TIME_FORMS: &str = "minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS in whole numbers (after a colon minutes and seconds 0-59, after a day hours 0-23; 0 is no limit), e.g. 90, 01:30:00 or 2-12:00:00";

/// Checks a time limit against Slurm's forms ([`TIME_FORMS`]): nothing
/// else reaches `#SBATCH --time=` (no word such as `forever`, no blank,
/// no control character).
pub fn check_time(t: &str) -> Result<(), Error> {
    let bad = || {
        option_error(
            "--time",
            format!("`{t}` is not a Slurm time limit; accepted: {TIME_FORMS}"),
        )
    };
    // A field: 1 to 8 digits (no sign, no blank), at most `max`.
    let field = |f: &str, max: Option<u64>| -> Result<(), StudyError> {
        if f.is_empty() || f.len() > 8 || !f.bytes().all(|b| b.is_ascii_digit()) {
            return Err(bad());
        }
        let v: u64 = f.parse().map_err(|_| bad())?;
        match max {
            Some(m) if v > m => Err(bad()),
            _ => Ok(()),
        }
    };
    let check = || -> Result<(), StudyError> {
        match t.split_once('-') {
            Some((days, rest)) => {
                field(days, None)?;
                let parts: Vec<&str> = rest.split(':').collect();
                if parts.len() > 3 {
                    return Err(bad());
                }
                field(parts[0], Some(23))?;
                for f in &parts[1..] {
                    field(f, Some(59))?;
                }
            }
            None => {
                let parts: Vec<&str> = t.split(':').collect();
                match parts.len() {
                    1 => field(parts[0], None)?,
                    2 => {
                        field(parts[0], None)?;
                        field(parts[1], Some(59))?;
                    }
                    3 => {
                        field(parts[0], None)?;
                        field(parts[1], Some(59))?;
                        field(parts[2], Some(59))?;
                    }
                    _ => return Err(bad()),
                }
            }
        }
        Ok(())
    };
    check().map_err(Error::from)
}

/// Checks a partition: one or more names separated by commas, each of
/// letters, digits, `_`, `-` and `.` (so nothing adds an `#SBATCH`
/// option or a line).
pub fn check_partition(part: &str) -> Result<(), Error> {
    let name = |n: &str| {
        !n.is_empty()
            && n.len() <= 64
            && n.bytes()
                .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'.'))
    };
    if part.len() <= 1024 && part.split(',').all(name) {
        return Ok(());
    }
    Err(option_error(
        "--partition",
        format!(
            "`{part}` is not a partition name; accepted: one or more partition names separated by commas, each of 1 to 64 letters, digits, `_`, `-` and `.` (no blank or control character), e.g. batch or short,long"
        ),
    )
    .into())
}

/// Refuses a value with a control character (a newline, CR, tab, ...):
/// none reaches a script.
fn no_controls(option: &str, what: &str, v: &str) -> Result<(), Error> {
    if v.chars().any(char::is_control) {
        return Err(option_error(
            option,
            format!(
                "{what} `{v}` has a control character (a newline, carriage return, tab, ...); accepted: text without control characters, since it is written into the sbatch scripts"
            ),
        )
        .into());
    }
    Ok(())
}

/// Characters the run folder may not have: it is written unquoted into
/// `#SBATCH --output=`, which sbatch splits at blanks and where `%` starts
/// a file-name pattern (and quotes and `\` change how it is read).
const NOT_IN_OUTPUT: [char; 4] = ['%', '"', '\'', '\\'];

/// Checks the run folder (absolute) that `#SBATCH --output=` names.
fn check_run_dir(dir: &Path) -> Result<(), Error> {
    let d = dir.display().to_string();
    no_controls("--out", "the run folder", &d)?;
    if let Some(c) = d
        .chars()
        .find(|c| c.is_whitespace() || NOT_IN_OUTPUT.contains(c))
    {
        let what = if c.is_whitespace() {
            "a blank".to_string()
        } else {
            format!("`{c}`")
        };
        return Err(option_error(
            "--out",
            format!(
                "the run folder `{d}` has {what}; accepted: a folder path (the default is results/<study name>) without blanks, `%`, quotes, `\\` or control characters, since the Slurm log files are named in `#SBATCH --output=`, which sbatch splits at blanks and where `%` starts a file-name pattern; give another --out"
            ),
        )
        .into());
    }
    Ok(())
}

/// Checks every value that reaches the scripts before anything is written.
fn check_plan(p: &Plan) -> Result<(), Error> {
    if p.shards == 0 || p.shards > MAX_SHARDS {
        return Err(option_error(
            "--shards",
            format!(
                "{} is out of range; accepted: whole number 1 <= value <= {MAX_SHARDS}",
                p.shards
            ),
        )
        .into());
    }
    if !(1..=MAX_CPUS_PER_TASK).contains(&p.cpus_per_task) {
        return Err(option_error(
            "--cpus-per-task",
            format!(
                "{} is out of range; accepted: whole number 1 <= value <= {MAX_CPUS_PER_TASK}",
                p.cpus_per_task
            ),
        )
        .into());
    }
    if let Some(part) = &p.partition {
        check_partition(part)?;
    }
    check_time(&p.time)?;
    check_run_dir(&p.dir)?;
    for (path, what) in [(&p.study, "the study file"), (&p.exe, "this executable")] {
        let shown = path.display().to_string();
        if shown.chars().any(char::is_control) {
            return Err(Error::Input(format!(
                "{shown}: the path of {what} has a control character (a newline, carriage return, tab, ...); accepted: a path without control characters, since it is written into the sbatch scripts"
            )));
        }
    }
    for s in &p.set {
        no_controls("--set", "the override", s)?;
    }
    for w in p.extra.iter().chain(p.pre.iter().flatten()) {
        no_controls("--basins / --certify", "the word", w)?;
    }
    Ok(())
}

/// Writes `dir/slurm/array.sbatch` and `dir/slurm/merge.sbatch`, after
/// checking every value that reaches them ([`check_plan`]).
pub fn write_scripts(p: &Plan) -> Result<Scripts, Error> {
    check_plan(p)?;
    let sdir = p.dir.join("slurm");
    let io = |f: &Path| {
        let f = f.display().to_string();
        move |e: std::io::Error| {
            Error::Output(OutputError {
                path: f,
                message: e.to_string(),
            })
        }
    };
    let names: &[&str] = if p.pre.is_some() {
        &["array.sbatch", "merge.sbatch", "first.sbatch"]
    } else {
        &["array.sbatch", "merge.sbatch"]
    };
    check_script_places(&p.dir, names)?;
    std::fs::create_dir_all(&sdir).map_err(io(&sdir))?;
    let sets: String = p
        .set
        .iter()
        .map(|s| format!(" --set {}", quote(s)))
        .collect();
    let extra: String = p.extra.iter().map(|a| format!(" {}", quote(a))).collect();
    let part = p
        .partition
        .as_ref()
        .map(|x| format!("#SBATCH --partition={x}\n"))
        .unwrap_or_default();
    let head = |name: &str, log: &str| {
        format!(
            "#!/bin/sh\n#SBATCH --job-name={name}\n{part}#SBATCH --time={}\n#SBATCH --output={}\n",
            p.time,
            p.dir.join("slurm").join(log).display()
        )
    };
    let array = format!(
        "{}#SBATCH --array=1-{n}\n#SBATCH --cpus-per-task={c}\n#SBATCH --ntasks=1\n#SBATCH --requeue\nset -eu\nexport RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{c}}}\"\nexec {exe} {cmd} {study}{sets}{extra} --quiet --shard \"$SLURM_ARRAY_TASK_ID/{n}\" --resume --out {shards}\n",
        head("gearchaos-shards", "shard-%a.log"),
        n = p.shards,
        c = p.cpus_per_task,
        cmd = p.command,
        exe = q(&p.exe),
        study = q(&p.study),
        shards = q(&p.dir.join("shards")),
    );
    let merge = format!(
        "{}#SBATCH --cpus-per-task=1\n#SBATCH --ntasks=1\nset -eu\nexport RAYON_NUM_THREADS=1\nexec {exe} merge {study}{sets} {shards} --quiet --out {result}\n",
        head("gearchaos-merge", "merge.log"),
        exe = q(&p.exe),
        study = q(&p.study),
        shards = q(&p.dir.join("shards")),
        result = q(&p.dir.join("result")),
    );
    let (a, m) = (sdir.join("array.sbatch"), sdir.join("merge.sbatch"));
    write_script(&a, &array).map_err(io(&a))?;
    write_script(&m, &merge).map_err(io(&m))?;
    let pre = match &p.pre {
        Some(args) => {
            let opts: String = args.iter().map(|a| format!(" {}", quote(a))).collect();
            let text = format!(
                "{}#SBATCH --cpus-per-task={c}\n#SBATCH --ntasks=1\n#SBATCH --requeue\nset -eu\nexport RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{c}}}\"\nexec {exe} {cmd} {study}{sets}{opts} --quiet --resume\n",
                head("gearchaos-first", "first.log"),
                c = p.cpus_per_task,
                cmd = p.command,
                exe = q(&p.exe),
                study = q(&p.study),
            );
            let f = sdir.join("first.sbatch");
            write_script(&f, &text).map_err(io(&f))?;
            Some(f)
        }
        None => None,
    };
    let entries = names
        .iter()
        .map(|n| manifest::entry_of_file(&p.dir, &format!("slurm/{n}")))
        .collect::<Result<Vec<_>, _>>()
        .map_err(io(&sdir))?;
    manifest::write_marker_listing(&p.dir, SLURM_KIND, entries)?;
    let array_submit = match &pre {
        Some(f) => format!(
            "fid=$(sbatch --parsable {}) && jid=$(sbatch --parsable --dependency=afterok:\"${{fid%%;*}}\" {})",
            q(f),
            q(&a)
        ),
        None => format!("jid=$(sbatch --parsable {})", q(&a)),
    };
    let command = format!(
        "{array_submit} && sbatch --dependency=afterok:\"${{jid%%;*}}\" {}",
        q(&m)
    );
    Ok(Scripts {
        pre,
        array: a,
        merge: m,
        command,
    })
}

/// Refuses, before anything is written, a `slurm/` in run folder `dir`
/// that is not a real folder, and a file at the place of a script (`names`)
/// that an earlier `gearchaos slurm` did not write as it is now (the run
/// folder's marker lists the scripts with their digests): a user's file is
/// never replaced, and a symbolic link is never written through.
fn check_script_places(dir: &Path, names: &[&str]) -> Result<(), Error> {
    let sdir = dir.join("slurm");
    let refuse = |path: &Path, what: &str| {
        Error::Input(format!(
            "{}: option `--out`: the run folder holds {what} that an earlier `gearchaos slurm` did not write (or that was changed since), so nothing was written or touched; accepted: a run folder holding only what `gearchaos slurm` and its jobs wrote; move it away or give another --out",
            path.display()
        ))
    };
    match std::fs::symlink_metadata(&sdir) {
        Ok(m) if m.file_type().is_symlink() => {
            return Err(refuse(
                &sdir,
                "a symbolic link at the place of its `slurm/` folder",
            ))
        }
        Ok(m) if !m.is_dir() => {
            return Err(refuse(&sdir, "a file at the place of its `slurm/` folder"))
        }
        Ok(_) => {}
        Err(_) => return Ok(()),
    }
    let marker = manifest::read_marker(dir).and_then(Result::ok);
    for n in names {
        let path = sdir.join(n);
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            continue;
        };
        if meta.file_type().is_symlink() {
            return Err(refuse(&path, "a symbolic link at the place of a script"));
        }
        let rel = format!("slurm/{n}");
        let listed = marker
            .as_ref()
            .and_then(|m| m.files.iter().find(|f| f.path == rel));
        let ours = meta.is_file()
            && listed.is_some_and(|f| manifest::entry_of_file(dir, &rel).is_ok_and(|e| e == *f));
        if !ours {
            return Err(refuse(&path, "a file at the place of a script"));
        }
    }
    Ok(())
}

/// Writes a script through a new temporary file renamed over `path` (a
/// rename replaces the name, never writes through a link).
fn write_script(path: &Path, text: &str) -> std::io::Result<()> {
    use std::io::Write as _;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    if std::fs::symlink_metadata(&tmp).is_ok() {
        std::fs::remove_file(&tmp)?;
    }
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)?;
    f.write_all(text.as_bytes())?;
    f.sync_all()?;
    drop(f);
    std::fs::rename(&tmp, path)
}

/// Submits the array, then the merge depending on it; returns the job ids.
pub fn submit(s: &Scripts) -> Result<String, Error> {
    let run = |args: &[&str]| -> Result<String, Error> {
        let o = std::process::Command::new("sbatch")
            .args(args)
            .output()
            .map_err(|e| {
                Error::Slurm(format!("cannot run sbatch (is Slurm installed here?): {e}"))
            })?;
        if !o.status.success() {
            return Err(Error::Slurm(format!(
                "sbatch failed: {}",
                // One paragraph: sbatch's lines joined, not shown as `\n`.
                String::from_utf8_lossy(&o.stderr)
                    .lines()
                    .map(str::trim)
                    .filter(|l| !l.is_empty())
                    .collect::<Vec<_>>()
                    .join("; ")
            )));
        }
        Ok(String::from_utf8_lossy(&o.stdout)
            .trim()
            .split(';')
            .next()
            .unwrap_or("")
            .to_string())
    };
    let a = s.array.display().to_string();
    let m = s.merge.display().to_string();
    let (first, array) = match &s.pre {
        Some(f) => {
            let first = run(&["--parsable", &f.display().to_string()])?;
            let dep = format!("--dependency=afterok:{first}");
            (Some(first), run(&["--parsable", &dep, &a])?)
        }
        None => (None, run(&["--parsable", &a])?),
    };
    let merge = run(&["--parsable", &format!("--dependency=afterok:{array}"), &m])?;
    let first = first
        .map(|f| format!("first job {f}, "))
        .unwrap_or_default();
    Ok(format!("{first}array job {array}, merge job {merge}"))
}

//! The `gearchaos` command line: builds its parser from the commands the
//! library declares ([`gearchaos::app::commands`]), turns what was parsed
//! into a [`Request`], executes it ([`gearchaos::app::execute`]), prints
//! the console text the run hands back, and sets the exit status. A
//! progress bar on a terminal's stderr; SIGINT / SIGTERM / SIGHUP remove
//! the run's staging folders (after a result set being moved into place is
//! in place) and exit with status 130, saying whether a journal was kept.
use clap::{Arg, ArgAction, ArgMatches, Command};
use gearchaos::app::{self, ArgSpec, Args, CommandSpec, Progress, Request, Value, ValueKind};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

/// Staging folders of the run in progress: removed when interrupted.
static STAGING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The checkpoint journal of the run in progress: kept when interrupted.
static JOURNAL: Mutex<Option<PathBuf>> = Mutex::new(None);

/// Removes `dir`, again while writes that started before the interrupt
/// finish (none starts after it).
fn remove_staging(dir: &Path) {
    for _ in 0..50 {
        let _ = std::fs::remove_dir_all(dir);
        if !dir.exists() {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// On SIGINT / SIGTERM / SIGHUP: wait until a result set being moved into
/// place is in place (no further write or move starts), remove the staging
/// folders (an earlier complete result stays untouched) and exit with
/// status 130.
fn install_interrupt_handler() {
    let _ = ctrlc::set_handler(|| {
        let _swap = app::interrupt();
        // A browser printing report.pdf would otherwise live on and write
        // its PDF into the result folder later.
        app::stop_printing();
        let dirs = STAGING.lock().map(|d| d.clone()).unwrap_or_default();
        for d in &dirs {
            remove_staging(d);
        }
        let journal = JOURNAL
            .lock()
            .ok()
            .and_then(|j| j.clone())
            .filter(|j| j.is_file());
        // Interrupted after its result set was moved into place: the
        // result is complete, and its journal (which the run removes next)
        // is no longer needed.
        if let (true, Some(out)) = (dirs.is_empty(), app::last_installed()) {
            if let Some(j) = &journal {
                let _ = std::fs::remove_file(j);
            }
            eprintln!(
                "interrupted after the run was complete: its result set is in place in {}",
                app::escape_controls(&out.display().to_string())
            );
            std::process::exit(130);
        }
        match journal {
            Some(j) => eprintln!(
                "interrupted: no partial result folder was left; the finished units are kept in the journal {} and the same command with --resume continues from them",
                app::escape_controls(&j.display().to_string())
            ),
            None => eprintln!("interrupted: no partial results were kept"),
        }
        std::process::exit(130);
    });
}

/// The terminal: a progress bar on stderr (hidden when quiet or not a
/// terminal), the run's text on stdout, remarks on stderr.
struct Console(ProgressBar);

impl Console {
    fn new(quiet: bool) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Console(ProgressBar::hidden());
        }
        let pb = ProgressBar::new(0);
        pb.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} {msg}  {per_sec}  elapsed {elapsed}  ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Console(pb)
    }
}

impl Progress for Console {
    fn begin(&self, total: u64, what: &str) {
        self.0.set_length(total);
        self.0.set_position(0);
        self.0.set_message(what.to_string());
    }
    fn tick(&self) {
        self.0.inc(1);
    }
    fn end(&self) {
        self.0.finish_and_clear();
    }
    fn staging(&self, dir: Option<&Path>) {
        if let Ok(mut dirs) = STAGING.lock() {
            match dir {
                Some(d) => dirs.push(d.to_path_buf()),
                None => {
                    dirs.pop();
                }
            }
        }
    }
    fn journal(&self, path: Option<&Path>) {
        if let Ok(mut j) = JOURNAL.lock() {
            *j = path.map(Path::to_path_buf);
        }
    }
    fn say(&self, text: &str) {
        self.0.suspend(|| {
            print!("{text}");
            let _ = std::io::stdout().flush();
        });
    }
    fn note(&self, text: &str) {
        self.0.suspend(|| eprint!("{text}"));
    }
}

/// The `clap` argument of a declared one.
fn arg(a: &ArgSpec) -> Arg {
    let mut arg = Arg::new(a.id).help(a.help);
    if !a.positional {
        arg = arg.long(a.id);
    }
    if let Some(c) = a.short {
        arg = arg.short(c);
    }
    let number = |arg: Arg| arg.allow_negative_numbers(true);
    arg = match a.kind {
        ValueKind::Flag => arg.action(ArgAction::SetTrue),
        ValueKind::Float => number(arg.value_parser(clap::value_parser!(f64))),
        ValueKind::Int => number(arg.value_parser(app::cli::parse_int)),
        ValueKind::Count => number(arg.value_parser(app::cli::parse_count)),
        ValueKind::Text => arg,
        ValueKind::Choice(words) => {
            arg.value_parser(clap::builder::PossibleValuesParser::new(words))
        }
        ValueKind::Floats => number(
            arg.value_parser(clap::value_parser!(f64))
                .value_delimiter(',')
                .action(ArgAction::Append),
        ),
        ValueKind::Texts => arg.action(ArgAction::Append),
        ValueKind::Path => arg.value_parser(clap::value_parser!(PathBuf)),
        ValueKind::Paths => arg
            .value_parser(clap::value_parser!(PathBuf))
            .num_args(1..)
            .action(ArgAction::Append),
        ValueKind::Bytes => arg.value_parser(app::cli::parse_bytes),
    };
    if a.kind != ValueKind::Flag {
        let name = a
            .value_name
            .map(String::from)
            .unwrap_or_else(|| a.id.to_uppercase().replace('-', "_"));
        arg = arg.value_name(name);
    }
    if let Some(d) = a.default {
        arg = arg.default_value(d);
    }
    if let Some(c) = a.conflicts_with {
        arg = arg.conflicts_with(c);
    }
    if let Some(r) = a.requires {
        arg = arg.requires(r);
    }
    arg.required(a.required)
        .allow_hyphen_values(a.hyphen_values)
}

/// The parser of every declared command.
fn parser(commands: &[CommandSpec]) -> Command {
    let mut cli = Command::new("gearchaos")
        .version(env!("CARGO_PKG_VERSION"))
        .about("Periodic, quasi-periodic or chaotic? Nonlinear dynamics of a helical gear pair with backlash")
        .subcommand_required(true)
        .arg_required_else_help(true);
    for c in commands {
        cli = cli.subcommand(
            Command::new(c.name)
                .about(c.about)
                .args(c.args.iter().map(arg)),
        );
    }
    cli
}

/// The declared arguments' values that were given (and defaults).
fn values(spec: &CommandSpec, m: &ArgMatches) -> Args {
    let mut args = Args::new();
    for a in &spec.args {
        let id = a.id;
        let v = match a.kind {
            ValueKind::Flag => m.get_flag(id).then_some(Value::Flag),
            ValueKind::Float => m.get_one::<f64>(id).map(|v| Value::Float(*v)),
            ValueKind::Bytes => m.get_one::<f64>(id).map(|v| Value::Bytes(*v)),
            ValueKind::Int => m.get_one::<i64>(id).map(|v| Value::Int(*v)),
            ValueKind::Count => m.get_one::<usize>(id).map(|v| Value::Count(*v)),
            ValueKind::Text | ValueKind::Choice(_) => {
                m.get_one::<String>(id).map(|v| Value::Text(v.clone()))
            }
            ValueKind::Floats => m
                .get_many::<f64>(id)
                .map(|v| Value::Floats(v.copied().collect())),
            ValueKind::Texts => m
                .get_many::<String>(id)
                .map(|v| Value::Texts(v.cloned().collect())),
            ValueKind::Path => m.get_one::<PathBuf>(id).map(|v| Value::Path(v.clone())),
            ValueKind::Paths => m
                .get_many::<PathBuf>(id)
                .map(|v| Value::Paths(v.cloned().collect())),
        };
        if let Some(v) = v {
            args.set(id, v);
        }
    }
    args
}

fn main() -> ExitCode {
    install_interrupt_handler();
    let commands = app::commands();
    let matches = parser(&commands).get_matches();
    let Some((name, sub)) = matches.subcommand() else {
        return ExitCode::from(2);
    };
    let Some(spec) = commands.iter().find(|c| c.name == name) else {
        return ExitCode::from(2);
    };
    let request = Request {
        command: name.to_string(),
        args: values(spec, sub),
    };
    let console = Console::new(request.args.quiet());
    match app::execute(&request, &console) {
        Ok(()) => ExitCode::SUCCESS,
        Err(_) if app::interrupted() => {
            // The interrupt handler removes the staging folders and exits
            // with status 130; a write it refused is no error of the run.
            loop {
                std::thread::park();
            }
        }
        Err(e) => {
            console.0.finish_and_clear();
            eprintln!("error: {}", app::escape_controls(&e.to_string()));
            ExitCode::from(e.exit_code())
        }
    }
}

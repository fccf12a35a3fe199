//! # `gearchaos._core`: the application layer, callable from Python
//!
//! Owns the seam between Python and the library's one entry point
//! ([`gearchaos::app::execute`]): a command and its arguments (a Python
//! `dict` keyed by the command-line ids) become a [`Request`], checked
//! against the command's declared arguments with the command line's rules
//! ([`gearchaos::app::cli::complete`]), and run with the GIL released on a
//! worker thread inside a rayon pool of the requested size. The calling
//! thread waits on the run's events: progress goes to a Python callback,
//! console text and remarks are collected, and pending signals are checked
//! between events, so Ctrl-C stops the run at its next unit, removes its
//! staging folders and raises `KeyboardInterrupt` (an earlier result set
//! stays untouched; a journal is kept for `resume=True`).
//!
//! Errors become the package's exception classes (`gearchaos._errors`):
//! `StudyError` (with file, line, key, accepted range), `InputError` (other
//! bad input, exit status 2 on the command line) and `ComputationError`
//! (exit status 1). The Python package (`gearchaos/`) builds the typed
//! results on top of this.

use gearchaos::app::cli::{complete, parse_bytes, parse_value};
use gearchaos::app::{self, ArgSpec, Args, CommandSpec, Progress, Request, Value, ValueKind};
use gearchaos::study::{ErrorKind, Origin};
use pyo3::exceptions::{PyKeyboardInterrupt, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// How often the waiting thread looks at pending signals when the run
/// reports nothing (Ctrl-C answered within this).
const POLL: Duration = Duration::from_millis(50);

/// What the run hands to the waiting thread.
enum Event {
    Begin(u64, String),
    Tick,
    End,
    Say(String),
    Note(String),
    Done(Result<(), app::Error>),
}

/// The run's observer: events to the waiting thread, staging folders and
/// the journal kept where an interrupt can find them.
struct Relay {
    tx: mpsc::Sender<Event>,
    staging: Arc<Mutex<Vec<PathBuf>>>,
    journal: Arc<Mutex<Option<PathBuf>>>,
}

impl Progress for Relay {
    fn begin(&self, total: u64, what: &str) {
        let _ = self.tx.send(Event::Begin(total, what.to_string()));
    }
    fn tick(&self) {
        let _ = self.tx.send(Event::Tick);
    }
    fn end(&self) {
        let _ = self.tx.send(Event::End);
    }
    fn staging(&self, dir: Option<&Path>) {
        let mut dirs = self.staging.lock().unwrap_or_else(|e| e.into_inner());
        match dir {
            Some(d) => dirs.push(d.to_path_buf()),
            None => {
                dirs.pop();
            }
        }
    }
    fn journal(&self, path: Option<&Path>) {
        *self.journal.lock().unwrap_or_else(|e| e.into_inner()) = path.map(Path::to_path_buf);
    }
    fn say(&self, text: &str) {
        let _ = self.tx.send(Event::Say(text.to_string()));
    }
    fn note(&self, text: &str) {
        let _ = self.tx.send(Event::Note(text.to_string()));
    }
}

/// The package's exception `class` built with `message` and keyword
/// attributes.
fn raise(py: Python<'_>, class: &str, message: &str, attrs: &Bound<'_, PyDict>) -> PyErr {
    let made = py
        .import("gearchaos._errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.call((message,), Some(attrs)));
    match made {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// An input error of an argument (`InputError`, exit status 2).
fn input_error(py: Python<'_>, message: String) -> PyErr {
    let attrs = PyDict::new(py);
    let _ = attrs.set_item("exit_code", 2);
    raise(py, "InputError", &message, &attrs)
}

/// The library's error as the package's exception.
fn error(py: Python<'_>, e: &app::Error) -> PyErr {
    let message = app::escape_controls(&e.to_string());
    let attrs = PyDict::new(py);
    let _ = attrs.set_item("exit_code", e.exit_code());
    let class = match e {
        app::Error::Study(s) => {
            match &s.location.origin {
                Origin::File { path, line } => {
                    let _ = attrs.set_item("file", path);
                    let _ = attrs.set_item("line", *line);
                }
                Origin::Override { label } => {
                    let _ = attrs.set_item("override", label);
                }
            }
            let _ = attrs.set_item("key", s.location.key.as_deref());
            let range = match &s.kind {
                ErrorKind::OutOfRange { accepted, .. } => Some(accepted.clone()),
                k => k
                    .to_string()
                    .split_once("accepted: ")
                    .map(|(_, r)| r.to_string()),
            };
            let _ = attrs.set_item("range", range);
            "StudyError"
        }
        _ if e.exit_code() == 2 => "InputError",
        _ => "ComputationError",
    };
    raise(py, class, &message, &attrs)
}

/// The word for a value kind (the Python layer's documentation and checks).
fn kind_name(k: ValueKind) -> &'static str {
    match k {
        ValueKind::Flag => "flag",
        ValueKind::Float => "float",
        ValueKind::Int => "int",
        ValueKind::Count => "count",
        ValueKind::Text => "text",
        ValueKind::Choice(_) => "choice",
        ValueKind::Floats => "floats",
        ValueKind::Texts => "texts",
        ValueKind::Path => "path",
        ValueKind::Paths => "paths",
        ValueKind::Bytes => "bytes",
    }
}

/// `v` as the value of argument `a` (None: a flag not set, or `None`).
fn value(py: Python<'_>, a: &ArgSpec, v: &Bound<'_, PyAny>) -> PyResult<Option<Value>> {
    if v.is_none() {
        return Ok(None);
    }
    let bad = |what: &str| {
        PyTypeError::new_err(format!(
            "argument `{}` takes {what}, not {}",
            a.id,
            v.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    };
    let text_of = |kind: ValueKind, t: &str| {
        parse_value(kind, t).map_err(|m| input_error(py, format!("argument `{}`: {m}", a.id)))
    };
    // A bool is an int to Python; as a number or count it is a mistake
    // (`points=True` would be a one-point sweep).
    let number = matches!(a.kind, ValueKind::Float | ValueKind::Int | ValueKind::Count);
    if number && v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(bad(match a.kind {
            ValueKind::Float => "a real number",
            _ => "a whole number (int)",
        }));
    }
    Ok(Some(match a.kind {
        ValueKind::Flag => {
            let on: bool = v.extract().map_err(|_| bad("True or False"))?;
            if !on {
                return Ok(None);
            }
            Value::Flag
        }
        ValueKind::Float => Value::Float(v.extract().map_err(|_| bad("a real number"))?),
        ValueKind::Int => {
            if !v.hasattr("__index__").unwrap_or(false) {
                return Err(bad("a whole number (int)"));
            }
            let i: i64 = v.extract().map_err(|_| {
                input_error(
                    py,
                    format!(
                        "argument `{}` = {v}: far too large; accepted: a whole number <= {} at the very most (the argument's own range is narrower)",
                        a.id,
                        i64::MAX
                    ),
                )
            })?;
            Value::Int(i)
        }
        ValueKind::Count => {
            if !v.hasattr("__index__").unwrap_or(false) {
                return Err(bad("a whole number (int)"));
            }
            let n: u64 = v.extract().map_err(|_| {
                input_error(
                    py,
                    format!(
                        "argument `{}` = {v}: accepted a whole number 0 <= value <= {} at the very most",
                        a.id,
                        i64::MAX
                    ),
                )
            })?;
            Value::Count(n as usize)
        }
        ValueKind::Text => Value::Text(v.extract().map_err(|_| bad("a str"))?),
        ValueKind::Choice(_) => {
            let t: String = v.extract().map_err(|_| bad("a str"))?;
            text_of(a.kind, &t)?
        }
        ValueKind::Floats => Value::Floats(
            one_or_many(v)
                .iter()
                .map(|x| x.extract::<f64>().map_err(|_| bad("real numbers")))
                .collect::<PyResult<_>>()?,
        ),
        ValueKind::Texts => Value::Texts(
            one_or_many(v)
                .iter()
                .map(|x| x.extract::<String>().map_err(|_| bad("str values")))
                .collect::<PyResult<_>>()?,
        ),
        ValueKind::Path => Value::Path(v.extract().map_err(|_| bad("a path"))?),
        ValueKind::Paths => Value::Paths(
            one_or_many(v)
                .iter()
                .map(|x| x.extract::<PathBuf>().map_err(|_| bad("paths")))
                .collect::<PyResult<_>>()?,
        ),
        ValueKind::Bytes => match v.extract::<String>() {
            Ok(t) => Value::Bytes(
                parse_bytes(&t)
                    .map_err(|e| input_error(py, format!("argument `{}`: {e}", a.id)))?,
            ),
            Err(_) => {
                let x: f64 = v.extract().map_err(|_| bad("a memory size"))?;
                text_of(a.kind, &x.to_string())?
            }
        },
    }))
}

/// Most threads a run may ask for.
const MAX_THREADS: i64 = 4096;

/// The `threads` argument: None (one per core) or a whole number in
/// 1 ..= [`MAX_THREADS`]; anything else a clear error, not pyo3's
/// OverflowError.
fn threads_of(py: Python<'_>, v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    let accepted =
        format!("accepted: a whole number 1 <= value <= {MAX_THREADS}, or None for one per core");
    if v.is_instance_of::<pyo3::types::PyBool>() || !v.hasattr("__index__").unwrap_or(false) {
        return Err(PyTypeError::new_err(format!(
            "argument `threads` takes a whole number (int), not {}; {accepted}",
            v.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        )));
    }
    match v.extract::<i64>() {
        Ok(n) if (1..=MAX_THREADS).contains(&n) => Ok(Some(n as usize)),
        _ => Err(input_error(
            py,
            format!("threads = {v} is out of range; {accepted}"),
        )),
    }
}

/// A value, or the items of a sequence of values (a str is one value).
fn one_or_many<'py>(v: &Bound<'py, PyAny>) -> Vec<Bound<'py, PyAny>> {
    if v.is_instance_of::<pyo3::types::PyString>() || !v.hasattr("__iter__").unwrap_or(false) {
        return vec![v.clone()];
    }
    v.try_iter()
        .map(|it| it.filter_map(Result::ok).collect())
        .unwrap_or_default()
}

/// The arguments of `spec` from a dict keyed by their ids, completed with
/// the defaults and the parser's rules.
fn arguments(py: Python<'_>, spec: &CommandSpec, given: &Bound<'_, PyDict>) -> PyResult<Args> {
    let mut args = Args::new();
    for (k, v) in given.iter() {
        let id: String = k.extract()?;
        let Some(a) = spec.args.iter().find(|a| a.id == id) else {
            let ids: Vec<&str> = spec.args.iter().map(|a| a.id).collect();
            return Err(PyTypeError::new_err(format!(
                "`{}` has no option `{id}`; accepted: {}",
                spec.name,
                ids.join(", ")
            )));
        };
        if let Some(v) = value(py, a, &v)? {
            args.set(a.id, v);
        }
    }
    complete(spec, args).map_err(|m| input_error(py, m))
}

/// Every command and its arguments, as the command line declares them:
/// a list of dicts (`name`, `about`, `args`: `id`, `kind`, `help`,
/// `positional`, `required`, `default`, `choices`, `key`).
#[pyfunction]
fn commands(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let out = PyList::empty(py);
    for c in app::commands() {
        let d = PyDict::new(py);
        d.set_item("name", c.name)?;
        d.set_item("about", c.about)?;
        let args = PyList::empty(py);
        for a in &c.args {
            let ad = PyDict::new(py);
            ad.set_item("id", a.id)?;
            ad.set_item("kind", kind_name(a.kind))?;
            ad.set_item("help", a.help)?;
            ad.set_item("positional", a.positional)?;
            ad.set_item("required", a.required)?;
            ad.set_item("default", a.default)?;
            let choices: Option<Vec<&str>> = match a.kind {
                ValueKind::Choice(w) => Some(w.to_vec()),
                _ => None,
            };
            ad.set_item("choices", choices)?;
            ad.set_item("key", a.key)?;
            args.append(ad)?;
        }
        d.set_item("args", args)?;
        out.append(d)?;
    }
    Ok(out)
}

/// What the waiting thread gathers of a run.
#[derive(Default)]
struct Gathered {
    said: String,
    notes: Vec<String>,
    done: u64,
    total: u64,
    what: String,
    changed: bool,
    result: Option<Result<(), app::Error>>,
}

impl Gathered {
    fn take(&mut self, ev: Event) {
        match ev {
            Event::Begin(total, what) => {
                (self.done, self.total, self.what) = (0, total, what);
                self.changed = true;
            }
            Event::Tick => {
                self.done += 1;
                self.changed = true;
            }
            Event::End => {
                self.done = self.total;
                self.changed = true;
            }
            Event::Say(s) => self.said.push_str(&s),
            Event::Note(n) => self.notes.push(n),
            Event::Done(r) => self.result = Some(r),
        }
    }
}

/// Runs `command` with `args` (a dict keyed by the command-line ids: the
/// study file is `study`, overrides are `set`, the output folder `out`)
/// and returns its console text and remarks (`{"said": str, "notes":
/// [str]}`). `progress(done, total, stage)` is called as units finish;
/// `threads` sets the size of the run's rayon pool (None: one per core).
/// The GIL is released while the run computes.
#[pyfunction]
#[pyo3(signature = (command, args, progress=None, threads=None))]
fn execute<'py>(
    py: Python<'py>,
    command: &str,
    args: &Bound<'py, PyDict>,
    progress: Option<Py<PyAny>>,
    threads: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let threads = threads_of(py, threads.as_ref())?;
    let spec = app::command(command).ok_or_else(|| {
        let names: Vec<&str> = app::commands().iter().map(|c| c.name).collect();
        PyTypeError::new_err(format!(
            "`{command}` is not a command; accepted: {}",
            names.join(", ")
        ))
    })?;
    let request = Request {
        command: command.to_string(),
        args: arguments(py, &spec, args)?,
    };
    let (tx, rx) = mpsc::channel();
    let staging = Arc::new(Mutex::new(Vec::new()));
    let journal = Arc::new(Mutex::new(None));
    let relay = Relay {
        tx: tx.clone(),
        staging: staging.clone(),
        journal: journal.clone(),
    };
    let worker = std::thread::spawn(move || {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build();
        let r = match pool {
            Ok(pool) => pool.install(|| app::execute(&request, &relay)),
            Err(e) => Err(app::Error::Input(format!(
                "cannot start the run's threads: {e}"
            ))),
        };
        let _ = tx.send(Event::Done(r));
    });
    // Behind a lock only so the wait can run without the GIL (the
    // receiver itself is not shareable).
    let rx = Mutex::new(rx);
    let mut got = Gathered::default();
    let stop = loop {
        let batch: Vec<Event> = py.detach(|| {
            let rx = rx.lock().unwrap_or_else(|e| e.into_inner());
            match rx.recv_timeout(POLL) {
                Ok(first) => std::iter::once(first).chain(rx.try_iter()).collect(),
                Err(RecvTimeoutError::Timeout) => vec![],
                Err(RecvTimeoutError::Disconnected) => vec![Event::Done(Err(app::Error::Input(
                    "the run ended without a result (an internal error)".into(),
                )))],
            }
        });
        for ev in batch {
            got.take(ev);
        }
        if let (Some(cb), true) = (&progress, got.changed) {
            got.changed = false;
            if let Err(e) = cb.call1(py, (got.done, got.total, got.what.as_str())) {
                break Some(e);
            }
        }
        if got.result.is_some() {
            break None;
        }
        if let Err(e) = py.check_signals() {
            break Some(e);
        }
    };
    if let Some(e) = stop {
        return Err(stopped(py, e, worker, &staging, &journal));
    }
    let _ = py.detach(|| worker.join());
    match got.result {
        Some(Ok(())) => {
            let out = PyDict::new(py);
            out.set_item("said", got.said)?;
            out.set_item("notes", got.notes)?;
            Ok(out)
        }
        Some(Err(e)) => Err(error(py, &e)),
        None => Err(input_error(py, "the run ended without a result".into())),
    }
}

/// Stops a run the caller abandoned (`why`: Ctrl-C, or an exception of the
/// progress callback): the run is interrupted as the command line's signal
/// handler does (no result write or move starts from here; units not yet
/// started are skipped), its staging folders are removed once it returned,
/// and the interrupted state is cleared for the next run. A
/// `KeyboardInterrupt` says whether a journal was kept.
fn stopped(
    py: Python<'_>,
    why: PyErr,
    worker: std::thread::JoinHandle<()>,
    staging: &Mutex<Vec<PathBuf>>,
    journal: &Mutex<Option<PathBuf>>,
) -> PyErr {
    drop(app::interrupt());
    // A browser printing report.pdf ends with the run (else the worker
    // waits for its print, and it writes into the folder later).
    app::stop_printing();
    let _ = py.detach(|| worker.join());
    for d in staging.lock().unwrap_or_else(|e| e.into_inner()).drain(..) {
        let _ = std::fs::remove_dir_all(d);
    }
    app::clear_interrupt();
    if !why.is_instance_of::<PyKeyboardInterrupt>(py) {
        return why;
    }
    let kept = journal
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .clone()
        .filter(|j| j.is_file());
    PyKeyboardInterrupt::new_err(match kept {
        Some(j) => format!(
            "interrupted: no partial result folder was left; the finished units are kept in the journal {}, and the same call with resume=True continues from them",
            app::escape_controls(&j.display().to_string())
        ),
        None => "interrupted: no partial results were kept".to_string(),
    })
}

/// Loads and validates the study file `path` with the `KEY=VALUE`
/// overrides `set`, as `gearchaos run` does before it runs: the study,
/// what its `analysis.kind` needs and the keys of every other section.
/// Returns `{"name", "kind", "file"}` (a suite: kind `"suite"`).
#[pyfunction]
#[pyo3(signature = (path, set=Vec::new()))]
fn load<'py>(py: Python<'py>, path: PathBuf, set: Vec<String>) -> PyResult<Bound<'py, PyDict>> {
    let args = Args::new().with("set", Value::Texts(set));
    let loaded = py.detach(|| {
        let overrides = app::cli::set_overrides(&args)?;
        app::load(&path, &overrides)
    });
    let out = PyDict::new(py);
    match loaded.map_err(|e| error(py, &e))? {
        app::Loaded::Study(study) => {
            out.set_item("name", &study.name)?;
            out.set_item("kind", &study.kind)?;
            out.set_item("file", &study.file)?;
        }
        app::Loaded::Suite(suite, _) => {
            out.set_item("name", &suite.name)?;
            out.set_item("kind", "suite")?;
            out.set_item("file", &suite.file)?;
        }
    }
    Ok(out)
}

/// The package's version (the library's: the workspace builds them together).
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(commands, m)?)?;
    m.add_function(wrap_pyfunction!(execute, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    Ok(())
}

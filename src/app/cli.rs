//! # The command line, declared
//!
//! Owns what every command accepts, as data: a [`CommandSpec`] per command
//! (its options, their value types, help texts, and — for options that set
//! a study value — the study key they override), and [`Args`], the values a
//! front end parsed. The library declares; a front end (the `gearchaos`
//! binary builds its `clap` parser from these specs) parses. So a kind adds
//! its command by declaring it in its own module, and option values reach
//! the study through the same validation as the file: an option with a
//! `key` becomes an override labelled ``option `--NAME` ``, so errors name
//! the option.

pub use crate::results::shard::MAX_SHARDS;
use crate::study::{ErrorKind, Location, Origin, Override, StudyError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What an option's value is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValueKind {
    /// Present or not.
    Flag,
    /// A real number (negative numbers accepted).
    Float,
    /// A whole number (negative numbers accepted: ranges are checked with
    /// the study's messages).
    Int,
    /// A whole number >= 0 (an unsigned count).
    Count,
    /// Free text.
    Text,
    /// One of the listed words.
    Choice(&'static [&'static str]),
    /// Real numbers separated by commas.
    Floats,
    /// Text, the option repeatable (every value kept, in order).
    Texts,
    /// A path.
    Path,
    /// One or more paths (positional).
    Paths,
    /// A memory size: `4G`, `500M`, `64k` or bytes.
    Bytes,
}

/// One option (or positional argument) of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArgSpec {
    /// The long name without dashes (`from-rpm`), or the positional's name.
    pub id: &'static str,
    /// Help text.
    pub help: &'static str,
    /// Its value.
    pub kind: ValueKind,
    /// A positional argument (not `--id`).
    pub positional: bool,
    /// Must be given.
    pub required: bool,
    /// A one-letter alias.
    pub short: Option<char>,
    /// The value's placeholder in help (default: the id in capitals).
    pub value_name: Option<&'static str>,
    /// Default value (text, parsed as the kind).
    pub default: Option<&'static str>,
    /// An option this one cannot be given with.
    pub conflicts_with: Option<&'static str>,
    /// An option this one needs.
    pub requires: Option<&'static str>,
    /// Values may start with `-` (a list of options as one word).
    pub hyphen_values: bool,
    /// The study key the value overrides (`sweep.from`), if any.
    pub key: Option<&'static str>,
}

impl ArgSpec {
    /// An option `--id` of `kind`.
    pub const fn new(id: &'static str, kind: ValueKind, help: &'static str) -> Self {
        ArgSpec {
            id,
            help,
            kind,
            positional: false,
            required: false,
            short: None,
            value_name: None,
            default: None,
            conflicts_with: None,
            requires: None,
            hyphen_values: false,
            key: None,
        }
    }
    /// A flag `--id`.
    pub const fn flag(id: &'static str, help: &'static str) -> Self {
        Self::new(id, ValueKind::Flag, help)
    }
    /// A real number `--id`.
    pub const fn float(id: &'static str, help: &'static str) -> Self {
        Self::new(id, ValueKind::Float, help)
    }
    /// A whole number `--id`.
    pub const fn int(id: &'static str, help: &'static str) -> Self {
        Self::new(id, ValueKind::Int, help)
    }
    /// Text `--id`.
    pub const fn text(id: &'static str, help: &'static str) -> Self {
        Self::new(id, ValueKind::Text, help)
    }
    /// A positional argument.
    pub const fn positional(id: &'static str, kind: ValueKind, help: &'static str) -> Self {
        let mut a = Self::new(id, kind, help);
        a.positional = true;
        a.required = true;
        a
    }
    /// Overriding study key `key`.
    pub const fn key(mut self, key: &'static str) -> Self {
        self.key = Some(key);
        self
    }
    /// With a value placeholder.
    pub const fn value_name(mut self, name: &'static str) -> Self {
        self.value_name = Some(name);
        self
    }
    /// With a default.
    pub const fn default(mut self, value: &'static str) -> Self {
        self.default = Some(value);
        self
    }
    /// Required.
    pub const fn required(mut self) -> Self {
        self.required = true;
        self
    }
    /// With a one-letter alias.
    pub const fn short(mut self, c: char) -> Self {
        self.short = Some(c);
        self
    }
    /// Not with `other`.
    pub const fn conflicts_with(mut self, other: &'static str) -> Self {
        self.conflicts_with = Some(other);
        self
    }
    /// Only with `other`.
    pub const fn requires(mut self, other: &'static str) -> Self {
        self.requires = Some(other);
        self
    }
    /// Values may begin with `-`.
    pub const fn hyphen_values(mut self) -> Self {
        self.hyphen_values = true;
        self
    }
}

/// A command: its name, what it does, its arguments.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CommandSpec {
    /// The subcommand (`sweep`).
    pub name: &'static str,
    /// One line of help.
    pub about: &'static str,
    /// Its arguments, in help order.
    pub args: Vec<ArgSpec>,
}

/// The study file and `--set`, which every study command takes first.
pub fn study_args() -> Vec<ArgSpec> {
    vec![
        ArgSpec::positional("study", ValueKind::Path, "Study file (TOML)."),
        ArgSpec::new(
            "set",
            ValueKind::Texts,
            "Override a study key by dotted path, e.g. `--set mesh.damping_ratio=0.05`.",
        )
        .value_name("KEY=VALUE"),
    ]
}

/// `--out`, `--quiet` and `--max-memory`.
pub fn out_args() -> Vec<ArgSpec> {
    vec![
        ArgSpec::new(
            "out",
            ValueKind::Path,
            "Output folder (default: results/<study name>/).",
        ),
        ArgSpec::flag("quiet", "No progress bar.").short('q'),
        ArgSpec::new(
            "max-memory",
            ValueKind::Bytes,
            "Refuse runs whose results would need more memory than this (e.g. 4G, 500M; default: the memory available).",
        )
        .value_name("BYTES"),
    ]
}

/// `--shard K/N` (with its help) and `--resume`.
pub fn shard_args(shard: &'static str, resume: &'static str) -> Vec<ArgSpec> {
    vec![
        ArgSpec::text("shard", shard).value_name("K/N"),
        ArgSpec::flag("resume", resume),
    ]
}

/// A parsed value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A flag that was given.
    Flag,
    /// A real number.
    Float(f64),
    /// A whole number.
    Int(i64),
    /// A count.
    Count(usize),
    /// Text (or a choice).
    Text(String),
    /// Real numbers.
    Floats(Vec<f64>),
    /// Texts of a repeated option.
    Texts(Vec<String>),
    /// A path.
    Path(PathBuf),
    /// Paths.
    Paths(Vec<PathBuf>),
    /// Bytes.
    Bytes(f64),
}

/// The values of the arguments that were given (and defaults), by id.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Args(BTreeMap<String, Value>);

impl Args {
    /// No arguments.
    pub fn new() -> Self {
        Self::default()
    }
    /// Sets `id` to `v`.
    pub fn set(&mut self, id: &str, v: Value) {
        self.0.insert(id.to_string(), v);
    }
    /// With `id` set to `v`.
    pub fn with(mut self, id: &str, v: Value) -> Self {
        self.set(id, v);
        self
    }
    /// The value of `id`, if given.
    pub fn get(&self, id: &str) -> Option<&Value> {
        self.0.get(id)
    }
    /// Whether flag `id` was given.
    pub fn flag(&self, id: &str) -> bool {
        matches!(self.0.get(id), Some(Value::Flag))
    }
    /// A real number.
    pub fn float(&self, id: &str) -> Option<f64> {
        match self.0.get(id) {
            Some(Value::Float(v) | Value::Bytes(v)) => Some(*v),
            _ => None,
        }
    }
    /// A whole number.
    pub fn int(&self, id: &str) -> Option<i64> {
        match self.0.get(id) {
            Some(Value::Int(v)) => Some(*v),
            _ => None,
        }
    }
    /// A count.
    pub fn count(&self, id: &str) -> Option<usize> {
        match self.0.get(id) {
            Some(Value::Count(v)) => Some(*v),
            _ => None,
        }
    }
    /// Text.
    pub fn text(&self, id: &str) -> Option<&str> {
        match self.0.get(id) {
            Some(Value::Text(v)) => Some(v),
            _ => None,
        }
    }
    /// Every value of a repeated option (none when not given).
    pub fn texts(&self, id: &str) -> &[String] {
        match self.0.get(id) {
            Some(Value::Texts(v)) => v,
            _ => &[],
        }
    }
    /// A path.
    pub fn path(&self, id: &str) -> Option<&Path> {
        match self.0.get(id) {
            Some(Value::Path(v)) => Some(v),
            _ => None,
        }
    }
    /// Paths (none when not given).
    pub fn paths(&self, id: &str) -> &[PathBuf] {
        match self.0.get(id) {
            Some(Value::Paths(v)) => v,
            _ => &[],
        }
    }
    /// The study file.
    pub fn study(&self) -> Option<&Path> {
        self.path("study")
    }
    /// Whether the progress bar is off.
    pub fn quiet(&self) -> bool {
        self.flag("quiet")
    }
}

/// A memory size that does not parse ([`parse_bytes`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{text}` is not a memory size; accepted: a positive number with an optional k, M, G or T")]
pub struct BytesError {
    /// The text given.
    pub text: String,
}

/// Why `s` is not a whole number: not one at all, or one too large for any
/// option (the option's own range, checked next, is far smaller; a range
/// of the machine's integer type would only mislead).
fn not_whole(s: &str, negative_ok: bool) -> String {
    let t = s.trim();
    let digits = t.strip_prefix(['-', '+']).unwrap_or(t);
    if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) {
        if t.starts_with('-') && !negative_ok {
            return format!("`{s}` is not accepted; accepted: a whole number >= 0");
        }
        return format!(
            "`{s}` is not accepted: far too large; accepted: a whole number <= {} at the very most (the option's own range, checked for a smaller value, is narrower)",
            i64::MAX
        );
    }
    format!("`{s}` is not accepted; accepted: a whole number")
}

/// A whole number of [`ValueKind::Int`] (a front end's parser).
pub fn parse_int(s: &str) -> Result<i64, String> {
    s.trim().parse().map_err(|_| not_whole(s, true))
}

/// A count of [`ValueKind::Count`] (a front end's parser).
pub fn parse_count(s: &str) -> Result<usize, String> {
    s.trim().parse().map_err(|_| not_whole(s, false))
}

/// `4G`, `500M`, `64k` or a plain number of bytes (a front end's parser of
/// [`ValueKind::Bytes`]).
pub fn parse_bytes(s: &str) -> Result<f64, BytesError> {
    let t = s.trim();
    let (num, mult) = match t.chars().last() {
        Some('k' | 'K') => (&t[..t.len() - 1], 1e3),
        Some('m' | 'M') => (&t[..t.len() - 1], 1e6),
        Some('g' | 'G') => (&t[..t.len() - 1], 1e9),
        Some('t' | 'T') => (&t[..t.len() - 1], 1e12),
        _ => (t, 1.0),
    };
    match num.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v * mult),
        _ => Err(BytesError { text: s.into() }),
    }
}

/// What a front end without a parser of its own (a notebook) does after
/// setting the values given: the rules a command-line parser enforces —
/// required arguments, options that exclude or need another — then the
/// declared defaults of the options not given. The error names the option
/// as the command line does (`--id`, or the positional's `<NAME>`).
pub fn complete(spec: &CommandSpec, args: Args) -> Result<Args, String> {
    check_and_default(spec, args, true)
}

/// [`complete`], of the positional arguments too or not.
fn check_and_default(
    spec: &CommandSpec,
    mut args: Args,
    positionals: bool,
) -> Result<Args, String> {
    for a in spec.args.iter().filter(|a| positionals || !a.positional) {
        if args.get(a.id).is_none() {
            if a.required {
                let name = match a.positional {
                    true => format!("<{}>", a.id.to_uppercase()),
                    false => format!("--{}", a.id),
                };
                return Err(format!("`{name}` is required"));
            }
            continue;
        }
        if let Some(c) = a.conflicts_with.filter(|c| args.get(c).is_some()) {
            return Err(format!("`--{}` cannot be given with `--{c}`", a.id));
        }
        if let Some(r) = a.requires.filter(|r| args.get(r).is_none()) {
            return Err(format!("`--{}` needs `--{r}`", a.id));
        }
    }
    for a in &spec.args {
        if let (None, Some(d)) = (args.get(a.id), a.default) {
            let v = parse_value(a.kind, d).map_err(|m| format!("default of `--{}`: {m}", a.id))?;
            args.set(a.id, v);
        }
    }
    Ok(args)
}

/// An override set by option `--option`.
pub fn opt_override(key: &str, value: toml::Value, option: &str) -> Override {
    Override::new(key, value, &format!("option `{option}`"))
}

/// A bad value of option `--option` (given as `--NAME`), as study input.
pub fn option_error(option: &str, message: String) -> StudyError {
    StudyError {
        location: Box::new(Location {
            origin: Origin::Override {
                label: format!("option `{option}`"),
            },
            key: None,
        }),
        kind: ErrorKind::Invalid(message),
    }
}

/// The override setting `analysis.kind` to `kind`, as a command does.
pub fn kind_override(kind: &str) -> Override {
    Override::new(
        "analysis.kind",
        toml::Value::String(kind.into()),
        &format!("the `{kind}` command"),
    )
}

/// The overrides of every option of `spec` with a study key that `args`
/// gives, in the spec's order.
pub fn key_overrides(spec: &CommandSpec, args: &Args) -> Vec<Override> {
    let mut out = vec![];
    for a in &spec.args {
        let (Some(key), Some(v)) = (a.key, args.get(a.id)) else {
            continue;
        };
        let value = match v {
            Value::Flag => toml::Value::Boolean(true),
            Value::Float(x) | Value::Bytes(x) => toml::Value::Float(*x),
            Value::Int(i) => toml::Value::Integer(*i),
            Value::Count(n) => toml::Value::Integer(*n as i64),
            Value::Text(t) => toml::Value::String(t.clone()),
            Value::Floats(xs) => {
                toml::Value::Array(xs.iter().map(|x| toml::Value::Float(*x)).collect())
            }
            Value::Texts(ts) => {
                toml::Value::Array(ts.iter().map(|t| toml::Value::String(t.clone())).collect())
            }
            Value::Path(p) => toml::Value::String(p.display().to_string()),
            Value::Paths(_) => continue,
        };
        out.push(opt_override(key, value, &format!("--{}", a.id)));
    }
    out
}

/// The `--set` overrides of `args`, each labelled with itself.
pub fn set_overrides(args: &Args) -> Result<Vec<Override>, StudyError> {
    args.texts("set")
        .iter()
        .map(|s| Override::parse_labelled(s, &format!("--set {s}")))
        .collect()
}

/// `--shard K/N`: whole numbers 1 <= K <= N <= [`MAX_SHARDS`] (the bound
/// of `gearchaos slurm --shards`).
pub fn parse_shard(s: &str) -> Result<(usize, usize), StudyError> {
    let bad = |why: &str| {
        option_error(
            "--shard",
            format!(
                "`{s}` {why}; accepted: K/N with whole numbers 1 <= K <= N <= {MAX_SHARDS}, e.g. 2/8"
            ),
        )
    };
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| bad("is not of the form K/N"))?;
    let whole = |t: &str| -> Result<u128, StudyError> {
        let t = t.trim();
        let t = t.strip_prefix('+').unwrap_or(t);
        if t.is_empty() || !t.bytes().all(|b| b.is_ascii_digit()) {
            return Err(bad("is not of the form K/N"));
        }
        // Digits beyond u128 are out of range all the same.
        Ok(t.parse().unwrap_or(u128::MAX))
    };
    let (k, n) = (whole(k)?, whole(n)?);
    if n == 0 || n > MAX_SHARDS as u128 {
        return Err(bad("has a shard count out of range"));
    }
    if k == 0 || k > n {
        return Err(bad("names no shard of the run"));
    }
    Ok((k as usize, n as usize))
}

/// The parts `NAME:FROM:TO:POINTS` of an axis option, or why not (`e.g.`:
/// an example for the message).
pub fn parse_axis(
    option: &str,
    spec: &str,
    eg: &str,
) -> Result<(String, f64, f64, i64), StudyError> {
    let parts: Vec<&str> = spec.split(':').collect();
    let bad = || {
        option_error(
            option,
            format!("`{spec}` must be NAME:FROM:TO:POINTS, e.g. {eg}"),
        )
    };
    if parts.len() != 4 {
        return Err(bad());
    }
    let from: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    let to: f64 = parts[2].trim().parse().map_err(|_| bad())?;
    let n: i64 = parts[3].trim().parse().map_err(|_| bad())?;
    Ok((parts[0].trim().to_string(), from, to, n))
}

/// The options of command `spec` given as one word list (`gearchaos slurm
/// --basins "--x rpm:2000:6000:41 --starts 64"`), parsed as the command
/// line parses them: words separated by blanks (a value has none), each
/// option `--NAME VALUE` or `--NAME=VALUE` (a flag `--NAME`), given once
/// (a repeatable one as often as wanted), its value of the option's type,
/// defaults filled in, conflicts and needs checked. No positional argument
/// is taken, and the options in `reserved` (set by whoever runs the
/// command, e.g. `--out`) are refused with `why`. Errors name `option`
/// (the option that gave the list) and what is accepted.
pub fn parse_words(
    spec: &CommandSpec,
    option: &str,
    text: &str,
    reserved: &[&str],
    why: &str,
) -> Result<Args, StudyError> {
    let bad = |m: String| option_error(option, format!("`{text}`: {m}"));
    let accepted = || {
        let names: Vec<String> = spec
            .args
            .iter()
            .filter(|a| !a.positional && !reserved.contains(&a.id))
            .map(|a| format!("--{}", a.id))
            .collect();
        format!(
            "accepted: options of `gearchaos {}` as `--NAME VALUE` words without spaces in a value: {}",
            spec.name,
            names.join(", ")
        )
    };
    let mut args = Args::new();
    let mut given: Vec<&str> = vec![];
    let mut words = text.split_whitespace();
    while let Some(w) = words.next() {
        if w.chars().any(char::is_control) {
            return Err(bad(format!(
                "`{w}` has a control character; {}",
                accepted()
            )));
        }
        let (name, inline) = match w.strip_prefix("--") {
            Some(n) => match n.split_once('=') {
                Some((n, v)) => (n, Some(v)),
                None => (n, None),
            },
            None => {
                let short = w
                    .strip_prefix('-')
                    .filter(|s| s.chars().count() == 1)
                    .and_then(|s| s.chars().next());
                match short.and_then(|c| spec.args.iter().find(|a| a.short == Some(c))) {
                    Some(a) => (a.id, None),
                    None => {
                        return Err(bad(format!(
                            "`{w}` is not an option (a word of its own, or a value with a space in it); {}",
                            accepted()
                        )))
                    }
                }
            }
        };
        let Some(a) = spec.args.iter().find(|a| !a.positional && a.id == name) else {
            return Err(bad(format!(
                "`--{name}` is not an option of `gearchaos {}`; {}",
                spec.name,
                accepted()
            )));
        };
        if reserved.contains(&a.id) {
            return Err(bad(format!("`--{}` {why}; {}", a.id, accepted())));
        }
        if given.contains(&a.id) && a.kind != ValueKind::Texts {
            return Err(bad(format!(
                "`--{}` is given more than once; accepted: each option once",
                a.id
            )));
        }
        if a.kind == ValueKind::Flag {
            if inline.is_some() {
                return Err(bad(format!("`--{}` is a flag and takes no value", a.id)));
            }
            args.set(a.id, Value::Flag);
            given.push(a.id);
            continue;
        }
        let value = match inline {
            Some(v) => v,
            None => match words.next() {
                Some(v) if !v.starts_with("--") => v,
                _ => return Err(bad(format!("`--{}` needs a value", a.id))),
            },
        };
        if value.chars().any(char::is_control) {
            return Err(bad(format!(
                "the value of `--{}` has a control character",
                a.id
            )));
        }
        let v =
            parse_value(a.kind, value).map_err(|m| bad(format!("`--{} {value}`: {m}", a.id)))?;
        match (args.0.get_mut(a.id), v) {
            (Some(Value::Texts(old)), Value::Texts(new)) => old.extend(new),
            (_, v) => args.set(a.id, v),
        }
        given.push(a.id);
    }
    check_and_default(spec, args, false).map_err(bad)
}

/// `text` as a value of `kind` (the command line's words, the declared
/// defaults, a front end without a parser of its own); the error states
/// what is accepted.
pub fn parse_value(kind: ValueKind, text: &str) -> Result<Value, String> {
    let number = || "accepted: a number, e.g. 0.5".to_string();
    Ok(match kind {
        ValueKind::Flag => Value::Flag,
        ValueKind::Float => Value::Float(text.parse().map_err(|_| number())?),
        ValueKind::Int => Value::Int(parse_int(text)?),
        ValueKind::Count => Value::Count(parse_count(text)?),
        ValueKind::Text => Value::Text(text.to_string()),
        ValueKind::Choice(words) => {
            if !words.contains(&text) {
                return Err(format!("accepted: one of {}", words.join(", ")));
            }
            Value::Text(text.to_string())
        }
        ValueKind::Floats => Value::Floats(
            text.split(',')
                .map(|t| t.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| "accepted: numbers separated by commas".to_string())?,
        ),
        ValueKind::Texts => Value::Texts(vec![text.to_string()]),
        ValueKind::Path => Value::Path(PathBuf::from(text)),
        ValueKind::Paths => Value::Paths(vec![PathBuf::from(text)]),
        ValueKind::Bytes => Value::Bytes(parse_bytes(text).map_err(|e| e.to_string())?),
    })
}

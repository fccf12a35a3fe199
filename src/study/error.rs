//! # Study errors: where, and what is wrong
//!
//! Owns [`StudyError`], the one error type of bad study input: a
//! [`Location`] (the file and line a value came from, or the label of the
//! override that set it, and the dotted key) and an [`ErrorKind`]. Messages
//! are one paragraph and name the accepted range. The library never names
//! command-line flags itself: an override carries the label its caller gave
//! it (the CLI labels its options).

use std::fmt;

/// Where a study value (or a missing one) came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// A study file (path as given) and the 1-based line of the key, when found.
    File {
        /// The file.
        path: String,
        /// Line of the key.
        line: Option<usize>,
    },
    /// A `KEY=VALUE` override applied on top of the files, with its label
    /// (e.g. ``override `mesh.damping_ratio=2` ``, or what a front end calls it).
    Override {
        /// How the caller names this override.
        label: String,
    },
}

/// The place of an error: origin and dotted key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// File or override.
    pub origin: Origin,
    /// The dotted key at fault, when there is one.
    pub key: Option<String>,
}

impl Location {
    /// A whole file (no key).
    pub fn file(path: &str) -> Self {
        Self {
            origin: Origin::File {
                path: path.to_string(),
                line: None,
            },
            key: None,
        }
    }

    /// The file, or override label, shown first in messages.
    pub fn source(&self) -> &str {
        match &self.origin {
            Origin::File { path, .. } => path,
            Origin::Override { label } => label,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.origin, &self.key) {
            (Origin::File { path, line }, Some(k)) => {
                write!(f, "{path}: key `{k}`")?;
                if let Some(l) = line {
                    write!(f, " (line {l})")?;
                }
                Ok(())
            }
            (
                Origin::File {
                    path,
                    line: Some(l),
                },
                None,
            ) => write!(f, "{path}: line {l}"),
            (Origin::File { path, .. }, None) => f.write_str(path),
            (Origin::Override { label }, Some(k)) => write!(f, "{label} (key `{k}`)"),
            (Origin::Override { label }, None) => f.write_str(label),
        }
    }
}

/// What is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ErrorKind {
    /// The file could not be read.
    #[error("cannot read the {what}: {message}")]
    Read {
        /// What the file is to the run (`study file`, `observations file`).
        what: &'static str,
        /// Why.
        message: String,
    },
    /// The text is not TOML.
    #[error("not valid TOML: {0}")]
    Syntax(String),
    /// Unknown key, wrong type, missing required key (as the schema says).
    #[error("{0}")]
    Schema(String),
    /// A number outside its accepted range.
    #[error("{what} = {value} is out of range; accepted: {accepted}")]
    OutOfRange {
        /// The quantity, with its unit.
        what: String,
        /// The value given.
        value: String,
        /// The accepted range.
        accepted: String,
    },
    /// Any other rule of a valid study (alternatives, consistency, ...).
    #[error("{0}")]
    Invalid(String),
}

/// A study-input error: where, and what, in one paragraph (control
/// characters of user text, e.g. a newline in a value, are shown escaped).
#[derive(Debug, Clone, PartialEq)]
pub struct StudyError {
    /// Where (boxed: errors travel in `Result`s on every path).
    pub location: Box<Location>,
    /// What.
    pub kind: ErrorKind,
}

impl fmt::Display for StudyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&escape_controls(&format!(
            "{}: {}",
            self.location, self.kind
        )))
    }
}

impl std::error::Error for StudyError {}

/// `s` with control characters (newlines, NUL, ...) escaped, so a message
/// that quotes user text stays one line.
pub fn escape_controls(s: &str) -> String {
    s.chars()
        .flat_map(|c| {
            if c.is_control() {
                c.escape_debug().collect::<Vec<_>>()
            } else {
                vec![c]
            }
        })
        .collect()
}

impl StudyError {
    /// An error of a whole file.
    pub fn of_file(path: &str, kind: ErrorKind) -> Self {
        Self {
            location: Box::new(Location::file(path)),
            kind,
        }
    }

    /// The dotted key at fault.
    pub fn key(&self) -> Option<&str> {
        self.location.key.as_deref()
    }
}

/// Collapses a multi-line message (serde, TOML) into one paragraph.
pub(crate) fn one_paragraph(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A bound as a person writes it: `1e16`, not sixteen zeros.
pub(crate) fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && (x.abs() >= 1e6 || x.abs() < 1e-3) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

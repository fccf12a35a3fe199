//! # Errors of the application layer
//!
//! Owns [`Error`], every way a run can fail, and its process exit status:
//! 2 for bad input (study files, keys, values, options, shard files and
//! result folders that cannot be used), 1 for a failed computation or a
//! failed write.

use crate::optimise::search::SearchError;
use crate::report::ReportError;
use crate::results::shard::MergeError;
use crate::results::OutputError;
use crate::study::StudyError;
use crate::trajectory::DynamicsError;

/// Any error of an entry point.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad study input (file, key, value).
    #[error(transparent)]
    Study(#[from] StudyError),
    /// The simulation of a single point failed (diverged).
    #[error("simulating {file} at Omega = {omega}: {source}")]
    Dynamics {
        /// The study file.
        file: String,
        /// The operating point.
        omega: f64,
        /// Why.
        source: DynamicsError,
    },
    /// The design search could not run.
    #[error("design search: {0}")]
    Search(#[from] SearchError),
    /// Result files could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The report could not be built or written.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// Shards could not be merged.
    #[error("cannot merge: {0}")]
    Merge(#[from] MergeError),
    /// The checkpoint journal of a run could not be opened or written.
    #[error("journal {path}: {message}")]
    Journal {
        /// The journal file.
        path: String,
        /// Why.
        message: String,
    },
    /// A Slurm job could not be submitted.
    #[error("slurm: {0}")]
    Slurm(String),
    /// A run cannot start from what it was given (a search of another
    /// study, a study without the settings the command needs).
    #[error("{0}")]
    Input(String),
    /// A transient run failed (diverged).
    #[error("{study}: the transient run failed, so no results were written: {message}")]
    Runup {
        /// Study name.
        study: String,
        /// Why.
        message: String,
    },
    /// A continuation found no branch.
    #[error("{study}: no periodic branch could be started, so no results were written ({}); start where the motion is periodic (continuation.starts), or give the period of the orbit there (continuation.period)", reasons.join("; "))]
    NoBranch {
        /// Study name.
        study: String,
        /// Why each start failed.
        reasons: Vec<String>,
    },
    /// Every point of a sweep or map failed: there is nothing to report.
    #[error("every one of the {points} points failed, so no results were written; the first failure: {first}")]
    AllFailed {
        /// Points computed.
        points: usize,
        /// The first failure's reason.
        first: String,
    },
    /// The job needs more memory than allowed.
    #[error("{file}: the {what} would hold about {need} of results in memory, more than the {limit} {source_of_limit}; reduce the points, record_periods or samples per period")]
    TooLarge {
        /// The study file.
        file: String,
        /// What is run.
        what: String,
        /// Memory needed.
        need: String,
        /// The limit.
        limit: String,
        /// Where the limit comes from.
        source_of_limit: String,
    },
}

impl Error {
    /// Process exit status: 2 for bad input (study files, keys, values,
    /// result folders the report cannot read), 1 for a failed computation or
    /// a failed write.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Study(_) | Error::TooLarge { .. } | Error::Merge(_) | Error::Input(_) => 2,
            Error::Output(_) | Error::Journal { .. } | Error::Slurm(_) => 1,
            Error::Report(r) if r.is_input() => 2,
            _ => 1,
        }
    }
}

impl From<crate::results::journal::JournalError> for Error {
    fn from(e: crate::results::journal::JournalError) -> Self {
        if e.foreign {
            // Not a journal: bad input, left untouched.
            return Error::Input(e.to_string());
        }
        Error::Journal {
            path: e.path,
            message: e.message,
        }
    }
}

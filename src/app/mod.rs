//! # The application layer: requests in, result sets out
//!
//! Owns the top of the library, the one place every front end (the
//! command line, a notebook, a pipeline) calls:
//! * [`cli`] — every command declared as data (options, value types, the
//!   study keys they override), from which a front end builds its parser;
//! * [`execute`] — a [`Request`] (command + parsed arguments) run to the
//!   end, its console text handed to a [`Progress`](crate::progress::Progress)
//!   observer; [`load`] — a study file validated with everything it
//!   declares;
//! * [`exec`] — the [`Analysis`] trait every kind implements once and the
//!   one execution path (whole, resumed, sharded, merged) for all of them;
//! * [`kinds`] — the registry: one module per analysis kind, one line each
//!   in [`kinds::KINDS`];
//! * the operations over kinds (`run`, `merge`, `slurm`, `report`,
//!   `params`), [`staged`] result sets, [`slurm`] scripts and the
//!   [`resources`] bounds.
//!
//! Errors are an [`Error`] whose [`Error::exit_code`] separates bad input
//! (2) from computation failures (1). Nothing here prints.
//!
//! ## Resource bounds
//! Before a run starts, [`resources`] estimates its memory and integration
//! steps from the validated study; a run whose memory would exceed the
//! available memory (or a given limit) is refused as bad input, and a long
//! one is announced.

pub mod cli;
mod error;
pub mod exec;
pub mod kinds;
mod ops;
pub mod resources;
pub mod slurm;
mod staging;

pub use cli::{ArgSpec, Args, CommandSpec, Value, ValueKind};
pub use error::Error;
pub use exec::{Analysis, Mode, Runnable};
pub use kinds::{BasinOutcome, OptimiseOutcome};
pub use ops::{command, commands, execute, load, prepare, Loaded, Request};
pub use staging::{
    check_out, default_out, folder_name, staged, study_inputs, MAX_FOLDER_NAME_BYTES,
    MAX_OUT_NAME_BYTES,
};

/// What a front end implements to receive progress, console text and
/// staging folders.
pub use crate::progress::Progress;
/// The interrupt state a front end's signal handler sets (and waits for a
/// result set being moved into place), and reads.
pub use crate::progress::{clear_interrupt, interrupt, interrupted, last_installed};
/// Ends a browser printing report.pdf (for an interrupt handler).
pub use crate::report::pdf::stop_printing;
/// Control characters of user text escaped, for one-line messages.
pub use crate::study::error::escape_controls;

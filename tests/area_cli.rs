//! The command line and what it writes: commands, bundled studies, figures, golden files, reports, interrupts, the layering of src/, and the unit tests of the upper layers (units_app.rs).
//!
//! One test binary per area (issue 40): the files beside it are its
//! modules, so the release library is linked, and its generic code
//! instantiated, once per area instead of once per file.
#[path = "cli.rs"]
mod cli;
mod common;
#[path = "decision.rs"]
mod decision;
#[path = "figures.rs"]
mod figures;
#[path = "golden.rs"]
mod golden;
#[path = "interrupt.rs"]
mod interrupt;
#[path = "layering.rs"]
mod layering;
#[path = "rating_cli.rs"]
mod rating_cli;
#[path = "report.rs"]
mod report;
#[path = "spur_cli.rs"]
mod spur_cli;
#[path = "studies.rs"]
mod studies;
#[path = "units_app.rs"]
mod units_app;

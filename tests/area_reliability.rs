//! Hostile input and output: study errors and the regression cases of the hostile runs, by surface (inputs, outputs, the kinds' specs).
//!
//! One test binary per area (issue 40): the files beside it are its
//! modules, so the release library is linked, and its generic code
//! instantiated, once per area instead of once per file.
mod common;
#[path = "reliability.rs"]
mod reliability;
#[path = "reliability_inputs.rs"]
mod reliability_inputs;
#[path = "reliability_outputs.rs"]
mod reliability_outputs;
#[path = "reliability_specs.rs"]
mod reliability_specs;
#[path = "study_errors.rs"]
mod study_errors;

//! The dynamics core and the models: reference systems, Floquet, classification, verdicts, starts, the gear and spur models, geometry, parameters, fuzzing, and the unit tests of the lower layers (units_core.rs).
//!
//! One test binary per area (issue 40): the files beside it are its
//! modules, so the release library is linked, and its generic code
//! instantiated, once per area instead of once per file.
#[path = "boundaries.rs"]
mod boundaries;
mod common;
#[path = "floquet.rs"]
mod floquet;
#[path = "fuzz.rs"]
mod fuzz;
#[path = "gear.rs"]
mod gear;
#[path = "geometry.rs"]
mod geometry;
#[path = "initial.rs"]
mod initial;
#[path = "meshes.rs"]
mod meshes;
#[path = "models.rs"]
mod models;
#[path = "params.rs"]
mod params;
#[path = "rating.rs"]
mod rating;
#[path = "reference.rs"]
mod reference;
#[path = "regressions.rs"]
mod regressions;
#[path = "spectrum_classify.rs"]
mod spectrum_classify;
#[path = "spur_sdof.rs"]
mod spur_sdof;
#[path = "units_core.rs"]
mod units_core;
#[path = "verdicts.rs"]
mod verdicts;

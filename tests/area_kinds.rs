//! The analyses (kinds) through the library and their commands: sweeps, continuation, basins, maps, run-up, frf, optimisation, robust design, calibration.
//!
//! One test binary per area (issue 40): the files beside it are its
//! modules, so the release library is linked, and its generic code
//! instantiated, once per area instead of once per file.
#[path = "basins.rs"]
mod basins;
#[path = "calibrate.rs"]
mod calibrate;
mod common;
#[path = "continuation.rs"]
mod continuation;
#[path = "frf.rs"]
mod frf;
#[path = "map3d.rs"]
mod map3d;
#[path = "optimise.rs"]
mod optimise;
#[path = "robust.rs"]
mod robust;
#[path = "runup.rs"]
mod runup;
#[path = "sweep.rs"]
mod sweep;

//! Scale-out: shards, merge, kill and resume, Slurm.
//!
//! One test binary per area (issue 40): the files beside it are its
//! modules, so the release library is linked, and its generic code
//! instantiated, once per area instead of once per file.
mod common;
#[path = "shards.rs"]
mod shards;
#[path = "slurm.rs"]
mod slurm;

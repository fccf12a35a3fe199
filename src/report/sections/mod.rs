//! The evidence sections of the report: the gear pair, motion regimes,
//! stability maps, design windows, robust designs, certifications,
//! calibrations, continuations, transient runs, representative motions, reproduction.
//! One file per section; [`crate::report`] assembles them in this order.

pub mod boundaries;
mod calibrate;
mod certify;
mod continuation;
mod design;
mod gear;
mod maps;
mod regimes;
mod representatives;
mod reproduce;
mod robust;
mod runup;

pub(super) use calibrate::{calibrate, calibration_verdict};
pub(super) use certify::certify;
pub(super) use continuation::continuation;
pub(super) use design::design;
pub(super) use gear::gear;
pub(super) use maps::maps;
pub(super) use regimes::regimes;
pub(super) use representatives::{representatives, represented_study};
pub(super) use reproduce::reproduce;
pub(super) use robust::robust;
pub(super) use runup::runup;

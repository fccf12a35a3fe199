//! # The numeric study keys and the knobs that move them
//!
//! Owns the schema of every numeric study key: its dotted name, what it is
//! (with unit), its accepted range and whether it is a whole number
//! ([`KeyDef`], the table [`KEYS`]). File validation and parameter sweeps
//! check values against the same definitions, so a range is stated once.
//!
//! A [`Knob`] is a parameter handle resolved once from a name (`omega`,
//! `rpm`, `damping`, `backlash`, `total_backlash`, or any numeric dotted key):
//! [`Knob::apply`] sets a value on a validated [`Case`] and gives a validated
//! case directly — the value is range-checked, the derived quantities
//! (masses, dimensionless groups, Omega from rpm) are recomputed — without
//! any TOML round trip. Alternative units (rpm/Omega, um/mm, deg/rad, torque
//! /force) are conversions on the typed value.
//!
//! In parts: `table` holds the key table [`KEYS`] and its types ([`Range`],
//! [`KeyDef`], [`Family`]), one file per section of a study under
//! `table/`; `field` the [`Field`] each key sets, and how a knob sets and
//! reads it on a case; `knob` the [`Knob`] itself; `error` the
//! [`KnobError`] of a name that does not resolve or a value a knob cannot
//! take.
//!
//! [`Case`]: super::Case

mod error;
mod field;
mod knob;
mod table;

pub use super::limits::{OMEGA_MAX, OMEGA_MIN};
pub use error::KnobError;
pub use field::Field;
pub use knob::Knob;
pub use table::{def, Family, KeyDef, Range, KEYS, MAX_STIFFNESS};

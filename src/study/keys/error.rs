//! [`KnobError`]: why a parameter name does not resolve to a [`Knob`], or
//! why a knob cannot take a value on a case.
//!
//! [`Knob`]: super::Knob

use crate::study::case::DeriveError;
use crate::study::error::num;
use serde::{Deserialize, Serialize};

/// Why [`Knob::resolve`](super::Knob::resolve) or
/// [`Knob::apply`](super::Knob::apply) failed. Every message is one line
/// and names what is accepted. Serialisable: shard files and journals carry
/// the failed points of a sweep with their reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "reason")]
pub enum KnobError {
    /// The name is neither a knob nor a dotted study key.
    #[error("unknown parameter `{name}`; accepted: omega, rpm, damping, backlash, total_backlash, or a numeric dotted study key such as mesh.damping_ratio")]
    UnknownParameter {
        /// The name given.
        name: String,
    },
    /// `rpm` in a study without physical scales.
    #[error("`rpm` needs physical scales; this dimensionless study has none (use `omega`)")]
    RpmWithoutScales,
    /// `backlash` / `total_backlash` in a dimensionless study.
    #[error("`{name}` needs a physical study (in a dimensionless one, b is the length unit)")]
    BacklashDimensionless {
        /// `backlash` or `total_backlash`.
        name: String,
    },
    /// A dotted name that is not a numeric study key.
    #[error("`{key}` is not a numeric study key; accepted: omega, rpm, damping, backlash, total_backlash, or a numeric key listed in docs/study-keys.md")]
    NotNumericKey {
        /// The dotted name.
        key: String,
    },
    /// A key of the other family: a `[dimensionless]` group in a physical
    /// study, or a physical parameter in a dimensionless one.
    #[error("{}", wrong_family(key, *physical_study))]
    WrongFamily {
        /// The key.
        key: String,
        /// Whether the study gives physical parameters (the key is then a
        /// dimensionless group).
        physical_study: bool,
    },
    /// A key of another model than the study's (a spur-sdof parameter in
    /// a helical study, a bearing or helix key in a spur-sdof one).
    #[error(
        "`{key}` is not a parameter of the {model} model this study runs; accepted: {accepted}"
    )]
    WrongModel {
        /// The key.
        key: String,
        /// The study's model.
        model: String,
        /// What the study accepts instead.
        accepted: String,
    },
    /// A key of the `[gear]` drawing (derived once, not a knob).
    #[error("`{key}` is a key of the [gear] drawing, which is derived once; sweep a model key instead (e.g. backlash, damping, mesh.stiffness_n_per_m)")]
    GearDrawing {
        /// The key.
        key: String,
    },
    /// A key of the `[rating]` section (it rates the loads, not a knob).
    #[error("`{key}` is a key of the [rating] section, which rates the loads of the motion and does not change it; sweep a model key instead (e.g. backlash, damping, rpm)")]
    Rating {
        /// The key.
        key: String,
    },
    /// A key that sets only the physical units of a dimensionless study.
    #[error("`{key}` only sets the physical units of a dimensionless study, not its dynamics; sweep a dimensionless group instead")]
    UnitsOnly {
        /// The key.
        key: String,
    },
    /// The value is outside the knob's accepted range.
    #[error("{what} = {} is out of range; accepted: {accepted}", num(*value))]
    OutOfRange {
        /// What the knob is (with unit).
        what: String,
        /// The value given.
        #[serde(with = "crate::grid::any_f64")]
        value: f64,
        /// The accepted range, as written in messages.
        accepted: String,
    },
    /// A speed in rpm on a case without physical scales.
    #[error("a speed in rpm needs physical scales; this study has none")]
    SpeedWithoutScales,
    /// The knob sets a field the case's form (physical or dimensionless)
    /// does not have.
    #[error("`{key}` does not apply to a {} study", if *physical_study { "physical" } else { "dimensionless" })]
    NotApplicable {
        /// The knob's name.
        key: String,
        /// Whether the study is physical.
        physical_study: bool,
    },
    /// An angle of a dimensionless study that gives the direction cosines
    /// instead of the angles.
    #[error("`{key}`: this study gives the direction cosines cc and cs directly, not the angles")]
    AnglesNotGiven {
        /// The knob's name.
        key: String,
    },
    /// A quantity derived from the new value is out of its range.
    #[error(transparent)]
    Derived(#[from] DeriveError),
}

fn wrong_family(key: &str, physical_study: bool) -> String {
    if physical_study {
        format!("`{key}` belongs to [dimensionless] groups; this study gives physical parameters")
    } else {
        format!("`{key}` is a physical parameter; this study gives [dimensionless] groups")
    }
}

/// Read back as written; the key is resolved to the key table's own
/// `&'static str` (which is why this lives with the table, not with
/// [`DeriveError`]).
impl<'de> serde::Deserialize<'de> for DeriveError {
    /// As written; the key is read back as the key of the table.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        struct Record {
            key: String,
            message: String,
        }
        let r = Record::deserialize(d)?;
        let key = super::def(&r.key).map(|d| d.key).ok_or_else(|| {
            serde::de::Error::custom(format!("`{}` is not a numeric study key", r.key))
        })?;
        Ok(DeriveError {
            key,
            message: r.message,
        })
    }
}

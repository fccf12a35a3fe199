//! The keys of the spur pair's `[model]` section (`kind = "spur-sdof"`,
//! dimensionless form): they set the same fields as the dimensionless
//! groups they are (damping ratio, load, excitation amplitude).

use super::{Family, Field, KeyDef, Range};

/// The `model.*` keys.
pub(super) const KEYS: &[KeyDef] = &[
    key!(
        "model.zeta",
        "spur-pair damping ratio zeta",
        Range::open(0.0, 1.0),
        Field::DimZetaM,
        Model
    ),
    key!(
        "model.f_m",
        "spur-pair mean load F_m",
        Range::open_closed(0.0, 1e6),
        Field::DimFm,
        Model
    ),
    key!(
        "model.f_e",
        "spur-pair excitation amplitude F_e",
        Range::closed(0.0, 1e6),
        Field::DimEa,
        Model
    ),
];

//! The keys of a dimensionless study: `[dimensionless]` groups and the
//! physical units that only scale its results.

use super::{Family, Field, KeyDef, Range, MAX_STIFFNESS, RATIO, TEETH};

/// The `dimensionless.*` keys.
pub(super) const KEYS: &[KeyDef] = &[
    key!(
        "dimensionless.cc",
        "tangential direction cosine cc",
        Range::open_closed(0.0, 1.0),
        Field::DimCc,
        Dimensionless
    ),
    key!(
        "dimensionless.cs",
        "axial direction cosine cs",
        Range::closed(-1.0, 1.0),
        Field::DimCs,
        Dimensionless
    ),
    key!(
        "dimensionless.pressure_angle_deg",
        "pressure angle (deg)",
        Range::open_closed(0.0, 60.0),
        Field::DimPressureAngle,
        Dimensionless
    ),
    key!(
        "dimensionless.helix_angle_deg",
        "helix angle (deg)",
        Range::open_closed(-60.0, 60.0),
        Field::DimHelixAngle,
        Dimensionless
    ),
    key!(
        "dimensionless.mu_1",
        "mass ratio mu_1 = m_e/m_1",
        Range::closed(0.0, 1e3),
        Field::DimMu(0),
        Dimensionless
    ),
    key!(
        "dimensionless.mu_2",
        "mass ratio mu_2 = m_e/m_2",
        Range::closed(0.0, 1e3),
        Field::DimMu(1),
        Dimensionless
    ),
    key!(
        "dimensionless.r_1y",
        "frequency ratio r_1y",
        Range::open_closed(0.0, 1e4),
        Field::DimR(0),
        Dimensionless
    ),
    key!(
        "dimensionless.r_1z",
        "frequency ratio r_1z",
        Range::open_closed(0.0, 1e4),
        Field::DimR(1),
        Dimensionless
    ),
    key!(
        "dimensionless.r_2y",
        "frequency ratio r_2y",
        Range::open_closed(0.0, 1e4),
        Field::DimR(2),
        Dimensionless
    ),
    key!(
        "dimensionless.r_2z",
        "frequency ratio r_2z",
        Range::open_closed(0.0, 1e4),
        Field::DimR(3),
        Dimensionless
    ),
    key!(
        "dimensionless.zeta_bearing",
        "bearing damping ratio",
        RATIO,
        Field::DimZetaBearingAll,
        Dimensionless
    ),
    key!(
        "dimensionless.zeta_1y",
        "bearing damping ratio",
        RATIO,
        Field::DimZetaBearing(0),
        Dimensionless
    ),
    key!(
        "dimensionless.zeta_1z",
        "bearing damping ratio",
        RATIO,
        Field::DimZetaBearing(1),
        Dimensionless
    ),
    key!(
        "dimensionless.zeta_2y",
        "bearing damping ratio",
        RATIO,
        Field::DimZetaBearing(2),
        Dimensionless
    ),
    key!(
        "dimensionless.zeta_2z",
        "bearing damping ratio",
        RATIO,
        Field::DimZetaBearing(3),
        Dimensionless
    ),
    key!(
        "dimensionless.zeta_m",
        "mesh damping ratio",
        RATIO,
        Field::DimZetaM,
        Dimensionless
    ),
    key!(
        "dimensionless.f_m",
        "dimensionless load F_m",
        Range::open_closed(0.0, 1e6),
        Field::DimFm,
        Dimensionless
    ),
    key!(
        "dimensionless.e_0",
        "mean error e_0/b",
        Range::closed(-1e6, 1e6),
        Field::DimE0,
        Dimensionless
    ),
    key!(
        "dimensionless.e_a",
        "error amplitude e_a/b",
        Range::closed(0.0, 1e6),
        Field::DimEa,
        Dimensionless
    ),
    key!(
        "dimensionless.phase_rad",
        "phase (rad)",
        Range::closed(-100.0, 100.0),
        Field::DimPhase,
        Dimensionless
    ),
    key!(
        "dimensionless.natural_frequency_rad_s",
        "natural frequency (rad/s)",
        Range::open_closed(0.0, 1e9),
        Field::DimUnits,
        Dimensionless
    ),
    key!(
        "dimensionless.teeth_pinion",
        "pinion teeth",
        TEETH,
        Field::DimUnits,
        Dimensionless
    ),
    key!(
        "dimensionless.half_backlash_mm",
        "half backlash (mm)",
        Range::open_closed(0.0, 10.0),
        Field::DimUnits,
        Dimensionless
    ),
    key!(
        "dimensionless.mesh_stiffness_n_per_m",
        "mesh stiffness (N/m)",
        Range::open_closed(0.0, MAX_STIFFNESS),
        Field::DimUnits,
        Dimensionless
    ),
];

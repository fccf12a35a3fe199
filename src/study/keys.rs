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

use super::case::{Backlash, Case, Load, Pair, Phase, Speed};
use super::error::{num, ErrorKind};

/// Accepted values of a numeric key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// A finite real number between the bounds.
    Real {
        /// Lower bound.
        lo: f64,
        /// Whether `lo` itself is accepted.
        lo_incl: bool,
        /// Upper bound.
        hi: f64,
        /// Whether `hi` itself is accepted.
        hi_incl: bool,
    },
    /// A whole number between the bounds (inclusive).
    Whole {
        /// Lower bound.
        lo: i64,
        /// Upper bound.
        hi: i64,
    },
}

impl Range {
    const fn open_closed(lo: f64, hi: f64) -> Range {
        Range::Real {
            lo,
            lo_incl: false,
            hi,
            hi_incl: true,
        }
    }
    const fn closed(lo: f64, hi: f64) -> Range {
        Range::Real {
            lo,
            lo_incl: true,
            hi,
            hi_incl: true,
        }
    }
    const fn open(lo: f64, hi: f64) -> Range {
        Range::Real {
            lo,
            lo_incl: false,
            hi,
            hi_incl: false,
        }
    }

    /// Whether `v` is accepted.
    pub fn accepts(&self, v: f64) -> bool {
        match *self {
            Range::Real {
                lo,
                lo_incl,
                hi,
                hi_incl,
            } => {
                v.is_finite()
                    && (if lo_incl { v >= lo } else { v > lo })
                    && (if hi_incl { v <= hi } else { v < hi })
            }
            Range::Whole { lo, hi } => {
                v.is_finite() && v.fract() == 0.0 && v >= lo as f64 && v <= hi as f64
            }
        }
    }

    /// The accepted range as a person writes it.
    pub fn accepted(&self) -> String {
        match *self {
            Range::Real {
                lo,
                lo_incl,
                hi,
                hi_incl,
            } => format!(
                "{} {} value {} {}",
                num(lo),
                if lo_incl { "<=" } else { "<" },
                if hi_incl { "<=" } else { "<" },
                num(hi)
            ),
            Range::Whole { lo, hi } => format!("whole number {lo} <= value <= {hi}"),
        }
    }
}

/// Which field of a [`Case`] a key sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Field {
    TeethPinion,
    TeethGear,
    MeshRadius(usize),
    NormalModule,
    PressureAngle,
    HelixAngle,
    FaceWidth,
    Density,
    Mass(usize),
    Inertia(usize),
    MeshStiffness,
    HalfBacklashMm,
    TotalBacklashUm,
    MeshDamping,
    TeMean,
    TeAmplitude,
    TePhaseDeg,
    TePhaseRad,
    BearingStiffnessAll,
    BearingDampingAll,
    /// `[gear][direction]`.
    BearingStiffness(usize, usize),
    /// `[gear][direction]`.
    BearingDamping(usize, usize),
    PinionTorque,
    TangentialForce,
    Omega,
    PinionSpeedRpm,
    DimCc,
    DimCs,
    DimPressureAngle,
    DimHelixAngle,
    DimMu(usize),
    DimR(usize),
    DimZetaBearingAll,
    DimZetaBearing(usize),
    DimZetaM,
    DimFm,
    DimE0,
    DimEa,
    DimPhase,
    /// Sets only the physical units of a dimensionless study: not a knob.
    DimUnits,
    /// A key of the `[gear]` drawing: validated, not a knob (the drawing is
    /// derived once).
    GearDrawing,
    MinStepsPerPeriod,
    StepsPerMode,
    TransientMin,
    TransientMax,
    SettleFactor,
    RecordPeriods,
    MinSamplesPerPeriod,
    MaxPeriod,
    PoincareTolerance,
    LleTolerance,
    ZeroOneThreshold,
    BroadbandThreshold,
    CurveOrderFraction,
    ShootingTolerance,
    ShootingIterations,
    SettlePeriods,
    RecordPeriodsMax,
}

/// Which part of a study a key belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Physical parameters (`[geometry]`, `[mesh]`, ...).
    Physical,
    /// Dimensionless groups (`[dimensionless]`).
    Dimensionless,
    /// `[operating]`, `[solver]`, `[classify]`: any study.
    Any,
}

/// One numeric study key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyDef {
    /// Dotted key.
    pub key: &'static str,
    /// What it is, with unit (used in messages).
    pub what: &'static str,
    /// Accepted values.
    pub range: Range,
    /// The case field it sets.
    pub field: Field,
    /// Which studies have it.
    pub family: Family,
}

impl KeyDef {
    /// Checks `v` against the range.
    pub fn check(&self, v: f64) -> Result<f64, ErrorKind> {
        if self.range.accepts(v) {
            Ok(v)
        } else {
            Err(ErrorKind::OutOfRange {
                what: self.what.to_string(),
                value: num(v),
                accepted: self.range.accepted(),
            })
        }
    }

    /// Whether the key takes whole numbers.
    pub fn is_whole(&self) -> bool {
        matches!(self.range, Range::Whole { .. })
    }
}

/// Largest accepted stiffness, N/m.
pub const MAX_STIFFNESS: f64 = 1e16;
/// Smallest accepted Omega: below it a mesh period holds more than ~70,000
/// steps of the fastest mode and a point costs minutes (the seed's range
/// starts at 0.0273).
pub const OMEGA_MIN: f64 = 1e-3;
/// Largest accepted Omega.
pub const OMEGA_MAX: f64 = 100.0;

macro_rules! key {
    ($key:expr, $what:expr, $range:expr, $field:expr, $fam:ident) => {
        KeyDef {
            key: $key,
            what: $what,
            range: $range,
            field: $field,
            family: Family::$fam,
        }
    };
}

const TEETH: Range = Range::Whole { lo: 1, hi: 10_000 };
const RATIO: Range = Range::closed(0.0, 10.0);
const BEAR_K: Range = Range::open_closed(0.0, MAX_STIFFNESS);

/// Every numeric study key.
pub static KEYS: &[KeyDef] = &[
    key!(
        "gear.teeth",
        "number of teeth",
        Range::Whole { lo: 5, hi: 1000 },
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.normal_module_mm",
        "normal module (mm)",
        Range::Real {
            lo: 0.1,
            lo_incl: true,
            hi: 70.0,
            hi_incl: true
        },
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.normal_pressure_angle_deg",
        "normal pressure angle (deg)",
        Range::Real {
            lo: 10.0,
            lo_incl: true,
            hi: 35.0,
            hi_incl: true
        },
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.helix_angle_deg",
        "helix angle magnitude (deg)",
        Range::Real {
            lo: 0.0,
            lo_incl: true,
            hi: 45.0,
            hi_incl: true
        },
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.face_width_mm",
        "face width (mm)",
        Range::open_closed(0.0, 1e4),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.profile_shift_pinion",
        "profile shift coefficient",
        Range::Real {
            lo: -1.0,
            lo_incl: true,
            hi: 1.5,
            hi_incl: true
        },
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.profile_shift_gear",
        "profile shift coefficient",
        Range::Real {
            lo: -1.0,
            lo_incl: true,
            hi: 1.5,
            hi_incl: true
        },
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.centre_distance_mm",
        "centre distance (mm)",
        Range::open_closed(0.0, 1e5),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.tip_diameter_mm",
        "tip diameter (mm)",
        Range::open_closed(0.0, 1e5),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.rack_addendum",
        "basic rack addendum h_aP / m_n",
        Range::open_closed(0.0, 2.0),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.rack_dedendum",
        "basic rack dedendum h_fP / m_n",
        Range::open_closed(0.0, 2.5),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.rack_root_radius",
        "basic rack root radius rho_fP / m_n",
        Range::closed(0.0, 1.0),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.mass_kg",
        "mass (kg)",
        Range::open_closed(0.0, 1e7),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.inertia_kg_m2",
        "polar moment of inertia (kg m^2)",
        Range::open_closed(0.0, 1e7),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.rim_diameter_mm",
        "rim diameter (mm)",
        Range::open_closed(0.0, 1e5),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.bore_diameter_mm",
        "bore diameter (mm)",
        Range::closed(0.0, 1e5),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.youngs_modulus_gpa",
        "Young's modulus (GPa)",
        Range::open_closed(0.0, 1000.0),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.poisson_ratio",
        "Poisson's ratio",
        Range::Real {
            lo: 0.0,
            lo_incl: true,
            hi: 0.5,
            hi_incl: false
        },
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.density_kg_m3",
        "density (kg/m^3)",
        Range::open_closed(0.0, 1e5),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.thermal_expansion_per_k",
        "thermal expansion (1/K)",
        Range::closed(0.0, 1e-3),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.accuracy_grade",
        "ISO 1328-1 accuracy grade",
        Range::Whole { lo: 1, hi: 12 },
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.tip_relief_um",
        "tip relief C_a (um)",
        Range::closed(0.0, 1000.0),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.application_factor",
        "application factor K_A",
        Range::closed(1.0, 10.0),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.harmonics",
        "stiffness harmonics from the contact lines",
        Range::Whole { lo: 1, hi: 64 },
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.backlash.total_normal_um",
        "total normal backlash (um)",
        Range::open_closed(0.0, 2e4),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.backlash.tooth_thickness_allowance_pinion_um",
        "normal tooth-thickness allowance [upper, lower] (um)",
        Range::closed(-1e4, 1e4),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.backlash.tooth_thickness_allowance_gear_um",
        "normal tooth-thickness allowance [upper, lower] (um)",
        Range::closed(-1e4, 1e4),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.backlash.centre_distance_allowance_um",
        "centre-distance allowance [lower, upper] (um)",
        Range::closed(-1e4, 1e4),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.thermal.gear_temperature_c",
        "gear temperature (deg C)",
        Range::closed(-100.0, 400.0),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.thermal.housing_temperature_c",
        "housing temperature (deg C)",
        Range::closed(-100.0, 400.0),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.thermal.reference_temperature_c",
        "assembly temperature (deg C)",
        Range::closed(-100.0, 400.0),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "gear.thermal.housing_expansion_per_k",
        "housing thermal expansion (1/K)",
        Range::closed(0.0, 1e-3),
        Field::GearDrawing,
        Physical
    ),
    key!(
        "geometry.teeth_pinion",
        "pinion teeth",
        TEETH,
        Field::TeethPinion,
        Physical
    ),
    key!(
        "geometry.teeth_gear",
        "gear teeth",
        TEETH,
        Field::TeethGear,
        Physical
    ),
    key!(
        "geometry.mesh_radius_pinion_mm",
        "pinion mesh radius (mm)",
        Range::open_closed(0.0, 1e4),
        Field::MeshRadius(0),
        Physical
    ),
    key!(
        "geometry.mesh_radius_gear_mm",
        "gear mesh radius (mm)",
        Range::open_closed(0.0, 1e4),
        Field::MeshRadius(1),
        Physical
    ),
    key!(
        "geometry.normal_module_mm",
        "normal module (mm)",
        Range::open_closed(0.0, 100.0),
        Field::NormalModule,
        Physical
    ),
    key!(
        "geometry.pressure_angle_deg",
        "pressure angle (deg)",
        Range::open_closed(0.0, 60.0),
        Field::PressureAngle,
        Physical
    ),
    key!(
        "geometry.helix_angle_deg",
        "helix angle (deg, sign = hand)",
        Range::open(-60.0, 60.0),
        Field::HelixAngle,
        Physical
    ),
    key!(
        "geometry.face_width_mm",
        "face width (mm)",
        Range::open_closed(0.0, 1e4),
        Field::FaceWidth,
        Physical
    ),
    key!(
        "geometry.density_kg_m3",
        "density (kg/m^3)",
        Range::open_closed(0.0, 1e5),
        Field::Density,
        Physical
    ),
    key!(
        "geometry.mass_pinion_kg",
        "mass (kg)",
        Range::open_closed(0.0, 1e7),
        Field::Mass(0),
        Physical
    ),
    key!(
        "geometry.mass_gear_kg",
        "mass (kg)",
        Range::open_closed(0.0, 1e7),
        Field::Mass(1),
        Physical
    ),
    key!(
        "geometry.inertia_pinion_kg_m2",
        "polar moment of inertia (kg m^2)",
        Range::open_closed(0.0, 1e7),
        Field::Inertia(0),
        Physical
    ),
    key!(
        "geometry.inertia_gear_kg_m2",
        "polar moment of inertia (kg m^2)",
        Range::open_closed(0.0, 1e7),
        Field::Inertia(1),
        Physical
    ),
    key!(
        "mesh.stiffness_n_per_m",
        "mean mesh stiffness (N/m)",
        Range::open_closed(0.0, MAX_STIFFNESS),
        Field::MeshStiffness,
        Physical
    ),
    key!(
        "mesh.half_backlash_mm",
        "half backlash (mm)",
        Range::open_closed(0.0, 10.0),
        Field::HalfBacklashMm,
        Physical
    ),
    key!(
        "mesh.total_backlash_um",
        "total backlash (um)",
        Range::open_closed(0.0, 2e4),
        Field::TotalBacklashUm,
        Physical
    ),
    key!(
        "mesh.damping_ratio",
        "mesh damping ratio",
        RATIO,
        Field::MeshDamping,
        Physical
    ),
    key!(
        "transmission_error.mean_um",
        "mean transmission error (um)",
        Range::closed(-1e5, 1e5),
        Field::TeMean,
        Physical
    ),
    key!(
        "transmission_error.amplitude_um",
        "transmission error amplitude (um)",
        Range::closed(0.0, 1e5),
        Field::TeAmplitude,
        Physical
    ),
    key!(
        "transmission_error.phase_deg",
        "phase (deg)",
        Range::closed(-3600.0, 3600.0),
        Field::TePhaseDeg,
        Physical
    ),
    key!(
        "transmission_error.phase_rad",
        "phase (rad)",
        Range::closed(-100.0, 100.0),
        Field::TePhaseRad,
        Physical
    ),
    key!(
        "bearings.stiffness_n_per_m",
        "bearing stiffness (N/m)",
        BEAR_K,
        Field::BearingStiffnessAll,
        Physical
    ),
    key!(
        "bearings.damping_ratio",
        "bearing damping ratio",
        RATIO,
        Field::BearingDampingAll,
        Physical
    ),
    key!(
        "bearings.pinion_y_stiffness_n_per_m",
        "bearing stiffness (N/m)",
        BEAR_K,
        Field::BearingStiffness(0, 0),
        Physical
    ),
    key!(
        "bearings.pinion_z_stiffness_n_per_m",
        "bearing stiffness (N/m)",
        BEAR_K,
        Field::BearingStiffness(0, 1),
        Physical
    ),
    key!(
        "bearings.gear_y_stiffness_n_per_m",
        "bearing stiffness (N/m)",
        BEAR_K,
        Field::BearingStiffness(1, 0),
        Physical
    ),
    key!(
        "bearings.gear_z_stiffness_n_per_m",
        "bearing stiffness (N/m)",
        BEAR_K,
        Field::BearingStiffness(1, 1),
        Physical
    ),
    key!(
        "bearings.pinion_y_damping_ratio",
        "bearing damping ratio",
        RATIO,
        Field::BearingDamping(0, 0),
        Physical
    ),
    key!(
        "bearings.pinion_z_damping_ratio",
        "bearing damping ratio",
        RATIO,
        Field::BearingDamping(0, 1),
        Physical
    ),
    key!(
        "bearings.gear_y_damping_ratio",
        "bearing damping ratio",
        RATIO,
        Field::BearingDamping(1, 0),
        Physical
    ),
    key!(
        "bearings.gear_z_damping_ratio",
        "bearing damping ratio",
        RATIO,
        Field::BearingDamping(1, 1),
        Physical
    ),
    key!(
        "load.pinion_torque_nm",
        "pinion torque (N m)",
        Range::open_closed(0.0, 1e9),
        Field::PinionTorque,
        Physical
    ),
    key!(
        "load.tangential_force_n",
        "tangential load (N)",
        Range::open_closed(0.0, 1e10),
        Field::TangentialForce,
        Physical
    ),
    key!(
        "operating.omega",
        "mesh frequency ratio Omega",
        Range::closed(OMEGA_MIN, OMEGA_MAX),
        Field::Omega,
        Any
    ),
    key!(
        "operating.pinion_speed_rpm",
        "pinion speed (rpm)",
        Range::open_closed(0.0, 1e7),
        Field::PinionSpeedRpm,
        Any
    ),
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
    key!(
        "solver.min_steps_per_period",
        "least steps per mesh period",
        Range::Whole { lo: 8, hi: 1 << 22 },
        Field::MinStepsPerPeriod,
        Any
    ),
    key!(
        "solver.steps_per_mode",
        "least steps per period of the fastest mode",
        Range::Whole { lo: 8, hi: 1 << 16 },
        Field::StepsPerMode,
        Any
    ),
    key!(
        "solver.transient_periods_min",
        "least transient mesh periods",
        Range::Whole {
            lo: 0,
            hi: 10_000_000
        },
        Field::TransientMin,
        Any
    ),
    key!(
        "solver.transient_periods_max",
        "most transient mesh periods",
        Range::Whole {
            lo: 0,
            hi: 10_000_000
        },
        Field::TransientMax,
        Any
    ),
    key!(
        "solver.settle_factor",
        "settle factor",
        Range::open(0.0, 1.0),
        Field::SettleFactor,
        Any
    ),
    key!(
        "solver.record_periods",
        "recorded mesh periods",
        Range::Whole {
            lo: 8,
            hi: 10_000_000
        },
        Field::RecordPeriods,
        Any
    ),
    key!(
        "solver.min_samples_per_period",
        "least time-history samples per mesh period",
        Range::Whole { lo: 4, hi: 1 << 16 },
        Field::MinSamplesPerPeriod,
        Any
    ),
    key!(
        "classify.max_period",
        "largest period searched",
        Range::Whole { lo: 1, hi: 4096 },
        Field::MaxPeriod,
        Any
    ),
    key!(
        "classify.poincare_tolerance",
        "Poincaré tolerance",
        Range::open_closed(0.0, 1.0),
        Field::PoincareTolerance,
        Any
    ),
    key!(
        "classify.lle_tolerance",
        "LLE tolerance (per unit tau)",
        Range::open_closed(0.0, 10.0),
        Field::LleTolerance,
        Any
    ),
    key!(
        "classify.zero_one_threshold",
        "0-1 test threshold K",
        Range::closed(0.0, 1.0),
        Field::ZeroOneThreshold,
        Any
    ),
    key!(
        "classify.broadband_threshold",
        "broadband fraction threshold",
        Range::closed(0.0, 1.0),
        Field::BroadbandThreshold,
        Any
    ),
    key!(
        "classify.curve_order_fraction",
        "closed-curve order fraction",
        Range::closed(0.0, 1.0),
        Field::CurveOrderFraction,
        Any
    ),
    key!(
        "solver.shooting_tolerance",
        "shooting residual tolerance (units of b)",
        Range::open_closed(0.0, 1.0),
        Field::ShootingTolerance,
        Any
    ),
    key!(
        "solver.shooting_iterations",
        "most Newton iterations",
        Range::Whole { lo: 1, hi: 1000 },
        Field::ShootingIterations,
        Any
    ),
    key!(
        "solver.settle_periods",
        "mesh periods settled before shooting",
        Range::Whole {
            lo: 1,
            hi: 1_000_000
        },
        Field::SettlePeriods,
        Any
    ),
    key!(
        "solver.record_periods_max",
        "most recorded mesh periods after extensions",
        Range::Whole {
            lo: 8,
            hi: 10_000_000
        },
        Field::RecordPeriodsMax,
        Any
    ),
];

/// The definition of a numeric key.
pub fn def(key: &str) -> Option<&'static KeyDef> {
    KEYS.iter().find(|d| d.key == key)
}

/// A parameter handle: what a sweep, map axis or design variable moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Knob {
    /// Mesh frequency ratio Omega.
    Omega,
    /// Pinion speed, rpm.
    Rpm,
    /// A numeric study key.
    Key(&'static KeyDef),
}

impl Knob {
    /// Resolves a parameter name for `case`: `omega`, `rpm`, `damping` (mesh
    /// damping ratio), `backlash` (half backlash, mm), `total_backlash` (um),
    /// or a numeric dotted study key.
    pub fn resolve(name: &str, case: &Case) -> Result<Knob, String> {
        let physical = matches!(case.pair, Pair::Physical(_));
        let key = match name {
            "omega" => return Ok(Knob::Omega),
            "rpm" if case.rpm_per_omega().is_some() => return Ok(Knob::Rpm),
            "rpm" => return Err("`rpm` needs physical scales; this dimensionless study has none (use `omega`)".into()),
            "damping" if physical => "mesh.damping_ratio",
            "damping" => "dimensionless.zeta_m",
            "backlash" if physical => "mesh.half_backlash_mm",
            "total_backlash" if physical => "mesh.total_backlash_um",
            "backlash" | "total_backlash" => return Err(format!("`{name}` needs a physical study (in a dimensionless one, b is the length unit)")),
            key if key.contains('.') => key,
            other => {
                return Err(format!(
                    "unknown parameter `{other}`; accepted: omega, rpm, damping, backlash, total_backlash, or a numeric dotted study key such as mesh.damping_ratio"
                ))
            }
        };
        let d = def(key).ok_or_else(|| {
            format!("`{key}` is not a numeric study key; accepted: omega, rpm, damping, backlash, total_backlash, or a numeric key listed in docs/study-keys.md")
        })?;
        match (d.family, physical) {
            (Family::Dimensionless, true) => Err(format!(
                "`{key}` belongs to [dimensionless] groups; this study gives physical parameters"
            )),
            (Family::Physical, false) => Err(format!(
                "`{key}` is a physical parameter; this study gives [dimensionless] groups"
            )),
            _ if d.field == Field::GearDrawing => Err(format!(
                "`{key}` is a key of the [gear] drawing, which is derived once; sweep a model key instead (e.g. backlash, damping, mesh.stiffness_n_per_m)"
            )),
            _ if d.field == Field::DimUnits => Err(format!(
                "`{key}` only sets the physical units of a dimensionless study, not its dynamics; sweep a dimensionless group instead"
            )),
            _ => Ok(Knob::Key(d)),
        }
    }

    /// The knob of a dotted key name or `omega` / `rpm`, without a case
    /// (reading results back).
    pub fn by_name(name: &str) -> Option<Knob> {
        match name {
            "omega" => Some(Knob::Omega),
            "rpm" => Some(Knob::Rpm),
            k => def(k).map(Knob::Key),
        }
    }

    /// Short name for CSV headers and records (`omega`, `rpm` or the key).
    pub fn name(&self) -> &'static str {
        match self {
            Knob::Omega => "omega",
            Knob::Rpm => "rpm",
            Knob::Key(d) => d.key,
        }
    }

    /// Axis label with unit.
    pub fn label(&self) -> String {
        match self {
            Knob::Omega => "Omega = w_mesh / w_n".into(),
            Knob::Rpm => "pinion speed (rpm)".into(),
            Knob::Key(d) => match d.key {
                "mesh.damping_ratio" | "dimensionless.zeta_m" => "mesh damping ratio zeta_m".into(),
                "mesh.half_backlash_mm" => "half backlash b (mm)".into(),
                "mesh.total_backlash_um" => "total backlash 2b (um)".into(),
                other => other.to_string(),
            },
        }
    }

    /// Whether the value is a speed (intervals get rpm bounds).
    pub fn is_speed(&self) -> bool {
        matches!(self, Knob::Omega | Knob::Rpm)
    }

    /// Whether the knob takes whole numbers only.
    pub fn is_whole(&self) -> bool {
        matches!(self, Knob::Key(d) if d.is_whole())
    }

    /// The accepted values of the knob itself (before derived checks).
    pub fn range(&self) -> Range {
        match self {
            Knob::Omega => Range::closed(OMEGA_MIN, OMEGA_MAX),
            Knob::Rpm => Range::open_closed(0.0, 1e7),
            Knob::Key(d) => d.range,
        }
    }

    fn what(&self) -> &'static str {
        match self {
            Knob::Omega => "mesh frequency ratio Omega",
            Knob::Rpm => "pinion speed (rpm)",
            Knob::Key(d) => d.what,
        }
    }

    /// `case` with this knob at `v`, validated: `v` in the knob's range and
    /// every derived quantity in its own. The error says why, in one line.
    pub fn apply(&self, case: &Case, v: f64) -> Result<Case, String> {
        if !self.range().accepts(v) {
            return Err(format!(
                "{} = {} is out of range; accepted: {}",
                self.what(),
                num(v),
                self.range().accepted()
            ));
        }
        let mut c = case.clone();
        set(&mut c, self, v)?;
        c.derive().map_err(|e| e.message)?;
        Ok(c)
    }

    /// The knob's current value in `case` (through the key's alternative
    /// unit when the study states the other one).
    pub fn get(&self, case: &Case) -> Option<f64> {
        get(case, self)
    }
}

fn field(knob: &Knob) -> Field {
    match knob {
        Knob::Omega => Field::Omega,
        Knob::Rpm => Field::PinionSpeedRpm,
        Knob::Key(d) => d.field,
    }
}

fn set(c: &mut Case, knob: &Knob, v: f64) -> Result<(), String> {
    let f = field(knob);
    match f {
        Field::Omega => c.speed = Speed::Omega(v),
        Field::PinionSpeedRpm => {
            if c.rpm_per_omega().is_none() {
                return Err("a speed in rpm needs physical scales; this study has none".into());
            }
            c.speed = Speed::Rpm(v)
        }
        Field::MinStepsPerPeriod => c.solver.min_steps_per_period = v as usize,
        Field::StepsPerMode => c.solver.steps_per_mode = v as usize,
        Field::TransientMin => c.solver.transient_periods_min = v as usize,
        Field::TransientMax => c.solver.transient_periods_max = v as usize,
        Field::SettleFactor => c.solver.settle_factor = v,
        Field::RecordPeriods => c.solver.record_periods = v as usize,
        Field::MinSamplesPerPeriod => c.solver.min_samples_per_period = v as usize,
        Field::MaxPeriod => c.classify.max_period = v as usize,
        Field::PoincareTolerance => c.classify.poincare_tolerance = v,
        Field::LleTolerance => c.classify.lle_tolerance = v,
        Field::ZeroOneThreshold => c.classify.zero_one_threshold = v,
        Field::BroadbandThreshold => c.classify.broadband_threshold = v,
        Field::CurveOrderFraction => c.classify.curve_order_fraction = v,
        Field::ShootingTolerance => c.solver.shooting_tolerance = v,
        Field::ShootingIterations => c.solver.shooting_iterations = v as usize,
        Field::SettlePeriods => c.solver.settle_periods = v as usize,
        Field::RecordPeriodsMax => c.solver.record_periods_max = v as usize,
        _ => match &mut c.pair {
            Pair::Physical(p) => match f {
                Field::TeethPinion => p.teeth[0] = v as u32,
                Field::TeethGear => p.teeth[1] = v as u32,
                Field::MeshRadius(i) => p.mesh_radius_m[i] = v * 1e-3,
                Field::NormalModule => p.normal_module_m = v * 1e-3,
                Field::PressureAngle => p.pressure_angle_rad = v.to_radians(),
                Field::HelixAngle => p.helix_angle_rad = v.to_radians(),
                Field::FaceWidth => p.face_width_m = v * 1e-3,
                Field::Density => p.density_kg_m3 = v,
                Field::Mass(i) => p.mass_kg[i] = Some(v),
                Field::Inertia(i) => p.inertia_kg_m2[i] = Some(v),
                Field::MeshStiffness => p.mesh_stiffness_n_m = v,
                Field::HalfBacklashMm => p.backlash = Backlash::HalfMm(v),
                Field::TotalBacklashUm => p.backlash = Backlash::TotalUm(v),
                Field::MeshDamping => p.mesh_damping_ratio = v,
                Field::TeMean => p.te_mean_m = v * 1e-6,
                Field::TeAmplitude => p.te_amplitude_m = v * 1e-6,
                Field::TePhaseDeg => p.te_phase = Phase::Deg(v),
                Field::TePhaseRad => p.te_phase = Phase::Rad(v),
                Field::BearingStiffnessAll => p.bearing_stiffness_all = v,
                Field::BearingDampingAll => p.bearing_damping_all = v,
                Field::BearingStiffness(i, j) => p.bearing_stiffness_each[i][j] = Some(v),
                Field::BearingDamping(i, j) => p.bearing_damping_each[i][j] = Some(v),
                Field::PinionTorque => p.load = Load::TorqueNm(v),
                Field::TangentialForce => p.load = Load::ForceN(v),
                _ => {
                    return Err(format!(
                        "`{}` does not apply to a physical study",
                        knob.name()
                    ))
                }
            },
            Pair::Dimensionless(d) => match f {
                Field::DimCc => d.cc = v,
                Field::DimCs => d.cs = v,
                Field::DimPressureAngle | Field::DimHelixAngle => {
                    let Some((a, b)) = d.angles_deg else {
                        return Err(format!("`{}`: this study gives the direction cosines cc and cs directly, not the angles", knob.name()));
                    };
                    d.angles_deg = Some(if f == Field::DimPressureAngle {
                        (v, b)
                    } else {
                        (a, v)
                    });
                }
                Field::DimMu(i) => d.mu[i] = v,
                Field::DimR(i) => d.r[i] = v,
                Field::DimZetaBearingAll => d.zeta_bearing_all = v,
                Field::DimZetaBearing(i) => d.zeta_bearing_each[i] = Some(v),
                Field::DimZetaM => d.zeta_m = v,
                Field::DimFm => d.f_m = v,
                Field::DimE0 => d.e_0 = v,
                Field::DimEa => d.e_a = v,
                Field::DimPhase => d.phase = v,
                _ => {
                    return Err(format!(
                        "`{}` does not apply to a dimensionless study",
                        knob.name()
                    ))
                }
            },
        },
    }
    Ok(())
}

fn get(c: &Case, knob: &Knob) -> Option<f64> {
    let per = c.rpm_per_omega();
    let f = field(knob);
    Some(match f {
        Field::Omega => c.omega,
        Field::PinionSpeedRpm => match c.speed {
            Speed::Rpm(r) => r,
            Speed::Omega(w) => w * per?,
        },
        Field::MinStepsPerPeriod => c.solver.min_steps_per_period as f64,
        Field::StepsPerMode => c.solver.steps_per_mode as f64,
        Field::TransientMin => c.solver.transient_periods_min as f64,
        Field::TransientMax => c.solver.transient_periods_max as f64,
        Field::SettleFactor => c.solver.settle_factor,
        Field::RecordPeriods => c.solver.record_periods as f64,
        Field::MinSamplesPerPeriod => c.solver.min_samples_per_period as f64,
        Field::MaxPeriod => c.classify.max_period as f64,
        Field::PoincareTolerance => c.classify.poincare_tolerance,
        Field::LleTolerance => c.classify.lle_tolerance,
        Field::ZeroOneThreshold => c.classify.zero_one_threshold,
        Field::BroadbandThreshold => c.classify.broadband_threshold,
        Field::CurveOrderFraction => c.classify.curve_order_fraction,
        Field::ShootingTolerance => c.solver.shooting_tolerance,
        Field::ShootingIterations => c.solver.shooting_iterations as f64,
        Field::SettlePeriods => c.solver.settle_periods as f64,
        Field::RecordPeriodsMax => c.solver.record_periods_max as f64,
        _ => match &c.pair {
            Pair::Physical(p) => {
                let ph = c.physical.as_ref()?;
                match f {
                    Field::TeethPinion => p.teeth[0] as f64,
                    Field::TeethGear => p.teeth[1] as f64,
                    Field::MeshRadius(i) => p.mesh_radius_m[i] * 1e3,
                    Field::NormalModule => p.normal_module_m * 1e3,
                    Field::PressureAngle => p.pressure_angle_rad.to_degrees(),
                    Field::HelixAngle => p.helix_angle_rad.to_degrees(),
                    Field::FaceWidth => p.face_width_m * 1e3,
                    Field::Density => p.density_kg_m3,
                    Field::Mass(i) => ph.mass_kg[i],
                    Field::Inertia(i) => ph.inertia_kg_m2[i],
                    Field::MeshStiffness => p.mesh_stiffness_n_m,
                    Field::HalfBacklashMm => match p.backlash {
                        Backlash::HalfMm(v) => v,
                        Backlash::TotalUm(v) => v / 2000.0,
                    },
                    Field::TotalBacklashUm => match p.backlash {
                        Backlash::HalfMm(v) => v * 2000.0,
                        Backlash::TotalUm(v) => v,
                    },
                    Field::MeshDamping => p.mesh_damping_ratio,
                    Field::TeMean => p.te_mean_m * 1e6,
                    Field::TeAmplitude => p.te_amplitude_m * 1e6,
                    Field::TePhaseDeg => match p.te_phase {
                        Phase::Deg(v) => v,
                        Phase::Rad(v) => v.to_degrees(),
                    },
                    Field::TePhaseRad => match p.te_phase {
                        Phase::Deg(v) => v.to_radians(),
                        Phase::Rad(v) => v,
                    },
                    Field::BearingStiffnessAll => p.bearing_stiffness_all,
                    Field::BearingDampingAll => p.bearing_damping_all,
                    Field::BearingStiffness(i, j) => ph.bearing_stiffness_n_m[i][j],
                    Field::BearingDamping(i, j) => ph.bearing_damping_ratio[i][j],
                    Field::PinionTorque => match p.load {
                        Load::TorqueNm(t) => t,
                        Load::ForceN(f) => f * ph.mesh_radius_m[0],
                    },
                    Field::TangentialForce => ph.tangential_force_n,
                    _ => return None,
                }
            }
            Pair::Dimensionless(_) => {
                let g = &c.groups;
                match f {
                    Field::DimCc => g.cc,
                    Field::DimPressureAngle | Field::DimHelixAngle => {
                        let Pair::Dimensionless(d) = &c.pair else {
                            return None;
                        };
                        let (a, b) = d.angles_deg?;
                        if f == Field::DimPressureAngle {
                            a
                        } else {
                            b
                        }
                    }
                    Field::DimCs => g.cs,
                    Field::DimMu(i) => g.mu[i],
                    Field::DimR(i) => g.r[i],
                    Field::DimZetaBearing(i) => g.zeta_b[i],
                    Field::DimZetaM => g.zeta_m,
                    Field::DimFm => g.f_m,
                    Field::DimE0 => g.e_0,
                    Field::DimEa => g.e_a,
                    Field::DimPhase => g.phase,
                    _ => return None,
                }
            }
        },
    })
}

impl serde::Serialize for Knob {
    /// `"omega"`, `"rpm"` or `{"key": "<dotted key>"}`.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            Knob::Omega => s.serialize_str("omega"),
            Knob::Rpm => s.serialize_str("rpm"),
            Knob::Key(d) => {
                let mut m = s.serialize_map(Some(1))?;
                m.serialize_entry("key", d.key)?;
                m.end()
            }
        }
    }
}

impl<'de> serde::Deserialize<'de> for Knob {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(untagged)]
        enum Repr {
            Name(String),
            Key { key: String },
        }
        let name = match Repr::deserialize(d)? {
            Repr::Name(n) => n,
            Repr::Key { key } => key,
        };
        Knob::by_name(&name)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown parameter `{name}`")))
    }
}

//! The keys of a physical model: `[geometry]`, `[mesh]`,
//! `[transmission_error]`, `[bearings]`, `[load]`.

use super::{Family, Field, KeyDef, Range, BEAR_K, MAX_STIFFNESS, RATIO, TEETH};

/// The physical model's keys.
pub(super) const KEYS: &[KeyDef] = &[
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
];

//! The keys of the `[gear]` drawing (ISO vocabulary; validated, then
//! derived once into the model's numbers, so not knobs).

use super::{Family, Field, KeyDef, Range};

/// The `gear.*` keys.
pub(super) const KEYS: &[KeyDef] = &[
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
];

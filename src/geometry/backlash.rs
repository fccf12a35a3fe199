//! Backlash (ISO/TR 10064-2:1996): the guidance minimum `j_bn,min`, its
//! thermal change, the normal backlash from tooth-thickness and
//! centre-distance allowances, and how a drawing states it.

use super::PairGeometry;
use serde::{Deserialize, Serialize};

/// ISO/TR 10064-2 guidance minimum normal backlash for industrial drives,
/// mm: `(2/3) (0.06 + 0.0005 a + 0.03 m_n)`, `a`, `m_n` in mm.
pub fn min_backlash(centre_distance: f64, normal_module: f64) -> f64 {
    2.0 / 3.0 * (0.06 + 0.0005 * centre_distance + 0.03 * normal_module)
}

/// Change of the normal backlash when the housing and the gears warm up
/// from the assembly temperature, mm: the centre distance grows with the
/// housing, the working pitch radii with the gears, and a change of centre
/// distance `da` changes the normal backlash by `2 da sin(alpha_wn)`:
/// `2 a sin(alpha_wn) (alpha_housing dT_housing - alpha_gear dT_gear)`.
pub fn thermal_backlash_change(
    centre_distance: f64,
    working_normal_pressure_angle: f64,
    housing: (f64, f64),
    gears: (f64, f64),
) -> f64 {
    2.0 * centre_distance
        * working_normal_pressure_angle.sin()
        * (housing.0 * housing.1 - gears.0 * gears.1)
}

/// Normal backlash (mm) from the normal tooth-thickness allowances of both
/// gears (`E_sn`, mm, negative = thinner) and the centre-distance deviation
/// `da` (mm). A change of the transverse tooth thickness at the reference
/// circle changes the thickness along the base tangent by its
/// `cos(alpha_t)` share, whatever the working circle; in the normal plane
/// that is `cos(alpha_t) cos(beta_b) / cos(beta) = cos(alpha_n)`. A centre
/// distance grown by `da` opens the normal backlash by `2 da sin(alpha_wn)`:
/// `j_bn = -(E_sn1 + E_sn2) cos(alpha_n) + 2 da sin(alpha_wn)`.
pub fn backlash_from_allowances(g: &PairGeometry, thickness: [f64; 2], da: f64) -> f64 {
    -(thickness[0] + thickness[1]) * g.normal_pressure_angle.cos()
        + 2.0 * da * working_normal_pressure_angle(g).sin()
}

/// The working normal pressure angle, `tan alpha_wn = tan alpha_wt cos beta_w`.
pub fn working_normal_pressure_angle(g: &PairGeometry) -> f64 {
    let beta_w = (g.helix_angle.tan() * g.working_diameter[0] / g.reference_diameter[0]).atan();
    (g.working_pressure_angle.tan() * beta_w.cos()).atan()
}

/// How the backlash is stated on the drawing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BacklashSpec {
    /// The total normal backlash, um.
    Given(f64),
    /// Normal tooth-thickness allowances `[upper, lower]` of each gear (um,
    /// negative = thinner) and the centre-distance allowances
    /// `[lower, upper]` (um).
    Allowances {
        /// `[[upper, lower] pinion, [upper, lower] gear]`.
        thickness: [[f64; 2]; 2],
        /// `[lower, upper]`.
        centre_distance: [f64; 2],
    },
}

/// Operating temperatures for the thermal change of backlash.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Thermal {
    /// Gear temperature, deg C.
    pub gear_c: f64,
    /// Housing temperature, deg C.
    pub housing_c: f64,
    /// Assembly (reference) temperature, deg C.
    pub reference_c: f64,
    /// Housing thermal expansion, 1/K.
    pub housing_expansion: f64,
}

/// Backlash of the pair: as used by the model and the guidance values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BacklashReport {
    /// Smallest normal backlash from the allowances (or the given one), um.
    pub min_um: f64,
    /// Largest, um.
    pub max_um: f64,
    /// The value the model uses (mean of min and max, plus the thermal
    /// change), um.
    pub used_um: f64,
    /// Thermal change at the operating temperatures, um (0 without them).
    pub thermal_change_um: f64,
    /// ISO/TR 10064-2 guidance minimum, um.
    pub iso_minimum_um: f64,
    /// Whether the used value is stated in `[mesh]` (overriding the drawing).
    #[serde(default)]
    pub stated_in_mesh: bool,
}

//! A gear drawing and data sheet → the model's numbers: geometry (ISO
//! 21771), stiffness and `K_v` (ISO 6336-1 method B), tolerances (ISO
//! 1328-1:1995), backlash (ISO/TR 10064-2), masses and inertias, collected
//! in a [`GearReport`].

use super::tolerances::{D_BOUNDS, M_BOUNDS};
use super::{
    backlash_from_allowances, contact_harmonics, fail, geometry, min_backlash, reduced_mass,
    stiffness, thermal_backlash_change, tolerances_1995, tooth_to_tooth_composite,
    working_normal_pressure_angle, BacklashReport, BacklashSpec, GeometryError, KvInput, KvModel,
    PairGeometry, PairInput, Stiffness, Thermal, Tolerances,
};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The hand of the pinion's helix. The model's helix angle is negative for
/// a left-hand pinion (the seed: -18 deg).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Hand {
    /// Left-hand pinion (negative helix angle in the model).
    Left,
    /// Right-hand pinion (positive).
    Right,
}

/// Material of both gears.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Young's modulus, N/mm^2.
    pub youngs_modulus: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Density, kg/m^3.
    pub density: f64,
    /// Linear thermal expansion, 1/K.
    pub thermal_expansion: f64,
}

/// A gear drawing and data sheet, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    /// The pair's geometry inputs.
    pub pair: PairInput,
    /// Hand of the pinion.
    pub hand: Option<Hand>,
    /// Material.
    pub material: Material,
    /// Rim (outer) diameters for masses and inertias, mm (None: reference diameter).
    pub rim_diameter: [Option<f64>; 2],
    /// Bore diameters, mm.
    pub bore_diameter: [f64; 2],
    /// ISO 1328-1:1995 accuracy grade.
    pub accuracy_grade: Option<u32>,
    /// Tip relief `C_a`, um (None: ISO's `C_ay` running-in value, 2 um
    /// taken for case-hardened steel without given relief).
    pub tip_relief: Option<f64>,
    /// Application factor `K_A`.
    pub application_factor: f64,
    /// Stiffness harmonics computed from the contact lines.
    pub harmonics: usize,
    /// Backlash.
    pub backlash: BacklashSpec,
    /// Operating temperatures.
    pub thermal: Option<Thermal>,
    /// Given masses (kg) and polar moments of inertia (kg m^2), instead of
    /// the rings of rim and bore.
    pub masses: Option<([f64; 2], [f64; 2])>,
    /// The model's backlash as stated in `[mesh]` (um), overriding the
    /// drawing's (the thermal change is then not added).
    pub backlash_override_um: Option<f64>,
}

/// Everything derived from a drawing, as reported.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GearReport {
    /// Geometry.
    pub geometry: PairGeometry,
    /// Hand of the pinion.
    pub hand: Option<Hand>,
    /// ISO 6336-1 method B stiffness at the nominal load.
    pub stiffness: Stiffness,
    /// `c_gamma_alpha b`, N/m: the model's mean mesh stiffness unless the
    /// study overrides it.
    pub iso_mesh_stiffness_n_m: f64,
    /// Contact-line harmonics `a_n / k_m`.
    pub harmonics_cos: Vec<f64>,
    /// Contact-line harmonics `b_n / k_m`.
    pub harmonics_sin: Vec<f64>,
    /// Tolerances of the accuracy grade, pinion and gear.
    pub tolerances: Option<[Tolerances; 2]>,
    /// Tooth-to-tooth tangential composite deviation of the worse gear, um.
    pub composite_deviation_um: Option<f64>,
    /// Estimated transmission-error amplitude `f_i' / 2`, um (an estimate).
    pub te_amplitude_estimate_um: Option<f64>,
    /// Backlash.
    pub backlash: BacklashReport,
    /// Masses, kg.
    pub mass_kg: [f64; 2],
    /// Polar moments of inertia, kg m^2.
    pub inertia_kg_m2: [f64; 2],
    /// Whether the masses and inertias were given (else rings of the rim
    /// and bore diameters).
    #[serde(default)]
    pub masses_given: bool,
    /// The model's lever arms `R_i` (mm) and how they are chosen.
    pub lever_arm_mm: [f64; 2],
    /// Why `R` is the reference radius.
    pub lever_arm_note: String,
    /// ISO 6336-1 method B dynamic-factor model.
    pub kv: Option<KvModel>,
    /// Where the drawing strains the standards or the model.
    #[serde(default)]
    pub notes: Vec<String>,
}

/// The lever-arm choice, stated once.
pub const LEVER_ARM_NOTE: &str = "The normal mesh force acts along the line of action, tangent to the base circles: the lever arm of the torsion is the base radius r_b, and a rotation theta moves the mesh by r_b theta cos(beta_b) in the normal direction. The model writes this as R theta cos(alpha_n) cos(beta); since cos(alpha_n) cos(beta) = cos(alpha_t) cos(beta_b), R = r_b / cos(alpha_t) = d / 2, the reference radius. The seed's 'base circle radii' 107.249 / 268.123 mm are exactly these reference radii (m_n z / (2 cos beta)). The working pressure angle of shifted gears is reported but the model's direction cosines keep alpha_n and beta.";

impl Drawing {
    /// Derives the model's numbers from the drawing at pinion torque
    /// `torque_nm`.
    pub fn derive(&self, torque_nm: f64) -> Result<GearReport, GeometryError> {
        let g = geometry(&self.pair)?;
        let ft = torque_nm / (0.5e-3 * g.reference_diameter[0]);
        let w = ft * self.application_factor / g.face_width;
        let e = self.material.youngs_modulus;
        let s = stiffness(&g, &self.pair.rack, w, e);
        let (hc, hs) = contact_harmonics(g.eps_alpha, g.eps_beta, self.harmonics);
        let sum: f64 = hc.iter().chain(&hs).map(|c| c.abs()).sum();
        if sum >= 1.0 {
            return Err(fail(
                &["harmonics"],
                format!(
                    "the {} contact-line harmonics sum to sum |a_n| + |b_n| = {sum:.3} >= 1 (the stiffness could turn negative; a spur pair's stepped contact length needs many terms); accepted: fewer harmonics, sum < 1",
                    self.harmonics
                ),
            ));
        }
        let mut notes = vec![];
        let (mass, inertia) = self.masses(&g)?;
        let tolerances = self
            .accuracy_grade
            .map(|q| [0, 1].map(|i| tolerances_1995(q, g.reference_diameter[i], g.normal_module)));
        if self.accuracy_grade.is_some() {
            let d = g.reference_diameter;
            if g.normal_module < M_BOUNDS[0]
                || d.iter().any(|d| !(D_BOUNDS[0]..=D_BOUNDS[12]).contains(d))
            {
                notes.push(format!(
                    "ISO 1328-1:1995 covers 0.5 <= m_n <= 70 mm and 5 <= d <= 10,000 mm; the tolerances of this pair (m_n = {} mm, d = {:.1} / {:.1} mm) are extrapolated from the nearest range",
                    g.normal_module, d[0], d[1]
                ));
            }
        }
        let composite = self.accuracy_grade.map(|q| {
            (0..2)
                .map(|i| {
                    tooth_to_tooth_composite(
                        q,
                        g.reference_diameter[i],
                        g.normal_module,
                        g.eps_gamma,
                    )
                })
                .fold(0.0, f64::max)
        });
        let backlash = self.backlash_report(&g)?;
        if backlash.min_um < backlash.iso_minimum_um {
            notes.push(format!(
                "the smallest operating normal backlash {:.1} um is below the ISO/TR 10064-2 guidance minimum {:.1} um for a = {:.1} mm, m_n = {} mm",
                backlash.min_um, backlash.iso_minimum_um, g.centre_distance, g.normal_module
            ));
        }
        let ratio_b = g.face_width / g.reference_diameter[0];
        if !(0.05..=2.0).contains(&ratio_b) {
            notes.push(format!(
                "face width / pinion diameter b / d1 = {ratio_b:.3} is outside 0.05 ... 2: the lumped model (one mesh spring, rigid blanks) and ISO 6336's load distribution assumptions are strained"
            ));
        }
        let kv = self
            .accuracy_grade
            .map(|_| self.kv_model(&g, &s, &tolerances.expect("with a grade"), ft, w, &inertia));
        Ok(GearReport {
            iso_mesh_stiffness_n_m: s.c_gamma_alpha * g.face_width * 1e6,
            stiffness: s,
            harmonics_cos: hc,
            harmonics_sin: hs,
            tolerances,
            composite_deviation_um: composite,
            te_amplitude_estimate_um: composite.map(|c| 0.5 * c),
            backlash,
            mass_kg: mass,
            inertia_kg_m2: inertia,
            masses_given: self.masses.is_some(),
            lever_arm_mm: [0.5 * g.reference_diameter[0], 0.5 * g.reference_diameter[1]],
            lever_arm_note: LEVER_ARM_NOTE.into(),
            kv,
            hand: self.hand,
            notes,
            geometry: g,
        })
    }

    /// Masses and inertias: given, or rings of the rim and bore diameters
    /// and the face width.
    fn masses(&self, g: &PairGeometry) -> Result<([f64; 2], [f64; 2]), GeometryError> {
        if let Some(m) = self.masses {
            return Ok(m);
        }
        let rho = self.material.density;
        let mut mass = [0.0; 2];
        let mut inertia = [0.0; 2];
        for i in 0..2 {
            let name = ["pinion", "gear"][i];
            let outer_mm = self.rim_diameter[i].unwrap_or(g.reference_diameter[i]);
            let (df, da) = (g.root_diameter[i], g.tip_diameter[i]);
            if self.rim_diameter[i].is_none() && !(df - 1e-9..=da + 1e-9).contains(&outer_mm) {
                // No rim was given: the default disc of the reference
                // diameter lies below the root of a strongly shifted gear.
                return Err(fail(
                    &[["profile_shift_pinion", "profile_shift_gear"][i]],
                    format!(
                        "with this profile shift the {name}'s root diameter {df:.1} mm exceeds its reference diameter {outer_mm:.1} mm, which the default solid-disc mass assumes; give `rim_diameter_mm` (and `bore_diameter_mm`), or `mass_kg` and `inertia_kg_m2`"
                    ),
                ));
            }
            if !(df - 1e-9..=da + 1e-9).contains(&outer_mm) {
                return Err(fail(
                    &["rim_diameter_mm"],
                    format!(
                        "the {name} rim diameter {outer_mm:.1} mm lies outside its teeth (root {df:.1} mm, tip {da:.1} mm); accepted: d_f <= rim <= d_a (give mass_kg and inertia_kg_m2 for other bodies)"
                    ),
                ));
            }
            let (outer, inner) = (outer_mm * 1e-3, self.bore_diameter[i] * 1e-3);
            if inner >= outer {
                return Err(fail(
                    &["bore_diameter_mm", "rim_diameter_mm"],
                    format!(
                        "the {name} bore {:.1} mm is not inside its rim {outer_mm:.1} mm; accepted: bore < rim",
                        inner * 1e3
                    ),
                ));
            }
            mass[i] = rho * PI * (outer * outer - inner * inner) / 4.0 * g.face_width * 1e-3;
            inertia[i] = mass[i] * (outer * outer + inner * inner) / 8.0;
        }
        Ok((mass, inertia))
    }

    /// Smallest, largest and used normal backlash, with the thermal change.
    fn backlash_report(&self, g: &PairGeometry) -> Result<BacklashReport, GeometryError> {
        let (min_um, max_um) = match self.backlash {
            BacklashSpec::Given(j) => (j, j),
            BacklashSpec::Allowances {
                thickness,
                centre_distance,
            } => {
                // Thickest teeth on the shortest centre distance, and the reverse.
                let at = |k: usize, cd: f64| {
                    1e3 * backlash_from_allowances(
                        g,
                        [thickness[0][k] * 1e-3, thickness[1][k] * 1e-3],
                        cd * 1e-3,
                    )
                };
                (at(0, centre_distance[0]), at(1, centre_distance[1]))
            }
        };
        let thermal_change_um = self.thermal.map_or(0.0, |t| {
            1e3 * thermal_backlash_change(
                g.centre_distance,
                working_normal_pressure_angle(g),
                (t.housing_expansion, t.housing_c - t.reference_c),
                (self.material.thermal_expansion, t.gear_c - t.reference_c),
            )
        });
        let (min_op, max_op) = (min_um + thermal_change_um, max_um + thermal_change_um);
        if min_op <= 0.0 {
            let mut keys = vec!["backlash"];
            if thermal_change_um != 0.0 {
                keys.push("thermal");
            }
            return Err(fail(
                &keys,
                format!(
                    "the smallest backlash after the tolerances{} is {min_op:.1} um: the teeth would jam; accepted: > 0",
                    if thermal_change_um != 0.0 {
                        format!(" and the thermal change ({thermal_change_um:+.1} um)")
                    } else {
                        String::new()
                    },
                ),
            ));
        }
        Ok(BacklashReport {
            min_um: min_op,
            max_um: max_op,
            used_um: self.backlash_override_um.unwrap_or(0.5 * (min_op + max_op)),
            thermal_change_um,
            iso_minimum_um: 1e3 * min_backlash(g.centre_distance, g.normal_module),
            stated_in_mesh: self.backlash_override_um.is_some(),
        })
    }

    /// ISO 6336-1 method B: reduced mass from the solid-gear formula for
    /// solid discs of the reference diameter, from the actual inertias
    /// (`m* = J* / r_b^2` per unit face width) otherwise.
    fn kv_model(
        &self,
        g: &PairGeometry,
        s: &Stiffness,
        tol: &[Tolerances; 2],
        ft: f64,
        w: f64,
        inertia: &[f64; 2],
    ) -> KvModel {
        let solid = self.masses.is_none()
            && self.rim_diameter.iter().all(Option::is_none)
            && self.bore_diameter.iter().all(|&d| d == 0.0);
        let m_red = if solid {
            reduced_mass(g, [self.material.density * 1e-9; 2])
        } else {
            // J* in kg mm^2 per mm of face width, r_b in mm.
            let m = [0, 1]
                .map(|i| inertia[i] * 1e6 / g.face_width / (0.5 * g.base_diameter[i]).powi(2));
            m[0] * m[1] / (m[0] + m[1])
        };
        let fpb = tol[0].single_pitch.max(tol[1].single_pitch) * g.transverse_pressure_angle.cos();
        let ffa = tol[0].profile_form.max(tol[1].profile_form);
        // Running-in allowances of case-hardened steel (ISO 6336-1):
        // y_alpha = 0.075 f_pb, y_f = 0.075 f_f_alpha.
        let input = KvInput {
            reduced_mass: m_red,
            tangential_load: ft,
            application_factor: self.application_factor,
            base_pitch_dev: 0.925 * fpb,
            profile_form_dev: 0.925 * ffa,
            tip_relief: self.tip_relief.unwrap_or(2.0),
        };
        let mut m = KvModel::new(g, s, &input);
        // ISO 6336-1 recommends method A where (v z1 / 100) sqrt(u^2 / (1 + u^2))
        // reaches 3 m/s; v grows with the speed, so this is a speed limit.
        let u = g.ratio;
        let per_rpm = PI * g.reference_diameter[0] * 1e-3 / 60.0 * g.teeth[0] as f64 / 100.0
            * (u * u / (1.0 + u * u)).sqrt();
        m.method_a_above_rpm = Some(3.0 / per_rpm);
        m.caveats.push(format!(
            "above {:.0} rpm, (v z1 / 100) sqrt(u^2 / (1 + u^2)) ≥ 3 m/s: ISO 6336-1 recommends method A (a dynamic analysis) there",
            3.0 / per_rpm
        ));
        if !solid {
            m.caveats.push(format!(
                "reduced mass {m_red:.5} kg/mm from the actual inertias (ISO 6336-1, m* = J* / r_b^2); C_R = 1 (no web)"
            ));
        }
        if w < 100.0 {
            m.caveats.push(format!("the line load {w:.0} N/mm is below 100 N/mm: method B is less reliable at light loads"));
        }
        m.caveats.push("method B assumes permanent contact: it does not see contact loss, impacts or chaos, which the nonlinear model does".into());
        m
    }
}

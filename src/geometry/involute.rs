//! Involute geometry of an external helical pair (ISO 21771:2007): the
//! involute function, the basic rack, the drawing's pair inputs, and the
//! derived [`PairGeometry`] with its checks (undercut, bottom clearance, tip
//! interference, pointed teeth, a contact ratio below 1).

use super::{fail, GeometryError};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// `inv(alpha) = tan(alpha) - alpha`.
pub fn inv(a: f64) -> f64 {
    a.tan() - a
}

/// The angle whose involute function is `y` (Newton on `tan a - a = y`).
pub fn inv_inverse(y: f64) -> f64 {
    // Start from the series inverse, then polish.
    let mut a = (3.0 * y).cbrt() - 0.4 * y.powf(2.0 / 3.0).min(1.0);
    a = a.clamp(1e-6, 1.5);
    for _ in 0..60 {
        let f = inv(a) - y;
        let df = a.tan().powi(2);
        let step = f / df.max(1e-300);
        a -= step;
        if step.abs() < 1e-16 * a.abs().max(1.0) {
            break;
        }
    }
    a
}

/// Basic rack profile coefficients (multiples of the normal module).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rack {
    /// Addendum `h_aP / m_n` (the tool's dedendum is the gear's addendum).
    pub addendum: f64,
    /// Dedendum `h_fP / m_n`.
    pub dedendum: f64,
    /// Root radius `rho_fP / m_n`.
    pub root_radius: f64,
}

impl Default for Rack {
    /// ISO 53 profile A: 1, 1.25, 0.38.
    fn default() -> Self {
        Rack {
            addendum: 1.0,
            dedendum: 1.25,
            root_radius: 0.38,
        }
    }
}

/// What the drawing states of an external helical pair.
#[derive(Debug, Clone, PartialEq)]
pub struct PairInput {
    /// Teeth of pinion and gear.
    pub teeth: [u32; 2],
    /// Normal module, mm.
    pub normal_module: f64,
    /// Normal pressure angle, rad.
    pub normal_pressure_angle: f64,
    /// Helix angle at the reference circle, rad (magnitude; the hand is kept
    /// by the caller).
    pub helix_angle: f64,
    /// Face width, mm.
    pub face_width: f64,
    /// Profile shift coefficients; one may be None when the centre
    /// distance is given (it follows from it).
    pub profile_shift: [Option<f64>; 2],
    /// Centre distance, mm (None: from the shifts).
    pub centre_distance: Option<f64>,
    /// Tip diameters, mm (None: from the shifts, keeping the rack's clearance).
    pub tip_diameter: [Option<f64>; 2],
    /// Basic rack of each gear.
    pub rack: [Rack; 2],
}

/// How far a given centre distance may lie from the one the given shifts
/// make, mm (a drawing states x to three or four decimals).
pub const CENTRE_DISTANCE_MATCH_MM: f64 = 0.01;

/// The study keys of the pinion's and the gear's profile shift.
const SHIFT_KEY: [&str; 2] = ["profile_shift_pinion", "profile_shift_gear"];

/// Accepted profile shift coefficients.
pub const SHIFT_RANGE: (f64, f64) = (-1.0, 1.5);
/// Least normal tip thickness, multiples of the normal module.
pub const MIN_TIP_THICKNESS: f64 = 0.2;

/// The derived geometry of a pair (mm, rad).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairGeometry {
    /// Teeth.
    pub teeth: [u32; 2],
    /// Gear ratio `u = z2 / z1`.
    pub ratio: f64,
    /// Normal module.
    pub normal_module: f64,
    /// Transverse module `m_n / cos beta`.
    pub transverse_module: f64,
    /// Normal pressure angle.
    pub normal_pressure_angle: f64,
    /// Transverse pressure angle, `tan alpha_t = tan alpha_n / cos beta`.
    pub transverse_pressure_angle: f64,
    /// Working transverse pressure angle.
    pub working_pressure_angle: f64,
    /// Helix angle (magnitude).
    pub helix_angle: f64,
    /// Base helix angle, `tan beta_b = tan beta cos alpha_t`.
    pub base_helix_angle: f64,
    /// Face width.
    pub face_width: f64,
    /// Profile shift coefficients.
    pub profile_shift: [f64; 2],
    /// Reference diameters `d = z m_t`.
    pub reference_diameter: [f64; 2],
    /// Base diameters `d_b = d cos alpha_t`.
    pub base_diameter: [f64; 2],
    /// Tip diameters.
    pub tip_diameter: [f64; 2],
    /// Root diameters `d - 2 m_n (h_fP* - x)`.
    pub root_diameter: [f64; 2],
    /// Working pitch diameters `d_b / cos alpha_wt`.
    pub working_diameter: [f64; 2],
    /// Reference centre distance `(d1 + d2) / 2`.
    pub reference_centre_distance: f64,
    /// Centre distance.
    pub centre_distance: f64,
    /// Transverse base pitch `p_bt = pi m_t cos alpha_t`.
    pub base_pitch: f64,
    /// Length of the path of contact.
    pub path_of_contact: f64,
    /// Transverse contact ratio.
    pub eps_alpha: f64,
    /// Overlap ratio `b sin beta / (pi m_n)`.
    pub eps_beta: f64,
    /// Total contact ratio.
    pub eps_gamma: f64,
    /// Virtual numbers of teeth `z / (cos^2 beta_b cos beta)`.
    pub virtual_teeth: [f64; 2],
    /// Normal tooth thickness at the tip, mm.
    pub tip_thickness: [f64; 2],
    /// Root form diameters `d_Ff` (where the generated involute starts), mm.
    #[serde(default)]
    pub root_form_diameter: [f64; 2],
    /// Active root diameters `d_Nf` (where the mating tip meets the flank), mm.
    #[serde(default)]
    pub active_root_diameter: [f64; 2],
}

/// Derives and checks the geometry of a pair (module docs).
pub fn geometry(p: &PairInput) -> Result<PairGeometry, GeometryError> {
    let [z1, z2] = p.teeth.map(f64::from);
    let (mn, an, beta, b) = (
        p.normal_module,
        p.normal_pressure_angle,
        p.helix_angle.abs(),
        p.face_width,
    );
    let mt = mn / beta.cos();
    let at = (an.tan() / beta.cos()).atan();
    let beta_b = (beta.tan() * at.cos()).atan();
    let d = [z1 * mt, z2 * mt];
    let db = [d[0] * at.cos(), d[1] * at.cos()];
    let a0 = 0.5 * (d[0] + d[1]);
    // Shifts and centre distance: any two determine the third.
    // Without a centre distance, a shift not given is zero.
    let shifts = match (p.profile_shift, p.centre_distance) {
        ([x1, x2], None) => [Some(x1.unwrap_or(0.0)), Some(x2.unwrap_or(0.0))],
        (s, Some(_)) => s,
    };
    let (x, a, awt) = match (shifts, p.centre_distance) {
        ([Some(x1), Some(x2)], given) => {
            let inv_wt = inv(at) + 2.0 * an.tan() * (x1 + x2) / (z1 + z2);
            if inv_wt <= 0.0 {
                return Err(fail(
                    &["profile_shift_pinion", "profile_shift_gear"],
                    format!(
                        "the profile shift sum x1 + x2 = {} leaves no working pressure angle (inv alpha_wt = {inv_wt:.5} <= 0); accepted: x1 + x2 > {:.4}",
                        x1 + x2,
                        -inv(at) * (z1 + z2) / (2.0 * an.tan())
                    ),
                ));
            }
            let awt = inv_inverse(inv_wt);
            let a = a0 * at.cos() / awt.cos();
            if let Some(g) = given {
                if (g - a).abs() > CENTRE_DISTANCE_MATCH_MM {
                    return Err(fail(
                        &["profile_shift_pinion", "profile_shift_gear", "centre_distance_mm"],
                        format!(
                            "the profile shifts {x1} + {x2} give a centre distance of {a:.4} mm, not the {g} mm given; accepted: within {CENTRE_DISTANCE_MATCH_MM} mm (give one of them, or shifts that match)"
                        ),
                    ));
                }
            }
            ([x1, x2], a, awt)
        }
        (shifts, Some(a)) => {
            let c = a0 * at.cos() / a;
            if !(a > 0.0 && c < 1.0) {
                return Err(fail(
                    &["centre_distance_mm"],
                    format!(
                        "a centre distance of {a} mm is below the base-circle limit {:.3} mm",
                        a0 * at.cos()
                    ),
                ));
            }
            let awt = c.acos();
            let sum = (inv(awt) - inv(at)) * (z1 + z2) / (2.0 * an.tan());
            let x = match shifts {
                [Some(x1), None] => [x1, sum - x1],
                [None, Some(x2)] => [sum - x2, x2],
                _ => [sum * z1 / (z1 + z2), sum * z2 / (z1 + z2)],
            };
            (x, a, awt)
        }
        (_, None) => unreachable!("both shifts are set without a centre distance"),
    };
    for (i, xi) in x.iter().enumerate() {
        if !(SHIFT_RANGE.0..=SHIFT_RANGE.1).contains(xi) {
            let derived = p.profile_shift[i].is_none();
            let keys: &[&'static str] = if derived {
                &[SHIFT_KEY[i], "centre_distance_mm"]
            } else {
                &[SHIFT_KEY[i]]
            };
            return Err(fail(
                keys,
                format!(
                    "the profile shift of the {} is {xi:.4}{}; accepted: {} <= x <= {}",
                    ["pinion", "gear"][i],
                    if derived {
                        " (it follows from the centre distance)"
                    } else {
                        ""
                    },
                    SHIFT_RANGE.0,
                    SHIFT_RANGE.1
                ),
            ));
        }
    }
    // Tip alteration keeps the rack's bottom clearance when the shifts spread
    // the centre distance: k m_n = a - a0 - (x1 + x2) m_n (<= 0).
    let k = (a - a0) / mn - (x[0] + x[1]);
    let da: Vec<f64> = (0..2)
        .map(|i| p.tip_diameter[i].unwrap_or(d[i] + 2.0 * mn * (p.rack[i].addendum + x[i] + k)))
        .collect();
    let df: Vec<f64> = (0..2)
        .map(|i| d[i] - 2.0 * mn * (p.rack[i].dedendum - x[i]))
        .collect();
    let pbt = PI * mt * at.cos();
    let rb = [0.5 * db[0], 0.5 * db[1]];
    let ra = [0.5 * da[0], 0.5 * da[1]];
    for i in 0..2 {
        if ra[i] <= rb[i] {
            return Err(fail(
                &["tip_diameter_mm", SHIFT_KEY[i]],
                format!(
                    "the {} tip diameter {:.3} mm is inside its base circle {:.3} mm",
                    ["pinion", "gear"][i],
                    da[i],
                    db[i]
                ),
            ));
        }
    }
    let reach = [
        (ra[0] * ra[0] - rb[0] * rb[0]).sqrt(),
        (ra[1] * ra[1] - rb[1] * rb[1]).sqrt(),
    ];
    let line = a * awt.sin();
    let g_alpha = reach[0] + reach[1] - line;
    let eps_alpha = g_alpha / pbt;
    let eps_beta = b * beta.sin() / (PI * mn);
    // Undercut by the generating rack: the straight flank of the tool ends
    // h_FfP = h_fP - rho_fP (1 - sin alpha_n) above the reference line, so
    // the involute reaches down to the base circle only if
    // x >= h_FfP* - z sin^2(alpha_t) / (2 cos beta). Then the involute
    // starts at the root form circle of roll length
    // rho_Ff = d sin(alpha_t) / 2 - (h_FfP* - x) m_n / sin(alpha_t).
    let mut roll_form = [0.0; 2];
    let mut root_form_diameter = [0.0; 2];
    for i in 0..2 {
        let z = [z1, z2][i];
        let r = &p.rack[i];
        let h_ffp = r.dedendum - r.root_radius * (1.0 - an.sin());
        let x_min = h_ffp - z * at.sin().powi(2) / (2.0 * beta.cos());
        if x[i] < x_min - 1e-9 {
            return Err(fail(
                &[SHIFT_KEY[i], "teeth", "rack_dedendum"],
                format!(
                    "the {} is undercut: x = {:.4} below the limit {x_min:.4} for {z} teeth (h_FfP* = {h_ffp:.4} of the basic rack); accepted: x >= {x_min:.4}",
                    ["pinion", "gear"][i],
                    x[i]
                ),
            ));
        }
        roll_form[i] = (0.5 * d[i] * at.sin() - (h_ffp - x[i]) * mn / at.sin()).max(0.0);
        root_form_diameter[i] = 2.0 * (rb[i] * rb[i] + roll_form[i] * roll_form[i]).sqrt();
    }
    // Bottom clearance: a tip must not reach the mating root circle.
    for i in 0..2 {
        let c = a - 0.5 * (da[i] + df[1 - i]);
        if c < 0.0 {
            return Err(fail(
                &["tip_diameter_mm", "rack_dedendum", "rack_addendum"],
                format!(
                    "the {} tip runs into the {} root: bottom clearance a - (d_a + d_f) / 2 = {c:.3} mm; accepted: >= 0 (the basic rack's is (h_fP* - h_aP*) m_n)",
                    ["pinion", "gear"][i],
                    ["gear", "pinion"][i],
                ),
            ));
        }
    }
    // Tip interference: the mating tip must meet the flank on its involute,
    // at or above the root form circle (roll length from the tangent point
    // of the line of action: line - reach of the mate).
    let mut active_root_diameter = [0.0; 2];
    for i in 0..2 {
        let start = line - reach[1 - i];
        active_root_diameter[i] = 2.0 * (rb[i] * rb[i] + start.max(0.0).powi(2)).sqrt();
        if start < roll_form[i] - 1e-9 {
            return Err(fail(
                &[SHIFT_KEY[i], SHIFT_KEY[1 - i], "tip_diameter_mm"],
                format!(
                    "tip interference: the {} tip meets the {} below its root form diameter (d_Nf = {:.3} mm < d_Ff = {:.3} mm{}), in the fillet; accepted: d_Nf >= d_Ff (less {} tip diameter or more {} profile shift)",
                    ["gear", "pinion"][i],
                    ["pinion", "gear"][i],
                    if start >= 0.0 { active_root_diameter[i] } else { db[i] },
                    root_form_diameter[i],
                    if start < 0.0 { ", past the tangent point of its base circle" } else { "" },
                    ["gear", "pinion"][i],
                    ["pinion", "gear"][i],
                ),
            ));
        }
    }
    // Tip thickness (normal section).
    let mut tip_thickness = [0.0; 2];
    for i in 0..2 {
        let st = mt * (0.5 * PI + 2.0 * x[i] * an.tan());
        let aat = (db[i] / da[i]).acos();
        let sat = da[i] * (st / d[i] + inv(at) - inv(aat));
        let beta_a = (beta.tan() * da[i] / d[i]).atan();
        tip_thickness[i] = sat * beta_a.cos();
        if tip_thickness[i] < MIN_TIP_THICKNESS * mn {
            return Err(fail(
                &[SHIFT_KEY[i], "tip_diameter_mm"],
                format!(
                    "the {} teeth are {}; accepted: normal tip thickness >= {MIN_TIP_THICKNESS} m_n = {:.3} mm",
                    ["pinion", "gear"][i],
                    if tip_thickness[i] > 0.0 {
                        format!("(nearly) pointed: normal tip thickness {:.3} mm", tip_thickness[i])
                    } else {
                        "pointed below the tip circle (the flanks cross inside it)".to_string()
                    },
                    MIN_TIP_THICKNESS * mn
                ),
            ));
        }
    }
    if eps_alpha < 1.0 {
        return Err(fail(
            &["tip_diameter_mm", "profile_shift_pinion", "profile_shift_gear"],
            format!("the transverse contact ratio eps_alpha = {eps_alpha:.4} is below 1: the teeth lose contact between pairs; accepted: eps_alpha >= 1"),
        ));
    }
    let zn = |z: f64| z / (beta_b.cos().powi(2) * beta.cos());
    Ok(PairGeometry {
        teeth: p.teeth,
        ratio: z2 / z1,
        normal_module: mn,
        transverse_module: mt,
        normal_pressure_angle: an,
        transverse_pressure_angle: at,
        working_pressure_angle: awt,
        helix_angle: beta,
        base_helix_angle: beta_b,
        face_width: b,
        profile_shift: x,
        reference_diameter: d,
        base_diameter: db,
        tip_diameter: [da[0], da[1]],
        root_diameter: [df[0], df[1]],
        working_diameter: [db[0] / awt.cos(), db[1] / awt.cos()],
        reference_centre_distance: a0,
        centre_distance: a,
        base_pitch: pbt,
        path_of_contact: g_alpha,
        eps_alpha,
        eps_beta,
        eps_gamma: eps_alpha + eps_beta,
        virtual_teeth: [zn(z1), zn(z2)],
        tip_thickness,
        root_form_diameter,
        active_root_diameter,
    })
}

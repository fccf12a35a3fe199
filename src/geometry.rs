//! # Gear geometry in ISO vocabulary: from a drawing to the model's numbers
//!
//! Owns the cylindrical-gear calculations a designer's drawing feeds:
//! * involute geometry of an external helical pair (ISO 21771): transverse
//!   module and pressure angle, base helix, reference, base, tip and root
//!   diameters, working pressure angle and centre distance from the profile
//!   shifts (or the shift sum from a given centre distance, through the
//!   involute function), contact ratios `eps_alpha`, `eps_beta`, `eps_gamma`,
//!   base pitch, virtual numbers of teeth; checks for undercut, tip
//!   interference, pointed teeth and a contact ratio below 1;
//! * mesh stiffness, ISO 6336-1 method B: single stiffness `c'` from the
//!   theoretical `c'_th = 1/q'` and the factors `C_M`, `C_R`, `C_B`, `cos beta`
//!   (and the low-load factor), mesh stiffness `c_gamma_alpha = c'(0.75
//!   eps_alpha + 0.25)` and `c_gamma_beta = 0.85 c_gamma_alpha`;
//! * the dynamic factor `K_v`, ISO 6336-1 method B (resonance speed, the
//!   sub-critical, main-resonance, intermediate and super-critical ranges);
//! * stiffness variation from the length of the lines of contact in the
//!   plane of action (Maatar & Velex 1996), in closed form and by sweeping
//!   the lines ([`contact_line_length`]);
//! * ISO 1328-1:1995 single pitch and profile tolerances of an accuracy
//!   grade, and from them an *estimate* of the transmission-error amplitude;
//! * backlash: the ISO/TR 10064-2 guidance minimum, its thermal change, and
//!   the normal backlash from tooth-thickness and centre-distance allowances.
//!
//! Lengths are in mm, stiffness per unit face width in N/(mm um), angles in
//! rad unless a name says `_deg`.
//!
//! ## References
//! * ISO 21771:2007, *Gears — Cylindrical involute gears and gear pairs —
//!   Concepts and geometry*.
//! * ISO 6336-1:2006, *Calculation of load capacity of spur and helical
//!   gears — Part 1*, clauses 6 (K_v, method B) and 9 (tooth stiffness).
//! * ISO/TR 6336-30:2017, *Calculation examples*, example 1 (the test case).
//! * ISO 1328-1:1995, *Cylindrical gears — ISO system of accuracy*, and its
//!   annex on the tooth-to-tooth tangential composite deviation
//!   `f_i' = K (4.3 + f_pt + F_alpha)`.
//! * ISO/TR 10064-2:1996, *Code of inspection practice — radial composite
//!   deviations, runout, tooth thickness and backlash* (`j_bn,min`).
//! * S. Maatar, P. Velex, *An analytical expression for the time-varying
//!   contact length in perfect cylindrical gears*, J. Mech. Des. 118 (1996)
//!   586–589.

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

/// A check of the geometry that failed: which inputs to change, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometryError {
    /// The inputs at fault (`profile_shift`, `centre_distance_mm`, ...).
    pub keys: Vec<&'static str>,
    /// One-line explanation with the accepted range.
    pub message: String,
}

fn fail(keys: &[&'static str], message: String) -> GeometryError {
    GeometryError {
        keys: keys.to_vec(),
        message,
    }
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

/// Mesh stiffness, ISO 6336-1 method B (per unit face width, N/(mm um)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stiffness {
    /// `q'`, mm um / N.
    pub q_prime: f64,
    /// Theoretical single stiffness `c'_th = 1 / q'`.
    pub c_th: f64,
    /// `C_M` (0.8: solid discs).
    pub c_m: f64,
    /// `C_R` (gear blank factor, 1 for solid gears).
    pub c_r: f64,
    /// `C_B` (basic rack factor).
    pub c_b: f64,
    /// Low-load factor `(F_t K_A / (100 b))^0.25` (1 at and above 100 N/mm).
    pub low_load: f64,
    /// Material factor `E / E_steel` (1 for steel on steel).
    pub material: f64,
    /// Single stiffness `c'`.
    pub c_prime: f64,
    /// Mesh stiffness `c_gamma_alpha = c' (0.75 eps_alpha + 0.25)`.
    pub c_gamma_alpha: f64,
    /// `c_gamma_beta = 0.85 c_gamma_alpha`.
    pub c_gamma_beta: f64,
}

/// Young's modulus of the steel reference, N/mm^2 (ISO 6336-1).
pub const E_STEEL: f64 = 206_000.0;

/// Method B stiffness of `g` for a line load `w = F_t K_A / b` (N/mm) and a
/// material pair of (reduced) Young's modulus `e` (N/mm^2).
pub fn stiffness(g: &PairGeometry, rack: &[Rack; 2], w: f64, e: f64) -> Stiffness {
    const C: [f64; 9] = [
        0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182,
    ];
    // ISO's index 1 is the smaller gear (the pinion of a speed-reducing
    // pair); a pair given larger gear first is evaluated the same way.
    let small = usize::from(g.teeth[0] > g.teeth[1]);
    let (zn1, zn2) = (g.virtual_teeth[small], g.virtual_teeth[1 - small]);
    let (x1, x2) = (g.profile_shift[small], g.profile_shift[1 - small]);
    let q = C[0]
        + C[1] / zn1
        + C[2] / zn2
        + C[3] * x1
        + C[4] * x1 / zn1
        + C[5] * x2
        + C[6] * x2 / zn2
        + C[7] * x1 * x1
        + C[8] * x2 * x2;
    let c_th = 1.0 / q;
    let c_m = 0.8;
    let c_r = 1.0;
    let an_deg = g.normal_pressure_angle.to_degrees();
    let cb = |r: &Rack| (1.0 + 0.5 * (1.2 - r.dedendum)) * (1.0 - 0.02 * (20.0 - an_deg));
    let c_b = 0.5 * (cb(&rack[0]) + cb(&rack[1]));
    let low_load = if w < 100.0 {
        (w / 100.0).powf(0.25)
    } else {
        1.0
    };
    let material = e / E_STEEL;
    let c_prime = c_th * c_m * c_r * c_b * g.helix_angle.cos() * low_load * material;
    let c_gamma_alpha = c_prime * (0.75 * g.eps_alpha + 0.25);
    Stiffness {
        q_prime: q,
        c_th,
        c_m,
        c_r,
        c_b,
        low_load,
        material,
        c_prime,
        c_gamma_alpha,
        c_gamma_beta: 0.85 * c_gamma_alpha,
    }
}

/// Normalised total length of the lines of contact, `L(t) / L_mean`, at
/// mesh-cycle fraction `t` (one base pitch per unit), swept directly: in the
/// plane of action (lengths in base pitches) the lines `x = t + k - y` cross
/// the field `0 <= x <= eps_alpha`, `0 <= y <= eps_beta`. For a spur pair
/// (`eps_beta = 0`) it is the number of pairs in contact.
pub fn contact_line_length(eps_alpha: f64, eps_beta: f64, t: f64) -> f64 {
    let kmin = (-(eps_alpha + eps_beta + 2.0)).floor() as i64;
    let kmax = (eps_alpha + eps_beta + 2.0).ceil() as i64;
    if eps_beta <= 0.0 {
        let n = (kmin..=kmax)
            .filter(|k| {
                let s = t + *k as f64;
                (0.0..eps_alpha).contains(&s)
            })
            .count();
        return n as f64 / eps_alpha;
    }
    let mut len = 0.0;
    for k in kmin..=kmax {
        let s = t + k as f64;
        let lo = (s - eps_alpha).max(0.0);
        let hi = s.min(eps_beta);
        len += (hi - lo).max(0.0);
    }
    len / (eps_alpha * eps_beta)
}

/// Fourier coefficients `(a_n, b_n)`, n = 1..=order, of the normalised
/// contact-line length over one mesh cycle (`a_n cos(n w t) + b_n sin(n w t)`),
/// in closed form (Maatar & Velex 1996):
/// `2 sin(n pi ea) sin(n pi eb) / (n^2 pi^2 ea eb) cos(n pi (ea + eb) - n w t)`;
/// the spur limit (`eb -> 0`) is `2 sin(n pi ea) / (n pi ea)`.
pub fn contact_harmonics(eps_alpha: f64, eps_beta: f64, order: usize) -> (Vec<f64>, Vec<f64>) {
    (1..=order)
        .map(|n| {
            let nf = n as f64;
            let sa = (nf * PI * eps_alpha).sin() / (nf * PI * eps_alpha);
            let sb = if eps_beta > 0.0 {
                (nf * PI * eps_beta).sin() / (nf * PI * eps_beta)
            } else {
                1.0
            };
            let c = 2.0 * sa * sb;
            let phase = nf * PI * (eps_alpha + eps_beta);
            (c * phase.cos(), c * phase.sin())
        })
        .unzip()
}

/// ISO 1328-1:1995 range bounds of the reference diameter, mm.
const D_BOUNDS: [f64; 13] = [
    5.0, 20.0, 50.0, 125.0, 280.0, 560.0, 1000.0, 1600.0, 2500.0, 4000.0, 6000.0, 8000.0, 10000.0,
];
/// Range bounds of the normal module, mm.
const M_BOUNDS: [f64; 9] = [0.5, 2.0, 3.5, 6.0, 10.0, 16.0, 25.0, 40.0, 70.0];

/// The geometric mean of the range of `bounds` that holds `v` (ISO 1328-1
/// evaluates its formulas there).
fn range_mean(bounds: &[f64], v: f64) -> f64 {
    let i = bounds
        .windows(2)
        .position(|w| v <= w[1])
        .unwrap_or(bounds.len() - 2);
    (bounds[i] * bounds[i + 1]).sqrt()
}

/// ISO 1328-1 rounding: above 10 um to whole um, 5–10 um to 0.5, below 5 to 0.1.
pub fn round_tolerance(v: f64) -> f64 {
    if v > 10.0 {
        v.round()
    } else if v >= 5.0 {
        (2.0 * v).round() / 2.0
    } else {
        (10.0 * v).round() / 10.0
    }
}

/// ISO 1328-1:1995 tolerances of one gear, um.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerances {
    /// Single pitch deviation `f_pt`.
    pub single_pitch: f64,
    /// Total profile deviation `F_alpha`.
    pub profile_total: f64,
    /// Profile form deviation `f_f_alpha`.
    pub profile_form: f64,
}

/// The tolerances of accuracy grade `q` (1995) for reference diameter `d`
/// and normal module `m` (mm), rounded as the standard rounds them.
pub fn tolerances_1995(q: u32, d: f64, m: f64) -> Tolerances {
    let (dm, mm) = (range_mean(&D_BOUNDS, d), range_mean(&M_BOUNDS, m));
    let step = 2f64.powf(0.5 * (q as f64 - 5.0));
    let r = |v: f64| round_tolerance(v * step);
    Tolerances {
        single_pitch: r(0.3 * (mm + 0.4 * dm.sqrt()) + 4.0),
        profile_total: r(3.2 * mm.sqrt() + 0.22 * dm.sqrt() + 0.7),
        profile_form: r(2.5 * mm.sqrt() + 0.17 * dm.sqrt() + 0.5),
    }
}

/// Tooth-to-tooth tangential composite deviation `f_i'` (um) of grade `q`
/// (ISO 1328-1:1995 annex): `K (4.3 + f_pt + F_alpha)` at the unrounded
/// grade values, `K = 0.2 (eps_gamma + 4) / eps_gamma` below `eps_gamma = 4`,
/// else 0.4.
pub fn tooth_to_tooth_composite(q: u32, d: f64, m: f64, eps_gamma: f64) -> f64 {
    let (dm, mm) = (range_mean(&D_BOUNDS, d), range_mean(&M_BOUNDS, m));
    let step = 2f64.powf(0.5 * (q as f64 - 5.0));
    let k = if eps_gamma < 4.0 {
        0.2 * (eps_gamma + 4.0) / eps_gamma
    } else {
        0.4
    };
    k * (9.0 + 0.3 * mm + 3.2 * mm.sqrt() + 0.34 * dm.sqrt()) * step
}

/// Where a speed lies relative to the main resonance (ISO 6336-1 method B).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KvRange {
    /// `N <= N_S`.
    Subcritical,
    /// `N_S < N <= 1.15`.
    MainResonance,
    /// `1.15 < N < 1.5`.
    Intermediate,
    /// `N >= 1.5`.
    Supercritical,
}

/// What method B needs besides the geometry and stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KvInput {
    /// Reduced mass per unit face width, kg/mm.
    pub reduced_mass: f64,
    /// Nominal tangential load at the reference circle, N.
    pub tangential_load: f64,
    /// Application factor `K_A`.
    pub application_factor: f64,
    /// Effective base pitch deviation `f_pb,eff = f_pb - y_alpha`, um.
    pub base_pitch_dev: f64,
    /// Effective profile form deviation `f_f_alpha,eff = f_f_alpha - y_f`, um.
    pub profile_form_dev: f64,
    /// Tip relief `C_a`, um.
    pub tip_relief: f64,
}

/// The dynamic factor at one speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Kv {
    /// Resonance ratio `N = n1 / n_E1`.
    pub ratio: f64,
    /// Speed range.
    pub range: KvRange,
    /// `K_v`.
    pub kv: f64,
}

/// Method B set-up of a pair: resonance speed and the B and C_v factors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KvModel {
    /// Resonance speed of the pinion, min^-1.
    pub resonance_speed_rpm: f64,
    /// Upper bound `N_S` of the sub-critical range.
    pub n_s: f64,
    /// `B_p`, `B_f`, `B_k`.
    pub b: [f64; 3],
    /// `C_v1 .. C_v7`.
    pub c_v: [f64; 7],
    /// Where method B's assumptions do not hold.
    pub caveats: Vec<String>,
    /// Pinion speed above which ISO recommends method A, rpm.
    #[serde(default)]
    pub method_a_above_rpm: Option<f64>,
}

/// Reduced mass per unit face width of two solid steel-like gears
/// (ISO 6336-1 method B): `(pi/8) (d_m1 / d_b1)^2 d_m1^2 / (1/rho1 + 1/(rho2 u^2))`,
/// `d_m = (d_a + d_f) / 2`, densities in kg/mm^3.
pub fn reduced_mass(g: &PairGeometry, density: [f64; 2]) -> f64 {
    let dm1 = 0.5 * (g.tip_diameter[0] + g.root_diameter[0]);
    let u = g.ratio;
    PI / 8.0 * (dm1 / g.base_diameter[0]).powi(2) * dm1 * dm1
        / (1.0 / density[0] + 1.0 / (density[1] * u * u))
}

impl KvModel {
    /// Method B for pair `g` of stiffness `s`.
    pub fn new(g: &PairGeometry, s: &Stiffness, k: &KvInput) -> KvModel {
        let z1 = g.teeth[0] as f64;
        let resonance_speed_rpm = 30_000.0 / (PI * z1) * (s.c_gamma_alpha / k.reduced_mass).sqrt();
        let w = k.tangential_load * k.application_factor / g.face_width;
        let n_s = if w < 100.0 {
            0.5 + 0.35 * (w / 100.0).sqrt()
        } else {
            0.85
        };
        let b = [
            s.c_prime * k.base_pitch_dev / w,
            s.c_prime * k.profile_form_dev / w,
            (1.0 - s.c_prime * k.tip_relief / w).abs(),
        ];
        let e = g.eps_gamma;
        let c_v = if e <= 2.0 {
            [0.32, 0.34, 0.23, 0.90, 0.47, 0.47, 0.0]
        } else {
            [
                0.32,
                0.57 / (e - 0.3),
                0.096 / (e - 1.56),
                (0.57 - 0.05 * e) / (e - 1.44),
                0.47,
                0.12 / (e - 1.74),
                0.0,
            ]
        };
        let mut c_v = c_v;
        c_v[6] = if e <= 1.5 {
            0.75
        } else if e <= 2.5 {
            0.125 * (PI * (e - 2.0)).sin() + 0.875
        } else {
            1.0
        };
        KvModel {
            resonance_speed_rpm,
            n_s,
            b,
            c_v,
            caveats: vec![],
            method_a_above_rpm: None,
        }
    }

    /// `K_v` at pinion speed `n1` (min^-1).
    pub fn at(&self, n1: f64) -> Kv {
        let n = n1 / self.resonance_speed_rpm;
        let [bp, bf, bk] = self.b;
        let c = self.c_v;
        let main = c[0] * bp + c[1] * bf + c[3] * bk + 1.0;
        let sup = c[4] * bp + c[5] * bf + c[6];
        let (range, kv) = if n <= self.n_s {
            (
                KvRange::Subcritical,
                n * (c[0] * bp + c[1] * bf + c[2] * bk) + 1.0,
            )
        } else if n <= 1.15 {
            (KvRange::MainResonance, main)
        } else if n < 1.5 {
            (KvRange::Intermediate, sup + (main - sup) * (1.5 - n) / 0.35)
        } else {
            (KvRange::Supercritical, sup)
        };
        Kv {
            ratio: n,
            range,
            kv,
        }
    }
}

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
            "above {:.0} rpm, (v z1 / 100) sqrt(u^2 / (1 + u^2)) >= 3 m/s: ISO 6336-1 recommends method A (a dynamic analysis) there",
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

impl GearReport {
    /// The derived quantities as `(quantity, value with unit)` rows, for
    /// text and report tables.
    pub fn rows(&self, speed_rpm: Option<f64>) -> Vec<(String, String)> {
        let g = &self.geometry;
        let s = &self.stiffness;
        let deg = |a: f64| format!("{:.4} deg", a.to_degrees());
        let pair =
            |v: [f64; 2], unit: &str, dec: usize| format!("{:.dec$} / {:.dec$} {unit}", v[0], v[1]);
        let mut r = vec![
            (
                "teeth z1 / z2, ratio u".into(),
                format!("{} / {}, {:.4}", g.teeth[0], g.teeth[1], g.ratio),
            ),
            (
                "normal / transverse module".into(),
                format!("{:.4} / {:.4} mm", g.normal_module, g.transverse_module),
            ),
            (
                "normal / transverse pressure angle".into(),
                format!(
                    "{} / {}",
                    deg(g.normal_pressure_angle),
                    deg(g.transverse_pressure_angle)
                ),
            ),
            (
                "working transverse pressure angle".into(),
                deg(g.working_pressure_angle),
            ),
            (
                "helix angle (pinion hand) / base helix angle".into(),
                format!(
                    "{} ({}) / {}",
                    deg(g.helix_angle),
                    match self.hand {
                        Some(Hand::Left) => "left hand",
                        Some(Hand::Right) => "right hand",
                        None => "spur",
                    },
                    deg(g.base_helix_angle)
                ),
            ),
            (
                "profile shift x1 / x2".into(),
                format!("{:.5} / {:.5}", g.profile_shift[0], g.profile_shift[1]),
            ),
            (
                "centre distance (reference a0)".into(),
                format!(
                    "{:.4} mm ({:.4} mm)",
                    g.centre_distance, g.reference_centre_distance
                ),
            ),
            (
                "reference diameter d1 / d2".into(),
                pair(g.reference_diameter, "mm", 4),
            ),
            (
                "base diameter d_b1 / d_b2".into(),
                pair(g.base_diameter, "mm", 4),
            ),
            (
                "tip diameter d_a1 / d_a2".into(),
                pair(g.tip_diameter, "mm", 4),
            ),
            (
                "root diameter d_f1 / d_f2".into(),
                pair(g.root_diameter, "mm", 4),
            ),
            (
                "root form / active root diameter d_Ff1, d_Nf1".into(),
                format!(
                    "{:.3}, {:.3} mm (gear {:.3}, {:.3} mm)",
                    g.root_form_diameter[0],
                    g.active_root_diameter[0],
                    g.root_form_diameter[1],
                    g.active_root_diameter[1]
                ),
            ),
            (
                "working diameter d_w1 / d_w2".into(),
                pair(g.working_diameter, "mm", 4),
            ),
            (
                "transverse base pitch p_bt".into(),
                format!("{:.4} mm", g.base_pitch),
            ),
            (
                "contact ratios eps_alpha / eps_beta / eps_gamma".into(),
                format!(
                    "{:.5} / {:.5} / {:.5}",
                    g.eps_alpha, g.eps_beta, g.eps_gamma
                ),
            ),
            (
                "virtual teeth z_n1 / z_n2".into(),
                pair(g.virtual_teeth, "", 3),
            ),
            (
                "normal tip thickness".into(),
                pair(g.tip_thickness, "mm", 3),
            ),
            (
                "lever arms R1 / R2 (= d / 2, see note)".into(),
                pair(self.lever_arm_mm, "mm", 4),
            ),
            (
                "ISO 6336-1 method B: q', c'_th".into(),
                format!("{:.6} mm um/N, {:.5} N/(mm um)", s.q_prime, s.c_th),
            ),
            (
                "  C_M, C_R, C_B, low-load, material".into(),
                format!(
                    "{}, {}, {:.4}, {:.4}, {:.4}",
                    s.c_m, s.c_r, s.c_b, s.low_load, s.material
                ),
            ),
            (
                "  single stiffness c'".into(),
                format!("{:.5} N/(mm um)", s.c_prime),
            ),
            (
                "  mesh stiffness c_gamma_alpha / c_gamma_beta".into(),
                format!("{:.5} / {:.5} N/(mm um)", s.c_gamma_alpha, s.c_gamma_beta),
            ),
            (
                "  c_gamma_alpha b (mean mesh stiffness)".into(),
                format!("{:.4e} N/m", self.iso_mesh_stiffness_n_m),
            ),
            (
                "contact-line harmonics a_n / k_m".into(),
                format!(
                    "{:?}",
                    self.harmonics_cos
                        .iter()
                        .map(|v| (v * 1e5).round() / 1e5)
                        .collect::<Vec<_>>()
                ),
            ),
            (
                "contact-line harmonics b_n / k_m".into(),
                format!(
                    "{:?}",
                    self.harmonics_sin
                        .iter()
                        .map(|v| (v * 1e5).round() / 1e5)
                        .collect::<Vec<_>>()
                ),
            ),
            (
                if self.masses_given {
                    "masses m1 / m2 (given)".into()
                } else {
                    "masses m1 / m2 (rings of rim and bore)".into()
                },
                pair(self.mass_kg, "kg", 4),
            ),
            (
                "inertias J1 / J2".into(),
                pair(self.inertia_kg_m2, "kg m^2", 5),
            ),
        ];
        if let Some(t) = &self.tolerances {
            r.push((
                "ISO 1328-1:1995 f_pt, F_alpha, f_f_alpha (pinion; gear)".into(),
                format!(
                    "{}, {}, {}; {}, {}, {} um",
                    t[0].single_pitch,
                    t[0].profile_total,
                    t[0].profile_form,
                    t[1].single_pitch,
                    t[1].profile_total,
                    t[1].profile_form
                ),
            ));
        }
        if let (Some(c), Some(e)) = (self.composite_deviation_um, self.te_amplitude_estimate_um) {
            r.push((
                "tooth-to-tooth composite f_i' (TE amplitude estimate)".into(),
                format!("{c:.2} um ({e:.2} um, an estimate)"),
            ));
        }
        let b = &self.backlash;
        r.push((
            "operating normal backlash min / max (thermal change included)".into(),
            format!(
                "{:.1} / {:.1} um ({:+.1} um)",
                b.min_um, b.max_um, b.thermal_change_um
            ),
        ));
        r.push((
            "model backlash 2b".into(),
            if b.stated_in_mesh {
                format!(
                    "{:.1} um (stated in [mesh], overriding the drawing)",
                    b.used_um
                )
            } else {
                format!("{:.1} um (mean of min and max)", b.used_um)
            },
        ));
        r.push((
            "ISO/TR 10064-2 guidance minimum j_bn,min".into(),
            format!("{:.1} um", b.iso_minimum_um),
        ));
        if let Some(k) = &self.kv {
            r.push((
                "ISO 6336-1 method B resonance speed n_E1".into(),
                format!(
                    "{:.0} rpm (sub-critical up to N_S = {:.3})",
                    k.resonance_speed_rpm, k.n_s
                ),
            ));
            r.push((
                "  B_p, B_f, B_k".into(),
                format!("{:.4}, {:.4}, {:.4}", k.b[0], k.b[1], k.b[2]),
            ));
            if let Some(n) = speed_rpm {
                let kv = k.at(n);
                r.push((
                    format!("  K_v at {n:.0} rpm"),
                    format!("{:.4} (N = {:.4}, {:?})", kv.kv, kv.ratio, kv.range),
                ));
            }
        }
        if let Some(n) = speed_rpm {
            let fz = g.teeth[0] as f64 * n / 60.0;
            r.push((
                format!("mesh frequency / period at {n:.0} rpm"),
                format!("{fz:.2} Hz / {:.4} ms", 1e3 / fz),
            ));
        }
        for n in &self.notes {
            r.push(("note".into(), n.clone()));
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn involute_function_and_its_inverse() {
        for a in [0.1, 0.3, 0.36, 0.5, 0.9] {
            assert!((inv_inverse(inv(a)) - a).abs() < 1e-13, "{a}");
        }
        assert!((inv(20f64.to_radians()) - 0.014904383867336446).abs() < 1e-16);
    }

    #[test]
    fn contact_length_is_constant_for_a_whole_overlap_ratio() {
        for t in [0.0, 0.13, 0.5, 0.77] {
            assert!((contact_line_length(1.55, 2.0, t) - 1.0).abs() < 1e-12);
        }
        let (a, b) = contact_harmonics(1.55, 2.0, 4);
        assert!(a.iter().chain(&b).all(|c| c.abs() < 1e-15));
    }
}

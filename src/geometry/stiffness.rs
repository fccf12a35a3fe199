//! Mesh stiffness, ISO 6336-1:2006 method B (clause 9): the single stiffness
//! `c'` from the theoretical `c'_th = 1/q'` and its factors, and the mesh
//! stiffnesses `c_gamma_alpha`, `c_gamma_beta`.

use super::{PairGeometry, Rack};
use serde::{Deserialize, Serialize};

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

//! The dynamic factor `K_v`, ISO 6336-1:2006 method B (clause 6): reduced
//! mass, resonance speed, and the sub-critical, main-resonance,
//! intermediate and super-critical ranges.

use super::{PairGeometry, Stiffness};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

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

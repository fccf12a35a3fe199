//! The derived quantities of a [`GearReport`] as text rows (quantity, value
//! with unit), for the text output and the report's tables; labelled with
//! the ISO 21771, 6336-1, 1328-1 and 10064-2 quantities they show.

use super::{GearReport, Hand};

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

//! The `[model]` section: which model a study runs, and the spur pair's
//! dimensionless parameters.
//!
//! A spur-sdof study gives its pair either in the dimensionless form of
//! Kahraman & Singh (`[model]` keys `zeta`, `f_m`, `f_e`, `kappa`,
//! `kappa_phase_deg`), validated here into groups with `cc = 1` (the line
//! of action), or with the physical sections of any study (`[geometry]`
//! or a `[gear]` drawing with helix angle 0, `[mesh]`, `[load]`,
//! `[transmission_error]`), which the case reduces to the line of action
//! ([`crate::model::spur_sdof::line_of_action`]). It has no bearings.

use super::Ctx;
use crate::model::{MeshDamping, ModelKind};
use crate::study::case::{DimInputs, Pair};
use crate::study::error::StudyError;
use crate::study::schema::{RawModel, RawStudy};
use std::f64::consts::PI;

/// The spur pair's dimensionless keys, as `(key, given)`.
fn spur_keys(m: &RawModel) -> [(&'static str, bool); 5] {
    [
        ("model.zeta", m.zeta.is_some()),
        ("model.f_m", m.f_m.is_some()),
        ("model.f_e", m.f_e.is_some()),
        ("model.kappa", m.kappa.is_some()),
        ("model.kappa_phase_deg", m.kappa_phase_deg.is_some()),
    ]
}

/// The model of `[model] kind` (the helical pair without one); a spur key
/// in a study of another model is refused.
pub(super) fn kind(ctx: &Ctx<'_>, raw: &RawStudy) -> Result<ModelKind, StudyError> {
    let Some(m) = &raw.model else {
        return Ok(ModelKind::Helical);
    };
    let kind = match m.kind.as_deref() {
        None => ModelKind::Helical,
        Some(k) => ModelKind::by_name(k).ok_or_else(|| {
            let names: Vec<String> = ModelKind::ALL
                .iter()
                .map(|m| format!("\"{}\"", m.name()))
                .collect();
            ctx.invalid(
                "model.kind",
                format!("unknown model \"{k}\"; accepted: {}", names.join(", ")),
            )
        })?,
    };
    if kind.has_helical_groups() {
        if let Some((key, _)) = spur_keys(m).into_iter().find(|(_, given)| *given) {
            return Err(ctx.invalid(
                key,
                format!("`{key}` is a parameter of the spur-sdof model; this study's model is {kind} (set `[model] kind = \"spur-sdof\"` to use it)"),
            ));
        }
    }
    Ok(kind)
}

const NO_DIMENSIONLESS: &str = "a spur-sdof study gives its dimensionless parameters in [model] (zeta, f_m, f_e, kappa, kappa_phase_deg), not in [dimensionless] (the helical pair's groups)";

/// Refuses, before the study's schema is read, a `[dimensionless]` section
/// in a spur-sdof study: its schema would first ask for the helical
/// pair's groups (`mu_1`, ...), which this model has none of.
pub(crate) fn refuse_before_schema(doc: &crate::study::Document) -> Result<(), StudyError> {
    let t = doc.table();
    let kind = t
        .get("model")
        .and_then(|m| m.get("kind"))
        .and_then(|k| k.as_str())
        .and_then(ModelKind::by_name);
    match kind {
        Some(k) if !k.has_helical_groups() && t.contains_key("dimensionless") => Err(doc.error(
            "dimensionless",
            crate::study::error::ErrorKind::Invalid(NO_DIMENSIONLESS.into()),
        )),
        _ => Ok(()),
    }
}

/// Whether a spur-sdof study gives its pair in the dimensionless form.
pub(super) fn is_dimensionless(raw: &RawStudy) -> bool {
    raw.model
        .as_ref()
        .is_some_and(|m| spur_keys(m).iter().any(|(_, given)| *given))
}

/// The sections a spur-sdof study cannot have: `[bearings]` always (the
/// model has none), `[dimensionless]` always (its groups are the helical
/// pair's; the spur pair's go in `[model]`), and the physical sections
/// when `[model]` gives the dimensionless parameters.
pub(super) fn refuse_sections(ctx: &Ctx<'_>, raw: &RawStudy) -> Result<(), StudyError> {
    if raw.bearings.is_some() {
        return Err(ctx.invalid(
            "bearings",
            "the spur-sdof model has no bearings (a torsional model on rigid shafts); remove [bearings] or use the helical model",
        ));
    }
    if raw.dimensionless.is_some() {
        return Err(ctx.invalid("dimensionless", NO_DIMENSIONLESS));
    }
    if is_dimensionless(raw) {
        for (sec, present) in [
            ("geometry", raw.geometry.is_some()),
            ("gear", raw.gear.is_some()),
            ("mesh", raw.mesh.is_some()),
            ("transmission_error", raw.transmission_error.is_some()),
            ("load", raw.load.is_some()),
        ] {
            if present {
                return Err(ctx.invalid(
                    sec,
                    format!("[{sec}] is a physical section and cannot be combined with the spur pair's dimensionless [model] parameters; give the pair one way"),
                ));
            }
        }
    }
    Ok(())
}

/// The dimensionless spur pair of `[model]` as groups on the line of
/// action (`cc = 1`, no bearing coupling), its excitation `F_e Omega^2
/// cos(Omega tau)` as the transmission error `F_e sin(Omega tau + pi/2)`.
pub(super) fn spur_dimensionless(ctx: &mut Ctx<'_>, m: &RawModel) -> Result<DimInputs, StudyError> {
    let required = |key: &str, v: Option<f64>, what: &str| {
        v.ok_or_else(|| ctx.invalid(key, format!("{what} is missing")))
            .and_then(|v| ctx.real(key, v))
    };
    let zeta = required(
        "model.zeta",
        m.zeta,
        "the damping ratio `zeta` (0 < zeta < 1)",
    )?;
    let f_m = required(
        "model.f_m",
        m.f_m,
        "the mean load `f_m` (> 0, units of k_m b)",
    )?;
    let f_e = ctx.assume("model.f_e", m.f_e, 0.0);
    let f_e = ctx.real("model.f_e", f_e)?;
    let (kappa_cos, kappa_sin) = stiffness(ctx, m)?;
    Ok(DimInputs {
        cc: 1.0,
        cs: 0.0,
        angles_deg: None,
        mu: [0.0; 2],
        r: [1.0; 4],
        zeta_bearing_all: 0.1,
        zeta_bearing_each: [None; 4],
        zeta_m: zeta,
        mesh_damping: MeshDamping::Always,
        f_m,
        e_0: 0.0,
        e_a: f_e,
        phase: PI / 2.0,
        kappa_cos,
        kappa_sin,
        scale: None,
    })
}

/// `kappa_n cos(n Omega tau + phi_n)` as the cosine and sine coefficients
/// `(kappa_n cos phi_n, -kappa_n sin phi_n)`.
fn stiffness(ctx: &Ctx<'_>, m: &RawModel) -> Result<(Vec<f64>, Vec<f64>), StudyError> {
    let kappa = m.kappa.clone().unwrap_or_default();
    let phase = m
        .kappa_phase_deg
        .clone()
        .unwrap_or_else(|| vec![0.0; kappa.len()]);
    if phase.len() != kappa.len() {
        return Err(ctx.invalid(
            "model.kappa_phase_deg",
            format!(
                "{} phases for {} stiffness harmonics; accepted: one phase (deg) per entry of `kappa`",
                phase.len(),
                kappa.len()
            ),
        ));
    }
    if kappa.len() > 32 {
        return Err(ctx.invalid(
            "model.kappa",
            format!("{} stiffness harmonics; accepted: at most 32", kappa.len()),
        ));
    }
    for (n, k) in kappa.iter().enumerate() {
        if !(k.is_finite() && *k >= 0.0) {
            return Err(ctx.invalid(
                "model.kappa",
                format!(
                    "harmonic {} is {k}; accepted: 0 <= kappa_n (relative to the mean stiffness)",
                    n + 1
                ),
            ));
        }
    }
    for (n, p) in phase.iter().enumerate() {
        if !(p.is_finite() && p.abs() <= 360.0) {
            return Err(ctx.invalid(
                "model.kappa_phase_deg",
                format!(
                    "phase {} is {p}; accepted: -360 <= value <= 360 (deg)",
                    n + 1
                ),
            ));
        }
    }
    let sum: f64 = kappa.iter().sum();
    if sum >= 1.0 {
        return Err(ctx.invalid(
            "model.kappa",
            format!("the stiffness harmonics sum to {sum:.4}; accepted: sum of kappa_n < 1, so that the mesh stiffness stays positive"),
        ));
    }
    Ok(kappa
        .iter()
        .zip(&phase)
        .map(|(k, p)| {
            let (s, c) = p.to_radians().sin_cos();
            (k * c, -k * s)
        })
        .unzip())
}

/// What a spur-sdof pair given physically must be: a spur pair (helix
/// angle 0) whose damping acts always (the model's field is continuous
/// across the switches).
pub(super) fn check_spur_pair(
    ctx: &Ctx<'_>,
    raw: &RawStudy,
    pair: &Pair,
) -> Result<(), StudyError> {
    let Pair::Physical(p) = pair else {
        return Ok(());
    };
    if p.helix_angle_rad != 0.0 {
        let key = if raw.gear.is_some() {
            "gear.helix_angle_deg"
        } else {
            "geometry.helix_angle_deg"
        };
        return Err(ctx.invalid(
            key,
            format!(
                "the spur-sdof model is a spur pair; accepted: helix angle 0 (this study gives {} deg; use the helical model for a helical pair)",
                p.helix_angle_rad.to_degrees()
            ),
        ));
    }
    if p.mesh_damping != MeshDamping::Always {
        return Err(ctx.invalid(
            "mesh.damping",
            "the spur-sdof model's mesh damping acts always (Kahraman & Singh); accepted: \"always\"",
        ));
    }
    Ok(())
}

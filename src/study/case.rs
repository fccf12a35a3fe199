//! # A validated case: everything one operating point needs
//!
//! Owns [`Case`]: the gear pair's inputs as the study states them (typed,
//! validated, in the units the study chose), the quantities derived from
//! them ([`Physical`] with masses and inertias, the dimensionless [`Groups`],
//! Omega), and the solver and classification settings. A knob changes
//! one input (in `study::keys`) and calls [`Case::derive`], which recomputes the derived
//! quantities and checks those that are not inputs themselves (the
//! dimensionless groups, the Omega of a speed in rpm).

use super::limits::{OMEGA_MAX, OMEGA_MIN};
use crate::analysis::{InitialState, SolverSettings};
use crate::classify::ClassifySettings;
use crate::model::spur_sdof::SpurParams;
use crate::model::{Groups, MeshDamping, ModelKind, Physical, Scale};

/// Half backlash as stated: half in mm or total in um.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Backlash {
    /// `mesh.half_backlash_mm`.
    HalfMm(f64),
    /// `mesh.total_backlash_um`.
    TotalUm(f64),
}

impl Backlash {
    /// Half backlash b, m.
    pub fn half_m(self) -> f64 {
        match self {
            Backlash::HalfMm(v) => v * 1e-3,
            Backlash::TotalUm(v) => v * 0.5e-6,
        }
    }
}

/// Load as stated: pinion torque or tangential force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Load {
    /// `load.pinion_torque_nm`: F_T = T / R1.
    TorqueNm(f64),
    /// `load.tangential_force_n`.
    ForceN(f64),
}

/// Transmission-error phase as stated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// Degrees.
    Deg(f64),
    /// Radians.
    Rad(f64),
}

impl Phase {
    /// The phase in rad.
    pub fn rad(self) -> f64 {
        match self {
            Phase::Deg(v) => v.to_radians(),
            Phase::Rad(v) => v,
        }
    }
}

/// Operating speed as stated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Speed {
    /// Mesh frequency ratio Omega.
    Omega(f64),
    /// Pinion speed, rpm (needs physical scales).
    Rpm(f64),
}

/// Physical inputs of a gear pair (SI, validated), as stated: masses and
/// inertias are `None` when derived from solid discs, bearing values per
/// direction `None` when the common value applies.
#[derive(Debug, Clone, PartialEq)]
pub struct GearInputs {
    /// Teeth of pinion and gear.
    pub teeth: [u32; 2],
    /// Mesh (pitch) radii R_i, m.
    pub mesh_radius_m: [f64; 2],
    /// Normal module, m.
    pub normal_module_m: f64,
    /// Normal pressure angle, rad.
    pub pressure_angle_rad: f64,
    /// Helix angle (sign = hand), rad.
    pub helix_angle_rad: f64,
    /// Face width, m.
    pub face_width_m: f64,
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
    /// Given masses, kg.
    pub mass_kg: [Option<f64>; 2],
    /// Given polar moments of inertia, kg m^2.
    pub inertia_kg_m2: [Option<f64>; 2],
    /// Mean mesh stiffness k_m, N/m.
    pub mesh_stiffness_n_m: f64,
    /// Stiffness harmonics a_n / k_m.
    pub stiffness_cos: Vec<f64>,
    /// Stiffness harmonics b_n / k_m.
    pub stiffness_sin: Vec<f64>,
    /// Backlash.
    pub backlash: Backlash,
    /// Mesh damping ratio.
    pub mesh_damping_ratio: f64,
    /// Where the mesh damping acts (`mesh.damping`).
    pub mesh_damping: MeshDamping,
    /// Mean transmission error, m.
    pub te_mean_m: f64,
    /// Transmission error amplitude, m.
    pub te_amplitude_m: f64,
    /// Transmission error phase.
    pub te_phase: Phase,
    /// Bearing stiffness for all four directions, N/m.
    pub bearing_stiffness_all: f64,
    /// Bearing damping ratio for all four directions.
    pub bearing_damping_all: f64,
    /// Per-direction bearing stiffness `[[1y, 1z], [2y, 2z]]`, N/m.
    pub bearing_stiffness_each: [[Option<f64>; 2]; 2],
    /// Per-direction bearing damping ratio.
    pub bearing_damping_each: [[Option<f64>; 2]; 2],
    /// Load.
    pub load: Load,
}

impl GearInputs {
    /// The physical parameters: solid-disc masses and inertias where none
    /// are given, per-direction bearings over the common value.
    pub fn physical(&self) -> Physical {
        let [r1, r2] = self.mesh_radius_m;
        let disc = |r: f64| Physical::disc_mass(self.density_kg_m3, r, self.face_width_m);
        let disc_m = [disc(r1), disc(r2)];
        let mass = [
            self.mass_kg[0].unwrap_or(disc_m[0]),
            self.mass_kg[1].unwrap_or(disc_m[1]),
        ];
        let inertia = [
            self.inertia_kg_m2[0].unwrap_or(disc_m[0] * r1 * r1 / 2.0),
            self.inertia_kg_m2[1].unwrap_or(disc_m[1] * r2 * r2 / 2.0),
        ];
        let each = |all: f64, e: &[[Option<f64>; 2]; 2]| {
            [
                [e[0][0].unwrap_or(all), e[0][1].unwrap_or(all)],
                [e[1][0].unwrap_or(all), e[1][1].unwrap_or(all)],
            ]
        };
        Physical {
            teeth: self.teeth,
            mesh_radius_m: self.mesh_radius_m,
            normal_module_m: self.normal_module_m,
            pressure_angle_rad: self.pressure_angle_rad,
            helix_angle_rad: self.helix_angle_rad,
            face_width_m: self.face_width_m,
            density_kg_m3: self.density_kg_m3,
            mass_kg: mass,
            inertia_kg_m2: inertia,
            mesh_stiffness_n_m: self.mesh_stiffness_n_m,
            stiffness_cos: self.stiffness_cos.clone(),
            stiffness_sin: self.stiffness_sin.clone(),
            half_backlash_m: self.backlash.half_m(),
            mesh_damping_ratio: self.mesh_damping_ratio,
            mesh_damping: self.mesh_damping,
            te_mean_m: self.te_mean_m,
            te_amplitude_m: self.te_amplitude_m,
            te_phase_rad: self.te_phase.rad(),
            bearing_stiffness_n_m: each(self.bearing_stiffness_all, &self.bearing_stiffness_each),
            bearing_damping_ratio: each(self.bearing_damping_all, &self.bearing_damping_each),
            tangential_force_n: match self.load {
                Load::TorqueNm(t) => t / r1,
                Load::ForceN(f) => f,
            },
        }
    }
}

/// Dimensionless inputs (validated), as stated.
#[derive(Debug, Clone, PartialEq)]
pub struct DimInputs {
    /// cc when given directly.
    pub cc: f64,
    /// cs when given directly.
    pub cs: f64,
    /// `(pressure, helix)` angles in deg when the cosines come from them.
    pub angles_deg: Option<(f64, f64)>,
    /// Mass ratios.
    pub mu: [f64; 2],
    /// Bearing frequency ratios `[1y, 1z, 2y, 2z]`.
    pub r: [f64; 4],
    /// Common bearing damping ratio.
    pub zeta_bearing_all: f64,
    /// Per-direction bearing damping ratios.
    pub zeta_bearing_each: [Option<f64>; 4],
    /// Mesh damping ratio.
    pub zeta_m: f64,
    /// Where the mesh damping acts (`dimensionless.mesh_damping`).
    pub mesh_damping: MeshDamping,
    /// Load F_m.
    pub f_m: f64,
    /// e_0 / b.
    pub e_0: f64,
    /// e_a / b.
    pub e_a: f64,
    /// Phase, rad.
    pub phase: f64,
    /// Stiffness harmonics.
    pub kappa_cos: Vec<f64>,
    /// Stiffness harmonics.
    pub kappa_sin: Vec<f64>,
    /// Physical scales, when given.
    pub scale: Option<Scale>,
}

impl DimInputs {
    /// The groups.
    pub fn groups(&self) -> Groups {
        let (cc, cs) = match self.angles_deg {
            Some((a, b)) => {
                let (a, b) = (a.to_radians(), b.to_radians());
                (a.cos() * b.cos(), a.cos() * b.sin())
            }
            None => (self.cc, self.cs),
        };
        Groups {
            cc,
            cs,
            mu: self.mu,
            r: self.r,
            zeta_b: std::array::from_fn(|i| {
                self.zeta_bearing_each[i].unwrap_or(self.zeta_bearing_all)
            }),
            zeta_m: self.zeta_m,
            mesh_damping: self.mesh_damping,
            f_m: self.f_m,
            e_0: self.e_0,
            e_a: self.e_a,
            phase: self.phase,
            kappa_cos: self.kappa_cos.clone(),
            kappa_sin: self.kappa_sin.clone(),
            scale: self.scale.clone(),
        }
    }
}

/// The pair's inputs: physical parameters or dimensionless groups.
#[derive(Debug, Clone, PartialEq)]
pub enum Pair {
    /// `[geometry]`, `[mesh]`, ...
    Physical(GearInputs),
    /// `[dimensionless]`.
    Dimensionless(DimInputs),
}

/// A derived quantity out of its range: the key to blame and why (the
/// message is the error's text).
#[derive(Debug, Clone, PartialEq, thiserror::Error, serde::Serialize)]
#[error("{message}")]
pub struct DeriveError {
    /// The input key most likely at fault.
    pub key: &'static str,
    /// One-line explanation with the accepted range.
    pub message: String,
}

/// A validated operating case.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// The model the case runs (`[model] kind`; the helical pair by
    /// default). A spur-sdof case's inputs are a pair like any other (its
    /// `[model]` parameters are dimensionless groups with `cc = 1`); its
    /// [`groups`](Case::groups) are reduced to the line of action
    /// ([`crate::model::spur_sdof::line_of_action`]) and
    /// [`Case::spur`] gives its parameters.
    pub model: ModelKind,
    /// Inputs as stated.
    pub pair: Pair,
    /// Operating speed as stated.
    pub speed: Speed,
    /// Integration settings.
    pub solver: SolverSettings,
    /// Classification thresholds.
    pub classify: ClassifySettings,
    /// Physical parameters (derived; `None` for a dimensionless study).
    pub physical: Option<Physical>,
    /// Dimensionless groups (derived).
    pub groups: Groups,
    /// Mesh frequency ratio Omega (derived from the speed).
    pub omega: f64,
    /// Where simulate and the first point of a sweep start (`[initial]`;
    /// every point of a fresh sweep).
    pub initial: InitialState,
    /// The drawn pair's ISO 6336 rating (`[rating]`): what "safe" is
    /// judged by at every point of this case (its drawing is not a knob, so
    /// a moved case keeps it; a load knob scales its stresses).
    pub rating: Option<std::sync::Arc<crate::rating::PairRating>>,
}

impl Case {
    /// The rating sheet at the operating speed with ISO's K_v (None
    /// without `[rating]` or a speed).
    pub fn rating_sheet(&self) -> Option<crate::rating::RatingSheet> {
        Some(self.rating.as_deref()?.sheet(self.rpm()?))
    }

    /// The ISO 6336 rating of a point of this case at pinion speed `rpm`
    /// with dynamic factor `dynamic_factor` (None without `[rating]`, a
    /// speed or a load).
    pub fn rate(&self, rpm: Option<f64>, dynamic_factor: f64) -> Option<crate::rating::RatingAt> {
        let (r, rpm, p) = (self.rating.as_deref()?, rpm?, self.physical.as_ref()?);
        r.at_load(rpm, dynamic_factor, p.tangential_force_n)
    }

    /// A case from validated inputs; derives and checks the rest.
    pub fn new(
        model: ModelKind,
        pair: Pair,
        speed: Speed,
        solver: SolverSettings,
        classify: ClassifySettings,
    ) -> Result<Case, DeriveError> {
        let groups = match &pair {
            Pair::Physical(p) => p.physical().groups(),
            Pair::Dimensionless(d) => d.groups(),
        };
        let mut c = Case {
            rating: None,
            model,
            pair,
            speed,
            solver,
            classify,
            physical: None,
            groups,
            omega: f64::NAN,
            initial: InitialState::Equilibrium,
        };
        c.derive()?;
        Ok(c)
    }

    /// Recomputes the derived quantities from the inputs and checks them.
    pub fn derive(&mut self) -> Result<(), DeriveError> {
        match &self.pair {
            Pair::Physical(p) => {
                let ph = p.physical();
                let g = ph.groups();
                check_groups(&g)?;
                self.physical = Some(ph);
                self.groups = g;
            }
            Pair::Dimensionless(d) => {
                self.physical = None;
                self.groups = d.groups();
            }
        }
        self.groups = self.model.groups_of(&self.groups);
        self.omega = match self.speed {
            Speed::Omega(w) => w,
            Speed::Rpm(r) => {
                let per = self.rpm_per_omega().ok_or(DeriveError {
                    key: "operating.pinion_speed_rpm",
                    message: "a speed in rpm needs physical scales; this dimensionless study has none (give `omega`)".into(),
                })?;
                let w = r / per;
                if !(w.is_finite() && (OMEGA_MIN..=OMEGA_MAX).contains(&w)) {
                    return Err(DeriveError {
                        key: "operating.pinion_speed_rpm",
                        message: format!(
                            "speed = {r} rpm gives Omega = {w}, out of range; accepted: {} <= rpm <= {} (Omega {OMEGA_MIN} to {OMEGA_MAX})",
                            inward(OMEGA_MIN * per, true),
                            inward(OMEGA_MAX * per, false)
                        ),
                    });
                }
                w
            }
        };
        let s = &self.solver;
        if s.transient_periods_min > s.transient_periods_max {
            return Err(DeriveError {
                key: "solver.transient_periods_min",
                message: format!(
                    "transient_periods_min = {} exceeds transient_periods_max = {}; accepted: min <= max",
                    s.transient_periods_min, s.transient_periods_max
                ),
            });
        }
        Ok(())
    }

    /// The spur pair's parameters (a spur-sdof case; None for another
    /// model).
    pub fn spur(&self) -> Option<SpurParams> {
        self.model.spur_params(&self.groups)
    }

    /// Pinion rpm per unit Omega, when the case has physical scales.
    pub fn rpm_per_omega(&self) -> Option<f64> {
        self.groups.scale.as_ref().map(Scale::rpm_per_omega)
    }

    /// Pinion speed, rpm (when the case has physical scales).
    pub fn rpm(&self) -> Option<f64> {
        self.rpm_per_omega().map(|k| k * self.omega)
    }
}

/// The dimensionless groups of physical parameters must lie where the
/// dimensionless form accepts them (extreme but individually valid inputs,
/// e.g. a mesh stiffness of 1e-300 N/m, would otherwise give infinities).
fn check_groups(g: &Groups) -> Result<(), DeriveError> {
    let checks: [(&'static str, &str, f64, f64, f64); 5] = [
        (
            "mesh.stiffness_n_per_m",
            "natural frequency w_n (rad/s)",
            g.scale.as_ref().map_or(1.0, |s| s.natural_frequency_rad_s),
            1e-6,
            1e12,
        ),
        (
            "bearings.stiffness_n_per_m",
            "bearing frequency ratio r = sqrt(k_b/m) / w_n",
            g.r.iter().copied().fold(0.0, f64::max),
            1e-6,
            1e4,
        ),
        (
            "geometry.mass_pinion_kg",
            "mass ratio mu = m_e / m",
            g.mu[0].max(g.mu[1]),
            1e-9,
            1e3,
        ),
        (
            "load.pinion_torque_nm",
            "dimensionless load F_m = F_T / (k_m b)",
            g.f_m,
            1e-12,
            1e6,
        ),
        (
            "transmission_error.amplitude_um",
            "dimensionless error amplitude e_a / b",
            g.e_a,
            0.0,
            1e6,
        ),
    ];
    for (key, what, v, lo, hi) in checks {
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(DeriveError {
                key,
                message: format!("the parameters give {what} = {v:e}, outside {lo:e} ... {hi:e}; check the stiffnesses, masses, load and backlash"),
            });
        }
    }
    let r_min = g.r.iter().copied().fold(f64::INFINITY, f64::min);
    if !(r_min.is_finite() && r_min >= 1e-6) {
        return Err(DeriveError {
            key: "bearings.stiffness_n_per_m",
            message: format!("the parameters give a bearing frequency ratio {r_min:e} < 1e-6; check the bearing stiffnesses and masses"),
        });
    }
    Ok(())
}

/// A bound as a person reads it, rounded towards the inside of the range
/// (up for a lower bound, down for an upper one) so that the number shown
/// is itself accepted: 7.4165 -> `7.417`, 741649.988 -> `741649`.
pub fn inward(x: f64, lower: bool) -> String {
    let digits = if x.abs() >= 100.0 { 0 } else { 3 };
    let f = 10f64.powi(digits);
    let v = if lower {
        (x * f).ceil() / f
    } else {
        (x * f).floor() / f
    };
    format!("{v}")
}

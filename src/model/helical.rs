//! # The helical gear pair model (MODEL.md is the contract)
//!
//! Owns the physics: physical gear-pair parameters ([`Physical`]), their
//! dimensionless groups ([`Groups`], MODEL.md section 3) and the equations of
//! motion as an [`OdeSystem`] ([`GearSystem`]).
//!
//! The pair is the seed's *6-DOF* bending–torsion–axial lumped model (two
//! rotations, two transverse and two axial displacements). The free
//! rigid-body rotation is removed with the dynamic transmission error
//! `x = R1 theta1 - R2 theta2`, so the integrated system has 5 DOF and 10
//! first-order states, ordered
//! `[X, Y1, Z1, Y2, Z2, X', Y1', Z1', Y2', Z2']` (lengths divided by the half
//! backlash `b`, `' = d/dtau`, `tau = w_n t`).
//!
//! The normal mesh deflection `Delta = cc (X + Y1 - Y2) + cs (Z1 - Z2) - E(tau)`
//! enters the backlash function `g`; the two switching functions are
//! `Delta - 1` and `Delta + 1`. Mesh damping acts always, as the seed writes it
//! (`MeshDamping::Always`), or only in contact (`MeshDamping::Contact`: the
//! field jumps at a switch and [`GearSystem`]'s saltation matrix carries the
//! tangent across).
//!
//! `R_i` are the seed's "base circle radii"; they equal the pitch radii
//! `m_n z_i / (2 cos beta)`, so the code calls them `mesh_radius`.

use super::mesh::{gap, gap_slope, in_contact, mesh_switch, Contact, Mesh, MeshObservation};
use crate::ode::{OdeSystem, State};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Names of the ten states in order (time-history columns, `[initial]
/// state`): positions in units of b, `d` for the rate per tau.
pub const STATE_NAMES: [&str; 10] = [
    "X", "Y1", "Z1", "Y2", "Z2", "dX", "dY1", "dZ1", "dY2", "dZ2",
];

/// Number of first-order states of the reduced gear model.
pub const DIM: usize = 10;

/// Gear-model state.
pub type GearState = State<DIM>;

/// Where the mesh damping `2 zeta_m Delta'` acts (`mesh.damping`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MeshDamping {
    /// Always, in the gap too: the seed's equations (MODEL.md) as written;
    /// the vector field is continuous across the switches.
    #[default]
    Always,
    /// Only with the teeth in contact (`|Delta| > 1`, as the contact
    /// stiffness): the field jumps at a switch by the damping force, and
    /// the saltation matrix carries the tangent across it.
    Contact,
}

/// Validated physical parameters of a helical gear pair (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Physical {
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
    /// Material density, kg/m^3.
    pub density_kg_m3: f64,
    /// Masses of pinion and gear, kg.
    pub mass_kg: [f64; 2],
    /// Polar moments of inertia of pinion and gear, kg m^2.
    pub inertia_kg_m2: [f64; 2],
    /// Mean mesh stiffness k_m, N/m.
    pub mesh_stiffness_n_m: f64,
    /// Mesh stiffness harmonics a_n / k_m (cosine) and b_n / k_m (sine).
    pub stiffness_cos: Vec<f64>,
    /// See `stiffness_cos`.
    pub stiffness_sin: Vec<f64>,
    /// Half backlash b, m.
    pub half_backlash_m: f64,
    /// Mesh damping ratio zeta_m (the seed's zeta_g).
    pub mesh_damping_ratio: f64,
    /// Where the mesh damping acts.
    #[serde(default)]
    pub mesh_damping: MeshDamping,
    /// Mean static transmission error e_0, m.
    pub te_mean_m: f64,
    /// Static transmission error amplitude e_a, m.
    pub te_amplitude_m: f64,
    /// Static transmission error phase phi, rad.
    pub te_phase_rad: f64,
    /// Bearing stiffness `[[k1y, k1z], [k2y, k2z]]`, N/m.
    pub bearing_stiffness_n_m: [[f64; 2]; 2],
    /// Bearing damping ratios `[[z1y, z1z], [z2y, z2z]]`.
    pub bearing_damping_ratio: [[f64; 2]; 2],
    /// Tangential load F_T = T1 / R1, N.
    pub tangential_force_n: f64,
}

/// Physical scales that tie the dimensionless model to physical units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scale {
    /// Half backlash b, m (the length scale).
    pub half_backlash_m: f64,
    /// Natural frequency w_n = sqrt(k_m / m_e), rad/s (the time scale).
    pub natural_frequency_rad_s: f64,
    /// Mean mesh stiffness k_m, N/m (force scale k_m b).
    pub mesh_stiffness_n_m: f64,
    /// Pinion teeth z_1 (w_h = z_1 * pinion speed).
    pub teeth_pinion: u32,
    /// Equivalent mass m_e, kg.
    pub equivalent_mass_kg: f64,
}

impl Scale {
    /// Pinion speed in rpm per unit of Omega: `w_n 60 / (2 pi z_1)`.
    pub fn rpm_per_omega(&self) -> f64 {
        self.natural_frequency_rad_s * 60.0 / (2.0 * PI * self.teeth_pinion as f64)
    }

    /// Pinion speed at `omega`, rpm.
    pub fn rpm(&self, omega: f64) -> f64 {
        omega * self.rpm_per_omega()
    }

    /// Mesh frequency at `omega`, Hz: `Omega w_n / 2 pi`.
    pub fn mesh_frequency_hz(&self, omega: f64) -> f64 {
        omega * self.natural_frequency_rad_s / (2.0 * PI)
    }

    /// Force scale k_m b, N.
    pub fn force_n(&self) -> f64 {
        self.mesh_stiffness_n_m * self.half_backlash_m
    }
}

/// Dimensionless groups of MODEL.md section 3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Groups {
    /// cos(alpha) cos(beta): tangential direction cosine.
    pub cc: f64,
    /// cos(alpha) sin(beta): axial direction cosine.
    pub cs: f64,
    /// Mass ratios mu_i = m_e / m_i.
    pub mu: [f64; 2],
    /// Bearing frequency ratios `[r_1y, r_1z, r_2y, r_2z]`.
    pub r: [f64; 4],
    /// Bearing damping ratios `[z_1y, z_1z, z_2y, z_2z]`.
    pub zeta_b: [f64; 4],
    /// Mesh damping ratio zeta_m.
    pub zeta_m: f64,
    /// Where the mesh damping acts.
    #[serde(default)]
    pub mesh_damping: MeshDamping,
    /// Dimensionless load F_m = F_T / (k_m b).
    pub f_m: f64,
    /// Dimensionless mean transmission error e_0 / b.
    pub e_0: f64,
    /// Dimensionless transmission error amplitude E_a = e_a / b.
    pub e_a: f64,
    /// Transmission error phase, rad.
    pub phase: f64,
    /// Stiffness harmonics a_n / k_m.
    pub kappa_cos: Vec<f64>,
    /// Stiffness harmonics b_n / k_m.
    pub kappa_sin: Vec<f64>,
    /// Physical scales, when the model came from physical parameters (or the
    /// study gave them).
    pub scale: Option<Scale>,
}

impl Physical {
    /// Solid-disc mass `rho pi R^2 w`, kg.
    pub fn disc_mass(density: f64, radius: f64, width: f64) -> f64 {
        density * PI * radius * radius * width
    }

    /// Equivalent mass `m_e = J1 J2 / (J1 R2^2 + J2 R1^2)`, kg.
    pub fn equivalent_mass(&self) -> f64 {
        let [j1, j2] = self.inertia_kg_m2;
        let [r1, r2] = self.mesh_radius_m;
        j1 * j2 / (j1 * r2 * r2 + j2 * r1 * r1)
    }

    /// Natural frequency `w_n = sqrt(k_m / m_e)`, rad/s.
    pub fn natural_frequency(&self) -> f64 {
        (self.mesh_stiffness_n_m / self.equivalent_mass()).sqrt()
    }

    /// Dimensionless groups of this pair.
    pub fn groups(&self) -> Groups {
        let me = self.equivalent_mass();
        let wn = self.natural_frequency();
        let b = self.half_backlash_m;
        let (ca, sb, cb) = (
            self.pressure_angle_rad.cos(),
            self.helix_angle_rad.sin(),
            self.helix_angle_rad.cos(),
        );
        let ratio = |k: f64, m: f64| (k / m).sqrt() / wn;
        let [[k1y, k1z], [k2y, k2z]] = self.bearing_stiffness_n_m;
        let [m1, m2] = self.mass_kg;
        let [[z1y, z1z], [z2y, z2z]] = self.bearing_damping_ratio;
        Groups {
            cc: ca * cb,
            cs: ca * sb,
            mu: [me / m1, me / m2],
            r: [
                ratio(k1y, m1),
                ratio(k1z, m1),
                ratio(k2y, m2),
                ratio(k2z, m2),
            ],
            zeta_b: [z1y, z1z, z2y, z2z],
            zeta_m: self.mesh_damping_ratio,
            mesh_damping: self.mesh_damping,
            f_m: self.tangential_force_n / (self.mesh_stiffness_n_m * b),
            e_0: self.te_mean_m / b,
            e_a: self.te_amplitude_m / b,
            phase: self.te_phase_rad,
            kappa_cos: self.stiffness_cos.clone(),
            kappa_sin: self.stiffness_sin.clone(),
            scale: Some(Scale {
                half_backlash_m: b,
                natural_frequency_rad_s: wn,
                mesh_stiffness_n_m: self.mesh_stiffness_n_m,
                teeth_pinion: self.teeth[0],
                equivalent_mass_kg: me,
            }),
        }
    }
}

/// Time-dependent coefficients of the gear model at one `tau`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshForcing {
    /// Dimensionless mesh stiffness kappa(tau).
    pub kappa: f64,
    /// Dimensionless static transmission error E(tau).
    pub e: f64,
    /// Its derivative dE/dtau.
    pub de: f64,
}

/// The gear pair at one mesh frequency ratio Omega, ready to integrate.
#[derive(Debug, Clone)]
pub struct GearSystem {
    groups: Groups,
    omega: f64,
    two_zeta_r: [f64; 4],
    r2: [f64; 4],
    two_zeta_m: f64,
    /// Mesh damping in the gap too (`MeshDamping::Always`).
    damps_gap: bool,
    /// `(sin, cos)` of the transmission error's phase.
    phase_sin_cos: (f64, f64),
}

impl GearSystem {
    /// The model of `groups` driven at mesh frequency ratio `omega = w_h / w_n`.
    pub fn new(groups: &Groups, omega: f64) -> Self {
        let two_zeta_r = std::array::from_fn(|i| 2.0 * groups.zeta_b[i] * groups.r[i]);
        let r2 = std::array::from_fn(|i| groups.r[i] * groups.r[i]);
        Self {
            groups: groups.clone(),
            omega,
            two_zeta_r,
            r2,
            two_zeta_m: 2.0 * groups.zeta_m,
            damps_gap: groups.mesh_damping == MeshDamping::Always,
            phase_sin_cos: groups.phase.sin_cos(),
        }
    }

    /// The dimensionless groups.
    pub fn groups(&self) -> &Groups {
        &self.groups
    }

    /// Mesh frequency ratio Omega.
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// Mesh period in tau, `2 pi / Omega`.
    pub fn mesh_period(&self) -> f64 {
        2.0 * PI / self.omega
    }

    /// Normal mesh deflection Delta (in units of b).
    #[inline(always)]
    pub fn deflection(&self, f: &MeshForcing, x: &GearState) -> f64 {
        let g = &self.groups;
        g.cc * (x[0] + x[1] - x[3]) + g.cs * (x[2] - x[4]) - f.e
    }

    /// Deflection rate dDelta/dtau.
    #[inline(always)]
    pub fn deflection_rate(&self, f: &MeshForcing, x: &GearState) -> f64 {
        let g = &self.groups;
        g.cc * (x[5] + x[6] - x[8]) + g.cs * (x[7] - x[9]) - f.de
    }

    /// Dimensionless normal mesh force P = F_n / (k_m b).
    #[inline(always)]
    pub fn mesh_force(&self, f: &MeshForcing, x: &GearState) -> f64 {
        let d = self.deflection(f, x);
        f.kappa * gap(d) + self.damping(gap_slope(d) > 0.0) * self.deflection_rate(f, x)
    }

    /// The mesh damping coefficient `2 zeta_m` in contact (`contact`) or in
    /// the gap (zero there with `MeshDamping::Contact`).
    #[inline(always)]
    fn damping(&self, contact: bool) -> f64 {
        if contact || self.damps_gap {
            self.two_zeta_m
        } else {
            0.0
        }
    }

    /// The field with the mesh force `p` (dimensionless) given.
    #[inline(always)]
    fn rhs_with_force(&self, x: &GearState, p: f64) -> GearState {
        let g = &self.groups;
        let (tz, r2) = (&self.two_zeta_r, &self.r2);
        SVector::from([
            x[5],
            x[6],
            x[7],
            x[8],
            x[9],
            g.f_m - g.cc * p,
            -tz[0] * x[6] - r2[0] * x[1] - g.mu[0] * g.cc * p,
            -tz[1] * x[7] - r2[1] * x[2] - g.mu[0] * g.cs * p,
            -tz[2] * x[8] - r2[2] * x[3] + g.mu[1] * g.cc * p,
            -tz[3] * x[9] - r2[3] * x[4] + g.mu[1] * g.cs * p,
        ])
    }

    /// Where the mesh damping acts.
    pub fn mesh_damping(&self) -> MeshDamping {
        self.groups.mesh_damping
    }

    /// The damping force `2 zeta_m Delta'` that acts (zero in the gap with
    /// `MeshDamping::Contact`), dimensionless.
    #[inline(always)]
    pub fn damping_force(&self, f: &MeshForcing, x: &GearState) -> f64 {
        let d = self.deflection(f, x);
        self.damping(gap_slope(d) > 0.0) * self.deflection_rate(f, x)
    }

    /// Contact state at `(f, x)` ([`gap_slope`]'s convention at the
    /// boundaries).
    pub fn contact(&self, f: &MeshForcing, x: &GearState) -> Contact {
        Contact::of(self.deflection(f, x))
    }

    /// Static mesh force `F_n,static / (k_m b) = F_m / cc`.
    pub fn static_mesh_force(&self) -> f64 {
        self.groups.f_m / self.groups.cc
    }

    /// Static equilibrium at mean stiffness and mean transmission error.
    ///
    /// With no load the mesh sits in the middle of the backlash (`Delta = 0`).
    pub fn static_equilibrium(&self) -> GearState {
        let g = &self.groups;
        let p = self.static_mesh_force();
        let y1 = -g.mu[0] * g.cc * p / self.r2[0];
        let z1 = -g.mu[0] * g.cs * p / self.r2[1];
        let y2 = g.mu[1] * g.cc * p / self.r2[2];
        let z2 = g.mu[1] * g.cs * p / self.r2[3];
        let delta = if p > 0.0 {
            p + 1.0
        } else if p < 0.0 {
            p - 1.0
        } else {
            0.0
        };
        let x = (delta + g.e_0 - g.cs * (z1 - z2)) / g.cc - y1 + y2;
        GearState::from_column_slice(&[x, y1, z1, y2, z2, 0.0, 0.0, 0.0, 0.0, 0.0])
    }

    /// Linearisation in permanent drive-side contact at mean stiffness
    /// (`kappa = 1`, `g' = 1`): the 10x10 matrix of `x' = A x + const`.
    pub fn contact_matrix(&self) -> SMatrix<f64, DIM, DIM> {
        let f = MeshForcing {
            kappa: 1.0,
            e: self.groups.e_0,
            de: 0.0,
        };
        let mut x = self.static_equilibrium();
        // Force the linearisation point into contact even when unloaded.
        x[0] += 2.0 / self.groups.cc;
        self.jacobian(&f, &x)
    }

    /// `(df/dx) v` with the mesh stiffness slope `slope` (`kappa g'`) and
    /// the damping coefficient `damp` acting.
    #[inline(always)]
    fn jvp_slope(&self, slope: f64, damp: f64, v: &GearState) -> GearState {
        let g = &self.groups;
        let dd = g.cc * (v[0] + v[1] - v[3]) + g.cs * (v[2] - v[4]);
        let ddr = g.cc * (v[5] + v[6] - v[8]) + g.cs * (v[7] - v[9]);
        let dp = slope * dd + damp * ddr;
        let (tz, r2) = (&self.two_zeta_r, &self.r2);
        SVector::from([
            v[5],
            v[6],
            v[7],
            v[8],
            v[9],
            -g.cc * dp,
            -tz[0] * v[6] - r2[0] * v[1] - g.mu[0] * g.cc * dp,
            -tz[1] * v[7] - r2[1] * v[2] - g.mu[0] * g.cs * dp,
            -tz[2] * v[8] - r2[2] * v[3] + g.mu[1] * g.cc * dp,
            -tz[3] * v[9] - r2[3] * v[4] + g.mu[1] * g.cs * dp,
        ])
    }

    /// `(df/dx) M` with the slope `slope` and damping `damp`, column by
    /// column.
    fn jmp_slope(
        &self,
        slope: f64,
        damp: f64,
        m: &SMatrix<f64, DIM, DIM>,
    ) -> SMatrix<f64, DIM, DIM> {
        let g = &self.groups;
        let (tz, r2) = (&self.two_zeta_r, &self.r2);
        let mut out = SMatrix::<f64, DIM, DIM>::zeros();
        for c in 0..DIM {
            let v = m.column(c);
            let dd = g.cc * (v[0] + v[1] - v[3]) + g.cs * (v[2] - v[4]);
            let ddr = g.cc * (v[5] + v[6] - v[8]) + g.cs * (v[7] - v[9]);
            let dp = slope * dd + damp * ddr;
            let mut o = out.column_mut(c);
            o[0] = v[5];
            o[1] = v[6];
            o[2] = v[7];
            o[3] = v[8];
            o[4] = v[9];
            o[5] = -g.cc * dp;
            o[6] = -tz[0] * v[6] - r2[0] * v[1] - g.mu[0] * g.cc * dp;
            o[7] = -tz[1] * v[7] - r2[1] * v[2] - g.mu[0] * g.cs * dp;
            o[8] = -tz[2] * v[8] - r2[2] * v[3] + g.mu[1] * g.cc * dp;
            o[9] = -tz[3] * v[9] - r2[3] * v[4] + g.mu[1] * g.cs * dp;
        }
        out
    }

    /// Eigen-analysis of [`GearSystem::contact_matrix`].
    pub fn modes(&self) -> Modes {
        let eig = self.contact_matrix().complex_eigenvalues();
        let mut freqs: Vec<f64> = eig.iter().filter(|l| l.im > 1e-12).map(|l| l.im).collect();
        freqs.sort_by(f64::total_cmp);
        let slowest = eig.iter().map(|l| -l.re).fold(f64::INFINITY, f64::min);
        let largest_re = eig.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
        Modes {
            damped_frequencies: freqs,
            slowest_decay_rate: slowest,
            largest_real_part: largest_re,
        }
    }
}

/// Linear modes in permanent contact (frequencies in units of w_n, i.e. the
/// Omega at which the mesh excitation meets them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Modes {
    /// Damped natural frequencies (imaginary parts, positive), ascending.
    pub damped_frequencies: Vec<f64>,
    /// Smallest decay rate `min(-Re lambda)` per unit tau.
    pub slowest_decay_rate: f64,
    /// Largest real part of the eigenvalues (= LLE of the linear system).
    pub largest_real_part: f64,
}

impl OdeSystem<DIM> for GearSystem {
    type Forcing = MeshForcing;

    fn forcing(&self, tau: f64) -> MeshForcing {
        let g = &self.groups;
        let w = self.omega;
        let mut kappa = 1.0;
        for (n, (a, b)) in g.kappa_cos.iter().zip(&g.kappa_sin).enumerate() {
            let arg = (n + 1) as f64 * w * tau;
            let (s, c) = arg.sin_cos();
            kappa += a * c + b * s;
        }
        let (s, c) = (w * tau + g.phase).sin_cos();
        MeshForcing {
            kappa,
            e: g.e_0 + g.e_a * s,
            de: g.e_a * w * c,
        }
    }

    fn forcing_period(&self) -> Option<f64> {
        Some(self.mesh_period())
    }

    #[inline(always)]
    fn rhs(&self, f: &MeshForcing, x: &GearState) -> GearState {
        self.rhs_with_force(x, self.mesh_force(f, x))
    }

    /// With contact-only damping the field jumps at a switch: every stage of
    /// a step takes the damping of the step start's sides (the smooth
    /// extension of that side's field), the stiffness term is continuous.
    #[inline(always)]
    fn rhs_on(&self, f: &MeshForcing, x: &GearState, sides: u32) -> GearState {
        if self.damps_gap {
            return self.rhs(f, x);
        }
        let p = f.kappa * gap(self.deflection(f, x))
            + self.damping(in_contact(sides)) * self.deflection_rate(f, x);
        self.rhs_with_force(x, p)
    }

    /// The jump of the field across switch `i` with contact-only damping:
    /// `S = I + (f_after - f_before) grad(s)^T / (grad(s) . f_before + ds/dtau)`.
    /// The field changes only by the damping force along `u` (the columns
    /// the mesh force enters), `f_after - f_before = u 2 zeta_m Delta'
    /// (c_a - c_b)` with `c` 1 in contact, and the denominator is `Delta'`
    /// itself, so `S = I + 2 zeta_m (c_a - c_b) u grad(Delta)^T`, regular
    /// even at grazing.
    fn saltation(
        &self,
        i: usize,
        _f: &MeshForcing,
        _x: &GearState,
        from_positive: bool,
    ) -> Option<SMatrix<f64, DIM, DIM>> {
        if self.damps_gap {
            return None;
        }
        // Switch 0 (Delta - 1): positive side drive contact. Switch 1
        // (Delta + 1): positive side the gap.
        let before_contact = (i == 0) == from_positive;
        let dc = if before_contact { -1.0 } else { 1.0 };
        let g = &self.groups;
        let u = SVector::<f64, DIM>::from([
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            -g.cc,
            -g.mu[0] * g.cc,
            -g.mu[0] * g.cs,
            g.mu[1] * g.cc,
            g.mu[1] * g.cs,
        ]);
        let n =
            SVector::<f64, DIM>::from([g.cc, g.cc, g.cs, -g.cc, -g.cs, 0.0, 0.0, 0.0, 0.0, 0.0]);
        Some(SMatrix::<f64, DIM, DIM>::identity() + (self.two_zeta_m * dc) * u * n.transpose())
    }

    fn jacobian(&self, f: &MeshForcing, x: &GearState) -> SMatrix<f64, DIM, DIM> {
        let mut j = SMatrix::<f64, DIM, DIM>::zeros();
        for c in 0..DIM {
            let e = GearState::from_fn(|i, _| if i == c { 1.0 } else { 0.0 });
            j.set_column(c, &self.jvp(f, x, &e));
        }
        j
    }

    #[inline(always)]
    fn jvp(&self, f: &MeshForcing, x: &GearState, v: &GearState) -> GearState {
        let c = gap_slope(self.deflection(f, x));
        self.jvp_slope(f.kappa * c, self.damping(c > 0.0), v)
    }

    /// All ten directions at once: the contact slope is computed once.
    fn jmp(
        &self,
        f: &MeshForcing,
        x: &GearState,
        m: &SMatrix<f64, DIM, DIM>,
    ) -> SMatrix<f64, DIM, DIM> {
        let c = gap_slope(self.deflection(f, x));
        self.jmp_slope(f.kappa * c, self.damping(c > 0.0), m)
    }

    /// The contact slope of the step start's sides, not of the stage's
    /// position: a sub-step ending on a switch has its last stage just past
    /// it, where the other side's stiffness would enter the tangent.
    #[inline(always)]
    fn jvp_on(&self, f: &MeshForcing, _x: &GearState, v: &GearState, sides: u32) -> GearState {
        let c = in_contact(sides);
        self.jvp_slope(if c { f.kappa } else { 0.0 }, self.damping(c), v)
    }

    /// See [`GearSystem::jvp_on`].
    fn jmp_on(
        &self,
        f: &MeshForcing,
        _x: &GearState,
        m: &SMatrix<f64, DIM, DIM>,
        sides: u32,
    ) -> SMatrix<f64, DIM, DIM> {
        let c = in_contact(sides);
        self.jmp_slope(if c { f.kappa } else { 0.0 }, self.damping(c), m)
    }

    fn num_switches(&self) -> usize {
        2
    }

    #[inline(always)]
    fn switch(&self, i: usize, f: &MeshForcing, x: &GearState) -> f64 {
        mesh_switch(self.deflection(f, x), i)
    }

    /// Both switches are `Delta -+ 1`: their rate is `dDelta/dtau`.
    #[inline(always)]
    fn switch_rate(&self, _i: usize, f: &MeshForcing, x: &GearState) -> Option<f64> {
        Some(self.deflection_rate(f, x))
    }

    fn divergence_bound(&self) -> f64 {
        1e6
    }
}

impl super::MeshSystem<DIM> for GearSystem {
    const STATE_NAMES: [&'static str; DIM] = STATE_NAMES;
    fn omega(&self) -> f64 {
        GearSystem::omega(self)
    }
    fn modes(&self) -> Modes {
        GearSystem::modes(self)
    }
    fn static_equilibrium(&self) -> GearState {
        GearSystem::static_equilibrium(self)
    }
    fn meshes(&self) -> Vec<Mesh> {
        vec![Mesh::pair(self.static_mesh_force())]
    }
    #[inline(always)]
    fn observe(&self, _k: usize, f: &MeshForcing, x: &GearState) -> MeshObservation {
        let deflection = self.deflection(f, x);
        MeshObservation {
            deflection,
            rate: self.deflection_rate(f, x),
            contact_force: f.kappa * gap(deflection),
            mesh_force: self.mesh_force(f, x),
        }
    }
}

impl crate::runup::PhaseForced<DIM> for GearSystem {
    /// Stiffness and transmission error at mesh phase `theta`, with
    /// `dE/dtau = E_a omega cos(theta + phi)` at the instantaneous mesh
    /// frequency ratio `omega`.
    fn forcing_at(&self, theta: f64, omega: f64) -> MeshForcing {
        // One sin_cos per call: a run-up's phase grows to 1e5 rad and more,
        // and the argument reduction of three sin_cos calls was a third of
        // its time; the harmonics follow by the angle-sum recurrence and the
        // transmission error's phase by the angle sum (errors of a few ulp,
        // not growing with theta).
        let g = &self.groups;
        let (s1, c1) = theta.sin_cos();
        let (mut sn, mut cn) = (s1, c1);
        let mut kappa = 1.0;
        for (a, b) in g.kappa_cos.iter().zip(&g.kappa_sin) {
            kappa += a * cn + b * sn;
            (sn, cn) = (sn * c1 + cn * s1, cn * c1 - sn * s1);
        }
        let (sp, cp) = self.phase_sin_cos;
        let (s, c) = (s1 * cp + c1 * sp, c1 * cp - s1 * sp);
        MeshForcing {
            kappa,
            e: g.e_0 + g.e_a * s,
            de: g.e_a * omega * c,
        }
    }

    fn frequency(&self) -> f64 {
        self.omega
    }
}

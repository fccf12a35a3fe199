//! # The single-degree-of-freedom spur pair (Kahraman & Singh 1990)
//!
//! Owns the second model: the classic spur pair of Kahraman & Singh, J.
//! Sound Vib. 142(1), 1990, in its dimensionless form
//!
//! `x'' + 2 zeta x' + k(tau) g(x) = F_m + F_e Omega^2 cos(Omega tau)`,
//! `k(tau) = 1 + sum_n kappa_n cos(n Omega tau + phi_n)`,
//!
//! `x` the dynamic transmission error in units of the half backlash `b`,
//! `g` the dead zone with half backlash 1 (`g = x - 1` in drive-side
//! contact, 0 in the gap `|x| <= 1`, `x + 1` in back-side contact), `tau =
//! w_n t`, `' = d/dtau`, the mesh frequency ratio `Omega = w_mesh / w_n`;
//! sections at `tau_k = 2 pi k / Omega`. The state is `[x, x']` (the
//! observable at 0, its rate at N/2, as the core's indicators expect).
//!
//! The field is continuous across both switches `x -+ 1` (the damping acts
//! always), so no saltation is needed; the Jacobian jumps (contact
//! stiffness), and the tangent takes the stiffness of the step start's
//! sides, as for the helical pair.

use super::mesh::{gap, gap_slope, in_contact, mesh_switch, Mesh, MeshObservation};
use super::{Groups, MeshSystem, Modes, Scale};
use crate::ode::{OdeSystem, State};
use nalgebra::SMatrix;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// State dimension.
pub const SPUR_DIM: usize = 2;

/// Spur-model state `[x, x']`.
pub type SpurState = State<SPUR_DIM>;

/// The dimensionless parameters (validated at the study's boundary).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpurParams {
    /// Damping ratio `zeta`, 0 < zeta < 1.
    pub zeta: f64,
    /// Mean load `F_m` > 0 (units of `k_m b`).
    pub f_m: f64,
    /// Excitation amplitude `F_e`; the force is `F_e Omega^2 cos(Omega tau)`.
    pub f_e: f64,
    /// Stiffness harmonics `kappa_n`, n = 1, 2, ...
    pub kappa: Vec<f64>,
    /// Their phases `phi_n`, rad (as many as `kappa`).
    pub kappa_phase: Vec<f64>,
}

impl SpurParams {
    /// The spur pair of groups in the line-of-action form of
    /// [`line_of_action`] (`cc = 1`): `zeta = zeta_m`, `F_m`, `F_e = E_a`,
    /// the stiffness harmonics as amplitudes and phases. The time origin
    /// moves to where the transmission error `E_a sin(Omega tau + phase)`
    /// is `F_e cos(Omega tau)` (the excitation `F_e Omega^2 cos(Omega tau)`
    /// being `-E''`), so the harmonics' phases move with it: `phi_n - n
    /// (phase - pi/2)`. A mean error `e_0` only shifts the teeth's
    /// positions, not the deflection, and drops out.
    pub fn of_groups(g: &Groups) -> SpurParams {
        let shift = g.phase - PI / 2.0;
        let (kappa, kappa_phase) = g
            .kappa_cos
            .iter()
            .zip(&g.kappa_sin)
            .enumerate()
            .map(|(n, (a, b))| {
                let phi = if *a == 0.0 && *b == 0.0 {
                    0.0
                } else {
                    // In (-pi, pi]: the same harmonic, read as written.
                    let p = ((-b).atan2(*a) - (n + 1) as f64 * shift).rem_euclid(2.0 * PI);
                    if p > PI {
                        p - 2.0 * PI
                    } else {
                        p
                    }
                };
                (a.hypot(*b), phi)
            })
            .unzip();
        SpurParams {
            zeta: g.zeta_m,
            f_m: g.f_m,
            f_e: g.e_a,
            kappa,
            kappa_phase,
        }
    }
}

/// The groups of a pair with rigid bearings reduced to its line of action,
/// the spur pair's coordinate: the deflection `delta = cc X - E` of
/// MODEL.md with the bearings at rest obeys
/// `delta'' + cc^2 (2 zeta_m delta' + kappa g(delta)) = cc F_m - E''`;
/// in the time `cc tau` (natural frequency `cc w_n`, equivalent mass
/// `m_e / cc^2`: the inertias on the base radii) it is the spur pair with
/// damping ratio `cc zeta_m`, load `F_m / cc` (the normal force) and the
/// same error amplitude, at `Omega / cc`.
///
/// The damping ratio is kept as given, not multiplied by `cc`: a spur
/// study's `mesh.damping_ratio` is the ratio of the spur model's own mode
/// (`c = 2 zeta sqrt(k_m m_e)` with the base-radius mass, as Kahraman &
/// Singh define it). The result has `cc = 1`, `cs = 0` and no bearing
/// coupling (`mu = 0`), so the helical pair of the same groups is the
/// spur pair (`tests/spur_sdof.rs`).
pub fn line_of_action(g: &Groups) -> Groups {
    let c = g.cc;
    Groups {
        cc: 1.0,
        cs: 0.0,
        mu: [0.0; 2],
        r: [1.0; 4],
        zeta_b: [0.1; 4],
        zeta_m: g.zeta_m,
        mesh_damping: g.mesh_damping,
        f_m: g.f_m / c,
        e_0: g.e_0,
        e_a: g.e_a,
        phase: g.phase,
        kappa_cos: g.kappa_cos.clone(),
        kappa_sin: g.kappa_sin.clone(),
        scale: g.scale.as_ref().map(|s| Scale {
            natural_frequency_rad_s: s.natural_frequency_rad_s * c,
            equivalent_mass_kg: s.equivalent_mass_kg / (c * c),
            ..s.clone()
        }),
    }
}

/// Time-dependent part of the right-hand side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpurForcing {
    /// Mesh stiffness `k(tau)`.
    pub k: f64,
    /// External force `F_m + F_e Omega^2 cos(Omega tau)`.
    pub force: f64,
}

/// The spur pair at one Omega, ready to integrate.
#[derive(Debug, Clone)]
pub struct SpurSystem {
    p: SpurParams,
    omega: f64,
    two_zeta: f64,
}

impl SpurSystem {
    /// The model of `p` at mesh frequency ratio `omega`.
    pub fn new(p: &SpurParams, omega: f64) -> Self {
        Self {
            p: p.clone(),
            omega,
            two_zeta: 2.0 * p.zeta,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &SpurParams {
        &self.p
    }

    fn field(&self, f: &SpurForcing, x: &SpurState, stiffness: f64) -> SpurState {
        SpurState::new(x[1], f.force - self.two_zeta * x[1] - stiffness)
    }

    fn tangent(&self, slope: f64, v: &SpurState) -> SpurState {
        SpurState::new(v[1], -slope * v[0] - self.two_zeta * v[1])
    }
}

impl OdeSystem<SPUR_DIM> for SpurSystem {
    type Forcing = SpurForcing;

    fn forcing(&self, tau: f64) -> SpurForcing {
        let w = self.omega;
        let mut k = 1.0;
        for (n, (a, phi)) in self.p.kappa.iter().zip(&self.p.kappa_phase).enumerate() {
            k += a * ((n + 1) as f64 * w * tau + phi).cos();
        }
        SpurForcing {
            k,
            force: self.p.f_m + self.p.f_e * w * w * (w * tau).cos(),
        }
    }

    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * PI / self.omega)
    }

    #[inline(always)]
    fn rhs(&self, f: &SpurForcing, x: &SpurState) -> SpurState {
        self.field(f, x, f.k * gap(x[0]))
    }

    fn jacobian(&self, f: &SpurForcing, x: &SpurState) -> SMatrix<f64, SPUR_DIM, SPUR_DIM> {
        SMatrix::<f64, SPUR_DIM, SPUR_DIM>::new(0.0, 1.0, -f.k * gap_slope(x[0]), -self.two_zeta)
    }

    #[inline(always)]
    fn jvp(&self, f: &SpurForcing, x: &SpurState, v: &SpurState) -> SpurState {
        self.tangent(f.k * gap_slope(x[0]), v)
    }

    #[inline(always)]
    fn jvp_on(&self, f: &SpurForcing, _x: &SpurState, v: &SpurState, sides: u32) -> SpurState {
        self.tangent(if in_contact(sides) { f.k } else { 0.0 }, v)
    }

    fn jmp_on(
        &self,
        f: &SpurForcing,
        x: &SpurState,
        m: &SMatrix<f64, SPUR_DIM, SPUR_DIM>,
        sides: u32,
    ) -> SMatrix<f64, SPUR_DIM, SPUR_DIM> {
        let mut out = *m;
        for c in 0..SPUR_DIM {
            let col: SpurState = m.column(c).into_owned();
            out.set_column(c, &self.jvp_on(f, x, &col, sides));
        }
        out
    }

    fn num_switches(&self) -> usize {
        2
    }

    #[inline(always)]
    fn switch(&self, i: usize, _f: &SpurForcing, x: &SpurState) -> f64 {
        mesh_switch(x[0], i)
    }

    #[inline(always)]
    fn switch_rate(&self, _i: usize, _f: &SpurForcing, x: &SpurState) -> Option<f64> {
        Some(x[1])
    }

    fn divergence_bound(&self) -> f64 {
        1e6
    }
}

/// The spur pair driven through a speed profile: the stiffness and the
/// excitation at mesh phase `theta`. The excitation is `-E''` of the error
/// `E = F_e cos(theta)` (at a constant speed `F_e Omega^2 cos(theta)`,
/// Kahraman & Singh's forcing); a changing speed adds `F_e Omega'
/// sin(theta)`, kept exactly ([`crate::runup::PhaseForced::forcing_at_rate`]): its share
/// `Omega' / Omega^2` is about 1e-3 for a 0.1 s ramp to Omega 1 at w_n =
/// 1e4 rad/s, more at low speed.
impl crate::runup::PhaseForced<SPUR_DIM> for SpurSystem {
    fn forcing_at(&self, theta: f64, omega: f64) -> SpurForcing {
        self.forcing_at_rate(theta, omega, 0.0)
    }

    fn forcing_at_rate(&self, theta: f64, omega: f64, rate: f64) -> SpurForcing {
        let (s1, c1) = theta.sin_cos();
        let (mut sn, mut cn) = (s1, c1);
        let mut k = 1.0;
        for (a, phi) in self.p.kappa.iter().zip(&self.p.kappa_phase) {
            // cos(n theta + phi) by the angle sums (one sin_cos per call).
            let (sp, cp) = phi.sin_cos();
            k += a * (cn * cp - sn * sp);
            (sn, cn) = (sn * c1 + cn * s1, cn * c1 - sn * s1);
        }
        SpurForcing {
            k,
            force: self.p.f_m + self.p.f_e * (omega * omega * c1 + rate * s1),
        }
    }

    fn frequency(&self) -> f64 {
        self.omega
    }
}

impl MeshSystem<SPUR_DIM> for SpurSystem {
    const STATE_NAMES: [&'static str; SPUR_DIM] = ["x", "dx"];
    fn omega(&self) -> f64 {
        self.omega
    }

    /// Linear modes in permanent contact at mean stiffness: `lambda = -zeta
    /// +- i sqrt(1 - zeta^2)`.
    fn modes(&self) -> Modes {
        let z = self.p.zeta;
        Modes {
            damped_frequencies: vec![(1.0 - z * z).max(0.0).sqrt()],
            slowest_decay_rate: z,
            largest_real_part: -z,
        }
    }

    /// `x = 1 + F_m` at mean stiffness (drive-side contact).
    fn static_equilibrium(&self) -> SpurState {
        SpurState::new(1.0 + self.p.f_m, 0.0)
    }

    fn meshes(&self) -> Vec<Mesh> {
        vec![Mesh::pair(self.p.f_m)]
    }

    #[inline(always)]
    fn observe(&self, _k: usize, f: &SpurForcing, x: &SpurState) -> MeshObservation {
        let contact_force = f.k * gap(x[0]);
        MeshObservation {
            deflection: x[0],
            rate: x[1],
            contact_force,
            mesh_force: contact_force + self.two_zeta * x[1],
        }
    }
}

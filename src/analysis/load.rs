//! The mesh load over a recorded motion: the impact regime, the load
//! statistics (dynamic factor, RMS forces, contact loss, impacts, grazing
//! margin) gathered step by step, and the contact and damping forces.

use crate::integrate::{hermite, hermite_critical};
use crate::model::{Contact, MeshSystem};
use crate::ode::State;
use crate::trajectory::StepView;
use serde::{Deserialize, Serialize};

/// Impact regime of the mesh over the recorded motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ImpactRegime {
    /// Permanent drive-side contact.
    NoImpact,
    /// Contact loss, but never back-side contact.
    SingleSided,
    /// Back-side contact occurs.
    DoubleSided,
}

/// A word that is not an impact regime (`no-impact`, `single-sided`,
/// `double-sided`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{text}` is not an impact regime (no-impact, single-sided, double-sided)")]
pub struct ParseRegimeError {
    /// The text given.
    pub text: String,
}

impl std::str::FromStr for ImpactRegime {
    type Err = ParseRegimeError;
    fn from_str(s: &str) -> Result<Self, ParseRegimeError> {
        match s {
            "no-impact" => Ok(ImpactRegime::NoImpact),
            "single-sided" => Ok(ImpactRegime::SingleSided),
            "double-sided" => Ok(ImpactRegime::DoubleSided),
            other => Err(ParseRegimeError { text: other.into() }),
        }
    }
}

impl std::fmt::Display for ImpactRegime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ImpactRegime::NoImpact => "no-impact",
            ImpactRegime::SingleSided => "single-sided",
            ImpactRegime::DoubleSided => "double-sided",
        })
    }
}

/// Mesh-load statistics over the recorded motion (forces per `k_m b`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadStats {
    /// `max(contact force) / F_n,static`.
    pub dynamic_factor: f64,
    /// Largest total mesh force (contact + damping).
    pub max_force: f64,
    /// RMS of the total mesh force.
    pub rms_force: f64,
    /// Largest tooth contact force `kappa g(Delta)` (zero in the gap).
    pub max_contact_force: f64,
    /// RMS of the contact force.
    pub rms_contact_force: f64,
    /// Largest magnitude of the damping force `2 zeta_m Delta'`.
    pub max_damping_force: f64,
    /// Largest magnitude of the damping force with the teeth apart (the
    /// gap), over the static force: how much the seed's always-acting mesh
    /// damping does in free flight (0 with `mesh.damping = "contact"`).
    #[serde(default)]
    pub gap_damping_share: f64,
    /// Static mesh force `F_m / cc`.
    pub static_force: f64,
    /// Fraction of time in contact loss (`|Delta| <= 1`).
    pub contact_loss_fraction: f64,
    /// Fraction of time in back-side contact (`Delta < -1`).
    pub backside_contact_fraction: f64,
    /// Entries into drive-side contact from the gap, per mesh period.
    pub drive_impacts_per_period: f64,
    /// Entries into back-side contact from the gap, per mesh period.
    pub back_impacts_per_period: f64,
    /// Impact regime.
    pub impact_regime: ImpactRegime,
    /// RMS of the dynamic transmission error's fluctuation about its mean,
    /// in units of b: `X = R1 theta1 - R2 theta2`, what encoders on the two
    /// shafts measure (the signal of the spectrum and the run-up's Campbell
    /// diagram too). What calibration compares with a measured RMS DTE;
    /// not written to result files (None when read back from one).
    #[serde(skip)]
    pub rms_dte: Option<f64>,
    /// Amplitudes of X's mesh orders 1-3 (the sine amplitudes at 1, 2 and
    /// 3 times the mesh frequency over the record's whole mesh periods), in
    /// units of b. Not written to result files (None when read back).
    #[serde(skip)]
    pub mesh_orders: Option<[f64; MESH_ORDERS]>,
    /// Smallest `|Delta| - 1` of a motion without impact: the distance to
    /// grazing (None when the mesh opens).
    pub grazing_margin: Option<f64>,
}

/// Mesh orders whose amplitudes the load statistics carry.
pub const MESH_ORDERS: usize = 3;

/// Load statistics gathered step by step over a record.
#[derive(Default)]
pub(super) struct LoadAccumulator {
    max_total: f64,
    total2_dt: f64,
    max_contact: f64,
    contact2_dt: f64,
    max_damping: f64,
    max_gap_damping: f64,
    time: f64,
    gap_time: f64,
    back_time: f64,
    drive_impacts: u64,
    back_impacts: u64,
    min_margin: f64,
    last: Option<Contact>,
    /// Time integrals of X and of X^2, X taken about the first value (no
    /// cancellation when its mean is large).
    x_ref: Option<f64>,
    x_dt: f64,
    x2_dt: f64,
    /// Trapezoidal time integrals of `X e^{-i n Omega tau}`, n = 1..=3
    /// (real, imaginary).
    orders_dt: [(f64, f64); MESH_ORDERS],
    /// `e^{i n Omega tau}`, n = 1..=3, at the end of the last step and that
    /// time: the next step starts there, so each step evaluates one
    /// `sin_cos` (the harmonics by complex powers), not six. At the long
    /// run's phases (10^4 rad) the argument reduction was a fifth of a
    /// chaotic point's time.
    phasors_end: Option<(f64, [(f64, f64); MESH_ORDERS])>,
}

/// `(cos n x, sin n x)`, n = 1..=MESH_ORDERS, from one `sin_cos`.
fn phasors(x: f64) -> [(f64, f64); MESH_ORDERS] {
    let (s, c) = x.sin_cos();
    let mut out = [(c, s); MESH_ORDERS];
    for n in 1..MESH_ORDERS {
        let (cp, sp) = out[n - 1];
        out[n] = (cp * c - sp * s, sp * c + cp * s);
    }
    out
}

impl LoadAccumulator {
    pub(super) fn new() -> Self {
        Self {
            min_margin: f64::INFINITY,
            ..Default::default()
        }
    }

    /// Adds one committed step.
    pub(super) fn step<S: MeshSystem<N>, const N: usize>(
        &mut self,
        sys: &S,
        st: &StepView<'_, S, N>,
    ) {
        // A step starts where the previous one ended: its start contact is
        // the previous end contact, computed once.
        let c0 = self
            .last
            .unwrap_or_else(|| sys.contact(st.f_start, st.x_start));
        let c1 = sys.contact(st.f_end, st.x_end);
        let h = st.h;
        self.time += h;
        match c0 {
            Contact::Gap => self.gap_time += h,
            Contact::Back => self.back_time += h,
            Contact::Drive => {}
        }
        let pc = sys.contact_force(st.f_end, st.x_end);
        let pd = sys.mesh_force(st.f_end, st.x_end) - pc;
        let p = pc + pd;
        self.max_total = self.max_total.max(p);
        self.total2_dt += p * p * h;
        self.max_contact = self.max_contact.max(pc);
        self.contact2_dt += pc * pc * h;
        self.max_damping = self.max_damping.max(pd.abs());
        if c1 == Contact::Gap {
            self.max_gap_damping = self.max_gap_damping.max(pd.abs());
        }
        if self.last == Some(Contact::Gap) {
            match c1 {
                Contact::Drive => self.drive_impacts += 1,
                Contact::Back => self.back_impacts += 1,
                Contact::Gap => {}
            }
        }
        self.last = Some(c1);
        // Distance to grazing: |Delta| - 1 at the step end and at interior
        // minima of the cubic Hermite model of Delta over the step.
        let (da, db) = (
            sys.deflection(st.f_start, st.x_start),
            sys.deflection(st.f_end, st.x_end),
        );
        let (ra, rb) = (
            h * sys.deflection_rate(st.f_start, st.x_start),
            h * sys.deflection_rate(st.f_end, st.x_end),
        );
        let mut m = db.abs() - 1.0;
        for t in hermite_critical(da, ra, db, rb) {
            if t.is_finite() {
                m = m.min(hermite(da, ra, db, rb, t).abs() - 1.0);
            }
        }
        self.min_margin = self.min_margin.min(m);
        let (xa, xb) = (st.x_start[0], st.x_end[0]);
        let x0 = *self.x_ref.get_or_insert(xb);
        self.x_dt += (xb - x0) * h;
        self.x2_dt += (xb - x0) * (xb - x0) * h;
        let w = sys.omega();
        let start = match self.phasors_end {
            // The step starts where the last one ended: the integrator's
            // grid time and `t + h` differ by rounding only (a phase error
            // of 1e-12 rad at most, far below the trapezoid rule's).
            Some((t, p)) if (t - st.t_start).abs() <= 1e-13 * t.abs().max(1.0) => p,
            _ => phasors(w * st.t_start),
        };
        let t_end = st.t_start + h;
        let end = phasors(w * t_end);
        self.phasors_end = Some((t_end, end));
        for ((acc, (ca, sa)), (cb, sb)) in self.orders_dt.iter_mut().zip(start).zip(end) {
            acc.0 += 0.5 * h * (xa * ca + xb * cb);
            acc.1 -= 0.5 * h * (xa * sa + xb * sb);
        }
    }

    /// The statistics of the steps added, over `periods` mesh periods.
    pub(super) fn finish(&self, static_force: f64, periods: usize) -> LoadStats {
        let frac = |x: f64| if self.time > 0.0 { x / self.time } else { 0.0 };
        let (cl, bs) = (frac(self.gap_time), frac(self.back_time));
        let impact_regime = if bs > 0.0 {
            ImpactRegime::DoubleSided
        } else if cl > 0.0 {
            ImpactRegime::SingleSided
        } else {
            ImpactRegime::NoImpact
        };
        let per = |n: u64| n as f64 / periods.max(1) as f64;
        LoadStats {
            dynamic_factor: self.max_contact / static_force,
            max_force: self.max_total,
            rms_force: frac(self.total2_dt).sqrt(),
            max_contact_force: self.max_contact,
            rms_contact_force: frac(self.contact2_dt).sqrt(),
            max_damping_force: self.max_damping,
            gap_damping_share: self.max_gap_damping / static_force,
            static_force,
            contact_loss_fraction: cl,
            backside_contact_fraction: bs,
            drive_impacts_per_period: per(self.drive_impacts),
            back_impacts_per_period: per(self.back_impacts),
            impact_regime,
            rms_dte: (self.time > 0.0)
                .then(|| (frac(self.x2_dt) - frac(self.x_dt).powi(2)).max(0.0).sqrt()),
            mesh_orders: (self.time > 0.0).then(|| {
                self.orders_dt
                    .map(|(re, im)| 2.0 * re.hypot(im) / self.time)
            }),
            grazing_margin: (impact_regime == ImpactRegime::NoImpact
                && self.min_margin.is_finite())
            .then_some(self.min_margin),
        }
    }
}

/// Contact force `kappa g(Delta)` and damping force `2 zeta_m Delta'`
/// (dimensionless).
pub fn forces<S: MeshSystem<N>, const N: usize>(
    sys: &S,
    f: &S::Forcing,
    x: &State<N>,
) -> (f64, f64) {
    let contact = sys.contact_force(f, x);
    (contact, sys.mesh_force(f, x) - contact)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harmonic_phasors_by_powers_match_direct_sin_cos_at_long_run_phases() {
        for x in [0.0, 0.3, -2.0, 1.0e3, 9.1e3, 5.0e4] {
            let p = phasors(x);
            for (n, (c, s)) in p.iter().enumerate() {
                let (sd, cd) = ((n + 1) as f64 * x).sin_cos();
                // The argument (n + 1) x itself is rounded: compare within
                // the error of that rounding.
                let tol = 8.0 * f64::EPSILON * (1.0 + (n + 1) as f64 * x.abs());
                assert!(
                    (c - cd).abs() <= tol && (s - sd).abs() <= tol,
                    "{x} {n}: {c} {cd} {s} {sd}"
                );
            }
        }
    }
}

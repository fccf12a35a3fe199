//! The mesh load over a recorded motion: the impact regime, the load
//! statistics (dynamic factor, RMS forces, contact loss, impacts, grazing
//! margin) gathered step by step, and the contact and damping forces.

use crate::integrate::{hermite, hermite_critical};
use crate::model::{Contact, Mesh, MeshObservation, MeshSystem};
use crate::trajectory::StepView;
use serde::{Deserialize, Serialize};

/// Impact regime of the mesh over the recorded motion.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ImpactRegime {
    /// Permanent drive-side contact.
    #[default]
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

/// One mesh's load statistics over a record, with the mesh's name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshLoad {
    /// The mesh's name ([`crate::model::Mesh::name`]).
    pub name: String,
    /// Its statistics, in its own units.
    pub load: LoadStats,
}

/// The load over a record: every mesh's, and the governing mesh's (the
/// largest dynamic factor; the first on a tie) with the signal's
/// statistics (RMS and mesh orders of X) — the pair's load.
pub(super) struct Loads {
    pub(super) governing: LoadStats,
    pub(super) meshes: Vec<MeshLoad>,
    pub(super) governing_mesh: usize,
}

/// Load statistics gathered step by step over a record: one
/// [`MeshAccumulator`] per declared mesh and the signal's.
pub(super) struct LoadAccumulator {
    meshes: Vec<MeshAccumulator>,
    signal: SignalAccumulator,
}

/// One mesh's running statistics.
struct MeshAccumulator {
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
}

/// The signal X's running integrals.
#[derive(Default)]
struct SignalAccumulator {
    time: f64,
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
pub fn phasors(x: f64) -> [(f64, f64); MESH_ORDERS] {
    let (s, c) = x.sin_cos();
    let mut out = [(c, s); MESH_ORDERS];
    for n in 1..MESH_ORDERS {
        let (cp, sp) = out[n - 1];
        out[n] = (cp * c - sp * s, sp * c + cp * s);
    }
    out
}

impl LoadAccumulator {
    /// An accumulator for the meshes of `sys`.
    pub(super) fn new<S: MeshSystem<N>, const N: usize>(sys: &S) -> Self {
        Self {
            meshes: sys
                .meshes()
                .iter()
                .map(|_| MeshAccumulator::new())
                .collect(),
            signal: SignalAccumulator::default(),
        }
    }

    /// Adds one committed step.
    pub(super) fn step<S: MeshSystem<N>, const N: usize>(
        &mut self,
        sys: &S,
        st: &StepView<'_, S, N>,
    ) {
        for (k, m) in self.meshes.iter_mut().enumerate() {
            m.step(
                &sys.observe(k, st.f_start, st.x_start),
                &sys.observe(k, st.f_end, st.x_end),
                st.h,
            );
        }
        self.signal.step(sys.omega(), st);
    }

    /// The statistics of the steps added, over `periods` mesh periods, for
    /// the meshes `meshes` (the system's declaration).
    pub(super) fn finish(&self, meshes: &[Mesh], periods: usize) -> Loads {
        let all: Vec<MeshLoad> = self
            .meshes
            .iter()
            .zip(meshes)
            .map(|(acc, m)| MeshLoad {
                name: m.name.clone(),
                load: acc.finish(m.static_force, periods),
            })
            .collect();
        let governing_mesh = (1..all.len()).fold(0, |g, k| {
            if all[k].load.dynamic_factor > all[g].load.dynamic_factor {
                k
            } else {
                g
            }
        });
        let mut governing = all[governing_mesh].load.clone();
        let s = &self.signal;
        if s.time > 0.0 {
            let frac = |x: f64| x / s.time;
            governing.rms_dte = Some((frac(s.x2_dt) - frac(s.x_dt).powi(2)).max(0.0).sqrt());
            governing.mesh_orders = Some(s.orders_dt.map(|(re, im)| 2.0 * re.hypot(im) / s.time));
        }
        Loads {
            governing,
            meshes: all,
            governing_mesh,
        }
    }
}

impl MeshAccumulator {
    fn new() -> Self {
        Self {
            max_total: 0.0,
            total2_dt: 0.0,
            max_contact: 0.0,
            contact2_dt: 0.0,
            max_damping: 0.0,
            max_gap_damping: 0.0,
            time: 0.0,
            gap_time: 0.0,
            back_time: 0.0,
            drive_impacts: 0,
            back_impacts: 0,
            min_margin: f64::INFINITY,
            last: None,
        }
    }

    /// Adds a step of length `h` from the observation `a` to `b`.
    #[inline(always)]
    fn step(&mut self, a: &MeshObservation, b: &MeshObservation, h: f64) {
        // A step starts where the previous one ended: its start contact is
        // the previous end contact, computed once.
        let c0 = self.last.unwrap_or_else(|| a.contact());
        let c1 = b.contact();
        self.time += h;
        match c0 {
            Contact::Gap => self.gap_time += h,
            Contact::Back => self.back_time += h,
            Contact::Drive => {}
        }
        let pc = b.contact_force;
        let pd = b.mesh_force - pc;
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
        let (da, db) = (a.deflection, b.deflection);
        let (ra, rb) = (h * a.rate, h * b.rate);
        let mut m = db.abs() - 1.0;
        for t in hermite_critical(da, ra, db, rb) {
            if t.is_finite() {
                m = m.min(hermite(da, ra, db, rb, t).abs() - 1.0);
            }
        }
        self.min_margin = self.min_margin.min(m);
    }

    /// The statistics over `periods` mesh periods, forces over
    /// `static_force`.
    fn finish(&self, static_force: f64, periods: usize) -> LoadStats {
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
            rms_dte: None,
            mesh_orders: None,
            grazing_margin: (impact_regime == ImpactRegime::NoImpact
                && self.min_margin.is_finite())
            .then_some(self.min_margin),
        }
    }
}

impl SignalAccumulator {
    /// Adds a step of `X` (state 0) at mesh frequency ratio `w`.
    #[inline(always)]
    fn step<S: MeshSystem<N>, const N: usize>(&mut self, w: f64, st: &StepView<'_, S, N>) {
        let h = st.h;
        self.time += h;
        let (xa, xb) = (st.x_start[0], st.x_end[0]);
        let x0 = *self.x_ref.get_or_insert(xb);
        self.x_dt += (xb - x0) * h;
        self.x2_dt += (xb - x0) * (xb - x0) * h;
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
}

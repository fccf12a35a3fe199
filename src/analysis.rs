//! # Single operating-point analysis of the gear pair
//!
//! Owns what one operating point (one Omega) of the gear model yields: the
//! integration grid and transient chosen for it, the verdict on the motion
//! (periodic orbit with its Floquet multipliers, or the long-run record with
//! its Lyapunov exponent and chaos / torus indicators), the dynamic load and
//! the spectrum.
//!
//! ## Grid rule
//! Steps per mesh period `M = max(min_steps_per_period,
//! ceil(T w_max steps_per_mode / 2 pi))`, rounded up to a multiple of the
//! time-history samples per period `S = max(min_samples_per_period,
//! ceil(16 T w_max / 2 pi))`; `T = 2 pi / Omega` is the mesh period in tau and
//! `w_max` the highest natural frequency in contact. So a low-Omega point
//! (long mesh period) gets proportionally more steps and samples, and a
//! high-Omega point keeps at least `min_steps_per_period`.
//!
//! ## Transient rule (long run)
//! The slowest linear decay rate `sigma` (eigenvalues of the contact
//! linearisation; the lightly damped bearing modes) sets the transient:
//! `n_tr = clamp(ceil(ln(1 / settle_factor) / (sigma T)), transient_periods_min,
//! transient_periods_max)` mesh periods, i.e. long enough in tau for the
//! slowest mode to decay by `settle_factor`, whatever Omega is. A fixed count
//! is obtained with `transient_periods_min = transient_periods_max`.
//!
//! ## The verdict (`solver.method = "shooting"`, the default)
//! 1. Settle: `min(settle_periods, n_tr)` mesh periods from the start state.
//! 2. Shooting ([`crate::shooting`]): Newton on `P^n(x) - x = 0` from the
//!    settled state, for n = 1 and for the periods the settled Poincaré
//!    points nearly repeat with (at most two more candidates), and 2n after
//!    an unstable period-n candidate with a real multiplier below -1 (past a
//!    period doubling the doubled orbit may attract; once, not down a
//!    cascade). An orbit found
//!    is reduced to its least period and its Floquet multipliers computed.
//!    It is the verdict `period-n` when every multiplier is inside the unit
//!    circle **and** the trajectory from the settled state is attracted by
//!    it: followed for at most `record_periods` more periods it comes within
//!    the Poincaré tolerance of the orbit, or within 1e-3 while shrinking at
//!    the rate the multipliers predict (the linear regime). Its LLE is the Floquet
//!    exponent `ln |mu|_max / (n T)` (`lle_method = "floquet"`), exact rather
//!    than a finite Benettin average. Unstable orbits found are reported as
//!    such; they are not the attractor.
//! 3. Otherwise the long run continues from the settled state: another
//!    `settle_periods` of transient (periodic motion is already decided, so
//!    the record only has to reach a non-periodic attractor; a record that
//!    does not settle is extended), then `record_periods` with the Benettin LLE, the 0–1
//!    test of X at the sections, the closed-curve test and (with a time
//!    history) the broadband fraction, decided by [`crate::classify::decide`].
//!    Poincaré points that repeat with period n are confirmed by shooting
//!    from the end of the record; an unresolved record with a negative LLE
//!    is shot from its end for the periods it nearly repeats with (a slow
//!    approach to a long-period orbit). An unresolved verdict is extended: the
//!    record so far becomes transient and the record doubles, up to
//!    `record_periods_max` (and `transient_periods_max`).
//!
//! `solver.method = "long-run"` skips shooting (steps 1, 2 and the
//! confirmation): the earlier method, kept for comparison.
//!
//! ## Forces
//! The normal mesh force `P = kappa g(Delta) + 2 zeta_m Delta'` (MODEL.md):
//! its elastic part is the tooth contact force (zero in the gap), its
//! damping part acts in the gap too. The dynamic factor is the largest
//! contact force over the static force `F_m / cc`; the total is reported
//! separately.

use crate::classify::{
    closed_curve, decide, poincare_period, zero_one, ClassifySettings, Decision, Indicators,
    MotionClass,
};
use crate::integrate::{hermite, hermite_critical};
use crate::lyapunov::LleEstimate;
use crate::model::{gap, Contact, GearState, GearSystem, Groups, MeshForcing, Modes};
use crate::shooting::{shoot, Floquet, ShootingSettings, StrobeMap};
use crate::spectrum::{power_spectrum, Peak, Spectrum};
use crate::trajectory::{run, DynamicsError, RunConfig, StepView};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How a point's motion is decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Periodic orbits by shooting with Floquet multipliers, else the long
    /// run (module docs).
    Shooting,
    /// Transient and record with the Benettin LLE only.
    LongRun,
}

/// Integration settings of an operating point (validated by the study).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverSettings {
    /// Least RK4 steps per mesh period.
    pub min_steps_per_period: usize,
    /// Least RK4 steps per period of the fastest natural mode.
    pub steps_per_mode: usize,
    /// Least transient mesh periods.
    pub transient_periods_min: usize,
    /// Most transient mesh periods.
    pub transient_periods_max: usize,
    /// Decay factor of the slowest mode the transient waits for.
    pub settle_factor: f64,
    /// Recorded mesh periods.
    pub record_periods: usize,
    /// Least time-history samples per mesh period.
    pub min_samples_per_period: usize,
    /// Compute the LLE (tangent integration).
    pub lyapunov: bool,
    /// Verdict method.
    #[serde(default = "defaults::method")]
    pub method: Method,
    /// Shooting residual tolerance `max |P^n(x) - x|` (units of b).
    #[serde(default = "defaults::shooting_tolerance")]
    pub shooting_tolerance: f64,
    /// Most Newton iterations per shooting attempt.
    #[serde(default = "defaults::shooting_iterations")]
    pub shooting_iterations: usize,
    /// Mesh periods integrated before the first shooting attempt.
    #[serde(default = "defaults::settle_periods")]
    pub settle_periods: usize,
    /// Most recorded mesh periods when an unresolved verdict is extended
    /// (at least `record_periods`).
    #[serde(default = "defaults::record_periods_max")]
    pub record_periods_max: usize,
}

mod defaults {
    use super::Method;
    pub fn method() -> Method {
        Method::Shooting
    }
    pub fn shooting_tolerance() -> f64 {
        1e-10
    }
    pub fn shooting_iterations() -> usize {
        16
    }
    pub fn settle_periods() -> usize {
        24
    }
    pub fn record_periods_max() -> usize {
        800
    }
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            min_steps_per_period: 256,
            steps_per_mode: 64,
            transient_periods_min: 10,
            transient_periods_max: 20_000,
            settle_factor: 1e-6,
            record_periods: 200,
            min_samples_per_period: 32,
            lyapunov: true,
            method: defaults::method(),
            shooting_tolerance: defaults::shooting_tolerance(),
            shooting_iterations: defaults::shooting_iterations(),
            settle_periods: defaults::settle_periods(),
            record_periods_max: defaults::record_periods_max(),
        }
    }
}

/// The grid and transient chosen for one point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PointPlan {
    /// Mesh period in tau.
    pub mesh_period: f64,
    /// RK4 steps per mesh period.
    pub steps_per_period: usize,
    /// Time-history samples per mesh period.
    pub samples_per_period: usize,
    /// Transient mesh periods.
    pub transient_periods: usize,
    /// Recorded mesh periods.
    pub record_periods: usize,
}

/// Plans the grid and transient of a point (module docs give the rules).
pub fn plan(modes: &Modes, omega: f64, s: &SolverSettings) -> PointPlan {
    let t = 2.0 * PI / omega;
    let w_max = modes.damped_frequencies.last().copied().unwrap_or(1.0);
    let cycles = t * w_max / (2.0 * PI);
    let samples = s
        .min_samples_per_period
        .max((16.0 * cycles).ceil() as usize);
    let steps = s
        .min_steps_per_period
        .max((cycles * s.steps_per_mode as f64).ceil() as usize);
    let steps = samples * steps.div_ceil(samples);
    let sigma = modes.slowest_decay_rate.max(1e-12);
    let need = ((1.0 / s.settle_factor).ln() / (sigma * t)).ceil();
    let transient = if need.is_finite() {
        (need.min(1e9) as usize).clamp(s.transient_periods_min, s.transient_periods_max)
    } else {
        s.transient_periods_max
    };
    PointPlan {
        mesh_period: t,
        steps_per_period: steps,
        samples_per_period: samples,
        transient_periods: transient,
        record_periods: s.record_periods,
    }
}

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

impl std::str::FromStr for ImpactRegime {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "no-impact" => Ok(ImpactRegime::NoImpact),
            "single-sided" => Ok(ImpactRegime::SingleSided),
            "double-sided" => Ok(ImpactRegime::DoubleSided),
            other => Err(format!(
                "`{other}` is not an impact regime (no-impact, single-sided, double-sided)"
            )),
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
    /// Smallest `|Delta| - 1` of a motion without impact: the distance to
    /// grazing (None when the mesh opens).
    pub grazing_margin: Option<f64>,
}

#[derive(Default)]
struct LoadAccumulator {
    max_total: f64,
    total2_dt: f64,
    max_contact: f64,
    contact2_dt: f64,
    max_damping: f64,
    time: f64,
    gap_time: f64,
    back_time: f64,
    drive_impacts: u64,
    back_impacts: u64,
    min_margin: f64,
    last: Option<Contact>,
}

impl LoadAccumulator {
    fn new() -> Self {
        Self {
            min_margin: f64::INFINITY,
            ..Default::default()
        }
    }

    /// Adds one committed step.
    fn step(&mut self, sys: &GearSystem, st: &StepView<'_, GearSystem, 10>) {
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
        let (pc, pd) = forces(sys, st.f_end, st.x_end);
        let p = pc + pd;
        self.max_total = self.max_total.max(p);
        self.total2_dt += p * p * h;
        self.max_contact = self.max_contact.max(pc);
        self.contact2_dt += pc * pc * h;
        self.max_damping = self.max_damping.max(pd.abs());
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
    }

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
            static_force,
            contact_loss_fraction: cl,
            backside_contact_fraction: bs,
            drive_impacts_per_period: per(self.drive_impacts),
            back_impacts_per_period: per(self.back_impacts),
            impact_regime,
            grazing_margin: (impact_regime == ImpactRegime::NoImpact
                && self.min_margin.is_finite())
            .then_some(self.min_margin),
        }
    }
}

/// Contact force `kappa g(Delta)` and damping force `2 zeta_m Delta'`
/// (dimensionless).
pub fn forces(sys: &GearSystem, f: &MeshForcing, x: &GearState) -> (f64, f64) {
    let contact = f.kappa * gap(sys.deflection(f, x));
    (contact, sys.mesh_force(f, x) - contact)
}

/// How the LLE of a point was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LleMethod {
    /// The Floquet exponent of a stable periodic orbit (exact).
    Floquet,
    /// Benettin's average over the record.
    Benettin,
    /// Not computed.
    None,
}

/// A periodic orbit found by shooting, as reported.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrbitReport {
    /// Least period n (mesh periods).
    pub period: usize,
    /// Floquet multipliers and exponent.
    pub floquet: Floquet,
    /// Final Newton residual `max |P^n(x) - x|`.
    pub residual: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Whether the orbit is stable and the trajectory contracts onto it.
    pub attracting: bool,
}

/// The evidence behind a verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evidence {
    /// The verdict and the tests that fired.
    pub decision: Decision,
    /// Indicators of the long-run record (None when shooting decided).
    pub indicators: Option<Indicators>,
    /// Every orbit shooting found (the attractor, and unstable ones).
    pub orbits: Vec<OrbitReport>,
    /// Shooting attempts that failed: `(period, why)`.
    pub failed_shooting: Vec<(usize, String)>,
    /// Times an unresolved record was extended.
    pub extensions: usize,
}

/// Where a point's integration starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialState {
    /// The static equilibrium at mean stiffness.
    Equilibrium,
    /// The equilibrium with this added to X' (dimensionless): a kick of the
    /// order of 1 opens the mesh, so the start can land on another attractor
    /// where several coexist.
    Kicked(f64),
    /// A given state (dimensionless, for this point's scales).
    State(GearState),
}

impl InitialState {
    /// The start state for `sys`.
    pub fn state(&self, sys: &GearSystem) -> GearState {
        match self {
            InitialState::Equilibrium => sys.static_equilibrium(),
            InitialState::Kicked(k) => {
                let mut x = sys.static_equilibrium();
                x[5] += k;
                x
            }
            InitialState::State(x) => *x,
        }
    }

    /// `Equilibrium` for a zero kick, else `Kicked`.
    pub fn kicked(kick: f64) -> Self {
        if kick == 0.0 {
            InitialState::Equilibrium
        } else {
            InitialState::Kicked(kick)
        }
    }
}

/// Everything computed for one operating point.
#[derive(Debug, Clone)]
pub struct PointResult {
    /// Mesh frequency ratio Omega.
    pub omega: f64,
    /// Pinion speed, rpm (when the model has physical scales).
    pub rpm: Option<f64>,
    /// Grid and transient used (the transient and record actually run).
    pub plan: PointPlan,
    /// Linear modes in contact.
    pub modes: Modes,
    /// LLE (when computed): the Floquet exponent of a periodic verdict.
    pub lle: Option<LleEstimate>,
    /// How the LLE was obtained.
    pub lle_method: LleMethod,
    /// Motion class.
    pub class: MotionClass,
    /// The periodic orbit of a periodic verdict (from shooting).
    pub orbit: Option<OrbitReport>,
    /// What the verdict rests on.
    pub evidence: Evidence,
    /// Poincaré points (one per mesh period; the orbit's n points for a
    /// periodic verdict by shooting).
    pub poincare: Vec<GearState>,
    /// Tau of the first Poincaré point.
    pub poincare_tau0: f64,
    /// Time history `(tau, state)`, uniformly sampled.
    pub samples: Vec<(f64, GearState)>,
    /// Mesh load.
    pub load: LoadStats,
    /// Power spectrum of the dynamic transmission error X, in mesh orders.
    pub spectrum: Spectrum,
    /// Strongest spectral lines.
    pub peaks: Vec<Peak>,
    /// Fraction of spectral power outside the strongest lines.
    pub broadband_fraction: f64,
    /// State at the end (a section time; a continuation start for the next point).
    pub final_state: GearState,
    /// Committed RK4 steps.
    pub steps: u64,
    /// Located backlash switches.
    pub switches: u64,
}

/// Analyses the gear pair of `groups` at `omega`, from `x0` (default: the
/// static equilibrium at mean stiffness), with time history and spectrum.
pub fn analyse_point(
    groups: &Groups,
    omega: f64,
    x0: Option<GearState>,
    solver: &SolverSettings,
    classify_settings: &ClassifySettings,
) -> Result<PointResult, DynamicsError> {
    analyse_point_with(groups, omega, x0, solver, classify_settings, true)
}

/// As [`analyse_point`]; with `history = false` no time history is stored
/// and no spectrum computed (sweeps keep neither, and at low Omega the
/// history is megabytes per point).
pub fn analyse_point_with(
    groups: &Groups,
    omega: f64,
    x0: Option<GearState>,
    solver: &SolverSettings,
    classify_settings: &ClassifySettings,
    history: bool,
) -> Result<PointResult, DynamicsError> {
    let init = x0.map_or(InitialState::Equilibrium, InitialState::State);
    analyse(groups, omega, &init, solver, classify_settings, history)
}

/// Running totals of a point's integration.
struct Totals {
    steps: u64,
    switches: u64,
    transient: usize,
}

/// The record of a motion: Poincaré points, samples, load, LLE.
struct Record {
    poincare: Vec<GearState>,
    poincare_tau0: f64,
    samples: Vec<(f64, GearState)>,
    load: LoadStats,
    lle: Option<LleEstimate>,
    final_state: GearState,
}

/// What a record run integrates.
struct RecordSpec {
    transient: usize,
    periods: usize,
    samples: bool,
    lyapunov: bool,
}

/// Runs `transient` + `periods` mesh periods from `x0` and gathers the record.
fn record(
    sys: &GearSystem,
    x0: GearState,
    plan: &PointPlan,
    spec: RecordSpec,
    totals: &mut Totals,
) -> Result<Record, DynamicsError> {
    let RecordSpec {
        transient,
        periods,
        samples,
        lyapunov,
    } = spec;
    let cfg = RunConfig {
        t0: 0.0,
        segment: plan.mesh_period,
        steps_per_segment: plan.steps_per_period,
        transient_segments: transient,
        record_segments: periods,
        samples_per_segment: if samples { plan.samples_per_period } else { 0 },
        lyapunov,
    };
    let mut acc = LoadAccumulator::new();
    let out = run(sys, x0, &cfg, |st| acc.step(sys, st))?;
    totals.steps += out.steps;
    totals.switches += out.switches;
    totals.transient += transient;
    Ok(Record {
        poincare: out.poincare,
        poincare_tau0: out.poincare_t0,
        samples: out.samples,
        load: acc.finish(sys.static_mesh_force(), periods),
        lle: out.lle,
        final_state: out.final_state,
    })
}

/// Least period of an orbit's points (a divisor of n with which they repeat).
fn least_period(points: &[GearState], tol: f64) -> usize {
    let n = points.len();
    let scale = 1.0 + points.iter().map(|p| p.amax()).fold(0.0, f64::max);
    (1..n)
        .filter(|d| n % d == 0)
        .find(|&d| (0..n).all(|k| (points[(k + d) % n] - points[k]).amax() <= tol * scale))
        .unwrap_or(n)
}

/// Distance of `x` to the nearest of `points`.
fn distance(x: &GearState, points: &[GearState]) -> f64 {
    points
        .iter()
        .map(|p| (x - p).amax())
        .fold(f64::INFINITY, f64::min)
}

/// Periods to try shooting with, from settled Poincaré points: 1, then the
/// (at most two) smallest periods with which the points nearly repeat
/// (return distance below 5 % of their spread).
fn candidates(points: &[GearState], max_period: usize) -> Vec<usize> {
    let mut out = vec![1];
    let m = points.len();
    if m < 4 {
        return out;
    }
    let mean = points.iter().fold(GearState::zeros(), |a, p| a + p) / m as f64;
    let spread = points.iter().map(|p| (p - mean).amax()).fold(0.0, f64::max);
    for n in 2..=max_period.min(m / 2) {
        let d = (0..m - n)
            .map(|k| (points[k + n] - points[k]).amax())
            .fold(0.0, f64::max);
        if d <= 0.05 * spread && !out.iter().any(|p| n % p == 0 && *p > 1) {
            out.push(n);
            if out.len() >= 3 {
                break;
            }
        }
    }
    out
}

/// Shoots for a period-`n` orbit from `x`; on success the report (least
/// period, multipliers) and the orbit's points.
fn shoot_orbit(
    strobe: &mut StrobeMap<'_, GearSystem, 10>,
    x: &GearState,
    n: usize,
    settings: &ShootingSettings,
    tol: f64,
    mesh_period: f64,
) -> Result<(OrbitReport, Vec<GearState>), String> {
    let o = shoot(strobe, x, n, settings).map_err(|e| e.to_string())?;
    let least = least_period(&o.points, tol);
    let (points, monodromy) = if least < n {
        let p = o.points[..least].to_vec();
        let (_, m) = strobe
            .map_with_jacobian(&p[0], least)
            .map_err(|e| e.to_string())?;
        (p, m)
    } else {
        (o.points, o.monodromy)
    };
    let floquet = Floquet::of(&monodromy, least as f64 * mesh_period);
    Ok((
        OrbitReport {
            period: least,
            floquet,
            residual: o.residual,
            iterations: o.iterations,
            attracting: false,
        },
        points,
    ))
}

/// Whether the trajectory from `x` is attracted by the stable `orbit`:
/// followed in chunks of 8 periods (at most `budget` periods), it must come
/// within the Poincaré tolerance of the orbit, or within 1e-3 of it while
/// shrinking at least as fast as half the rate the largest multiplier
/// predicts (the linear regime, where a stable orbit's attraction is
/// certain). It fails when the distance makes no new minimum for three
/// chunks, or the budget runs out.
fn attracted(
    strobe: &mut StrobeMap<'_, GearSystem, 10>,
    x: &GearState,
    orbit: &[GearState],
    max_modulus: f64,
    tol: f64,
    budget: usize,
) -> Result<bool, DynamicsError> {
    let scale = 1.0 + orbit.iter().map(|p| p.amax()).fold(0.0, f64::max);
    let chunk = 8;
    // Per chunk of periods the distance shrinks by |mu|max^(chunk / n).
    let predicted = max_modulus.powf(chunk as f64 / orbit.len() as f64);
    let mut d = distance(x, orbit);
    let mut best = d;
    let mut stale = 0;
    let mut x = *x;
    let mut used = 0;
    loop {
        if d <= tol * scale {
            return Ok(true);
        }
        if used >= budget || stale >= 3 {
            return Ok(false);
        }
        x = strobe.map(&x, chunk)?;
        used += chunk;
        let dn = distance(&x, orbit);
        if dn <= 1e-3 * scale && dn <= (0.5 + 0.5 * predicted) * d {
            return Ok(true);
        }
        if dn < best {
            best = dn;
            stale = 0;
        } else {
            stale += 1;
        }
        d = dn;
    }
}

/// Analyses one operating point from `init` (module docs); with
/// `history = false` no time history is stored and no spectrum computed.
pub fn analyse(
    groups: &Groups,
    omega: f64,
    init: &InitialState,
    solver: &SolverSettings,
    classify_settings: &ClassifySettings,
    history: bool,
) -> Result<PointResult, DynamicsError> {
    let sys = GearSystem::new(groups, omega);
    let modes = sys.modes();
    let mut plan = plan(&modes, omega, solver);
    let x0 = init.state(&sys);
    let cs = classify_settings;
    let t = plan.mesh_period;
    let shooting = ShootingSettings {
        tolerance: solver.shooting_tolerance,
        max_iterations: solver.shooting_iterations,
    };
    let mut totals = Totals {
        steps: 0,
        switches: 0,
        transient: 0,
    };
    let mut strobe = StrobeMap::new(&sys, 0.0, t, plan.steps_per_period)?;
    let mut orbits: Vec<OrbitReport> = vec![];
    let mut failed: Vec<(usize, String)> = vec![];
    let use_shooting = solver.method == Method::Shooting;

    // 1-2: settle, then shoot.
    let mut start = x0;
    let mut transient_left = plan.transient_periods;
    if use_shooting {
        let settle = solver.settle_periods.min(plan.transient_periods).max(1);
        let keep = settle.min(2 * cs.max_period);
        let mut pts = Vec::with_capacity(keep);
        let mut x = x0;
        for k in 0..settle {
            x = strobe.map(&x, 1)?;
            if k + keep >= settle {
                pts.push(x);
            }
        }
        transient_left = plan.transient_periods.saturating_sub(settle);
        totals.transient += settle;
        start = x;
        let mut queue = candidates(&pts, cs.max_period);
        let first = queue.len();
        let mut tried = 0;
        while tried < queue.len() {
            let n = queue[tried];
            tried += 1;
            match shoot_orbit(&mut strobe, &x, n, &shooting, cs.poincare_tolerance, t) {
                Ok((mut rep, points)) => {
                    // A multiple of a period already tried finds the same orbit.
                    if orbits.iter().any(|o| o.period == rep.period) {
                        continue;
                    }
                    if rep.floquet.is_stable()
                        && attracted(
                            &mut strobe,
                            &x,
                            &points,
                            rep.floquet.max_modulus,
                            cs.poincare_tolerance,
                            solver.record_periods,
                        )?
                    {
                        rep.attracting = true;
                        orbits.push(rep.clone());
                        let result = periodic_verdict(
                            &sys,
                            groups,
                            omega,
                            plan,
                            modes,
                            rep,
                            points,
                            orbits,
                            failed,
                            0,
                            history,
                            &mut strobe,
                            totals,
                        )?;
                        return Ok(result);
                    }
                    // Past a period doubling (a multiplier through -1) the
                    // attractor may be the doubled orbit: try it too.
                    let doubled = 2 * rep.period;
                    let through_minus_one = rep
                        .floquet
                        .multipliers
                        .iter()
                        .any(|m| m[1].abs() <= 1e-9 * m[0].abs() && m[0] < -1.0);
                    if through_minus_one
                        && tried <= first
                        && doubled <= cs.max_period
                        && !queue.contains(&doubled)
                    {
                        queue.push(doubled);
                    }
                    orbits.push(rep);
                }
                Err(e) => failed.push((n, e)),
            }
        }
    }

    // 3: the long run, extended while unresolved.
    let record_max = solver.record_periods_max.max(solver.record_periods);
    let mut periods = solver.record_periods;
    // After shooting, periodic motion is decided; the long run needs only
    // to reach a non-periodic attractor, so it keeps a short transient and
    // relies on extension when its record does not settle.
    let mut transient = if use_shooting {
        transient_left.min(solver.settle_periods)
    } else {
        transient_left
    };
    let mut extensions = 0;
    loop {
        let rec = record(
            &sys,
            start,
            &plan,
            RecordSpec {
                transient,
                periods,
                samples: history,
                lyapunov: solver.lyapunov,
            },
            &mut totals,
        )?;
        let (lle, conv) = rec
            .lle
            .as_ref()
            .map_or((f64::NAN, 0.0), |l| (l.per_time, l.convergence));
        // The 0-1 test of X and of X' at the sections; the larger K counts
        // (any generic observable tends to K = 0 for regular motion, and a
        // short record of weak chaos shows in either first).
        let k_of = |i: usize| zero_one(&rec.poincare.iter().map(|p| p[i]).collect::<Vec<_>>());
        let k = match (k_of(0), k_of(5)) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        let spectrum = history.then(|| spectrum_of(&rec, &plan));
        let ind = Indicators {
            lle,
            lle_convergence: conv,
            repeat_period: poincare_period(&rec.poincare, cs.max_period, cs.poincare_tolerance),
            zero_one: k,
            broadband: spectrum.as_ref().map(|s| s.2),
            curve: closed_curve(&rec.poincare),
        };
        let mut decision = decide(&ind, cs);
        if let (true, MotionClass::Periodic(n)) = (use_shooting, decision.class) {
            // Confirm by shooting from the end of the record.
            match shoot_orbit(
                &mut strobe,
                &rec.final_state,
                n,
                &shooting,
                cs.poincare_tolerance,
                t,
            ) {
                Ok((mut rep, points)) if rep.floquet.is_stable() => {
                    rep.attracting = true;
                    orbits.push(rep.clone());
                    totals.transient += periods;
                    return periodic_verdict(
                        &sys,
                        groups,
                        omega,
                        plan,
                        modes,
                        rep,
                        points,
                        orbits,
                        failed,
                        extensions,
                        history,
                        &mut strobe,
                        totals,
                    );
                }
                Ok((rep, _)) => {
                    decision = Decision {
                        class: MotionClass::Unresolved,
                        fired: decision.fired,
                        reason: Some(format!(
                            "the Poincaré points repeat with period {n}, but the orbit shooting finds there is unstable (|mu|max = {:.6})",
                            rep.floquet.max_modulus
                        )),
                    };
                    orbits.push(rep);
                }
                Err(e) => {
                    decision = Decision {
                        class: MotionClass::Unresolved,
                        fired: decision.fired,
                        reason: Some(format!(
                            "the Poincaré points repeat with period {n}, but shooting did not confirm an orbit: {e}"
                        )),
                    };
                    failed.push((n, e));
                }
            }
        }
        if use_shooting
            && decision.class == MotionClass::Unresolved
            && ind.repeat_period.is_none()
            && lle <= cs.lle_tolerance
        {
            // A slow approach to a periodic orbit (a long period, or a
            // transient that has not died out): shoot for the periods the
            // record nearly repeats with.
            let tail = &rec.poincare[rec.poincare.len().saturating_sub(2 * cs.max_period)..];
            for n in candidates(tail, cs.max_period).into_iter().skip(1) {
                if orbits.iter().any(|o| o.period == n) {
                    continue;
                }
                match shoot_orbit(
                    &mut strobe,
                    &rec.final_state,
                    n,
                    &shooting,
                    cs.poincare_tolerance,
                    t,
                ) {
                    Ok((mut rep, points)) => {
                        if rep.floquet.is_stable()
                            && attracted(
                                &mut strobe,
                                &rec.final_state,
                                &points,
                                rep.floquet.max_modulus,
                                cs.poincare_tolerance,
                                solver.record_periods,
                            )?
                        {
                            rep.attracting = true;
                            orbits.push(rep.clone());
                            totals.transient += periods;
                            return periodic_verdict(
                                &sys,
                                groups,
                                omega,
                                plan,
                                modes,
                                rep,
                                points,
                                orbits,
                                failed,
                                extensions,
                                history,
                                &mut strobe,
                                totals,
                            );
                        }
                        orbits.push(rep);
                    }
                    Err(e) => failed.push((n, e)),
                }
            }
        }
        let room = periods * 2 <= record_max
            && totals.transient + periods
                <= solver.transient_periods_max.max(plan.transient_periods);
        if decision.class == MotionClass::Unresolved && room && solver.lyapunov {
            // The record so far becomes transient; the record doubles.
            start = rec.final_state;
            transient = 0;
            totals.transient += periods;
            periods *= 2;
            extensions += 1;
            continue;
        }
        plan.transient_periods = totals.transient;
        plan.record_periods = periods;
        let (spectrum, peaks, broadband_fraction) = spectrum.unwrap_or_else(|| {
            (
                Spectrum {
                    frequency: vec![],
                    power: vec![],
                },
                vec![],
                0.0,
            )
        });
        return Ok(PointResult {
            omega,
            rpm: groups.scale.as_ref().map(|s| s.rpm(omega)),
            plan,
            modes,
            lle_method: if rec.lle.is_some() {
                LleMethod::Benettin
            } else {
                LleMethod::None
            },
            lle: rec.lle,
            class: decision.class,
            orbit: None,
            evidence: Evidence {
                decision,
                indicators: Some(ind),
                orbits,
                failed_shooting: failed,
                extensions,
            },
            poincare: rec.poincare,
            poincare_tau0: rec.poincare_tau0,
            samples: rec.samples,
            load: rec.load,
            spectrum,
            peaks,
            broadband_fraction,
            final_state: rec.final_state,
            steps: totals.steps + strobe.steps(),
            switches: totals.switches,
        });
    }
}

/// Spectrum, peaks and broadband fraction of X in a record's time history.
fn spectrum_of(rec: &Record, plan: &PointPlan) -> (Spectrum, Vec<Peak>, f64) {
    // The first sample is the record start; without it the record spans whole
    // mesh periods and the mesh harmonics fall on FFT bins.
    let x: Vec<f64> = rec.samples.iter().skip(1).map(|(_, x)| x[0]).collect();
    let dt = plan.mesh_period / plan.samples_per_period as f64;
    let spectrum = power_spectrum(&x, dt, plan.mesh_period);
    let peaks = spectrum.peaks(12, 1e-8);
    let broadband = spectrum.broadband_fraction(16);
    (spectrum, peaks, broadband)
}

/// The result of a periodic verdict: load over the orbit (exact), its
/// Poincaré points, and with `history` a record started on the orbit.
#[allow(clippy::too_many_arguments)]
fn periodic_verdict(
    sys: &GearSystem,
    groups: &Groups,
    omega: f64,
    mut plan: PointPlan,
    modes: Modes,
    rep: OrbitReport,
    points: Vec<GearState>,
    orbits: Vec<OrbitReport>,
    failed: Vec<(usize, String)>,
    extensions: usize,
    history: bool,
    strobe: &mut StrobeMap<'_, GearSystem, 10>,
    mut totals: Totals,
) -> Result<PointResult, DynamicsError> {
    let n = rep.period;
    let t = plan.mesh_period;
    // With a history the record runs on the orbit for record_periods (the
    // spectrum needs it); else one pass of the orbit gives the load exactly.
    let periods = if history {
        plan.record_periods.max(n)
    } else {
        n
    };
    let transient = totals.transient;
    let rec = record(
        sys,
        points[0],
        &plan,
        RecordSpec {
            transient: 0,
            periods,
            samples: history,
            lyapunov: false,
        },
        &mut totals,
    )?;
    plan.transient_periods = transient;
    plan.record_periods = periods;
    let (spectrum, peaks, broadband_fraction) = if history {
        spectrum_of(&rec, &plan)
    } else {
        (
            Spectrum {
                frequency: vec![],
                power: vec![],
            },
            vec![],
            0.0,
        )
    };
    let exponent = rep.floquet.exponent;
    let lle = LleEstimate {
        per_time: exponent,
        per_segment: exponent * t,
        convergence: 0.0,
        averaging_time: n as f64 * t,
        running: vec![],
    };
    let decision = Decision {
        class: MotionClass::Periodic(n),
        fired: vec![
            format!(
                "shooting converged (period {n}, residual {:.1e}, {} Newton iterations)",
                rep.residual, rep.iterations
            ),
            format!(
                "all Floquet multipliers inside the unit circle (|mu|max = {:.6})",
                rep.floquet.max_modulus
            ),
            "trajectory contracts onto the orbit".into(),
        ],
        reason: None,
    };
    Ok(PointResult {
        omega,
        rpm: groups.scale.as_ref().map(|s| s.rpm(omega)),
        plan,
        modes,
        lle: Some(lle),
        lle_method: LleMethod::Floquet,
        class: MotionClass::Periodic(n),
        orbit: Some(rep),
        evidence: Evidence {
            decision,
            indicators: None,
            orbits,
            failed_shooting: failed,
            extensions,
        },
        poincare: if history {
            rec.poincare
        } else {
            points.clone()
        },
        poincare_tau0: if history { rec.poincare_tau0 } else { 0.0 },
        samples: rec.samples,
        load: rec.load,
        spectrum,
        peaks,
        broadband_fraction,
        final_state: points[0],
        steps: totals.steps + strobe.steps(),
        switches: totals.switches,
    })
}

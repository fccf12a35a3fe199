//! # Single operating-point analysis of the gear pair
//!
//! Owns what one operating point (one Omega) of the gear model yields: the
//! integration grid and transient length chosen for it, the Poincaré points,
//! the LLE, the motion class, the dynamic load and the spectrum.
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
//! ## Transient rule
//! The slowest linear decay rate `sigma` (eigenvalues of the contact
//! linearisation; the lightly damped bearing modes) sets the transient:
//! `n_tr = clamp(ceil(ln(1 / settle_factor) / (sigma T)), transient_periods_min,
//! transient_periods_max)` mesh periods, i.e. long enough in tau for the
//! slowest mode to decay by `settle_factor`, whatever Omega is. A fixed count
//! is obtained with `transient_periods_min = transient_periods_max`.

use crate::classify::{classify, ClassifySettings, MotionClass};
use crate::lyapunov::LleEstimate;
use crate::model::{Contact, GearState, GearSystem, Groups, Modes};
use crate::spectrum::{power_spectrum, Peak, Spectrum};
use crate::trajectory::{run, DynamicsError, RunConfig};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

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

/// Mesh-load statistics over the recorded motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadStats {
    /// `max(F_n) / F_n,static`.
    pub dynamic_factor: f64,
    /// Largest dimensionless mesh force `max(F_n) / (k_m b)`.
    pub max_force: f64,
    /// RMS of the dimensionless mesh force.
    pub rms_force: f64,
    /// Static dimensionless mesh force `F_m / cc`.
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
}

#[derive(Default)]
struct LoadAccumulator {
    max_p: f64,
    p2_dt: f64,
    time: f64,
    gap_time: f64,
    back_time: f64,
    drive_impacts: u64,
    back_impacts: u64,
    last: Option<Contact>,
}

impl LoadAccumulator {
    fn add(&mut self, contact: Contact, h: f64, p_end: f64, contact_end: Contact) {
        self.time += h;
        match contact {
            Contact::Gap => self.gap_time += h,
            Contact::Back => self.back_time += h,
            Contact::Drive => {}
        }
        self.max_p = self.max_p.max(p_end);
        self.p2_dt += p_end * p_end * h;
        if self.last == Some(Contact::Gap) {
            match contact_end {
                Contact::Drive => self.drive_impacts += 1,
                Contact::Back => self.back_impacts += 1,
                Contact::Gap => {}
            }
        }
        self.last = Some(contact_end);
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
            dynamic_factor: self.max_p / static_force,
            max_force: self.max_p,
            rms_force: frac(self.p2_dt).sqrt(),
            static_force,
            contact_loss_fraction: cl,
            backside_contact_fraction: bs,
            drive_impacts_per_period: per(self.drive_impacts),
            back_impacts_per_period: per(self.back_impacts),
            impact_regime,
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
    /// Grid and transient used.
    pub plan: PointPlan,
    /// Linear modes in contact.
    pub modes: Modes,
    /// LLE (when computed).
    pub lle: Option<LleEstimate>,
    /// Motion class.
    pub class: MotionClass,
    /// Recorded Poincaré points (one per mesh period).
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
    /// State at the end of the run (a continuation start for the next point).
    pub final_state: GearState,
    /// Committed RK4 steps.
    pub steps: u64,
    /// Located backlash switches.
    pub switches: u64,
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

/// Analyses one operating point from `init`; with `history = false` no time
/// history is stored and no spectrum computed.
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
    let plan = plan(&modes, omega, solver);
    let x0 = init.state(&sys);
    let cfg = RunConfig {
        t0: 0.0,
        segment: plan.mesh_period,
        steps_per_segment: plan.steps_per_period,
        transient_segments: plan.transient_periods,
        record_segments: plan.record_periods,
        samples_per_segment: if history { plan.samples_per_period } else { 0 },
        lyapunov: solver.lyapunov,
    };
    let mut acc = LoadAccumulator::default();
    let out = run(&sys, x0, &cfg, |st| {
        // A step starts where the previous one ended: its start contact is
        // the previous end contact, computed once.
        let c0 = acc
            .last
            .unwrap_or_else(|| sys.contact(st.f_start, st.x_start));
        let c1 = sys.contact(st.f_end, st.x_end);
        acc.add(c0, st.h, sys.mesh_force(st.f_end, st.x_end), c1);
    })?;
    let load = acc.finish(sys.static_mesh_force(), plan.record_periods);
    // The first sample is the record start; without it the record spans whole
    // mesh periods and the mesh harmonics fall on FFT bins.
    let x_signal: Vec<f64> = out.samples.iter().skip(1).map(|(_, x)| x[0]).collect();
    let dt = plan.mesh_period / plan.samples_per_period as f64;
    let spectrum = power_spectrum(&x_signal, dt, plan.mesh_period);
    let peaks = spectrum.peaks(12, 1e-8);
    let broadband_fraction = spectrum.broadband_fraction(16);
    let (lle_val, lle_conv) = out
        .lle
        .as_ref()
        .map_or((f64::NAN, 0.0), |l| (l.per_time, l.convergence));
    let class = if solver.lyapunov {
        classify(&out.poincare, lle_val, lle_conv, classify_settings)
    } else {
        MotionClass::Unresolved
    };
    Ok(PointResult {
        omega,
        rpm: groups.scale.as_ref().map(|s| s.rpm(omega)),
        plan,
        modes,
        lle: out.lle,
        class,
        poincare: out.poincare,
        poincare_tau0: out.poincare_t0,
        samples: out.samples,
        load,
        spectrum,
        peaks,
        broadband_fraction,
        final_state: out.final_state,
        steps: out.steps,
        switches: out.switches,
    })
}

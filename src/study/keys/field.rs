//! Which field of a [`Case`] each key sets ([`Field`]), and how a knob sets
//! a value on a case's inputs and reads it back (through the derived
//! quantities and alternative units).

use super::{Knob, KnobError};
use crate::analysis::InitialState;
use crate::study::case::{Backlash, Case, Load, Pair, Phase, Speed};

/// Which field of a [`Case`] a key sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Field {
    TeethPinion,
    TeethGear,
    MeshRadius(usize),
    NormalModule,
    PressureAngle,
    HelixAngle,
    FaceWidth,
    Density,
    Mass(usize),
    Inertia(usize),
    MeshStiffness,
    HalfBacklashMm,
    TotalBacklashUm,
    MeshDamping,
    TeMean,
    TeAmplitude,
    TePhaseDeg,
    TePhaseRad,
    BearingStiffnessAll,
    BearingDampingAll,
    /// `[gear][direction]`.
    BearingStiffness(usize, usize),
    /// `[gear][direction]`.
    BearingDamping(usize, usize),
    PinionTorque,
    TangentialForce,
    Omega,
    PinionSpeedRpm,
    KickDx,
    DimCc,
    DimCs,
    DimPressureAngle,
    DimHelixAngle,
    DimMu(usize),
    DimR(usize),
    DimZetaBearingAll,
    DimZetaBearing(usize),
    DimZetaM,
    DimFm,
    DimE0,
    DimEa,
    DimPhase,
    /// Sets only the physical units of a dimensionless study: not a knob.
    DimUnits,
    /// A key of the `[gear]` drawing: validated, not a knob (the drawing is
    /// derived once).
    GearDrawing,
    /// A key of the `[rating]` section: validated, not a knob (it rates the
    /// motion's loads and does not change them).
    Rating,
    MinStepsPerPeriod,
    StepsPerMode,
    TransientMin,
    TransientMax,
    SettleFactor,
    RecordPeriods,
    MinSamplesPerPeriod,
    MaxPeriod,
    PoincareTolerance,
    LleTolerance,
    ZeroOneThreshold,
    BroadbandThreshold,
    CurveOrderFraction,
    ShootingTolerance,
    ShootingIterations,
    SettlePeriods,
    RecordPeriodsMax,
}

fn field(knob: &Knob) -> Field {
    match knob {
        Knob::Omega => Field::Omega,
        Knob::Rpm => Field::PinionSpeedRpm,
        Knob::Key(d) => d.field,
    }
}

pub(super) fn set(c: &mut Case, knob: &Knob, v: f64) -> Result<(), KnobError> {
    let f = field(knob);
    match f {
        Field::Omega => c.speed = Speed::Omega(v),
        Field::PinionSpeedRpm => {
            if c.rpm_per_omega().is_none() {
                return Err(KnobError::SpeedWithoutScales);
            }
            c.speed = Speed::Rpm(v)
        }
        Field::KickDx => c.initial = InitialState::kicked(v),
        Field::MinStepsPerPeriod => c.solver.min_steps_per_period = v as usize,
        Field::StepsPerMode => c.solver.steps_per_mode = v as usize,
        Field::TransientMin => c.solver.transient_periods_min = v as usize,
        Field::TransientMax => c.solver.transient_periods_max = v as usize,
        Field::SettleFactor => c.solver.settle_factor = v,
        Field::RecordPeriods => c.solver.record_periods = v as usize,
        Field::MinSamplesPerPeriod => c.solver.min_samples_per_period = v as usize,
        Field::MaxPeriod => c.classify.max_period = v as usize,
        Field::PoincareTolerance => c.classify.poincare_tolerance = v,
        Field::LleTolerance => c.classify.lle_tolerance = v,
        Field::ZeroOneThreshold => c.classify.zero_one_threshold = v,
        Field::BroadbandThreshold => c.classify.broadband_threshold = v,
        Field::CurveOrderFraction => c.classify.curve_order_fraction = v,
        Field::ShootingTolerance => c.solver.shooting_tolerance = v,
        Field::ShootingIterations => c.solver.shooting_iterations = v as usize,
        Field::SettlePeriods => c.solver.settle_periods = v as usize,
        Field::RecordPeriodsMax => c.solver.record_periods_max = v as usize,
        _ => match &mut c.pair {
            Pair::Physical(p) => match f {
                Field::TeethPinion => p.teeth[0] = v as u32,
                Field::TeethGear => p.teeth[1] = v as u32,
                Field::MeshRadius(i) => p.mesh_radius_m[i] = v * 1e-3,
                Field::NormalModule => p.normal_module_m = v * 1e-3,
                Field::PressureAngle => p.pressure_angle_rad = v.to_radians(),
                Field::HelixAngle => p.helix_angle_rad = v.to_radians(),
                Field::FaceWidth => p.face_width_m = v * 1e-3,
                Field::Density => p.density_kg_m3 = v,
                Field::Mass(i) => p.mass_kg[i] = Some(v),
                Field::Inertia(i) => p.inertia_kg_m2[i] = Some(v),
                Field::MeshStiffness => p.mesh_stiffness_n_m = v,
                Field::HalfBacklashMm => p.backlash = Backlash::HalfMm(v),
                Field::TotalBacklashUm => p.backlash = Backlash::TotalUm(v),
                Field::MeshDamping => p.mesh_damping_ratio = v,
                Field::TeMean => p.te_mean_m = v * 1e-6,
                Field::TeAmplitude => p.te_amplitude_m = v * 1e-6,
                Field::TePhaseDeg => p.te_phase = Phase::Deg(v),
                Field::TePhaseRad => p.te_phase = Phase::Rad(v),
                Field::BearingStiffnessAll => p.bearing_stiffness_all = v,
                Field::BearingDampingAll => p.bearing_damping_all = v,
                Field::BearingStiffness(i, j) => p.bearing_stiffness_each[i][j] = Some(v),
                Field::BearingDamping(i, j) => p.bearing_damping_each[i][j] = Some(v),
                Field::PinionTorque => p.load = Load::TorqueNm(v),
                Field::TangentialForce => p.load = Load::ForceN(v),
                _ => {
                    return Err(KnobError::NotApplicable {
                        key: knob.name().into(),
                        physical_study: true,
                    })
                }
            },
            Pair::Dimensionless(d) => match f {
                Field::DimCc => d.cc = v,
                Field::DimCs => d.cs = v,
                Field::DimPressureAngle | Field::DimHelixAngle => {
                    let Some((a, b)) = d.angles_deg else {
                        return Err(KnobError::AnglesNotGiven {
                            key: knob.name().into(),
                        });
                    };
                    d.angles_deg = Some(if f == Field::DimPressureAngle {
                        (v, b)
                    } else {
                        (a, v)
                    });
                }
                Field::DimMu(i) => d.mu[i] = v,
                Field::DimR(i) => d.r[i] = v,
                Field::DimZetaBearingAll => d.zeta_bearing_all = v,
                Field::DimZetaBearing(i) => d.zeta_bearing_each[i] = Some(v),
                Field::DimZetaM => d.zeta_m = v,
                Field::DimFm => d.f_m = v,
                Field::DimE0 => d.e_0 = v,
                Field::DimEa => d.e_a = v,
                Field::DimPhase => d.phase = v,
                _ => {
                    return Err(KnobError::NotApplicable {
                        key: knob.name().into(),
                        physical_study: false,
                    })
                }
            },
        },
    }
    Ok(())
}

pub(super) fn get(c: &Case, knob: &Knob) -> Option<f64> {
    let per = c.rpm_per_omega();
    let f = field(knob);
    Some(match f {
        Field::Omega => c.omega,
        Field::PinionSpeedRpm => match c.speed {
            Speed::Rpm(r) => r,
            Speed::Omega(w) => w * per?,
        },
        Field::KickDx => match c.initial {
            InitialState::Kicked(k) => k,
            _ => 0.0,
        },
        Field::MinStepsPerPeriod => c.solver.min_steps_per_period as f64,
        Field::StepsPerMode => c.solver.steps_per_mode as f64,
        Field::TransientMin => c.solver.transient_periods_min as f64,
        Field::TransientMax => c.solver.transient_periods_max as f64,
        Field::SettleFactor => c.solver.settle_factor,
        Field::RecordPeriods => c.solver.record_periods as f64,
        Field::MinSamplesPerPeriod => c.solver.min_samples_per_period as f64,
        Field::MaxPeriod => c.classify.max_period as f64,
        Field::PoincareTolerance => c.classify.poincare_tolerance,
        Field::LleTolerance => c.classify.lle_tolerance,
        Field::ZeroOneThreshold => c.classify.zero_one_threshold,
        Field::BroadbandThreshold => c.classify.broadband_threshold,
        Field::CurveOrderFraction => c.classify.curve_order_fraction,
        Field::ShootingTolerance => c.solver.shooting_tolerance,
        Field::ShootingIterations => c.solver.shooting_iterations as f64,
        Field::SettlePeriods => c.solver.settle_periods as f64,
        Field::RecordPeriodsMax => c.solver.record_periods_max as f64,
        _ => match &c.pair {
            Pair::Physical(p) => {
                let ph = c.physical.as_ref()?;
                match f {
                    Field::TeethPinion => p.teeth[0] as f64,
                    Field::TeethGear => p.teeth[1] as f64,
                    Field::MeshRadius(i) => p.mesh_radius_m[i] * 1e3,
                    Field::NormalModule => p.normal_module_m * 1e3,
                    Field::PressureAngle => p.pressure_angle_rad.to_degrees(),
                    Field::HelixAngle => p.helix_angle_rad.to_degrees(),
                    Field::FaceWidth => p.face_width_m * 1e3,
                    Field::Density => p.density_kg_m3,
                    Field::Mass(i) => ph.mass_kg[i],
                    Field::Inertia(i) => ph.inertia_kg_m2[i],
                    Field::MeshStiffness => p.mesh_stiffness_n_m,
                    Field::HalfBacklashMm => match p.backlash {
                        Backlash::HalfMm(v) => v,
                        Backlash::TotalUm(v) => v / 2000.0,
                    },
                    Field::TotalBacklashUm => match p.backlash {
                        Backlash::HalfMm(v) => v * 2000.0,
                        Backlash::TotalUm(v) => v,
                    },
                    Field::MeshDamping => p.mesh_damping_ratio,
                    Field::TeMean => p.te_mean_m * 1e6,
                    Field::TeAmplitude => p.te_amplitude_m * 1e6,
                    Field::TePhaseDeg => match p.te_phase {
                        Phase::Deg(v) => v,
                        Phase::Rad(v) => v.to_degrees(),
                    },
                    Field::TePhaseRad => match p.te_phase {
                        Phase::Deg(v) => v.to_radians(),
                        Phase::Rad(v) => v,
                    },
                    Field::BearingStiffnessAll => p.bearing_stiffness_all,
                    Field::BearingDampingAll => p.bearing_damping_all,
                    Field::BearingStiffness(i, j) => ph.bearing_stiffness_n_m[i][j],
                    Field::BearingDamping(i, j) => ph.bearing_damping_ratio[i][j],
                    Field::PinionTorque => match p.load {
                        Load::TorqueNm(t) => t,
                        Load::ForceN(f) => f * ph.mesh_radius_m[0],
                    },
                    Field::TangentialForce => ph.tangential_force_n,
                    _ => return None,
                }
            }
            Pair::Dimensionless(_) => {
                let g = &c.groups;
                match f {
                    Field::DimCc => g.cc,
                    Field::DimPressureAngle | Field::DimHelixAngle => {
                        let Pair::Dimensionless(d) = &c.pair else {
                            return None;
                        };
                        let (a, b) = d.angles_deg?;
                        if f == Field::DimPressureAngle {
                            a
                        } else {
                            b
                        }
                    }
                    Field::DimCs => g.cs,
                    Field::DimMu(i) => g.mu[i],
                    Field::DimR(i) => g.r[i],
                    Field::DimZetaBearing(i) => g.zeta_b[i],
                    Field::DimZetaM => g.zeta_m,
                    Field::DimFm => g.f_m,
                    Field::DimE0 => g.e_0,
                    Field::DimEa => g.e_a,
                    Field::DimPhase => g.phase,
                    _ => return None,
                }
            }
        },
    })
}

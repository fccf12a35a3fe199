//! The keys any study has: the operating point (`[operating]`), the start
//! (`[initial]`) and the run settings (`[solver]`, `[classify]`).

use super::{Family, Field, KeyDef, Range};
use crate::study::limits::{OMEGA_MAX, OMEGA_MIN};

/// The `operating.*` keys.
pub(super) const OPERATING: &[KeyDef] = &[
    key!(
        "operating.omega",
        "mesh frequency ratio Omega",
        Range::closed(OMEGA_MIN, OMEGA_MAX),
        Field::Omega,
        Any
    ),
    key!(
        "operating.pinion_speed_rpm",
        "pinion speed (rpm)",
        Range::open_closed(0.0, 1e7),
        Field::PinionSpeedRpm,
        Any
    ),
    key!(
        "initial.kick_dx",
        "kick added to X' at the static equilibrium (dimensionless)",
        Range::closed(-1e3, 1e3),
        Field::KickDx,
        Any
    ),
];

/// The `solver.*` and `classify.*` keys.
pub(super) const SETTINGS: &[KeyDef] = &[
    key!(
        "solver.min_steps_per_period",
        "least steps per mesh period",
        Range::Whole { lo: 8, hi: 1 << 22 },
        Field::MinStepsPerPeriod,
        Any
    ),
    key!(
        "solver.steps_per_mode",
        "least steps per period of the fastest mode",
        Range::Whole { lo: 8, hi: 1 << 16 },
        Field::StepsPerMode,
        Any
    ),
    key!(
        "solver.transient_periods_min",
        "least transient mesh periods",
        Range::Whole {
            lo: 0,
            hi: 10_000_000
        },
        Field::TransientMin,
        Any
    ),
    key!(
        "solver.transient_periods_max",
        "most transient mesh periods",
        Range::Whole {
            lo: 0,
            hi: 10_000_000
        },
        Field::TransientMax,
        Any
    ),
    key!(
        "solver.settle_factor",
        "settle factor",
        Range::open(0.0, 1.0),
        Field::SettleFactor,
        Any
    ),
    key!(
        "solver.record_periods",
        "recorded mesh periods",
        Range::Whole {
            lo: 8,
            hi: 10_000_000
        },
        Field::RecordPeriods,
        Any
    ),
    key!(
        "solver.min_samples_per_period",
        "least time-history samples per mesh period",
        Range::Whole { lo: 4, hi: 1 << 16 },
        Field::MinSamplesPerPeriod,
        Any
    ),
    key!(
        "classify.max_period",
        "largest period searched",
        Range::Whole { lo: 1, hi: 4096 },
        Field::MaxPeriod,
        Any
    ),
    key!(
        "classify.poincare_tolerance",
        "Poincaré tolerance",
        // Larger, distinct points of a chaotic record count as equal and
        // it is called periodic (issue 23 item 14).
        Range::open_closed(0.0, 1e-2),
        Field::PoincareTolerance,
        Any
    ),
    key!(
        "classify.lle_tolerance",
        "LLE tolerance (per unit tau)",
        // Larger than the seed's chaotic exponents (~0.05): nothing would
        // be chaotic.
        Range::open_closed(0.0, 1e-2),
        Field::LleTolerance,
        Any
    ),
    key!(
        "classify.zero_one_threshold",
        "0-1 test threshold K",
        Range::closed(0.0, 1.0),
        Field::ZeroOneThreshold,
        Any
    ),
    key!(
        "classify.broadband_threshold",
        "broadband fraction threshold",
        Range::closed(0.0, 1.0),
        Field::BroadbandThreshold,
        Any
    ),
    key!(
        "classify.curve_order_fraction",
        "closed-curve order fraction",
        Range::closed(0.0, 1.0),
        Field::CurveOrderFraction,
        Any
    ),
    key!(
        "solver.shooting_tolerance",
        "shooting residual tolerance (units of b)",
        Range::open_closed(0.0, 1.0),
        Field::ShootingTolerance,
        Any
    ),
    key!(
        "solver.shooting_iterations",
        "most Newton iterations",
        Range::Whole { lo: 1, hi: 1000 },
        Field::ShootingIterations,
        Any
    ),
    key!(
        "solver.settle_periods",
        "mesh periods settled before shooting",
        Range::Whole {
            lo: 1,
            hi: 1_000_000
        },
        Field::SettlePeriods,
        Any
    ),
    key!(
        "solver.record_periods_max",
        "most recorded mesh periods after extensions",
        Range::Whole {
            lo: 8,
            hi: 10_000_000
        },
        Field::RecordPeriodsMax,
        Any
    ),
];

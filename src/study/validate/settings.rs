//! The run's own sections of a study: the operating point (`[operating]`),
//! the start (`[initial]`) and the run settings (`[solver]`, `[classify]`),
//! validated into their typed forms.

use super::Ctx;
use crate::analysis::{InitialState, SolverSettings};
use crate::classify::ClassifySettings;
use crate::study::case::Speed;
use crate::study::schema::{RawClassify, RawInitial, RawOperating, RawSolver};
use crate::study::StudyError;

pub(super) fn speed(ctx: &Ctx<'_>, op: Option<&RawOperating>) -> Result<Speed, StudyError> {
    let op = op.ok_or_else(|| ctx.invalid("operating", "the [operating] section is missing: give `omega` (mesh frequency / natural frequency) or `pinion_speed_rpm`"))?;
    match ctx.one_of(
        ("operating.omega", op.omega),
        ("operating.pinion_speed_rpm", op.pinion_speed_rpm),
    )? {
        Some((0, w)) => Ok(Speed::Omega(ctx.real("operating.omega", w)?)),
        Some((_, rpm)) => Ok(Speed::Rpm(ctx.real("operating.pinion_speed_rpm", rpm)?)),
        None => Err(ctx.invalid(
            "operating.omega",
            "no operating point: give `omega` or `pinion_speed_rpm`",
        )),
    }
}

pub(super) fn solver(ctx: &Ctx<'_>, s: Option<&RawSolver>) -> Result<SolverSettings, StudyError> {
    let d = SolverSettings::default();
    let Some(s) = s else { return Ok(d) };
    Ok(SolverSettings {
        min_steps_per_period: ctx.whole_or(
            "solver.min_steps_per_period",
            s.min_steps_per_period,
            d.min_steps_per_period,
        )?,
        steps_per_mode: ctx.whole_or(
            "solver.steps_per_mode",
            s.steps_per_mode,
            d.steps_per_mode,
        )?,
        transient_periods_min: ctx.whole_or(
            "solver.transient_periods_min",
            s.transient_periods_min,
            d.transient_periods_min,
        )?,
        transient_periods_max: ctx.whole_or(
            "solver.transient_periods_max",
            s.transient_periods_max,
            d.transient_periods_max,
        )?,
        settle_factor: ctx.real_or("solver.settle_factor", s.settle_factor, d.settle_factor)?,
        record_periods: ctx.whole_or(
            "solver.record_periods",
            s.record_periods,
            d.record_periods,
        )?,
        min_samples_per_period: ctx.whole_or(
            "solver.min_samples_per_period",
            s.min_samples_per_period,
            d.min_samples_per_period,
        )?,
        lyapunov: s.lyapunov.unwrap_or(d.lyapunov),
        method: s.method.unwrap_or(d.method),
        shooting_tolerance: ctx.real_or(
            "solver.shooting_tolerance",
            s.shooting_tolerance,
            d.shooting_tolerance,
        )?,
        shooting_iterations: ctx.whole_or(
            "solver.shooting_iterations",
            s.shooting_iterations,
            d.shooting_iterations,
        )?,
        settle_periods: ctx.whole_or(
            "solver.settle_periods",
            s.settle_periods,
            d.settle_periods,
        )?,
        record_periods_max: ctx.whole_or(
            "solver.record_periods_max",
            s.record_periods_max,
            d.record_periods_max,
        )?,
        recheck: s.recheck.unwrap_or(d.recheck),
    })
}

pub(super) fn classify(
    ctx: &Ctx<'_>,
    c: Option<&RawClassify>,
) -> Result<ClassifySettings, StudyError> {
    let d = ClassifySettings::default();
    let Some(c) = c else { return Ok(d) };
    Ok(ClassifySettings {
        max_period: ctx.whole_or("classify.max_period", c.max_period, d.max_period)?,
        poincare_tolerance: ctx.real_or(
            "classify.poincare_tolerance",
            c.poincare_tolerance,
            d.poincare_tolerance,
        )?,
        lle_tolerance: ctx.real_or("classify.lle_tolerance", c.lle_tolerance, d.lle_tolerance)?,
        zero_one_threshold: ctx.real_or(
            "classify.zero_one_threshold",
            c.zero_one_threshold,
            d.zero_one_threshold,
        )?,
        broadband_threshold: ctx.real_or(
            "classify.broadband_threshold",
            c.broadband_threshold,
            d.broadband_threshold,
        )?,
        curve_order_fraction: ctx.real_or(
            "classify.curve_order_fraction",
            c.curve_order_fraction,
            d.curve_order_fraction,
        )?,
    })
}

/// Largest magnitude of a stated initial state variable (units of b, or
/// dimensionless rates): far beyond any motion the model describes.
const INITIAL_STATE_MAX: f64 = 1e6;

/// `[initial]`: at most one of `state`, `kick_dx`, `equilibrium = true`.
pub(super) fn initial(
    ctx: &Ctx<'_>,
    raw: Option<&RawInitial>,
    model: crate::model::ModelKind,
) -> Result<InitialState, StudyError> {
    let Some(r) = raw else {
        return Ok(InitialState::Equilibrium);
    };
    let given: Vec<&str> = [
        ("initial.state", r.state.is_some()),
        ("initial.kick_dx", r.kick_dx.is_some()),
        ("initial.equilibrium", r.equilibrium.is_some()),
    ]
    .iter()
    .filter(|(_, g)| *g)
    .map(|(k, _)| *k)
    .collect();
    if given.len() > 1 {
        return Err(ctx.invalid(
            given[1],
            format!(
                "[initial] gives one start: `state`, `kick_dx` or `equilibrium = true`, not {}",
                given.join(" and ")
            ),
        ));
    }
    if let Some(k) = r.kick_dx {
        return Ok(InitialState::kicked(ctx.real("initial.kick_dx", k)?));
    }
    if let Some(v) = &r.state {
        let names = model.state_names();
        if v.len() != names.len() {
            return Err(ctx.invalid(
                "initial.state",
                format!(
                    "{} values given; accepted: exactly {} ({}), positions in units of the half backlash b, rates per tau",
                    v.len(),
                    names.len(),
                    names.join(", ")
                ),
            ));
        }
        if let Some((i, x)) = v
            .iter()
            .enumerate()
            .find(|(_, x)| !(x.is_finite() && x.abs() <= INITIAL_STATE_MAX))
        {
            return Err(ctx.invalid(
                "initial.state",
                format!(
                    "value {} ({}) is {x}; accepted: finite, -{INITIAL_STATE_MAX:e} <= value <= {INITIAL_STATE_MAX:e}",
                    i + 1,
                    names[i]
                ),
            ));
        }
        return Ok(InitialState::State(v.clone()));
    }
    match r.equilibrium {
        Some(false) => Err(ctx.invalid(
            "initial.equilibrium",
            "`equilibrium = false` gives no start; accepted: `equilibrium = true`, or `state = [...]` or `kick_dx` instead",
        )),
        _ => Ok(InitialState::Equilibrium),
    }
}

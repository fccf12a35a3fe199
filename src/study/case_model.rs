//! # A case's model: the seam between validated studies and the analyses
//!
//! Owns [`CaseModel`], what the analyses above the point analysis (simulate,
//! sweeps, maps, continuation, result files) need of the model a [`Case`]
//! runs: its [`MeshSystem`] at a case's Omega with the state dimension as a
//! constant, and [`with_model!`], the one registry line
//! per model that calls a generic function with the case's model. Code
//! above this seam is written once, generic over `M: CaseModel<N>`; no
//! state index or gear-pair type appears in it.
//!
//! Adding a model: its system (`src/model/`), its `[model]` keys
//! (`study/validate/model.rs`), a [`CaseModel`] implementation here and
//! its arm in [`with_model!`].

use super::Case;
use crate::analysis::{analyse_system, InitialState, PointResult};
use crate::model::spur_sdof::{SpurSystem, SPUR_DIM};
use crate::model::{GearSystem, MeshSystem, ModelKind, Modes, DIM};
use crate::ode::State;
use crate::runup::PhaseForced;
use crate::trajectory::DynamicsError;

/// A model as the analyses of a case see it (module docs).
pub trait CaseModel<const N: usize>: 'static {
    /// Its system at one Omega (also driven through a speed profile, for
    /// run-ups).
    type System: MeshSystem<N> + PhaseForced<N> + Sync;
    /// Which model it is.
    const KIND: ModelKind;
    /// The system of `case` at `omega` (the case's other inputs as they
    /// are).
    fn system(case: &Case, omega: f64) -> Self::System;
}

/// The helical pair of MODEL.md.
pub struct Helical;

impl CaseModel<DIM> for Helical {
    type System = GearSystem;
    const KIND: ModelKind = ModelKind::Helical;
    fn system(case: &Case, omega: f64) -> GearSystem {
        GearSystem::new(&case.groups, omega)
    }
}

/// The single-degree-of-freedom spur pair.
pub struct SpurSdof;

impl CaseModel<SPUR_DIM> for SpurSdof {
    type System = SpurSystem;
    const KIND: ModelKind = ModelKind::SpurSdof;
    fn system(case: &Case, omega: f64) -> SpurSystem {
        SpurSystem::new(
            &crate::model::spur_sdof::SpurParams::of_groups(&case.groups),
            omega,
        )
    }
}

/// Calls the generic function `f::<M, N>(args)` with the model of `kind`
/// (a [`ModelKind`](crate::model::ModelKind)): `with_model!(case.model,
/// write_point(dir, study, ...))`. One arm per model.
macro_rules! with_model {
    ($kind:expr, $($f:ident)::+ ( $($arg:expr),* $(,)? )) => {
        match $kind {
            $crate::model::ModelKind::Helical => $($f)::+::<
                $crate::study::case_model::Helical,
                { $crate::model::DIM },
            >($($arg),*),
            $crate::model::ModelKind::SpurSdof => $($f)::+::<
                $crate::study::case_model::SpurSdof,
                { $crate::model::spur_sdof::SPUR_DIM },
            >($($arg),*),
        }
    };
}

/// The linear modes of `case`'s model at its Omega.
pub fn modes(case: &Case) -> Modes {
    modes_at(case, case.omega)
}

/// The linear modes of `case`'s model at `omega` (they do not depend on
/// it; the systems are built at one).
pub fn modes_at(case: &Case, omega: f64) -> Modes {
    crate::study::case_model::with_model!(case.model, model_modes(case, omega))
}

fn model_modes<M: CaseModel<N>, const N: usize>(case: &Case, omega: f64) -> Modes {
    M::system(case, omega).modes()
}

pub(crate) use with_model;

/// The start state of `init` for `sys` (equilibrium and kick apply to any
/// model, the kick on the observable's rate, state `N / 2`; a stated state
/// must have the model's dimension).
pub fn start<S: MeshSystem<N>, const N: usize>(
    sys: &S,
    init: &InitialState,
) -> Result<State<N>, DynamicsError> {
    init.state(sys)
}

/// The point analysis of `case` at its Omega from `init` (with a time
/// history and spectrum when `history`).
pub fn point<M: CaseModel<N>, const N: usize>(
    case: &Case,
    init: &InitialState,
    history: bool,
) -> Result<PointResult<N>, DynamicsError> {
    let sys = M::system(case, case.omega);
    let x0 = start(&sys, init)?;
    analyse_at(case, &sys, x0, history)
}

/// The point analysis of `case` at its Omega from the state `x0`
/// (dimensionless, for the case's scales).
pub fn point_from<M: CaseModel<N>, const N: usize>(
    case: &Case,
    x0: State<N>,
    history: bool,
) -> Result<PointResult<N>, DynamicsError> {
    analyse_at(case, &M::system(case, case.omega), x0, history)
}

fn analyse_at<S: MeshSystem<N>, const N: usize>(
    case: &Case,
    sys: &S,
    x0: State<N>,
    history: bool,
) -> Result<PointResult<N>, DynamicsError> {
    let rpm = case.groups.scale.as_ref().map(|s| s.rpm(case.omega));
    analyse_system(sys, x0, rpm, &case.solver, &case.classify, history)
}

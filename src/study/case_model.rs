//! # A case's model: the one erased seam between validated studies and the analyses
//!
//! Owns [`CaseModel`] (a model as a type: its [`MeshSystem`] at a case's
//! Omega, the state dimension a constant), the erased [`Model`] object that
//! a blanket impl makes of every `CaseModel` — its system at one Omega
//! ([`DynSystem`]) and its family along a knob ([`DynFamily`]: continuation
//! of periodic orbits), each monomorphised behind `dyn` — and [`model`],
//! the one registry line per model. Code above this seam (sweeps, maps,
//! run-ups, continuation, result files, reports) is written once, not
//! generic; no state dimension, state index or gear-pair type appears in it.
//! The seam converts states to plain vectors only at its boundary (once per
//! point or branch point, never per integration step).
//!
//! Adding a model: its system (`src/model/`), its `[model]` keys
//! (`study/validate/model.rs`), a [`CaseModel`] implementation here and
//! its line in [`model`].

use super::{Case, Knob, KnobError};
use crate::analysis::{plan, DynSystem, Erased, InitialState, ModelPoint};
use crate::continuation::{
    continue_branch, follow_curve, switch_to_doubled, ContinuationError, ContinuationSettings,
    CurveSettings, Family, ModelBifurcation, ModelBranch, ModelCurve, PlaneFamily,
};
use crate::model::spur_sdof::{SpurSystem, SPUR_DIM};
use crate::model::{GearSystem, MeshSystem, ModelKind, Modes, DIM};
use crate::ode::State;
use crate::runup::PhaseForced;
use crate::trajectory::DynamicsError;
use std::marker::PhantomData;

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

/// The model of `kind` as an erased object: the one place above the model
/// layer that chooses by model (one line per model).
pub fn model(kind: ModelKind) -> &'static dyn Model {
    match kind {
        ModelKind::Helical => &Typed::<Helical, DIM>(PhantomData),
        ModelKind::SpurSdof => &Typed::<SpurSdof, SPUR_DIM>(PhantomData),
    }
}

/// A model known at run time (module docs): what every analysis above the
/// seam asks of it.
pub trait Model: Sync {
    /// Its system of `case` at `omega`.
    fn system(&self, case: &Case, omega: f64) -> Box<dyn DynSystem>;
    /// Its family of `case` along `knob`.
    fn family<'c>(&self, case: &'c Case, knob: Knob) -> Box<dyn DynFamily + 'c>;
    /// Its two-parameter family of `case` in `(first, second)`.
    fn plane<'c>(&self, case: &'c Case, first: Knob, second: Knob) -> Box<dyn DynPlane + 'c>;
}

/// A [`CaseModel`] of dimension `N` as a [`Model`].
struct Typed<M, const N: usize>(PhantomData<fn() -> M>);

impl<M: CaseModel<N>, const N: usize> Model for Typed<M, N> {
    fn system(&self, case: &Case, omega: f64) -> Box<dyn DynSystem> {
        Box::new(Erased::<M::System, N>(M::system(case, omega)))
    }
    fn family<'c>(&self, case: &'c Case, knob: Knob) -> Box<dyn DynFamily + 'c> {
        Box::new(CaseFamily::<M, N>::new(case, knob))
    }
    fn plane<'c>(&self, case: &'c Case, first: Knob, second: Knob) -> Box<dyn DynPlane + 'c> {
        Box::new(CasePlane::<M, N> {
            case,
            first,
            second,
            model: PhantomData,
        })
    }
}

/// The system of `case`'s model at `omega`, erased.
pub fn system(case: &Case, omega: f64) -> Box<dyn DynSystem> {
    model(case.model).system(case, omega)
}

/// The family of `case`'s model along `knob`, erased.
pub fn family<'c>(case: &'c Case, knob: Knob) -> Box<dyn DynFamily + 'c> {
    model(case.model).family(case, knob)
}

/// The two-parameter family of `case`'s model in `(first, second)`,
/// erased.
pub fn plane<'c>(case: &'c Case, first: Knob, second: Knob) -> Box<dyn DynPlane + 'c> {
    model(case.model).plane(case, first, second)
}

/// A case's model with two knobs turned, erased: the curves of its
/// codimension-one points ([`crate::continuation::curve`]) behind `dyn`.
pub trait DynPlane: Sync {
    /// The curve through the bifurcation `bif` of a period-`period` branch
    /// in the first knob at the second knob's value `q0`, followed in
    /// `direction` of the second knob ([`follow_curve`]).
    fn curve(
        &self,
        bif: &ModelBifurcation,
        q0: f64,
        period: usize,
        direction: f64,
        settings: &CurveSettings,
    ) -> Result<ModelCurve, ContinuationError>;
}

/// The model `M` of a case with two knobs turned (the first applied
/// first).
pub struct CasePlane<'c, M, const N: usize> {
    /// The base case.
    pub case: &'c Case,
    /// The first parameter.
    pub first: Knob,
    /// The second parameter.
    pub second: Knob,
    model: PhantomData<fn() -> M>,
}

impl<M: CaseModel<N>, const N: usize> CasePlane<'_, M, N> {
    /// The case at `(p, q)`.
    pub fn case_at(&self, p: f64, q: f64) -> Result<Case, KnobError> {
        self.second.apply(&self.first.apply(self.case, p)?, q)
    }
}

impl<M: CaseModel<N>, const N: usize> PlaneFamily<N> for CasePlane<'_, M, N> {
    type System = M::System;
    type Error = KnobError;
    fn system(&self, p: f64, q: f64) -> Result<M::System, KnobError> {
        let c = self.case_at(p, q)?;
        Ok(M::system(&c, c.omega))
    }
    fn period(&self, p: f64, q: f64) -> f64 {
        let omega = self.case_at(p, q).map_or(self.case.omega, |c| c.omega);
        2.0 * std::f64::consts::PI / omega
    }
    fn steps(&self, p: f64, q: f64) -> usize {
        let c = self.case_at(p, q);
        let omega = c.as_ref().map_or(self.case.omega, |c| c.omega);
        grid_steps::<M, N>(c.as_ref().ok(), omega, self.case)
    }
}

impl<M: CaseModel<N>, const N: usize> DynPlane for CasePlane<'_, M, N> {
    fn curve(
        &self,
        bif: &ModelBifurcation,
        q0: f64,
        period: usize,
        direction: f64,
        settings: &CurveSettings,
    ) -> Result<ModelCurve, ContinuationError> {
        let bif = bif.typed::<N>().ok_or_else(|| ContinuationError::Start {
            p: bif.p,
            period,
            message: format!(
                "the bifurcation's state has {} values; this model has {N} states",
                bif.x.len()
            ),
        })?;
        follow_curve(self, &bif, q0, period, direction, settings).map(|c| c.erase())
    }
}

/// A case's model with one knob turned, erased: the continuation of its
/// periodic orbits ([`crate::continuation`]) behind `dyn`, states as plain
/// vectors.
pub trait DynFamily: Sync {
    /// The base case.
    fn case(&self) -> &Case;
    /// The continuation parameter.
    fn knob(&self) -> Knob;
    /// The case at parameter value `p`.
    fn case_at(&self, p: f64) -> Result<Case, KnobError> {
        self.knob().apply(self.case(), p)
    }
    /// The system at parameter value `p`.
    fn system_at(&self, p: f64) -> Result<Box<dyn DynSystem>, KnobError> {
        let c = self.case_at(p)?;
        Ok(system(&c, c.omega))
    }
    /// The forcing period at `p`.
    fn period_at(&self, p: f64) -> f64;
    /// RK4 steps per forcing period at `p`.
    fn steps_at(&self, p: f64) -> usize;
    /// The branch of period-`period` orbits through the orbit near `x0` at
    /// `p0`, followed in `direction` ([`continue_branch`]).
    fn branch(
        &self,
        x0: &[f64],
        p0: f64,
        period: usize,
        direction: f64,
        settings: &ContinuationSettings,
    ) -> Result<ModelBranch, ContinuationError>;
    /// The period-`2 period` branch born at the period doubling `bif`
    /// ([`switch_to_doubled`], `offset` along its eigenvector).
    fn doubled(
        &self,
        bif: &ModelBifurcation,
        period: usize,
        offset: f64,
        settings: &ContinuationSettings,
    ) -> Result<ModelBranch, ContinuationError>;
}

/// The model `M` of a case with one knob turned.
pub struct CaseFamily<'c, M, const N: usize> {
    /// The base case.
    pub case: &'c Case,
    /// The continuation parameter.
    pub knob: Knob,
    model: PhantomData<fn() -> M>,
}

/// The helical pair of a case with one knob turned.
pub type GearFamily<'c> = CaseFamily<'c, Helical, DIM>;

impl<'c, M: CaseModel<N>, const N: usize> CaseFamily<'c, M, N> {
    /// The family of `case` along `knob`.
    pub fn new(case: &'c Case, knob: Knob) -> Self {
        Self {
            case,
            knob,
            model: PhantomData,
        }
    }

    /// The case at parameter value `p`.
    pub fn case_at(&self, p: f64) -> Result<Case, KnobError> {
        self.knob.apply(self.case, p)
    }

    fn omega_at(&self, p: f64) -> f64 {
        match self.knob {
            Knob::Omega => p,
            _ => self.case_at(p).map_or(self.case.omega, |c| c.omega),
        }
    }
}

impl<M: CaseModel<N>, const N: usize> Family<N> for CaseFamily<'_, M, N> {
    type System = M::System;
    type Error = KnobError;
    fn system(&self, p: f64) -> Result<M::System, KnobError> {
        let c = self.case_at(p)?;
        Ok(M::system(&c, c.omega))
    }
    fn period(&self, p: f64) -> f64 {
        2.0 * std::f64::consts::PI / self.omega_at(p)
    }
    fn steps(&self, p: f64) -> usize {
        grid_steps::<M, N>(self.case_at(p).as_ref().ok(), self.omega_at(p), self.case)
    }
}

/// RK4 steps per forcing period of model `M` at `case` (the point
/// analysis's grid rule at `omega`), or the base case's least grid where
/// the parameters are not admissible.
fn grid_steps<M: CaseModel<N>, const N: usize>(
    case: Option<&Case>,
    omega: f64,
    base: &Case,
) -> usize {
    match case {
        Some(c) => plan(&M::system(c, omega).modes(), omega, &c.solver).steps_per_period,
        None => base.solver.min_steps_per_period.max(64),
    }
}

impl<M: CaseModel<N>, const N: usize> DynFamily for CaseFamily<'_, M, N> {
    fn case(&self) -> &Case {
        self.case
    }
    fn knob(&self) -> Knob {
        self.knob
    }
    fn period_at(&self, p: f64) -> f64 {
        Family::period(self, p)
    }
    fn steps_at(&self, p: f64) -> usize {
        Family::steps(self, p)
    }
    fn branch(
        &self,
        x0: &[f64],
        p0: f64,
        period: usize,
        direction: f64,
        settings: &ContinuationSettings,
    ) -> Result<ModelBranch, ContinuationError> {
        if x0.len() != N {
            return Err(ContinuationError::Start {
                p: p0,
                period,
                message: format!(
                    "the start has {} values; this model has {N} states",
                    x0.len()
                ),
            });
        }
        let x0 = State::<N>::from_column_slice(x0);
        continue_branch(self, &x0, p0, period, direction, settings).map(|b| b.erase())
    }
    fn doubled(
        &self,
        bif: &ModelBifurcation,
        period: usize,
        offset: f64,
        settings: &ContinuationSettings,
    ) -> Result<ModelBranch, ContinuationError> {
        let bif = bif.typed::<N>().ok_or_else(|| ContinuationError::Start {
            p: bif.p,
            period: 2 * period,
            message: format!(
                "the period doubling's state has {} values; this model has {N} states",
                bif.x.len()
            ),
        })?;
        switch_to_doubled(self, &bif, period, offset, settings).map(|b| b.erase())
    }
}

/// The linear modes of `case`'s model at its Omega.
pub fn modes(case: &Case) -> Modes {
    modes_at(case, case.omega)
}

/// The linear modes of `case`'s model at `omega` (they do not depend on
/// it; the systems are built at one).
pub fn modes_at(case: &Case, omega: f64) -> Modes {
    system(case, omega).modes()
}

/// The point analysis of `case` at its Omega from `init` (with a time
/// history and spectrum when `history`).
pub fn point(case: &Case, init: &InitialState, history: bool) -> Result<ModelPoint, DynamicsError> {
    let rpm = case.groups.scale.as_ref().map(|s| s.rpm(case.omega));
    system(case, case.omega).analyse(init, rpm, &case.solver, &case.classify, history)
}

/// The point analysis of `case` at its Omega from the state `x0`
/// (dimensionless, for the case's scales; a state of another length than
/// the model's is refused).
pub fn point_from(case: &Case, x0: &[f64], history: bool) -> Result<ModelPoint, DynamicsError> {
    point(case, &InitialState::State(x0.to_vec()), history)
}

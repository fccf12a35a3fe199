//! # Models: the seam between the dynamics core and the analyses
//!
//! Owns the [`MeshSystem`] trait — what a point analysis needs of a gear
//! mesh model at one mesh frequency ratio Omega beyond its
//! [`OdeSystem`]: the Omega, the linear modes in contact (for the grid and
//! transient rules), the static equilibrium (the default start), the
//! static mesh force (the dynamic factor's reference) and the load
//! observer (mesh deflection with its rate, contact and total mesh force,
//! the contact state). The state follows the core's convention: the
//! observable for sections, spectra and bifurcation diagrams (the dynamic
//! transmission error) at index 0, its rate at `N / 2`.
//!
//! Two models implement it:
//! * [`helical`] — the seed's helical pair (MODEL.md), 10 states; its
//!   items are re-exported here (`crate::model::GearSystem`, ...);
//! * [`spur_sdof`] — the single-degree-of-freedom spur pair of Kahraman &
//!   Singh (1990), 2 states.

pub mod helical;
pub mod spur_sdof;

pub use helical::*;

use crate::ode::{OdeSystem, State};
use std::f64::consts::PI;

/// A gear mesh model's system at one Omega, as the point analysis
/// ([`crate::analysis::analyse_system`]) sees it (module docs).
pub trait MeshSystem<const N: usize>: OdeSystem<N> {
    /// The states' names as result files write them (the observable
    /// first, its rate at `N / 2`).
    const STATE_NAMES: [&'static str; N];

    /// Mesh frequency ratio Omega = w_mesh / w_n.
    fn omega(&self) -> f64;

    /// Mesh period in tau, `2 pi / Omega`.
    fn mesh_period(&self) -> f64 {
        2.0 * PI / self.omega()
    }

    /// Linear modes in permanent contact (frequencies in units of w_n).
    fn modes(&self) -> Modes;

    /// Static equilibrium at mean stiffness (the default start).
    fn static_equilibrium(&self) -> State<N>;

    /// Static mesh force, units of `k_m b` (the dynamic factor's reference).
    fn static_mesh_force(&self) -> f64;

    /// Mesh deflection Delta, units of b (the dead zone is `|Delta| <= 1`).
    fn deflection(&self, f: &Self::Forcing, x: &State<N>) -> f64;

    /// Its rate `dDelta/dtau`.
    fn deflection_rate(&self, f: &Self::Forcing, x: &State<N>) -> f64;

    /// Tooth contact force `k g(Delta)` (zero in the gap), units of `k_m b`.
    fn contact_force(&self, f: &Self::Forcing, x: &State<N>) -> f64;

    /// Total mesh force: contact plus damping.
    fn mesh_force(&self, f: &Self::Forcing, x: &State<N>) -> f64;

    /// Contact state of the mesh.
    fn contact(&self, f: &Self::Forcing, x: &State<N>) -> Contact {
        Contact::of(self.deflection(f, x))
    }
}

/// Which model a study runs (`[model] kind`); the helical pair is the
/// default. The one registry of models: adding a third is its files plus
/// a variant here (and the arms of the `match`es that name the variants,
/// which the compiler lists).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// The helical pair of MODEL.md (bending-torsion-axial, 10 states).
    #[default]
    Helical,
    /// The single-degree-of-freedom spur pair of Kahraman & Singh (1990).
    SpurSdof,
}

impl ModelKind {
    /// Every model, in the order of help texts.
    pub const ALL: [ModelKind; 2] = [ModelKind::Helical, ModelKind::SpurSdof];

    /// Its `[model] kind` name.
    pub fn name(&self) -> &'static str {
        match self {
            ModelKind::Helical => "helical",
            ModelKind::SpurSdof => "spur-sdof",
        }
    }

    /// The model of a `[model] kind` name.
    pub fn by_name(name: &str) -> Option<ModelKind> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// What it is, for reports.
    pub fn describe(&self) -> &'static str {
        match self {
            ModelKind::Helical => {
                "helical pair, bending-torsion-axial lumped model (10 states, MODEL.md)"
            }
            ModelKind::SpurSdof => {
                "spur pair, single-degree-of-freedom torsional model of Kahraman & Singh (1990) (2 states)"
            }
        }
    }

    /// Whether the model's study gives the helical pair's `[dimensionless]`
    /// groups.
    pub fn has_helical_groups(&self) -> bool {
        match self {
            ModelKind::Helical => true,
            ModelKind::SpurSdof => false,
        }
    }

    /// What damps a singular linear response of this model (for messages).
    pub fn damping_hint(&self) -> &'static str {
        match self {
            ModelKind::Helical => "give the bearings some damping",
            ModelKind::SpurSdof => "give the mesh more damping (model.zeta or mesh.damping_ratio)",
        }
    }

    /// Its states' names, as result files write them.
    pub fn state_names(&self) -> &'static [&'static str] {
        match self {
            ModelKind::Helical => &<GearSystem as MeshSystem<DIM>>::STATE_NAMES,
            ModelKind::SpurSdof => {
                &<spur_sdof::SpurSystem as MeshSystem<{ spur_sdof::SPUR_DIM }>>::STATE_NAMES
            }
        }
    }

    /// Its observable's symbol (state 0: the dynamic transmission error).
    pub fn observable(&self) -> &'static str {
        match self {
            ModelKind::Helical => "X",
            ModelKind::SpurSdof => "x",
        }
    }

    /// The observable in figure labels, with its unit.
    pub fn observable_label(&self) -> &'static str {
        match self {
            ModelKind::Helical => "X = x / b",
            ModelKind::SpurSdof => "x (units of b)",
        }
    }

    /// The observable's rate (state `N / 2`) in figure labels.
    pub fn rate_label(&self) -> &'static str {
        match self {
            ModelKind::Helical => "X' = dX / dtau",
            ModelKind::SpurSdof => "x' = dx / dtau",
        }
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

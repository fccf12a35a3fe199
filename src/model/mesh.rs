//! # Meshes: the vocabulary every model's meshes share
//!
//! Owns what a gear mesh is to the analyses, whatever the model: its
//! declaration ([`Mesh`]: name, half backlash, static force, scales), its
//! observation at a state ([`MeshObservation`]: deflection and rate, contact
//! and total force, [`Contact`] state), the gap law ([`gap`], [`gap_slope`])
//! and the switch numbering (mesh `k` owns the switches `2k` and `2k + 1`,
//! `Delta - 1` and `Delta + 1`; [`mesh_sides`], [`in_contact`],
//! [`mesh_switch`]).
//!
//! Each mesh is observed in its own units: deflections per its own half
//! backlash `b_k` (the dead zone is `|Delta| <= 1` for every mesh), forces
//! per its own `k_k b_k`. The declaration states how those units compare
//! with the model's reference mesh (mesh 0, whose `b` and `k_m b` are the
//! state's and the results' units), so statistics stay dimensionless per
//! mesh (a dynamic factor is a ratio of a mesh's forces) and physical
//! values follow from the reference scales.

use serde::Serialize;

/// Contact state of a mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Contact {
    /// Drive-side contact, `Delta > 1`.
    Drive,
    /// Contact loss (inside the backlash), `|Delta| <= 1`.
    Gap,
    /// Back-side contact, `Delta < -1`.
    Back,
}

impl Contact {
    /// The contact state of deflection `d` ([`gap_slope`]'s convention at
    /// the boundaries: `d = -1` is back-side contact).
    #[inline(always)]
    pub fn of(d: f64) -> Contact {
        if d > 1.0 {
            Contact::Drive
        } else if d <= -1.0 {
            Contact::Back
        } else {
            Contact::Gap
        }
    }
}

/// The backlash function `g` of MODEL.md (dimensionless, half gap 1).
#[inline(always)]
pub fn gap(d: f64) -> f64 {
    if d > 1.0 {
        d - 1.0
    } else if d < -1.0 {
        d + 1.0
    } else {
        0.0
    }
}

/// Slope of [`gap`]: 1 in contact, 0 in the gap. One convention for the
/// boundaries everywhere, that of the switching functions' sides (a side is
/// `s > 0`): `Delta = +1` is the gap (`Delta - 1 > 0` is false), `Delta = -1`
/// is back-side contact (`Delta + 1 > 0` is false).
#[inline(always)]
pub fn gap_slope(d: f64) -> f64 {
    if d > 1.0 || d <= -1.0 {
        1.0
    } else {
        0.0
    }
}

/// Switches per mesh: `Delta - 1` and `Delta + 1`.
pub const SWITCHES_PER_MESH: usize = 2;

/// The sides of mesh `k`'s two switches within the sides of all of a
/// model's switches (bit `i` of `sides`: switch `i` is positive): bit 0
/// `Delta_k - 1 > 0`, bit 1 `Delta_k + 1 > 0`.
#[inline(always)]
pub fn mesh_sides(sides: u32, k: usize) -> u32 {
    (sides >> (SWITCHES_PER_MESH * k)) & 0b11
}

/// Whether a mesh whose two switches' sides are `sides` (as
/// [`mesh_sides`] gives them) is in contact: drive side, or back side
/// (`Delta + 1 <= 0`).
#[inline(always)]
pub fn in_contact(sides: u32) -> bool {
    sides & 1 != 0 || sides & 2 == 0
}

/// The value of switch `i` (of any mesh: `i % 2` picks the side) at the
/// mesh's deflection `d`: `d - 1` for even `i`, `d + 1` for odd.
#[inline(always)]
pub fn mesh_switch(d: f64, i: usize) -> f64 {
    if i % SWITCHES_PER_MESH == 0 {
        d - 1.0
    } else {
        d + 1.0
    }
}

/// The mesh that owns switch `i`.
#[inline(always)]
pub fn mesh_of_switch(i: usize) -> usize {
    i / SWITCHES_PER_MESH
}

/// One mesh of a model, as the model declares it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mesh {
    /// Its name in result files and reports (`mesh` for a gear pair).
    pub name: String,
    /// Its half backlash over the reference mesh's, `b_k / b` (1 for the
    /// reference mesh).
    pub half_backlash: f64,
    /// Its force unit over the reference mesh's, `k_k b_k / (k_m b)` (1 for
    /// the reference mesh).
    pub force_unit: f64,
    /// Its static force, in its own force unit (the dynamic factor's
    /// reference).
    pub static_force: f64,
}

impl Mesh {
    /// The one mesh of a gear pair: the reference mesh, named `mesh`.
    pub fn pair(static_force: f64) -> Self {
        Self {
            name: "mesh".into(),
            half_backlash: 1.0,
            force_unit: 1.0,
            static_force,
        }
    }
}

/// A mesh at one state, in its own units (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshObservation {
    /// Deflection `Delta` along the line of action, per half backlash (the
    /// dead zone is `|Delta| <= 1`).
    pub deflection: f64,
    /// Its rate `dDelta/dtau`.
    pub rate: f64,
    /// Tooth contact force `k g(Delta)` (zero in the gap).
    pub contact_force: f64,
    /// Total mesh force: contact plus damping.
    pub mesh_force: f64,
}

impl MeshObservation {
    /// The contact state ([`Contact::of`] the deflection).
    #[inline(always)]
    pub fn contact(&self) -> Contact {
        Contact::of(self.deflection)
    }

    /// The damping force, `mesh_force - contact_force`.
    #[inline(always)]
    pub fn damping_force(&self) -> f64 {
        self.mesh_force - self.contact_force
    }
}

//! The linear time-periodic system's own stability over the speed grid:
//! the largest multiplier at a speed, and the instability tongues with
//! their edges located.

use super::row::FrfRow;
use crate::model::linear::Linear;
use crate::study::Study;
use serde::{Deserialize, Serialize};

/// A speed range where the linear time-periodic system is unstable: an
/// instability tongue of the parametric (stiffness) excitation, inside
/// which no steady response exists — the motion grows until contact is
/// lost (the nonlinear sweep decides what it becomes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tongue {
    /// Its edges, Omega: where the largest multiplier modulus passes 1,
    /// located by bisection to 1e-9 (relative) between grid speeds; a range
    /// end where the tongue runs past it.
    pub omega: (f64, f64),
    /// The same in rpm (physical studies).
    pub rpm: Option<(f64, f64)>,
    /// Whether each edge was located (false: the range ends inside it).
    pub located: (bool, bool),
    /// The largest multiplier modulus on the grid inside it.
    pub max_multiplier: f64,
    /// The critical multiplier there: `minus-one` (a period-2 response
    /// grows: the principal tongue at twice a natural frequency and its
    /// like), `plus-one`, or `complex` (a combination resonance).
    pub kind: crate::shooting::MultiplierKind,
}

impl Tongue {
    /// One line: where, why, what it means.
    pub fn describe(&self) -> String {
        let at = |w: f64, r: Option<f64>| match r {
            Some(n) => format!("{n:.0} rpm (Omega {w:.7})"),
            None => format!("Omega {w:.7}"),
        };
        let edge = |located: bool| if located { "" } else { " (range end)" };
        let why = match self.kind {
            crate::shooting::MultiplierKind::MinusOne => {
                "a multiplier through -1: a response at half the mesh frequency grows (parametric resonance)"
            }
            crate::shooting::MultiplierKind::PlusOne => {
                "a real multiplier through +1 (parametric resonance)"
            }
            crate::shooting::MultiplierKind::Complex => {
                "a complex pair through |mu| = 1 (combination resonance)"
            }
        };
        format!(
            "unstable (instability tongue, no steady response) over {}{} – {}{}: {why}, largest |mu| {:.4}; the nonlinear sweep decides the motion there",
            at(self.omega.0, self.rpm.map(|r| r.0)),
            edge(self.located.0),
            at(self.omega.1, self.rpm.map(|r| r.1)),
            edge(self.located.1),
            self.max_multiplier
        )
    }
}

/// The largest multiplier modulus at `omega`.
pub(super) fn max_multiplier(lin: &Linear, omega: f64) -> f64 {
    lin.floquet(omega).max_modulus
}

/// The speed between `stable` and `unstable` where the largest multiplier
/// modulus passes 1, by bisection to 1e-9 (relative).
fn tongue_edge(lin: &Linear, mut stable: f64, mut unstable: f64) -> f64 {
    while (unstable - stable).abs() > 1e-9 * stable.abs().max(unstable.abs()) {
        let mid = 0.5 * (stable + unstable);
        if max_multiplier(lin, mid) < 1.0 {
            stable = mid;
        } else {
            unstable = mid;
        }
    }
    0.5 * (stable + unstable)
}

/// The contiguous unstable runs of the grid, with located edges.
pub(super) fn tongues(lin: &Linear, study: &Study, rows: &[FrfRow]) -> Vec<Tongue> {
    let scale = study.case.groups.scale.as_ref();
    let mut out = vec![];
    let mut i = 0;
    while i < rows.len() {
        if rows[i].stable() {
            i += 1;
            continue;
        }
        let mut j = i;
        while j + 1 < rows.len() && !rows[j + 1].stable() {
            j += 1;
        }
        let lo = match i {
            0 => (rows[0].omega, false),
            _ => (tongue_edge(lin, rows[i - 1].omega, rows[i].omega), true),
        };
        let hi = match rows.get(j + 1) {
            None => (rows[j].omega, false),
            Some(next) => (tongue_edge(lin, next.omega, rows[j].omega), true),
        };
        let worst = (i..=j)
            .max_by(|a, b| rows[*a].max_multiplier.total_cmp(&rows[*b].max_multiplier))
            .unwrap_or(i);
        let f = lin.floquet(rows[worst].omega);
        let top = f.multipliers.first().copied().unwrap_or([0.0, 0.0]);
        let kind = crate::shooting::MultiplierKind::of(top);
        out.push(Tongue {
            omega: (lo.0, hi.0),
            rpm: scale.map(|s| (s.rpm(lo.0), s.rpm(hi.0))),
            located: (lo.1, hi.1),
            max_multiplier: rows[worst].max_multiplier,
            kind,
        });
        i = j + 1;
    }
    out
}

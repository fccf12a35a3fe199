//! How a figure draws a swept quantity on its x axis. Designers read
//! speeds in rpm and the model's regimes are stated in Omega, so a figure
//! over speed of a study with physical scales has rpm on the bottom
//! (primary) axis and Omega on the top axis; a dimensionless study shows
//! Omega alone, and any other quantity is drawn as it is swept. The choice
//! is made once, here, for every figure over speed (sweeps, maps,
//! continuations, run-ups, frequency responses).

use crate::plot::TopAxis;
use crate::study::Knob;

/// The top-axis label of a figure over speed in rpm.
pub const OMEGA_LABEL: &str = "Omega = w_mesh / w_n";

/// The bottom-axis label of a figure over speed.
pub const RPM_LABEL: &str = "pinion speed (rpm)";

/// The x axis of a figure over a swept quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct XAxis {
    /// Drawn x = swept value times this (rpm per Omega when an Omega sweep
    /// is drawn in rpm, else 1).
    pub factor: f64,
    /// Bottom-axis label with unit.
    pub label: String,
    /// Omega on the top axis when the bottom axis is rpm.
    pub top: Option<TopAxis>,
}

impl XAxis {
    /// The axis for `knob`; `rpm_per_omega`: the study's physical speed
    /// scale, if it has one.
    pub fn of(knob: &Knob, rpm_per_omega: Option<f64>) -> Self {
        let per = rpm_per_omega.filter(|k| k.is_finite() && *k > 0.0);
        match (knob, per) {
            (Knob::Omega, Some(k)) => Self::rpm(k, k),
            (Knob::Rpm, Some(k)) => Self::rpm(1.0, k),
            _ => Self {
                factor: 1.0,
                label: knob.label(),
                top: None,
            },
        }
    }

    /// An rpm axis with Omega on top (`per`: rpm per unit Omega).
    pub fn rpm(factor: f64, per: f64) -> Self {
        Self {
            factor,
            label: RPM_LABEL.into(),
            top: Some(omega_top(per)),
        }
    }

    /// The drawn x of swept value `v`.
    pub fn at(&self, v: f64) -> f64 {
        v * self.factor
    }
}

/// Omega on the top axis of a figure drawn in rpm.
pub fn omega_top(rpm_per_omega: f64) -> TopAxis {
    TopAxis {
        label: OMEGA_LABEL.into(),
        per: rpm_per_omega,
    }
}

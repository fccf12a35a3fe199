//! The accepted Omega range: shared by the validated [`Case`](super::Case)
//! (which checks the Omega of a speed in rpm) and the numeric study keys
//! (`operating.omega`, the `omega` knob), so that neither imports the other.

/// Smallest accepted Omega: below it a mesh period holds more than ~70,000
/// steps of the fastest mode and a point costs minutes (the seed's range
/// starts at 0.0273).
pub const OMEGA_MIN: f64 = 1e-3;
/// Largest accepted Omega.
pub const OMEGA_MAX: f64 = 100.0;

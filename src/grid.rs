//! # Grids and finite numbers
//!
//! Owns the one way the library spaces values (sweep axes, window scans,
//! speed grids) and the one way it turns non-finite numbers into "absent"
//! for result files ([`finite`]), or keeps them in intermediate files
//! ([`any_f64`]).

/// `n` values from `a` to `b`, uniformly spaced; the ends exactly as given
/// (they are validated values). `n = 1` gives `[a]`.
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    spaced(a, b, n, |f| a + f * (b - a))
}

/// `n` values from `a` to `b` (both > 0), geometrically spaced; the ends
/// exactly as given.
pub fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    let (la, lb) = (a.ln(), b.ln());
    spaced(a, b, n, |f| (la + f * (lb - la)).exp())
}

fn spaced(a: f64, b: f64, n: usize, at: impl Fn(f64) -> f64) -> Vec<f64> {
    match n {
        0 => vec![],
        1 => vec![a],
        _ => (0..n)
            .map(|i| {
                if i == 0 {
                    a
                } else if i == n - 1 {
                    b
                } else {
                    at(i as f64 / (n - 1) as f64)
                }
            })
            .collect(),
    }
}

/// `Some(v)` for a finite `v`.
pub fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Serde of an `f64` that may not be finite (`#[serde(with = "any_f64")]`):
/// JSON numbers cannot be `inf` or `NaN`, so those are written as text
/// (`"inf"`, `"-inf"`, `"NaN"`) and read back from it; finite values are
/// plain numbers. For the typed errors that shard files and journals carry.
pub mod any_f64 {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes `v`: a number when finite, else its text.
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.collect_str(v)
        }
    }

    /// Reads a number, or the text of a non-finite one.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Repr {
            Number(f64),
            Text(String),
        }
        match Repr::deserialize(d)? {
            Repr::Number(v) => Ok(v),
            Repr::Text(t) => t
                .parse()
                .map_err(|_| serde::de::Error::custom(format!("`{t}` is not a number"))),
        }
    }
}

/// `x` to `digits` significant digits (at least as many integer digits);
/// `–` when not finite, `0` for zero (of either sign).
pub fn sig(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    let dec = (digits as i32 - 1 - mag).max(0) as usize;
    format!("{x:.dec$}")
}

//! # Grids and finite numbers
//!
//! Owns the one way the library spaces values (sweep axes, window scans,
//! speed grids) and the one way it turns non-finite numbers into "absent"
//! for result files.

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_are_exact_and_interior_uniform() {
        let v = linspace(0.1, 0.7, 4);
        assert_eq!(v[0].to_bits(), 0.1f64.to_bits());
        assert_eq!(v[3].to_bits(), 0.7f64.to_bits());
        assert!((v[1] - 0.3).abs() < 1e-15 && (v[2] - 0.5).abs() < 1e-15);
        let l = logspace(0.01, 10.0, 4);
        assert!((l[1] - 0.1).abs() < 1e-15 && (l[2] - 1.0).abs() < 1e-14);
        assert_eq!(linspace(2.0, 3.0, 1), vec![2.0]);
    }
}

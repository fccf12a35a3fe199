//! Numbers for engineers: thousands separators, rpm to 10 rpm, significant
//! digits, HTML escaping.

/// Thousands separators: 12141.3 -> "12,141".
pub fn thousands(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    let neg = x < 0.0;
    let digits = format!("{:.0}", x.abs());
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    if neg {
        format!("-{out}")
    } else {
        out
    }
}

/// Speed for engineers: nearest 10 rpm above 1,000 rpm, with separators.
pub fn rpm(x: f64) -> String {
    if x.abs() >= 1000.0 {
        thousands((x / 10.0).round() * 10.0)
    } else {
        thousands(x)
    }
}

pub use crate::grid::sig;

/// As [`sig`] with a leading `+` for positive values.
pub fn signed(x: f64, digits: usize) -> String {
    let s = sig(x, digits);
    if x > 0.0 {
        format!("+{s}")
    } else {
        s
    }
}

/// A range of two formatted ends, `a–b` (or `a … b` with `sep`), written
/// once when both ends read the same (a one-point regime).
pub fn span(a: String, b: String, sep: &str) -> String {
    if a == b {
        a
    } else {
        format!("{a}{sep}{b}")
    }
}

/// An optional number, `–` when absent.
pub fn opt(x: Option<f64>, f: impl Fn(f64) -> String) -> String {
    x.map(f).unwrap_or_else(|| "–".into())
}

/// HTML-escaped text.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

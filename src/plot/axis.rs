//! Axis furniture shared by line figures and heat maps: tick labels that
//! read like an engineer writes them (`1,000`, `20,000`, `0.25`), round
//! tick values for colour bars, a second scale on the top axis, and text
//! notes placed at data coordinates.

/// A second scale on the top x axis, proportional to the primary one: the
/// top value is `primary / per` (e.g. rpm on the bottom, Omega on top with
/// `per` the rpm per unit Omega).
#[derive(Debug, Clone, PartialEq)]
pub struct TopAxis {
    /// Axis label with unit.
    pub label: String,
    /// Primary units per top unit (finite, non-zero).
    pub per: f64,
}

/// A text label at a data point (drawn a few pixels up and right of it).
#[derive(Debug, Clone, PartialEq)]
pub struct Note {
    /// Anchor, in data coordinates.
    pub at: (f64, f64),
    /// The text.
    pub text: String,
    /// RGB colour.
    pub color: (u8, u8, u8),
    /// Font size, px.
    pub size: u32,
}

/// `v` written with a comma every three digits (`-12,345`), rounded to a
/// whole number.
pub fn thousands(v: f64) -> String {
    let r = v.round();
    let digits = format!("{:.0}", r.abs());
    let mut out = String::with_capacity(digits.len() + digits.len() / 3 + 1);
    if r < 0.0 {
        out.push('-');
    }
    for (i, ch) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(ch);
    }
    out
}

/// A tick label for `v` on an axis spanning `span`: as many decimals as
/// the tick step needs (plotters puts at most ten ticks on an axis, so the
/// step is at least a tenth of the span), whole numbers with thousands
/// separators, and scientific notation only where more than six decimals
/// would be needed.
pub fn tick_label(v: f64, span: f64) -> String {
    let step = (span / 10.0).abs();
    if !v.is_finite() || !step.is_finite() || step <= 0.0 {
        return format!("{v}");
    }
    let decimals = (-step.log10()).ceil().max(0.0);
    // Ticks are multiples of the step; a value within rounding of zero is
    // zero (no "-0.00").
    let v = if v.abs() < 1e-9 * step { 0.0 } else { v };
    if decimals > 6.0 {
        format!("{v:.1e}")
    } else if decimals == 0.0 {
        thousands(v)
    } else {
        format!("{v:.*}", decimals as usize)
    }
}

/// Round tick values (steps of 1, 2 or 5 times a power of ten) inside
/// `[lo, hi]`, at most about `n` of them.
pub fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let span = hi - lo;
    if !span.is_finite() || span <= 0.0 || n == 0 {
        return vec![];
    }
    let raw = span / n as f64;
    let e = raw.log10().floor() as i32;
    let mag = 10f64.powi(e);
    let m = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|m| m * mag >= raw)
        .unwrap_or(10.0);
    let step = m * mag;
    // k m 10^e, dividing by an exact power of ten for e < 0 so that the
    // values are the nearest doubles to the round decimals (0.6, not
    // 0.6000000000000001).
    let at = |k: i64| {
        let whole = k as f64 * m;
        if e >= 0 {
            whole * mag
        } else {
            whole / 10f64.powi(-e)
        }
    };
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(at).collect()
}

//! Colours: the categorical palette, the sequential and diverging scales
//! of heat maps, and the continuous colour bar that explains a scale.

/// Colour palette (colour-blind friendly, Okabe–Ito).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (0, 0, 0),
    (240, 228, 66),
];

/// Colour of `v` on a sequential scale over `[lo, hi]` (dark blue -> yellow).
pub fn sequential(v: f64, lo: f64, hi: f64) -> (u8, u8, u8) {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let f = if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let x = f * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let t = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + t * (q - p)).round() as u8;
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Colour of `v` on a diverging scale symmetric about 0 over `[-a, a]`
/// (blue negative, white zero, red positive).
pub fn diverging(v: f64, a: f64) -> (u8, u8, u8) {
    let f = if a > 0.0 {
        (v / a).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let mix = |p: f64, q: f64, t: f64| (p + t * (q - p)).round() as u8;
    if f < 0.0 {
        let t = -f;
        (
            mix(247.0, 33.0, t),
            mix(247.0, 102.0, t),
            mix(247.0, 172.0, t),
        )
    } else {
        (
            mix(247.0, 178.0, f),
            mix(247.0, 24.0, f),
            mix(247.0, 43.0, f),
        )
    }
}

/// Which continuous scale a colour bar shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ColourScale {
    /// [`sequential`] over `[lo, hi]`.
    Sequential,
    /// [`diverging`] over `[-a, a]`, `a = max(|lo|, |hi|)`.
    Diverging,
}

/// A continuous colour bar: the scale of a heat map's cells, with round
/// tick values and the quantity's name and unit.
#[derive(Debug, Clone, PartialEq)]
pub struct ColourBar {
    /// Quantity and unit (e.g. "amplitude, dB re 1 um").
    pub label: String,
    /// Value at the bottom of the bar.
    pub lo: f64,
    /// Value at the top of the bar.
    pub hi: f64,
    /// The scale the cells were painted with.
    pub scale: ColourScale,
}

impl ColourBar {
    /// The colour of `v` on this bar's scale (the cells' colour).
    pub fn colour(&self, v: f64) -> (u8, u8, u8) {
        match self.scale {
            ColourScale::Sequential => sequential(v, self.lo, self.hi),
            ColourScale::Diverging => diverging(v, self.lo.abs().max(self.hi.abs())),
        }
    }
}

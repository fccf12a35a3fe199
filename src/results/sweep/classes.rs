//! Motion-class labels in figures: their colours, their legend order and
//! the legend entries of a set of labels.

use crate::sweep::{PointClass, PointOutcome};

/// Colours of periods 1 to 8, by period (blues and violets: the verdict
/// charts' green, amber and purple mean *safe*, *overloaded* and
/// *coexisting*, so no motion class uses them; red is chaos in both
/// languages). Periods above 8 share the last colour.
const PERIOD_COLOURS: [(u8, u8, u8); 9] = [
    (0, 114, 178),   // 1
    (86, 180, 233),  // 2
    (25, 35, 110),   // 3
    (117, 112, 179), // 4
    (158, 202, 225), // 5
    (84, 39, 143),   // 6
    (188, 189, 220), // 7
    (0, 110, 110),   // 8
    (62, 62, 62),    // 9 and above
];

/// Colour of a class label.
pub fn class_colour(label: &str) -> (u8, u8, u8) {
    match label {
        "quasi-periodic" => (140, 81, 10),
        "chaotic" => (213, 40, 40),
        "unresolved" => (170, 170, 170),
        "failed" => (0, 0, 0),
        l => match l
            .strip_prefix("period-")
            .and_then(|n| n.parse::<usize>().ok())
        {
            Some(n) if n >= 1 => PERIOD_COLOURS[(n - 1).min(PERIOD_COLOURS.len() - 1)],
            _ => (255, 255, 255),
        },
    }
}

/// Legend order of class labels.
fn class_rank(label: &str) -> (usize, usize) {
    match label {
        l if l.starts_with("period-") => (0, l[7..].parse().unwrap_or(usize::MAX)),
        "quasi-periodic" => (1, 0),
        "chaotic" => (2, 0),
        "unresolved" => (3, 0),
        _ => (4, 0),
    }
}

pub(super) fn class_label(p: &PointOutcome) -> String {
    PointClass::of(p).to_string()
}

/// Legend entries for class labels; periods above 8 share a colour and so
/// one entry.
pub fn legend_of(labels: impl Iterator<Item = String>) -> Vec<(String, (u8, u8, u8))> {
    let labels: Vec<String> = labels.collect();
    let mut out: Vec<(String, (u8, u8, u8))> = Vec::new();
    for l in sorted_labels(labels.iter()) {
        let high = l
            .strip_prefix("period-")
            .and_then(|n| n.parse::<usize>().ok())
            .is_some_and(|n| n >= PERIOD_COLOURS.len());
        let name = if high {
            format!("period-n, n >= {}", PERIOD_COLOURS.len())
        } else {
            l.clone()
        };
        if !out.iter().any(|(n, _)| *n == name) {
            out.push((name, class_colour(&l)));
        }
    }
    out
}

pub(super) fn sorted_labels<'a>(labels: impl Iterator<Item = &'a String>) -> Vec<String> {
    let mut v: Vec<String> = labels.cloned().collect();
    v.sort_by_key(|l| class_rank(l));
    v.dedup();
    v
}

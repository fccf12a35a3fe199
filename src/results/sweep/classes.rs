//! Motion-class labels in figures: their colours, their legend order and
//! the legend entries of a set of labels.

use crate::sweep::{PointClass, PointOutcome};

/// Colour of a class label.
pub fn class_colour(label: &str) -> (u8, u8, u8) {
    match label {
        "period-1" => (0, 114, 178),
        "period-2" => (0, 158, 115),
        "quasi-periodic" => (230, 159, 0),
        "chaotic" => (213, 40, 40),
        "unresolved" => (150, 150, 150),
        "failed" => (0, 0, 0),
        l if l.starts_with("period-") => (204, 121, 167),
        _ => (86, 180, 233),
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

/// Legend entries for class labels; periods of 3 and more share a colour and
/// so one entry.
pub fn legend_of(labels: impl Iterator<Item = String>) -> Vec<(String, (u8, u8, u8))> {
    let labels: Vec<String> = labels.collect();
    let mut out: Vec<(String, (u8, u8, u8))> = Vec::new();
    for l in sorted_labels(labels.iter()) {
        let high = l
            .strip_prefix("period-")
            .and_then(|n| n.parse::<usize>().ok())
            .is_some_and(|n| n >= 3);
        let name = if high {
            "period-n, n >= 3".to_string()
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

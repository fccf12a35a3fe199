//! The Pareto set of the evaluated robust designs.

use super::RobustScore;

/// The evaluated designs not dominated in (larger window width, smaller
/// worst-case dynamic factor, smaller first centre), feasible ones only,
/// ordered by width (widest first).
pub fn pareto(scores: &[RobustScore]) -> Vec<RobustScore> {
    let feasible: Vec<&RobustScore> = scores.iter().filter(|s| s.feasible).collect();
    let key = |s: &RobustScore| {
        (
            -s.width_rpm,
            s.worst_dynamic_factor,
            s.design.centres.first().copied().unwrap_or(0.0),
        )
    };
    let dominates = |a: &RobustScore, b: &RobustScore| {
        let (ka, kb) = (key(a), key(b));
        ka.0 <= kb.0 && ka.1 <= kb.1 && ka.2 <= kb.2 && ka != kb
    };
    let mut front: Vec<RobustScore> = feasible
        .iter()
        .filter(|s| !feasible.iter().any(|o| dominates(o, s)))
        .map(|s| (*s).clone())
        .collect();
    front.sort_by(|a, b| {
        key(a)
            .partial_cmp(&key(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    front.dedup_by(|a, b| key(a) == key(b));
    front
}

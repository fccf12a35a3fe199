//! Verdicts you can trust, over the seed's whole speed range: the class of
//! at most 2 % of 400 points changes when transient and record are both
//! doubled, and no quasi-periodic point has an LLE above the tolerance.
mod common;

use common::seed;
use gearchaos::classify::MotionClass;
use gearchaos::study::{Knob, Study};
use gearchaos::sweep::{sweep, Axis, Direction, Spacing, Start, SweepSpec};

fn classes(study: &Study) -> Vec<(f64, MotionClass, Option<f64>)> {
    let spec = SweepSpec {
        axis: Axis::new(Knob::Omega, 0.0273, 1.637, 400, Spacing::Lin, &study.case).unwrap(),
        direction: Direction::Up,
        start: Start::Fresh,
    };
    sweep(&study.case, &spec, &|| {})
        .remove(0)
        .points
        .into_iter()
        .map(|p| {
            let p = p.expect("no seed point fails");
            (p.omega, p.class, p.lle)
        })
        .collect()
}

#[test]
fn classes_are_stable_when_transient_and_record_are_doubled() {
    let base = seed(&[]);
    let d = &base.case.solver;
    let doubled = seed(&[
        &format!("solver.settle_periods={}", 2 * d.settle_periods),
        &format!(
            "solver.transient_periods_min={}",
            2 * d.transient_periods_min
        ),
        &format!(
            "solver.transient_periods_max={}",
            2 * d.transient_periods_max
        ),
        // Twice the transient of the decay rule: the square of the factor.
        &format!(
            "solver.settle_factor={:e}",
            d.settle_factor * d.settle_factor
        ),
        &format!("solver.record_periods={}", 2 * d.record_periods),
        &format!("solver.record_periods_max={}", 2 * d.record_periods_max),
    ]);
    let a = classes(&base);
    let b = classes(&doubled);
    let changed: Vec<_> = a
        .iter()
        .zip(&b)
        .filter(|(x, y)| x.1 != y.1)
        .map(|(x, y)| format!("Omega {:.4}: {} -> {}", x.0, x.1, y.1))
        .collect();
    let share = changed.len() as f64 / a.len() as f64;
    println!(
        "{} of {} classes change ({:.1} %): {changed:?}",
        changed.len(),
        a.len(),
        100.0 * share
    );
    assert!(share <= 0.02, "{:.1} % changed: {changed:?}", 100.0 * share);
    let tol = base.case.classify.lle_tolerance;
    for (omega, class, lle) in a.iter().chain(&b) {
        if *class == MotionClass::QuasiPeriodic {
            let l = lle.unwrap();
            assert!(l <= tol, "quasi-periodic at Omega {omega} with LLE {l}");
        }
    }
    // The verdicts cover the seed's known regimes.
    assert!(a.iter().any(|p| p.1 == MotionClass::Chaotic));
    assert!(a.iter().any(|p| p.1 == MotionClass::Periodic(2)));
}

//! One operating point of studies/seed.toml: Omega = 0.5, 300 transient +
//! 200 recorded mesh periods, with the tangent vector (LLE).
//!
//! `cargo bench --bench point` prints the median time; the steps per second
//! follow from the step count printed first.
use criterion::{criterion_group, criterion_main, Criterion};
use gearchaos::analysis::{analyse_point, SolverSettings};
use gearchaos::study::Study;
use std::path::Path;

fn bench_point(c: &mut Criterion) {
    let s = Study::load(Path::new("studies/seed.toml"), &[]).expect("seed study");
    let solver = SolverSettings {
        transient_periods_min: 300,
        transient_periods_max: 300,
        record_periods: 200,
        ..s.case.solver.clone()
    };
    let r = analyse_point(&s.case.groups, 0.5, None, &solver, &s.case.classify).expect("runs");
    eprintln!(
        "seed Omega=0.5: {} steps ({} per period, {} switches), class {}",
        r.steps, r.plan.steps_per_period, r.switches, r.class
    );
    let mut g = c.benchmark_group("point");
    g.sample_size(20);
    g.bench_function("seed_omega_0.5_300+200_lle", |b| {
        b.iter(|| {
            analyse_point(&s.case.groups, 0.5, None, &solver, &s.case.classify).expect("runs")
        })
    });
    let plain = SolverSettings {
        lyapunov: false,
        ..solver.clone()
    };
    g.bench_function("seed_omega_0.5_300+200_no_lle", |b| {
        b.iter(|| analyse_point(&s.case.groups, 0.5, None, &plain, &s.case.classify).expect("runs"))
    });
    g.finish();
}

criterion_group!(benches, bench_point);
criterion_main!(benches);

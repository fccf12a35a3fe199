//! A 10 s start-up of the seed pair from 200 to 12,000 rpm
//! (studies/seed-runup.toml's ramp): wall time of the whole run (per-cycle
//! records, resampling for the Campbell diagram). The step count is printed
//! first; steps per second = steps / median time.
//!
//! `cargo bench --bench runup`
use criterion::{criterion_group, criterion_main, Criterion};
use gearchaos::study::Study;
use gearchaos::sweep::runup::run_gear;
use std::path::Path;

fn bench_runup(c: &mut Criterion) {
    let s = Study::load(Path::new("studies/seed.toml"), &[]).expect("seed study");
    let profile = [(0.0, 200.0), (10.0, 12000.0)];
    let r = run_gear(&s.case, &profile).expect("runs");
    eprintln!(
        "seed 10 s start-up: {} RK4 steps, {} mesh cycles",
        r.steps,
        r.cycles.len()
    );
    let mut g = c.benchmark_group("runup");
    g.sample_size(10);
    g.bench_function("seed_start_up_10s", |b| {
        b.iter(|| run_gear(&s.case, &profile).expect("runs"))
    });
    g.finish();
}

criterion_group!(benches, bench_runup);
criterion_main!(benches);

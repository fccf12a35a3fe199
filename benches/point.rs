//! One operating point of studies/seed.toml: Omega = 0.5 (period-1).
//! * `verdict_shooting`: the default verdict — settle, shooting, Floquet
//!   multipliers (the exact LLE), one pass of the orbit for the load;
//! * `verdict_long_run_300+200`: the earlier method — 300 transient + 200
//!   recorded mesh periods with the tangent vector (Benettin LLE);
//! * the same long run without the tangent;
//! * `spur_sdof_shooting`: the single-degree-of-freedom spur pair
//!   (Kahraman & Singh) at Omega = 0.8, an impacting period-1 orbit,
//!   through the same generic point analysis.
//!
//! `cargo bench --bench point` prints the median times; the steps per
//! second follow from the step counts printed first.
use criterion::{criterion_group, criterion_main, Criterion};
use gearchaos::analysis::{
    analyse, analyse_point, analyse_system, InitialState, Method, SolverSettings,
};
use gearchaos::model::spur_sdof::{SpurParams, SpurSystem};
use gearchaos::model::MeshSystem;
use gearchaos::study::Study;
use std::path::Path;

fn bench_point(c: &mut Criterion) {
    let s = Study::load(Path::new("studies/seed.toml"), &[]).expect("seed study");
    let case = &s.case;
    let shooting = case.solver.clone();
    let long_run = SolverSettings {
        method: Method::LongRun,
        transient_periods_min: 300,
        transient_periods_max: 300,
        record_periods: 200,
        record_periods_max: 200,
        ..case.solver.clone()
    };
    for (name, solver) in [("shooting", &shooting), ("long run", &long_run)] {
        let r = analyse(
            &case.groups,
            0.5,
            &InitialState::Equilibrium,
            solver,
            &case.classify,
            false,
        )
        .expect("runs");
        eprintln!(
            "seed Omega=0.5, {name}: {} steps ({} per period, {} switches), class {}, LLE {:?} ({:?})",
            r.steps,
            r.plan.steps_per_period,
            r.switches,
            r.class,
            r.lle.as_ref().map(|l| l.per_time),
            r.lle_method
        );
    }
    let mut g = c.benchmark_group("point");
    g.sample_size(20);
    g.bench_function("verdict_shooting", |b| {
        b.iter(|| {
            analyse(
                &case.groups,
                0.5,
                &InitialState::Equilibrium,
                &shooting,
                &case.classify,
                false,
            )
            .expect("runs")
        })
    });
    g.bench_function("verdict_long_run_300+200", |b| {
        b.iter(|| {
            analyse(
                &case.groups,
                0.5,
                &InitialState::Equilibrium,
                &long_run,
                &case.classify,
                false,
            )
            .expect("runs")
        })
    });
    let plain = SolverSettings {
        lyapunov: false,
        ..long_run.clone()
    };
    g.bench_function("long_run_300+200_no_lle", |b| {
        b.iter(|| analyse_point(&case.groups, 0.5, None, &plain, &case.classify).expect("runs"))
    });
    let spur = SpurParams {
        zeta: 0.05,
        f_m: 0.1,
        f_e: 0.1,
        kappa: vec![],
        kappa_phase: vec![],
    };
    let sys = SpurSystem::new(&spur, 0.8);
    let defaults = SolverSettings::default();
    let run_spur = || {
        analyse_system(
            &sys,
            sys.static_equilibrium(),
            None,
            &defaults,
            &case.classify,
            false,
        )
        .expect("runs")
    };
    let r = run_spur();
    eprintln!(
        "spur-sdof Omega=0.8: {} steps ({} per period, {} switches), class {}, {}",
        r.steps, r.plan.steps_per_period, r.switches, r.class, r.load.impact_regime
    );
    g.bench_function("spur_sdof_shooting", |b| b.iter(run_spur));
    g.finish();
}

criterion_group!(benches, bench_point);
criterion_main!(benches);

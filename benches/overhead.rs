//! Per-point overhead of a sweep outside the integration: a 2,000-point
//! mesh-damping sweep of the seed pair with 8 RK4 steps per mesh period,
//! no transient and 8 recorded periods, so a point is ~64 steps and the cost
//! of preparing it (applying the swept value to the study, validating,
//! planning) is visible. One thread; median of 5 runs.
//!
//! Prints three figures per point: the whole sweep, the analysis of a point
//! given its groups directly (no study layer), and the bare integration
//! (`trajectory::run`). Overhead of the study layer = sweep - analysis.
//!
//! `cargo bench --bench overhead`
use gearchaos::analysis::analyse_point_with;
use gearchaos::model::GearSystem;
use gearchaos::study::{Knob, Study};
use gearchaos::sweep::{sweep, Axis, Direction, Spacing, Start, SweepSpec};
use gearchaos::trajectory::{run, RunConfig};
use std::path::Path;
use std::time::Instant;

const POINTS: usize = 2000;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time<F: FnMut()>(mut f: F) -> f64 {
    let reps: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    median(reps)
}

fn main() {
    let study = Study::load(
        Path::new("studies/seed.toml"),
        &[
            "solver.min_steps_per_period=8".into(),
            "solver.steps_per_mode=8".into(),
            "solver.min_samples_per_period=4".into(),
            "solver.transient_periods_min=0".into(),
            "solver.transient_periods_max=0".into(),
            "solver.record_periods=8".into(),
            "operating.omega=1.2".into(),
        ],
    )
    .expect("seed study");
    let knob = Knob::resolve("mesh.damping_ratio", &study.case).expect("knob");
    let axis = Axis::new(knob, 0.03, 0.17, POINTS, Spacing::Lin, &study.case).expect("axis");
    let values = axis.values();
    let spec = SweepSpec {
        axis,
        direction: Direction::Up,
        start: Start::Fresh,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let t_sweep = pool.install(|| {
        time(|| {
            let r = sweep(&study.case, &spec, &|| {});
            assert!(r[0].points.iter().all(|p| p.is_ok()));
        })
    });
    let t_analysis = time(|| {
        for &z in &values {
            let mut g = study.case.groups.clone();
            g.zeta_m = z;
            analyse_point_with(
                &g,
                study.case.omega,
                None,
                &study.case.solver,
                &study.case.classify,
                false,
            )
            .expect("point");
        }
    });
    let plan = {
        let sys = GearSystem::new(&study.case.groups, study.case.omega);
        gearchaos::analysis::plan(&sys.modes(), study.case.omega, &study.case.solver)
    };
    let t_run = time(|| {
        for &z in &values {
            let mut g = study.case.groups.clone();
            g.zeta_m = z;
            let sys = GearSystem::new(&g, study.case.omega);
            let cfg = RunConfig {
                t0: 0.0,
                segment: plan.mesh_period,
                steps_per_segment: plan.steps_per_period,
                transient_segments: 0,
                record_segments: plan.record_periods,
                samples_per_segment: 0,
                lyapunov: true,
            };
            run(&sys, sys.static_equilibrium(), &cfg, |_| {}).expect("run");
        }
    });
    let us = |t: f64| 1e6 * t / POINTS as f64;
    println!(
        "{POINTS}-point damping sweep, {} steps/period, {} periods, 1 thread (median of 5):",
        plan.steps_per_period, plan.record_periods
    );
    println!("  whole sweep        {:8.2} us/point", us(t_sweep));
    println!("  analysis of groups {:8.2} us/point", us(t_analysis));
    println!("  bare integration   {:8.2} us/point", us(t_run));
    println!(
        "  study-layer overhead (sweep - analysis) {:.2} us/point; analysis outside integration {:.2} us/point",
        us(t_sweep - t_analysis),
        us(t_analysis - t_run)
    );
}

//! The seed speed study with 400 Omega points (0.0273 to 1.637), 300
//! transient + 200 recorded mesh periods, LLE at every point; on 1 and 2
//! threads. Prints the median wall time of 3 runs each, the speed-up, points
//! per second and integration steps per second.
//!
//! `cargo bench --bench sweep`
use gearchaos::study::{Knob, Study};
use gearchaos::sweep::{sweep, Axis, Direction, Spacing, Start, SweepSpec};
use std::path::Path;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let study = Study::load(
        Path::new("studies/seed.toml"),
        &[
            "solver.transient_periods_min=300".into(),
            "solver.transient_periods_max=300".into(),
            "solver.record_periods=200".into(),
        ],
    )
    .expect("seed study");
    let reps = 3;
    for (label, direction, start) in [
        (
            "fresh, up (parallel over points)",
            Direction::Up,
            Start::Fresh,
        ),
        (
            "continue, both (parallel over the 2 directions)",
            Direction::Both,
            Start::Continue,
        ),
    ] {
        let axis =
            Axis::new(Knob::Omega, 0.0273, 1.637, 400, Spacing::Lin, &study.case).expect("axis");
        let spec = SweepSpec {
            axis,
            direction,
            start,
        };
        let mut medians = vec![];
        let mut steps = 0;
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            let times: Vec<f64> = (0..reps)
                .map(|_| {
                    let t = Instant::now();
                    let runs = pool.install(|| sweep(&study.case, &spec, &|| {}));
                    steps = runs
                        .iter()
                        .flat_map(|r| r.points.iter())
                        .filter_map(|p| p.as_ref().ok())
                        .map(|p| p.steps)
                        .sum::<u64>();
                    t.elapsed().as_secs_f64()
                })
                .collect();
            let m = median(times.clone());
            let n = runs_points(&spec);
            println!(
                "{label}: {threads} thread(s): median {m:.2} s of {times:.2?}; {:.0} points/s; {:.2e} steps/s ({steps} steps)",
                n as f64 / m,
                steps as f64 / m
            );
            medians.push(m);
        }
        println!(
            "{label}: speed-up 2 threads / 1 thread = {:.2}x\n",
            medians[0] / medians[1]
        );
    }
}

fn runs_points(spec: &SweepSpec) -> usize {
    spec.size()
}

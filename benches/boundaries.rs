//! One design-boundary curve of 200 points: the fold curve of the seed
//! pair through its fold at 6,107 rpm (b = 0.11 mm) in Omega x half
//! backlash (studies/seed-boundaries.toml), and the spur pair's fold curve
//! in Omega x damping (studies/spur-sdof-boundaries.toml, steps at most
//! 1/200 of the box so that 200 points stay inside it). The one-parameter
//! continuation that finds the start runs once, outside the timing. The
//! RK4 step count of one curve is printed first.
//!
//! `cargo bench --bench boundaries`
use criterion::{criterion_group, criterion_main, Criterion};
use gearchaos::continuation::{BifurcationKind, CurveSettings, ModelBifurcation};
use gearchaos::study::case_model::plane;
use gearchaos::study::Study;
use gearchaos::sweep::boundaries::BoundariesSpec;
use gearchaos::sweep::continuation::continue_case;
use std::path::Path;

/// The study, its spec and its located fold nearest `near` (first
/// parameter).
fn start(file: &str, near: f64) -> (Study, BoundariesSpec, ModelBifurcation, usize) {
    let s = Study::load(Path::new(file), &[]).expect("study");
    let spec = BoundariesSpec::from_study(&s)
        .expect("valid")
        .expect("[boundaries]");
    let (branches, _) = continue_case(&s.case, &spec.continuation(), &|| {});
    let (bif, period) = branches
        .iter()
        .flat_map(|b| {
            b.branch
                .bifurcations
                .iter()
                .map(move |f| (f.clone(), b.branch.period))
        })
        .filter(|(f, _)| f.kind == BifurcationKind::Fold && f.located)
        .min_by(|a, b| (a.0.p - near).abs().total_cmp(&(b.0.p - near).abs()))
        .expect("a fold");
    (s, spec, bif, period)
}

fn bench_curves(c: &mut Criterion) {
    let mut g = c.benchmark_group("boundaries");
    g.sample_size(10);
    for (name, file, near, direction, ds_max) in [
        (
            "seed_fold_curve_200_points",
            "studies/seed-boundaries.toml",
            0.8235,
            1.0,
            0.02,
        ),
        (
            "spur_fold_curve_200_points",
            "studies/spur-sdof-boundaries.toml",
            0.585,
            1.0,
            0.005,
        ),
    ] {
        let (s, spec, bif, period) = start(file, near);
        let pl = plane(&s.case, spec.param, spec.second);
        let mut settings =
            CurveSettings::for_box((spec.from, spec.to), (spec.second_from, spec.second_to));
        settings.max_steps = 200;
        settings.ds_max = ds_max;
        let curve = |settings: &CurveSettings| {
            pl.curve(&bif, spec.second_at, period, direction, settings)
                .expect("a curve")
        };
        let one = curve(&settings);
        eprintln!(
            "{name}: {} points, {} RK4 steps, end: {}",
            one.points.len(),
            one.rk4_steps,
            one.end
        );
        g.bench_function(name, |b| b.iter(|| curve(&settings)));
    }
    g.finish();
}

criterion_group!(benches, bench_curves);
criterion_main!(benches);

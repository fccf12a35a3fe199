//! The robust design loop (issue 24): one robust design evaluation of
//! `studies/design-seed-robust.toml` (its 12 scenarios, 6 starts, 18 speeds)
//! with its checks run on demand (`evaluate_robust`, the method in use) and
//! with every check of the grid run (`run_scenario` for each scenario, then
//! `score_runs`: every check, as an evaluation ran before issue 24), and the whole study through the
//! command line (`gearchaos run`, search, re-verification, margins, worst
//! case, nominal design, report). Medians of 3 runs (the full grid: one
//! run, it takes minutes); the machine is shared, so compare the ratios.
//!
//! `cargo bench --bench robust`; `GEARCHAOS_BASE=/path/to/older/gearchaos
//! cargo bench --bench robust` also times an older build's whole study in the
//! same run.
use gearchaos::optimise::robust::{
    evaluate_robust, run_scenario, score_runs, RobustDesign, RobustPlan, RobustScore,
};
use gearchaos::optimise::OptimiseSpec;
use gearchaos::study::Study;
use rayon::prelude::*;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

const STUDY: &str = "studies/design-seed-robust.toml";

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut out = None;
    let t: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            out = Some(f());
            t.elapsed().as_secs_f64()
        })
        .collect();
    (median(t), out.expect("one run"))
}

/// The whole study with executable `exe` into a fresh folder, seconds.
fn whole_study(exe: &str) -> f64 {
    let out = std::env::temp_dir().join(format!("gearchaos-bench-robust-{}", std::process::id()));
    let t = Instant::now();
    let status = Command::new(exe)
        .args(["run", STUDY, "--quiet", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .expect("gearchaos runs");
    let s = t.elapsed().as_secs_f64();
    assert!(status.success(), "{exe} run {STUDY}: {status}");
    std::fs::remove_dir_all(&out).expect("remove the bench's own folder");
    s
}

fn main() {
    let study = Study::load(Path::new(STUDY), &[]).expect("the bundled study");
    let spec = OptimiseSpec::from_study(&study)
        .expect("valid")
        .expect("an optimise study");
    let r = spec.robust.as_ref().expect("a robust study");
    let vars = &spec.space.vars;
    let limit = spec.objective.max_dynamic_factor;
    // The band the study recommends (it fails at 4,000 rpm: the required
    // window's speeds decide) and one that holds the lower window.
    for centre in [700.0, 464.0] {
        let d = RobustDesign {
            centres: vec![centre],
            widths: vec![40.0],
        };
        let (lazy_s, lazy) = time(3, || {
            evaluate_robust(&study.case, vars, r, limit, &d, 1, &r.starts)
        });
        // Every check of the grid: one run (it takes minutes).
        let (full_s, full) = time(1, || {
            let plan = RobustPlan::new(vars, r, &d, 1, &r.starts);
            // In parallel over scenarios, as the evaluation before ran them.
            let per: Vec<_> = (0..plan.scenarios.len())
                .into_par_iter()
                .with_max_len(1)
                .map(|s| run_scenario(&study.case, vars, r, &plan, s))
                .collect();
            score_runs(&study.case, vars, r, limit, &d, &plan, &per)
        });
        let same = RobustScore {
            analyses: full.analyses,
            ..lazy.clone()
        } == full;
        println!(
            "one design (band centre {centre} um): on demand {lazy_s:.2} s ({} analyses), full grid {full_s:.2} s ({} analyses): {:.1}x, same score: {same}",
            lazy.analyses,
            full.analyses,
            full_s / lazy_s
        );
    }
    let (new_s, ()) = time(3, || {
        whole_study(env!("CARGO_BIN_EXE_gearchaos"));
    });
    println!("whole study `gearchaos run {STUDY}`: {new_s:.1} s (median of 3)");
    if let Ok(base) = std::env::var("GEARCHAOS_BASE") {
        let (base_s, ()) = time(1, || {
            whole_study(&base);
        });
        println!(
            "  the build at {base}: {base_s:.1} s (one run): {:.1}x",
            base_s / new_s
        );
    }
}

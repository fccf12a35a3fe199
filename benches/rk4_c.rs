//! One RK4 step with the tangent vector: the library's integrator
//! (`trajectory::run` with `lyapunov = true`, switch location included, no
//! observer) against a hand-written C loop of the same model
//! (`benches/c/helical_rk4.c`: fixed step, no switch location, forcing
//! tabulated), compiled by this bench with the system's C compiler (`CC`,
//! else `cc`) at `-O2`.
//!
//! `cargo bench --bench rk4_c` prints, for the seed pair at Omega 0.5
//! (permanent contact) and 1.5 (chaotic, with impacts), the median time per
//! step of each over 7 runs of 200 mesh periods at 256 steps per period,
//! their ratio, and both LLEs (the same motion: the C loop's fixed steps
//! agree with the located switches to the accuracy of the step). Without a
//! C compiler it says so and times the library alone.
use gearchaos::model::{GearSystem, MeshDamping};
use gearchaos::study::Study;
use gearchaos::trajectory::{run, RunConfig};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const STEPS: usize = 256;
const PERIODS: usize = 200;
const REPEATS: usize = 7;

/// The C loop, compiled into the target folder; None without a compiler.
fn compile_c() -> Option<PathBuf> {
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-helical-rk4");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/c/helical_rk4.c");
    let ok = Command::new(&cc)
        .args(["-O2", "-o"])
        .arg(&out)
        .arg(&src)
        .arg("-lm")
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !ok {
        eprintln!(
            "rk4_c: `{cc}` could not compile {}: timing the library alone",
            src.display()
        );
    }
    ok.then_some(out)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let study = Study::load(Path::new("studies/seed.toml"), &[]).expect("seed study");
    let g = &study.case.groups;
    assert_eq!(
        g.mesh_damping,
        MeshDamping::Always,
        "the C loop damps in the gap too"
    );
    assert!(
        g.kappa_cos.len() <= 2 && g.kappa_sin.len() <= 2,
        "the C loop takes two stiffness harmonics"
    );
    let c_loop = compile_c();
    let harmonic = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(0.0);
    for omega in [0.5, 1.5] {
        let sys = GearSystem::new(g, omega);
        let cfg = RunConfig {
            t0: 0.0,
            segment: sys.mesh_period(),
            steps_per_segment: STEPS,
            transient_segments: 0,
            record_segments: PERIODS,
            samples_per_segment: 0,
            lyapunov: true,
        };
        let x0 = sys.static_equilibrium();
        let mut per_step = vec![];
        let mut lle = f64::NAN;
        let mut switches = 0;
        for _ in 0..REPEATS {
            let t = Instant::now();
            let out = run(&sys, x0, &cfg, |_| {}).expect("runs");
            per_step.push(t.elapsed().as_secs_f64() * 1e9 / out.steps as f64);
            lle = out.lle.map_or(f64::NAN, |l| l.per_time);
            switches = out.switches;
        }
        let rust = median(per_step);
        print!("Omega {omega}: library {rust:.1} ns/step (LLE {lle:+.5}, {switches} switches)");
        if let Some(bin) = &c_loop {
            let mut args: Vec<String> = vec![g.cc, g.cs, g.mu[0], g.mu[1]]
                .into_iter()
                .chain(g.r)
                .chain(g.zeta_b)
                .chain([g.zeta_m, g.f_m, g.e_0, g.e_a, g.phase])
                .chain([harmonic(&g.kappa_cos, 0), harmonic(&g.kappa_cos, 1)])
                .chain([harmonic(&g.kappa_sin, 0), harmonic(&g.kappa_sin, 1)])
                .chain([omega])
                .map(|x| format!("{x:e}"))
                .collect();
            args.extend([STEPS, PERIODS, REPEATS].map(|n| n.to_string()));
            let o = Command::new(bin)
                .args(&args)
                .output()
                .expect("the C loop runs");
            let text = String::from_utf8_lossy(&o.stdout);
            let mut f = text
                .split_whitespace()
                .map(|s| s.parse::<f64>().unwrap_or(f64::NAN));
            let (c, c_lle) = (f.next().unwrap_or(f64::NAN), f.next().unwrap_or(f64::NAN));
            print!(
                "; C loop {c:.1} ns/step (LLE {c_lle:+.5}); ratio library / C {:.2}",
                rust / c
            );
        }
        println!();
    }
}

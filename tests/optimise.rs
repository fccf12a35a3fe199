//! The design optimiser: the search on synthetic objectives with known optima
//! (same interface as the gear problem), window extraction, an end-to-end
//! optimisation whose best design re-simulates to its reported cost, and bad
//! bounds.
use gearchaos::app::load;
use gearchaos::optimise::search::{search, Objective, Phase, SearchSettings, StopReason};
use gearchaos::optimise::{
    evaluate_design, search_designs, stable_intervals, verify, windows, DesignSpace, DesignVar,
};
use gearchaos::optimise::{OptimiseSpec, Status};
use gearchaos::results::optimise::write_optimise;
use gearchaos::study::{Knob, Study};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Shifted {
    centre: Vec<f64>,
    calls: AtomicUsize,
}

impl Objective for Shifted {
    type Detail = ();
    fn dim(&self) -> usize {
        self.centre.len()
    }
    fn evaluate(&self, u: &[f64]) -> (f64, ()) {
        self.calls.fetch_add(1, Ordering::SeqCst);
        (
            u.iter()
                .zip(&self.centre)
                .map(|(a, b)| (a - b).powi(2))
                .sum(),
            (),
        )
    }
}

/// Rastrigin on [0, 1]^2 mapped to [-2.56, 2.56]^2, shifted: many local minima.
struct Rough;

impl Objective for Rough {
    type Detail = ();
    fn dim(&self) -> usize {
        2
    }
    fn evaluate(&self, u: &[f64]) -> (f64, ()) {
        let c = [0.62, 0.37];
        let v = u
            .iter()
            .zip(c)
            .map(|(x, c)| {
                let z = 5.12 * (x - c);
                z * z - 10.0 * (2.0 * std::f64::consts::PI * z).cos() + 10.0
            })
            .sum();
        (v, ())
    }
}

fn settings(budget: usize, seed: u64) -> SearchSettings {
    SearchSettings {
        budget,
        seed,
        particles: 12,
        global_fraction: 0.75,
        fill_budget: false,
    }
}

#[test]
fn finds_the_optimum_of_a_smooth_synthetic_objective_within_budget() {
    let obj = Shifted {
        centre: vec![0.3, 0.7, 0.55],
        calls: AtomicUsize::new(0),
    };
    let r = search(&obj, &settings(300, 7), &|| {}).unwrap();
    for (u, c) in r.best_u.iter().zip(&obj.centre) {
        assert!(
            (u - c).abs() < 0.01,
            "best {:?} vs {:?}",
            r.best_u,
            obj.centre
        );
    }
    assert!(
        r.history.len() <= 300,
        "{} evaluations over the budget",
        r.history.len()
    );
    assert_eq!(
        obj.calls.load(Ordering::SeqCst),
        r.history.len(),
        "cache: one call per distinct point"
    );
    assert!(r.history.iter().any(|e| e.phase == Phase::Local));
    assert!(
        r.history
            .iter()
            .all(|e| e.u.iter().all(|x| (0.0..=1.0).contains(x))),
        "left the box"
    );
    // argmin's termination status of both stages is recorded.
    let global = r.termination.global.as_ref().expect("the swarm ran");
    assert_eq!(global.status, StopReason::MaxItersReached);
    assert_eq!(global.text, "Maximum number of iterations reached");
    assert!(global.iterations > 0);
    let local = r.termination.local.as_ref().expect("the polish ran");
    assert!(
        matches!(
            local.status,
            StopReason::MaxItersReached | StopReason::SolverConverged
        ),
        "{local}"
    );
    assert!(!local.text.is_empty());
}

#[test]
fn finds_the_global_minimum_of_a_rough_objective() {
    let r = search(&Rough, &settings(400, 3), &|| {}).unwrap();
    assert!(
        r.best_cost < 0.5,
        "best cost {} at {:?}",
        r.best_cost,
        r.best_u
    );
    assert!((r.best_u[0] - 0.62).abs() < 0.02 && (r.best_u[1] - 0.37).abs() < 0.02);
}

#[test]
fn the_search_is_deterministic_for_a_seed() {
    let a = search(&Rough, &settings(120, 11), &|| {}).unwrap();
    let b = search(&Rough, &settings(120, 11), &|| {}).unwrap();
    let ka: Vec<Vec<u64>> = a
        .history
        .iter()
        .map(|e| e.u.iter().map(|x| x.to_bits()).collect())
        .collect();
    let kb: Vec<Vec<u64>> = b
        .history
        .iter()
        .map(|e| e.u.iter().map(|x| x.to_bits()).collect())
        .collect();
    assert_eq!(ka, kb);
    let c = search(&Rough, &settings(120, 12), &|| {}).unwrap();
    assert_ne!(
        ka[0],
        c.history[0]
            .u
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>()
    );
}

#[test]
fn stable_intervals_of_a_synthetic_grid() {
    let xs: Vec<f64> = (0..10).map(|i| i as f64 * 0.1).collect();
    let st = [
        false, true, true, true, false, false, true, true, false, true,
    ];
    let iv = stable_intervals(&xs, &st, Some(0.25));
    assert_eq!(iv.len(), 3);
    assert!(
        (iv[0].from - 0.1).abs() < 1e-12 && (iv[0].to - 0.3).abs() < 1e-12 && iv[0].points == 3
    );
    assert!((iv[0].margin.unwrap() - 0.05).abs() < 1e-12);
    assert!(iv[1].margin.is_none());
    assert!((iv[2].from - 0.9).abs() < 1e-12 && iv[2].points == 1);
    assert!((iv[0].resolution - 0.1).abs() < 1e-12);
    assert!(stable_intervals(&xs, &[false; 10], None).is_empty());
}

#[test]
fn design_space_maps_the_unit_box_and_back() {
    let space = DesignSpace {
        vars: vec![
            DesignVar {
                knob: Knob::by_name("mesh.half_backlash_mm").unwrap(),
                min: 0.01,
                max: 0.2,
                band: None,
            },
            DesignVar {
                knob: Knob::by_name("mesh.damping_ratio").unwrap(),
                min: 0.05,
                max: 0.05,
                band: None,
            },
        ],
        speed_range_rpm: (1000.0, 9000.0),
        window_width_rpm: (2000.0, 4000.0),
        speeds: 4,
    };
    assert_eq!(
        space.dim(),
        3,
        "the fixed damping is not a search dimension"
    );
    let d = space.design(&[0.5, 1.0, 0.0]);
    assert!((d.values[0] - 0.105).abs() < 1e-12 && (d.values[1] - 0.05).abs() < 1e-15);
    assert!((d.rpm_hi - 9000.0).abs() < 1e-9 && (d.rpm_hi - d.rpm_lo - 2000.0).abs() < 1e-9);
    let u = space.unit(&d);
    assert!(
        u.iter()
            .zip([0.5, 1.0, 0.0])
            .all(|(a, b)| (a - b).abs() < 1e-12),
        "{u:?}"
    );
}

fn small_study() -> (Study, OptimiseSpec) {
    let o: Vec<String> = [
        "optimise.budget=10",
        "optimise.particles=4",
        "optimise.speeds=3",
        "optimise.window_points=3",
        "optimise.speed_scan_points=4",
        "solver.record_periods=24",
        "solver.transient_periods_max=60",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let study = Study::load(Path::new("studies/design-seed.toml"), &o).unwrap();
    let spec = OptimiseSpec::from_study(&study).unwrap().unwrap();
    (study, spec)
}

#[test]
fn end_to_end_best_design_resimulates_to_its_reported_objective() {
    let (study, mut spec) = small_study();
    spec.map_points = (2, 2);
    let r = search_designs(&study.case, &spec, &|| {}, None).unwrap();
    assert!(!r.history.is_empty() && r.history.len() <= 10);
    let best = &r.best_detail;
    assert!(r.history.iter().all(|e| e.cost >= best.objective));
    let (a, b) = spec.space.speed_range_rpm;
    assert!(best.design.rpm_lo >= a - 1e-9 && best.design.rpm_hi <= b + 1e-9);
    for (v, x) in spec.space.vars.iter().zip(&best.design.values) {
        assert!(
            *x >= v.min && *x <= v.max,
            "{} = {x} outside its box",
            v.key()
        );
    }
    let again = evaluate_design(&study.case, &spec.space, &spec.objective, &best.design);
    assert_eq!(
        again.objective.to_bits(),
        best.objective.to_bits(),
        "re-simulation differs"
    );

    let verification = verify(&study.case, &spec, &best.design);
    assert_eq!(verification.speeds, 6);
    let evaluated: Vec<_> = r.history.iter().map(|e| e.detail.clone()).collect();
    let win = windows(&study.case, &spec, &best.design, &evaluated, &|| {});
    assert_eq!(win.evaluated.len(), 2);
    assert_eq!(
        win.evaluated[0].stable_designs,
        evaluated.iter().filter(|s| s.stable).count()
    );
    assert_eq!(win.variables.len(), 2);
    let dir = tempfile::tempdir().unwrap();
    let report = write_optimise(dir.path(), &study, &spec, &r, verification, &win).unwrap();
    assert_eq!(
        report.resimulated_objective.to_bits(),
        best.objective.to_bits()
    );
    for f in [
        "history.csv",
        "best.json",
        "windows.json",
        "convergence.svg",
        "convergence.png",
        "designs_map.svg",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    let hist = std::fs::read_to_string(dir.path().join("history.csv")).unwrap();
    assert_eq!(hist.lines().count(), 1 + r.history.len());
    let best_json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("best.json")).unwrap())
            .unwrap();
    let reported = best_json["scored"]["objective"].as_f64().unwrap();
    assert!((reported - again.objective).abs() <= 1e-12 * reported.abs().max(1.0));
    // How argmin ended the search is recorded next to the evaluations.
    let termination = &best_json["termination"];
    assert!(
        termination["global"]["text"].is_string() && termination["global"]["iterations"].is_u64(),
        "{termination}"
    );
    // A window reported as stable must have passed its re-verification.
    for v in &win.variables {
        for iv in &v.intervals {
            assert_eq!(
                iv.status == Status::Verified,
                iv.checks.iter().all(|c| c.passed)
            );
        }
    }
}

fn opt_error(extra: &[&str]) -> String {
    let o: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    let o: Vec<_> = o
        .iter()
        .map(|s| gearchaos::study::Override::parse(s).unwrap())
        .collect();
    match load(Path::new("studies/design-seed.toml"), &o) {
        Ok(_) => panic!("accepted {extra:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_bounds_are_rejected_with_the_key_and_range() {
    let src = std::fs::read_to_string("studies/design-seed.toml").unwrap();
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy("studies/seed.toml", dir.path().join("seed.toml")).unwrap();
    let write = |text: String| {
        let p = dir.path().join("bad.toml");
        std::fs::write(&p, text).unwrap();
        load(&p, &[]).map(|_| ()).unwrap_err().to_string()
    };
    let e = write(src.replacen("min = 0.01\nmax = 0.20", "min = 0.20\nmax = 0.01", 1));
    assert!(
        e.contains("optimise.variable[0]") && e.contains("min <= max"),
        "{e}"
    );
    let e = write(src.replacen("min = 0.03\nmax = 0.17", "min = -0.1\nmax = 0.17", 1));
    assert!(
        e.contains("optimise.variable[1]")
            && e.contains("mesh.damping_ratio")
            && e.contains("accepted"),
        "{e}"
    );
    let e = write(src.replacen("key = \"damping\"", "key = \"omega\"", 1));
    assert!(
        e.contains("optimise.variable[1]") && e.contains("speed"),
        "{e}"
    );
    let e = write(src.replacen(
        "window_width_rpm = [6000, 6000]",
        "window_width_rpm = [6000, 20000]",
        1,
    ));
    assert!(
        e.contains("optimise.window_width_rpm") && e.contains("accepted"),
        "{e}"
    );
    let e = write(src.replacen(
        "speed_range_rpm = [203, 12141]",
        "speed_range_rpm = [12141, 203]",
        1,
    ));
    assert!(
        e.contains("optimise.speed_range_rpm") && e.contains("min < max"),
        "{e}"
    );
    let e = opt_error(&["optimise.budget=0"]);
    assert!(
        e.contains("optimise.budget") && e.contains("1 <= value"),
        "{e}"
    );
    let e = opt_error(&["optimise.constraints.max_dynamic_factor=-2"]);
    assert!(e.contains("optimise.constraints.max_dynamic_factor"), "{e}");
}

/// A 3-D Rosenbrock valley on the box (slow for Nelder–Mead).
struct Valley;

impl Objective for Valley {
    type Detail = ();
    fn dim(&self) -> usize {
        3
    }
    fn evaluate(&self, u: &[f64]) -> (f64, ()) {
        let x: Vec<f64> = u.iter().map(|v| 4.0 * v - 2.0).collect();
        let v = (0..2)
            .map(|i| 100.0 * (x[i + 1] - x[i] * x[i]).powi(2) + (1.0 - x[i]).powi(2))
            .sum();
        (v, ())
    }
}

/// With `fill_budget` the polish restarts from the best point while it
/// stops at its iteration cap, so the whole budget is spent (a
/// calibration's 80 evaluations, 3 unknowns: the cap alone leaves a
/// quarter unused) and the answer is no worse; never more than the budget.
#[test]
fn fill_budget_spends_the_whole_budget_and_no_more() {
    let (mut plain, mut fill) = (settings(80, 1), settings(80, 1));
    plain.particles = 8;
    plain.global_fraction = 0.4;
    fill.particles = 8;
    fill.global_fraction = 0.4;
    fill.fill_budget = true;
    let a = search(&Valley, &plain, &|| {}).unwrap();
    let b = search(&Valley, &fill, &|| {}).unwrap();
    assert!(a.history.len() < 80, "the cap alone: {}", a.history.len());
    let converged = b
        .termination
        .local
        .as_ref()
        .is_some_and(|l| l.status == StopReason::SolverConverged);
    assert!(
        b.history.len() <= 80 && (b.history.len() >= 80 - 4 || converged),
        "{} evaluations, {:?}",
        b.history.len(),
        b.termination
    );
    assert!(b.history.len() > a.history.len());
    assert!(
        b.best_cost <= a.best_cost,
        "{} vs {}",
        b.best_cost,
        a.best_cost
    );
}

//! Basins of attraction against a brute-force grid (forced Duffing double
//! well with two coexisting period-1 orbits) and on the seed pair where
//! run-up and run-down differ.

use gearchaos::basins::{end_states, group, EndState, DEFAULT_TOLERANCE};
use gearchaos::classify::{ClassifySettings, MotionClass};
use gearchaos::ode::{OdeSystem, State};
use gearchaos::study::Study;
use gearchaos::sweep::basins::{point_basins, BasinSpec, StartKind};
use gearchaos::trajectory::RunConfig;
use nalgebra::{SMatrix, SVector};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;

/// x'' + d x' - x + x^3 = g cos(w t): the forced double well.
struct DoubleWell {
    d: f64,
    g: f64,
    w: f64,
}

impl OdeSystem<2> for DoubleWell {
    type Forcing = f64;
    fn forcing(&self, t: f64) -> f64 {
        self.g * (self.w * t).cos()
    }
    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * PI / self.w)
    }
    fn rhs(&self, f: &f64, x: &State<2>) -> State<2> {
        SVector::from([x[1], f - self.d * x[1] + x[0] - x[0].powi(3)])
    }
    fn jacobian(&self, _f: &f64, x: &State<2>) -> SMatrix<f64, 2, 2> {
        SMatrix::<f64, 2, 2>::new(0.0, 1.0, 1.0 - 3.0 * x[0] * x[0], -self.d)
    }
}

// d = 0.25, g = 0.2, w = 1.2: one stable period-1 orbit in each well.
const SYS: DoubleWell = DoubleWell {
    d: 0.25,
    g: 0.2,
    w: 1.2,
};

fn cfg() -> RunConfig {
    RunConfig {
        t0: 0.0,
        segment: 2.0 * PI / SYS.w,
        steps_per_segment: 64,
        transient_segments: 150,
        record_segments: 32,
        samples_per_segment: 0,
        lyapunov: true,
    }
}

fn settings() -> ClassifySettings {
    ClassifySettings {
        max_period: 16,
        poincare_tolerance: 1e-4,
        lle_tolerance: 1e-3,
        zero_one_threshold: 0.5,
        broadband_threshold: 0.5,
        curve_order_fraction: 0.9,
    }
}

/// The box of starts: x in [-1.5, 1.5], v in [-1, 1].
fn in_box(u: f64, v: f64) -> State<2> {
    SVector::from([-1.5 + 3.0 * u, -1.0 + 2.0 * v])
}

/// Which well an end state's orbit lies in: the grouping criterion of the
/// brute-force grid, written independently of `basins::group`.
fn well(e: &EndState<2>) -> i32 {
    assert_eq!(e.class, Some(MotionClass::Periodic(1)), "{:?}", e.class);
    if e.poincare[0][0] < 0.0 {
        -1
    } else {
        1
    }
}

#[test]
fn double_well_basin_fractions_match_a_brute_force_grid() {
    // Brute force: a 40 x 40 grid of starts (cell centres).
    let n = 40;
    let grid: Vec<State<2>> = (0..n * n)
        .map(|k| {
            in_box(
                ((k / n) as f64 + 0.5) / n as f64,
                ((k % n) as f64 + 0.5) / n as f64,
            )
        })
        .collect();
    let ends = end_states(&SYS, &grid, &cfg(), &settings());
    let left = ends.iter().filter(|e| well(e) < 0).count() as f64 / ends.len() as f64;
    // The grouping finds exactly the grid's two attractors, member for member.
    let g = group(&ends, DEFAULT_TOLERANCE);
    assert_eq!(g.len(), 2, "{g:?}");
    for a in &g {
        let w = well(&ends[a.members[0]]);
        assert!(a.members.iter().all(|&m| well(&ends[m]) == w));
    }
    assert!(left > 0.3 && left < 0.7, "{left}");

    // 400 seeded random starts: the fractions agree within the sampling
    // error (3 standard errors).
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let starts: Vec<State<2>> = (0..400)
        .map(|_| in_box(rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)))
        .collect();
    let ends_r = end_states(&SYS, &starts, &cfg(), &settings());
    let g_r = group(&ends_r, DEFAULT_TOLERANCE);
    assert_eq!(g_r.len(), 2);
    let a_left = g_r
        .iter()
        .find(|a| well(&ends_r[a.members[0]]) < 0)
        .unwrap();
    let sigma = a_left.standard_error(400);
    assert!(
        (a_left.fraction - left).abs() <= 3.0 * sigma + 1.0 / n as f64,
        "random {} vs grid {left} (sigma {sigma})",
        a_left.fraction
    );
    // The same orbit as the grid's (its Poincaré point within tolerance).
    let grid_left = g.iter().find(|a| well(&ends[a.members[0]]) < 0).unwrap();
    let (p, q) = (
        ends[grid_left.members[0]].poincare[0],
        ends_r[a_left.members[0]].poincare[0],
    );
    assert!((p - q).amax() < 1e-6, "{p} {q}");
    // Deterministic: the same starts give the same grouping.
    assert_eq!(
        group(
            &end_states(&SYS, &starts, &cfg(), &settings()),
            DEFAULT_TOLERANCE
        ),
        g_r
    );
}

#[test]
fn the_seed_pair_at_a_hysteresis_speed_has_both_attractors() {
    // At Omega = 0.814 (6,040 rpm) the seed speed sweep is chaotic on
    // run-up and period-1 on run-down (README): the basin study must find
    // both, the run-up continuation on the chaotic one and the run-down on
    // the periodic one.
    let src = include_str!("../studies/seed.toml").replace("omega = 0.5", "omega = 0.814");
    let study = Study::from_source(&src, "seed.toml", &[]).unwrap();
    let spec = BasinSpec {
        random_starts: 12,
        ..BasinSpec::default()
    };
    let b = point_basins(&study.case, &spec);
    assert_eq!(b.starts.len(), spec.starts());
    let class_of = |k: StartKind| {
        let s = b.starts.iter().find(|s| s.kind == k).unwrap();
        b.attractors[s.attractor].class
    };
    assert_eq!(class_of(StartKind::RunUp).to_string(), "chaotic");
    assert!(class_of(StartKind::RunDown).is_periodic());
    let total: f64 = b.attractors.iter().map(|a| a.fraction).sum();
    assert!((total - 1.0).abs() < 1e-12);
    assert!(b.bad_fraction(None) > 0.0 && b.bad_fraction(None) < 1.0);
    // The same spec gives the same answer (seeded starts, ordered results).
    assert_eq!(point_basins(&study.case, &spec), b);
}

#[test]
fn basins_command_writes_its_files_and_refuses_bad_options() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b");
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_gearchaos"))
            .args(["basins", "studies/seed.toml", "--quiet", "--out"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    let o = run(&[
        "--omega",
        "0.822",
        "--starts",
        "6",
        "--max-dynamic-factor",
        "6",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("attractor(s) at Omega = 0.82200"), "{text}");
    for f in ["basins.json", "starts.csv", "basins.svg", "basins.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("starts.csv")).unwrap();
    // Equilibrium, two kicks, 6 random, run-up, run-down.
    assert_eq!(csv.lines().count(), 1 + 11);
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("basins.json")).unwrap()).unwrap();
    assert_eq!(j["load_limit"].as_f64(), Some(6.0));
    let o = run(&["--starts", "-3"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--starts") && e.contains("accepted"), "{e}");
}

#[test]
fn basin_scans_over_speed_and_over_speed_and_backlash() {
    let dir = tempfile::tempdir().unwrap();
    let run = |out: &std::path::Path, extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_gearchaos"))
            .args([
                "basins",
                "studies/seed.toml",
                "--quiet",
                "--starts",
                "6",
                "--out",
            ])
            .arg(out)
            .args(extra)
            .output()
            .unwrap()
    };
    let one = dir.path().join("one");
    let o = run(
        &one,
        &["--x", "rpm:3000:4000:2", "--max-dynamic-factor", "4"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(one.join("basin_scan.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 2);
    // 3,000 rpm: one contact orbit; 4,000 rpm: the impact orbit coexists.
    assert_eq!((rows[0][4], rows[0][5]), ("1", "0.000000"));
    assert_eq!(rows[1][4], "2");
    assert!(rows[1][5].parse::<f64>().unwrap() > 0.0);
    assert!(one.join("basin_scan.svg").is_file());
    let two = dir.path().join("two");
    let o = run(
        &two,
        &["--x", "rpm:3000:4000:2", "--y", "total_backlash:300:500:2"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(two.join("basin_scan.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4);
    assert!(two.join("basin_scan.svg").is_file());
    let o = run(&dir.path().join("bad"), &["--x", "rpm:3000:4000:0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--x"));
}

/// A rated study's basins are judged by its ISO 6336 rating, not only by
/// the fixed limit (issue 38): at 4,000 rpm (zeta_m 0.03, 2b = 500 um)
/// the seed pair's impact orbit (dynamic factor 6.2) is within a fixed
/// limit of 10 but far above the rating's allowable dynamic factor there
/// (about 1.6), so its basin is bad; the quiet orbit (1.47) is not. The
/// allowable dynamic factor is that of `params` at the same speed (a
/// second path: the ISO rating of the drawing alone).
#[test]
fn a_rated_studys_basins_are_judged_by_its_rating() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b");
    let sets = [
        "--set",
        "mesh.damping_ratio=0.03",
        "--set",
        "mesh.total_backlash_um=500",
    ];
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(["basins", "studies/design-seed-robust.toml", "--rpm", "4000"])
        .args(sets)
        .args(["--max-dynamic-factor", "10", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("above the ISO 6336 rating's allowable dynamic factor"),
        "{text}"
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("basins.json")).unwrap()).unwrap();
    let p = std::process::Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args([
            "params",
            "studies/design-seed-robust.toml",
            "--json",
            "--set",
        ])
        .arg("operating.pinion_speed_rpm=4000")
        .args(sets)
        .output()
        .unwrap();
    assert!(p.status.success(), "{}", String::from_utf8_lossy(&p.stderr));
    let params: serde_json::Value = serde_json::from_slice(&p.stdout).unwrap();
    let allowed = params["rating"]["allowable_dynamic_factor"]
        .as_f64()
        .unwrap();
    assert!((1.0..4.0).contains(&allowed), "{allowed}");
    let attractors = j["basins"]["attractors"].as_array().unwrap();
    let mut bad = 0.0;
    for a in attractors {
        let df = a["dynamic_factor"].as_f64().unwrap();
        let al = a["allowable_dynamic_factor"].as_f64().unwrap();
        assert!((al - allowed).abs() <= 1e-9 * allowed, "{al} vs {allowed}");
        assert!(df < 10.0, "{df}");
        if df > al {
            bad += a["fraction"].as_f64().unwrap();
        }
    }
    assert!(attractors
        .iter()
        .any(|a| a["dynamic_factor"].as_f64().unwrap() > 6.0));
    assert!(attractors
        .iter()
        .any(|a| a["dynamic_factor"].as_f64().unwrap() < allowed));
    let b = j["bad_basin_fraction"].as_f64().unwrap();
    assert!(b > 0.0 && (b - bad).abs() < 1e-12, "{b} vs {bad}");
    // The same point unrated (the plain seed study): no allowance recorded,
    // and under the fixed limit of 10 every periodic basin is good.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(["basins", "studies/seed.toml", "--omega", "0.5393383157"])
        .args(["--set", "mesh.damping_ratio=0.03"])
        .args(["--max-dynamic-factor", "10", "--quiet", "--out"])
        .arg(dir.path().join("u"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let u: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("u/basins.json")).unwrap())
            .unwrap();
    for a in u["basins"]["attractors"].as_array().unwrap() {
        assert!(a.get("allowable_dynamic_factor").is_none(), "{a}");
    }
}

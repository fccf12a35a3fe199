//! The spur pair (`[model] kind = "spur-sdof"`) through the command line:
//! the bundled studies run and give what independent solutions give (the
//! analytic linear response, the analytic grazing, the folds of the
//! continuation against the jumps of the sweeps), the physical form is the
//! dimensionless one with the line-of-action groups computed here by hand,
//! maps are the same on 1 and 2 threads, and bad inputs are refused naming
//! the key.

use crate::common::cli;

use cli::{csv, gearchaos, stderr, stdout, studies};
use gearchaos::analysis::SolverSettings;
use gearchaos::classify::ClassifySettings;
use gearchaos::model::spur_sdof::{SpurParams, SpurSystem};
use gearchaos::model::MeshSystem;
use std::path::Path;

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn run_ok(dir: &Path, args: &[&str]) -> String {
    let o = gearchaos(dir, args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stdout(&o)
}

/// [`run_ok`] of `args` followed by the overrides `set`.
fn run_set(dir: &Path, args: &[&str], set: &[&str]) -> String {
    let all: Vec<&str> = args.iter().chain(set).copied().collect();
    run_ok(dir, &all)
}

/// The steady response of the linear oscillator (no impact: `x > 1`
/// throughout) at the section `tau = 0`: `x = 1 + F_m + Re(F_e Omega^2
/// H)`, `x' = Re(i Omega F_e Omega^2 H)`, `H = 1 / (1 - Omega^2 + 2 i zeta
/// Omega)`.
fn linear_section(zeta: f64, f_m: f64, f_e: f64, omega: f64) -> (f64, f64) {
    let (re, im) = (1.0 - omega * omega, 2.0 * zeta * omega);
    let d = re * re + im * im;
    let (hr, hi) = (re / d, -im / d);
    let a = f_e * omega * omega;
    (1.0 + f_m + a * hr, -omega * a * hi)
}

#[test]
fn the_bundled_point_runs_and_a_no_impact_point_is_the_analytic_linear_response() {
    let dir = tempfile::tempdir().unwrap();
    let study = studies().join("spur-sdof.toml");
    let s = study.to_str().unwrap();
    run_ok(dir.path(), &["simulate", s, "--out", "p"]);
    let sum = json(&dir.path().join("p/summary.json"));
    assert_eq!(sum["class"], "period-1");
    assert_eq!(sum["impact_regime"], "single-sided");
    assert_eq!(sum["parameters"]["model"], "spur-sdof");
    assert_eq!(sum["parameters"]["spur"]["zeta"], 0.05);
    // The command line computes what the library does.
    let p = SpurParams {
        zeta: 0.05,
        f_m: 0.1,
        f_e: 0.1,
        kappa: vec![],
        kappa_phase: vec![],
    };
    let sys = SpurSystem::new(&p, 0.8);
    let r = gearchaos::analysis::analyse_system(
        &sys,
        sys.static_equilibrium(),
        None,
        &SolverSettings::default(),
        &ClassifySettings::default(),
        true,
    )
    .unwrap();
    assert_eq!(
        sum["dynamic_factor"].as_f64().unwrap().to_bits(),
        r.load.dynamic_factor.to_bits()
    );
    let (header, _) = csv(&dir.path().join("p/time_history.csv"));
    assert_eq!(header[..4], ["tau", "t_s", "x", "dx"]);
    // Omega 0.5: the teeth stay in contact; the section state is the
    // analytic linear response.
    run_ok(dir.path(), &["simulate", s, "--omega", "0.5", "--out", "q"]);
    let sum = json(&dir.path().join("q/summary.json"));
    assert_eq!(sum["impact_regime"], "no-impact");
    let (header, rows) = csv(&dir.path().join("q/poincare.csv"));
    assert_eq!(header, ["k", "tau", "x", "dx", "delta"]);
    let (x, dx) = linear_section(0.05, 0.1, 0.1, 0.5);
    let got: (f64, f64) = (rows[0][2].parse().unwrap(), rows[0][3].parse().unwrap());
    assert!(
        (got.0 - x).abs() <= 1e-8 && (got.1 - dx).abs() <= 1e-8,
        "{got:?} vs ({x}, {dx})"
    );
}

/// The continuation study locates the no-impact branch's grazing where
/// `F_e Omega^2 |H| = F_m` (for `F_e = F_m`: `Omega^2 = 1 / (2 - 4
/// zeta^2)`), and the speed study's run-up and run-down differ exactly
/// between the two folds it locates (the sweeps' jumps): two methods, one
/// answer. The report says so.
#[test]
fn continuation_grazing_is_analytic_and_the_sweeps_jump_at_its_folds() {
    let dir = tempfile::tempdir().unwrap();
    let c = studies().join("spur-sdof-continuation.toml");
    run_ok(dir.path(), &["run", c.to_str().unwrap(), "--out", "c"]);
    let b = json(&dir.path().join("c/bifurcations.json"));
    let of = |kind: &str| -> Vec<f64> {
        b["bifurcations"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| r["kind"]["type"] == kind)
            .map(|r| r["value"].as_f64().unwrap())
            .collect()
    };
    let graze = (1.0f64 / (2.0 - 4.0 * 0.05 * 0.05)).sqrt();
    let g = of("grazing");
    assert_eq!(g.len(), 1, "{b}");
    assert!((g[0] - graze).abs() <= 1e-6, "grazing {} vs {graze}", g[0]);
    let folds = of("fold");
    assert_eq!(folds.len(), 2, "{b}");
    let (lo, hi) = (folds[0].min(folds[1]), folds[0].max(folds[1]));
    assert!(lo < graze && graze < hi);

    let s = studies().join("spur-sdof-speed.toml");
    let out = run_ok(
        dir.path(),
        &[
            "run",
            s.to_str().unwrap(),
            "--set",
            "sweep.points=41",
            "--out",
            "s",
        ],
    );
    assert!(out.contains("report"), "{out}");
    let (header, rows) = csv(&dir.path().join("s/points.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (v, d, df) = (col("value"), col("direction"), col("dynamic_factor"));
    let mut up = std::collections::BTreeMap::new();
    let mut down = std::collections::BTreeMap::new();
    for r in &rows {
        let w: f64 = r[v].parse().unwrap();
        let f: f64 = r[df].parse().unwrap();
        let key = (w * 1e6).round() as i64;
        if r[d] == "up" {
            up.insert(key, (w, f));
        } else {
            down.insert(key, (w, f));
        }
    }
    assert_eq!(up.len(), 41);
    let mut inside = 0;
    for (k, (w, fu)) in &up {
        let fd = down[k].1;
        let differ = (fu - fd).abs() > 0.2 * fu.min(fd);
        assert_eq!(
            differ,
            lo < *w && *w < hi,
            "Omega {w}: run-up {fu}, run-down {fd}, folds {lo} {hi}"
        );
        inside += usize::from(differ);
    }
    assert!(inside >= 10, "{inside} points between the folds");
    let md = std::fs::read_to_string(dir.path().join("s/report.md")).unwrap();
    assert!(md.contains("Model spur-sdof"), "the report names the model");
    assert!(
        md.contains("coexisting attractors at Omega"),
        "the verdict names the coexistence in Omega"
    );
    assert!(!md.contains("rpm:"), "no rpm in a study without scales");
}

#[test]
fn a_map_over_omega_and_excitation_is_the_same_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let m = studies().join("spur-sdof-map.toml");
    let args = |out: &'static str| -> Vec<String> {
        [
            "map",
            m.to_str().unwrap(),
            "--set",
            "map.x_points=9",
            "--set",
            "map.y_points=3",
            "--out",
            out,
        ]
        .map(String::from)
        .to_vec()
    };
    let mut bytes = vec![];
    for (threads, out) in [("1", "one"), ("2", "two")] {
        let o = std::process::Command::new(cli::BIN)
            .args(args(out))
            .env("RAYON_NUM_THREADS", threads)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        bytes.push(std::fs::read(dir.path().join(out).join("map.csv")).unwrap());
    }
    assert_eq!(bytes[0], bytes[1]);
    let (header, rows) = csv(&dir.path().join("one/map.csv"));
    assert_eq!(rows.len(), 27);
    // The first cell of each row starts from the equilibrium: the
    // library's point at that (Omega, F_e).
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (x, y, df) = (col("x"), col("y"), col("dynamic_factor"));
    for r in rows.iter().filter(|r| r[x].parse::<f64>().unwrap() == 0.3) {
        let f_e: f64 = r[y].parse().unwrap();
        let p = SpurParams {
            zeta: 0.05,
            f_m: 0.1,
            f_e,
            kappa: vec![],
            kappa_phase: vec![],
        };
        let sys = SpurSystem::new(&p, 0.3);
        let pt = gearchaos::analysis::analyse_system(
            &sys,
            sys.static_equilibrium(),
            None,
            &SolverSettings::default(),
            &ClassifySettings::default(),
            false,
        )
        .unwrap();
        let got: f64 = r[df].parse().unwrap();
        assert!(
            (got - pt.load.dynamic_factor).abs() <= 1e-9 * got,
            "F_e {f_e}: {got} vs {}",
            pt.load.dynamic_factor
        );
    }
}

const PHYSICAL: &str = r#"
name = "spur-physical"
[model]
kind = "spur-sdof"
[geometry]
teeth_pinion = 30
teeth_gear = 75
mesh_radius_pinion_mm = 90
mesh_radius_gear_mm = 225
normal_module_mm = 6
pressure_angle_deg = 20
helix_angle_deg = 0
face_width_mm = 40
mass_pinion_kg = 8
mass_gear_kg = 50
inertia_pinion_kg_m2 = 0.04
inertia_gear_kg_m2 = 1.6
[mesh]
stiffness_n_per_m = 5e8
half_backlash_mm = 0.04
damping_ratio = 0.06
stiffness_cos = [0.12]
stiffness_sin = [0.05]
[transmission_error]
amplitude_um = 6
phase_deg = 40
[load]
pinion_torque_nm = 300
[operating]
pinion_speed_rpm = 2500
"#;

/// The physical form reduced to the line of action: the groups computed
/// here by hand (inertias on the base radii, the normal force, the error
/// amplitude over b, the stiffness harmonic's phase in the excitation's
/// time origin) give the dimensionless form's motion.
#[test]
fn the_physical_form_is_the_dimensionless_one_on_the_line_of_action() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("phys.toml"), PHYSICAL).unwrap();
    let alpha = 20f64.to_radians();
    let (rb1, rb2) = (0.090 * alpha.cos(), 0.225 * alpha.cos());
    let (j1, j2) = (0.04, 1.6);
    let me = j1 * j2 / (j1 * rb2 * rb2 + j2 * rb1 * rb1);
    let (k, b) = (5e8, 40e-6);
    let wn = (k / me).sqrt();
    let f_m = 300.0 / rb1 / (k * b);
    let f_e = 6e-6 / b;
    let omega = 2500.0 * 30.0 * 2.0 * std::f64::consts::PI / 60.0 / wn;
    // E = E_a sin(Omega tau + 40 deg) is F_e cos(Omega tau') in tau' =
    // tau + (40 - 90) deg / Omega: the harmonic's phase moves by -(40 - 90)
    // deg.
    let kappa = 0.12f64.hypot(0.05);
    let phi = (-0.05f64).atan2(0.12).to_degrees() - (40.0 - 90.0);
    let params = json_of(dir.path(), "phys.toml");
    let nf = params["natural_frequency_rad_s"].as_f64().unwrap();
    assert!((nf - wn).abs() <= 1e-9 * wn, "w_n {nf} vs {wn}");
    let sp = &params["spur"];
    for (got, want) in [
        (sp["zeta"].as_f64().unwrap(), 0.06),
        (sp["f_m"].as_f64().unwrap(), f_m),
        (sp["f_e"].as_f64().unwrap(), f_e),
        (sp["kappa"][0].as_f64().unwrap(), kappa),
        (sp["kappa_phase"][0].as_f64().unwrap().to_degrees(), phi),
        (params["omega"].as_f64().unwrap(), omega),
    ] {
        assert!((got - want).abs() <= 1e-9 * want.abs(), "{got} vs {want}");
    }
    std::fs::write(
        dir.path().join("dimless.toml"),
        format!(
            "[model]\nkind = \"spur-sdof\"\nzeta = 0.06\nf_m = {f_m:e}\nf_e = {f_e:e}\nkappa = [{kappa:e}]\nkappa_phase_deg = [{phi:e}]\n[operating]\nomega = {omega:e}\n"
        ),
    )
    .unwrap();
    run_ok(dir.path(), &["simulate", "phys.toml", "--out", "a"]);
    run_ok(dir.path(), &["simulate", "dimless.toml", "--out", "b"]);
    let (a, bb) = (
        json(&dir.path().join("a/summary.json")),
        json(&dir.path().join("b/summary.json")),
    );
    assert_eq!(a["class"], bb["class"]);
    let (da, db) = (
        a["dynamic_factor"].as_f64().unwrap(),
        bb["dynamic_factor"].as_f64().unwrap(),
    );
    assert!((da - db).abs() <= 1e-7 * db, "{da} vs {db}");
    // The physical study has rpm and newtons: the static normal force.
    let fs = a["static_mesh_force_n"].as_f64().unwrap();
    assert!((fs - 300.0 / rb1).abs() <= 1e-9 * fs, "{fs}");
    assert!(a["rpm"].as_f64().is_some() && bb["rpm"].is_null());
}

/// `gearchaos simulate STUDY ARGS --json` in `dir` (results in `dir/sim`):
/// its summary.
fn simulate_json(dir: &Path, study: &str, args: &[&str]) -> serde_json::Value {
    let mut all = vec!["simulate", study];
    all.extend(args);
    all.extend(["--json", "--out", "sim"]);
    serde_json::from_str(&run_ok(dir, &all)).unwrap()
}

fn json_of(dir: &Path, study: &str) -> serde_json::Value {
    serde_json::from_str(&run_ok(dir, &["params", study, "--json"])).unwrap()
}

/// Each bad input is refused with exit status 2, naming the file (or the
/// option that gave the value), the key and what is accepted; nothing is
/// written.
#[test]
fn bad_model_inputs_are_refused_at_their_key() {
    let dir = tempfile::tempdir().unwrap();
    let spur = "[model]\nkind = \"spur-sdof\"\nzeta = 0.05\nf_m = 0.1\n[operating]\nomega = 0.8\n";
    let helical = std::fs::read_to_string(studies().join("seed.toml")).unwrap();
    let physical_helix = PHYSICAL.replace("helix_angle_deg = 0", "helix_angle_deg = 15");
    let cases: Vec<(String, &[&str], &str, &str)> = vec![
        (
            format!("{helical}\n[model]\nzeta = 0.05\n"),
            &["params"],
            "model.zeta",
            "parameter of the spur-sdof model",
        ),
        (
            spur.replace("spur-sdof", "spur"),
            &["params"],
            "model.kind",
            "accepted: \"helical\", \"spur-sdof\"",
        ),
        (
            format!("{spur}[bearings]\nstiffness_n_per_m = 1e9\n"),
            &["params"],
            "bearings",
            "no bearings",
        ),
        (
            format!("{spur}[dimensionless]\ncc = 0.9\ncs = 0.1\nmu_1 = 0.4\nmu_2 = 0.1\nr_1y = 1\nr_1z = 1\nr_2y = 1\nr_2z = 1\nzeta_m = 0.1\nf_m = 0.1\n"),
            &["params"],
            "dimensionless",
            "in [model]",
        ),
        (
            format!("{spur}[mesh]\ndamping_ratio = 0.1\n"),
            &["params"],
            "mesh",
            "physical section",
        ),
        (physical_helix, &["params"], "geometry.helix_angle_deg", "helix angle 0"),
        (
            spur.replace("zeta = 0.05\n", ""),
            &["params"],
            "model.zeta",
            "missing",
        ),
        (
            spur.replace("zeta = 0.05", "zeta = 1.5"),
            &["params"],
            "model.zeta",
            "0 < value < 1",
        ),
        (
            spur.replace("f_m = 0.1", "f_m = 0.1\nkappa = [0.6, 0.5]"),
            &["params"],
            "model.kappa",
            "sum of kappa_n < 1",
        ),
        (
            spur.replace("f_m = 0.1", "f_m = 0.1\nkappa = [0.1]\nkappa_phase_deg = [1, 2]"),
            &["params"],
            "model.kappa_phase_deg",
            "one phase (deg) per entry",
        ),
        (
            format!("{spur}[initial]\nstate = [1, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n"),
            &["params"],
            "initial.state",
            "10 values given; accepted: exactly 2 (x, dx)",
        ),
        (
            spur.to_string(),
            &["sweep", "--param", "dimensionless.e_a", "--from", "0", "--to", "1", "--points", "3"],
            "dimensionless.e_a",
            "not a parameter of the spur-sdof model",
        ),
    ];
    for (i, (text, cmd, key, msg)) in cases.iter().enumerate() {
        let file = format!("bad{i}.toml");
        std::fs::write(dir.path().join(&file), text).unwrap();
        let mut args: Vec<&str> = vec![cmd[0], &file];
        args.extend(&cmd[1..]);
        args.extend(["--out", "out"]);
        if cmd[0] == "params" {
            args.truncate(2);
        }
        let o = gearchaos(dir.path(), &args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "case {i}: {e}");
        // A value given as an option is located at the option.
        let located = if cmd.len() > 1 {
            e.contains("option `--param`")
        } else {
            e.contains(&file)
        };
        assert!(
            located && e.contains(key) && e.contains(msg),
            "case {i}: `{key}` / `{msg}` not in: {e}"
        );
        assert!(!dir.path().join("out").exists(), "case {i} wrote");
    }
}

/// Between the folds the frequency response has two stable period-1
/// orbits: many starts at Omega 0.66 find exactly those two, the one
/// without impacts being the analytic linear response (its section state
/// and its dynamic factor `1 + Omega^2 |H|`), the other the speed sweep's
/// run-down orbit.
#[test]
fn basins_between_the_folds_find_the_two_orbits_of_the_frequency_response() {
    let dir = tempfile::tempdir().unwrap();
    let s = studies().join("spur-sdof.toml");
    let s = s.to_str().unwrap();
    run_ok(
        dir.path(),
        &[
            "basins", s, "--omega", "0.66", "--starts", "24", "--out", "b",
        ],
    );
    let b = json(&dir.path().join("b/basins.json"));
    let at = b["basins"]["attractors"].as_array().unwrap();
    assert_eq!(at.len(), 2, "{b}");
    let (zeta, f_m, f_e, w) = (0.05, 0.1, 0.1, 0.66);
    let (x, dx) = linear_section(zeta, f_m, f_e, w);
    let h = 1.0 / ((1.0 - w * w) * (1.0 - w * w) + (2.0 * zeta * w) * (2.0 * zeta * w)).sqrt();
    let df_linear = 1.0 + f_e * w * w * h / f_m;
    let df = |a: &serde_json::Value| a["dynamic_factor"].as_f64().unwrap();
    let (quiet, loud) = if df(&at[0]) < df(&at[1]) {
        (&at[0], &at[1])
    } else {
        (&at[1], &at[0])
    };
    assert_eq!(quiet["class"], "period-1");
    assert_eq!(loud["class"], "period-1");
    let p = &quiet["poincare"][0];
    let (px, pv) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
    assert!(
        (px - x).abs() <= 1e-8 && (pv - dx).abs() <= 1e-8,
        "({px}, {pv}) vs ({x}, {dx})"
    );
    // The dynamic factor is the sampled peak (64 samples per period).
    assert!(
        (df(quiet) - df_linear).abs() <= 2e-3 * df_linear,
        "{} vs {df_linear}",
        df(quiet)
    );
    // The run-down of the speed sweep arrives on the other orbit.
    run_ok(
        dir.path(),
        &[
            "sweep",
            s,
            "--param",
            "omega",
            "--from",
            "0.9",
            "--to",
            "0.66",
            "--points",
            "25",
            "--direction",
            "down",
            "--start",
            "continue",
            "--out",
            "s",
        ],
    );
    let (header, rows) = csv(&dir.path().join("s/points.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let last = rows
        .iter()
        .find(|r| r[col("value")].parse::<f64>().unwrap() == 0.66)
        .unwrap();
    let swept: f64 = last[col("dynamic_factor")].parse().unwrap();
    assert!(
        (swept - df(loud)).abs() <= 1e-6 * swept,
        "sweep {swept} vs basin {}",
        df(loud)
    );
}

/// The design loop on the physical spur pair: a robust backlash band
/// whose claim holds when the points are simulated again one by one, and
/// its certification in two shards merging into the single run's files.
#[test]
fn robust_design_and_certification_run_on_the_spur_pair() {
    let dir = tempfile::tempdir().unwrap();
    let base = studies().join("spur-sdof-physical.toml");
    std::fs::write(
        dir.path().join("robust.toml"),
        format!(
            "name = \"spur-robust\"\nextends = \"{}\"\n[analysis]\nkind = \"optimise\"\n\
             [optimise]\nbudget = 8\nseed = 1\nspeed_range_rpm = [500, 6000]\nrequired_window_rpm = [1000, 2000]\n\
             [[optimise.variable]]\nkey = \"total_backlash\"\nmin = 40\nmax = 200\nwidth = 10\n\
             [[optimise.uncertain]]\nkey = \"damping\"\nrange = [0.04, 0.08]\n\
             [optimise.robust]\nscan_speeds = 6\nuncertain_samples = 1\nrandom_starts = 1\n\
             [optimise.constraints]\nmax_dynamic_factor = 4.0\n",
            base.display()
        ),
    )
    .unwrap();
    run_ok(dir.path(), &["run", "robust.toml", "--out", "r"]);
    let r = json(&dir.path().join("r/robust.json"));
    assert_eq!(r["status"], "verified", "{r}");
    let best = &r["best"];
    // The band's centre, simulated again at the required window's ends and
    // middle at both damping ends from the equilibrium: periodic, within
    // the load limit.
    let centre = best["design"]["centres"][0].as_f64().unwrap();
    for rpm in [1000.0, 1500.0, 2000.0] {
        for zeta in [0.04, 0.08] {
            let s = simulate_json(
                dir.path(),
                base.to_str().unwrap(),
                &[
                    "--rpm",
                    &rpm.to_string(),
                    "--set",
                    &format!("mesh.total_backlash_um={centre}"),
                    "--set",
                    &format!("mesh.damping_ratio={zeta}"),
                ],
            );
            assert!(
                s["period"].as_u64().is_some(),
                "{rpm} rpm, zeta {zeta}: {s}"
            );
            assert!(s["dynamic_factor"].as_f64().unwrap() <= 4.0);
        }
    }
    let design = format!("total_backlash={centre}");
    run_ok(
        dir.path(),
        &[
            "certify",
            "robust.toml",
            "--design",
            &design,
            "--out",
            "c",
            "-q",
        ],
    );
    for k in ["1/2", "2/2"] {
        run_ok(
            dir.path(),
            &[
                "certify",
                "robust.toml",
                "--design",
                &design,
                "--shard",
                k,
                "--out",
                "sh",
                "-q",
            ],
        );
    }
    run_ok(
        dir.path(),
        &[
            "merge",
            "robust.toml",
            "sh/shard-1-of-2.json",
            "sh/shard-2-of-2.json",
            "--out",
            "m",
            "-q",
        ],
    );
    for f in ["certify.csv", "certify.json"] {
        assert_eq!(
            std::fs::read(dir.path().join("c").join(f)).unwrap(),
            std::fs::read(dir.path().join("m").join(f)).unwrap(),
            "{f}"
        );
    }
}

/// The frequency response by harmonic balance against the analytic one of
/// the constant-stiffness pair (`x_1 = F_e Omega^2 |H|`, the dynamic factor
/// `1 + x_1 / F_m`, the grazing margin `F_m - x_1`), and with a stiffness
/// harmonic against the time simulation of the nonlinear model where it
/// keeps contact.
#[test]
fn the_frequency_response_is_the_analytic_one_and_the_simulated_one() {
    let dir = tempfile::tempdir().unwrap();
    let s = studies().join("spur-sdof.toml");
    let s = s.to_str().unwrap();
    run_ok(
        dir.path(),
        &[
            "frf", s, "--from", "0.2", "--to", "1.8", "--points", "9", "--out", "f",
        ],
    );
    let (header, rows) = csv(&dir.path().join("f/frf.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(rows.len(), 9);
    for r in &rows {
        let w: f64 = r[col("omega")].parse().unwrap();
        let (re, im) = (1.0 - w * w, 0.1 * w);
        let x1 = 0.1 * w * w / (re * re + im * im).sqrt();
        let num = |c: &str| r[col(c)].parse::<f64>().unwrap();
        assert!(
            (num("x_1") - x1).abs() <= 1e-9 * x1,
            "Omega {w}: {} vs {x1}",
            num("x_1")
        );
        assert!(
            (num("x_mean") - 1.1).abs() <= 1e-9,
            "mean {}",
            num("x_mean")
        );
        let df = 1.0 + x1 / 0.1;
        assert!((num("dynamic_factor") - df).abs() <= 1e-6 * df, "Omega {w}");
        assert!((num("grazing_margin") - (0.1 - x1)).abs() <= 1e-6);
    }
    let modes = json(&dir.path().join("f/frf.json"));
    let m = modes["modes"].as_array().unwrap();
    assert_eq!(m.len(), 1, "{modes}");
    assert_eq!(m[0]["frequency"], 1.0);
    // A stiffness harmonic, low excitation: contact holds, and the time
    // simulation's section state is the balance's.
    let set = [
        "--set",
        "model.kappa=[0.2]",
        "--set",
        "model.kappa_phase_deg=[30]",
        "--set",
        "model.f_e=0.02",
    ];
    run_set(
        dir.path(),
        &[
            "frf", s, "--from", "0.45", "--to", "0.46", "--points", "2", "--out", "g",
        ],
        &set,
    );
    let (header, rows) = csv(&dir.path().join("g/frf.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let margin: f64 = rows[0][col("grazing_margin")].parse().unwrap();
    assert!(margin > 0.0, "contact holds: {margin}");
    let df_hb: f64 = rows[0][col("dynamic_factor")].parse().unwrap();
    let mut args = vec!["--omega", "0.45"];
    args.extend(set);
    let sum = simulate_json(dir.path(), s, &args);
    assert_eq!(sum["impact_regime"], "no-impact");
    let df_sim = sum["dynamic_factor"].as_f64().unwrap();
    assert!(
        (df_sim - df_hb).abs() <= 2e-3 * df_hb,
        "simulated {df_sim} vs balance {df_hb}"
    );
    // A range of one speed is refused with what frf accepts (the sweep
    // axis's "or points = 1" is not frf's).
    let o = gearchaos(
        dir.path(),
        &["frf", s, "--from", "0.45", "--to", "0.45", "--out", "z"],
    );
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("frf.to") && e.contains("other than the first") && !e.contains("points = 1"),
        "{e}"
    );
}

/// A slow run-up of the physical spur pair follows the steady response:
/// at speeds where the steady motion keeps contact, the envelope's dynamic
/// factor is the steady one; its Campbell diagram marks the one mode at
/// w_n.
#[test]
fn a_slow_run_up_follows_the_steady_response() {
    let dir = tempfile::tempdir().unwrap();
    let base = studies().join("spur-sdof-physical.toml");
    let b = base.to_str().unwrap();
    run_ok(
        dir.path(),
        &[
            "runup",
            b,
            "--from-rpm",
            "500",
            "--to-rpm",
            "1500",
            "--time-s",
            "2",
            "--out",
            "r",
        ],
    );
    let (header, rows) = csv(&dir.path().join("r/runup.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for rpm in [800.0, 1200.0] {
        let near = rows
            .iter()
            .min_by(|a, b| {
                let d = |r: &Vec<String>| (r[col("rpm")].parse::<f64>().unwrap() - rpm).abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let df_run: f64 = near[col("dynamic_factor")].parse().unwrap();
        let sum = simulate_json(dir.path(), b, &["--rpm", &rpm.to_string()]);
        assert_eq!(sum["impact_regime"], "no-impact", "{rpm} rpm");
        let df = sum["dynamic_factor"].as_f64().unwrap();
        assert!(
            (df_run - df).abs() <= 0.01 * df,
            "{rpm} rpm: run-up {df_run} vs steady {df}"
        );
    }
    // The Campbell diagram marks the model's one mode, none of the
    // helical pair's bearing modes.
    let campbell = std::fs::read_to_string(dir.path().join("r/campbell.svg")).unwrap();
    assert!(campbell.contains("mesh (torsional)"), "the mode is marked");
    assert!(!campbell.contains("bending") && !campbell.contains("axial"));
}

/// Calibration of the physical spur pair: dynamic factors the model gives
/// at damping 0.09 and error amplitude 8 um (two points without impacts,
/// two with) recover those values from 0.06 and 6 um.
#[test]
fn calibration_recovers_the_spur_pairs_damping_and_error() {
    let dir = tempfile::tempdir().unwrap();
    let base = studies().join("spur-sdof-physical.toml");
    let b = base.to_str().unwrap();
    let mut points = String::new();
    for rpm in [1000, 1800, 2600, 3400] {
        let s = simulate_json(
            dir.path(),
            b,
            &[
                "--rpm",
                &rpm.to_string(),
                "--set",
                "mesh.damping_ratio=0.09",
                "--set",
                "transmission_error.amplitude_um=8",
            ],
        );
        points += &format!(
            "[[calibrate.point]]\nrpm = {rpm}\ndynamic_factor = {:e}\n",
            s["dynamic_factor"].as_f64().unwrap()
        );
    }
    std::fs::write(
        dir.path().join("cal.toml"),
        format!(
            "name = \"spur-cal\"\nextends = \"{}\"\n[analysis]\nkind = \"calibrate\"\n[calibrate]\nbudget = 150\nseed = 1\n[calibrate.noise]\ndynamic_factor = 0.001\n\
             [[calibrate.unknown]]\nkey = \"mesh.damping_ratio\"\nmin = 0.03\nmax = 0.15\n\
             [[calibrate.unknown]]\nkey = \"transmission_error.amplitude_um\"\nmin = 2\nmax = 15\n{points}",
            base.display()
        ),
    )
    .unwrap();
    run_ok(dir.path(), &["run", "cal.toml", "--out", "c"]);
    let c = json(&dir.path().join("c/calibration.json"));
    let after = |key: &str| -> f64 {
        c["unknowns"]
            .as_array()
            .unwrap()
            .iter()
            .find(|u| u["key"] == key)
            .unwrap_or_else(|| panic!("{key} in {c}"))["fitted"]
            .as_f64()
            .unwrap()
    };
    let (zeta, te) = (
        after("mesh.damping_ratio"),
        after("transmission_error.amplitude_um"),
    );
    assert!((zeta - 0.09).abs() <= 0.01 * 0.09, "damping {zeta}");
    assert!((te - 8.0).abs() <= 1e-3 * 8.0, "error amplitude {te}");
    let unknown = |c: &serde_json::Value, i: usize, field: &str| c["unknowns"][i][field].clone();
    for i in 0..2 {
        assert_eq!(unknown(&c, i, "at_minimum"), true, "{c}");
        assert_eq!(unknown(&c, i, "identified"), true, "{c}");
    }
    // A search cut short (3 evaluations, no polish) is not at a minimum: a
    // ±10 % step lowers the score, so no unknown it leaves there counts as
    // identified, and the text says why.
    let out = run_ok(
        dir.path(),
        &[
            "run",
            "cal.toml",
            "--set",
            "calibrate.budget=3",
            "--out",
            "short",
        ],
    );
    let c = json(&dir.path().join("short/calibration.json"));
    let short: Vec<usize> = (0..2)
        .filter(|&i| unknown(&c, i, "at_minimum") == false)
        .collect();
    assert!(!short.is_empty(), "{c}");
    for i in short {
        assert_eq!(unknown(&c, i, "identified"), false, "{c}");
    }
    assert!(out.contains("not at a minimum"), "{out}");
    // At a stated 2 % noise four dynamic factors pin the error amplitude
    // (95 % interval inside its bounds, holding the truth) but not the
    // damping: its interval reaches the bounds, so it is not identified.
    run_ok(
        dir.path(),
        &[
            "run",
            "cal.toml",
            "--set",
            "calibrate.noise.dynamic_factor=0.02",
            "--out",
            "noisy",
        ],
    );
    let c = json(&dir.path().join("noisy/calibration.json"));
    let iv = |i: usize| {
        let v = unknown(&c, i, "interval_95");
        (v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
    };
    let (z, t) = (iv(0), iv(1));
    assert!(
        z.0 <= 0.09 && 0.09 <= z.1 && t.0 <= 8.0 && 8.0 <= t.1,
        "{z:?} {t:?}"
    );
    assert_eq!(unknown(&c, 0, "reaches_bounds"), true, "{c}");
    assert_eq!(unknown(&c, 0, "identified"), false);
    assert_eq!(unknown(&c, 1, "identified"), true);
}

/// A spur pair from its drawing (ISO vocabulary, helix 0): the ISO 6336-1
/// mesh stiffness and masses give the model, and its linear resonance
/// (Omega = 1) lies at ISO 6336-1 method B's resonance speed n_E1, which
/// ISO computes from its own reduced mass of the pair on the base circles
/// (the two differ by their inertia models: 1.5 % here).
#[test]
fn a_drawn_spur_pair_resonates_at_iso_n_e1() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("drawn.toml"),
        "[model]\nkind = \"spur-sdof\"\n[gear]\nteeth = [34, 85]\nnormal_module_mm = 6\nnormal_pressure_angle_deg = 20\n\
         helix_angle_deg = 0\nface_width_mm = 70\nrack_addendum = 1.0\nrack_dedendum = 1.25\nrack_root_radius = 0.38\n\
         accuracy_grade = 6\n[gear.backlash]\ntotal_normal_um = 220\n[mesh]\ndamping_ratio = 0.05\n\
         [load]\npinion_torque_nm = 3000\n[operating]\npinion_speed_rpm = 3000\n",
    )
    .unwrap();
    let p = json_of(dir.path(), "drawn.toml");
    let n_e1 = p["gear"]["kv"]["resonance_speed_rpm"].as_f64().unwrap();
    let resonance = p["rpm_per_omega"].as_f64().unwrap();
    assert!(
        (resonance - n_e1).abs() <= 0.03 * n_e1,
        "model resonance {resonance} rpm vs ISO n_E1 {n_e1} rpm"
    );
    let k = p["physical"]["mesh_stiffness_n_m"].as_f64().unwrap();
    let iso = p["gear"]["iso_mesh_stiffness_n_m"].as_f64().unwrap();
    assert_eq!(k, iso, "the ISO mesh stiffness is the model's");
    run_ok(dir.path(), &["simulate", "drawn.toml", "--out", "o"]);
}

/// Inside the principal Mathieu tongue (`zeta` 0.01, `kappa` 0.1) the linear
/// time-periodic system has no steady response: frf's rows there say
/// unstable with no response, its tongue edges are the continuation's two
/// period doublings (and the review's 1.9537715 / 2.0454056), and the
/// nonlinear pair simulated inside moves at period 2 with impacts.
#[test]
fn frf_knows_the_principal_tongue_the_continuation_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let s = studies().join("spur-sdof.toml");
    let s = s.to_str().unwrap();
    let set = [
        "--set",
        "model.zeta=0.01",
        "--set",
        "model.kappa=[0.1]",
        "--set",
        "model.f_e=0.0001",
    ];
    let out = run_set(
        dir.path(),
        &[
            "frf", s, "--from", "1.9", "--to", "2.1", "--points", "11", "--out", "f",
        ],
        &set,
    );
    assert!(out.contains("instability tongue"), "{out}");
    let (header, rows) = csv(&dir.path().join("f/frf.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for r in &rows {
        let w: f64 = r[col("omega")].parse().unwrap();
        let mu: f64 = r[col("max_multiplier")].parse().unwrap();
        let inside = (1.9537715..2.0454056).contains(&w);
        assert_eq!(r[col("stability")] == "unstable", inside, "Omega {w}");
        assert_eq!(mu > 1.0, inside, "Omega {w}: |mu| {mu}");
        assert_eq!(r[col("dynamic_factor")].is_empty(), inside, "Omega {w}");
    }
    let f = json(&dir.path().join("f/frf.json"));
    let t = f["tongues"].as_array().unwrap();
    assert_eq!(t.len(), 1, "{f}");
    assert_eq!(t[0]["kind"], "minus-one");
    let edges = [
        t[0]["omega"][0].as_f64().unwrap(),
        t[0]["omega"][1].as_f64().unwrap(),
    ];
    run_set(
        dir.path(),
        &[
            "continue", s, "--param", "omega", "--from", "1.9", "--to", "2.1", "--out", "c",
        ],
        &set,
    );
    let b = json(&dir.path().join("c/bifurcations.json"));
    let pds: Vec<f64> = b["bifurcations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["kind"]["type"] == "period-doubling" && r["period"] == 1)
        .map(|r| r["value"].as_f64().unwrap())
        .collect();
    assert_eq!(pds.len(), 2, "{b}");
    for (e, (pd, review)) in edges.iter().zip(pds.iter().zip([1.9537715, 2.0454056])) {
        assert!(
            (e - pd).abs() <= 1e-6,
            "tongue edge {e} vs period doubling {pd}"
        );
        assert!((e - review).abs() <= 1e-6, "tongue edge {e} vs {review}");
    }
    // The largest dynamic factor is that of a steady response, not inside.
    let peak = f["max_dynamic_factor"][1].as_f64().unwrap();
    assert!(!(edges[0]..edges[1]).contains(&peak), "{peak}");
    let mut args = vec!["--omega", "2.0"];
    args.extend(set);
    let sum = simulate_json(dir.path(), s, &args);
    assert_eq!(sum["period"], 2, "{sum}");
    assert_ne!(sum["impact_regime"], "no-impact", "{sum}");
}

/// simulate's summary carries the Lyapunov spectrum with its reading: the
/// exact Floquet spectrum of a periodic verdict (a focus on the seed at
/// Omega 0.5: the largest pair equal), QR over the record of a chaotic one
/// (largest positive, Kaplan-Yorke dimension above 2), both agreeing with
/// the class; the spur pair's spectrum has its two exponents.
#[test]
fn simulate_reports_the_lyapunov_spectrum_beside_the_verdict() {
    let dir = tempfile::tempdir().unwrap();
    let seed = studies().join("seed.toml");
    let seed = seed.to_str().unwrap();
    let p = simulate_json(dir.path(), seed, &["--omega", "0.5"]);
    let sp = &p["lyapunov_spectrum"];
    assert_eq!(sp["method"], "floquet", "{sp}");
    assert_eq!(sp["reading"], "focus", "{sp}");
    assert_eq!(sp["agrees_with_class"], true);
    let lle = p["lle_per_period"].as_f64().unwrap();
    assert!(
        (sp["per_period"][0].as_f64().unwrap() - lle).abs() < 1e-12,
        "{sp}"
    );
    let c = simulate_json(dir.path(), seed, &["--omega", "0.8"]);
    assert_eq!(c["class"], "chaotic");
    let sp = &c["lyapunov_spectrum"];
    assert_eq!(sp["method"], "qr", "{sp}");
    assert_eq!(sp["reading"], "chaotic", "{sp}");
    assert_eq!(sp["agrees_with_class"], true);
    assert!(sp["kaplan_yorke"].as_f64().unwrap() > 2.0, "{sp}");
    let s = studies().join("spur-sdof.toml");
    let s = simulate_json(dir.path(), s.to_str().unwrap(), &[]);
    assert_eq!(
        s["lyapunov_spectrum"]["per_period"]
            .as_array()
            .unwrap()
            .len(),
        2
    );
}

/// The calibration's 95 % intervals hold the truth as often as they say:
/// twenty synthetic rigs, each eight dynamic factors of the spur pair at
/// damping 0.09 and error amplitude 8 um with a seeded 2 % log-normal
/// noise, calibrated at the stated noise 0.02: each unknown's interval
/// holds its truth in at least 18 of the 20 (90 %).
#[test]
fn calibration_intervals_cover_the_truth_under_noise() {
    let dir = tempfile::tempdir().unwrap();
    let base = studies().join("spur-sdof-physical.toml");
    let b = base.to_str().unwrap();
    let speeds = [800, 1100, 1400, 1700, 2000, 2300, 2600, 2900];
    let truth: Vec<f64> = speeds
        .iter()
        .map(|rpm| {
            simulate_json(
                dir.path(),
                b,
                &[
                    "--rpm",
                    &rpm.to_string(),
                    "--set",
                    "mesh.damping_ratio=0.09",
                    "--set",
                    "transmission_error.amplitude_um=8",
                ],
            )["dynamic_factor"]
                .as_f64()
                .unwrap()
        })
        .collect();
    // A seeded normal draw (xorshift64* and Box-Muller): the same noise on
    // every machine.
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uniform = || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut normal = || {
        let (u1, u2) = (uniform().max(1e-300), uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    };
    let draws = 20;
    let mut covered = [0usize; 2];
    for d in 0..draws {
        let mut points = String::new();
        for (rpm, df) in speeds.iter().zip(&truth) {
            points += &format!(
                "[[calibrate.point]]\nrpm = {rpm}\ndynamic_factor = {:e}\n",
                df * (0.02 * normal()).exp()
            );
        }
        let name = format!("draw{d}.toml");
        std::fs::write(
            dir.path().join(&name),
            format!(
                "name = \"draw\"\nextends = \"{}\"\n[analysis]\nkind = \"calibrate\"\n[calibrate]\nbudget = 80\nseed = 1\n[calibrate.noise]\ndynamic_factor = 0.02\n\
                 [[calibrate.unknown]]\nkey = \"mesh.damping_ratio\"\nmin = 0.03\nmax = 0.15\n\
                 [[calibrate.unknown]]\nkey = \"transmission_error.amplitude_um\"\nmin = 2\nmax = 15\n{points}",
                base.display()
            ),
        )
        .unwrap();
        let out = format!("o{d}");
        run_ok(dir.path(), &["run", &name, "--out", &out, "--quiet"]);
        let c = json(&dir.path().join(out).join("calibration.json"));
        for (i, t) in [0.09, 8.0].into_iter().enumerate() {
            let v = &c["unknowns"][i]["interval_95"];
            if v[0].as_f64().unwrap() <= t && t <= v[1].as_f64().unwrap() {
                covered[i] += 1;
            }
        }
    }
    assert!(
        covered.iter().all(|&n| n * 10 >= draws * 9),
        "the truth inside the 95 % interval in {covered:?} of {draws} draws"
    );
    println!("coverage of the 95 % intervals: {covered:?} of {draws}");
}

/// The boundary study of the spur pair: its grazing curve is the analytic
/// `Omega^2 = 1 / (2 - 4 zeta^2)` (F_e = F_m) over the whole damping
/// range, a fold curve point is where `continue` at its damping locates a
/// fold (a second run of the command line), the two folds of the
/// hysteresis are one curve through a located cusp, and the report has the
/// section. Bad `[boundaries]` keys are refused naming the key.
#[test]
fn boundaries_trace_the_analytic_grazing_curve_and_the_folds_to_their_cusp() {
    let dir = tempfile::tempdir().unwrap();
    let s = studies().join("spur-sdof-boundaries.toml");
    let out = run_ok(dir.path(), &["run", s.to_str().unwrap(), "--out", "b"]);
    assert!(out.contains("cusp"), "{out}");
    let (header, rows) = csv(&dir.path().join("b/boundaries.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (kind, first, second) = (col("kind"), col("first"), col("second"));
    let num = |r: &Vec<String>, c: usize| -> f64 { r[c].parse().unwrap() };
    let grazing: Vec<&Vec<String>> = rows.iter().filter(|r| r[kind] == "grazing").collect();
    assert!(grazing.len() > 20, "{} grazing points", grazing.len());
    for r in &grazing {
        let (w, z) = (num(r, first), num(r, second));
        if (0.02..=0.2).contains(&z) {
            let exact = (1.0 / (2.0 - 4.0 * z * z)).sqrt();
            assert!((w - exact).abs() <= 1e-6, "zeta {z}: {w} vs {exact}");
        }
    }
    let b = json(&dir.path().join("b/boundaries.json"));
    let cusps: Vec<&serde_json::Value> = b["codim2"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["name"] == "cusp")
        .collect();
    assert_eq!(cusps.len(), 1, "{b}");
    // One fold curve holds both folds of zeta = 0.05 (the second is noted).
    assert!(
        b["notes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|n| n.as_str().unwrap().contains("not traced again")),
        "{b}"
    );
    // A fold-curve point at moderate damping against `continue` there.
    let fold = rows
        .iter()
        .filter(|r| r[kind] == "fold")
        .min_by(|x, y| {
            (num(x, second) - 0.1)
                .abs()
                .total_cmp(&(num(y, second) - 0.1).abs())
        })
        .unwrap();
    let (w, z) = (num(fold, first), num(fold, second));
    let c = studies().join("spur-sdof-continuation.toml");
    let zeta = format!("model.zeta={z}");
    run_set(
        dir.path(),
        &["continue", c.to_str().unwrap(), "--out", "c"],
        &["--set", &zeta],
    );
    let bj = json(&dir.path().join("c/bifurcations.json"));
    let nearest = bj["bifurcations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["kind"]["type"] == "fold")
        .map(|r| r["value"].as_f64().unwrap())
        .min_by(|a, b| (a - w).abs().total_cmp(&(b - w).abs()))
        .expect("a fold at that damping");
    assert!(
        (nearest - w).abs() <= 1e-6,
        "curve {w} vs continue {nearest}"
    );
    let html = std::fs::read_to_string(dir.path().join("b/report.html")).unwrap();
    assert!(html.contains("Design boundaries") && html.contains("cusp"));
    // With a stability map of the same axes in the report, the curves are
    // drawn over its cells.
    let m = studies().join("spur-sdof-map.toml");
    run_set(
        dir.path(),
        &["run", m.to_str().unwrap(), "--out", "m"],
        &[
            "--set",
            "map.y_param=\"damping\"",
            "--set",
            "map.y_from=0.02",
            "--set",
            "map.y_to=0.2",
            "--set",
            "map.x_points=8",
            "--set",
            "map.y_points=4",
        ],
    );
    run_ok(dir.path(), &["report", "."]);
    let over = dir
        .path()
        .join("report_points/spur-sdof-boundaries-over-spur-sdof-map.svg");
    assert!(over.is_file());
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(html.contains("over the stability map of the same axes"));
    // With the speed sweep in the report: the decision record's upper
    // edge of the safe speeds is the lower fold, and the boundary study
    // says where damping takes it — down to its curve's end and up to the
    // cusp where the hysteresis closes.
    let sw = studies().join("spur-sdof-speed.toml");
    run_ok(dir.path(), &["run", sw.to_str().unwrap(), "--out", "d/s"]);
    run_ok(dir.path(), &["run", s.to_str().unwrap(), "--out", "d/b"]);
    run_ok(dir.path(), &["report", "d"]);
    let d = json(&dir.path().join("d/decision.json"));
    let moves = d["boundaries"].as_array().expect("boundary moves");
    assert_eq!(moves.len(), 1, "{d}");
    let lower_fold = b["continuation"]["bifurcations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["kind"]["type"] == "fold")
        .map(|r| r["value"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!((moves[0]["edge"].as_f64().unwrap() - lower_fold).abs() <= 1e-9);
    let cusp = moves[0]["ends"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["special"] == "cusp")
        .expect("the arc ends at the cusp");
    assert!(
        (cusp["value"].as_f64().unwrap() - cusps[0]["second"].as_f64().unwrap()).abs() <= 1e-12
    );
    let md = std::fs::read_to_string(dir.path().join("d/report.md")).unwrap();
    assert!(
        md.contains("Boundary: the fold at Omega 0.5853 that ends safe speeds moves to"),
        "{md}"
    );
    // A range without special points: no curve, said so, no figure in the
    // report.
    run_set(
        dir.path(),
        &["boundaries", s.to_str().unwrap(), "--out", "e"],
        &["--to", "0.55"],
    );
    let e = json(&dir.path().join("e/boundaries.json"));
    assert!(e["curves"].as_array().unwrap().is_empty());
    assert!(
        e["notes"][0].as_str().unwrap().contains("none was traced"),
        "{e}"
    );
    run_ok(dir.path(), &["report", "e"]);
    let md = std::fs::read_to_string(dir.path().join("e/report.md")).unwrap();
    assert!(md.contains("none was traced") && !md.contains("](boundaries.png)"));
    // Bad input: the first parameter again, a range without the study's
    // value, an unknown kind.
    for (set, key) in [
        ("boundaries.second=\"omega\"", "boundaries.second"),
        ("boundaries.second_from=0.06", "boundaries.second_from"),
        ("boundaries.follow=[\"folds\"]", "boundaries.follow"),
        ("boundaries.second=\"operating.omega\"", "boundaries.second"),
        (
            "boundaries.second=\"solver.shooting_tolerance\"",
            "boundaries.second",
        ),
    ] {
        let o = gearchaos(
            dir.path(),
            &["run", s.to_str().unwrap(), "--out", "bad", "--set", set],
        );
        assert!(!o.status.success(), "{set}");
        let e = stderr(&o);
        assert!(e.contains(key) && !e.contains("panicked"), "{set}: {e}");
        assert!(!dir.path().join("bad").exists());
    }
}

/// A boundary study's files are the same on one and two threads (the two
/// ways from each start are traced side by side).
#[test]
fn boundaries_are_the_same_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let s = studies().join("spur-sdof-boundaries.toml");
    let mut files = vec![];
    for (threads, out) in [("1", "one"), ("2", "two")] {
        let o = std::process::Command::new(cli::BIN)
            .args(["boundaries", s.to_str().unwrap(), "--out", out])
            .env("RAYON_NUM_THREADS", threads)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        files.push(
            ["boundaries.csv", "boundaries.json"]
                .map(|f| std::fs::read(dir.path().join(out).join(f)).unwrap()),
        );
    }
    assert_eq!(files[0], files[1]);
}

//! Regression tests for what a careless or hostile user found (issue 10):
//! one test per defect, named after it, through the command line.
use crate::common::cli;
use cli::{gearchaos, stderr, studies};
use std::path::{Path, PathBuf};

/// A copy of the bundled studies in a scratch folder (runs write under it).
fn scratch() -> (tempfile::TempDir, PathBuf) {
    let t = tempfile::tempdir().unwrap();
    let s = t.path().join("studies");
    std::fs::create_dir(&s).unwrap();
    for e in std::fs::read_dir(studies()).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, s.join(p.file_name().unwrap())).unwrap();
    }
    (t, s)
}

/// Every file below `dir` (relative paths).
fn files(dir: &Path) -> Vec<String> {
    let mut out = vec![];
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd {
            let p = e.unwrap().path();
            if p.is_dir() {
                out.extend(
                    files(&p)
                        .into_iter()
                        .map(|f| format!("{}/{f}", p.file_name().unwrap().to_string_lossy())),
                );
            } else {
                out.push(p.file_name().unwrap().to_string_lossy().into_owned());
            }
        }
    }
    out.sort();
    out
}

const FAST: [&str; 4] = [
    "--set",
    "solver.record_periods=16",
    "--set",
    "solver.transient_periods_max=40",
];

#[test]
fn record_periods_of_ten_million_is_refused_before_any_work() {
    let (t, _) = scratch();
    let o = gearchaos(
        t.path(),
        &[
            "simulate",
            "studies/seed.toml",
            "--set",
            "solver.record_periods=10000000",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("memory") && e.contains("GB"), "{e}");
    assert!(!t.path().join("results").exists());
}

#[test]
fn a_map_of_ten_billion_cells_is_refused_before_allocating() {
    let (t, _) = scratch();
    let o = gearchaos(
        t.path(),
        &[
            "map",
            "studies/seed.toml",
            "--x",
            "omega:0.1:1.6:100000",
            "--y",
            "backlash:0.01:0.2:100000",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("memory"), "{}", stderr(&o));
}

#[test]
fn max_memory_limits_a_run() {
    let (t, _) = scratch();
    let o = gearchaos(
        t.path(),
        &[
            "sweep",
            "studies/seed-speed.toml",
            "--quiet",
            "--max-memory",
            "10k",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--max-memory"), "{}", stderr(&o));
    let o = gearchaos(
        t.path(),
        &["sweep", "studies/seed-speed.toml", "--max-memory", "lots"],
    );
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_map_with_the_same_quantity_on_both_axes_is_an_error() {
    let (t, _) = scratch();
    let o = gearchaos(
        t.path(),
        &[
            "map",
            "studies/seed.toml",
            "--x",
            "omega:0.5:1:3",
            "--y",
            "rpm:3000:5000:3",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("map.y_param") && e.contains("same quantity"),
        "{e}"
    );
}

#[test]
fn suite_members_with_the_same_name_are_an_error() {
    let (t, s) = scratch();
    std::fs::write(
        s.join("twice.toml"),
        "name = \"twice\"\n[analysis]\nkind = \"suite\"\n[suite]\nstudies = [\"seed.toml\", \"seed.toml\"]\n",
    )
    .unwrap();
    let o = gearchaos(t.path(), &["run", "studies/twice.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("suite.studies") && e.contains("seed/"), "{e}");
    assert!(!t.path().join("results").join("twice").exists());
}

#[test]
fn a_suite_listing_itself_is_refused_as_a_suite_in_a_suite() {
    let (t, s) = scratch();
    std::fs::write(
        s.join("me.toml"),
        "name = \"me\"\n[analysis]\nkind = \"suite\"\n[suite]\nstudies = [\"me.toml\"]\n",
    )
    .unwrap();
    let o = gearchaos(t.path(), &["run", "studies/me.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("itself a suite") && !e.contains("unknown field"),
        "{e}"
    );
}

#[test]
fn a_sweep_of_a_whole_number_key_needs_whole_grid_values() {
    let (t, _) = scratch();
    let args = |n: &'static str| {
        vec![
            "sweep",
            "studies/seed.toml",
            "--param",
            "geometry.teeth_pinion",
            "--from",
            "30",
            "--to",
            "35",
            "--points",
            n,
            "--quiet",
        ]
    };
    let o = gearchaos(t.path(), &args("3"));
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("--points") && e.contains("whole") && e.contains("32.5"),
        "{e}"
    );
    let mut ok = args("6");
    ok.extend(FAST);
    let o = gearchaos(t.path(), &ok);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_sweep_where_every_point_fails_exits_1_and_writes_nothing() {
    let (t, _) = scratch();
    // A backlash of 4 um with the largest load: the static deflection is
    // above the divergence bound (1e6 b) at every speed.
    let mut a = vec![
        "sweep",
        "studies/seed.toml",
        "--param",
        "omega",
        "--from",
        "0.5",
        "--to",
        "0.6",
        "--points",
        "3",
        "--quiet",
        "--set",
        "load.tangential_force_n=1e10",
        "--set",
        "mesh.half_backlash_mm=0.002",
    ];
    a.extend(FAST);
    let o = gearchaos(t.path(), &a);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("every one of the 3 points failed"));
    assert!(files(&t.path().join("results")).is_empty());
}

#[test]
fn a_downward_range_on_run_up_runs_in_increasing_values() {
    let (t, _) = scratch();
    let mut a = vec![
        "sweep",
        "studies/seed.toml",
        "--param",
        "omega",
        "--from",
        "0.6",
        "--to",
        "0.3",
        "--points",
        "4",
        "--direction",
        "up",
        "--quiet",
        "--out",
        "r",
    ];
    a.extend(FAST);
    let o = gearchaos(t.path(), &a);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(t.path().join("r/points.csv")).unwrap();
    let v: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(v.windows(2).all(|w| w[1] > w[0]), "{v:?}");
    assert!(csv
        .lines()
        .skip(1)
        .all(|l| l.split(',').nth(1) == Some("up")));
}

#[test]
fn a_study_name_cannot_leave_the_results_folder() {
    let (t, s) = scratch();
    for (name, folder) in [
        ("../../x", "_.._x"),
        ("/abs/path", "_abs_path"),
        ("", "study"),
        ("two\nlines", "two_lines"),
        ("..", "study"),
    ] {
        std::fs::write(
            s.join("named.toml"),
            format!(
                "extends = \"seed.toml\"\nname = {}\n",
                toml::Value::String(name.into())
            ),
        )
        .unwrap();
        let mut a = vec!["simulate", "studies/named.toml"];
        a.extend(FAST);
        let o = gearchaos(t.path(), &a);
        assert!(o.status.success(), "{name:?}: {}", stderr(&o));
        let made: Vec<String> = std::fs::read_dir(t.path().join("results"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        // The safe name, with a short hash of the name as given (issue 23).
        assert!(
            made.iter().any(|m| m.starts_with(&format!("{folder}-"))),
            "{name:?} -> {made:?}"
        );
        std::fs::remove_dir_all(t.path().join("results")).unwrap();
    }
    // Nothing was written outside the scratch folder's results.
    assert!(!t.path().parent().unwrap().join("x").exists());
}

#[test]
fn files_of_an_earlier_run_of_another_kind_do_not_mix_with_new_ones() {
    let (t, _) = scratch();
    let mut sweep = vec![
        "sweep",
        "studies/seed.toml",
        "--param",
        "omega",
        "--from",
        "0.5",
        "--to",
        "0.6",
        "--points",
        "2",
        "--quiet",
        "--out",
        "r",
    ];
    sweep.extend(FAST);
    assert!(gearchaos(t.path(), &sweep).status.success());
    assert!(t.path().join("r/points.csv").is_file());
    let mut sim = vec!["simulate", "studies/seed.toml", "--out", "r"];
    sim.extend(FAST);
    assert!(gearchaos(t.path(), &sim).status.success());
    let f = files(&t.path().join("r"));
    assert!(f.contains(&"time_history.csv".to_string()));
    assert!(!f.contains(&"points.csv".to_string()), "{f:?}");
    // No staging folder is left beside it.
    let left: Vec<_> = std::fs::read_dir(t.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial") || n.contains(".old"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn an_output_path_that_is_a_file_gives_a_clear_error() {
    let (t, _) = scratch();
    std::fs::write(t.path().join("taken"), "x").unwrap();
    let o = gearchaos(
        t.path(),
        &["simulate", "studies/seed.toml", "--out", "taken"],
    );
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("taken") && e.contains("not a folder") && !e.contains("os error"),
        "{e}"
    );
}

#[test]
fn errors_name_the_option_that_gave_the_value() {
    let (t, _) = scratch();
    let o = gearchaos(
        t.path(),
        &[
            "sweep",
            "studies/seed.toml",
            "--param",
            "omega",
            "--from",
            "0.5",
            "--to",
            "0.9",
            "--points",
            "0",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("`--points`") && !e.contains("`--from`"), "{e}");
    let o = gearchaos(
        t.path(),
        &[
            "sweep",
            "studies/seed.toml",
            "--param",
            "speedy",
            "--from",
            "0.5",
            "--to",
            "0.9",
        ],
    );
    let e = stderr(&o);
    assert!(e.contains("`--param`") && e.contains("speedy"), "{e}");
}

#[test]
fn an_error_in_a_set_value_points_at_the_override_not_the_file_line() {
    let (t, _) = scratch();
    let o = gearchaos(
        t.path(),
        &[
            "simulate",
            "studies/seed.toml",
            "--set",
            "mesh.damping_ratio=20",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("--set mesh.damping_ratio=20") && !e.contains("(line"),
        "{e}"
    );
}

#[test]
fn an_error_in_an_extends_base_names_the_base_file() {
    let (t, s) = scratch();
    std::fs::write(
        s.join("base.toml"),
        std::fs::read_to_string(s.join("seed.toml"))
            .unwrap()
            .replace("face_width_mm = 70", "face_width_mm = -70"),
    )
    .unwrap();
    std::fs::write(s.join("child.toml"), "extends = \"base.toml\"\n").unwrap();
    let o = gearchaos(t.path(), &["params", "studies/child.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("base.toml: key `geometry.face_width_mm` (line"),
        "{e}"
    );
}

#[test]
fn a_nine_level_extends_chain_is_accepted_and_a_cycle_is_named() {
    let (t, s) = scratch();
    let mut prev = "seed.toml".to_string();
    for i in 0..9 {
        let f = format!("level{i}.toml");
        std::fs::write(s.join(&f), format!("extends = \"{prev}\"\n")).unwrap();
        prev = f;
    }
    let o = gearchaos(t.path(), &["params", &format!("studies/{prev}")]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(s.join("a.toml"), "extends = \"b.toml\"\n").unwrap();
    std::fs::write(s.join("b.toml"), "extends = \"a.toml\"\n").unwrap();
    let o = gearchaos(t.path(), &["params", "studies/a.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("cycle") && e.contains("a.toml") && e.contains("b.toml"),
        "{e}"
    );
}

#[test]
fn a_whole_float_for_a_whole_number_key_is_refused_by_set_as_in_a_file() {
    let (t, s) = scratch();
    let o = gearchaos(
        t.path(),
        &[
            "simulate",
            "studies/seed.toml",
            "--set",
            "solver.record_periods=20.0",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    std::fs::write(
        s.join("f.toml"),
        "extends = \"seed.toml\"\n[solver]\nrecord_periods = 20.0\n",
    )
    .unwrap();
    let o = gearchaos(t.path(), &["simulate", "studies/f.toml"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn huge_values_are_printed_in_exponent_form() {
    let (t, _) = scratch();
    let o = gearchaos(
        t.path(),
        &[
            "simulate",
            "studies/seed.toml",
            "--set",
            "mesh.damping_ratio=1e300",
        ],
    );
    let e = stderr(&o);
    assert!(e.contains("1e300") && !e.contains("00000000000"), "{e}");
}

#[test]
fn a_settle_factor_of_one_is_refused() {
    let (t, _) = scratch();
    let o = gearchaos(
        t.path(),
        &[
            "simulate",
            "studies/seed.toml",
            "--set",
            "solver.settle_factor=1",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("0 < value < 1"), "{}", stderr(&o));
}

#[test]
fn a_seed_the_study_key_cannot_hold_is_refused() {
    let (t, _) = scratch();
    let o = gearchaos(
        t.path(),
        &["optimise", "studies/design-seed.toml", "--seed", "-3"],
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("`--seed`") && e.contains("optimise.seed"), "{e}");
}

#[test]
fn whole_number_options_state_their_range_also_for_a_value_too_large_to_hold() {
    let (t, _) = scratch();
    // A seed past i64 (the parser's own message, with the upper bound; not
    // the machine integer's negative end).
    for cmd in [
        vec![
            "basins",
            "studies/seed.toml",
            "--seed",
            "99999999999999999999",
        ],
        vec![
            "optimise",
            "studies/design-seed.toml",
            "--seed",
            "99999999999999999999",
        ],
    ] {
        let o = gearchaos(t.path(), &cmd);
        assert_eq!(o.status.code(), Some(2), "{cmd:?}");
        let e = stderr(&o);
        assert!(
            e.contains("--seed")
                && e.contains("far too large")
                && e.contains("<= 9223372036854775807")
                && !e.contains("-9223372036854775808"),
            "{cmd:?}: {e}"
        );
    }
    let o = gearchaos(t.path(), &["basins", "studies/seed.toml", "--seed", "-1"]);
    assert!(
        stderr(&o).contains("0 <= seed <= 9223372036854775807"),
        "{}",
        stderr(&o)
    );
    // A CPU count no node has, and none at all.
    for c in ["0", "5000"] {
        let o = gearchaos(
            t.path(),
            &[
                "slurm",
                "studies/seed-speed.toml",
                "--shards",
                "2",
                "--cpus-per-task",
                c,
                "--out",
                "run",
            ],
        );
        assert_eq!(o.status.code(), Some(2), "--cpus-per-task {c}");
        let e = stderr(&o);
        assert!(
            e.contains("--cpus-per-task") && e.contains("1 <= value <= 4096"),
            "{e}"
        );
        assert!(!t.path().join("run").exists());
    }
}

#[test]
fn the_report_finds_results_two_levels_deep() {
    let (t, _) = scratch();
    let mut a = vec!["simulate", "studies/seed.toml", "--out", "top/a/b"];
    a.extend(FAST);
    assert!(gearchaos(t.path(), &a).status.success());
    let o = gearchaos(t.path(), &["report", "top"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(t.path().join("top/report.html").is_file());
}

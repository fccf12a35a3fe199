//! Regression tests for issue 23's silently wrong results and misleading
//! messages in the specs of the kinds (the second hostile run): one test
//! per item, named after it, through the command line in a scratch copy of
//! the bundled studies.
use crate::common::cli;
use cli::{gearchaos, stderr, stdout};
use std::path::{Path, PathBuf};
use std::process::Output;

/// A scratch folder holding a copy of the bundled studies in `studies/`.
fn scratch() -> tempfile::TempDir {
    let t = tempfile::tempdir().unwrap();
    let s = t.path().join("studies");
    std::fs::create_dir(&s).unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    for e in std::fs::read_dir(src).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, s.join(p.file_name().unwrap())).unwrap();
    }
    t
}

/// A study extending `base` with `extra` TOML, written as `studies/NAME.toml`.
fn study(dir: &Path, name: &str, base: &str, extra: &str) -> PathBuf {
    let p = dir.join("studies").join(format!("{name}.toml"));
    std::fs::write(&p, format!("extends = \"{base}\"\n{extra}")).unwrap();
    p
}

/// Refused as bad input, naming `what`, with nothing written to `out`.
fn refused(o: &Output, what: &str, out: &Path) {
    assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
    assert!(stderr(o).contains(what), "{what} not in: {}", stderr(o));
    assert!(!out.exists(), "{} was written", out.display());
}

#[test]
fn item_06_runup_repeat_needs_a_cycle_and_back_needs_a_ramp() {
    let t = scratch();
    let out = t.path().join("o");
    study(
        t.path(),
        "ru",
        "seed.toml",
        "[runup]\nprofile = [[0, 1000], [0.05, 1200]]\nrepeat = 3\n",
    );
    let o = gearchaos(
        t.path(),
        &["runup", "studies/ru.toml", "--out", out.to_str().unwrap()],
    );
    refused(&o, "runup.repeat", &out);
    assert!(
        stderr(&o).contains("end at its start speed"),
        "{}",
        stderr(&o)
    );
    study(
        t.path(),
        "ru2",
        "seed.toml",
        "[runup]\nprofile = [[0, 1000], [0.05, 1200]]\nback = true\n",
    );
    let o = gearchaos(
        t.path(),
        &["runup", "studies/ru2.toml", "--out", out.to_str().unwrap()],
    );
    refused(&o, "runup.back", &out);
    // A cycle repeats: up, down, up, down.
    study(
        t.path(),
        "ru3",
        "seed.toml",
        "[runup]\nprofile = [[0, 1000], [0.05, 1200], [0.1, 1000]]\nrepeat = 2\n",
    );
    let o = gearchaos(
        t.path(),
        &[
            "runup",
            "studies/ru3.toml",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("runup.json")).unwrap()).unwrap();
    let rpm: Vec<f64> = j["spec"]["profile"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| k[1].as_f64().unwrap())
        .collect();
    assert_eq!(rpm, vec![1000.0, 1200.0, 1000.0, 1200.0, 1000.0]);
}

#[test]
fn item_10_every_ramp_of_the_family_is_checked_and_the_steepest_decides_the_inertia() {
    let t = scratch();
    let out = t.path().join("o");
    let args = |times: &str| {
        vec![
            "runup".to_string(),
            "studies/seed.toml".into(),
            "--from-rpm".into(),
            "1000".into(),
            "--to-rpm".into(),
            "1200".into(),
            "--time-s".into(),
            "0.05".into(),
            "--times-s".into(),
            times.into(),
            "--quiet".into(),
            "--out".into(),
            out.to_str().unwrap().into(),
        ]
    };
    let a = args("1e-9");
    let o = gearchaos(t.path(), &a.iter().map(String::as_str).collect::<Vec<_>>());
    refused(&o, "--times-s", &out);
    let a = args("0.01,0.05");
    let o = gearchaos(t.path(), &a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("runup.json")).unwrap()).unwrap();
    let share = j["inertia_torque_share"].as_f64().unwrap();
    // The 0.01 s ramp is five times as steep as the 0.05 s main ramp.
    let o = gearchaos(
        t.path(),
        &[
            "runup",
            "studies/seed.toml",
            "--from-rpm",
            "1000",
            "--to-rpm",
            "1200",
            "--time-s",
            "0.05",
            "--quiet",
            "--out",
            t.path().join("o2").to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j2: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(t.path().join("o2").join("runup.json")).unwrap(),
    )
    .unwrap();
    let main = j2["inertia_torque_share"].as_f64().unwrap();
    assert!((share / main - 5.0).abs() < 1e-9, "{share} vs {main}");
}

#[test]
fn item_07_certified_designs_lie_in_the_study_box() {
    let t = scratch();
    let out = t.path().join("o");
    for (opts, what) in [
        (
            vec!["--design", "total_backlash=100"],
            "outside the study's design box",
        ),
        (
            vec!["--design", "total_backlash=5000"],
            "outside the study's design box",
        ),
        (vec!["--width", "total_backlash=1e9"], "band widths"),
        (
            vec![
                "--design",
                "total_backlash=500",
                "--design",
                "total_backlash=400",
            ],
            "given twice",
        ),
    ] {
        let mut a = vec![
            "certify",
            "studies/design-seed-robust.toml",
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend(opts);
        let o = gearchaos(t.path(), &a);
        refused(&o, what, &out);
    }
}

#[test]
fn item_08_a_basin_scan_needs_two_quantities_and_no_fixed_speed_beside_a_speed_axis() {
    let t = scratch();
    let out = t.path().join("o");
    let o = gearchaos(
        t.path(),
        &[
            "basins",
            "studies/seed.toml",
            "--x",
            "rpm:2000:3000:2",
            "--y",
            "omega:0.3:0.4:2",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    refused(&o, "move the same quantity", &out);
    let o = gearchaos(
        t.path(),
        &[
            "basins",
            "studies/seed.toml",
            "--omega",
            "0.9",
            "--x",
            "rpm:2000:3000:2",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    refused(&o, "--omega", &out);
}

#[test]
fn item_09_whole_number_keys_are_searched_on_integers() {
    let t = scratch();
    let out = t.path().join("o");
    study(
        t.path(),
        "opt9",
        "seed.toml",
        "name = \"opt9\"\n[analysis]\nkind = \"optimise\"\n[optimise]\nspeed_range_rpm = [1000, 3000]\nspeeds = 2\nbudget = 6\nwindow_points = 3\nspeed_scan_points = 2\nverify_factor = 1\n[[optimise.variable]]\nkey = \"geometry.teeth_pinion\"\nmin = 30\nmax = 40\n[solver]\nrecord_periods = 40\nsettle_periods = 8\n",
    );
    let o = gearchaos(
        t.path(),
        &[
            "optimise",
            "studies/opt9.toml",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    // Teeth away from 34 with the stated radii are refused by the radius
    // check only for the study as stated; the search moves them freely.
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let h = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines = h.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|c| c.contains("teeth_pinion"))
        .expect("a teeth column");
    for l in lines {
        let v: f64 = l.split(',').nth(col).unwrap().parse().unwrap();
        assert_eq!(v, v.round(), "fractional teeth {v} in {l}");
    }
}

#[test]
fn item_12_stated_radii_must_match_teeth_module_and_helix() {
    let t = scratch();
    let out = t.path().join("o");
    for sets in [
        vec!["geometry.teeth_pinion=85", "geometry.teeth_gear=34"],
        vec!["geometry.normal_module_mm=60"],
    ] {
        let mut a = vec![
            "simulate",
            "studies/seed.toml",
            "--out",
            out.to_str().unwrap(),
        ];
        for s in &sets {
            a.extend(["--set", s]);
        }
        let o = gearchaos(t.path(), &a);
        refused(&o, "reference radius", &out);
    }
}

#[test]
fn item_13_a_reversed_sweep_range_is_recorded_as_it_runs() {
    let t = scratch();
    let out = t.path().join("o");
    let o = gearchaos(
        t.path(),
        &[
            "sweep",
            "studies/seed.toml",
            "--param",
            "omega",
            "--from",
            "0.6",
            "--to",
            "0.4",
            "--points",
            "3",
            "--set",
            "solver.record_periods=20",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let axis = &j["sweep"]["axis"];
    assert_eq!(
        (axis["from"].as_f64(), axis["to"].as_f64()),
        (Some(0.4), Some(0.6))
    );
}

#[test]
fn item_14_the_poincare_tolerance_is_bounded() {
    let t = scratch();
    let out = t.path().join("o");
    let o = gearchaos(
        t.path(),
        &[
            "simulate",
            "studies/seed.toml",
            "--omega",
            "0.78",
            "--set",
            "classify.poincare_tolerance=1",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    refused(&o, "classify.poincare_tolerance", &out);
}

#[test]
fn item_16_continuation_of_a_whole_number_key_is_refused_up_front() {
    let t = scratch();
    let out = t.path().join("o");
    let o = gearchaos(
        t.path(),
        &[
            "continue",
            "studies/seed.toml",
            "--param",
            "geometry.teeth_pinion",
            "--from",
            "30",
            "--to",
            "40",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    refused(&o, "whole numbers", &out);
}

#[test]
fn item_16_shown_speed_bounds_are_accepted() {
    let t = scratch();
    let out = t.path().join("o");
    let o = gearchaos(
        t.path(),
        &[
            "runup",
            "studies/seed.toml",
            "--from-rpm",
            "1000",
            "--to-rpm",
            "1e9",
            "--time-s",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let e = stderr(&o);
    refused(&o, "runup.to_rpm", &out);
    // "accepted: L <= value <= N (Omega 0.001 .. 100)": L and N themselves
    // are accepted.
    let range = e.split("accepted: ").nth(1).expect("the range").to_string();
    let (l, n) = (
        range.split(' ').next().unwrap().to_string(),
        range
            .split("<= value <= ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .expect("the bound")
            .to_string(),
    );
    for v in [&l, &n] {
        let o = gearchaos(
            t.path(),
            &[
                "params",
                "studies/seed.toml",
                "--set",
                &format!("operating.pinion_speed_rpm={v}"),
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{v}: {}", stderr(&o));
    }
}

#[test]
fn n11_a_tiny_run_up_speed_is_refused_at_its_own_key_and_short_times_read() {
    let t = scratch();
    let out = t.path().join("o");
    // 1e-320 rpm: refused at runup.from_rpm (it was blamed on the ramp
    // time), the value shown as written.
    let o = gearchaos(
        t.path(),
        &[
            "runup",
            "studies/seed.toml",
            "--from-rpm",
            "1e-320",
            "--to-rpm",
            "3000",
            "--time-s",
            "0.5",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    refused(&o, "runup.from_rpm", &out);
    let e = stderr(&o);
    assert!(e.contains("= 1e-320") && !e.contains("time_s"), "{e}");
    // A ramp of 4 ms reads as 0.00400 s, not 0.00 s.
    let o = gearchaos(
        t.path(),
        &[
            "runup",
            "studies/seed.toml",
            "--from-rpm",
            "3000",
            "--to-rpm",
            "3010",
            "--time-s",
            "0.004",
            "--times-s",
            "0.004,0.008",
            "-q",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(
        s.contains("ramp 0.00400 s") && s.contains("ramp 0.00800 s"),
        "{s}"
    );
    assert!(!s.contains("0.00 s") && !s.contains("-0"), "{s}");
}

#[test]
fn item_16_report_of_a_missing_folder_is_bad_input() {
    let t = scratch();
    let o = gearchaos(t.path(), &["report", "no-such-folder"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no such results folder"));
}

#[test]
fn item_16_report_md_escapes_markup_of_study_names() {
    let t = scratch();
    let out = t.path().join("o");
    let o = gearchaos(
        t.path(),
        &[
            "run",
            "studies/seed.toml",
            "--set",
            "name=<script>alert(1)</script>",
            "--set",
            "solver.record_periods=20",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(!md.contains("<script>"), "raw markup in report.md");
    assert!(md.contains("&lt;script&gt;"));
    // The reproduce line is one pasteable command: the name is quoted.
    assert!(
        md.contains("--set 'name=&lt;script&gt;alert(1)&lt;/script&gt;'"),
        "{md}"
    );
}

#[test]
fn m1_a_derived_quantity_out_of_range_names_the_override_that_caused_it() {
    let t = scratch();
    let o = gearchaos(
        t.path(),
        &[
            "params",
            "studies/seed.toml",
            "--set",
            "geometry.face_width_mm=1e-300",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).starts_with("error: --set geometry.face_width_mm=1e-300"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn m3_an_all_periodic_map_has_no_negative_zero_share() {
    let t = scratch();
    let out = t.path().join("o");
    let o = gearchaos(
        t.path(),
        &[
            "map",
            "studies/seed.toml",
            "--x",
            "omega:0.3:0.4:2",
            "--y",
            "damping:0.1:0.12:2",
            "--set",
            "solver.record_periods=20",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = gearchaos(t.path(), &["report", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("100 % of the 4 map cells are periodic, 0 % chaotic"),
        "{md}"
    );
}

#[test]
fn m6_the_cycle_limit_names_the_option_that_set_it() {
    let t = scratch();
    let out = t.path().join("o");
    let o = gearchaos(
        t.path(),
        &[
            "runup",
            "studies/seed.toml",
            "--from-rpm",
            "1000",
            "--to-rpm",
            "1200",
            "--time-s",
            "1e9",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    refused(&o, "option `--time-s`", &out);
}

#[test]
fn w1_the_report_does_not_resimulate_a_changed_study() {
    let t = scratch();
    let out = t.path().join("o");
    let s = study(
        t.path(),
        "w1",
        "seed.toml",
        "name = \"w1\"\n[mesh]\ndamping_ratio = 0.03\n[solver]\nrecord_periods = 20\n",
    );
    let o = gearchaos(
        t.path(),
        &[
            "sweep",
            "studies/w1.toml",
            "--param",
            "omega",
            "--from",
            "0.4",
            "--to",
            "0.5",
            "--points",
            "2",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&s).unwrap();
    std::fs::write(
        &s,
        text.replace("damping_ratio = 0.03", "damping_ratio = 0.15"),
    )
    .unwrap();
    // A changed study is refused (exit 2, issue 37), never a report
    // silently missing its motions; nothing is written.
    let _ = std::fs::remove_file(out.join("report.md"));
    let _ = std::fs::remove_file(out.join("report.html"));
    let o = gearchaos(t.path(), &["report", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("no longer gives the parameters the sweep ran with") && e.contains("w1.toml"),
        "{e}"
    );
    assert!(!out.join("report.md").exists() && !out.join("report.html").exists());
    // A study that is gone: the same refusal, naming why.
    std::fs::remove_file(&s).unwrap();
    let o = gearchaos(t.path(), &["report", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("could not be re-loaded"),
        "{}",
        stderr(&o)
    );
    // Restored as it was, the report is written again.
    std::fs::write(&s, text).unwrap();
    let o = gearchaos(t.path(), &["report", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(out.join("report.md").exists());
}

#[test]
fn w2_map_axes_from_options_keep_the_study_spacing() {
    let t = scratch();
    let out = t.path().join("o");
    study(
        t.path(),
        "maplog",
        "seed.toml",
        "name = \"maplog\"\n[analysis]\nkind = \"map\"\n[map]\nx_param = \"omega\"\nx_from = 0.1\nx_to = 1.0\nx_points = 3\nx_spacing = \"log\"\ny_param = \"damping\"\ny_from = 0.1\ny_to = 0.12\ny_points = 2\n[solver]\nrecord_periods = 20\n",
    );
    let o = gearchaos(
        t.path(),
        &[
            "map",
            "studies/maplog.toml",
            "--x",
            "omega:0.1:1:3",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("map.csv")).unwrap();
    assert!(
        csv.lines().any(|l| l.starts_with("3.162277660e-1")),
        "log spacing lost: {csv}"
    );
    let _ = stdout(&o);
}

/// Messages of issue 41 item 10, one row per case: the command line, what
/// the message must say, and what it must not (the option wrongly blamed,
/// serde's words, "study file" for another file).
#[test]
fn messages_name_the_right_option_file_and_key() {
    let t = scratch();
    std::fs::write(
        t.path().join("studies/obs.toml"),
        "extends = \"spur-sdof.toml\"\n",
    )
    .unwrap();
    study(
        t.path(),
        "cal-dev",
        "seed-calibrate.toml",
        "[calibrate]\nobservations = \"/dev/zero\"\n",
    );
    let cases: &[(&[&str], &[&str], &[&str])] = &[
        (
            &[
                "sweep",
                "studies/spur-sdof.toml",
                "--param",
                "omega",
                "--to",
                "1",
                "--points",
                "4",
            ],
            &[
                "key `sweep.from`",
                "missing",
                "option `--from`",
                "`from` in [sweep]",
            ],
            &["option `--param`", "option `--to`"],
        ),
        (
            &[
                "continue",
                "studies/spur-sdof.toml",
                "--param",
                "omega",
                "--from",
                "0.5",
            ],
            &["key `continuation.to`", "option `--to`"],
            &["option `--from`", "option `--param`"],
        ),
        (
            &["frf", "studies/spur-sdof.toml", "--from", "0.5"],
            &["key `frf.to`", "option `--to`"],
            &["option `--from`"],
        ),
        (
            &["optimise", "studies/spur-sdof.toml", "--budget", "3"],
            &[
                "studies/spur-sdof.toml",
                "key `optimise.speed_range_rpm`",
                "missing",
            ],
            &["option `--budget`", "missing field"],
        ),
        (
            &["calibrate", "studies/cal-dev.toml", "--budget", "2"],
            &["/dev/zero", "observations file", "is a device"],
            &["study file", "a study is"],
        ),
    ];
    for (args, must, must_not) in cases {
        let out = t.path().join("o");
        let mut a: Vec<&str> = args.to_vec();
        a.extend(["--out", out.to_str().unwrap()]);
        let o = gearchaos(t.path(), &a);
        refused(&o, must[0], &out);
        let e = stderr(&o);
        for m in *must {
            assert!(e.contains(m), "{args:?}: `{m}` not in: {e}");
        }
        for m in *must_not {
            assert!(!e.contains(m), "{args:?}: `{m}` in: {e}");
        }
        assert_eq!(
            e.trim_end().lines().count(),
            1,
            "{args:?}: not one paragraph: {e}"
        );
    }
}

//! Regression tests for what reaches a Slurm script and what is read
//! (issue 23, items 2, 3, 4, 5, 16 (the `extends` depth and long study
//! names) and 17; the hostile report's S1, S2, C1, H1, V1, W5 and M7): one
//! test per defect, named after its item, through the command line.
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_gearchaos");

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `gearchaos ARGS` in `dir`; killed (and the test failed) after 60 s, so
/// a hang is a failure, not a stuck test.
fn gearchaos(dir: &Path, args: &[&str]) -> Output {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs");
    let t0 = Instant::now();
    while child.try_wait().expect("waits").is_none() {
        if t0.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("gearchaos {args:?} hangs (killed after 60 s)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A copy of the bundled studies in a scratch folder (runs write under it).
fn scratch() -> (tempfile::TempDir, PathBuf) {
    let t = tempfile::tempdir().unwrap();
    let s = t.path().join("studies");
    std::fs::create_dir(&s).unwrap();
    for e in std::fs::read_dir(root().join("studies")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, s.join(p.file_name().unwrap())).unwrap();
    }
    (t, s)
}

/// Asserts a refusal as bad input: exit 2, one line, naming every part.
fn refused(o: &Output, parts: &[&str]) -> String {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "not one paragraph: {e}");
    for p in parts {
        assert!(e.contains(p), "`{p}` missing from: {e}");
    }
    e
}

const FAST: [&str; 4] = [
    "--set",
    "solver.record_periods=16",
    "--set",
    "solver.transient_periods_max=40",
];

#[test]
fn item3_c1_shard_counts_are_bounded_as_slurm_shards() {
    let (t, _) = scratch();
    let small = [
        "--set",
        "map.x_points=3",
        "--set",
        "map.y_points=2",
        "--set",
        "map.start=fresh",
    ];
    let runs: &[(&str, &str, &[&str])] = &[
        ("map", "studies/seed-map.toml", &small),
        ("sweep", "studies/seed-speed.toml", &["--start", "fresh"]),
        ("basins", "studies/seed.toml", &["--starts", "2"]),
        ("certify", "studies/design-seed-robust.toml", &[]),
    ];
    for (cmd, study, extra) in runs {
        for shard in [
            "1/4294967297",
            "1/18446744073709551615",
            "1/99999999999",
            "1/100001",
            "1/0",
            "0/4",
            "5/4",
            "1/99999999999999999999999999999999999999999",
            "x/4",
            "4",
            "1/2/3",
        ] {
            let mut a = vec![*cmd, *study];
            a.extend(*extra);
            a.extend(["--shard", shard, "--quiet", "--out", "o/s"]);
            let o = gearchaos(t.path(), &a);
            refused(&o, &["--shard", "1 <= K <= N <= 100000"]);
        }
    }
    // The same bound as `slurm --shards`.
    let o = gearchaos(
        t.path(),
        &[
            "slurm",
            "studies/seed-map.toml",
            "--shards",
            "100001",
            "--out",
            "o/sl",
        ],
    );
    refused(&o, &["--shards", "<= 100000"]);
    // The largest count on a 6-cell map: a shard beyond the units finishes
    // at once (empty), whatever it is called; nothing allocates by N.
    let mut a = vec!["map", "studies/seed-map.toml"];
    a.extend(small);
    a.extend(FAST);
    a.extend(["--shard", "99999/100000", "--quiet", "--out", "o/big"]);
    let t0 = Instant::now();
    let o = gearchaos(t.path(), &a);
    assert!(
        matches!(o.status.code(), Some(0 | 2)),
        "{:?}: {}",
        o.status,
        stderr(&o)
    );
    assert!(t0.elapsed() < Duration::from_secs(20), "{:?}", t0.elapsed());
}

/// The balancing rule written the obvious way (every shard scanned for
/// the least loaded): `sweep::shard_owners` must give exactly this, by
/// units instead of by shards.
fn owners_by_scanning(costs: &[f64], deal: &[usize], n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]).then(deal[a].cmp(&deal[b])));
    let mut load = vec![0.0f64; n];
    let mut owner = vec![0; costs.len()];
    for u in order {
        let s = (0..n)
            .min_by(|&a, &b| load[a].total_cmp(&load[b]).then(a.cmp(&b)))
            .unwrap();
        load[s] += costs[u].max(0.0);
        owner[u] = s + 1;
    }
    owner
}

#[test]
fn item3_c1_shard_owners_work_by_units_not_by_shards() {
    use gearchaos::sweep::{shard_owners, shard_units};
    // Equal, distinct, repeated, zero and negative costs, a NaN.
    let mut seed = 7u64;
    let mut next = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) as f64 / (1u64 << 31) as f64
    };
    for units in [0, 1, 2, 5, 17, 64] {
        for n in [1, 2, 3, 4, 7, 16, 64, 65, 200] {
            let costs: Vec<f64> = (0..units)
                .map(|i| match i % 7 {
                    0 => 1.0,
                    1 => 0.0,
                    2 => -1.0,
                    3 if units > 10 => f64::NAN,
                    _ => (next() * 4.0).round(),
                })
                .collect();
            let deal: Vec<usize> = (0..units)
                .map(|i| (i * 5 + 3) % units.max(1) + i * units)
                .collect();
            assert_eq!(
                shard_owners(&costs, &deal, n),
                owners_by_scanning(&costs, &deal, n),
                "{units} units, {n} shards"
            );
        }
    }
    // A shard count far beyond the units: instant, nothing of that size.
    let costs = vec![1.0; 6];
    let deal: Vec<usize> = (0..6).collect();
    let t0 = Instant::now();
    let owners = shard_owners(&costs, &deal, usize::MAX);
    assert_eq!(owners, vec![1, 2, 3, 4, 5, 6]);
    assert!(shard_units(&costs, &deal, 99_999, 100_000).is_empty());
    assert_eq!(shard_units(&costs, &deal, 6, 100_000), vec![5]);
    assert!(t0.elapsed() < Duration::from_secs(1));
}

#[test]
fn item4_h1_study_files_must_be_regular_files_below_the_size_limit() {
    let (t, s) = scratch();
    // Devices, given or as an `extends` base.
    let o = gearchaos(t.path(), &["params", "/dev/zero"]);
    refused(&o, &["/dev/zero", "a device", "regular file", "4 MiB"]);
    std::fs::write(s.join("zero.toml"), "extends = \"/dev/zero\"\n").unwrap();
    let o = gearchaos(t.path(), &["params", "studies/zero.toml"]);
    refused(&o, &["extends", "/dev/zero", "a device", "4 MiB"]);
    let o = gearchaos(t.path(), &["simulate", "/dev/stdin"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // A folder.
    let o = gearchaos(t.path(), &["params", "studies"]);
    refused(&o, &["a folder", "regular file"]);
    std::fs::write(s.join("dir.toml"), "extends = \".\"\n").unwrap();
    let o = gearchaos(t.path(), &["params", "studies/dir.toml"]);
    refused(&o, &["extends", "a folder"]);
    // A FIFO, given or as a base: refused without opening it (no hang).
    let fifo = s.join("fifo.toml");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        let o = gearchaos(t.path(), &["params", "studies/fifo.toml"]);
        refused(&o, &["FIFO", "regular file"]);
        std::fs::write(s.join("via-fifo.toml"), "extends = \"fifo.toml\"\n").unwrap();
        let o = gearchaos(t.path(), &["run", "studies/via-fifo.toml"]);
        refused(&o, &["extends", "FIFO"]);
    } else {
        println!("mkfifo is not available here: the FIFO cases are skipped");
    }
    // Larger than 4 MiB (a valid study padded with a comment): refused;
    // just under it: read.
    let seed = std::fs::read_to_string(s.join("seed.toml")).unwrap();
    let pad = |total: usize| {
        let mut text = seed.clone();
        text.push('#');
        text.push_str(&"x".repeat(total - text.len() - 1));
        text.push('\n');
        assert_eq!(text.len(), total);
        text
    };
    std::fs::write(s.join("big.toml"), pad(4 * 1024 * 1024 + 1)).unwrap();
    let o = gearchaos(t.path(), &["params", "studies/big.toml"]);
    refused(&o, &["big.toml", "at most 4 MiB", "4194304 bytes"]);
    std::fs::write(s.join("on-big.toml"), "extends = \"big.toml\"\n").unwrap();
    let o = gearchaos(t.path(), &["params", "studies/on-big.toml"]);
    refused(&o, &["extends", "at most 4 MiB"]);
    std::fs::write(s.join("fits.toml"), pad(4 * 1024 * 1024)).unwrap();
    let o = gearchaos(t.path(), &["params", "studies/fits.toml"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// Shards 1 and 2 of a small fresh map with `sets`, into `out`.
fn two_shards(t: &Path, study: &str, sets: &[&str], out: &str) {
    for k in 1..=2 {
        let shard = format!("{k}/2");
        let mut a = vec!["map", study];
        a.extend(sets);
        a.extend(["--shard", &shard, "--quiet", "--out", out]);
        let o = gearchaos(t, &a);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
}

#[test]
fn item5_v1_shards_merge_whatever_the_study_path_and_the_order_of_set_options() {
    let (t, s) = scratch();
    let sets = [
        "--set",
        "map.x_points=3",
        "--set",
        "map.y_points=2",
        "--set",
        "map.start=fresh",
        "--set",
        "solver.record_periods=16",
        "--set",
        "solver.transient_periods_max=40",
    ];
    two_shards(t.path(), "studies/seed-map.toml", &sets, "o/m");
    let mut single = vec!["map", "studies/seed-map.toml"];
    single.extend(sets);
    single.extend(["--quiet", "--out", "o/single"]);
    let o = gearchaos(t.path(), &single);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let merge = |study: &str, sets: &[&str], out: &str, dir: &Path| {
        let shards = t.path().join("o/m");
        let mut a = vec!["merge", study, shards.to_str().unwrap()];
        a.extend(sets);
        a.extend(["--quiet", "--out", out]);
        gearchaos(dir, &a)
    };
    // As typed in the shards' run: the files of the single run, byte for byte.
    let o = merge("studies/seed-map.toml", &sets, "o/same", t.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for f in ["map.csv", "summary.json"] {
        assert_eq!(
            std::fs::read(t.path().join("o/same").join(f)).unwrap(),
            std::fs::read(t.path().join("o/single").join(f)).unwrap(),
            "{f}"
        );
    }
    // Another spelling of the path, the absolute path, another folder, and
    // the --set options in another order: the same inputs, so they merge
    // into the same map.
    let abs = s.join("seed-map.toml");
    let mut reversed: Vec<&str> = vec![];
    for pair in sets.chunks(2).rev() {
        reversed.extend(pair);
    }
    let cases: Vec<(String, Vec<&str>, PathBuf)> = vec![
        (
            "./studies/seed-map.toml".into(),
            sets.to_vec(),
            t.path().into(),
        ),
        (abs.display().to_string(), sets.to_vec(), t.path().into()),
        ("seed-map.toml".into(), sets.to_vec(), s.clone()),
        (
            "studies//seed-map.toml".into(),
            reversed.clone(),
            t.path().into(),
        ),
        ("studies/seed-map.toml".into(), reversed, t.path().into()),
    ];
    for (i, (study, sets, dir)) in cases.iter().enumerate() {
        let out = t.path().join(format!("o/merged-{i}"));
        let o = merge(study, sets, out.to_str().unwrap(), dir);
        assert_eq!(o.status.code(), Some(0), "{study} {sets:?}: {}", stderr(&o));
        assert_eq!(
            std::fs::read(out.join("map.csv")).unwrap(),
            std::fs::read(t.path().join("o/single/map.csv")).unwrap(),
            "{study}"
        );
    }
    // A copy of the same text elsewhere is the same study; a changed input
    // is not (another damping in the base file, another solver setting).
    let other = t.path().join("other");
    std::fs::create_dir(&other).unwrap();
    for f in ["seed-map.toml", "seed.toml"] {
        std::fs::copy(s.join(f), other.join(f)).unwrap();
    }
    let o = merge("other/seed-map.toml", &sets, "o/copy", t.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let seed = std::fs::read_to_string(s.join("seed.toml")).unwrap();
    let changed = seed.replacen("damping_ratio = 0.03 ", "damping_ratio = 0.031 ", 1);
    assert_ne!(seed, changed);
    std::fs::write(other.join("seed.toml"), changed).unwrap();
    let o = merge("other/seed-map.toml", &sets, "o/changed", t.path());
    refused(&o, &["a shard of another study or settings"]);
    std::fs::copy(s.join("seed.toml"), other.join("seed.toml")).unwrap();
    let mut more = sets.to_vec();
    more.extend(["--set", "classify.lle_tolerance=0.002"]);
    let o = merge("other/seed-map.toml", &more, "o/changed", t.path());
    refused(&o, &["a shard of another study or settings"]);
}

#[test]
fn item5_v1_the_fingerprint_is_of_the_content_not_of_the_path_or_the_override_order() {
    use gearchaos::results::shard::fingerprint;
    use gearchaos::study::Study;
    let dir = root().join("studies");
    let load = |p: &Path, o: &[&str]| {
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        Study::load(p, &o).unwrap()
    };
    let a = load(
        &dir.join("seed.toml"),
        &["mesh.damping_ratio=0.05", "operating.omega=0.8"],
    );
    let b = load(
        &dir.join("../studies/./seed.toml"),
        &["operating.omega=0.8", "mesh.damping_ratio=0.05"],
    );
    assert_eq!(fingerprint(&a, &()), fingerprint(&b, &()));
    // The records written into result files still say what was typed.
    assert_ne!(a.file, b.file);
    assert_ne!(a.overrides, b.overrides);
    // Any input changed changes it: a parameter, the speed (also when set
    // by its alternative), a solver setting, the kind's spec.
    for o in [
        &["mesh.damping_ratio=0.051", "operating.omega=0.8"][..],
        &["mesh.damping_ratio=0.05", "operating.omega=0.81"],
        &["mesh.damping_ratio=0.05", "operating.pinion_speed_rpm=3000"],
        &[
            "mesh.damping_ratio=0.05",
            "operating.omega=0.8",
            "solver.record_periods=65",
        ],
    ] {
        let c = load(&dir.join("seed.toml"), o);
        assert_ne!(fingerprint(&a, &()), fingerprint(&c, &()), "{o:?}");
    }
    assert_ne!(fingerprint(&a, &1), fingerprint(&a, &2));
    // Two orders of a key and its alternative give different speeds, and
    // different fingerprints.
    let x = load(
        &dir.join("seed.toml"),
        &["operating.omega=0.8", "operating.pinion_speed_rpm=3000"],
    );
    let y = load(
        &dir.join("seed.toml"),
        &["operating.pinion_speed_rpm=3000", "operating.omega=0.8"],
    );
    assert_ne!(x.case.omega, y.case.omega);
    assert_ne!(fingerprint(&x, &()), fingerprint(&y, &()));
}

#[test]
fn w5_set_extends_is_refused_everywhere_with_one_message() {
    let (t, _) = scratch();
    let mut messages = vec![];
    for args in [
        &["params", "studies/seed.toml"][..],
        &["simulate", "studies/seed.toml", "--out", "o/x"],
        &["run", "studies/seed.toml", "--out", "o/x"],
        &["sweep", "studies/seed-speed.toml", "--out", "o/x"],
        &["map", "studies/seed-map.toml", "--out", "o/x"],
        &["basins", "studies/seed.toml", "--out", "o/x"],
        &[
            "slurm",
            "studies/seed-map.toml",
            "--shards",
            "2",
            "--out",
            "o/x",
        ],
    ] {
        let mut a = args.to_vec();
        a.extend(["--set", "extends=seed-geometry.toml"]);
        let o = gearchaos(t.path(), &a);
        let e = refused(
            &o,
            &["--set extends=seed-geometry.toml", "a study file's own key"],
        );
        messages.push(e);
    }
    assert!(messages.iter().all(|m| *m == messages[0]), "{messages:?}");
    assert!(!t.path().join("o/x").exists());
}

#[test]
fn w5_set_analysis_kind_bogus_is_refused_as_run_refuses_it() {
    let (t, _) = scratch();
    let mut messages = vec![];
    for args in [
        &["run", "studies/seed.toml", "--out", "o/x"][..],
        &["params", "studies/seed.toml"],
        &["simulate", "studies/seed.toml", "--out", "o/x"],
        &["basins", "studies/seed.toml", "--out", "o/x"],
        &["map", "studies/seed-map.toml", "--out", "o/x"],
    ] {
        let mut a = args.to_vec();
        a.extend(["--set", "analysis.kind=bogus"]);
        let o = gearchaos(t.path(), &a);
        messages.push(refused(
            &o,
            &["--set analysis.kind=bogus", "unknown variant `bogus`"],
        ));
    }
    assert!(messages.iter().all(|m| *m == messages[0]), "{messages:?}");
    let o = gearchaos(
        t.path(),
        &[
            "params",
            "studies/seed.toml",
            "--set",
            "analysis.kind=suite",
        ],
    );
    refused(
        &o,
        &["--set analysis.kind=suite", "a suite is a file of its own"],
    );
    // A kind that exists is taken (the command sets its own after it).
    let mut a = vec![
        "simulate",
        "studies/seed.toml",
        "--set",
        "analysis.kind=map",
    ];
    a.extend(FAST);
    a.extend(["--out", "o/ok"]);
    let o = gearchaos(t.path(), &a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn m7_set_errors_about_their_own_key_name_the_set_option() {
    let (t, s) = scratch();
    let cases: &[(&[&str], &str)] = &[
        (
            &["params", "studies/seed.toml", "--set", "bogus.key=1"],
            "--set bogus.key=1 (key `bogus`)",
        ),
        (
            &[
                "slurm",
                "studies/seed-map.toml",
                "--shards",
                "2",
                "--set",
                "bogus.key=1",
            ],
            "--set bogus.key=1 (key `bogus`)",
        ),
        (
            &[
                "params",
                "studies/seed-geometry.toml",
                "--set",
                "gear.thermal.gear_temperature_c=100",
            ],
            "--set gear.thermal.gear_temperature_c=100 (key `gear.thermal.housing_temperature_c`): missing",
        ),
        (
            &["simulate", "studies/seed.toml", "--set", "sweep.pointz=5"],
            "--set sweep.pointz=5 (key `sweep.pointz`)",
        ),
        (
            &["params", "studies/seed.toml", "--set", "map.x_points=many"],
            "--set map.x_points=many (key `map.x_points`)",
        ),
        (
            &["sweep", "studies/seed.toml", "--set", "sweep.points=5"],
            "--set sweep.points=5 (key `sweep.param`)",
        ),
    ];
    for (args, names) in cases {
        let mut a = args.to_vec();
        if a[0] != "params" {
            a.extend(["--out", "o/x"]);
        }
        let o = gearchaos(t.path(), &a);
        let e = refused(&o, &[names]);
        assert!(!e.contains("studies/"), "blames the study file: {e}");
    }
    // The rule: a run validates in full the section it runs; any other
    // section present is checked for its keys and their types only. So a
    // simulate (or params) does not need a complete [sweep] ...
    for cmd in ["simulate", "params"] {
        let mut a = vec![cmd, "studies/seed.toml", "--set", "sweep.points=5"];
        if cmd == "simulate" {
            a.extend(FAST);
            a.extend(["--out", "o/sim"]);
        }
        let o = gearchaos(t.path(), &a);
        assert_eq!(o.status.code(), Some(0), "{cmd}: {}", stderr(&o));
    }
    // ... nor one in the file, out of range or incomplete, while a run of
    // that section refuses it, at the file's line.
    std::fs::write(
        s.join("spare.toml"),
        "extends = \"seed.toml\"\n[sweep]\npoints = -3\n",
    )
    .unwrap();
    let mut a = vec!["simulate", "studies/spare.toml"];
    a.extend(FAST);
    a.extend(["--out", "o/spare"]);
    let o = gearchaos(t.path(), &a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = gearchaos(t.path(), &["sweep", "studies/spare.toml", "--out", "o/x"]);
    refused(&o, &["studies/spare.toml", "sweep."]);
    // A typo in a section the run does not run is still caught.
    std::fs::write(
        s.join("typo.toml"),
        "extends = \"seed.toml\"\n[sweep]\npointz = 3\n",
    )
    .unwrap();
    let o = gearchaos(t.path(), &["simulate", "studies/typo.toml", "--out", "o/x"]);
    refused(&o, &["studies/typo.toml", "pointz", "unknown field"]);
    let o = gearchaos(t.path(), &["params", "studies/typo.toml"]);
    refused(&o, &["studies/typo.toml", "pointz", "unknown field"]);
    assert!(!t.path().join("o/x").exists());
}

/// `gearchaos slurm studies/seed-map.toml --shards 2 ARGS --out OUT` in `t`.
fn slurm(t: &Path, args: &[&str], out: &str) -> Output {
    let mut a = vec!["slurm", "studies/seed-map.toml", "--shards", "2"];
    a.extend(args);
    a.extend(["--out", out]);
    gearchaos(t, &a)
}

/// The text of every script a `slurm` run wrote into `run`.
fn scripts(run: &Path) -> String {
    ["array.sbatch", "merge.sbatch"]
        .iter()
        .map(|f| std::fs::read_to_string(run.join("slurm").join(f)).unwrap())
        .collect()
}

#[test]
fn item2_control_characters_never_reach_an_sbatch_script() {
    let (t, s) = scratch();
    let evil = ["\nrm -rf ~", "\rrm", "\trm", "\u{1b}[2J", "\u{85}x"];
    for e in evil {
        let part = format!("x{e}");
        let time = format!("1:00{e}");
        let name = format!("name=x{e}");
        let cases: Vec<(Vec<&str>, &str)> = vec![
            (vec!["--partition", &part], "option `--partition`"),
            (vec!["--time", &time], "option `--time`"),
            (vec!["--set", &name], "--set"),
        ];
        for (args, names) in cases {
            let o = slurm(t.path(), &args, "o/run");
            refused(&o, &[names]);
            assert!(!t.path().join("o/run").exists(), "{args:?}: written");
        }
        let out = format!("o/run{e}");
        let o = slurm(t.path(), &[], &out);
        refused(&o, &["option `--out`", "control character"]);
        assert!(!t.path().join(&out).exists(), "{e:?}: written");
    }
    // The study file's path (it is written into the scripts, quoted).
    let odd = t.path().join("a\nb");
    std::fs::create_dir(&odd).unwrap();
    for f in ["seed-map.toml", "seed.toml"] {
        std::fs::copy(s.join(f), odd.join(f)).unwrap();
    }
    let o = gearchaos(
        t.path(),
        &[
            "slurm",
            "a\nb/seed-map.toml",
            "--shards",
            "2",
            "--out",
            "o/odd",
        ],
    );
    refused(&o, &["the path of the study file", "control character"]);
    assert!(!t.path().join("o/odd").exists());
    // Plain values still pass, and every line of the scripts is its own.
    let o = slurm(
        t.path(),
        &["--partition", "batch", "--set", "name=plain words"],
        "o/good",
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = scripts(&t.path().join("o/good"));
    assert!(text.contains("#SBATCH --partition=batch\n"), "{text}");
    assert!(text.contains("--set 'name=plain words'"), "{text}");
    for line in text.lines() {
        assert!(
            line.is_empty()
                || line.starts_with('#')
                || line.starts_with("set -eu")
                || line.starts_with("export RAYON_NUM_THREADS=")
                || line.starts_with("exec '"),
            "a line of its own: {line}"
        );
    }
}

#[test]
fn item2_time_is_one_of_slurms_forms() {
    let (t, _) = scratch();
    for (i, ok) in [
        "90",
        "0",
        "30:00",
        "90:30",
        "01:30:00",
        "100:00:00",
        "2-12",
        "2-12:30",
        "2-12:30:15",
        "0-0",
    ]
    .iter()
    .enumerate()
    {
        let out = format!("o/ok{i}");
        let o = slurm(t.path(), &["--time", ok], &out);
        assert_eq!(o.status.code(), Some(0), "{ok}: {}", stderr(&o));
        let text = scripts(&t.path().join(&out));
        assert!(text.contains(&format!("#SBATCH --time={ok}\n")), "{text}");
    }
    for bad in [
        "forever",
        "INFINITE",
        "",
        " ",
        "1:60",
        "1:00:60",
        "1:60:00",
        "2-24",
        "2-12:60",
        "1:2:3:4",
        "1-2:3:4:5",
        "-5",
        "+5",
        "1.5",
        "1h",
        "1 :00",
        "1:00:00 --wrap=rm",
        "1-",
        "-1:00",
        "1--2",
        "123456789",
    ] {
        // `--time=VALUE`, so that `-5` reaches gearchaos as the value.
        let opt = format!("--time={bad}");
        let o = slurm(t.path(), &[&opt], "o/bad");
        refused(
            &o,
            &[
                "option `--time`",
                "is not a Slurm time limit",
                "minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS",
            ],
        );
        assert!(!t.path().join("o/bad").exists(), "{bad}: written");
    }
}

#[test]
fn s1_a_partition_is_names_without_blanks() {
    let (t, _) = scratch();
    for bad in [
        "x --wrap=id",
        "",
        "a b",
        "a\rb",
        "a;b",
        "a,",
        ",a",
        "a'b",
        "ä",
    ] {
        let o = slurm(t.path(), &["--partition", bad], "o/bad");
        refused(&o, &["option `--partition`", "is not a partition name"]);
        assert!(!t.path().join("o/bad").exists(), "{bad}: written");
    }
    for (i, ok) in ["batch", "short,long", "gpu-a100_x.1"].iter().enumerate() {
        let out = format!("o/ok{i}");
        let o = slurm(t.path(), &["--partition", ok], &out);
        assert_eq!(o.status.code(), Some(0), "{ok}: {}", stderr(&o));
        let text = scripts(&t.path().join(&out));
        assert!(text.contains(&format!("#SBATCH --partition={ok}\n")));
    }
}

#[test]
fn item2_run_folders_with_blanks_or_percent_are_refused_not_written_unquoted() {
    let (t, _) = scratch();
    for bad in ["o/sl 3%x", "o/a%b", "o/a b", "o/a\"b", "o/a'b", "o/a\\b"] {
        let o = slurm(t.path(), &[], bad);
        refused(
            &o,
            &["option `--out`", "#SBATCH --output=", "give another --out"],
        );
        assert!(!t.path().join(bad).exists(), "{bad}: written");
    }
    // The default run folder from a study name with a blank: the same.
    let o = gearchaos(
        t.path(),
        &[
            "slurm",
            "studies/seed-map.toml",
            "--shards",
            "2",
            "--set",
            "name=two words",
        ],
    );
    refused(&o, &["option `--out`", "a blank"]);
    assert!(!t.path().join("results").exists());
    // Elsewhere in the scripts paths are quoted: a study file in a folder
    // with a blank and a `%` is fine.
    let odd = t.path().join("my studies %x");
    std::fs::create_dir(&odd).unwrap();
    for f in ["seed-map.toml", "seed.toml"] {
        std::fs::copy(t.path().join("studies").join(f), odd.join(f)).unwrap();
    }
    let o = gearchaos(
        t.path(),
        &[
            "slurm",
            "my studies %x/seed-map.toml",
            "--shards",
            "2",
            "--out",
            "o/fine",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = scripts(&t.path().join("o/fine"));
    assert!(text.contains("/my studies %x/seed-map.toml'"), "{text}");
}

#[test]
fn s2_basins_and_certify_words_are_parsed_and_prepared_when_the_scripts_are_written() {
    let (t, _) = scratch();
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "--basins",
            "--starts 2; rm -rf ~",
            &["`--starts 2;`", "whole number"],
        ),
        (
            "--basins",
            "--out /tmp/evil",
            &["`--out` is set by the Slurm scripts"],
        ),
        (
            "--basins",
            "--shard 1/2",
            &["`--shard` is set by the Slurm scripts"],
        ),
        (
            "--basins",
            "--resume",
            &["`--resume` is set by the Slurm scripts"],
        ),
        (
            "--basins",
            "--quiet",
            &["`--quiet` is set by the Slurm scripts"],
        ),
        (
            "--basins",
            "--set mesh.damping_ratio=0.05",
            &[
                "`--set` is set by the Slurm scripts",
                "give --set to `slurm`",
            ],
        ),
        ("--basins", "rm -rf ~", &["`rm` is not an option"]),
        (
            "--basins",
            "--bogus 3",
            &["`--bogus` is not an option of `gearchaos basins`"],
        ),
        (
            "--basins",
            "--design total_backlash=500",
            &["`--design` is not an option"],
        ),
        (
            "--basins",
            "--starts 3 --starts 4",
            &["`--starts` is given more than once"],
        ),
        ("--basins", "--starts", &["`--starts` needs a value"]),
        (
            "--basins",
            "--starts --seed 2",
            &["`--starts` needs a value"],
        ),
        ("--basins", "--no-neighbours=yes", &["is a flag"]),
        ("--basins", "--omega fast", &["`--omega fast`", "a number"]),
        ("--basins", "--starts=200000", &["--starts", "100000"]),
        (
            "--basins",
            "--x rpm:2000:3000:3 --y omega:0.3:0.4:2",
            &["--y", "the same quantity"],
        ),
        ("--basins", "--omega 0.9 --x rpm:2000:3000:3", &["--omega"]),
        (
            "--certify",
            "--design total_backlash=500",
            &["`--certify`", "[optimise]"],
        ),
        ("--certify", "--factor 1", &["`--certify`"]),
    ];
    for (option, words, parts) in cases {
        let o = slurm(t.path(), &[option, words], "o/run");
        let mut p = vec![format!("option `{option}`")];
        p.extend(parts.iter().map(|s| s.to_string()));
        let p: Vec<&str> = p.iter().map(String::as_str).collect();
        refused(&o, &p);
        assert!(!t.path().join("o/run").exists(), "{words}: written");
    }
    // Good words are written into the array script, one quoted word each.
    let o = slurm(
        t.path(),
        &["--basins", "--x rpm:2000:3000:3 --starts=2 --no-neighbours"],
        "o/basins",
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = scripts(&t.path().join("o/basins"));
    assert!(
        text.contains(" basins '")
            && text.contains(
                " '--x' 'rpm:2000:3000:3' '--starts=2' '--no-neighbours' --quiet --shard"
            ),
        "{text}"
    );
    let o = gearchaos(
        t.path(),
        &[
            "slurm",
            "studies/design-seed-robust.toml",
            "--shards",
            "3",
            "--certify",
            "--design total_backlash=500 --factor 1",
            "--out",
            "o/certify",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // A design outside the robust study's box is refused up front too.
    let o = gearchaos(
        t.path(),
        &[
            "slurm",
            "studies/design-seed-robust.toml",
            "--shards",
            "3",
            "--certify",
            "--design total_backlash=5000",
            "--out",
            "o/far",
        ],
    );
    refused(&o, &["option `--certify`", "total_backlash"]);
    assert!(!t.path().join("o/far").exists());
}

/// A chain of `n` levels of `extends` in `dir`: `c0.toml` extends
/// `c1.toml` ... `c{n}.toml`, a copy of the seed study.
fn chain(dir: &Path, n: usize) {
    std::fs::create_dir_all(dir).unwrap();
    let seed = std::fs::read_to_string(root().join("studies/seed.toml")).unwrap();
    std::fs::write(dir.join(format!("c{n}.toml")), seed).unwrap();
    for i in 0..n {
        std::fs::write(
            dir.join(format!("c{i}.toml")),
            format!("extends = \"c{}.toml\"\n", i + 1),
        )
        .unwrap();
    }
}

#[test]
fn item16_a_64_level_extends_chain_is_accepted_and_a_deeper_one_refused_as_such() {
    let (t, _) = scratch();
    chain(&t.path().join("ok"), 64);
    let o = gearchaos(t.path(), &["params", "ok/c0.toml"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    chain(&t.path().join("deep"), 65);
    let o = gearchaos(t.path(), &["params", "deep/c0.toml"]);
    refused(
        &o,
        &[
            "deep/c64.toml",
            "key `extends`",
            "base number 64",
            "level 65",
            "accepted: at most 64 levels of `extends` (a study file and 64 bases)",
        ],
    );
}

#[test]
fn item16_study_names_of_241_to_255_characters_get_a_shortened_folder() {
    let (t, _) = scratch();
    for n in [241, 250, 255] {
        let name = format!("name={}", "n".repeat(n));
        let mut a = vec!["simulate", "studies/seed.toml", "--set", &name];
        a.extend(FAST);
        let o = gearchaos(t.path(), &a);
        assert_eq!(o.status.code(), Some(0), "{n}: {}", stderr(&o));
    }
    let folders: Vec<String> = std::fs::read_dir(t.path().join("results"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(folders.len(), 3, "{folders:?}");
    for f in &folders {
        assert!(f.len() <= 200 && f.starts_with("nnnn"), "{f}");
        assert!(t
            .path()
            .join("results")
            .join(f)
            .join("summary.json")
            .is_file());
    }
    // A long name of multi-byte characters is cut at a character boundary.
    let name = format!("name={}", "ü".repeat(127));
    let mut a = vec!["simulate", "studies/seed.toml", "--set", &name];
    a.extend(FAST);
    let o = gearchaos(t.path(), &a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // An --out given with a name too long for its staging folder is
    // refused before anything runs.
    let long = format!("o/{}", "x".repeat(236));
    let mut a = vec!["simulate", "studies/seed.toml", "--out", &long];
    a.extend(FAST);
    let o = gearchaos(t.path(), &a);
    refused(
        &o,
        &["option `--out`", "236 bytes", "accepted: at most 235 bytes"],
    );
    let fits = format!("o/{}", "x".repeat(235));
    let mut a = vec!["simulate", "studies/seed.toml", "--out", &fits];
    a.extend(FAST);
    let o = gearchaos(t.path(), &a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn item17_ci_stops_the_slurm_daemons_by_the_pids_it_started() {
    // No process is stopped by its name anywhere in the CI scripts.
    for f in ["run", "slurm-up", "slurm-down"] {
        let text = std::fs::read_to_string(root().join(".ci").join(f)).unwrap();
        for word in ["pkill", "killall", "pgrep"] {
            assert!(!text.contains(word), ".ci/{f} uses {word}");
        }
    }
    let run = std::fs::read_to_string(root().join(".ci/run")).unwrap();
    assert!(run.contains(".ci/slurm-down \"$GEARCHAOS_SLURM_PIDS\""));
    // .ci/slurm-down stops exactly the recorded pids: of two processes of
    // the same name only the recorded one, and not a recorded pid that now
    // runs another program.
    let spawn = || {
        Command::new("sleep")
            .arg("600")
            .stdin(Stdio::null())
            .spawn()
            .unwrap()
    };
    let (mut listed, mut other, mut renamed) = (spawn(), spawn(), spawn());
    let t = tempfile::tempdir().unwrap();
    let pids = t.path().join("pids");
    std::fs::write(
        &pids,
        format!(
            "sleep {}\nslurmd {}\nslurmctld not-a-pid\n",
            listed.id(),
            renamed.id()
        ),
    )
    .unwrap();
    let o = Command::new(root().join(".ci/slurm-down"))
        .arg(&pids)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let t0 = Instant::now();
    while listed.try_wait().unwrap().is_none() {
        assert!(t0.elapsed() < Duration::from_secs(10), "not stopped");
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        other.try_wait().unwrap().is_none(),
        "an unlisted process was stopped"
    );
    assert!(
        renamed.try_wait().unwrap().is_none(),
        "a reused pid was stopped"
    );
    assert!(!pids.exists());
    for c in [&mut other, &mut renamed] {
        let _ = c.kill();
        let _ = c.wait();
    }
}

/// Makes a FIFO at `p`; false when mkfifo is not available here.
fn mkfifo(p: &Path) -> bool {
    let made = Command::new("mkfifo").arg(p).status();
    made.is_ok_and(|s| s.success())
}

#[test]
fn n3_shard_search_and_result_files_must_be_regular_files_below_the_size_limit() {
    let (t, _) = scratch();
    let d = t.path();
    let sets = [
        "--set",
        "map.x_points=3",
        "--set",
        "map.y_points=2",
        "--set",
        "solver.record_periods=16",
        "--set",
        "solver.transient_periods_max=40",
    ];
    two_shards(d, "studies/seed-map.toml", &sets, "m");
    let merge = |dir: &str, out: &str| {
        let mut a = vec!["merge", "studies/seed-map.toml", dir];
        a.extend(sets);
        a.extend(["--quiet", "--out", out]);
        gearchaos(d, &a)
    };
    // A shard file that is a link to /dev/zero: refused, not read to the
    // end of memory.
    std::fs::create_dir(d.join("z")).unwrap();
    std::fs::copy(d.join("m/shard-2-of-2.json"), d.join("z/shard-2-of-2.json")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", d.join("z/shard-1-of-2.json")).unwrap();
    let o = merge("z", "zr");
    refused(
        &o,
        &["shard-1-of-2.json", "a device", "regular file", "1024 MiB"],
    );
    assert!(!d.join("zr").exists());
    // A shard file larger than the bound is refused as too large (a
    // sparse file: no disk is used).
    std::fs::create_dir(d.join("big")).unwrap();
    std::fs::copy(
        d.join("m/shard-2-of-2.json"),
        d.join("big/shard-2-of-2.json"),
    )
    .unwrap();
    let f = std::fs::File::create(d.join("big/shard-1-of-2.json")).unwrap();
    f.set_len((1 << 30) + 1).unwrap();
    drop(f);
    let o = merge("big", "bigr");
    refused(
        &o,
        &["shard-1-of-2.json", "bytes or more", "at most 1024 MiB"],
    );
    // --from-search: /dev/zero refused with the option named.
    let o = gearchaos(
        d,
        &[
            "optimise",
            "studies/design-seed.toml",
            "--from-search",
            "/dev/zero",
            "--shard",
            "1/2",
            "--out",
            "sfw",
        ],
    );
    refused(&o, &["--from-search", "/dev/zero", "a device"]);
    if !mkfifo(&d.join("fifo")) {
        println!("mkfifo is not available here: the FIFO cases are skipped");
        return;
    }
    // FIFOs: refused without opening them (the helper fails on a hang).
    std::fs::create_dir(d.join("f")).unwrap();
    std::fs::copy(d.join("m/shard-2-of-2.json"), d.join("f/shard-2-of-2.json")).unwrap();
    assert!(mkfifo(&d.join("f/shard-1-of-2.json")));
    let o = merge("f", "fr");
    refused(&o, &["shard-1-of-2.json", "FIFO", "regular file"]);
    let o = gearchaos(
        d,
        &[
            "optimise",
            "studies/design-seed.toml",
            "--from-search",
            "fifo",
            "--shard",
            "1/2",
            "--out",
            "sff",
        ],
    );
    refused(&o, &["--from-search", "FIFO"]);
    // A result file of a result folder replaced by a FIFO: the report
    // refuses it.
    let mut a = vec!["simulate", "studies/seed.toml", "--out", "r"];
    a.extend(FAST);
    let o = gearchaos(d, &a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::remove_file(d.join("r/poincare.csv")).unwrap();
    assert!(mkfifo(&d.join("r/poincare.csv")));
    let o = gearchaos(d, &["report", "r"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("poincare.csv") && stderr(&o).contains("FIFO"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn n1_slurm_out_refuses_a_non_empty_unmarked_folder() {
    let (t, _) = scratch();
    let d = t.path();
    // A user's folder with a script of that name: refused, untouched.
    std::fs::create_dir_all(d.join("o/slu/slurm")).unwrap();
    std::fs::write(d.join("o/slu/thesis.tex"), "thesis").unwrap();
    std::fs::write(d.join("o/slu/slurm/array.sbatch"), "mine").unwrap();
    let o = slurm(d, &[], "o/slu");
    refused(
        &o,
        &["o/slu", "--out", "not empty", ".gearchaos-result.json"],
    );
    assert_eq!(
        std::fs::read_to_string(d.join("o/slu/slurm/array.sbatch")).unwrap(),
        "mine"
    );
    // The study folder: refused (it contains the study).
    let o = slurm(d, &[], "studies");
    refused(&o, &["studies", "the study file"]);
    assert!(!d.join("studies/slurm").exists());
    // A result folder of another run: refused.
    let mut a = vec!["simulate", "studies/seed.toml", "--out", "o/b1"];
    a.extend(FAST);
    assert_eq!(gearchaos(d, &a).status.code(), Some(0));
    let o = slurm(d, &[], "o/b1");
    refused(&o, &["o/b1", "`simulate` run"]);
    assert!(!d.join("o/b1/slurm").exists());
    // A new folder is written and marked; writing it again replaces the
    // scripts it wrote, leaving the jobs' files alone.
    let o = slurm(d, &[], "o/run");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(d.join("o/run/.gearchaos-result.json").is_file());
    std::fs::create_dir_all(d.join("o/run/shards")).unwrap();
    std::fs::write(d.join("o/run/shards/shard-1-of-2.json"), "{}").unwrap();
    let o = slurm(d, &[], "o/run");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(scripts(&d.join("o/run")).contains("#SBATCH --array=1-2"));
    // A script edited by the user since: refused, untouched.
    std::fs::write(d.join("o/run/slurm/merge.sbatch"), "edited").unwrap();
    let o = slurm(d, &[], "o/run");
    refused(&o, &["merge.sbatch", "did not write"]);
    assert_eq!(
        std::fs::read_to_string(d.join("o/run/slurm/merge.sbatch")).unwrap(),
        "edited"
    );
}

#[test]
fn n1_slurm_never_writes_a_script_through_a_symbolic_link() {
    let (t, _) = scratch();
    let d = t.path();
    std::fs::create_dir_all(d.join("precious")).unwrap();
    std::fs::write(d.join("precious/p.txt"), "precious").unwrap();
    let o = slurm(d, &[], "o/run");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::remove_file(d.join("o/run/slurm/merge.sbatch")).unwrap();
    std::os::unix::fs::symlink(d.join("precious/p.txt"), d.join("o/run/slurm/merge.sbatch"))
        .unwrap();
    let o = slurm(d, &[], "o/run");
    refused(&o, &["merge.sbatch", "symbolic link"]);
    assert_eq!(
        std::fs::read_to_string(d.join("precious/p.txt")).unwrap(),
        "precious"
    );
    // `slurm/` itself a link out of the run folder: refused.
    std::fs::remove_dir_all(d.join("o/run/slurm")).unwrap();
    std::os::unix::fs::symlink(d.join("precious"), d.join("o/run/slurm")).unwrap();
    let o = slurm(d, &[], "o/run");
    refused(&o, &["slurm", "symbolic link"]);
    assert_eq!(
        std::fs::read_dir(d.join("precious")).unwrap().count(),
        1,
        "nothing written into the link's target"
    );
}

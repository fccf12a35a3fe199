//! Maps in shards: `map --shard K/N` on several machines (here: processes)
//! and `merge` give exactly the files of one run, byte for byte; missing,
//! duplicated and foreign shards are clear errors; the Slurm scripts run
//! the same shards (executed here with the array variables a Slurm node
//! would set) and their merge.
use crate::common;
use std::path::{Path, PathBuf};
use std::process::Command;

const AXES: [&str; 4] = ["--x", "omega:0.3:1.2:9", "--y", "backlash:0.05:0.15:6"];

fn gearchaos(args: &[&str], threads: &str) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

use common::assert_same_files;

fn shard(k: usize, n: usize, out: &Path, extra: &[&str]) {
    let s = format!("{k}/{n}");
    let mut a = vec!["map", "studies/seed-map.toml"];
    a.extend(AXES);
    a.extend(extra);
    a.extend(["--shard", &s, "--quiet", "--out", out.to_str().unwrap()]);
    let (ok, err) = gearchaos(&a, "1");
    assert!(ok, "{err}");
}

fn single(out: &Path) {
    let mut a = vec!["map", "studies/seed-map.toml"];
    a.extend(AXES);
    a.extend(["--quiet", "--out", out.to_str().unwrap()]);
    let (ok, err) = gearchaos(&a, "2");
    assert!(ok, "{err}");
}

fn merge(dirs: &[&Path], out: &Path) -> (bool, String) {
    let mut a = vec!["merge".to_string(), "studies/seed-map.toml".to_string()];
    a.extend(dirs.iter().map(|d| d.display().to_string()));
    a.extend(["--quiet".into(), "--out".into(), out.display().to_string()]);
    let r: Vec<&str> = a.iter().map(String::as_str).collect();
    gearchaos(&r, "1")
}

#[test]
fn four_shards_merge_into_the_single_run_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    single(&d.join("single"));
    // Shards in separate folders, as separate machines would write them.
    for k in 1..=4 {
        shard(k, 4, &d.join(format!("s{k}")), &[]);
    }
    let dirs: Vec<PathBuf> = (1..=4).map(|k| d.join(format!("s{k}"))).collect();
    let refs: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
    let (ok, err) = merge(&refs, &d.join("merged"));
    assert!(ok, "{err}");
    assert_same_files(&d.join("single"), &d.join("merged"));
    // The interleaved rows: shard 1 of 4 holds rows 0 and 4 of 6.
    let s1: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("s1/shard-1-of-4.json")).unwrap())
            .unwrap();
    let rows: Vec<u64> = s1["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c[0].as_u64().unwrap())
        .collect();
    assert_eq!(rows, vec![0, 4]);

    // Missing shard.
    let (ok, err) = merge(&refs[..3], &d.join("m2"));
    assert!(!ok && err.contains("shard(s) [4] of 4 missing"), "{err}");
    assert!(!d.join("m2").exists());
    // Duplicated shard: shard 2 given twice (a copy in another folder).
    std::fs::create_dir_all(d.join("dup")).unwrap();
    std::fs::copy(
        d.join("s2/shard-2-of-4.json"),
        d.join("dup/shard-2-of-4.json"),
    )
    .unwrap();
    let mut with_dup = refs.clone();
    let dup = d.join("dup");
    with_dup.push(&dup);
    let (ok, err) = merge(&with_dup, &d.join("m3"));
    assert!(!ok && err.contains("shard 2 of 4 is given twice"), "{err}");
    // A shard of other settings (another damping ratio).
    let other = d.join("other");
    shard(3, 4, &other, &["--set", "mesh.damping_ratio=0.05"]);
    let mut foreign = refs[..2].to_vec();
    foreign.push(&other);
    foreign.push(refs[3]);
    let (ok, err) = merge(&foreign, &d.join("m4"));
    assert!(!ok && err.contains("another study or settings"), "{err}");
    // Mixed shard counts.
    let three = d.join("three");
    shard(1, 3, &three, &[]);
    let (ok, err) = merge(&[refs[0], &three], &d.join("m5"));
    assert!(!ok && err.contains("shards"), "{err}");
    // A bad --shard.
    let mut a = vec!["map", "studies/seed-map.toml"];
    a.extend(AXES);
    a.extend(["--shard", "5/4", "--out", d.to_str().unwrap()]);
    let (ok, err) = gearchaos(&a, "1");
    assert!(!ok && err.contains("--shard"), "{err}");
}

/// Runs the generated scripts in `run/slurm` as Slurm would: the array
/// script once per task with the array variables set, then the merge.
fn run_scripts(run: &Path, shards: usize) {
    for k in 1..=shards {
        let st = Command::new("sh")
            .arg(run.join("slurm/array.sbatch"))
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .env("SLURM_CPUS_PER_TASK", "1")
            .status()
            .unwrap();
        assert!(st.success());
    }
    let st = Command::new("sh")
        .arg(run.join("slurm/merge.sbatch"))
        .status()
        .unwrap();
    assert!(st.success());
}

/// The generated Slurm scripts, run the way Slurm runs them: the array
/// script once per task with SLURM_ARRAY_TASK_ID and SLURM_CPUS_PER_TASK
/// set, then the merge script. (A real single-node cluster is not started
/// here; see the README.)
#[test]
fn slurm_scripts_run_the_shards_and_the_merge() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let study = d.join("m.toml");
    let base = std::fs::canonicalize("studies/seed-map.toml").unwrap();
    std::fs::write(
        &study,
        format!(
            "extends = \"{}\"\nname = \"m\"\n[map]\nx_from = 0.3\nx_to = 1.2\nx_points = 7\ny_from = 0.05\ny_to = 0.15\ny_points = 5\n",
            base.display()
        ),
    )
    .unwrap();
    let run = d.join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args([
            "slurm",
            study.to_str().unwrap(),
            "--shards",
            "3",
            "--cpus-per-task",
            "2",
            "--partition",
            "debug",
            "--out",
        ])
        .arg(&run)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cmd = String::from_utf8_lossy(&o.stdout);
    assert!(
        cmd.contains("sbatch --parsable") && cmd.contains("--dependency=afterok:"),
        "{cmd}"
    );
    let array = std::fs::read_to_string(run.join("slurm/array.sbatch")).unwrap();
    for s in [
        "#SBATCH --array=1-3",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --partition=debug",
        "RAYON_NUM_THREADS",
    ] {
        assert!(array.contains(s), "{s} missing:\n{array}");
    }
    run_scripts(&run, 3);
    let single = d.join("single");
    let (ok, err) = gearchaos(
        &[
            "map",
            study.to_str().unwrap(),
            "--quiet",
            "--out",
            single.to_str().unwrap(),
        ],
        "2",
    );
    assert!(ok, "{err}");
    assert_same_files(&single, &run.join("result"));
    // A basin study through the same scripts (`--basins` options).
    let brun = d.join("brun");
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(["slurm", study.to_str().unwrap(), "--shards", "2"])
        .args(["--basins", "--omega 0.822 --starts 6", "--out"])
        .arg(&brun)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    run_scripts(&brun, 2);
    let bsingle = d.join("bsingle");
    let (ok, err) = gearchaos(
        &[
            "basins",
            study.to_str().unwrap(),
            "--omega",
            "0.822",
            "--starts",
            "6",
            "--quiet",
            "--out",
            bsingle.to_str().unwrap(),
        ],
        "2",
    );
    assert!(ok, "{err}");
    let a = assert_same_files(&bsingle, &brun.join("result"));
    assert!(a.iter().any(|f| f.0 == "basins.json"));
}

/// Starts `gearchaos ARGS --out OUT` on one thread (stdout piped), with
/// `--resume` when asked: a run to kill, or its resumption.
fn spawn_run(args: &[&str], out: &Path, resume: bool) -> std::process::Child {
    let mut c = Command::new(env!("CARGO_BIN_EXE_gearchaos"));
    c.args(args)
        .arg("--out")
        .arg(out)
        .env("RAYON_NUM_THREADS", "1")
        .stdout(std::process::Stdio::piped());
    if resume {
        c.arg("--resume");
    }
    c.spawn().unwrap()
}

/// Kills `child` (SIGKILL) once `journal` holds `lines` complete lines,
/// asserting that it was still running then.
fn kill_when_journalled(mut child: std::process::Child, journal: &Path, lines: usize) {
    while journal_rows(journal) < lines && child.try_wait().unwrap().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    assert!(
        child.try_wait().unwrap().is_none(),
        "finished before the kill"
    );
    child.kill().unwrap();
    let _ = child.wait();
}

/// Complete lines of a journal (a torn last line does not count).
fn journal_rows(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .map(|t| {
            t.split_inclusive('\n')
                .filter(|l| l.ends_with('\n'))
                .count()
        })
        .unwrap_or(0)
}

/// A map killed (SIGKILL) three times at seeded random moments and
/// resumed each time equals the uninterrupted run byte for byte, and no
/// resumed run recomputes a journalled unit (a continued row, or a fresh
/// cell). `units` is the map's unit count.
fn kill_and_resume(axes: &[&str], units: usize, seed: u64) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let whole = d.join("whole");
    let mut a = vec!["map", "studies/seed-map.toml"];
    a.extend(axes);
    a.extend(["--quiet", "--out", whole.to_str().unwrap()]);
    let (ok, err) = gearchaos(&a, "1");
    assert!(ok, "{err}");
    let out = d.join("killed");
    let journal = d.join(".killed.journal");
    let mut args = vec!["map", "studies/seed-map.toml"];
    args.extend(axes);
    args.push("--quiet");
    let spawn = |resume: bool| spawn_run(&args, &out, resume);
    // Seeded kill moments (LCG), 300 - 700 ms into each run (the whole map
    // takes a few seconds on one thread here).
    let mut state: u64 = seed;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        300 + (state >> 33) % 400
    };
    let mut killed = 0;
    for round in 0..3 {
        let mut child = spawn(round > 0);
        std::thread::sleep(std::time::Duration::from_millis(next()));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap();
            killed += 1;
        }
        let _ = child.wait();
    }
    assert!(killed >= 2, "only {killed} runs were killed mid-run");
    let before = journal_rows(&journal);
    assert!(before > 0 && before < units, "{before} units journalled");
    let o = spawn(true).wait_with_output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    let want = format!(
        "resumed: {before} units from the journal, {} computed",
        units - before
    );
    assert!(text.contains(&want), "{text} (expected `{want}`)");
    assert!(
        !journal.exists(),
        "the journal is removed once the results are in place"
    );
    assert_same_files(&whole, &out);
}

/// A continued 2-D map: a unit is a row (12 of 32 cells, periodic and
/// chaotic, about 0.3 s each on one thread: the kills at 0.3-0.7 s land
/// mid-run, and three of them end before the map's 3.9 s).
#[test]
fn a_map_killed_and_resumed_equals_the_uninterrupted_run() {
    kill_and_resume(
        &["--x", "omega:0.2:1.0:32", "--y", "backlash:0.02:0.2:12"],
        12,
        12345,
    );
}

/// A fresh 3-D map: a unit is a cell (16 x 4 x 3 = 192), slices and the
/// combined files included.
#[test]
fn a_fresh_three_dimensional_map_killed_and_resumed_equals_the_uninterrupted_run() {
    kill_and_resume(
        &[
            "--x",
            "omega:0.2:1.0:16",
            "--y",
            "backlash:0.02:0.2:4",
            "--z",
            "damping:0.03:0.1:3",
            "--start",
            "fresh",
        ],
        192,
        777,
    );
}

/// Sweeps in shards: fresh points interleaved over both directions, and
/// continued directions kept whole, merge into the single run byte for
/// byte (this also needs exact float round trips through the JSON of the
/// shard files).
#[test]
fn sweep_shards_merge_into_the_single_run_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for start in ["fresh", "continue"] {
        let single = d.join(format!("{start}-single"));
        let base = [
            "sweep",
            "studies/seed-speed.toml",
            "--points",
            "24",
            "--start",
            start,
            "--quiet",
        ];
        let mut a = base.to_vec();
        a.extend(["--out", single.to_str().unwrap()]);
        let (ok, err) = gearchaos(&a, "2");
        assert!(ok, "{err}");
        let shards = d.join(format!("{start}-shards"));
        for k in 1..=3 {
            let s = format!("{k}/3");
            let mut b = base.to_vec();
            b.extend(["--shard", &s, "--out", shards.to_str().unwrap()]);
            let (ok, err) = gearchaos(&b, "1");
            assert!(ok, "{err}");
        }
        let merged = d.join(format!("{start}-merged"));
        let (ok, err) = gearchaos(
            &[
                "merge",
                "studies/seed-speed.toml",
                shards.to_str().unwrap(),
                "--quiet",
                "--out",
                merged.to_str().unwrap(),
            ],
            "1",
        );
        assert!(ok, "{err}");
        assert_same_files(&single, &merged);
    }
}

/// A fresh sweep killed (SIGKILL) mid-run and resumed equals the
/// uninterrupted run byte for byte; the resumed run takes exactly the
/// journalled points and computes the others.
#[test]
fn a_sweep_killed_and_resumed_equals_the_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 200 speeds of the periodic range (both directions: 400 points),
    // about 1 s on one thread here; killed once 40 points are journalled.
    // The resume machinery does not depend on the class; the shard test
    // above carries chaotic records through the same JSON.
    let base = [
        "sweep",
        "studies/seed-speed.toml",
        "--from",
        "0.05",
        "--to",
        "0.6",
        "--points",
        "200",
        "--start",
        "fresh",
        "--quiet",
    ];
    let whole = d.join("whole");
    let mut a = base.to_vec();
    a.extend(["--out", whole.to_str().unwrap()]);
    let (ok, err) = gearchaos(&a, "1");
    assert!(ok, "{err}");
    let out = d.join("killed");
    let spawn = |resume: bool| spawn_run(&base, &out, resume);
    let journal = d.join(".killed.journal");
    kill_when_journalled(spawn(false), &journal, 40);
    let before = journal_rows(&journal);
    assert!((40..400).contains(&before), "{before} points journalled");
    let o = spawn(true).wait_with_output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    let want = format!(
        "resumed: {before} units from the journal, {} computed",
        400 - before
    );
    assert!(text.contains(&want), "{text} (expected `{want}`)");
    assert_same_files(&whole, &out);
}

/// A 3-D map in three shards (fresh cells of every slice, balanced by
/// expected cost) merges into exactly the files of one run: the slice
/// folders, the combined `map.csv` and `map3d.json`.
#[test]
fn three_dimensional_map_shards_merge_into_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let axes = [
        "--x",
        "omega:0.3:1.5:8",
        "--y",
        "backlash:0.05:0.15:3",
        "--z",
        "damping:0.04:0.1:3",
        "--start",
        "fresh",
    ];
    let run = |extra: &[&str], out: &Path| {
        let mut a = vec!["map", "studies/seed-map.toml"];
        a.extend(axes);
        a.extend(extra);
        a.extend(["--quiet", "--out", out.to_str().unwrap()]);
        let (ok, err) = gearchaos(&a, "2");
        assert!(ok, "{err}");
    };
    run(&[], &d.join("single"));
    let mut units = vec![];
    let mut shares = 0.0;
    for k in 1..=3 {
        let s = format!("{k}/3");
        run(&["--shard", &s], &d.join("shards"));
        let f: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(d.join(format!("shards/shard-{k}-of-3.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(f["rows"].as_u64(), Some(72));
        units.extend(
            f["cells"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c[0].as_u64().unwrap()),
        );
        let share = f["expected_share"].as_f64().unwrap();
        assert!((share - 1.0 / 3.0).abs() < 0.05, "shard {k}: share {share}");
        shares += share;
    }
    units.sort_unstable();
    assert_eq!(units, (0..72).collect::<Vec<u64>>());
    assert!((shares - 1.0).abs() < 1e-12);
    let (ok, err) = merge(&[&d.join("shards")], &d.join("merged"));
    assert!(ok, "{err}");
    let a = assert_same_files(&d.join("single"), &d.join("merged"));
    assert!(a.iter().any(|f| f.0.ends_with("map3d.json")));
    assert!(a.iter().any(|f| f.0.contains("z-02")));
}

/// The balancing rule: every unit in exactly one shard; equal costs dealt
/// in their key order (interleaved); and the greedy bound of list
/// scheduling, largest load <= mean load + largest unit, on seeded random
/// costs; with costs decreasing, LPT's own bound 4/3 - 1/(3n) of the best.
#[test]
fn shard_balancing_covers_every_unit_once_within_the_greedy_bound() {
    use gearchaos::sweep::{shard_owners, shard_units};
    let keys: Vec<usize> = (0..10).collect();
    assert_eq!(shard_units(&[1.0; 10], &keys, 1, 4), vec![0, 4, 8]);
    assert_eq!(shard_units(&[1.0; 10], &keys, 4, 4), vec![3, 7]);
    let mut state: u64 = 99;
    let mut rnd = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64) / ((1u64 << 53) as f64)
    };
    for n in [2, 3, 5, 8] {
        let costs: Vec<f64> = (0..200).map(|_| 0.1 + 10.0 * rnd().powi(3)).collect();
        let keys: Vec<usize> = (0..costs.len()).collect();
        let owner = shard_owners(&costs, &keys, n);
        let mut load = vec![0.0; n];
        for (u, &o) in owner.iter().enumerate() {
            assert!((1..=n).contains(&o));
            load[o - 1] += costs[u];
        }
        let total: f64 = costs.iter().sum();
        let max_unit = costs.iter().cloned().fold(0.0, f64::max);
        let max_load = load.iter().cloned().fold(0.0, f64::max);
        assert!(max_load <= total / n as f64 + max_unit + 1e-9);
        // The best possible is at least the mean and the largest unit.
        let lower = (total / n as f64).max(max_unit);
        assert!(
            max_load <= (4.0 / 3.0 - 1.0 / (3.0 * n as f64)) * lower + 1e-9,
            "n = {n}: {max_load} vs {lower}"
        );
        let mut all: Vec<usize> = (1..=n)
            .flat_map(|k| shard_units(&costs, &keys, k, n))
            .collect();
        all.sort_unstable();
        assert_eq!(all, keys);
    }
}

/// Basin studies in shards: the starts of one operating point, and the
/// points of a scan, merge into exactly the files of one run; a shard of
/// another basin task (other starts) is refused; a scan killed (SIGKILL)
/// once a point is journalled and resumed equals the uninterrupted run.
#[test]
fn basin_shards_merge_and_resume_into_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let merge_speed = |dirs: &[&Path], out: &Path| {
        let mut a = vec!["merge".to_string(), "studies/seed-speed.toml".to_string()];
        a.extend(dirs.iter().map(|d| d.display().to_string()));
        a.extend(["--quiet".into(), "--out".into(), out.display().to_string()]);
        let r: Vec<&str> = a.iter().map(String::as_str).collect();
        gearchaos(&r, "1")
    };
    let run = |args: &[&str], out: &Path| {
        let mut a = vec!["basins", "studies/seed-speed.toml"];
        a.extend(args);
        a.extend(["--quiet", "--out", out.to_str().unwrap()]);
        let (ok, err) = gearchaos(&a, "2");
        assert!(ok, "{err}");
    };
    let same = |a: &Path, b: &Path| assert!(!assert_same_files(a, b).is_empty());
    // One point: its 17 starts (equilibrium, 2 kicks, 12 random, run-up,
    // run-down) in 3 shards, at 4,000 rpm where two period-1 orbits
    // coexist.
    let point = ["--omega", "0.5393383157", "--starts", "12"];
    run(&point, &d.join("single"));
    for k in 1..=3 {
        let s = format!("{k}/3");
        let mut a = point.to_vec();
        a.extend(["--shard", &s]);
        run(&a, &d.join("shards"));
    }
    let (ok, err) = merge_speed(&[&d.join("shards")], &d.join("merged"));
    assert!(ok, "{err}");
    same(&d.join("single"), &d.join("merged"));
    // A shard of another task (other random starts) is refused.
    run(
        &[
            "--omega",
            "0.5393383157",
            "--starts",
            "11",
            "--shard",
            "2/3",
        ],
        &d.join("other"),
    );
    let (ok, err) = merge_speed(
        &[
            &d.join("shards/shard-1-of-3.json"),
            &d.join("other/shard-2-of-3.json"),
            &d.join("shards/shard-3-of-3.json"),
        ],
        &d.join("m2"),
    );
    assert!(!ok && err.contains("another study or settings"), "{err}");

    // A scan over speed x total backlash in 2 shards.
    let scan = [
        "--x",
        "rpm:2000:4000:3",
        "--y",
        "total_backlash:300:500:2",
        "--starts",
        "4",
    ];
    run(&scan, &d.join("scan"));
    for k in 1..=2 {
        let s = format!("{k}/2");
        let mut a = scan.to_vec();
        a.extend(["--shard", &s]);
        run(&a, &d.join("scan-shards"));
    }
    let (ok, err) = merge_speed(&[&d.join("scan-shards")], &d.join("scan-merged"));
    assert!(ok, "{err}");
    same(&d.join("scan"), &d.join("scan-merged"));

    // Killed once the first point is journalled, then resumed.
    let out = d.join("killed");
    let journal = d.join(".killed.journal");
    let mut args = vec!["basins", "studies/seed-speed.toml"];
    args.extend(scan);
    args.push("--quiet");
    kill_when_journalled(spawn_run(&args, &out, false), &journal, 1);
    let before = journal_rows(&journal);
    assert!((1..6).contains(&before), "{before} points journalled");
    let o = spawn_run(&args, &out, true).wait_with_output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    let want = format!(
        "resumed: {before} units from the journal, {} computed",
        6 - before
    );
    assert!(text.contains(&want), "{text} (expected `{want}`)");
    assert!(!journal.exists());
    same(&d.join("scan"), &out);
}

/// A certification of one robust design (every case of band and uncertain
/// values x every start x every speed) in three shards of scenarios merges
/// into exactly the files of one run; its verdict agrees with the basin
/// study of the failing case (the single-sided impact orbit at 4,000 rpm,
/// zeta_m = 0.03, a different module's grouping of end states).
#[test]
fn certification_shards_merge_into_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = [
        "certify",
        "studies/design-seed-robust.toml",
        "--design",
        "total_backlash=500",
        "--factor",
        "1",
        // Three scanned speeds besides the window's ends (the study's 16
        // add nothing the merge checks, and take 10x the time; the first
        // failure at 4,000 rpm is the same).
        "--set",
        "optimise.robust.scan_speeds=3",
        "--quiet",
        "--out",
    ];
    let run = |extra: &[&str], out: &Path| {
        let mut a = base.to_vec();
        a.push(out.to_str().unwrap());
        a.extend(extra);
        let (ok, err) = gearchaos(&a, "2");
        assert!(ok, "{err}");
    };
    run(&[], &d.join("single"));
    for k in 1..=3 {
        let s = format!("{k}/3");
        run(&["--shard", &s], &d.join("shards"));
    }
    let mut a = vec!["merge", "studies/design-seed-robust.toml"];
    let (sh, merged) = (d.join("shards"), d.join("merged"));
    a.extend([
        sh.to_str().unwrap(),
        "--set",
        "optimise.robust.scan_speeds=3",
        "--quiet",
        "--out",
        merged.to_str().unwrap(),
    ]);
    let (ok, err) = gearchaos(&a, "1");
    assert!(ok, "{err}");
    let x = assert_same_files(&d.join("single"), &merged);
    assert!(x.iter().any(|f| f.0 == "certify.json"));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("single/certify.json")).unwrap())
            .unwrap();
    let s = &r["score"];
    // Every grid speed has its verdict row; the grid is cases x starts x
    // speeds (band samples x uncertain values, equilibrium, kicks, random
    // and neighbour starts).
    let (cases, starts, speeds) = (
        s["scenarios"].as_u64().unwrap(),
        s["starts"].as_u64().unwrap(),
        s["speeds"].as_u64().unwrap(),
    );
    assert_eq!(r["speeds"].as_array().unwrap().len() as u64, speeds);
    assert!(cases >= 4 && starts >= 4, "{cases} cases, {starts} starts");
    assert_eq!(s["feasible"], false);
    let f = &s["first_failure"];
    assert!((f["rpm"].as_f64().unwrap() - 4000.0).abs() < 1e-9, "{f}");
    assert!(f["dynamic_factor"].as_f64().unwrap() > 4.0, "{f}");
    // The same case as a basin study: a bad attractor coexists there.
    let b = d.join("basins");
    let (ok, err) = gearchaos(
        &[
            "basins",
            "studies/design-seed-robust.toml",
            "--rpm",
            "4000",
            "--set",
            "mesh.damping_ratio=0.03",
            "--set",
            "mesh.total_backlash_um=500",
            "--max-dynamic-factor",
            "4",
            "--quiet",
            "--out",
            b.to_str().unwrap(),
        ],
        "2",
    );
    assert!(ok, "{err}");
    let bj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(b.join("basins.json")).unwrap()).unwrap();
    assert!(bj["bad_basin_fraction"].as_f64().unwrap() > 0.0, "{bj}");
    // The report of the certification: its section, verdict and figure.
    let single = d.join("single");
    let (ok, err) = gearchaos(&["report", single.to_str().unwrap()], "1");
    assert!(ok, "{err}");
    let html = std::fs::read_to_string(single.join("report.html")).unwrap();
    let answer = r["answer"].as_str().unwrap();
    assert!(html.contains("Certification (design-seed-robust):"));
    assert!(
        html.contains("does not hold the required window"),
        "{answer}"
    );
    assert!(html.contains("<svg"));
}

/// An optimisation killed (SIGKILL) in its design search, once a few
/// evaluations are journalled, and resumed equals the uninterrupted run
/// byte for byte: the search replays its requests, takes the journalled
/// evaluations and computes only the rest.
#[test]
fn an_optimisation_killed_in_its_search_and_resumed_equals_the_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sets = [
        "--budget",
        "24",
        "--set",
        "optimise.particles=4",
        "--set",
        "optimise.speeds=4",
        "--set",
        "optimise.window_points=3",
        "--set",
        "optimise.speed_scan_points=6",
        // A 3 x 2 coarse map of the design variables (the default 10 x 8
        // is 85 % of the run's time and nothing more to the check).
        "--set",
        "optimise.map_points=[3, 2]",
        "--set",
        "solver.record_periods=24",
        "--set",
        "solver.transient_periods_max=60",
    ];
    let whole = d.join("whole");
    let mut a = vec!["optimise", "studies/design-seed.toml"];
    a.extend(sets);
    a.extend(["--quiet", "--out", whole.to_str().unwrap()]);
    let (ok, err) = gearchaos(&a, "1");
    assert!(ok, "{err}");
    let out = d.join("killed");
    let journal = d.join(".killed.journal");
    let mut args = vec!["optimise", "studies/design-seed.toml"];
    args.extend(sets);
    args.push("--quiet");
    kill_when_journalled(spawn_run(&args, &out, false), &journal, 5);
    let before = journal_rows(&journal);
    assert!(before >= 5, "{before} evaluations journalled");
    let o = spawn_run(&args, &out, true).wait_with_output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("best.json")).unwrap()).unwrap();
    let total = std::fs::read_to_string(whole.join("history.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert!(before < total, "{before} of {total}: {best}");
    let want = format!(
        "resumed: {before} design evaluations from the journal, {} computed",
        total - before
    );
    assert!(text.contains(&want), "{text} (expected `{want}`)");
    assert!(!journal.exists());
    assert_same_files(&whole, &out);
}

/// The optimiser in stages: the search alone (`--search-only`), its window
/// scans in three shards (`--from-search ... --shard K/3`) and `merge`, or
/// the window stage on one machine (`--from-search`), give exactly the
/// files of one `optimise` run.
#[test]
fn an_optimisation_in_stages_equals_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sets = [
        "--budget",
        "16",
        "--set",
        "optimise.particles=4",
        "--set",
        "optimise.speeds=4",
        "--set",
        "optimise.window_points=3",
        "--set",
        "optimise.speed_scan_points=6",
        // A 3 x 2 coarse map of the design variables (the default 10 x 8
        // is 85 % of the run's time and nothing more to the check).
        "--set",
        "optimise.map_points=[3, 2]",
        "--set",
        "solver.record_periods=24",
        "--set",
        "solver.transient_periods_max=60",
    ];
    let run = |extra: &[&str], out: &Path| {
        let mut a = vec!["optimise", "studies/design-seed.toml"];
        a.extend(sets);
        a.extend(extra);
        a.extend(["--quiet", "--out", out.to_str().unwrap()]);
        let (ok, err) = gearchaos(&a, "2");
        assert!(ok, "{err}");
    };
    run(&[], &d.join("single"));
    run(&["--search-only"], &d.join("search"));
    let search = d.join("search/search.json");
    let s = search.to_str().unwrap();
    for k in 1..=3 {
        let sh = format!("{k}/3");
        run(&["--from-search", s, "--shard", &sh], &d.join("shards"));
    }
    let mut a = vec!["merge", "studies/design-seed.toml"];
    let (sh, merged) = (d.join("shards"), d.join("merged"));
    a.extend([
        sh.to_str().unwrap(),
        "--quiet",
        "--out",
        merged.to_str().unwrap(),
    ]);
    let (ok, err) = gearchaos(&a, "1");
    assert!(ok, "{err}");
    run(&["--from-search", s], &d.join("one"));
    for other in [merged, d.join("one")] {
        let single = assert_same_files(&d.join("single"), &other);
        assert!(single.iter().any(|f| f.0 == "windows.json"));
    }
    // A search of other settings is refused, with no result written.
    let mut a = vec!["optimise", "studies/design-seed.toml"];
    a.extend(sets);
    let other = d.join("other");
    a.extend([
        "--set",
        "optimise.window_points=4",
        "--from-search",
        s,
        "--out",
        other.to_str().unwrap(),
    ]);
    let (ok, err) = gearchaos(&a, "1");
    assert!(!ok && err.contains("another study or settings"), "{err}");
    assert!(!other.exists());
    // A robust study's search is not staged: its grid is `certify`'s.
    let (ok, err) = gearchaos(
        &[
            "optimise",
            "studies/design-seed-robust.toml",
            "--search-only",
            "--out",
            d.join("r").to_str().unwrap(),
        ],
        "1",
    );
    assert!(!ok && err.contains("certify"), "{err}");
}

//! A real single-node Slurm cluster (started by `.ci/slurm-up`, which
//! `.ci/run` calls after installing `slurm-wlm` and `munge`): `gearchaos
//! slurm --submit` runs a 4-shard array of a small map and its merge job;
//! the merged files equal a single-machine run byte for byte.
//!
//! With `GEARCHAOS_SLURM=1` (set by `.ci/run` once the cluster is up) a
//! missing or broken cluster fails the test; without it the test prints why
//! it is skipped (the packages could not be installed) and passes.
use crate::common;
use std::process::Command;
use std::time::{Duration, Instant};

use common::assert_same_files;

/// Whether a cluster answers; fails when one is expected but missing.
fn cluster_up() -> bool {
    let expected = std::env::var("GEARCHAOS_SLURM").is_ok_and(|v| v == "1");
    let up = Command::new("sinfo")
        .args(["-h", "-o", "%T"])
        .output()
        .map(|o| o.status.success() && !o.stdout.is_empty())
        .unwrap_or(false);
    if !up {
        assert!(
            !expected,
            "GEARCHAOS_SLURM=1 but no Slurm cluster answers (sinfo); see .ci/slurm-up"
        );
        println!("skipped: no Slurm cluster here (sinfo does not answer); .ci/run installs and starts one");
    }
    up
}

/// Waits for `file` (the merge's result) for at most 300 s, then for the
/// merge job to leave the queue; panics with the queue and logs.
fn wait_for(file: &std::path::Path, run: &std::path::Path) {
    let t0 = Instant::now();
    while !file.is_file() {
        if t0.elapsed() > Duration::from_secs(300) {
            let logs: String = std::fs::read_dir(run.join("slurm"))
                .map(|rd| {
                    rd.flatten()
                        .filter(|e| e.path().extension().is_some_and(|x| x == "log"))
                        .map(|e| std::fs::read_to_string(e.path()).unwrap_or_default())
                        .collect()
                })
                .unwrap_or_default();
            let q = Command::new("squeue")
                .output()
                .map(|o| String::from_utf8_lossy(&o.stdout).into_owned());
            panic!("the merge did not finish in 300 s; squeue: {q:?}; logs: {logs}");
        }
        std::thread::sleep(Duration::from_millis(500));
    }
    // The merge job moves its staging folder into place last: wait for it
    // to leave the queue.
    std::thread::sleep(Duration::from_secs(1));
}

/// `gearchaos slurm ARGS --time 00:10:00 --submit --out RUN`, which must
/// succeed; its standard output.
fn submit(args: &[&str], run: &std::path::Path) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .arg("slurm")
        .args(args)
        .args(["--time", "00:10:00", "--submit", "--out"])
        .arg(run)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn a_four_shard_array_on_slurm_merges_into_the_single_run() {
    if !cluster_up() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let study = d.join("m.toml");
    let base = std::fs::canonicalize("studies/seed-map.toml").unwrap();
    std::fs::write(
        &study,
        format!(
            "extends = \"{}\"\nname = \"m\"\n[map]\nx_from = 0.3\nx_to = 1.2\nx_points = 8\ny_from = 0.05\ny_to = 0.15\ny_points = 6\n",
            base.display()
        ),
    )
    .unwrap();
    let run = d.join("run");
    let out = submit(&[study.to_str().unwrap(), "--shards", "4"], &run);
    assert!(out.contains("submitted: array job"), "{out}");
    let result = run.join("result");
    wait_for(&result.join("summary.json"), &run);
    for k in 1..=4 {
        assert!(run.join(format!("shards/shard-{k}-of-4.json")).is_file());
    }
    let single = d.join("single");
    let st = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(["map", study.to_str().unwrap(), "--quiet", "--out"])
        .arg(&single)
        .status()
        .unwrap();
    assert!(st.success());
    assert_same_files(&single, &result);
}

/// The optimiser in three stages on the cluster: the search job, the array
/// of window-scan shards depending on it, the merge depending on the array;
/// the result equals one `optimise` run byte for byte.
#[test]
fn an_optimisation_in_three_stages_on_slurm_equals_the_single_run() {
    if !cluster_up() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let study = std::fs::canonicalize("studies/design-seed.toml").unwrap();
    let mut sets = vec![];
    for s in [
        "optimise.budget=16",
        "optimise.particles=4",
        "optimise.speeds=4",
        "optimise.window_points=3",
        "optimise.speed_scan_points=6",
        "optimise.map_points=[3, 2]",
        "solver.record_periods=24",
        "solver.transient_periods_max=60",
    ] {
        sets.extend(["--set", s]);
    }
    let run = d.join("run");
    let mut args = vec![study.to_str().unwrap()];
    args.extend(&sets);
    args.extend(["--shards", "3"]);
    let out = submit(&args, &run);
    assert!(out.contains("submitted: first job"), "{out}");
    let result = run.join("result");
    wait_for(&result.join("best.json"), &run);
    assert!(run.join("search/search.json").is_file());
    let single = d.join("single");
    let st = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .arg("optimise")
        .arg(&study)
        .args(&sets)
        .args(["--quiet", "--out"])
        .arg(&single)
        .status()
        .unwrap();
    assert!(st.success());
    assert_same_files(&single, &result);
}

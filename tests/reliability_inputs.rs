//! Regression tests for what reaches a Slurm script and what is read
//! (issue 23, items 2, 3, 4, 5 and 17; the hostile report's S1, S2, C1,
//! H1, V1, W5 and M7): one test per defect, named after it, through the
//! command line.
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

#[test]
fn study_files_must_be_regular_files_below_the_size_limit() {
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

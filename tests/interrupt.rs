//! Soak: a sweep interrupted with SIGINT and SIGTERM at seeded random
//! moments leaves no partial result set — the output folder holds the
//! earlier complete result (byte for byte) or nothing, no staging folder is
//! left, and the exit status is 130 (0 when the run finished first).
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_gearchaos");

fn sweep_args(out: &Path) -> Vec<String> {
    [
        "sweep",
        "studies/seed.toml",
        "--param",
        "omega",
        "--from",
        "0.3",
        "--to",
        "1.0",
        // 60 points: a run of about a second (the range's periodic and
        // chaotic part below Omega 1), so that the interrupts fall in its
        // computing and in its writing (the file swap) alike.
        "--points",
        "60",
        "--direction",
        "both",
        "--quiet",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect()
}

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial-") || n.contains(".old-"))
        .collect()
}

/// Runs the sweep, sends `signal` after `delay`; the exit status.
fn interrupted(out: &Path, signal: &str, delay: Duration) -> Option<i32> {
    let mut child = Command::new(BIN)
        .args(sweep_args(out))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while t0.elapsed() < delay {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status();
    child.wait().unwrap().code()
}

#[test]
fn interrupted_sweeps_leave_the_earlier_result_or_nothing() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("r");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(10);
    // No result yet: an interrupt leaves nothing.
    for signal in ["INT", "TERM"] {
        let delay = Duration::from_millis(rng.random_range(20..400));
        let code = interrupted(&out, signal, delay);
        assert!(code == Some(130) || code == Some(0), "{signal}: {code:?}");
        if code == Some(130) {
            assert!(!out.exists(), "{signal} at {delay:?} left {out:?}");
        }
        assert!(leftovers(t.path()).is_empty(), "{:?}", leftovers(t.path()));
        if out.exists() {
            std::fs::remove_dir_all(&out).unwrap();
        }
    }
    // A complete result, then interrupted runs over it: it stays intact.
    let t_run = Instant::now();
    let o = Command::new(BIN)
        .args(sweep_args(&out))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success());
    // Interrupts fall anywhere in the first 90 % of a run.
    let span = (t_run.elapsed().as_millis() as u64 * 9 / 10).max(40);
    let before = std::fs::read(out.join("points.csv")).unwrap();
    let mut interrupts = 0;
    for k in 0..6 {
        let signal = if k % 2 == 0 { "INT" } else { "TERM" };
        let delay = Duration::from_millis(rng.random_range(20..span));
        let code = interrupted(&out, signal, delay);
        assert!(code == Some(130) || code == Some(0), "{signal}: {code:?}");
        interrupts += usize::from(code == Some(130));
        assert!(leftovers(t.path()).is_empty(), "{:?}", leftovers(t.path()));
        let now = std::fs::read(out.join("points.csv")).unwrap();
        assert_eq!(now, before, "{signal} at {delay:?} changed the result");
        for f in ["bifurcation.csv", "summary.json", "bifurcation.svg"] {
            assert!(
                out.join(f).is_file(),
                "{f} missing after {signal} at {delay:?}"
            );
        }
    }
    assert!(
        interrupts >= 3,
        "only {interrupts} of 6 runs were interrupted"
    );
}

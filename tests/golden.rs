//! Behaviour is preserved: reduced versions of every bundled study
//! (`tests/golden/studies/`, each extending the bundled file) are run through
//! the command line and their result files compared with files captured from
//! an earlier version of the code (`tests/golden/<study>/`).
//!
//! Comparison rules: fields and columns added later are allowed, changes are
//! not. A JSON file must contain every key of the captured file with an equal
//! value (numbers compared exactly, as parsed); a CSV file must have the same
//! rows and, for every captured column, the identical text in every row.
//!
//! To re-capture after a deliberate change of results (say why in the commit):
//! `GEARCHAOS_BLESS=1 cargo test --release --test area_cli golden::`.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_gearchaos");

/// The files each golden study is compared on.
const FILES: &[(&str, &[&str])] = &[
    ("seed", &["summary.json"]),
    (
        "seed-speed",
        &["points.csv", "bifurcation.csv", "summary.json"],
    ),
    (
        "seed-damping",
        &["points.csv", "bifurcation.csv", "summary.json"],
    ),
    (
        "seed-backlash",
        &["points.csv", "bifurcation.csv", "summary.json"],
    ),
    ("seed-map", &["map.csv", "summary.json"]),
    ("design-seed", &["best.json", "windows.json", "history.csv"]),
];

fn golden_dir() -> PathBuf {
    Path::new("tests").join("golden")
}

fn run_study(name: &str, out: &Path) {
    let study = golden_dir().join("studies").join(format!("{name}.toml"));
    let o = Command::new(BIN)
        .args(["run", study.to_str().unwrap(), "--quiet", "--out"])
        .arg(out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every key of `want` is in `got` with an equal value; `path` names the
/// place for the failure message.
fn json_contains(want: &Value, got: &Value, path: &str) -> Result<(), String> {
    match (want, got) {
        (Value::Object(w), Value::Object(g)) => {
            for (k, wv) in w {
                let gv = g
                    .get(k)
                    .ok_or_else(|| format!("{path}.{k}: missing in the new output"))?;
                json_contains(wv, gv, &format!("{path}.{k}"))?;
            }
            Ok(())
        }
        (Value::Array(w), Value::Array(g)) => {
            if w.len() != g.len() {
                return Err(format!(
                    "{path}: {} entries captured, {} now",
                    w.len(),
                    g.len()
                ));
            }
            for (i, (wv, gv)) in w.iter().zip(g).enumerate() {
                json_contains(wv, gv, &format!("{path}[{i}]"))?;
            }
            Ok(())
        }
        (w, g) if w == g => Ok(()),
        (w, g) => Err(format!("{path}: captured {w}, now {g}")),
    }
}

/// Same rows; every captured column present with identical text.
fn csv_contains(want: &str, got: &str) -> Result<(), String> {
    let rows = |s: &str| -> Vec<Vec<String>> {
        s.lines()
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let (w, g) = (rows(want), rows(got));
    if w.len() != g.len() {
        return Err(format!("{} rows captured, {} now", w.len(), g.len()));
    }
    let (wh, gh) = (&w[0], &g[0]);
    for (wi, col) in wh.iter().enumerate() {
        let gi = gh
            .iter()
            .position(|c| c == col)
            .ok_or_else(|| format!("column `{col}` missing in the new output"))?;
        for (r, (wr, gr)) in w.iter().zip(&g).enumerate().skip(1) {
            if wr.get(wi) != gr.get(gi) {
                return Err(format!(
                    "row {r}, column `{col}`: captured {:?}, now {:?}",
                    wr.get(wi),
                    gr.get(gi)
                ));
            }
        }
    }
    Ok(())
}

fn compare(name: &str, file: &str, got_dir: &Path) -> Result<(), String> {
    let want_path = golden_dir().join(name).join(file);
    let got_path = got_dir.join(file);
    let got =
        std::fs::read_to_string(&got_path).map_err(|e| format!("{}: {e}", got_path.display()))?;
    if std::env::var_os("GEARCHAOS_BLESS").is_some() {
        std::fs::create_dir_all(want_path.parent().unwrap()).unwrap();
        std::fs::write(&want_path, &got).unwrap();
        return Ok(());
    }
    let want =
        std::fs::read_to_string(&want_path).map_err(|e| format!("{}: {e}", want_path.display()))?;
    if file.ends_with(".json") {
        let w: Value = serde_json::from_str(&want).map_err(|e| e.to_string())?;
        let g: Value = serde_json::from_str(&got).map_err(|e| e.to_string())?;
        json_contains(&w, &g, "")
    } else {
        csv_contains(&want, &got)
    }
}

#[test]
fn bundled_studies_reproduce_their_captured_results() {
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = vec![];
    for (name, files) in FILES {
        let out = tmp.path().join(name);
        run_study(name, &out);
        for f in *files {
            if let Err(e) = compare(name, f, &out) {
                failures.push(format!("{name}/{f}: {e}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_comparison_catches_changed_values_and_missing_columns() {
    let want = "a,b\n1,2\n3,4\n";
    assert!(csv_contains(want, "a,b,c\n1,2,9\n3,4,9\n").is_ok());
    assert!(csv_contains(want, "b,a\n2,1\n4,3\n").is_ok());
    assert!(csv_contains(want, "a,b\n1,2\n3,5\n").is_err());
    assert!(csv_contains(want, "a\n1\n3\n").is_err());
    assert!(csv_contains(want, "a,b\n1,2\n").is_err());
    let w: Value = serde_json::json!({"x": 1.5, "y": [1, {"z": "p"}]});
    let ok: Value = serde_json::json!({"x": 1.5, "y": [1, {"z": "p", "new": 2}], "more": 0});
    let bad: Value = serde_json::json!({"x": 1.5, "y": [1, {"z": "q"}]});
    assert!(json_contains(&w, &ok, "").is_ok());
    assert!(json_contains(&w, &bad, "").is_err());
}

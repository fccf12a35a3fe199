//! Calibration (`gearchaos calibrate`): known parameters recovered from
//! observations the tool generated itself, an unknown the observations
//! cannot see flagged instead of "recovered", the calibrated study running
//! as it is, and bad observations refused with file, line and range.
#[path = "common/cli.rs"]
mod cli;

use cli::{gearchaos, stderr, stdout};
use gearchaos::analysis::{analyse, InitialState};
use gearchaos::study::{Document, Knob, Study};
use std::path::Path;

/// The study file `name` in `dir` with `text`.
fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A JSON file, parsed.
fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn seed() -> String {
    let p = cli::studies().join("seed.toml");
    toml::Value::String(p.display().to_string()).to_string()
}

/// The seed pair with its mesh damping ratio and transmission error
/// amplitude set (shorter records keep the test fast).
fn pair(damping: f64, te_um: f64) -> String {
    format!(
        "extends = {}\nname = \"pair\"\n[mesh]\ndamping_ratio = {damping}\n[transmission_error]\namplitude_um = {te_um}\n[solver]\nrecord_periods = 40\n",
        seed()
    )
}

const SPEEDS: [f64; 12] = [
    0.30, 0.32, 0.34, 0.36, 0.38, 0.40, 0.43, 0.46, 0.49, 0.52, 0.55, 0.58,
];

#[test]
fn identifiable_unknowns_are_recovered_within_two_percent_and_an_unseen_one_is_flagged() {
    let tmp = tempfile::tempdir().unwrap();
    // GEARCHAOS_KEEP=DIR keeps the files for a look.
    let kept = std::env::var_os("GEARCHAOS_KEEP").map(std::path::PathBuf::from);
    if let Some(k) = &kept {
        std::fs::create_dir_all(k).unwrap();
    }
    let dir = kept.as_deref().unwrap_or(tmp.path());
    // The truth: observations at damping 0.06 and a 30 um error amplitude.
    let truth = write(dir, "truth.toml", &pair(0.06, 30.0));
    let study = Study::from_document(Document::load(&truth).unwrap(), &[]).unwrap();
    let b_um = study.case.physical.as_ref().unwrap().half_backlash_m * 1e6;
    let mut points = String::new();
    for w in SPEEDS {
        let c = Knob::Omega.apply(&study.case, w).unwrap();
        let r = analyse(
            &c.groups,
            w,
            &InitialState::Equilibrium,
            &c.solver,
            &c.classify,
            false,
        )
        .unwrap();
        assert_eq!(r.class.to_string(), "period-1", "Omega {w}");
        assert_eq!(r.load.impact_regime.to_string(), "no-impact", "Omega {w}");
        let dte = r.load.rms_dte.unwrap() * b_um;
        points.push_str(&format!(
            "\n[[calibrate.point]]\nomega = {w}\ndynamic_factor = {:.12}\nrms_dte_um = {dte:.12}\n",
            r.load.dynamic_factor
        ));
    }
    // The fit starts from perturbed values; the backlash never closes in
    // this speed range, so nothing observed depends on it.
    let fit = format!(
        "{}\n[analysis]\nkind = \"calibrate\"\n[calibrate]\nbudget = 200\nparticles = 8\nglobal_fraction = 0.3\n\n[[calibrate.unknown]]\nkey = \"mesh.damping_ratio\"\nmin = 0.02\nmax = 0.15\n\n[[calibrate.unknown]]\nkey = \"transmission_error.amplitude_um\"\nmin = 10\nmax = 50\n\n[[calibrate.unknown]]\nkey = \"mesh.total_backlash_um\"\nmin = 150\nmax = 300\n\n[[calibrate.regime]]\nfrom_omega = 0.3\nto_omega = 0.58\nclass = \"period-1\"\n{points}",
        pair(0.045, 36.0)
    );
    let study = write(dir, "fit.toml", &fit);
    let out = dir.join("out");
    let o = gearchaos(
        dir,
        &[
            "calibrate",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j = json(&out.join("calibration.json"));
    let u = |i: usize, f: &str| j["unknowns"][i][f].clone();
    let fitted = |i: usize| u(i, "fitted").as_f64().unwrap();
    assert!(
        (fitted(0) - 0.06).abs() <= 0.02 * 0.06,
        "damping {}",
        fitted(0)
    );
    assert!(
        (fitted(1) - 30.0).abs() <= 0.02 * 30.0,
        "TE amplitude {}",
        fitted(1)
    );
    assert_eq!(u(0, "identified"), true);
    assert_eq!(u(1, "identified"), true);
    assert_eq!(u(2, "identified"), false, "{}", stdout(&o));
    assert!(stdout(&o).contains("NOT identified"), "{}", stdout(&o));
    let (before, after) = (
        j["score_before"].as_f64().unwrap(),
        j["score_after"].as_f64().unwrap(),
    );
    assert!(
        after < 1e-3 && before > 100.0 * after,
        "{before} -> {after}"
    );
    // The figures of observed against calibrated.
    for stem in ["calibration_regimes", "calibration_points"] {
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.contains("observed") && svg.contains("calibrated"),
            "{stem}"
        );
        assert!(out.join(format!("{stem}.png")).is_file());
    }
    // Every evaluation is in the history; the calibrated study runs as it is.
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert_eq!(
        history.lines().count(),
        1 + j["evaluations"].as_u64().unwrap() as usize
    );
    let sim = dir.join("sim");
    let o = gearchaos(
        dir,
        &[
            "simulate",
            out.join("calibrated.toml").to_str().unwrap(),
            "--omega",
            "0.45",
            "--out",
            sim.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s = json(&sim.join("summary.json"));
    let zeta = s["parameters"]["physical"]["mesh_damping_ratio"]
        .as_f64()
        .unwrap();
    assert_eq!(zeta, fitted(0));
}

/// A calibration study of the seed with `settings` in `[calibrate]` and
/// the observation `tables` appended.
fn study_with(settings: &str, tables: &str) -> String {
    format!(
        "extends = {}\nname = \"bad\"\n[analysis]\nkind = \"calibrate\"\n[calibrate]\nbudget = 4\n{settings}\n[[calibrate.unknown]]\nkey = \"mesh.damping_ratio\"\nmin = 0.02\nmax = 0.15\n{tables}",
        seed()
    )
}

fn with(tables: &str) -> String {
    study_with("", tables)
}

/// `(line N)` of the first line of `text` that is `needle`.
fn at(text: &str, needle: &str) -> String {
    let n = text.lines().position(|l| l == needle).expect("in the text") + 1;
    format!("(line {n})")
}

/// Runs `calibrate` on `text`: must exit 2 before any run, naming all of
/// `needles`.
fn refused(dir: &Path, name: &str, text: &str, needles: &[&str]) {
    let p = write(dir, name, text);
    let o = gearchaos(dir, &["calibrate", p.to_str().unwrap(), "--out", "never"]);
    assert_eq!(o.status.code(), Some(2), "{name}: {}", stdout(&o));
    let e = stderr(&o);
    for n in needles {
        assert!(e.contains(n), "{name}: `{n}` not in {e}");
    }
    assert!(!dir.join("never").exists());
}

#[test]
fn bad_observations_are_refused_with_file_line_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let t = with("\n[[calibrate.regime]]\nfrom_omega = 0.3\nto_omega = 0.4\nclass = \"period-1\"\n\n[[calibrate.regime]]\nfrom_omega = 0.5\nto_omega = 0.6\nclass = \"periodic\"\n");
    refused(
        d,
        "class.toml",
        &t,
        &[
            "class.toml",
            "calibrate.regime[1].class",
            &at(&t, "class = \"periodic\""),
            "`periodic` is no motion class",
            "quasi-periodic, chaotic, not periodic",
        ],
    );
    let t = with("\n[[calibrate.regime]]\nfrom_omega = 0.3\nto_omega = 0.5\nclass = \"period-1\"\n\n[[calibrate.regime]]\nfrom_omega = 0.45\nto_omega = 0.6\nclass = \"chaotic\"\n");
    let second = t
        .lines()
        .enumerate()
        .filter(|(_, l)| *l == "[[calibrate.regime]]")
        .nth(1)
        .unwrap()
        .0
        + 1;
    refused(
        d,
        "overlap.toml",
        &t,
        &[
            "calibrate.regime[1]",
            "overlaps regime[0]",
            &format!("(line {second})"),
        ],
    );
    refused(
        d,
        "range.toml",
        &with("\n[[calibrate.point]]\nrpm = 2e6\ndynamic_factor = 1.2\n"),
        &[
            "calibrate.point[0]",
            "pinion speed (rpm) = 2000000",
            "accepted:",
            "<= value <=",
        ],
    );
    let t = with("\n[[calibrate.point]]\nomega = 0.4\ndynamic_factor = nan\n");
    refused(
        d,
        "nan.toml",
        &t,
        &[
            "calibrate.point[0].dynamic_factor",
            &at(&t, "dynamic_factor = nan"),
            "accepted: a finite value > 0",
        ],
    );
    refused(
        d,
        "negative.toml",
        &with("\n[[calibrate.point]]\nomega = 0.4\nrms_dte_um = -3\n"),
        &[
            "calibrate.point[0].rms_dte_um",
            "= -3",
            "accepted: a finite value > 0",
        ],
    );
    write(
        d,
        "ragged.csv",
        "rpm,dynamic_factor\n3000,1.3\n3500,1.4,7\n",
    );
    refused(
        d,
        "ragged.toml",
        &study_with("observations = \"ragged.csv\"", ""),
        &["ragged.csv", "line 3", "3 cells, the header has 2"],
    );
    write(d, "word.csv", "omega,rms_dte_um\n0.4,abc\n");
    refused(
        d,
        "word.toml",
        &study_with("observations = \"word.csv\"", ""),
        &["word.csv", "line 2", "`abc`"],
    );
    write(d, "far.csv", "omega,dynamic_factor\n0.4,1.3\n250,1.4\n");
    refused(
        d,
        "far.toml",
        &study_with("observations = \"far.csv\"", ""),
        &["far.csv", "line 3", "Omega = 250", "<= value <= 100"],
    );
    refused(d, "none.toml", &with(""), &["no observations"]);
}

#[test]
fn a_calibration_run_writes_a_report_section_with_its_verdict() {
    let dir = tempfile::tempdir().unwrap();
    let study = cli::studies().join("seed-calibrate.toml");
    let out = dir.path().join("run");
    let o = gearchaos(
        dir.path(),
        &[
            "run",
            study.to_str().unwrap(),
            "--set",
            "calibrate.budget=4",
            "--out",
            out.to_str().unwrap(),
            "-q",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j = json(&out.join("calibration.json"));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("id=\"calibrate\""), "no calibration section");
    assert!(html.contains("The observations pin down"));
    // The verdict states the agreement the record holds.
    let after = j["after"]["regimes"].as_f64().unwrap();
    let share = format!("agrees over {:.0} %", 100.0 * (1.0 - after));
    assert!(html.contains(&share), "{share}");
    for u in j["unknowns"].as_array().unwrap() {
        assert!(html.contains(u["key"].as_str().unwrap()));
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("Calibration (seed-calibrate):"), "findings");
}

//! Calibration (`gearchaos calibrate`): known parameters recovered from
//! observations the tool generated itself, an unknown the observations
//! cannot see flagged instead of "recovered", the calibrated study running
//! as it is, and bad observations refused with file, line and range.
use crate::common::cli;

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

/// The verdict at `w` of `c` (the study with Omega set) from the static
/// equilibrium, without a time history.
fn from_equilibrium(c: &gearchaos::study::Case, w: f64) -> gearchaos::analysis::PointResult<10> {
    analyse(
        &c.groups,
        w,
        &InitialState::Equilibrium,
        &c.solver,
        &c.classify,
        false,
    )
    .unwrap()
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
        let r = from_equilibrium(&c, w);
        assert_eq!(r.class.to_string(), "period-1", "Omega {w}");
        assert_eq!(r.load.impact_regime.to_string(), "no-impact", "Omega {w}");
        let dte = r.load.rms_dte.unwrap() * b_um;
        points.push_str(&format!(
            "\n[[calibrate.point]]\nomega = {w}\ndynamic_factor = {:.12}\nrms_dte_um = {dte:.12}\n",
            r.load.dynamic_factor
        ));
    }
    // The fit starts from perturbed values; the backlash never closes in
    // this speed range, so nothing observed depends on it. The data are
    // the tool's own to 12 digits: their stated noise is 0.1 %.
    let fit = format!(
        "{}\n[analysis]\nkind = \"calibrate\"\n[calibrate]\nbudget = 200\nparticles = 8\nglobal_fraction = 0.3\n[calibrate.noise]\ndynamic_factor = 0.001\nrms_dte = 0.001\n\n[[calibrate.unknown]]\nkey = \"mesh.damping_ratio\"\nmin = 0.02\nmax = 0.15\n\n[[calibrate.unknown]]\nkey = \"transmission_error.amplitude_um\"\nmin = 10\nmax = 50\n\n[[calibrate.unknown]]\nkey = \"mesh.total_backlash_um\"\nmin = 150\nmax = 300\n\n[[calibrate.regime]]\nfrom_omega = 0.3\nto_omega = 0.58\nclass = \"period-1\"\n{points}",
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
            "pinion speed (rpm) = 2e6",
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
    // A Campbell matrix: ragged rows, bad cells and speeds, columns that
    // do not ascend, each named with its file and line.
    let campbell_file =
        |file: &str| study_with(&format!("[calibrate.campbell]\nfile = \"{file}\""), "");
    let campbell = |name: &str, csv: &str| {
        write(d, &format!("{name}.csv"), csv);
        campbell_file(&format!("{name}.csv"))
    };
    refused(
        d,
        "c-ragged.toml",
        &campbell(
            "c-ragged",
            "rpm,100,200,300\n# a comment\n3000,0.1,0.2,0.3\n3500,0.1,0.2\n",
        ),
        &["c-ragged.csv", "line 4", "3 cells, the header has 4"],
    );
    refused(
        d,
        "c-negative.toml",
        &campbell("c-negative", "rpm,100,200\n3000,0.1,-0.2\n"),
        &[
            "c-negative.csv",
            "line 2",
            "amplitude (um) at 200 Hz = -0.2",
            "a finite value >= 0",
        ],
    );
    refused(
        d,
        "c-nan.toml",
        &campbell("c-nan", "rpm,100,200\n3000,NaN,0.2\n"),
        &["c-nan.csv", "line 2", "a finite value >= 0"],
    );
    refused(
        d,
        "c-order.toml",
        &campbell("c-order", "rpm,100,300,200\n3000,0.1,0.2,0.3\n"),
        &[
            "c-order.csv",
            "line 1",
            "must ascend: 200 Hz follows 300 Hz",
        ],
    );
    refused(
        d,
        "c-speed.toml",
        &campbell("c-speed", "rpm,100,200\n3000,0.1,0.2\n9e7,0.1,0.2\n"),
        &[
            "c-speed.csv",
            "line 3",
            "pinion speed (rpm) = 9e7",
            "<= value <=",
        ],
    );
    refused(
        d,
        "c-twice.toml",
        &campbell("c-twice", "rpm,100,200\n3000,0.1,0.2\n3000,0.1,0.2\n"),
        &["c-twice.csv", "line 3", "also the speed of line 2"],
    );
    refused(
        d,
        "c-header.toml",
        &campbell("c-header", "speed,100,200\n3000,0.1,0.2\n"),
        &["c-header.csv", "line 1", "starts with `speed`"],
    );
    refused(
        d,
        "c-off.toml",
        &campbell("c-off", "rpm,1,2\n3000,0.1,0.2\n"),
        &["c-off.csv", "no mesh order 1-3", "columns span 1 .. 2 Hz"],
    );
    refused(
        d,
        "c-speeds.toml",
        &study_with("[calibrate.campbell]\nfile = \"c-off.csv\"\nspeeds = 0", ""),
        &["calibrate.campbell.speeds", "1 <= value <= 200"],
    );
    // A zero on a track needs a noise floor (log scale).
    refused(
        d,
        "c-zero.toml",
        &campbell(
            "c-zero",
            "rpm,1000,2000,3000,4000,5000,6000\n3000,0,0,0,0,0,0\n",
        ),
        &["c-zero.csv", "line 2", "reads 0 um", "floor_um"],
    );
    refused(
        d,
        "c-nofile.toml",
        &campbell_file("nowhere.csv"),
        &["nowhere.csv", "cannot read the Campbell matrix"],
    );
    // Observation CSVs: a column twice is refused; a byte-order mark,
    // comments and CRLF line ends are read.
    write(d, "twice.csv", "rpm,order1_um,order1_um\n3000,3,300\n");
    refused(
        d,
        "twice.toml",
        &study_with("observations = \"twice.csv\"", ""),
        &["twice.csv", "line 1", "`order1_um` is there twice"],
    );
    write(
        d,
        "bom.csv",
        "\u{feff}# rig notes\r\nomega,dynamic_factor\r\n# a comment\r\n0.4,-1\r\n",
    );
    refused(
        d,
        "bom.toml",
        &study_with("observations = \"bom.csv\"", ""),
        &["bom.csv", "line 4", "dynamic factor = -1"],
    );
    // Mesh-order amplitudes of a steady point: > 0, um only with scales.
    refused(
        d,
        "order.toml",
        &with("\n[[calibrate.point]]\nomega = 0.4\norder2_um = 0\n"),
        &[
            "calibrate.point[0].order2_um",
            "amplitude of mesh order 2 (um) = 0",
            "a finite value > 0",
        ],
    );
}

/// A calibration of the seed with one unknown `key` in `[min, max]`.
fn unknown(key: &str, min: f64, max: f64, tables: &str) -> String {
    format!(
        "extends = {}\nname = \"bad\"\n[analysis]\nkind = \"calibrate\"\n[calibrate]\nbudget = 4\n[[calibrate.unknown]]\nkey = \"{key}\"\nmin = {min}\nmax = {max}\n{tables}",
        seed()
    )
}

#[test]
fn what_a_fit_cannot_give_is_refused_before_the_search() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let point = "\n[[calibrate.point]]\nomega = 0.4\ndynamic_factor = 1.2\n";
    // The seed states mesh.damping_ratio = 0.03: outside the bounds it
    // would be scored as the "before" and could be reported as the fit.
    refused(
        d,
        "start.toml",
        &unknown("mesh.damping_ratio", 0.07, 0.1, point),
        &[
            "calibrate.unknown[0]",
            "`mesh.damping_ratio` = 0.03 outside the unknown's bounds 0.07 .. 0.1",
        ],
    );
    refused(
        d,
        "whole.toml",
        &unknown("geometry.teeth_pinion", 20.0, 40.0, point),
        &["calibrate.unknown[0]", "takes whole numbers"],
    );
    for key in ["operating.pinion_speed_rpm", "operating.omega", "rpm"] {
        refused(
            d,
            "speed.toml",
            &unknown(key, 0.5, 0.6, point),
            &[
                "calibrate.unknown[0]",
                "the speed is what the observations are over",
            ],
        );
    }
    let t =
        with("\n[[calibrate.regime]]\nfrom_omega = 0.3\nto_omega = 0.4\nclass = \"period-4097\"\n");
    refused(
        d,
        "period.toml",
        &t,
        &[
            "calibrate.regime[0].class",
            &at(&t, "class = \"period-4097\""),
            "classify.max_period = 32",
            "period-1 .. period-32",
        ],
    );
    write(d, "header.csv", "rpm,dynamic_factor\n");
    refused(
        d,
        "header.toml",
        &study_with("observations = \"header.csv\"", ""),
        &["header.csv", "line 1", "a header and no rows"],
    );
}

#[test]
fn a_calibration_named_on_the_command_line_writes_a_study_that_loads() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let study = cli::studies().join("seed-calibrate.toml");
    let o = gearchaos(
        d,
        &[
            "calibrate",
            study.to_str().unwrap(),
            "--budget",
            "2",
            "--set",
            "name=x",
            "--set",
            "description=y",
            "--quiet",
            "--out",
            "c",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let toml = std::fs::read_to_string(d.join("c/calibrated.toml")).unwrap();
    assert_eq!(toml.matches("\nname = ").count(), 1, "{toml}");
    assert!(toml.contains("name = \"x-calibrated\""), "{toml}");
    let s = Study::load(&d.join("c/calibrated.toml"), &[]).unwrap();
    assert_eq!(s.name, "x-calibrated");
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

/// The mesh-order amplitudes and the RMS transmission error of a time
/// simulation against the harmonic balance of the linear equations (the
/// `frf` kind's solver): where contact holds the pair is linear, so both
/// must agree to the integration's accuracy (measured: 3e-8 .. 1.2e-6).
#[test]
fn mesh_order_amplitudes_and_rms_dte_match_the_harmonic_balance_where_contact_holds() {
    use gearchaos::model::linear::Linear;
    let tmp = tempfile::tempdir().unwrap();
    let truth = write(tmp.path(), "truth.toml", &pair(0.06, 30.0));
    let study = Study::from_document(Document::load(&truth).unwrap(), &[]).unwrap();
    for w in [0.3, 0.45, 0.58] {
        let c = Knob::Omega.apply(&study.case, w).unwrap();
        let r = from_equilibrium(&c, w);
        assert_eq!(r.load.impact_regime.to_string(), "no-impact", "Omega {w}");
        let hb = Linear::of(&c.groups).solve(w, 24).unwrap();
        let orders = r.load.mesh_orders.unwrap();
        let mut power = 0.0;
        for k in 1..=24 {
            power += 2.0 * hb.x(k).norm_sqr();
        }
        for (n, &a) in orders.iter().enumerate() {
            let exact = 2.0 * hb.x(n + 1).norm();
            assert!(
                (a - exact).abs() <= 1e-5 * exact,
                "Omega {w}, order {}: {a} vs {exact}",
                n + 1
            );
        }
        let rms = r.load.rms_dte.unwrap();
        assert!(
            (rms - power.sqrt()).abs() <= 1e-5 * power.sqrt(),
            "Omega {w}: RMS {rms} vs {}",
            power.sqrt()
        );
    }
}

/// A measured Campbell matrix (rpm x Hz -> um) written from the model's
/// own tracks at known parameters: the calibration reads the mesh-order
/// tracks off it and recovers the parameters from them alone.
#[test]
fn a_campbell_matrix_alone_recovers_damping_and_error_amplitude_within_two_percent() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let truth = write(dir, "truth.toml", &pair(0.06, 30.0));
    let study = Study::from_document(Document::load(&truth).unwrap(), &[]).unwrap();
    let b_um = study.case.physical.as_ref().unwrap().half_backlash_m * 1e6;
    let per = study.rpm_per_omega().unwrap();
    let hz_per_omega = study
        .case
        .groups
        .scale
        .as_ref()
        .unwrap()
        .mesh_frequency_hz(1.0);
    // 240 columns up to 3.3 x the top mesh frequency; a noise floor of
    // 1e-4 um, each order's amplitude in the column nearest its frequency.
    let top = 3.3 * hz_per_omega * SPEEDS[SPEEDS.len() - 1];
    let cols: Vec<f64> = (1..=240).map(|j| j as f64 * top / 240.0).collect();
    let mut csv =
        String::from("# written by the test from the model at damping 0.06, TE 30 um\nrpm");
    for f in &cols {
        csv.push_str(&format!(",{f:.6}"));
    }
    csv.push('\n');
    let mut written = vec![];
    for w in SPEEDS {
        let c = Knob::Omega.apply(&study.case, w).unwrap();
        let r = from_equilibrium(&c, w);
        let orders = r.load.mesh_orders.unwrap().map(|a| a * b_um);
        let mut cells = vec![1e-4; cols.len()];
        for (n, a) in orders.iter().enumerate() {
            let f = (n + 1) as f64 * hz_per_omega * w;
            let j = cols
                .iter()
                .enumerate()
                .min_by(|x, y| (x.1 - f).abs().total_cmp(&(y.1 - f).abs()))
                .unwrap()
                .0;
            cells[j] = *a;
        }
        let rpm = w * per;
        csv.push_str(&format!("{rpm:.9}"));
        for a in cells {
            csv.push_str(&format!(",{a:.12e}"));
        }
        csv.push('\n');
        written.push(orders);
    }
    write(dir, "campbell.csv", &csv);
    let fit = format!(
        "{}\n[analysis]\nkind = \"calibrate\"\n[calibrate]\nbudget = 200\nparticles = 8\nglobal_fraction = 0.3\n[calibrate.campbell]\nfile = \"campbell.csv\"\nfloor_um = 1e-3\n\n[[calibrate.unknown]]\nkey = \"mesh.damping_ratio\"\nmin = 0.02\nmax = 0.15\n\n[[calibrate.unknown]]\nkey = \"transmission_error.amplitude_um\"\nmin = 10\nmax = 50\n\n[[calibrate.unknown]]\nkey = \"mesh.total_backlash_um\"\nmin = 150\nmax = 300\n",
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
    // The tracks read off the matrix are the amplitudes written.
    let rows = j["campbell"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), SPEEDS.len());
    for (row, orders) in rows.iter().zip(&written) {
        for (n, a) in orders.iter().enumerate() {
            let o = row["observed_um"][n].as_f64().unwrap();
            assert!((o - a).abs() <= 1e-9 * a, "{o} vs {a}");
        }
    }
    let fitted = |i: usize| j["unknowns"][i]["fitted"].as_f64().unwrap();
    assert!(
        (fitted(0) - 0.06).abs() <= 0.02 * 0.06,
        "damping {}",
        fitted(0)
    );
    assert!((fitted(1) - 30.0).abs() <= 0.02 * 30.0, "TE {}", fitted(1));
    assert_eq!(j["unknowns"][0]["identified"], true);
    assert_eq!(j["unknowns"][1]["identified"], true);
    assert_eq!(j["unknowns"][2]["identified"], false);
    let (before, after) = (
        j["before"]["campbell"].as_f64().unwrap(),
        j["after"]["campbell"].as_f64().unwrap(),
    );
    assert!(
        after < 1e-4 && before > 100.0 * after,
        "{before} -> {after}"
    );
    assert_eq!(
        j["after"]["track_fit"].as_array().unwrap().len(),
        3 * SPEEDS.len()
    );
    let svg = std::fs::read_to_string(out.join("calibration_campbell.svg")).unwrap();
    assert!(svg.contains("measured") && svg.contains("calibrated"));
    assert!(out.join("calibration_campbell.png").is_file());
}

/// A calibration is the same on 1 and 2 threads, and one interrupted
/// (SIGINT) and resumed from its journal writes the same files, byte for
/// byte, as one that ran through.
#[test]
fn a_calibration_is_thread_count_independent_and_resumes_to_the_same_bytes() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let truth = write(d, "truth.toml", &pair(0.06, 30.0));
    let study = Study::from_document(Document::load(&truth).unwrap(), &[]).unwrap();
    let mut points = String::new();
    for w in SPEEDS {
        let c = Knob::Omega.apply(&study.case, w).unwrap();
        let r = from_equilibrium(&c, w);
        points.push_str(&format!(
            "\n[[calibrate.point]]\nomega = {w}\ndynamic_factor = {:.12}\n",
            r.load.dynamic_factor
        ));
    }
    let fit = format!(
        "{}\n[analysis]\nkind = \"calibrate\"\n[calibrate]\nbudget = 80\nparticles = 6\n\n[[calibrate.unknown]]\nkey = \"mesh.damping_ratio\"\nmin = 0.02\nmax = 0.15\n{points}",
        pair(0.045, 30.0)
    );
    write(d, "fit.toml", &fit);
    let run = |threads: &str, out: &str, resume: bool| {
        let mut c = Command::new(cli::BIN);
        c.args(["calibrate", "fit.toml", "--out", out])
            .current_dir(d)
            .env("RAYON_NUM_THREADS", threads)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        // The resumed run says how many evaluations it took from the journal.
        c.arg(if resume { "--resume" } else { "-q" });
        c
    };
    let o = run("2", "o/two", false).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run("1", "o/one", false).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let files = ["calibration.json", "history.csv", "calibrated.toml"];
    let bytes = |dir: &str, f: &str| std::fs::read(d.join(dir).join(f)).unwrap();
    for f in files {
        let (a, b) = (bytes("o/two", f), bytes("o/one", f));
        // calibrated.toml names the run's folder nowhere; the JSON neither.
        assert!(a == b, "{f} differs between 1 and 2 threads");
    }
    // Interrupted once a few evaluations are journalled, then resumed.
    let mut child = run("1", "o/cut", false).spawn().unwrap();
    let journal = d.join("o/.cut.journal");
    let t0 = Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |s| s.lines().count()) < 6 {
        assert!(child.try_wait().unwrap().is_none(), "finished first");
        assert!(t0.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let cut = child.wait_with_output().unwrap();
    assert_eq!(cut.status.code(), Some(130), "{}", stderr(&cut));
    assert!(journal.is_file() && !d.join("o/cut").exists());
    let kept = std::fs::read_to_string(&journal)
        .unwrap()
        .split_inclusive('\n')
        .filter(|l| l.ends_with('\n'))
        .count();
    let o = run("1", "o/cut", true).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let said = stdout(&o);
    let taken: usize = said
        .split("resumed: ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no resumed line: {said}"));
    assert!(taken >= 5 && taken <= kept, "{taken} of {kept}: {said}");
    for f in files {
        assert!(
            bytes("o/cut", f) == bytes("o/two", f),
            "{f}: the resumed run differs"
        );
    }
    assert!(!journal.exists());
}

/// `dynamic_factor_of = "mesh"`: an observed dynamic factor of the total
/// mesh force (a strain-gauge rig's) is matched by the model's total mesh
/// force, not its contact force. At the truth's own values the points'
/// misfit is zero with `mesh` and not with the default `contact` (the mesh
/// damping force separates the two); any other word is refused at its key.
#[test]
fn an_observed_mesh_force_dynamic_factor_is_compared_with_the_mesh_force() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let truth = write(dir, "truth.toml", &pair(0.06, 30.0));
    let study = Study::from_document(Document::load(&truth).unwrap(), &[]).unwrap();
    let mut points = String::new();
    let mut apart: f64 = 0.0;
    for w in [0.3, 0.45, 0.58] {
        let c = Knob::Omega.apply(&study.case, w).unwrap();
        let r = from_equilibrium(&c, w);
        let mesh = r.load.max_force / r.load.static_force;
        apart = apart.max((mesh / r.load.dynamic_factor).ln().abs());
        points.push_str(&format!(
            "\n[[calibrate.point]]\nomega = {w}\ndynamic_factor = {mesh:e}\n"
        ));
    }
    assert!(apart > 1e-4, "contact and mesh force differ: {apart}");
    let points_before = |of: &str| -> (bool, f64) {
        let text = format!(
            "{}\n[analysis]\nkind = \"calibrate\"\n[calibrate]\nbudget = 1\n{of}\n[[calibrate.unknown]]\nkey = \"mesh.damping_ratio\"\nmin = 0.02\nmax = 0.15\n{points}",
            pair(0.06, 30.0)
        );
        let f = write(dir, "fit.toml", &text);
        let out = dir.join(format!("out{}", of.len()));
        let o = gearchaos(
            dir,
            &[
                "calibrate",
                f.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "-q",
            ],
        );
        if !o.status.success() {
            assert!(
                stderr(&o).contains("calibrate.dynamic_factor_of"),
                "{}",
                stderr(&o)
            );
            return (false, f64::NAN);
        }
        let j = json(&out.join("calibration.json"));
        (true, j["before"]["points"].as_f64().unwrap())
    };
    let (_, mesh) = points_before("dynamic_factor_of = \"mesh\"");
    let (_, contact) = points_before("");
    assert!(mesh < 1e-20, "mesh: misfit {mesh} at the truth");
    assert!(contact > 1e-9, "contact: misfit {contact} at the truth");
    let (ran, _) = points_before("dynamic_factor_of = \"total\"");
    assert!(!ran);
}

/// `direction = "both"` (the section's default or one interval's): the
/// interval is compared on the run-up and on the run-down; overlapping
/// intervals of one direction stay refused; an unknown word names the
/// accepted ones.
#[test]
fn a_regime_seen_both_ways_is_compared_on_both_runs() {
    use gearchaos::calibrate::{CalibrateSpec, Way};
    let spec = |settings: &str, tables: &str| -> Result<Vec<(f64, Way)>, String> {
        let src = study_with(settings, tables);
        let study = Study::from_source(&src, "both.toml", &[]).map_err(|e| e.to_string())?;
        let s = CalibrateSpec::from_study(&study)
            .map_err(|e| e.to_string())?
            .unwrap();
        Ok(s.regimes
            .iter()
            .map(|r| (r.from_omega, r.direction))
            .collect())
    };
    let table = "[[calibrate.regime]]\nfrom_omega = 0.3\nto_omega = 0.4\nclass = \"period-1\"\n[[calibrate.regime]]\nfrom_omega = 0.6\nto_omega = 0.7\nclass = \"chaotic\"\ndirection = \"down\"\n";
    assert_eq!(
        spec("direction = \"both\"", table).unwrap(),
        vec![(0.3, Way::Up), (0.3, Way::Down), (0.6, Way::Down)]
    );
    assert_eq!(
        spec("", &table.replace("\"down\"", "\"both\"")).unwrap(),
        vec![(0.3, Way::Up), (0.6, Way::Up), (0.6, Way::Down)]
    );
    let overlap = "[[calibrate.regime]]\nfrom_omega = 0.3\nto_omega = 0.4\nclass = \"period-1\"\ndirection = \"both\"\n[[calibrate.regime]]\nfrom_omega = 0.35\nto_omega = 0.5\nclass = \"chaotic\"\ndirection = \"down\"\n";
    let e = spec("", overlap).unwrap_err();
    assert!(e.contains("overlaps"), "{e}");
    let e = spec("direction = \"sideways\"", table).unwrap_err();
    assert!(
        e.contains("calibrate.direction") && e.contains("up, down or both"),
        "{e}"
    );
}

/// The seed's regime table (a piecewise-constant score): at the optimum
/// every unknown's score rises at one ±10 % step and not at the other —
/// the fitted values are the corner of a plateau of equal scores, bounds
/// and not values — and none is called identified (a rule counting the
/// larger change alone called all four identified).
#[test]
fn a_plateau_edge_of_a_regime_table_is_a_bound_not_an_identified_value() {
    let dir = tempfile::tempdir().unwrap();
    let study = cli::studies().join("seed-calibrate.toml");
    let out = dir.path().join("up");
    let o = gearchaos(
        dir.path(),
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
    let best = j["score_after"].as_f64().unwrap();
    let flat = 1e-6 + 1e-3 * best;
    for (u, s) in j["unknowns"]
        .as_array()
        .unwrap()
        .iter()
        .zip(j["sensitivity"].as_array().unwrap())
    {
        let steps: Vec<f64> = s["steps"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p[1].as_f64().unwrap())
            .collect();
        let rises = steps.iter().filter(|&&x| x > best + flat).count();
        assert_eq!(
            u["bounded"].as_bool().unwrap(),
            steps.len() == 2 && rises == 2,
            "{u}"
        );
        if u["identified"].as_bool().unwrap() {
            assert!(
                u["bounded"].as_bool().unwrap(),
                "identified but one-sided: {u}"
            );
        }
        assert_eq!(
            rises, 1,
            "the seed's optimum is a plateau corner: {u} {steps:?}"
        );
        assert!(!u["identified"].as_bool().unwrap(), "{u}");
    }
    assert!(
        stdout(&o).contains("the edge of a plateau"),
        "{}",
        stdout(&o)
    );
}

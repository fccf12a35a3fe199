//! The command line, end to end.
use std::path::Path;
use std::process::Command;

fn gearchaos(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the binary runs")
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn simulate_writes_every_documented_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    let o = gearchaos(&[
        "simulate",
        "studies/seed.toml",
        "--omega",
        "0.9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "summary.json",
        "time_history.csv",
        "poincare.csv",
        "spectrum.csv",
        "time_history.svg",
        "time_history.png",
        "phase_portrait.svg",
        "phase_portrait.png",
        "poincare.svg",
        "poincare.png",
        "spectrum.svg",
        "spectrum.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    let summary: serde_json::Value =
        serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    for k in [
        "omega",
        "rpm",
        "lle",
        "lle_per_period",
        "class",
        "period",
        "dynamic_factor",
        "contact_loss_fraction",
        "backside_contact_fraction",
        "impact_regime",
        "parameters",
    ] {
        assert!(summary.get(k).is_some(), "summary.json lacks {k}");
    }
    assert_eq!(summary["class"], "period-1");
    assert_eq!(summary["period"], 1);
    let lle = summary["lle"].as_f64().unwrap();
    let per = summary["lle_per_period"].as_f64().unwrap();
    assert!((per - lle * 2.0 * std::f64::consts::PI / 0.9).abs() < 1e-12);
    let rpm = summary["rpm"].as_f64().unwrap();
    assert!((rpm / 0.9 - 7416.6).abs() < 1.0, "rpm {rpm}");
    for f in [
        "time_history.csv",
        "poincare.csv",
        "spectrum.csv",
        "summary.json",
    ] {
        let t = read(&out.join(f)).to_lowercase();
        assert!(
            !t.contains("nan") && !t.contains("inf"),
            "{f} contains NaN/inf"
        );
    }
    let th = read(&out.join("time_history.csv"));
    assert!(
        th.starts_with("tau,t_s,X,Y1,Z1,Y2,Z2,dX,dY1,dZ1,dY2,dZ2,delta,mesh_force,mesh_force_n,contact_force,damping_force\n")
    );
    let svg = read(&out.join("poincare.svg"));
    assert!(
        svg.contains("<svg") && svg.contains("<text"),
        "SVG without text"
    );
}

#[test]
fn json_flag_prints_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let o = gearchaos(&[
        "simulate",
        "studies/seed.toml",
        "--json",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    assert_eq!(v["class"], "period-1");
    let p = gearchaos(&["params", "studies/seed.toml", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&p.stdout).expect("params JSON");
    assert!((v["rpm_per_omega"].as_f64().unwrap() - 7416.6).abs() < 1.0);
    assert!(v["natural_frequency_hz"].as_f64().unwrap() > 4000.0);
}

#[test]
fn bad_input_exits_2_names_the_key_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let o = gearchaos(&[
        "simulate",
        "studies/seed.toml",
        "--set",
        "mesh.damping_ratio=-1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("mesh.damping_ratio") && err.contains("accepted"),
        "{err}"
    );
    assert!(
        !err.contains("backtrace") && !err.contains("panicked"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "one paragraph: {err}");
    assert!(!out.exists(), "an output folder was written");
    let o = gearchaos(&["simulate", "no/such/study.toml"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn same_input_same_files_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for d in [&a, &b] {
        let o = gearchaos(&[
            "simulate",
            "studies/seed.toml",
            "--omega",
            "0.75",
            "--out",
            d.to_str().unwrap(),
        ]);
        assert!(o.status.success());
    }
    for f in [
        "summary.json",
        "poincare.csv",
        "time_history.csv",
        "spectrum.csv",
        "poincare.svg",
    ] {
        assert_eq!(
            read(&a.join(f)),
            read(&b.join(f)),
            "{f} differs between runs"
        );
    }
}

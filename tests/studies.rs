//! The bundled studies load, `extends` composes studies, `run` dispatches.
use gearchaos::app::{load, Loaded};
use gearchaos::study::{Knob, Study, Suite};
use gearchaos::sweep::{Direction, Start, SweepSpec};
use std::path::Path;
use std::process::Command;

#[test]
fn every_bundled_study_is_valid() {
    let mut n = 0;
    for e in std::fs::read_dir("studies").unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            match Suite::load(&p).unwrap_or_else(|e| panic!("{e}")) {
                Some(suite) => {
                    for m in &suite.studies {
                        load(m, &[]).unwrap_or_else(|e| panic!("{e}"));
                    }
                }
                None => {
                    load(&p, &[]).unwrap_or_else(|e| panic!("{e}"));
                }
            }
            n += 1;
        }
    }
    assert!(n >= 5, "{n} studies");
}

#[test]
fn the_speed_study_covers_the_seed_range_both_ways() {
    let Loaded::Study(s) = load(Path::new("studies/seed-speed.toml"), &[]).unwrap() else {
        panic!("the speed study is a study, not a suite")
    };
    let sw = SweepSpec::from_study(&s)
        .unwrap()
        .expect("a [sweep] section");
    assert_eq!(s.kind, "sweep");
    assert_eq!(sw.axis.param, Knob::Omega);
    assert!((sw.axis.from - 0.0273).abs() < 1e-12 && (sw.axis.to - 1.637).abs() < 1e-12);
    assert_eq!((sw.direction, sw.start), (Direction::Both, Start::Continue));
    // Inherited from seed.toml.
    let seed = Study::load(Path::new("studies/seed.toml"), &[]).unwrap();
    assert_eq!(
        format!("{:?}", s.case.groups),
        format!("{:?}", seed.case.groups)
    );
}

#[test]
fn extends_overrides_and_replaces_alternative_keys() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy("studies/seed.toml", dir.path().join("seed.toml")).unwrap();
    let child = dir.path().join("child.toml");
    std::fs::write(
        &child,
        "extends = \"seed.toml\"\n[mesh]\nhalf_backlash_mm = 0.05\n",
    )
    .unwrap();
    let s = Study::load(&child, &[]).unwrap();
    let p = s.case.physical.unwrap();
    assert!((p.half_backlash_m - 0.05e-3).abs() < 1e-15);
    assert!((p.mesh_stiffness_n_m - 5.968e9).abs() < 1.0);
    std::fs::write(&child, "extends = \"missing.toml\"\n").unwrap();
    let e = Study::load(&child, &[]).unwrap_err().to_string();
    assert!(e.contains("extends") && e.contains("missing.toml"), "{e}");
}

#[test]
fn run_dispatches_on_the_study_kind() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args([
            "run",
            "studies/seed-damping.toml",
            "--quiet",
            "--set",
            "sweep.points=3",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("points.csv").is_file() && out.join("bifurcation.svg").is_file());
    let map_out = dir.path().join("m");
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args([
            "run",
            "studies/seed-map.toml",
            "--quiet",
            "--set",
            "map.x_points=3",
            "--set",
            "map.y_points=2",
            "--out",
        ])
        .arg(&map_out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "map.csv",
        "map_class.svg",
        "map_lle.png",
        "map_dynamic_factor.svg",
        "summary.json",
    ] {
        assert!(map_out.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(map_out.join("map.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6);
}

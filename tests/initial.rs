//! `[initial]`: the start of simulate and of a sweep's first point, so a
//! user lands on a chosen one of coexisting attractors (issue 22). At the
//! seed's Omega 0.6 the static equilibrium settles on the no-impact
//! period-1 orbit and a kick of -1.5 on X' on the double-sided impacting one.
use crate::common;

use gearchaos::analysis::{analyse, InitialState, PointResult};
use gearchaos::model::GearSystem;
use gearchaos::study::{Knob, Study};
use gearchaos::sweep::{sweep, Axis, Direction, Spacing, Start, SweepSpec};
use std::path::Path;

fn at_start(study: &Study) -> PointResult<10> {
    let c = &study.case;
    analyse(
        &c.groups,
        c.omega,
        &c.initial,
        &c.solver,
        &c.classify,
        false,
    )
    .unwrap()
}

/// A study extending the seed with `text` appended, in a temporary folder.
fn study_with(text: &str) -> (tempfile::TempDir, Result<Study, String>) {
    let dir = tempfile::tempdir().unwrap();
    let seed = std::fs::canonicalize("studies/seed.toml").unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(
        &path,
        format!(
            "extends = {:?}\n[operating]\nomega = 0.6\n{text}",
            seed.display()
        ),
    )
    .unwrap();
    let s = Study::load(&path, &[]).map_err(|e| e.to_string());
    (dir, s)
}

#[test]
fn a_kick_lands_on_the_impacting_attractor_and_a_stated_state_is_the_same_start() {
    let plain = common::seed(&["operating.omega=0.6"]);
    assert_eq!(plain.case.initial, InitialState::Equilibrium);
    let p = at_start(&plain);
    assert_eq!(p.load.backside_contact_fraction, 0.0);
    assert_eq!(p.load.contact_loss_fraction, 0.0);

    let kicked = common::seed(&["operating.omega=0.6", "initial.kick_dx=-1.5"]);
    assert_eq!(kicked.case.initial, InitialState::Kicked(-1.5));
    let k = at_start(&kicked);
    assert!(k.load.backside_contact_fraction > 0.1, "{:?}", k.load);
    assert_eq!(k.class.period(), Some(1));

    // The same start written out as a state: the same run, bit for bit.
    let mut x = GearSystem::new(&kicked.case.groups, 0.6).static_equilibrium();
    x[5] -= 1.5;
    let list: Vec<String> = x.iter().map(|v| format!("{v:e}")).collect();
    let (_d, s) = study_with(&format!("[initial]\nstate = [{}]\n", list.join(", ")));
    let s = s.unwrap();
    assert_eq!(s.case.initial, InitialState::State(x.as_slice().to_vec()));
    let r = at_start(&s);
    assert_eq!(r.final_state, k.final_state);
    assert_eq!(r.lle, k.lle);
}

#[test]
fn a_continued_sweep_starts_its_first_point_at_the_initial_state() {
    let first = |sets: &[&str]| {
        let study = common::seed(sets);
        let spec = SweepSpec {
            axis: Axis::new(Knob::Omega, 0.6, 0.61, 2, Spacing::Lin, &study.case).unwrap(),
            direction: Direction::Up,
            start: Start::Continue,
        };
        let p = sweep(&study.case, &spec, &|| {}).remove(0).points.remove(0);
        p.expect("the point runs")
    };
    let plain = first(&[]);
    let kicked = first(&["initial.kick_dx=-1.5"]);
    assert_eq!(plain.backside_contact_fraction, 0.0);
    assert!(kicked.backside_contact_fraction > 0.1);
}

#[test]
fn bad_initial_sections_are_refused_naming_the_key() {
    let cases = [
        (
            "[initial]\nkick_dx = 1.0\nequilibrium = true\n",
            "initial.equilibrium",
            "not initial.kick_dx and initial.equilibrium",
        ),
        (
            "[initial]\nstate = [0.0, 1.0]\n",
            "initial.state",
            "exactly 10",
        ),
        (
            "[initial]\nstate = [0, 0, 0, 0, 0, nan, 0, 0, 0, 0]\n",
            "initial.state",
            "value 6 (dX) is NaN",
        ),
        (
            "[initial]\nequilibrium = false\n",
            "initial.equilibrium",
            "gives no start",
        ),
        ("[initial]\nkick_dx = 1e9\n", "initial.kick_dx", "1000"),
        ("[initial]\nkick = 1.0\n", "kick", "unknown field"),
    ];
    // A list through --set is a TOML array, checked as in the file.
    let e = Study::load(
        Path::new("studies/seed.toml"),
        &["initial.state=[0, 0.5]".to_string()],
    )
    .expect_err("two values");
    assert!(e.to_string().contains("2 values given"), "{e}");
    for (text, key, says) in cases {
        let (_d, s) = study_with(text);
        let e = s.expect_err(text);
        assert!(e.contains(key) && e.contains(says), "{text}: {e}");
    }
}

#[test]
fn simulate_echoes_the_start_in_summary_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(["simulate", "studies/seed.toml", "--set"])
        .args(["initial.kick_dx=-1.5", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let init = &v["parameters"]["initial"];
    assert_eq!(init["kind"], "kick");
    assert_eq!(init["kick_dx"], -1.5);
    assert!(Path::new(&out).join("time_history.csv").exists());
}

/// A run-up starts where `[initial]` says; a kind that makes its own
/// starts (basins) says that the stated start does not apply.
#[test]
fn runup_starts_at_the_initial_state_and_basins_say_they_do_not() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str], out: &str| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_gearchaos"))
            .args(args)
            .arg("--out")
            .arg(dir.path().join(out))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    let ru = ["runup", "studies/seed.toml", "--from-rpm", "4000"];
    let ru = [&ru[..], &["--to-rpm", "4100", "--time-s", "0.02"]].concat();
    run(&ru, "a");
    run(&[&ru[..], &["--set", "initial.kick_dx=-1.5"]].concat(), "b");
    let read = |d: &str| std::fs::read(dir.path().join(d).join("runup.csv")).unwrap();
    assert_ne!(read("a"), read("b"), "the kick changed nothing");
    let text = run(
        &[
            "basins",
            "studies/seed.toml",
            "--starts",
            "2",
            "--set",
            "initial.kick_dx=-1.5",
        ],
        "c",
    );
    assert!(
        text.contains("`[initial]` does not apply to basins"),
        "{text}"
    );
}

/// The spur pair takes a stated start of its own two states (`x`, `dx`):
/// the equilibrium `x = 1 + F_m` with a kick on `dx` written out is the
/// kick, bit for bit; a helical pair's ten states are refused naming the
/// spur pair's two.
#[test]
fn a_stated_state_of_the_spur_pair_is_its_own_two_states() {
    let spur = |sets: &[&str]| {
        let o: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Study::load(Path::new("studies/spur-sdof.toml"), &o).map_err(|e| e.to_string())
    };
    let kicked = spur(&["initial.kick_dx=-0.7"]).unwrap();
    let f_m = kicked.case.spur().unwrap().f_m;
    let stated = spur(&[&format!("initial.state=[{:e}, -0.7]", 1.0 + f_m)]).unwrap();
    assert_eq!(
        stated.case.initial,
        InitialState::State(vec![1.0 + f_m, -0.7])
    );
    let run =
        |s: &Study| gearchaos::sweep::sweep_point(&s.case, s.case.omega, &s.case.initial).unwrap();
    let (a, b) = (run(&kicked), run(&stated));
    assert_eq!(a.class, b.class);
    assert_eq!(a.dynamic_factor.to_bits(), b.dynamic_factor.to_bits());
    assert_eq!(a.handover, b.handover);
    let ten = format!("initial.state=[{}]", ["0.5"; 10].join(", "));
    let err = spur(&[&ten]).unwrap_err();
    assert!(
        err.contains("initial.state") && err.contains("exactly 2 (x, dx)"),
        "{err}"
    );
}

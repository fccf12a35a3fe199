//! Regression tests for defects found in review.
use gearchaos::optimise::search::{search, Objective, SearchSettings};
use gearchaos::optimise::{
    design_case, evaluate_design, nominal_values, Design, DesignSpace, DesignVar, OptimiseSpec,
};
use gearchaos::study::{Knob, Study};
use gearchaos::sweep::{Axis, Spacing};
use std::path::Path;

fn seed(o: &[&str]) -> Study {
    let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
    Study::load(Path::new("studies/seed.toml"), &o).unwrap()
}

fn space(key: &str, min: f64, max: f64) -> DesignSpace {
    DesignSpace {
        vars: vec![DesignVar {
            knob: Knob::by_name(key).unwrap(),
            min,
            max,
            band: None,
        }],
        speed_range_rpm: (2000.0, 4000.0),
        window_width_rpm: (1000.0, 1000.0),
        speeds: 2,
    }
}

#[test]
fn a_design_that_fails_everywhere_costs_more_than_any_real_one() {
    let s = seed(&[
        "solver.record_periods=16",
        "solver.transient_periods_max=40",
    ]);
    let sp = space("mesh.damping_ratio", 0.03, 0.17);
    let o = OptimiseSpec::from_study(&s)
        .unwrap()
        .map(|o| o.objective)
        .unwrap_or_default();
    let bad = Design {
        values: vec![-1.0],
        rpm_lo: 2000.0,
        rpm_hi: 3000.0,
    };
    let e = evaluate_design(&s.case, &sp, &o, &bad);
    assert_eq!(e.metrics.failed, 2);
    assert!(e.objective > 10.0, "failed design cost {}", e.objective);
    let good = evaluate_design(
        &s.case,
        &sp,
        &o,
        &Design {
            values: vec![0.05],
            ..bad
        },
    );
    assert!(good.objective < e.objective);
}

#[test]
fn whole_number_design_variables_are_rounded() {
    let s = seed(&[]);
    let sp = space("geometry.teeth_pinion", 30.0, 40.0);
    let d = design_case(
        &s.case,
        &sp,
        &Design {
            values: vec![33.7],
            rpm_lo: 2000.0,
            rpm_hi: 3000.0,
        },
    )
    .unwrap();
    assert_eq!(d.physical.unwrap().teeth[0], 34);
}

#[test]
fn a_speed_set_before_a_key_override_survives_it() {
    let s = seed(&[]);
    let fast = Knob::Omega.apply(&s.case, 0.7).unwrap();
    let damped = Knob::resolve("mesh.damping_ratio", &s.case)
        .unwrap()
        .apply(&fast, 0.1)
        .unwrap();
    assert!((damped.omega - 0.7).abs() < 1e-15, "Omega {}", damped.omega);
}

#[test]
fn nominal_values_read_alternative_keys_and_defaults() {
    let s = Study::load(Path::new("studies/design-seed.toml"), &[]).unwrap();
    let spec = OptimiseSpec::from_study(&s).unwrap().unwrap();
    let v = nominal_values(&s.case, &spec.space);
    assert!(
        (v[0] - 0.11).abs() < 1e-12,
        "nominal half backlash {}",
        v[0]
    );
    assert!((v[1] - 0.03).abs() < 1e-12, "nominal damping {}", v[1]);
}

#[test]
fn overriding_the_alternative_of_a_declared_assumption_works() {
    let s = seed(&["load.tangential_force_n=50000"]);
    assert!((s.case.physical.unwrap().tangential_force_n - 5e4).abs() < 1e-9);
    assert!(s
        .assumed
        .iter()
        .any(|(k, _)| k == "load.tangential_force_n"));
}

#[test]
fn extends_gives_the_child_its_own_name_and_keeps_both_alternatives_an_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy("studies/seed.toml", dir.path().join("seed.toml")).unwrap();
    let child = dir.path().join("mine.toml");
    std::fs::write(&child, "extends = \"seed.toml\"\n").unwrap();
    assert_eq!(Study::load(&child, &[]).unwrap().name, "mine");
    std::fs::write(
        &child,
        "extends = \"seed.toml\"\n[mesh]\nhalf_backlash_mm = 0.1\ntotal_backlash_um = 200\n",
    )
    .unwrap();
    let e = Study::load(&child, &[]).unwrap_err().to_string();
    assert!(e.contains("not both"), "{e}");
}

#[test]
fn log_sweeps_end_exactly_on_their_bounds() {
    let s = seed(&[]);
    let k = Knob::resolve("mesh.damping_ratio", &s.case).unwrap();
    let a = Axis::new(k, 0.01, 10.0, 7, Spacing::Log, &s.case).unwrap();
    let v = a.values();
    assert_eq!(v[0].to_bits(), 0.01f64.to_bits());
    assert_eq!(v[6].to_bits(), 10.0f64.to_bits());
    assert!(v.iter().all(|x| k.apply(&s.case, *x).is_ok()));
}

struct Bowl;
impl Objective for Bowl {
    type Detail = ();
    fn dim(&self) -> usize {
        2
    }
    fn evaluate(&self, u: &[f64]) -> (f64, ()) {
        ((u[0] - 0.4).powi(2) + (u[1] - 0.6).powi(2), ())
    }
}

#[test]
fn a_budget_below_the_swarm_size_is_respected() {
    let r = search(
        &Bowl,
        &SearchSettings {
            budget: 5,
            seed: 1,
            particles: 12,
            global_fraction: 0.75,
            fill_budget: false,
        },
        &|| {},
    )
    .unwrap();
    assert!(
        r.history.len() <= 5,
        "{} evaluations for a budget of 5",
        r.history.len()
    );
}

#[test]
fn tiny_omega_and_degenerate_stiffness_are_rejected() {
    let s = seed(&[]);
    assert!(Knob::Omega
        .apply(&s.case, 1e-6)
        .unwrap_err()
        .to_string()
        .contains("0.001"));
    let e = Study::load(
        Path::new("studies/seed.toml"),
        &["mesh.stiffness_n_per_m=1e-300".into()],
    )
    .unwrap_err();
    assert!(e.to_string().contains("mesh.stiffness_n_per_m"), "{e}");
}

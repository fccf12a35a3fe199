//! Parameter conversion of studies/seed.toml against MODEL.md section 4.
use gearchaos::study::Study;
use std::path::Path;

fn seed() -> Study {
    Study::load(Path::new("studies/seed.toml"), &[]).expect("seed study is valid")
}

fn close(name: &str, got: f64, want: f64, rel: f64) {
    assert!(
        ((got - want) / want).abs() <= rel,
        "{name}: got {got}, MODEL.md says {want} (rel tol {rel})"
    );
}

#[test]
fn seed_derived_values_match_model_md() {
    let s = seed();
    let p = s.case.physical.as_ref().unwrap();
    let g = &s.case.groups;
    let sc = g.scale.as_ref().unwrap();
    // MODEL.md quotes 4-5 significant digits.
    close("m1", p.mass_kg[0], 19.857, 2e-4);
    close("m2", p.mass_kg[1], 124.10, 2e-4);
    close("J1", p.inertia_kg_m2[0], 0.1142, 5e-4);
    close("J2", p.inertia_kg_m2[1], 4.461, 5e-4);
    close("m_e", sc.equivalent_mass_kg, 8.559, 2e-4);
    close("w_n", sc.natural_frequency_rad_s, 26406.0, 1e-4);
    close("cc", g.cc, 0.86195, 1e-5);
    close("cs", g.cs, -0.28006, 1e-4);
    close("mu_1", g.mu[0], 0.43103, 1e-4);
    close("mu_2", g.mu[1], 0.068965, 1e-4);
    close("r_1y", g.r[0], 0.25637, 1e-4);
    close("r_1z", g.r[1], 0.25637, 1e-4);
    close("r_2y", g.r[2], 0.10255, 1e-4);
    close("r_2z", g.r[3], 0.10255, 1e-4);
    close("F_m", g.f_m, 0.13500, 1e-4);
    close("E_a", g.e_a, 0.21818, 1e-4);
    close("rpm per Omega", sc.rpm_per_omega(), 7416.6, 1e-4);
    close(
        "static pinion torque",
        p.tangential_force_n * p.mesh_radius_m[0],
        9505.0,
        1e-9,
    );
}

#[test]
fn seed_highest_natural_frequency_is_1_084() {
    let s = seed();
    let sys = gearchaos::model::GearSystem::new(&s.case.groups, 0.5);
    let modes = sys.modes();
    let top = *modes.damped_frequencies.last().unwrap();
    assert!(
        (top - 1.084).abs() < 2e-3,
        "highest damped natural frequency {top}"
    );
    // MODEL.md: bearing modes decay at about 0.005 per unit tau.
    assert!(
        (0.003..0.008).contains(&modes.slowest_decay_rate),
        "slowest decay {}",
        modes.slowest_decay_rate
    );
}

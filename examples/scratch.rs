use gearchaos::model::GearSystem;
use gearchaos::ode::OdeSystem;
use gearchaos::shooting::{shoot, ShootingSettings, StrobeMap};
use gearchaos::study::Study;
use std::f64::consts::PI;
use std::path::Path;

fn main() {
    let s = Study::load(Path::new("studies/seed.toml"), &[]).unwrap();
    let base = s.case.groups.clone();
    let omega = 0.5;
    let t = 2.0 * PI / omega;
    for (name, scale_e, scale_f) in [("e_a", true, false), ("f_m", false, true)] {
        let mut x = None;
        for k in 0..40 {
            let mut g = base.clone();
            if scale_e {
                g.e_a *= 1.0 + 0.1 * k as f64;
            }
            if scale_f {
                g.f_m *= 1.0 - 0.025 * k as f64;
            }
            let sys = GearSystem::new(&g, omega);
            let mut map = StrobeMap::new(&sys, 0.0, t, 1024).unwrap();
            let start = x.unwrap_or_else(|| map.map(&sys.static_equilibrium(), 40).unwrap());
            match shoot(&mut map, &start, 1, &ShootingSettings::default()) {
                Ok(o) => {
                    // min Delta over one period sampled finely
                    let mut it: gearchaos::integrate::Rk4Events<GearSystem, 10> =
                        gearchaos::integrate::Rk4Events::new(&sys, 0.0, o.points[0], t, 1024)
                            .unwrap();
                    let mut md = f64::INFINITY;
                    for _ in 0..1100 {
                        if it.step::<false>() == gearchaos::integrate::StepOutcome::SectionReached {
                            break;
                        }
                        let f = sys.forcing(it.time());
                        md = md.min(sys.deflection(&f, it.state()));
                    }
                    println!("{name} k {k}: min Delta - 1 = {:.4}", md - 1.0);
                    x = Some(o.points[0]);
                }
                Err(e) => {
                    println!("{name} k {k}: {e}");
                    break;
                }
            }
        }
    }
}

use gearchaos::grid::linspace;
use gearchaos::study::{Knob, Study};
use gearchaos::sweep::{GearSweep, Parametric};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

fn main() {
    let s = Study::load(Path::new("studies/seed.toml"), &[]).unwrap();
    let vals = linspace(0.0273, 1.637, 400);
    let g = GearSweep::new(&s.case, Knob::Omega);
    for (dir, vs) in [
        ("up", vals.clone()),
        ("down", vals.iter().rev().copied().collect::<Vec<_>>()),
    ] {
        let mut x0 = None;
        let mut by: BTreeMap<String, (usize, f64, u64)> = BTreeMap::new();
        for v in vs {
            let t = Instant::now();
            let r = g.analyse(v, x0.as_ref());
            let dt = t.elapsed().as_secs_f64();
            let (c, st) = match &r {
                Ok(p) => (p.class.to_string(), p.steps),
                Err(_) => ("failed".into(), 0),
            };
            let e = by.entry(c).or_default();
            e.0 += 1;
            e.1 += dt;
            e.2 += st;
            x0 = r.ok().map(|p| GearSweep::final_state(&p));
        }
        for (c, (n, t, st)) in by {
            println!(
                "{dir} {c:15} {n:4} pts {:7.3} s  {:.1} ms/pt  {:.2e} steps/pt",
                t,
                1e3 * t / n as f64,
                st as f64 / n as f64
            );
        }
    }
}

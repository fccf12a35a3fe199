//! Prints motion class, LLE, dynamic factor, contact statistics and the
//! integration rate of the seed pair at the Omega values given on the command
//! line: `cargo run --release --example speed_table -- 0.5 0.9 1.6`.
use gearchaos::analysis::analyse_point;
use gearchaos::study::Study;
use std::path::Path;
fn main() {
    let s = Study::load(Path::new("studies/seed.toml"), &[]).unwrap();
    for w in std::env::args().skip(1).map(|a| a.parse::<f64>().unwrap()) {
        let t = std::time::Instant::now();
        let r = analyse_point(&s.case.groups, w, None, &s.case.solver, &s.case.classify).unwrap();
        let el = t.elapsed().as_secs_f64();
        let l = r.lle.as_ref().unwrap();
        println!("omega {w} class {} lle {:.5} conv {:.2e} df {:.3} cl {:.3} bs {:.3} steps {} sw {} plan {:?} time {:.3}s rate {:.2}M/s bb {:.3}",
            r.class, l.per_time, l.convergence, r.load.dynamic_factor, r.load.contact_loss_fraction, r.load.backside_contact_fraction, r.steps, r.switches, r.plan, el, r.steps as f64/el/1e6, r.broadband_fraction);
    }
}

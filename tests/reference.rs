//! The dynamics core on reference systems with known answers, through the
//! same generic trait the gear model implements.
use crate::common;

use common::{Duffing, Lorenz, Oscillator};
use gearchaos::ode::State;
use gearchaos::trajectory::{run, RunConfig};
use nalgebra::SVector;
use std::f64::consts::PI;

fn cfg(segment: f64, steps: usize, transient: usize, record: usize, lyapunov: bool) -> RunConfig {
    RunConfig {
        t0: 0.0,
        segment,
        steps_per_segment: steps,
        transient_segments: transient,
        record_segments: record,
        samples_per_segment: 0,
        lyapunov,
    }
}

#[test]
fn lorenz_largest_lyapunov_exponent_is_0_9056() {
    let sys = Lorenz {
        sigma: 10.0,
        rho: 28.0,
        beta: 8.0 / 3.0,
    };
    let x0 = SVector::from([1.0, 1.0, 20.0]);
    // Segments of 1 time unit, h = 0.005, 100 transient + 4000 averaged.
    let out = run(&sys, x0, &cfg(1.0, 200, 100, 4000, true), |_| {}).unwrap();
    let lle = out.lle.unwrap();
    assert!(
        (lle.per_time - 0.9056).abs() < 0.02,
        "Lorenz LLE {} (published 0.9056)",
        lle.per_time
    );
}

#[test]
fn linear_oscillator_matches_the_analytic_steady_state() {
    let (zeta, w, a, big_w) = (0.05, 1.3, 0.7, 0.9);
    let sys = Oscillator { zeta, w, a, big_w };
    let t = 2.0 * PI / big_w;
    let out = run(
        &sys,
        State::<2>::zeros(),
        &cfg(t, 1024, 400, 400, true),
        |_| {},
    )
    .unwrap();
    // Steady state x = A cos(W t - phi): at t = k T the phase is 0.
    let den = ((w * w - big_w * big_w).powi(2) + (2.0 * zeta * w * big_w).powi(2)).sqrt();
    let amp = a / den;
    let phi = (2.0 * zeta * w * big_w).atan2(w * w - big_w * big_w);
    let p = out.poincare.last().unwrap();
    assert!(
        (p[0] - amp * phi.cos()).abs() < 1e-9,
        "x {} vs {}",
        p[0],
        amp * phi.cos()
    );
    assert!(
        (p[1] - amp * big_w * phi.sin()).abs() < 1e-9,
        "x' {} vs {}",
        p[1],
        amp * big_w * phi.sin()
    );
    // The LLE of a linear system is its largest real eigenvalue part.
    let lle = out.lle.unwrap().per_time;
    assert!(
        (lle + zeta * w).abs() < 0.01 * zeta * w,
        "LLE {lle} vs {}",
        -zeta * w
    );
}

#[test]
fn rk4_is_fourth_order_on_a_smooth_system() {
    let sys = Oscillator {
        zeta: 0.1,
        w: 1.0,
        a: 1.0,
        big_w: 1.7,
    };
    let t = 2.0 * PI / 1.7;
    let x0 = SVector::from([0.3, -0.2]);
    let at = |m: usize| {
        run(&sys, x0, &cfg(t, m, 0, 10, false), |_| {})
            .unwrap()
            .poincare[9]
    };
    let reference = at(8192);
    let e: Vec<f64> = [32, 64, 128]
        .iter()
        .map(|&m| (at(m) - reference).amax())
        .collect();
    for w in e.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (3.7..4.3).contains(&order),
            "observed order {order} from errors {e:?}"
        );
    }
}

#[test]
fn duffing_has_coexisting_attractors_near_its_fold() {
    // Hardening Duffing in its hysteresis band: a small and a large orbit.
    let sys = Duffing {
        c: 0.1,
        k3: 0.3,
        a: 0.3,
        big_w: 1.3,
    };
    let t = 2.0 * PI / 1.3;
    let amp = |x0: State<2>| {
        let out = run(&sys, x0, &cfg(t, 256, 400, 8, true), |_| {}).unwrap();
        let lle = out.lle.unwrap().per_time;
        assert!(lle < 0.0, "stable periodic orbit expected, LLE {lle}");
        out.poincare.iter().map(|p| p.norm()).fold(0.0, f64::max)
    };
    let small = amp(SVector::from([0.0, 0.0]));
    let large = amp(SVector::from([2.0, 0.0]));
    assert!(large > 2.0 * small, "branches small {small}, large {large}");
}

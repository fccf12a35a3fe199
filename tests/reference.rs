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

/// The Lyapunov spectrum by QR re-orthonormalisation (the map of 1 time
/// unit): Lorenz's published (0.9056, 0, -14.5723) (Wolf et al. 1985;
/// Sprott 2003: 0.9056, 0, -14.5723), and their sum the constant
/// divergence -(sigma + 1 + beta) (a conservation law: ln det of the
/// tangent map is the integral of the trace).
#[test]
fn lorenz_lyapunov_spectrum_is_published_and_sums_to_the_divergence() {
    use gearchaos::shooting::StrobeMap;
    let sys = Lorenz {
        sigma: 10.0,
        rho: 28.0,
        beta: 8.0 / 3.0,
    };
    let div = -(10.0 + 1.0 + 8.0 / 3.0);
    let spectrum = |steps: usize| {
        let mut map = StrobeMap::new(&sys, 0.0, 1.0, steps).unwrap();
        let x = map.map(&SVector::from([1.0, 1.0, 20.0]), 100).unwrap();
        map.spectrum(&x, 4000).unwrap()
    };
    let s = spectrum(200);
    let l = &s.exponents;
    assert!((l[0] - 0.9056).abs() < 0.03, "{l:?}");
    assert!(l[1].abs() < 0.01, "{l:?}");
    assert!((l[2] + 14.5723).abs() < 0.05, "{l:?}");
    // The sum is ln det of the RK4 tangent maps: the divergence to RK4's
    // accuracy, falling with the step as h^4 (h 0.005 and 0.0025).
    let miss = |s: &gearchaos::lyapunov::Spectrum| (s.exponents.iter().sum::<f64>() - div).abs();
    let (coarse, fine) = (miss(&s), miss(&spectrum(400)));
    assert!(
        coarse < 2e-5 && fine * 10.0 < coarse,
        "sum off the divergence by {coarse}, then {fine}"
    );
    // Kaplan-Yorke dimension 2 + l1 / |l3| = 2.062 (published 2.06).
    assert!((s.kaplan_yorke - 2.062).abs() < 0.003, "{}", s.kaplan_yorke);
}

/// A 2-torus: the weakly forced van der Pol oscillator far from any
/// locking (forcing at the golden ratio of its frequency). Its flow has
/// the exponents (0, 0, -mu) (time, the torus's angle, the cycle's
/// contraction); its stroboscopic map (0, -mu) per unit time. The sum is
/// the trajectory's mean divergence `mu <1 - x^2>`, computed here from the
/// samples of a separate run (a second method).
#[test]
fn a_two_torus_has_one_zero_exponent_of_the_map() {
    use common::VanDerPol;
    use gearchaos::shooting::StrobeMap;
    let sys = VanDerPol {
        mu: 0.2,
        a: 0.05,
        big_w: 1.618_033_988_749_895,
    };
    let t = 2.0 * PI / sys.big_w;
    let mut map = StrobeMap::new(&sys, 0.0, t, 256).unwrap();
    let x = map.map(&SVector::from([2.0, 0.0]), 500).unwrap();
    let periods = 3000;
    let s = map.spectrum(&x, periods).unwrap();
    let l = &s.exponents;
    assert!(l[0].abs() < 2e-3, "{l:?}");
    assert!((l[1] + 0.2).abs() < 0.02, "{l:?}");
    assert!((s.kaplan_yorke - 1.0).abs() < 0.02, "{}", s.kaplan_yorke);
    let out = run(
        &sys,
        x,
        &RunConfig {
            t0: 0.0,
            segment: t,
            steps_per_segment: 256,
            transient_segments: 0,
            record_segments: periods,
            samples_per_segment: 64,
            lyapunov: false,
        },
        |_| {},
    )
    .unwrap();
    let mean: f64 = out
        .samples
        .iter()
        .map(|(_, x)| 0.2 * (1.0 - x[0] * x[0]))
        .sum::<f64>()
        / out.samples.len() as f64;
    let sum: f64 = l.iter().sum();
    assert!(
        (sum - mean).abs() < 2e-3,
        "sum {sum} vs mean divergence {mean}"
    );
}

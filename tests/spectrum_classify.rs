//! Spectrum against a naive DFT and known lines; classification on synthetic
//! Poincaré sequences.
use gearchaos::classify::{classify, closed_curve, poincare_period, ClassifySettings, MotionClass};
use gearchaos::ode::State;
use gearchaos::spectrum::power_spectrum;
use nalgebra::SVector;
use std::f64::consts::PI;

#[test]
fn spectrum_matches_a_naive_dft_and_finds_the_lines() {
    // 64 samples per period, 50 periods; lines at orders 1 and 0.5.
    let n = 64 * 50;
    let dt = 1.0 / 64.0;
    let sig: Vec<f64> = (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            3.0 + 0.8 * (2.0 * PI * t).sin() + 0.2 * (PI * t + 0.3).cos()
        })
        .collect();
    let s = power_spectrum(&sig, dt, 1.0);
    // Naive DFT of the same windowed, de-meaned signal at a few bins.
    let mean = sig.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|k| (PI * k as f64 / n as f64).sin().powi(2))
        .collect();
    let wsum: f64 = w.iter().sum();
    for bin in [3usize, 25, 50, 77] {
        let (mut re, mut im) = (0.0, 0.0);
        for k in 0..n {
            let a = -2.0 * PI * (bin * k) as f64 / n as f64;
            let v = (sig[k] - mean) * w[k];
            re += v * a.cos();
            im += v * a.sin();
        }
        let p = 2.0 * (re * re + im * im) / (wsum * wsum);
        assert!(
            (s.power[bin] - p).abs() <= 1e-12 * p.max(1e-12),
            "bin {bin}: {} vs {p}",
            s.power[bin]
        );
    }
    let peaks = s.peaks(2, 1e-6);
    assert!((peaks[0].frequency - 1.0).abs() < 1e-12 && (peaks[1].frequency - 0.5).abs() < 1e-12);
    assert!(
        (peaks[0].amplitude - 0.8).abs() < 0.05,
        "amplitude {}",
        peaks[0].amplitude
    );
    assert!(s.broadband_fraction(4) < 1e-6);
}

fn seq(f: impl Fn(usize) -> f64, n: usize) -> Vec<State<2>> {
    (0..n)
        .map(|k| SVector::from([f(k), 0.5 * f(k + 1)]))
        .collect()
}

#[test]
fn period_detection_on_synthetic_sequences() {
    let tol = 1e-6;
    let p3 = seq(|k| [0.1, 0.7, -0.4][k % 3], 60);
    assert_eq!(poincare_period(&p3, 32, tol), Some(3));
    let p1 = seq(|k| 1.0 + 1e-9 * k as f64, 60);
    assert_eq!(poincare_period(&p1, 32, tol), Some(1));
    let qp = seq(
        |k| (k as f64 * 2.0 * PI * (5f64.sqrt() - 1.0) / 2.0).sin(),
        200,
    );
    assert_eq!(poincare_period(&qp, 32, tol), None);
    let s = ClassifySettings::default();
    assert_eq!(classify(&p3, -0.01, 1e-4, &s), MotionClass::Periodic(3));
    assert_eq!(classify(&qp, 1e-5, 1e-4, &s), MotionClass::QuasiPeriodic);
    // A clearly positive LLE needs a second indicator; the 0-1 test counts
    // only on >= 400 section samples (on 200 it calls tori chaotic too
    // often), so 200 stay unresolved and 400 decide.
    assert_eq!(classify(&qp, 0.05, 1e-3, &s), MotionClass::Unresolved);
    let chaotic_points: Vec<_> = {
        let logistic: Vec<f64> = (0..=400)
            .scan(0.3f64, |x, _| {
                *x = 4.0 * *x * (1.0 - *x);
                Some(*x)
            })
            .collect();
        seq(|k| logistic[k], 400)
    };
    assert_eq!(
        classify(&chaotic_points, 0.05, 1e-3, &s),
        MotionClass::Chaotic
    );
    // Positive but not settled (2x convergence) is not called chaotic, and a
    // positive LLE above the tolerance is never quasi-periodic.
    assert_eq!(classify(&qp, 0.002, 1e-3, &s), MotionClass::Unresolved);
    // The closed-curve test: the points of an irrational rotation keep their
    // cyclic order (rotation number (sqrt 5 - 1) / 2 mod 1); scrambled ones do not.
    let c = closed_curve(&qp).unwrap();
    assert!(c.order_fraction > 0.95, "{c:?}");
    let rho = (5f64.sqrt() - 1.0) / 2.0;
    assert!(
        (c.rotation_number - rho).abs() < 1e-3 || (c.rotation_number - (1.0 - rho)).abs() < 1e-3,
        "{c:?}"
    );
    let logistic: Vec<f64> = (0..=200)
        .scan(0.3f64, |x, _| {
            *x = 4.0 * *x * (1.0 - *x);
            Some(*x)
        })
        .collect();
    let scrambled = seq(|k| logistic[k], 200);
    assert!(closed_curve(&scrambled).unwrap().order_fraction < 0.5);
    assert_eq!(
        classify(&scrambled, 1e-5, 1e-4, &s),
        MotionClass::Unresolved
    );
    assert_eq!(classify(&qp, -0.01, 1e-4, &s), MotionClass::Unresolved);
    assert_eq!(MotionClass::Periodic(4).to_string(), "period-4");
}

/// Issue 22: the closed-curve test is not fooled by angle ties (a perfect
/// circle at the rational rotation number 0.3 revisits 10 angles exactly).
#[test]
fn closed_curve_test_is_robust_to_angle_ties() {
    let pts: Vec<gearchaos::ode::State<2>> = (0..200)
        .map(|k| {
            let a = 2.0 * PI * 0.3 * k as f64;
            gearchaos::ode::State::<2>::new(a.cos(), a.sin())
        })
        .collect();
    let c = closed_curve(&pts).unwrap();
    assert!(c.order_fraction >= 0.99, "{c:?}");
    assert!((c.rotation_number - 0.3).abs() < 1e-9, "{c:?}");
}

/// Issue 22: on >= 400 samples the 0-1 test calls no synthetic torus
/// chaotic (two incommensurate rotations of random amplitude and phase).
#[test]
fn zero_one_test_on_400_samples_calls_no_torus_chaotic() {
    use gearchaos::classify::zero_one;
    let mut chaotic_400 = 0;
    let golden = (5f64.sqrt() - 1.0) / 2.0;
    for j in 0..100 {
        let r1 = (golden * (j + 1) as f64).fract() * 0.45 + 0.02;
        let r2 = (2f64.sqrt() * (j + 3) as f64).fract() * 0.45 + 0.02;
        let a2 = (3f64.sqrt() * (j + 7) as f64).fract();
        let phi = |n: usize| -> Vec<f64> {
            (0..n)
                .map(|k| {
                    (2.0 * PI * r1 * k as f64).cos() + a2 * (2.0 * PI * r2 * k as f64 + 1.0).sin()
                })
                .collect()
        };
        assert!(zero_one(&phi(200)).is_none(), "200 samples are too few");
        let k = zero_one(&phi(400)).unwrap();
        if k >= 0.5 {
            chaotic_400 += 1;
        }
    }
    assert_eq!(
        chaotic_400, 0,
        "{chaotic_400} of 100 tori called chaotic at 400 samples"
    );
}

//! The single-degree-of-freedom spur pair (Kahraman & Singh 1990) through
//! the point analysis of the generic core (`analyse_system` over the
//! `MeshSystem` trait), against independent truth:
//! * the no-impact branch against the analytic linear response (section
//!   state, Floquet multipliers `exp(lambda T)`, dynamic factor);
//! * impacting period-1 orbits against an exact piecewise-linear solution
//!   written here (constant stiffness: matrix exponentials between the
//!   switches, switch times by bisection on the exact flow, Newton on the
//!   stroboscopic map with the exact monodromy): section state within
//!   1e-8, every Floquet multiplier within 1e-6;
//! * time-varying stiffness: the principal Mathieu tongue at Omega ~ 2
//!   (no backlash reached) against a monodromy by fourth-order Magnus
//!   steps, multipliers within 1e-6 and the tongue's edge within 1e-6 in
//!   Omega.

use gearchaos::analysis::{analyse_system, PointResult, SolverSettings};
use gearchaos::classify::{ClassifySettings, MotionClass};
use gearchaos::model::spur_sdof::{SpurParams, SpurSystem};
use gearchaos::model::MeshSystem;
use nalgebra::{Matrix2, SMatrix, Vector2};
use std::f64::consts::PI;

fn params(zeta: f64, f_m: f64, f_e: f64, kappa: &[f64]) -> SpurParams {
    SpurParams {
        zeta,
        f_m,
        f_e,
        kappa: kappa.to_vec(),
        kappa_phase: vec![0.0; kappa.len()],
    }
}

/// The point analysis at `omega` with at least `steps` RK4 steps per
/// mesh period (the default grid has 256).
fn point(p: &SpurParams, omega: f64, steps: usize) -> PointResult<2> {
    let sys = SpurSystem::new(p, omega);
    let solver = SolverSettings {
        min_steps_per_period: steps,
        ..SolverSettings::default()
    };
    analyse_system(
        &sys,
        sys.static_equilibrium(),
        None,
        &solver,
        &ClassifySettings::default(),
        false,
    )
    .unwrap()
}

/// The multipliers of a result's orbit, sorted by (re, im).
fn multipliers(r: &PointResult<2>) -> Vec<(f64, f64)> {
    let mut m: Vec<(f64, f64)> = r
        .orbit
        .as_ref()
        .expect("a periodic orbit")
        .floquet
        .multipliers
        .iter()
        .map(|m| (m[0], m[1]))
        .collect();
    m.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    m
}

fn sorted_eigenvalues(m: &Matrix2<f64>) -> Vec<(f64, f64)> {
    let mut e: Vec<(f64, f64)> = m
        .complex_eigenvalues()
        .iter()
        .map(|c| (c.re, c.im))
        .collect();
    e.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    e
}

fn close(a: &[(f64, f64)], b: &[(f64, f64)], tol: f64) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x.0 - y.0).hypot(x.1 - y.1) <= tol)
}

#[test]
fn the_no_impact_branch_is_the_analytic_linear_response() {
    // |F_e Omega^2 H| <= F_e / (2 zeta) = 0.2 < F_m = 0.5: contact holds.
    let (zeta, f_m, f_e) = (0.05, 0.5, 0.02);
    let p = params(zeta, f_m, f_e, &[]);
    for omega in [0.5, 0.9, 1.0, 1.3, 2.5] {
        let r = point(&p, omega, 512);
        assert_eq!(r.class, MotionClass::Periodic(1), "Omega {omega}");
        assert_eq!(r.load.impact_regime.to_string(), "no-impact");
        // x = 1 + F_m + Re(F_e Omega^2 H e^{i Omega tau}), H = 1 / (1 - Omega^2 + 2 i zeta Omega).
        let (re, im) = (1.0 - omega * omega, 2.0 * zeta * omega);
        let d = re * re + im * im;
        let (h_re, h_im) = (re / d, -im / d);
        let a = f_e * omega * omega;
        let x0 = 1.0 + f_m + a * h_re;
        let v0 = -omega * a * h_im;
        let s = r.poincare[0];
        assert!(
            (s[0] - x0).abs() <= 1e-8 && (s[1] - v0).abs() <= 1e-8,
            "Omega {omega}: section ({}, {}) vs ({x0}, {v0})",
            s[0],
            s[1]
        );
        // Multipliers exp(lambda T), lambda = -zeta +- i sqrt(1 - zeta^2).
        let t = 2.0 * PI / omega;
        let wd = (1.0 - zeta * zeta).sqrt();
        let rho = (-zeta * t).exp();
        let mut exact = vec![
            (rho * (wd * t).cos(), rho * (wd * t).sin()),
            (rho * (wd * t).cos(), -rho * (wd * t).sin()),
        ];
        exact.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let m = multipliers(&r);
        assert!(close(&m, &exact, 1e-6), "Omega {omega}: {m:?} vs {exact:?}");
        // Dynamic factor (F_m + |A|) / F_m, the peak sampled at step ends.
        let df = (f_m + a / d.sqrt()) / f_m;
        assert!(
            (r.load.dynamic_factor - df).abs() <= 2e-3 * df,
            "Omega {omega}: dynamic factor {} vs {df}",
            r.load.dynamic_factor
        );
    }
}

/// The exact piecewise-linear spur pair at constant stiffness: between
/// switches the augmented state `z = [x, v, cos, sin, 1]` follows `z' = M z`.
struct Exact {
    zeta: f64,
    f_m: f64,
    a: f64,
    omega: f64,
}

impl Exact {
    /// Contact stiffness and offset of a region (drive, gap, back).
    fn region(x: f64) -> (f64, f64) {
        if x > 1.0 {
            (1.0, 1.0)
        } else if x <= -1.0 {
            (1.0, -1.0)
        } else {
            (0.0, 0.0)
        }
    }

    fn flow(&self, x: f64, h: f64) -> SMatrix<f64, 5, 5> {
        let (c, s) = Self::region(x);
        let w = self.omega;
        #[rustfmt::skip]
        let m = SMatrix::<f64, 5, 5>::from_row_slice(&[
            0.0, 1.0, 0.0, 0.0, 0.0,
            -c, -2.0 * self.zeta, self.a, 0.0, self.f_m + c * s,
            0.0, 0.0, 0.0, -w, 0.0,
            0.0, 0.0, w, 0.0, 0.0,
            0.0, 0.0, 0.0, 0.0, 0.0,
        ]);
        (m * h).exp()
    }

    fn tangent(&self, x: f64, h: f64) -> Matrix2<f64> {
        let (c, _) = Self::region(x);
        (Matrix2::new(0.0, 1.0, -c, -2.0 * self.zeta) * h).exp()
    }

    /// The stroboscopic map from tau = 0 over one forcing period and its
    /// exact monodromy (the field is continuous: no saltation).
    fn map(&self, x0: Vector2<f64>) -> (Vector2<f64>, Matrix2<f64>) {
        let t = 2.0 * PI / self.omega;
        let mut z = nalgebra::SVector::<f64, 5>::from([x0[0], x0[1], 1.0, 0.0, 1.0]);
        let mut mono = Matrix2::identity();
        let mut tau = 0.0;
        let sub = t / 4000.0;
        // The region a state is in, nudged past a switch by its velocity.
        let region_of = |z: &nalgebra::SVector<f64, 5>| {
            let x = z[0];
            if (x - 1.0).abs() < 1e-12 || (x + 1.0).abs() < 1e-12 {
                x + 1e-9 * z[1].signum()
            } else {
                x
            }
        };
        while tau < t - 1e-15 {
            let here = region_of(&z);
            let reg = Self::region(here);
            let h = sub.min(t - tau);
            let next = self.flow(here, h) * z;
            if Self::region(next[0]) == reg {
                mono = self.tangent(here, h) * mono;
                z = next;
                tau += h;
                continue;
            }
            // A switch inside: bisect the exact flow for its time.
            let bound = match reg {
                (1.0, 1.0) => 1.0,
                (1.0, _) => -1.0,
                _ if next[0] > 1.0 => 1.0,
                _ => -1.0,
            };
            let (mut lo, mut hi) = (0.0, h);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                let zm = self.flow(here, mid) * z;
                if Self::region(zm[0]) == reg {
                    lo = mid;
                } else {
                    hi = mid;
                }
                if hi - lo <= 1e-17 * t {
                    break;
                }
            }
            let hs = 0.5 * (lo + hi);
            mono = self.tangent(here, hs) * mono;
            z = self.flow(here, hs) * z;
            z[0] = bound;
            tau += hs;
        }
        (Vector2::new(z[0], z[1]), mono)
    }

    /// Newton on `P(x) - x` from `x`.
    fn orbit(&self, mut x: Vector2<f64>) -> (Vector2<f64>, Matrix2<f64>) {
        for _ in 0..50 {
            let (px, m) = self.map(x);
            let f = px - x;
            if f.amax() < 1e-14 {
                return (x, m);
            }
            let dx = (m - Matrix2::identity()).lu().solve(&(-f)).unwrap();
            x += dx;
        }
        panic!("Newton did not converge");
    }
}

#[test]
fn impacting_period_one_orbits_match_the_exact_piecewise_linear_solution() {
    // (zeta, F_m, F_e, Omega): single-sided impacts, then double-sided.
    let cases = [
        (0.05, 0.1, 0.1, 0.8, "single-sided"),
        (0.05, 0.1, 0.2, 2.5, "single-sided"),
        (0.1, 0.05, 1.2, 1.0, "double-sided"),
        (0.05, 0.1, 2.0, 1.4, "double-sided"),
    ];
    for (zeta, f_m, f_e, omega, regime) in cases {
        let p = params(zeta, f_m, f_e, &[]);
        let exact = Exact {
            zeta,
            f_m,
            a: f_e * omega * omega,
            omega,
        };
        // The tool on the default grid and on twice as many steps: RK4's
        // error falls by about 16.
        let mut errors = vec![];
        for steps in [256, 512] {
            let r = point(&p, omega, steps);
            assert_eq!(r.class, MotionClass::Periodic(1), "Omega {omega}");
            assert_eq!(r.load.impact_regime.to_string(), regime, "Omega {omega}");
            let s = r.poincare[0];
            let (x, mono) = exact.orbit(Vector2::new(s[0], s[1]));
            let err = (s[0] - x[0]).abs().max((s[1] - x[1]).abs());
            let m = multipliers(&r);
            let e = sorted_eigenvalues(&mono);
            if steps == 512 {
                assert!(
                    err <= 1e-8,
                    "Omega {omega}: tool ({}, {}) vs exact ({}, {})",
                    s[0],
                    s[1],
                    x[0],
                    x[1]
                );
                assert!(close(&m, &e, 1e-6), "Omega {omega}: {m:?} vs {e:?}");
            }
            errors.push(err);
        }
        assert!(
            errors[0] > 8.0 * errors[1] || errors[0] < 1e-10,
            "Omega {omega}: errors {errors:?} do not fall with the step"
        );
    }
}

/// The monodromy of the damped Mathieu equation `y'' + 2 zeta y' + (1 +
/// kappa cos(Omega tau)) y = 0` over one period by fourth-order Magnus
/// steps (two Gauss points and their commutator): independent of the
/// tool's RK4 tangent integration.
fn magnus_monodromy(zeta: f64, kappa: f64, omega: f64, steps: usize) -> Matrix2<f64> {
    let t = 2.0 * PI / omega;
    let h = t / steps as f64;
    let a = |tau: f64| Matrix2::new(0.0, 1.0, -(1.0 + kappa * (omega * tau).cos()), -2.0 * zeta);
    let c = 3f64.sqrt() / 6.0;
    let mut m = Matrix2::identity();
    for k in 0..steps {
        let t0 = k as f64 * h;
        let (a1, a2) = (a(t0 + (0.5 - c) * h), a(t0 + (0.5 + c) * h));
        let omega4 = (a1 + a2) * (0.5 * h) + (a2 * a1 - a1 * a2) * (3f64.sqrt() / 12.0 * h * h);
        m = omega4.exp() * m;
    }
    m
}

fn max_modulus(m: &Matrix2<f64>) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|c| c.norm())
        .fold(0.0, f64::max)
}

/// The tool's Floquet multipliers of the period-1 orbit in contact
/// (shooting on its stroboscopic map, the monodromy from its tangent
/// integration), on `steps` RK4 steps per period.
fn tool_monodromy(p: &SpurParams, omega: f64, steps: usize) -> Matrix2<f64> {
    use gearchaos::shooting::{shoot, ShootingSettings, StrobeMap};
    let sys = SpurSystem::new(p, omega);
    let mut map = StrobeMap::new(&sys, 0.0, 2.0 * PI / omega, steps).unwrap();
    let settings = ShootingSettings {
        tolerance: 1e-12,
        max_iterations: 30,
    };
    let o = shoot(&mut map, &sys.static_equilibrium(), 1, &settings).unwrap();
    // Contact holds all along the orbit: the variational equation is Mathieu's.
    assert!(o.points[0][0] > 1.5, "{:?}", o.points[0]);
    o.monodromy
}

#[test]
fn the_principal_mathieu_tongue_matches_an_independent_monodromy() {
    let (zeta, kappa, f_m) = (0.01, 0.1, 1.0);
    let p = params(zeta, f_m, 0.0, &[kappa]);
    // Multipliers at points outside and inside the tongue.
    for omega in [1.8, 1.9, 1.97, 2.0, 2.03, 2.2] {
        let tool = tool_monodromy(&p, omega, 512);
        let exact = magnus_monodromy(zeta, kappa, omega, 4000);
        let (a, b) = (sorted_eigenvalues(&tool), sorted_eigenvalues(&exact));
        assert!(close(&a, &b, 1e-6), "Omega {omega}: {a:?} vs {b:?}");
    }
    // Stable outside, unstable at Omega = 2 (the tongue), and the point
    // analysis says so: period-1 in contact outside.
    assert!(max_modulus(&magnus_monodromy(zeta, kappa, 2.0, 4000)) > 1.0);
    for omega in [1.8, 2.2] {
        let r = point(&p, omega, 512);
        assert_eq!(r.class, MotionClass::Periodic(1), "Omega {omega}");
        assert_eq!(r.load.impact_regime.to_string(), "no-impact");
    }
    // The tongue's lower and upper edges (|mu|max = 1) by bisection on
    // each monodromy: within 1e-6 in Omega.
    let edge = |f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64| {
        let below = f(lo) < 1.0;
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if (f(mid) < 1.0) == below {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let tool = |w: f64| max_modulus(&tool_monodromy(&p, w, 512));
    let exact = |w: f64| max_modulus(&magnus_monodromy(zeta, kappa, w, 4000));
    for (lo, hi) in [(1.8, 2.0), (2.0, 2.2)] {
        let (a, b) = (edge(&tool, lo, hi), edge(&exact, lo, hi));
        assert!((a - b).abs() <= 1e-6, "edge {a} vs {b}");
        // A first-order check of the edge's place: (Omega/2)^2 = 1 -+ kappa/2
        // without damping; damping narrows the tongue.
        let undamped = 2.0 * (1.0 + if lo < 2.0 { -1.0 } else { 1.0 } * kappa / 2.0).sqrt();
        assert!(
            (b - 2.0).abs() < (undamped - 2.0).abs(),
            "{b} vs {undamped}"
        );
    }
}

#[test]
fn continuation_locates_the_grazing_of_the_no_impact_branch_within_1e_6_at_default_settings() {
    use gearchaos::continuation::{continue_branch, BifurcationKind, ContinuationSettings};
    use gearchaos::sweep::spur::SpurOmega;
    // F_e = F_m: the grazing `F_e Omega^2 |H| = F_m` is at Omega^2 =
    // 1 / (2 - 4 zeta^2) exactly.
    let (zeta, f_m, f_e): (f64, f64, f64) = (0.05, 0.1, 0.1);
    let graze = (1.0 / (2.0 - 4.0 * zeta * zeta)).sqrt();
    let p = params(zeta, f_m, f_e, &[]);
    // The default grid (256 steps per period) and tolerance: at the grazing
    // the fixed-step map jumps by the one-step contact a step-end test sees
    // or misses (Newton cycles at a residual of 4.5e-8), and location accepts
    // that floor, so the grazing is found at any step setting.
    let solver = SolverSettings::default();
    let classify = ClassifySettings::default();
    let family = SpurOmega {
        params: &p,
        solver: &solver,
        classify: &classify,
    };
    let start = point(&p, 0.5, 256);
    assert_eq!(start.load.impact_regime.to_string(), "no-impact");
    let mut settings = ContinuationSettings::for_range(0.5, 0.9);
    settings.ds = 0.02;
    let branch = continue_branch(&family, &start.poincare[0], 0.5, 1, 1.0, &settings).unwrap();
    let grazings: Vec<f64> = branch
        .bifurcations
        .iter()
        .filter(|b| {
            matches!(
                b.kind,
                BifurcationKind::Grazing {
                    switch: 0,
                    minimum: true
                }
            )
        })
        .map(|b| b.p)
        .collect();
    assert_eq!(
        grazings.len(),
        1,
        "{:?} {:?}",
        branch.bifurcations,
        branch.warnings
    );
    assert!(
        (grazings[0] - graze).abs() <= 1e-6,
        "grazing at {} vs {graze}",
        grazings[0]
    );
    // Without the floor the corrector cannot converge there: the grazing is
    // still in the list, marked unlocated, its bracket holding the truth.
    settings.locate_floor = 0.0;
    let branch = continue_branch(&family, &start.poincare[0], 0.5, 1, 1.0, &settings).unwrap();
    let unlocated: Vec<_> = branch
        .bifurcations
        .iter()
        .filter(|b| matches!(b.kind, BifurcationKind::Grazing { .. }))
        .collect();
    assert_eq!(unlocated.len(), 1, "{:?}", branch.bifurcations);
    let g = unlocated[0];
    assert!(!g.located, "{g:?}");
    assert!(
        (g.p - graze).abs() <= 0.5 * g.bracket && g.bracket < 0.01,
        "{} ± {} vs {graze}",
        g.p,
        0.5 * g.bracket
    );
    assert_eq!(branch.warnings.len(), 1, "{:?}", branch.warnings);
}

#[test]
fn a_frequency_response_both_ways_jumps_at_the_folds_continuation_locates() {
    use gearchaos::continuation::{continue_branch, BifurcationKind, ContinuationSettings};
    use gearchaos::sweep::spur::SpurOmega;
    use gearchaos::sweep::{run_path, Start};
    // The impacts soften the mesh: the resonance bends to lower Omega and
    // two stable branches coexist between the branch's two folds.
    let p = params(0.05, 0.1, 0.1, &[]);
    let (solver, classify) = (SolverSettings::default(), ClassifySettings::default());
    let family = SpurOmega {
        params: &p,
        solver: &solver,
        classify: &classify,
    };
    let start = point(&p, 0.5, 256);
    let mut settings = ContinuationSettings::for_range(0.5, 0.9);
    settings.ds = 0.02;
    let branch = continue_branch(&family, &start.poincare[0], 0.5, 1, 1.0, &settings).unwrap();
    let folds: Vec<f64> = branch
        .bifurcations
        .iter()
        .filter(|b| b.kind == BifurcationKind::Fold)
        .map(|b| b.p)
        .collect();
    assert_eq!(folds.len(), 2, "{:?}", branch.bifurcations);
    let (lower, upper) = (folds[0].min(folds[1]), folds[0].max(folds[1]));
    // A run-up and a run-down over Omega 0.55 .. 1.0, each point
    // continued from the previous one.
    let omegas: Vec<f64> = (0..=45).map(|i| 0.55 + 0.01 * i as f64).collect();
    let run = |values: &[f64]| -> Vec<f64> {
        run_path(&family, values, Start::Continue, &|| {})
            .iter()
            .map(|r| r.as_ref().unwrap().load.dynamic_factor)
            .collect()
    };
    let up = run(&omegas);
    let mut back: Vec<f64> = omegas.iter().rev().copied().collect();
    let mut down = run(&back);
    down.reverse();
    back.reverse();
    // Each jump is the largest change between neighbouring speeds.
    let jump = |v: &[f64]| {
        (0..v.len() - 1)
            .max_by(|&a, &b| (v[a + 1] - v[a]).abs().total_cmp(&(v[b + 1] - v[b]).abs()))
            .unwrap()
    };
    let (ju, jd) = (jump(&up), jump(&down));
    assert!(
        omegas[ju] <= upper && upper <= omegas[ju + 1] && up[ju + 1] > 1.5 * up[ju],
        "run-up jumps between {} and {}, the upper fold is at {upper}",
        omegas[ju],
        omegas[ju + 1]
    );
    assert!(
        omegas[jd] <= lower && lower <= omegas[jd + 1] && down[jd + 1] > 1.5 * down[jd],
        "run-down jumps between {} and {}, the lower fold is at {lower}",
        omegas[jd],
        omegas[jd + 1]
    );
    // Between the folds the two runs are on different branches; outside
    // they are on the same orbit.
    for (k, w) in omegas.iter().enumerate() {
        if *w > lower + 0.01 && *w < upper - 0.01 {
            assert!(down[k] > 1.5 * up[k], "Omega {w}: {} vs {}", down[k], up[k]);
        } else if *w > upper + 0.01 || *w < lower - 0.01 {
            assert!((down[k] - up[k]).abs() <= 1e-6 * up[k], "Omega {w}");
        }
    }
}

/// The helical pair with its bending and axial motion switched off (cc =
/// 1, cs = 0, mu = 0: the bearings decouple and stay at rest) is the spur
/// pair in `X = x + E(tau)`, the excitation `F_e Omega^2 cos(Omega tau)`
/// being `-E''` of a transmission error `E = F_e sin(Omega tau + pi/2)`: two
/// separately written models must give the same motion.
#[test]
fn the_decoupled_helical_pair_is_the_spur_pair() {
    use gearchaos::analysis::{analyse, InitialState};
    use gearchaos::study::{Document, Study};
    let seed = Study::from_document(
        Document::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/seed.toml"))
            .unwrap(),
        &[],
    )
    .unwrap();
    // (zeta, F_m, F_e, stiffness harmonics (kappa_n, phi_n), Omega)
    type Case = (f64, f64, f64, &'static [(f64, f64)], f64);
    let cases: [Case; 4] = [
        (0.05, 0.1, 0.1, &[], 0.8),
        (0.1, 0.05, 1.2, &[], 1.0),
        (0.05, 0.3, 0.1, &[(0.2, 0.5)], 0.7),
        (0.05, 0.1, 0.2, &[(0.1, -1.0), (0.05, 0.3)], 2.5),
    ];
    for (zeta, f_m, f_e, harmonics, omega) in cases {
        let spur = SpurParams {
            zeta,
            f_m,
            f_e,
            kappa: harmonics.iter().map(|h| h.0).collect(),
            kappa_phase: harmonics.iter().map(|h| h.1).collect(),
        };
        let mut g = seed.case.groups.clone();
        g.cc = 1.0;
        g.cs = 0.0;
        g.mu = [0.0, 0.0];
        g.r = [0.9, 0.95, 1.0, 1.05];
        g.zeta_b = [0.1; 4];
        g.zeta_m = zeta;
        g.f_m = f_m;
        g.e_0 = 0.0;
        g.e_a = f_e;
        g.phase = PI / 2.0;
        g.kappa_cos = harmonics.iter().map(|h| h.0 * h.1.cos()).collect();
        g.kappa_sin = harmonics.iter().map(|h| -h.0 * h.1.sin()).collect();
        g.scale = None;
        // The two integrate different coordinates (X with E inside the
        // deflection, x with the force), so their RK4 errors differ: 2.5e-8
        // apart on 256 steps per period at an impact; on 1024 both are
        // within about 1e-10 of the exact orbit.
        let solver = SolverSettings {
            min_steps_per_period: 1024,
            ..SolverSettings::default()
        };
        let cs = ClassifySettings::default();
        let helical = analyse(&g, omega, &InitialState::Equilibrium, &solver, &cs, false).unwrap();
        // The spur pair from the helical pair's start, x = X - E(0).
        let sys = SpurSystem::new(&spur, omega);
        let x0 = sys.static_equilibrium();
        let s = analyse_system(&sys, x0, None, &solver, &cs, false).unwrap();
        assert_eq!(helical.class, s.class, "Omega {omega}");
        assert_eq!(helical.plan.steps_per_period, s.plan.steps_per_period);
        // The peak force over the static one (F_m = 0.05 amplifies the
        // shooting tolerance's 1e-10 twentyfold and more at an impact).
        assert!(
            (helical.load.dynamic_factor - s.load.dynamic_factor).abs()
                <= 1e-7 * s.load.dynamic_factor,
            "Omega {omega}: {} vs {}",
            helical.load.dynamic_factor,
            s.load.dynamic_factor
        );
        if s.class.period().is_some() {
            let (h0, s0) = (helical.poincare[0], s.poincare[0]);
            assert!(
                (h0[0] - f_e - s0[0]).abs() <= 1e-8 && (h0[5] - s0[1]).abs() <= 1e-8,
                "Omega {omega}: ({}, {}) vs ({}, {})",
                h0[0] - f_e,
                h0[5],
                s0[0],
                s0[1]
            );
            // The spur pair's multipliers are among the helical pair's
            // (the others are the resting bearings' modes).
            let hm = &helical.orbit.as_ref().unwrap().floquet.multipliers;
            for m in &s.orbit.as_ref().unwrap().floquet.multipliers {
                let near = hm
                    .iter()
                    .map(|h| (h[0] - m[0]).hypot(h[1] - m[1]))
                    .fold(f64::INFINITY, f64::min);
                assert!(near <= 1e-7, "Omega {omega}: {m:?} not in {hm:?}");
            }
        }
    }
}

/// Through a fast speed ramp the spur pair's excitation is `-E''` of its
/// error with the term of the changing speed (`F_e Omega' sin(theta)`):
/// the same motion as the decoupled helical pair, which carries the error
/// inside its deflection (so needs no second derivative), under the same
/// profile and grid: 3e-9 apart on 1024 steps per period, 1e-11 on 4096
/// (measured; without the term a ramp with F_m = 2, F_e = 0.02 ends
/// 2e-4 apart).
#[test]
fn a_fast_run_up_of_the_spur_pair_is_the_decoupled_helical_pairs() {
    use gearchaos::model::{GearState, GearSystem, Groups, MeshDamping};
    use gearchaos::runup::{run, Profile};
    let (zeta, f_m, f_e, kappa, phi) = (0.05, 0.1, 0.3, 0.1, 0.3);
    let spur = params(zeta, f_m, f_e, &[kappa]);
    let spur = SpurParams {
        kappa_phase: vec![phi],
        ..spur
    };
    let g = Groups {
        cc: 1.0,
        cs: 0.0,
        mu: [0.0; 2],
        r: [0.9, 0.95, 1.0, 1.05],
        zeta_b: [0.1; 4],
        zeta_m: zeta,
        mesh_damping: MeshDamping::Always,
        f_m,
        e_0: 0.0,
        e_a: f_e,
        phase: PI / 2.0,
        kappa_cos: vec![kappa * phi.cos()],
        kappa_sin: vec![-kappa * phi.sin()],
        scale: None,
    };
    // Omega 0.3 -> 1.2 in 200 tau: Omega' / Omega^2 = 0.05 at the start.
    let (w0, w1, t1) = (0.3, 1.2, 200.0);
    assert!((w1 - w0) / t1 / (w0 * w0) > 0.04);
    let profile = Profile::new(vec![(0.0, w0), (t1, w1)]).unwrap();
    let plan = |w: f64| (2.0 * PI / w, 1024);
    let s = SpurSystem::new(&spur, w0);
    let h = GearSystem::new(&g, w0);
    let (x, _) = run(&s, &profile, s.static_equilibrium(), &plan, &mut |_| {}).unwrap();
    let mut x0 = GearState::zeros();
    x0[0] = 1.0 + f_m + f_e;
    let (hx, _) = run(&h, &profile, x0, &plan, &mut |_| {}).unwrap();
    // x = X - E, x' = X' - E' with E = F_e cos(theta) at the end.
    let theta = profile.phase(t1);
    let (e, de) = (f_e * theta.cos(), -f_e * w1 * theta.sin());
    let (dx, dv) = (hx[0] - e - x[0], hx[5] - de - x[1]);
    assert!(
        dx.abs() <= 1e-8 && dv.abs() <= 1e-8,
        "spur ({}, {}) vs helical ({}, {}): {dx:e}, {dv:e}",
        x[0],
        x[1],
        hx[0] - e,
        hx[5] - de
    );
}

//! Two-parameter continuation (design boundaries) of the spur pair
//! against independent truth: the grazing curve against its analytic
//! form, the principal Mathieu tongue's flip curves against a Magnus
//! monodromy, fold curves against one-parameter continuations, the cusp
//! against dense scans.

use gearchaos::continuation::{
    continue_branch, follow_curve, AtSecond, BifurcationKind, ContinuationSettings, Curve,
    CurveSettings, PlaneFamily,
};
use gearchaos::model::spur_sdof::{SpurParams, SpurSystem, SPUR_DIM};
use gearchaos::model::MeshSystem;
use std::f64::consts::PI;

/// Which spur parameter is the second one.
#[derive(Clone, Copy)]
enum Second {
    Zeta,
    Kappa,
}

/// The spur pair in (Omega, q), with a fixed grid of `steps` per period.
struct SpurPlane {
    base: SpurParams,
    second: Second,
    steps: usize,
}

impl SpurPlane {
    fn params(&self, q: f64) -> SpurParams {
        let mut p = self.base.clone();
        match self.second {
            Second::Zeta => p.zeta = q,
            Second::Kappa => p.kappa = vec![q],
        }
        p
    }
}

impl PlaneFamily<SPUR_DIM> for SpurPlane {
    type System = SpurSystem;
    type Error = String;
    fn system(&self, omega: f64, q: f64) -> Result<SpurSystem, String> {
        if omega > 0.0 && q.is_finite() {
            Ok(SpurSystem::new(&self.params(q), omega))
        } else {
            Err(format!("({omega}, {q}) not admissible"))
        }
    }
    fn period(&self, omega: f64, _: f64) -> f64 {
        2.0 * PI / omega
    }
    fn steps(&self, _: f64, _: f64) -> usize {
        self.steps
    }
}

fn params(zeta: f64, f_m: f64, f_e: f64, kappa: &[f64]) -> SpurParams {
    SpurParams {
        zeta,
        f_m,
        f_e,
        kappa: kappa.to_vec(),
        kappa_phase: vec![0.0; kappa.len()],
    }
}

/// The branch of period-1 orbits from the static equilibrium at `from`,
/// followed in Omega at `q`.
fn branch(
    plane: &SpurPlane,
    q: f64,
    from: f64,
    to: f64,
) -> gearchaos::continuation::Branch<SPUR_DIM> {
    let fam = AtSecond { family: plane, q };
    let sys = plane.system(from, q).unwrap();
    let mut s = ContinuationSettings::for_range(from, to);
    s.ds = 0.02;
    continue_branch(&fam, &sys.static_equilibrium(), from, 1, 1.0, &s).unwrap()
}

fn both_ways(
    plane: &SpurPlane,
    start: &gearchaos::continuation::Bifurcation<SPUR_DIM>,
    q0: f64,
    settings: &CurveSettings,
) -> Vec<Curve<SPUR_DIM>> {
    [1.0, -1.0]
        .iter()
        .map(|&d| follow_curve(plane, start, q0, 1, d, settings).unwrap())
        .collect()
}

/// The spur pair's grazing `F_e Omega^2 |H(Omega)| = F_m` with `F_e = F_m`:
/// `Omega^2 = 1 / (2 - 4 zeta^2)` exactly.
fn analytic_grazing(zeta: f64) -> f64 {
    (1.0 / (2.0 - 4.0 * zeta * zeta)).sqrt()
}

fn zeta_plane() -> SpurPlane {
    SpurPlane {
        base: params(0.05, 0.1, 0.1, &[]),
        second: Second::Zeta,
        steps: 256,
    }
}

fn of_kind(
    b: &gearchaos::continuation::Branch<SPUR_DIM>,
    kind: BifurcationKind,
) -> Vec<gearchaos::continuation::Bifurcation<SPUR_DIM>> {
    b.bifurcations
        .iter()
        .filter(|x| x.kind == kind && x.located)
        .cloned()
        .collect()
}

#[test]
fn the_grazing_curve_of_the_no_impact_branch_is_the_analytic_one() {
    let plane = zeta_plane();
    let b = branch(&plane, 0.05, 0.5, 0.9);
    let graze = of_kind(
        &b,
        BifurcationKind::Grazing {
            switch: 0,
            minimum: true,
        },
    );
    assert_eq!(graze.len(), 1, "{:?}", b.bifurcations);
    let settings = CurveSettings::for_box((0.5, 0.9), (0.02, 0.1));
    let curves = both_ways(&plane, &graze[0], 0.05, &settings);
    let mut covered = (f64::INFINITY, f64::NEG_INFINITY);
    for c in &curves {
        assert!(
            matches!(c.end, gearchaos::continuation::CurveEnd::LeftBox { .. }),
            "{}",
            c.end
        );
        for pt in &c.points {
            if (0.02..=0.1).contains(&pt.q) {
                covered = (covered.0.min(pt.q), covered.1.max(pt.q));
                let exact = analytic_grazing(pt.q);
                assert!(
                    (pt.p - exact).abs() <= 1e-6,
                    "zeta {}: Omega {} vs {exact}",
                    pt.q,
                    pt.p
                );
            }
        }
    }
    // The whole damping range is covered.
    assert!(covered.0 < 0.021 && covered.1 > 0.099, "{covered:?}");
}

/// The monodromy of the damped Mathieu equation `y'' + 2 zeta y' + (1 +
/// kappa cos(Omega tau)) y = 0` by fourth-order Magnus steps: independent
/// of the tool's RK4 tangent integration.
fn magnus_monodromy(zeta: f64, kappa: f64, omega: f64, steps: usize) -> nalgebra::Matrix2<f64> {
    use nalgebra::Matrix2;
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

/// `det(M + I)` of the Magnus monodromy: 0 where a multiplier is −1.
fn flip_test(zeta: f64, kappa: f64, omega: f64) -> f64 {
    (magnus_monodromy(zeta, kappa, omega, 3000) + nalgebra::Matrix2::identity()).determinant()
}

fn bisect(f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let below = f(lo) > 0.0;
    assert_ne!(below, f(hi) > 0.0, "no sign change in [{lo}, {hi}]");
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == below {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn the_mathieu_tongue_s_flip_curves_match_a_magnus_monodromy_and_meet_at_its_tip() {
    let zeta = 0.01;
    let plane = SpurPlane {
        base: params(zeta, 1.0, 0.0, &[0.1]),
        second: Second::Kappa,
        steps: 512,
    };
    let b = branch(&plane, 0.1, 1.8, 2.2);
    let flips = of_kind(&b, BifurcationKind::PeriodDoubling);
    assert_eq!(flips.len(), 2, "{:?}", b.bifurcations);
    let (lower, upper) = (&flips[0], &flips[1]);
    assert!(lower.p < 2.0 && upper.p > 2.0, "{} {}", lower.p, upper.p);
    // From the lower edge towards smaller kappa: the curve turns at the
    // tongue's tip and comes back as the upper edge.
    let settings = CurveSettings::for_box((1.8, 2.2), (0.0, 0.3));
    let c = follow_curve(&plane, lower, 0.1, 1, -1.0, &settings).unwrap();
    let tip = c.points.iter().min_by(|a, b| a.q.total_cmp(&b.q)).unwrap();
    // The tip: kappa = 4 zeta and Omega = 2 to first order in zeta.
    assert!(
        (tip.q - 4.0 * zeta).abs() < 0.05 * 4.0 * zeta && (tip.p - 2.0).abs() < 0.01,
        "tip at ({}, {})",
        tip.p,
        tip.q
    );
    // Past the tip the curve passes through the upper edge the
    // one-parameter continuation located at kappa = 0.1.
    let through = c
        .points
        .windows(2)
        .filter(|w| w[0].p > 2.0 && (w[0].q - 0.1) * (w[1].q - 0.1) <= 0.0)
        .map(|w| w[0].p + (w[1].p - w[0].p) * (0.1 - w[0].q) / (w[1].q - w[0].q))
        .next()
        .expect("the curve reaches kappa = 0.1 on the upper edge");
    assert!((through - upper.p).abs() < 1e-4, "{through} vs {}", upper.p);
    // Away from the tip (kappa >= 0.08), every tenth point against the
    // Magnus monodromy's edge at its kappa: within 1e-6 in Omega.
    let away: Vec<_> = c.points.iter().filter(|pt| pt.q >= 0.08).collect();
    let checked: Vec<_> = away.iter().step_by((away.len() / 8).max(1)).collect();
    assert!(checked.len() >= 6, "{} points", checked.len());
    for pt in checked {
        let edge = bisect(&|w| flip_test(zeta, pt.q, w), pt.p - 0.003, pt.p + 0.003);
        assert!(
            (pt.p - edge).abs() <= 1e-6,
            "kappa {}: Omega {} vs {edge}",
            pt.q,
            pt.p
        );
    }
    // As zeta -> 0 the tip goes to kappa = 0 at Omega = 2.
    let small = SpurPlane {
        base: params(zeta / 4.0, 1.0, 0.0, &[0.1]),
        ..plane
    };
    let b = branch(&small, 0.1, 1.8, 2.2);
    let flips = of_kind(&b, BifurcationKind::PeriodDoubling);
    let c = follow_curve(&small, &flips[0], 0.1, 1, -1.0, &settings).unwrap();
    let tip2 = c.points.iter().min_by(|a, b| a.q.total_cmp(&b.q)).unwrap();
    assert!(tip2.q < 0.3 * tip.q && (tip2.p - 2.0).abs() < (tip.p - 2.0).abs().max(1e-4));
}

#[test]
fn fold_curves_meet_one_parameter_continuations_and_end_in_a_cusp() {
    let plane = zeta_plane();
    let b = branch(&plane, 0.05, 0.5, 0.9);
    let folds = of_kind(&b, BifurcationKind::Fold);
    assert_eq!(folds.len(), 2, "{:?}", b.bifurcations);
    let settings = CurveSettings::for_box((0.5, 0.9), (0.02, 0.3));
    // From the lower fold towards more damping: to the cusp and back as
    // the upper fold.
    let lower = folds.iter().min_by(|a, b| a.p.total_cmp(&b.p)).unwrap();
    let c = follow_curve(&plane, lower, 0.05, 1, 1.0, &settings).unwrap();
    let cusps: Vec<_> = c
        .special
        .iter()
        .filter(|s| s.kind == gearchaos::continuation::Codim2Kind::Cusp)
        .collect();
    assert_eq!(cusps.len(), 1, "{:?}", c.special);
    let cusp = cusps[0];
    assert!(cusp.located);
    // Five curve points against one-parameter continuations at their zeta.
    let picks: Vec<_> = [0.03, 0.06, 0.09, 0.12, 0.14]
        .iter()
        .map(|&z| {
            c.points
                .iter()
                .min_by(|a, b| (a.q - z).abs().total_cmp(&(b.q - z).abs()))
                .unwrap()
        })
        .collect();
    for pt in picks {
        let one = branch(&plane, pt.q, 0.5, 0.9);
        let nearest = of_kind(&one, BifurcationKind::Fold)
            .iter()
            .map(|f| f.p)
            .min_by(|a, b| (a - pt.p).abs().total_cmp(&(b - pt.p).abs()))
            .expect("a fold at this zeta");
        assert!(
            (nearest - pt.p).abs() <= 1e-6,
            "zeta {}: curve {} vs one-parameter {nearest}",
            pt.q,
            pt.p
        );
    }
    // Dense scans across the cusp: none just above its damping; below,
    // two folds whose midpoint moves linearly and whose gap closes as
    // (zeta_c - zeta)^(3/2) (the cusp's semicubical parabola): their
    // extrapolation to a zero gap is the located cusp.
    let scan = |zeta: f64| {
        let fam = AtSecond {
            family: &plane,
            q: zeta,
        };
        let sys = plane.system(0.5, zeta).unwrap();
        let mut s = ContinuationSettings::for_range(0.5, 0.9);
        s.ds_max = 0.002;
        let one = continue_branch(&fam, &sys.static_equilibrium(), 0.5, 1, 1.0, &s).unwrap();
        let f: Vec<f64> = of_kind(&one, BifurcationKind::Fold)
            .iter()
            .map(|f| f.p)
            .collect();
        assert_eq!(f.len(), 2, "{f:?} at zeta {zeta}");
        ((f[0] + f[1]) / 2.0, (f[0] - f[1]).abs())
    };
    let (d1, d2) = (2e-3, 5e-4);
    let ((m1, g1), (m2, g2)) = (scan(cusp.q - d1), scan(cusp.q - d2));
    let omega_c = m2 + (m2 - m1) * d2 / (d1 - d2);
    let (h1, h2) = (g1.powf(2.0 / 3.0), g2.powf(2.0 / 3.0));
    let zeta_c = cusp.q - d2 + h2 * (d1 - d2) / (h1 - h2);
    assert!(
        (omega_c - cusp.p).abs() <= 1e-5 && (zeta_c - cusp.q).abs() <= 1e-5,
        "scans give the cusp at ({omega_c}, {zeta_c}), located ({}, {})",
        cusp.p,
        cusp.q
    );
    let fam = AtSecond {
        family: &plane,
        q: cusp.q + d2,
    };
    let sys = plane.system(0.5, cusp.q + d2).unwrap();
    let mut s = ContinuationSettings::for_range(0.5, 0.9);
    s.ds_max = 0.002;
    let above = continue_branch(&fam, &sys.static_equilibrium(), 0.5, 1, 1.0, &s).unwrap();
    assert!(of_kind(&above, BifurcationKind::Fold).is_empty());
}

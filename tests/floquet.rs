//! Periodic orbits and Floquet multipliers against independent truth: the
//! linear regime (exp of the eigenvalues), the damped Mathieu equation's
//! period-doubling boundary (a separately written Gauss–Legendre monodromy),
//! the seed's period-1 and period-2 orbits (finite-difference monodromy of
//! the Poincaré map, and a 20,000-period run), a discontinuous field whose
//! monodromy needs its saltation matrix, and grazing-safe stepping.
use crate::common;

use common::{gauss_legendre_monodromy, pd_function, seed, Dip, Mathieu, Relay};
use gearchaos::analysis::plan;
use gearchaos::integrate::{Rk4Events, StepOutcome};
use gearchaos::model::{Contact, GearState, GearSystem, Groups, MeshForcing};
use gearchaos::ode::{OdeSystem, State};
use gearchaos::shooting::{shoot, Floquet, MultiplierKind, ShootingSettings, StrobeMap};
use gearchaos::trajectory::{run, RunConfig};
use nalgebra::{Complex, DMatrix, SMatrix};
use std::f64::consts::PI;

/// Largest distance from a multiplier of `a` to the nearest of `b`, both ways.
fn set_distance(a: &[[f64; 2]], b: &[Complex<f64>]) -> f64 {
    let d = |x: Complex<f64>, y: Complex<f64>| (x - y).norm();
    let a: Vec<Complex<f64>> = a.iter().map(|m| Complex::new(m[0], m[1])).collect();
    let one = |xs: &[Complex<f64>], ys: &[Complex<f64>]| {
        xs.iter()
            .map(|x| ys.iter().map(|y| d(*x, *y)).fold(f64::INFINITY, f64::min))
            .fold(0.0, f64::max)
    };
    one(&a, b).max(one(b, &a))
}

fn smooth_groups() -> Groups {
    let mut g = seed(&[]).case.groups;
    g.kappa_cos.clear();
    g.kappa_sin.clear();
    g.e_a = 0.0;
    g
}

#[test]
fn linear_regime_multipliers_are_the_exponentials_of_the_eigenvalues() {
    let g = smooth_groups();
    let omega = 0.5;
    let t = 2.0 * PI / omega;
    let sys = GearSystem::new(&g, omega);
    let mut map = StrobeMap::new(&sys, 0.0, t, 2048).unwrap();
    let mut x0 = sys.static_equilibrium();
    // Off the equilibrium but in permanent contact (Delta stays > 1).
    x0[0] += 0.05;
    x0[6] -= 0.02;
    let o = shoot(&mut map, &x0, 1, &ShootingSettings::default()).unwrap();
    assert!(o.residual <= 1e-10);
    assert!((o.points[0] - sys.static_equilibrium()).amax() < 1e-9);
    let f = Floquet::of(&o.monodromy, t);
    let reference: Vec<Complex<f64>> = sys
        .contact_matrix()
        .complex_eigenvalues()
        .iter()
        .map(|l| (l * t).exp())
        .collect();
    let d = set_distance(&f.multipliers, &reference);
    assert!(d < 1e-8, "multipliers differ from exp(lambda T) by {d:e}");
    let sigma = sys.modes().slowest_decay_rate;
    assert!(
        (f.exponent + sigma).abs() < 1e-9,
        "{} vs {}",
        f.exponent,
        -sigma
    );
    assert!(f.is_stable());
}

fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let flo = f(lo);
    assert!(flo * f(hi) < 0.0, "no sign change in [{lo}, {hi}]");
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn mathieu_period_doubling_boundary_matches_an_independent_monodromy() {
    let (zeta, eps) = (0.05, 0.4);
    let library = |delta: f64| {
        let sys = Mathieu { zeta, delta, eps };
        let mut map = StrobeMap::new(&sys, 0.0, 2.0 * PI, 2048).unwrap();
        let (_, m) = map.map_with_jacobian(&State::<2>::zeros(), 1).unwrap();
        m
    };
    let reference = |delta: f64| {
        pd_function(&gauss_legendre_monodromy(
            &Mathieu { zeta, delta, eps },
            600,
        ))
    };
    // The first instability tongue around delta = 1/4: its upper edge.
    let d_lib = bisect(0.3, 0.5, |d| pd_function(&library(d)));
    let d_ref = bisect(0.3, 0.5, reference);
    assert!(
        (d_lib - d_ref).abs() < 1e-6,
        "period-doubling boundary: library {d_lib}, reference {d_ref}"
    );
    // Inside the tongue the orbit x = 0 is unstable through -1; outside stable.
    let inside = Floquet::of(&library(d_lib - 0.01), 2.0 * PI);
    let outside = Floquet::of(&library(d_lib + 0.01), 2.0 * PI);
    assert!(!inside.is_stable() && outside.is_stable());
    assert_eq!(inside.nearest_kind, MultiplierKind::MinusOne);
    assert!(inside.multipliers[0][0] < -1.0);
}

/// Central finite-difference monodromy of `P^n`, from state-only maps.
fn fd_monodromy(
    map: &mut StrobeMap<'_, GearSystem, 10>,
    x: &GearState,
    n: usize,
) -> SMatrix<f64, 10, 10> {
    let mut m = SMatrix::<f64, 10, 10>::zeros();
    for j in 0..10 {
        let h = 1e-6 * (1.0 + x[j].abs());
        let mut a = *x;
        let mut b = *x;
        a[j] += h;
        b[j] -= h;
        let d = (map.map(&a, n).unwrap() - map.map(&b, n).unwrap()) / (2.0 * h);
        m.set_column(j, &d);
    }
    m
}

fn seed_orbit_checks(omega: f64, n: usize) {
    let g = seed(&[]).case.groups;
    let sys = GearSystem::new(&g, omega);
    let s = seed(&[]).case.solver;
    let p = plan(&sys.modes(), omega, &s);
    let t = p.mesh_period;
    let mut map = StrobeMap::new(&sys, 0.0, t, p.steps_per_period).unwrap();
    let settled = map.map(&sys.static_equilibrium(), 40).unwrap();
    let o = shoot(&mut map, &settled, n, &ShootingSettings::default()).unwrap();
    assert_eq!(o.points.len(), n);
    let f = Floquet::of(&o.monodromy, n as f64 * t);
    assert!(f.is_stable(), "Omega {omega}: |mu|max {}", f.max_modulus);
    // Finite-difference monodromy of the Poincaré map.
    let fd = fd_monodromy(&mut map, &o.points[0], n);
    let fd_mu: Vec<Complex<f64>> = DMatrix::from_iterator(10, 10, fd.iter().copied())
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect();
    let d = set_distance(&f.multipliers, &fd_mu);
    assert!(
        d < 1e-6,
        "Omega {omega}: multipliers differ from finite differences by {d:e}"
    );
    // A 20,000-period run from the equilibrium ends on the orbit.
    let cfg = RunConfig {
        t0: 0.0,
        segment: t,
        steps_per_segment: p.steps_per_period,
        transient_segments: 20_000,
        record_segments: 1,
        samples_per_segment: 0,
        lyapunov: false,
    };
    let out = run(&sys, sys.static_equilibrium(), &cfg, |_| {}).unwrap();
    let dist = o
        .points
        .iter()
        .map(|q| (out.final_state - q).amax())
        .fold(f64::INFINITY, f64::min);
    assert!(
        dist < 1e-10,
        "Omega {omega}: long run ends {dist:e} from the orbit"
    );
}

/// The double-sided impacting period-1 orbit at Omega 0.6 reached from the
/// equilibrium with X' kicked by -1.5: its sub-steps end on switches and
/// their last RK4 stages lie just past them, where the other side's contact
/// stiffness would enter the tangent. Every multiplier within 1e-6 of a
/// finite-difference monodromy at 256 and at 1024 steps per period.
#[test]
fn impacting_orbit_monodromy_is_exact_across_switches() {
    impacting_orbit_check(&[]);
}

/// The same orbit with the mesh damping acting only in contact
/// (`mesh.damping = "contact"`): the field jumps by the damping force at
/// every switch and the monodromy needs the saltation matrix; every
/// multiplier within 1e-6 of finite differences of the state-only map.
#[test]
fn contact_only_damping_monodromy_carries_the_saltation_matrix() {
    impacting_orbit_check(&["mesh.damping=contact"]);
}

fn impacting_orbit_check(sets: &[&str]) {
    let g = seed(sets).case.groups;
    let omega = 0.6;
    let sys = GearSystem::new(&g, omega);
    let t = 2.0 * PI / omega;
    let mut start = sys.static_equilibrium();
    start[5] -= 1.5;
    for steps in [256, 1024] {
        let mut map = StrobeMap::new(&sys, 0.0, t, steps).unwrap();
        let settled = map.map(&start, 200).unwrap();
        let o = shoot(&mut map, &settled, 1, &ShootingSettings::default()).unwrap();
        // The orbit hits both flanks: drive-side contact, gap and back side.
        let (mut drive, mut back) = (false, false);
        let mut rk: Rk4Events<GearSystem, 10> =
            Rk4Events::new(&sys, 0.0, o.points[0], t, steps).unwrap();
        let mut switches = 0;
        loop {
            let f = sys.forcing(rk.time());
            match sys.contact(&f, rk.state()) {
                Contact::Drive => drive = true,
                Contact::Back => back = true,
                Contact::Gap => {}
            }
            match rk.step::<false>() {
                StepOutcome::SectionReached => break,
                StepOutcome::Switch(_) => switches += 1,
                StepOutcome::Node => {}
            }
        }
        assert!(
            drive && back && switches >= 4,
            "{steps}: not double-sided ({switches} switches)"
        );
        let f = Floquet::of(&o.monodromy, t);
        let fd = fd_monodromy(&mut map, &o.points[0], 1);
        let fd_mu: Vec<Complex<f64>> = DMatrix::from_iterator(10, 10, fd.iter().copied())
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect();
        let d = set_distance(&f.multipliers, &fd_mu);
        println!("{steps} steps per period: multipliers within {d:.2e} of finite differences");
        assert!(d < 1e-6, "{steps} steps: multipliers differ by {d:e}");
    }
}

#[test]
fn seed_period_one_orbit_agrees_with_finite_differences_and_a_long_run() {
    seed_orbit_checks(0.5, 1);
}

#[test]
fn seed_period_two_orbit_agrees_with_finite_differences_and_a_long_run() {
    seed_orbit_checks(1.0, 2);
}

#[test]
fn a_discontinuous_field_needs_its_saltation_matrix() {
    let make = |saltation| Relay {
        k: 1.0,
        c: 0.5,
        a: 2.0,
        w: 1.0,
        saltation,
    };
    let sys = make(true);
    let t = 2.0 * PI;
    let mut map = StrobeMap::new(&sys, 0.0, t, 1024).unwrap();
    let start = map.map(&State::<1>::new(0.3), 20).unwrap();
    let o = shoot(&mut map, &start, 1, &ShootingSettings::default()).unwrap();
    let mu = o.monodromy[(0, 0)];
    // Finite differences of the state-only map (no tangent, no saltation).
    let x = o.points[0][0];
    let h = 1e-6;
    let fd = (map.map(&State::<1>::new(x + h), 1).unwrap()[0]
        - map.map(&State::<1>::new(x - h), 1).unwrap()[0])
        / (2.0 * h);
    assert!(
        (mu - fd).abs() < 1e-6,
        "saltation monodromy {mu} vs FD {fd}"
    );
    // Analytic: exp(-k T) times f_after / f_before at every crossing of x = 0.
    let mut it: Rk4Events<Relay, 1> = Rk4Events::new(&sys, 0.0, o.points[0], t, 1024).unwrap();
    let mut product = (-sys.k * t).exp();
    let mut crossings = 0;
    loop {
        let before = *it.state();
        match it.step::<false>() {
            StepOutcome::Switch(_) => {
                let f = sys.forcing(it.time());
                let (fb, fa) = (
                    sys.field_at_zero(f, before[0] > 0.0),
                    sys.field_at_zero(f, before[0] <= 0.0),
                );
                assert!(fb * fa > 0.0, "a sliding (non-transversal) crossing");
                product *= fa / fb;
                crossings += 1;
            }
            StepOutcome::SectionReached => break,
            StepOutcome::Node => {}
        }
    }
    assert_eq!(crossings, 2);
    assert!((mu - product).abs() < 1e-6, "{mu} vs analytic {product}");
    // Without its saltation matrix the tangent misses the jumps.
    let plain = make(false);
    let mut pmap = StrobeMap::new(&plain, 0.0, t, 1024).unwrap();
    let (_, m) = pmap.map_with_jacobian(&o.points[0], 1).unwrap();
    assert!((m[(0, 0)] - (-t).exp()).abs() < 1e-9);
    assert!((m[(0, 0)] - mu).abs() > 1e-3);
}

#[test]
fn a_switch_crossed_twice_inside_one_step_is_found() {
    // s = cos(x) - 0.9999 is positive for |x| < 0.0141: 0.028 long, a tenth
    // of a step of 0.3. With the rate of s the integrator finds both roots.
    let count = |rate: bool| {
        let sys = Dip {
            level: 0.9999,
            rate,
        };
        let mut it: Rk4Events<Dip, 1> =
            Rk4Events::new(&sys, 0.0, State::<1>::new(-0.1), 0.3, 1).unwrap();
        let mut switches = vec![];
        while it.state()[0] < 0.5 {
            if let StepOutcome::Switch(_) = it.step::<false>() {
                switches.push(it.state()[0]);
            }
        }
        switches
    };
    let found = count(true);
    assert_eq!(found.len(), 2, "{found:?}");
    let root = 0.9999f64.acos();
    assert!((found[0] + root).abs() < 1e-9 && (found[1] - root).abs() < 1e-9);
    assert!(
        count(false).is_empty(),
        "without the rate the dip is missed"
    );
}

/// The gear system without the rate of its switching functions: the
/// integrator then tests switches at step ends only (what grazing-safe
/// stepping improves on).
struct NoRate(GearSystem);

impl OdeSystem<10> for NoRate {
    type Forcing = MeshForcing;
    fn forcing(&self, t: f64) -> MeshForcing {
        self.0.forcing(t)
    }
    fn forcing_period(&self) -> Option<f64> {
        self.0.forcing_period()
    }
    fn rhs(&self, f: &MeshForcing, x: &GearState) -> GearState {
        self.0.rhs(f, x)
    }
    fn jacobian(&self, f: &MeshForcing, x: &GearState) -> SMatrix<f64, 10, 10> {
        self.0.jacobian(f, x)
    }
    fn num_switches(&self) -> usize {
        self.0.num_switches()
    }
    fn switch(&self, i: usize, f: &MeshForcing, x: &GearState) -> f64 {
        self.0.switch(i, f, x)
    }
}

/// Gap statistics over one period: dips, gap-time fraction, and the first
/// gap's start and end times.
struct Gap {
    dips: usize,
    fraction: f64,
    first: (f64, f64),
}

/// One period of `sys` from `x` at `steps` per period; contact states from
/// the gear model `gear`.
fn gap_of<S: OdeSystem<10, Forcing = MeshForcing>>(
    sys: &S,
    gear: &GearSystem,
    x: &GearState,
    steps: usize,
) -> Gap {
    let t = gear.mesh_period();
    let cfg = RunConfig {
        t0: 0.0,
        segment: t,
        steps_per_segment: steps,
        transient_segments: 0,
        record_segments: 1,
        samples_per_segment: 0,
        lyapunov: false,
    };
    let mut g = Gap {
        dips: 0,
        fraction: 0.0,
        first: (f64::NAN, f64::NAN),
    };
    run(sys, *x, &cfg, |st| {
        let c0 = gear.contact(st.f_start, st.x_start);
        let c1 = gear.contact(st.f_end, st.x_end);
        if c0 == Contact::Gap {
            g.fraction += st.h / t;
            if g.dips == 1 {
                g.first.1 = st.t_start + st.h;
            }
        }
        if c0 != Contact::Gap && c1 == Contact::Gap {
            g.dips += 1;
            if g.dips == 1 {
                g.first.0 = st.t_start + st.h;
            }
        }
    })
    .unwrap();
    g
}

/// The period-1 orbit at `steps` per mesh period shot from `start`, with
/// its contact-loss dips per period and gap-time fraction over one period.
fn orbit_gap(g: &Groups, omega: f64, steps: usize, start: &GearState) -> (GearState, usize, f64) {
    let sys = GearSystem::new(g, omega);
    let mut map = StrobeMap::new(&sys, 0.0, sys.mesh_period(), steps).unwrap();
    let o = shoot(&mut map, start, 1, &ShootingSettings::default()).unwrap();
    let gap = gap_of(&sys, &sys, &o.points[0], steps);
    (o.points[0], gap.dips, gap.fraction)
}

/// Smallest `Delta - 1` over one period from `x` (at every step end).
fn min_margin(g: &Groups, omega: f64, steps: usize, x: &GearState) -> f64 {
    let sys = GearSystem::new(g, omega);
    let cfg = RunConfig {
        t0: 0.0,
        segment: 2.0 * PI / omega,
        steps_per_segment: steps,
        transient_segments: 0,
        record_segments: 1,
        samples_per_segment: 0,
        lyapunov: false,
    };
    let mut m = f64::INFINITY;
    run(&sys, *x, &cfg, |st| {
        m = m.min(sys.deflection(st.f_end, st.x_end) - 1.0)
    })
    .unwrap();
    m
}

#[test]
fn a_contact_dip_shorter_than_a_step_is_seen_at_64_steps_as_at_4096() {
    // The seed pair at Omega = 1.5 with constant mesh stiffness, its
    // permanent-contact orbit driven by a transmission error whose amplitude
    // grows until the tooth contact opens once per mesh period, for about a
    // third of a 64-step step.
    let omega = 1.5;
    let target = 0.3 / 64.0;
    let base = smooth_groups();
    let with = |e_a: f64| {
        let mut g = base.clone();
        g.e_a = e_a;
        g
    };
    let sys = GearSystem::new(&base, omega);
    let eq = sys.static_equilibrium();
    // In permanent contact the response is linear in e_a: two amplitudes
    // give the one that grazes.
    let (e1, e2) = (0.02, 0.04);
    let m1 = min_margin(
        &with(e1),
        omega,
        4096,
        &orbit_gap(&with(e1), omega, 4096, &eq).0,
    );
    let m2 = min_margin(
        &with(e2),
        omega,
        4096,
        &orbit_gap(&with(e2), omega, 4096, &eq).0,
    );
    let graze = e1 + m1 * (e2 - e1) / (m1 - m2);
    let mut lo = 0.999 * graze;
    let mut x_lo = orbit_gap(&with(lo), omega, 4096, &eq).0;
    assert_eq!(orbit_gap(&with(lo), omega, 4096, &x_lo).1, 0);
    let mut hi = f64::NAN;
    let mut x = x_lo;
    for k in 1..=200 {
        let e = graze * (0.999 + 0.0005 * k as f64);
        let (p, _, frac) = orbit_gap(&with(e), omega, 4096, &x);
        if frac > target {
            hi = e;
            break;
        }
        (lo, x_lo, x) = (e, p, p);
    }
    assert!(hi.is_finite(), "the orbit never opened the mesh");
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        let (p, _, frac) = orbit_gap(&with(mid), omega, 4096, &x_lo);
        if frac < target {
            (lo, x_lo) = (mid, p);
        } else {
            hi = mid;
        }
    }
    let mut g = with(0.5 * (lo + hi));
    // Shift the motion in time (through the error's phase: with constant
    // stiffness the whole solution moves with it) so that the dip lies
    // between two nodes of the 64-step grid: no step end falls inside it.
    let (p, _, _) = orbit_gap(&g, omega, 4096, &x_lo);
    let fine = GearSystem::new(&g, omega);
    let gap = gap_of(&fine, &fine, &p, 4096);
    let h = fine.mesh_period() / 64.0;
    let centre = 0.5 * (gap.first.0 + gap.first.1);
    let shift = ((centre / h).floor() + 0.5) * h - centre;
    g.phase -= omega * shift;
    let (p, fine_dips, fine_frac) = orbit_gap(&g, omega, 4096, &p);
    let fine = GearSystem::new(&g, omega);
    let gap = gap_of(&fine, &fine, &p, 4096);
    assert!(
        (gap.first.0 / h).floor() == (gap.first.1 / h).floor(),
        "the dip {:?} still contains a node of the 64-step grid",
        gap.first
    );
    assert_eq!(fine_dips, 1);
    assert!((fine_frac - target).abs() < 0.02 * target, "{fine_frac:e}");
    let (q, coarse_dips, coarse_frac) = orbit_gap(&g, omega, 64, &p);
    assert_eq!(coarse_dips, 1, "the dip is missed at 64 steps per period");
    assert!(
        (coarse_frac - fine_frac).abs() < 0.1 * fine_frac,
        "gap time at 64 steps {coarse_frac:e} vs 4096 {fine_frac:e}"
    );
    // Testing the switch at step ends only, the same 64-step period misses it.
    let blind = gap_of(&NoRate(GearSystem::new(&g, omega)), &fine, &q, 64);
    assert_eq!(
        blind.dips, 0,
        "without the switch rate the dip should be missed"
    );
}

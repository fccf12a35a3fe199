//! The gear model against independent truth: linear eigenvalues, energy
//! conservation, convergence under refinement, a separately written 1-DOF
//! torsional model, and bit-for-bit reproducibility.
use crate::common;

use common::{seed, Torsional};
use gearchaos::analysis::{analyse_point, SolverSettings};
use gearchaos::classify::{ClassifySettings, MotionClass};
use gearchaos::model::{gap, GearState, GearSystem, Groups};
use gearchaos::ode::{OdeSystem, State};
use gearchaos::trajectory::{run, RunConfig};
use nalgebra::SMatrix;
use std::f64::consts::PI;

/// Seed groups with constant stiffness and no transmission error.
fn smooth_groups() -> Groups {
    let mut g = seed(&[]).case.groups;
    g.kappa_cos.clear();
    g.kappa_sin.clear();
    g.e_a = 0.0;
    g
}

fn fixed(transient: usize, record: usize) -> SolverSettings {
    SolverSettings {
        transient_periods_min: transient,
        transient_periods_max: transient,
        record_periods: record,
        ..SolverSettings::default()
    }
}

#[test]
fn permanent_contact_lle_equals_slowest_modal_decay() {
    let g = smooth_groups();
    let omega = 1.0;
    let sys = GearSystem::new(&g, omega);
    let eig = sys.contact_matrix().complex_eigenvalues();
    let slowest = eig.iter().map(|l| -l.re).fold(f64::INFINITY, f64::min);
    let r = analyse_point(
        &g,
        omega,
        None,
        &fixed(8000, 8000),
        &ClassifySettings::default(),
    )
    .unwrap();
    let lle = r.lle.unwrap().per_time;
    assert!(
        r.load.contact_loss_fraction == 0.0,
        "contact loss {}",
        r.load.contact_loss_fraction
    );
    assert_eq!(r.class, MotionClass::Periodic(1));
    assert!(
        ((lle + slowest) / slowest).abs() < 0.01,
        "LLE {lle} vs -(slowest decay) {}",
        -slowest
    );
}

/// H = X'^2/2 + sum (Y'^2 + r^2 Y^2) / (2 mu) + G(Delta) - F_m X, G' = g.
fn energy(g: &Groups, sys: &GearSystem, x: &GearState) -> f64 {
    let f = sys.forcing(0.0);
    let d = sys.deflection(&f, x);
    let pot = 0.5 * gap(d) * gap(d);
    let mut h = 0.5 * x[5] * x[5] + pot - g.f_m * x[0];
    for i in 0..4 {
        let mu = g.mu[i / 2];
        h += (x[6 + i].powi(2) + (g.r[i] * x[1 + i]).powi(2)) / (2.0 * mu);
    }
    h
}

#[test]
fn undamped_motion_through_the_gap_conserves_energy() {
    let mut g = smooth_groups();
    g.zeta_m = 0.0;
    g.zeta_b = [0.0; 4];
    let omega = 1.0;
    let sys = GearSystem::new(&g, omega);
    let mut x0 = sys.static_equilibrium();
    x0[5] = -3.0; // enough to open the mesh and reach the back flank
    let e0 = energy(&g, &sys, &x0);
    let scale = 0.5 * x0[5] * x0[5];
    let cfg = RunConfig {
        t0: 0.0,
        segment: 2.0 * PI / omega,
        steps_per_segment: 2048,
        transient_segments: 0,
        record_segments: 1000,
        samples_per_segment: 0,
        lyapunov: false,
    };
    let (mut gap_time, mut back_time) = (0.0, 0.0);
    let out = run(&sys, x0, &cfg, |st| {
        let d = sys.deflection(st.f_start, st.x_start);
        if d.abs() <= 1.0 {
            gap_time += st.h;
        }
        if d < -1.0 {
            back_time += st.h;
        }
    })
    .unwrap();
    assert!(
        gap_time > 0.0 && back_time > 0.0,
        "the motion must cross the gap"
    );
    assert!(out.switches > 100, "switches {}", out.switches);
    let worst = out
        .poincare
        .iter()
        .map(|x| ((energy(&g, &sys, x) - e0) / scale).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "relative energy drift over 1000 periods: {worst:e}, {} switches",
        out.switches
    );
    assert!(worst < 1e-8, "relative energy drift {worst:e}");
}

fn poincare_at(
    g: &Groups,
    omega: f64,
    steps: usize,
    periods: usize,
    hide_switches: bool,
) -> GearState {
    let sys = GearSystem::new(g, omega);
    let cfg = RunConfig {
        t0: 0.0,
        segment: 2.0 * PI / omega,
        steps_per_segment: steps,
        transient_segments: periods,
        record_segments: 1,
        samples_per_segment: 0,
        lyapunov: false,
    };
    let x0 = sys.static_equilibrium();
    if hide_switches {
        run(&NoSwitches(sys), x0, &cfg, |_| {}).unwrap().poincare[0]
    } else {
        run(&sys, x0, &cfg, |_| {}).unwrap().poincare[0]
    }
}

/// The gear model with its switching functions hidden: steps straddle the kink.
struct NoSwitches(GearSystem);

impl OdeSystem<10> for NoSwitches {
    type Forcing = gearchaos::model::MeshForcing;
    fn forcing(&self, t: f64) -> Self::Forcing {
        self.0.forcing(t)
    }
    fn forcing_period(&self) -> Option<f64> {
        self.0.forcing_period()
    }
    fn rhs(&self, f: &Self::Forcing, x: &State<10>) -> State<10> {
        self.0.rhs(f, x)
    }
    fn jacobian(&self, f: &Self::Forcing, x: &State<10>) -> SMatrix<f64, 10, 10> {
        self.0.jacobian(f, x)
    }
}

#[test]
fn seed_period_one_orbit_converges_at_fourth_order() {
    // Omega = 0.9: period-1 with about 60 % of the time in contact loss.
    let s = seed(&[]);
    let (g, omega) = (&s.case.groups, 0.9);
    let r = analyse_point(g, omega, None, &s.case.solver, &s.case.classify).unwrap();
    assert_eq!(r.class, MotionClass::Periodic(1));
    assert!(r.load.contact_loss_fraction > 0.1);
    // 1000 periods: the slowest mode has decayed by exp(-32).
    let n = 1000;
    let reference = poincare_at(g, omega, 8192, n, false);
    let errs: Vec<f64> = [128, 256, 512, 1024]
        .iter()
        .map(|&m| (poincare_at(g, omega, m, n, false) - reference).amax())
        .collect();
    eprintln!("Poincare errors at 128/256/512/1024 steps vs 8192: {errs:?}");
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(order > 3.5, "observed order {order}, errors {errs:?}");
    }
    assert!(errs[3] < 1e-8, "1024 steps vs 8192: {:e}", errs[3]);
    // Without switch location the same grid is visibly worse (about 2nd order).
    let straddling = (poincare_at(g, omega, 512, n, true) - reference).amax();
    eprintln!("straddling steps at 512: {straddling:e}");
    assert!(
        straddling > 100.0 * errs[2],
        "straddling {straddling:e} vs located {:e}",
        errs[2]
    );
}

/// Largest |X_6dof - X_1dof| over the recorded steady state, and the
/// peak-to-peak X, with the bearings `factor` times stiffer than the seed's.
fn stiff_bearing_gap(factor: f64, omega: f64) -> (f64, f64) {
    let mut g = seed(&[]).case.groups;
    for r in &mut g.r {
        *r *= factor.sqrt();
    }
    let cfg = RunConfig {
        t0: 0.0,
        segment: 2.0 * PI / omega,
        steps_per_segment: 4096,
        transient_segments: 400,
        record_segments: 30,
        samples_per_segment: 64,
        lyapunov: false,
    };
    let full_sys = GearSystem::new(&g, omega);
    let full = run(&full_sys, full_sys.static_equilibrium(), &cfg, |_| {}).unwrap();
    let tor = Torsional {
        g: g.clone(),
        omega,
    };
    let one = run(&tor, tor.equilibrium(), &cfg, |_| {}).unwrap();
    // Steady contact loss: two switches per mesh period.
    assert!(full.switches >= 2 * 430, "switches {}", full.switches);
    let xs = one.samples.iter().map(|(_, x)| x[0]);
    let ptp = xs.clone().fold(f64::NEG_INFINITY, f64::max) - xs.fold(f64::INFINITY, f64::min);
    let worst = full
        .samples
        .iter()
        .zip(&one.samples)
        .map(|((_, a), (_, b))| (a[0] - b[0]).abs())
        .fold(0.0, f64::max);
    (worst, ptp)
}

#[test]
fn stiff_bearings_reduce_to_the_torsional_model() {
    // Omega = 0.6: period-1 with contact loss in every mesh period.
    let (d4, ptp) = stiff_bearing_gap(1e4, 0.6);
    assert!(
        d4 < 2e-3 * ptp,
        "max |X_6dof - X_1dof| = {d4:e}, peak-to-peak {ptp}"
    );
    // The residual is the bearing compliance (k_m / k_b ~ 7e-4 here): ten
    // times stiffer bearings shrink it about ten times.
    let (d5, _) = stiff_bearing_gap(1e5, 0.6);
    assert!(d5 < d4 / 5.0, "1e4: {d4:e}, 1e5: {d5:e}");
}

#[test]
fn same_input_same_output_bit_for_bit() {
    let s = seed(&[]);
    let a = analyse_point(&s.case.groups, 0.75, None, &s.case.solver, &s.case.classify).unwrap();
    let b = analyse_point(&s.case.groups, 0.75, None, &s.case.solver, &s.case.classify).unwrap();
    assert_eq!(a.class, MotionClass::Chaotic);
    assert_eq!(
        a.lle.unwrap().per_time.to_bits(),
        b.lle.unwrap().per_time.to_bits()
    );
    assert!(a.poincare.iter().zip(&b.poincare).all(|(p, q)| p
        .iter()
        .zip(q.iter())
        .all(|(u, v)| u.to_bits() == v.to_bits())));
    assert_eq!(
        a.load.dynamic_factor.to_bits(),
        b.load.dynamic_factor.to_bits()
    );
}

fn assert_send_sync_clone<T: Send + Sync + Clone>() {}

#[test]
fn public_types_are_thread_safe() {
    // Checked at compile time: these cross rayon threads in sweeps.
    assert_send_sync_clone::<gearchaos::study::Study>();
    assert_send_sync_clone::<Groups>();
    assert_send_sync_clone::<GearSystem>();
    assert_send_sync_clone::<gearchaos::analysis::PointResult<10>>();
    assert_send_sync_clone::<SolverSettings>();
}

/// The gap-damping share (largest damping force with the teeth apart over
/// the static tooth force): the seed's always-acting mesh damping reaches
/// 41 % on the impacting orbit at Omega 0.6 (issue 22's review: 41 %), and
/// nothing with `mesh.damping = "contact"`, whose contact force is then
/// the only mesh force in the gap.
#[test]
fn gap_damping_share_is_measured_and_vanishes_with_contact_only_damping() {
    let share = |sets: &[&str]| {
        let mut all = vec!["operating.omega=0.6", "initial.kick_dx=-1.5"];
        all.extend_from_slice(sets);
        let s = seed(&all);
        let c = &s.case;
        let p = gearchaos::analysis::analyse(
            &c.groups,
            c.omega,
            &c.initial,
            &c.solver,
            &c.classify,
            false,
        )
        .unwrap();
        assert!(p.load.contact_loss_fraction > 0.2, "{:?}", p.load);
        p.load.gap_damping_share
    };
    let always = share(&[]);
    assert!((0.40..0.42).contains(&always), "{always}");
    assert_eq!(share(&["mesh.damping=contact"]), 0.0);
}

/// With contact-only damping the mesh force in the gap is zero: the field
/// there is the free flight's, and the field of the step start's sides is
/// what a stage just past a switch takes (`rhs_on`).
#[test]
fn contact_only_damping_leaves_no_mesh_force_in_the_gap() {
    let s = seed(&["mesh.damping=contact"]);
    let sys = GearSystem::new(&s.case.groups, 0.6);
    let f = sys.forcing(0.3);
    let mut x = sys.static_equilibrium();
    // Into the gap (Delta = 0) with a deflection rate.
    let d = sys.deflection(&f, &x);
    x[0] -= d / s.case.groups.cc;
    x[5] = 0.7;
    assert!(sys.deflection(&f, &x).abs() < 1e-12);
    assert_eq!(sys.mesh_force(&f, &x), 0.0);
    let always = seed(&[]);
    let sys_a = GearSystem::new(&always.case.groups, 0.6);
    let p = sys_a.mesh_force(&f, &x);
    let expected = 2.0 * always.case.groups.zeta_m * sys_a.deflection_rate(&f, &x);
    assert!((p - expected).abs() < 1e-15, "{p} vs {expected}");
    // On the contact side's sides (bit 0 set: Delta - 1 > 0) the stage
    // takes the damping even at a gap position.
    let on_contact = sys.rhs_on(&f, &x, 0b11);
    let free = sys.rhs(&f, &x);
    assert!((on_contact[5] - free[5]).abs() > 1e-3);
}

//! Transient runs through a speed profile: a constant profile is the steady
//! simulation bit for bit; passage of a linear oscillator through resonance
//! under a linear frequency sweep against a separately written fine-step
//! integration; the slow-ramp limit of the seed pair against steady
//! analyses; bad profiles refused with clear errors.
use crate::common;

use gearchaos::analysis::{analyse, plan, InitialState};
use gearchaos::model::GearSystem;
use gearchaos::ode::{OdeSystem, State};
use gearchaos::runup::{run, PhaseForced, Profile};
use gearchaos::trajectory::{run as steady_run, RunConfig};
use nalgebra::{SMatrix, SVector};
use std::f64::consts::PI;

#[test]
fn a_constant_profile_is_the_steady_simulation_bit_for_bit() {
    let study = common::seed(&[]);
    let case = &study.case;
    let omega = 0.5;
    let sys = GearSystem::new(&case.groups, omega);
    let p = plan(&sys.modes(), omega, &case.solver);
    let periods = 60;
    let t = p.mesh_period;
    let x0 = sys.static_equilibrium();
    let cfg = RunConfig {
        t0: 0.0,
        segment: t,
        steps_per_segment: p.steps_per_period,
        transient_segments: 0,
        record_segments: periods,
        samples_per_segment: 0,
        lyapunov: false,
    };
    let steady = steady_run(&sys, x0, &cfg, |_| {}).unwrap();
    let profile = Profile::new(vec![(0.0, omega), (periods as f64 * t, omega)]).unwrap();
    let mut sections = vec![];
    let mut last_t = 0.0;
    let (end, steps) = run(
        &sys,
        &profile,
        x0,
        &|_| (t, p.steps_per_period),
        &mut |st| {
            // Section ends: whole periods.
            if (st.t / t - (st.t / t).round()).abs() < 1e-9 && st.t > last_t {
                sections.push(st.x[0]);
            }
            last_t = st.t;
        },
    )
    .unwrap();
    assert_eq!(steps, steady.steps, "same steps");
    assert_eq!(
        end.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        steady
            .final_state
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>(),
        "final state differs"
    );
    let xs: Vec<u64> = steady.poincare.iter().map(|p| p[0].to_bits()).collect();
    let ours: Vec<u64> = sections.iter().map(|v| v.to_bits()).collect();
    assert_eq!(ours.len(), periods);
    assert_eq!(ours, xs, "Poincaré points differ");
}

/// `x'' + 2 zeta x' + x = F cos(theta)`, theta' = w(t).
struct Sdof {
    zeta: f64,
    force: f64,
    w: f64,
}

impl OdeSystem<2> for Sdof {
    type Forcing = f64;
    fn forcing(&self, t: f64) -> f64 {
        self.force * (self.w * t).cos()
    }
    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * PI / self.w)
    }
    fn rhs(&self, f: &f64, x: &State<2>) -> State<2> {
        SVector::from([x[1], f - 2.0 * self.zeta * x[1] - x[0]])
    }
    fn jacobian(&self, _f: &f64, _x: &State<2>) -> SMatrix<f64, 2, 2> {
        SMatrix::<f64, 2, 2>::new(0.0, 1.0, -1.0, -2.0 * self.zeta)
    }
}

impl PhaseForced<2> for Sdof {
    fn forcing_at(&self, theta: f64, _omega: f64) -> f64 {
        self.force * theta.cos()
    }
    fn frequency(&self) -> f64 {
        self.w
    }
}

/// The peak |x| and its time under the sweep w = w0 + r t from rest, by a
/// plain RK4 written here with `steps` steps per unit time.
fn reference_peak(zeta: f64, force: f64, w0: f64, rate: f64, t_end: f64, steps: f64) -> (f64, f64) {
    let f = |t: f64, x: [f64; 2]| {
        let theta = w0 * t + 0.5 * rate * t * t;
        [x[1], force * theta.cos() - 2.0 * zeta * x[1] - x[0]]
    };
    let n = (t_end * steps).ceil() as usize;
    let h = t_end / n as f64;
    let (mut x, mut best) = ([0.0, 0.0], (0.0, 0.0));
    for k in 0..n {
        let t = k as f64 * h;
        let k1 = f(t, x);
        let k2 = f(
            t + 0.5 * h,
            [x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]],
        );
        let k3 = f(
            t + 0.5 * h,
            [x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]],
        );
        let k4 = f(t + h, [x[0] + h * k3[0], x[1] + h * k3[1]]);
        for i in 0..2 {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if x[0].abs() > best.0 {
            best = (x[0].abs(), t + h);
        }
    }
    best
}

#[test]
fn passage_through_resonance_matches_a_fine_step_integration() {
    let (zeta, force) = (0.02, 1.0);
    let (w0, w1, t_end) = (0.6, 1.4, 400.0);
    let rate = (w1 - w0) / t_end;
    let sys = Sdof { zeta, force, w: w0 };
    let profile = Profile::new(vec![(0.0, w0), (t_end, w1)]).unwrap();
    let mut best = (0.0f64, 0.0, 0.0);
    let (_, steps) = run(
        &sys,
        &profile,
        State::<2>::zeros(),
        &|w| (2.0 * PI / w, 200),
        &mut |st| {
            if st.x[0].abs() > best.0 {
                best = (st.x[0].abs(), st.t, st.omega);
            }
        },
    )
    .unwrap();
    // Reference: 20 x finer steps, written separately.
    let h = 2.0 * PI / w1 / 200.0;
    let (peak, t_peak) = reference_peak(zeta, force, w0, rate, t_end, 20.0 / h);
    println!(
        "peak {:.9} at t {:.4} (Omega {:.6}); reference {peak:.9} at {t_peak:.4}; {steps} steps",
        best.0, best.1, best.2
    );
    assert!(
        (best.0 - peak).abs() < 1e-6 * peak,
        "peak {} vs {peak}",
        best.0
    );
    assert!(
        (best.1 - t_peak).abs() <= 1.01 * h,
        "time {} vs {t_peak}",
        best.1
    );
    // The classical picture of a passage (Lewis 1932): the peak stays
    // below the steady resonance amplitude F / (2 zeta) and comes after
    // the resonance frequency on a run-up.
    let steady = force / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
    assert!(best.0 < 0.95 * steady, "{} vs {steady}", best.0);
    assert!(best.2 > 1.0, "peak at Omega {} before resonance", best.2);
}

#[test]
fn slow_ramps_approach_the_steady_response() {
    let study = common::seed(&[]);
    let case = &study.case;
    let per_rpm = case.rpm_per_omega().unwrap();
    // Steady dynamic factors where the pair is period-1 (below 2,600 rpm).
    let speeds = [1200.0, 1800.0, 2400.0];
    let steady: Vec<f64> = speeds
        .iter()
        .map(|&r| {
            let p = analyse(
                &case.groups,
                r / per_rpm,
                &InitialState::Equilibrium,
                &case.solver,
                &case.classify,
                false,
            )
            .unwrap();
            assert!(p.class.period().is_some(), "{r} rpm: {:?}", p.class);
            p.load.dynamic_factor
        })
        .collect();
    let mismatch = |time: f64| {
        let r = gearchaos::sweep::runup::run_gear(case, &[(0.0, 1000.0), (time, 2600.0)]).unwrap();
        speeds
            .iter()
            .zip(&steady)
            .map(|(&s, &df)| {
                let c = r
                    .cycles
                    .iter()
                    .min_by(|a, b| (a.rpm - s).abs().total_cmp(&(b.rpm - s).abs()))
                    .unwrap();
                (c.dynamic_factor - df).abs() / df
            })
            .fold(0.0, f64::max)
    };
    let m: Vec<f64> = [1.0, 4.0, 16.0].iter().map(|&t| mismatch(t)).collect();
    println!("relative mismatch of the dynamic factor at 1, 4, 16 s: {m:?}");
    assert!(m[2] < m[1] && m[1] < m[0], "{m:?}");
    assert!(m[2] < 0.01, "16 s ramp: {:.4}", m[2]);
}

fn runup_cli(args: &[&str]) -> (Option<i32>, String) {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .arg("runup")
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn bad_profiles_are_refused_with_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = out.to_str().unwrap();
    for (args, key) in [
        (
            vec!["--from-rpm", "200", "--to-rpm", "1e7", "--time-s", "1"],
            "runup.to_rpm",
        ),
        (
            vec!["--from-rpm", "-5", "--to-rpm", "1000", "--time-s", "1"],
            "runup.from_rpm",
        ),
        (
            vec!["--from-rpm", "200", "--to-rpm", "1000", "--time-s", "1e-6"],
            "runup.time_s",
        ),
        (
            vec![
                "--from-rpm",
                "200",
                "--to-rpm",
                "1000",
                "--time-s",
                "1",
                "--times-s",
                "0",
            ],
            "runup.times_s",
        ),
        (vec!["--from-rpm", "200", "--to-rpm", "1000"], "runup"),
    ] {
        let mut a = vec!["studies/seed.toml"];
        a.extend(args.iter().copied());
        a.extend(["--out", o]);
        let (code, err) = runup_cli(&a);
        assert_eq!(code, Some(2), "{a:?}: {err}");
        assert!(err.contains(key), "{a:?} should name {key}: {err}");
        assert!(!out.exists(), "nothing written");
    }
    // Decreasing times in a profile.
    let study = dir.path().join("p.toml");
    std::fs::write(
        &study,
        format!(
            "extends = \"{}\"\nname = \"p\"\n[analysis]\nkind = \"runup\"\n[runup]\nprofile = [[0, 200], [2, 3000], [1, 200]]\n",
            std::fs::canonicalize("studies/seed.toml").unwrap().display()
        ),
    )
    .unwrap();
    let (code, err) = runup_cli(&[study.to_str().unwrap(), "--out", o]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("runup.profile") && err.contains("increase"),
        "{err}"
    );
}

#[test]
fn runup_command_writes_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args([
            "runup",
            "studies/seed.toml",
            "--from-rpm",
            "500",
            "--to-rpm",
            "3000",
            "--time-s",
            "0.5",
            "--back",
            "--times-s",
            "0.25",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "runup.csv",
        "runup.json",
        "ramps.csv",
        "runup.svg",
        "campbell.svg",
        "campbell.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("runup.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .take(9)
                .map(|v| v.parse::<f64>().unwrap())
                .collect()
        })
        .collect();
    // Mesh cycles: z1 * the mean speed / 60 * time, up and down.
    let expect = 34.0 * 1750.0 / 60.0 * 1.0;
    assert!(
        (rows.len() as f64 - expect).abs() < 3.0,
        "{} cycles, expected {expect}",
        rows.len()
    );
    // Up to 3000 rpm at 0.5 s, back to 500 rpm at 1 s.
    let top = rows.iter().map(|r| r[1]).fold(0.0, f64::max);
    assert!((top - 3000.0).abs() < 5.0, "{top}");
    let last = rows.last().unwrap();
    assert!((last[0] - 1.0).abs() < 1e-3 && (last[1] - 500.0).abs() < 5.0);
    assert!(rows.iter().all(|r| r[8].is_finite() && r[8] >= 0.0));
}

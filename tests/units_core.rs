//! The unit tests of the library's core and model layers (model, analysis,
//! geometry, grid, classify, basins, rating, calibrate, sweep), moved out of
//! `src/` (issue 40) so that `cargo test --release` compiles the library
//! once: one module per source file, named after it.

/// The unit tests of `src/model/mesh.rs`.
mod model_mesh {
    use gearchaos::model::mesh::*;

    #[test]
    fn the_switches_of_mesh_k_are_2k_and_2k_plus_1() {
        // Mesh 1 in drive contact (both of its switches positive), mesh 0
        // in the gap (only Delta + 1 > 0), mesh 2 on the back side.
        let sides = 0b00_11_10;
        assert!(!in_contact(mesh_sides(sides, 0)));
        assert!(in_contact(mesh_sides(sides, 1)));
        assert!(in_contact(mesh_sides(sides, 2)));
        assert_eq!((mesh_of_switch(2), mesh_of_switch(3)), (1, 1));
        assert_eq!((mesh_switch(0.5, 4), mesh_switch(0.5, 5)), (-0.5, 1.5));
    }

    #[test]
    fn the_contact_state_follows_the_gap_slope_at_the_boundaries() {
        // (deflection, contact, force): at -1 contact without force.
        for (d, contact, force) in [
            (-2.0, true, true),
            (-1.0, true, false),
            (-0.5, false, false),
            (0.0, false, false),
            (1.0, false, false),
            (1.5, true, true),
        ] {
            assert_eq!(Contact::of(d) != Contact::Gap, contact, "{d}");
            assert_eq!(gap_slope(d) > 0.0, contact, "{d}");
            assert_eq!(gap(d).abs() > 0.0, force, "{d}");
        }
    }
}

/// The unit tests of `src/analysis/orbit.rs`.
mod analysis_orbit {
    use gearchaos::analysis::{Approach, Judgement};

    /// Judges a distance sequence chunk by chunk as `attracted` does.
    fn run(d: impl Fn(usize) -> f64, predicted: f64, chunks: usize) -> (Judgement, usize) {
        let mut a = Approach::new(d(0));
        for k in 1..=chunks {
            a.push(d(k));
            let j = a.judge(predicted, d(k) <= 1e-3, 4 * k >= chunks, k == chunks);
            if j != Judgement::Open {
                return (j, k);
            }
        }
        unreachable!("the budget's end decides")
    }

    /// A spiral approach (|mu| 0.994 per period, 8-period chunks, the
    /// distance rising from 0.072 to about 0.13 over the first chunks as
    /// the orbit's eigenvector pair turns): attracted, although the chunk
    /// minimum makes no progress for the first three chunks.
    #[test]
    fn a_spiral_approach_is_attracted() {
        let rate = 8.0 * 0.994_f64.ln();
        let theta = 0.12;
        let d = |k: usize| {
            0.1 * (rate * k as f64).exp() * (1.0 - 0.8 * (theta * k as f64 + 2.0).cos()).max(0.0)
                + 1e-12
        };
        assert!(
            d(1) > d(0) && d(2) > d(0) && d(3) > d(0),
            "the test's premise: rising first"
        );
        let (j, _) = run(d, rate, 160);
        assert_eq!(j, Judgement::Attracted);
    }

    /// A trajectory on another attractor: the distance wanders with no
    /// trend; receding, and stopped soon after a quarter of the budget.
    #[test]
    fn a_trendless_distance_recedes_early() {
        let rate = 8.0 * 0.994_f64.ln();
        let d = |k: usize| 0.3 + 0.1 * (1.7 * k as f64).sin();
        let (j, k) = run(d, rate, 160);
        assert_eq!(j, Judgement::Receding);
        // From a quarter of the budget (40 chunks) on, the first chunk
        // whose whole-record fit does not fall stops it.
        assert!((40..60).contains(&k), "stopped after {k} of 160 chunks");
    }

    /// Decay that stalls on a plateau (a nearby other attractor) is not
    /// attraction: the later half of the record does not fall.
    #[test]
    fn a_decay_onto_a_plateau_is_not_attraction() {
        let rate = 8.0 * 0.99_f64.ln();
        let d = |k: usize| 0.05 + 0.2 * (rate * k as f64).exp();
        let (j, _) = run(d, rate, 100);
        assert_eq!(j, Judgement::Receding);
    }

    /// Decay at a tenth of the predicted rate is not the orbit's attraction.
    #[test]
    fn decay_much_slower_than_predicted_is_not_attraction() {
        let rate = 8.0 * 0.99_f64.ln();
        let d = |k: usize| 0.2 * (0.1 * rate * k as f64).exp();
        let (j, _) = run(d, rate, 100);
        assert_eq!(j, Judgement::Receding);
    }
}

/// The unit tests of `src/analysis/load.rs`.
mod analysis_load {
    use gearchaos::analysis::phasors;

    #[test]
    fn harmonic_phasors_by_powers_match_direct_sin_cos_at_long_run_phases() {
        for x in [0.0, 0.3, -2.0, 1.0e3, 9.1e3, 5.0e4] {
            let p = phasors(x);
            for (n, (c, s)) in p.iter().enumerate() {
                let (sd, cd) = ((n + 1) as f64 * x).sin_cos();
                // The argument (n + 1) x itself is rounded: compare within
                // the error of that rounding.
                let tol = 8.0 * f64::EPSILON * (1.0 + (n + 1) as f64 * x.abs());
                assert!(
                    (c - cd).abs() <= tol && (s - sd).abs() <= tol,
                    "{x} {n}: {c} {cd} {s} {sd}"
                );
            }
        }
    }
}

/// The unit tests of `src/geometry/involute.rs`.
mod geometry_involute {
    use gearchaos::geometry::{inv, inv_inverse};

    #[test]
    fn involute_function_and_its_inverse() {
        for a in [0.1, 0.3, 0.36, 0.5, 0.9] {
            assert!((inv_inverse(inv(a)) - a).abs() < 1e-13, "{a}");
        }
        assert!((inv(20f64.to_radians()) - 0.014904383867336446).abs() < 1e-16);
    }
}

/// The unit tests of `src/geometry/contact.rs`.
mod geometry_contact {
    use gearchaos::geometry::{contact_harmonics, contact_line_length};

    #[test]
    fn contact_length_is_constant_for_a_whole_overlap_ratio() {
        for t in [0.0, 0.13, 0.5, 0.77] {
            assert!((contact_line_length(1.55, 2.0, t) - 1.0).abs() < 1e-12);
        }
        let (a, b) = contact_harmonics(1.55, 2.0, 4);
        assert!(a.iter().chain(&b).all(|c| c.abs() < 1e-15));
    }
}

/// The unit tests of `src/grid.rs`.
mod grid {
    use gearchaos::grid::*;

    #[test]
    fn any_f64_keeps_non_finite_values() {
        #[derive(serde::Serialize, serde::Deserialize)]
        struct V(#[serde(with = "any_f64")] f64);
        for v in [0.25, -1e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let json = serde_json::to_string(&V(v)).unwrap();
            let back: V = serde_json::from_str(&json).unwrap();
            assert_eq!(back.0.to_bits(), v.to_bits(), "{json}");
        }
    }

    #[test]
    fn ends_are_exact_and_interior_uniform() {
        let v = linspace(0.1, 0.7, 4);
        assert_eq!(v[0].to_bits(), 0.1f64.to_bits());
        assert_eq!(v[3].to_bits(), 0.7f64.to_bits());
        assert!((v[1] - 0.3).abs() < 1e-15 && (v[2] - 0.5).abs() < 1e-15);
        let l = logspace(0.01, 10.0, 4);
        assert!((l[1] - 0.1).abs() < 1e-15 && (l[2] - 1.0).abs() < 1e-14);
        assert_eq!(linspace(2.0, 3.0, 1), vec![2.0]);
    }
}

/// The unit tests of `src/classify.rs`.
mod classify {
    use gearchaos::classify::displacement_sums;

    /// The shared-pass sums have the bits of one sum per lag, for lag
    /// counts that are and are not a multiple of the four lanes.
    #[test]
    fn displacement_sums_are_the_one_lag_sums_bit_for_bit() {
        for n_tot in [40usize, 401, 1403] {
            let (mut p, mut q) = (vec![0.0], vec![0.0]);
            for k in 1..=n_tot {
                let x = (k as f64 * 0.7).sin() * (1.0 + (k as f64 * 0.013).cos());
                p.push(p[k - 1] + x * (k as f64 * 1.1).cos());
                q.push(q[k - 1] + x * (k as f64 * 1.1).sin());
            }
            for n_cut in [1, 3, 4, 5, n_tot / 10, n_tot / 10 + 2] {
                let fast = displacement_sums(&p, &q, n_cut);
                let one: Vec<f64> = (1..=n_cut)
                    .map(|n| {
                        (1..=n_tot - n)
                            .map(|j| (p[j + n] - p[j]).powi(2) + (q[j + n] - q[j]).powi(2))
                            .sum::<f64>()
                    })
                    .collect();
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fast), bits(&one), "N {n_tot}, n_cut {n_cut}");
            }
        }
    }
}

/// The unit tests of `src/basins.rs`.
mod basins {
    use gearchaos::basins::*;
    use gearchaos::classify::MotionClass;
    use nalgebra::SVector;

    fn end(class: Option<MotionClass>, pts: &[[f64; 2]]) -> EndState<2> {
        EndState {
            class,
            poincare: pts.iter().map(|p| SVector::from(*p)).collect(),
        }
    }

    #[test]
    fn a_periodic_orbit_entered_at_another_phase_is_the_same_attractor() {
        let p2 = Some(MotionClass::Periodic(2));
        let a = end(p2, &[[1.0, 0.0], [-1.0, 0.5]]);
        let b = end(p2, &[[-1.0, 0.5 + 1e-6], [1.0, 0.0]]);
        let c = end(p2, &[[1.0, 0.0], [-1.2, 0.5]]);
        assert!(same_attractor(&a, &b, DEFAULT_TOLERANCE));
        assert!(!same_attractor(&a, &c, DEFAULT_TOLERANCE));
        let g = group(&[a.clone(), c, b], DEFAULT_TOLERANCE);
        assert_eq!(g.len(), 2);
        assert_eq!(g[0].members, vec![0, 2]);
        assert!((g[0].fraction - 2.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn clouds_of_the_same_class_group_by_extent() {
        let ch = Some(MotionClass::Chaotic);
        let a = end(ch, &[[0.0, 0.0], [1.0, 1.0], [0.5, 0.2]]);
        let b = end(ch, &[[0.1, 0.05], [0.9, 0.95]]);
        let far = end(ch, &[[5.0, 5.0], [6.0, 6.0]]);
        assert!(same_attractor(&a, &b, DEFAULT_TOLERANCE));
        assert!(!same_attractor(&a, &far, DEFAULT_TOLERANCE));
        let qp = end(Some(MotionClass::QuasiPeriodic), &[[0.0, 0.0], [1.0, 1.0]]);
        assert!(!same_attractor(&a, &qp, DEFAULT_TOLERANCE));
        assert!(same_attractor(&end(None, &[]), &end(None, &[]), 0.0));
    }
}

/// The unit tests of `src/rating/material.rs`.
mod rating_material {
    use gearchaos::rating::{MaterialClass, LONG_LIFE};

    #[test]
    fn life_curves_pass_through_their_points() {
        for c in [MaterialClass::CaseHardened, MaterialClass::Nitrided] {
            for l in [c.pitting_life(), c.root_life()] {
                assert!((l.at(l.n_static * 0.5) - l.static_value).abs() < 1e-15);
                assert!((l.at(l.n_static) - l.static_value).abs() < 1e-12);
                assert!((l.at(l.n_ref) - 1.0).abs() < 1e-12);
                assert!((l.at(1e10) - LONG_LIFE).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn slip_layer_interpolates_the_table() {
        let v = MaterialClass::ThroughHardened;
        assert!((v.slip_layer(600.0) - 0.0194).abs() < 1e-15);
        assert!((v.slip_layer(700.0) - 0.5 * (0.0194 + 0.0064)).abs() < 1e-15);
        assert!((v.slip_layer(100.0) - 0.0281).abs() < 1e-15);
    }
}

/// The unit tests of `src/calibrate/campbell.rs`.
mod calibrate_campbell {
    use gearchaos::calibrate::campbell::{spread, track_at};

    #[test]
    fn a_track_takes_the_stronger_bracketing_column_and_stays_on_the_matrix() {
        let hz = [100.0, 200.0, 300.0];
        let cells = [Some(1.0), Some(4.0), None];
        assert_eq!(track_at(&hz, &cells, 150.0), Some(4.0));
        assert_eq!(track_at(&hz, &cells, 100.0), Some(4.0));
        assert_eq!(track_at(&hz, &cells, 250.0), None);
        assert_eq!(track_at(&hz, &cells, 99.0), None);
        assert_eq!(track_at(&hz, &cells, 301.0), None);
        assert_eq!(spread(5, 12), vec![0, 1, 2, 3, 4]);
        assert_eq!(spread(101, 3), vec![0, 50, 100]);
        assert_eq!(spread(10, 1), vec![0]);
    }
}

/// The unit tests of `src/calibrate/spec.rs`.
mod calibrate_spec {
    use gearchaos::calibrate::Observed;
    use gearchaos::classify::MotionClass;

    #[test]
    fn observed_classes_parse_and_agree_with_the_models_classes() {
        let p = |s: &str| Observed::parse(s).unwrap();
        assert_eq!(p("period-3"), Observed::Period(3));
        assert_eq!(p("not periodic"), Observed::NotPeriodic);
        assert!(Observed::parse("period-0").is_none());
        assert!(Observed::parse("periodic").is_none());
        let (p1, p4) = (MotionClass::Periodic(1), MotionClass::Periodic(4));
        assert!(p("period-1").agrees(&p1) && !p("period-1").agrees(&p4));
        assert!(p("period-n").agrees(&p4) && !p("period-n").agrees(&p1));
        assert!(p("not periodic").agrees(&MotionClass::Chaotic));
        assert!(p("not periodic").agrees(&MotionClass::QuasiPeriodic));
        assert!(p("not periodic").agrees(&MotionClass::Unresolved));
        assert!(!p("not periodic").agrees(&p1));
        assert!(p("chaotic").agrees(&MotionClass::Chaotic));
        assert!(!p("chaotic").agrees(&MotionClass::QuasiPeriodic));
        for name in [
            "period-7",
            "period-n",
            "quasi-periodic",
            "chaotic",
            "not periodic",
        ] {
            assert_eq!(p(name).to_string(), name);
        }
    }
}

/// The unit tests of `src/sweep/failure.rs`.
mod sweep_failure {
    use gearchaos::integrate::IntegrateError;
    use gearchaos::study::case::DeriveError;
    use gearchaos::study::KnobError;
    use gearchaos::sweep::PointFailure;
    use gearchaos::trajectory::DynamicsError;

    fn every_kind() -> Vec<PointFailure> {
        vec![
            PointFailure::Value(KnobError::OutOfRange {
                what: "pinion speed (rpm)".into(),
                value: 0.0,
                accepted: "0 < value <= 1e7".into(),
            }),
            PointFailure::Value(KnobError::Derived(DeriveError {
                key: "operating.pinion_speed_rpm",
                message: "speed = 9 rpm gives Omega = 200, out of range".into(),
            })),
            PointFailure::Dynamics(DynamicsError::Diverged {
                t: 12.5,
                segment: 3,
                magnitude: f64::INFINITY,
                bound: 1e6,
            }),
            PointFailure::Dynamics(DynamicsError::Setup(IntegrateError::Setup(
                "no steps".into(),
            ))),
            PointFailure::NoContinuation,
            PointFailure::StateLength {
                got: 10,
                expected: 2,
            },
        ]
    }

    /// The reason a failed point gives is its inner error's own text.
    #[test]
    fn the_text_is_the_inner_errors() {
        let f = every_kind();
        assert_eq!(
            f[0].to_string(),
            "pinion speed (rpm) = 0 is out of range; accepted: 0 < value <= 1e7"
        );
        assert_eq!(
            f[1].to_string(),
            "speed = 9 rpm gives Omega = 200, out of range"
        );
        assert!(f[2]
            .to_string()
            .starts_with("the simulation diverged at t = 12.500000"));
        assert_eq!(f[3].to_string(), "integrator set-up: no steps");
        assert_eq!(
            f[4].to_string(),
            "the continuation path failed before this speed"
        );
        assert_eq!(
            f[5].to_string(),
            "the state handed over has 10 values; this study's model has 2 states"
        );
    }

    /// Shard files and journals carry failed points: typed, and back.
    #[test]
    fn failures_survive_a_shard_file() {
        for f in every_kind() {
            let outcome: Result<(), PointFailure> = Err(f.clone());
            let json = serde_json::to_string(&outcome).unwrap();
            let back: Result<(), PointFailure> = serde_json::from_str(&json).unwrap();
            assert_eq!(back, Err(f), "{json}");
        }
    }
}

//! One harness over every model (issue 36): each model of `ModelKind::ALL`,
//! reached through the erased seam (`study::case_model::system` and
//! `family`, the way every analysis above the seam reaches it), gives bit for
//! bit what its typed system gives through the generic core directly — the
//! point analysis, the mesh observations, the strobe map, the continuation
//! of its periodic orbit and the drive through a speed profile. The typed side
//! is built here from the model's own constructors, not through the seam.
use gearchaos::analysis::{analyse_system, InitialState};
use gearchaos::continuation::{continue_branch, ContinuationSettings, Family, ModelBranch};
use gearchaos::model::spur_sdof::{SpurParams, SpurSystem};
use gearchaos::model::{GearSystem, MeshSystem, ModelKind};
use gearchaos::runup::{PhaseForced, Profile};
use gearchaos::shooting::StrobeMap;
use gearchaos::study::case_model::{family, point, system, GearFamily};
use gearchaos::study::{Case, Knob, Study};
use gearchaos::sweep::spur::SpurOmega;
use std::path::Path;

/// The bundled study that runs `kind` (a periodic operating point).
fn study_of(kind: ModelKind) -> Study {
    let file = match kind {
        ModelKind::Helical => "studies/seed.toml",
        ModelKind::SpurSdof => "studies/spur-sdof.toml",
    };
    let s = Study::load(Path::new(file), &["solver.record_periods=64".into()]).unwrap();
    assert_eq!(s.case.model, kind, "{file}");
    s
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// The branch points `(p, x)` as bits.
fn branch_bits<const N: usize>(b: &gearchaos::continuation::Branch<N>) -> Vec<(u64, Vec<u64>)> {
    b.points
        .iter()
        .map(|q| (q.p.to_bits(), bits(q.x.as_slice())))
        .collect()
}

fn erased_bits(b: &ModelBranch) -> Vec<(u64, Vec<u64>)> {
    b.points
        .iter()
        .map(|q| (q.p.to_bits(), bits(q.x.as_slice())))
        .collect()
}

/// Every check of the harness for the case's model, whose typed system at
/// the case's Omega is `typed` and typed family along Omega is `fam`.
fn same_through_the_seam<S, F, const N: usize>(case: &Case, typed: &S, fam: &F)
where
    S: MeshSystem<N> + PhaseForced<N>,
    F: Family<N>,
{
    let kind = case.model;
    let sys = system(case, case.omega);
    assert_eq!(sys.dim(), N, "{kind}");
    assert_eq!(kind.dim(), N, "{kind}");
    assert_eq!(sys.state_names(), S::STATE_NAMES.to_vec(), "{kind}");
    assert_eq!(sys.meshes(), typed.meshes(), "{kind}");

    // The point analysis from the equilibrium, with its history.
    let rpm = case.groups.scale.as_ref().map(|s| s.rpm(case.omega));
    let direct = analyse_system(
        typed,
        typed.static_equilibrium(),
        rpm,
        &case.solver,
        &case.classify,
        true,
    )
    .unwrap();
    let erased = point(case, &InitialState::Equilibrium, true).unwrap();
    assert_eq!(erased.class, direct.class, "{kind}");
    assert!(
        matches!(direct.class, gearchaos::classify::MotionClass::Periodic(1)),
        "{kind}: the harness wants a period-1 point, got {}",
        direct.class
    );
    assert_eq!(
        bits(erased.final_state.as_slice()),
        bits(direct.final_state.as_slice()),
        "{kind}"
    );
    assert_eq!(erased.poincare.len(), direct.poincare.len(), "{kind}");
    for (a, b) in erased.poincare.iter().zip(&direct.poincare) {
        assert_eq!(bits(a.as_slice()), bits(b.as_slice()), "{kind}");
    }
    assert_eq!(erased.samples.len(), direct.samples.len(), "{kind}");
    assert_eq!(
        erased.load.dynamic_factor.to_bits(),
        direct.load.dynamic_factor.to_bits(),
        "{kind}"
    );
    assert_eq!(erased.steps, direct.steps, "{kind}");

    // Mesh observations along the history.
    for (tau, x) in direct.samples.iter().step_by(97) {
        let a = sys.observe(0, *tau, x.as_slice());
        let b = typed.observe(0, &typed.forcing(*tau), x);
        assert_eq!(a, b, "{kind}: tau {tau}");
    }

    // The strobe map.
    let x0 = direct.poincare[0];
    let period = typed.mesh_period();
    let mut map = StrobeMap::new(typed, direct.poincare_tau0, period, 128).unwrap();
    let want = map.map(&x0, 5).unwrap();
    let got = sys
        .strobe(x0.as_slice(), direct.poincare_tau0, period, 128, 5)
        .unwrap();
    assert_eq!(bits(got.as_slice()), bits(want.as_slice()), "{kind}");

    // The continuation of the period-1 orbit a little way up in Omega.
    let mut settings = ContinuationSettings::for_range(case.omega * 0.98, case.omega * 1.02);
    settings.max_steps = 6;
    settings.tolerance = 1e-10;
    let want = continue_branch(fam, &x0, case.omega, 1, 1.0, &settings).unwrap();
    let got = family(case, Knob::Omega)
        .branch(x0.as_slice(), case.omega, 1, 1.0, &settings)
        .unwrap();
    assert!(want.points.len() >= 2, "{kind}");
    assert_eq!(erased_bits(&got), branch_bits(&want), "{kind}");
    assert_eq!(got.end, want.end, "{kind}");
    // A start of another length is refused, not mis-read.
    let short = vec![0.0; N - 1];
    assert!(family(case, Knob::Omega)
        .branch(&short, case.omega, 1, 1.0, &settings)
        .is_err());

    // The drive through a speed ramp (dimensionless time, Omega +5 %).
    let w0 = case.omega;
    let profile = Profile::new(vec![(0.0, w0), (40.0, w0 * 1.05)]).unwrap();
    let plan = |w: f64| (2.0 * std::f64::consts::PI / w, 64);
    let (mut n_direct, mut n_erased) = (0usize, 0usize);
    let (want_x, want_steps) = gearchaos::runup::run(
        typed,
        &profile,
        typed.static_equilibrium(),
        &plan,
        &mut |_| n_direct += 1,
    )
    .unwrap();
    let eq = typed.static_equilibrium();
    let mut last_contact = None;
    let (got_x, got_steps) = sys
        .drive(&profile, eq.as_slice(), &plan, &mut |st| {
            n_erased += 1;
            last_contact = Some((st.mesh)(0).contact_force);
        })
        .unwrap();
    assert_eq!(bits(got_x.as_slice()), bits(want_x.as_slice()), "{kind}");
    assert_eq!((got_steps, n_erased), (want_steps, n_direct), "{kind}");
    assert!(last_contact.is_some_and(f64::is_finite), "{kind}");
}

#[test]
fn every_model_gives_through_the_seam_what_its_typed_system_gives() {
    for kind in ModelKind::ALL {
        let study = study_of(kind);
        let case = &study.case;
        match kind {
            ModelKind::Helical => {
                let typed = GearSystem::new(&case.groups, case.omega);
                same_through_the_seam(case, &typed, &GearFamily::new(case, Knob::Omega));
            }
            ModelKind::SpurSdof => {
                let params = SpurParams::of_groups(&case.groups);
                let typed = SpurSystem::new(&params, case.omega);
                let fam = SpurOmega {
                    params: &params,
                    solver: &case.solver,
                    classify: &case.classify,
                };
                same_through_the_seam(case, &typed, &fam);
            }
        }
    }
}

/// Every model's design-boundary curve, traced through the erased seam
/// (`case_model::plane`), meets the seam's own one-parameter continuation
/// at another value of the second parameter: the fold of the curve's last
/// point is where `continue_case` at that value locates a fold (≤ 1e-6 in
/// Omega). Helical: the seed's fold at 6,107 rpm in Omega × half backlash;
/// spur: the lower fold in Omega × damping.
#[test]
fn every_model_s_boundary_curve_meets_its_continuation_at_another_value() {
    use gearchaos::continuation::{BifurcationKind, CurveSettings};
    use gearchaos::study::case_model::plane;
    use gearchaos::sweep::boundaries::BoundariesSpec;
    use gearchaos::sweep::continuation::continue_case;
    for kind in ModelKind::ALL {
        let (file, near, box_q) = match kind {
            ModelKind::Helical => ("studies/seed-boundaries.toml", 0.8235, (0.10, 0.12)),
            ModelKind::SpurSdof => ("studies/spur-sdof-boundaries.toml", 0.585, (0.04, 0.07)),
        };
        let s = Study::load(Path::new(file), &[]).unwrap();
        assert_eq!(s.case.model, kind);
        let spec = BoundariesSpec::from_study(&s).unwrap().unwrap();
        let fold_near = |case: &Case, near: f64| {
            let (branches, _) = continue_case(case, &spec.continuation(), &|| {});
            branches
                .iter()
                .flat_map(|b| {
                    b.branch
                        .bifurcations
                        .iter()
                        .map(move |f| (f.clone(), b.branch.period))
                })
                .filter(|(f, _)| f.kind == BifurcationKind::Fold && f.located)
                .min_by(|a, b| (a.0.p - near).abs().total_cmp(&(b.0.p - near).abs()))
                .unwrap_or_else(|| panic!("{kind}: no fold"))
        };
        let (start, period) = fold_near(&s.case, near);
        let mut settings = CurveSettings::for_box((spec.from, spec.to), box_q);
        settings.max_steps = 30;
        let curve = plane(&s.case, spec.param, spec.second)
            .curve(&start, spec.second_at, period, 1.0, &settings)
            .unwrap();
        let last = curve.points.last().unwrap();
        assert!(
            (last.q - spec.second_at).abs() > 1e-3 * (box_q.1 - box_q.0),
            "{kind}: the curve did not move ({})",
            curve.end
        );
        let there = spec.second.apply(&s.case, last.q).unwrap();
        let (other, _) = fold_near(&there, last.p);
        assert!(
            (other.p - last.p).abs() <= 1e-6,
            "{kind}: curve at {} = {}: fold {} vs continuation {}",
            spec.second.name(),
            last.q,
            last.p,
            other.p
        );
    }
}

//! Per-mesh records (the N-mesh seam, `model::mesh`): a model of two
//! meshes observes and accumulates each, and names the governing one. The
//! independent truth is the same two meshes run as two one-mesh models:
//! two *decoupled* spur pairs in one system move exactly as each alone, so
//! each mesh's record of the pair of pairs is that pair's own.
use gearchaos::analysis::{analyse_system, ImpactRegime, LoadStats, PointResult, SolverSettings};
use gearchaos::classify::{ClassifySettings, MotionClass};
use gearchaos::model::mesh::{mesh_of_switch, mesh_sides};
use gearchaos::model::spur_sdof::{SpurForcing, SpurParams, SpurState, SpurSystem};
use gearchaos::model::{Mesh, MeshObservation, MeshSystem, Modes};
use gearchaos::ode::{OdeSystem, State};
use nalgebra::SMatrix;

/// Two spur pairs side by side, not coupled: state `[x_a, x_b, x_a',
/// x_b']` (the observable first, its rate at `N / 2`), meshes `a` and `b`
/// owning switches 0, 1 and 2, 3.
struct TwoPairs {
    a: SpurSystem,
    b: SpurSystem,
}

type S4 = State<4>;

impl TwoPairs {
    fn pair(&self, k: usize) -> &SpurSystem {
        if k == 0 {
            &self.a
        } else {
            &self.b
        }
    }
    fn of(x: &S4, k: usize) -> SpurState {
        SpurState::new(x[k], x[k + 2])
    }
    fn put(out: &mut S4, k: usize, y: &SpurState) {
        out[k] = y[0];
        out[k + 2] = y[1];
    }
}

impl OdeSystem<4> for TwoPairs {
    type Forcing = (SpurForcing, SpurForcing);

    fn forcing(&self, t: f64) -> Self::Forcing {
        (self.a.forcing(t), self.b.forcing(t))
    }

    fn forcing_period(&self) -> Option<f64> {
        self.a.forcing_period()
    }

    fn rhs(&self, f: &Self::Forcing, x: &S4) -> S4 {
        let mut out = S4::zeros();
        Self::put(&mut out, 0, &self.a.rhs(&f.0, &Self::of(x, 0)));
        Self::put(&mut out, 1, &self.b.rhs(&f.1, &Self::of(x, 1)));
        out
    }

    fn jacobian(&self, f: &Self::Forcing, x: &S4) -> SMatrix<f64, 4, 4> {
        let mut j = SMatrix::<f64, 4, 4>::zeros();
        for (k, fk) in [(0, &f.0), (1, &f.1)] {
            let jk = self.pair(k).jacobian(fk, &Self::of(x, k));
            for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                j[(k + 2 * r, k + 2 * c)] = jk[(r, c)];
            }
        }
        j
    }

    fn jvp_on(&self, f: &Self::Forcing, x: &S4, v: &S4, sides: u32) -> S4 {
        let mut out = S4::zeros();
        for (k, fk) in [(0, &f.0), (1, &f.1)] {
            let y = self
                .pair(k)
                .jvp_on(fk, &Self::of(x, k), &Self::of(v, k), mesh_sides(sides, k));
            Self::put(&mut out, k, &y);
        }
        out
    }

    fn jmp_on(
        &self,
        f: &Self::Forcing,
        x: &S4,
        m: &SMatrix<f64, 4, 4>,
        sides: u32,
    ) -> SMatrix<f64, 4, 4> {
        let mut out = *m;
        for c in 0..4 {
            let col: S4 = m.column(c).into_owned();
            out.set_column(c, &self.jvp_on(f, x, &col, sides));
        }
        out
    }

    fn num_switches(&self) -> usize {
        4
    }

    fn switch(&self, i: usize, f: &Self::Forcing, x: &S4) -> f64 {
        let k = mesh_of_switch(i);
        let fk = if k == 0 { &f.0 } else { &f.1 };
        self.pair(k).switch(i % 2, fk, &Self::of(x, k))
    }

    fn switch_rate(&self, i: usize, _f: &Self::Forcing, x: &S4) -> Option<f64> {
        Some(x[mesh_of_switch(i) + 2])
    }

    fn divergence_bound(&self) -> f64 {
        1e6
    }
}

impl MeshSystem<4> for TwoPairs {
    const STATE_NAMES: [&'static str; 4] = ["x_a", "x_b", "dx_a", "dx_b"];
    fn omega(&self) -> f64 {
        self.a.omega()
    }
    fn modes(&self) -> Modes {
        // Both pairs have the same damping ratio: the same modes.
        self.a.modes()
    }
    fn static_equilibrium(&self) -> S4 {
        let (a, b) = (self.a.static_equilibrium(), self.b.static_equilibrium());
        S4::new(a[0], b[0], a[1], b[1])
    }
    fn meshes(&self) -> Vec<Mesh> {
        ["a", "b"]
            .iter()
            .enumerate()
            .map(|(k, name)| Mesh {
                name: (*name).into(),
                ..self.pair(k).meshes()[0].clone()
            })
            .collect()
    }
    fn observe(&self, k: usize, f: &Self::Forcing, x: &S4) -> MeshObservation {
        let fk = if k == 0 { &f.0 } else { &f.1 };
        self.pair(k).observe(0, fk, &Self::of(x, k))
    }
}

fn params(f_m: f64, f_e: f64) -> SpurParams {
    SpurParams {
        zeta: 0.05,
        f_m,
        f_e,
        kappa: vec![0.1],
        kappa_phase: vec![0.0],
    }
}

fn analyse<S: MeshSystem<N>, const N: usize>(sys: &S) -> PointResult<N> {
    analyse_system(
        sys,
        sys.static_equilibrium(),
        None,
        &SolverSettings::default(),
        &ClassifySettings::default(),
        false,
    )
    .unwrap()
}

fn assert_same_load(got: &LoadStats, want: &LoadStats, what: &str) {
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-12);
    assert!(
        rel(got.dynamic_factor, want.dynamic_factor) < 1e-6,
        "{what}: dynamic factor {} against {}",
        got.dynamic_factor,
        want.dynamic_factor
    );
    assert!(
        rel(got.rms_force, want.rms_force) < 1e-6,
        "{what}: RMS force"
    );
    assert!(rel(got.static_force, want.static_force) < 1e-15, "{what}");
    assert!(
        (got.contact_loss_fraction - want.contact_loss_fraction).abs() < 2e-3,
        "{what}: contact loss {} against {}",
        got.contact_loss_fraction,
        want.contact_loss_fraction
    );
    assert_eq!(got.impact_regime, want.impact_regime, "{what}");
}

#[test]
fn each_mesh_of_two_decoupled_pairs_records_what_that_pair_does_alone() {
    let omega = 0.6;
    // Pair a runs in permanent contact; pair b, more loaded by its error,
    // loses contact: b governs.
    let (pa, pb) = (params(0.1, 0.02), params(0.1, 0.3));
    let (a, b) = (SpurSystem::new(&pa, omega), SpurSystem::new(&pb, omega));
    let alone = [analyse(&a), analyse(&b)];
    let both = analyse(&TwoPairs { a, b });
    assert_eq!(alone[0].load.impact_regime, ImpactRegime::NoImpact);
    assert_ne!(alone[1].load.impact_regime, ImpactRegime::NoImpact);
    let classes = [alone[0].class, alone[1].class, both.class];
    assert_eq!(classes, [MotionClass::Periodic(1); 3]);
    assert_eq!(both.meshes.len(), 2);
    for (k, name) in ["a", "b"].iter().enumerate() {
        assert_eq!(both.meshes[k].name, *name);
        assert_same_load(&both.meshes[k].load, &alone[k].load, name);
    }
    assert_eq!(both.governing_mesh, 1);
    assert_eq!(both.load.dynamic_factor, both.meshes[1].load.dynamic_factor);
    // A one-mesh model's one record is its load.
    for r in &alone {
        assert_eq!((r.meshes.len(), r.governing_mesh), (1, 0));
        assert_eq!(r.meshes[0].name, "mesh");
        assert_eq!(r.meshes[0].load.dynamic_factor, r.load.dynamic_factor);
    }
}

//! Unit tests of the curve problem's private parts.

use super::*;
use crate::continuation::{continue_branch, ContinuationSettings};

/// The forced hardening Duffing oscillator `x'' + 0.1 x' + x + x^3 = F
/// cos(Omega t)` in (Omega, F): a fold pair of its resonance.
struct Duffing {
    omega: f64,
    force: f64,
}

impl OdeSystem<2> for Duffing {
    type Forcing = f64;
    fn forcing(&self, t: f64) -> f64 {
        (self.omega * t).cos()
    }
    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * std::f64::consts::PI / self.omega)
    }
    fn rhs(&self, c: &f64, x: &State<2>) -> State<2> {
        State::<2>::from([x[1], -0.1 * x[1] - x[0] - x[0].powi(3) + self.force * c])
    }
    fn jacobian(&self, _: &f64, x: &State<2>) -> SMatrix<f64, 2, 2> {
        SMatrix::<f64, 2, 2>::new(0.0, 1.0, -1.0 - 3.0 * x[0] * x[0], -0.1)
    }
}

struct Plane2;

impl PlaneFamily<2> for Plane2 {
    type System = Duffing;
    type Error = String;
    fn system(&self, omega: f64, force: f64) -> Result<Duffing, String> {
        Ok(Duffing { omega, force })
    }
    fn period(&self, omega: f64, _: f64) -> f64 {
        2.0 * std::f64::consts::PI / omega
    }
    fn steps(&self, _: f64, _: f64) -> usize {
        512
    }
}

/// The bordered gradient `-w^T (dA/dz) v` is the forward difference of
/// the bordered `g` itself (two methods), next to a fold.
#[test]
fn the_bordered_gradient_is_the_difference_of_g() {
    let fam = AtSecond {
        family: &Plane2,
        q: 0.3,
    };
    let mut s = ContinuationSettings::for_range(0.8, 2.0);
    s.ds = 0.02;
    let b = continue_branch(&fam, &State::<2>::zeros(), 0.8, 1, 1.0, &s).unwrap();
    let fold = b
        .bifurcations
        .iter()
        .find(|f| f.kind == BifurcationKind::Fold)
        .expect("the resonance's fold");
    let mut pb = Plane {
        family: &Plane2,
        n: 1,
        kind: BifurcationKind::Fold,
        sp: 1.2,
        sq: 0.3,
        steps: 0,
        border: None,
    };
    let (_, mono) = pb.monodromy(&fold.x, fold.p, 0.3, 512).unwrap();
    pb.refresh_border(&mono);
    // Off the fold a little, where g is not zero.
    let z = pb.pack(&(fold.x * 1.001), fold.p * 1.001, 0.301);
    let (x, p, q) = pb.unpack(&z);
    let (_, mono) = pb.monodromy(&x, p, q, 512).unwrap();
    let g = pb.defining(&x, p, q, 512, Some(&mono)).unwrap();
    assert!(g.abs() > 0.0);
    let (v, w) = pb.bordered_vectors(&mono).unwrap();
    let exact = pb.bordered_gradient(&z, &mono, &v, &w, 512).unwrap();
    let diff = pb.difference_gradient(&z, g, 512).unwrap();
    let scale = diff.amax();
    assert!(scale > 0.0);
    assert!(
        (&exact - &diff).amax() <= 1e-5 * scale,
        "{exact:?} vs {diff:?}"
    );
}

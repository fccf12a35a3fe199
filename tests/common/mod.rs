//! The zoo of reference systems with known answers, shared by the tests.
#![allow(dead_code)]

/// Running the built command line in tests.
pub mod cli;
/// Reading the SVG figures in tests.
pub mod svg;

use gearchaos::model::{gap, gap_slope, Groups};
use gearchaos::ode::{OdeSystem, State};
use gearchaos::study::Study;
use nalgebra::{DMatrix, SMatrix, SVector};
use std::f64::consts::PI;
use std::path::Path;

/// Lorenz (1963) with (sigma, rho, beta).
pub struct Lorenz {
    pub sigma: f64,
    pub rho: f64,
    pub beta: f64,
}

impl OdeSystem<3> for Lorenz {
    type Forcing = ();
    fn forcing(&self, _t: f64) {}
    fn rhs(&self, _f: &(), x: &State<3>) -> State<3> {
        SVector::from([
            self.sigma * (x[1] - x[0]),
            x[0] * (self.rho - x[2]) - x[1],
            x[0] * x[1] - self.beta * x[2],
        ])
    }
    fn jacobian(&self, _f: &(), x: &State<3>) -> SMatrix<f64, 3, 3> {
        SMatrix::<f64, 3, 3>::new(
            -self.sigma,
            self.sigma,
            0.0,
            self.rho - x[2],
            -1.0,
            -x[0],
            x[1],
            x[0],
            -self.beta,
        )
    }
}

/// Damped linear oscillator x'' + 2 zeta w x' + w^2 x = a cos(W t).
pub struct Oscillator {
    pub zeta: f64,
    pub w: f64,
    pub a: f64,
    pub big_w: f64,
}

impl OdeSystem<2> for Oscillator {
    type Forcing = f64;
    fn forcing(&self, t: f64) -> f64 {
        self.a * (self.big_w * t).cos()
    }
    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * std::f64::consts::PI / self.big_w)
    }
    fn rhs(&self, f: &f64, x: &State<2>) -> State<2> {
        SVector::from([
            x[1],
            f - 2.0 * self.zeta * self.w * x[1] - self.w * self.w * x[0],
        ])
    }
    fn jacobian(&self, _f: &f64, _x: &State<2>) -> SMatrix<f64, 2, 2> {
        SMatrix::<f64, 2, 2>::new(0.0, 1.0, -self.w * self.w, -2.0 * self.zeta * self.w)
    }
}

/// Hardening Duffing x'' + c x' + x + k3 x^3 = a cos(W t).
pub struct Duffing {
    pub c: f64,
    pub k3: f64,
    pub a: f64,
    pub big_w: f64,
}

impl OdeSystem<2> for Duffing {
    type Forcing = f64;
    fn forcing(&self, t: f64) -> f64 {
        self.a * (self.big_w * t).cos()
    }
    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * std::f64::consts::PI / self.big_w)
    }
    fn rhs(&self, f: &f64, x: &State<2>) -> State<2> {
        SVector::from([x[1], f - self.c * x[1] - x[0] - self.k3 * x[0].powi(3)])
    }
    fn jacobian(&self, _f: &f64, x: &State<2>) -> SMatrix<f64, 2, 2> {
        SMatrix::<f64, 2, 2>::new(0.0, 1.0, -1.0 - 3.0 * self.k3 * x[0] * x[0], -self.c)
    }
}

/// A separately written 1-DOF torsional gear model (rigid bearings):
/// X'' + cc P = F_m, P = kappa g(Delta) + 2 zeta_m Delta', Delta = cc X - E.
pub struct Torsional {
    pub g: Groups,
    pub omega: f64,
}

#[derive(Clone, Copy)]
pub struct TorsionalForcing {
    kappa: f64,
    e: f64,
    de: f64,
}

impl Torsional {
    pub fn delta(&self, f: &TorsionalForcing, x: &State<2>) -> f64 {
        self.g.cc * x[0] - f.e
    }
    pub fn equilibrium(&self) -> State<2> {
        let p = self.g.f_m / self.g.cc;
        SVector::from([(p + 1.0 + self.g.e_0) / self.g.cc, 0.0])
    }
}

impl OdeSystem<2> for Torsional {
    type Forcing = TorsionalForcing;
    fn forcing(&self, t: f64) -> TorsionalForcing {
        let w = self.omega;
        let kappa = 1.0
            + self
                .g
                .kappa_cos
                .iter()
                .enumerate()
                .map(|(n, a)| a * ((n + 1) as f64 * w * t).cos())
                .sum::<f64>()
            + self
                .g
                .kappa_sin
                .iter()
                .enumerate()
                .map(|(n, b)| b * ((n + 1) as f64 * w * t).sin())
                .sum::<f64>();
        TorsionalForcing {
            kappa,
            e: self.g.e_0 + self.g.e_a * (w * t + self.g.phase).sin(),
            de: self.g.e_a * w * (w * t + self.g.phase).cos(),
        }
    }
    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * std::f64::consts::PI / self.omega)
    }
    fn rhs(&self, f: &TorsionalForcing, x: &State<2>) -> State<2> {
        let d = self.delta(f, x);
        let dd = self.g.cc * x[1] - f.de;
        let p = f.kappa * gap(d) + 2.0 * self.g.zeta_m * dd;
        SVector::from([x[1], self.g.f_m - self.g.cc * p])
    }
    fn jacobian(&self, f: &TorsionalForcing, x: &State<2>) -> SMatrix<f64, 2, 2> {
        let s = f.kappa * gap_slope(self.delta(f, x));
        let c = self.g.cc;
        SMatrix::<f64, 2, 2>::new(0.0, 1.0, -c * c * s, -c * c * 2.0 * self.g.zeta_m)
    }
    fn num_switches(&self) -> usize {
        2
    }
    fn switch(&self, i: usize, f: &TorsionalForcing, x: &State<2>) -> f64 {
        let d = self.delta(f, x);
        if i == 0 {
            d - 1.0
        } else {
            d + 1.0
        }
    }
}

/// The seed study, with overrides.
pub fn seed(overrides: &[&str]) -> Study {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Study::load(Path::new("studies/seed.toml"), &o).expect("seed study is valid")
}

/// Damped Mathieu equation x'' + 2 zeta x' + (delta + eps cos t) x = 0
/// (period 2 pi).
pub struct Mathieu {
    pub zeta: f64,
    pub delta: f64,
    pub eps: f64,
}

impl Mathieu {
    /// The system matrix at time t.
    pub fn a(&self, t: f64) -> SMatrix<f64, 2, 2> {
        SMatrix::<f64, 2, 2>::new(
            0.0,
            1.0,
            -(self.delta + self.eps * t.cos()),
            -2.0 * self.zeta,
        )
    }
}

impl OdeSystem<2> for Mathieu {
    type Forcing = f64;
    fn forcing(&self, t: f64) -> f64 {
        t.cos()
    }
    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * std::f64::consts::PI)
    }
    fn rhs(&self, c: &f64, x: &State<2>) -> State<2> {
        SVector::from([
            x[1],
            -2.0 * self.zeta * x[1] - (self.delta + self.eps * c) * x[0],
        ])
    }
    fn jacobian(&self, c: &f64, _x: &State<2>) -> SMatrix<f64, 2, 2> {
        SMatrix::<f64, 2, 2>::new(0.0, 1.0, -(self.delta + self.eps * c), -2.0 * self.zeta)
    }
}

/// A first-order relay-forced system with a discontinuous vector field:
/// x' = -k x - c sign(x) + a cos(w t). Crossing x = 0 the field jumps by
/// 2c, so the tangent needs the saltation `f_after / f_before`.
pub struct Relay {
    pub k: f64,
    pub c: f64,
    pub a: f64,
    pub w: f64,
    /// Give the saltation matrix (false: the identity, wrong here).
    pub saltation: bool,
}

impl Relay {
    /// The field on the side `positive` at forcing `f`, `x = 0`.
    pub fn field_at_zero(&self, f: f64, positive: bool) -> f64 {
        f - if positive { self.c } else { -self.c }
    }
}

impl OdeSystem<1> for Relay {
    type Forcing = f64;
    fn forcing(&self, t: f64) -> f64 {
        self.a * (self.w * t).cos()
    }
    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * std::f64::consts::PI / self.w)
    }
    fn rhs(&self, f: &f64, x: &State<1>) -> State<1> {
        self.rhs_on(f, x, u32::from(x[0] > 0.0))
    }
    /// The field of the side the step started on, continued across x = 0.
    fn rhs_on(&self, f: &f64, x: &State<1>, sides: u32) -> State<1> {
        let s = if sides & 1 == 1 { 1.0 } else { -1.0 };
        SVector::from([-self.k * x[0] - self.c * s + f])
    }
    fn jacobian(&self, _f: &f64, _x: &State<1>) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(-self.k)
    }
    fn num_switches(&self) -> usize {
        1
    }
    fn switch(&self, _i: usize, _f: &f64, x: &State<1>) -> f64 {
        x[0]
    }
    fn saltation(
        &self,
        _i: usize,
        f: &f64,
        _x: &State<1>,
        from_positive: bool,
    ) -> Option<SMatrix<f64, 1, 1>> {
        // s = x: grad s = 1, ds/dt = 0; S = 1 + (f+ - f-) / f- = f+ / f-.
        self.saltation.then(|| {
            let before = self.field_at_zero(*f, from_positive);
            let after = self.field_at_zero(*f, !from_positive);
            SMatrix::<f64, 1, 1>::new(after / before)
        })
    }
}

/// x' = 1 with the switch `s = cos(t) - (1 - depth)` ... as a function of
/// the state: x = t, s = cos(x) - level: positive only in a short window
/// around each multiple of 2 pi (a "dip" into s > 0 shorter than a step).
pub struct Dip {
    pub level: f64,
    /// Give the switch rate (the grazing-safe test needs it).
    pub rate: bool,
}

impl OdeSystem<1> for Dip {
    type Forcing = ();
    fn forcing(&self, _t: f64) {}
    fn rhs(&self, _f: &(), _x: &State<1>) -> State<1> {
        SVector::from([1.0])
    }
    fn jacobian(&self, _f: &(), _x: &State<1>) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::zeros()
    }
    fn num_switches(&self) -> usize {
        1
    }
    fn switch(&self, _i: usize, _f: &(), x: &State<1>) -> f64 {
        x[0].cos() - self.level
    }
    fn switch_rate(&self, _i: usize, _f: &(), x: &State<1>) -> Option<f64> {
        self.rate.then(|| -x[0].sin())
    }
}

/// Monodromy of the damped Mathieu equation by the 3-stage Gauss–Legendre
/// method (order 6), written here independently of the library.
pub fn gauss_legendre_monodromy(m: &Mathieu, steps: usize) -> SMatrix<f64, 2, 2> {
    let r = 15f64.sqrt();
    let c = [0.5 - r / 10.0, 0.5, 0.5 + r / 10.0];
    let a = [
        [5.0 / 36.0, 2.0 / 9.0 - r / 15.0, 5.0 / 36.0 - r / 30.0],
        [5.0 / 36.0 + r / 24.0, 2.0 / 9.0, 5.0 / 36.0 - r / 24.0],
        [5.0 / 36.0 + r / 30.0, 2.0 / 9.0 + r / 15.0, 5.0 / 36.0],
    ];
    let b = [5.0 / 18.0, 4.0 / 9.0, 5.0 / 18.0];
    let h = 2.0 * PI / steps as f64;
    let mut y = SMatrix::<f64, 2, 2>::identity();
    for k in 0..steps {
        let t0 = k as f64 * h;
        let ai: Vec<SMatrix<f64, 2, 2>> = c.iter().map(|ci| m.a(t0 + ci * h)).collect();
        // Stages K_i = A_i (Y + h sum_j a_ij K_j): a 6 x 6 linear system per column.
        let mut lhs = DMatrix::<f64>::identity(6, 6);
        for i in 0..3 {
            for j in 0..3 {
                let blk = ai[i] * (h * a[i][j]);
                for p in 0..2 {
                    for q in 0..2 {
                        lhs[(2 * i + p, 2 * j + q)] -= blk[(p, q)];
                    }
                }
            }
        }
        let lu = lhs.lu();
        let mut next = y;
        for col in 0..2 {
            let yc = y.column(col).into_owned();
            let mut rhs = nalgebra::DVector::<f64>::zeros(6);
            for i in 0..3 {
                let v = ai[i] * yc;
                rhs[2 * i] = v[0];
                rhs[2 * i + 1] = v[1];
            }
            let kk = lu.solve(&rhs).unwrap();
            for i in 0..3 {
                next[(0, col)] += h * b[i] * kk[2 * i];
                next[(1, col)] += h * b[i] * kk[2 * i + 1];
            }
        }
        y = next;
    }
    y
}

/// `1 + tr M + det M`: zero where a multiplier is -1.
pub fn pd_function(m: &SMatrix<f64, 2, 2>) -> f64 {
    1.0 + m.trace() + m.determinant()
}

/// Every file of a folder and its subfolders with its bytes, sorted by
/// relative path: for byte-for-byte comparisons of result folders.
pub fn dir_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    let mut v = vec![];
    walk(dir, dir, &mut v);
    v.sort();
    v
}

/// Asserts that two result folders hold the same files (relative paths)
/// with the same bytes; returns the first folder's files.
pub fn assert_same_files(a: &Path, b: &Path) -> Vec<(String, Vec<u8>)> {
    let (x, y) = (dir_files(a), dir_files(b));
    assert_eq!(
        x.iter().map(|f| &f.0).collect::<Vec<_>>(),
        y.iter().map(|f| &f.0).collect::<Vec<_>>(),
        "{} and {} hold different files",
        a.display(),
        b.display()
    );
    for (p, q) in x.iter().zip(&y) {
        assert!(p.1 == q.1, "{}: {} differs", b.display(), p.0);
    }
    x
}

/// Forced van der Pol `x'' - mu (1 - x^2) x' + x = a cos(W t)`.
pub struct VanDerPol {
    pub mu: f64,
    pub a: f64,
    pub big_w: f64,
}

impl OdeSystem<2> for VanDerPol {
    type Forcing = f64;
    fn forcing(&self, t: f64) -> f64 {
        self.a * (self.big_w * t).cos()
    }
    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * PI / self.big_w)
    }
    fn rhs(&self, f: &f64, x: &State<2>) -> State<2> {
        SVector::from([x[1], f + self.mu * (1.0 - x[0] * x[0]) * x[1] - x[0]])
    }
    fn jacobian(&self, _f: &f64, x: &State<2>) -> SMatrix<f64, 2, 2> {
        SMatrix::<f64, 2, 2>::new(
            0.0,
            1.0,
            -1.0 - 2.0 * self.mu * x[0] * x[1],
            self.mu * (1.0 - x[0] * x[0]),
        )
    }
}

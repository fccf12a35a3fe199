//! The codimension-two points of a curve: their kinds and words, the test
//! functions watched between curve points, and their location by the
//! Illinois method in the arclength (module docs of [`super`]).

use super::super::BifurcationKind;
use super::{CurvePoint, CurveSettings, Node, Plane, PlaneFamily};
use crate::ode::State;
use crate::shooting::Floquet;
use serde::{Deserialize, Serialize};

/// What a codimension-two point is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "type")]
pub enum Codim2Kind {
    /// Two fold curves meet (the projection of the fold curve reverses).
    Cusp,
    /// A strong resonance `1:order` (1, 2: a double multiplier at +1 or −1;
    /// 3, 4: a Neimark–Sacker pair at `exp(±2 pi i / order)`).
    Resonance {
        /// 1, 2, 3 or 4.
        order: u8,
    },
    /// The curve meets a curve of another codimension-one kind (another
    /// multiplier reaches +1, −1 or the unit circle, or the orbit grazes).
    Meets {
        /// The other kind.
        other: BifurcationKind,
    },
}

impl Codim2Kind {
    /// A short name on a curve of `curve` kind: `cusp`, `resonance-1:2`,
    /// `fold-flip`, `grazing-fold`, ...
    pub fn name(&self, curve: BifurcationKind) -> String {
        let short = |k: BifurcationKind| match k {
            BifurcationKind::Fold => "fold",
            BifurcationKind::PeriodDoubling => "flip",
            BifurcationKind::NeimarkSacker { .. } => "neimark-sacker",
            BifurcationKind::Grazing { .. } => "grazing",
        };
        match self {
            Self::Cusp => "cusp".into(),
            Self::Resonance { order } => format!("resonance-1:{order}"),
            Self::Meets { other } => {
                // The conventional order: fold before flip before NS;
                // grazing first (the nonsmooth event names the point).
                let rank = |k: BifurcationKind| match k {
                    BifurcationKind::Grazing { .. } => 0,
                    BifurcationKind::Fold => 1,
                    BifurcationKind::PeriodDoubling => 2,
                    BifurcationKind::NeimarkSacker { .. } => 3,
                };
                let (a, b) = if rank(curve) <= rank(*other) {
                    (curve, *other)
                } else {
                    (*other, curve)
                };
                if short(a) == short(b) {
                    format!("double-{}", short(a))
                } else {
                    format!("{}-{}", short(a), short(b))
                }
            }
        }
    }

    /// What it means for a designer, in one sentence.
    pub fn meaning(&self, curve: BifurcationKind) -> String {
        match self {
            Self::Cusp => "two fold curves meet: on one side of it the orbit's speed response \
                           has a hysteresis (two stable states and a jump), on the other it has none"
                .into(),
            Self::Resonance { order: 1 } => "a double multiplier at +1 (1:1 resonance): the fold \
                                             meets a Neimark–Sacker curve; a torus can be born here"
                .into(),
            Self::Resonance { order: 2 } => "a double multiplier at −1 (1:2 resonance): the period \
                                             doubling meets a Neimark–Sacker curve of the doubled orbit"
                .into(),
            Self::Resonance { order } => format!(
                "a 1:{order} strong resonance on the Neimark–Sacker curve: a period-{order} orbit \
                 can lock in where the torus is born"
            ),
            Self::Meets { other } => match (curve, other) {
                (BifurcationKind::Grazing { .. }, _) | (_, BifurcationKind::Grazing { .. }) => format!(
                    "the {} curve meets a grazing: beyond it the orbit at the boundary changes its \
                     contact pattern (a smooth and a nonsmooth boundary meet)",
                    if matches!(curve, BifurcationKind::Grazing { .. }) {
                        other.name()
                    } else {
                        curve.name()
                    }
                ),
                _ => format!(
                    "a {} curve meets a {} curve: two ways of losing stability change order here",
                    curve.name(),
                    other.name()
                ),
            },
        }
    }
}

/// A located codimension-two point of a system of dimension `N`.
pub type Codim2<const N: usize> = Codim2Of<State<N>>;

/// A codimension-two point on a curve, its state of type `X`.
#[derive(Debug, Clone, PartialEq)]
pub struct Codim2Of<X> {
    /// What it is.
    pub kind: Codim2Kind,
    /// First parameter.
    pub p: f64,
    /// Second parameter.
    pub q: f64,
    /// The orbit's section point.
    pub x: X,
    /// Multipliers there.
    pub floquet: Floquet,
    /// Index of the curve point before it.
    pub after_point: usize,
    /// Arclength bracket (times the larger scale) when location stopped.
    pub bracket: f64,
    /// Whether it was located (else it is the first bracketing point).
    pub located: bool,
}

/// The complex multiplier nearest the unit circle (the upper one of its
/// pair).
pub(super) fn critical_pair(f: &Floquet) -> Option<[f64; 2]> {
    f.multipliers
        .iter()
        .filter(|m| m[1] > 1e-9)
        .min_by(|a, b| {
            (a[0].hypot(a[1]) - 1.0)
                .abs()
                .total_cmp(&(b[0].hypot(b[1]) - 1.0).abs())
        })
        .copied()
}

/// The multipliers other than the curve's own critical one(s).
fn others(f: &Floquet, kind: BifurcationKind) -> Vec<[f64; 2]> {
    let mut mu = f.multipliers.clone();
    let mut drop_nearest = |target: f64| {
        if let Some(k) = mu
            .iter()
            .enumerate()
            .filter(|(_, m)| m[1].abs() <= 1e-9)
            .min_by(|a, b| (a.1[0] - target).abs().total_cmp(&(b.1[0] - target).abs()))
            .map(|(k, _)| k)
        {
            mu.remove(k);
        }
    };
    match kind {
        BifurcationKind::Fold => drop_nearest(1.0),
        BifurcationKind::PeriodDoubling => drop_nearest(-1.0),
        BifurcationKind::NeimarkSacker { .. } => {
            if let Some(c) = critical_pair(f) {
                mu.retain(|m| !((m[0] - c[0]).abs() < 1e-12 && (m[1].abs() - c[1]).abs() < 1e-12));
            }
        }
        BifurcationKind::Grazing { .. } => {}
    }
    mu
}

/// `Re prod (mu_i - at)` over `mu` (complex pairs contribute `|mu - at|^2`).
fn product_shifted(mu: &[[f64; 2]], at: f64) -> f64 {
    let (mut re, mut im) = (1.0, 0.0);
    for m in mu {
        let (a, b) = (m[0] - at, m[1]);
        (re, im) = (re * a - im * b, re * b + im * a);
    }
    re
}

/// `|mu| - 1` of the complex multiplier of `mu` nearest the unit circle.
fn complex_distance(mu: &[[f64; 2]]) -> f64 {
    mu.iter()
        .filter(|m| m[1].abs() > 1e-9)
        .map(|m| m[0].hypot(m[1]) - 1.0)
        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap_or(f64::NAN)
}

fn complex_outside(mu: &[[f64; 2]]) -> usize {
    mu.iter()
        .filter(|m| m[1].abs() > 1e-9 && m[0].hypot(m[1]) > 1.0)
        .count()
}

fn rotation(f: &Floquet) -> f64 {
    critical_pair(f).map_or(f64::NAN, |m| {
        m[1].atan2(m[0]).abs() / (2.0 * std::f64::consts::PI)
    })
}

/// The test functions watched along a curve.
#[derive(Debug, Clone, Copy)]
pub(super) enum Watch {
    /// Another real multiplier at `at` (+1 or −1).
    Passes(f64),
    /// Another complex pair crosses the unit circle.
    Complex,
    /// The extreme value of a switching function passes 0.
    Graze(usize, bool),
    /// The plane tangent reverses (fold curves).
    Cusp,
    /// The rotation number passes `1/order` (Neimark–Sacker curves).
    Rotation(u8),
}

impl<F: PlaneFamily<N>, const N: usize> Plane<'_, F, N> {
    fn watches(&self, switches: usize) -> Vec<Watch> {
        let mut w = vec![Watch::Passes(1.0), Watch::Passes(-1.0), Watch::Complex];
        for i in 0..switches {
            for min in [true, false] {
                if self.kind
                    != (BifurcationKind::Grazing {
                        switch: i,
                        minimum: min,
                    })
                {
                    w.push(Watch::Graze(i, min));
                }
            }
        }
        match self.kind {
            BifurcationKind::Fold => w.push(Watch::Cusp),
            BifurcationKind::NeimarkSacker { .. } => {
                w.push(Watch::Rotation(3));
                w.push(Watch::Rotation(4));
            }
            _ => {}
        }
        w
    }

    /// The plane part of the tangent in parameter units.
    fn plane(&self, pt: &CurvePoint<N>) -> [f64; 2] {
        [pt.tangent[N] * self.sp, pt.tangent[N + 1] * self.sq]
    }

    fn value(&self, w: Watch, pt: &CurvePoint<N>, reference: [f64; 2]) -> f64 {
        let mu = others(&pt.floquet, self.kind);
        match w {
            Watch::Passes(at) => product_shifted(&mu, at),
            Watch::Complex => complex_distance(&mu),
            Watch::Graze(i, min) => pt.extrema[i][if min { 0 } else { 1 }],
            Watch::Cusp => {
                let d = self.plane(pt);
                d[0] * reference[0] / self.sp.powi(2) + d[1] * reference[1] / self.sq.powi(2)
            }
            Watch::Rotation(order) => rotation(&pt.floquet) - 1.0 / f64::from(order),
        }
    }

    fn crossed(&self, w: Watch, a: &CurvePoint<N>, b: &CurvePoint<N>, reference: [f64; 2]) -> bool {
        match w {
            Watch::Complex => {
                let (ma, mb) = (others(&a.floquet, self.kind), others(&b.floquet, self.kind));
                complex_outside(&ma) != complex_outside(&mb)
                    && complex_distance(&ma) * complex_distance(&mb) < 0.0
            }
            _ => {
                let (va, vb) = (self.value(w, a, reference), self.value(w, b, reference));
                va.is_finite() && vb.is_finite() && (va > 0.0) != (vb > 0.0)
            }
        }
    }

    fn kind_of(&self, w: Watch, at: &CurvePoint<N>) -> Codim2Kind {
        let meets = |other| Codim2Kind::Meets { other };
        match (w, self.kind) {
            (Watch::Cusp, _) => Codim2Kind::Cusp,
            (Watch::Rotation(order), _) => Codim2Kind::Resonance { order },
            (Watch::Passes(at), BifurcationKind::Fold) if at > 0.0 => {
                Codim2Kind::Resonance { order: 1 }
            }
            (Watch::Passes(at), BifurcationKind::PeriodDoubling) if at < 0.0 => {
                Codim2Kind::Resonance { order: 2 }
            }
            (Watch::Passes(at), _) if at > 0.0 => meets(BifurcationKind::Fold),
            (Watch::Passes(_), _) => meets(BifurcationKind::PeriodDoubling),
            (Watch::Complex, _) => {
                let mu = others(&at.floquet, self.kind);
                let m = mu
                    .iter()
                    .filter(|m| m[1].abs() > 1e-9)
                    .min_by(|a, b| {
                        (a[0].hypot(a[1]) - 1.0)
                            .abs()
                            .total_cmp(&(b[0].hypot(b[1]) - 1.0).abs())
                    })
                    .copied()
                    .unwrap_or([1.0, 0.0]);
                meets(BifurcationKind::NeimarkSacker {
                    rotation: m[1].atan2(m[0]).abs() / (2.0 * std::f64::consts::PI),
                })
            }
            (Watch::Graze(switch, minimum), _) => {
                meets(BifurcationKind::Grazing { switch, minimum })
            }
        }
    }

    /// Locates the zero of watch `w` between `a` and `b` by the Illinois
    /// method in the arclength along `a`'s tangent.
    fn locate(
        &mut self,
        w: Watch,
        a: &Node<N>,
        b: &Node<N>,
        reference: [f64; 2],
        settings: &CurveSettings,
    ) -> Result<(Node<N>, f64), String> {
        let scale = self.sp.max(self.sq);
        let value = |pb: &Self, n: &Node<N>| match w {
            Watch::Complex => complex_distance(&others(&n.point.floquet, pb.kind)),
            _ => pb.value(w, &n.point, reference),
        };
        let (mut s0, mut f0) = (0.0, value(self, a));
        let mut s1 = a.point.tangent.dot(&(&b.z - &a.z));
        let mut f1 = value(self, b);
        let mut best = None;
        let mut side = 0i8;
        for _ in 0..60 {
            if (s1 - s0).abs() * scale <= settings.locate_tolerance && best.is_some() {
                break;
            }
            let mut s = if (f1 - f0).abs() > 0.0 {
                s1 - f1 * (s1 - s0) / (f1 - f0)
            } else {
                0.5 * (s0 + s1)
            };
            if !(s.is_finite() && (s - s0) * (s - s1) <= 0.0) {
                s = 0.5 * (s0 + s1);
            }
            let c = self.at_arclength(a, s, settings)?;
            let fc = value(self, &c);
            if fc == 0.0 {
                return Ok((c, 0.0));
            }
            if (fc > 0.0) == (f1 > 0.0) {
                (s1, f1) = (s, fc);
                if side == 1 {
                    f0 *= 0.5;
                }
                side = 1;
            } else {
                (s0, f0) = (s, fc);
                if side == -1 {
                    f1 *= 0.5;
                }
                side = -1;
            }
            best = Some(c);
        }
        let c = best.ok_or("no point in the bracket")?;
        Ok((c, (s1 - s0).abs() * scale))
    }

    /// The codimension-two points between consecutive nodes.
    pub(super) fn detect(
        &mut self,
        a: &Node<N>,
        b: &Node<N>,
        index: usize,
        settings: &CurveSettings,
        warnings: &mut Vec<String>,
    ) -> Vec<Codim2<N>> {
        let reference = self.plane(&a.point);
        let mut out = vec![];
        for w in self.watches(a.point.extrema.len()) {
            if !self.crossed(w, &a.point, &b.point, reference) {
                continue;
            }
            let located = self.locate(w, a, b, reference, settings);
            let (node, bracket, ok) = match located {
                Ok((c, bracket)) => (c, bracket, true),
                Err(e) => {
                    warnings.push(format!(
                        "a {} between ({}, {}) and ({}, {}) was not located: {e}",
                        self.kind_of(w, &a.point).name(self.kind),
                        a.point.p,
                        a.point.q,
                        b.point.p,
                        b.point.q
                    ));
                    let far = (b.point.p - a.point.p)
                        .abs()
                        .max((b.point.q - a.point.q).abs());
                    (
                        Node {
                            point: a.point.clone(),
                            z: a.z.clone(),
                        },
                        far,
                        false,
                    )
                }
            };
            if ok && matches!(w, Watch::Cusp) {
                // A true cusp: the plane tangent vanishes there; a fast
                // smooth turn of the curve between two points does not.
                let d = |pt: &CurvePoint<N>| {
                    let v = self.plane(pt);
                    (v[0] / self.sp).hypot(v[1] / self.sq)
                };
                if d(&node.point) > 0.1 * d(&a.point).max(d(&b.point)) {
                    continue;
                }
            }
            out.push(Codim2 {
                kind: self.kind_of(w, &node.point),
                p: node.point.p,
                q: node.point.q,
                x: node.point.x,
                floquet: node.point.floquet.clone(),
                after_point: index,
                bracket,
                located: ok,
            });
        }
        out.sort_by(|x, y| {
            let d = |c: &Codim2<N>| (c.p - a.point.p).hypot(c.q - a.point.q);
            d(x).total_cmp(&d(y))
        });
        out
    }
}

//! A row of `frf.csv`: the multipliers at one speed and the steady
//! response where there is one, with the file's columns declared once
//! (header, writer and reader).

use crate::model::ModelKind;
use crate::results::{CsvError, CsvRow};
use crate::study::Study;

/// Mesh orders written per speed.
pub const ORDERS: usize = 3;
/// Samples per mesh period for the extremes of the response.
const SAMPLES: usize = 2048;

/// The steady periodic response at one speed (the balance's solution,
/// written only where the linear time-periodic system is stable).
#[derive(Debug, Clone, PartialEq)]
pub struct Steady {
    /// Mean X, units of b.
    pub x_mean: f64,
    /// Amplitude of X per mesh order 1..=3 (`2 |X_k|`), units of b.
    pub x: [f64; ORDERS],
    /// The same in um (physical studies).
    pub x_um: Option<[f64; ORDERS]>,
    /// Mean contact force, units of k_m b.
    pub force_mean: f64,
    /// Amplitude of the contact force per mesh order, units of k_m b.
    pub force: [f64; ORDERS],
    /// The same in N (physical studies).
    pub force_n: Option<[f64; ORDERS]>,
    /// Largest contact force over the static force `F_m / cc`.
    pub dynamic_factor: f64,
    /// Least `Delta - 1` over the period: contact holds while positive.
    pub grazing_margin: f64,
    /// For a rated study (`[rating]`), the ISO 6336 rating with this
    /// linear dynamic factor in place of `K_v`: the smaller `S_H` and `S_F`
    /// of the two gears and the allowable dynamic factor at this speed
    /// (issue 38: every analysed point rated).
    pub rating: Option<FrfRating>,
}

/// The rating of a steady linear response (see [`Steady::rating`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfRating {
    /// The smaller `S_H` of the two gears.
    pub s_h: f64,
    /// The smaller `S_F` of the two gears.
    pub s_f: f64,
    /// The largest dynamic factor the rating allows at this speed.
    pub allowable_dynamic_factor: f64,
}

/// The response at one speed (a row of `frf.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct FrfRow {
    /// Mesh frequency ratio.
    pub omega: f64,
    /// Pinion speed, rpm (physical studies).
    pub rpm: Option<f64>,
    /// Mesh frequency, Hz (physical studies).
    pub mesh_frequency_hz: Option<f64>,
    /// Largest modulus of the linear time-periodic system's Floquet
    /// multipliers: below 1 the response below is the steady motion, above
    /// 1 (inside an instability tongue) there is none.
    pub max_multiplier: f64,
    /// The steady response; `None` inside an instability tongue.
    pub steady: Option<Steady>,
    /// ISO 6336-1 K_v at this speed (studies with a `[gear]` drawing).
    pub iso_kv: Option<f64>,
}

impl FrfRow {
    /// Whether the linear system is stable here (a steady response exists).
    pub fn stable(&self) -> bool {
        self.steady.is_some()
    }

    /// Whether the linear answer holds: stable, and contact is never lost.
    pub fn in_contact(&self) -> bool {
        self.steady.as_ref().is_some_and(|s| s.grazing_margin > 0.0)
    }

    /// The linear dynamic factor, where there is a steady response.
    pub fn dynamic_factor(&self) -> Option<f64> {
        self.steady.as_ref().map(|s| s.dynamic_factor)
    }

    fn contact_word(&self) -> &'static str {
        match &self.steady {
            None => "",
            Some(_) if self.in_contact() => "kept",
            Some(_) => "lost",
        }
    }
}

fn num(v: f64) -> String {
    format!("{v}")
}

fn opt(v: Option<f64>) -> String {
    v.map(num).unwrap_or_default()
}

fn parse(s: &str, col: &str) -> Result<f64, CsvError> {
    s.parse::<f64>().map_err(|_| CsvError::NotANumber {
        column: col.into(),
        value: s.into(),
    })
}

fn parse_opt(s: &str, col: &str) -> Result<Option<f64>, CsvError> {
    if s.is_empty() {
        Ok(None)
    } else {
        parse(s, col).map(Some)
    }
}

/// The columns of `frf.csv`, in order (the last three, the rating, empty
/// without `[rating]` or a steady response; a file written before them is
/// read without them).
const COLUMNS: &str = "omega,rpm,mesh_frequency_hz,x_mean,x_1,x_2,x_3,x_1_um,x_2_um,x_3_um,force_mean,force_1,force_2,force_3,force_1_n,force_2_n,force_3_n,dynamic_factor,grazing_margin,contact,iso_kv,stability,max_multiplier,s_h,s_f,allowable_dynamic_factor";

impl CsvRow for FrfRow {
    fn header() -> String {
        COLUMNS.into()
    }
    fn to_csv(&self) -> String {
        let three = |v: Option<[f64; ORDERS]>| match v {
            Some(a) => a.map(num).to_vec(),
            None => vec![String::new(); ORDERS],
        };
        let mut f = vec![num(self.omega), opt(self.rpm), opt(self.mesh_frequency_hz)];
        match &self.steady {
            Some(r) => {
                f.push(num(r.x_mean));
                f.extend(r.x.map(num));
                f.extend(three(r.x_um));
                f.push(num(r.force_mean));
                f.extend(r.force.map(num));
                f.extend(three(r.force_n));
                f.extend([num(r.dynamic_factor), num(r.grazing_margin)]);
            }
            // No steady response: its 16 cells are empty.
            None => f.extend(std::iter::repeat_n(String::new(), 16)),
        }
        f.extend([
            self.contact_word().to_string(),
            opt(self.iso_kv),
            (if self.stable() { "stable" } else { "unstable" }).to_string(),
            num(self.max_multiplier),
        ]);
        let rating = self.steady.as_ref().and_then(|s| s.rating);
        f.extend([
            opt(rating.map(|r| r.s_h)),
            opt(rating.map(|r| r.s_f)),
            opt(rating.map(|r| r.allowable_dynamic_factor)),
        ]);
        f.join(",")
    }
    fn from_csv(f: &[&str]) -> Result<Self, CsvError> {
        let cols: Vec<&str> = COLUMNS.split(',').collect();
        // The rating's three columns may be absent (an older file).
        let cell = |i: usize| f.get(i).copied().unwrap_or("");
        let p = |i: usize| parse(cell(i), cols[i]);
        let po = |i: usize| parse_opt(cell(i), cols[i]);
        let three = |i: usize| -> Result<Option<[f64; ORDERS]>, CsvError> {
            Ok(match (po(i)?, po(i + 1)?, po(i + 2)?) {
                (Some(a), Some(b), Some(c)) => Some([a, b, c]),
                _ => None,
            })
        };
        let stable = match f[21] {
            "stable" => true,
            "unstable" => false,
            other => {
                return Err(CsvError::NotANumber {
                    column: "stability".into(),
                    value: other.into(),
                })
            }
        };
        let steady = if stable {
            Some(Steady {
                x_mean: p(3)?,
                x: [p(4)?, p(5)?, p(6)?],
                x_um: three(7)?,
                force_mean: p(10)?,
                force: [p(11)?, p(12)?, p(13)?],
                force_n: three(14)?,
                dynamic_factor: p(17)?,
                grazing_margin: p(18)?,
                rating: match (po(23)?, po(24)?, po(25)?) {
                    (Some(s_h), Some(s_f), Some(a)) => Some(FrfRating {
                        s_h,
                        s_f,
                        allowable_dynamic_factor: a,
                    }),
                    _ => None,
                },
            })
        } else {
            None
        };
        let row = FrfRow {
            omega: p(0)?,
            rpm: po(1)?,
            mesh_frequency_hz: po(2)?,
            max_multiplier: p(22)?,
            steady,
            iso_kv: po(20)?,
        };
        if let Some(r) = &row.steady {
            if f[19] != row.contact_word() {
                return Err(CsvError::Contradicts {
                    column: "contact".into(),
                    value: f[19].into(),
                    other: "grazing_margin".into(),
                    other_value: r.grazing_margin,
                });
            }
            if !(r.dynamic_factor.is_finite() && r.dynamic_factor >= 0.0) {
                return Err(CsvError::OutOfRange {
                    column: "dynamic_factor".into(),
                    value: r.dynamic_factor,
                    what: "a dynamic factor".into(),
                });
            }
        }
        if stable != (row.max_multiplier < 1.0) {
            return Err(CsvError::Contradicts {
                column: "stability".into(),
                value: f[21].into(),
                other: "max_multiplier".into(),
                other_value: row.max_multiplier,
            });
        }
        Ok(row)
    }
}

/// The row of `frf.csv` at `omega`: the multipliers, and the steady
/// response where the system is stable.
pub(super) fn row_of(
    study: &Study,
    omega: f64,
    max_multiplier: f64,
    r: Option<&crate::model::linear::Response>,
) -> FrfRow {
    let g = &study.case.groups;
    let scale = g.scale.as_ref();
    let rpm = scale.map(|s| s.rpm(omega));
    FrfRow {
        omega,
        rpm,
        mesh_frequency_hz: scale.map(|s| s.mesh_frequency_hz(omega)),
        max_multiplier,
        steady: r.map(|r| {
            let mut s = steady_of(study, r);
            s.rating = study.case.rate(rpm, s.dynamic_factor).map(|a| FrfRating {
                s_h: a.s_h_min(),
                s_f: a.s_f_min(),
                allowable_dynamic_factor: a.allowable_dynamic_factor,
            });
            s
        }),
        iso_kv: rpm.and_then(|n| crate::results::sweep::kv_model(study).map(|m| m.at(n).kv)),
    }
}

/// The response's mesh orders, dynamic factor and grazing margin.
pub(super) fn steady_of(study: &Study, r: &crate::model::linear::Response) -> Steady {
    let g = &study.case.groups;
    let scale = g.scale.as_ref();
    let (margin, fmax) = r.extremes(SAMPLES);
    // The model's observable: X for the helical pair, the deflection x for
    // the spur pair (its line-of-action groups make the helical pair's
    // linear system its own, the bearings decoupled and at rest).
    let obs = |k: usize| match study.case.model {
        ModelKind::Helical => r.x(k),
        ModelKind::SpurSdof => r.deflection(k),
    };
    let x: [f64; ORDERS] = std::array::from_fn(|k| 2.0 * obs(k + 1).norm());
    let force: [f64; ORDERS] = std::array::from_fn(|k| 2.0 * r.contact_force(k + 1).norm());
    Steady {
        x_mean: obs(0).re,
        x,
        x_um: scale.map(|s| x.map(|v| v * s.half_backlash_m * 1e6)),
        force_mean: r.contact_force(0).re,
        force,
        force_n: scale.map(|s| force.map(|v| v * s.force_n())),
        dynamic_factor: fmax / (g.f_m / g.cc),
        grazing_margin: margin,
        rating: None,
    }
}

//! Materials of ISO 6336-5: the allowable stress numbers `sigma_Hlim`,
//! `sigma_Flim` of a material class and quality grade (`A x + B` on the
//! surface hardness `x`), and the per-class constants the factors of parts
//! 2 and 3 take (life curves, slip-layer thickness, roughness and size
//! factors, running-in allowances).

use serde::{Deserialize, Serialize};

/// A material class of ISO 6336-5 (both gears of the pair).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MaterialClass {
    /// Case-hardened (carburised) wrought steel, `Eh`.
    CaseHardened,
    /// Through-hardened wrought alloy steel, `V` (needs the hardness).
    ThroughHardened,
    /// Nitrided nitriding steel, `NT (nitr.)`.
    Nitrided,
}

impl MaterialClass {
    /// The names a study accepts.
    pub const NAMES: [&'static str; 3] = ["case-hardened", "through-hardened", "nitrided"];

    /// The class of a study name.
    pub fn parse(s: &str) -> Option<Self> {
        [Self::CaseHardened, Self::ThroughHardened, Self::Nitrided]
            .into_iter()
            .find(|c| c.name() == s)
    }

    /// The study name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::CaseHardened => "case-hardened",
            Self::ThroughHardened => "through-hardened",
            Self::Nitrided => "nitrided",
        }
    }

    /// ISO 6336's abbreviation.
    pub fn iso(&self) -> &'static str {
        match self {
            Self::CaseHardened => "Eh",
            Self::ThroughHardened => "V",
            Self::Nitrided => "NT (nitr.)",
        }
    }

    /// Whether the surface is hardened (the flanks run in little).
    pub fn surface_hardened(&self) -> bool {
        !matches!(self, Self::ThroughHardened)
    }
}

/// Quality grade of ISO 6336-5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Quality {
    /// Modest demands on material quality and heat treatment.
    ML,
    /// Requirements experienced manufacturers meet at moderate cost.
    MQ,
    /// Requirements for a high degree of operating reliability.
    ME,
}

impl Quality {
    /// The names a study accepts.
    pub const NAMES: [&'static str; 3] = ["ML", "MQ", "ME"];

    /// The grade of a study name.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "ML" => Some(Self::ML),
            "MQ" => Some(Self::MQ),
            "ME" => Some(Self::ME),
            _ => None,
        }
    }
}

/// Hardness range (HV) over which ISO 6336-5's line of a through-hardened
/// alloy steel holds; the hardness is clamped to it, as the standard does.
pub const THROUGH_HARDENED_HV: (f64, f64) = (200.0, 360.0);

/// `(sigma_Hlim, sigma_Flim)` in N/mm^2 of `class` and `quality` at surface
/// hardness `hv` (used by the through-hardened lines only).
///
/// Provenance (docs/iso-sources.md section 7): case-hardened MQ 1500 / 500
/// (core hardness >= 30 HRC) is the material of ISO/TR 6336-30 Example 1;
/// the ME rows and the through-hardened ML line are public transcriptions
/// of ISO 6336-5; the other rows are ISO 6336-5's as the project recorded
/// them, not checked against a second source. A designer with the
/// standard at hand states `sigma_hlim_mpa` / `sigma_flim_mpa` instead.
pub fn allowable(class: MaterialClass, quality: Quality, hv: f64) -> (f64, f64) {
    use MaterialClass::*;
    use Quality::*;
    let x = hv.clamp(THROUGH_HARDENED_HV.0, THROUGH_HARDENED_HV.1);
    match (class, quality) {
        (CaseHardened, ML) => (1300.0, 312.0),
        (CaseHardened, MQ) => (1500.0, 500.0),
        (CaseHardened, ME) => (1650.0, 525.0),
        (Nitrided, ML) => (1125.0, 270.0),
        (Nitrided, MQ) => (1250.0, 420.0),
        (Nitrided, ME) => (1450.0, 468.0),
        (ThroughHardened, ML) => (1.313 * x + 188.0, 0.423 * x + 104.0),
        (ThroughHardened, MQ) => (1.313 * x + 373.0, 0.425 * x + 187.0),
        (ThroughHardened, ME) => (2.213 * x + 260.0, 0.358 * x + 231.0),
    }
}

/// A life curve: the static value below `n_static` cycles, 1 at `n_ref`,
/// `long` at 1e10 cycles, straight lines in (log N, log factor) between.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LifeCurve {
    /// Cycles of the static limit.
    pub n_static: f64,
    /// Static factor.
    pub static_value: f64,
    /// Reference cycles (factor 1).
    pub n_ref: f64,
    /// Factor at 1e10 cycles.
    pub long: f64,
}

impl LifeCurve {
    /// The factor at `n` load cycles.
    pub fn at(&self, n: f64) -> f64 {
        let ln = |a: f64, b: f64| (a / b).ln();
        if n <= self.n_static {
            self.static_value
        } else if n <= self.n_ref {
            (self.n_ref / n).powf(self.static_value.ln() / ln(self.n_ref, self.n_static))
        } else if n <= 1e10 {
            (self.n_ref / n).powf((1.0 / self.long).ln() / ln(1e10, self.n_ref))
        } else {
            self.long
        }
    }
}

/// Factor of the life curves at 1e10 cycles: ISO's lower end (0.85), for
/// gears without optimum lubrication, manufacture and experience (the
/// worked examples of ISO/TR 6336-30 use it).
pub const LONG_LIFE: f64 = 0.85;

impl MaterialClass {
    /// `Z_NT` curve (pitting, no pitting permitted).
    pub fn pitting_life(&self) -> LifeCurve {
        match self {
            Self::CaseHardened | Self::ThroughHardened => LifeCurve {
                n_static: 1e5,
                static_value: 1.6,
                n_ref: 5e7,
                long: LONG_LIFE,
            },
            Self::Nitrided => LifeCurve {
                n_static: 1e5,
                static_value: 1.3,
                n_ref: 2e6,
                long: LONG_LIFE,
            },
        }
    }

    /// `Y_NT` curve (tooth root).
    pub fn root_life(&self) -> LifeCurve {
        match self {
            Self::CaseHardened => LifeCurve {
                n_static: 1e3,
                static_value: 2.5,
                n_ref: 3e6,
                long: LONG_LIFE,
            },
            Self::ThroughHardened => LifeCurve {
                n_static: 1e4,
                static_value: 2.5,
                n_ref: 3e6,
                long: LONG_LIFE,
            },
            Self::Nitrided => LifeCurve {
                n_static: 1e3,
                static_value: 1.6,
                n_ref: 3e6,
                long: LONG_LIFE,
            },
        }
    }

    /// Slip-layer thickness `rho'` (mm) of `Y_deltarelT`; a through-hardened
    /// steel's by its 0.2 % proof stress (N/mm^2), interpolated in ISO
    /// 6336-3's table.
    pub fn slip_layer(&self, proof_stress: f64) -> f64 {
        match self {
            Self::CaseHardened => 0.0030,
            Self::Nitrided => 0.1005,
            Self::ThroughHardened => {
                const T: [(f64, f64); 4] = [
                    (500.0, 0.0281),
                    (600.0, 0.0194),
                    (800.0, 0.0064),
                    (1000.0, 0.0014),
                ];
                let s = proof_stress.clamp(T[0].0, T[3].0);
                let k = T.windows(2).position(|w| s <= w[1].0).unwrap_or(2);
                let ((s0, r0), (s1, r1)) = (T[k], T[k + 1]);
                r0 + (r1 - r0) * (s - s0) / (s1 - s0)
            }
        }
    }

    /// Relative surface factor `Y_RrelT` of the root at mean roughness
    /// `rz` (um), ISO 6336-3 (1 <= Rz <= 40).
    pub fn root_surface(&self, rz: f64) -> f64 {
        match self {
            Self::CaseHardened | Self::ThroughHardened if rz < 1.0 => 1.12,
            Self::CaseHardened | Self::ThroughHardened => 1.674 - 0.529 * (rz + 1.0).powf(0.1),
            Self::Nitrided if rz < 1.0 => 1.025,
            Self::Nitrided => 4.299 - 3.259 * (rz + 1.0).powf(0.005),
        }
    }

    /// Size factor `Y_X` of the root at normal module `mn` (mm).
    pub fn root_size(&self, mn: f64) -> f64 {
        match self {
            Self::ThroughHardened if mn <= 5.0 => 1.0,
            Self::ThroughHardened if mn < 30.0 => 1.03 - 0.006 * mn,
            Self::ThroughHardened => 0.85,
            _ if mn <= 5.0 => 1.0,
            _ if mn < 25.0 => 1.05 - 0.01 * mn,
            _ => 0.8,
        }
    }

    /// Running-in allowance of a pitch or profile deviation `f` (um),
    /// ISO 6336-1: `y = 0.075 f <= 3 um` for surface-hardened steels,
    /// `160 / sigma_Hlim f` for through-hardened ones (bounded by speed).
    pub fn running_in_alpha(&self, f: f64, sigma_hlim: f64, v: f64) -> f64 {
        if self.surface_hardened() {
            (0.075 * f).min(3.0)
        } else {
            let y = 160.0 / sigma_hlim * f;
            if v > 10.0 {
                y.min(6400.0 / sigma_hlim)
            } else if v > 5.0 {
                y.min(12800.0 / sigma_hlim)
            } else {
                y
            }
        }
    }

    /// Running-in allowance of the helix `y_beta` (um), ISO 6336-1.
    pub fn running_in_beta(&self, f: f64, sigma_hlim: f64, v: f64) -> f64 {
        if self.surface_hardened() {
            (0.15 * f).min(6.0)
        } else {
            let y = 320.0 / sigma_hlim * f;
            if v > 10.0 {
                y.min(12800.0 / sigma_hlim)
            } else if v > 5.0 {
                y.min(25600.0 / sigma_hlim)
            } else {
                y
            }
        }
    }
}

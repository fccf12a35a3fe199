//! The [`Knob`]: a parameter handle resolved once from a name, which sets a
//! value on a validated [`Case`] and reads it back, and how it is written
//! to and read from result files.

use super::field::{get, set};
use super::table::{def, Family, KeyDef, Range};
use super::{Field, KnobError, OMEGA_MAX, OMEGA_MIN};
use crate::model::ModelKind;
use crate::study::case::{Case, Pair};

/// A parameter handle: what a sweep, map axis or design variable moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Knob {
    /// Mesh frequency ratio Omega.
    Omega,
    /// Pinion speed, rpm.
    Rpm,
    /// A numeric study key.
    Key(&'static KeyDef),
}

impl Knob {
    /// Resolves a parameter name for `case`: `omega`, `rpm`, `damping` (mesh
    /// damping ratio), `backlash` (half backlash, mm), `total_backlash` (um),
    /// or a numeric dotted study key.
    pub fn resolve(name: &str, case: &Case) -> Result<Knob, KnobError> {
        let physical = matches!(case.pair, Pair::Physical(_));
        let key = match name {
            "omega" => return Ok(Knob::Omega),
            "rpm" if case.rpm_per_omega().is_some() => return Ok(Knob::Rpm),
            "rpm" => return Err(KnobError::RpmWithoutScales),
            "damping" => case.model.damping_key(physical),
            "backlash" if physical => "mesh.half_backlash_mm",
            "total_backlash" if physical => "mesh.total_backlash_um",
            "backlash" | "total_backlash" => {
                return Err(KnobError::BacklashDimensionless { name: name.into() })
            }
            key if key.contains('.') => key,
            other => return Err(KnobError::UnknownParameter { name: other.into() }),
        };
        let d = def(key).ok_or_else(|| KnobError::NotNumericKey { key: key.into() })?;
        check_model(d, case.model, physical)?;
        match (d.family, physical) {
            (Family::Dimensionless, true) | (Family::Physical, false) => {
                Err(KnobError::WrongFamily {
                    key: key.into(),
                    physical_study: physical,
                })
            }
            _ if d.field == Field::GearDrawing => Err(KnobError::GearDrawing { key: key.into() }),
            _ if d.field == Field::Rating => Err(KnobError::Rating { key: key.into() }),
            _ if d.field == Field::DimUnits => Err(KnobError::UnitsOnly { key: key.into() }),
            _ => Ok(Knob::Key(d)),
        }
    }

    /// The knob of a dotted key name or `omega` / `rpm`, without a case
    /// (reading results back).
    pub fn by_name(name: &str) -> Option<Knob> {
        match name {
            "omega" => Some(Knob::Omega),
            "rpm" => Some(Knob::Rpm),
            k => def(k).map(Knob::Key),
        }
    }

    /// Short name for CSV headers and records (`omega`, `rpm` or the key).
    pub fn name(&self) -> &'static str {
        match self {
            Knob::Omega => "omega",
            Knob::Rpm => "rpm",
            Knob::Key(d) => d.key,
        }
    }

    /// Axis label with unit.
    pub fn label(&self) -> String {
        match self {
            Knob::Omega => "Omega = w_mesh / w_n".into(),
            Knob::Rpm => "pinion speed (rpm)".into(),
            Knob::Key(d) => match d.key {
                "mesh.damping_ratio" | "dimensionless.zeta_m" => "mesh damping ratio zeta_m".into(),
                "model.zeta" => "damping ratio zeta".into(),
                "model.f_e" => "excitation amplitude F_e".into(),
                "model.f_m" => "mean load F_m".into(),
                "mesh.half_backlash_mm" => "half backlash b (mm)".into(),
                "mesh.total_backlash_um" => "total backlash 2b (um)".into(),
                other => other.to_string(),
            },
        }
    }

    /// Whether the value is a speed (intervals get rpm bounds).
    pub fn is_speed(&self) -> bool {
        matches!(self, Knob::Omega | Knob::Rpm)
    }

    /// Whether the knob sets the speed: `omega`, `rpm`, or a study key
    /// that is a speed under another name (`operating.omega`,
    /// `operating.pinion_speed_rpm`).
    pub fn sets_speed(&self) -> bool {
        self.is_speed()
            || matches!(self, Knob::Key(d) if matches!(d.field, Field::Omega | Field::PinionSpeedRpm))
    }

    /// Whether the knob takes whole numbers only.
    pub fn is_whole(&self) -> bool {
        matches!(self, Knob::Key(d) if d.is_whole())
    }

    /// The accepted values of the knob itself (before derived checks).
    pub fn range(&self) -> Range {
        match self {
            Knob::Omega => Range::closed(OMEGA_MIN, OMEGA_MAX),
            Knob::Rpm => Range::open_closed(0.0, 1e7),
            Knob::Key(d) => d.range,
        }
    }

    fn what(&self) -> &'static str {
        match self {
            Knob::Omega => "mesh frequency ratio Omega",
            Knob::Rpm => "pinion speed (rpm)",
            Knob::Key(d) => d.what,
        }
    }

    /// `case` with this knob at `v`, validated: `v` in the knob's range and
    /// every derived quantity in its own. The error says why, in one line.
    pub fn apply(&self, case: &Case, v: f64) -> Result<Case, KnobError> {
        if !self.range().accepts(v) {
            return Err(KnobError::OutOfRange {
                what: self.what().into(),
                value: v,
                accepted: self.range().accepted(),
            });
        }
        let mut c = case.clone();
        set(&mut c, self, v)?;
        c.derive()?;
        Ok(c)
    }

    /// The knob's current value in `case` (through the key's alternative
    /// unit when the study states the other one).
    pub fn get(&self, case: &Case) -> Option<f64> {
        get(case, self)
    }
}

/// Refuses a key the case's model does not have: the spur pair's
/// `[model]` parameters outside a dimensionless spur-sdof study, and in a
/// spur-sdof study the helical pair's groups, its bearings and its helix
/// angle.
fn check_model(d: &KeyDef, model: ModelKind, physical: bool) -> Result<(), KnobError> {
    let wrong = |accepted: &str| {
        Err(KnobError::WrongModel {
            key: d.key.into(),
            model: model.name().into(),
            accepted: accepted.into(),
        })
    };
    match model {
        ModelKind::Helical if d.family == Family::Model => wrong(
            "the helical pair's keys (the `model.*` keys belong to the spur-sdof model)",
        ),
        ModelKind::SpurSdof if d.family == Family::Model && physical => wrong(
            "the physical keys this study gives (mesh.damping_ratio, transmission_error.amplitude_um, ...); the `model.*` keys are the dimensionless form's",
        ),
        ModelKind::SpurSdof
            if d.family == Family::Dimensionless
                || d.key.starts_with("bearings.")
                || d.field == Field::HelixAngle =>
        {
            wrong(if physical {
                "omega, rpm, damping, backlash, total_backlash or a physical key without bearings and helix (the spur pair has neither)"
            } else {
                "omega, damping, model.zeta, model.f_m, model.f_e or a [solver] / [classify] key"
            })
        }
        _ => Ok(()),
    }
}

impl serde::Serialize for Knob {
    /// `"omega"`, `"rpm"` or `{"key": "<dotted key>"}`.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            Knob::Omega => s.serialize_str("omega"),
            Knob::Rpm => s.serialize_str("rpm"),
            Knob::Key(d) => {
                let mut m = s.serialize_map(Some(1))?;
                m.serialize_entry("key", d.key)?;
                m.end()
            }
        }
    }
}

impl<'de> serde::Deserialize<'de> for Knob {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(untagged)]
        enum Repr {
            Name(String),
            Key { key: String },
        }
        let name = match Repr::deserialize(d)? {
            Repr::Name(n) => n,
            Repr::Key { key } => key,
        };
        Knob::by_name(&name)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown parameter `{name}`")))
    }
}

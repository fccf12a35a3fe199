//! # Sweep and map specifications: schema, defaults, validation
//!
//! Owns what a `[sweep]` or `[map]` section (or the equivalent command-line
//! options, fed in as overrides of the same keys) may say, its defaults, and
//! its validation against the study's case: the parameter resolves to a
//! [`Knob`], both ends of every axis are valid values of the case, whole-
//! number keys get whole grid values, a map's two axes move different
//! quantities.

use crate::grid::{linspace, logspace};
use crate::study::error::num;
use crate::study::{Case, ErrorKind, Knob, Study, StudyError};
use serde::{Deserialize, Serialize};

/// Points of a sweep axis when none are given.
pub const DEFAULT_POINTS: usize = 100;
/// Most points on one axis.
pub const MAX_POINTS: usize = 100_000;

/// Grid spacing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Spacing {
    /// Uniform.
    Lin,
    /// Geometric (both ends > 0).
    Log,
}

/// Direction of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// From `from` to `to`.
    Up,
    /// From `to` to `from`.
    Down,
    /// Both, overlaid.
    Both,
}

impl Direction {
    /// `up`, `down` or `both`.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
            Direction::Both => "both",
        }
    }
}

/// Start state of each point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Start {
    /// From the previous point's final state (run-up / run-down).
    Continue,
    /// Every point from the same initial state.
    Fresh,
}

/// One swept axis (validated).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The parameter.
    pub param: Knob,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values (>= 1).
    pub points: usize,
    /// Spacing.
    pub spacing: Spacing,
}

/// Which part of an axis is wrong.
#[derive(Debug, Clone, PartialEq)]
pub enum AxisFault {
    /// The first value.
    From(String),
    /// The last value.
    To(String),
    /// The number of points.
    Points(String),
    /// The spacing.
    Spacing(String),
}

impl Axis {
    /// Validated axis: `points` in 1..=[`MAX_POINTS`], finite ends accepted
    /// by the case, log spacing with positive ends, whole grid values for a
    /// whole-number key.
    pub fn new(
        param: Knob,
        from: f64,
        to: f64,
        points: usize,
        spacing: Spacing,
        case: &Case,
    ) -> Result<Axis, AxisFault> {
        if !(1..=MAX_POINTS).contains(&points) {
            return Err(AxisFault::Points(format!(
                "{points} points; accepted: 1 <= points <= {MAX_POINTS}"
            )));
        }
        for (v, fault) in [
            (from, AxisFault::From as fn(String) -> AxisFault),
            (to, AxisFault::To),
        ] {
            if !v.is_finite() {
                return Err(fault(format!("{} is not a finite number", num(v))));
            }
            param
                .apply(case, v)
                .map_err(|m| fault(format!("at {} = {}: {m}", param.name(), num(v))))?;
        }
        // Equal ends with several points would compute one value n times.
        if points > 1 && (to - from).abs() <= 1e-12 * from.abs().max(to.abs()).max(1e-300) {
            return Err(AxisFault::To(format!(
                "{} equals the start {}: {points} points over an empty range; accepted: a range with from != to, or points = 1",
                num(to),
                num(from)
            )));
        }
        if spacing == Spacing::Log && !(from > 0.0 && to > 0.0) {
            return Err(AxisFault::Spacing(format!(
                "log spacing needs both ends > 0, got {} .. {}",
                num(from),
                num(to)
            )));
        }
        let axis = Axis {
            param,
            from,
            to,
            points,
            spacing,
        };
        if param.is_whole() {
            if let Some(bad) = axis.values().into_iter().find(|v| v.fract() != 0.0) {
                return Err(AxisFault::Points(format!(
                    "`{}` takes whole numbers, but {points} points from {from} to {to} include {bad}; choose the number of points so that every value is whole (e.g. {})",
                    param.name(),
                    ((to - from).abs() as usize + 1).min(MAX_POINTS)
                )));
            }
        }
        Ok(axis)
    }

    /// The grid values from `from` to `to`.
    pub fn values(&self) -> Vec<f64> {
        match self.spacing {
            Spacing::Lin => linspace(self.from, self.to, self.points),
            Spacing::Log => logspace(self.from, self.to, self.points),
        }
    }
}

/// A one-parameter sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// The axis.
    pub axis: Axis,
    /// Direction(s).
    pub direction: Direction,
    /// Start of each point.
    pub start: Start,
}

/// A two-parameter stability map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapSpec {
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Third axis of a 3-D map: one x-y slice per z value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<Axis>,
    /// `fresh`: every cell from the same state; `continue`: each row is a
    /// run-up along x.
    pub start: Start,
}

/// The `[sweep]` section as written.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSweep {
    /// Parameter name.
    pub param: Option<String>,
    /// First value.
    pub from: Option<f64>,
    /// Last value.
    pub to: Option<f64>,
    /// Number of values (default [`DEFAULT_POINTS`]).
    pub points: Option<i64>,
    /// Spacing (default lin).
    pub spacing: Option<Spacing>,
    /// Direction (default up).
    pub direction: Option<Direction>,
    /// Start (default continue).
    pub start: Option<Start>,
}

/// The `[map]` section as written.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMap {
    /// Horizontal parameter.
    pub x_param: Option<String>,
    /// First x.
    pub x_from: Option<f64>,
    /// Last x.
    pub x_to: Option<f64>,
    /// Points along x (default [`DEFAULT_POINTS`]).
    pub x_points: Option<i64>,
    /// Spacing along x.
    pub x_spacing: Option<Spacing>,
    /// Vertical parameter.
    pub y_param: Option<String>,
    /// First y.
    pub y_from: Option<f64>,
    /// Last y.
    pub y_to: Option<f64>,
    /// Points along y.
    pub y_points: Option<i64>,
    /// Spacing along y.
    pub y_spacing: Option<Spacing>,
    /// Third parameter (a 3-D map).
    pub z_param: Option<String>,
    /// First z.
    pub z_from: Option<f64>,
    /// Last z.
    pub z_to: Option<f64>,
    /// Points along z.
    pub z_points: Option<i64>,
    /// Spacing along z.
    pub z_spacing: Option<Spacing>,
    /// Start (default fresh).
    pub start: Option<Start>,
}

/// Keys of one axis in a section: `(param, from, to, points, spacing)`.
struct AxisKeys<'k>([&'k str; 5]);

#[allow(clippy::too_many_arguments)]
fn axis(
    study: &Study,
    keys: AxisKeys<'_>,
    param: Option<&str>,
    from: Option<f64>,
    to: Option<f64>,
    points: Option<i64>,
    spacing: Option<Spacing>,
) -> Result<Axis, StudyError> {
    let [kp, kf, kt, kn, ks] = keys.0;
    let err = |key: &str, m: String| study.error(key, ErrorKind::Invalid(m));
    let name = param.ok_or_else(|| err(kp, "missing: name the parameter (omega, rpm, damping, backlash, total_backlash or a numeric dotted key)".into()))?;
    let knob = Knob::resolve(name, &study.case).map_err(|m| err(kp, m.to_string()))?;
    let from = from.ok_or_else(|| err(kf, "missing: give the first value".into()))?;
    let to = to.ok_or_else(|| err(kt, "missing: give the last value".into()))?;
    let n = match points {
        None => DEFAULT_POINTS,
        Some(n) if (1..=MAX_POINTS as i64).contains(&n) => n as usize,
        Some(n) => {
            return Err(study.error(
                kn,
                ErrorKind::OutOfRange {
                    what: "number of points".into(),
                    value: n.to_string(),
                    accepted: format!("whole number 1 <= value <= {MAX_POINTS}"),
                },
            ))
        }
    };
    Axis::new(
        knob,
        from,
        to,
        n,
        spacing.unwrap_or(Spacing::Lin),
        &study.case,
    )
    .map_err(|f| match f {
        AxisFault::From(m) => err(kf, m),
        AxisFault::To(m) => err(kt, m),
        AxisFault::Points(m) => err(kn, m),
        AxisFault::Spacing(m) => err(ks, m),
    })
}

impl SweepSpec {
    /// The study's `[sweep]` section, validated (None without one).
    pub fn from_study(study: &Study) -> Result<Option<SweepSpec>, StudyError> {
        let Some(r) = study.section::<RawSweep>("sweep")? else {
            return Ok(None);
        };
        let axis = axis(
            study,
            AxisKeys([
                "sweep.param",
                "sweep.from",
                "sweep.to",
                "sweep.points",
                "sweep.spacing",
            ]),
            r.param.as_deref(),
            r.from,
            r.to,
            r.points,
            r.spacing,
        )?;
        let mut axis = axis;
        if axis.from > axis.to {
            // `direction` sets the order (up: increasing values, whatever
            // the order of the ends), so the sweep is recorded as it runs:
            // from the lower end to the higher (issue 23 item 13).
            std::mem::swap(&mut axis.from, &mut axis.to);
        }
        Ok(Some(SweepSpec {
            axis,
            direction: r.direction.unwrap_or(Direction::Up),
            start: r.start.unwrap_or(Start::Continue),
        }))
    }

    /// Points computed (both directions count).
    pub fn size(&self) -> usize {
        self.axis.points
            * if self.direction == Direction::Both {
                2
            } else {
                1
            }
    }
}

impl MapSpec {
    /// The study's `[map]` section, validated (None without one).
    pub fn from_study(study: &Study) -> Result<Option<MapSpec>, StudyError> {
        let Some(r) = study.section::<RawMap>("map")? else {
            return Ok(None);
        };
        let x = axis(
            study,
            AxisKeys([
                "map.x_param",
                "map.x_from",
                "map.x_to",
                "map.x_points",
                "map.x_spacing",
            ]),
            r.x_param.as_deref(),
            r.x_from,
            r.x_to,
            r.x_points,
            r.x_spacing,
        )?;
        let y = axis(
            study,
            AxisKeys([
                "map.y_param",
                "map.y_from",
                "map.y_to",
                "map.y_points",
                "map.y_spacing",
            ]),
            r.y_param.as_deref(),
            r.y_from,
            r.y_to,
            r.y_points,
            r.y_spacing,
        )?;
        if same_quantity(&x.param, &y.param) {
            return Err(study.error(
                "map.y_param",
                ErrorKind::Invalid(format!(
                    "`{}` and `{}` move the same quantity; a map needs two different parameters",
                    x.param.name(),
                    y.param.name()
                )),
            ));
        }
        let z = if r.z_param.is_some()
            || r.z_from.is_some()
            || r.z_to.is_some()
            || r.z_points.is_some()
        {
            let z = axis(
                study,
                AxisKeys([
                    "map.z_param",
                    "map.z_from",
                    "map.z_to",
                    "map.z_points",
                    "map.z_spacing",
                ]),
                r.z_param.as_deref(),
                r.z_from,
                r.z_to,
                r.z_points,
                r.z_spacing,
            )?;
            if same_quantity(&z.param, &x.param) || same_quantity(&z.param, &y.param) {
                return Err(study.error(
                    "map.z_param",
                    ErrorKind::Invalid(format!(
                        "`{}` moves the same quantity as x or y; a 3-D map needs three different parameters",
                        z.param.name()
                    )),
                ));
            }
            Some(z)
        } else {
            None
        };
        Ok(Some(MapSpec {
            x,
            y,
            z,
            start: r.start.unwrap_or(Start::Fresh),
        }))
    }

    /// Cells computed.
    pub fn size(&self) -> usize {
        self.x.points * self.y.points * self.z.as_ref().map_or(1, |z| z.points)
    }

    /// The x-y map of one slice (the spec without z).
    pub fn slice(&self) -> MapSpec {
        MapSpec {
            z: None,
            ..self.clone()
        }
    }
}

/// Whether two knobs set the same quantity (Omega and rpm, half and total
/// backlash, torque and force, phase in deg and rad, or the same key).
pub fn same_quantity(a: &Knob, b: &Knob) -> bool {
    let group = |k: &Knob| -> String {
        match k.name() {
            "omega" | "rpm" | "operating.omega" | "operating.pinion_speed_rpm" => "speed".into(),
            "mesh.half_backlash_mm" | "mesh.total_backlash_um" => "backlash".into(),
            "load.pinion_torque_nm" | "load.tangential_force_n" => "load".into(),
            "transmission_error.phase_deg" | "transmission_error.phase_rad" => "phase".into(),
            other => other.to_string(),
        }
    };
    group(a) == group(b)
}

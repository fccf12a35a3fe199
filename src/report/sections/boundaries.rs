//! The design boundaries section and findings: the curves a boundary
//! study traced in two parameters, their codimension-two points, and the
//! boundary figure (`gearchaos boundaries`).

use crate::report::content::Content;
use crate::report::format::{rpm, sig};
use crate::report::render::{Block, Section};
use crate::report::{Findings, Part, ResultSet};
use crate::results::boundaries::{BoundariesReport, BoundaryRow};
use crate::results::{read_csv, read_json, ParameterRecord, ReadError};
use std::any::Any;
use std::path::Path;

/// `boundaries.json` and `boundaries.csv` of a boundary study (both read:
/// a damaged boundaries.csv is an input error).
#[derive(Debug, Clone)]
pub struct BoundariesResults(pub BoundariesReport, pub Vec<BoundaryRow>);

impl Content for BoundariesResults {
    fn study(&self) -> &str {
        &self.0.study
    }
    fn parameters(&self) -> &ParameterRecord {
        &self.0.parameters
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

impl BoundariesResults {
    /// Reads a `boundaries` folder.
    pub fn read(dir: &Path) -> Result<Option<Box<dyn Content>>, ReadError> {
        let f = dir.join("boundaries.json");
        if !f.is_file() {
            return Ok(None);
        }
        Ok(Some(Box::new(BoundariesResults(
            read_json(&f)?,
            read_csv(&dir.join("boundaries.csv"))?,
        ))))
    }
}

/// A boundary study's part of the report.
pub static BOUNDARIES: Part = Part {
    kind: "boundaries",
    read: BoundariesResults::read,
    sections: |dir, sets| {
        section(dir, sets)
            .map(|s| vec![(75, s)])
            .unwrap_or_default()
    },
    findings,
};

/// The curves over a stability map of the same pair on the same axes in
/// the same report (its cells' classes beneath), written into
/// `dir/report_points/`.
fn overlay(
    dir: &Path,
    set: &ResultSet,
    b: &BoundariesReport,
    rows: &[BoundaryRow],
    sets: &[ResultSet],
) -> Option<std::path::PathBuf> {
    use crate::report::content::MapResults;
    let (map_set, map) = sets.iter().find_map(|s| {
        let m = s.get::<MapResults>()?;
        let spec = &m.summary.map;
        (spec.z.is_none()
            && spec.x.param.name() == b.spec.param.name()
            && spec.y.param.name() == b.spec.second.name()
            && s.parameters().dimensionless == set.parameters().dimensionless)
            .then_some((s, m))
    })?;
    let cells: Vec<(f64, f64, String)> = map
        .cells
        .iter()
        .map(|c| (c.x, c.y, c.point.class.to_string()))
        .collect();
    let title = format!("{} over the stability map {}", b.study, map.summary.study);
    let per_rpm = set
        .parameters()
        .dimensionless
        .scale
        .as_ref()
        .map(|s| s.rpm_per_omega());
    let axis = crate::results::axes::XAxis::of(&b.spec.param, per_rpm);
    let fig = crate::results::boundaries::boundary_figure(&title, b, rows, &axis, &cells);
    let out = dir.join("report_points");
    std::fs::create_dir_all(&out).ok()?;
    let stem = out.join(format!("{}-over-{}", b.study, map_set.study()).replace(['/', ' '], "_"));
    crate::plot::write_figure(&stem, &fig).ok()?;
    Some(stem.with_extension("svg"))
}

/// Where a point of the plane is, in the study's words.
fn place(b: &BoundariesReport, first: f64, second: f64, rpm_at: Option<f64>) -> String {
    let speed = match rpm_at {
        Some(r) if b.spec.param.is_speed() => format!("{} rpm", rpm(r)),
        _ => format!("{} = {}", b.spec.param.name(), sig(first, 6)),
    };
    format!("{speed}, {} = {}", b.spec.second.name(), sig(second, 6))
}

fn section(dir: &Path, sets: &[ResultSet]) -> Option<Section> {
    let studies: Vec<(&ResultSet, &BoundariesReport, &[BoundaryRow])> = sets
        .iter()
        .filter_map(|s| {
            s.get::<BoundariesResults>()
                .map(|c| (s, &c.0, c.1.as_slice()))
        })
        .collect();
    if studies.is_empty() {
        return None;
    }
    let mut blocks = vec![];
    for (set, b, points) in studies {
        blocks.push(Block::Para(format!(
            "{}: {} curve(s) of special points traced in {} = {} .. {} and {} = {} .. {} from the {} special point(s) of the one-parameter continuation at {} = {} (minimally augmented systems, Newton by pseudo-arclength; every curve point is an exact special point of the model on its own grid).",
            if set.rel == "." {
                b.study.clone()
            } else {
                format!("{} ({})", b.study, set.rel)
            },
            b.curves.len(),
            b.spec.param.name(),
            sig(b.spec.from, 4),
            sig(b.spec.to, 4),
            b.spec.second.name(),
            sig(b.spec.second_from, 4),
            sig(b.spec.second_to, 4),
            b.continuation.bifurcations.len(),
            b.spec.second.name(),
            sig(b.spec.second_at, 4),
        )));
        let rows = b
            .curves
            .iter()
            .map(|c| {
                (
                    vec![
                        c.id.to_string(),
                        c.kind.name().to_string(),
                        c.period.to_string(),
                        sig(c.start, 6),
                        format!(
                            "{} .. {}",
                            sig(c.first_range[0], 6),
                            sig(c.first_range[1], 6)
                        ),
                        format!(
                            "{} .. {}",
                            sig(c.second_range[0], 6),
                            sig(c.second_range[1], 6)
                        ),
                        c.points.to_string(),
                        c.end.to_string(),
                    ],
                    vec![("data-kind".into(), c.kind.name().to_string())],
                )
            })
            .collect();
        blocks.push(Block::Table {
            header: [
                "curve",
                "kind",
                "period",
                &format!("start ({})", b.spec.param.name()),
                &b.first_label,
                &b.second_label,
                "points",
                "end",
            ]
            .map(String::from)
            .to_vec(),
            rows,
            row_class: "boundary-curve".into(),
        });
        if !b.codim2.is_empty() {
            blocks.push(Block::Bullets(
                b.codim2
                    .iter()
                    .map(|c| {
                        format!(
                            "{} at {} (curve {}{}): {}.",
                            c.name,
                            place(b, c.first, c.second, c.rpm),
                            c.curve,
                            if c.located { "" } else { ", not located" },
                            c.meaning
                        )
                    })
                    .collect(),
            ));
        }
        if !b.notes.is_empty() {
            blocks.push(Block::Bullets(
                b.notes.iter().map(|n| format!("note: {n}")).collect(),
            ));
        }
        let (fig, over) = match overlay(dir, set, b, points, sets) {
            Some(f) => (
                f,
                " over the stability map of the same axes (its classes in pale colours)",
            ),
            None => (set.dir.join("boundaries.svg"), ""),
        };
        if fig.is_file() && !b.curves.is_empty() {
            blocks.push(Block::Figure {
                svg: fig,
                caption: format!("Design boundaries{over}: fold curves red (between two folds two orbits coexist and the motion jumps), period-doubling curves blue, Neimark-Sacker curves green, grazing curves black dashed (contact loss begins); codimension-two points labelled; the dotted grey line is where the one-parameter continuation ran."),
            });
        }
    }
    Some(Section {
        id: "boundaries".into(),
        title: "Design boundaries".into(),
        blocks,
    })
}

/// What a boundary study says: where each cusp ends a hysteresis, and how
/// far each curve moves over the second parameter's range.
fn findings(set: &ResultSet, sets: &[ResultSet]) -> Option<Findings> {
    let BoundariesResults(b, rows) = set.get::<BoundariesResults>()?;
    let mut items: Vec<String> = crate::report::findings::boundary_statements(sets)
        .into_iter()
        .filter(|s| s.contains(&format!("design boundaries, {}", b.study)))
        .collect();
    for c in b.codim2.iter().filter(|c| c.located) {
        items.push(format!(
            "{} at {}: {}.",
            c.name,
            place(b, c.first, c.second, c.rpm),
            c.meaning
        ));
    }
    for c in &b.curves {
        let pts: Vec<&BoundaryRow> = rows.iter().filter(|r| r.curve == c.id).collect();
        let (Some(lo), Some(hi)) = (
            pts.iter().min_by(|x, y| x.second.total_cmp(&y.second)),
            pts.iter().max_by(|x, y| x.second.total_cmp(&y.second)),
        ) else {
            continue;
        };
        if (hi.second - lo.second).abs() <= 0.0 {
            continue;
        }
        items.push(format!(
            "The {} curve {} runs from {} to {}.",
            c.kind.name(),
            c.id,
            place(b, lo.first, lo.second, lo.rpm),
            place(b, hi.first, hi.second, hi.rpm)
        ));
    }
    Some(Findings {
        rank: 3,
        title: format!("Design boundaries ({}):", set.study()),
        items,
    })
}

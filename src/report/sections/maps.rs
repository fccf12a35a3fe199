//! The stability maps section: the periodic share and the figures of every
//! map (the slices of a 3-D map together).

use crate::plot::{
    cell_edges, sequential, write_heatmap, ColourBar, ColourScale, HeatMap, Mark, Note, Series,
};
use crate::report::content::MapResults;
use crate::report::findings::{load_limit, map_shares};
use crate::report::format::sig;
use crate::report::render::{Block, Section};
use crate::report::ResultSet;
use crate::results::axes::XAxis;
use std::path::{Path, PathBuf};

/// The stability maps.
pub(in crate::report) fn maps(dir: &Path, sets: &[ResultSet]) -> Option<Section> {
    let maps: Vec<&ResultSet> = sets
        .iter()
        .filter(|s| s.get::<MapResults>().is_some())
        .collect();
    if maps.is_empty() {
        return None;
    }
    let limit = load_limit(sets);
    let mut blocks = vec![];
    // Slices of 3-D maps: one paragraph with every slice's periodic share
    // and the figure grids of the slices, per 3-D map.
    let mut done3d: Vec<std::path::PathBuf> = vec![];
    for set in &maps {
        let Some(parent) = set.dir.parent() else {
            continue;
        };
        let Ok(m3) = crate::results::read_json::<crate::results::sweep::Map3dSummary>(
            &parent.join("map3d.json"),
        ) else {
            continue;
        };
        if done3d.iter().any(|d| d == parent) {
            continue;
        }
        done3d.push(parent.to_path_buf());
        let z = m3
            .map
            .z
            .as_ref()
            .map(|z| z.param.label())
            .unwrap_or_default();
        let shares: Vec<String> = m3
            .slices
            .iter()
            .map(|sl| {
                format!(
                    "{} = {}: {:.0} %",
                    z,
                    sig(sl.z, 4),
                    100.0 * sl.periodic_fraction
                )
            })
            .collect();
        blocks.push(Block::Para(format!(
            "3-D map {} ({} x {} x {} cells): periodic share per slice — {}.",
            m3.study,
            m3.map.x.points,
            m3.map.y.points,
            m3.slices.len(),
            shares.join("; ")
        )));
        let grids: Vec<Block> = [
            ("map3d_class.svg", "motion class"),
            (
                "map3d_lle.svg",
                "largest Lyapunov exponent, one colour scale over the slices",
            ),
            (
                "map3d_dynamic_factor.svg",
                "dynamic factor, one colour scale over the slices",
            ),
        ]
        .into_iter()
        .map(|(f, c)| (parent.join(f), c))
        .filter(|(p, _)| p.is_file())
        .map(|(svg, c)| Block::Figure {
            svg,
            caption: format!("3-D map {}, one panel per {z} slice: {c}.", m3.study),
        })
        .collect();
        if grids.is_empty() {
            // Results written before the figure grids: the slices' own maps.
            let figs: Vec<(std::path::PathBuf, String)> = m3
                .slices
                .iter()
                .map(|sl| {
                    (
                        parent.join(&sl.folder).join("map_class.svg"),
                        format!("{z} = {}", sig(sl.z, 4)),
                    )
                })
                .filter(|(p, _)| p.is_file())
                .collect();
            if !figs.is_empty() {
                blocks.push(Block::Row(figs));
            }
        }
        blocks.extend(grids);
    }
    for set in maps {
        let Some(MapResults { summary, .. }) = set.get::<MapResults>() else {
            continue;
        };
        if set
            .dir
            .parent()
            .is_some_and(|p| done3d.iter().any(|d| d == p))
        {
            continue;
        }
        let (periodic, _, _, total) = map_shares(&summary.class_counts);
        // A report of the map's own folder has the relative path ".".
        let name = if set.rel == "." || set.rel.is_empty() {
            summary.study.clone()
        } else {
            set.rel.clone()
        };
        blocks.push(Block::Para(format!(
            "{}: {:.0} % of the {} cells periodic.",
            name,
            100.0 * periodic / total.max(1.0),
            total
        )));
        let figures = [
            ("map_class.svg", "motion class"),
            ("map_lle.svg", "largest Lyapunov exponent"),
        ]
        .map(|(f, c)| (f, format!("Stability map: {c}.")));
        blocks.extend(Block::figures_in(&set.dir, &figures));
        let m = set.get::<MapResults>().expect("a map");
        match decision_map(dir, set, m, limit) {
            Some((svg, caption)) => blocks.push(Block::Figure { svg, caption }),
            None => blocks.extend(Block::figures_in(
                &set.dir,
                &[(
                    "map_dynamic_factor.svg",
                    "Stability map: dynamic factor.".into(),
                )],
            )),
        }
    }
    Some(Section {
        id: "maps".into(),
        title: "Stability maps".into(),
        blocks,
    })
}

/// The colour scale of the decision map ends at this multiple of the load
/// limit: above it every cell fails by far, and a scale to the map's
/// largest dynamic factor (28 in the seed's map) would squeeze the decision
/// range (1 to the limit) into its first few colours.
const SCALE_LIMITS: f64 = 2.5;

/// The map's dynamic factor drawn for the decision: its colour scale from
/// the least dynamic factor to `SCALE_LIMITS` times the report's load limit
/// (higher cells in the top colour), and a black contour around the cells
/// over the limit (or over the ISO 6336 rating's allowable dynamic factor,
/// where the cell is rated). Written to `report_points/`; None when the
/// map has no computed cell or its grid is not whole.
fn decision_map(
    dir: &Path,
    set: &ResultSet,
    m: &MapResults,
    limit: f64,
) -> Option<(PathBuf, String)> {
    let spec = &m.summary.map;
    let (nx, ny) = (spec.x.points, spec.y.points);
    if nx == 0 || ny == 0 || m.cells.len() != nx * ny {
        return None;
    }
    let per = m
        .summary
        .parameters
        .dimensionless
        .scale
        .as_ref()
        .map(|s| s.rpm_per_omega());
    let (xa, ya) = (XAxis::of(&spec.x.param, per), XAxis::of(&spec.y.param, per));
    let df: Vec<Option<f64>> = m.cells.iter().map(|c| c.point.dynamic_factor).collect();
    let lo = df.iter().flatten().copied().fold(f64::INFINITY, f64::min);
    let hi_data = df.iter().flatten().copied().fold(0.0, f64::max);
    if !lo.is_finite() {
        return None;
    }
    let hi = hi_data.min(SCALE_LIMITS * limit).max(lo + 1e-9);
    let fails = |k: usize| {
        let p = &m.cells[k].point;
        p.dynamic_factor
            .is_some_and(|d| d > limit || p.allowable_dynamic_factor.is_some_and(|a| d > a))
    };
    let x: Vec<f64> = (0..nx).map(|i| xa.at(m.cells[i].x)).collect();
    let y: Vec<f64> = (0..ny).map(|j| ya.at(m.cells[j * nx].y)).collect();
    let (ex, ey) = (cell_edges(&x), cell_edges(&y));
    let mut lines = vec![];
    let mut segment = |a: (f64, f64), b: (f64, f64)| {
        lines.push(Series {
            label: String::new(),
            points: vec![a, b],
            color: (0, 0, 0),
            mark: Mark::Line(2),
        })
    };
    for j in 0..ny {
        for i in 0..nx {
            let f = fails(j * nx + i);
            if i + 1 < nx && f != fails(j * nx + i + 1) {
                segment((ex[i + 1], ey[j]), (ex[i + 1], ey[j + 1]));
            }
            if j + 1 < ny && f != fails((j + 1) * nx + i) {
                segment((ex[i], ey[j + 1]), (ex[i + 1], ey[j + 1]));
            }
        }
    }
    let rated = m
        .cells
        .iter()
        .any(|c| c.point.allowable_dynamic_factor.is_some());
    let what = if rated {
        format!("dynamic factor {} or the ISO 6336 allowable", sig(limit, 3))
    } else {
        format!("dynamic factor {}", sig(limit, 3))
    };
    let heat = HeatMap {
        title: format!(
            "{} — dynamic factor against the load limit",
            m.summary.study
        ),
        x_label: xa.label.clone(),
        y_label: ya.label.clone(),
        cells: (0..ny)
            .map(|j| {
                (0..nx)
                    .map(|i| df[j * nx + i].map(|d| sequential(d.min(hi), lo, hi)))
                    .collect()
            })
            .collect(),
        x,
        y,
        legend: vec![],
        colour_bar: Some(ColourBar {
            label: if hi_data > hi {
                format!("dynamic factor (≥ {})", sig(hi, 3))
            } else {
                "dynamic factor".into()
            },
            lo,
            hi,
            scale: ColourScale::Sequential,
        }),
        lines,
        notes: Vec::<Note>::new(),
        overlay: vec![],
        highlight: None,
        top: xa.top,
    };
    let out = dir.join("report_points");
    std::fs::create_dir_all(&out).ok()?;
    let stem = out.join(format!("{}-dynamic-factor", set.study()).replace(['/', ' '], "_"));
    write_heatmap(&stem, &heat, (1100, 800)).ok()?;
    let failing = (0..nx * ny).filter(|&k| fails(k)).count();
    Some((
        stem.with_extension("svg"),
        format!(
            "Stability map: dynamic factor against the report's load limit. Black contour: the edge of the {failing} of {} cells over {what}; colours from {} to {} ({} times the limit{}).",
            nx * ny,
            sig(lo, 3),
            sig(hi, 3),
            sig(SCALE_LIMITS, 2),
            if hi_data > hi {
                format!(", the map's largest {} in the top colour", sig(hi_data, 3))
            } else {
                String::new()
            }
        ),
    ))
}

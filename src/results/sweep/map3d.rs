//! The result files of a 3-D map: `map3d.json` (its slices), the figure
//! grids of every z slice on one colour scale, and the 3-D `map.csv`.

use super::map::{map_figures_on, MapCell, MapScales};
use crate::plot::HeatMap;
use crate::results::{CsvRow, OutputError, ParameterRecord};
use crate::study::Study;
use crate::sweep::{MapResult, MapSpec};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// One z slice of a 3-D map in `map3d.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SliceSummary {
    /// Slice index.
    pub index: usize,
    /// Its z value.
    pub z: f64,
    /// Its folder (a complete x-y map).
    pub folder: String,
    /// Share of its cells that are periodic.
    pub periodic_fraction: f64,
    /// Cells per class.
    pub class_counts: BTreeMap<String, usize>,
}

/// `map3d.json`: the axes, the slices, the class counts over all of them.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Map3dSummary {
    /// Study name.
    pub study: String,
    /// The axes (with z).
    pub map: MapSpec,
    /// Cells per class over every slice.
    pub class_counts: BTreeMap<String, usize>,
    /// Every slice.
    pub slices: Vec<SliceSummary>,
    /// Parameters of the base study.
    pub parameters: ParameterRecord,
}

/// The figure grids of a 3-D map in `dir`: `map3d_class`, `map3d_lle` and
/// `map3d_dynamic_factor` (SVG and PNG), one panel per z slice, the LLE and
/// dynamic factor on one colour scale over every slice so that the slices
/// compare. `slices`: each slice's z value, study and map.
pub fn write_map3d_figures(
    dir: &Path,
    study: &Study,
    spec: &MapSpec,
    slices: &[(f64, &Study, &MapResult)],
) -> Result<(), OutputError> {
    let Some(z) = &spec.z else {
        return Ok(());
    };
    let scales = MapScales::of(slices.iter().flat_map(|s| s.2.cells.iter().flatten()));
    let slice = spec.slice();
    let mut grids: Vec<(String, Vec<HeatMap>)> = vec![];
    for (zv, sk, m) in slices {
        for (k, (stem, mut h)) in map_figures_on(sk, &slice, m, scales)
            .into_iter()
            .enumerate()
        {
            h.title = format!("{} = {}", z.param.label(), short(*zv));
            if grids.len() <= k {
                grids.push((stem.replace("map_", "map3d_"), vec![]));
            }
            grids[k].1.push(h);
        }
    }
    let what = [
        "motion class",
        "largest Lyapunov exponent (per tau, one scale)",
        "dynamic factor (one scale)",
    ];
    for ((stem, maps), what) in grids.iter().zip(what) {
        let p = dir.join(stem);
        let cols = if maps.len() <= 4 {
            maps.len()
        } else {
            maps.len().div_ceil(2).min(4)
        };
        crate::plot::write_heatmap_grid(
            &p,
            &format!("{} — {what} per slice", study.name),
            maps,
            cols,
            (620, 440),
        )
        .map_err(|e| OutputError {
            path: p.display().to_string(),
            message: e.to_string(),
        })?;
    }
    Ok(())
}

/// `v` to 4 significant digits, trailing zeros dropped (a panel title).
fn short(v: f64) -> String {
    let t = format!("{:.*e}", 3, v);
    t.parse::<f64>().map_or(t, |x| format!("{x}"))
}

/// The `map.csv` of a 3-D map: `z` then the columns of a 2-D map's cells.
pub fn map3d_csv(tables: &[(f64, Vec<MapCell>)]) -> String {
    let mut s = format!("z,{}\n", MapCell::header());
    for (z, cells) in tables {
        for c in cells {
            s.push_str(&format!("{z:.9e},{}\n", c.to_csv()));
        }
    }
    s
}

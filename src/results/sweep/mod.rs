//! Result files of sweeps (`points.csv`, `bifurcation.csv`, `summary.json`,
//! the bifurcation / LLE figure) and maps (`map.csv`, `summary.json`, heat maps
//! of class, LLE and dynamic factor).
//!
//! In parts: `classes` (class colours and legend order), `columns` (the
//! per-point columns `points.csv` and `map.csv` share, failed points, the
//! ISO K_v of a drawing), `points` (the records and files of a sweep),
//! `figures` (the bifurcation / LLE and dynamic-factor figures of a sweep),
//! `map` (the records, heat maps and files of a 2-D map) and `map3d` (a 3-D
//! map's slices, figure grids and `map.csv`).

mod classes;
mod columns;
mod figures;
mod map;
mod map3d;
mod points;
mod rating;

pub use classes::{class_colour, legend_of};
pub use columns::{kv_model, point_header, FailedPoint, PointColumns, POINT_COLUMNS};
pub use figures::{bifurcation_figure, dynamic_factor_figure, rating_figure, BIFURCATION_POINTS};
pub use map::{
    map_cells, map_csv, map_figures, map_figures_on, write_map, MapCell, MapRating, MapScales,
    MapSummary,
};
pub use map3d::{map3d_csv, write_map3d_figures, Map3dSummary, SliceSummary};
pub use points::{
    bifurcation_csv, bifurcation_rows, handover_rows, point_rows, points_csv, write_sweep,
    BifurcationRow, HandoverRow, PointRow, SweepSummary,
};
pub use rating::{DirectionRating, FailingRange, SweepRating};

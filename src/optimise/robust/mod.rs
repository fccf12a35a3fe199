//! # Robust design: tolerance bands, uncertain parameters, coexisting attractors
//!
//! Owns the robust form of the design question: which *band* of a design
//! variable (its centre searched, its width the manufacturing tolerance)
//! keeps a *required* speed window in stable periodic motion within the
//! load limit for every value of the uncertain parameters and from every
//! start tried, and how wide is the stable speed window around it.
//!
//! ## Judging a design
//! A design is a centre (and, when bounded, a width) for each band variable
//! and a value for each plain variable. It is judged on *scenarios*: every
//! combination of
//! * band samples: `band_samples` equally spaced values across each band
//!   (its ends, and the centre for 3 or more), and
//! * uncertain values: the worst-case grid (the ends of every range, the
//!   bounds of a normal distribution, every listed value; all combinations)
//!   plus `uncertain_samples` Latin-hypercube samples (seeded), drawn from
//!   the distribution (uniform, truncated normal, or the listed values).
//!
//! For each scenario the pair runs over a speed grid (`scan_speeds` speeds
//! across `speed_range_rpm`, plus the required window's ends) from several
//! starts: the static equilibrium, the kicked equilibrium for every
//! `kicks`, `random_starts` seeded random states per speed (the basin box
//! of `sweep::basins`), and continuation both ways ([`Continuation`]):
//! by default from the neighbouring speeds (each speed started from the
//! attractor its lower and its upper grid neighbour reached from
//! equilibrium, so a coexisting attractor one speed step away is seen), or
//! as whole run-up and run-down paths along the grid (a machine that runs
//! through the entire scanned range). A start is *good* when it ends periodic within the
//! load limit. A speed is *stable* when, in every scenario, the share of
//! bad starts is at most `max_bad_basin` (default 0: every start good).
//!
//! ## What is preferred
//! Among designs whose required window is stable at every grid speed: the
//! widest contiguous stable speed window containing it, then the largest
//! margin (distance from the required window to the nearest unstable speed,
//! the smaller side), then the lowest worst-case dynamic factor over the
//! window — exactly in that order, no level traded against another, with
//! the tie tolerances [`WINDOW_TIE`] (of the scanned range, for width and
//! margin) and [`DYNAMIC_FACTOR_TIE`]. The search minimises one cost that
//! encodes this order ([`robust_cost`]); every evaluated design is kept, and the designs not
//! dominated in (window width, worst-case dynamic factor, band centre) form
//! the Pareto set (smaller band centres preferred: less backlash, less
//! impact energy and positioning error).
//!
//! The generic part ([`band_points`], [`scenarios`], [`WorstCase`]) works
//! on any cost function of the variables; a synthetic objective in the tests
//! uses it as the gear pair does.
//!
//! ## Files
//! * `spec`: the settings (bands, uncertain parameters, starts, [`RobustSpec`]);
//! * `generic`: band samples, scenario grids and [`WorstCase`];
//! * `plan`: a design's scenarios, speed grid and starts ([`RobustPlan`]),
//!   running one scenario ([`run_scenario`]), [`CertifyTask`];
//! * `checks`: a plan's checks run only where the score reads them
//!   ([`Outcomes`]);
//! * `score`: the score of a design from its outcomes ([`score_runs`],
//!   [`speed_verdicts`], [`RobustScore`]);
//! * `edge`: a window's ends located by bisection ([`locate_edge`]) and
//!   what each lever does to the failure speed ([`levers`]);
//! * `pareto`: the Pareto set ([`pareto`]);
//! * `search`: [`evaluate_robust`], [`RobustObjective`], [`search_robust`],
//!   [`band_margins`].

mod checks;
mod edge;
mod generic;
mod origin;
mod pareto;
mod plan;
mod score;
mod search;
mod spec;

pub use checks::Outcomes;
pub use edge::{
    levers, locate_edge, window_edges, EdgeBasin, LeverEffect, LocatedEdge, Side,
    EDGE_TOLERANCE_RPM, PROBE_KEYS, PROBE_SHARE,
};
pub use generic::{
    band_points, combinations, scenarios, search_worst, WorstCase, WorstFound, WORST_STEPS,
};
pub use origin::{orbit_origin, OrbitOrigin};
pub use pareto::pareto;
pub use plan::{
    design_scenarios, run_scenario, scenario_case, speed_grid, CertifyTask, RobustDesign,
    RobustPlan, Scenario,
};
pub use score::{
    robust_cost, score_runs, speed_verdicts, weighted_cost, RobustFailure, RobustScore,
    DYNAMIC_FACTOR_TIE, VIOLATION_TIE, WINDOW_TIE,
};
pub use search::{
    band_margins, evaluate_robust, robust_design, robust_dims, robust_settings, search_robust,
    search_worst_case, BandMargin, RobustObjective, Stopping, WorstCaseSearch, MIN_GENERATIONS,
};
pub use spec::{
    normal_cdf, normal_quantile, Band, Continuation, Distribution, RobustSpec, Starts, Uncertain,
};

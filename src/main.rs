//! The `gearchaos` command line: parses, calls the library, prints.
use anyhow::Context as _;
use clap::{Parser, Subcommand};
use gearchaos::analysis::analyse_point;
use gearchaos::optimise::{search_designs, verify, window_evaluations, windows, OptimiseSpec};
use gearchaos::output::optimise::write_optimise;
use gearchaos::output::sweep::{write_map, write_sweep};
use gearchaos::output::{write_point, PointSummary};
use gearchaos::params;
use gearchaos::report::write_report;
use gearchaos::study::{AnalysisKind, Study, StudyError, Suite};
use gearchaos::sweep::{
    map, sweep, sweep_size, Axis, Direction, MapSpec, Param, Spacing, Start, SweepSpec,
};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "gearchaos",
    version,
    about = "Periodic, quasi-periodic or chaotic? Nonlinear dynamics of a helical gear pair with backlash"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args)]
struct Common {
    /// Study file (TOML).
    study: PathBuf,
    /// Override a study key by dotted path, e.g. `--set mesh.damping_ratio=0.05`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Physical and dimensionless parameters of a study.
    Params {
        #[command(flatten)]
        common: Common,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Sweep one parameter: bifurcation diagram, LLE curve, regime intervals.
    Sweep {
        #[command(flatten)]
        common: Common,
        /// Parameter: omega, rpm, damping, backlash (half, mm) or a dotted study key.
        #[arg(long)]
        param: Option<String>,
        /// First value.
        #[arg(long, allow_negative_numbers = true)]
        from: Option<f64>,
        /// Last value.
        #[arg(long, allow_negative_numbers = true)]
        to: Option<f64>,
        /// Number of values.
        #[arg(long)]
        points: Option<usize>,
        /// Grid spacing.
        #[arg(long, value_enum)]
        spacing: Option<SpacingArg>,
        /// Sweep direction.
        #[arg(long, value_enum)]
        direction: Option<DirectionArg>,
        /// Start of each point: from the previous point (run-up) or fresh.
        #[arg(long, value_enum)]
        start: Option<StartArg>,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Two-parameter stability map (e.g. Omega x backlash).
    Map {
        #[command(flatten)]
        common: Common,
        /// Horizontal axis NAME:FROM:TO:POINTS (e.g. omega:0.1:1.6:60).
        #[arg(long)]
        x: Option<String>,
        /// Vertical axis NAME:FROM:TO:POINTS (e.g. backlash:0.01:0.2:20).
        #[arg(long)]
        y: Option<String>,
        /// `fresh` (default) or `continue` (each row a run-up along x).
        #[arg(long, value_enum)]
        start: Option<StartArg>,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Optimise backlash, damping (any declared keys) and the speed window; report stable windows.
    Optimise {
        #[command(flatten)]
        common: Common,
        /// Distinct design evaluations (overrides optimise.budget).
        #[arg(long)]
        budget: Option<usize>,
        /// Seed of the search (overrides optimise.seed).
        #[arg(long)]
        seed: Option<u64>,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Write report.html and report.md from the results in DIR (and its sub-folders).
    Report {
        /// Results folder.
        dir: PathBuf,
    },
    /// Run whatever the study declares (`analysis.kind`: simulate, sweep, map, optimise).
    Run {
        #[command(flatten)]
        common: Common,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Simulate one operating point: motion class, LLE, dynamic load, files and plots.
    Simulate {
        #[command(flatten)]
        common: Common,
        /// Mesh frequency ratio Omega = w_h / w_n (overrides the study).
        #[arg(long, allow_negative_numbers = true)]
        omega: Option<f64>,
        /// Pinion speed in rpm (overrides the study).
        #[arg(long, allow_negative_numbers = true)]
        rpm: Option<f64>,
        /// Output folder (default: results/<study name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the summary JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

#[derive(clap::Args)]
struct OutArgs {
    /// Output folder (default: results/<study name>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum SpacingArg {
    Lin,
    Log,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum DirectionArg {
    Up,
    Down,
    Both,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum StartArg {
    Continue,
    Fresh,
}

impl From<StartArg> for Start {
    fn from(s: StartArg) -> Start {
        match s {
            StartArg::Continue => Start::Continue,
            StartArg::Fresh => Start::Fresh,
        }
    }
}

fn cli_err(key: &str, message: impl std::fmt::Display) -> StudyError {
    StudyError {
        file: "<command line>".into(),
        key: Some(key.into()),
        message: format!("option `{key}`: {message}"),
    }
}

fn progress(n: usize, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(n as u64);
    pb.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} points  {per_sec}  elapsed {elapsed}  ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb
}

#[allow(clippy::too_many_arguments)]
fn sweep_spec(
    study: &Study,
    param: Option<String>,
    from: Option<f64>,
    to: Option<f64>,
    points: Option<usize>,
    spacing: Option<SpacingArg>,
    direction: Option<DirectionArg>,
    start: Option<StartArg>,
) -> Result<SweepSpec, StudyError> {
    let base = study.sweep.clone();
    let axis = match (&param, &base) {
        (None, Some(b))
            if from.is_none() && to.is_none() && points.is_none() && spacing.is_none() =>
        {
            b.axis.clone()
        }
        _ => {
            let name = param
                .or_else(|| base.as_ref().map(|b| b.axis.param.name()))
                .ok_or_else(|| cli_err("--param", "no parameter: give --param (omega, rpm, damping, backlash or a dotted key), or a [sweep] section in the study"))?;
            let p = Param::parse(&name, study).map_err(|m| cli_err("--param", m))?;
            let b = base.as_ref().map(|b| &b.axis);
            let from = from
                .or(b.map(|a| a.from))
                .ok_or_else(|| cli_err("--from", "missing first value"))?;
            let to = to
                .or(b.map(|a| a.to))
                .ok_or_else(|| cli_err("--to", "missing last value"))?;
            let points = points.or(b.map(|a| a.points)).unwrap_or(100);
            let spacing = match spacing {
                Some(SpacingArg::Log) => Spacing::Log,
                Some(SpacingArg::Lin) => Spacing::Lin,
                None => b.map_or(Spacing::Lin, |a| a.spacing),
            };
            Axis::new(p, from, to, points, spacing, study).map_err(|m| cli_err("--from", m))?
        }
    };
    let direction = match direction {
        Some(DirectionArg::Up) => Direction::Up,
        Some(DirectionArg::Down) => Direction::Down,
        Some(DirectionArg::Both) => Direction::Both,
        None => base.as_ref().map_or(Direction::Up, |b| b.direction),
    };
    let start = start
        .map(Start::from)
        .or(base.as_ref().map(|b| b.start))
        .unwrap_or(Start::Continue);
    Ok(SweepSpec {
        axis,
        direction,
        start,
    })
}

fn map_axis(study: &Study, key: &str, spec: &str) -> Result<Axis, StudyError> {
    let parts: Vec<&str> = spec.split(':').collect();
    let bad = || {
        cli_err(
            key,
            format!("`{spec}` must be NAME:FROM:TO:POINTS, e.g. omega:0.1:1.6:60"),
        )
    };
    if parts.len() != 4 {
        return Err(bad());
    }
    let p = Param::parse(parts[0], study).map_err(|m| cli_err(key, m))?;
    let from: f64 = parts[1].parse().map_err(|_| bad())?;
    let to: f64 = parts[2].parse().map_err(|_| bad())?;
    let n: usize = parts[3].parse().map_err(|_| bad())?;
    Axis::new(p, from, to, n, Spacing::Lin, study).map_err(|m| cli_err(key, m))
}

fn map_spec(
    study: &Study,
    x: Option<String>,
    y: Option<String>,
    start: Option<StartArg>,
) -> Result<MapSpec, StudyError> {
    let base = study.map.clone();
    let x = match x {
        Some(s) => map_axis(study, "--x", &s)?,
        None => base.as_ref().map(|b| b.x.clone()).ok_or_else(|| {
            cli_err(
                "--x",
                "missing: give --x NAME:FROM:TO:POINTS or a [map] section",
            )
        })?,
    };
    let y = match y {
        Some(s) => map_axis(study, "--y", &s)?,
        None => base.as_ref().map(|b| b.y.clone()).ok_or_else(|| {
            cli_err(
                "--y",
                "missing: give --y NAME:FROM:TO:POINTS or a [map] section",
            )
        })?,
    };
    let start = start
        .map(Start::from)
        .or(base.map(|b| b.start))
        .unwrap_or(Start::Fresh);
    Ok(MapSpec { x, y, start })
}

fn do_sweep(study: &Study, spec: &SweepSpec, out: &OutArgs) -> anyhow::Result<()> {
    let pb = progress(sweep_size(spec), out.quiet);
    let t0 = Instant::now();
    let runs = sweep(study, spec, &|| pb.inc(1));
    pb.finish_and_clear();
    let dir = out.out.clone().unwrap_or_else(|| default_out(study));
    let summary = write_sweep(&dir, study, spec, &runs)?;
    print!("{}", summary.human());
    println!(
        "  {} points in {:.1} s, {:.2e} integration steps; results in {}",
        sweep_size(spec),
        t0.elapsed().as_secs_f64(),
        summary.total_steps as f64,
        dir.display()
    );
    Ok(())
}

fn do_map(study: &Study, spec: &MapSpec, out: &OutArgs) -> anyhow::Result<()> {
    let pb = progress(spec.x.points * spec.y.points, out.quiet);
    let t0 = Instant::now();
    let m = map(study, spec, &|| pb.inc(1))?;
    pb.finish_and_clear();
    let dir = out.out.clone().unwrap_or_else(|| default_out(study));
    let summary = write_map(&dir, study, spec, &m)?;
    println!(
        "{}: map of {} x {}",
        study.name,
        spec.x.param.label(),
        spec.y.param.label()
    );
    for (c, n) in &summary.class_counts {
        println!("  {c:<15} {n} cells");
    }
    println!(
        "  {} cells in {:.1} s; results in {}",
        spec.x.points * spec.y.points,
        t0.elapsed().as_secs_f64(),
        dir.display()
    );
    Ok(())
}

fn do_optimise(study: &Study, spec: OptimiseSpec, out: &OutArgs) -> anyhow::Result<()> {
    let total = spec.search.budget + window_evaluations(&spec);
    let pb = progress(total, out.quiet);
    let t0 = Instant::now();
    let tick = || pb.inc(1);
    let result =
        search_designs(study, &spec, &tick).map_err(|m| anyhow::anyhow!("design search: {m}"))?;
    let best = result.best_detail.design.clone();
    let verification = verify(study, &spec, &best);
    let evaluated: Vec<_> = result.history.iter().map(|e| e.detail.clone()).collect();
    let win = windows(study, &spec, &best, &evaluated, &tick);
    pb.finish_and_clear();
    let dir = out.out.clone().unwrap_or_else(|| default_out(study));
    let report = write_optimise(&dir, study, &spec, &result, verification, &win)?;
    println!(
        "{}: best design after {} evaluations ({} from cache)",
        study.name, report.evaluations, report.cache_hits
    );
    for (k, v) in &report.design.values {
        println!("  {k:<28} {v:.5}");
    }
    if let Some(t) = report.design.total_backlash_um {
        println!("  {:<28} {t:.1} um", "total backlash 2b");
    }
    let m = &report.scored.metrics;
    println!(
        "  speed window                 {:.0} .. {:.0} rpm (Omega {:.4} .. {:.4})",
        report.design.rpm_lo, report.design.rpm_hi, report.design.omega_lo, report.design.omega_hi
    );
    println!(
        "  objective {:.5}: max LLE {:+.5}/tau, non-periodic {:.0} %, max dyn. factor {:.3}; re-verification {}",
        report.scored.objective,
        m.max_lle,
        100.0 * m.nonperiodic_fraction,
        m.max_dynamic_factor,
        report.status
    );
    println!(
        "  nominal design on that window: objective {:.5}, max dyn. factor {:.3}",
        report.nominal.objective, report.nominal.metrics.max_dynamic_factor
    );
    for v in &win.variables {
        for iv in &v.intervals {
            let tb = iv
                .total_backlash_um
                .map(|(a, b)| format!(" (2b = {a:.0} .. {b:.0} um)"))
                .unwrap_or_default();
            println!(
                "  stable {:<21} {:.4} .. {:.4}{tb}: {}",
                v.key, iv.interval.from, iv.interval.to, iv.status
            );
        }
    }
    if let Some(sw) = &win.nominal_speed_window {
        println!(
            "  widest stable speed window of the nominal design: {:.0} .. {:.0} rpm ({})",
            sw.rpm_lo, sw.rpm_hi, sw.status
        );
        if let Some((a, b)) = sw.verified_subwindow {
            println!("    of which {a:.0} .. {b:.0} rpm passed re-verification");
        }
    }
    println!(
        "  {:.1} s; results in {}",
        t0.elapsed().as_secs_f64(),
        dir.display()
    );
    Ok(())
}

fn run_study(study: &Study, dir: &Path, quiet: bool) -> anyhow::Result<()> {
    let out = OutArgs {
        out: Some(dir.to_path_buf()),
        quiet,
    };
    match study.kind {
        AnalysisKind::Simulate => do_simulate(study, Some(dir.to_path_buf()), false),
        AnalysisKind::Sweep => {
            let spec = study
                .sweep
                .clone()
                .ok_or_else(|| cli_err("analysis.kind", "no [sweep] section"))?;
            do_sweep(study, &spec, &out)
        }
        AnalysisKind::Map => {
            let spec = study
                .map
                .clone()
                .ok_or_else(|| cli_err("analysis.kind", "no [map] section"))?;
            do_map(study, &spec, &out)
        }
        AnalysisKind::Optimise => {
            let spec = study
                .optimise
                .clone()
                .ok_or_else(|| cli_err("analysis.kind", "no [optimise] section"))?;
            do_optimise(study, spec, &out)
        }
    }
}

/// Runs every study of a suite into `results/<suite>/<study>/`, then one report.
fn run_suite(suite: &Suite, set: &[String], out: &OutArgs) -> anyhow::Result<()> {
    let base = out
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(&suite.name));
    // Validate every member before running any, so a typo fails fast.
    let studies: Vec<Study> = suite
        .studies
        .iter()
        .map(|p| Study::load(p, set))
        .collect::<Result<_, _>>()?;
    for s in &studies {
        println!("== {} ({})", s.name, s.file);
        run_study(s, &base.join(&s.name), out.quiet)?;
    }
    let r = write_report(&base)?;
    println!("{}: {}", r.title, base.join("report.html").display());
    Ok(())
}

fn do_simulate(study: &Study, out: Option<PathBuf>, json: bool) -> anyhow::Result<()> {
    let r = analyse_point(
        &study.groups,
        study.omega,
        None,
        &study.solver,
        &study.classify,
    )
    .with_context(|| format!("simulating {} at Omega = {}", study.file, study.omega))?;
    let dir = out.unwrap_or_else(|| default_out(study));
    let summary: PointSummary = write_point(&dir, study, &r)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!("{}", summary.human());
        println!("  results in      {}", dir.display());
    }
    Ok(())
}

fn load(c: &Common) -> Result<Study, StudyError> {
    Study::load(&c.study, &c.set)
}

fn default_out(study: &Study) -> PathBuf {
    Path::new("results").join(&study.name)
}

fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Params { common, json } => {
            let study = load(&common)?;
            let p = params::ParamsReport::new(&study);
            if json {
                println!("{}", serde_json::to_string_pretty(&p)?);
            } else {
                print!("{}", p.human());
            }
        }
        Command::Simulate {
            common,
            omega,
            rpm,
            out,
            json,
        } => {
            let mut study = load(&common)?;
            study.set_speed(omega, rpm)?;
            do_simulate(&study, out, json)?;
        }
        Command::Sweep {
            common,
            param,
            from,
            to,
            points,
            spacing,
            direction,
            start,
            out,
        } => {
            let study = load(&common)?;
            let spec = sweep_spec(&study, param, from, to, points, spacing, direction, start)?;
            do_sweep(&study, &spec, &out)?;
        }
        Command::Map {
            common,
            x,
            y,
            start,
            out,
        } => {
            let study = load(&common)?;
            let spec = map_spec(&study, x, y, start)?;
            do_map(&study, &spec, &out)?;
        }
        Command::Optimise {
            common,
            budget,
            seed,
            out,
        } => {
            let study = load(&common)?;
            let mut spec = study.optimise.clone().ok_or_else(|| {
                cli_err(
                    "optimise",
                    format!(
                        "{} has no [optimise] section (speed_range_rpm, [[optimise.variable]])",
                        study.file
                    ),
                )
            })?;
            if let Some(b) = budget {
                if b == 0 {
                    return Err(cli_err("--budget", "accepted: a whole number >= 1").into());
                }
                spec.search.budget = b;
            }
            if let Some(s) = seed {
                spec.search.seed = s;
            }
            do_optimise(&study, spec, &out)?;
        }
        Command::Report { dir } => {
            let r = write_report(&dir)?;
            println!(
                "{}: report.html and report.md in {} ({} sections)",
                r.title,
                dir.display(),
                r.sections.len()
            );
        }
        Command::Run { common, out } => {
            if let Some(suite) = Suite::load(&common.study)? {
                return run_suite(&suite, &common.set, &out);
            }
            let study = load(&common)?;
            let dir = out.out.clone().unwrap_or_else(|| default_out(&study));
            run_study(&study, &dir, out.quiet)?;
            let r = write_report(&dir)?;
            println!("  report: {}", dir.join("report.html").display());
            let _ = r;
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.chain().any(|c| c.downcast_ref::<StudyError>().is_some()) {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

//! The `gearchaos` command line: parses arguments, calls the library's entry
//! points ([`gearchaos::app`]), prints, and sets the exit status.
//!
//! Options that set study values (`--omega`, `--param`, `--x`, `--budget`,
//! ...) become overrides of the corresponding study keys, labelled with the
//! option, so they go through the same validation as a file and errors name
//! the option.
use clap::{Parser, Subcommand};
use gearchaos::app::{self, Job, Outcome};
use gearchaos::params;
use gearchaos::progress::Progress;
use gearchaos::report::write_report;
use gearchaos::study::{Document, ErrorKind, Location, Origin, Override, Study, StudyError};
use gearchaos::sweep::basins::{BasinSpec, BasinTask, ScanAxis};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::Instant;

/// Staging folders of the run in progress: removed when interrupted.
static STAGING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// On SIGINT / SIGTERM / SIGHUP: remove the staging folders (an earlier
/// complete result stays untouched) and exit with status 130.
fn install_interrupt_handler() {
    let _ = ctrlc::set_handler(|| {
        if let Ok(dirs) = STAGING.lock() {
            for d in dirs.iter() {
                let _ = std::fs::remove_dir_all(d);
            }
        }
        eprintln!("interrupted: no partial results were kept");
        std::process::exit(130);
    });
}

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
        /// Parameter: omega, rpm, damping, backlash (half, mm), total_backlash (um) or a dotted study key.
        #[arg(long)]
        param: Option<String>,
        /// First value.
        #[arg(long, allow_negative_numbers = true)]
        from: Option<f64>,
        /// Last value.
        #[arg(long, allow_negative_numbers = true)]
        to: Option<f64>,
        /// Number of values (default 100).
        #[arg(long, allow_negative_numbers = true)]
        points: Option<i64>,
        /// Grid spacing.
        #[arg(long, value_enum)]
        spacing: Option<SpacingArg>,
        /// Sweep direction.
        #[arg(long, value_enum)]
        direction: Option<DirectionArg>,
        /// Start of each point: from the previous point (run-up) or fresh.
        #[arg(long, value_enum)]
        start: Option<StartArg>,
        /// Compute only shard K of N (fresh points balanced by expected cost, continued directions whole) into OUT/shard-K-of-N.json.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Skip the points (fresh) or directions (continued) an interrupted run or shard has journalled.
        #[arg(long)]
        resume: bool,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Continue periodic orbits in one parameter and locate their
    /// bifurcations (folds, period doublings, Neimark-Sacker, grazing).
    Continue {
        #[command(flatten)]
        common: Common,
        /// Parameter: omega, rpm, damping, backlash (half, mm), total_backlash (um) or a dotted study key.
        #[arg(long)]
        param: Option<String>,
        /// Range start.
        #[arg(long, allow_negative_numbers = true)]
        from: Option<f64>,
        /// Range end.
        #[arg(long, allow_negative_numbers = true)]
        to: Option<f64>,
        /// Values at which branches start (comma separated; default: the range start).
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        starts: Option<Vec<f64>>,
        /// Period n of the orbits started (mesh periods).
        #[arg(long, allow_negative_numbers = true)]
        period: Option<i64>,
        /// Most points per branch.
        #[arg(long, allow_negative_numbers = true)]
        max_steps: Option<i64>,
        /// Period doublings followed (0: none).
        #[arg(long, allow_negative_numbers = true)]
        depth: Option<i64>,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Transient run-up / run-down through the speed range (response,
    /// dynamic factor, Campbell diagram).
    Runup {
        #[command(flatten)]
        common: Common,
        /// Start speed, rpm.
        #[arg(long, allow_negative_numbers = true)]
        from_rpm: Option<f64>,
        /// End speed, rpm.
        #[arg(long, allow_negative_numbers = true)]
        to_rpm: Option<f64>,
        /// Ramp time, s.
        #[arg(long, allow_negative_numbers = true)]
        time_s: Option<f64>,
        /// Then back down to the start speed in the same time.
        #[arg(long)]
        back: bool,
        /// A family of ramp times, s (comma separated): the peak dynamic factor of each.
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        times_s: Option<Vec<f64>>,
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
        /// Third axis NAME:FROM:TO:POINTS of a 3-D map (one x-y slice per value, e.g. damping:0.03:0.17:5).
        #[arg(long)]
        z: Option<String>,
        /// `fresh` (default) or `continue` (each row a run-up along x).
        #[arg(long, value_enum)]
        start: Option<StartArg>,
        /// Compute only shard K of N (fresh cells or continued rows, of every slice, balanced by expected cost) into OUT/shard-K-of-N.json; `merge` joins them.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Skip the cells (fresh) or rows (continued) an interrupted run or shard has journalled.
        #[arg(long)]
        resume: bool,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Merge the shard files of a map or sweep (`--shard K/N`) into the files one machine writes.
    Merge {
        #[command(flatten)]
        common: Common,
        /// Folders holding shard files (or the files).
        #[arg(required = true, num_args = 1..)]
        shards: Vec<PathBuf>,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Write (and with --submit, submit) a Slurm job array that runs a map or sweep in shards, and its merge job.
    Slurm {
        #[command(flatten)]
        common: Common,
        /// Number of shards (array tasks).
        #[arg(long)]
        shards: usize,
        /// Slurm partition.
        #[arg(long)]
        partition: Option<String>,
        /// Time limit per task (Slurm syntax, e.g. 01:00:00).
        #[arg(long, default_value = "01:00:00")]
        time: String,
        /// CPUs per task (RAYON_NUM_THREADS follows the allocation).
        #[arg(long, default_value_t = 1)]
        cpus_per_task: usize,
        /// Run folder: scripts in OUT/slurm, shards in OUT/shards, the merged results in OUT/result.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Submit with sbatch (the array, then the merge with afterok).
        #[arg(long)]
        submit: bool,
        /// Run a basin study in shards instead: the `basins` options, as one
        /// word list (values without spaces), e.g. "--x rpm:2000:6000:41 --starts 64".
        #[arg(long, value_name = "OPTIONS", allow_hyphen_values = true)]
        basins: Option<String>,
        /// Run the certification of a robust design in shards instead: the `certify` options, as one
        /// word list, e.g. "--design total_backlash=500 --factor 4".
        #[arg(
            long,
            value_name = "OPTIONS",
            allow_hyphen_values = true,
            conflicts_with = "basins"
        )]
        certify: Option<String>,
    },
    /// Certify one design of a robust study on the full grid: every case of band and uncertain values (Monte Carlo samples included) x every start x every speed.
    Certify {
        #[command(flatten)]
        common: Common,
        /// Band centre (or value) of a design variable, NAME=VALUE in the key's unit (default: the study's value); repeat per variable.
        #[arg(long, value_name = "NAME=VALUE")]
        design: Vec<String>,
        /// Band width of a band variable, NAME=VALUE (default: its least width).
        #[arg(long, value_name = "NAME=VALUE")]
        width: Vec<String>,
        /// Multiplier of the speeds and uncertain samples; from 2 the starts are doubled too (default 2, the robust study's re-verification).
        #[arg(long, allow_negative_numbers = true)]
        factor: Option<i64>,
        /// Compute only shard K of N (scenarios balanced by expected cost) into OUT/shard-K-of-N.json; `merge` joins them.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Skip the scenarios an interrupted run or shard has journalled.
        #[arg(long)]
        resume: bool,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Optimise backlash, damping (any declared keys) and the speed window; report stable windows.
    Optimise {
        #[command(flatten)]
        common: Common,
        /// Distinct design evaluations (overrides optimise.budget).
        #[arg(long, allow_negative_numbers = true)]
        budget: Option<i64>,
        /// Seed of the search (overrides optimise.seed).
        #[arg(long, allow_negative_numbers = true)]
        seed: Option<i64>,
        /// Take the design evaluations an interrupted run has journalled (the search replays them).
        #[arg(long)]
        resume: bool,
        /// Run the design search alone into OUT/search.json (the first stage on a cluster).
        #[arg(long, conflicts_with = "from_search")]
        search_only: bool,
        /// Run the window scans and re-verifications from a search written by --search-only.
        #[arg(long, value_name = "FILE")]
        from_search: Option<PathBuf>,
        /// With --from-search: compute only shard K of N of the window scans (balanced by expected cost) into OUT/shard-K-of-N.json; `merge` joins them.
        #[arg(long, value_name = "K/N", requires = "from_search")]
        shard: Option<String>,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Write report.html and report.md from the results in DIR (and its sub-folders).
    Report {
        /// Results folder.
        dir: PathBuf,
    },
    /// Run whatever the study declares (`analysis.kind`: simulate, sweep, map, optimise, suite), then the report.
    Run {
        #[command(flatten)]
        common: Common,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Coexisting attractors at one operating point: many starts, their attractors and basin fractions.
    Basins {
        #[command(flatten)]
        common: Common,
        /// Mesh frequency ratio Omega = w_h / w_n (overrides the study).
        #[arg(long, allow_negative_numbers = true)]
        omega: Option<f64>,
        /// Pinion speed in rpm (overrides the study).
        #[arg(long, allow_negative_numbers = true)]
        rpm: Option<f64>,
        /// Seeded random starts in the box around the equilibrium (default 32).
        #[arg(long, allow_negative_numbers = true)]
        starts: Option<i64>,
        /// Seed of the random starts (default 1).
        #[arg(long, allow_negative_numbers = true)]
        seed: Option<i64>,
        /// Skip the continuation starts from the neighbouring speeds.
        #[arg(long)]
        no_neighbours: bool,
        /// Scan instead of one point: NAME:FROM:TO:POINTS (e.g. rpm:2000:6000:9).
        #[arg(long)]
        x: Option<String>,
        /// Second scan axis (a map), NAME:FROM:TO:POINTS (e.g. total_backlash:200:600:5).
        #[arg(long)]
        y: Option<String>,
        /// Dynamic factor above which a periodic attractor counts as bad.
        #[arg(long, allow_negative_numbers = true)]
        max_dynamic_factor: Option<f64>,
        /// Compute only shard K of N (starts of the point, or points of the scan, balanced by expected cost) into OUT/shard-K-of-N.json; `merge` joins them.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Skip the starts (or scan points) an interrupted run or shard has journalled.
        #[arg(long)]
        resume: bool,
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
    /// Refuse runs whose results would need more memory than this (e.g. 4G,
    /// 500M; default: the memory available).
    #[arg(long, value_name = "BYTES", value_parser = parse_bytes)]
    max_memory: Option<f64>,
}

/// `4G`, `500M`, `64k` or a plain number of bytes.
fn parse_bytes(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let (num, mult) = match t.chars().last() {
        Some('k' | 'K') => (&t[..t.len() - 1], 1e3),
        Some('m' | 'M') => (&t[..t.len() - 1], 1e6),
        Some('g' | 'G') => (&t[..t.len() - 1], 1e9),
        Some('t' | 'T') => (&t[..t.len() - 1], 1e12),
        _ => (t, 1.0),
    };
    match num.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v * mult),
        _ => Err(format!(
            "`{s}` is not a memory size; accepted: a positive number with an optional k, M, G or T"
        )),
    }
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

fn word<T: clap::ValueEnum>(v: T) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}

/// A progress bar on a terminal's stderr.
struct Bar(ProgressBar);

impl Bar {
    fn new(quiet: bool) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Bar(ProgressBar::hidden());
        }
        let pb = ProgressBar::new(0);
        pb.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} {msg}  {per_sec}  elapsed {elapsed}  ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Bar(pb)
    }
}

impl Progress for Bar {
    fn begin(&self, total: u64, what: &str) {
        self.0.set_length(total);
        self.0.set_position(0);
        self.0.set_message(what.to_string());
    }
    fn tick(&self) {
        self.0.inc(1);
    }
    fn end(&self) {
        self.0.finish_and_clear();
    }
    fn staging(&self, dir: Option<&Path>) {
        if let Ok(mut dirs) = STAGING.lock() {
            match dir {
                Some(d) => dirs.push(d.to_path_buf()),
                None => {
                    dirs.pop();
                }
            }
        }
    }
}

/// A scan axis `NAME:FROM:TO:POINTS` of the basins command, checked
/// against the case: the knob and its values.
fn scan_axis(
    case: &gearchaos::study::Case,
    option: &str,
    spec: &str,
) -> Result<(gearchaos::study::Knob, Vec<f64>), StudyError> {
    let parts: Vec<&str> = spec.split(':').collect();
    let bad = || {
        option_error(
            option,
            format!("`{spec}` must be NAME:FROM:TO:POINTS, e.g. rpm:2000:6000:9"),
        )
    };
    if parts.len() != 4 {
        return Err(bad());
    }
    let knob = gearchaos::study::Knob::resolve(parts[0].trim(), case)
        .map_err(|m| option_error(option, m))?;
    let from: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    let to: f64 = parts[2].trim().parse().map_err(|_| bad())?;
    let n: i64 = parts[3].trim().parse().map_err(|_| bad())?;
    if !(from.is_finite() && to.is_finite() && (1..=10_000).contains(&n)) {
        return Err(option_error(
            option,
            format!("`{spec}`: accepted finite FROM and TO and 1 <= POINTS <= 10000"),
        ));
    }
    let values = if n == 1 {
        vec![from]
    } else {
        gearchaos::grid::linspace(from, to, n as usize)
    };
    for v in [from, to] {
        knob.apply(case, v)
            .map_err(|e| option_error(option, format!("{} = {v}: {e}", knob.name())))?;
    }
    Ok((knob, values))
}

/// `--shard K/N`: 1 <= K <= N.
fn parse_shard(s: &str) -> Result<(usize, usize), StudyError> {
    let bad = || {
        option_error(
            "--shard",
            format!("`{s}` must be K/N with whole numbers 1 <= K <= N, e.g. 2/8"),
        )
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if k >= 1 && k <= n {
        Ok((k, n))
    } else {
        Err(bad())
    }
}

/// `--omega` / `--rpm` as overrides of the operating point.
fn speed_overrides(omega: Option<f64>, rpm: Option<f64>) -> Result<Vec<Override>, StudyError> {
    Ok(match (omega, rpm) {
        (Some(_), Some(_)) => {
            return Err(option_error(
                "--rpm",
                "give either --omega or --rpm, not both".into(),
            ))
        }
        (Some(w), None) => vec![opt_override(
            "operating.omega",
            toml::Value::Float(w),
            "--omega",
        )],
        (None, Some(r)) => vec![opt_override(
            "operating.pinion_speed_rpm",
            toml::Value::Float(r),
            "--rpm",
        )],
        (None, None) => vec![],
    })
}

/// The attractors of a basin study as text.
fn basins_text(s: &gearchaos::results::basins::BasinSummary) -> String {
    let b = &s.basins;
    let mut t = format!(
        "{}: {} attractor(s) at Omega = {:.5}{}\n",
        s.study,
        b.attractors.len(),
        b.omega,
        b.rpm.map(|r| format!(" ({r:.0} rpm)")).unwrap_or_default()
    );
    for (i, a) in b.attractors.iter().enumerate() {
        t.push_str(&format!(
            "  {}. {:<15} basin {:5.1} % ({} starts), dyn. factor {}, LLE {}, reached from {}\n",
            i + 1,
            a.class.to_string(),
            100.0 * a.fraction,
            a.starts,
            a.dynamic_factor
                .map(|d| format!("{d:.2}"))
                .unwrap_or("-".into()),
            a.lle.map(|l| format!("{l:+.4}")).unwrap_or("-".into()),
            a.reached_from.join(", ")
        ));
    }
    t.push_str(&format!(
        "  share of starts on non-periodic{} attractors: {:.1} %\n",
        s.load_limit
            .map(|l| format!(" or overloaded (dynamic factor > {l})"))
            .unwrap_or_default(),
        100.0 * s.bad_basin_fraction
    ));
    t
}

/// An override set by a command-line option.
fn opt_override(key: &str, value: toml::Value, option: &str) -> Override {
    Override::new(key, value, &format!("option `{option}`"))
}

fn option_error(option: &str, message: String) -> StudyError {
    StudyError {
        location: Box::new(Location {
            origin: Origin::Override {
                label: format!("option `{option}`"),
            },
            key: None,
        }),
        kind: ErrorKind::Invalid(message),
    }
}

/// The `--set` overrides, then the options' overrides.
fn overrides(set: &[String], options: Vec<Override>) -> Result<Vec<Override>, StudyError> {
    let mut out = set
        .iter()
        .map(|s| Override::parse_labelled(s, &format!("--set {s}")))
        .collect::<Result<Vec<_>, _>>()?;
    out.extend(options);
    Ok(out)
}

/// Overrides of one map axis from `NAME:FROM:TO:POINTS`.
fn axis_overrides(axis: &str, option: &str, spec: &str) -> Result<Vec<Override>, StudyError> {
    let parts: Vec<&str> = spec.split(':').collect();
    let bad = || {
        option_error(
            option,
            format!("`{spec}` must be NAME:FROM:TO:POINTS, e.g. omega:0.1:1.6:60"),
        )
    };
    if parts.len() != 4 {
        return Err(bad());
    }
    let from: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    let to: f64 = parts[2].trim().parse().map_err(|_| bad())?;
    let n: i64 = parts[3].trim().parse().map_err(|_| bad())?;
    Ok(vec![
        opt_override(
            &format!("map.{axis}_param"),
            toml::Value::String(parts[0].trim().into()),
            option,
        ),
        opt_override(
            &format!("map.{axis}_from"),
            toml::Value::Float(from),
            option,
        ),
        opt_override(&format!("map.{axis}_to"), toml::Value::Float(to), option),
        opt_override(
            &format!("map.{axis}_points"),
            toml::Value::Integer(n),
            option,
        ),
        opt_override(
            &format!("map.{axis}_spacing"),
            toml::Value::String("lin".into()),
            option,
        ),
    ])
}

fn kind_override(kind: &str) -> Override {
    Override::new(
        "analysis.kind",
        toml::Value::String(kind.into()),
        &format!("the `{kind}` command"),
    )
}

/// The design and factor of `gearchaos certify` from its options: every
/// variable at the study's value (bands of their least width) unless set.
fn certify_task(
    study: &Study,
    spec: &gearchaos::optimise::OptimiseSpec,
    design: &[String],
    width: &[String],
    factor: Option<i64>,
) -> Result<gearchaos::optimise::robust::CertifyTask, StudyError> {
    let vars = &spec.space.vars;
    let names = vars.iter().map(|v| v.key()).collect::<Vec<_>>().join(", ");
    let mut d = gearchaos::optimise::robust::RobustDesign {
        centres: gearchaos::optimise::nominal_values(&study.case, &spec.space),
        widths: vars
            .iter()
            .map(|v| v.band.map_or(0.0, |b| b.width_min))
            .collect(),
    };
    let find = |option: &str, item: &str| -> Result<(usize, f64), StudyError> {
        let (name, value) = item.split_once('=').ok_or_else(|| {
            option_error(
                option,
                format!("`{item}` must be NAME=VALUE (variables: {names})"),
            )
        })?;
        let key = gearchaos::study::Knob::resolve(name.trim(), &study.case)
            .map(|k| k.name().to_string())
            .unwrap_or_else(|_| name.trim().to_string());
        let i = vars.iter().position(|v| v.key() == key).ok_or_else(|| {
            option_error(
                option,
                format!("`{name}` is not a design variable of this study (variables: {names})"),
            )
        })?;
        let v: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| option_error(option, format!("`{value}` is not a finite number")))?;
        Ok((i, v))
    };
    for item in design {
        let (i, v) = find("--design", item)?;
        d.centres[i] = v;
    }
    for item in width {
        let (i, v) = find("--width", item)?;
        if vars[i].band.is_none() || v < 0.0 {
            return Err(option_error(
                "--width",
                format!(
                    "`{item}`: accepted only for a band variable (one with `width`), width >= 0"
                ),
            ));
        }
        d.widths[i] = v;
    }
    let factor = factor.unwrap_or(2);
    if !(1..=16).contains(&factor) {
        return Err(option_error(
            "--factor",
            format!("{factor}; accepted: whole number 1 <= factor <= 16"),
        ));
    }
    Ok(gearchaos::optimise::robust::CertifyTask {
        design: d,
        factor: factor as usize,
    })
}

/// The console summary of a certification.
fn print_certify(r: &gearchaos::results::robust::CertifyReport, dir: &Path, seconds: f64) {
    println!("{}: {}", r.study, r.answer);
    println!(
        "  {} point analyses in {seconds:.1} s; results in {}",
        r.score.analyses,
        dir.display()
    );
}

/// The console line of a resumed run: the units taken from the journal
/// and those computed now.
fn print_resumed(resume: bool, what: &str, from_journal: usize, computed: usize) {
    if resume {
        println!("resumed: {from_journal} {what} from the journal, {computed} computed");
    }
}

/// The console line of a finished shard: its units (`what`), those
/// computed now, the time since `t0`, the file.
fn print_shard(
    study: &str,
    (k, n): (usize, usize),
    what: &str,
    (file, units, computed): (&Path, usize, usize),
    t0: Instant,
) {
    println!(
        "{study}: shard {k} of {n}, {units} {what} ({computed} computed now) in {:.1} s: {}",
        t0.elapsed().as_secs_f64(),
        file.display()
    );
}

/// The console summary of a basin run.
fn print_basins(o: &app::BasinOutcome, limit: Option<f64>, dir: &Path, seconds: f64) {
    match o {
        app::BasinOutcome::Scan(s) => {
            let worst = s
                .points
                .iter()
                .filter_map(|p| p.basins.as_ref().ok().map(|b| (p, b.bad_fraction(limit))))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            println!(
                "{}: basin scan of {} points{}",
                s.study,
                s.points.len(),
                worst
                    .map(|(p, f)| format!(
                        "; largest bad basin fraction {:.1} % at {} = {}{}",
                        100.0 * f,
                        s.x_param,
                        p.x,
                        p.y.map(|v| format!(", {} = {v}", s.y_param.clone().unwrap_or_default()))
                            .unwrap_or_default()
                    ))
                    .unwrap_or_default()
            );
            println!("  {seconds:.1} s; results in {}", dir.display());
        }
        app::BasinOutcome::Point(s) => {
            print!("{}", basins_text(s));
            println!(
                "  {} starts in {seconds:.1} s; results in {}",
                s.basins.starts.len(),
                dir.display()
            );
        }
    }
}

fn print_outcome(study: &Study, o: &Outcome, dir: &Path, seconds: f64) {
    match o {
        Outcome::Point(s) => {
            println!("{}", s.human());
            println!("  results in      {}", dir.display());
        }
        Outcome::Sweep(s) => {
            print!("{}", s.human());
            println!(
                "  {} points in {seconds:.1} s, {:.2e} integration steps; results in {}",
                s.sweep.size(),
                s.total_steps as f64,
                dir.display()
            );
        }
        Outcome::Map(m) => {
            let z = m
                .map
                .z
                .as_ref()
                .map(|z| format!(" x {} ({} slices)", z.param.label(), z.points))
                .unwrap_or_default();
            println!(
                "{}: map of {} x {}{z}",
                study.name,
                m.map.x.param.label(),
                m.map.y.param.label()
            );
            for (c, n) in &m.class_counts {
                println!("  {c:<15} {n} cells");
            }
            println!(
                "  {} cells in {seconds:.1} s; results in {}",
                m.map.size(),
                dir.display()
            );
        }
        Outcome::Optimise(o) => print_optimise(study, o, dir, seconds),
        Outcome::Continuation(c) => {
            println!("{}", c.human());
            println!("  results in {}", dir.display());
        }
        Outcome::Runup(r) => {
            println!("{}", r.human());
            println!("  results in {}", dir.display());
        }
        Outcome::Robust(r) => {
            println!("{}: robust design ({})", study.name, r.status);
            println!("  {}", r.answer);
            println!(
                "  search: {} distinct designs ({} from cache), {} point analyses in {:.1} s ({:.2} s per design); with re-verification, margins and the nominal design {seconds:.1} s; results in {}",
                r.evaluations,
                r.cache_hits,
                r.analyses,
                r.search_seconds,
                r.search_seconds / r.evaluations.max(1) as f64,
                dir.display()
            );
        }
    }
}

fn print_optimise(study: &Study, o: &app::OptimiseOutcome, dir: &Path, seconds: f64) {
    let report = &o.best;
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
    for v in &o.windows.variables {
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
    if let Some(sw) = &o.windows.nominal_speed_window {
        println!(
            "  widest stable speed window of the nominal design: {:.0} .. {:.0} rpm ({})",
            sw.rpm_lo, sw.rpm_hi, sw.status
        );
        if let Some((a, b)) = sw.verified_subwindow {
            println!("    of which {a:.0} .. {b:.0} rpm passed re-verification");
        }
    }
    println!("  {seconds:.1} s; results in {}", dir.display());
}

/// Checks the job's memory and announces a long run.
fn check_resources(job: &Job, max_memory: Option<f64>) -> Result<(), app::Error> {
    let e = job.check_memory(max_memory)?;
    if e.steps > app::resources::LONG_RUN_STEPS {
        eprintln!(
            "note: this run integrates up to {:.1e} RK4 steps (about {:.0} core-minutes at 1e7 steps/s); it can be interrupted with Ctrl-C without leaving partial results",
            e.steps,
            e.steps / 1e7 / 60.0
        );
    }
    Ok(())
}

/// Runs one job (not a suite) as one result set and prints its outcome.
fn run_job(job: &Job, out: &OutArgs, report: bool) -> Result<PathBuf, app::Error> {
    let dir = out.out.clone().unwrap_or_else(|| job.default_out());
    check_resources(job, out.max_memory)?;
    let t0 = Instant::now();
    let bar = Bar::new(out.quiet);
    let o = app::run_staged(job, &dir, report, &bar)?;
    let study = job
        .study()
        .expect("suites run through app::suite, not run_job");
    print_outcome(study, &o, &dir, t0.elapsed().as_secs_f64());
    Ok(dir)
}

fn load_job(c: &Common, options: Vec<Override>) -> Result<Job, app::Error> {
    Ok(app::load(&c.study, &overrides(&c.set, options)?)?)
}

fn run() -> Result<(), app::Error> {
    let cli = Cli::parse();
    match cli.command {
        Command::Params { common, json } => {
            let study = Study::from_document(
                Document::load(&common.study)?,
                &overrides(&common.set, vec![])?,
            )?;
            let p = params::ParamsReport::new(&study);
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&p).expect("a parameter report serialises")
                );
            } else {
                print!("{}", p.human());
            }
        }
        Command::Basins {
            common,
            omega,
            rpm,
            starts,
            seed,
            no_neighbours,
            max_dynamic_factor,
            x,
            y,
            shard,
            resume,
            out,
        } => {
            let mut opts = vec![kind_override("simulate")];
            opts.extend(speed_overrides(omega, rpm)?);
            let job = load_job(&common, opts)?;
            let Job::Simulate(study) = &job else {
                unreachable!("the basins command sets analysis.kind")
            };
            let mut spec = BasinSpec::default();
            if let Some(n) = starts {
                if !(0..=100_000).contains(&n) {
                    return Err(option_error(
                        "--starts",
                        format!("{n} random starts; accepted: whole number 0 <= starts <= 100000"),
                    )
                    .into());
                }
                spec.random_starts = n as usize;
            }
            if let Some(s) = seed {
                if s < 0 {
                    return Err(option_error(
                        "--seed",
                        format!("{s}; accepted: a whole number >= 0"),
                    )
                    .into());
                }
                spec.seed = s as u64;
            }
            spec.neighbours = !no_neighbours;
            if let Some(l) = max_dynamic_factor {
                if !(l.is_finite() && l > 0.0) {
                    return Err(option_error(
                        "--max-dynamic-factor",
                        format!("{l}; accepted: a dynamic factor > 0"),
                    )
                    .into());
                }
            }
            let dir = out.out.clone().unwrap_or_else(|| {
                Path::new("results").join(format!("{}-basins", app::folder_name(&study.name)))
            });
            let t0 = Instant::now();
            let bar = Bar::new(out.quiet);
            if y.is_some() && x.is_none() {
                return Err(option_error("--y", "a second scan axis needs --x".into()).into());
            }
            let mut task = BasinTask {
                spec,
                x: None,
                y: None,
                load_limit: max_dynamic_factor,
            };
            if let Some(xs) = x {
                let ax = scan_axis(&study.case, "--x", &xs)?;
                let ay = y.map(|ys| scan_axis(&study.case, "--y", &ys)).transpose()?;
                if ay.as_ref().is_some_and(|ay| ay.0.name() == ax.0.name()) {
                    return Err(option_error(
                        "--y",
                        "the two scan axes are the same parameter".into(),
                    )
                    .into());
                }
                let axis = |a: (gearchaos::study::Knob, Vec<f64>)| ScanAxis {
                    param: a.0.name().to_string(),
                    values: a.1,
                };
                task.x = Some(axis(ax));
                task.y = ay.map(axis);
            }
            if let Some(sh) = shard {
                let (k, n) = parse_shard(&sh)?;
                let (file, units, computed) =
                    app::basins_shard(study, &task, (k, n), &dir, resume, &bar)?;
                print_shard(&study.name, (k, n), "units", (&file, units, computed), t0);
                return Ok(());
            }
            let (o, from_journal, computed) =
                app::basins_journaled(study, &task, &dir, resume, &bar)?;
            print_resumed(resume, "units", from_journal, computed);
            print_basins(&o, max_dynamic_factor, &dir, t0.elapsed().as_secs_f64());
        }
        Command::Simulate {
            common,
            omega,
            rpm,
            out,
            json,
        } => {
            let mut opts = vec![kind_override("simulate")];
            opts.extend(speed_overrides(omega, rpm)?);
            let job = load_job(&common, opts)?;
            let Job::Simulate(study) = &job else {
                unreachable!("the simulate command sets analysis.kind")
            };
            let dir = out.unwrap_or_else(|| job.default_out());
            check_resources(&job, None)?;
            let summary = app::staged(&dir, &Bar::new(true), |d| app::simulate(study, d))?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&summary).expect("a summary serialises")
                );
            } else {
                println!("{}", summary.human());
                println!("  results in      {}", dir.display());
            }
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
            shard,
            resume,
            out,
        } => {
            let mut opts = vec![kind_override("sweep")];
            let s = |v: String| toml::Value::String(v);
            if let Some(p) = param {
                opts.push(opt_override("sweep.param", s(p), "--param"));
            }
            if let Some(v) = from {
                opts.push(opt_override("sweep.from", toml::Value::Float(v), "--from"));
            }
            if let Some(v) = to {
                opts.push(opt_override("sweep.to", toml::Value::Float(v), "--to"));
            }
            if let Some(v) = points {
                opts.push(opt_override(
                    "sweep.points",
                    toml::Value::Integer(v),
                    "--points",
                ));
            }
            if let Some(v) = spacing {
                opts.push(opt_override("sweep.spacing", s(word(v)), "--spacing"));
            }
            if let Some(v) = direction {
                opts.push(opt_override("sweep.direction", s(word(v)), "--direction"));
            }
            if let Some(v) = start {
                opts.push(opt_override("sweep.start", s(word(v)), "--start"));
            }
            let job = load_job(&common, opts)?;
            match shard {
                None => {
                    let Job::Sweep(study, spec) = &job else {
                        unreachable!("the sweep command sets analysis.kind")
                    };
                    let dir = out.out.clone().unwrap_or_else(|| job.default_out());
                    check_resources(&job, out.max_memory)?;
                    let t0 = Instant::now();
                    let (m, from_journal, computed) =
                        app::sweep_journaled(study, spec, &dir, resume, &Bar::new(out.quiet))?;
                    print_resumed(resume, "units", from_journal, computed);
                    print_outcome(
                        study,
                        &Outcome::Sweep(Box::new(m)),
                        &dir,
                        t0.elapsed().as_secs_f64(),
                    );
                }
                Some(sh) => {
                    let (k, n) = parse_shard(&sh)?;
                    let Job::Sweep(study, spec) = &job else {
                        unreachable!("the sweep command sets analysis.kind")
                    };
                    let dir = out.out.clone().unwrap_or_else(|| job.default_out());
                    let t0 = Instant::now();
                    let (file, units, computed) =
                        app::sweep_shard(study, spec, (k, n), &dir, resume, &Bar::new(out.quiet))?;
                    print_shard(&study.name, (k, n), "units", (&file, units, computed), t0);
                }
            }
        }
        Command::Continue {
            common,
            param,
            from,
            to,
            starts,
            period,
            max_steps,
            depth,
            out,
        } => {
            let mut opts = vec![kind_override("continuation")];
            let f = toml::Value::Float;
            let i = toml::Value::Integer;
            if let Some(p) = param {
                opts.push(opt_override(
                    "continuation.param",
                    toml::Value::String(p),
                    "--param",
                ));
            }
            if let Some(v) = from {
                opts.push(opt_override("continuation.from", f(v), "--from"));
            }
            if let Some(v) = to {
                opts.push(opt_override("continuation.to", f(v), "--to"));
            }
            if let Some(v) = starts {
                let list = toml::Value::Array(v.into_iter().map(f).collect());
                opts.push(opt_override("continuation.starts", list, "--starts"));
            }
            if let Some(v) = period {
                opts.push(opt_override("continuation.period", i(v), "--period"));
            }
            if let Some(v) = max_steps {
                opts.push(opt_override("continuation.max_steps", i(v), "--max-steps"));
            }
            if let Some(v) = depth {
                opts.push(opt_override("continuation.doubling_depth", i(v), "--depth"));
            }
            run_job(&load_job(&common, opts)?, &out, false)?;
        }
        Command::Runup {
            common,
            from_rpm,
            to_rpm,
            time_s,
            back,
            times_s,
            out,
        } => {
            let mut opts = vec![kind_override("runup")];
            let f = toml::Value::Float;
            for (key, v, flag) in [
                ("runup.from_rpm", from_rpm, "--from-rpm"),
                ("runup.to_rpm", to_rpm, "--to-rpm"),
                ("runup.time_s", time_s, "--time-s"),
            ] {
                if let Some(v) = v {
                    opts.push(opt_override(key, f(v), flag));
                }
            }
            if back {
                opts.push(opt_override(
                    "runup.back",
                    toml::Value::Boolean(true),
                    "--back",
                ));
            }
            if let Some(v) = times_s {
                let list = toml::Value::Array(v.into_iter().map(f).collect());
                opts.push(opt_override("runup.times_s", list, "--times-s"));
            }
            run_job(&load_job(&common, opts)?, &out, false)?;
        }
        Command::Merge {
            common,
            shards,
            out,
        } => {
            // The overrides the shards ran with (their axes given as
            // options): the study is loaded with them, and every shard's
            // fingerprint must then match.
            let files = gearchaos::results::shard::find_shards(&shards);
            let first: Option<gearchaos::results::shard::ShardFile> = match files.first() {
                Some(f) => Some(
                    gearchaos::results::read_json(f)
                        .map_err(|e| app::Error::Merge(e.to_string()))?,
                ),
                None => None,
            };
            let task = first.as_ref().and_then(|f| f.basins.clone());
            let certify = first.as_ref().and_then(|f| f.certify.clone());
            let windows = first.as_ref().and_then(|f| f.optimise.clone());
            let opts = first
                .map(|f| f.overrides)
                .unwrap_or_default()
                .iter()
                .filter(|o| !common.set.contains(o))
                .map(|o| Override::parse_labelled(o, "the shard files' overrides"))
                .collect::<Result<Vec<_>, _>>()?;
            let job = load_job(&common, opts)?;
            let dir = out.out.clone().unwrap_or_else(|| job.default_out());
            let t0 = Instant::now();
            let bar = Bar::new(true);
            match &job {
                Job::Simulate(study) if task.is_some() => {
                    let task = task.expect("checked");
                    let dir = out.out.clone().unwrap_or_else(|| {
                        Path::new("results")
                            .join(format!("{}-basins", app::folder_name(&study.name)))
                    });
                    let o = app::staged(&dir, &bar, |d| {
                        app::merge_basins(study, &task, &shards, d)
                    })?;
                    print_basins(&o, task.load_limit, &dir, t0.elapsed().as_secs_f64());
                }
                Job::Optimise(study, spec) if windows.is_some() => {
                    let task = windows.expect("checked");
                    let o = app::staged(&dir, &bar, |d| {
                        app::merge_windows(study, spec, &task, &shards, d)
                    })?;
                    print_outcome(
                        study,
                        &Outcome::Optimise(Box::new(o)),
                        &dir,
                        t0.elapsed().as_secs_f64(),
                    );
                }
                Job::Optimise(study, spec) if certify.is_some() => {
                    let task = certify.expect("checked");
                    let dir = out.out.clone().unwrap_or_else(|| {
                        Path::new("results")
                            .join(format!("{}-certify", app::folder_name(&study.name)))
                    });
                    let r = app::staged(&dir, &bar, |d| {
                        app::merge_certify(study, spec, &task, &shards, d)
                    })?;
                    print_certify(&r, &dir, t0.elapsed().as_secs_f64());
                }
                Job::Map(study, spec) => {
                    let m = app::staged(&dir, &bar, |d| app::merge(study, spec, &shards, d))?;
                    print_outcome(
                        study,
                        &Outcome::Map(Box::new(m)),
                        &dir,
                        t0.elapsed().as_secs_f64(),
                    );
                }
                Job::Sweep(study, spec) => {
                    let m = app::staged(&dir, &bar, |d| app::merge_sweep(study, spec, &shards, d))?;
                    print_outcome(
                        study,
                        &Outcome::Sweep(Box::new(m)),
                        &dir,
                        t0.elapsed().as_secs_f64(),
                    );
                }
                _ => {
                    return Err(app::Error::Merge(format!(
                        "{}: shards are of map, sweep or basin runs; this study is neither (basin shards carry their task)",
                        common.study.display()
                    )))
                }
            }
        }
        Command::Slurm {
            common,
            shards,
            partition,
            time,
            cpus_per_task,
            out,
            submit,
            basins,
            certify,
        } => {
            let job = load_job(&common, vec![])?;
            let extra: Vec<String> = basins
                .as_deref()
                .or(certify.as_deref())
                .map(|b| b.split_whitespace().map(String::from).collect())
                .unwrap_or_default();
            let dir = out.clone().unwrap_or_else(|| job.default_out());
            let adir = std::path::absolute(&dir).map_err(|e| app::Error::Merge(e.to_string()))?;
            let mut extra = extra;
            let mut pre = None;
            if let (Job::Optimise(_, spec), None, None) = (&job, &basins, &certify) {
                if spec.robust.is_none() {
                    // The search first, then its window scans in shards.
                    let search = adir.join("search");
                    pre = Some(vec![
                        "--search-only".to_string(),
                        "--out".to_string(),
                        search.display().to_string(),
                    ]);
                    extra = vec![
                        "--from-search".to_string(),
                        search.join("search.json").display().to_string(),
                    ];
                }
            }
            let command = match &job {
                _ if basins.is_some() => "basins",
                _ if certify.is_some() => "certify",
                Job::Optimise(_, spec) if spec.robust.is_none() => "optimise",
                Job::Map(..) => "map",
                Job::Sweep(..) => "sweep",
                _ => {
                    return Err(app::Error::Merge(format!(
                        "{}: the Slurm array runs map (2-D or 3-D), sweep and (plain) optimise studies in shards, a basin study with --basins, a certification with --certify; this study is none of them",
                        common.study.display()
                    )))
                }
            };
            let scripts = slurm::write_scripts(&slurm::Plan {
                command,
                extra,
                pre,
                exe: std::env::current_exe().map_err(|e| app::Error::Merge(e.to_string()))?,
                study: std::fs::canonicalize(&common.study)
                    .map_err(|e| app::Error::Merge(format!("{}: {e}", common.study.display())))?,
                set: common.set.clone(),
                shards,
                partition,
                time,
                cpus_per_task,
                dir: adir,
            })
            .map_err(app::Error::Merge)?;
            println!("{}", scripts.command);
            if submit {
                let id = slurm::submit(&scripts).map_err(app::Error::Merge)?;
                println!("submitted: {id}");
            }
        }
        Command::Map {
            common,
            x,
            y,
            z,
            start,
            shard,
            resume,
            out,
        } => {
            let mut opts = vec![kind_override("map")];
            if let Some(x) = x {
                opts.extend(axis_overrides("x", "--x", &x)?);
            }
            if let Some(y) = y {
                opts.extend(axis_overrides("y", "--y", &y)?);
            }
            if let Some(z) = z {
                opts.extend(axis_overrides("z", "--z", &z)?);
            }
            if let Some(v) = start {
                opts.push(opt_override(
                    "map.start",
                    toml::Value::String(word(v)),
                    "--start",
                ));
            }
            let job = load_job(&common, opts)?;
            let Job::Map(study, spec) = &job else {
                unreachable!("the map command sets analysis.kind")
            };
            let dir = out.out.clone().unwrap_or_else(|| job.default_out());
            check_resources(&job, out.max_memory)?;
            let t0 = Instant::now();
            let bar = Bar::new(out.quiet);
            match shard {
                None => {
                    let (m, from_journal, computed) =
                        app::map_journaled(study, spec, &dir, resume, &bar)?;
                    print_resumed(resume, "units", from_journal, computed);
                    print_outcome(
                        study,
                        &Outcome::Map(Box::new(m)),
                        &dir,
                        t0.elapsed().as_secs_f64(),
                    );
                }
                Some(sh) => {
                    let (k, n) = parse_shard(&sh)?;
                    let (file, units, computed) =
                        app::map_shard(study, spec, (k, n), &dir, resume, &bar)?;
                    print_shard(&study.name, (k, n), "units", (&file, units, computed), t0);
                }
            }
        }
        Command::Certify {
            common,
            design,
            width,
            factor,
            shard,
            resume,
            out,
        } => {
            let job = load_job(&common, vec![kind_override("optimise")])?;
            let Job::Optimise(study, spec) = &job else {
                unreachable!("the certify command sets analysis.kind")
            };
            if spec.robust.is_none() {
                return Err(app::Error::Study(option_error(
                    "certify",
                    format!(
                        "{} is not a robust design study: give a band (`width`) or [[optimise.uncertain]] and [optimise.robust]",
                        common.study.display()
                    ),
                )));
            }
            let task = certify_task(study, spec, &design, &width, factor)?;
            let dir = out.out.clone().unwrap_or_else(|| {
                Path::new("results").join(format!("{}-certify", app::folder_name(&study.name)))
            });
            let t0 = Instant::now();
            let bar = Bar::new(out.quiet);
            if let Some(sh) = shard {
                let (k, n) = parse_shard(&sh)?;
                let (file, units, computed) =
                    app::certify_shard(study, spec, &task, (k, n), &dir, resume, &bar)?;
                print_shard(
                    &study.name,
                    (k, n),
                    "scenarios",
                    (&file, units, computed),
                    t0,
                );
                return Ok(());
            }
            let (r, from_journal, computed) =
                app::certify_journaled(study, spec, &task, &dir, resume, &bar)?;
            print_resumed(resume, "units", from_journal, computed);
            print_certify(&r, &dir, t0.elapsed().as_secs_f64());
        }
        Command::Optimise {
            common,
            budget,
            seed,
            resume,
            search_only,
            from_search,
            shard,
            out,
        } => {
            let mut opts = vec![kind_override("optimise")];
            if let Some(b) = budget {
                opts.push(opt_override(
                    "optimise.budget",
                    toml::Value::Integer(b),
                    "--budget",
                ));
            }
            if let Some(s) = seed {
                opts.push(opt_override(
                    "optimise.seed",
                    toml::Value::Integer(s),
                    "--seed",
                ));
            }
            let job = load_job(&common, opts)?;
            let Job::Optimise(study, spec) = &job else {
                unreachable!("the optimise command sets analysis.kind")
            };
            let dir = out.out.clone().unwrap_or_else(|| job.default_out());
            check_resources(&job, out.max_memory)?;
            let t0 = Instant::now();
            let bar = Bar::new(out.quiet);
            if search_only {
                let (file, from_journal, computed) =
                    app::search_only(study, spec, &dir, resume, &bar)?;
                println!(
                    "{}: design search, {} evaluations ({from_journal} from the journal) in {:.1} s: {}",
                    study.name,
                    from_journal + computed,
                    t0.elapsed().as_secs_f64(),
                    file.display()
                );
                return Ok(());
            }
            if let Some(file) = from_search {
                let task: gearchaos::optimise::WindowTask = gearchaos::results::read_json(&file)
                    .map_err(|e| {
                        option_error(
                            "--from-search",
                            format!("{e}; write it with `gearchaos optimise STUDY --search-only --out DIR` (DIR/search.json)"),
                        )
                    })?;
                if let Some(sh) = shard {
                    let (k, n) = parse_shard(&sh)?;
                    let (f, units, computed) =
                        app::windows_shard(study, spec, &task, (k, n), &dir, resume, &bar)?;
                    print_shard(
                        &study.name,
                        (k, n),
                        "window designs",
                        (&f, units, computed),
                        t0,
                    );
                    return Ok(());
                }
                let (o, from_journal, computed) =
                    app::windows_from_search(study, spec, &task, &dir, resume, &bar)?;
                print_resumed(resume, "window designs", from_journal, computed);
                print_outcome(
                    study,
                    &Outcome::Optimise(Box::new(o)),
                    &dir,
                    t0.elapsed().as_secs_f64(),
                );
                return Ok(());
            }
            let (o, from_journal, computed) =
                app::optimise_journaled(study, spec, &dir, resume, &bar)?;
            print_resumed(resume, "design evaluations", from_journal, computed);
            print_outcome(study, &o, &dir, t0.elapsed().as_secs_f64());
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
            let job = load_job(&common, vec![])?;
            let dir = out.out.clone().unwrap_or_else(|| job.default_out());
            if let Job::Suite(suite, ov) = &job {
                let bar = Bar::new(out.quiet);
                let mut t = Instant::now();
                let r = app::suite(suite, ov, &dir, &bar, |s, o| {
                    println!("== {} ({})", s.name, s.file);
                    let member = dir.join(app::folder_name(&s.name));
                    print_outcome(s, o, &member, t.elapsed().as_secs_f64());
                    t = Instant::now();
                })?;
                println!("{}: {}", r.title, dir.join("report.html").display());
            } else {
                run_job(&job, &out, true)?;
                println!("  report: {}", dir.join("report.html").display());
            }
        }
    }
    Ok(())
}

mod slurm;

fn main() -> ExitCode {
    install_interrupt_handler();
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!(
                "error: {}",
                gearchaos::study::error::escape_controls(&e.to_string())
            );
            ExitCode::from(e.exit_code())
        }
    }
}

//! The `gearchaos` command line: parses, calls the library, prints.
use anyhow::Context as _;
use clap::{Parser, Subcommand};
use gearchaos::analysis::analyse_point;
use gearchaos::output::{write_point, PointSummary};
use gearchaos::params;
use gearchaos::study::{Study, StudyError};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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
    /// Simulate one operating point: motion class, LLE, dynamic load, files and plots.
    Simulate {
        #[command(flatten)]
        common: Common,
        /// Mesh frequency ratio Omega = w_h / w_n (overrides the study).
        #[arg(long)]
        omega: Option<f64>,
        /// Pinion speed in rpm (overrides the study).
        #[arg(long)]
        rpm: Option<f64>,
        /// Output folder (default: results/<study name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the summary JSON instead of text.
        #[arg(long)]
        json: bool,
    },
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
            let r = analyse_point(
                &study.groups,
                study.omega,
                None,
                &study.solver,
                &study.classify,
            )
            .with_context(|| format!("simulating {} at Omega = {}", study.file, study.omega))?;
            let dir = out.unwrap_or_else(|| default_out(&study));
            let summary: PointSummary = write_point(&dir, &study, &r)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&summary)?);
            } else {
                println!("{}", summary.human());
                println!("  results in      {}", dir.display());
            }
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

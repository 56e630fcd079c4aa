//! `jkrdem`: the command line. A thin shell over the library: parse, run, print.

use clap::{Parser, Subcommand};
use jkrdem::cli::{impact_csv, quick_fit_csv, sticking_csv, ImpactArgs, KnownArgs};
use jkrdem::engine::sticking::DEFAULT_REL_TOL;
use std::path::PathBuf;
use std::process::ExitCode;

/// Fast adhesive (JKR) DEM for fine, sticky powders. SI units throughout.
#[derive(Parser)]
#[command(name = "jkrdem", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Normal impacts at the given speeds; CSV on stdout.
    Impact {
        #[command(flatten)]
        args: ImpactArgs,
        /// Incident speeds \[m/s\], comma separated.
        #[arg(long, value_delimiter = ',', required = true, allow_hyphen_values = true)]
        velocity: Vec<f64>,
    },
    /// The sticking velocity (speed above which the particle rebounds); CSV on stdout.
    Sticking {
        #[command(flatten)]
        args: ImpactArgs,
        /// Relative tolerance of the search.
        #[arg(long, default_value_t = DEFAULT_REL_TOL, allow_hyphen_values = true)]
        rel_tol: f64,
    },
    /// Fit damping and the identifiable combination gamma^(5/6) E^(-1/3) to restitution
    /// data: a fit study (`kind = "fit"`), or `--data FILE.csv` with the known properties
    /// as flags (CSV rows name,value,sd on stdout).
    Fit {
        /// The study file (TOML), or none with --data.
        #[arg(required_unless_present = "data", conflicts_with = "data")]
        study: Option<PathBuf>,
        /// Measured data (header v_in,e or v_in,e,e_sd).
        #[arg(long)]
        data: Option<PathBuf>,
        #[command(flatten)]
        known: KnownArgs,
        /// Output folder of a study (default: the study's `output`, else out/<name>).
        #[arg(long, conflicts_with = "data")]
        output: Option<PathBuf>,
    },
    /// Run a deposition packing study (`kind = "packing"`), with a progress bar.
    Pack {
        /// The study file (TOML).
        study: PathBuf,
        /// Output folder (default: the study's `output`, else out/<name>).
        #[arg(long)]
        output: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Run a reduction study (`kind = "reduce"`): how far can the stiffness go?
    Reduce {
        /// The study file (TOML).
        study: PathBuf,
        /// Output folder (default: the study's `output`, else out/<name>).
        #[arg(long)]
        output: Option<PathBuf>,
    },
    /// Run a study file of any kind; results go into the output folder it names.
    Run {
        /// The study file (TOML).
        study: PathBuf,
        /// Output folder (default: the study's `output`, else out/<name>).
        #[arg(long)]
        output: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Run only share K of N of an uncertainty study's samples (K = 0..N-1).
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
    },
    /// Merge the shard stores of an uncertainty study into the results of a single run.
    Merge {
        /// The study file (TOML).
        study: PathBuf,
        /// Output folder holding the shards (default: as for run).
        #[arg(long)]
        output: Option<PathBuf>,
    },
}

fn print_outcome(o: jkrdem::study::StudyOutcome) {
    println!("{}", o.summary);
    println!("results written to {}/", o.output.display());
    for f in &o.files {
        println!("  {}", f.display());
    }
}

/// Run a study (checking its kind if the subcommand names one) and say where the results went.
fn run_kind(
    study: &std::path::Path,
    output: Option<&std::path::Path>,
    progress: bool,
    kind: Option<&str>,
) -> jkrdem::Result<()> {
    if let Some(k) = kind {
        jkrdem::study::file::expect_kind(study, k)?;
    }
    jkrdem::study::run_study(study, output, progress).map(print_outcome)
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return ExitCode::from(if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    2
                } else {
                    0
                });
            }
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: invalid arguments");
            eprintln!("{first} (see jkrdem --help)");
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Impact { args, velocity } => impact_csv(&args, &velocity).map(|s| print!("{s}")),
        Command::Sticking { args, rel_tol } => sticking_csv(&args, rel_tol).map(|s| print!("{s}")),
        Command::Fit { study: Some(study), output, .. } => run_kind(&study, output.as_deref(), true, Some("fit")),
        Command::Fit { study: None, data, known, .. } => {
            let data = data.expect("clap requires a study or --data");
            quick_fit_csv(&data, &known).map(|s| print!("{s}"))
        }
        Command::Pack { study, output, quiet } => run_kind(&study, output.as_deref(), !quiet, Some("packing")),
        Command::Reduce { study, output } => run_kind(&study, output.as_deref(), true, Some("reduce")),
        Command::Run { study, output, quiet, shard: None } => run_kind(&study, output.as_deref(), !quiet, None),
        Command::Run { study, output, quiet, shard: Some(s) } => {
            jkrdem::study::uq::run_file(&study, output.as_deref(), !quiet, Some(&s)).map(print_outcome)
        }
        Command::Merge { study, output } => jkrdem::study::uq::merge_file(&study, output.as_deref()).map(print_outcome),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

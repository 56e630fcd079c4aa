//! `jkrdem`: the command line. A thin shell over the library: parse, run, print.

use clap::{Parser, Subcommand};
use jkrdem::cli::{impact_csv, sticking_csv, ImpactArgs};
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
        /// Incident speeds [m/s], comma separated.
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
    /// Run a study file; results go into the output folder it names.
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
        Command::Run { study, output, quiet, shard } => match shard {
            None => jkrdem::study::run_study(&study, output.as_deref(), !quiet),
            Some(s) => jkrdem::study::uq::run_file(&study, output.as_deref(), !quiet, Some(&s)),
        }
        .map(print_outcome),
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

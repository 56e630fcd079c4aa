//! `jkrdem`: the command line. A thin shell over the library: parse, run, print.

mod cli;

use clap::{Parser, Subcommand};
use cli::args::{impact_csv, quick_fit_csv, sticking_csv, ImpactArgs, KnownArgs};
use cli::progress::{install_interrupt, Bars};
use jkrdem::scene::impact::sticking::DEFAULT_REL_TOL;
use jkrdem::study::uq::shard::Shard;
use jkrdem::study::{run_study, RunOptions, StudyOutcome};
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

fn print_outcome(o: StudyOutcome) -> jkrdem::Result<()> {
    let mut text = format!("{}\nresults written to {}/\n", o.summary, o.output.display());
    for f in &o.files {
        text.push_str(&format!("  {}\n", f.display()));
    }
    emit(&text)
}

/// Run a study file with `opts`, with progress bars unless `quiet`, and say where the
/// results went.
fn run_file(study: &std::path::Path, opts: RunOptions, quiet: bool) -> jkrdem::Result<()> {
    install_interrupt();
    run_study(study, &opts, &Bars::new(quiet)).and_then(print_outcome)
}

/// clap's whole error message in one line: the error, then every item it lists (the
/// missing arguments, the allowed values), without the usage and the help hint.
fn one_line(text: &str) -> String {
    let mut lines = text
        .lines()
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .map(str::trim)
        .filter(|l| !l.is_empty());
    let head = lines.next().unwrap_or("error: invalid arguments").to_string();
    let rest: Vec<&str> = lines.collect();
    if rest.is_empty() {
        format!("{head} (see jkrdem --help)")
    } else {
        format!("{head} {} (see jkrdem --help)", rest.join(", "))
    }
}

/// Write `text` to stdout. A closed pipe (`jkrdem impact ... | head -1`) ends quietly;
/// any other failure (a full disk) is an error.
fn emit(text: &str) -> jkrdem::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(jkrdem::Error::io("cannot write to standard output", e)),
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if !e.use_stderr() => {
            // --help, --version: clap's text on stdout.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("{}", one_line(&e.render().to_string()));
            return ExitCode::from(2);
        }
    };
    let opts = |output: Option<PathBuf>, expect_kind: Option<&'static str>| RunOptions {
        output,
        expect_kind,
        ..RunOptions::default()
    };
    let result = match cli.command {
        Command::Impact { args, velocity } => impact_csv(&args, &velocity).and_then(|s| emit(&s)),
        Command::Sticking { args, rel_tol } => sticking_csv(&args, rel_tol).and_then(|s| emit(&s)),
        Command::Fit { study: Some(study), output, .. } => run_file(&study, opts(output, Some("fit")), false),
        Command::Fit { study: None, data: Some(data), known, .. } => {
            quick_fit_csv(&data, &known).and_then(|s| emit(&s))
        }
        Command::Fit { study: None, data: None, .. } => {
            Err(jkrdem::Error::Input("fit: give a study file or --data FILE.csv".into()))
        }
        Command::Pack { study, output, quiet } => run_file(&study, opts(output, Some("packing")), quiet),
        Command::Reduce { study, output } => run_file(&study, opts(output, Some("reduce")), false),
        Command::Run { study, output, quiet, shard } => match shard.as_deref().map(Shard::parse).transpose() {
            Ok(shard) => run_file(&study, RunOptions { shard, ..opts(output, None) }, quiet),
            Err(e) => Err(e.into()),
        },
        Command::Merge { study, output } => run_file(&study, RunOptions { merge: true, ..opts(output, None) }, true),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

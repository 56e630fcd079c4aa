//! `jkrdem`: the command line. A thin shell over the library: parse, run, print.

mod cli;

use clap::{Parser, Subcommand};
use cli::args::{impact_csv, oblique_csv, quick_fit_csv, sticking_csv, ImpactArgs, KnownArgs, ObliqueArgs};
use cli::progress::{install_interrupt, Bars};
use jkrdem::scene::impact::sticking::DEFAULT_REL_TOL;
use jkrdem::study::budget::{Budget, GIB};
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
    /// Oblique particle-wall and particle-particle impacts (normal and tangential
    /// restitution, rebound angle and spin); CSV on stdout (docs/oblique.md).
    Oblique {
        #[command(flatten)]
        args: ImpactArgs,
        #[command(flatten)]
        oblique: ObliqueArgs,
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
        #[command(flatten)]
        out: OutArgs,
    },
    /// Run a deposition packing study (`kind = "packing"`).
    Pack {
        /// The study file (TOML).
        study: PathBuf,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Run a reduction study (`kind = "reduce"`): how far can the stiffness go?
    Reduce {
        /// The study file (TOML).
        study: PathBuf,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Run a study file of any kind; results go into the output folder it names.
    Run {
        /// The study file (TOML).
        study: PathBuf,
        #[command(flatten)]
        out: OutArgs,
        /// Run only share K of N of an uncertainty study's samples (K = 0..N-1).
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
    },
    /// Write a study's or a fit's parameter set for another DEM code, with a check deck.
    Export {
        #[command(subcommand)]
        peer: ExportPeer,
    },
    /// Read another DEM code's contact parameters into this model's terms.
    Import {
        #[command(subcommand)]
        peer: ImportPeer,
    },
    /// Merge the shard stores of an uncertainty study into the results of a single run.
    Merge {
        /// The study file (TOML).
        study: PathBuf,
        #[command(flatten)]
        out: OutArgs,
    },
}

/// The peers `export` writes for.
#[derive(Subcommand)]
enum ExportPeer {
    /// LAMMPS pair_style granular: an include file, a check deck (in.check_impacts)
    /// and this model's expected e(v) (docs/lammps.md).
    Lammps(cli::peer::ExportArgs),
}

/// The peers `import` reads.
#[derive(Subcommand)]
enum ImportPeer {
    /// A LAMMPS `pair_coeff ... jkr` line: e(v), sticking velocity, alpha, and the
    /// distance from the reductions of the real set (docs/lammps.md).
    Lammps(cli::peer::ImportArgs),
}

/// Where a study's results go, and how it reports.
#[derive(clap::Args)]
struct OutArgs {
    /// Output folder (default: the study's `output`, else out/<name>).
    #[arg(long)]
    output: Option<PathBuf>,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
    /// Replace the results of another study in the output folder (default: refuse).
    #[arg(long)]
    overwrite: bool,
    /// Memory limit [GiB] a study's estimate is checked against before it runs
    /// (default: 3/4 of this machine's memory).
    #[arg(long, value_name = "GIB", allow_hyphen_values = true)]
    max_memory: Option<f64>,
}

impl OutArgs {
    fn options(&self, expect_kind: Option<&'static str>) -> jkrdem::Result<RunOptions> {
        let budget = match self.max_memory {
            None => Budget::default(),
            Some(g) => Budget { max_memory: jkrdem::error::check::positive("--max-memory", g)? * GIB },
        };
        Ok(RunOptions {
            output: self.output.clone(),
            expect_kind,
            overwrite: self.overwrite,
            budget,
            ..RunOptions::default()
        })
    }
}

fn print_outcome(o: StudyOutcome) -> jkrdem::Result<()> {
    for w in &o.warnings {
        eprintln!("{w}");
    }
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
    // `jkrdem help --help` (or `help impact -h`) means help: clap's help subcommand
    // takes no flags, so drop them.
    let mut args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    if args.get(1).is_some_and(|a| a == "help") {
        args.retain(|a| a != "--help" && a != "-h");
    }
    let cli = match Cli::try_parse_from(args) {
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
    let result = match cli.command {
        Command::Impact { args, velocity } => impact_csv(&args, &velocity).and_then(|s| emit(&s)),
        Command::Oblique { args, oblique } => oblique_csv(&args, &oblique).and_then(|s| emit(&s)),
        Command::Sticking { args, rel_tol } => sticking_csv(&args, rel_tol).and_then(|s| emit(&s)),
        Command::Fit { study: Some(study), out, .. } => {
            out.options(Some("fit")).and_then(|o| run_file(&study, o, out.quiet))
        }
        Command::Fit { study: None, data: Some(data), known, .. } => {
            quick_fit_csv(&data, &known).and_then(|s| emit(&s))
        }
        Command::Fit { study: None, data: None, .. } => {
            Err(jkrdem::Error::Input("fit: give a study file or --data FILE.csv".into()))
        }
        Command::Pack { study, out } => out.options(Some("packing")).and_then(|o| run_file(&study, o, out.quiet)),
        Command::Reduce { study, out } => out.options(Some("reduce")).and_then(|o| run_file(&study, o, out.quiet)),
        Command::Run { study, out, shard } => shard
            .as_deref()
            .map(Shard::parse)
            .transpose()
            .map_err(jkrdem::Error::from)
            .and_then(|shard| Ok(RunOptions { shard, ..out.options(None)? }))
            .and_then(|o| run_file(&study, o, out.quiet)),
        Command::Export { peer: ExportPeer::Lammps(a) } => cli::peer::export_lammps(&a).and_then(|s| emit(&s)),
        Command::Import { peer: ImportPeer::Lammps(a) } => cli::peer::import_lammps(&a).and_then(|s| emit(&s)),
        Command::Merge { study, out } => {
            out.options(None).and_then(|o| run_file(&study, RunOptions { merge: true, ..o }, out.quiet))
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

//! `jkrdem`: the command line. A thin shell over the library: parse, run, print.

mod cli;

use clap::{Parser, Subcommand};
use cli::args::{impact_csv, oblique_csv, quick_fit_csv, sticking_csv, ImpactArgs, KnownArgs, ObliqueArgs};
use cli::progress::{install_interrupt, Bars};
use jkrdem::scene::impact::sticking::DEFAULT_REL_TOL;
use jkrdem::study::budget::{Budget, GIB};
use jkrdem::study::overrides::Override;
use jkrdem::study::shard::Shard;
use jkrdem::study::{run_study, RunOptions, StudyOutcome};
use std::path::PathBuf;
use std::process::ExitCode;

/// Fast adhesive (JKR) DEM for fine, sticky powders. SI units throughout.
#[derive(Parser)]
#[command(name = "jkrdem", version, about, arg_required_else_help = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Threads to run on, 1 to 1024 (default: this machine's cores, or
    /// RAYON_NUM_THREADS). Results do not depend on it; the outputs record it.
    #[arg(long, global = true, value_name = "N", allow_hyphen_values = true)]
    threads: Option<usize>,
}

/// The most threads `--threads` takes.
const MAX_THREADS: usize = 1024;

/// Size rayon's global pool (and thus a packing's team) to `--threads N`, checked to be
/// in 1..=MAX_THREADS; without the flag, rayon's default (the cores).
fn set_threads(threads: Option<usize>) -> jkrdem::Result<()> {
    let Some(n) = threads else { return Ok(()) };
    if !(1..=MAX_THREADS).contains(&n) {
        return Err(jkrdem::error::InvalidParam::new("--threads", n, format!("an integer in 1..={MAX_THREADS}")).into());
    }
    rayon::ThreadPoolBuilder::new().num_threads(n).build_global().map_err(|e| {
        jkrdem::Error::io(format!("--threads {n}: cannot start the thread pool"), std::io::Error::other(e))
    })
}

#[derive(Subcommand)]
enum Command {
    /// Normal impacts at the given speeds; CSV on stdout.
    Impact {
        #[command(flatten)]
        args: ImpactArgs,
        /// Incident speeds [m/s], comma separated (old spelling: --velocity).
        #[arg(
            long = "speed",
            visible_alias = "velocity",
            alias = "speeds",
            value_delimiter = ',',
            required = true,
            allow_hyphen_values = true
        )]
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
    /// Check a study file without running it: parse, validate and plan it, print its
    /// work, the expected wall time on this machine, memory and the output folder.
    /// Creates and writes nothing; exit 0, or 2 with the error (docs/study-files.md).
    Check {
        /// The study file (TOML).
        study: PathBuf,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Rebuild a study output folder's page, report.html (after a merge of shards, say):
    /// the answer, warnings, charts, table heads and provenance (docs/report.md).
    Report {
        /// The study's output folder.
        folder: PathBuf,
    },
}

/// `jkrdem check`: the report on stdout; a folder `run` would refuse is the error.
fn check_file(study: &std::path::Path, opts: &RunOptions) -> jkrdem::Result<()> {
    let report = jkrdem::study::check::check_study(study, opts)?;
    emit(&report.text)?;
    report.refusal.map_or(Ok(()), Err)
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
    /// Replace a value of the study file by its dotted key (repeatable):
    /// `--set deposition.count=500 --set contact.resistance.mu=0.2`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

impl OutArgs {
    fn options(&self, expect_kind: Option<&'static str>) -> jkrdem::Result<RunOptions> {
        let budget = match self.max_memory {
            None => Budget::default(),
            Some(g) => Budget { max_memory: jkrdem::error::check::positive("--max-memory", g)? * GIB },
        };
        let overrides = self.set.iter().map(|s| Override::parse(s)).collect::<jkrdem::Result<Vec<_>>>()?;
        Ok(RunOptions {
            output: self.output.clone(),
            expect_kind,
            overwrite: self.overwrite,
            budget,
            overrides,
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
    run_study(study, &opts, &Bars::new(quiet)?).and_then(print_outcome)
}

/// The help command of the subcommand the arguments name (`jkrdem impact --help`,
/// `jkrdem export lammps --help`; `jkrdem --help` when they name none).
fn help_of(args: &[std::ffi::OsString]) -> String {
    use clap::CommandFactory;
    let mut cmd = Cli::command();
    let mut path = vec!["jkrdem".to_string()];
    for a in args.iter().skip(1) {
        let Some(sub) = a.to_str().and_then(|a| cmd.find_subcommand(a)).cloned() else { break };
        path.push(sub.get_name().to_string());
        cmd = sub;
    }
    format!("{} --help", path.join(" "))
}

/// clap's whole error message in one line: the error, then every item it lists (the
/// missing arguments, the allowed values), without the usage and the help hint, then
/// where to look (`help`: the subcommand's help command).
fn one_line(text: &str, help: &str) -> String {
    let mut lines = text
        .lines()
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .map(str::trim)
        .filter(|l| !l.is_empty());
    let head = lines.next().unwrap_or("error: invalid arguments").to_string();
    let rest: Vec<&str> = lines.collect();
    if rest.is_empty() {
        format!("{head} (see {help})")
    } else {
        format!("{head} {} (see {help})", rest.join(", "))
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
    let help = help_of(&args);
    // The spelling of `impact --speed` the user wrote (old: --velocity), for its errors.
    let speed_flag = ["--velocity", "--speeds"]
        .into_iter()
        .find(|f| args.iter().any(|a| a.to_str().is_some_and(|a| a == *f || a.starts_with(&format!("{f}=")))))
        .unwrap_or("--speed");
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) if !e.use_stderr() => {
            // --help, --version: clap's text on stdout.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            // `jkrdem` (or `jkrdem export`) alone: the usage, on stderr, exit 2.
            eprint!("{}", e.render());
            return ExitCode::from(2);
        }
        Err(e) => {
            eprintln!("{}", one_line(&e.render().to_string(), &help));
            return ExitCode::from(2);
        }
    };
    if let Err(e) = set_threads(cli.threads) {
        eprintln!("error: {e}");
        return ExitCode::from(e.exit_code() as u8);
    }
    let result = match cli.command {
        Command::Impact { args, velocity } => impact_csv(&args, &velocity, speed_flag).and_then(|s| emit(&s)),
        Command::Oblique { args, oblique } => oblique_csv(&args, &oblique).and_then(|s| emit(&s)),
        Command::Sticking { args, rel_tol } => sticking_csv(&args, rel_tol).and_then(|s| emit(&s)),
        Command::Fit { study: Some(study), out, known, .. } => match known.given() {
            Some(flag) => Err(jkrdem::error::InvalidParam::new(
                flag,
                "given with a study file",
                "only with --data (a fit study names its particle and partner itself)",
            )
            .into()),
            None => out.options(Some("fit")).and_then(|o| run_file(&study, o, out.quiet)),
        },
        Command::Fit { study: None, data: Some(data), known, out } => {
            quick_fit_csv(&data, &known, out.output.as_deref(), out.overwrite).and_then(|s| emit(&s))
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
        Command::Check { study, out } => out.options(None).and_then(|o| check_file(&study, &o)),
        Command::Report { folder } => jkrdem::report::page::write(&folder, None)
            .and_then(|p| emit(&format!("report written to {}\n", p.display()))),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            match &e {
                // A flag out of range: where its range is described.
                jkrdem::Error::Param(p) if p.field.starts_with("--") => eprintln!("error: {e} (see {help})"),
                _ => eprintln!("error: {e}"),
            }
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

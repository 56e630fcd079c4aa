//! `jkrdem._jkrdem`: the Python extension module behind the `jkrdem` package.
//!
//! The keyword arguments are parsed by the command line's own clap types
//! (`src/cli/args.rs`, compiled in here), so their names, defaults and checks are the
//! CLI's; the computation is the library's, run with the GIL released.

// The CLI's argument module, shared verbatim; not every function of it is used here.
#[allow(dead_code)]
#[path = "../../src/cli/args.rs"]
mod args;

use args::{ImpactArgs, KnownArgs, ObliqueArgs};
use clap::{ArgAction, Args, Command, FromArgMatches};
use jkrdem::observe::Observer;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyKeyboardInterrupt, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

pyo3::create_exception!(
    _jkrdem,
    SimulationError,
    pyo3::exceptions::PyRuntimeError,
    "A simulation that failed: a result the model does not resolve in double precision."
);

/// A library error as the Python exception it is: bad input is a `ValueError` with the
/// CLI's one-line message, a failed simulation a `SimulationError`, an interrupted run a
/// `KeyboardInterrupt`, anything else (a file that cannot be written) an `OSError`.
///
/// The typed error rides along as attributes: a parameter out of range sets `field`,
/// `value`, `allowed` (and `file`, or `None`) on the `ValueError`; a `SimulationError`
/// has `kind`: the engine's failure (`overlap`, `step_too_long`, `non_finite`,
/// `lost_contact`, `param`), `scene` or `analysis`.
fn to_py(e: jkrdem::Error) -> PyErr {
    use jkrdem::Error as E;
    let err = match &e {
        E::Simulation(_) | E::Scene(_) | E::Analysis(_) => SimulationError::new_err(e.to_string()),
        E::Cancelled => PyKeyboardInterrupt::new_err(e.to_string()),
        E::Io { .. } => pyo3::exceptions::PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    };
    Python::attach(|py| {
        let v = err.value(py);
        // Best effort: an attribute that cannot be set leaves the message as it is.
        let _ = match &e {
            E::Param(p) => v
                .setattr("field", &p.field)
                .and_then(|_| v.setattr("value", &p.value))
                .and_then(|_| v.setattr("allowed", &p.allowed))
                .and_then(|_| v.setattr("file", p.file.as_deref())),
            E::Simulation(f) => v.setattr("kind", f.error.kind()),
            E::Scene(_) => v.setattr("kind", "scene"),
            E::Analysis(_) => v.setattr("kind", "analysis"),
            _ => Ok(()),
        };
    });
    err
}

/// clap's error as one line without the usage and the help hint (the CLI's `one_line`,
/// less its pointer to `--help`), and without the leading `error: `.
fn clap_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let mut lines = text
        .lines()
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .map(str::trim)
        .filter(|l| !l.is_empty());
    let head = lines.next().unwrap_or("error: invalid arguments");
    let head = head.strip_prefix("error: ").unwrap_or(head).to_string();
    let rest: Vec<&str> = lines.collect();
    if rest.is_empty() {
        head
    } else {
        format!("{head} {}", rest.join(", "))
    }
}

/// clap's names of flags as Python's keywords: `'--surface-energy <SURFACE_ENERGY>'`
/// becomes `'surface_energy'`.
fn python_names(line: &str) -> String {
    let mut out = String::new();
    let mut rest = line;
    while let Some(i) = rest.find("--") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 2..];
        let end = after.find(|c: char| !(c.is_ascii_alphanumeric() || c == '-')).unwrap_or(after.len());
        let name = &after[..end];
        out.push_str(&if name == "break" { "break_rule".to_string() } else { name.replace('-', "_") });
        rest = &after[end..];
        // The value placeholder clap writes after a flag (` <SURFACE_ENERGY>`, `...`).
        if let Some(p) = rest.strip_prefix(' ').filter(|p| p.starts_with('<')) {
            if let Some(j) = p.find('>') {
                rest = p[j + 1..].strip_prefix("...").unwrap_or(&p[j + 1..]);
            }
        }
    }
    out.push_str(rest);
    out
}

/// One value of a keyword argument as the text clap parses: numbers written so that
/// they read back exactly, sequences comma separated.
fn value_text(v: &Bound<'_, PyAny>, func: &str, key: &str) -> PyResult<String> {
    if let Ok(s) = v.cast::<PyString>() {
        return s.extract::<String>();
    }
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!("{func}() keyword '{key}' takes a number, not a bool")));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(format!("{x:?}"));
    }
    if let Ok(xs) = v.extract::<Vec<f64>>() {
        return Ok(xs.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(","));
    }
    Err(PyTypeError::new_err(format!(
        "{func}() keyword '{key}' takes a number, a string or a sequence of numbers, not {}",
        v.get_type().name()?
    )))
}

/// Parse Python keyword arguments with the clap command `cmd` as the CLI parses its
/// flags: `surface_energy=0.05` is `--surface-energy 0.05`, `no_rolling=True` is
/// `--no-rolling`, `None` leaves a flag out. An unknown keyword is a `TypeError`
/// naming it, a missing required one a `TypeError` with clap's message, any other
/// refusal (a bad value, conflicting keywords) a `ValueError` with clap's message.
fn parse_flags<T: FromArgMatches>(cmd: &Command, func: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<T> {
    let mut argv: Vec<String> = Vec::new();
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            // `break` is a Python keyword: `break_rule=` spells `--break`.
            let long = if key == "break_rule" { "break".to_string() } else { key.replace('_', "-") };
            let Some(arg) = cmd.get_arguments().find(|a| a.get_long() == Some(long.as_str())) else {
                return Err(PyTypeError::new_err(format!("{func}() got an unexpected keyword argument '{key}'")));
            };
            if v.is_none() {
                continue;
            }
            if matches!(arg.get_action(), ArgAction::SetTrue) {
                let on: bool = v
                    .extract()
                    .map_err(|_| PyTypeError::new_err(format!("{func}() keyword '{key}' takes True or False")))?;
                if on {
                    argv.push(format!("--{long}"));
                }
                continue;
            }
            argv.push(format!("--{long}={}", value_text(&v, func, &key)?));
        }
    }
    let matches = cmd.clone().try_get_matches_from(argv).map_err(|e| {
        let line = python_names(&clap_line(&e));
        match e.kind() {
            clap::error::ErrorKind::MissingRequiredArgument => PyTypeError::new_err(format!("{func}(): {line}")),
            _ => PyValueError::new_err(format!("{func}(): {line}")),
        }
    })?;
    T::from_arg_matches(&matches).map_err(|e| PyValueError::new_err(clap_line(&e)))
}

/// The clap command of a function's keywords, built once (building it is most of the
/// cost of parsing them): `make` adds the arguments to an empty command named `func`.
fn command(cell: &'static OnceLock<Command>, func: &'static str, make: fn(Command) -> Command) -> &'static Command {
    cell.get_or_init(|| {
        let mut c = make(Command::new(func)).no_binary_name(true).disable_help_flag(true);
        c.build();
        c
    })
}

static IMPACT: OnceLock<Command> = OnceLock::new();
static STICKING: OnceLock<Command> = OnceLock::new();
static OBLIQUE: OnceLock<Command> = OnceLock::new();
static FIT: OnceLock<Command> = OnceLock::new();

/// `impact`'s keywords: the CLI's `ImpactArgs`.
fn impact_command() -> &'static Command {
    command(&IMPACT, "impact", ImpactArgs::augment_args)
}

/// `oblique`'s keywords: the CLI's `ImpactArgs` and `ObliqueArgs`.
fn oblique_command() -> &'static Command {
    command(&OBLIQUE, "oblique", |c| ObliqueArgs::augment_args(ImpactArgs::augment_args(c)))
}

/// `fit`'s keywords: the CLI's `KnownArgs`.
fn fit_command() -> &'static Command {
    command(&FIT, "fit", KnownArgs::augment_args)
}

/// The flags of an impact (the CLI's `ImpactArgs`), parsed from keywords.
fn impact_args(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<ImpactArgs> {
    parse_flags(impact_command(), "impact", kwargs)
}

/// `velocities` as a slice: 1-D float64 (the Python side converts what is safe).
fn speeds<'a>(v: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
    v.as_slice()
        .map_err(|_| PyValueError::new_err("velocities: expected a contiguous 1-D array of speeds [m/s], shape (n,)"))
}

/// Impacts per chunk of a long `impact` call (between two chunks Ctrl-C is seen).
const IMPACT_CHUNK: usize = 4096;

/// Normal impacts at the speeds `velocities` [m/s]; keywords as the flags of
/// `jkrdem impact`. Returns the columns of its CSV.
#[pyfunction]
#[pyo3(signature = (velocities, **flags))]
fn impact<'py>(
    py: Python<'py>,
    velocities: PyReadonlyArray1<'py, f64>,
    flags: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let a = impact_args(flags)?;
    let v = speeds(&velocities)?;
    // Every speed checked before any impact runs; then the impacts in chunks, the GIL
    // released for each, so a long call stops on Ctrl-C (KeyboardInterrupt) between
    // two chunks. The impacts are independent: the rows do not depend on the chunking.
    let model = a.model().map_err(to_py)?;
    for &s in v {
        model.check_speed("velocities", s).map_err(|e| to_py(e.into()))?;
    }
    let mut rows = Vec::with_capacity(v.len());
    for chunk in v.chunks(IMPACT_CHUNK) {
        rows.extend(py.detach(|| args::impact_rows(&a, chunk, "velocities")).map_err(to_py)?);
        py.check_signals()?;
    }
    let out = PyDict::new(py);
    for (j, name) in jkrdem::study::sweep::IMPACT_HEADER.iter().enumerate() {
        let col: Vec<f64> = rows.iter().map(|r| r[j]).collect();
        match *name {
            "stuck" => out.set_item(name, PyArray1::from_vec(py, col.iter().map(|&x| x != 0.0).collect()))?,
            "steps" => out.set_item(name, PyArray1::from_vec(py, col.iter().map(|&x| x as i64).collect()))?,
            _ => out.set_item(name, PyArray1::from_vec(py, col))?,
        }
    }
    Ok(out)
}

/// The sticking velocity [m/s]; keywords as the flags of `jkrdem sticking`.
#[pyfunction]
#[pyo3(signature = (**flags))]
fn sticking_velocity(py: Python<'_>, flags: Option<&Bound<'_, PyDict>>) -> PyResult<f64> {
    // `--rel-tol` is the subcommand's own flag, beside the impact flags.
    let cmd = command(&STICKING, "sticking_velocity", |c| {
        ImpactArgs::augment_args(c).arg(
            clap::Arg::new("rel_tol")
                .long("rel-tol")
                .value_parser(clap::value_parser!(f64))
                .allow_hyphen_values(true)
                .default_value(rel_tol_default()),
        )
    });
    let (a, rel_tol) = parse_flags::<WithRelTol>(cmd, "sticking_velocity", flags).map(|w| (w.args, w.rel_tol))?;
    let text = py.detach(|| args::sticking_csv(&a, rel_tol)).map_err(to_py)?;
    text.lines()
        .nth(1)
        .and_then(|l| l.trim().parse::<f64>().ok())
        .ok_or_else(|| SimulationError::new_err(format!("sticking: unexpected output {text:?}")))
}

/// The CLI's default `--rel-tol`, as text.
fn rel_tol_default() -> &'static str {
    static D: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    D.get_or_init(|| jkrdem::scene::impact::sticking::DEFAULT_REL_TOL.to_string())
}

/// The impact flags and `--rel-tol`.
struct WithRelTol {
    args: ImpactArgs,
    rel_tol: f64,
}

impl FromArgMatches for WithRelTol {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        Ok(Self {
            args: ImpactArgs::from_arg_matches(m)?,
            rel_tol: *m.get_one::<f64>("rel_tol").expect("--rel-tol has a default"),
        })
    }
    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

/// The impact flags and the oblique ones.
struct WithOblique {
    args: ImpactArgs,
    oblique: ObliqueArgs,
}

impl FromArgMatches for WithOblique {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        Ok(Self { args: ImpactArgs::from_arg_matches(m)?, oblique: ObliqueArgs::from_arg_matches(m)? })
    }
    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

/// Oblique impacts; keywords as the flags of `jkrdem oblique`. Returns the columns of
/// its CSV (every column a float64 array).
#[pyfunction]
#[pyo3(signature = (**flags))]
fn oblique<'py>(py: Python<'py>, flags: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyDict>> {
    let w: WithOblique = parse_flags(oblique_command(), "oblique", flags)?;
    let text = py.detach(|| args::oblique_csv(&w.args, &w.oblique)).map_err(to_py)?;
    csv_columns(py, &text)
}

/// A CSV text with a header as a dict of columns: float64 arrays (an empty cell is
/// NaN), or a list of strings for a column of words (`regime`).
fn csv_columns<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyDict>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let mut cols: Vec<Vec<&str>> = vec![Vec::new(); header.len()];
    for line in lines.filter(|l| !l.is_empty()) {
        for (c, cell) in cols.iter_mut().zip(line.split(',')) {
            c.push(cell.trim());
        }
    }
    let out = PyDict::new(py);
    for (name, col) in header.into_iter().zip(cols) {
        let nums: Option<Vec<f64>> =
            col.iter().map(|c| if c.is_empty() { Some(f64::NAN) } else { c.parse::<f64>().ok() }).collect();
        match nums {
            Some(v) => out.set_item(name, PyArray1::from_vec(py, v))?,
            None => out.set_item(name, PyList::new(py, col)?)?,
        }
    }
    Ok(out)
}

/// A fit of damping and the identifiable combination to restitution data `e` at the
/// speeds `v_in` [m/s] (optional `e_sd`); keywords as the known-property flags of
/// `jkrdem fit --data`.
#[pyfunction]
#[pyo3(signature = (v_in, e, e_sd=None, **known))]
fn fit<'py>(
    py: Python<'py>,
    v_in: Vec<f64>,
    e: Vec<f64>,
    e_sd: Option<Vec<f64>>,
    known: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    use jkrdem::study::fit::{quick_fit, FitData};
    let k: KnownArgs = parse_flags(fit_command(), "fit", known)?;
    let run = || -> jkrdem::Result<_> {
        let (_, _, known) = k.known("required")?;
        let d = FitData::new(v_in, e, e_sd, None, "data")?;
        quick_fit(&d, &known)
    };
    let f = py.detach(run).map_err(to_py)?;
    let values = PyDict::new(py);
    let sd = PyDict::new(py);
    for (n, v, s) in &f.rows {
        values.set_item(n, v)?;
        sd.set_item(n, s)?;
    }
    let out = PyDict::new(py);
    out.set_item("values", values)?;
    out.set_item("sd", sd)?;
    out.set_item("misfit", PyList::new(py, &f.misfit)?)?;
    out.set_item("warnings", PyList::new(py, &f.warnings)?)?;
    let id = PyDict::new(py);
    id.set_item("determined", PyList::new(py, &f.identifiability.determined)?)?;
    id.set_item("not_determined", PyList::new(py, &f.identifiability.not_determined)?)?;
    id.set_item("statement", &f.identifiability.statement)?;
    let ridge: Vec<[f64; 2]> = f.identifiability.ridge.iter().map(|(e, g)| [*e, *g]).collect();
    id.set_item("ridge", PyList::new(py, &ridge)?)?;
    out.set_item("identifiability", id)?;
    Ok(out)
}

/// Progress of a study for Python: a bar on stderr when stderr is a terminal, nothing
/// otherwise; cancelled when the calling thread saw Ctrl-C.
struct PyProgress {
    show: bool,
    cancel: AtomicBool,
    total: AtomicU64,
    done: AtomicU64,
    label: Mutex<String>,
    last: Mutex<Instant>,
}

impl PyProgress {
    fn new(show: bool) -> Self {
        Self {
            show,
            cancel: AtomicBool::new(false),
            total: AtomicU64::new(0),
            done: AtomicU64::new(0),
            label: Mutex::new(String::new()),
            last: Mutex::new(Instant::now()),
        }
    }

    fn draw(&self, force: bool) {
        if !self.show {
            return;
        }
        let Ok(mut last) = self.last.try_lock() else { return };
        if !force && last.elapsed() < Duration::from_millis(100) {
            return;
        }
        *last = Instant::now();
        let (d, t) = (self.done.load(Ordering::Relaxed), self.total.load(Ordering::Relaxed).max(1));
        let w = 30usize;
        let fill = ((d.min(t) as f64 / t as f64) * w as f64) as usize;
        let label = self.label.lock().map(|l| l.clone()).unwrap_or_default();
        let mut err = std::io::stderr().lock();
        let _ = write!(err, "\r{label} [{}{}] {d}/{t}", "#".repeat(fill), "-".repeat(w - fill));
        let _ = err.flush();
    }
}

impl Observer for PyProgress {
    fn begin(&self, label: &str, total: u64) {
        if let Ok(mut l) = self.label.lock() {
            *l = label.to_string();
        }
        self.total.store(total, Ordering::Relaxed);
        self.done.store(0, Ordering::Relaxed);
        self.draw(true);
    }
    fn advance(&self, n: u64) {
        self.done.fetch_add(n, Ordering::Relaxed);
        self.draw(false);
    }
    fn finish(&self) {
        self.draw(true);
        if self.show {
            eprintln!();
        }
    }
    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// Run a study file (any kind) as `jkrdem run` does; returns the output folder and the
/// files written, the summary text and the warnings. Ctrl-C stops it
/// (`KeyboardInterrupt`; finished runs are kept, as the CLI keeps them).
#[pyfunction]
#[pyo3(signature = (path, output=None, overrides=Vec::new(), overwrite=false, progress=None))]
fn _run_study<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    output: Option<std::path::PathBuf>,
    overrides: Vec<String>,
    overwrite: bool,
    progress: Option<bool>,
) -> PyResult<Bound<'py, PyDict>> {
    use jkrdem::study::overrides::Override;
    let overrides = overrides.iter().map(|s| Override::parse(s)).collect::<jkrdem::Result<Vec<_>>>().map_err(to_py)?;
    let opts = jkrdem::study::RunOptions { output, overwrite, overrides, ..Default::default() };
    let obs = PyProgress::new(progress.unwrap_or_else(|| std::io::stderr().is_terminal()));
    // The study runs on its own thread; this one waits with the GIL released and looks
    // for Ctrl-C (Python runs signal handlers on the main thread only) every 50 ms.
    let outcome = std::thread::scope(|s| -> PyResult<jkrdem::Result<jkrdem::study::StudyOutcome>> {
        let h = s.spawn(|| jkrdem::study::run_study(&path, &opts, &obs));
        let mut interrupt: Option<PyErr> = None;
        loop {
            let finished = py.detach(|| {
                let t = Instant::now();
                while !h.is_finished() && t.elapsed() < Duration::from_millis(50) {
                    std::thread::sleep(Duration::from_millis(2));
                }
                h.is_finished()
            });
            if finished {
                break;
            }
            if interrupt.is_none() {
                if let Err(e) = py.check_signals() {
                    obs.cancel.store(true, Ordering::Relaxed);
                    interrupt = Some(e);
                }
            }
        }
        let r = h.join().map_err(|_| SimulationError::new_err("the study's thread panicked"))?;
        // Ctrl-C is a KeyboardInterrupt even when the study finished before it stopped.
        match interrupt {
            Some(e) => Err(e),
            None => Ok(r),
        }
    })?;
    let o = outcome.map_err(to_py)?;
    let out = PyDict::new(py);
    out.set_item("output", o.output.display().to_string())?;
    out.set_item("files", PyList::new(py, o.files.iter().map(|f| f.display().to_string()))?)?;
    out.set_item("summary", o.summary)?;
    out.set_item("warnings", PyList::new(py, o.warnings)?)?;
    Ok(out)
}

/// The median wall time [s] over `repeats` runs of the CLI's own computation of
/// `jkrdem impact` (`impact_rows`, what it does before it writes the CSV), in this
/// process and with the GIL released: the in-process rate `impact` is measured against.
#[pyfunction]
#[pyo3(signature = (velocities, repeats=5, **flags))]
fn _impact_rows_seconds(
    py: Python<'_>,
    velocities: PyReadonlyArray1<'_, f64>,
    repeats: usize,
    flags: Option<&Bound<'_, PyDict>>,
) -> PyResult<f64> {
    let a = impact_args(flags)?;
    let v = speeds(&velocities)?;
    let mut t = py
        .detach(|| {
            (0..repeats.max(1))
                .map(|_| {
                    let t0 = Instant::now();
                    std::hint::black_box(args::impact_rows(&a, v, "velocities")?);
                    Ok(t0.elapsed().as_secs_f64())
                })
                .collect::<jkrdem::Result<Vec<f64>>>()
        })
        .map_err(to_py)?;
    t.sort_by(f64::total_cmp);
    Ok(t[t.len() / 2])
}

/// The long flag names, defaults and help of a command's keywords: for the stubs' test.
#[pyfunction]
fn _flags(py: Python<'_>, func: &str) -> PyResult<Py<PyAny>> {
    let cmd = match func {
        "impact" => impact_command(),
        "oblique" => oblique_command(),
        "fit" => fit_command(),
        _ => return Err(PyValueError::new_err(format!("no command {func:?}"))),
    };
    let out = PyDict::new(py);
    for a in cmd.get_arguments() {
        let Some(long) = a.get_long() else { continue };
        let d: Vec<String> = a.get_default_values().iter().map(|v| v.to_string_lossy().into_owned()).collect();
        let name = if long == "break" { "break_rule".to_string() } else { long.replace('-', "_") };
        out.set_item(name, if d.is_empty() { None } else { Some(d.join(",")) })?;
    }
    Ok(out.into_any().unbind())
}

/// The compiled part of the `jkrdem` package.
#[pymodule]
fn _jkrdem(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add("__version__", jkrdem::VERSION)?;
    m.add_function(wrap_pyfunction!(impact, m)?)?;
    m.add_function(wrap_pyfunction!(sticking_velocity, m)?)?;
    m.add_function(wrap_pyfunction!(oblique, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(_run_study, m)?)?;
    m.add_function(wrap_pyfunction!(_flags, m)?)?;
    m.add_function(wrap_pyfunction!(_impact_rows_seconds, m)?)?;
    Ok(())
}

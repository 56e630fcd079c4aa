//! The terminal side of [`Observer`]: an indicatif progress bar on stderr for each phase
//! of a long job when stderr is a terminal; when it is not (a log file under Slurm, a
//! pipe), a one-line report every `JKRDEM_PROGRESS_INTERVAL` seconds (default 15) of
//! the phase, done / total, the rate and the time left; nothing with `--quiet`.
//! Ctrl-C is a request to stop (a second Ctrl-C exits at once).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use jkrdem::observe::Observer;
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, RwLock};
use std::time::{Duration, Instant};

/// Set by the Ctrl-C handler.
static CANCEL: AtomicBool = AtomicBool::new(false);

/// The environment variable that sets the seconds between two progress lines in a log.
pub const INTERVAL_VAR: &str = "JKRDEM_PROGRESS_INTERVAL";

/// Seconds between two progress lines in a log when [`INTERVAL_VAR`] is not set.
pub const DEFAULT_INTERVAL_S: f64 = 15.0;

/// Install the Ctrl-C handler: the first press asks the running job to stop (it keeps
/// what is finished), the second ends the process.
pub fn install_interrupt() {
    let _ = ctrlc::set_handler(|| {
        if CANCEL.swap(true, Ordering::SeqCst) {
            eprintln!("\ninterrupted twice; exiting now (finished runs are kept: rerun the same command to resume)");
            std::process::exit(130);
        }
        eprintln!(
            "\ninterrupt: stopping after the work in progress; finished runs are kept, rerun the same command to resume (Ctrl-C again to exit now)"
        );
    });
}

/// The seconds between progress lines in a log: [`INTERVAL_VAR`] if set, else the
/// default. Errors: a value that is not a number of seconds in (0, 86400].
pub fn interval() -> jkrdem::Result<Duration> {
    match std::env::var(INTERVAL_VAR) {
        Err(_) => Ok(Duration::from_secs_f64(DEFAULT_INTERVAL_S)),
        Ok(v) => match v.trim().parse::<f64>() {
            Ok(s) if s.is_finite() && s > 0.0 && s <= 86400.0 => Ok(Duration::from_secs_f64(s)),
            _ => {
                Err(jkrdem::error::InvalidParam::new(INTERVAL_VAR, format!("\"{v}\""), "seconds in (0, 86400]").into())
            }
        },
    }
}

/// Progress on stderr: bars on a terminal, lines in a log, nothing with `quiet`.
pub struct Bars {
    quiet: bool,
    bar: RwLock<ProgressBar>,
    log: Option<Arc<Log>>,
}

impl Bars {
    /// Bars, or lines every [`interval`] when stderr is not a terminal, or nothing at
    /// all with `quiet`. Errors: a bad [`INTERVAL_VAR`].
    pub fn new(quiet: bool) -> jkrdem::Result<Self> {
        let every = interval()?;
        let log = (!quiet && !std::io::stderr().is_terminal()).then(|| Log::start(every));
        Ok(Self { quiet, bar: RwLock::new(ProgressBar::hidden()), log })
    }

    fn current(&self) -> ProgressBar {
        self.bar.read().map(|b| b.clone()).unwrap_or_else(|e| e.into_inner().clone())
    }
}

impl Observer for Bars {
    fn begin(&self, label: &str, total: u64) {
        if let Some(l) = &self.log {
            l.begin(label, total);
            return;
        }
        let b = if self.quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr())
        };
        b.set_style(
            ProgressStyle::with_template(&format!(
                "{{bar:30}} {{pos}}/{{len}} {label}  {{msg}}  [{{elapsed_precise}}, ETA {{eta}}]"
            ))
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        // Redraw twice a second, so the elapsed time runs on while a long unit of work
        // (one deposition of a study) is under way.
        if !self.quiet {
            b.enable_steady_tick(std::time::Duration::from_millis(500));
        }
        let mut slot = self.bar.write().unwrap_or_else(|e| e.into_inner());
        slot.finish_and_clear();
        *slot = b;
    }

    fn advance(&self, n: u64) {
        match &self.log {
            Some(l) => {
                l.done.fetch_add(n, Ordering::Relaxed);
            }
            None => self.current().inc(n),
        }
    }

    fn resumed(&self, n: u64) {
        match &self.log {
            Some(l) => {
                l.done.fetch_add(n, Ordering::Relaxed);
                l.resumed.fetch_add(n, Ordering::Relaxed);
            }
            None => {
                let b = self.current();
                b.inc(n);
                // The estimate of the time left is that of the work still to do.
                b.reset_eta();
            }
        }
    }

    fn message(&self, text: &str) {
        match &self.log {
            Some(l) => {
                if let Some(p) = l.phase.lock().unwrap_or_else(|e| e.into_inner()).as_mut() {
                    p.message = text.to_string();
                }
            }
            None => self.current().set_message(text.to_string()),
        }
    }

    fn finish(&self) {
        match &self.log {
            Some(l) => l.finish(),
            None => self.current().finish_and_clear(),
        }
    }

    fn cancelled(&self) -> bool {
        CANCEL.load(Ordering::Relaxed)
    }
}

/// The progress of the current phase, reported in lines by a ticker thread.
struct Log {
    every: Duration,
    done: AtomicU64,
    resumed: AtomicU64,
    phase: Mutex<Option<Phase>>,
}

struct Phase {
    label: String,
    total: u64,
    start: Instant,
    last: Instant,
    message: String,
    lines: usize,
}

impl Log {
    /// The log and its ticker thread (it lives as long as the process).
    fn start(every: Duration) -> Arc<Self> {
        let log =
            Arc::new(Self { every, done: AtomicU64::new(0), resumed: AtomicU64::new(0), phase: Mutex::new(None) });
        let l = Arc::clone(&log);
        let nap = every.min(Duration::from_millis(250));
        std::thread::spawn(move || loop {
            std::thread::sleep(nap);
            let mut g = l.phase.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(p) = g.as_mut() {
                if p.last.elapsed() >= l.every {
                    p.last = Instant::now();
                    p.lines += 1;
                    eprintln!("{}", l.line(p, false));
                }
            }
        });
        log
    }

    fn begin(&self, label: &str, total: u64) {
        let now = Instant::now();
        let mut g = self.phase.lock().unwrap_or_else(|e| e.into_inner());
        self.done.store(0, Ordering::Relaxed);
        self.resumed.store(0, Ordering::Relaxed);
        *g = Some(Phase { label: label.to_string(), total, start: now, last: now, message: String::new(), lines: 0 });
    }

    /// The phase ends: a last line if it lasted a report interval or more.
    fn finish(&self) {
        let mut g = self.phase.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(p) = g.take() {
            if p.lines > 0 || p.start.elapsed() >= self.every {
                eprintln!("{}", self.line(&p, true));
            }
        }
    }

    /// `progress: LABEL: DONE/TOTAL (P%), RATE/s, elapsed H:MM:SS, left H:MM:SS | MESSAGE`
    /// (`done` in place of `left` at the end; the rate is that of the work this run
    /// did, and without any, the rate is `-` and the time left `unknown`).
    fn line(&self, p: &Phase, end: bool) -> String {
        let done = self.done.load(Ordering::Relaxed);
        let worked = done.saturating_sub(self.resumed.load(Ordering::Relaxed));
        let t = p.start.elapsed().as_secs_f64();
        let rate = if worked > 0 && t > 0.0 { worked as f64 / t } else { 0.0 };
        let pct = if p.total > 0 { 100.0 * done as f64 / p.total as f64 } else { 100.0 };
        let rate_text = if rate > 0.0 { short(rate) } else { "-".to_string() };
        let left = if end {
            "done".to_string()
        } else if rate > 0.0 {
            format!("left {}", clock(p.total.saturating_sub(done) as f64 / rate))
        } else {
            "left unknown".to_string()
        };
        let msg = if p.message.is_empty() { String::new() } else { format!(" | {}", p.message) };
        format!(
            "progress: {}: {done}/{} ({pct:.0}%), {rate_text}/s, elapsed {}, {left}{msg}",
            p.label,
            p.total,
            clock(t)
        )
    }
}

/// A rate to three decimals (trailing zeros dropped), scientific below 0.01.
fn short(x: f64) -> String {
    if x >= 0.01 {
        format!("{:.3}", x).trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{x:.2e}")
    }
}

/// Seconds as `H:MM:SS`.
fn clock(s: f64) -> String {
    let s = if s.is_finite() { s.max(0.0).round() as u64 } else { 0 };
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_count_only_this_runs_work_in_the_rate() {
        let log = Log { every: Duration::from_secs(3600), done: 0.into(), resumed: 0.into(), phase: Mutex::new(None) };
        log.begin("depositions", 8);
        log.done.store(6, Ordering::Relaxed);
        log.resumed.store(6, Ordering::Relaxed);
        let g = log.phase.lock().unwrap();
        let l = log.line(g.as_ref().unwrap(), false);
        assert!(l.starts_with("progress: depositions: 6/8 (75%), -/s, elapsed 0:00:00, left unknown"), "{l}");
        assert_eq!(clock(3725.4), "1:02:05");
        assert_eq!(short(0.2144), "0.214");
        assert_eq!(short(12.0), "12");
        assert_eq!(short(0.001234), "1.23e-3");
    }
}

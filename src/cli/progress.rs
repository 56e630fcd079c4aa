//! The terminal side of [`Observer`]: an indicatif progress bar on stderr for each phase
//! of a long job, and Ctrl-C as a request to stop (a second Ctrl-C exits at once).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use jkrdem::observe::Observer;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::RwLock;

/// Set by the Ctrl-C handler.
static CANCEL: AtomicBool = AtomicBool::new(false);

/// Install the Ctrl-C handler: the first press asks the running job to stop (it keeps
/// what is finished), the second ends the process.
pub fn install_interrupt() {
    let _ = ctrlc::set_handler(|| {
        if CANCEL.swap(true, Ordering::SeqCst) {
            eprintln!("\ninterrupted twice; exiting now");
            std::process::exit(130);
        }
        eprintln!("\ninterrupt: stopping after the work in progress (Ctrl-C again to exit now)");
    });
}

/// Progress bars on stderr (hidden with `--quiet`, or when stderr is not a terminal,
/// as indicatif decides).
pub struct Bars {
    quiet: bool,
    bar: RwLock<ProgressBar>,
}

impl Bars {
    /// Bars, or none at all with `quiet`.
    pub fn new(quiet: bool) -> Self {
        Self { quiet, bar: RwLock::new(ProgressBar::hidden()) }
    }

    fn current(&self) -> ProgressBar {
        self.bar.read().map(|b| b.clone()).unwrap_or_else(|e| e.into_inner().clone())
    }
}

impl Observer for Bars {
    fn begin(&self, label: &str, total: u64) {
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
        self.current().inc(n);
    }

    fn message(&self, text: &str) {
        self.current().set_message(text.to_string());
    }

    fn finish(&self) {
        self.current().finish_and_clear();
    }

    fn cancelled(&self) -> bool {
        CANCEL.load(Ordering::Relaxed)
    }
}

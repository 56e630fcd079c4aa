//! Observers of long work: progress and cancellation, at the seam between the
//! library (which does the work) and whoever shows it (the command line's progress
//! bars live in the binary, not here).
//!
//! ```
//! use jkrdem::observe::{Observer, Silent};
//! let obs: &dyn Observer = &Silent;
//! obs.begin("runs", 10);
//! obs.advance(1);
//! assert!(!obs.cancelled());
//! ```

/// Told what a long job is doing. Every method has a default that does nothing, so an
/// observer implements only what it shows. Implementations must be cheap: `advance`
/// may be called from several threads, thousands of times a second.
pub trait Observer: Sync {
    /// A phase of `total` units of work (particles, runs, impacts) starts.
    fn begin(&self, _label: &str, _total: u64) {}
    /// `n` more units of the current phase are done.
    fn advance(&self, _n: u64) {}
    /// `n` units of the current phase were found done (a resumed study's stored
    /// results): counted as done but not as work, so a rate or time left is that of
    /// the work this run does. Default: [`advance`](Self::advance).
    fn resumed(&self, n: u64) {
        self.advance(n)
    }
    /// A short status line for the current phase (e.g. the running mean).
    fn message(&self, _text: &str) {}
    /// The current phase ended.
    fn finish(&self) {}
    /// Whether the user asked to stop (checked between units of work).
    fn cancelled(&self) -> bool {
        false
    }
}

/// An observer that shows nothing and never cancels.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Observer for Silent {}

/// An observer that passes on only the cancellation request of another: for the inner
/// work (one deposition of many) whose own phases the outer observer does not show,
/// but which must stop when the user asks.
#[derive(Clone, Copy)]
pub struct CancelOnly<'a>(pub &'a dyn Observer);

impl Observer for CancelOnly<'_> {
    fn cancelled(&self) -> bool {
        self.0.cancelled()
    }
}

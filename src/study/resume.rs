//! Resuming the studies of many depositions (the adhesion sweep, the reduction study's
//! packing scene): each finished deposition is a row of the content-keyed store the
//! uncertainty studies keep too ([`super::store`], keyed by [`run_key`] over the
//! deposition's inputs), appended the moment
//! it finishes, in `depositions.csv` in the output folder. A rerun reads the store,
//! takes the rows whose keys it plans, and runs only the others: an interrupted study
//! continues where it was, and a finished one reruns without work. The engine is
//! deterministic, so a resumed study's results are those of an uninterrupted one, bit
//! for bit (the wall times are those the depositions took when they ran).
//!
//! The key of a deposition is the hash of everything that sets its results (the whole
//! deposition as it runs, after any reduction, and its seed) and of nothing else: the
//! study's name, its output folder, the order of a sweep's list, and the settings that
//! set no stored number (`structure.bins`) leave it unchanged. Rows of other inputs
//! stay in the store and are used again if those inputs come back.
//!
//! While the depositions run, `run_state.json` in the output folder says so, with the
//! process id and the count stored: a run that was killed leaves it saying "if process
//! N is no longer running, this run was interrupted: rerun the same command to
//! resume"; Ctrl-C rewrites it to "interrupted", a failure to "failed". A rerun
//! overwrites it (it never blocks a resume; the store's lock refuses a second run at
//! the same time), and it is removed when every deposition is done.

use super::store::{self, run_key, Appender, Row};
use crate::error::{Error, Result};
use crate::observe::{CancelOnly, Observer};
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::RwLock;

/// The store of finished depositions in a study's output folder.
pub const STORE: &str = "depositions.csv";

/// The state file of a study whose depositions are running, were interrupted or failed.
pub const STATE: &str = "run_state.json";

/// A finished deposition as a row of the store: numeric columns (observables) and
/// text columns (the tail).
pub trait Record: Sized + Send {
    /// Names of the numeric columns.
    fn observable_names() -> &'static [&'static str];
    /// Names of the text columns after them.
    fn tail_names() -> &'static [&'static str];
    /// The numeric columns (in [`observable_names`](Self::observable_names) order).
    fn observables(&self) -> Vec<f64>;
    /// The text columns, comma-separated, without newline.
    fn tail(&self) -> String;
    /// The record of a stored row and its tail (`None`: the row is malformed).
    fn from_stored(row: &Row, tail: &str) -> Option<Self>;
}

/// One planned deposition: its key, where it sits in the study, its seed and the
/// parameter columns of its row.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// Store key.
    pub key: u64,
    /// Index of the job's point (adhesion number, law and factor) in the study.
    pub sample: usize,
    /// Index of its seed.
    pub replica: usize,
    /// Deposition seed.
    pub seed: u64,
    /// Parameter columns of its row.
    pub params: Vec<f64>,
}

impl Job {
    /// A job whose key is [`run_key`] over `fingerprint` (every input that sets the
    /// results, canonically encoded), the parameter columns `names` = `params`, and `seed`.
    pub fn new(fingerprint: &str, names: &[&str], params: Vec<f64>, sample: usize, replica: usize, seed: u64) -> Self {
        let names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
        let key = run_key(fingerprint, &names, &params, seed);
        Self { key, sample, replica, seed, params }
    }
}

/// The canonical encoding of a deposition for a key: its JSON without the seed (the
/// key takes the seed apart) and with `structure.bins` (which sets no stored number)
/// at its default.
pub fn fingerprint(kind: &str, cfg: &crate::scene::packing::PackingConfig) -> Result<String> {
    let mut c = cfg.clone();
    c.deposition.seed = 0;
    c.structure.bins = crate::scene::packing::StructureParams::default().bins;
    let text = serde_json::to_string(&c).map_err(|e| Error::Report(format!("deposition fingerprint: {e}")))?;
    Ok(format!("{kind};{text}"))
}

/// The deposition store of a running study, open for appending (locked), with the rows
/// it held when opened.
pub struct Depositions<T: Record> {
    dir: PathBuf,
    param_names: Vec<String>,
    /// The records stored, those found at opening and those run since.
    found: RwLock<HashMap<u64, T>>,
    appender: Appender,
    stored: AtomicUsize,
    reused: AtomicUsize,
    ran: AtomicUsize,
}

impl<T: Record> Depositions<T> {
    /// Open (or create, with `preamble` comment lines) the store `depositions.csv` in
    /// `dir` for records with the parameter columns `param_names`, and mark the run as
    /// under way in `run_state.json`. Errors: a store of another study (another
    /// header), a malformed row, a store another run holds.
    pub fn open(dir: &Path, preamble: &str, param_names: &[&str]) -> Result<Self> {
        let path = dir.join(STORE);
        let param_names: Vec<String> = param_names.iter().map(|s| s.to_string()).collect();
        let obs: Vec<String> = T::observable_names().iter().map(|s| s.to_string()).collect();
        let header = format!("{},{}", store::header(&param_names, &obs), T::tail_names().join(","));
        let rows = store::read_with_tail(&path, &header, param_names.len(), obs.len())?;
        let mut found = HashMap::new();
        for (row, tail) in &rows {
            let rec = T::from_stored(row, tail).ok_or_else(|| {
                Error::Input(format!(
                    "{}: malformed deposition row with key {:016x}; remove the file to run every deposition again",
                    path.display(),
                    row.key
                ))
            })?;
            found.entry(row.key).or_insert(rec);
        }
        let appender = Appender::open(&path, preamble, &header)?;
        let me = Self {
            dir: dir.to_path_buf(),
            param_names,
            stored: AtomicUsize::new(found.len()),
            found: RwLock::new(found),
            appender,
            reused: AtomicUsize::new(0),
            ran: AtomicUsize::new(0),
        };
        me.write_state("running", None)?;
        Ok(me)
    }

    /// The names of the parameter columns.
    pub fn param_names(&self) -> &[String] {
        &self.param_names
    }

    /// The record of every job, in job order: a stored one where the store has its key,
    /// else run by `run` (in parallel, each appended the moment it finishes; the
    /// observer it is handed passes on only the cancellation). Tells `obs` of the jobs
    /// found ([`Observer::resumed`]) and of each one run ([`Observer::advance`], and
    /// `describe` of its record as the message); the caller begins and finishes the
    /// phase. Jobs with the same key run once.
    pub fn run(
        &self,
        jobs: &[Job],
        obs: &dyn Observer,
        run: &(dyn Fn(&Job, &dyn Observer) -> Result<T> + Sync),
        describe: &(dyn Fn(&Job, &T) -> String + Sync),
    ) -> Result<Vec<T>>
    where
        T: Clone + Sync,
    {
        let found = self.found.read().unwrap_or_else(|e| e.into_inner());
        let mut first: HashMap<u64, usize> = HashMap::new();
        let todo: Vec<&Job> = jobs
            .iter()
            .enumerate()
            .filter(|(i, j)| !found.contains_key(&j.key) && *first.entry(j.key).or_insert(*i) == *i)
            .map(|(_, j)| j)
            .collect();
        let reused = jobs.iter().filter(|j| found.contains_key(&j.key)).count();
        drop(found);
        // Jobs that share a key: each counts in the progress when their one run ends.
        let mut times: HashMap<u64, u64> = HashMap::new();
        jobs.iter().for_each(|j| *times.entry(j.key).or_insert(0) += 1);
        self.reused.fetch_add(reused, Ordering::Relaxed);
        obs.resumed(reused as u64);
        let inner = CancelOnly(obs);
        let fresh: Vec<(u64, T)> = todo
            .par_iter()
            .map(|j| -> Result<(u64, T)> {
                if obs.cancelled() {
                    return Err(Error::Cancelled);
                }
                let rec = run(j, &inner)?;
                let row = Row {
                    key: j.key,
                    sample: j.sample,
                    replica: j.replica,
                    seed: j.seed,
                    params: j.params.clone(),
                    observables: rec.observables(),
                };
                self.appender.append_with_tail(&row, &rec.tail())?;
                self.ran.fetch_add(1, Ordering::Relaxed);
                self.stored.fetch_add(1, Ordering::Relaxed);
                // The state's count is a courtesy to a reader: a failed write of it
                // must not lose the deposition, which is stored.
                let _ = self.write_state("running", None);
                obs.message(&describe(j, &rec));
                obs.advance(times[&j.key]);
                Ok((j.key, rec))
            })
            .collect::<Result<Vec<_>>>()?;
        let mut found = self.found.write().unwrap_or_else(|e| e.into_inner());
        found.extend(fresh);
        jobs.iter()
            .map(|j| {
                found
                    .get(&j.key)
                    .cloned()
                    .ok_or_else(|| Error::Scene(format!("deposition with key {:016x} neither stored nor run", j.key)))
            })
            .collect()
    }

    /// Depositions taken from the store and depositions run, so far.
    pub fn counts(&self) -> (usize, usize) {
        (self.reused.load(Ordering::Relaxed), self.ran.load(Ordering::Relaxed))
    }

    /// A short account for the summary: "N depositions run, M reused from depositions.csv".
    pub fn account(&self) -> String {
        let (reused, ran) = self.counts();
        format!("{ran} depositions run, {reused} reused from {STORE}")
    }

    /// End the deposition phase with its result `r`: on success the state file is
    /// removed; on Ctrl-C it says "interrupted", on another error "failed", both with
    /// how to resume. Returns `r`.
    pub fn conclude<R>(&self, r: Result<R>) -> Result<R> {
        self.state().conclude(r, self.stored.load(Ordering::Relaxed))
    }

    fn state(&self) -> RunState<'_> {
        RunState { dir: &self.dir, store: STORE, what: "depositions", file: STATE.to_string() }
    }

    fn write_state(&self, state: &str, error: Option<&str>) -> Result<()> {
        self.state().write(state, error, self.stored.load(Ordering::Relaxed))
    }
}

/// `run_state.json` of a study whose runs are kept in a store as they finish (the
/// depositions of a sweep or a reduction, the runs of an uncertainty study): while they
/// run it says so, with the process id and the count stored, so that a run that was
/// killed leaves "if process N is no longer running, this run was interrupted: rerun
/// the same command to resume"; Ctrl-C turns it into "interrupted", a failure into
/// "failed"; it is removed when every run is done. A rerun overwrites it: it never
/// blocks a resume (the store's lock refuses two runs at once).
pub struct RunState<'a> {
    /// The output folder.
    pub dir: &'a Path,
    /// The store's file name in it.
    pub store: &'a str,
    /// What the store holds, plural ("depositions", "runs").
    pub what: &'a str,
    /// The state file's name in `dir` ([`STATE`]; one per shard of a sharded study, so
    /// shards running side by side in one folder keep their own).
    pub file: String,
}

impl RunState<'_> {
    /// Write the state `state` ("running", "interrupted" or "failed", with `error`),
    /// `stored` runs being in the store.
    pub fn write(&self, state: &str, error: Option<&str>, stored: usize) -> Result<()> {
        let (n, store, what) = (stored, self.store, self.what);
        let pid = std::process::id();
        let message = match state {
            "running" => format!(
                "running in process {pid}; if that process is no longer running, this run was interrupted: rerun the same command to resume ({n} {what} stored in {store})"
            ),
            "interrupted" => format!("interrupted: rerun the same command to resume ({n} {what} stored in {store})"),
            _ => format!(
                "failed: {}; the {n} finished {what} are kept in {store}: rerun the same command to resume",
                error.unwrap_or("")
            ),
        };
        let v = serde_json::json!({
            "state": state,
            "message": message,
            "process": pid,
            format!("{what}_stored"): n,
            "store": store,
            "tool": "jkrdem",
            "version": crate::VERSION,
        });
        crate::io::write_atomic(&self.dir.join(&self.file), format!("{v:#}\n").as_bytes())
    }

    /// End the phase with its result `r` (`stored` runs in the store): on success the
    /// state file is removed; on Ctrl-C it says "interrupted", on another error
    /// "failed". Returns `r` (a failed write of the state is not the error to report).
    pub fn conclude<R>(&self, r: Result<R>, stored: usize) -> Result<R> {
        let _ = match &r {
            Ok(_) => {
                let p = self.dir.join(&self.file);
                return match std::fs::remove_file(&p) {
                    Ok(()) => r,
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => r,
                    Err(e) => Err(Error::io(format!("cannot remove {}", p.display()), e)),
                };
            }
            Err(Error::Cancelled) => self.write("interrupted", None, stored),
            Err(e) => self.write("failed", Some(&e.to_string()), stored),
        };
        r
    }
}

/// Numbers of a tail column: space-separated shortest round-trip forms.
pub fn join_numbers(v: &[f64]) -> String {
    v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(" ")
}

/// The numbers of a tail column written by [`join_numbers`] (`None`: one is not a number).
pub fn split_numbers(s: &str) -> Option<Vec<f64>> {
    s.split(' ').filter(|t| !t.is_empty()).map(|t| t.parse().ok()).collect()
}

/// A stored count (a whole non-negative number below 2^53) as an integer.
pub fn count(x: f64) -> Option<u64> {
    (x >= 0.0 && x.fract() == 0.0 && x < 9.007_199_254_740_992e15).then_some(x as u64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::Silent;

    #[derive(Debug, Clone, PartialEq)]
    struct R {
        x: f64,
        n: u64,
        why: String,
    }

    impl Record for R {
        fn observable_names() -> &'static [&'static str] {
            &["x", "n"]
        }
        fn tail_names() -> &'static [&'static str] {
            &["why"]
        }
        fn observables(&self) -> Vec<f64> {
            vec![self.x, self.n as f64]
        }
        fn tail(&self) -> String {
            serde_json::to_string(&self.why).unwrap()
        }
        fn from_stored(row: &Row, tail: &str) -> Option<Self> {
            Some(R { x: row.observables[0], n: count(row.observables[1])?, why: serde_json::from_str(tail).ok()? })
        }
    }

    #[test]
    fn a_second_run_reuses_every_stored_record_and_reads_them_back_exactly() {
        let dir = std::env::temp_dir().join(format!("jkrdem-resume-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let jobs: Vec<Job> = (0..6).map(|i| Job::new("t", &["p"], vec![i as f64 / 7.0], i, 0, i as u64)).collect();
        let f = |j: &Job, _: &dyn Observer| -> Result<R> {
            Ok(R { x: (j.params[0] * 3.0).sin(), n: j.seed * 1000, why: format!("a, \"b\"\n{}", j.seed) })
        };
        let d = |_: &Job, _: &R| String::new();
        let s = Depositions::<R>::open(&dir, "# c\n", &["p"]).unwrap();
        assert!(std::fs::read_to_string(dir.join(STATE)).unwrap().contains("rerun the same command to resume"));
        // A second run at the same time is refused by the store's lock.
        assert!(Depositions::<R>::open(&dir, "# c\n", &["p"]).is_err());
        let first = s.run(&jobs[..4], &Silent, &f, &d).unwrap();
        assert_eq!(s.counts(), (0, 4));
        s.conclude(Ok(())).unwrap();
        assert!(!dir.join(STATE).exists());
        drop(s);
        let s = Depositions::<R>::open(&dir, "# c\n", &["p"]).unwrap();
        let never = |_: &Job, _: &dyn Observer| -> Result<R> { Err(Error::Scene("ran".into())) };
        // Stored records come back bit for bit; the text with commas, quotes and a newline too.
        assert_eq!(s.run(&jobs[..4], &Silent, &never, &d).unwrap(), first);
        assert_eq!(s.counts(), (4, 0));
        let all = s.run(&jobs, &Silent, &f, &d).unwrap();
        assert_eq!(&all[..4], &first[..]);
        assert_eq!(all[5], f(&jobs[5], &Silent).unwrap());
        assert_eq!(s.counts(), (8, 2));
        let e = s.conclude::<()>(Err(Error::Cancelled)).unwrap_err();
        assert!(matches!(e, Error::Cancelled));
        let st: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join(STATE)).unwrap()).unwrap();
        assert_eq!(st["state"], "interrupted");
        assert_eq!(st["depositions_stored"], 6);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn keys_follow_the_results_inputs_only() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/pack_small.toml");
        let study: crate::study::shared::PackingStudy = crate::study::file::load(&path).unwrap().parse().unwrap();
        let cfg = study.config().unwrap();
        let k = |c: &crate::scene::packing::PackingConfig| fingerprint("k", c).unwrap();
        let base = k(&cfg);
        let mut c = cfg.clone();
        c.deposition.seed += 1;
        assert_eq!(k(&c), base, "the seed enters the key apart");
        c.structure.bins += 3;
        assert_eq!(k(&c), base, "the histogram's bins set no stored number");
        c.surface_energy *= 1.0 + f64::EPSILON;
        assert_ne!(k(&c), base);
        let mut c = cfg.clone();
        c.deposition.count += 1;
        assert_ne!(k(&c), base);
        let mut c = cfg;
        c.run.time_step_factor *= 0.5;
        assert_ne!(k(&c), base);
    }
}

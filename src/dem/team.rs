//! A team of helper threads that stay awake between the force evaluations of
//! consecutive steps.
//!
//! A step of a small packing lasts some hundred microseconds; a rayon worker that
//! went to sleep between two steps takes tens of microseconds to wake, which is as
//! long as its share of the work (measured: two rayon threads were no faster than
//! one at 2,000 particles). The team's helpers spin on an atomic counter instead, so
//! the cost of a parallel region is a cache line handed between cores. A helper that
//! found no work for [`PARK_AFTER`] parks (and is unparked with the next job), so a
//! team that waits, or shares its cores with other processes, does not burn them.
//! A team exists only for the duration of [`Team::scope`]: it is meant for one
//! deposition that owns the machine, not for runs spread over a thread pool.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::thread::Thread;
use std::time::{Duration, Instant};

/// How long a helper spins without work before it parks.
const PARK_AFTER: Duration = Duration::from_micros(200);
/// Spins between two looks at the clock.
const SPINS_PER_CHECK: u32 = 256;

/// What the helpers share with the leader.
struct Shared {
    /// Bumped by the leader for every job.
    epoch: AtomicU64,
    /// Helpers finished with the current job.
    done: AtomicUsize,
    /// Set when the team ends.
    quit: AtomicBool,
    /// The current job: a type-erased `&(dyn Fn(usize) + Sync)` (see [`Team::run`]).
    job: Mutex<Option<JobRef>>,
    /// Whether a helper's job panicked.
    panicked: AtomicBool,
    /// Per helper: its thread (for `unpark`) and whether it is (about to be) parked.
    sleepers: Vec<(Mutex<Option<Thread>>, AtomicBool)>,
}

impl Shared {
    /// Unpark every helper that parked (or is about to).
    fn wake(&self) {
        for (thread, sleeping) in &self.sleepers {
            if sleeping.swap(false, Ordering::SeqCst) {
                if let Some(t) = thread.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
                    t.unpark();
                }
            }
        }
    }
}

#[derive(Clone, Copy)]
struct JobRef(&'static (dyn Fn(usize) + Sync));

/// A leader (the calling thread) and `size - 1` spinning helpers.
pub struct Team<'a> {
    shared: &'a Shared,
    size: usize,
}

impl Team<'_> {
    /// Run `f` with a team of `size` threads (the caller and `size - 1` helpers;
    /// `size` at least 1), then stop and join the helpers.
    ///
    /// ```
    /// use jkrdem::dem::Team;
    /// use std::sync::atomic::{AtomicUsize, Ordering};
    /// let sum = AtomicUsize::new(0);
    /// Team::scope(2, |team| {
    ///     for _ in 0..100 {
    ///         team.run(4, &|i| {
    ///             sum.fetch_add(i, Ordering::Relaxed);
    ///         });
    ///     }
    /// });
    /// assert_eq!(sum.load(Ordering::Relaxed), 100 * (0 + 1 + 2 + 3));
    /// ```
    pub fn scope<R>(size: usize, f: impl FnOnce(&Team) -> R) -> R {
        let shared = Shared {
            epoch: AtomicU64::new(0),
            done: AtomicUsize::new(0),
            quit: AtomicBool::new(false),
            job: Mutex::new(None),
            panicked: AtomicBool::new(false),
            sleepers: (0..size.max(1)).map(|_| (Mutex::new(None), AtomicBool::new(false))).collect(),
        };
        let size = size.max(1);
        std::thread::scope(|s| {
            for h in 1..size {
                let shared = &shared;
                s.spawn(move || helper(shared, h));
            }
            // Stop the helpers even if `f` panics.
            struct Quit<'s>(&'s Shared);
            impl Drop for Quit<'_> {
                fn drop(&mut self) {
                    self.0.quit.store(true, Ordering::SeqCst);
                    self.0.wake();
                }
            }
            let _quit = Quit(&shared);
            f(&Team { shared: &shared, size })
        })
    }

    /// Number of threads in the team.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Call `job(i)` for every `i` in `0..parts`, spread over the team (thread `t`
    /// takes `i = t, t + size, ...`); returns when all calls are done. The calls for
    /// one `i` always run on one thread, in increasing `i` per thread.
    pub fn run(&self, parts: usize, job: &(dyn Fn(usize) + Sync)) {
        if self.size == 1 {
            (0..parts).for_each(job);
            return;
        }
        let stride = self.size;
        let task = move |t: usize| (t..parts).step_by(stride).for_each(job);
        let task: &(dyn Fn(usize) + Sync) = &task;
        // SAFETY: the reference is published to the helpers only until every helper
        // has reported this epoch done; `Wait` blocks (also while unwinding) until
        // then, so `task` and what it borrows outlive every use.
        let erased: &'static (dyn Fn(usize) + Sync) = unsafe { std::mem::transmute(task) };
        *self.shared.job.lock().unwrap_or_else(|e| e.into_inner()) = Some(JobRef(erased));
        self.shared.done.store(0, Ordering::Relaxed);
        self.shared.epoch.fetch_add(1, Ordering::SeqCst);
        self.shared.wake();
        struct Wait<'s>(&'s Shared, usize);
        impl Drop for Wait<'_> {
            fn drop(&mut self) {
                let mut spins = 0u32;
                while self.0.done.load(Ordering::Acquire) < self.1 {
                    spins = spins.wrapping_add(1);
                    if spins.is_multiple_of(16 * SPINS_PER_CHECK) {
                        std::thread::yield_now();
                    }
                    std::hint::spin_loop();
                }
                *self.0.job.lock().unwrap_or_else(|e| e.into_inner()) = None;
            }
        }
        let wait = Wait(self.shared, self.size - 1);
        task(0);
        drop(wait);
        if self.shared.panicked.swap(false, Ordering::AcqRel) {
            panic!("a team helper panicked");
        }
    }
}

impl Team<'_> {
    /// `f` applied to every item, spread over the team as [`Team::run`] does; the
    /// results in item order.
    ///
    /// ```
    /// use jkrdem::dem::Team;
    /// let mut v = vec![1.0, 2.0, 3.0, 4.0];
    /// let sums = Team::scope(2, |team| team.map(v.chunks_mut(2).collect(), |c| {
    ///     c.iter_mut().for_each(|x| *x *= 2.0);
    ///     c.iter().sum::<f64>()
    /// }));
    /// assert_eq!(sums, vec![6.0, 14.0]);
    /// assert_eq!(v, vec![2.0, 4.0, 6.0, 8.0]);
    /// ```
    pub fn map<T: Send, R: Send>(&self, items: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
        let cells: Vec<Mutex<(Option<T>, Option<R>)>> =
            items.into_iter().map(|t| Mutex::new((Some(t), None))).collect();
        self.run(cells.len(), &|i| {
            let mut c = cells[i].lock().unwrap_or_else(|e| e.into_inner());
            if let Some(t) = c.0.take() {
                c.1 = Some(f(t));
            }
        });
        // Every item ran (`run` returns after all calls, or panics).
        cells.into_iter().filter_map(|c| c.into_inner().unwrap_or_else(|e| e.into_inner()).1).collect()
    }
}

/// The loop of helper `h`: wait for a new epoch (spinning, then parked), run its
/// share of the job, report.
fn helper(shared: &Shared, h: usize) {
    let (thread, sleeping) = &shared.sleepers[h];
    *thread.lock().unwrap_or_else(|e| e.into_inner()) = Some(std::thread::current());
    let mut seen = 0u64;
    let mut spins = 0u32;
    let mut idle_since = Instant::now();
    loop {
        let epoch = shared.epoch.load(Ordering::SeqCst);
        if epoch != seen {
            seen = epoch;
            let job = *shared.job.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(JobRef(job)) = job {
                if std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(h))).is_err() {
                    shared.panicked.store(true, Ordering::Release);
                }
            }
            shared.done.fetch_add(1, Ordering::AcqRel);
            spins = 0;
            idle_since = Instant::now();
            continue;
        }
        if shared.quit.load(Ordering::SeqCst) {
            return;
        }
        spins = spins.wrapping_add(1);
        if spins.is_multiple_of(SPINS_PER_CHECK) && idle_since.elapsed() >= PARK_AFTER {
            // Announce the nap, then look again: a job published in between is seen
            // here, or its `wake` finds the flag and unparks this thread.
            sleeping.store(true, Ordering::SeqCst);
            if shared.epoch.load(Ordering::SeqCst) == seen && !shared.quit.load(Ordering::SeqCst) {
                std::thread::park();
            }
            sleeping.store(false, Ordering::SeqCst);
            idle_since = Instant::now();
            continue;
        }
        std::hint::spin_loop();
    }
}

//! A team of helper threads that stay awake between the force evaluations of
//! consecutive steps, and that degrades gracefully when the cores are shared.
//!
//! A step of a small packing lasts some hundred microseconds; a rayon worker that
//! went to sleep between two steps takes tens of microseconds to wake, which is as
//! long as its share of the work (measured: two rayon threads were no faster than
//! one at 2,000 particles). The team's helpers spin on an atomic counter instead, so
//! the cost of a parallel region is a cache line handed between cores. A helper that
//! found no work for [`PARK_AFTER`] parks (and is unparked with the next job), so a
//! team that waits, or shares its cores with other processes, does not burn them.
//!
//! Under load (another busy process on the same cores) a helper is descheduled for a
//! whole time slice (milliseconds) now and then. Three rules keep the leader from
//! waiting for it:
//! - the calls of a job are claimed dynamically (an atomic counter: whoever runs takes
//!   the next unclaimed call), so the leader does the share of a helper that has not
//!   started;
//! - a leader left waiting for a claimed call spins briefly, then parks, so its core
//!   is free for the helper it waits for;
//! - a job whose helpers made the leader wait longer than its own work took sends the
//!   team solo for a while (the leader runs every call; the helpers park), doubling
//!   that while with each such job in a row and probing the helpers again after it.
//!
//! Who runs which call never changes what a call computes: the results depend on the
//! calls, not on the threads or the schedule. A team exists only for the duration of
//! [`Team::scope`]: it is meant for one deposition that owns the machine, not for runs
//! spread over a thread pool.

use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::thread::Thread;
use std::time::{Duration, Instant};

/// How long a helper spins without work before it parks.
const PARK_AFTER: Duration = Duration::from_micros(200);
/// How long a leader spins for the last claimed calls before it parks. 30 us cost an
/// unloaded 2-thread team 15 % of its rate (the wake-up after a park is slower than
/// the imbalance of the parts at 2,000 spheres); 500 us keeps the unloaded rate and the
/// gain under load (docs/performance.md, "The deposition team under load").
const LEADER_SPIN: Duration = Duration::from_micros(500);
/// Spins between two looks at the clock (and, for a helper, a `yield_now`).
const SPINS_PER_CHECK: u32 = 256;
/// A wait for the helpers shorter than this never counts as slow.
const SLOW_MIN: Duration = Duration::from_micros(50);
/// Jobs run solo after the first slow one (doubled with each slow one in a row).
const SOLO_FIRST: u32 = 8;
/// The most jobs run solo in a row before the helpers are tried again.
const SOLO_MAX: u32 = 4096;
/// Bits of the claim word that hold the next call index (the rest: the epoch).
const INDEX_BITS: u32 = 24;
/// Mask of the index bits.
const INDEX_MASK: u64 = (1 << INDEX_BITS) - 1;

/// A type-erased `&(dyn Fn(usize) + Sync)` (see [`Team::run`]), dereferenced only by
/// a thread holding a claimed call of its epoch.
#[derive(Clone, Copy)]
struct JobRef(*const (dyn Fn(usize) + Sync));

// SAFETY: the pointee is `Sync`; the pointer is dereferenced only while the leader
// waits for the call claimed (see `Team::run`).
unsafe impl Send for JobRef {}
// SAFETY: as above.
unsafe impl Sync for JobRef {}

/// The job of one epoch.
#[derive(Clone, Copy)]
struct Current {
    epoch: u64,
    calls: usize,
    job: JobRef,
}

/// What the helpers share with the leader.
struct Shared {
    /// The current epoch (high bits, bumped by the leader for every job) and the next
    /// unclaimed call index of its job (low [`INDEX_BITS`] bits).
    claim: AtomicU64,
    /// Calls of the current job finished (run, or skipped after a panic).
    finished: AtomicUsize,
    /// Set when the team ends.
    quit: AtomicBool,
    /// The current job.
    job: Mutex<Option<Current>>,
    /// Whether a helper's job panicked.
    panicked: AtomicBool,
    /// Per thread (0: the leader): its thread (for `unpark`) and whether it is (about
    /// to be) parked.
    sleepers: Vec<(Mutex<Option<Thread>>, AtomicBool)>,
    /// Jobs the leader still runs solo (leader only).
    solo_left: AtomicU32,
    /// Length of the next solo stretch (leader only).
    backoff: AtomicU32,
}

impl Shared {
    /// Unpark thread `t` if it parked (or is about to).
    fn wake_one(&self, t: usize) {
        let (thread, sleeping) = &self.sleepers[t];
        if sleeping.swap(false, Ordering::SeqCst) {
            if let Some(t) = thread.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
                t.unpark();
            }
        }
    }

    /// Unpark every helper that parked (or is about to).
    fn wake_helpers(&self) {
        (1..self.sleepers.len()).for_each(|t| self.wake_one(t));
    }

    /// Claim the next call of epoch `epoch` (of `calls` calls), if one is left.
    fn claim(&self, epoch: u64, calls: usize) -> Option<usize> {
        let mut cur = self.claim.load(Ordering::Acquire);
        loop {
            let i = (cur & INDEX_MASK) as usize;
            if cur >> INDEX_BITS != epoch || i >= calls {
                return None;
            }
            match self.claim.compare_exchange_weak(cur, cur + 1, Ordering::AcqRel, Ordering::Acquire) {
                Ok(_) => return Some(i),
                Err(c) => cur = c,
            }
        }
    }

    /// Count one call of a job of `calls` calls finished; the last one wakes the
    /// leader if it parked.
    fn finish(&self, calls: usize) {
        if self.finished.fetch_add(1, Ordering::SeqCst) + 1 == calls {
            self.wake_one(0);
        }
    }

    /// The leader's wait until all `calls` calls are finished: spin for
    /// [`LEADER_SPIN`], then park (a helper that finishes the last call unparks it).
    fn wait_all(&self, calls: usize) {
        let start = Instant::now();
        let mut spins = 0u32;
        let mut parking = false;
        while self.finished.load(Ordering::Acquire) < calls {
            spins = spins.wrapping_add(1);
            if !parking && spins.is_multiple_of(SPINS_PER_CHECK) && start.elapsed() >= LEADER_SPIN {
                parking = true;
            }
            if parking {
                let sleeping = &self.sleepers[0].1;
                sleeping.store(true, Ordering::SeqCst);
                if self.finished.load(Ordering::SeqCst) < calls {
                    std::thread::park();
                }
                sleeping.store(false, Ordering::SeqCst);
                continue;
            }
            std::hint::spin_loop();
        }
    }
}

/// A leader (the calling thread) and `size - 1` helpers.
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
        let size = size.max(1);
        let shared = Shared {
            claim: AtomicU64::new(0),
            finished: AtomicUsize::new(0),
            quit: AtomicBool::new(false),
            job: Mutex::new(None),
            panicked: AtomicBool::new(false),
            sleepers: (0..size).map(|_| (Mutex::new(None), AtomicBool::new(false))).collect(),
            solo_left: AtomicU32::new(0),
            backoff: AtomicU32::new(0),
        };
        *shared.sleepers[0].0.lock().unwrap_or_else(|e| e.into_inner()) = Some(std::thread::current());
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
                    self.0.wake_helpers();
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

    /// Call `job(i)` for every `i` in `0..calls`, spread over the team; returns when
    /// all calls are done. Each call is claimed by whichever thread of the team comes
    /// first (the leader, the calling thread, takes every call no helper took), so the
    /// calls run in no fixed order and on no fixed thread: what `job(i)` computes must
    /// depend on `i` only. After a job whose helpers were slow (descheduled under load)
    /// the leader runs the next jobs alone for a while (see the module doc).
    pub fn run(&self, calls: usize, job: &(dyn Fn(usize) + Sync)) {
        let sh = self.shared;
        if self.size == 1 || calls <= 1 || calls as u64 > INDEX_MASK {
            (0..calls).for_each(job);
            return;
        }
        let solo = sh.solo_left.load(Ordering::Relaxed);
        if solo > 0 {
            sh.solo_left.store(solo - 1, Ordering::Relaxed);
            (0..calls).for_each(job);
            return;
        }
        let epoch = ((sh.claim.load(Ordering::Relaxed) >> INDEX_BITS) + 1) & (u64::MAX >> INDEX_BITS);
        // SAFETY: the pointer is dereferenced only by a thread that claimed a call of
        // this epoch; `Wait` blocks (also while unwinding) until every call of it is
        // finished, so `job` and what it borrows outlive every use.
        let erased: *const (dyn Fn(usize) + Sync) = unsafe { std::mem::transmute(job) };
        *sh.job.lock().unwrap_or_else(|e| e.into_inner()) = Some(Current { epoch, calls, job: JobRef(erased) });
        sh.finished.store(0, Ordering::SeqCst);
        sh.claim.store(epoch << INDEX_BITS, Ordering::SeqCst);
        sh.wake_helpers();
        struct Wait<'s>(&'s Shared, u64, usize);
        impl Drop for Wait<'_> {
            fn drop(&mut self) {
                // Calls nobody claimed (only when unwinding past the loop below):
                // count them finished without running them.
                while self.0.claim(self.1, self.2).is_some() {
                    self.0.finish(self.2);
                }
                self.0.wait_all(self.2);
                *self.0.job.lock().unwrap_or_else(|e| e.into_inner()) = None;
            }
        }
        let wait = Wait(sh, epoch, calls);
        let start = Instant::now();
        let mut payload = None;
        while let Some(i) = sh.claim(epoch, calls) {
            if let Err(p) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(i))) {
                payload.get_or_insert(p);
            }
            sh.finish(calls);
        }
        let worked = start.elapsed();
        drop(wait);
        let waited = start.elapsed() - worked;
        let backoff = sh.backoff.load(Ordering::Relaxed);
        if waited > worked.max(SLOW_MIN) {
            let next = (backoff.saturating_mul(2)).clamp(SOLO_FIRST, SOLO_MAX);
            sh.backoff.store(next, Ordering::Relaxed);
            sh.solo_left.store(next, Ordering::Relaxed);
        } else {
            sh.backoff.store(backoff / 2, Ordering::Relaxed);
        }
        if let Some(p) = payload {
            sh.panicked.store(false, Ordering::Release);
            std::panic::resume_unwind(p);
        }
        if sh.panicked.swap(false, Ordering::AcqRel) {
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

/// The loop of helper `h`: wait for a new epoch (spinning, yielding now and then,
/// then parked), claim and run calls of its job while any are left, report each.
fn helper(shared: &Shared, h: usize) {
    let (thread, sleeping) = &shared.sleepers[h];
    *thread.lock().unwrap_or_else(|e| e.into_inner()) = Some(std::thread::current());
    let mut seen = 0u64;
    let mut spins = 0u32;
    let mut idle_since = Instant::now();
    loop {
        let epoch = shared.claim.load(Ordering::SeqCst) >> INDEX_BITS;
        if epoch != seen {
            seen = epoch;
            let cur = *shared.job.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(Current { epoch: e, calls, job: JobRef(job) }) = cur.filter(|c| c.epoch == epoch) {
                while let Some(i) = shared.claim(e, calls) {
                    // SAFETY: a call of epoch `e` is claimed and not yet finished, so
                    // the leader still waits in `Team::run` and `job` is alive.
                    let job = unsafe { &*job };
                    if std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(i))).is_err() {
                        shared.panicked.store(true, Ordering::Release);
                    }
                    shared.finish(calls);
                }
            }
            spins = 0;
            idle_since = Instant::now();
            continue;
        }
        if shared.quit.load(Ordering::SeqCst) {
            return;
        }
        spins = spins.wrapping_add(1);
        if spins.is_multiple_of(SPINS_PER_CHECK) {
            if idle_since.elapsed() >= PARK_AFTER {
                // Announce the nap, then look again: a job published in between is
                // seen here, or its `wake_helpers` finds the flag and unparks this
                // thread.
                sleeping.store(true, Ordering::SeqCst);
                if shared.claim.load(Ordering::SeqCst) >> INDEX_BITS == seen && !shared.quit.load(Ordering::SeqCst) {
                    std::thread::park();
                }
                sleeping.store(false, Ordering::SeqCst);
                idle_since = Instant::now();
                continue;
            }
            // Let a thread that shares this core (the leader, under load) run.
            std::thread::yield_now();
        }
        std::hint::spin_loop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every call runs exactly once per job, whatever the team size, also when the
    /// calls are uneven (a slow call sends the team solo, which must not drop any).
    #[test]
    fn every_call_once() {
        for size in 1..=3 {
            let counts: Vec<AtomicUsize> = (0..7).map(|_| AtomicUsize::new(0)).collect();
            Team::scope(size, |team| {
                for round in 0..300 {
                    team.run(7, &|i| {
                        if round % 50 == 0 && i == 6 {
                            std::thread::sleep(Duration::from_millis(2));
                        }
                        counts[i].fetch_add(1, Ordering::Relaxed);
                    });
                }
            });
            assert!(counts.iter().all(|c| c.load(Ordering::Relaxed) == 300), "size {size}");
        }
    }

    /// A panic in a call reaches the leader, and the team still ends.
    #[test]
    fn panic_reaches_leader() {
        let r = std::panic::catch_unwind(|| {
            Team::scope(2, |team| {
                for _ in 0..100 {
                    team.run(4, &|i| {
                        if i == 3 {
                            panic!("boom");
                        }
                    });
                }
            })
        });
        assert!(r.is_err());
    }
}
